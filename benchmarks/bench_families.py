"""Benchmark: symbolic straight-line families (issue 16) -- the family proof and its certificate's re-check.

For every family of verify/linkages/family_catalog.py (Peaucellier, Hart's inversor = Luo & Dai case (a),
Sylvester-Kempe = case (b), Dijksman = case (e), Hart's A-frame = (c) and Bricard = (d) as specialisations):

- **prove**: ``family_spec.prove`` -- every bar identity and the line identity (Φ, or its relative norm)
  exactly over Q[τ, parameters] with flint;
- **re-check**: ``check_document`` of the family-norm certificate (the independent checker: pure Python exact
  sparse expansion, or τ at integers for the large ones), with the checker's work count;
- **peer (per instance)**: where the catalog has an instance of the family, ``kinecert.api.check`` of that
  design file -- the per-instance proof (certified branch, tower norm over Q[τ], pin) one instance costs;
- **symbolic pin (family path)**: for the families whose line holds in every conjugate, the same design with
  the family path on (verify/linkages/family_instance.py: kind family-instance, no per-instance branch, norm
  or pin), and the re-check of both certificates: the per-instance time saved.

Correctness checks (``checks_passed``): every family PROVED, every certificate valid, every specialisation's
exact checks hold, every instance PROVED. Timings are never asserted. Dijksman's case (e) is the heavy one
(minutes of CPU on a loaded machine): it runs once per benchmark run (``HEAVY``), the others ``reps`` times.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

from kinecert.certificates.check import check_document  # noqa: E402
from kinecert.verify.linkages import family_catalog as catalog  # noqa: E402
from kinecert.verify.linkages import family_instance  # noqa: E402
from kinecert.verify.linkages import family_spec as spec  # noqa: E402

NAME = "families"
DESCRIPTION = "Symbolic straight-line families: proof, certificate re-check, vs one instance's per-instance proof"
REPO = Path(__file__).resolve().parent.parent
INSTANCES = {"peaucellier": "peaucellier", "hart-inversor": "hart-inversor", "sylvester-kempe": "sylvester-kempe",
             "dijksman": "dijksman", "hart-a-frame": "hart-a-frame", "bricard": "bricard"}
HEAVY = {"dijksman"}


def _case(name: str, reps: int, ok: list) -> dict:
    from kinecert.api import check

    family = catalog.FAMILIES[name]
    reps = 1 if name in HEAVY else reps
    results: dict = {}

    def prove():
        results["result"] = spec.prove(family)
        return results["result"]

    t_prove, _ = harness.interleaved({"prove": prove}, reps, warmup=0)
    result = results["result"]
    doc = spec.certificate(family, result) if result.proved else None
    t_check, last = harness.interleaved({"check": lambda: check_document(doc)}, reps, warmup=0) if doc else ({}, {})
    report = last.get("check")
    valid = bool(report and report.valid)
    work = None
    if valid:
        m = re.search(r"(\d+) term multiplications", report.established)
        work = int(m.group(1)) if m else None
    checks = []
    if name in catalog.SPECIALISATIONS:
        base, subs, conditions = catalog.SPECIALISATIONS[name]
        checks = spec.check_specialisation(base, family, subs, conditions)
    instance = INSTANCES.get(name)
    t_inst, inst_ok, t_inst_re = None, None, None
    if instance:
        path = REPO / "examples" / "linkages" / f"{instance}.toml"
        saved = family_instance.ENABLED
        family_instance.ENABLED = False   # the per-instance branch, norm and pin (the family path is timed below)
        try:
            t, last = harness.interleaved({"instance": lambda: check(str(path))}, 1 if name in HEAVY else reps,
                                          warmup=0)
        finally:
            family_instance.ENABLED = saved
        t_inst = harness.summary_ms(t["instance"])
        inst_ok = all(c.verdict == "PROVED" for c in last["instance"].claims)
        per_doc = last["instance"].claims[0].certificate
        t, last_r = harness.interleaved({"r": lambda: check_document(per_doc)}, 1 if name in HEAVY else reps, warmup=0)
        t_inst_re = harness.summary_ms(t["r"]) if per_doc else None
    t_fam = t_fam_re = None
    fam_kind = None
    if instance and name in family_instance.every_conjugate():
        saved = family_instance.ENABLED
        family_instance.ENABLED = True
        try:
            family_instance._family_doc(name)   # the family certificate is proved once per process
            t, last = harness.interleaved({"f": lambda: check(str(path))}, reps, warmup=0)
        finally:
            family_instance.ENABLED = saved
        t_fam = harness.summary_ms(t["f"])
        claim = last["f"].claims[0]
        fam_kind = claim.certificate["kind"] if claim.certificate else None
        if claim.verdict != "PROVED":
            ok[0] = False
        elif fam_kind == "family-instance":
            fam_doc = claim.certificate
            t, last_r = harness.interleaved({"r": lambda: check_document(fam_doc)}, reps, warmup=0)
            t_fam_re = harness.summary_ms(t["r"])
            if not last_r["r"].valid:
                ok[0] = False
    good = result.proved and valid and all(c for _, c in checks) and inst_ok is not False
    if not good:
        ok[0] = False
    return {"case": name, "title": family.title, "parameters": list(family.params), "depth": result.depth,
            "level": spec.level_of(family), "radicals": spec.radicals_of(family), "proved": result.proved,
            "prove": harness.summary_ms(t_prove["prove"]),
            "check": harness.summary_ms(t_check["check"]) if doc else None, "certificate_valid": valid,
            "checker_term_multiplications": work, "specialisation_checks": [[t, c] for t, c in checks],
            "instance": instance, "instance_check": t_inst, "instance_proved": inst_ok,
            "instance_recheck": t_inst_re, "family_path_check": t_fam, "family_path_kind": fam_kind,
            "family_instance_recheck": t_fam_re}


def run(reps: int, quick: bool) -> dict:
    payload = harness.base_payload(NAME, DESCRIPTION, reps, quick)
    ok = [True]
    for name in catalog.FAMILIES:
        payload["cases"].append(_case(name, reps, ok))
    payload["checks_passed"] = bool(ok[0])
    return payload


def table(payload: dict) -> str:
    headers = ["family", "parameters", "prove ms", "re-check ms", "checker work (term mults)", "valid",
               "one instance: kinecert check ms", "instance / family proof", "its re-check ms",
               "family path: check ms", "family-instance re-check ms"]
    rows = []
    for c in payload["cases"]:
        check_ms = c["check"]["median_ms"] if c["check"] else None
        inst = c["instance_check"]["median_ms"] if c["instance_check"] else None
        rows.append([c["case"], ", ".join(c["parameters"]), c["prove"]["median_ms"], check_ms,
                     c["checker_term_multiplications"], c["certificate_valid"], inst,
                     harness.ratio(inst, c["prove"]["median_ms"]),
                     c["instance_recheck"]["median_ms"] if c.get("instance_recheck") else None,
                     c["family_path_check"]["median_ms"] if c.get("family_path_check") else None,
                     c["family_instance_recheck"]["median_ms"] if c.get("family_instance_recheck") else None])
    return "\n".join([harness.markdown_table(headers, rows), "",
                      f"- Correctness checks (every family PROVED, certificates valid, specialisations exact, "
                      f"instances PROVED): {'passed' if payload['checks_passed'] else 'FAILED'}."])


if __name__ == "__main__":
    sys.exit(harness.standalone_main(NAME, DESCRIPTION, run, table, 3))
