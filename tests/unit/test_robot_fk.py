"""Robot forward kinematics (verify/robots/model.py, verify/robots/check.py): θ ranges placed 2π-periodically,
the scale normalisation, and the certificate's design block (the contract with the checker)."""

from __future__ import annotations

import copy
import tomllib
from collections import Counter
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest
from flint import arb, fmpq, fmpq_mpoly_ctx

from kinecert.certificates.canonical import parse_polynomial, parse_rational
from kinecert.verify.robots.check import FK_FORMULATION, decide_robot_claim
from kinecert.verify.designfile import Design
from kinecert.verify.errors import DesignError
from kinecert.verify.arith.precision import workprec
from kinecert.verify.robots.model import (
    arc_placement,
    certificate_design,
    forward_kinematics,
    normalising_scale,
    parse_robot,
)
from kinecert.verify.testing import assert_encloses, assert_tight
from kinecert.verify.verdicts import Options, Verdict

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "examples" / "robots"
FK = (ROBOTS / "3rpr-fk.toml").read_text()


def decide(text: str, path: str = "robot.toml"):
    doc = tomllib.loads(text)
    name, robot, claims = parse_robot(doc, path)
    design = Design(path, doc["format"], name, robot, claims, "0" * 64)
    return design, [decide_robot_claim(design, c, Options(seconds=30)) for c in claims]


def with_theta(lo: str, hi: str, text: str = FK) -> str:
    assert 'theta = "all"' in text
    return text.replace('theta = "all"', f'theta = ["{lo}", "{hi}"]')


def reference_poses():
    """The two poses of 3rpr-fk.toml at 40 digits: (5, 5, 0) and about (3.3697, 6.2165, -0.8068)."""
    with mpmath.workdps(40):
        def equations(x, y, t):
            c, s = mpmath.cos(t), mpmath.sin(t)
            return [x**2 + y**2 - 50, (x + 4*c - 10)**2 + (y + 4*s)**2 - 26,
                    (x + 2*c - 2*s - 3)**2 + (y + 2*s + 2*c - 10)**2 - 25]
        x, y, t = mpmath.findroot(equations, (3.37, 6.2, -0.8))
        return [(mpmath.mpf(5), mpmath.mpf(5), mpmath.mpf(0)), (+x, +y, +t)]


def pose_encloses(pose: dict, x, y, theta) -> bool:
    try:
        for key, value in zip("x y theta".split(), (x, y, theta)):
            assert_encloses((pose[key]["lo"], pose[key]["hi"]), value)
    except AssertionError:
        return False
    return True


# θ ranges outside (-π, π] (issue 8) ---------------------------------------------------------------
@pytest.mark.parametrize("lo, hi, turns", [("5.383", "6.383", 1), ("-7.2", "-6.2", -1)])
def test_theta_range_shifted_by_whole_turns_counts_both_poses(lo, hi, turns):
    """[-0.9, 0.1] + 2πk holds both poses (θ = 0 and θ ≈ -0.8068): count 2, PROVED, θ in the window."""
    _, (result,) = decide(with_theta(lo, hi))
    assert result.verdict is Verdict.PROVED, result.reason
    assert result.figures["count"] == 2 and result.figures["outside_theta"] == 0
    with mpmath.workdps(40):
        shift = 2 * mpmath.pi * turns
        for x, y, t in reference_poses():
            assert any(pose_encloses(p, x, y, t + shift) for p in result.figures["fk_solutions"])
    for p in result.figures["fk_solutions"]:
        assert Fraction(lo) <= Fraction(p["theta"]["lo"]) and Fraction(p["theta"]["hi"]) <= Fraction(hi)
    claim = result.certificate["claim"]
    assert claim == {"kind": "forward-kinematics", "count": 2}
    assert [Fraction(t) for t in result.certificate["design"]["workspace"]["theta"]] == [Fraction(lo), Fraction(hi)]


