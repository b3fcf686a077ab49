"""Benchmark: the searcher (search/) — batched Levenberg–Marquardt vs scipy, certified designs per minute,
and scaling from 1 to 2 local workers.

1. Starts per second on the four-bar nine-point path-synthesis system (24 unknowns, 24 equations):
   ``search.lm.lm_batch`` on all starts at once (no deflation; the problem's ``lm_system``: dense normal
   equations below 48 unknowns, the block-arrow solver above) against ``scipy.optimize.least_squares``
   (method "lm", MINPACK, the same analytic Jacobian, at most twice as many function evaluations as the
   batched solver's iteration cap) called in a loop on the same starts. Also the fraction of starts that
   converge to a root (max |F| <= 1e-11 (1 + max |x|)) and the roots per second of each.
2. Distinct certified real designs per minute on a random nine-point instance (points uniform in the
   unit square, seed 7): a whole ``kinecert search`` campaign (LM with deflation and cognates, dedup,
   Krawczyk triage of every distinct design), 1 worker.
3. The same campaign on 2 local worker processes: the speed-up (on a shared 2-core machine, expect
   less than 2).
4. The same ratio on a Stephenson-I through ten points of a planted design (110 unknowns).
5. Watt-I2 at Luo & Dai's size (eqs. (13a)–(13c), 16 points = 15 besides the first, 164 unknowns in 165
   equations; points of a planted Watt-I2 rounded to 1e-4): batched LM starts/s against the scipy loop,
   and a whole campaign (LM, the degeneracy filter of their conditions (23)–(24), exclusion triage of
   every kept near miss) timed end to end, against their "couple of days".
6. The planted Dijksman instance (examples/synthesis/planted-dijksman.synthesis: 12 points of a Dijksman
   six-bar's line, Stephenson-I, over-determined): ``kinecert search`` on the file as it is (its seed,
   starts, iterations and point continuation ``first_points``), 1 worker, timed end to end: the family
   candidates, the straight-line decider's verdict on each exact member written, and how many precision
   points its proved motion passes; the check passes when one member's line is PROVED with every point
   proved passed.

Run ``python benchmarks/bench_search.py [--quick]``; writes benchmarks/results/search.json.

``python benchmarks/bench_search.py --campaign N [--workers K]`` runs only a Watt-I2 campaign of N starts
at Luo & Dai's size (case 4's instance and settings) with triage of every kept candidate, timed end to end,
and writes benchmarks/results/search-campaign.json (Luo & Dai give no number of starts, only "a couple of
days of program running"; the JSON records the starts per second, so that what 48 hours of either solver
would cover can be read off, labelled as an extrapolation).
"""

from __future__ import annotations

import dataclasses
import json
import statistics
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

NAME = "search"
DESCRIPTION = ("Searcher: batched LM starts/s vs scipy least_squares in a loop (four-bar, 9 points), "
               "certified designs per minute, 1 -> 2 workers")


def random_spec(seed: int = 7, starts: int = 1024, chunk: int = 256):
    from kinecert.search.spec import parse_spec

    rng = np.random.default_rng(seed)
    pts = [[str(Fraction(int(v), 1000)) for v in rng.integers(0, 1000, 2)] for _ in range(9)]
    doc = {"format": "kinecert.synthesis/1", "name": "random nine points", "linkage": "four-bar", "points": pts,
           "seed": 0, "starts": starts, "chunk": chunk}
    return parse_spec(doc, "random-9.toml")


