"""The checker's tower-norm kind (certificates/check/tower.py, check/tower_norm.py) on a hand-built certificate.

Peaucellier–Lipkin as in docs/formats.md: O, Q fixed, the crank C about Q, A and B dyads from [O, C] (B's
radical reuses A's, opposite sign), P a dyad from [A, B]; the tracer P lies on x = 27/8. The branch part
comes from kinecert.verify (the producer); the tower part is written here by hand.
"""

from __future__ import annotations

import cmath
import copy
import decimal
import itertools
import math
import random
import tomllib
from fractions import Fraction as Q

import mpmath
import pytest
from kinecert.certificates.check import tower
from kinecert.certificates.canonical import (
    parse_polynomial,
    polynomial_text,
    rational_text,
    seal,
)
from kinecert.certificates.check import Limits, check_document
from kinecert.verify.linkages.model import assemble, branch, parse_linkage, tracer_position
from kinecert.verify.arith.polynomial import TermList
from kinecert.verify.solve.proofs import branch_certificate, provenance
from mpmath.ctx_iv import MPIntervalContext

from linkage_texts import PEAUCELLIER as _DESIGN_EXAMPLE  # noqa: E402  (tests/ is on sys.path)

PEAUCELLIER = _DESIGN_EXAMPLE.replace('range = ["-1/2", "1/2"]', 'range = ["-1/2", "-2/5"]')  # a short branch


def _steps(s_a: int, s_p: int, reuse: bool = True) -> list:
    steps = [
        {"name": "O", "fixed": ["0", "0"]},
        {"name": "Q", "fixed": ["1", "0"]},
        {"name": "C", "crank": {"pivot": "Q", "radius": "1"}},
        {"name": "A", "dyad": {"from": ["O", "C"], "d1sq": "9", "d2sq": "9/4", "sign": s_a}},
        {"name": "B", "dyad": {"from": ["O", "C"], "d1sq": "9", "d2sq": "9/4", "sign": -s_a, "root": 1}},
        {"name": "P", "dyad": {"from": ["A", "B"], "d1sq": "9/4", "d2sq": "9/4", "sign": s_p}},
    ]
    if not reuse:   # B with a radical of its own (a tower of depth 3)
        del steps[4]["dyad"]["root"]
    return steps


def _spec(steps: list) -> tower.Construction:
    """The hand-written steps as tower.Construction input (a test-side reading of the format)."""
    out = []
    for step in steps:
        name = step["name"]
        kind = next(k for k in step if k != "name")
        body = step[kind]
        if kind == "fixed":
            out.append((name, ("fixed", Q(body[0]), Q(body[1]))))
        elif kind == "crank":
            out.append((name, ("crank", body["pivot"], Q(body["radius"]))))
        else:
            out.append((name, ("dyad", *body["from"], Q(body["d1sq"]), Q(body["d2sq"]), body["sign"],
                               body.get("root"))))
    return tower.Construction(out)


def _float_values(coeffs: list, w: list) -> complex:
    total = 0j
    for m, c in enumerate(coeffs):
        mono = 1 + 0j
        for j in range(len(w)):
            if (m >> j) & 1:
                mono *= w[j]
        total += float(c) * mono
    return total


def _float_roots(radicands: list, signs) -> list:
    """Float roots w_j = e_j sqrt(R_j under the earlier roots) (a test-side hint, principal sqrt)."""
    w = []
    for R, s in zip(radicands, signs):
        w.append(s * cmath.sqrt(_float_values(R, w)))
    return w


def _poly_text(poly, names) -> str:
    terms = TermList.of(poly)
    return polynomial_text(zip(terms.exponents, [Q(int(c.p), int(c.q)) for c in terms.coefficients]), names)


