"""Necessity of Dijksman's conditions (Luo & Dai, Appendix case (e); eqs. (1)-(12)) by exact elimination: how far
the computation gets (issue 16).

Setting (Stephenson-I, Luo & Dai Fig. 2(b), eqs. (1)-(3)): A = (0, 0), D = (x_D, y_D), crank AB = a, coupler
BC = b, rocker DC = c; E = λ B (λ = (a + e)/a, eq. (2)), F = D + μ (C − D) (μ = (c + h)/c, eq. (3)); Q at
distances f from E and g from F. Q moves on the line y = y0 (every line is one after a rotation about A).

Elimination (exact, flint). For Q = X = (x, y0) on the line, E = λB gives B·X = N_B/(2λ) with
N_B = λ²a² + |X|² − f², so B = (N_B X + w1 X⊥)/(2λ|X|²), w1² = R1 = 4λ²a²|X|² − N_B²; F gives U = C − D with
U·V = M/(2μ), V = D − X, M = g² − μ²c² − |V|², so U = (M V + w2 V⊥)/(2μ|V|²), w2² = R2 = 4μ²c²|V|² − M². The
coupler bar is Ψ = |D + U − B|² − b², cleared by (2λ|X|²)²(2μ|V|²)². Q's curve meets the line at the x where
some conjugate of Ψ vanishes, i.e. at the roots of the norm P(x) = N(Ψ) (the product of the four conjugates
over w1, w2; verify/arith/tower.py). If Q moves on the line along a branch, P vanishes on an interval of x, so
P ≡ 0: every coefficient of P in x (a polynomial in the dimensions) is 0 — Luo & Dai's eq. (4) argument,
with the norm instead of resultants.

``leading(stage)`` computes P for a stage (the substitutions found so far) and factors its leading
coefficients in x (flint's exact multivariate factorisation). Results (``STAGES``; README, section 1f):

1. general (a, b, c, λ, μ, f, g, x_D, y_D, y0): deg_x P = 38, leading coefficient
   65536 (x_D² + y_D²) (λ − μ)² μ⁴ λ⁴. With d = |AD| ≠ 0, E ≠ A (λ ≠ 0) and F ≠ D (μ ≠ 0): λ = μ, i.e.
   c e = a h (Luo & Dai's a_14 = 65536 a²c²(ce − ah)²d²).
2. μ = λ: deg_x P = 36, leading coefficient 65536 (b²λ − λ d² + d²)² λ¹⁰: λ (d² − b²) = d², i.e.
   e = a b²/(d² − b²) (Luo & Dai's eq. (6); their other root e = −a is λ = 0, E = A) — and h = c b²/(d² − b²).
3. b² = d²(λ − 1)/λ (Ψ scaled by λ): deg_x P = 34, leading coefficient 65536 λ¹⁴ K with
   K = d²(s² + u²) − 2 s u (x_D² − y_D²), s = λ(λ − 1)(a² − c²), u = f² − g² (``stage3_identity`` checks it
   exactly). Over the reals K ≥ d²(|s| − |u|)² (|x_D² − y_D²| ≤ d²), so K = 0 forces |u| = |s| and x_D = 0
   (then u = −s) or y_D = 0 (u = s) or s = u = 0: Luo & Dai's eq. (10) (x_D = 0 or y_D = 0) and, for
   x_D = 0, eq. (11) f² − g² = λ(λ − 1)(c² − a²) = b²d²(c² − a²)/(d² − b²)².
4. x_D = 0 and eq. (11) (g² eliminated): deg_x P = 32, the x³¹ coefficient vanishes, the x³² one is
   65536 λ¹⁴ Q² with Q linear in the line's position y0, and the resultant in y0 of Q and the x³⁰ coefficient
   (``stage4_resultant``) is λ² (λ − 1)² (c²λ² − c²λ − f²)² (a − c)² (a + c)² E² y_D⁶ with
   E = λ²(λ − 1)(2λ − 1)(a² − c²)² − y_D²(a²λ(λ − 1) + f²). So f² = c²λ(λ − 1) = (c d b/(d² − b²))²
   (eq. (12)), hence g² = a²λ(λ − 1) = (a d b/(d² − b²))², and Q = 0 then fixes y0 (the line of the family).

So, for a tracer Q moving on a line along an interval of its motion, on the open set d ≠ 0, λ ≠ 0, μ ≠ 0
(A ≠ D, E ≠ A, F ≠ D), b ≠ 0: c e = a h and e = a b²/(d² − b²) (hence h = c b²/(d² − b²)) are NECESSARY; then
AD is perpendicular (x_D = 0) or parallel (y_D = 0) to the line, or a² = c² with f = g; and in the
perpendicular arrangement (Luo & Dai's θ0 = π/2) with a² ≠ c² and E ≠ 0, f = c d b/|d² − b²| and
g = a d b/|d² − b²| are necessary too — every one of Dijksman's conditions. Where the computation stops: the
parallel arrangement y_D = 0, the symmetric case a² = c² (Hart's A-frame, Bricard) beyond f = g, and the
branch E = 0 (which the x²⁸ coefficient would have to exclude) are not analysed.
"""

