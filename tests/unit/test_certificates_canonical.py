"""Canonical serialisation: canonical bytes, seal, atomic write, rationals and polynomial text."""

from __future__ import annotations

import hashlib
import json
import os
from fractions import Fraction

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from kinecert.certificates import canonical
from kinecert.certificates.canonical import (TooLarge, canonical_bytes, parse_polynomial,
                                             parse_rational, polynomial_text, rational_text,
                                             seal, write_certificate)

FAST = settings(max_examples=60, deadline=None)


# ---------------------------------------------------------------- canonical bytes and seal

def test_canonical_bytes_are_sorted_compact_utf8_without_newline():
    doc = {"b": [1, "2/3"], "a": {"z": None, "y": True}, "é": "Zoppi–Zlatanov"}
    data = canonical_bytes(doc)
    assert data == '{"a":{"y":true,"z":null},"b":[1,"2/3"],"é":"Zoppi–Zlatanov"}'.encode("utf-8")
    assert not data.endswith(b"\n")
    assert data == json.dumps(doc, sort_keys=True, separators=(",", ":"),
                              ensure_ascii=False).encode("utf-8")


@pytest.mark.parametrize("doc, where", [
    ({"data": {"box": [["1", 1.5]]}}, "$.data.box[0][1]"),
    (1.0, "$"),
    ({"a": [{"b": float("nan")}]}, "$.a[0].b"),
])
def test_floats_are_refused_naming_their_path(doc, where):
    with pytest.raises(ValueError, match=__import__("re").escape(where)):
        canonical_bytes(doc)


def test_non_json_values_are_refused():
    with pytest.raises(ValueError, match="Fraction"):
        canonical_bytes({"x": Fraction(1, 2)})
    with pytest.raises(ValueError, match="keys must be strings"):
        canonical_bytes({1: "a"})
    with pytest.raises(ValueError, match="canonical encoding"):
        canonical_bytes({"x": "\ud800"})   # a lone surrogate has no UTF-8 encoding


def test_seal_hashes_the_document_without_its_sha256_field():
    doc = {"format": "kinecert.certificate/1", "data": {"prec": 53}, "sha256": "stale"}
    sealed = seal(doc)
    body = {k: v for k, v in doc.items() if k != "sha256"}
    assert sealed["sha256"] == hashlib.sha256(canonical_bytes(body)).hexdigest()
    assert doc["sha256"] == "stale"            # the input is not modified
    assert seal(sealed) == sealed               # sealing is idempotent
    sealed["data"]["prec"] = 64
    assert doc["data"]["prec"] == 53            # deep copy


def test_write_certificate_is_atomic_canonical_and_deterministic(tmp_path):
    doc = {"format": "kinecert.certificate/1", "claim": None, "n": 3}
    path = tmp_path / "out.json"
    sealed = write_certificate(doc, path)
    first = path.read_bytes()
    assert first == canonical_bytes(sealed)
    assert not first.endswith(b"\n")
    assert json.loads(first) == sealed
    write_certificate(doc, path)                # overwrite: same proof, same bytes
    assert path.read_bytes() == first
    assert sorted(os.listdir(tmp_path)) == ["out.json"]   # no temporary file left behind


def test_write_certificate_leaves_nothing_behind_on_error(tmp_path):
    with pytest.raises(ValueError):
        write_certificate({"x": 0.5}, tmp_path / "bad.json")
    assert os.listdir(tmp_path) == []


# ---------------------------------------------------------------- rationals

def test_rational_text_of_the_supported_types():
    import flint   # the producer's type; canonical itself never imports flint

    assert rational_text(Fraction(-6, 4)) == "-3/2"
    assert rational_text(7) == "7"
    assert rational_text(0) == "0"
    assert rational_text(Fraction(0, 5)) == "0"
    assert rational_text("4/6") == "2/3"
    assert rational_text(flint.fmpq(10, -4)) == "-5/2"
    assert rational_text(flint.fmpz(-12)) == "-12"


class _PQ:
    """Duck type with p/q attributes only (like an fmpq without numerator)."""

    def __init__(self, p, q):
        self.p, self.q = p, q


def test_rational_text_duck_types_p_and_q():
    assert rational_text(_PQ(4, -8)) == "-1/2"


@pytest.mark.parametrize("bad", [0.5, True, None, "1.5", object()])
def test_rational_text_refuses_inexact_values(bad):
    with pytest.raises(ValueError):
        rational_text(bad)


@pytest.mark.parametrize("text, value", [
    ("0", Fraction(0)), ("-0", Fraction(0)), ("12", Fraction(12)), ("-3/6", Fraction(-1, 2)),
    ("007/14", Fraction(1, 2)),
])
def test_parse_rational_accepts_the_grammar(text, value):
    assert parse_rational(text) == value


@pytest.mark.parametrize("text", [
    "", "1.5", "1e3", " 1", "1 ", "+1", "1/0", "1/-2", "--1", "1/2/3", "\u0661", "1_000",
    "0x10", "1/", "/2", "inf", "nan", "1\n",
])
def test_parse_rational_is_strict(text):
    with pytest.raises(ValueError):
        parse_rational(text)


