"""Crank ranges through θ = π and full turns (verify/linkages/model.py "Charts", certificates/check/branches.py):
the angle grammar, the chart plan, chains of chart segments (τ = tan(θ/2), σ = tan((θ − π)/2)), the figure
``closes``, a rocker's dead centre, and the checker's rules for chained certificates, each shown to reject a
forged certificate that breaks it."""

from __future__ import annotations

import copy
import math
import tomllib
from fractions import Fraction
from functools import lru_cache
from pathlib import Path

import mpmath
import numpy as np
import pytest

from kinecert.certificates.canonical import rational_text, seal
from kinecert.certificates.check import check_document, trig
from kinecert.verify.arith.numbers import PiMultiple
from kinecert.verify.designfile import Design
from kinecert.verify.errors import DesignError, InputError
from kinecert.verify.linkages import check as linkage_check
from kinecert.verify.linkages.model import (
    chart_plan,
    follow_chain,
    parse_linkage,
    single_chart_shift,
    start_chart,
    start_enclosure,
)
from kinecert.verify.solve.hints import float_systems, newton_float
from kinecert.verify.verdicts import Options, Verdict

LINKAGES = Path(__file__).resolve().parents[2] / "examples" / "linkages"
STROKE_LINE = [0, 1, -4]


def _doc(name: str) -> dict:
    return tomllib.loads((LINKAGES / f"{name}.toml").read_text())


def _parse(doc: dict, choose: bool = True):
    return parse_linkage(doc, "t.toml", choose=choose)


def _decide(doc: dict, chain: bool = False) -> list:
    name, linkage, claims = _parse(doc)
    design = Design("t.toml", doc["format"], name, linkage, claims, "0" * 64)
    out = []
    for c in claims:
        if chain:   # the chain of chart segments even where the single τ chart would do (the checker accepts both)
            sl = next(s for s in linkage.claims if s.index == c.index)
            out.append(linkage_check._ChainDecision(design, linkage, c, sl, Options(seconds=30).for_claim(c)).run())
        else:
            out.append(linkage_check.decide_linkage_claim(design, c, Options(seconds=30)))
    return out


def _valid(doc: dict):
    report = check_document(seal(doc))
    assert report.valid, report.reasons
    return report


def _rejected(doc: dict, *words) -> list:
    report = check_document(seal(doc))
    assert not report.valid, report.established
    text = " ".join(report.reasons)
    for w in words:
        assert w in text, report.reasons
    return report.reasons


# the angle grammar ---------------------------------------------------------------------------------
def test_driver_and_claim_ranges_take_multiples_of_pi_degrees_and_full():
    doc = _doc("hoekens-full-turn")
    _, linkage, _ = _parse(doc, choose=False)
    assert linkage.driver.range == (PiMultiple(-1), PiMultiple(1))
    assert linkage.driver.full_turn
    assert linkage.claims[0].range == (Fraction(-8, 5), Fraction(8, 5))   # radians and multiples of π together
    assert linkage.claims[2].range == linkage.driver.range   # no range: the driver's
    doc = _doc("hoekens")
    doc["driver"]["range"] = "full"
    _, linkage, _ = _parse(doc, choose=False)
    assert linkage.driver.range == (0, PiMultiple(2)) and linkage.driver.full_turn
    doc["driver"].update(range="full", unit="deg")
    _, linkage, _ = _parse(doc, choose=False)
    assert linkage.driver.range == (0, 360) and linkage.driver.full_turn
    doc["driver"].update(range=[-90, 270], unit="deg")
    assert _parse(doc, choose=False)[1].driver.full_turn
    doc["driver"].update(range=["-pi", "0.9999*pi"], unit="rad")
    assert not _parse(doc, choose=False)[1].driver.full_turn


