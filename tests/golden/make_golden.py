"""Generate the golden certificate corpus tests/golden/{valid,invalid,malformed}/ (committed files).

Run ``.venv/bin/python tests/golden/make_golden.py`` from the repository root to regenerate;
the output is deterministic (tests/unit/test_certificates_golden.py checks the committed bytes
are exactly what this script writes). It uses only the standard library and
``kinecert.certificates.canonical`` — never the checker or verify/ — and every number in it was
worked out by hand with exact rationals (see the comments of each builder).

The builders (``krawczyk_sqrt2`` ...) return unsealed documents; the unit and property tests
import this file to reuse them.
"""

from __future__ import annotations

import copy
import json
import sys
from fractions import Fraction as Q
from pathlib import Path

from kinecert.certificates.canonical import (canonical_bytes, polynomial_text, rational_text,
                                             seal, write_certificate)

HERE = Path(__file__).resolve().parent
TOOL = "kinecert 0.1.0"
INPUT_SHA = "0" * 64


def r(q) -> str:
    return rational_text(q)


def box(*pairs) -> list:
    return [[r(lo), r(hi)] for lo, hi in pairs]


def point(*values) -> list:
    return [r(v) for v in values]


# the claim each kind establishes by itself (the checker derives it from the data and requires it)
CLAIM_KINDS = {"krawczyk": "unique-root", "exclusion": "no-root", "paving": "root-count", "branch": "branch",
               "range-bound": "range-bound", "identity": "identity", "rank": "rank", "separation": "separated",
               "merge": "merged", "composite": "all", "branch-max": "max-distance", "tower-norm": "on-line"}


def document(kind, statement, problem, method, data, claim_extra=None, verdict="PROVED",
             assumptions=()) -> dict:
    """A certificate document; ``statement`` says in words what it establishes (for the reader of this
    file: certificates carry no free text in their claim — the checker states the result itself)."""
    claim = {"kind": CLAIM_KINDS[kind]}
    claim.update(claim_extra or {})
    return {
        "format": "kinecert.certificate/1",
        "kind": kind,
        "claim": claim,
        "verdict": verdict,
        "problem": problem,
        "method": method,
        "data": data,
        "provenance": {"tool": TOOL, "inputs": {"examples/hand-made.toml": INPUT_SHA},
                       "unverified_assumptions": list(assumptions)},
    }


def problem(variables, parameters, equations) -> dict:
    names = list(variables) + list(parameters)
    return {"variables": list(variables), "parameters": list(parameters),
            "equations": [polynomial_text(terms, names) for terms in equations]}


# x^2 - 2 over names (x,)
SQRT2 = [((2,), 1), ((0,), -2)]


def krawczyk_sqrt2() -> dict:
    """x^2 - 2 has exactly one root in [7/5, 3/2].

    y = 29/20, Y = 10/29 ~ 1/F'(y): y - Y F(y) = 29/20 - 41/1160; I - Y J(X) = [-1/29, 1/29];
    K ~ [1.41293, 1.41638], strictly inside (1.4, 1.5).
    """
    return document("krawczyk", "x^2 - 2 has exactly one root in [7/5, 3/2]",
                    problem(["x"], [], [SQRT2]), {"name": "krawczyk"},
                    {"prec": 53, "box": box((Q(7, 5), Q(3, 2))), "point": point(Q(29, 20)),
                     "preconditioner": [point(Q(10, 29))], "parameters": []})


def krawczyk_parametric() -> dict:
    """x^2 - a has exactly one root in [13/10, 3/2] for every a in [19/10, 21/10].

    y = 7/5, Y = 5/14: K ~ [1.3714, 1.4572], strictly inside (1.3, 1.5).
    """
    return document("krawczyk", "x^2 - a has one root in [13/10, 3/2] for a in [19/10, 21/10]",
                    problem(["x"], ["a"], [[((2, 0), 1), ((0, 1), -1)]]), {"name": "krawczyk"},
                    {"prec": 64, "box": box((Q(13, 10), Q(3, 2))), "point": point(Q(7, 5)),
                     "preconditioner": [point(Q(5, 14))],
                     "parameters": box((Q(19, 10), Q(21, 10)))})


def krawczyk_circle_line() -> dict:
    """x^2 + y^2 - 1 = 0, x - y = 0 has exactly one root near (1/sqrt 2, 1/sqrt 2).

    Y = J(p)^-1 at p = (707/1000, 707/1000) exactly (J = [[2p, 2p], [1, -1]]); box p +- 1/100.
    """
    p = Q(707, 1000)
    det = -2 * p - 2 * p                       # det [[2p, 2p], [1, -1]]
    inv = [[-1 / det, -2 * p / det], [-1 / det, 2 * p / det]]
    h = Q(1, 100)
    return document("krawczyk", "a certified configuration with x = y on the unit circle refutes "
                                "the claim that the circle misses the diagonal",
                    problem(["x", "y"], [], [[((2, 0), 1), ((0, 2), 1), ((0, 0), -1)],
                                             [((1, 0), 1), ((0, 1), -1)]]),
                    {"name": "krawczyk", "note": "2-D example"},
                    {"prec": 53, "box": box((p - h, p + h), (p - h, p + h)), "point": point(p, p),
                     "preconditioner": [point(*row) for row in inv], "parameters": []})


