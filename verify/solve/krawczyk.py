"""Krawczyk existence-and-uniqueness test, epsilon-inflation from a Newton-polished hint, precision ladder.

For a square system F and a box X, a point y in X and any real matrix Y (the preconditioner),

    K(X) = y - Y F(y) + (I - Y F'(X)) (X - y)

contains every root of F in X (mean-value theorem). If K(X) lies in the interior of X, then F has
exactly one root in X (Krawczyk 1969; Moore 1977); if K(X) misses X in some component, X holds no
root. With parameters p ranging over a box P, F(y, P) and F'(X, P) enclose all p at once and the same
conclusions hold for every p in P (the parametric Krawczyk test). Floats only choose y, Y and X; the
test itself is done in Arb ball arithmetic, so a CERTIFIED result is rigorous. A singular root can
never pass (I - Y F'(X) cannot be contracting around it): it comes back UNDECIDED.

The float path (53 bits, no parameter box). :func:`certify_root` and :func:`certify_roots` first run
the same algorithm on the system compiled into array programs (verify/arith/compiled_np.py): Newton
with one fixed reproducible inverse (chord steps; the inverse is renewed at the root when the steps
contract slowly), epsilon-inflation and tightening, each Krawczyk image computed in float64
midpoint-radius arithmetic whose radii provably cover every rounding error in round-to-nearest (the
bounds (B1)-(B5) of that module) -- so a CERTIFIED from it is as rigorous as Arb's. What is recorded
is what the checker re-verifies: the float point y (exact), the float preconditioner (exact), the
box of float endpoints and prec = 53. The checker recomputes K(X) in mpmath intervals at 53 bits
(the same natural interval extension, rounded outward per operation); a box is recorded only when
K(X) clears its boundary by a quarter of K's radius and 2^-46 (|y| + 1), far above any difference in
rounding between the two, and otherwise after the Arb test confirms it. Whatever the float path
cannot decide goes through the Arb precision ladder as before. :func:`krawczyk_test_batch` tests many
boxes at once (for branch-and-prune and the search); :func:`krawczyk_test` and :func:`krawczyk_image`
stay Arb (their images feed callers' certificates).

Array speed (issue 11). One root takes :func:`_certify_float_one` (the batch's arithmetic step for
step, scalar bookkeeping, decisions on Python floats -- comparisons, maxima and equalities of floats
are exact, and a Python float operation is the same IEEE operation as numpy's); many roots take
:func:`_inflate_and_tighten_batch` (the same steps vectorised over the roots, no Python loop per
root). Either way a root's bits do not depend on the batch (tests compare them). A float-path
CERTIFIED result keeps its box, enclosure, point and preconditioner as the float arrays they are
exactly and builds the rationals on first access (:class:`_FloatRootResult`): the same values.
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from flint import arb, arb_mat, fmpq

from ..arith.arbfun import arb_endpoints, float_down, float_to_fmpq, float_up, to_fmpq
from ..arith.box import Box
from ..arith.fpmode import in_round_to_nearest
from ..arith.polynomial import PolySystem
from ..arith.precision import DEFAULT_MAX_PREC, check_prec, precision_ladder, workprec
from ..errors import BoxError, InputError
from .hints import (
    arb_midpoint_inverse,
    inverse_float,
    floats_to_fmpq_matrix,
    matvec_float,
    midpoint_inverse,
    newton_float,
    newton_midpoint,
)


class Status(str, enum.Enum):
    """Outcome of a test on a box: a unique root, provably no root, or undecided."""

    CERTIFIED = "CERTIFIED"
    EXCLUDED = "EXCLUDED"
    UNDECIDED = "UNDECIDED"


@dataclass(frozen=True)
class KrawczykOutcome:
    """One Krawczyk test: its status, the image K(X) as exact boxes, and K(X) ∩ X when it is not empty."""

    status: Status
    image: Box | None          # exact box containing the Krawczyk image (None if not finite)
    contracted: Box | None     # image ∩ X (None if empty or not finite)


@dataclass(frozen=True)
class RootResult:
    """A certified root: F has exactly one root in ``box``, and it lies in ``enclosure``.

    ``point``, ``preconditioner``, ``prec`` and ``parameters`` are the data that re-check the test
    (preconditioner entries are exact: rationals, or floats standing for their exact dyadic values).
    For UNDECIDED, ``reason`` says why (and box/enclosure are None).
    """

    status: Status
    box: Box | None
    enclosure: Box | None
    point: tuple[fmpq, ...] | None
    preconditioner: tuple[tuple, ...] | None
    prec: int
    parameters: Box | None = None
    reason: str | None = None

    @property
    def certified(self) -> bool:
        return self.status is Status.CERTIFIED


# the operator ------------------------------------------------------------------------------------
def _parameter_balls(system: PolySystem, parameters: Box | None) -> list[arb]:
    if system.nparams == 0:
        if parameters is not None and parameters.dim:
            raise InputError("the system has no parameters, but a parameter box was given", field="parameters")
        return []
    if parameters is None or parameters.dim != system.nparams:
        raise InputError(
            f"the system has parameters {system.parameters}; give a box of {system.nparams} intervals",
            field="parameters",
        )
    return parameters.to_arbs()


def preconditioner_matrix(preconditioner, n: int) -> arb_mat:
    """The preconditioner as an exact ``arb_mat`` (from nested rationals, a float array or an arb_mat).

    Floats and dyadic rationals convert exactly, so the matrix the test uses is the one recorded.
    Build it once per root and pass it to :func:`krawczyk_image` to save the conversion.
    """
    if isinstance(preconditioner, arb_mat):
        if preconditioner.nrows() != n or preconditioner.ncols() != n:
            raise InputError(f"the preconditioner must be {n} x {n}", field="preconditioner")
        return preconditioner
    rows = preconditioner.tolist() if isinstance(preconditioner, np.ndarray) else preconditioner
    if len(rows) != n or any(len(row) != n for row in rows):
        raise InputError(f"the preconditioner must be {n} x {n}", field="preconditioner")
    try:  # a finite float converts to arb exactly; anything else through an exact rational
        return arb_mat(n, n, [arb(v) if type(v) is float and math.isfinite(v) else arb(to_fmpq(v))
                              for row in rows for v in row])
    except TypeError:
        raise InputError("preconditioner entries must be exact rationals or finite floats, got "
                         f"{[v for row in rows for v in row if not _is_exact(v)][:1]}",
                         field="preconditioner") from None


def _is_exact(v) -> bool:
    try:
        to_fmpq(v)
        return True
    except TypeError:
        return False


def krawczyk_image(system: PolySystem, box: Box, point: Sequence[fmpq], preconditioner,
                   parameters: Box | None, prec: int) -> list[arb]:
    """Balls enclosing the Krawczyk image K(X) (for all parameters in ``parameters``) at ``prec`` bits.

    ``preconditioner``: nested rationals, or the ``arb_mat`` of :func:`preconditioner_matrix`.
    """
    system.require_square("the Krawczyk test")
    n = system.nvars
    y = [to_fmpq(v) for v in point]
    with workprec(prec):
        pballs = _parameter_balls(system, parameters)
        if parameters is None or all(a == b for a, b in zip(parameters.lo, parameters.hi)):
            fy = [arb(v) for v in system.evaluate_exact(y, list(parameters.lo) if parameters else [])]
        else:   # natural ∩ mean-value form in the parameters about the box's exact midpoint
            fy = system.evaluate_parameter_centred(y, pballs, parameters.midpoint())
        xb = box.to_arbs()
        jac = system.jacobian_arb(xb + pballs)
        ymat = preconditioner_matrix(preconditioner, n)
        yb = [arb(v) for v in y]
        ycol = arb_mat(n, 1, yb)
        shift = arb_mat(n, 1, [xb[i] - yb[i] for i in range(n)])
        image = ycol - ymat * arb_mat(n, 1, fy) + (_identity(n) - ymat * jac) * shift
        return [image[i, 0] for i in range(n)]


@functools.lru_cache(maxsize=64)
def _identity(n: int) -> arb_mat:
    return arb_mat(n, n, [1 if i == j else 0 for i in range(n) for j in range(n)])


def krawczyk_test(system: PolySystem, box: Box, point: Sequence[fmpq],
                  preconditioner: Sequence[Sequence[fmpq]], parameters: Box | None = None,
                  prec: int = 53) -> KrawczykOutcome:
    """CERTIFIED if K(X) ⊂ interior(X) (exactly one root), EXCLUDED if K(X) ∩ X = ∅ (no root), else UNDECIDED."""
    if not box.contains_point(point):
        raise InputError("the Krawczyk point must lie in the box", field="point")
    balls = krawczyk_image(system, box, point, preconditioner, parameters, prec)
    if not all(b.is_finite() for b in balls):
        return KrawczykOutcome(Status.UNDECIDED, None, None)
    image = Box.from_arbs(balls)
    if box.contains_interior(image):
        return KrawczykOutcome(Status.CERTIFIED, image, image)
    contracted = image.intersection(box)
    if contracted is None:
        return KrawczykOutcome(Status.EXCLUDED, image, None)
    return KrawczykOutcome(Status.UNDECIDED, image, contracted)


# preconditioners -------------------------------------------------------------------------------
def float_preconditioner(system: PolySystem, box: Box, parameters: Box | None = None):
    """The float inverse of the Jacobian at the box midpoint, as exact dyadics (None if singular)."""
    mid = [float(v) for v in box.midpoint()]
    pmid = [float(v) for v in parameters.midpoint()] if parameters is not None and parameters.dim else []
    from .hints import float_systems

    jac = float_systems(system).jacobian(np.array(mid), np.array(pmid))
    inv = midpoint_inverse(jac)
    return None if inv is None else floats_to_fmpq_matrix(inv)


def _preconditioner_at(system, point, pmid, prec):
    """Approximate inverse of F'(point): float for 53 bits, Arb midpoints above."""
    if prec <= 53:
        from .hints import float_systems

        jac = float_systems(system).jacobian(np.array([float(v) for v in point]),
                                             np.array([float(v) for v in pmid]))
        return midpoint_inverse(jac)
    with workprec(prec):
        jac = system.jacobian_arb([arb(v) for v in point] + [arb(v) for v in pmid])
    return arb_midpoint_inverse(jac, prec)