def test_theta_range_selects_one_pose_and_refutes_the_wrong_count():
    """[-1, -1/2] + 2π holds only θ ≈ -0.8068: the file's count 2 is REFUTED with a certificate."""
    _, (result,) = decide(with_theta("5.28", "5.78"))
    assert result.verdict is Verdict.REFUTED
    assert result.figures["count"] == 1 and result.figures["outside_theta"] == 1
    assert result.certificate["claim"] == {"kind": "forward-kinematics", "count": 2}
    assert result.certificate["verdict"] == "REFUTED"


def test_a_root_on_the_end_of_the_theta_range_is_undecided():
    """θ = 0 is a pose: the range [0, 1/2] cannot place it inside or outside, so no verdict."""
    _, (result,) = decide(with_theta("0", "1/2"))
    assert result.verdict is Verdict.UNDECIDED and result.certificate is None
    assert "cannot be placed" in result.reason and "θ range" in result.reason


def test_theta_width_refusal_is_exact():
    """Shorter than 2π = 6.28318530717958...: accepted however close; 2π or more: refused."""
    parse_robot(tomllib.loads(with_theta("0", "6.283185307179586")), "ok.toml")
    for hi in ("6.2831853071795865", "7"):
        with pytest.raises(DesignError) as err:
            parse_robot(tomllib.loads(with_theta("0", hi)), "bad.toml")
        assert err.value.field == "workspace.theta"


def test_arc_placement_is_periodic_and_honest():
    with workprec(128):
        one, zero = arb(1), arb(0)
        q = lambda a, b: (Fraction(a), Fraction(b))  # noqa: E731
        where, theta = arc_placement(q(-1, 1), one, zero)
        assert where == 1 and theta.contains(0)
        where, theta = arc_placement(q(6, 7), one, zero)  # the window holds 2π
        assert where == 1 and theta.contains(2 * arb.pi()) and theta > 6
        where, theta = arc_placement(q(-7, -6), one, zero)
        assert where == 1 and theta.contains(-2 * arb.pi())
        assert arc_placement(q(1, 2), one, zero) == (-1, None)
        assert arc_placement(q(0, 1), one, zero) == (0, None)  # on the end of the range
        assert arc_placement(q(0, 1), one, zero + arb("0 +/- 1e-30")) == (0, None)
        # all angles: θ = π is enclosed tightly although atan2 is cut there
        where, theta = arc_placement(None, -one, arb("0 +/- 1e-30"))
        assert where == 1 and theta.contains(arb.pi()) and theta.rad() < 1e-25


# the scale normalisation ---------------------------------------------------------------------
def test_normalising_scale_is_the_power_of_two_above_the_size():
    _, robot, _ = parse_robot(tomllib.loads(FK), "fk.toml")
    assert robot.size() == 10
    assert normalising_scale(robot) == 16
    fk = forward_kinematics(robot, 16)
    assert fk.scale == 16 and fk.domain.intervals()[0] == (fmpq(-5, 4), fmpq(5, 4))
    assert fk.domain.intervals()[2] == (fmpq(-9, 8), fmpq(9, 8))  # the whole circle, always


def test_fk_solutions_are_in_the_design_units():
    _, (result,) = decide(FK)
    assert result.verdict is Verdict.PROVED and result.figures["scale"] == "16"
    for x, y, t in reference_poses():
        assert any(pose_encloses(p, x, y, t) for p in result.figures["fk_solutions"])
    for p in result.figures["fk_solutions"]:
        for key in ("x", "y", "theta"):
            assert_tight((p[key]["lo"], p[key]["hi"]), Fraction(1, 10 ** 12))


