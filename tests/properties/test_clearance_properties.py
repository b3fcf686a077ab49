"""Clearance spaces over random non-degenerate robots: SEPARATED and MERGED are never both proved for one Δ (two
different refinement orders), a separation never comes at a larger Δ than a merge (monotonicity), and the
certified bracket of the critical clearance holds an independent mpmath estimate (slow)."""

from __future__ import annotations

import tomllib
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import kinecert
from kinecert.verify.robots.clearance_check import ANGLE, _fk, _saddle_between, decide_merge
from kinecert.verify.robots.clearance import clearance_model, leg_evaluator
from kinecert.verify.robots.model import parse_robot
from kinecert.verify.solve.connectivity import CONNECTED, SEPARATED, ConnectivityBudget, decide_along_paths
from kinecert.verify.verdicts import Options

ROOT = Path(__file__).resolve().parents[2]
GEOMETRY = (ROOT / "examples/robots/3rpr-fk.toml").read_text().split("[[claims]]")[0].replace(
    'architecture = "3-RPR"', 'architecture = "3-PRR"')


def perturbed(d: list) -> str:
    """The bundled geometry with its bases moved by d/8 (a random non-degenerate robot near it)."""
    text = GEOMETRY
    for old, new in (("base = [10, 0]", f'base = ["{10 + Fraction(d[0], 8)}", "{Fraction(d[1], 8)}"]'),
                     ("base = [3, 10]", f'base = ["{3 + Fraction(d[2], 8)}", "{10 + Fraction(d[3], 8)}"]')):
        text = text.replace(old, new)
    return text + '[[claims]]\nkind = "forward-kinematics"\ncount = 2\n'


def decide(model, seeds, slack, splits, seconds=3.0):
    return decide_along_paths(model.system, model.domain, seeds, model.parameters, angle=ANGLE,
                              evaluate=leg_evaluator(model, 53), slack=slack, max_splits=splits,
                              budget=ConnectivityBudget(max_leaves=30_000, seconds=seconds))


def _check(d, deltas, seconds=3.0, aimed=False):
    robot = parse_robot(tomllib.loads(perturbed(d)), "t.toml")[1]
    scale, solutions, _ = _fk(robot, Options(seconds=20))
    assume(solutions is not None and len(solutions) >= 2)
    seeds = (solutions[0][1], solutions[1][1])
    saddle = _saddle_between(robot, scale, seeds)[1] if aimed else None
    outcomes = []
    for delta in sorted(deltas):
        model = clearance_model(robot, delta, scale)
        a = decide(model, seeds, 0, 256, seconds).outcome
        b = decide(model, seeds, 1, 64, seconds).outcome
        got = {a, b}
        if aimed:   # the decisions aimed at the certified saddle: polyline above it, multiplier paving below
            if saddle is not None:
                got.add(decide_merge(robot, scale, delta, seeds, seconds=seconds, max_leaves=30_000,
                                     saddle=saddle)[1].outcome)
        assert not {SEPARATED, CONNECTED} <= got, (d, delta, got)
        outcomes.append((delta, a if a in (SEPARATED, CONNECTED) else b))
    merged = [delta for delta, o in outcomes if o == CONNECTED]
    separated = [delta for delta, o in outcomes if o == SEPARATED]
    if merged and separated:
        assert max(separated) < min(merged), outcomes


DELTAS = st.lists(st.fractions(Fraction(1, 20), Fraction(3, 5), max_denominator=40), min_size=1, max_size=2,
                  unique=True)
OFFSETS = st.lists(st.integers(-3, 3), min_size=4, max_size=4)


@settings(max_examples=1, deadline=None, suppress_health_check=list(HealthCheck))
@given(OFFSETS, st.fractions(Fraction(1, 20), Fraction(3, 5), max_denominator=40))
def test_never_both_separated_and_merged(d, delta):
    _check(d, [delta], seconds=1.5)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck))
