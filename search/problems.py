"""Synthesis problems for the searcher: starts, filters, symmetries, keys and the exact systems for triage.

A problem ties one synthesis spec (``spec.SynthesisSpec``) to its exact polynomial system (built from the
exact precision points) and to what the float search needs: random starts inside the bounds, the
filter of degenerate or out-of-bounds solutions, the images of a solution (label swap, Roberts
cognates) and the design key that deduplicates. Floats here are hints; the exact systems returned by
``triage_system`` are what verify/ decides.
"""

from __future__ import annotations

import dataclasses
import math
from fractions import Fraction

import numpy as np

from kinecert.verify.arith.polynomial import PolySystem

from . import fourbar as fb
from . import stephenson as st
from . import watt as wt
from .lm import ARROW_FROM, ArrowSystem
from .polyeval import BatchedSystem
from .spec import SynthesisSpec


class _Problem:
    """What every synthesis problem shares: the spec's points (exact and float), the exact system and its
    batched float evaluation, the bounds, and the scale of each unknown (lengths by the region's size)."""

    structural: tuple[str, ...] = ()

    def __init__(self, spec: SynthesisSpec, system: PolySystem):
        self.spec = spec
        self.points_exact = spec.points
        self.points = [complex(float(x), float(y)) for x, y in spec.points]
        self.npoints = len(self.points)
        self.system = system
        self.batched = BatchedSystem(self.system)
        self.nvars, self.neqs = self.system.nvars, self.system.neqs
        (x0, x1), (y0, y1) = [(float(a), float(b)) for a, b in spec.region]
        self.region = (x0, x1, y0, y1)
        self.max_length = float(spec.max_length)
        self.min_length = float(spec.min_length)
        self.size = max(x1 - x0, y1 - y0)
        n = len(self.structural)
        self.scale = np.r_[np.full(n, self.size), np.ones(self.nvars - n)]

    # the square / under / over-determined shape ------------------------------------------------------
    @property
    def shape(self) -> str:
        return "square" if self.neqs == self.nvars else ("under" if self.neqs < self.nvars else "over")

    def _barrier(self, X):
        """None, or m(x) (S,) and ∇log m (S, structural unknowns): a factor of F that is ∞ on degenerate
        solution sets (so that starts are repelled from them; the roots elsewhere stay)."""
        return None

    def evaluate(self, X):
        """F and F' (dense J), times the problem's barrier m when it has one: m F and m (J + F ∇log mᵀ)."""
        F, J = self.batched.evaluate(X)
        b = self._barrier(X)
        if b is None:
            return F, J
        m, grad = b
        J[:, :, :grad.shape[1]] += F[:, :, None] * grad[:, None, :]
        return m[:, None] * F, m[:, None, None] * J

    def evaluate_blocks(self, X):
        """The same in block-arrow form (the barrier's gradient lies in the shared, structural columns)."""
        F, Jb = self.batched.evaluate_blocks(X, len(self.structural))
        b = self._barrier(X)
        if b is None:
            return F, Jb
        m, grad = b
        S, K, r, _ = Jb.shape
        Jb[:, :, :, :grad.shape[1]] += F.reshape(S, K, r)[..., None] * grad[:, None, None, :]
        return m[:, None] * F, m[:, None, None, None] * Jb

    @property
    def lm_system(self):
        """What the LM search runs on: an :class:`~.lm.ArrowSystem` (the structural unknowns shared, each
        precision point's angles its own) when the Jacobian has that layout and the system is large
        enough for it to pay (``lm.ARROW_FROM`` unknowns), else ``evaluate``."""
        if not hasattr(self, "_lm_system"):
            layout = self.batched.arrow(len(self.structural)) if self.nvars >= ARROW_FROM else None
            self._lm_system = self.evaluate if layout is None else ArrowSystem(layout, self.evaluate_blocks)
        return self._lm_system

    def accept(self, x: np.ndarray) -> bool:
        return self.reject_reason(x) is None

    def images(self, x: np.ndarray) -> list[np.ndarray]:
        return []

    def cognate_key(self, x: np.ndarray) -> np.ndarray:
        return self.design_key(x)