def build_certificate(toml_text: str = PEAUCELLIER, reuse: bool = True) -> dict:
    """The tower-norm certificate of Peaucellier's linkage: branch by the producer, tower by hand."""
    doc = tomllib.loads(toml_text, parse_float=decimal.Decimal)
    _, linkage, _ = parse_linkage(doc, "peaucellier.toml")
    result = branch(linkage, assemble(linkage))
    assert result.complete
    base = branch_certificate(result, None, "PROVED", provenance())
    names = list(base["problem"]["variables"]) + list(base["problem"]["parameters"])
    P = tracer_position(linkage, "P")
    tracer = [_poly_text(P.x, names), _poly_text(P.y, names), _poly_text(P.denominator, names)]
    k_piece = len(base["data"]["pieces"]) // 2
    piece = base["data"]["pieces"][k_piece]
    t_pin = Q(piece["t"][0])
    box = [(float(Q(lo)), float(Q(hi))) for lo, hi in piece["box"]]
    variables = base["problem"]["variables"]
    assign = {v: [v[2:], v[0]] for v in variables}   # x_A -> ["A", "x"]

    def distance(s_a, s_p):   # float distance of the construction (ours) to the piece box
        T = tower.Tower(tower.Exact(t_pin))
        pts = _spec(_steps(s_a, s_p, reuse)).run(T)
        w = _float_roots(T.radicands, (1,) * len(T.radicands))
        err = -math.inf
        for v, (lo, hi) in zip(variables, box):
            X = pts[assign[v][0]]
            value = _float_values(X["xy".index(assign[v][1])], w) / _float_values(X[2], w)
            err = max(err, lo - value.real, value.real - hi)
        return err

    s_a, s_p = min(itertools.product((1, -1), repeat=2), key=lambda s: distance(*s))
    assert distance(s_a, s_p) < 0
    steps = _steps(s_a, s_p, reuse)
    # identical conjugates: those whose float Phi vanishes at the pin (confirmed exactly by the checker)
    poly = parse_polynomial(tracer[0], names)
    for e, c in parse_polynomial(tracer[2], names).items():
        poly[e] = poly.get(e, 0) - Q(27, 8) * c
    homs = {"phi": tower.compile_hom(poly, [(v[2:], "xy".index(v[0])) for v in variables], len(variables))}
    T, _, values, _ = tower.evaluate(_spec(steps), homs, tower.Exact(t_pin))
    identical = []
    for e in tower.sign_vectors(len(T.radicands))[1:]:
        w = _float_roots(T.radicands, e)
        scale = _float_values([abs(c) for c in values["phi"]], [abs(x) for x in w]).real
        if abs(_float_values(values["phi"], w)) < 1e-9 * scale:
            identical.append(list(e))
    data = {"prec": 128, "branch": base["data"], "steps": steps, "assign": assign, "tracer": tracer,
            "line": ["1", "0", "-27/8"],
            "pin": {"t": rational_text(t_pin), "piece": k_piece, "level": 0, "identical": identical}}
    doc = {"format": base["format"], "kind": "tower-norm",
           "claim": {"kind": "on-line"}, "verdict": "PROVED",
           "problem": base["problem"], "method": {"name": "tower norm"}, "data": data,
           "provenance": base["provenance"]}
    return doc


@pytest.fixture(scope="module")
def peaucellier() -> dict:
    return build_certificate()


def _check(doc):
    return check_document(seal(doc))


def _rejected(doc, field: str):
    report = _check(doc)
    assert not report.valid and not report.unreadable, report
    assert any(reason.startswith(field) for reason in report.reasons), report.reasons
    return report


# ---------------------------------------------------------------- the certificate

def test_the_hand_built_certificate_is_valid(peaucellier):
    assert peaucellier["data"]["pin"]["identical"] == [[-1, -1]]   # P's conjugates are {P, C, C, P}
    report = _check(peaucellier)
    assert report.valid, report.reasons
    assert "lies on the line x = 27/8" in report.established


def test_a_wrong_line_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["line"] = ["1", "0", rational_text(Q(-27, 8) + Q(1, 1000))]
    _rejected(doc, "data.line: the relative norm")


def test_a_perturbed_length_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["steps"][5]["dyad"]["d2sq"] = rational_text(Q(9, 4) + Q(1, 1000))
    report = _rejected(doc, "data.steps: the construction does not satisfy problem.equations[5]")
    assert not any("equations[4]" in r for r in report.reasons)   # bar A-P still holds


def test_a_wrong_sign_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    step = doc["data"]["steps"][5]["dyad"]
    step["sign"] = -step["sign"]   # P becomes the rhombus's other vertex, C: formally fine, not on the branch
    report = _rejected(doc, "data.assign.x_P")
    assert not any(r.startswith(("data.steps", "data.line")) for r in report.reasons)


