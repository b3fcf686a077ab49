"""The golden-corpus builders of tests/golden/make_golden.py, loaded once for every test that uses them.

(tests/ is on sys.path because tests/conftest.py lives there: ``from golden_builders import B``.)
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent / "golden"


def _load():
    spec = importlib.util.spec_from_file_location("kinecert_golden_builders", GOLDEN / "make_golden.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


B = _load()
