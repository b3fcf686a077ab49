"""The float path of certify_root and the batched entry points (verify/solve/krawczyk.py, engine in
verify/arith/compiled_np.py): what it certifies passes the independent checker, a forged copy does not,
it agrees with the Arb ladder, its results do not depend on the batch, singular roots stay UNDECIDED.
"""

from __future__ import annotations

import copy
from fractions import Fraction

import numpy as np
import pytest
from flint import fmpq

from kinecert.certificates.canonical import canonical_bytes, seal
from kinecert.certificates.check import check_document
from kinecert.verify.arith.box import Box
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.errors import InputError
from kinecert.verify.solve import krawczyk as K
from kinecert.verify.solve import proofs
from kinecert.verify.testing import assert_certified_root, assert_encloses

SYSTEMS = {
    "sqrt2": (PolySystem.from_strings(["x^2 - 2"], ["x"]), [1.4]),
    "circle-hyperbola": (PolySystem.from_strings(["x^2 + y^2 - 4", "x*y - 1"], ["x", "y"]), [1.9, 0.5]),
    "3-rpr": (PolySystem.from_strings(
        ["x^2 + y^2 - 50", "(x + 4*c - 10)^2 + (y + 4*s)^2 - 26",
         "(x + 2*c - 2*s - 3)^2 + (y + 2*s + 2*c - 10)^2 - 25", "c^2 + s^2 - 1"], ["x", "y", "c", "s"]),
        [3.369707132, 6.216516219, 0.6918, -0.7221]),
    "rational-cubic": (PolySystem.from_strings(   # the planted root (1/3, -2/7, 5/11)
        ["x^3 - 1/3*x*y + 2/7*z - 649/4851", "y^2 + 1/10*x*y*z - 5/3*x + 0.4634246837",
         "z^2 - x + 1/11*y - 3427/99099"], ["x", "y", "z"]), None),
    "large-coefficients": (PolySystem.from_strings(
        ["1000000*x^2 - 3*y - 999999", "y^3 + 123456789/1000*x - 3333334303/27000"], ["x", "y"]),
        [1.0, 0.33]),
}


def _fix_planted():
    """The cubic's constants, exactly: F(1/3, -2/7, 5/11) = 0."""
    x, y, z = Fraction(1, 3), Fraction(-2, 7), Fraction(5, 11)
    c1 = x ** 3 - x * y / 3 + Fraction(2, 7) * z
    c2 = y ** 2 + x * y * z / 10 - Fraction(5, 3) * x
    c3 = z ** 2 - x + y / 11
    eqs = [f"x^3 - 1/3*x*y + 2/7*z - ({c1})", f"y^2 + 1/10*x*y*z - 5/3*x - ({c2})", f"z^2 - x + 1/11*y - ({c3})"]
    SYSTEMS["rational-cubic"] = (PolySystem.from_strings(eqs, ["x", "y", "z"]), [0.3333, -0.2857, 0.4545])


_fix_planted()


def check(system, result):
    doc = proofs.krawczyk_certificate(system, result, None, "PROVED", proofs.provenance())
    return doc, check_document(seal(doc))


