"""Benchmark 2: all 3-RPR forward-kinematics poses in a box, kinecert ``solve_all`` vs codac ``pave``
with ``CtcInverse``, interleaved in one run.

Domain: x, y in [-20, 20], c, s in [-9/8, 9/8] (c = cos θ, s = sin θ: every θ). The two tools do
not answer the same question, and the table says so:

- kinecert ``solve_all`` proves that the domain holds exactly ``count`` roots, each unique in its
  certified Krawczyk box (existence, uniqueness, and no other root) — expected: count == 2,
  complete == True;
- codac ``pave(x0, CtcInverse(f, 0), eps)`` returns an outer paving: no root lies outside its
  boxes, but no box is proven to hold a root, nor a single one. It runs at eps = 1e-3, 1e-6 and
  at eps = the widest kinecert root enclosure (so codac's boxes are as tight as kinecert's),
  with the centred form (codac's default), and once without it at 1e-6.

Also the two bundled robot examples as ``kinecert check`` decides them (examples/robots/3rpr-fk.toml,
6 unknowns with the radical unknowns of sqrt(50) and sqrt(26), and 3rpr-six-poses.toml): the model's
system (pose / L, L the normalising scale) and domain, against codac on the same unknowns and box,
given the equations as a user writes them (squares of the leg vectors) and given kinecert's expanded
polynomials (what kinecert evaluates). The benchmark 3-RPR likewise: kinecert parses the equations of
systems.py into expanded polynomials, codac gets them as written ("factored") and, for the
like-for-like ratio, expanded.

Work is reported beside the times: kinecert's boxes processed (each box screened once per level,
a contracted box once more), its levels, projection box-passes, float Krawczyk images and Arb
Krawczyk tests; codac's contractor calls (the nodes of its paving tree: ``pave`` contracts each node
once, with one CtcInverse call = forward-backward + centred form).

Each kinecert case also records a profile: its time by phase (projection, J(B), inverses, the float
Krawczyk screen, root certification, Arb tests, bookkeeping), from runs outside the timed ones.

Each system is also solved in kinecert's lifted formulation (verify/robots/model.py
``forward_kinematics(..., formulation="lifted")``; for the benchmark 3-RPR the same lifted equations,
written out in systems.py): the leg vector e_i of every leg whose platform point is not (0, 0) becomes
two unknowns with two linear equations and |e_i|^2 - l_i^2 = 0 — the information of the factored
form, as short sparse polynomials. Same box for (x, y, c, s), the same stopping rule; its poses are
the (x, y, c, s) projections of its roots, checked against the expanded formulation's. For the robot
examples the lifted case is what ``kinecert check`` runs (verify/robots/check.py FK_FORMULATION), and
the goal ratio is taken on it. Once more with ``solve_all(..., blocks=True)`` on the same equations,
non-linear first (verify/robots/model.py gauss_seidel_order): Gauss-Seidel projection passes by blocks.

Consistency check: every kinecert root enclosure meets some codac box (both enclose the same
true roots). Run ``python benchmarks/bench_fk_paving.py [--quick]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402
import systems  # noqa: E402
from peers import codac_fk  # noqa: E402

from kinecert.formats import load_design  # noqa: E402
from kinecert.verify.arith.box import Box  # noqa: E402
from kinecert.verify.arith.polynomial import PolySystem  # noqa: E402
from kinecert.verify.robots.check import FK_FORMULATION  # noqa: E402
from kinecert.verify.robots.model import (  # noqa: E402
    forward_kinematics, gauss_seidel_order, nonlinear_first, normalising_scale,
)
from kinecert.verify.solve.branch_and_prune import Budget, solve_all  # noqa: E402

NAME = "fk_paving"
DESCRIPTION = ("Branch-and-prune over the 3-RPR FK workspace (theta all): kinecert solve_all "
               "(existence + uniqueness + completeness) vs codac pave with CtcInverse (outer paving)")
EXPECTED_COUNT = 2
CODAC_EPS = (1e-3, 1e-6)
ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = (("examples/robots/3rpr-fk.toml", 2), ("examples/robots/3rpr-six-poses.toml", 6))


def run(reps: int, quick: bool) -> dict:
    payload = harness.base_payload(NAME, DESCRIPTION, reps, quick)
    bs = systems.three_rpr()
    system = systems.kinecert_system(bs)
    systems.check_consistency(bs, system)
    domain = Box.from_intervals(systems.RPR_DOMAIN)
    budget = Budget()
    payload["settings"].update({
        "domain": domain.to_text(), "kinecert_call": "solve_all(system, domain, prec=53, budget=Budget())",
        "budget": {"max_boxes": budget.max_boxes, "seconds": budget.seconds, "min_width": str(budget.min_width)},
        "codac_call": "pave(x0, CtcInverse(f, [0,0]^4, with_centered_form), eps); contractor construction timed",
    })

    # kinecert first (alone, for the enclosure width that sets codac's third eps), then all interleaved
    first = solve_all(system, domain, budget=budget)
    roots = first.distinct_roots
    kc_width = max((float(r.enclosure.width()) for r in roots), default=1e-9)
    available = codac_fk.available()
    lifted_system = PolySystem.from_strings(systems.RPR_LIFTED_EQUATIONS, systems.RPR_LIFTED_VARIABLES)
    lifted_domain = Box.from_intervals(systems.RPR_LIFTED_DOMAIN)
    _check_lifted_3rpr(lifted_system, bs)
    blocks_system = nonlinear_first(lifted_system)
    tools = {"kinecert": lambda: solve_all(system, domain, budget=budget),
             LIFTED: lambda: solve_all(lifted_system, lifted_domain, budget=budget),
             BLOCKS: lambda: solve_all(blocks_system, lifted_domain, budget=budget, blocks=True)}
    settings = []
    if available:
        function = codac_fk.rpr_function()
        for p in ([0.5, 0.25, -0.5, 2.0], [3.0, -1.0, 0.75, 0.125]):
            got = [lo for lo, _ in codac_fk.evaluate(function, p)]
            want = list(bs.f(np.array(p)))
            assert all(abs(a - b) <= 1e-9 * (1 + abs(b)) for a, b in zip(got, want)), "codac f differs"
        # kinecert evaluates the expanded polynomials of systems.py; codac gets the equations as written
        # (squares of the leg vectors: "factored") and, for the like-for-like ratio, the same expanded ones
        expanded = codac_fk.polynomial_function([t.as_pair() for t in system.term_lists], system.nvars)
        for p in ([0.5, 0.25, -0.5, 2.0], [3.0, -1.0, 0.75, 0.125]):
            got = [lo for lo, _ in codac_fk.evaluate(expanded, p)]
            want = list(bs.f(np.array(p)))
            assert all(abs(a - b) <= 1e-9 * (1 + abs(b)) for a, b in zip(got, want)), "codac expanded f differs"
        settings = [(eps, True, "factored") for eps in CODAC_EPS] + [(kc_width, True, "factored"),
                                                                     (1e-6, False, "factored"),
                                                                     (1e-3, True, "expanded")]
        for eps, centred, form in settings:
            key = f"codac {form} eps={eps:.3g}{'' if centred else ' (no centred form)'}"
            f = function if form == "factored" else expanded
            tools[key] = (lambda e=eps, c=centred, f=f: codac_fk.pave(f, systems.RPR_DOMAIN, e, c))
    times, last = harness.interleaved(tools, reps, warmup=0)

    result = last["kinecert"]
    kc = {**harness.summary_ms(times["kinecert"]), "system": "3-RPR (benchmarks/systems.py)",
          "stats": result.stats,
          "seconds_reported": result.seconds, "complete": result.complete, "count": result.count,
          "expected_count": EXPECTED_COUNT, "reason": result.reason, "boxes_processed": result.boxes,
          "certified_boxes": len(roots),
          "root_enclosures": [r.enclosure.to_text() for r in roots],
          "root_points": [[float(v) for v in r.point] for r in roots],
          "max_enclosure_width": kc_width,
          "max_certified_box_width": max((float(r.box.width()) for r in roots), default=None),
          "undecided_boxes": len(result.undecided),
          "proves": {"existence": True, "uniqueness": True, "no_other_roots": bool(result.complete)}}
    kc["profile"] = profile(system, domain, budget)
    payload["cases"].append({"tool": "kinecert", "setting": "solve_all, prec 53", **kc})
    ok = result.complete and result.count == EXPECTED_COUNT
    ok = _lifted_case(payload, "3-RPR (benchmarks/systems.py)", last[LIFTED], times[LIFTED], roots, lifted_system,
                      lifted_domain, budget, EXPECTED_COUNT) and ok
    ok = _lifted_case(payload, "3-RPR (benchmarks/systems.py)", last[BLOCKS], times[BLOCKS], roots, blocks_system,
                      lifted_domain, budget, EXPECTED_COUNT, blocks=True) and ok
    if available:
        for (eps, centred, form), key in zip(settings, [k for k in tools if k not in ("kinecert", LIFTED, BLOCKS)]):
            pr = last[key]
            meets = all(any(codac_fk.box_meets(b, r.enclosure.lo, r.enclosure.hi) for b in pr.boxes)
                        for r in roots + last[LIFTED].distinct_roots)
            ok = ok and meets
            payload["cases"].append({
                "tool": "codac", "system": "3-RPR (benchmarks/systems.py)", "setting": key,
                **harness.summary_ms(times[key]), "eps": eps, "contractor_calls": pr.contractor_calls,
                "equations": form,
                "centred_form": centred, "boxes": len(pr.boxes), "connected_subsets": len(pr.subsets),
                "max_box_width": pr.max_box_width, "subset_hulls": pr.subsets,
                "meets_every_kinecert_enclosure": meets,
                "proves": {"existence": False, "uniqueness": False, "no_other_roots": True},
            })
    else:
        payload["cases"].append({"tool": "codac", "skipped": "codac is not installed (pip install -e '.[bench]')"})
    for path, expected in EXAMPLES:
        ok = _example(payload, path, expected, reps, available, budget) and ok
    payload["rounding"] = {
        "mode_for_kinecert": harness.rounding_mode_name(),
        "codac_import_changed_mode": codac_fk.IMPORT_CHANGED_MODE,
        "codac_mode_fegetround": codac_fk.CODAC_MODE,
        "note": "codac runs under the mode it sets on import; everything else under the caller's mode",
    }
    if available and codac_fk.IMPORT_CHANGED_MODE:
        # diagnostic: what a process that merely imports codac does to kinecert's search
        with codac_fk.codac_rounding():
            mode = harness.rounding_mode_name()
            t0 = time.perf_counter()
            under = solve_all(system, domain, budget=budget)
            seconds = time.perf_counter() - t0
        payload["diagnostic_kinecert_under_codac_rounding"] = {
            "rounding_mode": mode, "ms": seconds * 1e3, "complete": under.complete, "count": under.count,
            "reason": under.reason, "boxes_processed": under.boxes, "undecided_boxes": len(under.undecided)}
    payload["checks_passed"] = bool(ok)
    payload["kinecert_count"] = result.count
    payload["kinecert_complete"] = result.complete
    return payload


def _example(payload: dict, path: str, expected: int, reps: int, available: bool, budget: Budget) -> bool:
    """One bundled robot example: kinecert's model system and domain, codac on the same unknowns and box."""
    robot = load_design(ROOT / path).model
    scale = normalising_scale(robot)
    fk = forward_kinematics(robot, scale)
    system, domain = fk.system, fk.domain
    first = solve_all(system, domain, budget=budget)
    roots = first.distinct_roots
    kc_width = max((float(r.enclosure.width()) for r in roots), default=1e-9)
    lifted = forward_kinematics(robot, scale, formulation="lifted")
    blocks = gauss_seidel_order(lifted)
    tools = {"kinecert": lambda: solve_all(system, domain, budget=budget),
             LIFTED: lambda: solve_all(lifted.system, lifted.domain, budget=budget),
             BLOCKS: lambda: solve_all(blocks.system, blocks.domain, budget=budget, blocks=True)}
    settings = []
    if available:
        inv = 1 / float(scale)
        platform = [(float(px) * inv, float(py) * inv) for px, py in robot.platform]
        bases = [(float(leg.base[0]) * inv, float(leg.base[1]) * inv) for leg in robot.legs]
        lengths_sq = []
        for leg in robot.legs:
            ball = (leg.length * leg.length).to_arb(80) / (float(scale) ** 2)
            lengths_sq.append((float(ball.lower()), float(ball.upper())))
        lengths_sq = [(np.nextafter(a, -np.inf), np.nextafter(b, np.inf)) for a, b in lengths_sq]
        factored = codac_fk.robot_function(platform, bases, lengths_sq, list(fk.radicals.values()))
        expanded = codac_fk.polynomial_function([t.as_pair() for t in system.term_lists], system.nvars)
        box = [(float(a), float(b)) for a, b in domain.intervals()]
        box = [(np.nextafter(a, -np.inf) if a != float(a) else a, b) for a, b in box]
        settings = [("factored", factored, 1e-3), ("factored", factored, kc_width), ("expanded", expanded, 1e-3)]
        for form, function, eps in settings:
            key = f"codac {form} eps={eps:.3g}"
            tools[key] = (lambda f=function, e=eps: codac_fk.pave(f, box, e, True))
    times, last = harness.interleaved(tools, reps, warmup=0)
    result = last["kinecert"]
    name = Path(path).name
    ok = result.complete and result.count == expected
    payload["cases"].append({
        "tool": "kinecert", "system": name, "setting": "solve_all, prec 53", **harness.summary_ms(times["kinecert"]),
        "complete": result.complete, "count": result.count, "expected_count": expected, "reason": result.reason,
        "boxes_processed": result.boxes, "certified_boxes": len(roots), "stats": result.stats,
        "max_enclosure_width": kc_width, "undecided_boxes": len(result.undecided),
        "profile": profile(system, domain, budget),
        "proves": {"existence": True, "uniqueness": True, "no_other_roots": bool(result.complete)}})
    ok = _lifted_case(payload, name, last[LIFTED], times[LIFTED], roots, lifted.system, lifted.domain, budget,
                      expected, check=FK_FORMULATION == "lifted") and ok
    ok = _lifted_case(payload, name, last[BLOCKS], times[BLOCKS], roots, blocks.system, blocks.domain, budget,
                      expected, blocks=True) and ok
    for (form, _, eps), key in zip(settings, [k for k in tools if k not in ("kinecert", LIFTED, BLOCKS)]):
        pr = last[key]
        meets = all(any(codac_fk.box_meets(b, r.enclosure.lo, r.enclosure.hi) for b in pr.boxes) for r in roots)
        meets = meets and all(any(codac_fk.box_meets(b[:4], r.enclosure.lo[:4], r.enclosure.hi[:4]) for b in pr.boxes)
                              for r in last[LIFTED].distinct_roots)
        ok = ok and meets
        payload["cases"].append({
            "tool": "codac", "system": name, "setting": key, **harness.summary_ms(times[key]), "eps": eps,
            "centred_form": True, "equations": form, "boxes": len(pr.boxes), "connected_subsets": len(pr.subsets),
            "contractor_calls": pr.contractor_calls, "max_box_width": pr.max_box_width,
            "meets_every_kinecert_enclosure": meets,
            "proves": {"existence": False, "uniqueness": False, "no_other_roots": True}})
    return ok


