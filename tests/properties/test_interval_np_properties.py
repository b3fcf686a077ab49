"""Random polynomials and boxes: float enclosures contain exact rational values and the exact range
of the natural interval extension, and are only a few ulps wider than the latter."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from flint import fmpq
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from kinecert.verify.arith.interval_np import FloatIntervalEvaluator, exclude_mask

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def systems(draw, max_exponent=4):
    """(polys, nvars): polys as (exponents, Fraction coefficients); half the coefficients fmpq."""
    nvars = draw(st.integers(1, 3))
    polys = []
    for _ in range(draw(st.integers(1, 3))):
        nterms = draw(st.integers(0, 6))
        exps = [tuple(draw(st.integers(0, max_exponent)) for _ in range(nvars)) for _ in range(nterms)]
        coefs = [Fraction(draw(st.integers(-60, 60)), draw(st.integers(1, 12))) for _ in range(nterms)]
        polys.append((exps, coefs))
    return polys, nvars


def as_flint(polys):
    return [(e, [fmpq(c.numerator, c.denominator) if k % 2 else c for k, c in enumerate(cs)])
            for e, cs in polys]


def boxes(nvars, elements, nboxes=st.integers(1, 5)):
    """(lo, hi) float arrays of shape (nboxes, nvars), lo <= hi."""
    def build(pairs):
        lo = np.array([[min(a, b) for a, b in box] for box in pairs], dtype=np.float64)
        hi = np.array([[max(a, b) for a, b in box] for box in pairs], dtype=np.float64)
        return lo, hi
    pair = st.tuples(elements, elements)
    return nboxes.flatmap(lambda n: st.lists(st.lists(pair, min_size=nvars, max_size=nvars),
                                             min_size=n, max_size=n)).map(build)


moderate = st.one_of(st.floats(-100, 100, allow_nan=False, allow_subnormal=False),
                     st.integers(-8, 8).map(lambda k: k / 4), st.just(0.0))


def exact_value(poly, point):
    exps, coefs = poly
    total = Fraction(0)
    for e, c in zip(exps, coefs):
        term = Fraction(c)
        for x, k in zip(point, e):
            term *= Fraction(x) ** k
        total += term
    return total


def points_in(lo, hi, fractions):
    """Float points of the box [lo, hi]: its corners' mix and interior points (exact as rationals)."""
    pts = [lo, hi]
    for t in fractions:
        pts.append(np.clip(lo + t * (hi - lo), lo, hi))
    return pts


def ipow(a, b, k):
    """Exact [a, b] ** k."""
    if k == 0:
        return Fraction(1), Fraction(1)
    if k % 2 == 0 and a < 0 < b:
        return Fraction(0), max(a ** k, b ** k)
    return min(a ** k, b ** k), max(a ** k, b ** k)


def imul(x, y):
    p = [x[0] * y[0], x[0] * y[1], x[1] * y[0], x[1] * y[1]]
    return min(p), max(p)


def natural_extension(poly, box_lo, box_hi):
    """Exact range of the natural interval extension (exact rational interval arithmetic), and the
    sum of the term enclosures' magnitudes (the scale of the float rounding errors)."""
    lo = hi = Fraction(0)
    scale = Fraction(0)
    combined = {}
    for e, c in zip(*poly):
        combined[e] = combined.get(e, Fraction(0)) + Fraction(c)
    for e, c in combined.items():
        if c == 0:
            continue
        term = (c, c)
        for a, b, k in zip(box_lo, box_hi, e):
            term = imul(term, ipow(Fraction(a), Fraction(b), k))
        lo, hi = lo + term[0], hi + term[1]
        scale += max(abs(term[0]), abs(term[1]))
    return lo, hi, scale


@SETTINGS
@given(systems().flatmap(lambda s: st.tuples(st.just(s), boxes(s[1], moderate),
                                            st.lists(st.floats(0, 1), min_size=1, max_size=4))))