class FourBarProblem(_Problem):
    """Four-bar path synthesis through the spec's precision points (``fourbar.py``)."""

    kind = "four-bar"
    structural = fb.STRUCTURAL

    def __init__(self, spec: SynthesisSpec):
        super().__init__(spec, fb.fourbar_system(spec.points))
        self._barrier_length = self.size / 20

    def _barrier(self, X):
        """m(x) = (1 + (L/|A0 − B0|)²)(1 + (L/|A − B|)²), L = size/20, and ∇log m (S, 8): it multiplies F, so
        that the roots stay and the degenerate solution sets A0 = B0 and A = B, which would otherwise
        attract most starts, are repelled (m → ∞ there, faster than F → 0: deflation of a manifold, as in
        ``lm``). Only the structural unknowns enter m."""
        L2 = self._barrier_length ** 2
        m = np.ones(X.shape[0])
        grad = np.zeros((X.shape[0], 8))
        for (i, j, k, l) in ((0, 1, 2, 3), (4, 5, 6, 7)):
            dx, dy = X[:, i] - X[:, k], X[:, j] - X[:, l]
            q = np.maximum(dx * dx + dy * dy, 1e-300)
            f = 1 + L2 / q
            m *= f
            g = -2 * L2 / (q * q) / f     # d log f / d(dx) = g dx
            grad[:, i] += g * dx
            grad[:, j] += g * dy
            grad[:, k] -= g * dx
            grad[:, l] -= g * dy
        return m, grad

    def sample(self, rng: np.random.Generator, count: int) -> np.ndarray:
        x0, x1, y0, y1 = self.region
        X = np.empty((count, self.nvars))
        X[:, 0] = rng.uniform(x0, x1, count)
        X[:, 1] = rng.uniform(y0, y1, count)
        X[:, 2] = rng.uniform(x0, x1, count)
        X[:, 3] = rng.uniform(y0, y1, count)
        # moving pivots inside the region too, stored relative to the first point
        p0 = self.points[0]
        X[:, 4] = rng.uniform(x0, x1, count) - p0.real
        X[:, 5] = rng.uniform(y0, y1, count) - p0.imag
        X[:, 6] = rng.uniform(x0, x1, count) - p0.real
        X[:, 7] = rng.uniform(y0, y1, count) - p0.imag
        th = rng.uniform(-math.pi, math.pi, (count, self.npoints - 1))
        X[:, 8::2] = np.cos(th)
        X[:, 9::2] = np.sin(th)
        return X

    def reject_reason(self, x: np.ndarray) -> str | None:
        """Why a float solution is not kept (degenerate, outside the bounds), or None."""
        p0 = self.points[0]
        why = fb.degenerate_reason(x, p0, self.min_length)
        if why:
            return f"degenerate: {why}"
        lens = fb.lengths(x, p0)
        if max(lens.values()) > self.max_length:
            return "a link is longer than bounds.max_length"
        x0, x1, y0, y1 = self.region
        g = fb.pose0(x, p0)
        for name in ("A0", "B0"):
            z = g[name]
            if not (x0 <= z.real <= x1 and y0 <= z.imag <= y1):
                return f"ground pivot {name} outside bounds.region"
        return None

    def swap(self, x: np.ndarray) -> np.ndarray:
        y = x.copy()
        y[[0, 1, 2, 3, 4, 5, 6, 7]] = x[[2, 3, 0, 1, 6, 7, 4, 5]]
        return y

    def images(self, x: np.ndarray) -> list[np.ndarray]:
        """The label swap of x and both Roberts cognates (and their swaps): solutions of the same system."""
        out = [self.swap(x)]
        try:
            for c in fb.cognates(x, self.points):
                out += [c, self.swap(c)]
        except ZeroDivisionError:
            pass
        return out

    def design_key(self, x: np.ndarray) -> np.ndarray:
        return fb.design_key(x)

    def cognate_key(self, x: np.ndarray) -> np.ndarray:
        return fb.cognate_key(x, self.points)

    def describe(self, x: np.ndarray) -> dict:
        """The design in words for the JSON record (floats: a description, not a proof)."""
        g = fb.pose0(x, self.points[0])
        lens = fb.lengths(x, self.points[0])
        return {"A0": [g["A0"].real, g["A0"].imag], "B0": [g["B0"].real, g["B0"].imag],
                "A": [g["A"].real, g["A"].imag], "B": [g["B"].real, g["B"].imag],
                "P": [g["P"].real, g["P"].imag], "lengths": lens}

    # triage --------------------------------------------------------------------------------------------
    def fixed_for_square(self) -> tuple[str, ...]:
        """The structural unknowns fixed (at the candidate's rounded values) to make the system square."""
        extra = self.nvars - self.neqs
        return fb.FIX_ORDER[:extra] if extra > 0 else ()

    def triage_system(self, fixed: dict[str, Fraction]) -> PolySystem:
        return self.system if not fixed else fb.fourbar_system(self.points_exact, fixed)

    def variable_index(self) -> dict[str, int]:
        return {name: i for i, name in enumerate(self.system.variables)}

    def length_polys(self, values: dict):
        """Squared link lengths as functions of the structural values (anything with + − ×): for the
        rigorous non-degeneracy check over a certified box (Arb balls in, balls out)."""
        from flint import fmpq

        p0x, p0y = (fmpq(c.numerator, c.denominator) for c in self.points_exact[0])
        ax, ay, bx, by, ua, va, ub, vb = (values[k] for k in fb.STRUCTURAL)
        Ax, Ay, Bx, By = ua + p0x, va + p0y, ub + p0x, vb + p0y

        def sq(u, v):
            return u * u + v * v

        return {"ground": sq(bx - ax, by - ay), "crank": sq(Ax - ax, Ay - ay),
                "coupler": sq(Bx - Ax, By - Ay), "rocker": sq(Bx - bx, By - by)}


