"""Peer for the branch-and-prune benchmark: codac 2's ``pave`` with a ``CtcInverse`` contractor on
the 3-RPR forward-kinematics equations (codac is optional: the ``bench`` extra).

``CtcInverse(f, [0, 0]^4)`` contracts a box onto {v : f(v) = 0} (forward-backward propagation,
and by default also a centred form); ``pave(x0, ctc, eps)`` bisects until boxes are narrower than
``eps``. The result is an OUTER approximation: every solution lies in the union of the returned
boxes, but a box is not proven to contain a solution, nor a single one (no existence, no
uniqueness). Counting poses therefore needs an extra step; we report the number of boxes and of
connected subsets, the latter being codac's natural candidate count.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

try:
    import codac
except ImportError:  # pragma: no cover - depends on the bench extra
    codac = None


def available() -> bool:
    return codac is not None


def version() -> str | None:
    if codac is None:
        return None
    try:
        from importlib.metadata import version as _v

        return _v("codac")
    except Exception:  # pragma: no cover
        return getattr(codac, "__version__", "unknown")


@dataclass
class PaveResult:
    seconds: float
    boxes: list[list[tuple[float, float]]]      # the outer boxes, as float endpoint pairs
    subsets: list[list[tuple[float, float]]]    # hulls of the connected subsets
    eps: float
    centred_form: bool

    @property
    def max_box_width(self) -> float:
        return max((max(b - a for a, b in box) for box in self.boxes), default=0.0)


def rpr_function():
    """The 3-RPR equations as a codac AnalyticFunction of v = (x, y, c, s), written as given."""
    v = codac.VectorVar(4)
    x, y, c, s = v[0], v[1], v[2], v[3]
    sqr = codac.sqr
    return codac.AnalyticFunction([v], codac.vec(
        sqr(x) + sqr(y) - 50,
        sqr(x + 4 * c - 10) + sqr(y + 4 * s) - 26,
        sqr(x + 2 * c - 2 * s - 3) + sqr(y + 2 * s + 2 * c - 10) - 25,
        sqr(c) + sqr(s) - 1,
    ))


def evaluate(function, point: Sequence[float]) -> list[tuple[float, float]]:
    """Interval value of ``function`` at a point (for the consistency check against numpy)."""
    iv = function.eval(codac.IntervalVector([[float(p), float(p)] for p in point]))
    return [(iv[i].lb(), iv[i].ub()) for i in range(iv.size())]


def _pairs(box) -> list[tuple[float, float]]:
    return [(box[i].lb(), box[i].ub()) for i in range(box.size())]


def pave(function, domain: Sequence[tuple], eps: float, centred_form: bool = True) -> PaveResult:
    """Time codac's ``pave`` of {f = 0} over ``domain`` down to width ``eps``; return its boxes."""
    n = len(domain)
    start = time.perf_counter()  # the contractor's construction is timed too (kinecert compiles too)
    ctc = codac.CtcInverse(function, codac.IntervalVector([[0.0, 0.0]] * n), centred_form)
    x0 = codac.IntervalVector([[float(a), float(b)] for a, b in domain])
    paving = codac.pave(x0, ctc, eps)
    seconds = time.perf_counter() - start
    boxes = [_pairs(b) for b in paving.boxes(codac.PavingOut.outer)]
    subsets = [_pairs(s.box()) for s in paving.connected_subsets()]
    return PaveResult(seconds, boxes, subsets, eps, centred_form)


def box_meets(box: Sequence[tuple[float, float]], lo: Sequence[Fraction], hi: Sequence[Fraction]) -> bool:
    """Exact test: the float box and the rational box [lo, hi] intersect."""
    return all(Fraction(a) <= h and l <= Fraction(b) for (a, b), l, h in zip(box, lo, hi))
