"""The straight-line design claim shared by tower-norm and branch-max: θ ranges, the branch's start, the tracer."""

from __future__ import annotations

from . import trig
from .reading import _Invalid, _object, _show, _str
from .sentences import _quote


class StraightLineClaim:
    """Methods of the document checker (document._Check) for the straight-line design claim shared by tower-norm and branch-max."""

    def _straight_line_setting(self, pieces, tracer) -> dict | None:
        """For a linkage design (None without one): the validated straight-line claim, the checker's own
        bounds of τ = tan(θ/2) at the claim's ends (check/trig.py), the branch's passage through the
        design's start (the driver range's first angle, inside a piece), and the tracer checked against the
        design's point."""
        model = self.model
        if model is None:
            return None
        if model.format != "kinecert.linkage/1":
            raise _Invalid("design.format", "a straight-line certificate's design is a kinecert.linkage/1 design")
        claim = _object(self.claim, "claim", ("kind", "tracer", "line", "tolerance", "range", "unit"))
        if claim["kind"] != "straight-line":
            raise _Invalid("claim.kind", "expected 'straight-line'")
        name = _str(claim["tracer"], "claim.tracer")
        if name not in model.points:
            raise _Invalid("claim.tracer", f"{name[:40]!r} is not a point of the design")
        if claim["unit"] != model.unit:
            raise _Invalid("claim.unit", f"expected the driver's unit {model.unit!r}")
        c0, c1 = self.read.point(claim["range"], "claim.range", 2)
        if not c0 < c1:
            raise _Invalid("claim.range", "the θ range must be increasing")
        if claim["line"] is not None:
            la, lb, _ = self.read.point(claim["line"], "claim.line", 3)
            if la == 0 and lb == 0:
                raise _Invalid("claim.line", "a and b cannot both be 0")
        tol = None if claim["tolerance"] is None else self.read.rational(claim["tolerance"], "claim.tolerance")
        if tol is not None and tol < 0:
            raise _Invalid("claim.tolerance", "a tolerance is >= 0")
        P = model.polys
        X, Y, k = model.points[name]
        for i, (theirs, ours) in enumerate(zip(tracer, (X, Y, P.power(model.w, k)))):
            if P.reduce(P.sub(theirs, ours), model.radicals):
                self.fail(f"data.tracer[{i}]", f"is not the design's point {name} (rebuilt from the design data)")
        start = self.read.rational(model.range[0], "design.driver.range[0]")
        unit = model.unit
        shift = trig.range_shift(min(start, c0), max(start, c1), unit)
        if shift is None:
            raise _Invalid("claim.range", "the claim's and the driver's θ ranges reach θ = π (mod 2π), where "
                                          "τ = tan(θ/2) is infinite: not supported by this certificate format")
        ts, t0, t1 = (trig.tan_half_bounds(v, unit, shift) for v in (start, c0, c1))
        at = next((k for k, ((ta, tb), *_) in enumerate(pieces) if ta <= ts[0] and ts[1] <= tb), None)
        if at is None:
            self.fail("data.branch", f"no piece holds the design's start θ = {_show(start)} {unit} "
                                     "(the branch is not shown to be the one through the assembly there)")
            through = "data.branch"
        else:
            box = pieces[at][1]
            joints = []
            for j in model.unknowns[:6]:
                ix, iy = self.variables.index(f"x_{j}"), self.variables.index(f"y_{j}")
                mid = [(lo + hi) / 2 for lo, hi in (box[ix], box[iy])]
                joints.append(f"{j} ~ ({float(mid[0]):.6g}, {float(mid[1]):.6g})")
            more = ", ..." if len(model.unknowns) > 6 else ""
            through = (f"through the assembly at θ = {_show(start)} {unit} in data.branch.pieces[{at}].box"
                       + (f" ({', '.join(joints)}{more})" if joints else ""))
        self.assumptions.append(
            f"the assembly at θ = {_show(start)} {unit} (data.branch's start) is the one the design file means "
            "(kinecert chose it from the file's near positions; the checker verifies the branch from it)")
        return {"claim": dict(claim), "tracer": name, "name": _quote(self.doc["design"]["name"]),
                "tolerance": tol, "tau": (t0, t1), "through": through,
                "range_text": f"[{_show(c0)}, {_show(c1)}] {unit}"}

    def _witnesses_inside(self, setting, ts) -> bool:
        """Every witness τ lies certainly inside the claim's θ range (τ = tan(θ/2) increasing)."""
        (_, lo), (hi, _) = setting["tau"]
        bad = [j for j, t in enumerate(ts) if not lo <= t <= hi]
        for j in bad:
            self.fail(f"data.witnesses[{j}].t", "is not certainly inside the claim's θ range (checked with the "
                                                "checker's bounds of tan(θ/2))")
        return not bad
