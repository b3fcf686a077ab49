"""Batched multi-start Levenberg–Marquardt with deflation: many starts at once, one numpy array.

Untrusted floats: a returned point is a candidate for verify/ to certify or refute, never a proof.

Every start is one row of an (S, n) array; residuals F (S, m) and Jacobians of all rows come from one
call, the damped normal equations (JᵀJ + λ·diag(JᵀJ)) δ = −JᵀF of all rows are one batched solve, and
each row keeps its own damping λ (Levenberg 1944; Marquardt 1963), divided by ``down`` after an accepted
step and multiplied by ``up`` after a rejected one. No Python loop runs over the starts in an iteration.

Two layouts of J. Dense: J (S, m, n), normal matrices (S, n, n). Block-arrow (:class:`ArrowSystem`, the
synthesis systems: K precision points, each with its own unknowns and equations, sharing the structural
unknowns): J is K blocks [A_k | B_k], JᵀJ is an arrowhead matrix, and the normal equations are solved
by eliminating each point's own unknowns (K small systems per start, stacked) and then the Schur
complement in the shared unknowns (Triggs et al. 2000, "Bundle adjustment", §6.1): O(K) instead of
O(K³) per start.

Deflation (Farrell, Birkisson & Funke 2015): once roots r_1..r_k are known, the search runs on
G(x) = M(x) F(x) with M(x) = Π_k ((ρ/‖(x − r_k)/s‖)^p + σ); G has the roots of F except r_1..r_k (M → ∞
there; the radius ρ keeps M close to σ^k away from them, so that many known roots do not flatten the
whole landscape), so a start that would fall into a known root is pushed to another one. G' = M (J + F gᵀ)
with g = ∇log M: the normal matrix is M² times JᵀJ plus a symmetric rank-2 term, solved with the
arrowhead solver and the Sherman–Morrison–Woodbury formula. Starts are processed in rounds of ``batch``
rows: the roots found in one round deflate the next. Results depend only on the starts and the options
(no clock, no global state): the same starts give the same roots.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .polyeval import ArrowLayout

Evaluate = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
# below this many unknowns the dense normal equations are as cheap (one small solve per start): measured
# on the nine-point four-bar (24 unknowns), dense ~1.4x faster; Watt-I2 (164 unknowns), arrow ~9x faster
ARROW_FROM = 48


class ArrowSystem:
    """A system with a block-arrow Jacobian: ``blocks(X)`` gives F (S, m) and the blocks (S, K, rows,
    shared + own) of ``layout``; calling it gives F and the dense J (S, m, n) like any ``Evaluate``."""

    def __init__(self, layout: ArrowLayout, blocks: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]):
        self.layout = layout
        self.blocks = blocks

    def __call__(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        F, Jb = self.blocks(X)
        return F, dense_jacobian(Jb, self.layout)


def dense_jacobian(Jb: np.ndarray, layout: ArrowLayout) -> np.ndarray:
    """The dense J (S, m, n) of arrow blocks Jb (S, K, rows, shared + own)."""
    S, K, r, _ = Jb.shape
    ng, nl = layout.shared, layout.own
    J = np.zeros((S, K, r, ng + K * nl))
    J[:, :, :, :ng] = Jb[:, :, :, :ng]
    for k in range(K):     # K blocks, not S starts
        J[:, k, :, ng + k * nl:ng + (k + 1) * nl] = Jb[:, k, :, ng:]
    return J.reshape(S, K * r, ng + K * nl)


@dataclass(frozen=True)
class LMOptions:
    """Iteration limits and tolerances of the batched solver (defaults fit unit-scale problems)."""

    iterations: int = 160
    tol: float = 1e-11           # a root: max |F| <= tol * (1 + max |x|)
    stationary: float = 1e-13    # a stationary point: relative step below this
    lam0: float = 1e-3
    down: float = 10.0           # λ divided by this after an accepted step,
    up: float = 2.0              # multiplied by this after a rejected one. Measured (random starts at a root):
                                 # planted four-bar 22% (15% with 3, 4), Watt-I2 90% (83%), the benchmark's
                                 # random four-bar 12% (14%); the Watt-I2 campaign 1.5x faster (fewer maxiter)
    blowup: float = 1e8          # |x| beyond this: diverged
    batch: int = 256             # rows per deflation round
    power: float = 2.0           # deflation exponent p
    shift: float = 1.0           # deflation shift sigma
    radius: float = 0.05         # deflation radius rho (scaled units): M ~ 1 farther than this from the roots
    deflate: bool = True
    accelerate: bool = False     # geodesic acceleration (Transtrum & Sethna 2012), only where no roots deflate
    accel_h: float = 0.1         # its finite-difference step (fraction of the LM step)
    accel_ratio: float = 0.75    # a step is rejected when 2 |a| > accel_ratio |v| (a: the acceleration)


ROOT, STATIONARY, DIVERGED, MAXITER = "root", "stationary", "diverged", "maxiter"


@dataclass
class BatchResult:
    x: np.ndarray            # (S, n) final iterates
    residual: np.ndarray     # (S,) max |F| (undeflated)
    status: np.ndarray       # (S,) of ROOT / STATIONARY / DIVERGED / MAXITER
    iterations: int


def _deflation(X: np.ndarray, roots: np.ndarray, scale: np.ndarray, p: float, sigma: float, rho: float
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """M(x) (S,) and g = ∇log M (S, n) for the known ``roots`` (k, n); (1, None) without roots."""
    if roots.shape[0] == 0:
        return np.ones(X.shape[0]), None
    D = (X[:, None, :] - roots[None, :, :]) / (scale * rho)   # (S, k, n)
    q = np.maximum((D * D).sum(axis=2), 1e-300)               # squared scaled distances
    qp = q ** (-p / 2)
    m = qp + sigma
    M = np.exp(np.minimum(np.sum(np.log(m), axis=1), 600.0))
    # d log m_k / dx = -p q^(-p/2 - 1) D / s / m_k
    grad = ((-p * qp / q / m)[:, None, :] @ D)[:, 0, :] / (scale * rho)
    return M, grad


def _solve(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Stacked solves A X = B; a singular system gives NaNs in its rows (the step is then rejected)."""
    try:
        return np.linalg.solve(A, B)
    except np.linalg.LinAlgError:
        flatA, flatB = A.reshape(-1, *A.shape[-2:]), B.reshape(-1, *B.shape[-2:])
        out = np.full(flatB.shape, np.nan)
        for i in range(flatA.shape[0]):   # only after a singular matrix: rare
            try:
                out[i] = np.linalg.solve(flatA[i], flatB[i])
            except np.linalg.LinAlgError:
                pass
        return out.reshape(B.shape)


