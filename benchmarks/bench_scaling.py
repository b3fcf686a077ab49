"""Benchmark 3: how certification time per root grows with the number of unknowns, kinecert
``certify_root`` vs a plain float solve (scipy hybr, numpy Newton), interleaved in one run.

Systems: the planted quadratic family of benchmarks/systems.py at n = 5, 10, ..., 40 (seed 2024),
each started from its planted root moved by 1e-8 per coordinate. The growth exponent k in
time ~ n^k is a least-squares fit of log(median time) on log n over all sizes (a summary,
not a model: fixed costs dominate at small n). Run ``python benchmarks/bench_scaling.py [--quick]``.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_krawczyk  # noqa: E402
import harness  # noqa: E402
import systems  # noqa: E402

NAME = "scaling"
DESCRIPTION = ("Certification time per root vs number of unknowns (planted quadratic systems): "
               "kinecert certify_root vs scipy hybr / numpy Newton")
SIZES = (5, 10, 15, 20, 25, 30, 35, 40)
TOOLS = ("kinecert", "kinecert_verdict", "kinecert_arb_path", "scipy_hybr", "numpy_newton")


def fit_exponent(ns, ms) -> float | None:
    pts = [(math.log(n), math.log(t)) for n, t in zip(ns, ms) if t and t > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx else None


def run(reps: int, quick: bool) -> dict:
    payload = harness.base_payload(NAME, DESCRIPTION, reps, quick)
    payload["settings"].update({"sizes": list(SIZES), "seed": 2024,
                                "start": "planted root + 1e-8 per coordinate (seeded signs)"})
    for n in SIZES:
        case = bench_krawczyk.measure_case(systems.planted_quadratic(n), 0, reps, with_mpmath=False)
        payload["cases"].append(case)
    payload["growth_exponent"] = {
        tool: fit_exponent([c["n"] for c in payload["cases"]], [c["tools"][tool]["median_ms"] for c in payload["cases"]])
        for tool in TOOLS}
    # the fastest of the repetitions: robust to a loaded machine's pre-emptions (which inflate medians)
    payload["growth_exponent_of_minima"] = {
        tool: fit_exponent([c["n"] for c in payload["cases"]], [c["tools"][tool]["min_ms"] for c in payload["cases"]])
        for tool in TOOLS}
    payload["checks_passed"] = all(c["tools"]["kinecert"]["certified"]
                                   and c["tools"]["kinecert"].get("encloses_exact_root", True)
                                   for c in payload["cases"])
    return payload


def table(payload: dict) -> str:
    headers = ["n", "kinecert ms", "kinecert min ms", "verdict only ms", "kinecert cold ms", "Arb path ms", "scipy hybr ms",
               "scipy hybr min ms", "numpy Newton ms", "kinecert / scipy", "Arb path / kinecert", "certified",
               "enclosure width"]
    rows = []
    for c in payload["cases"]:
        t = c["tools"]
        kc = t["kinecert"]
        rows.append([c["n"], kc["median_ms"], kc["min_ms"], t.get("kinecert_verdict", {}).get("median_ms"), kc["cold_ms"],
                     t.get("kinecert_arb_path", {}).get("median_ms"), t["scipy_hybr"]["median_ms"],
                     t["scipy_hybr"]["min_ms"], t["numpy_newton"]["median_ms"], c["ratios"]["kinecert/scipy_hybr"],
                     c["ratios"].get("arb_path/kinecert"), kc["certified"], kc.get("enclosure_max_width")])
    g = payload["growth_exponent"]
    fit = ", ".join(f"{tool} n^{harness.fmt(g[tool])}" for tool in TOOLS)
    text = harness.markdown_table(headers, rows) + f"\n\n- Fitted growth of the median time over n = " \
        f"{', '.join(str(n) for n in SIZES)}: {fit}."
    gm = payload.get("growth_exponent_of_minima")
    if gm:
        text += "\n- Fitted growth of the fastest repetition: " + ", ".join(
            f"{tool} n^{harness.fmt(gm[tool])}" for tool in TOOLS) + "."
    return text


def main(argv=None) -> int:
    return harness.standalone_main(NAME, DESCRIPTION, run, table, 21, argv)


if __name__ == "__main__":
    sys.exit(main())
