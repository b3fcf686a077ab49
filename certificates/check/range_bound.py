"""Kind range-bound: an enclosure of the maximum or minimum of a polynomial over a box."""

from __future__ import annotations

from .primitives import _derivative, _lower, _point_in, _upper
from .reading import _Invalid, _list, _object, _show, _str
from .sentences import _box_text, _poly_brief


class RangeBoundKind:
    """Methods of the document checker (document._Check) for kind range-bound."""

    def _kind_range_bound(self, data) -> None:
        data = _object(data, "data", ("prec", "polynomial", "box", "sense", "bound", "witness", "tree"))
        arith = self._start(data)
        n = self.n
        poly = self.read.polynomial(data["polynomial"], "data.polynomial", self.variables)
        terms = arith.compile(poly)
        self.read.charge(n * len(poly), "data.polynomial (gradient)")
        grad = [arith.compile(_derivative(poly, k)) for k in range(n)]
        box = self.read.box(data["box"], "data.box", n)
        sense = _str(data["sense"], "data.sense")
        if sense not in ("max", "min"):
            raise _Invalid("data.sense", f"expected 'max' or 'min', got {sense[:40]!r}")
        lo, hi = self.read.point(data["bound"], "data.bound", 2)
        if lo > hi:
            raise _Invalid("data.bound", f"lower end {_show(lo)} above upper end {_show(hi)}")
        witness = self.read.point(data["witness"], "data.witness", n)
        outside = _point_in(witness, box)
        if outside is not None:
            self.fail("data.witness", f"witness not inside the box ({self._name(outside)})")
        else:
            w = arith.enclose(terms, arith.points(witness), {})
            a, b = _lower(w), _upper(w)
            if sense == "max" and not (a is not None and a >= lo):
                self.fail("data.witness", f"value at the witness {arith.fmt(w)} not certainly >= {_show(lo)}")
            if sense == "min" and not (b is not None and b <= hi):
                self.fail("data.witness", f"value at the witness {arith.fmt(w)} not certainly <= {_show(hi)}")
        nodes = self.read.count(data["tree"], "data.tree", "tree nodes")
        for path, node, current, tag in self._leaves(nodes, box, "the box"):
            if tag != "leaf" or len(node) < 2 or node[1] not in ("natural", "centred"):
                raise _Invalid(path, "expected ['split', dim, at], ['leaf', 'natural'] or "
                                     "['leaf', 'centred', point]")
            xs = arith.intervals(current)
            if node[1] == "natural":
                _list(node, path, 2)
                value = arith.enclose(terms, xs, {})
            else:
                _list(node, path, 3)
                centre = self.read.point(node[2], f"{path}[2]", n)
                outside = _point_in(centre, current)
                if outside is not None:
                    self.fail(f"{path}[2]", f"centre not inside the box ({self._name(outside)})")
                    continue
                cs, cache = arith.points(centre), {}
                value = arith.enclose(terms, cs, {})
                for k in range(n):
                    value = value + arith.enclose(grad[k], xs, cache) * (xs[k] - cs[k])
            a, b = _lower(value), _upper(value)
            if sense == "max" and not (b is not None and b <= hi):
                self.fail(path, f"enclosure {arith.fmt(value)} not certainly <= {_show(hi)}")
            if sense == "min" and not (a is not None and a >= lo):
                self.fail(path, f"enclosure {arith.fmt(value)} not certainly >= {_show(lo)}")
        self.conclude({"kind": "range-bound"}, {"PROVED"},
                      f"the {sense} of {_poly_brief(poly, self.variables)} over data.box "
                      f"({_box_text(box, self.variables)}) lies in [{_show(lo)}, {_show(hi)}]")
