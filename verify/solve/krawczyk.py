"""Krawczyk existence-and-uniqueness test, epsilon-inflation from a Newton-polished hint, precision ladder.

For a square system F and a box X, a point y in X and any real matrix Y (the preconditioner),

    K(X) = y - Y F(y) + (I - Y F'(X)) (X - y)

contains every root of F in X (mean-value theorem). If K(X) lies in the interior of X, then F has
exactly one root in X (Krawczyk 1969; Moore 1977); if K(X) misses X in some component, X holds no
root. With parameters p ranging over a box P, F(y, P) and F'(X, P) enclose all p at once and the same
conclusions hold for every p in P (the parametric Krawczyk test). Floats only choose y, Y and X; the
test itself is done in Arb ball arithmetic, so a CERTIFIED result is rigorous. A singular root can
never pass (I - Y F'(X) cannot be contracting around it): it comes back UNDECIDED.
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
    start = _validate_point(approx, system.nvars, "approx")
    _parameter_balls(system, parameters)  # raises InputError when the box does not fit the parameters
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
