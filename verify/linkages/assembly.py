"""Every assembly of a linkage at the first driver value, certified, and the design file's choice.

An *assembly* is an isolated configuration at the first driver value θ0 (``driver.range[0]``): a real
solution of the model's equations (verify/linkages/model.py) at τ0 = tan(θ0/2) (or, where the model has
a second chart, σ0 = tan((θ0 − π)/2) when θ0 is nearer π: the same configurations) that is the only one
in a neighbourhood. ``enumerate_assemblies`` finds all of them and proves there are no others;
``choose`` picks the one the file means. Nothing here uses the ``near`` positions except the choice.

Decomposition. The unknown joints (the free joints other than the crank point) are split into groups
solved in turn: the smallest set S of unknown joints (|S| <= 3, file order) such that exactly 2|S|
of the equations not used yet involve only S and joints solved before (and at least one joint of S);
when none exists, all the remaining joints form one group (the system is square, so that group is
too). A dyad (a joint on two bars to known points) is a group of one; Hart's and Sylvester's
inversors, whose crank point is the midpoint of a bar, need a group of two. Each group's equations
are a square system in its joints' coordinates whose parameters are the joints solved before, the
chart parameter (τ or σ) and the square roots of the data; every configuration of the linkage is a choice of one solution per group.

Certified search. For every choice of the solutions of the earlier groups, a group is solved by
branch-and-prune (verify/solve/branch_and_prune.solve_all) with the parameters in boxes: the earlier
joints in their certified enclosures, τ0 (σ0) in a rational interval of width ~2^-120 (Arb, 128 bits),
each √m in its 128-bit ball. Before the search, the group's equations are recombined (e_i − c e_k,
rational c: the same solutions) to eliminate their terms of degree 2 in the unknowns where possible:
two bars from one joint become a circle and its radical axis, well separated even when the two
circles nearly coincide. solve_all's roots are Krawczyk roots certified for
EVERY parameter value in those boxes (the parametric Krawczyk test), and its complete search proves
there is no other root in the domain for any of them, so the true solutions of the group (at the
true, unknown positions of the earlier joints) are exactly one per listed root. A configuration is
a choice of one root per group; two choices differ in some group, whose root boxes are disjoint,
so they are distinct configurations; each is regular (the Jacobian of the whole model is block
triangular in the groups, each diagonal block certified invertible by Krawczyk; the square-root
equations have derivative 2√m ≠ 0), hence isolated: an assembly.

The domain of a group (derived bound). For a point A, a path A = P0, P1, ..., Pk = M through the bar
graph bounds |M − A| <= Σ |P_{i+1} − P_i| (triangle inequality). Its edges are the bars (their
lengths) and the rigid offsets of attached points (E = U + u(V − U) + v rot90(V − U) gives
|E − U| = |u + iv| L_UV and |E − V| = |(u − 1) + iv| L_UV). Only edges whose constraint holds for
every solution of the group are used: those among points that depend on the joints solved so far
and the group's own joints (their equations belong to this group or an earlier one; ground bars are
checked exactly when the file is read; the crank bar holds identically). From every point A whose
position is already enclosed (ground points, the crank point, the solved joints and points attached
to them) the shortest such path (Dijkstra, rational upper bounds of the lengths) bounds each joint
M of the group to the square A ± d(A, M); the domain is the intersection, widened by 1/16 of its
half-width (so no solution lies on its boundary) and rounded outward. A joint that no such path
reaches is bounded by paths through the whole bar graph (valid for every configuration of the
linkage: roots outside that domain belong to no configuration). A joint that no path reaches at all
(only slides hold it) cannot be bounded: the enumeration is refused.

Coincident joints. Two solved joints are *provably the same point* when they are the same member of
groups with the same equations (their unknowns renamed) whose parameters are provably the same
points, and one root's enclosure lies in the other's Krawczyk box (the unique root there). In
Peaucellier's cell A and B are both the dyad on O and C: where they take the same root, A = B and
the bars A-P and B-P give the same circle. Before solving a group, parameters that are the same
point are identified; two of its equations that then agree up to a rational factor in their terms
with the group's unknowns either differ by a quantity certainly ≠ 0 over the parameter boxes (the
choice has no solution: excluded) or coincide. In the latter case, for a group of one joint whose
remaining equation is a circle of radius certainly > 0, and no later group depends on that joint,
the configurations of that choice form a continuum (the joint moves on the circle): they are not
assemblies, and are reported as a degenerate family. Any other case is refused ("could not
enumerate the assemblies: ...").

Failures (DesignError, bad input, exit 2): an incomplete search ("could not enumerate the
assemblies: ..."; its budgets: 20,000 boxes and 20 s per group, boxes not split below 2^-30 of the
data's scale, 4096 choices, 60 s in all; near a root that cannot be certified, "a singular
configuration ...": a flat triangle or a dead centre at the first driver value); no assembly at all
("bars B-C and D-C cannot reach from B to D: |BD| ≥ ... > ... + ..." when a dyad's triangle
inequality fails in every choice, else "no assembly exists at θ = ...: the certified search excludes
the whole box").

Order. Assemblies are listed lexicographically by the midpoints (exact rationals) of their certified
enclosures of (x, y) of the unknown joints in file order. Distinct assemblies have disjoint
enclosures in some coordinate, so their midpoint vectors differ: the order is strict, and
deterministic (the search is).

Choice (``choose``): one assembly is used. With several, the design file chooses by the top-level
field ``assembly = N`` (an index, from 0, in that order) or by ``near = [x, y]`` positions of some
free joints: the assembly whose positions are nearest (the sum over those joints of the squared
distances, in Arb from the certified enclosures) is chosen when it is certainly nearer than every
other one; a tie (or no choice) is bad input naming the candidates. Given both, they must agree.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Sequence

import numpy as np
from flint import arb, fmpq

from ..arith.arbfun import arb_endpoints, arb_from_interval, float_to_fmpq
from ..arith.box import Box
from ..arith.numbers import Surd
from ..arith.polynomial import ArbProgram, PolySystem, TermList, poly_text
from ..arith.precision import workprec
from ..errors import DesignError
from ..figures import decimal_down, decimal_up
from ..solve.branch_and_prune import Budget, solve_all
from ..solve.hints import float_systems, newton_float
from .model import Linkage, LinkageModel, point_arb

PREC = 128                 # bits of the parameter enclosures (τ0, square roots) and of the position balls
MAX_GROUP = 3              # the largest group searched for before the remainder is solved as one
MAX_CONFIGURATIONS = 4096  # choices explored (each a tuple of group roots) before the enumeration is refused
GROUP_BOXES = 20_000       # solve_all budget per group ...
GROUP_SECONDS = 20.0       # ... and seconds
TOTAL_SECONDS = 60.0       # the whole enumeration (then refused: "could not enumerate the assemblies")
MIN_WIDTH_BITS = 30        # boxes narrower than scale * 2^-30 are not split further (undecided)
CHOSEN_BY = ("only", "assembly", "near")


class _Refused(Exception):
    """The enumeration cannot be completed; the message says why (becomes a DesignError)."""

    def __init__(self, message: str, field: str = "joints"):
        super().__init__(message)
        self.field = field


# the plan: groups of unknown joints -----------------------------------------------------------------
@dataclass(frozen=True)
class Group:
    """Joints solved together from ``equations`` (indices into the model system), given ``params``
    (unknown joints solved earlier, file order) and τ and the square roots."""

    members: tuple[str, ...]
    equations: tuple[int, ...]
    params: tuple[str, ...]


def equation_joints(model: LinkageModel) -> dict[int, frozenset[str]]:
    """Equation index -> the unknown joints it involves (square-root equations left out)."""
    var_joint = {}
    for name, (ix, iy) in model.joint_unknowns.items():
        var_joint[ix] = var_joint[iy] = name
    out = {}
    for i, eq in enumerate(model.system.equations):
        if model.equations_of[i] in model.radicals:
            continue
        degrees = eq.degrees()
        out[i] = frozenset(var_joint[k] for k, d in enumerate(degrees) if d > 0 and k in var_joint)
    return out


def plan_groups(model: LinkageModel) -> tuple[list[Group], list[int]]:
    """The groups in solving order (module docstring), and the equations that involve no unknown joint."""
    eqj = equation_joints(model)
    lone = [i for i, js in eqj.items() if not js]
    unused = [i for i, js in eqj.items() if js]
    order = list(model.joint_unknowns)
    remaining = list(order)
    known: set[str] = set()
    groups: list[Group] = []
    while remaining:
        found = None
        for size in range(1, min(MAX_GROUP, len(remaining)) + 1):
            for combo in itertools.combinations(remaining, size):
                cover = known | set(combo)
                eqs = [i for i in unused if eqj[i] <= cover]
                if len(eqs) == 2 * size and set().union(*(eqj[i] for i in eqs)) >= set(combo):
                    found = (combo, eqs)
                    break
            if found:
                break
        if found is None:
            found = (tuple(remaining), list(unused))
        combo, eqs = found
        involved = set().union(*(eqj[i] for i in eqs)) if eqs else set()
        params = tuple(j for j in order if j in involved and j not in combo)
        groups.append(Group(tuple(combo), tuple(eqs), params))
        known |= set(combo)
        unused = [i for i in unused if i not in eqs]
        remaining = [j for j in remaining if j not in combo]
    return groups, lone


# the bar graph: bounds on distances -------------------------------------------------------------------
def _upper(x: arb) -> fmpq:
    return arb_endpoints(x)[1]


def dependencies(linkage: Linkage) -> dict[str, frozenset[str]]:
    """Point -> the unknown joints its position depends on (ground points and the crank point: none)."""
    deps: dict[str, frozenset[str]] = {n: frozenset() for n in linkage.ground}
    unknown = set(linkage.model.joint_unknowns)
    for n in linkage.joints:
        if n not in deps:
            deps[n] = frozenset({n}) if n in unknown else frozenset()
    for n, e in linkage.attached.items():
        if n not in deps:
            deps[n] = deps[e.on[0]] | deps[e.on[1]]
    return deps


def distance_edges(linkage: Linkage) -> list[tuple[str, str, fmpq, frozenset[str]]]:
    """(P, Q, an upper bound of |P - Q| in every configuration, the unknown joints the edge needs):
    bars, attached points' offsets from both ends of their bar, and (for an attached crank point) the
    crank radius from the pivot."""
    deps = dependencies(linkage)
    edges = []
    with workprec(PREC):
        for bar in linkage.bars:
            edges.append((bar.a, bar.b, _upper(bar.length.to_arb()), deps[bar.a] | deps[bar.b]))
        for e in linkage.attached.values():
            u, v = e.u.to_arb(), e.v.to_arb()
            bar = linkage.bar(*e.on)
            length = bar.length.to_arb()
            need = deps[e.on[0]] | deps[e.on[1]]
            edges.append((e.name, e.on[0], _upper((u * u + v * v).sqrt() * length), need))
            edges.append((e.name, e.on[1], _upper(((u - 1) * (u - 1) + v * v).sqrt() * length), need))
        drv = linkage.driver
        if drv.point in linkage.attached:
            edges.append((drv.pivot, drv.point, _upper(drv.length.to_arb()), deps[drv.point]))
    return edges


def _shortest(edges, source: str, allowed: set[str] | None) -> dict[str, fmpq]:
    """Dijkstra over exact rational lengths from ``source``; only edges whose needs lie in ``allowed``
    (all edges when None)."""
    adjacent: dict[str, list[tuple[str, fmpq]]] = {}
    for p, q, length, need in edges:
        if allowed is None or need <= allowed:
            adjacent.setdefault(p, []).append((q, length))
            adjacent.setdefault(q, []).append((p, length))
    best = {source: fmpq(0)}
    heap = [(Fraction(0), source)]
    done = set()
    while heap:
        _, p = heapq.heappop(heap)
        if p in done:
            continue
        done.add(p)
        for q, length in adjacent.get(p, ()):
            d = best[p] + length
            if q not in best or d < best[q]:
                best[q] = d
                heapq.heappush(heap, (Fraction(int(d.p), int(d.q)), q))
    return best


# one configuration ----------------------------------------------------------------------------------
@dataclass(eq=False)
class _Root:
    """A certified root of one group: its canonical equations and parameters (to tell equal points),
    its Krawczyk box (the unique root there, for every parameter value) and its enclosure."""

    texts: tuple[str, ...]
    params: tuple[tuple["_Root", int], ...]
    box: Box
    enclosure: Box


def _same_point(a: tuple[_Root, int], b: tuple[_Root, int]) -> bool:
    """True only if the two (root, member) are provably the same point (module docstring)."""
    (ra, ka), (rb, kb) = a, b
    if ra is rb:
        return ka == kb
    if ka != kb or ra.texts != rb.texts or len(ra.params) != len(rb.params):
        return False
    if not all(_same_point(p, q) for p, q in zip(ra.params, rb.params)):
        return False
    return ra.box.contains(rb.enclosure) or rb.box.contains(ra.enclosure)


@dataclass(frozen=True)
class Configuration:
    """One certified assembly: the enclosures of the model's unknowns (joints, then square roots) and
    of every point's position (balls at 128 bits, as exact intervals)."""

    enclosure: Box
    positions: dict[str, tuple[tuple[fmpq, fmpq], tuple[fmpq, fmpq]]]

    def key(self, joints: Sequence[str], model: LinkageModel) -> tuple:
        mid = self.enclosure.midpoint()
        return tuple(mid[i] for n in joints for i in model.joint_unknowns[n])

    def midpoint_floats(self) -> np.ndarray:
        return np.array([float(v) for v in self.enclosure.midpoint()], dtype=np.float64)

    def position_floats(self, name: str) -> tuple[float, float]:
        (xl, xh), (yl, yh) = self.positions[name]
        return float((xl + xh) / 2), float((yl + yh) / 2)


