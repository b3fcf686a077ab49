"""Kind family-norm: for EVERY value of symbolic design parameters, a dyad construction satisfies every bar and
the tracer's distance to a line (or a relative norm of it) vanishes identically (a straight-line family).

The data (docs/certificates.md, "Families"): ``family`` (a title), ``parameters`` (names p_1..p_n), ``region``
(``nonzero``: polynomials in the parameters stated non-zero -- every affine den and A or B of the line must be
a constant times a product of powers of them; ``positive``: polynomials stated > 0, where the family is meant,
checked at the witness only), ``steps`` (as tower-norm's, every number a polynomial in the parameters: fixed
[x, y], crank {pivot, radius}, affine {from, coef [α, β], den} = U + ((α + iβ)/den)(V − U), dyad {from, d1sq,
d2sq, sign, root?}, reflect {point, line [U, V]} = the mirror image in the line U V, sum {plus [U, V], minus W}
= U + V − W), ``bars`` ([P, Q, squared length]), ``tracer``, ``line`` [A, B, C] (A x + B y + C = 0), ``level``
and ``witness`` ({tau, values}: a point of the region).

What is verified, exactly. The construction runs in the tower T_k = Q[τ, p][w_1..w_k]/(w_j² − R_j)
(certificates/check/tower.py's ring) in homogeneous coordinates, without division (a den multiplies).
For every bar, hom(|P − Q|² − ρ), and the relative norm N_{level+1..k}(Φ) of Φ = hom(A x + B y + C) (Φ itself
when level = k) must be *formally zero*: every coefficient, a polynomial in (τ, p_1..p_n), is the zero
polynomial. Bars that a crank or dyad step gives by construction, or that follow from an earlier bar (an
affine point's rigidity, the antiparallelogram vertex of a reflect + sum), are not expanded: they follow from
identities in free variables that the checker verifies itself (``local_lemmas``, ``local_bars``). The others
and the line identity are expanded exactly (``SPoly``: sparse, exact integer/Fraction coefficients, monomials
packed into one integer with B bits per exponent; B is chosen above the structural degree bound of every
computed value -- the ``MDegree`` shadow: + takes the componentwise max, × adds -- so packing is injective;
large products of integer polynomials by Kronecker substitution in one variable, ``packed_product``, whose
result is the schoolbook product's, exactly), fully symbolically, or past ``SYMBOLIC_TRY`` term multiplications with τ set to D_τ + 1 integers (D_τ the
degree bound in τ); the work (term multiplications) is limited by ``Limits.max_family_work`` and the degree by
``Limits.max_tower_degree``. At the witness, every region condition must hold and no point's Z may be
formally zero (the statement is not vacuous).

What follows. At every parameter value p and every τ and every choice of the square roots w_j (any complex
roots, level by level), where every point's Z is non-zero: every bar has its length (every conjugate
construction is a configuration of the linkage with those dimensions), and the tracer is on the line in every
conjugate (level = k) or, for every choice of w_1..w_level, in one of the conjugates over the others (their
product of distances is 0). Which assembly a given design is in (the branch) is not decided here: the
producer states how it is identified (provenance), or a per-instance tower-norm pin decides it.
"""

from __future__ import annotations

from fractions import Fraction
from itertools import product as _product

from kinecert.certificates import canonical

from . import tower
from .family_arith import _num, _Sparse, _Work
from .reading import LimitExceeded, _Invalid, _int, _list, _object, _str
from .sentences import _quote

SYMBOLIC_TRY = 2_000_000   # term multiplications tried fully symbolically before τ is set to integers

STEP_KINDS = ("fixed", "crank", "affine", "dyad", "reflect", "sum")


class MDegree:
    """Structural bound of a polynomial in (τ, p_1..p_n): ``d`` the degree per variable, ``lo``/``hi`` the least
    and largest total degree in the parameters p over its terms; ``d`` None: structurally the zero polynomial.
    + and − take the componentwise max of d and the hull of [lo, hi]; × adds both (every term of a product is
    a product of terms). So every true coefficient has degrees ≤ d and its terms' parameter degrees in
    [lo, hi]; lo = hi means it is homogeneous in the parameters."""

    __slots__ = ("d", "lo", "hi")

    def __init__(self, d, lo=0, hi=0):
        self.d, self.lo, self.hi = d, lo, hi

    def __add__(self, o):
        if self.d is None:
            return o
        if o.d is None:
            return self
        return MDegree(tuple(x if x >= y else y for x, y in zip(self.d, o.d)), min(self.lo, o.lo), max(self.hi, o.hi))

    __sub__ = __add__

    def __neg__(self):
        return self

    def __mul__(self, o):
        if self.d is None or o.d is None:
            return _ZERO
        return MDegree(tuple(x + y for x, y in zip(self.d, o.d)), self.lo + o.lo, self.hi + o.hi)


_ZERO = MDegree(None)


