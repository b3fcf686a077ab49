"""The Gauss-Seidel projection by blocks (verify/solve/projection_np.py BlockProjection, LinearProjection):
the linear block computes the generic contraction, no root is lost, and the independent checker's
equation-by-equation passes lie in the producer's block passes (it re-verifies every ``project`` node
of a paving solved with ``blocks=True``)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify.robots.model import (certificate_design, forward_kinematics, gauss_seidel_order,
                                          normalising_scale, parse_robot)
from kinecert.verify.solve import proofs
from kinecert.verify.solve.branch_and_prune import _compiled, solve_all
from kinecert.verify.solve.projection_np import (BlockProjection, LinearProjection, ProjectionContractor,
                                                 linear_runs)

ROOT = Path(__file__).resolve().parents[2]


def _lifted(name: str):
    robot = parse_robot(tomllib.loads((ROOT / "examples" / "robots" / name).read_text()), name)[1]
    scale = normalising_scale(robot)
    return robot, scale, gauss_seidel_order(forward_kinematics(robot, scale, formulation="lifted"))


def _random_boxes(domain, count: int, seed: int):
    rng = np.random.default_rng(seed)
    lo, hi = (np.array(v) for v in domain.to_floats())
    centre = lo + (hi - lo) * rng.random((count, len(lo)))
    half = (hi - lo) * rng.random((count, len(lo))) * 0.2
    return centre - half, centre + half


def test_the_linear_block_computes_the_generic_projection():
    _, _, fk = _lifted("3rpr-six-poses.toml")
    system = fk.system
    runs = linear_runs(system.term_lists, system.nvars)
    assert len(runs) == 2 and runs[1][1] == len(system.equations)
    a, b = runs[1]
    linear = list(system.term_lists)[a:b]
    generic = ProjectionContractor(linear, system.nvars, len(system.names))
    fast = LinearProjection(linear, system.nvars, len(system.names))
    lo, hi = _random_boxes(fk.domain, 300, 5)
    g_lo, g_hi, g_empty, g_nat = generic._pass(lo, hi)
    f_lo, f_hi, f_empty, f_nat = fast._pass(lo, hi)
    assert (g_empty == f_empty).all() and (g_nat == f_nat).all() and 0 < g_empty.sum() < len(lo)
    keep = ~g_empty
    scale = 1 + np.abs(g_lo[keep]) + np.abs(g_hi[keep])   # both outward: they agree to rounding
    assert (np.abs(g_lo[keep] - f_lo[keep]) <= 1e-14 * scale).all()
    assert (np.abs(g_hi[keep] - f_hi[keep]) <= 1e-14 * scale).all()


def test_block_passes_keep_every_root():
    _, _, fk = _lifted("3rpr-fk.toml")
    result = solve_all(fk.system, fk.domain, blocks=True)
    assert result.complete and result.count == 2
    projector = _compiled(fk.system, True)[1]
    assert isinstance(projector, BlockProjection)
    for root in result.distinct_roots:
        point = np.array([float(v) for v in root.point])
        lo, hi = point[None, :] - 0.05, point[None, :] + 0.05
        for passes in (1, 3, 8):
            clo, chi, empty = projector.contract(lo, hi, passes)
            assert not empty[0] and (clo[0] <= point).all() and (point <= chi[0]).all()


def test_the_checker_re_verifies_a_paving_solved_by_blocks():
    robot, scale, fk = _lifted("3rpr-fk.toml")
    result = solve_all(fk.system, fk.domain, blocks=True)
    assert result.complete and result.count == 2
    assert any(node[0] == "project" and node[2] is not None for node in result.tree)
    doc = proofs.paving_certificate(fk.system, result, {"kind": "forward-kinematics", "count": 2}, "PROVED",
                                    proofs.provenance({"3rpr-fk.toml": "0" * 64}, []))
    doc["design"] = certificate_design(robot, scale, "lifted")
    report = check_document(seal(doc))
    assert report.valid, report.reasons
