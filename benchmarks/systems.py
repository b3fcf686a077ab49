"""The benchmark systems: 3-RPR forward kinematics and a seeded family of square quadratic systems
with a planted, exact, regular rational root.

Each system is given three ways, built here independently of kinecert so that the peers do not
share kinecert's parser or term compiler:

- ``equations``: the text kinecert parses (``PolySystem.from_strings``);
- ``polys``: the expanded exact polynomial of every equation, ``{exponents: Fraction}`` (the
  mpmath.iv peer evaluates these, exactly as kinecert evaluates its expanded ``fmpq_mpoly``);
- ``f`` / ``jac``: plain numpy residual and analytic Jacobian, what a scipy user would write.

:func:`check_consistency` evaluates all three at a rational point (exact rationals against the
kinecert system, floats against ``f``/``jac``) so that every tool is timed on the same equations.

The planted family ("planted quadratic", :func:`planted_quadratic`)
-------------------------------------------------------------------
For n unknowns x_0..x_{n-1} and a seed::

    F_i(x) = x_i^2 + sum_{j in N(i)} a_ij x_j - b_i,     N(i) = {i, i+1, i+2 (mod n)} ∪ {k_i}

with k_i a seeded random index, a_ij = p/q (p in [-4, 4] \\ {0}, q in {1, 2, 4}), a planted root
r_i = p/q (q in {1..5}, |r_i| <= 2, so most r_i are not dyadic and no float hits them) and
b_i = r_i^2 + sum_j a_ij r_j, exact. The Jacobian at r is J = 2 diag(r) + A; a draw is kept only
if det J != 0 (exact, Fraction elimination) and cond_2(J) < 1e4 (float), so r is a regular root
at a moderate condition number; otherwise the next sub-seed is drawn (deterministic). Each
equation has at most 6 terms and each Jacobian row at most 4 non-zeros ("sparse-ish").
Generation uses Python's ``random.Random(seed)``; the JSON records a SHA-256 fingerprint of the
equation text so that a change of the generator shows up in the results.
"""

from __future__ import annotations

import hashlib
import math
import random
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable, Sequence

import numpy as np

Poly = dict  # {tuple[int, ...]: Fraction}, the expanded exact polynomial


@dataclass
class BenchSystem:
    """One square benchmark system, in the three forms described in the module docstring."""

    name: str
    variables: tuple[str, ...]
    equations: tuple[str, ...]
    polys: tuple[Poly, ...]
    f: Callable[[np.ndarray], np.ndarray]
    jac: Callable[[np.ndarray], np.ndarray]
    roots: tuple[tuple[float, ...], ...]          # float approximations of the known roots
    exact_roots: tuple[tuple[Fraction, ...], ...] = ()
    description: str = ""
    meta: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(self.variables)

    def fingerprint(self) -> str:
        text = ";".join(self.variables) + "|" + ";".join(self.equations)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def start(self, root_index: int, perturbation: float = 1e-8, seed: int = 0) -> list[float]:
        """The shared starting point: the root moved by +-perturbation in every coordinate (seeded signs)."""
        rng = random.Random(1000 * seed + root_index)
        return [v + perturbation * rng.choice((-1.0, 1.0)) for v in self.roots[root_index]]


# a tiny exact polynomial ring, used only to expand the 3-RPR equations -----------------------------
class _P:
    """Expanded polynomial with Fraction coefficients over ``nvars`` unknowns (+, -, *, ** only)."""

    def __init__(self, terms: Poly, nvars: int):
        self.t = {e: c for e, c in terms.items() if c != 0}
        self.nvars = nvars

    @classmethod
    def var(cls, k: int, nvars: int) -> "_P":
        return cls({tuple(1 if i == k else 0 for i in range(nvars)): Fraction(1)}, nvars)

    def _lift(self, other) -> "_P":
        if isinstance(other, _P):
            return other
        return _P({(0,) * self.nvars: Fraction(other)}, self.nvars)

    def __add__(self, other):
        other = self._lift(other)
        out = dict(self.t)
        for e, c in other.t.items():
            out[e] = out.get(e, Fraction(0)) + c
        return _P(out, self.nvars)

    __radd__ = __add__

    def __neg__(self):
        return _P({e: -c for e, c in self.t.items()}, self.nvars)

    def __sub__(self, other):
        return self + (-self._lift(other))

    def __rsub__(self, other):
        return self._lift(other) - self

    def __mul__(self, other):
        other = self._lift(other)
        out: Poly = {}
        for e1, c1 in self.t.items():
            for e2, c2 in other.t.items():
                e = tuple(a + b for a, b in zip(e1, e2))
                out[e] = out.get(e, Fraction(0)) + c1 * c2
        return _P(out, self.nvars)

    __rmul__ = __mul__

    def __pow__(self, k: int):
        out = self._lift(1)
        for _ in range(k):
            out = out * self
        return out


