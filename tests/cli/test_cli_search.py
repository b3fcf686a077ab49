"""`kinecert search FILE`: a synthesis campaign from the command line (JSON lines, certificates that
`kinecert recheck` accepts, resume, progress, bad input exit 2 with nothing written); `search fk` stays."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PLANTED = ROOT / "examples" / "synthesis" / "planted-fourbar.synthesis"


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "kinecert", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    work = tmp_path_factory.mktemp("search")
    (work / "s.toml").write_text(PLANTED.read_text().replace("starts = 2000", "starts = 16\nchunk = 8"))
    proc = run("search", "s.toml", "--json", "--out", "r.jsonl", cwd=work)
    return work, proc


def test_a_synthesis_search_prints_designs_and_a_summary_as_json_lines(searched):
    work, proc = searched
    assert proc.returncode == 0, proc.stderr
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    summary = rows[-1]
    assert summary["starts"] == 16 and summary["results"] == "r.jsonl"
    designs = rows[:-1]
    assert len(designs) == summary["designs"] > 0
    assert all(d["file"] == "s.toml" and d["verdict"] in ("CERTIFIED_DESIGN", "UNDECIDED") for d in designs)
    assert summary["verdicts"]["CERTIFIED_DESIGN"] == sum(d["verdict"] == "CERTIFIED_DESIGN" for d in designs)
    assert "certified" in proc.stderr and "starts 16/16" in proc.stderr     # progress lines


def test_the_certificates_of_a_search_recheck_valid(searched):
    work, _ = searched
    proc = run("recheck", "r.certificates", cwd=work)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "VALID" in proc.stdout and "INVALID" not in proc.stdout


def test_running_again_resumes_reruns_nothing_and_prints_the_verdict_table(searched):
    work, first = searched
    before = (work / "r.jsonl").read_text()
    proc = run("search", "s.toml", "--quiet", "--out", "r.jsonl", cwd=work)
    assert proc.returncode == 0, proc.stderr
    assert (work / "r.jsonl").read_text() == before          # every chunk and design already recorded
    certified = json.loads(first.stdout.splitlines()[-1])["verdicts"]["CERTIFIED_DESIGN"]
    assert f"CERTIFIED_DESIGN   {certified:>6}" in proc.stdout and "Roberts-cognate classes" in proc.stdout
    assert proc.stderr == ""                                 # --quiet: no progress


@pytest.mark.parametrize("edit, field, value", [
    (('linkage = "four-bar"', 'linkage = "watt-ii"'), "linkage", "watt-ii"),
    (('["0.663356", "4.317165"]', '["0.663356", "four"]'), "points[1][1]", "four"),
    (("seed = 0", "seed = 0\niterations = -5"), "iterations", "-5"),
])
def test_bad_synthesis_input_exits_2_naming_file_field_value_and_writes_nothing(tmp_path, edit, field, value):
    (tmp_path / "bad.toml").write_text(PLANTED.read_text().replace(*edit))
    proc = run("search", "bad.toml", "--out", "r.jsonl", cwd=tmp_path)
    assert proc.returncode == 2
    assert "bad.toml" in proc.stderr and field in proc.stderr and value in proc.stderr
    assert not (tmp_path / "r.jsonl").exists()


def test_another_search_in_the_results_file_is_bad_input(searched, tmp_path):
    work, _ = searched
    (tmp_path / "s.toml").write_text((work / "s.toml").read_text().replace("seed = 0", "seed = 1"))
    (tmp_path / "r.jsonl").write_text((work / "r.jsonl").read_text())
    proc = run("search", "s.toml", "--out", "r.jsonl", "--quiet", cwd=tmp_path)
    assert proc.returncode == 2 and "r.jsonl" in proc.stderr and "--out" in proc.stderr


def test_usage_errors_exit_2(tmp_path):
    proc = run("search", "a.toml", "b.toml", cwd=tmp_path)
    assert proc.returncode == 2 and "usage" in proc.stderr


def test_the_synthesis_example_of_the_docs_parses_and_certifies(tmp_path):
    import re

    from kinecert.search.campaign import Campaign
    from kinecert.search.spec import parse_spec

    text = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")
    examples = re.findall(r"^```synthesis\n(.*?)^```", text, re.S | re.M)
    assert examples
    import tomllib

    for body in examples:
        spec = parse_spec(tomllib.loads(body), "doc.toml")
        c = Campaign(spec, tmp_path / "doc.jsonl", starts=8)
        summary = c.run()
        assert summary["verdicts"]["CERTIFIED_DESIGN"] > 0
