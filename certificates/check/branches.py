"""Kind branch: one continuous branch of roots over a parameter range."""

from __future__ import annotations

from .primitives import _box_inside, _inside
from .reading import _Invalid, _object, _show, _str
from .sentences import _approx


class BranchKind:
    """Methods of the document checker (document._Check) for kind branch."""

    def _kind_branch(self, data) -> None:
        t_name = self._branch(data, "data")[0]
        t0, t1 = self.branch_range
        self.conclude({"kind": "branch"}, {"PROVED"},
                      f"for every {t_name} in [{_approx(t0)}, {_approx(t1)}] (data.range) {self._system_text()} has "
                      "exactly one root in each piece's box, and consecutive pieces share it at their junction: "
                      "one continuous branch of roots over the whole range")

    def _branch(self, data, path: str) -> tuple:
        """Check a "branch" data object found at ``path`` ("data" for kind branch) by the rules of kind
        branch; sets ``established``. Returns (parameter name, params, pieces): ``params(t)`` is the
        problem's parameter list with the branch parameter set to the interval ``t``, and ``pieces``
        the pieces [((ta, tb), box, point, preconditioner), ...] (proven only if no check failed)."""
        data = _object(data, path, ("prec", "parameter", "parameter_values", "range", "start", "pieces"))
        self._square()
        arith = self._start(data, f"{path}.prec")
        n = self.n
        t_name = _str(data["parameter"], f"{path}.parameter")
        if t_name not in self.parameters:
            raise _Invalid(f"{path}.parameter", f"{t_name[:40]!r} is not one of problem.parameters")
        values = data["parameter_values"]
        others = [p for p in self.parameters if p != t_name]
        _object(values, f"{path}.parameter_values", others)
        fixed = {p: arith.num(self.read.rational(values[p], f"{path}.parameter_values.{p}")) for p in others}
        t0, t1 = self.read.point(data["range"], f"{path}.range", 2)
        if not t0 < t1:
            raise _Invalid(f"{path}.range", f"needs t0 < t1, got [{_show(t0)}, {_show(t1)}]")
        self.read.point(data["start"], f"{path}.start", n)
        pieces = []
        for k, piece in enumerate(self.read.count(data["pieces"], f"{path}.pieces", "pieces")):
            where = f"{path}.pieces[{k}]"
            piece = _object(piece, where, ("t", "box", "point", "preconditioner"))
            ta, tb = self.read.point(piece["t"], f"{where}.t", 2)
            if not ta < tb:
                raise _Invalid(f"{where}.t", f"needs ta < tb, got [{_show(ta)}, {_show(tb)}]")
            pieces.append(((ta, tb), self.read.box(piece["box"], f"{where}.box", n),
                           self.read.point(piece["point"], f"{where}.point", n),
                           self.read.matrix(piece["preconditioner"], f"{where}.preconditioner", n)))
        if not pieces:
            raise _Invalid(f"{path}.pieces", "a branch needs at least one piece")

        def params(t_interval):
            return [t_interval if p == t_name else fixed[p] for p in self.parameters]

        if pieces[0][0][0] != t0:
            self.fail(f"{path}.pieces[0].t", f"starts at {_show(pieces[0][0][0])}, not at the range start {_show(t0)}")
        if pieces[-1][0][1] != t1:
            self.fail(f"{path}.pieces[{len(pieces) - 1}].t",
                      f"ends at {_show(pieces[-1][0][1])}, not at the range end {_show(t1)}")
        for k, ((ta, tb), box, point, precond) in enumerate(pieces):
            where = f"{path}.pieces[{k}]"
            K = self._krawczyk_strict(where, box, point, precond, params(arith.span(ta, tb)))
            if k + 1 == len(pieces):
                continue
            (next_ta, _), next_box = pieces[k + 1][0], pieces[k + 1][1]
            if next_ta != tb:
                self.fail(f"{path}.pieces[{k + 1}].t", f"starts at {_show(next_ta)}, not where piece {k} ends ({_show(tb)})")
                continue
            if K is None:
                continue
            K_end = arith.krawczyk(self.system, box, point, precond, params(arith.num(tb)))
            for i, (kv, (lo, hi)) in enumerate(zip(K_end, next_box)):
                if not _inside(kv, lo, hi):
                    self.fail(f"{path}.pieces[{k + 1}].box",
                              f"Krawczyk image of piece {k} at t = {_show(tb)} not inside this box "
                              f"({self._name(i)}): K = {arith.fmt(kv)}")
        self.branch_range = (t0, t1)
        return t_name, params, pieces

    def _on_branch(self, path, piece, t, box, point, precond, at) -> list:
        """Check that ``box`` holds the branch's root x(t) for every t in [t[0], t[1]]: inside the branch
        piece's t range and box, and K strictly inside it (its unique root is the piece's unique root)."""
        (pa, pb), pbox = piece[0], piece[1]
        if not (pa <= t[0] and t[1] <= pb):
            self.fail(f"{path}.t", "not inside the t range of its branch piece")
        if not _box_inside(box, pbox):
            self.fail(f"{path}.box", "not inside the box of its branch piece")
        point = self.read.point(point, f"{path}.point", self.n)
        precond = self.read.matrix(precond, f"{path}.preconditioner", self.n)
        self._krawczyk_strict(path, box, point, precond, at([], self.arith.span(*t)))
        return precond
