"""MERGED just above the critical clearance: a polyline walked through the neck from the saddle.

At Δ = Δ*(1 + ε) the two regions of S_Δ meet in a neck around the saddle p* of f = max_i |d_i - l_i|/k_i
(verify/robots/saddle.py): a tube of radius ~ (εΔ* + a s²)/|∇g| at distance s from p* along the valley.
Boxes proven inside it have that size, so a chain of boxes through it needs ~ε^(-1/2) of them (~10^5 at
ε = 1e-6 for the bundled geometry). A *segment* has no thickness: proven inside S_Δ by the centred form in
its parameter t (verify/robots/clearance.py segment_prover), whose error is the directional derivative
along the segment -- small along the valley -- so segments of length ~ sqrt(tube radius / curvature)
pass, and a polyline through the neck needs O(log 1/ε) of them. The polyline is built from the saddle by
two float walks, one to each seed: leave along the valley (the null direction of the active gradients,
or for two active legs the best of 12 directions of their tangent plane), descend f along the min-norm
element of the convex hull of the nearly active ∇f_i (near the saddle pulled back onto the valley by
least-norm Newton steps on f_i = f_j), and near the seed (or once f < Δ/2) straight to it. Steps grow
x1.6 after a proven segment and halve on failure. The floats only steer (IEEE + - * / and sqrt, cos and
sin of πu from Arb); points are exact dyadic rationals and every segment is proven with Arb, then again
by the checker (kind ``merge`` with ``data.path``). u is not reduced along the path (a path on the circle
in the universal cover): a walk through θ = ±π needs nothing special.
"""

from __future__ import annotations

import math
import time
from fractions import Fraction

from flint import arb, fmpq

from ..arith.precision import workprec
from ..solve.hints import sum_in_order
from .clearance import ClearanceModel, segment_prover

__all__ = ["neck_path"]

_PI = 3.141592653589793


def _cos_sin(u: float) -> tuple[float, float]:
    with workprec(64):
        a = arb(u)
        return float(a.cos_pi().mid()), float(a.sin_pi().mid())


class _Legs:
    """Float f_i = |d_i - l_i| / k_i and their gradients in the paved coordinates (x/L, y/L, u)."""

    def __init__(self, model: ClearanceModel):
        robot, inv = model.robot, Fraction(1) / model.scale
        self.legs = []
        scale = float(model.scale)
        for (px, py), leg in zip(robot.platform, robot.legs):
            f = lambda v: float(v) / scale  # noqa: E731
            self.legs.append((f(px), f(py), f(leg.base[0]), f(leg.base[1]), f(leg.length), float(leg.clearance_factor)))
        self.D = float(model.delta * inv)

    def values(self, q) -> list:
        """[(f_i, ∇f_i, d_i)] at q."""
        x, y, u = q
        c, s = _cos_sin(u)
        out = []
        for px, py, bx, by, length, k in self.legs:
            rx, ry = c * px - s * py, s * px + c * py
            ex, ey = x + rx - bx, y + ry - by
            d = math.sqrt(ex * ex + ey * ey)
            dev = d - length
            sign = 1.0 if dev >= 0 else -1.0
            w = sign / (k * d) if k > 0 and d > 0 else 0.0
            out.append((abs(dev) / k if k > 0 else (0.0 if dev == 0 else math.inf),
                        (w * ex, w * ey, w * _PI * (-ex * ry + ey * rx)), d))
        return out

    def radius(self, q) -> float:
        """A predicted half-width of a box around q inside S_Δ: min over legs of margin / |∇|_1 (f-units)."""
        best = math.inf
        for f, g, _ in self.values(q):
            margin = self.D - f
            if margin <= 0:
                return 0.0
            norm = abs(g[0]) + abs(g[1]) + abs(g[2])
            if norm > 0:
                best = min(best, margin / norm)
        return best


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _min_norm(vectors: list) -> tuple:
    """The point of least Euclidean norm in the convex hull of 1 to 3 vectors (faces enumerated)."""
    best, best_n = None, math.inf

    def consider(p):
        nonlocal best, best_n
        n = _dot(p, p)
        if n < best_n:
            best, best_n = p, n

    for v in vectors:
        consider(v)
    m = len(vectors)
    for i in range(m):
        for j in range(i + 1, m):
            a, b = vectors[i], vectors[j]
            e = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
            ee = _dot(e, e)
            if ee > 0:
                t = -_dot(a, e) / ee
                if 0 < t < 1:
                    consider((a[0] + t * e[0], a[1] + t * e[1], a[2] + t * e[2]))
    if m == 3:
        a, b, c = vectors
        e1 = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
        e2 = (c[0] - a[0], c[1] - a[1], c[2] - a[2])
        m11, m12, m22 = _dot(e1, e1), _dot(e1, e2), _dot(e2, e2)
        r1, r2 = -_dot(a, e1), -_dot(a, e2)
        det = m11 * m22 - m12 * m12
        if det > 1e-300:
            s = (r1 * m22 - r2 * m12) / det
            t = (m11 * r2 - m12 * r1) / det
            if s > 0 and t > 0 and s + t < 1:
                consider((a[0] + s * e1[0] + t * e2[0], a[1] + s * e1[1] + t * e2[1], a[2] + s * e1[2] + t * e2[2]))
    return best


