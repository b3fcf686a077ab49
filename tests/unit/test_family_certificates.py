"""Family certificates (kind family-norm): verify/linkages/family_spec.py + family_catalog.py produce them,
certificates/check/family.py re-verifies them; forgeries are rejected (issue 16)."""

from __future__ import annotations

import copy
import math
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.certificates.check import family as checker
from kinecert.certificates.check.reading import Limits
from kinecert.verify.linkages import family_catalog as catalog
from kinecert.verify.linkages import family_spec as spec
from linkage_texts import peaucellier_text  # noqa: E402  (tests/ is on sys.path)


@pytest.fixture(scope="module")
def peaucellier():
    family = catalog.PEAUCELLIER
    result = spec.prove(family)
    assert result.proved and result.depth == 1
    return spec.certificate(family, result)


def _forged(doc, edit):
    doc = copy.deepcopy(doc)
    edit(doc)
    return check_document(seal(doc))


def test_local_lemmas_hold():
    assert checker.local_lemmas() == []


def test_peaucellier_family_certificate_is_valid(peaucellier):
    report = check_document(peaucellier)
    assert report.valid, report.reasons
    assert report.kind == "family-norm" and report.verdict == "PROVED"
    assert report.claim["line"] == ["2*q", "0", "-L^2 + r^2"] and report.claim["level"] == 1
    assert "every one of the 2 conjugate assemblies" in report.established
    assert "q != 0" in report.established


@pytest.mark.parametrize("name", ["hart-inversor", "hart-a-frame", "sylvester-kempe"])
def test_fast_families_are_valid(name):
    family = catalog.FAMILIES[name]
    result = spec.prove(family)
    assert result.proved, result.failed
    report = check_document(spec.certificate(family, result))
    assert report.valid, report.reasons


def test_hart_a_frame_is_dijksman_with_c_equal_a_and_d_2b():
    base, subs, conditions = catalog.SPECIALISATIONS["hart-a-frame"]
    checks = spec.check_specialisation(base, catalog.HART_A_FRAME, subs, conditions)
    assert [ok for _, ok in checks] == [True, True, True]
    # the checks can fail: Dijksman itself with c = a, d = 2b is not Dijksman with c = 2a
    wrong = spec.check_specialisation(base, catalog.HART_A_FRAME, {"c": "2*a", "d": "2*b"}, conditions)
    assert not all(ok for _, ok in wrong)


def test_forged_line_is_rejected(peaucellier):
    def edit(doc):
        doc["data"]["line"][2] = "-L^2 + 2*r^2"
        doc["claim"]["line"][2] = "-L^2 + 2*r^2"
    report = _forged(peaucellier, edit)
    assert not report.valid and any(r.startswith("data.line") for r in report.reasons)


def test_forged_claim_only_is_rejected(peaucellier):
    report = _forged(peaucellier, lambda doc: doc["claim"]["line"].__setitem__(0, "q"))
    assert not report.valid and any(r.startswith("claim.line") for r in report.reasons)


def test_forged_bar_length_is_rejected(peaucellier):
    bars = peaucellier["data"]["bars"]
    i = next(i for i, (p, q, _) in enumerate(bars) if {p, q} == {"A", "P"})   # not a bar by construction

    def edit(doc):
        doc["data"]["bars"][i][2] = "2*r^2"
        doc["claim"]["bars"][i][2] = "2*r^2"
    report = _forged(peaucellier, edit)
    assert not report.valid and any(r.startswith(f"data.bars[{i}]") for r in report.reasons)


def test_forged_dyad_length_with_its_bars_breaks_the_line(peaucellier):
    """The arm length changed in the construction and in its (by-construction) bars: the bars hold, the line
    does not (P is then the inverse in another circle)."""
    def edit(doc):
        for step in doc["data"]["steps"]:
            if "dyad" in step:
                step["dyad"]["d1sq"] = "4*L^2"
        for data in (doc["data"], doc["claim"]):
            for bar in data["bars"]:
                if bar[2] == "L^2":
                    bar[2] = "4*L^2"
    report = _forged(peaucellier, edit)
    assert not report.valid and any(r.startswith("data.line") for r in report.reasons)


def test_forged_region_is_rejected(peaucellier):
    def drop(doc):   # without q != 0 the line 2q x + ... = 0 is not justified a line
        doc["data"]["region"]["nonzero"] = []
        doc["claim"]["nonzero"] = []
    report = _forged(peaucellier, drop)
    assert not report.valid and any(r.startswith("data.line") for r in report.reasons)

    def empty(doc):  # a stated region the witness does not lie in
        doc["data"]["region"]["positive"].append("-q")
        doc["claim"]["positive"].append("-q")
    report = _forged(peaucellier, empty)
    assert not report.valid and any(r.startswith("data.witness") for r in report.reasons)


