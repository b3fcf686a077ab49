"""Start-up stays cheap: the command line imports the heavy libraries and the domains only when a command
needs them (kinecert/formats.py imports a format's parser and decider on first use)."""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("matplotlib", "scipy", "rich", "codac")
DOMAINS = ("kinecert.verify.linkages", "kinecert.verify.robots", "kinecert.verify.screws",
           "kinecert.verify.morphing", "kinecert.search")


def _modules_after(code: str) -> list[str]:
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_command_line_imports_no_heavy_library_and_no_domain():
    mods = _modules_after("import kinecert, kinecert.cli, kinecert.run_check, kinecert.formats, kinecert.output")
    assert [m for m in mods if m.split(".")[0] in HEAVY] == []
    assert [m for m in mods if m.startswith(DOMAINS)] == []


def test_the_package_roots_are_light():
    mods = _modules_after("import kinecert, kinecert.verify, kinecert.search, kinecert.certificates")
    assert [m for m in mods if m.split(".")[0] in HEAVY + ("numpy", "flint", "mpmath")] == []


def test_a_format_loads_only_its_own_domain(tmp_path):
    code = ("from kinecert.formats import load_design\n"
            "d = load_design('examples/robots/3rpr-fk.toml')\n"
            "assert d.format == 'kinecert.robot/1'")
    mods = _modules_after(code)
    assert any(m.startswith("kinecert.verify.robots") for m in mods)
    assert [m for m in mods if m.startswith(("kinecert.verify.linkages", "kinecert.verify.screws"))] == []
    assert [m for m in mods if m.split(".")[0] in HEAVY] == []


def test_the_lazy_table_still_names_its_functions():
    from kinecert.formats import FORMATS

    assert FORMATS["kinecert.linkage/1"].decide.__name__ == "decide_linkage_claim"
    assert FORMATS["kinecert.robot/1"].parse.__name__ == "parse_robot"


SOLVERS_NOT_FOR_A_BRANCH = ("kinecert.verify.solve.connectivity", "kinecert.verify.solve.identity",
                            "kinecert.verify.solve.range_bound", "kinecert.verify.solve.exact_rank")


def _decide_code(path: str) -> str:
    return ("from kinecert.formats import FORMATS, load_design\n"
            "from kinecert.verify.verdicts import Options\n"
            f"d = load_design({path!r})\n"
            "results = [FORMATS[d.format].decide(d, c, Options()) for c in d.claims]\n"
            "assert all(r.as_expected for r in results)")


def test_an_exact_straight_line_verdict_imports_only_what_it_uses():
    """A small straight-line file: the certificate builders import no solver they do not call
    (verify/solve/proofs.py), and numpy.ma (pulled in by np.unique) is not imported."""
    mods = _modules_after(_decide_code("examples/linkages/scott-russell.toml"))
    assert "kinecert.verify.solve.parametric" in mods          # (the probe did decide the claim)
    assert [m for m in mods if m.startswith(SOLVERS_NOT_FOR_A_BRANCH)] == []
    assert "numpy.ma" not in mods
    assert "ctypes.util" not in mods and "subprocess" not in mods   # fpmode loads libm only to switch the mode
    assert [m for m in mods if m.split(".")[0] in HEAVY] == []


def test_a_forward_kinematics_verdict_imports_no_branch_machinery():
    mods = _modules_after(_decide_code("examples/robots/3rpr-fk.toml"))
    assert "kinecert.verify.solve.branch_and_prune" in mods
    unused = SOLVERS_NOT_FOR_A_BRANCH + ("kinecert.verify.solve.parametric", "kinecert.verify.linkages")
    assert [m for m in mods if m.startswith(unused)] == [] and "numpy.ma" not in mods
    assert [m for m in mods if m.split(".")[0] in HEAVY] == []
