"""Clearance spaces of planar 3-leg parallel robots: the polynomial model (Bamberger, Shoham & Wolf).

Bamberger, Shoham & Wolf, "Kinematics of micro planar parallel robot comprising large joint clearances":
with a radial clearance Δ/2 in each of the two revolute joints of leg i, the effective length of the leg
(the distance from the motor point M_i to the platform point P_i) is only known to lie in an interval,

    l_i - Δ <= |p_{M_i P_i}| <= l_i + Δ                       (eq. (1)),
    |p_{M_i P_i}| = l_i + s_i Δ,   -1 <= s_i <= 1             (eqs. (3), (2)),

and at a fixed orientation θ the platform centre P lies in the intersection of three annuli centred at the
auxiliary points T_i = M_i + p_{P_i P} (eq. (4)). The set of poses (x, y, θ) so reachable is the
*clearance space* S_Δ. We allow a factor k_i per leg (``clearance_factor``): |d_i - l_i| <= k_i Δ, with
d_i = |(x, y) + R(θ) p_i - b_i|; k_i = 1 is the paper's model.

Polynomial form (exact, in the unknowns x, y, c = cos θ, s = sin θ of the FK model, every length divided
by the normalising scale L of verify/robots/model.py): for each leg

    upper:  d_i² - (l_i + k_i Δ)² <= 0,
    lower:  (l_i - k_i Δ)² - d_i² <= 0      only when l_i - k_i Δ > 0 (decided exactly); when
            l_i - k_i Δ <= 0 the lower bound d_i >= l_i - k_i Δ holds for every pose and is dropped
            (squaring it would wrongly demand d_i >= |l_i - k_i Δ|).

Each square root √m of the data is a *parameter* r_m ranging over a narrow rational interval holding +√m
(both decisions hold for every value in it, so for √m). θ is paved as u = θ/π in [-1, 1] with u = -1
and u = 1 identified (``AngleChart``, verify/solve/connectivity.py): a region that closes up through
θ = ±π is one region. 3-PRR at fixed actuation = 3-RPR at fixed leg lengths (M_i = base). 3-RRR at fixed
crank angles: the elbow E_i = A_i + r_i (cos, sin)(α_i) is fixed and the leg is the 3-RPR leg from E_i
with the distal link length; the clearance of the elbow and platform joints (Δ/2 each) is the factor
k_i = 1, and k_i = 3/2 also counts the actuated joint's clearance (its offset moves E_i by up to Δ/2):
the Minkowski sum of the nominal circle with the joints' offset disks is the annulus of radii
l_i ∓ k_i Δ.

S_Δ grows with Δ (every constraint is weaker), so SEPARATED at Δ holds at every smaller Δ' and MERGED at
Δ at every larger one: the two decisions bracket the critical clearance Δ* = inf{Δ : merged}.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from flint import fmpq, fmpq_mpoly

from kinecert.certificates.canonical import polynomial_text, rational_text

from ..arith.box import Box
from ..arith.numbers import Surd
from ..arith.polynomial import PolySystem
from ..arith.radicals import lift as lift_surd
from ..arith.radicals import radical_name, radicands
from ..errors import DesignError
from .model import Robot, _reduce_radicals

__all__ = ["ClearanceModel", "clearance_model", "radical_box", "clearance_design", "pose_text", "PAVED"]

RADICAL_BITS = 80
PAVED = ("x", "y", "u")   # paved coordinates: x, y (divided by L) and u = θ/π


@dataclass(frozen=True)
class ClearanceModel:
    """S_Δ as inequalities g_j <= 0 (``system``: unknowns x, y, c, s; parameters the radicals r_m)."""

    robot: Robot
    delta: Fraction
    scale: Fraction
    system: PolySystem
    parameters: Box | None        # the radicals' intervals (None without radicals)
    domain: Box                   # paved: x, y (workspace / L), u in [-1, 1]
    constraints: tuple            # (leg index, "upper" | "lower") of each inequality
    radicals: dict                # radical name -> m


def _surds(robot: Robot, delta: Fraction) -> list[Surd]:
    d = Surd.rational(delta)
    values = robot.lengths()
    for leg in robot.legs:
        values += [leg.clearance_factor, (leg.length + leg.clearance_factor * d) * (leg.length + leg.clearance_factor * d),
                   (leg.length - leg.clearance_factor * d) * (leg.length - leg.clearance_factor * d),
                   leg.length * leg.length]
    return values


def radical_box(m: int, bits: int = RADICAL_BITS) -> tuple[Fraction, Fraction]:
    """A rational interval [lo, hi] with 0 < lo < √m < hi of width 2^-bits (exact: integer square roots)."""
    k = math.isqrt(m << (2 * bits))
    return Fraction(k, 1 << bits), Fraction(k + 1, 1 << bits)


def clearance_model(robot: Robot, delta: Fraction, scale: Fraction) -> ClearanceModel:
    """The exact inequalities of S_Δ of ``robot`` divided by ``scale`` (module docstring)."""
    delta, scale = Fraction(delta), Fraction(scale)
    if delta < 0:
        raise DesignError(f"a clearance must be >= 0, got {delta}", field="clearance")
    inv = Fraction(1) / scale
    rads = radicands(_surds(robot, delta))
    names = [radical_name(m) for m in rads]
    ctx = PolySystem.make_context(["x", "y", "c", "s"], names)
    gens = ctx.gens()
    x, y, c, s = gens[:4]
    root_of = {m: gens[4 + k] for k, m in enumerate(rads)}

    def lift(v: Surd) -> fmpq_mpoly:
        return lift_surd(v, ctx, root_of)

    d = Surd.rational(delta)
    sinv, sinv2 = Surd.rational(inv), Surd.rational(inv * inv)
    equations, constraints = [], []
    for i, ((px, py), leg) in enumerate(zip(robot.platform, robot.legs)):
        bx, by = leg.base
        ex = x + c * lift(px * sinv) - s * lift(py * sinv) - lift(bx * sinv)
        ey = y + s * lift(px * sinv) + c * lift(py * sinv) - lift(by * sinv)
        h = ex * ex + ey * ey
        outer = leg.length + leg.clearance_factor * d
        inner = leg.length - leg.clearance_factor * d
        equations.append(_reduce_radicals(h - lift(outer * outer * sinv2), rads))
        constraints.append((i, "upper"))
        if inner.sign() > 0:
            equations.append(_reduce_radicals(lift(inner * inner * sinv2) - h, rads))
            constraints.append((i, "lower"))
    system = PolySystem.from_polys(equations, ["x", "y", "c", "s"], names)
    params = Box.from_intervals([radical_box(m) for m in rads]) if rads else None
    domain = Box.from_intervals([(robot.x_range[0] * inv, robot.x_range[1] * inv),
                                 (robot.y_range[0] * inv, robot.y_range[1] * inv), (-1, 1)])
    return ClearanceModel(robot, delta, scale, system, params, domain, tuple(constraints), dict(zip(names, rads)))


# the certificate's design block and pose texts -----------------------------------------------------------
def _text(value: Surd, rads: list[int]) -> str:
    terms = [(tuple(int(m == r) for r in rads), q) for m, q in value.terms.items()]
    return polynomial_text(terms, [radical_name(m) for m in rads])


def clearance_design(model: ClearanceModel) -> dict:
    """The ``design`` block of a clearance certificate (format kinecert.robot/1 with ``clearance``): the
    robot's exact data (lengths l_i, not only their squares: the bounds l_i ± k_i Δ need them), the
    clearance factors, the 3-RRR cranks, the workspace, the scale L and the clearance Δ. The checker
    rebuilds the inequalities of :func:`clearance_model` from it (certificates/check/models.py)."""
    robot = model.robot
    rads = sorted(model.radicals.values())
    text = lambda v: _text(v, rads)  # noqa: E731
    legs = []
    for leg in robot.legs:
        entry = {"base": [text(leg.base[0]), text(leg.base[1])], "length": text(leg.length),
                 "clearance_factor": text(leg.clearance_factor)}
        if leg.crank is not None:
            pivot, r, q = leg.crank
            entry["crank"] = {"pivot": [text(pivot[0]), text(pivot[1])], "length": rational_text(r),
                              "angle_over_pi": rational_text(q)}
        legs.append(entry)
    return {
        "format": "kinecert.robot/1", "name": robot.name, "architecture": robot.architecture,
        "radicals": {radical_name(m): m for m in rads},
        "platform": [[text(px), text(py)] for px, py in robot.platform],
        "legs": legs,
        "workspace": {"x": [rational_text(v) for v in robot.x_range], "y": [rational_text(v) for v in robot.y_range],
                      "theta": "all"},
        "unit": "rad",
        "scale": rational_text(model.scale),
        "clearance": rational_text(model.delta),
    }


def pose_text(seed, scale: Fraction) -> list[str]:
    """A paved seed (x/L, y/L, u) as the claim's pose [x, y, θ]: x, y in design units, θ = u·π as text."""
    x, y, u = (Fraction(int(v.p), int(v.q)) if isinstance(v, fmpq) else Fraction(v) for v in seed)
    return [rational_text(x * scale), rational_text(y * scale), angle_text_pi(u)]


