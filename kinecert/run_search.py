"""``kinecert search``: untrusted float candidates (e.g. FK poses); `kinecert check` proves claims."""

from __future__ import annotations

import math

from kinecert.search.multistart import multistart
from kinecert.verify.designfile import load_design
from kinecert.verify.errors import InputError
from kinecert.verify.robot import forward_kinematics

from .cli import EXIT_BAD, EXIT_OK, emit_json


def run_search(args) -> int:
    try:
        design = load_design(args.path)
    except InputError as exc:
        print(f"kinecert: {exc}")
        return EXIT_BAD
    if design.format != "kinecert.robot/1":
        print(f"kinecert: {args.path}: search fk needs a kinecert.robot/1 file, got {design.format}")
        return EXIT_BAD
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
        print(f"{len(candidates)} candidates from {args.starts} starts; run `kinecert check` for a proof")
    return EXIT_OK
