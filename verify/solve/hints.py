"""Unverified floating-point and midpoint hints: Newton polishing and approximate inverses.

Nothing computed here is believed: a hint only chooses where a ball test looks (the Krawczyk
point, the preconditioner, the inflation radius). Every result must pass a test in krawczyk.py.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from flint import arb, arb_mat, fmpq

from ..arith.arbfun import float_to_fmpq
from ..arith.polynomial import PolySystem, TermList
from ..arith.precision import workprec


def _float_or_inf(q) -> float:
    """float(q), or ±inf beyond the float range (a hint may overflow; it must not crash)."""
    try:
        return float(q)
    except OverflowError:
        return float("inf") if q > 0 else float("-inf")


class FloatProgram:
    """Float64 evaluation of term lists at a point (round-to-nearest: a hint, not an enclosure).

    All distinct monomials are evaluated once as one array product; the polynomials are then one
    (dense) coefficient-matrix product, so a Jacobian of n² entries costs about as much as F.
    """

    def __init__(self, polys: Sequence[TermList], nnames: int):
        self.nnames = nnames
        index: dict[tuple[int, ...], int] = {}
        rows, cols, vals = [], [], []
        for i, poly in enumerate(polys):
            for exps, coeff in zip(poly.exponents, poly.coefficients):
                k = index.setdefault(tuple(exps), len(index))
                rows.append(i)
                cols.append(k)
                vals.append(_float_or_inf(coeff))
        self._exps = np.array(list(index), dtype=np.int64).reshape(-1, nnames)
        self._maxdeg = int(self._exps.max()) if self._exps.size else 0
        self._cols = np.arange(nnames)
        self._coeffs = np.zeros((len(polys), len(index)))
        np.add.at(self._coeffs, (np.array(rows, dtype=np.int64), np.array(cols, dtype=np.int64)), vals)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        with np.errstate(all="ignore"):
            # table[v, e] = x_v ** e, then every monomial is one gather and one product
            table = np.cumprod(np.concatenate([np.ones((self.nnames, 1)),
                                               np.repeat(x[:, None], self._maxdeg, axis=1)], axis=1), axis=1)
            monomials = np.prod(table[self._cols, self._exps], axis=1)
            return self._coeffs @ monomials


@dataclass
class FloatSystem:
    """Float evaluators of F and of the Jacobian of a PolySystem (parameters fixed at floats)."""

    system: PolySystem

    def __post_init__(self):
        n = len(self.system.names)
        self.f = FloatProgram(self.system.term_lists, n)
        self.j = FloatProgram(self.system.jacobian_term_lists, n)

    def residual(self, x: np.ndarray, params: np.ndarray) -> np.ndarray:
        return self.f(np.concatenate([x, params]))

    def jacobian(self, x: np.ndarray, params: np.ndarray) -> np.ndarray:
        s = self.system
        return self.j(np.concatenate([x, params])).reshape(s.neqs, s.nvars)


def float_systems(system: PolySystem) -> FloatSystem:
    cached = system.__dict__.get("_float_system")
    if cached is None:
        cached = FloatSystem(system)
        object.__setattr__(system, "_float_system", cached)
    return cached


def newton_float(system: PolySystem, x0: Sequence[float], params: Sequence[float] = (),
                 iterations: int = 30, tol: float = 1e-15) -> tuple[np.ndarray, bool]:
    """Float Newton from x0; returns (x, converged). A hint only.

    Converged: the step fell below ``tol`` relative to |x|, or it stopped shrinking (by half) once
    below 1e-8 relative — the float noise floor of an ill-conditioned system, where more steps only
    wander.
    """
    fs = float_systems(system)
    x = np.array(x0, dtype=np.float64)
    p = np.array(params, dtype=np.float64)
    previous = np.inf
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            f = fs.residual(x, p)
            jac = fs.jacobian(x, p)
            if not (np.all(np.isfinite(f)) and np.all(np.isfinite(jac))):
                return x, False
            try:
                step = np.linalg.solve(jac, f)
            except np.linalg.LinAlgError:
                return x, False
            size = float(np.max(np.abs(step))) if step.size else 0.0
            scale = 1.0 + float(np.max(np.abs(x)))
            if not np.isfinite(size):
                return x, False
            if size <= 1e-8 * scale and size > previous / 2:
                return x, True  # stalled at the noise floor: keep the better iterate
            x = x - step
            if size <= tol * scale:
                return x, True
            previous = size
    return x, bool(previous <= 1e-8 * (1.0 + float(np.max(np.abs(x)))))


def newton_midpoint(system: PolySystem, x0: Sequence[fmpq], params: Sequence[fmpq], prec: int,
                    iterations: int = 12) -> list[fmpq]:
    """Newton steps in Arb midpoint arithmetic at ``prec`` bits (for the precision ladder); a hint."""
    x = [fmpq(v) if not isinstance(v, fmpq) else v for v in x0]
    with workprec(prec):
        for _ in range(iterations):
            fx = system.evaluate_exact(x, params)
            vals = [arb(v) for v in x] + [arb(v) for v in params]
            jac = system.jacobian_arb(vals)
            try:
                step = jac.solve(arb_mat(len(fx), 1, [arb(v) for v in fx]))
            except (ZeroDivisionError, ValueError):
                return x
            new = []
            for i, v in enumerate(x):
                mid = step[i, 0].mid()
                if not mid.is_finite():
                    return x
                m, e = mid.man_exp()
                new.append(v - fmpq(m) * (fmpq(2) ** e if e >= 0 else fmpq(1, 2 ** (-e))))
            x = [_round_bits(v, prec + 8) for v in new]
    return x


def midpoint_inverse(jac_mid: np.ndarray) -> np.ndarray | None:
    """Float inverse of a midpoint Jacobian, or None if it is singular or not finite."""
    if not np.all(np.isfinite(jac_mid)):
        return None
    try:
        inv = np.linalg.inv(jac_mid)
    except np.linalg.LinAlgError:
        return None
    return inv if np.all(np.isfinite(inv)) else None


def arb_midpoint_inverse(jac: arb_mat, prec: int) -> list[list[fmpq]] | None:
    """Inverse of the midpoint of an arb matrix at ``prec`` bits, as exact dyadics; None if singular."""
    n = jac.nrows()
    with workprec(prec):
        mid = arb_mat(n, n, [jac[i, j].mid() for i in range(n) for j in range(n)])
        try:
            inv = mid.inv()
        except (ZeroDivisionError, ValueError):
            return None
        out = []
        for i in range(n):
            row = []
            for j in range(n):
                m = inv[i, j].mid()
                if not m.is_finite():
                    return None
                man, e = m.man_exp()
                row.append(_round_bits(fmpq(man) * (fmpq(2) ** e if e >= 0 else fmpq(1, 2 ** (-e))), prec))
            out.append(row)
    return out


def floats_to_fmpq_matrix(matrix: np.ndarray) -> list[list[fmpq]]:
    return [[float_to_fmpq(float(v)) for v in row] for row in matrix]


def _round_bits(q: fmpq, bits: int) -> fmpq:
    from ..arith.box import _round_dyadic

    return _round_dyadic(q, bits, down=True)


def fit_line(points) -> tuple[float, float, float, float]:
    """Total least squares through float points (a hint): the unit normal (a, b) of the direction of
    least spread, c with a x + b y + c = 0 through the centroid, and that least singular value."""
    pts = np.asarray(points, dtype=np.float64)
    centre = pts.mean(axis=0)
    _, sv, vt = np.linalg.svd(pts - centre, full_matrices=False)
    a, b = vt[-1]
    return float(a), float(b), float(-(a * centre[0] + b * centre[1])), float(sv[-1])
