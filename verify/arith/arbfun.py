"""Small Arb helpers whose enclosures are tighter or safer than the generic operators (exact conversions)."""

from __future__ import annotations

import math
from fractions import Fraction

from flint import arb, fmpq


def to_fmpq(value) -> fmpq:
    """Exact conversion of int, Fraction, fmpq or a finite float (its exact dyadic value) to fmpq."""
    if isinstance(value, fmpq):
        return value
    if isinstance(value, Fraction):
        return fmpq(value.numerator, value.denominator)
    if isinstance(value, int) and not isinstance(value, bool):
        return fmpq(value)
    if isinstance(value, float) and math.isfinite(value):
        return fmpq(*value.as_integer_ratio())
    raise TypeError(f"expected an exact rational, got {value!r}")


def arb_pow(x: arb, k: int) -> arb:
    """Encloses ``x**k`` (k >= 0) over the whole ball: from the powers of its two ends (x**k is monotone on
    each side of 0), and [0, max|x|**k] for an even k and a ball around 0 (lower end 0 up to the 30-bit
    rounding of an Arb radius, about -2^-28 max|x|**k), never NaN.

    (``arb.__pow__`` with an integer goes through the real power and returns NaN for balls
    containing 0, which is sound but useless; repeated squaring of a ball around 0 is sound but loose:
    x**6 over [-1, 1] came out as [-0.5, 1].)
    """
    if isinstance(k, bool) or not isinstance(k, int) or k < 0:
        raise ValueError(f"arb_pow needs an integer exponent k >= 0, got {k!r}")  # k < 0 never ended
    if k == 0:
        return arb(1)
    if k == 1:
        return x
    if not x.is_finite():
        return _power_by_squaring(x, k)
    if k % 2 == 1 or x > 0 or x < 0:
        # monotone on the ball: the ends' powers bound it (each end is a ball around the exact end)
        return _power_by_squaring(x.lower(), k).union(_power_by_squaring(x.upper(), k))
    return arb(0).union(_power_by_squaring(x.abs_upper(), k))


def _power_by_squaring(x: arb, k: int) -> arb:
    result = arb(1)
    base = x
    while k:
        if k & 1:
            result *= base
        k >>= 1
        if k:
            base = _square(base)
    return result


def _square(x: arb) -> arb:
    """Encloses x**2; when x straddles 0, the ball [0, |x|^2] (lower end 0 up to radius rounding)."""
    if x > 0 or x < 0:
        return x * x
    top = x.abs_upper()
    return arb(0).union(top * top)


def arb_endpoints(x: arb) -> tuple[fmpq, fmpq]:
    """The exact endpoints (mid - rad, mid + rad) of a finite ball, as rationals."""
    if not x.is_finite():
        raise ValueError(f"ball {x} is not finite")
    m, e = x.mid().man_exp()
    mid = fmpq(m) * _pow2(e)
    r, f = x.rad().man_exp()
    rad = fmpq(r) * _pow2(f)
    return mid - rad, mid + rad


def _pow2(e: int) -> fmpq:
    return fmpq(2) ** e if e >= 0 else fmpq(1, 2 ** (-e))


def arb_from_interval(lo: fmpq, hi: fmpq) -> arb:
    """A ball containing the real interval [lo, hi] (at the current precision)."""
    if lo == hi:
        return arb(lo)
    return arb(lo).union(arb(hi))


def float_to_fmpq(x: float) -> fmpq:
    """The exact rational value of a finite float (ValueError/OverflowError for nan/inf)."""
    num, den = float(x).as_integer_ratio()
    return fmpq(num, den)


def float_down(q: fmpq) -> float:
    """The largest float <= q (q finite and within the float range)."""
    f = float(q)
    return f if fmpq(*f.as_integer_ratio()) <= q else math.nextafter(f, -math.inf)


def float_up(q: fmpq) -> float:
    """The smallest float >= q (q finite and within the float range)."""
    f = float(q)
    return f if fmpq(*f.as_integer_ratio()) >= q else math.nextafter(f, math.inf)
