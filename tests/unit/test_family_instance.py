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


def test_sturm_decisions():
    F = Fraction
    cubic = [F(6), F(-7), F(0), F(1)]   # (x - 1)(x - 2)(x + 3)
    assert roots_in(cubic, F(0), F(3, 2)) and not roots_in(cubic, F(-2), F(1, 2)) and roots_in(cubic, F(-4), F(0))
    assert not roots_in([F(1), F(0), F(1)], F(-10), F(10)) and roots_in([F(1), F(-2), F(1)], F(0), F(2))
    assert roots_in([], F(0), F(1)) and not roots_in([F(3)], F(0), F(1))


def _peaucellier(L: Fraction, r: Fraction) -> str:
    """A Peaucellier design (O = (0, 0), crank pivot Q = (1, 0), radius 1) with near positions at θ = -1/2."""
    import math

    theta = -0.5
    C = (1 + math.cos(theta), math.sin(theta))
    d = math.hypot(*C)
    along = (float(L) ** 2 - float(r) ** 2 + d * d) / (2 * d)
    h = math.sqrt(float(L) ** 2 - along * along)
    A = ((along * C[0] - h * C[1]) / d, (along * C[1] + h * C[0]) / d)
    B = ((along * C[0] + h * C[1]) / d, (along * C[1] - h * C[0]) / d)
    P = (A[0] + B[0] - C[0], A[1] + B[1] - C[1])
    near = lambda p: f"[{p[0]:.9f}, {p[1]:.9f}]"   # noqa: E731
    c = (r * r - L * L) / 2
    return f"""format = "kinecert.linkage/1"
name = "Peaucellier L={L} r={r}"
[joints]
O = {{ fixed = [0, 0] }}
Q = {{ fixed = [1, 0] }}
C = {{ near = {near(C)} }}
A = {{ near = {near(A)} }}
B = {{ near = {near(B)} }}
P = {{ near = {near(P)} }}
[bars]
"Q-C" = "1"
"O-A" = "{L}"
"O-B" = "{L}"
"A-C" = "{r}"
"B-C" = "{r}"
"A-P" = "{r}"
"B-P" = "{r}"
[driver]
crank = "Q-C"
range = ["-1/2", "1/2"]
[[claims]]
kind = "straight-line"
tracer = "P"
line = [1, 0, "{c}"]
expect = "PROVED"
"""


@pytest.mark.slow
@settings(max_examples=4, deadline=None)
@given(st.integers(4, 8), st.integers(2, 6))
def test_random_instances_inside_the_region_are_proved_without_the_pin(r4, d4):
    """Random Peaucellier inversors (q = 1, 1 <= r <= 2, r + 1/2 <= L <= r + 3/2: inside the family's region,
    assembled over θ in [-1/2, 1/2]): PROVED by the family path, the per-instance branch, norm and pin never run,
    and the independent checker accepts the certificate."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(family_instance, "ENABLED", True)
        _no_per_instance_pin(mp)
        r = Fraction(r4, 4)
        L = r + Fraction(d4, 4)
        claim = _check(_peaucellier(L, r))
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
