"""The import rules of the layout (verify/README.md), read from the source with ast.

verify/arith imports nothing of kinecert but verify.errors and the certificate serialiser; verify/solve
imports arith; a domain (verify/linkages, verify/robots, ...) imports arith, solve and the claim
interface (the modules at the top of verify/), never another domain; the claim interface never imports a
domain; nothing outside kinecert/ imports the command line (kinecert/*.py, kinecert/plots); verify/ never
imports search/; the independent checker (certificates/check/) imports only the standard library,
mpmath, certificates.canonical and itself.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = {"verify": "kinecert.verify", "search": "kinecert.search", "certificates": "kinecert.certificates",
            "kinecert": "kinecert"}
INTERFACE = {"designfile", "verdicts", "figures", "errors", "strategies", "testing"}
LIBRARY_OF_THE_FACE = ("kinecert.verify", "kinecert.search", "kinecert.certificates")


def module_name(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join([PACKAGES[parts[0]]] + parts[1:])


def imports(root: Path, path: Path) -> list[tuple[int, str, list[str]]]:
    """(line, absolute module, imported names) of every import in the file, relative ones resolved."""
    name = module_name(root, path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [a.name for a in node.names]
            if node.level:
                base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
                if not node.module:   # from . import a, b: each name is a module
                    out += [(node.lineno, f"{mod}.{n}", []) for n in names]
                    continue
            else:
                mod = node.module
            out.append((node.lineno, mod, names))
    return out


def layer(module: str) -> str:
    """arith, solve, interface, domain:<name>, verify, search, check, certificates, face or outside."""
    parts = module.split(".")
    if parts[:2] == ["kinecert", "verify"]:
        if len(parts) == 2:
            return "interface"
        if parts[2] in ("arith", "solve"):
            return parts[2]
        if parts[2] in INTERFACE:
            return "interface"
        return f"domain:{parts[2]}"
    if parts[:2] == ["kinecert", "search"]:
        return "search"
    if parts[:3] == ["kinecert", "certificates", "check"]:
        return "check"
    if parts[:2] == ["kinecert", "certificates"]:
        return "certificates"
    if parts[0] == "kinecert":
        return "face"
    return "outside"


ALLOWED = {   # layer -> layers it may import (besides itself, the standard library and third-party packages)
    "arith": {"certificates"},
    "solve": {"arith", "certificates", "check"},
    "interface": {"arith", "solve", "certificates"},
    "search": {"arith", "solve", "interface", "certificates"},
    "certificates": set(),
    "check": {"certificates"},
}


def violations(root: Path) -> list[str]:
    """Every import that breaks a rule, as 'path:line: module imports target (why)'."""
    found = []
    for folder in PACKAGES:
        for path in sorted((root / folder).rglob("*.py")) if (root / folder).is_dir() else []:
            name = module_name(root, path)
            here = layer(name)
            for line, target, names in imports(root, path):
                if target == "kinecert.certificates" and names == ["canonical"]:
                    target = "kinecert.certificates.canonical"
                there = layer(target)
                where = f"{path.relative_to(root)}:{line}: {name} imports {target}"
                if there == "outside":
                    if here == "check" and target.split(".")[0] not in sys.stdlib_module_names \
                            and target.split(".")[0] != "mpmath":
                        found.append(f"{where} (the checker imports only the standard library and mpmath)")
                    continue
                if here == "face" or there == here:
                    continue
                if target == "kinecert" and names == ["__version__"]:
                    continue   # the version lives in the package root
                if there == "face":
                    found.append(f"{where} (nothing outside kinecert/ imports the command line)")
                elif target == "kinecert.verify.errors" and here in ("arith", "solve", "interface", "search") \
                        or here.startswith("domain:") and there in ("arith", "solve", "interface", "certificates") \
                        or here == "search" and there.startswith("domain:"):
                    continue
                elif here == "check" and target != "kinecert.certificates.canonical" and there == "certificates":
                    found.append(f"{where} (the checker imports only certificates.canonical)")
                elif there not in ALLOWED.get(here, set()):
                    found.append(f"{where} ({here} may not import {there})")
    return found


def test_the_repository_follows_the_import_rules():
    assert violations(REPO) == []


@pytest.mark.parametrize("path, text, why", [
    ("verify/arith/bad.py", "from kinecert.verify.solve import krawczyk\n", "arith may not import solve"),
    ("verify/arith/bad.py", "from ..linkages import model\n", "arith may not import domain:linkages"),
    ("verify/solve/bad.py", "from ..robots.model import Robot\n", "solve may not import domain:robots"),
    ("verify/linkages/bad.py", "from ..robots import check\n", "domain:linkages may not import domain:robots"),
    ("verify/designfile.py", "from .linkages import model\n", "interface may not import domain:linkages"),
    ("verify/solve/bad.py", "from kinecert.search import multistart\n", "solve may not import search"),
    ("verify/robots/bad.py", "from kinecert.report import printable\n", "nothing outside kinecert/ imports"),
    ("search/bad.py", "import kinecert.cli\n", "nothing outside kinecert/ imports"),
    ("certificates/check/bad.py", "import flint\n", "only the standard library and mpmath"),
    ("certificates/check/bad.py", "from kinecert.verify.arith import box\n", "check may not import arith"),
])
def test_a_broken_rule_is_reported(tmp_path, path, text, why):
    target = tmp_path / path
    target.parent.mkdir(parents=True, exist_ok=True)
    for parent in [p for p in target.parents if p != tmp_path and tmp_path in p.parents]:
        (parent / "__init__.py").touch()
    target.write_text(text)
    found = violations(tmp_path)
    assert len(found) == 1 and why in found[0], found


def test_pyproject_lists_every_subpackage():
    import tomllib

    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    on_disk = {module_name(REPO, p.parent / "__init__.py")
               for folder in PACKAGES for p in (REPO / folder).rglob("__init__.py")}
    assert listed == on_disk
