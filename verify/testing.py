"""Assertion helpers for test suites: containment, tightness and strict brackets of enclosures, and
independent checks (200-digit Newton with mpmath) of certified roots, branches and root counts.

Each helper raises ``AssertionError`` with a message that repeats the values involved, so a failing
property shows what was enclosed, by what, and by how much it missed. Comparisons are exact: enclosure
endpoints are read as rationals (an Arb ball as mid -+ rad, an ``mpmath.mpf`` as its binary value),
and an exact value may be irrational (a :class:`~kinecert.verify.arith.numbers.Surd`, or a string of the
number grammar such as ``"sqrt(2)/2"``), compared exactly.

Enclosures accepted: an ``arb`` ball; a pair ``(lo, hi)`` of exact numbers; an ``mpmath`` interval
(``iv.mpf``); a :class:`~kinecert.verify.arith.box.Box`; a sequence of scalar enclosures (a vector); anything
with an ``enclosure`` attribute holding one of these (``RootResult``, ``CertifiedRoot``).
Exact values accepted: int, ``Fraction``, ``fmpq``, ``fmpz``, ``Decimal``, finite ``mpmath.mpf``,
``Surd``, a grammar string; a tuple or list of them for a box or vector. Python floats are refused:
say ``Fraction(0.1)`` (the binary value) or ``Fraction("0.1")`` (one tenth), whichever you mean.

The root checks are independent of the code under test: they re-evaluate the exact polynomials in
mpmath at ``digits`` decimal digits (a private context; the global ``mpmath.mp`` is untouched).
"""

from __future__ import annotations

import decimal
import math
from fractions import Fraction
from typing import Any, Sequence

import mpmath
from flint import arb, fmpq, fmpz

from .arith.arbfun import arb_endpoints
from .arith.box import Box
from .arith.numbers import Surd, parse_number
from .arith.polynomial import PolySystem

__all__ = [
    "assert_encloses",
    "assert_tight",
    "assert_brackets",
    "assert_certified_root",
    "assert_certified_branch",
    "assert_all_roots",
    "assert_paving",
    "paving_leaves",
    "newton_refine",
]

_Interval = tuple  # (lo, hi) of fmpq, or None for an unbounded end


# reading values ----------------------------------------------------------------------------------
def _mpf_to_fmpq(x) -> fmpq:
    """The exact binary value of an mpf of any mpmath context (``man_exp`` drops the sign: use the raw tuple)."""
    sign, man, exp, _ = x._mpf_
    man = int(man)
    if man == 0:
        if x._mpf_ == mpmath.libmp.fzero:
            return fmpq(0)
        raise AssertionError(f"not a finite number: {x!r}")
    if sign:
        man = -man
    return fmpq(man) * fmpq(2) ** exp if exp >= 0 else fmpq(man, 2 ** (-exp))


def _exact(value: Any, what: str = "exact value"):
    """An exact fmpq or Surd for ``value``; TypeError for floats and unknown types."""
    if isinstance(value, bool):
        raise TypeError(f"{what}: a boolean is not a number: {value!r}")
    if isinstance(value, fmpq):
        return value
    if isinstance(value, int):
        return fmpq(value)
    if isinstance(value, fmpz):
        return fmpq(int(value))
    if isinstance(value, Fraction):
        return fmpq(value.numerator, value.denominator)
    if isinstance(value, decimal.Decimal):
        if not value.is_finite():
            raise AssertionError(f"{what} is not finite: {value!r}")
        q = Fraction(value)
        return fmpq(q.numerator, q.denominator)
    if hasattr(value, "_mpf_"):  # an mpf of any mpmath context
        return _mpf_to_fmpq(value)
    if isinstance(value, Surd):
        return value.as_fmpq() if value.is_rational() else value
    if isinstance(value, str):
        return _exact(parse_number(value, what))
    if isinstance(value, float):
        raise TypeError(f"{what}: refusing the float {value!r}: pass Fraction({value!r}) for its binary "
                        f"value or Fraction({str(value)!r}) for the decimal, whichever you mean")
    raise TypeError(f"{what}: cannot read {value!r} ({type(value).__name__}) as an exact number")


