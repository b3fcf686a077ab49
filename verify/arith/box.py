"""Boxes: interval vectors with exact rational endpoints (closed, finite, lo <= hi in every component).

Exact endpoints keep bisection, containment and the certificate text exact; a box becomes Arb balls
only when it is evaluated (:meth:`Box.to_arbs` returns balls that contain the box).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable, Sequence

from flint import arb, fmpq

from ..errors import BoxError
from .arbfun import arb_endpoints, arb_from_interval, to_fmpq


def _rational(value, field: str) -> fmpq:
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise BoxError(f"endpoint must be finite, got {value!r}", field=field)
        q = Fraction(value)
        return fmpq(q.numerator, q.denominator)
    if isinstance(value, str):
        try:
            q = Fraction(value.strip())
        except (ValueError, ZeroDivisionError):
            raise BoxError(f"endpoint must be an exact rational, got {value!r}", field=field) from None
        return fmpq(q.numerator, q.denominator)
    try:
        return to_fmpq(value)
    except TypeError:
        raise BoxError(f"endpoint must be an exact rational, got {value!r}", field=field) from None


@dataclass(frozen=True)
class Box:
    """A closed box ``[lo_0, hi_0] x ... x [lo_{n-1}, hi_{n-1}]`` with exact rational endpoints."""

    lo: tuple[fmpq, ...]
    hi: tuple[fmpq, ...]

    def __post_init__(self):
        if len(self.lo) != len(self.hi):
            raise BoxError(f"{len(self.lo)} lower and {len(self.hi)} upper endpoints", field="box")
        for i, (a, b) in enumerate(zip(self.lo, self.hi)):
            if not (isinstance(a, fmpq) and isinstance(b, fmpq)):
                raise BoxError(f"component {i}: endpoints must be fmpq, got {a!r}, {b!r}", field="box")
            if a > b:
                raise BoxError(f"component {i} is empty or inverted: [{a}, {b}]", field=f"box[{i}]")

    # construction -------------------------------------------------------------------------
    @classmethod
    def _trusted(cls, lo: tuple[fmpq, ...], hi: tuple[fmpq, ...]) -> "Box":
        """Internal: a box from endpoints already known to be valid (skips the checks)."""
        box = object.__new__(cls)
        object.__setattr__(box, "lo", lo)
        object.__setattr__(box, "hi", hi)
        return box

    @classmethod
    def from_intervals(cls, intervals: Iterable[Sequence], field: str = "box") -> "Box":
        """Build from pairs (lo, hi) of ints, Fractions, fmpq, rational strings or finite floats."""
        lo, hi = [], []
        for i, pair in enumerate(intervals):
            if len(pair) != 2:
                raise BoxError(f"component {i} must be a pair [lo, hi], got {pair!r}", field=f"{field}[{i}]")
            lo.append(_rational(pair[0], f"{field}[{i}][0]"))
            hi.append(_rational(pair[1], f"{field}[{i}][1]"))
        if not lo:
            raise BoxError("a box needs at least one component", field=field)
        return cls(tuple(lo), tuple(hi))

    @classmethod
    def point(cls, values: Sequence) -> "Box":
        q = tuple(_rational(v, f"point[{i}]") for i, v in enumerate(values))
        return cls(q, q)

    @classmethod
    def from_arbs(cls, balls: Sequence[arb]) -> "Box":
        """The exact box [mid - rad, mid + rad] of each (finite) ball."""
        ends = [arb_endpoints(b) for b in balls]
        return cls(tuple(e[0] for e in ends), tuple(e[1] for e in ends))

    # queries ------------------------------------------------------------------------------
    @property
    def dim(self) -> int:
        return len(self.lo)

    def __len__(self) -> int:
        return len(self.lo)

    def intervals(self) -> list[tuple[fmpq, fmpq]]:
        return list(zip(self.lo, self.hi))

    def widths(self) -> list[fmpq]:
        return [b - a for a, b in zip(self.lo, self.hi)]

    def width(self) -> fmpq:
        """The largest component width."""
        return max(self.widths())

    def midpoint(self) -> tuple[fmpq, ...]:
        return tuple((a + b) / 2 for a, b in zip(self.lo, self.hi))

    def dyadic_midpoint(self) -> tuple[fmpq, ...]:
        """A point of the box with short dyadic coordinates near the midpoint (strictly inside every
        component of positive width; the endpoint itself in a component of width 0)."""
        return tuple(dyadic_between(a, b) if a < b else a for a, b in zip(self.lo, self.hi))

    def volume(self) -> fmpq:
        v = fmpq(1)
        for w in self.widths():
            v *= w
        return v

    def widest(self) -> int:
        widths = self.widths()
        return max(range(len(widths)), key=lambda i: (widths[i], -i))

    def contains_point(self, point: Sequence) -> bool:
        """Closed containment of an exact point (int, Fraction or fmpq coordinates, one per component)."""
        if len(point) != len(self.lo):
            raise BoxError(f"a point of {len(point)} coordinates for a box of {len(self.lo)} components",
                           field="point")
        coords = []
        for i, x in enumerate(point):
            try:
                coords.append(to_fmpq(x))
            except TypeError:
                raise BoxError(f"coordinate {i} must be an exact rational, got {x!r}", field="point") from None
        return all(a <= x <= b for a, b, x in zip(self.lo, self.hi, coords))

    def _same_dim(self, other: "Box") -> None:
        if len(other.lo) != len(self.lo):
            raise BoxError(f"boxes of {len(self.lo)} and {len(other.lo)} components", field="box")

    def contains(self, other: "Box") -> bool:
        """Closed containment: other is a subset of self."""
        self._same_dim(other)
        return all(a <= c and d <= b for a, b, c, d in zip(self.lo, self.hi, other.lo, other.hi))

    def contains_interior(self, other: "Box") -> bool:
        """Strict containment: other lies in the interior of self."""
        self._same_dim(other)
        return all(a < c and d < b for a, b, c, d in zip(self.lo, self.hi, other.lo, other.hi))

    def overlaps(self, other: "Box") -> bool:
        self._same_dim(other)
        return all(c <= b and a <= d for a, b, c, d in zip(self.lo, self.hi, other.lo, other.hi))

    def is_disjoint(self, other: "Box") -> bool:
        return not self.overlaps(other)

    # operations ---------------------------------------------------------------------------
    def intersection(self, other: "Box") -> "Box | None":
        """The intersection, or None if it is empty."""
        if not self.overlaps(other):
            return None
        lo = tuple(max(a, c) for a, c in zip(self.lo, other.lo))
        hi = tuple(min(b, d) for b, d in zip(self.hi, other.hi))
        return Box(lo, hi)

    def hull(self, other: "Box") -> "Box":
        self._same_dim(other)
        lo = tuple(min(a, c) for a, c in zip(self.lo, other.lo))
        hi = tuple(max(b, d) for b, d in zip(self.hi, other.hi))
        return Box(lo, hi)

    def split(self, dim: int, at: fmpq | None = None) -> tuple["Box", "Box"]:
        """Two boxes covering self, cut at ``at`` (default the midpoint) in component ``dim``."""
        a, b = self.lo[dim], self.hi[dim]
        at = (a + b) / 2 if at is None else to_fmpq(at)
        if not a < at < b:
            raise BoxError(f"cut {at} not strictly inside component {dim} [{a}, {b}]", field="box")
        left = Box._trusted(self.lo, self.hi[:dim] + (at,) + self.hi[dim + 1:])
        right = Box._trusted(self.lo[:dim] + (at,) + self.lo[dim + 1:], self.hi)
        return left, right

    def bisect(self, dim: int | None = None) -> tuple["Box", "Box"]:
        return self.split(self.widest() if dim is None else dim)

    def inflate(self, rel: fmpq, absolute: fmpq = fmpq(0)) -> "Box":
        """Epsilon-inflation: widen every component by rel * width + absolute on each side."""
        lo, hi = [], []
        for a, b in zip(self.lo, self.hi):
            pad = (b - a) * rel + absolute
            lo.append(a - pad)
            hi.append(b + pad)
        return Box(tuple(lo), tuple(hi))

    def round_out(self, bits: int = 60) -> "Box":
        """A box containing self whose endpoints are dyadic with at most ``bits`` significant bits.

        Keeps certificate text short after many exact operations.
        """
        return Box(tuple(_round_dyadic(a, bits, down=True) for a in self.lo),
                   tuple(_round_dyadic(b, bits, down=False) for b in self.hi))

    # conversions --------------------------------------------------------------------------
    def to_arbs(self) -> list[arb]:
        """Balls (at the current precision) each containing the matching component."""
        return [arb_from_interval(a, b) for a, b in zip(self.lo, self.hi)]

    def to_floats(self) -> tuple[list[float], list[float]]:
        """Float endpoints rounded outward (lo down, hi up)."""
        from .interval_np import outward_float_bounds

        pairs = [outward_float_bounds(a, b) for a, b in zip(self.lo, self.hi)]
        return [p[0] for p in pairs], [p[1] for p in pairs]

    def to_text(self) -> list[list[str]]:
        """Exact text: one ["lo", "hi"] pair of rationals per component (certificate grammar)."""
        return [[str(a), str(b)] for a, b in zip(self.lo, self.hi)]

    @classmethod
    def from_text(cls, text: Sequence[Sequence[str]], field: str = "box") -> "Box":
        return cls.from_intervals(text, field)

    def __str__(self) -> str:
        return " x ".join(f"[{a}, {b}]" for a, b in zip(self.lo, self.hi))


def _round_dyadic(q: fmpq, bits: int, down: bool) -> fmpq:
    """Round q to a dyadic rational with ``bits`` significant bits, towards -inf (down) or +inf."""
    if q == 0:
        return q
    num, den = int(q.p), int(q.q)
    if den & (den - 1) == 0 and abs(num).bit_length() <= bits:
        return q
    # scale so that |q| * 2**s has about `bits` bits before the binary point
    s = bits - (abs(num).bit_length() - den.bit_length())
    scaled_num = num * (1 << s) if s >= 0 else num
    scaled_den = den if s >= 0 else den * (1 << -s)
    n = scaled_num // scaled_den if down else -((-scaled_num) // scaled_den)
    return fmpq(n, 1 << s) if s >= 0 else fmpq(n * (1 << -s))


def dyadic_between(a: fmpq, b: fmpq) -> fmpq:
    """A dyadic rational near the midpoint of [a, b] and strictly inside it (a < b): the float
    midpoint when it qualifies, else the shortest of 24, 53, 106-bit roundings, else the midpoint."""
    fa, fb = float(a), float(b)
    fm = (fa + fb) / 2
    if fa < fm < fb:
        cand = fmpq(*fm.as_integer_ratio())
        if a < cand < b:
            return cand
    mid = (a + b) / 2
    for bits in (24, 53, 106):
        cand = _round_dyadic(mid, bits, down=True)
        if a < cand < b:
            return cand
    return mid
