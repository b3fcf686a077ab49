"""Family instances (kind family-instance, issue 16 "the pin"): a design recognised as an instance of a family
whose line holds in every conjugate is PROVED from the family certificate, the exact match of its equations,
region membership and Sturm sign conditions over the τ range, without the per-instance branch, norm and pin;
forgeries are rejected."""

from __future__ import annotations

import copy
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.certificates.check.family_instance import roots_in
from kinecert.verify.linkages import check as linkage_check
from kinecert.verify.linkages import family_instance
from linkage_texts import peaucellier_text  # noqa: E402  (tests/ is on sys.path)

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True, scope="module")
def _family_path_on():
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(family_instance, "ENABLED", True)
        yield


def _no_per_instance_pin(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the per-instance branch / norm / pin ran")
    monkeypatch.setattr(linkage_check, "_branch", refuse)
    monkeypatch.setattr(linkage_check, "prove_on_line", refuse)


def _check(text):
    from kinecert.api import check

    return check(text).claims[0]


@pytest.fixture(scope="module")
def peaucellier_instance():
    claim = _check((ROOT / "examples" / "linkages" / "peaucellier.toml").read_text())
    assert claim.verdict == "PROVED" and claim.certificate["kind"] == "family-instance"
    return claim


def test_example_is_proved_without_the_per_instance_pin(monkeypatch):
    _no_per_instance_pin(monkeypatch)
    claim = _check((ROOT / "examples" / "linkages" / "hart-inversor.toml").read_text())
    assert claim.verdict == "PROVED" and claim.figures["per_instance_pin"] is False
    assert claim.figures["family"] == "hart-inversor"
    assert check_document(seal(claim.certificate)).valid


def test_peaucellier_certificate_is_valid(peaucellier_instance):
    report = check_document(seal(peaucellier_instance.certificate))
    assert report.valid, report.reasons
    assert report.kind == "family-instance" and "Sturm" in report.established
    assert peaucellier_instance.figures["family_values"] == {"L": "3", "r": "3/2", "q": "1"} or \
        {k: str(v) for k, v in peaucellier_instance.figures["family_values"].items()} == {"L": "3", "r": "3/2", "q": "1"}


def _forged(claim, edit):
    doc = copy.deepcopy(claim.certificate)
    edit(doc["data"])
    return check_document(seal(doc))


def test_wrong_parameters_are_rejected(peaucellier_instance):
    report = _forged(peaucellier_instance, lambda d: d.__setitem__("values", ["4", "3/2", "1"]))
    assert not report.valid and any(r.startswith("problem.equations") for r in report.reasons)


def test_a_point_outside_the_region_is_rejected(peaucellier_instance):
    """q = 0 is outside the region (nonzero q): rejected there, whatever else follows."""
    report = _forged(peaucellier_instance, lambda d: d.__setitem__("values", ["3", "3/2", "0"]))
    assert not report.valid and any(r.startswith("data.values") and "region" in r for r in report.reasons)


def test_a_swapped_family_is_rejected(peaucellier_instance):
    hart = family_instance._family_doc("hart-inversor")
    report = _forged(peaucellier_instance, lambda d: d.__setitem__("family", copy.deepcopy(hart)))
    assert not report.valid


def test_a_range_through_a_dead_centre_is_rejected(peaucellier_instance):
    """Past τ = 2 the crank reaches configurations where a radicand or a Jacobian vanishes."""
    report = _forged(peaucellier_instance, lambda d: d.__setitem__("range", [d["range"][0], "50"]))
    assert not report.valid and any(r.startswith("data.range") for r in report.reasons)


def test_the_other_conjugate_is_not_the_assembly(peaucellier_instance):
    report = _forged(peaucellier_instance, lambda d: d["pin"].__setitem__("signs", [-s for s in d["pin"]["signs"]]))
    assert not report.valid and any("strictly inside" in r for r in report.reasons)


SYLVESTER_KEMPE_RATIONAL = """# A rational Sylvester-Kempe inversor (plate ratio z = 3/10 + 2/5 i, |z| = 1/2), for the family path (issue 16).
format = "kinecert.linkage/1"
name = "Sylvester-Kempe, z = 3/10 + 2/5 i"

[joints]
O = { fixed = [0, 0] }
M = { fixed = [4, 0] }
W = { near = [1.489714673, 6.326985870] }
Y = { near = [-13.438128673, -6.983141592] }
X = { near = [-7.835844547, -18.714058545] }

[bars]
"O-W" = "13/2"
"W-Y" = "20"
"Y-X" = "13"
"X-Z" = "20"
"M-P" = "4"

[attached]
Z = { on = "O-W", u = "-1/5", v = "8/5" }
P = { on = "W-Y", u = "3/10", v = "2/5" }
R = { on = "X-Z", u = "3/10", v = "2/5" }

[driver]
crank = "M-P"
range = ["-2", "2"]

[[claims]]
kind = "straight-line"
tracer = "R"
line = ["2/5", "-16/5", "-3003/80"]
expect = "PROVED"
"""


@pytest.mark.slow
def test_a_rational_sylvester_kempe_instance_is_proved_without_the_pin(monkeypatch):
    """Plate ratio z = 3/10 + 2/5 i (|z| = 1/2, every dimension rational): al and be solved from the attached
    plate points, PROVED by the family path."""
    _no_per_instance_pin(monkeypatch)
    claim = _check(SYLVESTER_KEMPE_RATIONAL)
    assert claim.verdict == "PROVED" and claim.figures["family"] == "sylvester-kempe"
    assert check_document(seal(claim.certificate)).valid


def test_qpoly_is_exact():
    from kinecert.certificates.check.family_instance import QPoly, _univariate

    a, b = QPoly({0: 1, 2: 3}, 4), QPoly({1: -2, 3: 5}, 6)   # (1 + 3τ²)/4, (−2τ + 5τ³)/6
    prod = _univariate([a * b])
    assert prod == [0, Fraction(-2, 24), 0, Fraction(5 - 6, 24), 0, Fraction(15, 24)]
    assert _univariate([a + b - a]) == [0, Fraction(-1, 3), 0, Fraction(5, 6)]
    assert not (a - a).c


def test_sturm_decisions():
    F = Fraction
    cubic = [F(6), F(-7), F(0), F(1)]   # (x - 1)(x - 2)(x + 3)
    assert roots_in(cubic, F(0), F(3, 2)) and not roots_in(cubic, F(-2), F(1, 2)) and roots_in(cubic, F(-4), F(0))
    assert not roots_in([F(1), F(0), F(1)], F(-10), F(10)) and roots_in([F(1), F(-2), F(1)], F(0), F(2))
    assert roots_in([], F(0), F(1)) and not roots_in([F(3)], F(0), F(1))


@pytest.mark.slow
@settings(max_examples=4, deadline=None)
@given(st.integers(4, 8), st.integers(2, 6))
def test_random_instances_inside_the_region_are_proved_without_the_pin(r4, d4):
    """Random Peaucellier inversors (q = 1, 1 <= r <= 2, r + 1/2 <= L <= r + 3/2: inside the family's region,
    assembled over θ in [-1/2, 1/2]): PROVED by the family path, the per-instance branch, norm and pin never run,
    and the independent checker accepts the certificate. Left out: L² − r² = 4 q², where the cell folds flat
    (P = C) at θ = 0 — a singular configuration inside the range, UNDECIDED by both paths (the family path's
    Sturm condition on the Jacobian finds it)."""
    from hypothesis import assume

    assume((r4 + d4) ** 2 - r4 ** 2 != 64)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(family_instance, "ENABLED", True)
        _no_per_instance_pin(mp)
        r = Fraction(r4, 4)
        L = r + Fraction(d4, 4)
        claim = _check(peaucellier_text(1, L, r))
    assert claim.verdict == "PROVED" and claim.certificate["kind"] == "family-instance"
    assert claim.figures["per_instance_pin"] is False
    assert check_document(seal(claim.certificate)).valid


def test_the_certificate_conforms_to_the_schema(peaucellier_instance):
    """schema.json's family-instance entry (the subset validator of test_certificates_schema.py)."""
    from test_certificates_schema import SCHEMA, errors

    assert errors(seal(peaucellier_instance.certificate), SCHEMA) == []
    bad = copy.deepcopy(peaucellier_instance.certificate)
    bad["data"]["pin"]["signs"] = [2]
    assert errors(seal(bad), SCHEMA) != []


@pytest.mark.slow
def test_a_singular_instance_is_not_proved(monkeypatch):
    """L = 5/2, r = 3/2, q = 1: the cell folds flat at θ = 0 (L² − r² = 4q²). The family path's Jacobian
    condition has a root there, so it declines; the per-instance proof stops at the singularity: UNDECIDED."""
    monkeypatch.setattr(family_instance, "ENABLED", True)
    claim = _check(peaucellier_text(1, Fraction(5, 2), Fraction(3, 2)))
    assert claim.verdict == "UNDECIDED" and claim.figures.get("exact_method") != "family-instance"
