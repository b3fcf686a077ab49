"""Boxes with exact rational endpoints (verify/arith/box.py): construction, bad input, set operations, text."""

from __future__ import annotations

from fractions import Fraction

import pytest
from flint import arb, fmpq
from hypothesis import example, given, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.arith.box import Box
from kinecert.verify.errors import BoxError, InputError
from kinecert.verify.arith.precision import workprec
from kinecert.verify.testing import assert_encloses

B = Box.from_intervals


# construction and bad input ----------------------------------------------------------------------
def test_from_intervals_reads_every_exact_kind():
    box = B([(0, "1/3"), (Fraction(-1, 2), fmpq(5, 4)), (0.5, 2), ("-7", " 1e-3 ")])
    assert box.lo == (fmpq(0), fmpq(-1, 2), fmpq(1, 2), fmpq(-7))
    assert box.hi == (fmpq(1, 3), fmpq(5, 4), fmpq(2), fmpq(1, 1000))
    assert box.dim == len(box) == 4
    assert B([(0.1, 1)]).lo[0] == fmpq(3602879701896397, 36028797018963968)  # a float means its binary value


@pytest.mark.parametrize("intervals, field", [
    ([(float("nan"), 1)], "box[0][0]"),
    ([(0, float("inf"))], "box[0][1]"),
    ([(float("-inf"), 0)], "box[0][0]"),
    ([(0, 1), (2, 1)], "box[1]"),            # inverted
    ([("1/0", 1)], "box[0][0]"),
    ([("abc", 1)], "box[0][0]"),
    ([("nan", 1)], "box[0][0]"),
    ([(0, "inf")], "box[0][1]"),
    ([(True, 1)], "box[0][0]"),
    ([(None, 1)], "box[0][0]"),
    ([(0, 1, 2)], "box[0]"),
    ([], "box"),
])
def test_bad_boxes_raise_box_error_naming_the_field(intervals, field):
    with pytest.raises(BoxError) as err:
        B(intervals)
    assert isinstance(err.value, InputError)
    assert err.value.field == field


def test_direct_construction_checks_types_and_order():
    with pytest.raises(BoxError):
        Box((fmpq(0),), (fmpq(0), fmpq(1)))
    with pytest.raises(BoxError):
        Box((0,), (1,))  # ints, not fmpq
    with pytest.raises(BoxError):
        Box((fmpq(1),), (fmpq(0),))
    Box((fmpq(1),), (fmpq(1),))  # a point is a box


def test_dimension_mismatch_is_an_error_not_a_silent_truncation():
    a, b = B([(0, 1), (5, 6)]), B([(0, 1)])
    for op in (a.contains, a.contains_interior, a.overlaps, a.intersection, a.hull, a.is_disjoint):
        with pytest.raises(BoxError):
            op(b)
    with pytest.raises(BoxError):
        a.contains_point([fmpq(1, 2)])
    with pytest.raises(BoxError):
        a.contains_point([fmpq(1, 2), float("nan")])


def test_queries():
    box = B([(0, 2), ("-1/2", "1/2"), (3, 3)])
    assert box.widths() == [2, 1, 0]
    assert box.width() == 2
    assert box.midpoint() == (1, 0, 3)
    assert box.volume() == 0
    assert box.widest() == 0
    assert B([(0, 1), (0, 1)]).widest() == 0  # ties go to the first component
    assert box.contains_point([0, fmpq(1, 2), 3])
    assert not box.contains_point([0, fmpq(1, 2), fmpq(3) + fmpq(1, 10 ** 30)])
    assert str(B([(0, "1/3")])) == "[0, 1/3]"


def test_split_and_bisect():
    box = B([(0, 1), (0, 4)])
    left, right = box.bisect()
    assert left == B([(0, 1), (0, 2)]) and right == B([(0, 1), (2, 4)])
    left, right = box.split(0, fmpq(1, 3))
    assert left.hi[0] == right.lo[0] == fmpq(1, 3)
    for at in (0, 1, fmpq(-1), fmpq(3, 2)):
        with pytest.raises(BoxError):
            box.split(0, at)
    with pytest.raises(BoxError):
        B([(1, 1)]).bisect()


def test_intersection_hull_interior():
    a, b = B([(0, 2), (0, 2)]), B([(1, 3), (2, 5)])
    assert a.intersection(b) == B([(1, 2), (2, 2)])  # touching faces intersect (closed boxes)
    assert a.intersection(B([(3, 4), (0, 1)])) is None
    assert a.hull(b) == B([(0, 3), (0, 5)])
    assert a.contains_interior(B([("1/2", 1), ("1/2", "3/2")]))
    assert not a.contains_interior(B([(0, 1), ("1/2", "3/2")]))  # touches the boundary
    assert a.contains(B([(0, 1), ("1/2", "3/2")]))
    assert not a.contains_interior(a)


