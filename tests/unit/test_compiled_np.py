"""The compiled midpoint-radius float engine (verify/arith/compiled_np.py): each documented bound
(B1)-(B5) against exact rationals, enclosures against Arb at 256 bits, the Krawczyk image against
sampled exact values, determinism across batch sizes, and the round-to-nearest guard.

Property-based versions over random systems live in tests/properties/test_compiled_np_properties.py.
"""

from __future__ import annotations

import random
from fractions import Fraction

import numpy as np
import pytest
from flint import arb, fmpq

from kinecert.verify.arith import compiled_np as C
from kinecert.verify.arith.fpmode import _LIBM, is_round_to_nearest
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.arith.precision import workprec
from kinecert.verify.errors import BoxError

F = Fraction


def contains(m, r, exact) -> bool:
    return F(float(m)) - F(float(r)) <= exact <= F(float(m)) + F(float(r))


def interval_product(a, b_lo, b_hi):
    return min(a * b_lo, a * b_hi), max(a * b_lo, a * b_hi)


def arb_contains(m, r, ball) -> bool:
    """The float interval <m, r> contains the whole Arb ball."""
    lo = F(float(m)) - F(float(r))
    hi = F(float(m)) + F(float(r))
    mid, rad = ball.mid(), ball.rad()
    man, exp = mid.man_exp()
    c = F(int(man)) * F(2) ** int(exp)
    man, exp = arb(rad).mid().man_exp()
    w = F(int(man)) * F(2) ** int(exp)
    return lo <= c - w and c + w <= hi


EXTREME = [0.0, 1.0, -1.0, 1e-310, -3e-320, 2.0 ** -1000, 1e300, -7.5e295, 1 / 3, -2 / 7, 12345.678,
           2.0 ** 52 + 1, 5e-324]


# (B1), (B2), (B5): scalar bounds --------------------------------------------------------------------
def test_up_bound_covers_a_chain_of_roundings():
    rng = random.Random(5)
    for _ in range(300):
        xs = [rng.choice([rng.random(), rng.random() * 1e-300, rng.random() * 1e200, 0.0]) for _ in range(6)]
        computed = 0.0
        for x in xs:
            computed = computed + x * 1.1
        exact = sum(F(x) * F(1.1) for x in xs)
        assert F(float(C.up_bound(np.float64(computed), 12, 6))) >= exact


def test_midrad_product_encloses_every_product_of_the_intervals():
    rng = random.Random(11)
    for _ in range(400):
        a, b = rng.choice(EXTREME), rng.choice(EXTREME)
        alpha, beta = abs(rng.choice(EXTREME)) * rng.random(), abs(rng.choice(EXTREME)) * rng.random()
        with np.errstate(all="ignore"):
            c, r = C.midrad_mul(np.array([a]), np.array([alpha]), np.array([b]), np.array([beta]))
        c, r = c[0], r[0]
        if not (np.isfinite(c) and np.isfinite(r)):
            continue
        for x in (F(a) - F(alpha), F(a), F(a) + F(alpha)):
            for y in (F(b) - F(beta), F(b), F(b) + F(beta)):
                assert contains(c, r, x * y)


def test_two_product_is_exact():
    rng = random.Random(3)
    values = [rng.uniform(-1e6, 1e6) for _ in range(200)] + [1 / 3, 2.0 ** 60 + 3, -1e-200, 7e250]
    a = np.array(values)
    b = np.array(values[::-1])
    p, e = C.two_product(a, b)
    for x, y, pp, ee in zip(a, b, p, e):
        assert F(float(pp)) + F(float(ee)) == F(float(x)) * F(float(y))


