"""Branch-and-prune (verify/solve/branch_and_prune.py): all roots in a box and a proof there are no others.

Known systems with exactly known roots; the tree of every result is replayed exactly (testing.assert_paving).
Random planted systems are in tests/properties/test_solve_all_properties.py.
"""

from __future__ import annotations

import mpmath
import pytest
from flint import fmpq

from kinecert.verify.arith.box import Box
from kinecert.verify.solve.branch_and_prune import Budget, solve_all
from kinecert.verify.errors import BoxError, InputError, PrecisionError, SystemError_
from kinecert.verify.arith.numbers import parse_number
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.arith.precision import MAX_PREC
from kinecert.verify.testing import (assert_all_roots, assert_brackets, assert_certified_root, assert_encloses,
                                     assert_paving)

IV = mpmath.ctx_iv.MPIntervalContext()
IV.dps = 60


def B(*pairs):
    return Box.from_intervals(pairs)


def S(text):
    return parse_number(text, "root")


def solve(equations, variables, *domain, **budget):
    system = PolySystem.from_strings(equations, variables)
    result = solve_all(system, B(*domain), budget=Budget(**budget) if budget else None)
    return system, result


def test_circle_and_line_two_irrational_roots():
    system, result = solve(["x^2 + y^2 - 1", "x - y"], ["x", "y"], (-2, 2), (-2, 2))
    h = S("sqrt(2)/2")
    assert result.complete and result.count == 2 and result.reason is None
    assert not result.undecided
    for root in result.distinct_roots:
        sign = 1 if root.enclosure.lo[0] > 0 else -1
        assert_encloses(root, (sign * h, sign * h))
        assert root.box.contains(root.enclosure)
        ref = sign * IV.sqrt(2) / 2
        assert_brackets(root, (ref, ref))
        assert_certified_root(system, root)
    assert_paving(system, result)
    a, b = result.distinct_roots
    assert a.enclosure.is_disjoint(b.enclosure)


def test_rational_roots_all_found_and_nothing_else():
    system, result = solve(["(x - 1/3)*(x + 1/2)*(x - 2)", "(y - x)*(y + 1)"], ["x", "y"], (-3, 3), (-3, 3))
    roots = [(x, y) for x in (fmpq(1, 3), fmpq(-1, 2), fmpq(2)) for y in (x, fmpq(-1))]
    assert_all_roots(result, roots)
    assert_paving(system, result, roots)
    for root in result.distinct_roots:
        assert_certified_root(system, root)


def test_no_root_everything_excluded():
    system, result = solve(["x^2 + 1"], ["x"], (-1, 2))
    assert result.complete and result.count == 0 and not result.roots
    assert result.excluded_volume == result.domain.volume()
    assert_paving(system, result)


def test_roots_outside_the_domain_are_not_counted():
    system, result = solve(["x^2 - 4"], ["x"], (0, 3))
    assert_all_roots(result, [(fmpq(2),)])
    system, result = solve(["x^2 - 4"], ["x"], ("-1/2", "3/2"))
    assert_all_roots(result, [])
    assert_paving(system, result, [(fmpq(2),), (fmpq(-2),)])


def test_close_roots_are_separated():
    for gap in (fmpq(1, 1000), fmpq(1, 10 ** 6)):
        system, result = solve([f"(x - 1)*(x - 1 - {gap})"], ["x"], (0, 3))
        roots = [(fmpq(1),), (1 + gap,)]
        assert_all_roots(result, roots)
        assert_paving(system, result, roots)


def test_a_root_close_to_the_boundary_inside():
    system, result = solve(["x^2 - 2"], ["x"], (0, "14143/10000"))
    assert result.complete and result.count == 1
    assert_encloses(result.distinct_roots[0], S("sqrt(2)"))


def test_a_root_on_the_boundary_is_never_miscounted():
    system, result = solve(["x - 1"], ["x"], (1, 2))
    assert result.count in (None, 1)  # honest UNDECIDED is allowed, a wrong count is not
    if result.count is None:
        assert not result.complete and "boundary" in result.reason


