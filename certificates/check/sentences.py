"""The checker's own sentences: numbers and lines as a person reads them, rounded outward so that a
sentence stays true, and texts from the certificate quoted with control characters escaped."""

from __future__ import annotations

import json
import math
from fractions import Fraction

from kinecert.certificates import canonical

from .reading import _show


def _line_text(a: Fraction, b: Fraction, c: Fraction) -> str:
    """The line a x + b y + c = 0 as a person writes it: x = 27/8, y = 4, 3 x - 4 y - 12 = 0."""
    if b == 0:
        return f"the line x = {_show(-c / a)}"
    if a == 0:
        return f"the line y = {_show(-c / b)}"
    terms = f"{_show(a)} x {'-' if b < 0 else '+'} {_show(abs(b))} y"
    if c:
        terms += f" {'-' if c < 0 else '+'} {_show(abs(c))}"
    return f"the line {terms} = 0"

def _bound_text(q: Fraction, up: bool, digits: int = 12) -> str:
    """An exact bound for a sentence: itself when short, else a decimal with ``digits`` significant digits
    rounded outward (up for an upper bound, down for a lower one), so that the sentence stays true."""
    text = canonical.rational_text(q)
    if len(text) <= 16 or q == 0:
        return text
    k = digits - 1 - (len(str(abs(q.numerator) // q.denominator)) - 1 if abs(q) >= 1 else
                      -len(str(q.denominator // abs(q.numerator))))
    n = math.ceil(q * Fraction(10) ** k) if up else math.floor(q * Fraction(10) ** k)
    if k <= 0:
        return canonical.rational_text(n * 10 ** -k)
    sign, body = ("-" if n < 0 else ""), str(abs(n)).rjust(k + 1, "0")
    return f"{sign}{body[:-k]}.{body[-k:]}".rstrip("0").rstrip(".")

def _approx(q: Fraction, digits: int = 8) -> str:
    """A short decimal of an exact rational for a sentence (marked approximate where it is not exact)."""
    if q.denominator == 1 and abs(q.numerator) < 10 ** digits:
        return str(q.numerator)
    if abs(q) < Fraction(1, 10 ** 300) or abs(q) > 10 ** 300:
        return f"~{float(q):.{digits}g}" if q else "0"
    text = f"{float(q):.{digits}g}"
    return text if Fraction(text) == q else "~" + text

def _box_text(box, names) -> str:
    parts = [f"{v} in [{_approx(lo)}, {_approx(hi)}]" for v, (lo, hi) in zip(names, box)]
    return ", ".join(parts) if len(parts) <= 8 else ", ".join(parts[:8]) + f", ... ({len(parts)} in all)"

def _poly_brief(poly: dict, names) -> str:
    text = canonical.polynomial_text(sorted(poly.items(), reverse=True), names) if poly else "0"
    return text if len(text) <= 80 else text[:60] + "..."

def _brief(value) -> str:
    """Short JSON-like text of a claim value, for a message."""
    text = json.dumps(value, ensure_ascii=True)
    return text if len(text) <= 80 else text[:60] + "...(" + str(len(text)) + " characters)"

def _quote(text: str) -> str:
    """A text from the certificate, quoted with every control or non-ASCII character escaped (a name
    cannot inject lines into the checker's output)."""
    shown = text if len(text) <= 80 else text[:80] + "..."
    return json.dumps(shown, ensure_ascii=False).translate(_CONTROL)

_CONTROL = {c: f"\\u{c:04x}" for c in list(range(32)) + list(range(127, 160)) + [0x2028, 0x2029]}