@pytest.fixture
def arb_calls(monkeypatch):
    """Counts the Arb Krawczyk tests (the float path needs none on these systems)."""
    calls = []
    original = K.krawczyk_test

    def counting(*args, **kwargs):
        calls.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(K, "krawczyk_test", counting)
    return calls


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_float_path_certificates_pass_the_checker_and_forgeries_do_not(name, arb_calls):
    system, hint = SYSTEMS[name]
    result = K.certify_root(system, hint)
    assert result.certified and result.prec == 53, result.reason
    assert not arb_calls, "decided by the float path alone"
    assert_certified_root(system, result)
    assert result.box.contains(result.enclosure) and result.box.contains_point(result.point)
    doc, report = check(system, result)
    assert report.valid, report.reasons
    # forged: the box moved by three widths, or shrunk to its lower half
    for edit in ("shift", "shrink"):
        bad = copy.deepcopy(doc)
        lo, hi = result.box.lo[0], result.box.hi[0]
        if edit == "shift":
            new = (lo + 3 * (hi - lo), hi + 3 * (hi - lo))
        else:
            new = (lo, lo + (hi - lo) / 1024)
        bad["data"]["box"][0] = [str(new[0]), str(new[1])]
        assert not check_document(seal(bad)).valid


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_float_path_agrees_with_the_arb_ladder(name, monkeypatch):
    system, hint = SYSTEMS[name]
    fast = K.certify_root(system, hint)
    monkeypatch.setattr(K, "_FLOAT_PATH", False)
    slow = K.certify_root(system, hint)
    assert fast.certified and slow.certified
    # one root: each enclosure lies in the other's box (uniqueness in both boxes)
    assert fast.box.overlaps(slow.enclosure) and slow.box.overlaps(fast.enclosure)
    # the same tightness within a small factor (the float path rounds more coarsely)
    assert fast.enclosure.width() <= 64 * slow.enclosure.width() + fmpq(1, 2 ** 44)


def test_the_float_path_re_checks_in_arb():
    system, hint = SYSTEMS["rational-cubic"]
    result = K.certify_root(system, hint)
    again = K.krawczyk_test(system, result.box, result.point, result.preconditioner, prec=53)
    assert again.status is K.Status.CERTIFIED and result.box.contains_interior(again.image)


def test_certify_roots_is_certify_root_for_each_candidate_bit_for_bit():
    system, _ = SYSTEMS["circle-hyperbola"]
    hints = [[1.9, 0.5], [0.5, 1.9], [-1.9, -0.5], [-0.5, -1.9], [0.51, 1.93]]
    batch = K.certify_roots(system, hints)
    for hint, r in zip(hints, batch):
        one = K.certify_root(system, hint)
        assert (r.box, r.enclosure, r.point, r.preconditioner, r.prec) == \
               (one.box, one.enclosure, one.point, one.preconditioner, one.prec)
        doc = proofs.krawczyk_certificate(system, r, None, "PROVED", proofs.provenance())
        doc1 = proofs.krawczyk_certificate(system, one, None, "PROVED", proofs.provenance())
        assert canonical_bytes(seal(doc)) == canonical_bytes(seal(doc1))


def test_certify_roots_falls_back_per_candidate_and_checks_input():
    system = PolySystem.from_strings(["(x - 1)^2", "y - 2"], ["x", "y"])   # a double root in x
    good = PolySystem.from_strings(["x^2 - 2", "y - 2"], ["x", "y"])
    assert [r.status for r in K.certify_roots(system, [[1.0, 2.0], [1.1, 2.0]])] == [K.Status.UNDECIDED] * 2
    assert [r.status for r in K.certify_roots(good, [[1.4, 2.0], [-1.4, 2.1]])] == [K.Status.CERTIFIED] * 2
    assert K.certify_roots(good, []) == []
    with pytest.raises(InputError, match="approxs"):
        K.certify_roots(good, [[1.0, float("nan")]])


def test_a_point_parameter_that_is_not_a_float_is_bracketed():
    system = PolySystem.from_strings(["x^2 + t*y - 1", "x*y - t^2"], ["x", "y"], ["t"])
    t = Fraction(1, 3)
    params = Box.from_intervals([[t, t]])
    result = K.certify_root(system, [0.9, 0.12], params)
    assert result.certified, result.reason
    assert_certified_root(system, result, params=[fmpq(1, 3)])
    doc, report = check(system, result)
    assert report.valid, report.reasons


