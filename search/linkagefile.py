"""A synthesised four-bar, Stephenson-I or Watt-I2 as a ``kinecert.linkage/1`` design file, and the
straight-line decider on it.

The file's numbers are the candidate's (or the certified enclosure's midpoint) written as exact
decimals of 15 significant digits: the file is a design within about 1e-14 of the certified one, not
the certified exact design itself (whose coordinates are irrational in general). Joints: ground pivots
A0, B0 (fixed), moving pivots A, B (``near`` their positions at the first driver angle); bars A0-A (the
crank), A-B, B0-B; the coupler point P attached to A-B. Driver range: the crank angles at the
precision points (the smallest to the largest, measured from the crank angle at the first point).

A Stephenson-I next to Dijksman's family is written as the exact member next to it (``dijksman_member``),
over the crank range of one continuous motion of that member through the precision points
(``dijksman_motion``: a float sweep; the decider proves or refutes the claim over the range written).
``linkage_design`` returns the text with what it holds (numbers, driver range, points passed, why).

Claim: collinear precision points give a straight-line claim on their line — within the synthesis
file's ``tolerance`` (expect PROVED), or exact when it has none (expect REFUTED: a four-bar's coupler
curve holds no segment of a line); other points an exact claim without a line (expect REFUTED: three
certified, non-collinear tracer positions).
"""

from __future__ import annotations

import cmath
import math
import textwrap
from fractions import Fraction
from pathlib import Path

import numpy as np

from . import fourbar as fb


def _dec(v: float) -> str:
    return f'"{float(f"{v:.15g}")!r}"'


def _hint(v: float) -> str:
    """A float position rounded to 6 decimals (an exact decimal): a ``near`` hint only."""
    return f'"{round(v, 6):.6f}"'


def _angle(v: float, up: bool) -> str:
    q = Fraction(math.floor(v * 10 ** 6) if not up else math.ceil(v * 10 ** 6), 10 ** 6)
    return f'"{q.numerator}/{q.denominator}"' if q.denominator != 1 else f'"{q.numerator}"'


def _q(q: Fraction) -> str:
    return f'"{q.numerator}"' if q.denominator == 1 else f'"{q.numerator}/{q.denominator}"'


def collinear_line(points) -> tuple[Fraction, Fraction, Fraction] | None:
    """The exact line a x + b y + c = 0 through all ``points`` (rationals), or None."""
    (x0, y0), (x1, y1) = points[0], points[1]
    a, b = y1 - y0, x0 - x1
    c = -(a * x0 + b * y0)
    return (a, b, c) if all(a * x + b * y + c == 0 for x, y in points) else None


def _normal(line):
    """The line a x + b y + c = 0 scaled so that its first nonzero of (b, a) is 1 (the same line)."""
    a, b, c = line
    s = b if b != 0 else a
    return (a / s, b / s, c / s)


def _claim(problem, tracer: str, exact: bool = False) -> list[str]:
    line = collinear_line(problem.points_exact)
    tol = problem.spec.tolerance
    claim = ['[[claims]]', 'kind = "straight-line"', f'tracer = "{tracer}"']
    if line is not None:
        claim.append(f"line = [{', '.join(_q(c) for c in _normal(line))}]")
        if exact:
            claim.append('expect = "PROVED"')
        else:
            claim += [f"tolerance = {_q(tol)}", 'expect = "PROVED"'] if tol is not None else ['expect = "REFUTED"']
    else:
        claim.append('expect = "REFUTED"')
    return claim


def _header(problem, name: str, what: str, numbers: str = "the certified candidate to 15 significant digits "
            "(a design within ~1e-14 of an exact one)") -> list[str]:
    safe = name.replace("\\", "\\\\").replace('"', '\\"')
    return [f"# A {what} synthesised by `kinecert search` through the precision points of "
            f"{Path(problem.spec.path).name if problem.spec.path else 'a synthesis file'}.",
            f"# Numbers: {numbers}.",
            'format = "kinecert.linkage/1"', f'name = "{safe}"', ""]


SNAP = 1e-6     # relative distance of a float design from Dijksman's conditions below which it is snapped


