"""Certified maximum distance of a tracer to a line along a branch (verify/linkages/deviation.py) and its
certificate kind "branch-max" (certificates/check/branch_max.py)."""

from __future__ import annotations

import copy
import decimal
import math
import tomllib

import mpmath
import numpy as np
import pytest
from flint import fmpq
from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify.linkages.deviation import (
    branch_max_certificate,
    deviation_witness,
    max_deviation,
    noncollinear_witnesses,
)
from kinecert.verify.linkages.model import (
    TAU,
    assemble,
    branch,
    parse_linkage,
    tracer_position,
)
from kinecert.verify.solve.proofs import provenance

from tests.unit.test_certificates_schema import SCHEMA, errors


def _circles(p, r, q, s, near):
    """The intersection of the circles (p, r) and (q, s) nearer to ``near`` (floats, a test helper)."""
    d = math.dist(p, q)
    a = (r * r - s * s + d * d) / (2 * d)
    h = math.sqrt(r * r - a * a)
    ux, uy = (q[0] - p[0]) / d, (q[1] - p[1]) / d
    cands = [(p[0] + a * ux - h * uy, p[1] + a * uy + h * ux), (p[0] + a * ux + h * uy, p[1] + a * uy - h * ux)]
    return min(cands, key=lambda c: math.dist(c, near))


def _toml(name, ground, bars, crank, rng, near, tracer_line):
    joints = "\n".join(f"{j} = {{ fixed = [{x}, {y}] }}" for j, (x, y) in ground.items())
    joints += "\n" + "\n".join(f"{j} = {{ near = [{x:.6f}, {y:.6f}] }}" for j, (x, y) in near.items())
    bar_text = "\n".join(f'"{k}" = {v}' for k, v in bars.items())
    return f"""
format = "kinecert.linkage/1"
name = "{name}"
[joints]
{joints}
[bars]
{bar_text}
[attached]
P = {{ on = "{tracer_line[0]}", u = "1/2", v = 0 }}
[driver]
crank = "{crank}"
range = ["{rng[0]}", "{rng[1]}"]
[[claims]]
kind = "straight-line"
tracer = "P"
line = {tracer_line[1]}
tolerance = "1/100"
"""


# Chebyshev's lambda proportions: ground 4, crank 2, coupler 5, rocker 5, tracer at the coupler's midpoint
def chebyshev_text():
    th = 1.2
    B = (2 * math.cos(th), 2 * math.sin(th))
    C = _circles(B, 5, (4, 0), 5, (3, 4.5))
    return _toml("Chebyshev", {"O": (0, 0), "D": (4, 0)}, {"O-B": 2, "B-C": 5, "D-C": 5}, "O-B",
                 ("6/5", "3/2"), {"B": B, "C": C}, ("B-C", '[0, 1, "-7/2"]'))


# Watt: rockers of 2 about (0, 0) and (4, 1), coupler 1, tracer at its midpoint (near the line x = 2)
def watt_text():
    th = -0.3
    A = (2 * math.cos(th), 2 * math.sin(th))
    B = _circles(A, 1, (4, 1), 2, (2, 1))
    return _toml("Watt", {"O1": (0, 0), "O2": (4, 1)}, {"O1-A": 2, "A-B": 1, "O2-B": 2}, "O1-A",
                 ("-3/10", "3/10"), {"A": A, "B": B}, ("A-B", "[1, 0, -2]"))


from linkage_texts import PEAUCELLIER  # noqa: E402  (tests/ is on sys.path)


def _setup(text):
    _, linkage, _ = parse_linkage(tomllib.loads(text, parse_float=decimal.Decimal), "test.toml")
    result = branch(linkage, assemble(linkage))
    assert result.complete
    return linkage, result, tracer_position(linkage, "P")


@pytest.fixture(scope="module")
def chebyshev():
    return _setup(chebyshev_text())


@pytest.fixture(scope="module")
def watt():
    return _setup(watt_text())


