"""Rigorous rational bounds of π, cos, sin and tan(θ/2) for the independent checker (standard library only).

Every function returns exact ``Fraction`` bounds ``(lo, hi)`` with lo <= true value <= hi. Nothing here
uses floating point or mpmath's transcendental functions (docs/certificates.md: the checker trusts + - * / and sqrt
only). The arguments are exact rationals: radians, or degrees (θ·π/180 with π enclosed below).

* π: Machin's formula π = 16 atan(1/5) - 4 atan(1/239); atan(1/n) = Σ (-1)^k / ((2k+1) n^(2k+1)) is an
  alternating series with decreasing terms, so a partial sum is within its first omitted term.
* angles: radians ("rad", an exact rational), degrees ("deg": θ·π/180) or multiples of π ("pi": θ·π),
  enclosed with π's bounds.
* cos, sin of x with |x| <= 4: the Taylor series are alternating with terms decreasing from the third
  on (x² < (2k+2)(2k+3) for k >= 1 when |x| <= 4), so again a partial sum is within the first omitted
  term. Larger |x| is first reduced by a multiple of 2π (with π's bounds; the reduced argument is then
  an interval, and |cos', sin'| <= 1 widens the bounds by the interval's half-width).
Results are rounded outward to multiples of 2^-BITS so that Fractions stay small.
"""

from __future__ import annotations

import math
from fractions import Fraction

__all__ = ["BITS", "pi_bounds", "cos_sin_bounds", "angle_bounds", "tan_half_bounds", "shifted_bounds", "chart_bounds",
           "range_shift", "arc_position"]

BITS = 200   # absolute accuracy of every bound (before the width of a reduced argument is added)
_EPS = Fraction(1, 2 ** BITS)


def _down(q: Fraction) -> Fraction:
    return Fraction(math.floor(q * 2 ** BITS), 2 ** BITS)


def _up(q: Fraction) -> Fraction:
    return Fraction(math.ceil(q * 2 ** BITS), 2 ** BITS)


def _atan_inv(n: int) -> tuple[Fraction, Fraction]:
    """Bounds of atan(1/n) for an integer n >= 2."""
    total, k = Fraction(0), 0
    while True:
        term = Fraction(1, (2 * k + 1) * n ** (2 * k + 1))
        if term < _EPS / 64:
            return total - term, total + term
        total += term if k % 2 == 0 else -term
        k += 1


_PI: tuple[Fraction, Fraction] | None = None


def pi_bounds() -> tuple[Fraction, Fraction]:
    """Bounds of π (Machin's formula), computed once."""
    global _PI
    if _PI is None:
        a_lo, a_hi = _atan_inv(5)
        b_lo, b_hi = _atan_inv(239)
        _PI = (_down(16 * a_lo - 4 * b_hi), _up(16 * a_hi - 4 * b_lo))
    return _PI


def _series(x: Fraction, start: int) -> tuple[Fraction, Fraction]:
    """Σ_k (-1)^k x^(2k+start) / (2k+start)! for |x| <= 4 (start 0: cos, 1: sin), as bounds."""
    term = Fraction(1) if start == 0 else x
    total, k = Fraction(0), 0
    x2 = x * x
    while True:
        # terms decrease in magnitude from k = 1 on for |x| <= 4; stop once a term is negligible
        if k >= 2 and abs(term) < _EPS / 4:
            return _down(total - abs(term)), _up(total + abs(term))
        total += term if k % 2 == 0 else -term
        term = term * x2 / ((2 * k + start + 1) * (2 * k + start + 2))
        k += 1


def angle_bounds(theta: Fraction, unit: str = "rad") -> tuple[Fraction, Fraction]:
    """Bounds of θ in radians: θ itself (rad), θ·π/180 (deg), or θ·π (pi)."""
    theta = Fraction(theta)
    if unit == "rad":
        return theta, theta
    if unit not in ("deg", "pi"):
        raise ValueError(f"unknown angle unit {unit!r}")
    lo, hi = pi_bounds()
    k = theta / 180 if unit == "deg" else theta
    ends = (k * lo, k * hi)
    return min(ends), max(ends)


def _reduce(lo: Fraction, hi: Fraction) -> tuple[Fraction, Fraction]:
    """[lo, hi] shifted by 2πk (the same real shift for every point) into about [-π, π]; bounds of it."""
    p_lo, p_hi = pi_bounds()
    mid = (lo + hi) / 2
    k = math.floor(mid / (2 * p_lo) + Fraction(1, 2))
    if k == 0:
        return lo, hi
    shift = (2 * k * p_lo, 2 * k * p_hi)
    return lo - max(shift), hi - min(shift)


