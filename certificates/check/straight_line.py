"""The straight-line design claim shared by tower-norm and branch-max: θ ranges, the branch's start, the tracer.

Angles (``design.driver.range``, ``claim.range``; ``unit`` "rad" or "deg") are exact texts: a canonical
rational in the unit, or, in radians, a rational multiple of π written "pi", "-pi" or "q*pi" (q canonical,
not 0 or ±1). The checker encloses them itself (check/trig.py): an angle is never rounded.

Single chart (``data.branch`` a branch over τ = tan(θ/2)): the driver's start and the claim's ends, shifted by
one multiple of 2π into (-π, π), are mapped to τ with the checker's own bounds. Chain (``data.branch`` a chain
of chart segments, check/branches.py): a position (s, t) of the chain is the angle θ = m_s·π + 2·atan(t),
increasing along the chain, and is compared with an angle θ* exactly: θ(s, t) >= θ* certainly when
t >= hi, the upper bound of tan((θ* - m_s·π)/2), or when θ* - m_s·π <= -π certainly (similarly <=). So a
claim over [c0, c1] is covered by the chain positions [P0, P1] when θ(P0) <= c0 and θ(P1) >= c1 — for a
full turn (c1 = c0 + 2π, exact in multiples of π or in degrees) the chain then covers the whole circle —
and a witness at P lies in the claim range when θ(P) >= c0 and θ(P) <= c1: bounds "for every θ" are
checked against the outer side of each bound, witnesses against the inner one.
"""

from __future__ import annotations

from fractions import Fraction

from . import trig
from .reading import _Invalid, _list, _object, _show, _str
from .sentences import _quote


