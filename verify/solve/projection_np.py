"""Projection contraction (a forward-backward step on expanded polynomials) over many boxes at once.

For an equation sum_k t_k(x) = 0 with terms t_k = c_k * x^a_k, every root x in a box B satisfies,
for each term k and each unknown v of exponent e in {1, 2} in t_k,

    v^e * r_kv(x) = -sum_{l != k} t_l(x),   r_kv = t_k / v^e,

so v^e lies in (-sum_{l != k} T_l(B)) / R_kv(B) whenever the enclosure R_kv(B) excludes 0, and v in
that interval (e = 1) or in the hull of its square roots of both signs met with B_v (e = 2).

One pass here applies this to every equation, term and unknown at once from the box at the start of
the pass (a Jacobi step: all term enclosures, their prefix and suffix products over a term's
factors, the sums of the other terms of each equation from prefix and suffix sums (doubling scans:
ceil(log2 T) rounded array sums for T terms), all (term, unknown) pairs, as arrays over all boxes),
and meets the projections of each unknown with the box. Every interval operation is
inclusion-isotone and rounded outward (one step to the next float after each IEEE operation in
round-to-nearest: verify/solve/outward_np.py), so every root of B lies in the contracted box, and an
empty result proves B root-free.

The certificate records the number of passes; the independent checker (certificates/check/
primitives.py, _Arith.project) repeats them equation by equation, updating the box after each
equation (a Gauss-Seidel step). Its result lies in ours: a Gauss-Seidel pass of a box lies in the
Jacobi pass of the same box (each equation sees a sub-box of the pass's start box, and every step
is inclusion-isotone), and by isotonicity k Gauss-Seidel passes lie in k Jacobi passes.

:class:`BlockProjection` runs a pass as a Gauss-Seidel sweep over blocks of consecutive equations
(a Jacobi step within each block, the box updated after each block), e.g. the linear equations of a
lifted system, then its quadratic ones: a leg vector contracted by its linear equations reaches its
circle within the same pass. The checker's pass still lies in it: blocks are runs of consecutive
equations in the system's (and the certificate's) order, so each equation the checker processes sees
a sub-box of the box the producer's block started from (induction over the blocks), and every step
is inclusion-isotone; k such passes contain the checker's k.

:meth:`ProjectionContractor.fixpoint` runs passes on each box while the previous pass still removed
a tenth of some component (at most ``max_passes``: ``MAX_PASSES``, the checker's limit, by default;
:func:`passes_for` gives ``SMALL_PASSES`` to a call of at most ``SMALL_LEVEL`` boxes: a pass costs about
the same for one box as for a hundred, and a level that small is typically the boxes near a root, which
the Krawczyk image contracts faster), and says how many passes each box used. Determinism: only
elementwise ufuncs, exact maxima/minima and fancy indexing, in a fixed order (verify/README.md).
"""

from __future__ import annotations

import numpy as np

from ..arith.interval_np import outward_float_bounds
from .outward_np import down, up

PASSES = 1          # the default of ``contract``
MAX_PASSES = 8      # the most passes one certificate node may record (the checker's limit)
PROGRESS = 0.9      # another pass while some component of the box shrank below this fraction
STRAGGLERS = 4      # ... and while at least 1/STRAGGLERS of the boxes still do
SMALL_LEVEL = 4     # a level of at most this many boxes (near a root, typically: Krawczyk contracts there)
SMALL_PASSES = 2    # ... runs at most this many passes

_INF = np.inf


def passes_for(boxes: int) -> int:
    """The most projection passes a branch-and-prune level of ``boxes`` boxes runs (module docstring)."""
    return SMALL_PASSES if boxes <= SMALL_LEVEL else MAX_PASSES


_up = up     # succ() of every element, in place (verify/solve/outward_np.py)


def _mul(a, b):
    """Outward product of stacked intervals (-lo, hi) on axis 0: a * b (broadcasting)."""
    x = a * b            # (lo_a lo_b, hi_a hi_b)
    y = a * b[::-1]      # (-lo_a hi_b, -hi_a lo_b)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    # 0 * inf is NaN: fmax/fmin skip it, the other endpoint products still bound the product
    np.fmax(np.fmax(y[0], y[1]), -np.fmin(x[0], x[1]), out=out[0])
    np.fmax(np.fmax(x[0], x[1]), -np.fmin(y[0], y[1]), out=out[1])
    return _up(out)


