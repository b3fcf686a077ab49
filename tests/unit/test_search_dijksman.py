"""Planted Stephenson-I of the Dijksman family (issue 14): twelve points of the line y = 5/8 traced by
examples/linkages/dijksman.toml (examples/synthesis/planted-dijksman.synthesis). Random starts of the
searcher reach a non-degenerate Dijksman linkage through all twelve points (a member of a positive-
dimensional solution set, never asserted to be the planted one); it is written as a linkage file (the
exact Dijksman member next to the float design) and `kinecert check` proves its exact straight-line
claim, with a certificate the independent checker accepts."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from kinecert.certificates.check import check_document
from kinecert.cli import main
from kinecert.search.campaign import Campaign, Design, first_stage
from kinecert.search.linkagefile import dijksman_member, write_linkage_file
from kinecert.search.lm import LMOptions, deflated_search
from kinecert.search.problems import make_problem
from kinecert.search.spec import load_spec
from kinecert.search.triage import REFUTED_NEAR_MISS, UNDECIDED, triage
from kinecert.verify.linkages.passes import points_passed

SPEC = Path(__file__).resolve().parents[2] / "examples" / "synthesis" / "planted-dijksman.synthesis"


@pytest.fixture(scope="module")
def problem():
    return make_problem(load_spec(SPEC))


def search(problem, seed, rows):
    """What ``campaign.run_chunk`` runs, on ``rows`` of chunk 0 of ``seed``'s draw: the point continuation
    (``first_points``; its first stage treats every start alone, so a row gives what it gives in the whole
    chunk), then the deflated search on all twelve points."""
    X0 = problem.sample(np.random.default_rng([seed, 0]), problem.spec.chunk)[rows]
    opts = LMOptions(batch=128, iterations=problem.spec.iterations)
    X, _, first = first_stage(problem, X0, opts)
    found, counts = deflated_search(problem.lm_system, X, opts, scale=problem.scale, accept=problem.accept)
    return found, {**counts, **first}


def assert_non_degenerate_through_the_points(problem, found):
    x = found.x
    assert found.residual < 1e-10
    assert float(np.max(np.abs(problem.batched.residual(x[None, :])[0]))) < 1e-10
    assert all(abs(v) > problem.min_length for v in x[[0, 1, 2, 4, 5]])          # a, b, c, f, g
    assert np.hypot(x[8], x[9] - x[7]) > problem.min_length                      # |D − A|


def check_proves_the_line(problem, x, tmp_path, capsys):
    check_proves_the_line_file(write_linkage_file(problem, x, tmp_path / "found.toml", name="searched Dijksman"),
                               tmp_path, capsys)


def check_proves_the_line_file(path, tmp_path, capsys):
    text = path.read_text()
    assert 'line = ["0", "1", "-5/8"]' in text and "tolerance" not in text     # the exact claim
    out = tmp_path / "certs"
    main(["check", "--quiet", "--json", "--seconds", "60", "--out", str(out), str(path)])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert rows and "PROVED" in json.dumps(rows), rows
    certs = sorted(out.glob(f"{path.stem}.*.json"))
    assert certs
    for cert in certs:
        report = check_document(json.loads(cert.read_text()))
        assert report.valid, report.reasons


@pytest.fixture(scope="module")
def reached(problem):
    """Starts 0..3 of seed 2's chunk 0 (start 1 reaches the family; ~0.5 s search)."""
    found, counts = search(problem, 2, slice(0, 4))
    assert found, counts
    return found


@pytest.fixture(scope="module")
def reached_chain(problem):
    """The member the searcher found before the point continuation (seed 20's draw of 64 starts, rows
    48..55, 300 plain LM iterations on all twelve points; start 53; ~0.5 s): one motion through the
    twelve points crosses θ = π, so its line certificate is a chain of chart segments, which
    ``points_passed`` reads (the members above prove their line in one chart)."""
    X0 = problem.sample(np.random.default_rng(20), 64)[48:56]
    found, counts = deflated_search(problem.lm_system, X0, LMOptions(iterations=300, batch=64), scale=problem.scale,
                                    accept=problem.accept)
    assert found, counts
    return found


