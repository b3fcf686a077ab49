"""Planar parallel robots (format ``kinecert.robot/1``) and their forward-kinematics polynomial system.

Model of Bamberger, Shoham & Wolf: leg i joins base point b_i to platform point i, (x, y) + R(θ) p_i,
by a link of nominal length l_i. A 3-PRR at fixed actuation and a 3-RPR at fixed leg lengths are the
same system. With θ written as (c, s) on c² + s² = 1, forward kinematics is the square system

    |(x, y) + R(c, s) p_i - b_i|² - l_i² = 0   (i = 1, 2, 3),    c² + s² - 1 = 0,

exact when every coordinate and every l_i² lies in Q(√m_1, ..., √m_k): each square root √m that
occurs becomes one more unknown r_m with r_m² - m = 0 on a box excluding -√m, so the system keeps
rational coefficients and a count of its roots is a count of poses.

The system is solved at the robot's own size: every coordinate, length and the workspace x, y bounds
are divided by a power of two L near the size (exact), so x, y are pose/L and the search (whose widths
and budgets are absolute) is the same at every unit. c and s always range over the whole circle; a θ
range only selects which roots count, by placing each root's (c, s) enclosure on the arc (mod 2π).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from flint import arb, fmpq, fmpq_mpoly

from kinecert.certificates.canonical import polynomial_text, rational_text

from ..arith.box import Box
from ..arith.numbers import PiMultiple, Surd, parse_angle, parse_number
from ..arith.polynomial import PolySystem
from ..arith.precision import MAX_PREC, workprec
from ..arith.radicals import lift as lift_surd
from ..arith.radicals import radical_equation, radical_interval, radical_name, radicands
from ..designfile import (
    Fields,
    increasing_interval,
    number_pair,
    parse_claims,
)
from ..errors import DesignError

ARCHITECTURES = ("3-PRR", "3-RPR", "3-RRR")
THETA_ALL_BOUND = Fraction(9, 8)  # c, s in [-9/8, 9/8]: every root of c² + s² = 1 is interior


@dataclass(frozen=True)
class Leg:
    base: tuple[Surd, Surd]           # 3-RRR: the elbow E_i = A_i + crank·(cos, sin)(angle)
    length: Surd
    clearance_factor: Surd
    crank: tuple | None = None        # 3-RRR only: (pivot A_i, crank length (rational), angle q (θ = qπ))


def exact_cos_sin_pi(q: Fraction) -> tuple[Surd, Surd]:
    """cos(qπ), sin(qπ) exactly, for q a multiple of 1/12 (in Q(√2, √3, √6)); ValueError otherwise."""
    k = q * 12
    if k.denominator != 1:
        raise ValueError("not a multiple of π/12")
    k = int(k) % 24
    half = Fraction(1, 2)
    r2, r3, r6 = (Surd.sqrt_of(Fraction(m)) for m in (2, 3, 6))
    first = [Surd.rational(1), (r6 + r2) * Surd.rational(Fraction(1, 4)), r3 * Surd.rational(half),
             r2 * Surd.rational(half), Surd.rational(half), (r6 - r2) * Surd.rational(Fraction(1, 4)),
             Surd.rational(0)]                                   # cos(jπ/12), j = 0..6

    def cos_k(j: int) -> Surd:
        j %= 24
        if j > 12:
            j = 24 - j
        return first[j] if j <= 6 else -first[12 - j]

    return cos_k(k), cos_k(k - 6)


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

    def lengths(self) -> list[Surd]:
        """Every platform and base coordinate and every leg length (the numbers that carry a unit)."""
        return ([v for p in self.platform for v in p] + [v for leg in self.legs for v in leg.base]
                + [leg.length for leg in self.legs]
                + [v for leg in self.legs if leg.crank is not None for v in leg.crank[0]])

    def radicands(self) -> list[int]:
        """The square roots √m the model needs: those of the coordinates and lengths, and of the squared
        lengths (√2 + √3 squares to 5 + 2√6)."""
        return radicands(self.lengths() + [leg.length * leg.length for leg in self.legs])

    def size(self) -> float:
        """A length scale of the robot: its largest |coordinate| or length (> 0: lengths are positive)."""
        return max(abs(float(v)) for v in self.lengths())


@dataclass(frozen=True)
class ForwardKinematics:
    """The FK system with its domain; ``radicals`` maps each extra unknown to its radicand m."""

    system: PolySystem
    domain: Box
    radicals: dict[str, int]
    theta: tuple[Fraction, Fraction] | None
    scale: Fraction = Fraction(1)  # the unknowns x, y are pose / scale


def _point(value, where: str) -> tuple[Surd, Surd]:
    return number_pair(value, where)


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
        crank = None
        if arch == "3-RRR":
            base, crank = _elbow(base, f)
        elif f.has("crank"):
            raise DesignError("a crank is only meaningful for a 3-RRR robot", field=f.path("crank"))
        legs.append(Leg(base, length, k, crank))
    ws = Fields(top.raw("workspace"), "workspace", ("x", "y", "theta"))
    x_range = increasing_interval(ws.raw("x"), "workspace.x")
    y_range = increasing_interval(ws.raw("y"), "workspace.y")
    theta_raw = ws.raw("theta", "all")
    if theta_raw == "all":
        theta = None
    else:
        theta = increasing_interval(theta_raw, "workspace.theta")
        if not _shorter_than_two_pi(theta[1] - theta[0]):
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
        else:
            _clearance_fields(claim, points, theta)
    robot = Robot(name, arch, points, tuple(legs), x_range, y_range, theta)
    return name, robot, claims


def _clearance_fields(claim, points, theta) -> None:
    """Checks (and converts in place) the fields of a clearance claim: ``clearance`` a rational >= 0,
    ``rel_width`` a rational in (0, 1), ``poses`` two [x, y, θ] triples (matched to FK solutions when the
    claim is decided); the platform must not be collinear and θ must range over the whole circle."""
    where = f"claims[{claim.index}]"
    f = Fields(claim.fields, where, ("poses", "clearance") if claim.kind == "clearance-merge" else ("poses", "rel_width"))
    poses = f.array("poses", length=2)
    for j, p in enumerate(poses):
        if not isinstance(p, list) or len(p) != 3:
            raise DesignError(f"expected a pose [x, y, theta], got {p!r}", field=f"{where}.poses[{j}]")
        for k, v in enumerate(p):
            parse_number(v, f"{where}.poses[{j}][{k}]")
    if claim.kind == "clearance-merge":
        delta = f.rational("clearance")
        if delta < 0:
            raise DesignError(f"a clearance must be >= 0, got {delta}", field=f"{where}.clearance")
        claim.fields["clearance"] = delta
    else:
        rel = f.rational("rel_width", Fraction(1, 10 ** 6))
        if not 0 < rel < 1:
            raise DesignError(f"rel_width must lie in (0, 1), got {rel}", field=f"{where}.rel_width")
        claim.fields["rel_width"] = rel
    (ax, ay), (bx, by), (cx, cy) = points
    if ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)).is_zero():
        raise DesignError("the platform points are collinear: the clearance model needs a proper triangle",
                          field="platform.points")
    if theta is not None:
        raise DesignError("clearance claims need workspace.theta = \"all\" (the clearance space is paved over "
                          "the whole circle of angles)", field="workspace.theta")


def _elbow(pivot: tuple[Surd, Surd], f: Fields) -> tuple:
    """3-RRR leg: the elbow E = A + r·(cos, sin)(angle) at the fixed crank angle, exact. The angle must be a
    multiple of π/12 (then cos and sin lie in Q(√2, √3, √6)) and r rational; the leg is then the 3-RPR leg
    from E (``base`` is the crank pivot A in the file)."""
    table = Fields(f.raw("crank"), f.path("crank"), ("length", "angle"))
    r = table.rational("length")
    if r <= 0:
        raise DesignError(f"a crank length must be positive, got {r}", field=table.path("length"))
    angle = parse_angle(table.raw("angle"), table.path("angle"))
    q = angle.q if isinstance(angle, PiMultiple) else Fraction(angle)
    if isinstance(angle, PiMultiple) or q == 0:
        try:
            c, s = exact_cos_sin_pi(q)
        except ValueError:
            c = None
    else:
        c = None
    if c is None:
        raise DesignError(f"a crank angle must be a multiple of pi/12 written with pi (e.g. \"pi/6\", "
                          f"\"-3*pi/4\"; then the elbow is exact), got {table.raw('angle')!r}",
                          field=table.path("angle"))
    rr = Surd.rational(r)
    return (pivot[0] + rr * c, pivot[1] + rr * s), (pivot, r, q)


def _shorter_than_two_pi(width: Fraction) -> bool:
    """width < 2π, decided exactly (2π is irrational: Arb decides at a finite precision, refused beyond
    MAX_PREC bits as too close to 2π)."""
    prec = 64
    while prec <= MAX_PREC:
        with workprec(prec):
            gap = arb(fmpq(width.numerator, width.denominator)) - 2 * arb.pi()
            if gap < 0 or gap > 0:
                return bool(gap < 0)
        prec *= 2
    raise DesignError(f"the width of the theta range is within 2^-{MAX_PREC} of 2π: refused",
                      field="workspace.theta")


# the polynomial system -----------------------------------------------------------------------
def normalising_scale(robot: Robot) -> Fraction:
    """L = 2^k just above the robot's size: coordinates and lengths divided by L lie in (-1, 1), the
    largest at least 1/2 (up to Arb's rounding). A 2^j-scaled robot gets 2^j L: the same system."""
    exponent = None
    for v in robot.lengths():
        if v.is_zero():
            continue
        upper = abs(v.to_arb(64)).upper().mid()
        man, exp = upper.man_exp()
        e = int(exp) + int(man).bit_length()  # 2^(e-1) <= upper < 2^e
        exponent = e if exponent is None else max(exponent, e)
    return Fraction(2) ** exponent


FORMULATIONS = ("expanded", "lifted")


def lifted_radicands(robot: Robot) -> list[int]:
    """The square roots the lifted system needs: those of the platform and base coordinates (a 3-RRR's
    base is its elbow) and of the squared lengths."""
    return radicands([v for p in robot.platform for v in p] + [v for leg in robot.legs for v in leg.base]
                     + [leg.length * leg.length for leg in robot.legs])


def leg_vector_bound(length: Surd, inv: Fraction) -> Fraction:
    """u = a multiple of 1/64 with l·inv < u < l·inv + 1/32 + 2^-60 (l > 0 the leg length): |e_i| = l·inv
    at every root, so [-u, u] for each component of e_i holds every root in its interior. Rigorous: the
    upper end of an Arb enclosure of l·inv (64 bits), rounded up to the grid, plus one step."""
    man, exp = (length * Surd.rational(inv)).to_arb(64).upper().mid().man_exp()
    upper = Fraction(int(man)) * Fraction(2) ** int(exp)
    grid = Fraction(1, 64)
    return (-(-upper // grid) + 1) * grid


def forward_kinematics(robot: Robot, scale: Fraction | int = 1, formulation: str = "expanded") -> ForwardKinematics:
    """The exact FK system in unknowns (x, y, c, s, r_m...) of the robot divided by ``scale``.

    Every coordinate and length is divided by L = ``scale`` (exact), so x, y are pose/L; c, s range
    over [-9/8, 9/8] (the whole circle, also for a θ range: see :func:`arc_placement`), x, y over the
    workspace / L, each r_m over radical_interval(m). The radicals are those of the coordinates and
    lengths (an r_m of a length whose square is rational only has its own equation r_m² - m).

    ``formulation`` "expanded" (the default): the three leg equations |e_i|² - l_i² expanded in
    (x, y, c, s, r_m). "lifted": the leg vector e_i = (e{i}x, e{i}y) of every leg whose platform point
    is not (0, 0) becomes two more unknowns (after the radicals), with the linear equations
    e{i}x - (x + c p_ix - s p_iy - b_ix) = 0, e{i}y - (y + s p_ix + c p_iy - b_iy) = 0 and the quadratic
    e{i}x² + e{i}y² - l_i² = 0, each e{i}x, e{i}y over [-u_i, u_i] with u_i > l_i/L
    (:func:`leg_vector_bound`); a leg at platform point (0, 0) keeps its expanded equation (already
    sparse in x, y), and the radicals are only those of the coordinates and of the l_i² (the lifted
    system never uses l_i itself). The linear equations give e_i as a function of (x, y, c, s, r_m), so
    the roots of the two systems are in bijection (the lifted roots project onto the expanded ones);
    projection on the short sparse equations is as tight as a contractor on the factored |e_i|².
    """
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
    scale = Fraction(scale)
    if scale <= 0:
        raise ValueError(f"the scale must be positive, got {scale}")
    inv = Fraction(1) / scale
    lifted = formulation == "lifted"
    rads = lifted_radicands(robot) if lifted else robot.radicands()
    rad_names = [radical_name(m) for m in rads]
    lifted_legs = [lifted and not (px.is_zero() and py.is_zero()) for px, py in robot.platform]
    aux_names = [f"e{i + 1}{axis}" for i, on in enumerate(lifted_legs) if on for axis in ("x", "y")]
    variables = ["x", "y", "c", "s"] + rad_names + aux_names
    ctx = PolySystem.make_context(variables)
    gens = ctx.gens()
    x, y, c, s = gens[:4]
    root_of = {m: gens[4 + k] for k, m in enumerate(rads)}
    aux = iter(gens[4 + len(rads):])

    def lift(v: Surd) -> fmpq_mpoly:
        return lift_surd(v * inv, ctx, root_of)

    equations = []
    for i, ((px, py), leg) in enumerate(zip(robot.platform, robot.legs)):
        bx, by = leg.base
        ex = x + c * lift(px) - s * lift(py) - lift(bx)
        ey = y + s * lift(px) + c * lift(py) - lift(by)
        length_sq = lift_surd(leg.length * leg.length * inv * inv, ctx, root_of)
        if lifted_legs[i]:
            ax, ay = next(aux), next(aux)
            equations += [ax - ex, ay - ey, ax * ax + ay * ay - length_sq]
        else:
            equations.append(ex * ex + ey * ey - length_sq)
    equations = [_reduce_radicals(eq, rads) for eq in equations]
    equations.append(c * c + s * s - 1)
    for m in rads:
        equations.append(radical_equation(m, root_of[m]))
    system = PolySystem.from_polys(equations, variables)
    b = THETA_ALL_BOUND
    intervals = [(robot.x_range[0] * inv, robot.x_range[1] * inv), (robot.y_range[0] * inv, robot.y_range[1] * inv),
                 (-b, b), (-b, b)]
    intervals += [radical_interval(m) for m in rads]
    for leg, on in zip(robot.legs, lifted_legs):
        if not on:
            continue
        u = leg_vector_bound(leg.length, inv)
        intervals += [(-u, u), (-u, u)]
    domain = Box.from_intervals(intervals)
    return ForwardKinematics(system, domain, dict(zip(rad_names, rads)), robot.theta, scale)


def gauss_seidel_order(fk: ForwardKinematics) -> ForwardKinematics:
    """The same system with the equations that are not linear first (in their order), then the linear
    ones (in theirs): two blocks for a Gauss-Seidel projection pass (solve_all(..., blocks=True)), the
    leg circles, expanded legs and c² + s² = 1 contracted first and the leg vectors' linear equations on
    their result in the same pass. The same equations, unknowns and domain: the same roots."""
    return ForwardKinematics(nonlinear_first(fk.system), fk.domain, fk.radicals, fk.theta, fk.scale)


def nonlinear_first(system: PolySystem) -> PolySystem:
    """``system`` with its equations that are not linear first, then the linear ones (each in its order)."""
    equations = list(system.equations)
    return PolySystem.from_polys([eq for eq in equations if eq.total_degree() > 1]
                                 + [eq for eq in equations if eq.total_degree() <= 1], system.variables)


def _reduce_radicals(poly: fmpq_mpoly, rads: list[int]) -> fmpq_mpoly:
    """``poly`` modulo r_m² = m (every r_m of degree <= 1): the same function where r_m = √m, tighter in Arb."""
    if not rads:
        return poly
    reduced: dict[tuple[int, ...], fmpq] = {}
    for exps, coeff in poly.terms():
        exps = [int(e) for e in exps]
        for k, m in enumerate(rads):
            e = exps[4 + k]
            coeff *= fmpq(m) ** (e // 2)
            exps[4 + k] = e % 2
        key = tuple(exps)
        reduced[key] = reduced.get(key, fmpq(0)) + coeff
    return poly.context().from_dict({e: q for e, q in reduced.items() if q != 0})


def arc_placement(theta: tuple[Fraction, Fraction] | None, c: arb, s: arb) -> tuple[int, arb | None]:
    """Where the angle of a point (c, s) on the unit circle, given by enclosures, lies (2π-periodically).

    (1, θ) when it lies certainly on the arc [a, b] mod 2π (all angles when ``theta`` is None), with
    θ an enclosure of its representative in [a, b] (in (-π, π] for all angles; up to θ's radius at the
    ends); (-1, None) when it lies
    certainly off the arc; (0, None) when the enclosures cannot decide. With m = (a+b)/2, h = (b-a)/2
    < π and φ = θ - m in (-π, π], the point is on the arc iff cos φ = c cos m + s sin m >= cos h.
    Rigorous at the current Arb precision.
    """
    if theta is None:
        if c < 0 and not (s > 0 or s < 0):  # near θ = π: atan2's branch cut; rotate by π
            return 1, arb.pi() + arb.atan2(-s, -c)
        return 1, arb.atan2(s, c)
    a, b = (arb(fmpq(t.numerator, t.denominator)) for t in theta)
    mid, half = (a + b) / 2, (b - a) / 2
    cos_phi = c * mid.cos() + s * mid.sin()
    if cos_phi > half.cos():
        sin_phi = s * mid.cos() - c * mid.sin()
        return 1, mid + arb.atan2(sin_phi, cos_phi)  # |φ| < h < π: away from the branch cut
    if cos_phi < half.cos():
        return -1, None
    return 0, None


# the certificate's model data ---------------------------------------------------------------
def _surd_text(value: Surd, rads: list[int]) -> str:
    """Exact polynomial text of a number of Q(√m...) over the radical names (a rational: "p/q")."""
    terms = []
    for m, q in value.terms.items():
        terms.append((tuple(int(m == r) for r in rads), q))
    return polynomial_text(terms, [radical_name(m) for m in rads])


def _leg_design(leg: Leg, text) -> dict:
    entry = {"base": [text(leg.base[0]), text(leg.base[1])], "length_squared": text(leg.length * leg.length)}
    if leg.crank is not None:   # 3-RRR: base is the elbow; the checker rebuilds it from the crank
        pivot, r, q = leg.crank
        entry["crank"] = {"pivot": [text(pivot[0]), text(pivot[1])], "length": rational_text(r),
                          "angle_over_pi": rational_text(q)}
    return entry


def certificate_design(robot: Robot, scale: Fraction | int, formulation: str = "expanded") -> dict:
    """The certificate's ``design`` block (format kinecert.robot/1): the robot's exact model data.

    The checker rebuilds the system of :func:`forward_kinematics` (robot, scale, formulation) from it:
    platform and base coordinates and lengths as texts over ``radicals`` (those of that formulation's
    system), the workspace, θ range and scale L, and ``formulation: "lifted"`` for the lifted system (the
    field is absent for the expanded one).
    """
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
    rads = lifted_radicands(robot) if formulation == "lifted" else robot.radicands()
    text = lambda v: _surd_text(v, rads)  # noqa: E731
    theta = "all" if robot.theta is None else [rational_text(t) for t in robot.theta]
    extra = {"formulation": "lifted"} if formulation == "lifted" else {}
    return {**extra,
        "format": "kinecert.robot/1", "name": robot.name, "architecture": robot.architecture,
        "radicals": {radical_name(m): m for m in rads},
        "platform": [[text(px), text(py)] for px, py in robot.platform],
        "legs": [_leg_design(leg, text) for leg in robot.legs],
        "workspace": {"x": [rational_text(v) for v in robot.x_range], "y": [rational_text(v) for v in robot.y_range],
                      "theta": theta},
        "unit": "rad",
        "scale": rational_text(Fraction(scale)),
    }
