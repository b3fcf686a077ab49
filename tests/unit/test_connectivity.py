"""verify/solve/connectivity.py: separation (outer paving) and merge (inner chain) certificates for
S = {x in D : g_j(x, p) <= 0}, checked by the independent checker.

The running example: g = (x^2 - 1)^2 + y^2 - eps. For eps < 1 the set is two blobs around (+-1, 0)
(at x = 0, g = 1 - eps + y^2 > 0); for eps > 1 it is one (g(0, 0) = 1 - eps < 0)."""

from __future__ import annotations

import pytest
from flint import fmpq

from kinecert.certificates.canonical import canonical_bytes, seal
from kinecert.certificates.check import check_document
from kinecert.verify.solve import proofs
from kinecert.verify.arith.box import Box
from kinecert.verify.solve.connectivity import (CONNECTED, SEPARATED, UNDECIDED, ConnectivityBudget,
                                          decide_connectivity)
from kinecert.verify.errors import InputError
from kinecert.verify.arith.polynomial import PolySystem

DOMAIN = Box.from_intervals([(-2, 2), (-2, 2)])
SEEDS = [(-1, 0), (1, 0)]
PROV = proofs.provenance()


def blobs(eps: str) -> PolySystem:
    return PolySystem.from_strings([f"(x^2 - 1)^2 + y^2 - {eps}"], ["x", "y"])


def certificate(result, statement="connectivity"):
    doc = seal(proofs.connectivity_certificate(result, None, "PROVED", PROV))
    report = check_document(doc)
    assert report.valid, report.reasons
    return doc, report


def test_two_blobs_are_separated_at_eps_one_half():
    result = decide_connectivity(blobs("1/2"), DOMAIN, SEEDS)
    assert result.outcome == SEPARATED and result.tree and not result.chain
    doc, report = certificate(result)
    assert doc["kind"] == "separation" and "different connected components" in report.established
    assert doc["data"]["seeds"] == [["-1", "0"], ["1", "0"]]
    assert doc["data"]["prec"] == proofs.check_prec(53)
    # deterministic: the same search writes the same bytes
    again, _ = certificate(decide_connectivity(blobs("1/2"), DOMAIN, SEEDS))
    assert canonical_bytes(again) == canonical_bytes(doc)


def test_one_blob_merges_at_eps_three_halves():
    result = decide_connectivity(blobs("3/2"), DOMAIN, SEEDS)
    assert result.outcome == CONNECTED and result.chain and not result.tree
    assert result.chain[0].contains_point(SEEDS[0]) and result.chain[-1].contains_point(SEEDS[1])
    doc, report = certificate(result)
    assert doc["kind"] == "merge" and "one connected component" in report.established


def test_an_outer_paving_cannot_show_merging():
    """At eps = 3/2 the set is connected: no separation tree passes, e.g. the trivial one."""
    result = decide_connectivity(blobs("3/2"), DOMAIN, SEEDS)
    doc = proofs.connectivity_certificate(result, None, "PROVED", PROV)
    doc["kind"] = "separation"
    doc["data"] = {k: v for k, v in doc["data"].items() if k != "chain"}
    doc["data"]["tree"] = [["maybe"]]
    report = check_document(seal(doc))
    assert not report.valid and any("joined by a chain" in r for r in report.reasons)


@pytest.mark.parametrize("interval, outcome", [(("1/2", "9/10"), SEPARATED), (("11/10", "3/2"), CONNECTED)])
def test_parametric_eps_holds_for_the_whole_box(interval, outcome):
    system = PolySystem.from_strings(["(x^2 - 1)^2 + y^2 - e"], ["x", "y"], ["e"])
    result = decide_connectivity(system, DOMAIN, SEEDS, Box.from_intervals([interval]))
    assert result.outcome == outcome
    doc, report = certificate(result)
    assert doc["data"]["parameters"] == [list(interval)]
    assert "for every value of e in data.parameters" in report.established


