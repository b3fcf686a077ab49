"""Decisions near the critical clearance: the multiplier (Lagrangian) exclusion of a separation just below Δ_c
and the polyline through the neck just above it (verify/robots/clearance.py, neck.py; the checker's
``combined`` leaves, ``data.multipliers`` and ``data.path``), with forgeries and both checker arithmetics.

The robot is the bundled 3-RPR geometry read as a 3-PRR (examples/robots/3prr-clearance.toml); its saddle
is certified from a hand-written grid estimate (about 0.4 s) instead of the grid search.
"""

from __future__ import annotations

import copy
import tomllib
from fractions import Fraction
from pathlib import Path

import pytest

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document, primitives
from kinecert.verify.designfile import Claim
from kinecert.verify.robots.clearance import inequality_multipliers
from kinecert.verify.robots.clearance_check import _PathResult, _WithMultipliers, decide_merge, merge_certificate
from kinecert.verify.robots.model import normalising_scale, parse_robot
from kinecert.verify.robots.saddle import GridEstimate, find_saddle
from kinecert.verify.solve.connectivity import CONNECTED, SEPARATED
from kinecert.verify.verdicts import Verdict

ROOT = Path(__file__).resolve().parents[2]
SECOND = (Fraction(3793952944436535, 1125899906842624 * 16), Fraction(6999175027588095, 1125899906842624 * 16),
          Fraction(-31243071287743, 121659665539765))
SEEDS = ((Fraction(5, 16), Fraction(5, 16), Fraction(0)), SECOND)


@pytest.fixture(scope="module")
def robot():
    return parse_robot(tomllib.loads((ROOT / "examples/robots/3prr-clearance.toml").read_text()), "t.toml")[1]


@pytest.fixture(scope="module")
def saddle(robot):
    estimate = GridEstimate(0.202, (3.99, 6.08, -0.479), (1, -1, -1), (0.202, 0.202, 0.202))
    found = find_saddle(robot, normalising_scale(robot), estimate)
    assert found is not None and found.active == (0, 1, 2) and found.signs == (1, -1, -1)
    return found


def _certificate(model, result):
    class D:
        path, sha256 = "test.toml", "0" * 64
    return seal(merge_certificate(D, Claim(0, "clearance-merge", Verdict.PROVED, {}), model, result, SEEDS))


@pytest.fixture(scope="module")
def below(robot, saddle):
    """SEPARATED at Δ_c·(1 - 1/100) with combined leaves."""
    delta = saddle.value[0] * Fraction(99, 100)
    model, result = decide_merge(robot, normalising_scale(robot), delta, SEEDS, seconds=60, max_leaves=100_000,
                                 saddle=saddle)
    assert result.outcome == SEPARATED and isinstance(result, _WithMultipliers)
    return _certificate(model, result)


@pytest.fixture(scope="module")
def above(robot, saddle):
    """MERGED at Δ_c·(1 + 10^-6) by a polyline."""
    delta = saddle.value[1] * (1 + Fraction(1, 10 ** 6))
    model, result = decide_merge(robot, normalising_scale(robot), delta, SEEDS, seconds=60, max_leaves=100_000,
                                 saddle=saddle)
    assert result.outcome == CONNECTED and isinstance(result, _PathResult)
    return _certificate(model, result)


def _forge(doc, edit):
    forged = copy.deepcopy(doc)
    edit(forged)
    return check_document(seal(forged))


def test_the_multipliers_are_the_saddles_and_make_the_sum_stationary(robot, saddle):
    """μ_j >= 0 on the active circles (upper of leg 1, lower of legs 2 and 3), 0 elsewhere; Σ μ_j ∇g_j vanishes at
    the saddle to float accuracy (the second-order exclusion rests on it)."""
    from kinecert.verify.robots.clearance import clearance_model
    model = clearance_model(robot, saddle.value[0], normalising_scale(robot))
    mu = inequality_multipliers(model, saddle.active, saddle.signs, saddle.multipliers)
    assert [j for j, m in enumerate(mu) if m] == [0, 3, 5] and all(m >= 0 for m in mu) and max(mu) == 1
    x, y, c, s = (float(v) for v in saddle.point)
    grad = [0.0, 0.0, 0.0]
    inv = 1 / float(model.scale)
    for (i, side), m in zip(model.constraints, mu):
        (px, py), leg = robot.platform[i], robot.legs[i]
        px, py, bx, by = float(px) * inv, float(py) * inv, float(leg.base[0]) * inv, float(leg.base[1]) * inv
        ex, ey = x + c * px - s * py - bx, y + s * px + c * py - by
        sign = 1 if side == "upper" else -1
        for k, g in enumerate((2 * ex, 2 * ey, 2 * ex * (-s * px - c * py) + 2 * ey * (c * px - s * py))):
            grad[k] += float(m) * sign * g
    assert max(abs(g) for g in grad) < 1e-12


