"""Decides the ``straight-line`` claims of a planar linkage (format kinecert.linkage/1).

Every verdict is about the branch through the assembled configuration (verify/linkages/model.py), certified
by chained parametric Krawczyk pieces over an OUTER rational enclosure of the claim's τ = tan(θ/2)
range (from the driver range's start, so the branch is connected to the assembly):

* exact claim (no tolerance), line given: PROVED by the tower-norm proof (verify/linkages/exact.py)
  over a complete branch; REFUTED by a certified configuration of the branch whose distance to the
  line is certainly > 0 (verify/linkages/deviation.py); otherwise UNDECIDED with the reason.
* exact claim without a line: a line is inferred as a HYPOTHESIS (verify/linkages/line_inference.py: the
  tracer certified at three rational τ at 256/512 bits, the line through two of them recognised as
  the only rational line of denominators <= 10^30 in the balls) and proved as above. Only that proof
  (PROVED) or three certified tracer positions that are certainly not collinear (REFUTED: the tracer
  is on no line at all) decide; a distance to an inferred line is never evidence (a missed guess of
  the line is no argument against straightness), so otherwise the verdict is UNDECIDED with what was tried.
* tolerance claim: a certified enclosure [lo, hi] of the maximum distance over the claim range;
  PROVED if hi <= tolerance, REFUTED if lo > tolerance. Without a line, a least-squares line is
  fitted and used (PROVED then says "within tolerance of this line", which proves "within tolerance
  of some line"; never REFUTED without a line: another line may be closer).
A branch that stops at a singular configuration inside the range gives UNDECIDED (unless a
refutation was found on the certified part) with ``branch_range_covered`` and ``singularities``.
Bounds that hold "for every θ" are certified over the OUTER τ enclosure (a superset of the range);
witnesses of a refutation ("at some θ") are searched in an INNER one, so they lie in the claim range.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from flint import arb, fmpq

from kinecert.certificates.canonical import rational_text

from ..arith.arbfun import arb_endpoints
from ..arith.numbers import angle_text
from ..arith.precision import workprec
from ..designfile import Claim, Design
from ..figures import decimal_down, decimal_up, enclosure
from ..solve.hints import fit_line
from ..solve.parametric import BranchResult
from ..solve.proofs import branch_certificate, partial_certificate, provenance
from ..verdicts import ClaimResult, Options, Verdict
from .exact import certificate as tower_certificate
from .exact import prove_on_line
from .line_inference import LineInference
from .line_inference import infer_line as _infer_line
from .model import (
    TAU,
    Chain,
    Linkage,
    StraightLine,
    branch,
    certificate_design,
    chart_angle,
    follow_chain,
    point_values,
    single_chart_shift,
    tau_interval,
    tracer_position,
)

RTOL = fmpq(1, 10 ** 9)
ATOL = fmpq(1, 10 ** 15)
NONCOLLINEAR_PREC = 256  # the retry of the non-collinear witnesses of a nearly straight tracer
WITNESS_SECONDS = 10.0   # the search for a configuration off the line of an unproved exact claim


def _deviation():
    from . import deviation

    return deviation


def decide_linkage_claim(design: Design, claim: Claim, options: Options) -> ClaimResult:
    linkage: Linkage = design.model
    sl = next(c for c in linkage.claims if c.index == claim.index)
    opts = options.for_claim(claim)
    drv = linkage.driver
    if single_chart_shift(drv.range[0], drv.range[1], drv.unit) is None:
        return _ChainDecision(design, linkage, claim, sl, opts).run()
    return _Decision(design, linkage, claim, sl, opts).run()


class _Decision:
    def __init__(self, design: Design, linkage: Linkage, claim: Claim, sl: StraightLine, opts: Options):
        self.design, self.linkage, self.claim, self.sl, self.opts = design, linkage, claim, sl, opts
        drv = linkage.driver
        self.unit = drv.unit
        self.tau_lo, _ = tau_interval(drv.range[0], sl.range[1], drv.unit)
        self.claim_tau = tau_interval(sl.range[0], sl.range[1], drv.unit)                 # ⊇ the claim's τ
        self.witness_tau = tau_interval(sl.range[0], sl.range[1], drv.unit, inner=True)   # ⊆ the claim's τ
        self.tracer = tracer_position(linkage, sl.tracer)
        self.figures: dict = {}
        self.figures["assembly"] = linkage.assembly.figure()   # which assembly (verify/linkages/assembly.py)

    # ------------------------------------------------------------------ helpers
    def result(self, verdict: Verdict, reason: str | None = None, certificate: dict | None = None) -> ClaimResult:
        if certificate is not None:   # the design data the independent checker rebuilds the model from
            certificate["design"] = certificate_design(self.linkage)
        return ClaimResult(self.claim.index, self.claim.kind, verdict, self.claim.expect, reason=reason,
                           figures=self.figures, certificate=certificate)

    def undecided(self, reason: str) -> ClaimResult:
        """UNDECIDED with the reason, and a ``partial`` certificate of what was established: the certified
        part of the branch (kind branch), when there is one."""
        return self.result(Verdict.UNDECIDED, reason, certificate=self.partial(reason))

    def partial(self, reason: str) -> dict | None:
        br = self.__dict__.get("branch")
        if not isinstance(br, BranchResult) or not br.pieces:
            return None
        part = branch_certificate(br, None, "PROVED", self.prov())
        return partial_certificate([part], self.cert_claim(), reason, self.prov(), problem=part["problem"])

    def cert_claim(self) -> dict:
        """The certificate's claim: the design claim's own fields, which the independent checker compares
        with what the data establish (it states the result in its own words)."""
        sl = self.sl
        return {"kind": self.claim.kind, "tracer": sl.tracer,
                "line": None if sl.line is None else [rational_text(v.as_rational()) if v.is_rational() else str(v)
                                                      for v in sl.line],   # (irrational: UNDECIDED, partial only)
                "tolerance": None if sl.tolerance is None else rational_text(sl.tolerance),
                "range": [angle_text(sl.range[0]), angle_text(sl.range[1])], "unit": self.unit}

    def prov(self) -> dict:
        """Provenance: the design file and the claim's index, and what the checker cannot verify."""
        prov = provenance({self.design.path: self.design.sha256}, [
            "the design data in the certificate are those of the design file as kinecert read it",
            self.assembly_assumption()])
        prov["source"] = {"file": self.design.path, "claim": self.claim.index}
        return prov

    def assembly_assumption(self) -> str:
        a = self.linkage.assembly
        how = {"only": "the only one", "assembly": "chosen by the file's assembly index",
               "near": "chosen as the one certainly nearest to the file's near positions"}.get(a.chosen_by, a.chosen_by)
        return (f"the assembly at the first driver value is the one the design file means: assembly {a.index} of "
                f"the {a.of} certified assemblies there, {how}")

    def theta(self, t: fmpq, up: bool) -> str:
        """θ = 2 atan(τ) (in the driver's unit) as an outward-rounded decimal."""
        with workprec(128):
            value = 2 * arb(t).atan()
            if self.unit == "deg":
                value = value * 180 / arb.pi()
            lo, hi = arb_endpoints(value)
            return decimal_up(hi, 12) if up else decimal_down(lo, 12)

    def in_theta(self, br: BranchResult) -> BranchResult:
        """The branch with its stop reported at θ in the driver's unit (follow_branch speaks of τ)."""
        from dataclasses import replace

        if br.singularity is None or not (br.reason or "").startswith("no certified piece beyond"):
            return br
        where = self.theta(br.singularity[0], False)
        return replace(br, reason=f"no certified piece beyond θ = {where} {self.unit} (singular configuration?)")

    def branch_figures(self, br: BranchResult) -> None:
        """The part of the claim range the certified branch covers (an inner bound) and where it stopped."""
        complete = br.reached >= self.claim_tau[1]
        lo, hi = self.sl.range
        covered_hi = str(hi) if complete else self.theta(br.reached, False)
        if not complete and br.reached <= self.claim_tau[0]:
            covered_hi = str(lo)
        self.figures["branch_range_covered"] = {"lo": str(lo), "hi": covered_hi, "unit": self.unit,
                                                "complete": complete}
        sing = []
        if br.singularity is not None:
            sing.append({"lo": self.theta(br.singularity[0], False), "hi": self.theta(br.singularity[1], True),
                         "unit": self.unit, "reason": br.reason})
        self.figures["singularities"] = sing
        self.figures["branch_pieces"] = len(br.pieces)
        self.figures["branch_tries"] = br.tries   # pieces tried (the work; load-independent)

    # ------------------------------------------------------------------ the decision
    def run(self) -> ClaimResult:
        sl = self.sl
        proved = self.family_instance()
        if proved is not None:
            return proved
        br = self.branch = self.follow()
        self.branch_figures(br)
        if not self.reaches(br):
            return self.undecided(f"the certified branch does not reach the claim range: {br.reason}")
        line = sl.line
        if line is not None and not all(v.is_rational() for v in line):
            return self.undecided("lines with irrational coefficients are not supported yet")
        line = None if line is None else tuple(v.as_rational() for v in line)
        if sl.tolerance is None:
            return self.exact(br, line)
        return self.tolerance(br, line)

    def family_instance(self) -> ClaimResult | None:
        """An exact claim on an instance of a proved family whose line holds in every conjugate: PROVED from the
        family certificate (verify/linkages/family_instance.py, which makes the checker's exact checks with its own
        flint arithmetic), without the per-instance branch, norm and pin; None otherwise."""
        from .family_instance import prove_instance

        found = prove_instance(self)
        if found is None:
            return None
        doc, figures = found
        self.figures.update(figures)
        self.figures["line"] = {k: str(v.as_rational()) for k, v in zip("abc", self.sl.line)}
        self.figures["max_deviation"] = {"lo": "0", "hi": "0"}
        self.figures["branch_range_covered"] = {"lo": str(self.sl.range[0]), "hi": str(self.sl.range[1]),
                                                "unit": self.unit, "complete": True}
        self.figures["singularities"] = []   # the Jacobian's norm has no root over the τ range (Sturm, certified)
        return ClaimResult(self.claim.index, self.claim.kind, Verdict.PROVED, self.claim.expect,
                           figures=self.figures, certificate=doc)

    def exact(self, br: BranchResult, line) -> ClaimResult:
        if line is None:
            return self.exact_inferred(br)
        self.figures["line"] = {"a": str(line[0]), "b": str(line[1]), "c": str(line[2])}
        complete = self.covers(br)
        proof = self.prove(br, line)
        if proof.status == "proved" and complete:
            return self.proved_on_line(proof, br, line)
        if proof.status != "proved":   # look for a certified configuration off the (given) line
            deviation = self.witness(br, line, fmpq(0))
            if deviation is not None:
                self.figures["max_deviation"] = {"lo": decimal_down(deviation.lo, 12),
                                                 "hi": None if deviation.hi is None else decimal_up(deviation.hi, 12)}
                if deviation.lo > 0:
                    return self.refuted(deviation, line, fmpq(0))
        if proof.status == "proved":   # exact on the covered part (the tower-norm argument needs no completeness)
            return self.proved_on_part(br)
        if proof.status == "off-line":
            return self.undecided(f"{proof.reason}, but no certified configuration off the line was found "
                                  f"(the deviation is below the certified resolution)")
        return self.undecided(proof.reason or "no exact proof")

    def exact_inferred(self, br: BranchResult) -> ClaimResult:
        """No line given: prove an inferred line exactly, or refute by three non-collinear positions;
        never a distance to the inferred line (it is a guess, not the claim)."""
        guess = self.infer(br)
        self.figures["line_inference"] = guess.figures()
        if guess.line is None:
            return self.refute_noncollinear(br, f"no line inferred ({guess.reason})", high=guess.noncollinear)
        line = guess.line
        self.figures["line"] = {"a": str(line[0]), "b": str(line[1]), "c": str(line[2]), "inferred": True}
        proof = self.prove(br, line)
        if proof.status == "proved":
            if self.covers(br):
                return self.proved_on_line(proof, br, line)
            return self.proved_on_part(br)
        return self.refute_noncollinear(br, f"the inferred line {_line_text(line)} could not be proved "
                                            f"({proof.reason or proof.status}); an inferred line is a guess, "
                                            "no evidence against straightness", high=proof.status == "off-line")

    def prove(self, br: BranchResult, line):
        proof = prove_on_line(self.linkage, self.linkage.assembly, br, self.tracer, line)
        self.figures["exact_method"] = proof.status if proof.status != "proved" else "tower-norm"
        self.figures["tower_depth"] = proof.depth
        return proof

    def proved_on_line(self, proof, br: BranchResult, line) -> ClaimResult:
        self.figures["max_deviation"] = {"lo": "0", "hi": "0"}
        return self.result(Verdict.PROVED, certificate=self.tower_doc(proof, br, line))

    def proved_on_part(self, br: BranchResult) -> ClaimResult:
        self.figures["max_deviation"] = {"lo": "0", "hi": "0", "over": "branch_range_covered"}
        return self.undecided(f"the tracer stays on the line along the certified part, but the branch stops "
                              f"before the end of the claim range: {br.reason}")

    def tolerance(self, br: BranchResult, line) -> ClaimResult:
        tol = fmpq(self.sl.tolerance.numerator, self.sl.tolerance.denominator)
        if line is None:
            line = self.fit(br)
            if line is None:
                return self.undecided("no line was given and too few tracer positions were sampled to fit one")
            self.figures["line"] = {"a": str(line[0]), "b": str(line[1]), "c": str(line[2]), "fitted": True}
        else:
            self.figures["line"] = {"a": str(line[0]), "b": str(line[1]), "c": str(line[2])}
        complete = self.covers(br)
        if complete and self.sl.line is not None and self.on_line_at_sampled_max(br, line):
            # the tracer may be exactly on the line, where the mean-value bound converges only as O(h²):
            # the exact proof (distance identically 0 <= tolerance) decides at once
            proof = self.prove(br, line)
            if proof.status == "proved":
                return self.proved_on_line(proof, br, line)
        deviation = self.deviation(br, line, stop_above=None)
        if deviation is None:
            return self.undecided("no certified deviation bound")
        if deviation.lo > tol and self.sl.line is None:
            return self.undecided(f"the tracer is farther than {self.sl.tolerance} from the fitted line "
                                  f"{_line_text(line)} (certified distance > {decimal_down(deviation.lo, 6)}); a fitted "
                                  "line is a guess and another line may be closer, so this refutes nothing")
        if deviation.lo > tol:   # refute with a witness inside the claim range
            witness = self.witness(br, line, tol)
            if witness is not None and witness.lo > tol:
                return self.refuted(witness, line, tol)
            return self.undecided(f"the maximum distance exceeds the tolerance {self.sl.tolerance} only at the "
                                  "end of the claim range's outer τ enclosure: no witness inside the range")
        if deviation.hi is not None and deviation.hi <= tol and complete:
            return self.result(Verdict.PROVED, certificate=self.bound_doc(deviation, "PROVED", br))
        if not complete:
            return self.undecided(f"the certified branch stops before the end of the claim range: {br.reason}")
        return self.undecided(f"the certified maximum deviation [{decimal_down(deviation.lo, 6)}, "
                              f"{decimal_up(deviation.hi, 6) if deviation.hi is not None else '?'}] straddles "
                              f"the tolerance {self.sl.tolerance} ({deviation.reason or 'not refined further'})")

    def deviation_figures(self, result):
        """Report a certified deviation enclosure in the figures; returns it."""
        if result.hi is None:
            self.figures["max_deviation"] = {"lo": decimal_down(result.lo, 12), "hi": None}
        else:
            self.figures["max_deviation"] = enclosure(result.lo, result.hi, 12)
        self.figures["max_deviation_converged"] = bool(result.converged)
        parts = [r for _, r in result.parts] if hasattr(result, "parts") else [result]
        self.figures["deviation_leaves"] = sum(len(r.leaves) for r in parts)
        self.figures["deviation_tries"] = sum(r.counts.get("tries", 0) for r in parts)   # leaves tried
        return result

    def on_line_at_sampled_max(self, br: BranchResult, line) -> bool:
        """A hint: the certified distance at the polished sampled argmax does not exclude 0."""
        part = restrict(br, self.claim_tau[0], self.claim_tau[1])
        return part is not None and _deviation().deviation_witness(part.system, TAU, part, self.tracer, line).lo == 0

    def deviation(self, br: BranchResult, line, stop_above):
        part = restrict(br, self.claim_tau[0], self.claim_tau[1])
        if part is None:
            return None
        # claims on the same tracer, line and range share one refinement (a tolerance claim and its
        # tighter twin): the certified [lo, hi] does not depend on the tolerance when stop_above is None
        cache = self.linkage.__dict__.setdefault("_deviations", {})
        key = (self.sl.tracer, tuple(fmpq(v.numerator, v.denominator) if isinstance(v, Fraction) else v
                                     for v in line), part.t0, part.t1, len(part.pieces), self.opts.seconds)
        result = cache.get(key) if stop_above is None else None
        if result is None:
            result = _deviation().max_deviation(part.system, TAU, part, self.tracer, line, rtol=RTOL, atol=ATOL,
                                                seconds=self.opts.seconds, stop_above=stop_above)
            if stop_above is None and result.converged:
                cache[key] = result
        return self.deviation_figures(result)

    def witness(self, br: BranchResult, line, tol: fmpq):
        """A certified configuration at distance > ``tol`` from the line, INSIDE the claim range (the inner
        τ enclosure): the polished sampled argmax first, then a short branch-and-bound search that ends
        as soon as lo > tol. None when the branch does not reach that range."""
        part = restrict(br, self.witness_tau[0], self.witness_tau[1])
        if part is None:
            return None
        result = _deviation().deviation_witness(part.system, TAU, part, self.tracer, line)
        if not result.lo > tol:
            result = _deviation().max_deviation(part.system, TAU, part, self.tracer, line, rtol=RTOL, atol=ATOL,
                                                seconds=min(self.opts.seconds, WITNESS_SECONDS), stop_above=tol)
        return result

    def refuted(self, deviation, line, tol) -> ClaimResult:
        return self.result(Verdict.REFUTED, certificate=self.bound_doc(deviation, "REFUTED", self.branch))

    def refute_noncollinear(self, br: BranchResult, why: str, high: bool = False) -> ClaimResult:
        """REFUTED by three certified tracer positions (inside the claim range) that are certainly not
        collinear, else UNDECIDED with ``why``. ``high``: the line inference already saw three
        non-collinear positions at high precision, so a failed 53-bit search is retried at 256 bits."""
        witnesses = self.noncollinear(br, high)
        if witnesses is None:
            return self.undecided(f"{why}; no three certified non-collinear tracer positions in the claim range "
                                  "either")
        return self.result(Verdict.REFUTED, certificate=self.bound_doc(witnesses, "REFUTED", br))

    # ------------------------------------------------------------------ the single τ chart (hooks)
    def follow(self):
        return self.in_theta(_branch(self.linkage, self.tau_lo, self.claim_tau[1], self.opts))

    def reaches(self, br) -> bool:
        return bool(br.pieces) and br.reached > self.claim_tau[0]

    def covers(self, br) -> bool:
        return br.reached >= self.claim_tau[1]

    def infer(self, br):
        return _infer_line(br, self.tracer, self.claim_tau)

    def fit(self, br):
        return fitted_line(self.linkage, br, self.sl.tracer, self.claim_tau)

    def tower_doc(self, proof, br, line) -> dict:
        return tower_certificate(proof, br, self.tracer, line, self.cert_claim(), self.prov())

    def bound_doc(self, result, verdict: str, br) -> dict:
        return _deviation().branch_max_certificate(result, self.cert_claim(), verdict, self.prov(), whole=br)

    def noncollinear(self, br, high: bool):
        part = restrict(br, self.witness_tau[0], self.witness_tau[1])
        witnesses = None
        if part is not None:
            for prec in (53, NONCOLLINEAR_PREC) if high else (53,):
                witnesses = _deviation().noncollinear_witnesses(part.system, TAU, part, self.tracer, prec=prec)
                if witnesses is not None:
                    break
        return witnesses