def dijksman_member(problem, x: np.ndarray) -> dict[str, Fraction] | None:
    """The exact Dijksman linkage (Luo & Dai case (e), Appendix) next to float design ``x``, or None.

    When the precision points lie on a horizontal line y = y0 and ``x`` satisfies Dijksman's conditions
    to ``SNAP`` relative (x_D = 0; e = ab²/k, h = cb²/k, |f| = |cdb/k|, |g| = |adb/k| with d = y_D − y_A,
    k = d² − b²; the traced line y_A + d/2 + d(a² − c²)/(2k) = y0): a, b, c, d rounded to 10⁻¹², e, f, g, h
    from the formulas, x_D = 0 and y_A solved from the line, all exact rationals. That linkage traces
    y = y0 exactly (Dijksman 1975), so it passes through every precision point; it is the design written,
    and the straight-line decider proves its exact claim. None when any condition fails (a float is a hint
    here: the snapped design is decided as written, never assumed)."""
    line = collinear_line(problem.points_exact)
    if line is None or line[0] != 0:
        return None
    y0 = -line[2] / line[1]
    a, b, c, e, f, g, h, yA, xD, yD = (float(v) for v in x[:10])
    d = yD - yA
    k = d * d - b * b
    scale = 1 + max(abs(v) for v in x[:10])
    if k == 0 or not abs(xD) <= SNAP * scale:
        return None
    want = (a * b * b / k, c * b * b / k, abs(c * d * b / k), abs(a * d * b / k),
            yA + d / 2 + d * (a * a - c * c) / (2 * k))
    have = (e, h, abs(f), abs(g), float(y0))
    if not all(abs(u - v) <= SNAP * scale for u, v in zip(want, have)):
        return None
    r = {n: Fraction(round(Fraction(v) * 10 ** 12), 10 ** 12) for n, v in (("a", a), ("b", b), ("c", c), ("d", d))}
    qa, qb, qc, qd = r["a"], r["b"], r["c"], r["d"]
    qk = qd * qd - qb * qb
    if qa == 0 or qb == 0 or qc == 0 or qd == 0 or qk == 0:
        return None
    qyA = y0 - qd / 2 - qd * (qa * qa - qc * qc) / (2 * qk)
    return {"a": qa, "b": qb, "c": qc, "e": qa * qb * qb / qk, "h": qc * qb * qb / qk,
            "f": abs(qc * qd * qb / qk), "g": abs(qa * qd * qb / qk), "yA": qyA, "xD": Fraction(0),
            "yD": qyA + qd}


def _stephenson(problem, x: np.ndarray, name: str) -> tuple[str, dict]:
    """The file's text and what it holds (``about``: the numbers written, the driver range and the
    precision points one motion over it passes, and why)."""
    member = dijksman_member(problem, x)
    if member is not None:
        nums = {k: _q(abs(v) if k in ("a", "b", "c", "f", "g") else v) for k, v in member.items()}
        uE, uF = (member["a"] + member["e"]) / member["a"], (member["c"] + member["h"]) / member["c"]
        motion = dijksman_motion(problem, member)
        if motion is not None:
            lo, hi = motion["range"]
            covered = motion["covered"]
            why = ("one continuous motion of the exact member (one assembly of A-B-C-D and of E-Q-F, no dead "
                   "point inside; a float sweep of its crank circle) keeps Q on the points' line over this "
                   "crank range and passes " + ("every precision point" if motion["all"] else
                                               f"the precision points {_spans(covered)} (no motion of the member "
                                               "passes all of them: its x-range on the line is shorter)") +
                   "; the points passed are the sweep's float measurement (points_passed_float), the line claim "
                   "over the range is the decider's")
            about = {"numbers": "the exact Dijksman member (Luo & Dai case (e)) next to the float candidate: a, b, "
                                "c, d rounded to 1e-12, the rest from Dijksman's formulas",
                     "exact": True, "points_passed": covered, "why": why, "witnesses": motion["witnesses"]}
            return _stephenson_lines(problem, name, nums, uE, uF, True, (lo, hi), motion["near"], about)
        text, about = _stephenson_float_motion(problem, x, name, nums, uE, uF, True)
        about["why"] += " (the sweep of the exact member found no stretch of one motion on the line)"
        return text, about
    a, b, c, e, f, g, h, yA, xD, yD = (float(v) for v in x[:10])
    nums = {"a": _dec(abs(a)), "b": _dec(abs(b)), "c": _dec(abs(c)), "f": _dec(abs(f)), "g": _dec(abs(g)),
            "yA": _dec(yA), "xD": _dec(xD), "yD": _dec(yD)}
    return _stephenson_float_motion(problem, x, name, nums, (a + e) / a, (c + h) / c, False)


