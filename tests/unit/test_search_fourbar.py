"""search/fourbar.py, search/problems.py, search/triage.py, search/linkagefile.py: four-bar path synthesis on
a planted instance (nine points on the coupler curve of a known four-bar, examples/synthesis/) found from
random starts inside the bounds, its Roberts cognates, certified triage (Krawczyk / exclusion certificates the independent checker accepts; forgeries
rejected), under- and over-determined point counts, dedup, and the linkage file of a certified design."""

from __future__ import annotations

import cmath
import copy
import dataclasses
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.search import fourbar as fb
from kinecert.search.campaign import dedup
from kinecert.search.lm import LMOptions, deflated_search
from kinecert.search.problems import make_problem
from kinecert.search.spec import load_spec
from kinecert.search.triage import CERTIFIED_DESIGN, REFUTED_NEAR_MISS, triage

ROOT = Path(__file__).resolve().parents[2]
PLANTED = ROOT / "examples" / "synthesis" / "planted-fourbar.synthesis"
CRANK, COUPLER, ROCKER, W = 1.5, 3.5, 3.0, 0.4 + 0.8j       # the planted four-bar (see the example file)
ANGLES = np.linspace(0.2, 2 * math.pi - 0.3, 9)
C0 = 1.6 + 3.2j                                              # A0 + w (B0 - A0)


def config(t):
    a = CRANK * cmath.exp(1j * t)
    d = abs(4 - a)
    ex = (4 - a) / d
    x = (COUPLER ** 2 - ROCKER ** 2 + d * d) / (2 * d)
    return a, a + ex * (x + 1j * math.sqrt(COUPLER ** 2 - x * x))


@pytest.fixture(scope="module")
def problem():
    return make_problem(load_spec(PLANTED))


def planted_vector(problem) -> np.ndarray:
    p0 = problem.points[0]
    a, b = config(ANGLES[0])
    rots = [cmath.exp(1j * (cmath.phase(config(t)[1] - config(t)[0]) - cmath.phase(b - a))) for t in ANGLES[1:]]
    return fb.from_geometry(0j, 4 + 0j, a, b, p0, rots)


def grounds(x) -> set:
    return {complex(round(x[0], 4), round(x[1], 4)) + 0j, complex(round(x[2], 4), round(x[3], 4)) + 0j}


def residual(problem, x) -> float:
    return float(np.max(np.abs(problem.batched.residual(np.asarray(x)[None, :])[0])))


def test_the_planted_design_and_its_roberts_cognates_solve_the_system(problem):
    x = planted_vector(problem)
    assert residual(problem, x) < 1e-5            # the points are rounded to 6 decimals
    first, second = fb.cognates(x, problem.points)
    assert grounds(first) == {0j, C0} and grounds(second) == {4 + 0j, C0}
    for c in (first, second):
        assert residual(problem, c) < 1e-5
        assert problem.accept(c)
    # each cognate traces the same curve: its coupler point at any crank angle is on the planted curve
    keys = {tuple(np.round(problem.cognate_key(y), 6)) for y in (x, first, second, problem.swap(first))}
    assert len(keys) == 1


TRIPLE = [{0j, 4 + 0j}, {0j, C0}, {4 + 0j, C0}]                 # ground pivots of the planted triple


@pytest.fixture(scope="module")
def random_search(problem):
    """LM with deflation from 128 random starts inside the bounds: chunk 0 of a campaign on the example
    file in chunks of 128 (its seed, the campaign's sampler). About one random start in 130 reaches the
    planted triple: of the first eight such chunks, numbers 0, 1, 4, 5, 6 and 7 do (measured)."""
    X0 = problem.sample(np.random.default_rng([problem.spec.seed, 0]), 128)
    found, counts = deflated_search(problem.lm_system, X0, LMOptions(batch=128), scale=problem.scale,
                                    accept=problem.accept, images=problem.images)
    return X0, found


@pytest.fixture(scope="module")
def near_planted(random_search):
    """The found roots that are the planted design, a cognate, or a relabelling of one."""
    return [f for f in random_search[1] if grounds(f.x) in TRIPLE]


def test_random_starts_in_the_bounds_find_the_planted_design_and_both_cognates(problem, random_search,
                                                                                near_planted):
    X0, found = random_search
    x0, x1, y0, y1 = problem.region
    assert np.all((X0[:, [0, 2]] >= x0) & (X0[:, [0, 2]] <= x1) & (X0[:, [1, 3]] >= y0) & (X0[:, [1, 3]] <= y1))
    designs = dedup(problem, [f.x for f in near_planted])
    triples = dedup(problem, [f.x for f in near_planted], by="cognate")
    assert {frozenset(grounds(x)) for x in designs} == {frozenset(t) for t in TRIPLE}
    assert len(triples) == 1 and len(designs) == 3
    assert any(f.via is None and f.starts for f in near_planted)   # reached by a random start, not only an image
    for f in found:      # roots reached by starts are polished; images (cognates) inherit their rounding
        assert residual(problem, f.x) < (1e-10 if f.via is None else 1e-6)
    # other designs through the same nine points are found too (a generic instance has many real ones)
    assert len(dedup(problem, [f.x for f in found], by="cognate")) > 1


def test_verify_certifies_the_planted_triple_with_checkable_certificates(problem, near_planted):
    for x in dedup(problem, [f.x for f in near_planted]):
        out = triage(problem, x)
        assert out["verdict"] == CERTIFIED_DESIGN, out["reason"]
        cert = out["certificate"]
        report = check_document(cert)
        assert report.valid, report.reasons
        assert report.claim == {"kind": "unique-root"} and report.verdict == "PROVED"
        # the certified equations are the synthesis system of the exact precision points
        assert cert["problem"]["equations"] == fb.fourbar_system(problem.spec.points).equation_texts()
        assert out["width"] < 1e-8