class StephensonProblem(_Problem):
    """Stephenson-I path synthesis after Luo & Dai, eqs. (1)–(3) (``stephenson.py``)."""

    kind = "stephenson-i"
    structural = st.STRUCTURAL

    def __init__(self, spec: SynthesisSpec):
        super().__init__(spec, st.stephenson_system(spec.points))

    def _barrier(self, X):
        """m(x) = (1 + (L/a)²)(1 + (L/b)²)(1 + (L/c)²)(1 + (L/|D − A|)²), L = bounds.min_length, and ∇log m
        (S, 10). The degenerate solution sets that attract random starts through points of a line
        (measured, 10 Dijksman points: 124 of 140 roots a = 0, where A-E-Q is a free dyad; with a
        barrier on a, c only, all 46 roots b = 0, A = D, a = c: E = F on one crank) are repelled; the
        roots elsewhere stay."""
        L2 = self.min_length ** 2
        m = np.ones(X.shape[0])
        grad = np.zeros((X.shape[0], 10))
        for i in (0, 1, 2):
            q = np.maximum(X[:, i] * X[:, i], 1e-300)
            f = 1 + L2 / q
            m *= f
            grad[:, i] = -2 * L2 / (q * X[:, i]) / f
        dx, dy = X[:, 8], X[:, 9] - X[:, 7]
        q = np.maximum(dx * dx + dy * dy, 1e-300)
        f = 1 + L2 / q
        m *= f
        g = -2 * L2 / (q * q) / f
        grad[:, 8] += g * dx
        grad[:, 9] += g * dy
        grad[:, 7] -= g * dy
        return m, grad

    def sample(self, rng: np.random.Generator, count: int) -> np.ndarray:
        x0, x1, y0, y1 = self.region
        L = self.max_length / 2
        X = np.empty((count, self.nvars))
        X[:, [0, 1, 2, 4, 5]] = rng.uniform(self.min_length, L, (count, 5))
        X[:, [3, 6]] = rng.uniform(-L, L, (count, 2))
        X[:, 7] = rng.uniform(y0, y1, count)
        X[:, 8] = rng.uniform(x0, x1, count)
        X[:, 9] = rng.uniform(y0, y1, count)
        th = rng.uniform(-math.pi, math.pi, (count, self.npoints * st.ANGLES))
        X[:, 10::2] = np.cos(th)
        X[:, 11::2] = np.sin(th)
        return X

    def reject_reason(self, x: np.ndarray) -> str | None:
        for name, value in zip(("a", "b", "c", "f", "g"), x[[0, 1, 2, 4, 5]]):
            if not abs(value) > self.min_length:
                return f"degenerate: {name} = {value:.3g}"
            if abs(value) > self.max_length:
                return f"{name} longer than bounds.max_length"
        x0, x1, y0, y1 = self.region
        if not (y0 <= x[7] <= y1 and x0 <= x[8] <= x1 and y0 <= x[9] <= y1):
            return "a ground pivot outside bounds.region"
        return None

    # point continuation (spec.first_points) ----------------------------------------------------------------
    def first_stage(self) -> tuple["StephensonProblem", list[int]] | None:
        """The problem on ``spec.first_points`` of the precision points, spread evenly over the file's order
        (the first and the last among them), and their indices; None without a continuation. With fewer
        points the system is under-determined (a solution manifold of Stephenson-I linkages through them),
        so LM reaches it from far more starts than the over-determined whole."""
        n, N = self.spec.first_points, self.npoints
        if not n:
            return None
        if not hasattr(self, "_first_stage"):
            idx = [(2 * i * (N - 1) + n - 1) // (2 * (n - 1)) for i in range(n)]    # round(i (N − 1)/(n − 1))
            sub = dataclasses.replace(self.spec, points=tuple(self.spec.points[i] for i in idx), first_points=0)
            self._first_stage = (StephensonProblem(sub), idx)
        return self._first_stage

    def restrict(self, X: np.ndarray, idx: list[int]) -> np.ndarray:
        """Rows of this problem's unknowns → the unknowns of the problem on the points ``idx``."""
        w = 2 * st.ANGLES
        cols = list(range(10)) + [10 + w * k + j for k in idx for j in range(w)]
        return X[:, cols]

    def extend(self, Y: np.ndarray, idx: list[int]) -> np.ndarray:
        """Rows of unknowns of the problem on the points ``idx`` → this problem's: the structural parameters
        and those points' angles kept, every other point's angles solved for the design alone (the crank
        angle and assemblies bringing its coupler point closest: ``stephenson.coupler_angles``)."""
        w = 2 * st.ANGLES
        X = np.empty((Y.shape[0], self.nvars))
        X[:, :10] = Y[:, :10]
        where = {k: j for j, k in enumerate(idx)}
        for k in range(self.npoints):
            if k in where:
                X[:, 10 + w * k:10 + w * (k + 1)] = Y[:, 10 + w * where[k]:10 + w * (where[k] + 1)]
            else:
                X[:, 10 + w * k:10 + w * (k + 1)] = st.coupler_angles(Y[:, :10], self.points[k])
        return X

    def design_key(self, x: np.ndarray) -> np.ndarray:
        return st.design_key(x)

    def describe(self, x: np.ndarray) -> dict:
        out = {k: float(v) for k, v in zip(st.STRUCTURAL, x[:10])}
        out["xA"] = 0.0
        return out

    def fixed_for_square(self) -> tuple[str, ...]:
        extra = self.nvars - self.neqs
        return st.FIX_ORDER[:extra] if extra > 0 else ()

    def triage_system(self, fixed: dict[str, Fraction]) -> PolySystem:
        return self.system if not fixed else st.stephenson_system(self.points_exact, fixed)

    def length_polys(self, values: dict):
        """Squared lengths of the links a, b, c, f, g (balls in, balls out)."""
        return {k: values[k] * values[k] for k in ("a", "b", "c", "f", "g")}


class WattProblem(_Problem):
    """Watt-I2 path synthesis after Luo & Dai, eqs. (13a)–(13c) (``watt.py``)."""

    kind = "watt-i2"
    structural = wt.STRUCTURAL

    def __init__(self, spec: SynthesisSpec):
        super().__init__(spec, wt.watt_system(spec.points))

    def sample(self, rng: np.random.Generator, count: int) -> np.ndarray:
        L = self.max_length / 2
        X = np.empty((count, self.nvars))
        X[:, :14] = rng.uniform(-L, L, (count, 14))
        th = rng.uniform(-math.pi, math.pi, (count, (self.npoints - 1) * len(wt.ROTATIONS)))
        X[:, 14::2] = np.cos(th)
        X[:, 15::2] = np.sin(th)
        return X

    def reject_reason(self, x: np.ndarray) -> str | None:
        why = wt.degenerate_reason(x, self.min_length)
        if why:
            return why
        if max(abs(z) for z in wt.zs(x).values()) > self.max_length:
            return "a link vector longer than bounds.max_length"
        return None

    def design_key(self, x: np.ndarray) -> np.ndarray:
        return wt.design_key(x)

    def describe(self, x: np.ndarray) -> dict:
        return {k: [v.real, v.imag] for k, v in wt.joints(x, self.points[0]).items()}

    def fixed_for_square(self) -> tuple[str, ...]:
        extra = self.nvars - self.neqs
        return wt.FIX_ORDER[:extra] if extra > 0 else ()

    def triage_system(self, fixed: dict[str, Fraction]) -> PolySystem:
        return self.system if not fixed else wt.watt_system(self.points_exact, fixed)

    def length_polys(self, values: dict):
        """|Z1|², |Z3|², |Z6|², |Z7|² (links that must not vanish; balls in, balls out)."""
        return {f"Z{i}": values[f"x{i}"] * values[f"x{i}"] + values[f"y{i}"] * values[f"y{i}"] for i in (1, 3, 6, 7)}


def make_problem(spec: SynthesisSpec):
    if spec.linkage == "watt-i2":
        return WattProblem(spec)
    if spec.linkage == "four-bar":
        return FourBarProblem(spec)
    if spec.linkage == "stephenson-i":
        return StephensonProblem(spec)
    raise ValueError(f"no searcher for linkage {spec.linkage!r}")
