"""Branch-and-prune: all roots of a square polynomial system in a box, and a proof that there are no others.

Every box of a tree that starts at the domain ends in one of:
- ``exclude``: some equation's natural interval enclosure over the box misses 0, or
  ``exclude_centred``: its mean-value form at a point c of the box does (both screened in batches by
  the outward-rounded float engine, re-checkable with any interval arithmetic);
- ``project``: k passes (1 <= k <= 8) of the projection contraction of verify/solve/projection_np.py
  replace B by a sub-box that holds every root of B, or prove B empty;
- ``contract``: the Krawczyk image K(B) ∩ B (every root in B lies in it) replaces B, or is empty
  (then ``exclude -1`` follows);
- ``root``: the box lies inside the Krawczyk box X_j of a certified root r_j (the unique root of X_j);
- ``split``: two halves cover the box;
- ``undecided``: a budget ran out (boxes processed, boxes held, seconds, minimum width).

How a batch (one level of the FIFO search) is screened, all boxes at once in float64 arrays:
1. the projection, Jacobi passes over all equations, terms and unknowns, to a fixpoint (another pass
   while some component still loses a tenth and a quarter of the boxes still do, at most 8; at most 2
   on a level of at most 4 boxes, where Krawczyk contracts better per call); its first
   pass also gives every equation's natural enclosure (``exclude``); an empty result or a box shrunk
   by a fifth somewhere is a ``project`` node recording the number of passes;
2. on the contracted boxes: J(B), the float inverse Y of its midpoint, F at the centre c, and from
   them the centred form (``exclude_centred``) and the Krawczyk image K(B) with y = c
   (verify/solve/krawczyk_batch.py): K ∩ B empty or shrunk by a fifth somewhere is a ``contract``
   node (float point and preconditioner, recorded exactly; the contracted box a little wider than
   K ∩ B, for a checker that rounds otherwise); a contracted box goes to the next level;
3. per box, what is left: inside a known root's box (``root``); in Newton's regime (the float estimate
   of ||I - Y J(B)|| is below 1) or with K(B) strictly inside B, the Arb Krawczyk test and the
   certification of the root near the box, whose Krawczyk box is then inflated (the widest box
   centred on the root, 2^-k of the domain, that passes); else bisection: the two components of
   largest smear (or width), more while a level holds few boxes (a level costs about as much for one
   box as for a hundred).

Each removal is re-checked by the independent checker from the certificate's data alone: it
repeats the natural and centred forms, the k projection passes (its Gauss-Seidel passes lie in
our Jacobi ones) and K(B) with the recorded point and preconditioner.

If no box is undecided, the roots of F in the domain are exactly the certified r_j whose enclosures lie
in the domain, and they are distinct because their enclosures are pairwise disjoint; a root whose
enclosure straddles the domain boundary, or two enclosures that overlap without one lying in the
other's Krawczyk box, leave the count UNDECIDED. The search is deterministic (FIFO order, fixed cuts,
floats from elementwise IEEE operations in a fixed order: verify/README.md).
"""

from __future__ import annotations

import math
import time
import weakref
from collections import deque
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from flint import fmpq

from ..arith.arbfun import to_fmpq
from ..arith.box import Box, dyadic_between
from ..arith.centred_np import float_midpoints
from ..arith.fpmode import in_round_to_nearest
from ..arith.interval_np import FloatIntervalEvaluator, outward_float_bounds
from ..arith.polynomial import PolySystem
from ..arith.precision import check_prec
from ..errors import BoxError, InputError
from .hints import (
    batch_inverse_float,
    float_systems,
    floats_to_fmpq_matrix,
    midpoint_inverse,
    row_sums_float,
)
from .krawczyk import Status, certify_root, krawczyk_test, widen_within
from .progress import tick
from .krawczyk_batch import krawczyk_images, krawczyk_screen
from .projection_np import BlockProjection, ProjectionContractor, linear_runs, passes_for

FEW_BOXES = ((2, 4), (8, 3))  # (level size at most, components cut per box)
INFLATE_CHUNK = 12  # candidate boxes of a root per batch of float Krawczyk images (_inflate)
ROUNDS = 1  # screening rounds per batch (a box contracted by Krawczyk in the last one is queued)


@dataclass(frozen=True)
class Budget:
    """Limits of one search: boxes processed, boxes held, wall-clock seconds, smallest width worth bisecting.

    ``max_held`` is the memory cap: the search stops (UNDECIDED, the reason names max_held) when the
    boxes it holds, processed plus queued, exceed it. None (the default) means max_boxes plus one
    batch: a complete search processes every box it ever queued, and the last batch starts below
    max_boxes, so a search holding more boxes than that could not finish within its box budget; the
    derived cap never stops a search that would have been decided, it stops a hopeless one early.
    """

    max_boxes: int = 200_000
    seconds: float = 120.0
    min_width: fmpq = fmpq(1, 2 ** 40)
    max_held: int | None = None

    def __post_init__(self):
        if not (isinstance(self.max_boxes, int) and self.max_boxes > 0):
            raise InputError(f"max_boxes must be a positive integer, got {self.max_boxes!r}", field="max_boxes")
        if not (self.seconds > 0 and np.isfinite(self.seconds)):
            raise InputError(f"seconds must be positive and finite, got {self.seconds!r}", field="seconds")
        if self.max_held is not None and not (isinstance(self.max_held, int) and self.max_held > 0):
            raise InputError(f"max_held must be a positive integer or None, got {self.max_held!r}", field="max_held")

    def held_cap(self, batch: int) -> int:
        """The memory cap in boxes held (processed + queued) for a search screening ``batch`` boxes at a time."""
        return self.max_held if self.max_held is not None else self.max_boxes + batch


