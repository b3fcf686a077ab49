"""Certified continuous branches of F(x, t) = 0 over t in [t0, t1], by chained parametric Krawczyk pieces.

Each piece k is (T_k = [t_k, t_{k+1}], X_k, y_k, Y_k) with K(X_k, T_k) inside the interior of X_k: for
every t in T_k there is exactly one root x(t) in X_k, and F'(x(t), t) is non-singular, so x is analytic
on T_k (implicit function theorem). Consecutive pieces follow the same root: the Krawczyk image of
piece k at the point t_{k+1} (which contains x_k(t_{k+1})) lies in X_{k+1}, whose only root at that
t is x_{k+1}(t_{k+1}). The first piece is pinned to the start configuration by a certified root at t0
whose enclosure lies in X_0. Where pieces cannot be made to pass as the step shrinks below the
minimum, the chain stops and the result is UNDECIDED beyond that point, with the interval of t
where the Jacobian is (nearly) singular reported: a dead centre or branch point is never stepped over.

The step (a hint: it shapes the pieces, never their validity) is predicted from the last try. The
candidate box is the hull of the float roots at ta, the midpoint and tb padded by half its spread (and at
least 5/4 of the last piece's Krawczyk image scaled to the step, so that a coordinate the roots leave
constant gets a box as wide as its image), so the Krawczyk image of the first candidate is a fixed
fraction of the box as the step h -> 0 and widens about linearly in h beyond that: the ratio
θ = max_i width(K_i)/width(X_i) of the first test, over the coordinates whose box follows the step (not the
pin, the last piece's image at ta, nor the image shape), is ≈ θ0 + c·h, and the piece passes at once while
θ < 1. The next step aims at θ = THETA_TARGET (θ0 from the secant through the last two pieces, else
THETA_FLOOR), within [h/4, 2h], an exact multiple of h/32; after a failed try the steps stay below
CEILING of it, raised by k·CEILING_GROWTH at the k-th passed piece since (the limit that θ does not see:
coordinates steered by the pin or the shape). When a failure follows another within SHRINK_WITHIN pieces at
a smaller step, the passable step is shrinking (towards a harder stretch or a dead centre): the ceiling is
then at most SHRINK_MARGIN times that ratio of the failed step, and from the second such failure in a row
it also shrinks per piece at the rate the two failures show (_per_piece_rate), for as many pieces as that
rate was measured over; a piece without θ grows the step by 5/4 after a failure (3/2 before any). Every
factor is an exact rational computed from floats in a fixed order, so that the steps, hence the
certificate's bytes, are reproducible. The float roots start from the last piece's secant. Measured on the
linkage catalog: 1213 pieces for 1437 tries (1.18; per file 1.0–1.21, 1.25 for the 12 pieces of
Scott-Russell and 1.24 approaching Peaucellier's dead centre), against 1241 for 1523 (1.23; 1.32 at the
dead centre) without the shrink rules; a fixed ×3/2 on success, ÷2 on failure settles at 37% failed tries
(1.6 tries per piece).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from flint import fmpq

from ..arith.arbfun import float_to_fmpq, to_fmpq
from ..arith.box import Box, _round_dyadic
from ..arith.fpmode import in_round_to_nearest
from ..arith.polynomial import PolySystem, TermList
from ..arith.precision import check_prec
from ..errors import InputError
from .hints import float_systems, floats_to_fmpq_matrix, midpoint_inverse, newton_float, solve_float
from .krawczyk import RootResult, Status, certify_root, krawczyk_image, krawczyk_test
from .progress import tick


class ScalarProgram:
    """Polynomials (term lists) evaluated at ONE float point with CPython floats: powers by repeated
    multiplication, each term its float coefficient times its factors in variable order, the terms summed
    in their order — one IEEE operation at a time, so the bits are those of every CPU (verify/README.md,
    reproducible certificates). A hint evaluator for the small systems of branches and deviation leaves,
    where numpy's per-call overhead (hints.FloatProgram) costs more than the arithmetic."""

    def __init__(self, polys, nnames: int):
        self.nnames = nnames
        self.maxdeg = [0] * nnames
        self.polys = []
        for poly in polys:
            terms = []
            for exps, coeff in zip(poly.exponents, poly.coefficients):
                try:
                    c = float(coeff)
                except OverflowError:
                    c = float("inf") if coeff > 0 else float("-inf")
                factors = tuple((v, int(e)) for v, e in enumerate(exps) if e)
                for v, e in factors:
                    self.maxdeg[v] = max(self.maxdeg[v], e)
                terms.append((c, factors))
            self.polys.append(tuple(terms))

    def __call__(self, x) -> list[float]:
        powers = []
        for v in range(self.nnames):
            row, value, xv = [1.0], 1.0, float(x[v])
            for _ in range(self.maxdeg[v]):
                value = value * xv
                row.append(value)
            powers.append(row)
        out = []
        for terms in self.polys:
            total = 0.0
            for c, factors in terms:
                term = c
                for v, e in factors:
                    term = term * powers[v][e]
                total = total + term
            out.append(total)
        return out


