"""One step outward on float64 arrays, in place: the rounding of the batched interval screens.

After an IEEE operation in round-to-nearest, the computed upper bound c of an exact value v may lie
below v by at most half an ulp; the next float above c, succ(c), is >= v. :func:`up` replaces each c
by succ(c) (:func:`down` by pred(c)), exactly as ``numpy.nextafter(c, ±inf)`` does, but for large
arrays with integer operations on the bit patterns (a few vectorised passes instead of one libm call
per element, faster from ~700 elements on, ~4x from 8,000):

- for IEEE doubles, the order of the finite floats and ±inf is the order of their bit patterns read
  as sign-magnitude integers; so succ(c) is the pattern + 1 for c >= +0 and the pattern - 1 for
  c < 0 (read as a two's-complement int64, whose sign bit is the float's: ``(i >> 63) | 1`` is +1
  or -1). -0.0 is made +0.0 first (``c + 0.0``, exact in round-to-nearest), whose successor is the
  least subnormal; succ(-inf) is -max as it should be;
- a NaN (an operation without a defined result, e.g. 0 * inf) becomes +inf, the weakest upper
  bound, before the step (``fmin(c, +inf)``: a NaN pattern stepped could land on a float), and
  +inf, which would step to a NaN pattern, is mapped back to +inf after it. The small-array path
  (``fmin`` then ``nextafter``) does the same, so both give the same bits, and a NaN never survives a
  step (``nextafter`` alone would keep it, with a RuntimeWarning);
- pred(c) = -succ(-c) (negation is exact).

Only elementwise integer and IEEE operations: the same bits on every CPU (verify/README.md).
"""

from __future__ import annotations

import numpy as np

_INF = np.inf
_INT_PATH_FROM = 768   # elements: below, one nextafter call is cheaper than the integer passes (measured
#                        on 2 shared cores: nextafter 9.7 us vs 11.3 us at 512 elements, 16 vs 12.6 at 1024)


def up(x: np.ndarray) -> np.ndarray:
    """x <- succ(x) elementwise (NaN -> +inf), in place; returns x. ``x`` is a float64 array."""
    if x.size < _INT_PATH_FROM or not x.flags.c_contiguous:
        np.fmin(x, _INF, out=x)    # NaN -> +inf first (nextafter of +inf is +inf; no NaN reaches nextafter)
        return np.nextafter(x, _INF, out=x)
    np.fmin(x, _INF, out=x)    # NaN (any payload) -> +inf first: no NaN pattern is stepped
    np.add(x, 0.0, out=x)
    bits = x.view(np.int64)
    np.add(bits, (bits >> 63) | 1, out=bits)
    return np.fmin(x, _INF, out=x)


def down(x: np.ndarray) -> np.ndarray:
    """x <- pred(x) elementwise (NaN -> -inf), in place; returns x."""
    if x.size < _INT_PATH_FROM or not x.flags.c_contiguous:
        np.fmax(x, -_INF, out=x)
        return np.nextafter(x, -_INF, out=x)
    np.negative(x, out=x)
    up(x)
    return np.negative(x, out=x)
