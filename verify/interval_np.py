"""Encloses the ranges of polynomials over many boxes at once, in float64 with outward rounding.

Guarantee: for every box [lo, hi] (lo <= hi componentwise) and every real point x in it,
each polynomial's exact value p(x) lies in the returned [out_lo, out_hi]. The enclosure is the
natural interval extension of the term sum (interval integer powers, products, sums), so it is
valid but may be wide: it does not guarantee tightness, and it never claims that a bound is
attained.

How: every float operation is followed by one step of ``numpy.nextafter`` outward (lower end
towards -inf, upper end towards +inf). Under IEEE 754 round-to-nearest the rounded result is
within half an ulp of the exact one, so one step outward encloses it. Limits:

- assumes the FPU is in round-to-nearest mode (the IEEE default; nothing here changes it);
- assumes no fused multiply-add contraction (numpy's ufuncs perform one rounding per operation);
- floats are only rounding-outward enclosures here; coefficients are exact rationals bracketed by
  two floats checked by exact comparison;
- non-finite input or overflow gives infinite bounds (NaN input is read as the whole line), never
  a finite wrong bound. arb (python-flint) stays the reference engine; this one screens boxes.
"""

from decimal import Decimal
from fractions import Fraction
from numbers import Rational

import numpy as np

__all__ = ["FloatIntervalEvaluator", "exclude_mask", "outward_float_bounds"]

_NEG_INF = -np.inf
_POS_INF = np.inf
_DBL_MAX = np.finfo(np.float64).max


def _as_fraction(q):
    """An exact Fraction for an fmpq, fmpz, int, Fraction, Decimal or finite float."""
    if isinstance(q, Fraction):
        return q
    if isinstance(q, Rational):
        return Fraction(q)
    if hasattr(q, "p") and hasattr(q, "q"):  # flint.fmpq
        return Fraction(int(q.p), int(q.q))
    if isinstance(q, (float, Decimal)):
        if not (q.is_finite() if isinstance(q, Decimal) else np.isfinite(q)):
            raise ValueError(f"expected a finite exact number, got {q!r}")
        return Fraction(q)
    try:
        n = int(q)  # flint.fmpz and other integer types
        if n == q:
            return Fraction(n)
    except (TypeError, ValueError):
        pass
    raise ValueError(f"expected an exact rational (fmpq, Fraction or int), got {q!r}")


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
    return _bracket(_as_fraction(q_lo))[0], _bracket(_as_fraction(q_hi))[1]


def _next_up(x):
    """In place: x <- nextafter(x, +inf), bit for bit, by stepping the IEEE bit pattern (fast)."""
    np.add(x, 0.0, out=x)  # -0 -> +0 (round-to-nearest), so the step below never wraps
    np.minimum(x, _DBL_MAX, out=x)  # +inf -> DBL_MAX, which steps back to +inf; NaN stays NaN
    bits = x.view(np.int64)
    step = bits >> 63  # 0 for x >= 0, -1 for x < 0
    step |= 1  # +1 (magnitude up) or -1 (magnitude down)
    bits += step
    return x


# Internal form: an interval [lo, hi] is stored stacked on axis 0 as (-lo, hi), so both ends round
# the same way (up) in one call. Invariants: both stored ends are > -inf, or both are NaN (the
# whole line); NaN arises only from products whose endpoint products are all 0 * inf.


def _mul(a, b):
    """Outward-rounded interval product of stacked (-lo, hi) arrays a and b (same shape).

    Endpoint products p = (lo or hi) * (lo or hi): from x = a * b = (p_ll, p_hh) and
    y = a * b[::-1] = (-p_lh, -p_hl), hi = max p and -lo = max -p. fmax/fmin skip a NaN
    (0 * inf) endpoint product, which is sound: the other endpoint products are still taken.
    """
    x = a * b
    y = a * b[::-1]
    out = np.empty_like(x)
    lo = np.fmin(x[0], x[1])
    np.negative(lo, out=lo)
    np.fmax(np.fmax(y[0], y[1], out=out[0]), lo, out=out[0])
    hi = np.fmin(y[0], y[1], out=y[0])
    np.negative(hi, out=hi)
    np.fmax(np.fmax(x[0], x[1], out=out[1]), hi, out=out[1])
    return _next_up(out)