@pytest.fixture(scope="module")
def peaucellier():
    return _setup(PEAUCELLIER)


# high-precision references (closed-form dyads in mpmath, 50 digits) ------------------------------
def _crank(tau, r, pivot=(0, 0)):
    w = 1 + tau * tau
    return pivot[0] + r * (1 - tau * tau) / w, pivot[1] + r * 2 * tau / w


def _meet(p, r, q, s, sign):
    d = mpmath.sqrt((q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2)
    a = (r * r - s * s + d * d) / (2 * d)
    h = mpmath.sqrt(r * r - a * a)
    ux, uy = (q[0] - p[0]) / d, (q[1] - p[1]) / d
    return p[0] + a * ux - sign * h * uy, p[1] + a * uy + sign * h * ux


def cheb_distance(tau):
    B = _crank(tau, 2)
    C = _meet(B, 5, (4, 0), 5, 1)   # the assembly mode of the near position (C above the ground)
    return abs((B[1] + C[1]) / 2 - mpmath.mpf(7) / 2)


def watt_distance(tau):
    A = _crank(tau, 2)
    B = _meet(A, 1, (4, 1), 2, 1)
    return abs((A[0] + B[0]) / 2 - 2)


def reference_max(f, t0, t1, n=200):
    """max of f over [t0, t1]: a grid, then golden-section polishing at 50 digits."""
    with mpmath.workdps(50):
        a, b = _mp(t0), _mp(t1)
        grid = [a + (b - a) * i / n for i in range(n + 1)]
        i = max(range(n + 1), key=lambda j: f(grid[j]))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, n)]
        g = (mpmath.sqrt(5) - 1) / 2
        for _ in range(200):
            c, d = hi - g * (hi - lo), lo + g * (hi - lo)
            if f(c) >= f(d):
                hi = d
            else:
                lo = c
        return max(f(grid[i]), f((lo + hi) / 2), f(a), f(b))


def _mp(q):
    return mpmath.mpf(int(q.p)) / int(q.q)


def _certificate(result, verdict="PROVED", claim=None):
    return seal(branch_max_certificate(result, claim or None, verdict,
                                       provenance()))


def _invalid(doc, mutate):
    bad = copy.deepcopy(doc)
    mutate(bad["data"])
    del bad["sha256"]
    report = check_document(seal(bad))
    assert not report.valid
    return report.reasons


# the bounds --------------------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["chebyshev", "watt"])
def test_bound_contains_the_reference_maximum_and_is_tight(which, request):
    linkage, br, P = request.getfixturevalue(which)
    line = (0, 1, fmpq(-7, 2)) if which == "chebyshev" else (1, 0, -2)
    result = max_deviation(linkage.model.system, TAU, br, P, line)
    assert result.converged and result.hi is not None
    f = cheb_distance if which == "chebyshev" else watt_distance
    with mpmath.workdps(50):
        true_max = reference_max(f, br.t0, br.reached)
        assert _mp(result.lo) <= true_max <= _mp(result.hi)
        assert f(_mp(result.witnesses[0].t)) >= _mp(result.lo)   # the witness is a real configuration
    assert result.hi - result.lo <= fmpq(1, 10 ** 9) * result.hi
    assert result.leaves[0].t_lo == br.t0 and result.leaves[-1].t_hi == br.reached
    doc = _certificate(result, claim={"kind": "max-distance", "tolerance": "1/5"})
    assert errors(doc["data"], SCHEMA["$defs"]["branch-max"]) == []
    report = check_document(doc)
    assert report.valid, report.reasons[:3]


