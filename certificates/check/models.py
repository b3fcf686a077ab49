"""The checker's own rebuild of a design's polynomial model from a certificate's ``design`` object.

A certificate about a design (a planar linkage, a planar parallel robot) embeds the design's data
exactly. The checker does not take the producer's word that ``problem.equations`` model that design: it
builds the model again here, from the data alone, and ``same_system`` requires the two systems to be
equal equation by equation — each up to a non-zero rational factor, modulo r_m² = m for every radical
unknown r_m (the system itself holds r_m² - m = 0, and the checker separately requires r_m > 0 on
every box it relies on, so r_m = +√m there) — as multisets. Two such systems have the same real
solutions, so what the certificate proves of its system holds for the design.

Models (written independently of verify/, from the formats' specification):

* linkage (``kinecert.linkage/1``): unknowns x_J, y_J for every free joint other than the crank
  point; the crank point K(τ) = pivot + r ((1 - τ²), 2τ)/(1 + τ²) (τ = tan(θ/2)); in the chart σ = tan((θ - π)/2)
  = -cot(θ/2) (``chart="sigma"``, the crank rotated by π) K(σ) = pivot + r ((σ² - 1), -2σ)/(1 + σ²); points carried as
  (X, Y, k) meaning (X, Y)/(1 + τ²)^k (or (1 + σ²)^k); attached E = U + u (V - U) + v rot90(V - U); one equation
  |P - Q|² (1 + τ²)^(2k) - L² (1 + τ²)^(2k) per bar (given by its squared length L²) not between two
  ground points and not the crank bar; a x + b y + c (1 + τ²)^k per slide; E - K (two equations) for an attached crank point.
  Bars between ground points must hold exactly; the crank bar's length must be the driver's.
* robot (``kinecert.robot/1``, Bamberger, Shoham & Wolf eq. (1) at zero clearance): with every length
  divided by the certificate's ``scale`` L, |(x, y) + R(c, s) p_i/L - b_i/L|² - l_i²/L² = 0
  (i = 1, 2, 3), R(c, s) = [[c, -s], [s, c]], and c² + s² - 1 = 0. With ``formulation: "lifted"``
  the leg vector e_i = (x, y) + R(c, s) p_i/L - b_i/L of every leg whose platform point is not (0, 0)
  is two more unknowns e{i}x, e{i}y (after the radicals, legs in order) with the linear equations
  e{i}x - e_ix(x, y, c, s) = 0, e{i}y - e_iy(x, y, c, s) = 0 and e{i}x² + e{i}y² - l_i²/L² = 0 in place
  of leg i's equation (see :func:`robot_model` for why the count of roots is the same).
Numbers in ``design`` are polynomial texts over the radical unknowns listed in ``design.radicals``.
"""

from __future__ import annotations

from collections import Counter
from fractions import Fraction

__all__ = ["ModelError", "Polys", "same_system", "linkage_model", "robot_model", "clearance_model"]


class ModelError(Exception):
    """The design data are malformed or inconsistent (``path`` names the field)."""

    def __init__(self, path: str, message: str):
        super().__init__(f"{path}: {message}")
        self.path, self.message = path, message