def exclusion_sqrt2() -> dict:
    """x^2 - 2 has no root in [0, 1]: x^2 - 2 over [0, 1] is [-2, -1]."""
    return document("exclusion", "x^2 - 2 has no root in [0, 1]", problem(["x"], [], [SQRT2]),
                    {"name": "natural interval extension"},
                    {"prec": 53, "box": box((0, 1)), "equation": 0, "parameters": []})


def paving_sqrt2() -> dict:
    """x^2 - 2 has exactly 2 roots in [-2, 2].

    Root boxes +-[7/5, 3/2], enclosures +-[141/100, 71/50], both passing the Krawczyk test with
    y = +-707/500 and Y = +-250/707 (the enclosure holds the point and passes the test itself).
    Tree (preorder): split at 0; [-2, 0]: split -3/2 -> exclude [-2, -3/2]; split -7/5 ->
    root 0 on [-3/2, -7/5], exclude [-7/5, 0]. [0, 2]: split 1 -> [0, 1] contract with y = 1/2,
    Y = 1 (K ~ [1.75, 2.75] misses [0, 1]) then exclude -1; [1, 2] contract with y = 3/2, Y = 1/3
    (K ~ 17/12 +- 1/6 = [1.25, 1.5834]) to [6/5, 8/5]; split 7/5 -> exclude [6/5, 7/5];
    split 3/2 -> root 1 on [7/5, 3/2], exclude [3/2, 8/5].
    """
    tree = [
        ["split", 0, "0"],
        ["split", 0, "-3/2"], ["exclude", 0],
        ["split", 0, "-7/5"], ["root", 0], ["exclude", 0],
        ["split", 0, "1"],
        ["contract", point(Q(1, 2)), [point(1)], box((0, 1))], ["exclude", -1],
        ["contract", point(Q(3, 2)), [point(Q(1, 3))], box((Q(6, 5), Q(8, 5)))],
        ["split", 0, "7/5"], ["exclude", 0],
        ["split", 0, "3/2"], ["root", 1], ["exclude", 0],
    ]
    roots = [
        {"box": box((Q(-3, 2), Q(-7, 5))), "point": point(Q(-707, 500)),
         "preconditioner": [point(Q(-250, 707))], "enclosure": box((Q(-71, 50), Q(-141, 100))),
         "in_domain": True},
        {"box": box((Q(7, 5), Q(3, 2))), "point": point(Q(707, 500)),
         "preconditioner": [point(Q(250, 707))], "enclosure": box((Q(141, 100), Q(71, 50))),
         "in_domain": True},
    ]
    return document("paving", "x^2 - 2 has exactly 2 roots in [-2, 2]",
                    problem(["x"], [], [SQRT2]), {"name": "branch and bound with Krawczyk"},
                    {"prec": 53, "domain": box((-2, 2)), "parameters": [], "roots": roots,
                     "tree": tree}, claim_extra={"count": 2})


def branch_sqrt_t() -> dict:
    """x^2 - t = 0 has one continuous branch x(t) = sqrt(t) over t in [1, 2].

    Piece 0: t in [1, 3/2], X = [9/10, 13/10], y = 11/10, Y = 5/11: K ~ [0.968, 1.268].
    Piece 1: t in [3/2, 2], X = [11/10, 3/2], y = 13/10, Y = 5/13: K ~ [1.196, 1.450].
    Junction: piece 0's image at t = 3/2 is ~ [1.195, 1.268], inside piece 1's box.
    """
    pieces = [
        {"t": point(1, Q(3, 2)), "box": box((Q(9, 10), Q(13, 10))), "point": point(Q(11, 10)),
         "preconditioner": [point(Q(5, 11))]},
        {"t": point(Q(3, 2), 2), "box": box((Q(11, 10), Q(3, 2))), "point": point(Q(13, 10)),
         "preconditioner": [point(Q(5, 13))]},
    ]
    return document("branch", "x^2 - t = 0 has one continuous branch through x = 1 over t in [1, 2]",
                    problem(["x"], ["t"], [[((2, 0), 1), ((0, 1), -1)]]),
                    {"name": "parametric Krawczyk chain"},
                    {"prec": 53, "parameter": "t", "parameter_values": {}, "range": point(1, 2),
                     "start": point(1), "pieces": pieces},
                    assumptions=["the branch is identified by its first box, which contains the start"])


