"""Exact proof that a linkage's tracer moves on a line: tower norm + branch pin (certificate kind tower-norm).

Method (a proof pattern known to be sound): a dyad-by-dyad construction
(verify/linkages/construction.py) gives every point in homogeneous coordinates over a tower of quadratic
extensions T_k of Q[τ] (verify/arith/tower.py). With the model's polynomial system F and the tracer
(X/W, Y/W) as polynomials in the unknowns, ``hom`` substitutes the construction (x_J = X_J/Z_J) and
clears the Z's. The proof consists of

1. E_i = hom(F_i) = 0 in T_k for every equation: the construction solves the model identically;
2. the relative norm N_{j+1..k}(Φ) = 0 in T_j for Φ = hom(aX + bY + cW), j the largest level where it
   already vanishes (j = 0: the full norm N(Φ)): at our values of w_1..w_j, the product
   of the 2^(k−j) conjugates of Φ that keep them vanishes;
3. the pin, at a rational τ0 in a piece of the certified branch (verify.parametric): our construction
   (all signs +1, every radicand > 0) lies strictly inside the piece's box — so it IS the certified
   branch near τ0 (uniqueness in the Krawczyk box) — every other of those conjugates is either
   formally identical to Φ under a sign flip that fixes every radicand, or certainly non-zero at τ0,
   with every conjugate radicand non-zero there (so all of them are analytic germs at τ0).
Germs of analytic functions at τ0 form an integral domain, so by 2 one of those conjugates vanishes
identically near τ0; by 3 it is ours (or equal to ours), so the tracer is on the line near τ0 and,
by the identity theorem, along the whole certified branch (one analytic curve: regular pieces).
Why relative norms: in Hart's and Dijksman's six-bars the four-bar's other assembly mode is straight
too, so with the full norm its conjugate vanishes at every τ0 and the pin could never separate it.
Steps 1–2 are exact symbolic computations with flint; the certificate lets the independent checker
redo all of it with rational arithmetic and intervals.

If step 2 fails even for j = 0 (N(Φ) ≠ 0), no conjugate vanishes identically, ours included: the
tracer is NOT on the line along the branch (a refutation then needs a certified configuration off the line, which
verify/linkages/deviation.py provides). Failures of step 1 or 3 leave the claim undecided, with the reason.
"""

from __future__ import annotations

import time
from collections import defaultdict
from dataclasses import dataclass, field

from flint import fmpq, fmpq_mpoly, fmpq_mpoly_ctx

from ..arith.arbfun import arb_endpoints
from ..arith.polynomial import poly_text
from ..arith.precision import workprec
from ..arith.tower import Element, Tower
from ..solve.parametric import BranchResult
from ..solve.proofs import _document, _q, branch_certificate
from .construction import NotConstructible, Step, plan, realize
from .model import PointPoly, chain_data, point_values

PIN_PREC = 192


@dataclass
class ExactResult:
    """``status``: "proved" (``pin`` holds the pin; ``certificate`` builds the document), "off-line"
    (N(Φ) ≠ 0: the tracer is provably not on the line along the branch, but no witness yet) or
    "undecided" (``reason``)."""

    status: str
    reason: str | None = None
    steps: list[Step] = field(default_factory=list)
    assign: dict[str, tuple[str, int]] = field(default_factory=dict)   # unknown -> (point, 0 = x / 1 = y)
    depth: int = 0
    norm_degree: int = -1
    pin: dict | None = None
    seconds: float = 0.0


class _Hom:
    """hom(f): substitute x_J = X_J/Z_J into a polynomial of the model context and clear the Z's."""

    def __init__(self, tower: Tower, names, assign: dict[str, tuple[str, int]], points, tau_index: int):
        self.T, self.names, self.assign, self.points, self.tau_index = tower, list(names), assign, points, tau_index
        self.cache: dict = {}

    def _pow(self, point: str, coord: int, e: int) -> Element:
        key = (point, coord, e)
        if key not in self.cache:
            self.cache[key] = self.T.power(self.points[point][coord], e)
        return self.cache[key]

    def __call__(self, poly: fmpq_mpoly) -> Element:
        T = self.T
        terms = poly.to_dict()
        degree: dict[str, int] = defaultdict(int)
        split = []
        for exps, coef in terms.items():
            per: dict[str, list[int]] = defaultdict(lambda: [0, 0])
            for v, e in zip(self.names, exps):
                if e and v in self.assign:
                    p, c = self.assign[v]
                    per[p][c] += e
            for p, (ax, ay) in per.items():
                degree[p] = max(degree[p], ax + ay)
            split.append((exps[self.tau_index], coef, per))
        out: Element = {}
        tau = T.ctx.gens()[0]
        for te, coef, per in split:
            term = T.lift(tau ** te * coef)
            for p, d in degree.items():
                ax, ay = per.get(p, (0, 0))
                term = T.mul(term, T.mul(T.mul(self._pow(p, 0, ax), self._pow(p, 1, ay)), self._pow(p, 2, d - ax - ay)))
            out = T.add(out, term)
        return out


