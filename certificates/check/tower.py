"""Exact arithmetic in a tower of quadratic extensions of Q[tau], and its certified complex evaluation.

Used by the checker's ``tower-norm`` kind (standard library and mpmath only; trusted base).

The ring. T_k = Q[tau][w_1, ..., w_k] / (w_j^2 - R_j) with R_j in T_{j-1}. An element is stored as
its multilinear coefficient vector: a list of length 2^L (L <= k) whose entry ``m`` is the
coefficient of w^m = prod_{bit j-1 of m set} w_j; entries past the list are zero. T_k is a free
Q[tau]-module on the 2^k monomials w^m, so an element is *formally zero* iff every entry is the zero
polynomial. A product splits on the top radical, (a0 + a1 w)(b0 + b1 w) = (a0 b0 + a1 b1 R) + (a0 b1
+ a1 b0) w, recursively, which is the reduction w_j^2 -> R_j top level first.

Coefficients are never stored as polynomials. The same code runs over two coefficient domains:

* ``Exact(t)``: every polynomial in tau evaluated at the exact rational t (int / Fraction). Since
  tau -> t is a ring homomorphism Q[tau] -> Q, the coefficient vector computed this way is the exact
  value at t of the formal coefficient vector.
* ``DEGREE``: the structural degree bound (``Bound``): + and - take the max, * adds, a constant has
  degree 0 (the constant 0 is "structurally zero"), tau has degree 1. By induction over the
  operations, each true coefficient polynomial has degree <= its bound, and is the zero polynomial
  where the bound says structurally zero.

A coefficient polynomial of degree <= d vanishing at d + 1 distinct rationals is the zero polynomial,
so ``formally zero`` is decided exactly by evaluating at t = 0, 1, ..., d (``sample_points``).

Construction (``Construction``): points in homogeneous coordinates (X, Y, Z) meaning (X/Z, Y/Z), by
the steps fixed / crank / affine / dyad / slide of the tower-norm format; a dyad or slide step adjoins
a new radical w with w^2 = R, or reuses an earlier one. ``hom`` is the homogenised composition of a
polynomial f(x; tau) with the construction: f(construction) = hom(f) / prod_J Z_J^{d_J}.

Norm: N(a + b w_k) = a^2 - b^2 R_k for a, b in T_{k-1}, applied for k, k-1, ..., 1 (``Tower.norm``).
Evaluated at any root tuple (w_j^2 = R_j evaluated at the lower roots), N(x) = prod over the 2^k sign
choices of the conjugate values of x, level by level.

Intervals (``CBox``): complex rectangles, pairs of intervals of a private mpmath interval context
(+, -, *, sqrt with outward rounding; endpoints read back exactly). ``CBox.sqrt`` encloses ONE square
root of every point of a rectangle not containing 0, with the enclosure r disjoint from -r, so r
holds one root and -r the other, for every point of the rectangle.
"""

from __future__ import annotations

from fractions import Fraction
from itertools import product as _product

from mpmath import libmp

__all__ = [
    "DEGREE",
    "Bound",
    "CBox",
    "Construction",
    "Exact",
    "HomEvaluator",
    "Tower",
    "TowerProof",
    "WorkExceeded",
    "compile_hom",
    "conjugate_roots",
    "endpoint",
    "evaluate",
    "label_values",
    "odd_masks",
    "rational_interval",
    "sample_points",
    "sign_vectors",
    "substitute",
]


# ============================================================== coefficient domains

class Bound:
    """Structural degree bound of a polynomial in tau: ``d >= 0``, or ``d = -1`` (the zero polynomial)."""

    __slots__ = ("d",)

    def __init__(self, d: int):
        self.d = d

    def __add__(self, other: Bound) -> Bound:
        if self.d < 0:
            return other
        if other.d < 0:
            return self
        return self if self.d >= other.d else other

    __sub__ = __add__

    def __neg__(self) -> Bound:
        return self

    def __mul__(self, other: Bound) -> Bound:
        if self.d < 0 or other.d < 0:
            return _NONE
        return Bound(self.d + other.d)

    def __eq__(self, other) -> bool:
        return isinstance(other, Bound) and self.d == other.d

    def __hash__(self) -> int:
        return hash(self.d)

    def __repr__(self) -> str:
        return f"Bound({self.d})"