def test_a_singular_root_leaves_the_search_incomplete():
    system, result = solve(["x^2"], ["x"], (-1, 2), max_boxes=3000)
    assert not result.complete and result.count is None
    assert result.undecided and any(box.contains_point([0]) for box in result.undecided)
    assert not any(root.box.contains_point([0]) for root in result.roots)
    assert_paving(system, result, [(fmpq(0),)])
    system, result = solve(["x^2 + y^2 - 1", "y - 1"], ["x", "y"], (-2, 2), (-2, 2), max_boxes=3000)
    assert not result.complete and result.count is None
    assert not any(root.box.contains_point([0, 1]) for root in result.roots)


def test_budgets_stop_the_search_honestly():
    system, result = solve(["x^2 + y^2 - 1", "x - y"], ["x", "y"], (-2, 2), (-2, 2), max_boxes=1)
    assert not result.complete and result.count is None and "budget" in result.reason
    assert_paving(system, result)
    _, result = solve(["x^2 + y^2 - 1", "x - y"], ["x", "y"], (-2, 2), (-2, 2), seconds=1e-9)
    assert not result.complete and result.count is None


def test_the_memory_cap_stops_a_search_holding_too_many_boxes():
    """max_held caps the boxes held (processed + queued); the reason names it; the paving stays honest."""
    system = PolySystem.from_strings(["x^2 + y^2 - 1", "x^2 + y^2 - 1"], ["x", "y"])  # a curve of roots
    result = solve_all(system, B((-2, 2), (-2, 2)), budget=Budget(max_boxes=10 ** 6, max_held=500), batch=64)
    assert not result.complete and result.count is None
    assert "memory cap" in result.reason and "max_held = 500" in result.reason
    assert result.reason.endswith("exhausted")  # as every budget's reason (check_robot's precision ladder)
    assert result.boxes < 500
    assert_paving(system, result)
    # derived from max_boxes: max_boxes + one batch
    result = solve_all(system, B((-2, 2), (-2, 2)), budget=Budget(max_boxes=400), batch=64)
    assert "max_held = 464" in result.reason and "max_boxes 400 + one batch of 64" in result.reason
    with pytest.raises(InputError):
        Budget(max_held=0)


@pytest.mark.parametrize("max_boxes", [40, 60, 100, 1000])
def test_the_derived_memory_cap_never_stops_a_search_that_would_finish(max_boxes):
    """A complete search processes every box it queued, the last batch starting below max_boxes: with
    max_held = max_boxes + batch, the searches that finish within max_boxes are the same with or without it."""
    system = PolySystem.from_strings(["x^2 + y^2 - 1", "x - y"], ["x", "y"])
    uncapped = solve_all(system, B((-2, 2), (-2, 2)), budget=Budget(max_boxes=max_boxes, max_held=10 ** 9), batch=8)
    derived = solve_all(system, B((-2, 2), (-2, 2)), budget=Budget(max_boxes=max_boxes), batch=8)
    assert derived.complete == uncapped.complete
    if uncapped.complete:
        assert derived.count == uncapped.count == 2 and derived.tree == uncapped.tree


def test_three_rpr_forward_kinematics_regression_oracle():
    """Planar 3-RPR: base (0,0), (10,0), (3,10); platform (0,0), (4,0), (2,2); squared legs 50, 26, 25.

    Exactly two real poses (issue 2): (5, 5, 0) and about (3.369707132, 6.216516219, -0.8067834380).
    """
    system = PolySystem.from_strings([
        "x^2 + y^2 - 50",
        "(x + 4*c - 10)^2 + (y + 4*s)^2 - 26",
        "(x + 2*c - 2*s - 3)^2 + (y + 2*s + 2*c - 10)^2 - 25",
        "c^2 + s^2 - 1",
    ], ["x", "y", "c", "s"])
    result = solve_all(system, B((-20, 20), (-20, 20), (-2, 2), (-2, 2)), budget=Budget(seconds=60))
    assert result.complete and result.count == 2
    poses = sorted(result.distinct_roots, key=lambda r: r.enclosure.lo[0])
    assert_encloses(poses[1], (5, 5, 1, 0))
    theta = IV.mpf(-0.8067834380)
    x, y, c, s = (float(v) for v in poses[0].enclosure.midpoint())
    assert abs(x - 3.369707132) < 1e-8 and abs(y - 6.216516219) < 1e-8
    assert abs(c - float(IV.cos(theta).mid)) < 1e-9 and abs(s - float(IV.sin(theta).mid)) < 1e-9
    for pose in poses:
        assert_certified_root(system, pose)
    assert_paving(system, result, [(5, 5, 1, 0)])


