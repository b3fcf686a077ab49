"""Canonical serialisation of kinecert certificates: exact numbers and polynomials as text, sealed JSON.

This module is shared by the producer (verify/) and the independent checker
(`kinecert.certificates.check`), so it is part of the trusted base: it imports only the
standard library and duck-types the number types it is given (python-flint's ``fmpq``/``fmpz``
are recognised by their ``numerator``/``denominator`` or ``p``/``q`` attributes, never imported).

Canonical bytes (docs/certificates.md, "Bytes")::

    json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=False).encode("utf-8")

with no trailing newline and no floats anywhere; ``"sha256"`` is the hex SHA-256 of the canonical
bytes of the document without its ``"sha256"`` field.

Numbers are exact rationals written ``"p"`` or ``"p/q"`` (lowest terms, ``q > 0``). Polynomials are
written in the grammar::

    poly     := ["-"] term (("+" | "-") term)*      (spaces around the binary + and -)
    term     := rational | [rational "*"] factor ("*" factor)*
    factor   := name ["^" int]                      (int >= 2)
    rational := digits ["/" digits]
    name     := [A-Za-z_][A-Za-z0-9_]*

e.g. ``"x^2*y - 1/3*y + 2"``; ``"0"`` is the zero polynomial.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import re
import secrets
from fractions import Fraction

__all__ = [
    "TooLarge",
    "canonical_bytes",
    "seal",
    "seal_digest",
    "write_certificate",
    "rational_text",
    "parse_rational",
    "polynomial_text",
    "parse_polynomial",
    "NAME_RE",
]

NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_RATIONAL_RE = re.compile(r"(-?)([0-9]+)(?:/([0-9]+))?")
_UNSIGNED_RATIONAL_RE = re.compile(r"([0-9]+)(?:/([0-9]+))?")
_FACTOR_RE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\^([0-9]+))?")
_BINARY_OP_RE = re.compile(r"\s*([+-])\s*")

# Python refuses int <-> str conversions of more than 4300 digits by default
# (sys.int_max_str_digits); rationals in certificates may be longer, so convert in chunks.
_CHUNK = 4000
_CHUNK_LIMIT = 10**_CHUNK   # computed once: building it on every call dominated certificate writing


class TooLarge(ValueError):
    """A number or polynomial is over a size limit: ``limit`` names it, ``value`` is the size found."""

    def __init__(self, limit: str, value: int, maximum: int, where: str = ""):
        self.limit, self.value, self.maximum = limit, value, maximum
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}{limit} is {value}, over the limit {maximum}")


# ---------------------------------------------------------------- integers of any length

def _digits_to_int(digits: str) -> int:
    """Exact value of a string of ASCII decimal digits, of any length."""
    if len(digits) <= _CHUNK:
        return int(digits)
    k = len(digits) // 2
    return _digits_to_int(digits[:-k]) * 10**k + _digits_to_int(digits[-k:])


def _int_to_digits(n: int) -> str:
    """Decimal digits of a non-negative integer, of any length."""
    if n < _CHUNK_LIMIT:
        return str(n)
    k = max(1, (n.bit_length() * 30103 // 100000) // 2)  # about half the number of digits
    high, low = divmod(n, 10**k)
    if high == 0:
        return _int_to_digits(low)
    return _int_to_digits(high) + _int_to_digits(low).rjust(k, "0")


# ---------------------------------------------------------------- canonical JSON

def _refuse_floats(value, path: str) -> None:
    stack = [(value, path)]
    while stack:
        v, p = stack.pop()
        if isinstance(v, float):
            raise ValueError(f"{p}: floats are not allowed in certificates (got {v!r}); "
                             "write exact rationals as strings")
        if isinstance(v, dict):
            for k, item in v.items():
                if not isinstance(k, str):
                    raise ValueError(f"{p}: object keys must be strings (got {k!r})")
                stack.append((item, f"{p}.{k}"))
        elif isinstance(v, (list, tuple)):
            for i, item in enumerate(v):
                stack.append((item, f"{p}[{i}]"))
        elif not (v is None or isinstance(v, (str, int, bool))):
            raise ValueError(f"{p}: {type(v).__name__} is not a JSON value (got {v!r})")


def canonical_bytes(doc) -> bytes:
    """The canonical UTF-8 bytes of a JSON document; refuses floats (ValueError naming the path)."""
    _refuse_floats(doc, "$")
    try:
        text = json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                          allow_nan=False)
        return text.encode("utf-8")
    except (UnicodeEncodeError, RecursionError) as exc:
        raise ValueError(f"$: document has no canonical encoding ({exc})") from None


def seal_digest(doc: dict) -> str:
    """Hex SHA-256 of the canonical bytes of ``doc`` without its ``"sha256"`` field."""
    body = {k: v for k, v in doc.items() if k != "sha256"}
    return hashlib.sha256(canonical_bytes(body)).hexdigest()


def seal(doc: dict) -> dict:
    """A deep copy of ``doc`` with ``"sha256"`` set to its seal."""
    if not isinstance(doc, dict):
        raise ValueError(f"$: a certificate is a JSON object, got {type(doc).__name__}")
    sealed = copy.deepcopy({k: v for k, v in doc.items() if k != "sha256"})
    sealed["sha256"] = seal_digest(sealed)
    return sealed


def write_certificate(doc: dict, path) -> dict:
    """Seal ``doc`` and write its canonical bytes to ``path`` atomically; returns the sealed copy."""
    sealed = seal(doc)
    data = canonical_bytes(sealed)
    path = os.fspath(path)
    folder, name = os.path.split(os.path.abspath(path))
    # a temporary name in the same folder (so os.replace is atomic), created with mode 0o666
    # filtered by the umask like any other file (tempfile.mkstemp would force 0o600)
    tmp = os.path.join(folder, f".{name}.{os.getpid()}.{secrets.token_hex(6)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return sealed


# ---------------------------------------------------------------- rationals

def _as_fraction(q) -> Fraction:
    if isinstance(q, bool) or isinstance(q, float):
        raise ValueError(f"not an exact rational: {q!r}")
    if isinstance(q, Fraction):
        return q
    if isinstance(q, int):
        return Fraction(q)
    if isinstance(q, str):
        return parse_rational(q)
    for num_attr, den_attr in (("numerator", "denominator"), ("p", "q")):
        if hasattr(q, num_attr) and hasattr(q, den_attr):
            num, den = getattr(q, num_attr), getattr(q, den_attr)
            if callable(num) or callable(den):
                continue
            num, den = int(num), int(den)
            if den == 0:
                raise ValueError(f"zero denominator in {q!r}")
            return Fraction(num, den)
    raise ValueError(f"not an exact rational: {q!r} ({type(q).__name__})")


def rational_text(q) -> str:
    """``"p"`` or ``"p/q"`` in lowest terms with ``q > 0`` for an exact rational.

    Accepts int, Fraction, numeric strings of the rational grammar, and any object with
    integer ``numerator``/``denominator`` or ``p``/``q`` (python-flint ``fmpq``/``fmpz``).
    Floats and bools are refused.
    """
    f = _as_fraction(q)
    sign = "-" if f < 0 else ""
    num = _int_to_digits(abs(f.numerator))
    if f.denominator == 1:
        return sign + num
    return f"{sign}{num}/{_int_to_digits(f.denominator)}"


def parse_rational(text: str, max_digits: int | None = None, canonical: bool = False) -> Fraction:
    """Exact value of ``-?[0-9]+(/[0-9]+)?`` (denominator > 0); ValueError for anything else.

    With ``max_digits``, a numerator or denominator longer than that raises TooLarge. With ``canonical``,
    only the text ``rational_text`` writes is accepted (lowest terms, "0" unsigned, no leading zeros,
    no "/1"): one number, one spelling.
    """
    if not isinstance(text, str):
        raise ValueError(f"a rational must be a string 'p' or 'p/q', got {text!r}")
    m = _RATIONAL_RE.fullmatch(text)
    if m is None:
        shown = text if len(text) <= 40 else text[:40] + "..."
        raise ValueError(f"not a rational 'p' or 'p/q': {shown!r}")
    sign, num, den = m.groups()
    if max_digits is not None:
        longest = max(len(num), len(den or ""))
        if longest > max_digits:
            raise TooLarge("integer digits", longest, max_digits)
    p = _digits_to_int(num)
    q = _digits_to_int(den) if den is not None else 1
    if q == 0:
        raise ValueError(f"zero denominator in {text!r}")
    value = Fraction(-p if sign else p, q)
    if canonical and (value.denominator != q or (p == 0 and sign) or (num != "0" and num[0] == "0")
                      or (den is not None and (q == 1 or den[0] == "0"))):
        shown = text if len(text) <= 40 else text[:40] + "..."
        raise ValueError(f"not a canonical rational (lowest terms, no sign on 0, no leading zeros, no /1): "
                         f"{shown!r}, written {rational_text(value)!r}")
    return value


# ---------------------------------------------------------------- polynomials

def _combine(terms, nvars: int) -> dict:
    combined: dict = {}
    for exps, coef in terms:
        exps = tuple(exps)
        if len(exps) != nvars or any(isinstance(e, bool) or not isinstance(e, int) or e < 0
                                     for e in exps):
            raise ValueError(f"exponent tuple {exps!r} is not {nvars} non-negative integers")
        combined[exps] = combined.get(exps, Fraction(0)) + _as_fraction(coef)
    return {e: c for e, c in combined.items() if c != 0}


def polynomial_text(terms, variables) -> str:
    """Deterministic text of a polynomial given as (exponent tuple, rational coefficient) pairs.

    Terms with equal exponents are added, zero coefficients dropped, the rest sorted by
    exponent tuple descending (lexicographic, in ``variables`` order); ``"0"`` if none is left.
    """
    variables = list(variables)
    for name in variables:
        if not isinstance(name, str) or NAME_RE.fullmatch(name) is None:
            raise ValueError(f"not a variable name: {name!r}")
    combined = _combine(terms, len(variables))
    if not combined:
        return "0"
    out = []
    for k, exps in enumerate(sorted(combined, reverse=True)):
        coef = combined[exps]
        factors = [name if e == 1 else f"{name}^{e}"
                   for name, e in zip(variables, exps) if e > 0]
        magnitude = rational_text(abs(coef))
        if not factors:
            body = magnitude
        elif abs(coef) == 1:
            body = "*".join(factors)
        else:
            body = magnitude + "*" + "*".join(factors)
        if k == 0:
            out.append(("-" if coef < 0 else "") + body)
        else:
            out.append((" - " if coef < 0 else " + ") + body)
    return "".join(out)


def parse_polynomial(text: str, variables, *, max_terms: int | None = None,
                     max_degree: int | None = None, max_digits: int | None = None) -> dict:
    """Exact polynomial ``{exponent tuple: Fraction}`` (no zero coefficients) of ``text``.

    ``variables`` fixes the names allowed and the order of exponents. ValueError for text
    outside the grammar or an unknown name; TooLarge (a ValueError) when the number of terms,
    a total degree or an integer's digits exceed the given limits.
    """
    if not isinstance(text, str):
        raise ValueError(f"a polynomial must be a string, got {type(text).__name__}")
    index = {name: i for i, name in enumerate(variables)}
    nvars = len(index)
    if max_terms is not None:
        rough = text.count("+") + text.count("-") + 1
        if rough > max_terms:
            raise TooLarge("polynomial terms", rough, max_terms)
    first_sign = -1 if text.startswith("-") else 1
    pieces = _BINARY_OP_RE.split(text[1:] if first_sign < 0 else text)
    # pieces = [term, op, term, op, ..., term]
    terms_text = pieces[0::2]
    signs = [first_sign] + [-1 if op == "-" else 1 for op in pieces[1::2]]
    result: dict = {}
    for sign, term in zip(signs, terms_text):
        exps, coef = _parse_term(term, index, nvars, text, max_digits, max_degree)
        degree = sum(exps)
        if max_degree is not None and degree > max_degree:
            raise TooLarge("total degree", degree, max_degree)
        result[exps] = result.get(exps, Fraction(0)) + sign * coef
    return {e: c for e, c in result.items() if c != 0}


def _parse_term(term: str, index: dict, nvars: int, text: str, max_digits, max_degree):
    shown = text if len(text) <= 60 else text[:60] + "..."
    if term == "":
        raise ValueError(f"empty term in polynomial {shown!r}")
    factors = term.split("*")
    coef = Fraction(1)
    m = _UNSIGNED_RATIONAL_RE.fullmatch(factors[0])
    if m is not None:
        coef = parse_rational(factors[0], max_digits)
        factors = factors[1:]
    exps = [0] * nvars
    for factor in factors:
        fm = _FACTOR_RE.fullmatch(factor)
        if fm is None:
            raise ValueError(f"bad factor {factor!r} in polynomial {shown!r}")
        name, power = fm.groups()
        if name not in index:
            raise ValueError(f"unknown name {name!r} in polynomial {shown!r}")
        if power is None:
            e = 1
        else:
            if max_degree is not None and len(power) > 18:
                raise TooLarge("total degree", 10**18, max_degree)
            e = _digits_to_int(power)
            if e < 2:
                raise ValueError(f"exponent {power} must be >= 2 in polynomial {shown!r}")
        exps[index[name]] += e
    return tuple(exps), coef
