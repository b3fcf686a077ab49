"""Batched float evaluation of a polynomial system and its Jacobian at many points at once (numpy).

Untrusted and not bit-reproducible across BLAS kernels (matrix products): for the search only. The
exact system is verify/'s :class:`~kinecert.verify.arith.polynomial.PolySystem`; this module compiles
its term lists once into a factor table and sparse coefficient matrices, so that F(X) and F'(X) for
S points are one power table, a few gathers (one per variable of the longest monomial) and sparse
matrix products.

Block-arrow Jacobians (:meth:`BatchedSystem.arrow`): in the synthesis systems every precision point
adds its own unknowns (angles) and equations, and the equations of point k involve only the shared
(structural) unknowns and the unknowns of point k. Then J is K blocks [A_k | B_k] (rows of point k;
columns: the shared unknowns, then point k's own), and only those blocks are evaluated and stored.

:func:`system_builder` is the preamble every synthesis system of search/ shares: the unknowns that
are not fixed become generators, the fixed ones exact constants.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Mapping, Sequence

import numpy as np
from flint import fmpq

from kinecert.verify.arith.polynomial import PolySystem


def exact(q: Fraction | int) -> fmpq:
    """A rational as a flint ``fmpq``."""
    q = Fraction(q)
    return fmpq(q.numerator, q.denominator)


def system_builder(names: Sequence[str], fixed: Mapping[str, Fraction] | None = None
                   ) -> tuple[object, dict, Callable[[str], object]]:
    """The context of ``names`` (the unknowns left free), its generators by name, and ``v(name)``: the
    generator of a free unknown or the exact constant of a ``fixed`` one (a KeyError for any other)."""
    fixed = dict(fixed or {})
    ctx = PolySystem.make_context(names)
    gens = dict(zip(names, ctx.gens()))

    def v(name: str):
        if name in fixed:
            return ctx.constant(exact(fixed[name]))
        return gens[name]

    return ctx, gens, v


@dataclass(frozen=True)
class ArrowLayout:
    """J is K blocks of ``rows`` equations each; block k's columns are the ``shared`` first unknowns and
    its own ``own`` unknowns (numbers shared + k·own .. shared + (k+1)·own − 1). Equations in order."""

    shared: int
    blocks: int
    rows: int
    own: int

    @property
    def width(self) -> int:
        return self.shared + self.own


class BatchedSystem:
    """F and F' of a PolySystem at S points: ``evaluate(X)`` with X of shape (S, n) returns
    F (S, m) and J (S, m, n). Parameters are fixed at ``params`` (floats), in the system's order."""

    def __init__(self, system: PolySystem, params: Sequence[float] = ()):
        if len(params) != system.nparams:
            raise ValueError(f"expected {system.nparams} parameter values, got {len(params)}")
        self.system = system
        self.nvars, self.neqs = system.nvars, system.neqs
        self.params = np.asarray(params, dtype=np.float64)
        index: dict[tuple[int, ...], int] = {}
        self._f_terms, self._j_terms = [], []
        for row, poly in enumerate(system.term_lists):
            for exps, coeff in zip(poly.exponents, poly.coefficients):
                self._f_terms.append((row, index.setdefault(tuple(exps), len(index)), float(coeff)))
        for row, poly in enumerate(system.jacobian_term_lists):
            for exps, coeff in zip(poly.exponents, poly.coefficients):
                self._j_terms.append((row, index.setdefault(tuple(exps), len(index)), float(coeff)))
        nnames = len(system.names)
        self.exponents = np.array(list(index), dtype=np.intp).reshape(len(index), nnames)
        self.maxdeg = int(self.exponents.max()) if self.exponents.size else 0
        self.cf = np.zeros((self.neqs, len(index)))
        for r, k, c in self._f_terms:
            self.cf[r, k] += c
        from scipy import sparse   # the coefficient matrices are sparse: products cost nnz x S

        rows, cols, vals = zip(*self._j_terms) if self._j_terms else ((), (), ())
        self._cf_t = sparse.csr_matrix(self.cf.T)
        self._cj = sparse.csr_matrix((vals, (rows, cols)), shape=(self.neqs * self.nvars, len(index)))
        # factors: monomial k is the product of table[name_i, e_i] over its (at most ``nfactors``) names;
        # the missing factors point at the constant 1 (column 0 of name 0's powers)
        width = self.maxdeg + 1
        per = [[v * width + int(e) for v, e in enumerate(row) if e > 0] for row in self.exponents]
        self.nfactors = max((len(p) for p in per), default=0)
        self._factors = np.zeros((self.nfactors, len(per)), dtype=np.intp)
        for k, p in enumerate(per):
            self._factors[:len(p), k] = p
        self._arrow: dict[int, tuple[ArrowLayout, object] | None] = {}

    # values --------------------------------------------------------------------------------------------
    def monomials(self, X: np.ndarray) -> np.ndarray:
        """Every monomial at every row of X: (S, number of monomials)."""
        S = X.shape[0]
        full = np.concatenate([X, np.broadcast_to(self.params, (S, len(self.params)))], axis=1)
        table = np.empty((S, full.shape[1], self.maxdeg + 1))
        table[:, :, 0] = 1.0
        for e in range(1, self.maxdeg + 1):
            table[:, :, e] = table[:, :, e - 1] * full
        table = table.reshape(S, -1)
        if self.nfactors == 0:
            return np.ones((S, self._factors.shape[1]))
        mono = table[:, self._factors[0]]
        for f in range(1, self.nfactors):
            mono *= table[:, self._factors[f]]
        return mono

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X = np.asarray(X, dtype=np.float64)
        with np.errstate(all="ignore"):
            mono = self.monomials(X)
            F = np.asarray(self._cf_t.T @ mono.T).T
            J = np.asarray(self._cj @ mono.T).T.reshape(X.shape[0], self.neqs, self.nvars)
        return F, J

    def residual(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=np.float64)
        with np.errstate(all="ignore"):
            return np.asarray(self._cf_t.T @ self.monomials(X).T).T

    # block-arrow Jacobians -------------------------------------------------------------------------------
    def arrow(self, shared: int) -> ArrowLayout | None:
        """The block-arrow layout of J with the first ``shared`` unknowns shared, or None when the
        sparsity of J has no such layout (equations and own unknowns of a block must be consecutive,
        and all blocks the same size)."""
        if shared not in self._arrow:
            self._arrow[shared] = self._find_arrow(shared)
        got = self._arrow[shared]
        return None if got is None else got[0]

    def _find_arrow(self, shared: int):
        m, n = self.neqs, self.nvars
        if not 0 <= shared < n or m == 0:
            return None
        uses: list[set[int]] = [set() for _ in range(m)]
        for r, _, c in self._j_terms:
            if c != 0:
                uses[r // n].add(r % n)
        own = [sorted(v for v in u if v >= shared) for u in uses]
        if any(not o for o in own):
            return None                     # an equation of the shared unknowns alone
        # blocks: rows joined by a common own unknown (union-find over the rows)
        parent = list(range(m))

        def root(r):
            while parent[r] != r:
                parent[r] = parent[parent[r]]
                r = parent[r]
            return r

        first_row: dict[int, int] = {}
        for r, o in enumerate(own):
            for v in o:
                q = first_row.setdefault(v, r)
                parent[root(r)] = root(q)
        groups: dict[int, list[int]] = {}
        for r in range(m):
            groups.setdefault(root(r), []).append(r)
        K = len(groups)
        if m % K or (n - shared) % K:
            return None
        rows, width = m // K, (n - shared) // K
        for k, r0 in enumerate(range(0, m, rows)):
            block = groups.get(root(r0), [])
            if block != list(range(r0, r0 + rows)):
                return None
            cols = set().union(*(own[r] for r in block))
            if not cols <= set(range(shared + k * width, shared + (k + 1) * width)):
                return None
        layout = ArrowLayout(shared, K, rows, width)
        from scipy import sparse

        rr, cc, vv = [], [], []
        for r, mono, c in self._j_terms:
            eq, var = divmod(r, n)
            k = eq // rows
            col = var if var < shared else shared + var - (shared + k * width)
            rr.append(eq * layout.width + col)
            cc.append(mono)
            vv.append(c)
        cjb = sparse.csr_matrix((vv, (rr, cc)), shape=(m * layout.width, self._factors.shape[1]))
        return layout, cjb

    def evaluate_blocks(self, X: np.ndarray, shared: int) -> tuple[np.ndarray, np.ndarray]:
        """F (S, m) and the Jacobian blocks (S, K, rows, shared + own) of :meth:`arrow` (which must exist)."""
        layout = self.arrow(shared)
        if layout is None:
            raise ValueError(f"the Jacobian has no block-arrow layout with {shared} shared unknowns")
        cjb = self._arrow[shared][1]
        X = np.asarray(X, dtype=np.float64)
        with np.errstate(all="ignore"):
            mono_t = self.monomials(X).T
            F = np.asarray(self._cf_t.T @ mono_t).T
            Jb = np.asarray(cjb @ mono_t).T.reshape(X.shape[0], layout.blocks, layout.rows, layout.width)
        return F, Jb