def test_forged_level_is_rejected():
    """Hart's A-frame: only the relative norm over Q's radical vanishes; claiming every conjugate (level 2)
    is false."""
    family = catalog.HART_A_FRAME
    doc = spec.certificate(family, spec.prove(family))

    def edit(d):
        d["data"]["level"] = 2
        d["claim"]["level"] = 2
    report = _forged(doc, edit)
    assert not report.valid and any(r.startswith("data.line") for r in report.reasons)


def test_work_limit(peaucellier):
    report = check_document(peaucellier, Limits(max_family_work=100))
    assert not report.valid and report.unreadable and "family work" in report.reasons[0]


def test_bad_structure_names_the_field(peaucellier):
    report = _forged(peaucellier, lambda doc: doc["data"]["steps"][3]["dyad"].__setitem__("from", ["O", "Nope"]))
    assert not report.valid and report.reasons[0].startswith("data.steps[3].dyad.from[1]")


# --------------------------------------------------------------- instances inside the region specialise it
def _peaucellier_instance(L, r, q):
    return spec.specialise(catalog.PEAUCELLIER, name="instance", title="instance", params=(),
                           subs={"L": str(L), "r": str(r), "q": str(q)}, witness=(0, ()))


@settings(max_examples=8, deadline=None)
@given(st.integers(4, 8), st.integers(1, 6), st.integers(1, 4))
def test_instances_specialise_the_family(r4, d4, q4):
    """Random (L, r, q) with L > r > 0, q > 0: the family's construction at those values (exact composition)
    satisfies every bar and puts P on the family's line at those values."""
    r, q = Fraction(r4, 4), Fraction(q4, 4)
    L = r + Fraction(d4, 4)
    instance = _peaucellier_instance(L, r, q)
    assert spec.prove(instance).proved
    checks = spec.check_specialisation(catalog.PEAUCELLIER, instance, {"L": str(L), "r": str(r), "q": str(q)})
    assert all(ok for _, ok in checks)
    assert spec.certificate_data(instance)["line"] == [spec._text(2 * q), "0", spec._text(r * r - L * L)]


@pytest.mark.slow
@settings(max_examples=3, deadline=None)
@given(st.integers(4, 8), st.integers(2, 6))
def test_instances_agree_with_the_per_instance_proof(r4, d4):
    """Random instances (q = 1, 1 <= r <= 2, r + 1/2 <= L <= r + 3/2: assembled over θ in [-1/2, 1/2]): the
    per-instance proof (kinecert check: tower-norm with the branch pin; the family-instance path, on by
    default, turned off) PROVES the family's line."""
    from kinecert.api import check
    from kinecert.verify.linkages import family_instance

    r, q = Fraction(r4, 4), Fraction(1)
    L = r + Fraction(d4, 4)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(family_instance, "ENABLED", False)
        claim = check(peaucellier_text(q, L, r)).claims[0]
    assert claim.verdict == "PROVED" and claim.certificate["kind"] == "tower-norm"
    assert check_document(claim.certificate).valid
    # the family's line (2q, 0, r^2 - L^2) at the instance, scaled to a = 1, is the instance's proved line
    assert claim.certificate["data"]["line"] == ["1", "0", spec._text((r * r - L * L) / (2 * q))]


def test_tau_at_integers_path(monkeypatch):
    """Past SYMBOLIC_TRY term multiplications the checker sets τ to integers (degree bound + 1 of them): the
    same decisions, valid and forged."""
    monkeypatch.setattr(checker, "SYMBOLIC_TRY", 10)
    family = catalog.HART_A_FRAME
    doc = spec.certificate(family, spec.prove(family))
    report = check_document(doc)
    assert report.valid and "integer values of tau" in report.established

    def edit(d):
        d["data"]["level"] = 2
        d["claim"]["level"] = 2
    report = _forged(doc, edit)
    assert not report.valid and any(r.startswith("data.line") and "at tau = " in r for r in report.reasons)


