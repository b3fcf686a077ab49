"""What every verb shares: exit codes, the bad-input and usage errors, input expansion and JSON lines (one
module that cli.py and the run_*.py verbs both import, so that they do not import each other)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Sequence

EXIT_OK, EXIT_MISMATCH, EXIT_BAD = 0, 1, 2


class UsageError(Exception):
    """Wrong usage of the command line (exit 2)."""


class BadInput(Exception):
    """A design file that cannot be used by the verb (exit 2); the message names file and field."""


def design_files(paths: Sequence[str]) -> list[Path]:
    """Expand files and folders (every ``*.toml`` below, sorted); a missing path is a usage error."""
    files: list[Path] = []
    for item in paths:
        p = Path(item)
        if p.is_dir():
            files.extend(sorted(f for f in p.rglob("*.toml") if f.is_file()))
        elif p.is_file():
            files.append(p)
        else:
            raise UsageError(f"{item}: no such file or folder")
    return files


def robot_design(path: str, verb: str):
    """Load a ``kinecert.robot/1`` design for ``verb`` (plot, search); BadInput otherwise."""
    from kinecert.verify.errors import InputError

    from .formats import load_design

    try:
        design = load_design(path)
    except InputError as exc:
        raise BadInput(str(exc)) from None
    if design.format != "kinecert.robot/1":
        raise BadInput(f"{path}: format: {verb} needs a kinecert.robot/1 file, got {design.format}")
    return design


def relative(path: str | os.PathLike) -> str:
    """The path relative to the working directory (docs/cli.md: certificate paths in reports)."""
    return os.path.relpath(os.path.abspath(path), os.getcwd())


# json.dumps escapes the C0 controls but keeps these raw; they end a line for str.splitlines and for some
# terminals and editors, so a JSON line must not carry them (they can only occur inside JSON strings)
_JSON_LINE_BREAKS = {"\u0085": "\\u0085", "\u2028": "\\u2028", "\u2029": "\\u2029"}


def json_line(obj) -> str:
    """One JSON object on one line: no raw line break of any kind, whatever the strings in ``obj`` hold."""
    text = json.dumps(obj, ensure_ascii=False, sort_keys=False)
    for raw, escaped in _JSON_LINE_BREAKS.items():
        text = text.replace(raw, escaped)
    return text


def emit_json(obj) -> None:
    sys.stdout.write(json_line(obj) + "\n")
    sys.stdout.flush()
