"""Clearance spaces (Bamberger, Shoham & Wolf): one certified decision at a given Δ beside codac, and the time to a
certified bracket of the critical clearance Δ*.

Robot: the bundled 3-RPR geometry read as a 3-PRR (examples/robots/3prr-clearance.toml), FK poses (5, 5, 0) and
about (3.370, 6.217, -0.807), Δ* ≈ 0.2019955284158 (certified saddle).

* decision: kinecert ``decide_merge`` (path-refined paving of (x, y, u = θ/π), u periodic, leg-form Arb
  enclosures, certificate built and re-checked separately) at Δ = 1/10 (separated) and Δ = 3/10 (merged);
  codac 2's ``pave`` of the same inequalities (a ``CtcInverse`` onto (-inf, 0]^m of the same functions of
  (x, y, θ) over the same box, x, y divided by L = 16, θ in [-π, π]) down to the width of kinecert's smallest
  leaf (at least 1/128: finer does not finish in minutes), then ``connected_subsets`` and whether one subset holds both poses (uncertified: outer subsets can
  only suggest separation, and codac does not identify θ = -π with θ = π).
* near Δ*: at Δ = Δ*·(1 - r), r = 1e-1, 1e-2, 1e-3, 1e-6 (Δ* the certified saddle's lower end), codac's
  separation test (peers/codac_clearance.py: pave + connected_subsets in a child under nice -n 19 with CPU
  and memory caps) with eps halved from 1/128 until the two poses lie in different subsets or one attempt
  exceeds the CPU cap (recorded as not separated within the cap), beside kinecert's single certified
  decision aimed by the saddle (``decide_merge(..., saddle=...)`` as ``critical-clearance`` runs it): the
  comparable-resolution test the goal of issue 12 is about.
* bracket: the whole ``critical-clearance`` claim (FK, grid minimax, Krawczyk saddle, the two aimed
  decisions: the multiplier-exclusion paving below the saddle, the polyline through the neck above it) at
  rel_width 1/2, 1e-3 and the default 1e-6, with the certificate's re-check time; the goal of issue 12 is
  the 1e-6 bracket in less time than codac's single uncertified decision (the slower of the two above).
"""

from __future__ import annotations

import math
import sys
import time
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

NAME = "clearance"
DESCRIPTION = "Clearance spaces: one certified decision vs codac pave + connected_subsets; time to the Δ* bracket"
EXAMPLE = ROOT / "examples/robots/3prr-clearance.toml"
SEEDS = ((Fraction(5, 16), Fraction(5, 16), Fraction(0)),
         (Fraction(3793952944436535, 1125899906842624 * 16), Fraction(6999175027588095, 1125899906842624 * 16),
          Fraction(-31243071287743, 121659665539765)))
CODAC_L = 16.0                                                    # x, y divided by L (as kinecert normalises)
CODAC_BOX = [[-1.25, 1.25], [-1.25, 1.25], [-math.pi, math.pi]]  # (x/L, y/L, θ)
NEAR = ("1e-1", "1e-2", "1e-3", "1e-6")   # r: codac's and kinecert's single test at Δ = Δ*·(1 - r)
CODAC_CPU_CAP = 120.0                     # s of CPU per codac attempt (halving stops at the first over it)


def _robot():
    import tomllib

    from kinecert.verify.robots.model import parse_robot
    return parse_robot(tomllib.loads(EXAMPLE.read_text()), str(EXAMPLE))[1]


def _codac_function(robot, delta: Fraction, L: float):
    from peers import codac_fk
    codac = codac_fk.codac
    with codac_fk.codac_rounding():
        v = codac.VectorVar(3)
        x, y, t = v[0], v[1], v[2]
        c, s = codac.cos(t), codac.sin(t)
        rows = []
        for (px, py), leg in zip(robot.platform, robot.legs):
            px, py, bx, by = (float(q) / L for q in (px, py, leg.base[0], leg.base[1]))
            d2 = codac.sqr(x + px * c - py * s - bx) + codac.sqr(y + px * s + py * c - by)
            outer = (float(leg.length) + float(leg.clearance_factor) * float(delta)) / L
            inner = (float(leg.length) - float(leg.clearance_factor) * float(delta)) / L
            rows.append(d2 - outer * outer)
            if inner > 0:
                rows.append(inner * inner - d2)
        return codac.AnalyticFunction([v], codac.vec(*rows)), len(rows)