def _dense_step(J, F, g, lam):
    """The damped Gauss–Newton step of every row (dense J; g = ∇log M or None)."""
    S, m, n = J.shape
    if g is not None:
        J = J + F[:, :, None] * g[:, None, :]
    Jt = J.transpose(0, 2, 1)
    A = Jt @ J
    rhs = (Jt @ F[:, :, None])[:, :, 0]
    d = np.einsum("sii->si", A)
    damp = lam[:, None] * (d + 1e-12 * (1 + np.max(d, axis=1, keepdims=True)))
    A[:, np.arange(n), np.arange(n)] += damp
    return -_solve(A, rhs[:, :, None])[:, :, 0]


def _arrow_step(Jb, F, g, lam, layout: ArrowLayout):
    """The same step for block-arrow J: each point's own unknowns eliminated (stacked small solves),
    then the Schur complement in the shared unknowns; the deflation's rank-2 term by Woodbury."""
    S, K, r, w = Jb.shape
    ng, nl = layout.shared, layout.own
    Fb = F.reshape(S, K, r)
    Jt = Jb.transpose(0, 1, 3, 2)
    H = Jt @ Jb                                    # (S, K, w, w): A_kᵀA_k, A_kᵀB_k, B_kᵀB_k
    ub = (Jt @ Fb[..., None])[..., 0]              # (S, K, w): A_kᵀF_k, B_kᵀF_k
    u = np.concatenate([ub[:, :, :ng].sum(axis=1), ub[:, :, ng:].reshape(S, K * nl)], axis=1)
    Hgg = H[:, :, :ng, :ng].sum(axis=1)
    Hlg = H[:, :, ng:, :ng]
    Hll = H[:, :, ng:, ng:]
    d = np.concatenate([np.einsum("sii->si", Hgg), np.einsum("skii->ski", Hll).reshape(S, K * nl)], axis=1)
    c = (F * F).sum(axis=1)
    if g is not None:
        d = d + 2 * u * g + c[:, None] * g * g
        cols = np.stack([-(u + c[:, None] * g), u, g], axis=2)       # right-hand side, then U = [u, g]
    else:
        cols = -u[:, :, None]
    damp = lam[:, None] * (d + 1e-12 * (1 + np.max(d, axis=1, keepdims=True)))
    Hgg[:, np.arange(ng), np.arange(ng)] += damp[:, :ng]
    Hll = Hll + damp[:, ng:].reshape(S, K, nl)[..., None] * np.eye(nl)
    q = cols.shape[2]
    Rg, Rl = cols[:, :ng], cols[:, ng:].reshape(S, K, nl, q)
    sol = _solve(Hll, np.concatenate([Hlg, Rl], axis=3))             # Hll⁻¹ [Hlg | R_l]
    Y, z = sol[..., :ng], sol[..., ng:]
    Hgl = Hlg.transpose(0, 1, 3, 2)
    schur = Hgg - (Hgl @ Y).sum(axis=1)
    Zg = _solve(schur, Rg - (Hgl @ z).sum(axis=1))                   # (S, ng, q)
    Zl = z - Y @ Zg[:, None]                                         # (S, K, nl, q)
    Z = np.concatenate([Zg, Zl.reshape(S, K * nl, q)], axis=1)
    if g is None:
        return Z[:, :, 0]
    # (P + U C Uᵀ)⁻¹ b = Z_b − Z_U (C⁻¹ + Uᵀ Z_U)⁻¹ Uᵀ Z_b, C = [[0, 1], [1, c]], C⁻¹ = [[−c, 1], [1, 0]]
    U, Zb, ZU = cols[:, :, 1:], Z[:, :, 0], Z[:, :, 1:]
    inner = U.transpose(0, 2, 1) @ ZU
    inner[:, 0, 0] -= c
    inner[:, 0, 1] += 1
    inner[:, 1, 0] += 1
    t = _solve(inner, (U.transpose(0, 2, 1) @ Zb[:, :, None]))
    return Zb - (ZU @ t)[:, :, 0]


