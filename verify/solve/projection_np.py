"""Projection contraction (a forward-backward step on expanded polynomials) over many boxes at once.

For an equation sum_k t_k(x) = 0 with terms t_k = c_k * x^a_k, every root x in a box B satisfies,
for each term k and each unknown v of exponent e in {1, 2} in t_k,

    v^e * r_kv(x) = -sum_{l != k} t_l(x),   r_kv = t_k / v^e,

so v^e lies in (-sum_{l != k} T_l(B)) / R_kv(B) whenever the enclosure R_kv(B) excludes 0, and v in
that interval (e = 1) or in the hull of its square roots of both signs met with B_v (e = 2). Applied
equation by equation, term by term (the sums of the other terms from prefix and suffix sums of the
term enclosures at the start of the equation), for ``passes`` rounds. Every interval operation is
inclusion-isotone and rounded outward (``numpy.nextafter``), so every root of B lies in the
contracted box, and an empty result proves B root-free. A checker that repeats the same steps with
tighter arithmetic gets a subset of the producer's box (certificates/check/primitives.py, _Arith.project).
"""

from __future__ import annotations

import numpy as np

from ..arith.interval_np import outward_float_bounds

PASSES = 1


_NEG, _POS = -np.inf, np.inf


def _nan_to(x, value):
    """NaN (an undefined endpoint: inf - inf, or 0 * inf everywhere) becomes the unbounded end."""
    x[x != x] = value
    return x


def _down(x):
    return np.nextafter(x, _NEG)


def _up(x):
    return np.nextafter(x, _POS)


def _mul(alo, ahi, blo, bhi):
    """Outward-rounded interval product; 0 * inf products are skipped by fmin/fmax (sound: the
    other endpoint products bound the set), and an all-NaN result becomes the whole line."""
    p1, p2, p3, p4 = alo * blo, alo * bhi, ahi * blo, ahi * bhi
    lo = np.fmin(np.fmin(p1, p2), np.fmin(p3, p4))
    hi = np.fmax(np.fmax(p1, p2), np.fmax(p3, p4))
    return _down(_nan_to(lo, _NEG)), _up(_nan_to(hi, _POS))


def _add(alo, ahi, blo, bhi):
    lo, hi = np.add(alo, blo), np.add(ahi, bhi)  # inf - inf = nan: the whole line
    return _down(_nan_to(lo, _NEG)), _up(_nan_to(hi, _POS))


def _pow(lo, hi, e):
    """Outward enclosure of x**e over [lo, hi] (even powers from the end magnitudes, >= 0)."""
    if e == 1:
        return lo, hi
    if e % 2 == 0:
        a, b = np.abs(lo), np.abs(hi)
        small = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(a, b))
        big = np.maximum(a, b)
        plo, phi = small, big
        for _ in range(e - 1):
            plo, phi = _down(plo * small), _up(phi * big)
        return np.maximum(plo, 0.0), phi
    plo, phi = lo, hi
    for _ in range(e - 1):
        plo, phi = _mul(plo, phi, lo, hi)
    return plo, phi


def _div(alo, ahi, blo, bhi):
    """a / b for b not containing 0 (caller masks the others)."""
    q1, q2, q3, q4 = alo / blo, alo / bhi, ahi / blo, ahi / bhi
    lo = np.fmin(np.fmin(q1, q2), np.fmin(q3, q4))
    hi = np.fmax(np.fmax(q1, q2), np.fmax(q3, q4))
    return _down(_nan_to(lo, _NEG)), _up(_nan_to(hi, _POS))


