"""Krawczyk images of many boxes at once, in float64 with outward rounding (a screen for branch-and-prune).

For boxes X (unknowns; parameters held as intervals P), points y in X and float preconditioners Y:

    K(X) = y - Y F(y, P) + (I - Y J(X, P)) (X - y)          (Krawczyk 1969; Moore 1977)

Every root of F in X lies in K(X) ∩ X; K(X) ∩ X = ∅ proves X root-free, K(X) ⊂ int X proves exactly
one root. F(y, P) and J(X, P) are enclosed by the outward-rounded float engine
(verify/arith/interval_np.py); every further product and sum here is an IEEE operation in
round-to-nearest followed by one step outward (verify/solve/outward_np.py), so each result encloses the
exact one. Sums run over the index in a fixed order (k = 0, 1, ...), elementwise on arrays: no
BLAS, no reduction whose order depends on the CPU (verify/README.md, DETERMINISM).

The branch-and-prune records a contraction found here as a ``contract`` node (point, preconditioner,
contracted box); the independent checker recomputes K(X) itself. ``krawczyk.py`` keeps the
single-box Arb test this screen hands certification to; a batched Arb or float Krawczyk there can
replace :func:`krawczyk_images` behind the same call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .outward_np import down, up

_INF = np.inf


_up, _down = up, down   # one step outward, in place (verify/solve/outward_np.py)


_IDENTITIES: dict[int, np.ndarray] = {}


def _identity(n: int) -> np.ndarray:
    """The n x n identity as a (1, n, n) array, made once per n (read only)."""
    eye = _IDENTITIES.get(n)
    if eye is None:
        eye = _IDENTITIES[n] = np.eye(n)[None]
        eye.flags.writeable = False
    return eye


def _outward_sum(lo_parts, hi_parts, lo_start=None, hi_start=None, axis: int = -1):
    """Outward (lo, hi) of the sums over ``axis`` of [lo_parts, hi_parts], in index order after the
    optional start: the bits of ``s = down(s + lo_k)``, ``t = up(t + hi_k)`` step by step (NaN mapped
    to -inf / +inf), in four array operations per step instead of six.

    Each step is an IEEE sum and one ``nextafter`` outward (which never makes a NaN); a NaN (inf - inf)
    is mapped once, at the end: a lower sum at -inf (or NaN) stays -inf or NaN whatever is added, so
    mapping it at every step or at the end gives the same ends. The parts and the start hold no NaN
    (outward products and enclosures map NaN away)."""
    axis %= lo_parts.ndim
    at = [(slice(None),) * axis + (k,) for k in range(lo_parts.shape[axis])]
    if lo_start is None:
        lo, hi, first = lo_parts[at[0]].copy(), hi_parts[at[0]].copy(), 1
    else:
        lo, hi, first = lo_start.copy(), hi_start.copy(), 0
    for k in at[first:]:
        np.add(lo, lo_parts[k], out=lo)
        np.nextafter(lo, -_INF, out=lo)
        np.add(hi, hi_parts[k], out=hi)
        np.nextafter(hi, _INF, out=hi)
    np.fmax(lo, -_INF, out=lo)
    np.fmin(hi, _INF, out=hi)
    return lo, hi


def _point_times(a, lo, hi):
    """Outward [lo, hi] * a for a point a (broadcasting)."""
    p, q = a * lo, a * hi
    return _down(np.fmin(p, q)), _up(np.fmax(p, q))


def _times(alo, ahi, blo, bhi):
    """Outward interval product (0 * inf products skipped by fmin/fmax)."""
    p1, p2, p3, p4 = alo * blo, alo * bhi, ahi * blo, ahi * bhi
    return (_down(np.fmin(np.fmin(p1, p2), np.fmin(p3, p4))),
            _up(np.fmax(np.fmax(p1, p2), np.fmax(p3, p4))))


@dataclass
class Screen:
    """What :func:`krawczyk_screen` finds for each box: the centred form of F (m, npolys) and the
    Krawczyk image (m, nvars) with the magnitude estimate ``mag``."""

    centred_lo: np.ndarray
    centred_hi: np.ndarray
    klo: np.ndarray
    khi: np.ndarray
    mag: np.ndarray


def krawczyk_screen(f_eval, lo, hi, y, jlo, jhi, Y, nvars: int) -> Screen:
    """The mean-value form F(y, P) + J(X, P)(X - y) and the Krawczyk image K(X) from one evaluation
    of F at the points y and the given Jacobian enclosures (m, npolys, nvars) over the boxes.

    The centred form encloses F over X (mean-value theorem; X convex, y in X); an enclosure that
    misses 0 proves X root-free (checked again by the certificate checker's own centred form).
    """
    n = nvars
    m = lo.shape[0]
    with np.errstate(all="ignore"):
        ylo, yhi = lo.copy(), hi.copy()
        ylo[:, :n] = y
        yhi[:, :n] = y
        flo, fhi = f_eval.evaluate(ylo, yhi)                   # F(y, P): (m, npolys)
        flo = np.where(np.isnan(flo), -_INF, flo)
        fhi = np.where(np.isnan(fhi), _INF, fhi)
        dlo, dhi = _down(lo[:, :n] - y), _up(hi[:, :n] - y)     # X - y
        plo, phi = _times(jlo, jhi, dlo[:, None, :], dhi[:, None, :])
        c_lo, c_hi = _outward_sum(plo, phi, flo, fhi)
        c_lo = np.where(np.isnan(c_lo), -_INF, c_lo)
        c_hi = np.where(np.isnan(c_hi), _INF, c_hi)
    klo, khi, mag = _image(flo, fhi, jlo.reshape(m, n, n), jhi.reshape(m, n, n), dlo, dhi, y, Y, n)
    return Screen(c_lo, c_hi, klo, khi, mag)


def _image(flo, fhi, jlo, jhi, dlo, dhi, y, Y, n):
    """K = y - Y F(y) + (I - Y J)(X - y), outward, with the magnitude estimate (see krawczyk_images)."""
    with np.errstate(all="ignore"):
        plo, phi = _point_times(Y, flo[:, None, :], fhi[:, None, :])    # (m, i, k)
        yf_lo, yf_hi = _outward_sum(plo, phi)
        qlo, qhi = _point_times(Y[:, :, :, None], jlo[:, None, :, :], jhi[:, None, :, :])  # (m, i, k, j)
        yj_lo, yj_hi = _outward_sum(qlo, qhi, axis=2)
        eye = _identity(n)
        mlo, mhi = _down(eye - yj_hi), _up(eye - yj_lo)         # I - Y J(X)
        rlo, rhi = _times(mlo, mhi, dlo[:, None, :], dhi[:, None, :])  # (m, i, j)
        s_lo, s_hi = _outward_sum(rlo, rhi)
        klo = _down(_down(y - yf_hi) + s_lo)
        khi = _up(_up(y - yf_lo) + s_hi)
        # magnitudes of the summed terms (a slack estimate, not a bound anyone relies on)
        absy = np.abs(Y)
        jmag = np.fmax(np.abs(jlo), np.abs(jhi))
        yjmag = absy[:, :, 0, None] * jmag[:, None, 0, :]
        for k in range(1, n):
            yjmag += absy[:, :, k, None] * jmag[:, None, k, :]
        dmag = np.fmax(np.abs(dlo), np.abs(dhi))
        mag = np.abs(y) + np.fmax(np.abs(yf_lo), np.abs(yf_hi)) + (yjmag[:, :, 0] + 1.0) * dmag[:, 0, None]
        for j in range(1, n):
            mag += (yjmag[:, :, j] + 1.0) * dmag[:, j, None]
    return klo, khi, mag


def krawczyk_images(f_eval, j_eval, lo: np.ndarray, hi: np.ndarray, y: np.ndarray, Y: np.ndarray, nvars: int):
    """Outward enclosures (klo, khi), shape (m, nvars), of K(X) for the boxes [lo, hi] (m, nnames).

    ``y``: (m, nvars) float points inside the boxes; ``Y``: (m, nvars, nvars) float preconditioners.
    Also returns ``mag`` (m, nvars): a float estimate of the magnitude of the summed terms (for the
    slack a contracted box needs so that a checker rounding otherwise still finds K inside it).
    Non-finite results (overflow, unbounded enclosures) come back as infinite or NaN bounds: the
    caller decides nothing from them.
    """
    n = nvars
    m = lo.shape[0]
    with np.errstate(all="ignore"):
        ylo, yhi = lo.copy(), hi.copy()
        ylo[:, :n] = y
        yhi[:, :n] = y
        flo, fhi = f_eval.evaluate(ylo, yhi)
        jlo, jhi = j_eval.evaluate(lo, hi)
        dlo, dhi = _down(lo[:, :n] - y), _up(hi[:, :n] - y)
    return _image(flo, fhi, jlo.reshape(m, n, n), jhi.reshape(m, n, n), dlo, dhi, y, Y, n)
