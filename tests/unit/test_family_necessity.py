"""Necessity of Dijksman's conditions by exact elimination (verify/linkages/family_necessity.py, issue 16): the
leading coefficients of the norm P(x) of Q's coupler bar on the line, stage by stage (Luo & Dai eqs. (4)-(12))."""

from __future__ import annotations

import pytest

from kinecert.verify.linkages import family_necessity as necessity


def test_perpendicular_arrangement_forces_f_and_g():
    """Stage 4 (c e = a h, e = a b²/(d² − b²), x_D = 0, eq. (11)): the resultant in y0 has the factor
    f² − c²λ(λ − 1), i.e. f = c d b/|d² − b²| (eq. (12)); the other factors are excluded on the stated open set."""
    factors = dict(necessity.stage4_resultant())
    assert factors.get("c^2*lam^2 - c^2*lam - f^2") == 2
    assert set(factors) - {"c^2*lam^2 - c^2*lam - f^2"} == {
        "lam", "lam - 1", "a - c", "a + c", "yD",
        "2*a^4*lam^4 - 3*a^4*lam^3 + a^4*lam^2 - 4*a^2*c^2*lam^4 + 6*a^2*c^2*lam^3 - 2*a^2*c^2*lam^2 - a^2*lam^2*yD^2"
        " + a^2*lam*yD^2 + 2*c^4*lam^4 - 3*c^4*lam^3 + c^4*lam^2 - f^2*yD^2"}


@pytest.mark.slow
def test_leading_coefficients_of_stages_1_to_3():
    """Stage 1: (λ − μ)² (c e = a h); stage 2: (b²λ − λd² + d²)² (e = a b²/(d² − b²)); stage 3: the identity
    K = d²(s² + u²) − 2 s u (x_D² − y_D²) behind eqs. (10)-(11)."""
    first = necessity.leading(1, count=1)["leading"][0]
    assert first["power"] == 38 and ("lam - mu", 2) in first["factors"] and ("xD^2 + yD^2", 1) in first["factors"]
    second = necessity.leading(2, count=1)["leading"][0]
    assert second["power"] == 36 and ("b^2*lam - lam*xD^2 - lam*yD^2 + xD^2 + yD^2", 2) in second["factors"]
    assert necessity.stage3_identity()
