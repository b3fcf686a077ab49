"""``kinecert plot`` for planar linkages (``kinecert.linkage/1``): poses, coupler curves, certified enclosures.

``kinecert plot FILE`` first decides every claim as ``kinecert check`` does; the picture then shows:

- the linkage at a few driver values (float Newton positions, a hint), the assembled pose darker;
- the coupler curve of every claim's tracer: dense float samples along the branch, followed by
  Newton continuation from the assembly (a hint). Inside the certified range each sample is checked,
  exactly, to lie in the box of the certified piece at its τ (else it is re-seeded from that piece,
  and drawn as uncertified if it still misses); samples beyond the certified range are drawn in
  another colour;
- each claim's line (the claim's own, or the one its decision inferred or fitted), labelled with
  the claims it belongs to;
- certified enclosures of the tracer: for a claim PROVED within a tolerance, the FINAL refined leaves
  of its deviation proof (:func:`claim_evidence`: the tracer and its signed distance re-enclosed over
  each leaf box of the certificate by the natural form cut by the mean-value form in τ); otherwise the
  rectangles along the certified branch pieces (split into a few cells, each contracted: see
  :func:`piece_enclosures` and :func:`centred_krawczyk`), rounded outward to floats;
- one panel per claim: the signed distance of its tracer to its line against θ (in the driver's unit),
  its tolerance band labelled with the claim, what its decision certified (the refined leaves and the
  certified maximum; for a refutation, the certified configuration beyond the tolerance; for an exact
  proof, the proved zero), and the verdict with the certified bound in the panel's title.

The mechanism panel's title reports how much of the driver range the certified branch covers
(rounded down) and why it stopped. Verdicts and certificates are those of ``kinecert check``.
"""

from __future__ import annotations

import bisect
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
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
    shift: float = 0.0                     # θ = 2 atan(τ) + shift (radians)
    unit_per_radian: float = 1.0           # 180/π when the driver is in degrees
    evidence: dict[int, "Evidence"] = field(default_factory=dict)   # claim index -> what its decision certified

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
                           enclosures, claims, theta_reached / scale, fraction, timings, shift, 1 / scale)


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


# what the decided claims certified --------------------------------------------------------------
@dataclass
class Evidence:
    """What ``kinecert check``'s decision of one claim certified, ready to draw (outward-rounded floats).

    ``leaves`` are the FINAL refined leaves of a certified deviation bound (kind ``branch-max``,
    PROVED): for every τ of a leaf, the signed distance of the tracer to the claim's line lies in
    [d_lo, d_hi] and the tracer in ``tracer_boxes``' rectangle; ``witnesses`` are certified
    configurations (θ, d_lo, d_hi) at single driver values (a refutation). ``bound`` is the certified
    enclosure [lo, hi] of the maximum distance (``hi`` None when not bounded: a refutation stops early).
    """

    index: int
    verdict: str
    reason: str | None
    figures: dict
    tolerance: Fraction | None
    line: tuple[Fraction, Fraction, Fraction] | None
    bound: tuple[str | None, str | None] | None
    leaves: list[tuple[float, float, float, float]] = field(default_factory=list)
    tracer_boxes: list[Enclosure] = field(default_factory=list)
    witnesses: list[tuple[float, float, float]] = field(default_factory=list)

    @property
    def exact(self) -> bool:
        return self.tolerance is None