class ProjectionContractor:
    """The projection contraction of a square system's equations (unknowns first, then parameters)."""

    def __init__(self, term_lists, nvars: int, nnames: int):
        self.nvars = nvars
        self.nnames = nnames
        slots, coefs, eq_of, pos_of = [], [], [], []
        tmax = 1
        for i, poly in enumerate(term_lists):
            exps = [tuple(int(e) for e in row) for row in poly.exponents]
            tmax = max(tmax, len(exps))
            for k, (row, c) in enumerate(zip(exps, poly.coefficients)):
                slots.append([(v, e) for v, e in enumerate(row) if e])
                coefs.append(outward_float_bounds(c, c))
                eq_of.append(i)
                pos_of.append(k)
        self.nterms = len(slots)
        self.neqs = len(term_lists)
        self.tmax = tmax
        width = max([len(s) for s in slots] + [1])
        self.width = width
        self.degree = max([e for s in slots for _, e in s] + [1])
        # factor slot j of term t: name slot_name[t, j] to the power slot_exp[t, j] (power 0: the slot is 1)
        self.slot_name = np.zeros((self.nterms, width), dtype=np.int64)
        self.slot_exp = np.zeros((self.nterms, width), dtype=np.int64)
        for t, s in enumerate(slots):
            for j, (v, e) in enumerate(s):
                self.slot_name[t, j] = v
                self.slot_exp[t, j] = e
        self.slot_name_t = np.ascontiguousarray(self.slot_name.T)    # (width, nterms): the gather's layout
        self.slot_exp_t = np.ascontiguousarray(self.slot_exp.T)
        self.coef = np.array([[-a for a, _ in coefs], [b for _, b in coefs]]).reshape(2, -1, 1) \
            if coefs else np.zeros((2, 0, 1))
        exact = bool(coefs) and all(a == b for a, b in coefs)
        self.coef_abs = np.array([[abs(a)] for a, _ in coefs]) if exact else None
        self.coef_neg = np.array([[a < 0] for a, _ in coefs]) if exact else None
        self.eq_of = np.array(eq_of, dtype=np.int64)
        self.pos_of = np.array(pos_of, dtype=np.int64)
        self.flat = self.eq_of * tmax + self.pos_of
        counts = [0] * self.neqs
        for i in eq_of:
            counts[i] += 1
        pairs = [(t, j, v, e) for t, s in enumerate(slots) for j, (v, e) in enumerate(s)
                 if v < nvars and e in (1, 2) and counts[eq_of[t]] >= 2]
        self.npairs = len(pairs)
        self.pair_term = np.array([p[0] for p in pairs], dtype=np.int64)
        self.pair_slot = np.array([p[1] for p in pairs], dtype=np.int64)
        self.pair_var = np.array([p[2] for p in pairs], dtype=np.int64)
        self.pair_square = np.array([p[3] == 2 for p in pairs], dtype=bool)
        # per factor slot j holding pairs: (j, those pairs, their terms)
        self.slot_pairs = [(j, np.flatnonzero(self.pair_slot == j), self.pair_term[self.pair_slot == j])
                           for j in range(width) if (self.pair_slot == j).any()]
        self.any_square = bool(self.pair_square.any())
        # every pair's term c v^e with c an exact double (c != 0): its cofactor is the point c, (npairs, 1)
        self.point_cofactor = None
        if exact and pairs and all(len(slots[p[0]]) == 1 for p in pairs):
            cof = np.array([[coefs[p[0]][0]] for p in pairs])
            if np.all(cof != 0) and np.all(np.isfinite(cof)):
                self.point_cofactor = cof
        self.pair_eq = self.eq_of[self.pair_term]      # the equation and position of each pair's term
        self.pair_pos = self.pos_of[self.pair_term]
        groups = [[k for k, p in enumerate(pairs) if p[2] == v] for v in range(nvars)]
        gmax = max([len(g) for g in groups] + [1])
        # each unknown's pairs, padded with the sentinel row npairs (the whole line)
        self.groups = np.array([g + [self.npairs] * (gmax - len(g)) for g in groups], dtype=np.int64) \
            .reshape(nvars, gmax)

    # one Jacobi pass ------------------------------------------------------------------------
    def _powers(self, lo, hi):
        """Stacked enclosures of x_v^k, shape (degree + 1, nnames, 2, m); k = 0 is [1, 1]."""
        m = lo.shape[0]
        table = np.empty((self.degree + 1, self.nnames, 2, m))
        table[0, :, 0] = -1.0
        table[0, :, 1] = 1.0
        lo_t, hi_t = lo.T, hi.T
        table[1, :, 0] = -lo_t
        table[1, :, 1] = hi_t
        if self.degree < 2:
            return table
        if self.degree == 2:   # squares only: [min |x|^2 (0 if x holds 0), max |x|^2], the same bits as below
            a, b = np.abs(lo_t), np.abs(hi_t)
            small, big = np.fmin(a, b), np.fmax(a, b)
            zero = (lo_t <= 0) & (hi_t >= 0)
            table[2, :, 0] = -np.where(zero, 0.0, down(small * small))
            table[2, :, 1] = _up(big * big)
            return table
        a, b = np.abs(lo_t), np.abs(hi_t)
        ad, au, bd, bu = a.copy(), a.copy(), b.copy(), b.copy()
        zero = (lo_t <= 0) & (hi_t >= 0)
        pos = lo_t > 0
        for k in range(2, self.degree + 1):
            ad = down(ad * a)
            bd = down(bd * b)
            au = _up(au * a)
            bu = _up(bu * b)
            if k % 2:  # increasing: x^k = sign(x) |x|^k at the ends
                table[k, :, 0] = np.where(lo_t >= 0, -ad, au)
                table[k, :, 1] = np.where(hi_t >= 0, bu, -bd)
            else:      # |x|^k: its least magnitude is 0 when the interval holds 0
                table[k, :, 0] = -np.where(zero, 0.0, np.where(pos, ad, bd))
                table[k, :, 1] = np.fmax(au, bu)
        return table

    def _factors(self, lo, hi):
        """The factor enclosures (width, 2, nterms, m) and prefix products (coefficient first)."""
        table = self._powers(lo, hi)
        factors = table[self.slot_exp_t, self.slot_name_t].transpose(0, 2, 1, 3)   # (width, 2, nterms, m)
        prefix = [self.coef]     # (2, nterms, 1): every use broadcasts it over the boxes
        for j in range(self.width):
            if j == 0 and self.coef_abs is not None:
                # every coefficient an exact double c: c * [lo, hi] is |c| * (the ends, swapped when c < 0),
                # the products _mul would pick, one rounding each (the same bits)
                f = factors[0]
                prefix.append(_up(np.where(self.coef_neg, f[::-1], f) * self.coef_abs))
            else:
                prefix.append(_mul(prefix[-1], factors[j]))
        return factors, prefix

    def enclose(self, lo: np.ndarray, hi: np.ndarray):
        """Natural enclosures (flo, fhi), shape (m, neqs), of the equations over the boxes (m, nnames):
        the sum of the term enclosures in term order, every operation rounded outward."""
        m = lo.shape[0]
        with np.errstate(all="ignore"):
            _, prefix = self._factors(lo, hi)
            terms = prefix[-1]
            padded = np.zeros((2, self.neqs * self.tmax, m))
            padded[:, self.flat] = terms
            padded = padded.reshape(2, self.neqs, self.tmax, m)
            total = padded[:, :, 0].copy()
            for j in range(1, self.tmax):
                total = _up(total + padded[:, :, j])
            out_lo, out_hi = -total[0].T, total[1].T
            out_lo = np.where(np.isnan(out_lo), -_INF, out_lo)
            out_hi = np.where(np.isnan(out_hi), _INF, out_hi)
        return out_lo, out_hi

    evaluate = enclose  # the FloatIntervalEvaluator interface (natural enclosures of the equations)

    def _pass(self, lo, hi, first: bool = True):
        """One Jacobi pass: contracted (lo, hi) of the unknowns (m, nvars), the empty mask, and the mask
        (m, neqs) of equations whose natural enclosure (the term sum) over the box misses 0."""
        m = lo.shape[0]
        n = self.nvars
        factors, prefix = self._factors(lo, hi)
        terms = prefix[-1]
        suffix = [None] * (self.width + 1)
        suffix[self.width] = None   # the empty product
        for j in range(self.width - 1, 0, -1):
            suffix[j] = factors[j] if suffix[j + 1] is None else _mul(factors[j], suffix[j + 1])
        # the cofactor of each pair: the term without its factor v^e (the coefficient itself when every
        # pair's term is c v^e with c an exact double: no array of cofactors then)
        if self.point_cofactor is None:
            rest = np.empty((2, self.npairs, m))
            for j, rows, t in self.slot_pairs:
                before = prefix[j][:, t]
                rest[:, rows] = before if suffix[j + 1] is None else _mul(before, suffix[j + 1][:, t])
        # the sums of the terms before and after each term of its equation: inclusive prefix sums
        # P[i] = t_0 + ... + t_{i-1} (P[0] = 0) and suffix sums Q[i] = t_i + ... (Q[T] = 0) by doubling
        # steps (Hillis-Steele: ceil(log2 T) array sums instead of T - 1), every sum rounded up
        # Both run as one doubling over a stacked array: the suffix sums in reversed slot order are prefix
        # sums too (term k of an equation at reversed slot T - k: Q[k] is reversed slot T - k after the
        # steps, with the same additions, IEEE addition being commutative), so each step is one sum and
        # one step up for both.
        T = self.tmax
        # slots first (sums[slot, prefix or reversed suffix, -lo or hi, equation, box]): each doubling step
        # then reads and writes contiguous blocks
        sums = np.zeros((T + 1, 2, 2, self.neqs, m))
        terms_t = terms.transpose(1, 0, 2)                    # (nterms, 2, m)
        sums[self.pos_of + 1, 0, :, self.eq_of] = terms_t     # term k of equation i at slot k + 1
        sums[T - self.pos_of, 1, :, self.eq_of] = terms_t     # ... and at reversed slot T - k
        # (each sum stepped up by nextafter alone: a NaN, from inf - inf, is mapped to +inf by the _up of
        # ``others``, and a step from +inf or NaN stays +inf or NaN whatever is added, so the bits are
        # those of mapping it at every step; ``natural`` reads NaN and +inf alike: neither is < 0)
        head = sums[1:]
        d = 1
        while d < T:
            step = head[d:] + head[:-d]
            np.nextafter(step, _INF, out=head[d:])
            d *= 2
        others = sums[self.pair_pos, 0, :, self.pair_eq] + sums[T - 1 - self.pair_pos, 1, :, self.pair_eq]
        others = _up(others.transpose(1, 0, 2))               # (2, npairs, m): P[pos] + Q[pos + 1]
        # q = -(others) / rest, for a cofactor excluding 0 (and both finite)
        if self.point_cofactor is not None:
            # the cofactor a point c != 0 (r0 = -c, r1 = c below): x / (-c) = -(x / c) exactly in
            # round-to-nearest, so of the four quotients two are the others negated, and
            # max(-a, b, c, -d) = max(n0 / c, -(n1 / c)), max(a, -b, -c, d) = max(-(n0 / c), n1 / c): the same bits
            usable = np.isfinite(others[0]) & np.isfinite(others[1])
            b = others[1] / self.point_cofactor
            d = others[0] / self.point_cofactor
            q_neg_lo = _up(np.fmax(b, -d))
            q_hi = _up(np.fmax(-b, d))
        else:
            neg_lo, hi_r = rest[0], rest[1]
            usable = ((neg_lo < 0) | (hi_r < 0)) & np.isfinite(neg_lo) & np.isfinite(hi_r)
            usable &= np.isfinite(others[0]) & np.isfinite(others[1])
            r0 = np.where(usable, neg_lo, -1.0)
            r1 = np.where(usable, hi_r, 1.0)
            n0 = np.where(usable, others[1], 0.0)   # -(others) stacked: (-lo, hi) = (hi_o, -lo_o)
            n1 = np.where(usable, others[0], 0.0)
            # lo_N = -n0, hi_N = n1, lo_R = -r0, hi_R = r1: quotients n0/r0, -n0/r1, -n1/r0, n1/r1
            a, b, c, d = n0 / r0, n0 / r1, n1 / r0, n1 / r1
            q_neg_lo = _up(np.fmax(np.fmax(-a, b), np.fmax(c, -d)))
            q_hi = _up(np.fmax(np.fmax(a, -b), np.fmax(-c, d)))
        q_lo = -q_neg_lo
        v = self.pair_var
        vlo, vhi = lo[:, v].T, hi[:, v].T                         # (npairs, m)
        if self.any_square:
            sq = self.pair_square[:, None]
            with np.errstate(invalid="ignore"):
                r = _up(np.sqrt(np.fmax(q_hi, 0.0)))
                s = np.fmax(down(np.sqrt(np.fmax(q_lo, 0.0))), 0.0)
            plo, phi = np.fmax(vlo, s), np.fmin(vhi, r)
            nlo, nhi = np.fmax(vlo, -r), np.fmin(vhi, -s)
            pos, neg = plo <= phi, nlo <= nhi
            s_lo = np.where(neg, nlo, np.where(pos, plo, _INF))
            s_hi = np.where(pos, phi, np.where(neg, nhi, -_INF))
            none = q_hi < 0
            s_lo = np.where(none, _INF, s_lo)
            s_hi = np.where(none, -_INF, s_hi)
            q_lo = np.where(sq, s_lo, q_lo)
            q_hi = np.where(sq, s_hi, q_hi)
        ext_lo = np.empty((self.npairs + 1, m))
        ext_hi = np.empty((self.npairs + 1, m))
        ext_lo[-1], ext_hi[-1] = -_INF, _INF
        ext_lo[:-1] = np.where(usable, q_lo, -_INF)
        ext_hi[:-1] = np.where(usable, q_hi, _INF)
        # NaN (never expected from finite data) is skipped by fmax/fmin: no contraction from it
        new_lo = np.fmax(lo[:, :n], np.fmax.reduce(ext_lo[self.groups], axis=1).T)
        new_hi = np.fmin(hi[:, :n], np.fmin.reduce(ext_hi[self.groups], axis=1).T)
        empty = (new_lo > new_hi).any(axis=1)
        # the natural enclosure of each equation over the box: the sum of all its terms
        total = sums[T, 0]                                                      # (2, neqs, m): P[T]
        natural = ((total[0] < 0) | (total[1] < 0)).T                            # (m, neqs): misses 0
        return new_lo, new_hi, empty, natural

    # public ---------------------------------------------------------------------------------
    def contract(self, lo: np.ndarray, hi: np.ndarray, passes: int = PASSES):
        """Contracted (lo, hi) after ``passes`` passes and a mask of boxes proven empty; inputs
        (nboxes, nnames) are not changed."""
        lo, hi = lo.copy(), hi.copy()
        empty = np.zeros(len(lo), dtype=bool)
        if len(lo) == 0 or self.npairs == 0:
            return lo, hi, empty
        n = self.nvars
        with np.errstate(all="ignore"):
            for _ in range(passes):
                new_lo, new_hi, gone, _ = self._pass(lo, hi, False)
                empty |= gone
                keep = ~empty
                lo[keep, :n] = new_lo[keep]
                hi[keep, :n] = new_hi[keep]
        return lo, hi, empty

    def fixpoint(self, lo: np.ndarray, hi: np.ndarray, max_passes: int = MAX_PASSES, progress: float = PROGRESS):
        """Passes until no component of a box shrank below ``progress`` of its width in the last pass.

        Returns (lo, hi, empty, passes, calls, natural): the contracted boxes (an empty box keeps
        the box before its last pass), the mask of boxes proven empty, the passes each box used
        (>= 1), the number of box-passes computed, and the mask (m, neqs) of equations whose natural
        enclosure (the sum of the term enclosures of the first pass) over the given box misses 0.
        The result of box k is exactly ``contract(.., passes[k])``.
        """
        lo, hi = lo.copy(), hi.copy()
        m = len(lo)
        empty = np.zeros(m, dtype=bool)
        used = np.zeros(m, dtype=np.int64)
        if m == 0 or self.npairs == 0:
            return lo, hi, empty, np.ones(m, dtype=np.int64), 0, None
        n = self.nvars
        active = np.arange(m)
        calls = 0
        natural = None
        with np.errstate(all="ignore"):
            for _ in range(max_passes):
                alo, ahi = lo[active], hi[active]
                new_lo, new_hi, gone, first = self._pass(alo, ahi, natural is None)
                if natural is None:
                    natural = first
                calls += len(active)
                used[active] += 1
                empty[active[gone]] = True
                old = ahi[:, :n] - alo[:, :n]
                moved = ((new_hi - new_lo) < progress * old).any(axis=1) & ~gone
                keep = active[~gone]
                lo[keep, :n] = new_lo[~gone]
                hi[keep, :n] = new_hi[~gone]
                active = active[moved]
                # a pass costs about the same for one box as for the batch: stop when few still move
                if len(active) * STRAGGLERS < m:
                    break
        return lo, hi, empty, np.maximum(used, 1), calls, natural


