"""verify/solve/projection_np.py: the projection pass of a system whose every term is c v^e (c an exact
double) divides by the point cofactor c directly; it must give the bits of the general four-quotient
formula (the path it replaces), on random boxes, including unbounded and degenerate ones."""

from __future__ import annotations

import numpy as np

from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.solve.projection_np import ProjectionContractor

LIFTED = PolySystem.from_strings(
    ("x^2 + y^2 - 50", "e2x - (x + 4*c - 10)", "e2y - (y + 4*s)", "e2x^2 + e2y^2 - 26",
     "e3x - (x + 2*c - 2*s - 3)", "e3y - (y + 2*s + 2*c - 10)", "e3x^2 + e3y^2 - 25", "c^2 + s^2 - 1"),
    ("x", "y", "c", "s", "e2x", "e2y", "e3x", "e3y"))


def _boxes(n: int, m: int, seed: int):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-12, 12, (m, n))
    b = a + rng.uniform(0, 12, (m, n)) * (rng.random((m, n)) < 0.9)    # some components a single point
    a[rng.random((m, n)) < 0.03] = -np.inf
    b[rng.random((m, n)) < 0.03] = np.inf
    return a, b


def test_point_cofactor_pass_has_the_bits_of_the_general_pass():
    fast = ProjectionContractor(LIFTED.term_lists, LIFTED.nvars, len(LIFTED.names))
    assert fast.point_cofactor is not None
    general = ProjectionContractor(LIFTED.term_lists, LIFTED.nvars, len(LIFTED.names))
    general.point_cofactor = None
    for seed in range(6):
        lo, hi = _boxes(LIFTED.nvars, 40, seed)
        with np.errstate(all="ignore"):
            got, want = fast._pass(lo, hi), general._pass(lo, hi)
        for g, w in zip(got, want):
            assert g.tobytes() == w.tobytes()


def test_terms_with_two_factors_keep_the_general_pass():
    system = PolySystem.from_strings(("x*y - 1", "x^2 + y - 3"), ("x", "y"))
    assert ProjectionContractor(system.term_lists, 2, 2).point_cofactor is None
