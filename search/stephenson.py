"""Stephenson-I six-bar path synthesis after Luo & Dai (2006), eqs. (1)–(3), for general precision points.

Luo & Dai's representation (their Fig. 2(b)): the four-bar A-B-C-D (AB = a at angle θ1, BC = b at θ2,
DC = c at θ3, ground pivots A = (x_A, y_A) with x_A = 0 and D = (x_D, y_D)); E on the line AB with
AE = a + e, F on the line DC with DF = c + h; the dyad E-Q-F with EQ = f (angle θ4), FQ = g (θ5).
At a precision point Q = (x_Q, y_Q) the three loop equations are

    a cos θ1 + b cos θ2 − c cos θ3 = x_D − x_A,   a sin θ1 + b sin θ2 − c sin θ3 = y_D − y_A     (1)
    (a + e) cos θ1 + f cos θ4 = x_Q − x_A,         (a + e) sin θ1 + f sin θ4 = y_Q − y_A           (2)
    (c + h) cos θ3 + g cos θ5 = x_Q − x_D,         (c + h) sin θ3 + g sin θ5 = y_Q − y_D           (3)

with (C_i, S_i) = (cos θ_i, sin θ_i) as unknowns and C_i² + S_i² = 1. The 10 structural parameters
(a, b, c, e, f, g, h, y_A, x_D, y_D) and 10 angle unknowns per point: 10 + 10N unknowns in 11N
equations — square for N = 10 points (Luo & Dai: "given 10 points along the x-axis, we obtain a
system of 10 polynomials in 10 unknown variables"). Luo & Dai put the points on the x-axis; here they
may be anywhere. Dijksman's straight-line family (their case (e), Appendix: e = ab²/(d² − b²),
h = cb²/(d² − b²), f = cdb/(d² − b²), g = adb/(d² − b²), x_D = 0) passes through any number of points
of its line: a positive-dimensional family, whose points the Krawczyk test cannot isolate (UNDECIDED).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Sequence

import numpy as np

from kinecert.verify.arith.polynomial import PolySystem

from .polyeval import exact, system_builder

STRUCTURAL = ("a", "b", "c", "e", "f", "g", "h", "yA", "xD", "yD")
FIX_ORDER = ("yA", "xD", "yD", "a", "b", "c", "e", "h", "f", "g")
ANGLES = 5


def variables(npoints: int, fixed: Sequence[str] = ()) -> tuple[str, ...]:
    names = [v for v in STRUCTURAL if v not in fixed]
    for k in range(npoints):
        for i in range(1, ANGLES + 1):
            names += [f"C{i}_{k}", f"S{i}_{k}"]
    return tuple(names)


def stephenson_system(points: Sequence[tuple[Fraction, Fraction]], fixed: dict[str, Fraction] | None = None
                      ) -> PolySystem:
    """The exact system of eqs. (1)–(3) and the unit circles at every precision point (x_A = 0)."""
    fixed = dict(fixed or {})
    names = variables(len(points), tuple(fixed))
    _, gens, v = system_builder(names, fixed)

    a, b, c, e, f, g, h, yA, xD, yD = (v(n) for n in STRUCTURAL)
    eqs = []
    for k, (xq, yq) in enumerate(points):
        xq, yq = exact(xq), exact(yq)
        C = [None] + [gens[f"C{i}_{k}"] for i in range(1, ANGLES + 1)]
        S = [None] + [gens[f"S{i}_{k}"] for i in range(1, ANGLES + 1)]
        eqs += [a * C[1] + b * C[2] - c * C[3] - xD, a * S[1] + b * S[2] - c * S[3] - (yD - yA),        # (1)
                (a + e) * C[1] + f * C[4] - xq, (a + e) * S[1] + f * S[4] - (yq - yA),                 # (2)
                (c + h) * C[3] + g * C[5] - (xq - xD), (c + h) * S[3] + g * S[5] - (yq - yD)]          # (3)
        eqs += [C[i] * C[i] + S[i] * S[i] - 1 for i in range(1, ANGLES + 1)]
    return PolySystem.from_polys(eqs, names)


def design_key(x: np.ndarray) -> np.ndarray:
    """The structural parameters up to the sign symmetries of the representation: (a, e) → (−a, −e) with
    θ1 + π, b → −b with θ2 + π, (c, h) → (−c, −h) with θ3 + π, f with θ4, g with θ5."""
    a, b, c, e, f, g, h, yA, xD, yD = x[:10]
    sa, sc = (1 if a >= 0 else -1), (1 if c >= 0 else -1)
    return np.array([abs(a), abs(b), abs(c), sa * e, abs(f), abs(g), sc * h, yA, xD, yD])


def configuration(x: np.ndarray, k: int) -> dict[str, complex]:
    """Joint positions at precision point k (floats)."""
    a, b, c, e, f, g, h, yA, xD, yD = x[:10]
    base = 10 + 2 * ANGLES * k
    u = [None] + [complex(x[base + 2 * (i - 1)], x[base + 2 * (i - 1) + 1]) for i in range(1, ANGLES + 1)]
    A, D = complex(0, yA), complex(xD, yD)
    B = A + a * u[1]
    C = D + c * u[3]
    E = A + (a + e) * u[1]
    F = D + (c + h) * u[3]
    return {"A": A, "B": B, "C": C, "D": D, "E": E, "F": F, "Q": E + f * u[4]}


def planted_vector(params: dict[str, float], crank_angles: Sequence[float], branch: int = 1,
                   dyad_branch: int = 1) -> tuple[np.ndarray, list[complex]]:
    """A Stephenson-I linkage moved through ``crank_angles`` (θ1): its solution vector and its points Q."""
    a, b, c, e, f, g, h = (params[k] for k in ("a", "b", "c", "e", "f", "g", "h"))
    A, D = complex(0, params["yA"]), complex(params["xD"], params["yD"])
    x = [a, b, c, e, f, g, h, params["yA"], params["xD"], params["yD"]]
    qs = []
    for t in crank_angles:
        u1 = complex(math.cos(t), math.sin(t))
        B = A + a * u1
        C = _circle_meet(B, b, D, c, branch)
        u2, u3 = (C - B) / b, (C - D) / c
        E, F = A + (a + e) * u1, D + (c + h) * u3
        Q = _circle_meet(E, f, F, g, dyad_branch)
        u4, u5 = (Q - E) / f, (Q - F) / g
        for u in (u1, u2, u3, u4, u5):
            x += [u.real, u.imag]
        qs.append(Q)
    return np.array(x), qs


def _circle_meet(P: complex, r: float, R: complex, s: float, branch: int) -> complex:
    d = abs(R - P)
    ex = (R - P) / d
    along = (r * r - s * s + d * d) / (2 * d)
    return P + ex * (along + branch * 1j * math.sqrt(max(r * r - along * along, 0.0)))


def coupler_angles(S: np.ndarray, target: complex, grid: int = 96) -> np.ndarray:
    """Angle unknowns (C1, S1, …, C5, S5) (n, 10) putting the coupler point Q of each design ``S`` (n, 10
    structural parameters) closest to ``target``: the crank angle θ1 on a grid of ``grid`` values, the four
    assemblies (A-B-C-D and E-Q-F each on either branch), θ2…θ5 from the circle meets. A start for a
    precision point added to a design (the point continuation of ``problems.StephensonProblem.extend``);
    where the circles miss, the nearest meet (tangency) is taken and penalised."""
    a, b, c, e, f, g, h, yA, xD, yD = (S[:, i][:, None, None] for i in range(10))
    A, D = 1j * yA, xD + 1j * yD
    u1 = np.exp(1j * np.linspace(-math.pi, math.pi, grid, endpoint=False))[None, :, None]
    branch = np.array([1, 1, -1, -1])[None, None, :]
    dyad_branch = np.array([1, -1, 1, -1])[None, None, :]
    with np.errstate(all="ignore"):
        B = A + a * u1
        C, miss1 = _circle_meets(B, np.abs(b), D, np.abs(c), branch)
        u2, u3 = (C - B) / b, (C - D) / c
        E, F = A + (a + e) * u1, D + (c + h) * u3
        Q, miss2 = _circle_meets(E, np.abs(f), F, np.abs(g), dyad_branch)
        u4, u5 = (Q - E) / f, (Q - F) / g
        dist = np.abs(Q - target) + 10 * np.sqrt(miss1 + miss2)
    n = S.shape[0]
    dist = np.where(np.isfinite(dist), dist, np.inf).reshape(n, -1)
    best = np.argmin(dist, axis=1)
    U = np.stack([np.broadcast_to(u1, Q.shape), u2, u3, u4, u5], axis=-1).reshape(n, -1, ANGLES)
    U = U[np.arange(n), best]
    out = np.empty((n, 2 * ANGLES))
    out[:, 0::2], out[:, 1::2] = U.real, U.imag
    return np.where(np.isfinite(out), out, 0.0)


def _circle_meets(P: np.ndarray, r: np.ndarray, R: np.ndarray, s: np.ndarray, branch: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``_circle_meet`` on arrays; also how far the circles miss (r² − along², clipped at 0, negated)."""
    d = np.maximum(np.abs(R - P), 1e-300)
    ex = (R - P) / d
    along = (r * r - s * s + d * d) / (2 * d)
    h2 = r * r - along * along
    return P + ex * (along + branch * 1j * np.sqrt(np.maximum(h2, 0.0))), np.maximum(-h2, 0.0)
