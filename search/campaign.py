"""A search campaign: starts in chunks on local worker processes or a Dask cluster, results streamed to
JSON lines, resumable, every distinct design triaged by verify/.

Reproducible: chunk k's starts come from ``numpy.random.default_rng([seed, k])`` and its roots depend
only on those starts (deflation acts within a chunk), so the chunks' results do not depend on how many
workers ran them or in which order they finished. The final list of designs is rebuilt from the chunk
records in chunk order (the first occurrence of a design represents it), so a run with 1 worker, 2
workers or a resumed run gives the same designs and verdicts.

The results file (JSON lines, ``kinecert.search-results/1``):

- ``{"type": "header", ...}`` the spec (exact points as text) and the run's parameters;
- ``{"type": "chunk", "chunk": k, "starts": n, "counts": {...}, "solutions": [...]}`` one per chunk;
- ``{"type": "design", "id": ..., "key": [...], "verdict": ..., "certificate": ...}`` one per distinct
  design, as its triage finishes;
- ``{"type": "summary", ...}`` at the end of a complete run.

A run started again on the same file skips the chunks and designs already recorded (a truncated last
line, from a killed run, is ignored).
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from kinecert.certificates.canonical import write_certificate
from kinecert.verify.errors import InputError

from .lm import ROOT, LMOptions, deflated_search, lm_batch
from .problems import make_problem
from .spec import FIRST_POINTS, ITERATIONS, SynthesisSpec
from .triage import CERTIFIED_DESIGN, REFUTED_NEAR_MISS, UNDECIDED, VERDICTS, triage

RESULTS_FORMAT = "kinecert.search-results/1"
SAME_DESIGN = 1e-6   # two designs are one when their scaled keys differ by at most this (relative)

_PROBLEMS: dict = {}


def _problem(spec_dict: dict):
    key = json.dumps(spec_dict, sort_keys=True)
    if key not in _PROBLEMS:
        _PROBLEMS.clear()
        _PROBLEMS[key] = make_problem(SynthesisSpec.from_dict(spec_dict))
    return _PROBLEMS[key]


def chunk_bounds(spec: SynthesisSpec, starts: int, k: int) -> tuple[int, int]:
    return k * spec.chunk, min(starts, (k + 1) * spec.chunk)


def run_chunk(spec_dict: dict, starts: int, k: int) -> dict:
    """The roots of chunk ``k`` (a task: runs in a worker process or on a Dask worker)."""
    spec = SynthesisSpec.from_dict(spec_dict)
    problem = _problem(spec_dict)
    lo, hi = chunk_bounds(spec, starts, k)
    rng = np.random.default_rng([spec.seed, k])
    X0 = problem.sample(rng, hi - lo)
    keep = spec.near_miss if problem.shape == "over" else None
    opts = LMOptions(batch=128, iterations=spec.iterations)
    rows, first = np.arange(hi - lo), None
    if getattr(problem, "first_stage", lambda: None)() is not None:    # spec.first_points: point continuation
        X0, rows, first = first_stage(problem, X0, opts)
    found, counts = deflated_search(problem.lm_system, X0, opts, scale=problem.scale, accept=problem.accept,
                                    images=problem.images, keep_stationary=keep)
    if first is not None:
        counts.update(first)
    sols = [{"x": [float(v) for v in f.x], "residual": float(f.residual),
             "starts": [lo + int(rows[s]) for s in f.starts], "via": f.via} for f in found]
    return {"type": "chunk", "chunk": k, "starts": hi - lo, "counts": counts, "solutions": sols}


def first_stage(problem, X0: np.ndarray, opts: LMOptions) -> tuple[np.ndarray, np.ndarray, dict]:
    """The point continuation (``spec.first_points``): LM (undeflated, every start independent) on the
    problem restricted to a few of the points; the starts that reach an accepted root there go on, their
    other points' angles solved for the design they reached (``problem.extend``), to the search on all the
    points. Returns those starts, their rows in ``X0`` and the counts of the first stage. Measured on
    planted-dijksman.synthesis: see its header."""
    sub, idx = problem.first_stage()
    out = lm_batch(sub.lm_system, problem.restrict(X0, idx),
                   LMOptions(iterations=opts.iterations, deflate=False, accelerate=True, down=3.0),
                   scale=sub.scale)
    rows = np.array([i for i in range(X0.shape[0]) if out.status[i] == ROOT and sub.accept(out.x[i])], dtype=int)
    X = problem.extend(out.x[rows], idx) if rows.size else np.zeros((0, problem.nvars))
    return X, rows, {"first_stage_roots": int(rows.size), "first_stage_dropped": int(X0.shape[0] - rows.size)}


def run_triage(spec_dict: dict, x: list[float]) -> dict:
    """The verdict on one design (a task)."""
    return triage(_problem(spec_dict), np.array(x))


def dedup(problem, xs, by: str = "design", same: float = SAME_DESIGN) -> list[np.ndarray]:
    """The first of each group of equal designs (``by="design"``: the same linkage, whatever its labels;
    ``by="cognate"``: the same Roberts-cognate triple), in input order. Idempotent."""
    key = problem.design_key if by == "design" else problem.cognate_key
    kept, keys = [], []
    for x in xs:
        k = key(np.asarray(x))
        s = problem.scale[:k.size]
        if any(np.max(np.abs(k - q) / s) <= same * (1 + np.max(np.abs(k) / s)) for q in keys):
            continue
        kept.append(np.asarray(x))
        keys.append(k)
    return kept


# the parent's bookkeeping -------------------------------------------------------------------------------
@dataclass
class Design:
    id: str
    x: np.ndarray
    key: np.ndarray
    cognate_key: np.ndarray
    chunk: int
    residual: float
    origin: str | None
    record: dict | None = None     # the design record once triaged


@dataclass
class Progress:
    total: int
    began: float = field(default_factory=time.perf_counter)
    done: int = 0
    skipped: int = 0

    def line(self, designs: int, certified: int) -> str:
        elapsed = time.perf_counter() - self.began
        rate = self.done / elapsed if elapsed > 0 else 0.0
        left = self.total - self.done - self.skipped
        eta = left / rate if rate > 0 else float("inf")
        return (f"starts {self.done + self.skipped}/{self.total} ({rate:.0f}/s), candidates {designs}, "
                f"certified {certified}, ETA {eta:.0f} s" if np.isfinite(eta) else
                f"starts {self.done + self.skipped}/{self.total}, candidates {designs}, certified {certified}")


class Campaign:
    """One search of one spec into one results file (``run`` streams, resumes and summarises)."""

    def __init__(self, spec: SynthesisSpec, out: str | Path, starts: int | None = None,
                 certificates: str | Path | None = None, linkages: str | Path | None = None,
                 report: Callable[[str], None] | None = None):
        self.spec = spec
        self.starts = starts if starts is not None else spec.starts
        self.out = Path(out)
        self.certdir = Path(certificates) if certificates is not None else self.out.with_name(self.out.stem + ".certificates")
        self.linkdir = Path(linkages) if linkages is not None else None
        self.report = report
        self.spec_dict = spec.to_dict()
        self.problem = make_problem(spec)
        from .linkagefile import collinear_line
        self.collinear = collinear_line(spec.points) is not None
        self.nchunks = -(-self.starts // spec.chunk)
        self.chunks: dict[int, dict] = {}
        self.designs: list[Design] = []
        self.triaged: dict[str, dict] = {}

    # results file ------------------------------------------------------------------------------------
    def header(self) -> dict:
        return {"type": "header", "format": RESULTS_FORMAT, "spec": self.spec_dict, "starts": self.starts,
                "chunks": self.nchunks}

    def _load(self) -> None:
        """Read an existing results file of the same search (resume); bad input if it is another one."""
        data = self.out.read_bytes()
        if not data.endswith(b"\n"):   # a last line cut short by a killed run: dropped, so appends stay lines
            data = data[:data.rfind(b"\n") + 1]
            with self.out.open("r+b") as fh:
                fh.truncate(len(data))
        lines = data.decode("utf-8").splitlines()
        records = []
        for i, line in enumerate(lines):
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                if i == len(lines) - 1:
                    break   # a line cut short by a killed run
                raise InputError(f"line {i + 1} is not JSON", field="--out", file=str(self.out)) from None
        if not records or records[0].get("type") != "header":
            raise InputError("not a kinecert search results file (no header line)", field="--out", file=str(self.out))
        head = records[0]
        mine = self.header()
        for key in ("format", "starts", "chunks"):
            if head.get(key) != mine[key]:
                raise InputError(f"the file is another search ({key} {head.get(key)!r}, this run {mine[key]!r})",
                                 field="--out", file=str(self.out))
        theirs = {k: v for k, v in head.get("spec", {}).items() if k != "path"}
        theirs.setdefault("iterations", ITERATIONS)   # a results file from before the field: the default
        theirs.setdefault("first_points", FIRST_POINTS)
        if theirs != {k: v for k, v in mine["spec"].items() if k != "path"}:
            raise InputError("the file is the search of another synthesis file (spec differs)", field="--out",
                             file=str(self.out))
        for rec in records[1:]:
            if rec.get("type") == "chunk":
                self.chunks[rec["chunk"]] = rec
            elif rec.get("type") == "design":
                self.triaged[rec["id"]] = rec

    def _append(self, record: dict) -> None:
        with self.out.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps(record, sort_keys=True) + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    # dedup ---------------------------------------------------------------------------------------------
    def _same(self, a: np.ndarray, b: np.ndarray) -> bool:
        s = self.problem.scale[:a.size]
        return bool(np.max(np.abs(a - b) / s) <= SAME_DESIGN * (1 + np.max(np.abs(a) / s)))

    def _add_solutions(self, rec: dict) -> list[Design]:
        """New distinct designs of a chunk record (in the record's order); ids name chunk and position."""
        new = []
        ids_in_chunk: dict[int, str] = {}
        for i, sol in enumerate(rec["solutions"]):
            x = np.array(sol["x"])
            key = self.problem.design_key(x)
            match = next((d for d in self.designs if self._same(d.key, key)), None)
            if match is not None:
                ids_in_chunk[i] = match.id
                continue
            did = f"c{rec['chunk']}-{i}"
            ids_in_chunk[i] = did
            origin = None if sol["via"] is None else ids_in_chunk.get(sol["via"])
            d = Design(did, x, key, self.problem.cognate_key(x), rec["chunk"], sol["residual"], origin)
            self.designs.append(d)
            new.append(d)
        return new

    def _rebuild(self) -> None:
        """The designs from the chunk records in chunk order: independent of arrival order."""
        self.designs = []
        for k in sorted(self.chunks):
            self._add_solutions(self.chunks[k])

    # triage records --------------------------------------------------------------------------------------
    def _design_record(self, d: Design, result: dict) -> dict:
        rec = {"type": "design", "id": d.id, "chunk": d.chunk, "x": [float(v) for v in d.x],
               "key": [float(v) for v in d.key], "residual": d.residual, "cognate_of": d.origin,
               "verdict": result["verdict"], "reason": result.get("reason"),
               "design": self.problem.describe(d.x)}
        for k in ("fixed", "width", "box_radius_log2", "equation", "note", "family"):
            if k in result:
                rec[k] = result[k]
        cert = result.get("certificate")
        if cert is not None:
            self.certdir.mkdir(parents=True, exist_ok=True)
            path = self.certdir / f"{d.id}.{cert['kind']}.json"
            write_certificate(cert, path)
            rec["certificate"] = str(path)
        if self._handed_over(result):
            rec.update(self._straight_line(d, result))
        return rec

    def _handed_over(self, result: dict) -> bool:
        """Whether a design goes to the straight-line decider: a candidate next to a positive-dimensional
        family (its verdict is the checker's on the exact member written) always; a CERTIFIED_DESIGN when
        the precision points are collinear (a straight-line synthesis) or with ``--linkages``."""
        if result.get("family"):
            return True
        return result["verdict"] == CERTIFIED_DESIGN and (self.linkdir is not None or self.collinear)

    def _straight_line(self, d: Design, result: dict) -> dict:
        """The ``linkage`` and ``straight_line`` fields: the design file written and the decider's verdict
        on it (with its certificate), about the design IN THE FILE — never the float candidate."""
        from .linkagefile import decide_linkage_file, write_linkage

        point = result.get("point") or []
        x = np.array(point) if len(point) == d.x.size else d.x
        linkdir = self.linkdir if self.linkdir is not None else self.out.with_name(self.out.stem + ".linkages")
        try:
            path, about = write_linkage(self.problem, x, linkdir / f"{d.id}.toml", name=f"{self.spec.name} {d.id}")
        except ValueError as exc:        # a bar of length 0: no linkage to write (recorded, not a verdict)
            return {"linkage": None, "straight_line": {"verdict": UNDECIDED, "reason": str(exc), "certificate": None}}
        decided = decide_linkage_file(path, certificate=self.certdir / f"{d.id}.straight-line.json")
        proved = None
        if decided["certificate"] is not None and decided["verdict"] == "PROVED":
            from kinecert.verify.linkages.passes import points_passed

            proved = points_passed(json.loads(Path(decided["certificate"]).read_text()), self.spec.points,
                                   about.get("witnesses", ()))
        sl = {"verdict": decided["verdict"], "reason": decided["reason"], "certificate": decided["certificate"],
              "decided": f"the design written to {path} ({about['numbers']}) with its claim as written; the "
                         "float candidate is not evidence",
              "exact": about["exact"], "driver_range": about["driver_range"], "range_chosen": about["why"],
              "points": self.spec.npoints, "points_passed_float": about["points_passed"],
              "points_passed_proved": proved}
        return {"linkage": str(path), "straight_line": sl}

    # the run -------------------------------------------------------------------------------------------
    def run(self, workers: int = 1, scheduler: str | None = None, client=None) -> dict:
        if self.out.exists() and self.out.stat().st_size > 0:
            self._load()
            self._rebuild()
        else:
            self.out.parent.mkdir(parents=True, exist_ok=True)
            self._append(self.header())
        progress = Progress(self.starts)
        progress.skipped = sum(r["starts"] for r in self.chunks.values())
        todo = [k for k in range(self.nchunks) if k not in self.chunks]
        untriaged = [d for d in self.designs if d.id not in self.triaged]
        executor = _executor(workers, scheduler, client)
        try:
            self._loop(executor, todo, untriaged, progress)
        finally:
            executor.close()
        self._rebuild()   # canonical order (independent of arrival)
        return self.summary(progress)

    def _loop(self, ex, todo, untriaged, progress) -> None:
        last = 0.0
        for k in todo:
            ex.submit(("chunk", k), run_chunk, self.spec_dict, self.starts, k)
        for d in untriaged:
            ex.submit(("design", d.id), run_triage, self.spec_dict, [float(v) for v in d.x])
        waiting = {d.id: d for d in untriaged}
        while ex.pending():
            tag, result = ex.next_result()
            if tag[0] == "chunk":
                self.chunks[tag[1]] = result
                self._append(result)
                progress.done += result["starts"]
                for d in self._add_solutions(result):
                    if d.id not in self.triaged:
                        waiting[d.id] = d
                        ex.submit(("design", d.id), run_triage, self.spec_dict, [float(v) for v in d.x])
            else:
                d = waiting.pop(tag[1])
                rec = self._design_record(d, result)
                self.triaged[d.id] = rec
                self._append(rec)
            now = time.perf_counter()
            if self.report is not None and (now - last > 1.0 or not ex.pending()):
                last = now
                certified = sum(1 for r in self.triaged.values() if r["verdict"] == CERTIFIED_DESIGN)
                self.report(progress.line(len(self.designs), certified))

    def summary(self, progress: Progress | None = None) -> dict:
        """Counts by verdict over the canonical design list (by design and by Roberts-cognate class)."""
        verdicts = {v: 0 for v in VERDICTS}
        straight = {"PROVED": 0, "REFUTED": 0, "UNDECIDED": 0}
        classes: list[np.ndarray] = []
        certified_classes: list[np.ndarray] = []
        for d in self.designs:
            rec = self.triaged.get(self._triaged_id(d))
            v = rec["verdict"] if rec else UNDECIDED
            verdicts[v] += 1
            if rec and rec.get("straight_line"):
                straight[rec["straight_line"]["verdict"]] += 1
            if not any(self._same(c, d.cognate_key) for c in classes):
                classes.append(d.cognate_key)
            if v == CERTIFIED_DESIGN and not any(self._same(c, d.cognate_key) for c in certified_classes):
                certified_classes.append(d.cognate_key)
        counts: dict = {}
        for rec in self.chunks.values():
            for k, n in rec["counts"].items():
                counts[k] = counts.get(k, 0) + n
        out = {"type": "summary", "starts": sum(r["starts"] for r in self.chunks.values()),
               "designs": len(self.designs), "cognate_classes": len(classes),
               "certified_cognate_classes": len(certified_classes), "verdicts": verdicts,
               "straight_line": straight, "lm": counts}
        if progress is not None:
            out["seconds"] = round(time.perf_counter() - progress.began, 3)
        return out

    def _triaged_id(self, d: Design) -> str:
        if d.id in self.triaged:
            return d.id
        for rid, rec in self.triaged.items():   # triaged under another representative (arrival order)
            if self._same(np.array(rec["key"]), d.key):
                return rid
        return d.id

    def designs_with_verdicts(self) -> list[tuple[tuple[float, ...], str]]:
        """(design key rounded to 6 digits, verdict) of every design, sorted: what a run established."""
        out = []
        for d in self.designs:
            rec = self.triaged.get(self._triaged_id(d))
            out.append((tuple(round(float(v), 6) for v in d.key), rec["verdict"] if rec else UNDECIDED))
        return sorted(out)


# executors: local processes, or a Dask cluster ----------------------------------------------------------
class _Local:
    """Tasks on ``workers`` local processes (``concurrent.futures``), or in this process for 1 worker."""

    def __init__(self, workers: int):
        self.pool = None
        if workers > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"))
        self.queue: list = []
        self.futures: dict = {}

    def submit(self, tag, fn, *args):
        if self.pool is None:
            self.queue.append((tag, fn, args))
        else:
            self.futures[self.pool.submit(fn, *args)] = tag

    def pending(self) -> bool:
        return bool(self.queue or self.futures)

    def next_result(self):
        if self.pool is None:
            tag, fn, args = self.queue.pop(0)
            return tag, fn(*args)
        from concurrent.futures import FIRST_COMPLETED, wait

        done, _ = wait(list(self.futures), return_when=FIRST_COMPLETED)
        fut = min(done, key=lambda f: str(self.futures[f]))
        return self.futures.pop(fut), fut.result()

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)


