"""verify/screws: exact ranks over Q and Q(sqrt m), joint twists, reciprocal systems, the c-xi type,
the mechanism claims and their certificates (forged certificates are rejected)."""

from __future__ import annotations

import copy
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest
from flint import fmpq, fmpq_mat

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.formats import load_design
from kinecert.verify.arith.numbers import Surd, parse_number
from kinecert.verify.screws import screws as S
from kinecert.verify.screws.check import decide_mechanism_claim
from kinecert.verify.screws.field import Field, field_of, sign
from kinecert.verify.verdicts import Options, Verdict

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples" / "mechanisms"
r3 = parse_number("sqrt(3)", "x")
half = Surd.rational(Fraction(1, 2))


def q(x):
    return Surd.rational(Fraction(x))


# field ---------------------------------------------------------------------------------------

def test_rank_over_q_matches_flint():
    rows = [[1, 2, 3, 4, 5, 6], [2, 4, 6, 8, 10, 12], [0, 1, 0, 1, 0, 1], [1, 3, 3, 5, 5, 7]]
    M = fmpq_mat(4, 6, [fmpq(x) for r in rows for x in r])
    assert Field().rank([[q(x) for x in r] for r in rows]) == M.rank() == 2


def _mp_rank(rows, dps=60):
    """Independent reference: singular values at 60 digits; the rank is the count above 1e-30, and the
    test requires a clear gap (every singular value is either > 1e-10 or < 1e-40)."""
    with mpmath.workdps(dps):
        A = mpmath.matrix([[mpmath.mpf(x.to_arb(300).mid().str(80, radius=False)) for x in r] for r in rows])
        sv = mpmath.svd_r(A, compute_uv=False)
        vals = [abs(sv[i]) for i in range(len(sv))]
        assert all(v > mpmath.mpf("1e-10") or v < mpmath.mpf("1e-40") for v in vals)
        return sum(1 for v in vals if v > mpmath.mpf("1e-30"))


def test_rank_over_q_sqrt3_against_mpmath():
    a = [q(1), r3, q(0), q(2), q(0), q(1)]
    b = [r3, q(3), q(0), r3 * 2, q(0), r3]          # b = sqrt3 * a: dependent over K, not over Q
    c = [q(0), q(1), r3, q(0), q(1), q(0)]
    rows = [a, b, c]
    K = field_of(x for r in rows for x in r)
    assert K == Field([3])
    assert K.rank(rows) == 2 == _mp_rank(rows)
    assert len(K.doubled(rows)) == 6 and len(K.doubled(rows)[0]) == 12


def test_two_radicals_and_sqrt6():
    r2, r6 = parse_number("sqrt(2)", "x"), parse_number("sqrt(6)", "x")
    rows = [[q(1), r2, r3, r6, q(0), q(0)], [r3, r6, q(3), r2 * 3, q(0), q(0)], [q(0), q(0), q(0), q(0), q(1), r2]]
    K = field_of(x for r in rows for x in r)
    assert K.primes == (2, 3)
    assert K.rank(rows) == 2 == _mp_rank(rows)      # row 2 = sqrt3 * row 1


def test_exact_sign():
    assert sign(r3 - q(Fraction(17320508, 10000000))) == 1
    assert sign(q(Fraction(17320509, 10000000)) - r3) == 1
    r2 = parse_number("sqrt(2)", "x")
    x = r2 + r3 - parse_number("sqrt(10)", "x")     # 3.1462... - 3.1623... < 0
    assert sign(x) == -1 == x.sign()                  # against Surd.sign (Arb balls), independent
    y = r2 * 5 + r3 * 7 - parse_number("sqrt(30)", "x") * 3 - q(Fraction(1, 1000))
    assert sign(y) == y.sign()
    assert sign(r2 * r3 - parse_number("sqrt(6)", "x")) == 0


def test_kernel_is_exact():
    rows = [[q(1), r3, q(0), q(0), q(0), q(0)], [q(0), q(0), q(1), half, q(0), q(0)]]
    K = field_of(x for r in rows for x in r)
    ker = K.kernel(rows, 6)
    assert len(ker) == 4
    for v in ker:
        assert all(S.dot(r, v).is_zero() for r in rows)
    assert K.rank(ker) == 4


# screws --------------------------------------------------------------------------------------

def test_joint_twists_and_pitch():
    (t,) = S.joint_twists("R", (0, 0, 1), (1, 0, 0))
    assert t == S.screw((0, 0, 1), (0, -1, 0))
    assert S.pitch(t) == 0
    (h,) = S.joint_twists("H", (0, 0, 2), (0, 0, 0), q(3))
    assert S.pitch(h) == 3
    (p,) = S.joint_twists("P", (1, 0, 0))
    assert S.pitch(p) is None
    assert len(S.joint_twists("S", None, (1, 2, 3))) == 3
    assert S.dim(S.joint_twists("C", (0, 0, 1), (1, 0, 0))) == 2