def test_chebyshev_certificate_mutations_fail(chebyshev):
    linkage, br, P = chebyshev
    result = max_deviation(linkage.model.system, TAU, br, P, (0, 1, fmpq(-7, 2)))
    doc = _certificate(result)
    assert check_document(doc).valid
    with mpmath.workdps(50):
        true_max = reference_max(cheb_distance, br.t0, br.reached)
    below = fmpq(int(true_max * 10 ** 12) - 1000, 10 ** 12)            # under the true maximum
    assert any("not shown <=" in r for r in _invalid(doc, lambda d: d.__setitem__("bound", ["0", str(below)])))
    above = fmpq(int(true_max * 10 ** 12) + 1000, 10 ** 12)
    assert any("no witness" in r for r in _invalid(doc, lambda d: d.__setitem__("bound", [str(above), str(2 * above)])))

    def move_witness(d):
        w = d["witnesses"][0]
        w["piece"] = (w["piece"] + 1) % len(d["branch"]["pieces"])
    assert any("not inside" in r for r in _invalid(doc, move_witness))
    assert _invalid(doc, lambda d: d["line"].__setitem__(2, "-3"))     # the line y = 3 is farther
    assert _invalid(doc, lambda d: d["pieces"].pop(len(d["pieces"]) // 2))   # a gap in the cover
    assert _invalid(doc, lambda d: d["pieces"][0]["box"][0].__setitem__(1, d["pieces"][0]["box"][0][0]))
    claim = {"kind": "max-distance", "tolerance": "1/1000"}   # max is about 0.09: PROVED does not follow
    bad = _certificate(result, "PROVED", claim=None)
    bad["claim"] = claim
    del bad["sha256"]
    assert any("PROVED does not follow" in r for r in check_document(seal(bad)).reasons)


def test_stop_above_stops_at_a_refutation(watt):
    linkage, br, P = watt
    result = max_deviation(linkage.model.system, TAU, br, P, (1, 0, -2), stop_above=fmpq(1, 10 ** 6))
    assert result.lo > fmpq(1, 10 ** 6)
    doc = _certificate(result, "REFUTED", {"kind": "max-distance", "tolerance": "1/1000000"})
    assert check_document(doc).valid
    loose = max_deviation(linkage.model.system, TAU, br, P, (1, 0, -2), stop_above=fmpq(1, 10))
    assert loose.hi is not None and loose.hi <= fmpq(1, 10)


# the exact linkage --------------------------------------------------------------------------------
def test_peaucellier_exact_line_has_lower_bound_zero(peaucellier):
    """On its exact line the lower bound is 0 and the upper bound is valid (not tight: see the module
    docstring — the O(h²) mean-value floor; the exact proof is kind tower-norm's)."""
    linkage, br, P = peaucellier
    result = max_deviation(linkage.model.system, TAU, br, P, (1, 0, fmpq(-27, 8)), seconds=0.5)
    assert result.lo == 0 and result.hi is not None and result.hi >= 0
    assert check_document(_certificate(result)).valid


def test_peaucellier_shifted_line_is_refuted(peaucellier):
    linkage, br, P = peaucellier
    line = (1, 0, fmpq(-27, 8) - fmpq(1, 10 ** 6))   # x = 27/8 + 1e-6: distance exactly 1e-6 everywhere
    result = deviation_witness(linkage.model.system, TAU, br, P, line)
    assert fmpq(999, 10 ** 9) < result.lo <= fmpq(1, 10 ** 6)
    assert result.hi is None
    doc = _certificate(result, "REFUTED", {"kind": "max-distance", "tolerance": "0"})
    assert check_document(doc).valid
    early = max_deviation(linkage.model.system, TAU, br, P, line, stop_above=0)
    assert early.lo > 0 and early.hi is None


# no line: three non-collinear points ---------------------------------------------------------------
def test_chebyshev_is_on_no_line(chebyshev):
    linkage, br, P = chebyshev
    result = noncollinear_witnesses(linkage.model.system, TAU, br, P)
    assert result is not None and len(result.witnesses) == 3
    doc = _certificate(result, "PROVED", None)   # established: on no line (a design claim 'straight' is REFUTED)
    assert errors(doc["data"], SCHEMA["$defs"]["branch-max"]) == []
    assert check_document(doc).valid

    def collapse(d):
        d["witnesses"][1] = copy.deepcopy(d["witnesses"][0])
        d["witnesses"][2] = copy.deepcopy(d["witnesses"][0])
    assert any("determinant" in r for r in _invalid(doc, collapse))


def test_peaucellier_has_no_noncollinear_triple(peaucellier):
    linkage, br, P = peaucellier
    assert noncollinear_witnesses(linkage.model.system, TAU, br, P) is None


# the march (leaves predicted from the last one) -----------------------------------------------------
def test_march_leaves_are_predicted_and_certified_from_the_tangent(chebyshev):
    """Leaves are marched left to right with widths predicted from the last leaf's mean-value data: most
    tries are accepted at once (a bisection tree tries about twice its leaves), the boxes are predicted
    from the tangent and certified by one Krawczyk test (hardly any is contracted from its parent), and
    the cover is contiguous, every leaf inside its branch piece."""
    linkage, br, P = chebyshev
    result = max_deviation(linkage.model.system, TAU, br, P, (0, 1, fmpq(-7, 2)))
    assert result.converged
    leaves = result.leaves
    refined = len(leaves) - sum(1 for leaf in leaves if any(leaf.t_lo == p.t_lo and leaf.t_hi == p.t_hi
                                                             for p in br.pieces))
    assert result.counts["tries"] <= 1.3 * refined + 5
    assert result.counts.get("contracted", 0) <= result.counts["tries"] // 10
    for a, b in zip(leaves, leaves[1:]):
        assert a.t_hi == b.t_lo
    for leaf in leaves:
        piece = br.pieces[leaf.piece]
        assert piece.t_lo <= leaf.t_lo < leaf.t_hi <= piece.t_hi and piece.box.contains(leaf.box)
        if leaf.centre is not None:
            assert leaf.box.contains(leaf.centre.box) and leaf.t_lo <= leaf.centre.t <= leaf.t_hi


def test_predicted_width_keeps_the_mean_value_bound_below_the_target():
    from kinecert.verify.linkages.deviation import _predict, _Trend

    x = np.zeros(2)
    # κ h²/2 + s h = room: with s = 0 the width is sqrt(2 room / κ) (times 4/5)
    trend = _Trend(q=1.0, slope=0.0, kappa=20.0, x=x, dx=x, h=1e-5)
    h = _predict(trend, 1.0 + 1e-8, 1.0)
    assert 20.0 * h * h / 2 <= 1e-8 and h >= 0.7 * (2e-8 / 20.0) ** 0.5
    rising = _Trend(q=1.0, slope=1e-3, kappa=20.0, x=x, dx=x, h=1e-5)
    assert _predict(_Trend(q=1.0, slope=0.0, kappa=20.0, x=x, dx=x, h=1.0), 1.0 + 1e-8, 1.0) == 1 / 8  # >= h/8
    assert _predict(rising, 1.0 + 1e-8, 1.0) < h            # towards a peak: narrower
    assert _predict(trend, 1.0 + 1e-8, 1e-9) == 1e-9          # never beyond the room left
    assert _predict(trend, 0.5, 1.0) == trend.h / 2           # above the target: halve
    wide = _Trend(q=0.0, slope=-1.0, kappa=0.0, x=x, dx=x, h=1e-3)
    assert 2e-3 <= _predict(wide, 1.0, 1.0) <= 3e-3          # growth is capped at 3x


# the Taylor form of order 2 ----------------------------------------------------------------------
def test_taylor_leaves_are_certified_and_their_forgeries_rejected(chebyshev, monkeypatch):
    """Leaves bounded by the Taylor form of order 2 (centre.order 2) pass the checker; marking them order 1
    (the mean-value form, looser), an unknown order, a centre box that no longer holds x(c), or an upper
    bound below the leaves' own, resealed, are rejected. (Here the maximum is at the range's start, where
    the leaf is expanded about that end and both forms are tight — _edge_centre; the forgeries are made on
    leaves expanded about their midpoints.)"""
    from kinecert.verify.linkages import deviation

    linkage, br, P = chebyshev
    edge = max_deviation(linkage.model.system, TAU, br, P, (0, 1, fmpq(-7, 2)))
    assert edge.leaves[0].centre.t == br.t0 and edge.leaves[0].upper == max(leaf.upper for leaf in edge.leaves)
    assert check_document(_certificate(edge)).valid
    monkeypatch.setattr(deviation, "_edge_centre", lambda *args: None)
    # (another rtol: not the refinement cached for the same data)
    result = max_deviation(linkage.model.system, TAU, br, P, (0, 1, fmpq(-7, 2)), rtol=fmpq(1, 10 ** 9 + 1))
    assert result.converged and any(leaf.order == 2 for leaf in result.leaves)
    doc = _certificate(result)
    assert check_document(doc).valid
    taylor = [j for j, leaf in enumerate(doc["data"]["pieces"]) if leaf["centre"] and leaf["centre"].get("order") == 2]
    assert taylor

    def as_mean_value(d):
        for j in taylor:
            del d["pieces"][j]["centre"]["order"]
    assert any("not shown <=" in r for r in _invalid(doc, as_mean_value))
    assert _invalid(doc, lambda d: d["pieces"][taylor[0]]["centre"].__setitem__("order", 3))
    top = max(taylor, key=lambda j: result.leaves[j].upper)   # the leaf that attains the bound

    def shrink_centre(d):   # the centre box moved off x(c): its Krawczyk test fails
        box = d["pieces"][top]["centre"]["box"]
        lo, hi = (fmpq(*map(int, v.split("/"))) if "/" in v else fmpq(int(v)) for v in box[0])
        box[0] = [str(hi), str(2 * hi - lo)]
    assert _invalid(doc, shrink_centre)
    below = result.hi * (1 - fmpq(1, 10 ** 6))                 # under the certified lower end lo
    assert any("not shown <=" in r for r in _invalid(doc, lambda d: d.__setitem__("bound", ["0", str(below)])))


def test_the_taylor_range_is_the_exact_range_of_the_quadratic_family():
    """_taylor_range (checker) and _taylor_upper (producer) bound a + b τ + c τ²/2 over the given intervals
    and τ range, and the bound is attained (it is exact, not an interval evaluation)."""
    from fractions import Fraction

    from kinecert.certificates.check.branch_max import _taylor_range
    from kinecert.verify.linkages.deviation import _taylor_upper

    rng = np.random.default_rng(7)
    for _ in range(60):
        a0, b0, c0 = (Fraction(int(v), 64) for v in rng.integers(-64, 64, 3))
        a1, b1, c1 = (x + Fraction(int(v), 64) for x, v in zip((a0, b0, c0), rng.integers(0, 16, 3)))
        left, right = Fraction(-int(rng.integers(0, 64)), 32), Fraction(int(rng.integers(0, 64)), 32)
        lo, hi = _taylor_range((a0, a1), (b0, b1), (c0, c1), left, right)
        taus = [left + (right - left) * Fraction(k, 16) for k in range(17)] + [Fraction(0)]
        if c1 < 0:
            taus += [v for v in (-b0 / c1, -b1 / c1) if left <= v <= right]
        if c0 > 0:
            taus += [v for v in (-b0 / c0, -b1 / c0) if left <= v <= right]
        values = [a + b * tau + c * tau * tau / 2 for tau in taus for a in (a0, a1) for b in (b0, b1) for c in (c0, c1)]
        assert lo <= min(values) and max(values) <= hi
        assert min(values) == lo and max(values) == hi           # attained at an end, 0 or a vertex
        q = lambda v: fmpq(v.numerator, v.denominator)  # noqa: E731
        up = _taylor_upper((q(a0), q(a1)), (q(b0), q(b1)), (q(c0), q(c1)), q(left), q(right))
        assert up == q(max(abs(lo), abs(hi)))
