"""Screw-system certificates (design format kinecert.mechanism/1, certificate kind ``rank``).

The checker rebuilds every joint twist from ``design.legs`` (R: (u; p x u), P: (0; u), H: (u; p x u + h u),
C: R and P, U: R about each of ``axes`` through p, S: R about x, y, z through p) over the field
K = Q(sqrt m_1, ..., sqrt m_k) of ``design.radicals``, after verifying that no product of a non-empty
subset of the radicands is a perfect square. Then [K : Q] = 2^k with Q-basis sqrt(m_S) (S a subset; if
sqrt a is in F(sqrt b) then sqrt a or sqrt(ab) is in F, so by induction sqrt(m_j) in Q(sqrt m_i, i < j)
would make m_j m_S a square), and for a matrix M over K the rational matrix D(M) of the Q-linear map
x -> Mx in the bases sqrt(m_S) e_j has rank 2^k rank_K M (the image is a K-space). Numbers are polynomial
texts in the radicals' names, reduced by sqrt(m)^2 = m.

For each leg i, with T_i its twists and W_i = ``data.legs[i].wrenches``: every wrench is reciprocal to every
twist (w o t = w_w . v_t + w_t . v_w = 0, exact); a non-zero minor of D(T_i) of size 2^k r_i and one of
D(W_i) of size 2^k (6 - r_i). Then rank T_i = r_i and W_i spans T_i^recip exactly (W_i lies in T_i^recip,
whose dimension 6 - rank T_i is at most 6 - r_i, and W_i has rank at least 6 - r_i). The claimed system's
matrix (its twists, its wrenches, or all wrenches stacked for the platform) has a full rank certificate
(``data.system``: minor and kernel basis of its doubled matrix). The platform twist system is the
reciprocal of W = sum W_i: swapped kernel vectors of the stacked wrenches (they span it over K).

Type claims (the c-xi type): xi = dim S + 3 - rank(S + couples) (``data.couples``, a full rank
certificate), c = dim S - xi; S is a c-0-xi-inf system when its pitch form Q(s) = w . v vanishes on S
(``pitch_form.zero``: every s_i o s_j = 0) or takes both signs (``positive``, ``negative``: coefficient
vectors over S's rows, signs decided exactly): the isotropic vectors of an indefinite or zero form span.
"""

from __future__ import annotations

import math
from fractions import Fraction

from kinecert.certificates import canonical

from .reading import LimitExceeded, _Invalid, _indices, _int, _list, _object, _str
from .sentences import _quote

FORMAT = "kinecert.mechanism/1"
MAX_RADICALS = 4          # doubled matrices are 2^k times larger in each direction
MAX_JOINTS = 200
JOINT_FIELDS = {"R": ("axis", "point"), "P": ("axis",), "H": ("axis", "point", "pitch"), "C": ("axis", "point"),
                "U": ("axes", "point"), "S": ("point",)}


