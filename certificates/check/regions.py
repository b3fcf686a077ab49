"""Kinds separation and merge: connected components of a semi-algebraic set.

With ``data.angle = {"cos": c, "sin": s}`` (two of problem.variables) the boxes, domain and seeds are in
the *paved coordinates*: the other variables in order, then u = θ/π with c = cos(πu), s = sin(πu); the
domain's u range must be [-1, 1] and u = -1 is identified with u = 1, so two closed boxes touch when they
share a point with u taken modulo 2 (the wrap-around through θ = ±π). A box is evaluated with c and s
replaced by rational bounds of cos(πu), sin(πu) over its u range (:func:`cos_sin_pi_bounds`: the values at
both ends, widened to ±1 where the range holds an extremum, decided exactly). A clearance-space design
(certificates/check/models.py ``clearance_model``) is evaluated in its leg form (the same functions:
d_i² = e_x² + e_y², e = (x, y) + R(c, s) p_i - b_i, each square of one interval) and yields the design
claim {kind: "clearance-merge", clearance, poses}: merge PROVED, separation REFUTED.
"""

from __future__ import annotations

import math
from fractions import Fraction

from . import trig
from .models import ClearanceModel
from .primitives import _F, _box_inside, _box_separated, _lower, _overlapping_pairs, _point_in, _Undecided, _upper
from .reading import _Invalid, _int, _list, _object, _show
from .sentences import _box_text, _quote

_BITS = 256          # fixed-point bits of the cos/sin evaluation
_SLACK = 1 << 12     # ulps added to every fixed-point bound (rounding of ~60 floor operations, generously)
_TRIG_CACHE: dict = {}


def _series(X: int, start: int) -> int:
    """Σ (-1)^k X^(2k+start)/(2k+start)! in fixed point (X = x·2^_BITS, 0 <= x <= π/4 + 2^-190), floors."""
    one = 1 << _BITS
    X2 = (X * X) >> _BITS
    term = one if start == 0 else X
    total, k = 0, 0
    while term:
        total += term if k % 2 == 0 else -term
        term = (term * X2 >> _BITS) // ((2 * k + start + 1) * (2 * k + start + 2))
        k += 1
    return total


