"""Krawczyk existence-and-uniqueness test, certify_root and its precision ladder (verify/solve/krawczyk.py).

Numerics are asserted three ways: containment of the true root, tightness, strict brackets against a
high-precision mpmath reference; certified roots are re-checked by 200-digit Newton (testing.py).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from flint import fmpq

from kinecert.verify.arith.box import Box
from kinecert.verify.errors import BoxError, InputError, PrecisionError, SystemError_
from kinecert.verify.solve.krawczyk import Status, certify_box, certify_root, krawczyk_image, krawczyk_test
from kinecert.verify.arith.numbers import Surd, parse_number
from kinecert.verify.arith.polynomial import PolySystem
from kinecert.verify.arith.precision import MAX_PREC, MIN_PREC
from kinecert.verify.testing import assert_brackets, assert_certified_root, assert_encloses, assert_tight

IV = mpmath.ctx_iv.MPIntervalContext()
IV.dps = 120

SQRT2 = PolySystem.from_strings(["x^2 - 2"], ["x"])
CIRCLE_LINE = PolySystem.from_strings(["x^2 + y^2 - 1", "x - y"], ["x", "y"])


def B(*pairs):
    return Box.from_intervals(pairs)


# certification of regular roots -----------------------------------------------------------------
def test_sqrt2_is_certified_enclosed_tight_and_bracketed():
    result = certify_root(SQRT2, [1.4])
    assert result.status is Status.CERTIFIED and result.certified and result.prec == 53
    assert_encloses(result, "sqrt(2)")
    assert_encloses(result.box, "sqrt(2)")
    assert result.box.contains(result.enclosure)
    assert_tight(result, fmpq(1, 2 ** 45))
    assert_brackets(result, IV.sqrt(2))
    assert_certified_root(SQRT2, result)
    assert result.box.contains_point(result.point)


def test_the_certificate_data_re_check():
    """box, point, preconditioner and prec of a RootResult suffice to repeat the Krawczyk test."""
    result = certify_root(CIRCLE_LINE, [0.7, 0.7])
    again = krawczyk_test(CIRCLE_LINE, result.box, result.point, result.preconditioner, prec=result.prec)
    assert again.status is Status.CERTIFIED
    assert result.box.contains_interior(again.image)
    half = parse_number("sqrt(2)/2", "root")
    assert_encloses(result, (half, half))
    assert_encloses(again.image, (half, half))
    ref = IV.sqrt(2) / 2
    assert_brackets(result, (ref, ref))
    for lo, hi in result.enclosure.intervals():
        assert_brackets((lo, hi), ref)
    assert_certified_root(CIRCLE_LINE, result)


def test_higher_precision_gives_tighter_enclosures():
    fine = certify_root(SQRT2, [fmpq(7, 5)], prec=212, max_prec=212)
    assert fine.certified and fine.prec == 212
    assert_encloses(fine, Surd.sqrt_of(Fraction(2)))
    assert_tight(fine, fmpq(1, 2 ** 190))
    assert_brackets(fine, IV.sqrt(2))
    assert_certified_root(SQRT2, fine)


def test_krawczyk_excludes_a_box_without_root():
    outcome = krawczyk_test(SQRT2, B((2, 3)), [fmpq(5, 2)], [[fmpq(1, 5)]])
    assert outcome.status is Status.EXCLUDED and outcome.contracted is None
    assert outcome.image.intersection(B((2, 3))) is None


def test_krawczyk_image_contains_the_root_and_contracts():
    box = B(("13/10", "3/2"))
    image = krawczyk_image(SQRT2, box, [fmpq(7, 5)], [[fmpq(5, 14)]], None, 53)
    assert_encloses(image[0], "sqrt(2)")
    outcome = krawczyk_test(SQRT2, box, [fmpq(7, 5)], [[fmpq(5, 14)]])
    assert outcome.status is Status.CERTIFIED
    assert box.contains_interior(outcome.image)


def test_certify_box_midpoint_test():
    assert certify_box(SQRT2, B(("13/10", "3/2"))).status is Status.CERTIFIED
    assert certify_box(SQRT2, B((2, 3))).status is Status.EXCLUDED
    assert certify_box(SQRT2, B((-2, 2))).status is not Status.CERTIFIED  # two roots in it


def test_parametric_krawczyk_holds_for_every_parameter():
    system = PolySystem.from_strings(["x^2 - t"], ["x"], ["t"])
    params = B(("3/2", "1601/1000"))
    result = certify_root(system, [1.2], parameters=params)
    assert result.certified and result.parameters == params
    for t in (fmpq(3, 2), fmpq(31, 20), fmpq(1601, 1000)):
        assert_encloses(result, Surd.sqrt_of(Fraction(int(t.p), int(t.q))))
        assert_certified_root(system, result, params=[t])


# singular roots: UNDECIDED, never CERTIFIED ------------------------------------------------------
@pytest.mark.parametrize("equations, variables, approx", [
    (["x^2"], ["x"], [0.0]),
    (["x^2"], ["x"], [1e-3]),
    (["x^3"], ["x"], [0.0]),
    (["(x - 1)^2"], ["x"], [1.0]),
    (["(x - 1)^2 + y^2", "y"], ["x", "y"], [1.0, 0.0]),
    (["(x - 1)^2 + y^2", "x - 1 - y"], ["x", "y"], [1.0, 0.0]),
    (["x^2 + y^2 - 1", "y - 1"], ["x", "y"], [0.0, 1.0]),      # a line tangent to the circle
    (["x^2 + y^2 - 1", "y - 1"], ["x", "y"], [1e-4, 1.0]),
    (["x*y", "x - y"], ["x", "y"], [0.0, 0.0]),
])
def test_singular_roots_come_back_undecided(equations, variables, approx):
    system = PolySystem.from_strings(equations, variables)
    for max_prec in (53, 212):
        result = certify_root(system, approx, max_prec=max_prec)
        assert result.status is Status.UNDECIDED, result
        assert result.box is None and result.enclosure is None and result.reason


@pytest.mark.parametrize("half_width", [fmpq(1, 2), fmpq(1, 2 ** 10), fmpq(1, 2 ** 40)])
def test_no_box_around_a_double_root_is_certified(half_width):
    system = PolySystem.from_strings(["x^2"], ["x"])
    for shift in (0, half_width / 3, -half_width / 2):
        box = B((shift - half_width, shift + half_width))
        assert certify_box(system, box).status is Status.UNDECIDED
        for y in (shift, box.lo[0], box.hi[0]):
            for precond in ([[fmpq(1)]], [[fmpq(10 ** 6)]], [[fmpq(-1, 3)]]):
                assert krawczyk_test(system, box, [y], precond).status is Status.UNDECIDED


# the precision ladder ----------------------------------------------------------------------------
CLUSTER = PolySystem.from_strings(["(x - 1)*(x - 1 - 1/10^20)"], ["x"])  # roots 1 and 1 + 1e-20, exact


def test_a_root_cluster_fails_at_53_bits():
    for approx in ([1.0], [fmpq(1)], [1.0 + 2 ** -52]):
        result = certify_root(CLUSTER, approx, max_prec=53)
        assert result.status is Status.UNDECIDED and result.reason


def test_the_ladder_certifies_the_cluster_and_separates_its_roots():
    result = certify_root(CLUSTER, [1.0], max_prec=424)
    assert result.certified and 53 < result.prec <= 424
    other = fmpq(1) + fmpq(1, 10 ** 20)
    inside = [r for r in (fmpq(1), other) if result.box.contains_point([r])]
    assert len(inside) == 1, "a Krawczyk box holds exactly one of the two roots"
    assert_encloses(result, inside[0])
    assert_tight(result, fmpq(1, 10 ** 40))
    assert_certified_root(CLUSTER, result)
    near_other = certify_root(CLUSTER, [other + fmpq(1, 10 ** 24)], prec=212, max_prec=212)
    assert near_other.certified
    assert_encloses(near_other, other)
    assert not near_other.box.contains_point([fmpq(1)])


WILKINSON_SCRIPT = textwrap.dedent("""
    import resource, sys
    resource.setrlimit(resource.RLIMIT_AS, (1 << 31, 1 << 31))
    from kinecert.verify.arith.polynomial import PolySystem
    from kinecert.verify.solve.krawczyk import certify_root
    w = PolySystem.from_strings(["*".join(f"(x - {k})" for k in range(1, 21))], ["x"])
    low = certify_root(w, [15.0001], max_prec=53)
    high = certify_root(w, [15.0001], max_prec=424)
    print(low.status.value, high.status.value, high.prec)