def _range_tree(lo, hi, bound, sense, depth) -> list:
    """Uniform bisection of [lo, hi] to 2**depth leaves for p = x - x^2 (exact enclosures).

    Natural extension over [a, b] (0 <= a): [a - b^2, b - a^2]; centred at c = (a+b)/2:
    p(c) +- max|1 - 2x| * (b - a)/2. Uses 'natural' when it clears the bound by 1/1000.
    """
    def leaves(a, b, d):
        if d:
            m = (a + b) / 2
            return [["split", 0, r(m)]] + leaves(a, m, d - 1) + leaves(m, b, d - 1)
        natural = (b - a * a) if sense == "max" else (a - b * b)
        ok = natural <= bound - Q(1, 1000) if sense == "max" else natural >= bound + Q(1, 1000)
        if ok:
            return [["leaf", "natural"]]
        return [["leaf", "centred", point((a + b) / 2)]]
    return leaves(Q(lo), Q(hi), depth)


def range_bound_max() -> dict:
    """max of x*(1-x) over [0, 1] lies in [1/4, 1/4 + 1/128]; witness 1/2, 16 leaves.

    Worst centred leaf: [7/16, 1/2], c = 15/32: 255/1024 + (1/8)(1/32) ~ 0.2529 < 0.2578.
    """
    hi = Q(1, 4) + Q(1, 128)
    return document("range-bound", "max of x*(1-x) over [0, 1] is in [1/4, 33/128]",
                    problem(["x"], [], []), {"name": "interval branch and bound"},
                    {"prec": 53, "polynomial": polynomial_text([((1,), 1), ((2,), -1)], ["x"]),
                     "box": box((0, 1)), "sense": "max", "bound": point(Q(1, 4), hi),
                     "witness": point(Q(1, 2)), "tree": _range_tree(0, 1, hi, "max", 4)})


def range_bound_min() -> dict:
    """min of x*(1-x) over [0, 1] lies in [-1/100, 0]; witness 0."""
    lo = Q(-1, 100)
    return document("range-bound", "min of x*(1-x) over [0, 1] is in [-1/100, 0]",
                    problem(["x"], [], []), {"name": "interval branch and bound"},
                    {"prec": 53, "polynomial": polynomial_text([((1,), 1), ((2,), -1)], ["x"]),
                     "box": box((0, 1)), "sense": "min", "bound": point(lo, 0),
                     "witness": point(0), "tree": _range_tree(0, 1, lo, "min", 4)})


def paving_alias_centred() -> dict:
    """The paving of paving_sqrt2 with a centred-form exclusion and an alias root.

    [6/5, 7/5] is excluded by the mean-value form at c = 13/10: (169/100 - 2) + 2*[6/5, 7/5]*[-1/10, 1/10]
    = [-0.59, -0.03]. [7/5, 3/2] is split at 29/20: [29/20, 3/2] goes to root 1 and [7/5, 29/20] to
    root 2, an alias of root 1 whose box [7/5, 29/20] holds root 1's enclosure [141/100, 71/50]
    (K ~ [1.4137, 1.4148] with y = 707/500, Y = 250/707), so both name the same root.
    """
    doc = paving_sqrt2()
    tree = doc["data"]["tree"]
    tree[11] = ["exclude_centred", 0, point(Q(13, 10))]
    tree[13:14] = [["split", 0, "29/20"], ["root", 2], ["root", 1]]
    alias = dict(doc["data"]["roots"][1], box=box((Q(7, 5), Q(29, 20))), alias_of=1)
    doc["data"]["roots"].append(alias)
    return doc


# ------------------------------------------------------------------ exact kinds, regions, composites

def identity_square() -> dict:
    """(x + y)^2 == x^2 + 2xy + y^2, the left side as an expression tree."""
    return document("identity", "(x + y)^2 = x^2 + 2*x*y + y^2", problem(["x", "y"], [], []),
                    {"name": "exact expansion"},
                    {"polynomial": ["^", "x + y", 2], "equals": "x^2 + 2*x*y + y^2"})


def identity_zero() -> dict:
    """Brahmagupta-Fibonacci: (a^2+b^2)(c^2+d^2) - (ac-bd)^2 - (ad+bc)^2 = 0, and (x-1)(x+1) - (x^2-1) = 0."""
    two_squares = ["-", ["*", "a^2 + b^2", "c^2 + d^2"],
                   ["+", ["^", "a*c - b*d", 2], ["^", "a*d + b*c", 2]]]
    return document("identity", "two polynomial identities", problem(["a", "b", "c", "d"], ["x"], []),
                    {"name": "exact expansion"},
                    {"zero": [two_squares, ["-", ["*", "x - 1", "x + 1"], "x^2 - 1"]]})


def identity_membership() -> dict:
    """On x^2 + y^2 = 1, x = y: 2y^2 - 1 = 1*(x^2 + y^2 - 1) + (-x - y)*(x - y) (relations = problem.equations)."""
    return document("identity", "2*y^2 = 1 wherever x^2 + y^2 = 1 and x = y",
                    problem(["x", "y"], [], [[((2, 0), 1), ((0, 2), 1), ((0, 0), -1)],
                                             [((1, 0), 1), ((0, 1), -1)]]),
                    {"name": "ideal membership with explicit multipliers"},
                    {"target": "2*y^2 - 1", "multipliers": ["1", "-x - y"]})


