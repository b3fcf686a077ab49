"""End-to-end tests of the ``kinecert`` command line (subprocesses, real files, exit statuses)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "robots" / "3rpr-fk.toml"


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "kinecert", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def checked(tmp_path_factory):
    """One `kinecert check --json` run of the 3-RPR example, shared by the tests below."""
    work = tmp_path_factory.mktemp("check")
    shutil.copy(EXAMPLE, work / "3rpr-fk.toml")
    proc = run("check", "3rpr-fk.toml", "--json", cwd=work)
    return work, proc


def _reference_pose():
    import mpmath

    with mpmath.workdps(40):
        def equations(x, y, t):
            c, s = mpmath.cos(t), mpmath.sin(t)
            return [x**2 + y**2 - 50, (x + 4*c - 10)**2 + (y + 4*s)**2 - 26,
                    (x + 2*c - 2*s - 3)**2 + (y + 2*s + 2*c - 10)**2 - 25]
        x, y, t = mpmath.findroot(equations, (3.37, 6.2, -0.8))
        return {"x": +x, "y": +y, "theta": +t}


def _contains(enc, value):
    import mpmath

    with mpmath.workdps(40):
        return mpmath.mpf(enc["lo"]) <= value <= mpmath.mpf(enc["hi"])


def test_version():
    proc = run("--version", cwd=ROOT)
    assert proc.returncode == 0
    assert proc.stdout.startswith("kinecert ")


def test_check_json_proves_the_two_poses(checked):
    work, proc = checked
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 1
    record = json.loads(lines[0])
    assert record["format"] == "kinecert.robot/1"
    (claim,) = record["claims"]
    assert claim["verdict"] == "PROVED" and claim["expect"] == "PROVED" and claim["reason"] is None
    assert claim["figures"]["count"] == 2
    poses = claim["figures"]["fk_solutions"]
    # containment of the literature values (5, 5, 0) and (3.369707132, 6.216516219, -0.8067834380)
    def inside(enc, value, slack=0.0):
        return float(enc["lo"]) - slack <= value <= float(enc["hi"]) + slack
    assert any(inside(p["x"], 5) and inside(p["y"], 5) and inside(p["theta"], 0) for p in poses)
    # the literature's "about (3.369707132, 6.216516219, -0.8067834380)" agrees to 5e-9; the enclosure
    # must contain the 40-digit reference exactly
    assert any(inside(p["x"], 3.369707132, 5e-9) and inside(p["y"], 6.216516219, 5e-9)
               and inside(p["theta"], -0.8067834380, 5e-9) for p in poses)
    ref = _reference_pose()
    assert any(all(_contains(p[k], ref[k]) for k in ("x", "y", "theta")) for p in poses)
    # tightness: every enclosure narrower than 1e-12
    assert all(float(p[k]["hi"]) - float(p[k]["lo"]) < 1e-12 for p in poses for k in ("x", "y", "theta"))
    assert claim["certificate"] == "kinecert-out/3rpr-fk.0.forward-kinematics.json"
    assert (work / claim["certificate"]).is_file()


def test_recheck_accepts_the_written_certificate(checked):
    work, _ = checked
    proc = run("recheck", "kinecert-out", "--json", cwd=work)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    report = json.loads(proc.stdout.splitlines()[0])
    assert report["valid"] and report["kind"] == "paving" and report["verdict"] == "PROVED"
    assert report["unverified_assumptions"]  # the modelling assumption is printed, never hidden


def test_recheck_rejects_a_tampered_certificate(checked, tmp_path):
    work, _ = checked
    cert = work / "kinecert-out" / "3rpr-fk.0.forward-kinematics.json"
    doc = json.loads(cert.read_text())
    doc["claim"]["count"] = 3
    bad = tmp_path / "tampered.json"
    bad.write_text(json.dumps(doc))
    proc = run("recheck", bad, cwd=tmp_path)
    assert proc.returncode == 1
    assert "INVALID" in proc.stdout


def test_recheck_unreadable_is_exit_2(tmp_path):
    (tmp_path / "junk.json").write_text("{not json")
    proc = run("recheck", tmp_path / "junk.json", cwd=tmp_path)
    assert proc.returncode == 2


def test_wrong_expectation_exits_1(tmp_path):
    text = EXAMPLE.read_text().replace("count = 2", "count = 3")
    (tmp_path / "three.toml").write_text(text)
    proc = run("check", "three.toml", "--json", cwd=tmp_path)
    assert proc.returncode == 1
    claim = json.loads(proc.stdout)["claims"][0]
    assert claim["verdict"] == "REFUTED" and claim["expect"] == "PROVED"
    assert claim["certificate"] is not None


@pytest.mark.parametrize("edit, field", [
    (("length = 5", 'length = "inf"'), "legs[2].length"),
    (("length = 5", 'length = "nan"'), "legs[2].length"),
    (("length = 5", "length = -5"), "legs[2].length"),
    (("count = 2", "count = -1"), "claims[0].count"),
    (('x = [-20, 20]', 'x = [20, -20]'), "workspace.x"),
    (('architecture = "3-RPR"', 'architecture = "4-RPR"'), "architecture"),
    (('format = "kinecert.robot/1"', 'format = "kinecert.robot/9"'), "format"),
    (("[workspace]", "[workspace]\nz = [0, 1]"), "workspace.z"),
])
def test_bad_input_names_file_and_field_and_exits_2(tmp_path, edit, field):
    old, new = edit
    text = EXAMPLE.read_text()
    assert old in text
    (tmp_path / "bad.toml").write_text(text.replace(old, new, 1))
    shutil.copy(EXAMPLE, tmp_path / "good.toml")
    proc = run("check", ".", "--json", cwd=tmp_path)
    assert proc.returncode == 2
    lines = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [Path(r["file"]).name for r in lines] == ["bad.toml", "good.toml"]  # sorted, the good one still runs
    assert lines[0]["error"]["field"] == field
    assert lines[1]["claims"][0]["verdict"] == "PROVED"
    # nothing half-written for the bad file
    assert not list((tmp_path / "kinecert-out").glob("bad.*"))


def test_invalid_toml_is_bad_input(tmp_path):
    (tmp_path / "broken.toml").write_text("format = \n")
    proc = run("validate", "broken.toml", "--json", cwd=tmp_path)
    assert proc.returncode == 2
    assert json.loads(proc.stdout)["error"]["message"].startswith("not valid TOML")


def test_validate_does_no_proofs(tmp_path):
    proc = run("validate", EXAMPLE, "--json", cwd=tmp_path)
    assert proc.returncode == 0
    record = json.loads(proc.stdout)
    assert record["claims"] == [{"id": 0, "kind": "forward-kinematics", "expect": "PROVED"}]
    assert not (tmp_path / "kinecert-out").exists()


def test_usage_errors_exit_2(tmp_path):
    assert run("check", tmp_path / "missing.toml", cwd=tmp_path).returncode == 2
    assert run("frobnicate", cwd=tmp_path).returncode == 2
    assert run("check", EXAMPLE, "--seconds", "-1", cwd=tmp_path).returncode == 2
    assert run(cwd=tmp_path).returncode == 2


def test_budget_exhaustion_is_undecided_with_a_reason(tmp_path):
    proc = run("check", EXAMPLE, "--json", "--max-boxes", "50", cwd=tmp_path)
    assert proc.returncode == 1
    claim = json.loads(proc.stdout)["claims"][0]
    assert claim["verdict"] == "UNDECIDED"
    assert "budget" in claim["reason"]
    assert claim["certificate"] is None


def test_table_output_without_json(tmp_path):
    proc = run("check", EXAMPLE, cwd=tmp_path)
    assert proc.returncode == 0
    assert "PROVED" in proc.stdout
    assert proc.stderr == ""  # no progress bar off a terminal


def test_search_lists_unverified_candidates(tmp_path):
    proc = run("search", "fk", EXAMPLE, "--starts", "300", "--json", cwd=tmp_path)
    assert proc.returncode == 0
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert rows and all(r["verified"] is False for r in rows)


def test_plot_writes_a_png(tmp_path):
    proc = run("plot", EXAMPLE, "-o", tmp_path / "fk.png", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "fk.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_and_search_refuse_bad_input_with_exit_2(tmp_path):
    (tmp_path / "bad.toml").write_text('format = "kinecert.robot/1"\nname = 3\n')
    for verb in (["plot"], ["search", "fk"]):
        proc = run(*verb, "bad.toml", cwd=tmp_path)
        assert proc.returncode == 2
        assert "bad.toml" in proc.stderr


@pytest.mark.parametrize("theta, count", [('["-1", "1/2"]', 2), ('["-1/2", "1/2"]', 1), ('["1/10", "1"]', 0)])
def test_theta_range_counts_the_poses_inside_it(tmp_path, theta, count):
    """The two poses have θ = 0 and θ ≈ -0.8068: a θ range keeps those inside it, and the
    certificate (a paving of the whole circle; the checker places the roots on the arc) passes."""
    text = EXAMPLE.read_text().replace('theta = "all"', f"theta = {theta}").replace("count = 2", f"count = {count}")
    (tmp_path / "arc.toml").write_text(text)
    proc = run("check", "arc.toml", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    claim = json.loads(proc.stdout)["claims"][0]
    assert claim["verdict"] == "PROVED" and claim["figures"]["count"] == count
    recheck = run("recheck", claim["certificate"], "--json", cwd=tmp_path)
    assert recheck.returncode == 0, recheck.stdout
    assert not any("θ" in text for text in json.loads(recheck.stdout)["unverified_assumptions"])
