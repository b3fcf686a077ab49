"""Run every kinecert benchmark, write one JSON per benchmark and the markdown table.

    python benchmarks/run_all.py            # full run (about a minute or two on 2 cores), results/
    python benchmarks/run_all.py --quick    # smoke run, 2 repetitions, results/quick/
    python benchmarks/run_all.py --profile  # also a cProfile summary of certify_root at n = 15
    python benchmarks/run_all.py --only linkages   # re-run one; the others' tables from their JSON

Writes ``<out>/<name>.json`` for krawczyk, fk_paving, scaling, checker, linkages, morphing and screws, and ``<out>/TABLE.md``
(the tables the README embeds). Exit status: 0 when every correctness check held (kinecert certified
every root and its enclosures contain the exact planted roots; solve_all proved count == 2 on 3-RPR;
the peers agree; every certificate kind and the catalog check valid), 1 otherwise — the JSON and
the tables are written either way. Timings are never asserted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_checker  # noqa: E402
import bench_clearance  # noqa: E402
import bench_families  # noqa: E402
import bench_fk_paving  # noqa: E402
import bench_krawczyk  # noqa: E402
import bench_linkages  # noqa: E402
import bench_morphing  # noqa: E402
import bench_scaling  # noqa: E402
import bench_search  # noqa: E402
import bench_screws  # noqa: E402
import harness  # noqa: E402

BENCHMARKS = (
    (bench_krawczyk, "Krawczyk certification per root", 21),
    (bench_fk_paving, "All 3-RPR forward-kinematics poses (branch-and-prune vs codac)", 7),
    (bench_scaling, "Scaling with the number of unknowns", 21),
    (bench_checker, "Certificate checker vs producer, per kind, and the catalog re-check", 7),
    (bench_linkages, "Straight-line verdicts for the linkage catalog (vs a float numpy/scipy peer)", 3),
    (bench_morphing, "Rigid links for morphing curves (Murray et al. 2006): end to end and segmentation vs n", 3),
    (bench_screws, "Exact screw-system ranks and a generic 6R claim (vs numpy's SVD rank, uncertified)", 7),
    (bench_search, "Searcher: batched LM vs scipy in a loop, certified designs per minute, 1 -> 2 workers", 3),
    (bench_families, "Symbolic straight-line families: proof and family-norm re-check (vs one instance)", 3),
    (bench_clearance, "Clearance spaces: one certified decision vs codac, time to the critical-clearance bracket", 1),
)
QUICK_REPS = 2


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Run all kinecert benchmarks.")
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_REPS} repetitions; writes results/quick/")
    parser.add_argument("--out", type=Path, default=None, help="results folder (default results/ or results/quick/)")
    parser.add_argument("--profile", action="store_true", help="print a cProfile of certify_root at n = 15")
    parser.add_argument("--only", action="append", metavar="NAME", default=None,
                        help="run only this benchmark (repeatable); the others' tables come from their "
                             "latest JSON in the results folder")
    args = parser.parse_args(argv)
    out = args.out or (harness.RESULTS / "quick" if args.quick else harness.RESULTS)
    sections = []
    failed = []
    began = time.perf_counter()
    for module, title, reps in BENCHMARKS:
        reps = QUICK_REPS if args.quick else reps
        t0 = time.perf_counter()
        if args.only and module.NAME not in args.only:
            saved = out / f"{module.NAME}.json"
            if not saved.exists():
                print(f"skipping {module.NAME}: no {saved}", file=sys.stderr)
                continue
            payload = json.loads(saved.read_text())
            payload["_loaded"] = True
            sections.append((title, module.table(payload), payload))
            continue
        payload = module.run(reps, args.quick)
        if args.profile and module is bench_krawczyk:
            text = bench_krawczyk.profile_certify()
            payload["profile_certify_n15"] = text.splitlines()
            print(text)
        path = harness.write_json(module.NAME, payload, out)
        body = module.table(payload)
        print(f"\n## {title}\n\n{body}\n\n({reps} repetitions, {time.perf_counter() - t0:.1f} s; {path})")
        sections.append((title, body, payload))
        if not payload.get("checks_passed", False):
            failed.append(module.NAME)
    first = sections[0][2]
    m = first["machine"]
    pk = m["packages"]
    header = (f"Measured {first['date']} on {m['cpu_count']} CPUs ({m['machine']}), Python {m['python']}; "
              f"kinecert {pk['kinecert']}, python-flint {pk['python-flint']}, mpmath {pk['mpmath']}, "
              f"numpy {pk['numpy']}, scipy {pk['scipy']}, codac {pk['codac']}. Medians of "
              f"{'quick (' + str(QUICK_REPS) + ' repetitions)' if args.quick else 'interleaved repetitions'}; "
              f"times in milliseconds; generated by `benchmarks/run_all.py`"
              f"{' --quick' if args.quick else ''}.")
    table = [header, ""]
    for title, body, payload in sections:
        dated = args.only and (payload.get("_loaded") or payload is not first)
        table += [f"### {title}", f"measured {payload['date']}" if dated else "", "", body, ""]
    (out / "TABLE.md").write_text(harness.wrap_prose("\n".join(table)))
    print(f"\nwrote {out / 'TABLE.md'}; total {time.perf_counter() - began:.1f} s")
    if failed:
        print(f"correctness checks FAILED in: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
