"""verify/linkages/families.py: Dijksman's six-bars (Luo & Dai, case (e)) as kinecert.linkage/1 documents.

The tracer is checked against the document's exact line independently of kinecert's model: each
sampled configuration is rebuilt dyad by dyad from the document's numbers in mpmath at 50 digits (the
float branch only chooses each dyad's side), and |distance| < 1e-30 is required.
"""

from __future__ import annotations

import math
from fractions import Fraction as Fr

import mpmath
import numpy as np
import pytest
from hypothesis import example, given, settings

from kinecert.verify.linkages.families import dijksman_design, dijksman_instances, dijksman_parameters
from kinecert.verify.solve.hints import newton_float
from kinecert.verify.linkages.model import assemble, parse_linkage, point_values

DIGITS = 50


def _mq(text: str) -> mpmath.mpf:
    q = Fr(text)
    return mpmath.mpf(q.numerator) / q.denominator


def _dyad(P, r1, Q, r2, hint):
    """The intersection of the circles (P, r1), (Q, r2) nearest to the float ``hint`` (mpmath)."""
    dx, dy = Q[0] - P[0], Q[1] - P[1]
    d2 = dx * dx + dy * dy
    along = (r1 * r1 - r2 * r2 + d2) / (2 * d2)
    h = mpmath.sqrt(r1 * r1 / d2 - along * along)
    cands = [(P[0] + along * dx - s * h * dy, P[1] + along * dy + s * h * dx) for s in (1, -1)]
    return min(cands, key=lambda X: (float(X[0]) - hint[0]) ** 2 + (float(X[1]) - hint[1]) ** 2)


def _float_branch(linkage, asm, thetas):
    """Float configurations at ``thetas`` (increasing from the first driver value) by Newton continuation."""
    x = np.array(asm.x)
    t_prev = float(linkage.driver.range[0])
    out = []
    for th in thetas:
        steps = max(1, math.ceil(abs(th - t_prev) / 0.005))
        for i in range(1, steps + 1):
            t = t_prev + (th - t_prev) * i / steps
            x, ok = newton_float(asm.model.system, x, [math.tan(t / 2)])
            assert ok, f"continuation failed at θ = {t}"
        t_prev = th
        out.append(point_values(asm.model, x, math.tan(th / 2)))
    return out


def _signed_distances(doc, thetas):
    """Signed distance of Q to the claim's line at each θ, rebuilt in mpmath from the document alone."""
    _, linkage, _ = parse_linkage(doc, "generated")
    asm = assemble(linkage)
    hints = _float_branch(linkage, asm, thetas)
    out = []
    with mpmath.workdps(DIGITS):
        bars = {k: _mq(v) for k, v in doc["bars"].items()}
        ue, uf = _mq(doc["attached"]["E"]["u"]), _mq(doc["attached"]["F"]["u"])
        D = tuple(_mq(v) for v in doc["joints"]["D"]["fixed"])
        la, lb, lc = (_mq(v) for v in doc["claims"][0]["line"])
        for th, hint in zip(thetas, hints):
            t = mpmath.mpf(th)
            B = (bars["A-B"] * mpmath.cos(t), bars["A-B"] * mpmath.sin(t))
            C = _dyad(B, bars["B-C"], D, bars["D-C"], hint["C"])
            E = (ue * B[0], ue * B[1])
            F = (D[0] + uf * (C[0] - D[0]), D[1] + uf * (C[1] - D[1]))
            Q = _dyad(E, bars["E-Q"], F, bars["F-Q"], hint["Q"])
            assert abs(float(Q[0]) - hint["Q"][0]) < 1e-6 and abs(float(Q[1]) - hint["Q"][1]) < 1e-6
            out.append((la * Q[0] + lb * Q[1] + lc) / mpmath.sqrt(la * la + lb * lb))
    return out


def _thetas(doc, n=4):
    lo, hi = (float(Fr(v)) for v in doc["driver"]["range"])
    return [lo + (hi - lo) * k / (n - 1) for k in range(n)]


@settings(max_examples=4, deadline=None)
@example((Fr(2), Fr(3), Fr(4), Fr(5)))
@given(dijksman_instances())
def test_generated_designs_assemble_and_trace_the_line(abcd):
    doc = dijksman_design(*abcd)
    _, linkage, claims = parse_linkage(doc, "generated")
    assert linkage.dof() == 1 and [c.kind for c in claims] == ["straight-line"]
    asm = assemble(linkage)
    for name in ("B", "C", "Q"):   # the near positions are the configuration itself
        assert math.dist(asm.positions[name], [float(v) for v in doc["joints"][name]["near"]]) < 1e-6
    for dist in _signed_distances(doc, _thetas(doc)):
        assert abs(dist) < mpmath.mpf(10) ** -30


def test_perturbed_design_leaves_the_line():
    doc = dijksman_design(Fr(2), Fr(3), Fr(4), Fr(5), perturb=("B-C", Fr(1, 1000)))
    assert doc["bars"]["B-C"] == "3003/1000" and doc["claims"][0]["expect"] == "REFUTED"
    assert max(abs(d) for d in _signed_distances(doc, _thetas(doc, 9))) > 1e-6


def test_parameters_are_luo_dai_appendix_case_e():
    p = dijksman_parameters(2, 3, 4, 5)   # k = d² - b² = 16
    assert (p["e"], p["h"], p["f"], p["g"]) == (Fr(9, 8), Fr(9, 4), Fr(15, 4), Fr(15, 8))
    assert p["line_y"] == Fr(5, 8)
    hart = dijksman_parameters(3, 2, 3, 4)   # Hart's A-frame: a = c, d = 2b -> the bisector y = d/2
    assert hart["e"] == 1 and hart["f"] == hart["g"] == 2 and hart["line_y"] == 2


def test_explicit_range_is_kept_and_checked():
    doc = dijksman_design(3, 2, 3, 4, theta_range=(Fr(1, 8), Fr(1)))
    assert doc["driver"]["range"] == ["1/8", "1"]
    with pytest.raises(ValueError, match="dead centre|does not assemble"):
        dijksman_design(3, 2, 3, 4, theta_range=(Fr(-3), Fr(3)))   # the A-frame's rockers cannot turn fully


@pytest.mark.parametrize("args, message", [
    ((3, 3, 2, 3), "d² - b² = 0"),
    ((0, 2, 3, 4), "must be positive"),
    ((1.5, 2, 3, 4), "exact rational"),
])
def test_bad_parameters_raise_value_error(args, message):
    with pytest.raises(ValueError, match=message):
        dijksman_design(*args)
