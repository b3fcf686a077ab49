"""Independent checker: re-verifies a kinecert certificate (format kinecert.certificate/1) from the file alone.

What it trusts, and nothing else:

* Python's ``json`` parser and ``hashlib.sha256``, and ``fractions.Fraction`` (exact rational
  arithmetic and comparisons);
* mpmath's interval context (``mpmath.ctx_iv``, a private instance per document, so no global
  precision is touched) for ``+ - * /`` of intervals with outward rounding at the certificate's
  ``prec``, its outward conversion of Python ints, and the exact dyadic representation of its
  endpoints (read back exactly as Fractions for every comparison; ``libmp.mpf_neg`` negates an
  endpoint exactly). A rational p/q enters as ``mpf(p) / mpf(q)``, never through a float.
  Interval square roots are used by the projection contraction and the tower-norm pin only (mpmath's
  ``sqrt`` of an interval, one of the operations DESIGN.md trusts); transcendental functions are never used; an
  integer power is a product of endpoint intervals (x**e is monotone in x, or in |x| for even e);
* ``kinecert.certificates.canonical`` (standard library only) for canonical bytes and for parsing
  rationals and polynomial text; ``kinecert.certificates.tower`` (standard library and mpmath) for the
  tower-norm kind's exact ring and complex rectangles.

It imports neither ``kinecert.verify`` nor ``kinecert.search`` (nor flint or numpy), executes nothing
from a certificate, and refuses oversized or malformed input (``Limits``) as *unreadable*. Every
interval predicate is decided on exact endpoints: "certainly true" passes, anything else fails —
an undecided comparison never reads as success.

What a valid certificate proves, per kind (F = ``problem.equations``, J = its Jacobian in
``problem.variables``, computed here exactly from the parsed terms; P = the parameter box):

* ``krawczyk``: K = y - Y F(y, P) + (I - Y J(X, P))(X - y) lies strictly inside X, with y in X, so
  F(., p) has exactly one root in X for every p in P (Krawczyk 1969, Moore 1977).
* ``exclusion``: the natural interval extension of F_i over X x P excludes 0: no root in X.
* ``paving``: a subdivision tree of the domain D whose leaves are excluded (natural form, or the
  mean-value form at a point of the box), or emptied by a Krawczyk contraction (a contract node's
  point must lie in its box, so every root of the box lies in K) or by the projection contraction
  (re-run here), or inside a certified root box; inner nodes split, or contract to a sub-box that
  holds every root. Each root's enclosure lies in its box and holds its root (it contains K of the
  box, or passes the test itself); an alias's box holds an earlier root's enclosure (the same
  root, counted once); the other enclosures are pairwise disjoint and inside D (or disjoint from
  D): F has exactly ``claim.count`` roots in D (and ``claim.claimed_count`` decides the verdict).
* ``branch``: a chain of parametric Krawczyk pieces over consecutive t intervals, glued by
  Krawczyk images at the junctions: one continuous branch x(t) of roots over the whole range.
* ``branch-max``: ``data.branch`` is checked as a branch (x(t) is the only root in piece k's box X_k
  for t in T_k). A leaf's box Z inside X_k passing the Krawczyk test over its sub-interval S of T_k
  holds one root for every t in S, which lies in X_k, so it is x(t). With q = (aX + bY + cW)/W the
  distance is |q| / sqrt(a² + b²); every leaf bounds |q| over S by the natural form, or by the
  mean-value form q(c) + q'(S)(S - c) (x(c) in a Krawczyk box at t = c inside Z; x' = -J^-1 F_t lies
  in -Y F_t + M [-r, r]^n with M = I - Y J, |M| < 1, r = |Y F_t| / (1 - |M|) in inf-norms, since
  x' = -Y F_t + M x'); q² is compared with hi² (a² + b²) exactly. The leaves cover ``data.range`` (a
  sub-range of the branch's, e.g. a claim's stroke on the chain from the assembled start), so max
  distance over it <= hi; a witness (t in data.range) whose Krawczyk box inside its piece's box holds x(t), and
  its |q| >= lo sqrt(a² + b²) shows max >= lo. ``claim.tolerance`` (optional) must agree: PROVED
  needs hi <= tolerance, REFUTED lo > tolerance. With line null: three witnesses whose determinant
  det[X_i, Y_i, W_i] and W_i exclude 0: three non-collinear tracer points, so the tracer is on no line.
* ``range-bound``: a witness value and a subdivision tree of interval / mean-value enclosures:
  max (or min) of the polynomial over the box lies in the stated bound.
* ``identity`` (exact, ``Fraction`` only): expressions (polynomial text, or JSON trees of + - * ^)
  are expanded exactly and compared term by term: p == q; each listed polynomial is zero; or
  target == sum_i multipliers[i] * relations[i] (relations default to problem.equations), so the
  target vanishes wherever every relation does; or a polynomial is non-zero at an exact point.
* ``rank`` (exact): an r x r minor of the rational matrix M has non-zero determinant (rank >= r)
  and n - r kernel vectors (M v = 0 exactly) have a non-zero (n-r) x (n-r) minor (rank <= r).
* ``separation``: S = {x in D : g_j(x, p) <= 0 for all j} (g = problem.equations). A paving of D
  whose non-"maybe" leaves have some g_j > 0 (natural enclosure) covers S by the maybe leaves;
  both seeds are certainly in S, and no chain of touching maybe leaves joins the leaves holding
  them: a connected subset of S holding one seed lies in the closed union of one component's
  leaves, so the seeds are in different connected components of S (for every p in P).
* ``merge``: a chain of boxes in D, each with every g_j <= 0 on it (natural enclosure), each
  meeting the next: its union is connected, inside S, and holds both seeds (for every p in P).
* ``composite``: every part (a full certificate, sealed, checked by these same rules, documents
  nested at most ``Limits.max_composite_depth`` deep) is valid; the claim is their conjunction.
* ``tower-norm`` (``kinecert.certificates.tower``): a dyad-by-dyad construction of the free joints in
  T_k = Q[tau][w_1..w_k]/(w_j^2 - R_j), the tracer's Phi = hom(a X + b Y + c W), and a pin t in a piece
  of data.branch (checked as kind ``branch``). Exact (every coefficient polynomial in tau vanishes at
  t = 0..d, d its structural degree bound): hom(F_i) == 0, N(Phi) == 0 (N(a + b w_k) = a^2 - b^2 R_k,
  down to Q[tau]), sigma_e(R_j) == R_j and sigma_e(Phi) == Phi for each e in pin.identical. Intervals at
  t (complex rectangles; the root of every sign prefix enclosed and separated from its negative): the
  real construction "ours" (every R_j > 0, w_j = +sqrt R_j) lies strictly inside the piece box and W != 0;
  every other conjugate of Phi not in pin.identical excludes 0; for e identical, its root at each level
  is ours times e (so its tuple is e * ours); W excludes 0 over every piece. Soundness: near t, ours is an
  analytic real root of F in the piece box, so it IS the branch (Krawczyk uniqueness), and the tracer's
  distance is Phi / (sqrt(a^2 + b^2) W prod Z^d). N(Phi) = prod_e Phi^e over the 2^k root tuples (each
  level pairs both roots), so the product of their germs at t is 0; the germs are analytic (no R_j^e
  vanishes at t) and form an integral domain, so some Phi^e == 0 near t; by the pin it is ours or an
  identical e, and then Phi^e = sigma_e(Phi)(ours) = Phi(ours). So the distance vanishes near t, hence
  (identity theorem; the branch is one analytic curve of regular roots) on the whole branch range.
  With pin.level = j > 0 the exact check is the relative norm N_{j+1..k}(Phi) == 0 in T_j instead, and
  the pin ranges over the conjugates keeping ours at levels 1..j: at our w_1..w_j that relative norm
  is the product of those 2^(k-j) conjugates, and the same germ argument runs over them only.

Work is bounded: besides the size limits, every parsed, derived (Jacobian) or multiplied term and
every exact matrix step counts against ``Limits.max_total_terms`` for the whole document.
"""

from __future__ import annotations

import dataclasses
import heapq
import json
import math
import os
import re
import stat
from fractions import Fraction
from pathlib import Path

from kinecert.certificates import canonical, models, tower, trig
from mpmath import libmp
from mpmath.ctx_iv import MPIntervalContext

__all__ = [
    "FORMAT",
    "KINDS",
    "Limits",
    "DEFAULT_LIMITS",
    "Report",
    "CheckerError",
    "UnreadableCertificate",
    "LimitExceeded",
    "load_certificate",
    "parse_certificate",
    "check_document",
    "check_file",
    "recheck_paths",
]

FORMAT = "kinecert.certificate/1"
KINDS = ("krawczyk", "exclusion", "paving", "branch", "range-bound", "identity", "rank", "separation",
         "merge", "composite", "branch-max", "tower-norm")
VERDICTS = ("PROVED", "REFUTED")
TOP_LEVEL = ("format", "kind", "claim", "verdict", "problem", "method", "data", "provenance", "sha256")
MAX_REASONS = 50
_HEX64 = re.compile(r"[0-9a-f]{64}")


# ============================================================== limits, errors, report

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


@dataclasses.dataclass
class Report:
    """Outcome of checking one certificate. ``valid`` is True only if every check passed."""

    path: str | None
    valid: bool
    kind: str | None = None
    claim: dict | None = None
    verdict: str | None = None
    reasons: list = dataclasses.field(default_factory=list)
    unverified_assumptions: list = dataclasses.field(default_factory=list)
    unreadable: bool = False
    established: str | None = None   # what the checker verified, in words (None unless valid)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


class _Invalid(Exception):
    """A structural defect that stops the check of this document (becomes one reason)."""

    def __init__(self, path: str, message: str):
        super().__init__(f"{path}: {message}")
        self.path, self.message = path, message


# ============================================================== reading JSON safely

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


# ============================================================== structural readers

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


def _derivative(poly: dict, k: int) -> dict:
    """Exact partial derivative of ``{exponents: Fraction}`` in the k-th name."""
    out: dict = {}
    for exps, coef in poly.items():
        e = exps[k]
        if e:
            key = exps[:k] + (e - 1,) + exps[k + 1:]
            out[key] = out.get(key, Fraction(0)) + coef * e
    return {e: c for e, c in out.items() if c != 0}


def _add(a: dict, b: dict, sign: int = 1) -> dict:
    """Exact a + sign * b of ``{exponents: Fraction}`` polynomials."""
    out = dict(a)
    for exps, coef in b.items():
        out[exps] = out.get(exps, Fraction(0)) + sign * coef
    return {e: c for e, c in out.items() if c != 0}


def _indices(value, path: str, count: int, size: int) -> list:
    """``count`` strictly increasing indices in [0, size)."""
    out = [_int(v, f"{path}[{i}]", 0, size - 1) for i, v in enumerate(_list(value, path, count))]
    if any(a >= b for a, b in zip(out, out[1:])):
        raise _Invalid(path, "indices must be strictly increasing")
    return out


# ============================================================== interval arithmetic

def _endpoint(mpf) -> Fraction | None:
    """Exact value of an mpmath endpoint; None for an infinite or NaN endpoint."""
    sign, man, exp, _ = mpf
    if not man:
        return Fraction(0) if mpf == libmp.fzero else None
    value = Fraction(man << exp) if exp >= 0 else Fraction(man, 1 << -exp)
    return -value if sign else value


def _lower(x) -> Fraction | None:
    return _endpoint(x._mpi_[0])


def _upper(x) -> Fraction | None:
    return _endpoint(x._mpi_[1])


def _strictly_inside(x, lo: Fraction, hi: Fraction) -> bool:
    a, b = _lower(x), _upper(x)
    return a is not None and b is not None and lo < a and b < hi


def _inside(x, lo: Fraction, hi: Fraction) -> bool:
    a, b = _lower(x), _upper(x)
    return a is not None and b is not None and lo <= a and b <= hi


def _meet(lo: Fraction, hi: Fraction, a: Fraction | None, b: Fraction | None):
    """[lo, hi] met with [a, b] (None: unbounded), or None if empty."""
    lo = lo if a is None else max(lo, a)
    hi = hi if b is None else min(hi, b)
    return (lo, hi) if lo <= hi else None


def _excludes_zero(x) -> bool:
    a, b = _lower(x), _upper(x)
    return (b is not None and b < 0) or (a is not None and a > 0)