@dataclass
class Enumeration:
    """All assemblies at θ0 (sorted, module docstring), the degenerate families met, and the work done."""

    theta0: object          # the driver's first value as written (a rational in ``unit``, or q·π)
    unit: str
    tau: tuple[fmpq, fmpq]  # the chart parameter's interval at θ0 (τ, or σ near θ = π)
    configurations: list[Configuration]
    degenerate: list[str] = field(default_factory=list)
    groups: list[Group] = field(default_factory=list)
    solves: int = 0
    boxes: int = 0

    @property
    def count(self) -> int:
        return len(self.configurations)

    @property
    def theta_text(self) -> str:
        return f"θ = {self.theta0} {self.unit}"


def _scale(linkage: Linkage) -> fmpq:
    """A power of two >= every ground coordinate and bar length (never the near positions: the search,
    hence every figure, must not depend on them)."""
    values = [abs(float(c)) for p in linkage.ground.values() for c in p] + [float(b.length) for b in linkage.bars]
    top = max(values + [1.0])
    mantissa, exponent = math.frexp(top)   # top = mantissa * 2**exponent, 1/2 <= mantissa < 1: exact
    return fmpq(2) ** max(0, exponent - (mantissa == 0.5) + 1)


# parameter enclosures ---------------------------------------------------------------------------------
def _theta_arb(theta, unit: str) -> arb:
    """θ in radians as a ball: a rational in ``unit``, or an exact multiple q·π (an object with ``q``)."""
    q = getattr(theta, "q", None)
    if q is not None:
        q = Fraction(q)
        return arb(fmpq(q.numerator, q.denominator)) * arb.pi()
    q = Fraction(theta)
    value = arb(fmpq(q.numerator, q.denominator))
    return value * arb.pi() / 180 if unit == "deg" else value