# certification from an approximate root ---------------------------------------------------------
def _finite_floats(values: Sequence, n: int) -> list[float] | None:
    """``values`` as floats when they are n finite floats already (the common hint), else None."""
    if len(values) != n or not all(isinstance(v, float) for v in values):
        return None
    out = [float(v) for v in values]
    return out if all(map(math.isfinite, out)) else None


def _validate_point(values: Sequence, n: int, field: str) -> list:
    if len(values) != n:
        raise InputError(f"expected {n} coordinates, got {len(values)}", field=field)
    out = []
    for i, v in enumerate(values):
        if isinstance(v, float) or isinstance(v, np.floating):
            if not np.isfinite(v):
                raise InputError(f"coordinate {i} is not finite: {v!r}", field=field)
            out.append(float_to_fmpq(float(v)))
        else:
            try:
                out.append(to_fmpq(v))
            except TypeError:
                raise InputError(f"coordinate {i} is not a number: {v!r}", field=field) from None
    return out


@in_round_to_nearest
def certify_root(system: PolySystem, approx: Sequence, parameters: Box | None = None, prec: int = 53,
                 max_prec: int = DEFAULT_MAX_PREC, inflations: int = 10) -> RootResult:
    """Certify a unique root near ``approx`` (floats or rationals), climbing the precision ladder.

    Newton-polishes the hint (floats at 53 bits, Arb midpoints above), builds a small box around it by
    epsilon-inflation and runs the Krawczyk test; on failure retries at twice the precision up to
    ``max_prec``. CERTIFIED means: exactly one root in ``box`` (for every parameter value in
    ``parameters``), and it lies in ``enclosure``. A singular or ill-conditioned root beyond the cap
    comes back UNDECIDED with the reason.
    """
    system.require_square("certify_root")
    check_prec(prec)
    check_prec(max_prec, "max_prec")
    floats = _finite_floats(approx, system.nvars)
    start = _validate_point(approx, system.nvars, "approx") if floats is None else None
    _parameter_balls(system, parameters)  # raises InputError when the box does not fit the parameters
    if _FLOAT_PATH and prec == FLOAT_PREC and _point_parameters(parameters):
        fast = _certify_float_one(system, floats if floats is not None else start, parameters, inflations)
        if fast is not None:
            return fast
    if start is None:
        start = _validate_point(approx, system.nvars, "approx")
    pmid = list(parameters.midpoint()) if parameters is not None and parameters.dim else []
    last_reason = "no precision tried"
    hint = start
    for p in precision_ladder(prec, max(prec, max_prec)):
        if p <= 53:
            x, ok = newton_float(system, [float(v) for v in hint], [float(v) for v in pmid])
            y = [float_to_fmpq(float(v)) for v in x] if np.all(np.isfinite(x)) else hint
        else:
            y = newton_midpoint(system, hint, pmid, p)
        hint = y
        precond = _preconditioner_at(system, y, pmid, p)
        if precond is None:
            last_reason = f"singular Jacobian at the approximate root ({p} bits)"
            continue
        result = _inflate_and_test(system, y, precond, parameters, p, inflations)
        if result is not None:
            return result
        last_reason = f"Krawczyk test failed at {p} bits (singular or ill-conditioned root?)"
    return RootResult(Status.UNDECIDED, None, None, None, None, max_prec, parameters, last_reason)