def codac_decision(robot, delta: Fraction, eps: float):
    from peers import codac_fk
    codac = codac_fk.codac
    f, m = _codac_function(robot, delta, CODAC_L)
    with codac_fk.codac_rounding():
        start = time.perf_counter()
        ctc = codac.CtcInverse(f, codac.IntervalVector([[-math.inf, 0.0]] * m))
        x0 = codac.IntervalVector(CODAC_BOX)
        paving = codac.pave(x0, ctc, eps)
        subsets = paving.connected_subsets()
        seconds = time.perf_counter() - start
        points = [(float(x), float(y), float(u) * math.pi) for x, y, u in SEEDS]
        holders = []
        for p in points:
            holders.append([k for k, sub in enumerate(subsets)
                            if all(sub.box()[i].lb() <= p[i] <= sub.box()[i].ub() for i in range(3))])
        boxes = len(paving.boxes(codac.PavingOut.outer))
    joined = bool(set(holders[0]) & set(holders[1]))
    return {"seconds": seconds, "subsets": len(subsets), "outer_boxes": boxes, "same_subset": joined}


def kinecert_decision(robot, delta: Fraction, saddle=None):
    from kinecert.certificates.canonical import seal
    from kinecert.certificates.check import check_document
    from kinecert.verify.robots.clearance_check import decide_merge, merge_certificate
    from kinecert.verify.robots.model import normalising_scale

    start, cpu = time.perf_counter(), time.process_time()
    model, result = decide_merge(robot, normalising_scale(robot), delta, SEEDS, seconds=300, max_leaves=500_000,
                                 saddle=saddle)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu

    class D:
        path, sha256 = str(EXAMPLE), "0" * 64
    from kinecert.verify.designfile import Claim
    from kinecert.verify.verdicts import Verdict
    doc = seal(merge_certificate(D, Claim(0, "clearance-merge", Verdict.PROVED, {}), model, result, SEEDS))
    t0 = time.perf_counter()
    valid = check_document(doc).valid
    check = time.perf_counter() - t0
    widths = []
    if getattr(result, "tree", None):
        stack = [result.domain]
        for node in result.tree:
            box = stack.pop()
            if node[0] == "split":
                left, right = box.split(node[1], node[2])
                stack += [right, left]
            else:
                widths.append(min(float(w) for w in box.widths()[:2]))
    elif getattr(result, "chain", None):
        widths = [min(float(w) for w in b.widths()[:2]) for b in result.chain]
    return {"seconds": seconds, "cpu_seconds": cpu, "outcome": result.outcome, "leaves": result.leaves,
            "valid": valid, "check_seconds": check, "min_width": min(widths) if widths else None}


def certified_saddle(robot):
    """The certified saddle between the two poses, as ``critical-clearance`` finds it (grid + Krawczyk)."""
    from kinecert.verify.robots.clearance_check import _saddle_between
    from kinecert.verify.robots.model import normalising_scale
    start = time.perf_counter()
    saddle = _saddle_between(robot, normalising_scale(robot), SEEDS)[1]
    return saddle, time.perf_counter() - start


def near_critical(robot, saddle) -> list[dict]:
    """At Δ = Δ*·(1 - r) (Δ* the saddle's certified lower end, Δ rounded down to 2^-48): codac's separation
    test, eps halved from 1/128 until the poses fall in different subsets or an attempt hits the cap; and
    kinecert's single certified decision aimed by the saddle (as critical-clearance runs it)."""
    from peers import codac_clearance, codac_fk

    rows = []
    for r in NEAR:
        q = saddle.value[0] * (1 - Fraction(r))
        delta = Fraction(math.floor(q * 2 ** 48), 2 ** 48)
        row = {"r": r, "delta": str(delta), "delta_decimal": f"{float(delta):.13g}",
               "kinecert": kinecert_decision(robot, delta, saddle)}
        if codac_fk.available():
            attempts, eps = [], 1 / 128
            while eps >= 2 ** -12:
                a = codac_clearance.attempt(delta, eps, cpu_cap=CODAC_CPU_CAP)
                attempts.append(a)
                print(f"  codac r = {r}, eps = 1/{round(1 / eps)}: "
                      + (f"{a['seconds']:.1f} s, {'separated' if a['separated'] else 'one subset'}"
                         if a["finished"] else f"stopped ({a['stopped_by']})"), file=sys.stderr, flush=True)
                if a["separated"] or not a["finished"] or a["cpu_seconds"] > CODAC_CPU_CAP:
                    break
                eps /= 2
            row["codac_attempts"] = attempts
            row["codac_separated"] = bool(attempts[-1]["separated"])
        rows.append(row)
    return rows


