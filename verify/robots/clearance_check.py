"""Decides ``clearance-merge`` and ``critical-clearance`` claims of a robot design (clearance spaces).

Both claims name two FK poses approximately (``poses``); each is matched to one certified FK solution
(verify/robots/check.py's paving; a pose farther than 1/4 of the robot's size (x, y) plus 1/2 rad from every
solution, or two poses naming the same solution, is bad input). The seeds are exact rational points of
those solutions' certified enclosures (x/L, y/L, u = θ/π).

``clearance-merge`` at Δ: :func:`decide_merge`. With the certified saddle Δ_c between the two poses
(verify/robots/saddle.py): above Δ_c first a polyline through the neck (verify/robots/neck.py, every
segment proven inside S_Δ; certificate kind ``merge`` with ``data.path``); otherwise the path-refined
paving of verify/solve/connectivity.py in the paved coordinates (x, y, u), u periodic, leg-form
enclosures of verify/robots/clearance.py, graded toward the saddle (leaf width <= |distance|/4 + w0,
w0 ~ sqrt(relative distance to Δ_c)) and with the multiplier exclusion Σ μ_j g_j > 0 (μ the saddle's KKT
multipliers, centred form; tree leaves ("combined", 0) and ``data.multipliers``). MERGED -> PROVED;
SEPARATED (kind ``separation``) -> REFUTED; else UNDECIDED. Without a saddle: the plain paving.

``critical-clearance``: the saddle Δ_c, then the two aimed decisions SEPARATED at Δ_lo = Δ_c(1 - g/8) and
MERGED at Δ_hi = Δ_c(1 + 15g/8), 2g ~ 0.9·rel_width so that (Δ_hi - Δ_lo) <= rel_width·Δ_lo. S_Δ grows
with Δ, so Δ* = inf{Δ : merged} lies in [Δ_lo, Δ_hi]: PROVED with a composite certificate of the two.
Near Δ_c the separation needs leaves of size ~ sqrt(g) at the pinch only (O(log 1/g) of them around it)
and the merge O(log 1/g) segments, so the default rel_width 1e-6 costs little more than two decisions
(about 10 s for examples/robots/3prr-clearance.toml). When an aimed decision does not come out
(budget), the gap is widened (x4, up to 1/2 of Δ_c) and the claim is UNDECIDED with the narrowest
certified bracket found (figures).
"""

from __future__ import annotations

import math
import time
from fractions import Fraction

from flint import arb, fmpq

from kinecert.certificates.canonical import rational_text

from ..arith.precision import workprec
from ..designfile import Claim, Design, Fields
from ..errors import DesignError
from ..figures import decimal_down, decimal_up
from ..solve.branch_and_prune import Budget, solve_all
from ..solve.composite import combine
from ..solve.connectivity import CONNECTED, SEPARATED, AngleChart, ConnectivityBudget, decide_along_paths
from ..solve.progress import tick
from ..solve.proofs import connectivity_certificate, provenance
from ..verdicts import ClaimResult, Options, Verdict
from .check import _poses
from .clearance import clearance_design, clearance_model, combined_evaluator, inequality_multipliers, leg_evaluator, \
    pose_text
from .model import Robot, forward_kinematics, normalising_scale
from .neck import neck_path
from .saddle import find_saddle, grid_minimax

ANGLE = AngleChart(cos=2, sin=3)
MIN_WIDTH = fmpq(1, 2 ** 40)


def _q(v) -> Fraction:
    return Fraction(int(v.p), int(v.q)) if isinstance(v, fmpq) else Fraction(v)