# (B3): the Rump-style product against exact rational products ------------------------------------
@pytest.mark.parametrize("seed", range(4))
def test_point_matrix_times_interval_matrix_contains_the_exact_products(seed):
    rng = np.random.default_rng(seed)
    p, q, s = 4, 7, 3
    scale = 10.0 ** rng.integers(-200, 200, size=(p, q))
    a = rng.standard_normal((p, q)) * scale
    b = rng.standard_normal((q, s)) * 10.0 ** rng.integers(-100, 100, size=(q, s))
    beta = np.abs(b) * rng.random((q, s)) * 10.0 ** rng.integers(-20, 0, size=(q, s))
    m, r = C.point_matrix_times_interval(a, b, beta)
    for i in range(p):
        for j in range(s):
            lo = sum(interval_product(F(a[i, k]), F(b[k, j]) - F(beta[k, j]), F(b[k, j]) + F(beta[k, j]))[0]
                     for k in range(q))
            hi = sum(interval_product(F(a[i, k]), F(b[k, j]) - F(beta[k, j]), F(b[k, j]) + F(beta[k, j]))[1]
                     for k in range(q))
            assert contains(m[i, j], r[i, j], lo) and contains(m[i, j], r[i, j], hi)


def test_point_matrix_product_under_heavy_cancellation_and_point_inputs():
    """Sums that cancel to (almost) nothing: the rounding of the midpoint must still be covered."""
    a = np.array([[1.0, 1.0, 1.0, 1.0]])
    b = np.array([[1e16], [1.0], [-1e16], [1.0 / 3]])
    m, r = C.point_matrix_times_interval(a, b, np.zeros_like(b))
    exact = F(1e16) + 1 - F(1e16) + F(1.0 / 3)
    assert contains(m[0, 0], r[0, 0], exact)
    assert float(r[0, 0]) < 1e2   # of the order of gamma_4 * 2e16, not wider


def test_batched_products_equal_the_single_ones_bit_for_bit():
    rng = np.random.default_rng(9)
    a = rng.standard_normal((5, 6, 6))
    b = rng.standard_normal((5, 6, 2))
    beta = np.abs(rng.standard_normal((5, 6, 2))) * 1e-9
    m, r = C.point_matrix_times_interval(a, b, beta)
    for k in range(5):
        mk, rk = C.point_matrix_times_interval(a[k], b[k], beta[k])
        assert m[k].tobytes() == mk.tobytes() and r[k].tobytes() == rk.tobytes()


# enclosures of systems against Arb at 256 bits -----------------------------------------------------
DENSE = PolySystem.from_strings(
    ["x^3 - 2*x*y*z + 1/3*y^2 - 5", "x*y - z^4 + 7/10", "x^2 + y^2 + z^2 - 3*x - 1/7"], ["x", "y", "z"])
PARAM = PolySystem.from_strings(["x^2 + t*y - 1", "x*y - t^2"], ["x", "y"], ["t"])


def arb_values(system, point):
    with workprec(256):
        return system.evaluate_arb([arb(fmpq(F(v).numerator, F(v).denominator)) for v in point])


def arb_jacobian(system, point):
    with workprec(256):
        jac = system.jacobian_arb([arb(fmpq(F(v).numerator, F(v).denominator)) for v in point])
        return [jac[i, j] for i in range(system.neqs) for j in range(system.nvars)]


@pytest.mark.parametrize("system", [DENSE, PARAM], ids=["dense-cubic-quartic", "parametric"])
def test_enclosures_contain_arb_values_at_sampled_points(system):
    cs = C.compiled(system)
    rng = np.random.default_rng(1)
    nn = len(system.names)
    for _ in range(6):
        mid = rng.uniform(-2, 2, size=(3, nn))
        rad = 10.0 ** rng.uniform(-12, -1, size=(3, nn))
        fm, fr = cs.enclose_f(mid, rad)
        jm, jr = cs.enclose_jacobian(mid, rad)
        for b in range(3):
            corners = [mid[b] + rad[b] * rng.choice([-1.0, 1.0], size=nn) for _ in range(3)]
            for point in corners + [mid[b], mid[b] + rad[b] * rng.uniform(-1, 1, size=nn)]:
                # points strictly inside the float box [mid - rad, mid + rad] (exactly)
                exact = [min(max(F(float(v)), F(float(m)) - F(float(r))), F(float(m)) + F(float(r)))
                         for v, m, r in zip(point, mid[b], rad[b])]
                for i, ball in enumerate(arb_values(system, exact)):
                    assert arb_contains(fm[b, i], fr[b, i], ball)
                for k, ball in enumerate(arb_jacobian(system, exact)):
                    assert arb_contains(jm[b].reshape(-1)[k], jr[b].reshape(-1)[k], ball)


