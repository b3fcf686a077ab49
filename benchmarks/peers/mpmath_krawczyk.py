"""Peer for the Krawczyk benchmark: the same certification algorithm as kinecert's ``certify_root``,
written on mpmath's interval context ``mpmath.iv`` (53 bits, outward rounding).

This is a benchmark peer, not part of kinecert, and it has no precision ladder (it stops at 53
bits). The steps are the ones kinecert performs:

1. Newton polish in floats (numpy, analytic Jacobian of the expanded polynomials) from the hint;
   a hint only, like everything computed in floats here.
2. Preconditioner Y = float inverse of F'(y) at the polished point y (y and Y are floats, hence
   exact binary rationals, and enter the interval computation as point intervals).
3. Epsilon-inflation: X = [y - r, y + r] with r_i = 4 |(Y F(y))_i| + a floor of 2^-41 (|y_i| + 1);
   after a failed test the radius grows to max(2 r_i, 1.5 dist(K_i, y_i) + floor); at most 10 tries.
4. The Krawczyk test in interval arithmetic,

       K(X) = y - Y F(y) + (I - Y F'(X)) (X - y),

   with F(y) and F'(X) evaluated over intervals in expanded monomial form (even powers of
   intervals straddling 0 stay >= 0). If K(X) lies in the interior of X (strict inequalities on
   the exact mpf endpoints), X holds exactly one root of F (Krawczyk 1969; Moore 1977).
5. Tightening (as kinecert's ``_finish``): while it shrinks the box by at least half, replace X by
   K(X) ∩ X (rounded outward to the interval endpoints already held) and re-test; at most 6 times.

A root whose Jacobian is singular cannot pass step 4; the peer then returns ``certified=False``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from mpmath import iv, mpf
from systems import float_newton, poly_derivative  # benchmark-local (benchmarks/ is on sys.path)

Poly = dict  # {tuple[int, ...]: Fraction}


@dataclass
class PeerResult:
    """Outcome of :func:`certify_root_iv`: ``box`` (tuples of mpf endpoints) holds exactly one root
    when ``certified``; ``enclosure`` is the last Krawczyk image (it contains that root)."""

    certified: bool
    box: list[tuple[mpf, mpf]] | None
    enclosure: list[tuple[mpf, mpf]] | None
    point: np.ndarray
    tests: int
    reason: str | None = None

    def max_width(self, which: str = "enclosure") -> float:
        boxes = self.enclosure if which == "enclosure" else self.box
        return float(max(b - a for a, b in boxes)) if boxes else float("inf")


class IntervalSystem:
    """F and F' of a square polynomial system, compiled for mpmath.iv and for float64 (hints)."""

    def __init__(self, polys: Sequence[Poly]):
        self.n = len(polys)
        self.polys = [dict(p) for p in polys]
        self.jac_polys = [[poly_derivative(p, k) for k in range(self.n)] for p in self.polys]
        self._iv_f = [self._compile_iv(p) for p in self.polys]
        self._iv_j = [[self._compile_iv(d) for d in row] for row in self.jac_polys]
        self._fl_f = [self._compile_float(p) for p in self.polys]
        self._fl_j = [[self._compile_float(d) for d in row] for row in self.jac_polys]
        self.maxdeg = max((max(e) for p in self.polys for e in p), default=1)

    # compilation: the coefficient p/q becomes the interval enclosure iv.mpf(p) / q ------------------
    @staticmethod
    def _compile_iv(poly: Poly):
        terms = []
        for exps, c in poly.items():
            coeff = iv.mpf(c.numerator) / c.denominator if c.denominator != 1 else iv.mpf(c.numerator)
            terms.append((coeff, tuple((v, e) for v, e in enumerate(exps) if e)))
        return terms

    @staticmethod
    def _compile_float(poly: Poly):
        return [(float(c), tuple((v, e) for v, e in enumerate(exps) if e)) for exps, c in poly.items()]

    # evaluation ----------------------------------------------------------------------------------
    def _powers(self, xs, one):
        # x**e on an ivmpf is the even-power-aware interval power; built once per variable and call
        rows = []
        for x in xs:
            row = [one, x]
            for e in range(2, self.maxdeg + 1):
                row.append(x ** e)
            rows.append(row)
        return rows

    @staticmethod
    def _eval(terms, powers, zero):
        total = zero
        for coeff, factors in terms:
            term = coeff
            for v, e in factors:
                term = term * powers[v][e]
            total = total + term
        return total

    def f_iv(self, xs):
        powers = self._powers(xs, iv.mpf(1))
        return [self._eval(t, powers, iv.mpf(0)) for t in self._iv_f]

    def jac_iv(self, xs):
        powers = self._powers(xs, iv.mpf(1))
        zero = iv.mpf(0)
        return [[self._eval(t, powers, zero) for t in row] for row in self._iv_j]

    def f_float(self, x: np.ndarray) -> np.ndarray:
        powers = self._powers([float(v) for v in x], 1.0)
        return np.array([self._eval(t, powers, 0.0) for t in self._fl_f])

    def jac_float(self, x: np.ndarray) -> np.ndarray:
        powers = self._powers([float(v) for v in x], 1.0)
        return np.array([[self._eval(t, powers, 0.0) for t in row] for row in self._fl_j])


