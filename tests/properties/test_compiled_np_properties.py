"""Soundness campaign of the compiled midpoint-radius engine (verify/arith/compiled_np.py) on random
systems, boxes and points (strategies in kinecert.verify.strategies):

- F and J enclosures over a box contain Arb's 256-bit values at sampled points of the box, corners included;
- the exact-point F(y) contains the exact rational value (and is tight);
- the batched Krawczyk image contains sampled exact values of the Krawczyk operator, also at
  near-singular points and with arbitrary preconditioners;
- the Rump-style product contains the exact rational interval product;
- certify_root's float path certifies what the independent checker accepts (and Arb confirms).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from flint import arb, fmpq
from hypothesis import assume, given, settings, strategies as st

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify import strategies as kst
from kinecert.verify.arith import compiled_np as C
from kinecert.verify.arith.precision import workprec
from kinecert.verify.solve import krawczyk as K
from kinecert.verify.solve import proofs

F = Fraction
FEW = settings(max_examples=max(5, settings.default.max_examples // 3))


def _fr(q) -> Fraction:
    return F(int(q.p), int(q.q)) if hasattr(q, "p") else F(q)


def inside(m, r, lo, hi) -> bool:
    return F(float(m)) - F(float(r)) <= lo and hi <= F(float(m)) + F(float(r))


def ball_ends(ball):
    mid, rad = ball.mid(), ball.rad()
    man, exp = mid.man_exp()
    c = F(int(man)) * F(2) ** int(exp)
    man, exp = arb(rad).mid().man_exp()
    w = F(int(man)) * F(2) ** int(exp)
    return c - w, c + w


floats = st.floats(-4, 4, allow_nan=False, allow_infinity=False)
radii = st.sampled_from([0.0, 1e-15, 1e-9, 1e-5, 1e-2, 0.5])


@FEW
@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_enclosures_contain_arb_256_at_sampled_points(planted, data):
    system, _, _ = planted
    cs = C.compiled(system)
    n = system.nvars
    mid = np.array([data.draw(floats) for _ in range(n)])
    rad = np.array([data.draw(radii) for _ in range(n)])
    fm, fr = cs.enclose_f(mid[None], rad[None])
    jm, jr = cs.enclose_jacobian(mid[None], rad[None])
    for _ in range(3):
        signs = [data.draw(st.sampled_from([-1, 0, 1])) for _ in range(n)]
        point = [F(float(m)) + s * F(float(r)) for m, r, s in zip(mid, rad, signs)]
        with workprec(256):
            balls = [arb(fmpq(p.numerator, p.denominator)) for p in point]
            values = system.evaluate_arb(balls)
            jac = system.jacobian_arb(balls)
        for i, v in enumerate(values):
            assert inside(fm[0, i], fr[0, i], *ball_ends(v))
        for i in range(n):
            for j in range(n):
                assert inside(jm[0, i, j], jr[0, i, j], *ball_ends(jac[i, j]))


@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_exact_point_values_contain_the_exact_value(planted, data):
    system, (root,), _ = planted
    cs = C.compiled(system)
    y = np.array([float(_fr(v)) + data.draw(st.sampled_from([0.0, 1e-300, 1e-12, 1e-3])) for v in root])
    m, r = cs.f.apply_exact_point(*cs.monomials_exact_point(y[None]))
    exact = [_fr(v) for v in system.evaluate_exact([F(float(t)) for t in y])]
    for i, v in enumerate(exact):
        assert inside(m[0, i], r[0, i], v, v)
        assert float(r[0, i]) <= 2.0 ** -50 * (abs(float(v)) + 1e-250) + 1e-300 or float(r[0, i]) < 1e-13


@FEW
@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_krawczyk_image_contains_sampled_operator_values(planted, data):
    system, (root,), _ = planted
    cs = C.compiled(system)
    n = system.nvars
    near_root = data.draw(st.booleans())
    y = np.array([float(_fr(v)) + (data.draw(floats) * 1e-6 if near_root else data.draw(floats)) for v in root])
    rho = np.array([data.draw(st.sampled_from([1e-12, 1e-6, 1e-2, 1.0])) for _ in range(n)])
    Y = np.array([[data.draw(st.floats(-3, 3)) for _ in range(n)] for _ in range(n)])
    Kimg = cs.krawczyk(y[None], rho[None], Y)
    assume(bool(Kimg.finite()[0]))
    fy = [_fr(v) for v in system.evaluate_exact([F(float(t)) for t in y])]
    for _ in range(2):
        ts = [F(data.draw(st.integers(-4, 4)), 4) for _ in range(n)]
        x = [F(float(v)) + t * F(float(r)) for v, r, t in zip(y, rho, ts)]
        jac = []
        for k in range(n):
            xi = [fmpq(*(F(float(v)) + F(data.draw(st.integers(-4, 4)), 4) * F(float(r))).as_integer_ratio())
                  for v, r in zip(y, rho)]
            jac.append([_fr(d(*xi)) if not d.is_constant() else (_fr(d.coeffs()[0]) if d.coeffs() else F(0))
                        for d in system.jacobian[k]])
        for i in range(n):
            v = F(float(y[i])) - sum(F(float(Y[i, k])) * fy[k] for k in range(n))
            for j in range(n):
                c = (1 if i == j else 0) - sum(F(float(Y[i, k])) * jac[k][j] for k in range(n))
                v += c * (x[j] - F(float(y[j])))
            assert F(float(Kimg.lo[0, i])) <= v <= F(float(Kimg.hi[0, i]))


@given(st.integers(1, 5), st.integers(1, 5), st.integers(0, 2 ** 32 - 1))
def test_point_matrix_product_contains_the_exact_interval_product(p, q, seed):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((p, q)) * 10.0 ** rng.integers(-150, 150, size=(p, q))
    b = rng.standard_normal((q, 2)) * 10.0 ** rng.integers(-150, 150, size=(q, 2))
    beta = np.abs(b) * 10.0 ** rng.integers(-17, 1, size=(q, 2)) * rng.integers(0, 2, size=(q, 2))
    m, r = C.point_matrix_times_interval(a, b, beta)
    for i in range(p):
        for j in range(2):
            ends = [[F(a[i, k]) * (F(b[k, j]) + s * F(beta[k, j])) for s in (-1, 1)] for k in range(q)]
            lo = sum(min(e) for e in ends)
            hi = sum(max(e) for e in ends)
            assert inside(m[i, j], r[i, j], lo, hi)


@FEW
@given(st.integers(1, 4).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_float_certified_roots_pass_the_checker_and_arb(planted, data):
    system, (root,), _ = planted
    scale = data.draw(st.sampled_from([1e-12, 1e-8, 1e-4]))
    hint = [float(_fr(v)) * (1 + scale * data.draw(st.floats(-1, 1))) + scale * data.draw(st.floats(-1, 1))
            for v in root]
    result = K.certify_root(system, hint)
    assert result.certified, result.reason
    doc = proofs.krawczyk_certificate(system, result, None, "PROVED", proofs.provenance())
    report = check_document(seal(doc))
    assert report.valid, report.reasons
    again = K.krawczyk_test(system, result.box, result.point, result.preconditioner, prec=53)
    assert again.status is K.Status.CERTIFIED


@FEW
@given(st.integers(1, 3).flatmap(kst.square_systems_with_singular_root), st.data())
def test_boxes_around_singular_roots_are_never_certified_by_the_float_engine(planted, data):
    system, (root,), _ = planted
    cs = C.compiled(system)
    n = system.nvars
    y = np.array([float(_fr(v)) for v in root])
    rho = np.array([data.draw(st.sampled_from([1e-10, 1e-6, 1e-3]))] * n)
    lo, hi = y - rho, y + rho
    rho_up = np.nextafter(np.maximum(y - lo, hi - y), np.inf)
    Y = np.array([[data.draw(st.floats(-5, 5)) for _ in range(n)] for _ in range(n)])
    Kimg = cs.krawczyk(y[None], rho_up[None], Y)
    assert not Kimg.inside(lo[None], hi[None])[0]


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(st.integers(1, 6).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_campaign_float_certified_roots_pass_the_checker(planted, data):
    """The checker campaign of the float path (``make test-slow``): 300 random systems up to n = 6."""
    test_float_certified_roots_pass_the_checker_and_arb.hypothesis.inner_test(planted, data)


# the array-speed path (issue 11): chunked images, the exchange-free Gauss-Jordan, batch = alone -----
def _arb_samples_inside(system, y, rho, Y, lo_f, hi_f, ts) -> bool:
    """Arb's 256-bit values of the Krawczyk operator y - Y F(y) + (I - Y F'(xi)) (x - y) at sampled
    x and xi of the box <y, rho> (x_j = y_j + t_j rho_j, exact) lie in [lo_f, hi_f]. (Arb's image
    over the whole box is no reference for containment: its ball radii are rounded up to 30 bits,
    so a float image of the same expressions can be tighter than it.)"""
    n = len(y)
    with workprec(256):
        yb = [arb(fmpq(*F(float(v)).as_integer_ratio())) for v in y]
        fy = system.evaluate_arb(yb)
        for tx, txi in ts:
            x = [arb(fmpq(*(F(float(y[j])) + tx[j] * F(float(rho[j]))).as_integer_ratio())) for j in range(n)]
            xi = [arb(fmpq(*(F(float(y[j])) + txi[j] * F(float(rho[j]))).as_integer_ratio())) for j in range(n)]
            jac = system.jacobian_arb(xi)
            for i in range(n):
                v = yb[i] - sum((arb(float(Y[i, k])) * fy[k] for k in range(n)), arb(0))
                for j in range(n):
                    c = (1 if i == j else 0) - sum((arb(float(Y[i, k])) * jac[k, j] for k in range(n)), arb(0))
                    v += c * (x[j] - yb[j])
                a, b = ball_ends(v)
                if not (F(float(lo_f[i])) <= a and b <= F(float(hi_f[i]))):
                    return False
    return True


@FEW
@given(st.integers(1, 4).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_chunked_images_are_the_whole_batch_bit_for_bit_and_contain_arb_256(planted, data):
    """Krawczyk images of a batch computed box by box (chunks of one) equal the whole batch's bits, and each
    contains Arb's 256-bit image of the same operator (near the root, far, near-singular preconditioner)."""
    system, (root,), _ = planted
    cs = C.compiled(system)
    n = system.nvars
    nb = data.draw(st.integers(5, 9))
    scale = data.draw(st.sampled_from([1e-9, 1e-4, 1e-1]))
    y = np.array([[float(_fr(v)) + scale * data.draw(floats) for v in root] for _ in range(nb)])
    rho = np.array([[data.draw(st.sampled_from([1e-12, 1e-7, 1e-3, 0.25])) for _ in range(n)] for _ in range(nb)])
    inv, ok = C.inverse_gauss_jordan_batch(cs.jacobian(y))
    Y = np.where(ok[:, None, None], inv, 1.0)
    if data.draw(st.booleans()):   # a nearly singular preconditioner in one box
        Y[0] = np.outer(Y[0, :, 0], Y[0, 0, :]) + 1e-12 * np.eye(n)
    whole = cs._krawczyk(y, rho, Y, None, None)
    saved = C.CompiledSystem._CHUNK_ELEMENTS
    C.CompiledSystem._CHUNK_ELEMENTS = 1     # chunks of one box
    try:
        chunked = cs.krawczyk(y, rho, Y)
    finally:
        C.CompiledSystem._CHUNK_ELEMENTS = saved
    for field in ("lo", "hi", "mid", "rad"):
        assert getattr(whole, field).tobytes() == getattr(chunked, field).tobytes()
    corners = [F(-1), F(1), F(0), F(1, 2)]
    for b in range(nb):
        if whole.finite()[b]:
            ts = [([data.draw(st.sampled_from(corners)) for _ in range(n)],
                   [data.draw(st.sampled_from(corners)) for _ in range(n)]) for _ in range(2)]
            assert _arb_samples_inside(system, y[b], rho[b], Y[b], whole.lo[b], whole.hi[b], ts)