def test_text_round_trip_examples():
    box = B([("-1/3", "22/7"), (0, 0), ("123456789123456789/1024", "123456789123456790/1024")])
    assert box.to_text() == [["-1/3", "22/7"], ["0", "0"],
                             ["123456789123456789/1024", "61728394561728395/512"]]
    assert Box.from_text(box.to_text()) == box


# properties --------------------------------------------------------------------------------------
@given(kst.boxes(3))
@example(B([(0, 0), (1, 1), (-1, -1)]))
@example(B([("-1/3", "1/3"), (0, 10), (-10, 10)]))
def test_text_round_trip_is_exact(box):
    assert Box.from_text(box.to_text()) == box
    assert Box.from_text([[str(a), str(b)] for a, b in box.intervals()]) == box


@given(kst.boxes(3, min_width=fmpq(1, 1000)), st.data())
def test_split_covers_exactly(box, data):
    dim = data.draw(st.integers(0, 2))
    u = data.draw(kst.rationals(max_denominator=97, min_value=fmpq(1, 97), max_value=fmpq(96, 97)))
    at = box.lo[dim] + (box.hi[dim] - box.lo[dim]) * u
    left, right = box.split(dim, at)
    assert box.contains(left) and box.contains(right)
    assert left.hull(right) == box
    assert left.volume() + right.volume() == box.volume()
    face = left.intersection(right)
    assert face is not None and face.widths()[dim] == 0
    point = data.draw(kst.points_in(box))
    assert left.contains_point(point) or right.contains_point(point)


@given(kst.boxes(2, bound=4), kst.boxes(2, bound=4), st.data())
def test_intersection_and_hull_are_set_operations(a, b, data):
    inter = a.intersection(b)
    assert (inter is None) == a.is_disjoint(b) == (not b.overlaps(a))
    hull = a.hull(b)
    assert hull == b.hull(a) and hull.contains(a) and hull.contains(b)
    for box in (a, b):
        point = data.draw(kst.points_in(box))
        assert hull.contains_point(point)
        if inter is not None and inter.contains_point(point):
            assert a.contains_point(point) and b.contains_point(point)
    if inter is not None:
        assert inter == b.intersection(a)
        assert a.contains(inter) and b.contains(inter)
        assert inter.contains_point(data.draw(kst.points_in(inter)))


@given(kst.boxes(2), st.data())
def test_contains_interior_means_strict(box, data):
    inner = data.draw(kst.boxes_in(box))
    assert box.contains(inner)
    strictly = all(a < c and d < b for a, b, c, d in zip(box.lo, box.hi, inner.lo, inner.hi))
    assert box.contains_interior(inner) == strictly
    if box.contains_interior(inner):
        assert box.contains(inner) and inner != box


@given(kst.boxes(3), kst.rationals(max_denominator=16, min_value=0, max_value=2),
       kst.rationals(max_denominator=1024, min_value=0, max_value=1))
def test_inflate_contains(box, rel, absolute):
    big = box.inflate(rel, absolute)
    assert big.contains(box)
    if absolute > 0:
        assert big.contains_interior(box)


@given(kst.boxes(3, max_denominator=10 ** 9), st.integers(2, 80))
def test_round_out_contains_with_short_dyadic_endpoints(box, bits):
    rounded = box.round_out(bits)
    assert rounded.contains(box)
    for q in rounded.lo + rounded.hi:
        den = int(q.q)
        assert den & (den - 1) == 0, f"{q} is not dyadic"
        odd = int(abs(q.p))
        while odd and odd % 2 == 0:
            odd //= 2
        assert odd.bit_length() <= bits + 1, f"{q} has more than {bits} + 1 significant bits"
    for q, r in zip(box.lo + box.hi, rounded.lo + rounded.hi):
        assert abs(q - r) <= abs(q) / 2 ** (bits - 2) or q == r


@given(kst.boxes(3, max_denominator=10 ** 6), st.sampled_from([20, 53, 200]))
def test_ball_and_float_conversions_round_outward(box, prec):
    with workprec(prec):
        balls = box.to_arbs()
    for ball, (a, b) in zip(balls, box.intervals()):
        assert_encloses(ball, a)
        assert_encloses(ball, b)
    assert Box.from_arbs(balls).contains(box)
    lo, hi = box.to_floats()
    for f, q in zip(lo, box.lo):
        assert Fraction(f) <= Fraction(int(q.p), int(q.q))
    for f, q in zip(hi, box.hi):
        assert Fraction(f) >= Fraction(int(q.p), int(q.q))


@given(kst.boxes(2), st.data())
def test_points_and_midpoint_lie_inside(box, data):
    assert box.contains_point(box.midpoint())
    assert box.contains_point(data.draw(kst.points_in(box)))
    assert box.contains(Box.point(box.midpoint()))


def test_from_arbs_of_non_finite_ball_is_refused():
    with pytest.raises(ValueError):
        Box.from_arbs([arb("inf")])