def _inflate_and_test(system, y, precond, parameters, prec, inflations) -> RootResult | None:
    """Epsilon-inflation: X = y ± r with r from the Newton correction, grown towards K(X) until it passes."""
    n = system.nvars
    ymat = preconditioner_matrix(precond, n)
    # the first radius (a hint): a few times the Newton correction |Y F(y)|, with a floor relative to |y|
    floor_scale = fmpq(1, 2 ** max(prec - 12, 1))
    rad = [max(4 * mag, floor_scale * (abs(y[i]) + 1)) for i, mag in enumerate(_newton_correction(
        system, y, precond, ymat, parameters, prec))]
    # inflation never goes beyond a box of the size of the point itself: a test that keeps failing
    # there is ill-conditioned or singular (and huge boxes only cost time and memory)
    cap = [max(fmpq(1, 2 ** 10) * (abs(y[i]) + 1), 2 ** 20 * rad[i]) for i in range(n)]
    for _ in range(inflations):
        if any(r > c for r, c in zip(rad, cap)):
            return None
        box = _box_around(y, rad, prec)
        outcome = krawczyk_test(system, box, y, ymat, parameters, prec)
        if outcome.status is Status.CERTIFIED:
            return _finish(system, box, outcome, y, precond, ymat, parameters, prec)
        if outcome.image is None:
            rad = [r * 16 for r in rad]
            continue
        # next radius: the image's distance from y, grown by half, plus the floor
        for i in range(n):
            dist = max(abs(outcome.image.lo[i] - y[i]), abs(outcome.image.hi[i] - y[i]))
            rad[i] = max(rad[i] * 2, dist * fmpq(3, 2) + floor_scale * (abs(y[i]) + 1))
    return None


def _newton_correction(system, y, precond, ymat, parameters, prec) -> list[fmpq]:
    """|Y F(y, P)| componentwise, a hint for the inflation radius: floats at 53 bits with point
    parameters; else Arb, so that the spread of the roots over a parameter box P widens the radius."""
    n = system.nvars
    point_parameters = parameters is None or all(a == b for a, b in zip(parameters.lo, parameters.hi))
    if prec <= 53 and isinstance(precond, np.ndarray) and point_parameters:
        from .hints import float_systems

        pmid = [float(v) for v in parameters.midpoint()] if parameters is not None and parameters.dim else []
        with np.errstate(all="ignore"):
            corr = np.abs(matvec_float(precond, float_systems(system).residual(np.array([float(v) for v in y]),
                                                                                np.array(pmid))))
        if np.all(np.isfinite(corr)):
            return [fmpq(*float(c).as_integer_ratio()) for c in corr]
    with workprec(prec):
        fy = system.evaluate_arb([arb(v) for v in y] + _parameter_balls(system, parameters))
        corr = ymat * arb_mat(n, 1, fy)
    return [max(abs(e) for e in arb_endpoints(corr[i, 0])) if corr[i, 0].is_finite() else fmpq(1)
            for i in range(n)]


def _finish(system, box, outcome, y, precond, ymat, parameters, prec) -> RootResult:
    """Tighten X <- K(X) while that still gains (each step re-tested), and enclose the root by K(X).

    The returned ``box`` passed the test; ``enclosure`` is K(box) widened by a margin for the
    checker's rounding, so "every root of box lies in K(box) ⊂ enclosure" needs no further test.
    """
    near_rounding = fmpq(1, 2 ** max(prec - 16, 1))
    current, tight = box, outcome.image
    for _ in range(3):
        if all(w <= near_rounding * (abs(c) + 1) for w, c in zip(tight.widths(), tight.midpoint())):
            break
        candidate = widen_within(tight, current, prec)
        if candidate is None or candidate == current or not candidate.contains_point(y):
            break
        again = krawczyk_test(system, candidate, y, ymat, parameters, prec)
        if again.status is not Status.CERTIFIED:
            break
        gained = again.image.width() * 2 < tight.width()
        current, tight = candidate, again.image
        if not gained:
            break
    enclosure = widen_within(tight, current, prec)
    return RootResult(Status.CERTIFIED, current, enclosure, tuple(y), _exact_rows(precond), prec, parameters)


def _exact_rows(precond) -> tuple[tuple, ...]:
    """Rows of exact numbers: Python floats (exact dyadics, converted when a certificate is written)."""
    if isinstance(precond, np.ndarray):
        return tuple(map(tuple, precond.tolist()))
    return tuple(tuple(row) for row in precond)


def _box_around(y, rad, prec: int) -> Box:
    """A box containing [y - rad, y + rad] with short dyadic endpoints (float ends at <= 53 bits)."""
    if prec <= 53:
        try:
            lo = tuple(fmpq(*math.nextafter(float_down(c) - float_up(r), -math.inf).as_integer_ratio())
                       for c, r in zip(y, rad))
            hi = tuple(fmpq(*math.nextafter(float_up(c) + float_up(r), math.inf).as_integer_ratio())
                       for c, r in zip(y, rad))
            return Box(lo, hi)
        except (OverflowError, ValueError):  # beyond the float range: the exact path below
            pass
    return Box(tuple(c - r for c, r in zip(y, rad)), tuple(c + r for c, r in zip(y, rad))).round_out(prec + 8)


def widen_within(image: Box, outer: Box, prec: int) -> Box:
    """``image`` widened by 1/16 of its width plus a few ulps, clipped to ``outer`` (still contains the root)."""
    if prec <= 53:
        try:
            return _widen_within_float(image, outer, prec)
        except (OverflowError, ValueError):
            pass
    ulps = fmpq(1, 2 ** max(prec - 4, 1))
    lo = tuple(max(a - (b - a) / 16 - ulps * (abs(a) + 1), o) for a, b, o in zip(image.lo, image.hi, outer.lo))
    hi = tuple(min(b + (b - a) / 16 + ulps * (abs(b) + 1), o) for a, b, o in zip(image.lo, image.hi, outer.hi))
    return Box(lo, hi).round_out(prec + 8).intersection(outer)


def _widen_within_float(image: Box, outer: Box, prec: int) -> Box | None:
    """widen_within with float endpoints, each rounded outward (at most 53-bit endpoints anyway)."""
    ulps = 2.0 ** -max(prec - 4, 1)
    lo, hi = [], []
    for a, b, o_lo, o_hi in zip(image.lo, image.hi, outer.lo, outer.hi):
        fa, fb = float_down(a), float_up(b)
        pad = math.nextafter((fb - fa) / 16 + ulps * (max(abs(fa), abs(fb)) + 1), math.inf)
        lo.append(max(fmpq(*math.nextafter(fa - pad, -math.inf).as_integer_ratio()), o_lo))
        hi.append(min(fmpq(*math.nextafter(fb + pad, math.inf).as_integer_ratio()), o_hi))
    if any(x > z for x, z in zip(lo, hi)):
        return None
    return Box._trusted(tuple(lo), tuple(hi))