def _is_linear(poly) -> bool:
    """Every term a constant or a coefficient times one name (unknown or parameter) to the power 1."""
    return all(sum(int(e) for e in row) <= 1 for row in poly.exponents)


def linear_runs(term_lists, nvars: int) -> list[tuple[int, int]]:
    """The maximal runs [a, b) of consecutive equations that are all linear (every term a constant or a
    coefficient times one unknown or parameter), or all not."""
    kinds = [_is_linear(poly) for poly in term_lists]
    runs: list[tuple[int, int]] = []
    for i, kind in enumerate(kinds):
        if runs and kinds[runs[-1][0]] == kind:
            runs[-1] = (runs[-1][0], i + 1)
        else:
            runs.append((i, i + 1))
    return runs


class LinearProjection:
    """The projection contraction of linear equations sum_k a_k v_k + a_0 = 0 (v_k unknowns or parameters),
    one Jacobi step at a time: the same contraction as :class:`ProjectionContractor` (for each term with an
    unknown v, v in -(sum of the other terms) / a_k, met with the box), in fewer array operations.

    The term enclosures T_k = A_k V_k (A_k the outward float enclosure of a_k) are summed over each
    equation in a fixed pairwise order, every sum rounded up in the stacked form (-lo, hi), giving S with
    S_lo <= sum_k T_k,lo and S_hi >= sum_k T_k,hi (real sums of the computed ends). Then the sum of the
    terms other than k has the ends sum_{l != k} T_l,lo >= S_lo - T_k,lo and sum_{l != k} T_l,hi
    <= S_hi - T_k,hi (subtraction of the same end, not interval subtraction), rounded outward: an
    enclosure of the other terms' sum, so each quotient encloses the exact projection. Only elementwise
    ufuncs and exact minima/maxima in a fixed order (the same bits everywhere)."""

    def __init__(self, term_lists, nvars: int, nnames: int):
        self.nvars, self.nnames = nvars, nnames
        self.neqs = len(term_lists)
        width = nnames + 1                                   # the names, then the constant 1
        alo = np.zeros((self.neqs, width))
        ahi = np.zeros((self.neqs, width))
        present = np.zeros((self.neqs, width), dtype=bool)
        for i, poly in enumerate(term_lists):
            if not _is_linear(poly):
                raise ValueError(f"equation {i} is not linear")
            for row, c in zip(poly.exponents, poly.coefficients):
                k = next((v for v, e in enumerate(row) if int(e)), nnames)
                alo[i, k], ahi[i, k] = outward_float_bounds(c, c)
                present[i, k] = True
        self.width = 1 << (width - 1).bit_length()            # padded to a power of two for the sums
        self.coef = np.zeros((2, self.neqs, self.width))
        self.coef[0, :, :width] = -alo
        self.coef[1, :, :width] = ahi
        # a term with an unknown whose coefficient enclosure excludes 0 (always: a_k != 0), in an equation
        # of two terms or more, projects onto that unknown
        self.usable = present[:, :nvars] & ((alo[:, :nvars] > 0) | (ahi[:, :nvars] < 0)) \
            & (np.count_nonzero(present, axis=1) >= 2)[:, None]
        self.npairs = int(np.count_nonzero(self.usable))
        r = self.coef[:, :, :nvars]
        self.r0 = np.where(self.usable, r[0], -1.0)            # -lo of the coefficient
        self.r1 = np.where(self.usable, r[1], 1.0)             # hi

    def _terms(self, lo, hi):
        """Stacked term enclosures (2, m, neqs, width) and their sums (2, m, neqs)."""
        m = lo.shape[0]
        x = np.zeros((2, m, 1, self.width))
        x[0, :, 0, :self.nnames] = -lo
        x[1, :, 0, :self.nnames] = hi
        x[0, :, 0, self.nnames] = -1.0
        x[1, :, 0, self.nnames] = 1.0
        terms = _mul(self.coef[:, None], x)      # absent terms: [0, 0] times a finite end is [0, 0]
        total = terms
        h = self.width
        while h > 1:
            h //= 2
            total = _up(total[..., :h] + total[..., h:2 * h])
        return terms, total[..., 0]

    def enclose(self, lo, hi):
        """Natural enclosures (flo, fhi), shape (m, neqs)."""
        with np.errstate(all="ignore"):
            _, total = self._terms(lo, hi)
            out_lo = np.where(np.isnan(total[0]), -_INF, -total[0])
            out_hi = np.where(np.isnan(total[1]), _INF, total[1])
        return out_lo, out_hi

    evaluate = enclose

    def _pass(self, lo, hi, first: bool = True):
        n = self.nvars
        terms, total = self._terms(lo, hi)
        t = terms[..., :n]
        others = _up(total[..., None] - t)                    # (-lo, hi) of the sum of the other terms
        usable = self.usable & np.isfinite(others[0]) & np.isfinite(others[1])
        n0, n1 = others[1], others[0]                         # -(others) stacked: (hi_o, -lo_o)
        r0, r1 = self.r0, self.r1
        a, b, c, d = n0 / r0, n0 / r1, n1 / r0, n1 / r1
        q_neg_lo = _up(np.fmax(np.fmax(-a, b), np.fmax(c, -d)))
        q_hi = _up(np.fmax(np.fmax(a, -b), np.fmax(-c, d)))
        q_neg_lo = np.where(usable, q_neg_lo, _INF)
        q_hi = np.where(usable, q_hi, _INF)
        new_lo = np.fmax(lo[:, :n], -np.fmin.reduce(q_neg_lo, axis=1))
        new_hi = np.fmin(hi[:, :n], np.fmin.reduce(q_hi, axis=1))
        empty = (new_lo > new_hi).any(axis=1)
        natural = (total[0] < 0) | (total[1] < 0)             # (m, neqs): the term sum misses 0
        return new_lo, new_hi, empty, natural