@dataclass(frozen=True)
class CertifiedRoot:
    """A root r certified by Krawczyk in ``box`` (unique there), enclosed by ``enclosure``.

    ``alias_of`` is the index of an earlier root that is the same root (its enclosure lies in this
    box); ``in_domain`` says whether the enclosure lies inside (True) or outside (False) the domain.
    """

    box: Box
    enclosure: Box
    point: tuple[fmpq, ...]
    preconditioner: tuple[tuple[fmpq, ...], ...]
    in_domain: bool
    alias_of: int | None = None


@dataclass
class SolveResult:
    """Outcome of :func:`solve_all`.

    ``complete`` is True when every box was decided; then ``distinct_roots`` are ALL roots in the
    domain. ``tree`` is the flat preorder paving (certificate grammar), ``undecided`` the boxes left.
    """

    domain: Box
    parameters: Box | None
    prec: int
    roots: list[CertifiedRoot]
    tree: list[tuple]
    undecided: list[Box]
    excluded_volume: fmpq
    boxes: int
    seconds: float
    reason: str | None = None
    # work counters, comparable with other solvers' contractor calls: levels (batches screened),
    # projection box-passes, float Krawczyk images, Arb Krawczyk tests, root-box inflation tests
    stats: dict = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return not self.undecided and self.reason is None

    @property
    def distinct_roots(self) -> list[CertifiedRoot]:
        return [r for r in self.roots if r.alias_of is None and r.in_domain]

    @property
    def count(self) -> int | None:
        """The number of roots in the domain when it is proven, else None."""
        return len(self.distinct_roots) if self.complete else None


