"""Screw-system certificates that bound a rank: ball mode, generic claims, and singular (docs/mechanisms.md).

``mechanism_rank`` is the kind-rank entry point for kinecert.mechanism/1 designs: it sends exact claims to
screws.exact_mechanism_rank and decides the bounded ones here. Generic claims (a serial chain with
symbolic joint variables): a non-zero minor at one rational configuration gives rank >= r, and Cramer
kernel vectors of that minor that annihilate every twist row identically, as polynomials in the joint
variables, give rank <= r. Ball mode (``design.radius``): a minor whose determinant ball excludes 0 gives
rank >= r; nothing gives an upper bound. Singular: the actuated wrench system V (Zoppi, Zlatanov &
Molfino's Z) has a full rank certificate.
"""

from __future__ import annotations

import math
from fractions import Fraction

from kinecert.certificates import canonical

from .reading import _Invalid, _indices, _int, _list, _object
from .screws import MechanismModel, _full_rank, _minor_rank, _reciprocal_ranks, _rows, exact_mechanism_rank
from .sentences import _quote


def mechanism_rank(check, data) -> None:
    """Kind rank with a mechanism design (called from exact.ExactKinds._kind_rank)."""
    model: MechanismModel = check.model
    claim = check.claim
    kind = claim.get("kind")
    if model.blocks and (kind == "singular" or model.radius is not None
                         or (isinstance(data, dict) and "generic" in data)):
        raise _Invalid("design.legs", "series-parallel legs (parallel blocks) are certified for exact rank, "
                                      "mobility, overconstraint and type claims only")
    if kind == "singular":
        return _singular(check, model, data)
    if model.radius is not None or (isinstance(data, dict) and "generic" in data):
        return _bounded(check, model, data)
    return exact_mechanism_rank(check, model, data)


def _chain(model, records, path):
    """A leg's elementary 1-dof joints: (twist, axis, point or None, rotates, translates), rational data."""
    def rat(v, what):
        out = []
        for x in v:
            if any(x[1:]):
                raise _Invalid(path, f"generic claims need rational joint data ({what} is irrational)")
            out.append(x[0])
        return out

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    out = []
    for kind, u, p, h, axes, _ in records:
        u = rat(u, "an axis") if u is not None else None
        p = rat(p, "a point") if p is not None else None

        def rev(a):
            return (a + cross(p, a), a, p, True, False)
        zero = [Fraction(0)] * 3
        if kind == "R":
            out.append(rev(u))
        elif kind == "P":
            out.append((zero + u, u, None, False, True))
        elif kind == "H":
            hh = rat([h], "a pitch")[0]
            out.append((u + [m + hh * x for m, x in zip(cross(p, u), u)], u, p, True, True))
        elif kind == "C":
            out += [rev(u), (zero + u, u, None, False, True)]
        elif kind == "U":
            out += [rev(rat(a, "an axis")) for a in axes]
        else:
            out += [rev([Fraction(int(k == c)) for c in range(3)]) for k in range(3)]
    return out


def _chain_names(chain):
    names = []
    for k, (_, _, _, rot, tra) in enumerate(chain, start=1):
        names += ([f"t{k}"] if rot else []) + ([f"s{k}"] if tra else [])
    return names


class _P:
    """The checker's polynomials {exponents: Fraction} with ring operators (for the product of exponentials)."""

    __slots__ = ("n", "t", "read")

    def __init__(self, n, t, read):
        self.n, self.t, self.read = n, {e: c for e, c in t.items() if c}, read

    def _c(self, o):
        return o if isinstance(o, _P) else _P(self.n, {(0,) * self.n: Fraction(o)}, self.read)

    def __add__(self, o):
        o = self._c(o)
        out = dict(self.t)
        for e, c in o.t.items():
            out[e] = out.get(e, 0) + c
        return _P(self.n, out, self.read)

    __radd__ = __add__

    def __neg__(self):
        return _P(self.n, {e: -c for e, c in self.t.items()}, self.read)

    def __sub__(self, o):
        return self + (-self._c(o))

    def __rsub__(self, o):
        return self._c(o) - self

    def __mul__(self, o):
        o = self._c(o)
        self.read.charge(len(self.t) * len(o.t), "data.generic")
        out = {}
        for e1, c1 in self.t.items():
            for e2, c2 in o.t.items():
                e = tuple(a + b for a, b in zip(e1, e2))
                out[e] = out.get(e, 0) + c1 * c2
        return _P(self.n, out, self.read)

    __rmul__ = __mul__