def angle_text_pi(u: Fraction) -> str:
    """u·π as the certificate's angle text: "0", "pi", "-pi" or "q*pi"."""
    if u == 0:
        return "0"
    if u == 1:
        return "pi"
    if u == -1:
        return "-pi"
    return f"{rational_text(u)}*pi"


# the leg form: a tight rigorous enclosure of the inequalities over a paved box --------------------------
def _leg_balls(model: ClearanceModel, prec: int) -> list:
    """Per leg, Arb balls of p_x, p_y, b_x, b_y over L and of the bounds (l_i + k_i Δ)²/L², (l_i - k_i Δ)²/L²
    (each ball holds the exact number)."""
    from ..arith.precision import workprec

    inv = Fraction(1) / model.scale
    d = Surd.rational(model.delta)
    with workprec(prec):
        legs = []
        for (px, py), leg in zip(model.robot.platform, model.robot.legs):
            num = lambda v: (v * Surd.rational(inv)).to_arb(prec)  # noqa: E731
            outer = (leg.length + leg.clearance_factor * d) * Surd.rational(inv)
            inner = (leg.length - leg.clearance_factor * d) * Surd.rational(inv)
            legs.append((num(px), num(py), num(leg.base[0]), num(leg.base[1]),
                         (outer * outer).to_arb(prec), (inner * inner).to_arb(prec)))
    return legs