class ScalarSystem:
    """F, its Jacobian and F_t of a one-parameter PolySystem as ScalarPrograms, and Newton on them."""

    def __init__(self, system: PolySystem):
        names = len(system.names)
        self.n = system.nvars
        self.f = ScalarProgram(system.term_lists, names)
        self.j = ScalarProgram(system.jacobian_term_lists, names)
        self.f_t = ScalarProgram([TermList.of(row[0]) for row in system.parameter_jacobian], names)

    def jacobian(self, x, t: float) -> np.ndarray:
        n = self.n
        return np.array(self.j(list(x) + [t]), dtype=np.float64).reshape(n, n)

    def newton(self, x0, t: float, iterations: int = 30, tol: float = 1e-10):
        """(x, converged): float Newton from x0 at t, stopping once a step below ``tol`` relative has been
        applied (quadratic convergence leaves the error at the rounding level) or the steps stall (by
        half) below 1e-8 relative, as hints.newton_float. A hint only."""
        x = [float(v) for v in x0]
        previous = math.inf
        for _ in range(iterations):
            point = x + [t]
            f = self.f(point)
            if not all(map(math.isfinite, f)):
                return np.array(x), False
            step = solve_float(self.jacobian(x, t), f)
            if step is None:
                return np.array(x), False
            size = float(max((abs(v) for v in step), default=0.0))
            scale = 1.0 + max((abs(v) for v in x), default=0.0)
            if not math.isfinite(size):
                return np.array(x), False
            if size <= 1e-8 * scale and size > previous / 2:
                return np.array(x), True
            x = [a - float(b) for a, b in zip(x, step)]
            if size <= tol * scale:
                return np.array(x), True
            previous = size
        return np.array(x), bool(previous <= 1e-8 * (1.0 + max((abs(v) for v in x), default=0.0)))


def scalar_system(system: PolySystem) -> ScalarSystem:
    cached = system.__dict__.get("_scalar_system")
    if cached is None:
        cached = ScalarSystem(system)
        object.__setattr__(system, "_scalar_system", cached)
    return cached


@dataclass(frozen=True)
class BranchPiece:
    """For every t in [t_lo, t_hi], exactly one root of F(., t) lies in ``box`` (parametric Krawczyk)."""

    t_lo: fmpq
    t_hi: fmpq
    box: Box
    point: tuple[fmpq, ...]
    preconditioner: tuple[tuple[fmpq, ...], ...]


@dataclass
class BranchResult:
    """A certified branch over [t0, reached]; ``complete`` when reached == t1.

    ``singularity`` is an interval of t (exact endpoints) where the chain had to stop, or None.
    """

    system: PolySystem
    parameter: str
    t0: fmpq
    t1: fmpq
    start: RootResult
    pieces: list[BranchPiece]
    prec: int
    reason: str | None = None
    singularity: tuple[fmpq, fmpq] | None = None
    seconds: float = 0.0
    tries: int = 0      # pieces tried (passed or not): the work, load-independent

    @property
    def reached(self) -> fmpq:
        return self.pieces[-1].t_hi if self.pieces else self.t0

    @property
    def complete(self) -> bool:
        return bool(self.pieces) and self.reached == self.t1

    def piece_at(self, t: fmpq) -> BranchPiece | None:
        for piece in self.pieces:
            if piece.t_lo <= t <= piece.t_hi:
                return piece
        return None


