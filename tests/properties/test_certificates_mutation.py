"""Mutation campaign against the independent checker (hypothesis).

For every certificate kind, take a hand-made valid certificate, mutate one thing (a rational by one
ulp or more, a sign, swapped endpoints, an integer, a boolean, a polynomial coefficient, a dropped
term, the claimed count or rank, the verdict) and re-check it:

* without resealing, the checker must reject it and name the sha256 seal;
* resealed, the checker may accept it only if the mathematical statement it then proves is still
  true, which an independent exact oracle decides here (Sturm sequences and closed forms over
  ``fractions.Fraction``; python-flint's exact polynomials and matrices for the identity and rank
  kinds; no interval arithmetic, no code shared with the checker).

Composites: one part is mutated (resealed or not), then the whole is resealed; it may be accepted
only if every part's seal holds and every part's statement is true.
"""

from __future__ import annotations

import copy
import math
import re
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import polynomial_text, rational_text, seal
from kinecert.certificates.check import check_document

GOLDEN = Path(__file__).resolve().parents[1] / "golden"
RAT = re.compile(r"-?[0-9]+(/[0-9]+)?")


from golden_builders import B  # noqa: E402
F = Fraction


# ---------------------------------------------------------------- exact univariate oracle

def _trim(p: list) -> list:
    p = list(p)
    while p and p[-1] == 0:
        p.pop()
    return p


def _value(p: list, x: Fraction) -> Fraction:
    acc = F(0)
    for c in reversed(p):
        acc = acc * x + c
    return acc


def _rem(a: list, b: list) -> list:
    a = _trim(a)
    while len(a) >= len(b):
        factor = a[-1] / b[-1]
        shift = len(a) - len(b)
        for i, c in enumerate(b):
            a[i + shift] -= factor * c
        a = _trim(a)
    return a


def _quo(a: list, b: list) -> list:
    a, q = _trim(a), [F(0)] * max(1, len(a) - len(b) + 1)
    while len(a) >= len(b):
        factor = a[-1] / b[-1]
        shift = len(a) - len(b)
        q[shift] = factor
        for i, c in enumerate(b):
            a[i + shift] -= factor * c
        a = _trim(a)
    return _trim(q)


def _derivative(p: list) -> list:
    return _trim([i * c for i, c in enumerate(p)][1:])


def _gcd(a: list, b: list) -> list:
    while b:
        a, b = b, _rem(a, b)
    return [c / a[-1] for c in a]


def distinct_roots_in(p: list, a: Fraction, b: Fraction) -> float:
    """Number of distinct real roots of p (coefficients by degree) in [a, b]; inf if p == 0."""
    p = _trim(p)
    if not p:
        return math.inf
    if len(p) == 1:
        return 0
    p = _quo(p, _gcd(p, _derivative(p)))         # square-free part
    found = 0
    for end in ([a] if a == b else [a, b]):
        if _value(p, end) == 0:
            p = _quo(p, [-end, F(1)])
            found += 1
    if a == b or len(p) == 1:
        return found
    chain = [p, _derivative(p)]
    while len(chain[-1]) > 1:
        chain.append([-c for c in _rem(chain[-2], chain[-1])])

    def changes(x):
        signs = [v for v in (_value(q, x) for q in chain) if v != 0]
        return sum((s < 0) != (t < 0) for s, t in zip(signs, signs[1:]))

    return found + changes(a) - changes(b)


def univariate(terms: dict) -> list:
    degree = max((e[0] for e in terms), default=0)
    p = [F(0)] * (degree + 1)
    for (e,), c in terms.items():
        p[e] += c
    return p


def _box(doc, key="box"):
    return [(F(lo), F(hi)) for lo, hi in doc["data"][key]]


def oracle_krawczyk(doc, polys) -> bool:
    (lo, hi), = _box(doc)
    return distinct_roots_in(univariate(polys[0]), lo, hi) == 1


def oracle_exclusion(doc, polys) -> bool:
    (lo, hi), = _box(doc)
    return distinct_roots_in(univariate(polys[0]), lo, hi) == 0


def oracle_paving(doc, polys) -> bool:
    (lo, hi), = _box(doc, "domain")
    return distinct_roots_in(univariate(polys[0]), lo, hi) == doc["claim"]["count"]