def leg_evaluator(model: ClearanceModel, prec: int):
    """evaluate(box) -> [g_j enclosures] over a paved box (x, y, u), in the *leg form* of the same functions:
    e = (x, y) + R(c, s) p_i - b_i with c, s enclosures of cos(πu), sin(πu) (connectivity.cos_sin_pi),
    d² = e_x·e_x + e_y·e_y with each square taken of one interval, and the bounds (l_i ± k_i Δ)²/L² as balls
    of the exact numbers. Same functions as ``model.system`` (its expanded polynomials), much tighter on
    wide boxes; the checker evaluates this same form (certificates/check/regions.py)."""
    from flint import arb

    from ..solve.connectivity import cos_sin_pi

    legs = _leg_balls(model, prec)
    sides = model.constraints

    def square(v):
        lo, hi = v.lower(), v.upper()
        if lo >= 0 or hi <= 0:
            return v * v
        top = max(abs(lo), abs(hi))
        return (top * top).union(arb(0))

    def evaluate(box: Box) -> list:
        X, Y = arb_interval(box.lo[0], box.hi[0]), arb_interval(box.lo[1], box.hi[1])
        c, s = cos_sin_pi(box.lo[2], box.hi[2], prec)
        d2 = []
        for px, py, bx, by, _, _ in legs:
            ex = X + (c * px - s * py) - bx
            ey = Y + (s * px + c * py) - by
            d2.append(square(ex) + square(ey))
        return [d2[i] - legs[i][4] if side == "upper" else legs[i][5] - d2[i] for i, side in sides]

    return evaluate


