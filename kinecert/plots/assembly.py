"""``kinecert assemble --plot``: one small panel per certified assembly of a linkage.

Each panel draws the linkage at the first driver value in that assembly: bars as lines between the
midpoints of the certified position enclosures (the enclosures are far narrower than a pixel), fixed
joints as triangles, free joints as dots, attached points as small squares, every point labelled;
the chosen assembly's panel is framed and titled as such. matplotlib is imported only here, lazily.
Nothing drawn is a verdict: the enumeration and its certification are verify/linkages/assembly.py's.
"""

from __future__ import annotations

import math
from pathlib import Path

PANEL = 2.6      # inches per panel
MAX_COLUMNS = 4
CHOSEN = "#c0392b"
BAR = "#34495e"


def _segments(linkage):
    """The segments drawn: every bar, and each attached point joined to the ends of its bar."""
    segments = [(bar.a, bar.b) for bar in linkage.bars]
    for e in linkage.attached.values():
        segments += [(e.name, e.on[0]), (e.name, e.on[1])]
    return segments


def plot_assemblies(linkage, enumeration, chosen: int | None, out: Path) -> Path:
    """Write a PNG with one panel per assembly (in the enumeration's order, titled with its index)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    confs = enumeration.configurations
    n = len(confs)
    cols = min(MAX_COLUMNS, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(PANEL * cols, PANEL * rows + 0.4), squeeze=False)
    points = [p for conf in confs for p in (conf.position_floats(name) for name in linkage.points)]
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    span = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
    pad = 0.12 * span
    lims = ((min(xs) - pad, max(xs) + pad), (min(ys) - pad, max(ys) + pad))
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.axis("off")
            continue
        conf = confs[k]
        pos = {name: conf.position_floats(name) for name in linkage.points}
        for a, b in _segments(linkage):
            ax.plot([pos[a][0], pos[b][0]], [pos[a][1], pos[b][1]], color=BAR, linewidth=1.4, zorder=1)
        labels: dict[tuple[float, float], list[str]] = {}   # coincident points share one label ("C, P")
        for name in linkage.points:
            x, y = pos[name]
            joint = linkage.joints.get(name)
            if joint is not None and joint.is_fixed:
                ax.plot(x, y, marker="^", color="black", markersize=7, zorder=3)
            elif joint is not None:
                ax.plot(x, y, marker="o", color="white", markeredgecolor=BAR, markersize=5, zorder=3)
            else:
                ax.plot(x, y, marker="s", color=BAR, markersize=3, zorder=3)
            at = next((p for p in labels if math.dist(p, (x, y)) <= 1e-9 * span), (x, y))
            labels.setdefault(at, []).append(name)
        for (x, y), names in labels.items():
            ax.annotate(", ".join(names), (x, y), xytext=(3, 3), textcoords="offset points", fontsize=7, zorder=4)
        ax.set_xlim(*lims[0])
        ax.set_ylim(*lims[1])
        ax.set_aspect("equal", adjustable="box")
        ax.tick_params(labelsize=6)
        is_chosen = chosen == k
        ax.set_title(f"assembly {k}" + (" (chosen)" if is_chosen else ""), fontsize=8,
                     color=CHOSEN if is_chosen else "black")
        if is_chosen:
            for spine in ax.spines.values():
                spine.set_edgecolor(CHOSEN)
                spine.set_linewidth(2)
    fig.suptitle(f"{linkage.name}: {n} certified assembl{'y' if n == 1 else 'ies'} at {enumeration.theta_text}",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
