"""Planar bar-and-joint linkages (format ``kinecert.linkage/1``): parsing, the polynomial model,
the certified assemblies at the first driver value, and the certified branch over the driver range.

Model (docs/formats.md, "kinecert.linkage/1"). Points are joints (fixed, or free, optionally with a ``near`` position) and
attached points E = U + u (V - U) + v rot90(V - U), rot90(x, y) = (-y, x), rigid with a bar "U-V".
Points whose position follows from fixed joints alone (fixed joints, and attached points hanging on
bars between such points) are *ground* points: their exact coordinates are Surds, bars between two
of them are checked exactly (squared lengths compared as Surds) and are not constraints.

Polynomial system. Unknowns are the coordinates ``x_J, y_J`` of the free joints other than the crank
point, plus one unknown ``sqrtm`` per square root sqrt(m) occurring in the data (with the equation
sqrtm² - m = 0, as in verify/robots/model.py), so that every coefficient is rational. The one parameter is
``tau`` = tan(θ/2), θ the crank angle from +x; the crank point is

    K(τ) = pivot + r ((1 - τ²), 2τ) / (1 + τ²),

which replaces the crank bar (its constraint holds identically). Each point is carried as
(X, Y, k) meaning (X, Y) / (1 + τ²)^k with polynomial X, Y; every constraint (bar: |P - Q|² - L² = 0;
slide: a x + b y + c = 0; an attached crank point: E = K) is multiplied through by the power of
(1 + τ²) that clears its denominators. Since 1 + τ² > 0 for real τ, this adds no real solutions:
the real zero set of the polynomial system is exactly the configuration space at angle θ.

dof. 2·(free joints) − (bars and slides not between ground points) must be 1; the driver removes it,
and the system in the unknowns above is then square (the crank point is a free joint: two unknowns
and one bar fewer; an attached crank point: two equations E = K instead of its bar).

Driver range. Stored exactly as written: rationals in radians (``unit = "rad"``, the default) or in
degrees (``unit = "deg"``: rational degrees, θ = value·π/180, never rounded to radians), or in radians
exact multiples of π ("pi/2", "-3*pi/4", "2*pi": verify/arith/numbers.PiMultiple), or ``"full"`` (one
full turn [0, 2π], [0, 360] in degrees). The range must be increasing and at most one full turn,
decided exactly (π is irrational, so an Arb comparison at a rising precision decides it).
``tau_interval`` turns a θ range into an OUTER rational enclosure of the τ range: the branch certified
over it covers slightly more than the driver range, never less.

Charts. τ = tan(θ/2) is infinite at θ = π (mod 2π). The second chart is σ = tan((θ - π)/2) = -cot(θ/2),
the τ of the crank turned by π: K(σ) = pivot + r((σ² - 1), -2σ)/(1 + σ²) (``build_model(linkage, SIGMA)``:
the τ model with the crank radius -r). Both have the same unknowns; at one crank angle both systems have
the same real solutions. An angle is written θ = mπ + 2 atan(p) with m ("half-turns") even in the τ chart
and odd in the σ chart; ``chart_plan`` cuts a θ range at the angles π/2 + kπ (where |τ| = |σ| = 1) into
segments on which |p| <= 1 (up to the outer pads), and ``follow_chain`` certifies the branch along
them, chained at each junction (p = 1 in one chart is p = -1 in the next: the same angle). A driver range
inside [-3π/4, 3π/4] (mod 2π) keeps the single τ chart (``single_chart_shift``), as before charts existed.

Assembly. ``assemble`` uses the certified enumeration of every assembly at the first driver value
(verify/linkages/assembly.py) and the file's choice among them (the top-level ``assembly = N``, an index
from 0 in the enumeration's order, or ``near`` positions nearer to the intended assembly than to every
other one); the branch starts from the chosen certified root's midpoint. ``branch`` returns
verify.parametric's certified BranchResult.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property
from typing import Any

import numpy as np
from flint import arb, fmpq, fmpq_mpoly

from ..arith.arbfun import arb_endpoints, to_fmpq
from ..arith.box import Box, _round_dyadic, dyadic_between
from ..arith.numbers import Angle, PiMultiple, Surd, angle_arb, angle_parts, angle_text, compare_angles, \
    parse_number, parts_arb, parts_sign
from ..arith.polynomial import PolySystem, TermList, poly_text
from ..arith.precision import workprec
from ..arith.radicals import lift as lift_surd
from ..arith.radicals import radical_equation, radical_name, radicands
from ..designfile import Claim, Fields, angle_interval, number_pair, parse_claims
from ..errors import DesignError
from ..solve.hints import FloatProgram, newton_float, power_float, tan_float
from ..solve.parametric import BranchResult, follow_branch

FORMAT = "kinecert.linkage/1"
NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z", re.ASCII)
TAU = "tau"
SIGMA = "sigma"   # the second chart's parameter: σ = tan((θ - π)/2) = -cot(θ/2) (module docstring, "Charts")
STRAIGHT_LINE_FIELDS = ("tracer", "line", "tolerance", "range")


# the model ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Joint:
    name: str
    fixed: tuple[Surd, Surd] | None
    near: tuple[float, float] | None

    @property
    def is_fixed(self) -> bool:
        return self.fixed is not None


@dataclass(frozen=True)
class Bar:
    a: str
    b: str
    length: Surd

    @property
    def key(self) -> str:
        return f"{self.a}-{self.b}"


@dataclass(frozen=True)
class Attached:
    """E = U + u (V - U) + v rot90(V - U), (U, V) = ``on`` in the order written."""

    name: str
    on: tuple[str, str]
    u: Surd
    v: Surd


@dataclass(frozen=True)
class Slide:
    point: str
    line: tuple[Surd, Surd, Surd]   # a x + b y + c = 0


@dataclass(frozen=True)
class Driver:
    """The crank: ``point`` turns about the fixed joint ``pivot`` at distance ``length``.

    ``range`` holds the exact values as written, in ``unit`` ("rad" or "deg"): rationals, or (radians)
    exact multiples of π (verify/arith/numbers.PiMultiple).
    """

    pivot: str
    point: str
    length: Surd
    range: tuple[Angle, Angle]
    unit: str = "rad"

    @property
    def full_turn(self) -> bool:
        """The range is exactly one full turn (θ1 - θ0 = 2π, decided exactly)."""
        (r0, p0), (r1, p1) = (angle_parts(v, self.unit) for v in self.range)
        return r0 == r1 and p1 - p0 == 2

    def tau_range(self, prec: int = 128) -> tuple[fmpq, fmpq]:
        return tau_interval(self.range[0], self.range[1], self.unit, prec)


@dataclass(frozen=True)
class StraightLine:
    """A parsed ``straight-line`` claim (range in the driver's unit; line None = to be inferred)."""

    index: int
    tracer: str
    line: tuple[Surd, Surd, Surd] | None
    tolerance: Fraction | None
    range: tuple[Angle, Angle]


@dataclass(eq=False)
class Linkage:
    name: str
    joints: dict[str, Joint]
    bars: tuple[Bar, ...]
    attached: dict[str, Attached]          # in dependency order (every point after those it hangs on)
    slides: tuple[Slide, ...]
    driver: Driver
    ground: dict[str, tuple[Surd, Surd]]   # exact positions of the ground points
    claims: tuple[StraightLine, ...] = ()
    assembly: "Assembly | None" = None
    assembly_index: int | None = None      # the file's ``assembly = N`` (None: not given)

    @property
    def points(self) -> list[str]:
        return list(self.joints) + list(self.attached)

    @property
    def free_joints(self) -> list[str]:
        return [n for n, j in self.joints.items() if not j.is_fixed]

    def bar(self, a: str, b: str) -> Bar | None:
        for bar in self.bars:
            if {bar.a, bar.b} == {a, b}:
                return bar
        return None

    def size(self) -> float:
        """A length scale: the diameter of the fixed and near positions, or the longest bar if larger."""
        pts = [tuple(float(c) for c in j.fixed) if j.is_fixed else j.near for j in self.joints.values()
               if j.is_fixed or j.near is not None]
        diam = max((math.dist(p, q) for p in pts for q in pts), default=0.0)
        return max([diam] + [float(b.length) for b in self.bars] + [1e-300])

    def dof(self) -> int:
        constraints = sum(1 for b in self.bars if not (b.a in self.ground and b.b in self.ground))
        constraints += sum(1 for s in self.slides if s.point not in self.ground)
        return 2 * len(self.free_joints) - constraints

    @cached_property
    def model(self) -> LinkageModel:
        return build_model(self)

    def chart_model(self, half_turns: int) -> LinkageModel:
        """The model in the chart of θ = mπ + 2 atan(p) (m = ``half_turns``): ``model`` (τ) for m even, the σ
        chart's (the crank point pivot + r((σ² - 1), -2σ)/(1 + σ²)) for m odd."""
        if half_turns % 2 == 0:
            return self.model
        cached = self.__dict__.get("_sigma_model")
        if cached is None:
            cached = self.__dict__["_sigma_model"] = build_model(self, SIGMA)
        return cached


# parsing --------------------------------------------------------------------------------------
def _check_name(name: Any, where: str) -> str:
    if not isinstance(name, str) or not NAME.match(name):
        raise DesignError(f"invalid name {name!r} (names are [A-Za-z][A-Za-z0-9_]*)", field=where)
    return name


def _bar_ends(text: Any, where: str, known: set[str] | None = None) -> tuple[str, str]:
    if not isinstance(text, str) or text.count("-") != 1:
        raise DesignError(f"a bar is written \"X-Y\", got {text!r}", field=where)
    a, b = (s.strip() for s in text.split("-"))
    for end in (a, b):
        _check_name(end, where)
        if known is not None and end not in known:
            raise DesignError(f"bar {text!r} names the unknown point {end!r}", field=where)
    if a == b:
        raise DesignError(f"a bar joins two different points, got {text!r}", field=where)
    return a, b


def _at_most_2pi(lo: Angle, hi: Angle, unit: str) -> bool:
    """hi - lo <= 2π, decided exactly (π is irrational: Arb at a rising precision unless it is exact)."""
    (r0, p0), (r1, p1) = angle_parts(lo, unit), angle_parts(hi, unit)
    return parts_sign(r1 - r0, p1 - p0 - 2) <= 0


def parse_linkage(doc: dict, path: str, *, choose: bool = True):
    """Parse and validate a ``kinecert.linkage/1`` document; returns (name, Linkage, claims).

    Validation includes the model (dof = 1) and the assembly: every assembly at the first driver value,
    certified, and the file's choice among them (``assemble``; kept as ``linkage.assembly``). With
    ``choose=False`` the assembly is left to the caller (``kinecert assemble`` lists the assemblies of
    a file that does not choose yet). Raises DesignError naming the field and the value.
    """
    top = Fields(doc, "", ("format", "name", "joints", "bars", "attached", "slides", "driver", "claims",
                           "assembly"))
    name = top.string("name", "unnamed")
    assembly_index = top.integer("assembly", None, minimum=0) if top.has("assembly") else None

    # joints
    jt = top.raw("joints")
    if not isinstance(jt, dict) or not jt:
        raise DesignError("expected a non-empty table of joints", field="joints")
    joints: dict[str, Joint] = {}
    for jname, table in jt.items():
        where = f"joints.{jname}"
        _check_name(jname, where)
        f = Fields(table, where, ("fixed", "near"))
        if f.has("fixed") and f.has("near"):
            raise DesignError("a joint is either fixed or free (with near), not both", field=where)
        if f.has("fixed"):
            joints[jname] = Joint(jname, number_pair(f.raw("fixed"), f.path("fixed")), None)
        elif f.has("near"):   # optional: only to choose among several assemblies
            near = number_pair(f.raw("near"), f.path("near"))
            joints[jname] = Joint(jname, None, (float(near[0]), float(near[1])))
        else:
            joints[jname] = Joint(jname, None, None)

    # attached points (names first: bars may join them)
    at = top.raw("attached", {})
    if not isinstance(at, dict):
        raise DesignError(f"expected a table, got {at!r}", field="attached")
    for aname in at:
        _check_name(aname, f"attached.{aname}")
        if aname in joints:
            raise DesignError(f"duplicate name {aname!r}: already a joint", field=f"attached.{aname}")
    known = set(joints) | set(at)

    # bars
    bt = top.raw("bars")
    if not isinstance(bt, dict) or not bt:
        raise DesignError("expected a non-empty table of bars", field="bars")
    bars: list[Bar] = []
    seen: dict[frozenset, str] = {}
    for key, value in bt.items():
        where = f"bars.{key}"
        a, b = _bar_ends(key, where, known)
        pair = frozenset((a, b))
        if pair in seen:
            raise DesignError(f"bar {key!r} is the same bar as {seen[pair]!r} (given twice)", field=where)
        seen[pair] = key
        length = parse_number(value, where)
        if length.sign() <= 0:
            raise DesignError(f"a bar length must be positive, got {length}", field=where)
        bars.append(Bar(a, b, length))

    def listed(text: str, where: str) -> tuple[str, str]:
        ends = _bar_ends(text, where)
        if frozenset(ends) not in seen:
            raise DesignError(f"{text!r} is not a listed bar", field=where)
        return ends

    raw_attached: dict[str, Attached] = {}
    for aname, table in at.items():
        where = f"attached.{aname}"
        f = Fields(table, where, ("on", "u", "v"))
        on = listed(f.string("on"), f.path("on"))
        raw_attached[aname] = Attached(aname, on, f.number("u"), f.number("v", 0))
    attached = _dependency_order(raw_attached)

    # ground points: exact positions
    ground: dict[str, tuple[Surd, Surd]] = {n: j.fixed for n, j in joints.items() if j.is_fixed}
    for aname, e in attached.items():
        if all(p in ground for p in e.on):
            ground[aname] = _attach(ground[e.on[0]], ground[e.on[1]], e.u, e.v)
    for bar in bars:
        if bar.a in ground and bar.b in ground:
            (ax, ay), (bx, by) = ground[bar.a], ground[bar.b]
            d2 = (ax - bx) * (ax - bx) + (ay - by) * (ay - by)
            if d2 != bar.length * bar.length:
                raise DesignError(
                    f"bar between ground points has length {bar.length} but their squared distance is "
                    f"{d2} (length² = {bar.length * bar.length})", field=f"bars.{bar.key}")

    # slides
    slides = []
    for i, table in enumerate(top.tables("slides")):
        where = f"slides[{i}]"
        f = Fields(table, where, ("point", "line"))
        point = f.string("point")
        if point not in known:
            raise DesignError(f"unknown point {point!r}", field=f.path("point"))
        line = _line(f.raw("line"), f.path("line"))
        if point in ground:
            gx, gy = ground[point]
            if not (line[0] * gx + line[1] * gy + line[2]).is_zero():
                raise DesignError(f"the ground point {point!r} is not on the line", field=where)
        slides.append(Slide(point, line))

    # driver
    df = Fields(top.raw("driver"), "driver", ("crank", "range", "unit"))
    crank_text = df.string("crank")
    pivot, cpoint = listed(crank_text, df.path("crank"))
    if pivot not in joints or not joints[pivot].is_fixed:
        raise DesignError(f"the crank's first point {pivot!r} must be a fixed joint", field=df.path("crank"))
    if cpoint in ground:
        raise DesignError(f"the crank's second point {cpoint!r} is a ground point: it cannot turn",
                          field=df.path("crank"))
    unit = df.string("unit", "rad", choices=("rad", "deg"))
    drange = angle_interval(df.raw("range"), df.path("range"), unit)
    if not _at_most_2pi(drange[0], drange[1], unit):
        raise DesignError(f"the driver range must be at most one full turn (2π), got [{angle_text(drange[0])}, "
                          f"{angle_text(drange[1])}] {unit}", field=df.path("range"))
    crank_bar = next(b for b in bars if {b.a, b.b} == {pivot, cpoint})
    driver = Driver(pivot, cpoint, crank_bar.length, drange, unit)

    claims = parse_claims(top, {"straight-line": STRAIGHT_LINE_FIELDS})
    parsed = tuple(_straight_line(c, known, drange, unit) for c in claims)
    linkage = Linkage(name, joints, tuple(bars), attached, tuple(slides), driver, ground, parsed,
                      assembly_index=assembly_index)
    if choose:
        linkage.assembly = assemble(linkage)
    return name, linkage, claims


def _line(value: Any, where: str) -> tuple[Surd, Surd, Surd]:
    if not isinstance(value, list) or len(value) != 3:
        raise DesignError(f"expected a line [a, b, c] (a x + b y + c = 0), got {value!r}", field=where)
    a, b, c = (parse_number(v, f"{where}[{k}]") for k, v in enumerate(value))
    if a.is_zero() and b.is_zero():
        raise DesignError(f"a and b of a line a x + b y + c = 0 cannot both be 0, got {value!r}", field=where)
    return a, b, c


def _straight_line(claim: Claim, known: set[str], drange, unit: str = "rad") -> StraightLine:
    f = Fields(claim.fields, f"claims[{claim.index}]", STRAIGHT_LINE_FIELDS)
    tracer = f.string("tracer")
    if tracer not in known:
        raise DesignError(f"unknown point {tracer!r}", field=f.path("tracer"))
    line = _line(f.raw("line"), f.path("line")) if f.has("line") else None
    tol = None
    if f.has("tolerance"):
        tol = f.rational("tolerance")
        if tol <= 0:
            raise DesignError(f"a tolerance must be positive, got {tol}", field=f.path("tolerance"))
    rng = drange
    if f.has("range"):
        rng = angle_interval(f.raw("range"), f.path("range"), unit)
        if compare_angles(rng[0], drange[0], unit) < 0 or compare_angles(rng[1], drange[1], unit) > 0:
            raise DesignError(f"the claim range [{angle_text(rng[0])}, {angle_text(rng[1])}] is not inside the "
                              f"driver range [{angle_text(drange[0])}, {angle_text(drange[1])}]", field=f.path("range"))
    return StraightLine(claim.index, tracer, line, tol, rng)


def _dependency_order(attached: dict[str, Attached]) -> dict[str, Attached]:
    """Attached points ordered so that each follows the points it hangs on; DesignError on a cycle."""
    order: dict[str, Attached] = {}
    state: dict[str, int] = {}   # 1 = on the stack, 2 = done

    def visit(n: str, trail: list[str]) -> None:
        if state.get(n) == 2 or n not in attached:
            return
        if state.get(n) == 1:
            cycle = trail[trail.index(n):] + [n]
            raise DesignError(f"attached points form a cycle: {' -> '.join(cycle)}", field=f"attached.{n}.on")
        state[n] = 1
        for end in attached[n].on:
            visit(end, trail + [n])
        state[n] = 2
        order[n] = attached[n]

    for n in attached:
        visit(n, [])
    return order


def _attach(U, V, u, v):
    """E = U + u (V - U) + v rot90(V - U) for exact (Surd) or polynomial coordinates."""
    dx, dy = V[0] - U[0], V[1] - U[1]
    return U[0] + u * dx - v * dy, U[1] + u * dy + v * dx


# the polynomial system ------------------------------------------------------------------------
@dataclass(frozen=True)
class PointPoly:
    """A point (x, y) / (1 + p²)^k with polynomial numerators over the model's context (p = τ or σ, the
    context's last name: the chart's parameter)."""

    x: fmpq_mpoly
    y: fmpq_mpoly
    k: int

    @property
    def denominator(self) -> fmpq_mpoly:
        tau = self.x.context().gens()[-1]
        return (1 + tau * tau) ** self.k

    @property
    def homogeneous(self) -> tuple[fmpq_mpoly, fmpq_mpoly, fmpq_mpoly]:
        """(X, Y, W) with the point = (X/W, Y/W), W = (1 + τ²)^k."""
        return self.x, self.y, self.denominator


@dataclass
class LinkageModel:
    """The constraint system in (unknowns; tau); ``points`` gives every point as a PointPoly.

    ``equations_of`` says which design element each equation comes from ("bars.A-C", "slides[0]",
    "driver.crank", "sqrt2"), for messages.
    """

    system: PolySystem
    points: dict[str, PointPoly]
    joint_unknowns: dict[str, tuple[int, int]]   # free joint -> indices of (x_J, y_J)
    radicals: dict[str, int]                     # unknown name -> radicand m
    equations_of: list[str] = field(default_factory=list)

    @property
    def context(self):
        return self.system.context


def build_model(linkage: Linkage, chart: str = TAU) -> LinkageModel:
    """The exact polynomial model (docs/formats.md; module docstring) in the chart ``chart``: τ = tan(θ/2), or σ =
    tan((θ - π)/2) (the crank point pivot - r((1 - σ²), 2σ)/(1 + σ²): the τ model of the crank turned by π,
    i.e. with the crank radius -r). DesignError if dof != 1."""
    if chart not in (TAU, SIGMA):
        raise ValueError(f"unknown chart {chart!r}")
    dof = linkage.dof()
    if dof != 1:
        raise DesignError(
            f"2·(free joints) − (constraints not between ground points) = {dof}, expected 1 "
            f"(a mechanism of one degree of freedom)", field="bars")
    drv = linkage.driver
    unknown_joints = [n for n in linkage.free_joints if n != drv.point]
    ground = linkage.ground
    surds = [c for p in ground.values() for c in p]
    surds += [b.length * b.length for b in linkage.bars if not (b.a in ground and b.b in ground)]
    surds += [drv.length]
    surds += [x for e in linkage.attached.values() if e.name not in ground for x in (e.u, e.v)]
    surds += [c for s in linkage.slides if s.point not in ground for c in s.line]
    rads = radicands(surds)
    rad_names = [radical_name(m) for m in rads]
    variables = [f"{c}_{n}" for n in unknown_joints for c in ("x", "y")] + rad_names
    ctx = PolySystem.make_context(variables, [chart])
    gens = ctx.gens()
    tau = gens[-1]
    w = 1 + tau * tau
    root_of = {m: gens[2 * len(unknown_joints) + k] for k, m in enumerate(rads)}

    def lift(v: Surd) -> fmpq_mpoly:
        return lift_surd(v, ctx, root_of)

    def lift_point(P: PointPoly, k: int) -> tuple[fmpq_mpoly, fmpq_mpoly]:
        scale = w ** (k - P.k)
        return P.x * scale, P.y * scale

    points: dict[str, PointPoly] = {}
    for n, (gx, gy) in ground.items():
        points[n] = PointPoly(lift(gx), lift(gy), 0)
    for i, n in enumerate(unknown_joints):
        points[n] = PointPoly(gens[2 * i], gens[2 * i + 1], 0)
    piv = points[drv.pivot]
    r = lift(drv.length) * (1 if chart == TAU else -1)
    crank = PointPoly(piv.x * w + r * (1 - tau * tau), piv.y * w + r * 2 * tau, 1)
    if drv.point in linkage.joints:
        points[drv.point] = crank
    for n, e in linkage.attached.items():
        if n in points:
            continue
        U, V = points[e.on[0]], points[e.on[1]]
        k = max(U.k, V.k)
        x, y = _attach(lift_point(U, k), lift_point(V, k), lift(e.u), lift(e.v))
        points[n] = PointPoly(x, y, k)

    equations, origin = [], []
    for bar in linkage.bars:
        if (bar.a in ground and bar.b in ground) or {bar.a, bar.b} == {drv.pivot, drv.point}:
            continue
        P, Q = points[bar.a], points[bar.b]
        k = max(P.k, Q.k)
        (px, py), (qx, qy) = lift_point(P, k), lift_point(Q, k)
        equations.append((px - qx) ** 2 + (py - qy) ** 2 - lift(bar.length * bar.length) * w ** (2 * k))
        origin.append(f"bars.{bar.key}")
    for i, s in enumerate(linkage.slides):
        if s.point in ground:
            continue
        P = points[s.point]
        a, b, c = (lift(v) for v in s.line)
        equations.append(a * P.x + b * P.y + c * w ** P.k)
        origin.append(f"slides[{i}]")
    if drv.point in linkage.attached:
        E = points[drv.point]
        k = max(E.k, 1)
        (ex, ey), (kx, ky) = lift_point(E, k), lift_point(crank, k)
        equations += [ex - kx, ey - ky]
        origin += ["driver.crank", "driver.crank"]
    for m in rads:
        equations.append(radical_equation(m, root_of[m]))
        origin.append(radical_name(m))
    system = PolySystem.from_polys(equations, variables, [chart])
    if not system.is_square:   # cannot happen when dof = 1; kept as a guard
        raise DesignError(f"{system.neqs} equations in {system.nvars} unknowns (expected a square system)",
                          field="bars")
    unknowns = {n: (2 * i, 2 * i + 1) for i, n in enumerate(unknown_joints)}
    return LinkageModel(system, points, unknowns, dict(zip(rad_names, rads)), origin)


def certificate_design(linkage: Linkage) -> dict:
    """The design data a certificate embeds (``design``; docs/formats.md): every number exact, as polynomial
    text over the model's radical unknowns, so that the independent checker rebuilds ``build_model``'s
    system from it (kinecert.certificates.models). Bars and slides between ground points, which are not
    constraints, are left out."""
    model = linkage.model
    names = list(model.system.variables) + [TAU]
    ctx = model.context
    gens = ctx.gens()
    root_of = {m: gens[names.index(name)] for name, m in model.radicals.items()}

    def text(v: Surd) -> str:
        return poly_text(lift_surd(v, ctx, root_of), names)

    ground, drv = linkage.ground, linkage.driver
    fixed = {n: [text(c) for c in j.fixed] for n, j in linkage.joints.items() if j.is_fixed}
    bars = [[b.a, b.b, text(b.length * b.length)] for b in linkage.bars
            if not (b.a in ground and b.b in ground)]
    return {
        "format": FORMAT, "name": linkage.name, "radicals": dict(model.radicals), "fixed": fixed,
        "free": linkage.free_joints, "bars": bars,
        "attached": [[e.name, e.on[0], e.on[1], text(e.u), text(e.v)] for e in linkage.attached.values()],
        "slides": [[sl.point, *(text(c) for c in sl.line)] for sl in linkage.slides if sl.point not in ground],
        "driver": {"pivot": drv.pivot, "point": drv.point, "length": text(drv.length),
                   "range": [angle_text(drv.range[0]), angle_text(drv.range[1])], "unit": drv.unit},
    }


def tracer_position(linkage: Linkage, point_name: str) -> PointPoly:
    """The point's coordinates as polynomials: (x, y) = (P.x, P.y) / (1 + τ²)^P.k, over the model's
    context (unknowns of ``linkage.model.system``, then ``tau``)."""
    try:
        return linkage.model.points[point_name]
    except KeyError:
        raise DesignError(f"unknown point {point_name!r}", field="tracer") from None


def point_values(model: LinkageModel, x: np.ndarray, tau: float) -> dict[str, tuple[float, float]]:
    """Float positions of every point at unknowns ``x`` and parameter ``tau`` (a hint)."""
    n = len(model.system.names)
    vals = np.concatenate([np.asarray(x, dtype=np.float64), [tau]])
    out = {}
    for name, P in model.points.items():
        prog = FloatProgram([TermList.of(P.x), TermList.of(P.y)], n)
        px, py = prog(vals)
        d = power_float(1 + tau * tau, P.k)
        out[name] = (float(px) / d, float(py) / d)
    return out


def point_arb(P: PointPoly, values) -> tuple[arb, arb]:
    """Ball enclosures of the point's coordinates over balls ``values`` (unknowns, then tau)."""
    from ..arith.polynomial import ArbProgram

    prog = ArbProgram([TermList.of(P.x), TermList.of(P.y)], len(values))
    px, py = prog(values)
    tau = values[-1]
    d = arb(1)
    for _ in range(P.k):
        d *= 1 + tau * tau
    return px / d, py / d


# assembly ---------------------------------------------------------------------------------------
@dataclass
class Assembly:
    """The configuration at the first driver value the branch starts from: one of the certified
    assemblies (verify/linkages/assembly.py), ``x`` the midpoint of its certified enclosure (floats, a
    hint for the branch), chosen as ``chosen_by`` says ("only", "assembly" = the file's index, "near")."""

    model: LinkageModel
    tau0: float
    x: np.ndarray                       # the unknowns (joint coordinates, then square roots)
    positions: dict[str, tuple[float, float]]
    dof: int
    moved: tuple[str, float]            # the joint farthest from its near position, and how far ("", 0.0 if none)
    condition: float                    # 1 / (|J|·|J⁻¹|) in the infinity norm at the assembly (floats, a hint)
    index: int = 0                      # in the order of the enumeration (from 0)
    of: int = 1                         # how many assemblies there are at the first driver value
    chosen_by: str = "only"
    why: str = ""
    enclosure: Any = None               # the certified enclosure (verify.arith.box.Box) of the unknowns
    enumeration: Any = None             # verify.linkages.assembly.Enumeration

    def figure(self) -> dict:
        """The ``assembly`` figure of a claim result: which assembly the verdict is about."""
        return {"index": self.index, "of": self.of, "chosen_by": self.chosen_by}


def _theta_float(value: Angle, unit: str) -> float:
    return float(value) * (math.pi / 180 if unit == "deg" else 1.0)


def assemble(linkage: Linkage) -> Assembly:
    """The assembly the design file means, at the first driver value (computed once per linkage).

    Every assembly is enumerated and certified (verify/linkages/assembly.py: branch-and-prune over the
    free joints, each assembly a Krawczyk root, the rest excluded); the file chooses among several with
    ``assembly = N`` or near positions (``assembly.choose``). DesignError when the bars cannot close, an
    assembly is singular, the search cannot be completed, or the choice is missing or ambiguous.
    """
    if linkage.assembly is not None:
        return linkage.assembly
    from . import assembly as enumeration

    model = linkage.model
    drv = linkage.driver
    found = enumeration.enumerate_assemblies(linkage)
    index, chosen_by, why = enumeration.choose(linkage, found, linkage.assembly_index)
    conf = found.configurations[index]
    tau0 = tan_float(_theta_float(drv.range[0], drv.unit) / 2)
    x = conf.midpoint_floats()
    positions = {n: conf.position_floats(n) for n in conf.positions}
    nears = [(n, math.dist(positions[n], j.near)) for n, j in linkage.joints.items()
             if not j.is_fixed and j.near is not None]
    moved = max(nears, key=lambda item: item[1]) if nears else ("", 0.0)
    from ..solve.hints import float_systems, inverse_float

    jac = float_systems(model.system).jacobian(x, np.array([tau0]))
    inv = inverse_float(jac) if np.all(np.isfinite(jac)) else None

    def norm(m) -> float:   # the infinity norm, summed with fsum (the same bits on every CPU)
        return max((math.fsum(abs(float(v)) for v in row) for row in m), default=0.0)

    cond = 0.0 if inv is None or norm(jac) == 0 else 1.0 / (norm(jac) * norm(inv))
    return Assembly(model, tau0, x, positions, linkage.dof(), moved, cond, index, found.count, chosen_by, why,
                    conf.enclosure, found)


# the driver in tau = tan(theta/2) ----------------------------------------------------------------
def _exact_angle(value) -> Angle:
    """An angle as a Fraction or PiMultiple (fmpq, int and Fraction are rationals)."""
    if isinstance(value, PiMultiple):
        return value
    q = to_fmpq(value)
    return Fraction(int(q.p), int(q.q))


def _theta_ball(value: Angle, unit: str) -> arb:
    """θ in radians, a ball at the current precision (a rational in degrees: value·π/180)."""
    if isinstance(value, PiMultiple):
        return angle_arb(value, unit)
    q = fmpq(value.numerator, value.denominator)
    return arb(q) * (arb.pi() / 180) if unit == "deg" else arb(q)   # as ever: catalog bytes unchanged


def tau_interval(theta_lo, theta_hi, unit: str = "rad", prec: int = 128, inner: bool = False) -> tuple[fmpq, fmpq]:
    """Rational (dyadic) bounds lo < tan(θ_lo/2) and hi > tan(θ_hi/2): an OUTER enclosure of the τ range
    (a superset, for claims "for every θ"); with ``inner`` lo > tan(θ_lo/2) and hi < tan(θ_hi/2), an
    INNER one (a subset, where a witness "at some θ in the range" must lie).

    θ in radians (or degrees with ``unit="deg"``), exact rationals or multiples of π. τ = tan(θ/2) is
    increasing on (-π, π); the range is first shifted by a multiple of 2π (which does not change the
    configuration) so that it lies in (-π, π), checked with Arb. A range containing an odd multiple of π
    (τ = ±∞) raises DesignError: not supported by this parametrisation (``chart_plan`` covers such ranges
    with two charts).
    """
    lo_q, hi_q = (_exact_angle(v) for v in (theta_lo, theta_hi))
    if compare_angles(lo_q, hi_q, unit) >= 0:
        raise DesignError(f"expected an increasing θ range, got [{lo_q}, {hi_q}]", field="driver.range")
    with workprec(prec):
        pi = arb.pi()
        a, b = (_theta_ball(v, unit) for v in (lo_q, hi_q))
        k = round(float(((a + b) / 2 / (2 * pi)).mid()))
        a, b = a - 2 * k * pi, b - 2 * k * pi
        if not (a > -pi and b < pi):
            raise DesignError(f"the range [{lo_q}, {hi_q}] {unit} contains (or touches) θ = π mod 2π, where "
                              f"τ = tan(θ/2) is infinite: not supported", field="driver.range")
        ta, tb = (a / 2).tan(), (b / 2).tan()
        lo = arb_endpoints(ta)[1 if inner else 0]
        hi = arb_endpoints(tb)[0 if inner else 1]
    pad = fmpq(1, 2 ** 60)
    sign = -1 if inner else 1
    lo = _round_dyadic(lo - sign * pad * (1 + abs(lo)), 64, down=not inner)
    hi = _round_dyadic(hi + sign * pad * (1 + abs(hi)), 64, down=inner)
    return lo, hi


def branch(linkage: Linkage, assembly: Assembly, tau_range=None, prec: int = 53,
           seconds: float = 60.0) -> BranchResult:
    """The certified branch (verify.parametric.follow_branch) over an exact rational τ interval.

    Default ``tau_range``: ``tau_interval`` of the driver range (an outer enclosure). The start hint is
    the assembly, continued in float steps to tau_range[0] if that differs from the assembly's τ: the
    branch is the assembled one only when tau_range[0] is (within the outer pad of) the assembly's τ —
    the continuation is a hint, not a proof that it stays on the same branch.
    """
    model = assembly.model
    if tau_range is None:
        tau_range = linkage.driver.tau_range()
    t0, t1 = (to_fmpq(v) for v in tau_range)
    x = np.array(assembly.x, dtype=np.float64)
    target = float(t0)
    steps = max(1, math.ceil(abs(target - assembly.tau0) / 0.01))
    for i in range(1, steps + 1):
        t = assembly.tau0 + (target - assembly.tau0) * i / steps
        nx, ok = newton_float(model.system, x, [t])
        if ok and np.all(np.isfinite(nx)):
            x = nx
    return follow_branch(model.system, TAU, [t0, t1], [float(v) for v in x], prec=prec, seconds=seconds)


# charts: τ = tan(θ/2) and σ = tan((θ - π)/2), and chains of chart segments ------------------------
SINGLE_CHART = Fraction(3, 4)   # a driver range inside [-3π/4, 3π/4] + 2πk keeps the single τ chart
MAX_SEGMENTS = 8                # a range of at most 2π needs at most 4


def chart_parameter(half_turns: int) -> str:
    return TAU if half_turns % 2 == 0 else SIGMA


def single_chart_shift(theta_lo: Angle, theta_hi: Angle, unit: str) -> int | None:
    """k with [θ_lo, θ_hi] - 2πk inside [-3π/4, 3π/4] (decided exactly), else None: then the branch is a chain."""
    (r0, p0), (r1, p1) = angle_parts(theta_lo, unit), angle_parts(theta_hi, unit)
    with workprec(128):
        k = round(float(((parts_arb(r0, p0) + parts_arb(r1, p1)) / 2 / (2 * arb.pi())).mid()))
    if parts_sign(r0, p0 - 2 * k + SINGLE_CHART) >= 0 and parts_sign(r1, p1 - 2 * k - SINGLE_CHART) <= 0:
        return k
    return None


def chart_of(theta: Angle, unit: str) -> int:
    """The m with θ - mπ in [-π/2, π/2): the chart (and turn) in which θ's parameter is in [-1, 1)."""
    r, p = angle_parts(theta, unit)
    if r == 0:
        return math.floor(p + Fraction(1, 2))
    prec = 64
    while True:   # θ/π + 1/2 is irrational (r != 0): its floor is decided at some precision
        with workprec(prec):
            lo, hi = arb_endpoints(parts_arb(r, p) / arb.pi() + arb(fmpq(1, 2)))
            if math.floor(Fraction(int(lo.p), int(lo.q))) == math.floor(Fraction(int(hi.p), int(hi.q))):
                return math.floor(Fraction(int(lo.p), int(lo.q)))
        prec *= 2


def chart_bound(theta: Angle, unit: str, half_turns: int, up: bool, prec: int = 128) -> fmpq | None:
    """A dyadic rational p with p >= tan((θ - mπ)/2) (``up``) or p <= it, padded like ``tau_interval``;
    None unless θ - mπ is in (-π, π) (m = ``half_turns``)."""
    r, p = angle_parts(theta, unit)
    q = p - half_turns
    if not (parts_sign(r, q + 1) > 0 and parts_sign(r, q - 1) < 0):
        return None
    with workprec(prec):
        lo, hi = arb_endpoints((parts_arb(r, q) / 2).tan())
    pad = fmpq(1, 2 ** 60)
    if up:
        return _round_dyadic(hi + pad * (1 + abs(hi)), 64, down=False)
    return _round_dyadic(lo - pad * (1 + abs(lo)), 64, down=True)


def chart_plan(theta_a: Angle, theta_b: Angle, unit: str) -> list[tuple[int, fmpq, fmpq]]:
    """Segments (m, p_lo, p_hi) covering [θ_a, θ_b] (outer at both ends): from the chart of θ_a, cut where
    θ - mπ = π/2 (p = 1, continued at p = -1 in chart m + 1), ending in the chart where θ_b - mπ <= π/2."""
    m = chart_of(theta_a, unit)
    lo = chart_bound(theta_a, unit, m, up=False)
    rb, pb = angle_parts(theta_b, unit)
    plan = []
    while len(plan) < MAX_SEGMENTS:
        if parts_sign(rb, pb - m - Fraction(1, 2)) <= 0:
            plan.append((m, lo, chart_bound(theta_b, unit, m, up=True)))
            return plan
        plan.append((m, lo, fmpq(1)))
        m, lo = m + 1, fmpq(-1)
    raise DesignError(f"the range [{angle_text(theta_a)}, {angle_text(theta_b)}] {unit} needs more than "
                      f"{MAX_SEGMENTS} chart segments", field="driver.range")


def chart_value(theta: Angle, unit: str, half_turns: int) -> float:
    """tan((θ - mπ)/2) in floats (a hint)."""
    from ..solve.hints import tan_float

    r, p = angle_parts(theta, unit)
    return tan_float((float(r) + float(p - half_turns) * math.pi) / 2)


def chart_angle(half_turns: int, p, unit: str, prec: int = 128) -> arb:
    """The ball of θ = mπ + 2 atan(p) in ``unit``."""
    with workprec(prec):
        value = half_turns * arb.pi() + 2 * arb(to_fmpq(p)).atan()
        return value * 180 / arb.pi() if unit == "deg" else value


def start_chart(linkage: Linkage) -> tuple[int, LinkageModel, float]:
    """The chart of the driver's first angle θ0 in which its parameter is moderate: (half-turns m, the chart's
    model, the parameter's float value). The single τ chart (m = 2k) when the driver range keeps it, else
    the chart of θ0 with |p| <= 1. (For the assembly at θ0 and the start of the branch.)"""
    drv = linkage.driver
    k = single_chart_shift(drv.range[0], drv.range[1], drv.unit)
    m = 2 * k if k is not None else chart_of(drv.range[0], drv.unit)
    return m, linkage.chart_model(m), chart_value(drv.range[0], drv.unit, m)


def start_enclosure(linkage: Linkage, prec: int = 128) -> tuple[LinkageModel, tuple[fmpq, fmpq]]:
    """The model of ``start_chart`` and a rational interval holding the driver's first angle's parameter in
    that chart (Arb at ``prec`` bits), for the certified assemblies at θ0 (verify/linkages/assembly.py): the
    chart in which the parameter is moderate, so that θ0 near π is no (false) singularity."""
    drv = linkage.driver
    m, model, _ = start_chart(linkage)
    r, p = angle_parts(drv.range[0], drv.unit)
    with workprec(prec):
        lo, hi = arb_endpoints((parts_arb(r, p - m) / 2).tan())
    return model, (lo, hi)


@dataclass
class Segment:
    """The certified branch in one chart (``half_turns`` m: θ = mπ + 2 atan(p)). ``junction``: a box
    (box, point, preconditioner) certified in this chart at branch.t0 inside this segment's first box and
    the previous segment's last box, when the previous last piece's Krawczyk image at the junction does
    not lie in this first box (certificates/check/branches.py)."""

    half_turns: int
    model: LinkageModel
    branch: BranchResult
    junction: tuple | None = None

    @property
    def parameter(self) -> str:
        return self.model.system.parameters[0]


@dataclass
class Chain:
    """The branch through the assembly over ``plan`` (chart_plan): the segments certified so far (the last
    may be incomplete). ``stop`` (m, lo, hi): where it stopped, in that chart; ``closes``: for a full turn,
    True when the configuration at θ0 + 2π is certified to be the start configuration, False when it is
    certified to be another one, None otherwise."""

    plan: list[tuple[int, fmpq, fmpq]]
    segments: list[Segment]
    unit: str = "rad"
    tau_model: LinkageModel | None = None   # the τ chart's model (the certificates' problem)
    reason: str | None = None
    stop: tuple[int, fmpq, fmpq] | None = None
    closes: bool | None = None
    seconds: float = 0.0

    @property
    def complete(self) -> bool:
        return len(self.segments) == len(self.plan) and bool(self.segments) and self.segments[-1].branch.complete

    @property
    def pieces(self) -> int:
        return sum(len(seg.branch.pieces) for seg in self.segments)

    def reached(self) -> tuple[int, fmpq] | None:
        """The last certified position (segment index, parameter), or None."""
        for i in range(len(self.segments) - 1, -1, -1):
            if self.segments[i].branch.pieces:
                return i, self.segments[i].branch.reached
        return None

    def locate(self, theta: Angle, up: bool) -> tuple[int, fmpq] | None:
        """A position (segment index, p) of the plan whose angle is >= θ (``up``) or <= θ, as close as the
        pads allow: the first planned segment whose range holds the bound of θ's parameter in its chart."""
        for i, (m, lo, hi) in enumerate(self.plan):
            p = chart_bound(theta, self.unit, m, up)
            if p is not None and lo <= p <= hi:
                return i, p
        return None


def _continue_float(system: PolySystem, x: np.ndarray, p_from: float, p_to: float) -> np.ndarray:
    """Float Newton continuation of a root from p_from to p_to in steps of 0.01 (a hint)."""
    steps = max(1, math.ceil(abs(p_to - p_from) / 0.01))
    for i in range(1, steps + 1):
        nx, ok = newton_float(system, x, [p_from + (p_to - p_from) * i / steps])
        if ok and np.all(np.isfinite(nx)):
            x = nx
    return x


def certified_inside(system: PolySystem, outer: Box, t: fmpq, prec: int = 53) -> tuple | None:
    """A box Z inside ``outer`` with K(Z, t) in the interior of Z (Z holds one root of F(., t)), as
    (Z, point, preconditioner); None if the contraction from ``outer`` does not reach one."""
    from ..solve.hints import float_systems, floats_to_fmpq_matrix, midpoint_inverse
    from ..solve.krawczyk import krawczyk_image, widen_within

    xs, ok = newton_float(system, [float(v) for v in outer.midpoint()], [float(t)])
    if not (ok and np.all(np.isfinite(xs))):
        xs = np.array([float(v) for v in outer.midpoint()])
    inv = midpoint_inverse(float_systems(system).jacobian(np.asarray(xs, dtype=float), np.array([float(t)])))
    if inv is None:
        return None
    Y = tuple(tuple(r) for r in floats_to_fmpq_matrix(inv))
    current, tbox = outer, Box((t,), (t,))
    for _ in range(8):
        y = current.dyadic_midpoint()
        image = krawczyk_image(system, current, y, Y, tbox, prec)
        if not all(b.is_finite() for b in image):
            return None
        K = Box.from_arbs(image)
        if current.contains_interior(K):
            return current, tuple(y), Y
        met = K.intersection(current)
        if met is None:
            return None
        nxt = widen_within(met, current, prec)
        if nxt is None or nxt == current:
            return None
        current = nxt
    return None


def _end_image(segment: Segment, prec: int) -> Box:
    from ..solve.krawczyk import krawczyk_image

    last, t = segment.branch.pieces[-1], segment.branch.reached
    return Box.from_arbs(krawczyk_image(segment.model.system, last.box, last.point, last.preconditioner,
                                        Box((t,), (t,)), prec))


def follow_chain(linkage: Linkage, assembly: Assembly, theta_a: Angle, theta_b: Angle, prec: int = 53,
                 seconds: float = 60.0) -> Chain:
    """The certified branch through the assembly (at θ_a) over [θ_a, θ_b] along ``chart_plan``'s segments
    (module docstring, "Charts"). Each segment is verify.parametric.follow_branch in its chart; the next
    one starts where the previous ends, from the float root there (the unknowns are the same in both
    charts), and is joined to it by the Krawczyk image of the previous last piece at the junction, or by
    a box certified inside both boxes (``certified_inside``). The chain stops (``reason``, ``stop``) where a
    segment stops (a dead centre) or a junction cannot be certified. For a full turn, ``closes`` compares
    the configurations at θ_a and θ_a + 2π."""
    unit = linkage.driver.unit
    began = time.monotonic()
    plan = chart_plan(theta_a, theta_b, unit)
    chain = Chain(plan, [], unit, linkage.model)
    m0 = plan[0][0]
    model = linkage.chart_model(m0)
    x = _continue_float(model.system, np.array(assembly.x, dtype=np.float64), chart_value(theta_a, unit, m0),
                        float(plan[0][1]))
    previous: Segment | None = None
    for i, (m, lo, hi) in enumerate(plan):
        model = linkage.chart_model(m)
        if previous is not None:
            end = _end_image(previous, prec)
            nx, ok = newton_float(model.system, [float(v) for v in end.midpoint()], [float(lo)])
            x = nx if ok and np.all(np.isfinite(nx)) else np.array([float(v) for v in end.midpoint()])
        left = max(seconds - (time.monotonic() - began), 1.0)
        br = follow_branch(model.system, chart_parameter(m), [lo, hi], [float(v) for v in x], prec=prec,
                           seconds=left)
        segment = Segment(m, model, br)
        if previous is not None and br.pieces and not br.pieces[0].box.contains(end):
            outer = br.pieces[0].box.intersection(previous.branch.pieces[-1].box)
            segment.junction = None if outer is None else certified_inside(model.system, outer, lo, prec)
            if segment.junction is None:
                chain.reason = (f"the configuration at the chart junction θ = {_theta_text(m, lo, unit)} {unit} "
                                "could not be certified in both charts")
                chain.stop = (m, lo, lo)
                break
        chain.segments.append(segment)
        if not br.complete:
            where = br.singularity
            chain.stop = None if where is None else (m, where[0], where[1])
            chain.reason = br.reason
            if where is not None and (br.reason or "").startswith("no certified piece beyond"):
                chain.reason = (f"no certified piece beyond θ = {_theta_text(m, where[0], unit)} {unit} "
                                "(singular configuration?)")
            break
        previous = segment
    if chain.complete and linkage.driver.full_turn and compare_angles(theta_a, linkage.driver.range[0], unit) == 0:
        chain.closes = _closes(chain, prec)
    chain.seconds = time.monotonic() - began
    return chain


def _theta_text(half_turns: int, p, unit: str) -> str:
    from ..figures import decimal_down

    return decimal_down(arb_endpoints(chart_angle(half_turns, p, unit))[0], 12)


def _closes(chain: Chain, prec: int) -> bool | None:
    """After a full turn: is the configuration at θ_a + 2π (the last segment, two half-turns after the
    first, the same chart) the start configuration? The last piece's Krawczyk image at a parameter value
    both end pieces cover inside the first piece's box: yes (it is that box's only root); the two images
    disjoint: no (two different roots); else a certified box inside both: yes."""
    from ..solve.krawczyk import krawczyk_image

    first, last = chain.segments[0], chain.segments[-1]
    if last.half_turns != first.half_turns + 2 or not first.branch.pieces or not last.branch.pieces:
        return None
    p0, pl = first.branch.pieces[0], last.branch.pieces[-1]
    a, b = max(p0.t_lo, pl.t_lo), min(p0.t_hi, pl.t_hi)
    if a > b:
        return None
    t = a if a == b else dyadic_between(a, b)
    system, tbox = first.model.system, Box((t,), (t,))
    k_last = Box.from_arbs(krawczyk_image(system, pl.box, pl.point, pl.preconditioner, tbox, prec))
    if p0.box.contains(k_last):
        return True
    k_first = Box.from_arbs(krawczyk_image(system, p0.box, p0.point, p0.preconditioner, tbox, prec))
    if k_first.is_disjoint(k_last):
        return False
    outer = p0.box.intersection(pl.box)
    if outer is not None and certified_inside(system, outer, t, prec) is not None:
        return True
    return None


def chain_data(chain: Chain, upto: int | None = None) -> dict:
    """The certificate data of a chain (``data.branch`` of kinds branch-max and tower-norm over a chain;
    certificates/check/branches.py): its segments with pieces, each with its chart's problem (``problem``
    is the system in (unknowns; tau) or (unknowns; sigma)), its branch (kind branch's data) and, when the
    direct junction test does not hold, the junction box."""
    from ..solve.proofs import _box, _matrix, _point, _problem, branch_certificate

    segments = []
    for seg in chain.segments[:upto]:
        if not seg.branch.pieces:
            break
        entry = {"half_turns": seg.half_turns, "problem": _problem(seg.model.system),
                 "branch": branch_certificate(seg.branch, None, "PROVED", {})["data"]}
        if seg.junction is not None:
            box, point, precond = seg.junction
            entry["junction"] = {"box": _box(box), "point": _point(point), "preconditioner": _matrix(precond)}
        segments.append(entry)
    return {"segments": segments}
