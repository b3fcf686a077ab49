"""Benchmark 1: Krawczyk certification time per root, kinecert vs the same algorithm on mpmath.iv vs
a plain float solve (scipy ``root``/hybr and a numpy Newton), interleaved in one run.

Cases: both 3-RPR forward-kinematics poses (n = 4), the sparse planted quadratic systems of n = 15 and
n = 30 unknowns and the dense planted quadratic system of n = 15 (136 terms per equation)
(benchmarks/systems.py). Every tool starts from the same point: the known root
moved by 1e-8 in every coordinate (seeded signs).

- kinecert: ``certify_root(system, start)`` (Newton polish with a fixed midpoint-inverse preconditioner,
  epsilon-inflation, the Krawczyk test in the compiled midpoint-radius float engine with rigorous
  rounding bounds -- Arb balls where it cannot decide --, tightening; the certificate box is rigorous),
  *and* reading the exact result (box, enclosure, point, preconditioner): the float path builds
  those rationals on first access, so the timed call reads them, as a certificate does.
  ``kinecert_verdict`` is the call alone (what a screen that wants only the verdict pays).
- mpmath.iv: benchmarks/peers/mpmath_krawczyk.py, the same steps at 53 bits.
- scipy hybr: ``scipy.optimize.root(f, start, jac=jac, method="hybr", options={"xtol": 1e-14})``
  with the numpy residual and analytic Jacobian (no guarantee of anything).
- numpy Newton: x <- x - solve(J(x), F(x)) until the step stops shrinking (no guarantee).

Timings exclude building the systems (every tool gets one warm-up call); kinecert's first call on a
fresh system ("cold", parsing excluded, compiling its programs included) is reported separately.
Run ``python benchmarks/bench_krawczyk.py [--quick] [--profile]``.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import sys
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import scipy.optimize

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402
import systems  # noqa: E402
from peers.mpmath_krawczyk import IntervalSystem, certify_root_iv  # noqa: E402

from kinecert.verify.solve.krawczyk import certify_root  # noqa: E402

NAME = "krawczyk"
DESCRIPTION = ("Krawczyk certification time per root from a float approximation (perturbed by 1e-8): "
               "kinecert certify_root vs the same algorithm on mpmath.iv vs scipy hybr / numpy Newton")
GOAL_MS_N15 = 0.15        # issue 11: <= 0.15 ms per certified root, sparse planted system n = 15
GOAL_MS_N15_DENSE = 0.3   # issue 11: <= 0.3 ms per certified root, dense planted system n = 15
GOAL_RATIO_FLOAT = 3.0    # issue 2: certification <= 3x the float solve


def _arb_path(system, start):
    """certify_root with the float path switched off: every Krawczyk test in Arb (the code before issue 11)."""
    from kinecert.verify.solve import krawczyk

    krawczyk._FLOAT_PATH = False
    try:
        return certify_root(system, start)
    finally:
        krawczyk._FLOAT_PATH = True


def _with_exact_result(result):
    """Read the exact data a certificate records (built lazily by the float path)."""
    if result.certified:
        result.box, result.enclosure, result.point, result.preconditioner  # noqa: B018
    return result


def certify_with_result(system, start):
    return _with_exact_result(certify_root(system, start))


def scipy_solve(bs: systems.BenchSystem, start):
    return scipy.optimize.root(bs.f, np.array(start), jac=bs.jac, method="hybr", options={"xtol": 1e-14})


def numpy_newton(bs: systems.BenchSystem, start, iterations: int = 30):
    return systems.float_newton(bs.f, bs.jac, start, iterations)


def _fraction(v) -> Fraction:
    """Exact value of an fmpq or an mpf."""
    if hasattr(v, "as_integer_ratio"):   # mpmath mpf (note: mpf.man_exp drops the sign)
        return Fraction(*v.as_integer_ratio())
    return Fraction(int(v.p), int(v.q))


def _encloses(lo, hi, point) -> bool:
    return all(_fraction(a) <= p <= _fraction(b) for a, b, p in zip(lo, hi, point))


def kinecert_facts(result, bs, root_index) -> dict:
    facts = {"certified": bool(result.certified), "prec": result.prec,
             "reason": result.reason}
    if result.certified:
        facts["enclosure_max_width"] = float(result.enclosure.width())
        facts["box_max_width"] = float(result.box.width())
        if root_index < len(bs.exact_roots):
            facts["encloses_exact_root"] = _encloses(result.enclosure.lo, result.enclosure.hi,
                                                     bs.exact_roots[root_index])
    return facts


def mpmath_facts(result, bs, root_index) -> dict:
    facts = {"certified": bool(result.certified), "krawczyk_tests": result.tests, "reason": result.reason}
    if result.certified:
        facts["enclosure_max_width"] = result.max_width("enclosure")
        facts["box_max_width"] = result.max_width("box")
        if root_index < len(bs.exact_roots):
            lo, hi = zip(*result.enclosure)
            facts["encloses_exact_root"] = _encloses(lo, hi, bs.exact_roots[root_index])
    return facts


def measure_case(bs: systems.BenchSystem, root_index: int, reps: int, with_mpmath: bool = True,
                 with_newton: bool = True) -> dict:
    """Time every tool on one root of one system (interleaved); return the case record."""
    system = systems.kinecert_system(bs)
    systems.check_consistency(bs, system)
    start = bs.start(root_index)
    # cold: a freshly parsed system (its programs are compiled on the first call)
    fresh = systems.kinecert_system(bs)
    t0 = time.perf_counter()
    certify_root(fresh, start)
    cold_ms = (time.perf_counter() - t0) * 1e3
    tools = {"kinecert": lambda: certify_with_result(system, start),
             "kinecert_verdict": lambda: certify_root(system, start),
             "kinecert_arb_path": lambda: _arb_path(system, start),
             "scipy_hybr": lambda: scipy_solve(bs, start)}
    if with_newton:
        tools["numpy_newton"] = lambda: numpy_newton(bs, start)
    if with_mpmath:
        isys = IntervalSystem(bs.polys)
        tools["mpmath_iv"] = lambda: certify_root_iv(isys, start)
    times, last = harness.interleaved(tools, reps)
    record = {"system": bs.name, "n": bs.n, "root": root_index, "fingerprint": bs.fingerprint(),
              "start": list(start), "meta": bs.meta, "tools": {}}
    record["tools"]["kinecert"] = {**harness.summary_ms(times["kinecert"]), "cold_ms": cold_ms,
                                   **kinecert_facts(last["kinecert"], bs, root_index)}
    record["tools"]["kinecert_verdict"] = {**harness.summary_ms(times["kinecert_verdict"]),
                                           "certified": bool(last["kinecert_verdict"].certified)}
    record["tools"]["kinecert_arb_path"] = {**harness.summary_ms(times["kinecert_arb_path"]),
                                            **kinecert_facts(last["kinecert_arb_path"], bs, root_index)}
    sol = last["scipy_hybr"]
    record["tools"]["scipy_hybr"] = {**harness.summary_ms(times["scipy_hybr"]),
                                     "success": bool(sol.success), "nfev": int(sol.nfev),
                                     "max_residual": float(np.max(np.abs(bs.f(sol.x))))}
    if with_newton:
        x = last["numpy_newton"]
        record["tools"]["numpy_newton"] = {**harness.summary_ms(times["numpy_newton"]),
                                           "max_residual": float(np.max(np.abs(bs.f(x))))}
    if with_mpmath:
        record["tools"]["mpmath_iv"] = {**harness.summary_ms(times["mpmath_iv"]),
                                        **mpmath_facts(last["mpmath_iv"], bs, root_index)}
    med = {k: v["median_ms"] for k, v in record["tools"].items()}
    record["ratios"] = {
        "kinecert/scipy_hybr": harness.ratio(med["kinecert"], med["scipy_hybr"]),
        "kinecert/numpy_newton": harness.ratio(med["kinecert"], med.get("numpy_newton")),
        "mpmath_iv/kinecert": harness.ratio(med.get("mpmath_iv"), med["kinecert"]),
        "arb_path/kinecert": harness.ratio(med["kinecert_arb_path"], med["kinecert"]),
        "arb_path/kinecert (minima)": harness.ratio(record["tools"]["kinecert_arb_path"]["min_ms"],
                                                    record["tools"]["kinecert"]["min_ms"]),
    }
    return record


BATCH = 64   # candidates per certify_roots call in the batch measurement


def measure_batch(bs: systems.BenchSystem, reps: int, count: int = BATCH) -> dict:
    """Per-root time of ``certify_roots`` on ``count`` starts at once (the root moved by 1e-8 with
    ``count`` seeded sign patterns) against scipy hybr on the same starts one by one (interleaved)."""
    from kinecert.verify.solve.krawczyk import certify_roots

    system = systems.kinecert_system(bs)
    starts = [bs.start(0, seed=s) for s in range(count)]
    tools = {"kinecert_batch": lambda: [_with_exact_result(r) for r in certify_roots(system, starts)],
             "kinecert_batch_verdict": lambda: certify_roots(system, starts),
             "scipy_hybr": lambda: [scipy_solve(bs, st) for st in starts]}
    times, last = harness.interleaved(tools, max(3, reps // 3))
    per_root = {k: {key: v / count for key, v in harness.summary_ms(t).items() if key in ("median_ms", "min_ms", "max_ms")}
                for k, t in times.items()}
    roots = last["kinecert_batch"]
    return {"system": bs.name, "n": bs.n, "candidates": count, "per_root": per_root,
            "certified": sum(1 for r in roots if r.certified),
            "ratio_per_root": harness.ratio(per_root["kinecert_batch"]["median_ms"],
                                            per_root["scipy_hybr"]["median_ms"])}


def goals(cases: list[dict]) -> dict:
    """The issue's two goals, evaluated on the n = 15 case (and the ratio goal on every case)."""
    out = {}
    for key, prefix, goal in (("per_root_ms_at_n15", "planted quadratic", GOAL_MS_N15),
                              ("per_root_ms_at_n15_dense", "dense quadratic", GOAL_MS_N15_DENSE)):
        n15 = [c for c in cases if c["n"] == 15 and c["system"].startswith(prefix)]
        if n15:
            ms = n15[0]["tools"]["kinecert"]["median_ms"]
            out[key] = {"goal_ms": goal, "measured_ms": ms, "met": ms <= goal, "system": n15[0]["system"],
                        "scipy_hybr_ms": n15[0]["tools"]["scipy_hybr"]["median_ms"]}
    worst = max(c["ratios"]["kinecert/scipy_hybr"] for c in cases)
    out["certification_over_float_solve"] = {
        "goal_ratio": GOAL_RATIO_FLOAT, "float_solve": "scipy hybr",
        "worst_ratio": worst, "met_on_every_case": worst <= GOAL_RATIO_FLOAT,
        "per_case": {f"{c['system']} root {c['root']}": c["ratios"]["kinecert/scipy_hybr"] for c in cases},
    }
    return out


