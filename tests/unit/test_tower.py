"""verify/arith/tower.py and verify/linkages/construction.py: ring identities, the norm, conjugates, the dyad formulas."""

from __future__ import annotations

from fractions import Fraction

import pytest
from flint import acb, fmpq, fmpq_mpoly_ctx
from hypothesis import given
from hypothesis import strategies as st

from kinecert.verify.linkages.construction import Step, realize
from kinecert.verify.arith.tower import Tower

CTX = fmpq_mpoly_ctx.get(("tau",), "lex")
TAU = CTX.gens()[0]
small = st.fractions(min_value=-5, max_value=5, max_denominator=7)


def tower2():
    T = Tower(CTX)
    w1 = T.adjoin(T.lift(1 + TAU * TAU))                      # w1² = 1 + τ²
    w2 = T.adjoin(T.add(T.const(3), T.mul(w1, T.lift(TAU))))   # w2² = 3 + τ w1
    return T, w1, w2


def value(T, e, t, signs=(1, 1)):
    return T.evaluate(e, [fmpq(t.numerator, t.denominator)], T.conjugate_roots([fmpq(t.numerator, t.denominator)], signs))


@given(small, small, small, small)
def test_products_reduce_consistently_with_any_roots(p, q, r, t):
    T, w1, w2 = tower2()
    a = T.add(T.add(T.const(fmpq(p.numerator, p.denominator)), w1), T.mul(w2, T.lift(TAU)))
    b = T.add(T.const(fmpq(q.numerator, q.denominator)), T.mul(w1, w2))
    for signs in ((1, 1), (-1, 1), (1, -1), (-1, -1)):
        lhs = value(T, T.mul(a, b), t, signs)
        rhs = value(T, a, t, signs) * value(T, b, t, signs)
        assert (lhs - rhs).contains(0)


@given(small, small)
def test_norm_is_the_product_of_the_conjugates(p, t):
    T, w1, w2 = tower2()
    e = T.add(T.add(T.const(fmpq(p.numerator, p.denominator)), T.mul(w1, T.lift(TAU))), w2)
    n = T.norm(e)
    assert set(n) <= {0}
    prod = acb(1)
    for signs in ((1, 1), (-1, 1), (1, -1), (-1, -1)):
        prod *= value(T, e, t, signs)
    assert (value(T, n, t) - prod).contains(0)


def test_norm_of_a_plus_b_w():
    T = Tower(CTX)
    w = T.adjoin(T.lift(TAU + 2))
    a, b = T.lift(TAU), T.lift(3 * TAU - 1)
    assert T.norm(T.add(a, T.mul(b, w))) == T.lift(TAU * TAU - (3 * TAU - 1) ** 2 * (TAU + 2))


def test_conjugation_and_radicand_automorphisms():
    T, w1, w2 = tower2()
    assert not T.fixes_radicands(1)       # w1 -> -w1 changes R_2 = 3 + τ w1
    assert T.fixes_radicands(2)
    e = T.mul(w1, w2)
    assert T.conjugate(e, 3) == e and T.conjugate(e, 1) == T.scale(e, -1)


def test_adjoin_refuses_a_radicand_above_the_tower():
    T, w1, w2 = tower2()
    with pytest.raises(ValueError):
        T.adjoin({8: T.ctx.constant(1)})


@given(st.fractions(min_value=-3, max_value=3, max_denominator=9))
def test_dyad_and_slide_points_have_the_stated_distances(t):
    F = Fraction
    steps = [Step("O", "fixed", {"value": [F(0), F(0)]}), Step("Q", "fixed", {"value": [F(1), F(0)]}),
             Step("C", "crank", {"pivot": "Q", "radius": F(2)}),
             Step("A", "dyad", {"from": ["O", "C"], "d1sq": F(9), "d2sq": F(4), "sign": 1}),
             Step("B", "dyad", {"from": ["O", "C"], "d1sq": F(9), "d2sq": F(4), "sign": -1, "root": 1}),
             Step("E", "affine", {"from": ["A", "C"], "coef": [F(1, 2), F(1, 3)]}),
             Step("S", "slide", {"from": "E", "line": [F(0), F(1), F(-5)], "dsq": F(100), "sign": 1})]
    T = Tower(CTX)
    pts = realize(steps, T, TAU)
    q = fmpq(t.numerator, t.denominator)
    roots = T.conjugate_roots([q], [1, 1])
    if any(not (T.evaluate(r, [q], roots[:j]).real > 0) for j, r in enumerate(T.radicands)):
        return   # not assembled at this τ
    P = {n: tuple(T.evaluate(c, [q], roots) for c in pts[n]) for n in pts}
    xy = {n: (p[0] / p[2], p[1] / p[2]) for n, p in P.items()}

    def d2(u, v):
        return (xy[u][0] - xy[v][0]) ** 2 + (xy[u][1] - xy[v][1]) ** 2

    assert (d2("A", "O") - 9).contains(0) and (d2("A", "C") - 4).contains(0)
    assert (d2("B", "O") - 9).contains(0) and (d2("B", "C") - 4).contains(0)
    assert (d2("C", "Q") - 4).contains(0)
    assert (xy["S"][1] - 5).contains(0) and (d2("S", "E") - 100).contains(0)
    assert not (d2("A", "B")).contains(0)    # opposite sides