""")


def test_wilkinson_fails_at_53_bits_and_the_ladder_certifies_it():
    """prod_{k=1}^{20} (x - k), expanded: the root 15 is ill-conditioned (float Newton does not converge).

    Runs in a child process with a 2 GB address-space limit and a timeout: an earlier epsilon-inflation
    grew its radius without bound (each image ~rad**20 wide) until GMP aborted the whole process.
    """
    try:
        proc = subprocess.run([sys.executable, "-c", WILKINSON_SCRIPT], capture_output=True, text=True,
                              timeout=60, env={**os.environ, "PYTHONHASHSEED": "0"})
    except subprocess.TimeoutExpired:
        pytest.fail("certify_root on the Wilkinson polynomial did not return within 60 s")
    assert proc.returncode == 0, f"child process died: {proc.stderr[-500:]}"
    low, high, prec = proc.stdout.split()
    assert low == "UNDECIDED" and high == "CERTIFIED" and int(prec) > 53


def test_wilkinson_is_certified_from_106_bits():
    """The same root, started above 53 bits, is certified (so only the 53-bit step misbehaves)."""
    w = PolySystem.from_strings(["*".join(f"(x - {k})" for k in range(1, 21))], ["x"])
    result = certify_root(w, [fmpq(15)], prec=106, max_prec=424)
    assert result.certified
    assert_encloses(result, 15)
    assert not any(result.box.contains_point([k]) for k in (14, 16))
    assert_certified_root(w, result)


# bad input ---------------------------------------------------------------------------------------
NON_SQUARE = PolySystem.from_strings(["x - 1", "x + y", "y"], ["x", "y"])


def test_non_square_systems_are_refused():
    box = B((0, 2), (0, 2))
    with pytest.raises(SystemError_):
        krawczyk_test(NON_SQUARE, box, [1, 1], [[1, 0], [0, 1]])
    with pytest.raises(SystemError_):
        certify_root(NON_SQUARE, [1.0, 1.0])
    for error in (SystemError_,):
        assert issubclass(error, InputError)


def test_certify_box_refuses_a_non_square_system():
    with pytest.raises(InputError):
        certify_box(PolySystem.from_strings(["x - 1", "x + 1"], ["x"]), B((0, 2)))


@pytest.mark.parametrize("approx", [[float("nan")], [float("inf")], [float("-inf")], [np.float64("nan")],
                                    ["1.4"], [None], [1.0, 2.0], []])
def test_bad_approximations_are_input_errors(approx):
    with pytest.raises(InputError) as err:
        certify_root(SQRT2, approx)
    assert err.value.field == "approx"


@pytest.mark.parametrize("kwargs", [dict(prec=MAX_PREC + 1), dict(max_prec=MAX_PREC * 2), dict(prec=MIN_PREC - 1),
                                    dict(prec=53.0), dict(prec=True), dict(max_prec=10)])
def test_precision_outside_the_cap_is_refused(kwargs):
    with pytest.raises(PrecisionError):
        certify_root(SQRT2, [1.4], **kwargs)


def test_krawczyk_test_bad_input():
    box = B((1, 2))
    with pytest.raises(PrecisionError):
        krawczyk_test(SQRT2, box, [fmpq(3, 2)], [[fmpq(1, 3)]], prec=MAX_PREC + 1)
    with pytest.raises(InputError):
        krawczyk_test(SQRT2, box, [fmpq(3)], [[fmpq(1, 3)]])  # the point lies outside the box
    with pytest.raises(BoxError):
        krawczyk_test(SQRT2, box, [float("nan")], [[fmpq(1, 3)]])
    with pytest.raises(BoxError):
        certify_box(SQRT2, B((1, 2), (1, 2)))
    with pytest.raises(InputError):
        krawczyk_test(SQRT2, box, [fmpq(3, 2)], [[fmpq(1, 3)]], parameters=B((0, 1)))  # no parameters
    parametric = PolySystem.from_strings(["x^2 - t"], ["x"], ["t"])
    with pytest.raises(InputError):
        krawczyk_test(parametric, box, [fmpq(3, 2)], [[fmpq(1, 3)]])  # parameters missing
    with pytest.raises(InputError):
        certify_root(parametric, [1.4], parameters=B((1, 2), (1, 2)))


def test_nan_preconditioner_is_an_input_error():
    with pytest.raises(InputError):
        krawczyk_test(SQRT2, B((1, 2)), [fmpq(3, 2)], [[float("nan")]])


def test_non_finite_data_never_certify():
    """NaN and inf never reach a ball test: they are bad input wherever they enter."""
    for bad in (float("nan"), float("inf"), float("-inf")):
        with pytest.raises(InputError):
            certify_root(SQRT2, [bad])
        with pytest.raises(InputError):
            certify_root(CIRCLE_LINE, [0.7, bad])
        with pytest.raises(BoxError):
            B((0, bad))
        with pytest.raises(BoxError):
            krawczyk_test(SQRT2, B((1, 2)), [bad], [[fmpq(1, 3)]])


def test_huge_coefficients_give_a_result_not_a_crash():
    """10^400 is beyond the float range: the float hints must not crash (they once raised OverflowError)."""
    huge = PolySystem.from_strings(["10^400*x - 10^400"], ["x"])
    assert certify_box(huge, B((0, 2))).status is not Status.EXCLUDED
    result = certify_root(huge, [1.0])  # the ladder above 53 bits can use Arb midpoints instead of floats
    if result.certified:
        assert_encloses(result, 1)
