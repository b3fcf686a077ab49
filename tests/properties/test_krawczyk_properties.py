"""Krawczyk properties over random systems with planted roots (strategies in kinecert.verify.strategies).

- every CERTIFIED result really holds a root (200-digit Newton from its box midpoint converges inside,
  residual < 1e-150) and encloses the planted root, tightly;
- on sub-boxes of a planted system's domain (where the planted root is the only root): CERTIFIED boxes
  contain it, EXCLUDED boxes do not (and their sampled points have non-zero residuals), and the Krawczyk
  image of a box that contains it contains it;
- a box around a singular root is never CERTIFIED; certify_root at a singular root is UNDECIDED;
- NaN / inf approximations are bad input wherever they appear.
"""

from __future__ import annotations

import pytest
from flint import fmpq, fmpq_mat
from hypothesis import given, settings, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.arith.box import Box
from kinecert.verify.errors import InputError
from kinecert.verify.solve.krawczyk import Status, certify_box, certify_root, krawczyk_image, krawczyk_test
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.testing import assert_certified_root, assert_encloses, assert_tight

FEW = settings(max_examples=max(5, settings.default.max_examples // 2))


def jacobian_det(system, point):
    n = system.nvars
    return fmpq_mat(n, n, [d(*point) for row in system.jacobian for d in row]).det()


@given(st.integers(1, 4).flatmap(kst.square_systems_with_planted_roots))
def test_the_planted_root_is_an_exact_regular_root_inside_the_domain(planted):
    system, (root,), domain = planted
    assert system.is_square and system.evaluate_exact(root) == [0] * system.nvars
    assert jacobian_det(system, root) != 0
    assert domain.contains_interior(Box.point(root))


@given(st.integers(1, 4).flatmap(kst.square_systems_with_singular_root))
def test_the_singular_strategy_plants_an_exact_singular_root(planted):
    system, (root,), domain = planted
    assert system.evaluate_exact(root) == [0] * system.nvars
    assert jacobian_det(system, root) == 0
    assert domain.contains_interior(Box.point(root))


def near(root, data, scale=fmpq(1, 10 ** 6)):
    """A float hint near the root: each coordinate moved by a relative amount up to ``scale``."""
    out = []
    for q in root:
        u = data.draw(kst.rationals(max_denominator=1000, min_value=-1, max_value=1))
        out.append(float(q + scale * u * (1 + abs(q))))
    return out


@given(st.integers(1, 4).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_certified_roots_hold_the_planted_root(planted, data):
    system, (root,), domain = planted
    result = certify_root(system, near(root, data))
    assert result.status is Status.CERTIFIED, result.reason  # a regular, well-conditioned root
    assert_encloses(result, root)
    assert_encloses(result.box, root)
    assert result.box.contains(result.enclosure)
    assert_tight(result, fmpq(1, 2 ** 36) * (1 + max(abs(q) for q in root)))
    assert_certified_root(system, result)
    again = krawczyk_test(system, result.box, result.point, result.preconditioner, prec=result.prec)
    assert again.status is Status.CERTIFIED


def check_box(system, root, box):
    """The three exact consequences of the Krawczyk test on a box of a domain whose only root is ``root``."""
    outcome = certify_box(system, box)
    holds = box.contains_point(root)
    if outcome.status is Status.CERTIFIED:
        assert holds, f"{box} certified but the only root {root} of the domain is not in it"
        assert_encloses(outcome.image, root)
    elif outcome.status is Status.EXCLUDED:
        assert not holds, f"{box} excluded but it contains the root {root}"
        assert any(v != 0 for v in system.evaluate_exact(box.midpoint()))
    if holds and outcome.image is not None:
        assert_encloses(outcome.image, root)  # K(X) contains every root in X
        if outcome.contracted is not None:
            assert_encloses(outcome.contracted, root)


@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_roots), st.data())
def test_subboxes_of_the_domain(planted, data):
    system, (root,), domain = planted
    for _ in range(3):
        box = data.draw(kst.boxes_in(domain, min_width=fmpq(1, 2 ** 20)))
        check_box(system, root, box)


def test_a_root_on_a_face_of_the_box():
    system = PolySystem.from_strings(["3*x - y - 1", "x + 4*y - 5/2"], ["x", "y"])
    root = (fmpq(1, 2), fmpq(1, 2))
    for box in (Box.from_intervals([("1/2", 1), (0, 1)]), Box.from_intervals([(0, "1/2"), ("1/4", "3/4")]),
                Box.from_intervals([(0, 1), (0, 1)])):
        check_box(system, root, box)


@FEW
@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_roots), st.data(), st.sampled_from([53, 106]))
def test_the_krawczyk_image_contains_the_root_for_any_point_and_preconditioner(planted, data, prec):
    """Soundness does not depend on the hints: any y in X and any rational Y."""
    system, (root,), domain = planted
    box = data.draw(kst.boxes_in(domain))
    if not box.contains_point(root):
        box = box.hull(Box.point(root))
    n = system.nvars
    y = data.draw(kst.points_in(box))
    precond = [[data.draw(kst.rationals(max_denominator=8, bound=2)) for _ in range(n)] for _ in range(n)]
    image = krawczyk_image(system, box, y, precond, None, prec)
    if all(b.is_finite() for b in image):
        assert_encloses(image, root)
    outcome = krawczyk_test(system, box, y, precond, prec=prec)
    assert outcome.status is not Status.EXCLUDED


@given(st.integers(1, 3).flatmap(kst.square_systems_with_singular_root), st.data())
def test_singular_roots_are_never_certified(planted, data):
    system, (root,), domain = planted
    result = certify_root(system, [float(q) for q in root], max_prec=106)
    assert result.status is Status.UNDECIDED, f"a singular root was certified: {result}"
    exact = certify_root(system, list(root), max_prec=53)
    assert exact.status is Status.UNDECIDED
    for _ in range(2):
        box = data.draw(kst.boxes_in(domain))
        if not box.contains_point(root):
            continue
        assert certify_box(system, box).status is Status.UNDECIDED
        y = data.draw(kst.points_in(box))
        n = system.nvars
        precond = [[data.draw(kst.rationals(max_denominator=4, bound=3)) for _ in range(n)] for _ in range(n)]
        assert krawczyk_test(system, box, y, precond).status is Status.UNDECIDED


@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_roots), st.data(),
       st.sampled_from([float("nan"), float("inf"), float("-inf")]))
def test_non_finite_approximations_are_bad_input(planted, data, bad):
    system, (root,), _ = planted
    approx = [float(q) for q in root]
    approx[data.draw(st.integers(0, len(approx) - 1))] = bad
    with pytest.raises(InputError):
        certify_root(system, approx)


@FEW
@given(st.integers(1, 3).flatmap(kst.square_systems_with_planted_branch), st.data())
def test_parametric_krawczyk_holds_for_every_parameter_of_the_box(planted, data):
    """certify_root with a parameter box T: one box that holds x(t) for every t in T."""
    t0, t1 = planted.t_range
    width = data.draw(kst.rationals(max_denominator=64, min_value=fmpq(1, 64), max_value=fmpq(1, 8)))
    params = Box((t0,), (t0 + width,))
    hint = [float(q) for q in planted.root(t0 + width / 2)]
    result = certify_root(planted.system, hint, parameters=params)
    if not result.certified:  # a wide T may be too much for one Krawczyk box: honest UNDECIDED is fine
        assert result.box is None and result.reason
        return
    for t in (t0, t0 + width / 3, t0 + width):
        assert_encloses(result.box, planted.root(t))
        assert_encloses(result, planted.root(t))
