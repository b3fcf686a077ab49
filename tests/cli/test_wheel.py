"""The distribution: the wheel holds every subpackage and module, and each imports from the wheel alone
(installed into a fresh folder, ahead of the editable checkout) — a subpackage missing from pyproject's
package list would be absent here while the editable install still finds it."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FOLDERS = {"kinecert": "kinecert", "verify": "kinecert/verify", "search": "kinecert/search",
           "certificates": "kinecert/certificates"}


def _source_modules() -> set[str]:
    out = set()
    for folder, target in FOLDERS.items():
        for path in (REPO / folder).rglob("*.py"):
            out.add(f"{target}/{path.relative_to(REPO / folder).as_posix()}")
    return out


def test_the_wheel_installs_and_every_module_imports_from_it(tmp_path):
    source = tmp_path / "source"   # a copy: building writes build/ and *.egg-info into the source tree
    ignore = shutil.ignore_patterns(".venv", ".git", "build", "*.egg-info", "__pycache__", ".hypothesis",
                                    ".pytest_cache", "kinecert-out", "catalog", "golden", "results")
    shutil.copytree(REPO, source, ignore=ignore)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path / "dist"), str(source)],
                   check=True, capture_output=True)
    (wheel,) = (tmp_path / "dist").glob("kinecert-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        packaged = {name for name in archive.namelist() if name.endswith(".py")}
        assert "kinecert/certificates/schema.json" in archive.namelist()
    assert _source_modules() <= packaged, sorted(_source_modules() - packaged)
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    modules = sorted(name[:-3].replace("/", ".").removesuffix(".__init__") for name in packaged
                     if not name.endswith("__main__.py"))
    code = ("import importlib, sys\n"
            f"sys.path.insert(0, {str(target)!r})\n"
            f"for name in {modules!r}:\n"
            "    module = importlib.import_module(name)\n"
            f"    assert module.__file__.startswith({str(target)!r}), (name, module.__file__)\n"
            "print(len(sys.modules))\n")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, cwd=tmp_path)