def _fk(robot: Robot, opts: Options):
    """Certified FK solutions: [(pose figures, seed (x/L, y/L, u) exact, (x, y, θ) floats)]."""
    scale = normalising_scale(robot)
    fk = forward_kinematics(robot, scale)
    result = solve_all(fk.system, fk.domain, prec=opts.prec, budget=Budget(max_boxes=opts.max_boxes,
                                                                           seconds=opts.seconds))
    if not result.complete:
        return scale, None, result.reason
    poses, _, _ = _poses(fk, result)
    out = []
    with workprec(64):
        for root, pose in zip(result.distinct_roots, poses):
            mid = root.enclosure.dyadic_midpoint()
            balls = root.enclosure.to_arbs()
            theta = arb.atan2(balls[3], balls[2])
            if balls[2] < 0 and not (balls[3] > 0 or balls[3] < 0):
                theta = arb.pi() + arb.atan2(-balls[3], -balls[2])
            u = Fraction(float((theta / arb.pi()).mid())).limit_denominator(1 << 50)
            u = max(Fraction(-1), min(Fraction(1), u))
            seed = (_q(mid[0]), _q(mid[1]), u)
            out.append((pose, seed, (float(mid[0]) * float(scale), float(mid[1]) * float(scale), float(u) * math.pi)))
    return scale, out, None


def _named(claim: Claim, robot: Robot, solutions: list) -> tuple:
    """The two FK solutions the claim's poses name (bad input: none near, or one named twice)."""
    f = Fields(claim.fields, f"claims[{claim.index}]", tuple(claim.fields))
    raw = f.array("poses", length=2)
    size = robot.size()
    picked = []
    for j, p in enumerate(raw):
        where = f"claims[{claim.index}].poses[{j}]"
        if not isinstance(p, list) or len(p) != 3:
            raise DesignError(f"expected a pose [x, y, theta], got {p!r}", field=where)
        try:
            x, y, th = (float(Fraction(v)) if isinstance(v, str) and "/" in v else float(v) for v in p)
        except (TypeError, ValueError):
            raise DesignError(f"expected three numbers, got {p!r}", field=where) from None

        def gap(sol):
            sx, sy, st = sol[2]
            dt = abs((th - st + math.pi) % (2 * math.pi) - math.pi)
            return math.hypot(x - sx, y - sy) / size + dt

        ranked = sorted(range(len(solutions)), key=lambda k: gap(solutions[k]))
        if not ranked or gap(solutions[ranked[0]]) > 0.75:
            raise DesignError(f"the pose {p!r} is not near any certified forward-kinematics solution "
                              f"({len(solutions)} found)", field=where)
        picked.append(ranked[0])
    if picked[0] == picked[1]:
        raise DesignError("both poses name the same forward-kinematics solution", field=f"claims[{claim.index}].poses")
    return solutions[picked[0]], solutions[picked[1]]


