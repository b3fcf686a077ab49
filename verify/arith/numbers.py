"""Exact numbers of the design-file grammar: rationals and sums of rational multiples of square roots.

docs/formats.md, "Numbers": TOML integers, TOML floats read exactly as decimals, and strings
holding an integer, a decimal, a rational, or a sum of terms ``q``, ``q*sqrt(r)``, ``sqrt(r)``,
``sqrt(r)/n`` (q, r rational, r >= 0). Every value is represented exactly as a :class:`Surd`,
``sum_i c_i * sqrt(m_i)`` with rational ``c_i`` and distinct square-free integers ``m_i >= 1``.
Since square roots of distinct square-free integers are linearly independent over Q, the
representation is unique, so zero tests and rationality tests are exact.

Bounds (a number beyond them is bad input, a NumberError naming the field): a string of at most
``_MAX_DIGITS`` (4000) characters; a TOML integer or float of at most 4000 digits; a decimal exponent
of at most ``_MAX_EXPONENT`` (1000) in absolute value; a radicand of at most
``_MAX_RADICAND_DIGITS`` (40) digits in its numerator and denominator; and, unless the caller asks
otherwise (``magnitude=None``), every term ``q`` or ``q*sqrt(r)`` of the value of magnitude 0 or
within [10^-MAX_MAGNITUDE, 10^MAX_MAGNITUDE] = [1e-50, 1e50], so that the models built from design
numbers stay far inside the range of floats (their hints and screens use floats).
"""

from __future__ import annotations

import decimal
import math
import re
from fractions import Fraction
from typing import Any, Mapping

from flint import arb, fmpq, fmpz

from kinecert.certificates.canonical import rational_text

from ..errors import NumberError
from .precision import workprec

_DECIMAL = r"(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_RATIONAL = rf"{_DECIMAL}(?:/\d+)?"
_TERM_PLAIN = re.compile(rf"^({_RATIONAL})$", re.ASCII)  # ASCII: "\d" must not match other scripts' digits
_TERM_SQRT = re.compile(rf"^(?:({_RATIONAL})\*)?sqrt\(\s*({_RATIONAL})\s*\)(?:/(\d+))?$", re.ASCII)
_SPLIT = re.compile(r"(?<![eE])([+-])")
_NEGATIVE_RADICAND = re.compile(r"sqrt\(\s*(-[^()]*)\)", re.ASCII)
_INNER_SPACE = re.compile(r"[0-9A-Za-z_.]\s+[0-9A-Za-z_.]")  # "1 2" or "3 .5" is not the number 12 or 3.5
_MAX_DIGITS = 4000  # refuse absurdly long numbers before doing arithmetic with them
_MAX_EXPONENT = 1000  # |decimal exponent|: "1e999999" would build a million-digit integer
# The square-free part of a radicand needs its factorisation: a 60-digit semiprime takes seconds, a
# 100-digit one hours. Radicands in input files are refused beyond this many digits in the numerator
# or the denominator (exact; factoring 40 digits takes well under a second).
_MAX_RADICAND_DIGITS = 40


# the magnitude of a design number (each nonzero term of it): [10^-MAX_MAGNITUDE, 10^MAX_MAGNITUDE]
MAX_MAGNITUDE = 50
_MAX_INTEGER = 10 ** _MAX_DIGITS


class _RadicandTooLarge(Exception):
    pass


class _ExponentTooLarge(ValueError):
    pass


class UnreadableFloat:
    """A TOML float that Decimal cannot hold or that is absurdly long; :func:`parse_number` refuses it."""

    __slots__ = ("text",)

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        if len(self.text) <= 40:
            return self.text
        return f"{self.text[:20]}...{self.text[-10:]} ({len(self.text)} characters)"


