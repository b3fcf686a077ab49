"""Property tests of the straight-line verdicts (issue 4): the Dijksman family is PROVED, one changed
bar is never PROVED, and certified deviation bounds bracket 50-digit samples."""

from __future__ import annotations

import copy
import tomllib
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify.linkages.check import decide_linkage_claim
from kinecert.verify.designfile import Design
from kinecert.verify.linkages.families import dijksman_design, dijksman_instances
from kinecert.verify.linkages.model import parse_linkage, tracer_position
from kinecert.verify.arith.polynomial import TermList
from kinecert.verify.verdicts import Options, Verdict

ROOT = Path(__file__).resolve().parents[2]
LINKAGES = ROOT / "examples" / "linkages"
FEW = max(3, settings.default.max_examples // 10)


def _decide(doc: dict):
    name, linkage, claims = parse_linkage(doc, "generated.toml")
    design = Design("generated.toml", doc["format"], name, linkage, claims, "0" * 64)
    return [decide_linkage_claim(design, c, Options(seconds=60)) for c in claims]


@settings(max_examples=FEW, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dijksman_instances())
def test_assembling_dijksman_instances_are_proved(abcd):
    (result,) = _decide(dijksman_design(*abcd))
    assert result.verdict is Verdict.PROVED, result.reason
    assert result.figures["exact_method"] == "tower-norm"
    report = check_document(seal(result.certificate))
    assert report.valid, report.reasons


EXACT = {name: tomllib.loads((LINKAGES / f"{name}.toml").read_text())
         for name in ("peaucellier", "hart-a-frame", "bricard", "dijksman")}


@settings(max_examples=FEW, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(EXACT)), st.data(),
       st.fractions(min_value=Fraction(1, 1000), max_value=Fraction(1, 50), max_denominator=1000),
       st.sampled_from([1, -1]))
def test_one_changed_bar_is_never_proved(name, data, delta, sign):
    doc = copy.deepcopy(EXACT[name])
    bar = data.draw(st.sampled_from(sorted(doc["bars"])))
    doc["bars"][bar] = str(Fraction(str(doc["bars"][bar])) * (1 + sign * delta))
    try:
        results = _decide(doc)
    except Exception as exc:   # the changed design may no longer assemble (or not regularly): bad input
        assert any(s in str(exc) for s in ("cannot reach", "cannot meet", "no assembly", "a singular configuration",
                                           "could not enumerate", "do not choose")), exc
        return
    for r in results:
        assert r.verdict is not Verdict.PROVED
        assert r.verdict is Verdict.REFUTED or r.reason


# certified deviation vs 50-digit samples ---------------------------------------------------------
APPROXIMATE = ("watt", "chebyshev", "chebyshev-lambda", "roberts", "hoekens")


def _mp_tracer_distance(doc, claim_index: int, count: int):
    """(τ, distance) at ``count`` driver values of the claim range, by 50-digit Newton along the branch."""
    _, linkage, _ = parse_linkage(doc, "x.toml")
    model, sl = linkage.model, linkage.claims[claim_index]
    system = model.system
    polys = [TermList.of(p) for p in system.equations]
    jac = [[TermList.of(p) for p in row] for row in system.jacobian]
    P = tracer_position(linkage, sl.tracer)
    tx, ty = TermList.of(P.x), TermList.of(P.y)

    def ev(t, vals):
        return mpmath.fsum(mpmath.mpf(int(c.p)) / int(c.q) * mpmath.fprod(v ** e for v, e in zip(vals, ex))
                           for ex, c in zip(t.exponents, t.coefficients))

    a, b, c = (mpmath.mpf(int(v.as_rational().numerator)) / int(v.as_rational().denominator) for v in sl.line)
    scale = mpmath.pi / 180 if linkage.driver.unit == "deg" else 1
    out = []
    with mpmath.workdps(50):
        x = [mpmath.mpf(v) for v in linkage.assembly.x]
        theta0 = mpmath.mpf(linkage.driver.range[0].numerator) / linkage.driver.range[0].denominator
        lo = mpmath.mpf(sl.range[0].numerator) / sl.range[0].denominator
        hi = mpmath.mpf(sl.range[1].numerator) / sl.range[1].denominator
        thetas = [theta0 + (lo - theta0) * k / 50 for k in range(50)] + \
                 [lo + (hi - lo) * k / (count - 1) for k in range(count)]
        for i, th in enumerate(thetas):
            tau = mpmath.tan(th * scale / 2)
            for _ in range(30):
                vals = x + [tau]
                F = mpmath.matrix([ev(p, vals) for p in polys])
                J = mpmath.matrix([[ev(q, vals) for q in row] for row in jac])
                dx = mpmath.lu_solve(J, F)
                x = [xi - di for xi, di in zip(x, dx)]
                if mpmath.norm(dx) < mpmath.mpf(10) ** -45:
                    break
            if i >= 50:
                vals = x + [tau]
                w = (1 + tau * tau) ** P.k
                d = abs(a * ev(tx, vals) + b * ev(ty, vals) + c * w) / (w * mpmath.sqrt(a * a + b * b))
                out.append((th, d))
    return out


def _certified(doc, claim_index: int):
    results = _decide(doc)
    dev = results[claim_index].figures["max_deviation"]
    return mpmath.mpf(dev["lo"]), mpmath.mpf(dev["hi"])


@pytest.mark.parametrize("name", APPROXIMATE)
def test_sampled_50_digit_maximum_is_below_the_certified_upper_bound(name):
    doc = tomllib.loads((LINKAGES / f"{name}.toml").read_text())
    lo, hi = _certified(doc, 0)
    samples = _mp_tracer_distance(doc, 0, 200)
    assert max(d for _, d in samples) <= hi


@pytest.mark.slow
@pytest.mark.parametrize("name", APPROXIMATE)
def test_ten_thousand_samples_and_the_polished_argmax_lie_in_the_bracket(name):
    doc = tomllib.loads((LINKAGES / f"{name}.toml").read_text())
    lo, hi = _certified(doc, 0)
    samples = _mp_tracer_distance(doc, 0, 10_000)
    best = max(samples, key=lambda s: s[1])
    assert best[1] <= hi
    # polish: golden-section search around the sampled argmax (or the sampled end point)
    thetas = [s[0] for s in samples]
    k = thetas.index(best[0])
    window = samples[max(k - 1, 0):k + 2]
    lo_t, hi_t = window[0][0], window[-1][0]
    fine = _mp_dense(doc, lo_t, hi_t)
    top = max(fine)
    assert lo <= top * (1 + mpmath.mpf(10) ** -12) and top <= hi


def _mp_dense(doc, lo_t, hi_t):
    d = copy.deepcopy(doc)
    rng = [Fraction(str(v)) for v in d["claims"][0].get("range", d["driver"]["range"])]
    a = max(Fraction(float(lo_t)).limit_denominator(10 ** 12), rng[0])
    b = min(Fraction(float(hi_t)).limit_denominator(10 ** 12), rng[1])
    d["claims"] = [dict(d["claims"][0], range=[str(a), str(b)])]
    return [v for _, v in _mp_tracer_distance(d, 0, 400)]