def decide_merge(robot: Robot, scale: Fraction, delta: Fraction, seeds, *, seconds: float, max_leaves: int,
                 prec: int = 53, saddle=None):
    """One decision at Δ: (model, result). With a certified ``saddle``: when Δ is above its value, first the
    polyline through its neck (verify/robots/neck.py; a MERGED with ``result.path``); otherwise, or when the
    walk fails, the path-refined paving graded toward the saddle with the multiplier exclusion of its KKT
    multipliers (``result.multipliers`` when the tree uses it). Without: the plain paving."""
    model = clearance_model(robot, delta, scale)
    began = time.monotonic()
    multipliers, focus = None, None
    if saddle is not None and saddle.value[1] < model.delta:
        points, pieces, proofs = neck_path(model, saddle, seeds, prec=prec, seconds=max(seconds, 1e-3) / 2)
        if points is not None:
            return model, _PathResult(model, seeds, prec, tuple(points), tuple(pieces), proofs,
                                      time.monotonic() - began)
    if saddle is not None:
        mu = inequality_multipliers(model, saddle.active, saddle.signs, saddle.multipliers)
        multipliers = (mu,) if mu is not None else None
        x, y, u = _saddle_paved(saddle)
        # leaves at the pinch of width ~ sqrt(relative distance g to Δ_c): 2^-20 at g = 2^-24 (bit lengths)
        g = max((saddle.value[0] - model.delta) / saddle.value[0], Fraction(1, 1 << 40))
        bits = min(24, max(6, 20 - (g.numerator.bit_length() - g.denominator.bit_length() + 24) // 2))
        focus = ((_f(x), _f(y), _f(u)), fmpq(1, 2 ** bits), fmpq(1, 4))
    budget = ConnectivityBudget(max_leaves=max_leaves, seconds=max(seconds - (time.monotonic() - began), 1e-3),
                                min_width=MIN_WIDTH)
    result = decide_along_paths(model.system, model.domain, seeds, model.parameters, angle=ANGLE, prec=prec,
                                budget=budget, evaluate=leg_evaluator(model, prec),
                                progress=lambda leaves, rounds: tick("clearance paving", leaves),
                                exclude=combined_evaluator(model, prec, multipliers) if multipliers else None,
                                focus=focus)
    if multipliers and result.outcome == SEPARATED and any(node[0] == "combined" for node in result.tree):
        result = _WithMultipliers(result, multipliers)
    return model, result


class _WithMultipliers:
    """A SEPARATED result whose tree has ("combined", k) leaves, with the multiplier vectors they use."""

    def __init__(self, result, multipliers):
        self.__dict__.update(result.__dict__)
        self.result, self.multipliers = result, multipliers


class _PathResult:
    """A MERGED decision by a polyline (``path``: exact paved points, ``pieces`` per segment)."""

    outcome = CONNECTED

    def __init__(self, model, seeds, prec, path, pieces, proofs, seconds):
        self.model, self.seeds, self.prec, self.path, self.pieces = model, seeds, prec, path, pieces
        self.leaves, self.seconds, self.reason = proofs, seconds, ""


def _saddle_paved(saddle) -> tuple:
    """The saddle's rational point as paved coordinates (x/L, y/L, u), u rounded (only aims the paving)."""
    x, y, c, s = saddle.point
    with workprec(64):
        u = Fraction(float((arb.atan2(arb(_f(s)), arb(_f(c))) / arb.pi()).mid())).limit_denominator(1 << 40)
    return x, y, u


def _path_certificate(result, claimed, verdict, prov) -> dict:
    """Kind merge with data.path / data.pieces (the polyline of verify/robots/neck.py)."""
    from ..solve.proofs import _box, _document, _point

    model = result.model
    data = {"prec": result.prec, "domain": _box(model.domain), "parameters": _box(model.parameters),
            "seeds": [_point(s) for s in result.seeds], "path": [[rational_text(v) for v in p] for p in result.path],
            "pieces": list(result.pieces)}
    method = {"name": "inner path", "steps": "float walk from the saddle, segments proven by the centred form"}
    return _document("merge", claimed, verdict, model.system, method, data, prov)


def merge_certificate(design: Design, claim: Claim, model, result, seeds) -> dict:
    """The separation / merge certificate of one decision, with the clearance design and the angle chart."""
    verdict = "PROVED" if result.outcome == CONNECTED else "REFUTED"
    claimed = {"kind": "clearance-merge", "clearance": rational_text(model.delta),
               "poses": [pose_text(s, model.scale) for s in seeds]}
    prov = provenance({design.path: design.sha256}, [
        "the certificate's design block is the robot of the design file (transcribed by kinecert from the TOML)",
        "data.seeds are points of the certified enclosures of the design's forward-kinematics solutions named "
        "by the claim (the checker verifies they lie in the clearance space, not that they are FK solutions)"])
    prov["source"] = {"file": design.path, "claim": claim.index}
    if isinstance(result, _PathResult):
        doc = _path_certificate(result, claimed, verdict, prov)
    else:
        doc = connectivity_certificate(getattr(result, "result", result), claimed, verdict, prov)
        if getattr(result, "multipliers", None):
            doc["data"]["multipliers"] = [[rational_text(m) for m in mu] for mu in result.multipliers]
    doc["data"]["angle"] = {"cos": "c", "sin": "s"}
    doc["design"] = clearance_design(model)
    return doc


def _pose_figures(seed, scale):
    x, y, u = seed
    return {"x": rational_text(x * scale), "y": rational_text(y * scale), "theta_over_pi": rational_text(u)}


def decide_clearance_claim(design: Design, claim: Claim, opts: Options) -> ClaimResult:
    robot: Robot = design.model
    began = time.monotonic()
    scale, solutions, reason = _fk(robot, opts)
    if solutions is None:
        return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect,
                           reason=f"forward kinematics incomplete: {reason}")
    if len(solutions) < 2:
        raise DesignError(f"the robot has {len(solutions)} certified forward-kinematics pose(s) in the workspace: "
                          "a clearance claim needs two assembly modes (is the robot assemblable?)", field="legs")
    a, b = _named(claim, robot, solutions)
    seeds = (a[1], b[1])
    figures = {"fk_solutions": [a[0], b[0]], "seeds": [_pose_figures(s, scale) for s in seeds]}
    if claim.kind == "clearance-merge":
        delta = claim.fields["clearance"]
        _, saddle = _saddle_between(robot, scale, seeds)
        model, result = decide_merge(robot, scale, delta, seeds, seconds=opts.seconds - (time.monotonic() - began),
                                     max_leaves=opts.max_boxes, prec=opts.prec, saddle=saddle)
        figures.update(boxes=result.leaves, seconds=f"{time.monotonic() - began:.3f}",
                       clearance=rational_text(delta))
        if result.outcome not in (CONNECTED, SEPARATED):
            return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect,
                               reason=f"clearance space not decided at Δ = {delta}: {result.reason}", figures=figures)
        figures["decision"] = "merged" if result.outcome == CONNECTED else "separated"
        doc = merge_certificate(design, claim, model, result, seeds)
        verdict = Verdict.PROVED if result.outcome == CONNECTED else Verdict.REFUTED
        return ClaimResult(claim.index, claim.kind, verdict, claim.expect, figures=figures, certificate=doc)
    return _critical(design, claim, robot, scale, seeds, figures, opts, began)