class _ChainDecision(_Decision):
    """A claim whose driver range leaves [-3π/4, 3π/4] (mod 2π): through θ = π, or a full turn. The branch is
    a chain of chart segments over the WHOLE driver range (verify/linkages/model.py, "Charts";
    ``follow_chain``), and the claim range is a stretch of it between two positions (segment, parameter):
    outer ones (``locate`` with the outer side of each bound) for "for every θ", inner ones for witnesses.
    The decisions are those of _Decision; the proofs run per segment, in each segment's chart (its system
    and tracer), and the certificates hold the whole chain (kinds branch-max and tower-norm with chained
    data.branch; certificates/check/branches.py)."""

    def __init__(self, design: Design, linkage: Linkage, claim: Claim, sl: StraightLine, opts: Options):
        self.design, self.linkage, self.claim, self.sl, self.opts = design, linkage, claim, sl, opts
        self.unit = linkage.driver.unit
        self.tracer = tracer_position(linkage, sl.tracer)
        self.figures: dict = {}
        self.figures["assembly"] = linkage.assembly.figure()

    def family_instance(self):   # the family path is single-chart (the sign conditions are over τ)
        return None

    def tracer_in(self, segment):
        return segment.model.points[self.sl.tracer]

    def follow(self) -> Chain:
        chain = _chain(self.linkage, self.opts)
        lo, hi = self.sl.range
        self.outer = (chain.locate(lo, up=False), chain.locate(hi, up=True))
        self.inner = (chain.locate(lo, up=True), chain.locate(hi, up=False))
        return chain

    def position_text(self, position, up: bool) -> str:
        s, p = position
        lo, hi = arb_endpoints(chart_angle(self.branch.segments[s].half_turns, p, self.unit))
        return decimal_up(hi, 12) if up else decimal_down(lo, 12)

    def branch_figures(self, chain: Chain) -> None:
        lo, hi = self.sl.range
        reached = chain.reached()
        complete = self.covers(chain)
        if complete:
            covered_hi = angle_text(hi)
        elif reached is None or self.outer[0] is None or not reached > self.outer[0]:
            covered_hi = angle_text(lo)
        else:
            covered_hi = self.position_text(reached, False)
        self.figures["branch_range_covered"] = {"lo": angle_text(lo), "hi": covered_hi, "unit": self.unit,
                                                "complete": complete}
        sing = []
        if chain.stop is not None:
            m, a, b = chain.stop
            sing.append({"lo": decimal_down(arb_endpoints(chart_angle(m, a, self.unit))[0], 12),
                         "hi": decimal_up(arb_endpoints(chart_angle(m, b, self.unit))[1], 12),
                         "unit": self.unit, "reason": chain.reason})
        self.figures["singularities"] = sing
        self.figures["branch_pieces"] = chain.pieces
        self.figures["branch_tries"] = sum(seg.branch.tries for seg in chain.segments)
        self.figures["chart_segments"] = [{"chart": seg.parameter, "half_turns": seg.half_turns,
                                           "pieces": len(seg.branch.pieces)} for seg in chain.segments]
        if self.linkage.driver.full_turn:
            self.figures["closes"] = chain.closes

    # positions and parts
    def reaches(self, chain: Chain) -> bool:
        reached = chain.reached()
        return reached is not None and self.outer[0] is not None and reached > self.outer[0]

    def covers(self, chain: Chain) -> bool:
        reached = chain.reached()
        return reached is not None and self.outer[1] is not None and reached >= self.outer[1]

    def parts(self, chain: Chain, ends) -> list:
        """[(segment index, the segment's branch clipped to the stretch, tracer)] between two positions."""
        first, last = ends
        out = []
        if first is None or last is None:
            return out
        for s, seg in enumerate(chain.segments):
            if not seg.branch.pieces or s < first[0] or s > last[0]:
                continue
            lo = first[1] if s == first[0] else seg.branch.t0
            hi = last[1] if s == last[0] else seg.branch.t1
            part = restrict(seg.branch, lo, hi)
            if part is not None:
                out.append((s, part, self.tracer_in(seg)))
        return out

    def largest(self, parts):
        return max(parts, key=lambda item: item[1].reached - item[1].t0, default=None)

    # the hooks of _Decision
    def infer(self, chain: Chain):
        best = self.largest(self.parts(chain, self.outer))
        if best is None:   # not reached: run() decides before (reaches)
            seg = chain.segments[0]
            best = (0, seg.branch, self.tracer_in(seg))
        _, part, tracer = best
        return _infer_line(part, tracer, (part.t0, part.reached))

    def fit(self, chain: Chain):
        pts = []
        for s, part, _ in self.parts(chain, self.outer):
            pts += list(sample_tracer(self.linkage, part, self.sl.tracer, (part.t0, part.reached),
                                      model=chain.segments[s].model))
        return _fit(np.array(pts))

    def prove(self, chain: Chain, line):
        from .exact import prove_on_chain

        proof = prove_on_chain(self.linkage, chain, self.sl.tracer, line)
        self.figures["exact_method"] = proof.status if proof.status != "proved" else "tower-norm"
        self.figures["tower_depth"] = proof.depth
        return proof

    def tower_doc(self, proof, chain: Chain, line) -> dict:
        from .exact import chain_certificate

        return chain_certificate(proof, chain, self.tracer, line, self.cert_claim(), self.prov())

    def bound_doc(self, result, verdict: str, chain: Chain) -> dict:
        return _deviation().chain_branch_max_certificate(result, chain, self.tracer, self.cert_claim(), verdict,
                                                         self.prov())

    def on_line_at_sampled_max(self, chain: Chain, line) -> bool:
        parts = self.parts(chain, self.outer)
        return bool(parts) and _deviation().chain_deviation_witness(parts, line).lo == 0

    def deviation(self, chain: Chain, line, stop_above):
        parts = self.parts(chain, self.outer)
        if not parts:
            return None
        result = _deviation().chain_max_deviation(parts, line, rtol=RTOL, atol=ATOL, seconds=self.opts.seconds,
                                                  stop_above=stop_above)
        return self.deviation_figures(result)

    def witness(self, chain: Chain, line, tol: fmpq):
        parts = self.parts(chain, self.inner)
        if not parts:
            return None
        result = _deviation().chain_deviation_witness(parts, line)
        if not result.lo > tol:
            result = _deviation().chain_max_deviation(parts, line, rtol=RTOL, atol=ATOL,
                                                      seconds=min(self.opts.seconds, WITNESS_SECONDS), stop_above=tol)
        return result

    def noncollinear(self, chain: Chain, high: bool):
        best = self.largest(self.parts(chain, self.inner))
        if best is None:
            return None
        s, part, tracer = best
        param = chain.segments[s].parameter
        for prec in (53, NONCOLLINEAR_PREC) if high else (53,):
            found = _deviation().noncollinear_witnesses(part.system, param, part, tracer, prec=prec)
            if found is not None:
                return _deviation().ChainDeviation.of([(s, found)], None)
        return None