def _spans(ks: list[int]) -> str:
    """Point numbers as runs: [0, 1, 2, 5] -> "0-2, 5"."""
    out, i = [], 0
    while i < len(ks):
        j = i
        while j + 1 < len(ks) and ks[j + 1] == ks[j] + 1:
            j += 1
        out.append(str(ks[i]) if i == j else f"{ks[i]}-{ks[j]}")
        i = j + 1
    return ", ".join(out)


def _one_branch(rel: list[float], links: list[bool]) -> tuple[int, int]:
    """The longest run lo..hi of consecutive precision points that one continuous motion passes in order
    (``links[k]``: the float continuation from point k reaches point k + 1). A float solution solves each
    point's loop equations on its own, so it may pass different points in different assembly modes or
    beyond a dead point; the driver range is then that run's only (the decider proves or refutes the
    claim over the range written)."""
    best, start = (0, 0), 0
    for k in range(1, len(rel) + 1):
        if k == len(rel) or not links[k - 1]:
            if k - 1 - start > best[1] - best[0]:
                best = (start, k - 1)
            start = k
    return best


def _turn(p: complex, q: complex, r: complex) -> int:
    """The assembly mode at q of the dyad p-q-r: the sign of the turn p → q → r."""
    return 1 if ((q - p).conjugate() * (r - q)).imag > 0 else -1


def _meet(P: complex, r: float, R: complex, s: float, near: complex) -> complex | None:
    """The intersection of the circles (P, r) and (R, s) nearer to ``near``; None when they do not meet."""
    d = abs(R - P)
    if d == 0:
        return None
    along = (r * r - s * s + d * d) / (2 * d)
    h2 = r * r - along * along
    if h2 < 0:
        return None
    u = (R - P) / d
    two = [P + u * (along + t * 1j * math.sqrt(h2)) for t in (1, -1)]
    return min(two, key=lambda z: abs(z - near))


def _moves_on(x: np.ndarray, confs: list[dict], k: int, rel: list[float], steps: int = 200) -> bool:
    """Float continuation: the linkage moved by its crank from precision point k to k + 1 (``steps``
    steps, each circle intersection the one nearest the last) meets no dead point (the dyads B-C-D and
    E-Q-F keep their assembly modes) and arrives at point k + 1's configuration (a hint for the driver
    range, never evidence)."""
    a, b, c, e, f, g, h = (abs(float(v)) if i in (0, 1, 2, 4, 5) else float(v) for i, v in enumerate(x[:7]))
    cf = confs[k]
    A, D = cf["A"], cf["D"]
    C, Q = cf["C"], cf["Q"]
    uE, uF = (float(x[0]) + float(x[3])) / float(x[0]), (float(x[2]) + float(x[6])) / float(x[2])
    base = cmath.phase(cf["B"] - A)
    modes = (_turn(cf["B"], C, D), _turn(cf["E"], Q, cf["F"]))
    for j in range(1, steps + 1):
        t = base + (rel[k + 1] - rel[k]) * j / steps
        B = A + a * cmath.exp(1j * t)
        C = _meet(B, b, D, c, C)
        if C is None:
            return False
        E, F = A + uE * (B - A), D + uF * (C - D)
        Q = _meet(E, f, F, g, Q)
        if Q is None or (_turn(B, C, D), _turn(E, Q, F)) != modes:   # a dead point on the way
            return False
    nxt = confs[k + 1]
    size = 1 + max(abs(float(v)) for v in x[:10])
    return abs(C - nxt["C"]) <= 1e-6 * size and abs(Q - nxt["Q"]) <= 1e-6 * size


