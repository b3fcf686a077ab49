"""Assemblies at the first driver value (verify/linkages/assembly.py): the certified enumeration, its
documented order, the design file's choice (``assembly = N`` or near positions), and every bad-input
path (bars that cannot close, a singular assembly, a joint that cannot be bounded, ambiguous choices)."""

from __future__ import annotations

import dataclasses
import tomllib
from fractions import Fraction
from pathlib import Path

import pytest
from flint import fmpq
from linkage_texts import PEAUCELLIER  # noqa: E402  (tests/ is on sys.path)

from kinecert.verify.errors import DesignError, InputError
from kinecert.verify.linkages.assembly import (
    choose,
    enumerate_assemblies,
    plan_groups,
    tau_enclosure,
)
from kinecert.verify.linkages.model import branch, parse_linkage
from kinecert.verify.testing import assert_certified_root

ROOT = Path(__file__).resolve().parents[2]

# B = (1, 0) at θ = 0; |BD| = 3, B-C = 5, D-C = 4: C = (4, -4) or (4, 4) (a 3-4-5 triangle), P the midpoint of BC
FOUR_BAR = """
format = "kinecert.linkage/1"
name = "four-bar 3-4-5"
[joints]
A = { fixed = [0, 0] }
D = { fixed = [4, 0] }
B = {}
C = {}
[bars]
"A-B" = 1
"B-C" = 5
"D-C" = 4
[attached]
P = { on = "B-C", u = "1/2", v = 0 }
[driver]
crank = "A-B"
range = [0, "1/4"]
[[claims]]
kind = "straight-line"
tracer = "P"
line = [0, 1, -2]
"""


def load(text: str) -> dict:
    return tomllib.loads(text)


def parse(doc: dict, **kw):
    return parse_linkage(doc, "test.toml", **kw)[1]


def _choosing(text: str, **fields):
    doc = load(text)
    doc.update(fields)
    return doc


def _inside(interval, value) -> bool:
    lo, hi = interval
    return Fraction(int(lo.p), int(lo.q)) <= value <= Fraction(int(hi.p), int(hi.q))


# the enumeration -------------------------------------------------------------------------------------
def test_a_four_bar_has_two_certified_assemblies_in_the_documented_order():
    linkage = parse(load(FOUR_BAR), choose=False)
    found = enumerate_assemblies(linkage)
    assert found.count == 2 and not found.degenerate
    assert [g.members for g in found.groups] == [("C",)]
    # lexicographic by the midpoints of (x_C, y_C): x_C = 4 in both, so y_C decides: (4, -4) first
    for conf, (cx, cy) in zip(found.configurations, [(4, -4), (4, 4)]):
        assert _inside(conf.positions["C"][0], cx) and _inside(conf.positions["C"][1], cy)
        assert _inside(conf.positions["P"][0], Fraction(5, 2)) and _inside(conf.positions["P"][1], Fraction(cy, 2))
        assert _inside(conf.positions["B"][0], 1) and _inside(conf.positions["B"][1], 0)
        # each assembly is a root of the whole model at τ = tan(0/2) = 0 (200-digit Newton lands in its box)
        assert_certified_root(linkage.model.system, conf.enclosure.inflate(fmpq(1, 2)), params=[0])
        assert max(conf.enclosure.widths()) < fmpq(1, 10 ** 12)


def test_the_enumeration_is_cached_and_does_not_depend_on_near_positions():
    bare = parse(load(FOUR_BAR), choose=False)
    doc = load(FOUR_BAR)
    doc["joints"]["C"] = {"near": [3, 1]}
    doc["joints"]["B"] = {"near": [1, 0]}
    near = parse(doc, choose=False)
    a, b = enumerate_assemblies(bare), enumerate_assemblies(near)
    assert enumerate_assemblies(bare) is a
    assert [c.enclosure for c in a.configurations] == [c.enclosure for c in b.configurations]


def test_peaucellier_has_four_assemblies_and_two_continua_where_a_and_b_coincide():
    doc = load(PEAUCELLIER)
    for name in ("A", "B", "C", "P"):
        doc["joints"][name] = {}
    linkage = parse(doc, choose=False)
    found = enumerate_assemblies(linkage)
    assert [g.members for g in found.groups] == [("A",), ("B",), ("P",)]
    assert found.count == 4
    # where A = B (the same root of the same dyad on O and C), the bars A-P and B-P are one circle
    assert len(found.degenerate) == 2 and all("B = A" in d and "circle" in d for d in found.degenerate)
    inverse = [c for c in found.configurations if _inside(c.positions["P"][0], Fraction(27, 8))]
    assert len(inverse) == 2   # P the inverse of C (on x = 27/8), with A and B either way round
    on_c = [c for c in found.configurations if c not in inverse]
    for conf in on_c:          # the other two: P at C itself (the rhombus folded)
        assert all(conf.positions["P"][k][0] <= conf.positions["C"][k][1] and
                   conf.positions["C"][k][0] <= conf.positions["P"][k][1] for k in (0, 1))