def arb_interval(lo, hi):
    from ..arith.box import Box as _B
    return _B((lo,), (hi,)).to_arbs()[0]


# the multiplier (Lagrangian) exclusion: Σ μ_j g_j > 0 on a box by the centred form -----------------------
def inequality_multipliers(model: ClearanceModel, active, signs, nus, bits: int = 30) -> tuple | None:
    """Non-negative multipliers μ_j, one per inequality of ``model``, from a saddle's ν_i (active legs
    ``active`` with signs σ_i, verify/robots/saddle.py): g_j of leg i's circle σ_i (upper when σ_i = +1,
    lower when σ_i = -1) gets λ_i = σ_i ν_i >= 0 (∇g_j = σ_i ∇d_i², so Σ λ_i ∇g_j = Σ ν_i ∇d_i² = 0 at the
    saddle), rounded to a short rational and normalised to max 1; the other inequalities get 0. None if a
    needed inequality is not in the model (a lower bound dropped because l_i - k_i Δ <= 0). Any μ >= 0 is
    sound (where Σ μ_j g_j > 0 some g_j > 0); these make the sum stationary at the saddle."""
    where = {side: j for j, side in enumerate(model.constraints)}
    lam = {}
    for i, sigma, (lo, hi) in zip(active, signs, nus):
        value = sigma * (Fraction(lo) + Fraction(hi)) / 2
        key = (i, "upper" if sigma > 0 else "lower")
        if key not in where or not value > 0:
            return None
        lam[where[key]] = value
    top = max(lam.values())
    mu = [Fraction(0)] * len(model.constraints)
    for j, value in lam.items():
        mu[j] = (value / top).limit_denominator(1 << bits)
        if not mu[j] > 0:
            return None
    return tuple(mu)


def combined_evaluator(model: ClearanceModel, prec: int, vectors):
    """excluded(box) -> k or None: the first multiplier vector μ = vectors[k] (μ_j >= 0) with
    Φ = Σ_j μ_j g_j certainly > 0 on the paved box (so some g_j > 0 at every point: no pose of S_Δ in it).
    Φ = Σ_i a_i d_i² + K (a_i, K exact from μ and the bounds) is enclosed by the centred (mean-value) form
    about the box centre m: Φ(m) + Σ_k G_k (B_k - m_k), G the natural enclosure over the box of
    ∂Φ/∂x = Σ 2 a_i e_x,i, ∂Φ/∂y = Σ 2 a_i e_y,i, ∂Φ/∂u = Σ 2π a_i (e_x,i ∂e_x,i/∂θ + e_y,i ∂e_y,i/∂θ)
    (c' = -π s, s' = π c). Its overestimation is second order where ∇Φ vanishes (the saddle's
    multipliers), so boxes of size ~ sqrt(relative distance to Δ*) are excluded at the pinch; the checker
    evaluates the same form (certificates/check/regions.py)."""
    from flint import arb

    from ..arith.precision import workprec
    from ..solve.connectivity import cos_sin_pi

    sides = model.constraints
    legs = _leg_balls(model, prec)
    with workprec(prec):
        forms = []
        for mu in vectors:
            a = [Fraction(0)] * len(legs)
            K = arb(0)
            for (i, side), m in zip(sides, mu):
                if m:
                    a[i] += m if side == "upper" else -m
                    K += arb(fmpq(m.numerator, m.denominator)) * (-legs[i][4] if side == "upper" else legs[i][5])
            forms.append(([arb(fmpq(q.numerator, q.denominator)) for q in a], K))
        two_pi = 2 * arb.pi()

    def d2_parts(X, Y, c, s):
        out = []
        for px, py, bx, by, _, _ in legs:
            rx, ry = c * px - s * py, s * px + c * py
            out.append((X + rx - bx, Y + ry - by, -ry, rx))   # e_x, e_y, ∂e_x/∂θ, ∂e_y/∂θ
        return out

    def excluded(box: Box):
        with workprec(prec):
            mid = [(box.lo[k] + box.hi[k]) / 2 for k in range(3)]
            cm, sm = cos_sin_pi(mid[2], mid[2], prec)
            centre = d2_parts(arb(mid[0]), arb(mid[1]), cm, sm)
            X, Y = arb_interval(box.lo[0], box.hi[0]), arb_interval(box.lo[1], box.hi[1])
            c, s = cos_sin_pi(box.lo[2], box.hi[2], prec)
            over = d2_parts(X, Y, c, s)
            steps = [arb_interval(box.lo[k] - mid[k], box.hi[k] - mid[k]) for k in range(3)]
            for k, (a, K) in enumerate(forms):
                value = K
                gx = gy = gu = arb(0)
                for ai, (ex, ey, _, _), (Ex, Ey, Tx, Ty) in zip(a, centre, over):
                    if ai == 0:
                        continue
                    value += ai * (ex * ex + ey * ey)
                    gx += ai * Ex
                    gy += ai * Ey
                    gu += ai * (Ex * Tx + Ey * Ty)
                value += 2 * gx * steps[0] + 2 * gy * steps[1] + two_pi * gu * steps[2]
                if value > 0:
                    return k
        return None

    return excluded