def newton_polish(system: IntervalSystem, x0: Sequence[float], iterations: int = 30) -> np.ndarray:
    """Float Newton (benchmarks/systems.py), the hint the peer starts from."""
    return float_newton(system.f_float, system.jac_float, x0, iterations)


def krawczyk_image(system: IntervalSystem, box, y: np.ndarray, ymat: np.ndarray):
    """Intervals enclosing K(X) = y - Y F(y) + (I - Y F'(X)) (X - y) (``box`` is a list of ivmpf)."""
    n = system.n
    ypt = [iv.mpf(float(v)) for v in y]
    fy = system.f_iv(ypt)
    jac = system.jac_iv(box)
    yrows = [[iv.mpf(float(v)) for v in row] for row in ymat]
    shift = [box[i] - ypt[i] for i in range(n)]
    zero, one = iv.mpf(0), iv.mpf(1)
    image = []
    for i in range(n):
        yi = yrows[i]
        newton = zero
        for k in range(n):
            newton = newton + yi[k] * fy[k]
        acc = zero
        for j in range(n):
            m = one if i == j else zero
            for k in range(n):
                m = m - yi[k] * jac[k][j]
            acc = acc + m * shift[j]
        image.append(ypt[i] - newton + acc)
    return image


def _inside(image, box) -> bool:
    return all(mpf(k.a) > mpf(x.a) and mpf(k.b) < mpf(x.b) for k, x in zip(image, box))


def certify_root_iv(system: IntervalSystem, approx: Sequence[float], inflations: int = 10,
                    tighten: int = 6) -> PeerResult:
    """Certify a unique root near ``approx`` at 53 bits (see the module docstring for the steps)."""
    saved = iv.prec
    iv.prec = 53
    try:
        return _certify(system, approx, inflations, tighten)
    finally:
        iv.prec = saved


def _certify(system, approx, inflations, tighten) -> PeerResult:
    n = system.n
    y = newton_polish(system, approx)
    if not np.all(np.isfinite(y)):
        return PeerResult(False, None, None, y, 0, "Newton diverged")
    try:
        ymat = np.linalg.inv(system.jac_float(y))
    except np.linalg.LinAlgError:
        return PeerResult(False, None, None, y, 0, "singular Jacobian at the approximate root")
    if not np.all(np.isfinite(ymat)):
        return PeerResult(False, None, None, y, 0, "singular Jacobian at the approximate root")
    # first radius from the Newton correction |Y F(y)|, computed in intervals (upper ends)
    fy = system.f_iv([iv.mpf(float(v)) for v in y])
    floor = [2.0 ** -41 * (abs(float(v)) + 1.0) for v in y]
    rad = []
    for i in range(n):
        corr = iv.mpf(0)
        for k in range(n):
            corr = corr + iv.mpf(float(ymat[i, k])) * fy[k]
        mag = max(abs(float(mpf(corr.a))), abs(float(mpf(corr.b))))
        rad.append(max(4.0 * mag, floor[i]))
    tests = 0
    for _ in range(inflations):
        box = [iv.mpf([float(y[i]) - rad[i], float(y[i]) + rad[i]]) for i in range(n)]
        image = krawczyk_image(system, box, y, ymat)
        tests += 1
        if _inside(image, box):
            return _tighten(system, box, image, y, ymat, tests, tighten)
        for i in range(n):
            dist = max(abs(float(mpf(image[i].a)) - y[i]), abs(float(mpf(image[i].b)) - y[i]))
            rad[i] = max(2.0 * rad[i], 1.5 * dist + floor[i])
    return PeerResult(False, None, None, y, tests, "Krawczyk test failed at 53 bits")


def _tighten(system, box, image, y, ymat, tests, rounds) -> PeerResult:
    """X <- K(X) ∩ X while each round halves the width (every accepted X passed the test)."""
    def width(b):
        return max(mpf(v.b) - mpf(v.a) for v in b)

    for _ in range(rounds):
        candidate = [iv.mpf([max(mpf(k.a), mpf(x.a)), min(mpf(k.b), mpf(x.b))]) for k, x in zip(image, box)]
        if not all(mpf(c.a) <= float(v) <= mpf(c.b) for c, v in zip(candidate, y)):
            break
        again = krawczyk_image(system, candidate, y, ymat)
        tests += 1
        if not _inside(again, candidate):
            break
        shrink = width(again) / max(width(image), mpf(2) ** -1000)
        box, image = candidate, again
        if shrink > 0.5:
            break
    as_pairs = lambda b: [(mpf(v.a), mpf(v.b)) for v in b]  # noqa: E731
    return PeerResult(True, as_pairs(box), as_pairs(image), y, tests)
