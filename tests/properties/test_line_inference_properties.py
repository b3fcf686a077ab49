"""Property test of the no-line straight-line verdict (issue 8): for random assembling Peaucellier–Lipkin
inversors with rational bars and crank = pivot distance (C on a circle through O, so the tracer P is
exactly straight), the verdict without a line never contradicts the verdict with the exact line.

The exact line: P is the inverse of C in the circle about O of power OA² − AC² (OC · OP = OA² − AC²,
O, C, P collinear), and C runs on the circle of radius OQ about Q = (OQ, 0), i.e. through O, whose
inverse is the line x = (OA² − AC²) / (2·OQ): the claim's line [1, 0, −(OA² − AC²)/(2·OQ)].
"""

from __future__ import annotations

import tomllib
from fractions import Fraction

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from linkage_texts import peaucellier_text

from kinecert.verify.linkages.check import decide_linkage_claim
from kinecert.verify.designfile import Design
from kinecert.verify.linkages.model import parse_linkage
from kinecert.verify.verdicts import Options, Verdict

FEW = max(5, settings.default.max_examples // 4)


@st.composite
def peaucellier_bars(draw):
    """(OQ, OA, AC) assembling with margins over the crank range [−1/2, 1/2]: |OC| = 2·OQ·cos(θ/2) runs
    over [1.938·OQ, 2·OQ]; OA + AC > 2.09·OQ and OA − AC < 1.81·OQ keep A, B (and P) regular, and
    OA² − AC² outside [3.6, 4.2]·OQ² keeps C off the inversion circle (where P would meet C)."""
    d = Fraction(draw(st.integers(4, 24)), 8)
    u = 2 * d * (1 + Fraction(draw(st.integers(1, 20)), 20))      # OA + AC before the fine digits
    v = d * Fraction(draw(st.integers(4, 36)), 20)                 # OA − AC before the fine digits
    arm = (u + v) / 2 + Fraction(draw(st.integers(-9, 9)), 10 ** 4)
    side = (u - v) / 2 + Fraction(draw(st.integers(-9, 9)), 10 ** 4)
    power = arm * arm - side * side
    assume(power < Fraction(36, 10) * d * d or power > Fraction(42, 10) * d * d)
    return d, arm, side


@settings(max_examples=FEW, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(peaucellier_bars())
def test_the_verdict_without_a_line_never_contradicts_the_verdict_with_the_exact_line(bars):
    d, arm, side = bars
    doc = tomllib.loads(peaucellier_text(d, arm, side, line=True))
    given_line = doc["claims"][0]
    doc["claims"] = [given_line, {k: v for k, v in given_line.items() if k != "line"}]
    name, linkage, claims = parse_linkage(doc, "generated.toml")
    design = Design("generated.toml", doc["format"], name, linkage, claims, "0" * 64)
    with_line, without = (decide_linkage_claim(design, c, Options(seconds=30)) for c in claims)
    exact = {"a": "1", "b": "0", "c": str(-(arm * arm - side * side) / (2 * d))}
    assert with_line.figures["line"] == exact
    assert with_line.verdict is Verdict.PROVED, with_line.reason      # the margins keep the branch regular
    assert without.verdict is not Verdict.REFUTED, "a straight tracer was refuted without a line"
    assert {with_line.verdict, without.verdict} != {Verdict.PROVED, Verdict.REFUTED}
    # denominators far below 10^30: the line is found and proved, and it is the exact one
    assert without.verdict is Verdict.PROVED, without.reason
    assert without.figures["line"] == dict(exact, inferred=True)
