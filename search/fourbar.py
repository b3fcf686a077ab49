"""Four-bar path synthesis through precision points: the polynomial system, its Roberts cognates, design files.

A four-bar: ground pivots A0, B0; moving pivots A, B on the coupler; the coupler point P. At pose 0
the coupler point is at the first precision point P_0, and A = P_0 + u_A, B = P_0 + u_B. At pose j the
coupler has turned by θ_j (c_j = cos θ_j, s_j = sin θ_j), P is at P_j, and the dyads keep their
lengths:

    |P_j + R(θ_j) u_A − A0|² = |P_0 + u_A − A0|²,   the same for B,   c_j² + s_j² = 1   (j = 1..N−1),

written with |R u|² = |u|² (which holds on c² + s² = 1), so each dyad equation has degree 3. Unknowns
x_A0, y_A0, x_B0, y_B0, u_A, v_A, u_B, v_B and (c_j, s_j): 8 + 2(N − 1) unknowns in 3(N − 1)
equations — square for N = 9 (Alt's problem; Wampler, Morgan & Sommese 1992: 4,326 nondegenerate
complex solutions in 1,442 Roberts-cognate triples for generic points), under-determined (a family of
dimension 9 − N) for fewer points, over-determined for more.

Roberts–Chebyshev cognates (complex numbers; w = (P − A)/(B − A), r1 = A − A0, r2 = B − A,
r3 = B − B0, C0 = A0 + w (B0 − A0)): ground A0, C0 with moving pivots A0 + w r2 and C0 + w r3 (its
coupler turns with the crank r1); ground B0, C0 with moving pivots B0 + (w − 1) r2 and C0 + (1 − w) r1
(its coupler turns with the rocker r3). All three trace the same coupler curve.
"""

from __future__ import annotations

import cmath
import math
from fractions import Fraction
from typing import Sequence

import numpy as np

from kinecert.verify.arith.polynomial import PolySystem

from .polyeval import exact, system_builder

STRUCTURAL = ("ax", "ay", "bx", "by", "ua", "va", "ub", "vb")
# the order in which structural unknowns are fixed to make an under-determined system square: the
# ground pivots first (a user reads "an exact design with these ground pivots exists")
FIX_ORDER = ("bx", "by", "ax", "ay", "ub", "vb", "ua", "va")


def variables(npoints: int, fixed: Sequence[str] = ()) -> tuple[str, ...]:
    names = [v for v in STRUCTURAL if v not in fixed]
    for j in range(1, npoints):
        names += [f"c{j}", f"s{j}"]
    return tuple(names)


def fourbar_system(points: Sequence[tuple[Fraction, Fraction]], fixed: dict[str, Fraction] | None = None
                   ) -> PolySystem:
    """The exact path-synthesis system through ``points`` (rationals); ``fixed`` unknowns are constants."""
    fixed = dict(fixed or {})
    names = variables(len(points), tuple(fixed))
    _, gens, v = system_builder(names, fixed)

    p0x, p0y = (exact(c) for c in points[0])
    eqs = []
    for j in range(1, len(points)):
        pjx, pjy = (exact(c) for c in points[j])
        c, s = gens[f"c{j}"], gens[f"s{j}"]
        for gx, gy, ux, uy in (("ax", "ay", "ua", "va"), ("bx", "by", "ub", "vb")):
            X, Y, U, V = v(gx), v(gy), v(ux), v(uy)
            dx, dy, d0x, d0y = pjx - X, pjy - Y, p0x - X, p0y - Y
            eqs.append(dx * dx + dy * dy - d0x * d0x - d0y * d0y
                       + 2 * (dx * (c * U - s * V) + dy * (s * U + c * V)) - 2 * (d0x * U + d0y * V))
        eqs.append(c * c + s * s - 1)
    return PolySystem.from_polys(eqs, names)


# geometry of a solution vector ------------------------------------------------------------------------
def pose0(x: np.ndarray, p0: complex) -> dict[str, complex]:
    """A0, B0, A, B, P at pose 0 (complex) from a full solution vector."""
    a0, b0 = complex(x[0], x[1]), complex(x[2], x[3])
    return {"A0": a0, "B0": b0, "A": p0 + complex(x[4], x[5]), "B": p0 + complex(x[6], x[7]), "P": p0}


