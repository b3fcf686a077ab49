"""``kinecert plot`` for planar linkages (``kinecert.linkage/1``): poses, coupler curves, certified enclosures.

What the picture shows, and what of it is certified:

- the linkage at a few driver values (float Newton positions, a hint), the assembled pose darker;
- the coupler curve of every claim's tracer: dense float samples along the branch, followed by
  Newton continuation from the assembly (a hint). Inside the certified range each sample is checked,
  exactly, to lie in the box of the certified piece at its τ (else it is re-seeded from that piece,
  and drawn as uncertified if it still misses); samples beyond the certified range are drawn in
  another colour;
- each claim's line, or, when the claim omits it, a float least-squares line through the samples
  (dashed; the claim's own inferred line is decided by ``kinecert check``, not here);
- the certified enclosures: rectangles along the certified branch (verify.linkage.branch →
  verify.parametric pieces; a piece is split into a few cells when there are few pieces), each of
  which CONTAINS the tracer for every τ of its cell (see :func:`piece_enclosures` and
  :func:`centred_krawczyk` for the argument), rounded outward to floats;
- a second axis: the signed distance to the line against the driver value (float samples) with an
  enclosure of the distance per cell.

Nothing drawn here is a verdict: the title reports how much of the driver range the certified branch
covers (rounded down), and why it stopped. Verdicts and certificates come from ``kinecert check``.
"""

from __future__ import annotations

import bisect
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from flint import arb, arb_mat, fmpq

from kinecert.verify.arith.arbfun import (
    arb_endpoints,
    arb_from_interval,
    float_down,
    float_to_fmpq,
    float_up,
)
from kinecert.verify.arith.box import Box
from kinecert.verify.arith.polynomial import ArbProgram, PolySystem, TermList
from kinecert.verify.arith.precision import workprec
from kinecert.verify.linkages.model import (
    TAU,
    Assembly,
    Linkage,
    StraightLine,
    assemble,
    branch,
    point_arb,
    tracer_position,
)
from kinecert.verify.solve.hints import FloatProgram, fit_line, newton_float
from kinecert.verify.solve.krawczyk import preconditioner_matrix
from kinecert.verify.solve.parametric import BranchPiece, BranchResult

FORMAT = "kinecert.linkage/1"
SAMPLES = 400            # float samples of the driver range
POSES = 5                # poses drawn (the first is the assembled one)
CONTRACTIONS = 3         # Krawczyk contraction steps per cell (each keeps the enclosure sound)
CELLS = 200              # pieces are split into cells until about this many enclosures are drawn
MAX_RECTANGLES = 400     # more pieces than this: consecutive enclosures are drawn as their hulls
BRANCH_SECONDS = 30.0    # time budget of the certified branch
JUMP = 0.1               # a Newton step farther than JUMP·size from its predictor is a branch jump


# results ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Enclosure:
    """For every τ in [t_lo, t_hi], the tracer lies in [x_lo, x_hi] × [y_lo, y_hi] (outward floats);
    ``theta`` is the matching driver interval in the driver's unit (a float conversion, for drawing)."""

    t_lo: fmpq
    t_hi: fmpq
    x: tuple[float, float]
    y: tuple[float, float]
    theta: tuple[float, float]


@dataclass
class ClaimPlot:
    """One claim: its line (exact or a float fit), sampled distances and distance enclosures per cell.

    ``line`` holds floats for drawing; ``exact`` says whether it is the claim's own (exact) line.
    ``distance`` = signed distance of the tracer to the line at each sample (nan where not sampled);
    ``distance_enclosures`` = (θ_lo, θ_hi, d_lo, d_hi) per cell (as ``LinkagePlotData.enclosures``),
    outward-rounded floats, certified to contain the signed distance to the drawn line for every τ
    of the cell (to the float line when it is a fit).
    """

    claim: StraightLine
    line: tuple[float, float, float]
    exact: bool
    distance: np.ndarray
    distance_enclosures: list[tuple[float, float, float, float]]


