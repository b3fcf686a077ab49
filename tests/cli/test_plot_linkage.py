"""``kinecert plot`` for linkages (kinecert/plots/linkages.py): the PNG, bad input, a dead centre, and the
certified enclosures drawn (containment of 50-digit reference positions, and tightness)."""

from __future__ import annotations

import decimal
import subprocess
import sys
import tomllib
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np
import pytest
from kinecert.verify.linkages.model import parse_linkage
from PIL import Image

from kinecert.plots.linkages import linkage_plot_data, plot_linkage

ROOT = Path(__file__).resolve().parents[2]

from linkage_texts import PEAUCELLIER  # noqa: E402  (tests/ is on sys.path)

# Chebyshev's four-bar driven by its rocker D-C: O-B-C fold flat (a dead centre) at φ* = acos(-4/5),
# where |OC| = 3/2 = |BC| - |OB|, inside the driver range [3/2, 13/5]. The claim has no line.
ROCKER = """
format = "kinecert.linkage/1"
name = "Chebyshev four-bar driven by its rocker"

[joints]
O = { fixed = [0, 0] }
D = { fixed = [2, 0] }
B = { near = [0.9487, 0.3162] }
C = { near = [2.1768, 2.4937] }

[bars]
"O-B" = 1
"B-C" = 2.5
"D-C" = 2.5

[attached]
P = { on = "B-C", u = "1/2", v = 0 }

[driver]
crank = "D-C"
range = ["3/2", "13/5"]

[[claims]]
kind = "straight-line"
tracer = "P"
tolerance = "1/100"
expect = "REFUTED"
"""


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "kinecert", *map(str, args)], check=False, cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def parsed(text: str):
    return parse_linkage(tomllib.loads(text, parse_float=decimal.Decimal), "test.toml")[1]


def assert_png(path: Path) -> None:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as img:
        img.load()
        assert img.width >= 400 and img.height >= 400
        colours = img.convert("RGB").getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 50   # a drawing, not a blank canvas
    assert path.stat().st_size > 20_000


@pytest.fixture(scope="module")
def peaucellier():
    return linkage_plot_data(parsed(PEAUCELLIER))


@pytest.fixture(scope="module")
def rocker():
    return linkage_plot_data(parsed(ROCKER))


def _peaucellier_reference(theta: mpmath.mpf) -> tuple[mpmath.mpf, mpmath.mpf]:
    """P = A + B − C at 50 digits, A and B the two intersections of |X| = 3 and |X − C| = 3/2."""
    with mpmath.workdps(50):
        c = mpmath.matrix([1 + mpmath.cos(theta), mpmath.sin(theta)])
        d = mpmath.norm(c)
        a = (9 - mpmath.mpf(9) / 4 + d * d) / (2 * d)
        h = mpmath.sqrt(9 - a * a)
        e = c / d
        mid = a * e
        A = mid + h * mpmath.matrix([-e[1], e[0]])
        B = mid - h * mpmath.matrix([-e[1], e[0]])
        P = A + B - c
        return P[0], P[1]


def _covering(enclosures, tau: mpmath.mpf) -> list[int]:
    """Indices of the enclosures whose exact τ interval holds tau."""
    out = []
    for k, e in enumerate(enclosures):
        lo = mpmath.mpf(int(e.t_lo.p)) / int(e.t_lo.q)
        hi = mpmath.mpf(int(e.t_hi.p)) / int(e.t_hi.q)
        if lo <= tau <= hi:
            out.append(k)
    return out


