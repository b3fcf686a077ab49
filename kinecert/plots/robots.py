"""``kinecert plot`` for a robot design: the platform at every certified forward-kinematics pose."""

from __future__ import annotations

from pathlib import Path

from kinecert.verify.robots.model import forward_kinematics, normalising_scale
from kinecert.verify.solve.branch_and_prune import solve_all

from ..output import EXIT_OK
from ..report import printable


def plot_robot_design(design, out: Path) -> int:
    """Solve the design's forward kinematics (certified, on the normalised scale) and draw each pose."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robot = design.model
    fk = forward_kinematics(robot, normalising_scale(robot))
    result = solve_all(fk.system, fk.domain)
    scale = float(fk.scale)
    fig, ax = plt.subplots(figsize=(6, 6))
    bases = [(float(leg.base[0]), float(leg.base[1])) for leg in robot.legs]
    ax.scatter(*zip(*bases), marker="^", color="black", zorder=3, label="base points")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, root in enumerate(result.distinct_roots):
        x, y, c, s = (float(v) for v in root.enclosure.midpoint()[:4])
        x, y = x * scale, y * scale
        pts = [(x + c * float(px) - s * float(py), y + s * float(px) + c * float(py)) for px, py in robot.platform]
        colour = colours[k % len(colours)]
        ax.fill(*zip(*pts), alpha=0.3, color=colour, label=f"certified pose {k + 1}")
        for (bx, by), (qx, qy) in zip(bases, pts):
            ax.plot([bx, qx], [by, qy], color=colour)
    ax.set_aspect("equal")
    status = "complete" if result.complete else f"incomplete: {result.reason}"
    from ..report import plural

    ax.set_title(f"{design.name}\n{plural(len(result.distinct_roots), 'certified pose')} ({status})", fontsize=9)
    ax.legend(fontsize=7)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"wrote {printable(out)}")
    return EXIT_OK
