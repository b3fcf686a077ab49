"""Decides the claims of a planar parallel robot design: forward kinematics (count of all poses).

``forward-kinematics``: the robot is divided by a power of two L at its size (verify/robots/model.py, exact),
written in the lifted formulation (the leg vectors as unknowns: ``FK_FORMULATION``; the certificate's
design says so and the checker rebuilds that system), and
branch-and-prune over the workspace and the whole circle (verify/solve/branch_and_prune.py) finds every
pose, certifies each by Krawczyk and excludes the rest of the box; a θ range then selects the roots
whose (c, s) enclosure lies certainly on its arc (mod 2π). PROVED when the search is complete and the
count equals the claim; REFUTED when it is complete and differs (the same paving certificate proves
the true count); UNDECIDED when a budget ran out, a root straddles the workspace boundary, or a root
cannot be placed certainly on or off the arc of the θ range. Poses are reported in the design's units.
"""

from __future__ import annotations

from flint import fmpq

from kinecert.certificates.canonical import rational_text

from ..arith.precision import precision_ladder, workprec
from ..designfile import Claim, Design
from ..figures import ball_enclosure, decimal_down, enclosure
from ..solve.branch_and_prune import Budget, SolveResult, solve_all
from ..solve.proofs import paving_certificate, provenance
from ..verdicts import ClaimResult, Options, Verdict
from .model import Robot, arc_placement, certificate_design, forward_kinematics, normalising_scale

# the formulation of the FK system a claim is decided (and certified) in: "lifted" (verify/robots/model.py:
# the leg vectors as unknowns) paves the bundled examples in fewer boxes and less time than "expanded"
# (benchmarks/bench_fk_paving.py, one loaded run: 3rpr-fk 31.8 against 58.6 ms, six poses 102 against 142 ms);
# "expanded" stays available to forward_kinematics and certificate_design, and the checker reads both
FK_FORMULATION = "lifted"


def decide_robot_claim(design: Design, claim: Claim, options: Options) -> ClaimResult:
    robot: Robot = design.model
    opts = options.for_claim(claim)
    if claim.kind == "forward-kinematics":
        return _forward_kinematics(design, robot, claim, opts)
    if claim.kind in ("clearance-merge", "critical-clearance"):
        from .clearance_check import decide_clearance_claim   # imported on use: check.py is its base
        return decide_clearance_claim(design, claim, opts)
    return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect,
                       reason=f"kinecert has no checker for '{claim.kind}' claims yet (no verdict attempted)")


def _forward_kinematics(design: Design, robot: Robot, claim: Claim, opts: Options) -> ClaimResult:
    claimed = claim.fields["count"]
    scale = normalising_scale(robot)
    fk = forward_kinematics(robot, scale, formulation=FK_FORMULATION)
    result: SolveResult | None = None
    for prec in precision_ladder(opts.prec, opts.max_prec):
        budget = Budget(max_boxes=opts.max_boxes, seconds=opts.seconds)
        result = solve_all(fk.system, fk.domain, prec=prec, budget=budget)
        if result.complete or (result.reason or "").endswith("exhausted"):
            break
    poses, outside_theta, unplaced = _poses(fk, result)
    figures = {"fk_solutions": poses, "boxes": result.boxes,
               "certified_roots": len(result.distinct_roots), "seconds": f"{result.seconds:.3f}",
               "excluded_fraction": decimal_down(result.excluded_volume / fk.domain.volume(), 6),
               "scale": rational_text(scale)}
    if fk.theta is not None:
        figures["outside_theta"] = outside_theta
    if not result.complete:
        figures["undecided_boxes"] = len(result.undecided)
        return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect,
                           reason=f"search incomplete: {result.reason}", figures=figures)
    if unplaced:
        a, b = fk.theta
        return ClaimResult(claim.index, claim.kind, Verdict.UNDECIDED, claim.expect,
                           reason=f"{unplaced} certified poses cannot be placed certainly inside or outside "
                                  f"the θ range [{a}, {b}] (mod 2π)", figures=figures)
    count = len(poses)
    figures["count"] = count
    verdict = Verdict.PROVED if count == claimed else Verdict.REFUTED
    assumptions = ["the certificate's design block is the robot of the design file (transcribed by kinecert "
                   "from the TOML; the checker rebuilds the system from the design block, not from the file)"]
    prov = provenance({design.path: design.sha256}, assumptions)
    prov["source"] = {"file": design.path, "claim": claim.index}
    doc = paving_certificate(fk.system, result, {"kind": claim.kind, "count": claimed}, verdict.value, prov)
    doc["design"] = certificate_design(robot, scale, FK_FORMULATION)
    return ClaimResult(claim.index, claim.kind, verdict, claim.expect, figures=figures, certificate=doc)


def _poses(fk, result: SolveResult):
    """Enclosures of (x, y, θ) in the design's units for the distinct roots on the arc of the θ range,
    and the numbers of roots certainly off it and of roots that cannot be placed."""
    poses = []
    outside = 0
    unplaced = 0
    scale = fmpq(fk.scale.numerator, fk.scale.denominator)
    with workprec(max(result.prec, 64)):
        for root in result.distinct_roots:
            balls = root.enclosure.to_arbs()
            where, theta = arc_placement(fk.theta, balls[2], balls[3])
            if where < 0:
                outside += 1
                continue
            if where == 0:
                unplaced += 1
                continue
            lo, hi = root.enclosure.lo, root.enclosure.hi
            poses.append({"x": enclosure(lo[0] * scale, hi[0] * scale),
                          "y": enclosure(lo[1] * scale, hi[1] * scale),
                          "theta": ball_enclosure(theta)})
    return poses, outside, unplaced
