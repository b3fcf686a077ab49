"""search/lm.py and search/polyeval.py: the batched evaluator, batched Levenberg–Marquardt, deflation;
search/multistart.py on the engine. Plain tolerances: search/ is untrusted floats."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
from flint import fmpq
from hypothesis import given, settings
from hypothesis import strategies as st

from kinecert.verify.arith.box import Box
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.search.lm import ROOT, LMOptions, deflated_search, lm_batch
from kinecert.search.multistart import multistart
from kinecert.search.polyeval import BatchedSystem

SYSTEM = PolySystem.from_strings(["x^3*y - 2*x*y^2 + 1/3", "x^2 + y^2 - 4", "x*y*z - z^2 + 7/5*x"], ["x", "y", "z"])


@given(st.lists(st.fractions(-3, 3, max_denominator=50), min_size=9, max_size=9))
@settings(max_examples=10)
def test_the_batched_evaluator_matches_the_exact_polynomials(values):
    pts = [values[0:3], values[3:6], values[6:9]]
    F, J = BatchedSystem(SYSTEM).evaluate(np.array([[float(v) for v in p] for p in pts]))
    for s, p in enumerate(pts):
        p = [fmpq(v.numerator, v.denominator) for v in p]
        exact = SYSTEM.evaluate_exact(p)
        jac = [[d(*p) for d in row] for row in SYSTEM.jacobian]
        for i in range(3):
            assert F[s, i] == pytest.approx(float(exact[i]), rel=1e-12, abs=1e-12)
            for j in range(3):
                assert J[s, i, j] == pytest.approx(float(jac[i][j]), rel=1e-12, abs=1e-12)


def test_lm_converges_on_every_row_at_once():
    system = PolySystem.from_strings(["x^2 + y^2 - 4", "x - y"], ["x", "y"])
    X0 = np.array([[1.0, 2.0], [-3.0, -0.5], [0.3, 0.1], [5.0, 4.0]])
    out = lm_batch(BatchedSystem(system).evaluate, X0)
    assert list(out.status) == [ROOT] * 4
    for x in out.x:
        assert abs(abs(x[0]) - 2 ** 0.5) < 1e-10 and abs(x[0] - x[1]) < 1e-10


def test_an_over_determined_system_ends_stationary_with_its_least_squares_residual():
    system = PolySystem.from_strings(["x - 1", "x - 2"], ["x"])
    out = lm_batch(BatchedSystem(system).evaluate, np.array([[0.0], [10.0]]))
    assert all(s != ROOT for s in out.status)
    assert np.allclose(out.x[:, 0], 1.5) and np.allclose(out.residual, 0.5)


CUBIC = PolySystem.from_strings(["x^3 - 6*x^2 + 11*x - 6"], ["x"])   # roots 1, 2, 3


def test_deflation_sends_the_same_start_to_a_new_root_each_round():
    ev = BatchedSystem(CUBIC).evaluate
    X0 = np.full((3, 1), 0.5)   # one start per round, the same start three times
    found, counts = deflated_search(ev, X0, LMOptions(batch=1, radius=0.5))
    assert sorted(round(float(f.x[0]), 9) for f in found) == [1.0, 2.0, 3.0]
    assert counts["repeated"] == 0
    plain, counts = deflated_search(ev, X0, LMOptions(batch=1, radius=0.5, deflate=False))
    assert len(plain) == 1 and counts["repeated"] == 2     # without deflation: the same root three times


GRID = PolySystem.from_strings(["x^3 - x", "y^3 - 4*y"], ["x", "y"])   # nine roots


@given(st.integers(0, 2 ** 32 - 1), st.integers(6, 30))
@settings(max_examples=5)
def test_deflation_never_returns_a_duplicate(seed, batch):
    X0 = np.random.default_rng(seed).uniform(-3, 3, (30, 2))
    found, _ = deflated_search(BatchedSystem(GRID).evaluate, X0, LMOptions(batch=batch, iterations=40))
    roots = {(x, y) for x in (-1, 0, 1) for y in (-2, 0, 2)}
    for f in found:
        assert min(max(abs(f.x[0] - a), abs(f.x[1] - b)) for a, b in roots) < 1e-9
    for f, g in itertools.combinations(found, 2):
        assert np.max(np.abs(f.x - g.x)) > 1e-3


def test_images_of_a_root_are_added_and_deflate():
    ev = BatchedSystem(CUBIC).evaluate
    mirror = lambda x: [4.0 - x]            # x -> 4 - x maps the roots 1, 3 onto each other
    found, _ = deflated_search(ev, np.full((2, 1), 0.5), LMOptions(batch=1, radius=0.5), images=mirror)
    xs = [round(float(f.x[0]), 9) for f in found]
    assert xs[:2] == [1.0, 3.0] and found[1].via == 0 and found[1].starts == []
    assert xs[2] == 2.0                      # the second start, deflated by 1 and 3, finds 2


def test_multistart_finds_both_poses_of_the_3rpr_example():
    from kinecert.formats import load_design
    from kinecert.verify.robots.model import forward_kinematics
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    fk = forward_kinematics(load_design(root / "examples/robots/3rpr-fk.toml").model)
    cands = multistart(fk.system, fk.domain, starts=300, seed=0)
    assert sorted(round(c.point[0], 6) for c in cands) == [3.369707, 5.0]
    assert all(c.residual < 1e-9 for c in cands)


def test_multistart_keeps_only_candidates_inside_the_domain():
    system = PolySystem.from_strings(["x^2 - 1", "y - 1/2"], ["x", "y"])
    dom = Box.from_intervals([(Fraction(0), Fraction(3)), (Fraction(-1), Fraction(1))])
    cands = multistart(system, dom, starts=50, seed=1)
    assert [round(c.point[0], 9) for c in cands] == [1.0]
    assert multistart(system, dom, starts=50, seed=1) == cands      # the same seed, the same candidates


# block-arrow Jacobians ----------------------------------------------------------------------------------
def _arrow_problem():
    from kinecert.search.problems import make_problem
    from kinecert.search.spec import load_spec
    from pathlib import Path

    return make_problem(load_spec(Path(__file__).resolve().parents[2] / "examples/synthesis/planted-fourbar.synthesis"))


def test_the_synthesis_jacobian_is_block_arrow_and_its_blocks_are_the_dense_jacobian():
    from kinecert.search.lm import dense_jacobian

    problem = _arrow_problem()
    layout = problem.batched.arrow(8)
    assert (layout.shared, layout.blocks, layout.rows, layout.own) == (8, 8, 3, 2)
    X = problem.sample(np.random.default_rng(0), 5)
    F, Jb = problem.batched.evaluate_blocks(X, 8)
    F2, J2 = problem.batched.evaluate(X)
    assert np.array_equal(F, F2) and np.array_equal(dense_jacobian(Jb, layout), J2)
    assert BatchedSystem(SYSTEM).arrow(1).blocks == 1       # y, z in every equation: one block
    two = PolySystem.from_strings(["y^2 - x", "z^2 - x"], ["x", "y", "z"])
    assert BatchedSystem(two).arrow(1) == type(layout)(1, 2, 1, 1)
    shared_only = PolySystem.from_strings(["x - 1", "y^2 - x", "z^2 - x"], ["x", "y", "z"])
    assert BatchedSystem(shared_only).arrow(1) is None      # an equation of the shared unknown alone
    assert problem.batched.arrow(7).blocks == 1             # vb, in every point's equations, joins them all


@pytest.mark.parametrize("deflated", [False, True])
def test_the_arrow_step_is_the_dense_step(deflated):
    from kinecert.search.lm import ArrowSystem, _arrow_step, _deflation, _dense_step

    problem = _arrow_problem()
    system = ArrowSystem(problem.batched.arrow(8), problem.evaluate_blocks)
    X = problem.sample(np.random.default_rng(1), 6)
    F, Jb = system.blocks(X)
    _, J = problem.evaluate(X)
    g = _deflation(X, problem.sample(np.random.default_rng(2), 3), problem.scale, 2.0, 1.0, 0.5)[1] if deflated else None
    lam = np.logspace(-6, 1, 6)
    a, b = _arrow_step(Jb, F, g, lam, system.layout), _dense_step(J, F, g, lam)
    assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b))


def test_lm_on_the_arrow_layout_finds_the_roots_the_dense_solver_finds():
    from kinecert.search.lm import ArrowSystem

    problem = _arrow_problem()
    X0 = problem.sample(np.random.default_rng([0, 3]), 16)
    arrow = lm_batch(ArrowSystem(problem.batched.arrow(8), problem.evaluate_blocks), X0, LMOptions(deflate=False))
    dense = lm_batch(problem.evaluate, X0, LMOptions(deflate=False))
    both = (arrow.status == ROOT) & (dense.status == ROOT)
    assert both.sum() >= 2
    assert np.max(np.abs(arrow.x[both] - dense.x[both])) < 1e-8


VALLEY = PolySystem.from_strings(["100*y - 100*x^2", "1 - x"], ["x", "y"])   # Rosenbrock's curved valley


def test_geodesic_acceleration_follows_a_narrow_curved_valley_that_plain_lm_crawls_along():
    """Off by default; on, every start reaches the root (1, 1) within 160 iterations, which plain LM does
    not (measured: plain 2 of 4 starts; accelerated all 4 in 97 iterations)."""
    ev = BatchedSystem(VALLEY).evaluate
    X0 = np.array([[-1.2, 1.0], [-2.0, 3.0], [3.0, -2.0], [0.5, 4.0]])
    assert LMOptions().accelerate is False
    plain = lm_batch(ev, X0, LMOptions(iterations=160))
    fast = lm_batch(ev, X0, LMOptions(iterations=160, accelerate=True))
    assert list(fast.status) == [ROOT] * 4 and np.allclose(fast.x, 1.0, atol=1e-9)
    assert list(plain.status).count(ROOT) < 4