def bracket(rel: str):
    import kinecert
    text = EXAMPLE.read_text().split("[[claims]]")[0] + (
        f'[[claims]]\nkind = "critical-clearance"\nposes = [[5, 5, 0], [3.37, 6.22, -0.81]]\nrel_width = "{rel}"\n')
    from kinecert.certificates.check import check_document
    start = time.perf_counter()
    report = kinecert.check(text)
    seconds = time.perf_counter() - start
    claim = report.claims[0]
    cc = claim.figures.get("critical_clearance")
    check = valid = None
    if claim.certificate is not None:
        start = time.perf_counter()
        valid = check_document(claim.certificate).valid
        check = time.perf_counter() - start
    return {"rel_width": rel, "seconds": seconds, "verdict": str(getattr(claim.verdict, "value", claim.verdict)),
            "lo": cc and str(cc.lo), "hi": cc and str(cc.hi), "reason": claim.reason,
            "boxes": claim.figures.get("boxes"), "valid": valid, "check_seconds": check}


def run(reps: int, quick: bool) -> dict:
    from peers import codac_fk

    payload = harness.base_payload(NAME, DESCRIPTION, reps, quick)
    robot = _robot()
    checks = True
    for delta, want in ((Fraction(1, 10), "separated"), (Fraction(3, 10), "connected")):
        ours = [kinecert_decision(robot, delta) for _ in range(max(1, min(reps, 3)))]
        best = sorted(ours, key=lambda r: r["seconds"])[len(ours) // 2]
        case = {"delta": str(delta), "kinecert": best, "kinecert_ms": [r["seconds"] * 1e3 for r in ours]}
        checks &= best["outcome"] == want and best["valid"]
        if codac_fk.available():
            # codac paves every boundary box down to eps: at kinecert's smallest leaf (often < 1e-4) it does not
            # finish in minutes, so eps is that width but at least 1/128 (recorded)
            eps = max(best["min_width"], 1 / 128)
            theirs = [codac_decision(robot, delta, eps) for _ in range(max(1, min(reps, 3)))]
            for r in theirs:
                r["eps"] = eps
            case["codac"] = sorted(theirs, key=lambda r: r["seconds"])[len(theirs) // 2]
            case["codac_ms"] = [r["seconds"] * 1e3 for r in theirs]
        payload["cases"].append(case)
    saddle, saddle_seconds = certified_saddle(robot)
    payload["saddle"] = {"lo": str(saddle.value[0]), "decimal": f"{float(saddle.value[0]):.13g}",
                         "seconds": saddle_seconds}
    payload["near_critical"] = near_critical(robot, saddle)
    checks &= all(row["kinecert"]["outcome"] == "separated" and row["kinecert"]["valid"]
                  for row in payload["near_critical"])
    payload["brackets"] = [bracket(rel) for rel in (("1/2", "1e-6") if quick else ("1/2", "1e-3", "1e-6"))]
    checks &= all(b["verdict"] == "PROVED" and b["valid"] for b in payload["brackets"])
    payload["checks_passed"] = bool(checks)
    return payload


def table(payload: dict) -> str:
    rows = []
    for case in payload["cases"]:
        k, c = case["kinecert"], case.get("codac")
        rows.append([case["delta"], k["outcome"], harness.fmt(k["seconds"] * 1e3), k["leaves"],
                     "yes" if k["valid"] else "NO", harness.fmt(k["check_seconds"] * 1e3), f"{k['min_width']:.3g}",
                     harness.fmt(c["seconds"] * 1e3) if c else "—", c["outer_boxes"] if c else "—",
                     c["subsets"] if c else "—", ("one subset" if c["same_subset"] else "different") if c else "—"])
    body = harness.markdown_table(
        ["Δ", "kinecert decision", "kinecert ms", "leaves", "certificate valid", "recheck ms", "smallest leaf",
         "codac pave+subsets ms", "codac outer boxes", "codac subsets", "codac: the two poses in"], rows)
    lines = [body, ""]
    for b in payload.get("brackets", []):
        extra = f", {b.get('boxes')} boxes, re-check {b['check_seconds']:.1f} s" if b.get("check_seconds") else ""
        lines.append(f"- critical-clearance at rel_width {b['rel_width']}: {b['verdict']} in "
                     f"{b['seconds']:.1f} s{extra}, bracket [{b['lo']}, {b['hi']}]"
                     + (f" ({b['reason']})" if b["reason"] else ""))
    near = payload.get("near_critical")
    if near:
        lines += ["", near_table(payload), ""]
    codac = [(case["delta"], case["codac"]["seconds"]) for case in payload["cases"] if case.get("codac")]
    tight = [b for b in payload.get("brackets", []) if b["rel_width"] == "1e-6"]
    if codac and tight:
        t = tight[0]["seconds"] if tight[0]["verdict"] == "PROVED" else math.inf
        shown = ", ".join(f"{c:.1f} s at Δ = {d} ({'faster' if t < c else 'slower'})" for d, c in codac)
        lines.append(f"- Goal (issue 12): the certified Δ* bracket at 1e-6 ({tight[0]['seconds']:.1f} s) against codac's "
                     f"single uncertified decision (pave + connected_subsets at eps >= 1/128, far from Δ*; the bracket is faster / slower): {shown}.")
        if near:
            parts = []
            for row in near:
                last = row.get("codac_attempts", [])[-1:] or [None]
                a = last[0]
                if a is None:
                    continue
                if a["finished"] and a["separated"]:
                    parts.append(f"r = {row['r']}: separated at eps 1/{round(1 / a['eps'])} in {a['seconds']:.1f} s "
                                 f"(the bracket is {'faster' if t < a['seconds'] else 'slower'})")
                else:
                    parts.append(f"r = {row['r']}: not separated within the cap (> {_spent(a):.0f} s)")
            lines.append(f"- Near Δ* (comparable resolution), codac's single test against the same {t:.1f} s: "
                         + "; ".join(parts) + ".")
    return "\n".join(lines)


def _spent(a: dict) -> float:
    """Seconds a codac attempt used: its own clock when it finished, else the CPU cap or wall time it hit."""
    if a["finished"]:
        return a["seconds"]
    return min(a["wall_seconds"], CODAC_CPU_CAP) if "CPU" in a.get("stopped_by", "") else a["wall_seconds"]


def near_table(payload: dict) -> str:
    """Codac's separation test and kinecert's single certified decision at Δ = Δ*·(1 - r)."""
    rows = []
    for row in payload["near_critical"]:
        k = row["kinecert"]
        attempts = row.get("codac_attempts", [])
        a = attempts[-1] if attempts else None
        if a is None:
            reached = took = verdict = pave = "—"
        else:
            reached = f"1/{round(1 / a['eps'])}"
            pave = f"{a['pave_seconds']:.1f} s, {a['outer_boxes']} boxes" if "pave_seconds" in a else "not finished"
            if a["finished"]:
                took = f"{a['seconds']:.1f} s"
                verdict = "separated" if a["separated"] else "one subset"
            else:
                took = f"> {_spent(a):.0f} s"
                verdict = f"not separated within the cap ({a['stopped_by']})"
        tried = ", ".join(f"1/{round(1 / x['eps'])}: " + (("sep." if x["separated"] else "joined") + f" {x['seconds']:.1f} s"
                                                        if x["finished"] else "stopped") for x in attempts) or "—"
        rows.append([row["r"], row["delta_decimal"], reached, took, pave, verdict, tried, k["outcome"],
                     harness.fmt(k["seconds"] * 1e3), k["leaves"], "yes" if k["valid"] else "NO",
                     f"{k['min_width']:.3g}" if k.get("min_width") else "—"])
    head = (f"Near Δ* = {payload['saddle']['decimal']} (certified saddle, {payload['saddle']['seconds']:.1f} s): "
            f"Δ = Δ*·(1 - r); codac eps halved from 1/128 until separated or an attempt exceeds "
            f"{CODAC_CPU_CAP:.0f} s CPU (codac under nice -n 19, CPU-time and 4 GiB caps)")
    return head + "\n\n" + harness.markdown_table(
        ["r", "Δ", "codac eps reached", "codac pave+subsets", "codac pave", "codac: the two poses", "codac attempts",
         "kinecert decision", "kinecert ms", "leaves", "certificate valid", "smallest leaf"], rows)


def main(argv=None) -> int:
    return harness.standalone_main(NAME, DESCRIPTION, run, table, 3, argv)


if __name__ == "__main__":
    sys.exit(main())
