"""The critical clearance as a critical value: a Krawczyk-certified saddle of max_i |d_i - l_i| / k_i.

Δ* (the smallest Δ at which the regions of S_Δ around two FK poses merge) is a mountain-pass value of
f(x, y, θ) = max_i f_i, f_i = |d_i - l_i| / k_i: where the regions first touch, some legs A are active
(f_i = Δ, with sign σ_i = sign(d_i - l_i): the outer or the inner circle of annulus i) and 0 lies in the
convex hull of their gradients (Clarke stationarity of a max of smooth functions): Σ_{i∈A} μ_i ∇f_i = 0,
μ_i >= 0. With h_i = d_i² (a polynomial in x, y, c, s), ∇f_i = σ_i ∇h_i / (2 d_i k_i), so in the pose
gradient G_i = (∂h_i/∂x, ∂h_i/∂y, -s ∂h_i/∂c + c ∂h_i/∂s) (θ-derivative on c² + s² = 1) the condition is

    h_i - (l_i + σ_i k_i Δ)² = 0   (i ∈ A),     Σ_{i∈A} ν_i G_i = 0,     c² + s² - 1 = 0,

with ν_i = μ_i σ_i / (2 d_i k_i) (so sign ν_i = σ_i), normalised by ν_a = σ_a for the first active leg a.
Unknowns x, y, c, s, D = Δ/L, the other ν_i and the radical unknowns r_m (with r_m² = m): a square system
for |A| = 2 or 3. A certified root (Krawczyk) whose multipliers have the signs σ_i and whose inactive legs
satisfy f_j < Δ strictly is a critical point of f with critical value Δ_c (enclosed to ~1e-15 relative,
more with precision). That it is THE mountain pass (Δ* = Δ_c) is not part of any certificate: the
certified bracket [Δ_lo, Δ_hi] of the two decisions is, and Δ_c is reported when it lies inside it.

The hint comes from a deterministic grid minimax (:func:`grid_minimax`): f on a grid over the
reachable part of the workspace (cos, sin of the grid angles from Arb; numpy elementwise + - * sqrt
only), the smallest grid level at which the two FK cells are in one 26-connected component (periodic in
θ; scipy.ndimage.label, integer labelling), and the cell that joins them.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations

import numpy as np
from flint import arb, fmpq

from ..arith.polynomial import PolySystem
from ..arith.precision import workprec
from ..arith.radicals import lift as lift_surd
from ..arith.radicals import radical_equation, radical_name
from ..solve.hints import solve_float, sum_in_order
from ..solve.krawczyk import certify_root
from .model import Robot

__all__ = ["Saddle", "GridEstimate", "grid_minimax", "find_saddle", "leg_functions"]


@dataclass(frozen=True)
class GridEstimate:
    value: float                 # the grid's minimax level (design units)
    pose: tuple                  # (x, y, θ) of the joining cell (design units)
    signs: tuple                 # sign(d_i - l_i) at that cell
    levels: tuple                # f_i at that cell


@dataclass(frozen=True)
class Saddle:
    """A certified critical point: Δ_c enclosed in ``value`` (design units), the pose, active legs, signs."""

    value: tuple                 # (lo, hi) Fractions enclosing Δ_c
    pose: dict                   # x, y (design units) and θ enclosures, as (lo, hi) Fractions / arb
    active: tuple                # active legs (0-based)
    signs: tuple                 # σ_i of the active legs: +1 outer circle (d_i = l_i + k_i Δ), -1 inner
    multipliers: tuple           # enclosures (lo, hi) of ν_i of the active legs (sign ν_i = σ_i certified)
    point: tuple                 # rational midpoint (x/L, y/L, c, s)
    prec: int


def _floats(robot: Robot):
    P = [(float(px), float(py)) for px, py in robot.platform]
    B = [(float(leg.base[0]), float(leg.base[1])) for leg in robot.legs]
    L = [float(leg.length) for leg in robot.legs]
    K = [float(leg.clearance_factor) for leg in robot.legs]
    return P, B, L, K


def _cos_sin_grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """cos, sin of θ = π(-1 + 2j/n), j < n, rounded from Arb (identical on every machine)."""
    cs, sn = [], []
    with workprec(64):
        for j in range(n):
            u = arb(fmpq(-n + 2 * j, n))
            cs.append(float(u.cos_pi().mid()))
            sn.append(float(u.sin_pi().mid()))
    return np.array(cs), np.array(sn)


def leg_functions(robot: Robot, x, y, c, s) -> list:
    """f_i = |d_i - l_i| / k_i and the signed d_i - l_i over numpy arrays (floats: hints and plots only)."""
    P, B, L, K = _floats(robot)
    out = []
    for (px, py), (bx, by), l, k in zip(P, B, L, K):
        ex = x + c * px - s * py - bx
        ey = y + s * px + c * py - by
        dev = np.sqrt(ex * ex + ey * ey) - l
        out.append((np.abs(dev) / k if k > 0 else np.where(dev == 0, 0.0, np.inf), dev))
    return out


def grid_minimax(robot: Robot, poses: list, n_xy: int = 48, n_theta: int = 96, rounds: int = 4) -> GridEstimate | None:
    """The grid estimate of Δ* between two FK poses (module docstring); None if the grid cannot join them.
    Each round re-grids the bounding box of the cells with f <= 2·(the last level) (x, y only; θ stays the
    whole circle), so the grid ends at the scale of the clearance space near Δ*."""
    P, B, L, K = _floats(robot)
    # the reachable platform origins: platform point i within l_i + l_i of its base, intersected
    reach = [(l + l + (px * px + py * py) ** 0.5) for (px, py), l in zip(P, L)]
    x0 = max(float(robot.x_range[0]), max(b[0] - r for b, r in zip(B, reach)))
    x1 = min(float(robot.x_range[1]), min(b[0] + r for b, r in zip(B, reach)))
    y0 = max(float(robot.y_range[0]), max(b[1] - r for b, r in zip(B, reach)))
    y1 = min(float(robot.y_range[1]), min(b[1] + r for b, r in zip(B, reach)))
    if not (x0 < x1 and y0 < y1):
        return None
    estimate = None
    for _ in range(rounds):
        got = _grid_round(robot, poses, (x0, x1, y0, y1), n_xy, n_theta)
        if got is None:
            return estimate
        estimate, box = got
        x0, x1, y0, y1 = box
    return estimate


def _grid_round(robot, poses, box, n_xy, n_theta):
    from scipy import ndimage

    x0, x1, y0, y1 = box
    xs = x0 + (x1 - x0) * (np.arange(n_xy) + 0.5) / n_xy
    ys = y0 + (y1 - y0) * (np.arange(n_xy) + 0.5) / n_xy
    cs, sn = _cos_sin_grid(n_theta)
    X, Y, C = np.meshgrid(xs, ys, cs, indexing="ij")
    _, _, S = np.meshgrid(xs, ys, sn, indexing="ij")
    legs = leg_functions(robot, X, Y, C, S)
    f = np.maximum(np.maximum(legs[0][0], legs[1][0]), legs[2][0])
    cells = []
    for x, y, th in poses:
        i = int(np.clip(np.floor((x - x0) / (x1 - x0) * n_xy), 0, n_xy - 1))
        j = int(np.clip(np.floor((y - y0) / (y1 - y0) * n_xy), 0, n_xy - 1))
        u = th / np.pi
        k = int(np.floor((u + 1) / 2 * n_theta + 0.5)) % n_theta
        cells.append((i, j, k))
    structure = np.ones((3, 3, 3), dtype=bool)

    def joined(level: float) -> bool:
        mask = f <= level
        for cell in cells:
            mask[cell] = True
        labels, count = ndimage.label(mask, structure=structure)
        parent = list(range(count + 1))

        def root(a):
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a

        first, last = labels[:, :, 0], labels[:, :, -1]   # θ periodic: the last slice touches the first
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                a = first[max(di, 0):n_xy + min(di, 0), max(dj, 0):n_xy + min(dj, 0)]
                b = last[max(-di, 0):n_xy + min(-di, 0), max(-dj, 0):n_xy + min(-dj, 0)]
                both = (a > 0) & (b > 0)
                for p, q in set(zip(a[both].tolist(), b[both].tolist())):
                    parent[root(p)] = root(q)
        return root(int(labels[cells[0]])) == root(int(labels[cells[1]]))

    values = np.unique(f[np.isfinite(f)])
    lo, hi = 0, len(values) - 1
    if not joined(float(values[hi])):
        return None
    while lo < hi:
        mid = (lo + hi) // 2
        if joined(float(values[mid])):
            hi = mid
        else:
            lo = mid + 1
    level = float(values[lo])
    where = np.argwhere(f == level)[0]
    i, j, k = (int(v) for v in where)
    signs = tuple(1 if legs[m][1][i, j, k] >= 0 else -1 for m in range(3))
    levels = tuple(float(legs[m][0][i, j, k]) for m in range(3))
    theta = float(np.pi) * (-1 + 2 * k / n_theta)
    near = np.argwhere((f <= 2 * level).any(axis=2))
    hx, hy = (x1 - x0) / n_xy, (y1 - y0) / n_xy
    nbox = (x0 + hx * (near[:, 0].min() - 1), x0 + hx * (near[:, 0].max() + 2),
            y0 + hy * (near[:, 1].min() - 1), y0 + hy * (near[:, 1].max() + 2))
    return GridEstimate(level, (float(xs[i]), float(ys[j]), theta), signs, levels), nbox


def critical_system(robot: Robot, scale: Fraction, active: tuple, signs: tuple) -> PolySystem:
    """The critical-point system of the module docstring for active legs ``active`` with signs ``signs``."""
    from ..arith.numbers import Surd
    from ..arith.radicals import radicands

    inv = Surd.rational(Fraction(1) / Fraction(scale))
    values = robot.lengths() + [leg.clearance_factor for leg in robot.legs]
    values += [leg.length * leg.length for leg in robot.legs]
    rads = radicands(values)
    nus = [f"nu{i}" for i in active[1:]]
    names = ["x", "y", "c", "s", "D"] + nus + [radical_name(m) for m in rads]
    ctx = PolySystem.make_context(names)
    gens = ctx.gens()
    x, y, c, s, D = gens[:5]
    nu = dict(zip(active[1:], gens[5:5 + len(nus)]))
    nu[active[0]] = ctx.constant(signs[0])
    offset = 5 + len(nus)
    root_of = {m: gens[offset + k] for k, m in enumerate(rads)}

    def lift(v):
        return lift_surd(v * inv, ctx, root_of)

    equations = []
    grad = [ctx.constant(0)] * 3
    for i, sigma in zip(active, signs):
        (px, py), leg = robot.platform[i], robot.legs[i]
        bx, by = leg.base
        ex = x + c * lift(px) - s * lift(py) - lift(bx)
        ey = y + s * lift(px) + c * lift(py) - lift(by)
        h = ex * ex + ey * ey
        target = lift(leg.length) + sigma * D * lift_surd(leg.clearance_factor, ctx, root_of)
        equations.append(h - target * target)
        gx, gy = h.derivative("x"), h.derivative("y")
        gt = -s * h.derivative("c") + c * h.derivative("s")
        for k, g in enumerate((gx, gy, gt)):
            grad[k] = grad[k] + nu[i] * g
    equations += grad
    equations.append(c * c + s * s - 1)
    equations = [_reduce_at(eq, rads, offset) for eq in equations]
    equations += [radical_equation(m, root_of[m]) for m in rads]
    return PolySystem.from_polys(equations, names)


def _reduce_at(poly, rads, offset):
    """``poly`` modulo r_m² = m for radical unknowns starting at index ``offset``."""
    reduced = {}
    for exps, coeff in poly.terms():
        exps = [int(e) for e in exps]
        for k, m in enumerate(rads):
            e = exps[offset + k]
            coeff *= fmpq(m) ** (e // 2)
            exps[offset + k] = e % 2
        key = tuple(exps)
        reduced[key] = reduced.get(key, fmpq(0)) + coeff
    return poly.context().from_dict({e: q for e, q in reduced.items() if q != 0})


def _nu_hint(robot: Robot, scale: float, hint, active, signs):
    """Least-squares multipliers ν (ν_a = σ_a) from the gradients at the hint (floats, deterministic solve)."""
    x, y, c, s = hint
    P, B, L, K = _floats(robot)
    G = []
    for i in active:
        px, py = P[i][0] / scale, P[i][1] / scale
        bx, by = B[i][0] / scale, B[i][1] / scale
        ex = x + c * px - s * py - bx
        ey = y + s * px + c * py - by
        # h = ex² + ey²: ∂/∂x = 2ex, ∂/∂y = 2ey, ∂/∂θ = 2ex(-s px - c py) + 2ey(c px - s py)
        G.append((2 * ex, 2 * ey, 2 * ex * (-s * px - c * py) + 2 * ey * (c * px - s * py)))
    a = G[0]
    rest = G[1:]
    rhs = [-signs[0] * v for v in a]
    # normal equations M ν = r, M = Rᵀ R, r = Rᵀ rhs (explicit loops: fixed order)
    m = len(rest)
    M = [[sum_in_order(rest[p][k] * rest[q][k] for k in range(3)) for q in range(m)] for p in range(m)]
    r = [sum_in_order(rest[p][k] * rhs[k] for k in range(3)) for p in range(m)]
    sol = solve_float(np.array(M), np.array(r))
    return None if sol is None else [float(v) for v in sol]


def find_saddle(robot: Robot, scale: Fraction, estimate: GridEstimate, prec: int = 53) -> Saddle | None:
    """Certify a critical point near the grid estimate: the candidates are the 3-leg system and the 2-leg
    systems of the legs nearest to active, with the signs of the estimate; the first certified root whose
    multiplier signs and inactive legs check, nearest in value to the estimate, is returned."""
    L = float(scale)
    x, y, th = estimate.pose
    with workprec(64):
        u = arb(fmpq(*_ratio(th / float(np.pi))))
        c0, s0 = float(u.cos_pi().mid()), float(u.sin_pi().mid())
    hint = (x / L, y / L, c0, s0)
    order = sorted(range(3), key=lambda i: -estimate.levels[i])
    candidates = [tuple(range(3))] + [tuple(sorted(p)) for p in combinations(order, 2)]
    best = None
    for active in candidates:
        signs = tuple(estimate.signs[i] for i in active)
        system = critical_system(robot, scale, active, signs)
        nus = _nu_hint(robot, L, hint, active, signs)
        if nus is None:
            continue
        rads = [int(n[4:]) for n in system.variables if n.startswith("sqrt")]
        start = list(hint) + [estimate.value / L] + nus + [float(np.sqrt(m)) for m in rads]
        root = certify_root(system, start, prec=prec)
        if getattr(root.status, "name", str(root.status)) != "CERTIFIED":
            continue
        saddle = _accept(robot, scale, system, root, active, signs)
        if saddle is None:
            continue
        mid = float((saddle.value[0] + saddle.value[1]) / 2)
        if abs(mid - estimate.value) > 0.5 * estimate.value:
            continue
        if best is None or abs(mid - estimate.value) < abs(float(best.value[0]) - estimate.value):
            best = saddle
    return best


def _ratio(v: float) -> tuple[int, int]:
    q = Fraction(v).limit_denominator(1 << 40)
    return q.numerator, q.denominator


def _frac(q: fmpq) -> Fraction:
    return Fraction(int(q.p), int(q.q))


def _accept(robot, scale, system, root, active, signs) -> Saddle | None:
    """Check the multiplier signs and the strict inactivity of the other legs on the certified enclosure."""
    E = root.enclosure
    Lq = Fraction(scale)
    lo = [_frac(v) for v in E.lo]
    hi = [_frac(v) for v in E.hi]
    D = (lo[4] * Lq, hi[4] * Lq)
    if not D[0] > 0:
        return None
    multipliers = [(Fraction(signs[0]), Fraction(signs[0]))]
    for k, sigma in enumerate(signs[1:]):
        a, b = lo[5 + k], hi[5 + k]
        if not ((sigma > 0 and a > 0) or (sigma < 0 and b < 0)):
            return None
        multipliers.append((a, b))
    with workprec(max(root.prec, 64) + 64):
        balls = E.to_arbs()
        x, y, c, s, Dball = balls[:5]
        inv = arb(fmpq(Lq.denominator, Lq.numerator))
        for j in range(3):
            if j in active:
                continue
            (px, py), leg = robot.platform[j], robot.legs[j]
            ex = x + c * px.to_arb() * inv - s * py.to_arb() * inv - leg.base[0].to_arb() * inv
            ey = y + s * px.to_arb() * inv + c * py.to_arb() * inv - leg.base[1].to_arb() * inv
            dev = (ex * ex + ey * ey).sqrt() - leg.length.to_arb() * inv
            if not (abs(dev) < leg.clearance_factor.to_arb() * Dball):
                return None
        theta = arb.atan2(s, c) if not (c < 0 and not (s > 0 or s < 0)) else arb.pi() + arb.atan2(-s, -c)
    pose = {"x": (lo[0] * Lq, hi[0] * Lq), "y": (lo[1] * Lq, hi[1] * Lq), "theta": theta}
    point = tuple(_frac(v) for v in E.midpoint()[:4])
    return Saddle(D, pose, tuple(active), tuple(signs), tuple(multipliers), point, root.prec)
