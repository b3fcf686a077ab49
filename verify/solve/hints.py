"""Unverified floating-point and midpoint hints: Newton polishing, approximate inverses, line fits.

Nothing computed here is believed: a hint only chooses where a ball test looks (the Krawczyk
point, the preconditioner, the inflation radius). Every result must pass a test in krawczyk.py.

Reproducibility rule. Hints are written into certificates (points, preconditioners, boxes inflated
around Newton points, pieces' boxes) and steer their structure (whether a box is tried, split or
accepted), so a hint must be the same bits on every CPU, BLAS/LAPACK kernel, thread count and load.
A hint is therefore computed only from operations whose result is defined bit for bit:

- IEEE 754 operations one at a time in a fixed order: CPython float scalars (no FMA contraction),
  ``math.sqrt``/``math.fsum``/``math.hypot``, numpy *elementwise* ufuncs (+ - * /, sqrt, abs,
  minimum/maximum, comparisons, nextafter), max/min/argmax reductions (exact), and ``np.bincount``
  with weights (a sequential loop) for sums;
- exact rationals, and python-flint Arb at a fixed precision (integer arithmetic: the same bits on
  every machine), rounded to doubles exactly — ``solve_float``/``inverse_float`` are flint's
  approximate LU solve at 53 bits, ``tan_float`` is Arb's tangent.

Never, for a value that can reach a certificate or steer one: ``@``/``matmul``/``dot``/``einsum`` or
``numpy.linalg`` (BLAS and LAPACK kernels differ in FMA use, blocking and threading), numpy's
transcendental ufuncs (sin, exp, log, ...: SIMD code chosen per CPU) or libm's (``math.tan``,
``x ** k`` = pow: glibc picks FMA variants per CPU; use ``tan_float``, ``power_float``), nor
add-reductions whose order numpy chooses (``np.sum``, ``mean``; use :func:`row_sums_float` or
``np.bincount``). :func:`batch_inverse_float` (for screening many boxes at once) is Gaussian
elimination in numpy elementwise operations only. numpy/BLAS remain fine for what is never written
and never steers a certificate (plots, the float search of ``search/``).
tests/cli/test_determinism.py decides catalog designs under other BLAS kernels, thread counts and
numpy SIMD levels and requires byte-identical certificates.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np
from flint import arb, arb_mat, ctx, fmpq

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

    Reproducible bit for bit (module docstring): the powers x_v^e are repeated products, each
    distinct monomial is the product of its factors in the order of the names (one elementwise
    product per factor position, over the monomials that have one), each term is its rounded
    coefficient times its monomial, and each polynomial sums its terms in their order
    (``np.bincount``: a sequential loop) — no BLAS product.
    """

    def __init__(self, polys: Sequence[TermList], nnames: int):
        self.nnames = nnames
        self.npolys = len(polys)
        index: dict[tuple[int, ...], int] = {}
        combined: dict[tuple[int, int], object] = {}   # (poly, monomial) -> exact coefficient
        for i, poly in enumerate(polys):
            for exps, coeff in zip(poly.exponents, poly.coefficients):
                k = index.setdefault(tuple(int(e) for e in exps), len(index))
                combined[(i, k)] = combined[(i, k)] + coeff if (i, k) in combined else coeff
        terms = [(i, k, _float_or_inf(c)) for (i, k), c in combined.items() if c != 0]
        self._rows = np.array([t[0] for t in terms], dtype=np.intp)
        self._coeffs = np.array([t[2] for t in terms], dtype=np.float64)
        monomials = list(index)
        self._maxdeg = max((max(e, default=0) for e in monomials), default=0)
        # monomials by decreasing factor count, so that factor position j is a prefix of them
        factors = [[(v, e) for v, e in enumerate(exps) if e] for exps in monomials]
        order = sorted(range(len(monomials)), key=lambda u: -len(factors[u]))
        rank = {u: r for r, u in enumerate(order)}
        self._cols = np.array([rank[t[1]] for t in terms], dtype=np.intp)
        self._nmonomials = len(monomials)
        self._steps = []   # per factor position j: flat indices v * (maxdeg + 1) + e into the power table
        for j in range(max((len(f) for f in factors), default=0)):
            self._steps.append(np.array([v * (self._maxdeg + 1) + e for u in order if len(factors[u]) > j
                                         for v, e in (factors[u][j],)], dtype=np.intp))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        with np.errstate(all="ignore"):
            table = np.empty((self.nnames, self._maxdeg + 1))   # table[v, e] = x_v ** e
            table[:, 0] = 1.0
            for e in range(1, self._maxdeg + 1):
                np.multiply(table[:, e - 1], x, out=table[:, e])
            flat = table.reshape(-1)
            mono = np.ones(self._nmonomials)
            if self._steps:
                first = self._steps[0]
                mono[:len(first)] = flat[first]
                for rows in self._steps[1:]:
                    k = len(rows)
                    np.multiply(mono[:k], flat[rows], out=mono[:k])
            return np.bincount(self._rows, weights=self._coeffs * mono[self._cols], minlength=self.npolys)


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
            step = solve_float(jac, f)
            if step is None:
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
    """Float inverse of a midpoint Jacobian, or None if it is singular or not finite (reproducible:
    :func:`inverse_float`)."""
    return inverse_float(jac_mid)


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
    least spread, c with a x + b y + c = 0 through the centroid, and that least singular value.

    Reproducible (module docstring): correctly rounded sums (``math.fsum``) and the closed-form
    eigenvector of the 2 x 2 scatter matrix, no LAPACK; the sign makes the larger of |a|, |b|
    positive (a positive, on a tie)."""
    pts = [(float(p[0]), float(p[1])) for p in points]
    if not pts:
        raise ValueError("fit_line needs at least one point")
    count = len(pts)
    cx = math.fsum(p[0] for p in pts) / count
    cy = math.fsum(p[1] for p in pts) / count
    dx = [p[0] - cx for p in pts]
    dy = [p[1] - cy for p in pts]
    sxx = math.fsum(u * u for u in dx)
    syy = math.fsum(v * v for v in dy)
    sxy = math.fsum(u * v for u, v in zip(dx, dy))
    half = (sxx - syy) / 2
    r = math.hypot(half, sxy)
    # the direction of largest spread (eigenvector of the larger eigenvalue), without cancellation
    ux, uy = (r + half, sxy) if half >= 0 else (sxy, r - half)
    norm = math.hypot(ux, uy)
    if not (norm > 0 and math.isfinite(norm)):
        a, b = 0.0, 1.0    # no spread (or not finite): any line through the centroid
    else:
        a, b = -uy / norm, ux / norm
    if abs(a) > abs(b) or (abs(a) == abs(b) and a != 0):
        a, b = (a, b) if a > 0 else (-a, -b)
    else:
        a, b = (a, b) if b > 0 else (-a, -b)
    along = [a * u + b * v for u, v in zip(dx, dy)]
    spread = math.sqrt(math.fsum(w * w for w in along))
    return a, b, -(a * cx + b * cy), spread


# reproducible dense linear algebra (module docstring) --------------------------------------------
HINT_PREC = 53   # bits of flint's approximate (midpoint) solve: its results are exact doubles


@functools.lru_cache(maxsize=64)
def _identity(n: int) -> arb_mat:
    eye = arb_mat(n, n)
    for i in range(n):
        eye[i, i] = 1
    return eye


def _flint_solve(n: int, a: list[float], r: int, b: list[float] | None) -> list[float] | None:
    """X (row-major, n x r) with A X = B (A and B row-major lists of finite floats; B None: the
    identity) by flint's approximate LU solve (``arb_mat.solve(algorithm="approx")``: midpoints only,
    partial pivoting, every operation rounded to ``HINT_PREC`` bits), or None when a pivot is 0 or X is
    not finite. The entries have at most 53 bits, so their conversion to doubles is exact whatever the
    rounding mode of the binding's ``float(arb)``."""
    saved = ctx.prec
    ctx.prec = HINT_PREC
    try:
        rhs = _identity(n) if b is None else arb_mat(n, r, b)
        x = arb_mat(n, n, a).solve(rhs, algorithm="approx")
    except ZeroDivisionError:
        return None
    finally:
        ctx.prec = saved
    out = [float(e) for e in x.entries()]
    return out if all(map(math.isfinite, out)) else None


