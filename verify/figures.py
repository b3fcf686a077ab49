"""Figures for reports: exact numbers and outward-rounded decimal enclosures as JSON-ready strings."""

from __future__ import annotations

from flint import arb, fmpq

from .arith.arbfun import arb_endpoints

DIGITS = 17


def _decimal(q: fmpq, digits: int, up: bool) -> str:
    """A decimal string with ``digits`` significant digits, rounded down (or up) from q exactly."""
    if q == 0:
        return "0"
    num, den = int(q.p), int(q.q)
    negative = num < 0
    num = abs(num)
    # exponent e with 10^e <= |q| < 10^(e+1)
    e = len(str(num)) - len(str(den))
    if num * 10 ** max(-e, 0) < den * 10 ** max(e, 0):
        e -= 1
    shift = digits - 1 - e
    scaled_num = num * 10 ** max(shift, 0)
    scaled_den = den * 10 ** max(-shift, 0)
    away = up != negative  # rounding the magnitude away from zero?
    m = -((-scaled_num) // scaled_den) if away else scaled_num // scaled_den
    text = str(m)
    if shift > 0:
        text = text.rjust(shift + 1, "0")
        text = text[:-shift] + "." + text[-shift:]
        text = text.rstrip("0").rstrip(".")
    elif shift < 0:
        text = text + "0" * (-shift)
    return ("-" if negative else "") + text


def decimal_down(q: fmpq, digits: int = DIGITS) -> str:
    return _decimal(q, digits, up=False)


def decimal_up(q: fmpq, digits: int = DIGITS) -> str:
    return _decimal(q, digits, up=True)


def enclosure(lo: fmpq, hi: fmpq, digits: int = DIGITS) -> dict[str, str]:
    """``{"lo", "hi"}`` decimal strings with lo rounded down and hi rounded up (still an enclosure)."""
    return {"lo": decimal_down(lo, digits), "hi": decimal_up(hi, digits)}


def ball_enclosure(x: arb, digits: int = DIGITS) -> dict[str, str]:
    lo, hi = arb_endpoints(x)
    return enclosure(lo, hi, digits)


def exact(q: fmpq) -> str:
    """An exact rational as text ("p" or "p/q")."""
    return str(q)