def oracle_range_bound(doc, polys) -> bool:
    p = univariate(polys[0])
    assert len(p) <= 3
    (a, b), = _box(doc)
    candidates = [a, b]
    if len(_trim(p)) == 3:
        vertex = -p[1] / (2 * p[2])
        if a <= vertex <= b:
            candidates.append(vertex)
    values = [_value(p, x) for x in candidates]
    extreme = max(values) if doc["data"]["sense"] == "max" else min(values)
    lo, hi = (F(v) for v in doc["data"]["bound"])
    return lo <= extreme <= hi


def _root_side(u0, u1, lo, hi):
    """Which root of x^2 = u lies in [lo, hi] for every u in [u0, u1]: '+', '-', '0' or None."""
    if u0 < 0:
        return None
    plus = None if hi < 0 else (max(lo, F(0)) ** 2, hi**2)
    minus = None if lo > 0 else (max(-hi, F(0)) ** 2, lo**2)

    def covers(iv):
        return iv is not None and iv[0] <= u0 and u1 <= iv[1]

    def meets_positive(iv):
        if iv is None:
            return False
        a, b = max(iv[0], u0), min(iv[1], u1)
        return a <= b and b > 0

    if u1 == 0:
        return "0" if lo <= 0 <= hi else None
    if covers(plus) and not meets_positive(minus):
        return "+"
    if covers(minus) and not meets_positive(plus):
        return "-"
    return None


def oracle_branch(doc, polys) -> bool:
    """F = a x^2 + b t + e: roots x = +-sqrt(u), u = -(b t + e)/a, linear in t."""
    terms = polys[0]
    assert set(terms) <= {(2, 0), (0, 1), (0, 0)}
    a, b, e = (terms.get(k, F(0)) for k in ((2, 0), (0, 1), (0, 0)))
    if a == 0:
        return False
    data = doc["data"]
    t0, t1 = (F(v) for v in data["range"])
    pieces = [((F(p["t"][0]), F(p["t"][1])), [(F(lo), F(hi)) for lo, hi in p["box"]])
              for p in data["pieces"]]
    if not (t0 < t1 and pieces and pieces[0][0][0] == t0 and pieces[-1][0][1] == t1):
        return False
    sides = []
    for k, ((ta, tb), box) in enumerate(pieces):
        if not ta < tb or (k and pieces[k - 1][0][1] != ta):
            return False
        u = sorted([-(b * ta + e) / a, -(b * tb + e) / a])
        side = _root_side(u[0], u[1], *box[0])
        if side is None:
            return False
        sides.append(side)
    return all(s == t or "0" in (s, t) for s, t in zip(sides, sides[1:]))


# kind -> (builder, polynomial terms tracked by the test, names, where the text lives, oracle)
CASES = {
    "krawczyk": (B.krawczyk_sqrt2, {(2,): F(1), (0,): F(-2)}, ["x"], "equations", oracle_krawczyk),
    "exclusion": (B.exclusion_sqrt2, {(2,): F(1), (0,): F(-2)}, ["x"], "equations", oracle_exclusion),
    "paving": (B.paving_sqrt2, {(2,): F(1), (0,): F(-2)}, ["x"], "equations", oracle_paving),
    "branch": (B.branch_sqrt_t, {(2, 0): F(1), (0, 1): F(-1)}, ["x", "t"], "equations", oracle_branch),
    "range-bound-max": (B.range_bound_max, {(1,): F(1), (2,): F(-1)}, ["x"], "polynomial",
                        oracle_range_bound),
    "range-bound-min": (B.range_bound_min, {(1,): F(1), (2,): F(-1)}, ["x"], "polynomial",
                        oracle_range_bound),
}


# ---------------------------------------------------------------- mutations

def numeric_sites(doc) -> list:
    out = []

    def walk(value, path):
        if isinstance(value, str):
            if RAT.fullmatch(value):
                out.append(("rational", path))
        elif isinstance(value, bool):
            out.append(("bool", path))
        elif isinstance(value, int):
            out.append(("int", path))
        elif isinstance(value, list):
            if len(value) == 2 and all(isinstance(v, str) and RAT.fullmatch(v) for v in value):
                out.append(("swap", path))
            for i, item in enumerate(value):
                walk(item, path + [i])
        elif isinstance(value, dict):
            for key, item in value.items():
                walk(item, path + [key])

    walk(doc["data"], ["data"])
    for key in ("count", "claimed_rank"):
        if key in doc["claim"]:
            out.append(("int", ["claim", key]))
    return out