def _power_table(lo, hi, degree):
    """Stacked (-lo, hi) enclosures of [lo, hi]**k, shape (2, degree, m, n), for k = 1..degree.

    lo, hi: shape (m, n). Powers of the end magnitudes are computed by repeated outward-rounded
    multiplication; even powers of an interval containing 0 have lower end 0.
    """
    table = np.empty((2, degree) + lo.shape)
    table[0, 0] = -lo
    table[1, 0] = hi
    if degree < 2:
        return table
    mag = np.stack([np.abs(lo), np.abs(hi)])  # (2 ends, m, n)
    # chain[0] = -(lower bound of |end|**k), chain[1] = upper bound; both round up
    chain = np.stack([-mag, mag])
    lo_neg = lo < 0
    hi_neg = hi < 0
    straddles = lo_neg & ~hi_neg
    for k in range(2, degree + 1):
        chain = _next_up(chain * mag)
        np.minimum(chain[0], 0.0, out=chain[0])  # |end|**k >= 0
        (ndn_lo, ndn_hi), (up_lo, up_hi) = chain
        if k % 2:  # odd power: increasing
            table[0, k - 1] = np.where(lo_neg, up_lo, ndn_lo)
            table[1, k - 1] = np.where(hi_neg, ndn_hi, up_hi)
        else:  # even power: |x|**k
            table[0, k - 1] = np.where(straddles, 0.0, np.where(hi_neg, ndn_hi, ndn_lo))
            table[1, k - 1] = np.where(straddles, np.fmax(up_lo, up_hi),
                                       np.where(hi_neg, up_lo, up_hi))
    return table