@dataclass
class LinkagePlotData:
    """Everything the picture shows (see the module docstring for what is certified)."""

    linkage: Linkage
    assembly: Assembly
    branch: BranchResult
    theta: np.ndarray                      # float driver values, in the driver's unit
    tau: np.ndarray                        # tan(θ/2) of each sample (after the shift into (-π, π))
    sampled: np.ndarray                    # bool: Newton converged on the branch at this sample
    certified: np.ndarray                  # bool: the sample lies in the box of a certified piece
    positions: dict[str, np.ndarray]       # point -> (samples, 2) float positions (nan if not sampled)
    enclosures: dict[str, list[Enclosure]]  # tracer -> one enclosure per cell of the certified branch
    claims: list[ClaimPlot]
    theta_reached: float                   # the certified branch covers [θ0, theta_reached] (rounded down)
    fraction: float                        # certified fraction of the driver range (rounded down)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return self.branch.complete


# the computation --------------------------------------------------------------------------------
def linkage_plot_data(linkage: Linkage, samples: int = SAMPLES, seconds: float = BRANCH_SECONDS) -> LinkagePlotData:
    """Assemble, certify the branch, sample it and enclose every claim's tracer over every piece.

    Raises InputError (verify/) for bad input found on the way (not assemblable, a driver range
    through θ = π, ...). ``seconds`` is the budget of the certified branch.
    """
    timings: dict[str, float] = {}
    began = time.monotonic()
    assembly = assemble(linkage)
    result = branch(linkage, assembly, seconds=seconds)
    timings["branch"] = time.monotonic() - began

    drv = linkage.driver
    scale = math.pi / 180 if drv.unit == "deg" else 1.0
    th0, th1 = float(drv.range[0]) * scale, float(drv.range[1]) * scale
    shift = 2 * math.pi * round((th0 + th1) / 2 / (2 * math.pi))   # as verify.linkage.tau_interval
    theta_reached = th1 if result.complete else _theta_of(float_down(result.reached), shift)
    theta_reached = min(max(theta_reached, th0), th1)
    fraction = 1.0 if result.complete else math.floor(1000 * (theta_reached - th0) / (th1 - th0)) / 1000

    t = time.monotonic()
    grid = np.linspace(th0, th1, samples)
    if not result.complete and th0 < theta_reached < th1:
        grid = np.unique(np.concatenate([grid, [theta_reached]]))
    # tan in floats may round the ends just outside the (outer, exactly rational) τ range: clamp them
    taus = np.clip(np.tan((grid - shift) / 2), float_up(result.t0), float_down(result.t1))
    positions, sampled, certified = _sample(linkage, assembly, result, taus)
    timings["samples"] = time.monotonic() - t

    t = time.monotonic()
    parts = cells(linkage.model.system, result)
    tracers = sorted({c.tracer for c in linkage.claims})
    enclosures = {name: piece_enclosures(linkage, result, name, parts, shift, 1 / scale) for name in tracers}
    claims = [_claim_plot(linkage, c, positions[c.tracer], sampled, grid / scale, result, parts, shift, scale)
              for c in linkage.claims]
    timings["enclosures"] = time.monotonic() - t
    return LinkagePlotData(linkage, assembly, result, grid / scale, taus, sampled, certified, positions,
                           enclosures, claims, theta_reached / scale, fraction, timings)


def _theta_of(tau: float, shift: float) -> float:
    return 2 * math.atan(tau) + shift