# the command line ---------------------------------------------------------------------------------
def test_plot_writes_a_png(tmp_path):
    (tmp_path / "peaucellier.toml").write_text(PEAUCELLIER)
    proc = run("plot", "peaucellier.toml", "-o", "out.png", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert_png(tmp_path / "out.png")
    assert "complete" in proc.stdout


def test_bad_bar_length_exits_2_naming_the_field_and_writes_nothing(tmp_path):
    (tmp_path / "bad.toml").write_text(PEAUCELLIER.replace('"O-A" = 3', '"O-A" = -3'))
    proc = run("plot", "bad.toml", "-o", "out.png", cwd=tmp_path)
    assert proc.returncode == 2
    assert "bad.toml" in proc.stderr and "bars.O-A" in proc.stderr and "-3" in proc.stderr
    assert not (tmp_path / "out.png").exists()


def test_unassemblable_exits_2_naming_the_joint_and_writes_nothing(tmp_path):
    # near positions only choose among the certified assemblies; A's and B's at one point choose none
    (tmp_path / "far.toml").write_text(PEAUCELLIER.replace("A  = { near = [2.94, 0.58] }", "A  = { near = [2.6, -0.7] }")
                                       .replace("B  = { near = [2.31, -1.92] }", "B  = { near = [2.6, -0.7] }"))
    proc = run("plot", "far.toml", "-o", "out.png", cwd=tmp_path)
    assert proc.returncode == 2
    assert "far.toml" in proc.stderr and "joints: the near positions do not choose an assembly" in proc.stderr
    assert not (tmp_path / "out.png").exists()


def test_dead_centre_range_still_plots(tmp_path):
    (tmp_path / "rocker.toml").write_text(ROCKER)
    proc = run("plot", "rocker.toml", "-o", "rocker.png", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert_png(tmp_path / "rocker.png")
    assert "% of the driver range" in proc.stdout and "complete" not in proc.stdout


# what the plot shows ------------------------------------------------------------------------------
def test_peaucellier_is_certified_over_the_whole_range(peaucellier):
    data = peaucellier
    assert data.complete and data.fraction == 1.0
    assert data.sampled.all() and data.certified.all()
    assert len(data.enclosures["P"]) >= len(data.branch.pieces) > 0


@pytest.mark.parametrize("theta", ["-1/2", "-0.3", "0", "1/7", "0.41", "1/2"])
def test_enclosures_contain_the_reference_tracer(peaucellier, theta):
    """Every piece whose τ interval holds tan(θ/2) encloses the 50-digit position of P at θ."""
    with mpmath.workdps(50):
        q = Fraction(theta)
        th = mpmath.mpf(q.numerator) / q.denominator
        x, y = _peaucellier_reference(th)
        assert abs(x - mpmath.mpf(27) / 8) < mpmath.mpf(10) ** -40   # the reference is right
        covering = _covering(peaucellier.enclosures["P"], mpmath.tan(th / 2))
        assert covering
        for k in covering:
            e = peaucellier.enclosures["P"][k]
            assert e.x[0] <= x <= e.x[1] and e.y[0] <= y <= e.y[1]


def test_enclosures_are_tight_and_distances_contain_zero(peaucellier):
    """x_P = 27/8 on the whole branch: each distance enclosure holds 0, and the rectangles are narrow
    across the line (the centred Krawczyk contraction; the piece boxes alone are ~0.1 wide)."""
    widths = np.array([e.x[1] - e.x[0] for e in peaucellier.enclosures["P"]])
    assert np.median(widths) < 0.01 and widths.max() < 0.05
    (claim,) = peaucellier.claims
    assert claim.exact and claim.line == (1.0, 0.0, -3.375)
    for _, _, lo, hi in claim.distance_enclosures:
        assert lo <= 0 <= hi and hi - lo < 0.05
    assert np.nanmax(np.abs(claim.distance)) < 1e-9   # float samples on the line (hints)


def test_samples_lie_in_their_enclosures(peaucellier):
    data = peaucellier
    encl = data.enclosures["P"]
    his = [float(e.t_hi) for e in encl]
    for tau, (x, y) in zip(data.tau, data.positions["P"]):
        e = encl[min(np.searchsorted(his, tau), len(encl) - 1)]
        slack = 1e-12
        assert e.x[0] - slack <= x <= e.x[1] + slack and e.y[0] - slack <= y <= e.y[1] + slack


def test_dead_centre_stops_before_the_singularity(rocker):
    """The certified branch never steps over φ* = acos(-4/5); it gets close to it."""
    data = rocker
    phi = float(mpmath.acos(mpmath.mpf(-4) / 5))
    assert not data.complete and data.branch.singularity is not None
    assert data.theta_reached <= phi and data.theta_reached > phi - 1e-3
    assert 0.9 <= data.fraction <= (phi - 1.5) / 1.1
    assert data.certified.any() and not data.sampled[data.theta > phi].any()   # no real pose beyond


def test_least_squares_line_and_its_distance_enclosures(rocker):
    """A claim without a line gets a float fit; its distance enclosures contain the 50-digit distance."""
    (claim,) = rocker.claims
    assert not claim.exact
    a, b, c = claim.line
    enclosures = rocker.enclosures["P"]
    with mpmath.workdps(50):
        for phi in ("1.6", "2.0", "2.4"):
            ph = mpmath.mpf(phi)
            C = mpmath.matrix([2 + mpmath.mpf(5) / 2 * mpmath.cos(ph), mpmath.mpf(5) / 2 * mpmath.sin(ph)])
            d = mpmath.norm(C)
            u = (1 - mpmath.mpf(25) / 4 + d * d) / (2 * d)
            h = mpmath.sqrt(1 - u * u)
            e = C / d
            B = u * e + h * mpmath.matrix([e[1], -e[0]])   # the assembly mode of the near positions
            P = (B + C) / 2
            dist = (a * P[0] + b * P[1] + c) / mpmath.sqrt(mpmath.mpf(a) ** 2 + mpmath.mpf(b) ** 2)
            tau = mpmath.tan(ph / 2)
            covering = _covering(enclosures, tau)
            assert covering
            for k in covering:
                enc = enclosures[k]
                assert enc.x[0] <= P[0] <= enc.x[1] and enc.y[0] <= P[1] <= enc.y[1]
                _, _, lo, hi = claim.distance_enclosures[k]
                assert lo <= dist <= hi


def test_an_uncertified_branch_still_plots(tmp_path):
    """With no time for the branch, nothing is certified: the float curve is drawn as uncertified."""
    data = plot_linkage(parsed(PEAUCELLIER), tmp_path / "none.png", seconds=0)
    assert_png(tmp_path / "none.png")
    assert not data.branch.pieces and data.fraction == 0.0
    assert not data.certified.any() and data.sampled.sum() > 0.9 * len(data.sampled)
    assert data.enclosures["P"] == [] and data.claims[0].distance_enclosures == []


def test_degrees(tmp_path):
    text = PEAUCELLIER.replace('range = ["-1/2", "1/2"]', 'range = ["-30", "30"]\nunit = "deg"')
    data = plot_linkage(parsed(text), tmp_path / "deg.png")
    assert_png(tmp_path / "deg.png")
    assert data.complete and abs(data.theta[0] + 30) < 1e-9 and abs(data.theta[-1] - 30) < 1e-9
    encl = data.enclosures["P"]   # θ of the pieces in degrees (a float conversion, for drawing)
    assert abs(encl[0].theta[0] + 30) < 1e-6 and abs(encl[-1].theta[1] - 30) < 1e-6
    assert all(e.theta[0] < e.theta[1] for e in encl)