def _magnitude(x) -> tuple:
    """(lower, upper) bounds of |v| over the interval x, exact (upper None if unbounded)."""
    a, b = _lower(x), _upper(x)
    if a is None or b is None:
        return Fraction(0), None
    return (Fraction(0) if a <= 0 <= b else min(abs(a), abs(b))), max(abs(a), abs(b))


def _box_inside(inner, outer) -> bool:
    return all(o[0] <= i[0] and i[1] <= o[1] for i, o in zip(inner, outer))


def _box_separated(p, q) -> bool:
    """Closed boxes p and q are disjoint: strictly separated in some component."""
    return any(a[1] < b[0] or b[1] < a[0] for a, b in zip(p, q))


def _point_in(point, box) -> int | None:
    """Index of the first component of ``point`` outside ``box``, or None if inside."""
    for i, (v, (lo, hi)) in enumerate(zip(point, box)):
        if not lo <= v <= hi:
            return i
    return None


class _Terms(list):
    """A compiled polynomial; ``cost`` = interval operations of one evaluation (terms + factors)."""

    cost = 0


class _Arith:
    """Interval arithmetic at one precision, in a private mpmath interval context.

    Work is bounded: every evaluation of a compiled polynomial, every Krawczyk matrix product and every
    projection step is charged to ``charge`` (operations x (1 + prec // 128), a proxy of mpmath's cost
    per operation at that precision), which raises LimitExceeded past ``Limits.max_interval_work``."""

    def __init__(self, prec: int, charge=None):
        self.ctx = MPIntervalContext()
        self.ctx.prec = prec
        self.zero = self.ctx.mpf(0)
        self.one = self.ctx.mpf(1)
        self.weight = 1 + prec // 128
        self._charge = charge

    def charge(self, ops: int) -> None:
        if self._charge is not None:
            self._charge(ops * self.weight)

    def num(self, q: Fraction):
        """Enclosure of an exact rational: mpf(p) / mpf(q), as intervals."""
        p = self.ctx.mpf(q.numerator)
        return p if q.denominator == 1 else p / self.ctx.mpf(q.denominator)

    def span(self, lo: Fraction, hi: Fraction):
        """Enclosure of the real interval [lo, hi]."""
        a = self.num(lo)
        b = a if hi == lo else self.num(hi)
        return self.ctx.make_mpf((a._mpi_[0], b._mpi_[1]))

    def intervals(self, box) -> list:
        return [self.span(lo, hi) for lo, hi in box]

    def points(self, point) -> list:
        return [self.num(v) for v in point]

    def fmt(self, x) -> str:
        return self.ctx.nstr(x, 12)

    def compile(self, poly: dict) -> list:
        """Term list [(coefficient enclosure, ((name index, exponent), ...)), ...]."""
        out = _Terms((self.num(c), tuple((i, e) for i, e in enumerate(exps) if e))
                     for exps, c in sorted(poly.items()))
        out.cost = len(out) + sum(len(m) for _, m in out)
        return out

    def _power(self, x, e: int):
        """Enclosure of {v**e : v in x}, from products of the endpoints (x**e is monotone in |v|)."""
        lo, hi = x._mpi_
        if e % 2 == 0:
            a, b = _endpoint(lo), _endpoint(hi)
            if a is not None and a >= 0:
                pass
            elif b is not None and b <= 0:
                lo, hi = libmp.mpf_neg(hi), libmp.mpf_neg(lo)
            else:
                neg_lo = libmp.mpf_neg(lo)
                na = _endpoint(neg_lo)
                hi = neg_lo if (na is None or (b is not None and na > b)) else hi
                lo = libmp.fzero
        return self.ctx.make_mpf((self._point_power(lo, e)._mpi_[0],
                                  self._point_power(hi, e)._mpi_[1]))

    def _point_power(self, v, e: int):
        base, result = self.ctx.make_mpf((v, v)), self.one
        while e:
            if e & 1:
                result = result * base
            e >>= 1
            if e:
                base = base * base
        return result

    def enclose(self, terms: list, values: list, cache: dict):
        """Natural interval extension of a compiled polynomial at interval ``values``."""
        self.charge(terms.cost if isinstance(terms, _Terms) else len(terms))
        total = self.zero
        for coef, monomial in terms:
            t = coef
            for i, e in monomial:
                if e == 1:
                    p = values[i]
                else:
                    p = cache.get((i, e))
                    if p is None:
                        p = cache[(i, e)] = self._power(values[i], e)
                t = t * p
            total = total + t
        return total

    def centred(self, system, i: int, box, centre, params):
        """Mean-value form F_i(c, P) + sum_j dF_i/dx_j(X, P) (X_j - c_j), for c in X (X convex)."""
        xs, cs = self.intervals(box), self.points(centre)
        total = self.enclose(system.F[i], cs + params, {})
        cache = {}
        for j, d in enumerate(system.J[i]):
            if d:
                total = total + self.enclose(d, xs + params, cache) * (xs[j] - cs[j])
        return total

    def project(self, system, box, params, passes: int):
        """The projection contraction of verify/projection_np.py; the contracted box, or None if empty.

        For each equation and each term t_k = c * prod x^a with an unknown v of exponent 1 or 2 whose
        cofactor R = t_k / v^e excludes 0, every root has v^e in -(sum of the other terms) / R. The
        projections of one unknown, all from the box at the start of the equation, are met; the box
        (exact rationals) is updated after each equation. Every step is inclusion-isotone, so this
        (tighter) computation gives a subset of the producer's box.
        """
        n = len(box)
        current = [list(pair) for pair in box]
        for _ in range(passes):
            for terms in system.F:
                self.charge(3 * terms.cost + len(terms) ** 2)
                values = [self.span(lo, hi) for lo, hi in current] + params
                encs = [self._term(coef, monomial, values, None) for coef, monomial in terms]
                bounds = {}
                for k, (coef, monomial) in enumerate(terms):
                    for v, e in monomial:
                        if v >= n or e not in (1, 2):
                            continue
                        rest = self._term(coef, monomial, values, v)
                        if not _excludes_zero(rest):
                            continue
                        others = self.zero
                        for l, t in enumerate(encs):
                            if l != k:
                                others = others + t
                        q = (self.zero - others) / rest
                        lo, hi = bounds.get(v, current[v])
                        piece = (_meet(lo, hi, _lower(q), _upper(q)) if e == 1
                                 else self._square_preimage(_lower(q), _upper(q), lo, hi))
                        if piece is None:
                            return None
                        bounds[v] = piece
                for v, pair in bounds.items():
                    current[v] = list(pair)
        return current

    def _term(self, coef, monomial, values, skip):
        t = coef
        for i, e in monomial:
            if i != skip:
                t = t * (values[i] if e == 1 else self._power(values[i], e))
        return t

    def _square_preimage(self, qa, qb, lo, hi):
        """The hull of {v in [lo, hi] : v^2 in [qa, qb]} (None: unbounded end), or None if empty."""
        if qb is not None and qb < 0:
            return None
        top = None if qb is None else _upper(self.ctx.sqrt(self.num(qb)))
        bottom = _lower(self.ctx.sqrt(self.num(qa))) if qa is not None and qa > 0 else Fraction(0)
        bottom = max(bottom, Fraction(0))
        pieces = [p for p in (_meet(lo, hi, bottom, top),
                              _meet(lo, hi, None if top is None else -top, -bottom)) if p is not None]
        if not pieces:
            return None
        return min(p[0] for p in pieces), max(p[1] for p in pieces)

    def meet(self, a, b):
        """The intersection of two enclosures of one value (exact endpoints); ``a`` if they are disjoint."""
        ea, eb = (_lower(a), _upper(a)), (_lower(b), _upper(b))
        if None in ea or None in eb:
            return a if None in eb else b
        lo, hi = max(ea[0], eb[0]), min(ea[1], eb[1])
        return self.span(lo, hi) if lo <= hi else a

    def krawczyk(self, system, box, point, precond, params) -> list:
        """K = y - Y F(y, P) + (I - Y J(X, P))(X - y), componentwise enclosures; F(y, P) is the natural
        form intersected with F(y, p_c) + dF/dp(y, P)(P - p_c), p_c the exact midpoint of P (mean value
        theorem in the parameters: both hold F(y, p) for every p in P)."""
        n = len(box)
        self.charge(2 * n * n + n)
        xs, ys = self.intervals(box), self.points(point)
        ys_p, xs_p = ys + params, xs + params
        cache_y, cache_x = {}, {}
        fy = [self.enclose(f, ys_p, cache_y) for f in system.F]
        ends = [(_lower(p), _upper(p)) for p in params]
        if params and system.P and all(a is not None and b is not None for a, b in ends):
            # intersect with the mean-value form in the parameters about their exact midpoints
            centre = [(a + b) / 2 for a, b in ends]
            ys_c, cache_c = ys + [self.num(c) for c in centre], {}
            for i, f in enumerate(system.F):
                v = self.enclose(f, ys_c, cache_c)
                for k, dp in enumerate(system.P[i]):
                    if ends[k][0] != ends[k][1]:
                        v = v + self.enclose(dp, ys_p, cache_y) * (params[k] - self.num(centre[k]))
                fy[i] = self.meet(fy[i], v)
        jx = [[self.enclose(d, xs_p, cache_x) for d in row] for row in system.J]
        ym = [[self.num(v) if v else None for v in row] for row in precond]
        diff = [xs[j] - ys[j] for j in range(n)]
        out = []
        for i in range(n):
            acc = ys[i]
            for k in range(n):
                if ym[i][k] is not None:
                    acc = acc - ym[i][k] * fy[k]
            for j in range(n):
                m = self.one if i == j else self.zero
                for k in range(n):
                    if ym[i][k] is not None:
                        m = m - ym[i][k] * jx[k][j]
                acc = acc + m * diff[j]
            out.append(acc)
        return out


class _System:
    """The problem's equations as exact term dicts, and compiled F and J for one context."""

    def __init__(self, polys: list, nvars: int, arith: _Arith, nparams: int = 0):
        self.polys = polys
        self.F = [arith.compile(p) for p in polys]
        self.J = [[arith.compile(_derivative(p, k)) for k in range(nvars)] for p in polys]
        self.P = [[arith.compile(_derivative(p, nvars + k)) for k in range(nparams)] for p in polys] if nvars else []


# ============================================================== the document checker