@pytest.mark.parametrize("driver, field, message", [
    ({"range": ["-pi", "1.00001*pi"]}, "driver.range", "at most one full turn"),
    ({"range": ["0", "6.2832"]}, "driver.range", "at most one full turn"),
    ({"range": [0, 361], "unit": "deg"}, "driver.range", "at most one full turn"),
    ({"range": ["pi", "pi"]}, "driver.range", "increasing"),
    ({"range": ["pi/2", "3/2"]}, "driver.range", "increasing"),
    ({"range": ["0", "pi/2"], "unit": "deg"}, "driver.range[1]", "radians"),
    ({"range": ["0", "2pi"]}, "driver.range[1]", "multiple of π"),
    ({"range": ["0", "pi/0"]}, "driver.range[1]", "angle"),
    ({"range": "half"}, "driver.range", "full"),
])
def test_bad_angle_ranges_name_the_field(driver, field, message):
    doc = _doc("hoekens")
    doc["driver"].update(driver)
    with pytest.raises(InputError, match=message) as info:
        _parse(doc, choose=False)
    assert info.value.field == field


def test_a_claim_range_outside_the_driver_range_is_refused():
    doc = _doc("hoekens-full-turn")
    doc["claims"][0]["range"] = ["-8/5", "3*pi/2"]
    with pytest.raises(DesignError, match="not inside the driver range"):
        _parse(doc, choose=False)


# charts -------------------------------------------------------------------------------------------------
def test_the_chart_plan_cuts_a_range_where_the_parameters_reach_one():
    turn = chart_plan(PiMultiple(Fraction(2, 3)), PiMultiple(Fraction(8, 3)), "rad")
    assert [m for m, _, _ in turn] == [1, 2, 3]
    assert [(lo, hi) for _, lo, hi in turn][1] == (-1, 1)
    (_, lo, hi), (_, lo2, _), (_, lo3, hi3) = turn
    assert hi == 1 and lo2 == -1 and lo3 == -1
    # σ(2π/3) = σ(8π/3) = tan(-π/6) = -1/√3: outer (exact: 3 lo² > 1 > 3 hi3²) and tight
    lo, hi3 = Fraction(int(lo.p), int(lo.q)), Fraction(int(hi3.p), int(hi3.q))
    assert lo < 0 and hi3 < 0 and 3 * lo * lo > 1 > 3 * hi3 * hi3
    assert 3 * (lo + Fraction(1, 10 ** 15)) ** 2 < 1 < 3 * (hi3 - Fraction(1, 10 ** 15)) ** 2
    assert chart_plan(Fraction(-8, 5), PiMultiple(1), "rad")[0][0] == -1                     # −8/5 < −π/2
    assert single_chart_shift(Fraction(-8, 5), Fraction(8, 5), "rad") == 0                 # the catalog's ranges
    assert single_chart_shift(Fraction(-3), Fraction(3), "rad") is None
    assert single_chart_shift(Fraction(2 * 314159, 100000), Fraction(2 * 314159 + 100000, 100000), "rad") == 1


def test_the_assembly_chart_near_pi_is_the_moderate_one():
    """A range starting just short of π: τ ≈ 4e6 there (the Jacobian in τ looks rank-deficient, singular values
    ~1e13 against ~1), σ ≈ -2.7e-7 (well conditioned): the start chart is σ."""
    doc = _doc("hoekens")
    doc["driver"]["range"] = ["3.1415922", "3.1415925"]
    _, linkage, _ = _parse(doc, choose=False)
    m, model, p = start_chart(linkage)
    assert m == 1 and model.system.parameters == ("sigma",) and abs(p) < 1e-6
    lo, hi = start_enclosure(linkage)[1]
    with mpmath.workdps(60):
        exact = mpmath.tan((mpmath.mpf(31415922) / 10 ** 7 - mpmath.pi) / 2)
        assert mpmath.mpf(int(lo.p)) / int(lo.q) <= exact <= mpmath.mpf(int(hi.p)) / int(hi.q)

    def condition(model, p):
        x, ok = newton_float(model.system, [0.0, 2.0], [p])
        assert ok
        sv = np.linalg.svd(float_systems(model.system).jacobian(x, np.array([p])), compute_uv=False)
        return sv[-1] / sv[0]

    tau = math.tan(3.1415922 / 2)
    assert condition(linkage.model, tau) < 1e-9 < 1e-3 < condition(model, p)
    # the certified assemblies are enumerated in that chart (verify/linkages/assembly.py), the branch is a chain
    _, linkage, _ = _parse(doc)
    d = linkage.driver
    chain = follow_chain(linkage, linkage.assembly, d.range[0], d.range[1])
    assert chain.complete and [s.half_turns for s in chain.segments] == [1]