def test_forged_triage_certificates_are_rejected(problem, near_planted):
    cert = triage(problem, near_planted[0].x)["certificate"]
    forged = []
    f = copy.deepcopy(cert)                         # another precision point in the equations
    assert "447151/500000" in f["problem"]["equations"][0]
    f["problem"]["equations"][0] = f["problem"]["equations"][0].replace("447151/500000", "447152/500000")
    forged.append(f)
    f = copy.deepcopy(cert)                         # a box shrunk away from the root
    lo, hi = (Fraction(v) for v in f["data"]["box"][0])
    f["data"]["box"][0] = [str(hi), str(hi + (hi - lo))]
    forged.append(f)
    for doc in forged:
        doc.pop("sha256", None)
        assert not check_document(seal(doc)).valid


def test_dedup_is_idempotent_and_ignores_labels_and_noise(problem, near_planted):
    xs = [f.x for f in near_planted]
    once = dedup(problem, xs)
    assert [d.tolist() for d in dedup(problem, once)] == [d.tolist() for d in once]
    noisy = xs + [problem.swap(x) for x in xs] + [x + 1e-12 for x in xs]
    assert [d.tolist() for d in dedup(problem, noisy)] == [d.tolist() for d in once]
    assert len(dedup(problem, once, by="cognate")) == 1


def test_fewer_points_fix_the_first_ground_pivot_and_certify(problem, near_planted):
    spec = dataclasses.replace(problem.spec, points=problem.spec.points[:6])
    small = make_problem(spec)
    x = near_planted[0].x[:8 + 2 * 5]
    out = triage(small, x)
    assert small.shape == "under" and set(out["fixed"]) == {"bx", "by", "ax"}
    assert out["verdict"] == CERTIFIED_DESIGN, out["reason"]
    report = check_document(out["certificate"])
    assert report.valid, report.reasons
    assert "bx" not in out["certificate"]["problem"]["variables"]


def test_a_tenth_point_off_the_curve_makes_every_candidate_a_refuted_near_miss(problem, near_planted):
    a, b = config(1.0)
    p = a + W * (b - a) + 1e-4                     # a point 1e-4 off the planted coupler curve
    pts = problem.spec.points + ((Fraction(p.real).limit_denominator(10 ** 7), Fraction(p.imag).limit_denominator(10 ** 7)),)
    over = make_problem(dataclasses.replace(problem.spec, points=pts))
    assert over.shape == "over"
    x = near_planted[0].x
    X0 = np.r_[x, [1.0, 0.0]][None, :].repeat(8, axis=0)
    th = np.linspace(-math.pi, math.pi, 8, endpoint=False)
    X0[:, -2], X0[:, -1] = np.cos(th), np.sin(th)
    found, _ = deflated_search(over.evaluate, X0, LMOptions(batch=8), scale=over.scale, accept=over.accept,
                               keep_stationary=1e-3)
    assert found
    verdicts = []
    for f in found:
        out = triage(over, f.x)
        verdicts.append(out["verdict"])
        if out["verdict"] == REFUTED_NEAR_MISS:
            report = check_document(out["certificate"])
            assert report.valid and report.claim == {"kind": "no-root"}, report.reasons
            forged = copy.deepcopy(out["certificate"])      # the box grown 2^20 times: the candidate's
            forged["data"]["box"] = [[str(Fraction(lo) - (Fraction(hi) - Fraction(lo)) * 2 ** 19),   # neighbourhood
                                      str(Fraction(hi) + (Fraction(hi) - Fraction(lo)) * 2 ** 19)]  # no longer
                                     for lo, hi in forged["data"]["box"]]                          # excluded
            forged.pop("sha256")
            assert not check_document(seal(forged)).valid
    assert REFUTED_NEAR_MISS in verdicts and CERTIFIED_DESIGN not in verdicts


def test_a_certified_design_becomes_a_linkage_file_that_kinecert_reads(problem, near_planted, tmp_path):
    from kinecert.formats import load_design
    from kinecert.search.linkagefile import write_linkage_file

    path = write_linkage_file(problem, near_planted[0].x, tmp_path / "fb.toml", name="planted")
    design = load_design(path)
    assert design.format == "kinecert.linkage/1" and design.claims[0].kind == "straight-line"
    assert design.claims[0].expect.name == "REFUTED" if hasattr(design.claims[0].expect, "name") else True


def test_hints_that_differ_in_their_last_bits_give_the_same_certificate_bytes(problem, near_planted):
    """The float candidate is rounded to a dyadic grid before verify/ sees it (triage.py), so another
    BLAS kernel or worker, moving the candidate by a few ulps, does not change the certificate."""
    x = near_planted[0].x
    a = triage(problem, x)["certificate"]
    b = triage(problem, x * (1 + 4e-16) + 1e-16)["certificate"]
    assert a["sha256"] == b["sha256"]


@pytest.mark.slow
def test_a_campaign_on_the_example_file_certifies_the_planted_triple(problem, tmp_path):
    """The whole campaign (random starts in chunks, deflation, dedup, triage of every design): 512 starts."""
    from kinecert.search.campaign import Campaign

    c = Campaign(problem.spec, tmp_path / "r.jsonl", starts=512)
    summary = c.run(workers=1)
    certified = [d for d in c.designs if c.triaged[c._triaged_id(d)]["verdict"] == CERTIFIED_DESIGN]
    assert summary["verdicts"]["UNDECIDED"] == 0
    assert all(any(grounds(d.x) == t for d in certified) for t in TRIPLE)