_NONE = Bound(-1)


class _Degree:
    """The degree-bound domain (see the module docstring)."""

    zero = _NONE
    one = Bound(0)
    tau = Bound(1)

    def const(self, q) -> Bound:
        return _NONE if q == 0 else Bound(0)

    def tau_power(self, e: int) -> Bound:
        return Bound(e)

    @staticmethod
    def is_zero(c: Bound) -> bool:
        return c.d < 0


DEGREE = _Degree()


class Exact:
    """Polynomials in tau evaluated at the exact rational ``t`` (ints where the value is integral)."""

    zero = 0
    one = 1

    def __init__(self, t):
        t = Fraction(t)
        self.tau = t.numerator if t.denominator == 1 else t

    @staticmethod
    def const(q):
        q = Fraction(q)
        return q.numerator if q.denominator == 1 else q

    def tau_power(self, e: int):
        return self.tau ** e

    @staticmethod
    def is_zero(c) -> bool:
        return c == 0


def sample_points(bound: int) -> range:
    """The distinct rationals t = 0, 1, ..., bound: vanishing there proves a polynomial of degree <= bound zero."""
    return range(bound + 1)


def sign_vectors(k: int) -> list:
    """All 2^k sign vectors (tuples of +1/-1), all +1 first."""
    return list(_product((1, -1), repeat=k))


def odd_masks(signs, size: int) -> list:
    """Masks m < size with prod_{j in m} signs[j] = -1: the monomials sigma_e negates."""
    out = []
    for m in range(size):
        s, j = 1, 0
        while m >> j:
            if (m >> j) & 1:
                s *= signs[j]
            j += 1
        if s < 0:
            out.append(m)
    return out


# ============================================================== the tower ring

class WorkExceeded(Exception):
    """More coefficient multiplications than the ``max_mults`` a Tower was given."""


