"""The float64 outward-rounding evaluator on hand cases: containment, tightness, infinities, errors."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from flint import fmpq, fmpz

from kinecert.verify.arith import interval_np
from kinecert.verify.errors import BoxError, InputError, NumberError, SystemError_
from kinecert.verify.arith.interval_np import FloatIntervalEvaluator, exclude_mask, outward_float_bounds

DBL_MAX = np.finfo(np.float64).max


def one(polys, nvars, lo, hi):
    """Enclosures over one box, as two 1-D arrays (one entry per polynomial)."""
    out_lo, out_hi = FloatIntervalEvaluator(polys, nvars).evaluate([lo], [hi])
    return out_lo[0], out_hi[0]


def ulps(a, b):
    """How many floats lie between a and b (a <= b)."""
    return int(np.abs(np.float64(b).view(np.int64) - np.float64(a).view(np.int64)))


def test_square_of_an_interval_containing_zero_has_lower_end_zero():
    lo, hi = one([([(2,)], [fmpq(1)])], 1, [-1.0], [2.0])
    assert lo[0] == 0.0 and not math.copysign(1.0, lo[0]) < 0
    assert 4.0 <= hi[0] and ulps(4.0, hi[0]) <= 2


@pytest.mark.parametrize("k, lo, hi, exact", [
    (2, -3.0, -2.0, (4, 9)),
    (2, 2.0, 3.0, (4, 9)),
    (3, -2.0, -1.0, (-8, -1)),
    (3, -1.0, 2.0, (-1, 8)),
    (4, -2.0, 1.0, (0, 16)),
    (5, -1.5, 0.5, (Fraction(-243, 32), Fraction(1, 32))),
])
def test_interval_powers_are_tight_enclosures(k, lo, hi, exact):
    out_lo, out_hi = one([([(k,)], [1])], 1, [lo], [hi])
    assert Fraction(out_lo[0]) <= exact[0] and exact[1] <= Fraction(out_hi[0])
    assert ulps(float(exact[0]), out_lo[0]) <= 2 * k and ulps(float(exact[1]), out_hi[0]) <= 2 * k


def test_product_of_two_variables():
    out_lo, out_hi = one([([(1, 1)], [fmpq(1)])], 2, [1.0, -3.0], [2.0, -1.0])
    assert out_lo[0] <= -6.0 <= -1.0 <= out_hi[0]
    assert ulps(out_lo[0], -6.0) <= 1 and ulps(-1.0, out_hi[0]) <= 1


def test_unit_coefficients_are_exact():
    out_lo, out_hi = one([([(1,)], [fmpq(-1)]), ([(1,)], [fmpz(1)])], 1, [1.0], [2.0])
    assert (out_lo[0], out_hi[0]) == (-2.0, -1.0)
    assert (out_lo[1], out_hi[1]) == (1.0, 2.0)


def test_constant_one_third_is_bracketed_by_adjacent_floats():
    out_lo, out_hi = one([([(0,)], [fmpq(1, 3)])], 1, [0.0], [1.0])
    assert Fraction(out_lo[0]) < Fraction(1, 3) < Fraction(out_hi[0])
    assert np.nextafter(out_lo[0], np.inf) == out_hi[0]


def test_float_coefficients_and_constants_stay_points():
    out_lo, out_hi = one([([(0,)], [fmpq(3, 4)])], 1, [0.0], [1.0])
    assert out_lo[0] == out_hi[0] == 0.75


def test_repeated_exponents_are_combined_exactly():
    # x + x - 2x is the zero polynomial; 1/3 x + 2/3 x is x (a unit coefficient: exact)
    polys = [([(1,), (1,), (1,)], [1, 1, -2]), ([(1,), (1,)], [fmpq(1, 3), fmpq(2, 3)])]
    out_lo, out_hi = one(polys, 1, [1.0], [2.0])
    assert (out_lo[0], out_hi[0]) == (0.0, 0.0)
    assert (out_lo[1], out_hi[1]) == (1.0, 2.0)


def test_zero_polynomial_and_no_polynomials():
    out_lo, out_hi = one([([], [])], 2, [0.0, 0.0], [1.0, 1.0])
    assert (out_lo[0], out_hi[0]) == (0.0, 0.0)
    out_lo, out_hi = FloatIntervalEvaluator([], 2).evaluate(np.zeros((3, 2)), np.ones((3, 2)))
    assert out_lo.shape == out_hi.shape == (3, 0)


def test_constants_only_and_no_variables():
    out_lo, out_hi = FloatIntervalEvaluator([([()], [fmpq(-1, 3)])], 0).evaluate(
        np.zeros((2, 0)), np.zeros((2, 0)))
    assert out_lo.shape == (2, 1)
    assert np.all(Fraction(out_lo[0, 0]) < Fraction(-1, 3)) and Fraction(-1, 3) < Fraction(out_hi[0, 0])


def test_no_boxes():
    out_lo, out_hi = FloatIntervalEvaluator([([(2,)], [1])], 1).evaluate(np.zeros((0, 1)), np.zeros((0, 1)))
    assert out_lo.shape == out_hi.shape == (0, 1)


def test_infinite_boxes_give_infinite_bounds_never_nan():
    polys = [([(2, 0), (0, 1)], [1, -1]),  # x^2 - y
             ([(1, 1)], [fmpq(1, 3)]),  # x y / 3
             ([(3, 0)], [1])]  # x^3
    ev = FloatIntervalEvaluator(polys, 2)
    lo = np.array([[-np.inf, 0.0], [0.0, -np.inf], [1.0, 1.0], [-np.inf, -np.inf]])
    hi = np.array([[np.inf, 1.0], [0.0, np.inf], [np.inf, 2.0], [np.inf, np.inf]])
    out_lo, out_hi = ev.evaluate(lo, hi)
    assert not np.isnan(out_lo).any() and not np.isnan(out_hi).any()
    assert out_lo[0, 0] <= -1.0 and out_hi[0, 0] == np.inf  # x^2 - y, x unbounded
    assert out_lo[1, 1] <= 0.0 <= out_hi[1, 1]  # 0 * [-inf, inf]: 0 lies in it
    assert out_lo[2, 2] <= 1.0 and out_hi[2, 2] == np.inf  # x^3 on [1, inf]
    assert out_lo[3, 2] == -np.inf and out_hi[3, 2] == np.inf


def test_nan_endpoints_read_as_unbounded():
    ev = FloatIntervalEvaluator([([(1,)], [1]), ([(2,)], [1])], 1)
    out_lo, out_hi = ev.evaluate([[np.nan]], [[1.0]])
    assert out_lo[0, 0] == -np.inf and out_hi[0, 0] >= 1.0
    assert out_lo[0, 1] <= 0.0 and out_hi[0, 1] == np.inf


def test_overflow_gives_infinite_upper_end_and_a_valid_lower_end():
    out_lo, out_hi = one([([(2,)], [1]), ([(3,)], [-1])], 1, [1e200], [1e201])
    assert out_hi[0] == np.inf and Fraction(out_lo[0]) <= Fraction(1e200) ** 2
    assert out_lo[1] == -np.inf and Fraction(out_hi[1]) >= -Fraction(1e200) ** 3


def test_huge_and_tiny_coefficients():
    big, tiny = fmpq(10) ** 400, fmpq(1, 10 ** 400)
    out_lo, out_hi = one([([(0,)], [big]), ([(1,)], [tiny]), ([(1,)], [-big])], 1, [1.0], [2.0])
    assert out_lo[0] == DBL_MAX and out_hi[0] == np.inf
    assert out_lo[1] <= 0.0 < out_hi[1] <= 1e-300
    assert out_lo[2] == -np.inf and out_hi[2] < -1e308


def test_exclude_mask():
    polys = [([(2, 0), (0, 0)], [1, 1]),  # x^2 + 1 > 0 everywhere
             ([(1, 0), (0, 0)], [1, -5])]  # x - 5
    ev = FloatIntervalEvaluator(polys, 2)
    mask = exclude_mask(ev, [[-1.0, 0.0], [0.0, 0.0]], [[1.0, 1.0], [6.0, 1.0]])
    assert mask.tolist() == [True, True]
    ev = FloatIntervalEvaluator([([(1, 0)], [1]), ([(0, 1)], [1])], 2)  # x, y
    lo = [[-1.0, -1.0], [-1.0, 0.5], [-1.0, -np.inf], [0.0, 0.0]]
    hi = [[1.0, 1.0], [1.0, 2.0], [1.0, np.inf], [0.0, 0.0]]
    assert exclude_mask(ev, lo, hi).tolist() == [False, True, False, False]


def test_many_boxes_agree_with_one_at_a_time():
    rng = np.random.default_rng(7)
    polys = [([(1, 2, 0), (0, 1, 1), (3, 0, 0), (0, 0, 0)], [fmpq(1, 3), -2, fmpq(5, 7), fmpq(-1, 10)]),
             ([(2, 0, 0), (0, 2, 0), (0, 0, 2), (0, 0, 0)], [1, 1, 1, -1])]
    ev = FloatIntervalEvaluator(polys, 3)
    ev.chunk = 512
    centre = rng.uniform(-2, 2, (1500, 3))
    width = rng.uniform(0, 0.5, (1500, 3))
    lo, hi = centre - width, centre + width
    out_lo, out_hi = ev.evaluate(lo, hi)
    for i in (0, 511, 512, 1499):
        single_lo, single_hi = ev.evaluate(lo[i:i + 1], hi[i:i + 1])
        assert np.array_equal(single_lo[0], out_lo[i]) and np.array_equal(single_hi[0], out_hi[i])


@pytest.mark.parametrize("direction", [np.inf, -np.inf])
def test_fast_next_up_matches_numpy_nextafter_bit_for_bit(direction):
    specials = [0.0, -0.0, np.inf, -np.inf, 5e-324, -5e-324, DBL_MAX, -DBL_MAX, 1.0, -1.0,
                2.2250738585072014e-308, -2.2250738585072014e-308, 2.225073858507201e-308]
    rng = np.random.default_rng(3)
    x = np.concatenate([specials, rng.standard_normal(2000) * 10.0 ** rng.integers(-320, 300, 2000)])
    if direction > 0:
        got = interval_np._next_up(x.copy(), np.empty_like(x))
    else:
        got = -interval_np._next_up(-x, np.empty_like(x))
    with np.errstate(over="ignore"):
        want = np.nextafter(x, direction)
    assert np.array_equal(got.view(np.int64), want.view(np.int64))
    nan = interval_np._next_up(np.array([np.nan, -np.nan]), np.empty(2))
    assert np.isnan(nan).all()


def test_outward_float_bounds():
    assert outward_float_bounds(fmpq(1, 2), Fraction(3, 4)) == (0.5, 0.75)
    a, b = outward_float_bounds(fmpq(1, 3), fmpq(1, 3))
    assert Fraction(a) < Fraction(1, 3) < Fraction(b) and np.nextafter(a, np.inf) == b
    a, b = outward_float_bounds(Fraction(-1, 10), Fraction(1, 10))
    assert Fraction(a) < Fraction(-1, 10) and Fraction(1, 10) < Fraction(b)
    assert outward_float_bounds(fmpq(10) ** 400, fmpq(10) ** 400) == (DBL_MAX, np.inf)
    assert outward_float_bounds(-fmpq(10) ** 400, -fmpq(10) ** 400) == (-np.inf, -DBL_MAX)
    a, b = outward_float_bounds(fmpq(1, 10 ** 400), fmpq(1, 10 ** 400))
    assert a == 0.0 and b == 5e-324
    assert outward_float_bounds(3, fmpz(5)) == (3.0, 5.0)


def test_bad_input_raises_the_input_error_hierarchy():
    with pytest.raises(SystemError_, match=r"polynomials\[0\]\.exponents\[1\]"):
        FloatIntervalEvaluator([([(1, 0), (1,)], [1, 1])], 2)
    with pytest.raises(SystemError_, match="exponents"):
        FloatIntervalEvaluator([([(-1,)], [1])], 1)
    with pytest.raises(SystemError_, match="2 exponent tuples but 1 coefficients"):
        FloatIntervalEvaluator([([(1,), (2,)], [1])], 1)
    with pytest.raises(NumberError, match="coefficients"):
        FloatIntervalEvaluator([([(1,)], [float("inf")])], 1)
    with pytest.raises(NumberError):
        outward_float_bounds("1/3", 1)
    ev = FloatIntervalEvaluator([([(1,)], [1])], 1)
    with pytest.raises(BoxError, match="shape"):
        ev.evaluate(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(BoxError, match="inverted"):
        ev.evaluate([[1.0]], [[0.0]])
    assert issubclass(BoxError, InputError) and issubclass(InputError, ValueError)
