"""The Python API (kinecert/api.py): kinecert.check / load / recheck, their results as short tables,
figures as exact Python values, certificates that the independent checker accepts, a cheap
``import kinecert``, and the README's tutorial code run as written."""

from __future__ import annotations

import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest

import kinecert
from kinecert.api import Interval
from kinecert.certificates.check import check_document
from kinecert.verify.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
FK = ROOT / "examples" / "robots" / "3rpr-fk.toml"


@pytest.fixture(scope="module")
def fk():
    return kinecert.check(FK)


def test_import_kinecert_is_cheap():
    code = ("import sys, kinecert; print(sorted(m for m in ('flint', 'numpy', 'rich', 'kinecert.api', "
            "'kinecert.verify') if m in sys.modules)); kinecert.check; print('kinecert.api' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split("\n")[:2] == ["[]", "True"]


def test_check_a_path(fk):
    assert fk.path == str(FK) and fk.format == "kinecert.robot/1" and fk.verdicts == ["PROVED"] and fk.as_expected
    (claim,) = fk.claims
    assert claim.index == 0 and claim.kind == "forward-kinematics" and claim.reason is None
    assert claim.figures["count"] == 2 and isinstance(claim.figures["seconds"], Fraction)
    poses = claim.figures["fk_solutions"]
    assert all(isinstance(p["x"], Interval) and isinstance(p["x"].lo, Fraction) for p in poses)
    assert any(5 in p["x"] and 5 in p["y"] and 0 in p["theta"] for p in poses)   # the pose (5, 5, 0), exactly
    assert all(p["x"].width < Fraction(1, 10 ** 12) for p in poses)
    # the sealed certificate, accepted by the independent checker; nothing written without out=
    assert claim.certificate_path is None and claim.certificate["sha256"]
    assert check_document(claim.certificate).valid


def test_results_print_as_short_tables(fk):
    text = repr(fk)
    assert text.startswith(f"kinecert.check: {FK} — 3-RPR forward kinematics (two real poses) (kinecert.robot/1)")
    assert "PROVED" in text and "≈ (3.370, 6.217, -0.807)" in text and text.endswith("1 claim: 1 PROVED — all as expected")
    assert len(text) < 1000 and "sha256" not in text and "preconditioner" not in text
    assert repr(fk.claims[0]).startswith("<claim 0 forward-kinematics: PROVED — 2 poses")
    html = fk._repr_html_()
    assert html.startswith("<div>") and "<table>" in html and "PROVED" in html and len(html) < 3000


def test_check_toml_text_writes_certificates_when_asked(tmp_path):
    text = FK.read_text().replace('name = "3-RPR', 'name = "<b>3-RPR')
    report = kinecert.check(text, out=tmp_path / "certs", max_boxes=100_000)
    assert report.path is None and report.verdicts == ["PROVED"]
    (claim,) = report.claims
    assert claim.certificate_path == tmp_path / "certs" / "design.0.forward-kinematics.json"
    assert claim.certificate["provenance"]["source"]["file"] == "<text>"
    assert "<text>" in repr(report) and "&lt;b&gt;3-RPR" in report._repr_html_() and "<b>3-RPR" not in report._repr_html_()
    checked = kinecert.recheck(tmp_path / "certs")
    assert checked.valid and len(checked) == 1 and repr(checked).startswith("VALID")
    assert repr(checked).endswith("1 of 1 certificate valid") and "<table>" in checked._repr_html_()


def test_budgets_are_caps(tmp_path):
    report = kinecert.check(FK, max_boxes=10)
    assert report.verdicts == ["UNDECIDED"] and "box budget" in report.claims[0].reason
    assert report.claims[0].certificate is None and not report.as_expected
    assert "not as expected: #0 (UNDECIDED, expected PROVED)" in repr(report)


def test_load_and_bad_input():
    design = kinecert.load(FK)
    assert design.format == "kinecert.robot/1" and design.claims[0]["fields"] == {"count": 2}
    assert repr(design).endswith("1 claim: #0 forward-kinematics (expect PROVED)")
    with pytest.raises(InputError) as err:
        kinecert.load(FK.read_text().replace("count = 2", "count = -1"))
    assert err.value.file == "<text>" and err.value.field == "claims[0].count"
    with pytest.raises(InputError):
        kinecert.check(ROOT / "no-such-file.toml")


def test_intervals():
    i = Interval(Fraction(1, 3), Fraction(1, 2), "rad", {"complete": True})
    assert Fraction(2, 5) in i and 0.45 in i and 1 not in i and i.complete and i.unit == "rad"
    assert i.width == Fraction(1, 6) and i.mid == Fraction(5, 12) and str(i) == "[1/3, 1/2] rad"
    assert 10 ** 9 in Interval(Fraction(0), None)
    with pytest.raises(AttributeError):
        i.missing


def _tutorial_code() -> str:
    """The python blocks of the README's section on the Python API, in order."""
    text = (ROOT / "README.md").read_text()
    section = re.search(r"^### \d+\. From Python.*?(?=^##)", text, re.S | re.M)
    assert section, "the README has a section '### N. From Python'"
    blocks = re.findall(r"```python\n(.*?)```", section.group(0), re.S)
    assert blocks
    return "\n".join(blocks)


def test_the_readme_tutorial_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    code = _tutorial_code().replace('"kinecert-out"', repr(str(tmp_path / "kinecert-out")))
    namespace: dict = {}
    exec(compile(code, "README.md (tutorial)", "exec"), namespace)
    # every `# -> value` comment in the tutorial states what the line before it shows
    for expression, expected in re.findall(r"^(\S.*?)\s+# -> (.+)$", code, re.M):
        assert repr(eval(expression, namespace)) == expected, expression