class MechanismModel:
    """The checker's own rebuild of a mechanism design: field, legs' names and twists."""

    def __init__(self, name, radicands, legs):
        self.name = name
        self.radicands = radicands        # increasing
        self.k = len(radicands)
        self.degree = 1 << self.k
        self.legs = legs                  # [(name, twists)]
        self.format = FORMAT
        self.radius = None                # ball mode (design.radius): every number within it of its value
        self.joints = []                  # per leg: [(type, axis, point, pitch, axes, actuated)] (K coordinates)
        self.passive = []                 # per leg: the twists of its joints without actuated = true
        self.blocks = {}                  # leg index -> parts of a series-parallel leg (twists completed from data)
        self.field = "Q" if not radicands else "Q(" + ",".join(f"sqrt{m}" for m in radicands) + ")"

    # K arithmetic on coordinate vectors (index = subset mask) -------------------------------
    def zero(self):
        return [Fraction(0)] * self.degree

    def const(self, q):
        out = self.zero()
        out[0] = Fraction(q)
        return out

    def _mv(self, mask):
        out = 1
        for j, m in enumerate(self.radicands):
            if mask >> j & 1:
                out *= m
        return out

    def add(self, a, b, s=1):
        return [x + s * y for x, y in zip(a, b)]

    def mul(self, a, b):
        out = self.zero()
        for e, x in enumerate(a):
            if x:
                for c, y in enumerate(b):
                    if y:
                        out[e ^ c] += x * y * self._mv(e & c)
        return out

    def is_zero(self, a):
        return not any(a)

    def cross(self, a, b):
        return [self.add(self.mul(a[1], b[2]), self.mul(a[2], b[1]), -1),
                self.add(self.mul(a[2], b[0]), self.mul(a[0], b[2]), -1),
                self.add(self.mul(a[0], b[1]), self.mul(a[1], b[0]), -1)]

    def dot(self, a, b):
        out = self.zero()
        for x, y in zip(a, b):
            out = self.add(out, self.mul(x, y))
        return out

    def reciprocal(self, s, t):
        return self.add(self.dot(s[:3], t[3:]), self.dot(t[:3], s[3:]))

    def sign(self, a, k=None) -> int:
        """Exact sign: sign(u + w sqrt m) from sign u, sign w and sign(u^2 - m w^2) (u, w in the smaller field)."""
        k = self.k if k is None else k
        if k == 0:
            return (a[0] > 0) - (a[0] < 0)
        half = 1 << (k - 1)
        u, w, m = a[:half], a[half:2 * half], self.radicands[k - 1]
        su, sw = self.sign(u, k - 1), self.sign(w, k - 1)
        if sw == 0 or su == sw:
            return su if su else sw
        if su == 0:
            return sw
        sub = MechanismModel("", self.radicands[:k - 1], [])
        norm = sub.add(sub.mul(u, u), [m * x for x in sub.mul(w, w)], -1)
        return su * sub.sign(norm)

    def doubled(self, rows):
        m, n, d = len(rows), 6, self.degree
        out = [[Fraction(0)] * (d * n) for _ in range(d * m)]
        for i, row in enumerate(rows):
            for j, x in enumerate(row):
                for e, c in enumerate(x):
                    if c:
                        for cm in range(d):
                            out[(e ^ cm) * m + i][cm * n + j] += c * self._mv(e & cm)
        return out

    def from_doubled(self, v):
        return [[v[c * 6 + j] for c in range(self.degree)] for j in range(6)]


def _radicands(design, read) -> tuple[list[str], list[int]]:
    rad = design.get("radicals")
    if not isinstance(rad, dict):
        raise _Invalid("design.radicals", "expected an object name -> radicand")
    if len(rad) > MAX_RADICALS:
        raise LimitExceeded("design.radicals", "radicals of a mechanism", len(rad), MAX_RADICALS)
    pairs = []
    for name, m in rad.items():
        if canonical.NAME_RE.fullmatch(name) is None:
            raise _Invalid("design.radicals", f"not a name: {name[:40]!r}")
        pairs.append((_int(m, f"design.radicals.{name}", 2, 10 ** 12), name))
    pairs.sort()
    ms = [m for m, _ in pairs]
    for mask in range(1, 1 << len(ms)):
        prod = 1
        for j, m in enumerate(ms):
            if mask >> j & 1:
                prod *= m
        if math.isqrt(prod) ** 2 == prod:
            raise _Invalid("design.radicals", f"the radicands are not independent: the product {prod} of some of "
                                              "them is a perfect square (the doubling needs [K : Q] = 2^k)")
    return [n for _, n in pairs], ms


