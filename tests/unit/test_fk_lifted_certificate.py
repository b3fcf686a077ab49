"""The checker reads forward-kinematics certificates in the lifted formulation (design.formulation = "lifted":
the leg vectors e{i}x, e{i}y as unknowns, certificates/check/models.py robot_model) and rejects forgeries of
what its count argument rests on: the e-domains, the equations, the unknowns and their order, the legs
that are lifted."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import pytest

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify.designfile import Design
from kinecert.verify.robots.check import FK_FORMULATION, decide_robot_claim
from kinecert.verify.robots.model import parse_robot
from kinecert.verify.verdicts import Options

ROOT = Path(__file__).resolve().parents[2]
FK = ROOT / "examples" / "robots" / "3rpr-fk.toml"


@pytest.fixture(scope="module")
def lifted_certificate() -> dict:
    assert FK_FORMULATION == "lifted"
    doc = tomllib.loads(FK.read_text())
    name, robot, claims = parse_robot(doc, "examples/robots/3rpr-fk.toml")
    design = Design("examples/robots/3rpr-fk.toml", doc["format"], name, robot, claims, "0" * 64)
    result = decide_robot_claim(design, claims[0], Options(seconds=30))
    assert result.certificate is not None, result.reason
    return seal(result.certificate)


def recheck(doc: dict, edit) -> list[str]:
    forged = copy.deepcopy(doc)
    forged.pop("sha256", None)
    edit(forged)
    report = check_document(seal(forged))
    assert not report.valid, "the forgery was accepted"
    return report.reasons


def test_the_lifted_certificate_is_accepted_and_its_sentence_counts_poses(lifted_certificate):
    doc = lifted_certificate
    assert doc["design"]["formulation"] == "lifted"
    assert doc["problem"]["variables"] == ["x", "y", "c", "s", "e2x", "e2y", "e3x", "e3y"]
    assert doc["design"]["radicals"] == {}   # sqrt(50), sqrt(26) only enter squared
    report = check_document(doc)
    assert report.valid, report.reasons
    assert report.verdict == "PROVED"
    assert "has exactly 2 forward-kinematics pose(s) (x, y, θ) with x in [-20, 20], y in [-20, 20]" \
        in report.established


def _domain(k, lo, hi):
    def edit(d):
        d["data"]["domain"][k] = [lo, hi]
    return edit


@pytest.mark.parametrize("edit", [
    _domain(6, "-5/16", "5/16"),     # leg 3: l/L = 5/16 exactly: u^2 = l^2/L^2 is not strictly greater
    pytest.param(_domain(7, "-21/64", "5/16"), marks=pytest.mark.slow),    # one end only
    _domain(4, "-1/4", "11/32"),     # leg 2: (1/4)^2 < 26/256
    pytest.param(_domain(5, "1/64", "11/32"), marks=pytest.mark.slow),     # a range that does not hold 0
])
def test_an_aux_range_too_small_is_rejected(lifted_certificate, edit):
    reasons = recheck(lifted_certificate, edit)
    assert any("leg-vector unknown" in r for r in reasons), reasons


def _equation(k, text):
    def edit(d):
        d["problem"]["equations"][k] = text
    return edit


@pytest.mark.parametrize("edit", [
    _equation(1, "-x - 1/4*c + e2x + 9/16"),            # a linear equation's constant
    pytest.param(_equation(2, "-y - 1/4*c + e2y"), marks=pytest.mark.slow),      # s replaced by c
    pytest.param(_equation(3, "e2x^2 + e2y^2 - 1/8"), marks=pytest.mark.slow),   # the squared length
    lambda d: d["design"]["legs"][1].update(length_squared="27"),
])
def test_a_changed_equation_is_rejected(lifted_certificate, edit):
    reasons = recheck(lifted_certificate, edit)
    assert any("problem.equations" in r for r in reasons), reasons


def _swap_variables(d):
    v = d["problem"]["variables"]
    v[4], v[5] = v[5], v[4]


def _formulation(value):
    def edit(d):
        if value is None:
            del d["design"]["formulation"]
        else:
            d["design"]["formulation"] = value
    return edit


def _lift_leg_one(d):
    """Leg 1 (platform point (0, 0)) lifted as well: e1x, e1y with their three equations (a true system,
    but not the model the checker rebuilds: a leg at (0, 0) keeps its expanded equation)."""
    p = d["problem"]
    p["variables"] = ["x", "y", "c", "s", "e1x", "e1y"] + p["variables"][4:]
    p["equations"] = ["-x + e1x", "-y + e1y", "e1x^2 + e1y^2 - 25/128"] + p["equations"][1:]
    d["data"]["domain"] = d["data"]["domain"][:4] + [["-23/32", "23/32"]] * 2 + d["data"]["domain"][4:]


@pytest.mark.parametrize("edit", [_swap_variables, _formulation(None), _formulation("factored"),
                                  _lift_leg_one])
def test_unknowns_not_of_the_lifted_model_are_rejected(lifted_certificate, edit):
    reasons = recheck(lifted_certificate, edit)
    assert any("problem.variables" in r or "design.formulation" in r for r in reasons), reasons