def _saddle_between(robot, scale, seeds) -> tuple:
    """(grid estimate, certified saddle) between the two seeds' poses; either may be None."""
    estimate = grid_minimax(robot, [_float_pose(seeds[0], scale), _float_pose(seeds[1], scale)])
    return estimate, (find_saddle(robot, scale, estimate) if estimate is not None else None)


def _round(q: Fraction, up: bool, digits: int) -> Fraction:
    """q rounded down / up to a multiple of 2^-digits (short rationals for the bracket ends)."""
    k = q * (1 << digits)
    k = -((-k.numerator) // k.denominator) if up else k.numerator // k.denominator
    return Fraction(k, 1 << digits)


def _critical(design, claim, robot, scale, seeds, figures, opts, began) -> ClaimResult:
    rel = claim.fields.get("rel_width", Fraction(1, 10 ** 6))
    estimate, saddle = _saddle_between(robot, scale, seeds)
    if estimate is None:
        return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect, figures=figures,
                           reason="the grid search found no path between the two poses")
    if saddle is None:
        centre, centre_hi = Fraction(estimate.value), Fraction(estimate.value)
        figures["grid_estimate"] = f"{estimate.value:.6g}"
    else:
        centre, centre_hi = saddle.value
        figures["saddle"] = {"value": {"lo": decimal_down(fmpq(centre.numerator, centre.denominator), 15),
                                       "hi": decimal_up(fmpq(centre_hi.numerator, centre_hi.denominator), 15)},
                             "active_legs": [i + 1 for i in saddle.active], "signs": list(saddle.signs)}
    # asymmetric: the separation (multiplier exclusion, boxes ~ sqrt(gap)) is cheap close to Δ_c, the
    # merge (a polyline, O(log 1/gap) segments) takes most of the width; (1 + g_hi)/(1 - g_lo) - 1 < rel_width
    gap = Fraction(rel) / (2 + Fraction(rel)) * Fraction(9, 10)
    best = None
    parts = None
    while True:
        remaining = opts.seconds - (time.monotonic() - began)
        if remaining <= 0 or gap > Fraction(1, 2):
            break
        g_lo, g_hi = (gap / 8, gap * 15 / 8) if saddle is not None else (gap, gap)
        scale_of = g_lo * centre   # 2^-digits well below the gap: exact bit lengths (no libm on this path)
        digits = max(8, scale_of.denominator.bit_length() - scale_of.numerator.bit_length() + 8)
        lo = _round(centre * (1 - g_lo), False, digits)
        hi = _round(centre_hi * (1 + g_hi), True, digits)
        m_lo, r_lo = decide_merge(robot, scale, lo, seeds, seconds=remaining / 2, max_leaves=opts.max_boxes,
                                  prec=opts.prec, saddle=saddle)
        if r_lo.outcome == SEPARATED:
            remaining = opts.seconds - (time.monotonic() - began)
            m_hi, r_hi = decide_merge(robot, scale, hi, seeds, seconds=remaining, max_leaves=opts.max_boxes,
                                      prec=opts.prec, saddle=saddle)
            if r_hi.outcome == CONNECTED:
                best = (lo, hi, r_lo.leaves + r_hi.leaves)
                parts = ((m_lo, r_lo), (m_hi, r_hi))
                break
        gap *= 4
    figures["seconds"] = f"{time.monotonic() - began:.3f}"
    if best is None:
        return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect, figures=figures,
                           reason="no certified bracket within the budget (the decisions near Δ_c did not come out)")
    lo, hi, boxes = best
    value = None
    if saddle is not None and lo <= saddle.value[0] and saddle.value[1] <= hi:
        value = figures["saddle"]["value"]
    figures.update(critical_clearance={"lo": rational_text(lo), "hi": rational_text(hi), "value": value},
                   boxes=boxes, relative_width=decimal_up(fmpq(((hi - lo) / lo).numerator, ((hi - lo) / lo).denominator), 3))
    if saddle is not None:
        figures["active_legs"] = [i + 1 for i in saddle.active]
        figures["multiplier_signs"] = list(saddle.signs)
        figures["merge_pose"] = {"x": {"lo": decimal_down(_f(saddle.pose["x"][0]), 12),
                                       "hi": decimal_up(_f(saddle.pose["x"][1]), 12)},
                                 "y": {"lo": decimal_down(_f(saddle.pose["y"][0]), 12),
                                       "hi": decimal_up(_f(saddle.pose["y"][1]), 12)},
                                 "theta": {"lo": decimal_down(_f(_arb_lo(saddle.pose["theta"])), 12),
                                           "hi": decimal_up(_f(_arb_hi(saddle.pose["theta"])), 12)}}
    if (hi - lo) > Fraction(rel) * lo:
        return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect, figures=figures,
                           reason=f"certified bracket [{lo}, {hi}] is wider than rel_width = {rel} (budget)")
    docs = [merge_certificate(design, claim, m, r, seeds) for m, r in parts]
    prov = provenance({design.path: design.sha256}, [])
    prov["source"] = {"file": design.path, "claim": claim.index}
    claimed = {"kind": "critical-clearance", "lo": rational_text(lo), "hi": rational_text(hi),
               "rel_width": rational_text(Fraction(rel)), "poses": docs[0]["claim"]["poses"]}
    doc = combine(docs, claimed, prov, "PROVED")
    return ClaimResult(claim.index, claim.kind, Verdict.PROVED, claim.expect, figures=figures, certificate=doc)


def _f(q: Fraction) -> fmpq:
    return fmpq(q.numerator, q.denominator)


def _arb_lo(x) -> Fraction:
    v = x.lower()
    m, e = v.mid().man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


def _arb_hi(x) -> Fraction:
    v = x.upper()
    m, e = v.mid().man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


def _float_pose(seed, scale) -> tuple:
    x, y, u = seed
    return float(x * scale), float(y * scale), float(u) * math.pi
