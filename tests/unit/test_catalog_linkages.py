"""examples/linkages: every catalog file parses, assembles, has a certified branch over its claim
ranges (except the dead-centre file, whose branch must stop at the dead centre), and float sampling
along the branch agrees with each claim's expected verdict:
exact PROVED: distance < 1e-9 at the samples; exact REFUTED: max sampled distance > 1e-6;
tolerance PROVED: max sampled distance <= tolerance (the certified bound is at least as large);
tolerance REFUTED: max sampled distance > tolerance (a configuration exceeding it exists).
Files with a long certified branch (several seconds) run their branch test under the `slow` marker.
"""

from __future__ import annotations

import decimal
import math
import tomllib
from fractions import Fraction
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from kinecert.verify.solve.hints import newton_float
from kinecert.verify.linkages.model import (
    assemble,
    branch,
    chart_of,
    follow_chain,
    parse_linkage,
    point_values,
    single_chart_shift,
)

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted((ROOT / "examples" / "linkages").glob("*.toml"))
DEAD_CENTRE = "peaucellier-dead-centre"
SLOW_BRANCH = {"sylvester-kempe", "sylvester-kempe-perturbed", "hart-inversor",
               "hart-inversor-perturbed", "hoekens", DEAD_CENTRE}
SAMPLES = 401


@lru_cache(maxsize=None)
def _load(path: Path):
    with open(path, "rb") as f:
        doc = tomllib.load(f, parse_float=decimal.Decimal)
    name, linkage, claims = parse_linkage(doc, str(path))
    return doc, linkage, claims, assemble(linkage)


def _sampled_distances(linkage, asm, claim, theta_hi=None):
    """|distance| of the tracer to the claim's line at SAMPLES angles, by float Newton continuation."""
    lo, hi = float(claim.range[0]), float(theta_hi if theta_hi is not None else claim.range[1])
    a, b, c = (float(v) for v in claim.line)
    norm = math.hypot(a, b)
    x = np.array(asm.x)
    path = list(np.linspace(float(linkage.driver.range[0]), lo, 50)) + list(np.linspace(lo, hi, SAMPLES))
    out = []
    for k, th in enumerate(path):
        m = chart_of(Fraction(th), "rad")   # τ = tan(θ/2), or σ = tan((θ - π)/2) past θ = ±π/2 (the same unknowns)
        model, p = linkage.chart_model(m), math.tan((th - m * math.pi) / 2)
        x, ok = newton_float(model.system, x, [p])
        assert ok, f"float continuation failed at θ = {th}"
        if k >= 50:
            px, py = point_values(model, x, p)[claim.tracer]
            out.append(abs(a * px + b * py + c) / norm)
    return np.array(out)


def test_catalog_is_complete():
    stems = {p.stem for p in FILES}
    exact = {"peaucellier", "hart-inversor", "hart-a-frame", "sylvester-kempe", "bricard", "dijksman"}
    approx = {"watt", "chebyshev", "chebyshev-lambda", "roberts", "hoekens"}
    assert exact | {f"{s}-perturbed" for s in exact} | approx | {"peaucellier-circle", DEAD_CENTRE} <= stems
    assert (ROOT / "examples" / "linkages" / "README.md").is_file()


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_parses_and_assembles(path):
    doc, linkage, claims, asm = _load(path)
    assert doc["format"] == "kinecert.linkage/1" and linkage.dof() == 1 and claims
    assert all(c.kind == "straight-line" for c in claims) and all(c.line is not None for c in linkage.claims)
    # the near positions are the configuration itself (of the nominal linkage, for a perturbed one)
    assert asm.moved[1] < (1e-2 if path.stem.endswith("-perturbed") else 1e-4) * linkage.size()


def _branch_params():
    for p in FILES:
        marks = [pytest.mark.slow] if p.stem in SLOW_BRANCH else []
        yield pytest.param(p, id=p.stem, marks=marks)


@pytest.mark.parametrize("path", list(_branch_params()))
def test_branch_over_the_claim_ranges(path):
    _, linkage, _, asm = _load(path)
    drv = linkage.driver
    if single_chart_shift(drv.range[0], drv.range[1], drv.unit) is None:   # through θ = π: a chain of charts
        chain = follow_chain(linkage, asm, drv.range[0], drv.range[1], seconds=120.0)
        assert chain.complete, chain.reason
        return
    result = branch(linkage, asm, seconds=120.0)
    if path.stem == DEAD_CENTRE:
        # the dead centre OC = 3/2: θ = 2 arccos(3/4), τ = tan(arccos(3/4)) = sqrt(7)/3
        assert not result.complete and result.singularity is not None
        lo, hi = (float(v) for v in result.singularity)
        assert lo - 1e-6 <= math.sqrt(7) / 3 <= hi + 1e-3
        return
    assert result.complete, result.reason
    lo, hi = linkage.driver.tau_range()
    assert result.t0 <= lo and result.reached >= hi


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_float_sampling_agrees_with_expected_verdicts(path):
    _, linkage, claims, asm = _load(path)
    for claim, raw in zip(linkage.claims, claims):
        expect = raw.expect.name if hasattr(raw.expect, "name") else str(raw.expect)
        if path.stem == DEAD_CENTRE:
            d = _sampled_distances(linkage, asm, claim, theta_hi=1.44)   # up to the dead centre
            assert d.max() < 1e-9 and "UNDECIDED" in expect
        elif claim.tolerance is None:
            d = _sampled_distances(linkage, asm, claim)
            if "PROVED" in expect:
                assert d.max() < 1e-9
            else:
                assert "REFUTED" in expect and d.max() > 1e-6
        else:
            d = _sampled_distances(linkage, asm, claim)
            tol = float(claim.tolerance)
            if "PROVED" in expect:
                assert d.max() <= tol and d.max() >= 0.9 * tol   # tight: the tolerance is the max + ~1 %
            else:
                assert "REFUTED" in expect and d.max() > tol


def test_lambda_cognate_traces_the_same_points_as_chebyshev():
    base = ROOT / "examples" / "linkages"
    _, cheb, _, casm = _load(base / "chebyshev.toml")
    _, lam, _, lasm = _load(base / "chebyshev-lambda.toml")
    assert cheb.driver.range == lam.driver.range
    xc, xl = np.array(casm.x), np.array(lasm.x)
    lo, hi = (float(v) for v in cheb.driver.range)
    for th in np.linspace(lo, hi, 41):
        t = math.tan(th / 2)
        xc, ok1 = newton_float(casm.model.system, xc, [t])
        xl, ok2 = newton_float(lasm.model.system, xl, [t])
        assert ok1 and ok2
        pc = point_values(casm.model, xc, t)["P"]
        pl = point_values(lasm.model, xl, t)["P"]
        assert math.dist(pc, pl) < 1e-9