class _Check:
    """Checks one parsed document; collects reasons, raises _Invalid / LimitExceeded."""

    def __init__(self, doc: dict, limits: Limits, budget: list | None = None, depth: int = 1,
                 work: list | None = None):
        self.doc = doc
        self.read = _Reader(limits, budget, work)
        self.limits = limits
        self.depth = depth                 # nesting level of this document in composites
        self.reasons: list = []
        self.extra_failures = 0
        self.established: str | None = None
        self.part_assumptions: list = []   # unverified assumptions of composite parts
        self.assumptions: list = []        # what the checker knows it did not verify (its own words)
        self.conclusion = None             # (derived claim, verdicts that follow) set by each kind

    def fail(self, path: str, message: str) -> None:
        if len(self.reasons) < MAX_REASONS:
            self.reasons.append(f"{path}: {message}")
        else:
            self.extra_failures += 1

    # ---------------------------------------------------------------- common parts

    def run(self) -> None:
        doc = self.doc
        _object(doc, "$", TOP_LEVEL, ("design",))
        sha = _str(doc["sha256"], "sha256")
        if sha != canonical.seal_digest(doc):
            self.fail("sha256", "seal mismatch: the document is not the one that was sealed "
                                "(sha256 of its canonical bytes differs)")
        kind = _str(doc["kind"], "kind")
        if kind not in KINDS:
            raise _Invalid("kind", f"unknown kind {kind[:40]!r} (known: {', '.join(KINDS)})")
        verdict = _str(doc["verdict"], "verdict")
        if verdict not in VERDICTS:
            raise _Invalid("verdict", f"unknown verdict {verdict[:40]!r} (known: PROVED, REFUTED)")
        self.claim = self._claim(doc["claim"])
        method = doc["method"]
        _object(method, "method", ("name",), tuple(method) if isinstance(method, dict) else ())
        _str(method["name"], "method.name")
        self._provenance(doc["provenance"])
        self._problem(doc["problem"])
        self.model = self._design(doc.get("design"))
        dispatch = {"krawczyk": self._kind_krawczyk, "exclusion": self._kind_exclusion,
                    "paving": self._kind_paving, "branch": self._kind_branch,
                    "range-bound": self._kind_range_bound, "identity": self._kind_identity,
                    "rank": self._kind_rank, "separation": self._kind_separation,
                    "merge": self._kind_merge, "composite": self._kind_composite,
                    "branch-max": self._kind_branch_max, "tower-norm": self._kind_tower_norm}
        dispatch[kind](doc["data"])
        self._compare_claim()

    def conclude(self, claim: dict, verdicts, sentence: str) -> None:
        """What the verified data establish: the claim they support (compared field by field with the
        certificate's), the verdicts that follow for it, and the checker's own sentence."""
        self.conclusion = (claim, set(verdicts))
        self.established = sentence

    def _compare_claim(self) -> None:
        if self.conclusion is None:   # the kind stopped early (it has already failed)
            if not self.reasons:
                self.fail("claim", "the data establish no claim")
            return
        derived, verdicts = self.conclusion
        given = self.doc["claim"]
        for key in sorted(set(derived) | set(given)):
            if key not in given:
                self.fail(f"claim.{key}", f"missing: the data establish {_brief(derived[key])}")
            elif key not in derived:
                self.fail(f"claim.{key}", "is not a field of this kind's claim (nothing in the data supports it)")
            elif given[key] != derived[key]:
                self.fail(f"claim.{key}", f"is {_brief(given[key])}, the data establish {_brief(derived[key])}")
        verdict = self.doc["verdict"]
        if verdict not in verdicts:
            follows = " or ".join(sorted(verdicts)) if verdicts else "no verdict"
            self.fail("verdict", f"{verdict} does not follow from the data ({follows} does)")

    def _design(self, design):
        """The checker's own model of the embedded design (certificates/models.py), compared with the
        problem's equations; None for a certificate without a design."""
        if design is None:
            return None
        fmt = design.get("format") if isinstance(design, dict) else None
        number = lambda text, path: self.read.polynomial(text, path, self.names)  # noqa: E731
        try:
            if fmt == "kinecert.linkage/1":
                model = models.linkage_model(design, self.names, self.variables, self.parameters, number,
                                             self.read.charge)
            elif fmt == "kinecert.robot/1":
                model = models.robot_model(design, self.names, self.variables, number, self.read.rational,
                                           self.read.charge)
            else:
                raise _Invalid("design.format", f"unknown design format {str(fmt)[:40]!r} "
                                                "(known: kinecert.linkage/1, kinecert.robot/1)")
        except models.ModelError as exc:
            raise _Invalid(exc.path, exc.message) from None
        if not isinstance(design.get("name"), str):
            raise _Invalid("design.name", "expected a string")
        message = models.same_system(model.polys, self.equations, model.equations, model.radicals)
        if message:
            self.fail("problem.equations", message)
        model.format = fmt
        self.assumptions.append(
            f"the design data embedded in this certificate (the {fmt} design {_quote(design['name'])}) are those "
            f"of the design file {self._source()} as kinecert read it: the checker rebuilt the model from the "
            "embedded data, not from the file")
        return model

    def _source(self) -> str:
        prov = self.doc["provenance"]
        source = prov.get("source") if isinstance(prov, dict) else None
        if isinstance(source, dict) and isinstance(source.get("file"), str):
            return _quote(source["file"])
        return "(not named)"

    def _claim(self, claim) -> dict:
        claim = _object(claim, "claim", ("kind",), tuple(claim) if isinstance(claim, dict) else ())
        _str(claim["kind"], "claim.kind")
        for key, value in claim.items():
            stack = [value]
            while stack:
                v = stack.pop()
                if isinstance(v, list):
                    stack.extend(v)
                elif not (v is None or isinstance(v, (str, int))):
                    raise _Invalid(f"claim.{key}", f"claim values are strings, integers, booleans, "
                                                   f"null or lists of them, got {_type(v)}")
        return claim

    def _provenance(self, prov) -> None:
        prov = _object(prov, "provenance", ("tool", "inputs", "unverified_assumptions"), ("source",))
        _str(prov["tool"], "provenance.tool")
        if "source" in prov:
            source = _object(prov["source"], "provenance.source", ("file", "claim"))
            _str(source["file"], "provenance.source.file")
            _int(source["claim"], "provenance.source.claim", 0)
        inputs = prov["inputs"]
        if not isinstance(inputs, dict):
            raise _Invalid("provenance.inputs", f"expected an object, got {_type(inputs)}")
        for name, digest in inputs.items():
            if not isinstance(digest, str) or _HEX64.fullmatch(digest) is None:
                raise _Invalid(f"provenance.inputs[{name[:60]!r}]", "expected a sha256 hex digest")
        for i, text in enumerate(_list(prov["unverified_assumptions"], "provenance.unverified_assumptions")):
            _str(text, f"provenance.unverified_assumptions[{i}]")

    def _problem(self, problem) -> None:
        problem = _object(problem, "problem", ("variables", "parameters", "equations"))
        names = []
        for field in ("variables", "parameters"):
            for i, name in enumerate(_list(problem[field], f"problem.{field}")):
                path = f"problem.{field}[{i}]"
                if canonical.NAME_RE.fullmatch(_str(name, path)) is None:
                    raise _Invalid(path, f"not a name: {name[:40]!r}")
                if name in names:
                    raise _Invalid(path, f"name {name!r} given twice")
                names.append(name)
        if len(names) > self.limits.max_variables:
            raise LimitExceeded("problem", "number of variables and parameters", len(names),
                                self.limits.max_variables)
        self.variables = list(problem["variables"])
        self.parameters = list(problem["parameters"])
        self.names = names
        self.n = len(self.variables)
        equations = _list(problem["equations"], "problem.equations")
        if len(equations) > self.limits.max_variables:
            raise LimitExceeded("problem.equations", "number of equations", len(equations),
                                self.limits.max_variables)
        self.equations = [self.read.polynomial(text, f"problem.equations[{i}]", names)
                          for i, text in enumerate(equations)]

    def _square(self) -> None:
        if self.n == 0 or len(self.equations) != self.n:
            raise _Invalid("problem", f"this kind needs a square system: {len(self.equations)} "
                                      f"equation(s) in {self.n} variable(s)")

    def _start(self, data: dict, path: str = "data.prec", jacobian: bool = True) -> _Arith:
        self.arith = _Arith(self.read.prec(data["prec"], path), self.read.charge_work)
        if jacobian:   # charged before it is computed: at most n derived terms per term
            self.read.charge(len(self.names) * sum(len(p) for p in self.equations), "problem.equations (Jacobian)")
        self.system = _System(self.equations, self.n if jacobian else 0, self.arith,
                              len(self.names) - self.n if jacobian else 0)
        self._refuse_hopeless_work(data)
        return self.arith

    def _refuse_hopeless_work(self, data: dict) -> None:
        """Refuse at once a document whose work certainly exceeds ``Limits.max_interval_work``: every entry
        of its box lists (tree nodes, pieces, roots, leaves, witnesses, chain boxes) costs at least one
        evaluation of the cheapest equation, so entries x that cost is a lower bound of the work."""
        if not self.system.F:
            return
        lists = [v for v in data.values() if isinstance(v, list)]
        if isinstance(data.get("branch"), dict):
            lists += [v for v in data["branch"].values() if isinstance(v, list)]
        entries = sum(len(v) for v in lists)
        cheapest = min(f.cost for f in self.system.F) * self.arith.weight
        if entries * cheapest > self.limits.max_interval_work:
            raise LimitExceeded("data", "interval work (operations x precision weight; at least one evaluation "
                                        "per box entry)", entries * cheapest, self.limits.max_interval_work)

    def _name(self, i: int) -> str:
        return f"component {i} = {self.variables[i]}"

    def _system_text(self) -> str:
        eqs = len(self.equations)
        return (f"the system problem.equations ({eqs} equation{'s' if eqs != 1 else ''} in "
                f"{', '.join(self.variables) or 'no unknowns'})")

    def _for_params(self) -> str:
        return f", for every value of {', '.join(self.parameters)} in data.parameters" if self.parameters else ""

    def _krawczyk_strict(self, path: str, box, point, precond, params) -> list | None:
        """Check y in X and K strictly inside X; returns K (None if y is outside X)."""
        outside = _point_in(point, box)
        if outside is not None:
            self.fail(f"{path}.point", f"point not inside the box ({self._name(outside)})")
            return None
        K = self.arith.krawczyk(self.system, box, point, precond, params)
        for i, (k, (lo, hi)) in enumerate(zip(K, box)):
            if not _strictly_inside(k, lo, hi):
                self.fail(f"{path}.box", f"Krawczyk image not strictly inside the box "
                                         f"({self._name(i)}): K = {self.arith.fmt(k)}")
        return K

    # ---------------------------------------------------------------- kinds

    def _kind_krawczyk(self, data) -> None:
        data = _object(data, "data", ("prec", "box", "point", "preconditioner", "parameters"))
        self._square()
        arith = self._start(data)
        box = self.read.box(data["box"], "data.box", self.n)
        point = self.read.point(data["point"], "data.point", self.n)
        precond = self.read.matrix(data["preconditioner"], "data.preconditioner", self.n)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        self._krawczyk_strict("data", box, point, precond, params)
        self.conclude({"kind": "unique-root"}, {"PROVED"},
                      f"{self._system_text()} has exactly one root in data.box ({_box_text(box, self.variables)})"
                      + self._for_params())

    def _kind_exclusion(self, data) -> None:
        data = _object(data, "data", ("prec", "box", "equation", "parameters"))
        if not self.equations:
            raise _Invalid("problem.equations", "exclusion needs at least one equation")
        arith = self._start(data)
        box = self.read.box(data["box"], "data.box", self.n)
        i = _int(data["equation"], "data.equation", 0, len(self.equations) - 1)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        value = arith.enclose(self.system.F[i], arith.intervals(box) + params, {})
        if not _excludes_zero(value):
            self.fail("data.equation", f"interval enclosure of equation {i} over the box does not "
                                       f"exclude 0: {arith.fmt(value)}")
        self.conclude({"kind": "no-root"}, {"PROVED"},
                      f"{self._system_text()} has no root in data.box ({_box_text(box, self.variables)})"
                      + self._for_params())

    def _kind_paving(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "roots", "tree"))
        self._square()
        arith = self._start(data)
        n = self.n
        domain = self.read.box(data["domain"], "data.domain", n)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        roots = []
        for j, entry in enumerate(self.read.count(data["roots"], "data.roots", "roots")):
            path = f"data.roots[{j}]"
            entry = _object(entry, path, ("box", "point", "preconditioner", "enclosure", "in_domain"),
                            ("alias_of",))
            if not isinstance(entry["in_domain"], bool):
                raise _Invalid(f"{path}.in_domain", f"expected a boolean, got {_type(entry['in_domain'])}")
            alias = None
            if "alias_of" in entry:
                if j == 0:
                    raise _Invalid(f"{path}.alias_of", "the first root cannot be an alias")
                alias = _int(entry["alias_of"], f"{path}.alias_of", 0, j - 1)
                if roots[alias][5] is not None:
                    raise _Invalid(f"{path}.alias_of", f"data.roots[{alias}] is itself an alias")
            roots.append((self.read.box(entry["box"], f"{path}.box", n),
                          self.read.point(entry["point"], f"{path}.point", n),
                          self.read.matrix(entry["preconditioner"], f"{path}.preconditioner", n),
                          self.read.box(entry["enclosure"], f"{path}.enclosure", n),
                          entry["in_domain"], alias))
        self._paving_tree(self.read.count(data["tree"], "data.tree", "tree nodes"), domain, roots, params)
        for j, (box, point, precond, enclosure, in_domain, alias) in enumerate(roots):
            # X = box holds exactly one root; E = enclosure (inside X) passes the same test, so that
            # root lies in E. An alias's X holds the enclosure of an earlier root: the same root.
            # E holds the root when it contains K(X) (every root of X is in K(X)), or when it passes
            # the test itself with the same point and preconditioner.
            path = f"data.roots[{j}]"
            K = self._krawczyk_strict(path, box, point, precond, params)
            if not _box_inside(enclosure, box):
                self.fail(f"{path}.enclosure", "enclosure not inside the root box")
            if K is None or not all(_inside(k, lo, hi) for k, (lo, hi) in zip(K, enclosure)):
                self._krawczyk_strict(f"{path}.enclosure", enclosure, point, precond, params)
            if alias is not None:
                if not _box_inside(roots[alias][3], box):
                    self.fail(f"{path}.alias_of", f"the enclosure of data.roots[{alias}] is not inside this box")
                if in_domain != roots[alias][4]:
                    self.fail(f"{path}.in_domain", f"differs from data.roots[{alias}].in_domain")
                continue
            if in_domain and not _box_inside(enclosure, domain):
                self.fail(f"{path}.enclosure", "in_domain is true but the enclosure is not inside the domain")
            if not in_domain and not _box_separated(enclosure, domain):
                self.fail(f"{path}.enclosure", "in_domain is false but the enclosure meets the domain")
        inside = [(roots[j][3], j) for j in range(len(roots)) if roots[j][4] and roots[j][5] is None]
        for j, k in _overlapping_pairs(inside):
            self.fail(f"data.roots[{k}].enclosure", f"not disjoint from data.roots[{j}].enclosure "
                                                    "(the two roots may coincide)")
        if self.model is not None:
            self._forward_kinematics(domain, [roots[j] for _, j in inside])
            return
        self.conclude({"kind": "root-count", "count": len(inside)}, {"PROVED"},
                      f"{self._system_text()} has exactly {len(inside)} root(s) in data.domain "
                      f"({_box_text(domain, self.variables)})" + self._for_params())

    def _forward_kinematics(self, domain, roots) -> None:
        """A robot design's forward-kinematics claim: the domain is the design's workspace (x, y exactly;
        c and s over the whole circle; each radical unknown on a box holding +sqrt(m) and excluding -sqrt(m)),
        and the poses counted are the roots whose angle lies on the workspace's θ arc (certainly)."""
        model = self.model
        if model.format != "kinecert.robot/1":
            raise _Invalid("design.format", "a paving certificate's design is a kinecert.robot/1 design")
        claim = self.claim
        if claim.get("kind") != "forward-kinematics" or set(claim) != {"kind", "count"}:
            raise _Invalid("claim", "a robot design's paving claim is {kind: 'forward-kinematics', count}")
        claimed = claim["count"]
        if isinstance(claimed, bool) or not isinstance(claimed, int) or claimed < 0:
            raise _Invalid("claim.count", "expected a non-negative integer")
        for i, want in ((0, model.x), (1, model.y)):
            if tuple(domain[i]) != tuple(want):
                self.fail(f"data.domain[{i}]", f"is not the design's workspace {self.variables[i]} range divided "
                                               f"by design.scale: [{_show(want[0])}, {_show(want[1])}]")
        for i in (2, 3):
            if not (domain[i][0] <= -1 and domain[i][1] >= 1):
                self.fail(f"data.domain[{i}]", f"{self.variables[i]} must range over [-1, 1] at least (the whole "
                                               "circle of angles is paved)")
        for i, m in model.radicals.items():
            lo, hi = domain[i]
            if not (lo > 0 and lo * lo < m < hi * hi):
                self.fail(f"data.domain[{i}]", f"the radical unknown {self.names[i]} must range over an interval "
                                               f"[lo, hi] with 0 < lo and lo^2 < {m} < hi^2")
        count, where = 0, "at every angle"
        if model.theta != "all":
            lo, hi = model.theta
            if not hi - lo < 2 * trig.pi_bounds()[0]:
                raise _Invalid("design.workspace.theta", "the θ range must be shorter than 2π (or 'all')")
            where = f"with θ in [{_show(lo)}, {_show(hi)}] rad (mod 2π)"
        for j, (_, _, _, enclosure, _, _) in enumerate(roots):
            if model.theta == "all":
                count += 1
                continue
            place = trig.arc_position(enclosure[2], enclosure[3], model.theta[0], model.theta[1])
            if place == 0:
                self.fail(f"data.roots[{j}].enclosure", "the root's angle cannot be placed certainly on or off "
                                                        "the workspace's θ range")
            count += place > 0
        verdict = "PROVED" if count == claimed else "REFUTED"
        L = model.scale
        xr = f"[{_show(model.x[0] * L)}, {_show(model.x[1] * L)}]"
        yr = f"[{_show(model.y[0] * L)}, {_show(model.y[1] * L)}]"
        self.conclude({"kind": "forward-kinematics", "count": claimed}, {verdict},
                      f"the robot {_quote(self.doc['design']['name'])} (legs and platform of the embedded design) "
                      f"has exactly {count} forward-kinematics pose(s) (x, y, θ) with x in {xr}, y in {yr}, {where}: "
                      f"the claim 'exactly {claimed}' is {verdict}")

    def _paving_tree(self, nodes: list, domain, roots, params) -> None:
        n, arith = self.n, self.arith
        stack = [(domain, False)]   # (box still to cover, emptied by the contract node above it)
        pos = 0
        while stack:
            if pos == len(nodes):
                self.fail("data.tree", f"ends after {len(nodes)} node(s) with {len(stack)} box(es) "
                                       "not covered")
                return
            box, emptied = stack.pop()
            path, node = f"data.tree[{pos}]", nodes[pos]
            pos += 1
            tag = _str(_list(node, path)[0] if node else None, f"{path}[0]")
            if tag == "split":
                _list(node, path, 3)
                stack.extend(reversed(self._split(node, path, box)))
            elif tag == "exclude":
                i = _int(_list(node, path, 2)[1], f"{path}[1]", -1, len(self.equations) - 1)
                if i == -1:
                    if not emptied:
                        self.fail(path, "exclude -1 is only allowed directly after a contract node "
                                        "whose Krawczyk image misses the box")
                    continue
                value = arith.enclose(self.system.F[i], arith.intervals(box) + params, {})
                if not _excludes_zero(value):
                    self.fail(path, f"interval enclosure of equation {i} over the box does not "
                                    f"exclude 0: {arith.fmt(value)}")
            elif tag == "exclude_centred":
                _list(node, path, 3)
                i = _int(node[1], f"{path}[1]", 0, len(self.equations) - 1)
                centre = self.read.point(node[2], f"{path}[2]", n)
                outside = _point_in(centre, box)
                if outside is not None:
                    self.fail(f"{path}[2]", f"centre not inside the box ({self._name(outside)})")
                    continue
                value = arith.centred(self.system, i, box, centre, params)
                if not _excludes_zero(value):
                    self.fail(path, f"centred-form enclosure of equation {i} over the box does not "
                                    f"exclude 0: {arith.fmt(value)}")
            elif tag == "root":
                j = _int(_list(node, path, 2)[1], f"{path}[1]", 0, len(roots) - 1)
                if not _box_inside(box, roots[j][0]):
                    self.fail(path, f"box not inside data.roots[{j}].box")
            elif tag == "project":
                _list(node, path, 3)
                passes = _int(node[1], f"{path}[1]", 1, 8)
                result = arith.project(self.system, box, params, passes)
                if node[2] is None:
                    if result is not None:
                        self.fail(path, "the projection contraction does not empty the box")
                    continue
                target = self.read.box(node[2], f"{path}[2]", n)
                if not _box_inside(target, box):
                    self.fail(f"{path}[2]", "contracted box not inside the box")
                if result is not None and not _box_inside(result, target):
                    self.fail(f"{path}[2]", "the projection contraction leaves points outside the contracted box")
                stack.append((target, False))
            elif tag == "contract":
                _list(node, path, 4)
                point = self.read.point(node[1], f"{path}[1]", n)
                precond = self.read.matrix(node[2], f"{path}[2]", n)
                target = self.read.box(node[3], f"{path}[3]", n)
                outside = _point_in(point, box)
                if outside is not None:
                    self.fail(f"{path}[1]", f"point not inside the box ({self._name(outside)})")
                    stack.append((target, False))
                    continue
                K = arith.krawczyk(self.system, box, point, precond, params)
                empty = any((_upper(k) is not None and _upper(k) < lo)
                            or (_lower(k) is not None and _lower(k) > hi)
                            for k, (lo, hi) in zip(K, box))
                if not empty:
                    if not _box_inside(target, box):
                        self.fail(f"{path}[3]", "contracted box not inside the box")
                    for i, (k, (lo, hi), (tlo, thi)) in enumerate(zip(K, box, target)):
                        a, b = _lower(k), _upper(k)
                        a = lo if a is None else max(a, lo)
                        b = hi if b is None else min(b, hi)
                        if a < tlo or b > thi:
                            self.fail(f"{path}[3]", f"Krawczyk image meets the box outside the "
                                                    f"contracted box ({self._name(i)}): K = {arith.fmt(k)}")
                stack.append((target, empty))
            else:
                raise _Invalid(f"{path}[0]", f"unknown node {tag[:40]!r} (split, exclude, exclude_centred, project, root, contract)")
        if pos != len(nodes):
            self.fail("data.tree", f"{len(nodes) - pos} node(s) left over after the domain is covered")

    def _split(self, node, path: str, box) -> tuple:
        dim = _int(node[1], f"{path}[1]", 0, self.n - 1)
        at = self.read.rational(node[2], f"{path}[2]")
        lo, hi = box[dim]
        if not lo < at < hi:
            raise _Invalid(f"{path}[2]", f"split point {_show(at)} not strictly inside [{_show(lo)}, {_show(hi)}] "
                                         f"({self._name(dim)})")
        left, right = list(box), list(box)
        left[dim], right[dim] = (lo, at), (at, hi)
        return (left, False), (right, False)

    def _leaves(self, nodes: list, root, what: str):
        """Preorder walk of a split tree covering ``root``: yields (path, node, box, tag) per leaf."""
        stack, pos = [root], 0
        while stack:
            if pos == len(nodes):
                self.fail("data.tree", f"ends after {len(nodes)} node(s) with {len(stack)} box(es) not covered")
                return
            box = stack.pop()
            path, node = f"data.tree[{pos}]", nodes[pos]
            pos += 1
            tag = _str(_list(node, path)[0] if node else None, f"{path}[0]")
            if tag == "split":
                _list(node, path, 3)
                stack.extend(b for b, _ in reversed(self._split(node, path, box)))
            else:
                yield path, node, box, tag
        if pos < len(nodes):
            self.fail("data.tree", f"{len(nodes) - pos} node(s) left over after {what} is covered")

    def _kind_branch(self, data) -> None:
        t_name = self._branch(data, "data")[0]
        t0, t1 = self.branch_range
        self.conclude({"kind": "branch"}, {"PROVED"},
                      f"for every {t_name} in [{_approx(t0)}, {_approx(t1)}] (data.range) {self._system_text()} has "
                      "exactly one root in each piece's box, and consecutive pieces share it at their junction: "
                      "one continuous branch of roots over the whole range")

    def _branch(self, data, path: str) -> tuple:
        """Check a "branch" data object found at ``path`` ("data" for kind branch) by the rules of kind
        branch; sets ``established``. Returns (parameter name, params, pieces): ``params(t)`` is the
        problem's parameter list with the branch parameter set to the interval ``t``, and ``pieces``
        the pieces [((ta, tb), box, point, preconditioner), ...] (proven only if no check failed)."""
        data = _object(data, path, ("prec", "parameter", "parameter_values", "range", "start", "pieces"))
        self._square()
        arith = self._start(data, f"{path}.prec")
        n = self.n
        t_name = _str(data["parameter"], f"{path}.parameter")
        if t_name not in self.parameters:
            raise _Invalid(f"{path}.parameter", f"{t_name[:40]!r} is not one of problem.parameters")
        values = data["parameter_values"]
        others = [p for p in self.parameters if p != t_name]
        _object(values, f"{path}.parameter_values", others)
        fixed = {p: arith.num(self.read.rational(values[p], f"{path}.parameter_values.{p}")) for p in others}
        t0, t1 = self.read.point(data["range"], f"{path}.range", 2)
        if not t0 < t1:
            raise _Invalid(f"{path}.range", f"needs t0 < t1, got [{_show(t0)}, {_show(t1)}]")
        self.read.point(data["start"], f"{path}.start", n)
        pieces = []
        for k, piece in enumerate(self.read.count(data["pieces"], f"{path}.pieces", "pieces")):
            where = f"{path}.pieces[{k}]"
            piece = _object(piece, where, ("t", "box", "point", "preconditioner"))
            ta, tb = self.read.point(piece["t"], f"{where}.t", 2)
            if not ta < tb:
                raise _Invalid(f"{where}.t", f"needs ta < tb, got [{_show(ta)}, {_show(tb)}]")
            pieces.append(((ta, tb), self.read.box(piece["box"], f"{where}.box", n),
                           self.read.point(piece["point"], f"{where}.point", n),
                           self.read.matrix(piece["preconditioner"], f"{where}.preconditioner", n)))
        if not pieces:
            raise _Invalid(f"{path}.pieces", "a branch needs at least one piece")

        def params(t_interval):
            return [t_interval if p == t_name else fixed[p] for p in self.parameters]

        if pieces[0][0][0] != t0:
            self.fail(f"{path}.pieces[0].t", f"starts at {_show(pieces[0][0][0])}, not at the range start {_show(t0)}")
        if pieces[-1][0][1] != t1:
            self.fail(f"{path}.pieces[{len(pieces) - 1}].t",
                      f"ends at {_show(pieces[-1][0][1])}, not at the range end {_show(t1)}")
        for k, ((ta, tb), box, point, precond) in enumerate(pieces):
            where = f"{path}.pieces[{k}]"
            K = self._krawczyk_strict(where, box, point, precond, params(arith.span(ta, tb)))
            if k + 1 == len(pieces):
                continue
            (next_ta, _), next_box = pieces[k + 1][0], pieces[k + 1][1]
            if next_ta != tb:
                self.fail(f"{path}.pieces[{k + 1}].t", f"starts at {_show(next_ta)}, not where piece {k} ends ({_show(tb)})")
                continue
            if K is None:
                continue
            K_end = arith.krawczyk(self.system, box, point, precond, params(arith.num(tb)))
            for i, (kv, (lo, hi)) in enumerate(zip(K_end, next_box)):
                if not _inside(kv, lo, hi):
                    self.fail(f"{path}.pieces[{k + 1}].box",
                              f"Krawczyk image of piece {k} at t = {_show(tb)} not inside this box "
                              f"({self._name(i)}): K = {arith.fmt(kv)}")
        self.branch_range = (t0, t1)
        return t_name, params, pieces

    def _kind_range_bound(self, data) -> None:
        data = _object(data, "data", ("prec", "polynomial", "box", "sense", "bound", "witness", "tree"))
        arith = self._start(data)
        n = self.n
        poly = self.read.polynomial(data["polynomial"], "data.polynomial", self.variables)
        terms = arith.compile(poly)
        self.read.charge(n * len(poly), "data.polynomial (gradient)")
        grad = [arith.compile(_derivative(poly, k)) for k in range(n)]
        box = self.read.box(data["box"], "data.box", n)
        sense = _str(data["sense"], "data.sense")
        if sense not in ("max", "min"):
            raise _Invalid("data.sense", f"expected 'max' or 'min', got {sense[:40]!r}")
        lo, hi = self.read.point(data["bound"], "data.bound", 2)
        if lo > hi:
            raise _Invalid("data.bound", f"lower end {_show(lo)} above upper end {_show(hi)}")
        witness = self.read.point(data["witness"], "data.witness", n)
        outside = _point_in(witness, box)
        if outside is not None:
            self.fail("data.witness", f"witness not inside the box ({self._name(outside)})")
        else:
            w = arith.enclose(terms, arith.points(witness), {})
            a, b = _lower(w), _upper(w)
            if sense == "max" and not (a is not None and a >= lo):
                self.fail("data.witness", f"value at the witness {arith.fmt(w)} not certainly >= {_show(lo)}")
            if sense == "min" and not (b is not None and b <= hi):
                self.fail("data.witness", f"value at the witness {arith.fmt(w)} not certainly <= {_show(hi)}")
        nodes = self.read.count(data["tree"], "data.tree", "tree nodes")
        for path, node, current, tag in self._leaves(nodes, box, "the box"):
            if tag != "leaf" or len(node) < 2 or node[1] not in ("natural", "centred"):
                raise _Invalid(path, "expected ['split', dim, at], ['leaf', 'natural'] or "
                                     "['leaf', 'centred', point]")
            xs = arith.intervals(current)
            if node[1] == "natural":
                _list(node, path, 2)
                value = arith.enclose(terms, xs, {})
            else:
                _list(node, path, 3)
                centre = self.read.point(node[2], f"{path}[2]", n)
                outside = _point_in(centre, current)
                if outside is not None:
                    self.fail(f"{path}[2]", f"centre not inside the box ({self._name(outside)})")
                    continue
                cs, cache = arith.points(centre), {}
                value = arith.enclose(terms, cs, {})
                for k in range(n):
                    value = value + arith.enclose(grad[k], xs, cache) * (xs[k] - cs[k])
            a, b = _lower(value), _upper(value)
            if sense == "max" and not (b is not None and b <= hi):
                self.fail(path, f"enclosure {arith.fmt(value)} not certainly <= {_show(hi)}")
            if sense == "min" and not (a is not None and a >= lo):
                self.fail(path, f"enclosure {arith.fmt(value)} not certainly >= {_show(lo)}")
        self.conclude({"kind": "range-bound"}, {"PROVED"},
                      f"the {sense} of {_poly_brief(poly, self.variables)} over data.box "
                      f"({_box_text(box, self.variables)}) lies in [{_show(lo)}, {_show(hi)}]")

    def _kind_branch_max(self, data) -> None:
        data = _object(data, "data", ("prec", "branch", "range", "tracer", "line", "bound", "pieces", "witnesses"))
        t_name, _, pieces = self._branch(data["branch"], "data.branch")
        arith = self._start(data)
        r0, r1 = self.read.point(data["range"], "data.range", 2)
        if not (pieces[0][0][0] <= r0 < r1 <= pieces[-1][0][1]):
            raise _Invalid("data.range", f"expected t0 <= lo < hi <= t1 of data.branch, got [{_show(r0)}, {_show(r1)}]")
        values = data["branch"]["parameter_values"]
        fixed = {p: arith.num(self.read.rational(values[p], f"data.branch.parameter_values.{p}"))
                 for p in self.parameters if p != t_name}

        def at(xs, t):
            return xs + [t if p == t_name else fixed[p] for p in self.parameters]

        ti = self.n + self.parameters.index(t_name)
        X, Y, W = (self.read.polynomial(v, f"data.tracer[{i}]", self.names)
                   for i, v in enumerate(_list(data["tracer"], "data.tracer", 3)))
        setting = self._straight_line_setting(pieces, (X, Y, W))
        witnesses, witness_ts = [], []
        for j, w in enumerate(self.read.count(data["witnesses"], "data.witnesses", "witnesses")):
            path = f"data.witnesses[{j}]"
            w = _object(w, path, ("t", "piece", "box", "point", "preconditioner"))
            k = _int(w["piece"], f"{path}.piece", 0, len(pieces) - 1)
            t = self.read.rational(w["t"], f"{path}.t")
            box = self.read.box(w["box"], f"{path}.box", self.n)
            if not r0 <= t <= r1:
                self.fail(f"{path}.t", f"{_show(t)} is not in data.range")
            self._on_branch(path, pieces[k], (t, t), box, w["point"], w["preconditioner"], at)
            witnesses.append((at(arith.intervals(box), arith.num(t)), path))
            witness_ts.append(t)
        if data["line"] is None:   # three configurations whose tracer points are not collinear
            if data["bound"] is not None or _list(data["pieces"], "data.pieces"):
                raise _Invalid("data", "without a line, bound is null and pieces is empty")
            if len(witnesses) != 3:
                raise _Invalid("data.witnesses", f"without a line, expected 3 witnesses, got {len(witnesses)}")
            rows = []
            for vals, path in witnesses:
                rows.append([arith.enclose(arith.compile(p), vals, {}) for p in (X, Y, W)])
                if not _excludes_zero(rows[-1][2]):
                    self.fail(path, f"the tracer's W does not exclude 0: {arith.fmt(rows[-1][2])}")
            (a, b, c), (d, e, f), (g, h, i) = rows
            det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
            if not _excludes_zero(det):
                self.fail("data.witnesses", f"the tracer determinant does not exclude 0: {arith.fmt(det)}")
            sentence = ("the tracer points (X/W, Y/W) of data.tracer at three configurations of the branch "
                        "(data.witnesses) are not collinear")
            if setting is None:
                self.conclude({"kind": "not-collinear"}, {"PROVED"},
                              f"{sentence}: over {t_name} in data.range it moves on no straight line")
                return
            inside = self._witnesses_inside(setting, witness_ts)
            claim = dict(setting["claim"], line=None, tolerance=None)
            self.conclude(claim, {"REFUTED"} if inside else set(),
                          f"the tracer {setting['tracer']} of the linkage {setting['name']} is on no straight line "
                          f"over θ in {setting['range_text']}: three certified positions in that range, on the "
                          f"branch {setting['through']}, are not collinear (the claim is REFUTED)")
            return
        a, b, c = self.read.point(data["line"], "data.line", 3)
        if a == 0 and b == 0:
            raise _Invalid("data.line", "a and b cannot both be 0")
        n2 = a * a + b * b
        N = _add(_add({e: a * v for e, v in X.items()}, {e: b * v for e, v in Y.items()}),
                 {e: c * v for e, v in W.items()})
        lo, hi = _list(data["bound"], "data.bound", 2)
        lo = self.read.rational(lo, "data.bound[0]")
        hi = None if hi is None else self.read.rational(hi, "data.bound[1]")
        if lo < 0 or (hi is not None and hi < lo):
            raise _Invalid("data.bound", f"needs 0 <= lo <= hi, got [{_show(lo)}, {_show(hi)}]")
        q_terms = [arith.compile(N), arith.compile(W)]

        def quotient(vals):
            num, den = (arith.enclose(p, vals, {}) for p in q_terms)
            return None if not _excludes_zero(den) else num / den, num, den

        if lo > 0:
            best = max((_magnitude(q)[0] for q, _, _ in map(quotient, (v for v, _ in witnesses)) if q is not None),
                       default=Fraction(0))
            if best * best < lo * lo * n2:
                self.fail("data.bound[0]", f"no witness shows a distance >= {_show(lo)}")
        leaves = self.read.count(data["pieces"], "data.pieces", "pieces")
        if hi is None and leaves:
            raise _Invalid("data.pieces", "without an upper bound, pieces is empty")
        if hi is not None:
            self.read.charge((len(self.equations) + 2 * self.n + 2) * (len(N) + len(W)), "data (derivatives)")
            derivs = [arith.compile(_derivative(p, v)) for p in (N, W) for v in list(range(self.n)) + [ti]]
            f_t = [arith.compile(_derivative(p, ti)) for p in self.equations]
            t_end = r0
            for j, leaf in enumerate(leaves):
                path = f"data.pieces[{j}]"
                leaf = _object(leaf, path, ("piece", "t", "box", "point", "preconditioner", "centre"))
                k = _int(leaf["piece"], f"{path}.piece", 0, len(pieces) - 1)
                ta, tb = self.read.point(leaf["t"], f"{path}.t", 2)
                if ta != t_end or not ta < tb:
                    raise _Invalid(f"{path}.t", f"expected [{_show(t_end)}, tb] with tb > {_show(t_end)}")
                t_end = tb
                box = self.read.box(leaf["box"], f"{path}.box", self.n)
                precond = self._on_branch(path, pieces[k], (ta, tb), box, leaf["point"], leaf["preconditioner"], at)
                vals = at(arith.intervals(box), arith.span(ta, tb))
                q, num, den = quotient(vals)
                if q is not None and leaf["centre"] is not None:
                    q = self._centred(path, leaf["centre"], box, (ta, tb), precond, vals, q, den, q_terms,
                                      derivs, f_t, at)
                if q is None or _magnitude(q)[1] is None or _magnitude(q)[1] ** 2 > hi * hi * n2:
                    self.fail(path, f"the distance on this piece is not shown <= {_show(hi)}: q = "
                                    f"{'undefined' if q is None else arith.fmt(q)}")
            if t_end != r1:
                self.fail("data.pieces", f"cover data.range only up to {_show(t_end)}")
        line_text = _line_text(a, b, c)
        bounds = f"the maximum distance of the tracer to {line_text} is >= {_bound_text(lo, False)}" + \
            ("" if hi is None else f" and <= {_bound_text(hi, True)}")
        if setting is None:   # a bound on the system's branch; with a tolerance, the verdict follows from it
            where = f"over {t_name} in data.range [{_approx(r0)}, {_approx(r1)}] along data.branch, {bounds}"
            if "tolerance" not in self.claim:
                self.conclude({"kind": "max-distance"}, {"PROVED"}, where)
                return
            tol = self.read.rational(self.claim["tolerance"], "claim.tolerance")
            verdicts = {"PROVED"} if hi is not None and hi <= tol else {"REFUTED"} if lo > tol else set()
            self.conclude({"kind": "max-distance", "tolerance": self.claim["tolerance"]}, verdicts,
                          f"{where}: the claim 'within {_show(tol)}' is {' '.join(verdicts) or 'not decided'}")
            return
        claim, tol = setting["claim"], setting["tolerance"]
        tol = Fraction(0) if tol is None else tol
        given_line = [canonical.rational_text(v) for v in (a, b, c)]
        if claim["line"] is not None and claim["line"] != given_line:
            claim = dict(claim, line=given_line)   # the line the data bound the distance to
        verdicts, name, tracer = set(), setting["name"], setting["tracer"]
        covered = r0 <= setting["tau"][0][0] and r1 >= setting["tau"][1][1]
        if hi is not None and hi <= tol and covered and (claim["line"] is not None or setting["tolerance"] is not None):
            verdicts.add("PROVED")
            sentence = (f"the tracer {tracer} of the linkage {name} stays within {_show(tol)} of {line_text} for every "
                        f"θ in {setting['range_text']} along the branch {setting['through']} (certified maximum "
                        f"distance <= {_bound_text(hi, True)}; >= {_bound_text(lo, False)} at a certified "
                        "configuration): the claim is PROVED")
        elif lo > tol and claim["line"] is not None and self._witnesses_inside(setting, witness_ts):
            verdicts.add("REFUTED")
            sentence = (f"the tracer {tracer} of the linkage {name} is farther than {_show(tol)} from {line_text} at a "
                        f"certified configuration with θ in {setting['range_text']} on the branch {setting['through']} "
                        f"(distance >= {_bound_text(lo, False)}): the claim is REFUTED")
        else:
            sentence = (f"over θ in data.range along the branch {setting['through']}, {bounds}; no verdict on the "
                        "claim follows (bounds straddle the tolerance, the range is not covered, or a witness lies "
                        "outside the claim's θ range)")
        self.conclude(claim, verdicts, sentence)


    def _on_branch(self, path, piece, t, box, point, precond, at) -> list:
        """Check that ``box`` holds the branch's root x(t) for every t in [t[0], t[1]]: inside the branch
        piece's t range and box, and K strictly inside it (its unique root is the piece's unique root)."""
        (pa, pb), pbox = piece[0], piece[1]
        if not (pa <= t[0] and t[1] <= pb):
            self.fail(f"{path}.t", "not inside the t range of its branch piece")
        if not _box_inside(box, pbox):
            self.fail(f"{path}.box", "not inside the box of its branch piece")
        point = self.read.point(point, f"{path}.point", self.n)
        precond = self.read.matrix(precond, f"{path}.preconditioner", self.n)
        self._krawczyk_strict(path, box, point, precond, at([], self.arith.span(*t)))
        return precond

    def _centred(self, path, centre, box, t, precond, vals, q, den, q_terms, derivs, f_t, at):
        """q(c) + q'(T)(T - c) with q = N/W along the branch: x(c) from a Krawczyk box inside ``box`` at
        t = c; x'(T) = -J^-1 F_t in V = -Y F_t + (I - Y J)[-r, r], r = |Y F_t| / (1 - |I - Y J|) (inf-norms)."""
        ar, n = self.arith, self.n
        centre = _object(centre, f"{path}.centre", ("t", "box", "point"))
        tc = self.read.rational(centre["t"], f"{path}.centre.t")
        cbox = self.read.box(centre["box"], f"{path}.centre.box", n)
        if not (t[0] <= tc <= t[1] and _box_inside(cbox, box)):
            self.fail(f"{path}.centre", "centre t or box not inside the piece")
            return None
        cpoint = self.read.point(centre["point"], f"{path}.centre.point", n)
        self._krawczyk_strict(f"{path}.centre", cbox, cpoint, precond, at([], ar.num(tc)))
        nc, wc = (ar.enclose(p, at(ar.intervals(cbox), ar.num(tc)), {}) for p in q_terms)
        qc = nc / wc if _excludes_zero(wc) else None
        cache = {}
        jac = [[ar.enclose(d, vals, cache) for d in row] for row in self.system.J]
        ft = [ar.enclose(p, vals, cache) for p in f_t]
        ym = [[ar.num(v) for v in row] for row in precond]
        m = [[(ar.one if i == j else ar.zero) - sum((ym[i][k] * jac[k][j] for k in range(n)), ar.zero)
              for j in range(n)] for i in range(n)]
        yb = [sum((ym[i][k] * ft[k] for k in range(n)), ar.zero) for i in range(n)]
        mag = [_magnitude(x)[1] for x in [e for row in m for e in row] + yb]
        if qc is None or None in mag:
            return None
        rho = max(sum(mag[i * n:(i + 1) * n]) for i in range(n))
        if rho >= 1:
            self.fail(f"{path}.preconditioner", "|I - Y J| >= 1 over the piece: no enclosure of dx/dt")
            return None
        r = ar.span(-max(mag[n * n:]) / (1 - rho), max(mag[n * n:]) / (1 - rho))
        v = [ar.zero - yb[i] + sum((m[i][j] * r for j in range(n)), ar.zero) for i in range(n)]
        d = [ar.enclose(p, vals, cache) for p in derivs]
        dn = d[n] + sum((d[j] * v[j] for j in range(n)), ar.zero)
        dw = d[2 * n + 1] + sum((d[n + 1 + j] * v[j] for j in range(n)), ar.zero)
        return qc + (dn - q * dw) / den * (ar.span(*t) - ar.num(tc))

    # ---------------------------------------------------------------- tower-norm

    def _tower_steps(self, value) -> tuple:
        """Validated steps [(name, spec), ...] for tower.Construction and the number of radicals; a root
        reuse with different data fails on its field (and still reuses the radical)."""
        names, steps, radicals, read = set(), [], [], self.read

        def ref(v, p):
            if _str(v, p) not in names:
                raise _Invalid(p, f"{v[:40]!r} is not the name of an earlier step")
            return v

        def pair(body, bp):
            return tuple(ref(x, f"{bp}.from[{i}]") for i, x in enumerate(_list(body["from"], f"{bp}.from", 2)))

        def tail(body, bp, kind, key):   # sign, then root: None (a new radical) or j
            s = _int(body["sign"], f"{bp}.sign", -1, 1)
            if s == 0:
                raise _Invalid(f"{bp}.sign", "a sign is +1 or -1")
            if "root" not in body:
                radicals.append((kind, key))
                if len(radicals) > self.limits.max_radicals:
                    raise LimitExceeded(bp, "number of radicals", len(radicals), self.limits.max_radicals)
                return s, None
            if not radicals:
                raise _Invalid(f"{bp}.root", "no radical has been introduced yet")
            j = _int(body["root"], f"{bp}.root", 1, len(radicals))
            if radicals[j - 1] != (kind, key):
                self.fail(f"{bp}.root", f"radical {j} was not introduced by a {kind} step with the same data")
            return s, j

        for k, step in enumerate(read.count(value, "data.steps", "steps")):
            path = f"data.steps[{k}]"
            kinds = [key for key in step if key != "name"] if isinstance(step, dict) else []
            if len(kinds) != 1 or kinds[0] not in ("fixed", "crank", "affine", "dyad", "slide"):
                raise _Invalid(path, "expected a name and one of fixed, crank, affine, dyad, slide")
            kind = kinds[0]
            name = _str(_object(step, path, ("name", kind))["name"], f"{path}.name")
            if canonical.NAME_RE.fullmatch(name) is None or name in names:
                raise _Invalid(f"{path}.name", f"not a new name: {name[:40]!r}")
            body, bp = step[kind], f"{path}.{kind}"
            if kind == "fixed":
                spec = ("fixed", *read.point(body, bp, 2))
            elif kind == "crank":
                body = _object(body, bp, ("pivot", "radius"))
                spec = ("crank", ref(body["pivot"], f"{bp}.pivot"), read.rational(body["radius"], f"{bp}.radius"))
            elif kind == "affine":
                body = _object(body, bp, ("from", "coef"))
                spec = ("affine", *pair(body, bp), *read.point(body["coef"], f"{bp}.coef", 2))
            elif kind == "dyad":
                body = _object(body, bp, ("from", "d1sq", "d2sq", "sign"), ("root",))
                key = (*pair(body, bp), read.rational(body["d1sq"], f"{bp}.d1sq"),
                       read.rational(body["d2sq"], f"{bp}.d2sq"))
                spec = ("dyad", *key, *tail(body, bp, kind, key))
            else:
                body = _object(body, bp, ("from", "line", "dsq", "sign"), ("root",))
                key = (ref(body["from"], f"{bp}.from"), tuple(read.point(body["line"], f"{bp}.line", 3)),
                       read.rational(body["dsq"], f"{bp}.dsq"))
                if key[1][0] == 0 and key[1][1] == 0:
                    raise _Invalid(f"{bp}.line", "a and b cannot both be 0")
                spec = ("slide", *key, *tail(body, bp, kind, key))
            names.add(name)
            steps.append((name, spec))
        return steps, len(radicals)

    def _kind_tower_norm(self, data) -> None:
        data = _object(data, "data", ("prec", "branch", "steps", "assign", "tracer", "line", "pin"))
        t_name, _, pieces = self._branch(data["branch"], "data.branch")
        if self.parameters != [t_name]:
            raise _Invalid("problem.parameters", f"tower-norm needs exactly one parameter, {t_name!r}")
        ctx = _Arith(self.read.prec(data["prec"], "data.prec")).ctx
        steps, k = self._tower_steps(data["steps"])
        assign, raw = [], _object(data["assign"], "data.assign", self.variables)
        for v in self.variables:
            point, coord = _list(raw[v], f"data.assign.{v}", 2)
            if _str(point, f"data.assign.{v}[0]") not in {name for name, _ in steps} or coord not in ("x", "y"):
                raise _Invalid(f"data.assign.{v}", "expected [step name, 'x' or 'y']")
            assign.append((point, 0 if coord == "x" else 1))
        X, Y, W = (self.read.polynomial(v, f"data.tracer[{i}]", self.names)
                   for i, v in enumerate(_list(data["tracer"], "data.tracer", 3)))
        a, b, c = self.read.point(data["line"], "data.line", 3)
        if a == 0 and b == 0:
            raise _Invalid("data.line", "a and b cannot both be 0")
        pin = _object(data["pin"], "data.pin", ("t", "piece", "level", "identical"))
        t_pin = self.read.rational(pin["t"], "data.pin.t")
        piece = _int(pin["piece"], "data.pin.piece", 0, len(pieces) - 1)
        level = _int(pin["level"], "data.pin.level", 0, k)
        identical = []
        for i, e in enumerate(self.read.count(pin["identical"], "data.pin.identical", "conjugates")):
            e = tuple(_int(s, f"data.pin.identical[{i}][{j}]", -1, 1) for j, s in
                      enumerate(_list(e, f"data.pin.identical[{i}]", k)))
            if not e or 0 in e or min(e) > 0 or e in identical or min(e[:level], default=1) < 0:
                raise _Invalid(f"data.pin.identical[{i}]", "expected k signs +1/-1, not all +1, the first "
                                                           "data.pin.level of them +1, not listed before")
            identical.append(e)
        phi = _add(_add({e: a * v for e, v in X.items()}, {e: b * v for e, v in Y.items()}),
                   {e: c * v for e, v in W.items()})
        homs = {("eq", i): tower.compile_hom(p, assign, self.n) for i, p in enumerate(self.equations)}
        homs.update(phi=tower.compile_hom(phi, assign, self.n), W=tower.compile_hom(W, assign, self.n))
        left = self.limits.max_total_terms - self.read.budget[0]
        try:
            proof = tower.TowerProof(tower.Construction(steps), homs, identical, max_mults=left, level=level)
        except tower.WorkExceeded:
            raise LimitExceeded("data.steps", "total polynomial terms (parsed, derived and multiplied)",
                                f"more than {left} more", self.limits.max_total_terms) from None
        if proof.top > self.limits.max_tower_degree:
            raise LimitExceeded("data.steps", "degree bound in the tower", proof.top, self.limits.max_tower_degree)
        self.read.charge(proof.mults * (proof.top + 1), "data.steps (exact tower arithmetic)")
        for key, m, t, value, d in proof.exact_failures():
            at = f"is {_show(value)} at {t_name} = {t} (degree bound {d})"
            if key == "norm":
                self.fail("data.line", f"the relative norm N_{{{level + 1}..{k}}}(Phi) is not formally zero: "
                                       f"its coefficient {m} {at}")
            elif key[0] == "eq":
                self.fail("data.steps", f"the construction does not satisfy problem.equations[{key[1]}]: coefficient "
                                        f"{m} of hom(F) {at} (check data.steps and data.assign)")
            else:
                what = f"R_{key[2]}" if key[0] == "R" else "Phi"
                self.fail(f"data.pin.identical[{key[1]}]", f"sigma_e({what}) != {what}: its coefficient {m} {at}")
        (ta, tb), box = pieces[piece][0], pieces[piece][1]
        if not ta <= t_pin <= tb:
            self.fail("data.pin.t", f"{_show(t_pin)} is not in the t interval of data.branch.pieces[{piece}]")
        else:
            fields = {f"assign[{i}]": f"data.assign.{v}" for i, v in enumerate(self.variables)}
            fields.update(W="data.tracer[2]", identical="data.pin.identical", pin="data.pin")
            for field, message in proof.pin_failures(ctx, t_pin, assign, box):
                where = fields.get(field) or f"data.pin.{field}"
                self.fail(where, f"at the pin {t_name} = {_show(t_pin)}: {message}")
        terms = self.arith.compile(W)
        for j, ((pa, pb), pbox, _, _) in enumerate(pieces):
            values = self.arith.intervals(pbox) + [self.arith.span(pa, pb)]
            if not _excludes_zero(self.arith.enclose(terms, values, {})):
                self.fail("data.tracer[2]", f"W does not exclude 0 over data.branch.pieces[{j}]")
        line_text = _line_text(a, b, c)
        setting = self._straight_line_setting(pieces, (X, Y, W))
        if setting is None:
            self.conclude({"kind": "on-line"}, {"PROVED"},
                          f"the tracer (X/W, Y/W) of data.tracer lies on {line_text} for every {t_name} in "
                          f"[{_approx(pieces[0][0][0])}, {_approx(pieces[-1][0][1])}] along the branch data.branch")
            return
        claim = setting["claim"]
        given_line = [canonical.rational_text(v) for v in (a, b, c)]
        if claim["line"] is not None and claim["line"] != given_line:
            claim = dict(claim, line=given_line)
        covered = pieces[0][0][0] <= setting["tau"][0][0] and pieces[-1][0][1] >= setting["tau"][1][1]
        self.conclude(claim, {"PROVED"} if covered else set(),
                      f"the tracer {setting['tracer']} of the linkage {setting['name']} lies on {line_text} for every θ "
                      f"in {setting['range_text']} along the branch {setting['through']}: the claim is PROVED"
                      + ("" if covered else " — except that data.branch does not cover the claim's θ range"))

    def _straight_line_setting(self, pieces, tracer) -> dict | None:
        """For a linkage design (None without one): the validated straight-line claim, the checker's own
        bounds of τ = tan(θ/2) at the claim's ends (certificates/trig.py), the branch's passage through the
        design's start (the driver range's first angle, inside a piece), and the tracer checked against the
        design's point."""
        model = self.model
        if model is None:
            return None
        if model.format != "kinecert.linkage/1":
            raise _Invalid("design.format", "a straight-line certificate's design is a kinecert.linkage/1 design")
        claim = _object(self.claim, "claim", ("kind", "tracer", "line", "tolerance", "range", "unit"))
        if claim["kind"] != "straight-line":
            raise _Invalid("claim.kind", "expected 'straight-line'")
        name = _str(claim["tracer"], "claim.tracer")
        if name not in model.points:
            raise _Invalid("claim.tracer", f"{name[:40]!r} is not a point of the design")
        if claim["unit"] != model.unit:
            raise _Invalid("claim.unit", f"expected the driver's unit {model.unit!r}")
        c0, c1 = self.read.point(claim["range"], "claim.range", 2)
        if not c0 < c1:
            raise _Invalid("claim.range", "the θ range must be increasing")
        if claim["line"] is not None:
            la, lb, _ = self.read.point(claim["line"], "claim.line", 3)
            if la == 0 and lb == 0:
                raise _Invalid("claim.line", "a and b cannot both be 0")
        tol = None if claim["tolerance"] is None else self.read.rational(claim["tolerance"], "claim.tolerance")
        if tol is not None and tol < 0:
            raise _Invalid("claim.tolerance", "a tolerance is >= 0")
        P = model.polys
        X, Y, k = model.points[name]
        for i, (theirs, ours) in enumerate(zip(tracer, (X, Y, P.power(model.w, k)))):
            if P.reduce(P.sub(theirs, ours), model.radicals):
                self.fail(f"data.tracer[{i}]", f"is not the design's point {name} (rebuilt from the design data)")
        start = self.read.rational(model.range[0], "design.driver.range[0]")
        unit = model.unit
        shift = trig.range_shift(min(start, c0), max(start, c1), unit)
        if shift is None:
            raise _Invalid("claim.range", "the claim's and the driver's θ ranges reach θ = π (mod 2π), where "
                                          "τ = tan(θ/2) is infinite: not supported by this certificate format")
        ts, t0, t1 = (trig.tan_half_bounds(v, unit, shift) for v in (start, c0, c1))
        at = next((k for k, ((ta, tb), *_) in enumerate(pieces) if ta <= ts[0] and ts[1] <= tb), None)
        if at is None:
            self.fail("data.branch", f"no piece holds the design's start θ = {_show(start)} {unit} "
                                     "(the branch is not shown to be the one through the assembly there)")
            through = "data.branch"
        else:
            box = pieces[at][1]
            joints = []
            for j in model.unknowns[:6]:
                ix, iy = self.variables.index(f"x_{j}"), self.variables.index(f"y_{j}")
                mid = [(lo + hi) / 2 for lo, hi in (box[ix], box[iy])]
                joints.append(f"{j} ~ ({float(mid[0]):.6g}, {float(mid[1]):.6g})")
            more = ", ..." if len(model.unknowns) > 6 else ""
            through = (f"through the assembly at θ = {_show(start)} {unit} in data.branch.pieces[{at}].box"
                       + (f" ({', '.join(joints)}{more})" if joints else ""))
        self.assumptions.append(
            f"the assembly at θ = {_show(start)} {unit} (data.branch's start) is the one the design file means "
            "(kinecert chose it from the file's near positions; the checker verifies the branch from it)")
        return {"claim": dict(claim), "tracer": name, "name": _quote(self.doc["design"]["name"]),
                "tolerance": tol, "tau": (t0, t1), "through": through,
                "range_text": f"[{_show(c0)}, {_show(c1)}] {unit}"}

    def _witnesses_inside(self, setting, ts) -> bool:
        """Every witness τ lies certainly inside the claim's θ range (τ = tan(θ/2) increasing)."""
        (_, lo), (hi, _) = setting["tau"]
        bad = [j for j, t in enumerate(ts) if not lo <= t <= hi]
        for j in bad:
            self.fail(f"data.witnesses[{j}].t", "is not certainly inside the claim's θ range (checked with the "
                                                "checker's bounds of tan(θ/2))")
        return not bad

    # ---------------------------------------------------------------- exact kinds

    def _expr(self, e, path: str) -> dict:
        """Exact expansion of an expression: polynomial text, ['+', e, ...], ['*', e, ...],
        ['-', e], ['-', e, e] or ['^', e, k] (k a JSON integer), over the problem's names."""
        if isinstance(e, str):
            return self.read.polynomial(e, path, self.names)
        items = _list(e, path)
        op = _str(items[0] if items else None, f"{path}[0]")
        if (op not in ("+", "-", "*", "^") or len(items) < 2 or (op == "-" and len(items) > 3)
                or (op == "^" and len(items) != 3)):
            raise _Invalid(path, "expected polynomial text, ['+', e, ...], ['*', e, ...], ['-', e], "
                                 "['-', e, e] or ['^', e, k]")
        if op == "^":
            base = self._expr(items[1], f"{path}[1]")
            out = {(0,) * len(self.names): Fraction(1)}
            for _ in range(_int(items[2], f"{path}[2]", 0, self.limits.max_degree)):
                out = self._mul(out, base, path)
            return out
        args = [self._expr(a, f"{path}[{i}]") for i, a in enumerate(items[1:], 1)]
        if op == "-":
            return _add({}, args[0], -1) if len(args) == 1 else _add(args[0], args[1], -1)
        out = args[0]
        for a in args[1:]:
            out = _add(out, a) if op == "+" else self._mul(out, a, path)
        return out

    def _mul(self, a: dict, b: dict, path: str) -> dict:
        self.read.charge(len(a) * len(b), path)
        out: dict = {}
        for ea, ca in a.items():
            for eb, cb in b.items():
                e = tuple(x + y for x, y in zip(ea, eb))
                out[e] = out.get(e, Fraction(0)) + ca * cb
        out = {e: c for e, c in out.items() if c != 0}
        degree = max((sum(e) for e in out), default=0)
        if degree > self.limits.max_degree:
            raise LimitExceeded(path, "total degree", degree, self.limits.max_degree)
        return out

    def _term(self, poly: dict) -> str:
        """Text of the leading term of a non-zero polynomial (for a message)."""
        text = canonical.polynomial_text([max(poly.items())], self.names)
        return text if len(text) <= 80 else text[:60] + "..."

    def _kind_identity(self, data) -> None:
        if not isinstance(data, dict):
            raise _Invalid("data", f"expected an object, got {_type(data)}")
        if "zero" in data:
            _object(data, "data", ("zero",))
            for k, e in enumerate(self.read.count(data["zero"], "data.zero", "expressions")):
                p = self._expr(e, f"data.zero[{k}]")
                if p:
                    self.fail(f"data.zero[{k}]", f"not identically zero: it has the term {self._term(p)}")
            self.conclude({"kind": "identity"}, {"PROVED"}, "every expression of data.zero is identically zero")
        elif "target" in data:
            _object(data, "data", ("target", "multipliers"), ("relations",))
            target = self._expr(data["target"], "data.target")
            if "relations" in data:
                rels = [self._expr(e, f"data.relations[{k}]")
                        for k, e in enumerate(self.read.count(data["relations"], "data.relations", "relations"))]
            else:
                rels = self.equations
            mults = _list(data["multipliers"], "data.multipliers", len(rels))
            total: dict = {}
            for k, (h, g) in enumerate(zip(mults, rels)):
                total = _add(total, self._mul(self._expr(h, f"data.multipliers[{k}]"), g, f"data.multipliers[{k}]"))
            rest = _add(target, total, -1)
            if rest:
                self.fail("data.target", "target - sum of multipliers[i] * relations[i] is not zero: "
                                         f"it has the term {self._term(rest)}")
            where = "data.relations" if "relations" in data else "problem.equations"
            self.conclude({"kind": "identity"}, {"PROVED"},
                          f"data.target ({_poly_brief(target, self.names)}) = sum of data.multipliers[i] * {where}[i] "
                          f"identically: the target vanishes wherever every polynomial of {where} vanishes")
        elif "nonzero" in data:
            _object(data, "data", ("nonzero", "point"))
            p = self._expr(data["nonzero"], "data.nonzero")
            point = self.read.point(data["point"], "data.point", len(self.names))
            value = sum((c * _monomial(point, e) for e, c in p.items()), Fraction(0))
            if value == 0:
                self.fail("data.point", "the polynomial vanishes at the point: non-zero not shown")
            self.conclude({"kind": "identity"}, {"PROVED"},
                          f"data.nonzero ({_poly_brief(p, self.names)}) is not the zero polynomial: its value at "
                          f"data.point is {_show(value)}")
        else:
            _object(data, "data", ("polynomial", "equals"))
            rest = _add(self._expr(data["polynomial"], "data.polynomial"), self._expr(data["equals"], "data.equals"), -1)
            if rest:
                self.fail("data.equals", f"the two sides differ: the difference has the term {self._term(rest)}")
            self.conclude({"kind": "identity"}, {"PROVED"}, "data.polynomial and data.equals are the same polynomial")

    def _det(self, a: list, path: str) -> Fraction:
        """Exact determinant by Gaussian elimination over Fractions (1 for a 0 x 0 matrix)."""
        k = len(a)
        self.read.charge(k ** 3, path)
        a, det = [list(row) for row in a], Fraction(1)
        for c in range(k):
            p = next((i for i in range(c, k) if a[i][c] != 0), None)
            if p is None:
                return Fraction(0)
            if p != c:
                a[c], a[p], det = a[p], a[c], -det
            det *= a[c][c]
            for i in range(c + 1, k):
                f = a[i][c] / a[c][c]
                if f:
                    for j in range(c, k):
                        a[i][j] -= f * a[c][j]
        return det

    def _kind_rank(self, data) -> None:
        data = _object(data, "data", ("matrix", "rank", "witness", "kernel"))
        rows = _list(data["matrix"], "data.matrix")
        if not rows:
            raise _Invalid("data.matrix", "a matrix needs at least one row")
        m, n = len(rows), len(_list(rows[0], "data.matrix[0]"))
        if max(m, n) > self.limits.max_matrix_dim:
            raise LimitExceeded("data.matrix", "matrix rows or columns", max(m, n), self.limits.max_matrix_dim)
        self.read.charge(m * n, "data.matrix")
        M = [self.read.point(row, f"data.matrix[{i}]", n) for i, row in enumerate(rows)]
        r = _int(data["rank"], "data.rank", 0, min(m, n))
        w = _object(data["witness"], "data.witness", ("rows", "cols"))
        ri = _indices(w["rows"], "data.witness.rows", r, m)
        ci = _indices(w["cols"], "data.witness.cols", r, n)
        if self._det([[M[i][j] for j in ci] for i in ri], "data.witness") == 0:
            self.fail("data.witness", f"the {r} x {r} minor on these rows and columns is zero: rank >= {r} not shown")
        kernel = _object(data["kernel"], "data.kernel", ("basis", "cols"))
        basis = [self.read.point(v, f"data.kernel.basis[{t}]", n)
                 for t, v in enumerate(_list(kernel["basis"], "data.kernel.basis", n - r))]
        self.read.charge(len(basis) * m * n, "data.kernel.basis")
        for t, v in enumerate(basis):
            bad = next((i for i, row in enumerate(M) if sum(x * y for x, y in zip(row, v)) != 0), None)
            if bad is not None:
                self.fail(f"data.kernel.basis[{t}]", f"not in the kernel: row {bad} of M v is not zero")
        kc = _indices(kernel["cols"], "data.kernel.cols", n - r, n)
        if self._det([[v[j] for j in kc] for v in basis], "data.kernel") == 0:
            self.fail("data.kernel.cols", f"the basis minor on these coordinates is zero: the {n - r} kernel "
                                          f"vectors are not shown independent (rank <= {r} not shown)")
        sentence = f"data.matrix ({m} x {n}) has rank exactly {r} (kernel dimension {n - r})"
        claimed = self.claim.get("claimed_rank")
        if claimed is None:
            self.conclude({"kind": "rank", "rank": r}, {"PROVED"}, sentence)
        else:   # a claimed rank: PROVED iff it is the proven one, REFUTED iff not
            if isinstance(claimed, bool) or not isinstance(claimed, int):
                raise _Invalid("claim.claimed_rank", "expected an integer")
            verdict = "PROVED" if claimed == r else "REFUTED"
            self.conclude({"kind": "rank", "rank": r, "claimed_rank": claimed}, {verdict},
                          f"{sentence}: the claimed rank {claimed} is {verdict}")

    # ---------------------------------------------------------------- regions and composites

    def _region(self, data) -> tuple:
        if self.n == 0:
            raise _Invalid("problem.variables", "this kind needs at least one variable")
        arith = self._start(data, jacobian=False)
        domain = self.read.box(data["domain"], "data.domain", self.n)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        seeds = [self.read.point(v, f"data.seeds[{i}]", self.n)
                 for i, v in enumerate(_list(data["seeds"], "data.seeds", 2))]
        return arith, domain, params, seeds

    def _not_in_set(self, xs: list, params: list):
        """(j, enclosure) for the first g_j not certainly <= 0 over xs x params, else None."""
        cache: dict = {}
        for j, f in enumerate(self.system.F):
            value = self.arith.enclose(f, xs + params, cache)
            b = _upper(value)
            if b is None or b > 0:
                return j, value
        return None

    def _kind_separation(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "tree", "seeds"))
        arith, domain, params, seeds = self._region(data)
        for i, seed in enumerate(seeds):
            bad = None if _point_in(seed, domain) is None else (-1, None)
            bad = bad or self._not_in_set(arith.points(seed), params)
            if bad is not None:
                self.fail(f"data.seeds[{i}]", "seed not inside the domain" if bad[0] < 0 else
                          f"inequality {bad[0]} at the seed is not certainly <= 0: {arith.fmt(bad[1])}")
        maybe = []
        nodes = self.read.count(data["tree"], "data.tree", "tree nodes")
        for path, node, box, tag in self._leaves(nodes, domain, "the domain"):
            if tag == "maybe" and len(node) == 1:
                maybe.append((box, len(maybe)))
            elif tag == "out" and len(node) == 2:
                j = _int(node[1], f"{path}[1]", 0, len(self.equations) - 1)
                value = arith.enclose(self.system.F[j], arith.intervals(box) + params, {})
                a = _lower(value)
                if a is None or a <= 0:
                    self.fail(path, f"interval enclosure of inequality {j} over the box is not certainly > 0: "
                                    f"{arith.fmt(value)}")
            else:
                raise _Invalid(path, "expected ['split', dim, at], ['out', j] or ['maybe']")
        parent = list(range(len(maybe)))   # union-find over touching maybe leaves

        def root(k: int) -> int:
            while parent[k] != k:
                parent[k] = parent[parent[k]]
                k = parent[k]
            return k

        for j, k in _overlapping_pairs(maybe):
            parent[root(j)] = root(k)
        holders = [{root(k) for box, k in maybe if _point_in(seed, box) is None} for seed in seeds]
        for i, held in enumerate(holders):
            if not held:
                self.fail(f"data.seeds[{i}]", "no maybe leaf holds the seed")
        if holders[0] & holders[1]:
            self.fail("data.seeds", "the maybe leaves holding the two seeds are joined by a chain of touching "
                                    "maybe leaves: separation not shown")
        self.conclude({"kind": "separated"}, {"PROVED"},
                      f"data.seeds lie in S = {{x in data.domain ({_box_text(domain, self.variables)}) : every "
                      "problem.equations[j] <= 0} and in different connected components of S" + self._for_params())

    def _kind_merge(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "chain", "seeds"))
        arith, domain, params, seeds = self._region(data)
        chain = [self.read.box(b, f"data.chain[{k}]", self.n)
                 for k, b in enumerate(self.read.count(data["chain"], "data.chain", "boxes"))]
        if not chain:
            raise _Invalid("data.chain", "a merge needs at least one box")
        for k, box in enumerate(chain):
            path = f"data.chain[{k}]"
            if not _box_inside(box, domain):
                self.fail(path, "box not inside the domain")
            bad = self._not_in_set(arith.intervals(box), params)
            if bad is not None:
                self.fail(path, f"interval enclosure of inequality {bad[0]} over the box is not certainly <= 0: "
                                f"{arith.fmt(bad[1])}")
            if k and _box_separated(chain[k - 1], box):
                self.fail(path, f"box does not meet data.chain[{k - 1}]")
        for i, k in ((0, 0), (1, len(chain) - 1)):
            if _point_in(seeds[i], chain[k]) is not None:
                self.fail(f"data.seeds[{i}]", f"seed not inside data.chain[{k}]")
        self.conclude({"kind": "merged"}, {"PROVED"},
                      f"data.seeds lie in one connected component of S = {{x in data.domain "
                      f"({_box_text(domain, self.variables)}) : every problem.equations[j] <= 0}}: the chain of "
                      "boxes joins them inside S" + self._for_params())

    def _kind_composite(self, data) -> None:
        data = _object(data, "data", ("parts", "combine"))
        if data["combine"] != "all":
            raise _Invalid("data.combine", f"expected 'all', got {str(data['combine'])[:40]!r}")
        parts = self.read.count(data["parts"], "data.parts", "parts")
        if not parts:
            raise _Invalid("data.parts", "a composite needs at least one part")
        if self.depth + 1 > self.limits.max_composite_depth:
            raise LimitExceeded("data.parts", "composite nesting depth", self.depth + 1, self.limits.max_composite_depth)
        established = []
        for k, part in enumerate(parts):
            path = f"data.parts[{k}]"
            if not isinstance(part, dict) or part.get("format") != FORMAT:
                raise _Invalid(path, f"a part is a full {FORMAT} document")
            child = _Check(part, self.limits, self.read.budget, self.depth + 1, self.read.work)
            try:
                child.run()
            except _Invalid as exc:
                child.fail(exc.path, exc.message)
            for reason in child.reasons:
                self.fail(path, reason)
            self.extra_failures += child.extra_failures
            header = _header(part)
            self.part_assumptions += [f"{path}: {a}" for a in child.assumptions + child.part_assumptions]
            self.part_assumptions += [f"{path}: (stated by the producer) {a}" for a in header["unverified_assumptions"]]
            established.append(f"[{k}] {child.established}")
        self.conclude({"kind": "all"}, {"PROVED"}, "every part holds: " + "; ".join(established))


