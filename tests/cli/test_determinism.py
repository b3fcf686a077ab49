"""Certificate bytes do not depend on the BLAS/LAPACK kernel, the thread count, numpy's SIMD level or the
hash seed (verify/solve/hints.py, "Reproducibility rule"; verify/README.md).

Catalog designs are decided in subprocesses under different settings: OpenBLAS forced to an old core
without AVX and FMA (``OPENBLAS_CORETYPE``; the test checks, with ``OPENBLAS_VERBOSE``, that the
kernel really changed), one or two BLAS/OpenMP threads, numpy's dispatched SIMD code paths disabled
(``NPY_DISABLE_CPU_FEATURES``), another ``PYTHONHASHSEED``. The certificates must be byte-identical
to each other and to the committed ones in certificates/catalog/ — what another machine's fresh
clone compares with (tests/cli/test_catalog.py). The fast test runs two settings on two cheap
designs (a paving, a branch); the slow one every setting on five (with deviation bounds).
"""

from __future__ import annotations

import json
import os
import platform
import re
import subprocess
import sys
from pathlib import Path

import pytest

from kinecert.certificates.canonical import canonical_bytes, seal

ROOT = Path(__file__).resolve().parents[2]
CATALOG = ROOT / "certificates" / "catalog"
FAST = ["examples/robots/3rpr-fk.toml", "examples/linkages/scott-russell.toml"]   # a paving, a branch
ALL = FAST + ["examples/linkages/watt.toml", "examples/linkages/peaucellier.toml",      # + deviation bounds
              "examples/robots/3rpr-six-poses.toml"]
_CLEARED = ("OPENBLAS_", "GOTO", "OMP_", "MKL_", "NPY_", "PYTHONHASHSEED", "BLIS_", "VECLIB_")


def _env(extra: dict[str, str]) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(_CLEARED)}
    env.update(extra)
    return env


def _decide(designs: list[str], out: Path, extra: dict[str, str]) -> dict[str, bytes]:
    # relative paths and cwd ROOT: certificates name their inputs by relative path, as the catalog's do
    proc = subprocess.run([sys.executable, "-m", "kinecert", "check", *designs, "--quiet", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, cwd=ROOT, env=_env(extra))
    assert proc.returncode == 0, (extra, proc.stdout[-2000:], proc.stderr[-2000:])
    found = {p.name: p.read_bytes() for p in sorted(out.glob("*.json"))}
    assert found, f"no certificate written under {extra}"
    return found


def _openblas_core(extra: dict[str, str]) -> str | None:
    """The OpenBLAS core numpy's BLAS loads with these settings (None: not OpenBLAS, or it does not say)."""
    proc = subprocess.run([sys.executable, "-c", "import numpy"], capture_output=True, text=True, timeout=120,
                          env=_env(dict(extra, OPENBLAS_VERBOSE="2")))
    found = re.findall(r"^Core: (\S+)", proc.stderr, flags=re.M)
    return found[-1] if found else None


def _simd_off() -> dict[str, str]:
    """NPY_DISABLE_CPU_FEATURES naming every dispatched SIMD target this CPU has ({} if none or not supported)."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:   # numpy < 2
        try:
            from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
        except ImportError:
            return {}
    names = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    if not names:
        return {}
    extra = {"NPY_DISABLE_CPU_FEATURES": " ".join(names)}
    probe = subprocess.run([sys.executable, "-c", "import numpy"], capture_output=True, text=True, timeout=120,
                           env=_env(extra))
    return extra if probe.returncode == 0 else {}


def _same(reference: dict[str, bytes], other: dict[str, bytes], what: str) -> None:
    assert sorted(other) == sorted(reference), what
    differing = [name for name in reference if reference[name] != other[name]]
    assert not differing, f"certificates differ under {what}: {differing}"


def _as_in_catalog(data: bytes, out: Path) -> bytes:
    """The bytes ``make certificates`` writes for this certificate in certificates/catalog/: the design
    file is named relative to the certificate's folder (provenance only, which the checker does not
    verify), so it is renamed relative to the catalog and the document resealed."""
    doc = json.loads(data.decode("utf-8"))
    prov = dict(doc["provenance"])

    def moved(path: str) -> str:
        return Path(os.path.relpath((out / path).resolve(), CATALOG.resolve())).as_posix()

    prov["inputs"] = {moved(path): digest for path, digest in prov["inputs"].items()}
    if isinstance(prov.get("source"), dict):
        prov["source"] = dict(prov["source"], file=moved(prov["source"]["file"]))
    return canonical_bytes(seal(dict(doc, provenance=prov)))


def _matches_catalog(found: dict[str, bytes], out: Path) -> None:
    stale = [name for name, data in found.items() if not (CATALOG / name).exists()
             or (CATALOG / name).read_bytes() != _as_in_catalog(data, out)]
    assert not stale, f"certificates/catalog is stale for {stale}: run `make certificates`"


OLD_CORE = {"OPENBLAS_CORETYPE": "Nehalem", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
            "PYTHONHASHSEED": "1"}


def test_certificates_do_not_depend_on_blas_kernel_threads_or_simd(tmp_path):
    default_core = _openblas_core({})
    if default_core is not None and default_core != "Nehalem" and platform.machine() in ("x86_64", "AMD64"):
        # an x86-64 OpenBLAS built for several cores (numpy's wheels) honours the setting
        assert _openblas_core(OLD_CORE) == "Nehalem", "OPENBLAS_CORETYPE did not change the kernel"
    reference = _decide(FAST, tmp_path / "default", {"PYTHONHASHSEED": "0"})
    varied = _decide(FAST, tmp_path / "varied", dict(OLD_CORE, **_simd_off()))
    _same(reference, varied, f"{OLD_CORE} and numpy's SIMD off")
    _matches_catalog(reference, tmp_path / "default")


@pytest.mark.slow
def test_certificates_under_every_setting(tmp_path):
    settings = {
        "Nehalem, 1 thread": OLD_CORE,
        "Prescott": {"OPENBLAS_CORETYPE": "Prescott", "PYTHONHASHSEED": "2"},
        "2 threads": {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2", "PYTHONHASHSEED": "3"},
        "numpy SIMD off": dict(_simd_off(), PYTHONHASHSEED="4"),
    }
    reference = _decide(ALL, tmp_path / "default", {})
    for k, (what, extra) in enumerate(settings.items()):
        _same(reference, _decide(ALL, tmp_path / f"v{k}", extra), what)
    _matches_catalog(reference, tmp_path / "default")