def test_parse_rational_refuses_non_strings():
    with pytest.raises(ValueError):
        parse_rational(3)


def test_long_integers_round_trip_beyond_pythons_str_limit():
    big = Fraction(-(3**20000 + 1), 7**9000)
    text = rational_text(big)
    assert len(text) > 9000
    assert parse_rational(text) == big
    with pytest.raises(TooLarge) as info:
        parse_rational("1" * 10001, max_digits=10000)
    assert info.value.limit == "integer digits" and info.value.value == 10001


@FAST
@given(st.fractions())
@example(Fraction(-10**40, 3))
def test_rational_text_round_trips(q):
    text = rational_text(q)
    assert parse_rational(text) == q
    assert rational_text(text) == text   # canonical: lowest terms, positive denominator


# ---------------------------------------------------------------- polynomials

def test_polynomial_text_example_from_the_format():
    terms = [((0, 0), 2), ((2, 1), 1), ((0, 1), Fraction(-1, 3))]
    assert polynomial_text(terms, ["x", "y"]) == "x^2*y - 1/3*y + 2"


def test_polynomial_text_edge_cases():
    assert polynomial_text([], ["x"]) == "0"
    assert polynomial_text([((1,), 1), ((1,), -1)], ["x"]) == "0"        # cancels
    assert polynomial_text([((0,), -2), ((2,), -1)], ["x"]) == "-x^2 - 2"
    assert polynomial_text([((0,), Fraction(-1, 2))], ["x"]) == "-1/2"
    assert polynomial_text([((1, 1), 3), ((1, 0), 1), ((0, 0), 0)], ["a", "b"]) == "3*a*b + a"
    assert polynomial_text([((0, 3), 1), ((1, 0), 1)], ["a", "b"]) == "a + b^3"  # lexicographic


def test_polynomial_text_refuses_bad_input():
    with pytest.raises(ValueError):
        polynomial_text([((1,), 0.5)], ["x"])
    with pytest.raises(ValueError):
        polynomial_text([((1, 2), 1)], ["x"])
    with pytest.raises(ValueError):
        polynomial_text([((-1,), 1)], ["x"])
    with pytest.raises(ValueError):
        polynomial_text([((1,), 1)], ["2x"])


@pytest.mark.parametrize("text, expected", [
    ("x^2*y - 1/3*y + 2", {(2, 1): Fraction(1), (0, 1): Fraction(-1, 3), (0, 0): Fraction(2)}),
    ("-x", {(1, 0): Fraction(-1)}),
    ("0", {}),
    ("x*x - x^2", {}),
    ("x-y", {(1, 0): Fraction(1), (0, 1): Fraction(-1)}),
    ("2*x*y^3 + 0*x", {(1, 3): Fraction(2)}),
])
def test_parse_polynomial(text, expected):
    assert parse_polynomial(text, ["x", "y"]) == expected


@pytest.mark.parametrize("text", [
    "", "x^1", "x^0", "2*3", "x +", "+ x", "x*", "*x", "z", "x ^2", "x**2", " x", "x ", "--x",
    "2x", "x^-2", "1.5*x", "x + + y", "(x)",
])
def test_parse_polynomial_refuses_text_outside_the_grammar(text):
    with pytest.raises(ValueError):
        parse_polynomial(text, ["x", "y"])


def test_parse_polynomial_limits():
    with pytest.raises(TooLarge, match="polynomial terms"):
        parse_polynomial(" + ".join(["x"] * 11), ["x"], max_terms=10)
    with pytest.raises(TooLarge, match="total degree"):
        parse_polynomial("x^40*y^30", ["x", "y"], max_degree=64)
    with pytest.raises(TooLarge, match="total degree"):
        parse_polynomial("x^" + "9" * 40, ["x"], max_degree=64)
    with pytest.raises(TooLarge, match="integer digits"):
        parse_polynomial("1" * 50 + "*x", ["x"], max_digits=40)
    assert parse_polynomial("x^32*y^32", ["x", "y"], max_degree=64) == {(32, 32): Fraction(1)}


_terms = st.dictionaries(
    st.tuples(st.integers(0, 4), st.integers(0, 4), st.integers(0, 3)),
    st.fractions(max_denominator=10**6).filter(lambda q: q != 0), max_size=8)


@FAST
@given(_terms)
def test_polynomial_text_round_trips_through_the_parser(terms):
    names = ["x", "y_1", "T"]
    text = polynomial_text(terms.items(), names)
    assert parse_polynomial(text, names) == terms
    assert polynomial_text(parse_polynomial(text, names).items(), names) == text


def test_canonical_imports_only_the_standard_library():
    import ast
    import sys

    tree = ast.parse(open(canonical.__file__, encoding="utf-8").read())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            imported.add((node.module or "").split(".")[0])
    assert imported <= set(sys.stdlib_module_names), imported


def test_written_certificates_get_ordinary_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        write_certificate({"a": 1}, tmp_path / "c.json")
    finally:
        os.umask(old)
    assert (tmp_path / "c.json").stat().st_mode & 0o777 == 0o644
