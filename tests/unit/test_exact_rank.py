"""verify/solve/exact_rank.py: exact rank with flint, its witnesses, screw systems, and ``rank`` certificates."""

from __future__ import annotations

from fractions import Fraction

import pytest
from flint import fmpq, fmpq_mat
from hypothesis import given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import canonical_bytes, seal
from kinecert.certificates.check import check_document
from kinecert.verify.solve import proofs
from kinecert.verify.errors import InputError
from kinecert.verify.solve.exact_rank import exact_rank, reciprocal_screws

PROV = proofs.provenance()


def certify(result, claim=None, verdict="PROVED"):
    doc = seal(proofs.rank_certificate(result, claim or None, verdict, PROV))
    report = check_document(doc)
    assert report.valid, report.reasons
    return doc


def _reciprocal(a, b) -> fmpq:
    return sum((a[i] * b[i + 3] + a[i + 3] * b[i] for i in range(3)), fmpq(0))


def test_planar_pencil_of_twists():
    twists = [[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, -1, 0], [0, 0, 1, 0, -2, 0]]
    result, wrenches = reciprocal_screws(twists)
    assert result.rank == 2 and len(result.kernel) == 4 and len(wrenches) == 4
    for t in result.matrix:
        for w in wrenches:
            assert _reciprocal(t, w) == 0
    doc = certify(result, {"kind": "rank", "rank": 2, "claimed_rank": 2})
    assert doc["data"]["witness"] == {"rows": [0, 1], "cols": [2, 4]}
    assert canonical_bytes(doc) == canonical_bytes(certify(exact_rank(twists), {"kind": "rank", "rank": 2,
                                                                                "claimed_rank": 2}))


def test_spherical_joint_and_its_reciprocal_forces():
    twists = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0]]
    result, wrenches = reciprocal_screws(twists)
    assert result.rank == 3
    # the reciprocal system: pure forces through the centre, (f; 0)
    assert fmpq_mat([list(w) for w in wrenches]).rank() == 3
    assert all(w[3:] == (0, 0, 0) for w in wrenches)
    certify(result)


def test_claimed_rank_verdicts():
    result = exact_rank([["1/2", "1/3"], ["3", "2"]])         # rows proportional: rank 1
    assert result.rank == 1
    certify(result, {"kind": "rank", "rank": 1, "claimed_rank": 2}, "REFUTED")
    with pytest.raises(ValueError, match="does not follow"):
        proofs.rank_certificate(result, {"kind": "rank", "rank": 1, "claimed_rank": 2}, "PROVED", PROV)


def test_edge_cases_and_input_errors():
    zero = exact_rank([[0, 0, 0]])
    assert zero.rank == 0 and zero.rows == () and zero.kernel_cols == (0, 1, 2)
    certify(zero)
    full = exact_rank([[2, 1], [1, 1]])
    assert full.rank == 2 and full.kernel == ()
    certify(full)
    assert exact_rank([["0.5", "sqrt(4)"]]).matrix == ((fmpq(1, 2), fmpq(2)),)
    for bad in [[], [[]], [[1, 2], [3]], [["sqrt(2)"]]]:
        with pytest.raises(InputError):
            exact_rank(bad)
    with pytest.raises(InputError, match="6 Pluecker"):
        reciprocal_screws([[1, 0, 0]])


small = st.fractions(min_value=-3, max_value=3, max_denominator=4)


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 4).flatmap(lambda m: st.integers(1, 5).flatmap(
    lambda n: st.lists(st.lists(small, min_size=n, max_size=n), min_size=m, max_size=m))),
       st.integers(0, 3))
def test_random_matrices_certify_their_flint_rank(rows, repeat):
    rows = rows + rows[:repeat]                                # repeated rows lower the rank
    result = exact_rank(rows)
    M = fmpq_mat([[fmpq(q.numerator, q.denominator) for q in row] for row in rows])
    assert result.rank == M.rank()
    doc = certify(result)
    # one changed kernel entry, resealed: never accepted unless it is still a kernel vector
    if result.kernel:
        bad = dict(doc)
        vector = list(bad["data"]["kernel"]["basis"][0])
        j = result.kernel_cols[0]
        vector[j] = str(Fraction(vector[j]) + 1) if result.rank else vector[j]
        bad["data"] = dict(bad["data"], kernel=dict(bad["data"]["kernel"], basis=[vector] + bad["data"]["kernel"]["basis"][1:]))
        report = check_document(seal(bad))
        v = [Fraction(x) for x in vector]
        in_kernel = all(sum(Fraction(a) * b for a, b in zip(row, v)) == 0 for row in doc["data"]["matrix"])
        assert report.valid == in_kernel