def _cos_sin_reduced(w: Fraction) -> tuple:
    """Bounds (as fixed-point integers) of cos(πw), sin(πw) for 0 <= w <= 1/4: both monotone on [0, π/4],
    so the bounds come from the two ends of w·[π_lo, π_hi]; the alternating series' tail (<= the first
    omitted term < 1 ulp) and the floors are covered by _SLACK ulps."""
    p_lo, p_hi = trig.pi_bounds()
    lo = w * p_lo
    hi = w * p_hi
    X_lo = (lo.numerator << _BITS) // lo.denominator
    X_hi = -((-(hi.numerator << _BITS)) // hi.denominator)
    return ((_series(X_hi, 0) - _SLACK, _series(X_lo, 0) + _SLACK),
            (_series(X_lo, 1) - _SLACK, _series(X_hi, 1) + _SLACK))


def cos_sin_pi_point(u: Fraction) -> tuple:
    """Rational bounds ((c_lo, c_hi), (s_lo, s_hi)) of cos(πu), sin(πu): u reduced exactly modulo 2 and by
    the symmetries of the circle to w in [0, 1/4], then :func:`_cos_sin_reduced`."""
    if u in _TRIG_CACHE:
        return _TRIG_CACHE[u]
    v = u - 2 * ((u + 1) // 2)            # exactly in [-1, 1)
    sign_s = 1
    if v < 0:
        v, sign_s = -v, -1                # sin odd, cos even
    sign_c = 1
    if v > Fraction(1, 2):
        v, sign_c = 1 - v, -1             # cos(π - a) = -cos a, sin(π - a) = sin a
    swap = v > Fraction(1, 4)
    if swap:
        v = Fraction(1, 2) - v            # cos(π/2 - a) = sin a
    (c0, c1), (s0, s1) = _cos_sin_reduced(v)
    if swap:
        (c0, c1), (s0, s1) = (s0, s1), (c0, c1)
    one = 1 << _BITS
    c = (Fraction(max(c0, -one), one), Fraction(min(c1, one), one))
    s = (Fraction(max(s0, -one), one), Fraction(min(s1, one), one))
    if sign_c < 0:
        c = (-c[1], -c[0])
    if sign_s < 0:
        s = (-s[1], -s[0])
    if len(_TRIG_CACHE) > 200_000:
        _TRIG_CACHE.clear()
    _TRIG_CACHE[u] = (c, s)
    return c, s


def _holds(a: Fraction, b: Fraction, offset: Fraction) -> bool:
    """Some offset + 2k (k an integer) lies in [a, b] (exact, in integers: k = ceil((a - offset)/2))."""
    an, ad, bn, bd, on, od = a.numerator, a.denominator, b.numerator, b.denominator, offset.numerator, offset.denominator
    k = -((on * ad - an * od) // (2 * ad * od))
    return (on + 2 * k * od) * bd <= bn * od


def cos_sin_pi_bounds(a: Fraction, b: Fraction) -> tuple:
    """Bounds of cos(πu) and sin(πu) for every u in [a, b]."""
    (c0, c1), (s0, s1) = cos_sin_pi_point(a)
    (d0, d1), (t0, t1) = cos_sin_pi_point(b)
    c = [min(c0, d0), max(c1, d1)]
    s = [min(s0, t0), max(s1, t1)]
    if _holds(a, b, Fraction(0)):
        c[1] = Fraction(1)
    if _holds(a, b, Fraction(1)):
        c[0] = Fraction(-1)
    if _holds(a, b, Fraction(1, 2)):
        s[1] = Fraction(1)
    if _holds(a, b, Fraction(-1, 2)):
        s[0] = Fraction(-1)
    return tuple(c), tuple(s)


def _touch_periodic(p, q) -> bool:
    """Closed paved boxes share a point, the last coordinate u modulo 2."""
    if any(a[1] < b[0] or b[1] < a[0] for a, b in zip(p[:-1], q[:-1])):
        return False
    (a, b), (c, d) = p[-1], q[-1]
    return any(a <= d + 2 * k and c + 2 * k <= b for k in (-1, 0, 1))


def _down(q: Fraction) -> float:
    """A double <= q (q rounded to nearest, stepped down when above)."""
    f = float(q)
    return math.nextafter(f, -math.inf) if Fraction(f) > q else f


def _up(q: Fraction) -> float:
    f = float(q)
    return math.nextafter(f, math.inf) if Fraction(f) < q else f


def _periodic_pairs(boxes: list) -> list:
    """Pairs (j, k) of (box, j) entries whose closed boxes touch (u modulo 2); sort-and-sweep on x. A pair
    is first screened with doubles bounding the exact ends outward (a gap between them is a gap between the
    exact ends: the pair does not touch; the shifted u ends are stepped outward past the rounding of the
    sum); what the doubles cannot exclude is decided exactly. Paved boxes only (x, ..., u)."""
    import heapq
    up, down = math.inf, -math.inf
    step = math.nextafter
    order = sorted(boxes, key=lambda item: item[0][0][0])
    outer = []
    for box, _ in order:
        ends = [(_down(a), _up(b)) for a, b in box[1:]]
        (c, d) = ends[-1]
        shifted = tuple((step(c + 2 * j, down), step(d + 2 * j, up)) for j in (-1, 0, 1))
        outer.append((ends[:-1], c, d, shifted))
    active: list = []
    pairs = []
    for pos, (box, k) in enumerate(order):
        while active and active[0][0] < box[0][0]:
            heapq.heappop(active)
        middle, a, b, _ = outer[pos]
        for _, other in active:
            theirs, _, _, shifted = outer[other]
            if any(p[1] < q[0] or q[1] < p[0] for p, q in zip(middle, theirs)):
                continue
            if not any(a <= hi and lo <= b for lo, hi in shifted):
                continue
            other_box, j = order[other]
            if _touch_periodic(box, other_box):
                pairs.append((min(j, k), max(j, k)))
        heapq.heappush(active, (box[0][1], pos))
    return sorted(pairs)


class RegionKinds:
    """Methods of the document checker (document._Check) for kinds separation and merge."""

    def _region(self, data) -> tuple:
        if self.n == 0:
            raise _Invalid("problem.variables", "this kind needs at least one variable")
        arith = self._start(data, jacobian=False)
        self.angle = None
        if "angle" in data:
            angle = _object(data["angle"], "data.angle", ("cos", "sin"))
            if angle["cos"] not in self.variables or angle["sin"] not in self.variables or \
                    angle["cos"] == angle["sin"]:
                raise _Invalid("data.angle", "cos and sin name two different problem.variables")
            self.angle = (self.variables.index(angle["cos"]), self.variables.index(angle["sin"]))
        dim = self.n - 1 if self.angle else self.n
        if dim == 0:
            raise _Invalid("data.angle", "nothing left to pave")
        domain = self.read.box(data["domain"], "data.domain", dim)
        if self.angle and tuple(domain[-1]) != (-1, 1):
            self.fail("data.domain", "the angle coordinate u = θ/π must range over [-1, 1] (u = -1 ~ u = 1)")
        self.param_box = self.read.box(data["parameters"], "data.parameters", len(self.parameters))
        params = arith.intervals(self.param_box)
        seeds = [self.read.point(v, f"data.seeds[{i}]", dim)
                 for i, v in enumerate(_list(data["seeds"], "data.seeds", 2))]
        self.legform = None
        if isinstance(self.model, ClearanceModel):
            self._clearance_setup(arith, params)
        return arith, domain, params, seeds

    def _clearance_setup(self, arith, params) -> None:
        """A clearance design: the problem must be the model exactly (same inequalities, same order, factor 1:
        a negated inequality would be another set), the radical parameters must hold +sqrt(m), the angle
        chart must be (c, s); then the leg form is prepared for the evaluations."""
        model = self.model
        P = model.polys
        for j, (mine, theirs) in enumerate(zip(model.equations, self.equations)):
            if P.reduce(theirs, model.radicals) != mine:
                self.fail(f"problem.equations[{j}]", "is not inequality j of the design's clearance model "
                                                     "(rebuilt by the checker, in order, unscaled)")
        if len(model.equations) != len(self.equations):
            self.fail("problem.equations", f"the clearance model has {len(model.equations)} inequalities")
        if self.angle != (2, 3):
            raise _Invalid("data.angle", "a clearance space pavs (x, y, u) with c, s = cos, sin of πu")
        for i, m in model.radicals.items():
            lo, hi = self.param_box[i - self.n]
            if not (lo > 0 and lo * lo < m < hi * hi):
                self.fail(f"data.parameters[{i - self.n}]", f"the radical {self.names[i]} must range over [lo, hi] "
                                                             f"with 0 < lo and lo^2 < {m} < hi^2")
        names = params

        def value(p):
            total = arith.zero
            for exps, coeff in p.items():
                term = arith.num(coeff)
                for i, e in enumerate(exps):
                    for _ in range(e):
                        term = term * names[i - self.n]
                total = total + term
            return total

        self.legform = [tuple(value(v) for v in leg) for leg in model.legs]

    def _enclosures(self, box: list, params: list) -> list:
        """Enclosures of every g_j over a (paved) box: the leg form for a clearance design, else the compiled
        problem.equations with c, s replaced by their bounds when there is an angle chart."""
        arith = self.arith
        if self.angle:
            (c_lo, c_hi), (s_lo, s_hi) = cos_sin_pi_bounds(box[-1][0], box[-1][1])
            rest = iter(box[:-1])
            full = [((c_lo, c_hi) if i == self.angle[0] else (s_lo, s_hi) if i == self.angle[1] else next(rest))
                    for i in range(self.n)]
        else:
            full = box
        if self.legform is None:
            cache: dict = {}
            xs = arith.intervals(full)
            return [(f, xs, cache) for f in self.system.F]
        X, Y, C, S = arith.intervals(full)
        self.read.charge_work(30 * len(self.legform))
        out = []
        d2 = []
        for px, py, bx, by, _, _ in self.legform:
            ex = X + (C * px - S * py) - bx
            ey = Y + (S * px + C * py) - by
            d2.append(self._sq(ex) + self._sq(ey))
        for i, side in self.model.sides:
            out.append(d2[i] - self.legform[i][4] if side == "upper" else self.legform[i][5] - d2[i])
        return out

    def _sq(self, v):
        if type(v) is _F:   # the fast path: [0, top²] stepped up when v holds 0, else the product
            if v.lo <= 0.0 <= v.hi:
                top = max(-v.lo, v.hi)
                hi = math.nextafter(top * top, math.inf)
                if hi == math.inf:
                    raise _Undecided("overflow")
                return _F(0.0, hi)
            return v * v
        a, b = _lower(v), _upper(v)
        if a is not None and b is not None and a <= 0 <= b:
            top = max(-a, b)
            return self.arith.span(Fraction(0), top * top)
        return v * v

    def _values(self, box: list, params: list) -> list:
        got = self._enclosures(box, params)
        if self.legform is not None:
            return got
        return [self.arith.enclose(f, xs + params, cache) for f, xs, cache in got]

    def _not_in_set(self, xs, params: list, box=None):
        """(j, enclosure) for the first g_j not certainly <= 0 over the box x params, else None."""
        if box is not None:
            values = self._values(box, params)
            for j, value in enumerate(values):
                b = _upper(value)
                if b is None or b > 0:
                    return j, value
            return None
        cache: dict = {}
        for j, f in enumerate(self.system.F):
            value = self.arith.enclose(f, xs + params, cache)
            b = _upper(value)
            if b is None or b > 0:
                return j, value
        return None

    def _kind_separation(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "tree", "seeds"), ("angle", "multipliers"))
        arith, domain, params, seeds = self._region(data)
        multipliers = self._multipliers(data) if "multipliers" in data else []
        for i, seed in enumerate(seeds):
            bad = None if _point_in(seed, domain) is None else (-1, None)
            bad = bad or self._not_in_set(None, params, [(v, v) for v in seed])
            if bad is not None:
                self.fail(f"data.seeds[{i}]", "seed not inside the domain" if bad[0] < 0 else
                          f"inequality {bad[0]} at the seed is not certainly <= 0: {arith.fmt(bad[1])}")
        maybe = []
        nodes = self.read.count(data["tree"], "data.tree", "tree nodes")
        for path, node, box, tag in self._leaves(nodes, domain, "the domain"):
            if tag == "maybe" and len(node) == 1:
                maybe.append((box, len(maybe)))
            elif tag == "out" and len(node) == 2:
                j = _int(node[1], f"{path}[1]", 0, len(self.equations) - 1)
                value = self._values(box, params)[j]
                a = _lower(value)
                if a is None or a <= 0:
                    self.fail(path, f"interval enclosure of inequality {j} over the box is not certainly > 0: "
                                    f"{arith.fmt(value)}")
            elif tag == "combined" and len(node) == 2:
                k = _int(node[1], f"{path}[1]", 0, len(multipliers) - 1) if multipliers else None
                if k is None:
                    raise _Invalid(f"{path}[1]", "a combined leaf needs data.multipliers")
                value = self._combined(box, multipliers[k])
                a = _lower(value)
                if a is None or a <= 0:
                    self.fail(path, f"the centred form of the sum of data.multipliers[{k}] times the inequalities "
                                    f"over the box is not certainly > 0: {arith.fmt(value)}")
            else:
                raise _Invalid(path, "expected ['split', dim, at], ['combined', k], ['out', j] or ['maybe']")
        parent = list(range(len(maybe)))   # union-find over touching maybe leaves

        def root(k: int) -> int:
            while parent[k] != k:
                parent[k] = parent[parent[k]]
                k = parent[k]
            return k

        for j, k in (_periodic_pairs(maybe) if self.angle else _overlapping_pairs(maybe)):
            parent[root(j)] = root(k)
        holders = [{root(k) for box, k in maybe if _point_in(seed, box) is None} for seed in seeds]
        for i, held in enumerate(holders):
            if not held:
                self.fail(f"data.seeds[{i}]", "no maybe leaf holds the seed")
        if holders[0] & holders[1]:
            self.fail("data.seeds", "the maybe leaves holding the two seeds are joined by a chain of touching "
                                    "maybe leaves: separation not shown")
        if self.legform is not None:
            return self._clearance_claim(domain, seeds, merged=False)
        self.conclude({"kind": "separated"}, {"PROVED"},
                      f"data.seeds lie in S = {{x in data.domain ({_box_text(domain, self.variables)}) : every "
                      "problem.equations[j] <= 0} and in different connected components of S" + self._for_params())

    def _kind_merge(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "seeds"), ("angle", "chain", "path", "pieces"))
        arith, domain, params, seeds = self._region(data)
        if ("chain" in data) == ("path" in data) or ("path" in data) != ("pieces" in data):
            raise _Invalid("data", "a merge has either data.chain or data.path with data.pieces")
        if "path" in data:
            return self._merge_path(data, domain, seeds)
        chain = [self.read.box(b, f"data.chain[{k}]", len(domain))
                 for k, b in enumerate(self.read.count(data["chain"], "data.chain", "boxes"))]
        if not chain:
            raise _Invalid("data.chain", "a merge needs at least one box")
        for k, box in enumerate(chain):
            path = f"data.chain[{k}]"
            if not _box_inside(box, domain):
                self.fail(path, "box not inside the domain")
            bad = self._not_in_set(None, params, box)
            if bad is not None:
                self.fail(path, f"interval enclosure of inequality {bad[0]} over the box is not certainly <= 0: "
                                f"{arith.fmt(bad[1])}")
            if k and not (_touch_periodic(chain[k - 1], box) if self.angle else not _box_separated(chain[k - 1], box)):
                self.fail(path, f"box does not meet data.chain[{k - 1}]")
        for i, k in ((0, 0), (1, len(chain) - 1)):
            if _point_in(seeds[i], chain[k]) is not None:
                self.fail(f"data.seeds[{i}]", f"seed not inside data.chain[{k}]")
        if self.legform is not None:
            return self._clearance_claim(domain, seeds, merged=True)
        self.conclude({"kind": "merged"}, {"PROVED"},
                      f"data.seeds lie in one connected component of S = {{x in data.domain "
                      f"({_box_text(domain, self.variables)}) : every problem.equations[j] <= 0}}: the chain of "
                      "boxes joins them inside S" + self._for_params())

    # the multiplier exclusion and the path merge of a clearance space ---------------------------------
    def _multipliers(self, data) -> list:
        """data.multipliers: vectors of rationals >= 0, one per inequality, not all zero (clearance designs)."""
        if self.legform is None:
            raise _Invalid("data.multipliers", "multipliers are read for a clearance design only")
        out = []
        for k, vector in enumerate(_list(data["multipliers"], "data.multipliers")):
            path = f"data.multipliers[{k}]"
            values = [self.read.rational(v, f"{path}[{j}]")
                      for j, v in enumerate(_list(vector, path, len(self.equations)))]
            for j, v in enumerate(values):
                if v < 0:
                    self.fail(f"{path}[{j}]", "a multiplier must be >= 0")
            if not any(values):
                self.fail(path, "the multipliers are all zero")
            out.append(values)
        return out

    def _legs_over(self, X, Y, C, S) -> list:
        """Per leg (e_x, e_y, ∂e_x/∂θ, ∂e_y/∂θ) over the given enclosures (leg form)."""
        out = []
        for px, py, bx, by, _, _ in self.legform:
            rx = C * px - S * py
            ry = S * px + C * py
            out.append((X + rx - bx, Y + ry - by, -ry, rx))
        return out

    def _trig(self, a: Fraction, b: Fraction) -> tuple:
        arith = self.arith
        (c_lo, c_hi), (s_lo, s_hi) = cos_sin_pi_point(a) if a == b else cos_sin_pi_bounds(a, b)
        return arith.span(c_lo, c_hi), arith.span(s_lo, s_hi)

    def _combined(self, box: list, mu: list):
        """An enclosure of Φ = Σ_j μ_j g_j over a paved box by the centred form about the box centre m:
        Φ(m) + Σ_k G_k (B_k - m_k), G the natural enclosure of ∇Φ over the box (x, y, u = θ/π: the
        u-derivative is π times the θ-derivative), Φ = Σ_i a_i d_i² + K in the leg form."""
        arith = self.arith
        self.read.charge_work(60 * len(self.legform))
        mid = [(lo + hi) / 2 for lo, hi in box]
        Cm, Sm = self._trig(mid[2], mid[2])
        centre = self._legs_over(arith.num(mid[0]), arith.num(mid[1]), Cm, Sm)
        C, S = self._trig(box[2][0], box[2][1])
        X, Y = arith.span(*box[0]), arith.span(*box[1])
        over = self._legs_over(X, Y, C, S)
        a = [Fraction(0)] * len(self.legform)
        value = arith.zero
        for (i, side), m in zip(self.model.sides, mu):
            if m:
                a[i] += m if side == "upper" else -m
                bound = self.legform[i][4] if side == "upper" else self.legform[i][5]
                value = value - arith.num(m) * bound if side == "upper" else value + arith.num(m) * bound
        gx = gy = gu = arith.zero
        for ai, (ex, ey, _, _), (Ex, Ey, Tx, Ty) in zip(a, centre, over):
            if ai == 0:
                continue
            q = arith.num(ai)
            value = value + q * (self._sq(ex) + self._sq(ey))
            gx = gx + q * Ex
            gy = gy + q * Ey
            gu = gu + q * (Ex * Tx + Ey * Ty)
        p_lo, p_hi = trig.pi_bounds()
        two_pi = arith.span(2 * p_lo, 2 * p_hi)
        two = arith.num(Fraction(2))
        steps = [arith.span(lo - m, hi - m) for (lo, hi), m in zip(box, mid)]
        return value + two * gx * steps[0] + two * gy * steps[1] + two_pi * gu * steps[2]

    def _segment_inside(self, a: list, b: list, n: int):
        """None if the segment a -> b lies in S (n equal pieces, each by the centred form in t, leg form), else
        (piece, inequality, enclosure) of the first that fails."""
        arith = self.arith
        d = [q - p for p, q in zip(a, b)]
        p_lo, p_hi = trig.pi_bounds()
        two_pi = arith.span(2 * p_lo, 2 * p_hi)
        two = arith.num(Fraction(2))
        dx, dy, du = (arith.num(v) for v in d)
        for i in range(n):
            self.read.charge_work(60 * len(self.legform))
            t0, t1 = Fraction(i, n), Fraction(i + 1, n)
            p0 = [p + t0 * v for p, v in zip(a, d)]
            p1 = [p + t1 * v for p, v in zip(a, d)]
            pm = [(u + v) / 2 for u, v in zip(p0, p1)]
            values = self._values([(v, v) for v in pm], None)
            hull = [(min(u, v), max(u, v)) for u, v in zip(p0, p1)]
            C, S = self._trig(*hull[2])
            over = self._legs_over(arith.span(*hull[0]), arith.span(*hull[1]), C, S)
            slopes = [two * Ex * dx + two * Ey * dy + two_pi * (Ex * Tx + Ey * Ty) * du for Ex, Ey, Tx, Ty in over]
            half = arith.span(-(t1 - t0) / 2, (t1 - t0) / 2)
            for j, ((leg, side), value) in enumerate(zip(self.model.sides, values)):
                slope = slopes[leg] if side == "upper" else -slopes[leg]
                total = value + slope * half
                b_ = _upper(total)
                if b_ is None or b_ > 0:
                    return i, j, total
        return None

    def _merge_path(self, data, domain, seeds) -> None:
        """data.path: points p_0 ... p_n (paved; the angle coordinate unreduced, |u| <= 8: a path on the circle),
        data.pieces: n_k >= 1 per segment; every segment p_k -> p_(k+1) lies in S (its n_k pieces by the
        centred form in t), x and y of every point in the domain; p_0 = seed 0 and p_n = seed 1 (u modulo 2).
        The polyline is a connected subset of S holding both seeds."""
        if self.legform is None:
            raise _Invalid("data.path", "a path merge is read for a clearance design only")
        arith = self.arith
        n = len(domain)
        points = [self.read.point(v, f"data.path[{k}]", n)
                  for k, v in enumerate(self.read.count(data["path"], "data.path", "points"))]
        pieces = [_int(v, f"data.pieces[{k}]", 1, 4096)
                  for k, v in enumerate(self.read.count(data["pieces"], "data.pieces", "pieces"))]
        if len(points) < 2 or len(pieces) != len(points) - 1:
            raise _Invalid("data.pieces", "one count per segment of data.path (at least one segment)")
        for k, p in enumerate(points):
            if _point_in(p[:-1], domain[:-1]) is not None or abs(p[-1]) > 8:
                self.fail(f"data.path[{k}]", "point outside the domain (x, y) or |u| > 8")
        for i, k in ((0, 0), (1, len(points) - 1)):
            p, s = points[k], seeds[i]
            if list(p[:-1]) != list(s[:-1]) or (p[-1] - s[-1]) % 2 != 0:
                self.fail(f"data.seeds[{i}]", f"seed is not data.path[{k}] (u modulo 2)")
        for k in range(len(pieces)):
            bad = self._segment_inside(points[k], points[k + 1], pieces[k])
            if bad is not None:
                self.fail(f"data.path[{k}]", f"piece {bad[0]} of the segment to data.path[{k + 1}]: the centred "
                                             f"enclosure of inequality {bad[1]} is not certainly <= 0: "
                                             f"{arith.fmt(bad[2])}")
        return self._clearance_claim(domain, seeds, merged=True)

    def _clearance_claim(self, domain, seeds, merged: bool) -> None:
        """The design claim of a clearance space: the domain is the workspace (x, y exactly, divided by the
        scale) times the whole circle; the seeds, in design units, are the claim's poses."""
        model = self.model
        for i, want in ((0, model.x), (1, model.y)):
            if tuple(domain[i]) != tuple(want):
                self.fail(f"data.domain[{i}]", f"is not the design's workspace range divided by design.scale: "
                                               f"[{_show(want[0])}, {_show(want[1])}]")
        L = model.scale
        poses = [[_text(x * L), _text(y * L), _angle(u)] for x, y, u in seeds]
        delta = _text(model.delta)
        verdict = "PROVED" if merged else "REFUTED"
        shown = "; ".join(f"({p[0]}, {p[1]}, {p[2]})" for p in poses)
        where = ("lie in one connected component (a chain of boxes inside it joins them)" if merged else
                 "lie in different connected components (an outer paving separates them)")
        self.conclude({"kind": "clearance-merge", "clearance": delta, "poses": poses}, {verdict},
                      f"the poses (x, y, θ) {shown} of the robot {_quote(model.name)} (embedded design) {where} of "
                      f"its clearance space at Δ = {delta} (|d_i - l_i| <= k_i·Δ for every leg, x and y in the "
                      f"workspace, θ on the whole circle): the claim 'merged at Δ = {delta}' is {verdict}")


def _text(q: Fraction) -> str:
    q = Fraction(q)
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


def _angle(u: Fraction) -> str:
    u = Fraction(u)
    return {0: "0", 1: "pi", -1: "-pi"}.get(u, f"{_text(u)}*pi") if u in (0, 1, -1) else f"{_text(u)}*pi"


def _design_without_clearance(child) -> dict:
    design = child.doc.get("design")
    return {k: v for k, v in design.items() if k != "clearance"} if isinstance(design, dict) else {}


class ClearanceBracket:
    """Methods of the document checker for the critical-clearance claim of a composite (kind composite)."""

    def _clearance_bracket(self, children, established) -> bool:
        """A composite of a separation at Δ_lo and a merge at Δ_hi of one robot's clearance space, same poses:
        the clearance space grows with Δ, so the critical clearance Δ* = inf{Δ : merged} lies in [Δ_lo, Δ_hi].
        Returns False (nothing concluded) when the parts are not such a pair."""
        claim = self.doc.get("claim")
        if not (isinstance(claim, dict) and claim.get("kind") == "critical-clearance"):
            return False
        if len(children) != 2 or any(c.conclusion is None or not isinstance(c.model, ClearanceModel)
                                     for c in children):
            self.fail("data.parts", "a critical-clearance bracket is a separation and a merge of a clearance space")
            return True
        (sep, sep_verdicts), (mer, mer_verdicts) = (c.conclusion for c in children)
        if children[0].doc["kind"] != "separation" or children[1].doc["kind"] != "merge":
            self.fail("data.parts", "part 0 must be the separation (kind separation), part 1 the merge")
            return True
        if sep["poses"] != mer["poses"]:
            self.fail("data.parts[1].claim.poses", "the two decisions are about different poses")
        if _design_without_clearance(children[0]) != _design_without_clearance(children[1]):
            self.fail("data.parts[1].design", "the two decisions are about different robots")
        lo, hi = children[0].model.delta, children[1].model.delta
        if not lo <= hi:
            self.fail("data.parts", "separated at a larger clearance than merged (impossible: S grows with Δ)")
            return True
        rel = claim.get("rel_width")
        width = None
        try:
            width = self.read.rational(rel, "claim.rel_width")
        except _Invalid as exc:
            self.fail(exc.path, exc.message)
            return True
        if not (width > 0 and hi - lo <= width * lo):
            self.fail("claim.rel_width", f"the bracket [{_text(lo)}, {_text(hi)}] is not that narrow")
            return True
        derived = {"kind": "critical-clearance", "lo": _text(lo), "hi": _text(hi), "rel_width": rel,
                   "poses": sep["poses"]}
        name = children[0].model.name
        self.conclude(derived, {"PROVED"},
                      f"the critical clearance Δ* (the least Δ at which the clearance-space regions of the poses "
                      f"{sep['poses']} of the robot {_quote(name)} merge) lies in [{_text(lo)}, {_text(hi)}] "
                      f"(relative width <= {rel}): separated at Δ = {_text(lo)}, merged at Δ = {_text(hi)}, and the "
                      "clearance space grows with Δ; " + "; ".join(established))
        return True
