"""The trusted arithmetic of the checker, the one module an auditor reads first.

Exact rationals (``fractions.Fraction``) and mpmath's interval context (a private instance per
document) for + - * / of intervals with outward rounding at the certificate's precision; every
predicate on intervals is decided on exact endpoints (certainly true, or it fails). Compiled
polynomials, their natural and mean-value forms, the Krawczyk operator and the projection
contraction are built from these operations only."""

from __future__ import annotations

import heapq
from fractions import Fraction

from mpmath import libmp
from mpmath.ctx_iv import MPIntervalContext


def _derivative(poly: dict, k: int) -> dict:
    """Exact partial derivative of ``{exponents: Fraction}`` in the k-th name."""
    out: dict = {}
    for exps, coef in poly.items():
        e = exps[k]
        if e:
            key = exps[:k] + (e - 1,) + exps[k + 1:]
            out[key] = out.get(key, Fraction(0)) + coef * e
    return {e: c for e, c in out.items() if c != 0}

def _add(a: dict, b: dict, sign: int = 1) -> dict:
    """Exact a + sign * b of ``{exponents: Fraction}`` polynomials."""
    out = dict(a)
    for exps, coef in b.items():
        out[exps] = out.get(exps, Fraction(0)) + sign * coef
    return {e: c for e, c in out.items() if c != 0}

def _endpoint(mpf) -> Fraction | None:
    """Exact value of an mpmath endpoint; None for an infinite or NaN endpoint."""
    sign, man, exp, _ = mpf
    if not man:
        return Fraction(0) if mpf == libmp.fzero else None
    value = Fraction(man << exp) if exp >= 0 else Fraction(man, 1 << -exp)
    return -value if sign else value

def _lower(x) -> Fraction | None:
    return _endpoint(x._mpi_[0])

def _upper(x) -> Fraction | None:
    return _endpoint(x._mpi_[1])

def _strictly_inside(x, lo: Fraction, hi: Fraction) -> bool:
    a, b = _lower(x), _upper(x)
    return a is not None and b is not None and lo < a and b < hi

def _inside(x, lo: Fraction, hi: Fraction) -> bool:
    a, b = _lower(x), _upper(x)
    return a is not None and b is not None and lo <= a and b <= hi

def _meet(lo: Fraction, hi: Fraction, a: Fraction | None, b: Fraction | None):
    """[lo, hi] met with [a, b] (None: unbounded), or None if empty."""
    lo = lo if a is None else max(lo, a)
    hi = hi if b is None else min(hi, b)
    return (lo, hi) if lo <= hi else None

def _excludes_zero(x) -> bool:
    a, b = _lower(x), _upper(x)
    return (b is not None and b < 0) or (a is not None and a > 0)

def _magnitude(x) -> tuple:
    """(lower, upper) bounds of |v| over the interval x, exact (upper None if unbounded)."""
    a, b = _lower(x), _upper(x)
    if a is None or b is None:
        return Fraction(0), None
    return (Fraction(0) if a <= 0 <= b else min(abs(a), abs(b))), max(abs(a), abs(b))

def _box_inside(inner, outer) -> bool:
    return all(o[0] <= i[0] and i[1] <= o[1] for i, o in zip(inner, outer))

def _box_separated(p, q) -> bool:
    """Closed boxes p and q are disjoint: strictly separated in some component."""
    return any(a[1] < b[0] or b[1] < a[0] for a, b in zip(p, q))

def _point_in(point, box) -> int | None:
    """Index of the first component of ``point`` outside ``box``, or None if inside."""
    for i, (v, (lo, hi)) in enumerate(zip(point, box)):
        if not lo <= v <= hi:
            return i
    return None

class _Terms(list):
    """A compiled polynomial; ``cost`` = interval operations of one evaluation (terms + factors)."""

    cost = 0