def _is_scalar_enclosure(obj: Any) -> bool:
    if isinstance(obj, (arb, mpmath.ctx_iv.ivmpf)):
        return True
    return (isinstance(obj, (tuple, list)) and len(obj) == 2
            and not any(isinstance(v, (arb, mpmath.ctx_iv.ivmpf, tuple, list, Box)) for v in obj))


def _interval(obj: Any) -> tuple:
    """(lo, hi) exact endpoints of a scalar enclosure; an end is None when unbounded."""
    if isinstance(obj, arb):
        if not obj.is_finite():  # NaN midpoint or infinite radius
            return None, None
        return arb_endpoints(obj)
    if isinstance(obj, mpmath.ctx_iv.ivmpf):
        a, b = (mpmath.mp.make_mpf(raw) for raw in obj._mpi_)
        return (_mpf_to_fmpq(a) if mpmath.isfinite(a) else None,
                _mpf_to_fmpq(b) if mpmath.isfinite(b) else None)
    if isinstance(obj, (tuple, list)) and len(obj) == 2:
        lo, hi = _exact(obj[0], "lower end"), _exact(obj[1], "upper end")
        if lo > hi:
            raise AssertionError(f"not an interval: lower end {obj[0]} > upper end {obj[1]}")
        return lo, hi
    raise TypeError(f"cannot read {obj!r} ({type(obj).__name__}) as an enclosure")


def _components(enclosure: Any) -> tuple[list[tuple], str]:
    """The enclosure as a list of scalar intervals, and its description for messages."""
    if hasattr(enclosure, "enclosure") and not isinstance(enclosure, (arb, Box, tuple, list)):
        inner = enclosure.enclosure
        if inner is None:
            raise AssertionError(f"{type(enclosure).__name__} has no enclosure "
                                 f"(status {getattr(enclosure, 'status', '?')}, reason {getattr(enclosure, 'reason', None)!r})")
        return _components(inner)
    if isinstance(enclosure, Box):
        return list(enclosure.intervals()), f"box {enclosure}"
    if _is_scalar_enclosure(enclosure):
        return [_interval(enclosure)], f"enclosure {_show(enclosure)}"
    if isinstance(enclosure, (list, tuple)):
        return [_interval(e) for e in enclosure], f"enclosure [{', '.join(_show(e) for e in enclosure)}]"
    raise TypeError(f"cannot read {enclosure!r} ({type(enclosure).__name__}) as an enclosure")


def _show(obj: Any) -> str:
    if isinstance(obj, (tuple, list)) and len(obj) == 2 and not isinstance(obj[0], arb):
        return f"[{obj[0]}, {obj[1]}]"
    return str(obj)


def _values(exact_value: Any, n: int) -> list:
    if isinstance(exact_value, (tuple, list)):
        if len(exact_value) != n:
            raise AssertionError(f"{len(exact_value)} values {exact_value!r} for an enclosure of {n} components")
        return [_exact(v) for v in exact_value]
    if n != 1:
        raise AssertionError(f"a single value {exact_value!r} for an enclosure of {n} components")
    return [_exact(exact_value)]


def _approx(q) -> str:
    try:
        return f"{float(q):.17g}"
    except (OverflowError, TypeError, ValueError):
        return str(q)