def certify_box(system: PolySystem, box: Box, parameters: Box | None = None, prec: int = 53,
                point: Sequence[fmpq] | None = None) -> KrawczykOutcome:
    """One Krawczyk test on ``box`` with y = its midpoint (or ``point``) and the float midpoint inverse."""
    system.require_square("certify_box")
    if box.dim != system.nvars:
        raise BoxError(f"box has {box.dim} components, the system {system.nvars} unknowns", field="box")
    y = list(point) if point is not None else list(box.dyadic_midpoint())
    precond = float_preconditioner(system, box, parameters)
    if precond is None:
        return KrawczykOutcome(Status.UNDECIDED, None, None)
    return krawczyk_test(system, box, y, precond, parameters, prec)


# the float path: compiled array programs, many roots or boxes at once ----------------------------
_FLOAT_PATH = True   # False: every root goes through the Arb ladder (tests compare both)
FLOAT_PREC = 53   # what a float-path certificate records: the checker re-verifies it at 53 bits

# A float-certified box is recorded only when K(X) clears the box's boundary by a margin far above any
# difference between this engine's rounding and the checker's (mpmath intervals at 53 bits, which round
# each operation outward by at most one ulp and use the same natural interval extension): at least a
# quarter of K's radius and 2^-46 (|y| + 1) in every component. A thinner margin is confirmed with the
# Arb test (krawczyk_test) before recording, and the Arb path takes over when that fails.
_MARGIN_OF_RADIUS = 0.25
_CONTRACTION = 2.0 ** -16   # chord Newton slower than this: the preconditioner is renewed at the root
_MARGIN_ABS = 2.0 ** -46


def _point_parameters(parameters: Box | None) -> bool:
    return parameters is None or all(a == b for a, b in zip(parameters.lo, parameters.hi))


def _parameter_floats(system: PolySystem, parameters: Box | None) -> tuple[np.ndarray, np.ndarray]:
    """Midpoint-radius floats <pm, pr> enclosing a point parameter vector (exactly, pr = 0, when it
    is a float vector)."""
    from ..arith.compiled_np import _bracket, _fraction

    if system.nparams == 0:
        return np.zeros(0), np.zeros(0)
    pairs = [_bracket(_fraction(v)) for v in parameters.lo]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


_GAUSS_JORDAN_FROM = 8   # from this size on the numpy Gauss-Jordan inverse is faster than flint's


def _inverse(jac):
    """A reproducible approximate inverse (a hint): flint's approximate solve for small matrices,
    the elementwise Gauss-Jordan of compiled_np from n = 8 on."""
    inv, ok = _inverses(jac[None])
    return inv[0] if ok[0] else None


def _inverses(jacs):
    """:func:`_inverse` of a stack (m, n, n): (inverses, ok), each as it would be alone."""
    from ..arith.compiled_np import inverse_gauss_jordan_batch

    m, n = jacs.shape[0], jacs.shape[1]
    finite = np.isfinite(jacs.reshape(m, -1)).all(axis=1)
    if n >= _GAUSS_JORDAN_FROM:
        inv, ok = inverse_gauss_jordan_batch(np.where(finite[:, None, None], jacs, 0.0))
        return inv, ok & finite
    inv = np.zeros(jacs.shape)
    ok = np.zeros(m, dtype=bool)
    for b in np.flatnonzero(finite):
        one = inverse_float(jacs[b])
        if one is not None:
            inv[b], ok[b] = one, True
    return inv, ok


def _chord_newton(cs, x, pm, y_inv, iterations: int = 8):
    """One root's :func:`_chord_batch` (a hint): (x, step hint, converged, contraction)."""
    xs, steps, ok, contraction = _chord_batch(cs, np.asarray(x, dtype=np.float64)[None], pm, y_inv[None],
                                              iterations)
    return xs[0], steps[0], bool(ok[0]), float(contraction[0])


def _absmax(values: list) -> float:
    """max |v| of a list of floats, NaN when one is NaN (as numpy's max): exact, no rounding
    (the sum of the |v| >= 0 is NaN exactly when one of them is: inf + inf is inf)."""
    a = list(map(abs, values))
    total = sum(a)
    return max(a) if total == total else math.nan


def _chord_one(cs, x, pm, y_inv, iterations, first_residual=None):
    """:func:`_chord_batch` for one root: the same arithmetic (the same residuals, matvecs and
    subtractions; maxima and comparisons of floats are exact, so taking them in Python changes no
    decision), scalar bookkeeping. The caller holds ``np.errstate(all="ignore")``;
    ``first_residual``: F(x) when the caller has it already (the same bits)."""
    from ..arith.compiled_np import matvec

    n = cs.nvars
    xp = np.empty((1, cs.nnames))
    xp[0, n:] = pm
    previous = math.inf
    contraction = 0.0
    step = np.zeros(n)
    residual = cs.residual_unchecked
    for it in range(iterations):
        if it == 0 and first_residual is not None:
            fx = first_residual
        else:
            xp[0, :n] = x
            fx = residual(xp)[0]
        step = matvec(y_inv, fx)
        size = _absmax(step.tolist())
        scale = 1.0 + _absmax(x.tolist())
        if not math.isfinite(size):
            return x, step, False, contraction
        if size > 1e-12 * scale and 0 < previous < math.inf:
            contraction = max(contraction, size / previous)
        if size <= 1e-15 * scale or (size <= 1e-8 * scale and size > previous / 2):
            return x, step, True, contraction
        x = x - step
        if previous < math.inf and size * size <= 1e-17 * scale * previous:
            return x, step * (size / previous), True, contraction
        previous = size
    return x, step, bool(previous <= 1e-8 * (1.0 + _absmax(x.tolist()))), contraction