def _chain(linkage: Linkage, opts: Options) -> Chain:
    """The certified chain over the whole driver range, cached per linkage."""
    cache = linkage.__dict__.setdefault("_branches", {})
    if "chain" not in cache:
        drv = linkage.driver
        cache["chain"] = follow_chain(linkage, linkage.assembly, drv.range[0], drv.range[1], seconds=opts.seconds)
    return cache["chain"]


def _line_text(line) -> str:
    a, b, c = (str(v) for v in line)
    return f"({a}) x + ({b}) y + ({c}) = 0"


def restrict(br: BranchResult, lo: fmpq, hi: fmpq) -> BranchResult | None:
    """The part of a certified branch over [lo, hi] ∩ [t0, reached]: pieces clipped to it (a piece's
    Krawczyk test over a τ interval holds over every sub-interval: inclusion isotonicity). None if empty."""
    from dataclasses import replace

    lo, hi = max(lo, br.t0), min(hi, br.reached)
    if not lo < hi:
        return None
    pieces = []
    for p in br.pieces:
        a, b = max(p.t_lo, lo), min(p.t_hi, hi)
        if a < b:
            pieces.append(replace(p, t_lo=a, t_hi=b))
    return replace(br, t0=lo, t1=hi, pieces=pieces, reason=None if hi == br.t1 else br.reason)


