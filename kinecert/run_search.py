"""``kinecert search``: untrusted float candidates (FK poses), or a synthesis campaign with certified triage."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from .output import EXIT_OK, BadInput, UsageError, emit_json, robot_design


def run_search(args) -> int:
    import os

    # the search solves many small systems at once: BLAS threads only contend (numpy is not loaded yet
    # here, so this takes effect; worker processes inherit it)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    target = list(args.target)
    if target[0] == "fk":
        if len(target) != 2:
            raise UsageError("usage: kinecert search fk FILE")
        return _run_fk(args, target[1])
    if len(target) != 1:
        raise UsageError("usage: kinecert search FILE (a kinecert.synthesis/1 file) or kinecert search fk FILE")
    return _run_synthesis(args, target[0])


def _run_fk(args, path: str) -> int:
    from kinecert.search.multistart import multistart
    from kinecert.verify.robots.model import forward_kinematics

    design = robot_design(path, "search fk")
    fk = forward_kinematics(design.model)
    starts = 2000 if args.starts is None else args.starts
    seed = 0 if args.seed is None else args.seed
    candidates = multistart(fk.system, fk.domain, starts=starts, seed=seed)
    for cand in candidates:
        x, y, c, s = cand.point[:4]
        pose = {"x": x, "y": y, "theta": math.atan2(s, c), "residual": cand.residual, "hits": cand.hits}
        if args.json:
            emit_json({"file": path, "candidate": pose, "verified": False})
        else:
            print(f"candidate (unverified): x={x:.12g} y={y:.12g} theta={pose['theta']:.12g} "
                  f"residual={cand.residual:.2e} hits={cand.hits}")
    if not args.json:
        from .report import plural

        print(f"{plural(len(candidates), 'candidate')} from {plural(starts, 'start')}; "
              "run `kinecert check` for a proof")
    return EXIT_OK


def _run_synthesis(args, path: str) -> int:
    import dataclasses

    from kinecert.search.campaign import Campaign, verdict_table
    from kinecert.search.spec import load_spec
    from kinecert.verify.errors import InputError

    try:
        spec = load_spec(path)
    except InputError as exc:
        raise BadInput(str(exc)) from None
    if args.seed is not None:
        if args.seed < 0:
            raise UsageError(f"--seed: expected an integer >= 0, got {args.seed}")
        spec = dataclasses.replace(spec, seed=args.seed)
    if args.scheduler is not None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise UsageError("--scheduler needs Dask: pip install kinecert[scale]") from None
    out = Path(args.out) if args.out else Path.cwd() / f"{Path(path).stem}.results.jsonl"
    report = None if args.quiet else (lambda line: print(f"kinecert search: {line}", file=sys.stderr, flush=True))
    try:
        campaign = Campaign(spec, out, starts=args.starts, linkages=args.linkages, report=report)
        summary = campaign.run(workers=args.workers, scheduler=args.scheduler)
    except InputError as exc:
        raise BadInput(str(exc)) from None
    if args.json:
        for d in campaign.designs:
            rec = campaign.triaged.get(campaign._triaged_id(d))
            if rec is not None:
                emit_json({"file": path, **rec})
        emit_json({"file": path, "results": str(out), **summary})
    else:
        print(verdict_table(summary))
        folders = sorted({str(Path(r["linkage"]).parent) for r in campaign.triaged.values() if r.get("linkage")})
        print(f"results: {out}; certificates: {campaign.certdir}"
              + (f"; design files: {', '.join(folders)}" if folders else ""))
    return EXIT_OK