# chains: a full turn, a dead centre ----------------------------------------------------------------------
@lru_cache(maxsize=None)
def _full_turn():
    _, linkage, _ = _parse(_doc("hoekens-full-turn"))
    d = linkage.driver
    return linkage, follow_chain(linkage, linkage.assembly, d.range[0], d.range[1])


def test_a_crank_rocker_turns_fully_and_its_branch_closes_up():
    linkage, chain = _full_turn()
    assert chain.complete and chain.closes is True
    assert [s.half_turns for s in chain.segments] == [-1, 0, 1]
    assert [s.parameter for s in chain.segments] == ["sigma", "tau", "sigma"]


def test_a_branch_that_arrives_at_the_other_assembly_after_a_turn_does_not_close():
    """The last segment replaced by the certified branch of the other assembly mode (F mirrored in the line
    O3-E): the configurations at θ0 and θ0 + 2π are certainly different."""
    from dataclasses import replace

    from kinecert.verify.linkages import model as m
    from kinecert.verify.solve.parametric import follow_branch

    linkage, chain = _full_turn()
    last = chain.segments[-1]
    t = float(last.branch.t0)
    theta = last.half_turns * math.pi + 2 * math.atan(t)
    ex, ey = math.cos(theta), math.sin(theta)
    fx, fy = (float(v) for v in last.branch.pieces[0].box.midpoint())
    dx, dy = ex + 2, ey                       # mirror F in the line through O3 = (-2, 0) and E
    k = ((fx + 2) * dx + fy * dy) / (dx * dx + dy * dy)
    mirrored = [2 * (-2 + k * dx) - fx, 2 * (k * dy) - fy]
    other = follow_branch(last.model.system, "sigma", [last.branch.t0, last.branch.t1], mirrored)
    assert other.complete
    assert m._closes(chain, 53) is True
    swapped = replace(chain, segments=chain.segments[:-1] + [replace(last, branch=other)])
    assert m._closes(swapped, 53) is False


def test_a_rocker_driven_through_a_full_turn_stops_at_its_dead_centre():
    doc = _doc("hoekens")
    phi = math.pi / 3   # the rocker O3-F at 60°: F = O3 + 5/2 (cos φ, sin φ)
    doc["joints"]["F"] = {"near": [-2 + 2.5 * math.cos(phi), 2.5 * math.sin(phi)]}
    doc["joints"]["E"] = {"near": [-0.94, -0.33]}
    doc["driver"] = {"crank": "O3-F", "range": ["pi/3", "7*pi/3"]}
    # within 1 of y = 4 over the turn: true where the branch exists (max 0.899), but the rocker cannot turn
    doc["claims"] = [{"kind": "straight-line", "tracer": "P", "line": STROKE_LINE, "tolerance": "1",
                      "expect": "UNDECIDED"}]
    (r,) = _decide(doc)
    assert r.verdict is Verdict.UNDECIDED and "1.7721542" in r.reason
    covered = r.figures["branch_range_covered"]
    assert covered["complete"] is False and covered["lo"] == "1/3*pi" and covered["hi"].startswith("1.772154")
    (sing,) = r.figures["singularities"]
    # |OF| = 7/2 = OE + EF (the dead centre): cos φ = -1/5
    assert float(sing["lo"]) <= math.acos(-0.2) <= float(sing["hi"]) + 1e-9
    assert r.figures["closes"] is None


# chained certificates ------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _across_junctions():
    """Hoekens driven over [-8/5, π]: σ (m = -1), τ, σ (m = 1); claims on [3/2, 8/5] (across θ = π/2)."""
    doc = _doc("hoekens")
    doc["driver"]["range"] = ["-8/5", "pi"]
    doc["claims"] = [{"kind": "straight-line", "tracer": "P", "line": STROKE_LINE, "tolerance": "1/100",
                      "range": ["3/2", "8/5"]},
                     {"kind": "straight-line", "tracer": "P", "line": STROKE_LINE, "range": ["3/2", "8/5"],
                      "expect": "REFUTED"}]
    return _decide(doc)


