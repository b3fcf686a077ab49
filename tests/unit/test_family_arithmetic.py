"""The family checker's exact arithmetic (certificates/check/family.py): the Kronecker-packed product is the
schoolbook product, exactly, on every shape it takes (homogeneous factors, exponents in steps, squares, signed
and huge coefficients), and the certificates decide the same with packing forced everywhere (issue 16)."""

from __future__ import annotations

import copy
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.certificates.check import family as checker
from kinecert.certificates.check import family_arith as arith
from kinecert.verify.linkages import family_catalog as catalog
from kinecert.verify.linkages import family_spec as spec

BITS, NV = 8, 4   # τ and three parameters, 8 bits per exponent


def _pack(exps) -> int:
    return sum(e << (i * BITS) for i, e in enumerate(exps))


def _reference(a: dict, b: dict) -> dict:
    """The product by exponent tuples (no packing at all)."""
    out: dict = {}
    unpack = lambda m: tuple((m >> (i * BITS)) & 255 for i in range(NV))   # noqa: E731
    for m1, c1 in a.items():
        for m2, c2 in b.items():
            e = tuple(x + y for x, y in zip(unpack(m1), unpack(m2)))
            out[e] = out.get(e, 0) + c1 * c2
    return {_pack(e): c for e, c in out.items() if c}


@st.composite
def polynomials(draw, homogeneous=None, step=1):
    """Sparse polynomials: exponents below 16 (products below 32 < 2^8), parameter exponents multiples of
    ``step`` where asked, all terms of parameter degree ``homogeneous`` where asked."""
    n = draw(st.integers(1, 40))
    size = draw(st.sampled_from([1, 7, 2 ** 64, 2 ** 300]))
    out = {}
    for _ in range(n):
        tau = draw(st.integers(0, 5))
        p1, p2 = (step * draw(st.integers(0, 7 // step)) for _ in range(2))
        p3 = draw(st.integers(0, 7)) if homogeneous is None else homogeneous - p1 - p2
        if not 0 <= p3 < 16:
            continue
        c = draw(st.integers(-size, size))
        if c:
            out[_pack((tau, p1, p2, p3))] = c
    return out


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_packed_product_is_the_schoolbook_product(data):
    shape = data.draw(st.sampled_from(["plain", "homogeneous", "even", "square"]))
    if shape == "homogeneous":
        a, b = data.draw(polynomials(homogeneous=9)), data.draw(polynomials(homogeneous=12))
    elif shape == "even":
        a, b = data.draw(polynomials(step=2)), data.draw(polynomials(step=2))
    else:
        a = data.draw(polynomials(homogeneous=data.draw(st.sampled_from([None, 10]))))
        b = a if shape == "square" else data.draw(polynomials())
    if not a or not b:
        return
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(arith, "PACK_MIN_GAIN", 0)
        packed = arith.packed_product(a, b, BITS, NV)
    reference = _reference(a, b)
    assert arith.schoolbook_product(a, b) == reference
    if packed is not None:   # None only when every variable has a single exponent (nothing to pack)
        assert packed == reference
    else:
        assert len(a) == 1 and len(b) == 1 or shape == "homogeneous"


def test_packed_product_declines_fractions_and_monomials():
    a = {_pack((0, 1, 0, 0)): Fraction(1, 2), _pack((0, 2, 0, 0)): 1}
    assert arith.packed_product(a, a, BITS, NV) is None
    one = {_pack((1, 1, 1, 1)): 3}
    assert arith.packed_product(one, one, BITS, NV) is None


def test_packed_product_reads_back_every_sign_and_size():
    """Coefficients at the bound's edge: (x - 1)^k-like cancellations and a huge positive and negative."""
    big = 2 ** 500
    a = {_pack((0, 0, e, 10 - e)): (-1) ** e * (big if e % 3 else 1) for e in range(11)}
    b = {_pack((0, 0, e, 4 - e)): (-big if e == 2 else e + 1) for e in range(5)}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(arith, "PACK_MIN_GAIN", 0)
        assert arith.packed_product(a, b, BITS, NV) == _reference(a, b)
        assert arith.packed_product(a, a, BITS, NV) == _reference(a, a)


@pytest.mark.parametrize("name, symbolic_try", [("peaucellier", checker.SYMBOLIC_TRY), ("hart-a-frame", 10)])
def test_certificates_decide_the_same_with_packing_everywhere(monkeypatch, name, symbolic_try):
    """Every product packed that can be (thresholds 0), τ symbolic (Peaucellier) and at integers (Hart's A-frame):
    the valid certificate stays valid and a forged line is still rejected."""
    monkeypatch.setattr(arith, "PACK_MIN_PAIRS", 0)
    monkeypatch.setattr(arith, "PACK_MIN_GAIN", 0)
    family = catalog.FAMILIES[name]
    doc = spec.certificate(family, spec.prove(family))
    forged = copy.deepcopy(doc)
    for where in (forged["data"], forged["claim"]):
        where["line"][2] += " + 1"
    monkeypatch.setattr(checker, "SYMBOLIC_TRY", symbolic_try)
    report = check_document(doc)
    assert report.valid, report.reasons
    report = check_document(seal(forged))
    assert not report.valid and any(r.startswith("data.line") for r in report.reasons)


@pytest.mark.slow
def test_forged_dijksman_line_is_rejected():
    """Case (e) with its line moved by d^3: rejected on the τ-at-integers path (the packed products)."""
    family = catalog.DIJKSMAN
    doc = spec.certificate(family, spec.prove(family))
    for where in (doc["data"], doc["claim"]):
        where["line"][2] += " + d^3"
    report = check_document(seal(doc))
    assert not report.valid and any(r.startswith("data.line") and "at tau = " in r for r in report.reasons)