class _Ratios:
    """G_i / W along the certified branch (G_1..G_k, W polynomials in the unknowns and τ), enclosed
    over a certified leaf by the natural form intersected with the mean-value form in τ — the signed
    version of the leaf bound of verify/linkages/deviation.py (same formulas): with M = I − Y F_x and
    β = |Y F_τ|, ρ = |M|_∞ < 1, every x'(τ) lies in −Y F_τ + M [−r, r]^n, r = β / (1 − ρ), and
    (G/W)(τ) ∈ (G/W)(x(c), c) + ((G' − (G/W) W') / W)(S) (S − c) over the leaf's τ interval S."""

    def __init__(self, system: PolySystem, numerators, W):
        self.system, self.n, self.k = system, system.nvars, len(numerators)
        self.tau = system.names.index(TAU)
        names = len(system.names)
        polys = (*numerators, W)
        self.values = ArbProgram([TermList.of(p) for p in polys], names)
        self.derivs = ArbProgram([TermList.of(p.derivative(v)) for p in polys
                                  for v in (*range(self.n), self.tau)], names)
        self.f_t = _tau_derivative(system)

    def enclose(self, box: Box, t_lo: fmpq, t_hi: fmpq, Y=None, centre=None) -> list[tuple[float, float]] | None:
        """(lo, hi) of each G_i / W for every τ in [t_lo, t_hi] with x(τ) ∈ ``box`` (None: W not shown ≠ 0).

        ``centre`` = (t_c, box_c): a certified box of x(t_c), t_c in the interval; ``Y`` the leaf's
        preconditioner (both needed for the mean-value form)."""
        n, k = self.n, self.k
        T = arb_from_interval(t_lo, t_hi)
        vals = box.to_arbs() + [T]
        out = self.values(vals)
        W = out[k]
        if not (W > 0 or W < 0):
            return None
        natural = [_outward(g / W) for g in out[:k]]
        if centre is None or Y is None:
            return natural
        tc, cbox = centre
        cv = self.values(cbox.to_arbs() + [arb(tc)])
        if not (cv[k] > 0 or cv[k] < 0):
            return natural
        v = self._velocity(vals, Y)
        if v is None:
            return natural
        d = self.derivs(vals)
        m = n + 1

        def along(i: int) -> arb:   # d/dτ of the i-th polynomial along the branch
            return d[i * m + n] + sum((d[i * m + j] * v[j] for j in range(n)), arb(0))

        dW = along(k)
        result = []
        for i in range(k):
            q = out[i] / W
            centred = _outward(cv[i] / cv[k] + (along(i) - q * dW) / W * (T - arb(tc)))
            lo, hi = max(natural[i][0], centred[0]), min(natural[i][1], centred[1])
            result.append((lo, hi) if lo <= hi else natural[i])
        return result

    def _velocity(self, vals, Y) -> list[arb] | None:
        n = self.n
        jac = self.system.jacobian_arb(vals)
        ft = self.f_t(vals)
        ym = [[arb(q) for q in row] for row in Y]
        m = [[arb(1 if i == j else 0) - sum((ym[i][l] * jac[l, j] for l in range(n)), arb(0)) for j in range(n)]
             for i in range(n)]
        yb = [sum((ym[i][l] * ft[l] for l in range(n)), arb(0)) for i in range(n)]
        mags = [_magnitude(x) for x in [e for row in m for e in row] + yb]
        if any(x is None for x in mags):
            return None
        rho = max(sum(mags[i * n:(i + 1) * n]) for i in range(n))
        if rho >= 1:
            return None
        r = max(mags[n * n:]) / (1 - rho)
        R = arb_from_interval(-r, r)
        return [arb(0) - yb[i] + sum((m[i][j] * R for j in range(n)), arb(0)) for i in range(n)]


def _magnitude(x: arb) -> fmpq | None:
    if not x.is_finite():
        return None
    lo, hi = arb_endpoints(x)
    return max(abs(lo), abs(hi))


def _q(text) -> fmpq:
    value = Fraction(str(text))
    return fmpq(value.numerator, value.denominator)


def _box(pairs) -> Box:
    return Box(tuple(_q(lo) for lo, _ in pairs), tuple(_q(hi) for _, hi in pairs))


