"""Polynomial systems compiled once into array programs, and the Krawczyk operator over many boxes at once,
in float64 midpoint-radius arithmetic with rigorous error bounds under round-to-nearest.

A square system F(x, p) (verify.arith.polynomial.PolySystem) is compiled into

- a *monomial program*: the distinct monomials of F and of its Jacobian J as chains of factors
  x_v^e, each factor taken from a table of powers (repeated products), evaluated for a whole batch of
  boxes by one elementwise product per factor position;
- *coefficient matrices* of F and of J in coordinate form (row, monomial, coefficient): each
  polynomial is coefficient row x monomial vector, the sum taken by ``np.bincount`` (a sequential
  loop in input order, i.e. in the order of the terms: the same bits on every CPU).

Nothing here uses BLAS, ``@``, ``np.dot``/``einsum``/``np.sum`` or a transcendental function: every
value is produced by IEEE-754 elementwise operations (correctly rounded, one rounding each, no FMA in
numpy's ufuncs) in a fixed order, so every result is bit-reproducible (verify/README.md,
"Reproducible certificates").

Intervals are midpoint-radius pairs <m, r> = [m - r, m + r] with float m and r >= 0. Every operation
computes a float midpoint in round-to-nearest and a radius that *provably* covers the exact result
plus the rounding error of the midpoint. The bounds (u = 2^-53 the unit roundoff, eta = 2^-1074 the
smallest subnormal, gamma_k = k u / (1 - k u); Higham, *Accuracy and Stability of Numerical
Algorithms*, 2nd ed., Lemma 3.1 and eq. (3.5); Rump, "Fast interval matrix multiplication",
Numer. Algorithms 61 (2012), sec. 2 -- midpoint-radius products with the rounding error of the
midpoint product bounded in round-to-nearest):

(B1) Nonnegative sums. If a value s >= 0 is computed from nonnegative floats by a chain of at most D
     rounded additions and multiplications, each result of an operation on the exact values is at
     most (1 + u) times the computed one, plus eta / 2 for a multiplication that underflows, so the
     exact value is <= s (1 + u)^D + (number of multiplications) eta. ``_up(s, D, N)`` returns
     fl(fl(s * phi_D) + nu_N) with phi_D = 1 + (D + 3) 2^-52 >= (1 + u)^(D + 2) and
     nu_N = (N + 1) 2^-900 >= 4 (N + 1) eta: an upper bound of every such exact value (the two
     final roundings are the two extra powers of 1 + u).
(B2) Products. <a, alpha> <b, beta> lies in <ab, |a| beta + alpha (|b| + beta)> (exact), and
     |fl(ab) - ab| <= 2 u |fl(ab)| + eta / 2; so c = fl(ab) and
     r = _up(|a| beta + alpha (|b| + beta) + 2u |c|, 4) enclose the product.
(B3) Point matrix x interval vector, sum_k A_ik <b_k, beta_k> over K_i terms (also: a coefficient row
     x the monomial vector): m_i = fl(sum_k A_ik b_k) sequentially; the dot-product bound
     |m_i - sum_k A_ik b_k| <= gamma_K sum_k |A_ik b_k| + K eta, and gamma_K <= (K + 1) u =: g for
     K < 2^26, give the radius _up(sum_k |A_ik| (beta_k + g |b_k|), K + 4). An inexact coefficient
     <c, rho> (a rational bracketed by floats) adds rho (|b_k| + beta_k) to the summand.
(B4) The Krawczyk image, K(X) = y - Y F(y) + (I - Y J(X)) (X - y) with X inside <y, rho>:
     y - Y F(y) is (B3) with one subtraction (|fl(y - a) - (y - a)| <= 2u|fl(y - a)| + eta/2), and
     (I - Y J(X)) (X - y) lies in <0, |C| rho> with |C|_ij >= |delta_ij - fl(sum_k Y_ik J_kj)| (1 + 2u)
     + sum_k |Y_ik| (rad J_kj + g |mid J_kj|) (each term is (B3); a midpoint-radius matrix times an
     interval vector symmetric about 0 is exact: <c, gamma> <0, rho> = <0, (|c| + gamma) rho>);
     the radius part splits as |Y| ((rad J + g |mid J|) rho), two matrix-vector products, so only
     the midpoint Y mid(J) needs a matrix product (over J's structural non-zeros).
(B5) F at an exact float point y (what the Krawczyk operator needs) is evaluated almost exactly, so
     that K(X) is not widened by gamma_K sum |terms|: monomials as double-doubles (Dekker's
     two-product with Veltkamp's splitting, no FMA), coefficients as double-doubles c = c_hi + c_lo
     +- rho2, each term c_hi m_hi as an exact two-product p + e plus small rounded parts, the p's
     summed without error by Rump-Ogita-Oishi's extraction against a power of 2 sigma >= 2 sum |p|
     (``_Coefficients.apply_exact_point``); the radius is about 2u |F(y)| + u^2 sum |terms|.

Monomials are evaluated through a product tree: a monomial of degree d >= 2 is the product of its
first ceil(d/2) factors and the rest, so one elementwise product per tree level serves every
monomial of that level (one level for a quadratic system's F, none for its Jacobian).

Fewer, larger array operations, the same bits: gathers by ``np.take`` (``x[:, idx]`` comes out
column-major and every later reshape would copy it); independent sums of one image (Y mid F(y), its
radius, |mid C| rho, (rad J + g |mid J|) rho; the three sums of (B5)) in ONE ``np.bincount`` over
stacked weights with each block's buckets offset -- every bucket still adds its own terms in their
order, so each sum is bit for bit what its own call gave; a large batch of boxes in chunks that stay
in cache (a box's image does not depend on the others); the one-matrix Gauss-Jordan inverse without
row exchanges (a permutation list records them; the same operations on the same rows).

Non-finite values propagate (inf or NaN) and read as "undecided", never as a finite wrong bound.
The tests (tests/unit/test_compiled_np.py, tests/properties/test_compiled_np_properties.py) compare
the enclosures with Arb at 256 bits and the products with exact rationals.

The float engine assumes round-to-nearest: the public entry points check it (verify.arith.fpmode)
and switch to it for the duration of the call (codac switches the process to upward rounding).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ..errors import BoxError
from .fpmode import is_round_to_nearest, round_to_nearest

__all__ = ["CompiledSystem", "compiled", "point_matrix_times_interval", "up_bound", "midrad_mul",
           "two_product", "KrawczykBatch", "inverse_gauss_jordan", "inverse_gauss_jordan_batch", "matvec",
           "matvec_batch"]

U = 2.0 ** -53            # unit roundoff of binary64, round-to-nearest
_TWO_U = 2.0 ** -52
_NU = 2.0 ** -900         # the absolute term unit of (B1): a normal number far above the smallest
                          # subnormal (subnormal operands cost a microcode assist per operation on x86)
_PHI4 = 1.0 + 7 * 2.0 ** -52


def _phi(depth: int) -> float:
    """phi_D = 1 + (D + 3) 2^-52 >= (1 + u)^(D + 2) (exact float for D < 2^49)."""
    return 1.0 + (depth + 3) * 2.0 ** -52


def up_bound(s, depth: int, mults: int = 1):
    """(B1): an upper bound of every exact nonnegative value that ``s`` computes with <= ``depth``
    rounded operations (of which <= ``mults`` multiplications may underflow) from nonnegative floats."""
    out = np.multiply(s, _phi(depth))
    if isinstance(out, np.ndarray):
        return np.add(out, (mults + 1) * _NU, out=out)
    return np.add(out, (mults + 1) * _NU)


def midrad_mul(a, alpha, b, beta):
    """(B2): <c, r> enclosing the product of <a, alpha> and <b, beta> (elementwise, broadcasting)."""
    c = np.multiply(a, b)
    r = np.multiply(np.abs(a), beta)
    s = np.add(np.abs(b), beta)
    np.multiply(s, alpha, out=s)
    np.add(r, s, out=r)
    np.add(r, np.multiply(np.abs(c), _TWO_U, out=s), out=r)
    np.multiply(r, _PHI4, out=r)
    np.add(r, 2 * _NU, out=r)
    return c, r


_SPLITTER = 134217729.0   # 2^27 + 1 (Veltkamp's splitting constant for binary64)


def _split(a):
    """Veltkamp: a = h + l exactly, h and l of at most 26 significant bits (|a| < 2^995)."""
    c = np.multiply(a, _SPLITTER)
    h = np.subtract(c, np.subtract(c, a))
    return h, np.subtract(a, h)


def two_product(a, b, b_split=None):
    """(B5) Dekker's two-product without FMA: p = fl(ab) and e with ab = p + e exactly when nothing
    overflows or underflows (Dekker 1971; Muller et al., Handbook of Floating-Point Arithmetic,
    Alg. 4.7); an underflow costs at most a few eta (inside nu of (B1)); an overflow gives inf/NaN.
    ``b_split``: Veltkamp's split of b when b is a constant (computed once)."""
    p = np.multiply(a, b)
    ah, al = _split(a)
    bh, bl = _split(b) if b_split is None else b_split
    e = np.subtract(np.multiply(ah, bh), p)
    np.add(e, np.multiply(ah, bl), out=e)
    np.add(e, np.multiply(al, bh), out=e)
    np.add(e, np.multiply(al, bl), out=e)
    return p, e