class FloatIntervalEvaluator:
    """Encloses the ranges of polynomials over many boxes at once (float64, outward rounding)."""

    chunk = 2048  # boxes per pass over the terms: keeps the working arrays in cache

    def __init__(self, polynomials, nvars):
        """Compile ``polynomials``, a sequence of (exponents, coefficients) pairs in ``nvars`` variables.

        exponents: int tuples of length nvars (>= 0); coefficients: exact rationals (flint.fmpq,
        Fraction or int), one per term. Repeated exponents are summed exactly; zero terms dropped.
        """
        nvars = int(nvars)
        if nvars < 0:
            raise ValueError(f"nvars must be >= 0, got {nvars}")
        self.nvars = nvars
        self.npolys = len(polynomials)
        monomial_index = {}
        terms = []  # (poly, monomial index or -1 for the constant, exact coefficient)
        max_deg = [0] * nvars
        for i, pair in enumerate(polynomials):
            try:
                exponents, coefficients = pair
            except (TypeError, ValueError):
                raise ValueError(f"polynomial {i}: expected an (exponents, coefficients) pair, "
                                 f"got {pair!r}") from None
            exponents = list(exponents)
            coefficients = list(coefficients)
            if len(exponents) != len(coefficients):
                raise ValueError(f"polynomial {i}: {len(exponents)} exponent tuples but "
                                 f"{len(coefficients)} coefficients")
            combined = {}
            for j, (e, c) in enumerate(zip(exponents, coefficients)):
                e = tuple(int(k) for k in e)
                if len(e) != nvars or min(e, default=0) < 0:
                    raise ValueError(f"polynomial {i}, term {j}: exponents must be {nvars} "
                                     f"integers >= 0, got {e!r}")
                combined[e] = combined.get(e, Fraction(0)) + _as_fraction(c)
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
        bracketed coefficient, then constants. A term c * m with c = +-1 is monomial m itself,
        its ends swapped when c < 0 (-[lo, hi] = [-hi, -lo] is (hi, -lo) in stacked form).
        """
        nm = self._nmonomials
        point, bracket, constants = [], [], []
        summands = [[] for _ in range(self.npolys)]  # per poly: (pool row, swapped)
        for poly, u, c in terms:
            c_lo, c_hi = _bracket(abs(c))
            swap = c < 0
            if u < 0:
                constants.append((poly, _bracket(c)))
                continue
            r = self._monomial_rank[u]
            if abs(c) == 1:
                summands[poly].append((r, swap))
            elif c_lo == c_hi:
                point.append((poly, r, swap, c_lo))
            else:
                bracket.append((poly, r, swap, c_lo, c_hi))
        pool = nm

        def sources(group):
            # stacked (2, k) rows of the stacked (2 * nm) monomial array, ends swapped for c < 0
            r = np.array([t[1] for t in group], dtype=np.intp)
            s = np.array([t[2] for t in group], dtype=bool)
            return np.stack([np.where(s, nm + r, r), np.where(s, r, nm + r)])

        self._point_terms = (pool, sources(point), np.array([t[3] for t in point])[:, None])
        summands_rows = [(t[0], pool + n) for n, t in enumerate(point)]
        pool += len(point)
        self._bracket_terms = (pool, sources(bracket), np.array([t[3] for t in bracket])[:, None],
                         np.array([t[4] for t in bracket])[:, None])
        summands_rows += [(t[0], pool + n) for n, t in enumerate(bracket)]
        pool += len(bracket)
        self._const_start = pool
        self._constants = np.array([[-b[0] for _, b in constants],
                                    [b[1] for _, b in constants]]).reshape(2, -1, 1)
        for n, (poly, _) in enumerate(constants):
            summands[poly].insert(0, (pool + n, False))  # each sum starts from its constant
        pool += len(constants)
        for poly, row in summands_rows:
            summands[poly].append((row, False))
        self._pool_size = pool
        order = sorted(range(self.npolys), key=lambda p: -len(summands[p]))
        self._poly_order = np.array(order, dtype=np.intp)
        nslots = max((len(s) for s in summands), default=0)
        self._sum_steps = []  # per step j: (2, k) rows of the stacked pool, for a prefix of polys
        for j in range(nslots):
            picks = [summands[p][j] for p in order if len(summands[p]) > j]
            self._sum_steps.append(np.array([[pool + r if s else r for r, s in picks],
                                             [r if s else pool + r for r, s in picks]],
                                            dtype=np.intp))

    def evaluate(self, lo, hi):
        """Enclosures (out_lo, out_hi), shape (nboxes, npolys), of every polynomial over every box.

        lo, hi: float64 arrays of shape (nboxes, nvars) with lo <= hi. NaN endpoints are read as
        unbounded; an enclosure may have infinite ends (overflow, infinite boxes), never NaN.
        """
        lo = np.array(lo, dtype=np.float64, ndmin=2)
        hi = np.array(hi, dtype=np.float64, ndmin=2)
        if lo.shape != hi.shape or lo.ndim != 2 or lo.shape[1] != self.nvars:
            raise ValueError(f"lo and hi must both have shape (nboxes, {self.nvars}), "
                             f"got {lo.shape} and {hi.shape}")
        nboxes = lo.shape[0]
        sums = np.empty((2, self.npolys, nboxes))
        with np.errstate(all="ignore"):
            # boxes along the last axis; NaN -> unbounded; a lower end +inf (upper end -inf) holds
            # no real point: clamp it to the largest float so the stored ends stay > -inf
            lo = np.ascontiguousarray(lo.T)
            hi = np.ascontiguousarray(hi.T)
            lo[np.isnan(lo)] = _NEG_INF
            hi[np.isnan(hi)] = _POS_INF
            np.minimum(lo, _DBL_MAX, out=lo)
            np.maximum(hi, -_DBL_MAX, out=hi)
            table = _power_table(lo, hi, self._stride)  # (2, stride, nvars, nboxes)
            table = np.ascontiguousarray(table.transpose(0, 2, 1, 3)).reshape(2, -1, nboxes)
            for a in range(0, nboxes, self.chunk):
                b = min(a + self.chunk, nboxes)
                sums[:, :, a:b] = self._evaluate_chunk(table[:, :, a:b])
        out_lo = np.empty((nboxes, self.npolys))
        out_hi = np.empty((nboxes, self.npolys))
        out_lo[:, self._poly_order] = np.subtract(0.0, sums[0]).T  # 0 - 0 is +0
        out_hi[:, self._poly_order] = sums[1].T
        out_lo[np.isnan(out_lo)] = _NEG_INF  # NaN intervals mean the whole line
        out_hi[np.isnan(out_hi)] = _POS_INF
        return out_lo, out_hi

    def _evaluate_chunk(self, table):
        """Stacked sums, shape (2, npolys, n) in ``_poly_order``, from a power table chunk."""
        n = table.shape[2]
        nm = self._nmonomials
        pool = np.empty((2, self._pool_size, n))
        # monomials: one product step per factor, on a prefix of the monomials
        if nm:
            pool[:, :nm] = table[:, self._factor_steps[0]]
            for rows in self._factor_steps[1:]:
                k = len(rows)
                pool[:, :k] = _mul(pool[:, :k], table[:, rows])
        mono = pool[:, :nm].reshape(2 * nm, n)
        # terms with a float coefficient |c| (c < 0 swaps the ends)
        start, src, c = self._point_terms
        if len(c):
            stop = start + len(c)
            pool[:, start:stop] = _next_up(mono[src] * c)
        # terms with a bracketed coefficient |c| in [c_lo, c_hi], 0 <= c_lo
        start, src, c_lo, c_hi = self._bracket_terms
        if len(c_lo):
            stop = start + len(c_lo)
            x = mono[src]
            pool[:, start:stop] = _next_up(np.fmax(x * c_lo, x * c_hi))
        pool[:, self._const_start:] = self._constants
        # sums: polynomials ordered by term count, so each step adds to a prefix
        flat = pool.reshape(2 * self._pool_size, n)
        sums = np.zeros((2, self.npolys, n))
        if self._sum_steps:
            first = self._sum_steps[0]
            sums[:, :first.shape[1]] = flat[first]
            for rows in self._sum_steps[1:]:
                part = sums[:, :rows.shape[1]]
                np.add(part, flat[rows], out=part)
                _next_up(part)
        return sums


def exclude_mask(evaluator, lo, hi):
    """Boolean (nboxes,): True where some polynomial certainly has no zero in the box.

    True is a proof (an enclosure excludes 0); False means undecided, never "has a root".
    """
    out_lo, out_hi = evaluator.evaluate(lo, hi)
    return np.any((out_lo > 0) | (out_hi < 0), axis=1)
