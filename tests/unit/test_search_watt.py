"""search/watt.py: Watt-I2 synthesis after Luo & Dai eqs. (13a)–(13c). A planted Watt-I2 through 15 points
(14 besides the first, the square case) is certified (slow: 154 unknowns); through 16 points rounded to
1e-4 (over-determined, Luo & Dai's "30 equations in 29 variables" case) the planted design is a near miss
that exclusion refutes with a certificate the checker accepts; degenerate solutions (conditions
(23)–(24)) are not kept."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from kinecert.certificates.check import check_document
from kinecert.search import watt as wt
from kinecert.search.problems import make_problem
from kinecert.search.spec import parse_spec
from kinecert.search.triage import CERTIFIED_DESIGN, REFUTED_NEAR_MISS, triage

JOINTS = {"G1": 0j, "G3": 4 + 0j, "J12": 1.2 + 0.9j, "J23": 3.6 + 2.8j, "J25": 2.8 + 4.6j, "Q": 1.5 + 6.0j,
          "J37": 5.6 + 1.6j, "J75": 4.9 + 4.9j}


def planted(npoints: int, digits: int):
    x, pts = wt.planted_vector(JOINTS, np.linspace(0.3, 2.5, npoints - 1))
    q = 10 ** digits
    exact = [[str(Fraction(round(p.real * q), q)), str(Fraction(round(p.imag * q), q))] for p in pts]
    doc = {"format": "kinecert.synthesis/1", "linkage": "watt-i2", "points": exact, "bounds": {"max_length": 30}}
    return make_problem(parse_spec(doc, "w.toml")), x


@pytest.fixture(scope="module")
def fifteen():
    return planted(15, 9)


def test_the_planted_watt_design_solves_eqs_13a_to_13c(fifteen):
    problem, x = fifteen
    assert (problem.nvars, problem.neqs, problem.shape) == (154, 154, "square")
    assert float(np.max(np.abs(problem.batched.residual(x[None, :])[0]))) < 1e-7
    assert problem.accept(x)
    g = wt.joints(x, problem.points[0])
    assert abs(g["G1"] - JOINTS["G1"]) < 1e-12 and abs(g["J75"] - JOINTS["J75"]) < 1e-12


def test_sixteen_rounded_points_make_the_planted_design_a_refuted_near_miss():
    problem, x = planted(16, 4)
    assert (problem.nvars, problem.neqs, problem.shape) == (164, 165, "over")
    out = triage(problem, x)
    assert out["verdict"] == REFUTED_NEAR_MISS, out.get("reason")
    report = check_document(out["certificate"])
    assert report.valid and report.claim == {"kind": "no-root"}, report.reasons
    assert out["box_radius_log2"] >= -40


def test_luo_and_dai_degeneracy_conditions_are_not_kept(fifteen):
    problem, x = fifteen
    for zero in ("3", "6"):                                      # Z3 = 0, Z6 = 0 (conditions (23), (24))
        y = x.copy()
        i = int(zero) - 1
        y[2 * i:2 * i + 2] = 0
        assert "degenerate" in problem.reject_reason(y)
    y = x.copy()
    y[2:4] = -x[6:8]                                              # Z2 + Z4 = 0 (condition (23))
    assert "Z2 + Z4 = 0" in problem.reject_reason(y)


@pytest.mark.slow
def test_the_planted_watt_design_through_15_points_is_certified(fifteen):
    problem, x = fifteen
    out = triage(problem, x)
    assert out["verdict"] == CERTIFIED_DESIGN, out["reason"]
    assert check_document(out["certificate"]).valid


def test_a_watt_design_becomes_a_linkage_file_that_kinecert_reads(fifteen, tmp_path):
    """Five bars, three attached points (J25 on link 2, J37 on link 3, Q on link 5), the crank G1-J12 over
    the crank angles of the precision points: one degree of freedom, loaded by kinecert as it is."""
    from kinecert.formats import load_design
    from kinecert.search.linkagefile import write_linkage_file

    problem, x = fifteen
    path = write_linkage_file(problem, x, tmp_path / "w.toml", name="planted Watt-I2")
    design = load_design(path)
    assert design.format == "kinecert.linkage/1" and design.name == "planted Watt-I2"
    assert design.claims[0].kind == "straight-line"
    text = path.read_text()
    for bar, length in (("G1-J12", abs(JOINTS["J12"] - JOINTS["G1"])), ("J37-J75", abs(JOINTS["J75"] - JOINTS["J37"])),
                        ("J25-J75", abs(JOINTS["J75"] - JOINTS["J25"]))):
        line = next(ln for ln in text.splitlines() if ln.startswith(f'"{bar}"'))
        assert abs(float(line.split('"')[3]) - length) < 1e-12
    assert 'J12 = { near = ["1.2", "0.9"] }' in text        # the first driver value is the first point's
    assert 'range = ["643501/1000000", "1571751/500000"]' in text    # crank angles 0.6435 + [0, 2.5]


def test_a_watt_design_with_a_bar_of_length_zero_has_no_linkage_file(fifteen, tmp_path):
    from kinecert.search.linkagefile import write_linkage_file

    problem, x = fifteen
    y = x.copy()
    y[2:4] = 0                                                   # Z2 = 0: the bar J12-J23 vanishes
    with pytest.raises(ValueError, match="Z2"):
        write_linkage_file(problem, y, tmp_path / "w.toml", name="degenerate")
    assert not (tmp_path / "w.toml").exists()


@pytest.mark.slow
def test_the_straight_line_decider_refutes_the_planted_watt_file(fifteen, tmp_path):
    """The planted points are not collinear: an exact claim without a line, REFUTED (three certified
    tracer positions off any line), through kinecert's own decider on the written file."""
    from kinecert.search.linkagefile import decide_linkage_file, write_linkage_file

    problem, x = fifteen
    out = decide_linkage_file(write_linkage_file(problem, x, tmp_path / "w.toml", name="planted"))
    assert out["verdict"] == "REFUTED", out