def _chord_batch(cs, x, pm, y_inv, iterations: int = 8):
    """x <- x - Y F(x) with a fixed approximate inverse Y per root, for a stack of roots (m, n) --
    hints, reproducible: the compiled residual and fixed-order matvecs, each root's arithmetic the
    same whatever the stack. Per root: stop when the step is below 1e-15 |x| (converged), when it
    stops halving below 1e-8 |x| (the noise floor), or when the next step is predicted below
    1e-17 |x| (step^2 / previous step; not evaluated). Returns (x, a hint of the step at x,
    converged, contraction: the largest ratio of successive steps above the noise, ~||I - Y J||)."""
    from ..arith.compiled_np import matvec_batch

    m, n = x.shape
    if m == 1:
        with np.errstate(all="ignore"):
            xs, step, ok, contraction = _chord_one(cs, x[0], pm, y_inv[0], iterations)
        return xs[None], step[None], np.array([ok]), np.array([contraction])
    x = x.copy()
    steps = np.zeros((m, n))
    previous = np.full(m, np.inf)
    contraction = np.zeros(m)
    done = np.zeros(m, dtype=bool)
    ok = np.zeros(m, dtype=bool)
    xp = np.empty((m, cs.nnames))
    xp[:, n:] = pm
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            act = np.flatnonzero(~done)
            if not act.size:
                break
            xp[act, :n] = x[act]
            step = matvec_batch(y_inv[act], cs.residual(xp[act]))
            size = np.abs(step).max(axis=1)
            scale = 1.0 + np.abs(x[act]).max(axis=1)
            prev = previous[act]
            bad = ~np.isfinite(size)
            noisy = (size > 1e-12 * scale) & (prev > 0) & (prev < np.inf) & ~bad
            contraction[act] = np.where(noisy, np.maximum(contraction[act], size / prev), contraction[act])
            stop = ~bad & ((size <= 1e-15 * scale) | ((size <= 1e-8 * scale) & (size > prev / 2)))
            move = ~bad & ~stop
            steps[act] = step
            x[act[move]] = x[act[move]] - step[move]
            predicted = move & (prev < np.inf) & (size * size <= 1e-17 * scale * prev)
            if predicted.any():
                steps[act[predicted]] = step[predicted] * (size[predicted] / prev[predicted])[:, None]
            ok[act[stop | predicted]] = True
            done[act[bad | stop | predicted]] = True
            previous[act] = size
        rest = ~done
        if rest.any():
            ok[rest] = previous[rest] <= 1e-8 * (1.0 + np.abs(x[rest]).max(axis=1))
    return x, steps, ok, contraction


def _float_box(y, rad):
    """Float box [lo, hi] around y (lo <= y - rad, hi >= y + rad) and rho >= max(y - lo, hi - y)."""
    lo = np.nextafter(np.subtract(y, rad), -np.inf)
    hi = np.nextafter(np.add(y, rad), np.inf)
    rho = np.nextafter(np.maximum(np.subtract(y, lo), np.subtract(hi, y)), np.inf)
    return lo, hi, rho


def _float_widen_within(klo, khi, olo, ohi, prec: int = FLOAT_PREC):
    """:func:`_widen_within_float` on float arrays (outward steps); None when it comes out empty."""
    ulps = 2.0 ** -max(prec - 4, 1)
    pad = np.nextafter(np.subtract(khi, klo) / 16 + ulps * (np.maximum(np.abs(klo), np.abs(khi)) + 1), np.inf)
    lo = np.maximum(np.nextafter(np.subtract(klo, pad), -np.inf), olo)
    hi = np.minimum(np.nextafter(np.add(khi, pad), np.inf), ohi)
    if np.any(lo > hi) or not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        return None
    return lo, hi


def _exact_box(lo, hi) -> Box:
    return Box._trusted(_exact_point(lo), _exact_point(hi))


_POWERS: dict = {}


def _exact_point(v) -> tuple[fmpq, ...]:
    """The exact values of a float array, as rationals: v = m 2^(e - 53) with m = frexp's fraction
    times 2^53, an integer (|m| < 2^53; frexp and the scaling by 2^53 are exact bit operations, also
    for subnormals), times the cached rational 2^(e - 53) -- one flint product per value instead of
    a constructor call and Python's as_integer_ratio (the same rationals)."""
    frac, expo = np.frexp(v)
    if not np.isfinite(frac).all():
        raise ValueError("a non-finite float has no exact rational value")
    mant = np.ldexp(frac, 53).astype(np.int64).tolist()
    powers = _POWERS
    out = []
    for m, k in zip(mant, (53 - expo).tolist()):
        scale = powers.get(k)
        if scale is None:
            scale = powers[k] = fmpq(1, 1 << k) if k >= 0 else fmpq(1 << -k)
        out.append(scale * m)
    return tuple(out)


_UNSET = object()


def _lazy_field(name: str, build):
    """A RootResult field built from the float data on first access (and settable, so that the
    dataclass's own __init__ and dataclasses.replace work on the subclass)."""
    key = "_" + name

    def get(self):
        d = self.__dict__
        value = d.get(key, _UNSET)
        if value is _UNSET:
            value = d[key] = build(d["_floats"])
        return value

    def put(self, value):
        self.__dict__[key] = value

    return property(get, put, doc=f"the exact {name} (built from its floats on first access)")


class _FloatRootResult(RootResult):
    """A CERTIFIED result of the float path that keeps its box, enclosure, point and preconditioner
    as the float arrays they are exactly and builds the exact rationals on first access: the same
    values, equal and hashing as the eager fields; the conversion (about 5n rationals, ~1 us each)
    is paid only by a caller that reads them (a certificate does; a screen that wants the verdict
    does not)."""

    box = _lazy_field("box", lambda f: _exact_box(f[1], f[2]))
    enclosure = _lazy_field("enclosure", lambda f: _exact_box(f[3], f[4]))
    point = _lazy_field("point", lambda f: _exact_point(f[0]))
    preconditioner = _lazy_field("preconditioner", lambda f: _exact_rows(f[5]))

    @classmethod
    def _make(cls, y, lo, hi, elo, ehi, inv, parameters, box=None, point=None) -> "_FloatRootResult":
        out = object.__new__(cls)
        d = out.__dict__
        d.update(status=Status.CERTIFIED, prec=FLOAT_PREC, parameters=parameters, reason=None,
                 _floats=(y, lo, hi, elo, ehi, inv))
        if box is not None:
            d["_box"] = box
        if point is not None:
            d["_point"] = point
        return out


class _Root:
    """The float path's state for one candidate root."""

    __slots__ = ("y", "inv", "rad", "cap", "floor", "lo", "hi", "rho", "tries", "result", "done",
                 "tight", "prev", "tightenings")