@pytest.mark.parametrize("seed", [8, 12])
def test_other_seeds_reach_the_family_within_their_first_four_starts(problem, seed):
    """Not one chosen seed: measured, 12 of 3,072 starts of seeds 1-12 reach a Dijksman member (one or
    more in 9 of the 12 seeds; seeds 2, 8 and 12 at starts 1, 2 and 3). ~0.3 s a seed."""
    found, counts = search(problem, seed, slice(0, 4))
    assert found, counts
    for f in found:
        assert_non_degenerate_through_the_points(problem, f)
        assert dijksman_member(problem, f.x) is not None


def test_four_seeded_starts_reach_a_dijksman_linkage_and_triage_notes_the_family(problem, reached):
    for f in reached:
        assert_non_degenerate_through_the_points(problem, f)
        assert dijksman_member(problem, f.x) is not None
    out = triage(problem, reached[0].x)     # the float's own box: no exact solution in it, or undecided
    assert out["verdict"] in (UNDECIDED, REFUTED_NEAR_MISS) and "positive-dimensional solution set" in out["note"]
    assert out["family"] == "dijksman"
    if out["verdict"] == REFUTED_NEAR_MISS:
        assert check_document(out["certificate"]).valid


def test_the_design_record_carries_the_straight_line_verdict_of_the_exact_member_written(problem, reached_chain,
                                                                                         tmp_path):
    """The campaign's record of the family candidate: the exact member's file, the decider's PROVED with a
    certificate the independent checker accepts, the driver range of one motion through all twelve points
    (the float sweep's), and the points that motion provably passes: all twelve (from the certificate's
    branch pieces, and for point 0, 6.4e-4 from the tracer's turning point on the line, a Krawczyk witness
    on the branch at the crank angle where the sweep puts the tracer farthest)."""
    x = reached_chain[0].x
    c = Campaign(problem.spec, tmp_path / "r.jsonl", starts=1)
    d = Design("c0-0", x, problem.design_key(x), problem.cognate_key(x), 0, reached_chain[0].residual, None)
    rec = c._design_record(d, triage(problem, x))
    assert rec["family"] == "dijksman" and rec["linkage"].endswith("r.linkages/c0-0.toml")
    sl = rec["straight_line"]
    assert sl["verdict"] == "PROVED" and sl["exact"] is True and "not evidence" in sl["decided"]
    text = Path(rec["linkage"]).read_text()
    assert 'line = ["0", "1", "-5/8"]' in text and "tolerance" not in text          # the exact claim
    assert f'range = ["{sl["driver_range"][0]}", "{sl["driver_range"][1]}"]' in text
    assert sl["points_passed_float"] == list(range(12)) and sl["points"] == 12
    assert sl["points_passed_proved"] == list(range(12))
    doc = json.loads(Path(sl["certificate"]).read_text())
    assert doc["claim"]["tolerance"] is None and check_document(doc).valid    # the independent checker accepts it
    assert points_passed(doc, problem.spec.points) == list(range(1, 12))   # the pieces alone: not point 0
    forged = dict(doc, claim=dict(doc["claim"], range=[doc["claim"]["range"][0], "3"]))   # a longer stroke
    assert not check_document(forged).valid                                              # rejected by the checker
    assert points_passed(dict(doc, verdict="UNDECIDED"), problem.spec.points) is None     # nothing concluded
    assert points_passed(dict(doc, claim=dict(doc["claim"], tolerance="1/1000")), problem.spec.points) is None


