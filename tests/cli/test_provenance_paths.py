"""Certificates name their design file relative to the certificate's own folder (issue 10): moving the
folder of designs and certificates together keeps the name valid."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_the_design_file_is_named_relative_to_the_certificate(tmp_path):
    project = tmp_path / "project"
    (project / "designs").mkdir(parents=True)
    shutil.copy(REPO / "examples" / "linkages" / "scott-russell.toml", project / "designs" / "sr.toml")
    subprocess.run([sys.executable, "-m", "kinecert", "check", "designs/sr.toml", "--out", "out/certs", "--quiet"],
                   cwd=project, check=True, capture_output=True)
    moved = tmp_path / "moved"
    shutil.move(project, moved)
    cert = moved / "out" / "certs" / "sr.0.straight-line.json"
    prov = json.loads(cert.read_text(encoding="utf-8"))["provenance"]
    (name, digest), = prov["inputs"].items()
    assert name == "../../designs/sr.toml" and prov["source"]["file"] == name
    design = (cert.parent / name).resolve()
    assert hashlib.sha256(design.read_bytes()).hexdigest() == digest
    assert os.path.exists(design)