def tau_enclosure(theta, unit: str) -> tuple[fmpq, fmpq]:
    """A rational interval holding τ = tan(θ/2) (Arb at 128 bits); DesignError at θ = π mod 2π."""
    with workprec(PREC):
        pi = arb.pi()
        half = _theta_arb(theta, unit) / 2
        k = round(float((half / pi).mid()))
        half = half - k * pi
        if not (half > -pi / 2 and half < pi / 2):
            raise DesignError(f"the first driver value θ = {theta} {unit} is (or is too near) π mod 2π, where "
                              "τ = tan(θ/2) is infinite: not supported", field="driver.range")
        lo, hi = arb_endpoints(half.tan())
    return lo, hi


def _start(linkage: Linkage) -> tuple[LinkageModel, tuple[fmpq, fmpq]]:
    """The model and the parameter's interval at the first driver value: in the chart where the parameter
    is moderate (verify/linkages/model.start_enclosure: σ = tan((θ - π)/2) near θ = π) when the model has
    charts, else τ = tan(θ/2). The unknowns (and so the assemblies) are the same in every chart."""
    from . import model as linkage_model

    start = getattr(linkage_model, "start_enclosure", None)
    if start is not None:
        return start(linkage, PREC)
    drv = linkage.driver
    return linkage.model, tau_enclosure(drv.range[0], drv.unit)