def _stephenson_float_motion(problem, x, name, nums, uE, uF, exact) -> tuple[str, dict]:
    """The driver range from the float candidate's own configurations at the points: the longest run of
    consecutive points that its float continuation passes in order (``_one_branch``)."""
    from . import stephenson as st

    confs = [st.configuration(x, k) for k in range(problem.npoints)]
    A = confs[0]["A"]
    r0 = confs[0]["B"] - A
    rel = [cmath.phase(r0) + cmath.phase((cf["B"] - A) / r0) for cf in confs]
    for k in range(1, len(rel)):    # unwrapped along the precision points (as for Watt-I2 below)
        while rel[k] - rel[k - 1] > math.pi:
            rel[k] -= 2 * math.pi
        while rel[k] - rel[k - 1] < -math.pi:
            rel[k] += 2 * math.pi
    lo, hi = _one_branch(rel, [_moves_on(x, confs, k, rel) for k in range(len(rel) - 1)])
    run = [k for k in range(lo, hi + 1)]
    first = confs[min(run, key=lambda k: rel[k])]
    rel = [rel[k] for k in run]
    about = {"numbers": "the float candidate to 15 significant digits" if not exact else
             "the exact Dijksman member next to the float candidate", "exact": exact, "points_passed": run,
             "why": "the crank angles of the precision points " + _spans(run) + ", the longest run of consecutive "
                    "points that the float candidate's continuation passes in order (one assembly, no dead point)"}
    return _stephenson_lines(problem, name, nums, uE, uF, exact, (min(rel), max(rel)),
                             {j: first[j] for j in ("B", "C", "Q")}, about)


def _stephenson_lines(problem, name, nums, uE, uF, exact, crank, near, about) -> tuple[str, dict]:
    fmt = _q if exact else _dec
    hint = _hint if exact else _dec      # the exact member's near positions: 6 decimals (float sweep, libm)
    rng = [_angle(crank[0], False), _angle(crank[1], True)]
    about = dict(about, driver_range=[r.strip('"') for r in rng])
    return "\n".join([
        *(_header(problem, name, "Stephenson-I six-bar") if not exact else _header(
            problem, name, "Stephenson-I six-bar", "the exact Dijksman linkage (Luo & Dai case (e)) next to the "
            "float candidate: a, b, c, d rounded to 1e-12, the rest from Dijksman's formulas")),
        *textwrap.wrap(f"Driver range: {about['why']}.", 108, initial_indent="# ", subsequent_indent="# "),
        "[joints]",
        f"A = {{ fixed = [\"0\", {nums['yA']}] }}", f"D = {{ fixed = [{nums['xD']}, {nums['yD']}] }}",
        *[f"{j} = {{ near = [{hint(near[j].real)}, {hint(near[j].imag)}] }}" for j in ("B", "C", "Q")], "",
        "[bars]",
        f'"A-B" = {nums["a"]}', f'"B-C" = {nums["b"]}', f'"D-C" = {nums["c"]}',
        f'"E-Q" = {nums["f"]}', f'"F-Q" = {nums["g"]}', "",
        "[attached]",
        f'E = {{ on = "A-B", u = {fmt(uE)}, v = "0" }}', f'F = {{ on = "D-C", u = {fmt(uF)}, v = "0" }}', "",
        "[driver]", 'crank = "A-B"', f"range = [{rng[0]}, {rng[1]}]", "",
        *_claim(problem, "Q", exact), ""]), about