def lm_speed(problem, starts: int, scipy_starts: int, reps: int) -> dict:
    from scipy.optimize import least_squares

    from kinecert.search.lm import ROOT, LMOptions, lm_batch

    X0 = problem.sample(np.random.default_rng(1), starts)
    opts = LMOptions(deflate=False)
    times, roots = [], 0
    for _ in range(reps):
        t = time.perf_counter()
        out = lm_batch(problem.lm_system, X0, opts)
        times.append(time.perf_counter() - t)
        roots = int(np.sum(out.status == ROOT))
    batched = starts / statistics.median(times)

    def fun(x):
        return problem.evaluate(x[None, :])[0][0]

    def jac(x):
        return problem.evaluate(x[None, :])[1][0]

    stimes, sroots = [], 0
    for _ in range(max(1, min(reps, 3))):
        t = time.perf_counter()
        sroots = 0
        for x0 in X0[:scipy_starts]:
            r = least_squares(fun, x0, jac=jac, method="lm", max_nfev=2 * opts.iterations,
                              xtol=1e-15, ftol=1e-15, gtol=1e-15)
            if np.max(np.abs(r.fun)) <= opts.tol * (1 + np.max(np.abs(r.x))):
                sroots += 1
        stimes.append(time.perf_counter() - t)
    loop = scipy_starts / statistics.median(stimes)
    return {"starts": starts, "scipy_starts": scipy_starts, "batched_starts_per_s": round(batched, 1),
            "scipy_loop_starts_per_s": round(loop, 2), "ratio": round(batched / loop, 1),
            "batched_root_fraction": round(roots / starts, 3), "scipy_root_fraction": round(sroots / scipy_starts, 3),
            "batched_roots_per_s": round(batched * roots / starts, 2),
            "scipy_loop_roots_per_s": round(loop * sroots / scipy_starts, 3)}


def campaign(spec, workers: int) -> dict:
    from kinecert.search.campaign import Campaign

    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        c = Campaign(spec, Path(tmp) / "r.jsonl")
        s = c.run(workers=workers)
        seconds = time.perf_counter() - t
    cert = s["verdicts"]["CERTIFIED_DESIGN"]
    return {"workers": workers, "starts": s["starts"], "seconds": round(seconds, 2), "designs": s["designs"],
            "certified": cert, "undecided": s["verdicts"]["UNDECIDED"],
            "certified_cognate_classes": s["certified_cognate_classes"],
            "certified_per_minute": round(60 * cert / seconds, 1), "starts_per_s": round(s["starts"] / seconds, 1),
            "results": c.designs_with_verdicts()}


def watt_case(quick: bool, reps: int) -> dict:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "unit"))
    from test_search_watt import planted  # the planted Watt-I2 of the tests (joints listed there)

    problem, _ = planted(16, 4)
    out = {"unknowns": problem.nvars, "equations": problem.neqs}
    out["lm"] = lm_speed(problem, 32 if quick else 128, 2 if quick else 8, reps)
    from kinecert.search.campaign import Campaign

    spec = dataclasses.replace(problem.spec, chunk=32, near_miss=1e-6)
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        c = Campaign(spec, Path(tmp) / "w.jsonl", starts=64 if quick else 512)
        summ = c.run(workers=2)
        out["campaign"] = {"starts": summ["starts"], "seconds": round(time.perf_counter() - t, 1),
                           "designs": summ["designs"], "verdicts": summ["verdicts"], "lm": summ["lm"]}
    return out


def stephenson_case(quick: bool, reps: int) -> dict:
    """Stephenson-I through ten points of a planted generic design (Luo & Dai eqs. (1)-(3), 110 unknowns,
    square): batched LM starts/s against the scipy loop."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "unit"))
    from test_search_stephenson import ANGLES, GENERIC, problem_through

    from kinecert.search import stephenson as st

    _, qs = st.planted_vector(GENERIC, ANGLES)
    problem = problem_through([(Fraction(q.real).limit_denominator(10 ** 6), Fraction(q.imag).limit_denominator(10 ** 6))
                               for q in qs])
    return {"unknowns": problem.nvars, "equations": problem.neqs,
            "lm": lm_speed(problem, 32 if quick else 128, 2 if quick else 8, reps)}


def dijksman_case() -> dict:
    """Case 6: the example file's campaign end to end (LM, triage, the straight-line decider)."""
    from kinecert.search.campaign import Campaign
    from kinecert.search.spec import load_spec

    spec = load_spec(Path(__file__).resolve().parents[1] / "examples" / "synthesis" / "planted-dijksman.synthesis")
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        c = Campaign(spec, Path(tmp) / "d.jsonl")
        summ = c.run(workers=1)
        seconds = time.perf_counter() - t
        family = [r for r in c.triaged.values() if r.get("family") == "dijksman"]
    members = [{"straight_line": r["straight_line"].get("verdict"), "driver_range": r["straight_line"].get("driver_range"),
                "points_passed_float": len(r["straight_line"].get("points_passed_float") or []),
                "points_passed_proved": len(r["straight_line"].get("points_passed_proved") or [])}
               for r in family]
    best = max(members, key=lambda m: (m["straight_line"] == "PROVED", m["points_passed_proved"]), default={})
    return {"starts": summ["starts"], "iterations": spec.iterations, "first_points": spec.first_points,
            "first_stage_roots": summ["lm"].get("first_stage_roots"), "seconds": round(seconds, 2),
            "designs": summ["designs"], "family_candidates": len(family), "verdicts": summ["verdicts"],
            "members": members, "points": spec.npoints, "straight_line": best.get("straight_line"),
            "driver_range": best.get("driver_range"), "points_passed_float": best.get("points_passed_float", 0),
            "points_passed_proved": best.get("points_passed_proved", 0)}


