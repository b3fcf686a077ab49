"""Numbers of Q(√m_1, ..., √m_k) inside polynomial systems: each square root becomes one more unknown.

A model whose data are Surds (verify/arith/numbers.py) keeps rational coefficients by naming every √m that
occurs as an unknown r_m with the equation r_m² - m = 0 and the box [isqrt(m), isqrt(m) + 1], which
holds √m and excludes -√m: the system's roots with r_m in that box are exactly the roots of the
model with the true square roots. Used by verify/robots/model.py and verify/linkages/model.py.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Iterable, Mapping

from flint import fmpq, fmpq_mpoly, fmpq_mpoly_ctx

from .numbers import Surd


def radicands(values: Iterable[Surd]) -> list[int]:
    """The square-free m > 1 whose √m occurs in ``values``, sorted."""
    found: set[int] = set()
    for v in values:
        found.update(m for m in v.terms if m != 1)
    return sorted(found)


def radical_name(m: int) -> str:
    """The unknown standing for √m."""
    return f"sqrt{m}"


def lift(value: Surd, ctx: fmpq_mpoly_ctx, root_of: Mapping[int, fmpq_mpoly]) -> fmpq_mpoly:
    """The exact number as a polynomial of ``ctx``: sum of q * r_m (r_1 = 1)."""
    total = ctx.constant(0)
    for m, q in value.terms.items():
        coeff = ctx.constant(fmpq(q.numerator, q.denominator))
        total += coeff if m == 1 else coeff * root_of[m]
    return total


def radical_equation(m: int, root: fmpq_mpoly) -> fmpq_mpoly:
    """r_m² - m = 0."""
    return root ** 2 - m


def radical_interval(m: int) -> tuple[Fraction, Fraction]:
    """[isqrt(m), isqrt(m) + 1]: holds √m, excludes -√m."""
    k = math.isqrt(m)
    return Fraction(k), Fraction(k + 1)