def prove_on_line(linkage, assembly, branch: BranchResult, tracer: PointPoly, line, model=None) -> ExactResult:
    """Try the exact proof that ``tracer`` stays on ``line`` (a, b, c rationals) along ``branch``, a branch of
    ``model``'s system (default ``linkage.model``; ``prove_on_chain`` passes a σ chart's model, with the
    linkage's crank radius negated for the construction)."""
    start = time.perf_counter()
    try:
        steps = plan(linkage, assembly)
    except NotConstructible as exc:
        return ExactResult("undecided", f"no exact proof: {exc}", seconds=time.perf_counter() - start)
    model = linkage.model if model is None else model
    system = model.system
    names = list(system.names)
    parameter = system.parameters[0]
    assign: dict[str, tuple[str, int]] = {}
    for joint, (i, j) in model.joint_unknowns.items():
        assign[names[i]] = (joint, 0)
        assign[names[j]] = (joint, 1)
    ctx = fmpq_mpoly_ctx.get((parameter,), "lex")
    tower = Tower(ctx)
    points = realize(steps, tower, ctx.gens()[0])
    hom = _Hom(tower, names, assign, points, names.index(parameter))

    def done(status, reason=None, **kw):
        return ExactResult(status, reason, steps, assign, tower.depth, seconds=time.perf_counter() - start, **kw)

    for i, f in enumerate(system.equations):
        if hom(f):
            return done("undecided", f"no exact proof: the dyad construction does not satisfy the model's "
                                     f"equation {i} ({model.equations_of[i]}) identically")
    a, b, c = (fmpq(v.numerator, v.denominator) for v in line)
    X, Y, W = tracer.homogeneous
    phi = hom(X * a + Y * b + W * c)
    # relative norms from the top: the largest level j with N_{j+1..k}(Φ) = 0 in T_j keeps the
    # conjugates to separate at the pin to those that flip only w_{j+1}..w_k
    level, partial = tower.depth, phi
    while partial and level > 0:
        partial = tower.norm_step(partial, level)
        level -= 1
    if partial:
        return done("off-line", "N(Φ) ≠ 0: no conjugate of the tracer's distance vanishes identically",
                    norm_degree=partial[0].total_degree())
    pin, reason = _pin(tower, points, assign, phi, branch, level)
    if pin is None:
        return done("undecided", f"no exact proof: {reason}")
    return done("proved", pin=pin)


def _pin(tower: Tower, points, assign, phi: Element, branch: BranchResult, level: int):
    """A pin (t, piece, level, identical sign vectors) or (None, reason); conjugates flip only levels > level."""
    k = tower.depth
    flip_set = [f for f in range(1, 2 ** k) if f % (1 << level) == 0]
    identical = []
    for flips in flip_set:
        if tower.fixes_radicands(flips) and tower.conjugate(phi, flips) == phi:
            identical.append(flips)
    index = {v: i for i, v in enumerate(branch.system.variables)}
    last = "no branch pieces"
    candidates = []
    for piece_index, piece in enumerate(branch.pieces):
        for frac in (fmpq(1, 2), fmpq(1, 3), fmpq(5, 7)):
            candidates.append((piece_index, piece, piece.t_lo + (piece.t_hi - piece.t_lo) * frac))
        if len(candidates) >= 12:
            break
    with workprec(PIN_PREC):
        for piece_index, piece, t in candidates:
            ours = tower.conjugate_roots([t], [1] * k)
            bad = _ours_inside(tower, points, assign, index, piece, ours, t)
            if bad:
                last = f"at τ = {t}: {bad}"
                continue
            for flips in flip_set:
                if flips in identical:
                    continue
                signs = [-1 if flips >> j & 1 else 1 for j in range(k)]
                roots = []
                ok = True
                for j, radicand in enumerate(tower.radicands):
                    value = tower.evaluate(radicand, [t], roots)
                    if value.contains(0):
                        ok = False
                        break
                    roots.append(value.sqrt() * signs[j])
                if not ok or tower.evaluate(phi, [t], roots).contains(0):
                    last = f"at τ = {t}: the conjugate with signs {signs} is not certainly non-zero"
                    break
            else:
                identical_signs = [[-1 if f >> j & 1 else 1 for j in range(k)] for f in identical]
                return {"t": t, "piece": piece_index, "level": level, "identical": identical_signs}, None
    return None, last