def identity_relations() -> dict:
    """c^4 + 2c^2s^2 + s^4 - 1 = (c^2 + s^2 + 1)(c^2 + s^2 - 1): vanishes on the circle (explicit relation)."""
    return document("identity", "(c^2 + s^2)^2 = 1 on the unit circle", problem(["c", "s"], [], []),
                    {"name": "ideal membership with explicit multipliers"},
                    {"target": "c^4 + 2*c^2*s^2 + s^4 - 1", "relations": ["c^2 + s^2 - 1"],
                     "multipliers": ["c^2 + s^2 + 1"]})


def identity_nonzero() -> dict:
    """Refutes 'x^2 + y^2 - 1 - (x - y)(x + y) is identically zero': it is 2y^2 - 1, which is -1 at (0, 0)."""
    return document("identity", "the claim that x^2 + y^2 - 1 = (x - y)(x + y) identically is false",
                    problem(["x", "y"], [], []), {"name": "exact evaluation"},
                    {"nonzero": ["-", "x^2 + y^2 - 1", ["*", "x - y", "x + y"]], "point": point(0, 0)})


def rank_planar() -> dict:
    """Twists (w; v) of three revolute joints with parallel z axes through (0,0), (1,0), (2,0):
    (0,0,1; y, -x, 0) = rows below; rank 2 (a planar pencil). Minor rows 0,1 x cols 2,4 is
    [[1, 0], [1, -1]], det -1; the kernel {v2 = v4 = 0} has basis e0, e1, e3, e5 (identity on cols 0,1,3,5)."""
    matrix = [point(0, 0, 1, 0, 0, 0), point(0, 0, 1, 0, -1, 0), point(0, 0, 1, 0, -2, 0)]
    basis = [point(*[1 if j == i else 0 for j in range(6)]) for i in (0, 1, 3, 5)]
    return document("rank", "the twists of three coplanar parallel revolute joints span a 2-system",
                    problem([], [], []), {"name": "exact rank"},
                    {"matrix": matrix, "rank": 2, "witness": {"rows": [0, 1], "cols": [2, 4]},
                     "kernel": {"basis": basis, "cols": [0, 1, 3, 5]}}, claim_extra={"rank": 2, "claimed_rank": 2})


def rank_refuted() -> dict:
    """The same matrix, refuting a claimed rank of 3."""
    doc = rank_planar()
    doc.update(verdict="REFUTED")
    doc["claim"] = {"kind": "rank", "rank": 2, "claimed_rank": 3}   # the twists do not span a 3-system
    return doc


def separation_stripe() -> dict:
    """S = {(x, y) in [-2, 2] x [-1, 1] : e - x^2 <= 0}, e in [1/8, 1/4]: |x| >= sqrt(e), two pieces.

    Tree: split x at -1/4 -> [-2, -1/4] maybe; split x at 1/4 -> [-1/4, 1/4] out (e - x^2 >= 1/8 - 1/16 > 0),
    [1/4, 2] maybe. The maybe leaves do not touch. Seeds (-1, 0), (1, 0): e - 1 <= -3/4.
    """
    return document("separation", "the stripe |x| < sqrt(e) separates (-1, 0) from (1, 0)",
                    problem(["x", "y"], ["e"], [[((0, 0, 1), 1), ((2, 0, 0), -1)]]),
                    {"name": "outer paving"},
                    {"prec": 53, "domain": box((-2, 2), (-1, 1)), "parameters": box((Q(1, 8), Q(1, 4))),
                     "tree": [["split", 0, "-1/4"], ["maybe"], ["split", 0, "1/4"], ["out", 0], ["maybe"]],
                     "seeds": [point(-1, 0), point(1, 0)]})


def merge_disk() -> dict:
    """S = {x^2 + y^2 - r <= 0} in [-3, 3]^2, r in [3, 4]: the chain [-3/2, -1/2], [-1/2, 1/2], [1/2, 3/2]
    (x) times [-1/2, 1/2] (y): x^2 + y^2 - r <= 9/4 + 1/4 - 3 = -1/2 on each; seeds (-1, 0), (1, 0)."""
    chain = [box((a, a + 1), (Q(-1, 2), Q(1, 2))) for a in (Q(-3, 2), Q(-1, 2), Q(1, 2))]
    return document("merge", "(-1, 0) and (1, 0) are connected in the disk",
                    problem(["x", "y"], ["r"], [[((2, 0, 0), 1), ((0, 2, 0), 1), ((0, 0, 1), -1)]]),
                    {"name": "inner chain"},
                    {"prec": 53, "domain": box((-3, 3), (-3, 3)), "parameters": box((3, 4)),
                     "chain": chain, "seeds": [point(-1, 0), point(1, 0)]})