LIFTED = "kinecert lifted"
BLOCKS = "kinecert lifted, Gauss-Seidel blocks"


def _check_lifted_3rpr(lifted_system, bs) -> None:
    """The lifted equations of systems.py vanish exactly where the expanded ones do: at a rational pose,
    its lifted point (the leg vectors) zeroes the linear equations and gives the expanded residuals."""
    from fractions import Fraction
    pose = (Fraction(7, 3), Fraction(-5, 2), Fraction(3, 5), Fraction(4, 5))
    got = [Fraction(int(v.p), int(v.q)) for v in lifted_system.evaluate_exact(list(systems.rpr_lifted_point(*pose)))]
    want = [systems.poly_eval(p, pose) for p in bs.polys]
    assert got[1:3] == [0, 0] and got[4:6] == [0, 0], "lifted 3-RPR: a leg vector equation fails"
    assert [got[0], got[3], got[6], got[7]] == want, "lifted 3-RPR: the leg equations differ from the expanded ones"


def _lifted_case(payload, name, result, timings, expanded_roots, system, domain, budget, expected,
                 blocks: bool = False, check: bool = False) -> bool:
    """The lifted formulation's case; True when it is complete with the expected count and every root
    projects into (meets) exactly one root enclosure of the expanded formulation, bijectively."""
    roots = result.distinct_roots
    matches = [[k for k, e in enumerate(expanded_roots)
                if all(a <= d and c <= b for a, b, c, d in zip(r.enclosure.lo[:4], r.enclosure.hi[:4],
                                                               e.enclosure.lo[:4], e.enclosure.hi[:4]))]
               for r in roots]
    bijective = (len(roots) == len(expanded_roots) and all(len(m) == 1 for m in matches)
                 and len({m[0] for m in matches}) == len(roots))
    payload["cases"].append({
        "tool": "kinecert", "system": name,
        "setting": "solve_all, lifted formulation" + (", Gauss-Seidel blocks" if blocks else "") + ", prec 53"
                   + (" (what kinecert check runs)" if check else ""),
        "formulation": "lifted", "blocks": blocks, "used_by_check": check,
        "unknowns": list(system.variables), **harness.summary_ms(timings),
        "complete": result.complete, "count": result.count, "expected_count": expected, "reason": result.reason,
        "boxes_processed": result.boxes, "certified_boxes": len(roots), "stats": result.stats,
        "max_enclosure_width": max((float(r.enclosure.width()) for r in roots), default=1e-9),
        "undecided_boxes": len(result.undecided), "poses_match_expanded": bijective,
        "profile": profile(system, domain, budget, blocks=blocks),
        "proves": {"existence": True, "uniqueness": True, "no_other_roots": bool(result.complete)}})
    return bool(result.complete and result.count == expected and bijective)


