"""Design generator for Dijksman's family of exact straight-line six-bars (Luo & Dai, Appendix, case (e)).

Geometry (Luo & Dai, eqs. (1)-(3), (10)-(12)). A four-bar A-B-C-D with fixed pivots A = (0, 0) and
D = (0, d) (x_A = x_D = 0, θ0 = π/2), crank AB = a, coupler BC = b, rocker DC = c. With k = d² - b²,

    e = a b²/k,  h = c b²/k,  f = c d b/k,  g = a d b/k,

E lies on line AB with A->E = (a + e)/a · (A->B) (eq. (2): (a + e) cos θ1), F on line DC with
D->F = (c + h)/c · (D->C) (eq. (3)), and Q is joined to E and F by bars EQ = |f|, FQ = |g|. For
b < d, E and F lie beyond B and C (Hart's A-frame when a = c); for b > d, a + e = a d²/k < 0 and E, F
lie beyond the fixed pivots (Bricard's arrangement when a = c). Q moves on the line perpendicular to AD

    y = d/2 + d (a² - c²) / (2 (d² - b²))

(for a = c the perpendicular bisector of AD). The line is found and checked numerically here; the proof
is kinecert's business. As a bar-and-joint model: bars A-B, B-C, D-C, E-Q, F-Q, attached points E on
"A-B" (u = (a + e)/a, v = 0) and F on "D-C" (u = (c + h)/c, v = 0), free joints B, C, Q, crank A-B.

Guarantee and limits: ``dijksman_design`` returns a document whose ``near`` positions are a float
configuration (dyad by dyad) of one branch at the first driver value, and whose driver range was
checked, by float sampling only, to stay away from dead centres (every dyad's sine of the angle at the
joint >= MIN_MARGIN) with Q on the line. That is a hint; certification is verify.linkage.branch's.
"""

from __future__ import annotations

import math
from fractions import Fraction

MIN_MARGIN = 0.15     # sampled |sin| of the dyad angles over the driver range (a float hint)
LINE_SLACK = 1e-7     # sampled |y_Q - y_line| / size accepted as "on the line" (float hint)
SAMPLES = 801


def _q(x) -> Fraction:
    if isinstance(x, bool) or not isinstance(x, (int, Fraction)):
        raise ValueError(f"expected an exact rational (int or Fraction), got {x!r}")
    return Fraction(x)