def _reference_gauss_jordan(a):
    """Gauss-Jordan with physical row exchanges (first row of largest |entry|): the reference bits."""
    n = a.shape[0]
    w = np.zeros((n, 2 * n))
    w[:, :n] = a
    w[np.arange(n), n + np.arange(n)] = 1.0
    with np.errstate(all="ignore"):
        for k in range(n):
            p = k + int(np.abs(w[k:, k]).argmax())
            pivot = float(w[p, k])
            if pivot == 0.0 or not np.isfinite(pivot):
                return None
            if p != k:
                w[[k, p]] = w[[p, k]]
            row = w[k] / pivot
            w = w - w[:, k, None] * row
            w[k] = row
    inv = w[:, n:]
    return inv if np.isfinite(inv).all() else None


@given(st.integers(1, 12), st.integers(0, 2 ** 32 - 1), st.sampled_from(["normal", "ties", "singular", "scaled"]))
def test_gauss_jordan_without_exchanges_has_the_bits_of_the_exchanging_one(n, seed, kind):
    rng = np.random.default_rng(seed)
    if kind == "ties":        # small integers: many equal |pivots|, the tie-break decides
        a = rng.integers(-2, 3, size=(n, n)).astype(float)
    else:
        a = rng.standard_normal((n, n))
    if kind == "singular" and n > 1:
        a[:, -1] = a[:, 0]
    if kind == "scaled":
        a *= 10.0 ** rng.integers(-150, 150, size=(n, 1))
    ref = _reference_gauss_jordan(a)
    one = C.inverse_gauss_jordan(a)
    assert (ref is None) == (one is None)
    if ref is not None:
        assert ref.tobytes() == one.tobytes()
    inv, ok = C.inverse_gauss_jordan_batch(np.stack([a, np.eye(n), a]))
    assert bool(ok[0]) == (one is not None) and ok[1]
    if one is not None:
        assert inv[0].tobytes() == one.tobytes() == inv[2].tobytes()


