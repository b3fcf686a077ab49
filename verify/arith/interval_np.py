"""Encloses the ranges of polynomials over many boxes at once, in float64 with outward rounding.

Guarantee: for every box [lo, hi] (lo <= hi componentwise) and every real point x in it, each
polynomial's exact value p(x) lies in the returned [out_lo, out_hi]. The enclosure is the natural
interval extension of the term sum (interval integer powers, products, sums): valid, but it does
not guarantee tightness (dependency effect) and never claims that a bound is attained.

How: after every float operation the lower end steps one float down and the upper end one float
up (numpy.nextafter, computed bit for bit on the IEEE pattern for speed). Under round-to-nearest
a result is within half an ulp of the exact value, so the step encloses it. Limits:

- assumes IEEE round-to-nearest mode (the default; nothing here changes it);
- assumes no fused multiply-add (numpy's ufuncs round once per operation);
- floats are only outward-rounded enclosures here: coefficients are exact rationals bracketed by
  two floats checked by exact comparison, boxes are floats given by the caller
  (``outward_float_bounds`` converts exact endpoints);
- non-finite input or overflow gives infinite bounds (a NaN endpoint reads as unbounded), never a
  finite wrong bound.

arb (python-flint) stays the reference engine; this one screens many boxes cheaply.
"""

import math
import operator
import threading
from decimal import Decimal
from fractions import Fraction
from numbers import Rational

import numpy as np

from ..errors import BoxError, NumberError, SystemError_

__all__ = ["FloatIntervalEvaluator", "exclude_mask", "outward_float_bounds"]

_NEG_INF = -np.inf
_POS_INF = np.inf
_DBL_MAX = np.finfo(np.float64).max


def _as_fraction(q, field=None):
    """An exact Fraction for an fmpq, fmpz, int, Fraction, Decimal or finite float."""
    if isinstance(q, Fraction):
        return q
    if isinstance(q, Rational):
        return Fraction(q)
    if hasattr(q, "p") and hasattr(q, "q"):  # flint.fmpq
        return Fraction(int(q.p), int(q.q))
    if isinstance(q, (float, Decimal)):
        if not (q.is_finite() if isinstance(q, Decimal) else np.isfinite(q)):
            raise NumberError(f"expected a finite exact number, got {q!r}", field=field)
        return Fraction(q)
    try:
        n = int(q)  # flint.fmpz and other integer types
        if n == q:
            return Fraction(n)
    except (TypeError, ValueError):
        pass
    raise NumberError(f"expected an exact rational (fmpq, Fraction or int), got {q!r}", field=field)


def _bracket(q):
    """Floats (a, b) with a <= q <= b exactly, a == b when q is a float."""
    try:
        f = float(q)  # correctly rounded for Fraction
    except OverflowError:
        return (_DBL_MAX, _POS_INF) if q > 0 else (_NEG_INF, -_DBL_MAX)
    if np.isinf(f):
        return (_DBL_MAX, _POS_INF) if f > 0 else (_NEG_INF, -_DBL_MAX)
    exact = Fraction(f)
    if exact == q:
        return f, f
    if exact < q:
        return f, float(np.nextafter(f, _POS_INF))
    return float(np.nextafter(f, _NEG_INF)), f


def outward_float_bounds(q_lo, q_hi):
    """Floats (a, b) with a <= q_lo and b >= q_hi exactly (fmpq, Fraction or int inputs)."""
    return _bracket(_as_fraction(q_lo, "q_lo"))[0], _bracket(_as_fraction(q_hi, "q_hi"))[1]