def test_exact_point_evaluation_is_tight_and_contains_the_exact_value():
    cs = C.compiled(DENSE)
    rng = np.random.default_rng(4)
    x = rng.uniform(-3, 3, size=(20, 3))
    m, r = cs.f.apply_exact_point(*cs.monomials_exact_point(x))
    for b in range(20):
        exact = [F(int(v.p), int(v.q)) for v in DENSE.evaluate_exact([F(float(t)) for t in x[b]])]
        for i in range(3):
            assert contains(m[b, i], r[b, i], exact[i])
            assert float(r[b, i]) <= 4 * 2.0 ** -53 * abs(float(exact[i])) + 1e-28   # u |F|, not u sum |terms|


def test_evaluation_near_a_root_cancels_to_the_residual():
    """At a float next to a root, F is tiny though its terms are not: the exact-point path sees it."""
    system = PolySystem.from_strings(["x^2 - 2"], ["x"])
    cs = C.compiled(system)
    y = np.array([[2.0 ** 0.5]])
    m, r = cs.f.apply_exact_point(*cs.monomials_exact_point(y))
    exact = F(2.0 ** 0.5) ** 2 - 2
    assert contains(m[0, 0], r[0, 0], exact) and float(r[0, 0]) < 1e-30


# the Krawczyk image --------------------------------------------------------------------------------
def sampled_krawczyk(system, y, rho, Y, rng, params=()):
    """Exact K values y - Y F(y) + (I - Y J') (x - y): x in <y, rho>, J' entries at independent points."""
    n = system.nvars
    x = [F(float(v)) + F(float(r)) * F(int(rng.integers(-4, 5)), 4) for v, r in zip(y, rho)]
    fy = system.evaluate_exact([F(float(v)) for v in y], list(params))
    fy = [F(int(v.p), int(v.q)) for v in fy]
    jac = [[None] * n for _ in range(n)]
    for k in range(n):
        for j in range(n):
            xi = [F(float(v)) + F(float(r)) * F(int(rng.integers(-4, 5)), 4) for v, r in zip(y, rho)]
            d = system.jacobian[k][j]
            val = d(*[fmpq(t.numerator, t.denominator) for t in xi + list(params)]) if not d.is_constant() \
                else (d.coeffs()[0] if d.coeffs() else 0)
            jac[k][j] = F(int(fmpq(val).p), int(fmpq(val).q))
    Yf = [[F(float(v)) for v in row] for row in Y]
    out = []
    for i in range(n):
        v = F(float(y[i])) - sum(Yf[i][k] * fy[k] for k in range(n))
        for j in range(n):
            c = (1 if i == j else 0) - sum(Yf[i][k] * jac[k][j] for k in range(n))
            v += c * (x[j] - F(float(y[j])))
        out.append(v)
    return out


@pytest.mark.parametrize("seed", range(3))
def test_krawczyk_image_contains_sampled_exact_values(seed):
    rng = np.random.default_rng(seed)
    cs = C.compiled(DENSE)
    y = rng.uniform(-2, 2, size=3)
    rho = 10.0 ** rng.uniform(-9, -2, size=3)
    jac = cs.jacobian(y[None])[0]
    Y = np.linalg.inv(jac) * (1 + 1e-3 * rng.standard_normal((3, 3)))   # any matrix is allowed
    K = cs.krawczyk(y[None], rho[None], Y)
    for _ in range(8):
        for i, v in enumerate(sampled_krawczyk(DENSE, y, rho, Y, rng)):
            assert F(float(K.lo[0, i])) <= v <= F(float(K.hi[0, i]))