def _gauss_arrays(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A batch of linear systems a X = b (``a`` (m, n, n), ``b`` (m, n, r)) by Gaussian elimination with
    partial pivoting (the first row of largest |entry|; NaN entries are never pivots) and
    column-oriented back substitution, in numpy elementwise operations only; returns (X, ok), X
    meaningful where ok (no vanishing pivot). Each system's result does not depend on the others."""
    m, n = a.shape[0], a.shape[1]
    w = np.concatenate([np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)], axis=2)
    ok = np.ones(m, dtype=bool)
    batch = np.arange(m)
    with np.errstate(all="ignore"):
        for k in range(n):
            col = np.abs(w[:, k:, k])
            col[np.isnan(col)] = -1.0
            p = col.argmax(axis=1)                  # the first of the largest
            ok &= col[batch, p] > 0.0
            p += k
            pivot_rows = w[batch, p].copy()
            w[batch, p] = w[:, k]
            w[:, k] = pivot_rows
            if k + 1 < n:
                f = w[:, k + 1:, k] / w[:, k, k][:, None]
                w[:, k + 1:, k + 1:] -= f[:, :, None] * w[:, k, None, k + 1:]
        x = w[:, :, n:].copy()
        for i in range(n - 1, -1, -1):
            x[:, i] /= w[:, i, i][:, None]
            if i:
                x[:, :i] -= w[:, :i, i][:, :, None] * x[:, i, None, :]
    return x, ok