class BlockProjection(ProjectionContractor):
    """The projection contraction with a pass that is a Gauss-Seidel sweep over ``blocks`` (runs [a, b) of
    consecutive equations covering them in order; module docstring): one Jacobi step per block, the box
    updated after each. The natural enclosures of a first pass are all over the box given (the blocks
    after the first are evaluated on it once more), so an ``exclude`` node is checked on that box."""

    def __init__(self, term_lists, nvars: int, nnames: int, blocks):
        super().__init__(term_lists, nvars, nnames)
        term_lists = list(term_lists)
        if [a for a, _ in blocks] != [0] + [b for _, b in blocks[:-1]] or blocks[-1][1] != len(term_lists):
            raise ValueError(f"the blocks {blocks} are not consecutive runs covering the {len(term_lists)} equations")
        self.blocks = [(a, b, (LinearProjection if all(map(_is_linear, term_lists[a:b])) else ProjectionContractor)(
            term_lists[a:b], nvars, nnames)) for a, b in blocks]

    def _pass(self, lo, hi, first: bool = True):
        n = self.nvars
        m = lo.shape[0]
        cur_lo, cur_hi = lo.copy(), hi.copy()
        empty = np.zeros(m, dtype=bool)
        natural = np.zeros((m, self.neqs), dtype=bool) if first else None
        for k, (a, b, part) in enumerate(self.blocks):
            if part.npairs == 0:
                if first:
                    flo, fhi = part.enclose(lo, hi)
                    natural[:, a:b] = (flo > 0) | (fhi < 0)
                continue
            new_lo, new_hi, gone, nat = part._pass(cur_lo, cur_hi)
            if first:
                if k == 0:
                    natural[:, a:b] = nat
                elif not isinstance(part, LinearProjection):   # over the box given, not the contracted one
                    flo, fhi = part.enclose(lo, hi)
                    natural[:, a:b] = (flo > 0) | (fhi < 0)
                # (a linear equation whose term sum misses 0 empties the box in its own projection: the
                # natural enclosure of a later linear block is not needed)
            empty |= gone
            # a box proven empty may be inverted here: it stays empty, whatever the blocks after compute
            cur_lo[:, :n] = new_lo
            cur_hi[:, :n] = new_hi
        return cur_lo[:, :n], cur_hi[:, :n], empty, natural
