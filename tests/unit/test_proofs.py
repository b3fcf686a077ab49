"""Producer -> checker round trips: every certificate verify/ writes passes the independent checker,
and tampering with its numbers makes the checker reject it."""

from __future__ import annotations

import copy
from fractions import Fraction

import pytest
from flint import fmpq

from kinecert.certificates.canonical import canonical_bytes, seal
from kinecert.certificates.check import check_document
from kinecert.verify.solve import proofs
from kinecert.verify.arith.box import Box
from kinecert.verify.solve.branch_and_prune import solve_all
from kinecert.verify.solve.krawczyk import certify_root
from kinecert.verify.solve.parametric import follow_branch
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.solve.range_bound import bound_range

CIRCLE_HYPERBOLA = PolySystem.from_strings(["x^2 + y^2 - 4", "x*y - 1"], ["x", "y"])


def _check(doc):
    return check_document(seal(doc))


def test_krawczyk_certificate_checks_and_is_deterministic():
    root = certify_root(CIRCLE_HYPERBOLA, [1.9, 0.5])
    doc = proofs.krawczyk_certificate(CIRCLE_HYPERBOLA, root, None, "PROVED",
                                      proofs.provenance())
    report = _check(doc)
    assert report.valid, report.reasons
    again = proofs.krawczyk_certificate(CIRCLE_HYPERBOLA, certify_root(CIRCLE_HYPERBOLA, [1.9, 0.5]),
                                        None, "PROVED", proofs.provenance())
    assert canonical_bytes(seal(doc)) == canonical_bytes(seal(again))


def test_krawczyk_certificate_for_a_shifted_box_is_rejected():
    root = certify_root(CIRCLE_HYPERBOLA, [1.9, 0.5])
    doc = proofs.krawczyk_certificate(CIRCLE_HYPERBOLA, root, None, "PROVED",
                                      proofs.provenance())
    bad = copy.deepcopy(doc)
    lo, hi = (fmpq(*map(int, v.split("/"))) if "/" in v else fmpq(int(v)) for v in bad["data"]["box"][0])
    shift = (hi - lo) * 3
    bad["data"]["box"][0] = [str(lo + shift), str(hi + shift)]
    assert not _check(bad).valid


def test_paving_certificate_checks_and_counts_four_roots():
    result = solve_all(CIRCLE_HYPERBOLA, Box.from_intervals([[-3, 3], [-3, 3]]))
    assert result.complete and result.count == 4
    doc = proofs.paving_certificate(CIRCLE_HYPERBOLA, result, None,
                                    "PROVED", proofs.provenance())
    report = _check(doc)
    assert report.valid, report.reasons
    bad = copy.deepcopy(doc)
    bad["claim"]["count"] = 3
    assert not _check(bad).valid
    dropped = copy.deepcopy(doc)
    dropped["data"]["roots"].pop()
    assert not _check(dropped).valid


def test_branch_certificate_checks():
    system = PolySystem.from_strings(["x^2 + y^2 - 1", "y - t"], ["x", "y"], ["t"])
    branch = follow_branch(system, "t", [fmpq(-1, 2), fmpq(1, 2)], [0.866, -0.5])
    assert branch.complete
    doc = proofs.branch_certificate(branch, None, "PROVED", proofs.provenance())
    report = _check(doc)
    assert report.valid, report.reasons


@pytest.mark.parametrize("sense", ["max", "min"])
def test_range_certificate_checks(sense):
    system = PolySystem.from_strings(["x*(1-x)*y + y^2/3 - x*y^3"], ["x", "y"])
    box = Box.from_intervals([[0, 1], [-1, 1]])
    result = bound_range(system.equations[0], system.variables, box, sense=sense)
    truth = fmpq(4, 3) if sense == "max" else fmpq(-2, 3)
    assert result.lo <= truth <= result.hi
    assert result.hi - result.lo <= fmpq(2, 10 ** 9) * abs(truth)
    doc = proofs.range_certificate(system, result, box, None, "PROVED", proofs.provenance())
    report = _check(doc)
    assert report.valid, report.reasons
    bad = copy.deepcopy(doc)
    bad["data"]["bound"] = [str(truth + fmpq(1, 10 ** 6)), str(truth + fmpq(2, 10 ** 6))] if sense == "max" \
        else [str(truth - fmpq(2, 10 ** 6)), str(truth - fmpq(1, 10 ** 6))]
    assert not _check(bad).valid


def _rpr_paving():
    system = PolySystem.from_strings([
        "x^2 + y^2 - 50",
        "(x + 4*c - 10)^2 + (y + 4*s)^2 - 26",
        "(x + 2*c - 2*s - 3)^2 + (y + 2*s + 2*c - 10)^2 - 25",
        "c^2 + s^2 - 1"], ["x", "y", "c", "s"])
    domain = Box.from_intervals([[-20, 20], [-20, 20], ["-9/8", "9/8"], ["-9/8", "9/8"]])
    result = solve_all(system, domain)
    assert result.complete and result.count == 2
    return proofs.paving_certificate(system, result, None, "PROVED",
                                     proofs.provenance())


def test_projection_nodes_are_rechecked():
    doc = _rpr_paving()
    assert _check(doc).valid
    nodes = [i for i, node in enumerate(doc["data"]["tree"]) if node[0] == "project" and node[2] is not None]
    assert nodes, "the 3-RPR paving uses projection contractions"
    bad = copy.deepcopy(doc)
    target = bad["data"]["tree"][nodes[0]][2]
    lo, hi = (Fraction(v) for v in target[0])
    target[0] = [str(lo + (hi - lo) / 3), str(hi)]  # cut away a third of the contracted box
    report = _check(bad)
    assert not report.valid
    assert any("projection" in reason for reason in report.reasons)
    forged = copy.deepcopy(doc)
    forged["data"]["tree"] = [["project", 2, None]]  # claims the whole domain (two roots) is empty
    report = _check(forged)
    assert not report.valid
    assert any("does not empty the box" in reason for reason in report.reasons)
