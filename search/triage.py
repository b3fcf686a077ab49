"""Certified triage of a search candidate through verify/: every candidate ends with a verdict.

- CERTIFIED_DESIGN — a square system (9 points for a four-bar; fewer points with the first structural
  unknowns fixed at the candidate's rounded, exact values): the Krawczyk test (verify/solve/krawczyk.py)
  proves that exactly one exact solution lies in a small box around the candidate, so an exact design
  exists there and passes through the precision points EXACTLY; an Arb check over that box proves every
  link longer than ``bounds.min_length`` (non-degenerate). Certificate kind ``krawczyk``.
- REFUTED_NEAR_MISS — an over-determined system (more points than the linkage can pass): one equation's
  natural Arb enclosure over a box around the candidate excludes 0 (verify/solve/exclusion.py), so no
  exact solution lies in that box: the candidate is a near miss, not a design. The box is grown by
  factors of 16 while exclusion still holds; the largest excluded box is certified. This is the
  rigorous form of Luo & Dai's observation that "all the converged solutions are not exact solutions"
  (Section 2.2). Certificate kind ``exclusion``.
- UNDECIDED — with the reason (Krawczyk failed up to the precision cap: a singular or ill-conditioned
  solution; the certified box may hold a degenerate linkage; the residual is too small to exclude).
  A Stephenson-I candidate that satisfies Dijksman's straight-line conditions (``linkagefile.
  dijksman_member``) lies next to a positive-dimensional solution set, which no isolating test can
  certify; its record's ``note`` (and an UNDECIDED reason) says so, and the straight-line decider proves
  its linkage file's line claim instead. (An over-determined system's exclusion may still refute the
  float candidate's own small box: the exact family members lie outside it, ~1e-10 away.)

Determinism (verify/README.md): the float candidate is a hint only. Before it reaches verify/ it is
rounded to a dyadic grid (2^-40 relative) and fixed unknowns to 2^-20, so that hints differing in
their last bits (another BLAS kernel, another worker) give the same certificate bytes; verify/ then
polishes and certifies with its bit-reproducible hints.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from flint import arb, fmpq

from kinecert.certificates.canonical import seal
from kinecert.verify.arith.box import Box
from kinecert.verify.arith.precision import workprec
from kinecert.verify.solve.exclusion import exclude
from kinecert.verify.solve.krawczyk import certify_root
from kinecert.verify.solve.proofs import exclusion_certificate, krawczyk_certificate, provenance

CERTIFIED_DESIGN, REFUTED_NEAR_MISS, UNDECIDED = "CERTIFIED_DESIGN", "REFUTED_NEAR_MISS", "UNDECIDED"
VERDICTS = (CERTIFIED_DESIGN, REFUTED_NEAR_MISS, UNDECIDED)


def dyadic(value: float, bits: int) -> Fraction:
    """``value`` rounded to the grid 2^(e − bits), e the binary exponent of 1 + |value| (exact ops only)."""
    _, e = math.frexp(1.0 + abs(value))
    step = Fraction(2) ** (e - bits)
    return Fraction(round(Fraction(value) / step)) * step


def _fq(x: Fraction) -> fmpq:
    return fmpq(x.numerator, x.denominator)


def _prov(problem, extra: list[str]) -> dict:
    spec = problem.spec
    name = spec.path.replace("\\", "/").rsplit("/", 1)[-1] if spec.path else "synthesis"
    return provenance({name: spec.sha256} if spec.sha256 else {}, [
        "the equations are the synthesis system of the file named in inputs (its precision points as the "
        "coefficients); that file is not verified", *extra])


def triage(problem, x: np.ndarray, prec: int = 53, max_prec: int = 212) -> dict:
    """The verdict on candidate ``x`` (floats) with its reason, certificate (sealed) and figures."""
    x = np.asarray(x, dtype=np.float64)
    if not np.all(np.isfinite(x)):
        return {"verdict": UNDECIDED, "reason": "the candidate is not finite"}
    out = _refute(problem, x, prec) if problem.shape == "over" else _certify(problem, x, prec, max_prec)
    if getattr(problem, "kind", "") == "stephenson-i":
        from .linkagefile import SNAP, dijksman_member
        if dijksman_member(problem, x) is not None:
            note = (f"the candidate satisfies Dijksman's conditions (Luo & Dai case (e)) within {SNAP:g} relative "
                    "(a float test, not evidence): probably next to a positive-dimensional solution set "
                    "(Dijksman's straight-line family), not an isolated design; handed to the straight-line "
                    "decider (the linkage file holds the exact member next to it, with an exact line claim)")
            out["note"] = note
            out["family"] = "dijksman"
            if out["verdict"] == UNDECIDED:
                out["reason"] += "; " + note
    return out


def _certify(problem, x, prec, max_prec) -> dict:
    names = problem.system.variables
    index = {n: i for i, n in enumerate(names)}
    fixed = {name: dyadic(float(x[index[name]]), 20) for name in problem.fixed_for_square()}
    system = problem.triage_system(fixed)
    hint = [dyadic(float(x[index[v]]), 40) for v in system.variables]
    root = certify_root(system, hint, prec=prec, max_prec=max_prec)
    out = {"fixed": {k: _text(v) for k, v in fixed.items()}}
    if not root.certified:
        out.update(verdict=UNDECIDED, reason=f"Krawczyk: {root.reason}")
        return out
    # non-degeneracy, rigorously over the certified box: every link longer than min_length
    with workprec(root.prec + 64):
        balls = dict(zip(system.variables, root.box.to_arbs()))
        values = {k: (balls[k] if k in balls else arb(_fq(fixed[k]))) for k in problem.structural}
        lens = problem.length_polys(values)
        bound = arb(_fq(problem.spec.min_length))
        bound = bound * bound
        short = [k for k, v in lens.items() if not v > bound]
    box = [[_text(lo), _text(hi)] for lo, hi in zip(root.enclosure.lo, root.enclosure.hi)]
    out["enclosure"] = dict(zip(system.variables, box))
    out["width"] = float(max(root.enclosure.widths()))
    if short:
        out.update(verdict=UNDECIDED, reason="the certified box may hold a degenerate linkage (link "
                   f"{', '.join(short)} not certainly longer than bounds.min_length)")
        return out
    assumptions = [] if not fixed else [
        f"the unknowns {', '.join(fixed)} are fixed at the values in the equations (the synthesis has "
        f"{len(fixed)} free parameters with {problem.npoints} points)"]
    doc = krawczyk_certificate(system, root, None, "PROVED", _prov(problem, assumptions))
    out.update(verdict=CERTIFIED_DESIGN, reason=None, certificate=seal(doc), point=_polished(root))
    return out


def _polished(root) -> list[float]:
    return [float((lo + hi) / 2) for lo, hi in zip(root.enclosure.lo, root.enclosure.hi)]


def _refute(problem, x, prec) -> dict:
    system = problem.system
    centre = [dyadic(float(v), 40) for v in x]
    best = None
    for k in range(44, 0, -4):   # radii 2^-44 ... 2^-4 relative: keep the largest excluded box
        rad = [Fraction(2) ** (math.frexp(1.0 + abs(float(c)))[1] - k) for c in centre]
        box = Box.from_intervals([(_fq(c - r), _fq(c + r)) for c, r in zip(centre, rad)])
        res = exclude(system, box, prec=prec)
        if not res.excluded:
            break
        best = (res, k)
    if best is None:
        resid = float(np.max(np.abs(problem.batched.residual(x[None, :])[0])))
        return {"verdict": UNDECIDED, "reason": "over-determined: no equation excludes 0 on a box of radius 2^-44 "
                f"relative (float residual {resid:.3g}): an exact solution may lie near"}
    res, k = best
    doc = exclusion_certificate(system, res, None, "PROVED", _prov(problem, []))
    return {"verdict": REFUTED_NEAR_MISS, "reason": None, "certificate": seal(doc),
            "box_radius_log2": -k, "equation": res.equation}


def _text(q) -> str:
    q = Fraction(int(q.p), int(q.q)) if isinstance(q, fmpq) else Fraction(q)
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"