def _accelerated(ev, arrow, X, F, J, v, ok, lam, options: LMOptions):
    """The LM step v with geodesic acceleration (Transtrum & Sethna 2012, arXiv:1201.5885, eq. (15)):
    a solves the same damped normal equations for the second directional derivative of F along v,
    F'' ≈ (2/h) ((F(x + h v) − F(x))/h − J v), and the step is v + a/2. A step whose acceleration is
    large (2 |a| > accel_ratio |v|: the quadratic model is not to be trusted) is rejected (``ok`` False).
    Along the narrow curved valleys of an ill-conditioned system LM alone crawls; this follows them."""
    h = options.accel_h
    Fh, _ = ev(X + h * v)
    if arrow is not None:
        S, K, r, _ = J.shape
        ng, nl = arrow.shared, arrow.own
        vb = np.concatenate([np.broadcast_to(v[:, None, :ng], (S, K, ng)), v[:, ng:].reshape(S, K, nl)], axis=2)
        Jv = (J @ vb[..., None])[..., 0].reshape(S, K * r)
        a = _arrow_step(J, (2 / h) * ((Fh - F) / h - Jv), None, lam, arrow)
    else:
        Jv = (J @ v[:, :, None])[:, :, 0]
        a = _dense_step(J, (2 / h) * ((Fh - F) / h - Jv), None, lam)
    fine = np.all(np.isfinite(a), axis=1)
    a[~fine] = 0.0
    trust = 2 * np.sqrt((a * a).sum(axis=1)) <= options.accel_ratio * np.sqrt((v * v).sum(axis=1))
    return v + 0.5 * a, ok & fine & trust