def test_a_missing_identical_conjugate_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["pin"]["identical"] = []
    _rejected(doc, "data.pin.identical: at the pin tau")


def test_a_bogus_identical_conjugate_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["pin"]["identical"].append([1, -1])
    _rejected(doc, "data.pin.identical[1]: sigma_e(Phi) != Phi")


def test_a_pin_outside_its_piece_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["pin"]["piece"] = 0
    _rejected(doc, "data.pin.t")


def test_an_unassigned_variable_is_malformed(peaucellier):
    doc = copy.deepcopy(peaucellier)
    del doc["data"]["assign"]["y_B"]
    report = _rejected(doc, "data.assign: missing field(s) y_B")
    assert len(report.reasons) == 1


def test_an_assignment_to_the_wrong_point_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["assign"]["x_A"] = ["B", "x"]
    report = _rejected(doc, "data.assign.x_A")
    assert any(r.startswith("data.steps") for r in report.reasons)


def test_root_reuse_with_different_data_fails(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["steps"][4]["dyad"]["d1sq"] = "4"
    _rejected(doc, "data.steps[4].dyad.root")


def test_a_sign_of_zero_and_an_unknown_step_are_malformed(peaucellier):
    for edit in (lambda s: s[3]["dyad"].update(sign=0), lambda s: s.append({"name": "E", "orbit": {}}),
                 lambda s: s[5]["dyad"].update({"from": ["A", "Z"]})):
        doc = copy.deepcopy(peaucellier)
        edit(doc["data"]["steps"])
        report = _check(doc)
        assert not report.valid and len(report.reasons) == 1 and report.reasons[0].startswith("data.steps")


def test_a_branch_defect_is_reported_under_data_branch(peaucellier):
    doc = copy.deepcopy(peaucellier)
    doc["data"]["branch"]["pieces"][1]["t"][0] = doc["data"]["branch"]["pieces"][0]["t"][0]
    report = _check(doc)
    assert not report.valid and any(r.startswith("data.branch.pieces[1]") for r in report.reasons)


def test_the_certificate_conforms_to_the_schema_and_a_bad_step_does_not(peaucellier):
    from test_certificates_schema import SCHEMA, errors

    doc = seal(peaucellier)
    assert errors(doc, SCHEMA) == []
    for edit in (lambda s: s[3]["dyad"].update(sign=0), lambda s: s[0].update(crank={"pivot": "Q", "radius": "1"}),
                 lambda s: s[5]["dyad"].update(root="1")):
        bad = copy.deepcopy(doc)
        edit(bad["data"]["steps"])
        assert errors(bad, SCHEMA) != []


def test_oversized_towers_are_refused_as_unreadable(peaucellier):
    doc = seal(peaucellier)
    for limits, name in ((Limits(max_tower_degree=100), "degree bound in the tower"),
                         (Limits(max_radicals=1), "number of radicals"),
                         (Limits(max_total_terms=20_000), "total polynomial terms")):
        report = check_document(doc, limits)
        assert report.unreadable and name in report.reasons[0], report.reasons
    with pytest.raises(tower.WorkExceeded):   # the shadow pass itself is bounded
        tower.evaluate(_spec(_steps(1, 1)), {}, tower.DEGREE, max_mults=10)


def test_the_tower_module_imports_only_stdlib_and_mpmath():
    import ast
    import sys

    with open(tower.__file__, encoding="utf-8") as handle:
        tree = ast.parse(handle.read())
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    imported |= {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert {m for m in imported if m.split(".")[0] not in sys.stdlib_module_names} <= {"mpmath"}


# ---------------------------------------------------------------- the ring

class _Poly:
    """Polynomials in tau as exact coefficient lists (a direct reference for the degree bound)."""

    def __init__(self, c):
        self.c = list(c)
        while self.c and self.c[-1] == 0:
            self.c.pop()

    def __add__(self, o):
        n = max(len(self.c), len(o.c))
        return _Poly([(self.c[i] if i < len(self.c) else 0) + (o.c[i] if i < len(o.c) else 0) for i in range(n)])

    def __sub__(self, o):
        return self + _Poly([-x for x in o.c])

    def __neg__(self):
        return _Poly([-x for x in self.c])

    def __mul__(self, o):
        out = [Q(0)] * max(0, len(self.c) + len(o.c) - 1)
        for i, x in enumerate(self.c):
            for j, y in enumerate(o.c):
                out[i + j] += x * y
        return _Poly(out)

    def degree(self):
        return len(self.c) - 1


class _PolyDomain:
    zero = _Poly([])
    one = _Poly([Q(1)])
    tau = _Poly([Q(0), Q(1)])

    @staticmethod
    def const(q):
        return _Poly([Q(q)])

    def tau_power(self, e):
        return _Poly([Q(0)] * e + [Q(1)])

    @staticmethod
    def is_zero(c):
        return not c.c


def _random_element(rng, T, level, deg=2):
    return [T.dom.const(0) if rng.random() < 0.2 else
            _random_poly(rng, T, deg) for _ in range(1 << level)]


def _random_poly(rng, T, deg):
    out = T.dom.const(rng.randint(-3, 3))
    for e in range(1, deg + 1):
        out = out + T.dom.const(Q(rng.randint(-5, 5), rng.randint(1, 3))) * T.dom.tau_power(e)
    return out


def _three_towers(seed: int):
    """The same random radicands and elements over the exact-polynomial, degree and Exact(t) domains."""
    rngs = [random.Random(seed) for _ in range(3)]
    towers = [tower.Tower(_PolyDomain()), tower.Tower(tower.DEGREE), tower.Tower(tower.Exact(Q(-2, 3)))]
    for j in range(3):
        for rng, T in zip(rngs, towers):
            T.adjoin(_random_element(rng, T, j))
    return rngs, towers


def test_the_norm_of_a_plus_b_w_is_a_squared_minus_b_squared_r():
    T = tower.Tower(_PolyDomain())
    rng = random.Random(1)
    R1 = _random_element(rng, T, 0)
    T.adjoin(R1)
    a, b = _random_poly(rng, T, 3), _random_poly(rng, T, 2)
    assert T.norm([a, b])[0].c == (a * a - b * b * R1[0]).c
    # and at an exact rational t, with a second level: N = N_1(a^2 - b^2 R_2)
    E = tower.Tower(tower.Exact(Q(5, 7)))
    E.adjoin([Q(3)])
    E.adjoin([Q(2), Q(1, 2)])
    x = [Q(1), Q(-1), Q(2, 3), Q(1, 5)]   # 1 - w1 + 2/3 w2 + 1/5 w1 w2
    a, b = [Q(1), Q(-1)], [Q(2, 3), Q(1, 5)]
    inner = E.sub(E.square(a), E.mul(E.square(b), [Q(2), Q(1, 2)]))
    assert E.norm(x)[0] == inner[0] ** 2 - inner[1] ** 2 * 3
    # the norm is the product of the four conjugates (floats, principal roots)
    w1 = math.sqrt(3)
    prod = 1.0
    for e1, e2 in itertools.product((1, -1), repeat=2):
        w2 = e2 * math.sqrt(2 + 0.5 * e1 * w1)
        prod *= 1 - e1 * w1 + 2 / 3 * w2 + 0.2 * e1 * w1 * w2
    assert math.isclose(prod, float(E.norm(x)[0]), rel_tol=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_the_degree_bound_is_an_upper_bound_and_exact_evaluation_agrees(seed):
    rngs, towers = _three_towers(seed)
    elems = [[_random_element(rng, T, 3) for _ in range(3)] for rng, T in zip(rngs, towers)]
    results = []
    for T, (x, y, z) in zip(towers, elems):
        prod = T.mul(T.sub(T.square(x), y), T.add(z, T.scale(y, T.dom.tau_power(2))))
        results.append((prod, T.norm(x), T.power(z, 3)))
    (exact, bound, at_t) = results
    for pe, pb, pt in zip(exact, bound, at_t):
        pe = pe if isinstance(pe, list) else [pe]
        pb = pb if isinstance(pb, list) else [pb]
        pt = pt if isinstance(pt, list) else [pt]
        for ce, cb, ct in zip(pe, pb, pt):
            assert ce.degree() <= cb.d                          # -1 for the zero polynomial
            assert sum(c * Q(-2, 3) ** i for i, c in enumerate(ce.c)) == ct
    assert max(b.d for b in bound[0]) > 0


def test_formally_zero_is_decided_by_bound_plus_one_points():
    T = tower.Tower(tower.DEGREE)
    tau = T.tau()
    p = T.mul(T.mul(tau, T.sub(tau, T.const(1))), T.sub(tau, T.const(2)))   # tau (tau - 1)(tau - 2)
    assert p[0].d == 3 and list(tower.sample_points(3)) == [0, 1, 2, 3]
    values = [tower.Tower(tower.Exact(t)) for t in tower.sample_points(3)]
    got = [V.mul(V.mul(V.tau(), V.sub(V.tau(), V.const(1))), V.sub(V.tau(), V.const(2)))[0] for V in values]
    assert got[:3] == [0, 0, 0] and got[3] == 6   # vanishing at only 3 of the 4 points: not zero


def test_odd_masks_are_the_monomials_sigma_negates():
    assert tower.odd_masks((-1, -1), 4) == [1, 2]
    assert tower.odd_masks((1, -1, 1), 8) == [2, 3, 6, 7]


# ---------------------------------------------------------------- complex rectangles

def _ctx(prec=80):
    ctx = MPIntervalContext()
    ctx.prec = prec
    return ctx


def _box(ctx, re, im):
    return tower.CBox(ctx, ctx.mpf([str(re[0]), str(re[1])]), ctx.mpf([str(im[0]), str(im[1])]))


def _contains(box, z) -> bool:
    re_lo, re_hi = (tower.endpoint(e) for e in box.re._mpi_)
    im_lo, im_hi = (tower.endpoint(e) for e in box.im._mpi_)
    return re_lo <= Q(str(z.real)) <= re_hi and im_lo <= Q(str(z.imag)) <= im_hi


@pytest.mark.parametrize("re, im", [((1, 2), (-1, 1)), ((-3, -2), (-1, 1)), ((-1, 1), (2, 3)),
                                    ((-1, "1/2"), ("-3", "-1/10")), (("1/1000", "2/1000"), (0, 0)),
                                    ((-2, -1), (0, 0))])
def test_complex_sqrt_encloses_one_root_of_every_point(re, im):
    ctx = _ctx()
    z = _box(ctx, [Q(x) for x in re], [Q(x) for x in im])
    r = z.sqrt()
    assert r is not None and r.disjoint(-r)
    mpmath.mp.dps = 50
    for fx, fy in itertools.product((0, Q(1, 3), Q(1, 2), 1), repeat=2):   # corners, edges and inside
        x = Q(re[0]) + fx * (Q(re[1]) - Q(re[0]))
        y = Q(im[0]) + fy * (Q(im[1]) - Q(im[0]))
        root = mpmath.sqrt(mpmath.mpc(mpmath.mpf(x.numerator) / x.denominator,
                                      mpmath.mpf(y.numerator) / y.denominator))
        inside = [_contains(r, root), _contains(r, -root)]
        assert inside.count(True) == 1, (x, y, root)
        assert _contains(-r, root) != inside[0]
    width = max(tower.endpoint(r.re._mpi_[1]) - tower.endpoint(r.re._mpi_[0]),
                tower.endpoint(r.im._mpi_[1]) - tower.endpoint(r.im._mpi_[0]))
    assert width < 3   # tight: the image of the rectangle, not the plane


def test_complex_sqrt_refuses_a_rectangle_around_zero():
    ctx = _ctx()
    assert _box(ctx, (-1, 1), (-1, 1)).sqrt() is None
    assert _box(ctx, (0, 0), (0, 0)).sqrt() is None


def test_conjugate_roots_flip_sign_with_the_label():
    ctx = _ctx()
    roots, bad = tower.conjugate_roots(ctx, [[Q(2)], [Q(3), Q(1)]])   # R_1 = 2, R_2 = 3 + w_1
    assert bad is None
    for e in tower.sign_vectors(2):
        w = tower.label_values(roots, e)
        w1 = e[0] * mpmath.sqrt(2)
        assert _contains(w[0], mpmath.mpc(w1)) and _contains(w[1], mpmath.mpc(e[1] * mpmath.sqrt(3 + w1)))
    roots, bad = tower.conjugate_roots(ctx, [[Q(-2)]])
    assert bad is not None and bad[0] == 1 and "not certainly > 0" in bad[3]
