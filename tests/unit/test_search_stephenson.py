"""search/stephenson.py: Stephenson-I synthesis after Luo & Dai eqs. (1)–(3). A planted generic design
through ten points of its coupler curve is certified (Krawczyk, 110 unknowns); a Dijksman straight-line
linkage (Luo & Dai's case (e), examples/linkages/dijksman.toml moved so that its line is the x-axis)
through ten points of its line is not isolated (the whole family passes) and stays UNDECIDED."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from kinecert.certificates.check import check_document
from kinecert.search import stephenson as st
from kinecert.search.problems import make_problem
from kinecert.search.spec import parse_spec
from kinecert.search.triage import CERTIFIED_DESIGN, UNDECIDED, triage

GENERIC = dict(a=1.0, b=3.0, c=2.5, e=0.7, f=2.2, g=2.6, h=0.5, yA=0.3, xD=3.0, yD=0.5)
ANGLES = np.linspace(0, 2 * math.pi, 10, endpoint=False) + 0.1


SPEC_DOC = {"format": "kinecert.synthesis/1", "linkage": "stephenson-i", "points": [[str(k), "1/2"] for k in range(10)],
            "bounds": {"region": [[-6, 8], [-6, 8]], "max_length": 20}}


def problem_through(points):
    pts = [[str(x), str(y)] for x, y in points]
    doc = {"format": "kinecert.synthesis/1", "linkage": "stephenson-i", "points": pts,
           "bounds": {"region": [[-6, 8], [-6, 8]], "max_length": 20}}
    return make_problem(parse_spec(doc, "s.toml"))


@pytest.fixture(scope="module")
def generic():
    x, qs = st.planted_vector(GENERIC, ANGLES)
    pts = [(Fraction(q.real).limit_denominator(10 ** 6), Fraction(q.imag).limit_denominator(10 ** 6)) for q in qs]
    return problem_through(pts), x


def test_the_planted_design_solves_eqs_1_to_3_at_every_point(generic):
    problem, x = generic
    assert (problem.nvars, problem.neqs, problem.shape) == (110, 110, "square")
    assert float(np.max(np.abs(problem.batched.residual(x[None, :])[0]))) < 1e-10
    for k, q in enumerate(problem.points):
        assert abs(st.configuration(x, k)["Q"] - q) < 1e-10
    # the sign symmetries of the representation give the same design key
    y = x.copy()
    y[[0, 3]] *= -1
    y[10::10], y[11::10] = -x[10::10], -x[11::10]        # θ1 + π at every point
    assert float(np.max(np.abs(problem.batched.residual(y[None, :])[0]))) < 1e-10
    assert np.allclose(st.design_key(y), st.design_key(x))


def test_verify_certifies_the_planted_generic_design(generic):
    problem, x = generic
    out = triage(problem, x)
    assert out["verdict"] == CERTIFIED_DESIGN, out["reason"]
    report = check_document(out["certificate"])
    assert report.valid, report.reasons
    assert out["certificate"]["problem"]["equations"] == st.stephenson_system(problem.spec.points).equation_texts()


def dijksman_on_the_x_axis():
    """examples/linkages/dijksman.toml (a, b, c, d = 2, 3, 4, 5; line y = 5/8) shifted down by 5/8."""
    a, b, c, d = 2.0, 3.0, 4.0, 5.0
    k = d * d - b * b
    params = dict(a=a, b=b, c=c, e=a * b * b / k, f=c * d * b / k, g=a * d * b / k, h=c * b * b / k,
                  yA=-5 / 8, xD=0.0, yD=d - 5 / 8)
    angles = np.linspace(-1, 0.65, 10)
    for branch in (1, -1):
        for dyad in (1, -1):
            x, qs = st.planted_vector(params, angles, branch, dyad)
            if all(abs(q.imag) < 1e-9 for q in qs):
                return x, qs
    raise AssertionError("no branch of the Dijksman linkage traces y = 0")


def test_a_dijksman_linkage_through_ten_points_of_its_line_is_not_isolated():
    x, qs = dijksman_on_the_x_axis()
    problem = problem_through([(Fraction(q.real).limit_denominator(10 ** 6), Fraction(0)) for q in qs])
    assert float(np.max(np.abs(problem.batched.residual(x[None, :])[0]))) < 1e-5
    out = triage(problem, x, max_prec=53)
    assert out["verdict"] == UNDECIDED and "Krawczyk" in out["reason"]


def test_the_searcher_finds_the_planted_stephenson_design_from_nearby_starts(generic):
    """On the block-arrow solver (~1 s; 52 s on the dense normal equations of its 110 unknowns)."""
    from kinecert.search.lm import LMOptions, deflated_search

    problem, x = generic
    rng = np.random.default_rng(0)
    X0 = np.tile(x, (6, 1))
    X0[:, :10] += rng.uniform(-0.05, 0.05, (6, 10))
    th = np.arctan2(x[11::2], x[10::2]) + rng.uniform(-0.05, 0.05, (6, 50))
    X0[:, 10::2], X0[:, 11::2] = np.cos(th), np.sin(th)
    found, _ = deflated_search(problem.lm_system, X0, LMOptions(batch=6), scale=problem.scale,
                               accept=problem.accept)
    assert len(found) == 1 and np.allclose(st.design_key(found[0].x), st.design_key(x), atol=1e-5)
    assert triage(problem, found[0].x)["verdict"] == CERTIFIED_DESIGN


def test_a_certified_stephenson_design_becomes_a_linkage_file_that_kinecert_reads(generic, tmp_path):
    from kinecert.formats import load_design
    from kinecert.search.linkagefile import write_linkage_file

    problem, x = generic
    design = load_design(write_linkage_file(problem, x, tmp_path / "s1.toml", name='Stephenson "I"'))
    assert design.format == "kinecert.linkage/1" and design.name == 'Stephenson "I"'
    assert design.claims[0].kind == "straight-line"


def test_an_added_point_s_angles_put_the_design_s_coupler_point_on_it(generic):
    """The point continuation's extension: a design through points 0, 3, 6, 9 given the other six points'
    angles by ``coupler_angles`` (crank grid, four assemblies) lies close to the planted solution (grid
    resolution), and a few LM iterations on all ten points bring it back to the planted design."""
    from kinecert.search.lm import ROOT, LMOptions, lm_batch

    problem, x = generic
    idx = [0, 3, 6, 9]
    Y = problem.restrict(x[None, :], idx)
    assert Y.shape == (1, 50) and np.array_equal(problem.restrict(problem.extend(Y, idx), idx), Y)
    X = problem.extend(Y, idx)
    assert np.array_equal(X[0, :10], x[:10])
    for k in set(range(10)) - set(idx):
        q = st.configuration(X[0], k)["Q"]
        assert abs(q - problem.points[k]) < 0.2                                   # 96 crank angles a turn
    out = lm_batch(problem.lm_system, X, LMOptions(iterations=30))
    assert out.status[0] == ROOT and np.allclose(st.design_key(out.x[0]), st.design_key(x), atol=1e-6)


def test_the_first_stage_is_the_problem_on_evenly_spread_points():
    spec = dict(SPEC_DOC, first_points=4)
    problem = make_problem(parse_spec(spec, "s.toml"))
    sub, idx = problem.first_stage()
    assert idx == [0, 3, 6, 9] and sub.npoints == 4 and sub.spec.first_points == 0
    assert sub.points == [problem.points[i] for i in idx] and sub.first_stage() is None
    assert make_problem(parse_spec(SPEC_DOC, "s.toml")).first_stage() is None


@pytest.mark.parametrize("change, value", [
    ({"first_points": 10}, "10"), ({"first_points": 1}, "1"), ({"first_points": -1}, "-1"),
    ({"first_points": "some"}, "some"), ({"first_points": 3, "linkage": "four-bar"}, "four-bar"),
])
def test_a_bad_first_points_names_the_field_and_the_value(change, value):
    from kinecert.verify.errors import InputError

    with pytest.raises(InputError) as err:
        parse_spec(dict(SPEC_DOC, **change), "s.toml")
    assert err.value.field == "first_points" and value in str(err.value)


def test_a_chunk_with_the_point_continuation_depends_only_on_its_starts(generic):
    """run_chunk with first_points: the same record twice (so with any number of workers: a chunk is one
    task), the first stage's counts in it, and the starts of every solution index the chunk's draw."""
    import dataclasses

    from kinecert.search.campaign import run_chunk

    problem, _ = generic
    spec = dataclasses.replace(problem.spec, first_points=5, iterations=40, chunk=6).to_dict()
    one, two = run_chunk(spec, 12, 1), run_chunk(spec, 12, 1)
    assert one == two and one["starts"] == 6
    counts = one["counts"]
    assert counts["first_stage_roots"] + counts["first_stage_dropped"] == 6
    assert sum(counts[k] for k in ("root", "stationary", "diverged", "maxiter")) == counts["first_stage_roots"]
    assert all(6 <= s < 12 for sol in one["solutions"] for s in sol["starts"])