def mechanism_design(check, design: dict) -> MechanismModel:
    """The checker's model of a kinecert.mechanism/1 design (called from document._Check._design)."""
    _object(design, "design", ("format", "name", "radicals", "legs"), ("radius",))
    name = _str(design["name"], "design.name")
    names, ms = _radicands(design, check.read)
    model = MechanismModel(name, ms, [])
    if "radius" in design:
        model.radius = check.read.rational(design["radius"], "design.radius")
        if model.radius <= 0:
            raise _Invalid("design.radius", "a ball radius is positive")

    def number(text, path):
        return _radical_number(check.read, model, text, path, names)

    def vector(value, path):
        return [number(x, f"{path}[{i}]") for i, x in enumerate(_list(value, path, 3))]

    total = 0
    seen = set()

    def one(joint, jw, twists, records, passive):
        nonlocal total
        total += 1
        if total > MAX_JOINTS:
            raise LimitExceeded("design.legs", "joints", total, MAX_JOINTS)
        kind = joint.get("type") if isinstance(joint, dict) else None
        if kind not in JOINT_FIELDS:
            raise _Invalid(f"{jw}.type", f"expected one of {', '.join(JOINT_FIELDS)}")
        joint = _object(joint, jw, ("type",) + JOINT_FIELDS[kind], ("actuated",) if kind in "RPH" else ())
        actuated = joint.get("actuated", False)
        if actuated is not True and actuated is not False:
            raise _Invalid(f"{jw}.actuated", "expected true or false")
        p = vector(joint["point"], f"{jw}.point") if "point" in joint else None
        u = vector(joint["axis"], f"{jw}.axis") if "axis" in joint else None
        first = len(twists)

        def rev(axis):
            return axis + model.cross(p, axis)
        if kind == "R":
            twists.append(rev(u))
        elif kind == "P":
            twists.append([model.zero()] * 3 + u)
        elif kind == "H":
            h = number(joint["pitch"], f"{jw}.pitch")
            m = model.cross(p, u)
            twists.append(u + [model.add(mi, model.mul(h, ui)) for mi, ui in zip(m, u)])
        elif kind == "C":
            twists += [rev(u), [model.zero()] * 3 + u]
        elif kind == "U":
            axes = _list(joint["axes"], f"{jw}.axes", 2)
            twists += [rev(vector(a, f"{jw}.axes[{k}]")) for k, a in enumerate(axes)]
        else:
            for k in range(3):
                twists.append(rev([model.const(int(k == c)) for c in range(3)]))
        h = number(joint["pitch"], f"{jw}.pitch") if kind == "H" else None
        axes = ([vector(a, f"{jw}.axes[{k}]") for k, a in enumerate(joint["axes"])] if kind == "U" else None)
        records.append((kind, u, p, h, axes, actuated))
        if not actuated:
            passive += twists[first:]

    for i, leg in enumerate(_list(design["legs"], "design.legs")):
        where = f"design.legs[{i}]"
        leg = _object(leg, where, ("name", "joints"))
        leg_name = _str(leg["name"], f"{where}.name")
        if leg_name in seen:
            raise _Invalid(f"{where}.name", "leg name given twice")
        seen.add(leg_name)
        twists, records, passive = [], [], []
        parts = []                        # ("rows", twists) per joint, ("block", branches' twists) per parallel block
        for j, joint in enumerate(_list(leg["joints"], f"{where}.joints")):
            jw = f"{where}.joints[{j}]"
            if isinstance(joint, dict) and "parallel" in joint:
                joint = _object(joint, jw, ("parallel",))
                branches = []
                for b, br in enumerate(_list(joint["parallel"], f"{jw}.parallel")):
                    bw = f"{jw}.parallel[{b}]"
                    bt = []
                    for q, jj in enumerate(_list(br, bw)):
                        if isinstance(jj, dict) and "parallel" in jj:
                            raise _Invalid(f"{bw}[{q}]", "a parallel block inside a parallel block")
                        one(jj, f"{bw}[{q}]", bt, [], [])
                    if not bt:
                        raise _Invalid(bw, "an empty branch")
                    branches.append(bt)
                if len(branches) < 2:
                    raise _Invalid(f"{jw}.parallel", "a parallel block needs at least two branches")
                parts.append(("block", branches))
                records.append(("parallel", None, None, None, None, False))
                continue
            first = len(twists)
            one(joint, jw, twists, records, passive)
            parts.append(("rows", twists[first:]))
        if any(kind == "block" for kind, _ in parts):
            model.blocks[len(model.legs)] = parts
        model.legs.append((leg_name, twists))
        model.joints.append(records)
        model.passive.append(passive)
    if not model.legs:
        raise _Invalid("design.legs", "a mechanism needs at least one leg")
    check.assumptions.append(
        f"the design data embedded in this certificate (the {FORMAT} design {_quote(name)}) are those of the "
        f"design file {check._source()} as kinecert read it: the checker rebuilt every joint twist from the "
        "embedded data, not from the file; the systems are those of the design's reference configuration")
    return model