def _certify_float_batch(system: PolySystem, starts, parameters: Box | None, inflations: int = 10) -> list:
    """The float path of :func:`certify_root` for many starting points at once (point parameters,
    53 bits): one RootResult per start, or None where the float path cannot decide (then the Arb
    ladder decides). Each root's computation is independent of the others in the batch (elementwise
    operations and per-bucket sequential sums), so its result does not depend on the batch."""
    from ..arith.compiled_np import compiled

    cs = compiled(system)
    pm, pr = _parameter_floats(system, parameters)
    if not (cs.finite and np.all(np.isfinite(pm)) and np.all(np.isfinite(pr))):
        return [None] * len(starts)
    m, n = len(starts), system.nvars
    x = np.array([[float(v) for v in start] for start in starts], dtype=np.float64).reshape(m, n)
    alive = np.isfinite(x).all(axis=1)
    # Newton with a fixed inverse per root (a second one, at the root, when the steps contract slowly)
    steps = np.zeros((m, n))
    inv = np.zeros((m, n, n))
    ok = np.zeros(m, dtype=bool)
    renew = np.zeros(m, dtype=bool)      # converged with a preconditioner from far away
    pending = np.flatnonzero(alive)
    for attempt in range(3):
        if not pending.size:
            break
        xp = np.concatenate([x[pending], np.broadcast_to(pm, (pending.size, pm.size))], axis=1)
        inv_p, inv_ok = _inverses(cs.jacobian(xp))
        inv[pending] = inv_p
        failed = pending[~inv_ok]
        alive[failed] = False
        ok[failed] = False
        pending = pending[inv_ok]
        again = pending[renew[pending]]
        first = pending[~renew[pending]]
        if again.size:   # the renewed inverse: two more steps from the converged point
            xa, sa, oa, _ = _chord_batch(cs, x[again], pm, inv[again], 2)
            x[again], steps[again], ok[again] = xa, sa, oa
        if first.size:
            xf, sf, of, cf = _chord_batch(cs, x[first], pm, inv[first])
            x[first], steps[first], ok[first] = xf, sf, of
            renew[first] = of            # next attempt renews (if the contraction was slow) or retries
            pending = first[~(of & (cf <= _CONTRACTION))]
        else:
            pending = first
    good = alive & ok & np.isfinite(x).all(axis=1)
    return _inflate_and_tighten_batch(system, cs, x, inv, steps, good, pm, pr, parameters, inflations)


_INFLATING, _TIGHTENING, _DONE = 0, 1, 2


def _inflate_and_tighten_batch(system, cs, x, inv, steps, good, pm, pr, parameters, inflations) -> list:
    """The inflation and tightening rounds of :func:`_certify_float_batch`, vectorised over the
    roots: every root takes exactly the steps of :func:`_advance` / :func:`_next_tightening` /
    :func:`_conclude` (the same elementwise operations on its row, the same decisions: row maxima,
    comparisons and equalities of floats are exact), with one batched Krawczyk image per round
    and no Python loop over the roots except where Arb confirms a thin margin."""
    m, n = x.shape
    results: list = [None] * m
    phase = np.where(good, _INFLATING, _DONE)
    if not good.any():
        return results
    y = np.where(good[:, None], x, 0.0)
    with np.errstate(all="ignore"):
        floor = 2.0 ** -(FLOAT_PREC - 12) * (np.abs(y) + 1)
        rad = np.maximum(4 * np.abs(steps), floor)
        cap = np.maximum(2.0 ** -10 * (np.abs(y) + 1), 2.0 ** 20 * rad)
        tries = np.zeros(m, dtype=np.intp)
        tightenings = np.zeros(m, dtype=np.intp)
        lo, hi, rho = np.zeros((m, n)), np.zeros((m, n)), np.zeros((m, n))
        plo, phi, prho = np.zeros((m, n)), np.zeros((m, n)), np.zeros((m, n))
        tlo, thi, trad = np.zeros((m, n)), np.zeros((m, n)), np.zeros((m, n))
        near_rounding = 2.0 ** -(FLOAT_PREC - 16)

        def conclude(rows):
            """_conclude for the rows: record the last box that passed, Arb on a thin margin."""
            if not rows.size:
                return
            phase[rows] = _DONE
            klo, khi, krad = tlo[rows], thi[rows], trad[rows]
            margin = np.minimum(klo - lo[rows], hi[rows] - khi)
            need = np.maximum(_MARGIN_OF_RADIUS * krad, _MARGIN_ABS * (np.abs(y[rows]) + 1))
            thick = (margin >= need).all(axis=1)
            elo, ehi, eok = _float_widen_within_rows(klo, khi, lo[rows], hi[rows])
            for k, b in enumerate(rows.tolist()):
                box = point = None
                if not thick[k]:
                    box, point = _exact_box(lo[b], hi[b]), _exact_point(y[b])
                    if krawczyk_test(system, box, point, inv[b], parameters, FLOAT_PREC).status \
                            is not Status.CERTIFIED:
                        continue   # the Arb ladder decides
                if eok[k]:
                    results[b] = _FloatRootResult._make(y[b].copy(), lo[b].copy(), hi[b].copy(), elo[k], ehi[k],
                                                        inv[b].copy(), parameters, box, point)

        def next_tightening(rows):
            """_next_tightening for the rows: the next candidate box widen_within(K, X), or conclude."""
            if not rows.size:
                return
            klo, khi = tlo[rows], thi[rows]
            widths = khi - klo
            small = (widths <= near_rounding * (np.abs((klo + khi) / 2) + 1)).all(axis=1)
            stop = (tightenings[rows] >= 3) | small
            clo, chi, cok = _float_widen_within_rows(klo, khi, lo[rows], hi[rows])
            yr = y[rows]
            same = (clo == lo[rows]).all(axis=1) & (chi == hi[rows]).all(axis=1)
            holds = (clo <= yr).all(axis=1) & (yr <= chi).all(axis=1)
            stop |= ~cok | same | ~holds
            conclude(rows[stop])
            go = ~stop
            rg = rows[go]
            if not rg.size:
                return
            tightenings[rg] += 1
            plo[rg], phi[rg], prho[rg] = lo[rg], hi[rg], rho[rg]
            lo[rg], hi[rg] = clo[go], chi[go]
            rho[rg] = np.nextafter(np.maximum(np.subtract(y[rg], lo[rg]), np.subtract(hi[rg], y[rg])), np.inf)

        while True:
            infl = np.flatnonzero(phase == _INFLATING)
            if infl.size:   # inflating: the next box around y (or give up)
                over = (tries[infl] >= inflations) | (rad[infl] > cap[infl]).any(axis=1)
                phase[infl[over]] = _DONE
                infl = infl[~over]
                tries[infl] += 1
                lo[infl], hi[infl], rho[infl] = _float_box(y[infl], rad[infl])
            active = np.flatnonzero(phase != _DONE)
            if not active.size:
                break
            images = cs._krawczyk_chunked(y[active], rho[active], inv[active], pm, pr)
            inside = (images.lo > lo[active]).all(axis=1) & (images.hi < hi[active]).all(axis=1)
            finite = images.finite()
            inflating = phase[active] == _INFLATING
            # inflating and inside: the first box that passed; then tightening
            a = inflating & inside
            ra = active[a]
            tlo[ra], thi[ra], trad[ra] = images.lo[a], images.hi[a], images.rad[a]
            # inflating and not inside: a larger radius
            b = inflating & ~inside & ~finite
            rad[active[b]] = rad[active[b]] * 16
            c = inflating & ~inside & finite
            rc = active[c]
            if rc.size:
                dist = np.maximum(np.abs(images.lo[c] - y[rc]), np.abs(images.hi[c] - y[rc]))
                rad[rc] = np.maximum(rad[rc] * 2, dist * 1.5 + floor[rc])
            # tightening: the candidate box failed (back to the previous one) or passed
            d = ~inflating & ~inside
            rd = active[d]
            lo[rd], hi[rd], rho[rd] = plo[rd], phi[rd], prho[rd]
            e = ~inflating & inside
            re = active[e]
            gained = (images.hi[e] - images.lo[e]).max(axis=1) * 2 < (thi[re] - tlo[re]).max(axis=1) \
                if re.size else np.zeros(0, dtype=bool)
            tlo[re], thi[re], trad[re] = images.lo[e], images.hi[e], images.rad[e]
            stop = ~gained | (tightenings[re] >= 3)
            phase[ra] = _TIGHTENING
            next_tightening(ra)
            conclude(rd)
            conclude(re[stop])
            next_tightening(re[~stop])
    return results