# the certificate's design block: the contract with the checker -------------------------------------
def rebuilt_equations(design: dict, variables: list[str]) -> list:
    """The spec's system from the design block alone, reduced modulo r_m² = m, in ``variables``."""
    radicals = design["radicals"]
    names = list(radicals)
    ctx = fmpq_mpoly_ctx.get(tuple(variables), "lex")
    gens = ctx.gens()
    x, y, c, s = gens[:4]
    inv = 1 / parse_rational(design["scale"])

    pad = (0,) * (len(variables) - 4 - len(names))   # the leg-vector unknowns of the lifted formulation

    def number(text: str):
        terms = parse_polynomial(text, names)
        lifted = ctx.from_dict({(0, 0, 0, 0) + tuple(e) + pad: fmpq(q.numerator, q.denominator)
                                for e, q in terms.items()})
        return lifted * fmpq(inv.numerator, inv.denominator)

    equations = []
    for i, ((px, py), leg) in enumerate(zip(design["platform"], design["legs"])):
        qx, qy, bx, by = (number(t) for t in (px, py, *leg["base"]))
        l2 = number(leg["length_squared"]) * fmpq(inv.numerator, inv.denominator)
        ex = x + c * qx - s * qy - bx
        ey = y + s * qx + c * qy - by
        if design.get("formulation") == "lifted" and (px, py) != ("0", "0"):
            ax, ay = (gens[variables.index(f"e{i + 1}{axis}")] for axis in ("x", "y"))
            equations += [ax - ex, ay - ey, ax * ax + ay * ay - l2]
        else:
            equations.append(ex * ex + ey * ey - l2)
    equations.append(c * c + s * s - 1)
    equations += [gens[variables.index(name)] ** 2 - m for name, m in radicals.items()]
    return [reduce_radicals(eq, variables, radicals) for eq in equations]