def _cross(a, b) -> tuple:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(v) -> tuple:
    n = math.sqrt(_dot(v, v))
    return (v[0] / n, v[1] / n, v[2] / n) if n > 0 else (0.0, 0.0, 0.0)


def _exact(q, grid: int = 48) -> tuple:
    """A float point as an exact dyadic point (multiples of 2^-grid)."""
    step = Fraction(1, 1 << grid)
    return tuple(Fraction(round(Fraction(v) / step)) * step for v in q)


def _solve2(m, r):
    """x with m x = r for a 1x1 or 2x2 matrix m (explicit formulas); None when singular."""
    if len(m) == 1:
        return [r[0] / m[0][0]] if m[0][0] != 0 else None
    det = m[0][0] * m[1][1] - m[0][1] * m[1][0]
    if det == 0:
        return None
    return [(r[0] * m[1][1] - m[0][1] * r[1]) / det, (m[0][0] * r[1] - m[1][0] * r[0]) / det]


class _Walker:
    """Float walks from the saddle, each step a segment proven inside S_Δ (verify/robots/clearance.py
    segment_prover)."""

    def __init__(self, model: ClearanceModel, prec: int, deadline: float, max_points: int):
        self.model, self.legs = model, _Legs(model)
        self.inside = segment_prover(model, prec)
        self.deadline, self.max_points = deadline, max_points
        q = lambda v: Fraction(int(v.p), int(v.q))  # noqa: E731
        self.x_range = (q(model.domain.lo[0]), q(model.domain.hi[0]))
        self.y_range = (q(model.domain.lo[1]), q(model.domain.hi[1]))
        self.proofs = 0

    def segment(self, a, b) -> int:
        """The number of pieces (1, 4 or 16) with which a to b is proven inside (x, y in the workspace), or 0."""
        if not all(self.x_range[0] <= p[0] <= self.x_range[1] and self.y_range[0] <= p[1] <= self.y_range[1]
                   for p in (a, b)):
            return 0
        fa = [fmpq(v.numerator, v.denominator) for v in a]
        fb = [fmpq(v.numerator, v.denominator) for v in b]
        for n in (1, 4, 16):
            self.proofs += 1
            if self.inside(fa, fb, n):
                return n
        return 0

    def balance(self, q, near: float):
        """Newton (least-norm steps) onto f_i = f_j for the legs within ``near`` of the max: the valley."""
        for _ in range(3):
            vals = self.legs.values(q)
            f = max(v[0] for v in vals)
            J = [v for v in vals if v[0] >= f - near]
            if len(J) < 2:
                return q
            rows = [tuple(g - h for g, h in zip(v[1], J[0][1])) for v in J[1:]]
            res = [v[0] - J[0][0] for v in J[1:]]
            m = [[_dot(ra, rb) for rb in rows] for ra in rows]
            y = _solve2(m, [-v for v in res])
            if y is None:
                return q
            q = tuple(q[k] + sum_in_order(y[j] * rows[j][k] for j in range(len(rows))) for k in range(3))
        return q

    def walk(self, start, kick, seed, other):
        """(points, pieces) from the saddle ``start`` (exact) to ``seed`` (exact; u shifted by a multiple of 2
        to follow the walk), each segment proven inside S_Δ on its pieces; None when the walk does not get
        there."""
        pts, pieces = [start], []
        q = tuple(float(v) for v in start)
        heading = kick
        D = self.legs.D
        h = 1e-7
        while True:
            if len(pts) > self.max_points or time.monotonic() > self.deadline or h < 1e-15:
                return None
            vals = self.legs.values(q)
            f = max(v[0] for v in vals)
            if not f < D:
                return None                  # the walk stands outside S_Δ (Δ not above the saddle's value)
            shift = 2 * round((float(seed[2]) - q[2]) / 2)
            goal = (seed[0], seed[1], seed[2] - shift)
            gap = [float(goal[k]) - q[k] for k in range(3)]
            dist = math.sqrt(_dot(gap, gap))
            if f < 0.5 * D:
                away = [float(other[k]) - q[k] for k in range(2)] + [(float(other[2]) - q[2] + 1) % 2 - 1]
                if _dot(away, away) < _dot(gap, gap):
                    return None              # this side of the valley descends to the other seed
            if f < 0.5 * D or dist < 2 * h:
                n = self.segment(pts[-1], goal)
                if n:
                    return pts + [goal], pieces + [n]
            tau = 0.3 * (D - f)
            near = [v[1] for v in vals if v[0] >= f - tau]
            m = _min_norm(near)
            n = math.sqrt(_dot(m, m))
            scale = max(abs(g) for v in near for g in v)
            direction = _unit((-m[0], -m[1], -m[2]))
            if heading is not None and (n < 1e-3 * scale or (_dot(direction, heading) < 0 and n < 1e-2 * scale)):
                direction = heading          # at the saddle: the valley direction, kept from the last step
            nq = tuple(q[k] + h * direction[k] for k in range(3))
            if f > D * (1 - 1e-3):
                nq = self.balance(nq, 0.5 * (D - f) + 1e-3 * D)
            nf = max(v[0] for v in self.legs.values(nq))
            if not nf < D:
                h /= 2
                continue
            b = _exact(nq)
            n = self.segment(pts[-1], b)
            if n:
                pts.append(b)
                pieces.append(n)
                step = tuple(float(b[k]) - q[k] for k in range(3))
                heading = _unit(step) if _dot(step, step) > 0 else heading
                q = tuple(float(v) for v in b)
                h *= 1.6
            else:
                h /= 2