class _Solver:
    def __init__(self, system: PolySystem, domain: Box, parameters: Box | None, prec: int, budget: Budget,
                 batch: int, bisection: str, blocks: bool = False):
        self.system = system
        self.bisection = bisection
        self.cuts = 2
        self.domain = domain
        self.parameters = parameters
        self.prec = prec
        self.budget = budget
        self.batch = batch
        n = system.nvars
        self.f_eval, self.projector, self.j_eval = _compiled(system, blocks)
        if parameters is not None and parameters.dim:
            plo, phi = parameters.to_floats()
        else:
            plo, phi = [], []
        self.plo = np.array(plo, dtype=np.float64)
        self.phi = np.array(phi, dtype=np.float64)
        self.plo_t, self.phi_t = tuple(self.plo.tolist()), tuple(self.phi.tolist())
        self.pmid = [float(v) for v in parameters.midpoint()] if parameters is not None and parameters.dim else []
        self.n = n
        dlo, dhi = domain.to_floats()
        self.domain_widths = np.array(dhi) - np.array(dlo)   # float widths of the domain (a hint)
        self.nodes: dict[int, tuple] = {}
        self.boxes: dict[int, Box] = {}     # every node's box but the inner nodes of a multisection
        self.next_id = 0
        self.floats: dict[int, tuple[tuple, tuple]] = {}   # outward float endpoints of the boxes still open
        self.roots: list[CertifiedRoot] = []
        self.undecided: list[int] = []
        self.excluded_volume = fmpq(0)
        self.count = 0
        self.contractions = 0  # projection passes computed, one per box and pass
        self.inflations = 0    # Krawczyk tests of inflated root boxes
        self.krawczyk_screens = 0  # float Krawczyk images computed
        self.arb_tests = 0
        self.ktests: dict[tuple, object] = {}   # Arb Krawczyk verdicts by (box, point, preconditioner)
        self.levels = 0
        self.level_size = 1
        self.level_cuts = self.cuts
        self.reason: str | None = None

    # bookkeeping ----------------------------------------------------------------------------
    def _new(self, box: Box, floats: tuple[tuple, tuple] | None = None) -> int:
        """Register a box; ``floats`` are its outward float endpoints (tuples of Python floats) when
        already known."""
        ident = self.next_id
        self.next_id += 1
        self.boxes[ident] = box
        if floats is None:
            lo, hi = box.to_floats()
            floats = (tuple(lo), tuple(hi))
        self.floats[ident] = floats
        return ident

    def run(self) -> SolveResult:
        start = time.monotonic()
        queue = deque([self._new(self.domain)])
        held_cap = self.budget.held_cap(self.batch)
        while queue:
            held = self.count + len(queue)
            if (self.count >= self.budget.max_boxes or time.monotonic() - start > self.budget.seconds
                    or held > held_cap):
                self.reason = ("box budget exhausted" if self.count >= self.budget.max_boxes
                               else "time budget exhausted" if held <= held_cap else self._held_reason(held, held_cap))
                self.undecided.extend(queue)
                for ident in queue:
                    self.nodes[ident] = ("undecided",)
                break
            ids = [queue.popleft() for _ in range(min(self.batch, len(queue)))]
            self.levels += 1
            self.level_size = len(ids)
            self.level_cuts = self._cuts()
            self.count += len(ids)
            tick("paving", self.count, self.count + len(queue))
            for ident, children in zip(ids, self._process_batch(ids)):
                for child in children:
                    j = self._root_containing(self.boxes[child]) if self.roots else None
                    if j is None:
                        queue.append(child)
                    else:  # inside a certified root's Krawczyk box already: a leaf, not screened again
                        self.nodes[child] = ("root", j)
                        self.floats.pop(child, None)
                self.floats.pop(ident, None)
        tree = self._preorder()
        undecided = [self.boxes[i] for i in self.undecided]
        # every part of the domain not in a root or undecided leaf was excluded (by a leaf or a contraction)
        kept = [self.boxes[i] for i, node in self.nodes.items() if node[0] in ("root", "undecided")]
        self.excluded_volume = self.domain.volume() - sum((b.volume() for b in kept), fmpq(0))
        if undecided and self.reason is None:
            self.reason = f"{len(undecided)} boxes undecided at the minimum width"
        if self.reason is None:
            self.reason = self._count_reason()
        stats = {"levels": self.levels, "tree_nodes": len(tree), "projection_passes": self.contractions,
                 "krawczyk_screens": self.krawczyk_screens, "arb_krawczyk_tests": self.arb_tests,
                 "inflation_tests": self.inflations}
        return SolveResult(self.domain, self.parameters, self.prec, self.roots, tree, undecided,
                           self.excluded_volume, self.count, time.monotonic() - start, self.reason, stats)

    def _held_reason(self, held: int, cap: int) -> str:
        why = (f" (max_boxes {self.budget.max_boxes} + one batch of {self.batch}: a search holding more "
               "could not finish within its box budget)" if self.budget.max_held is None else "")
        # ends with "exhausted", as the other budgets' reasons do (callers stop their precision ladder on it)
        return f"memory cap: {held} boxes held (processed or queued) exceed max_held = {cap}{why}; box budget exhausted"

    def _count_reason(self) -> str | None:
        """Pairwise disjointness of the distinct roots' enclosures (else the count is undecided)."""
        distinct = [r for r in self.roots if r.alias_of is None and r.in_domain]
        order = sorted(range(len(distinct)), key=lambda k: distinct[k].enclosure.lo[0])
        for a_pos, a in enumerate(order):
            ea = distinct[a].enclosure
            for b in order[a_pos + 1:]:
                eb = distinct[b].enclosure
                if eb.lo[0] > ea.hi[0]:
                    break
                if ea.overlaps(eb):
                    return "two certified roots could not be separated"
        return None

    # one batch ------------------------------------------------------------------------------
    def _float_boxes(self, ids):
        floats = self.floats
        pairs = [floats[ident] for ident in ids]
        lo = np.array([p[0] + self.plo_t for p in pairs], dtype=np.float64).reshape(len(ids), -1)
        hi = np.array([p[1] + self.phi_t for p in pairs], dtype=np.float64).reshape(len(ids), -1)
        return lo, hi

    def _process_batch(self, ids):
        """Screen a batch; returns the children of each box (to be queued).

        Rounds, each over all boxes still being contracted: natural exclusion; the projection to a
        fixpoint; on the contracted boxes natural and centred exclusion, the Krawczyk heuristic and
        the smear; then the batched float Krawczyk image: empty (a ``contract`` node whose image
        misses the box), strictly inside (certification in Arb, per box), or a contraction by a fifth
        somewhere (a ``contract`` node whose box goes through the next round). What is left is
        decided per box (a known root's box, Arb Krawczyk, bisection).
        """
        out: list = [()] * len(ids)
        lo, hi = self._float_boxes(ids)
        cur, slots = list(ids), list(range(len(ids)))
        for round_ in range(ROUNDS):
            if round_:
                self.count += len(cur)  # a contracted box is screened again: one more box processed
            nxt, nslots = self._round(cur, slots, lo, hi, out, last=round_ == ROUNDS - 1)
            if not nxt:
                break
            cur, slots = nxt, nslots
            lo, hi = self._float_boxes(cur)
        return out

    def _round(self, cur, slots, lo, hi, out, last: bool):
        n = self.n
        # contract every box to a fixpoint of the projection before anything else; its first pass
        # also gives each equation's natural enclosure (the term sum) over the box
        plo, phi, pempty, passes, calls, excluded = self.projector.fixpoint(lo, hi, passes_for(len(lo)))
        if excluded is None:  # no projection (no usable term): the natural enclosure of the term sums
            flo, fhi = self.projector.enclose(lo, hi)
            excluded = (flo > 0) | (fhi < 0)
        self.contractions += calls
        gone = _any_row(excluded)
        for k in _nonzero(gone).tolist():
            self._exclude(cur[k], ("exclude", int(excluded[k].argmax())))
        live = _nonzero(~gone)
        if not len(live):
            return [], []
        plo, phi, pempty, passes = plo[live], phi[live], pempty[live], passes[live]
        live_list = live.tolist()
        cur = [cur[k] for k in live_list]
        slots = [slots[k] for k in live_list]
        clo, chi = lo[live], hi[live]
        old_w = chi[:, :n] - clo[:, :n]
        shrunk = _any_row((phi[:, :n] - plo[:, :n]) <= 0.8 * old_w)
        keep = ~pempty
        rows = _nonzero(shrunk & keep)
        if len(rows):
            # the projection nodes of all contracted boxes at once: a little slack (2^-40 relative,
            # inside the box): a component contracted to a few ulps would leave a later Krawczyk
            # image no room to fit strictly inside, and a checker that repeats the passes with other
            # rounding still finds its result inside
            with np.errstate(all="ignore"):
                a, b = plo[rows, :n], phi[rows, :n]
                pad = 2.0 ** -40 * (1.0 + np.maximum(np.abs(a), np.abs(b)))
                down, up = a - pad, b + pad
            olo, ohi = clo[rows, :n], chi[rows, :n]
            inner_lo, inner_hi = down > olo, up < ohi
            flo_c, fhi_c = np.where(inner_lo, down, olo), np.where(inner_hi, up, ohi)
            clo[rows, :n], chi[rows, :n] = flo_c, fhi_c
            for r, p, dl, uh, il, ih, fl, fh in zip(rows.tolist(), passes[rows].tolist(), down.tolist(),
                                                     up.tolist(), inner_lo.tolist(), inner_hi.tolist(),
                                                     flo_c.tolist(), fhi_c.tolist()):
                cur[r] = self._project(cur[r], p, dl, uh, il, ih, tuple(fl), tuple(fh))
        for r in _nonzero(pempty).tolist():
            self.nodes[cur[r]] = ("project", int(passes[r]), None, None)
            self._drop_floats(cur[r])
        sel = _nonzero(keep)
        self.count += len(rows)  # a contracted box is screened again
        sel_list = sel.tolist()
        cur = [cur[r] for r in sel_list]
        slots = [slots[r] for r in sel_list]
        clo, chi = clo[sel], chi[sel]
        if not cur:
            return [], []
        # a contracted box is screened by the centred form and Krawczyk below; its natural
        # enclosure (weaker on small boxes) is not evaluated again
        jlo, jhi = self.j_eval.evaluate(clo, chi)
        jlo = jlo.reshape(-1, n, n)
        jhi = jhi.reshape(-1, n, n)
        centre = float_midpoints(clo, chi)
        promising, inverses, usable = _krawczyk_promising(jlo, jhi, with_inverses=True)
        # F at the centre once (the term sums): the centred form and the Krawczyk image share it and J(B)
        screen = krawczyk_screen(self.projector, clo, chi, centre[:, :n], jlo, jhi, inverses, n)
        self.krawczyk_screens += int(np.count_nonzero(usable))
        excluded_centred = (screen.centred_lo > 0) | (screen.centred_hi < 0)
        widths = chi[:, :n] - clo[:, :n]
        with np.errstate(all="ignore"):
            smear = np.fmax.reduce(np.maximum(np.abs(jlo), np.abs(jhi)) * widths[:, None, :], axis=1)   # nanmax
        smear = np.where(np.isfinite(smear), smear, np.inf)
        # the Krawczyk verdicts, as masks: image misses the box, lies strictly inside, or contracts it
        blo, bhi = clo[:, :n], chi[:, :n]
        klo, khi = screen.klo, screen.khi
        with np.errstate(all="ignore"):
            centred_rows = _any_row(excluded_centred)
            finite = ~centred_rows & usable & _all_row(np.isfinite(klo)) & _all_row(np.isfinite(khi))
            k_empty = finite & _any_row((klo > bhi) | (khi < blo))
            k_inside = finite & ~k_empty & _all_row((klo > blo) & (khi < bhi))
            # slack for a checker that evaluates K with other rounding: 2^-36 of the summed magnitudes
            pad = np.nextafter(2.0 ** -36 * screen.mag, np.inf)
            k_down, k_up = klo - pad, khi + pad
            inner_lo, inner_hi = k_down > blo, k_up < bhi
            k_lo, k_hi = np.where(inner_lo, k_down, blo), np.where(inner_hi, k_up, bhi)
            k_shrink = finite & ~k_empty & ~k_inside & _any_row((k_hi - k_lo) <= 0.8 * (bhi - blo))
        nxt, nslots = [], []
        centred_any = centred_rows.tolist()
        smear_l = smear.tolist()
        centred_first = excluded_centred.argmax(axis=1).tolist()
        k_empty_l, k_shrink_l, k_inside_l = k_empty.tolist(), k_shrink.tolist(), k_inside.tolist()
        promising_l = promising.tolist()
        for k, ident in enumerate(cur):
            slot = slots[k]
            box = self.boxes[ident]
            if centred_any[k]:
                point = _exact_point(centre[k, :n])
                # the float box holds the exact one; the certificate needs the centre in the exact box
                if _point_inside(box, point):
                    self._exclude(ident, ("exclude_centred", centred_first[k], point))
                    continue
            # in Newton's regime (||I - Y J(B)|| < 1 estimated) the root near the box is certified now,
            # instead of a chain of float contractions over the next levels
            if k_shrink_l[k] and promising_l[k]:
                # Newton's regime and K contracts: certify the root near the box and cover the box
                # by a centred Krawczyk box (one Newton solve, no Arb test of the box itself); if
                # that fails, the float contraction is recorded
                covered = self._cover_near_root(ident, box, box.dyadic_midpoint())
                if covered is not None:
                    out[slot] = covered
                    continue
            if k_empty_l[k] or k_shrink_l[k]:
                point = _exact_point(centre[k, :n])
                if _point_inside(box, point):
                    # the float preconditioner, entries as Python floats (exact dyadics, written
                    # exactly into the certificate)
                    precond = tuple(map(tuple, inverses[k].tolist()))
                    if k_empty_l[k]:
                        self._exclude(ident, ("contract", point, precond, box, None))
                        continue
                    child = self._contract(ident, box, point, precond, k_lo[k].tolist(), k_hi[k].tolist(),
                                           inner_lo[k].tolist(), inner_hi[k].tolist())
                    if last:
                        out[slot] = (child,)
                    else:
                        nxt.append(child)
                        nslots.append(slot)
                    continue
            out[slot] = self._process_box(ident, box, promising_l[k] or k_inside_l[k], smear_l[k])
        return nxt, nslots

    def _drop_floats(self, ident: int) -> None:
        self.floats.pop(ident, None)

    def _contract(self, ident: int, box: Box, point, precond, lo_f, hi_f, inner_lo, inner_hi) -> int:
        """Record a ``contract`` node onto the float box [lo_f, hi_f] (a float end strictly inside the
        parent's float box is exact; else the parent's exact end is kept); return the child."""
        new_lo = tuple(fmpq(*f.as_integer_ratio()) if inside else a for a, f, inside in zip(box.lo, lo_f, inner_lo))
        new_hi = tuple(fmpq(*f.as_integer_ratio()) if inside else b for b, f, inside in zip(box.hi, hi_f, inner_hi))
        child = self._new(Box._trusted(new_lo, new_hi), (tuple(lo_f), tuple(hi_f)))
        shrunk = self.boxes[child]
        self.nodes[ident] = ("contract", point, precond, shrunk, child)
        self._drop_floats(ident)
        return child

    def _exclude(self, ident: int, node: tuple) -> None:
        self.nodes[ident] = node
        self._drop_floats(ident)

    def _project(self, ident: int, passes: int, down, up, inner_lo, inner_hi, flo, fhi) -> int:
        """Record a projection node (``passes`` passes) onto the contracted box [down, up] (float
        lists, already widened a little); return the child.

        A float end strictly inside the parent's float box is the exact end; otherwise the parent's
        exact end is kept. ``flo``, ``fhi``: the child's float endpoints (tuples).
        """
        box = self.boxes[ident]
        new_lo = tuple(fmpq(*f.as_integer_ratio()) if inside else a for a, f, inside in zip(box.lo, down, inner_lo))
        new_hi = tuple(fmpq(*f.as_integer_ratio()) if inside else b for b, f, inside in zip(box.hi, up, inner_hi))
        child = self._new(Box._trusted(new_lo, new_hi), (flo, fhi))
        self.nodes[ident] = ("project", passes, self.boxes[child], child)
        self._drop_floats(ident)
        return child

    def _process_box(self, ident: int, box: Box, promising: bool, smear: list[float]):
        j = self._root_containing(box)
        if j is not None:
            self.nodes[ident] = ("root", j)
            return ()
        if promising:
            decided = self._try_krawczyk(ident, box)
            if decided is not None:
                return decided
        widths = box.widths()
        if max(widths) <= self.budget.min_width:
            self.nodes[ident] = ("undecided",)
            self.undecided.append(ident)
            return ()
        dims = self._split_dims(box, smear, widths)
        return self._multisect(ident, box, dims)

    def _split_dims(self, box: Box, smear: list[float], widths: list[fmpq] | None = None) -> list[int]:
        """The components to cut: the best two by smear (or width), so each level quadrisects a box.

        Cutting twice per visit halves the depth of the search and doubles the boxes per batch, which
        is what the vectorised screens are paid per call for.
        """
        if widths is None:
            widths = box.widths()
        top = max(smear) if smear else 0.0
        if self.bisection == "smear" and 0 < top < math.inf and all(map(math.isfinite, smear)):
            order = sorted(range(box.dim), key=lambda i: (-smear[i], i))
        else:
            order = sorted(range(box.dim), key=lambda i: (-widths[i], i))
        dims = [d for d in order if widths[d] > 0][: self.level_cuts]
        return dims or [box.widest()]

    def _cuts(self) -> int:
        """Components to cut per visit: more while the level holds few boxes (a level costs about the
        same for one box as for a hundred, so a small level is widened rather than repeated)."""
        for size, cuts in FEW_BOXES:
            if self.level_size <= size:
                return max(cuts, self.cuts)
        return self.cuts

    def _multisect(self, ident: int, box: Box, dims: list[int]) -> tuple[int, ...]:
        """Cut ``box`` at the midpoints of ``dims`` in turn; the inner nodes are recorded as splits.

        The parts are carried as endpoint tuples (exact, and outward floats derived from the parent's:
        exact when the cut is a float); only the final parts become boxes (an inner node is never
        screened itself)."""
        flo, fhi = self.floats[ident]
        frontier = [(ident, box.lo, box.hi, flo, fhi)]
        last = len(dims) - 1
        for step, dim in enumerate(dims):
            nxt = []
            for node, lo, hi, flo, fhi in frontier:
                a, b = lo[dim], hi[dim]
                at = dyadic_between(a, b)
                if not a < at < b:
                    raise BoxError(f"cut {at} not strictly inside component {dim} [{a}, {b}]", field="box")
                f = float(at)
                down, up = (f, f) if fmpq(*f.as_integer_ratio()) == at else outward_float_bounds(at, at)
                parts = ((lo, hi[:dim] + (at,) + hi[dim + 1:], flo, fhi[:dim] + (up,) + fhi[dim + 1:]),
                         (lo[:dim] + (at,) + lo[dim + 1:], hi, flo[:dim] + (down,) + flo[dim + 1:], fhi))
                ids = []
                for plo, phi, pflo, pfhi in parts:
                    if step == last:
                        child = self._new(Box._trusted(plo, phi), (pflo, pfhi))
                    else:
                        child = self.next_id
                        self.next_id += 1
                    ids.append(child)
                    nxt.append((child, plo, phi, pflo, pfhi))
                self.nodes[node] = ("split", dim, at, ids[0], ids[1])
            frontier = nxt
        return tuple(node for node, *_ in frontier)

    def _ktest(self, system, box: Box, point, precond, parameters, prec):
        """The Arb Krawczyk test, once per (box, point, preconditioner): the same data, the same verdict."""
        key = (_exact_key(box.lo), _exact_key(box.hi), _exact_key(point), tuple(map(_exact_key, precond)))
        hit = self.ktests.get(key)
        if hit is None:
            self.arb_tests += 1
            hit = self.ktests[key] = krawczyk_test(system, box, point, precond, parameters, prec)
        return hit

    def _root_containing(self, box: Box) -> int | None:
        for j, root in enumerate(self.roots):
            if root.box.contains(box):
                return j
        return None

    def _try_krawczyk(self, ident: int, box: Box):
        system = self.system
        y = list(box.dyadic_midpoint())
        jmid = float_systems(system).jacobian(np.array([float(v) for v in y]), np.array(self.pmid))
        inv = midpoint_inverse(jmid)
        if inv is None:
            return None
        precond = floats_to_fmpq_matrix(inv)
        outcome = self._ktest(system, box, y, precond, self.parameters, self.prec)
        if outcome.status is Status.EXCLUDED:
            self.nodes[ident] = ("contract", tuple(y), precond, box, None)
            return ()
        if outcome.status is Status.CERTIFIED:
            if any(r.alias_of is None and box.contains(r.enclosure) for r in self.roots):
                # a known root, certified again in this box: an alias whose enclosure is K(box),
                # widened a little for a checker with other rounding (no new root to certify)
                enclosure = widen_within(outcome.contracted, box, self.prec)
                if enclosure is not None and box.contains(enclosure):
                    j = self._register(box, enclosure, y, precond)
                    if j is not None and self.roots[j].box.contains(box):
                        self.nodes[ident] = ("root", j)
                        return ()
            j = self._register_certified_box(box, y, precond)
            if j is not None and self.roots[j].box.contains(box):  # (a known root may come back)
                self.nodes[ident] = ("root", j)
                return ()
        covered = self._cover_near_root(ident, box, y)
        if covered is not None:
            return covered
        if outcome.contracted is not None:
            # widened a little, so that a checker with other rounding still finds K ∩ B inside it
            shrunk = widen_within(outcome.contracted, box, self.prec)
            if shrunk is not None and shrunk != box and _shrinks(box, shrunk):
                child = self._new(shrunk)
                self.nodes[ident] = ("contract", tuple(y), precond, shrunk, child)
                return (child,)
        return None

    def _cover_near_root(self, ident: int, box: Box, y):
        """A root near the box: certify it in a Krawczyk box centred on it that covers the box.

        Roots on the faces of tiles (where bisection puts them, e.g. at exact dyadic poses) can never
        pass K(B) ⊂ int(B) for the tile itself; a centred cover can. A known root within a box width
        of the box's centre ``y`` is tried first with its own point and preconditioner (no Newton, no
        new certification); otherwise the root is certified from ``y`` (certify_root polishes it by
        Newton) and must lie within a box width of ``y``. Hints only: the cover passes its own
        Krawczyk test or is not used.
        """
        system = self.system
        scale = float(box.width())
        yf = [float(v) for v in y]
        known = self._known_near(yf, scale)
        if known is not None:
            point, precond, enclosure, fallback = known.point, known.preconditioner, known.enclosure, None
        else:
            root = certify_root(system, yf, self.parameters, self.prec, self.prec)
            if not root.certified or not all(abs(float(v) - c) <= scale for v, c in zip(root.point, yf)):
                return None
            xq = [to_fmpq(v) for v in root.point]
            # certified again, a known root whose Krawczyk box holds this point (the root there is
            # unique): its data for the cover test, no second root
            known = next((r for r in self.roots if r.alias_of is None and r.enclosure.contains_point(xq)), None) \
                or next((r for r in self.roots if r.alias_of is None and r.box.contains_point(xq)), None)
            if known is not None:
                point, precond, enclosure, fallback = known.point, known.preconditioner, known.enclosure, None
            else:
                point, precond, enclosure, fallback = root.point, root.preconditioner, root.enclosure, root.box
        cover = _centred_cover(box, point)
        test = self._ktest(system, cover, point, precond, self.parameters, self.prec) \
            if cover.contains_point(point) else None
        if test is not None and test.status is Status.CERTIFIED:
            j = self._register(cover, self._self_certified(enclosure, fallback, cover, point, precond),
                               point, precond)
        elif fallback is not None:
            j = self._register(fallback, enclosure, point, precond)
        else:
            return None
        if j is not None and self.roots[j].box.contains(box):
            self.nodes[ident] = ("root", j)
            return ()
        return None

    def _known_near(self, yf: list[float], scale: float) -> CertifiedRoot | None:
        """The known root (not an alias) nearest to ``yf`` in the max norm, if within ``scale`` (a hint)."""
        best, best_d = None, scale
        for r in self.roots:
            if r.alias_of is not None:
                continue
            d = max(abs(float(v) - c) for v, c in zip(r.point, yf))
            if d <= best_d:
                best, best_d = r, d
        return best

    def _self_certified(self, enclosure: Box, fallback: Box | None, box: Box, point, precond) -> Box:
        """An enclosure of the root of ``box`` that passes the Krawczyk test itself with this data.

        A tight enclosure found with another box proves nothing about ``box`` until it passes on its
        own; else the fallback (a box that passed with this data), else ``box`` itself.
        """
        for candidate in (enclosure, fallback):
            if candidate is not None and box.contains(candidate) and candidate.contains_point(point):
                test = self._ktest(self.system, candidate, point, precond, self.parameters, self.prec)
                if test.status is Status.CERTIFIED:
                    return candidate
        return box

    def _register_certified_box(self, box: Box, y, precond) -> int | None:
        """A box that passed Krawczyk: register it with a tight enclosure when one can be certified."""
        root = certify_root(self.system, [float(v) for v in y], self.parameters, self.prec, self.prec)
        if root.certified and box.contains(root.enclosure) and box.contains_point(root.point):
            test = self._ktest(self.system, box, root.point, root.preconditioner, self.parameters, self.prec)
            if test.status is Status.CERTIFIED:
                enclosure = self._self_certified(root.enclosure, root.box, box, root.point, root.preconditioner)
                return self._register(box, enclosure, root.point, root.preconditioner)
        return None  # no tight enclosure inside this box: a centred cover is tried next

    def _register(self, box: Box, enclosure: Box, point, precond) -> int | None:
        """Add a certified root (or an alias of a known one); return its index, None if ambiguous.

        ``enclosure`` lies in ``box`` and either contains K(box) or passes the Krawczyk test itself
        with the same data. A box that holds a known root's enclosure is registered as its alias (the
        checker verifies exactly that); an enclosure inside a known root's box is that root (its
        index is returned, nothing is added).
        """
        alias = None
        for j, known in enumerate(self.roots):
            if known.alias_of is not None:
                continue
            if box.contains(known.enclosure):  # the known root lies in this box: the same root
                alias = j
                break
            if known.box.contains(enclosure):  # this root lies in the known box: nothing new
                return j
            if known.enclosure.overlaps(enclosure):
                return None
        if self.domain.contains(enclosure):
            inside = True
        elif self.domain.is_disjoint(enclosure):
            inside = False
        else:
            self.reason = self.reason or "a certified root lies on the boundary of the domain"
            inside = True
        if alias is None:
            box = self._inflate(box, enclosure, point, precond)
        root = CertifiedRoot(box, enclosure, tuple(point), tuple(tuple(r) for r in precond), inside, alias)
        self.roots.append(root)
        return len(self.roots) - 1

    def _inflate(self, box: Box, enclosure: Box, point, precond) -> Box:
        """A larger Krawczyk box of the same root: the widest of the boxes centred on ``point`` with
        half-widths 2^-k of the domain's widths (k = 1, 2, ...) that contains ``box`` and passes the
        Krawczyk test with the root's point and preconditioner; ``box`` itself when none does. The
        float Krawczyk images of the candidates, by chunks (verify/solve/krawczyk_batch.py, with this
        point and preconditioner) pick the candidates, widest first; Arb decides (at most two
        tests). Every box inside the result is then a root leaf at once, so the search stops
        bisecting near the root much earlier.
        """
        n = self.n
        # the enclosure must then hold the root by its own Krawczyk test (it need not contain the
        # larger box's image): the checker accepts an enclosure either way
        if enclosure != box and not (enclosure.contains_point(point) and self._ktest(
                self.system, enclosure, point, precond, self.parameters, self.prec).status is Status.CERTIFIED):
            return box
        c = np.array([float(v) for v in point])
        bw = max(float(w) for w in box.widths())
        # 2^-k (exact), k = 1, 2, ...: only the candidates wider than the box (the others cannot hold it)
        scales = np.array([math.ldexp(1.0, -k) for k in range(1, 41)
                           if 2 * math.ldexp(float(self.domain_widths.max()), -k) > bw])
        if not len(scales):
            return box
        m = len(scales)
        half = self.domain_widths[None, :] * scales[:, None]
        with np.errstate(all="ignore"):
            lo = np.empty((m, n + len(self.plo)))
            hi = np.empty_like(lo)
            lo[:, :n], hi[:, :n] = c - half, c + half
            lo[:, n:], hi[:, n:] = self.plo, self.phi
        Y = np.array([[float(v) for v in row] for row in precond])
        tries = 0
        # the float images by chunks, widest first (each box's image does not depend on the others in its
        # batch): the same candidates in the same order as one batch of all, without the images of the
        # narrow ones when a wide one passes
        for start in range(0, m, INFLATE_CHUNK):
            rows = slice(start, min(m, start + INFLATE_CHUNK))
            clo, chi = lo[rows], hi[rows]
            size = len(clo)
            with np.errstate(all="ignore"):
                klo, khi, _ = krawczyk_images(self.projector, self.j_eval, clo, chi, np.broadcast_to(c, (size, n)),
                                              np.broadcast_to(Y, (size, n, n)), n)
                inside = (_all_row(np.isfinite(klo)) & _all_row(np.isfinite(khi))
                          & _all_row(klo > clo[:, :n]) & _all_row(khi < chi[:, :n]))
            for k in _nonzero(inside).tolist():
                candidate = Box._trusted(_exact_point(clo[k, :n]), _exact_point(chi[k, :n]))
                if not (candidate.contains(box) and candidate.contains_point(point)):
                    continue
                self.inflations += 1
                if self._ktest(self.system, candidate, point, precond, self.parameters, self.prec).status \
                        is Status.CERTIFIED:
                    return candidate
                tries += 1
                if tries == 2:
                    return box
        return box

    # the certificate tree --------------------------------------------------------------------
    def _preorder(self) -> list[tuple]:
        out: list[tuple] = []
        stack = [0]
        while stack:
            ident = stack.pop()
            node = self.nodes[ident]
            kind = node[0]
            if kind == "split":
                out.append(("split", node[1], node[2]))
                stack.append(node[4])
                stack.append(node[3])
            elif kind == "project":
                out.append(("project", node[1], node[2]))
                if node[3] is not None:
                    stack.append(node[3])
            elif kind == "contract":
                out.append(("contract", node[1], node[2], node[3]))
                if node[4] is None:
                    out.append(("exclude", -1))
                else:
                    stack.append(node[4])
            else:
                out.append(node)
        return out