def _branch(linkage: Linkage, t0: fmpq, t1: fmpq, opts: Options) -> BranchResult:
    """The certified branch from the driver start over [t0, t1], cached per linkage and range."""
    cache = linkage.__dict__.setdefault("_branches", {})
    key = (t0, t1)
    if key not in cache:
        cache[key] = branch(linkage, linkage.assembly, (t0, t1), seconds=opts.seconds)
    return cache[key]


# the coupler curve in floats (hints) ---------------------------------------------------------------
def sample_tracer(linkage: Linkage, br: BranchResult, name: str, t_range, model=None) -> np.ndarray:
    """Float tracer positions along the certified branch (Newton from each piece's point; a hint), in the
    chart of ``model`` (default: the τ chart's)."""
    from ..solve.hints import newton_float

    model = linkage.model if model is None else model
    lo, hi = float(t_range[0]), float(t_range[1])
    out = []
    for piece in br.pieces:
        a, b = float(piece.t_lo), float(piece.t_hi)
        if b < lo or a > hi:
            continue
        for t in np.linspace(max(a, lo), min(b, hi), 3):
            x, ok = newton_float(model.system, [float(v) for v in piece.point], [float(t)])
            if ok:
                out.append(point_values(model, x, float(t))[name])
    return np.array(out)


def fitted_line(linkage, br, tracer, t_range) -> tuple[Fraction, Fraction, Fraction] | None:
    """A least-squares line through the sampled coupler curve, rounded to rationals (a hint: the
    tolerance claim is then decided for this line; PROVED for it proves "within tolerance of some
    line", a distance above the tolerance refutes nothing). None with fewer than two samples."""
    return _fit(sample_tracer(linkage, br, tracer, t_range))


def _fit(pts: np.ndarray) -> tuple[Fraction, Fraction, Fraction] | None:
    if len(pts) < 2:
        return None
    a, b, c, _ = fit_line(pts)
    scale = max(abs(a), abs(b))
    if not (math.isfinite(scale) and scale > 0 and math.isfinite(c)):
        return None
    return tuple(Fraction(v / scale).limit_denominator(10 ** 9) for v in (a, b, c))


def infer_line(linkage, br, tracer, t_range) -> LineInference:
    """The hypothesis line of the named tracer along ``br`` (verify/linkages/line_inference.py): ``.line`` is
    (a, b, c) with the pivot coefficient 1, or None with ``.reason``. Only the exact proof decides."""
    return _infer_line(br, tracer_position(linkage, tracer), t_range)