def _reciprocal_ranks(check, model, A, B, data, where, a_minor, b_minor, *, row_fail, rank_fail):
    """Every row of B reciprocal to every row of A, and minors of D(A), D(B) of sizes summing to 6 * 2^k:
    then B spans the reciprocal of span A exactly (B lies in it, and has rank >= 6 - rank A = its dim).
    Returns (rank A, rank B) over the field, or None after a failure. ``row_fail(a, b)`` -> (path, text) of
    a row a of B not reciprocal to row b of A; ``rank_fail`` names what the minors do not show."""
    d = model.degree
    check.read.charge(len(A) * len(B) * 36 * d * d, where)
    for a, w in enumerate(B):
        for b, t in enumerate(A):
            if not model.is_zero(model.reciprocal(w, t)):
                check.fail(*row_fail(a, b))
                return None
    ra = _minor_rank(check, model.doubled(A) if A else [], data[a_minor], f"{where}.{a_minor}")
    rb = _minor_rank(check, model.doubled(B) if B else [], data[b_minor], f"{where}.{b_minor}")
    if ra % d or rb % d or ra // d + rb // d != 6:
        check.fail(where, f"the minors (sizes {ra}, {rb}) do not show {rank_fail}")
        return None
    return ra // d, rb // d


def _reciprocal_pair(check, model, A, B, data, where, a_minor, b_minor, what) -> bool:
    """:func:`_reciprocal_ranks` for a block of a series-parallel leg."""
    return _reciprocal_ranks(check, model, A, B, data, where, a_minor, b_minor,
                             row_fail=lambda a, b: (where, f"row {a} is not reciprocal to row {b} of {what}"),
                             rank_fail=f"rank + rank = 6 over {model.field} for {what}") is not None


def _rows(check, model, value, path):
    return [[check_number(check, model, x, f"{path}[{a}][{b}]") for b, x in enumerate(_list(w, f"{path}[{a}]", 6))]
            for a, w in enumerate(_list(value, path))]


def _series_parallel(check, model, i, blocks, path):
    """The twist rows of a series-parallel leg: its joints' twists in order, and for each parallel block the
    block's rows — shown to span the intersection of its branches' twist systems: each branch's wrenches
    span the branch's reciprocal system, and the block's rows span the reciprocal of their sum."""
    parts = model.blocks[i]
    n_blocks = sum(1 for kind, _ in parts if kind == "block")
    blocks = _list(blocks, path, n_blocks)
    out, k = [], 0
    for kind, content in parts:
        if kind == "rows":
            out += content
            continue
        where = f"{path}[{k}]"
        blk = _object(blocks[k], where, ("branches", "twists", "twist_minor", "wrench_minor"))
        brs = _list(blk["branches"], f"{where}.branches", len(content))
        W = []
        for b, (T, bd) in enumerate(zip(content, brs)):
            bw = f"{where}.branches[{b}]"
            bd = _object(bd, bw, ("wrenches", "twist_minor", "wrench_minor"))
            Wb = _rows(check, model, bd["wrenches"], f"{bw}.wrenches")
            if not _reciprocal_pair(check, model, T, Wb, bd, bw, "twist_minor", "wrench_minor",
                                    f"the twists of branch {b}"):
                return None
            W += Wb
        Tb = _rows(check, model, blk["twists"], f"{where}.twists")
        if not _reciprocal_pair(check, model, W, Tb, blk, where, "wrench_minor", "twist_minor",
                                "the branches' wrenches"):
            return None
        out += Tb
        k += 1
    return out