def test_a_perturbed_peaucellier_has_eight_assemblies_and_no_continuum():
    doc = load(PEAUCELLIER)
    doc["bars"]["O-A"] = "3.003"   # A and B are different dyads: they never coincide
    found = enumerate_assemblies(parse(doc, choose=False))
    assert found.count == 8 and not found.degenerate


def test_a_group_of_two_for_an_attached_crank_point():
    """Hart's inversor: the crank turns the midpoint P of W-Y, so W and Y are solved together."""
    path = ROOT / "examples" / "linkages" / "hart-inversor.toml"
    linkage = parse(tomllib.loads(path.read_text()), choose=False)
    groups, lone = plan_groups(linkage.model)
    assert [g.members for g in groups] == [("W", "Y"), ("X",)] and not lone
    assert [g.params for g in groups] == [(), ("W", "Y")]
    assert enumerate_assemblies(linkage).count == 4


def test_degrees_and_the_parameter_enclosure():
    lo, hi = tau_enclosure(Fraction(90), "deg")      # tan(45°) = 1
    assert lo <= 1 <= hi and hi - lo < fmpq(1, 10 ** 30)
    lo, hi = tau_enclosure(Fraction(-1, 2), "rad")
    assert lo < hi and hi - lo < fmpq(1, 10 ** 30)
    with pytest.raises(DesignError, match="π mod 2π"):
        tau_enclosure(Fraction(180), "deg")
    doc = _choosing(FOUR_BAR, assembly=0)
    doc["driver"].update(unit="deg", range=[90, 100])    # B = (0, 1): 1 < |BD| = sqrt(17) < 9
    linkage = parse(doc)
    assert linkage.assembly.of == 2
    bx, by = linkage.assembly.positions["B"]
    assert abs(bx) < 1e-12 and abs(by - 1) < 1e-12


# the choice ------------------------------------------------------------------------------------------
def test_by_index():
    for index in (0, 1):
        linkage = parse(_choosing(FOUR_BAR, assembly=index))
        asm = linkage.assembly
        assert (asm.index, asm.of, asm.chosen_by) == (index, 2, "assembly")
        assert asm.figure() == {"index": index, "of": 2, "chosen_by": "assembly"}
        cy = -4 if index == 0 else 4
        assert abs(asm.positions["C"][0] - 4) < 1e-12 and abs(asm.positions["C"][1] - cy) < 1e-12
        # the branch starts from the certified root's midpoint and is certified over the driver range
        assert branch(linkage, asm).complete


def test_by_near_positions_that_need_only_be_nearer():
    doc = load(FOUR_BAR)
    doc["joints"]["C"] = {"near": [0, 0.1]}   # far from both (4, 4) and (4, -4), but nearer (4, 4)
    asm = parse(doc).assembly
    assert (asm.index, asm.chosen_by) == (1, "near")
    assert asm.moved[0] == "C" and asm.moved[1] > 4


def test_one_assembly_needs_no_choice():
    linkage = parse(load(FOUR_BAR), choose=False)
    found = enumerate_assemblies(linkage)
    one = dataclasses.replace(found, configurations=found.configurations[1:])
    assert choose(linkage, one, None)[:2] == (0, "only")
    assert choose(linkage, one, 0)[:2] == (0, "assembly")
    with pytest.raises(DesignError, match="assembly = 1, but there is 1 assembly"):
        choose(linkage, one, 1)


def test_index_and_near_must_agree():
    doc = _choosing(FOUR_BAR, assembly=0)
    doc["joints"]["C"] = {"near": [4, 4]}
    with pytest.raises(DesignError, match="nearest to assembly 1") as info:
        parse(doc)
    assert info.value.field == "assembly"