def _check_system(system: PolySystem, parameter: str) -> None:
    system.require_square("follow_branch")
    if system.parameters != (parameter,):
        raise InputError(
            f"the system must have exactly the one parameter {parameter!r} (fix the others first), "
            f"it has {system.parameters}", field="parameters")


@in_round_to_nearest
def follow_branch(system: PolySystem, parameter: str, t_range: Sequence, start: Sequence,
                  prec: int = 53, max_pieces: int = 100_000, seconds: float = 60.0,
                  min_step_fraction: fmpq = fmpq(1, 2 ** 36)) -> BranchResult:
    """Certify the branch of roots through the root near ``start`` at t0, over [t0, t1].

    ``t_range`` holds exact rationals t0 < t1; ``start`` approximates x(t0). Returns a BranchResult
    whose pieces cover [t0, reached]; stops early (with ``reason`` and ``singularity``) at a singular
    configuration or when a budget runs out.
    """
    _check_system(system, parameter)
    check_prec(prec)
    if len(t_range) != 2:
        raise InputError(f"the range must be a pair [t0, t1], got {t_range!r}", field="range")
    try:
        t0, t1 = (to_fmpq(v) for v in t_range)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"the range must hold two finite exact numbers, got {t_range!r}", field="range") from None
    if not t0 < t1:
        raise InputError(f"the range must be increasing, got [{t0}, {t1}]", field="range")
    began = time.monotonic()
    first = certify_root(system, start, Box((t0,), (t0,)), prec, prec)
    result = BranchResult(system, parameter, t0, t1, first, [], prec)
    if not first.certified:
        result.reason = f"the start configuration is not a regular root: {first.reason}"
        result.singularity = (t0, t0)
        return result
    fs = float_systems(system)
    span = t1 - t0
    min_step = span * min_step_fraction
    step = span / 16
    ta = t0
    xa = np.array([float(v) for v in first.enclosure.midpoint()])
    slope = None   # the last piece's secant dx/dt of the float roots (a hint for the next Newton starts)
    shape = None   # the last piece's Krawczyk image widths per unit of t (a hint for the next box)
    last = None    # (h, θ) of the last passed piece (the secant of θ(h); _step_factor)
    ceiling = None  # CEILING of the last failed step, raised by k·CEILING_GROWTH at the k-th passed piece since
    since = 0
    last_failed = None  # the last failed step
    shrinks = 0         # consecutive failures each at a smaller step than the last, soon after it
    rate, span_of_rate = fmpq(1), 0   # the ceiling's factor per passed piece while the passable step shrinks
    pin = first.enclosure  # encloses the branch's root at ta: the next piece's box must contain it
    while ta < t1:
        tick("branch", ta - t0, span)
        if len(result.pieces) >= max_pieces or time.monotonic() - began > seconds:
            result.reason = "piece budget exhausted" if len(result.pieces) >= max_pieces else "time budget exhausted"
            break
        tb = min(_round_dyadic(ta + step, 40, down=True) if ta + step < t1 else t1, t1)
        if tb <= ta:
            tb = t1 if ta + step >= t1 else ta + step
        result.tries += 1
        piece, xb, theta, image = _try_piece(system, fs, ta, tb, xa, pin, prec, slope, shape)
        if piece is None:
            failed = tb - ta
            # a failure soon after one at a larger step: the passable step is shrinking (towards a harder
            # stretch, a dead centre): the ceiling then shrinks at the rate per piece seen between the two
            rate, span_of_rate, factor = fmpq(1), 0, CEILING
            if last_failed is not None and since <= SHRINK_WITHIN and failed < last_failed:
                shrinks += 1
                factor = min(CEILING, failed / last_failed * SHRINK_MARGIN)
                if shrinks >= 2:   # a steady shrink: the ceiling follows it per piece
                    rate, span_of_rate = _per_piece_rate(failed / last_failed, since + 1), since + 1
            else:
                shrinks = 0
            ceiling, since, last_failed = failed * factor, 0, failed
            # halving near the minimum, so that the chain stops close to a singular configuration
            near = step <= 64 * min_step
            step = step / 2 if near else step * min(_step_factor(theta, float(tb - ta), last), fmpq(1, 2))
            if step < min_step:
                result.reason = f"no certified piece beyond t = {float(ta):.12g} (singular configuration?)"
                result.singularity = (ta, min(ta + 4 * min_step, t1))
                break
            continue
        result.pieces.append(piece)
        image_end = krawczyk_image(system, piece.box, piece.point, piece.preconditioner,
                                   Box((tb,), (tb,)), prec)
        pin = Box.from_arbs(image_end)
        # the next start: the float root at tb found by _try_piece when it lies in the pin (it is then
        # this branch's), else Newton from the pin's midpoint (a hint either way)
        if pin.inflate(fmpq(1, 2)).contains_point([float_to_fmpq(float(v)) for v in xb]):
            x_end = xb
        else:
            x_end, _ = newton_float(system, [float(v) for v in pin.midpoint()], [float(tb)])
            if not np.all(np.isfinite(x_end)):
                x_end = np.array([float(v) for v in pin.midpoint()])
        h = float(tb - ta)
        slope = (x_end - xa) / h
        shape = np.array([float(b - a) for a, b in image.intervals()]) / h
        if not (np.all(np.isfinite(slope)) and np.all(np.isfinite(shape))):
            slope, shape = None, None
        xa = x_end
        factor = (fmpq(3, 2) if ceiling is None else fmpq(5, 4)) if theta is None else \
            _step_factor(theta, float(tb - ta), last)
        last = None if theta is None else (float(tb - ta), theta)
        step = (tb - ta) * factor
        if ceiling is not None:
            since += 1
            # (the shrink rate holds for as many pieces as it was measured over, then the ceiling grows)
            ceiling = ceiling * (rate if since <= span_of_rate else 1) * (1 + since * CEILING_GROWTH)
            step = min(step, max(ceiling, tb - ta))
        step = max(step, min_step)
        ta = tb
    result.seconds = time.monotonic() - began
    return result