class Polys:
    """Exact polynomial arithmetic on {exponent tuple: Fraction} over ``n`` names; ``charge(k, path)``
    counts work (terms multiplied) against the checker's budget."""

    def __init__(self, n: int, charge):
        self.n, self.charge = n, charge

    def const(self, q) -> dict:
        q = Fraction(q)
        return {(0,) * self.n: q} if q else {}

    def var(self, i: int) -> dict:
        e = [0] * self.n
        e[i] = 1
        return {tuple(e): Fraction(1)}

    def add(self, *ps) -> dict:
        out: dict = {}
        for p in ps:
            for e, c in p.items():
                out[e] = out.get(e, Fraction(0)) + c
        return {e: c for e, c in out.items() if c}

    def sub(self, a: dict, b: dict) -> dict:
        return self.add(a, self.scale(b, -1))

    def scale(self, p: dict, q) -> dict:
        q = Fraction(q)
        return {e: c * q for e, c in p.items()} if q else {}

    def mul(self, a: dict, b: dict, path: str = "design") -> dict:
        self.charge(len(a) * len(b), path)
        out: dict = {}
        for ea, ca in a.items():
            for eb, cb in b.items():
                e = tuple(x + y for x, y in zip(ea, eb))
                out[e] = out.get(e, Fraction(0)) + ca * cb
        return {e: c for e, c in out.items() if c}

    def power(self, p: dict, k: int) -> dict:
        out = self.const(1)
        for _ in range(k):
            out = self.mul(out, p)
        return out

    def reduce(self, p: dict, radicals: dict) -> dict:
        """Normal form modulo r_i² - m_i (``radicals``: name index -> m)."""
        out: dict = {}
        for e, c in p.items():
            e = list(e)
            for i, m in radicals.items():
                if e[i] >= 2:
                    c = c * Fraction(m) ** (e[i] // 2)
                    e[i] %= 2
            key = tuple(e)
            out[key] = out.get(key, Fraction(0)) + c
        return {e: c for e, c in out.items() if c}


def _normalised(p: dict) -> tuple:
    """The polynomial divided by its leading coefficient, as a hashable sorted tuple."""
    if not p:
        return ()
    lead = p[max(p)]
    return tuple(sorted((e, c / lead) for e, c in p.items()))


def same_system(polys: Polys, certificate: list, rebuilt: list, radicals: dict) -> str | None:
    """None if the two lists of equations agree (see the module docstring); else a message."""
    if len(certificate) != len(rebuilt):
        return (f"problem.equations has {len(certificate)} equation(s), the design's model has "
                f"{len(rebuilt)}")
    ours = Counter(_normalised(polys.reduce(p, radicals)) for p in rebuilt)
    theirs = Counter(_normalised(polys.reduce(p, radicals)) for p in certificate)
    if ours != theirs:
        missing = sum((ours - theirs).values())
        return (f"problem.equations is not the design's model: {missing} equation(s) of the model "
                "(rebuilt by the checker from the design data) are not in the certificate's system")
    return None


# ---------------------------------------------------------------- reading the design object

def _obj(value, path: str, required, optional=()) -> dict:
    if not isinstance(value, dict):
        raise ModelError(path, f"expected an object, got {type(value).__name__}")
    missing = [k for k in required if k not in value]
    extra = [k for k in value if k not in required and k not in optional]
    if missing:
        raise ModelError(path, f"missing field(s) {', '.join(missing)}")
    if extra:
        raise ModelError(path, f"unknown field(s) {', '.join(str(k)[:40] for k in extra)}")
    return value


def _list(value, path: str, length: int | None = None) -> list:
    if not isinstance(value, list) or (length is not None and len(value) != length):
        raise ModelError(path, f"expected a list{'' if length is None else f' of {length}'}")
    return value


def _name(value, path: str) -> str:
    if not isinstance(value, str) or not value or len(value) > 64 or not (value[0].isascii() and value[0].isalpha()) \
            or not all(ch.isascii() and (ch.isalnum() or ch == "_") for ch in value):
        raise ModelError(path, f"not a point name: {str(value)[:40]!r}")
    return value


class _Reader:
    """Numbers of a design object: polynomial texts over the radical unknowns only."""

    def __init__(self, design: dict, names: list, variables: list, number, polys: Polys):
        self.names, self.polys, self._number = names, polys, number
        raw = design.get("radicals", {})
        if not isinstance(raw, dict):
            raise ModelError("design.radicals", "expected an object {name: radicand}")
        self.radicals = {}   # name index -> m
        for name, m in raw.items():
            if name not in variables:
                raise ModelError(f"design.radicals.{name[:40]}", "not one of problem.variables")
            if isinstance(m, bool) or not isinstance(m, int) or m < 2:
                raise ModelError(f"design.radicals.{name[:40]}", "a radicand is an integer >= 2")
            self.radicals[names.index(name)] = m

    def number(self, value, path: str) -> dict:
        p = self._number(value, path)
        for e in p:
            if any(k and i not in self.radicals for i, k in enumerate(e)):
                raise ModelError(path, "a design number may use the radical unknowns of design.radicals only")
        return p

    def pair(self, value, path: str) -> tuple:
        a, b = _list(value, path, 2)
        return self.number(a, f"{path}[0]"), self.number(b, f"{path}[1]")

    def radical_equations(self) -> list:
        P = self.polys
        return [P.sub(P.power(P.var(i), 2), P.const(m)) for i, m in self.radicals.items()]


# ---------------------------------------------------------------- linkages

class LinkageModel:
    """The rebuilt linkage: ``equations``, ``points`` {name: (X, Y, k)}, ``radicals`` {index: m},
    ``unknowns`` (free joints other than the crank point), the driver and its range."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


CHARTS = {"tau": 1, "sigma": -1}   # the chart's parameter name -> the sign of the crank radius


def linkage_model(design: dict, names: list, variables: list, parameters: list, number, charge,
                  chart: str = "tau") -> LinkageModel:
    """Rebuild a ``kinecert.linkage/1`` model (see the module docstring) in the chart ``chart`` ("tau", or
    "sigma": the same linkage with its crank angle measured from the opposite direction, θ - π); ModelError
    if malformed."""
    d = _obj(design, "design", ("format", "name", "radicals", "fixed", "free", "bars", "attached", "slides",
                                "driver"))
    if chart not in CHARTS:
        raise ValueError(f"unknown chart {chart!r}")
    if parameters != [chart]:
        raise ModelError("problem.parameters", f"a linkage's system has the one parameter {chart}")
    P = Polys(len(names), charge)
    rd = _Reader(d, names, variables, number, P)
    tau = P.var(names.index(chart))
    w = P.add(P.const(1), P.mul(tau, tau))
    points: dict = {}
    ground: set = set()
    fixed = d["fixed"]
    if not isinstance(fixed, dict):
        raise ModelError("design.fixed", "expected an object {joint: [x, y]}")
    for j, xy in fixed.items():
        _name(j, f"design.fixed.{j[:40]}")
        x, y = rd.pair(xy, f"design.fixed.{j}")
        points[j] = (x, y, 0)
        ground.add(j)
    free = [_name(j, f"design.free[{i}]") for i, j in enumerate(_list(d["free"], "design.free"))]
    if len(set(free)) != len(free) or set(free) & set(points):
        raise ModelError("design.free", "a joint is listed twice")
    drv = _obj(d["driver"], "design.driver", ("pivot", "point", "length", "range", "unit"))
    pivot, point = _name(drv["pivot"], "design.driver.pivot"), _name(drv["point"], "design.driver.point")
    if pivot not in fixed:
        raise ModelError("design.driver.pivot", f"{pivot!r} is not a fixed joint")
    r = rd.number(drv["length"], "design.driver.length")
    radius = P.scale(r, CHARTS[chart])   # σ chart: K = pivot - r((1 - σ²), 2σ)/(1 + σ²)
    unit = drv["unit"]
    if unit not in ("rad", "deg"):
        raise ModelError("design.driver.unit", "expected 'rad' or 'deg'")
    drange = _list(drv["range"], "design.driver.range", 2)
    unknowns = [j for j in free if j != point]
    expected = {f"{c}_{j}" for j in unknowns for c in ("x", "y")} | {names[i] for i in rd.radicals}
    if set(variables) != expected or len(variables) != len(expected):
        raise ModelError("problem.variables", "are not the design's unknowns (x_J, y_J of the free joints "
                                              "other than the crank point, and the radical unknowns)")
    for j in unknowns:
        points[j] = (P.var(names.index(f"x_{j}")), P.var(names.index(f"y_{j}")), 0)
    px, py, _ = points[pivot]
    crank = (P.add(P.mul(px, w), P.mul(radius, P.sub(P.const(1), P.mul(tau, tau)))),
             P.add(P.mul(py, w), P.mul(radius, P.scale(tau, 2))), 1)
    if point in free:
        points[point] = crank
    elif point in fixed:
        raise ModelError("design.driver.point", "the crank point cannot be a fixed joint")

    def lift(pt, k):
        s = P.power(w, k - pt[2])
        return P.mul(pt[0], s), P.mul(pt[1], s)

    for i, entry in enumerate(_list(d["attached"], "design.attached")):
        path = f"design.attached[{i}]"
        e, u_name, v_name, u, v = _list(entry, path, 5)
        e = _name(e, f"{path}[0]")
        if e in points:
            raise ModelError(f"{path}[0]", f"{e!r} is defined twice")
        for k, q in ((1, u_name), (2, v_name)):
            if q not in points:
                raise ModelError(f"{path}[{k}]", f"{str(q)[:40]!r} is not a point defined before")
        U, V = points[u_name], points[v_name]
        k = max(U[2], V[2])
        (ux, uy), (vx, vy) = lift(U, k), lift(V, k)
        u, v = rd.number(u, f"{path}[3]"), rd.number(v, f"{path}[4]")
        dx, dy = P.sub(vx, ux), P.sub(vy, uy)
        points[e] = (P.add(ux, P.mul(u, dx), P.scale(P.mul(v, dy), -1)), P.add(uy, P.mul(u, dy), P.mul(v, dx)), k)
        if u_name in ground and v_name in ground:
            ground.add(e)
    if point not in points:
        raise ModelError("design.driver.point", f"{point!r} is not a point of the design")

    def reduced_zero(p) -> bool:
        return not P.reduce(p, rd.radicals)

    equations, crank_bar = [], False
    seen = set()
    for i, entry in enumerate(_list(d["bars"], "design.bars")):
        path = f"design.bars[{i}]"
        a, b, length = _list(entry, path, 3)
        for k, q in ((0, a), (1, b)):
            if q not in points:
                raise ModelError(f"{path}[{k}]", f"{str(q)[:40]!r} is not a point of the design")
        if a == b or frozenset((a, b)) in seen:
            raise ModelError(path, "a bar joins two different points, once")
        seen.add(frozenset((a, b)))
        L2 = rd.number(length, f"{path}[2]")   # the squared length
        if {a, b} == {pivot, point}:
            crank_bar = True
            if not reduced_zero(P.sub(L2, P.mul(r, r))):
                raise ModelError(path, "the crank bar's length is not design.driver.length")
            continue
        A, B = points[a], points[b]
        k = max(A[2], B[2])
        (ax, ay), (bx, by) = lift(A, k), lift(B, k)
        dx, dy = P.sub(ax, bx), P.sub(ay, by)
        eq = P.sub(P.add(P.mul(dx, dx), P.mul(dy, dy)), P.mul(L2, P.power(w, 2 * k)))
        if a in ground and b in ground:
            if not reduced_zero(eq):
                raise ModelError(path, "a bar between two ground points does not have the length of their distance")
            continue
        equations.append(eq)
    if not crank_bar:
        raise ModelError("design.bars", "the crank bar (design.driver.pivot - design.driver.point) is not listed")
    for i, entry in enumerate(_list(d["slides"], "design.slides")):
        path = f"design.slides[{i}]"
        q, a, b, c = _list(entry, path, 4)
        if q not in points:
            raise ModelError(f"{path}[0]", f"{str(q)[:40]!r} is not a point of the design")
        a, b, c = (rd.number(v, f"{path}[{k}]") for k, v in ((1, a), (2, b), (3, c)))
        if not P.reduce(a, rd.radicals) and not P.reduce(b, rd.radicals):
            raise ModelError(path, "a and b cannot both be 0")
        X, Y, k = points[q]
        eq = P.add(P.mul(a, X), P.mul(b, Y), P.mul(c, P.power(w, k)))
        if q in ground:
            if not reduced_zero(eq):
                raise ModelError(path, "a ground point is not on its slide")
            continue
        equations.append(eq)
    if point not in free:   # an attached crank point: E = K
        E = points[point]
        k = max(E[2], 1)
        (ex, ey), (kx, ky) = lift(E, k), lift(crank, k)
        equations += [P.sub(ex, kx), P.sub(ey, ky)]
    equations += rd.radical_equations()
    return LinkageModel(equations=equations, points=points, radicals=rd.radicals, unknowns=unknowns,
                        pivot=pivot, point=point, range=drange, unit=unit, name=d["name"], polys=P,
                        w=w, chart=chart)


# ---------------------------------------------------------------- robots

class RobotModel:
    """The rebuilt robot: ``equations`` (scaled), ``radicals`` {index: m}, workspace and scale."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def robot_model(design: dict, names: list, variables: list, number, rational, charge) -> RobotModel:
    """Rebuild a ``kinecert.robot/1`` forward-kinematics model (see the module docstring); a design with a
    ``clearance`` is a clearance space (:func:`clearance_model`).

    ``design.formulation`` "lifted" (absent: the expanded model): leg i with platform point p_i != (0, 0)
    gets the unknowns e{i}x, e{i}y (``problem.variables`` = x, y, c, s, the radical unknowns, then these in
    leg order) and the equations e{i}x - e_ix = 0, e{i}y - e_iy = 0, e{i}x² + e{i}y² - l_i²/L² = 0, e_i the
    leg vector (x, y) + R(c, s) p_i/L - b_i/L; a leg at p_i = (0, 0) keeps its expanded equation. Why the
    lifted system has exactly as many roots in its domain as the expanded one in (x, y, c, s, r): (1) the
    two linear equations say e_i = e_i(x, y, c, s, r), so every lifted root projects onto an expanded root
    (substitute e_i into e{i}x² + e{i}y² - l_i²/L²: leg i's expanded equation), and two lifted roots with
    the same projection are equal; (2) conversely an expanded root lifts to the point with e_i = e_i(x, y,
    c, s, r), where |e_i|² = l_i²/L², so each component satisfies e² <= l_i²/L² < u² — the paving checker
    (``aux``, certificates/check/paving.py) requires every e component's domain [lo, hi] to have lo < 0 < hi
    and lo², hi² > l_i²/L² strictly, by exact rational bounds of l_i²/L² — so no root is lost to the
    e-box, and the lifted point lies inside the domain exactly when its projection does. Hence the root
    counts, and the poses they stand for, are equal. ``aux`` maps each e unknown's index to l_i²/L²."""
    if isinstance(design, dict) and "clearance" in design:
        return clearance_model(design, names, variables, number, rational, charge)
    d = _obj(design, "design", ("format", "name", "architecture", "radicals", "platform", "legs", "workspace",
                                "unit", "scale"), ("formulation",))
    if d["architecture"] not in ("3-RPR", "3-PRR", "3-RRR"):
        raise ModelError("design.architecture", "expected '3-RPR', '3-PRR' or '3-RRR'")
    if d["unit"] != "rad":
        raise ModelError("design.unit", "expected 'rad'")
    lifted = d.get("formulation", "expanded")
    if lifted not in ("expanded", "lifted"):
        raise ModelError("design.formulation", "expected 'expanded' or 'lifted'")
    lifted = lifted == "lifted"
    P = Polys(len(names), charge)
    rd = _Reader(d, names, variables, number, P)
    scale = rational(d["scale"], "design.scale")
    if scale <= 0:
        raise ModelError("design.scale", "the scale is a positive rational")
    inv = Fraction(1) / scale
    platform = [rd.pair(p, f"design.platform[{i}]") for i, p in enumerate(_list(d["platform"], "design.platform", 3))]
    on = [lifted and bool(P.reduce(qx, rd.radicals) or P.reduce(qy, rd.radicals)) for qx, qy in platform]
    aux_names = [f"e{i + 1}{axis}" for i in range(3) if on[i] for axis in ("x", "y")]
    nr = len(rd.radicals)
    if variables[:4] != ["x", "y", "c", "s"] or set(variables[4:4 + nr]) != {names[i] for i in rd.radicals} \
            or variables[4 + nr:] != aux_names:
        raise ModelError("problem.variables", "expected x, y, c, s, then the radical unknowns of design.radicals"
                         + (", then the leg vectors e{i}x, e{i}y of the legs whose platform point is not (0, 0)"
                            if lifted else ""))
    x, y, c, s = (P.var(i) for i in range(4))
    legs = _list(d["legs"], "design.legs", 3)
    equations, aux = [], {}
    for i, ((qx, qy), leg) in enumerate(zip(platform, legs)):
        leg = _obj(leg, f"design.legs[{i}]", ("base", "length_squared"), ("crank",))
        bx, by = rd.pair(leg["base"], f"design.legs[{i}].base")
        if ("crank" in leg) != (d["architecture"] == "3-RRR"):
            raise ModelError(f"design.legs[{i}]", "a 3-RRR leg, and only a 3-RRR leg, has a crank (base = elbow)")
        if "crank" in leg:   # 3-RRR at a fixed crank angle: the 3-RPR leg from the elbow
            check_elbow(P, rd.radicals, (bx, by), leg["crank"], f"design.legs[{i}].crank", rd.pair, rational)
        l2 = P.scale(rd.number(leg["length_squared"], f"design.legs[{i}].length_squared"), inv * inv)
        qx, qy, bx, by = (P.scale(v, inv) for v in (qx, qy, bx, by))
        ex = P.sub(P.add(x, P.mul(c, qx), P.scale(P.mul(s, qy), -1)), bx)
        ey = P.sub(P.add(y, P.mul(s, qx), P.mul(c, qy)), by)
        if on[i]:
            jx, jy = names.index(f"e{i + 1}x"), names.index(f"e{i + 1}y")
            ax, ay = P.var(jx), P.var(jy)
            aux[jx] = aux[jy] = l2
            equations += [P.sub(ax, ex), P.sub(ay, ey), P.sub(P.add(P.mul(ax, ax), P.mul(ay, ay)), l2)]
        else:
            equations.append(P.sub(P.add(P.mul(ex, ex), P.mul(ey, ey)), l2))
    equations.append(P.sub(P.add(P.mul(c, c), P.mul(s, s)), P.const(1)))
    equations += rd.radical_equations()
    ws = _obj(d["workspace"], "design.workspace", ("x", "y", "theta"))
    xr = [rational(v, f"design.workspace.x[{k}]") for k, v in enumerate(_list(ws["x"], "design.workspace.x", 2))]
    yr = [rational(v, f"design.workspace.y[{k}]") for k, v in enumerate(_list(ws["y"], "design.workspace.y", 2))]
    if not (xr[0] < xr[1] and yr[0] < yr[1]):
        raise ModelError("design.workspace", "x and y ranges must be increasing")
    theta = ws["theta"]
    if theta != "all":
        theta = [rational(v, f"design.workspace.theta[{k}]")
                 for k, v in enumerate(_list(theta, "design.workspace.theta", 2))]
        if not theta[0] < theta[1]:
            raise ModelError("design.workspace.theta", "the θ range must be increasing")
    return RobotModel(equations=equations, radicals=rd.radicals, polys=P, scale=scale, name=d["name"],
                      x=(xr[0] * inv, xr[1] * inv), y=(yr[0] * inv, yr[1] * inv), theta=theta, aux=aux)


# ---------------------------------------------------------------- robot clearance spaces

class ClearanceModel:
    """The rebuilt clearance space of a robot at a clearance Δ (``clearance_model``): ``equations`` (the
    inequalities g_j <= 0, expanded, scaled), ``sides`` [(leg, "upper" | "lower")], ``legs`` (per leg the
    scaled numbers px, py, bx, by and the bounds outer² = ((l + kΔ)/L)², inner² = ((l - kΔ)/L)² as
    polynomials over the radical parameters), ``radicals`` {index: m} (parameters), workspace, scale, Δ."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


# exact cos, sin of a multiple of π/12 as {radicand: coefficient} (1: rational part)
_COS12 = [{1: Fraction(1)}, {6: Fraction(1, 4), 2: Fraction(1, 4)}, {3: Fraction(1, 2)}, {2: Fraction(1, 2)},
          {1: Fraction(1, 2)}, {6: Fraction(1, 4), 2: Fraction(-1, 4)}, {}]


def _cos12(j: int) -> dict:
    j %= 24
    if j > 12:
        j = 24 - j
    if j <= 6:
        return dict(_COS12[j])
    return {m: -q for m, q in _COS12[12 - j].items()}


def _radical_bounds(m: int, bits: int = 256) -> tuple:
    import math
    k = math.isqrt(m << (2 * bits))
    return Fraction(k, 1 << bits), Fraction(k + 1, 1 << bits)


def check_elbow(P: Polys, radicals: dict, base: tuple, crank, path: str, pair, rational) -> None:
    """A 3-RRR leg's ``base`` must be its elbow pivot + length·(cos, sin)(angle_over_pi·π), exactly (the angle a
    multiple of π/12: cos and sin are in Q(√2, √3, √6), the length rational)."""
    crank = _obj(crank, path, ("pivot", "length", "angle_over_pi"))
    ax, ay = pair(crank["pivot"], f"{path}.pivot")
    r = rational(crank["length"], f"{path}.length")
    q = rational(crank["angle_over_pi"], f"{path}.angle_over_pi")
    if r <= 0 or (q * 12).denominator != 1:
        raise ModelError(path, "a crank length > 0 and an angle that is a multiple of π/12")
    j = int(q * 12)
    for want, pivot, trig, where in ((base[0], ax, _cos12(j), "x"), (base[1], ay, _cos12(j - 6), "y")):
        elbow = pivot
        for m, coeff in trig.items():
            if m == 1:
                term = P.const(coeff * r)
            else:
                idx = next((ix for ix, mm in radicals.items() if mm == m), None)
                if idx is None:
                    raise ModelError(path, f"the elbow needs sqrt({m}) in design.radicals")
                term = P.scale(P.var(idx), coeff * r)
            elbow = P.add(elbow, term)
        if P.reduce(P.sub(elbow, want), radicals):
            raise ModelError(f"{path[:-len('.crank')]}.base", f"the elbow {where} is not pivot + length·(cos, sin)(angle)")


def number_bounds(p: dict, radicals: dict) -> tuple:
    """Rational bounds of a polynomial over radical unknowns (index -> m) at r_m = +sqrt(m)."""
    lo = hi = Fraction(0)
    for exps, coeff in p.items():
        a = b = Fraction(1)
        for i, e in enumerate(exps):
            for _ in range(e):
                r = _radical_bounds(radicals[i])
                ends = [a * r[0], a * r[1], b * r[0], b * r[1]]
                a, b = min(ends), max(ends)
        ends = [coeff * a, coeff * b]
        lo, hi = lo + min(ends), hi + max(ends)
    return lo, hi


def clearance_model(design: dict, names: list, variables: list, number, rational, charge) -> ClearanceModel:
    """Rebuild the clearance-space inequalities of a ``kinecert.robot/1`` design at ``design.clearance``
    (Bamberger, Shoham & Wolf eq. (1) with clearance factors: |d_i - l_i| <= k_i Δ), every length divided by
    ``design.scale`` L: upper d_i² - ((l_i + k_i Δ)/L)² <= 0 and, when l_i - k_i Δ > 0 (decided here), lower
    ((l_i - k_i Δ)/L)² - d_i² <= 0, d_i² = |(x, y) + R(c, s) p_i/L - b_i/L|². Unknowns x, y, c, s; the radicals
    of ``design.radicals`` are the problem's parameters. 3-RRR legs give ``crank`` {pivot, length,
    angle_over_pi} and ``base`` must be the elbow pivot + length·(cos, sin)(angle) exactly (angle a
    multiple of π/12)."""
    d = _obj(design, "design", ("format", "name", "architecture", "radicals", "platform", "legs", "workspace",
                                "unit", "scale", "clearance"))
    if d["architecture"] not in ("3-RPR", "3-PRR", "3-RRR"):
        raise ModelError("design.architecture", "expected '3-RPR', '3-PRR' or '3-RRR'")
    if d["unit"] != "rad":
        raise ModelError("design.unit", "expected 'rad'")
    if variables != ["x", "y", "c", "s"]:
        raise ModelError("problem.variables", "a clearance space has the unknowns x, y, c, s")
    raw = d["radicals"]
    if not isinstance(raw, dict):
        raise ModelError("design.radicals", "expected an object {name: radicand}")
    radicals = {}
    for name, m in raw.items():
        if name not in names[4:]:
            raise ModelError(f"design.radicals.{name[:40]}", "not one of problem.parameters")
        if isinstance(m, bool) or not isinstance(m, int) or m < 2:
            raise ModelError(f"design.radicals.{name[:40]}", "a radicand is an integer >= 2")
        radicals[names.index(name)] = m
    if set(radicals) != set(range(4, len(names))):
        raise ModelError("problem.parameters", "the parameters are exactly the radical unknowns of design.radicals")
    P = Polys(len(names), charge)

    def num(value, path):
        p = number(value, path)
        for e in p:
            if any(k and i not in radicals for i, k in enumerate(e)):
                raise ModelError(path, "a design number may use the radical unknowns of design.radicals only")
        return p

    def pair(value, path):
        a, b = _list(value, path, 2)
        return num(a, f"{path}[0]"), num(b, f"{path}[1]")

    scale = rational(d["scale"], "design.scale")
    delta = rational(d["clearance"], "design.clearance")
    if scale <= 0:
        raise ModelError("design.scale", "the scale is a positive rational")
    if delta < 0:
        raise ModelError("design.clearance", "a clearance is >= 0")
    inv = Fraction(1) / scale
    x, y, c, s = (P.var(i) for i in range(4))
    platform = [pair(p, f"design.platform[{i}]") for i, p in enumerate(_list(d["platform"], "design.platform", 3))]
    equations, sides, legs = [], [], []
    for i, ((qx, qy), leg) in enumerate(zip(platform, _list(d["legs"], "design.legs", 3))):
        path = f"design.legs[{i}]"
        leg = _obj(leg, path, ("base", "length", "clearance_factor"), ("crank",))
        bx, by = pair(leg["base"], f"{path}.base")
        length = num(leg["length"], f"{path}.length")
        k = num(leg["clearance_factor"], f"{path}.clearance_factor")
        if not number_bounds(length, radicals)[0] > 0:
            raise ModelError(f"{path}.length", "a leg length must be certainly positive")
        if number_bounds(k, radicals)[0] < 0:
            raise ModelError(f"{path}.clearance_factor", "a clearance factor must be >= 0")
        if "crank" in leg:
            if d["architecture"] != "3-RRR":
                raise ModelError(f"{path}.crank", "a crank is only meaningful for a 3-RRR robot")
            check_elbow(P, radicals, (bx, by), leg["crank"], f"{path}.crank", pair, rational)
        elif d["architecture"] == "3-RRR":
            raise ModelError(path, "a 3-RRR leg needs its crank")
        dq = P.const(delta)
        outer = P.add(length, P.mul(k, dq))
        inner = P.sub(length, P.mul(k, dq))
        qx_, qy_, bx_, by_ = (P.scale(v, inv) for v in (qx, qy, bx, by))
        ex = P.sub(P.add(x, P.mul(c, qx_), P.scale(P.mul(s, qy_), -1)), bx_)
        ey = P.sub(P.add(y, P.mul(s, qx_), P.mul(c, qy_)), by_)
        h = P.add(P.mul(ex, ex), P.mul(ey, ey))
        outer2 = P.reduce(P.scale(P.mul(outer, outer), inv * inv), radicals)
        inner2 = P.reduce(P.scale(P.mul(inner, inner), inv * inv), radicals)
        equations.append(P.reduce(P.sub(h, outer2), radicals))
        sides.append((i, "upper"))
        lo, hi = number_bounds(P.reduce(inner, radicals), radicals)
        if lo > 0:
            equations.append(P.reduce(P.sub(inner2, h), radicals))
            sides.append((i, "lower"))
        elif hi > 0:
            raise ModelError(f"{path}.length", "cannot decide the sign of l - k·Δ")
        legs.append((qx_, qy_, bx_, by_, outer2, inner2))
    ws = _obj(d["workspace"], "design.workspace", ("x", "y", "theta"))
    xr = [rational(v, f"design.workspace.x[{j}]") for j, v in enumerate(_list(ws["x"], "design.workspace.x", 2))]
    yr = [rational(v, f"design.workspace.y[{j}]") for j, v in enumerate(_list(ws["y"], "design.workspace.y", 2))]
    if not (xr[0] < xr[1] and yr[0] < yr[1]):
        raise ModelError("design.workspace", "x and y ranges must be increasing")
    if ws["theta"] != "all":
        raise ModelError("design.workspace.theta", "a clearance space is paved over all angles ('all')")
    return ClearanceModel(equations=equations, sides=sides, legs=legs, radicals=radicals, polys=P, scale=scale,
                          delta=delta, name=d["name"], x=(xr[0] * inv, xr[1] * inv), y=(yr[0] * inv, yr[1] * inv))
