"""verify/linkages/line_inference.py and the no-line paths of verify/linkages/check.py (issue 8): the line of an
exact claim given without one is inferred from certified tracer positions and only PROVED exactly; a
missed or wrong guess of the line is never evidence against straightness (REFUTED only by three
certified non-collinear positions); a tolerance claim without a line is never REFUTED."""

from __future__ import annotations

import math
import tomllib
from fractions import Fraction
from pathlib import Path

import pytest
from flint import arb, fmpq

from kinecert.verify.linkages import check as check_linkage
from kinecert.verify.linkages.check import decide_linkage_claim
from kinecert.verify.designfile import Design
from kinecert.verify.linkages.line_inference import recognise, simplest_rational
from kinecert.verify.linkages.model import parse_linkage
from kinecert.verify.arith.precision import workprec
from kinecert.verify.verdicts import Options, Verdict

LINKAGES = Path(__file__).resolve().parents[2] / "examples" / "linkages"


def _doc(name):
    return tomllib.loads((LINKAGES / f"{name}.toml").read_text())


def _decide(doc):
    name, linkage, claims = parse_linkage(doc, "t.toml")
    design = Design("t.toml", doc["format"], name, linkage, claims, "0" * 64)
    return [decide_linkage_claim(design, c, Options(seconds=30)) for c in claims]


def _without_line(doc):
    for claim in doc["claims"]:
        claim.pop("line", None)
    return doc


def _normalised(line):
    a, b, c = (Fraction(str(v)) for v in line)
    pivot = a if abs(a) >= abs(b) else b
    return {"a": str(a / pivot), "b": str(b / pivot), "c": str(c / pivot), "inferred": True}


def _is_noncollinear_refutation(result):
    data = result.certificate["data"]
    return result.verdict is Verdict.REFUTED and data["line"] is None and len(data["witnesses"]) == 3


# rational recognition --------------------------------------------------------------------------------
def _brute_simplest(lo: Fraction, hi: Fraction) -> Fraction:
    q = 1
    while True:
        p = math.ceil(lo * q)
        if Fraction(p, q) <= hi:
            return Fraction(min(range(p, math.floor(hi * q) + 1), key=abs), q)
        q += 1


@pytest.mark.parametrize("lo, hi", [("1/3", "1/3"), ("-7/3", "-7/3"), ("-1/5", "1/7"), ("2", "5/2"),
                                    ("31/10", "32/10"), ("-32/10", "-31/10"), ("1/1000", "1/999"),
                                    ("355/113", "22/7"), ("8/13", "13/21")])
def test_simplest_rational_is_the_one_of_smallest_denominator(lo, hi):
    got = simplest_rational(fmpq(Fraction(lo).numerator, Fraction(lo).denominator),
                            fmpq(Fraction(hi).numerator, Fraction(hi).denominator))
    assert Fraction(int(got.p), int(got.q)) == _brute_simplest(Fraction(lo), Fraction(hi))


def test_simplest_rational_of_an_empty_interval_raises():
    with pytest.raises(ValueError):
        simplest_rational(fmpq(1), fmpq(0))


def test_recognition_is_unambiguous_for_its_bound():
    with workprec(256):
        near = arb(fmpq(675060001, 200000000)) + arb(0, fmpq(1, 10 ** 70))   # a ball of radius 1e-70
        assert recognise(near, 10 ** 30) == (fmpq(675060001, 200000000), None)
        # the same ball with a bound below the denominator: nothing (never a nearby small fraction)
        q, why = recognise(near, 10 ** 8)
        assert q is None and "denominator" in why
        # a ball as wide as 1/Q² could hold two rationals of denominator <= Q: refused
        wide = arb(fmpq(1, 3)) + arb(0, fmpq(1, 10 ** 8))
        q, why = recognise(wide, 10 ** 4)
        assert q is None and "narrower" in why
        assert recognise(arb(fmpq(1, 3)) + arb(0, fmpq(1, 10 ** 9)), 10 ** 4) == (fmpq(1, 3), None)
        # an irrational value: no rational of denominator <= 10^30 within 1e-70
        q, _ = recognise(arb(2).sqrt(), 10 ** 30)
        assert q is None


# the reproducer of issue 8 and the catalog --------------------------------------------------------------
def test_peaucellier_with_long_arms_and_no_line_is_proved_on_its_exact_line():
    doc = _without_line(_doc("peaucellier"))
    doc["bars"]["O-A"] = doc["bars"]["O-B"] = "3.0001"
    (r,) = _decide(doc)
    assert r.verdict is Verdict.PROVED, r.reason
    # x = (OA² − AC²) / (2 OQ) = (3.0001² − 1.5²) / 2
    assert r.figures["line"] == {"a": "1", "b": "0", "c": "-675060001/200000000", "inferred": True}
    assert r.figures["exact_method"] == "tower-norm" and r.certificate["kind"] == "tower-norm"
    assert r.figures["line_inference"]["found"] and r.figures["line_inference"]["denominator_bound"] == "10^30"


