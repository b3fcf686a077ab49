"""The contractors of the branch-and-prune: the batched float Krawczyk screen (verify/solve/krawczyk_batch.py),
the Jacobi projection run to a fixpoint (verify/solve/projection_np.py), and the certificate nodes they
produce (re-checked by the independent checker, and forgeries rejected)."""

from __future__ import annotations

import copy
import random
from fractions import Fraction

import numpy as np
from flint import fmpq

from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify.arith.box import Box
from kinecert.verify.arith.interval_np import FloatIntervalEvaluator
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.solve import proofs
from kinecert.verify.solve.branch_and_prune import _krawczyk_promising, solve_all
from kinecert.verify.solve.krawczyk_batch import krawczyk_screen
from kinecert.verify.solve.projection_np import ProjectionContractor

RPR = PolySystem.from_strings([
    "x^2 + y^2 - 50",
    "(x + 4*c - 10)^2 + (y + 4*s)^2 - 26",
    "(x + 2*c - 2*s - 3)^2 + (y + 2*s + 2*c - 10)^2 - 25",
    "c^2 + s^2 - 1"], ["x", "y", "c", "s"])
ROOT = (5.0, 5.0, 1.0, 0.0)  # an exact root (a dyadic pose)


def _q(v: float) -> fmpq:
    return fmpq(*float(v).as_integer_ratio())


def _boxes(rng: random.Random, count: int, around=None, scale=1.0):
    lo, hi = [], []
    for _ in range(count):
        c = list(around) if around else [rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-1, 1), rng.uniform(-1, 1)]
        w = [scale * rng.uniform(0.01, 1.0) * (4 if i < 2 else 0.5) for i in range(4)]
        # an off-centre box, so that the root is not the midpoint
        lo.append([a - rng.uniform(0.1, 0.9) * d for a, d in zip(c, w)])
        hi.append([a + rng.uniform(0.1, 0.9) * d for a, d in zip(c, w)])
    return np.array(lo), np.array(hi)


def _exact(poly, point):
    return poly(*point)


def test_krawczyk_screen_encloses_every_exact_krawczyk_value_and_every_value_of_f():
    rng = random.Random(7)
    n = RPR.nvars
    f_eval = FloatIntervalEvaluator([t.as_pair() for t in RPR.term_lists], n)
    j_eval = FloatIntervalEvaluator([t.as_pair() for t in RPR.jacobian_term_lists], n)
    lo, hi = _boxes(rng, 12)
    lo2, hi2 = _boxes(rng, 12, ROOT, 0.01)
    lo, hi = np.vstack([lo, lo2]), np.vstack([hi, hi2])
    jlo, jhi = j_eval.evaluate(lo, hi)
    jlo, jhi = jlo.reshape(-1, n, n), jhi.reshape(-1, n, n)
    _, inverses, usable = _krawczyk_promising(jlo, jhi, with_inverses=True)
    assert usable.any()
    y = lo / 2 + hi / 2
    screen = krawczyk_screen(f_eval, lo, hi, y, jlo, jhi, inverses, n)
    jac = RPR.jacobian
    for b in range(len(lo)):
        Y = [[_q(v) for v in row] for row in inverses[b]]
        yq = [_q(v) for v in y[b]]
        fy = [_exact(f, yq) for f in RPR.equations]
        for _ in range(4):
            x = [_q(rng.uniform(a, z)) for a, z in zip(lo[b], hi[b])]
            xi = [_q(rng.uniform(a, z)) for a, z in zip(lo[b], hi[b])]
            J = [[_exact(d, xi) for d in row] for row in jac]
            fx = [_exact(f, x) for f in RPR.equations]
            for i in range(n):
                # F_i(x) lies in the centred form over the box
                assert _q(screen.centred_lo[b, i]) <= fx[i] <= _q(screen.centred_hi[b, i])
                # y - Y F(y) + (I - Y J(xi)) (x - y) lies in K(X), for every x, xi in X
                value = yq[i] - sum(Y[i][k] * fy[k] for k in range(n))
                for j in range(n):
                    m = (1 if i == j else 0) - sum(Y[i][k] * J[k][j] for k in range(n))
                    value += m * (x[j] - yq[j])
                assert _q(screen.klo[b, i]) <= value <= _q(screen.khi[b, i])


def test_projection_keeps_the_root_and_the_fixpoint_is_its_recorded_number_of_passes():
    rng = random.Random(3)
    projector = ProjectionContractor(RPR.term_lists, RPR.nvars, RPR.nvars)
    lo, hi = _boxes(rng, 30, ROOT, 0.3)
    plo, phi, empty, passes, calls, natural = projector.fixpoint(lo, hi)
    assert not empty.any() and not natural.any()
    assert calls >= len(lo) and (passes >= 1).all() and (passes <= 8).all()
    root = np.array(ROOT)
    assert ((plo <= root) & (root <= phi)).all()
    assert ((plo >= lo) & (phi <= hi)).all() and ((phi - plo) < (hi - lo)).any()
    for k in range(len(lo)):
        clo, chi, cempty = projector.contract(lo[k:k + 1], hi[k:k + 1], int(passes[k]))
        assert not cempty[0]
        assert (clo[0] == plo[k]).all() and (chi[0] == phi[k]).all()
    # the natural enclosures (term sums) hold the exact values at sample points
    for k in range(5):
        x = [_q(rng.uniform(a, z)) for a, z in zip(lo[k], hi[k])]
        elo, ehi = projector.enclose(lo[k:k + 1], hi[k:k + 1])
        for i, f in enumerate(RPR.equations):
            assert _q(elo[0, i]) <= _exact(f, x) <= _q(ehi[0, i])
    # far from every root: proven empty, or excluded by an equation's natural enclosure
    flo, fhi = np.array([[-20.0, -20.0, -1.125, -1.125]]), np.array([[-15.0, -15.0, 1.125, 1.125]])
    _, _, far_empty, _, _, far_natural = projector.fixpoint(flo, fhi)
    assert far_empty[0] or far_natural[0].any()