THETA_FLOOR = 0.25   # width(K)/width(X) of the first candidate as h -> 0 (module docstring)
THETA_TARGET = 0.85  # the ratio the predicted step aims at (a piece passes at once below 1)
CEILING, CEILING_GROWTH = fmpq(2, 3), fmpq(1, 40)   # after a failed try: the step stays below CEILING of it,
#                                                      raised by k * CEILING_GROWTH at the k-th passed piece since
SHRINK_MARGIN = fmpq(9, 10)   # after a shrinking failure the ceiling is at most this times the shrink ratio
SHRINK_WITHIN = 4   # a failure at most this many passed pieces after the last one, at a smaller step: the
#                     passable step is taken to shrink geometrically (_per_piece_rate)


def _per_piece_rate(shrink: fmpq, pieces: int) -> fmpq:
    """The largest multiple r of 1/64 in [1/2, 1] with r**pieces <= shrink (1/2 if none): the per-piece factor
    of a step limit that fell by ``shrink`` over ``pieces`` pieces (exact rationals: reproducible steps)."""
    k = 64
    while k > 32 and fmpq(k, 64) ** pieces > shrink:
        k -= 1
    return fmpq(k, 64)


def _step_factor(theta: float | None, h: float, last=None) -> fmpq:
    """The next step over this one (h), predicted from the first test's ratio θ (module docstring): an
    exact multiple of 1/32 in [1/4, 2]; 1/2 when θ is unknown (no finite image, or the box follows the pin
    rather than the step; a passed piece then grows the step by 3/2, as without prediction). θ(h) is taken
    linear, θ0 + c·h: through (h, θ) and the last passed piece's ``last`` = (h', θ') when the two steps
    differ by more than 10% and the secant is increasing, else with θ0 = THETA_FLOOR."""
    if theta is None or not theta == theta:
        return fmpq(1, 2)
    floor = THETA_FLOOR
    if last is not None and not 0.9 * h <= last[0] <= 1.1 * h:
        c = (theta - last[1]) / (h - last[0])
        if c > 0:
            floor = min(max(theta - c * h, 0.0), 0.8)
    if theta <= floor + (THETA_TARGET - floor) / 2:
        return fmpq(2)
    g = (THETA_TARGET - floor) / (theta - floor)
    return fmpq(min(max(int(g * 32), 8), 64), 32)