def composite_all() -> dict:
    """A Krawczyk root, an exclusion and a rank, as one claim."""
    parts = [seal(krawczyk_sqrt2()), seal(exclusion_sqrt2()), seal(rank_planar())]
    return document("composite", "sqrt 2 is the only root of x^2 - 2 in [0, 3/2]; the twists have rank 2",
                    problem([], [], []), {"name": "conjunction"}, {"parts": parts, "combine": "all"},
                    assumptions=["the parts' problems are the design's"])


def composite_nested(levels: int = 3) -> dict:
    """A composite whose only part is a composite ... (``levels`` documents deep) of identity_square."""
    doc = identity_square()
    for _ in range(levels - 1):
        doc = document("composite", "nested", problem([], [], []), {"name": "conjunction"},
                       {"parts": [seal(doc)], "combine": "all"})
    return doc


VALID = {
    "identity-square": identity_square,
    "identity-zero": identity_zero,
    "identity-membership": identity_membership,
    "identity-relations": identity_relations,
    "identity-nonzero-refuted": identity_nonzero,
    "rank-planar-twists": rank_planar,
    "rank-refuted": rank_refuted,
    "separation-stripe": separation_stripe,
    "merge-disk": merge_disk,
    "composite-all": composite_all,
    "composite-nested": composite_nested,
    "paving-alias-centred": paving_alias_centred,
    "krawczyk-sqrt2": krawczyk_sqrt2,
    "krawczyk-parametric": krawczyk_parametric,
    "krawczyk-circle-line": krawczyk_circle_line,
    "exclusion-sqrt2": exclusion_sqrt2,
    "paving-sqrt2": paving_sqrt2,
    "branch-sqrt-t": branch_sqrt_t,
    "range-bound-max": range_bound_max,
    "range-bound-min": range_bound_min,
}


# ------------------------------------------------------------------ invalid: sealed, but wrong

def _edit(builder, change):
    def make():
        doc = builder()
        change(doc)
        return doc
    return make


def _set(path, value):
    """A change setting doc[path...] = value (path is a list of keys / indices)."""
    def change(doc):
        target = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
    return change


def _branch_junction(doc):
    # piece 1 on [6/5, 3/2] (y = 27/20, Y = 10/27 passes its own test, K ~ [1.214, 1.432]),
    # but piece 0's image at t = 3/2 (~ [1.195, 1.268]) sticks out below 6/5
    doc["data"]["pieces"][1].update(box=box((Q(6, 5), Q(3, 2))), point=point(Q(27, 20)),
                                    preconditioner=[point(Q(10, 27))])


def _paving_duplicate_root(doc):
    doc["data"]["roots"].append(copy.deepcopy(doc["data"]["roots"][1]))
    doc["claim"]["count"] = 3


def _paving_in_domain_false(doc):
    doc["data"]["roots"][0]["in_domain"] = False
    doc["claim"]["count"] = 1


def _composite_bad_part(doc):
    part = exclusion_sqrt2()
    part["data"]["box"] = box((1, 2))
    doc["data"]["parts"][1] = seal(part)


def _composite_tampered_part(doc):
    doc["data"]["parts"][0]["data"]["box"] = box((0, 3))     # not resealed: the part's seal breaks


