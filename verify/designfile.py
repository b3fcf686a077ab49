"""Reading design files (TOML): exact numbers, strict fields, and dispatch on the ``format`` key.

Floats are read as decimals (``parse_float=numbers.toml_float``, a Decimal) so ``0.1`` means 1/10. Every
error is a DesignError naming the file, the field (a dotted path such as ``legs[1].length``) and the
value. Bounds on the file itself: :func:`read_toml`; on numbers: verify/arith/numbers.py; a claim's own
``seconds`` within [1e-6, 1e308] (MIN_SECONDS, MAX_SECONDS).
"""

from __future__ import annotations

import hashlib
import re
import sys
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from .arith.numbers import Angle, PiMultiple, Surd, angle_text, compare_angles, parse_angle, parse_number, \
    parse_rational, toml_float
from .arith.precision import DEFAULT_PREC, MAX_PREC
from .errors import DesignError, InputError
from .verdicts import Verdict

MAX_FILE_BYTES = 4 * 1024 * 1024
CLAIM_COMMON = ("kind", "expect", "seconds", "max_boxes", "max_prec")
# a claim's own time budget: a finite positive float (the command line's --seconds caps it anyway)
MIN_SECONDS, MAX_SECONDS = Fraction(1, 10 ** 6), Fraction(10 ** 308)


@dataclass
class Claim:
    """One ``[[claims]]`` entry: its index, kind, expected verdict, budgets and remaining fields."""

    index: int
    kind: str
    expect: Verdict
    fields: dict[str, Any]
    seconds: float | None = None
    max_boxes: int | None = None
    max_prec: int | None = None

    def where(self, name: str) -> str:
        return f"claims[{self.index}].{name}"


@dataclass
class Design:
    """A parsed design file: its format, name, the model object and its claims."""

    path: str
    format: str
    name: str
    model: Any
    claims: list[Claim]
    sha256: str