def poly_eval(poly: Poly, point: Sequence) -> object:
    """Evaluate an expanded polynomial at ``point`` in whatever arithmetic the values carry."""
    total = 0
    for exps, coeff in poly.items():
        term = coeff
        for v, e in zip(point, exps):
            if e:
                term = term * v ** e
        total = total + term
    return total


def float_newton(f, jac, x0, iterations: int = 30) -> np.ndarray:
    """Plain float Newton x <- x - J(x)^-1 F(x), stopping when the step is tiny or stops shrinking
    (the float noise floor). No guarantee of anything: the peers' float solve and polish."""
    x = np.array(x0, dtype=np.float64)
    last = np.inf
    for _ in range(iterations):
        step = np.linalg.solve(jac(x), f(x))
        size = float(np.max(np.abs(step)))
        x = x - step
        if size <= 1e-15 * (1.0 + float(np.max(np.abs(x)))) or size >= 0.5 * last:
            break
        last = size
    return x


def poly_derivative(poly: Poly, k: int) -> Poly:
    out: Poly = {}
    for exps, coeff in poly.items():
        e = exps[k]
        if e:
            new = exps[:k] + (e - 1,) + exps[k + 1:]
            out[new] = out.get(new, Fraction(0)) + coeff * e
    return {e: c for e, c in out.items() if c != 0}


# 3-RPR forward kinematics ------------------------------------------------------------------------
RPR_EQUATIONS = (
    "x^2 + y^2 - 50",
    "(x + 4*c - 10)^2 + (y + 4*s)^2 - 26",
    "(x + 2*c - 2*s - 3)^2 + (y + 2*s + 2*c - 10)^2 - 25",
    "c^2 + s^2 - 1",
)
RPR_THETA2 = -0.8067834380
RPR_DOMAIN = ((-20, 20), (-20, 20), (Fraction(-9, 8), Fraction(9, 8)), (Fraction(-9, 8), Fraction(9, 8)))


def _rpr_residual(x, y, c, s):
    """The 3-RPR equations as arithmetic (shared by the exact expansion and the float residual)."""
    return [
        x ** 2 + y ** 2 - 50,
        (x + 4 * c - 10) ** 2 + (y + 4 * s) ** 2 - 26,
        (x + 2 * c - 2 * s - 3) ** 2 + (y + 2 * s + 2 * c - 10) ** 2 - 25,
        c ** 2 + s ** 2 - 1,
    ]


def _rpr_f(v: np.ndarray) -> np.ndarray:
    x, y, c, s = v
    return np.array(_rpr_residual(x, y, c, s))


def _rpr_jac(v: np.ndarray) -> np.ndarray:
    x, y, c, s = v
    u2, v2 = x + 4 * c - 10, y + 4 * s
    u3, v3 = x + 2 * c - 2 * s - 3, y + 2 * s + 2 * c - 10
    return np.array([
        [2 * x, 2 * y, 0.0, 0.0],
        [2 * u2, 2 * v2, 8 * u2, 8 * v2],
        [2 * u3, 2 * v3, 4 * u3 + 4 * v3, -4 * u3 + 4 * v3],
        [0.0, 0.0, 2 * c, 2 * s],
    ])


