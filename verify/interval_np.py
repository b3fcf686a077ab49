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


def _next_down(x):
    """In place: x <- nextafter(x, -inf), as -nextafter(-x, +inf) (negation is exact)."""
    np.negative(x, out=x)
    _next_up(x)
    return np.negative(x, out=x)


def _mul(al, ah, bl, bh):
    """Outward-rounded interval product [al, ah] * [bl, bh] (arrays broadcast).

    A 0 * inf endpoint product is NaN; fmin/fmax skip it, which is sound because the finite
    factor's other endpoint product is also taken. The result is NaN only when every endpoint
    product is 0 * inf; a NaN interval means the whole line (and stays NaN through + and *).
    """
    p1 = al * bl
    p2 = al * bh
    p3 = ah * bl
    p4 = ah * bh
    lo = np.fmin(np.fmin(p1, p2), np.fmin(p3, p4))
    hi = np.fmax(np.fmax(p1, p2, out=p1), np.fmax(p3, p4, out=p3), out=p1)
    return _next_down(lo), _next_up(hi)


def _magnitude_powers(a, degree):
    """Lists of lower and upper float bounds of a**k, k = 1..degree (index k), for floats a >= 0."""
    dn = [None, a]
    up = [None, a]
    for _ in range(2, degree + 1):
        # a product of non-negatives is >= 0: clamping the rounded-down bound at 0 keeps it valid
        dn.append(np.maximum(_next_down(dn[-1] * a), 0.0))
        up.append(_next_up(up[-1] * a))
    return dn, up


def _interval_powers(lo, hi, degree):
    """Lists (plo, phi), index k = 1..degree, of outward enclosures of [lo, hi]**k."""
    plo = [None, lo]
    phi = [None, hi]
    if degree < 2:
        return plo, phi
    lo_dn, lo_up = _magnitude_powers(np.abs(lo), degree)
    hi_dn, hi_up = _magnitude_powers(np.abs(hi), degree)
    lo_neg = lo < 0
    hi_neg = hi < 0
    straddles = lo_neg & ~hi_neg
    for k in range(2, degree + 1):
        if k % 2:  # odd power: increasing
            plo.append(np.where(lo_neg, -lo_up[k], lo_dn[k]))
            phi.append(np.where(hi_neg, -hi_dn[k], hi_up[k]))
        else:  # even power: |x|**k, lower end 0 when the interval contains 0
            kl = np.where(hi_neg, hi_dn[k], lo_dn[k])
            kl[straddles] = 0.0
            plo.append(kl)
            phi.append(np.where(straddles, np.fmax(lo_up[k], hi_up[k]),
                                np.where(hi_neg, lo_up[k], hi_up[k])))
    return plo, phi


