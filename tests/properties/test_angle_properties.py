"""Angles written in radians, in degrees and as multiples of π (verify/arith/numbers.py, verify/linkages/model.py
charts, certificates/check/trig.py): the producer's outer bounds of a chart parameter contain the checker's
bounds, which contain the true value; the same angle written with π or in degrees gives the same chart plan;
texts round-trip; and a claim over the same stroke written three ways gets the same verdict and agreeing
certified deviations."""

from __future__ import annotations

import copy
import math
import tomllib
from fractions import Fraction
from pathlib import Path

import mpmath
from hypothesis import given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document, trig
from kinecert.certificates.check.reading import DEFAULT_LIMITS, _Reader
from kinecert.certificates.check.straight_line import StraightLineClaim
from kinecert.verify.arith.numbers import PiMultiple, angle_parts, angle_text, compare_angles, parse_angle
from kinecert.verify.designfile import Design
from kinecert.verify.linkages.check import decide_linkage_claim
from kinecert.verify.linkages.model import chart_bound, chart_of, chart_plan, parse_linkage
from kinecert.verify.verdicts import Options, Verdict

FEW = max(1, settings.default.max_examples // 40)
WATT = tomllib.loads((Path(__file__).resolve().parents[2] / "examples" / "linkages" / "watt.toml").read_text())

rationals = st.fractions(min_value=Fraction(-12), max_value=Fraction(12), max_denominator=97)
pi_multiples = st.fractions(min_value=Fraction(-4), max_value=Fraction(4), max_denominator=24).filter(lambda q: q != 0)
degrees = st.fractions(min_value=Fraction(-720), max_value=Fraction(720), max_denominator=8)
angles = st.one_of(rationals.map(lambda q: (q, "rad")), pi_multiples.map(lambda q: (PiMultiple(q), "rad")),
                   degrees.map(lambda q: (q, "deg")))


def _checker_value(value, unit):
    """The (value, unit) the checker reads from the angle's certificate text."""
    reader = StraightLineClaim()
    reader.read = _Reader(DEFAULT_LIMITS)
    return reader._angle(angle_text(value), "claim.range[0]", unit)


def _mp(q) -> mpmath.mpf:
    q = Fraction(int(q.p), int(q.q)) if hasattr(q, "p") else Fraction(q)
    return mpmath.mpf(q.numerator) / q.denominator


@settings(max_examples=max(10, settings.default.max_examples))
@given(angles, st.sampled_from([-1, 0, 1]))
def test_producer_bounds_contain_the_checkers_which_contain_the_true_parameter(angle, offset):
    value, unit = angle
    m = chart_of(value, unit) + offset
    r, p = angle_parts(value, unit)
    with mpmath.workdps(80):
        shifted = _mp(r) + (_mp(p) - m) * mpmath.pi
        if not abs(shifted) < 0.95 * mpmath.pi:
            return
        exact = mpmath.tan(shifted / 2)
    down, up = chart_bound(value, unit, m, up=False), chart_bound(value, unit, m, up=True)
    q, kind = _checker_value(value, unit)
    lo, hi = trig.chart_bounds(q, kind, m)
    assert Fraction(int(down.p), int(down.q)) <= lo <= hi <= Fraction(int(up.p), int(up.q))
    with mpmath.workdps(80):
        assert _mp(lo) <= exact <= _mp(hi)


@given(angles)
def test_angle_texts_round_trip_through_the_grammar_and_the_checker(angle):
    value, unit = angle
    assert parse_angle(angle_text(value), "f", unit) == value
    q, kind = _checker_value(value, unit)
    assert angle_parts(value, unit) == angle_parts(PiMultiple(q) if kind == "pi" else q, "rad" if kind == "pi"
                                                   else unit)


@given(pi_multiples, pi_multiples)
def test_multiples_of_pi_and_degrees_give_the_same_chart_plan(a, b):
    lo, hi = min(a, b), max(a, b)
    if lo == hi or hi - lo > 2:
        return
    assert chart_plan(PiMultiple(lo), PiMultiple(hi), "rad") == chart_plan(180 * lo, 180 * hi, "deg")
    assert compare_angles(PiMultiple(lo), PiMultiple(hi), "rad") == -1
    assert compare_angles(180 * lo, 180 * hi, "deg") == -1


@given(rationals, pi_multiples)
def test_comparisons_of_radians_with_multiples_of_pi_are_exact(r, q):
    with mpmath.workdps(60):
        expected = (mpmath.mpf(r.numerator) / r.denominator > mpmath.mpf(q.numerator) / q.denominator * mpmath.pi)
    assert (compare_angles(r, PiMultiple(q), "rad") > 0) == expected
    assert (Fraction(r) > PiMultiple(q)) == expected


def _watt(range_, unit, claim_range, tolerance):
    doc = copy.deepcopy(WATT)
    doc["driver"].update(range=range_, unit=unit)
    doc["claims"] = [dict(WATT["claims"][0], range=claim_range, tolerance=tolerance)]
    name, linkage, claims = parse_linkage(doc, "watt.toml")
    design = Design("watt.toml", doc["format"], name, linkage, claims, "0" * 64)
    return decide_linkage_claim(design, claims[0], Options(seconds=20))


def _three_ways(a: int, b: int, tolerance: str, validate: bool = False):
    """Watt's linkage driven over [-17°, 17°]: a claim over [a°, b°] written in degrees and as multiples of π
    (the same exact angles), and in radians over a rational range just inside it. (The stroke reaches -10° at
    least: near the centre the deviation is tiny and its 1e-9 relative bound slow.)"""
    deg = _watt([-17, 17], "deg", [a, b], tolerance)
    pi = _watt(["-17*pi/180", "17*pi/180"], "rad", [f"{a}*pi/180", f"{b}*pi/180"], tolerance)
    inner = [Fraction(math.floor(math.radians(a) * 10 ** 6) + 1, 10 ** 6),
             Fraction(math.ceil(math.radians(b) * 10 ** 6) - 1, 10 ** 6)]
    assert compare_angles(PiMultiple(Fraction(a, 180)) if a else Fraction(0), inner[0]) < 0
    assert compare_angles(inner[1], PiMultiple(Fraction(b, 180))) < 0
    rad = _watt(["-17*pi/180", "17*pi/180"], "rad", [str(v) for v in inner], tolerance)
    assert deg.verdict is pi.verdict, (deg.reason, pi.reason)
    d, p, r = (x.figures["max_deviation"] for x in (deg, pi, rad))
    assert Fraction(d["lo"]) <= Fraction(p["hi"]) and Fraction(p["lo"]) <= Fraction(d["hi"])   # one maximum
    assert Fraction(r["lo"]) <= Fraction(p["hi"])            # the radians range lies inside: its maximum is <=
    if rad.verdict is Verdict.REFUTED:
        assert pi.verdict is Verdict.REFUTED
    if validate and pi.certificate is not None:   # the multiples of π reach the certificate as "q*pi" texts
        assert check_document(seal(pi.certificate)).valid


@settings(max_examples=FEW)   # about 3 s an example (three claims decided, certificates checked)
@given(st.integers(min_value=-16, max_value=-10), st.integers(min_value=1, max_value=16),
       st.sampled_from(["7/2500", "13/5000", "1/1000"]))
def test_strokes_written_in_radians_degrees_and_with_pi_get_the_same_verdicts(a, b, tolerance):
    _three_ways(a, b, tolerance, validate=True)
