"""Planar linkages (verify/linkages/model.py): parsing and validation, the polynomial model, assembly, branch."""

from __future__ import annotations

import copy
import decimal
import math
import tomllib
from fractions import Fraction

import mpmath
import pytest
from flint import arb, fmpq
from kinecert.verify.arith.box import Box
from kinecert.verify.errors import DesignError, InputError
from kinecert.verify.solve.krawczyk import certify_root
from kinecert.verify.linkages.model import (
    TAU,
    assemble,
    branch,
    parse_linkage,
    point_arb,
    tau_interval,
    tracer_position,
)
from kinecert.verify.arith.precision import workprec

from linkage_texts import PEAUCELLIER  # noqa: E402  (tests/ is on sys.path)

# Chebyshev's four-bar: ground 2, crank 1, coupler 5/2, rocker 5/2; the tracer is the coupler's midpoint
CHEBYSHEV = """
format = "kinecert.linkage/1"
name = "Chebyshev"

[joints]
O = { fixed = [0, 0] }
D = { fixed = [2, 0] }
B = { near = [0.8776, 0.4794] }
C = { near = [2.391, 2.469] }

[bars]
"O-B" = 1
"B-C" = 2.5
"D-C" = 2.5

[attached]
P = { on = "B-C", u = "1/2", v = 0 }

[driver]
crank = "O-B"
range = ["1/2", "2"]

[[claims]]
kind = "straight-line"
tracer = "P"
line = [0, 1, "-1.5"]
tolerance = "1/100"
range = ["1", "3/2"]
"""


def load(text: str) -> dict:
    return tomllib.loads(text, parse_float=decimal.Decimal)


def parse(doc: dict):
    return parse_linkage(doc, "test.toml")


@pytest.fixture(scope="module")
def peaucellier():
    _, linkage, _ = parse(load(PEAUCELLIER))
    assembly = assemble(linkage)
    result = branch(linkage, assembly)
    return linkage, assembly, result


# parsing and the model ------------------------------------------------------------------------
def test_peaucellier_parses_and_assembles(peaucellier):
    linkage, assembly, _ = peaucellier
    assert linkage.dof() == 1 and assembly.dof == 1
    assert linkage.driver.pivot == "Q" and linkage.driver.point == "C"
    assert linkage.claims[0].tracer == "P" and linkage.claims[0].tolerance is None
    system = linkage.model.system
    assert system.is_square and system.parameters == (TAU,)
    assert system.variables == ("x_A", "y_A", "x_B", "y_B", "x_P", "y_P")  # C is the crank point
    assert assembly.moved[1] < 0.05 * linkage.size()
    x, _ = assembly.positions["P"]
    assert abs(x - 27 / 8) < 1e-9
    cx, cy = assembly.positions["C"]
    assert abs(cx - (1 + math.cos(-0.5))) < 1e-12 and abs(cy - math.sin(-0.5)) < 1e-12


def test_peaucellier_branch_is_complete(peaucellier):
    linkage, _, result = peaucellier
    lo, hi = linkage.driver.tau_range()
    assert result.complete and result.reason is None
    assert result.t0 == lo and result.t1 == hi