def _sample(linkage: Linkage, assembly: Assembly, result: BranchResult, taus: np.ndarray):
    """Float Newton continuation along the branch (a hint), checked against the certified boxes."""
    model = assembly.model
    system = model.system
    names = list(model.points)
    n = system.nvars
    prog = FloatProgram([TermList.of(p) for name in names for p in (model.points[name].x, model.points[name].y)],
                        n + 1)
    ks = np.array([model.points[name].k for name in names])
    size = linkage.size()
    his = [p.t_hi for p in result.pieces]

    def piece_for(tau: float) -> BranchPiece | None:
        q = float_to_fmpq(tau)
        i = bisect.bisect_left(his, q)
        if i < len(result.pieces) and result.pieces[i].t_lo <= q:
            return result.pieces[i]
        return None

    def in_box(x: np.ndarray, piece: BranchPiece) -> bool:
        return bool(np.all(np.isfinite(x))) and piece.box.contains_point([float_to_fmpq(float(v)) for v in x])

    count = len(taus)
    xs = np.full((count, n), np.nan)
    sampled = np.zeros(count, dtype=bool)
    certified = np.zeros(count, dtype=bool)
    prev: list[tuple[float, np.ndarray]] = [(assembly.tau0, np.array(assembly.x, dtype=np.float64))]
    for i, tau in enumerate(taus):
        tau = float(tau)
        (t1, x1) = prev[-1]
        guess = x1 if len(prev) < 2 else x1 + (x1 - prev[-2][1]) * ((tau - t1) / (t1 - prev[-2][0] or 1.0))
        x, ok = newton_float(system, guess, [tau])
        ok = ok and bool(np.all(np.isfinite(x))) and float(np.max(np.abs(x - guess))) <= JUMP * size
        piece = piece_for(tau)
        if piece is not None and not (ok and in_box(x, piece)):
            x, ok = newton_float(system, [float(v) for v in piece.point], [tau])
            ok = ok and bool(np.all(np.isfinite(x)))
        if not ok:
            if piece is None and i > 0 and taus[i - 1] < tau and not _covered(result, tau):
                break   # beyond the certified range, the continuation is lost (past a dead centre?)
            continue
        xs[i], sampled[i] = x, True
        certified[i] = piece is not None and in_box(x, piece)
        prev = prev[-1:] + [(tau, x)]
    positions = {}
    with np.errstate(all="ignore"):
        coords = np.full((count, 2 * len(names)), np.nan)
        for i in np.flatnonzero(sampled):
            coords[i] = prog(np.concatenate([xs[i], [taus[i]]]))
        den = (1 + taus[:, None] ** 2) ** np.repeat(ks, 2)[None, :]
        coords = coords / den
    for j, name in enumerate(names):
        positions[name] = coords[:, 2 * j:2 * j + 2]
    return positions, sampled, certified


def _covered(result: BranchResult, tau: float) -> bool:
    return bool(result.pieces) and float(result.pieces[0].t_lo) <= tau <= float(result.reached)


@dataclass(frozen=True)
class Cell:
    """For every τ in [t_lo, t_hi] (inside one piece's τ interval) the branch's root lies in ``box``."""

    t_lo: fmpq
    t_hi: fmpq
    box: Box


def cells(system: PolySystem, result: BranchResult, target: int = CELLS, steps: int = CONTRACTIONS) -> list[Cell]:
    """The pieces of the branch, each split into m equal τ intervals (m = ceil(target / pieces), at
    most 8) whose boxes are contracted by :func:`contract`: enclosures of the branch's root, finer
    than the piece boxes. Sound because each sub-interval lies in its piece's τ interval."""
    if not result.pieces:
        return []
    m = min(8, max(1, math.ceil(target / len(result.pieces))))
    out = []
    with workprec(result.prec):
        for piece in result.pieces:
            width = piece.t_hi - piece.t_lo
            for k in range(m):
                lo = piece.t_lo + width * k / m if k else piece.t_lo
                hi = piece.t_lo + width * (k + 1) / m if k + 1 < m else piece.t_hi
                out.append(Cell(lo, hi, contract(system, piece, (lo, hi), steps)))
    return out