def _radical_enclosure(m: int) -> tuple[fmpq, fmpq]:
    with workprec(PREC):
        return arb_endpoints(arb(m).sqrt())


def _mid_text(intervals) -> str:
    return ", ".join(f"{float((lo + hi) / 2):.6g}" for lo, hi in intervals)


def _decimal_interval(lo: fmpq, hi: fmpq, digits: int) -> str:
    return f"[{decimal_down(lo, digits)}, {decimal_up(hi, digits)}]"


# the enumeration --------------------------------------------------------------------------------------
class _Search:
    def __init__(self, linkage: Linkage):
        self.linkage = linkage
        drv = linkage.driver
        self.theta0, self.unit = drv.range[0], drv.unit
        self.model, self.tau = _start(linkage)
        model = self.model
        self.radicals = {name: _radical_enclosure(m) for name, m in model.radicals.items()}
        self.groups, self.lone = plan_groups(model)
        self.deps = dependencies(linkage)
        self.edges = distance_edges(linkage)
        self.unknown = list(model.joint_unknowns)
        self.min_width = _scale(linkage) / 2 ** MIN_WIDTH_BITS
        self.solves = 0
        self.boxes = 0
        self.cache: dict = {}
        self.leaves: list[dict] = []
        self.degenerate: list[str] = []
        self.dead: list[str | None] = []   # why a choice had no solution (a dyad's diagnosis, or None)
        self.explored = 0
        self.where = f"θ = {self.theta0} {self.unit}"
        self.deadline = time.monotonic() + TOTAL_SECONDS

    # values ----------------------------------------------------------------------------------
    def values(self, state: dict) -> list[arb]:
        """Balls for the model's names (unknowns, then τ) over the state's enclosures (0 where unknown)."""
        out = []
        for name in self.model.system.variables:
            out.append(arb(0))
        for j, (ix, iy) in self.model.joint_unknowns.items():
            if j in state:
                (xl, xh), (yl, yh) = state[j][0]
                out[ix] = arb_from_interval(xl, xh)
                out[iy] = arb_from_interval(yl, yh)
        for name, (lo, hi) in self.radicals.items():
            out[self.model.system.variables.index(name)] = arb_from_interval(lo, hi)
        out.append(arb_from_interval(*self.tau))
        return out

    def position(self, name: str, values: list[arb]) -> tuple[arb, arb]:
        return point_arb(self.model.points[name], values)

    # the search ------------------------------------------------------------------------------
    def run(self) -> Enumeration:
        with workprec(PREC):
            self.check_lone()
        self.explore(0, {})
        configurations = [self.configuration(state) for state in self.leaves]
        order = [n for n in self.linkage.joints if n in self.model.joint_unknowns]
        configurations.sort(key=lambda c: c.key(order, self.model))
        if not configurations:
            self.refuse_empty()
        return Enumeration(self.theta0, self.unit, self.tau, configurations, self.degenerate, self.groups,
                           self.solves, self.boxes)

    def check_lone(self) -> None:
        """Equations in τ alone (a bar between the crank point and a ground point)."""
        if not self.lone:
            return
        values = self.values({})
        for i in self.lone:
            prog = ArbProgram([TermList.of(self.model.system.equations[i])], len(values))
            (ball,) = prog(values)
            origin = self.model.equations_of[i]
            if not ball.contains(0):
                raise _Refused(f"no assembly exists at {self.where}: {origin} cannot hold there "
                               "(it involves the crank point and ground points only)", "bars")
        raise _Refused(f"could not enumerate the assemblies: {self.model.equations_of[self.lone[0]]} involves "
                       "the crank point and ground points only (it locks the driver)")

    def explore(self, gi: int, state: dict) -> None:
        if gi == len(self.groups):
            self.explored += 1
            if self.explored > MAX_CONFIGURATIONS:
                raise _Refused(f"could not enumerate the assemblies: more than {MAX_CONFIGURATIONS} choices")
            self.leaves.append(dict(state))
            return
        group = self.groups[gi]
        outcome = self.solve_group(gi, group, state)
        if isinstance(outcome, str):          # a continuum (degenerate family) or no solution
            return
        root_records, members = outcome
        if not root_records:
            return
        for record in root_records:
            child = dict(state)
            for k, name in enumerate(members):
                lo, hi = record.enclosure.lo, record.enclosure.hi
                child[name] = (((lo[2 * k], hi[2 * k]), (lo[2 * k + 1], hi[2 * k + 1])), (record, k))
            self.explore(gi + 1, child)

    # one group -------------------------------------------------------------------------------
    def solve_group(self, gi: int, group: Group, state: dict):
        rep: dict[str, str] = {}
        for k in group.params:
            rep[k] = next((r for r in dict.fromkeys(rep.values()) if _same_point(state[r][1], state[k][1])), k)
        reps = list(dict.fromkeys(rep[k] for k in group.params))
        system, canon = self.subsystem(group, rep, reps)
        params = Box.from_intervals([iv for r in reps for iv in state[r][0]]
                                    + [self.radicals[n] for n in self.model.radicals] + [self.tau])
        identified = [k for k in group.params if rep[k] != k]
        if identified:
            verdict = self.dependent(gi, group, system, params, rep, state)
            if verdict is not None:
                return verdict
        texts = tuple(sorted(poly_text(eq, canon) for eq in system.equations))
        system = _eliminate_quadratics(system)
        domain = self.domain(group, state)
        key = (texts, tuple(params.intervals()), tuple(domain.intervals()))
        result = self.cache.get(key)
        if result is None:
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise _Refused(f"could not enumerate the assemblies: the time budget of {TOTAL_SECONDS:g} s ran out "
                               f"after {self.solves} searches")
            result = solve_all(system, domain, params, budget=Budget(
                max_boxes=GROUP_BOXES, seconds=min(GROUP_SECONDS, left), min_width=self.min_width))
            self.solves += 1
            self.boxes += result.boxes
            if not result.complete:
                raise _Refused(*self.incomplete(group, system, params, result, state))
            self.cache[key] = result
        roots = sorted(result.distinct_roots, key=lambda r: tuple(r.enclosure.midpoint()))
        origin = tuple(state[r][1] for r in reps)
        records = [_Root(texts, origin, r.box, r.enclosure) for r in roots]
        if not records:
            self.dead.append(self.dyad_reason(group, state))
        return records, group.members

    def subsystem(self, group: Group, rep: dict[str, str], reps: list[str]) -> tuple[PolySystem, list[str]]:
        """The group's equations over (members; representatives of the parameter joints, √m, τ), and
        the canonical names of those variables (for comparing groups)."""
        model = self.model
        variables = [f"{c}_{n}" for n in group.members for c in ("x", "y")]
        chart = model.system.parameters[-1]   # τ, or σ near θ = π
        parameters = [f"{c}_{n}" for n in reps for c in ("x", "y")] + list(model.radicals) + [chart]
        ctx = PolySystem.make_context(variables, parameters)
        gens = ctx.gens()
        images = []
        for name in model.system.variables:
            images.append(ctx.constant(0))
        for j, (ix, iy) in model.joint_unknowns.items():
            if j in group.members:
                k = group.members.index(j)
                images[ix], images[iy] = gens[2 * k], gens[2 * k + 1]
            elif j in rep:
                k = len(variables) + 2 * reps.index(rep[j])
                images[ix], images[iy] = gens[k], gens[k + 1]
        for name in model.radicals:
            images[model.system.variables.index(name)] = gens[len(variables) + parameters.index(name)]
        images.append(gens[-1])
        eqs = [model.system.equations[i].compose(*images, ctx=ctx) for i in group.equations]
        canon = ([f"m{k}{c}" for k in range(len(group.members)) for c in ("x", "y")]
                 + [f"p{k}{c}" for k in range(len(reps)) for c in ("x", "y")] + list(model.radicals) + [chart])
        return PolySystem.from_polys(eqs, variables, parameters), canon

    def domain(self, group: Group, state: dict) -> Box:
        """A box holding every solution of the group (module docstring: paths through the bar graph)."""
        known = set(state)
        allowed = known | set(group.members)
        values = self.values(state)
        sources = {}
        for name in self.linkage.points:
            if self.deps[name] <= known:
                x, y = self.position(name, values)
                sources[name] = (arb_endpoints(x), arb_endpoints(y))
        intervals = []
        for member in group.members:
            box = self.bound(member, sources, allowed) or self.bound(member, sources, None)
            if box is None:
                raise _Refused(f"could not enumerate the assemblies: joint {member} is not connected to a fixed "
                               "joint by bars (only by slides), so its positions cannot be bounded")
            intervals += box
        return Box.from_intervals(intervals).round_out(62)

    def bound(self, member: str, sources: dict, allowed: set[str] | None):
        lo_x = lo_y = hi_x = hi_y = None
        for name, ((xl, xh), (yl, yh)) in sources.items():
            d = _shortest(self.edges, name, allowed).get(member)
            if d is None:
                continue
            cand = (xl - d, xh + d, yl - d, yh + d)
            if lo_x is None:
                lo_x, hi_x, lo_y, hi_y = cand[0], cand[1], cand[2], cand[3]
            else:
                lo_x, hi_x = max(lo_x, cand[0]), min(hi_x, cand[1])
                lo_y, hi_y = max(lo_y, cand[2]), min(hi_y, cand[3])
        if lo_x is None:
            return None
        out = []
        for lo, hi in ((lo_x, hi_x), (lo_y, hi_y)):
            if hi < lo:   # the bounds contradict each other: no solution; keep a valid, tiny box
                lo, hi = (lo + hi) / 2, (lo + hi) / 2
            pad = (hi - lo) / 32 + self.min_width
            out.append((lo - pad, hi + pad))
        return out

    # coincident parameters -------------------------------------------------------------------
    def dependent(self, gi: int, group: Group, system: PolySystem, params: Box, rep: dict, state: dict):
        """With identified parameters: two equations that agree in their terms with the unknowns.
        Returns "excluded" / "continuum" (the choice gives no assembly), None (nothing dependent)."""
        nv = system.nvars
        eqs = system.equations
        pballs = params.to_arbs()
        same = ", ".join(f"{k} = {rep[k]} ≈ ({_mid_text(state[rep[k]][0])})" for k in group.params if rep[k] != k)
        for i, j in itertools.combinations(range(len(eqs)), 2):
            c = _proportional(eqs[i], eqs[j], nv)
            if c is None:
                continue
            d = eqs[i] - eqs[j] * c
            if d.is_zero():
                if len(group.members) != 1 or len(eqs) != 2:
                    break
                (m,) = group.members
                radius2 = _circle_radius2(eqs[i], nv, pballs)
                later = [g for g in self.groups[gi + 1:] if m in g.params]
                if radius2 is None or not radius2 > 0 or later:
                    break
                self.degenerate.append(
                    f"where {same} (the same point), {m} moves on a circle: the equations of "
                    f"{self.model.equations_of[group.equations[i]]} and "
                    f"{self.model.equations_of[group.equations[j]]} coincide")
                return "continuum"
            (ball,) = ArbProgram([TermList.of(d)], len(system.names))([arb(0)] * nv + pballs)
            if not ball.contains(0):
                self.dead.append(f"where {same} (the same point), the equations of "
                                 f"{self.model.equations_of[group.equations[i]]} and "
                                 f"{self.model.equations_of[group.equations[j]]} contradict each other")
                return "excluded"
            break
        else:
            return None
        raise _Refused(f"could not enumerate the assemblies: where {same} (the same point), the equations of "
                       f"joints {', '.join(group.members)} become dependent")

    # messages --------------------------------------------------------------------------------
    def incomplete(self, group: Group, system: PolySystem, params: Box, result, state: dict) -> tuple[str, str]:
        """The message (and field) of an incomplete search: "a singular configuration" when float Newton from
        an undecided box, or the box's midpoint, is a point of tiny residual and numerically singular
        Jacobian (a hint, for the message only: the refusal itself is the incomplete search)."""
        members = ", ".join(group.members)
        pmid = np.array([float(v) for v in params.midpoint()])
        fs = float_systems(system)
        scale = float(_scale(self.linkage))
        for box in result.undecided[:20]:
            mid = np.array([float(v) for v in box.midpoint()])
            x, ok = newton_float(system, mid, pmid)
            near = ok and np.all(np.isfinite(x)) and box.inflate(fmpq(1)).contains_point(
                [float_to_fmpq(float(v)) for v in x])
            # Newton converges only linearly to a double root: the undecided box's midpoint is tried too
            for x in ([x] if near else []) + [mid]:
                with np.errstate(all="ignore"):
                    residual = fs.residual(x, pmid)
                    sv = np.linalg.svd(fs.jacobian(x, pmid), compute_uv=False)
                small = np.all(np.isfinite(residual)) and float(np.max(np.abs(residual))) <= 1e-9 * scale * scale
                if small and sv.size and np.all(np.isfinite(sv)) and (sv[0] == 0 or sv[-1] / sv[0] < 1e-6):
                    break
            else:
                continue
            at = ", ".join(f"{n} ≈ ({x[2 * k]:.6g}, {x[2 * k + 1]:.6g})" for k, n in enumerate(group.members))
            origins = ", ".join(self.model.equations_of[i] for i in group.equations)
            return (f"a singular configuration at {self.where}: {at}, where the constraints "
                    f"{origins} are dependent (a flat triangle, or a dead centre at the first driver "
                    "value); its assembly cannot be certified: start the driver range elsewhere"), "bars"
        where = ""
        if result.undecided:
            mid = result.undecided[0].midpoint()
            where = " near " + ", ".join(f"{n} ≈ ({float(mid[2 * k]):.6g}, {float(mid[2 * k + 1]):.6g})"
                                         for k, n in enumerate(group.members))
        return (f"could not enumerate the assemblies: the certified search for joint(s) {members} at "
                f"{self.where} stopped ({result.reason}){where}"), "joints"

    def dyad_reason(self, group: Group, state: dict) -> str | None:
        """Why a dyad (one joint on two bars to known points) has no solution: a triangle inequality."""
        if len(group.members) != 1 or len(group.equations) != 2:
            return None
        (m,) = group.members
        bars, others = [], []
        for i in group.equations:
            origin = self.model.equations_of[i]
            if not origin.startswith("bars."):
                return None
            bar = next((b for b in self.linkage.bars if b.key == origin[5:]), None)
            if bar is None or m not in (bar.a, bar.b):
                return None
            other = bar.b if bar.a == m else bar.a
            if not self.deps[other] <= set(state):
                return None
            bars.append(bar)
            others.append(other)
        with workprec(PREC):
            values = self.values(state)
            (px, py), (qx, qy) = (self.position(o, values) for o in others)
            dist = ((px - qx) ** 2 + (py - qy) ** 2).sqrt()
            a, b = (bar.length.to_arb() for bar in bars)
            p, q = others
            k1, k2 = bars[0].key, bars[1].key
            la, lb = _number(bars[0].length), _number(bars[1].length)
            if dist > a + b:
                return (f"bars {k1} and {k2} cannot reach from {p} to {q}: |{p}{q}| ≥ "
                        f"{decimal_down(arb_endpoints(dist)[0], 6)} > {la} + {lb} at {self.where}")
            if dist < abs(a - b):
                return (f"bars {k1} and {k2} cannot meet: |{p}{q}| ≤ {decimal_up(arb_endpoints(dist)[1], 6)} "
                        f"< |{la} − {lb}| at {self.where}")
        return None

    def refuse_empty(self) -> None:
        if self.degenerate:
            raise _Refused(f"no assembly at {self.where}: every configuration there is degenerate ("
                           + "; ".join(dict.fromkeys(self.degenerate)) + ")", "bars")
        reasons = [r for r in dict.fromkeys(self.dead) if r is not None]
        if reasons and None not in self.dead:
            raise _Refused("; ".join(reasons[:3]), "bars")
        raise _Refused(f"no assembly exists at {self.where}: the certified search excludes the whole box "
                       f"(joints {', '.join(self.unknown)})", "bars")

    # a leaf -----------------------------------------------------------------------------------
    def configuration(self, state: dict) -> Configuration:
        model = self.model
        lo = [fmpq(0)] * model.system.nvars
        hi = [fmpq(0)] * model.system.nvars
        for j, (ix, iy) in model.joint_unknowns.items():
            (xl, xh), (yl, yh) = state[j][0]
            lo[ix], hi[ix], lo[iy], hi[iy] = xl, xh, yl, yh
        for name, (a, b) in self.radicals.items():
            k = model.system.variables.index(name)
            lo[k], hi[k] = a, b
        with workprec(PREC):
            values = self.values(state)
            positions = {}
            for name in self.linkage.points:
                x, y = self.position(name, values)
                positions[name] = (arb_endpoints(x), arb_endpoints(y))
        return Configuration(Box(tuple(lo), tuple(hi)), positions)


