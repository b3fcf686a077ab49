"""Robot forward kinematics across units and turns (issue 8): FK counts do not change when the θ range
moves by whole turns 2πk, nor when the robot is scaled by 2^±27 or 10^±8 (the normalised search is the
same size), and the certificate's design block rebuilds the problem's system for random robots."""

from __future__ import annotations

import tomllib
from collections import Counter
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest
from flint import fmpq, fmpq_mpoly_ctx
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import parse_polynomial
from kinecert.verify.robots.check import decide_robot_claim
from kinecert.verify.designfile import Design
from kinecert.verify.arith.numbers import Surd
from kinecert.verify.robots.model import Leg, Robot, certificate_design, forward_kinematics, parse_robot
from kinecert.verify.verdicts import Options, Verdict
from tests.unit.test_robot_fk import (
    check_design_contract,
    pose_encloses,
    reduce_radicals,
    rebuilt_equations,
    reference_poses,
)

ROOT = Path(__file__).resolve().parents[2]
FK_PATH = ROOT / "examples" / "robots" / "3rpr-fk.toml"
FK = FK_PATH.read_text()
FEW = max(3, settings.default.max_examples // 10)
DEFAULT = Options()  # the default budget: 500,000 boxes, 120 s


def design_of(text: str, path: str = "robot.toml") -> Design:
    doc = tomllib.loads(text)
    name, robot, claims = parse_robot(doc, path)
    return Design(path, doc["format"], name, robot, claims, "0" * 64)


def scaled(robot: Robot, f: Fraction) -> Robot:
    """The robot with every coordinate, length and workspace bound multiplied by f (θ unchanged)."""
    return replace(robot, platform=tuple((px * f, py * f) for px, py in robot.platform),
                   legs=tuple(Leg((leg.base[0] * f, leg.base[1] * f), leg.length * f, leg.clearance_factor)
                              for leg in robot.legs),
                   x_range=(robot.x_range[0] * f, robot.x_range[1] * f),
                   y_range=(robot.y_range[0] * f, robot.y_range[1] * f))


def poses_in_range(lo, hi) -> int:
    """How many of the two reference poses have an angle in [lo, hi] mod 2π (40 digits)."""
    with mpmath.workdps(40):
        count = 0
        for _, _, t in reference_poses():
            j = mpmath.ceil((lo - t) / (2 * mpmath.pi))
            count += bool(t + 2 * mpmath.pi * j <= hi)
        return count


@settings(max_examples=FEW, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(start=st.integers(-3141, 3141), width=st.integers(1, 6282), turns=st.integers(-2, 2))
def test_fk_count_is_invariant_under_whole_turns_of_the_theta_range(start, width, turns):
    """[a, b] + 2πk (2πk to 30 digits, k in -2..2) counts the poses of [a, b]: the 40-digit oracle's."""
    with mpmath.workdps(40):
        shift = Fraction(mpmath.nstr(2 * mpmath.pi * turns, 30))
        a, b = Fraction(start, 1000) + shift, Fraction(start + width, 1000) + shift
        for _, _, t in reference_poses():  # no pose within 1e-3 of an end (mod 2π)
            for end in (a, b):
                gap = (mpmath.mpf(end.numerator) / end.denominator - t) / (2 * mpmath.pi)
                assume(abs(gap - mpmath.nint(gap)) * 2 * mpmath.pi > 1e-3)
        expected = poses_in_range(mpmath.mpf(a.numerator) / a.denominator, mpmath.mpf(b.numerator) / b.denominator)
    text = FK.replace('theta = "all"', f'theta = ["{a}", "{b}"]').replace("count = 2", f"count = {expected}")
    design = design_of(text)
    result = decide_robot_claim(design, design.claims[0], DEFAULT)
    assert result.verdict is Verdict.PROVED, (result.reason, result.figures.get("count"), expected)
    assert result.figures["count"] == expected
    assert result.figures["count"] + result.figures["outside_theta"] == 2
    assert result.certificate["claim"] == {"kind": "forward-kinematics", "count": expected}


@pytest.fixture(scope="module")
def unscaled():
    design = design_of(FK, "examples/robots/3rpr-fk.toml")
    return design, decide_robot_claim(design, design.claims[0], DEFAULT)


@pytest.mark.parametrize("factor", [Fraction(2) ** 27, Fraction(1, 2 ** 27), Fraction(10) ** 8, Fraction(1, 10 ** 8)],
                         ids=["2^27", "2^-27", "10^8", "10^-8"])
def test_scaled_robot_is_decided_with_the_same_count(unscaled, factor):
    base, base_result = unscaled
    design = replace(base, model=scaled(base.model, factor))
    result = decide_robot_claim(design, design.claims[0], DEFAULT)
    assert result.verdict is Verdict.PROVED, result.reason
    assert result.figures["count"] == base_result.figures["count"] == 2
    assert result.figures["boxes"] < DEFAULT.max_boxes // 50  # well under the budget, as unscaled
    assert float(result.figures["seconds"]) < DEFAULT.seconds / 20
    with mpmath.workdps(40):
        f = mpmath.mpf(factor.numerator) / factor.denominator
        for x, y, t in reference_poses():  # the poses in the design's own units
            assert any(pose_encloses(p, x * f, y * f, t) for p in result.figures["fk_solutions"])
    doc = result.certificate
    check_design_contract(doc)
    if all(v.bit_count() == 1 for v in (factor.numerator, factor.denominator)):
        # a power of two: the normalised system, domain and paving are the unscaled ones exactly
        assert doc["problem"] == base_result.certificate["problem"]
        assert doc["data"] == base_result.certificate["data"]
        assert Fraction(doc["design"]["scale"]) == Fraction(base_result.certificate["design"]["scale"]) * factor


def surds(max_abs: int = 12):
    rational = st.fractions(min_value=-max_abs, max_value=max_abs, max_denominator=8)
    root = st.tuples(st.integers(-4, 4), st.sampled_from([2, 3, 5, 6])).map(
        lambda km: Surd({km[1]: Fraction(km[0], 2)}))
    return st.tuples(rational, st.one_of(st.just(Surd()), root)).map(lambda qr: Surd.rational(qr[0]) + qr[1])


@st.composite
def robots(draw):
    point = st.tuples(surds(), surds())
    lengths = surds().filter(lambda v: v.sign() > 0)
    legs = tuple(Leg(draw(point), draw(lengths), Surd.rational(1)) for _ in range(3))
    theta = draw(st.one_of(st.none(), st.tuples(st.integers(-20, 20), st.integers(1, 6)).map(
        lambda t: (Fraction(t[0], 4), Fraction(t[0], 4) + t[1]))))
    return Robot("random", "3-RPR", tuple(draw(point) for _ in range(3)), legs,
                 (Fraction(-30), Fraction(30)), (Fraction(-25), Fraction(40)), theta)


@settings(max_examples=max(10, settings.default.max_examples // 2), deadline=None)
@given(robots(), st.integers(-40, 40))
def test_design_block_rebuilds_the_system_of_random_robots(robot, k):
    """The checker's contract without a solve: rebuild(certificate_design(robot, L)) == FK(robot, L)."""
    scale = Fraction(2) ** k
    fk = forward_kinematics(robot, scale)
    design = certificate_design(robot, scale)
    variables = list(fk.system.variables)
    assert variables == ["x", "y", "c", "s"] + list(design["radicals"])
    assert list(fk.radicals.values()) == list(design["radicals"].values())
    ctx = fmpq_mpoly_ctx.get(tuple(variables), "lex")
    problem = []
    for text in fk.system.equation_texts():
        terms = parse_polynomial(text, variables)
        poly = ctx.from_dict({e: fmpq(q.numerator, q.denominator) for e, q in terms.items()})
        problem.append(reduce_radicals(poly, variables, design["radicals"]))
    assert Counter(problem) == Counter(rebuilt_equations(design, variables))
    x_lo, x_hi = fk.domain.intervals()[0]
    assert (Fraction(int(x_lo.p), int(x_lo.q)), Fraction(int(x_hi.p), int(x_hi.q))) == \
        (robot.x_range[0] / scale, robot.x_range[1] / scale)


def _named_terms(poly, variables, radicals: dict) -> dict:
    """``poly`` modulo r_m² = m (``radicals`` {name: m}), as {((name, exponent), ...): coefficient}
    (comparable across contexts)."""
    index = {variables.index(name): m for name, m in radicals.items()}
    out: dict = {}
    for exps, coeff in poly.terms():
        exps = list(exps)
        for k, m in index.items():
            coeff *= fmpq(m) ** (exps[k] // 2)
            exps[k] %= 2
        key = tuple((variables[k], int(e)) for k, e in enumerate(exps) if e)
        out[key] = out.get(key, fmpq(0)) + coeff
    return {k: v for k, v in out.items() if v != 0}


@settings(max_examples=max(10, settings.default.max_examples // 4), deadline=None)
@given(robots(), st.integers(-40, 40))
def test_lifted_system_substituted_is_the_expanded_system_of_random_robots(robot, k):
    """forward_kinematics(formulation="lifted"): every leg off platform point (0, 0) has exactly two linear
    equations e - g(x, y, c, s, r) and a quadratic which, with e := g substituted and r_m² = m, is the
    expanded leg equation; the other equations are the expanded ones; the leg vectors' box is
    [-u, u] with u² > (l/L)²."""
    scale = Fraction(2) ** k
    expanded = forward_kinematics(robot, scale)
    lifted = forward_kinematics(robot, scale, formulation="lifted")
    ev, lv = list(expanded.system.variables), list(lifted.system.variables)
    assert lv[:4] == ev[:4] and set(lifted.radicals.items()) <= set(expanded.radicals.items())
    aux = lv[4 + len(lifted.radicals):]
    legs_on = [i for i, (px, py) in enumerate(robot.platform) if not (px.is_zero() and py.is_zero())]
    assert aux == [f"e{i + 1}{a}" for i in legs_on for a in "xy"]
    polys = list(lifted.system.equations)
    gens = polys[0].context().gens()
    substitution = list(gens)
    quadratics = {}
    at = 0
    for i in range(3):
        if i in legs_on:
            ex, ey, quad = polys[at:at + 3]
            for eq, name in ((ex, f"e{i + 1}x"), (ey, f"e{i + 1}y")):
                e = gens[lv.index(name)]
                g = e - eq
                assert all(int(exps[lv.index(name)]) == 0 for exps, _ in g.terms())  # e occurs once, linearly
                substitution[lv.index(name)] = g
            quadratics[i] = quad.compose(*substitution)
            at += 3
        else:
            quadratics[i] = polys[at]
            at += 1
    rest = polys[at:]
    want = [_named_terms(p, ev, expanded.radicals) for p in expanded.system.equations[:4]] + \
        [_named_terms(p, ev, {}) for p in expanded.system.equations[4:]]
    got = [_named_terms(quadratics[i], lv, lifted.radicals) for i in range(3)] + \
        [_named_terms(rest[0], lv, lifted.radicals)] + [_named_terms(p, lv, {}) for p in rest[1:]]
    assert got[:4] == want[:4]
    extra = {m for m in expanded.radicals.values()} - {m for m in lifted.radicals.values()}
    assert len(want) - 4 == len(rest) - 1 + len(extra)  # the unused radicals' r_m² - m only
    assert all(g in want[4:] for g in got[4:])
    for leg, name in zip([robot.legs[i] for i in legs_on], aux[::2]):
        lo, hi = lifted.domain.intervals()[lv.index(name)]
        u = Fraction(int(hi.p), int(hi.q))
        assert -Fraction(int(lo.p), int(lo.q)) == u
        assert leg.length * leg.length * Surd.rational(1 / (scale * scale)) < Surd.rational(u * u)