def _poe_rows(chain, values, one, zero):
    """Rows d^2 Ad(g_1 ... g_{j-1}) xi_j (the Cayley rotation and the product of exponentials of
    docs/mechanisms.md) at joint values ``values`` (ring elements: Fractions or _P)."""
    def mv(A, v):
        return [A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2] for i in range(3)]

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    R = [[one if i == k else zero for k in range(3)] for i in range(3)]
    p, d, rows, it = [zero] * 3, one, [], iter(values)
    for twist, u, a, rot, tra in chain:
        Rw, Rv = mv(R, twist[:3]), mv(R, twist[3:])
        rows.append([d * x for x in Rw] + [d * x + y for x, y in zip(Rv, cross(p, Rw))])
        if rot:
            t = next(it)
            uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
            de = one + t * t * uu
            S = [[zero, -u[2], u[1]], [u[2], zero, -u[0]], [-u[1], u[0], zero]]
            Re = [[(one - t * t * uu) * int(i == k) + t * 2 * S[i][k] + t * t * (2 * u[i] * u[k]) for k in range(3)]
                  for i in range(3)]
            pe = [de * a[i] - mv(Re, a)[i] for i in range(3)]
        else:
            de, Re, pe = one, [[one if i == k else zero for k in range(3)] for i in range(3)], [zero] * 3
        if tra:
            s = next(it)
            pe = [pe[i] + de * s * u[i] for i in range(3)]
        p = [x + de * y for x, y in zip(mv(R, pe), p)]
        R = [[R[i][0] * Re[0][k] + R[i][1] * Re[1][k] + R[i][2] * Re[2][k] for k in range(3)] for i in range(3)]
        d = d * de
    return rows


def _bounds_target(check, model, claim, leg_i):
    """('twists' | 'wrenches', the claim's subject) for a bounded claim on leg ``leg_i``."""
    kind, of = claim.get("kind"), claim.get("of")
    names = [n for n, _ in model.legs]
    if kind == "rank" and isinstance(of, str) and of.startswith("legs."):
        parts = of.split(".")
        if len(parts) != 3 or parts[1] not in names or parts[2] not in ("twists", "wrenches"):
            raise _Invalid("claim.of", f"unknown path {of[:60]!r}")
        if names.index(parts[1]) != leg_i:
            raise _Invalid("data.leg", "not the leg of claim.of")
        return parts[2], f"the {parts[2][:-2] if parts[2] == 'wrenches' else parts[2][:-1]} system of leg {_quote(parts[1])}"
    if kind not in ("rank", "mobility"):
        raise _Invalid("claim.kind", "bounded (generic or ball-mode) claims are rank or mobility claims")
    if len(model.legs) != 1:
        raise _Invalid("claim", "platform claims from rank bounds need a one-leg (serial) mechanism")
    if kind == "mobility" or of == "platform.twists":
        return "twists", ("the platform twist system (the instantaneous mobility 6 - dim W) of the serial chain"
                          if kind == "mobility" else "the platform twist system of the serial chain")
    if of != "platform.wrenches":
        raise _Invalid("claim.of", "expected legs.NAME.twists|wrenches or platform.twists|wrenches")
    return "wrenches", "the platform constraint system of the serial chain"