class Tower:
    """Multilinear arithmetic in T_k over one coefficient domain; ``radicands[j-1]`` is R_j.

    ``mults`` counts coefficient multiplications; past ``max_mults`` (if given) WorkExceeded is raised.
    """

    def __init__(self, domain, max_mults: int | None = None):
        self.dom = domain
        self.zero = domain.zero
        self.radicands: list = []
        self.mults = 0
        self.max_mults = max_mults

    def _count(self, n: int) -> None:
        self.mults += n
        if self.max_mults is not None and self.mults > self.max_mults:
            raise WorkExceeded(f"more than {self.max_mults} coefficient multiplications")

    # ---------------------------------------------------------------- elements
    def const(self, q) -> list:
        return [self.dom.const(q)]

    def tau(self) -> list:
        return [self.dom.tau]

    def radical(self, j: int) -> list:
        """The element w_j (1-based)."""
        out = [self.zero] * (1 << j)
        out[1 << (j - 1)] = self.dom.one
        return out

    def adjoin(self, R: list) -> int:
        """Adjoin w with w^2 = R (R must lie in the current top ring); returns its 1-based index."""
        k = len(self.radicands)
        if len(R) > (1 << k):
            raise ValueError(f"a radicand of level {len(R).bit_length() - 1} cannot define radical {k + 1}")
        self.radicands.append(R)
        return k + 1

    def _pad(self, a: list, n: int) -> list:
        return a + [self.zero] * (n - len(a)) if len(a) < n else a

    def _is_zero(self, a: list) -> bool:
        z = self.dom.is_zero
        return all(z(c) for c in a)

    # ---------------------------------------------------------------- operations
    def add(self, a: list, b: list) -> list:
        if len(a) < len(b):
            a, b = b, a
        return [x + y for x, y in zip(a, b)] + a[len(b):]

    def sub(self, a: list, b: list) -> list:
        if len(a) >= len(b):
            return [x - y for x, y in zip(a, b)] + a[len(b):]
        return [x - y for x, y in zip(a, b)] + [-y for y in b[len(a):]]

    def scale(self, a: list, c) -> list:
        """c * a for a coefficient-domain value c."""
        self._count(len(a))
        return [x * c for x in a]

    def mul(self, a: list, b: list) -> list:
        if len(a) < len(b):
            a, b = b, a
        n = len(a)
        if n == 1:
            self._count(1)
            return [a[0] * b[0]]
        h = n >> 1
        a0, a1 = a[:h], a[h:]
        zero1 = self._is_zero(a1)
        if len(b) <= h:
            low = self._pad(self.mul(a0, b), h)
            return low + ([self.zero] * h if zero1 else self._pad(self.mul(a1, b), h))
        b0, b1 = b[:h], b[h:]
        R = self.radicands[h.bit_length() - 1]
        zb1 = self._is_zero(b1)
        c0 = self.mul(a0, b0)
        c1: list = [self.zero]
        if not zb1:
            c1 = self.mul(a0, b1)
        if not zero1:
            c1 = self.add(c1, self.mul(a1, b0))
            if not zb1:
                c0 = self.add(c0, self.mul(self.mul(a1, b1), R))
        return self._pad(c0, h) + self._pad(c1, h)

    def square(self, a: list) -> list:
        n = len(a)
        if n == 1:
            self._count(1)
            return [a[0] * a[0]]
        h = n >> 1
        a0, a1 = a[:h], a[h:]
        c0 = self.square(a0)
        if self._is_zero(a1):
            return self._pad(c0, h) + [self.zero] * h
        R = self.radicands[h.bit_length() - 1]
        c0 = self.add(c0, self.mul(self.square(a1), R))
        p = self.mul(a0, a1)
        c1 = self.add(p, p)
        return self._pad(c0, h) + self._pad(c1, h)

    def power(self, a: list, e: int) -> list:
        out = [self.dom.one]
        base = a
        while e:
            if e & 1:
                out = self.mul(out, base)
            e >>= 1
            if e:
                base = self.square(base)
        return out

    def norm(self, a: list, down_to: int = 0) -> list:
        """The relative norm N_{j+1}(...N_k(a)) for j = ``down_to``: a coefficient vector of T_j (length
        2^j; j = 0 gives N(a) in Q[tau] as [value]). At every assignment of w_1..w_j it is the product of
        the 2^(k-j) conjugates of a that keep them."""
        a = self._pad(a, 1 << len(self.radicands))
        for level in range(len(self.radicands), down_to, -1):
            h = 1 << (level - 1)
            a0, a1 = a[:h], a[h:]
            R = self._pad(self.radicands[level - 1], h)
            a = self.sub(self.square(a0), self.mul(self.square(a1), R))
            a = self._pad(a, h)[:h]
        return a


# ============================================================== the construction

