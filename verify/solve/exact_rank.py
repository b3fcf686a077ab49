"""Exact rank of a rational matrix with python-flint, with the witnesses a ``rank`` certificate needs.

For M (m x n over Q) of rank r the certificate holds

* a non-zero r x r minor: rows R = the pivot columns of rref(M^T) (r independent rows) and columns
  C = the pivot columns of rref(M) (r independent columns). M[R, C] is non-singular: the columns C
  span the column space, so M = M[:, C] X for some X, and rank M[R, :] = r = rank(M[R, C] X)
  forces rank M[R, C] = r. So rank M >= r;
* a kernel basis: for each free (non-pivot) column f of rref(M) the vector with v_f = 1,
  v_{pivot_i} = -rref[i, f] and 0 elsewhere; M v = 0, and on the free coordinates the n - r vectors
  are the identity matrix, a non-zero minor: they are independent, so rank M <= n - (n - r) = r.

Everything is exact (``fmpq_mat``), and both witnesses are re-verified here before a result is
returned; the checker verifies them again with ``Fraction`` arithmetic.

Screw systems: the rows are twists (or wrenches) in Pluecker coordinates (w; v). A wrench is
reciprocal to every twist iff T Delta w = 0 with Delta swapping the two halves, so the reciprocal
system is Delta ker(T) (:func:`reciprocal_screws`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from flint import fmpq, fmpq_mat

from ..arith.numbers import exact_rational
from ..errors import InputError

__all__ = ["RankResult", "exact_rank", "reciprocal_screws", "as_matrix"]


@dataclass(frozen=True)
class RankResult:
    """rank(matrix) = rank exactly; ``rows`` x ``cols`` is a non-singular minor; ``kernel`` is a basis of
    the right kernel, non-singular on the coordinates ``kernel_cols``."""

    matrix: tuple[tuple[fmpq, ...], ...]
    rank: int
    rows: tuple[int, ...]
    cols: tuple[int, ...]
    kernel: tuple[tuple[fmpq, ...], ...]
    kernel_cols: tuple[int, ...]

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.matrix), len(self.matrix[0])


def as_matrix(rows: Sequence[Sequence], field: str = "matrix") -> tuple[tuple[fmpq, ...], ...]:
    """Exact rows (int, Fraction, fmpq, fmpz or number strings of the grammar of docs/formats.md)."""
    out = tuple(tuple(exact_rational(v, f"{field}[{i}][{j}]") for j, v in enumerate(row)) for i, row in enumerate(rows))
    if not out or not out[0]:
        raise InputError("a matrix needs at least one row and one column", field=field)
    if any(len(row) != len(out[0]) for row in out):
        raise InputError("rows of different lengths", field=field)
    return out


def _pivots(reduced: fmpq_mat, rank: int) -> list[int]:
    out = []
    for i in range(rank):
        out.append(next(j for j in range(reduced.ncols()) if reduced[i, j] != 0))
    return out


def exact_rank(rows: Sequence[Sequence]) -> RankResult:
    """The exact rank of a rational matrix, a non-zero maximal minor and a kernel basis."""
    matrix = as_matrix(rows)
    m, n = len(matrix), len(matrix[0])
    M = fmpq_mat(m, n, [v for row in matrix for v in row])
    reduced, r = M.rref()
    cols = _pivots(reduced, r)
    reduced_t, rt = M.transpose().rref()
    rows_ = _pivots(reduced_t, rt)
    if rt != r or (r and fmpq_mat(r, r, [matrix[i][j] for i in rows_ for j in cols]).det() == 0):
        raise ArithmeticError("internal: the pivot minor is singular")   # cannot happen (see module doc)
    free = [j for j in range(n) if j not in cols]
    kernel = []
    for f in free:
        v = [fmpq(0)] * n
        v[f] = fmpq(1)
        for i, p in enumerate(cols):
            v[p] = -reduced[i, f]
        kernel.append(tuple(v))
    if kernel and any(x != 0 for x in (M * fmpq_mat(n, len(kernel), [kernel[k][j] for j in range(n)
                                                                      for k in range(len(kernel))])).entries()):
        raise ArithmeticError("internal: a kernel vector is not in the kernel")
    return RankResult(matrix, r, tuple(rows_), tuple(cols), tuple(kernel), tuple(free))


def reciprocal_screws(twists: Sequence[Sequence]) -> tuple[RankResult, tuple[tuple[fmpq, ...], ...]]:
    """The rank of a screw system (rows (w; v), 6 columns) and a basis of its reciprocal system."""
    result = exact_rank(twists)
    if result.shape[1] != 6:
        raise InputError(f"screws have 6 Pluecker coordinates, got {result.shape[1]}", field="twists")
    return result, tuple(tuple(v[3:]) + tuple(v[:3]) for v in result.kernel)