def _get(doc, path):
    for key in path:
        doc = doc[key]
    return doc


def _put(doc, path, value):
    _get(doc, path[:-1])[path[-1]] = value


_small = st.fractions(min_value=-3, max_value=3, max_denominator=64).filter(lambda q: q != 0)


@st.composite
def new_rational(draw, value: Fraction) -> Fraction:
    op = draw(st.sampled_from(["ulp", "ulp", "step", "neg", "zero", "scale", "random"]))
    if op == "ulp":   # a relative step of 2^-k, down to one double-precision ulp and below
        k = draw(st.sampled_from([1, 4, 10, 20, 40, 52, 53, 60]))
        return value + draw(st.sampled_from([-1, 1])) * max(abs(value), F(1)) * F(1, 2**k)
    if op == "step":
        return value + draw(_small)
    if op == "neg":
        return -value
    if op == "zero":
        return F(0)
    if op == "scale":
        return value * draw(st.sampled_from([F(2), F(1, 2), F(-1), F(3, 2)]))
    return draw(st.fractions(min_value=-4, max_value=4, max_denominator=1000))


@st.composite
def mutated(draw, kind: str):
    builder, terms, names, where, _ = CASES[kind]
    doc, polys = builder(), [dict(terms)]
    kinds_of_change = ["site"] * 4 + ["coefficient", "drop"]
    change = draw(st.sampled_from(kinds_of_change))
    if change == "site":
        sort, path = draw(st.sampled_from(numeric_sites(doc)))
        old = _get(doc, path)
        if sort == "rational":
            _put(doc, path, rational_text(draw(new_rational(F(old)))))
        elif sort == "swap":
            _put(doc, path, [old[1], old[0]])
        elif sort == "bool":
            _put(doc, path, not old)
        else:
            new = draw(st.one_of(st.integers(-2, 2).map(lambda d: old + d), st.integers(-1, 120)))
            _put(doc, path, new)
        note = f"{sort} at {path}: {old!r} -> {_get(doc, path)!r}"
    else:
        exps = draw(st.sampled_from(sorted(polys[0])))
        old = polys[0][exps]
        if change == "drop":
            del polys[0][exps]
        else:
            polys[0][exps] = draw(new_rational(old))
        polys[0] = {e: c for e, c in polys[0].items() if c != 0}
        text = polynomial_text(polys[0].items(), names)
        if where == "equations":
            doc["problem"]["equations"][0] = text
        else:
            doc["data"]["polynomial"] = text
        note = f"{change} of the {exps} term: -> {text!r}"
    return doc, polys, note


CAMPAIGN = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("kind", sorted(CASES))
@CAMPAIGN
@given(data=st.data())
def test_mutations_are_rejected_unless_the_claim_still_holds(kind, data):
    builder, _, _, _, oracle = CASES[kind]
    original = seal(builder())
    doc, polys, note = data.draw(mutated(kind), label="mutation")
    doc["sha256"] = original["sha256"]
    assume({k: v for k, v in doc.items()} != original)
    stale = check_document(doc)
    assert not stale.valid
    assert stale.unreadable or any(r.startswith("sha256") for r in stale.reasons), stale.reasons
    report = check_document(seal(doc))
    if report.valid:
        assert oracle(doc, polys), f"accepted a false certificate after {note}"


@pytest.mark.parametrize("kind", sorted(CASES))
def test_the_unmutated_certificates_are_valid_and_true(kind):
    builder, terms, _, _, oracle = CASES[kind]
    doc = builder()
    assert check_document(seal(doc)).valid
    assert oracle(doc, [terms])