class Construction:
    """The steps of a tower-norm certificate, already validated (names exist and come earlier).

    ``steps`` is a list of (name, step) with step one of
      ("fixed", x, y)
      ("crank", P, r)
      ("affine", U, V, alpha, beta)
      ("dyad", P, Q, rho1, rho2, s, root)        root: None (new radical) or a 1-based index
      ("slide", P, (a, b, c), rho, s, root)
    with exact rationals (Fractions) and s in {+1, -1}.
    """

    def __init__(self, steps: list):
        self.steps = steps

    def run(self, tower: Tower) -> dict:
        """Every point as (X, Y, Z) in ``tower``'s domain; adjoins the radicands to ``tower`` in order."""
        T = tower
        pts: dict = {}
        for name, step in self.steps:
            kind = step[0]
            if kind == "fixed":
                pts[name] = (T.const(step[1]), T.const(step[2]), T.const(1))
            elif kind == "crank":
                X, Y, Z = pts[step[1]]
                r, r2 = T.dom.const(step[2]), T.dom.const(2 * step[2])
                tau = T.tau()
                tau2 = T.mul(tau, tau)
                q = T.add(T.const(1), tau2)
                one_minus = T.sub(T.const(1), tau2)
                pts[name] = (T.add(T.mul(X, q), T.scale(T.mul(one_minus, Z), r)),
                             T.add(T.mul(Y, q), T.scale(T.mul(tau, Z), r2)),
                             T.mul(Z, q))
            elif kind == "affine":
                (XU, YU, ZU), (XV, YV, ZV) = pts[step[1]], pts[step[2]]
                al, be = T.dom.const(step[3]), T.dom.const(step[4])
                dx = T.sub(T.mul(XV, ZU), T.mul(XU, ZV))
                dy = T.sub(T.mul(YV, ZU), T.mul(YU, ZV))
                pts[name] = (T.add(T.mul(XU, ZV), T.sub(T.scale(dx, al), T.scale(dy, be))),
                             T.add(T.mul(YU, ZV), T.add(T.scale(dy, al), T.scale(dx, be))),
                             T.mul(ZU, ZV))
            elif kind == "dyad":
                _, P, Q, rho1, rho2, s, root = step
                (XP, YP, ZP), (XQ, YQ, ZQ) = pts[P], pts[Q]
                dx = T.sub(T.mul(XQ, ZP), T.mul(XP, ZQ))
                dy = T.sub(T.mul(YQ, ZP), T.mul(YP, ZQ))
                Zd = T.mul(ZP, ZQ)
                G = T.add(T.square(dx), T.square(dy))
                Zd2 = T.square(Zd)
                A = T.add(T.scale(Zd2, T.dom.const(rho1 - rho2)), G)
                if root is None:
                    R = T.sub(T.scale(T.mul(G, Zd2), T.dom.const(4 * rho1)), T.square(A))
                    w = T.radical(T.adjoin(R))
                else:
                    w = T.radical(root)
                sw = w if s > 0 else T.sub(T.const(0), w)
                GZ2 = T.scale(T.mul(G, Zd), T.dom.const(2))
                pts[name] = (T.add(T.mul(XP, GZ2), T.mul(ZP, T.sub(T.mul(A, dx), T.mul(sw, dy)))),
                             T.add(T.mul(YP, GZ2), T.mul(ZP, T.add(T.mul(A, dy), T.mul(sw, dx)))),
                             T.mul(ZP, GZ2))
            elif kind == "slide":
                _, P, (a, b, c), rho, s, root = step
                XP, YP, ZP = pts[P]
                ca, cb, cc = T.dom.const(a), T.dom.const(b), T.dom.const(c)
                n2 = T.dom.const(a * a + b * b)
                g = T.add(T.add(T.scale(XP, ca), T.scale(YP, cb)), T.scale(ZP, cc))
                if root is None:
                    R = T.sub(T.scale(T.square(ZP), T.dom.const(rho * (a * a + b * b))), T.square(g))
                    w = T.radical(T.adjoin(R))
                else:
                    w = T.radical(root)
                sw = w if s > 0 else T.sub(T.const(0), w)
                pts[name] = (T.sub(T.sub(T.scale(XP, n2), T.scale(g, ca)), T.scale(sw, cb)),
                             T.add(T.sub(T.scale(YP, n2), T.scale(g, cb)), T.scale(sw, ca)),
                             T.scale(ZP, n2))
            else:   # validated by the caller
                raise ValueError(f"unknown step {kind!r}")
        return pts


def compile_hom(poly: dict, assign: list, tau_index: int, degrees: dict | None = None) -> list:
    """The terms of hom(f) for ``poly`` = {exponent tuple over names: Fraction}.

    ``assign[i]`` = (point, 0 for x / 1 for y) for each problem variable i (the first names);
    ``tau_index`` is the index of tau in the names. d_J = the largest total degree over the terms of f
    in the variables assigned to J, or ``degrees`` (point -> d_J, each at least f's own, given by the
    caller: hom(f) = f(construction) Π_J Z_J^{d_J} over those points). Returns [(coefficient, tau exponent,
    ((point, ax, ay, z), ...)), ...] with z = d_J - ax - ay >= 0 for every point J of d.
    """
    d: dict = {}
    rows = []
    for exps, coef in poly.items():
        per: dict = {}
        for i, e in enumerate(exps):
            if e and i != tau_index:
                point, coord = assign[i]
                ax, ay = per.get(point, (0, 0))
                per[point] = (ax + e, ay) if coord == 0 else (ax, ay + e)
        for point, (ax, ay) in per.items():
            d[point] = max(d.get(point, 0), ax + ay)
        rows.append((coef, exps[tau_index] if tau_index is not None else 0, per))
    d = d if degrees is None else degrees
    out = []
    for coef, te, per in rows:
        factors = tuple((J, *per.get(J, (0, 0)), d[J] - sum(per.get(J, (0, 0)))) for J in sorted(d))
        out.append((coef, te, factors))
    return out