def test_tracer_stays_on_the_line(peaucellier):
    """Containment checks (numeric, not a proof): on piece boxes and at certified configurations."""
    linkage, _, result = peaucellier
    P = tracer_position(linkage, "P")
    assert P.k == 0  # P is a free joint: no (1 + tau^2) denominator
    system = linkage.model.system
    line = fmpq(27, 8)
    with workprec(53):
        for piece in result.pieces[:: max(1, len(result.pieces) // 5)]:
            tau = arb(piece.t_lo).union(arb(piece.t_hi))
            px, _ = point_arb(P, piece.box.to_arbs() + [tau])
            assert px.contains(line)
            t = (piece.t_lo + piece.t_hi) / 2
            root = certify_root(system, [float(v) for v in piece.box.midpoint()], Box((t,), (t,)))
            assert root.certified and piece.box.contains(root.enclosure)
            px, _ = point_arb(P, root.enclosure.to_arbs() + [arb(t)])
            dev = px - line
            assert dev > -1e-9 and dev < 1e-9


def test_crank_point_polynomial_has_the_half_angle_denominator(peaucellier):
    linkage, _, _ = peaucellier
    C = tracer_position(linkage, "C")
    assert C.k == 1
    t = fmpq(1, 3)
    with workprec(80):
        cx, cy = point_arb(C, [arb(0)] * 6 + [arb(t)])
        theta = 2 * arb(t).atan()
        assert (cx - (1 + theta.cos())).contains(0) and (cy - theta.sin()).contains(0)


def test_chebyshev_parses_and_assembles():
    _, linkage, claims = parse(load(CHEBYSHEV))
    assert linkage.dof() == 1 and [c.kind for c in claims] == ["straight-line"]
    assert linkage.claims[0].tolerance == Fraction(1, 100) and linkage.claims[0].range == (1, Fraction(3, 2))
    assembly = assemble(linkage)
    assert linkage.model.system.variables == ("x_C", "y_C")
    P = assembly.positions["P"]
    B, C = assembly.positions["B"], assembly.positions["C"]
    assert math.dist(P, ((B[0] + C[0]) / 2, (B[1] + C[1]) / 2)) < 1e-12
    lo, hi = tau_interval(1, fmpq(3, 2))
    result = branch(linkage, assembly, (lo, hi))
    assert result.complete


def test_surd_coordinates_add_square_root_unknowns():
    doc = load(CHEBYSHEV)
    doc["joints"]["D"] = {"fixed": ["sqrt(2)", 0]}
    doc["joints"]["C"] = {"near": [2.794, 2.085]}
    _, linkage, _ = parse(doc)
    assert linkage.model.radicals == {"sqrt2": 2}
    assembly = assemble(linkage)
    result = branch(linkage, assembly, tau_interval(fmpq(1, 2), fmpq(3, 5)))
    assert result.complete
    assert all(p.box.lo[2] > fmpq(141, 100) and p.box.hi[2] < fmpq(142, 100) for p in result.pieces)


def test_a_bar_between_fixed_joints_with_the_right_length_is_accepted():
    doc = load(PEAUCELLIER)
    doc["bars"]["O-Q"] = 1
    _, linkage, _ = parse(doc)
    assert linkage.dof() == 1
    assemble(linkage)


def test_degrees_are_kept_exact():
    doc = load(PEAUCELLIER)
    doc["driver"] = {"crank": "Q-C", "range": [-30, 30], "unit": "deg"}
    doc["joints"]["C"] = {"near": [1.866, -0.5]}
    _, linkage, _ = parse(doc)
    assert linkage.driver.unit == "deg" and linkage.driver.range == (-30, 30)
    assembly = assemble(linkage)
    assert abs(assembly.tau0 - math.tan(math.radians(-15))) < 1e-15


@pytest.mark.parametrize("lo, hi, unit", [(fmpq(-1, 2), fmpq(1, 2), "rad"), (fmpq(1), fmpq(3), "rad"),
                                          (fmpq(-30), fmpq(45), "deg"), (fmpq(4), fmpq(5), "rad")])
def test_tau_interval_is_a_strict_outer_enclosure(lo, hi, unit):
    t_lo, t_hi = tau_interval(lo, hi, unit)
    mpmath.mp.dps = 60
    scale = mpmath.pi / 180 if unit == "deg" else 1
    exact_lo = mpmath.tan(mpmath.mpf(int(lo.p)) / int(lo.q) * scale / 2)
    exact_hi = mpmath.tan(mpmath.mpf(int(hi.p)) / int(hi.q) * scale / 2)
    assert mpmath.mpf(int(t_lo.p)) / int(t_lo.q) < exact_lo
    assert mpmath.mpf(int(t_hi.p)) / int(t_hi.q) > exact_hi
    assert exact_lo - mpmath.mpf(int(t_lo.p)) / int(t_lo.q) < 1e-15


def test_tau_interval_refuses_a_range_through_pi():
    with pytest.raises(DesignError, match="π"):
        tau_interval(3, 4)


# bad input ----------------------------------------------------------------------------------------
def _set(*keys_and_value):
    *keys, value = keys_and_value

    def apply(doc):
        table = doc
        for k in keys[:-1]:
            table = table.setdefault(k, {})
        table[keys[-1]] = value
    return apply


def _delete(*keys):
    def apply(doc):
        table = doc
        for k in keys[:-1]:
            table = table[k]
        del table[keys[-1]]
    return apply


def _both(*mutations):
    def apply(doc):
        for m in mutations:
            m(doc)
    return apply


BAD = [
    ("bad joint name", _set("joints", "1X", {"fixed": [5, 5]}), "joints.1X"),
    ("bad attached name", _set("attached", "E-1", {"on": "A-P", "u": 1}), "attached.E-1"),
    ("joint and attached same name", _set("attached", "A", {"on": "A-P", "u": 1}), "attached.A"),
    ("bar given twice", _set("bars", "C-Q", 1), "bars.C-Q"),
    ("bar naming an unknown point", _set("bars", "A-Z", 1), "bars.A-Z"),
    ("bar joining a point to itself", _set("bars", "A-A", 1), "bars.A-A"),
    ("bar not written X-Y", _set("bars", "AB", 1), "bars.AB"),
    ("on naming an unlisted bar", _set("attached", "E", {"on": "O-P", "u": 1}), "attached.E.on"),
    ("cycle of attached points",
     _both(_set("attached", "E", {"on": "A-F", "u": "1/2"}), _set("attached", "F", {"on": "E-P", "u": "1/2"}),
           _set("bars", "A-F", 1), _set("bars", "E-P", 1)), "attached.E.on"),
    ("crank not a listed bar", _set("driver", "crank", "O-C"), "driver.crank"),
    ("crank's first point not fixed", _set("driver", "crank", "C-Q"), "driver.crank"),
    ("crank turning a ground point", _both(_set("bars", "O-Q", 1), _set("driver", "crank", "O-Q")),
     "driver.crank"),
    ("assembly index not an integer", _set("assembly", "first"), "assembly"),
    ("assembly index negative", _set("assembly", -1), "assembly"),
    ("joint both fixed and near", _set("joints", "C", {"fixed": [1, 1], "near": [1, 1]}), "joints.C"),
    ("zero length", _set("bars", "Q-C", 0), "bars.Q-C"),
    ("negative length", _set("bars", "A-C", "-3/2"), "bars.A-C"),
    ("fixed bar disagreeing", _set("bars", "O-Q", "sqrt(2)"), "bars.O-Q"),
    ("driver range decreasing", _set("driver", "range", ["1/2", "-1/2"]), "driver.range"),
    ("driver range empty", _set("driver", "range", [1, 1]), "driver.range"),
    ("driver range of 2π or more", _set("driver", "range", [0, "6.2831853072"]), "driver.range"),
    ("driver range over 360 degrees", _both(_set("driver", "unit", "deg"), _set("driver", "range", [-180, 181])),
     "driver.range"),
    ("driver unit unknown", _set("driver", "unit", "grad"), "driver.unit"),
    ("slide on an unknown point", _set("slides", [{"point": "Z", "line": [0, 1, 0]}]), "slides[0].point"),
    ("slide line with a = b = 0", _set("slides", [{"point": "P", "line": [0, 0, 1]}]), "slides[0].line"),
    ("slide line of two numbers", _set("slides", [{"point": "P", "line": [0, 1]}]), "slides[0].line"),
    ("claim line with a = b = 0", lambda d: d["claims"][0].update(line=[0, 0, 1]), "claims[0].line"),
    ("tracer unknown", lambda d: d["claims"][0].update(tracer="Z"), "claims[0].tracer"),
    ("tracer missing", lambda d: d["claims"][0].pop("tracer"), "claims[0].tracer"),
    ("tolerance zero", lambda d: d["claims"][0].update(tolerance=0), "claims[0].tolerance"),
    ("tolerance negative", lambda d: d["claims"][0].update(tolerance="-1/1000"), "claims[0].tolerance"),
    ("claim range outside the driver range", lambda d: d["claims"][0].update(range=["-1", "1/4"]),
     "claims[0].range"),
    ("claim range decreasing", lambda d: d["claims"][0].update(range=["1/4", "-1/4"]), "claims[0].range"),
    ("unknown claim field", lambda d: d["claims"][0].update(colour="red"), "claims[0].colour"),
    ("inf coordinate", _set("joints", "C", {"near": ["inf", 0]}), "joints.C.near[0]"),
    ("nan length", _set("bars", "A-C", "nan"), "bars.A-C"),
    ("unknown top-level field", _set("gears", 3), "gears"),
    ("no bars", _delete("bars"), "bars"),
]


NUMBER_GRAMMAR = {"inf coordinate", "nan length"}


@pytest.mark.parametrize("what, mutate, field", BAD, ids=[b[0] for b in BAD])
def test_bad_input_names_the_field(what, mutate, field):
    doc = copy.deepcopy(load(PEAUCELLIER))
    mutate(doc)
    # numbers outside the grammar raise NumberError (the same InputError hierarchy), as in robot files
    with pytest.raises(DesignError if what not in NUMBER_GRAMMAR else InputError) as info:
        parse(doc)
    assert info.value.field == field, str(info.value)


FOUR_BAR_DEAD_CENTRE = """
format = "kinecert.linkage/1"
[joints]
O = { fixed = [0, 0] }
D = { fixed = [3, 0] }
B = { near = [1, 0] }
C = { near = [2, 0] }
[bars]
"O-B" = 1
"B-C" = 1
"D-C" = 1
[driver]
crank = "O-B"
range = [0, "1/10"]
[[claims]]
kind = "straight-line"
tracer = "C"
line = [0, 1, 0]
"""


BAD_ASSEMBLY = [   # near positions only choose among the certified assemblies (verify/linkages/assembly.py)
    ("near positions tied between two assemblies", PEAUCELLIER,
     _both(_set("joints", "A", {"near": [2.6, -0.7]}), _set("joints", "B", {"near": [2.6, -0.7]})),
     "the near positions do not choose an assembly"),
    ("assembly index out of range", PEAUCELLIER, _set("assembly", 4), "there are 4 assemblies"),
    ("bars cannot close", PEAUCELLIER, _set("bars", "O-A", "1/10"), "bars O-A and A-C cannot reach from O to C"),
    ("dof 2", PEAUCELLIER, _delete("bars", "B-P"), "expected 1"),
    ("dof 0", PEAUCELLIER, _set("bars", "O-P", "27/8"), "expected 1"),
    ("dead centre at the first driver value", FOUR_BAR_DEAD_CENTRE, lambda d: None, "a singular configuration"),
]


@pytest.mark.parametrize("what, text, mutate, message", BAD_ASSEMBLY, ids=[b[0] for b in BAD_ASSEMBLY])
def test_bad_assembly(what, text, mutate, message):
    doc = copy.deepcopy(load(text))
    mutate(doc)
    with pytest.raises(DesignError, match=message) as info:   # parsing includes the assembly
        parse(doc)
    assert info.value.field is not None and (info.value.field.startswith("joints")
                                             or info.value.field in ("bars", "assembly"))


SLIDER_CRANK = """
format = "kinecert.linkage/1"
name = "slider-crank"
[joints]
O = { fixed = [0, 0] }
B = { near = [0.8776, 0.4794] }
S = { near = [3.839, 0] }
[bars]
"O-B" = 1
"B-S" = 3
[[slides]]
point = "S"
line = [0, 1, 0]
[driver]
crank = "O-B"
range = ["1/2", "1"]
[[claims]]
kind = "straight-line"
tracer = "S"
line = [0, 1, 0]
"""


def test_slider_crank_with_a_slide():
    _, linkage, _ = parse(load(SLIDER_CRANK))
    assert linkage.dof() == 1
    assembly = assemble(linkage)
    assert abs(assembly.positions["S"][1]) < 1e-12
    result = branch(linkage, assembly)
    assert result.complete
    S = tracer_position(linkage, "S")
    with workprec(53):
        for piece in result.pieces:
            _, sy = point_arb(S, piece.box.to_arbs() + [arb(piece.t_lo).union(arb(piece.t_hi))])
            assert sy.contains(0) and abs(sy).upper() < 1e-6


def test_an_attached_crank_point():
    """The crank turns an attached point M (here M = B + 0 (S - B)): two equations E = K replace its bar."""
    doc = load(SLIDER_CRANK)
    doc["bars"] = {"O-M": 1, "B-S": 3}
    doc["attached"] = {"M": {"on": "B-S", "u": 0, "v": 0}}
    doc["driver"]["crank"] = "O-M"
    _, linkage, _ = parse(doc)
    system = linkage.model.system
    assert system.variables == ("x_B", "y_B", "x_S", "y_S") and system.is_square
    assert linkage.model.equations_of.count("driver.crank") == 2
    assembly = assemble(linkage)
    assert math.dist(assembly.positions["M"], (math.cos(0.5), math.sin(0.5))) < 1e-12
    assert branch(linkage, assembly).complete
