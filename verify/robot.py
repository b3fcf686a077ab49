"""Planar parallel robots (format ``kinecert.robot/1``) and their forward-kinematics polynomial system.

Model of Bamberger, Shoham & Wolf: leg i joins base point b_i to platform point i, (x, y) + R(θ) p_i,
by a link of nominal length l_i. A 3-PRR at fixed actuation and a 3-RPR at fixed leg lengths are the
same system. With θ written as (c, s) on c² + s² = 1, forward kinematics is the square system

    |(x, y) + R(c, s) p_i - b_i|² - l_i² = 0   (i = 1, 2, 3),    c² + s² - 1 = 0,

exact when every coordinate and every l_i² lies in Q(√m_1, ..., √m_k): each square root √m that
occurs becomes one more unknown r_m with r_m² - m = 0 on a box excluding -√m, so the system keeps
rational coefficients and a count of its roots is a count of poses.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from flint import arb, fmpq, fmpq_mpoly

from .box import Box
from .designfile import (
    Fields,
    increasing_interval,
    number_pair,
    parse_claims,
    register_format,
)
from .errors import DesignError
from .numbers import Surd
from .polynomial import PolySystem
from .radicals import lift as lift_surd
from .radicals import radical_equation, radical_interval, radical_name, radicands

ARCHITECTURES = ("3-PRR", "3-RPR", "3-RRR")
THETA_ALL_BOUND = Fraction(9, 8)  # c, s in [-9/8, 9/8]: every root of c² + s² = 1 is interior


@dataclass(frozen=True)
class Leg:
    base: tuple[Surd, Surd]
    length: Surd
    clearance_factor: Surd


@dataclass(frozen=True)
class Robot:
    """A planar 3-leg parallel robot: platform points p_i, legs (b_i, l_i, k_i) and a workspace."""

    name: str
    architecture: str
    platform: tuple[tuple[Surd, Surd], ...]
    legs: tuple[Leg, ...]
    x_range: tuple[Fraction, Fraction]
    y_range: tuple[Fraction, Fraction]
    theta: tuple[Fraction, Fraction] | None  # None: all angles

    def size(self) -> float:
        """A length scale of the robot (largest coordinate or length), for tolerances."""
        values = [abs(float(v)) for p in self.platform for v in p]
        values += [abs(float(v)) for leg in self.legs for v in leg.base] + [float(l.length) for l in self.legs]
        return max(values + [1.0])


@dataclass(frozen=True)
class ForwardKinematics:
    """The FK system with its domain; ``radicals`` maps each extra unknown to its radicand m."""

    system: PolySystem
    domain: Box
    radicals: dict[str, int]
    theta: tuple[Fraction, Fraction] | None


def _point(value, where: str) -> tuple[Surd, Surd]:
    return number_pair(value, where)


@register_format("kinecert.robot/1")
def parse_robot(doc: dict, path: str):
    top = Fields(doc, "", ("format", "name", "architecture", "platform", "legs", "workspace", "claims"))
    name = top.string("name", "unnamed")
    arch = top.string("architecture", choices=ARCHITECTURES)
    platform = Fields(top.raw("platform"), "platform", ("points",))
    points_raw = platform.array("points", length=3)
    points = tuple(_point(p, f"platform.points[{i}]") for i, p in enumerate(points_raw))
    legs_raw = top.tables("legs")
    if len(legs_raw) != 3:
        raise DesignError(f"expected 3 [[legs]], got {len(legs_raw)}", field="legs")
    legs = []
    for i, table in enumerate(legs_raw):
        f = Fields(table, f"legs[{i}]", ("base", "length", "clearance_factor", "crank"))
        base = _point(f.raw("base"), f.path("base"))
        length = f.number("length")
        if length.sign() <= 0:
            raise DesignError(f"a leg length must be positive, got {length}", field=f.path("length"))
        k = f.number("clearance_factor", 1)
        if k.sign() < 0:
            raise DesignError(f"clearance_factor must be >= 0, got {k}", field=f.path("clearance_factor"))
        if arch == "3-RRR":
            raise DesignError(
                "3-RRR robots (crank elbows at angles) are not modelled by this version; "
                "give the elbow positions as a 3-RPR (base = elbow, length = distal link)",
                field="architecture")
        if f.has("crank"):
            raise DesignError("a crank is only meaningful for a 3-RRR robot", field=f.path("crank"))
        legs.append(Leg(base, length, k))
    ws = Fields(top.raw("workspace"), "workspace", ("x", "y", "theta"))
    x_range = increasing_interval(ws.raw("x"), "workspace.x")
    y_range = increasing_interval(ws.raw("y"), "workspace.y")
    theta_raw = ws.raw("theta", "all")
    if theta_raw == "all":
        theta = None
    else:
        theta = increasing_interval(theta_raw, "workspace.theta")
        if theta[1] - theta[0] >= Fraction(6283185307, 10 ** 9):
            raise DesignError("a theta range must be shorter than 2π (use \"all\")", field="workspace.theta")
    claims = parse_claims(top, {
        "forward-kinematics": ("count",),
        "clearance-merge": ("poses", "clearance"),
        "critical-clearance": ("poses", "rel_width"),
    })
    for claim in claims:
        if claim.kind == "forward-kinematics":
            f = Fields(claim.fields, f"claims[{claim.index}]", ("count",))
            f.integer("count", minimum=0)
    robot = Robot(name, arch, points, tuple(legs), x_range, y_range, theta)
    return name, robot, claims


# the polynomial system -----------------------------------------------------------------------
def forward_kinematics(robot: Robot) -> ForwardKinematics:
    """The exact FK system of the robot in unknowns (x, y, c, s, r_m...) and its search domain."""
    coords = [v for p in robot.platform for v in p] + [v for leg in robot.legs for v in leg.base]
    squares = [leg.length * leg.length for leg in robot.legs]
    rads = radicands(coords + squares)
    rad_names = [radical_name(m) for m in rads]
    variables = ["x", "y", "c", "s"] + rad_names
    ctx = PolySystem.make_context(variables)
    gens = ctx.gens()
    x, y, c, s = gens[:4]
    root_of = {m: gens[4 + k] for k, m in enumerate(rads)}

    def lift(v: Surd) -> fmpq_mpoly:
        return lift_surd(v, ctx, root_of)

    equations = []
    for (px, py), leg in zip(robot.platform, robot.legs):
        bx, by = leg.base
        ex = x + c * lift(px) - s * lift(py) - lift(bx)
        ey = y + s * lift(px) + c * lift(py) - lift(by)
        equations.append(ex * ex + ey * ey - lift(leg.length * leg.length))
    equations.append(c * c + s * s - 1)
    for m in rads:
        equations.append(radical_equation(m, root_of[m]))
    system = PolySystem.from_polys(equations, variables)
    intervals = [robot.x_range, robot.y_range]
    intervals += list(_theta_box(robot.theta))
    for m in rads:
        intervals.append(radical_interval(m))
    domain = Box.from_intervals(intervals)
    return ForwardKinematics(system, domain, dict(zip(rad_names, rads)), robot.theta)


def _theta_box(theta):
    """Rational boxes for c and s: all angles, or an outer box of the arc θ in [a, b] (Arb-rigorous)."""
    if theta is None:
        b = THETA_ALL_BOUND
        return (-b, b), (-b, b)
    a, b = theta
    from .precision import workprec

    with workprec(64):
        lo_t, hi_t = arb(fmpq(a.numerator, a.denominator)), arb(fmpq(b.numerator, b.denominator))
        cos_vals = [lo_t.cos(), hi_t.cos()]
        sin_vals = [lo_t.sin(), hi_t.sin()]
        pi = arb.pi()
        c_lo = min(float(v.lower()) for v in cos_vals)
        c_hi = max(float(v.upper()) for v in cos_vals)
        s_lo = min(float(v.lower()) for v in sin_vals)
        s_hi = max(float(v.upper()) for v in sin_vals)
        # interior extrema of cos at multiples of π, of sin at π/2 + multiples of π (possibly inside)
        for k in range(-4, 5):
            for centre, which in ((k * pi, "c"), (pi / 2 + k * pi, "s")):
                if not (centre < lo_t or centre > hi_t):  # possibly inside [a, b]
                    if which == "c":
                        c_lo, c_hi = min(c_lo, -1.0), max(c_hi, 1.0)
                    else:
                        s_lo, s_hi = min(s_lo, -1.0), max(s_hi, 1.0)
    pad = 2.0 ** -20
    clamp = lambda v: max(min(v, 1.0 + pad), -1.0 - pad)  # noqa: E731
    return ((Fraction(clamp(c_lo - pad)), Fraction(clamp(c_hi + pad))),
            (Fraction(clamp(s_lo - pad)), Fraction(clamp(s_hi + pad))))