# file name -> (builder, substring expected in one of the reasons)
INVALID = {
    "identity-sides-differ": (_edit(identity_square, _set(["data", "equals"], "x^2 + x*y + y^2")),
                              "the two sides differ"),
    "identity-zero-not-zero": (_edit(identity_zero, _set(["data", "zero", 1, 2], "x^2 + 1")),
                               "data.zero[1]: not identically zero"),
    "identity-wrong-multiplier": (_edit(identity_membership, _set(["data", "multipliers", 1], "x + y")),
                                  "target - sum of multipliers"),
    "identity-multiplier-count": (_edit(identity_membership, _set(["data", "multipliers"], ["1"])),
                                  "data.multipliers: expected 2 entries"),
    "identity-relation-wrong": (_edit(identity_relations, _set(["data", "relations", 0], "c^2 + s^2 - 2")),
                                "target - sum of multipliers"),
    "identity-nonzero-vanishes": (_edit(identity_nonzero, _set(["data", "nonzero"], "x - y")),
                                  "vanishes at the point"),
    "identity-bad-operator": (_edit(identity_square, _set(["data", "polynomial"], ["/", "x", "y"])),
                              "expected polynomial text"),
    "rank-singular-witness": (_edit(rank_planar, _set(["data", "witness", "cols"], [2, 3])),
                              "minor on these rows and columns is zero"),
    "rank-kernel-vector-wrong": (_edit(rank_planar, _set(["data", "kernel", "basis", 0], point(0, 0, 1, 0, 0, 0))),
                                 "data.kernel.basis[0]: not in the kernel"),
    "rank-kernel-dependent": (_edit(rank_planar, _set(["data", "kernel", "cols"], [0, 1, 2, 3])),
                              "not shown independent"),
    "rank-too-low": (_edit(rank_planar, lambda d: d["data"].update(
        rank=1, witness={"rows": [0], "cols": [2]},
        kernel={"basis": d["data"]["kernel"]["basis"] + [point(0, 0, 0, 0, 1, 0)], "cols": [0, 1, 3, 4, 5]})),
        "not in the kernel"),
    "rank-refuted-but-equal": (_edit(rank_planar, _set(["verdict"], "REFUTED")), "REFUTED does not follow"),
    "rank-witness-unsorted": (_edit(rank_planar, _set(["data", "witness", "rows"], [1, 0])), "strictly increasing"),
    "separation-out-fails": (_edit(separation_stripe, _set(["data", "tree", 2], ["split", 0, "3/4"])),
                             "not certainly > 0"),
    "separation-connected": (_edit(separation_stripe, _set(["data", "tree", 3], ["maybe"])),
                             "joined by a chain of touching maybe leaves"),
    "separation-seed-not-in-set": (_edit(separation_stripe, _set(["data", "seeds", 0], point(0, 0))),
                                   "data.seeds[0]: inequality 0 at the seed is not certainly <= 0"),
    "separation-tree-truncated": (_edit(separation_stripe, lambda d: d["data"]["tree"].pop()), "not covered"),
    "separation-bad-leaf": (_edit(separation_stripe, _set(["data", "tree", 1], ["in"])), "['out', j] or ['maybe']"),
    "merge-gap": (_edit(merge_disk, _set(["data", "chain", 1], box((Q(-1, 4), Q(1, 4)), (Q(-1, 2), Q(1, 2))))),
                  "box does not meet data.chain[1]"),
    "merge-box-outside-set": (_edit(merge_disk, _set(["data", "chain", 2, 0], ["1/2", "3"])),
                              "data.chain[2]: interval enclosure of inequality 0"),
    "merge-seed-outside-chain": (_edit(merge_disk, _set(["data", "seeds", 1], point(2, 0))),
                                 "seed not inside data.chain[2]"),
    "merge-box-outside-domain": (_edit(merge_disk, _set(["data", "domain"], box((-1, 3), (-3, 3)))),
                                 "box not inside the domain"),
    "composite-bad-part": (_edit(composite_all, _composite_bad_part), "data.parts[1]: data.equation"),
    "composite-tampered-part": (_edit(composite_all, _composite_tampered_part), "data.parts[0]: sha256"),
    "composite-combine-any": (_edit(composite_all, _set(["data", "combine"], "any")), "expected 'all'"),
    "composite-part-not-a-document": (_edit(composite_all, _set(["data", "parts", 2], {"kind": "rank"})),
                                      "a part is a full"),
    "sha256-tampered": (None, "sha256"),
    "krawczyk-box-too-wide": (_edit(krawczyk_sqrt2, _set(["data", "box"], box((0, 3)))),
                              "Krawczyk image not strictly inside the box"),
    "krawczyk-point-outside": (_edit(krawczyk_sqrt2, _set(["data", "point"], point(Q(8, 5)))),
                               "point not inside the box"),
    "krawczyk-wrong-equation": (_edit(krawczyk_sqrt2, _set(["problem", "equations"], ["x^2 - 3"])),
                                "Krawczyk image not strictly inside the box"),
    "krawczyk-not-square": (_edit(krawczyk_sqrt2, _set(["problem", "equations"], ["x^2 - 2", "x"])),
                            "square system"),
    "krawczyk-parameter-box-too-wide": (_edit(krawczyk_parametric,
                                              _set(["data", "parameters"], box((1, 3)))),
                                        "Krawczyk image not strictly inside the box"),
    "exclusion-contains-zero": (_edit(exclusion_sqrt2, _set(["data", "box"], box((1, 2)))),
                                "does not exclude 0"),
    "paving-wrong-count": (_edit(paving_sqrt2, _set(["claim", "count"], 3)), "claim.count"),
    "paving-tree-truncated": (_edit(paving_sqrt2, lambda d: d["data"]["tree"].pop()), "not covered"),
    "paving-tree-extra-node": (_edit(paving_sqrt2, lambda d: d["data"]["tree"].append(["exclude", 0])),
                               "left over"),
    "paving-exclude-fails": (_edit(paving_sqrt2, _set(["data", "tree", 5], ["root", 0])),
                             "box not inside data.roots[0].box"),
    "paving-duplicate-root": (_edit(paving_sqrt2, _paving_duplicate_root), "not disjoint"),
    "paving-in-domain-false": (_edit(paving_sqrt2, _paving_in_domain_false), "in_domain is false"),
    "paving-exclude-minus-one-misused": (_edit(paving_sqrt2, _set(["data", "tree", 2], ["exclude", -1])),
                                         "exclude -1"),
    "paving-contract-target-too-small": (
        _edit(paving_sqrt2, _set(["data", "tree", 9, 3], box((Q(13, 10), Q(8, 5))))),
        "outside the contracted box"),
    "paving-enclosure-too-small": (
        _edit(paving_sqrt2, _set(["data", "roots", 1, "enclosure"], box((Q(1415, 1000), Q(71, 50))))),
        "data.roots[1].enclosure.point: point not inside the box"),
    "paving-enclosure-misses-root": (
        _edit(paving_sqrt2, lambda d: d["data"]["roots"][1].update(
            enclosure=box((Q(1, 2), Q(71, 50))), point=point(Q(1, 2)))),
        "data.roots[1].enclosure.box: Krawczyk image not strictly inside"),
    "paving-alias-box-misses-target": (
        _edit(paving_alias_centred, _set(["data", "roots", 2, "box"], box((Q(7, 5), Q(1415, 1000))))),
        "is not inside this box"),
    "paving-alias-of-itself": (_edit(paving_alias_centred, _set(["data", "roots", 2, "alias_of"], 2)),
                               "alias_of"),
    "paving-centred-outside-box": (_edit(paving_alias_centred, _set(["data", "tree", 11, 2], point(1))),
                                   "centre not inside the box"),
    # centred at 6/5: (36/25 - 2) + [12/5, 14/5]*[0, 1/5] = [-0.56, 0.0], which touches 0
    "paving-centred-fails": (_edit(paving_alias_centred, _set(["data", "tree", 11, 2], point(Q(6, 5)))),
                             "centred-form enclosure"),
    "paving-refuted-but-count-matches": (
        _edit(paving_sqrt2, lambda d: (d.update(verdict="REFUTED"), d["claim"].update(claimed_count=2))),
        "REFUTED does not follow"),
    "paving-split-outside": (_edit(paving_sqrt2, _set(["data", "tree", 0], ["split", 0, "3"])),
                             "not strictly inside"),
    "branch-gap": (_edit(branch_sqrt_t, _set(["data", "pieces", 1, "t"], point(Q(8, 5), 2))),
                   "not where piece 0 ends"),
    "branch-junction": (_edit(branch_sqrt_t, _branch_junction), "Krawczyk image of piece 0 at t = 3/2"),
    "branch-range-end": (_edit(branch_sqrt_t, _set(["data", "range"], point(1, 3))),
                         "not at the range end"),
    "branch-unknown-parameter": (_edit(branch_sqrt_t, _set(["data", "parameter"], "s")),
                                 "not one of problem.parameters"),
    "range-bound-too-low": (_edit(range_bound_max, _set(["data", "bound"], point(Q(1, 5), Q(6, 25)))),
                            "not certainly <="),
    "range-bound-witness-low": (_edit(range_bound_max, _set(["data", "bound"], point(Q(26, 100), Q(27, 100)))),
                                "value at the witness"),
    "range-bound-witness-outside": (_edit(range_bound_max, _set(["data", "witness"], point(2))),
                                    "witness not inside the box"),
    "range-bound-min-too-high": (_edit(range_bound_min, _set(["data", "bound"], point(Q(1, 100), Q(1, 50)))),
                                 "not certainly >="),
    "claim-free-text": (_edit(exclusion_sqrt2, _set(["claim", "statement"], "x^2 - 2 has no root in [0, 5]")),
                        "claim.statement: is not a field"),
    "claim-wrong-kind": (_edit(exclusion_sqrt2, _set(["claim", "kind"], "unique-root")),
                         "claim.kind: is \"unique-root\", the data establish \"no-root\""),
    "krawczyk-verdict-swapped": (_edit(krawczyk_sqrt2, _set(["verdict"], "REFUTED")), "REFUTED does not follow"),
    "rank-claim-wrong-rank": (_edit(rank_planar, _set(["claim", "rank"], 3)), "claim.rank"),
    "non-canonical-rational": (_edit(exclusion_sqrt2, _set(["data", "box", 0, 1], "2/2")), "canonical"),
    "negative-zero": (_edit(exclusion_sqrt2, _set(["data", "box", 0, 0], "-0")), "canonical"),
    "unknown-kind": (_edit(exclusion_sqrt2, _set(["kind"], "homotopy")), "unknown kind"),
    "unknown-verdict": (_edit(exclusion_sqrt2, _set(["verdict"], "MAYBE")), "unknown verdict"),
    "unknown-top-level-field": (_edit(exclusion_sqrt2, _set(["comment"], "hi")), "unknown field"),
    "unknown-data-field": (_edit(exclusion_sqrt2, _set(["data", "seconds"], 3)), "unknown field"),
    "missing-provenance": (_edit(exclusion_sqrt2, lambda d: d.pop("provenance")), "missing field"),
    "decimal-not-rational": (_edit(exclusion_sqrt2, _set(["data", "box", 0, 1], "1.0")), "not a rational"),
    "polynomial-unknown-name": (_edit(exclusion_sqrt2, _set(["problem", "equations"], ["y^2 - 2"])),
                                "unknown name"),
    "polynomial-bad-syntax": (_edit(exclusion_sqrt2, _set(["problem", "equations"], ["x**2 - 2"])),
                              "problem.equations[0]"),
}