def cases_to_run():
    rpr = systems.three_rpr()
    return [(rpr, 0), (rpr, 1), (systems.planted_quadratic(15), 0), (systems.dense_quadratic(15), 0),
            (systems.planted_quadratic(30), 0)]


def run(reps: int, quick: bool) -> dict:
    payload = harness.base_payload(NAME, DESCRIPTION, reps, quick)
    payload["settings"].update({"start": "known root + 1e-8 per coordinate (seeded signs)",
                                "scipy_options": {"method": "hybr", "xtol": 1e-14},
                                "kinecert_call": "certify_root(system, start) (prec=53, default max_prec)"})
    for bs, k in cases_to_run():
        payload["cases"].append(measure_case(bs, k, reps))
    payload["batch"] = [measure_batch(systems.planted_quadratic(15), reps), measure_batch(systems.dense_quadratic(15), reps)]
    payload["goals"] = goals(payload["cases"])
    for b, (key, goal) in zip(payload["batch"], (("per_root_ms_at_n15_batched", GOAL_MS_N15),
                                                  ("per_root_ms_at_n15_dense_batched", GOAL_MS_N15_DENSE))):
        ms = b["per_root"]["kinecert_batch"]["median_ms"]
        payload["goals"][key] = {"goal_ms": goal, "measured_ms": ms, "met": ms <= goal, "system": b["system"],
                                 "candidates": b["candidates"], "scipy_hybr_ms": b["per_root"]["scipy_hybr"]["median_ms"],
                                 "note": "certify_roots on the candidates at once, exact results read, per root"}
    payload["checks_passed"] = all(
        c["tools"]["kinecert"]["certified"] and c["tools"]["kinecert"].get("encloses_exact_root", True)
        and c["tools"]["mpmath_iv"]["certified"] and c["tools"]["mpmath_iv"].get("encloses_exact_root", True)
        for c in payload["cases"]) and all(b["certified"] == b["candidates"] for b in payload["batch"])
    return payload