class _Arith:
    """Interval arithmetic at one precision, in a private mpmath interval context.

    Work is bounded: every evaluation of a compiled polynomial, every Krawczyk matrix product and every
    projection step is charged to ``charge`` (operations x (1 + prec // 128), a proxy of mpmath's cost
    per operation at that precision), which raises LimitExceeded past ``Limits.max_interval_work``."""

    def __init__(self, prec: int, charge=None):
        self.ctx = MPIntervalContext()
        self.ctx.prec = prec
        self.zero = self.ctx.mpf(0)
        self.one = self.ctx.mpf(1)
        self.weight = 1 + prec // 128
        self._charge = charge

    def charge(self, ops: int) -> None:
        if self._charge is not None:
            self._charge(ops * self.weight)

    def num(self, q: Fraction):
        """Enclosure of an exact rational: mpf(p) / mpf(q), as intervals."""
        p = self.ctx.mpf(q.numerator)
        return p if q.denominator == 1 else p / self.ctx.mpf(q.denominator)

    def span(self, lo: Fraction, hi: Fraction):
        """Enclosure of the real interval [lo, hi]."""
        a = self.num(lo)
        b = a if hi == lo else self.num(hi)
        return self.ctx.make_mpf((a._mpi_[0], b._mpi_[1]))

    def intervals(self, box) -> list:
        return [self.span(lo, hi) for lo, hi in box]

    def points(self, point) -> list:
        return [self.num(v) for v in point]

    def fmt(self, x) -> str:
        return self.ctx.nstr(x, 12)

    def compile(self, poly: dict) -> list:
        """Term list [(coefficient enclosure, ((name index, exponent), ...)), ...]."""
        out = _Terms((self.num(c), tuple((i, e) for i, e in enumerate(exps) if e))
                     for exps, c in sorted(poly.items()))
        out.cost = len(out) + sum(len(m) for _, m in out)
        return out

    def _power(self, x, e: int):
        """Enclosure of {v**e : v in x}, from products of the endpoints (x**e is monotone in |v|)."""
        lo, hi = x._mpi_
        if e % 2 == 0:
            a, b = _endpoint(lo), _endpoint(hi)
            if a is not None and a >= 0:
                pass
            elif b is not None and b <= 0:
                lo, hi = libmp.mpf_neg(hi), libmp.mpf_neg(lo)
            else:
                neg_lo = libmp.mpf_neg(lo)
                na = _endpoint(neg_lo)
                hi = neg_lo if (na is None or (b is not None and na > b)) else hi
                lo = libmp.fzero
        return self.ctx.make_mpf((self._point_power(lo, e)._mpi_[0],
                                  self._point_power(hi, e)._mpi_[1]))

    def _point_power(self, v, e: int):
        base, result = self.ctx.make_mpf((v, v)), self.one
        while e:
            if e & 1:
                result = result * base
            e >>= 1
            if e:
                base = base * base
        return result

    def enclose(self, terms: list, values: list, cache: dict):
        """Natural interval extension of a compiled polynomial at interval ``values``."""
        self.charge(terms.cost if isinstance(terms, _Terms) else len(terms))
        total = self.zero
        for coef, monomial in terms:
            t = coef
            for i, e in monomial:
                if e == 1:
                    p = values[i]
                else:
                    p = cache.get((i, e))
                    if p is None:
                        p = cache[(i, e)] = self._power(values[i], e)
                t = t * p
            total = total + t
        return total

    def centred(self, system, i: int, box, centre, params):
        """Mean-value form F_i(c, P) + sum_j dF_i/dx_j(X, P) (X_j - c_j), for c in X (X convex)."""
        xs, cs = self.intervals(box), self.points(centre)
        total = self.enclose(system.F[i], cs + params, {})
        cache = {}
        for j, d in enumerate(system.J[i]):
            if d:
                total = total + self.enclose(d, xs + params, cache) * (xs[j] - cs[j])
        return total

    def project(self, system, box, params, passes: int):
        """The projection contraction of verify/solve/projection_np.py; the contracted box, or None if empty.

        For each equation and each term t_k = c * prod x^a with an unknown v of exponent 1 or 2 whose
        cofactor R = t_k / v^e excludes 0, every root has v^e in -(sum of the other terms) / R. The
        projections of one unknown, all from the box at the start of the equation, are met; the box
        (exact rationals) is updated after each equation. Every step is inclusion-isotone, so this
        (tighter) computation gives a subset of the producer's box.
        """
        n = len(box)
        current = [list(pair) for pair in box]
        for _ in range(passes):
            for terms in system.F:
                self.charge(3 * terms.cost + len(terms) ** 2)
                values = [self.span(lo, hi) for lo, hi in current] + params
                encs = [self._term(coef, monomial, values, None) for coef, monomial in terms]
                bounds = {}
                for k, (coef, monomial) in enumerate(terms):
                    for v, e in monomial:
                        if v >= n or e not in (1, 2):
                            continue
                        rest = self._term(coef, monomial, values, v)
                        if not _excludes_zero(rest):
                            continue
                        others = self.zero
                        for l, t in enumerate(encs):
                            if l != k:
                                others = others + t
                        q = (self.zero - others) / rest
                        lo, hi = bounds.get(v, current[v])
                        piece = (_meet(lo, hi, _lower(q), _upper(q)) if e == 1
                                 else self._square_preimage(_lower(q), _upper(q), lo, hi))
                        if piece is None:
                            return None
                        bounds[v] = piece
                for v, pair in bounds.items():
                    current[v] = list(pair)
        return current

    def _term(self, coef, monomial, values, skip):
        t = coef
        for i, e in monomial:
            if i != skip:
                t = t * (values[i] if e == 1 else self._power(values[i], e))
        return t

    def _square_preimage(self, qa, qb, lo, hi):
        """The hull of {v in [lo, hi] : v^2 in [qa, qb]} (None: unbounded end), or None if empty."""
        if qb is not None and qb < 0:
            return None
        top = None if qb is None else _upper(self.ctx.sqrt(self.num(qb)))
        bottom = _lower(self.ctx.sqrt(self.num(qa))) if qa is not None and qa > 0 else Fraction(0)
        bottom = max(bottom, Fraction(0))
        pieces = [p for p in (_meet(lo, hi, bottom, top),
                              _meet(lo, hi, None if top is None else -top, -bottom)) if p is not None]
        if not pieces:
            return None
        return min(p[0] for p in pieces), max(p[1] for p in pieces)

    def meet(self, a, b):
        """The intersection of two enclosures of one value (exact endpoints); ``a`` if they are disjoint."""
        ea, eb = (_lower(a), _upper(a)), (_lower(b), _upper(b))
        if None in ea or None in eb:
            return a if None in eb else b
        lo, hi = max(ea[0], eb[0]), min(ea[1], eb[1])
        return self.span(lo, hi) if lo <= hi else a

    def krawczyk(self, system, box, point, precond, params) -> list:
        """K = y - Y F(y, P) + (I - Y J(X, P))(X - y), componentwise enclosures; F(y, P) is the natural
        form intersected with F(y, p_c) + dF/dp(y, P)(P - p_c), p_c the exact midpoint of P (mean value
        theorem in the parameters: both hold F(y, p) for every p in P)."""
        n = len(box)
        self.charge(2 * n * n + n)
        xs, ys = self.intervals(box), self.points(point)
        ys_p, xs_p = ys + params, xs + params
        cache_y, cache_x = {}, {}
        fy = [self.enclose(f, ys_p, cache_y) for f in system.F]
        ends = [(_lower(p), _upper(p)) for p in params]
        if params and system.P and all(a is not None and b is not None for a, b in ends):
            # intersect with the mean-value form in the parameters about their exact midpoints
            centre = [(a + b) / 2 for a, b in ends]
            ys_c, cache_c = ys + [self.num(c) for c in centre], {}
            for i, f in enumerate(system.F):
                v = self.enclose(f, ys_c, cache_c)
                for k, dp in enumerate(system.P[i]):
                    if ends[k][0] != ends[k][1]:
                        v = v + self.enclose(dp, ys_p, cache_y) * (params[k] - self.num(centre[k]))
                fy[i] = self.meet(fy[i], v)
        jx = [[self.enclose(d, xs_p, cache_x) for d in row] for row in system.J]
        ym = [[self.num(v) if v else None for v in row] for row in precond]
        diff = [xs[j] - ys[j] for j in range(n)]
        out = []
        for i in range(n):
            acc = ys[i]
            for k in range(n):
                if ym[i][k] is not None:
                    acc = acc - ym[i][k] * fy[k]
            for j in range(n):
                m = self.one if i == j else self.zero
                for k in range(n):
                    if ym[i][k] is not None:
                        m = m - ym[i][k] * jx[k][j]
                acc = acc + m * diff[j]
            out.append(acc)
        return out

