"""Property: near positions only choose an assembly (verify/linkages/assembly.py). The same design written
with near positions of one assembly mode, and without them but with ``assembly = N`` (N the index the
near positions chose), gives the same verdicts, the same figures (but ``assembly.chosen_by``) and the
same certificates — over random assembling four-bars (either assembly mode) and random straight
Peaucellier–Lipkin inversors. The near positions are an independent float construction (circle
intersections), and the chosen certified assembly must be the one they describe."""

from __future__ import annotations

import copy
import math
import tomllib
from fractions import Fraction

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from linkage_texts import peaucellier_text

from kinecert.verify.designfile import Design
from kinecert.verify.linkages.check import decide_linkage_claim
from kinecert.verify.linkages.model import parse_linkage
from kinecert.verify.verdicts import Options, Verdict

FEW = max(2, settings.default.max_examples // 10)


def _dyad(p, r1, q, r2, sign):
    """The point at distances r1 from p and r2 from q, left of p->q for sign = 1 (floats; None if none)."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    d = math.hypot(dx, dy)
    a = (d * d + r1 * r1 - r2 * r2) / (2 * d)
    h2 = r1 * r1 - a * a
    if h2 <= 0:
        return None
    h = math.sqrt(h2)
    ex, ey = dx / d, dy / d
    return p[0] + a * ex - sign * h * ey, p[1] + a * ey + sign * h * ex


@st.composite
def four_bars(draw):
    """A crank-rocker piece: ground A = (0, 0), D = (g, 0), crank A-B, coupler B-C, rocker D-C, tracer P
    on the coupler, driven over [θ0, θ0 + 1/4]; the triangle BCD stays far from flat over the range
    (checked in floats at 9 angles: a hint that keeps the instance regular, not part of the property)."""
    q = lambda lo, hi, den: Fraction(draw(st.integers(lo * den, hi * den)), den)  # noqa: E731
    g, r, c, k = q(2, 5, 8), q(1, 2, 8), q(2, 6, 8), q(2, 6, 8)
    theta0 = q(-3, 3, 8)
    u, v = q(-1, 2, 4), q(-1, 1, 4)
    sign = draw(st.sampled_from([1, -1]))
    for i in range(9):
        th = float(theta0) + i / 32
        bd = math.hypot(float(g) - float(r) * math.cos(th), float(r) * math.sin(th))
        assume(abs(float(c - k)) + 0.2 < bd < float(c + k) - 0.2)
    b = (float(r) * math.cos(float(theta0)), float(r) * math.sin(float(theta0)))
    cpos = _dyad(b, float(c), (float(g), 0.0), float(k), sign)
    assume(cpos is not None)
    doc = {
        "format": "kinecert.linkage/1", "name": "four-bar",
        "joints": {"A": {"fixed": [0, 0]}, "D": {"fixed": [str(g), 0]},
                   "B": {"near": [round(b[0], 9), round(b[1], 9)]},
                   "C": {"near": [round(cpos[0], 9), round(cpos[1], 9)]}},
        "bars": {"A-B": str(r), "B-C": str(c), "D-C": str(k)},
        "attached": {"P": {"on": "B-C", "u": str(u), "v": str(v)}},
        "driver": {"crank": "A-B", "range": [str(theta0), str(theta0 + Fraction(1, 4))]},
        "claims": [{"kind": "straight-line", "tracer": "P", "line": [0, 1, 0], "expect": "REFUTED"}],
    }
    return doc, {"C": cpos}


@st.composite
def peaucellier_instances(draw):
    """Straight Peaucellier–Lipkin inversors (crank = pivot distance), with the margins of
    tests/properties/test_line_inference_properties.py (A, B, P regular over [-1/2, 1/2])."""
    d = Fraction(draw(st.integers(4, 24)), 8)
    u = 2 * d * (1 + Fraction(draw(st.integers(1, 20)), 20))
    v = d * Fraction(draw(st.integers(4, 36)), 20)
    arm = (u + v) / 2 + Fraction(draw(st.integers(-9, 9)), 10 ** 4)
    side = (u - v) / 2 + Fraction(draw(st.integers(-9, 9)), 10 ** 4)
    power = arm * arm - side * side
    assume(power < Fraction(36, 10) * d * d or power > Fraction(42, 10) * d * d)
    doc = tomllib.loads(peaucellier_text(d, arm, side, line=True))
    return doc, {n: tuple(doc["joints"][n]["near"]) for n in ("A", "B", "P")}


def _decide(doc: dict):
    name, linkage, claims = parse_linkage(doc, "generated.toml")
    design = Design("generated.toml", doc["format"], name, linkage, claims, "0" * 64)
    return linkage, [decide_linkage_claim(design, c, Options(seconds=30)) for c in claims]


def _without_near(doc: dict, index: int) -> dict:
    bare = copy.deepcopy(doc)
    for joint in bare["joints"].values():
        joint.pop("near", None)
    bare["assembly"] = index
    return bare


def _same_with_and_without_near(doc: dict, near: dict):
    linkage, with_near = _decide(doc)
    asm = linkage.assembly
    assert asm.chosen_by == "near" and asm.of >= 2
    for name, (x, y) in near.items():   # the chosen certified assembly is the one the floats describe
        assert math.dist(asm.positions[name], (x, y)) < 1e-6 * linkage.size(), (name, asm.positions[name], (x, y))
    _, without = _decide(_without_near(doc, asm.index))
    for a, b in zip(with_near, without):
        assert a.verdict is b.verdict, (a.reason, b.reason)
        fa, fb = dict(a.figures), dict(b.figures)
        assert fa.pop("assembly") == {"index": asm.index, "of": asm.of, "chosen_by": "near"}
        assert fb.pop("assembly") == {"index": asm.index, "of": asm.of, "chosen_by": "assembly"}
        assert fa == fb
        assert _proof(a.certificate) == _proof(b.certificate)   # the provenance says how the assembly was chosen
    return with_near


def _proof(doc):
    """A certificate without its provenance (which names how the file chose its assembly)."""
    return None if doc is None else {k: v for k, v in doc.items() if k != "provenance"}


@settings(max_examples=FEW, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(four_bars())
def test_four_bars_with_and_without_near_positions(instance):
    results = _same_with_and_without_near(*instance)
    assert results[0].verdict is not Verdict.PROVED   # a four-bar's coupler point is not on y = 0 all along


@settings(max_examples=FEW, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(peaucellier_instances())
def test_peaucellier_instances_with_and_without_near_positions(instance):
    (result,) = _same_with_and_without_near(*instance)
    assert result.verdict is Verdict.PROVED, result.reason