class HomEvaluator:
    """Evaluates compiled hom terms over one tower, caching powers of each point's coordinates."""

    def __init__(self, tower: Tower, points: dict):
        self.T, self.points, self.cache = tower, points, {}

    def _pow(self, J: str, coord: int, e: int) -> list:
        if e == 0:
            return [self.T.dom.one]
        key = (J, coord, e)
        got = self.cache.get(key)
        if got is None:
            base = self.points[J][coord]
            got = base if e == 1 else self.T.mul(self._pow(J, coord, e - 1), base)
            self.cache[key] = got
        return got

    def hom(self, terms: list) -> list:
        T = self.T
        total = [T.zero]
        for coef, te, factors in terms:
            term = [T.dom.const(coef)]
            if te:
                term = T.scale(term, T.dom.tau_power(te))
            for J, ax, ay, z in factors:
                for coord, e in ((0, ax), (1, ay), (2, z)):
                    if e:
                        term = T.mul(term, self._pow(J, coord, e))
            total = T.add(total, term)
        return total


# ============================================================== complex rectangles

def endpoint(mpf) -> Fraction | None:
    """Exact value of an mpmath endpoint; None for an infinite or NaN endpoint."""
    sign, man, exp, _ = mpf
    if not man:
        return Fraction(0) if mpf == libmp.fzero else None
    value = Fraction(man << exp) if exp >= 0 else Fraction(man, 1 << -exp)
    return -value if sign else value


def _bounds(x) -> tuple:
    return endpoint(x._mpi_[0]), endpoint(x._mpi_[1])


def _positive(x) -> bool:
    a = endpoint(x._mpi_[0])
    return a is not None and a > 0


def _has_zero(x) -> bool:
    a, b = _bounds(x)
    return not ((a is not None and a > 0) or (b is not None and b < 0))


def _is_exact_zero(x) -> bool:
    return x._mpi_[0] == libmp.fzero and x._mpi_[1] == libmp.fzero