def lm_batch(evaluate: Evaluate | ArrowSystem, X0: np.ndarray, options: LMOptions = LMOptions(),
             roots: np.ndarray | None = None, scale: np.ndarray | None = None) -> BatchResult:
    """Levenberg–Marquardt from every row of ``X0`` at once (deflated by ``roots`` when given).

    ``evaluate``: F and J of X (any system), or an :class:`ArrowSystem` (block-arrow J: the fast path)."""
    X = np.array(X0, dtype=np.float64, copy=True)
    S, n = X.shape
    scale = np.ones(n) if scale is None else np.asarray(scale, dtype=np.float64)
    roots = np.zeros((0, n)) if roots is None or not options.deflate else np.asarray(roots, dtype=np.float64)
    arrow = evaluate.layout if isinstance(evaluate, ArrowSystem) else None
    ev = evaluate.blocks if arrow is not None else evaluate
    defl = (scale, options.power, options.shift, options.radius)
    status = np.full(S, MAXITER, dtype=object)
    lam = np.full(S, options.lam0)
    active = np.ones(S, dtype=bool)
    with np.errstate(all="ignore"):
        F, J = ev(X)
        M, g = _deflation(X, roots, *defl)
        cost = M * M * (F * F).sum(axis=1)
        it = 0
        for it in range(1, options.iterations + 1):
            res = np.max(np.abs(F), axis=1)
            xmax = np.max(np.abs(X), axis=1)
            bad = ~np.isfinite(cost) | ~np.isfinite(xmax) | (xmax > options.blowup)
            done = active & (res <= options.tol * (1 + xmax))
            status[done] = ROOT
            status[active & bad & ~done] = DIVERGED
            active &= ~(done | bad)
            idx = np.nonzero(active)[0]
            if idx.size == 0:
                break
            ga = None if g is None else g[idx]
            if arrow is not None:
                step = _arrow_step(J[idx], F[idx], ga, lam[idx], arrow)
            else:
                step = _dense_step(J[idx], F[idx], ga, lam[idx])
            ok = np.all(np.isfinite(step), axis=1)
            step[~ok] = 0.0
            if options.accelerate and g is None:
                step, ok = _accelerated(ev, arrow, X[idx], F[idx], J[idx], step, ok, lam[idx], options)
            Xn = X[idx] + step
            Fn, Jn = ev(Xn)
            Mn, gn = _deflation(Xn, roots, *defl)
            costn = Mn * Mn * (Fn * Fn).sum(axis=1)
            accept = ok & np.isfinite(costn) & (costn < cost[idx])
            acc = idx[accept]
            X[acc], F[acc], J[acc], cost[acc] = Xn[accept], Fn[accept], Jn[accept], costn[accept]
            if g is not None:
                g[acc] = gn[accept]
            lam[acc] = np.maximum(lam[acc] / options.down, 1e-12)
            rej = idx[~accept]
            lam[rej] = lam[rej] * options.up
            # stationary: an accepted step that is tiny relative to x, or damping beyond any use
            tiny = np.max(np.abs(step), axis=1) <= options.stationary * (1 + np.max(np.abs(X[idx]), axis=1))
            stat = idx[(accept & tiny) | (lam[idx] > 1e14)]
            status[stat] = STATIONARY
            active[stat] = False
        res = np.max(np.abs(F), axis=1)
        xmax = np.max(np.abs(X), axis=1)
        now_root = (status != ROOT) & np.isfinite(res) & (res <= options.tol * (1 + xmax))
        status[now_root] = ROOT
    return BatchResult(X, res, status, it)