def _finite_list(a: np.ndarray) -> list[float] | None:
    values = a.reshape(-1).tolist()
    return values if all(map(math.isfinite, values)) else None


def solve_float(a, b) -> np.ndarray | None:
    """x with a x = b (``b`` a vector or a matrix of columns), reproducibly (flint's approximate solve
    at 53 bits); None when ``a`` or ``b`` is not finite, a pivot vanishes, or x is not finite."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    n = a.shape[0] if a.ndim == 2 else -1
    r = 1 if b.ndim == 1 else (b.shape[1] if b.ndim == 2 else -1)
    if a.shape != (n, n) or r < 0 or b.shape[0] != n:
        raise ValueError(f"solve_float needs a square matrix and a right-hand side of as many rows, got "
                         f"{a.shape} and {b.shape}")
    if n == 0:
        return np.zeros(b.shape)
    flat_a, flat_b = _finite_list(a), _finite_list(b)
    if flat_a is None or flat_b is None:
        return None
    x = _flint_solve(n, flat_a, r, flat_b)
    return None if x is None else np.array(x, dtype=np.float64).reshape(b.shape)


def inverse_float(a) -> np.ndarray | None:
    """The inverse of ``a`` (as :func:`solve_float` with the identity), or None."""
    a = np.asarray(a, dtype=np.float64)
    n = a.shape[0] if a.ndim == 2 else -1
    if a.shape != (n, n):
        raise ValueError(f"inverse_float needs a square matrix, got shape {a.shape}")
    if n == 0:
        return np.zeros((0, 0))
    flat = _finite_list(a)
    x = None if flat is None else _flint_solve(n, flat, n, None)
    return None if x is None else np.array(x, dtype=np.float64).reshape(n, n)


def _gauss_inverse_scalar(rows: list[list[float]]) -> list[list[float]] | None:
    """The inverse of one matrix (rows of Python floats) by the elimination of :func:`_gauss_arrays`
    (b the identity), operation for operation in CPython float scalars (IEEE round-to-nearest, no FMA:
    the same bits), or None where _gauss_arrays finds a vanishing pivot (its ok False)."""
    n = len(rows)
    w = [list(row) + [1.0 if j == i else 0.0 for j in range(n)] for i, row in enumerate(rows)]
    width = 2 * n
    for k in range(n):
        best, p = -1.0, k
        for i in range(k, n):          # the first of the largest |entry| (a NaN counts as -1)
            v = abs(w[i][k])
            if v != v:
                v = -1.0
            if v > best:
                best, p = v, i
        if not best > 0.0:
            return None
        w[k], w[p] = w[p], w[k]
        pivot_row, pivot = w[k], w[k][k]
        for i in range(k + 1, n):
            row = w[i]
            f = row[k] / pivot
            for j in range(k + 1, width):
                row[j] = row[j] - f * pivot_row[j]
    x = [w[i][n:] for i in range(n)]
    for i in range(n - 1, -1, -1):
        d = w[i][i]
        xi = x[i] = [v / d for v in x[i]]
        for r in range(i):
            c = w[r][i]
            x[r] = [u - c * v for u, v in zip(x[r], xi)]
    return x


def _scalar_inverses_cheaper(m: int, n: int) -> bool:
    """Whether m matrices n x n cost less in float scalars than in arrays (a speed choice only: both
    give the same bits). Measured, n = 8: scalars ~100 us per matrix, arrays ~280 us per stack of a few;
    n = 4: 43 us, 160 us."""
    return m * (n ** 3 / 5 + 25) < 35 * n


def batch_inverse_float(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses of a stack ``a`` (m, n, n) by :func:`_gauss_arrays` (numpy elementwise, for screening
    many boxes at once; a stack of a few small matrices by :func:`_gauss_inverse_scalar`, the same
    bits): (inverses, ok); ok is False where a matrix or its inverse is not finite or a
    pivot vanishes."""
    a = np.asarray(a, dtype=np.float64)
    m, n = a.shape[0], a.shape[1]
    finite = np.logical_and.reduce(np.isfinite(a.reshape(m, -1)), axis=1)
    if _scalar_inverses_cheaper(m, n):
        inv = np.zeros((m, n, n))
        ok = np.zeros(m, dtype=bool)
        for k, (matrix, fin) in enumerate(zip(a.tolist(), finite.tolist())):
            x = _gauss_inverse_scalar(matrix) if fin else None
            if x is not None:
                inv[k] = x
                ok[k] = bool(np.all(np.isfinite(inv[k])))
        return inv, ok
    inv, ok = _gauss_arrays(np.where(finite[:, None, None], a, 1.0), np.eye(n)[None].repeat(m, axis=0))
    ok &= finite & np.logical_and.reduce(np.isfinite(inv.reshape(m, -1)), axis=1)
    return inv, ok


