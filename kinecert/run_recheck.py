"""``kinecert recheck``: the independent checker (kinecert.certificates.check) over files and folders."""

from __future__ import annotations

from kinecert.certificates.check import recheck_paths

from .output import EXIT_BAD, EXIT_MISMATCH, EXIT_OK, emit_json
from .report import printable


def run_recheck(args) -> int:
    reports = recheck_paths(args.paths)
    unreadable = any(r.unreadable for r in reports)
    invalid = any(not r.valid for r in reports)
    for r in reports:
        if args.json:
            emit_json({"file": r.path, "valid": r.valid, "unreadable": r.unreadable, "kind": r.kind,
                       "verdict": r.verdict, "claim": r.claim, "established": r.established, "reasons": r.reasons,
                       "unverified_assumptions": r.unverified_assumptions})
        else:  # every text from a certificate (or its path) escaped: no input can add a line here
            status = "VALID" if r.valid else "UNREADABLE" if r.unreadable else "INVALID"
            print(f"{status:10} {printable(r.path)}  {printable(r.kind or '-')} {printable(r.verdict or '-')}")
            if r.established:   # the checker's own sentence, derived from the verified data
                print(f"    established: {printable(r.established)}")
            for reason in r.reasons:
                print(f"    reason: {printable(reason)}")
            for assumption in r.unverified_assumptions:
                print(f"    not verified: {printable(assumption)}")
    if not reports:
        print("kinecert: no certificates found")
        return EXIT_BAD
    return EXIT_BAD if unreadable else EXIT_MISMATCH if invalid else EXIT_OK