def cos_sin_bounds(lo: Fraction, hi: Fraction | None = None) -> tuple[tuple, tuple]:
    """((cos_lo, cos_hi), (sin_lo, sin_hi)): bounds valid for every x in [lo, hi] (radians), for intervals
    of small width (the bounds are the values at the midpoint widened by the half-width)."""
    hi = lo if hi is None else hi
    lo, hi = _reduce(Fraction(lo), Fraction(hi))
    if max(abs(lo), abs(hi)) > 4:
        raise ValueError("argument too wide to reduce")
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    c = _series(mid, 0)
    s = _series(mid, 1)
    return (max(Fraction(-1), c[0] - half), min(Fraction(1), c[1] + half)), \
           (max(Fraction(-1), s[0] - half), min(Fraction(1), s[1] + half))


def tan_half_bounds(theta: Fraction, unit: str = "rad", shift: int = 0) -> tuple[Fraction, Fraction] | None:
    """Bounds of tan(θ'/2), θ' = θ - 2π·shift (radians), when θ' is certainly in (-π, π); else None."""
    return chart_bounds(theta, unit, 2 * shift)


def shifted_bounds(theta: Fraction, unit: str, half_turns: int) -> tuple[Fraction, Fraction]:
    """Bounds of θ - mπ in radians (m = ``half_turns``); exact in units of π for "pi" and "deg"."""
    if unit in ("pi", "deg") and half_turns:
        q = Fraction(theta) / (180 if unit == "deg" else 1)
        return angle_bounds(q - half_turns, "pi")
    lo, hi = angle_bounds(theta, unit)
    if half_turns:
        p_lo, p_hi = pi_bounds()
        m = half_turns
        lo, hi = lo - m * (p_hi if m > 0 else p_lo), hi - m * (p_lo if m > 0 else p_hi)
    return lo, hi


def chart_bounds(theta: Fraction, unit: str = "rad", half_turns: int = 0) -> tuple[Fraction, Fraction] | None:
    """Bounds of the chart parameter tan((θ - mπ)/2) of θ (m = ``half_turns``), when θ - mπ is certainly in
    (-π, π); else None. m even: τ = tan(θ/2) (2π-periodic); m odd: σ = tan((θ - π)/2) = -cot(θ/2)."""
    lo, hi = shifted_bounds(theta, unit, half_turns)
    p_lo, _ = pi_bounds()
    if not (-p_lo < lo and hi < p_lo):
        return None
    (c_lo, c_hi), (s_lo, s_hi) = cos_sin_bounds(lo / 2, hi / 2)
    if c_lo <= 0:
        return None
    t_lo = s_lo / c_hi if s_lo >= 0 else s_lo / c_lo
    t_hi = s_hi / c_lo if s_hi >= 0 else s_hi / c_hi
    return t_lo, t_hi


def range_shift(theta_lo: Fraction, theta_hi: Fraction, unit: str = "rad") -> int | None:
    """The k for which [θ_lo, θ_hi] - 2πk lies certainly inside (-π, π), or None (it contains or may touch
    an odd multiple of π)."""
    lo, _ = angle_bounds(theta_lo, unit)
    _, hi = angle_bounds(theta_hi, unit)
    p_lo, p_hi = pi_bounds()
    k = math.floor((lo + hi) / 2 / (2 * p_lo) + Fraction(1, 2))
    a = lo - 2 * k * (p_hi if k > 0 else p_lo)
    b = hi - 2 * k * (p_lo if k > 0 else p_hi)
    return k if (-p_lo < a and b < p_lo) else None


def arc_position(c: tuple, s: tuple, theta_lo: Fraction, theta_hi: Fraction, unit: str = "rad") -> int:
    """Where a point (c, s) of the unit circle (c, s in the given bounds) lies relative to the arc of angles
    [θ_lo, θ_hi] (mod 2π, θ_hi - θ_lo < 2π): 1 certainly on the arc, -1 certainly off it, 0 undecided.

    With μ the arc's middle and h its half-width (0 <= h < π), the angle of p is within h of μ iff
    p·(cos μ, sin μ) >= cos h (|p| = 1): compared with the bounds of both sides.
    """
    mid_lo, mid_hi = angle_bounds((Fraction(theta_lo) + Fraction(theta_hi)) / 2, unit)
    half_lo, half_hi = angle_bounds((Fraction(theta_hi) - Fraction(theta_lo)) / 2, unit)
    (cm_lo, cm_hi), (sm_lo, sm_hi) = cos_sin_bounds(mid_lo, mid_hi)
    (ch_lo, ch_hi), _ = cos_sin_bounds(half_lo, half_hi)

    def product_bounds(x, y):
        ends = [x[0] * y[0], x[0] * y[1], x[1] * y[0], x[1] * y[1]]
        return min(ends), max(ends)

    d1, d2 = product_bounds(c, (cm_lo, cm_hi)), product_bounds(s, (sm_lo, sm_hi))
    dot_lo, dot_hi = d1[0] + d2[0], d1[1] + d2[1]
    if dot_lo > ch_hi:
        return 1
    if dot_hi < ch_lo:
        return -1
    return 0
