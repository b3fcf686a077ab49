"""Certified continuous branches by chained parametric Krawczyk pieces (verify/solve/parametric.py)."""

from __future__ import annotations

from fractions import Fraction
from functools import lru_cache

import pytest
from flint import fmpq
from hypothesis import given, settings, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.errors import InputError, PrecisionError, SystemError_
from kinecert.verify.arith.numbers import Surd
from kinecert.verify.solve.parametric import follow_branch
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.arith.precision import MAX_PREC
from kinecert.verify.testing import assert_certified_branch, assert_encloses

CIRCLE = PolySystem.from_strings(["x^2 + y^2 - 1", "y - t"], ["x", "y"], ["t"])


@lru_cache(maxsize=None)
def root_on_circle(t: fmpq, sign: int = 1) -> tuple[Surd, Surd]:
    """The exact root (sign * sqrt(1 - t^2), t) of CIRCLE at a rational t."""
    q = Fraction(int(t.p), int(t.q))
    return sign * Surd.sqrt_of(1 - q * q), Surd.rational(q)


def sample_ts(piece, count=1):
    return [piece.t_lo, piece.t_hi] + [piece.t_lo + (piece.t_hi - piece.t_lo) * fmpq(k, count + 1)
                                       for k in range(1, count + 1)]


def test_circle_branch_over_a_regular_range_is_complete():
    t0, t1 = fmpq(-1, 2), fmpq(1, 2)
    branch = follow_branch(CIRCLE, "t", [t0, t1], [0.866, -0.5])
    assert branch.complete and branch.reason is None and branch.singularity is None
    assert branch.reached == t1 and branch.pieces[0].t_lo == t0
    assert branch.start.certified
    assert_encloses(branch.start, root_on_circle(t0))
    for piece in branch.pieces:
        for t in sample_ts(piece):
            assert_encloses(piece.box, root_on_circle(t))  # the branch we started on ...
        assert piece.box.lo[0] > 0                            # ... and never the other one (x < 0)
    for a, b in zip(branch.pieces, branch.pieces[1:]):
        assert a.t_hi == b.t_lo
        assert_encloses(a.box, root_on_circle(a.t_hi))
        assert_encloses(b.box, root_on_circle(a.t_hi))
    assert_certified_branch(CIRCLE, branch)
    for t in (t0, fmpq(0), fmpq(1, 3), t1):
        assert branch.piece_at(t) is not None
    assert branch.piece_at(fmpq(3, 4)) is None


def test_the_other_branch():
    branch = follow_branch(CIRCLE, "t", [fmpq(-1, 2), fmpq(1, 2)], [-0.866, -0.5])
    assert branch.complete
    for piece in branch.pieces:
        assert piece.box.hi[0] < 0
        for t in sample_ts(piece, 1):
            assert_encloses(piece.box, root_on_circle(t, -1))


def test_the_branch_stops_undecided_at_the_turning_point():
    """x = sqrt(1 - t^2) has a branch point at t = 1: the chain must stop there, reporting it."""
    branch = follow_branch(CIRCLE, "t", [fmpq(-1, 2), fmpq(3, 2)], [0.866, -0.5])
    assert not branch.complete and branch.reason
    lo, hi = branch.singularity
    assert lo <= 1 <= hi and hi - lo < fmpq(1, 1000)
    assert branch.reached <= 1
    for piece in branch.pieces:
        assert piece.t_hi <= 1
        for t in sample_ts(piece):
            assert_encloses(piece.box, root_on_circle(t))
    assert_certified_branch(CIRCLE, branch, max_pieces=4)


def test_two_branches_passing_close_are_never_confused():
    """x = +-sqrt(t^2 + 10^-6) come within 2/1000 of each other at t = 0; each stays regular."""
    system = PolySystem.from_strings(["x^2 - t^2 - 1/10^6"], ["x"], ["t"])
    branch = follow_branch(system, "t", [fmpq(-1), fmpq(1)], [1.0])
    assert branch.complete
    for piece in branch.pieces:
        for t in (piece.t_lo, piece.t_hi):
            q = Fraction(int(t.p), int(t.q))
            root = Surd.sqrt_of(q * q + Fraction(1, 10 ** 6))
            assert_encloses(piece.box, root)
        assert piece.box.lo[0] > 0  # never the other branch -root


def test_a_singular_start_is_reported():
    branch = follow_branch(CIRCLE, "t", [fmpq(1), fmpq(3, 2)], [0.0, 1.0])
    assert not branch.complete and not branch.pieces
    assert branch.singularity == (1, 1) and "regular" in branch.reason


def test_a_fast_monotone_branch():
    system = PolySystem.from_strings(["x^3 + x - t"], ["x"], ["t"])
    branch = follow_branch(system, "t", [fmpq(-10), fmpq(10)], [-2.0])
    assert branch.complete
    assert_certified_branch(system, branch, max_pieces=6)
    assert_encloses(branch.piece_at(fmpq(2)).box, 1)   # 1 + 1 = 2
    assert_encloses(branch.piece_at(fmpq(10)).box, 2)  # 8 + 2 = 10


def test_budgets():
    branch = follow_branch(CIRCLE, "t", [fmpq(-1, 2), fmpq(1, 2)], [0.866, -0.5], max_pieces=2)
    assert not branch.complete and len(branch.pieces) == 2 and "budget" in branch.reason


