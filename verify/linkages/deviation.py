"""Certified maximum distance from a linkage's tracer point to a line along a certified branch.

Setting. ``branch`` (verify.parametric) gives pieces (T_k, X_k): for every t in T_k exactly one root
x(t) of F(., t) lies in X_k, and these roots form one continuous branch. The tracer is (X/W, Y/W),
X, Y, W polynomials in (x, t); the line is a x + b y + c = 0 (rational, not a = b = 0). With
N = a X + b Y + c W and q = N / W, the distance is d(t) = |q(x(t), t)| / sqrt(a² + b²).

Upper bound (branch and bound over t). A *leaf* is a sub-interval S of a piece's T_k with a box
Z ⊂ X_k passing the parametric Krawczyk test over S (K(Z, S) in the interior of Z): Z holds exactly
one root for every t in S, and since Z ⊂ X_k, whose only root is x(t), that root is x(t) — the
leaf follows the branch, not some other root. Boxes are found by contraction from the parent's box
(every root of Z lies in K(Z), so K(Z) ∩ Z still holds x(S)), intersected with the parent, so they
stay inside X_k. On a leaf, |q| is bounded by the smaller of
- the natural form N(Z, S) / W(Z, S), and
- the mean-value form in t: q(c) + q'(S)(S - c), with x(c) in a Krawczyk box Zc ⊂ Z at the point
  t = c (its root is x(c): Zc ⊂ Z), and x'(S) = -J^-1 F_t enclosed without solving a linear system:
  with M = I - Y J(Z, S), rho = |M|_inf < 1 and beta = |Y F_t(Z, S)|_inf, every x'(t) satisfies
  x' = -Y F_t + M x', so |x'|_inf <= r = beta / (1 - rho) and x' ∈ -Y F_t + M [-r, r]^n; then
  q' = (N_x x' + N_t - q (W_x x' + W_t)) / W, every factor enclosed over (Z, S);
- the Taylor form of order 2 (Taylor's formula with Lagrange's remainder): q(c + τ) = q(c) + q'(c) τ +
  q''(ξ) τ²/2, ξ in S, with q'(c) from x'(c) enclosed as above over (Zc, c) and q'' over (Z, S): with
  w = (x', 1), differentiating J x' + F_t = 0 gives J x'' = -G, G = F''(w, w) (Hessians in (x, t)), so
  x'' ∈ -Y G + M [-r2, r2]^n with r2 = |Y G|_inf / (1 - rho), and from N = q W,
  q'' = (N''(w, w) + N_x x'' - 2 q' W' - q (W''(w, w) + W_x x'')) / W. The bound is the exact range of the
  quadratic family over τ ∈ S - c (_taylor_upper: ends, 0, vertex), so its error is O(h²) with the
  enclosure of q'' as constant (the mean-value form's is the wrapping of q'(S), for Hoekens about 20
  against |q''| ≈ 0.16: about 6x more leaves).
The maximum of d over the branch range is at most the largest leaf bound (the leaves cover it).

Leaves (the work; hints only, every leaf is certified as above and re-checked by the checker). The branch
pieces are the first leaves (natural form). The leaf of largest bound is re-covered by a *march* (_march):
leaves left to right, each as wide as the last leaf's data predict its bound stays below the
target lo + max(atol, rtol·lo) — with |q'| the slope s and the overestimation rad q'(S) ≈ κh of the last
leaf, the width solving κh²/2 + max(s, 0)·h = target − |q| (_predict), times 4/5; for the Taylor form
κ = max(q''(S))/4 grows about linearly with the width, and the rule is cubic — retried at most
MARCH_TRIES times at the width its own data predict, then kept (and re-marched later). A leaf's box is
predicted from the float root and tangent at its centre (x(c) ± (3/5|x'(c)|h + h/20·max|x'(c)|)) and
certified by one Krawczyk test, its centre box (x(c) ± 2^-46) by one more, with the float inverse Jacobian
at x(c) for both (_fast_leaf); a leaf at an end of the range where |q| is the larger is expanded about that
end instead (_edge_centre: a maximum at the range's end is then bounded by |q(end)| over a wide leaf —
Watt's linkage, 43 -> 21 leaves); contraction from the parent's box (_leaf) is the fallback. Near a maximum
the widths grow geometrically away from it (the mean-value form's κ — about 20 for Hoekens, against
|q''| ≈ 0.16 — fixes the ratio). Measured (Hoekens' stroke, 1e-9 relative): 108 leaves for 133 tries with
the Taylor form, against 680 leaves for 945 tries with the mean-value form alone.

Lower bound. A witness t* (an exact rational; the sampled argmax polished by golden-section search in
floats, plus every leaf centre found later) with a Krawczyk box at t = t* inside the piece box: its
root is x(t*), and the lower end of |q| over that box, / sqrt(a² + b²), is <= d(t*) <= max d.

Both bounds are valid at every stage; the certificate (kind ``branch-max``) replays the leaves and
witnesses in certificates/check/branch_max.py, formula by formula (its exact-hull intervals lie inside these
balls; the Taylor range's exact rationals are computed from the enclosures' ends). Limits: both centred
forms make the gap O(h²) for leaves of width h, so a 1e-9 relative
gap needs few leaves; an exactly straight tracer (max d = 0) reaches hi <= atol only when the
enclosures' O(h²) floor does — that is not guaranteed, and budget exhaustion returns converged=False.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field
from dataclasses import replace as dataclass_replace

import numpy as np
from flint import arb, arb_mat, fmpq, fmpq_mpoly

from ..arith.arbfun import arb_endpoints, arb_from_interval, float_to_fmpq, to_fmpq
from ..arith.box import Box, _round_dyadic, dyadic_between
from ..arith.fpmode import in_round_to_nearest
from ..arith.polynomial import ArbProgram, PolySystem, TermList, poly_text
from ..arith.precision import check_prec, workprec
from ..errors import InputError
from ..solve.hints import (
    FloatProgram,
    floats_to_fmpq_matrix,
    matvec_float,
    midpoint_inverse,
)
from ..solve.krawczyk import krawczyk_image, widen_within
from ..solve.parametric import BranchResult, ScalarProgram, scalar_system
from ..solve.progress import tick

CENTRE_RADIUS = 2.0 ** -46   # tight configuration boxes: the float root ± this (relative to 1 + |x|)
RTOL = fmpq(1, 10 ** 9)    # default relative gap hi - lo <= RTOL * hi (docs/formats.md: max_deviation figures)
ATOL = fmpq(1, 10 ** 15)   # default absolute floor of the gap


@dataclass(frozen=True)
class Configuration:
    """x(t) of the branch lies in ``box`` (K(box, t) in its interior, box inside piece ``piece``'s box)."""

    t: fmpq
    piece: int
    box: Box
    point: tuple[fmpq, ...]
    preconditioner: tuple[tuple[fmpq, ...], ...]
    lower: fmpq | None = None        # lower bound of |q| (line given), or None


@dataclass(frozen=True)
class Leaf:
    """For every t in [t_lo, t_hi] (inside piece ``piece``), x(t) is the unique root in ``box``;
    |q| <= ``upper`` there, by the natural form (``centre`` None) or the mean-value form about
    ``centre`` (a Configuration at t = centre.t whose box lies inside ``box``)."""

    piece: int
    t_lo: fmpq
    t_hi: fmpq
    box: Box
    point: tuple[fmpq, ...]
    preconditioner: tuple[tuple[fmpq, ...], ...]
    centre: Configuration | None
    upper: fmpq | None
    trend: "_Trend | None" = field(default=None, compare=False, repr=False)   # hints for the next leaf
    order: int = 1    # with a centre: 1 the mean-value form, 2 the Taylor form of order 2


@dataclass(frozen=True)
class _Trend:
    """Float hints from a leaf for the leaf after it (never part of a certificate): at the leaf's end
    t_hi, |q| ≈ ``q`` with slope d|q|/dt ≈ ``slope``, x ≈ ``x`` with dx/dt ≈ ``dx``; the leaf's q'(S)
    enclosure had radius ``kappa``·h (the mean-value form's overestimation, about linear in h)."""

    q: float
    slope: float
    kappa: float
    x: np.ndarray
    dx: np.ndarray
    h: float
    scaling: bool = False   # κ grows in proportion to the width (the Taylor form's q''(S) wrapping)


@dataclass
class DeviationResult:
    """max over t in [branch.t0, branch.reached] of the distance lies in [lo, hi] (hi None: not bounded).

    ``leaves`` cover the range when hi is not None; ``witnesses`` hold the configuration showing lo
    (or, with ``line`` None, three configurations with non-collinear tracer points).
    """

    branch: BranchResult
    tracer: tuple[fmpq_mpoly, fmpq_mpoly, fmpq_mpoly]
    line: tuple[fmpq, fmpq, fmpq] | None
    lo: fmpq | None
    hi: fmpq | None
    leaves: list[Leaf] = field(default_factory=list)
    witnesses: list[Configuration] = field(default_factory=list)
    converged: bool = False
    prec: int = 53
    seconds: float = 0.0
    reason: str | None = None
    argmax: fmpq | None = None
    counts: dict = field(default_factory=dict)   # leaves tried ("tries"), contracted from the parent


# set-up ----------------------------------------------------------------------------------------
def _tracer_polys(tracer) -> tuple[fmpq_mpoly, fmpq_mpoly, fmpq_mpoly]:
    if hasattr(tracer, "homogeneous"):   # a verify.linkage.PointPoly
        return tracer.homogeneous
    try:
        X, Y, W = tracer
    except (TypeError, ValueError):
        raise InputError(f"the tracer must be a PointPoly or (X, Y, W), got {tracer!r}", field="tracer") from None
    return X, Y, W


def _line(line) -> tuple[fmpq, fmpq, fmpq]:
    try:
        a, b, c = (to_fmpq(v) for v in line)
    except (TypeError, ValueError):
        raise InputError(f"the line must be three exact rationals [a, b, c], got {line!r}", field="line") from None
    if a == 0 and b == 0:
        raise InputError(f"a and b of a line a x + b y + c = 0 cannot both be 0, got {line!r}", field="line")
    return a, b, c


class _Model:
    """Compiled programs: F_t, N and W and their derivatives, float tracer evaluation (hints)."""

    def __init__(self, system: PolySystem, parameter: str, tracer, line):
        if system.parameters != (parameter,):
            raise InputError(f"the system must have exactly the one parameter {parameter!r}", field="parameters")
        self.system = system
        self.n = n = system.nvars
        X, Y, W = self.tracer = _tracer_polys(tracer)
        ctx = system.context
        if any(not isinstance(p, fmpq_mpoly) or p.context() is not ctx for p in (X, Y, W)):
            raise InputError("the tracer polynomials must be over the system's context", field="tracer")
        self.line = None if line is None else _line(line)
        self.ends = None   # (t0, t1) of the range being bounded (max_deviation sets it; _edge_centre)
        names = len(system.names)
        self.xyw = ArbProgram([TermList.of(p) for p in (X, Y, W)], names)
        self.xyw_float = FloatProgram([TermList.of(p) for p in (X, Y, W)], names)
        self.xyw_scalar = ScalarProgram([TermList.of(p) for p in (X, Y, W)], names)
        self.scalar = scalar_system(system)
        self.f_t = ArbProgram([TermList.of(row[0]) for row in system.parameter_jacobian], names)
        if self.line is not None:
            a, b, c = self.line
            N = a * X + b * Y + c * W
            self.n2 = a * a + b * b
            self.nw = ArbProgram([TermList.of(N), TermList.of(W)], names)
            self.derivs = ArbProgram([TermList.of(p.derivative(v)) for p in (N, W) for v in range(n + 1)], names)
            # second derivatives in (x, t), the upper triangle row by row: of every equation, of N and W
            self.f_second = ArbProgram([TermList.of(p.derivative(j).derivative(k)) for p in system.equations
                                        for j in range(n + 1) for k in range(j, n + 1)], names)
            self.nw_second = ArbProgram([TermList.of(p.derivative(j).derivative(k)) for p in (N, W)
                                         for j in range(n + 1) for k in range(j, n + 1)], names)

    # float hints
    def solve_float(self, x0, t: float):
        # a step below 1e-10 relative once applied leaves the error at the rounding level (quadratic convergence)
        x, ok = self.scalar.newton(x0, t, tol=1e-10)
        return x, ok and bool(np.all(np.isfinite(x)))

    def q_float(self, x, t: float) -> float:
        X, Y, W = self.xyw_scalar(list(x) + [t])
        a, b, c = (float(v) for v in self.line)
        return abs(a * X + b * Y + c * W) / (abs(W) * math.sqrt(float(self.n2)))

    def preconditioner(self, x, t: float):
        inv = midpoint_inverse(self.scalar.jacobian(x, t))
        return None if inv is None else tuple(map(tuple, floats_to_fmpq_matrix(inv)))


def _tbox(t_lo: fmpq, t_hi: fmpq) -> Box:
    return Box((t_lo,), (t_hi,))


def _upper_abs(x: arb) -> fmpq | None:
    if not x.is_finite():
        return None
    lo, hi = arb_endpoints(x)
    return max(abs(lo), abs(hi))


def _lower_abs(x: arb) -> fmpq:
    if not x.is_finite():
        return fmpq(0)
    lo, hi = arb_endpoints(x)
    return fmpq(0) if lo <= 0 <= hi else min(abs(lo), abs(hi))


# certified boxes -------------------------------------------------------------------------------
def _contract(model: _Model, outer: Box, t_lo: fmpq, t_hi: fmpq, precond, prec: int, rounds: int = 3,
              point=None):
    """A box Z ⊂ ``outer`` with K(Z, [t_lo, t_hi]) in the interior of Z, or None; returns (Z, y, Y).

    ``outer`` must hold x(t) for t in the interval: then so does every K(Z) ∩ Z below (K(Z) holds every
    root of Z), and a certified Z inside a branch piece's box holds x(t) as its unique root. The first
    test uses ``point`` (default the dyadic midpoint) and ``precond`` (default the float inverse of
    J at the midpoint); each further round re-centres and tests the contracted box, while it gains.
    """
    tb = _tbox(t_lo, t_hi)
    Y = precond
    if Y is None:
        Y = model.preconditioner([float(v) for v in outer.midpoint()], float((t_lo + t_hi) / 2))
        if Y is None:
            return None
    current, best = outer, None
    y = point if point is not None and outer.contains_point(point) else outer.dyadic_midpoint()
    for _ in range(rounds):
        image = krawczyk_image(model.system, current, y, Y, tb, prec)
        if not all(b.is_finite() for b in image):
            return best
        K = Box.from_arbs(image)
        if current.contains_interior(K):
            if best is not None and not current.width() * 2 < best[0].width():
                return (current, y, Y)
            best = (current, y, Y)
        met = K.intersection(current)
        if met is None:
            return best
        nxt = widen_within(met, current, prec)
        if nxt is None or nxt == current:
            return best
        current = nxt
        y = current.dyadic_midpoint()
    return best


def _configuration(model: _Model, outer: Box, piece: int, t: fmpq, prec: int, precond=None) -> Configuration | None:
    """A certified box for x(t) inside ``outer`` (which holds x(t)), tightened to the rounding level."""
    found = _contract(model, outer, t, t, precond, prec, rounds=5)
    if found is None:
        return None
    if precond is None:   # again with the inverse Jacobian at the float root: quadratic contraction
        xs, ok = model.solve_float([float(v) for v in found[0].midpoint()], float(t))
        Y = model.preconditioner(xs, float(t)) if ok else None
        if Y is not None:
            point = tuple(float_to_fmpq(float(v)) for v in xs)
            if prec <= 53:   # the float root ± its rounding level
                found = _tight(model, found[0], xs, point, Y, t, prec) or \
                    _contract(model, found[0], t, t, Y, prec, rounds=4, point=point) or found
            else:            # contracted from the float root ± 2^-40 (a wide piece box contracts slowly)
                start = _tight(model, found[0], xs, point, Y, t, prec, radius=2.0 ** -40)
                found = _contract(model, start[0] if start else found[0], t, t, Y, prec, rounds=6,
                                  point=point) or start or found
    box, y, Y = found
    lower = None
    if model.line is not None:
        with workprec(prec):
            num, den = model.nw(box.to_arbs() + [arb(t)])
            lower = _lower_abs(num / den) if (den > 0 or den < 0) else fmpq(0)
    return Configuration(t, piece, box, tuple(y), tuple(tuple(r) for r in Y), lower)


def _tight(model: _Model, outer: Box, xs, point, Y, t: fmpq, prec: int, radius: float = CENTRE_RADIUS):
    """(box, point, Y): the float root ``xs`` ± ``radius`` (relative to 1 + |x|), inside ``outer``, when
    it passes the Krawczyk test at t (else None)."""
    r = radius * (1.0 + np.abs(xs))
    box = Box(tuple(float_to_fmpq(float(v)) for v in xs - r), tuple(float_to_fmpq(float(v)) for v in xs + r))
    box = box.intersection(outer)
    if box is None or not box.contains_point(point):
        return None
    K = krawczyk_image(model.system, box, point, Y, _tbox(t, t), prec)
    if all(b.is_finite() for b in K) and box.contains_interior(Box.from_arbs(K)):
        return box, point, Y
    return None


def _interval(lo: fmpq, hi: fmpq) -> arb:
    return arb_from_interval(lo, hi)


def _velocity(model: _Model, vals, Y):
    """(m, rho, v) over ``vals`` (a box and t range or point): M = I - Y J, rho = |M|_inf and
    v ⊇ every x'(t) = -J^-1 F_t there, v = -Y F_t + M [-r, r]^n with r = |Y F_t|_inf / (1 - rho);
    None when rho >= 1 or an entry is not finite. (ym, the balls of Y, is returned too.)"""
    n = model.n
    jac = model.system.jacobian_arb(vals)
    ft = model.f_t(vals)
    ym = [[arb(v) for v in row] for row in Y]
    m = [[arb(1 if i == j else 0) - sum((ym[i][k] * jac[k, j] for k in range(n)), arb(0)) for j in range(n)]
         for i in range(n)]
    yb = [sum((ym[i][k] * ft[k] for k in range(n)), arb(0)) for i in range(n)]
    mags = [_upper_abs(x) for x in [e for row in m for e in row] + yb]
    if any(v is None for v in mags):
        return None
    rho = max(sum(mags[i * n:(i + 1) * n]) for i in range(n))
    if rho >= 1:
        return None
    r = max(mags[n * n:]) / (1 - rho)
    R = _interval(-r, r)
    v = [arb(0) - yb[i] + sum((m[i][j] * R for j in range(n)), arb(0)) for i in range(n)]
    return ym, m, rho, v


def _slope(model: _Model, d, v, q, den):
    """(N', W', q') along the branch: N' = N_t + N_x v, W' likewise, q' = (N' - q W') / W (d: the first
    derivatives of N and W, x then t)."""
    n = model.n
    dn = d[n] + sum((d[j] * v[j] for j in range(n)), arb(0))
    dw = d[2 * n + 1] + sum((d[n + 1 + j] * v[j] for j in range(n)), arb(0))
    return dn, dw, (dn - q * dw) / den


def _pairs(h, w, start: int):
    """sum over j <= k of (2 - [j = k]) h[start + index(j, k)] w_j w_k (a quadratic form in w, h holding the
    upper triangle row by row); returns (the sum, the next start)."""
    total, i = arb(0), start
    for j in range(len(w)):
        for k in range(j, len(w)):
            term = h[i] * w[j] * w[k]
            total += term if j == k else 2 * term
            i += 1
    return total, i


def _curvature(model: _Model, vals, ym, m, rho, v, q, dw, qp, den):
    """q'' over ``vals`` (None if not bounded): with w = (x', 1), G = F''(w, w) (the Hessian of F in
    (x, t)), x'' = -J^-1 G lies in -Y G + M [-r2, r2]^n, r2 = |Y G|_inf / (1 - rho); N'' = N''(w, w) +
    N_x x'', W'' likewise, and q'' = (N'' - 2 q' W' - q W'') / W (from N = q W)."""
    n = model.n
    w = list(v) + [arb(1)]
    hf = model.f_second(vals)
    g, i = [], 0
    for _ in range(n):
        value, i = _pairs(hf, w, i)
        g.append(value)
    yg = [sum((ym[a][k] * g[k] for k in range(n)), arb(0)) for a in range(n)]
    mags = [_upper_abs(x) for x in yg]
    if any(x is None for x in mags):
        return None
    r2 = max(mags) / (1 - rho)
    R2 = _interval(-r2, r2)
    acc = [arb(0) - yg[a] + sum((m[a][j] * R2 for j in range(n)), arb(0)) for a in range(n)]
    hnw = model.nw_second(vals)
    d = model.derivs(vals)
    n2, i = _pairs(hnw, w, 0)
    w2, _ = _pairs(hnw, w, i)
    n2 = n2 + sum((d[j] * acc[j] for j in range(n)), arb(0))
    w2 = w2 + sum((d[n + 1 + j] * acc[j] for j in range(n)), arb(0))
    return (n2 - 2 * qp * dw - q * w2) / den


def _quadratic_max(a: fmpq, b_left: fmpq, b_right: fmpq, c: fmpq, left: fmpq, right: fmpq) -> fmpq:
    """max over τ in [left, right] (left <= 0 <= right) of a + b τ + c τ², b = b_left for τ <= 0 and b_right
    for τ >= 0: the ends, 0 and the vertex -b/(2c) when c < 0 and it lies inside (value a - b²/(4c))."""
    best = fmpq(0)
    for b, lo, hi in ((b_left, left, fmpq(0)), (b_right, fmpq(0), right)):
        for tau in (lo, hi):
            best = max(best, b * tau + c * tau * tau)
        if c < 0 and lo < -b / (2 * c) < hi:
            best = max(best, -b * b / (4 * c))
    return a + best


def _taylor_upper(qc, qpc, qpp, left: fmpq, right: fmpq) -> fmpq:
    """max |q| over t = c + τ, τ in [left, right], for q(t) in A + B τ + (C/2) τ² (exact ends (lo, hi) of
    A = q(c), B = q'(c), C = q''(S); Taylor with Lagrange's remainder): q <= A_hi + max(B τ) + C_hi τ²/2,
    the upper end of B for τ >= 0 and the lower for τ <= 0, maximised in τ exactly (_quadratic_max), and
    -q likewise. The same computation as certificates/check/branch_max.py (_taylor_range)."""
    (a0, a1), (b0, b1), (c0, c1) = qc, qpc, qpp
    upper = _quadratic_max(a1, b0, b1, c1 / 2, left, right)
    lower = -_quadratic_max(-a0, -b1, -b0, -c0 / 2, left, right)
    return max(upper, -lower)


def _bound(model: _Model, box: Box, t_lo: fmpq, t_hi: fmpq, Y, centre: Configuration | None, parts=None):
    """(natural upper, centred upper, order) of |q| over the leaf, at the caller's precision (None: no bound):
    the centred bound is the smaller of the mean-value form q(c) + q'(S)(S - c) (order 1) and the Taylor
    form q(c) + q'(c)(S - c) + q''(S)(S - c)²/2 (order 2; (S - c)² = [0, max end distance²], x'(c) from
    the centre's box). With ``parts`` a list, the balls q(c), q'(S), q'(c), q''(S) are appended (hints; None
    for what was not bounded).

    The formulas are those of certificates/check/branch_max.py (_centred, _taylor), in the same order.
    """
    T = _interval(t_lo, t_hi)
    vals = box.to_arbs() + [T]
    num, den = model.nw(vals)
    if not (den > 0 or den < 0):
        return None, None, 1
    q = num / den
    natural = _upper_abs(q)
    if centre is None:
        return natural, None, 1
    tc = centre.t
    cvals = centre.box.to_arbs() + [arb(tc)]
    nc, wc = model.nw(cvals)
    if not (wc > 0 or wc < 0):
        return natural, None, 1
    qc = nc / wc
    flow = _velocity(model, vals, Y)
    if flow is None:
        return natural, None, 1
    ym, m, rho, v = flow
    dn, dw, qp = _slope(model, model.derivs(vals), v, q, den)
    first = _upper_abs(qc + qp * (T - arb(tc)))
    second, qpc, qpp = None, None, None
    at_centre = _velocity(model, cvals, Y)
    if at_centre is not None:
        qpc = _slope(model, model.derivs(cvals), at_centre[3], qc, wc)[2]
        qpp = _curvature(model, vals, ym, m, rho, v, q, dw, qp, den)
        if qpp is not None and qc.is_finite() and qpc.is_finite() and qpp.is_finite():
            second = _taylor_upper(arb_endpoints(qc), arb_endpoints(qpc), arb_endpoints(qpp), t_lo - tc, t_hi - tc)
    if parts is not None:
        parts += [qc, qp, qpc, qpp]
    if second is not None and (first is None or second < first):
        return natural, second, 2
    return natural, first, 1


def _leaf(model: _Model, piece: int, parent: Leaf, t_lo: fmpq, t_hi: fmpq, prec: int) -> Leaf | None:
    """A child of ``parent`` over [t_lo, t_hi] (inside it): contracted from the parent's box with the
    float inverse Jacobian at the (float) root at the centre t, with the mean-value form when that
    bound is the smaller. A fresh preconditioner keeps |I - Y J| of the order of the leaf's size, so
    that the mean-value form's error is O(h²)."""
    tc = dyadic_between(t_lo, t_hi)
    xc, ok = model.solve_float([float(v) for v in parent.box.midpoint()], float(tc))
    point = tuple(float_to_fmpq(float(v)) for v in xc) if ok else None
    Y = model.preconditioner(xc, float(tc)) if ok else None
    found = _contract(model, parent.box, t_lo, t_hi, Y, prec, point=point) if Y is not None else None
    if found is None:   # the float root may have jumped: the parent's own point and preconditioner
        found = _contract(model, parent.box, t_lo, t_hi, parent.preconditioner, prec, point=parent.point)
    if found is None:
        return None
    box, y, Y = found
    Y = tuple(tuple(r) for r in Y)
    centre = _configuration(model, box, piece, tc, prec, precond=Y)
    with workprec(prec):
        natural, centred, order = _bound(model, box, t_lo, t_hi, Y, centre)
    if centred is not None and (natural is None or centred < natural):
        return Leaf(piece, t_lo, t_hi, box, tuple(y), Y, centre, centred, order=order)
    return Leaf(piece, t_lo, t_hi, box, tuple(y), Y, None, natural)


def _piece_leaf(model: _Model, k: int, piece, prec: int) -> Leaf | None:
    """The branch piece itself as a leaf (its box already passes over its t interval), natural form."""
    Y = tuple(tuple(r) for r in piece.preconditioner)
    with workprec(prec):
        natural, _, _ = _bound(model, piece.box, piece.t_lo, piece.t_hi, Y, None)
    if natural is None:
        return None
    return Leaf(k, piece.t_lo, piece.t_hi, piece.box, tuple(piece.point), Y, None, natural)


# leaves predicted from the last one (a march over a leaf's interval) --------------------------------
MARCH_TRIES = 3              # tries per leaf of a march before a leaf above the target is kept anyway
MARCH_CHILDREN = 256         # a march's leaves are at least 1/MARCH_CHILDREN of its parent's width
RAD_TANGENT, RAD_ALL = 0.6, 0.05   # the predicted leaf box: x(c) ± (RAD_TANGENT |x'| h + RAD_ALL max|x'| h)


def _fast_leaf(model: _Model, piece: int, outer: Box, t_lo: fmpq, t_hi: fmpq, guess, prec: int) -> Leaf | None:
    """A leaf over [t_lo, t_hi] whose box is PREDICTED (not contracted) from the float root x(c) and
    tangent x'(c) = -Y F_t at the centre c: x(c) ± (3/4 |x'| h + h/10 max|x'| + ulps), inside ``outer``
    (a box holding x(t) for these t: the piece's or a parent leaf's), certified by one Krawczyk test
    (one epsilon-inflation at most); the centre box x(c) ± CENTRE_RADIUS by one point test with the same
    Y. Every float here is a hint: what the leaf claims is only what its Krawczyk tests certify (the
    checker re-runs them). None when a test fails (the caller then contracts from ``outer``)."""
    tc = dyadic_between(t_lo, t_hi)
    fc = float(tc)
    xc, inv = _newton_inverse(model, guess, fc)
    if xc is None:
        return None
    Y = tuple(tuple(r) for r in floats_to_fmpq_matrix(inv))
    dx = -matvec_float(inv, model.scalar.f_t(list(xc) + [fc]))
    if not np.all(np.isfinite(dx)):
        return None
    h = float(t_hi - t_lo)
    move = np.abs(dx) * h
    scale = 1.0 + np.abs(xc)
    rad = RAD_TANGENT * move + RAD_ALL * float(np.max(move)) + 2.0 ** -44 * scale
    y = tuple(float_to_fmpq(float(v)) for v in xc)
    box = Box(tuple(float_to_fmpq(float(v)) for v in xc - rad), tuple(float_to_fmpq(float(v)) for v in xc + rad))
    box = box.intersection(outer)
    if box is None or not box.contains_point(y):
        return None
    tb = _tbox(t_lo, t_hi)
    for attempt in range(2):
        K = krawczyk_image(model.system, box, y, Y, tb, prec)
        if not all(b.is_finite() for b in K):
            return None
        K = Box.from_arbs(K)
        if box.contains_interior(K):
            break
        if attempt:
            return None
        box = box.hull(K).inflate(fmpq(1, 4)).round_out(prec + 8).intersection(outer)
        if box is None or not box.contains_point(y):
            return None
    ct, cx, cy = tc, xc, y
    edge = _edge_centre(model, t_lo, t_hi, xc, dx)
    if edge is not None:   # the leaf ends the range where |q| is the larger: expand about that end
        ct, cx = edge
        cy = tuple(float_to_fmpq(float(v)) for v in cx)
        if not box.contains_point(cy):
            ct, cx, cy = tc, xc, y
    tight = _tight(model, box, cx, cy, Y, ct, prec) if prec <= 53 else None
    centre = None if tight is None else _centre_config(model, tight[0], piece, ct, cy, Y, prec)
    if centre is None:
        centre = _configuration(model, box, piece, ct, prec, precond=Y)
    parts: list = []
    with workprec(prec):
        natural, centred, order = _bound(model, box, t_lo, t_hi, Y, centre, parts)
    trend = None
    if parts and centre is not None and centre.lower is not None:
        qc, qp, qpc, qpp = parts
        sign = -1.0 if float(qc.mid()) < 0 else 1.0
        half = float(t_hi - centre.t)
        if order == 2:   # |q| ≈ |q(c)| + s (t - c) + κ (t - c)² ... with κ h²/2 the bound's Q⁺ h²/8
            slope = sign * (float(qpc.mid()) + float(qpp.mid()) * half)
            ends = arb_endpoints(qpp)
            kappa = max(float(ends[1]) if sign > 0 else -float(ends[0]), 0.0) / 4
        else:            # the mean-value form's q'(S) radius, about linear in h
            slope = sign * float(qp.mid())
            kappa = float(qp.rad()) / h
        q_end = float(centre.lower) + slope * half
        trend = _Trend(q_end, slope, kappa, xc + dx * float(t_hi - tc), dx, h, order == 2)
    if centred is not None and (natural is None or centred < natural):
        return Leaf(piece, t_lo, t_hi, box, y, Y, centre, centred, trend, order)
    return Leaf(piece, t_lo, t_hi, box, y, Y, None, natural, trend)


def _edge_centre(model: _Model, t_lo: fmpq, t_hi: fmpq, xc, dx):
    """(t, float root) of the leaf's end that is also an end of the bounded range, when the float |q| is
    larger there than at the leaf's other end (a maximum at the range's end: the Taylor form about that end
    bounds |q| by |q(end)| over a wide leaf, its linear term pointing down into the leaf); else None. A
    hint: any centre inside the leaf is valid."""
    ends = model.ends
    if ends is None or model.line is None or not (t_lo == ends[0] or t_hi == ends[1]):
        return None
    h = float(t_hi - t_lo)
    found = []
    for t, x0 in ((t_lo, xc - dx * (h / 2)), (t_hi, xc + dx * (h / 2))):
        x, ok = model.solve_float(x0, float(t))
        if not ok:
            return None
        found.append((t, x, model.q_float(x, float(t))))
    (ta, xa, qa), (tb, xb, qb) = found
    if t_lo == ends[0] and qa > qb:
        return ta, xa
    if t_hi == ends[1] and qb > qa:
        return tb, xb
    return None


def _newton_inverse(model: _Model, guess, t: float, iterations: int = 8):
    """Float Newton for x(t) from ``guess`` (predicted to second order by the last leaf), stopping once a
    step below 1e-9 relative has been applied (quadratic convergence leaves the error at the rounding
    level), and the float inverse Jacobian there (the leaf's preconditioner). (None, None) when it does
    not converge. Hints only; reproducible (parametric.ScalarSystem, hints.inverse_float)."""
    x, ok = model.scalar.newton(guess, t, iterations=iterations, tol=1e-9)
    if not ok or not np.all(np.isfinite(x)):
        return None, None
    inv = midpoint_inverse(model.scalar.jacobian(x, t))
    return (None, None) if inv is None else (x, inv)


def _centre_config(model: _Model, box: Box, piece: int, t: fmpq, y, Y, prec: int) -> Configuration:
    lower = None
    if model.line is not None:
        with workprec(prec):
            num, den = model.nw(box.to_arbs() + [arb(t)])
            lower = _lower_abs(num / den) if (den > 0 or den < 0) else fmpq(0)
    return Configuration(t, piece, box, tuple(y), Y, lower)


def _predict(trend: _Trend, target: float, room: float) -> float:
    """The width of the next leaf so that its mean-value bound |q(c)| + max(s, 0) h + κ h²/2 (s the
    slope of |q|) stays below ``target``: the root of κ h²/2 + s⁺ h = target - |q|, times 4/5,
    between h/8 and 3h of the last leaf's h, at most ``room``."""
    d = target - trend.q
    if not d > 0:
        return min(trend.h / 2, room)
    s = max(trend.slope, 0.0)
    k = max(trend.kappa, 0.0)
    h = 2 * d / (s + math.sqrt(s * s + 2 * k * d)) if s > 0 or k > 0 else 3 * trend.h
    if trend.scaling and k > 0:   # κ(h) = κ h / h_last: the root of s⁺ h + κ h³ / (2 h_last) = d, by bisection
        lo, hi = 0.0, 3 * trend.h
        for _ in range(40):
            mid = (lo + hi) / 2
            if s * mid + k * (mid * mid * mid) / (2 * trend.h) <= d:   # (no libm pow: reproducible)
                lo = mid
            else:
                hi = mid
        h = lo
    h = min(max(0.8 * h, trend.h / 8), 3 * trend.h)
    return min(h, room)


def _back(trend: _Trend) -> _Trend:
    """A leaf's trend moved from its end back to its start (for re-predicting a leaf of the same start)."""
    return dataclass_replace(trend, q=trend.q - trend.slope * trend.h, x=trend.x - trend.dx * trend.h)


def _march(model: _Model, parent: Leaf, target: float, prec: int, counts: dict, deadline: float = math.inf) -> list | None:
    """Re-cover ``parent``'s t interval by leaves left to right, each as wide as its predicted mean-value
    bound allows below ``target`` (|q| units; _predict), the first half of the parent when nothing is
    known. A leaf above the target is retried at the width its own data predict (at most MARCH_TRIES
    tries, each at most 7/10 of the last), then kept (the best-first loop splits it again). None when
    some stretch could not be certified at all."""
    a, b = parent.t_lo, parent.t_hi
    guess = np.array([float(v) for v in (parent.centre.point if parent.centre else parent.point)])
    h = float(b - a) / 2
    narrowest = float(b - a) / MARCH_CHILDREN   # a march is bounded work: finer leaves come from re-marching
    if parent.trend is not None:   # measured at the parent's end: moved back to its start
        start = _back(parent.trend)
        h = min(_predict(start, target, h), h)
        guess = start.x
    children = []
    tries = 0
    while a < b:
        if time.monotonic() > deadline:   # the rest in one leaf: the parent's box over [a, b] (natural form)
            with workprec(prec):
                natural, _, _ = _bound(model, parent.box, a, b, parent.preconditioner, None)
            if natural is None:
                return None
            children.append(Leaf(parent.piece, a, b, parent.box, parent.point, parent.preconditioner, None, natural))
            break
        room = float(b - a)
        h = max(h, narrowest)
        if h >= room * 0.8:
            t_hi = b
        else:
            t_hi = _round_dyadic(a + float_to_fmpq(h), 40, down=True)
            if not a < t_hi < b:
                t_hi = dyadic_between(a, b)
        counts["tries"] = counts.get("tries", 0) + 1
        leaf = _fast_leaf(model, parent.piece, parent.box, a, t_hi, guess, prec)
        if leaf is None:
            counts["contracted"] = counts.get("contracted", 0) + 1
            leaf = _leaf(model, parent.piece, parent, a, t_hi, prec)
        if leaf is None or leaf.upper is None:
            if t_hi - a < fmpq(1, 2 ** 50) * (1 + abs(a)):
                return None
            h = float(t_hi - a) / 2
            tries += 1
            continue
        tries += 1
        retry = None
        if float(leaf.upper) > target and tries < MARCH_TRIES and leaf.trend is not None and \
                t_hi - a > fmpq(1, 2 ** 48) * (1 + abs(a)):
            retry = min(_predict(_back(leaf.trend), target, room), 0.7 * float(t_hi - a))
        if retry is not None and max(retry, narrowest) < 0.99 * float(t_hi - a):   # (not the same leaf again)
            h = retry
            continue
        children.append(leaf)
        tries = 0
        a = t_hi
        if leaf.trend is not None:
            trend = leaf.trend
            guess = trend.x
            h = _predict(trend, target, float(b - a)) if a < b else h
        else:
            h = float(t_hi - leaf.t_lo)
            guess = np.array([float(v) for v in leaf.point])
    return children


# distances ------------------------------------------------------------------------------------
def _distance(q_bound: fmpq, n2: fmpq, up: bool) -> fmpq:
    """A dyadic d with d² n2 >= q² (up) or d² n2 <= q² (down), close to q / sqrt(n2)."""
    if q_bound == 0:
        return fmpq(0)
    with workprec(128):
        ends = arb_endpoints(arb(q_bound) / arb(n2).sqrt())
    d = _round_dyadic(ends[1] if up else ends[0], 64, down=not up)
    while (d * d * n2 < q_bound * q_bound) if up else (d * d * n2 > q_bound * q_bound):  # never in practice
        d = d * (1 + fmpq(1, 2 ** 60)) if up else d * (1 - fmpq(1, 2 ** 60))
    return max(d, fmpq(0))


# sampling and the witness ----------------------------------------------------------------------
def _samples(model: _Model, branch: BranchResult, count: int = 160):
    """Float samples (t, x, d, piece) at ``count`` + 1 equally spaced t along the branch: Newton from
    the box midpoint of the piece holding t (hints only)."""
    out = []
    span = branch.reached - branch.t0
    k = 0
    for i in range(count + 1):
        t = branch.t0 + span * fmpq(i, count)
        while branch.pieces[k].t_hi < t:
            k += 1
        x0 = [float(v) for v in branch.pieces[k].box.midpoint()]
        xs, ok = model.solve_float(x0, float(t))
        if ok and branch.pieces[k].box.inflate(fmpq(1, 2)).contains_point([float_to_fmpq(v) for v in xs]):
            out.append((float(t), xs, model.q_float(xs, float(t)), k))
    return out


def _polish(model: _Model, branch: BranchResult, t: float, x, k: int, h: float) -> tuple[float, int]:
    """Golden-section search for the argmax of the float distance on [t - h, t + h] (a hint)."""
    lo, hi = max(t - h, float(branch.t0)), min(t + h, float(branch.reached))
    g = (math.sqrt(5) - 1) / 2

    last = [np.asarray(x, dtype=float)]

    def f(s):   # Newton from the last solution (the search moves little)
        xs, ok = model.solve_float(last[0], s)
        if not ok:
            return -math.inf
        last[0] = xs
        return model.q_float(xs, s)

    a, b = lo + (1 - g) * (hi - lo), lo + g * (hi - lo)
    fa, fb = f(a), f(b)
    for _ in range(80):
        if fa >= fb:
            hi, b, fb = b, a, fa
            a = lo + (1 - g) * (hi - lo)
            fa = f(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = f(b)
        if hi - lo <= 1e-10 * (1 + abs(lo)):   # |t - t*| <= 1e-10: d(t*) - d(t) ~ d'' 1e-20, far below 1e-9 d
            break
    return (a + b) / 2, k


def _witness_at(model: _Model, branch: BranchResult, t: fmpq, prec: int) -> Configuration | None:
    for k, piece in enumerate(branch.pieces):
        if piece.t_lo <= t <= piece.t_hi:
            return _configuration(model, piece.box, k, t, prec)
    return None


def _best_witness(model: _Model, branch: BranchResult, prec: int) -> Configuration | None:
    """The certified configuration at the polished sampled argmax, cached per system, tracer, line and
    branch (the claims of a file ask for it several times: a hint check, the bound, the refutation)."""
    cache = model.system.__dict__.get("_witness_cache")
    if cache is None:
        cache = {}
        object.__setattr__(model.system, "_witness_cache", cache)
    key = (tuple(str(p) for p in model.tracer), model.line, prec, branch.t0, branch.reached,
           tuple((p.t_lo, p.t_hi, p.box) for p in branch.pieces))
    if key not in cache:
        if len(cache) > 32:
            cache.clear()
        cache[key] = _find_best_witness(model, branch, prec)
    return cache[key]


def _find_best_witness(model: _Model, branch: BranchResult, prec: int) -> Configuration | None:
    samples = _samples(model, branch)
    if not samples:
        return None
    i = max(range(len(samples)), key=lambda j: samples[j][2])
    t, x, _, k = samples[i]
    neighbours = [s[0] for s in samples[max(i - 1, 0):i + 2]]
    h = max(max(abs(s - t) for s in neighbours), 1e-12)
    t_star, _ = _polish(model, branch, t, x, k, h)
    t_star = min(max(t_star, float(branch.t0)), float(branch.reached))
    candidates = [_round_dyadic(float_to_fmpq(t_star), 53, down=True), float_to_fmpq(t)]
    found = [w for w in (_witness_at(model, branch, c, prec) for c in candidates) if w is not None]
    return max(found, key=lambda w: w.lower) if found else None


def _check_branch(branch: BranchResult, parameter: str) -> None:
    if not branch.pieces:
        raise InputError("the branch has no certified piece", field="branch")
    if branch.parameter != parameter:
        raise InputError(f"the branch is over {branch.parameter!r}, not {parameter!r}", field="parameter")


# the public functions -------------------------------------------------------------------------
@in_round_to_nearest
def max_deviation(system: PolySystem, parameter: str, branch: BranchResult, tracer, line, *,
                  rtol=RTOL, atol=ATOL, prec: int = 53, seconds: float = 60.0,
                  stop_above=None) -> DeviationResult:
    """Certified enclosure [lo, hi] of max over t in [branch.t0, branch.reached] of the tracer's distance
    to ``line``, refined until hi - lo <= max(atol, rtol * hi) (``converged``) or the time budget ends.

    ``stop_above`` (a rational, e.g. a claim's tolerance; 0 for an exact claim): stop as soon as
    lo > stop_above (a refutation; hi may then be None) or hi <= stop_above. Bounds are valid either way.
    """
    check_prec(prec)
    _check_branch(branch, parameter)
    model = _Model(system, parameter, tracer, line)
    rtol, atol = to_fmpq(rtol), to_fmpq(atol)
    if stop_above is not None:
        return _max_deviation(model, branch, rtol, atol, prec, seconds, to_fmpq(stop_above))
    # without stop_above the result depends only on these data: claims that ask again (a tolerance claim
    # and its tighter twin, on one chain part) share one converged refinement (whatever time budget it had)
    cache = system.__dict__.get("_deviation_cache")
    if cache is None:
        cache = {}
        object.__setattr__(system, "_deviation_cache", cache)
    key = (tuple(str(p) for p in model.tracer), model.line, prec, rtol, atol, branch.t0, branch.reached,
           tuple((p.t_lo, p.t_hi, p.box) for p in branch.pieces))
    result = cache.get(key)
    if result is None:
        result = _max_deviation(model, branch, rtol, atol, prec, seconds, None)
        if result.converged:
            if len(cache) > 32:
                cache.clear()
            cache[key] = result
    return result


def _max_deviation(model: _Model, branch: BranchResult, rtol: fmpq, atol: fmpq, prec: int, seconds: float,
                   stop: fmpq | None) -> DeviationResult:
    model.ends = (branch.t0, branch.reached)
    began = time.monotonic()
    result = DeviationResult(branch, model.tracer, model.line, fmpq(0), None, prec=prec)
    best = _best_witness(model, branch, prec)
    lo_q = fmpq(0)
    if best is not None:
        result.witnesses = [best]
        result.argmax = best.t
        lo_q = best.lower

    def finish(reason=None):
        result.lo = _distance(lo_q, model.n2, up=False)
        result.seconds = time.monotonic() - began
        result.reason = reason
        return result

    if stop is not None and _distance(lo_q, model.n2, up=False) > stop:
        return finish()
    heap, counter = [], 0
    root_n2 = math.sqrt(float(model.n2))   # a hint (the target of the leaves' widths)
    for k, piece in enumerate(branch.pieces):
        leaf = _piece_leaf(model, k, piece, prec)
        if leaf is None:
            return finish(f"the tracer's W is not shown non-zero on branch piece {k}")
        heap.append((-leaf.upper, counter, leaf))
        counter += 1
    heapq.heapify(heap)
    stuck = set()
    while True:
        hi_q = -heap[0][0]
        hi, lo = _distance(hi_q, model.n2, up=True), _distance(lo_q, model.n2, up=False)
        if hi - lo <= max(atol, rtol * hi):
            result.converged = True
            break
        if stop is not None and (lo > stop or hi <= stop):
            break
        if time.monotonic() - began > seconds:
            result.reason = "time budget exhausted"
            break
        _, ident, leaf = heapq.heappop(heap)
        tick("deviation", counter)
        lo_f = float(lo_q)
        target = lo_f + 0.98 * max(float(atol) * root_n2, float(rtol) * lo_f)
        if stop is not None:
            target = max(target, float(stop) * root_n2 * (1 - 1e-12))
        children = None if ident in stuck else _march(model, leaf, target, prec, result.counts, began + seconds)
        if children is None or any(c.upper is None for c in children) or ident in stuck:
            heapq.heappush(heap, (-leaf.upper, ident, leaf))
            result.reason = "a leaf could not be split (precision floor or singular configuration)"
            break
        for c in children:
            if c.centre is not None and c.centre.lower is not None and c.centre.lower > lo_q:
                lo_q = c.centre.lower
                result.witnesses = [c.centre]
                result.argmax = c.centre.t
            heapq.heappush(heap, (-c.upper, counter, c))
            if c.upper >= leaf.upper and c.t_hi - c.t_lo < fmpq(1, 2 ** 50) * (1 + abs(c.t_lo)):
                stuck.add(counter)
            counter += 1
    result.leaves = sorted((item[2] for item in heap), key=lambda leaf: leaf.t_lo)
    result.hi = _distance(max(leaf.upper for leaf in result.leaves), model.n2, up=True)
    finish(result.reason)
    return result


@in_round_to_nearest
def deviation_witness(system: PolySystem, parameter: str, branch: BranchResult, tracer, line, *,
                      prec: int = 53) -> DeviationResult:
    """A lower bound only: one certified configuration at the (polished) sampled argmax; hi is None.

    lo > 0 refutes an exact straight-line claim; lo > tolerance refutes a tolerance claim.
    """
    check_prec(prec)
    _check_branch(branch, parameter)
    began = time.monotonic()
    model = _Model(system, parameter, tracer, line)
    best = _best_witness(model, branch, prec)
    lo_q = fmpq(0) if best is None else best.lower
    return DeviationResult(branch, model.tracer, model.line, _distance(lo_q, model.n2, up=False), None,
                           witnesses=[] if best is None else [best], prec=prec,
                           seconds=time.monotonic() - began, argmax=None if best is None else best.t,
                           reason=None if best is not None else "no certified configuration")


@in_round_to_nearest
def noncollinear_witnesses(system: PolySystem, parameter: str, branch: BranchResult, tracer, *,
                           prec: int = 53) -> DeviationResult | None:
    """Three certified configurations whose tracer points are certainly not collinear (the determinant
    of the homogeneous points [X, Y, W] excludes 0, every W excludes 0): the tracer is on no line.

    None when no such triple was found among the samples (undecided, not a proof of straightness).
    """
    check_prec(prec)
    _check_branch(branch, parameter)
    began = time.monotonic()
    model = _Model(system, parameter, tracer, None)
    pts = []
    for k, piece in enumerate(branch.pieces):
        x = np.array([float(v) for v in piece.box.midpoint()])
        for i in range(5):
            t = float(piece.t_lo + (piece.t_hi - piece.t_lo) * fmpq(i, 4))
            xs, ok = model.solve_float(x, t)
            if ok:
                x = xs
                X, Y, W = model.xyw_float(np.concatenate([xs, [t]]))
                pts.append((t, k, (X / W, Y / W)))
    if len(pts) < 3:
        return None
    first, last = pts[0], pts[-1]
    (x1, y1), (x2, y2) = first[2], last[2]

    def area(p):
        return abs((x2 - x1) * (p[2][1] - y1) - (y2 - y1) * (p[2][0] - x1))

    middle = max(pts[1:-1], key=area, default=None)
    if middle is None or area(middle) == 0:
        return None
    configs = []
    for t, k, _ in (first, middle, last):
        tq = _round_dyadic(float_to_fmpq(t), 53, down=True)
        piece = branch.pieces[k]
        tq = min(max(tq, piece.t_lo), piece.t_hi)
        c = _configuration(model, piece.box, k, tq, prec)
        if c is None:
            return None
        configs.append(c)
    with workprec(prec):
        rows = [model.xyw(c.box.to_arbs() + [arb(c.t)]) for c in configs]
        if not all(r[2] > 0 or r[2] < 0 for r in rows):
            return None
        det = arb_mat([list(r) for r in rows]).det()
        if not (det > 0 or det < 0):
            return None
    return DeviationResult(branch, model.tracer, None, None, None, witnesses=configs, converged=True, prec=prec,
                           seconds=time.monotonic() - began)


# the certificate -----------------------------------------------------------------------------
def branch_max_certificate(result: DeviationResult, claim: dict | None, verdict: str, prov: dict,
                           whole: BranchResult | None = None) -> dict:
    """Kind ``branch-max``: the branch (kind branch's data), the tracer, the line, the bound, the leaves
    and the witnesses (certificates/check/ re-verifies every one). With ``line`` None: the three
    non-collinear witnesses. ``claim["tolerance"]`` (a rational text), when present, must agree with
    the verdict: PROVED needs hi <= tolerance, REFUTED lo > tolerance.

    ``data.range`` is the t range the bound is about: ``result.branch``'s. With ``whole`` (the branch
    that ``result.branch`` was clipped from, e.g. the chain from a linkage's assembled start), the
    certificate holds the whole chain and the leaves and witnesses refer to its pieces."""
    from ..solve.proofs import _box, _document, _matrix, _point, _q, branch_certificate
    from ..solve.proofs import check_prec as cert_prec

    if result.line is not None and (claim or {}).get("tolerance") is not None:
        tol = to_fmpq(_fraction(claim["tolerance"]))
        if (verdict == "PROVED" and (result.hi is None or result.hi > tol)) or \
                (verdict == "REFUTED" and not result.lo > tol):
            raise ValueError(f"verdict {verdict} does not follow from [{result.lo}, {result.hi}] and tolerance {tol}")
    part = result.branch
    chain = whole if whole is not None else part
    offset = 0
    if whole is not None:   # the clipped pieces are whole's pieces from ``offset`` on, in order
        offset = next(k for k, p in enumerate(whole.pieces) if p.t_hi > part.t0)
        for k, p in enumerate(part.pieces):
            q = whole.pieces[offset + k]
            if not (q.t_lo <= p.t_lo and p.t_hi <= q.t_hi and q.box == p.box):
                raise ValueError("result.branch is not a clipping of ``whole``")
    branch_data = branch_certificate(chain, None, "PROVED", prov)["data"]
    system = chain.system
    texts = [poly_text(p, system.names) for p in result.tracer]

    def config(c: Configuration) -> dict:
        return {"t": _q(c.t), "piece": c.piece + offset, "box": _box(c.box), "point": _point(c.point),
                "preconditioner": _matrix(c.preconditioner)}

    leaves = []
    if result.line is not None and result.hi is not None:
        for leaf in result.leaves:
            centre = _centre_data(leaf, _q, _box, _point)
            leaves.append({"piece": leaf.piece + offset, "t": [_q(leaf.t_lo), _q(leaf.t_hi)], "box": _box(leaf.box),
                           "point": _point(leaf.point), "preconditioner": _matrix(leaf.preconditioner),
                           "centre": centre})
    data = {"prec": cert_prec(result.prec), "branch": branch_data, "range": [_q(part.t0), _q(part.reached)],
            "tracer": texts,
            "line": None if result.line is None else [_q(v) for v in result.line],
            "bound": None if result.line is None else [_q(result.lo), None if result.hi is None else _q(result.hi)],
            "pieces": leaves, "witnesses": [config(c) for c in result.witnesses]}
    method = {"name": "branch-and-bound over t",
              "steps": "re-certified parametric Krawczyk sub-pieces; natural and mean-value forms in t "
                       "(dx/dt = -J^-1 F_t enclosed); Krawczyk witnesses"}
    return _document("branch-max", claim, verdict, system, method, data, prov)


def _centre_data(leaf: Leaf, _q, _box, _point) -> dict | None:
    """A leaf's ``centre`` object: t, box, point, and ``order`` 2 when its bound is the Taylor form."""
    if leaf.centre is None:
        return None
    out = {"t": _q(leaf.centre.t), "box": _box(leaf.centre.box), "point": _point(leaf.centre.point)}
    if leaf.order == 2:
        out["order"] = 2
    return out


def _fraction(value):
    from fractions import Fraction

    return Fraction(value) if isinstance(value, str) else value



# chains of chart segments ------------------------------------------------------------------------
@dataclass
class ChainDeviation:
    """The maximum distance over a stretch of a chain of chart segments (verify/linkages/model.py, "Charts"):
    ``parts`` [(segment index, DeviationResult over that segment's part, in its chart)], combined: lo the
    largest lower bound, hi the largest upper bound (None if some part has none), ``witnesses``
    [(segment index, Configuration)] of the part that shows lo (or the three non-collinear ones)."""

    parts: list
    line: tuple | None
    lo: fmpq | None
    hi: fmpq | None
    witnesses: list = field(default_factory=list)
    converged: bool = False
    reason: str | None = None
    argmax: tuple | None = None

    @classmethod
    def of(cls, parts: list, line, rtol=RTOL, atol=ATOL, complete: bool = True) -> "ChainDeviation":
        """Combined; ``complete`` False when some part of the stretch was not bounded (then hi is None)."""
        if line is None:   # non-collinear witnesses (one part)
            (s, r), = parts
            return cls(parts, None, None, None, [(s, c) for c in r.witnesses], True)
        lo = max(r.lo for _, r in parts)
        his = [r.hi for _, r in parts]
        hi = None if not complete or any(h is None for h in his) else max(his)
        best_s, best = max(parts, key=lambda item: item[1].lo)
        converged = hi is not None and hi - lo <= max(to_fmpq(atol), to_fmpq(rtol) * hi)
        reason = next((r.reason for _, r in parts if r.reason), None)
        argmax = None if best.argmax is None else (best_s, best.argmax)
        return cls(parts, line, lo, hi, [(best_s, c) for c in best.witnesses], converged, reason, argmax)


def chain_deviation_witness(parts: list, line) -> ChainDeviation:
    """``deviation_witness`` on every part [(segment index, clipped branch, tracer in its chart)]."""
    results = [(s, deviation_witness(br.system, br.parameter, br, tracer, line)) for s, br, tracer in parts]
    return ChainDeviation.of(results, line)


def chain_max_deviation(parts: list, line, *, rtol=RTOL, atol=ATOL, prec: int = 53, seconds: float = 60.0,
                        stop_above=None) -> ChainDeviation:
    """``max_deviation`` over every part [(segment index, clipped branch, tracer in its chart)], combined
    (ChainDeviation). The parts are refined in the order of their sampled maxima, each to a gap of
    max(atol, rtol·(the best lower bound so far)): the combined gap hi - lo is then at most
    max(atol, rtol·hi). With ``stop_above``: stop at the first part whose lower bound exceeds it."""
    began = time.monotonic()
    quick = {s: deviation_witness(br.system, br.parameter, br, tracer, line).lo for s, br, tracer in parts}
    order = sorted(parts, key=lambda item: -quick[item[0]])
    best_lo = fmpq(0)
    stop = None if stop_above is None else to_fmpq(stop_above)
    results = []
    for s, br, tracer in order:
        left = max(seconds - (time.monotonic() - began), 0.5)
        r = max_deviation(br.system, br.parameter, br, tracer, line, rtol=rtol,
                          atol=max(to_fmpq(atol), to_fmpq(rtol) * best_lo), prec=prec, seconds=left,
                          stop_above=stop_above)
        results.append((s, r))
        best_lo = max(best_lo, r.lo)
        if stop is not None and r.lo > stop:
            break
    complete = len(results) == len(parts)
    if not complete:   # the stretch is then the processed parts only if they are contiguous: keep the best
        results = [max(results, key=lambda item: item[1].lo)]
    results.sort(key=lambda item: item[0])
    return ChainDeviation.of(results, line, rtol, atol, complete)


def chain_branch_max_certificate(result: ChainDeviation, chain, tracer, claim: dict, verdict: str,
                                 prov: dict) -> dict:
    """Kind ``branch-max`` over a chain (certificates/check/branch_max.py, chained data): ``data.branch`` the
    whole chain (model.chain_data), ``data.range`` the stretch [[segment, t], [segment, t]] the bound is
    about (the parts' union), ``data.tracer`` the tracer in the τ chart (the checker rebuilds the σ chart's),
    leaves and witnesses naming their segment and piece."""
    from ..solve.proofs import _box, _document, _matrix, _point, _q
    from ..solve.proofs import check_prec as cert_prec
    from .model import chain_data

    if result.line is not None and (claim or {}).get("tolerance") is not None:
        tol = to_fmpq(_fraction(claim["tolerance"]))
        if (verdict == "PROVED" and (result.hi is None or result.hi > tol)) or \
                (verdict == "REFUTED" and not result.lo > tol):
            raise ValueError(f"verdict {verdict} does not follow from [{result.lo}, {result.hi}] and tolerance {tol}")
    offsets = {}
    for s, r in result.parts:   # each part's pieces are segment s's pieces from an offset on, clipped
        whole = chain.segments[s].branch
        offsets[s] = next(k for k, p in enumerate(whole.pieces) if p.t_hi > r.branch.t0)
        for k, p in enumerate(r.branch.pieces):
            q = whole.pieces[offsets[s] + k]
            if not (q.t_lo <= p.t_lo and p.t_hi <= q.t_hi and q.box == p.box):
                raise ValueError("a part is not a clipping of its chain segment")
    prec = max(r.prec for _, r in result.parts)
    X, Y, W = _tracer_polys(tracer)
    names = list(X.context().names())

    def config(s: int, c: Configuration) -> dict:
        return {"segment": s, "t": _q(c.t), "piece": c.piece + offsets[s], "box": _box(c.box),
                "point": _point(c.point), "preconditioner": _matrix(c.preconditioner)}

    leaves = []
    if result.line is not None and result.hi is not None:
        for s, r in result.parts:
            for leaf in r.leaves:
                centre = _centre_data(leaf, _q, _box, _point)
                leaves.append({"segment": s, "piece": leaf.piece + offsets[s], "t": [_q(leaf.t_lo), _q(leaf.t_hi)],
                               "box": _box(leaf.box), "point": _point(leaf.point),
                               "preconditioner": _matrix(leaf.preconditioner), "centre": centre})
    (s0, r0), (s1, r1) = result.parts[0], result.parts[-1]
    data = {"prec": cert_prec(prec), "branch": chain_data(chain),
            "range": [[s0, _q(r0.branch.t0)], [s1, _q(r1.branch.reached)]],
            "tracer": [poly_text(p, names) for p in (X, Y, W)],
            "line": None if result.line is None else [_q(v) for v in result.line],
            "bound": None if result.line is None else [_q(result.lo), None if result.hi is None else _q(result.hi)],
            "pieces": leaves, "witnesses": [config(s, c) for s, c in result.witnesses]}
    method = {"name": "branch-and-bound over t, along a chain of chart segments",
              "steps": "per chart segment: re-certified parametric Krawczyk sub-pieces; natural and mean-value "
                       "forms in t (dx/dt = -J^-1 F_t enclosed); Krawczyk witnesses"}
    return _document("branch-max", claim, verdict, chain.tau_model.system, method, data, prov)