def _eliminate_quadratics(system: PolySystem) -> PolySystem:
    """An equivalent system (same real solutions): Gaussian elimination of the terms of degree 2 in the
    unknowns with rational coefficients, e_i <- e_i - c e_k (k != i, an invertible recombination). Two
    bars from one joint become a circle and a line (the radical axis), which the screens separate far
    better than two nearly equal circles."""
    nv = system.nvars
    eqs = list(system.equations)

    def row(eq):
        terms = {}
        for m, c in eq.terms():
            if sum(m[:nv]) == 2:
                if any(m[nv:]):
                    return None   # a quadratic term with a parameter factor: left alone
                terms[tuple(m)] = c
        return terms

    pivots: list[tuple[tuple, int]] = []
    for i in range(len(eqs)):
        r = row(eqs[i])
        if r is None:
            continue
        for mono, k in pivots:
            if mono in r:
                pivot_row = row(eqs[k])
                eqs[i] = eqs[i] - eqs[k] * (r[mono] / pivot_row[mono])
                r = row(eqs[i])
        if r:
            pivots.append((min(r), i))
    if all(a == b for a, b in zip(eqs, system.equations)):
        return system
    return PolySystem.from_polys(eqs, system.variables, system.parameters)


def _proportional(a, b, nv: int):
    """c with the terms of ``a`` in the first ``nv`` generators equal to c times those of ``b`` (c rational)."""
    ta = {m: c for m, c in a.terms() if any(m[:nv])}
    tb = {m: c for m, c in b.terms() if any(m[:nv])}
    if not ta or ta.keys() != tb.keys():
        return None
    first = next(iter(ta))
    c = ta[first] / tb[first]
    return c if all(ta[m] == c * tb[m] for m in ta) else None


