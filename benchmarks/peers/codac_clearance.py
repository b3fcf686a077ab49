"""Peer for the clearance benchmark: codac 2's separation test (``pave`` of a ``CtcInverse`` onto (-inf, 0]^m,
then ``connected_subsets``) as one capped attempt in a child process.

The test is uncertified: an outer paving's connected subsets can only suggest that two poses are separated,
and codac does not identify θ = -π with θ = π. "Separated" here means: each pose lies in a box of some subset
and no subset holds both.

Each attempt runs as ``nice -n 19 python codac_clearance.py DELTA EPS`` under an address-space limit
(``RLIMIT_AS``) and a CPU-time limit (``RLIMIT_CPU``), with a wall-clock timeout on top; the child reports the
paving as soon as it exists, so an attempt stopped inside ``connected_subsets`` still records the pave time
and box count. The parent kills only the child it started.
"""

from __future__ import annotations

import json
import math
import resource
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve()


def attempt(delta: Fraction, eps: float, *, cpu_cap: float = 120.0, wall_cap: float = 360.0,
            memory_bytes: int = 4 << 30) -> dict:
    """One separation test at ``delta`` and ``eps`` (codac's pave + connected_subsets), capped; the record
    always says whether it finished and, if not, which limit stopped it."""

    def limits():
        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
        resource.setrlimit(resource.RLIMIT_CPU, (int(cpu_cap), int(cpu_cap) + 10))

    command = ["nice", "-n", "19", sys.executable, str(HERE), str(delta), repr(eps)]
    start = time.perf_counter()
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=limits, cwd=str(HERE.parents[1]))
    timed_out = False
    try:
        out, err = proc.communicate(timeout=wall_cap)
    except subprocess.TimeoutExpired:
        timed_out = True
        proc.kill()
        out, err = proc.communicate()
    wall = time.perf_counter() - start
    record = {"eps": eps, "wall_seconds": wall, "finished": False, "separated": None}
    for line in out.splitlines():
        if line.startswith("{"):
            record.update(json.loads(line))
    if not record["finished"]:
        if timed_out:
            record["stopped_by"] = f"wall-clock cap {wall_cap:g} s"
        elif proc.returncode == -24:   # SIGXCPU
            record["stopped_by"] = f"CPU cap {cpu_cap:g} s"
        elif "MemoryError" in err or "bad_alloc" in err:
            record["stopped_by"] = f"memory cap {memory_bytes >> 20} MiB"
        else:
            record["stopped_by"] = f"exit status {proc.returncode}: {err.strip()[-300:]}"
    return record


def _child(delta_text: str, eps: float) -> None:
    sys.path.insert(0, str(HERE.parents[1]))
    import bench_clearance
    from peers import codac_fk

    codac_fk.available()
    codac = codac_fk.codac
    robot = bench_clearance._robot()
    f, m = bench_clearance._codac_function(robot, Fraction(delta_text), bench_clearance.CODAC_L)
    points = [(float(x), float(y), float(u) * math.pi) for x, y, u in bench_clearance.SEEDS]
    with codac_fk.codac_rounding():
        wall0, cpu0 = time.perf_counter(), time.process_time()
        ctc = codac.CtcInverse(f, codac.IntervalVector([[-math.inf, 0.0]] * m))
        x0 = codac.IntervalVector(bench_clearance.CODAC_BOX)
        paving = codac.pave(x0, ctc, eps)
        wall1, cpu1 = time.perf_counter(), time.process_time()
        boxes = len(paving.boxes(codac.PavingOut.outer))
        print(json.dumps({"pave_seconds": wall1 - wall0, "pave_cpu_seconds": cpu1 - cpu0, "outer_boxes": boxes}),
              flush=True)
        subsets = paving.connected_subsets()
        wall2, cpu2 = time.perf_counter(), time.process_time()
        holders = [[k for k, sub in enumerate(subsets)
                    if any(all(b[i].lb() <= p[i] <= b[i].ub() for i in range(3)) for b in sub.boxes())]
                   for p in points]
    separated = bool(holders[0]) and bool(holders[1]) and not set(holders[0]) & set(holders[1])
    print(json.dumps({"finished": True, "seconds": wall2 - wall0, "cpu_seconds": cpu2 - cpu0,
                      "subsets_seconds": wall2 - wall1, "subsets": len(subsets), "holders": holders,
                      "separated": separated,
                      "max_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}), flush=True)


if __name__ == "__main__":
    _child(sys.argv[1], float(sys.argv[2]))