class _Shadow:
    """The degree-bound domain over (τ, p_1..p_n)."""

    def __init__(self, n: int):
        self.zero, self.one = _ZERO, MDegree((0,) * (n + 1))
        self.tau = MDegree((1,) + (0,) * n)

    def const(self, q):
        return _ZERO if q == 0 else self.one

    def poly(self, p: dict):
        if not p:
            return _ZERO
        totals = [sum(e) for e in p]
        return MDegree((0,) + tuple(max(e[i] for e in p) for i in range(len(next(iter(p))))), min(totals), max(totals))

    @staticmethod
    def is_zero(c) -> bool:
        return c.d is None


class _Point:
    """Exact values at one point (τ, p_1..p_n) of integers."""

    zero, one = 0, 1

    def __init__(self, t: int, values: tuple):
        self.tau, self.values = t, values

    @staticmethod
    def const(q):
        return _num(Fraction(q))

    def poly(self, p: dict):
        total = 0
        for exps, c in p.items():
            term = _num(c)
            for v, e in zip(self.values, exps):
                if e:
                    term = term * v ** e
            total = total + term
        return total

    @staticmethod
    def is_zero(c) -> bool:
        return c == 0


def crank_point(T: tower.Tower, P, r):
    """pivot + r((1 − τ²), 2τ)/(1 + τ²), homogeneous (r a domain value)."""
    X, Y, Z = P
    tau = T.tau()
    tau2 = T.mul(tau, tau)
    q = T.add(T.const(1), tau2)
    return (T.add(T.mul(X, q), T.scale(T.mul(T.sub(T.const(1), tau2), Z), r)),
            T.add(T.mul(Y, q), T.scale(T.mul(tau, Z), r + r)),
            T.mul(Z, q))


def _dyad_parts(T: tower.Tower, P, Q, r1, r2):
    (XP, YP, ZP), (XQ, YQ, ZQ) = P, Q
    dx = T.sub(T.mul(XQ, ZP), T.mul(XP, ZQ))
    dy = T.sub(T.mul(YQ, ZP), T.mul(YP, ZQ))
    Zd = T.mul(ZP, ZQ)
    G = T.add(T.square(dx), T.square(dy))
    Zd2 = T.square(Zd)
    A = T.add(T.scale(Zd2, r1 - r2), G)
    return dx, dy, Zd, G, Zd2, A


def dyad_radicand(T: tower.Tower, P, Q, r1, r2):
    """R = 4 ρ1 G Zd² − A² (the square of the dyad's radical)."""
    _, _, _, G, Zd2, A = _dyad_parts(T, P, Q, r1, r2)
    return T.sub(T.scale(T.mul(G, Zd2), r1 + r1 + r1 + r1), T.square(A))


def dyad_point(T: tower.Tower, P, Q, r1, r2, sw):
    """The point at squared distances ρ1 from P and ρ2 from Q with the signed radical ``sw`` (sw² = R):
    (2 G Z_Q X_P + A dx − sw dy, 2 G Z_Q Y_P + A dy + sw dx, 2 G Z_P Z_Q), i.e. P + (A d ± sw d⊥)/(2 G Z_P Z_Q)
    with d = (dx, dy) = Z_P Z_Q (Q − P) (the projective point without the common factor Z_P, which keeps
    every degree lower)."""
    XP, YP, ZP = P
    dx, dy, _, G, _, A = _dyad_parts(T, P, Q, r1, r2)
    G2 = T.mul(G, Q[2])
    G2 = T.add(G2, G2)
    return (T.add(T.mul(XP, G2), T.sub(T.mul(A, dx), T.mul(sw, dy))),
            T.add(T.mul(YP, G2), T.add(T.mul(A, dy), T.mul(sw, dx))),
            T.mul(ZP, G2))


def bar_identity(T: tower.Tower, P, Q, rho):
    """hom(|P − Q|² − ρ) = (X_P Z_Q − X_Q Z_P)² + (Y_P Z_Q − Y_Q Z_P)² − ρ Z_P² Z_Q² (symmetric in P, Q)."""
    (XP, YP, ZP), (XQ, YQ, ZQ) = P, Q
    dx = T.sub(T.mul(XP, ZQ), T.mul(XQ, ZP))
    dy = T.sub(T.mul(YP, ZQ), T.mul(YQ, ZP))
    Z2 = T.mul(ZP, ZQ)
    return T.sub(T.add(T.square(dx), T.square(dy)), T.scale(T.square(Z2), rho))


def _affine(T: tower.Tower, U, V, al, be, den):
    """U + ((α + iβ)/den)(V − U), homogeneous (α, β, den domain values)."""
    (XU, YU, ZU), (XV, YV, ZV) = U, V
    dx = T.sub(T.mul(XV, ZU), T.mul(XU, ZV))
    dy = T.sub(T.mul(YV, ZU), T.mul(YU, ZV))
    return (T.add(T.scale(T.mul(XU, ZV), den), T.sub(T.scale(dx, al), T.scale(dy, be))),
            T.add(T.scale(T.mul(YU, ZV), den), T.add(T.scale(dy, al), T.scale(dx, be))),
            T.scale(T.mul(ZU, ZV), den))


