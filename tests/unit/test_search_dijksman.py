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
from kinecert.search.linkagefile import dijksman_member, write_linkage_file
from kinecert.search.lm import LMOptions, deflated_search
from kinecert.search.problems import make_problem
from kinecert.search.spec import load_spec
from kinecert.search.triage import REFUTED_NEAR_MISS, UNDECIDED, triage

SPEC = Path(__file__).resolve().parents[2] / "examples" / "synthesis" / "planted-dijksman.synthesis"
OPTIONS = LMOptions(iterations=300, batch=64)


@pytest.fixture(scope="module")
def problem():
    return make_problem(load_spec(SPEC))


def search(problem, rows):
    X0 = problem.sample(np.random.default_rng(problem.spec.seed), problem.spec.starts)[rows]
    return deflated_search(problem.lm_system, X0, OPTIONS, scale=problem.scale, accept=problem.accept)


def assert_non_degenerate_through_the_points(problem, found):
    x = found.x
    assert found.residual < 1e-10
    assert float(np.max(np.abs(problem.batched.residual(x[None, :])[0]))) < 1e-10
    assert all(abs(v) > problem.min_length for v in x[[0, 1, 2, 4, 5]])          # a, b, c, f, g
    assert np.hypot(x[8], x[9] - x[7]) > problem.min_length                      # |D − A|


def check_proves_the_line(problem, x, tmp_path, capsys):
    path = write_linkage_file(problem, x, tmp_path / "found.toml", name="searched Dijksman")
    text = path.read_text()
    assert 'line = ["0", "1", "-5/8"]' in text and "tolerance" not in text     # the exact claim
    out = tmp_path / "certs"
    main(["check", "--quiet", "--json", "--seconds", "60", "--out", str(out), str(path)])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert rows and "PROVED" in json.dumps(rows), rows
    certs = sorted(out.glob("found.*.json"))
    assert certs
    for cert in certs:
        report = check_document(json.loads(cert.read_text()))
        assert report.valid, report.reasons


def test_eight_seeded_starts_reach_a_dijksman_linkage_and_check_proves_its_line(problem, tmp_path, capsys):
    """Starts 48..55 of the spec's seeded draw (start 53 reaches the family; ~0.5 s search, ~1 s check)."""
    found, counts = search(problem, slice(48, 56))
    assert found, counts
    for f in found:
        assert_non_degenerate_through_the_points(problem, f)
        assert dijksman_member(problem, f.x) is not None
    out = triage(problem, found[0].x)     # the float's own box: no exact solution in it, or undecided
    assert out["verdict"] in (UNDECIDED, REFUTED_NEAR_MISS) and "positive-dimensional solution set" in out["note"]
    if out["verdict"] == REFUTED_NEAR_MISS:
        assert check_document(out["certificate"]).valid
    check_proves_the_line(problem, found[0].x, tmp_path, capsys)


@pytest.mark.slow
def test_the_spec_s_random_starts_reach_dijksman_linkages(problem, tmp_path, capsys):
    """All the spec's seeded starts (64; ~4 s): every accepted root is non-degenerate, on the Dijksman
    family, and the first one's line is proved. Measured yield (loaded machine): 21 seeds x 64 starts
    gave 4 roots on the Dijksman family (2 accepted, 2 with a link beyond bounds.max_length), no
    degenerate root; the other starts hit the 300-iteration cap."""
    found, counts = search(problem, slice(None))
    assert found, counts
    for f in found:
        assert_non_degenerate_through_the_points(problem, f)
        assert dijksman_member(problem, f.x) is not None
    check_proves_the_line(problem, found[0].x, tmp_path, capsys)