def _ours_inside(tower, points, assign, index, piece, roots, t) -> str | None:
    for j, radicand in enumerate(tower.radicands):
        value = tower.evaluate(radicand, [t], roots[:j])
        if not (value.imag == 0 and value.real > 0):
            return f"radicand {j + 1} is not certainly positive"
    for var, (p, c) in assign.items():
        X, Y, Z = points[p]
        z = tower.evaluate(Z, [t], roots)
        if z.contains(0):
            return f"the homogeneous coordinate of {p} is not certainly non-zero"
        value = (tower.evaluate(X if c == 0 else Y, [t], roots) / z).real
        i = index[var]
        lo, hi = arb_endpoints(value)
        if not (lo > piece.box.lo[i] and hi < piece.box.hi[i]):
            return f"the construction's {var} is not strictly inside the certified branch box"
    return None


def certificate(result: ExactResult, branch: BranchResult, tracer: PointPoly, line, claim: dict, prov: dict) -> dict:
    """The tower-norm certificate (verdict PROVED) of a proved ExactResult."""
    if result.status != "proved":
        raise ValueError("only a proved result has a tower-norm certificate")
    system = branch.system
    branch_data = branch_certificate(branch, None, "PROVED", prov)["data"]
    assign = {var: [point, "xy"[coord]] for var, (point, coord) in result.assign.items()}
    X, Y, W = (poly_text(p, system.names) for p in tracer.homogeneous)
    data = {"prec": PIN_PREC, "branch": branch_data, "steps": [s.to_json() for s in result.steps],
            "assign": assign, "tracer": [X, Y, W], "line": [_q(fmpq(v.numerator, v.denominator)) for v in line],
            "pin": {"t": _q(result.pin["t"]), "piece": result.pin["piece"], "level": result.pin["level"],
                    "identical": result.pin["identical"]}}
    method = {"name": "tower-norm",
              "steps": "dyad construction over a tower of quadratic extensions, norm of the tracer's distance, "
                       "branch pin"}
    return _document("tower-norm", claim, "PROVED", system, method, data, prov)


# chains of chart segments -----------------------------------------------------------------------------
def prove_on_chain(linkage, chain, tracer_name: str, line) -> ExactResult:
    """The exact proof along a chain of chart segments (verify/linkages/model.py, "Charts"): the construction
    and the pin in one segment's chart — a τ segment if there is one (the tower over Q[τ]), else a σ segment
    (the same construction with the crank radius -r, over Q[σ]) — and the conclusion along the whole chain
    by the identity theorem (the chain is one connected analytic branch of regular configurations; see
    certificates/check/tower_norm.py). ``pin["segment"]`` names the segment."""
    from dataclasses import replace
    from types import SimpleNamespace

    from ..solve.hints import newton_float

    segments = [k for k, seg in enumerate(chain.segments) if seg.branch.pieces]
    order = sorted(segments, key=lambda k: chain.segments[k].half_turns % 2)
    result = ExactResult("undecided", "no certified chart segment")
    tried = set()
    for k in order:
        seg = chain.segments[k]
        chart = seg.half_turns % 2
        if chart in tried:
            continue
        tried.add(chart)
        model = seg.model
        drv = linkage.driver
        built = linkage if chart == 0 else replace(linkage, driver=replace(drv, length=-drv.length))
        piece = seg.branch.pieces[len(seg.branch.pieces) // 2]
        t = float((piece.t_lo + piece.t_hi) / 2)
        x, ok = newton_float(model.system, [float(v) for v in piece.box.midpoint()], [t])
        if not ok:
            x = [float(v) for v in piece.box.midpoint()]
        here = SimpleNamespace(tau0=t, positions=point_values(model, x, t))   # the construction's signs (a hint)
        result = prove_on_line(built, here, seg.branch, model.points[tracer_name], line, model=model)
        if result.status == "proved":
            result.pin["segment"] = k
            return result
        if result.status == "off-line":
            return result
    return result


def chain_certificate(result: ExactResult, chain, tracer: PointPoly, line, claim: dict, prov: dict) -> dict:
    """The tower-norm certificate (verdict PROVED) of a proof along a chain (``prove_on_chain``): data.branch the
    chain (model.chain_data), data.tracer the tracer in the τ chart, data.pin with its segment."""
    if result.status != "proved":
        raise ValueError("only a proved result has a tower-norm certificate")
    system = chain.tau_model.system
    assign = {var: [point, "xy"[coord]] for var, (point, coord) in result.assign.items()}
    X, Y, W = (poly_text(p, system.names) for p in tracer.homogeneous)
    data = {"prec": PIN_PREC, "branch": chain_data(chain), "steps": [s.to_json() for s in result.steps],
            "assign": assign, "tracer": [X, Y, W], "line": [_q(fmpq(v.numerator, v.denominator)) for v in line],
            "pin": {"segment": result.pin["segment"], "t": _q(result.pin["t"]), "piece": result.pin["piece"],
                    "level": result.pin["level"], "identical": result.pin["identical"]}}
    method = {"name": "tower-norm",
              "steps": "dyad construction over a tower of quadratic extensions in one chart, norm of the tracer's "
                       "distance, branch pin; the identity theorem along the chain of chart segments"}
    return _document("tower-norm", claim, "PROVED", system, method, data, prov)