def watt_text(problem, x: np.ndarray, name: str) -> str:
    """A Watt-I2 of ``watt.py`` (Luo & Dai, Fig. 3): ground pivots G1, G3; the crank G1-J12 (link 1); link 2
    the bar J12-J23 with J25 attached; link 3 the bar G3-J23 with J37 attached; link 7 the bar J37-J75;
    link 5 the bar J25-J75 with the coupler point Q attached (Z5 from J25, Z8 from J75). Free joints
    J12, J23, J75 (2·3 − 5 bars = 1 degree of freedom). Driver range: the crank angles at the precision
    points (Δθ1 unwrapped from the first point)."""
    from . import watt as wt

    Z = wt.zs(x)
    for what, z in (("Z2 (bar J12-J23)", Z[2]), ("Z3 (bar G3-J23)", Z[3]), ("Z5 - Z8 (bar J25-J75)", Z[5] - Z[8]),
                    ("Z1 (the crank)", Z[1]), ("Z7 (bar J37-J75)", Z[7])):
        if not abs(z) > 0:
            raise ValueError(f"no linkage file: {what} has length 0")
    g = wt.joints(x, problem.points[0])
    base = cmath.phase(Z[1])
    rel = [base]
    for k in range(1, problem.npoints):
        r1 = complex(*x[14 + 10 * (k - 1):16 + 10 * (k - 1)])
        rel.append(base + cmath.phase(r1))
    # unwrap along the precision points (consecutive points are less than a half turn apart of the crank)
    for k in range(1, len(rel)):
        while rel[k] - rel[k - 1] > math.pi:
            rel[k] -= 2 * math.pi
        while rel[k] - rel[k - 1] < -math.pi:
            rel[k] += 2 * math.pi
    k0 = int(np.argmin(rel))
    pos = _watt_pose(x, g, k0)
    w25, w37, wq = (Z[2] + Z[4]) / Z[2], Z[6] / Z[3], Z[5] / (Z[5] - Z[8])
    return "\n".join([
        *_header(problem, name, "Watt-I2 six-bar"),
        "[joints]",
        f"G1 = {{ fixed = [{_dec(g['G1'].real)}, {_dec(g['G1'].imag)}] }}",
        f"G3 = {{ fixed = [{_dec(g['G3'].real)}, {_dec(g['G3'].imag)}] }}",
        *[f"{j} = {{ near = [{_dec(pos[j].real)}, {_dec(pos[j].imag)}] }}" for j in ("J12", "J23", "J75")], "",
        "[bars]",
        f'"G1-J12" = {_dec(abs(Z[1]))}', f'"J12-J23" = {_dec(abs(Z[2]))}', f'"G3-J23" = {_dec(abs(Z[3]))}',
        f'"J37-J75" = {_dec(abs(Z[7]))}', f'"J25-J75" = {_dec(abs(Z[5] - Z[8]))}', "",
        "[attached]",
        f'J25 = {{ on = "J12-J23", u = {_dec(w25.real)}, v = {_dec(w25.imag)} }}',
        f'J37 = {{ on = "G3-J23", u = {_dec(w37.real)}, v = {_dec(w37.imag)} }}',
        f'Q = {{ on = "J25-J75", u = {_dec(wq.real)}, v = {_dec(wq.imag)} }}', "",
        "[driver]", 'crank = "G1-J12"', f"range = [{_angle(min(rel), False)}, {_angle(max(rel), True)}]", "",
        *_claim(problem, "Q"), ""])


def _watt_pose(x: np.ndarray, g: dict, k: int) -> dict[str, complex]:
    """The joints of a Watt-I2 solution vector at precision point k (pose 0: ``g``)."""
    from . import watt as wt

    if k == 0:
        return g
    Z = wt.zs(x)
    base = 14 + 10 * (k - 1)
    r = {rot: complex(x[base + 2 * i], x[base + 2 * i + 1]) for i, rot in enumerate(wt.ROTATIONS)}
    J12 = g["G1"] + Z[1] * r[1]
    J23 = J12 + Z[2] * r[2]
    J37 = g["G3"] + Z[6] * r[3]
    return {"J12": J12, "J23": J23, "J25": J23 + Z[4] * r[2], "J37": J37, "J75": J37 + Z[7] * r[7]}


def linkage_design(problem, x: np.ndarray, name: str) -> tuple[str, dict]:
    """The design file of solution ``x`` and what it holds: ``numbers`` (what was written: the exact
    Dijksman member, or the float candidate to 15 digits), ``exact``, ``driver_range`` (as written),
    ``points_passed`` (the precision points one motion over that range passes, as far as known) and
    ``why`` (how the range was chosen). ValueError when a bar of it has length 0."""
    if getattr(problem, "kind", "four-bar") == "stephenson-i":
        return _stephenson(problem, x, name)
    text = linkage_text(problem, x, name)
    rng = next(line for line in text.splitlines() if line.startswith("range = ["))
    lo, hi = (v.strip(' "') for v in rng[len("range = ["):-1].split(","))
    return text, {"numbers": "the certified candidate to 15 significant digits (a design within ~1e-14 of the "
                             "exact one)", "exact": False, "driver_range": [lo, hi], "points_passed": None,
                  "why": "the smallest to the largest crank angle of the precision points (not checked to be "
                         "one motion)"}


