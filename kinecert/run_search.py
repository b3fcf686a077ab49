"""``kinecert search``: untrusted float candidates (e.g. FK poses); `kinecert check` proves claims."""

from __future__ import annotations

import math

from kinecert.search.multistart import multistart
from kinecert.verify.robots.model import forward_kinematics

from .output import EXIT_OK, emit_json, robot_design


def run_search(args) -> int:
    design = robot_design(args.path, "search fk")
    fk = forward_kinematics(design.model)
    candidates = multistart(fk.system, fk.domain, starts=args.starts, seed=args.seed)
    for cand in candidates:
        x, y, c, s = cand.point[:4]
        pose = {"x": x, "y": y, "theta": math.atan2(s, c), "residual": cand.residual, "hits": cand.hits}
        if args.json:
            emit_json({"file": args.path, "candidate": pose, "verified": False})
        else:
            print(f"candidate (unverified): x={x:.12g} y={y:.12g} theta={pose['theta']:.12g} "
                  f"residual={cand.residual:.2e} hits={cand.hits}")
    if not args.json:
        from .report import plural

        print(f"{plural(len(candidates), 'candidate')} from {plural(args.starts, 'start')}; "
              "run `kinecert check` for a proof")
    return EXIT_OK
