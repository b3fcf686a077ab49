"""The reference certificates of the bundled examples (certificates/catalog/, `make certificates`).

Every catalog certificate must pass the independent checker, and re-deciding an example must give
byte-identical certificates (canonical bytes, deterministic search), so the catalog cannot drift.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from kinecert.certificates.check import check_file

ROOT = Path(__file__).resolve().parents[2]
CATALOG = sorted((ROOT / "certificates" / "catalog").glob("*.json"))
EXAMPLES = sorted((ROOT / "examples").rglob("*.toml"))


def test_every_example_has_catalog_certificates():
    import tomllib

    stems = {p.name.split(".")[0] for p in CATALOG}
    decided = {p.stem for p in EXAMPLES
               if any(c.get("expect", "PROVED") != "UNDECIDED" for c in tomllib.loads(p.read_text()).get("claims", []))}
    assert decided <= stems


# certificates re-checked only under `make test-slow` (none today: each re-checks in a few seconds at most)
SLOW_TO_RECHECK: set = set()


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.slow) if p.name in SLOW_TO_RECHECK else p
                                  for p in CATALOG], ids=lambda p: p.name)
def test_catalog_certificate_is_valid(path):
    report = check_file(path)
    assert report.valid, report.reasons
    assert report.verdict in ("PROVED", "REFUTED") or (report.verdict, report.kind) == ("UNDECIDED", "partial")


def _decide_as_make_certificates(root: Path, example: str) -> Path:
    """Decide ``example`` as ``make certificates`` does — from a working directory holding examples/, into
    certificates/catalog/ — but below ``root``: certificates name their design file relative to their own
    folder, so the same layout gives the same bytes."""
    root.mkdir(parents=True, exist_ok=True)
    (root / "examples").symlink_to(ROOT / "examples")
    proc = subprocess.run([sys.executable, "-m", "kinecert", "check", example, "--quiet",
                           "--out", "certificates/catalog"], capture_output=True, text=True, timeout=600, cwd=root)
    assert proc.returncode == 0, proc.stderr
    return root / "certificates" / "catalog"


def test_redeciding_gives_byte_identical_certificates(tmp_path):
    example = "examples/robots/3rpr-fk.toml"
    name = "3rpr-fk.0.forward-kinematics.json"
    first, second = ((_decide_as_make_certificates(tmp_path / run, example) / name).read_bytes()
                     for run in ("one", "two"))
    assert first == second
    catalog = ROOT / "certificates" / "catalog" / name
    assert first == catalog.read_bytes(), "certificates/catalog is stale: run `make certificates`"


def test_catalog_verdicts_are_the_examples_expectations():
    """Every claim of every example has the verdict its file expects in the catalog (UNDECIDED: a partial
    certificate of what was established, or none)."""
    import tomllib

    from kinecert.certificates.check import load_certificate

    for example in EXAMPLES:
        doc = tomllib.loads(example.read_text())
        for i, claim in enumerate(doc.get("claims", [])):
            expect = claim.get("expect", "PROVED")
            cert = ROOT / "certificates" / "catalog" / f"{example.stem}.{i}.{claim['kind']}.json"
            if expect == "UNDECIDED":
                assert not cert.exists() or load_certificate(cert)["kind"] == "partial", cert
            else:
                assert load_certificate(cert)["verdict"] == expect, cert


def test_redeciding_a_linkage_gives_its_catalog_certificate(tmp_path):
    name = "peaucellier.0.straight-line.json"
    out = _decide_as_make_certificates(tmp_path, "examples/linkages/peaucellier.toml")
    assert (out / name).read_bytes() == (ROOT / "certificates" / "catalog" / name).read_bytes(), \
        "certificates/catalog is stale: run `make certificates`"