# ------------------------------------------------------------------ malformed: refused unreadable

def _sealed_bytes(doc) -> bytes:
    return canonical_bytes(seal(doc))


def _deep_method() -> bytes:
    doc = exclusion_sqrt2()
    nested = "x"
    for _ in range(70):
        nested = [nested]
    doc["method"]["nested"] = nested
    return _sealed_bytes(doc)


def _duplicate_key() -> bytes:
    text = _sealed_bytes(exclusion_sqrt2()).decode()
    return text.replace('{"claim":', '{"kind":"krawczyk","claim":', 1).encode()


def _with_float() -> bytes:
    text = _sealed_bytes(exclusion_sqrt2()).decode()
    return text.replace('"prec":53', '"prec":53.0', 1).encode()


def _with_nan() -> bytes:
    text = _sealed_bytes(exclusion_sqrt2()).decode()
    return text.replace('"prec":53', '"prec":NaN', 1).encode()


def _limit_doc(change) -> bytes:
    doc = exclusion_sqrt2()
    change(doc)
    return _sealed_bytes(doc)


def _many_terms() -> str:
    """All 1771 monomials of degree <= 20 in x, y, z (their product needs 1771^2 > 2,000,000 steps)."""
    terms = [((i, j, k), 1) for i in range(21) for j in range(21 - i) for k in range(21 - i - j)]
    return polynomial_text(terms, ["x", "y", "z"])