class FloatIntervalEvaluator:
    """Encloses the ranges of polynomials over many boxes at once (float64, outward rounding)."""

    chunk = 2048  # boxes per pass: keeps the working arrays in cache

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
        """Group terms by coefficient kind (+-1, float, bracket), then lay out the sums."""
        nm = self._nmonomials
        groups = {"unit": [], "point": [], "bracket": []}
        constants = []
        for t in terms:
            poly, u, c = t
            if u < 0:
                constants.append(t)
                continue
            c_lo, c_hi = _bracket(c)
            kind = "unit" if abs(c) == 1 else "point" if c_lo == c_hi else "bracket"
            r = self._monomial_rank[u]
            # rows of the stacked monomial array [lo; hi]: for c > 0 the product's lower end
            # comes from the monomial's lower end, for c < 0 from its upper end
            src = (r, nm + r) if c > 0 else (nm + r, r)
            groups[kind].append((poly, src, c_lo, c_hi))
        self._groups = []  # (kind, first row, src_lo, src_hi, c_lo, c_hi)
        row_of = []  # (poly, term row)
        start = 0
        for kind in ("unit", "point", "bracket"):
            g = groups[kind]
            if not g:
                continue
            self._groups.append((kind, start,
                                 np.array([x[1][0] for x in g], dtype=np.intp),
                                 np.array([x[1][1] for x in g], dtype=np.intp),
                                 np.array([x[2] for x in g])[:, None],
                                 np.array([x[3] for x in g])[:, None]))
            row_of += [(x[0], start + n) for n, x in enumerate(g)]
            start += len(g)
        self._const_start = start
        self._const_lo = np.array([_bracket(t[2])[0] for t in constants])[:, None]
        self._const_hi = np.array([_bracket(t[2])[1] for t in constants])[:, None]
        self._nrows = start + len(constants)
        slots = [[] for _ in range(self.npolys)]
        for n, t in enumerate(constants):
            slots[t[0]].append(start + n)  # each sum starts from its constant
        for poly, row in row_of:
            slots[poly].append(row)
        order = sorted(range(self.npolys), key=lambda p: -len(slots[p]))
        self._poly_order = np.array(order, dtype=np.intp)
        nslots = max((len(s) for s in slots), default=0)
        self._sum_steps = []  # per step j: term rows of summand j, for a prefix of polynomials
        for j in range(nslots):
            rows = [slots[p][j] for p in order if len(slots[p]) > j]
            self._sum_steps.append(np.array(rows, dtype=np.intp))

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
        with np.errstate(all="ignore"):
            # boxes along the last axis; NaN -> unbounded; a lower end +inf (upper end -inf) holds
            # no real point: clamp it to the largest float so lower ends stay < +inf throughout
            lo = np.ascontiguousarray(lo.T)
            hi = np.ascontiguousarray(hi.T)
            lo[np.isnan(lo)] = _NEG_INF
            hi[np.isnan(hi)] = _POS_INF
            np.minimum(lo, _DBL_MAX, out=lo)
            np.maximum(hi, -_DBL_MAX, out=hi)
            out_lo = np.zeros((self.npolys, nboxes))
            out_hi = np.zeros((self.npolys, nboxes))
            for a in range(0, nboxes, self.chunk):
                b = min(a + self.chunk, nboxes)
                slo, shi = self._evaluate_chunk(lo[:, a:b], hi[:, a:b])
                out_lo[self._poly_order, a:b] = slo
                out_hi[self._poly_order, a:b] = shi
        out_lo[np.isnan(out_lo)] = _NEG_INF  # NaN intervals mean the whole line
        out_hi[np.isnan(out_hi)] = _POS_INF
        return np.ascontiguousarray(out_lo.T), np.ascontiguousarray(out_hi.T)

    def _evaluate_chunk(self, lo, hi):
        """Sums, shape (npolys, n) in ``_poly_order``, for boxes lo, hi of shape (nvars, n)."""
        n = lo.shape[1]
        nm = self._nmonomials
        # power table: row v * stride + k - 1 encloses x_v ** k
        table_lo = np.empty((self.nvars * self._stride, n))
        table_hi = np.empty_like(table_lo)
        for v, d in enumerate(self.max_degree):
            plo, phi = _interval_powers(lo[v], hi[v], d)
            for k in range(1, d + 1):
                table_lo[v * self._stride + k - 1] = plo[k]
                table_hi[v * self._stride + k - 1] = phi[k]
        # monomials, stacked [lo; hi]: one product step per factor, on a prefix of monomials
        mono = np.empty((2 * nm, n))
        if nm:
            mono[:nm] = table_lo[self._factor_steps[0]]
            mono[nm:] = table_hi[self._factor_steps[0]]
            for rows in self._factor_steps[1:]:
                k = len(rows)
                mono[:k], mono[nm:nm + k] = _mul(mono[:k], mono[nm:nm + k],
                                                 table_lo[rows], table_hi[rows])
        # terms: coefficient times monomial, grouped by coefficient kind
        tlo = np.empty((self._nrows, n))
        thi = np.empty_like(tlo)
        for kind, start, src_lo, src_hi, c_lo, c_hi in self._groups:
            stop = start + len(src_lo)
            a = mono[src_lo]
            b = mono[src_hi]
            if kind == "unit":  # exact
                np.multiply(a, c_lo, out=tlo[start:stop])
                np.multiply(b, c_hi, out=thi[start:stop])
                continue
            if kind == "point":
                np.multiply(a, c_lo, out=tlo[start:stop])
                np.multiply(b, c_hi, out=thi[start:stop])
            else:  # c_lo, c_hi of one sign (a bracket of a nonzero rational never straddles 0)
                np.fmin(a * c_lo, a * c_hi, out=tlo[start:stop])
                np.fmax(b * c_lo, b * c_hi, out=thi[start:stop])
            _next_down(tlo[start:stop])
            _next_up(thi[start:stop])
        tlo[self._const_start:] = self._const_lo
        thi[self._const_start:] = self._const_hi
        # sums: polynomials ordered by term count, so each step adds to a prefix
        slo = np.zeros((self.npolys, n))
        shi = np.zeros((self.npolys, n))
        if self._sum_steps:
            first = self._sum_steps[0]
            slo[:len(first)] = tlo[first]
            shi[:len(first)] = thi[first]
            for rows in self._sum_steps[1:]:
                k = len(rows)
                _next_down(np.add(slo[:k], tlo[rows], out=slo[:k]))
                _next_up(np.add(shi[:k], thi[rows], out=shi[:k]))
        return slo, shi


def exclude_mask(evaluator, lo, hi):
    """Boolean (nboxes,): True where some polynomial certainly has no zero in the box.

    True is a proof (an enclosure excludes 0); False means undecided, never "has a root".
    """
    out_lo, out_hi = evaluator.evaluate(lo, hi)
    return np.any((out_lo > 0) | (out_hi < 0), axis=1)
