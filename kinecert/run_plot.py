"""``kinecert plot``: a PNG of a design with its certified solutions (robots: every certified FK pose;
linkages: kinecert/plot_linkage.py)."""

from __future__ import annotations

from pathlib import Path

from kinecert.verify.branch_and_prune import solve_all
from kinecert.verify.robot import forward_kinematics

from .cli import EXIT_OK, BadInput
from .report import printable

PLOT_FORMATS = ("kinecert.linkage/1", "kinecert.robot/1")


def _plot_design(path: str):
    """Load a design that ``plot`` draws (linkage or robot); BadInput otherwise (exit 2)."""
    from kinecert.verify.designfile import load_design
    from kinecert.verify.errors import InputError

    try:
        design = load_design(path)
    except InputError as exc:
        raise BadInput(str(exc)) from None
    if design.format not in PLOT_FORMATS:
        raise BadInput(f"{path}: format: plot needs a {' or '.join(PLOT_FORMATS)} file, got {design.format}")
    return design


def run_plot(args) -> int:
    design = _plot_design(args.path)
    if design.format == "kinecert.linkage/1":
        from .plot_linkage import plot_linkage_design

        return plot_linkage_design(design, Path(args.output or Path(args.path).with_suffix(".png").name))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.output or Path(args.path).with_suffix(".png").name)
    robot = design.model
    fk = forward_kinematics(robot)
    result = solve_all(fk.system, fk.domain)
    fig, ax = plt.subplots(figsize=(6, 6))
    bases = [(float(leg.base[0]), float(leg.base[1])) for leg in robot.legs]
    ax.scatter(*zip(*bases), marker="^", color="black", zorder=3, label="base points")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, root in enumerate(result.distinct_roots):
        x, y, c, s = (float(v) for v in root.enclosure.midpoint()[:4])
        pts = [(x + c * float(px) - s * float(py), y + s * float(px) + c * float(py)) for px, py in robot.platform]
        colour = colours[k % len(colours)]
        ax.fill(*zip(*pts), alpha=0.3, color=colour, label=f"certified pose {k + 1}")
        for (bx, by), (qx, qy) in zip(bases, pts):
            ax.plot([bx, qx], [by, qy], color=colour)
    ax.set_aspect("equal")
    status = "complete" if result.complete else f"incomplete: {result.reason}"
    ax.set_title(f"{design.name}\n{len(result.distinct_roots)} certified poses ({status})", fontsize=9)
    ax.legend(fontsize=7)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"wrote {printable(out)}")
    return EXIT_OK