def _circle_radius2(f, nv: int, pballs: list[arb]) -> arb | None:
    """For f = α(x² + y²) + β x + γ y + δ (α rational, β, γ, δ polynomials in the parameters), the
    ball of the squared radius (β² + γ²)/(4α²) − δ/α; None if f is not of that form."""
    if nv != 2:
        return None
    alpha = None
    beta, gamma, delta = arb(0), arb(0), arb(0)
    for m, c in f.terms():
        mx, my, rest = m[0], m[1], m[2:]
        term = arb(c)
        for v, e in enumerate(rest):
            if e:
                term *= pballs[v] ** int(e)
        if (mx, my) in ((2, 0), (0, 2)):
            if any(rest) or (alpha is not None and alpha != c):
                return None
            alpha = c
        elif (mx, my) == (1, 0):
            beta += term
        elif (mx, my) == (0, 1):
            gamma += term
        elif (mx, my) == (0, 0):
            delta += term
        else:
            return None
    if alpha is None:
        return None
    # both x² and y² must be present with the same coefficient
    if not {(m[0], m[1]) for m, _ in f.terms()} >= {(2, 0), (0, 2)}:
        return None
    a = arb(alpha)
    return (beta * beta + gamma * gamma) / (4 * a * a) - delta / a


def _number(value: Surd) -> str:
    """A length for a message: a short decimal when it is one, else its exact text."""
    if value.is_rational():
        q = value.as_rational()
        d = q.denominator
        for p in (2, 5):
            while d % p == 0:
                d //= p
        if d == 1:
            text = decimal_down(fmpq(q.numerator, q.denominator), 12)
            if fmpq(Fraction(text).numerator, Fraction(text).denominator) == fmpq(q.numerator, q.denominator):
                return text
    return str(value)