def test_krawczyk_image_contains_the_arb_image_at_256_bits():
    from kinecert.verify.arith.box import Box
    from kinecert.verify.solve.krawczyk import krawczyk_image

    cs = C.compiled(DENSE)
    rng = np.random.default_rng(7)
    y = rng.uniform(-2, 2, size=3)
    rho = np.full(3, 1e-6)
    Y = np.linalg.inv(cs.jacobian(y[None])[0])
    lo, hi = y - rho, y + rho   # exact here: rho a power of 2 is not needed, Fractions are exact
    box = Box(tuple(fmpq(*float(v).as_integer_ratio()) for v in lo), tuple(fmpq(*float(v).as_integer_ratio())
                                                                             for v in hi))
    rho_up = np.nextafter(np.maximum(y - lo, hi - y), np.inf)
    K = cs.krawczyk(y[None], rho_up[None], Y)
    balls = krawczyk_image(DENSE, box, [fmpq(*float(v).as_integer_ratio()) for v in y],
                           [[fmpq(*float(v).as_integer_ratio()) for v in row] for row in Y], None, 256)
    image = Box.from_arbs(balls)
    for i in range(3):
        assert F(float(K.lo[0, i])) <= F(int(image.lo[i].p), int(image.lo[i].q))
        assert F(int(image.hi[i].p), int(image.hi[i].q)) <= F(float(K.hi[0, i]))
        # and not much wider: midpoint-radius of the same expressions
        assert float(K.hi[0, i] - K.lo[0, i]) <= 2 * float(image.hi[i] - image.lo[i]) + 1e-12


def test_two_roots_in_one_box_are_never_certified():
    """(x - a)(x - b) with a, b 1e-9 apart, a box holding both: K(X) cannot lie inside X."""
    a, b = F(1), F(1) + F(1, 10 ** 9)
    system = PolySystem.from_strings([f"x^2 - ({a + b})*x + {a * b}"], ["x"])
    cs = C.compiled(system)
    for y0 in (1.0, 1.0 + 5e-10, 1.0 + 1e-9):
        for r in (2e-9, 1e-8, 1e-6):
            for pre in (1 / (2 * y0 - 2 - 1e-9), -1e9, 1e9, 3.0):
                K = cs.krawczyk(np.array([[y0]]), np.array([[r]]), np.array([[pre]]))
                assert not (K.lo[0, 0] > y0 - r and K.hi[0, 0] < y0 + r)


def test_non_finite_input_gives_an_unbounded_image():
    cs = C.compiled(DENSE)
    K = cs.krawczyk(np.array([[1e300, 1.0, 1.0]]), np.array([[1.0, 1.0, 1.0]]), np.eye(3))
    assert not K.finite()[0] and np.isinf(K.lo[0]).all()


def test_shapes_are_checked():
    cs = C.compiled(DENSE)
    with pytest.raises(BoxError):
        cs.krawczyk(np.zeros((1, 2)), np.zeros((1, 2)), np.eye(3))
    with pytest.raises(BoxError):
        cs.krawczyk(np.zeros((1, 3)), np.zeros((1, 3)), np.eye(2))
    with pytest.raises(BoxError):
        cs.enclose_f(np.zeros((1, 3)), -np.ones((1, 3)))


def test_batched_krawczyk_equals_single_bit_for_bit():
    cs = C.compiled(DENSE)
    rng = np.random.default_rng(2)
    y = rng.uniform(-2, 2, size=(6, 3))
    rho = 10.0 ** rng.uniform(-10, -3, size=(6, 3))
    Y = rng.standard_normal((6, 3, 3))
    K = cs.krawczyk(y, rho, Y)
    for b in range(6):
        one = cs.krawczyk(y[b:b + 1], rho[b:b + 1], Y[b])
        assert one.lo.tobytes() == K.lo[b:b + 1].tobytes() and one.hi.tobytes() == K.hi[b:b + 1].tobytes()