def watt_campaign(starts: int, workers: int, chunk: int = 64) -> dict:
    """A Watt-I2 campaign of ``starts`` random starts (16 points of the planted Watt-I2 rounded to 1e-4,
    164 unknowns in 165 equations): LM with deflation, the degeneracy filter, dedup and exclusion triage of
    every kept near miss, on ``workers`` local processes; wall time from start to the last verdict."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "unit"))
    from test_search_watt import planted

    from kinecert.search.campaign import Campaign

    problem, _ = planted(16, 4)
    spec = dataclasses.replace(problem.spec, chunk=chunk, near_miss=1e-6)
    lines: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        c = Campaign(spec, Path(tmp) / "w.jsonl", starts=starts, report=lines.append)
        summ = c.run(workers=workers)
        seconds = time.perf_counter() - t
        residuals = sorted(float(d.residual) for d in c.designs)
        widths = sorted(r.get("box_radius_log2") for r in c.triaged.values() if r.get("box_radius_log2") is not None)
    return {"instance": "tests/unit/test_search_watt.py planted(16, 4)", "unknowns": problem.nvars,
            "equations": problem.neqs, "starts": summ["starts"], "chunk": chunk, "workers": workers,
            "seconds": round(seconds, 1), "starts_per_s": round(summ["starts"] / seconds, 2),
            "designs": summ["designs"], "verdicts": summ["verdicts"], "lm": summ["lm"],
            "kept_residuals": {"min": residuals[0] if residuals else None,
                               "median": residuals[len(residuals) // 2] if residuals else None,
                               "max": residuals[-1] if residuals else None},
            "exclusion_box_radius_log2": {"min": widths[0] if widths else None,
                                          "max": widths[-1] if widths else None},
            "progress_last": lines[-1] if lines else None}


def campaign_main(starts: int, workers: int, out: Path | None) -> int:
    payload = harness.base_payload(NAME + "-campaign", "Watt-I2 campaign at Luo & Dai's size, triage included, "
                                   "timed end to end", 1, False)
    payload["campaign"] = c = watt_campaign(starts, workers)
    hours = c["seconds"] / 3600
    payload["reading"] = {
        "measured": f"{c['starts']} starts in {c['seconds']} s on {workers} workers ({c['starts_per_s']} starts/s, "
                    f"{c['designs']} kept candidates, verdicts {c['verdicts']})",
        "extrapolated_starts_in_one_hour": round(c["starts_per_s"] * 3600),
        "extrapolated_starts_in_48_hours": round(c["starts_per_s"] * 48 * 3600),
        "note": "extrapolations assume the measured rate holds (deflation within a chunk only, so it does); "
                "Luo & Dai report no number of starts",
        "hours": round(hours, 3)}
    payload["checks_passed"] = c["verdicts"]["CERTIFIED_DESIGN"] == 0 and c["verdicts"]["UNDECIDED"] == 0
    path = harness.write_json(NAME + "-campaign", payload, out or harness.RESULTS)
    print(json.dumps(payload["campaign"], indent=1))
    print(f"wrote {path}")
    return 0 if payload["checks_passed"] else 1


def run(reps: int, quick: bool) -> dict:
    from kinecert.search.problems import make_problem

    payload = harness.base_payload(NAME, DESCRIPTION, reps, quick)
    starts = 256 if quick else 1024
    spec = random_spec(starts=starts * (1 if quick else 2))
    problem = make_problem(spec)
    payload["settings"].update({"instance": [[str(x), str(y)] for x, y in spec.points], "lm_starts": starts,
                                "scipy_starts": 32 if quick else 128, "campaign_starts": spec.starts})
    payload["lm"] = lm_speed(problem, starts, 32 if quick else 128, reps)
    one = campaign(spec, 1)
    two = campaign(spec, 2)
    payload["campaign"] = {"one": {k: v for k, v in one.items() if k != "results"},
                           "two": {k: v for k, v in two.items() if k != "results"},
                           "speedup": round(one["seconds"] / two["seconds"], 2),
                           "identical_results": one["results"] == two["results"]}
    payload["stephenson_i"] = stephenson_case(quick, reps)
    payload["watt_i2"] = watt_case(quick, reps)
    payload["dijksman"] = dijksman_case()
    dk = payload["dijksman"]
    payload["checks_passed"] = bool(payload["campaign"]["identical_results"] and one["undecided"] == 0
                                    and payload["watt_i2"]["campaign"]["verdicts"]["CERTIFIED_DESIGN"] == 0
                                    and dk["straight_line"] == "PROVED" and dk["points_passed_proved"] == dk["points"])
    return payload


def table(payload: dict) -> str:
    lm, c = payload["lm"], payload["campaign"]
    rows = [["batched LM (numpy, all starts at once)", lm["batched_starts_per_s"], lm["batched_root_fraction"],
             lm["batched_roots_per_s"]],
            ["scipy least_squares(method='lm') in a loop", lm["scipy_loop_starts_per_s"], lm["scipy_root_fraction"],
             lm["scipy_loop_roots_per_s"]]]
    body = harness.markdown_table(["four-bar, 9 points: solver", "starts/s", "fraction of starts at a root",
                                   "roots/s"], rows)
    crow = [[w["workers"], w["starts"], w["seconds"], w["designs"], w["certified"], w["certified_cognate_classes"],
             w["certified_per_minute"]] for w in (c["one"], c["two"])]
    body += f"\n\n- batched / scipy loop: **{lm['ratio']}x** starts per second.\n\n"
    body += harness.markdown_table(["workers", "starts", "s", "distinct designs", "certified", "cognate triples",
                                    "certified / min"], crow)
    body += (f"\n\n- 1 -> 2 workers: {c['speedup']}x; identical designs and verdicts: {c['identical_results']}. "
             "Every certified design has a krawczyk certificate.")
    st = payload.get("stephenson_i")
    if st:
        sl = st["lm"]
        body += (f"\n- Stephenson-I, 10 points ({st['unknowns']} unknowns): batched LM {sl['batched_starts_per_s']} "
                 f"starts/s vs scipy loop {sl['scipy_loop_starts_per_s']} (**{sl['ratio']}x**).")
    w = payload.get("watt_i2")
    if w:
        wl, wc = w["lm"], w["campaign"]
        body += (f"\n- Watt-I2, 16 points ({w['unknowns']} unknowns, {w['equations']} equations): batched LM "
                 f"{wl['batched_starts_per_s']} starts/s vs scipy loop {wl['scipy_loop_starts_per_s']} "
                 f"(**{wl['ratio']}x**); a campaign of {wc['starts']} starts on 2 workers with triage: "
                 f"{wc['seconds']} s end to end, {wc['designs']} kept near misses, verdicts {wc['verdicts']} "
                 f"(LM: {wc['lm']}).")
    d = payload.get("dijksman")
    if d:
        body += (f"\n- Planted Dijksman (12 points of its line, Stephenson-I): `kinecert search` on the example "
                 f"({d['starts']} starts, {d['iterations']} iterations, 1 worker) {d['seconds']} s end to end: "
                 f"{d['family_candidates']} family candidate(s); the straight-line decider on the exact members "
                 f"written: " + "; ".join(f"{m['straight_line']} over crank {m['driver_range']}, the proved motion "
                                           f"passes {m['points_passed_proved']} of {d['points']} precision points"
                                           for m in d.get("members", [d])) + ".")
    return body


def main(argv=None) -> int:
    import argparse

    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--campaign", type=int, default=None, metavar="N")
    pre.add_argument("--workers", type=int, default=2)
    pre.add_argument("--out", type=Path, default=None)
    known, rest = pre.parse_known_args(argv)
    if known.campaign is not None:
        if rest:
            pre.error(f"--campaign takes only --workers and --out, not {' '.join(rest)}")
        return campaign_main(known.campaign, known.workers, known.out)
    return harness.standalone_main(NAME, DESCRIPTION, run, table, 3, argv)


if __name__ == "__main__":
    sys.exit(main())