def table(payload: dict) -> str:
    headers = ["system", "n", "root", "kinecert ms", "kinecert min ms", "verdict only ms", "Arb path ms", "mpmath.iv ms",
               "scipy hybr ms", "scipy hybr min ms", "numpy Newton ms", "kinecert / scipy", "kinecert / Newton",
               "Arb path / kinecert", "mpmath / kinecert", "certified (kc, mp)", "enclosure width (kc, mp)"]
    rows = []
    for c in payload["cases"]:
        t = c["tools"]
        kc, mp = t["kinecert"], t["mpmath_iv"]
        rows.append([c["system"], c["n"], c["root"], kc["median_ms"], kc["min_ms"],
                     t.get("kinecert_verdict", {}).get("median_ms"),
                     t.get("kinecert_arb_path", {}).get("median_ms"), mp["median_ms"],
                     t["scipy_hybr"]["median_ms"], t["scipy_hybr"]["min_ms"], t["numpy_newton"]["median_ms"],
                     c["ratios"]["kinecert/scipy_hybr"], c["ratios"]["kinecert/numpy_newton"],
                     c["ratios"].get("arb_path/kinecert"), c["ratios"]["mpmath_iv/kinecert"],
                     f"{harness.fmt(kc['certified'])}, {harness.fmt(mp['certified'])}",
                     f"{harness.fmt(kc.get('enclosure_max_width'))}, {harness.fmt(mp.get('enclosure_max_width'))}"])
    text = harness.markdown_table(headers, rows)
    g = payload["goals"]
    lines = [text, ""]
    for key in ("per_root_ms_at_n15", "per_root_ms_at_n15_dense", "per_root_ms_at_n15_batched",
                "per_root_ms_at_n15_dense_batched"):
        if key in g:
            p = g[key]
            how = f" ({p['candidates']} candidates batched)" if "candidates" in p else " (one root alone)"
            lines.append(f"- Goal <= {p['goal_ms']:g} ms per certified root, {p.get('system', 'n = 15')}{how}: "
                         f"measured {p['measured_ms']:.3g} ms (scipy hybr {p.get('scipy_hybr_ms', float('nan')):.3g} ms "
                         f"in the same run) — {'met' if p['met'] else 'NOT met'}.")
    for b in payload.get("batch", []):
        kb, sp = b["per_root"]["kinecert_batch"], b["per_root"]["scipy_hybr"]
        kv = b["per_root"].get("kinecert_batch_verdict", {})
        lines.append(f"- Batched: certify_roots on {b['candidates']} candidates of the {b['system']}: "
                     f"{kb['median_ms']:.3g} ms per root with the exact results "
                     f"({kv.get('median_ms', float('nan')):.3g} ms the verdicts alone; "
                     f"scipy hybr {sp['median_ms']:.3g} ms per root, "
                     f"ratio {b['ratio_per_root']:.3g}x); {b['certified']}/{b['candidates']} certified.")
    r = g["certification_over_float_solve"]
    lines.append(f"- Goal certification <= {r['goal_ratio']:g}x the float solve (scipy hybr): worst ratio "
                 f"{r['worst_ratio']:.3g}x — {'met' if r['met_on_every_case'] else 'NOT met'}.")
    return "\n".join(lines)