def run(steps: list, T: tower.Tower, start: dict | None = None) -> dict:
    """Every point (X, Y, Z) of the validated ``steps`` in the tower T (the module docstring's formulas);
    ``start``: points given beforehand (the lemmas' free points)."""
    dom = T.dom
    pts: dict = dict(start or {})
    for name, step in steps:
        kind = step[0]
        if kind == "fixed":
            pts[name] = ([dom.poly(step[1])], [dom.poly(step[2])], T.const(1))
        elif kind == "crank":
            pts[name] = crank_point(T, pts[step[1]], dom.poly(step[2]))
        elif kind == "affine":
            pts[name] = _affine(T, pts[step[1]], pts[step[2]], dom.poly(step[3]), dom.poly(step[4]), dom.poly(step[5]))
        elif kind == "reflect":   # the mirror image of P in the line U V
            (XA, YA, ZA), (XB, YB, ZB), (XC, YC, ZC) = pts[step[2]], pts[step[3]], pts[step[1]]
            ux, uy = T.sub(T.mul(XB, ZA), T.mul(XA, ZB)), T.sub(T.mul(YB, ZA), T.mul(YA, ZB))
            vx, vy = T.sub(T.mul(XC, ZA), T.mul(XA, ZC)), T.sub(T.mul(YC, ZA), T.mul(YA, ZC))
            sq_re, uv = T.sub(T.square(ux), T.square(uy)), T.mul(ux, uy)
            sq_im = T.add(uv, uv)
            re = T.add(T.mul(sq_re, vx), T.mul(sq_im, vy))
            im = T.sub(T.mul(sq_im, vx), T.mul(sq_re, vy))
            n2Z = T.mul(T.add(T.square(ux), T.square(uy)), ZC)
            pts[name] = (T.add(T.mul(XA, n2Z), re), T.add(T.mul(YA, n2Z), im), T.mul(ZA, n2Z))
        elif kind == "sum":   # U + V - W
            (XU, YU, ZU), (XV, YV, ZV), (XW, YW, ZW) = pts[step[1]], pts[step[2]], pts[step[3]]
            ZUV, ZUW, ZVW = T.mul(ZU, ZV), T.mul(ZU, ZW), T.mul(ZV, ZW)
            pts[name] = (T.sub(T.add(T.mul(XU, ZVW), T.mul(XV, ZUW)), T.mul(XW, ZUV)),
                         T.sub(T.add(T.mul(YU, ZVW), T.mul(YV, ZUW)), T.mul(YW, ZUV)), T.mul(ZUV, ZW))
        else:   # dyad
            _, P, Q, rho1, rho2, s, root = step
            r1, r2 = dom.poly(rho1), dom.poly(rho2)
            if root is None:
                w = T.radical(T.adjoin(dyad_radicand(T, pts[P], pts[Q], r1, r2)))
            else:
                w = T.radical(root)
            pts[name] = dyad_point(T, pts[P], pts[Q], r1, r2, w if s > 0 else T.sub(T.const(0), w))
    return pts


def quantities(steps: list, bars: list, tracer: str, line: tuple, level: int, T: tower.Tower, pts=None) -> dict:
    """{("bar", i): hom(|P − Q|² − ρ_i) for the given bars, "line": the relative norm N_{level+1..k}(Φ) of
    Φ = hom(A x + B y + C) (Φ itself when level = k)} as coefficient vectors in T's domain."""
    dom = T.dom
    pts = run(steps, T) if pts is None else pts
    out = {}
    for i, (P, Q, rho) in bars:
        out[("bar", i)] = bar_identity(T, pts[P], pts[Q], dom.poly(rho))
    X, Y, Z = pts[tracer]
    la, lb, lc = (dom.poly(p) for p in line)
    phi = T.add(T.add(T.scale(X, la), T.scale(Y, lb)), T.scale(Z, lc))
    out["line"] = T.norm(phi, level)
    return out


def _free(n: int):
    """A tower over Q[x_1..x_n] (free variables) and the variables."""
    dom = _Sparse(n, 12, _Work(None))   # the lemmas' exponents stay far below 2^12
    x = [dom.poly({tuple(1 if j == i else 0 for j in range(n)): Fraction(1)}) for i in range(n)]
    return tower.Tower(dom), x


def _zero(T: tower.Tower, e) -> bool:
    return T._is_zero(e)