def piece_enclosures(linkage: Linkage, result: BranchResult, tracer: str, parts: Sequence[Cell] | None = None,
                     shift: float = 0.0, unit_per_radian: float = 1.0) -> list[Enclosure]:
    """Certified enclosures of the tracer along the branch: one per cell (:func:`cells`, computed here
    when None), in order of τ.

    For every τ of a cell the branch's root x(τ) lies in the cell's box (parametric Krawczyk pieces of
    verify.parametric, contracted); the tracer is enclosed by verify.linkage.point_arb over the balls
    of that box and of the cell's τ interval, and rounded outward to floats. The θ interval is a float
    conversion (for drawing only).
    """
    P = tracer_position(linkage, tracer)
    if parts is None:
        parts = cells(linkage.model.system, result)
    out = []
    with workprec(result.prec):
        for cell in parts:
            tball = arb_from_interval(cell.t_lo, cell.t_hi)
            px, py = point_arb(P, cell.box.to_arbs() + [tball])
            theta = (_theta_of(float_down(cell.t_lo), shift) * unit_per_radian,
                     _theta_of(float_up(cell.t_hi), shift) * unit_per_radian)
            out.append(Enclosure(cell.t_lo, cell.t_hi, _outward(px), _outward(py), theta))
    return out


def contract(system: PolySystem, piece: BranchPiece, T: tuple[fmpq, fmpq] | None = None,
             steps: int = CONTRACTIONS) -> Box:
    """A sub-box of the piece's box that still contains the branch's root for every τ in T (a
    sub-interval of the piece's τ interval; default: all of it).

    X ← K(X, T) ∩ X with :func:`centred_krawczyk`: every root in X for τ ∈ T lies in K(X, T), and the
    piece's root x(τ) lies in X, so it stays in the intersection. At the caller's precision.
    """
    if T is None:
        T = (piece.t_lo, piece.t_hi)
    if not piece.t_lo <= T[0] <= T[1] <= piece.t_hi:
        raise ValueError("T must lie in the piece's τ interval")
    X = piece.box
    for _ in range(steps):
        y = piece.point if X.contains_point(piece.point) else X.dyadic_midpoint()
        image = centred_krawczyk(system, X, y, piece.preconditioner, T)
        if image is None:
            break
        smaller = image.intersection(X)
        if smaller is None:   # impossible for a certified piece (its root lies in both); keep X
            break
        X = smaller
    return X


def centred_krawczyk(system: PolySystem, X: Box, y: Sequence[fmpq], preconditioner, T: tuple[fmpq, fmpq]) -> Box | None:
    """K = y − Y F(y, t_m) − (Y F_τ(y, T)) (T − t_m) + (I − Y F_x(X, T)) (X − y), at the current precision.

    Encloses every root x(τ) ∈ X of F(·, τ) = 0, τ ∈ T (y ∈ X required, Y any matrix, t_m the midpoint
    of T). Proof: for such a root, F(y, τ) = F(y, t_m) + F_τ(y, η)(τ − t_m) and
    0 = F(y, τ) + J̃ (x(τ) − y) row by row (mean value theorem: η ∈ T, the rows of J̃ are F_x at
    points of the segment [y, x(τ)] ⊂ X, so they lie in F_x(X, T)); hence
    x(τ) = y − Y F(y, τ) + (I − Y J̃)(x(τ) − y) ∈ K. Centring in τ keeps the correlation that the
    natural extension F(y, T) loses: Y F_τ is formed before the product with the scalar T − t_m.
    None when a ball is not finite.
    """
    n = system.nvars
    if not X.contains_point(y):
        raise ValueError("the Krawczyk point must lie in the box")
    lo, hi = T
    tm = (lo + hi) / 2
    yb = [arb(v) for v in y]
    xb = X.to_arbs()
    tball = arb_from_interval(lo, hi)
    fy = system.evaluate_arb(yb + [arb(tm)])
    fty = _tau_derivative(system)(yb + [tball])
    jac = system.jacobian_arb(xb + [tball])
    Y = preconditioner_matrix(preconditioner, n)
    eye = arb_mat(n, n, [1 if i == j else 0 for i in range(n) for j in range(n)])
    image = (arb_mat(n, 1, yb) - Y * arb_mat(n, 1, fy) - (Y * arb_mat(n, 1, fty)) * (tball - arb(tm))
             + (eye - Y * jac) * arb_mat(n, 1, [xb[i] - yb[i] for i in range(n)]))
    balls = [image[i, 0] for i in range(n)]
    if not all(b.is_finite() for b in balls):
        return None
    return Box.from_arbs(balls)