# the assertions ----------------------------------------------------------------------------------
def assert_encloses(enclosure: Any, exact_value: Any, *, allow_infinite: bool = False) -> None:
    """Assert that ``enclosure`` contains ``exact_value`` (closed containment, decided exactly).

    A non-finite enclosure fails unless ``allow_infinite`` (it is true but says nothing).
    """
    comps, desc = _components(enclosure)
    values = _values(exact_value, len(comps))
    for i, ((lo, hi), v) in enumerate(zip(comps, values)):
        where = f" in component {i}" if len(comps) > 1 else ""
        if lo is None or hi is None:
            if allow_infinite:
                if (lo is None or lo <= v) and (hi is None or v <= hi):
                    continue
            else:
                raise AssertionError(f"{desc} is not finite{where} (pass allow_infinite=True to accept that)")
        if not (lo <= v <= hi):
            side = f"below the lower end {lo} (~{_approx(lo)})" if v < lo else f"above the upper end {hi} (~{_approx(hi)})"
            raise AssertionError(f"{desc} does not enclose {v} (~{_approx(v)}){where}: the value is {side}")


def assert_tight(enclosure: Any, max_width: Any) -> None:
    """Assert that every component of ``enclosure`` has width hi - lo <= ``max_width`` (exact comparison;
    ``max_width`` may be a float, read as its binary value)."""
    bound = fmpq(Fraction(max_width).numerator, Fraction(max_width).denominator) \
        if isinstance(max_width, float) and math.isfinite(max_width) else _exact(max_width, "max_width")
    comps, desc = _components(enclosure)
    for i, (lo, hi) in enumerate(comps):
        where = f" in component {i}" if len(comps) > 1 else ""
        if lo is None or hi is None:
            raise AssertionError(f"{desc} is not finite{where}: no width bound holds (wanted <= {max_width})")
        width = hi - lo
        if width > bound:
            raise AssertionError(f"{desc} is too wide{where}: width {_approx(width)} > max_width {max_width}")


def assert_brackets(enclosure: Any, reference_lo: Any, reference_hi: Any = None) -> None:
    """Assert lo < reference_lo <= reference_hi < hi: the enclosure STRICTLY brackets a (narrower,
    higher-precision) reference interval that is known to contain the true value.

    Strictness is the point: an enclosure endpoint inside the reference interval could be wrong and
    go unnoticed. ``reference_lo`` may also be a whole reference interval (arb, ``iv.mpf`` or pair) with
    ``reference_hi`` omitted; for boxes pass tuples. For an exactly known value use assert_encloses.
    """
    comps, desc = _components(enclosure)
    if reference_hi is None:
        refs, _ = _components(reference_lo)
    else:
        los = reference_lo if isinstance(reference_lo, (tuple, list)) and len(comps) > 1 else [reference_lo]
        his = reference_hi if isinstance(reference_hi, (tuple, list)) and len(comps) > 1 else [reference_hi]
        refs = [(_exact(a, "reference_lo"), _exact(b, "reference_hi")) for a, b in zip(los, his)]
    if len(refs) != len(comps):
        raise AssertionError(f"a reference of {len(refs)} components for {desc} of {len(comps)}")
    for i, ((lo, hi), (rlo, rhi)) in enumerate(zip(comps, refs)):
        where = f" in component {i}" if len(comps) > 1 else ""
        if rlo is None or rhi is None or rlo > rhi:
            raise AssertionError(f"the reference [{rlo}, {rhi}]{where} is not a finite interval")
        if lo is None or hi is None:
            raise AssertionError(f"{desc} is not finite{where}")
        if not lo < rlo:
            raise AssertionError(f"{desc} does not strictly bracket the reference [{_approx(rlo)}, {_approx(rhi)}]"
                                 f"{where}: lower end {lo} (~{_approx(lo)}) >= reference lower end {rlo}")
        if not rhi < hi:
            raise AssertionError(f"{desc} does not strictly bracket the reference [{_approx(rlo)}, {_approx(rhi)}]"
                                 f"{where}: upper end {hi} (~{_approx(hi)}) <= reference upper end {rhi}")


# independent Newton in mpmath --------------------------------------------------------------------
def _mp_context(digits: int) -> mpmath.ctx_mp.MPContext:
    ctx = mpmath.MPContext()
    ctx.dps = digits
    return ctx