class _Dask:
    """Tasks on a Dask distributed cluster: a lost worker's tasks are re-run elsewhere (``retries``)."""

    def __init__(self, scheduler: str | None, client=None):
        from distributed import Client, as_completed

        self.own = client is None
        self.client = client if client is not None else Client(scheduler, set_as_default=False)
        self._as_completed = as_completed
        self.ac = None     # created with the first future, on this client's loop (not a default client)
        self.tags: dict = {}

    def submit(self, tag, fn, *args):
        fut = self.client.submit(fn, *args, pure=False, retries=3,
                                 key=f"kinecert-{tag[0]}-{tag[1]}-{os.getpid()}-{time.time_ns()}")
        self.tags[fut.key] = tag
        if self.ac is None:
            self.ac = self._as_completed([fut], loop=self.client.loop, with_results=False)
        else:
            self.ac.add(fut)

    def pending(self) -> bool:
        return bool(self.tags)

    def next_result(self):
        fut = next(self.ac)
        tag = self.tags.pop(fut.key)
        return tag, fut.result()

    def close(self):
        if self.own:
            self.client.close()


def _executor(workers: int, scheduler: str | None, client):
    if scheduler is not None or client is not None:
        return _Dask(scheduler, client)
    return _Local(workers)


def verdict_table(summary: dict) -> str:
    """The final table by verdict (plain text)."""
    v = summary["verdicts"]
    rows = [("CERTIFIED_DESIGN", v[CERTIFIED_DESIGN], "an exact design passes through the points (Krawczyk)"),
            ("REFUTED_NEAR_MISS", v[REFUTED_NEAR_MISS], "no exact design in the candidate's box (exclusion)"),
            ("UNDECIDED", v[UNDECIDED], "see each design's reason")]
    lines = [f"{name:<18} {count:>6}  {what}" for name, count, what in rows]
    sl = summary.get("straight_line") or {}
    if any(sl.values()):
        lines.append("straight-line decider on the design files written (the exact designs in them): "
                     + ", ".join(f"{n} {v}" for v, n in sl.items() if n))
    lines.append(f"{summary['designs']} distinct designs in {summary['cognate_classes']} Roberts-cognate classes "
                 f"({summary['certified_cognate_classes']} certified) from {summary['starts']} starts")
    return "\n".join(lines)