def test_mutations_of_every_number_are_rejected(peaucellier):
    """A small campaign: polynomials of the construction (the pivot M, the crank, a dyad), a bar by construction,
    an expanded bar and the line, each plus 1 (claim kept equal to the data where it copies them): never a valid
    certificate."""
    targets = []
    for k, step in enumerate(peaucellier["data"]["steps"]):
        kind = next(key for key in step if key != "name")
        if kind == "fixed":
            targets += [("steps", k, kind, i) for i in range(2)]
        elif kind == "crank":
            targets.append(("steps", k, kind, "radius"))
        elif kind == "dyad":
            targets += [("steps", k, kind, "d1sq"), ("steps", k, kind, "d2sq")]
    targets = targets[2:6] + [("bars", 1), ("bars", 5)] + [("line", i) for i in range(3)]   # one of each kind
    for target in targets:
        def edit(doc, target=target):
            if target[0] == "steps":
                _, k, kind, key = target
                doc["data"]["steps"][k][kind][key] += " + 1"
            elif target[0] == "bars":
                for where in (doc["data"], doc["claim"]):
                    where["bars"][target[1]][2] += " + 1"
            else:
                for where in (doc["data"], doc["claim"]):
                    where["line"][target[1]] += " + 1"
        report = _forged(peaucellier, edit)
        assert not report.valid, target


@pytest.mark.slow
@pytest.mark.parametrize("name", ["bricard", "dijksman"])
def test_heavy_families_are_valid(name):
    """Bricard (case (d)) and Dijksman (case (e)): the relative norm over Q's radical, τ at integers in the
    checker (tens of seconds to minutes)."""
    family = catalog.FAMILIES[name]
    result = spec.prove(family)
    assert result.proved, result.failed
    report = check_document(spec.certificate(family, result))
    assert report.valid, report.reasons


@settings(max_examples=5, deadline=None)
@given(st.integers(5, 12), st.integers(1, 4), st.integers(1, 3), st.integers(1, 3))
def test_hart_instances_specialise_the_family(l4, d4, m4, k):
    """Random Hart's inversors (l > s > 0, m > 0, mu in {1/4, 1/2, 3/4}): the family at those values."""
    s, m, mu = Fraction(l4, 4), Fraction(m4, 4), Fraction(k, 4)
    l = s + Fraction(d4, 4)
    subs = {"l": str(l), "s": str(s), "m": str(m), "mu": str(mu)}
    instance = spec.specialise(catalog.HART, name="instance", title="instance", params=(), subs=subs, witness=(0, ()))
    assert spec.prove(instance).proved
    line = spec.certificate_data(instance)["line"]
    c = mu - mu * mu
    assert line == [spec._text(2 * m * c), "0", spec._text(-(l * l - s * s) * c * c)]


@pytest.mark.parametrize("name, values", [
    ("peaucellier", {"L": 3, "r": Fraction(3, 2), "q": 1}),
    ("hart-inversor", {"l": 20, "s": 13, "m": 4, "mu": Fraction(1, 2)}),
    ("sylvester-kempe", {"l": 20, "s": 13, "m": 4, "al": Fraction(1, 2), "be": Fraction(1, 4)}),
])
def test_catalog_instances_lie_on_the_family_line(name, values):
    """The bundled example of each unscaled family: its claimed line is the family's line at its dimensions."""
    import tomllib
    from pathlib import Path

    from kinecert.certificates.canonical import parse_polynomial

    family = catalog.FAMILIES[name]
    text = (Path(__file__).resolve().parents[2] / "examples" / "linkages" / f"{name}.toml").read_text()
    claimed = [Fraction(str(v)) for v in tomllib.loads(text)["claims"][0]["line"]]
    line = []
    for t in spec.certificate_data(family)["line"]:
        p = parse_polynomial(t, family.params)
        line.append(sum((c * math.prod(Fraction(values[v]) ** e for v, e in zip(family.params, exps))
                         for exps, c in p.items()), Fraction(0)))
    ratio = next(a / b for a, b in zip(line, claimed) if b)
    assert [a - ratio * b for a, b in zip(line, claimed)] == [0, 0, 0]


def test_degree_limit(peaucellier):
    report = check_document(peaucellier, Limits(max_tower_degree=5))
    assert not report.valid and report.unreadable and "degree bound" in report.reasons[0]


def test_degenerate_dyad_is_not_a_vacuous_proof(peaucellier):
    """A dyad from a point to itself makes every coordinate of its point 0 (all identities vacuous): the witness
    check refuses it."""
    def edit(doc):
        doc["data"]["steps"][3]["dyad"]["from"] = ["O", "O"]
        doc["data"]["steps"][4]["dyad"]["from"] = ["O", "O"]
    report = _forged(peaucellier, edit)
    assert not report.valid and any(r.startswith("data.witness") for r in report.reasons)