def test_separation_below_with_combined_leaves_is_valid(below):
    tree = below["data"]["tree"]
    assert any(node[0] == "combined" for node in tree) and below["data"]["multipliers"]
    report = check_document(below)
    assert report.valid, report.reasons
    assert "different connected components" in report.established


def test_the_polyline_above_is_valid(above):
    data = above["data"]
    assert "chain" not in data and len(data["path"]) == len(data["pieces"]) + 1 < 2000
    report = check_document(above)
    assert report.valid, report.reasons
    assert "one connected component" in report.established


def _multiplier_forgeries(below) -> dict:
    tree = below["data"]["tree"]
    first = next(k for k, node in enumerate(tree) if node[0] == "combined")

    def negative(d):
        d["data"]["multipliers"][0][3] = "-" + d["data"]["multipliers"][0][3]

    def inactive(d):   # weight on the lower bound of leg 1 only: far from 0 near the saddle, not > 0
        d["data"]["multipliers"][0] = ["0", "1", "0", "0", "0", "0"]

    def zero(d):
        d["data"]["multipliers"][0] = ["0"] * 6

    def missing(d):
        del d["data"]["multipliers"]

    def index(d):
        d["data"]["tree"][first] = ["combined", 1]

    def seed_leaf(d):  # the leaf holding a seed holds a pose of S: no combination is > 0 on it
        maybe = [k for k, node in enumerate(d["data"]["tree"]) if node[0] == "maybe"]
        for k in maybe:
            d["data"]["tree"][k] = ["combined", 0]

    def moved_cut(d):  # a split moved: the combined leaves' boxes change
        k = max(k for k, node in enumerate(d["data"]["tree"][:first]) if node[0] == "split")
        dim, at = d["data"]["tree"][k][1], Fraction(d["data"]["tree"][k][2])
        d["data"]["tree"][k][2] = str(at + Fraction(1, 2 ** 12) * (1 if dim < 2 else -1))

    return {f.__name__: f for f in (negative, inactive, zero, missing, index, seed_leaf, moved_cut)}


@pytest.mark.parametrize("name", ["negative", "zero", "inactive"])
def test_forged_multipliers_are_rejected(below, name):
    assert not _forge(below, _multiplier_forgeries(below)[name]).valid


@pytest.mark.slow
@pytest.mark.parametrize("name", ["missing", "index", "seed_leaf", "moved_cut"])
def test_forged_combined_leaves_are_rejected(below, name):
    assert not _forge(below, _multiplier_forgeries(below)[name]).valid


