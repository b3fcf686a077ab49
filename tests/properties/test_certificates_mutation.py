"""Mutation campaign against the independent checker (hypothesis).

For every certificate kind, take a hand-made valid certificate, mutate one thing (a rational by one
ulp or more, a sign, swapped endpoints, an integer, a boolean, a polynomial coefficient, a dropped
term, the claimed count) and re-check it:

* without resealing, the checker must reject it and name the sha256 seal;
* resealed, the checker may accept it only if the mathematical statement it then proves is still
  true, which an independent exact oracle decides here (Sturm sequences and closed forms over
  ``fractions.Fraction``; no interval arithmetic, no code shared with the checker).
"""

from __future__ import annotations

import importlib.util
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


def _builders():
    spec = importlib.util.spec_from_file_location("kinecert_golden_builders", GOLDEN / "make_golden.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


B = _builders()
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
    if "count" in doc["claim"]:
        out.append(("int", ["claim", "count"]))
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