class _Arena:
    """Scratch float64 buffers reused across chunks and calls (fresh large arrays page-fault)."""

    def __init__(self):
        self._block = np.empty(0)
        self._used = 0
        self._high = 0

    def reset(self):
        if self._high > self._block.size:
            self._block = np.empty(self._high)
        self._used = 0

    def take(self, shape):
        """An uninitialised contiguous float64 array of ``shape``."""
        size = math.prod(shape)
        start = self._used
        self._used += -(-size // 8) * 8  # views start on 64-byte boundaries of the block
        self._high = max(self._high, self._used)
        if start + size > self._block.size:
            return np.empty(shape)  # the block grows to the high-water mark at the next reset
        return self._block[start:start + size].reshape(shape)


_THREAD = threading.local()


def _arena():
    """This thread's scratch arena (a few MB at most for typical systems; kept between calls)."""
    arena = getattr(_THREAD, "arena", None)
    if arena is None:
        arena = _THREAD.arena = _Arena()
    return arena


def _next_up(x, scratch):
    """In place: x <- nextafter(x, +inf), bit for bit, by stepping the IEEE bit pattern.

    scratch: a float64 array of x's shape, clobbered. (numpy.nextafter itself is ~10x slower.)
    A NaN stays a NaN (it may come out signalling, so callers test NaN with isnan only).
    """
    np.add(x, 0.0, out=x)  # -0 -> +0 (round-to-nearest), so the step below never wraps
    np.minimum(x, _DBL_MAX, out=x)  # +inf -> DBL_MAX, which steps back to +inf; NaN stays NaN
    bits = x.view(np.int64)
    step = scratch.view(np.int64)
    np.right_shift(bits, 63, out=step)  # 0 for x >= 0, -1 for x < 0
    np.bitwise_or(step, 1, out=step)  # +1 (magnitude up) or -1 (magnitude down)
    np.add(bits, step, out=bits)
    return x


# Internal form: an interval [lo, hi] is stored stacked on axis 0 as (-lo, hi), so both ends round
# the same way (up) in one pass. Invariants: both stored ends are > -inf, or both are NaN (the
# whole line); NaN arises only from products whose endpoint products are all 0 * inf.


def _mul(a, b, out, ws):
    """out <- outward-rounded interval product of stacked (-lo, hi) arrays a, b (out may be a).

    Endpoint products p = (lo or hi) * (lo or hi): x = a * b = (p_ll, p_hh) and
    y = a * b[::-1] = (-p_lh, -p_hl); then hi = max p and -lo = max -p. fmax/fmin skip a NaN
    (0 * inf) endpoint product, which is sound: the other endpoint products are still taken.
    """
    x = np.multiply(a, b, out=ws.take(a.shape))
    y = np.multiply(a, b[::-1], out=ws.take(a.shape))
    t = np.fmin(x[0], x[1], out=ws.take(a.shape[1:]))
    np.negative(t, out=t)
    np.fmax(np.fmax(y[0], y[1], out=out[0]), t, out=out[0])
    np.fmin(y[0], y[1], out=t)
    np.negative(t, out=t)
    np.fmax(np.fmax(x[0], x[1], out=out[1]), t, out=out[1])
    return _next_up(out, y)


def _power_table(lo, hi, degree, ws):
    """Stacked (-lo, hi) enclosures of [lo, hi]**k, shape (2, m, degree, n), for k = 1..degree.

    lo, hi: shape (m, n). Each end e gets an enclosure of e**k by repeated outward-rounded
    multiplication by the point e (branch-free); odd powers are increasing, even powers are
    convex with minimum 0 at 0, so [lo, hi]**k follows from the ends' enclosures.
    """
    m, n = lo.shape
    table = ws.take((2, m, degree, n))
    if degree < 1:
        return table
    np.negative(lo, out=table[0, :, 0])
    table[1, :, 0] = hi
    if degree < 2:
        return table
    ends = ws.take((2, m, n))
    ends[0] = lo
    ends[1] = hi
    power = ws.take((2, 2, m, n))  # (side, end, m, n): stacked enclosures of end**k
    np.negative(ends, out=power[0])
    power[1] = ends
    x = ws.take(power.shape)
    neg = ws.take(power.shape)
    # floor: 0 where [lo, hi] contains 0 (the minimum of an even power), else -DBL_MAX
    floor = ws.take((m, n))
    np.subtract((lo < 0) & (hi >= 0), 1.0, out=floor)
    np.multiply(floor, _DBL_MAX, out=floor)
    for k in range(2, degree + 1):
        np.multiply(power, ends, out=x)  # (-d * e, u * e) for the enclosure [d, u] of e**(k-1)
        np.negative(x, out=neg)
        np.fmax(x[0], neg[1], out=power[0])  # -min(d * e, u * e)
        np.fmax(neg[0], x[1], out=power[1])  # max(d * e, u * e)
        _next_up(power, x)
        if k % 2:  # odd power: increasing
            table[0, :, k - 1] = power[0, 0]
            table[1, :, k - 1] = power[1, 1]
        else:  # even power: |x|**k >= 0
            np.minimum(power[0], 0.0, out=power[0])
            np.maximum(power[0, 0], power[0, 1], out=table[0, :, k - 1])
            np.maximum(table[0, :, k - 1], floor, out=table[0, :, k - 1])
            np.maximum(power[1, 0], power[1, 1], out=table[1, :, k - 1])
    return table


class FloatIntervalEvaluator:
    """Encloses the ranges of polynomials over many boxes at once (float64, outward rounding)."""

    chunk = None  # boxes per pass; None: about 2**17 pool entries (cache-sized scratch)

    def __init__(self, polynomials, nvars):
        """Compile ``polynomials``: (exponents, coefficients) pairs in ``nvars`` variables.

        exponents: int tuples of length nvars (>= 0); coefficients: exact rationals (flint.fmpq,
        Fraction or int), one per term. Repeated exponents are summed exactly; zero terms dropped.
        """
        nvars = int(nvars)
        if nvars < 0:
            raise SystemError_(f"must be >= 0, got {nvars}", field="nvars")
        self.nvars = nvars
        self.npolys = len(polynomials)
        monomial_index = {}
        terms = []  # (poly, monomial index or -1 for the constant, exact coefficient)
        max_deg = [0] * nvars
        for i, pair in enumerate(polynomials):
            try:
                exponents, coefficients = pair
            except (TypeError, ValueError):
                raise SystemError_(f"expected an (exponents, coefficients) pair, got {pair!r}",
                                   field=f"polynomials[{i}]") from None
            exponents = list(exponents)
            coefficients = list(coefficients)
            if len(exponents) != len(coefficients):
                raise SystemError_(f"{len(exponents)} exponent tuples but {len(coefficients)} "
                                   f"coefficients", field=f"polynomials[{i}]")
            combined = {}
            for j, (e, c) in enumerate(zip(exponents, coefficients)):
                try:
                    e = tuple(operator.index(k) for k in e)
                except TypeError:
                    e = None
                if e is None or len(e) != nvars or min(e, default=0) < 0:
                    raise SystemError_(f"expected {nvars} integers >= 0, got {exponents[j]!r}",
                                       field=f"polynomials[{i}].exponents[{j}]")
                c = _as_fraction(c, f"polynomials[{i}].coefficients[{j}]")
                combined[e] = combined.get(e, Fraction(0)) + c
            for e, c in combined.items():
                if c == 0:
                    continue
                if any(e):
                    u = monomial_index.setdefault(e, len(monomial_index))
                    for v, k in enumerate(e):
                        max_deg[v] = max(max_deg[v], k)
                else:
                    u = -1
                terms.append((i, u, c))
        self.max_degree = tuple(max_deg)
        self._stride = max(max_deg, default=0)  # power table row of x_v**k: v * stride + k - 1
        self._compile_monomials(list(monomial_index))
        self._compile_terms(terms)
        if self.chunk is None:
            fit = (1 << 17) // max(self._pool_size, 1)
            self.chunk = min(8192, max(512, 1 << (fit.bit_length() - 1)))  # a power of 2

    def _compile_monomials(self, monomials):
        """Order monomials by factor count (descending) so each product step works on a prefix."""
        factors = [[v * self._stride + k - 1 for v, k in enumerate(e) if k] for e in monomials]
        order = sorted(range(len(monomials)), key=lambda u: -len(factors[u]))
        self._monomial_rank = {u: r for r, u in enumerate(order)}
        self._nmonomials = len(monomials)
        nfac = max((len(f) for f in factors), default=0)
        self._factor_steps = []  # per step j: power-table rows of factor j, for a prefix
        for j in range(nfac):
            rows = [factors[u][j] for u in order if len(factors[u]) > j]
            self._factor_steps.append(np.array(rows, dtype=np.intp))

    def _compile_terms(self, terms):
        """Lay out the pool of summands and the sums.

        Pool rows: monomials, then terms with a float coefficient (not +-1), then terms with a
        bracketed coefficient, then constants. A term c * m is |c| * m with its ends swapped when
        c < 0 (-[lo, hi] = [-hi, -lo] is (hi, -lo) in stacked form); with c = +-1 it is monomial
        m itself, read with swapped ends or not.
        """
        point, bracket, constants = [], [], []
        summands = [[] for _ in range(self.npolys)]  # per poly: (pool row, swapped)
        for poly, u, c in terms:
            if u < 0:
                constants.append((poly, _bracket(c)))
                continue
            r = self._monomial_rank[u]
            c_lo, c_hi = _bracket(abs(c))
            if c_lo == c_hi == 1:
                summands[poly].append((r, c < 0))
            elif c_lo == c_hi:
                point.append((poly, r, c < 0, c_lo, c_hi))
            else:
                bracket.append((poly, r, c < 0, c_lo, c_hi))
        size = self._nmonomials + len(point) + len(bracket) + len(constants)
        self._pool_size = size

        def rows(picks):
            """(2, k) rows of the flattened (2 * size) pool: ends swapped where flagged."""
            r = np.array([p[0] for p in picks], dtype=np.intp).reshape(-1)
            s = np.array([p[1] for p in picks], dtype=bool).reshape(-1)
            return np.stack([np.where(s, size + r, r), np.where(s, r, size + r)])

        self._groups = []  # (bracketed?, first pool row, source rows, |c| lower, |c| upper)
        start = self._nmonomials
        for is_bracket, group in ((False, point), (True, bracket)):
            if not group:
                continue
            self._groups.append((is_bracket, start, rows([(t[1], t[2]) for t in group]),
                                 np.array([t[3] for t in group]).reshape(-1, 1),
                                 np.array([t[4] for t in group]).reshape(-1, 1)))
            for n, t in enumerate(group):
                summands[t[0]].append((start + n, False))
            start += len(group)
        self._const_start = start
        self._constants = np.array([[-b[0] for _, b in constants],
                                    [b[1] for _, b in constants]]).reshape(2, -1, 1)
        for n, (poly, _) in enumerate(constants):
            summands[poly].insert(0, (start + n, False))  # each sum starts from its constant
        order = sorted(range(self.npolys), key=lambda p: -len(summands[p]))
        self._poly_order = np.array(order, dtype=np.intp)
        nslots = max((len(s) for s in summands), default=0)
        self._sum_steps = []  # per step j: (2, k) pool rows of summand j, for a prefix of polys
        for j in range(nslots):
            self._sum_steps.append(rows([summands[p][j] for p in order if len(summands[p]) > j]))

    def evaluate(self, lo, hi):
        """Enclosures (out_lo, out_hi), shape (nboxes, npolys), of every polynomial over every box.

        lo, hi: float64 arrays of shape (nboxes, nvars) with lo <= hi. NaN endpoints are read as
        unbounded; an enclosure may have infinite ends (overflow, infinite boxes), never NaN.
        """
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        if lo.shape != hi.shape or lo.ndim != 2 or lo.shape[1] != self.nvars:
            raise BoxError(f"lo and hi must both have shape (nboxes, {self.nvars}), "
                           f"got {lo.shape} and {hi.shape}", field="lo, hi")
        bad = np.argwhere(lo > hi)
        if len(bad):
            i, v = bad[0]
            raise BoxError(f"inverted: lo = {lo[i, v]!r} > hi = {hi[i, v]!r}",
                           field=f"box {i}, variable {v}")
        nboxes = lo.shape[0]
        sums = np.empty((2, self.npolys, nboxes))
        ws = _arena()
        with np.errstate(all="ignore"):
            for a in range(0, nboxes, self.chunk):
                b = min(a + self.chunk, nboxes)
                ws.reset()
                sums[:, :, a:b] = self._evaluate_chunk(lo[a:b].T, hi[a:b].T, ws)
        out_lo = np.empty((nboxes, self.npolys))
        out_hi = np.empty((nboxes, self.npolys))
        with np.errstate(invalid="ignore"):
            out_lo[:, self._poly_order] = np.subtract(0.0, sums[0]).T  # 0 - 0 is +0
        out_hi[:, self._poly_order] = sums[1].T
        out_lo[np.isnan(out_lo)] = _NEG_INF  # NaN intervals mean the whole line
        out_hi[np.isnan(out_hi)] = _POS_INF
        return out_lo, out_hi

    def _evaluate_chunk(self, lo, hi, ws):
        """Stacked (-lo, hi) sums (2, npolys, n) in ``_poly_order`` rows, from lo, hi (nvars, n)."""
        n = lo.shape[1]
        # NaN -> unbounded; a lower end +inf (upper end -inf) holds no real point: clamp it to
        # the largest float so that the stored ends stay > -inf
        box_lo = np.minimum(lo, _DBL_MAX, out=ws.take(lo.shape))
        np.copyto(box_lo, _NEG_INF, where=np.isnan(box_lo))
        box_hi = np.maximum(hi, -_DBL_MAX, out=ws.take(hi.shape))
        np.copyto(box_hi, _POS_INF, where=np.isnan(box_hi))
        table = _power_table(box_lo, box_hi, self._stride, ws).reshape(2, -1, n)
        # monomials: one product step per factor, on a prefix of the monomials
        pool = ws.take((2, self._pool_size, n))
        nm = self._nmonomials
        if nm:
            np.take(table, self._factor_steps[0], axis=1, out=pool[:, :nm], mode="clip")
            for rows in self._factor_steps[1:]:
                k = len(rows)
                factor = np.take(table, rows, axis=1, out=ws.take((2, k, n)), mode="clip")
                _mul(pool[:, :k], factor, pool[:, :k], ws)
        flat = pool.reshape(2 * self._pool_size, n)
        # |c| * monomial for float coefficients, then bracketed ones: [c_lo, c_hi] with 0 <= c_lo
        for is_bracket, start, rows, c_lo, c_hi in self._groups:
            k = len(c_lo)
            x = np.take(flat, rows, axis=0, out=ws.take((2, k, n)), mode="clip")
            dest = pool[:, start:start + k]
            np.multiply(x, c_lo, out=dest)
            if is_bracket:  # 0 * inf (c_lo = 0) is a NaN that fmax skips: c_hi * x covers it
                np.fmax(dest, np.multiply(x, c_hi, out=x), out=dest)
            _next_up(dest, x)
        pool[:, self._const_start:] = self._constants
        # sums: polynomials ordered by term count, so each step adds to a prefix
        sums = ws.take((2, self.npolys, n))
        sums[...] = 0.0
        if self._sum_steps:
            first = self._sum_steps[0]
            np.take(flat, first, axis=0, out=sums[:, :first.shape[1]], mode="clip")
            for rows in self._sum_steps[1:]:
                part = sums[:, :rows.shape[1]]
                summand = np.take(flat, rows, axis=0, out=ws.take(rows.shape + (n,)), mode="clip")
                np.add(part, summand, out=part)
                _next_up(part, ws.take(part.shape))
        return sums


def exclude_mask(evaluator, lo, hi):
    """Boolean (nboxes,): True where some polynomial certainly has no zero in the box.

    True is a proof (an enclosure excludes 0); False means undecided, never "has a root".
    """
    out_lo, out_hi = evaluator.evaluate(lo, hi)
    return np.any((out_lo > 0) | (out_hi < 0), axis=1)
