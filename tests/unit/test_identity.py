"""verify/solve/identity.py: exact identities with flint, written as ``identity`` certificates the checker accepts;
false identities get no certificate."""

from __future__ import annotations

from fractions import Fraction

import pytest
from flint import fmpq, fmpq_mpoly_ctx

from kinecert.certificates.canonical import canonical_bytes, seal
from kinecert.certificates.check import check_document
from kinecert.verify.solve import proofs
from kinecert.verify.errors import InputError
from kinecert.verify.solve.identity import expand, prove_equal, prove_membership, prove_zero, refute_zero, to_json

PROV = proofs.provenance({"examples/hand.toml": "0" * 64})


def certify(result, verdict="PROVED"):
    doc = seal(proofs.identity_certificate(result, None, verdict, PROV))
    report = check_document(doc)
    assert report.valid, report.reasons
    return doc, report


def test_expand_and_to_json_follow_the_certificate_grammar():
    ctx = fmpq_mpoly_ctx.get(("x", "y"), "lex")
    x, y = ctx.gens()
    e = ("-", ("^", x + y, 2), ["*", 2, "x*y"])
    assert expand(e, ctx) == x**2 + y**2
    assert to_json(e, ctx) == ["-", ["^", "x + y", 2], ["*", "2", "x*y"]]
    assert to_json(Fraction(-3, 4), ctx) == "-3/4"
    for bad in [("/", x, y), ("^", x, 65), ("^", x, -1), ("-", x, y, x), (), object()]:
        with pytest.raises(InputError):
            expand(bad, ctx)
    other = fmpq_mpoly_ctx.get(("u",), "lex")
    with pytest.raises(InputError, match="polynomial over"):
        expand(other.gens()[0], ctx)


def test_prove_equal_certificate_round_trip():
    ctx = fmpq_mpoly_ctx.get(("x", "y"), "lex")
    x, y = ctx.gens()
    result = prove_equal(("*", x - y, x + y, x**2 + y**2), x**4 - y**4, ["x", "y"])
    assert result.holds and result.form == "equals"
    doc, report = certify(result)
    assert doc["data"] == {"polynomial": ["*", "x - y", "x + y", "x^2 + y^2"], "equals": "x^4 - y^4"}
    assert "same polynomial" in report.established
    again = seal(proofs.identity_certificate(prove_equal(("*", x - y, x + y, x**2 + y**2), x**4 - y**4,
                                                         ["x", "y"]), None, "PROVED", PROV))
    assert canonical_bytes(again) == canonical_bytes(doc)


def test_false_identities_get_no_certificate():
    wrong = prove_equal(("^", "x + y", 2), "x^2 + y^2", ["x", "y"])
    assert not wrong.holds and wrong.residual[0] != 0
    with pytest.raises(ValueError, match="does not hold"):
        proofs.identity_certificate(wrong, None, "PROVED", PROV)
    assert not prove_zero(["x - x", "x*y - y*x + 1"], ["x", "y"]).holds
    assert not prove_membership("x", ["1"], ["x - 1"], ["x"]).holds
    assert not refute_zero("x - x", ["x"]).holds


def test_prove_zero_with_parameters():
    two_squares = ("-", ("*", "a^2 + b^2", "c^2 + d^2"), ("+", ("^", "a*c - b*d", 2), ("^", "a*d + b*c", 2)))
    result = prove_zero([two_squares, ("-", ("*", "t - 1", "t + 1"), "t^2 - 1")], ["a", "b", "c", "d"], ["t"])
    assert result.holds
    doc, _ = certify(result)
    assert doc["problem"] == {"variables": ["a", "b", "c", "d"], "parameters": ["t"], "equations": []}


def test_membership_scott_russell_branch():
    """Scott-Russell: crank C = (c, s) on the unit circle, A = (xa, 0) with |A - C| = 1, B = 2C - A.
    xb = 0 (B on a line) is NOT in the ideal (the other branch xa = 0 has xb = 2c), but xa*xb is:
    xa*xb = xa*(xa + xb - 2c) - ((xa - c)^2 + s^2 - 1) + (c^2 + s^2 - 1): B is on the line wherever xa != 0."""
    names = ["xa", "xb", "c", "s"]
    relations = ["c^2 + s^2 - 1", "xa^2 - 2*xa*c + c^2 + s^2 - 1", "xa + xb - 2*c"]
    assert not prove_membership("xb", ["0", "0", "1"], relations, names).holds
    result = prove_membership("xa*xb", ["1", "-1", "xa"], relations, names)
    assert result.holds
    doc, report = certify(result)   # B moves on the line x = 0 on the branch xa != 0
    assert doc["problem"]["equations"] == ["c^2 + s^2 - 1", "xa^2 - 2*xa*c + c^2 + s^2 - 1", "xa + xb - 2*c"]
    assert "relations" not in doc["data"]
    assert "problem.equations" in report.established


def test_membership_with_relations_in_the_data():
    result = prove_membership("c^4 + 2*c^2*s^2 + s^4 - 1", [("+", "c^2 + s^2", 1)], [("-", "c^2 + s^2", 1)],
                              ["c", "s"], relations_in_problem=False)
    assert result.holds
    doc, report = certify(result)
    assert doc["data"]["relations"] == [["-", "c^2 + s^2", "1"]]
    assert doc["problem"]["equations"] == []
    with pytest.raises(InputError, match="must be polynomials"):
        prove_membership("0", ["1"], [("-", "x", 1)], ["x"])
    with pytest.raises(InputError, match="multipliers"):
        prove_membership("0", ["1", "2"], ["x"], ["x"])


def test_refute_zero_finds_a_point_or_uses_the_given_one():
    result = refute_zero(("-", "x^2 + y^2 - 1", ("*", "x - y", "x + y")), ["x", "y"])
    assert result.holds and result.data["point"] == ["0", "0"]       # 2 y^2 - 1 = -1 at (0, 0)
    doc, report = certify(result)   # established: not the zero polynomial
    assert "-1" in report.established
    # x*(x - 1)*(x - 2): the grid {0, 1, 2, 3} finds x = 3
    assert refute_zero(("*", "x", "x - 1", "x - 2"), ["x"]).data["point"] == ["3"]
    given = refute_zero("x*y - 1", ["x", "y"], point=["1/2", fmpq(4)])
    assert given.holds and given.data["point"] == ["1/2", "4"]
    assert not refute_zero("x*y - 1", ["x", "y"], point=[2, "1/2"]).holds
    with pytest.raises(InputError):
        refute_zero("x", ["x"], point=[1, 2])