@pytest.mark.parametrize("mutate, field, message", [
    (lambda d: None, "assembly", r"2 assemblies at θ = 0 rad: choose one with `assembly = N`.*0: C ∈ .*; 1: C ∈ "),
    (lambda d: d.update(assembly=2), "assembly", r"assembly = 2, but there are 2 assemblies .*indices 0 to 1"),
    (lambda d: d["joints"].update(C={"near": [4, 0]}), "joints",
     r"the near positions do not choose an assembly: they are as close to assembly 0 as to assembly 1"),
    (lambda d: d["joints"].update(D={"fixed": [11, 0]}), "bars",
     r"bars B-C and D-C cannot reach from B to D: \|BD\| ≥ 10 > 5 \+ 4 at θ = 0 rad"),
    (lambda d: d["joints"].update(D={"fixed": [2, 0]}) or d["bars"].update({"D-C": 1}), "bars",
     r"bars B-C and D-C cannot meet: \|BD\| ≤ 1 < \|5 − 1\|"),
    (lambda d: d["bars"].update({"D-C": "sqrt(-13)"}), "bars.D-C", r"the radicand -13 of sqrt\(\.\.\.\) is negative"),
], ids=["no choice", "index out of range", "near equidistant", "cannot reach", "cannot meet", "negative radicand"])
def test_bad_choices_and_designs_that_cannot_close(mutate, field, message):
    doc = load(FOUR_BAR)
    mutate(doc)
    with pytest.raises(InputError, match=message) as info:
        parse(doc)
    assert info.value.field == field


def test_every_choice_of_a_dyad_that_fails_is_explained_once():
    """Peaucellier with O-A too short: A's dyad fails in every choice (B's is fine)."""
    doc = load(PEAUCELLIER)
    doc["bars"]["O-A"] = "1/10"
    with pytest.raises(DesignError, match=r"^.*bars O-A and A-C cannot reach from O to C: \|OC\| ≥ 1\.93") as info:
        parse(doc)
    assert info.value.detail.count("cannot reach") == 1


@pytest.mark.parametrize("d, bc, dc, c", [(3, 1, 1, 2), (2, 2, 1, 3), (10, 5, 4, 6)],
                         ids=["stretched", "folded", "just reaching"])
def test_a_singular_assembly_is_bad_input_that_says_so(d, bc, dc, c):
    """A dead centre at the first driver value: B, C, D collinear (C = (c, 0) a double root): the triangle
    BCD is flat, stretched (|BD| = BC + DC) or folded (|BD| = BC − DC)."""
    doc = load(FOUR_BAR)
    doc["joints"]["D"] = {"fixed": [d, 0]}
    doc["bars"].update({"B-C": bc, "D-C": dc})
    with pytest.raises(DesignError, match=rf"a singular configuration at θ = 0 rad: C ≈ \({c}, .*dead centre") as info:
        parse(doc)
    assert info.value.field == "bars"


def test_a_joint_held_by_slides_only_cannot_be_bounded():
    doc = _choosing(FOUR_BAR, assembly=0)
    doc["joints"]["S"] = {}
    doc["slides"] = [{"point": "S", "line": [1, 0, -1]}, {"point": "S", "line": [0, 1, -1]}]
    with pytest.raises(DesignError, match="joint S is not connected to a fixed joint by bars") as info:
        parse(doc)
    assert info.value.field == "joints"


@pytest.mark.parametrize("path", sorted((ROOT / "examples" / "linkages").glob("*.toml")), ids=lambda p: p.stem)
def test_the_catalog_near_positions_choose_the_configuration_they_describe(path):
    """Every example with near positions: the chosen certified assembly is within 1e-4 of the size of them
    (perturbed files: 1e-2, their positions are the nominal linkage's), and it is the nearest."""
    linkage = parse_linkage(tomllib.loads(path.read_text()), str(path))[1]
    asm = linkage.assembly
    if not asm.moved[0]:
        assert asm.chosen_by in ("assembly", "only")
        return
    assert asm.chosen_by == "near" and asm.of >= 2
    assert asm.moved[1] < (1e-2 if path.stem.endswith("-perturbed") else 1e-4) * linkage.size()


def test_the_by_index_example_is_the_near_example():
    examples = ROOT / "examples" / "linkages"
    near = parse_linkage(tomllib.loads((examples / "peaucellier.toml").read_text()), "a.toml")[1].assembly
    index = parse_linkage(tomllib.loads((examples / "peaucellier-by-index.toml").read_text()), "b.toml")[1].assembly
    assert (near.index, near.of, near.chosen_by) == (3, 4, "near")
    assert (index.index, index.of, index.chosen_by) == (3, 4, "assembly")
    assert list(near.x) == list(index.x) and near.enclosure == index.enclosure