@dataclass
class Found:
    """A root found by :func:`deflated_search`: the point, its residual, and which starts reached it."""

    x: np.ndarray
    residual: float
    starts: list[int] = field(default_factory=list)
    via: int | None = None     # an image (e.g. a cognate) of found root number ``via``, not reached by a start


def deflated_search(evaluate: Evaluate, X0: np.ndarray, options: LMOptions = LMOptions(), *,
                    scale: np.ndarray | None = None, accept: Callable[[np.ndarray], bool] | None = None,
                    same: float = 1e-7, keep_stationary: float | None = None,
                    images: Callable[[np.ndarray], list[np.ndarray]] | None = None) -> tuple[list[Found], dict]:
    """All starts of ``X0`` in rounds of ``options.batch``: roots found so far deflate later rounds.

    ``accept(x)`` filters roots (e.g. degenerate linkages, outside the bounds): only accepted roots are
    kept and deflate. Two roots are the same when their scaled max-norm distance is <= ``same``
    (the later one counts as another start of the first: deflation makes that rare, never a duplicate
    entry). With ``keep_stationary`` (over-determined systems, which have no roots in general),
    stationary points with residual <= keep_stationary are kept too. ``images(x)``: other solutions
    known from a solution x (symmetries of the formulation, Roberts cognates); they are added (``via``)
    and deflate too. Returns the roots (in the order found) and counts by status.
    """
    X0 = np.asarray(X0, dtype=np.float64)
    S, n = X0.shape
    scale = np.ones(n) if scale is None else np.asarray(scale, dtype=np.float64)
    found: list[Found] = []
    counts = {ROOT: 0, STATIONARY: 0, DIVERGED: 0, MAXITER: 0, "rejected": 0, "repeated": 0}
    polish = LMOptions(iterations=20, tol=options.tol * 1e-2, stationary=options.stationary,
                       deflate=False, blowup=options.blowup, down=options.down, up=options.up)
    for b0 in range(0, S, options.batch):
        known = np.array([f.x for f in found]).reshape(len(found), n)
        out = lm_batch(evaluate, X0[b0:b0 + options.batch], options, roots=known, scale=scale)
        for status in (ROOT, STATIONARY, DIVERGED, MAXITER):
            counts[status] += int(np.sum(out.status == status))
        take = out.status == ROOT
        if keep_stationary is not None:
            take |= (out.status == STATIONARY) & (out.residual <= keep_stationary)
        rows = np.nonzero(take)[0]
        if rows.size == 0:
            continue
        pol = lm_batch(evaluate, out.x[rows], polish)   # undeflated polishing (same root, sharper)
        for k, r in enumerate(rows):
            x = pol.x[k] if pol.residual[k] <= out.residual[r] else out.x[r]
            resid = float(min(pol.residual[k], out.residual[r]))
            if not np.all(np.isfinite(x)):
                continue
            if accept is not None and not accept(x):
                counts["rejected"] += 1
                continue
            known = _index_of(found, x, scale, same)
            if known is not None:
                found[known].starts.append(b0 + int(r))
                counts["repeated"] += 1
                continue
            found.append(Found(x, resid, [b0 + int(r)]))
            origin = len(found) - 1
            for y in images(x) if images is not None else ():
                y = np.asarray(y, dtype=np.float64)
                if not np.all(np.isfinite(y)) or (accept is not None and not accept(y)):
                    continue
                if _index_of(found, y, scale, same) is None:
                    ry = float(np.max(np.abs(evaluate(y[None, :])[0])))
                    found.append(Found(y, ry, [], origin))
    return found, counts


def _index_of(found: list[Found], x: np.ndarray, scale: np.ndarray, same: float) -> int | None:
    for k, f in enumerate(found):
        if np.max(np.abs(f.x - x) / scale) <= same * (1 + np.max(np.abs(x) / scale)):
            return k
    return None
