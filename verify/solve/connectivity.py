"""Separation or merging of two points in a semi-algebraic set, by a certified paving.

S = {x in D : g_j(x, p) <= 0 for every j} (the g_j are the equations of a PolySystem, p ranges over
a parameter box P). Every leaf of a subdivision of D is classified by natural interval enclosures
over leaf x P:

* ``out``: some g_j > 0 on it (no point of S);
* ``in``: every g_j <= 0 on it (the whole leaf lies in S);
* ``maybe``: neither (undecided).

(:func:`decide_along_paths` may add a domain's own exclusion of a leaf no single g_j excludes -- for a
clearance space Σ μ_j g_j > 0 with μ >= 0 by a centred form -- written ``("combined", k)``; its checker
re-verifies it.)

Two certificates can come out, and only these (a known pitfall: an outer paving can show
separation, never merging):

* **separation** (outer paving): S lies in the union of the non-``out`` leaves. If no chain of
  touching non-``out`` leaves (closed boxes sharing a point) joins a leaf holding seed a to one
  holding seed b, a connected subset of S holding a lies in the closed union of a's component of
  leaves, disjoint from the others' closed union: a and b are in different components of S. The
  seeds must be certainly in S (every g_j(seed, P) <= 0), which is checked here first.
* **merge** (inner chain): a path of ``in`` leaves, each touching the next, from a leaf holding a
  to one holding b: their union is connected and inside S, so a and b are in one component.

The search refines (bisects at the midpoint of the widest side) only the ``maybe`` leaves of the
component of non-``out`` leaves that holds both seeds: a leaf outside it, and its sub-leaves, can
touch no leaf of that component, so it can help neither certificate. It stops when one certificate
is found, or UNDECIDED when a budget (leaves, seconds, minimum width) runs out.

Decisions: the outward-rounded float engine (verify/arith/interval_np.py) screens every new leaf; each
``out`` / ``in`` decision it suggests is then confirmed with Arb balls at ``prec`` (a leaf whose
confirmation fails stays ``maybe``, which is always sound). The certificate holds only the tree,
the chain, the boxes and the seeds: the checker recomputes every enclosure (at ``prec`` + 64 bits).
Everything is deterministic: fixed cut points, a fixed processing order.
"""

from __future__ import annotations

import heapq
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from flint import arb, fmpq

from ..arith.box import Box
from ..arith.fpmode import in_round_to_nearest
from ..arith.interval_np import FloatIntervalEvaluator, outward_float_bounds
from ..arith.polynomial import PolySystem
from ..arith.precision import check_prec, workprec
from ..errors import InputError

__all__ = ["AngleChart", "ConnectivityBudget", "ConnectivityResult", "decide_connectivity", "decide_along_paths",
           "cos_sin_pi", "SEPARATED", "CONNECTED", "UNDECIDED"]

SEPARATED, CONNECTED, UNDECIDED = "separated", "connected", "undecided"


@dataclass(frozen=True)
class ConnectivityBudget:
    """Limits of one search: leaves alive at once, wall-clock seconds, smallest width worth bisecting."""

    max_leaves: int = 50_000
    seconds: float = 60.0
    min_width: fmpq = fmpq(1, 2 ** 20)

    def __post_init__(self):
        if not (isinstance(self.max_leaves, int) and self.max_leaves > 0):
            raise InputError(f"max_leaves must be a positive integer, got {self.max_leaves!r}", field="max_leaves")
        if not (self.seconds > 0 and np.isfinite(self.seconds)):
            raise InputError(f"seconds must be positive and finite, got {self.seconds!r}", field="seconds")


@dataclass(frozen=True)
class ConnectivityResult:
    """``outcome`` SEPARATED (``tree`` is the preorder paving: ("split", dim, at), ("out", j), ("maybe",)),
    CONNECTED (``chain`` holds the boxes from seed 0 to seed 1) or UNDECIDED (``reason``)."""

    outcome: str
    system: PolySystem
    domain: Box
    parameters: Box | None
    seeds: tuple
    prec: int
    tree: tuple = ()
    chain: tuple = ()
    leaves: int = 0
    rounds: int = 0
    reason: str = ""
    seconds: float = 0.0
    angle: "AngleChart | None" = None   # decide_along_paths: the periodic angle coordinate, if any


@dataclass(eq=False)
class _Node:
    box: Box
    status: str = "maybe"          # "out", "in" or "maybe"
    j: int = -1                    # the inequality proving "out"
    split: tuple | None = None     # (dim, at) once bisected
    children: tuple = field(default=())


