"""Reading untrusted certificate bytes: JSON without floats, duplicates or oversized values, the size
limits (``Limits``), the checker's errors and the structural readers that name the offending field."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import stat
from fractions import Fraction

from kinecert.certificates import canonical


FORMAT = "kinecert.certificate/1"

KINDS = ("krawczyk", "exclusion", "paving", "branch", "range-bound", "identity", "rank", "separation",
         "merge", "composite", "branch-max", "tower-norm", "partial", "morphing-error", "family-norm",
         "family-instance")

VERDICTS = ("PROVED", "REFUTED", "UNDECIDED")

TOP_LEVEL = ("format", "kind", "claim", "verdict", "problem", "method", "data", "provenance", "sha256")

MAX_REASONS = 50

_HEX64 = re.compile(r"[0-9a-f]{64}")

def _show(value) -> str:
    """Short text of a number for a message (Python refuses str() of very long integers)."""
    if isinstance(value, (int, Fraction)) and not isinstance(value, bool):
        text = canonical.rational_text(value)
        return text if len(text) <= 60 else f"{text[:24]}...({len(text)} characters)"
    return str(value)

@dataclasses.dataclass(frozen=True)
class Limits:
    """Size limits on untrusted input; anything over a limit is refused as unreadable."""

    max_file_bytes: int = 64 * 1024 * 1024
    max_depth: int = 64                  # JSON nesting depth (the top-level object is depth 1)
    max_boxes: int = 2_000_000           # entries of any list of boxes: tree nodes, roots, pieces
    max_terms: int = 10_000              # terms of one polynomial
    max_degree: int = 64                 # total degree of a term
    max_integer_digits: int = 10_000     # decimal digits of a numerator or denominator (in strings)
    max_json_integer_digits: int = 30    # decimal digits of a JSON integer (counts, indices, precisions)
    max_interval_work: int = 5_000_000   # interval operations x (1 + prec // 128), whole document (~1 min)
    max_prec: int = 4096                 # bits of working precision
    max_variables: int = 200             # variables + parameters of the problem
    max_total_terms: int = 2_000_000     # terms parsed, derived and multiplied, and matrix steps
    max_matrix_dim: int = 200            # rows or columns of a rank certificate's matrix
    max_composite_depth: int = 4         # documents nested in composites (the top level is 1)
    max_radicals: int = 10               # radicals adjoined by a tower-norm construction
    max_tower_degree: int = 4096         # degree bound (hence evaluations) of a tower-norm identity
    max_family_work: int = 50_000_000    # family-norm: coefficient multiplications x grid points (~1 min)

DEFAULT_LIMITS = Limits()

class CheckerError(Exception):
    """Base class of the checker's errors (all of them mean: the input cannot be checked)."""

class UnreadableCertificate(CheckerError):
    """Not a readable certificate: not UTF-8 JSON, duplicate keys, floats, wrong format, ..."""

class LimitExceeded(UnreadableCertificate):
    """Input over one of the ``Limits``; ``limit`` names it, ``value`` is what was found."""

    def __init__(self, where: str, limit: str, value, maximum):
        self.where, self.limit, self.value, self.maximum = where, limit, value, maximum
        super().__init__(f"{where}: {limit} is {_show(value)}, over the limit {_show(maximum)}")

class _Invalid(Exception):
    """A structural defect that stops the check of this document (becomes one reason)."""

    def __init__(self, path: str, message: str):
        super().__init__(f"{path}: {message}")
        self.path, self.message = path, message

def _reject_float(text):
    raise UnreadableCertificate(f"floats are not allowed (found {text[:40]})")

def _reject_constant(text):
    raise UnreadableCertificate(f"{text} is not allowed in a certificate")

def _no_duplicates(pairs):
    obj = {}
    for key, value in pairs:
        if key in obj:
            raise UnreadableCertificate(f"duplicate JSON key {key[:60]!r}")
        obj[key] = value
    return obj

def _check_depth(doc, max_depth: int) -> None:
    stack = [(doc, 1)]
    while stack:
        value, depth = stack.pop()
        if depth > max_depth:
            raise LimitExceeded("$", "JSON nesting depth", f"more than {max_depth}", max_depth)
        if isinstance(value, dict):
            children = value.values()
        elif isinstance(value, list):
            children = value
        else:
            continue
        for child in children:
            if isinstance(child, (dict, list)):
                stack.append((child, depth + 1))