def _minor_rank(check, D, w, path) -> int:
    """Size of a non-zero minor of D given by ``w`` = {rows, cols} (fails if it is zero)."""
    w = _object(w, path, ("rows", "cols"))
    rows = _list(w["rows"], f"{path}.rows")
    size = len(rows)
    m, n = len(D), (len(D[0]) if D else 0)
    if size > min(m, n):
        raise _Invalid(path, f"a minor of size {size} in a {m} x {n} matrix")
    ri = _indices(rows, f"{path}.rows", size, m) if size else []
    ci = _indices(w["cols"], f"{path}.cols", size, n) if size else _list(w["cols"], f"{path}.cols", 0)
    if size and check._det([[D[i][j] for j in ci] for i in ri], path) == 0:
        check.fail(path, f"the {size} x {size} minor on these rows and columns is zero")
    return size


def _full_rank(check, D, data, path, model) -> int | None:
    """rank_Q D exactly (minor + kernel basis); None (after a failure) if not shown."""
    data = _object(data, path, ("rank", "witness", "kernel"))
    if not D:
        if _int(data["rank"], f"{path}.rank", 0, 0) != 0 or data["kernel"] is not None:
            raise _Invalid(path, "the matrix has no rows: rank 0 and kernel null")
        return 0
    m, n = len(D), len(D[0])
    if max(m, n) > check.limits.max_matrix_dim:
        raise LimitExceeded(path, "matrix rows or columns", max(m, n), check.limits.max_matrix_dim)
    r = _int(data["rank"], f"{path}.rank", 0, min(m, n))
    if _minor_rank(check, D, data["witness"], f"{path}.witness") != r:
        raise _Invalid(f"{path}.witness", f"expected a minor of size {r}")
    kernel = _object(data["kernel"], f"{path}.kernel", ("basis", "cols"))
    basis = [check.read.point(v, f"{path}.kernel.basis[{t}]", n)
             for t, v in enumerate(_list(kernel["basis"], f"{path}.kernel.basis", n - r))]
    check.read.charge(len(basis) * m * n, f"{path}.kernel.basis")
    for t, v in enumerate(basis):
        if any(sum(x * y for x, y in zip(row, v)) != 0 for row in D):
            check.fail(f"{path}.kernel.basis[{t}]", "not in the kernel of the doubled matrix")
            return None
    kc = _indices(kernel["cols"], f"{path}.kernel.cols", n - r, n)
    if basis and check._det([[v[j] for j in kc] for v in basis], f"{path}.kernel") == 0:
        check.fail(f"{path}.kernel.cols", "the kernel vectors are not shown independent")
        return None
    if r % model.degree:
        check.fail(f"{path}.rank", f"a doubled rank is a multiple of {model.degree}")
        return None
    check._screw_kernel = basis
    return r


def _type_of(text: str):
    parts = text.split("-")
    if parts == ["0"]:
        return 0, 0
    if len(parts) == 4 and parts[1] == "0" and parts[3] == "∞" and parts[0].isdigit() and parts[2].isdigit():
        return int(parts[0]), int(parts[2])
    if len(parts) == 2 and parts[1] in ("0", "∞") and parts[0].isdigit():
        return (int(parts[0]), 0) if parts[1] == "0" else (0, int(parts[0]))
    return None


def _type_name(c: int, xi: int) -> str:
    parts = ([f"{c}-0"] if c else []) + ([f"{xi}-∞"] if xi else [])
    return "-".join(parts) if parts else "0"


