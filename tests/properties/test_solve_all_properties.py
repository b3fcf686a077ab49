"""solve_all finds every root of random systems whose roots are all known, and nothing else.

Each result is checked three ways: the count and the enclosures against the exact roots
(testing.assert_all_roots); each certified root by 200-digit Newton inside its Krawczyk box
(testing.assert_certified_root); the whole tree replayed exactly (testing.assert_paving: excluded boxes
have one strict sign of the excluding equation at sampled points and contain no known root).
"""

from __future__ import annotations

from flint import fmpq, fmpq_mat
from hypothesis import given, settings, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.arith.box import Box
from kinecert.verify.solve.branch_and_prune import Budget, solve_all
from kinecert.verify.testing import assert_all_roots, assert_certified_root, assert_paving

FEW = settings(max_examples=max(5, settings.default.max_examples // 2))
BUDGET = Budget(max_boxes=200_000, seconds=30)


def check(planted, newton=True):
    system, roots, domain = planted
    result = solve_all(system, domain, budget=BUDGET)
    assert_all_roots(result, roots)
    assert_paving(system, result, roots)
    if newton:
        for root in result.distinct_roots:
            assert_certified_root(system, root)
    return result


@given(kst.systems_with_all_roots_known(dim=1, max_factors=5))
def test_one_unknown_products_of_linear_factors(planted):
    check(planted)


@given(kst.systems_with_all_roots_known(dim=2, max_factors=3, mix=False))
def test_triangular_systems(planted):
    check(planted)


@FEW
@given(kst.systems_with_all_roots_known(dim=2, max_factors=3))
def test_mixed_systems_with_all_roots_known(planted):
    check(planted)


@FEW
@given(st.integers(1, 4).flatmap(kst.square_systems_with_planted_roots))
def test_planted_root_is_the_only_root_found(planted):
    result = check(planted, newton=False)
    assert result.count == 1


@FEW
@given(kst.systems_with_all_roots_known(dim=1, max_factors=4, margin=fmpq(1, 2 ** 20)))
def test_roots_close_to_the_boundary(planted):
    """Roots strictly inside but within 2^-20 of a face: the count stays exact, or honestly undecided."""
    system, roots, domain = planted
    result = solve_all(system, domain, budget=BUDGET)
    assert_paving(system, result, roots)
    if result.complete:
        assert_all_roots(result, roots)
    else:
        assert result.count is None and result.reason


@FEW
@given(st.integers(1, 2).flatmap(kst.square_systems_with_singular_root))
def test_singular_roots_leave_the_search_incomplete(planted):
    system, (root,), domain = planted
    result = solve_all(system, domain, budget=Budget(max_boxes=3000, seconds=10, min_width=fmpq(1, 2 ** 16)))
    assert not result.complete and result.count is None
    assert not any(r.box.contains_point(root) for r in result.roots)
    assert_paving(system, result, [root])


def jacobian_det(system, point):
    n = system.nvars
    return fmpq_mat(n, n, [d(*point) for row in system.jacobian for d in row]).det()


@given(st.sampled_from([1, 2]).flatmap(lambda dim: kst.systems_with_all_roots_known(dim=dim)))
def test_the_strategy_plants_exact_simple_roots(planted):
    system, roots, domain = planted
    assert len(set(roots)) == len(roots)
    for root in roots:
        assert system.evaluate_exact(root) == [0] * system.nvars
        assert jacobian_det(system, root) != 0          # simple (regular) roots
        assert domain.contains_interior(Box.point(root))
    for i, (lo, hi) in enumerate(domain.intervals()):  # no root on a face, so the count is well defined
        assert all(root[i] not in (lo, hi) for root in roots)
