"""Shared benchmark plumbing: interleaved timing with medians, machine information, JSON and markdown.

Timings are wall-clock (``time.perf_counter``) of single calls. On a small, shared machine the
median of several repetitions is the statistic reported; every raw timing is kept in the JSON.
Peers are measured interleaved (tool order rotated on every repetition) so that background load
hits all tools alike.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import datetime as _dt
import gc
import json
import os
import platform
import statistics
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Callable

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
PACKAGES = ("kinecert", "python-flint", "mpmath", "numpy", "scipy", "codac")


# the floating-point rounding mode ----------------------------------------------------------------
# codac sets the process-wide mode to upward rounding when it is imported and relies on it staying
# so (see peers/codac_fk.py); kinecert's float code assumes round-to-nearest. Every benchmark records
# the mode it ran under, and the codac peer switches the mode only around its own calls.
try:
    _LIBM = ctypes.CDLL(ctypes.util.find_library("m") or None)
    _LIBM.fegetround.restype = ctypes.c_int
    _LIBM.fesetround.argtypes = [ctypes.c_int]
except (OSError, AttributeError):  # pragma: no cover - no C99 fenv available
    _LIBM = None


def fegetround() -> int | None:
    return int(_LIBM.fegetround()) if _LIBM is not None else None


def fesetround(mode: int | None) -> None:
    if _LIBM is not None and mode is not None and _LIBM.fesetround(mode) != 0:
        raise RuntimeError(f"fesetround({mode}) failed")


def rounding_mode_name() -> str:
    """The mode numpy float64 arithmetic rounds in right now, found by three exact probes."""
    from fractions import Fraction

    one, three = np.float64(1.0), np.float64(3.0)
    probes = (
        Fraction(float(one / three)) > Fraction(1, 3),
        Fraction(float(one + np.float64(3 * 2.0 ** -54))) > 1 + Fraction(3, 2 ** 54),
        Fraction(float(-one / three)) > Fraction(-1, 3),
    )
    return {(False, True, True): "nearest", (True, True, True): "upward",
            (False, False, False): "downward", (False, False, True): "toward zero"}.get(probes, "unknown")


def machine_info() -> dict:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    try:
        load = list(os.getloadavg())
    except OSError:  # pragma: no cover - not on every platform
        load = None
    return {
        "cpu_count": os.cpu_count(),
        "machine": platform.machine(),
        "processor": platform.processor() or None,
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "python_implementation": platform.python_implementation(),
        "packages": versions,
        "loadavg_at_start": load,
        "fp_rounding_mode_at_start": rounding_mode_name(),
    }


def now_iso() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


def interleaved(tools: dict[str, Callable[[], object]], reps: int, warmup: int = 1) -> tuple[dict, dict]:
    """Time each tool ``reps`` times, rotating the order every repetition.

    Returns (timings in seconds per tool, the last value each tool returned). ``warmup`` untimed
    calls per tool come first (caches, compiled programs, imports). As in ``timeit``, the garbage
    collector is off during a timed call (and run between calls), so one tool's garbage is not
    collected on another tool's clock.
    """
    last: dict[str, object] = {}
    for _ in range(warmup):
        for name, fn in tools.items():
            last[name] = fn()
    names = list(tools)
    times: dict[str, list[float]] = {name: [] for name in names}
    for rep in range(reps):
        order = names[rep % len(names):] + names[:rep % len(names)]
        for name in order:
            last.pop(name, None)
            gc.collect()
            gc.disable()
            try:
                start = time.perf_counter()
                value = tools[name]()
                times[name].append(time.perf_counter() - start)
            finally:
                gc.enable()
            last[name] = value
    return times, last


def summary_ms(seconds: list[float]) -> dict:
    ms = [s * 1e3 for s in seconds]
    return {
        "median_ms": statistics.median(ms),
        "min_ms": min(ms),
        "max_ms": max(ms),
        "reps": len(ms),
        "raw_ms": [round(v, 6) for v in ms],
    }


def ratio(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b == 0:
        return None
    return a / b


def fmt(value, digits: int = 3) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if value == 0:
            return "0"
        if abs(value) >= 100:
            return f"{value:.0f}"
        if abs(value) >= 1e-3:
            return f"{value:.{digits}g}"
        return f"{value:.2e}"
    return str(value)


TERMINAL_COLUMNS = 100   # the README's tables are read in a terminal of this width, too


def _numeric(cell: str) -> bool:
    try:
        float(cell.rstrip("x%"))
    except ValueError:
        return cell in ("—", "yes", "no")
    return True


def _key_columns(cells: list[list[str]]) -> int:
    """How many leading columns name a row: those whose cells are not all numbers (at most 3, at least 1)."""
    keys = 0
    while keys < min(3, len(cells[0]) - 1) and not all(_numeric(row[keys]) for row in cells[1:]):
        keys += 1
    return max(keys, 1)


def _render(cells: list[list[str]], columns: list[int]) -> list[str]:
    widths = [max(len(row[c]) for row in cells) for c in columns]
    lines = ["| " + " | ".join(cells[0][c].ljust(w) for c, w in zip(columns, widths)) + " |",
             "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    lines += ["| " + " | ".join(row[c].ljust(w) for c, w in zip(columns, widths)) + " |" for row in cells[1:]]
    return lines


def markdown_table(headers: list[str], rows: list[list], keys: int | None = None,
                   width: int = TERMINAL_COLUMNS) -> str:
    """A markdown table with aligned columns. Wider than ``width``, it is split into several tables
    over the same rows, each repeating the ``keys`` leading columns that name a row (by default the
    leading columns that are not all numbers), so that every line fits in ``width`` where a column can."""
    cells = [list(headers)] + [[fmt(v) for v in row] for row in rows]
    every = list(range(len(headers)))
    if len(_render(cells, every)[0]) <= width or len(headers) < 3:
        return "\n".join(_render(cells, every))
    keys = _key_columns(cells) if keys is None else keys
    if len(_render(cells, every[:keys + 1])[0]) > width:   # the names alone fill a line: one record per row
        return _records(cells, keys, width)
    groups, group = [], []
    for c in every[keys:]:
        trial = every[:keys] + group + [c]
        if group and len(_render(cells, trial)[0]) > width:
            groups.append(group)
            group = [c]
        else:
            group.append(c)
    groups.append(group)
    tables = [_render(cells, every[:keys] + g) for g in groups]
    if any(len(t[0]) > width for t in tables):   # a column too wide for any line: one record per row
        return _records(cells, keys, width)
    return "\n\n".join("\n".join(t) for t in tables)


def _records(cells: list[list[str]], keys: int, width: int) -> str:
    """One bullet per row: its names, then every other column as ``header value``, wrapped to ``width``."""
    import textwrap

    head = cells[0]
    out = []
    for row in cells[1:]:
        name = " · ".join(row[:keys])
        fields = "; ".join(f"{h}: {v}" for h, v in zip(head[keys:], row[keys:]))
        out += textwrap.wrap(f"- **{name}** — {fields}", width, subsequent_indent="  ", break_long_words=False,
                             break_on_hyphens=False)
    return "\n".join(out)


def wrap_prose(text: str, width: int = TERMINAL_COLUMNS) -> str:
    """``text`` with its prose lines wrapped to ``width`` (table rows, headings and indented lines as
    they are; a bullet's continuation lines indented by two spaces)."""
    import textwrap

    out = []
    for line in text.split("\n"):
        if len(line) <= width or line.startswith(("|", "#")):
            out.append(line)
            continue
        lead = line[:len(line) - len(line.lstrip())]
        indent = lead + ("  " if line.lstrip().startswith("- ") else "")
        out += textwrap.wrap(line.lstrip(), width, initial_indent=lead, subsequent_indent=indent,
                             break_long_words=False, break_on_hyphens=False)
    return "\n".join(out)


def write_json(name: str, payload: dict, outdir: Path = RESULTS) -> Path:
    outdir.mkdir(parents=True, exist_ok=True)
    try:
        payload["machine"]["loadavg_at_end"] = list(os.getloadavg())
    except (OSError, KeyError):  # pragma: no cover
        pass
    payload.setdefault("machine", {})["fp_rounding_mode_at_end"] = rounding_mode_name()
    path = outdir / f"{name}.json"
    path.write_text(json.dumps(payload, indent=1, default=str) + "\n")
    return path


def base_payload(name: str, description: str, reps: int, quick: bool) -> dict:
    return {
        "benchmark": name,
        "description": description,
        "date": now_iso(),
        "machine": machine_info(),
        "settings": {"reps": reps, "quick": quick, "statistic": "median of wall-clock single calls",
                     "interleaved": True},
        "cases": [],
    }


def standalone_main(name: str, description: str, run, table, default_reps: int, argv=None,
                    add_arguments=None, after_run=None) -> int:
    """The command line every bench_*.py shares: --quick, --reps, --out; prints the table, writes
    the JSON; exit 1 when a correctness check failed (timings never decide it).

    ``add_arguments(parser)`` adds options of the benchmark's own; ``after_run(args, payload)`` may
    extend the payload before it is written (e.g. a profile).
    """
    import argparse

    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help="2 repetitions (smoke run)")
    parser.add_argument("--reps", type=int, default=None)
    parser.add_argument("--out", type=Path, default=None, help="results folder")
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args(argv)
    reps = args.reps or (2 if args.quick else default_reps)
    payload = run(reps, args.quick)
    if after_run is not None:
        after_run(args, payload)
    out = args.out or (RESULTS / "quick" if args.quick else RESULTS)
    print(table(payload))
    print(f"wrote {write_json(name, payload, out)}")
    return 0 if payload["checks_passed"] else 1