def enumerate_assemblies(linkage: Linkage) -> Enumeration:
    """Every assembly at the first driver value, certified (module docstring); DesignError otherwise."""
    cached = linkage.__dict__.get("_assemblies")
    if cached is not None:
        return cached
    try:
        result = _Search(linkage).run()
    except _Refused as exc:
        raise DesignError(str(exc), field=exc.field) from None
    linkage.__dict__["_assemblies"] = result
    return result


# the choice -------------------------------------------------------------------------------------------
def describe(linkage: Linkage, conf: Configuration, digits: int = 7) -> str:
    """The positions of the joints that differ between assemblies (the free joints but the crank
    point) as outward-rounded enclosures, for messages."""
    parts = []
    for name in linkage.joints:
        if name not in linkage.model.joint_unknowns:
            continue
        (xl, xh), (yl, yh) = conf.positions[name]
        parts.append(f"{name} ∈ {_decimal_interval(xl, xh, digits)} × {_decimal_interval(yl, yh, digits)}")
    return ", ".join(parts)


def _candidates(linkage: Linkage, enum: Enumeration) -> str:
    return "; ".join(f"{k}: {describe(linkage, c, 6)}" for k, c in enumerate(enum.configurations))


def near_distances(linkage: Linkage, enum: Enumeration) -> list[arb]:
    """Balls of Σ |near_J − J|² over the free joints J with a near position, per assembly."""
    out = []
    with workprec(PREC):
        for conf in enum.configurations:
            total = arb(0)
            for name, joint in linkage.joints.items():
                if joint.is_fixed or joint.near is None:
                    continue
                (xl, xh), (yl, yh) = conf.positions[name]
                nx, ny = (arb(float_to_fmpq(v)) for v in joint.near)
                dx, dy = arb_from_interval(xl, xh) - nx, arb_from_interval(yl, yh) - ny
                total += dx * dx + dy * dy
            out.append(total)
    return out