@pytest.mark.parametrize("kind, change", [
    ("krawczyk", lambda d, p: _put(d, ["data", "box", 0, 0], "1415/1000")),     # cuts the root off
    ("krawczyk", lambda d, p: _put(d, ["data", "box", 0], ["-3/2", "3/2"])),    # two roots
    ("exclusion", lambda d, p: _put(d, ["data", "box", 0, 1], "3/2")),           # now holds a root
    ("paving", lambda d, p: _put(d, ["claim", "count"], 1)),
    ("paving", lambda d, p: _put(d, ["data", "domain", 0, 1], "3")),             # tree no longer covers
    ("branch", lambda d, p: _put(d, ["data", "range", 1], "3")),
    ("range-bound-max", lambda d, p: _put(d, ["data", "bound", 1], "1/4")),     # upper bound too tight
])
def test_specific_false_mutations_are_rejected(kind, change):
    builder, terms, _, _, oracle = CASES[kind]
    doc = builder()
    change(doc, terms)
    assert not check_document(seal(doc)).valid


def test_oracle_sanity():
    assert distinct_roots_in([F(-2), F(0), F(1)], F(-2), F(2)) == 2
    assert distinct_roots_in([F(-2), F(0), F(1)], F(0), F(1)) == 0
    assert distinct_roots_in([F(1), F(-2), F(1)], F(0), F(2)) == 1     # (x-1)^2
    assert distinct_roots_in([F(-1), F(1)], F(1), F(1)) == 1
    assert distinct_roots_in([F(0), F(-1), F(1)], F(0), F(1)) == 2     # roots at both ends
    assert distinct_roots_in([], F(0), F(1)) == math.inf
    assert _root_side(F(1), F(2), F(9, 10), F(3, 2)) == "+"
    assert _root_side(F(1), F(2), F(-3, 2), F(3, 2)) is None


# ---------------------------------------------------------------- identity, rank, separation, merge, composite

from flint import fmpq, fmpq_mat, fmpq_mpoly_ctx  # noqa: E402

from kinecert.certificates.canonical import parse_polynomial, seal_digest  # noqa: E402
from kinecert.verify.solve.identity import expand  # noqa: E402
from kinecert.verify.arith.polynomial import parse_polynomial as flint_polynomial  # noqa: E402

KEYWORDS = {"+", "-", "*", "^", "split", "out", "maybe", "all"}


def _names(doc) -> list:
    return list(doc["problem"]["variables"]) + list(doc["problem"]["parameters"])


def _ctx(doc):
    return fmpq_mpoly_ctx.get(tuple(_names(doc)), "lex")


def _q(text) -> fmpq:
    f = F(text)
    return fmpq(f.numerator, f.denominator)


def oracle_identity(doc) -> bool:
    ctx, data = _ctx(doc), doc["data"]
    if "zero" in data:
        return all(expand(e, ctx).is_zero() for e in data["zero"])
    if "target" in data:
        relations = data.get("relations", doc["problem"]["equations"])
        total = ctx.constant(0)
        for h, g in zip(data["multipliers"], relations, strict=True):
            total += expand(h, ctx) * expand(g, ctx)
        return (expand(data["target"], ctx) - total).is_zero()
    if "nonzero" in data:
        p, point = expand(data["nonzero"], ctx), [_q(v) for v in data["point"]]
        value = fmpq(0)
        for exps, c in p.terms():
            term = fmpq(c)
            for v, e in zip(point, exps):
                term *= v ** int(e)
            value += term
        return value != 0
    return (expand(data["polynomial"], ctx) - expand(data["equals"], ctx)).is_zero()


def oracle_rank(doc) -> bool:
    rows = [[_q(v) for v in row] for row in doc["data"]["matrix"]]
    rank = fmpq_mat(rows).rank()
    claimed = doc["claim"].get("claimed_rank")
    return rank == doc["data"]["rank"] and (claimed is None or (claimed == rank) == (doc["verdict"] == "PROVED"))


def _coefficients(doc, allowed) -> dict:
    p = flint_polynomial(doc["problem"]["equations"][0], _ctx(doc))
    coefficients = {tuple(int(e) for e in m): F(int(c.p), int(c.q)) for m, c in p.terms()}
    assert set(coefficients) <= set(allowed), coefficients
    return coefficients