def reduce_radicals(poly, variables: list[str], radicals: dict) -> tuple:
    """A normal form of ``poly`` up to a rational factor: r_m² - m itself, else ``poly`` modulo
    r_m² = m divided by its leading coefficient (hashable)."""
    ctx = poly.context()
    for name, m in radicals.items():
        r = ctx.gens()[variables.index(name)]
        if poly * poly.leading_coefficient() ** -1 == r ** 2 - m:
            return ("radical", m)
    out: dict = {}
    index = {variables.index(name): m for name, m in radicals.items()}
    for exps, coeff in poly.terms():
        exps = list(exps)
        for k, m in index.items():
            coeff *= fmpq(m) ** (exps[k] // 2)
            exps[k] %= 2
        out[tuple(exps)] = out.get(tuple(exps), fmpq(0)) + coeff
    out = {e: q for e, q in out.items() if q != 0}
    lead = out[max(out)]
    return tuple(sorted((e, q / lead) for e, q in out.items()))


def problem_equations(doc: dict) -> list:
    variables = doc["problem"]["variables"]
    ctx = fmpq_mpoly_ctx.get(tuple(variables), "lex")
    polys = []
    for text in doc["problem"]["equations"]:
        terms = parse_polynomial(text, variables)
        polys.append(ctx.from_dict({e: fmpq(q.numerator, q.denominator) for e, q in terms.items()}))
    return [reduce_radicals(p, variables, doc["design"]["radicals"]) for p in polys]


def check_design_contract(doc: dict) -> None:
    """The spec's shape of ``design``, domain and claim, and rebuilt system == problem.equations."""
    design = doc["design"]
    assert set(design) - {"formulation"} == {"format", "name", "architecture", "radicals", "platform", "legs",
                                             "workspace", "unit", "scale"}
    lifted = design.get("formulation", "expanded") == "lifted"
    assert design["format"] == "kinecert.robot/1" and design["unit"] == "rad"
    assert design["architecture"] in ("3-RPR", "3-PRR")
    assert all(name == f"sqrt{m}" and isinstance(m, int) and m >= 2 for name, m in design["radicals"].items())
    assert len(design["platform"]) == 3 and all(len(p) == 2 for p in design["platform"])
    assert len(design["legs"]) == 3 and all(set(leg) == {"base", "length_squared"} for leg in design["legs"])
    ws = design["workspace"]
    assert set(ws) == {"x", "y", "theta"}
    scale = parse_rational(design["scale"])
    assert scale > 0
    variables = ["x", "y", "c", "s"] + list(design["radicals"])
    if lifted:
        variables += [f"e{i + 1}{axis}" for i, p in enumerate(design["platform"]) if p != ["0", "0"]
                      for axis in ("x", "y")]
    assert doc["problem"]["variables"] == variables
    assert Counter(problem_equations(doc)) == Counter(rebuilt_equations(design, variables))
    domain = [[parse_rational(t) for t in pair] for pair in doc["data"]["domain"]]
    assert domain[0] == [parse_rational(v) / scale for v in ws["x"]]
    assert domain[1] == [parse_rational(v) / scale for v in ws["y"]]
    assert all(lo <= -1 and 1 <= hi for lo, hi in domain[2:4])
    for (lo, hi), m in zip(domain[4:], design["radicals"].values()):
        assert 0 < lo and lo * lo < m < hi * hi
    for (lo, hi), name in zip(domain[4 + len(design["radicals"]):], variables[4 + len(design["radicals"]):]):
        leg = design["legs"][int(name[1]) - 1]
        if not design["radicals"]:   # |e_i| = l_i / L: each component's range holds it strictly inside
            l2 = parse_rational(leg["length_squared"]) / scale ** 2
            assert lo < 0 < hi and lo * lo > l2 and hi * hi > l2
    assert doc["claim"]["kind"] == "forward-kinematics" and set(doc["claim"]) == {"kind", "count"}
    assert doc["provenance"]["source"]["file"] and isinstance(doc["provenance"]["source"]["claim"], int)


@pytest.mark.parametrize("name", ["3rpr-fk", "3rpr-symmetric", "3rpr-fk-miscounted"])
def test_certificate_design_block_rebuilds_the_problem(name):
    path = f"examples/robots/{name}.toml"
    design, (result,) = decide((ROBOTS / f"{name}.toml").read_text(), path)
    doc = result.certificate
    check_design_contract(doc)
    assert doc["claim"]["count"] == design.claims[0].fields["count"]
    assert doc["verdict"] == ("PROVED" if result.figures["count"] == doc["claim"]["count"] else "REFUTED")
    assert doc["provenance"]["source"] == {"file": path, "claim": 0}
    assert doc["design"] == certificate_design(design.model, normalising_scale(design.model), FK_FORMULATION)


def test_design_texts_are_exact():
    text = (ROBOTS / "3rpr-symmetric.toml").read_text()
    _, robot, _ = parse_robot(tomllib.loads(text), "sym.toml")
    design = certificate_design(robot, 16)
    assert design["radicals"] == {"sqrt3": 3}
    assert design["platform"][0] == ["-1", "sqrt3"]
    assert design["legs"][1] == {"base": ["-5*sqrt3", "-5"], "length_squared": "81"}
    assert design["workspace"] == {"x": ["-20", "20"], "y": ["-20", "20"], "theta": "all"}
    assert design["scale"] == "16"
    _, fk_robot, _ = parse_robot(tomllib.loads(FK), "fk.toml")
    assert [leg["length_squared"] for leg in certificate_design(fk_robot, 1)["legs"]] == ["50", "26", "25"]


@pytest.fixture(scope="module")
def fk_certificate():
    return decide(FK, "examples/robots/3rpr-fk.toml")[1][0].certificate


@pytest.mark.parametrize("edit", [
    lambda d: d["legs"][0].update(length="7"),
    lambda d: d["platform"][2].__setitem__(1, "3"),
    lambda d: d.update(scale="8"),
    lambda d: d["legs"][1]["base"].__setitem__(0, "21/2"),   # (the lifted 3rpr-fk system has no radicals)
])
def test_the_contract_comparison_notices_a_changed_design(fk_certificate, edit):
    doc = copy.deepcopy(fk_certificate)
    check_design_contract(doc)
    edit(doc["design"])
    with pytest.raises(AssertionError):
        check_design_contract(doc)


def test_a_leg_length_with_two_radicals_is_modelled_and_its_certificate_checks(tmp_path):
    """(√2 + √3)² = 5 + 2√6: the model adjoins √6 too; the design carries squared lengths."""
    from kinecert.certificates.canonical import seal
    from kinecert.certificates.check import check_document
    from kinecert.verify.robots.check import decide_robot_claim
    from kinecert.verify.designfile import Design
    from kinecert.verify.verdicts import Options

    doc = tomllib.loads(FK)
    doc["legs"][0]["length"] = "sqrt(2)+sqrt(3)"
    name, robot, claims = parse_robot(doc, "surd.toml")
    assert "sqrt6" in certificate_design(robot, 1)["radicals"]
    result = decide_robot_claim(Design("surd.toml", doc["format"], name, robot, claims, "0" * 64), claims[0],
                                Options(seconds=30))
    assert result.certificate is not None, result.reason
    report = check_document(seal(result.certificate))
    assert report.valid, report.reasons


# the lifted formulation (forward_kinematics(..., formulation="lifted")) ----------------------------
def _robot(name: str):
    return parse_robot(tomllib.loads((ROBOTS / name).read_text()), name)[1]


def test_lifted_system_is_the_expanded_one_with_the_leg_vectors_as_unknowns():
    """Exact: at a rational point (x, y, c, s) with the leg vectors e_i given by their linear equations,
    every linear equation vanishes and every leg quadratic equals the expanded leg equation."""
    robot = _robot("3rpr-six-poses.toml")
    scale = normalising_scale(robot)
    expanded = forward_kinematics(robot, scale)
    lifted = forward_kinematics(robot, scale, formulation="lifted")
    assert lifted.system.variables == ("x", "y", "c", "s", "e2x", "e2y", "e3x", "e3y")  # leg 1 at (0, 0)
    inv = 1 / scale
    pose = [Fraction(1, 3), Fraction(-2, 7), Fraction(3, 5), Fraction(4, 5)]
    point = list(pose)
    for (px, py), leg in list(zip(robot.platform, robot.legs))[1:]:
        px, py, bx, by = (v.as_rational() for v in (px, py, *leg.base))  # rational design data
        point += [pose[0] + pose[2] * px * inv - pose[3] * py * inv - bx * inv,
                  pose[1] + pose[3] * px * inv + pose[2] * py * inv - by * inv]
    got = [Fraction(int(v.p), int(v.q)) for v in lifted.system.evaluate_exact(point)]
    want = [Fraction(int(v.p), int(v.q)) for v in expanded.system.evaluate_exact(pose)]
    assert got[1:3] == [0, 0] and got[4:6] == [0, 0]
    assert [got[0], got[3], got[6], got[7]] == want


@pytest.mark.parametrize("name", ["3rpr-fk.toml", "3rpr-six-poses.toml"])
def test_lifted_roots_project_bijectively_onto_the_expanded_roots(name):
    from kinecert.verify.solve.branch_and_prune import solve_all
    robot = _robot(name)
    scale = normalising_scale(robot)
    expanded = forward_kinematics(robot, scale)
    lifted = forward_kinematics(robot, scale, formulation="lifted")
    a = solve_all(expanded.system, expanded.domain)
    b = solve_all(lifted.system, lifted.domain)
    assert a.complete and b.complete and a.count == b.count
    matches = [[k for k, e in enumerate(a.distinct_roots)
                if all(lo <= eh and el <= hi for lo, hi, el, eh in zip(r.enclosure.lo[:4], r.enclosure.hi[:4],
                                                                       e.enclosure.lo[:4], e.enclosure.hi[:4]))]
               for r in b.distinct_roots]
    assert sorted(m[0] for m in matches if len(m) == 1) == list(range(a.count))


def test_lifted_domain_holds_every_leg_vector_strictly_inside():
    from kinecert.verify.robots.model import leg_vector_bound
    robot = _robot("3rpr-fk.toml")
    scale = normalising_scale(robot)
    lifted = forward_kinematics(robot, scale, formulation="lifted")
    assert lifted.radicals == {}  # the lengths sqrt(50), sqrt(26) only enter squared
    for leg, (lo, hi) in zip(robot.legs[1:], lifted.domain.intervals()[4::2]):
        u = leg_vector_bound(leg.length, 1 / scale)
        assert (Fraction(int(hi.p), int(hi.q)), -Fraction(int(lo.p), int(lo.q))) == (u, u)
        l2 = (leg.length * leg.length).as_rational() / (scale * scale)   # (l/L)^2 < u^2 <= (l/L + 1/32)^2
        assert u * u > l2 and (u - Fraction(1, 32)) ** 2 <= l2
    with pytest.raises(ValueError, match="formulation"):
        forward_kinematics(robot, scale, formulation="factored")