from __future__ import annotations

import time

from flint import fmpq_mpoly_ctx

from ..arith.tower import Tower

STAGES = {
    1: ("general", ("x", "a", "b", "c", "lam", "mu", "f", "g", "xD", "yD", "y0")),
    2: ("mu = lam (c e = a h)", ("x", "a", "b", "c", "lam", "f", "g", "xD", "yD", "y0")),
    3: ("mu = lam, b^2 = d^2 (lam - 1)/lam (e = a b^2/(d^2 - b^2))", ("x", "a", "c", "lam", "f", "g", "xD", "yD", "y0")),
    4: ("and x_D = 0, g^2 = f^2 - lam (lam - 1)(c^2 - a^2) (Luo & Dai eqs. (10), (11))",
        ("x", "a", "c", "lam", "f", "yD", "y0")),
}


def coupler_norm(stage: int):
    """(the context, P = N(Ψ) in Q[x, dimensions]) for a stage (module docstring)."""
    names = STAGES[stage][1]
    ctx = fmpq_mpoly_ctx.get(names, "lex")
    g_ = dict(zip(names, ctx.gens()))
    x, a, c, lam, f, yD, y0 = (g_[n] for n in ("x", "a", "c", "lam", "f", "yD", "y0"))
    mu = g_.get("mu", lam)
    xD = g_.get("xD", ctx.from_dict({}))
    g2 = g_["g"] ** 2 if "g" in g_ else f ** 2 - lam * (lam - 1) * (c ** 2 - a ** 2)
    T = Tower(ctx)
    L = T.lift
    X2 = x ** 2 + y0 ** 2
    NB = lam ** 2 * a ** 2 + X2 - f ** 2
    w1 = T.adjoin(L(4 * lam ** 2 * a ** 2 * X2 - NB ** 2))
    V = (xD - x, yD - y0)
    V2 = V[0] ** 2 + V[1] ** 2
    M = g2 - mu ** 2 * c ** 2 - V2
    w2 = T.adjoin(L(4 * mu ** 2 * c ** 2 * V2 - M ** 2))
    G, H = 2 * lam * X2, 2 * mu * V2
    BG = (T.add(L(NB * x), T.scale(w1, -y0)), T.add(L(NB * y0), T.scale(w1, x)))
    DUH = (T.add(L(xD * H + M * V[0]), T.scale(w2, -V[1])), T.add(L(yD * H + M * V[1]), T.scale(w2, V[0])))
    dx = T.sub(T.scale(DUH[0], G), T.scale(BG[0], H))
    dy = T.sub(T.scale(DUH[1], G), T.scale(BG[1], H))
    dist2 = T.add(T.mul(dx, dx), T.mul(dy, dy))
    if "b" in g_:
        psi = T.sub(dist2, L(g_["b"] ** 2 * G ** 2 * H ** 2))
    else:   # b² = d²(λ − 1)/λ, Ψ scaled by λ
        psi = T.sub(T.scale(dist2, lam), L((xD ** 2 + yD ** 2) * (lam - 1) * G ** 2 * H ** 2))
    return ctx, T.norm(psi).get(0)