PROFILE_REPS = 5


def profile(system, domain, budget: Budget, reps: int = PROFILE_REPS, blocks: bool = False) -> dict:
    """Where one solve_all spends its time, by phase (best of ``reps`` untimed-elsewhere runs, outside
    the interleaved timing): each phase's wall time measured by wrapping the solver's methods
    (nested phases are counted once, in the innermost); "bookkeeping" is the rest (the per-box
    Python of the levels: nodes, exact boxes, cuts, the queue and the certificate tree)."""
    import kinecert.verify.solve.branch_and_prune as bp
    import kinecert.verify.solve.projection_np as pn

    phases = {}
    stack = []
    saved = []

    def wrap(owner, attr, label):
        original = getattr(owner, attr)
        saved.append((owner, attr, original))

        def timed(*args, **kwargs):
            start = time.perf_counter()
            stack.append(0.0)
            try:
                return original(*args, **kwargs)
            finally:
                inner = stack.pop()
                spent = time.perf_counter() - start
                phases[label] = phases.get(label, 0.0) + spent - inner
                if stack:
                    stack[-1] += spent
        setattr(owner, attr, timed)

    wrap(pn.ProjectionContractor, "fixpoint", "projection passes (to a fixpoint, all boxes of a level)")
    wrap(bp, "_krawczyk_promising", "J(B) midpoint inverses and the Newton-regime estimate")
    wrap(bp, "krawczyk_screen", "float Krawczyk screen (F at the centres, centred form, K(B))")
    wrap(bp, "krawczyk_images", "float Krawczyk images of root-box candidates")
    wrap(bp, "certify_root", "certify_root (float path, Arb where it cannot decide)")
    wrap(bp._Solver, "_ktest", "Arb Krawczyk tests")
    for name in ("_cover_near_root", "_try_krawczyk", "_register", "_inflate", "_self_certified",
                 "_register_certified_box"):
        wrap(bp._Solver, name, "root certification: covers, registration (Python, float hints)")
    best = None
    try:
        j_eval = bp._compiled(system, blocks)[2]
        wrap(j_eval, "evaluate", "J(B) enclosures (float engine)")
        for _ in range(reps):
            phases.clear()
            start = time.perf_counter()
            solve_all(system, domain, budget=budget, blocks=blocks)
            total = time.perf_counter() - start
            if best is None or total < best[0]:
                best = (total, dict(phases))
    finally:
        for owner, attr, original in reversed(saved):
            setattr(owner, attr, original)
    total, spent = best
    spent["bookkeeping (per-box Python of the levels, the queue, the certificate tree)"] = \
        total - sum(spent.values())
    return {"total_ms": total * 1e3, "reps": reps, "statistic": "the run of least total time",
            "phases_ms": {k: v * 1e3 for k, v in sorted(spent.items(), key=lambda kv: -kv[1])},
            "shares": {k: v / total for k, v in sorted(spent.items(), key=lambda kv: -kv[1])}}