@example(case=(([([(2,)], [Fraction(1)])], 1), (np.array([[-1.0]]), np.array([[2.0]])), [0.5]))
@example(case=(([([(3,), (0,)], [Fraction(-1, 3), Fraction(1, 7)])], 1),
               (np.array([[0.0]]), np.array([[0.0]])), [0.0]))
def test_exact_values_at_points_lie_in_the_enclosures(case):
    (polys, nvars), box, fractions = case
    lo, hi = box
    out_lo, out_hi = FloatIntervalEvaluator(as_flint(polys), nvars).evaluate(lo, hi)
    assert out_lo.shape == (len(lo), len(polys))
    for i in range(len(lo)):
        for x in points_in(lo[i], hi[i], fractions):
            for p, poly in enumerate(polys):
                assert Fraction(out_lo[i, p]) <= exact_value(poly, x) <= Fraction(out_hi[i, p])


@SETTINGS
@given(systems().flatmap(lambda s: st.tuples(st.just(s), boxes(s[1], moderate))))
def test_enclosures_contain_the_exact_natural_extension_and_are_tight(case):
    (polys, nvars), (lo, hi) = case
    out_lo, out_hi = FloatIntervalEvaluator(as_flint(polys), nvars).evaluate(lo, hi)
    for i in range(len(lo)):
        for p, poly in enumerate(polys):
            n_lo, n_hi, scale = natural_extension(poly, lo[i], hi[i])
            f_lo, f_hi = Fraction(out_lo[i, p]), Fraction(out_hi[i, p])
            assert f_lo <= n_lo and n_hi <= f_hi
            # a few ulps per operation, relative to the terms' size (plus underflow's absolute ulp)
            tol = scale * Fraction(1, 2 ** 44) + Fraction(1, 2 ** 1000)
            assert n_lo - f_lo <= tol and f_hi - n_hi <= tol


wide = st.one_of(st.floats(allow_nan=False), st.sampled_from([np.inf, -np.inf, 1e300, -1e300, 0.0]))


@SETTINGS
@given(systems().flatmap(lambda s: st.tuples(st.just(s), boxes(s[1], wide),
                                            st.lists(st.floats(0, 1), min_size=1, max_size=3))))
def test_infinite_or_huge_boxes_give_sound_bounds_never_nan(case):
    (polys, nvars), (lo, hi), fractions = case
    out_lo, out_hi = FloatIntervalEvaluator(as_flint(polys), nvars).evaluate(lo, hi)
    assert not np.isnan(out_lo).any() and not np.isnan(out_hi).any()
    assert (out_lo <= out_hi).all()
    with np.errstate(all="ignore"):
        for i in range(len(lo)):
            for x in points_in(lo[i], hi[i], fractions):
                if not np.isfinite(x).all():
                    continue
                for p, poly in enumerate(polys):
                    value = exact_value(poly, x)
                    assert out_lo[i, p] == -np.inf or Fraction(out_lo[i, p]) <= value
                    assert out_hi[i, p] == np.inf or value <= Fraction(out_hi[i, p])


@SETTINGS
@given(st.integers(1, 3).flatmap(lambda n: st.tuples(st.just(n), boxes(n, moderate, st.just(1)),
                                                     st.floats(0, 1), st.integers(0, 2))))
def test_a_box_around_a_root_is_never_excluded(case):
    # p = prod_v (x_v - r_v) + (x_0 - r_0)^2 * q vanishes at the float point r inside the box
    nvars, (lo, hi), t, extra = case
    r = np.clip(lo[0] + t * (hi[0] - lo[0]), lo[0], hi[0])
    exps, coefs = [tuple([0] * nvars)], [Fraction(0)]
    for v in range(nvars):  # expand sum_v (x_v - r_v) * x_v^extra
        e = [0] * nvars
        e[v] = extra + 1
        exps.append(tuple(e))
        coefs.append(Fraction(1))
        e = [0] * nvars
        e[v] = extra
        exps.append(tuple(e))
        coefs.append(-Fraction(r[v]))
    poly = (exps, coefs)
    assert exact_value(poly, r) == 0
    ev = FloatIntervalEvaluator(as_flint([poly]), nvars)
    assert not exclude_mask(ev, lo, hi)[0]