SMALL = PolySystem.from_strings(["x^2 - 2*x*y + 3*y^2 - 2", "x*y^2 - x - 1/5"], ["x", "y"])


def _small_doc():
    result = solve_all(SMALL, Box.from_intervals([[-3, 3], [-3, 3]]))
    assert result.complete and result.count == 2
    assert result.stats["krawczyk_screens"] > 0 and result.stats["projection_passes"] > 0
    return proofs.paving_certificate(SMALL, result, None, "PROVED", proofs.provenance())


def test_float_krawczyk_contractions_are_rechecked_and_forgeries_rejected():
    doc = _small_doc()
    report = check_document(seal(doc))
    assert report.valid, report.reasons
    tree = doc["data"]["tree"]
    shrink = [i for i, node in enumerate(tree) if node[0] == "contract"
              and (i + 1 == len(tree) or tree[i + 1] != ["exclude", -1])]
    empty = [i for i, node in enumerate(tree) if node[0] == "contract" and i + 1 < len(tree)
             and tree[i + 1] == ["exclude", -1]]
    assert shrink and empty, "this paving contracts and empties boxes by Krawczyk"
    passes = {node[1] for node in tree if node[0] == "project"}
    assert passes and max(passes) <= 8
    # cut a third off a contracted box: the Krawczyk image then meets the box outside it
    bad = copy.deepcopy(doc)
    target = bad["data"]["tree"][shrink[0]][3]
    widths = [Fraction(b) - Fraction(a) for a, b in target]
    i = max(range(len(widths)), key=lambda j: widths[j])
    lo, hi = (Fraction(v) for v in target[i])
    target[i] = [str(lo + (hi - lo) / 3), str(hi - (hi - lo) / 3)]
    assert not check_document(seal(bad)).valid
    # a Krawczyk exclusion with the zero preconditioner: K(X) = X, which never misses X
    forged = copy.deepcopy(doc)
    node = forged["data"]["tree"][empty[0]]
    node[2] = [["0"] * len(row) for row in node[2]]
    assert not check_document(seal(forged)).valid


def _planted_system(rng: random.Random, n: int, terms: int):
    """A random square system with exact rational coefficients, terms of degree <= 2, and a planted
    rational root r (each equation's constant makes F(r) = 0 exactly)."""
    names = [f"x{i}" for i in range(n)]
    root = [Fraction(rng.randint(-40, 40), rng.choice([1, 2, 3, 8])) for _ in range(n)]
    equations = []
    for _ in range(n):
        parts, value = [], Fraction(0)
        for _ in range(terms):
            c = Fraction(rng.randint(-9, 9) or 1, rng.choice([1, 2, 5, 7]))
            i, j = rng.randrange(n), rng.randrange(n)
            kind = rng.randrange(3)
            if kind == 0:
                parts.append(f"({c})*{names[i]}")
                value += c * root[i]
            elif kind == 1:
                parts.append(f"({c})*{names[i]}^2")
                value += c * root[i] ** 2
            else:
                parts.append(f"({c})*{names[i]}*{names[j]}")
                value += c * root[i] * root[j]
        equations.append(" + ".join(parts) + f" - ({value})")
    return PolySystem.from_strings(equations, names), root


def test_projection_never_loses_a_planted_root_of_random_systems():
    """Random systems of 2..5 unknowns and 2..16 terms per equation (prefix and suffix scans of every
    length), boxes around the planted root, some with the root on a face: the root stays in the box
    after any number of passes, and a box the contractor calls empty holds no root."""
    rng = random.Random(11)
    for _ in range(40):
        n, terms = rng.randint(2, 5), rng.randint(2, 16)
        system, root = _planted_system(rng, n, terms)
        projector = ProjectionContractor(system.term_lists, system.nvars, system.nvars)
        r = np.array([float(v) for v in root])
        m = 24
        lo = r - np.array([[rng.uniform(0, 2.0) for _ in range(n)] for _ in range(m)])
        hi = r + np.array([[rng.uniform(0, 2.0) for _ in range(n)] for _ in range(m)])
        lo[::3, 0], hi[1::3, -1] = r[0], r[-1]   # the root on a face of a third of the boxes each
        lo, hi = np.nextafter(lo, -np.inf), np.nextafter(hi, np.inf)   # floats around the exact root
        for passes in (1, 3, 8):
            clo, chi, empty = projector.contract(lo, hi, passes)
            assert not empty.any()
            for k in range(m):
                assert all(Fraction(a) <= v <= Fraction(b) for a, v, b in zip(clo[k], root, chi[k]))
        plo, phi, empty, _, _, natural = projector.fixpoint(lo, hi)
        assert not empty.any() and not natural.any()
        assert all(Fraction(a) <= v <= Fraction(b) for k in range(m) for a, v, b in zip(plo[k], root, phi[k]))