def _total_terms() -> bytes:
    big = _many_terms()
    return _sealed_bytes(document("identity", "a large product", problem(["x", "y", "z"], [], []),
                                  {"name": "exact expansion"}, {"zero": [["*", big, big]]}))


# file name -> (bytes, substring expected in the reason)
MALFORMED = {
    "total-terms-over-limit": (_total_terms, "total polynomial terms"),
    "composite-too-deep": (lambda: _sealed_bytes(composite_nested(5)), "composite nesting depth"),
    "matrix-over-limit": (lambda: _sealed_bytes(_edit(rank_planar, _set(["data", "matrix"], [["0"] * 201]))()),
                          "matrix rows or columns"),
    "truncated": (lambda: _sealed_bytes(exclusion_sqrt2())[:-20], "not JSON"),
    "empty": (lambda: b"", "not JSON"),
    "not-utf8": (lambda: b'{"format": "\xff\xfe"}', "not UTF-8"),
    "top-level-list": (lambda: b"[1, 2, 3]", "JSON object"),
    "duplicate-key": (_duplicate_key, "duplicate JSON key"),
    "float-value": (_with_float, "floats are not allowed"),
    "nan-constant": (_with_nan, "NaN"),
    "nesting-too-deep": (_deep_method, "JSON nesting depth"),
    "wrong-format": (lambda: _limit_doc(_set(["format"], "kinecert.certificate/0")), "not a kinecert.certificate/1"),
    "precision-over-limit": (lambda: _limit_doc(_set(["data", "prec"], 100000)), "precision"),
    "integer-digits-over-limit": (lambda: _limit_doc(_set(["data", "box", 0, 1], "1" * 10001)),
                                  "integer digits"),
    "degree-over-limit": (lambda: _limit_doc(_set(["problem", "equations"], ["x^65 - 2"])), "total degree"),
    "terms-over-limit": (lambda: _limit_doc(_set(["problem", "equations"], [" + ".join(["x"] * 10001)])),
                         "polynomial terms"),
    "variables-over-limit": (lambda: _limit_doc(_set(["problem", "parameters"],
                                                     [f"p{i}" for i in range(200)])),
                             "number of variables"),
}


def write_corpus(root: Path) -> list:
    """Write the three folders and the expected_reasons.json sidecars below ``root``."""
    written = []
    for sub in ("valid", "invalid", "malformed"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    for name, builder in VALID.items():
        path = root / "valid" / f"{name}.json"
        write_certificate(builder(), path)
        written.append(path)
    expected = {}
    for name, (builder, reason) in INVALID.items():
        path = root / "invalid" / f"{name}.json"
        if builder is None:   # sha256-tampered: sealed, then a number changed afterwards
            doc = seal(exclusion_sqrt2())
            doc["data"]["box"][0][1] = "3/2"
            path.write_bytes(canonical_bytes(doc))
        else:
            write_certificate(builder(), path)
        expected[path.name] = reason
        written.append(path)
    _write_sidecar(root / "invalid" / "expected_reasons.json", expected)
    expected = {}
    for name, (make, reason) in MALFORMED.items():
        path = root / "malformed" / f"{name}.json"
        path.write_bytes(make())
        expected[path.name] = reason
        written.append(path)
    _write_sidecar(root / "malformed" / "expected_reasons.json", expected)
    return written


def _write_sidecar(path: Path, mapping: dict) -> None:
    path.write_text(json.dumps(mapping, indent=1, sort_keys=True) + "\n", encoding="utf-8")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE
    for p in write_corpus(out):
        print(p.relative_to(out))
