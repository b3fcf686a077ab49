"""Kind family-instance: a design's straight-line claim PROVED from a family-norm certificate (check/family.py)
at the design's parameter values, with the branch identified symbolically over the whole τ range instead of a
certified branch of pieces (issue 16, "the pin").

The data (docs/certificates.md, "Family instances"): ``family`` (a full family-norm document, checked here by
its own rules; its claim must have level = radicals: the tracer is on the line in EVERY conjugate, and every
radicand of its construction must lie in Q[τ, p] — no nested radical), ``values`` (the parameters at the
instance, rationals), ``assign`` (each problem variable x_J / y_J -> [family point, "x" / "y"]), ``tracer``
(the design tracer's [X, Y, W], as in tower-norm), ``line`` (the claim's line), ``range`` [τa, τb], ``start``
(a branch of kind-branch pieces holding the design's start θ: the assembly) and ``pin`` {t, signs}.

What is verified, exactly (τ symbolic, every parameter set to its value; the family checker's construction
formulas and exact sparse arithmetic):
1. the family certificate is valid and PROVED, and the values satisfy its region (nonzero ≠ 0, positive > 0);
2. every problem equation F_i: hom(F_i) = 0 in the tower over Q[τ] (every conjugate construction solves the
   design's system identically), and the design's tracer is the family's tracer (hom(X) Z_T = X_T hom(W),
   hom(Y) Z_T = Y_T hom(W)); data.line is a non-zero multiple of the family's line at the values;
3. the sign conditions on [τa, τb], decided exactly by Sturm sequences (no real root in [τa, τb]): every radicand
   R_j > 0; the norms N(Z_J) of every point's Z, N(hom(W)) and N(hom(det ∂F/∂x)) (the Jacobian in the problem
   variables, rows cleared by a common factor each) have no root;
4. the start: data.start is a certified branch (kind branch's rules) with a piece holding the design's start θ
   (check/straight_line.py), data.pin.t lies in that piece and in [τa, τb], and the conjugate with data.pin.signs
   at τ = pin.t lies strictly inside the piece's box (exact rational interval arithmetic); [τa, τb] covers the
   start piece and the claim's τ range.

What follows. For τ in [τa, τb] every conjugate c(τ) is real (R_j > 0), finite (Z ≠ 0), a solution of the
design's system (2.) and regular (det ∂F/∂x ≠ 0), so a real-analytic curve of regular configurations; its tracer
is on the family's line (the family statement at values in its region; level = k: every conjugate), which is
the claim's. The piece holds a unique solution for each τ of its interval, the design's assembly at the start;
c_pin(pin.t) is inside it, so c_pin is the branch there, and by the implicit function theorem (regular points
have a unique solution curve through them) the branch through the assembly is c_pin over all of [τa, τb]: the
tracer stays on the line over the claim range. No per-instance norm, branch of pieces or pin separation is
needed: those are the family certificate's and these sign conditions' work.
"""

from __future__ import annotations

from fractions import Fraction
from math import gcd, isqrt, lcm

from kinecert.certificates import canonical

from . import tower
from .family import _Point, _Work, run
from .reading import LimitExceeded, _Invalid, _int, _list, _object, _show, _str
from .sentences import _line_text

SQRT_BITS = 200   # the pin's square roots are enclosed to 2^-200 (relative to the denominator)


def _short(text: str, limit: int = 120) -> str:
    """A family's title for a sentence: whole up to ``limit`` characters, else cut with an ellipsis."""
    return text if len(text) <= limit else text[:limit - 3] + "..."