def parse_certificate(data: bytes, limits: Limits = DEFAULT_LIMITS, where: str = "$") -> dict:
    """Parse certificate bytes into a JSON object, refusing malformed or oversized input."""
    if len(data) > limits.max_file_bytes:
        raise LimitExceeded(where, "file size (bytes)", len(data), limits.max_file_bytes)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UnreadableCertificate(f"{where}: not UTF-8 ({exc.reason} at byte {exc.start})") from None

    def parse_int(digits: str):
        n = len(digits.lstrip("-"))
        if n > limits.max_json_integer_digits:   # located (named by its JSON path) after parsing
            return _LongInteger(n)
        return int(digits)

    try:
        doc = json.loads(text, object_pairs_hook=_no_duplicates, parse_float=_reject_float,
                         parse_constant=_reject_constant, parse_int=parse_int)
    except CheckerError as exc:
        if isinstance(exc, LimitExceeded):
            raise
        raise UnreadableCertificate(f"{where}: {exc}") from None
    except RecursionError:
        raise LimitExceeded(where, "JSON nesting depth", "beyond the parser's recursion limit",
                            limits.max_depth) from None
    except ValueError as exc:  # json.JSONDecodeError is a ValueError
        raise UnreadableCertificate(f"{where}: not JSON ({exc})") from None
    _check_depth(doc, limits.max_depth)
    if not isinstance(doc, dict):
        raise UnreadableCertificate(f"{where}: a certificate is a JSON object, got {_type(doc)}")
    _refuse_long_integers(doc, limits)
    return doc

class _LongInteger:
    """A JSON integer over ``Limits.max_json_integer_digits``, kept until its path is known."""

    def __init__(self, digits: int):
        self.digits = digits

def _refuse_long_integers(doc, limits: Limits) -> None:
    stack = [doc]   # a first walk without paths (the common case: none); the paths only to name one
    while stack:
        value = stack.pop()
        if isinstance(value, dict):
            stack.extend(value.values())
        elif isinstance(value, list):
            stack.extend(value)
        elif isinstance(value, _LongInteger):
            break
    else:
        return
    stack = [(doc, "$")]
    while stack:
        value, path = stack.pop()
        if isinstance(value, _LongInteger):
            raise LimitExceeded(path, "JSON integer digits (integers are counts, indices and precisions; exact "
                                      "numbers are strings)", value.digits, limits.max_json_integer_digits)
        if isinstance(value, dict):
            stack.extend((v, f"{path}.{k[:40]}") for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, f"{path}[{i}]") for i, v in enumerate(value))