def rotations(x: np.ndarray, npoints: int) -> list[complex]:
    """e^{iθ_j} for j = 1..N−1."""
    return [complex(x[8 + 2 * (j - 1)], x[9 + 2 * (j - 1)]) for j in range(1, npoints)]


def joints_at(x: np.ndarray, points: Sequence[complex], j: int) -> dict[str, complex]:
    """A0, B0, A, B, P at precision point j."""
    g = pose0(x, points[0])
    rot = 1 + 0j if j == 0 else rotations(x, len(points))[j - 1]
    return {"A0": g["A0"], "B0": g["B0"], "A": points[j] + rot * (g["A"] - points[0]),
            "B": points[j] + rot * (g["B"] - points[0]), "P": points[j]}


def _unit(z: complex) -> complex:
    return z / abs(z) if abs(z) > 0 else 1 + 0j


def from_geometry(a0: complex, b0: complex, a: complex, b: complex, p0: complex, rots: Sequence[complex]
                  ) -> np.ndarray:
    out = [a0.real, a0.imag, b0.real, b0.imag, (a - p0).real, (a - p0).imag, (b - p0).real, (b - p0).imag]
    for r in rots:
        out += [r.real, r.imag]
    return np.array(out)


def cognates(x: np.ndarray, points: Sequence[complex]) -> list[np.ndarray]:
    """The two Roberts cognates of solution ``x`` as solution vectors of the same system."""
    n = len(points)
    g = pose0(x, points[0])
    A0, B0, A, B, P = g["A0"], g["B0"], g["A"], g["B"], g["P"]
    w = (P - A) / (B - A)
    r1, r2, r3 = A - A0, B - A, B - B0
    C0 = A0 + w * (B0 - A0)
    crank_rot, rocker_rot = [], []
    for j in range(1, n):
        jt = joints_at(x, points, j)
        crank_rot.append(_unit((jt["A"] - A0) / r1))
        rocker_rot.append(_unit((jt["B"] - B0) / r3))
    first = from_geometry(A0, C0, A0 + w * r2, C0 + w * r3, P, crank_rot)
    second = from_geometry(B0, C0, B0 + (w - 1) * r2, C0 + (1 - w) * r1, P, rocker_rot)
    return [first, second]


def design_key(x: np.ndarray) -> np.ndarray:
    """The structural unknowns with the two dyads in a canonical order (A-dyad and B-dyad are one linkage)."""
    da = (x[0], x[1], x[4], x[5])
    db = (x[2], x[3], x[6], x[7])
    lo, hi = (da, db) if da <= db else (db, da)
    return np.array([lo[0], lo[1], hi[0], hi[1], lo[2], lo[3], hi[2], hi[3]])


def cognate_key(x: np.ndarray, points: Sequence[complex]) -> np.ndarray:
    """The smallest design key of the Roberts triple (the same for all three cognates)."""
    keys = [design_key(x)] + [design_key(c) for c in cognates(x, points)]
    return min(keys, key=lambda k: tuple(np.round(k, 9)))


def lengths(x: np.ndarray, p0: complex) -> dict[str, float]:
    g = pose0(x, p0)
    return {"ground": abs(g["B0"] - g["A0"]), "crank": abs(g["A"] - g["A0"]), "coupler": abs(g["B"] - g["A"]),
            "rocker": abs(g["B"] - g["B0"]), "arm": max(abs(g["P"] - g["A"]), abs(g["P"] - g["B"]))}


def degenerate_reason(x: np.ndarray, p0: complex, eps: float) -> str | None:
    """Why a solution is degenerate (a link of length ~0), or None."""
    for name, length in lengths(x, p0).items():
        if name != "arm" and not length > eps:
            return f"{name} length {length:.3g}"
    return None


def crank_angles(x: np.ndarray, points: Sequence[complex]) -> list[float]:
    """The crank angle (direction of A − A0) at every precision point, unwrapped from pose 0."""
    out = []
    prev = None
    for j in range(len(points)):
        jt = joints_at(x, points, j)
        ang = cmath.phase(jt["A"] - jt["A0"])
        if prev is not None:
            while ang - prev > math.pi:
                ang -= 2 * math.pi
            while ang - prev < -math.pi:
                ang += 2 * math.pi
        out.append(ang)
        prev = ang
    return out