def _float_widen_within_rows(klo, khi, olo, ohi, prec: int = FLOAT_PREC):
    """:func:`_float_widen_within` for a stack of rows: (lo, hi, ok), ok False where that row comes
    out empty or not finite (where the one-row function returns None)."""
    ulps = 2.0 ** -max(prec - 4, 1)
    pad = np.nextafter(np.subtract(khi, klo) / 16 + ulps * (np.maximum(np.abs(klo), np.abs(khi)) + 1), np.inf)
    lo = np.maximum(np.nextafter(np.subtract(klo, pad), -np.inf), olo)
    hi = np.minimum(np.nextafter(np.add(khi, pad), np.inf), ohi)
    ok = ~(lo > hi).any(axis=1) & np.isfinite(lo).all(axis=1) & np.isfinite(hi).all(axis=1)
    return lo, hi, ok


def _next_tightening(r, system, parameters) -> None:
    """Set up the next candidate box widen_within(K, X) (as _finish), or conclude."""
    near_rounding = 2.0 ** -(FLOAT_PREC - 16)
    klo, khi, _ = r.tight
    # every width near the rounding level (Python floats: the same roundings as the array form)
    if r.tightenings >= 3 or all(b - a <= near_rounding * (abs((a + b) / 2) + 1)
                                 for a, b in zip(klo.tolist(), khi.tolist())):
        _conclude(r, system, parameters)
        return
    cand = _float_widen_within(klo, khi, r.lo, r.hi)
    if cand is None or (np.array_equal(cand[0], r.lo) and np.array_equal(cand[1], r.hi)) \
            or not (np.all(cand[0] <= r.y) and np.all(r.y <= cand[1])):
        _conclude(r, system, parameters)
        return
    r.tightenings += 1
    r.prev = (r.lo, r.hi, r.rho)
    lo, hi = cand
    r.lo, r.hi = lo, hi
    r.rho = np.nextafter(np.maximum(np.subtract(r.y, lo), np.subtract(hi, r.y)), np.inf)


def _conclude(r, system, parameters) -> None:
    """Record the last box that passed (with its image), confirming a thin margin with Arb."""
    r.done = True
    klo, khi, krad = r.tight
    # margin min(klo - lo, hi - khi) >= max(c K's radius, c' (|y| + 1)) everywhere (Python floats:
    # the same roundings as the array form of the batch)
    thick = all(min(a - lo, hi - b) >= max(_MARGIN_OF_RADIUS * kr, _MARGIN_ABS * (abs(yy) + 1))
                for a, b, kr, lo, hi, yy in zip(klo.tolist(), khi.tolist(), krad.tolist(), r.lo.tolist(),
                                                 r.hi.tolist(), r.y.tolist()))
    box = point = None
    if not thick:
        box, point = _exact_box(r.lo, r.hi), _exact_point(r.y)
        arb_outcome = krawczyk_test(system, box, point, r.inv, parameters, FLOAT_PREC)
        if arb_outcome.status is not Status.CERTIFIED:
            return   # r.result stays None: the Arb ladder decides
    enclosure = _float_widen_within(klo, khi, r.lo, r.hi)
    if enclosure is None:
        return
    r.result = _FloatRootResult._make(r.y, r.lo, r.hi, enclosure[0], enclosure[1], r.inv, parameters, box, point)


def _certify_float_one(system: PolySystem, start, parameters: Box | None, inflations: int = 10):
    """:func:`_certify_float_batch` for one start: the same arithmetic step for step (so the same
    result bit for bit), without the batch's bookkeeping: one ``np.errstate`` for the whole root,
    the engine's unchecked entry points, the decisions taken on Python floats (exact comparisons)."""
    from ..arith.compiled_np import _gauss_jordan_one, compiled

    cs = compiled(system)
    if not cs.finite:
        return None
    pm, pr = _parameter_floats(system, parameters)
    if system.nparams and not all(map(math.isfinite, pm.tolist() + pr.tolist())):
        return None
    n = system.nvars
    start = [float(v) for v in start]
    if not all(map(math.isfinite, start)):
        return None
    x = np.array(start, dtype=np.float64)
    xp = np.empty((1, cs.nnames))
    xp[0, n:] = pm
    with np.errstate(all="ignore"):
        # Newton with a fixed inverse (a second one, at the root, when the steps contract slowly);
        # F and F' at the point from one monomial vector (the same bits as two evaluations)
        renew, ok, inv, step = False, False, None, None
        for _ in range(3):
            xp[0, :n] = x
            mono = cs.monomials_point(xp)
            jac = cs.j.apply_point(mono).reshape(n, n)
            fx = cs.f.apply_point(mono)[0]
            if n >= _GAUSS_JORDAN_FROM:
                inv = _gauss_jordan_one(jac) if all(map(math.isfinite, jac.reshape(-1).tolist())) else None
            else:
                inv = _inverse(jac)
            if inv is None:
                return None
            if renew:   # the renewed inverse: two more steps from the converged point
                x, step, ok, _ = _chord_one(cs, x, pm, inv, 2, fx)
                break
            x, step, ok, contraction = _chord_one(cs, x, pm, inv, 8, fx)
            renew = ok
            if ok and contraction <= _CONTRACTION:
                break
        if not (ok and all(map(math.isfinite, x.tolist()))):
            return None
        r = _Root()
        r.done, r.result = False, None
        r.y, r.inv = x, inv
        scale = np.abs(x) + 1
        r.floor = 2.0 ** -(FLOAT_PREC - 12) * scale
        r.rad = np.maximum(4 * np.abs(step), r.floor)
        r.cap = np.maximum(2.0 ** -10 * scale, 2.0 ** 20 * r.rad)
        r.tries, r.tightenings, r.tight = 0, 0, None
        y1, inv1 = x[None], inv[None]
        while not r.done:
            if r.tight is None:     # inflating: the next box around y
                if r.tries >= inflations or bool((r.rad > r.cap).any()):
                    return None
                r.tries += 1
                r.lo, r.hi, r.rho = _float_box(r.y, r.rad)
            image = cs._krawczyk(y1, r.rho[None], inv1, pm, pr)
            klo, khi, krad = image.lo[0], image.hi[0], image.rad[0]
            # a non-finite image has infinite bounds (KrawczykBatch), so it is never inside
            inside = bool((klo > r.lo).all() and (khi < r.hi).all())
            finite = inside or bool(np.isfinite(klo).all() and np.isfinite(khi).all())
            _advance(r, system, parameters, klo, khi, krad, finite, inside)
    return r.result