def claim_evidence(linkage: Linkage, claim: StraightLine, result, shift: float = 0.0,
                   unit_per_radian: float = 1.0, prec: int = 53) -> Evidence:
    """The drawable evidence of a decided claim (``result``: the verify ClaimResult of ``kinecert check``).

    Read from the certificate the decision wrote (its refined leaves and witnesses are certified
    boxes of the branch's root), re-enclosed here: the tracer (X/W, Y/W) and the signed distance
    N / (W √(a² + b²)), N = aX + bY + cW, by :class:`_Ratios`; a leaf's distance is also cut to the
    certified bound [−hi, hi] (sound: the maximum distance is at most hi everywhere on the range).
    """
    figures = result.figures or {}
    line = figures.get("line")
    exact_line = None if not line else tuple(Fraction(str(line[key])) for key in ("a", "b", "c"))
    dev = figures.get("max_deviation") or {}
    bound = (dev.get("lo"), dev.get("hi")) if dev else None
    evidence = Evidence(claim.index, result.verdict.value, result.reason, figures, claim.tolerance, exact_line, bound)
    doc = result.certificate
    if doc is None or doc.get("kind") != "branch-max" or exact_line is None:
        return evidence
    data = doc["data"]
    if data.get("line") is None:
        return evidence
    P = tracer_position(linkage, claim.tracer)
    X, Y_, W = P.homogeneous
    a, b, c = (_q(v) for v in exact_line)
    ratios = _Ratios(linkage.model.system, (X, Y_, a * X + b * Y_ + c * W), W)
    with workprec(max(prec, 53)):
        norm = _outward((arb(a) ** 2 + arb(b) ** 2).sqrt())
    cap = float_up(_q(bound[1])) if bound and bound[1] is not None else math.inf

    def theta(t: fmpq, up: bool) -> float:
        return _theta_of(float_up(t) if up else float_down(t), shift) * unit_per_radian

    def distance(n_lo: float, n_hi: float) -> tuple[float, float]:
        # divide the enclosure of N/W by an enclosure of √(a² + b²) (positive): outward
        lo = n_lo / (norm[1] if n_lo >= 0 else norm[0])
        hi = n_hi / (norm[0] if n_hi >= 0 else norm[1])
        return float(np.nextafter(lo, -np.inf)), float(np.nextafter(hi, np.inf))

    with workprec(max(prec, 53)):
        for leaf in data.get("pieces") or []:
            t_lo, t_hi = (_q(v) for v in leaf["t"])
            centre = leaf.get("centre")
            forms = ratios.enclose(_box(leaf["box"]), t_lo, t_hi,
                                   [[_q(v) for v in row] for row in leaf["preconditioner"]],
                                   None if centre is None else (_q(centre["t"]), _box(centre["box"])))
            if forms is None:
                continue
            (x_lo, x_hi), (y_lo, y_hi), n = forms
            d_lo, d_hi = distance(*n)
            evidence.leaves.append((theta(t_lo, False), theta(t_hi, True), max(d_lo, -cap), min(d_hi, cap)))
            evidence.tracer_boxes.append(Enclosure(t_lo, t_hi, (x_lo, x_hi), (y_lo, y_hi),
                                                   (theta(t_lo, False), theta(t_hi, True))))
        for w in data.get("witnesses") or []:
            t = _q(w["t"])
            forms = ratios.enclose(_box(w["box"]), t, t)
            if forms is not None:
                d_lo, d_hi = distance(*forms[2])
                evidence.witnesses.append((theta(t, False), d_lo, d_hi))
    return evidence


# the picture ------------------------------------------------------------------------------------
TRACER_COLOURS = ("#1f4e9a", "#7b2d8b", "#0f7a5c", "#8a5a00")
LINE_COLOURS = ("#2ca02c", "#bcbd22", "#17becf", "#e377c2")
UNCERTIFIED = "#d62728"
ENCLOSURE = "#ff7f0e"
POSE_LIGHT = "#9fb3c8"
POSE_DARK = "#2c3e50"


def plot_linkage(linkage: Linkage, output: str | Path, title: str | None = None, samples: int = SAMPLES,
                 seconds: float = BRANCH_SECONDS, decisions: dict | None = None) -> LinkagePlotData:
    """Compute (:func:`linkage_plot_data`) and draw the PNG to ``output``; returns the data drawn.

    ``decisions``: claim index -> the ClaimResult of ``kinecert check`` (verify's claim decider); with
    them, each claim's panel shows its verdict and certified bound and the final refined enclosures
    of its proof (:func:`claim_evidence`); without, the branch's piece enclosures only. Raises
    InputError (verify/) for bad input before anything is written.
    """
    data = linkage_plot_data(linkage, samples, seconds)
    t = time.monotonic()
    for sl in linkage.claims:
        if decisions and sl.index in decisions:
            data.evidence[sl.index] = claim_evidence(linkage, sl, decisions[sl.index], data.shift,
                                                     data.unit_per_radian)
    data.timings["evidence"] = time.monotonic() - t
    t = time.monotonic()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    count = max(len(data.claims), 1)
    fig, axes = plt.subplots(1 + count, 1, figsize=(7.5, 6.4 + 2.5 * count),
                             gridspec_kw={"height_ratios": [3.2] + [1.3] * count})
    ax, panels = axes[0], list(axes[1:])
    _draw_mechanism(ax, data)
    ax.set_title(_wrap(_branch_status(data)), fontsize=8)
    for k, cp in enumerate(data.claims):
        _draw_distances(panels[k], data, k)
    fig.suptitle(_title(title or linkage.name, data), fontsize=10)
    fig.tight_layout()
    fig.savefig(output, dpi=110)
    plt.close(fig)
    data.timings["draw"] = time.monotonic() - t
    return data