def local_lemmas() -> list:
    """The identities behind the bars that hold by construction or follow from others, checked by exact
    expansion in free variables (none may fail; returns the names of those that do):

    * crank: B about P = (x1 : x2 : x3) with radius x4 has |B − P|² = x4²;
    * dyad: D from P, Q with ρ1, ρ2 and w² = R has |D − P|² = ρ1 and |D − Q|² = ρ2;
    * affine: for P = U + ((α + iβ)/den)(V − U), hom(|P − U|² − ρ') = Z_U² (α² + β²) hom(|V − U|² − ρ)
      + Z_U⁴ Z_V² ((α² + β²) ρ − ρ' den²), and the same about V with α − den for α (P − V = ((α − den + iβ)/den)
      (V − U)), so the bar [U, P, ρ'] follows from [U, V, ρ] when (α² + β²) ρ = ρ' den² (and [V, P, ρ'']
      when ((α − den)² + β²) ρ = ρ'' den²);
    * antiparallelogram: for V = W mirrored in the line Y Z and X = Y + Z − V, hom(|X − Y|² − ρ) =
      Z_Y⁶ n² hom(|W − Z|² − ρ) and hom(|X − Z|² − ρ) = Z_Y² Z_Z⁴ n² hom(|W − Y|² − ρ) (n = |Z − Y|² Z_Y² Z_Z²
      homogeneous), so [X, Y, ρ] follows from [W, Z, ρ] and [X, Z, ρ] from [W, Y, ρ].

    In a construction, substituting the actual coordinates, data and ±(the step's radical) for the free
    variables (and w) is a ring homomorphism into the tower (the radical squares to the same R, computed by
    the same formula), so it maps these identities to the corresponding bar identities of the steps."""
    failed = []
    T, x = _free(8)
    P, Q = ([x[0]], [x[1]], [x[2]]), ([x[3]], [x[4]], [x[5]])
    if not _zero(T, bar_identity(T, crank_point(T, P, x[3]), P, x[3] * x[3])):
        failed.append("crank")
    w = T.radical(T.adjoin(dyad_radicand(T, P, Q, x[6], x[7])))
    D = dyad_point(T, P, Q, x[6], x[7], w)
    if not (_zero(T, bar_identity(T, D, P, x[6])) and _zero(T, bar_identity(T, D, Q, x[7]))):
        failed.append("dyad")
    T, x = _free(11)
    U, V = ([x[0]], [x[1]], [x[2]]), ([x[3]], [x[4]], [x[5]])
    al, be, den, rho, rho2 = x[6], x[7], x[8], x[9], x[10]
    Pt = _affine(T, U, V, al, be, den)
    base = bar_identity(T, V, U, rho)
    for end, a_, Z1, Z2 in ((U, al, U[2], V[2]), (V, al - den, V[2], U[2])):
        n2 = a_ * a_ + be * be
        rest = T.scale(T.mul(T.square(T.square(Z1)), T.square(Z2)), n2 * rho - rho2 * den * den)
        if not _zero(T, T.sub(T.sub(bar_identity(T, Pt, end, rho2), T.scale(T.mul(T.square(Z1), base), n2)), rest)):
            failed.append("affine")
    T, x = _free(10)
    W, Y, Z = ([x[0]], [x[1]], [x[2]]), ([x[3]], [x[4]], [x[5]]), ([x[6]], [x[7]], [x[8]])
    X = run([("V", ("reflect", "W", "Y", "Z")), ("X", ("sum", "Y", "Z", "V"))], T, {"W": W, "Y": Y, "Z": Z})["X"]
    ux, uy = T.sub(T.mul(Z[0], Y[2]), T.mul(Y[0], Z[2])), T.sub(T.mul(Z[1], Y[2]), T.mul(Y[1], Z[2]))
    n2 = T.add(T.square(ux), T.square(uy))
    F1 = T.mul(T.power(Y[2], 6), T.square(n2))
    F2 = T.mul(T.mul(T.square(Y[2]), T.power(Z[2], 4)), T.square(n2))
    if not (_zero(T, T.sub(bar_identity(T, X, Y, x[9]), T.mul(F1, bar_identity(T, W, Z, x[9]))))
            and _zero(T, T.sub(bar_identity(T, X, Z, x[9]), T.mul(F2, bar_identity(T, W, Y, x[9]))))):
        failed.append("antiparallelogram")
    return failed