class _Classifier:
    """Float screening of many leaves at once, then Arb confirmation of each decision."""

    def __init__(self, system: PolySystem, parameters: Box | None, prec: int):
        self.system, self.prec = system, prec
        self.evaluator = FloatIntervalEvaluator([t.as_pair() for t in system.term_lists], len(system.names))
        self.params = parameters
        self.p_lo, self.p_hi = parameters.to_floats() if parameters is not None else ([], [])

    def _balls(self, box: Box) -> list:
        return box.to_arbs() + (self.params.to_arbs() if self.params is not None else [])

    def classify(self, nodes: list) -> None:
        if not nodes:
            return
        ends = [box_floats(n.box) for n in nodes]
        lo = np.array([e[0] + self.p_lo for e in ends], dtype=np.float64)
        hi = np.array([e[1] + self.p_hi for e in ends], dtype=np.float64)
        out_lo, out_hi = self.evaluator.evaluate(lo, hi)
        with workprec(self.prec):
            for k, node in enumerate(nodes):
                positive = np.nonzero(out_lo[k] > 0)[0]
                if len(positive):
                    values = self.system.evaluate_arb(self._balls(node.box))
                    j = next((int(j) for j in positive if values[int(j)] > 0), None)
                    if j is not None:
                        node.status, node.j = "out", j
                elif np.all(out_hi[k] <= 0):
                    values = self.system.evaluate_arb(self._balls(node.box))
                    if all(v <= 0 for v in values):
                        node.status = "in"

    def point_in_set(self, point: Sequence[fmpq]) -> bool:
        """Every g_j(point, P) <= 0, certainly (Arb)."""
        with workprec(self.prec):
            values = self.system.evaluate_arb([arb(v) for v in point]
                                              + (self.params.to_arbs() if self.params is not None else []))
        return all(v <= 0 for v in values)


def box_floats(box: Box) -> tuple[list, list]:
    pairs = [outward_float_bounds(a, b) for a, b in zip(box.lo, box.hi)]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def _touching_pairs(boxes: list) -> list:
    """Pairs (j, k) of indices of closed boxes that share a point (exact; sort-and-sweep on component 0)."""
    order = sorted(range(len(boxes)), key=lambda k: boxes[k].lo[0])
    active: list = []
    pairs = []
    for k in order:
        box = boxes[k]
        while active and active[0][0] < box.lo[0]:
            heapq.heappop(active)
        for _, j in active:
            other = boxes[j]
            if all(a <= d and c <= b for a, b, c, d in zip(box.lo, box.hi, other.lo, other.hi)):
                pairs.append((j, k))
        heapq.heappush(active, (box.hi[0], k))
    return pairs