def _mp_programs(system: PolySystem, ctx):
    def compile_(poly):
        return [(tuple(int(e) for e in exps), ctx.mpf(int(c.p)) / int(c.q)) for exps, c in poly.terms()]

    f = [compile_(eq) for eq in system.equations]
    j = [[compile_(d) for d in row] for row in system.jacobian]
    return f, j


def _mp_eval(terms, values, ctx):
    total = ctx.mpf(0)
    for exps, c in terms:
        t = c
        for x, e in zip(values, exps):
            if e:
                t *= x ** e
        total += t
    return total


def newton_refine(system: PolySystem, start: Sequence, params: Sequence = (), digits: int = 200,
                  iterations: int = 100):
    """Newton's method for the square ``system`` in mpmath at ``digits`` digits from the exact ``start``.

    Returns (point as mpf list, max |F_i| there, converged). A test oracle, not a proof: it is independent
    of kinecert's evaluators (it reads the exact polynomial terms directly).
    """
    ctx = _mp_context(digits)
    f, j = _mp_programs(system, ctx)
    n = system.nvars
    x = [ctx.mpf(int(q.p)) / int(q.q) for q in (_exact(v, "start") for v in start)]
    p = [ctx.mpf(int(q.p)) / int(q.q) for q in (_exact(v, "params") for v in params)]
    tol = ctx.mpf(10) ** (-(digits - 8))
    converged = False
    for _ in range(iterations):
        vals = x + p
        fx = ctx.matrix([_mp_eval(t, vals, ctx) for t in f])
        jx = ctx.matrix([[_mp_eval(t, vals, ctx) for t in row] for row in j])
        try:
            step = ctx.lu_solve(jx, fx)
        except ZeroDivisionError:
            break
        x = [x[i] - step[i] for i in range(n)]
        if not all(ctx.isfinite(v) for v in x):
            break
        size = max(abs(step[i]) for i in range(n))
        if size <= tol * (1 + max(abs(v) for v in x)):
            converged = True
            break
    vals = x + p
    residual = max(abs(_mp_eval(t, vals, ctx)) for t in f)
    return x, residual, converged


def _chord_then_newton(system: PolySystem, box: Box, params: Sequence, digits: int, steps: int = 60):
    ctx = _mp_context(digits)
    f, j = _mp_programs(system, ctx)
    n = system.nvars
    x = [ctx.mpf(int(q.p)) / int(q.q) for q in box.midpoint()]
    p = [ctx.mpf(int(q.p)) / int(q.q) for q in (_exact(v, "params") for v in params)]
    jm = ctx.matrix([[_mp_eval(t, x + p, ctx) for t in row] for row in j])
    try:
        y = ctx.inverse(jm)
    except ZeroDivisionError:
        return x, ctx.inf, False
    for _ in range(steps):
        fx = ctx.matrix([_mp_eval(t, x + p, ctx) for t in f])
        step = y * fx
        x = [x[i] - step[i] for i in range(n)]
    start = [_mpf_to_fmpq(v) for v in x]
    return newton_refine(system, start, params, digits)


