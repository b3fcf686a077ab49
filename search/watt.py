"""Watt-I2 six-bar path synthesis after Luo & Dai (2006), eqs. (13a)–(13c), for general precision points.

Luo & Dai's Fig. 3: link vectors Z1..Z8 at the initial pose (complex numbers), the coupler point Q at
the first precision point P_0, and for each further point P_k a displacement δ = P_k − P_0 with the
incremental rotations Δθ1, Δθ2, Δθ3, Δθ5, Δθ7 of the moving links:

    Z1 (e^{iΔθ1} − 1) + Z2 (e^{iΔθ2} − 1) − Z3 (e^{iΔθ3} − 1) = 0          (13a)
    Z3 (e^{iΔθ3} − 1) + Z4 (e^{iΔθ2} − 1) + Z5 (e^{iΔθ5} − 1) = δ          (13b)
    Z6 (e^{iΔθ3} − 1) + Z7 (e^{iΔθ7} − 1) + Z8 (e^{iΔθ5} − 1) = δ          (13c)

Link 3 (Z3, Z6) and link 2 (Z2, Z4) and link 5 (Z5, Z8) are ternary; Z3 and Z6 start at the same ground
pivot, so the two chains to Q close at the initial pose: Z8 = Z3 + Z4 + Z5 − Z6 − Z7, and the 14 design
variables are Z1..Z7 (Luo & Dai: "we can use complex vectors Z_i (i = 1, ..., 7) as design variables").
Here each rotation is an unknown (c, s) on the unit circle (not eliminated as in their eqs. (14)–(19)),
so a point adds 10 unknowns and 11 equations: 14 + 10(N − 1) unknowns in 11(N − 1) equations, square
for N − 1 = 14 points besides P_0, over-determined (one more equation than unknowns) for 15, as in
Luo & Dai's campaign ("30 equations in 29 variables" in their elimination).

Degenerate solutions (their conditions (23)–(24)): Z3 = 0, Z2 + Z4 = 0, Z1 + Z2 − Z3 = 0, Z6 = 0,
Z5 = Z8 = 0, Z5 Z6 − Z3 Z8 = 0; candidates near them are not kept.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import numpy as np

from kinecert.verify.arith.polynomial import PolySystem

from .polyeval import exact, system_builder

STRUCTURAL = tuple(f"{p}{i}" for i in range(1, 8) for p in ("x", "y"))   # x1 y1 ... x7 y7 (Z_i = x_i + i y_i)
ROTATIONS = (1, 2, 3, 5, 7)
FIX_ORDER = ("x7", "y7", "x6", "y6", "x5", "y5", "x4", "y4", "x3", "y3", "x2", "y2", "x1", "y1")


def variables(npoints: int, fixed: Sequence[str] = ()) -> tuple[str, ...]:
    names = [v for v in STRUCTURAL if v not in fixed]
    for k in range(1, npoints):
        for r in ROTATIONS:
            names += [f"c{r}_{k}", f"s{r}_{k}"]
    return tuple(names)


def watt_system(points: Sequence[tuple[Fraction, Fraction]], fixed: dict[str, Fraction] | None = None
                ) -> PolySystem:
    """The exact system of eqs. (13a)–(13c) with Z8 = Z3 + Z4 + Z5 − Z6 − Z7 and the unit circles."""
    fixed = dict(fixed or {})
    names = variables(len(points), tuple(fixed))
    _, gens, v = system_builder(names, fixed)

    Z = {i: (v(f"x{i}"), v(f"y{i}")) for i in range(1, 8)}
    Z[8] = tuple(Z[3][j] + Z[4][j] + Z[5][j] - Z[6][j] - Z[7][j] for j in (0, 1))

    def turn(i, r, k):   # Z_i (e^{iΔθ_r} − 1) as (real, imaginary)
        x, y = Z[i]
        c, s = gens[f"c{r}_{k}"], gens[f"s{r}_{k}"]
        return x * (c - 1) - y * s, x * s + y * (c - 1)

    (p0x, p0y) = points[0]
    eqs = []
    for k in range(1, len(points)):
        dx, dy = exact(points[k][0] - p0x), exact(points[k][1] - p0y)
        a1, a2, a3 = turn(1, 1, k), turn(2, 2, k), turn(3, 3, k)
        eqs += [a1[0] + a2[0] - a3[0], a1[1] + a2[1] - a3[1]]                                    # (13a)
        b4, b5 = turn(4, 2, k), turn(5, 5, k)
        eqs += [a3[0] + b4[0] + b5[0] - dx, a3[1] + b4[1] + b5[1] - dy]                          # (13b)
        c6, c7, c8 = turn(6, 3, k), turn(7, 7, k), turn(8, 5, k)
        eqs += [c6[0] + c7[0] + c8[0] - dx, c6[1] + c7[1] + c8[1] - dy]                          # (13c)
        eqs += [gens[f"c{r}_{k}"] ** 2 + gens[f"s{r}_{k}"] ** 2 - 1 for r in ROTATIONS]
    return PolySystem.from_polys(eqs, names)


def zs(x: np.ndarray) -> dict[int, complex]:
    Z = {i: complex(x[2 * (i - 1)], x[2 * (i - 1) + 1]) for i in range(1, 8)}
    Z[8] = Z[3] + Z[4] + Z[5] - Z[6] - Z[7]
    return Z


def degenerate_reason(x: np.ndarray, eps: float) -> str | None:
    """Luo & Dai's conditions (23)–(24) (within ``eps``), or a link vector of length ~0."""
    Z = zs(x)
    tests = {"Z3 = 0": abs(Z[3]), "Z2 + Z4 = 0": abs(Z[2] + Z[4]), "Z1 + Z2 - Z3 = 0": abs(Z[1] + Z[2] - Z[3]),
             "Z6 = 0": abs(Z[6]), "Z5 = Z8 = 0": max(abs(Z[5]), abs(Z[8])),
             "Z5 Z6 - Z3 Z8 = 0": abs(Z[5] * Z[6] - Z[3] * Z[8]) / max(abs(Z[3]) + abs(Z[6]), 1e-300),
             "Z1 = 0": abs(Z[1]), "Z7 = 0": abs(Z[7])}
    for name, value in tests.items():
        if not value > eps:
            return f"degenerate ({name})"
    return None