def linkage_text(problem, x: np.ndarray, name: str) -> str:
    """The design file of solution ``x`` of a four-bar or Watt-I2 ``problem`` (ValueError when a bar of it
    has length 0); a Stephenson-I goes through :func:`linkage_design`."""
    if getattr(problem, "kind", "four-bar") == "watt-i2":
        return watt_text(problem, x, name)
    pts = problem.points
    g = fb.pose0(x, pts[0])
    A0, B0 = g["A0"], g["B0"]
    r0 = g["A"] - A0
    base = cmath.phase(r0)
    rel = []
    for j in range(problem.npoints):
        jt = fb.joints_at(x, pts, j)
        rel.append(base + cmath.phase((jt["A"] - A0) / r0))
    lo, hi = min(rel), max(rel)
    first = fb.joints_at(x, pts, int(np.argmin(rel)))
    w = (g["P"] - g["A"]) / (g["B"] - g["A"])
    lens = fb.lengths(x, pts[0])
    return "\n".join([
        *_header(problem, name, "four-bar"),
        "[joints]",
        f"A0 = {{ fixed = [{_dec(A0.real)}, {_dec(A0.imag)}] }}",
        f"B0 = {{ fixed = [{_dec(B0.real)}, {_dec(B0.imag)}] }}",
        f"A = {{ near = [{_dec(first['A'].real)}, {_dec(first['A'].imag)}] }}",
        f"B = {{ near = [{_dec(first['B'].real)}, {_dec(first['B'].imag)}] }}", "",
        "[bars]",
        f'"A0-A" = {_dec(lens["crank"])}', f'"A-B" = {_dec(lens["coupler"])}', f'"B0-B" = {_dec(lens["rocker"])}', "",
        "[attached]",
        f'P = {{ on = "A-B", u = {_dec(w.real)}, v = {_dec(w.imag)} }}', "",
        "[driver]", 'crank = "A0-A"', f"range = [{_angle(lo, False)}, {_angle(hi, True)}]", "",
        *_claim(problem, "P"), ""])


def write_linkage_file(problem, x: np.ndarray, path: str | Path, name: str) -> Path:
    return write_linkage(problem, x, path, name)[0]