def test_reciprocal_of_up_leg_is_planar_force_system():
    twists = S.joint_twists("U", None, (0, 0, 0), None, ((1, 0, 0), (0, 1, 0))) + S.joint_twists("P", (0, 0, 1))
    W = S.reciprocal(twists)
    assert len(W) == 3
    assert all(S.reciprocal_product(w, t).is_zero() for w in W for t in twists)
    st = S.screw_type(W)
    assert (st.dim, st.xi, st.spanned, st.name) == (3, 1, True, "2-0-1-∞")


def test_type_of_a_finite_pitch_screw_is_not_c_xi():
    st = S.screw_type([S.screw((0, 0, 1), (0, 0, 1)), S.screw((0, 0, 0), (1, 0, 0))])
    assert st.dim == 2 and st.xi == 1 and not st.spanned and st.name is None
    st = S.screw_type([S.screw((0, 0, 1), (0, 0, 1)), S.screw((0, 0, 1), (0, 0, -1))])
    assert st.name == "1-0-1-∞"


def test_parse_type():
    assert S.parse_type("2-0-1-inf") == (2, 1) and S.parse_type("3-∞") == (0, 3) and S.parse_type("0") == (0, 0)
    assert S.parse_type("1-∞-2-0") is None and S.parse_type("2-1") is None and S.parse_type("0-0") is None


def test_intersection_and_sum():
    a = S.joint_twists("S", None, (0, 0, 0))
    b = S.joint_twists("P", (1, 0, 0)) + S.joint_twists("R", (0, 0, 1), (0, 0, 0))
    assert len(S.intersection(a, b)) == 1 and len(S.span_sum(a, b)) == 4


# mechanisms ----------------------------------------------------------------------------------

def _results(name):
    design = load_design(EX / name)
    return design, [decide_mechanism_claim(design, c, Options()) for c in design.claims]


@pytest.mark.parametrize("name", ["3rps.toml", "3upu.toml", "bennett.toml"])
def test_catalog_verdicts_and_certificates(name):
    design, results = _results(name)
    for claim, res in zip(design.claims, results):
        assert res.verdict is claim.expect, (claim.index, res.reason, res.figures)
        if res.certificate is not None:
            report = check_document(seal(res.certificate))
            assert report.valid, report.reasons
            assert report.verdict == res.verdict.value


def _cert(name, index):
    design, results = _results(name)
    return copy.deepcopy(results[index].certificate)


def _invalid(doc):
    report = check_document(seal(doc))
    assert not report.valid
    return report.reasons


def test_forged_verdict_rejected():
    doc = _cert("3rps.toml", 3)          # mobility 3: PROVED
    doc["verdict"] = "REFUTED"
    assert any("verdict" in r for r in _invalid(doc))


def test_forged_claim_rejected():
    doc = _cert("3rps.toml", 3)
    doc["claim"]["equals"] = 4           # same data, claimed mobility 4 PROVED
    assert any("verdict" in r for r in _invalid(doc))


def test_forged_rank_rejected():
    doc = _cert("3rps.toml", 2)          # platform.wrenches rank 3 (doubled 6)
    doc["data"]["system"]["rank"] = 8
    _invalid(doc)


def test_forged_joint_axis_rejected():
    doc = _cert("3rps.toml", 3)
    doc["design"]["legs"][0]["joints"][0]["axis"] = ["0", "1", "0"]   # the wrenches no longer reciprocal
    assert any("reciprocal" in r for r in _invalid(doc))


def test_forged_wrench_rejected():
    doc = _cert("3upu.toml", 2)
    doc["data"]["legs"][1]["wrenches"] = doc["data"]["legs"][0]["wrenches"]
    _invalid(doc)


def test_forged_type_witness_rejected():
    doc = _cert("3rps.toml", 5)          # platform wrenches 2-0-1-∞, indefinite pitch form
    pf = doc["data"]["pitch_form"]
    if "positive" in pf:
        pf["positive"], pf["negative"] = pf["negative"], pf["positive"]
    else:
        pf["zero"] = False
    _invalid(doc)


def test_dependent_radicands_rejected():
    doc = _cert("3rps.toml", 3)
    doc["design"]["radicals"] = {"sqrt3": 3, "sqrt12": 12}
    assert any("perfect square" in r for r in _invalid(doc))


def test_generic_claim_undecided():
    design, results = _results("3rps.toml")
    gen = [r for c, r in zip(design.claims, results) if c.fields.get("generic")]
    assert gen and all(r.verdict is Verdict.UNDECIDED and "symbolic" in r.reason for r in gen)