def test_deterministic():
    system = PolySystem.from_strings(["x^2 + y^2 - 1", "x*y - 1/4"], ["x", "y"])
    first = solve_all(system, B((-2, 2), (-2, 2)))
    second = solve_all(system, B((-2, 2), (-2, 2)))
    assert first.tree == second.tree and first.count == second.count == 4
    assert [r.enclosure for r in first.roots] == [r.enclosure for r in second.roots]


# bad input ---------------------------------------------------------------------------------------
def test_bad_input():
    square = PolySystem.from_strings(["x^2 - 2"], ["x"])
    with pytest.raises(SystemError_):
        solve_all(PolySystem.from_strings(["x - 1", "x + 1"], ["x"]), B((0, 2)))
    with pytest.raises(SystemError_):
        solve_all(PolySystem.from_strings(["x - y"], ["x", "y"]), B((0, 2), (0, 2)))
    with pytest.raises(BoxError):
        solve_all(square, B((0, 2), (0, 2)))
    with pytest.raises(BoxError):
        solve_all(square, B((1, 1)))  # a degenerate domain
    with pytest.raises(BoxError):
        solve_all(square, [(0, 2)])
    with pytest.raises(BoxError):
        B((2, 0))
    with pytest.raises(PrecisionError):
        solve_all(square, B((0, 2)), prec=MAX_PREC + 1)
    for bad in (dict(max_boxes=0), dict(max_boxes=1.5), dict(seconds=0), dict(seconds=float("nan")),
                dict(seconds=float("inf")), dict(seconds=-1)):
        with pytest.raises(InputError):
            Budget(**bad)


# parameters --------------------------------------------------------------------------------------
PARAMETRIC = PolySystem.from_strings(["x^2 - t"], ["x"], ["t"])


def test_a_parameter_box_holds_for_every_parameter():
    """x^2 = t, t in [1, 2]: one root in [0, 3] and two in [-3, 3], for every t at once."""
    params = B((1, 2))
    result = solve_all(PARAMETRIC, B((0, 3)), parameters=params)
    assert result.complete and result.count == 1
    for t in (1, fmpq(3, 2), 2):
        assert_encloses(result.distinct_roots[0], S(f"sqrt({t})"))
    result = solve_all(PARAMETRIC, B((-3, 3)), parameters=params)
    assert result.complete and result.count == 2
    assert sorted(r.enclosure.lo[0] > 0 for r in result.distinct_roots) == [False, True]


def test_a_fold_inside_the_parameter_box_is_never_counted():
    """x^2 = t for t in [-1, 1]: 0, 1 or 2 roots depending on t: no count holds for every t."""
    result = solve_all(PARAMETRIC, B((-2, 2)), parameters=B((-1, 1)), budget=Budget(max_boxes=300, seconds=10))
    assert not result.complete and result.count is None


def test_a_missing_or_superfluous_parameter_box_is_a_clear_input_error():
    with pytest.raises(InputError, match="parameter"):
        solve_all(PARAMETRIC, B((-2, 2)))
    with pytest.raises(InputError, match="parameter"):
        solve_all(PolySystem.from_strings(["x^2 - 2"], ["x"]), B((-2, 2)), parameters=B((1, 2)))