def test_several_inequalities_and_corner_contacts():
    """S = {u*v >= 1/10} in [-1, 1]^2 (two arms, in the first and third quadrants): the arms touch
    no common box only after refinement near the corner (0, 0)."""
    system = PolySystem.from_strings(["1/10 - u*v", "u^2 + v^2 - 2"], ["u", "v"])
    result = decide_connectivity(system, Box.from_intervals([(-1, 1), (-1, 1)]), [(1, 1), (-1, -1)])
    assert result.outcome == SEPARATED
    certificate(result)


def test_undecided_on_the_critical_value_and_budgets():
    # eps = 1: the blobs meet at the single point (0, 0), where g has a singular zero
    result = decide_connectivity(blobs("1"), DOMAIN, SEEDS, budget=ConnectivityBudget(max_leaves=400))
    assert result.outcome == UNDECIDED and "budget" in result.reason
    with pytest.raises(ValueError, match="no certificate"):
        proofs.connectivity_certificate(result, None, "PROVED", PROV)
    coarse = decide_connectivity(blobs("1"), DOMAIN, SEEDS, budget=ConnectivityBudget(min_width=fmpq(1, 2)))
    assert coarse.outcome == UNDECIDED and "minimum width" in coarse.reason


def test_seeds_must_be_in_the_set():
    result = decide_connectivity(blobs("1/2"), DOMAIN, [(0, 0), (1, 0)])
    assert result.outcome == UNDECIDED and "seed 0" in result.reason
    result = decide_connectivity(blobs("1/2"), DOMAIN, [(-1, 0), (3, 0)])
    assert result.outcome == UNDECIDED and "seed 1" in result.reason


def test_input_errors():
    with pytest.raises(InputError):
        decide_connectivity(blobs("1/2"), Box.from_intervals([(-2, 2)]), SEEDS)
    with pytest.raises(InputError):
        decide_connectivity(blobs("1/2"), DOMAIN, [(-1, 0)])
    with pytest.raises(InputError):
        decide_connectivity(blobs("1/2"), DOMAIN, [(-1, 0), (1, 0, 0)])
    with pytest.raises(InputError):
        decide_connectivity(blobs("1/2"), DOMAIN, SEEDS, Box.from_intervals([(0, 1)]))
    with pytest.raises(InputError):
        ConnectivityBudget(max_leaves=0)


def test_along_paths_with_an_exclusion_and_a_focus():
    """decide_along_paths' ``exclude`` (a leaf no single g_j excludes, shown empty another way, written
    ("combined", k)) and ``focus`` (graded refinement toward a point). S = {y <= 1/2 - x^2, y >= x^2 - 1/2,
    x^2 >= 1/16} over [-1, 1]^2: two components. Where |x| > 1/sqrt(2) the sum of the first two is 2x^2 - 1 > 0,
    though neither alone is > 0 on [3/4, 1] x [-1, 1]: the exclusion (exact, |x| >= 3/4) makes those leaves
    combined; the decision is SEPARATED either way."""
    from fractions import Fraction

    from kinecert.verify.solve.connectivity import decide_along_paths

    system = PolySystem.from_strings(["y - 1/2 + x^2", "-y - 1/2 + x^2", "1/16 - x^2"], ["x", "y"])
    domain = Box.from_intervals([(-1, 1), (-1, 1)])
    seeds = [(Fraction(-1, 2), 0), (Fraction(1, 2), 0)]
    cuts = [(0, fmpq(3, 4)), (0, fmpq(-3, 4))]

    def outside(box):
        lo, hi = Fraction(int(box.lo[0].p), int(box.lo[0].q)), Fraction(int(box.hi[0].p), int(box.hi[0].q))
        return 0 if lo >= Fraction(3, 4) or hi <= -Fraction(3, 4) else None

    plain = decide_along_paths(system, domain, seeds, first_splits=cuts)
    aimed = decide_along_paths(system, domain, seeds, first_splits=cuts, exclude=outside,
                               focus=((fmpq(0), fmpq(0)), fmpq(1, 64), fmpq(1, 4)))
    assert plain.outcome == aimed.outcome == SEPARATED
    assert not any(node[0] == "combined" for node in plain.tree)
    combined = [node for node in aimed.tree if node[0] == "combined"]
    assert len(combined) == 2 and all(node == ("combined", 0) for node in combined)