def _tau_derivative(system: PolySystem) -> ArbProgram:
    """dF/dτ as an Arb program (cached on the system)."""
    cached = system.__dict__.get("_plot_tau_program")
    if cached is None:
        k = system.parameters.index(TAU)
        cached = ArbProgram([TermList.of(row[k]) for row in system.parameter_jacobian], len(system.names))
        object.__setattr__(system, "_plot_tau_program", cached)
    return cached


def _outward(ball: arb) -> tuple[float, float]:
    if not ball.is_finite():
        return (-math.inf, math.inf)
    lo, hi = arb_endpoints(ball)
    return float_down(lo), float_up(hi)


def _claim_plot(linkage: Linkage, claim: StraightLine, xy: np.ndarray, sampled: np.ndarray,
                theta: np.ndarray, result: BranchResult, parts: Sequence[Cell], shift: float,
                scale: float) -> ClaimPlot:
    lo, hi = (float(v) for v in claim.range)
    inside = sampled & (theta >= lo) & (theta <= hi)
    if claim.line is not None:
        a, b, c = claim.line
        exact = True
        line = (float(a), float(b), float(c))
        coeffs = (a, b, c)
    else:
        exact = False
        line = _fit_line(xy[inside] if inside.sum() >= 2 else xy[sampled])
        coeffs = line   # floats are exact dyadics: the enclosure is to this float line
    a, b, c = line
    norm = math.hypot(a, b)
    distance = (a * xy[:, 0] + b * xy[:, 1] + c) / norm
    distance[~sampled] = np.nan
    enclosures = []
    P = tracer_position(linkage, claim.tracer)
    with workprec(result.prec):
        A, B, C = (v.to_arb() if exact else arb(v) for v in coeffs)
        N = (A * A + B * B).sqrt()
        for cell in parts:
            px, py = point_arb(P, cell.box.to_arbs() + [arb_from_interval(cell.t_lo, cell.t_hi)])
            d = _outward((A * px + B * py + C) / N)
            enclosures.append((_theta_of(float_down(cell.t_lo), shift) / scale,
                               _theta_of(float_up(cell.t_hi), shift) / scale, d[0], d[1]))
    return ClaimPlot(claim, line, exact, distance, enclosures)


def _fit_line(xy: np.ndarray) -> tuple[float, float, float]:
    """Total least squares: the line through the centroid normal to the direction of least spread."""
    pts = xy[np.all(np.isfinite(xy), axis=1)]
    if len(pts) < 2:
        return (0.0, 1.0, -float(pts[0, 1]) if len(pts) else 0.0)
    return fit_line(pts)[:3]


# the picture ------------------------------------------------------------------------------------
TRACER_COLOURS = ("#1f4e9a", "#7b2d8b", "#0f7a5c", "#8a5a00")
LINE_COLOURS = ("#2ca02c", "#bcbd22", "#17becf", "#e377c2")
UNCERTIFIED = "#d62728"
ENCLOSURE = "#ff7f0e"
POSE_LIGHT = "#9fb3c8"
POSE_DARK = "#2c3e50"


def plot_linkage(linkage: Linkage, output: str | Path, title: str | None = None, samples: int = SAMPLES,
                 seconds: float = BRANCH_SECONDS) -> LinkagePlotData:
    """Compute (:func:`linkage_plot_data`) and draw the PNG to ``output``; returns the data drawn.

    Raises InputError (verify/) for bad input before anything is written.
    """
    data = linkage_plot_data(linkage, samples, seconds)
    t = time.monotonic()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, dax) = plt.subplots(2, 1, figsize=(7.5, 9), gridspec_kw={"height_ratios": [3, 1.1]})
    _draw_mechanism(ax, data)
    _draw_distances(dax, data)
    ax.set_title(_title(title or linkage.name, data), fontsize=9)
    fig.tight_layout()
    fig.savefig(output, dpi=110)
    plt.close(fig)
    data.timings["draw"] = time.monotonic() - t
    return data


