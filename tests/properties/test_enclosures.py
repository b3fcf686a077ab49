"""Inclusion, tightness and strict brackets of both evaluation engines over random polynomials and boxes.

Engines: Arb natural form and centred (mean-value) form via PolySystem, and the outward-rounded float64
engine FloatIntervalEvaluator (verify/arith/interval_np.py). The truth: exact rational values at exact sampled
points (cross-checked by an independent 60-digit mpmath evaluation of the exact terms), and 100-digit
mpmath interval references at irrational points.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath
import numpy as np
from flint import fmpq
from hypothesis import example, given, settings, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.arith.arbfun import arb_endpoints
from kinecert.verify.arith.box import Box
from kinecert.verify.arith.interval_np import FloatIntervalEvaluator
from kinecert.verify.arith.numbers import Surd
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.arith.precision import workprec
from kinecert.verify.testing import assert_brackets, assert_encloses

NAMES = ("x", "y", "z")
MP = mpmath.MPContext()
MP.dps = 60
IV = mpmath.ctx_iv.MPIntervalContext()
IV.dps = 100
# irrational points of (0, 1), one per coordinate: sqrt(2) - 1, sqrt(3) - 1, (sqrt(5) - 1) / 2
IRRATIONAL = (Surd.sqrt_of(Fraction(2)) - 1, Surd.sqrt_of(Fraction(3)) - 1,
              (Surd.sqrt_of(Fraction(5)) - 1) * Fraction(1, 2))


@st.composite
def cases(draw, min_width=0, max_width=None):
    """(system of one random polynomial in 1-3 unknowns, a box, [exact points of the box])."""
    n = draw(st.integers(1, 3))
    names = NAMES[:n]
    p = draw(kst.polynomials(names, max_degree=4, max_terms=6))
    box = draw(kst.boxes(n, bound=4, min_width=min_width, max_width=max_width))
    points = draw(st.lists(kst.points_in(box), min_size=1, max_size=4))
    return PolySystem.from_polys([p], names), box, points


def float_enclosure(system: PolySystem, box: Box) -> tuple[Fraction, Fraction]:
    engine = FloatIntervalEvaluator([t.as_pair() for t in system.term_lists], system.nvars)
    lo, hi = box.to_floats()
    out_lo, out_hi = engine.evaluate(np.array([lo]), np.array([hi]))
    return float(out_lo[0, 0]), float(out_hi[0, 0])


def fr(q: fmpq) -> Fraction:
    return Fraction(int(q.p), int(q.q))


def as_interval(pair):
    """A float pair as an exact (lo, hi) of Fractions (assert_encloses refuses bare floats on purpose)."""
    return Fraction(pair[0]), Fraction(pair[1])


def mp_value(system: PolySystem, point) -> mpmath.mpf:
    total = MP.mpf(0)
    for exps, c in system.equations[0].terms():
        term = MP.mpf(int(c.p)) / int(c.q)
        for q, e in zip(point, exps):
            term *= (MP.mpf(int(q.p)) / int(q.q)) ** int(e)
        total += term
    return total


def iv_value(system: PolySystem, xs) -> object:
    total = IV.mpf(0)
    for exps, c in system.equations[0].terms():
        term = IV.mpf(int(c.p)) / int(c.q)
        for x, e in zip(xs, exps):
            term *= x ** int(e)
        total += term
    return total


def iv_surd(s: Surd):
    total = IV.mpf(0)
    for m, c in s.terms.items():
        total += IV.mpf(c.numerator) / c.denominator * IV.sqrt(IV.mpf(m))
    return total


# inclusion ---------------------------------------------------------------------------------------
@given(cases(), st.sampled_from([30, 53, 128]))
@example((PolySystem.from_strings(["x^2 - 2*x + 1"], ["x"]), Box.from_intervals([(0, 2)]),
          [(fmpq(1),), (fmpq(0),), (fmpq(2),)]), 53)
@example((PolySystem.from_strings(["x^6 - y^3 + 1/3"], ["x", "y"]), Box.from_intervals([(-1, 1), (-1, 1)]),
          [(fmpq(0), fmpq(-1)), (fmpq(1), fmpq(1))]), 53)
def test_exact_values_lie_in_every_enclosure(case, prec):
    system, box, points = case
    with workprec(prec):
        balls = box.to_arbs()
        natural = system.evaluate_arb(balls)[0]
        centred_mid = system.evaluate_centred(balls, box.midpoint())[0]
        centred_pt = system.evaluate_centred(balls, points[0])[0]
    floats = as_interval(float_enclosure(system, box))
    for point in points:
        exact = system.evaluate_exact(point)[0]
        # the oracle itself, cross-checked by an independent 60-digit evaluation of the exact terms
        assert abs(mp_value(system, point) - MP.mpf(int(exact.p)) / int(exact.q)) <= MP.mpf(10) ** -50 * (1 + abs(mp_value(system, point)))
        assert_encloses(natural, exact)
        assert_encloses(centred_mid, exact)
        assert_encloses(centred_pt, exact)
        assert_encloses(floats, exact)


@given(cases(min_width=fmpq(1, 10 ** 6)))
def test_the_float_engine_agrees_over_a_batch(case):
    """Evaluating many boxes in one call gives each box the enclosure it gets alone."""
    system, box, _ = case
    boxes = [box] + [Box.from_intervals([(a, a + (b - a) * fmpq(k, 4)) for a, b in box.intervals()])
                     for k in (1, 2, 3)]
    engine = FloatIntervalEvaluator([t.as_pair() for t in system.term_lists], system.nvars)
    lows, highs = zip(*(b.to_floats() for b in boxes))
    out_lo, out_hi = engine.evaluate(np.array(lows), np.array(highs))
    for k, b in enumerate(boxes):
        alone = float_enclosure(system, b)
        assert (out_lo[k, 0], out_hi[k, 0]) == alone
        assert_encloses(as_interval(alone), system.evaluate_exact(b.midpoint())[0])


# strict brackets at irrational points --------------------------------------------------------------
@given(cases(min_width=fmpq(1, 1000)))
def test_enclosures_at_irrational_points_strictly_bracket_a_100_digit_reference(case):
    system, box, _ = case
    if system.equations[0].is_constant():
        return
    n = system.nvars
    surds = [a + (b - a) * IRRATIONAL[i] for i, (a, b) in enumerate(box.intervals())]
    reference = iv_value(system, [iv_surd(s) for s in surds])
    balls = [s.to_arb(53) for s in surds]
    natural = system.evaluate_arb(balls)[0]
    assert_brackets(natural, reference)
    centre = [arb_endpoints(b)[0] for b in balls]  # an exact point of each ball
    assert_brackets(system.evaluate_centred(balls, centre)[0], reference)
    ends = [arb_endpoints(b) for b in balls]
    tiny = Box(tuple(e[0] for e in ends), tuple(e[1] for e in ends))
    assert_brackets(as_interval(float_enclosure(system, tiny)), reference)
    assert n == len(surds)


# tightness ---------------------------------------------------------------------------------------
def first_order_width_bound(system: PolySystem, box: Box) -> tuple[fmpq, fmpq]:
    """(D, S): D bounds the natural interval extension's width to first order,
    D = sum_k |c_k| sum_v e_kv M_v^(e_kv - 1) w_v prod_{u != v} M_u^e_ku  (M = max |end|, w = width),
    from w(A B) <= |A| w(B) + |B| w(A) and w(X^e) <= e M^(e-1) w(X); S = sum_k |c_k| prod_v M_v^e_kv."""
    mags = [max(abs(a), abs(b)) * (1 + fmpq(1, 2 ** 40)) + fmpq(1, 2 ** 60) for a, b in box.intervals()]
    widths = box.widths()
    d, s = fmpq(0), fmpq(0)
    for exps, c in system.equations[0].terms():
        exps = [int(e) for e in exps]
        c = abs(c)
        full = fmpq(1)
        for m, e in zip(mags, exps):
            full *= m ** e
        s += c * full
        for v, e in enumerate(exps):
            if e:
                rest = fmpq(1)
                for u, (m, f) in enumerate(zip(mags, exps)):
                    if u != v:
                        rest *= m ** f
                d += c * e * mags[v] ** (e - 1) * widths[v] * rest
    return d, s


@settings(max_examples=max(10, settings.default.max_examples))
@given(cases(max_width=fmpq(1, 8)))
@example((PolySystem.from_strings(["x^6"], ["x"]), Box.from_intervals([("-1/8", "1/8")]), [(fmpq(0),)]))
@example((PolySystem.from_strings(["x^3*y^2 - 7/3*z"], ["x", "y", "z"]),
          Box.from_intervals([("-1/16", "1/16"), (3, "25/8"), ("1/2", "1/2")]), [(fmpq(0), fmpq(3), fmpq(1, 2))]))
def test_natural_enclosures_are_first_order_tight(case):
    system, box, _ = case
    d, s = first_order_width_bound(system, box)
    lo, hi = arb_endpoints(system.evaluate_arb(box.to_arbs())[0])
    assert hi - lo <= d * (1 + fmpq(1, 2 ** 20)) + (1 + s) / 2 ** 40, (hi - lo, d)
    f_lo, f_hi = as_interval(float_enclosure(system, box))
    assert f_hi - f_lo <= fr(d) * (1 + Fraction(1, 10 ** 9)) + (1 + fr(s)) * Fraction(1, 10 ** 11), (f_hi - f_lo, d)


@given(cases(max_width=0))
def test_point_boxes_give_rounding_width_only(case):
    system, box, _ = case
    _, s = first_order_width_bound(system, box)
    ball = system.evaluate_arb(box.to_arbs())[0]
    lo, hi = arb_endpoints(ball)
    assert hi - lo <= (1 + s) / 2 ** 45
    with workprec(300):
        fine = system.evaluate_arb(box.to_arbs())[0]
    lo, hi = arb_endpoints(fine)
    assert hi - lo <= (1 + s) / 2 ** 290
    f_lo, f_hi = as_interval(float_enclosure(system, box))
    assert f_hi - f_lo <= (1 + fr(s)) * Fraction(1, 10 ** 12)


# the assertion helpers themselves (kinecert.verify.testing) ------------------------------------------
def test_assertion_helpers_pass_and_fail_with_clear_messages():
    import pytest
    from flint import arb

    from kinecert.verify.solve.krawczyk import certify_root
    from kinecert.verify.testing import assert_certified_root, assert_tight

    ball = arb(fmpq(1, 3))
    assert_encloses(ball, fmpq(1, 3))
    assert_encloses(ball, Fraction(1, 3))
    assert_encloses(ball, "1/3")
    assert_encloses((0, 1), "sqrt(1/2)")
    assert_encloses(IV.mpf([0, 1]), mpmath.mpf("0.5"))
    assert_encloses(Box.from_intervals([(0, 1), (2, 3)]), (fmpq(1, 2), 3))
    assert_encloses([arb(1), (0, 2)], (1, 2))
    with pytest.raises(AssertionError, match=r"does not enclose 1/2 .*above the upper end"):
        assert_encloses((0, fmpq(1, 3)), fmpq(1, 2))
    with pytest.raises(AssertionError, match="component 1"):
        assert_encloses(Box.from_intervals([(0, 1), (2, 3)]), (0, 4))
    with pytest.raises(TypeError, match="refusing the float"):
        assert_encloses(ball, 1 / 3)
    with pytest.raises(AssertionError, match="not finite"):
        assert_encloses(arb("inf"), 1)
    assert_encloses(arb("inf"), 1, allow_infinite=True)
    assert_tight((0, fmpq(1, 10)), 0.1)
    with pytest.raises(AssertionError, match="too wide"):
        assert_tight((0, 1), fmpq(1, 2))
    assert_brackets((0, 1), IV.mpf(["0.25", "0.5"]))
    with pytest.raises(AssertionError, match="strictly bracket"):
        assert_brackets((0, 1), 0, fmpq(1, 2))  # touches the lower end: not strict
    system = PolySystem.from_strings(["x^2 - 2"], ["x"])
    assert_certified_root(system, certify_root(system, [1.4]))
    with pytest.raises(AssertionError):
        assert_certified_root(system, Box.from_intervals([(2, 3)]))  # no root in it
    with pytest.raises(AssertionError, match="not a certified root"):
        assert_certified_root(system, certify_root(PolySystem.from_strings(["x^2"], ["x"]), [0.0]))