def row_sums_float(a: np.ndarray) -> np.ndarray:
    """Sums over the last axis, added in index order (elementwise operations only)."""
    a = np.asarray(a, dtype=np.float64)
    total = a[..., 0].copy()
    for j in range(1, a.shape[-1]):
        total += a[..., j]
    return total


def sum_in_order(values) -> float:
    """0.0 + v_0 + v_1 + ... added left to right, one IEEE addition each: the bits of the built-in ``sum``
    of floats up to Python 3.11 (from 3.12 ``sum`` is compensated, so its bits depend on the interpreter)."""
    total = 0.0
    for v in values:
        total += v
    return total


def matvec_float(a, x) -> np.ndarray:
    """a x with each row summed in column order (``np.bincount``: a sequential loop), reproducibly."""
    a = np.asarray(a, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    n, m = a.shape
    with np.errstate(all="ignore"):
        return np.bincount(np.repeat(np.arange(n), m), weights=(a * x[None, :]).reshape(-1), minlength=n)


# libm-free scalar helpers (module docstring) ---------------------------------------------------------
def tan_float(x: float) -> float:
    """tan(x) of a float x: the double nearest to Arb's 128-bit midpoint — the same bits on every CPU
    (``math.tan`` is libm's, whose variant glibc picks per CPU). NaN when x is not finite."""
    x = float(x)
    if not math.isfinite(x):
        return math.nan
    with workprec(128):
        t = arb(x).tan()
    man, exp = t.mid().man_exp()
    man, exp = int(man), int(exp)
    return float(Fraction(man * 2 ** exp) if exp >= 0 else Fraction(man, 2 ** -exp))


def power_float(x: float, k: int) -> float:
    """x ** k for an integer k >= 0 as k - 1 float products from the left (``x ** k`` calls libm's pow)."""
    if k < 0:
        raise ValueError(f"power_float needs k >= 0, got {k}")
    x = float(x)
    out = 1.0
    for _ in range(k):
        out = out * x
    return out
