"""Mean-value (centred) form enclosures over many boxes at once, in float64 with outward rounding.

For a box B, a point c in B and F_i polynomial, the mean-value theorem gives for every x in B

    F_i(x) ∈ F_i(c) + Σ_j ∂_j F_i(B) · (B_j - c_j)

(the segment from c to x stays in the convex box B). With F_i(c) and ∂_j F_i(B) enclosed by the
outward-rounded float engine (verify/arith/interval_np.py), every further product and sum here is rounded
outward with ``numpy.nextafter`` (IEEE round-to-nearest is within half an ulp). The enclosure is
second-order in the width of B, so it excludes far more mid-sized boxes than the natural form.
"""

from __future__ import annotations

import numpy as np

from .interval_np import FloatIntervalEvaluator


def _down(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, -np.inf)


def _up(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, np.inf)


def float_midpoints(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Float points c with lo <= c <= hi componentwise (the rounded midpoint, clipped into the box)."""
    with np.errstate(all="ignore"):
        c = lo / 2 + hi / 2
    return np.clip(np.where(np.isfinite(c), c, lo), lo, hi)


def centred_enclosure(f_eval: FloatIntervalEvaluator, lo: np.ndarray, hi: np.ndarray,
                      centre: np.ndarray, jlo: np.ndarray, jhi: np.ndarray, nvars: int):
    """Enclosures (out_lo, out_hi) of shape (nboxes, npolys) of F over the boxes by the centred form.

    ``lo``/``hi``: (nboxes, nnames) box endpoints (unknowns first, then parameters held as intervals);
    ``centre``: (nboxes, nnames) points inside the boxes whose unknown part is the centre (the
    parameter part must equal the boxes' parameter intervals' values or the centre is taken over
    them: the caller passes the parameter intervals through ``lo``/``hi`` unchanged, and the centre
    rows' parameter columns are ignored in favour of the box's parameter intervals);
    ``jlo``/``jhi``: (nboxes, npolys, nvars) enclosures of the Jacobian over the boxes.
    """
    c_lo = centre.copy()
    c_hi = centre.copy()
    c_lo[:, nvars:] = lo[:, nvars:]
    c_hi[:, nvars:] = hi[:, nvars:]
    f_lo, f_hi = f_eval.evaluate(c_lo, c_hi)
    with np.errstate(all="ignore"):
        d_lo = _down(lo[:, :nvars] - centre[:, :nvars])[:, None, :]
        d_hi = _up(hi[:, :nvars] - centre[:, :nvars])[:, None, :]
        products = np.stack([jlo * d_lo, jlo * d_hi, jhi * d_lo, jhi * d_hi])
        p_lo = _down(np.min(products, axis=0))
        p_hi = _up(np.max(products, axis=0))
        # 0 * inf gives NaN: the term is then unbounded
        p_lo = np.where(np.isnan(p_lo), -np.inf, p_lo)
        p_hi = np.where(np.isnan(p_hi), np.inf, p_hi)
        out_lo = np.where(np.isnan(f_lo), -np.inf, f_lo)
        out_hi = np.where(np.isnan(f_hi), np.inf, f_hi)
        for j in range(nvars):
            out_lo = _down(out_lo + p_lo[:, :, j])
            out_hi = _up(out_hi + p_hi[:, :, j])
        out_lo = np.where(np.isnan(out_lo), -np.inf, out_lo)
        out_hi = np.where(np.isnan(out_hi), np.inf, out_hi)
    return out_lo, out_hi