def test_singular_and_near_singular_roots():
    double = PolySystem.from_strings(["(x - 1)^2 + (y - 1)^2", "x - y"], ["x", "y"])
    assert K.certify_root(double, [1.0, 1.0]).status is K.Status.UNDECIDED
    eps = Fraction(1, 10 ** 20)   # two roots +- 1e-10: a certified box must hold only one
    close = PolySystem.from_strings([f"x^2 - {eps}"], ["x"])
    r = K.certify_root(close, [1e-10])
    if r.certified:
        assert_encloses(r, fmpq(1, 10 ** 10))
        assert not r.box.contains_point([fmpq(-1, 10 ** 10)])


def test_krawczyk_test_batch_decides_like_krawczyk_test():
    system, _ = SYSTEMS["circle-hyperbola"]
    roots = K.certify_roots(system, [[1.9, 0.5], [0.5, 1.9]])
    far = Box.from_intervals([[10, 11], [10, 11]])
    boxes = [r.box for r in roots] + [far, Box.from_intervals([[-3, 3], [-3, 3]])]
    points = [r.point for r in roots] + [far.midpoint(), (fmpq(0), fmpq(0))]
    pre = [np.array(r.preconditioner) for r in roots] + [np.eye(2) * 0.1, np.eye(2)]
    out = K.krawczyk_test_batch(system, boxes, points, pre)
    assert [o.status for o in out[:3]] == [K.Status.CERTIFIED, K.Status.CERTIFIED, K.Status.EXCLUDED]
    assert out[3].status is not K.Status.CERTIFIED   # four roots in that box
    for o, box, pt, y in zip(out, boxes, points, pre):
        ref = K.krawczyk_test(system, box, pt, y, prec=53)
        if o.status is not K.Status.UNDECIDED:
            assert ref.status is o.status or ref.status is K.Status.UNDECIDED
    with pytest.raises(InputError):
        K.krawczyk_test_batch(system, boxes, points[:1], pre)


def test_a_thin_margin_is_confirmed_in_arb_before_recording(monkeypatch, arb_calls):
    system, hint = SYSTEMS["circle-hyperbola"]
    monkeypatch.setattr(K, "_MARGIN_OF_RADIUS", 1e300)   # every float-certified box counts as thin
    result = K.certify_root(system, hint)
    assert result.certified and len(arb_calls) == 1
    assert check(system, result)[1].valid


def test_the_float_path_can_be_switched_off(monkeypatch, arb_calls):
    system, hint = SYSTEMS["sqrt2"]
    monkeypatch.setattr(K, "_FLOAT_PATH", False)
    assert K.certify_root(system, hint).certified and arb_calls


def test_batched_and_single_root_paths_agree_from_n_8_on():
    """From n = 8 on the inverse is the elementwise Gauss-Jordan: batched and alone, the same bits."""
    from kinecert.verify.arith.compiled_np import inverse_gauss_jordan, inverse_gauss_jordan_batch

    n = 9
    system = PolySystem.from_strings([f"10*x{i} + x{(i + 1) % n} + 1/10*x{i}^2 - 1" for i in range(n)],
                                     [f"x{i}" for i in range(n)])
    hints = [[0.0908 + 1e-4 * ((i * 7 + k) % 5) for i in range(n)] for k in range(4)]
    batch = K.certify_roots(system, hints)
    for hint, r in zip(hints, batch):
        one = K.certify_root(system, hint)
        assert r.certified and (r.box, r.point, r.preconditioner) == (one.box, one.point, one.preconditioner)
    rng = np.random.default_rng(3)
    stack = rng.standard_normal((5, n, n)) + 3 * np.eye(n)
    inv, ok = inverse_gauss_jordan_batch(stack)
    assert ok.all()
    for k in range(5):
        assert inv[k].tobytes() == inverse_gauss_jordan(stack[k]).tobytes()


