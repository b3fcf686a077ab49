"""verify/linkages/check.py: verdict paths of straight-line claims (inferred lines, no-line refutation,
irrational lines, sub-ranges)."""

from __future__ import annotations

import copy
import tomllib
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest


from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify.linkages.check import decide_linkage_claim
from kinecert.verify.designfile import Design
from kinecert.verify.linkages.model import parse_linkage
from kinecert.verify.verdicts import Options, Verdict

LINKAGES = Path(__file__).resolve().parents[2] / "examples" / "linkages"


def _doc(name):
    return tomllib.loads((LINKAGES / f"{name}.toml").read_text())


def _decide(doc):
    name, linkage, claims = parse_linkage(doc, "t.toml")
    design = Design("t.toml", doc["format"], name, linkage, claims, "0" * 64)
    return [decide_linkage_claim(design, c, Options(seconds=30)) for c in claims]


def _valid(result):
    report = check_document(seal(result.certificate))
    assert report.valid, report.reasons
    return report


def test_an_omitted_line_is_inferred_exactly_and_proved():
    doc = _doc("peaucellier")
    del doc["claims"][0]["line"]
    (r,) = _decide(doc)
    assert r.verdict is Verdict.PROVED
    assert r.figures["line"] == {"a": "1", "b": "0", "c": "-27/8", "inferred": True}
    assert _valid(r).kind == "tower-norm"


def test_a_curved_tracer_without_a_line_is_refuted_by_three_non_collinear_positions():
    doc = _doc("chebyshev")
    doc["claims"] = [{"kind": "straight-line", "tracer": doc["claims"][0]["tracer"], "expect": "REFUTED"}]
    (r,) = _decide(doc)
    assert r.verdict is Verdict.REFUTED
    assert _valid(r).kind == "branch-max"
    assert r.certificate["data"]["line"] is None and len(r.certificate["data"]["witnesses"]) == 3


def test_a_tolerance_claim_without_a_line_uses_a_fitted_line():
    doc = _doc("watt")
    claim = doc["claims"][0]
    del claim["line"]
    doc["claims"] = [claim]
    (r,) = _decide(doc)
    assert r.figures["line"].get("fitted") and r.verdict in (Verdict.PROVED, Verdict.UNDECIDED)
    if r.verdict is Verdict.PROVED:
        _valid(r)


def test_an_irrational_line_is_undecided_with_a_reason():
    doc = _doc("peaucellier")
    doc["claims"][0]["line"] = [1, 0, "-sqrt(2)"]
    (r,) = _decide(doc)
    assert r.verdict is Verdict.UNDECIDED and "irrational" in r.reason


def test_a_sub_range_claim_is_decided_over_its_own_range():
    doc = _doc("watt")
    sub = copy.deepcopy(doc["claims"][0])
    sub["range"] = ["-1/10", "1/10"]      # the Watt deviation is much smaller near the centre
    sub["expect"] = "PROVED"
    doc["claims"] = [sub]
    (r,) = _decide(doc)
    assert r.verdict is Verdict.PROVED, r.reason
    whole = _decide(_doc("watt"))[0]
    assert float(r.figures["max_deviation"]["hi"]) < float(whole.figures["max_deviation"]["lo"])
    cert = r.certificate
    assert cert["claim"]["range"] == ["-1/10", "1/10"]
    _valid(r)


def test_a_sub_range_certificate_holds_the_chain_from_the_start_and_its_range_is_checked():
    doc = _doc("watt")
    sub = copy.deepcopy(doc["claims"][1])         # a tolerance claim on a sub-range away from the start
    sub["range"] = ["0", str(doc["driver"]["range"][1])]
    doc["claims"] = [sub]
    (r,) = _decide(doc)
    assert r.verdict in (Verdict.PROVED, Verdict.REFUTED), r.reason
    data = r.certificate["data"]
    assert Fraction(data["range"][0]) > Fraction(data["branch"]["range"][0])   # the chain starts earlier
    _valid(r)
    empty = copy.deepcopy(r.certificate)
    empty["data"]["range"] = [data["range"][0], data["range"][0]]
    assert not check_document(seal(empty)).valid
    moved = copy.deepcopy(r.certificate)
    t = Fraction(data["witnesses"][0]["t"])
    lo = t + (Fraction(data["range"][1]) - t) / 2 if t < Fraction(data["range"][1]) else t - Fraction(1, 10**9)
    moved["data"]["range"] = ([str(lo), data["range"][1]] if lo > t else [data["range"][0], str(lo)])
    report = check_document(seal(moved))
    assert not report.valid and any("not in data.range" in x for x in report.reasons), report.reasons


@pytest.mark.parametrize("name, index", [("watt", 1), ("peaucellier-perturbed", 0), ("chebyshev", 1)])
def test_refutation_witnesses_lie_inside_the_claim_range(name, index):
    doc = _doc(name)
    r = _decide(doc)[index]
    assert r.verdict is Verdict.REFUTED
    rng = doc["claims"][index].get("range", doc["driver"]["range"])
    with mpmath.workdps(50):
        lo, hi = (mpmath.tan(mpmath.mpf(Fraction(str(v)).numerator) / Fraction(str(v)).denominator / 2) for v in rng)
        for w in r.certificate["data"]["witnesses"]:
            t = Fraction(w["t"])
            assert lo < mpmath.mpf(t.numerator) / t.denominator < hi


def test_a_tolerance_claim_on_an_exactly_straight_tracer_is_proved_exactly():
    """The mean-value bound converges only as O(h²) on an exact line; the exact proof decides at once."""
    doc = _doc("peaucellier")
    doc["claims"][0]["tolerance"] = "1/10000"
    (r,) = _decide(doc)
    assert r.verdict is Verdict.PROVED, r.reason
    assert r.figures["max_deviation"] == {"lo": "0", "hi": "0"}
    report = _valid(r)
    assert report.kind == "tower-norm" and r.certificate["claim"]["tolerance"] == "1/10000"
    assert "lies on the line x = 27/8" in report.established