def oracle_separation(doc) -> bool:
    """g = alpha e + beta x^2 over (x, y) in D, e in [e0, e1]: for beta < 0 and t = alpha e / -beta > 0
    the set is {|x| >= sqrt t} (two pieces); otherwise a slab {x^2 <= ...} or all of D or empty."""
    c = _coefficients(doc, [(2, 0, 0), (0, 0, 1)])
    alpha, beta = c.get((0, 0, 1), F(0)), c.get((2, 0, 0), F(0))
    (e0, e1), = [(F(a), F(b)) for a, b in doc["data"]["parameters"]]
    domain = [(F(a), F(b)) for a, b in doc["data"]["domain"]]
    seeds = [[F(v) for v in s] for s in doc["data"]["seeds"]]
    for s in seeds:
        if not all(lo <= v <= hi for v, (lo, hi) in zip(s, domain)):
            return False
        if any(alpha * e + beta * s[0] ** 2 > 0 for e in (e0, e1)):   # linear in e: both ends suffice
            return False
    return beta < 0 and alpha * e0 > 0 and alpha * e1 > 0 and seeds[0][0] * seeds[1][0] < 0


def _max_square(coef, lo, hi) -> F:
    if coef >= 0:
        return coef * max(lo * lo, hi * hi)
    return coef * (0 if lo <= 0 <= hi else min(lo * lo, hi * hi))


def oracle_merge(doc) -> bool:
    """g = alpha x^2 + beta y^2 + gamma r: every chain box lies in S exactly (separable maximum),
    consecutive boxes meet, the seeds are in the end boxes: the chain genuinely joins them in S."""
    c = _coefficients(doc, [(2, 0, 0), (0, 2, 0), (0, 0, 1)])
    alpha, beta, gamma = (c.get(k, F(0)) for k in [(2, 0, 0), (0, 2, 0), (0, 0, 1)])
    (r0, r1), = [(F(a), F(b)) for a, b in doc["data"]["parameters"]]
    domain = [(F(a), F(b)) for a, b in doc["data"]["domain"]]
    chain = [[(F(a), F(b)) for a, b in box] for box in doc["data"]["chain"]]
    for k, ((xa, xb), (ya, yb)) in enumerate(chain):
        if _max_square(alpha, xa, xb) + _max_square(beta, ya, yb) + max(gamma * r0, gamma * r1) > 0:
            return False
        if not all(lo <= a and b <= hi for (a, b), (lo, hi) in zip(chain[k], domain)):
            return False
        if k and any(a > d or c_ > b for (a, b), (c_, d) in zip(chain[k - 1], chain[k])):
            return False
    seeds = [[F(v) for v in s] for s in doc["data"]["seeds"]]
    return all(all(lo <= v <= hi for v, (lo, hi) in zip(s, box)) for s, box in zip(seeds, (chain[0], chain[-1])))


def _univariate(doc) -> list:
    return univariate(_coefficients(doc, [(k,) for k in range(65)]))


def oracle_part(part) -> bool:
    if part.get("sha256") != seal_digest(part):
        return False
    kind = part["kind"]
    if kind == "rank":
        return oracle_rank(part)
    (lo, hi), = [(F(a), F(b)) for a, b in part["data"]["box"]]
    roots = distinct_roots_in(_univariate(part), lo, hi)
    return roots == (1 if kind == "krawczyk" else 0)


def oracle_composite(doc) -> bool:
    return all(oracle_part(p) for p in doc["data"]["parts"])


def text_sites(doc) -> list:
    """Paths of polynomial texts in data (and problem.equations); pure rationals are numeric sites."""
    out = []

    def walk(value, path):
        if isinstance(value, str):
            if value not in KEYWORDS and not RAT.fullmatch(value):
                out.append(path)
        elif isinstance(value, list):
            for i, item in enumerate(value):
                walk(item, path + [i])
        elif isinstance(value, dict):
            for key, item in value.items():
                walk(item, path + [key])

    walk(doc["data"], ["data"])
    walk(doc["problem"]["equations"], ["problem", "equations"])
    return out