@lru_cache(maxsize=None)
def _junction_box():
    """Hoekens over [π/4, π]: τ then σ, joined by a junction box."""
    doc = _doc("hoekens")
    doc["driver"]["range"] = ["pi/4", "pi"]
    doc["claims"] = [{"kind": "straight-line", "tracer": "P", "line": STROKE_LINE, "expect": "REFUTED"}]
    return _decide(doc)[0]


@lru_cache(maxsize=None)
def _sigma_tower():
    """Scott Russell's linkage over [2, 4] rad (inside (π/2, 3π/2)): one σ segment, exact (tower-norm in σ)."""
    doc = _doc("scott-russell")
    doc["driver"]["range"] = ["2", "4"]
    doc["joints"]["A"] = {"near": [math.cos(2), math.sin(2)]}
    doc["joints"]["B"] = {"near": [2 * math.cos(2), 0]}
    return _decide(doc)[0]


def test_a_bound_across_a_chart_junction_is_proved_and_a_configuration_off_the_line_refutes():
    proved, refuted = _across_junctions()
    assert proved.verdict is Verdict.PROVED and refuted.verdict is Verdict.REFUTED
    data = proved.certificate["data"]
    assert [s["half_turns"] for s in data["branch"]["segments"]] == [-1, 0, 1]
    assert data["branch"]["segments"][2]["problem"]["parameters"] == ["sigma"]
    assert data["range"][0][0] == 1 and data["range"][1][0] == 2       # from τ into σ
    assert {leaf["segment"] for leaf in data["pieces"]} == {1, 2}
    report = _valid(proved.certificate)
    assert "a chain of 3 chart segments" in report.established and "PROVED" in report.established
    assert "REFUTED" in _valid(refuted.certificate).established


def test_the_exact_proof_in_the_sigma_chart():
    r = _sigma_tower()
    assert r.verdict is Verdict.PROVED and r.figures["exact_method"] == "tower-norm"
    data = r.certificate["data"]
    assert [s["half_turns"] for s in data["branch"]["segments"]] == [1] and data["pin"]["segment"] == 0
    crank = next(s["crank"] for s in data["steps"] if "crank" in s)
    assert crank["radius"] == "-1"   # the σ chart's construction: the crank turned by π
    assert "lies on the line x = 0" in _valid(r.certificate).established


def test_a_junction_box_joins_the_charts_where_the_image_misses_the_next_box():
    r = _junction_box()
    assert r.verdict is Verdict.REFUTED
    segments = r.certificate["data"]["branch"]["segments"]
    assert [s["half_turns"] for s in segments] == [0, 1] and "junction" in segments[1]
    _valid(r.certificate)


# forged chained certificates are rejected (one test per acceptance rule of the chain) --------------------
def _bound():
    return copy.deepcopy(_across_junctions()[0].certificate)


def _segments(doc):
    return doc["data"]["branch"]["segments"]


def test_forged_tau_segment_problem_is_rejected():
    doc = _bound()
    _segments(doc)[1]["problem"]["equations"][0] += " + 1"
    _rejected(doc, "a τ segment's problem is the certificate's problem")


def test_forged_sigma_problem_is_rejected():
    doc = _bound()   # the σ chart with the crank not turned by π (the τ chart's equations, renamed)
    tau = doc["problem"]
    _segments(doc)[2]["problem"] = {"variables": tau["variables"], "parameters": ["sigma"],
                                    "equations": [e.replace("tau", "sigma") for e in tau["equations"]]}
    _segments(doc)[0]["problem"] = copy.deepcopy(_segments(doc)[2]["problem"])
    _rejected(doc, "σ chart")
    doc = _bound()   # two σ segments with different problems
    _segments(doc)[2]["problem"]["equations"] = list(reversed(_segments(doc)[2]["problem"]["equations"]))
    _rejected(doc, "every σ segment has the same problem")


def test_forged_half_turns_are_rejected():
    doc = _bound()
    _segments(doc)[2]["half_turns"] = 3             # a jump of a whole turn at a junction
    _rejected(doc, "expected 1")
    doc = _bound()                                   # the whole chain a turn later: not through the assembly
    for s in _segments(doc):
        s["half_turns"] += 2
    _rejected(doc, "no piece holds the design's start")
    doc = _bound()                                   # a σ segment called τ
    _segments(doc)[2]["half_turns"] = 2
    _segments(doc)[2]["problem"] = copy.deepcopy(doc["problem"])
    assert not check_document(seal(doc)).valid