def joints(x: np.ndarray, p0: complex) -> dict[str, complex]:
    """The seven joints at the initial pose (Q at p0): ground pivots G1, G3 and J12, J23, J25, J37, J75."""
    Z = zs(x)
    G3 = p0 - (Z[3] + Z[4] + Z[5])
    J23 = G3 + Z[3]
    J12 = J23 - Z[2]
    return {"G1": J12 - Z[1], "G3": G3, "J12": J12, "J23": J23, "J25": J23 + Z[4], "J37": G3 + Z[6],
            "J75": G3 + Z[6] + Z[7], "Q": p0}


def design_key(x: np.ndarray) -> np.ndarray:
    return np.asarray(x[:14], dtype=np.float64)


def _meet(P: complex, r: float, R: complex, s: float, near: complex) -> complex:
    """The intersection of the circles (P, r) and (R, s) nearer to ``near``."""
    d = abs(R - P)
    ex = (R - P) / d
    along = (r * r - s * s + d * d) / (2 * d)
    h = max(r * r - along * along, 0.0) ** 0.5
    a, b = P + ex * (along + 1j * h), P + ex * (along - 1j * h)
    return a if abs(a - near) <= abs(b - near) else b


def planted_vector(joints0: dict[str, complex], crank_turns: Sequence[float], substeps: int = 50
                   ) -> tuple[np.ndarray, list[complex]]:
    """A Watt-I2 given by its joints at the initial pose, its crank (G1-J12) turned by each of
    ``crank_turns`` (radians, from 0, followed continuously): the solution vector and the points of Q."""
    import cmath

    j = dict(joints0)
    Z = {1: j["J12"] - j["G1"], 2: j["J23"] - j["J12"], 3: j["J23"] - j["G3"], 4: j["J25"] - j["J23"],
         5: j["Q"] - j["J25"], 6: j["J37"] - j["G3"], 7: j["J75"] - j["J37"]}
    Z[8] = j["Q"] - j["J75"]
    x = []
    for i in range(1, 8):
        x += [Z[i].real, Z[i].imag]
    pts = [j["Q"]]
    J23, J75, t = j["J23"], j["J75"], 0.0
    rots = []
    for target in crank_turns:
        for step in range(1, substeps + 1):
            tt = t + (target - t) * step / substeps
            J12 = j["G1"] + Z[1] * cmath.exp(1j * tt)
            J23 = _meet(J12, abs(Z[2]), j["G3"], abs(Z[3]), J23)
            r2, r3 = (J23 - J12) / Z[2], (J23 - j["G3"]) / Z[3]
            r2, r3 = r2 / abs(r2), r3 / abs(r3)
            J25 = J23 + r2 * Z[4]
            J37 = j["G3"] + r3 * Z[6]
            J75 = _meet(J37, abs(Z[7]), J25, abs(Z[5] - Z[8]), J75)
            r5 = (J75 - J25) / (Z[5] - Z[8])
            r7 = (J75 - J37) / Z[7]
            r5, r7 = r5 / abs(r5), r7 / abs(r7)
        t = target
        rots.append((cmath.exp(1j * tt), r2, r3, r5, r7))
        pts.append(J25 + r5 * Z[5])
    for rot in rots:
        for r in rot:
            x += [r.real, r.imag]
    return np.array(x), pts