def _ratio(image: Box, box: Box, coordinates) -> float:
    """max over ``coordinates`` of width(image_i) / width(box_i), in floats (a hint; IEEE division of
    exactly rounded widths)."""
    out = 0.0
    ints, bints = image.intervals(), box.intervals()
    for i in coordinates:
        (a, b), (c, d) = ints[i], bints[i]
        w = float(d - c)
        out = max(out, float(b - a) / w if w > 0 else float("inf"))
    return out


def _try_piece(system, fs, ta: fmpq, tb: fmpq, xa: np.ndarray, pin: Box, prec: int, slope=None, shape=None):
    """(One parametric Krawczyk piece over [ta, tb] that contains ``pin`` (the root at ta), the float
    root at tb, θ of the first test, the last Krawczyk image) — (None, None, θ or None, None) when no
    piece passes. ``slope``: a predicted dx/dt at ta (Newton starts from the tangent line); ``shape``: the
    last piece's image widths per unit of t (the box is at least 5/4 of the predicted image: a
    coordinate that the roots leave constant still gets a box as wide as its image)."""
    tm = (ta + tb) / 2
    fm, fb = float(tm), float(tb)
    ss = scalar_system(system)
    guess_m = xa if slope is None else xa + slope * (fm - float(ta))
    xm, ok_m = ss.newton(guess_m, fm)
    if not ok_m and slope is not None:
        xm, ok_m = ss.newton(xa, fm)
    guess_b = xm if slope is None else xm + (xm - xa) * ((fb - fm) / (fm - float(ta)))
    xb, ok_b = ss.newton(guess_b if ok_m else xa, fb)
    if not (ok_m and ok_b):
        return None, None, None, None
    inv = midpoint_inverse(ss.jacobian(xm, fm))
    if inv is None:
        return None, None, None, None
    y = tuple(_round_dyadic(float_to_fmpq(float(v)), 53, down=True) for v in xm)
    precond = floats_to_fmpq_matrix(inv)
    tbox = Box((ta,), (tb,))
    # the box: hull of the three approximations and the pin, inflated
    lo = np.minimum(np.minimum(xa, xm), xb)
    hi = np.maximum(np.maximum(xa, xm), xb)
    spread = hi - lo
    pad = 0.5 * spread + 1e-12 * (1 + np.abs(xm))
    shaped = np.zeros(len(pad), dtype=bool)
    if shape is not None:
        floor = shape * (0.625 * float(tb - ta)) - 0.5 * spread
        shaped = floor > pad
        pad = np.maximum(pad, floor)
    own = Box(tuple(float_to_fmpq(float(v)) for v in lo - pad), tuple(float_to_fmpq(float(v)) for v in hi + pad))
    candidate = own.hull(pin)
    # θ predicts the step only where the box follows the step, not the pin (the last piece's image at ta)
    # (nor the last image's shape, which makes θ about 4/5 whatever the step)
    steered = [i for i, ((a, b), (c, d)) in enumerate(zip(own.intervals(), pin.intervals()))
               if b - a >= 2 * (d - c) and not shaped[i]]
    theta = None
    for rounds in range(4):
        candidate = candidate.round_out(prec + 8)
        if not candidate.contains_point(y):
            return None, None, theta, None
        outcome = krawczyk_test(system, candidate, y, precond, tbox, prec)
        if theta is None and outcome.image is not None and steered:
            theta = _ratio(outcome.image, candidate, steered)
        if outcome.status is Status.CERTIFIED:
            if candidate.contains(pin):
                if rounds and theta is not None:   # passed after epsilon-inflation: no room to grow
                    theta = max(theta, THETA_TARGET)
                return BranchPiece(ta, tb, candidate, y, tuple(tuple(r) for r in precond)), xb, theta, \
                    outcome.image
            return None, None, theta, None
        if outcome.image is None:
            return None, None, theta, None
        # epsilon-inflation towards the image
        grown = candidate.hull(outcome.image)
        candidate = grown.inflate(fmpq(1, 4))
    return None, None, theta, None