def exact_mechanism_rank(check, model: MechanismModel, data) -> None:
    """Kind rank with an exact (not generic, not ball-mode) mechanism design: rank, mobility, overconstraint, type."""
    claim = check.claim
    kind = claim.get("kind")
    if kind not in ("rank", "mobility", "overconstraint", "type"):
        raise _Invalid("claim.kind", "a mechanism rank certificate claims rank, mobility, overconstraint or type")
    data = _object(data, "data", ("legs", "system"), ("couples", "pitch_form"))
    legs = _list(data["legs"], "data.legs", len(model.legs))
    d = model.degree
    wrenches_all, dims_W, per_leg = [], [], []
    for i, ((leg_name, T), leg) in enumerate(zip(model.legs, legs)):
        where = f"data.legs[{i}]"
        leg = _object(leg, where, ("wrenches", "twist_minor", "wrench_minor"), ("blocks",) if i in model.blocks else ())
        if i in model.blocks:
            T = _series_parallel(check, model, i, leg.get("blocks"), f"{where}.blocks")
            if T is None:
                return
            model.legs[i] = (leg_name, T)
        W = _rows(check, model, leg["wrenches"], f"{where}.wrenches")
        ranks = _reciprocal_ranks(
            check, model, T, W, leg, where, "twist_minor", "wrench_minor",
            row_fail=lambda a, b: (f"{where}.wrenches[{a}]", f"not reciprocal to twist {b} of leg {_quote(leg_name)}"),
            rank_fail=f"rank T + rank W = 6 over {model.field}: the wrenches are not shown to span the leg's "
                      "reciprocal system")
        if ranks is None:
            return
        wrenches_all += W
        per_leg.append(W)
        dims_W.append(ranks[1])
    of = claim.get("of")
    names = [n for n, _ in model.legs]
    if kind in ("rank", "type"):
        if not isinstance(of, str):
            raise _Invalid("claim.of", "expected a path legs.NAME.twists|wrenches or platform.twists|wrenches")
        parts = of.split(".")
        if len(parts) == 3 and parts[0] == "legs" and parts[1] in names and parts[2] in ("twists", "wrenches"):
            i = names.index(parts[1])
            rows = model.legs[i][1] if parts[2] == "twists" else per_leg[i]
            what = f"the {parts[2][:-2] if parts[2] == 'wrenches' else parts[2][:-1]} system of leg {_quote(parts[1])}"
        elif of in ("platform.twists", "platform.wrenches"):
            rows = wrenches_all
            what = ("the platform twist system (reciprocal of W = sum of the legs' wrench systems)"
                    if of == "platform.twists" else "the platform constraint system W = sum of the legs' wrench systems")
        else:
            raise _Invalid("claim.of", f"unknown path {of[:60]!r}")
    else:
        rows = wrenches_all
    check._screw_kernel = []
    R = _full_rank(check, model.doubled(rows) if rows else [], data["system"], "data.system", model)
    if R is None:
        return
    dim = R // d
    if of == "platform.twists":
        S = [model.from_doubled(v) for v in check._screw_kernel] if rows else \
            [[model.const(int(i == j)) for j in range(6)] for i in range(6)]
        S = [s[3:] + s[:3] for s in S]
        dim = 6 - dim
    else:
        S = rows
    dim_W = R // d if kind in ("mobility", "overconstraint") else None
    equals = claim.get("equals")
    base = {"kind": kind, "equals": equals, "over": model.field}
    who = f"the mechanism {_quote(model.name)}"
    if kind == "rank":
        value, text = dim, f"{what} of {who} has dimension {dim} over {model.field}"
        base["of"] = of
    elif kind == "mobility":
        value, text = 6 - dim_W, (f"W = sum of the legs' wrench systems of {who} has dimension {dim_W} over "
                                  f"{model.field}: instantaneous mobility 6 - {dim_W} = {6 - dim_W}")
    elif kind == "overconstraint":
        value = sum(dims_W) - dim_W
        text = (f"the legs' wrench systems of {who} have dimensions {dims_W} and their sum W dimension {dim_W}: "
                f"overconstraint {sum(dims_W)} - {dim_W} = {value}")
    else:
        base["of"] = of
        if "couples" not in data:
            raise _Invalid("data.couples", "a type claim needs the rank certificate of the system with the couples")
        couples = [[model.const(int(i == j + 3)) for i in range(6)] for j in range(3)]
        Rc = _full_rank(check, model.doubled(S + couples), data["couples"], "data.couples", model)
        if Rc is None:
            return
        xi = dim + 3 - Rc // d
        c = dim - xi
        parsed = _type_of(equals) if isinstance(equals, str) else None
        if parsed is None or _type_name(*parsed) != equals:
            raise _Invalid("claim.equals", "expected a canonical type name such as \"2-0-1-∞\", \"1-∞\" or \"0\"")
        spanned = _pitch_form(check, model, S, data.get("pitch_form"))
        if spanned is None:
            return
        counts = f"{what} of {who} has dimension {dim} and contains {xi} independent couple(s)"
        if spanned:
            value = _type_name(c, xi)
            text = f"{counts}, and it is spanned by its zero- and infinite-pitch screws: it is a {value} system"
        else:
            ok = parsed == (c, xi)
            text = f"{counts}: it is no {equals} system"
            check.conclude(base, set() if ok else {"REFUTED"}, text if not ok else counts)
            return
    verdict = "PROVED" if value == equals else "REFUTED"
    check.conclude(base, {verdict}, f"{text}; the claimed {kind} {equals} is {verdict}")