def _title(name: str, data: LinkagePlotData) -> str:
    drv = data.linkage.driver
    unit = "°" if drv.unit == "deg" else " rad"
    th0, th1 = float(drv.range[0]), float(drv.range[1])
    pieces = len(data.branch.pieces)
    if data.complete:
        status = f"branch certified over the whole driver range [{th0:.6g}, {th1:.6g}]{unit} ({pieces} pieces)"
    elif not pieces:
        status = f"branch NOT certified: {data.branch.reason}"
    else:
        why = data.branch.reason or "stopped"
        if data.branch.singularity is not None:
            why = "singular configuration (dead centre or branch point?)"
        status = (f"branch certified over {100 * data.fraction:.1f} % of the driver range: "
                  f"[{th0:.6g}, {_floor(data.theta_reached):.6g}]{unit} ({pieces} pieces)\n"
                  f"stopped: {why}")
    return f"{name}\n{status}"


def _floor(value: float, digits: int = 6) -> float:
    """value rounded down at ``digits`` significant digits (a displayed bound never overstates)."""
    if value == 0 or not math.isfinite(value):
        return value
    e = math.floor(math.log10(abs(value))) - digits + 1
    return math.floor(value / 10 ** e) * 10 ** e


def _groups(spans: Sequence[tuple[float, float]]) -> list[slice]:
    """Runs of consecutive pieces, each spanning at least 1/MAX_RECTANGLES of the driver values
    covered (pieces near a stop are tiny: they are drawn as the hull of their run, still an enclosure)."""
    if len(spans) <= MAX_RECTANGLES:
        return [slice(i, i + 1) for i in range(len(spans))]
    least = (spans[-1][1] - spans[0][0]) / MAX_RECTANGLES
    out, start = [], 0
    for i, (lo, hi) in enumerate(spans):
        if hi - spans[start][0] >= least or i == len(spans) - 1:
            out.append(slice(start, i + 1))
            start = i + 1
    return out


def _rect_hulls(items: Sequence[tuple[float, float, float, float]],
                groups: Sequence[slice]) -> list[tuple[float, float, float, float]]:
    """The hull (x0, x1, y0, y1) of each group of rectangles."""
    out = []
    for g in groups:
        run = items[g]
        out.append((min(r[0] for r in run), max(r[1] for r in run), min(r[2] for r in run), max(r[3] for r in run)))
    return out


def _draw_rects(ax, rects, colour, label):
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    patches = [Rectangle((x0, y0), x1 - x0, y1 - y0) for x0, x1, y0, y1 in rects
               if all(math.isfinite(v) for v in (x0, x1, y0, y1))]
    if patches:
        ax.add_collection(PatchCollection(patches, facecolor="none", edgecolor=colour, linewidth=0.6, zorder=5))
        if label:
            ax.plot([], [], color=colour, linewidth=0.6, label=label)


def _runs(mask: np.ndarray) -> list[slice]:
    """Maximal runs of True in ``mask``, as slices."""
    out, start = [], None
    for i, m in enumerate(list(mask) + [False]):
        if m and start is None:
            start = i
        elif not m and start is not None:
            out.append(slice(start, i))
            start = None
    return out


def _draw_curve(ax, x: np.ndarray, y: np.ndarray, data: LinkagePlotData, colour: str, label: str) -> None:
    good = data.sampled & data.certified
    bad = data.sampled & ~data.certified
    first = True
    for run in _runs(good):
        ax.plot(x[run], y[run], color=colour, linewidth=1.4, label=label if first else None, zorder=4)
        first = False
    first = True
    for run in _runs(bad):
        sl = slice(max(run.start - 1, 0), run.stop)   # join the uncertified run to the curve
        ax.plot(x[sl], y[sl], color=UNCERTIFIED, linewidth=1.4, linestyle="--", zorder=4,
                label="float continuation, not certified" if first else None)
        first = False