@pytest.mark.skipif(_LIBM is None, reason="no C library to switch the rounding mode")
def test_the_engine_runs_in_round_to_nearest_whatever_the_caller_set():
    cs = C.compiled(DENSE)
    y = np.array([[1.1, 0.3, -0.7]])
    rho = np.full((1, 3), 1e-7)
    Y = np.linalg.inv(cs.jacobian(y)[0])
    before = cs.krawczyk(y, rho, Y)
    saved = _LIBM.fegetround()
    _LIBM.fesetround(0x800)   # FE_UPWARD on x86-64
    try:
        if is_round_to_nearest():
            pytest.skip("this platform's FE_UPWARD constant differs")
        after = cs.krawczyk(y, rho, Y)
    finally:
        _LIBM.fesetround(saved)
    assert before.lo.tobytes() == after.lo.tobytes() and before.hi.tobytes() == after.hi.tobytes()


# the reproducible Gauss-Jordan inverse (a hint) -------------------------------------------------------
def test_gauss_jordan_inverse_is_a_good_hint_and_refuses_singular_matrices():
    rng = np.random.default_rng(8)
    for n in (1, 3, 8, 20):
        a = rng.standard_normal((n, n)) + n * np.eye(n)
        inv = C.inverse_gauss_jordan(a)
        exact = [[sum(F(a[i, k]) * F(inv[k, j]) for k in range(n)) - (i == j) for j in range(n)] for i in range(n)]
        assert max(abs(v) for row in exact for v in row) < 1e-13
        assert C.inverse_gauss_jordan(a).tobytes() == inv.tobytes()
    assert C.inverse_gauss_jordan(np.array([[1.0, 2.0], [2.0, 4.0]])) is None
    assert C.inverse_gauss_jordan(np.array([[np.nan, 0.0], [0.0, 1.0]])) is None
    # row exchanges: a zero leading entry
    inv = C.inverse_gauss_jordan(np.array([[0.0, 1.0], [1.0, 0.0]]))
    assert inv.tolist() == [[0.0, 1.0], [1.0, 0.0]]


def test_krawczyk_image_over_a_parameter_box_contains_every_parameter_value():
    cs = C.compiled(PARAM)
    rng = np.random.default_rng(12)
    y = np.array([0.9, 0.12])
    rho = np.array([1e-4, 1e-4])
    pm, pr = np.array([0.3]), np.array([1e-3])
    Y = np.linalg.inv(cs.jacobian(np.concatenate([y, pm])[None])[0])
    K = cs.krawczyk(y[None], rho[None], Y, pm, pr)
    for _ in range(6):
        t = F(float(pm[0])) + F(float(pr[0])) * F(int(rng.integers(-4, 5)), 4)
        for i, v in enumerate(sampled_krawczyk(PARAM, y, rho, Y, rng, params=[t])):
            assert F(float(K.lo[0, i])) <= v <= F(float(K.hi[0, i]))


def test_the_inexact_coefficients_columns_alone_give_the_same_bits_and_contain_the_exact_value():
    """(B5) with few inexact coefficients among many terms takes their extra terms on those columns
    only: the same bits as over every column, and the exact F(y) inside."""
    n = 6
    names = [f"x{i}" for i in range(n)]
    eqs = [" + ".join(f"{(i + j + k) % 5 - 2}/4*x{j}*x{k}" for j in range(n) for k in range(j, n))
           + f" + {i + 1}/3*x{i} - {2 * i + 1}/7" for i in range(n)]
    system = PolySystem.from_strings(eqs, names)
    cs = C.compiled(system)
    assert cs.f.sub is not None and not cs.f.exact
    rng = np.random.default_rng(5)
    y = rng.uniform(-2, 2, size=(4, n))
    with np.errstate(all="ignore"):
        m, r = cs.f.apply_exact_point(*cs.monomials_exact_point(y))
        sub, cs.f.sub = cs.f.sub, None
        try:
            m_all, r_all = cs.f.apply_exact_point(*cs.monomials_exact_point(y))
        finally:
            cs.f.sub = sub
    assert m.tobytes() == m_all.tobytes() and r.tobytes() == r_all.tobytes()
    for b in range(4):
        exact = system.evaluate_exact([F(float(v)) for v in y[b]])
        for i, v in enumerate(exact):
            assert contains(m[b, i], r[b, i], F(int(v.p), int(v.q)))