def _monomial(point: list, exps: tuple) -> Fraction:
    out = Fraction(1)
    for v, e in zip(point, exps):
        if e:
            out *= v ** e
    return out


def _overlapping_pairs(boxes: list) -> list:
    """Pairs (j, k) of (box, j) entries whose closed boxes meet; sort-and-sweep on component 0."""
    order = sorted(boxes, key=lambda item: item[0][0][0])
    active: list = []   # heap of (upper end in component 0, index into order)
    pairs = []
    for pos, (box, k) in enumerate(order):
        while active and active[0][0] < box[0][0]:
            heapq.heappop(active)
        for _, other in active:
            other_box, j = order[other]
            if not _box_separated(box, other_box):
                pairs.append((min(j, k), max(j, k)))
        heapq.heappush(active, (box[0][1], pos))
    return sorted(pairs)


# ============================================================== public entry points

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


def _unreadable(path, message: str, doc=None) -> Report:
    return Report(path=path, valid=False, reasons=[message], unreadable=True, **_header(doc))


def check_document(doc, limits: Limits = DEFAULT_LIMITS, path: str | None = None) -> Report:
    """Check one parsed certificate; never raises for bad content (see Report.unreadable)."""
    try:
        if not isinstance(doc, dict):
            raise UnreadableCertificate(f"a certificate is a JSON object, got {_type(doc)}")
        _check_depth(doc, limits.max_depth)
        try:
            canonical.canonical_bytes(doc)   # refuses floats and non-JSON values
        except ValueError as exc:
            raise UnreadableCertificate(str(exc)) from None
        if doc.get("format") != FORMAT:
            shown = str(doc.get("format"))[:60]
            raise UnreadableCertificate(f"format: not a {FORMAT} document (format is {shown!r})")
        check = _Check(doc, limits)
        try:
            check.run()
        except _Invalid as exc:
            check.fail(exc.path, exc.message)
    except CheckerError as exc:
        return _unreadable(path, str(exc), doc)
    reasons = list(check.reasons)
    if check.extra_failures:
        reasons.append(f"... and {check.extra_failures} more failure(s)")
    valid = not reasons
    header = _header(doc)
    header["unverified_assumptions"] = (check.assumptions + check.part_assumptions
                                        + [f"(stated by the producer) {a}" for a in header["unverified_assumptions"]])
    return Report(path=path, valid=valid, reasons=reasons,
                  established=check.established if valid else None, **header)


def check_file(path, limits: Limits = DEFAULT_LIMITS) -> Report:
    """Read and check one certificate file."""
    where = os.fspath(path)
    try:
        doc = load_certificate(where, limits)
    except CheckerError as exc:
        return _unreadable(where, str(exc))
    return check_document(doc, limits, where)


def recheck_paths(paths, limits: Limits = DEFAULT_LIMITS) -> list:
    """Check files and folders (every ``*.json`` below a folder, sorted), in the order given."""
    reports = []
    for item in paths:
        p = Path(item)
        if p.is_dir():
            reports.extend(check_file(f, limits) for f in sorted(p.rglob("*.json")) if f.is_file())
        elif p.exists():
            reports.append(check_file(p, limits))
        else:
            reports.append(_unreadable(os.fspath(item), f"{os.fspath(item)}: no such file or folder"))
    return reports