class _System:
    """The problem's equations as exact term dicts, and compiled F and J for one context."""

    def __init__(self, polys: list, nvars: int, arith: _Arith, nparams: int = 0):
        self.polys = polys
        self.F = [arith.compile(p) for p in polys]
        self.J = [[arith.compile(_derivative(p, k)) for k in range(nvars)] for p in polys]
        self.P = [[arith.compile(_derivative(p, nvars + k)) for k in range(nparams)] for p in polys] if nvars else []

def _monomial(point: list, exps: tuple) -> Fraction:
    out = Fraction(1)
    for v, e in zip(point, exps):
        if e:
            out *= v ** e
    return out

def _overlapping_pairs(boxes: list) -> list:
    """Pairs (j, k) of (box, j) entries whose closed boxes meet; sort-and-sweep on component 0."""
    order = sorted(boxes, key=lambda item: item[0][0][0])
    active: list = []   # heap of (upper end in component 0, index into order)
    pairs = []
    for pos, (box, k) in enumerate(order):
        while active and active[0][0] < box[0][0]:
            heapq.heappop(active)
        for _, other in active:
            other_box, j = order[other]
            if not _box_separated(box, other_box):
                pairs.append((min(j, k), max(j, k)))
        heapq.heappush(active, (box[0][1], pos))
    return sorted(pairs)