def _text(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"


def dijksman_parameters(a, b, c, d) -> dict[str, Fraction]:
    """The exact dimensions e, f, g, h (signed, Luo & Dai's Appendix) and the line's y for rational a, b, c, d."""
    a, b, c, d = (_q(v) for v in (a, b, c, d))
    for name, v in zip("abcd", (a, b, c, d)):
        if v <= 0:
            raise ValueError(f"{name} must be positive, got {v}")
    k = d * d - b * b
    if k == 0:
        raise ValueError(f"d² - b² = 0 (b = d = {b}): Dijksman's dimensions are undefined")
    return {"a": a, "b": b, "c": c, "d": d, "e": a * b * b / k, "h": c * b * b / k,
            "f": c * d * b / k, "g": a * d * b / k, "line_y": d / 2 + d * (a * a - c * c) / (2 * k)}


def _dyad(P, r1, Q, r2, sign):
    """The point X with |XP| = r1, |XQ| = r2, on the side ``sign`` of P->Q; None if none; also the sine margin."""
    dx, dy = Q[0] - P[0], Q[1] - P[1]
    dist = math.hypot(dx, dy)
    if dist == 0:
        return None, 0.0
    along = (r1 * r1 - r2 * r2 + dist * dist) / (2 * dist)
    h2 = r1 * r1 - along * along
    if h2 <= 0:
        return None, 0.0
    h = math.sqrt(h2)
    ex, ey = dx / dist, dy / dist
    X = (P[0] + along * ex - sign * h * ey, P[1] + along * ey + sign * h * ex)
    # sine of the angle P-X-Q: twice the triangle area / (r1 r2) = dist * h / (r1 r2)
    return X, dist * h / (r1 * r2)


def _configuration(p: dict[str, float], theta: float, s1: int, s2: int):
    a, b, c, d, e, h, f, g = (p[k] for k in "abcdehfg")
    A, D = (0.0, 0.0), (0.0, d)
    B = (a * math.cos(theta), a * math.sin(theta))
    C, m1 = _dyad(B, b, D, c, s1)
    if C is None:
        return None, 0.0
    ue, uf = (a + e) / a, (c + h) / c
    E = (ue * B[0], ue * B[1])
    F = (D[0] + uf * (C[0] - D[0]), D[1] + uf * (C[1] - D[1]))
    Q, m2 = _dyad(E, abs(f), F, abs(g), s2)
    if Q is None:
        return None, 0.0
    return {"A": A, "D": D, "B": B, "C": C, "E": E, "F": F, "Q": Q}, min(m1, m2)


def _float_params(exact: dict[str, Fraction]) -> dict[str, float]:
    return {k: float(v) for k, v in exact.items()}


def _scan(p, theta_lo: float, theta_hi: float, s1: int, s2: int, samples: int = SAMPLES):
    """(minimum margin, maximum |y_Q - y_line|) over a sampled θ range for the fixed branch (s1, s2)."""
    worst_m, worst_e = math.inf, 0.0
    for i in range(samples):
        t = theta_lo + (theta_hi - theta_lo) * i / (samples - 1)
        conf, m = _configuration(p, t, s1, s2)
        if conf is None:
            return 0.0, math.inf
        worst_m = min(worst_m, m)
        worst_e = max(worst_e, abs(conf["Q"][1] - p["line_y"]))
    return worst_m, worst_e


def _size(p) -> float:
    return max(abs(p[k]) for k in "abcdefgh")


def _straight_sign(p, theta: float, s1: int) -> int | None:
    """The Q-dyad side s2 for which Q lies on the line at θ (None if neither does)."""
    best = None
    for s2 in (1, -1):
        conf, m = _configuration(p, theta, s1, s2)
        if conf is None or m < MIN_MARGIN:
            continue
        err = abs(conf["Q"][1] - p["line_y"])
        if err <= LINE_SLACK * _size(p) and (best is None or err < best[0]):
            best = (err, s2)
    return None if best is None else best[1]


def _rational_inside(x: float, down: bool, den: int = 64) -> Fraction:
    return Fraction(math.floor(x * den) if down else math.ceil(x * den), den)


def _auto_range(p, s1: int):
    """A rational θ range (and the sign s2) around the best-conditioned straight configuration."""
    grid = [-3.0 + 6.0 * i / 600 for i in range(601)]   # stays away from θ = ±π (τ = tan(θ/2))
    marks = []
    for t in grid:
        s2 = _straight_sign(p, t, s1)
        m = _configuration(p, t, s1, s2)[1] if s2 is not None else 0.0
        marks.append((m, s2))
    best = max(range(len(grid)), key=lambda i: marks[i][0])
    m_best, s2 = marks[best]
    if s2 is None or m_best < 2 * MIN_MARGIN:
        raise ValueError(f"no well-conditioned straight configuration of a={p['a']}, b={p['b']}, "
                         f"c={p['c']}, d={p['d']} (best sampled margin {m_best:.3g})")
    threshold = max(2 * MIN_MARGIN, 0.5 * m_best)
    lo = hi = best
    while lo > 0 and marks[lo - 1][1] == s2 and marks[lo - 1][0] >= threshold:
        lo -= 1
    while hi < len(grid) - 1 and marks[hi + 1][1] == s2 and marks[hi + 1][0] >= threshold:
        hi += 1
    t_lo = _rational_inside(grid[lo], down=False)
    t_hi = _rational_inside(grid[hi], down=True)
    if t_hi - t_lo < Fraction(1, 4):
        raise ValueError(f"the well-conditioned driver range of a={p['a']}, b={p['b']}, c={p['c']}, "
                         f"d={p['d']} is too short ([{float(t_lo):.4g}, {float(t_hi):.4g}])")
    return (t_lo, t_hi), s2


def dijksman_design(a, b, c, d, *, theta_range=None, perturb=None, s1: int = 1) -> dict:
    """A ``kinecert.linkage/1`` document (as tomllib parses it; numbers as exact strings) for Dijksman's
    six-bar with rational a, b, c, d (Luo & Dai, case (e); module docstring).

    ``theta_range``: a pair of rationals (radians, increasing, inside (-π, π)); default: a range around
    the best-conditioned straight configuration, found by sampling. ``perturb``: ``(bar, delta)`` makes
    that bar's length (1 + delta) times its nominal value (a relative change), keeping the exact line
    claim (a negative control, expected REFUTED). ``s1`` chooses the four-bar's assembly mode (±1).
    The claim is ``straight-line`` for Q with the exact line y = line_y, expected PROVED (REFUTED when
    perturbed). Raises ValueError when the instance does not assemble with Q on the line, or a sampled
    dead centre (a dyad margin below MIN_MARGIN) lies in the range.
    """
    if s1 not in (1, -1):
        raise ValueError(f"s1 must be 1 or -1, got {s1!r}")
    exact = dijksman_parameters(a, b, c, d)
    p = _float_params(exact)
    if theta_range is None:
        (t_lo, t_hi), s2 = _auto_range(p, s1)
    else:
        t_lo, t_hi = (_q(v) for v in theta_range)
        if not -3 <= t_lo < t_hi <= 3:
            raise ValueError(f"theta_range must be increasing inside [-3, 3] (away from θ = π), got "
                             f"[{t_lo}, {t_hi}]")
        s2 = _straight_sign(p, float(t_lo), s1)
        if s2 is None:
            raise ValueError(f"a={a}, b={b}, c={c}, d={d} does not assemble with Q on the line at θ = {t_lo}")
    margin, err = _scan(p, float(t_lo), float(t_hi), s1, s2)
    if margin < MIN_MARGIN or err > LINE_SLACK * _size(p):
        raise ValueError(f"a={a}, b={b}, c={c}, d={d}: over θ in [{t_lo}, {t_hi}] the sampled dyad margin is "
                         f"{margin:.3g} (< {MIN_MARGIN}: near a dead centre) or Q leaves the line by {err:.3g}")
    conf, _ = _configuration(p, float(t_lo), s1, s2)

    lengths = {"A-B": exact["a"], "B-C": exact["b"], "D-C": exact["c"],
               "E-Q": abs(exact["f"]), "F-Q": abs(exact["g"])}
    if perturb is not None:
        bar, delta = perturb
        if bar not in lengths:
            raise ValueError(f"perturb names an unknown bar {bar!r} (bars: {sorted(lengths)})")
        lengths[bar] = lengths[bar] * (1 + _q(delta))
    ue = (exact["a"] + exact["e"]) / exact["a"]
    uf = (exact["c"] + exact["h"]) / exact["c"]
    near = {n: [f"{conf[n][0]:.9g}", f"{conf[n][1]:.9g}"] for n in ("B", "C", "Q")}
    name = f"Dijksman six-bar a={_text(exact['a'])} b={_text(exact['b'])} c={_text(exact['c'])} d={_text(exact['d'])}"
    if perturb is not None:
        name += f" ({perturb[0]} × (1 + {_text(_q(perturb[1]))}))"
    return {
        "format": "kinecert.linkage/1",
        "name": name,
        "joints": {"A": {"fixed": ["0", "0"]}, "D": {"fixed": ["0", _text(exact["d"])]},
                   "B": {"near": near["B"]}, "C": {"near": near["C"]}, "Q": {"near": near["Q"]}},
        "bars": {k: _text(v) for k, v in lengths.items()},
        "attached": {"E": {"on": "A-B", "u": _text(ue), "v": "0"},
                     "F": {"on": "D-C", "u": _text(uf), "v": "0"}},
        "driver": {"crank": "A-B", "range": [_text(t_lo), _text(t_hi)]},
        "claims": [{"kind": "straight-line", "tracer": "Q", "line": ["0", "1", _text(-exact["line_y"])],
                    "expect": "PROVED" if perturb is None else "REFUTED"}],
    }


def dijksman_instances():
    """A hypothesis strategy of (a, b, c, d) Fractions for which ``dijksman_design`` succeeds.

    Region (by construction, no filtering): Grashof crank-rockers with the crank a shortest. The
    longest of b, c, d is l in [2, 4] (quarters), the other two lie in [(l + 1)/2, l], so the Grashof
    slack b + c + d - 2 max(b, c, d) is >= 1 (>= 1/2 after d is moved by 1/4 when b = d would make
    d² - b² = 0); a = (1/2 .. 1) × min(min(b, c, d), slack)/2. The crank then turns fully without a
    four-bar dead centre; the range is found by ``dijksman_design``'s sampling (300 random draws all
    succeeded when this was written; the tests run the generator on every example they draw).
    """
    from hypothesis import strategies as st

    quarter = st.integers   # numerators of quarters

    @st.composite
    def build(draw):
        l4 = draw(quarter(8, 16))                       # l = l4/4 in [2, 4]
        p4 = draw(quarter((l4 + 5) // 2, l4))            # p, q in [(l + 1)/2, l]
        q4 = draw(quarter((l4 + 5) // 2, l4))
        l, pp, qq = Fraction(l4, 4), Fraction(p4, 4), Fraction(q4, 4)
        order = draw(st.permutations([l, pp, qq]))
        b, c, d = order
        if b == d:                                      # d² - b² = 0 is excluded: nudge d outward
            d = d + Fraction(1, 4)
        slack = b + c + d - 2 * max(b, c, d)            # >= 1/2 after the nudge
        bound = min(min(b, c, d), slack) / 2
        a = bound * Fraction(draw(st.integers(2, 4)), 4)
        return a, b, c, d

    return build()
