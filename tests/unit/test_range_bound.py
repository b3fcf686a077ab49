"""Rigorous range bounding (verify/solve/range_bound.py): enclosures of max and min of a polynomial over a box.

Asserted three ways: the analytic extremum lies in [lo, hi] (containment), hi - lo meets the tolerance
(tightness), and an irrational extremum is strictly bracketed by [lo, hi] against a 100-digit reference.
"""

from __future__ import annotations

import mpmath
import pytest
from flint import fmpq
from hypothesis import given, settings, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.arith.box import Box
from kinecert.verify.errors import InputError, PrecisionError
from kinecert.verify.arith.numbers import parse_number
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.arith.precision import MAX_PREC
from kinecert.verify.solve.range_bound import bound_range
from kinecert.verify.testing import assert_brackets, assert_encloses, assert_tight

IV = mpmath.ctx_iv.MPIntervalContext()
IV.dps = 100

FEW = settings(max_examples=max(5, settings.default.max_examples // 2))


def B(*pairs):
    return Box.from_intervals(pairs)


def poly(text, variables):
    return PolySystem.from_strings([text], variables).equations[0]


def tolerance(result, rtol, atol):
    return max(atol, rtol * abs(result.hi))


def check_witness(p, result):
    value = p(*result.witness) if not p.is_constant() else p.coeffs()[0]
    if result.sense == "max":
        assert value >= result.lo
    else:
        assert value <= result.hi


# min of x(1 - x) is 0 = |hi|: the tolerance is atol alone, so the outward move of the attained value
# must stay below it (it once was 2^-(prec-4) * (|value| + 1) ~ 1.8e-15 > atol = 1e-15)
@pytest.mark.parametrize("sense, exact", [("max", fmpq(1, 4)), ("min", fmpq(0))])
def test_x_one_minus_x(sense, exact):
    p = poly("x*(1 - x)", ["x"])
    rtol, atol = fmpq(1, 10 ** 9), fmpq(1, 10 ** 15)
    result = bound_range(p, ["x"], B((0, 1)), sense=sense, rtol=rtol, atol=atol)
    assert result.converged and result.sense == sense
    assert_encloses((result.lo, result.hi), exact)
    assert_tight((result.lo, result.hi), tolerance(result, rtol, atol))
    assert B((0, 1)).contains_point(result.witness)
    check_witness(p, result)


def test_an_irrational_maximum_is_strictly_bracketed():
    """max of x^3 - x over [-1, 0] is 2 sqrt(3) / 9 at x = -1/sqrt(3)."""
    p = poly("x^3 - x", ["x"])
    rtol = fmpq(1, 10 ** 12)
    result = bound_range(p, ["x"], B((-1, 0)), rtol=rtol)
    assert result.converged
    assert_encloses((result.lo, result.hi), parse_number("2*sqrt(3)/9", "max"))
    assert_brackets((result.lo, result.hi), 2 * IV.sqrt(3) / 9)
    assert_tight((result.lo, result.hi), tolerance(result, rtol, fmpq(1, 10 ** 15)))
    check_witness(p, result)
    low = bound_range(p, ["x"], B((0, 1)), sense="min", rtol=rtol)
    assert_brackets((low.lo, low.hi), -2 * IV.sqrt(3) / 9)


def test_two_variables():
    """x y (1 - x - y) on [0, 1]^2: max 1/27 at (1/3, 1/3); min -1 at (1, 1)."""
    p = poly("x*y*(1 - x - y)", ["x", "y"])
    high = bound_range(p, ["x", "y"], B((0, 1), (0, 1)), rtol=fmpq(1, 10 ** 6), atol=fmpq(1, 10 ** 12))
    assert high.converged
    assert_encloses((high.lo, high.hi), fmpq(1, 27))
    assert_tight((high.lo, high.hi), fmpq(1, 27) / 10 ** 5)
    low = bound_range(p, ["x", "y"], B((0, 1), (0, 1)), sense="min", rtol=fmpq(1, 10 ** 6))
    assert_encloses((low.lo, low.hi), -1)
    check_witness(p, high)
    check_witness(p, low)


def test_a_constant_and_an_exactly_flat_polynomial():
    p = poly("0*x + 5/3", ["x"])
    result = bound_range(p, ["x"], B((-1, 1)))
    assert result.converged
    assert_encloses((result.lo, result.hi), fmpq(5, 3))
    assert_tight((result.lo, result.hi), fmpq(1, 2 ** 45))
    zero = bound_range(poly("x - x", ["x"]), ["x"], B((-1, 1)))
    assert zero.converged
    assert_encloses((zero.lo, zero.hi), 0)
    assert_tight((zero.lo, zero.hi), fmpq(1, 2 ** 45))


def test_a_small_budget_still_gives_valid_bounds():
    p = poly("x^4 - 3*x^2 + x", ["x"])
    result = bound_range(p, ["x"], B((-2, 2)), max_boxes=3)
    assert not result.converged
    # the true maximum is p(2) = 6 on [-2, 2] (p(-2) = 2, interior critical points are lower)
    assert_encloses((result.lo, result.hi), 6)
    check_witness(p, result)


def test_tree_leaves_match_the_box_count():
    result = bound_range(poly("x^2 - y", ["x", "y"]), ["x", "y"], B((-1, 1), (0, 1)), rtol=fmpq(1, 1000))
    splits = sum(1 for node in result.tree if node[0] == "split")
    leaves = sum(1 for node in result.tree if node[0] == "leaf")
    assert leaves == splits + 1 and result.boxes == 2 * splits + 1


def test_bad_input():
    p = poly("x^2", ["x"])
    with pytest.raises(InputError):
        bound_range(p, ["x"], B((0, 1)), sense="mean")
    with pytest.raises(InputError):
        bound_range(p, ["x"], B((0, 1), (0, 1)))
    with pytest.raises(InputError):
        bound_range(poly("y^2", ["y"]), ["x"], B((0, 1)))
    with pytest.raises(PrecisionError):
        bound_range(p, ["x"], B((0, 1)), prec=MAX_PREC + 1)


# properties --------------------------------------------------------------------------------------
@FEW
@given(st.data(), kst.polynomials(["x", "y"], max_degree=4, max_terms=5), kst.boxes(2, bound=3, max_width=2),
       st.sampled_from(["max", "min"]))
def test_random_polynomials_sampled_values_lie_below_the_bound(data, p, box, sense):
    rtol = fmpq(1, 1000)
    result = bound_range(p, ["x", "y"], box, sense=sense, rtol=rtol, atol=fmpq(1, 10 ** 9), max_boxes=400)
    assert result.lo <= result.hi
    system = PolySystem.from_polys([p], ["x", "y"])
    for _ in range(5):
        point = data.draw(kst.points_in(box))
        value = system.evaluate_exact(point)[0]
        if sense == "max":
            assert value <= result.hi  # every value is at most the maximum <= hi
        else:
            assert value >= result.lo
    value = system.evaluate_exact(result.witness)[0]
    assert box.contains_point(result.witness)
    assert (value >= result.lo) if sense == "max" else (value <= result.hi)
    if result.converged:
        assert_tight((result.lo, result.hi), max(fmpq(1, 10 ** 9), rtol * abs(result.hi)))