def _advance(r, system, parameters, klo, khi, krad, finite: bool, inside: bool) -> None:
    """One root's step after its Krawczyk image: the next inflation radius, the next tightening,
    or the conclusion, for the single root (:func:`_certify_float_one`); the batch takes the same steps
    vectorised over its roots (:func:`_inflate_and_tighten_batch`: a second copy of this state machine,
    kept in step by the tests that compare a root's bits alone and in a batch)."""
    if r.tight is None:
        if inside:
            r.tight = (klo, khi, krad)
            _next_tightening(r, system, parameters)
        elif not finite:
            r.rad = r.rad * 16
        else:
            dist = np.maximum(np.abs(klo - r.y), np.abs(khi - r.y))
            r.rad = np.maximum(r.rad * 2, dist * 1.5 + r.floor)
        return
    # tightening: the candidate box passed or not
    if not inside:
        r.lo, r.hi, r.rho = r.prev
        _conclude(r, system, parameters)
        return
    gained = float(np.max(khi - klo)) * 2 < float(np.max(r.tight[1] - r.tight[0]))
    r.tight = (klo, khi, krad)
    if not gained or r.tightenings >= 3:
        _conclude(r, system, parameters)
    else:
        _next_tightening(r, system, parameters)


# batched entry points ----------------------------------------------------------------------------
@in_round_to_nearest
def certify_roots(system: PolySystem, approxs: Sequence[Sequence], parameters: Box | None = None,
                  prec: int = 53, max_prec: int = DEFAULT_MAX_PREC, inflations: int = 10) -> list[RootResult]:
    """:func:`certify_root` for many approximate roots at once (the same parameters for all).

    At 53 bits with point parameters the candidates go through the float path together (one
    batched Krawczyk image per inflation round); each result is bit for bit the one
    :func:`certify_root` gives for that candidate alone, and a candidate the float path cannot
    decide climbs the Arb ladder by itself. Duplicates are not merged (two candidates converging
    to one root give two results for it)."""
    system.require_square("certify_roots")
    check_prec(prec)
    check_prec(max_prec, "max_prec")
    starts = [_finite_floats(a, system.nvars) or _validate_point(a, system.nvars, f"approxs[{i}]")
              for i, a in enumerate(approxs)]
    _parameter_balls(system, parameters)
    out: list[RootResult | None] = [None] * len(starts)
    if _FLOAT_PATH and prec == FLOAT_PREC and _point_parameters(parameters) and starts:
        out = _certify_float_batch(system, starts, parameters, inflations)
    return [r if r is not None else certify_root(system, s, parameters, prec, max_prec, inflations)
            for r, s in zip(out, starts)]


def krawczyk_test_batch(system: PolySystem, boxes: Sequence[Box], points: Sequence[Sequence],
                        preconditioners, parameters: Box | None = None) -> list[KrawczykOutcome]:
    """:func:`krawczyk_test` at 53 bits for many boxes at once, in the float engine
    (verify/arith/compiled_np.py); a box the float engine cannot decide is re-tested in Arb.

    ``points``: one point per box (inside it); ``preconditioners``: one float matrix per box, or an
    array (nboxes, n, n), or one matrix for all. A CERTIFIED or EXCLUDED from the float engine is
    rigorous (outward-rounded midpoint-radius bounds); the images it returns are exact boxes
    containing K(X) (a little wider than Arb's). For a certificate, record what ``certify_root``
    records: its margin rule makes the checker's re-check pass."""
    from ..arith.compiled_np import _bracket, _fraction, compiled

    system.require_square("krawczyk_test_batch")
    n = system.nvars
    m = len(boxes)
    if len(points) != m:
        raise InputError(f"expected {m} points, one per box, got {len(points)}", field="points")
    if m == 0:
        return []
    for i, (box, pt) in enumerate(zip(boxes, points)):
        if box.dim != n:
            raise BoxError(f"box {i} has {box.dim} components, the system {n} unknowns", field="boxes")
        if not box.contains_point(pt):
            raise InputError(f"the Krawczyk point {i} must lie in its box", field="points")
    pre = np.asarray(preconditioners, dtype=np.float64)
    if pre.ndim == 2:
        pre = np.broadcast_to(pre, (m, n, n))
    if pre.shape != (m, n, n):
        raise InputError(f"the preconditioners must be {n} x {n}, one per box", field="preconditioners")
    pairs = [[_bracket(_fraction(v)) for v in pt] for pt in points]
    y = np.array([[p[0] for p in row] for row in pairs], dtype=np.float64).reshape(m, n)
    exact_y = np.array([all(p[1] == 0 for p in row) for row in pairs], dtype=bool)
    out_lo, out_hi = np.empty((m, n)), np.empty((m, n))
    in_lo, in_hi = np.empty((m, n)), np.empty((m, n))
    for b, box in enumerate(boxes):
        for i in range(n):
            out_lo[b, i], out_hi[b, i] = float_down(box.lo[i]), float_up(box.hi[i])
            in_lo[b, i], in_hi[b, i] = float_up(box.lo[i]), float_down(box.hi[i])
    decided: list[KrawczykOutcome | None] = [None] * m
    usable = exact_y & np.all(np.isfinite(out_lo), axis=1) & np.all(np.isfinite(out_hi), axis=1)
    use = np.flatnonzero(usable & np.all(np.isfinite(pre.reshape(m, -1)), axis=1))
    if _FLOAT_PATH and _point_parameters(parameters) and len(use):
        pm, pr = _parameter_floats(system, parameters)
        with np.errstate(all="ignore"):
            rho = np.nextafter(np.maximum(y[use] - out_lo[use], out_hi[use] - y[use]), np.inf)
        image = compiled(system).krawczyk(y[use], rho, pre[use], pm, pr)
        inside = image.inside(in_lo[use], in_hi[use])
        misses = image.misses(out_lo[use], out_hi[use])
        finite = image.finite()
        for k, b in enumerate(use):
            if not finite[k]:
                continue
            kbox = _exact_box(image.lo[k], image.hi[k])
            if inside[k]:
                decided[b] = KrawczykOutcome(Status.CERTIFIED, kbox, kbox)
            elif misses[k]:
                decided[b] = KrawczykOutcome(Status.EXCLUDED, kbox, None)
    return [d if d is not None else krawczyk_test(system, boxes[b], points[b], pre[b], parameters, FLOAT_PREC)
            for b, d in enumerate(decided)]
