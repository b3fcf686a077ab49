"""Shared benchmark plumbing: interleaved timing with medians, machine information, JSON and markdown.

Timings are wall-clock (``time.perf_counter``) of single calls. On a small, shared machine the
median of several repetitions is the statistic reported; every raw timing is kept in the JSON.
Peers are measured interleaved (tool order rotated on every repetition) so that background load
hits all tools alike.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import statistics
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Callable

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
PACKAGES = ("kinecert", "python-flint", "mpmath", "numpy", "scipy", "codac")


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
    }


def now_iso() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


def interleaved(tools: dict[str, Callable[[], object]], reps: int, warmup: int = 1) -> tuple[dict, dict]:
    """Time each tool ``reps`` times, rotating the order every repetition.

    Returns (timings in seconds per tool, the last value each tool returned). ``warmup`` untimed
    calls per tool come first (caches, compiled programs, imports).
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
            start = time.perf_counter()
            last[name] = tools[name]()
            times[name].append(time.perf_counter() - start)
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


def markdown_table(headers: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(fmt(v) for v in row) + " |")
    return "\n".join(lines)


def write_json(name: str, payload: dict, outdir: Path = RESULTS) -> Path:
    outdir.mkdir(parents=True, exist_ok=True)
    try:
        payload["machine"]["loadavg_at_end"] = list(os.getloadavg())
    except (OSError, KeyError):  # pragma: no cover
        pass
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