class CBox:
    """A complex rectangle re + i im (two intervals of one mpmath interval context)."""

    __slots__ = ("ctx", "im", "re")

    def __init__(self, ctx, re, im=None):
        self.ctx, self.re = ctx, re
        self.im = ctx.mpf(0) if im is None else im

    def __add__(self, o: CBox) -> CBox:
        return CBox(self.ctx, self.re + o.re, self.im + o.im)

    def __sub__(self, o: CBox) -> CBox:
        return CBox(self.ctx, self.re - o.re, self.im - o.im)

    def __neg__(self) -> CBox:
        return CBox(self.ctx, -self.re, -self.im)

    def __mul__(self, o: CBox) -> CBox:
        if _is_exact_zero(self.im) and _is_exact_zero(o.im):
            return CBox(self.ctx, self.re * o.re)
        return CBox(self.ctx, self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)

    def scale(self, c) -> CBox:
        """Product with a real interval c."""
        return CBox(self.ctx, self.re * c, self.im * c)

    @property
    def real(self) -> bool:
        """The imaginary part is exactly 0."""
        return _is_exact_zero(self.im)

    def excludes_zero(self) -> bool:
        """Certainly 0 is not in the rectangle."""
        return not (_has_zero(self.re) and _has_zero(self.im))

    def disjoint(self, o: CBox) -> bool:
        """The closed rectangles certainly do not meet."""
        def apart(x, y):
            (a, b), (c, d) = _bounds(x), _bounds(y)
            return (b is not None and c is not None and b < c) or (d is not None and a is not None and d < a)
        return apart(self.re, o.re) or apart(self.im, o.im)

    def sqrt(self) -> CBox | None:
        """An enclosure r of one square root of every z in the rectangle, with r and -r disjoint; None if
        that is not certain (e.g. the rectangle may contain 0).

        Real z > 0 certainly: r = sqrt(re) (the positive root); real z < 0: r = i sqrt(-re). Otherwise,
        with z = x + i y and |z| = sqrt(x^2 + y^2):
        (A) if |z| + x > 0 on the rectangle, the principal root u + i v, u = sqrt((|z| + x)/2) > 0,
            v = y / (2u): r lies in the open right half-plane, -r in the left;
        (B) else if |z| - x > 0 on the rectangle, the root with v = sqrt((|z| - x)/2) > 0, u = y / (2v):
            r lies in the open upper half-plane, -r in the lower.
        When y excludes 0, the other part is instead sign(y) sqrt((|z| -+ x)/2) (the same root: u v = y/2).
        The formulas are identities for the named root ((u + i v)^2 = x + i y). |z| + x increases with x
        and |y|, |z| - x decreases with x and increases with |y|, so their ranges over the rectangle are
        spanned by their values at two corners (x, |y|), each enclosed by point interval arithmetic.
        """
        ctx = self.ctx
        if self.real:
            if _positive(self.re):
                return CBox(ctx, ctx.sqrt(self.re))
            if _positive(-self.re):
                return CBox(ctx, ctx.mpf(0), ctx.sqrt(-self.re))
            return None
        if not self.excludes_zero():
            return None
        xl, xh = self.re._mpi_
        yl, yh = self.im._mpi_
        if None in (endpoint(xl), endpoint(xh), endpoint(yl), endpoint(yh)):
            return None
        ya, yb = libmp.mpf_abs(yl), libmp.mpf_abs(yh)
        ymax = yb if endpoint(yb) >= endpoint(ya) else ya
        ymin = libmp.fzero if _has_zero(self.im) else (ya if endpoint(ya) <= endpoint(yb) else yb)

        def corner(x, y, sign):   # enclosure of |z| + sign x at the exact point (x, y)
            px, py = ctx.make_mpf((x, x)), ctx.make_mpf((y, y))
            return ctx.sqrt(px * px + py * py) + (px if sign > 0 else -px)

        half = ctx.mpf(1) / 2
        spans = {}
        for sign, lo_x, hi_x in ((1, xl, xh), (-1, xh, xl)):
            lo, hi = corner(lo_x, ymin, sign)._mpi_[0], corner(hi_x, ymax, sign)._mpi_[1]
            spans[sign] = (lo, hi)
        y_sign = 0 if _has_zero(self.im) else (1 if endpoint(yl) > 0 else -1)
        for sign in (1, -1):
            lo, hi = spans[sign]
            if endpoint(lo) > 0:
                root = ctx.sqrt(ctx.make_mpf((lo, hi)) * half)
                if y_sign:   # the other part is +-sqrt((|z| -+ x)/2), of the sign of y
                    olo, ohi = spans[-sign]
                    olo = olo if endpoint(olo) > 0 else libmp.fzero
                    other = ctx.sqrt(ctx.make_mpf((olo, ohi)) * half)
                    other = other if y_sign > 0 else -other
                else:
                    other = self.im / (2 * root)
                return CBox(ctx, root, other) if sign > 0 else CBox(ctx, other, root)
        return None

    def text(self) -> str:
        return f"{self.ctx.nstr(self.re, 10)} + i*{self.ctx.nstr(self.im, 10)}"


def rational_interval(ctx, q: Fraction):
    """Outward enclosure of an exact rational: mpf(p) / mpf(q)."""
    q = Fraction(q)
    p = ctx.mpf(q.numerator)
    return p if q.denominator == 1 else p / ctx.mpf(q.denominator)


def substitute(ctx, coeffs: list, wvals: list) -> CBox:
    """Enclosure of sum_m coeffs[m] prod_{j in m} w_j for exact coefficients and w_j in ``wvals[j-1]``
    (exactly zero coefficients contribute nothing)."""
    total = CBox(ctx, ctx.mpf(0))
    monos = [CBox(ctx, ctx.mpf(1))]
    for m, c in enumerate(coeffs):
        if m >= len(monos):   # monomials for masks with the next radical: w^(m - top) * w_top
            top = len(monos)
            w = wvals[top.bit_length() - 1]
            monos += [x * w for x in monos]
        if c != 0:
            total = total + monos[m].scale(rational_interval(ctx, c))
    return total