class ProjectionContractor:
    """The projection contraction of a square system's equations (unknowns first, then parameters).

    Within one equation every projection uses the term enclosures at the start of the equation (all
    terms and all (term, unknown) pairs at once, as arrays), and the projections of one unknown are
    intersected; the box is updated after each equation.
    """

    def __init__(self, term_lists, nvars: int, nnames: int):
        self.nvars = nvars
        self.nnames = nnames
        self.equations = []
        for poly in term_lists:
            exps = np.array(poly.exponents, dtype=np.int64).reshape(-1, nnames)
            brackets = [outward_float_bounds(c, c) for c in poly.coefficients]
            clo = np.array([b[0] for b in brackets]).reshape(-1, 1)
            chi = np.array([b[1] for b in brackets]).reshape(-1, 1)
            used = [v for v in range(nnames) if exps[:, v].any()]
            pairs = [(k, v) for k in range(len(exps)) for v in range(nvars) if exps[k, v] in (1, 2)]
            self.equations.append((exps, clo, chi, used, pairs))

    def contract(self, lo: np.ndarray, hi: np.ndarray, passes: int = PASSES):
        """Contracted (lo, hi) and a mask of boxes proven empty; inputs (nboxes, nnames) are not changed."""
        lo, hi = lo.copy(), hi.copy()
        empty = np.zeros(len(lo), dtype=bool)
        if len(lo) == 0:
            return lo, hi, empty
        with np.errstate(all="ignore"):  # overflow, inf - inf and 0 * inf are handled as values
            for _ in range(passes):
                for equation in self.equations:
                    self._equation(*equation, lo, hi, empty)
        return lo, hi, empty

    def _equation(self, exps, clo, chi, used, pairs, lo, hi, empty):
        nterms = len(exps)
        if nterms < 2 or not pairs:
            return
        m = len(lo)
        ones = np.ones((nterms, m))
        # factor enclosures f[u] (nterms, m) of each used name, prefix/suffix products over the names
        factors = []
        for v in used:
            flo, fhi = ones.copy(), ones.copy()
            for e in set(int(x) for x in exps[:, v]) - {0}:
                plo, phi = _pow(lo[:, v], hi[:, v], e)
                rows = exps[:, v] == e
                flo[rows], fhi[rows] = plo, phi
            factors.append((flo, fhi))
        before = [(np.broadcast_to(clo, (nterms, m)), np.broadcast_to(chi, (nterms, m)))]
        for flo, fhi in factors:
            before.append(_mul(*before[-1], flo, fhi))
        after = [(ones, ones)]
        for flo, fhi in reversed(factors):
            after.append(_mul(*after[-1], flo, fhi))
        after.reverse()
        tlo, thi = before[-1]
        # the sum of the other terms, from prefix and suffix sums over the terms
        zero = np.zeros(m)
        slo, shi = [zero], [zero]
        for k in range(nterms - 1):
            a, b = _add(slo[-1], shi[-1], tlo[k], thi[k])
            slo.append(a)
            shi.append(b)
        rlo, rhi = [zero], [zero]
        for k in range(nterms - 1, 0, -1):
            a, b = _add(rlo[-1], rhi[-1], tlo[k], thi[k])
            rlo.append(a)
            rhi.append(b)
        rlo.reverse()
        rhi.reverse()
        ks = np.array([k for k, _ in pairs])
        vs = np.array([v for _, v in pairs])
        pos = np.array([used.index(v) for v in vs])
        squared = exps[ks, vs] == 2
        blo = np.stack([b[0] for b in before])  # (nused + 1, nterms, m)
        bhi = np.stack([b[1] for b in before])
        alo = np.stack([a[0] for a in after])
        ahi = np.stack([a[1] for a in after])
        # the rest of term k without v: prefix (names before v) * suffix (names after v), all pairs at once
        qlo_r, qhi_r = _mul(blo[pos, ks], bhi[pos, ks], alo[pos + 1, ks], ahi[pos + 1, ks])
        usable = (qlo_r > 0) | (qhi_r < 0)
        olo, ohi = _add(np.stack(slo)[ks], np.stack(shi)[ks], np.stack(rlo)[ks], np.stack(rhi)[ks])
        qlo, qhi = _div(-ohi, -olo, np.where(usable, qlo_r, 1.0), np.where(usable, qhi_r, 1.0))
        sq_lo, sq_hi = _square_preimage(qlo, qhi, lo[:, vs].T, hi[:, vs].T)
        plo = np.where(usable, np.where(squared[:, None], sq_lo, qlo), -np.inf)
        phi = np.where(usable, np.where(squared[:, None], sq_hi, qhi), np.inf)
        for v in np.unique(vs):
            rows = vs == v
            new_lo = np.maximum(lo[:, v], plo[rows].max(axis=0))
            new_hi = np.minimum(hi[:, v], phi[rows].min(axis=0))
            gone = new_lo > new_hi
            empty |= gone
            lo[:, v] = np.where(gone, lo[:, v], new_lo)
            hi[:, v] = np.where(gone, hi[:, v], new_hi)


def _square_preimage(qlo, qhi, lo, hi):
    """The hull of {v in [lo, hi] : v^2 in [qlo, qhi]} (empty as lo > hi)."""
    with np.errstate(all="ignore"):
        r = _up(np.sqrt(np.maximum(qhi, 0.0)))
        s = _down(np.sqrt(np.maximum(qlo, 0.0)))
    s = np.maximum(s, 0.0)
    none = qhi < 0
    # the positive branch [s, r] and the negative branch [-r, -s], each met with [lo, hi]
    plo, phi = np.maximum(lo, s), np.minimum(hi, r)
    nlo, nhi = np.maximum(lo, -r), np.minimum(hi, -s)
    pos = plo <= phi
    neg = nlo <= nhi
    new_lo = np.where(neg, nlo, np.where(pos, plo, np.inf))
    new_hi = np.where(pos, phi, np.where(neg, nhi, -np.inf))
    new_lo = np.where(none, np.inf, new_lo)
    new_hi = np.where(none, -np.inf, new_hi)
    return new_lo, new_hi