def point_matrix_times_interval(a, b, beta):
    """(B3) for stacks: <m, r> enclosing A <b, beta> with A (..., p, q) floats and <b, beta> (..., q, s)
    midpoint-radius matrices (exact values of A; every product summed over q in index order).

    Returns float arrays (..., p, s). The sums run by ``np.bincount`` over the terms laid out in the
    order (batch, i, k, j) -> bucket (batch, i, j): each bucket adds its q terms for k = 0, 1, ...
    sequentially from 0, independently of the other buckets."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    beta = np.asarray(beta, dtype=np.float64)
    p, q = a.shape[-2:]
    s = b.shape[-1]
    batch = np.broadcast_shapes(a.shape[:-2], b.shape[:-2], beta.shape[:-2])
    ab = np.broadcast_to(a, batch + (p, q))[..., :, :, None]
    bb = np.broadcast_to(b, batch + (q, s))[..., None, :, :]
    rb = np.broadcast_to(beta, batch + (q, s))[..., None, :, :]
    nb = math.prod(batch)
    idx = _bucket_index(nb, p, q, s)
    with np.errstate(all="ignore"):
        mid_terms = np.multiply(ab, bb)
        mid = np.bincount(idx, weights=mid_terms.reshape(-1), minlength=nb * p * s)
        g = (q + 1) * U
        rad_terms = np.multiply(np.abs(ab), np.add(rb, np.multiply(np.abs(bb), g)))
        rad = np.bincount(idx, weights=rad_terms.reshape(-1), minlength=nb * p * s)
        rad = up_bound(rad, q + 4, 2 * q)
    return mid.reshape(batch + (p, s)), rad.reshape(batch + (p, s))


_BUCKETS: dict = {}


def _bucket_index(nb: int, p: int, q: int, s: int) -> np.ndarray:
    """Bucket of each term (batch, i, k, j) -> batch * p * s + i * s + j, cached by shape."""
    key = (nb, p, q, s)
    idx = _BUCKETS.get(key)
    if idx is None:
        bi = np.arange(nb, dtype=np.intp)[:, None, None, None] * (p * s)
        ii = np.arange(p, dtype=np.intp)[None, :, None, None] * s
        jj = np.arange(s, dtype=np.intp)[None, None, None, :]
        idx = np.broadcast_to(bi + ii + jj, (nb, p, q, s)).reshape(-1).copy()
        if len(_BUCKETS) > 256:
            _BUCKETS.clear()
        _BUCKETS[key] = idx
    return idx


def _bracket(q: Fraction) -> tuple[float, float]:
    """<m, r> with |q - m| <= r, m = the float nearest q (r = 0 when q is a float)."""
    try:
        m = float(q)
    except OverflowError:
        return (float("inf") if q > 0 else float("-inf")), float("inf")
    if not np.isfinite(m):
        return m, float("inf")
    err = abs(Fraction(m) - q)
    if err == 0:
        return m, 0.0
    r = float(err)
    if Fraction(r) < err:
        r = float(np.nextafter(r, np.inf))
    return m, r


def _fraction(c) -> Fraction:
    if isinstance(c, Fraction):
        return c
    if hasattr(c, "p") and hasattr(c, "q"):
        return Fraction(int(c.p), int(c.q))
    return Fraction(c)


class _Coefficients:
    """A list of polynomials as coordinate-form coefficient rows over a monomial vector."""

    def __init__(self, polys, monomial_index, nrows):
        rows, cols, mids, rads, lows, rads2 = [], [], [], [], [], []
        count = [0] * nrows
        for r, poly in enumerate(polys):
            merged: dict = {}
            for exps, c in zip(poly.exponents, poly.coefficients):
                key = tuple(int(e) for e in exps)
                merged[key] = merged.get(key, Fraction(0)) + _fraction(c)
            for exps, c in merged.items():   # the polynomial's term order (TermList: descending)
                if c == 0:
                    continue
                m, rad = _bracket(c)
                if not np.isfinite(m):       # beyond the float range: every value comes out non-finite
                    low, rad2 = 0.0, float("inf")
                else:
                    low, rad2 = _bracket(c - Fraction(m)) if rad else (0.0, 0.0)
                rows.append(r)
                cols.append(monomial_index[exps])
                mids.append(m)
                rads.append(rad)
                lows.append(low)
                rads2.append(rad2)
                count[r] += 1
        self.nrows = nrows
        self.rows = np.array(rows, dtype=np.intp)
        self.cols = np.array(cols, dtype=np.intp)
        self.mid = np.array(mids, dtype=np.float64)
        self.absmid = np.abs(self.mid)
        self.rad = np.array(rads, dtype=np.float64)
        self.exact = not np.any(self.rad)
        self.finite = bool(np.all(np.isfinite(self.mid)))
        # the coefficients as double-doubles c = mid + low +- rad2 (for the exact-point path, (B5))
        self.low = np.array(lows, dtype=np.float64)
        self.abslow = np.abs(self.low)
        self.rad2 = np.array(rads2, dtype=np.float64)
        self.mid_split = _split(self.mid) if self.finite else None
        # few inexact coefficients among many terms (a dense system's constants): (B5)'s extra terms
        # for them are computed on those columns only -- for an exact coefficient they add zeros
        inexact = np.flatnonzero(self.rad)
        self.sub = inexact if 0 < 8 * inexact.size <= self.cols.size else None
        if self.sub is not None:
            self.low_sub, self.abslow_sub, self.rad2_sub = self.low[inexact], self.abslow[inexact], self.rad2[inexact]
        self.terms = max(count, default=0)   # K of (B3): the most terms of one polynomial
        self.g = (self.terms + 1) * U
        self._index: dict = {}

    def index(self, nb: int) -> np.ndarray:
        idx = self._index.get(nb)
        if idx is None:
            idx = (self.rows[None, :] + self.nrows * np.arange(nb, dtype=np.intp)[:, None]).reshape(-1)
            if len(self._index) > 64:
                self._index.clear()
            self._index[nb] = idx
        return idx

    def index3(self, nb: int) -> np.ndarray:
        """:meth:`index` for three stacked blocks of weights, the block k's buckets offset by k nb nrows."""
        key = ("3", nb)
        idx = self._index.get(key)
        if idx is None:
            one = self.index(nb)
            size = nb * self.nrows
            idx = np.concatenate([one, one + size, one + 2 * size])
            self._index[key] = idx
        return idx

    def apply(self, mono_mid, mono_rad):
        """(B3): <m, r> (nb, nrows) of every polynomial from the monomial vectors (nb, nmonomials)
        (a large batch in chunks of boxes: each box's enclosure does not depend on the others)."""
        nb = mono_mid.shape[0]
        chunk = max(1, CompiledSystem._CHUNK_ELEMENTS // max(self.cols.size, 1))
        if nb > chunk:
            parts = [self.apply(mono_mid[a:a + chunk], mono_rad[a:a + chunk]) for a in range(0, nb, chunk)]
            return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
        idx = self.index(nb)
        size = nb * self.nrows
        bm = np.take(mono_mid, self.cols, axis=1)   # C order (x[:, idx] is not)
        br = np.take(mono_rad, self.cols, axis=1)
        mid = np.bincount(idx, weights=np.multiply(bm, self.mid).reshape(-1), minlength=size)
        absb = np.abs(bm)
        w = np.multiply(absb, self.g)
        np.add(w, br, out=w)
        np.multiply(w, self.absmid, out=w)
        if not self.exact:
            np.add(absb, br, out=absb)
            np.multiply(absb, self.rad, out=absb)
            np.add(w, absb, out=w)
        rad = np.bincount(idx, weights=w.reshape(-1), minlength=size)
        rad = up_bound(rad, self.terms + 4, 3 * self.terms)
        return mid.reshape(nb, self.nrows), rad.reshape(nb, self.nrows)

    def apply_exact_point(self, hi, lo, err):
        """(B5): <m, r> (nb, nrows) of every polynomial at exact float points from the monomials
        hi + lo +- err (``CompiledSystem.monomials_exact_point``): each term c (hi + lo) is an exact
        two-product plus a small rounded part, the exact parts are summed without error by
        Rump-Ogita-Oishi's extraction (sigma_b a power of 2 >= 2 sum |p_t|: q_t = fl(fl(sigma_b + p_t)
        - sigma_b) are multiples of 2^-53 sigma_b whose partial sums stay below sigma_b, so they add
        exactly, and p_t = q_t + r_t exactly; "Accurate floating-point summation part I", SIAM J.
        Sci. Comput. 31 (2008), Lemma 3.2), and only the small parts r_t + low_t round: the radius
        is of the order u |F| + u^2 sum |terms| instead of gamma_K sum |terms|."""
        nb = hi.shape[0]
        idx = self.index(nb)
        size = nb * self.nrows
        bh, bl, be = (np.take(v, self.cols, axis=1) for v in (hi, lo, err))
        p, e = two_product(bh, self.mid, self.mid_split)
        x = np.multiply(bl, self.mid)
        low = np.add(e, x)
        # each term's error: the rounding of low, the inputs' error, the coefficient's bracket
        w = np.add(np.abs(e), np.abs(x))
        sub = self.sub
        if sub is not None:  # the same operations on the inexact columns only (zeros elsewhere)
            bhs, bls, bes = (np.take(v, sub, axis=1) for v in (bh, bl, be))
            x2 = np.multiply(bhs, self.low_sub)
            low[:, sub] = np.add(np.take(low, sub, axis=1), x2)
            w[:, sub] = np.add(np.take(w, sub, axis=1), np.abs(x2))
        elif not self.exact:   # c = mid + low +- rad2: the product with low, the dropped low * bl
            x2 = np.multiply(bh, self.low)
            np.add(low, x2, out=low)
            np.add(w, np.abs(x2), out=w)
        np.multiply(w, 3 * U, out=w)
        np.add(w, np.multiply(be, self.absmid), out=w)
        if sub is not None:
            ws = np.take(w, sub, axis=1)
            m = np.add(np.add(np.abs(bhs), np.abs(bls)), bes)
            np.add(ws, np.multiply(m, self.rad2_sub), out=ws)
            np.add(ws, np.multiply(np.add(np.abs(bls), bes), self.abslow_sub), out=ws)
            w[:, sub] = ws
        elif not self.exact:
            m = np.add(np.add(np.abs(bh), np.abs(bl)), be)
            np.add(w, np.multiply(m, self.rad2), out=w)
            np.add(w, np.multiply(np.add(np.abs(bl), be), self.abslow), out=w)
        absp = np.abs(p)
        total = np.bincount(idx, weights=absp.reshape(-1), minlength=size)
        total = up_bound(total, self.terms + 1, 1)
        _, expo = np.frexp(total)                 # total < 2^expo
        sigma = np.ldexp(1.0, expo + 1)           # a power of 2 >= 2 total
        st = sigma[idx].reshape(p.shape)
        # the three sums (exact parts, small parts, radii) in one bincount over stacked weights with
        # the buckets of each block offset: every bucket still adds its terms in their order
        parts = np.empty((3,) + p.shape)
        q = np.subtract(np.add(st, p, out=parts[0]), st, out=parts[0])
        r = np.subtract(p, q)
        np.add(r, low, out=parts[1])
        np.abs(r, out=r)
        x = np.add(r, np.abs(low, out=low), out=parts[2])
        np.multiply(x, (self.terms + 2) * U, out=x)
        np.add(x, w, out=x)
        sums = np.bincount(self.index3(nb), weights=parts.reshape(-1), minlength=3 * size)
        big, small, rad = sums[:size], sums[size:2 * size], sums[2 * size:]
        mid = np.add(big, small)
        np.add(rad, np.multiply(np.abs(mid), _TWO_U), out=rad)
        rad = up_bound(rad, self.terms + 10, 16 * self.terms + 16)
        return mid.reshape(nb, self.nrows), rad.reshape(nb, self.nrows)

    def apply_point(self, mono):
        """The float values (nb, nrows) at points (a hint: no error bound), same term order (a large
        batch in chunks of points: each point's values do not depend on the others)."""
        nb = mono.shape[0]
        chunk = max(1, CompiledSystem._CHUNK_ELEMENTS // max(self.cols.size, 1))
        if nb > chunk:
            return np.concatenate([self.apply_point(mono[a:a + chunk]) for a in range(0, nb, chunk)])
        out = np.bincount(self.index(nb), weights=np.multiply(np.take(mono, self.cols, axis=1), self.mid).reshape(-1),
                          minlength=nb * self.nrows)
        return out.reshape(nb, self.nrows)


class CompiledSystem:
    """A square PolySystem compiled for batched midpoint-radius evaluation (module docstring).

    Names are the unknowns followed by the parameters; every evaluation takes a batch of boxes
    <mid, rad> of shape (nb, nnames)."""

    def __init__(self, system):
        self.nvars = system.nvars
        self.neqs = system.neqs
        self.nnames = len(system.names)
        f_polys = system.term_lists
        j_polys = system.jacobian_term_lists
        needed = []
        for poly in tuple(f_polys) + tuple(j_polys):
            needed.extend(tuple(int(e) for e in exps) for exps in poly.exponents)
        self._compile_monomials(needed)
        self.f = _Coefficients(f_polys, self._monomial_index, self.neqs)
        self.j = _Coefficients(j_polys, self._monomial_index, self.neqs * self.nvars)
        # the tree levels J's monomials need (none for a quadratic system): a box batch for J alone stops there
        jcols = int(self.j.cols.max()) if self.j.cols.size else 0
        self._jlevels = sum(1 for start, _, _, _ in self._levels if start <= jcols)
        self.finite = self.f.finite and self.j.finite   # False: the float engine decides nothing here

    def _compile_monomials(self, needed):
        """A product tree of the monomials: level 0 holds 1 and the names; a monomial of degree d >= 2
        is the product of its first ceil(d/2) factors and the others (both computed at lower
        levels), so a system of degree d needs ceil(log2 d) elementwise product steps."""
        nn = self.nnames
        index: dict = {}
        level: dict = {}
        split: dict = {}

        def factors(e):
            return [v for v, k in enumerate(e) for _ in range(k)]

        def mono(fs):
            e = [0] * nn
            for v in fs:
                e[v] += 1
            return tuple(e)

        def add(e):
            if e in level:
                return level[e]
            fs = factors(e)
            if len(fs) <= 1:
                level[e] = 0
                return 0
            h = (len(fs) + 1) // 2
            a, b = mono(fs[:h]), mono(fs[h:])
            split[e] = (a, b)
            level[e] = 1 + max(add(a), add(b))
            return level[e]

        for e in needed:
            add(e)
        for v in range(nn):   # every name, so that level 0 is the names in order
            level.setdefault(tuple(1 if w == v else 0 for w in range(nn)), 0)
        level.setdefault((0,) * nn, 0)
        # layout: the constant, the names, then each level's products
        order = [(0,) * nn] + [tuple(1 if w == v else 0 for w in range(nn)) for v in range(nn)]
        depth = max(level.values(), default=0)
        self._levels = []
        for lv in range(1, depth + 1):
            these = sorted(e for e, l in level.items() if l == lv)
            start = len(order)
            order.extend(these)
            index.update({e: r for r, e in enumerate(order)})
            self._levels.append((start, start + len(these),
                                 np.array([index[split[e][0]] for e in these], dtype=np.intp),
                                 np.array([index[split[e][1]] for e in these], dtype=np.intp)))
        index.update({e: r for r, e in enumerate(order)})
        self._monomial_index = index
        self.nmonomials = len(order)
        self.depth = depth

    # monomials ------------------------------------------------------------------------------
    def monomials(self, mid, rad, levels=None):
        """<m, r> (nb, nmonomials) enclosing every monomial over the boxes <mid, rad> (nb, nnames) ((B2));
        with ``levels``, only the monomials of the first tree levels (the others left unset)."""
        nb = mid.shape[0]
        mm = np.empty((nb, self.nmonomials))
        mr = np.empty((nb, self.nmonomials))
        k = self.nnames + 1
        mm[:, 0] = 1.0
        mr[:, 0] = 0.0
        mm[:, 1:k] = mid
        mr[:, 1:k] = rad
        for start, stop, ia, ib in (self._levels if levels is None else self._levels[:levels]):
            mm[:, start:stop], mr[:, start:stop] = midrad_mul(np.take(mm, ia, axis=1), np.take(mr, ia, axis=1),
                                                                np.take(mm, ib, axis=1), np.take(mr, ib, axis=1))
        return mm, mr

    def monomials_point(self, x):
        """Float monomials (nb, nmonomials) at points x (nb, nnames): a hint, no bound."""
        nb = x.shape[0]
        mm = np.empty((nb, self.nmonomials))
        mm[:, 0] = 1.0
        mm[:, 1:self.nnames + 1] = x
        for start, stop, ia, ib in self._levels:
            np.multiply(np.take(mm, ia, axis=1), np.take(mm, ib, axis=1), out=mm[:, start:stop])
        return mm

    def monomials_exact_point(self, x):
        """Monomials at float points x (nb, nnames) as unevaluated sums hi + lo with an error bound
        err: |hi + lo - x^a| <= err (double-double products, Dekker's two-product; module docstring
        (B5))."""
        nb = x.shape[0]
        hi = np.empty((nb, self.nmonomials))
        lo = np.zeros((nb, self.nmonomials))
        err = np.zeros((nb, self.nmonomials))
        hi[:, 0] = 1.0
        hi[:, 1:self.nnames + 1] = x
        for lv, (start, stop, ia, ib) in enumerate(self._levels):
            ah, bh = np.take(hi, ia, axis=1), np.take(hi, ib, axis=1)
            p, e = two_product(ah, bh)
            if lv == 0:   # products of two floats: exact (up to underflow, in nu)
                hi[:, start:stop] = p
                lo[:, start:stop] = e
                err[:, start:stop] = 4 * _NU
                continue
            al, bl, ea, eb = (np.take(v, i, axis=1) for v, i in ((lo, ia), (lo, ib), (err, ia), (err, ib)))
            x1 = np.multiply(ah, bl)
            x2 = np.multiply(al, bh)
            t = np.add(np.add(e, x1), x2)
            hi[:, start:stop] = p
            lo[:, start:stop] = t
            # |t - (e + ah bl + al bh)| <= 4u (|e| + |x1| + |x2|), the dropped al bl, and the inputs' errors
            w = np.add(np.add(np.abs(e), np.abs(x1)), np.abs(x2))
            np.multiply(w, 4 * U, out=w)
            np.add(w, np.abs(np.multiply(al, bl)), out=w)
            ma = np.add(np.abs(ah), np.abs(al))
            mb = np.add(np.abs(bh), np.abs(bl))
            np.add(w, np.multiply(ea, np.add(mb, eb)), out=w)
            np.add(w, np.multiply(eb, ma), out=w)
            err[:, start:stop] = up_bound(w, 8, 16)
        return hi, lo, err

    # enclosures -----------------------------------------------------------------------------
    def enclose_f(self, mid, rad):
        """<m, r> (nb, neqs) enclosing F over every box <mid, rad> (nb, nnames) (natural form)."""
        with round_to_nearest(), np.errstate(all="ignore"):
            return self.f.apply(*self.monomials(*_batch(mid, rad, self.nnames)))

    def enclose_jacobian(self, mid, rad):
        """<m, r> (nb, neqs, nvars) enclosing dF/dx over every box <mid, rad> (nb, nnames)."""
        with round_to_nearest(), np.errstate(all="ignore"):
            m, r = self.j.apply(*self.monomials(*_batch(mid, rad, self.nnames)))
        return m.reshape(-1, self.neqs, self.nvars), r.reshape(-1, self.neqs, self.nvars)

    def residual(self, x):
        """Float F at points x (nb, nnames) -- a hint (round-to-nearest, fixed order, no bound)."""
        with np.errstate(all="ignore"):
            return self.f.apply_point(self.monomials_point(np.atleast_2d(np.asarray(x, dtype=np.float64))))

    def residual_unchecked(self, x):
        """:meth:`residual` for a float64 array x (nb, nnames) already validated, the caller holding
        ``np.errstate(all="ignore")`` (the same bits, without the per-call checks)."""
        return self.f.apply_point(self.monomials_point(x))

    def jacobian_unchecked(self, x):
        """:meth:`jacobian` for a validated float64 array x (nb, nnames), inside ``np.errstate``."""
        return self.j.apply_point(self.monomials_point(x)).reshape(-1, self.neqs, self.nvars)

    def jacobian(self, x):
        """Float Jacobian (nb, neqs, nvars) at points x (nb, nnames) -- a hint."""
        with np.errstate(all="ignore"):
            out = self.j.apply_point(self.monomials_point(np.atleast_2d(np.asarray(x, dtype=np.float64))))
        return out.reshape(-1, self.neqs, self.nvars)

    def krawczyk(self, y, rho, precond, pmid=None, prad=None) -> "KrawczykBatch":
        """(B4) over a batch: the Krawczyk images of the boxes X_b inside <y_b, rho_b>, y_b the point.

        y, rho: (nb, nvars) floats (rho >= 0, an upper bound of max(y - lo, hi - y) for the box
        [lo, hi]); precond: (nb, nvars, nvars) or (nvars, nvars) floats, taken exactly; pmid, prad:
        (nb, nparams) or (nparams,) parameter boxes <pmid, prad> (none for a system without
        parameters). Returns the images as outward float bounds and K's midpoint-radius form."""
        n = self.nvars
        y = np.atleast_2d(np.asarray(y, dtype=np.float64))
        rho = np.atleast_2d(np.asarray(rho, dtype=np.float64))
        nb = y.shape[0]
        if y.shape != (nb, n) or rho.shape != (nb, n):
            raise BoxError(f"y and rho must have shape (nboxes, {n}), got {y.shape} and {rho.shape}",
                           field="y, rho")
        yy = np.asarray(precond, dtype=np.float64)
        if yy.shape[-2:] != (n, n) or yy.ndim not in (2, 3) or (yy.ndim == 3 and yy.shape[0] != nb):
            raise BoxError(f"the preconditioner must be {n} x {n} (or one per box), got {yy.shape}",
                           field="preconditioner")
        if yy.ndim == 2:
            yy = np.broadcast_to(yy, (nb, n, n))
        if is_round_to_nearest():
            with np.errstate(all="ignore"):
                return self._krawczyk_chunked(y, rho, yy, pmid, prad)
        with round_to_nearest(), np.errstate(all="ignore"):
            return self._krawczyk_chunked(y, rho, yy, pmid, prad)

    _CHUNK_ELEMENTS = 1 << 16   # the largest term array of a chunk (boxes x terms), 512 KB: measured
                                # the fastest per box here (larger arrays leave the cache, smaller
                                # ones pay numpy's per-call overhead more often)

    def _krawczyk_chunked(self, y, rho, yy, pmid=None, prad=None) -> "KrawczykBatch":
        """:meth:`_krawczyk` over a large batch in chunks of boxes (each box's image is computed by
        the same operations whatever the chunk, so the bits do not change): a dense system's term
        arrays for 64 boxes would otherwise be megabytes of fresh memory per operation."""
        nb = y.shape[0]
        per_box = max(self.f.cols.size, self.j.cols.size, self.nvars * max(self.nvars, len(self._pattern_nz())))
        chunk = max(1, self._CHUNK_ELEMENTS // max(per_box, 1))
        if nb <= chunk:
            return self._krawczyk(y, rho, yy, pmid, prad)
        npar = self.nnames - self.nvars
        pm = None if not npar else np.broadcast_to(np.asarray(pmid, dtype=np.float64), (nb, npar))
        pr = None if not npar else np.broadcast_to(np.asarray(prad, dtype=np.float64), (nb, npar))
        parts = [self._krawczyk(y[a:a + chunk], rho[a:a + chunk], yy[a:a + chunk],
                                None if pm is None else pm[a:a + chunk], None if pr is None else pr[a:a + chunk])
                 for a in range(0, nb, chunk)]
        return KrawczykBatch(*(np.concatenate([getattr(k, f) for k in parts]) for f in ("lo", "hi", "mid", "rad")))

    def _pattern_nz(self):
        return self._jacobian_pattern(1)[0]

    def _krawczyk(self, y, rho, yy, pmid, prad):
        n = self.nvars
        nb = y.shape[0]
        npar = self.nnames - n
        if npar:
            pm = np.broadcast_to(np.asarray(pmid, dtype=np.float64), (nb, npar))
            pr = np.broadcast_to(np.asarray(prad, dtype=np.float64), (nb, npar))
        exact_point = npar == 0 or not np.any(pr)
        rows = nb if exact_point else 2 * nb
        if npar == 0:   # the boxes are <y, rho> themselves (the same values as copied below)
            mm, mr = self.monomials(y, rho, self._jlevels)
            jm, jr = self.j.apply(mm, mr)
            fm, fr = self.f.apply_exact_point(*self.monomials_exact_point(y))
            return self._krawczyk_image(y, rho, yy, jm, jr, fm, fr)
        mid = np.empty((rows, self.nnames))
        rad = np.empty((rows, self.nnames))
        mid[:nb, :n] = y
        rad[:nb, :n] = rho
        if npar:
            mid[:nb, n:] = pm
            rad[:nb, n:] = pr
        if not exact_point:   # F(y) over the parameter box: natural form in midpoint-radius
            mid[nb:, :n] = y
            rad[nb:, :n] = 0.0
            mid[nb:, n:] = pm
            rad[nb:, n:] = pr
        mm, mr = self.monomials(mid, rad, self._jlevels if exact_point else None)
        jm, jr = self.j.apply(mm[:nb], mr[:nb])      # J(X): (nb, n * n), row-major
        if exact_point:
            fm, fr = self.f.apply_exact_point(*self.monomials_exact_point(mid))
        else:
            fm, fr = self.f.apply(mm[nb:], mr[nb:])  # F(y): (nb, n)
        return self._krawczyk_image(y, rho, yy, jm, jr, fm, fr)

    def _krawczyk_image(self, y, rho, yy, jm, jr, fm, fr) -> "KrawczykBatch":
        """(B4) from the enclosures J(X) = <jm, jr> and F(y) = <fm, fr>."""
        n = self.nvars
        nb = y.shape[0]
        g = (n + 1) * U
        absy = np.abs(yy)
        vec = _matvec_index(nb, n)
        # four independent sums of (b, i, k) terms over k in one bincount (stacked weights, each
        # block's buckets offset; every bucket adds its n terms in order, as four calls would):
        #   y - Y F(y): the midpoint Y mid F, and the radius |Y| (rad F + g |mid F|) of (B3);
        #   |mid(I - Y J(X))| rho; and (rad J + g |mid J|) rho, the radius of Y J(X) and the
        #   rounding of its midpoint, times rho (then |Y| times it)
        terms4 = np.empty((4, nb, n, n))
        np.multiply(yy, fm[:, None, :], out=terms4[0])
        w = np.multiply(np.abs(fm), g)
        np.add(w, fr, out=w)
        np.multiply(absy, w[:, None, :], out=terms4[1])
        # the midpoint of I - Y J(X): Y mid J over J's structural non-zeros, summed in their order
        nz, nzk, bucket = self._jacobian_pattern(nb)
        terms = np.multiply(np.take(yy, nzk, axis=2), np.take(jm, nz, axis=1)[:, None, :])
        bmid = np.bincount(bucket, weights=terms.reshape(-1), minlength=nb * n * n).reshape(nb, n, n)
        cabs = np.abs(np.subtract(_eye(n), bmid, out=bmid), out=bmid)
        np.multiply(cabs, rho[:, None, :], out=terms4[2])
        jw = np.multiply(np.abs(jm), g)
        np.add(jw, jr, out=jw)
        np.multiply(jw.reshape(nb, n, n), rho[:, None, :], out=terms4[3])
        sums = np.bincount(_matvec_index(4 * nb, n), weights=terms4.reshape(-1), minlength=4 * nb * n)
        size = nb * n
        am, ar, t1, jrho = sums[:size], sums[size:2 * size], sums[2 * size:3 * size], sums[3 * size:]
        km = np.subtract(y, am.reshape(nb, n))
        t2 = np.bincount(vec, weights=np.multiply(absy, jrho.reshape(nb, 1, n)).reshape(-1), minlength=size)
        kr = np.add(ar, t1)
        np.add(kr, t2, out=kr)
        kr = kr.reshape(nb, n)
        np.add(kr, np.multiply(np.abs(km), _TWO_U), out=kr)
        # (B1) once for the whole tree: every leaf is exact or an upper bound already, depth <= 2n + 16
        kr = up_bound(kr, 2 * n + 16, 16 * (n + 1) ** 2 + 16 * self.j.terms * n)
        lo = np.nextafter(np.subtract(km, kr), -np.inf)
        hi = np.nextafter(np.add(km, kr), np.inf)
        finite = np.isfinite(lo)
        finite &= np.isfinite(hi)
        if not finite.all():
            bad = ~finite
            lo[bad] = -np.inf
            hi[bad] = np.inf
        return KrawczykBatch(lo, hi, km, kr)

    def _jacobian_pattern(self, nb):
        """J's structural non-zeros (flat k * n + j), their rows k, and the buckets (b, i, j) of the
        terms Y_ik J_kj laid out (b, i, non-zero)."""
        cached = self.__dict__.get("_pattern")
        n = self.nvars
        if cached is None:
            nz = np.array(sorted(set(self.j.rows.tolist())), dtype=np.intp)   # (np.unique would import numpy.ma)
            cached = self._pattern = (nz, nz // n, nz % n, {})
        nz, nzk, nzj, buckets = cached
        bucket = buckets.get(nb)
        if bucket is None:
            b = np.arange(nb, dtype=np.intp)[:, None, None] * (n * n)
            i = np.arange(n, dtype=np.intp)[None, :, None] * n
            bucket = np.broadcast_to(b + i + nzj[None, None, :], (nb, n, len(nz))).reshape(-1).copy()
            if len(buckets) > 64:
                buckets.clear()
            buckets[nb] = bucket
        return nz, nzk, bucket


def matvec(a, x):
    """a x for one float matrix, each row summed in column order by np.bincount: bit for bit
    verify.solve.hints.matvec_float (a hint, no bound), with the bucket index cached."""
    n, m = a.shape
    idx = _MATVEC.get((1, n)) if n == m else None
    if idx is None:
        idx = np.repeat(np.arange(n, dtype=np.intp), m)
        if n == m:
            _MATVEC[(1, n)] = idx
    return np.bincount(idx, weights=np.multiply(a, x[None, :]).reshape(-1), minlength=n)


def inverse_gauss_jordan(a):
    """An approximate inverse of a float matrix by Gauss-Jordan elimination with partial pivoting
    (the first row of largest |entry|), every step an elementwise IEEE operation in a fixed order --
    reproducible bit for bit, a hint (verify/README.md). None when a pivot is 0 or not finite, or the
    result is not finite. (Faster than flint's approximate solve from n ~ 8 on: no conversions.)"""
    a = np.asarray(a, dtype=np.float64)
    n = a.shape[0]
    if a.shape != (n, n):
        raise ValueError(f"inverse_gauss_jordan needs a square matrix, got shape {a.shape}")
    inv, ok = inverse_gauss_jordan_batch(a[None])
    return inv[0] if ok[0] else None


def inverse_gauss_jordan_batch(a):
    """:func:`inverse_gauss_jordan` of a stack (m, n, n): (inverses, ok). Each matrix goes through
    exactly the operations it would alone (row exchanges are data moves), so its inverse has the
    same bits whatever the stack; ok is False where a pivot vanishes or the inverse is not finite."""
    a = np.asarray(a, dtype=np.float64)
    m, n = a.shape[0], a.shape[1]
    if a.shape != (m, n, n):
        raise ValueError(f"inverse_gauss_jordan_batch needs a stack of square matrices, got {a.shape}")
    if m == 1:   # the same operations on one matrix, with less bookkeeping
        one = _gauss_jordan_one(a[0])
        return (np.zeros((1, n, n)), np.zeros(1, dtype=bool)) if one is None else (one[None], np.ones(1, dtype=bool))
    w = np.zeros((m, n, 2 * n))
    w[:, :, :n] = a
    diag = np.arange(n)
    w[:, diag, n + diag] = 1.0
    ok = np.ones(m, dtype=bool)
    rows = np.arange(m)
    tmp = np.empty_like(w)      # one buffer for the rank-one updates (no fresh memory per step)
    row = np.empty((m, 2 * n))
    with np.errstate(all="ignore"):
        for k in range(n):
            p = k + np.abs(w[:, k:, k]).argmax(axis=1)
            pivot = w[rows, p, k]
            bad = ~np.isfinite(pivot) | (pivot == 0.0)
            if bad.any():
                ok &= ~bad
                pivot = np.where(bad, 1.0, pivot)
            swap = p != k
            if swap.any():
                sb, sp = rows[swap], p[swap]
                top = w[sb, k].copy()
                w[sb, k] = w[sb, sp]
                w[sb, sp] = top
            np.divide(w[:, k], pivot[:, None], out=row)
            np.multiply(w[:, :, k, None], row[:, None, :], out=tmp)
            np.subtract(w, tmp, out=w)
            w[:, k] = row
    inv = w[:, :, n:].copy()
    ok &= np.isfinite(inv.reshape(m, -1)).all(axis=1)
    return inv, ok


def _gauss_jordan_one(a):
    """inverse_gauss_jordan_batch for one matrix: the same elementwise operations per entry.

    The row exchanges are not performed: a list ``perm`` records which physical row stands at each
    position (what the exchanges would have moved), the pivot search runs in Python over the
    positions k.. in that order (first of largest |entry|, as argmax), and every row is updated in
    place by exactly the operations the exchanged row would get (row_i - w_ik * row_pivot, the
    pivot row divided by its pivot) -- so the inverse has the same bits, with a third of the numpy
    calls and no allocation per step."""
    n = a.shape[0]
    w = np.zeros((n, 2 * n))
    w[:, :n] = a
    w.reshape(-1)[n::2 * n + 1] = 1.0
    perm = list(range(n))
    tmp = np.empty((n, 2 * n))
    row = np.empty(2 * n)
    with np.errstate(all="ignore"):
        for k in range(n):
            col = w[:, k]
            vals = col.tolist()
            best, p = -1.0, k
            for pos in range(k, n):
                v = vals[perm[pos]]
                if v != v:          # a NaN entry (argmax would pick it: not a finite pivot)
                    return None
                if abs(v) > best:
                    best, p = abs(v), pos
            r = perm[p]
            pivot = vals[r]
            if pivot == 0.0 or not math.isfinite(pivot):
                return None
            perm[k], perm[p] = r, perm[k]
            np.divide(w[r], pivot, out=row)
            np.multiply(col[:, None], row, out=tmp)
            np.subtract(w, tmp, out=w)
            w[r] = row
    inv = w[perm, n:]
    return inv if bool(np.isfinite(inv).all()) else None


def matvec_batch(a, x):
    """a_b x_b for a stack a (nb, n, n) and x (nb, n), each row summed in column order by
    np.bincount: each product bit for bit :func:`matvec` of that matrix alone."""
    nb, n, _ = a.shape
    return np.bincount(_matvec_index(nb, n), weights=np.multiply(a, x[:, None, :]).reshape(-1),
                       minlength=nb * n).reshape(nb, n)


_MATVEC: dict = {}


def _matvec_index(nb: int, n: int) -> np.ndarray:
    """Buckets (b, i) of the terms (b, i, k) of a batch of n x n matrix-vector products."""
    key = (nb, n)
    idx = _MATVEC.get(key)
    if idx is None:
        idx = np.repeat(np.arange(nb * n, dtype=np.intp), n)
        if len(_MATVEC) > 64:
            _MATVEC.clear()
        _MATVEC[key] = idx
    return idx


class KrawczykBatch:
    """Krawczyk images of a batch: float bounds ``lo``, ``hi`` (nb, n), outward (infinite when not finite)."""

    __slots__ = ("lo", "hi", "mid", "rad")

    def __init__(self, lo, hi, mid, rad):
        self.lo, self.hi, self.mid, self.rad = lo, hi, mid, rad

    def finite(self):
        return np.isfinite(self.lo).all(axis=1) & np.isfinite(self.hi).all(axis=1)

    def inside(self, box_lo, box_hi):
        """(nb,) True where K lies strictly inside the boxes (float bounds of the exact box, inner)."""
        return ((self.lo > box_lo) & (self.hi < box_hi)).all(axis=1)

    def misses(self, box_lo, box_hi):
        """(nb,) True where K misses the box in some component (no root; outer float bounds of the box)."""
        return ((self.hi < box_lo) | (self.lo > box_hi)).any(axis=1)


_EYES: dict = {}


def _eye(n: int) -> np.ndarray:
    eye = _EYES.get(n)
    if eye is None:
        eye = _EYES[n] = np.eye(n)
    return eye


def _batch(mid, rad, nnames):
    mid = np.atleast_2d(np.asarray(mid, dtype=np.float64))
    rad = np.atleast_2d(np.asarray(rad, dtype=np.float64))
    if mid.shape != rad.shape or mid.shape[1] != nnames:
        raise BoxError(f"mid and rad must both have shape (nboxes, {nnames}), got {mid.shape} and {rad.shape}",
                       field="mid, rad")
    if np.any(rad < 0):
        raise BoxError("radii must be >= 0", field="rad")
    return mid, rad


def compiled(system) -> CompiledSystem:
    """The system's compiled program (built once, cached on the system)."""
    cached = system.__dict__.get("_compiled_np")
    if cached is None:
        cached = CompiledSystem(system)
        object.__setattr__(system, "_compiled_np", cached)
    return cached
