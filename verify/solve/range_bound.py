"""Rigorous range bounding: an enclosure [lo, hi] of the maximum (or minimum) of a polynomial over a box.

Branch and bound. Every box of a partition of the domain gets an upper bound of p over it (the
smaller of the natural and the centred/mean-value forms in Arb); the maximum is <= the largest of
them (``hi``). The value at an exact rational point, enclosed by Arb, gives ``lo`` <= max. Boxes whose
upper bound is below the best lower bound are discarded (they cannot hold the maximum, but stay in
the partition with their bound). Refinement stops when hi - lo <= max(atol, rtol * |hi|) or a budget
runs out; both bounds are valid at every stage. The minimum is the maximum of -p.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass

from flint import fmpq, fmpq_mpoly

from ..arith.arbfun import arb_endpoints
from ..arith.box import Box
from ..arith.polynomial import PolySystem
from ..arith.precision import check_prec, workprec
from ..errors import InputError


@dataclass
class RangeResult:
    """max (or min) of p over ``box`` lies in [lo, hi]; ``witness`` is a point where p >= lo (<= hi for min).

    ``tree`` is the flat preorder partition (certificate grammar): ("split", dim, at) and
    ("leaf", "natural") / ("leaf", "centred", c).
    """

    sense: str
    lo: fmpq
    hi: fmpq
    witness: tuple[fmpq, ...]
    tree: list[tuple]
    boxes: int
    converged: bool
    prec: int
    seconds: float


def _bounds(system: PolySystem, box: Box):
    """(upper bound of p over box, leaf form) with p = system's first equation."""
    balls = box.to_arbs()
    natural = system.evaluate_arb(balls)[0]
    centre = box.midpoint()
    centred = system.evaluate_centred(balls, centre)[0]
    up_nat = arb_endpoints(natural)[1] if natural.is_finite() else None
    up_cen = arb_endpoints(centred)[1] if centred.is_finite() else None
    if up_cen is not None and (up_nat is None or up_cen < up_nat):
        return up_cen, ("leaf", "centred", tuple(centre))
    if up_nat is None:
        return None, ("leaf", "natural")
    return up_nat, ("leaf", "natural")


def bound_range(poly: fmpq_mpoly, variables, box: Box, sense: str = "max", rtol: fmpq = fmpq(1, 10 ** 9),
                atol: fmpq = fmpq(1, 10 ** 15), prec: int = 53, max_boxes: int = 200_000,
                seconds: float = 60.0) -> RangeResult:
    """Enclose max_box p (sense="max") or min_box p (sense="min") to the requested tolerance."""
    if sense not in ("max", "min"):
        raise InputError(f"sense must be 'max' or 'min', got {sense!r}", field="sense")
    check_prec(prec)
    if box.dim != len(variables):
        raise InputError(f"box has {box.dim} components for {len(variables)} variables", field="box")
    target = poly if sense == "max" else -poly
    system = PolySystem.from_polys([target], variables) if target.context().names() == tuple(variables) \
        else None
    if system is None:
        raise InputError("the polynomial must be over exactly the given variables", field="polynomial")
    began = time.monotonic()
    with workprec(prec):
        best_point = box.midpoint()
        best_lo = system.evaluate_exact(best_point)[0]
        ident = 0
        nodes: dict[int, tuple] = {}
        boxes: dict[int, Box] = {0: box}
        up, leaf = _bounds(system, box)
        heap = [(-(up if up is not None else fmpq(10) ** 300), 0)]
        leaf_of = {0: leaf}
        bound_of = {0: up}
        count = 1
        converged = False
        while heap:
            neg_up, k = heap[0]
            hi = -neg_up
            if bound_of[k] is not None and hi - _outward(best_lo, prec) <= max(atol, rtol * abs(hi)):
                converged = True
                break
            if count >= max_boxes or time.monotonic() - began > seconds:
                break
            heapq.heappop(heap)
            b = boxes[k]
            dim = b.widest()
            at = (b.lo[dim] + b.hi[dim]) / 2
            children = b.split(dim, at)
            kids = []
            for child in children:
                ident += 1
                boxes[ident] = child
                count += 1
                c_up, c_leaf = _bounds(system, child)
                leaf_of[ident] = c_leaf
                bound_of[ident] = c_up
                mid = child.midpoint()
                value = system.evaluate_exact(mid)[0]
                if value > best_lo:
                    best_lo, best_point = value, mid
                kids.append(ident)
                if c_up is None or c_up >= best_lo:
                    heapq.heappush(heap, (-(c_up if c_up is not None else fmpq(10) ** 300), ident))
            nodes[k] = ("split", dim, at, kids[0], kids[1])
            del leaf_of[k]
        # the bound: the largest upper bound of any leaf of the partition
        hi = max((bound_of[k] for k in leaf_of), key=lambda v: v if v is not None else fmpq(10) ** 300)
        if hi is None:
            hi = fmpq(10) ** 300
    tree = _preorder(nodes, leaf_of)
    attained = _outward(best_lo, prec)
    lo, top = (attained, hi) if sense == "max" else (-hi, -attained)
    return RangeResult(sense, lo, top, tuple(best_point), tree, count, converged, prec, time.monotonic() - began)


def _outward(value: fmpq, prec: int) -> fmpq:
    """The exact attained value moved down by ~2^-(prec+40) relative (a short dyadic), so that an
    interval re-evaluation at the witness by a checker (at ``prec`` + 64 bits) certainly clears it."""
    from ..arith.box import _round_dyadic

    return _round_dyadic(value - fmpq(1, 2 ** (prec + 40)) * (abs(value) + 1), prec + 40, down=True)


def _preorder(nodes: dict[int, tuple], leaves: dict[int, tuple]) -> list[tuple]:
    out: list[tuple] = []
    stack = [0]
    while stack:
        k = stack.pop()
        if k in nodes:
            _, dim, at, left, right = nodes[k]
            out.append(("split", dim, at))
            stack.append(right)
            stack.append(left)
        else:
            out.append(leaves[k])
    return out
