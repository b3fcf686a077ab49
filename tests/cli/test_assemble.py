"""End-to-end: ``kinecert assemble FILE [--plot PNG] [--json]`` (every certified assembly of a linkage), and
``kinecert check`` reporting which assembly its verdict is about (the ``assembly`` figure)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LINKAGES = ROOT / "examples" / "linkages"
BY_INDEX = LINKAGES / "peaucellier-by-index.toml"


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "kinecert", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def _inside(interval: dict, value) -> bool:
    return Fraction(interval["lo"]) <= value <= Fraction(interval["hi"])


def test_text_lists_every_assembly_and_the_choice(tmp_path):
    proc = run("assemble", BY_INDEX, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "4 assemblies at θ = -1/2 rad, certified" in out
    rows = [line for line in out.splitlines() if re.match(r"^[ *] \[\d\] ", line)]
    assert [line[:5] for line in rows] == ["  [0]", "  [1]", "  [2]", "* [3]"]
    assert rows[3].count(" = [") == 3 and "P = [3.37499999, 3.37500001]" in rows[3]
    assert "chosen: assembly 3 of 4 (assembly = 3 in the design file)" in out
    assert out.count("not assemblies (a continuum of configurations): where B = A") == 2


def test_json_and_plot(tmp_path):
    proc = run("assemble", BY_INDEX, "--json", "--plot", "thumbs.png", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    (record,) = [json.loads(line) for line in proc.stdout.splitlines()]
    assert record["count"] == 4 and record["theta"] == {"value": "-1/2", "unit": "rad"}
    assert record["chosen"] == {"index": 3, "of": 4, "chosen_by": "assembly", "why": "assembly = 3 in the design file"}
    assert record["choice_error"] is None and record["plot"] == "thumbs.png"
    assert [a["chosen"] for a in record["assemblies"]] == [False, False, False, True]
    chosen = record["assemblies"][3]["positions"]
    assert _inside(chosen["P"]["x"], Fraction(27, 8))          # the inverse of C, on x = 27/8
    assert _inside(chosen["O"]["x"], 0) and _inside(chosen["Q"]["x"], 1)
    assert set(chosen) == {"O", "Q", "C", "A", "B", "P"}
    png = (tmp_path / "thumbs.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


def test_a_file_that_does_not_choose_is_listed_and_exits_2(tmp_path):
    text = BY_INDEX.read_text().replace("assembly = 3\n", "")
    (tmp_path / "open.toml").write_text(text)
    proc = run("assemble", "open.toml", cwd=tmp_path)
    assert proc.returncode == 2
    assert "4 assemblies" in proc.stdout and "* [" not in proc.stdout
    assert "not chosen: assembly: 4 assemblies at θ = -1/2 rad: choose one with `assembly = N`" in proc.stdout
    proc = run("assemble", "open.toml", "--json", cwd=tmp_path)
    record = json.loads(proc.stdout)
    assert proc.returncode == 2 and record["chosen"] is None and record["choice_error"]["field"] == "assembly"
    # check refuses it as bad input (exit 2), naming the field
    proc = run("check", "open.toml", "--json", "--out", "certs", cwd=tmp_path)
    assert proc.returncode == 2 and json.loads(proc.stdout)["error"]["field"] == "assembly"
    assert not (tmp_path / "certs").exists()


def test_bars_that_cannot_close(tmp_path):
    text = (LINKAGES / "peaucellier.toml").read_text().replace('"O-A" = "3"', '"O-A" = "1/10"')
    (tmp_path / "short.toml").write_text(text)
    proc = run("assemble", "short.toml", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    assert "bars: bars O-A and A-C cannot reach from O to C: |OC| ≥ 1.93" in proc.stderr
    proc = run("assemble", "short.toml", "--json", cwd=tmp_path)
    record = json.loads(proc.stdout)
    assert proc.returncode == 2 and record["error"]["field"] == "bars"
    assert record["error"]["message"].startswith("bars O-A and A-C cannot reach from O to C")
    proc = run("check", "short.toml", "--json", cwd=tmp_path)
    assert proc.returncode == 2 and "cannot reach from O to C" in json.loads(proc.stdout)["error"]["message"]


def test_not_a_linkage(tmp_path):
    shutil.copy(ROOT / "examples" / "robots" / "3rpr-fk.toml", tmp_path / "robot.toml")
    proc = run("assemble", "robot.toml", cwd=tmp_path)
    assert proc.returncode == 2 and "format: assemble needs a kinecert.linkage/1 file" in proc.stderr
    proc = run("assemble", "missing.toml", cwd=tmp_path)
    assert proc.returncode == 2 and "cannot read the file" in proc.stderr


def test_check_reports_the_assembly_figure(tmp_path):
    proc = run("check", BY_INDEX, "--json", "--out", "certs", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    (claim,) = json.loads(proc.stdout)["claims"]
    assert claim["verdict"] == "PROVED"
    assert claim["figures"]["assembly"] == {"index": 3, "of": 4, "chosen_by": "assembly"}
    assert run("recheck", "certs", cwd=tmp_path).returncode == 0