def leading(stage: int, count: int = 3) -> dict:
    """The stage's P: its x-degree, its number of terms, and its ``count`` leading coefficients in x factored
    (constant, [(factor text, multiplicity)]), with the seconds taken."""
    start = time.perf_counter()
    ctx, P = coupler_norm(stage)
    built = time.perf_counter() - start
    if P is None:
        return {"stage": STAGES[stage][0], "P": "0"}
    top = P.degrees()[0]
    coefficients: dict = {}
    i, n = 0, len(P)
    while i < n:
        e = P.monomial(i)
        if e[0] < top - count + 1:
            break
        coefficients.setdefault(e[0], {})[(0,) + tuple(e[1:])] = P.coefficient(i)
        i += 1
    out = {"stage": STAGES[stage][0], "degree_x": top, "terms": n, "seconds": round(built, 1), "leading": []}
    for e in sorted(coefficients, reverse=True):
        const, factors = ctx.from_dict(coefficients[e]).factor()
        out["leading"].append({"power": e, "constant": str(const),
                               "factors": [(str(p), m) for p, m in factors]})
    return out


def stage3_identity() -> bool:
    """Stage 3's leading coefficient (without 65536 λ¹⁴) equals d²(s² + u²) − 2 s u (x_D² − y_D²) exactly."""
    ctx, P = coupler_norm(3)
    top = P.degrees()[0]
    terms = {}
    for i in range(len(P)):
        e = P.monomial(i)
        if e[0] < top:
            break
        terms[(0,) + tuple(e[1:])] = P.coefficient(i)
    g_ = dict(zip(ctx.names(), ctx.gens()))
    a, c, lam, f, g, xD, yD = (g_[n] for n in ("a", "c", "lam", "f", "g", "xD", "yD"))
    s, u, d2 = lam * (lam - 1) * (a ** 2 - c ** 2), f ** 2 - g ** 2, xD ** 2 + yD ** 2
    return ctx.from_dict(terms) == 65536 * lam ** 14 * (d2 * (s ** 2 + u ** 2) - 2 * s * u * (xD ** 2 - yD ** 2))


def stage4_resultant() -> list:
    """[(factor text, multiplicity)] of the resultant in y0 of stage 4's Q (x³² coefficient = 65536 λ¹⁴ Q²) and
    its x³⁰ coefficient without λ¹⁴; also asserts that the x³¹ coefficient is 0."""
    ctx, P = coupler_norm(4)
    top = P.degrees()[0]
    by: dict = {}
    for i in range(len(P)):
        e = P.monomial(i)
        if e[0] < top - 2:
            break
        by.setdefault(e[0], {})[(0,) + tuple(e[1:])] = P.coefficient(i)
    if top != 32 or top - 1 in by:
        raise ArithmeticError("stage 4 is not as recorded (degree 32, no x^31 term)")
    lam = dict(zip(ctx.names(), ctx.gens()))["lam"]
    Q = next(p for p, m in ctx.from_dict(by[32]).factor()[1] if m == 2)
    c30 = ctx.from_dict(by[30])
    while True:
        q, r = divmod(c30, lam)
        if not r.is_zero():
            break
        c30 = q
    _, factors = Q.resultant(c30, "y0").factor()
    return [(str(p), m) for p, m in factors]


if __name__ == "__main__":   # python -m kinecert.verify.linkages.family_necessity [stage]
    import sys

    for s in ([int(sys.argv[1])] if len(sys.argv) > 1 else sorted(STAGES)):
        result = leading(s)
        print(f"stage {s} ({result['stage']}): deg_x P = {result.get('degree_x')}, {result.get('terms')} terms, "
              f"{result.get('seconds')} s")
        for c in result.get("leading", []):
            shown = ", ".join(f"({t[:160]})^{m}" for t, m in c["factors"])
            print(f"  x^{c['power']}: {c['constant']} * {shown}")