def write_linkage(problem, x: np.ndarray, path: str | Path, name: str) -> tuple[Path, dict]:
    """Write the design file of ``x`` atomically; its path and ``about`` (``linkage_design``)."""
    path = Path(path)
    text, about = linkage_design(problem, x, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path, about


# one continuous motion of an exact Dijksman member through the precision points --------------------------
MOTION_SAMPLES = 8192     # crank samples per turn of the float sweep (a hint for the driver range)
MOTION_PAD = 16           # samples added at both ends of the shortest interval (so the ends pass the points)


def _meet_all(P: np.ndarray, r: float, R: np.ndarray | complex, s: float, branch: int):
    """Both circle intersections of (P, r) and (R, s) for arrays of centres: the one on side ``branch`` of
    P → R, and the discriminant (> 0: two intersections; the side is continuous while it stays > 0)."""
    d = np.abs(R - P)
    along = (r * r - s * s + d * d) / (2 * d)
    disc = r * r - along * along
    u = (R - P) / d
    return P + u * (along + branch * 1j * np.sqrt(np.maximum(disc, 0.0))), disc


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The maximal runs lo..hi (inclusive) of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    return [(int(lo), int(hi) - 1) for lo, hi in zip(edges[::2], edges[1::2])]


def _shortest_window(qx: np.ndarray, low: float, high: float) -> tuple[int, int] | None:
    """The shortest index window i..j with min qx[i..j] <= low and max qx[i..j] >= high (a continuous
    motion through those samples passes every x between low and high), or None."""
    best, last_low, last_high = None, None, None
    for i, v in enumerate(qx):
        if v <= low:
            last_low = i
        if v >= high:
            last_high = i
        if last_low is not None and last_high is not None:
            w = (min(last_low, last_high), i)
            if best is None or w[1] - w[0] < best[1] - best[0]:
                best = w
    return best


def dijksman_motion(problem, member: dict[str, Fraction]) -> dict | None:
    """The crank interval of ONE continuous motion (one assembly of the four-bar A-B-C-D and of the dyad
    E-Q-F, no dead point inside) of the exact Dijksman ``member`` on which its tracer Q stays on the
    points' line and passes as many precision points as one motion can (all of them when it can), the
    shortest such interval; and the joints B, C, Q at its first angle (the linkage file's ``near``
    hints). A float sweep of the crank circle (``MOTION_SAMPLES`` per turn, two turns so that an interval
    may cross θ = ±π): a hint for the driver range only. The decider then proves or refutes the line claim
    over the range written; that the motion passes the points (the tracer's x at the range's ends beyond
    the extreme points, by continuity) is this sweep's float measurement, recorded as such."""
    line = collinear_line(problem.points_exact)
    if line is None or line[0] != 0:
        return None
    y0 = float(-line[2] / line[1])
    a, b, c, f, g = (abs(float(member[k])) for k in ("a", "b", "c", "f", "g"))
    uE = float((member["a"] + member["e"]) / member["a"])
    uF = float((member["c"] + member["h"]) / member["c"])
    A, D = complex(0.0, float(member["yA"])), complex(float(member["xD"]), float(member["yD"]))
    size = 1 + max(abs(float(v)) for v in member.values())
    xs = np.array([float(x) for x, _ in problem.points_exact])
    t = -math.pi + 2 * math.pi * np.arange(2 * MOTION_SAMPLES) / MOTION_SAMPLES
    B = A + a * np.exp(1j * t)
    best = None
    for bc in (1, -1):
        C, disc1 = _meet_all(B, b, D, c, bc)
        E, F = A + uE * (B - A), D + uF * (C - D)
        for bq in (1, -1):
            Q, disc2 = _meet_all(E, f, F, g, bq)
            ok = (disc1 > 0) & (disc2 > 0) & (np.abs(Q.imag - y0) <= 1e-9 * size)
            for lo, hi in _runs(ok):
                if hi - lo >= MOTION_SAMPLES:        # a whole turn: the motion is periodic, one turn is enough
                    hi = lo + MOTION_SAMPLES - 1
                qx = Q.real[lo:hi + 1]
                inside = np.flatnonzero((xs >= qx.min()) & (xs <= qx.max()))
                if inside.size == 0:
                    continue
                w = _shortest_window(qx, xs[inside].min(), xs[inside].max())
                if w is None:
                    continue
                pad = max(MOTION_PAD, (w[1] - w[0]) // 50)   # beyond the extreme points, inside the stretch
                i, j = max(lo, lo + w[0] - pad), min(hi, lo + w[1] + pad)
                rank = (inside.size, -(j - i))
                if best is None or rank > best[0]:
                    span = Q.real[i + 1:j]          # the extremes along the line strictly inside
                    far = [float(t[i + 1 + int(np.argmin(span))]), float(t[i + 1 + int(np.argmax(span))])]
                    best = (rank, inside, i, j, B[i], C[i], Q[i], far)
    if best is None:
        return None
    _, inside, i, j, Bi, Ci, Qi, far = best
    return {"range": (float(t[i]), float(t[j])), "near": {"B": complex(Bi), "C": complex(Ci), "Q": complex(Qi)},
            "covered": [int(k) for k in inside], "all": inside.size == len(xs), "witnesses": far}


def decide_linkage_file(path: str | Path, seconds: float = 20.0, certificate: str | Path | None = None) -> dict:
    """The straight-line decider (verify/linkages/) on a written linkage file: its verdict and reason; with
    ``certificate`` (a path), the decider's certificate is written there (sealed) and its path recorded
    (``certificate``: None when the decider gave none, e.g. UNDECIDED without a partial result)."""
    from kinecert.certificates.canonical import write_certificate
    from kinecert.verify.designfile import load_design
    from kinecert.verify.errors import InputError
    from kinecert.verify.linkages.check import decide_linkage_claim
    from kinecert.verify.linkages.model import parse_linkage
    from kinecert.verify.verdicts import Options

    try:
        design = load_design(path, {"kinecert.linkage/1": parse_linkage})
    except InputError as exc:
        return {"verdict": "UNDECIDED", "reason": f"the linkage file does not load: {exc}", "certificate": None}
    try:
        result = decide_linkage_claim(design, design.claims[0], Options(seconds=seconds))
    except Exception as exc:   # a bug in the decider must not stop a campaign: recorded, never a verdict
        return {"verdict": "UNDECIDED", "certificate": None,
                "reason": f"internal error in the linkage decider ({type(exc).__name__}: {exc})"}
    out = {"verdict": str(result.verdict.value if hasattr(result.verdict, "value") else result.verdict),
           "reason": result.reason, "certificate": None}
    if certificate is not None and result.certificate is not None:
        certificate = Path(certificate)
        certificate.parent.mkdir(parents=True, exist_ok=True)
        write_certificate(result.certificate, certificate)
        out["certificate"] = str(certificate)
    return out