@FEW
@given(st.integers(1, 4).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_certify_roots_is_certify_root_bit_for_bit_on_random_candidates(planted, data):
    """The vectorised batch takes each candidate's steps exactly (far, near and converged starts)."""
    system, (root,), _ = planted
    starts = [[float(_fr(v)) + data.draw(st.sampled_from([0.0, 1e-9, 1e-5, 1e-2, 0.3])) * data.draw(floats)
               for v in root] for _ in range(data.draw(st.integers(2, 5)))]
    batch = K.certify_roots(system, starts)
    for s, r in zip(starts, batch):
        one = K.certify_root(system, s)
        assert (r.status, r.box, r.enclosure, r.point, r.preconditioner, r.prec) == \
               (one.status, one.box, one.enclosure, one.point, one.preconditioner, one.prec)


@given(st.lists(st.floats(allow_nan=False, allow_infinity=False) | st.sampled_from(
    [0.0, -0.0, 5e-324, -5e-324, 2.0 ** -1022, 1.7976931348623157e308, -2.0 ** 52 - 1, 1 / 3]), min_size=1, max_size=12))
def test_exact_rationals_of_float_arrays_are_the_floats_values(values):
    """The float path's conversion (frexp mantissas times cached powers of 2) gives each float's exact value."""
    out = K._exact_point(np.array(values, dtype=np.float64))
    assert [F(int(q.p), int(q.q)) for q in out] == [F(v) for v in values]


def test_a_non_finite_float_has_no_exact_rational():
    with pytest.raises(ValueError):
        K._exact_point(np.array([1.0, np.inf]))