def assert_certified_root(system: PolySystem, result: Any, digits: int = 200, residual=None,
                          params: Sequence | None = None) -> None:
    """Assert that a certified root result really holds a root: Newton at ``digits`` digits (mpmath)
    from the midpoint of its box converges to a point inside the box (and inside its enclosure, up to
    the Newton point's own error), with residual max |F_i| < ``residual`` (default 10**-(3*digits/4)).

    ``result``: a RootResult (must be CERTIFIED), a CertifiedRoot, or a Box. Parameters are fixed at the
    midpoint of ``result.parameters`` unless ``params`` gives them.
    """
    status = getattr(result, "status", None)
    if status is not None and getattr(status, "value", status) != "CERTIFIED":
        raise AssertionError(f"not a certified root: status {status}, reason {getattr(result, 'reason', None)!r}")
    box = result if isinstance(result, Box) else result.box
    enclosure = None if isinstance(result, Box) else getattr(result, "enclosure", None)
    if params is None:
        pbox = getattr(result, "parameters", None)
        params = list(pbox.midpoint()) if pbox is not None and pbox.dim else []
    prec = getattr(result, "prec", 0) or 0
    digits = max(digits, int(prec * 0.302) + 40)  # beyond the result's own precision
    bound = mpmath.mpf(10) ** (-(3 * digits // 4)) if residual is None else mpmath.mpf(residual)
    x, res, converged = newton_refine(system, box.midpoint(), params, digits)
    if not (converged and box.contains_point([_mpf_to_fmpq(v) for v in x])):
        # a wide certified box (branch-and-prune certifies whole boxes): full Newton from its midpoint
        # may jump out; the simplified Newton map x - Y F(x) maps a Krawczyk box into itself, so polish
        # with it first (Y = F'(midpoint)^-1), then finish with Newton from where it landed
        x, res, converged = _chord_then_newton(system, box, params, digits)
    if not converged:
        raise AssertionError(f"Newton at {digits} digits from the midpoint of {box} did not converge "
                             f"(last point {[mpmath.nstr(v, 20) for v in x]}, residual {mpmath.nstr(res, 5)})")
    point = [_mpf_to_fmpq(v) for v in x]
    if not box.contains_point(point):
        raise AssertionError(f"Newton at {digits} digits converged to {[mpmath.nstr(v, 30) for v in x]}, "
                             f"outside the certified box {box}")
    if not res < bound:
        raise AssertionError(f"residual {mpmath.nstr(res, 5)} at the Newton point {[mpmath.nstr(v, 30) for v in x]}"
                             f" is not below {mpmath.nstr(bound, 5)}")
    if enclosure is not None:
        slack = fmpq(1, 10 ** (digits - 12))
        for i, (a, b) in enumerate(enclosure.intervals()):
            s = slack * (1 + abs(point[i]))
            if not a - s <= point[i] <= b + s:
                raise AssertionError(f"the root {mpmath.nstr(x[i], 40)} (component {i}) lies outside the "
                                     f"enclosure [{a}, {b}] of the certified box {box}")


def assert_certified_branch(system: PolySystem, branch: Any, samples: int = 1, digits: int = 60,
                            max_pieces: int | None = 8) -> None:
    """Assert that the pieces of a certified branch tile the covered range of t without gaps, starting at
    t0, and that pieces hold a root for sampled t: at t_lo, t_hi and ``samples`` interior values, Newton
    (mpmath, ``digits`` digits) from the piece's box midpoint converges inside the box. Checks
    ``max_pieces`` pieces spread over the branch (all when None)."""
    pieces = list(branch.pieces)
    previous_hi = getattr(branch, "t0", None)
    for k, piece in enumerate(pieces):
        if previous_hi is not None and piece.t_lo != previous_hi:
            raise AssertionError(f"piece {k} starts at t = {piece.t_lo}, the previous one ends at {previous_hi}")
        if not piece.t_lo < piece.t_hi:
            raise AssertionError(f"piece {k} has an empty range [{piece.t_lo}, {piece.t_hi}]")
        previous_hi = piece.t_hi
    if max_pieces is not None and len(pieces) > max_pieces:
        picks = sorted({round(i * (len(pieces) - 1) / (max_pieces - 1)) for i in range(max_pieces)}) \
            if max_pieces > 1 else [0]
    else:
        picks = range(len(pieces))
    for k in picks:
        piece = pieces[k]
        ts = [piece.t_lo, piece.t_hi] + [piece.t_lo + (piece.t_hi - piece.t_lo) * fmpq(i + 1, samples + 1)
                                         for i in range(samples)]
        for t in ts:
            x, res, converged = newton_refine(system, piece.box.midpoint(), [t], digits)
            shown = [mpmath.nstr(v, 20) for v in x]
            if not converged:
                raise AssertionError(f"piece {k} over [{piece.t_lo}, {piece.t_hi}]: at t = {t} Newton from the box "
                                     f"midpoint did not converge (ended at {shown})")
            if not piece.box.contains_point([_mpf_to_fmpq(v) for v in x]):
                raise AssertionError(f"piece {k} over [{piece.t_lo}, {piece.t_hi}]: at t = {t} Newton converged "
                                     f"to {shown}, outside the piece's box {piece.box}")


def assert_all_roots(result: Any, roots: Sequence[Sequence]) -> None:
    """Assert that a complete solve_all result found exactly ``roots`` (exact points) and nothing else:
    the search is complete, ``count == len(roots)``, and every distinct root's enclosure holds exactly
    one of ``roots`` (so each root is enclosed by exactly one certified root)."""
    if not result.complete:
        raise AssertionError(f"the search is not complete: {result.reason} ({len(result.undecided)} undecided "
                             f"boxes, {result.boxes} boxes processed)")
    distinct = result.distinct_roots
    if result.count != len(roots):
        raise AssertionError(f"count {result.count} != {len(roots)} known roots {[tuple(map(str, r)) for r in roots]}; "
                             f"enclosures found: {[str(r.enclosure) for r in distinct]}")
    used = set()
    for k, cert in enumerate(distinct):
        held = [i for i, r in enumerate(roots) if cert.enclosure.contains_point(list(r))]
        if len(held) != 1:
            raise AssertionError(f"certified root {k} with enclosure {cert.enclosure} holds {len(held)} of the known "
                                 f"roots {[tuple(map(str, roots[i])) for i in held]}, expected exactly one")
        if held[0] in used:
            raise AssertionError(f"the known root {tuple(map(str, roots[held[0]]))} is enclosed twice")
        used.add(held[0])


def paving_leaves(result: Any) -> tuple[list[tuple[tuple, Box]], list[tuple[Box, Box]]]:
    """Replay the flat preorder tree of a solve_all result from its domain.

    Returns (leaves, contractions): every leaf node with its box, and every (box, contracted box) pair.
    A contraction to the empty set (a ("project", passes, None) node) is returned as the leaf
    ("exclude", -1, "project"): like Krawczyk's ("exclude", -1), it says the box holds no root.
    Raises AssertionError if the tree does not replay (a cut outside its box, a contraction that grows,
    nodes left over or missing).
    """
    stack = [result.domain]
    leaves, contractions = [], []
    for k, node in enumerate(result.tree):
        if not stack:
            raise AssertionError(f"tree node {k} {node!r} has no box left to apply to")
        box = stack.pop()
        kind = node[0]
        if kind == "split":
            _, dim, at = node
            if not box.lo[dim] < at < box.hi[dim]:
                raise AssertionError(f"tree node {k}: cut {at} not inside component {dim} of {box}")
            left, right = box.split(dim, at)
            stack.extend((right, left))
        elif kind in ("contract", "project"):
            # ("contract", y, Y, B'): Krawczyk; ("project", passes, B' or None): projection contraction.
            # Either way every root of the box lies in B'; a Krawczyk-empty B' is followed by ("exclude", -1),
            # a projection-empty one (None) is a leaf
            shrunk = node[3] if kind == "contract" else node[2]
            if shrunk is None:
                leaves.append((("exclude", -1, kind), box))
                continue
            if not box.contains(shrunk):
                raise AssertionError(f"tree node {k}: contraction {shrunk} is not inside its box {box}")
            contractions.append((box, shrunk))
            stack.append(shrunk)
        elif kind in ("exclude", "exclude_centred", "root", "undecided"):
            leaves.append((node, box))
        else:
            raise AssertionError(f"tree node {k}: unknown kind {kind!r}")
    if stack:
        raise AssertionError(f"the tree ends with {len(stack)} boxes not covered")
    return leaves, contractions


def _samples(box: Box) -> list[tuple[fmpq, ...]]:
    """A few exact points of a box: its midpoint, corners (lo, hi) and two interior points."""
    mid = box.midpoint()
    pts = [mid, tuple(box.lo), tuple(box.hi)]
    for u in (fmpq(1, 3), fmpq(5, 7)):
        pts.append(tuple(a + (b - a) * u for a, b in box.intervals()))
    return pts


def assert_paving(system: PolySystem, result: Any, known_roots: Sequence[Sequence] | None = None) -> None:
    """Assert that a solve_all result's tree is a consistent proof, by replaying it exactly.

    - the leaves and the contracted-away parts tile the domain (volumes add up exactly) and the reported
      excluded volume equals the excluded leaves plus the contracted-away parts;
    - an ("exclude", i) or ("exclude_centred", i, c) leaf: F_i has one strict sign at sampled exact points
      of its box;
      an ("exclude", -1) leaf (Krawczyk found no root): F != 0 at the samples;
    - a ("root", j) leaf lies in root j's Krawczyk box;
    - with ``known_roots`` (exact points): none lies in an excluded leaf or a contracted-away part, and
      each one inside the domain lies in a root leaf or an undecided box.
    """
    leaves, contractions = paving_leaves(result)
    covered = sum((box.volume() for _, box in leaves), fmpq(0))
    pruned = sum((box.volume() - shrunk.volume() for box, shrunk in contractions), fmpq(0))
    if covered + pruned != result.domain.volume():
        raise AssertionError(f"leaves ({covered}) and contracted parts ({pruned}) do not add up to the domain's "
                             f"volume {result.domain.volume()}")
    excluded = sum((box.volume() for node, box in leaves if node[0].startswith("exclude")), fmpq(0)) + pruned
    if excluded != result.excluded_volume:
        raise AssertionError(f"excluded volume {result.excluded_volume} reported, {excluded} in the tree")
    pmid = list(result.parameters.midpoint()) if getattr(result, "parameters", None) is not None else []
    for node, box in leaves:
        if node[0].startswith("exclude"):  # "exclude" (natural form) or "exclude_centred" (mean-value form)
            samples = _samples(box)
            values = [system.evaluate_exact(p, pmid) for p in samples]
            if node[1] >= 0:
                signs = {(v[node[1]] > 0) - (v[node[1]] < 0) for v in values}
                if 0 in signs or len(signs) != 1:
                    raise AssertionError(f"box {box} is excluded by equation {node[1]}, but that equation takes the "
                                         f"values {[str(v[node[1]]) for v in values]} at the points "
                                         f"{[tuple(map(str, p)) for p in samples]}")
            else:
                for p, v in zip(samples, values):
                    if all(x == 0 for x in v):
                        raise AssertionError(f"box {box} is excluded by Krawczyk, but {tuple(map(str, p))} is a root")
        elif node[0] == "root":
            if not result.roots[node[1]].box.contains(box):
                raise AssertionError(f"leaf {box} is attributed to root {node[1]} whose box "
                                     f"{result.roots[node[1]].box} does not contain it")
    if known_roots is None:
        return
    for r in known_roots:
        r = list(r)
        for node, box in leaves:
            if node[0].startswith("exclude") and box.contains_point(r):
                raise AssertionError(f"the root {tuple(map(str, r))} lies in the excluded box {box} ({node})")
        for box, shrunk in contractions:
            if box.contains_point(r) and not shrunk.contains_point(r):
                raise AssertionError(f"the root {tuple(map(str, r))} lies in {box} but not in its contraction {shrunk}")
        if result.domain.contains_point(r) and not any(
                node[0] in ("root", "undecided") and box.contains_point(r) for node, box in leaves):
            raise AssertionError(f"the root {tuple(map(str, r))} lies in no root or undecided leaf")