# ---------------------------------------------------------------- univariate polynomials over Q (exact)
class QPoly:
    """A polynomial in τ with rational coefficients as integers over one positive denominator: Σ c_e τ^e / d
    (exact; the denominator is reduced by the content after each product)."""

    __slots__ = ("c", "d")

    def __init__(self, c: dict, d: int = 1):
        self.c, self.d = c, d

    def __add__(self, o):
        if not o.c:
            return self
        if not self.c:
            return o
        if self.d == o.d:
            a, b, d = self.c, o.c, self.d
            out = dict(a)
            for e, v in b.items():
                w = out.get(e, 0) + v
                if w:
                    out[e] = w
                else:
                    out.pop(e, None)
            return QPoly(out, d)
        d = lcm(self.d, o.d)
        fa, fb = d // self.d, d // o.d
        out = {e: v * fa for e, v in self.c.items()}
        for e, v in o.c.items():
            w = out.get(e, 0) + v * fb
            if w:
                out[e] = w
            else:
                out.pop(e, None)
        return QPoly(out, d)

    def __neg__(self):
        return QPoly({e: -v for e, v in self.c.items()}, self.d)

    def __sub__(self, o):
        return self + (-o)

    def __mul__(self, o):
        if not self.c or not o.c:
            return QPoly({})
        out: dict = {}
        if len(self.c) == 1:
            (e1, v1), = self.c.items()
            out = {e1 + e: v1 * v for e, v in o.c.items()}
        elif len(o.c) == 1:
            (e2, v2), = o.c.items()
            out = {e + e2: v * v2 for e, v in self.c.items()}
        else:
            other = list(o.c.items())
            for e1, v1 in self.c.items():
                for e2, v2 in other:
                    k = e1 + e2
                    out[k] = out.get(k, 0) + v1 * v2
            out = {e: v for e, v in out.items() if v}
        d = self.d * o.d
        if d > 1 and out:
            g = gcd(d, *out.values())
            if g > 1:
                out, d = {e: v // g for e, v in out.items()}, d // g
        return QPoly(out, d)


class _Univariate:
    """The domain Q[τ] with every family parameter set to its value (QPoly elements), for tower.Tower."""

    def __init__(self, values: tuple):
        self.values = values
        self.zero, self.one, self.tau = QPoly({}), QPoly({0: 1}), QPoly({1: 1})

    @staticmethod
    def const(q):
        q = Fraction(q)
        return QPoly({0: q.numerator}, q.denominator) if q else QPoly({})

    @staticmethod
    def tau_power(e: int):
        return QPoly({e: 1})

    def poly(self, p: dict):
        total = Fraction(0)
        for exps, c in p.items():
            term = Fraction(c)
            for v, e in zip(self.values, exps):
                if e:
                    term *= Fraction(v) ** e
            total += term
        return self.const(total)

    @staticmethod
    def is_zero(c) -> bool:
        return not c.c


def _univariate(vec: list) -> list:
    """A base-ring element (a QPoly) as coefficients [c_0, c_1, ...] (Fractions)."""
    q = vec[0] if vec else QPoly({})
    if not q.c:
        return []
    out = [Fraction(0)] * (max(q.c) + 1)
    for e, c in q.c.items():
        out[e] = Fraction(c, q.d)
    return out


def _trim(p: list) -> list:
    while p and p[-1] == 0:
        p.pop()
    return p


def _value(p: list, x: Fraction) -> Fraction:
    v = Fraction(0)
    for c in reversed(p):
        v = v * x + c
    return v


def _integer_primitive(p: list) -> list:
    """p (rational coefficients) times a positive rational: coprime integers (the same signs everywhere)."""
    den = lcm(*(Fraction(c).denominator for c in p))
    ints = [int(Fraction(c) * den) for c in p]
    g = gcd(*ints)
    return [c // g for c in ints]


def _positive_remainder(a: list, b: list) -> list:
    """A positive multiple of the remainder of a by b (integer polynomials): each step replaces a by
    |lc(b)| a − sgn(lc(b)) lc(a) x^s b (its leading term cancels) and divides out the content."""
    a = list(a)
    sign, scale = (1 if b[-1] > 0 else -1), abs(b[-1])
    while len(a) >= len(b) and a:
        top, shift = a[-1], len(a) - len(b)
        a = [scale * c for c in a]
        for i, c in enumerate(b):
            a[shift + i] -= sign * top * c
        _trim(a)
        if a:
            g = gcd(*a)
            if g > 1:
                a = [c // g for c in a]
    return a


def _sign_at(p: list, x: Fraction) -> int:
    """The sign of the integer polynomial p at x = u/q (q > 0): that of q^d p(u/q) = Σ_i c_i u^i q^(d−i)."""
    u, q = x.numerator, x.denominator
    v, qp = 0, 1
    for c in reversed(p):   # Horner on the homogenised form: v ← v u + c_i q^(d−i)
        v = v * u + c * qp
        qp *= q
    return (v > 0) - (v < 0)


def _variations(chain: list, x: Fraction) -> int:
    signs = [s for s in (_sign_at(p, x) for p in chain) if s]
    return sum(1 for a, b in zip(signs, signs[1:]) if a != b)


def roots_in(p: list, a: Fraction, b: Fraction) -> bool:
    """Whether p has a real root in [a, b] (exactly: p(a), p(b), then Sturm's theorem on (a, b), which counts
    distinct roots for any p with p(a) p(b) ≠ 0; the chain's members are replaced by positive multiples, which
    keeps every sign). The zero polynomial has roots everywhere."""
    p = _trim([Fraction(c) for c in p])
    if not p:
        return True
    if _value(p, a) == 0 or _value(p, b) == 0:
        return True
    if len(p) == 1:
        return False
    first = _integer_primitive(p)
    chain = [first, _integer_primitive([i * c for i, c in enumerate(first)][1:])]
    while len(chain[-1]) > 1:
        r = _positive_remainder(chain[-2], chain[-1])
        if not r:
            break
        chain.append([-c for c in r])
    return _variations(chain, a) != _variations(chain, b)


# ---------------------------------------------------------------- exact rational intervals (the pin)
def _sqrt_bounds(r: Fraction) -> tuple:
    n, d = r.numerator * r.denominator, r.denominator
    s = isqrt(n << (2 * SQRT_BITS))
    scale = d << SQRT_BITS
    return Fraction(s, scale), Fraction(s + 1, scale)


def _imul(x: tuple, y: tuple) -> tuple:
    p = (x[0] * y[0], x[0] * y[1], x[1] * y[0], x[1] * y[1])
    return min(p), max(p)


def _element_bounds(vec: list, roots: list) -> tuple:
    """[lo, hi] of Σ_m c_m Π_{j in m} w_j for exact rational c_m and w_j in the given rational intervals."""
    lo = hi = Fraction(0)
    for m, c in enumerate(vec):
        if not c:
            continue
        term = (Fraction(c), Fraction(c))
        for j, w in enumerate(roots):
            if m >> j & 1:
                term = _imul(term, w)
        lo, hi = lo + term[0], hi + term[1]
    return lo, hi


class FamilyInstanceKind:
    """Methods of the document checker (document._Check) for kind family-instance."""

    def _hom_terms(self, poly: dict, assign: list, tau_index: int, d: dict | None = None) -> list:
        """compile_hom's terms of ``poly`` with the clearing degrees ``d`` (point -> degree, at least poly's own;
        default: poly's own): hom(f) = f(construction) Π_J Z_J^{d_J}."""
        return tower.compile_hom(poly, assign, tau_index, d)

    def _kind_family_instance(self, data) -> None:
        data = _object(data, "data", ("family", "values", "assign", "tracer", "line", "range", "start", "pin"))
        if self.model is None or self.model.format != "kinecert.linkage/1":
            raise _Invalid("design", "a family-instance certificate carries its kinecert.linkage/1 design")
        if self.model.radicals:   # a linkage model always has them (check/models.py)
            raise _Invalid("design", "designs with irrational dimensions (radical unknowns) are not supported")
        if self.parameters != ["tau"]:
            raise _Invalid("problem.parameters", "a family instance has exactly one parameter, tau")
        # 1. the family certificate, by its own rules
        fam = data["family"]
        child = self._check_part(fam, "data.family")
        if child.doc.get("kind") != "family-norm" or child.conclusion is None or child.reasons:
            raise _Invalid("data.family", "is not a valid family-norm certificate")
        fclaim, fverdicts = child.conclusion
        if fam.get("verdict") != "PROVED" or "PROVED" not in fverdicts:
            raise _Invalid("data.family", "the family certificate is not PROVED")
        if fclaim["level"] != fclaim["radicals"]:
            raise _Invalid("data.family", f"the family's line holds for one conjugate over {fclaim['radicals'] - fclaim['level']}"
                                          " radical(s) only (level < radicals): a branch of it needs the per-instance pin")
        fdata = fam["data"]
        self._family_params = list(fdata["parameters"])
        self._family_nonzero = [self._family_poly(t, f"data.family.data.region.nonzero[{i}]")
                                for i, t in enumerate(fdata["region"]["nonzero"])]
        steps, names = self._family_steps(fdata["steps"])
        positive = [self._family_poly(t, "data.family.data.region.positive") for t in fdata["region"]["positive"]]
        fline = [self._family_poly(t, "data.family.data.line") for t in fdata["line"]]
        ftracer = fdata["tracer"]
        n = len(self._family_params)
        values = tuple(self.read.point(data["values"], "data.values", n))
        at = _Point(0, values)
        for i, p in enumerate(self._family_nonzero):
            if at.poly(p) == 0:
                self.fail("data.values", f"the family's region condition nonzero[{i}] fails: it vanishes there")
        for i, p in enumerate(positive):
            if not at.poly(p) > 0:
                self.fail("data.values", f"the family's region condition positive[{i}] fails: it is not > 0 there")
        if self.reasons:   # outside the region the family statement says nothing
            return
        # the construction at the values, τ symbolic (univariate: every exponent is τ's)
        work = _Work(self.limits.max_family_work)
        T = tower.Tower(_Univariate(values), self.limits.max_family_work)
        try:
            pts = run(steps, T)
        except tower.WorkExceeded:
            raise LimitExceeded("data.family", "family work", f"more than {work.limit}", work.limit) from None
        if any(len(R) > 1 for R in T.radicands):
            raise _Invalid("data.family", "a radicand of the construction involves a lower radical (nested): the "
                                          "sign conditions are stated for radicands in Q[tau] only")
        k = len(T.radicands)
        # 2. the design's equations, tracer and line
        raw = _object(data["assign"], "data.assign", self.variables)
        assign = []
        for v in self.variables:
            point, coord = _list(raw[v], f"data.assign.{v}", 2)
            if _str(point, f"data.assign.{v}[0]") not in names or coord not in ("x", "y"):
                raise _Invalid(f"data.assign.{v}", "expected [family point name, 'x' or 'y']")
            assign.append((point, 0 if coord == "x" else 1))
        tau_index = self.names.index("tau")
        hom = tower.HomEvaluator(T, pts)
        zero = lambda vec: all(not c.c for c in vec)   # noqa: E731

        def expand(what, fn):
            try:
                return fn()
            except tower.WorkExceeded:
                raise LimitExceeded(what, "family work", f"more than {work.limit}", work.limit) from None

        for i, f in enumerate(self.equations):
            if not zero(expand("problem.equations", lambda f=f: hom.hom(self._hom_terms(f, assign, tau_index)))):
                self.fail(f"problem.equations[{i}]", "the family's construction at data.values does not satisfy it "
                                                    "identically (check data.values and data.assign)")
        X, Y, W = (self.read.polynomial(v, f"data.tracer[{i}]", self.names)
                   for i, v in enumerate(_list(data["tracer"], "data.tracer", 3)))
        common: dict = {}
        for p in (X, Y, W):
            for term in self._hom_terms(p, assign, tau_index):
                for J, ax, ay, z in term[2]:
                    common[J] = max(common.get(J, 0), ax + ay + z)
        hX, hY, hW = (expand("data.tracer", lambda p=p: hom.hom(self._hom_terms(p, assign, tau_index, common)))
                      for p in (X, Y, W))
        XT, YT, ZT = pts[ftracer]
        for i, (h, c) in enumerate(((hX, XT), (hY, YT))):
            if not zero(T.sub(T.mul(h, ZT), T.mul(c, hW))):
                self.fail(f"data.tracer[{i}]", f"the design's tracer is not the family's tracer {ftracer} at data.values")
        a, b, c = self.read.point(data["line"], "data.line", 3)
        if a == 0 and b == 0:
            raise _Invalid("data.line", "a and b cannot both be 0")
        FA, FB, FC = (at.poly(p) for p in fline)
        if FA == 0 and FB == 0:
            self.fail("data.values", "the family's line degenerates there (A = B = 0)")
            return
        if not (a * FB == b * FA and a * FC == c * FA and b * FC == c * FB):
            self.fail("data.line", f"{_line_text(a, b, c)} is not a multiple of the family's line at data.values "
                                   f"({_line_text(FA, FB, FC)})")
        # 3. sign conditions over [τa, τb]
        ta, tb = self.read.point(data["range"], "data.range", 2)
        if not ta < tb:
            raise _Invalid("data.range", "needs τa < τb")
        conditions = [(f"radicand R_{j + 1}", R, True) for j, R in enumerate(T.radicands)]
        conditions += [(f"N(Z) of {name}", expand("data.family", lambda P=P: T.norm(P[2])), False)
                       for name, P in pts.items()]
        conditions.append(("N(hom(W)) of the design's tracer", expand("data.tracer", lambda: T.norm(hW)), False))
        conditions.append(("N(hom(det dF/dx)) (the Jacobian in the problem variables)",
                           expand("problem.equations", lambda: T.norm(self._jacobian(T, hom, assign, tau_index))), False))
        for what, vec, positive_ in conditions:
            p = _univariate(vec)
            if len(p) - 1 > self.limits.max_tower_degree:
                raise LimitExceeded("data.range", f"degree of {what}", len(p) - 1, self.limits.max_tower_degree)
            self.read.charge(len(p) * len(p), "data.range (Sturm sequences)")
            if roots_in(p, ta, tb):
                self.fail("data.range", f"{what} has a real root in [{_show(ta)}, {_show(tb)}] (or vanishes identically)")
            elif positive_ and not _value(p, ta) > 0:
                self.fail("data.range", f"{what} is negative on [{_show(ta)}, {_show(tb)}] (no real assembly)")
        # 4. the start and the pin
        t_name, _, pieces = self._branch(data["start"], "data.start")
        if t_name != "tau":
            raise _Invalid("data.start.parameter", "expected tau")
        setting = self._straight_line_setting(pieces, (X, Y, W))
        pin = _object(data["pin"], "data.pin", ("t", "signs"))
        t_pin = self.read.rational(pin["t"], "data.pin.t")
        signs = [_int(s, f"data.pin.signs[{j}]", -1, 1) for j, s in enumerate(_list(pin["signs"], "data.pin.signs", k))]
        if 0 in signs:
            raise _Invalid("data.pin.signs", "a sign is +1 or -1")
        piece = next((p for p in pieces if p[0][0] <= t_pin <= p[0][1]), None)
        if piece is None or not ta <= t_pin <= tb:
            self.fail("data.pin.t", f"{_show(t_pin)} is not in a piece of data.start and in data.range")
        else:
            self._family_pin(steps, values, t_pin, signs, assign, piece[1])
        if setting is None:
            raise _Invalid("design", "a family-instance certificate carries its design")
        lo = min(pieces[0][0][0], setting["tau"][0][0])
        hi = max(pieces[-1][0][1], setting["tau"][1][1])
        covered = ta <= lo and hi <= tb
        if not covered:
            self.fail("data.range", f"[{_show(ta)}, {_show(tb)}] does not cover the start piece and the claim's "
                                    f"τ range [{_show(lo)}, {_show(hi)}]")
        claim = setting["claim"]
        given = [canonical.rational_text(v) for v in (a, b, c)]
        if claim["line"] is not None and claim["line"] != given:
            claim = dict(claim, line=given)
        self.conclude(claim, {"PROVED"} if covered else set(),
                      f"the tracer {setting['tracer']} of the linkage {setting['name']} lies on {_line_text(a, b, c)} "
                      f"for every θ in {setting['range_text']} along the branch {setting['through']}: the design is the "
                      f"family {_short(fdata['family'])!r} at {', '.join(f'{p} = {_show(v)}' for p, v in zip(self._family_params, values))} "
                      f"(inside its region), every conjugate of its construction solves the design's system, is real, "
                      f"finite and regular for τ in [{_show(ta)}, {_show(tb)}] (Sturm sequences), and the branch is the "
                      f"conjugate {signs} there (the family statement: every conjugate's tracer on the line): the claim "
                      "is PROVED")

    def _jacobian(self, T, hom, assign, tau_index) -> list:
        """hom of det(∂F_i/∂x_j) with row i cleared by one factor Π_J Z_J^{d_iJ} (so the determinant is det ∂F/∂x
        at the construction times Π_i of them): memoised Laplace expansion along the rows."""
        n = len(self.variables)
        if len(self.equations) != n:
            raise _Invalid("problem.equations", f"{len(self.equations)} equations in {n} variables: not square")
        rows = []
        for f in self.equations:
            entries = {}
            for j in range(n):
                df = {}
                for exps, coef in f.items():
                    if exps[j]:
                        e = list(exps)
                        e[j] -= 1
                        df[tuple(e)] = df.get(tuple(e), 0) + coef * exps[j]
                df = {e: v for e, v in df.items() if v}
                if df:
                    entries[j] = df
            d: dict = {}
            for df in entries.values():
                for term in self._hom_terms(df, assign, tau_index):
                    for J, ax, ay, z in term[2]:
                        d[J] = max(d.get(J, 0), ax + ay + z)
            rows.append({j: hom.hom(self._hom_terms(df, assign, tau_index, d)) for j, df in entries.items()})
        memo: dict = {}

        def det(i: int, cols: int) -> list:
            if i == n:
                return T.const(1)
            got = memo.get(cols)
            if got is not None:
                return got
            total = [T.zero]
            sign = 1
            for j in range(n):
                if not cols >> j & 1:
                    continue
                if j in rows[i]:
                    minor = det(i + 1, cols & ~(1 << j))
                    term = T.mul(rows[i][j], minor)
                    total = T.add(total, term) if sign > 0 else T.sub(total, term)
                sign = -sign
            memo[cols] = total
            return total

        return det(0, (1 << n) - 1)

    def _family_pin(self, steps, values, t, signs, assign, box) -> None:
        """The conjugate with ``signs`` at τ = t, in exact rational intervals, strictly inside the piece's box."""
        T = tower.Tower(_Point(t, values))
        pts = run(steps, T)
        roots = []
        for j, R in enumerate(T.radicands):
            r = Fraction(R[0])
            if not r > 0:
                self.fail("data.pin.t", f"radicand R_{j + 1} is not > 0 at the pin")
                return
            lo, hi = _sqrt_bounds(r)
            roots.append((lo, hi) if signs[j] > 0 else (-hi, -lo))
        for i, (point, coord) in enumerate(assign):
            P = pts[point]
            zl, zh = _element_bounds(P[2], roots)
            if zl <= 0 <= zh:
                self.fail("data.pin", f"Z of {point} is not certainly non-zero at the pin")
                return
            vl, vh = _element_bounds(P[coord], roots)
            q = [vl / zl, vl / zh, vh / zl, vh / zh]
            lo, hi = box[i]
            if not (lo < min(q) and max(q) < hi):
                self.fail(f"data.assign.{self.variables[i]}", f"the conjugate {signs} at the pin τ = {_show(t)} is not "
                                                              f"strictly inside data.start's box ({self.variables[i]})")