def conjugate_roots(ctx, radicands: list, level: int = 0):
    """Root enclosures at one t for every sign prefix, level by level.

    ``radicands[j-1]`` is R_j's exact coefficient vector at t. For level j and every prefix p in
    {+1, -1}^(j-1), R_j^p = R_j with w_i -> p_i r_i(p_1..p_{i-1}) is enclosed and r_j(p) = CBox.sqrt
    of it. Returns (roots, None) with roots[p] = r_{len(p)+1}(p) (p a tuple), or (partial, (j, p, R,
    why)) for the first prefix where R_j^p is not certainly non-zero, or (ours) not certainly > 0,
    or its two roots are not separated. Only prefixes whose first ``level`` signs are +1 are
    enclosed (the conjugates a relative norm down to ``level`` multiplies).
    """
    roots: dict = {}
    for j, R in enumerate(radicands, start=1):
        for p in _product((1, -1), repeat=j - 1):
            if p[:level] != (1,) * min(level, len(p)):
                continue
            value = substitute(ctx, R, label_values(roots, p))
            ours = all(s > 0 for s in p)
            if ours and not (value.real and _positive(value.re)):
                return roots, (j, p, value, "is not certainly > 0 (a real radicand of ours)")
            if not value.excludes_zero():
                return roots, (j, p, value, "does not certainly exclude 0")
            r = value.sqrt()
            if r is None:
                return roots, (j, p, value, "has square roots that are not separated at this precision")
            roots[p] = r
    return roots, None


def label_values(roots: dict, signs) -> list:
    """w_j = e_j r_j(e_1..e_{j-1}) for the sign vector ``signs`` (the conjugate labelled e)."""
    out = []
    for j, s in enumerate(signs):
        r = roots[tuple(signs[:j])]
        out.append(r if s > 0 else -r)
    return out


def evaluate(construction: Construction, homs: dict, domain, keys=None, norm_of=None,
             max_mults: int | None = None, level: int = 0) -> tuple:
    """One pass over ``domain``: (tower, points, {key: hom(f_key)} for the requested keys, N(hom(f_norm_of))).

    ``homs`` maps keys to ``compile_hom`` terms; ``keys`` (default: all) selects which are formed;
    ``norm_of`` (a key, or None) names the one whose (relative, down to ``level``) norm is taken.
    """
    tower = Tower(domain, max_mults)
    points = construction.run(tower)
    ev = HomEvaluator(tower, points)
    wanted = set(homs) if keys is None else set(keys)
    if norm_of is not None:
        wanted.add(norm_of)
    values = {key: ev.hom(homs[key]) for key in homs if key in wanted}
    norm = tower.norm(values[norm_of], level) if norm_of is not None else None
    return tower, points, values, norm


# ============================================================== the checks of a tower-norm certificate

