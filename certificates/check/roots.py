"""Kinds krawczyk and exclusion: one root, or none, in a box."""

from __future__ import annotations

from .primitives import _excludes_zero
from .reading import _Invalid, _int, _object
from .sentences import _box_text


class RootKinds:
    """Methods of the document checker (document._Check) for kinds krawczyk and exclusion."""

    def _kind_krawczyk(self, data) -> None:
        data = _object(data, "data", ("prec", "box", "point", "preconditioner", "parameters"))
        self._square()
        arith = self._start(data)
        box = self.read.box(data["box"], "data.box", self.n)
        point = self.read.point(data["point"], "data.point", self.n)
        precond = self.read.matrix(data["preconditioner"], "data.preconditioner", self.n)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        self._krawczyk_strict("data", box, point, precond, params)
        self.conclude({"kind": "unique-root"}, {"PROVED"},
                      f"{self._system_text()} has exactly one root in data.box ({_box_text(box, self.variables)})"
                      + self._for_params())

    def _kind_exclusion(self, data) -> None:
        data = _object(data, "data", ("prec", "box", "equation", "parameters"))
        if not self.equations:
            raise _Invalid("problem.equations", "exclusion needs at least one equation")
        arith = self._start(data)
        box = self.read.box(data["box"], "data.box", self.n)
        i = _int(data["equation"], "data.equation", 0, len(self.equations) - 1)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        value = arith.enclose(self.system.F[i], arith.intervals(box) + params, {})
        if not _excludes_zero(value):
            self.fail("data.equation", f"interval enclosure of equation {i} over the box does not "
                                       f"exclude 0: {arith.fmt(value)}")
        self.conclude({"kind": "no-root"}, {"PROVED"},
                      f"{self._system_text()} has no root in data.box ({_box_text(box, self.variables)})"
                      + self._for_params())