def _radical_number(read, model, text, path, names):
    """A number of Q(sqrt m_1, ...) read from ``text`` (a polynomial in the radicals ``names``, sorted like
    model.radicands) as its coordinates on the basis of square-free radical products."""
    poly = read.polynomial(text, path, names)
    out = model.zero()
    for exps, c in poly.items():
        mask, factor = 0, 1
        for j, e in enumerate(exps):
            mask |= (e & 1) << j
            factor *= model.radicands[j] ** (e // 2)
        out[mask] += c * factor
    return out


def check_number(check, model, text, path):
    """A number of a certificate's data, its radicals named sqrt<m>."""
    return _radical_number(check.read, model, text, path, [f"sqrt{m}" for m in model.radicands])


def _pitch_form(check, model, S, form):
    """True if S is shown spanned by its zero/infinite-pitch screws, False if nothing is given, None on failure."""
    if form is None:
        return False
    form = _object(form, "data.pitch_form", (), ("zero", "positive", "negative"))
    if "zero" in form:
        if form["zero"] is not True or len(form) != 1:
            raise _Invalid("data.pitch_form", "expected {zero: true} or {positive, negative}")
        check.read.charge(len(S) ** 2 * 36 * model.degree ** 2, "data.pitch_form")
        for a, s in enumerate(S):
            for b, t in enumerate(S):
                if not model.is_zero(model.reciprocal(s, t)):
                    check.fail("data.pitch_form.zero", f"rows {a} and {b} are not reciprocal: the pitch form is not zero")
                    return None
        return True
    form = _object(form, "data.pitch_form", ("positive", "negative"))
    for key, want in (("positive", 1), ("negative", -1)):
        coeffs = [check_number(check, model, x, f"data.pitch_form.{key}[{i}]")
                  for i, x in enumerate(_list(form[key], f"data.pitch_form.{key}", len(S)))]
        x = [model.zero() for _ in range(6)]
        for cf, s in zip(coeffs, S):
            x = [model.add(a, model.mul(cf, b)) for a, b in zip(x, s)]
        if model.sign(model.dot(x[:3], x[3:])) != want:
            check.fail(f"data.pitch_form.{key}", f"w . v of this combination is not {key}")
            return None
    return True