def neck_path(model: ClearanceModel, saddle, seeds, *, prec: int, seconds: float, max_points: int = 20_000):
    """A polyline from seed 0 to seed 1 through the saddle's neck, every segment proven inside S_Δ
    (Δ = model.delta above the saddle's value): (points, pieces per segment, proofs); points None when a
    walk fails."""
    deadline = time.monotonic() + seconds
    walker = _Walker(model, prec, deadline, max_points)
    x, y, c, s = (float(v) for v in saddle.point)
    with workprec(64):
        u = float((arb.atan2(arb(s), arb(c)) / arb.pi()).mid())
    start = _exact((x, y, u))
    vals = walker.legs.values(tuple(float(v) for v in start))
    grads = [vals[i][1] for i in saddle.active]
    if len(grads) == 3:
        t = _cross(grads[0], grads[1])
        if _dot(t, t) < 1e-12 * _dot(grads[0], grads[0]) * _dot(grads[1], grads[1]):
            t = _cross(grads[0], grads[2])
        kicks = [_unit(t), _unit((-t[0], -t[1], -t[2]))]
    else:
        g = _unit(grads[0])
        e = (1.0, 0.0, 0.0) if abs(g[0]) < 0.9 else (0.0, 1.0, 0.0)
        a = _unit(_cross(g, e))
        b = _cross(g, a)
        kicks = []
        for j in range(12):
            cw, sw = _cos_sin(2 * j / 12)
            kicks.append((cw * a[0] + sw * b[0], cw * a[1] + sw * b[1], cw * a[2] + sw * b[2]))
    walks = [None, None]
    for kick in kicks:
        for k in (0, 1):
            if walks[k] is None:
                walks[k] = walker.walk(start, kick, seeds[k], seeds[1 - k])
                if walks[k] is not None:
                    break
        if walks[0] is not None and walks[1] is not None:
            break
    if walks[0] is None or walks[1] is None:
        return None, None, walker.proofs
    (pa, na), (pb, nb) = walks
    return list(reversed(pa)) + pb[1:], list(reversed(na)) + nb, walker.proofs