def _title(name: str, data: LinkagePlotData) -> str:
    """The design's name and every claim's verdict (or that the claims were not decided here)."""
    if not data.evidence:
        return f"{name}\n(claims not decided here: run kinecert plot FILE, or kinecert check)"
    verdicts = ", ".join(f"claim {i} {e.verdict}" for i, e in sorted(data.evidence.items()))
    return f"{name}\n{verdicts}"


def _unit(data: LinkagePlotData) -> str:
    return "deg" if data.linkage.driver.unit == "deg" else "rad"


def _branch_status(data: LinkagePlotData) -> str:
    drv = data.linkage.driver
    unit = "°" if drv.unit == "deg" else " rad"
    th0, th1 = float(drv.range[0]), float(drv.range[1])
    pieces = len(data.branch.pieces)
    if data.complete:
        return f"branch certified over the whole driver range θ ∈ [{th0:.6g}, {th1:.6g}]{unit} ({_pieces(pieces)})"
    if not pieces:
        return f"branch NOT certified: {data.branch.reason}"
    why = data.branch.reason or "stopped"
    if data.branch.singularity is not None:
        why = "singular configuration (dead centre or branch point?)"
    return (f"branch certified over {100 * data.fraction:.1f} % of the driver range: "
            f"θ ∈ [{th0:.6g}, {_floor(data.theta_reached):.6g}]{unit} ({_pieces(pieces)}); stopped: {why}")


def _pieces(n: int, word: str = "piece") -> str:
    from kinecert.report import plural

    return plural(n, word)


def _claim_title(data: LinkagePlotData, k: int) -> str:
    """``claim 0: PROVED — max distance ∈ [lo, hi] ≤ tolerance 7/2500`` (the verdict and the certified bound)."""
    cp = data.claims[k]
    sl = cp.claim
    ev = data.evidence.get(sl.index)
    line = _line_label(cp, ev)
    head = f"claim {sl.index}: {sl.tracer} on {line}"
    if ev is None:
        return f"{head} (not decided here)"
    lo, hi = ev.bound if ev.bound else (None, None)
    tol = "exact" if sl.tolerance is None else f"tolerance {sl.tolerance}"
    if ev.verdict == "PROVED":
        bound = "distance ≡ 0 (exact: tower-norm proof)" if sl.tolerance is None else \
            f"max distance ∈ [{lo}, {hi}] ≤ {tol}"
    elif ev.verdict == "REFUTED":
        bound = (f"distance ≥ {lo} > 0 at a certified configuration ({tol})" if sl.tolerance is None
                 else f"max distance ≥ {lo} > {tol}")
        if ev.line is None or lo in (None, "0"):
            bound = "three certified positions are not collinear"
    else:
        return f"{head} — UNDECIDED ({'exact claim' if sl.tolerance is None else tol}): " + \
            _shorten(ev.reason or "", 320)
    return f"{head} — {ev.verdict}: {bound}"


def _wrap(text: str, width: int = 105) -> str:
    """Lines of at most ``width`` characters, broken at spaces (a number is never split)."""
    import textwrap

    return "\n".join(textwrap.wrap(text, width, break_long_words=False, break_on_hyphens=False))


def _shorten(text: str, limit: int) -> str:
    if len(text) <= limit:
        return text
    cut = text.rfind(" ", 0, limit - 2)
    return text[:cut if cut > 0 else limit - 2] + " …"