def read_toml(path: str | Path) -> tuple[dict, bytes]:
    """Load a TOML file with exact decimals; DesignError (naming the file) if unreadable.

    Bounds (bad input beyond them): at most MAX_FILE_BYTES bytes; arrays and tables nested at most
    MAX_NESTING deep (also through dotted keys); integers of at most ``sys.get_int_max_str_digits()``
    digits (Python's limit for exact integer text, 4300 by default; numbers.py refuses more than
    4000 digits in any number anyway).
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise DesignError(f"cannot read the file: {exc.strerror}", file=str(path)) from None
    if len(data) > MAX_FILE_BYTES:
        raise DesignError(f"file is larger than {MAX_FILE_BYTES} bytes", file=str(path))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise DesignError("the file is not UTF-8 text", file=str(path)) from None
    try:
        doc = tomllib.loads(text, parse_float=toml_float)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError(f"not valid TOML: {exc}", file=str(path)) from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise DesignError(f"the nesting of arrays and tables is too deep (at most {MAX_NESTING} levels)",
                          file=str(path)) from None
    except ValueError:  # an integer longer than Python's int-string limit (the only other ValueError)
        raise _long_integer_error(text, str(path)) from None
    _check_nesting(doc, str(path))
    return doc, data


MAX_NESTING = 32  # levels of arrays and tables below the top level; a design needs four at most


def _check_nesting(doc: dict, path: str) -> None:
    """DesignError naming the first field nested deeper than MAX_NESTING (iterative: no recursion)."""
    stack = [(doc, "", 0)]
    while stack:
        value, where, depth = stack.pop()
        if depth > MAX_NESTING:
            raise DesignError(f"the nesting of arrays and tables is too deep (at most {MAX_NESTING} levels)",
                              field=_short_field(where), file=path)
        if isinstance(value, dict):
            stack.extend((v, f"{where}.{k}" if where else str(k), depth + 1) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, f"{where}[{i}]", depth + 1) for i, v in enumerate(value))


def _short_field(where: str) -> str:
    return where if len(where) <= 200 else where[:197] + "..."


_INTEGER_TOKEN = re.compile(r"(?<![0-9A-Za-z_.])[+-]?[0-9][0-9_]*")


def _digits(token: str) -> int:
    return sum(ch.isdigit() for ch in token)


def _long_integer_error(text: str, path: str) -> DesignError:
    """The error for an integer beyond Python's int-string limit, naming its line and its field.

    The field is found by parsing the file again with one long digit run replaced by a marker string
    (and the other long ones by 0); a run inside a string then breaks the TOML, and the next is tried.
    """
    limit = sys.get_int_max_str_digits()
    long_ones = [m for m in _INTEGER_TOKEN.finditer(text) if limit and _digits(m.group()) > limit]
    if not long_ones:
        return DesignError("not valid TOML: a value is out of range", file=path)

    def error(k: int, field: str | None) -> DesignError:
        m = long_ones[k]
        line = text.count("\n", 0, m.start()) + 1
        return DesignError(f"line {line}: an integer of {_digits(m.group())} digits (at most {limit})",
                           field=field, file=path)

    marker = f"kinecert-long-integer-{hashlib.sha256(text.encode()).hexdigest()[:16]}"
    for k in range(min(len(long_ones), 8)):
        pieces, end = [], 0
        for j, m in enumerate(long_ones):
            pieces += [text[end:m.start()], f'"{marker}"' if j == k else "0"]
            end = m.end()
        pieces.append(text[end:])
        try:
            doc = tomllib.loads("".join(pieces), parse_float=toml_float)
        except (ValueError, RecursionError):  # this run was not an integer (inside a string, ...)
            continue
        stack = [(doc, "")]
        while stack:
            value, where = stack.pop()
            if isinstance(value, dict):
                stack.extend((v, f"{where}.{key}" if where else str(key)) for key, v in value.items())
            elif isinstance(value, list):
                stack.extend((v, f"{where}[{i}]") for i, v in enumerate(value))
            elif value == marker:
                return error(k, _short_field(where))
    return error(0, None)


class Fields:
    """Strict access to a TOML table: required/optional keys, typed and exact, errors name the path."""

    def __init__(self, table: Any, where: str, allowed: Iterable[str]):
        if not isinstance(table, dict):
            raise DesignError(f"expected a table, got {_show(table)}", field=where or "(top level)")
        self.table = table
        self.where = where
        allowed = set(allowed)
        for key in table:
            if key not in allowed:
                raise DesignError(f"unknown field (allowed: {', '.join(sorted(allowed))})",
                                  field=self.path(key))

    def path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def has(self, key: str) -> bool:
        return key in self.table

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self.table:
            if default is ...:
                raise DesignError("missing required field", field=self.path(key))
            return default
        return self.table[key]

    def string(self, key: str, default: Any = ..., choices: Iterable[str] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise DesignError(f"expected a string, got {_show(value)}", field=self.path(key))
        if choices is not None and value not in choices:
            raise DesignError(f"expected one of {', '.join(choices)}, got {value!r}", field=self.path(key))
        return value

    def number(self, key: str, default: Any = ...) -> Surd:
        value = self.raw(key, default)
        if isinstance(value, Surd):
            return value
        return parse_number(value, self.path(key))

    def rational(self, key: str, default: Any = ...) -> Fraction:
        value = self.raw(key, default)
        if isinstance(value, Fraction):
            return value
        return parse_rational(value, self.path(key))

    def integer(self, key: str, default: Any = ..., minimum: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise DesignError(f"expected an integer, got {_show(value)}", field=self.path(key))
        if minimum is not None and value < minimum:
            raise DesignError(f"expected an integer >= {minimum}, got {value}", field=self.path(key))
        return value

    def boolean(self, key: str, default: Any = ...) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise DesignError(f"expected true or false, got {_show(value)}", field=self.path(key))
        return value

    def array(self, key: str, default: Any = ..., length: int | None = None) -> list:
        value = self.raw(key, default)
        if not isinstance(value, list):
            raise DesignError(f"expected an array, got {_show(value)}", field=self.path(key))
        if length is not None and len(value) != length:
            raise DesignError(f"expected {length} entries, got {len(value)}", field=self.path(key))
        return value

    def tables(self, key: str) -> list:
        value = self.raw(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise DesignError(f"expected an array of tables ([[{key}]]), got {_show(value)}", field=self.path(key))
        return value


def number_pair(value: Any, where: str, rational: bool = False) -> tuple:
    """A two-number array such as a point [x, y] or an interval [lo, hi]."""
    if not isinstance(value, list) or len(value) != 2:
        raise DesignError(f"expected a pair [a, b], got {_show(value)}", field=where)
    read = parse_rational if rational else parse_number
    return read(value[0], f"{where}[0]"), read(value[1], f"{where}[1]")


def increasing_interval(value: Any, where: str) -> tuple[Fraction, Fraction]:
    lo, hi = number_pair(value, where, rational=True)
    if not lo < hi:
        raise DesignError(f"expected an increasing interval [lo, hi], got [{lo}, {hi}]", field=where)
    return lo, hi


FULL_TURN = "full"


def angle_interval(value: Any, where: str, unit: str = "rad") -> tuple[Angle, Angle]:
    """An increasing interval of angles [lo, hi], exact (verify/arith/numbers.py ``parse_angle``: rationals in
    ``unit``, or multiples of π in radians), or ``"full"``: the whole turn [0, 2π] ([0, 360] in degrees)."""
    if value == FULL_TURN:
        return (Fraction(0), PiMultiple(2)) if unit == "rad" else (Fraction(0), Fraction(360))
    if not isinstance(value, list) or len(value) != 2:
        raise DesignError(f"expected a pair [lo, hi] of angles or \"{FULL_TURN}\", got {_show(value)}", field=where)
    lo, hi = (parse_angle(v, f"{where}[{k}]", unit) for k, v in enumerate(value))
    if compare_angles(lo, hi, unit) >= 0:
        raise DesignError(f"expected an increasing interval [lo, hi], got [{angle_text(lo)}, {angle_text(hi)}]",
                          field=where)
    return lo, hi


def parse_claims(top: Fields, extra_fields: dict[str, tuple[str, ...]]) -> list[Claim]:
    """The ``[[claims]]`` array: each kind's allowed fields in ``extra_fields``; common fields checked here."""
    claims = []
    for i, table in enumerate(top.tables("claims")):
        where = f"claims[{i}]"
        if not isinstance(table, dict) or "kind" not in table:
            raise DesignError("missing required field", field=f"{where}.kind")
        kind = table["kind"]
        if kind not in extra_fields:
            raise DesignError(f"unknown claim kind {kind!r} (known: {', '.join(extra_fields)})", field=f"{where}.kind")
        f = Fields(table, where, CLAIM_COMMON + extra_fields[kind])
        expect = Verdict(f.string("expect", "PROVED", choices=[v.value for v in Verdict]))
        seconds = None
        if f.has("seconds"):
            s = parse_rational(f.raw("seconds"), f.path("seconds"), magnitude=None)  # bounded just below
            if not MIN_SECONDS <= s <= MAX_SECONDS:
                raise DesignError(f"expected a number of seconds in [1e-6, 1e308], got {_show_number(s)}",
                                  field=f.path("seconds"))
            seconds = float(s)
        max_boxes = f.integer("max_boxes", None, minimum=1) if f.has("max_boxes") else None
        max_prec = f.integer("max_prec", None, minimum=DEFAULT_PREC) if f.has("max_prec") else None
        if max_prec is not None and max_prec > MAX_PREC:
            raise DesignError(f"expected at most {MAX_PREC} bits, got {max_prec}", field=f.path("max_prec"))
        rest = {k: v for k, v in table.items() if k not in CLAIM_COMMON}
        claims.append(Claim(i, kind, expect, rest, seconds, max_boxes, max_prec))
    if not claims:
        raise DesignError("a design file needs at least one [[claims]] entry", field="claims")
    return claims


Parser = Callable[[dict, str], tuple[str, Any, list[Claim]]]
"""A design format's parser: ``(doc, path) -> (name, model, claims)``, raising InputError on bad input."""


def load_design(path: str | Path, parsers: Mapping[str, Parser]) -> Design:
    """Parse and validate one design file (no proofs) with the parser of its ``format`` in ``parsers``
    (an explicit table: kinecert/formats.py). Raises InputError naming file and field."""
    doc, data = read_toml(path)
    try:
        fmt = doc.get("format")
        if fmt is None:
            raise DesignError("missing required field", field="format")
        if not isinstance(fmt, str) or fmt not in parsers:
            raise DesignError(f"unsupported format {fmt!r} (supported: {', '.join(sorted(parsers))})",
                              field="format")
        name, model, claims = parsers[fmt](doc, str(path))
    except InputError as exc:
        raise exc.in_file(str(path)) from None
    return Design(str(path), fmt, name, model, claims, hashlib.sha256(data).hexdigest())


def _show_number(q: Fraction) -> str:
    """A rational for a message: exact when short, else its magnitude."""
    text = str(q)
    return text if len(text) <= 40 else f"a number of about 1e{len(str(abs(q.numerator))) - len(str(q.denominator))}"


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