def profile_certify(n: int = 15, calls: int = 20, top: int = 14, dense: bool = False) -> str:
    """A cProfile summary of kinecert's certify_root on the planted (or dense) system of ``n`` unknowns."""
    bs = systems.dense_quadratic(n) if dense else systems.planted_quadratic(n)
    system = systems.kinecert_system(bs)
    start = bs.start(0)
    certify_with_result(system, start)  # warm-up
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(calls):
        certify_with_result(system, start)
    prof.disable()
    out = io.StringIO()
    stats = pstats.Stats(prof, stream=out)
    stats.sort_stats("tottime").print_stats(top)
    stats.sort_stats("cumulative").print_stats(r"verify[/\\]", top)
    return f"cProfile of {calls} calls of certify_root, {bs.name}\n" + out.getvalue()


def main(argv=None) -> int:
    def add_profile(parser):
        parser.add_argument("--profile", action="store_true", help="also print a cProfile of certify_root at n=15")

    def maybe_profile(args, payload):
        if args.profile:
            text = profile_certify()
            payload["profile_certify_n15"] = text.splitlines()
            print(text)
            text = profile_certify(dense=True)
            payload["profile_certify_n15_dense"] = text.splitlines()
            print(text)

    return harness.standalone_main(NAME, DESCRIPTION, run, table, 21, argv, add_profile, maybe_profile)


if __name__ == "__main__":
    sys.exit(main())
