"""verify/linkages/exact.py: the tower-norm proof on Peaucellier's linkage and its failures."""

from __future__ import annotations

import tomllib
from fractions import Fraction

import pytest

from kinecert.verify.linkages.construction import NotConstructible, plan
from kinecert.verify.linkages.model import branch, parse_linkage, tracer_position
from kinecert.verify.linkages.exact import prove_on_line

from linkage_texts import PEAUCELLIER  # noqa: E402  (tests/ is on sys.path)
LINE = (Fraction(1), Fraction(0), Fraction(-27, 8))


def _linkage(doc):
    _, linkage, _ = parse_linkage(doc, "test.toml")
    return linkage, branch(linkage, linkage.assembly)


@pytest.fixture(scope="module")
def peaucellier():
    return _linkage(tomllib.loads(PEAUCELLIER))


def test_peaucellier_is_proved_with_the_rhombus_conjugate_identical(peaucellier):
    linkage, br = peaucellier
    result = prove_on_line(linkage, linkage.assembly, br, tracer_position(linkage, "P"), LINE)
    assert result.status == "proved", result.reason
    assert result.depth == 2                            # B reuses A's square root (its conjugate)
    assert [s.kind for s in result.steps] == ["fixed", "fixed", "crank", "dyad", "dyad", "dyad"]
    # the relative norm over P's own root already vanishes (level 1): only the conjugate P -> C (the
    # rhombus' other vertex, certainly off the line at the pin) is separated; the full-norm route, with
    # {P, C, C, P} and the identical flip of both roots, is tested by tests/unit/test_check_tower.py
    assert result.pin["level"] == 1 and result.pin["identical"] == []
    piece = br.pieces[result.pin["piece"]]
    assert piece.t_lo <= result.pin["t"] <= piece.t_hi


@pytest.mark.parametrize("c", [Fraction(-27, 8) + Fraction(1, 1000), Fraction(-3)])
def test_a_wrong_line_is_never_proved(peaucellier, c):
    linkage, br = peaucellier
    result = prove_on_line(linkage, linkage.assembly, br, tracer_position(linkage, "P"), (Fraction(1), Fraction(0), c))
    assert result.status == "off-line"


def test_the_other_rhombus_vertex_is_not_on_the_line(peaucellier):
    linkage, br = peaucellier
    result = prove_on_line(linkage, linkage.assembly, br, tracer_position(linkage, "A"), LINE)
    assert result.status == "off-line"


@pytest.mark.parametrize("bar", ["O-A", "A-P", "Q-C"])
def test_one_bar_length_off_by_a_thousandth_is_never_proved(bar):
    doc = tomllib.loads(PEAUCELLIER)
    doc["bars"][bar] = str(Fraction(str(doc["bars"][bar])) + Fraction(1, 1000))
    linkage, br = _linkage(doc)
    result = prove_on_line(linkage, linkage.assembly, br, tracer_position(linkage, "P"), LINE)
    assert result.status != "proved"


def test_irrational_data_are_not_constructible_exactly():
    doc = tomllib.loads(PEAUCELLIER)
    doc["joints"]["O"] = {"fixed": ["sqrt(2)/1000", 0]}
    doc["bars"]["Q-C"] = "1 - sqrt(2)/1000"
    linkage, br = _linkage(doc)
    with pytest.raises(NotConstructible, match="irrational"):
        plan(linkage, linkage.assembly)
    result = prove_on_line(linkage, linkage.assembly, br, tracer_position(linkage, "P"), LINE)
    assert result.status == "undecided" and "irrational" in result.reason