def _bounded(check, model, data) -> None:
    claim = check.claim
    ball = model.radius is not None
    data = _object(data, "data", ("leg", "ball" if ball else "generic"))
    leg_i = _int(data["leg"], "data.leg", 0, len(model.legs) - 1)
    what, subject = _bounds_target(check, model, claim, leg_i)
    records = model.joints[leg_i]
    n_rows = len(model.legs[leg_i][1])
    who = f"the mechanism {_quote(model.name)}"
    if ball:
        b = _object(data["ball"], "data.ball", ("minor", "prec"))
        from .primitives import _Arith, _excludes_zero
        a = _Arith(check.read.prec(b["prec"], "data.ball.prec"), check.read.charge_work)
        rad = a.span(-model.radius, model.radius)
        roots = [a.ctx.sqrt(a.num(Fraction(m))) for m in model.radicands]

        def num(x):
            total = a.zero
            for mask, c in enumerate(x):
                if c:
                    term = a.num(c)
                    for j in range(model.k):
                        if mask >> j & 1:
                            term = term * roots[j]
                    total = total + term
            return total + rad

        def vec(v):
            return [num(x) for x in v]

        def cross(p, q):
            return [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]
        rows = []
        for kind, u, p, h, axes, _ in records:
            u = vec(u) if u is not None else None
            p = vec(p) if p is not None else None
            if kind == "R":
                rows.append(u + cross(p, u))
            elif kind == "P":
                rows.append([a.zero] * 3 + u)
            elif kind == "H":
                hh = num(h)
                rows.append(u + [m + hh * x for m, x in zip(cross(p, u), u)])
            elif kind == "C":
                rows += [u + cross(p, u), [a.zero] * 3 + u]
            elif kind == "U":
                for ax in axes:
                    ax = vec(ax)
                    rows.append(ax + cross(p, ax))
            else:
                for k in range(3):
                    e = [a.one if c == k else a.zero for c in range(3)]
                    rows.append(e + cross(p, e))
        w = _object(b["minor"], "data.ball.minor", ("rows", "cols"))
        size = len(_list(w["rows"], "data.ball.minor.rows"))
        if size > min(n_rows, 6):
            raise _Invalid("data.ball.minor", "larger than the matrix")
        ri = _indices(w["rows"], "data.ball.minor.rows", size, n_rows)
        ci = _indices(w["cols"], "data.ball.minor.cols", size, 6)
        a.charge(_fact(size) * size)
        if size and not _excludes_zero(_laplace([[rows[i][j] for j in ci] for i in ri], a.zero)):
            check.fail("data.ball.minor", "the determinant ball of this minor contains 0")
            return
        lo, hi = size, min(n_rows, 6)
        base_extra = {"radius": canonical.rational_text(model.radius)}
        how = (f"from data known to within {canonical.rational_text(model.radius)} (ball mode: a twist rank "
               "is bounded below by a minor whose determinant ball excludes 0, above by the number of rows only)")
    else:
        g = _object(data["generic"], "data.generic", ("variables", "point", "minor", "kernel"))
        chain = _chain(model, records, "data.generic")
        names = _chain_names(chain)
        if _list(g["variables"], "data.generic.variables") != names:
            raise _Invalid("data.generic.variables", f"expected the joint variables {names}")
        point = check.read.point(g["point"], "data.generic.point", len(names))
        k = 0
        for twist, u, a, rot, tra in chain:      # an H joint's (t, s) is a configuration only on s = h theta(t)
            if rot and tra and (point[k] != 0 or point[k + 1] != 0):
                raise _Invalid("data.generic.point", f"the H joint's variables {names[k]}, {names[k + 1]} must be 0 "
                                                     "at the lower-bound configuration")
            k += int(rot) + int(tra)
        M0 = _poe_rows(chain, point, Fraction(1), Fraction(0))
        w = _object(g["minor"], "data.generic.minor", ("rows", "cols"))
        size = _minor_rank(check, M0, w, "data.generic.minor")
        lo, hi = size, min(n_rows, 6)
        if g["kernel"] is not None:
            kern = _object(g["kernel"], "data.generic.kernel", ("vectors", "cols"))
            vecs = _list(kern["vectors"], "data.generic.kernel.vectors")
            if not vecs or len(vecs) > 6:
                raise _Invalid("data.generic.kernel.vectors", "expected 1 to 6 vectors")
            n = len(names)
            X = [[_P(n, check.read.polynomial(x, f"data.generic.kernel.vectors[{k}][{c}]", names), check.read)
                  for c, x in enumerate(_list(v, f"data.generic.kernel.vectors[{k}]", 6))] for k, v in enumerate(vecs)]
            one, zero = _P(n, {(0,) * n: Fraction(1)}, check.read), _P(n, {}, check.read)
            sym = _poe_rows(chain, [_P(n, {tuple(int(i == k) for i in range(n)): Fraction(1)}, check.read)
                                    for k in range(n)], one, zero)
            for k, x in enumerate(X):
                for i, row in enumerate(sym):
                    acc = zero
                    for ra, xb in zip(row, x):
                        acc = acc + ra * xb
                    if acc.t:
                        check.fail(f"data.generic.kernel.vectors[{k}]",
                                   f"twist row {i} times this vector is not identically zero")
                        return
            kc = _indices(kern["cols"], "data.generic.kernel.cols", len(X), 6)
            at = [[_eval(x[c], point) for c in kc] for x in X]
            if check._det(at, "data.generic.kernel") == 0:
                check.fail("data.generic.kernel.cols", "the kernel vectors are not shown independent at the point")
                return
            hi = min(hi, 6 - len(X))
        base_extra = {"generic": True}
        how = ("in any general configuration of the joint variables " + ", ".join(names) +
               (" (a non-zero minor at one rational configuration" +
                ("; kernel vectors vanishing identically)" if g["kernel"] is not None else ")")))
    if what == "wrenches":
        lo, hi = 6 - hi, 6 - lo
    equals = claim.get("equals")
    base = {"kind": claim.get("kind"), "equals": equals, "over": model.field} | \
        ({"of": claim.get("of")} if "of" in claim else {}) | base_extra
    if not isinstance(equals, int) or isinstance(equals, bool):
        raise _Invalid("claim.equals", "expected an integer")
    if lo == hi == equals:
        verdict = "PROVED"
    elif equals < lo or equals > hi:
        verdict = "REFUTED"
    else:
        check.fail("data", f"the certified bounds {lo} <= dim <= {hi} decide no verdict for {equals}")
        return
    bounds = f"dimension {lo}" if lo == hi else f"dimension between {lo} and {hi}"
    check.conclude(base, {verdict}, f"{subject} of {who} has {bounds} {how}; the claimed "
                                    f"{claim.get('kind')} {equals} is {verdict}")