@st.composite
def mutated_document(draw, doc):
    """One change to ``doc`` (a copy): a numeric site, a polynomial text's coefficient, the verdict."""
    doc = copy.deepcopy(doc)
    texts, sites = text_sites(doc), numeric_sites(doc)
    change = draw(st.sampled_from(["site"] * (4 if sites else 0) + ["text"] * (2 if texts else 0) + ["verdict"]))
    if change == "verdict":
        doc["verdict"] = "REFUTED" if doc["verdict"] == "PROVED" else "PROVED"
        return doc, "verdict flipped"
    if change == "text":
        path = draw(st.sampled_from(texts))
        names = _names(doc)
        terms = parse_polynomial(_get(doc, path), names)
        exps = draw(st.sampled_from(sorted(terms) or [(0,) * len(names)]))
        if draw(st.booleans()) and terms:
            del terms[exps]
        else:
            terms[exps] = draw(new_rational(terms.get(exps, F(1))))
        _put(doc, path, polynomial_text(terms.items(), names))
        return doc, f"text at {path} -> {_get(doc, path)!r}"
    sort, path = draw(st.sampled_from(sites))
    old = _get(doc, path)
    if sort == "rational":
        _put(doc, path, rational_text(draw(new_rational(F(old)))))
    elif sort == "swap":
        _put(doc, path, [old[1], old[0]])
    elif sort == "bool":
        _put(doc, path, not old)
    else:
        _put(doc, path, draw(st.one_of(st.integers(-2, 2).map(lambda d: old + d), st.integers(-1, 120))))
    return doc, f"{sort} at {path}: {old!r} -> {_get(doc, path)!r}"


@st.composite
def mutated_composite(draw, doc):
    doc = copy.deepcopy(doc)
    k = draw(st.integers(0, len(doc["data"]["parts"]) - 1))
    part, note = draw(mutated_document(doc["data"]["parts"][k]))
    doc["data"]["parts"][k] = seal(part) if draw(st.booleans()) else part
    return doc, f"part {k}: {note}"



EXACT_CASES = {
    "identity-square": (B.identity_square, oracle_identity),
    "identity-zero": (B.identity_zero, oracle_identity),
    "identity-membership": (B.identity_membership, oracle_identity),
    "identity-relations": (B.identity_relations, oracle_identity),
    "identity-nonzero": (B.identity_nonzero, oracle_identity),
    "rank": (B.rank_planar, oracle_rank),
    "rank-refuted": (B.rank_refuted, oracle_rank),
    "separation": (B.separation_stripe, oracle_separation),
    "merge": (B.merge_disk, oracle_merge),
    "composite": (B.composite_all, oracle_composite),
}


@pytest.mark.parametrize("kind", sorted(EXACT_CASES))
@CAMPAIGN
@given(data=st.data())
def test_new_kind_mutations_are_rejected_unless_the_claim_still_holds(kind, data):
    builder, oracle = EXACT_CASES[kind]
    original = seal(builder())
    strategy = mutated_composite if kind == "composite" else mutated_document
    doc, note = data.draw(strategy(builder()), label="mutation")
    doc = dict(doc, sha256=original["sha256"])
    assume(doc != original)
    stale = check_document(doc)
    assert not stale.valid
    assert stale.unreadable or any(r.startswith("sha256") for r in stale.reasons), stale.reasons
    report = check_document(seal(doc))
    if report.valid:
        assert oracle(doc), f"accepted a false certificate after {note}"


@pytest.mark.parametrize("kind", sorted(EXACT_CASES))
def test_the_unmutated_new_kind_certificates_are_valid_and_true(kind):
    builder, oracle = EXACT_CASES[kind]
    doc = seal(builder())
    assert check_document(doc).valid
    assert oracle(doc)


@pytest.mark.parametrize("kind, change", [
    ("identity-square", lambda d: _put(d, ["data", "polynomial", 2], 3)),              # (x + y)^3
    ("identity-membership", lambda d: _put(d, ["data", "target"], "2*y^2 + 1")),
    ("rank", lambda d: _put(d, ["data", "matrix", 2, 3], "1")),                          # now rank 3
    ("separation", lambda d: _put(d, ["data", "parameters", 0, 0], "0")),                # e = 0 closes the gap
    ("separation", lambda d: _put(d, ["data", "seeds", 1, 0], "-1")),                   # same side
    ("merge", lambda d: _put(d, ["data", "parameters", 0, 0], "2")),                    # r = 2: box corners leave S
    ("composite", lambda d: d["data"]["parts"][1]["data"].update(box=[["1", "2"]])),   # part seal broken
])
def test_specific_false_new_kind_mutations_are_rejected(kind, change):
    builder, oracle = EXACT_CASES[kind]
    doc = seal(builder())
    change(doc)
    assert not oracle(doc)
    assert not check_document(seal(doc)).valid