@pytest.mark.slow
def test_kinecert_search_on_the_example_finds_the_candidate_and_proves_its_line(tmp_path, capsys, monkeypatch):
    """`kinecert search examples/synthesis/planted-dijksman.synthesis` as a user runs it (1,024 starts, 8 first
    points, 200 iterations; ~65 s loaded): designs on the Dijksman family (measured: two, c1-0 and c2-0),
    the line of one exact member PROVED over one motion through every precision point (c1-0's stays
    UNDECIDED: its certified branch stops near a singular configuration before the end of the driver range
    the float sweep chose); every certificate rechecks."""
    monkeypatch.chdir(tmp_path)
    assert main(["search", str(SPEC), "--json", "--quiet", "--out", "r.jsonl"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    summary, designs = rows[-1], rows[:-1]
    assert summary["designs"] == len(designs) >= 1 and summary["straight_line"]["PROVED"] >= 1
    rec = next(r for r in designs if r.get("family") == "dijksman" and r["straight_line"]["verdict"] == "PROVED")
    assert rec["straight_line"]["points_passed_float"] == list(range(12))
    for cert in sorted(Path("r.certificates").glob("*.json")):
        report = check_document(json.loads(cert.read_text()))
        assert report.valid, (cert, report.reasons)
    check_proves_the_line_file(Path(rec["linkage"]), tmp_path, capsys)


@pytest.mark.slow
def test_a_whole_chunk_s_random_starts_reach_dijksman_linkages(problem, tmp_path, capsys):
    """Seed 6's chunk 0 (256 starts, ~18 s loaded): every accepted root is non-degenerate, on the Dijksman family,
    and the first one's line is proved. Measured (loaded machine, seeds 1-12 x 256 starts): 116 starts of
    the 3,072 reach a root on the eight points of the first stage, 12 of those a Dijksman member on all
    twelve, none degenerate; the others hit the iteration cap on the twelve."""
    found, counts = search(problem, 6, slice(None))
    assert found, counts
    for f in found:
        assert_non_degenerate_through_the_points(problem, f)
        assert dijksman_member(problem, f.x) is not None
    check_proves_the_line(problem, found[0].x, tmp_path, capsys)


def test_a_member_whose_line_is_proved_in_one_chart_gets_the_points_its_motion_passes(problem, reached, tmp_path):
    """The seed-2 member's motion through the twelve points stays in one chart (θ in (1.41, 1.61)): the
    decider proves its line with a single-chart certificate (θ = 2 atan τ, the certificate's own problem),
    which ``points_passed`` reads like a one-segment chain."""
    x = reached[0].x
    c = Campaign(problem.spec, tmp_path / "r.jsonl", starts=1)
    d = Design("c0-0", x, problem.design_key(x), problem.cognate_key(x), 0, reached[0].residual, None)
    sl = c._design_record(d, triage(problem, x))["straight_line"]
    assert sl["verdict"] == "PROVED" and sl["points_passed_float"] == list(range(12))
    doc = json.loads(Path(sl["certificate"]).read_text())
    assert "segments" not in doc["data"]["branch"] and check_document(doc).valid
    assert sl["points_passed_proved"] == list(range(12))


def test_points_passed_reads_a_single_chart_certificate_of_the_catalog():
    """dijksman.toml's certificate (one chart, claim range [-1, 43/64]): the planted points lie on its line at
    crank angles -1 + k (1 + 43/64)/11; the ten inner ones are proved passed, the two at the ends of the range
    (their x rounded to 6 decimals may lie just beyond the stroke) are not claimed."""
    doc = json.loads((Path(__file__).resolve().parents[2] / "certificates" / "catalog"
                      / "dijksman.0.straight-line.json").read_text())
    spec = load_spec(SPEC)
    assert "segments" not in doc["data"]["branch"]
    assert points_passed(doc, spec.points) == list(range(1, 11))
    assert points_passed(dict(doc, data=dict(doc["data"], branch={})), spec.points) is None


def test_a_point_beyond_the_member_s_stroke_leaves_the_range_on_the_points_one_motion_passes(problem, reached_chain):
    """A thirteenth point of the line far beyond what the member's tracer reaches (x = 5): the driver range
    is still one motion, through the twelve it reaches, and the file says why (float sweep, ~0.05 s)."""
    import dataclasses
    from fractions import Fraction

    from kinecert.search.linkagefile import linkage_design

    spec = dataclasses.replace(problem.spec, points=problem.spec.points + ((Fraction(5), Fraction(5, 8)),))
    text, about = linkage_design(make_problem(spec), reached_chain[0].x, "thirteen")
    assert about["exact"] and about["points_passed"] == list(range(12))
    assert "no motion of the member passes all of them" in about["why"] and "0-11" in about["why"]
    assert f'range = ["{about["driver_range"][0]}", "{about["driver_range"][1]}"]' in text