def test_a_junction_at_another_angle_is_rejected():
    doc = _bound()
    branch = _segments(doc)[2]["branch"]
    start = Fraction(branch["range"][0]) + Fraction(1, 2 ** 20)
    branch["range"][0] = branch["pieces"][0]["t"][0] = rational_text(start)
    _rejected(doc, "must start at -1/that")


def test_a_junction_image_outside_the_next_box_is_rejected():
    doc = _bound()   # the next segment's first box shrunk to a corner: the previous image is not inside
    joined_by_image = [s for s in _segments(doc)[1:] if "junction" not in s]
    assert joined_by_image, "every segment joins through a junction box: no image test to attack"
    box = joined_by_image[0]["branch"]["pieces"][0]["box"]
    box[0][1] = box[0][0]
    _rejected(doc, "the Krawczyk image of the previous segment's last piece at its end is not inside")


def test_forged_junction_boxes_are_rejected():
    good = copy.deepcopy(_junction_box().certificate)
    doc = copy.deepcopy(good)
    del _segments(doc)[1]["junction"]             # without it, the image test alone fails here
    _rejected(doc, "not inside this box")
    doc = copy.deepcopy(good)                     # moved off the previous segment's last box
    junction = _segments(doc)[1]["junction"]
    shift = Fraction(1, 1)
    junction["box"] = [[rational_text(Fraction(a) + shift), rational_text(Fraction(b) + shift)]
                       for a, b in junction["box"]]
    junction["point"] = [rational_text(Fraction(v) + shift) for v in junction["point"]]
    _rejected(doc, "not inside both")
    doc = copy.deepcopy(good)                     # a box that holds no root: the Krawczyk test fails
    junction = _segments(doc)[1]["junction"]
    junction["preconditioner"] = [["0"] * len(row) for row in junction["preconditioner"]]
    _rejected(doc, "junction.box")
    doc = copy.deepcopy(good)
    _segments(doc)[0]["junction"] = _segments(doc)[1]["junction"]   # the first segment has no junction
    _rejected(doc, "unknown field")


def test_a_chain_with_a_gap_or_out_of_order_is_rejected():
    doc = _bound()
    del _segments(doc)[1]
    assert not check_document(seal(doc)).valid
    doc = _bound()
    segs = _segments(doc)
    segs[1], segs[2] = segs[2], segs[1]
    assert not check_document(seal(doc)).valid


def test_a_chain_without_a_linkage_design_is_rejected():
    doc = _bound()
    del doc["design"]
    _rejected(doc, "linkage design")