def load_certificate(path, limits: Limits = DEFAULT_LIMITS) -> dict:
    """Read and parse one certificate file (raises UnreadableCertificate / LimitExceeded)."""
    where = os.fspath(path)
    try:   # opened without blocking and checked to be a regular file first: a FIFO or device never hangs
        fd = os.open(where, os.O_RDONLY | os.O_NONBLOCK)
        with os.fdopen(fd, "rb") as handle:
            info = os.fstat(handle.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise UnreadableCertificate(f"{where}: not a regular file (a certificate is a file)")
            if info.st_size > limits.max_file_bytes:
                raise LimitExceeded(where, "file size (bytes)", info.st_size, limits.max_file_bytes)
            data = handle.read(limits.max_file_bytes + 1)
    except OSError as exc:
        raise UnreadableCertificate(f"{where}: cannot read ({exc.strerror or exc})") from None
    return parse_certificate(data, limits, where)

def _type(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    return {dict: "an object", list: "a list", str: "a string", int: "an integer",
            type(None): "null"}.get(type(value), type(value).__name__)

def _object(value, path: str, required, optional=()) -> dict:
    if not isinstance(value, dict):
        raise _Invalid(path, f"expected an object, got {_type(value)}")
    missing = [k for k in required if k not in value]
    if missing:
        raise _Invalid(path, "missing field(s) " + ", ".join(missing))
    unknown = sorted(set(value) - set(required) - set(optional))
    if unknown:
        raise _Invalid(path, "unknown field(s) " + ", ".join(repr(k[:40]) for k in unknown[:5]))
    return value

def _list(value, path: str, length: int | None = None) -> list:
    if not isinstance(value, list):
        raise _Invalid(path, f"expected a list, got {_type(value)}")
    if length is not None and len(value) != length:
        raise _Invalid(path, f"expected {length} entries, got {len(value)}")
    return value

def _str(value, path: str) -> str:
    if not isinstance(value, str):
        raise _Invalid(path, f"expected a string, got {_type(value)}")
    return value

def _int(value, path: str, lo: int | None = None, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise _Invalid(path, f"expected an integer, got {_type(value)}")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise _Invalid(path, f"integer {_show(value)} out of range [{_show(lo)}, {_show(hi)}]")
    return value

class _Reader:
    """Reads the numeric fields of one document under the limits."""

    def __init__(self, limits: Limits, budget: list | None = None, work: list | None = None):
        self.limits = limits
        self.budget = [0] if budget is None else budget   # work charged so far, shared with parts
        self.work = [0] if work is None else work         # interval work so far, shared with parts

    def charge_work(self, units: int) -> None:
        """Count interval work (see _Arith) against the document's ``Limits.max_interval_work``."""
        self.work[0] += units
        if self.work[0] > self.limits.max_interval_work:
            raise LimitExceeded("data", "interval work (operations x precision weight)", self.work[0],
                                self.limits.max_interval_work)

    def charge(self, terms: int, path: str) -> None:
        """Count ``terms`` (polynomial terms or exact steps) against the document's total."""
        self.budget[0] += terms
        if self.budget[0] > self.limits.max_total_terms:
            raise LimitExceeded(path, "total polynomial terms (parsed, derived and multiplied)",
                                self.budget[0], self.limits.max_total_terms)

    def rational(self, value, path: str) -> Fraction:
        if not isinstance(value, str):
            raise _Invalid(path, f"expected a rational string 'p' or 'p/q', got {_type(value)}")
        try:
            return canonical.parse_rational(value, self.limits.max_integer_digits, canonical=True)
        except canonical.TooLarge as exc:
            raise LimitExceeded(path, exc.limit, exc.value, exc.maximum) from None
        except ValueError as exc:
            raise _Invalid(path, str(exc)) from None

    def point(self, value, path: str, n: int) -> list:
        return [self.rational(v, f"{path}[{i}]") for i, v in enumerate(_list(value, path, n))]

    def box(self, value, path: str, n: int) -> list:
        out = []
        for i, pair in enumerate(_list(value, path, n)):
            lo, hi = self.point(pair, f"{path}[{i}]", 2)
            if lo > hi:
                raise _Invalid(f"{path}[{i}]", f"lower end {_show(lo)} above upper end {_show(hi)}")
            out.append((lo, hi))
        return out

    def matrix(self, value, path: str, n: int) -> list:
        return [self.point(row, f"{path}[{i}]", n) for i, row in enumerate(_list(value, path, n))]

    def prec(self, value, path: str) -> int:
        prec = _int(value, path, lo=2)
        if prec > self.limits.max_prec:
            raise LimitExceeded(path, "precision (bits)", prec, self.limits.max_prec)
        return prec

    def count(self, value, path: str, what: str) -> list:
        items = _list(value, path)
        if len(items) > self.limits.max_boxes:
            raise LimitExceeded(path, f"number of {what}", len(items), self.limits.max_boxes)
        return items

    def polynomial(self, value, path: str, names) -> dict:
        text = _str(value, path)
        try:
            poly = canonical.parse_polynomial(
                text, names, max_terms=self.limits.max_terms, max_degree=self.limits.max_degree,
                max_digits=self.limits.max_integer_digits)
        except canonical.TooLarge as exc:
            raise LimitExceeded(path, exc.limit, exc.value, exc.maximum) from None
        except ValueError as exc:
            raise _Invalid(path, str(exc)) from None
        self.charge(len(poly), path)
        return poly

def _indices(value, path: str, count: int, size: int) -> list:
    """``count`` strictly increasing indices in [0, size)."""
    out = [_int(v, f"{path}[{i}]", 0, size - 1) for i, v in enumerate(_list(value, path, count))]
    if any(a >= b for a, b in zip(out, out[1:])):
        raise _Invalid(path, "indices must be strictly increasing")
    return out

def _header(doc) -> dict:
    """Best-effort kind, claim, verdict and assumptions of a (possibly invalid) document."""
    out = {"kind": None, "claim": None, "verdict": None, "unverified_assumptions": []}
    if not isinstance(doc, dict):
        return out
    for key in ("kind", "verdict"):
        if isinstance(doc.get(key), str):
            out[key] = doc[key]
    if isinstance(doc.get("claim"), dict):
        out["claim"] = doc["claim"]
    prov = doc.get("provenance")
    if isinstance(prov, dict) and isinstance(prov.get("unverified_assumptions"), list):
        out["unverified_assumptions"] = [a for a in prov["unverified_assumptions"] if isinstance(a, str)]
    return out