def table(payload: dict) -> str:
    headers = ["system", "tool", "setting", "time ms (median)", "boxes processed", "levels", "contractor calls",
               "result boxes", "candidates", "max result width", "existence", "uniqueness", "no other roots"]
    rows = []
    for c in payload["cases"]:
        if "skipped" in c:
            rows.append([None, c["tool"], c["skipped"]] + [None] * 10)
            continue
        p = c["proves"]
        system = c.get("system")
        if c["tool"] == "kinecert":
            st = c.get("stats") or {}
            calls = (f"{st.get('projection_passes')} projection, {st.get('krawczyk_screens')} float Krawczyk, "
                     f"{st.get('arb_krawczyk_tests')} Arb Krawczyk") if st else None
            rows.append([system, "kinecert", c["setting"], c["median_ms"], c["boxes_processed"], st.get("levels"),
                         calls, c["certified_boxes"],
                         f"{c['count']} (proven)" if c["count"] is not None else "undecided",
                         c["max_enclosure_width"], p["existence"], p["uniqueness"], p["no_other_roots"]])
        else:
            rows.append([system, "codac", c["setting"], c["median_ms"], None, None, c.get("contractor_calls"),
                         c["boxes"], f"{c['connected_subsets']} subsets", c["max_box_width"], p["existence"],
                         p["uniqueness"], p["no_other_roots"]])
    lines = [harness.markdown_table(headers, rows), ""]
    systems_seen = []
    for c in payload["cases"]:
        if c.get("system") not in systems_seen and "skipped" not in c:
            systems_seen.append(c.get("system"))
    for system in systems_seen:
        expanded_case = next(c for c in payload["cases"] if c.get("system") == system and c["tool"] == "kinecert"
                             and c.get("formulation") != "lifted")
        # the goal is measured on what `kinecert check` runs (the lifted formulation for the robot examples)
        kc = next((c for c in payload["cases"] if c.get("system") == system and c.get("used_by_check")),
                  expanded_case)
        lines.append(f"- {system}: kinecert count = {kc['count']}, complete = {kc['complete']} "
                     f"(expected count == {kc.get('expected_count', EXPECTED_COUNT)}, complete == True: "
                     f"{'OK' if kc['complete'] and kc['count'] == kc.get('expected_count', EXPECTED_COUNT) else 'FAILED'}).")
        codac_rows = [c for c in payload["cases"] if c.get("system") == system and c["tool"] == "codac"
                      and "skipped" not in c]
        if codac_rows:
            fastest = min(codac_rows, key=lambda c: c["median_ms"])
            ratio = kc["median_ms"] / fastest["median_ms"]
            lines.append(f"  Goal <= 1x codac (done at <= 3x): kinecert {kc['median_ms']:.4g} ms "
                         f"({kc['setting']}) vs codac "
                         f"{fastest['median_ms']:.4g} ms ({fastest['setting']}): ratio {ratio:.3g} — "
                         f"{'met' if ratio <= 1 else 'done (<= 3x)' if ratio <= 3 else 'NOT met'}. "
                         "Every kinecert root enclosure meets a codac box: "
                         f"{'yes' if all(c['meets_every_kinecert_enclosure'] for c in codac_rows) else 'NO'}.")
            for lifted in [c for c in payload["cases"] if c.get("system") == system and c.get("formulation") == "lifted"]:
                factored = [c for c in codac_rows if c.get("equations") == "factored"] or codac_rows
                best = min(factored, key=lambda c: c["median_ms"])
                lines.append(f"  Lifted formulation{', Gauss-Seidel blocks' if lifted.get('blocks') else ''} "
                             f"({len(lifted['unknowns'])} unknowns): kinecert {lifted['median_ms']:.4g} ms, "
                             f"{lifted['boxes_processed']} boxes, {lifted['stats'].get('levels')} levels, "
                             f"{lifted['stats'].get('projection_passes')} projection box-passes, count "
                             f"{lifted['count']} (poses match the expanded formulation's: "
                             f"{'yes' if lifted['poses_match_expanded'] else 'NO'}); "
                             f"{expanded_case['median_ms'] / lifted['median_ms']:.3g}x faster than expanded; ratio to codac "
                             f"{best['median_ms']:.4g} ms ({best['setting']}): {lifted['median_ms'] / best['median_ms']:.3g}.")
            same = [c for c in codac_rows if c.get("equations") == "expanded"]
            if same:
                like = min(same, key=lambda c: c["median_ms"])
                lines.append(f"  On the same expanded polynomials kinecert evaluates: codac {like['median_ms']:.4g} ms "
                             f"({like['setting']}, {like['contractor_calls']} contractor calls): ratio "
                             f"{expanded_case['median_ms'] / like['median_ms']:.3g} (kinecert expanded).")
    for c in payload["cases"]:
        prof = c.get("profile")
        if c["tool"] == "kinecert" and prof:
            parts = ", ".join(f"{k.split(' (')[0]} {100 * v:.0f}%" for k, v in prof["shares"].items() if v >= 0.005)
            label = "expanded" if c.get("formulation") != "lifted" else \
                "lifted, Gauss-Seidel blocks" if c.get("blocks") else "lifted"
            lines.append(f"- Profile, {c['system']}, {label} ({prof['total_ms']:.3g} ms, best of {prof['reps']}): {parts}.")
    diag = payload.get("diagnostic_kinecert_under_codac_rounding")
    if diag:
        lines.append(f"- Caution: `import codac` switches the process to {diag['rounding_mode']} rounding; "
                     f"codac ran under it, kinecert under {payload['rounding']['mode_for_kinecert']}. "
                     f"kinecert solve_all run once under {diag['rounding_mode']} rounding: complete = "
                     f"{diag['complete']}, count = {diag['count']} ({diag['reason'] or 'no reason'}).")
    return "\n".join(lines)


def main(argv=None) -> int:
    return harness.standalone_main(NAME, DESCRIPTION, run, table, 7, argv)


if __name__ == "__main__":
    sys.exit(main())