class FamilyProof:
    """The degree shadow (bounds, and the exponent width) and the exact expansion of a validated family-norm
    construction over Q[τ, p]. ``bars`` are the (index, bar) pairs to expand (the others hold by construction,
    ``local_bars``); ``level`` the relative norm's level (``quantities``)."""

    def __init__(self, steps, bars, tracer, line, level: int, n: int, max_mults: int | None):
        self.args, self.n = (steps, bars, tracer, line, level), n
        shadow = tower.Tower(_Shadow(n), max_mults)
        pts = run(steps, shadow)
        q = quantities(*self.args, shadow, pts=pts)
        self.k, self.mults = len(shadow.radicands), shadow.mults
        # every intermediate value is a summand of a computed value (a point coordinate, a radicand or a
        # quantity), so its exponents are within the largest structural bound of those
        bounds = [c.d for vec in list(q.values()) + list(shadow.radicands) + [v for P in pts.values() for v in P]
                  for c in vec if c.d is not None]
        self.top = max((max(d) for d in bounds), default=0)
        self.degree = [max((c.d[v] for vec in q.values() for c in vec if c.d is not None), default=0)
                       for v in range(n + 1)]

    def failures(self, max_terms: int | None = None, evaluate=()) -> tuple:
        """((key, mask, a monomial and its coefficient, the grid point or None), ...) for each quantity with a
        coefficient that is not the zero polynomial, and the term multiplications done (WorkExceeded past
        ``max_terms``).

        ``evaluate``: variable indices (0 = τ, i = parameter i) that are not expanded but set to the integers
        0, 1, −1, 2, −2, ... (D_v + 1 of them, D_v = the largest degree bound in v of the quantities' coefficients),
        on the whole grid: a coefficient is zero iff it is the zero polynomial in the other variables at every
        grid point (its coefficient of each monomial in the others is a polynomial in the evaluated variables of
        degree ≤ D_v in each, and one vanishing on such a grid is zero, by induction on the variables)."""
        work = _Work(max_terms)
        bits = max(self.top.bit_length() + 1, 2)
        axes = [[(k + 1) // 2 * (1 if k % 2 else -1) for k in range(self.degree[v] + 1)] for v in evaluate]
        out, open_ = [], None
        for point in _product(*axes):
            at = dict(zip(evaluate, point))
            dom = _Sparse(self.n, bits, work, at)
            values = quantities(*self.args, tower.Tower(dom))
            if open_ is None:
                open_ = set(values)
            for key in sorted(open_, key=str):
                for m, c in enumerate(values[key]):
                    if c.t:
                        mono, coef = max(c.t.items())
                        out.append((key, m, dom.unpack(mono), coef, at or None))
                        open_.discard(key)
                        break
            if not open_:
                break
        return out, work.n


def local_bars(steps: list, bars: list) -> dict:
    """{bar index: why it holds without its own expansion} (``local_lemmas``):

    * by construction: [pivot, B, r²] of a crank step B, [P, D, ρ1] / [Q, D, ρ2] of a dyad step D from P, Q;
    * from an earlier bar of the list: [U, P, ρ'] of an affine step P from U, V when (α² + β²) ρ = ρ' den² for
      a bar [U, V, ρ] (and [V, P, ρ''] when ((α − den)² + β²) ρ = ρ'' den²); [X, Y, ρ] / [X, Z, ρ] of a sum step
      X = Y + Z − V whose V mirrors W in the line Y Z, from a bar [W, Z, ρ] / [W, Y, ρ].

    Either order of a bar's ends; squared lengths compared exactly. A bar derived from another involves a
    point constructed after both ends of that one, so derivations are well founded; every bar of the list is
    established (by construction, derived, or expanded), hence so is every derived one."""
    index = {name: k for k, (name, _) in enumerate(steps)}
    by_name = dict(steps)

    def find(P, Q, rho=None):
        for j, (a, b, r) in enumerate(bars):
            if {a, b} == {P, Q} and (rho is None or r == rho):
                return j
        return None

    out = {}
    for i, (P, Q, rho) in enumerate(bars):
        if P not in index or Q not in index or P == Q:
            continue
        new, other = (P, Q) if index[P] > index[Q] else (Q, P)
        step = by_name[new]
        if step[0] == "crank" and step[1] == other and rho == _pmul(step[2], step[2]):
            out[i] = f"by the crank {new}"
        elif step[0] == "dyad" and ((step[1] == other and rho == step[3]) or (step[2] == other and rho == step[4])):
            out[i] = f"by the dyad {new}"
        elif step[0] == "affine" and other in (step[1], step[2]):
            U, V, al, be, den = step[1:]
            a = al if other == U else _sub(al, den)
            n2 = _add(_pmul(a, a), _pmul(be, be))
            for j, (x, y, r) in enumerate(bars):
                if j != i and {x, y} == {U, V} and _pmul(n2, r) == _pmul(rho, _pmul(den, den)):
                    out[i] = f"from bar {j} (the affine point {new})"
                    break
        elif step[0] == "sum" and other in (step[1], step[2]):
            Y, Z, Vn = step[1:]
            mirror = by_name.get(Vn)
            if mirror is not None and mirror[0] == "reflect" and (mirror[2], mirror[3]) == (Y, Z):
                W = mirror[1]
                j = find(W, Z if other == Y else Y, rho)
                if j is not None and j != i:
                    out[i] = f"from bar {j} (the antiparallelogram vertex {new})"
    return out


def _add(p: dict, q: dict) -> dict:
    out = dict(p)
    for e, c in q.items():
        out[e] = out.get(e, 0) + c
    return {e: c for e, c in out.items() if c}


def _sub(p: dict, q: dict) -> dict:
    return _add(p, {e: -c for e, c in q.items()})


def _pmul(p: dict, q: dict) -> dict:
    out: dict = {}
    for e1, c1 in p.items():
        for e2, c2 in q.items():
            e = tuple(x + y for x, y in zip(e1, e2))
            out[e] = out.get(e, 0) + c1 * c2
    return {e: c for e, c in out.items() if c}


def z_failures(steps: list, t, values: tuple) -> list:
    """Names of the points whose Z is formally zero as far as the exact values at (t, values) show (every
    coefficient of Z vanishes there): a point with Z = 0 identically would make its identities vacuous."""
    T = tower.Tower(_Point(t, values))
    pts = run(steps, T)
    return [name for name, (_, _, Z) in pts.items() if all(c == 0 for c in Z)], T, pts


class FamilyNormKind:
    """Methods of the document checker (document._Check) for kind family-norm."""

    def _family_poly(self, value, path: str) -> dict:
        return self.read.polynomial(value, path, self._family_params)

    def _family_steps(self, value) -> tuple:
        names, steps, radicals = set(), [], []

        def ref(v, p):
            if _str(v, p) not in names:
                raise _Invalid(p, f"{v[:40]!r} is not the name of an earlier step")
            return v

        def pair(body, bp):
            return tuple(ref(x, f"{bp}.from[{i}]") for i, x in enumerate(_list(body["from"], f"{bp}.from", 2)))

        for k, step in enumerate(self.read.count(value, "data.steps", "steps")):
            path = f"data.steps[{k}]"
            kinds = [key for key in step if key != "name"] if isinstance(step, dict) else []
            if len(kinds) != 1 or kinds[0] not in STEP_KINDS:
                raise _Invalid(path, "expected a name and one of " + ", ".join(STEP_KINDS))
            kind = kinds[0]
            name = _str(_object(step, path, ("name", kind))["name"], f"{path}.name")
            if canonical.NAME_RE.fullmatch(name) is None or name in names:
                raise _Invalid(f"{path}.name", f"not a new name: {name[:40]!r}")
            body, bp = step[kind], f"{path}.{kind}"
            if kind == "fixed":
                x, y = _list(body, bp, 2)
                spec = ("fixed", self._family_poly(x, f"{bp}[0]"), self._family_poly(y, f"{bp}[1]"))
            elif kind == "crank":
                body = _object(body, bp, ("pivot", "radius"))
                spec = ("crank", ref(body["pivot"], f"{bp}.pivot"), self._family_poly(body["radius"], f"{bp}.radius"))
            elif kind == "reflect":
                body = _object(body, bp, ("point", "line"))
                spec = ("reflect", ref(body["point"], f"{bp}.point"),
                        *(ref(x, f"{bp}.line[{i}]") for i, x in enumerate(_list(body["line"], f"{bp}.line", 2))))
            elif kind == "sum":
                body = _object(body, bp, ("plus", "minus"))
                spec = ("sum", *(ref(x, f"{bp}.plus[{i}]") for i, x in enumerate(_list(body["plus"], f"{bp}.plus", 2))),
                        ref(body["minus"], f"{bp}.minus"))
            elif kind == "affine":
                body = _object(body, bp, ("from", "coef", "den"))
                al, be = _list(body["coef"], f"{bp}.coef", 2)
                den = self._family_poly(body["den"], f"{bp}.den")
                self._family_needs_nonzero(den, f"{bp}.den")
                spec = ("affine", *pair(body, bp), self._family_poly(al, f"{bp}.coef[0]"),
                        self._family_poly(be, f"{bp}.coef[1]"), den)
            else:
                body = _object(body, bp, ("from", "d1sq", "d2sq", "sign"), ("root",))
                key = (*pair(body, bp), self._family_poly(body["d1sq"], f"{bp}.d1sq"),
                       self._family_poly(body["d2sq"], f"{bp}.d2sq"))
                s = _int(body["sign"], f"{bp}.sign", -1, 1)
                if s == 0:
                    raise _Invalid(f"{bp}.sign", "a sign is +1 or -1")
                if "root" in body:
                    if not radicals:
                        raise _Invalid(f"{bp}.root", "no radical has been introduced yet")
                    j = _int(body["root"], f"{bp}.root", 1, len(radicals))
                    if radicals[j - 1] != key:
                        raise _Invalid(f"{bp}.root", f"radical {j} was not introduced by a dyad with the same data")
                else:
                    radicals.append(key)
                    if len(radicals) > self.limits.max_radicals:
                        raise LimitExceeded(bp, "number of radicals", len(radicals), self.limits.max_radicals)
                    j = None
                spec = ("dyad", *key, s, j)
            names.add(name)
            steps.append((name, spec))
        return steps, names

    def _family_needs_nonzero(self, poly: dict, path: str) -> None:
        """``poly`` must be a non-zero constant times a product of powers of data.region.nonzero polynomials
        (found by trying every exponent vector of the right total degree; exact products compared)."""
        if not poly:
            raise _Invalid(path, "is the zero polynomial (it must be non-zero)")
        n = len(self._family_params)
        work = _Work(self.limits.max_total_terms)
        dom = _Sparse(n, 16, work)
        target = dom.poly(poly)
        lead = max(target.t.items())[1]
        degree = max(sum(e) for e in poly)
        factors = [(dom.poly(f), max(sum(e) for e in f)) for f in self._family_nonzero]
        factors = [(f, d) for f, d in factors if d > 0]

        def search(i, left, acc):
            if left == 0:
                c = max(acc.t.items())[1]
                return {m: v * lead / c for m, v in acc.t.items()} == target.t
            if i == len(factors):
                return False
            f, d = factors[i]
            power = acc
            for _ in range(left // d + 1):
                if search(i + 1, left, power):
                    return True
                left -= d
                if left < 0:
                    return False
                power = power * f
            return False

        try:
            found = degree < (1 << 15) and search(0, degree, dom.one)
        except tower.WorkExceeded:
            found = False
        if not found:
            raise _Invalid(path, f"{canonical.polynomial_text(sorted(poly.items(), reverse=True), self._family_params)}"
                                 " is not a non-zero constant times a product of powers of data.region.nonzero "
                                 "polynomials")

    def _kind_family_norm(self, data) -> None:
        data = _object(data, "data", ("family", "parameters", "region", "steps", "bars", "tracer", "line",
                                      "level", "witness"))
        if self.variables or self.equations or self.parameters:
            raise _Invalid("problem", "a family-norm certificate has no problem variables, parameters or equations")
        family = _str(data["family"], "data.family")
        params = _list(data["parameters"], "data.parameters")
        for i, p in enumerate(params):
            if canonical.NAME_RE.fullmatch(_str(p, f"data.parameters[{i}]")) is None or p == "tau" or params.index(p) != i:
                raise _Invalid(f"data.parameters[{i}]", f"not a new parameter name: {str(p)[:40]!r} (tau is the crank's)")
        if len(params) + 1 > self.limits.max_variables:
            raise LimitExceeded("data.parameters", "number of parameters", len(params), self.limits.max_variables)
        self._family_params = list(params)
        region = _object(data["region"], "data.region", ("nonzero", "positive"))
        nonzero = [self._family_poly(t, f"data.region.nonzero[{i}]")
                   for i, t in enumerate(_list(region["nonzero"], "data.region.nonzero"))]
        positive = [self._family_poly(t, f"data.region.positive[{i}]")
                    for i, t in enumerate(_list(region["positive"], "data.region.positive"))]
        for i, p in enumerate(nonzero):
            if not p:
                raise _Invalid(f"data.region.nonzero[{i}]", "the zero polynomial is never non-zero")
        self._family_nonzero = nonzero
        steps, names = self._family_steps(data["steps"])
        bars = []
        for i, bar in enumerate(self.read.count(data["bars"], "data.bars", "bars")):
            P, Q, rho = _list(bar, f"data.bars[{i}]", 3)
            for j, x in enumerate((P, Q)):
                if _str(x, f"data.bars[{i}][{j}]") not in names:
                    raise _Invalid(f"data.bars[{i}][{j}]", f"{str(x)[:40]!r} is not a step name")
            bars.append((P, Q, self._family_poly(rho, f"data.bars[{i}][2]")))
        if not bars:
            raise _Invalid("data.bars", "a linkage has bars")
        tracer = _str(data["tracer"], "data.tracer")
        if tracer not in names:
            raise _Invalid("data.tracer", f"{tracer[:40]!r} is not a step name")
        line = tuple(self._family_poly(t, f"data.line[{i}]") for i, t in enumerate(_list(data["line"], "data.line", 3)))
        try:
            self._family_needs_nonzero(line[0], "data.line[0]")
        except _Invalid:
            self._family_needs_nonzero(line[1], "data.line[1]")
        k = sum(1 for _, step in steps if step[0] == "dyad" and step[6] is None)
        level = _int(data["level"], "data.level", 0, k)
        witness = _object(data["witness"], "data.witness", ("tau", "values"))
        w_tau = self.read.rational(witness["tau"], "data.witness.tau")
        w_values = tuple(self.read.point(witness["values"], "data.witness.values", len(params)))
        left = self.limits.max_total_terms - self.read.budget[0]
        try:
            local = local_bars(steps, bars)
            proof = FamilyProof(steps, [(i, b) for i, b in enumerate(bars) if i not in local], tracer, line, level,
                                len(params), max_mults=left)
        except tower.WorkExceeded:
            raise LimitExceeded("data.steps", "total polynomial terms (parsed, derived and multiplied)",
                                f"more than {left} more", self.limits.max_total_terms) from None
        if proof.top > self.limits.max_tower_degree:
            raise LimitExceeded("data.steps", "degree bound in the family's construction", proof.top,
                                self.limits.max_tower_degree)
        self.read.charge(proof.mults, "data.steps (the degree shadow)")
        at_w = _Point(w_tau, w_values)
        for i, p in enumerate(nonzero):
            if at_w.poly(p) == 0:
                self.fail("data.witness", f"data.region.nonzero[{i}] vanishes at the witness")
        for i, p in enumerate(positive):
            if not at_w.poly(p) > 0:
                self.fail("data.witness", f"data.region.positive[{i}] is not > 0 at the witness")
        flat, _, _ = z_failures(steps, w_tau, w_values)
        if flat:
            self.fail("data.witness", f"the homogeneous coordinate Z of {', '.join(flat[:5])} has no non-zero "
                                      "coefficient at the witness (the construction must not be identically degenerate)")
        names_all = ["tau"] + self._family_params
        if local and local_lemmas():
            self.fail("data.bars", f"the checker's own lemma failed: {', '.join(local_lemmas())}")
        # fully symbolic first (cheapest for small families); past SYMBOLIC_TRY term multiplications, again
        # with τ set to integers (cheaper when the polynomials are large); both decide the same formal zeros
        limit = self.limits.max_family_work
        try:
            failures, terms = proof.failures(min(limit, SYMBOLIC_TRY))
            how = "by exact expansion in tau, " + ", ".join(params)
        except tower.WorkExceeded:
            try:
                failures, terms = proof.failures(limit - min(limit, SYMBOLIC_TRY), evaluate=(0,))
                terms += min(limit, SYMBOLIC_TRY)
                how = (f"by exact expansion in {', '.join(params)} at {proof.degree[0] + 1} integer values of tau "
                       f"(degree bound {proof.degree[0]} in tau)")
            except tower.WorkExceeded:
                raise LimitExceeded("data.steps", "family work (term multiplications of the exact expansion)",
                                    f"more than {limit}", limit) from None
        for key, m, point, value, t_at in failures:
            at = "*".join(v if e == 1 else f"{v}^{e}" for v, e in zip(names_all, point) if e) or "1"
            if t_at is not None:
                at += " (at " + ", ".join(f"{names_all[v]} = {x}" for v, x in t_at.items()) + ")"
            shown = canonical.rational_text(value)
            shown = shown if len(shown) <= 60 else shown[:40] + "..."
            if key == "line":
                what = "Phi" if level == k else f"the relative norm N_{{{level + 1}..{k}}}(Phi)"
                self.fail("data.line", f"{what} of the tracer's distance to the line is not formally zero: its "
                                       f"coefficient {m} has the term {shown}*{at}")
            else:
                self.fail(f"data.bars[{key[1]}]", f"bar {key[1]} does not have its length identically: coefficient "
                                                  f"{m} of hom(|P - Q|^2 - rho) has the term {shown}*{at}")
        text = lambda p: canonical.polynomial_text(sorted(p.items(), reverse=True), self._family_params) if p else "0"  # noqa: E731
        claim = {"kind": "family-straight-line", "family": family, "parameters": list(params),
                 "nonzero": [text(p) for p in nonzero], "positive": [text(p) for p in positive],
                 "tracer": tracer, "line": [text(p) for p in line],
                 "bars": [[P, Q, text(rho)] for P, Q, rho in bars],
                 "level": level, "radicals": k}
        where = " and ".join(filter(None, [", ".join(f"{text(p)} != 0" for p in nonzero),
                                           ", ".join(f"{text(p)} > 0" for p in positive)]))
        line_text = f"({text(line[0])}) x + ({text(line[1])}) y + ({text(line[2])}) = 0"
        if level == k:
            on = (f"the tracer {tracer} lies on the line {line_text} in every one of the {2 ** k} conjugate "
                  "assemblies of the construction (every choice of its square roots)")
        else:
            on = (f"for every choice of the first {level} of its {k} square roots, the product of the {2 ** (k - level)} "
                  f"conjugate values of the tracer {tracer}'s distance to the line {line_text} over the others is zero: "
                  f"some conjugate assembly has {tracer} on the line (which one is the branch is not decided here)")
        self.conclude(claim, {"PROVED"},
                      f"for every value of {', '.join(params)}{' with ' + where if where else ''} and every τ where "
                      f"the construction's points are finite (Z != 0), the dyad construction of the family "
                      f"{_quote(family)} (depth {proof.k}) gives every bar of data.bars its length in every conjugate "
                      f"assembly, and {on} (formal zeros {how}, {terms} term multiplications; {len(local)} of the "
                      f"{len(bars)} bars by construction or from others, by the checker's lemmas): the claim is PROVED")