def segment_prover(model: ClearanceModel, prec: int):
    """inside(a, b, n) -> bool: the segment from a to b (exact paved points, u unreduced: a path on the circle)
    lies in S_Δ, shown on n equal pieces [t0, t1] of t in P(t) = a + t(b - a) by the centred form in t:
    g_j(P(t)) in g_j(P(t_m)) + [D g_j over the piece's hull box · (b - a)]·[-(t1 - t0)/2, (t1 - t0)/2]
    (D d_i² = (2 e_x, 2 e_y, 2π(e_x ∂e_x/∂θ + e_y ∂e_y/∂θ)), leg form), every enclosure <= 0. Along the
    valley of the neck the directional derivative is small, so long segments pass where boxes must be tiny;
    the checker evaluates the same form (certificates/check/regions.py)."""
    from flint import arb

    from ..arith.precision import workprec
    from ..solve.connectivity import cos_sin_pi

    point_values = leg_evaluator(model, prec)
    inv = Fraction(1) / model.scale
    with workprec(prec):
        legs = [((px * Surd.rational(inv)).to_arb(prec), (py * Surd.rational(inv)).to_arb(prec),
                 (leg.base[0] * Surd.rational(inv)).to_arb(prec), (leg.base[1] * Surd.rational(inv)).to_arb(prec))
                for (px, py), leg in zip(model.robot.platform, model.robot.legs)]
        two_pi = 2 * arb.pi()
    sides = model.constraints

    def inside(a, b, n: int) -> bool:
        d = [b[k] - a[k] for k in range(3)]
        with workprec(prec):
            for i in range(n):
                t0, t1 = fmpq(i, n), fmpq(i + 1, n)
                p0 = [a[k] + t0 * d[k] for k in range(3)]
                p1 = [a[k] + t1 * d[k] for k in range(3)]
                pm = [(p0[k] + p1[k]) / 2 for k in range(3)]
                centre = point_values(Box.from_intervals([(v, v) for v in pm]))
                hull = [(min(p0[k], p1[k]), max(p0[k], p1[k])) for k in range(3)]
                X, Y = arb_interval(*hull[0]), arb_interval(*hull[1])
                c, s = cos_sin_pi(hull[2][0], hull[2][1], prec)
                half = arb_interval(-(t1 - t0) / 2, (t1 - t0) / 2)
                dx, dy, du = (arb(v) for v in d)
                slopes = []
                for px, py, bx, by in legs:
                    rx, ry = c * px - s * py, s * px + c * py
                    ex, ey = X + rx - bx, Y + ry - by
                    slopes.append(2 * ex * dx + 2 * ey * dy + two_pi * (ey * rx - ex * ry) * du)
                for (leg, side), value in zip(sides, centre):
                    slope = slopes[leg] if side == "upper" else -slopes[leg]
                    if not (value + slope * half <= 0):
                        return False
        return True

    return inside