# bad input ---------------------------------------------------------------------------------------
def test_bad_input():
    with pytest.raises(InputError):
        follow_branch(CIRCLE, "s", [0, 1], [1.0, 0.0])
    with pytest.raises(InputError):
        follow_branch(CIRCLE, "t", [fmpq(1, 2), fmpq(-1, 2)], [1.0, 0.0])
    with pytest.raises(InputError):
        follow_branch(CIRCLE, "t", [0, 0], [1.0, 0.0])
    with pytest.raises(InputError):
        follow_branch(CIRCLE, "t", [0, 1], [float("nan"), 0.0])
    with pytest.raises(PrecisionError):
        follow_branch(CIRCLE, "t", [0, 1], [1.0, 0.0], prec=MAX_PREC + 1)
    with pytest.raises(SystemError_):
        follow_branch(PolySystem.from_strings(["x - t", "x + t"], ["x"], ["t"]), "t", [0, 1], [0.0])
    two = PolySystem.from_strings(["x - t*s"], ["x"], ["t", "s"])
    with pytest.raises(InputError):
        follow_branch(two, "t", [0, 1], [0.0])


@pytest.mark.parametrize("t_range", [[float("nan"), 1.0], [0.0, float("inf")], [float("-inf"), 0.0]])
def test_non_finite_range_is_an_input_error(t_range):
    """(It once raised ValueError / OverflowError from Fraction instead.)"""
    with pytest.raises(InputError):
        follow_branch(CIRCLE, "t", t_range, [1.0, 0.0])


# random planted branches ---------------------------------------------------------------------------
@settings(max_examples=max(5, settings.default.max_examples // 3))
@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_branch))
def test_a_regular_planted_branch_is_followed_completely_and_exactly(planted):
    """x(t) = base + t * velocity is regular for every t: the chain covers the range, and every piece's
    box holds the exact x(t) at its ends and midpoint."""
    t0, t1 = planted.t_range
    branch = follow_branch(planted.system, "t", [t0, t1], [float(q) for q in planted.root(t0)], seconds=20)
    assert branch.complete, branch.reason
    assert branch.pieces[0].t_lo == t0 and branch.reached == t1
    for a, b in zip(branch.pieces, branch.pieces[1:]):
        assert a.t_hi == b.t_lo
    for piece in branch.pieces:
        for t in (piece.t_lo, (piece.t_lo + piece.t_hi) / 2, piece.t_hi):
            assert_encloses(piece.box, planted.root(t))


# the predicted step --------------------------------------------------------------------------------
def test_the_predicted_step_rarely_fails():
    """The step is predicted from the last try (module docstring): on regular branches few tries fail
    (a fixed x3/2 on success, /2 on failure fails 37% of its tries), and every try is counted."""
    circle = follow_branch(CIRCLE, "t", [fmpq(-9, 10), fmpq(9, 10)], [0.436, -0.9])
    curved = follow_branch(PolySystem.from_strings(["x^3 + x - t", "y^2 + x*y - 1 - t^2/4"], ["x", "y"], ["t"]),
                           "t", [fmpq(-2), fmpq(2)], [-1.0, 1.4])
    for branch in (circle, curved):
        assert branch.complete, branch.reason
        assert len(branch.pieces) <= branch.tries <= 1.25 * len(branch.pieces) + 2


def test_the_step_follows_a_shrinking_limit_towards_a_fold():
    """Towards a fold (a dead centre at t = 1) the passable step shrinks: after two failures at shrinking
    steps the ceiling follows the rate they show (module docstring), so fewer tries fail than with a ceiling
    that only grows after a failure (1.96 and 1.57 tries per piece on these two folds without it)."""
    from kinecert.verify.solve.parametric import _per_piece_rate

    for eqs, start, most in ((["x^2 + t - 1", "y - x*t"], [1.0, 0.0], 1.6), (["x^2 + y^2 - 1", "y - t"], [1.0, 0.0], 1.4)):
        branch = follow_branch(PolySystem.from_strings(eqs, ["x", "y"], ["t"]), "t", [fmpq(0), fmpq(1)], start)
        assert not branch.complete and branch.singularity is not None and branch.reached > fmpq(999, 1000)
        assert branch.tries <= most * len(branch.pieces)
    assert _per_piece_rate(fmpq(1, 2), 1) == fmpq(1, 2) and _per_piece_rate(fmpq(9, 10), 1) == fmpq(57, 64)
    r = _per_piece_rate(fmpq(3, 4), 4)
    assert r ** 4 <= fmpq(3, 4) < (r + fmpq(1, 64)) ** 4


def test_the_step_factor_is_an_exact_multiple_of_a_32nd():
    from kinecert.verify.solve.parametric import THETA_TARGET, _step_factor

    for theta in (0.3, 0.5, 0.7, THETA_TARGET, 0.95, 1.3, 5.0):
        g = _step_factor(theta, 0.01)
        assert g * 32 == int(g * 32) and fmpq(1, 4) <= g <= 2
    assert _step_factor(0.95, 0.01) < 1 < _step_factor(0.6, 0.01)
    assert _step_factor(None, 0.01) == fmpq(1, 2)
    # the secant through the last piece's (h, θ) sets the floor: θ = 0.5 + 10 h here
    assert THETA_TARGET == 0.85 and abs(_step_factor(0.7, 0.02, (0.01, 0.6)) - fmpq(7, 4)) <= fmpq(1, 32)