HARD = [   # scaled, nearly coupled systems and starts whose roots need several Krawczyk images
    (["1000*(x0 - x1)^2 + 2*x0 - 1/1000000*x1 - 4/3", "1000*(x1 - x0)^2 + 2*x1 - 1/1000000*x0 + 1/6"],
     [[-0.9587, -0.2424], [-1.2571, -1.058], [1.0, 1.0]]),
    (["(x0 - x1)^2 + 3*x0 - 1/100*x1 + 2", "(x1 - x2)^2 + x1 - 1/100*x2 - 2/3", "(x2 - x0)^2 + x2 - 1/100*x0 - 5/7"],
     [[-0.9834, 1.8573, -0.0796], [-0.9, 1.8, -0.1]]),
    (["1000000*(x0 - x1)^2 + 3*x0 - 1/100000000*x1 + 2/3", "1000000*(x1 - x0)^2 + 2*x1 - 1/100000000*x0"],
     [[-0.3949, -0.4216], [-0.4, -0.4]]),
]


def test_the_vectorised_batch_takes_every_candidates_own_steps(monkeypatch):
    """certify_roots = certify_root per candidate, bit for bit, also where a root needs several
    Krawczyk images (inflation, tightening) and where Arb confirms a thin margin in the batch."""
    from kinecert.verify.arith import compiled_np as C

    images = []
    original = C.CompiledSystem._krawczyk

    def counting(self, y, *args):
        images.append(y.shape[0])
        return original(self, y, *args)

    monkeypatch.setattr(C.CompiledSystem, "_krawczyk", counting)
    several = 0
    for equations, starts in HARD:
        system = PolySystem.from_strings(equations, [f"x{i}" for i in range(len(equations))])
        singles = []
        for s in starts:
            images.clear()
            singles.append(K.certify_root(system, s))
            several += len(images) > 1
        for r, one in zip(K.certify_roots(system, starts), singles):
            assert (r.status, r.box, r.enclosure, r.point, r.preconditioner, r.prec) == \
                   (one.status, one.box, one.enclosure, one.point, one.preconditioner, one.prec)
    assert several, "some root took more than one Krawczyk image"
    system, _ = SYSTEMS["circle-hyperbola"]
    hints = [[1.9, 0.5], [0.5, 1.9], [-1.9, -0.5]]
    monkeypatch.setattr(K, "_MARGIN_OF_RADIUS", 1e300)   # every margin thin: Arb confirms each
    batch = K.certify_roots(system, hints)
    assert all(r.certified for r in batch)
    assert [(r.box, r.enclosure) for r in batch] == [(o.box, o.enclosure) for o in map(
        lambda h: K.certify_root(system, h), hints)]


def test_a_float_path_result_builds_its_rationals_on_first_access_and_behaves_as_a_root_result():
    import dataclasses
    import pickle

    system, hint = SYSTEMS["3-rpr"]
    r = K.certify_root(system, hint)
    assert isinstance(r, K.RootResult) and r.certified
    y, lo, hi, elo, ehi, inv = r.__dict__["_floats"]
    assert "_box" not in r.__dict__                       # nothing built yet
    assert r.box == Box(tuple(fmpq(*float(v).as_integer_ratio()) for v in lo),
                        tuple(fmpq(*float(v).as_integer_ratio()) for v in hi))
    assert r.enclosure.lo == tuple(fmpq(*float(v).as_integer_ratio()) for v in elo)
    assert r.point == tuple(fmpq(*float(v).as_integer_ratio()) for v in y)
    assert r.preconditioner == tuple(map(tuple, inv.tolist()))
    again = K.certify_root(system, hint)
    assert again == r and hash(again) == hash(r)
    assert pickle.loads(pickle.dumps(again)) == r and copy.deepcopy(again) == r
    changed = dataclasses.replace(r, reason="note")
    assert changed.reason == "note" and changed.box == r.box and changed.enclosure == r.enclosure
    eager = K.RootResult(r.status, r.box, r.enclosure, r.point, r.preconditioner, r.prec, r.parameters)
    doc = proofs.krawczyk_certificate(system, eager, None, "PROVED", proofs.provenance())
    lazy = proofs.krawczyk_certificate(system, again, None, "PROVED", proofs.provenance())
    assert canonical_bytes(seal(doc)) == canonical_bytes(seal(lazy))