_COMPILED: dict[tuple, tuple] = {}


def _exact_key(values) -> tuple:
    """A hashable key of exact values: an fmpq as its (numerator, denominator) (hashing an fmpq itself costs
    ~5 µs: it builds a Fraction), anything else (a float, a Fraction) as itself. Equal keys, equal values."""
    return tuple((v.p, v.q) if type(v) is fmpq else v for v in values)


def _compiled(system: PolySystem, blocks: bool = False):
    """The float evaluators of F and J and the projection contractor of ``system`` (by blocks of linear
    and other equations when ``blocks``), compiled once per system object (kept while the system lives)."""
    key = (id(system), blocks)
    hit = _COMPILED.get(key)
    if hit is not None and hit[0]() is system:
        return hit[1]
    names = len(system.names)
    runs = linear_runs(system.term_lists, system.nvars) if blocks else []
    projector = (BlockProjection(system.term_lists, system.nvars, names, runs) if len(runs) > 1
                 else ProjectionContractor(system.term_lists, system.nvars, names))
    value = (FloatIntervalEvaluator([t.as_pair() for t in system.term_lists], names), projector,
             FloatIntervalEvaluator([t.as_pair() for t in system.jacobian_term_lists], names))
    _COMPILED[key] = (weakref.ref(system, lambda _, k=key: _COMPILED.pop(k, None)), value)
    return value