def _components(count: int, pairs: list) -> list:
    parent = list(range(count))

    def root(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for j, k in pairs:
        parent[root(j)] = root(k)
    return [root(k) for k in range(count)]


def _preorder(root: _Node) -> tuple:
    out, stack = [], [root]
    while stack:
        node = stack.pop()
        if node.split is not None:
            out.append(("split", node.split[0], node.split[1]))
            stack.extend(reversed(node.children))
        else:
            if node.status == "out":
                out.append(node.j if isinstance(node.j, tuple) else ("out", node.j))
            else:
                out.append(("maybe",))
    return tuple(out)


def _exact_point(point, n: int, where: str) -> tuple:
    if len(point) != n:
        raise InputError(f"a seed of {len(point)} coordinates for {n} variables", field=where)
    return Box.point(point).lo


def _chain(leaves: list, seeds: tuple):
    """Boxes of a shortest path of touching ``in`` leaves from a leaf holding seed 0 to one holding seed 1."""
    inner = [n for n in leaves if n.status == "in"]
    if not inner:
        return None
    boxes = [n.box for n in inner]
    neighbours = [[] for _ in inner]
    for j, k in _touching_pairs(boxes):
        neighbours[j].append(k)
        neighbours[k].append(j)
    start = [k for k, b in enumerate(boxes) if b.contains_point(seeds[0])]
    goal = {k for k, b in enumerate(boxes) if b.contains_point(seeds[1])}
    previous = {k: None for k in start}
    queue = deque(start)
    while queue:
        k = queue.popleft()
        if k in goal:
            path = []
            while k is not None:
                path.append(boxes[k])
                k = previous[k]
            return tuple(reversed(path))
        for m in sorted(neighbours[k]):
            if m not in previous:
                previous[m] = k
                queue.append(m)
    return None


@in_round_to_nearest
def decide_connectivity(system: PolySystem, domain: Box, seeds: Sequence, parameters: Box | None = None, *,
                        prec: int = 53, budget: ConnectivityBudget = ConnectivityBudget()) -> ConnectivityResult:
    """Prove that the two seeds are in different components of S (SEPARATED) or in one (CONNECTED)."""
    check_prec(prec)
    n = system.nvars
    if domain.dim != n:
        raise InputError(f"domain has {domain.dim} components for {n} variables", field="domain")
    if (parameters.dim if parameters is not None else 0) != system.nparams:
        raise InputError(f"parameter box for {system.nparams} parameters expected", field="parameters")
    if len(seeds) != 2:
        raise InputError(f"two seeds expected, got {len(seeds)}", field="seeds")
    seeds = tuple(_exact_point(s, n, f"seeds[{i}]") for i, s in enumerate(seeds))
    began = time.monotonic()
    classifier = _Classifier(system, parameters, prec)

    def result(outcome, **kw):
        return ConnectivityResult(outcome, system, domain, parameters, seeds, prec,
                                  seconds=time.monotonic() - began, **kw)

    for i, s in enumerate(seeds):
        if not domain.contains_point(s) or not classifier.point_in_set(s):
            return result(UNDECIDED, reason=f"seed {i} is not certainly in S")
    root = _Node(domain)
    leaves = [root]
    classifier.classify(leaves)
    rounds = 0
    while True:
        alive = [k for k, node in enumerate(leaves) if node.status != "out"]
        labels = _components(len(alive), _touching_pairs([leaves[k].box for k in alive]))
        holders = [{labels[i] for i, k in enumerate(alive) if leaves[k].box.contains_point(s)} for s in seeds]
        joint = holders[0] & holders[1]
        if not joint:
            return result(SEPARATED, tree=_preorder(root), leaves=len(leaves), rounds=rounds)
        chain = _chain(leaves, seeds)
        if chain is not None:
            return result(CONNECTED, chain=chain, leaves=len(leaves), rounds=rounds)
        todo = [leaves[k] for i, k in enumerate(alive) if labels[i] in joint and leaves[k].status == "maybe"
                and leaves[k].box.width() > budget.min_width]
        if not todo:
            return result(UNDECIDED, leaves=len(leaves), rounds=rounds,
                          reason="every undecided leaf is narrower than the minimum width")
        if len(leaves) + len(todo) > budget.max_leaves:
            return result(UNDECIDED, leaves=len(leaves), rounds=rounds, reason="leaf budget exhausted")
        if time.monotonic() - began > budget.seconds:
            return result(UNDECIDED, leaves=len(leaves), rounds=rounds, reason="time budget exhausted")
        fresh = []
        for node in todo:
            dim = node.box.widest()
            left, right = node.box.split(dim)
            node.split, node.children = (dim, left.hi[dim]), (_Node(left), _Node(right))
            fresh.extend(node.children)
        classifier.classify(fresh)
        split = set(map(id, todo))
        leaves = [node for node in leaves if id(node) not in split] + fresh
        rounds += 1


# ------------------------------------------------------------------------------------------------
# An angle coordinate and refinement along candidate paths (clearance spaces, verify/robots/clearance.py)

@dataclass(frozen=True)
class AngleChart:
    """The unknowns ``cos`` and ``sin`` (indices into the system's variables) are cos θ and sin θ of one angle.

    The paving is then over the *paved coordinates*: the other variables in order, followed by u = θ/π,
    with u in [-1, 1] and u = -1 identified with u = 1 (the circle R/2Z: a box is the same set as its
    translates by 2 in u). A paved box with u in [a, b] is evaluated with c and s replaced by enclosures of
    cos(πu) and sin(πu) over [a, b] (:func:`cos_sin_pi`): the hull of the values at a and b, widened to ±1
    where [a, b] holds an extremum (cos: u an integer; sin: u = ±1/2 + an even integer), decided exactly.
    Two closed paved boxes touch when they share a point of R^(n-2) x R/2Z: their u ranges meet modulo 2."""

    cos: int
    sin: int


def _holds(a: fmpq, b: fmpq, offset: fmpq, even: bool = True) -> bool:
    """Some u = offset + 2k (even) or offset + 2k + 1 (any integer step 1 if not even) lies in [a, b]."""
    step = 2 if even else 1
    lo = (a - offset) / step
    k = -((-lo.p) // lo.q)   # ceil
    return offset + step * k <= b


def cos_sin_pi(a: fmpq, b: fmpq, prec: int) -> tuple[arb, arb]:
    """Arb enclosures of cos(πu) and sin(πu) for every u in [a, b] (rigorous at ``prec``)."""
    with workprec(prec):
        ends = [arb(a), arb(b)]
        cs = [e.cos_pi() for e in ends]
        sn = [e.sin_pi() for e in ends]
        c = cs[0].union(cs[1])
        s = sn[0].union(sn[1])
        if _holds(a, b, fmpq(0)):
            c = c.union(arb(1))
        if _holds(a, b, fmpq(1)):
            c = c.union(arb(-1))
        if _holds(a, b, fmpq(1, 2)):
            s = s.union(arb(1))
        if _holds(a, b, fmpq(-1, 2)):
            s = s.union(arb(-1))
    return c, s


def _touch(p: Box, q: Box, periodic: bool) -> bool:
    """Closed boxes p, q share a point; with ``periodic`` the last coordinate is modulo 2 (both in [-1, 1])."""
    n = p.dim - 1 if periodic else p.dim
    for i in range(n):
        if p.hi[i] < q.lo[i] or q.hi[i] < p.lo[i]:
            return False
    if not periodic:
        return True
    a, b, c, d = p.lo[-1], p.hi[-1], q.lo[-1], q.hi[-1]
    return any(a <= d + 2 * k and c + 2 * k <= b for k in (-1, 0, 1))


class _AngleClassifier(_Classifier):
    """Arb classification of paved boxes (no float screening: cos(πu) enclosures come from Arb)."""

    def __init__(self, system: PolySystem, parameters: Box | None, prec: int, angle: AngleChart | None,
                 evaluate=None, exclude=None):
        super().__init__(system, parameters, prec)
        self.angle = angle
        self.evaluate = evaluate
        self.exclude = exclude

    def values(self, box: Box) -> list:
        if self.evaluate is not None:
            return self.evaluate(box)
        return self.system.evaluate_arb(self.balls(box))

    def balls(self, box: Box) -> list:
        if self.angle is None:
            return self._balls(box)
        values = box.to_arbs()[:-1]
        c, s = cos_sin_pi(box.lo[-1], box.hi[-1], self.prec)
        slots = {self.angle.cos: c, self.angle.sin: s}
        out, rest = [], iter(values)
        for i in range(self.system.nvars):
            out.append(slots[i] if i in slots else next(rest))
        return out + (self.params.to_arbs() if self.params is not None else [])

    def classify(self, nodes: list) -> None:
        with workprec(self.prec):
            for node in nodes:
                values = self.values(node.box)
                j = next((j for j, v in enumerate(values) if v > 0), None)
                if j is not None:
                    node.status, node.j = "out", j
                elif all(v <= 0 for v in values):
                    node.status = "in"
                elif self.exclude is not None:
                    k = self.exclude(node.box)
                    if k is not None:
                        node.status, node.j = "out", ("combined", k)

    def point_in_set(self, point) -> bool:
        box = Box.point(point)
        with workprec(self.prec):
            values = self.values(box)
        return all(v <= 0 for v in values)


def _distance(box: Box, point, periodic: bool) -> fmpq:
    """The ∞-distance from ``point`` to ``box`` (0 inside); the last coordinate modulo 2 when periodic."""
    top = fmpq(0)
    for k in range(box.dim):
        lo, hi, v = box.lo[k], box.hi[k], point[k]
        if periodic and k == box.dim - 1:
            gap = min(max(lo - w, w - hi, fmpq(0)) for w in (v - 2, v, v + 2))
        else:
            gap = max(lo - v, v - hi, fmpq(0))
        top = max(top, gap)
    return top


def _distances(starts: list, neighbours: dict) -> dict:
    """0-1 BFS from ``starts``: for every reachable node (by id), the fewest ``maybe`` nodes on a path from a
    start to it, itself included."""
    dist: dict = {}
    queue = deque()
    for node in starts:
        w = 0 if node.status == "in" else 1
        if dist.get(id(node), 1 << 60) > w:
            dist[id(node)] = w
            (queue.appendleft if w == 0 else queue.append)((w, node))
    while queue:
        w, node = queue.popleft()
        if w > dist[id(node)]:
            continue
        for other in neighbours[id(node)]:
            step = w if other.status == "in" else w + 1
            key = id(other)
            if dist.get(key, 1 << 60) > step:
                dist[key] = step
                (queue.appendleft if step == w else queue.append)((step, other))
    return dist


def _inner_path(starts: list, goals: list, neighbours: dict) -> list:
    """A shortest path of ``in`` nodes from a start to a goal (BFS with parents); [] if there is none."""
    goal_ids = {id(node) for node in goals if node.status == "in"}
    previous = {id(node): None for node in starts if node.status == "in"}
    nodes = {id(node): node for node in starts if node.status == "in"}
    queue = deque(node for node in starts if node.status == "in")
    while queue:
        node = queue.popleft()
        if id(node) in goal_ids:
            path = []
            key = id(node)
            while key is not None:
                path.append(nodes[key])
                key = previous[key]
            return path[::-1]
        for other in neighbours[id(node)]:
            if other.status == "in" and id(other) not in previous:
                previous[id(other)] = id(node)
                nodes[id(other)] = other
                queue.append(other)
    return []


@in_round_to_nearest
def decide_along_paths(system: PolySystem, domain: Box, seeds: Sequence, parameters: Box | None = None, *,
                       angle: AngleChart | None = None, prec: int = 53,
                       budget: ConnectivityBudget = ConnectivityBudget(), first_splits: Sequence = (),
                       progress=None, evaluate=None, slack: int = 0, max_splits: int = 256,
                       exclude=None, focus=None) -> ConnectivityResult:
    """SEPARATED / CONNECTED / UNDECIDED as :func:`decide_connectivity`, refining along candidate paths.

    Same sets, leaves and certificates; the search differs: each round takes a path of touching non-``out``
    leaves from a leaf holding seed 0 to one holding seed 1 through the fewest ``maybe`` leaves (0-1 BFS)
    and bisects only the ``maybe`` leaves on it. No such path: the seeds' leaves are in different components
    of the non-``out`` leaves (SEPARATED, with the whole tree). A path without ``maybe`` leaves is a chain of
    ``in`` leaves (CONNECTED). Work concentrates where the two regions come closest (the neck of a clearance
    space near its critical clearance) instead of refining the whole boundary. With ``angle`` the domain and
    seeds are in paved coordinates (:class:`AngleChart`), the last one u in [-1, 1], periodic.
    ``first_splits``: (dim, at) cuts applied to the root first, in order, each to every leaf it cuts
    strictly (aiming: e.g. planes through a known saddle). Adjacency is kept incrementally (a child's
    neighbours are among its parent's and its sibling). ``progress``: called with (leaves, rounds).
    ``evaluate``: a rigorous enclosure of every g_j over a paved box (a list of Arb balls, at the current
    precision) to use instead of the expanded polynomials -- a domain's tighter form of the same functions
    (its checker must evaluate the same form). Each round bisects the ``maybe`` leaves of the corridor of
    near-cheapest paths (d0 + d1 - 1 <= best + ``slack``, d0/d1 the 0-1 BFS costs from either seed), at most
    ``max_splits`` of them (cheapest first, then widest). ``exclude``: a rigorous test of a leaf no single
    g_j excludes, returning k when some combination k (the domain's, e.g. Σ μ_j g_j > 0 with μ >= 0) is
    > 0 on the whole leaf; the leaf is then ``out`` and written ("combined", k) in the tree. ``focus``:
    (point, w0, kappa) -- a graded refinement toward a known pinch (a saddle): of the corridor only the
    leaves wider than kappa·(their ∞-distance to the point, u periodic) + w0 are bisected, while there are
    any (the regions' tubes away from the pinch stay coarse); then the whole corridor as without it."""
    check_prec(prec)
    n = system.nvars - (1 if angle is not None else 0)
    if domain.dim != n:
        raise InputError(f"domain has {domain.dim} components for {n} paved coordinates", field="domain")
    if (parameters.dim if parameters is not None else 0) != system.nparams:
        raise InputError(f"parameter box for {system.nparams} parameters expected", field="parameters")
    if angle is not None and (domain.lo[-1] != -1 or domain.hi[-1] != 1):
        raise InputError("the angle coordinate u = θ/π must range over [-1, 1]", field="domain")
    if len(seeds) != 2:
        raise InputError(f"two seeds expected, got {len(seeds)}", field="seeds")
    seeds = tuple(_exact_point(s, n, f"seeds[{i}]") for i, s in enumerate(seeds))
    periodic = angle is not None
    began = time.monotonic()
    classifier = _AngleClassifier(system, parameters, prec, angle, evaluate, exclude)

    def result(outcome, **kw):
        return ConnectivityResult(outcome, system, domain, parameters, seeds, prec,
                                  seconds=time.monotonic() - began, angle=angle, **kw)

    for i, s in enumerate(seeds):
        if not domain.contains_point(s) or not classifier.point_in_set(s):
            return result(UNDECIDED, reason=f"seed {i} is not certainly in S")
    root = _Node(domain)
    frontier = [root]
    for dim, at in first_splits:
        at = fmpq(at)
        nxt = []
        for node in frontier:
            if node.box.lo[dim] < at < node.box.hi[dim]:
                left, right = node.box.split(dim, at)
                node.split, node.children = (dim, at), (_Node(left), _Node(right))
                nxt.extend(node.children)
            else:
                nxt.append(node)
        frontier = nxt
    classifier.classify(frontier)
    alive = [node for node in frontier if node.status != "out"]
    neighbours = {id(node): [] for node in alive}
    for j, node in enumerate(alive):
        for other in alive[j + 1:]:
            if _touch(node.box, other.box, periodic):
                neighbours[id(node)].append(other)
                neighbours[id(other)].append(node)
    count, rounds = len(frontier), 0
    holders = [[node for node in alive if node.box.contains_point(s)] for s in seeds]
    while True:
        d0 = _distances(holders[0], neighbours)
        reached = [node for node in holders[1] if id(node) in d0]
        if not reached:
            return result(SEPARATED, tree=_preorder(root), leaves=count, rounds=rounds)
        best = min(d0[id(node)] for node in reached)
        if best == 0:
            path = _inner_path(holders[0], reached, neighbours)
            return result(CONNECTED, chain=tuple(node.box for node in path), leaves=count, rounds=rounds)
        # the corridor of near-cheapest paths: maybe leaves n with d0(n) + d1(n) - 1 <= best + slack
        d1 = _distances(holders[1], neighbours)
        corridor = [node for node in alive if node.status == "maybe" and id(node) in d0 and id(node) in d1
                    and d0[id(node)] + d1[id(node)] - 1 <= best + slack]
        corridor.sort(key=lambda node: (d0[id(node)] + d1[id(node)], -node.box.width()))
        if focus is not None:
            aimed = [node for node in corridor if node.box.width() > focus[2] * _distance(node.box, focus[0], periodic)
                     + focus[1]]
            corridor = aimed or corridor
        todo = corridor[:max_splits]
        todo = [node for node in todo if node.box.width() > budget.min_width]
        if not todo:
            return result(UNDECIDED, leaves=count, rounds=rounds,
                          reason="every undecided leaf on the best path is narrower than the minimum width")
        if count + 2 * len(todo) > budget.max_leaves:
            return result(UNDECIDED, leaves=count, rounds=rounds, reason="leaf budget exhausted")
        if time.monotonic() - began > budget.seconds:
            return result(UNDECIDED, leaves=count, rounds=rounds, reason="time budget exhausted")
        fresh = []
        for node in todo:
            dim = node.box.widest()
            left, right = node.box.split(dim)
            node.split, node.children = (dim, left.hi[dim]), (_Node(left), _Node(right))
            fresh.extend(node.children)
        classifier.classify(fresh)
        count += len(fresh)
        gone = {id(node) for node in todo}
        for node in todo:   # one at a time: a split neighbour is already replaced by its children
            old = neighbours.pop(id(node))
            for other in old:
                neighbours[id(other)] = [m for m in neighbours[id(other)] if m is not node]
            kids = [child for child in node.children if child.status != "out"]
            for child in kids:
                mine = [other for other in old if _touch(child.box, other.box, periodic)]
                neighbours[id(child)] = mine
                for other in mine:
                    neighbours[id(other)].append(child)
            if len(kids) == 2 and _touch(kids[0].box, kids[1].box, periodic):
                neighbours[id(kids[0])].append(kids[1])
                neighbours[id(kids[1])].append(kids[0])
        alive = [node for node in alive if id(node) not in gone] + [
            child for node in todo for child in node.children if child.status != "out"]
        for k, seed in enumerate(seeds):
            if any(id(node) in gone for node in holders[k]):
                holders[k] = [node for node in holders[k] if id(node) not in gone] + [
                    child for node in holders[k] if id(node) in gone for child in node.children
                    if child.status != "out" and child.box.contains_point(seed)]
        rounds += 1
        if progress is not None:
            progress(count, rounds)
