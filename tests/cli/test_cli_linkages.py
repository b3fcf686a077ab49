"""End-to-end: ``kinecert check`` / ``recheck`` on linkage designs (issue 4), bad input, figures."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import mpmath
import pytest

ROOT = Path(__file__).resolve().parents[2]
LINKAGES = ROOT / "examples" / "linkages"


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "kinecert", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def checked(tmp_path_factory):
    """One `kinecert check --json` run over three catalog files (exact, approximate, perturbed)."""
    work = tmp_path_factory.mktemp("linkages")
    for name in ("peaucellier", "watt", "peaucellier-perturbed"):
        shutil.copy(LINKAGES / f"{name}.toml", work / f"{name}.toml")
    proc = run("check", "peaucellier.toml", "watt.toml", "peaucellier-perturbed.toml", "--json", "--out", "certs",
               cwd=work)
    return work, proc, {json.loads(line)["file"]: json.loads(line) for line in proc.stdout.splitlines()}


def test_verdicts_figures_and_certificates(checked):
    work, proc, records = checked
    assert proc.returncode == 0, proc.stderr
    exact = records["peaucellier.toml"]["claims"][0]
    assert exact["verdict"] == "PROVED" and exact["figures"]["exact_method"] == "family-instance"
    assert exact["figures"]["family"] == "peaucellier" and exact["figures"]["per_instance_pin"] is False
    assert exact["figures"]["line"] == {"a": "1", "b": "0", "c": "-27/8"}
    assert exact["figures"]["max_deviation"] == {"lo": "0", "hi": "0"}
    assert exact["figures"]["branch_range_covered"]["complete"] and exact["figures"]["singularities"] == []
    watt = records["watt.toml"]["claims"]
    assert [c["verdict"] for c in watt] == ["PROVED", "REFUTED"]
    lo, hi = (mpmath.mpf(watt[0]["figures"]["max_deviation"][k]) for k in ("lo", "hi"))
    assert 0 < hi - lo <= 1e-9 * hi * 1.01                        # refined to 1e-9 relative
    off = records["peaucellier-perturbed.toml"]["claims"][0]
    assert off["verdict"] == "REFUTED" and mpmath.mpf(off["figures"]["max_deviation"]["lo"]) > 0
    for record in records.values():
        for claim in record["claims"]:
            assert (work / claim["certificate"]).exists()


def test_recheck_accepts_every_written_certificate(checked):
    work, _, _ = checked
    proc = run("recheck", "certs", cwd=work)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("VALID") == 4 and "INVALID" not in proc.stdout


def test_a_claim_range_over_a_dead_centre_is_undecided_with_the_covered_range(tmp_path):
    shutil.copy(LINKAGES / "peaucellier-dead-centre.toml", tmp_path / "d.toml")
    proc = run("check", "d.toml", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    claim = json.loads(proc.stdout)["claims"][0]
    assert claim["verdict"] == "UNDECIDED" and claim["certificate"].endswith("d.0.straight-line.json")
    partial = json.loads((tmp_path / claim["certificate"]).read_text())   # relative to the working directory
    assert partial["kind"] == "partial" and partial["verdict"] == "UNDECIDED"   # what was established
    covered = claim["figures"]["branch_range_covered"]
    assert not covered["complete"] and float(covered["hi"]) < 1.4456   # the dead centre is at θ ≈ 1.44556
    (sing,) = claim["figures"]["singularities"]
    assert float(sing["lo"]) <= 1.44556 <= float(sing["hi"]) + 1e-3


PEAUCELLIER = (LINKAGES / "peaucellier.toml").read_text()


def _edit(pattern, replacement):
    def apply(text):
        new, n = re.subn(pattern, replacement, text, count=1, flags=re.M)
        assert n == 1, pattern
        return new
    return apply


BAD = [
    ("bars cannot close", _edit(r'^"O-A" = .*$', '"O-A" = "1/10"'), "bars"),
    ("zero length", _edit(r'^"O-A" = .*$', '"O-A" = 0'), "bars.O-A"),
    ("negative length", _edit(r'^"O-A" = .*$', '"O-A" = -3'), "bars.O-A"),
    ("dof 2", _edit(r'^"B-P" = .*$', ''), "bars"),
    ("unknown name", _edit(r'^"O-A" = (.*)$', r'"O-Z" = \1'), "bars.O-Z"),
    ("duplicate bar", _edit(r'^"O-A" = (.*)$', r'"O-A" = \1' + '\n"A-O" = 3'), "bars.A-O"),
    ("nan", _edit(r'^"O-A" = .*$', '"O-A" = nan'), "bars.O-A"),
    ("inf", _edit(r'^"O-A" = .*$', '"O-A" = inf'), "bars.O-A"),
    ("fixed-fixed bar disagrees", _edit(r'^"O-A" = (.*)$', r'"O-A" = \1' + '\n"O-Q" = 2'), "bars.O-Q"),
]


@pytest.mark.parametrize("what, edit, field", BAD, ids=[b[0] for b in BAD])
def test_bad_input_exits_2_naming_the_field_and_writes_nothing(tmp_path, what, edit, field):
    (tmp_path / "bad.toml").write_text(edit(PEAUCELLIER))
    proc = run("check", "bad.toml", "--json", "--out", "certs", cwd=tmp_path)
    assert proc.returncode == 2, (what, proc.stdout, proc.stderr)
    record = json.loads(proc.stdout)
    assert record["error"]["field"].startswith(field), record
    assert not (tmp_path / "certs").exists()