def _centred_cover(box: Box, centre: Sequence[fmpq]) -> Box:
    """A box centred on ``centre`` that contains ``box`` with a quarter of margin (a root hint), and is
    never narrower than 2^-39 relative in any component."""
    lo, hi = [], []
    for a, b, c in zip(box.lo, box.hi, centre):
        # at least 2^-40 relative: a component contracted to a few ulps (e.g. r with r^2 = 3) leaves
        # the Krawczyk image no room to fit strictly inside
        d = max(max(abs(a - c), abs(b - c)) * fmpq(5, 4), fmpq(1, 2 ** 40) * (abs(c) + 1))
        lo.append(c - d)
        hi.append(c + d)
    return Box(tuple(lo), tuple(hi)).round_out(62)


def _shrinks(box: Box, shrunk: Box) -> bool:
    """Worth a contraction node: some component lost at least a fifth of its width."""
    return any(w2 <= w1 * fmpq(4, 5) for w1, w2 in zip(box.widths(), shrunk.widths()))


def _krawczyk_promising(jlo: np.ndarray, jhi: np.ndarray, with_inverses: bool = False):
    """Float heuristic: ||I - Y J(B)||_inf < 1 with Y = inv(mid J(B)), estimated as || |Y| rad J(B) ||_inf,
    for inverses of condition number (infinity norm) below 1e12; it only decides whether to try.

    It shapes the tree, so it is reproducible (verify/solve/hints.py): the inverses by
    ``batch_inverse_float``, products and row sums as elementwise operations summed in index order.
    ``with_inverses``: also return the inverses Y (m, n, n) and the mask of boxes where Y is usable
    (finite, condition number below 1e12)."""
    n = jlo.shape[1] if jlo.ndim == 3 else 0
    result = np.zeros(len(jlo), dtype=bool)
    inverses = np.zeros((len(jlo), n, n))
    usable = np.zeros(len(jlo), dtype=bool)
    with np.errstate(all="ignore"):
        mid = (jlo + jhi) / 2
        rad = (jhi - jlo) / 2
        finite = np.logical_and.reduce(np.isfinite(mid), axis=(1, 2)) & np.logical_and.reduce(np.isfinite(rad), axis=(1, 2))
        if finite.any():
            m = mid[finite]
            r = rad[finite]
            inv, ok = batch_inverse_float(m)
            absinv = np.abs(inv)
            cond = row_sums_float(np.abs(m)).max(axis=1) * row_sums_float(absinv).max(axis=1)
            product = absinv[:, :, 0, None] * r[:, None, 0, :]     # |Y| rad J, summed over k in order
            for k in range(1, n):
                product += absinv[:, :, k, None] * r[:, None, k, :]
            good = ok & (cond < 1e12) & np.logical_and.reduce(np.isfinite(inv), axis=(1, 2))
            norms = np.where(good, row_sums_float(product).max(axis=1), np.inf)
            where = _nonzero(finite)
            result[where] = norms < 1.0
            inverses[where] = np.where(good[:, None, None], inv, 0.0)
            usable[where] = good
    if with_inverses:
        return result, inverses, usable
    return result