def three_rpr() -> BenchSystem:
    """Planar 3-RPR forward kinematics: base (0,0), (10,0), (3,10); platform (0,0), (4,0), (2,2);
    squared leg lengths 50, 26, 25; unknowns x, y, c = cos θ, s = sin θ. Two real poses."""
    gens = [_P.var(k, 4) for k in range(4)]
    polys = tuple(p.t for p in _rpr_residual(*gens))
    roots = ((5.0, 5.0, 1.0, 0.0),
             (3.369707132, 6.216516219, math.cos(RPR_THETA2), math.sin(RPR_THETA2)))
    return BenchSystem("3-RPR FK", ("x", "y", "c", "s"), RPR_EQUATIONS, polys, _rpr_f, _rpr_jac, roots,
                       exact_roots=((Fraction(5), Fraction(5), Fraction(1), Fraction(0)),),
                       description="planar 3-RPR forward kinematics (4 unknowns, 2 real poses)")


# the same 3-RPR, lifted (as verify/robots/model.py forward_kinematics(formulation="lifted") writes it):
# the leg vectors e_2, e_3 as unknowns with linear equations and |e_i|^2 - l_i^2 = 0; leg 1, at platform
# point (0, 0), keeps x^2 + y^2 - 50 (its leg vector is (x, y))
RPR_LIFTED_VARIABLES = ("x", "y", "c", "s", "e2x", "e2y", "e3x", "e3y")
RPR_LIFTED_EQUATIONS = (
    "x^2 + y^2 - 50",
    "e2x - (x + 4*c - 10)", "e2y - (y + 4*s)", "e2x^2 + e2y^2 - 26",
    "e3x - (x + 2*c - 2*s - 3)", "e3y - (y + 2*s + 2*c - 10)", "e3x^2 + e3y^2 - 25",
    "c^2 + s^2 - 1",
)
# |e_i| = l_i at every root: each component over [-u_i, u_i] with u_i > l_i (sqrt 26 < 26/5, 5 < 26/5),
# so every root is interior
RPR_LIFTED_DOMAIN = RPR_DOMAIN + ((Fraction(-26, 5), Fraction(26, 5)),) * 4


def rpr_lifted_point(x, y, c, s) -> tuple:
    """The lifted unknowns of a pose (x, y, c, s): the pose and the leg vectors e_2, e_3."""
    return (x, y, c, s, x + 4 * c - 10, y + 4 * s, x + 2 * c - 2 * s - 3, y + 2 * s + 2 * c - 10)


# the planted quadratic family ---------------------------------------------------------------------
def _det_is_nonzero(matrix: list[list[Fraction]]) -> bool:
    """Exact Gaussian elimination over the rationals."""
    m = [row[:] for row in matrix]
    n = len(m)
    for col in range(n):
        pivot = next((r for r in range(col, n) if m[r][col] != 0), None)
        if pivot is None:
            return False
        m[col], m[pivot] = m[pivot], m[col]
        for r in range(col + 1, n):
            if m[r][col]:
                factor = m[r][col] / m[col][col]
                for k in range(col, n):
                    m[r][k] -= factor * m[col][k]
    return True


def _fraction_text(q: Fraction) -> str:
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