def _line_label(cp: "ClaimPlot", ev: "Evidence | None") -> str:
    from kinecert.report import line_text

    if cp.claim.line is not None:
        return line_text(*(v.as_rational() if v.is_rational() else v for v in cp.claim.line))
    if ev is not None and ev.line is not None:
        how = "inferred" if (ev.figures.get("line") or {}).get("inferred") else "fitted"
        return f"{line_text(*ev.line)} ({how})"
    return "a least-squares line (float fit)"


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
        refined = [e for e in data.evidence.values() if e.tracer_boxes and data.claims and
                   next(c.claim.tracer for c in data.claims if c.claim.index == e.index) == name]
        if refined:   # the final leaves of a certified deviation bound: the tightest enclosures there are
            boxes = refined[0].tracer_boxes
            label = (f"certified enclosures of {name} ({len(boxes)} refined leaves of claim {refined[0].index}'s "
                     "proof)")
        else:
            boxes = encl
            label = (f"certified enclosures of {name} ({len(encl)} cells of "
                     f"{_pieces(len(data.branch.pieces), 'branch piece')})")
        rects = _rect_hulls([(e.x[0], e.x[1], e.y[0], e.y[1]) for e in boxes], _groups([e.theta for e in boxes]))
        _draw_rects(ax, rects, ENCLOSURE, label)
    drawn: set[tuple] = set()
    for k, cp in enumerate(data.claims):
        ev = data.evidence.get(cp.claim.index)
        line = tuple(float(v) for v in ev.line) if ev is not None and ev.line is not None else cp.line
        key = tuple(round(v / (math.hypot(line[0], line[1]) or 1), 12) for v in line)
        if key in drawn:
            continue
        drawn.add(key)
        given = cp.claim.line is not None
        claims = [c.claim.index for c in data.claims
                  if c.claim.tracer == cp.claim.tracer and _same_line(c, data, key)]
        _draw_line(ax, line, _extent(data, cp.claim.tracer), colour=LINE_COLOURS[k % len(LINE_COLOURS)],
                   style="-" if given else "--",
                   label=f"claim{'s' if len(claims) > 1 else ''} {', '.join(map(str, claims))}: "
                         f"{_line_label(cp, ev)} (line of {cp.claim.tracer})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (length unit of the design file)", fontsize=8)
    ax.set_ylabel("y (length unit of the design file)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6.5, loc="best", framealpha=0.85)
    ax.grid(alpha=0.25)


def _same_line(cp: "ClaimPlot", data: LinkagePlotData, key: tuple) -> bool:
    ev = data.evidence.get(cp.claim.index)
    line = tuple(float(v) for v in ev.line) if ev is not None and ev.line is not None else cp.line
    return tuple(round(v / (math.hypot(line[0], line[1]) or 1), 12) for v in line) == key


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


VERDICT_COLOURS = {"PROVED": "#1a7f37", "REFUTED": "#9a6700", "UNDECIDED": "#8250df"}
BAND = "#4c72b0"
WITNESS = "#d62728"


def _draw_distances(ax, data: LinkagePlotData, k: int) -> None:
    """Claim k's panel: the signed distance of its tracer to its line against θ, its tolerance band,
    and what its decision certified (refined leaves, witnesses, or an exact zero)."""
    drv = data.linkage.driver
    cp = data.claims[k]
    sl = cp.claim
    ev = data.evidence.get(sl.index)
    colour = LINE_COLOURS[k % len(LINE_COLOURS)]
    distance = cp.distance
    if ev is not None and ev.line is not None:   # the samples' distance to the line that was decided
        a, b, c = (float(v) for v in ev.line)
        xy = data.positions[sl.tracer]
        distance = (a * xy[:, 0] + b * xy[:, 1] + c) / math.hypot(a, b)
        distance[~data.sampled] = np.nan
    finite = distance[np.isfinite(distance)]
    spans = list(finite)
    label = f"signed distance of {sl.tracer} (float samples)"
    # an exact claim whose tower-norm proof holds on the certified branch: the distance is 0 there
    exact_zero = (ev is not None and sl.tolerance is None and ev.verdict != "REFUTED"
                  and (ev.figures.get("max_deviation") or {}).get("hi") == "0")
    if exact_zero:   # the samples are rounding noise about the proved 0: show them at the linkage's scale
        noise = float(np.max(np.abs(finite))) if len(finite) else 0.0
        label = f"float samples (|distance| ≤ {noise:.1e}: rounding)"
        spans = [1e-3 * data.linkage.size(), -1e-3 * data.linkage.size()]
    _draw_curve(ax, data.theta, distance, data, colour, label)
    if sl.tolerance is not None:
        tol = float(sl.tolerance)
        ax.axhspan(-tol, tol, color=BAND, alpha=0.10, linewidth=0,
                   label=f"tolerance of claim {sl.index}: ±{sl.tolerance} (±{tol:.4g})")
        for edge in (tol, -tol):
            ax.axhline(edge, color=BAND, linewidth=0.7, alpha=0.6)
        spans += [tol, -tol]
    if ev is not None and ev.leaves:
        rects = _rect_hulls(ev.leaves, _groups([d[:2] for d in ev.leaves]))
        _draw_rects(ax, rects, ENCLOSURE, f"certified enclosures ({len(ev.leaves)} refined leaves of the proof)")
        spans += _typical_extent(rects)
    elif (ev is None or ev.verdict == "UNDECIDED") and not exact_zero:
        rects = _rect_hulls(cp.distance_enclosures, _groups([d[:2] for d in cp.distance_enclosures]))
        what = "not refined" if ev is None else "not refined: the claim is UNDECIDED"
        _draw_rects(ax, rects, ENCLOSURE, f"certified enclosures along the branch pieces ({what})")
        spans += _typical_extent(rects)
    if exact_zero:
        end = float(drv.range[1]) if ev.verdict == "PROVED" else data.theta_reached
        ax.plot([float(drv.range[0]), end], [0.0, 0.0], color=VERDICT_COLOURS["PROVED"], linewidth=2.2, alpha=0.6,
                zorder=3, label="distance ≡ 0 (exact: tower-norm proof)" if ev.verdict == "PROVED"
                else "distance ≡ 0 on the certified part of the branch (tower-norm proof)")
    if ev is not None and ev.bound and ev.bound[1] is not None and ev.verdict == "PROVED" and sl.tolerance is not None:
        hi = float(ev.bound[1])
        ax.axhline(hi, color=ENCLOSURE, linestyle="--", linewidth=0.8, label=f"certified max distance ≤ {ev.bound[1]}")
        ax.axhline(-hi, color=ENCLOSURE, linestyle="--", linewidth=0.8)
    if ev is not None and ev.witnesses and ev.verdict != "PROVED":
        th = [w[0] for w in ev.witnesses]
        mid = [(w[1] + w[2]) / 2 for w in ev.witnesses]
        err = [(w[2] - w[1]) / 2 for w in ev.witnesses]
        ax.errorbar(th, mid, yerr=err, fmt="o", color=WITNESS, markersize=5, zorder=6,
                    label=f"certified configuration: |distance| ≥ {ev.bound[0] if ev.bound else '?'}")
        spans += mid
    if tuple(sl.range) != tuple(drv.range):
        ax.axvspan(float(sl.range[0]), float(sl.range[1]), color="#999999", alpha=0.08,
                   label=f"claim range θ ∈ [{sl.range[0]}, {sl.range[1]}]")
    if not data.complete and data.branch.pieces:
        ax.axvline(data.theta_reached, color=UNCERTIFIED, linewidth=0.8, linestyle="--",
                   label="end of the certified branch")
    spans = [v for v in spans if math.isfinite(v)]
    if spans:
        lo, hi = min(spans), max(spans)
        pad = 0.12 * (hi - lo) or 1e-9
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(float(drv.range[0]), float(drv.range[1]))
    ax.set_title(_wrap(_claim_title(data, k)), fontsize=8,
                 color=VERDICT_COLOURS.get(ev.verdict, "black") if ev is not None else "black")
    ax.set_xlabel(f"θ, angle of the crank {drv.pivot}-{drv.point} from +x ({_unit(data)})", fontsize=8)
    ax.set_ylabel(f"signed distance of {sl.tracer}\nto the line (length unit)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="best", framealpha=0.85)
    ax.grid(alpha=0.25)


# the command line -----------------------------------------------------------------------------
def plot_linkage_design(design, output: str | Path) -> int:
    """``kinecert plot`` for a loaded ``kinecert.linkage/1`` design: its claims are decided first (as
    ``kinecert check`` decides them, default budgets), then drawn; bad input → BadInput (exit 2)."""
    from kinecert.output import EXIT_OK, BadInput
    from kinecert.report import plural, printable
    from kinecert.run_check import decide
    from kinecert.verify.errors import InputError
    from kinecert.verify.verdicts import Options

    try:
        design.model.driver.tau_range()   # a range this picture cannot draw fails now, not after the proofs
        began = time.monotonic()
        decisions = {r.index: r for r in decide(design, Options())}
        decided = time.monotonic() - began
        data = plot_linkage(design.model, output, design.name, decisions=decisions)
    except InputError as exc:
        raise BadInput(str(exc.in_file(design.path) if exc.file is None else exc)) from None
    except OSError as exc:
        raise BadInput(f"{output}: cannot write the PNG: {exc.strerror or exc}") from None
    data.timings = {"claims": decided, **data.timings}
    status = "complete" if data.complete else f"{100 * data.fraction:.1f} % of the driver range"
    verdicts = ", ".join(f"claim {i} {r.verdict.value}" for i, r in sorted(decisions.items()))
    times = ", ".join(f"{k} {v:.2f} s" for k, v in data.timings.items())
    print(f"wrote {printable(output)} ({plural(len(data.branch.pieces), 'certified piece')}, {status}; "
          f"{verdicts}; {times})")
    return EXIT_OK