def choose(linkage: Linkage, enum: Enumeration, index: int | None) -> tuple[int, str, str]:
    """(index, chosen_by, why): the assembly the file means (module docstring); DesignError when the
    choice is missing, out of range or ambiguous (the message names the candidates)."""
    n = enum.count
    has_near = any(not j.is_fixed and j.near is not None for j in linkage.joints.values())
    nearest = None
    if has_near and n > 1:
        dist = near_distances(linkage, enum)
        for k in range(n):
            if all(dist[k] < dist[j] for j in range(n) if j != k):
                nearest = k
                break
        if nearest is None and index is None:
            ties = [k for k in range(n) if not any(dist[j] < dist[k] for j in range(n))]
            raise DesignError(
                f"the near positions do not choose an assembly: they are as close to assembly "
                f"{' as to assembly '.join(str(k) for k in ties)} ({n} assemblies at {enum.theta_text}: "
                f"{_candidates(linkage, enum)}); move them nearer the intended one or set `assembly = N`",
                field="joints")
    if index is not None:
        if not 0 <= index < n:
            raise DesignError(f"assembly = {index}, but there {'is' if n == 1 else 'are'} {n} "
                              f"assembl{'y' if n == 1 else 'ies'} at {enum.theta_text} (indices 0 to {n - 1}: "
                              f"{_candidates(linkage, enum)})", field="assembly")
        if nearest is not None and nearest != index:
            raise DesignError(f"assembly = {index}, but the near positions are nearest to assembly {nearest} "
                              f"({_candidates(linkage, enum)})", field="assembly")
        return index, "assembly", f"assembly = {index} in the design file"
    if n == 1:
        return 0, "only", f"the only assembly at {enum.theta_text}"
    if nearest is not None:
        return nearest, "near", "nearest to the near positions"
    raise DesignError(f"{n} assemblies at {enum.theta_text}: choose one with `assembly = N` (N from 0, in "
                      f"this order) or with near positions ({_candidates(linkage, enum)})", field="assembly")
