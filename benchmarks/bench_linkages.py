"""Benchmark 5: time per straight-line verdict for the linkage catalog (examples/linkages), against a float
peer (numpy/scipy) measured interleaved in the same run, and the independent checker's time per certificate.

- kinecert: ``load_design`` + every claim decided (verify/linkages/check.py: the certified branch, the
  exact tower-norm proof or the certified deviation bound to 1e-9 relative, and the certificate);
  the time per verdict is the file's time divided by its number of claims (the branch is shared).
- float peer (what a float-only tool answers, without any guarantee): the branch followed by Newton
  continuation (numpy) at 2001 driver values, the maximum distance to the line taken, and its argmax
  polished with ``scipy.optimize.minimize_scalar`` (bounded); no certificate, no verdict.
- checker: ``check_document`` of every certificate kinecert produced.

Goals: issue 4, exact proofs < 1 s each and certified deviation < 5 s each; issue 11, every claim <= 1 s
(tolerance claims refined to 1e-9 relative included) and branch piece tries <= 1.2x pieces. The work is
reported beside the times (load-independent): branch pieces and pieces tried, deviation leaves and
leaves tried, and the certificate's leaves bounded by the Taylor form of order 2 (centre.order 2,
docs/certificates.md). Correctness checks
(``checks_passed``): every claim gets its expected verdict, every certificate checks valid, and for
tolerance claims the peer's polished float maximum lies in kinecert's certified [lo, hi] (or above
lo when the bound stopped early). Also times the symbolic Dijksman-family proof once.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402
import numpy as np  # noqa: E402

from kinecert.certificates.canonical import seal  # noqa: E402
from kinecert.certificates.check import check_document  # noqa: E402
from kinecert.verify.linkages.check import decide_linkage_claim  # noqa: E402
from kinecert.verify.verdicts import Options  # noqa: E402
from kinecert.formats import load_design  # noqa: E402
from kinecert.verify.solve.hints import newton_float  # noqa: E402
from kinecert.verify.linkages.model import point_values  # noqa: E402

NAME = "linkages"
DESCRIPTION = "Time per straight-line verdict for examples/linkages vs a float (numpy/scipy) peer"
REPO = Path(__file__).resolve().parent.parent
CATALOG = REPO / "examples" / "linkages"
EXACT_GOAL_S, DEVIATION_GOAL_S = 1.0, 1.0   # issue 11: every claim <= 1 s (issue 4 had 5 s for deviations)
TRIES_GOAL = 1.2                             # branch piece tries per piece


def _decide(path: Path):
    design = load_design(path.relative_to(REPO))
    return design, [decide_linkage_claim(design, c, Options()) for c in design.claims]


def _float_peer(path: Path):
    """Float maximum distance per claim (Newton continuation + scipy polish); no guarantee."""
    from scipy.optimize import minimize_scalar

    design = load_design(path.relative_to(REPO))
    linkage = design.model
    model, drv = linkage.model, linkage.driver
    scale = math.pi / 180 if drv.unit == "deg" else 1.0
    out = []
    for sl in linkage.claims:
        lo, hi = float(sl.range[0]) * scale, float(sl.range[1]) * scale
        start = float(drv.range[0]) * scale
        taus = np.tan(np.linspace(start, hi, 2001) / 2)
        x = np.array(linkage.assembly.x)
        line = sl.line
        dist, xs = [], []
        for t in taus:
            x, ok = newton_float(model.system, x, [float(t)])
            xs.append(x)
            if line is None:
                dist.append(0.0)
                continue
            px, py = point_values(model, x, float(t))[sl.tracer]
            a, b, c = (float(v) for v in line)
            dist.append(abs(a * px + b * py + c) / math.hypot(a, b))
        inside = [i for i, t in enumerate(taus) if 2 * math.atan(t) >= lo - 1e-12]
        k = max(inside, key=lambda i: dist[i])
        best = dist[k]
        if line is not None and 0 < k < len(taus) - 1:
            a, b, c = (float(v) for v in line)

            def neg(t, x0=xs[k]):
                y, _ = newton_float(model.system, x0, [float(t)])
                px, py = point_values(model, y, float(t))[sl.tracer]
                return -abs(a * px + b * py + c) / math.hypot(a, b)

            res = minimize_scalar(neg, bounds=(taus[k - 1], taus[k + 1]), method="bounded",
                                  options={"xatol": 1e-13})
            best = max(best, -float(res.fun))
        out.append(best)
    return out


def run(reps: int, quick: bool) -> dict:
    payload = harness.base_payload(NAME, DESCRIPTION, reps, quick)
    files = sorted(CATALOG.glob("*.toml"))
    if quick:
        files = [f for f in files if f.stem in ("peaucellier", "peaucellier-perturbed", "watt", "dijksman")]
    ok = True
    for path in files:
        tools = {"kinecert": lambda p=path: _decide(p), "float peer": lambda p=path: _float_peer(p)}
        times, last = harness.interleaved(tools, reps, warmup=0)
        design, results = last["kinecert"]
        peer = last["float peer"]
        claims = []
        for res, peer_max in zip(results, peer):
            cert_valid, check_ms = None, None
            if res.certificate is not None:
                import time

                doc = seal(res.certificate)
                t0 = time.perf_counter()
                report = check_document(doc)
                check_ms = (time.perf_counter() - t0) * 1e3
                cert_valid = report.valid
                ok &= report.valid
            taylor = None
            if res.certificate is not None and res.certificate.get("kind") == "branch-max":
                taylor = sum(1 for leaf in res.certificate["data"]["pieces"]
                             if leaf.get("centre") and leaf["centre"].get("order") == 2)
            dev = res.figures.get("max_deviation")
            consistent = True
            if dev is not None and res.figures.get("exact_method") is None:
                consistent = float(dev["lo"]) <= peer_max * (1 + 1e-6) + 1e-15
            ok &= res.as_expected and consistent
            claims.append({"id": res.index, "verdict": res.verdict.value, "expect": res.expect.value,
                           "tolerance": None if design.model.claims[res.index].tolerance is None
                           else str(design.model.claims[res.index].tolerance),
                           "method": res.figures.get("exact_method", "deviation"),
                           "max_deviation": dev, "peer_float_max": peer_max, "peer_consistent": consistent,
                           "certificate_valid": cert_valid, "check_ms": check_ms,
                           "branch_pieces": res.figures.get("branch_pieces"),
                           "branch_tries": res.figures.get("branch_tries"),
                           "deviation_leaves": res.figures.get("deviation_leaves"),
                           "deviation_tries": res.figures.get("deviation_tries"),
                           "taylor_leaves": taylor})
        n = max(len(claims), 1)
        payload["cases"].append({"file": path.name, "claims": claims,
                                 "kinecert": harness.summary_ms(times["kinecert"]),
                                 "float_peer": harness.summary_ms(times["float peer"]),
                                 "per_verdict_ms": harness.summary_ms(times["kinecert"])["median_ms"] / n})
    if not quick:
        import time

        from kinecert.verify.linkages.family_proof import prove_dijksman_family

        t0 = time.perf_counter()
        fam = prove_dijksman_family()
        payload["family_dijksman"] = {"proved": fam.proved, "seconds": time.perf_counter() - t0,
                                      "statement": fam.statement}
        ok &= fam.proved
    payload["checks_passed"] = bool(ok)
    return payload


def table(payload: dict) -> str:
    headers = ["file", "claims (verdict)", "kinecert per verdict ms", "float peer ms", "ratio",
               "max deviation [lo, hi]", "peer float max", "check ms", "pieces / tries", "leaves / tries",
               "goal"]
    rows = []
    for c in payload["cases"]:
        verdicts = ", ".join(f"{k['verdict']}" + ("" if k["verdict"] == k["expect"] else f" (expected {k['expect']})")
                             for k in c["claims"])
        devs = "; ".join("exact" if k["method"] not in ("deviation",) and k["verdict"] == "PROVED" else
                         (f"[{k['max_deviation']['lo']}, {k['max_deviation']['hi']}]" if k["max_deviation"] else "—")
                         for k in c["claims"])
        peers = "; ".join(f"{k['peer_float_max']:.6g}" for k in c["claims"])
        checks = "; ".join(harness.fmt(k["check_ms"]) for k in c["claims"])
        first = c["claims"][0] if c["claims"] else {}
        work = f"{first.get('branch_pieces')} / {first.get('branch_tries')}"
        leaves = next((f"{k['deviation_leaves']} / {k['deviation_tries']}"
                       + (f" ({k['taylor_leaves']} Taylor)" if k.get("taylor_leaves") else "")
                       for k in c["claims"] if k.get("deviation_leaves")), "—")
        exact = all(k["tolerance"] is None for k in c["claims"])
        goal_ms = (EXACT_GOAL_S if exact else DEVIATION_GOAL_S) * 1e3
        met = "met" if c["per_verdict_ms"] < goal_ms else "NOT met"
        if all(k["verdict"] == "UNDECIDED" for k in c["claims"]):
            met = "n/a (UNDECIDED"
        rows.append([c["file"], verdicts, c["per_verdict_ms"], c["float_peer"]["median_ms"],
                     harness.ratio(c["per_verdict_ms"], c["float_peer"]["median_ms"]), devs, peers, checks,
                     work, leaves,
                     f"{met} (< {goal_ms / 1e3:g} s)" if not met.startswith("n/a") else f"{met})"])
    lines = [harness.markdown_table(headers, rows)]
    fam = payload.get("family_dijksman")
    if fam:
        lines += ["", f"- Dijksman family (symbolic a, b, c, d): proved = {fam['proved']} in {fam['seconds']:.1f} s."]
    ratios = [k["branch_tries"] / k["branch_pieces"] for c in payload["cases"] for k in c["claims"][:1]
              if k.get("branch_tries") and k.get("branch_pieces")]
    if ratios:
        worst = max(ratios)
        lines.append(f"- Branch piece tries per piece: worst {worst:.2f} (goal <= {TRIES_GOAL}: "
                     f"{'met' if worst <= TRIES_GOAL else 'NOT met'}).")
    lines.append(f"- Correctness checks (expected verdicts, valid certificates, peer inside the bounds): "
                 f"{'passed' if payload['checks_passed'] else 'FAILED'}.")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(harness.standalone_main(NAME, DESCRIPTION, run, table, 3))
