"""Multi-start Newton over a box: fast, floating point, untrusted candidates for verify/ to certify.

Nothing returned here is a proof: these are approximate roots (deduplicated by distance) that the
Krawczyk test may certify, and the list may miss roots. Deterministic for a given seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinecert.verify.arith.box import Box
from kinecert.verify.arith.fpmode import in_round_to_nearest
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.solve.hints import newton_float


@dataclass(frozen=True)
class Candidate:
    """An approximate root (floats), the largest residual component there, and how many starts found it."""

    point: tuple[float, ...]
    residual: float
    hits: int


@in_round_to_nearest
def multistart(system: PolySystem, domain: Box, starts: int = 1000, seed: int = 0,
               tol: float = 1e-9) -> list[Candidate]:
    """Newton from ``starts`` uniform random points of ``domain``; candidates inside it, deduplicated."""
    system.require_square("multistart")
    rng = np.random.default_rng(seed)
    lo = np.array([float(v) for v in domain.lo])
    hi = np.array([float(v) for v in domain.hi])
    scale = float(np.max(hi - lo))
    found: list[list] = []
    from kinecert.verify.solve.hints import float_systems

    fs = float_systems(system)
    for _ in range(starts):
        x0 = lo + (hi - lo) * rng.random(len(lo))
        x, ok = newton_float(system, x0, ())
        if not ok or np.any(x < lo) or np.any(x > hi):
            continue
        residual = float(np.max(np.abs(fs.residual(x, np.array([])))))
        if residual > tol * (1 + scale):
            continue
        for entry in found:
            if np.max(np.abs(entry[0] - x)) <= 1e-7 * (1 + scale):
                entry[2] += 1
                break
        else:
            found.append([x, residual, 1])
    found.sort(key=lambda e: tuple(e[0]))
    return [Candidate(tuple(float(v) for v in e[0]), e[1], e[2]) for e in found]
