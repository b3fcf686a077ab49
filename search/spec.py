"""``kinecert.synthesis/1`` files: what to synthesise (linkage type, precision points, bounds, seed, starts,
Levenberg–Marquardt iterations per start, the point continuation's first stage).

Parsing only; every error is an InputError naming the file, the field and the value (docs/formats.md,
section *Synthesis files*). The spec is also a plain JSON-able dict (``to_dict``/``from_dict``) so that
worker processes and Dask tasks receive it by value.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass
from fractions import Fraction
from pathlib import Path

from kinecert.verify.designfile import Fields, number_pair, read_toml
from kinecert.verify.errors import DesignError, InputError

FORMAT = "kinecert.synthesis/1"
LINKAGES = ("four-bar", "stephenson-i", "watt-i2")
MAX_POINTS = 40
MAX_STARTS = 10 ** 9
ITERATIONS = 160          # Levenberg–Marquardt iterations per start (LMOptions' default)
MAX_ITERATIONS = 100_000
FIRST_POINTS = 0          # no point continuation: every start runs on all the precision points


def _show(q: Fraction) -> str:
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


@dataclass(frozen=True)
class SynthesisSpec:
    """A parsed synthesis file. Points and bounds are exact rationals (as text ``p/q`` in ``to_dict``)."""

    path: str
    sha256: str
    name: str
    linkage: str
    points: tuple[tuple[Fraction, Fraction], ...]
    region: tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]
    max_length: Fraction
    min_length: Fraction
    seed: int
    starts: int
    chunk: int
    near_miss: float
    tolerance: Fraction | None
    iterations: int = ITERATIONS
    first_points: int = FIRST_POINTS

    @property
    def npoints(self) -> int:
        return len(self.points)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["points"] = [[_show(x), _show(y)] for x, y in self.points]
        d["region"] = [[_show(a), _show(b)] for a, b in self.region]
        d["max_length"], d["min_length"] = _show(self.max_length), _show(self.min_length)
        d["tolerance"] = None if self.tolerance is None else _show(self.tolerance)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SynthesisSpec":
        return cls(d["path"], d["sha256"], d["name"], d["linkage"],
                   tuple((Fraction(x), Fraction(y)) for x, y in d["points"]),
                   tuple((Fraction(a), Fraction(b)) for a, b in d["region"]),
                   Fraction(d["max_length"]), Fraction(d["min_length"]), d["seed"], d["starts"], d["chunk"],
                   d["near_miss"], None if d["tolerance"] is None else Fraction(d["tolerance"]),
                   d.get("iterations", ITERATIONS), d.get("first_points", FIRST_POINTS))


def load_spec(path: str | Path) -> SynthesisSpec:
    """Parse and validate a ``kinecert.synthesis/1`` file (InputError naming file, field and value)."""
    doc, data = read_toml(path)
    try:
        return parse_spec(doc, str(path), hashlib.sha256(data).hexdigest())
    except InputError as exc:
        raise exc.in_file(str(path)) from None


def parse_spec(doc: dict, path: str, sha256: str = "") -> SynthesisSpec:
    top = Fields(doc, "", ("format", "name", "linkage", "points", "bounds", "seed", "starts", "chunk",
                           "near_miss", "tolerance", "iterations", "first_points"))
    fmt = top.raw("format")
    if fmt != FORMAT:
        raise DesignError(f"expected {FORMAT!r}, got {fmt!r}", field="format")
    name = top.string("name", "unnamed")
    linkage = top.string("linkage", choices=LINKAGES)
    raw_points = top.array("points")
    if not 2 <= len(raw_points) <= MAX_POINTS:
        raise DesignError(f"expected 2 to {MAX_POINTS} precision points, got {len(raw_points)}", field="points")
    points = tuple(number_pair(p, f"points[{i}]", rational=True) for i, p in enumerate(raw_points))
    for i in range(len(points)):
        for j in range(i):
            if points[i] == points[j]:
                raise DesignError(f"the same point as points[{j}]: [{_show(points[i][0])}, {_show(points[i][1])}]",
                                  field=f"points[{i}]")
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    size = max(max(xs) - min(xs), max(ys) - min(ys))
    b = Fields(top.raw("bounds", {}), "bounds", ("region", "max_length", "min_length"))
    if b.has("region"):
        region_raw = b.array("region", length=2)
        region = tuple(number_pair(r, f"bounds.region[{i}]", rational=True) for i, r in enumerate(region_raw))
        for i, (lo, hi) in enumerate(region):
            if not lo < hi:
                raise DesignError(f"expected lo < hi, got [{_show(lo)}, {_show(hi)}]", field=f"bounds.region[{i}]")
    else:
        region = ((min(xs) - size, max(xs) + size), (min(ys) - size, max(ys) + size))
    max_length = b.rational("max_length", 4 * size)
    if max_length <= 0:
        raise DesignError(f"expected a positive length, got {_show(max_length)}", field="bounds.max_length")
    min_length = b.rational("min_length", size / 1000)
    if not 0 < min_length < max_length:
        raise DesignError(f"expected 0 < min_length < max_length = {_show(max_length)}, got {_show(min_length)}",
                          field="bounds.min_length")
    seed = top.integer("seed", 0, minimum=0)
    starts = top.integer("starts", 2000, minimum=1)
    if starts > MAX_STARTS:
        raise DesignError(f"expected at most {MAX_STARTS} starts, got {starts}", field="starts")
    chunk = top.integer("chunk", 256, minimum=1)
    iterations = top.integer("iterations", ITERATIONS, minimum=1)
    if iterations > MAX_ITERATIONS:
        raise DesignError(f"expected at most {MAX_ITERATIONS} iterations per start, got {iterations}",
                          field="iterations")
    first_points = top.integer("first_points", FIRST_POINTS, minimum=0)
    if first_points and linkage != "stephenson-i":
        raise DesignError(f"expected 0: the point continuation is implemented for linkage \"stephenson-i\" only, "
                          f"got {first_points} ({linkage})", field="first_points")
    if first_points and not 2 <= first_points < len(points):
        raise DesignError(f"expected 0 (off) or 2 to {len(points) - 1} (fewer than the {len(points)} points), "
                          f"got {first_points}", field="first_points")
    near_miss = float(top.rational("near_miss", Fraction(1, 10 ** 8)))
    if not 0 < near_miss < 1:
        raise DesignError(f"expected a residual in (0, 1), got {near_miss!r}", field="near_miss")
    tolerance = top.rational("tolerance") if top.has("tolerance") else None
    if tolerance is not None and tolerance <= 0:
        raise DesignError(f"expected a positive tolerance, got {_show(tolerance)}", field="tolerance")
    return SynthesisSpec(path, sha256, name, linkage, points, region, max_length, min_length, seed, starts,
                         chunk, near_miss, tolerance, iterations, first_points)