@given(OFFSETS, DELTAS)
def test_never_both_separated_and_merged_campaign(d, deltas):
    _check(d, deltas)


@pytest.mark.slow
@settings(max_examples=8, deadline=None, suppress_health_check=list(HealthCheck))
@given(OFFSETS, st.lists(st.fractions(Fraction(-1, 100), Fraction(1, 100), max_denominator=10 ** 6), min_size=1,
                         max_size=2, unique=True))
def test_never_both_near_the_saddle(d, offsets):
    """Δ within 1% of each robot's certified saddle value, where the aimed decisions act."""
    robot = parse_robot(tomllib.loads(perturbed(d)), "t.toml")[1]
    scale, solutions, _ = _fk(robot, Options(seconds=20))
    assume(solutions is not None and len(solutions) >= 2)
    saddle = _saddle_between(robot, scale, (solutions[0][1], solutions[1][1]))[1]
    assume(saddle is not None)
    _check(d, [saddle.value[0] * (1 + q) for q in offsets], aimed=True)


def _mpmath_critical(start):
    """Independent: the three-leg critical-point system in mpmath (50 digits), written from the definition
    f_i = |d_i - l_i|, Σ μ_i ∇f_i = 0 (μ_1 = 1), legs 1 outer, 2 and 3 inner, solved by findroot."""
    P = [(0, 0), (4, 0), (2, 2)]
    B = [(0, 0), (10, 0), (3, 10)]
    L = [mpmath.sqrt(50), mpmath.sqrt(26), mpmath.mpf(5)]
    sig = [1, -1, -1]

    def grads(x, y, t):
        out = []
        for (px, py), (bx, by) in zip(P, B):
            ex = x + mpmath.cos(t) * px - mpmath.sin(t) * py - bx
            ey = y + mpmath.sin(t) * px + mpmath.cos(t) * py - by
            d = mpmath.sqrt(ex ** 2 + ey ** 2)
            dx, dy = ex / d, ey / d
            dt = (ex * (-mpmath.sin(t) * px - mpmath.cos(t) * py) + ey * (mpmath.cos(t) * px - mpmath.sin(t) * py)) / d
            out.append((d, (dx, dy, dt)))
        return out

    def F(x, y, t, D, m2, m3):
        g = grads(x, y, t)
        mu = [1, m2, m3]
        eqs = [s * (d - l) - D for s, (d, _), l in zip(sig, g, L)]
        for k in range(3):
            eqs.append(sum(m * s * gr[1][k] for m, s, gr in zip(mu, sig, g)))
        return eqs[:3] + eqs[3:]

    with mpmath.workdps(50):
        return mpmath.findroot(F, start)


@pytest.mark.slow
def test_the_bracket_holds_an_independent_estimate():
    text = GEOMETRY + '[[claims]]\nkind = "critical-clearance"\nposes = [[5, 5, 0], [3.37, 6.22, -0.81]]\n'
    # the default rel_width 1e-6
    claim = kinecert.check(text).claims[0]
    assert str(getattr(claim.verdict, "value", claim.verdict)) == "PROVED", claim.reason
    cc = claim.figures["critical_clearance"]   # an api.Interval [lo, hi] with the saddle value in extra
    get = lambda v, k: v[k] if isinstance(v, dict) else getattr(v, k)  # noqa: E731
    lo, hi = Fraction(str(get(cc, "lo"))), Fraction(str(get(cc, "hi")))
    root = _mpmath_critical([4.0, 6.1, -0.5, 0.2, 1.0, 1.0])
    ref = root[3]
    with mpmath.workdps(50):
        assert mpmath.mpf(lo.numerator) / lo.denominator < ref < mpmath.mpf(hi.numerator) / hi.denominator
    value = get(cc, "value")
    assert Fraction(str(get(value, "lo"))) <= Fraction(mpmath.nstr(ref, 40)) <= Fraction(str(get(value, "hi")))