def toml_float(text: str):
    """``parse_float`` for tomllib: the float written, exactly, as a Decimal; an :class:`UnreadableFloat`
    (refused later, naming its field) when it is longer than the grammar allows or its exponent is
    beyond what Decimal holds."""
    if len(text) > _MAX_DIGITS + 8:  # digits, a sign, a point, an exponent: refuse before any conversion
        return UnreadableFloat(text)
    try:
        return decimal.Decimal(text)
    except (decimal.InvalidOperation, ValueError):
        return UnreadableFloat(text)


def _decimal(text: str) -> Fraction:
    number = decimal.Decimal(text)
    if not number.is_finite():
        raise ValueError(text)
    if abs(number.adjusted()) > _MAX_EXPONENT:
        raise _ExponentTooLarge(text)
    return Fraction(number)


def _parse_rational(text: str) -> Fraction:
    num, _, den = text.partition("/")
    value = _decimal(num)
    if den:
        d = int(den)
        if d == 0:
            raise ZeroDivisionError
        value /= d
    return value


def _squarefree(n: int) -> tuple[int, int]:
    """Return (k, m) with n = k**2 * m and m square-free (n >= 1)."""
    if n == 1:
        return 1, 1
    k, m = 1, 1
    for p, e in fmpz(n).factor():
        p = int(p)
        k *= p ** (e // 2)
        if e % 2:
            m *= p
    return k, m


class Surd:
    """An exact real number ``sum c_m * sqrt(m)`` (m square-free, c_m rational, c_m != 0)."""

    __slots__ = ("_terms",)

    def __init__(self, terms: Mapping[int, Fraction] | None = None):
        self._terms: dict[int, Fraction] = {m: Fraction(c) for m, c in (terms or {}).items() if c != 0}

    # construction -------------------------------------------------------------------------
    @classmethod
    def rational(cls, q: Fraction | int) -> "Surd":
        return cls({1: Fraction(q)})

    @classmethod
    def sqrt_of(cls, r: Fraction) -> "Surd":
        """The exact square root of a non-negative rational."""
        r = Fraction(r)
        if r < 0:
            raise ValueError("negative radicand")
        if r == 0:
            return cls()
        # sqrt(p/q) = sqrt(p q) / q; p, q coprime, so the square-free part of p q is that of p times that
        # of q (factoring them apart is much cheaper than factoring the product)
        k1, m1 = _squarefree(r.numerator)
        k2, m2 = _squarefree(r.denominator)
        return cls({m1 * m2: Fraction(k1 * k2, r.denominator)})

    # queries ------------------------------------------------------------------------------
    @property
    def terms(self) -> dict[int, Fraction]:
        return dict(self._terms)

    def is_rational(self) -> bool:
        return all(m == 1 for m in self._terms)

    def as_rational(self) -> Fraction:
        """The value as a Fraction; raises ValueError if it is irrational."""
        if not self.is_rational():
            raise ValueError(f"{self} is irrational")
        return self._terms.get(1, Fraction(0))

    def as_fmpq(self) -> fmpq:
        q = self.as_rational()
        return fmpq(q.numerator, q.denominator)

    def is_zero(self) -> bool:
        return not self._terms

    def to_arb(self, prec: int | None = None) -> arb:
        """A ball containing the value, at ``prec`` bits (default: the current precision)."""
        if prec is not None:
            with workprec(prec):
                return self.to_arb()
        total = arb(0)
        for m, c in self._terms.items():
            term = arb(fmpq(c.numerator, c.denominator))
            if m != 1:
                term *= arb(m).sqrt()
            total += term
        return total

    def sign(self) -> int:
        """The exact sign (-1, 0, 1): a non-zero Surd is decided by Arb at a finite precision."""
        if not self._terms:
            return 0
        prec = 64
        while True:
            ball = self.to_arb(prec)
            if ball > 0:
                return 1
            if ball < 0:
                return -1
            prec *= 2  # terminates: the value is a non-zero real

    def __float__(self) -> float:
        return float(self.to_arb(80).mid())

    # arithmetic ---------------------------------------------------------------------------
    def __add__(self, other: Any) -> "Surd":
        other = _coerce(other)
        out = dict(self._terms)
        for m, c in other._terms.items():
            out[m] = out.get(m, Fraction(0)) + c
        return Surd(out)

    __radd__ = __add__

    def __neg__(self) -> "Surd":
        return Surd({m: -c for m, c in self._terms.items()})

    def __sub__(self, other: Any) -> "Surd":
        return self + (-_coerce(other))

    def __rsub__(self, other: Any) -> "Surd":
        return _coerce(other) - self

    def __mul__(self, other: Any) -> "Surd":
        other = _coerce(other)
        out: dict[int, Fraction] = {}
        for m1, c1 in self._terms.items():
            for m2, c2 in other._terms.items():
                g = math.gcd(m1, m2)
                m = (m1 // g) * (m2 // g)
                c = c1 * c2 * g
                out[m] = out.get(m, Fraction(0)) + c
        return Surd(out)

    __rmul__ = __mul__

    def __eq__(self, other: object) -> bool:
        try:
            return (self - _coerce(other)).is_zero()
        except TypeError:
            return NotImplemented

    def __hash__(self) -> int:
        if self.is_rational():  # equal to an int or Fraction, so it must hash like one
            return hash(self._terms.get(1, Fraction(0)))
        return hash(tuple(sorted(self._terms.items())))

    def __lt__(self, other: Any) -> bool:
        return (self - _coerce(other)).sign() < 0

    def __le__(self, other: Any) -> bool:
        return (self - _coerce(other)).sign() <= 0

    def __gt__(self, other: Any) -> bool:
        return (self - _coerce(other)).sign() > 0

    def __ge__(self, other: Any) -> bool:
        return (self - _coerce(other)).sign() >= 0

    def __str__(self) -> str:
        if not self._terms:
            return "0"
        parts = []
        for m in sorted(self._terms):
            c = self._terms[m]
            if m == 1:
                parts.append(str(c))
            elif c == 1:
                parts.append(f"sqrt({m})")
            elif c == -1:
                parts.append(f"-sqrt({m})")
            else:
                parts.append(f"{c}*sqrt({m})")
        return " + ".join(parts).replace("+ -", "- ")

    def __repr__(self) -> str:
        return f"Surd('{self}')"


def _coerce(value: Any) -> Surd:
    if isinstance(value, Surd):
        return value
    if isinstance(value, (int, Fraction)) and not isinstance(value, bool):
        return Surd.rational(value)
    if isinstance(value, fmpq):
        return Surd.rational(Fraction(int(value.p), int(value.q)))
    raise TypeError(f"cannot use {value!r} as an exact number")


def parse_number(value: Any, field: str, *, magnitude: int | None = MAX_MAGNITUDE) -> Surd:
    """Read one design-file number exactly; raise NumberError naming ``field`` and the value.

    Accepts int, decimal.Decimal (TOML floats read with ``parse_float=Decimal`` or :func:`toml_float`),
    Fraction, float (read as its shortest decimal representation, i.e. what was written), and strings
    of the grammar; within the bounds of the module docstring (``magnitude``: the bound on each
    nonzero term, 10^-magnitude <= |term| <= 10^magnitude; None for no bound beyond the grammar's).
    """
    number = _parse_any(value, field)
    if magnitude is not None and not _moderate(number, magnitude):
        raise NumberError(f"expected a number of magnitude 0 or within [1e-{magnitude}, 1e{magnitude}] "
                          f"(every term of it), got {_short(value)}", field=field)
    return number


def _parse_any(value: Any, field: str) -> Surd:
    if isinstance(value, bool):
        raise NumberError(f"expected a number, got the boolean {value!r}", field=field)
    if isinstance(value, int):
        if abs(value) >= _MAX_INTEGER:
            raise NumberError(f"expected a number of at most {_MAX_DIGITS} digits, got an integer of "
                              f"{value.bit_length() * 30103 // 100000 + 1} digits or so", field=field)
        return Surd.rational(value)
    if isinstance(value, Fraction):
        return Surd.rational(value)
    if isinstance(value, float):
        value = decimal.Decimal(repr(value))
    if isinstance(value, UnreadableFloat):
        raise NumberError(f"expected a finite number of at most {_MAX_DIGITS} digits with an exponent of at "
                          f"most {_MAX_EXPONENT}, got {value!r}", field=field)
    if isinstance(value, decimal.Decimal):
        if value.is_finite() and len(value.as_tuple().digits) > _MAX_DIGITS:
            raise NumberError(f"expected a number of at most {_MAX_DIGITS} digits, got one of "
                              f"{len(value.as_tuple().digits)} digits", field=field)
        try:
            return Surd.rational(_decimal(str(value)))
        except _ExponentTooLarge:
            raise NumberError(f"expected a number with a decimal exponent of at most {_MAX_EXPONENT} in absolute "
                              f"value, got {_short(value)}", field=field) from None
        except ValueError:
            raise NumberError(f"expected a finite number of moderate size, got {_short(value)}", field=field) from None
    if isinstance(value, str):
        return _parse_string(value, field)
    raise NumberError(f"expected a number, got {type(value).__name__} {_short(value)}", field=field)


def _moderate(number: Surd, magnitude: int) -> bool:
    """Every term c*sqrt(m) within [10^-magnitude, 10^magnitude] in absolute value (exact: c^2 m against 10^±2k)."""
    big = 10 ** (2 * magnitude)
    for m, c in number._terms.items():
        square = c * c * m
        if not Fraction(1, big) <= square <= big:
            return False
    return True


def _short(value: Any) -> str:
    """The value for a message, shortened: a hostile value is never echoed in full."""
    text = str(value) if isinstance(value, decimal.Decimal) else repr(value)
    return text if len(text) <= 60 else f"{text[:30]}...{text[-15:]} ({len(text)} characters)"


def parse_rational(value: Any, field: str, *, magnitude: int | None = MAX_MAGNITUDE) -> Fraction:
    """Read a number that must be rational (e.g. a driver range or a tolerance)."""
    number = parse_number(value, field, magnitude=magnitude)
    if not number.is_rational():
        raise NumberError(f"expected a rational number, got irrational {_short(value)}", field=field)
    return number.as_rational()


def _parse_string(text: str, field: str) -> Surd:
    s = text.strip()
    if not s or len(s) > _MAX_DIGITS or _INNER_SPACE.search(s):
        raise NumberError(f"expected a number, got {text!r}", field=field)
    negative = _NEGATIVE_RADICAND.search(s)
    if negative and _positive_rational(negative.group(1).replace(" ", "")[1:]):
        raise NumberError(f"the radicand {negative.group(1).replace(' ', '')} of sqrt(...) is negative, in {text!r} "
                          "(a square root of a real number needs a radicand >= 0)", field=field)
    pieces = _SPLIT.split(s.replace(" ", ""))
    # pieces alternate: [first, sign, term, sign, term, ...]; first may be "" for a leading sign
    terms: list[tuple[int, str]] = []
    first = pieces[0]
    if first:
        terms.append((1, first))
    elif len(pieces) == 1:
        raise NumberError(f"expected a number, got {text!r}", field=field)
    for i in range(1, len(pieces), 2):
        sign = -1 if pieces[i] == "-" else 1
        if i + 1 >= len(pieces) or not pieces[i + 1]:
            raise NumberError(f"expected a number, got {text!r}", field=field)
        terms.append((sign, pieces[i + 1]))
    total = Surd()
    try:
        for sign, term in terms:
            total = total + _parse_term(term) * sign
    except _ExponentTooLarge:
        raise NumberError(f"expected a number with decimal exponents of at most {_MAX_EXPONENT} in absolute value, "
                          f"got {_short(text)}", field=field) from None
    except (ValueError, ZeroDivisionError, decimal.InvalidOperation):
        raise NumberError(f"expected a number, got {text!r}", field=field) from None
    except _RadicandTooLarge:
        raise NumberError(f"the radicand in {text!r} is too large: at most {_MAX_RADICAND_DIGITS} digits in its "
                          f"numerator and its denominator (its square-free part needs a factorisation)",
                          field=field) from None
    return total


def _positive_rational(text: str) -> bool:
    """Whether ``text`` is a rational of the grammar greater than 0 (for the negative-radicand message)."""
    try:
        return bool(_TERM_PLAIN.match(text)) and len(text) <= 100 and _parse_rational(text) > 0
    except (ValueError, ZeroDivisionError, ArithmeticError):
        return False


def _parse_term(term: str) -> Surd:
    if term.lower() in {"inf", "infinity", "nan"}:
        raise ValueError(term)
    plain = _TERM_PLAIN.match(term)
    if plain:
        return Surd.rational(_parse_rational(plain.group(1)))
    root = _TERM_SQRT.match(term)
    if root:
        q = _parse_rational(root.group(1)) if root.group(1) else Fraction(1)
        r = _parse_rational(root.group(2))
        if max(r.numerator, r.denominator) >= 10 ** _MAX_RADICAND_DIGITS:
            raise _RadicandTooLarge
        n = int(root.group(3)) if root.group(3) else 1
        if n == 0:
            raise ZeroDivisionError
        return Surd.sqrt_of(r) * Surd.rational(q / n)
    raise ValueError(term)


def exact_rational(value: Any, field: str) -> fmpq:
    """An exact rational (fmpq, fmpz, or any number of the grammar that is rational) as fmpq."""
    if isinstance(value, fmpq):
        return value
    if isinstance(value, fmpz):
        return fmpq(value)
    q = parse_rational(value, field)
    return fmpq(q.numerator, q.denominator)


# angles -------------------------------------------------------------------------------------------
# Where an angle is expected (a driver range, a claim range), a number of the grammar above is the
# angle in the file's unit (radians, or degrees with ``unit = "deg"``), and in radians an angle may also
# be written as a rational multiple of π: "pi", "-pi", "pi/2", "-pi/2", "3*pi/4", "2*pi", "3/2*pi".
# Such an angle is a :class:`PiMultiple`, kept exact (never rounded to radians).
_PI_ANGLE = re.compile(rf"^([+-])?(?:({_RATIONAL})\*)?pi(?:/(\d+))?$", re.ASCII)


class PiMultiple:
    """The exact angle q·π radians, q a non-zero rational (0·π is the rational angle 0)."""

    __slots__ = ("q",)

    def __init__(self, q):
        self.q = Fraction(q)
        if self.q == 0:
            raise ValueError("0·π is the rational angle 0")

    def __float__(self) -> float:
        return float(self.q) * math.pi

    def __neg__(self) -> "PiMultiple":
        return PiMultiple(-self.q)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, PiMultiple):
            return self.q == other.q
        if isinstance(other, (int, Fraction)) and not isinstance(other, bool):
            return False   # q·π (q != 0) is irrational
        return NotImplemented

    def __hash__(self) -> int:
        return hash(("pi", self.q))

    def _cmp(self, other) -> int:
        if not isinstance(other, (PiMultiple, int, Fraction)) or isinstance(other, bool):
            raise TypeError(f"cannot compare an angle with {other!r}")
        return compare_angles(self, other, "rad")

    def __lt__(self, other) -> bool:
        return self._cmp(other) < 0

    def __le__(self, other) -> bool:
        return self._cmp(other) <= 0

    def __gt__(self, other) -> bool:
        return self._cmp(other) > 0

    def __ge__(self, other) -> bool:
        return self._cmp(other) >= 0

    def __str__(self) -> str:
        return angle_text(self)

    def __repr__(self) -> str:
        return f"PiMultiple({self.q})"


Angle = Fraction | PiMultiple


def parse_angle(value: Any, field: str, unit: str = "rad") -> Angle:
    """Read one angle exactly: a rational in ``unit``, or (radians only) a rational multiple of π."""
    if isinstance(value, PiMultiple):
        if unit != "rad":
            raise NumberError(f"a multiple of π is an angle in radians, but the unit is {unit!r}", field=field)
        return value
    if isinstance(value, str) and "pi" in value:
        m = _PI_ANGLE.match(value.strip().replace(" ", "")) if len(value) <= _MAX_DIGITS else None
        if m is None or _INNER_SPACE.search(value.strip()):
            raise NumberError(f"expected an angle such as \"pi/2\", \"-3*pi/4\" or \"2*pi\" (a rational multiple "
                              f"of π), got {_short(value)}", field=field)
        if unit != "rad":
            raise NumberError(f"a multiple of π is an angle in radians, but the unit is {unit!r} (write the angle "
                              f"in {unit})", field=field)
        try:
            q = _parse_rational(m.group(2)) if m.group(2) else Fraction(1)
            if m.group(3):
                d = int(m.group(3))
                if d == 0:
                    raise ZeroDivisionError
                q /= d
        except _ExponentTooLarge:
            raise NumberError(f"expected a number with a decimal exponent of at most {_MAX_EXPONENT} in absolute "
                              f"value, got {_short(value)}", field=field) from None
        except (ValueError, ZeroDivisionError, decimal.InvalidOperation):
            raise NumberError(f"expected an angle, got {_short(value)}", field=field) from None
        if m.group(1) == "-":
            q = -q
        if q != 0 and not _moderate(Surd.rational(q), MAX_MAGNITUDE):
            raise NumberError(f"expected a multiple q·π with q of magnitude 0 or within [1e-{MAX_MAGNITUDE}, "
                              f"1e{MAX_MAGNITUDE}], got {_short(value)}", field=field)
        return Fraction(0) if q == 0 else PiMultiple(q)
    return parse_rational(value, field)


def angle_parts(value: Angle, unit: str = "rad") -> tuple[Fraction, Fraction]:
    """(r, p) with the angle = r + p·π radians, exactly."""
    if isinstance(value, PiMultiple):
        if unit != "rad":
            raise ValueError(f"a multiple of π in unit {unit!r}")
        return Fraction(0), value.q
    value = Fraction(value)
    if unit == "deg":
        return Fraction(0), value / 180
    if unit != "rad":
        raise ValueError(f"unknown angle unit {unit!r}")
    return value, Fraction(0)


def parts_arb(r: Fraction, p: Fraction) -> arb:
    """A ball holding r + p·π at the current precision."""
    out = arb(fmpq(r.numerator, r.denominator)) if r else arb(0)
    if p:
        out += arb(fmpq(p.numerator, p.denominator)) * arb.pi()
    return out


def angle_arb(value: Angle, unit: str = "rad") -> arb:
    """A ball holding the angle in radians at the current precision."""
    return parts_arb(*angle_parts(value, unit))


def parts_sign(r: Fraction, p: Fraction) -> int:
    """The exact sign of r + p·π (π is irrational: decided by Arb at a rising precision unless r or p is 0)."""
    if p == 0 or r == 0:
        return (r > 0) - (r < 0) if p == 0 else (p > 0) - (p < 0)
    prec = 64
    while True:
        with workprec(prec):
            ball = parts_arb(r, p)
            if ball > 0:
                return 1
            if ball < 0:
                return -1
        prec *= 2


def compare_angles(a: Angle, b: Angle, unit: str = "rad") -> int:
    """The exact sign of a - b (-1, 0, 1)."""
    (ra, pa), (rb, pb) = angle_parts(a, unit), angle_parts(b, unit)
    return parts_sign(ra - rb, pa - pb)


def angle_text(value: Angle) -> str:
    """The canonical text of an angle in certificates: a rational ("-8/5", in the unit), or a multiple of π
    ("pi", "-pi", "1/2*pi", "-3/4*pi", "2*pi")."""
    if isinstance(value, PiMultiple):
        if value.q == 1:
            return "pi"
        if value.q == -1:
            return "-pi"
        return f"{rational_text(value.q)}*pi"
    return rational_text(Fraction(value))