def _path_forgeries(above) -> dict:
    n = len(above["data"]["path"])

    def move(d):
        p = d["data"]["path"][n // 2]
        p[0] = str(Fraction(p[0]) + Fraction(1, 1000))

    def saddle_point(d):   # the point nearest the pinch moved by 1e-7 across the neck
        k = min(range(n), key=lambda k: abs(Fraction(d["data"]["path"][k][2]) - Fraction(-479485, 3141593)))
        d["data"]["path"][k][1] = str(Fraction(d["data"]["path"][k][1]) + Fraction(1, 10 ** 7))

    def pieces(d):
        d["data"]["pieces"] = d["data"]["pieces"][:-1]

    def seed(d):
        d["data"]["path"][0][1] = str(Fraction(d["data"]["path"][0][1]) + Fraction(1, 2 ** 40))

    def both(d):
        d["data"]["chain"] = [[[v, v] for v in d["data"]["seeds"][0]]]

    def wide(d):
        d["data"]["path"][-1][2] = str(Fraction(d["data"]["path"][-1][2]) + 10)

    return {f.__name__: f for f in (move, saddle_point, pieces, seed, both, wide)}


@pytest.mark.parametrize("name", ["saddle_point", "seed", "both"])
def test_forged_polylines_are_rejected(above, name):
    assert not _forge(above, _path_forgeries(above)[name]).valid


@pytest.mark.slow
@pytest.mark.parametrize("name", ["move", "pieces", "wide"])
def test_more_forged_polylines_are_rejected(above, name):
    assert not _forge(above, _path_forgeries(above)[name]).valid


@pytest.mark.parametrize("which", ["above", pytest.param("below", marks=pytest.mark.slow)])
def test_fast_and_mpmath_checks_give_the_same_report(request, which):
    for doc in (request.getfixturevalue(which),):
        fast = check_document(doc)
        saved = primitives.FAST
        primitives.FAST = False
        try:
            slow = check_document(doc)
        finally:
            primitives.FAST = saved
        assert fast.valid and slow.valid
        assert fast.as_dict() == slow.as_dict()


@pytest.mark.slow
def test_the_polyline_crosses_theta_pi_when_the_neck_is_there():
    """The turned platform of tests/unit/test_clearance.py (saddle at θ ≈ -π + 0.01): just above its saddle the
    regions are MERGED by a polyline whose u leaves [-1, 1] (a path on the circle through θ = ±π)."""
    import kinecert
    from kinecert.verify.robots.clearance_check import _saddle_between

    source = (ROOT / "tests/unit/test_clearance.py").read_text()
    WRAPPED = source.split("WRAPPED = '''")[1].split("'''")[0]
    robot = parse_robot(tomllib.loads(WRAPPED), "t.toml")[1]
    scale = normalising_scale(robot)
    fk = kinecert.check(WRAPPED).claims[0].figures["fk_solutions"]
    seeds = []
    for p in fk:
        x, y, t = ((Fraction(p[k].lo) + Fraction(p[k].hi)) / 2 for k in ("x", "y", "theta"))
        seeds.append((x / scale, y / scale, Fraction(float(t) / 3.141592653589793).limit_denominator(1 << 40)))
    _, found = _saddle_between(robot, scale, seeds)
    assert found is not None
    delta = found.value[1] * (1 + Fraction(1, 10 ** 5))
    model, result = decide_merge(robot, scale, delta, tuple(seeds), seconds=60, max_leaves=100_000, saddle=found)
    assert isinstance(result, _PathResult)
    assert any(abs(p[2]) > 1 for p in result.path), "the path must cross θ = ±π"

    class D:
        path, sha256 = "test.toml", "0" * 64
    doc = seal(merge_certificate(D, Claim(0, "clearance-merge", Verdict.PROVED, {}), model, result, tuple(seeds)))
    report = check_document(doc)
    assert report.valid, report.reasons


def test_never_both_at_one_clearance(robot, saddle):
    """At Δ_c·(1 - 1/100) (SEPARATED by the fixture) no polyline is built; at Δ_c·(1 + 10^-6) (MERGED by the
    fixture) the multiplier-exclusion paving, with the same multipliers and focus, is not SEPARATED."""
    from kinecert.verify.robots.clearance import clearance_model, combined_evaluator, leg_evaluator
    from kinecert.verify.robots.clearance_check import ANGLE, _f, _saddle_paved
    from kinecert.verify.robots.neck import neck_path
    from kinecert.verify.solve.connectivity import ConnectivityBudget, decide_along_paths
    from flint import fmpq

    scale = normalising_scale(robot)
    low = clearance_model(robot, saddle.value[0] * Fraction(99, 100), scale)
    assert neck_path(low, saddle, SEEDS, prec=53, seconds=5)[0] is None
    high = clearance_model(robot, saddle.value[1] * (1 + Fraction(1, 10 ** 6)), scale)
    mu = inequality_multipliers(high, saddle.active, saddle.signs, saddle.multipliers)
    x, y, u = _saddle_paved(saddle)
    result = decide_along_paths(high.system, high.domain, SEEDS, high.parameters, angle=ANGLE,
                                evaluate=leg_evaluator(high, 53), exclude=combined_evaluator(high, 53, [mu]),
                                focus=((_f(x), _f(y), _f(u)), fmpq(1, 2 ** 20), fmpq(1, 4)),
                                budget=ConnectivityBudget(max_leaves=20_000, seconds=1.5))
    assert result.outcome != SEPARATED
