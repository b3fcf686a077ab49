"""verify/solve/composite.py: combining certificates of different kinds into one claim."""

from __future__ import annotations

import copy

import pytest

from kinecert.certificates.canonical import canonical_bytes, seal
from kinecert.certificates.check import check_document
from kinecert.verify.solve import proofs
from kinecert.verify.arith.box import Box
from kinecert.verify.solve.composite import MAX_DEPTH, combine, depth
from kinecert.verify.solve.connectivity import decide_connectivity
from kinecert.verify.errors import InputError
from kinecert.verify.solve.exact_rank import exact_rank
from kinecert.verify.solve.identity import prove_equal
from kinecert.verify.arith.polynomial import PolySystem


def _parts():
    ident = proofs.identity_certificate(prove_equal(("^", "x + 1", 2), "x^2 + 2*x + 1", ["x"]),
                                        None, "PROVED",
                                        proofs.provenance(assumptions=["x is the crank tangent"]))
    rank = proofs.rank_certificate(exact_rank([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0]]),
                                   {"kind": "rank", "rank": 2, "claimed_rank": 2}, "PROVED", proofs.provenance())
    system = PolySystem.from_strings(["(x^2 - 1)^2 + y^2 - 1/2"], ["x", "y"])
    sep = decide_connectivity(system, Box.from_intervals([(-2, 2), (-2, 2)]), [(-1, 0), (1, 0)])
    separation = proofs.connectivity_certificate(sep, None, "PROVED", proofs.provenance())
    return [ident, rank, separation]


def test_combine_checks_and_reports_every_part():
    doc = seal(combine(_parts(), None, proofs.provenance(assumptions=["design is as given"])))
    report = check_document(doc)
    assert report.valid, report.reasons
    assert doc["kind"] == "composite" and doc["data"]["combine"] == "all"
    assert [p["kind"] for p in doc["data"]["parts"]] == ["identity", "rank", "separation"]
    assert report.unverified_assumptions == ["data.parts[0]: (stated by the producer) x is the crank tangent",
                                             "(stated by the producer) design is as given"]
    assert report.established.count("[") >= 3
    again = seal(combine(_parts(), None, proofs.provenance(assumptions=["design is as given"])))
    assert canonical_bytes(again) == canonical_bytes(doc)


def test_combine_refuses_tampered_invalid_and_too_deep_parts():
    parts = _parts()
    tampered = seal(parts[1])
    tampered["data"]["rank"] = 1
    with pytest.raises(InputError, match="tampered"):
        combine([tampered], None, proofs.provenance())
    wrong = copy.deepcopy(parts[1])
    wrong["data"]["rank"] = 1                  # resealed on the way in, but the checker rejects it
    with pytest.raises(InputError, match="invalid part"):
        combine([wrong], None, proofs.provenance())
    assert combine([wrong], None, proofs.provenance(), recheck=False)["kind"] == "composite"
    doc = parts[0]
    for level in range(2, MAX_DEPTH + 1):
        doc = combine([doc], None, proofs.provenance())
        assert depth(doc) == level
    assert check_document(seal(doc)).valid
    with pytest.raises(InputError, match="nest 5 deep"):
        combine([doc], None, proofs.provenance())
    with pytest.raises(InputError):
        combine([], None, proofs.provenance())
    with pytest.raises(ValueError, match="not a sealed"):
        proofs.composite_certificate([parts[0]], None, "PROVED", proofs.provenance())


def test_a_composite_is_invalid_when_one_part_is():
    doc = combine(_parts(), None, proofs.provenance())
    part = doc["data"]["parts"][2]
    part["data"]["tree"] = [["maybe"]]
    doc["data"]["parts"][2] = seal(part)
    report = check_document(seal(doc))
    assert not report.valid
    assert any(r.startswith("data.parts[2]: data.seeds: the maybe leaves") for r in report.reasons)