@pytest.mark.parametrize("name", ["peaucellier", "hart-inversor", "hart-a-frame", "dijksman"])
def test_catalog_designs_without_a_line_are_proved_on_the_exact_line(name):
    doc = _doc(name)
    expected = _normalised(doc["claims"][0]["line"])
    (r,) = _decide(_without_line(doc))
    assert r.verdict is Verdict.PROVED, r.reason
    assert r.figures["line"] == expected
    assert r.certificate["kind"] == "tower-norm"


def test_a_perturbed_design_without_a_line_is_refuted_by_non_collinear_witnesses():
    (r,) = _decide(_without_line(_doc("peaucellier-perturbed")))
    assert _is_noncollinear_refutation(r)
    assert "line" not in r.figures and not r.figures["line_inference"]["found"]


def test_a_nearly_straight_tracer_is_refuted_by_high_precision_witnesses():
    # the crank 1 + 10^-31 (not the pivot distance 1): C's circle misses O, P is on a huge circle
    doc = _without_line(_doc("peaucellier"))
    doc["bars"]["Q-C"] = "1." + "0" * 30 + "1"
    (r,) = _decide(doc)
    assert _is_noncollinear_refutation(r)
    assert r.certificate["data"]["prec"] > 64          # the 53-bit witnesses cannot see 1e-31


def test_a_line_beyond_the_denominator_bound_is_undecided_not_refuted():
    arm = "3." + "0" * 39 + "1"                         # the line's constant has denominator 2·10^80 > 10^60
    doc = _without_line(_doc("peaucellier"))
    doc["bars"]["O-A"] = doc["bars"]["O-B"] = arm
    (r,) = _decide(doc)
    assert r.verdict is Verdict.UNDECIDED
    assert "not recognised as a rational of denominator <= 10^60" in r.reason
    assert "non-collinear" in r.reason
    # with its exact line given, the same design is proved: the missed guess was no evidence
    arm_q = Fraction(arm)
    doc["claims"][0]["line"] = [1, 0, str(-(arm_q ** 2 - Fraction(9, 4)) / 2)]
    (r,) = _decide(doc)
    assert r.verdict is Verdict.PROVED, r.reason


def test_a_wrong_inferred_line_is_never_evidence_against_straightness(monkeypatch):
    """The issue-8 bug: the old float recognition guessed x = 1620117/479992, found the tracer 7.4e-14
    off it and said REFUTED. A wrong guess now ends in UNDECIDED (the tracer is straight)."""
    from kinecert.verify.linkages.line_inference import LineInference

    def wrong(br, tracer, t_range):
        return LineInference((Fraction(1), Fraction(0), Fraction(-1620117, 479992)), "forced by the test")

    monkeypatch.setattr(check_linkage, "_infer_line", wrong)
    doc = _without_line(_doc("peaucellier"))
    doc["bars"]["O-A"] = doc["bars"]["O-B"] = "3.0001"
    (r,) = _decide(doc)
    assert r.verdict is Verdict.UNDECIDED
    assert "could not be proved" in r.reason and "non-collinear" in r.reason
    assert "max_deviation" not in r.figures


# tolerance claims without a line: a fitted line, never REFUTED ------------------------------------------
def test_a_tolerance_claim_without_a_line_is_never_refuted_against_the_fitted_line():
    doc = _without_line(_doc("watt"))
    doc["claims"] = [dict(doc["claims"][1], tolerance="1/1000000", expect="REFUTED")]
    (r,) = _decide(doc)
    assert r.figures["line"]["fitted"]
    assert r.verdict is Verdict.UNDECIDED and "refutes nothing" in r.reason


def test_a_far_fitted_line_refutes_nothing(monkeypatch):
    monkeypatch.setattr(check_linkage, "fitted_line", lambda *a: (Fraction(1), Fraction(0), Fraction(-100)))
    doc = _without_line(_doc("watt"))
    doc["claims"] = [doc["claims"][0]]
    (r,) = _decide(doc)
    assert r.verdict is Verdict.UNDECIDED and "refutes nothing" in r.reason


def test_a_tolerance_claim_without_a_line_is_proved_within_tolerance_of_its_fitted_line():
    doc = _without_line(_doc("watt"))
    doc["claims"] = [doc["claims"][1]]       # REFUTED for x = 2; the fitted line is closer
    (r,) = _decide(doc)
    assert r.figures["line"]["fitted"]
    assert r.verdict is Verdict.PROVED, r.reason
    assert r.certificate["kind"] == "branch-max" and r.certificate["data"]["line"] is not None
