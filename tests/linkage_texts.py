"""Linkage design texts shared by the test files (tests/ is on sys.path: ``from linkage_texts import ...``)."""

# docs/formats.md's example: P = inverse of C in the circle of radius sqrt(3² − 1.5²) about O, on x = 27/8
PEAUCELLIER = """
format = "kinecert.linkage/1"
name = "Peaucellier–Lipkin inversor"

[joints]
O  = { fixed = [0, 0] }
Q  = { fixed = [1, 0] }
C  = { near = [1.88, -0.48] }
A  = { near = [2.94, 0.58] }
B  = { near = [2.31, -1.92] }
P  = { near = [3.37, -0.86] }

[bars]
"Q-C" = 1
"O-A" = 3
"O-B" = 3
"A-C" = 1.5
"B-C" = 1.5
"A-P" = 1.5
"B-P" = 1.5

[driver]
crank = "Q-C"
range = ["-1/2", "1/2"]

[[claims]]
kind = "straight-line"
tracer = "P"
line = [1, 0, "-27/8"]
expect = "PROVED"
"""


def peaucellier_text(oq, arm, side, line: bool = True, theta0: str = "-1/2", theta1: str = "1/2") -> str:
    """A Peaucellier–Lipkin inversor with pivot distance OQ = crank QC = ``oq`` (so C moves on a circle
    through O), OA = OB = ``arm`` and the four rhombus sides ``side`` (rationals: Fraction, int or
    "p/q" text), driven over [theta0, theta1] rad (rational texts). P is the inverse of C in the circle of power arm² − side² about O, so it moves on the
    line x = (arm² − side²) / (2·oq): with ``line`` the claim names it as [1, 0, −(arm² − side²)/(2·oq)],
    else the claim gives no line. Near positions: the configuration at theta0 with A above the line OC."""
    import math
    from fractions import Fraction

    d, L, s = (Fraction(str(v)) for v in (oq, arm, side))
    t0 = float(Fraction(theta0))
    c_x, c_y = float(d) * (1 + math.cos(t0)), float(d) * math.sin(t0)
    oc = math.hypot(c_x, c_y)
    ex, ey = c_x / oc, c_y / oc
    a = (oc * oc + float(L * L - s * s)) / (2 * oc)
    h = math.sqrt(float(L) ** 2 - a * a)
    ax, ay, bx, by = a * ex - h * ey, a * ey + h * ex, a * ex + h * ey, a * ey - h * ex
    p = float(L * L - s * s) / oc
    c = (L * L - s * s) / (2 * d)
    claim_line = f'line = [1, 0, "{-c}"]\n' if line else ""
    return f"""
format = "kinecert.linkage/1"
name = "Peaucellier–Lipkin inversor (OQ = {d}, OA = {L}, AC = {s})"

[joints]
O  = {{ fixed = [0, 0] }}
Q  = {{ fixed = ["{d}", 0] }}
C  = {{ near = [{c_x:.9f}, {c_y:.9f}] }}
A  = {{ near = [{ax:.9f}, {ay:.9f}] }}
B  = {{ near = [{bx:.9f}, {by:.9f}] }}
P  = {{ near = [{p * ex:.9f}, {p * ey:.9f}] }}

[bars]
"Q-C" = "{d}"
"O-A" = "{L}"
"O-B" = "{L}"
"A-C" = "{s}"
"B-C" = "{s}"
"A-P" = "{s}"
"B-P" = "{s}"

[driver]
crank = "Q-C"
range = ["{theta0}", "{theta1}"]

[[claims]]
kind = "straight-line"
tracer = "P"
{claim_line}expect = "PROVED"
"""