def test_chain_positions_and_leaves_are_checked():
    doc = _bound()
    doc["data"]["range"][1][0] = 5
    _rejected(doc, "out of range")
    doc = _bound()                                 # a leaf dropped: the cover has a gap
    leaves = doc["data"]["pieces"]
    del leaves[len(leaves) // 2]
    _rejected(doc, "expected to continue the cover")
    doc = _bound()                                 # a leaf relabelled to the next segment
    leaves = doc["data"]["pieces"]
    k = next(j for j, leaf in enumerate(leaves) if leaf["segment"] == 1)
    leaves[k]["segment"] = 2
    assert not check_document(seal(doc)).valid
    doc = _bound()                                 # the cover stops before the end of data.range
    leaves = doc["data"]["pieces"]
    last = leaves.pop()
    doc["data"]["range"][1] = [last["segment"], leaves[-1]["t"][1]] if leaves[-1]["segment"] == last["segment"] \
        else doc["data"]["range"][1]
    assert not check_document(seal(doc)).valid


def test_chained_taylor_leaves_and_their_forgeries():
    """Leaves of a chained bound use the Taylor form of order 2 (centre.order 2) in both charts; marking the
    one that attains the bound as a mean-value leaf, or lowering the bound below it, is rejected."""
    doc = _bound()
    leaves = doc["data"]["pieces"]
    taylor = [j for j, leaf in enumerate(leaves) if leaf["centre"] and leaf["centre"].get("order") == 2]
    assert taylor and len({leaves[j]["segment"] for j in taylor}) >= 2   # (a σ and a τ segment)
    for j in taylor:
        del leaves[j]["centre"]["order"]
    _rejected(doc, "not shown <=")
    doc = _bound()
    lo, hi = (Fraction(v) for v in doc["data"]["bound"])
    doc["data"]["bound"] = ["0", rational_text(hi - (hi - lo) * 2 - hi / 10 ** 7)]
    _rejected(doc, "not shown <=")


def test_a_claim_range_beyond_the_chain_is_not_proved():
    doc = _bound()   # data.range ends at 8/5 (outer): a claim up to 17/10 is not covered
    doc["claim"]["range"] = ["3/2", "17/10"]
    _rejected(doc, "PROVED does not follow")
    doc = _bound()
    doc["claim"]["range"] = ["7/5", "8/5"]
    _rejected(doc, "PROVED does not follow")


def test_a_witness_outside_the_claim_range_does_not_refute():
    doc = copy.deepcopy(_across_junctions()[1].certificate)
    w = doc["data"]["witnesses"][0]
    m = doc["data"]["branch"]["segments"][w["segment"]]["half_turns"]
    theta = m * math.pi + 2 * math.atan(float(Fraction(w["t"])))   # the witness's angle, in (3/2, 8/5)
    above = Fraction(theta + 1e-6).limit_denominator(10 ** 9)
    below = Fraction(theta - 1e-6).limit_denominator(10 ** 9)
    doc["claim"]["range"] = [rational_text(above), "8/5"] if above < Fraction(8, 5) else ["3/2", rational_text(below)]
    _rejected(doc, "REFUTED does not follow")
    doc = copy.deepcopy(_across_junctions()[1].certificate)
    doc["data"]["witnesses"][0]["segment"] = 0
    assert not check_document(seal(doc)).valid


def test_forged_angle_texts_are_rejected():
    doc = _bound()
    doc["design"]["driver"]["range"][1] = "1*pi"
    _rejected(doc, "canonical")
    doc = _bound()
    doc["design"]["driver"]["range"][1] = "2/2*pi"
    assert not check_document(seal(doc)).valid
    doc = _bound()
    doc["design"]["driver"]["range"][0] = "-8/5*pi"   # another start: no piece holds it
    _rejected(doc, "no piece holds the design's start")


def test_forged_sigma_tower_proofs_are_rejected():
    good = copy.deepcopy(_sigma_tower().certificate)
    doc = copy.deepcopy(good)
    doc["data"]["pin"]["segment"] = 1
    _rejected(doc, "out of range")
    doc = copy.deepcopy(good)   # the τ construction (radius +1) does not solve the σ chart's equations
    next(s for s in doc["data"]["steps"] if "crank" in s)["crank"]["radius"] = "1"
    _rejected(doc, "does not satisfy")
    doc = copy.deepcopy(good)
    del doc["data"]["pin"]["segment"]
    _rejected(doc, "missing field")
    doc = copy.deepcopy(good)
    doc["claim"]["range"] = ["2", "5"]
    _rejected(doc, "PROVED does not follow")


def test_checker_chart_bounds_of_exact_angles():
    assert trig.chart_bounds(Fraction(1), "pi", 1) == (0, 0)              # σ(π) = 0 exactly
    assert trig.chart_bounds(Fraction(0), "rad", 0) == (0, 0)
    lo, hi = trig.chart_bounds(Fraction(1, 2), "pi", 0)                   # τ(π/2) = 1
    assert lo <= 1 <= hi and hi - lo < Fraction(1, 2 ** 190)
    lo, hi = trig.chart_bounds(Fraction(90), "deg", 1)                    # σ(π/2) = -1
    assert lo <= -1 <= hi
    assert trig.chart_bounds(Fraction(1), "pi", 0) is None                 # τ(π) is infinite
    assert trig.chart_bounds(Fraction(3), "rad", 2) is None                # 3 - 2π is not in (-π, π)
    lo, hi = trig.chart_bounds(Fraction(3), "rad", 1)
    with mpmath.workdps(80):
        exact = mpmath.tan((3 - mpmath.pi) / 2)
        assert mpmath.mpf(lo.numerator) / lo.denominator <= exact <= mpmath.mpf(hi.numerator) / hi.denominator


@pytest.mark.slow
def test_hoekens_through_pi_with_its_stroke_proved_and_refuted():
    doc = _doc("hoekens")
    doc["driver"]["range"] = ["-8/5", "pi"]
    for c in doc["claims"]:
        c["range"] = ["-8/5", "8/5"]
    proved, refuted = _decide(doc)
    assert proved.verdict is Verdict.PROVED and refuted.verdict is Verdict.REFUTED
    assert {leaf["segment"] for leaf in proved.certificate["data"]["pieces"]} == {0, 1, 2}
    # the same configurations as hoekens.toml's single τ chart: both certified enclosures hold the same maximum
    single = _decide(_doc("hoekens"))[0]
    ours, theirs = proved.figures["max_deviation"], single.figures["max_deviation"]
    assert Fraction(ours["lo"]) <= Fraction(theirs["hi"]) and Fraction(theirs["lo"]) <= Fraction(ours["hi"])
    _valid(proved.certificate)
    _valid(refuted.certificate)


@pytest.mark.slow
def test_an_exact_proof_across_chart_junctions():
    """Hart's inversor over [-2, 2] forced onto a chain (σ, τ, σ): the tower-norm pin in the τ segment, the
    conclusion through both junctions; the pin moved to a σ segment is rejected."""
    (r,) = _decide(_doc("hart-inversor"), chain=True)
    assert r.verdict is Verdict.PROVED
    data = r.certificate["data"]
    assert [s["half_turns"] for s in data["branch"]["segments"]] == [-1, 0, 1] and data["pin"]["segment"] == 1
    _valid(r.certificate)
    doc = copy.deepcopy(r.certificate)
    doc["data"]["pin"]["segment"] = 2
    assert not check_document(seal(doc)).valid


@lru_cache(maxsize=None)
def _single_chart_with_pi():
    """Peaucellier over [-π/8, π/8]: the single τ chart, the range written with π (texts "-1/8*pi", "1/8*pi")."""
    from kinecert.verify.linkages import family_instance

    doc = _doc("peaucellier")
    doc["driver"]["range"] = ["-pi/8", "pi/8"]
    saved, family_instance.ENABLED = family_instance.ENABLED, False   # the per-instance chart, not the family path
    try:
        return _decide(doc)[0]
    finally:
        family_instance.ENABLED = saved


def test_a_single_chart_certificate_takes_angles_written_with_pi():
    r = _single_chart_with_pi()
    assert r.verdict is Verdict.PROVED and r.certificate["claim"]["range"] == ["-1/8*pi", "1/8*pi"]
    assert "data" in r.certificate and "segments" not in r.certificate["data"]["branch"]
    assert "[-1/8*pi, 1/8*pi] rad" in _valid(r.certificate).established


def test_forged_angles_of_a_single_chart_certificate_are_rejected():
    good = _single_chart_with_pi().certificate
    doc = copy.deepcopy(good)
    doc["claim"]["range"] = ["-1/8*pi", "1/4*pi"]       # beyond the certified branch
    _rejected(doc, "PROVED does not follow")
    doc = copy.deepcopy(good)
    doc["claim"]["range"] = ["1/8*pi", "-1/8*pi"]       # decreasing
    _rejected(doc, "must be increasing")
    doc = copy.deepcopy(good)
    doc["claim"]["range"] = ["-1/8*pi", "2/16*pi"]      # not canonical
    assert not check_document(seal(doc)).valid
    doc = copy.deepcopy(good)
    doc["claim"]["range"] = ["-1/8*pi", "pi/8"]         # not the certificate spelling
    _rejected(doc, "claim.range[1]")
    doc = copy.deepcopy(good)
    doc["design"]["driver"]["range"][1] = "-1/4*pi"     # the driver's range decreasing
    _rejected(doc, "design.driver.range")
    doc = copy.deepcopy(good)
    doc["design"]["driver"]["range"][0] = "-1/7*pi"     # another start: no piece holds it
    _rejected(doc, "no piece holds the design's start")
