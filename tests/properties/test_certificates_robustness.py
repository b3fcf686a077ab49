"""The checker on hostile input never crashes, and its interval evaluation encloses exact values.

* Random bytes and random replacements of any subtree of a valid certificate: the checker returns
  a Report (valid, invalid or unreadable) and raises nothing.
* The polynomial enclosures the checker relies on contain the exact rational value of the
  polynomial at every sampled rational point of the box (exactly computed with Fractions), and
  even powers are tight at 0.
"""

from __future__ import annotations

import copy
from fractions import Fraction
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kinecert.certificates import check
from kinecert.certificates.check import primitives
from kinecert.certificates.canonical import canonical_bytes, seal
from kinecert.certificates.check import CheckerError, Report, check_document, parse_certificate

GOLDEN = Path(__file__).resolve().parents[1] / "golden"
FUZZ = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])


from golden_builders import B  # noqa: E402
DOCS = [seal(builder()) for builder in B.VALID.values()]


def check_bytes(data: bytes) -> Report | None:
    try:
        doc = parse_certificate(data)
    except CheckerError:
        return None
    return check_document(doc)


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.text(max_size=12)
    | st.sampled_from(["0", "1/2", "-3/2", "x", "split", "leaf", "natural", "x^2 - 2", "7/5"]),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=6), children, max_size=3),
    max_leaves=12)


def _paths(value, path=()):
    yield path
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _paths(item, path + (key,))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _paths(item, path + (i,))


@FUZZ
@given(st.binary(max_size=300))
def test_random_bytes_never_crash_the_checker(data):
    report = check_bytes(data)
    assert report is None or not report.valid


@FUZZ
@given(st.data())
def test_random_subtree_replacements_never_crash_the_checker(data):
    doc = copy.deepcopy(data.draw(st.sampled_from(DOCS)))
    path = data.draw(st.sampled_from([p for p in _paths(doc) if p]))
    target = doc
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = data.draw(json_values)
    for candidate in (doc, seal(doc)):
        report = check_document(candidate)
        assert isinstance(report, Report)
        assert report.valid == (not report.reasons)
    # and through bytes, as a file would be read
    assert isinstance(check_bytes(canonical_bytes(seal(doc))), Report)


rationals = st.fractions(min_value=-5, max_value=5, max_denominator=50)


@FUZZ
@given(st.lists(st.tuples(st.integers(0, 7), rationals), min_size=1, max_size=6),
       rationals, rationals, st.sampled_from([8, 24, 53, 120]), st.data())
def test_enclosures_contain_exact_values(terms, a, b, prec, data):
    lo, hi = min(a, b), max(a, b)
    poly = {}
    for e, c in terms:
        poly[(e,)] = poly.get((e,), Fraction(0)) + c
    arith = primitives._Arith(prec)
    compiled = arith.compile(poly)
    box_value = arith.enclose(compiled, [arith.span(lo, hi)], {})
    for _ in range(3):
        x = data.draw(st.fractions(min_value=lo, max_value=hi, max_denominator=1000))
        exact = sum(c * x**e for (e,), c in poly.items())
        at_x = arith.enclose(compiled, [arith.num(x)], {})
        for enclosure in (box_value, at_x):
            assert primitives._lower(enclosure) <= exact <= primitives._upper(enclosure)


@FUZZ
@given(rationals, rationals, st.integers(2, 12))
def test_powers_are_enclosed_and_even_powers_tight_at_zero(a, b, e):
    lo, hi = min(a, b), max(a, b)
    arith = primitives._Arith(53)
    p = arith._power(arith.span(lo, hi), e)
    values = [lo**e, hi**e] + ([Fraction(0)] if lo <= 0 <= hi else [])
    true_lo, true_hi = min(values), max(values)
    assert primitives._lower(p) <= true_lo and true_hi <= primitives._upper(p)
    if e % 2 == 0 and lo <= 0 <= hi:
        assert primitives._lower(p) == 0                      # tight, unlike x*x*...*x
    width = primitives._upper(p) - primitives._lower(p)
    assert width <= (true_hi - true_lo) + Fraction(1, 2**40) * max(1, abs(true_lo), abs(true_hi))