class TowerProof:
    """The exact and pin checks of a tower-norm certificate whose input has been validated.

    ``homs``: compile_hom terms for keys ("eq", i) (the equations), "phi" and "W"; ``identical``: the
    sign vectors of pin.identical (tuples of length k). The degree shadow is run once here:
    ``quantities`` maps each key to {mask: degree bound} of the coefficients to be shown formally zero
    ("norm": N(Phi); ("R", n, j) / ("phi", n): the coefficients sigma_e negates, e = identical[n]);
    ``top`` is the largest bound and ``mults`` the coefficient multiplications of one pass (the shadow
    pass raises WorkExceeded past ``max_mults``).
    """

    def __init__(self, construction: Construction, homs: dict, identical: list, max_mults: int | None = None,
                 level: int = 0):
        self.construction, self.homs, self.identical, self.level = construction, homs, identical, level
        shadow, _, sv, snorm = evaluate(construction, homs, DEGREE, norm_of="phi", max_mults=max_mults,
                                        level=level)
        self.k, self.mults = len(shadow.radicands), shadow.mults
        size = 1 << self.k
        q = {key: {m: d.d for m, d in enumerate(sv[key]) if d.d >= 0} for key in homs if key[0] == "eq"}
        q["norm"] = {m: d.d for m, d in enumerate(snorm) if d.d >= 0}
        for n, e in enumerate(identical):
            odd = odd_masks(e, size)
            for j, R in enumerate(shadow.radicands, start=1):
                q[("R", n, j)] = {m: R[m].d for m in odd if m < len(R) and R[m].d >= 0}
            q[("phi", n)] = {m: sv["phi"][m].d for m in odd if m < len(sv["phi"]) and sv["phi"][m].d >= 0}
        self.quantities = q
        self.top = max((d for masks in q.values() for d in masks.values()), default=-1)

    def _at(self, t, keys) -> dict:
        want = {key for key in keys if key in self.homs} | {"phi"}
        T, _, values, norm = evaluate(self.construction, self.homs, Exact(t), keys=want,
                                      norm_of="phi" if "norm" in keys else None, level=self.level)
        out = dict(values, norm=norm)
        for n in range(len(self.identical)):
            for j, R in enumerate(T.radicands, start=1):
                out[("R", n, j)] = R
            out[("phi", n)] = values["phi"]
        return out

    def exact_failures(self) -> list:
        """(key, mask, t, value, bound) for each quantity not formally zero: its first non-zero value at
        t in 0..bound. Each pass evaluates the construction once and only the quantities still open."""
        open_ = {key: masks for key, masks in self.quantities.items() if masks}
        failures = []
        for t in sample_points(self.top):
            keys = [key for key, masks in open_.items() if max(masks.values()) >= t]
            if not keys:
                break
            values = self._at(t, keys)
            for key in keys:
                vec = values[key]
                bad = next((m for m, d in open_[key].items() if d >= t and m < len(vec) and vec[m] != 0), None)
                if bad is not None:
                    failures.append((key, bad, t, vec[bad], open_.pop(key)[bad]))
        return failures

    def pin_failures(self, ctx, t, assign: list, box: list) -> list:
        """(field, message) for each failed interval check at tau = t (see the checker's docstring).

        ``assign[i]`` = (point, coordinate 0/1) of problem variable i; ``box`` = the piece box (exact
        rational pairs), one per variable; fields are named "assign[i]", "W", "identical[n]", "pin".
        """
        T, points, values, _ = evaluate(self.construction, self.homs, Exact(t), keys=("phi", "W"))
        roots, bad = conjugate_roots(ctx, T.radicands, self.level)
        if bad is not None:
            j, p, value, why = bad
            return [("pin", f"the radicand R_{j} under the sign prefix {list(p)} {why}: {value.text()}")]
        out = []
        ours = label_values(roots, (1,) * self.k)
        for i, (J, coord) in enumerate(assign):
            Z, XY = substitute(ctx, points[J][2], ours), substitute(ctx, points[J][coord], ours)
            if not (Z.real and XY.real and Z.excludes_zero()):
                out.append((f"assign[{i}]", f"Z of point {J} does not exclude 0: {Z.text()}"))
                continue
            x = XY.re / Z.re
            a, b = _bounds(x)
            if a is None or b is None or not box[i][0] < a or not b < box[i][1]:
                out.append((f"assign[{i}]", (f"coordinate {'xy'[coord]} of point {J}, {ctx.nstr(x, 12)}, is not "
                                             "strictly inside the piece box")))
        if not substitute(ctx, values["W"], ours).excludes_zero():
            out.append(("W", "W of the construction does not exclude 0"))
        for n, e in enumerate(self.identical):   # its tuple is e * ours: the root at each level is ours'
            for j in range(1, self.k):
                if not roots[e[:j]].disjoint(-roots[(1,) * j]):
                    out.append((f"identical[{n}]", (f"the root of R_{j + 1} under the prefix {list(e[:j])} is "
                                                    "not shown to be ours")))
        for e in sign_vectors(self.k)[1:]:
            if e[:self.level] == (1,) * self.level and e not in self.identical:
                value = substitute(ctx, values["phi"], label_values(roots, e))
                if not value.excludes_zero():
                    out.append(("identical", (f"the conjugate {list(e)} of Phi does not exclude 0 "
                                              f"({value.text()}) and is not listed as identical")))
        return out