def planted_quadratic(n: int, seed: int = 2024) -> BenchSystem:
    """The seeded planted-root quadratic system of ``n`` unknowns (see the module docstring)."""
    if n < 3:
        raise ValueError(f"planted_quadratic needs n >= 3, got n={n}")
    for attempt in range(100):
        rng = random.Random(f"planted-quadratic/{n}/{seed}/{attempt}")
        root = []
        for _ in range(n):
            q = rng.randint(1, 5)
            root.append(Fraction(rng.randint(-2 * q, 2 * q), q))
        a = [[Fraction(0)] * n for _ in range(n)]
        for i in range(n):
            cols = {i, (i + 1) % n, (i + 2) % n, rng.randrange(n)}
            for j in sorted(cols):
                p = rng.choice([k for k in range(-4, 5) if k])
                a[i][j] = Fraction(p, rng.choice((1, 2, 4)))
        jac_root = [[a[i][j] + (2 * root[i] if i == j else 0) for j in range(n)] for i in range(n)]
        if not _det_is_nonzero(jac_root):
            continue
        cond = float(np.linalg.cond(np.array(jac_root, dtype=float)))
        if cond < 1e4:
            break
    else:  # pragma: no cover - the generator never needed this many draws
        raise RuntimeError(f"no regular draw for n={n}, seed={seed}")
    b = [root[i] ** 2 + sum(a[i][j] * root[j] for j in range(n)) for i in range(n)]
    names = tuple(f"x{i}" for i in range(n))
    equations, polys = [], []
    for i in range(n):
        unit = lambda k: tuple(1 if m == k else 0 for m in range(n))  # noqa: E731
        poly: Poly = {tuple(2 if m == i else 0 for m in range(n)): Fraction(1)}
        text = [f"{names[i]}^2"]
        for j in range(n):
            if a[i][j]:
                poly[unit(j)] = a[i][j]
                sign = "-" if a[i][j] < 0 else "+"
                text.append(f"{sign} {_fraction_text(abs(a[i][j]))}*{names[j]}")
        if b[i]:
            poly[(0,) * n] = -b[i]
            text.append(f"{'+' if b[i] < 0 else '-'} {_fraction_text(abs(b[i]))}")
        equations.append(" ".join(text))
        polys.append(poly)
    a_f = np.array(a, dtype=float)
    b_f = np.array(b, dtype=float)

    def f(x: np.ndarray) -> np.ndarray:
        return x * x + a_f @ x - b_f

    def jac(x: np.ndarray) -> np.ndarray:
        return a_f + np.diag(2.0 * x)

    return BenchSystem(
        f"planted quadratic n={n}", names, tuple(equations), tuple(polys), f, jac,
        roots=(tuple(float(v) for v in root),), exact_roots=(tuple(root),),
        description=f"seeded planted-root quadratic system, n={n}, seed={seed}",
        meta={"seed": seed, "attempt": attempt, "cond_J_root": cond},
    )


# the dense planted quadratic family ----------------------------------------------------------------
def dense_quadratic(n: int, seed: int = 2024) -> BenchSystem:
    """The seeded *dense* planted-root quadratic system of ``n`` unknowns (every monomial of degree <= 2
    in every equation: (n + 1)(n + 2)/2 terms, 136 at n = 15).

        F_i(x) = sum_{j <= k} q_ijk x_j x_k + sum_j a_ij x_j - b_i

    q_ijk = p/8 (p in [-2, 2] \\ {0}), a_ij = p/4 (p in [-4, 4] \\ {0}) plus 2n on the diagonal (so
    that the linear part dominates), the planted root r_i = p/q (q in 1..5, |r_i| <= 1) and
    b_i such that F_i(r) = 0 exactly; a draw is kept when det J(r) != 0 (exact) and cond_2 J(r) < 1e4."""
    if n < 2:
        raise ValueError(f"dense_quadratic needs n >= 2, got n={n}")
    pairs = [(j, k) for j in range(n) for k in range(j, n)]
    for attempt in range(100):
        rng = random.Random(f"dense-quadratic/{n}/{seed}/{attempt}")
        root = []
        for _ in range(n):
            q = rng.randint(1, 5)
            root.append(Fraction(rng.randint(-q, q), q))
        quad = [{jk: Fraction(rng.choice((-2, -1, 1, 2)), 8) for jk in pairs} for _ in range(n)]
        lin = [[Fraction(rng.choice((-4, -3, -2, -1, 1, 2, 3, 4)), 4) + (2 * n if i == j else 0)
                for j in range(n)] for i in range(n)]
        jac_root = [[lin[i][j] + sum(c * (root[k] if a == j else 0) + c * (root[a] if k == j else 0)
                                     for (a, k), c in quad[i].items() if j in (a, k))
                     for j in range(n)] for i in range(n)]
        if not _det_is_nonzero(jac_root):
            continue
        cond = float(np.linalg.cond(np.array(jac_root, dtype=float)))
        if cond < 1e4:
            break
    else:  # pragma: no cover
        raise RuntimeError(f"no regular draw for n={n}, seed={seed}")
    names = tuple(f"x{i}" for i in range(n))
    equations, polys = [], []
    for i in range(n):
        b = sum(c * root[j] * root[k] for (j, k), c in quad[i].items()) + sum(lin[i][j] * root[j] for j in range(n))
        poly: Poly = {}
        text = []
        for (j, k), c in quad[i].items():
            e = [0] * n
            e[j] += 1
            e[k] += 1
            poly[tuple(e)] = poly.get(tuple(e), Fraction(0)) + c
            text.append(f"{'-' if c < 0 else '+'} {_fraction_text(abs(c))}*{names[j]}*{names[k]}")
        for j in range(n):
            c = lin[i][j]
            poly[tuple(1 if m == j else 0 for m in range(n))] = c
            text.append(f"{'-' if c < 0 else '+'} {_fraction_text(abs(c))}*{names[j]}")
        if b:
            poly[(0,) * n] = -b
            text.append(f"{'+' if b < 0 else '-'} {_fraction_text(abs(b))}")
        line = " ".join(text)
        equations.append(line[2:] if line.startswith("+ ") else line)
        polys.append({e: c for e, c in poly.items() if c != 0})
    qf = np.zeros((n, n, n))
    for i in range(n):
        for (j, k), c in quad[i].items():
            qf[i, j, k] = float(c)
    a_f = np.array(lin, dtype=float)
    b_f = np.array([float(-p.get((0,) * n, 0)) for p in polys])
    sym = qf + qf.transpose(0, 2, 1)

    def f(x: np.ndarray) -> np.ndarray:
        return np.einsum("ijk,j,k->i", qf, x, x) + a_f @ x - b_f

    def jac(x: np.ndarray) -> np.ndarray:
        return a_f + np.einsum("ijk,k->ij", sym, x)

    return BenchSystem(
        f"dense quadratic n={n}", names, tuple(equations), tuple(polys), f, jac,
        roots=(tuple(float(v) for v in root),), exact_roots=(tuple(root),),
        description=f"seeded dense planted-root quadratic system ({len(pairs) + n + 1} terms per equation), "
                    f"n={n}, seed={seed}",
        meta={"seed": seed, "attempt": attempt, "cond_J_root": cond, "terms_per_equation": len(pairs) + n + 1},
    )