def _draw_mechanism(ax, data: LinkagePlotData) -> None:
    linkage = data.linkage
    pos = data.positions
    idx = np.flatnonzero(data.sampled)
    if len(idx):
        picks = sorted({int(idx[round(k)]) for k in np.linspace(0, len(idx) - 1, POSES)})
    else:
        picks = []
    assembled = {n: np.array(p) for n, p in data.assembly.positions.items()}
    poses = [({n: pos[n][i] for n in pos}, False) for i in picks] + [(assembled, True)]
    for pts, dark in poses:
        colour, lw, alpha = (POSE_DARK, 1.8, 1.0) if dark else (POSE_LIGHT, 1.0, 0.7)
        for bar in linkage.bars:
            (x0, y0), (x1, y1) = pts[bar.a], pts[bar.b]
            ax.plot([x0, x1], [y0, y1], color=colour, linewidth=lw, alpha=alpha, zorder=2 + dark)
        for e in linkage.attached.values():   # rigid with its bar: drawn as a thin triangle
            U, V, E = pts[e.on[0]], pts[e.on[1]], pts[e.name]
            ax.plot([U[0], E[0], V[0]], [U[1], E[1], V[1]], color=colour, linewidth=lw * 0.6,
                    alpha=alpha, linestyle=":", zorder=2 + dark)
        free = [n for n in linkage.points if not (n in linkage.joints and linkage.joints[n].is_fixed)]
        ax.scatter([pts[n][0] for n in free], [pts[n][1] for n in free], s=10 if dark else 6,
                   color=colour, alpha=alpha, zorder=3 + dark)
    ax.plot([], [], color=POSE_LIGHT, label=f"poses at {len(picks)} driver values")
    ax.plot([], [], color=POSE_DARK, linewidth=1.8, label="assembled pose (first driver value)")
    fixed = [j.fixed for j in linkage.joints.values() if j.is_fixed]
    ax.scatter([float(x) for x, _ in fixed], [float(y) for _, y in fixed], marker="^", s=70,
               color="black", zorder=6, label="fixed joints")
    for name, (x, y) in data.assembly.positions.items():
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7, color=POSE_DARK)
    for s in linkage.slides:
        _draw_line(ax, tuple(float(v) for v in s.line), _extent(data), colour="grey", style=":",
                   label=f"slide of {s.point}")

    for k, (name, encl) in enumerate(data.enclosures.items()):
        colour = TRACER_COLOURS[k % len(TRACER_COLOURS)]
        _draw_curve(ax, pos[name][:, 0], pos[name][:, 1], data, colour, f"coupler curve of {name}")
        rects = _rect_hulls([(e.x[0], e.x[1], e.y[0], e.y[1]) for e in encl], _groups([e.theta for e in encl]))
        _draw_rects(ax, rects, ENCLOSURE, f"certified enclosures of {name} ({len(encl)} cells of "
                                          f"{len(data.branch.pieces)} pieces)")
    for k, cp in enumerate(data.claims):
        style = "-" if cp.exact else "--"
        what = "line" if cp.exact else "least-squares line (float fit)"
        _draw_line(ax, cp.line, _extent(data, cp.claim.tracer), colour=LINE_COLOURS[k % len(LINE_COLOURS)],
                   style=style,
                   label=f"claim {cp.claim.index}: {what} of {cp.claim.tracer}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=6.5, loc="best")
    ax.grid(alpha=0.25)


def _extent(data: LinkagePlotData, tracer: str | None = None) -> tuple[np.ndarray, float]:
    """Centre and radius of the sampled curve of ``tracer`` (or of all points)."""
    arrays = [data.positions[tracer]] if tracer else list(data.positions.values())
    pts = np.concatenate([a[np.all(np.isfinite(a), axis=1)] for a in arrays])
    if not len(pts):
        pts = np.array(list(data.assembly.positions.values()))
    centre = (pts.max(axis=0) + pts.min(axis=0)) / 2
    radius = float(np.max(np.linalg.norm(pts - centre, axis=1))) if len(pts) else 1.0
    return centre, max(radius, 0.1 * data.linkage.size())


def _draw_line(ax, line, extent, colour, style, label) -> None:
    a, b, c = line
    centre, radius = extent
    norm2 = a * a + b * b
    foot = centre - (a * centre[0] + b * centre[1] + c) / norm2 * np.array([a, b])
    direction = np.array([-b, a]) / math.sqrt(norm2)
    ends = np.array([foot - 1.3 * radius * direction, foot + 1.3 * radius * direction])
    ax.plot(ends[:, 0], ends[:, 1], color=colour, linestyle=style, linewidth=1.0, label=label, zorder=3.5)


def _typical_extent(rects: Sequence[tuple[float, float, float, float]], share: float = 0.9) -> list[float]:
    """Lowest and highest ends of the rectangles that cover ``share`` of the driver values (weighted by
    width): the view keeps them; rare wider ones (near a stop) are clipped by the axes."""
    rects = [r for r in rects if all(math.isfinite(v) for v in r)]
    if not rects:
        return []
    out = []
    for end, sign in ((2, 1.0), (3, -1.0)):   # lows from below, highs from above
        ordered = sorted(rects, key=lambda r: sign * r[end])
        total = sum(r[1] - r[0] for r in rects) or 1.0
        acc = 0.0
        for r in reversed(ordered):   # drop the most extreme ends while they cover < 1 - share
            acc += r[1] - r[0]
            if acc >= share * total:
                out.append(r[end])
                break
    return out


def _draw_distances(ax, data: LinkagePlotData) -> None:
    drv = data.linkage.driver
    unit = "deg" if drv.unit == "deg" else "rad"
    spans = []
    for k, cp in enumerate(data.claims):
        colour = LINE_COLOURS[k % len(LINE_COLOURS)]
        _draw_curve(ax, data.theta, cp.distance, data, colour,
                    f"claim {cp.claim.index}: signed distance of {cp.claim.tracer} (float samples)")
        rects = _rect_hulls(cp.distance_enclosures, _groups([d[:2] for d in cp.distance_enclosures]))
        _draw_rects(ax, rects, ENCLOSURE, "certified enclosures" if k == 0 else None)
        spans += _typical_extent(rects)
        if cp.claim.tolerance is not None:
            tol = float(cp.claim.tolerance)
            ax.axhline(tol, color="grey", linestyle=":", linewidth=0.8,
                       label="± tolerance" if not any(c.claim.tolerance for c in data.claims[:k]) else None)
            ax.axhline(-tol, color="grey", linestyle=":", linewidth=0.8)
            spans += [tol, -tol]
        if tuple(cp.claim.range) != tuple(drv.range):
            ax.axvspan(float(cp.claim.range[0]), float(cp.claim.range[1]), color="#2ca02c", alpha=0.07)
        spans += list(cp.distance[np.isfinite(cp.distance)])
    if not data.complete and data.branch.pieces:
        ax.axvline(data.theta_reached, color=UNCERTIFIED, linewidth=0.8, linestyle="--",
                   label="end of the certified branch")
    spans = [s for s in spans if math.isfinite(s)]
    if spans:
        lo, hi = min(spans), max(spans)
        pad = 0.08 * (hi - lo) or 1e-12
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(float(drv.range[0]), float(drv.range[1]))
    ax.set_xlabel(f"driver value ({unit})", fontsize=8)
    ax.set_ylabel("signed distance to the line", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6.5, loc="best")
    ax.grid(alpha=0.25)


# the command line -----------------------------------------------------------------------------
def plot_linkage_design(design, output: str | Path) -> int:
    """``kinecert plot`` for a loaded ``kinecert.linkage/1`` design: bad input → BadInput (exit 2)."""
    from kinecert.output import EXIT_OK, BadInput
    from kinecert.verify.errors import InputError

    try:
        data = plot_linkage(design.model, output, design.name)
    except InputError as exc:
        raise BadInput(str(exc.in_file(design.path) if exc.file is None else exc)) from None
    except OSError as exc:
        raise BadInput(f"{output}: cannot write the PNG: {exc.strerror or exc}") from None
    status = "complete" if data.complete else f"{100 * data.fraction:.1f} % of the driver range"
    times = ", ".join(f"{k} {v:.2f} s" for k, v in data.timings.items())
    from kinecert.report import printable

    print(f"wrote {printable(output)} ({len(data.branch.pieces)} certified pieces, {status}; {times})")
    return EXIT_OK