class StraightLineClaim:
    """Methods of the document checker (document._Check) for the straight-line design claim shared by tower-norm and branch-max."""

    def _angle(self, text, path: str, unit: str) -> tuple:
        """An angle text (module docstring) as (value, trig unit): (q, "rad"), (q, "deg") or (q, "pi")."""
        if unit == "rad" and isinstance(text, str) and text.endswith("pi"):
            if text in ("pi", "-pi"):
                return Fraction(1 if text == "pi" else -1), "pi"
            if not text.endswith("*pi"):
                raise _Invalid(path, "an angle in radians is a rational or a multiple of π written 'pi', '-pi' or "
                                     "'q*pi'")
            q = self.read.rational(text[:-3], path)
            if q in (0, 1, -1):
                raise _Invalid(path, "not the canonical text of an angle ('0', 'pi', '-pi')")
            return q, "pi"
        return self.read.rational(text, path), unit

    @staticmethod
    def _angle_order(a: tuple, b: tuple) -> int:
        """-1 if a < b certainly, 1 if a > b certainly, 0 if equal or undecided (angles as (value, unit))."""
        if a[1] == b[1]:
            return (a[0] > b[0]) - (a[0] < b[0])
        (alo, ahi), (blo, bhi) = trig.angle_bounds(*a), trig.angle_bounds(*b)
        return -1 if ahi < blo else 1 if alo > bhi else 0

    def _straight_line_setting(self, pieces, tracer, segments=None) -> dict | None:
        """For a linkage design (None without one): the validated straight-line claim, the checker's own
        bounds of τ = tan(θ/2) at the claim's ends (check/trig.py), the branch's passage through the
        design's start (the driver range's first angle, inside a piece), and the tracer checked against the
        design's point. With ``segments`` (a chain, check/branches.py) the bounds are per chart (module
        docstring) and ``pieces`` is unused."""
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
        unit = model.unit
        texts = self._range_texts(claim["range"])
        c0, c1 = (self._angle(v, f"claim.range[{i}]", unit) for i, v in enumerate(texts))
        if self._angle_order(c0, c1) >= 0:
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
        start_text = model.range[0]
        start = self._angle(start_text, "design.driver.range[0]", unit)
        if self._angle_order(start, self._angle(model.range[1], "design.driver.range[1]", unit)) >= 0:
            raise _Invalid("design.driver.range", "the driver's θ range must be increasing")
        shown = f"{_show(start[0]) if start[1] != 'pi' else start_text}"
        range_text = (f"[{texts[0] if c0[1] == 'pi' else _show(c0[0])}, "
                      f"{texts[1] if c1[1] == 'pi' else _show(c1[0])}] {unit}")
        if segments is None:
            ends = [trig.angle_bounds(*v) for v in (start, c0, c1)]
            shift = trig.range_shift(min(e[0] for e in ends), max(e[1] for e in ends), "rad")
            if shift is None:
                raise _Invalid("claim.range", "the claim's and the driver's θ ranges reach θ = π (mod 2π), where "
                                              "τ = tan(θ/2) is infinite: not supported by a single-chart "
                                              "certificate (a chain of chart segments covers them)")
            ts, t0, t1 = (trig.tan_half_bounds(v, u, shift) for v, u in (start, c0, c1))
            found = next(((None, k) for k, ((ta, tb), *_) in enumerate(pieces) if ta <= ts[0] and ts[1] <= tb),
                         None)
        else:
            t0 = t1 = None
            found = None
            for seg in segments:
                ts = trig.chart_bounds(start[0], start[1], seg.half_turns)
                k = None if ts is None else next(
                    (k for k, ((ta, tb), *_) in enumerate(seg.pieces) if ta <= ts[0] and ts[1] <= tb), None)
                if k is not None:
                    found, pieces = (seg.index, k), seg.pieces
                    break
        if found is None:
            self.fail("data.branch", f"no piece holds the design's start θ = {shown} {unit} "
                                     "(the branch is not shown to be the one through the assembly there)")
            through = "data.branch"
        else:
            seg_index, at = found
            box = pieces[at][1]
            joints = []
            for j in model.unknowns[:6]:
                ix, iy = self.variables.index(f"x_{j}"), self.variables.index(f"y_{j}")
                mid = [(lo + hi) / 2 for lo, hi in (box[ix], box[iy])]
                joints.append(f"{j} ~ ({float(mid[0]):.6g}, {float(mid[1]):.6g})")
            more = ", ..." if len(model.unknowns) > 6 else ""
            where = "data.branch" if seg_index is None else f"data.branch.segments[{seg_index}].branch"
            through = (f"through the assembly at θ = {shown} {unit} in {where}.pieces[{at}].box"
                       + (f" ({', '.join(joints)}{more})" if joints else ""))
        self.assumptions.append(
            f"the assembly at θ = {shown} {unit} (data.branch's start) is the one the design file means "
            "(kinecert enumerated the certified assemblies there and chose it by the file's assembly index or near "
            "positions; the checker verifies the branch from it)")
        return {"claim": dict(claim), "tracer": name, "name": _quote(self.doc["design"]["name"]),
                "tolerance": tol, "tau": (t0, t1), "through": through, "ends": (c0, c1),
                "range_text": range_text}

    def _range_texts(self, value) -> list:
        texts = _list(value, "claim.range", 2)
        for i, t in enumerate(texts):
            _str(t, f"claim.range[{i}]")
        return texts

    def _witnesses_inside(self, setting, ts) -> bool:
        """Every witness τ lies certainly inside the claim's θ range (τ = tan(θ/2) increasing)."""
        (_, lo), (hi, _) = setting["tau"]
        bad = [j for j, t in enumerate(ts) if not lo <= t <= hi]
        for j in bad:
            self.fail(f"data.witnesses[{j}].t", "is not certainly inside the claim's θ range (checked with the "
                                                "checker's bounds of tan(θ/2))")
        return not bad

    # ------------------------------------------------------------------ chains
    @staticmethod
    def _position_order(segments, position, angle) -> tuple:
        """(θ(position) <= angle certainly, θ(position) >= angle certainly) for a chain position (s, t)."""
        s, t = position
        m = segments[s].half_turns
        value, unit = angle
        b = trig.chart_bounds(value, unit, m)
        if b is None:   # angle - mπ outside (-π, π), or undecided: θ(s, t) is in (mπ - π, mπ + π)
            lo, hi = trig.shifted_bounds(value, unit, m)
            p_lo, p_hi = trig.pi_bounds()
            return lo >= p_hi, hi <= -p_hi
        return t <= b[0], t >= b[1]

    def _covers(self, segments, first, last, setting) -> bool:
        """θ(first) <= c0 and θ(last) >= c1: the chain positions [first, last] cover the claim range."""
        c0, c1 = setting["ends"]
        return self._position_order(segments, first, c0)[0] and self._position_order(segments, last, c1)[1]

    def _positions_inside(self, segments, setting, positions) -> bool:
        """Every witness position lies certainly inside the claim's θ range [c0, c1]."""
        c0, c1 = setting["ends"]
        bad = [j for j, p in enumerate(positions)
               if not (self._position_order(segments, p, c0)[1] and self._position_order(segments, p, c1)[0])]
        for j in bad:
            self.fail(f"data.witnesses[{j}]", "is not certainly inside the claim's θ range (checked with the "
                                              "checker's bounds of the chart parameter)")
        return not bad