def _eval(p, point):
    total = Fraction(0)
    for e, c in p.t.items():
        term = c
        for x, k in zip(point, e):
            if k:
                term *= x ** k
        total += term
    return total


def _fact(n):
    return math.factorial(n)


def _laplace(M, zero):
    n = len(M)
    if n == 1:
        return M[0][0]
    total = zero
    for j in range(n):
        term = M[0][j] * _laplace([row[:j] + row[j + 1:] for row in M[1:]], zero)
        total = total + term if j % 2 == 0 else total - term
    return total


def _singular(check, model, data) -> None:
    """dim V for V = sum of the legs' wrenches reciprocal to their passive joints; singular iff < 6."""
    claim = check.claim
    data = _object(data, "data", ("legs", "system"))
    legs = _list(data["legs"], "data.legs", len(model.legs))
    d = model.degree
    V = []
    for i, ((leg_name, _), P, leg) in enumerate(zip(model.legs, model.passive, legs)):
        where = f"data.legs[{i}]"
        leg = _object(leg, where, ("actuation", "passive_minor", "actuation_minor"))
        A = _rows(check, model, leg["actuation"], f"{where}.actuation")
        ranks = _reciprocal_ranks(
            check, model, P, A, leg, where, "passive_minor", "actuation_minor",
            row_fail=lambda a, b: (f"{where}.actuation[{a}]",
                                   f"not reciprocal to passive twist {b} of leg {_quote(leg_name)}"),
            rank_fail=f"rank(passive) + rank(V_i) = 6 over {model.field}: the rows are not shown to span the "
                      "leg's actuated constraint system")
        if ranks is None:
            return
        V += A
    check._screw_kernel = []
    R = _full_rank(check, model.doubled(V) if V else [], data["system"], "data.system", model)
    if R is None:
        return
    dim_V = R // d
    equals = claim.get("equals")
    if not isinstance(equals, bool):
        raise _Invalid("claim.equals", "expected true or false")
    base = {"kind": "singular", "equals": equals, "over": model.field}
    singular = dim_V < 6
    verdict = "PROVED" if singular == equals else "REFUTED"
    state = ("singular (dim V < 6: the input-output matrix Z of Z xi = Lambda qdot, whose rows span V, has rank below 6)"
             if singular else "not singular (dim V = 6: the actuated joints control the platform, and Z of "
             "Z xi = Lambda qdot, whose rows span V, has rank 6)")
    check.conclude(base, {verdict}, f"the actuated wrench system V (sum of the legs' wrenches reciprocal to their "
                                    f"passive joints) of the mechanism {_quote(model.name)} has dimension {dim_V} over "
                                    f"{model.field}: it is {state}; the claim singular = {str(equals).lower()} "
                                    f"is {verdict}")