def _nonzero(mask: np.ndarray) -> np.ndarray:
    """The indices where a 1-D mask is True (np.flatnonzero without its Python-level wrappers)."""
    return mask.nonzero()[0]


def _any_row(mask: np.ndarray) -> np.ndarray:
    """mask.any(axis=1) by the C-level reduction (numpy's .any/.all go through Python wrappers)."""
    return np.logical_or.reduce(mask, axis=1)


def _all_row(mask: np.ndarray) -> np.ndarray:
    """mask.all(axis=1) by the C-level reduction."""
    return np.logical_and.reduce(mask, axis=1)


def _exact_point(values: np.ndarray) -> tuple[fmpq, ...]:
    """Float coordinates as exact rationals (the point a certificate records)."""
    return tuple(fmpq(*v.as_integer_ratio()) for v in values.tolist())


def _point_inside(box: Box, point: Sequence[fmpq]) -> bool:
    """Closed containment of an exact point of the box's dimension (Box.contains_point without the
    conversions)."""
    return all(a <= x <= b for a, b, x in zip(box.lo, box.hi, point))


@in_round_to_nearest
def solve_all(system: PolySystem, domain: Box, parameters: Box | None = None, prec: int = 53,
              budget: Budget | None = None, batch: int = 1024, bisection: str = "smear",
              blocks: bool = False) -> SolveResult:
    """Find all roots of the square system in ``domain`` and prove there are no others (see module doc).

    ``bisection``: "smear" (the component j maximising max_i |dF_i/dx_j(B)| * width_j, the default)
    or "widest". ``parameters``: a box of parameter values; the result then holds for every value.
    ``blocks``: each projection pass is a Gauss-Seidel sweep over the runs of consecutive linear equations
    and of the others (verify/solve/projection_np.py BlockProjection; e.g. verify/robots/model.py
    gauss_seidel_order: a lifted system's circles, then its linear equations, within one pass). Fewer
    passes; each costs about 1.3 of a Jacobi pass (measured: benchmarks/bench_fk_paving.py).
    """
    system.require_square("solve_all")
    if bisection not in ("smear", "widest"):
        raise InputError(f"bisection must be 'smear' or 'widest', got {bisection!r}", field="bisection")
    check_prec(prec)
    if not isinstance(domain, Box) or domain.dim != system.nvars:
        raise BoxError(f"the domain must be a Box of {system.nvars} components", field="domain")
    for i, (a, b) in enumerate(domain.intervals()):
        if a == b:
            raise BoxError(f"component {i} of the domain is a single point [{a}, {b}]", field=f"domain[{i}]")
    if system.nparams and (not isinstance(parameters, Box) or parameters.dim != system.nparams):
        raise InputError(f"the system has parameters {system.parameters}: give a Box of {system.nparams} "
                         f"intervals, got {parameters!r}", field="parameters")
    if not system.nparams and parameters is not None and parameters.dim:
        raise InputError(f"the system has no parameters, but a parameter box of {parameters.dim} "
                         "intervals was given", field="parameters")
    return _Solver(system, domain, parameters, prec, budget or Budget(), batch, bisection, blocks).run()