# the same equations three ways ---------------------------------------------------------------------
def kinecert_system(bs: BenchSystem):
    from kinecert.verify.arith.polynomial import PolySystem

    return PolySystem.from_strings(bs.equations, bs.variables)


def check_consistency(bs: BenchSystem, system=None) -> None:
    """Raise AssertionError unless kinecert's parse, ``polys`` and ``f``/``jac`` agree (see module doc)."""
    system = system if system is not None else kinecert_system(bs)
    rng = random.Random(7)
    point = [Fraction(rng.randint(-30, 30), rng.randint(1, 7)) for _ in range(bs.n)]
    exact = [poly_eval(p, point) for p in bs.polys]
    theirs = [Fraction(int(v.p), int(v.q)) for v in system.evaluate_exact(point)]
    assert exact == theirs, f"{bs.name}: kinecert's parse differs from the expanded polynomials"
    fl = np.array([float(v) for v in point])
    assert np.allclose(bs.f(fl), [float(v) for v in exact], rtol=1e-12, atol=1e-9), f"{bs.name}: f differs"
    jac_exact = [[float(poly_eval(poly_derivative(p, k), point)) for k in range(bs.n)] for p in bs.polys]
    assert np.allclose(bs.jac(fl), jac_exact, rtol=1e-12, atol=1e-9), f"{bs.name}: jac differs"
    for root in bs.exact_roots:
        assert all(poly_eval(p, root) == 0 for p in bs.polys), f"{bs.name}: planted root is not a root"
    for root in bs.roots:
        assert np.max(np.abs(bs.f(np.array(root)))) < 1e-6, f"{bs.name}: listed root has a large residual"


if __name__ == "__main__":
    for bs in [three_rpr()] + [planted_quadratic(n) for n in (5, 10, 15, 20, 30)] + [dense_quadratic(15)]:
        check_consistency(bs)
        print(f"{bs.name:26s} fingerprint {bs.fingerprint()}  {bs.meta}")
        print("   ", bs.equations[0])
