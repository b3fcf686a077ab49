"""Exact polynomial systems (verify/arith/polynomial.py): parsing, structure, exact and Arb evaluation, bad input.

The random inclusion properties of both engines are in tests/properties/test_enclosures.py.
"""

from __future__ import annotations

import pytest
from flint import arb, fmpq
from hypothesis import given, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.arith.arbfun import arb_from_interval, arb_pow
from kinecert.verify.arith.box import Box
from kinecert.verify.errors import InputError, SystemError_
from kinecert.verify.arith.polynomial import PolySystem, parse_polynomial
from kinecert.verify.arith.precision import workprec
from kinecert.verify.testing import assert_encloses, assert_tight


def ball(lo, hi):
    return arb_from_interval(fmpq(lo), fmpq(hi))


# parsing -----------------------------------------------------------------------------------------
def test_from_strings_parses_the_grammar():
    s = PolySystem.from_strings(["x^2 + (y - 1/3)*y - 2", "x**3 - 0.25*y", "-(x - y)^2 / 4 + 1"], ["x", "y", "z"])
    x, y, z = s.context.gens()
    assert s.equations[0] == x ** 2 + y ** 2 - fmpq(1, 3) * y - 2
    assert s.equations[1] == x ** 3 - fmpq(1, 4) * y
    assert s.equations[2] == -(x - y) ** 2 * fmpq(1, 4) + 1
    assert s.variables == ("x", "y", "z") and s.nvars == 3 and s.neqs == 3 and s.is_square
    assert s.degree() == 3


def test_parameters_and_fixing_them():
    s = PolySystem.from_strings(["x^2 - t*x + p"], ["x"], ["t", "p"])
    assert s.names == ("x", "t", "p") and s.nparams == 2
    x, t, p = s.context.gens()
    assert s.jacobian == ((2 * x - t,),)
    assert s.parameter_jacobian == ((-x, s.context.constant(1)),)
    fixed = s.with_parameters_fixed({"t": fmpq(3), "p": fmpq(2)})
    assert fixed.parameters == () and fixed.evaluate_exact([1]) == [0] and fixed.evaluate_exact([2]) == [0]
    with pytest.raises(SystemError_):
        s.with_parameters_fixed({"q": fmpq(1)})


@given(kst.poly_systems(["x", "y"], equations=2))
def test_equation_text_round_trips_exactly(system):
    again = PolySystem.from_strings(system.equation_texts(), system.variables)
    assert again.equations == system.equations


@pytest.mark.parametrize("text", [
    "2x", "x^-1", "x^y", "x^1.5", "x/(y)", "x/0", "x/(1-1)", "(x", "x)", "", "   ", "x^1001", "x $ y", "w + 1",
    "x +", "* x", "1e-3*x", "x^", "()", "x - \u0661\u0662", "x^\u0662",
])
def test_bad_polynomial_text_raises_naming_the_field(text):
    with pytest.raises(SystemError_) as err:
        PolySystem.from_strings(["x + y", text], ["x", "y"])
    assert isinstance(err.value, InputError)
    assert err.value.field == "equations[1]"


def test_bad_names_and_shapes():
    for names in (["x", "x"], ["1x"], ["x y"], [], ["x-"]):
        with pytest.raises(SystemError_):
            PolySystem.from_strings(["1"], names)
    with pytest.raises(SystemError_):
        PolySystem.from_strings(["x"], ["x"], ["x"])  # a name both unknown and parameter
    with pytest.raises(SystemError_):
        PolySystem.from_strings([], ["x"])
    other = PolySystem.make_context(["a", "b"])
    with pytest.raises(SystemError_):
        PolySystem.from_polys([other.gens()[0]], ["x"])
    with pytest.raises(SystemError_):
        parse_polynomial(3, other)


def test_require_square():
    s = PolySystem.from_strings(["x - 1", "x + 1"], ["x"])
    assert not s.is_square
    with pytest.raises(SystemError_, match="square"):
        s.require_square("the test")


# evaluation --------------------------------------------------------------------------------------
def test_evaluate_exact():
    s = PolySystem.from_strings(["x^2*y - 1/3", "7", "0*x"], ["x", "y"])
    assert s.evaluate_exact([fmpq(1, 2), 4]) == [fmpq(2, 3), 7, 0]
    with pytest.raises(SystemError_):
        s.evaluate_exact([1])


def test_natural_form_even_powers_stay_non_negative():
    s = PolySystem.from_strings(["x^2", "x^4 + y^2"], ["x", "y"])
    out = s.evaluate_arb([ball(-1, 2), ball(-3, 1)])
    # [0, 4] and [0, 25] (up to the 30-bit rounding of an Arb radius), not [-2, 4] as x * x would give
    assert out[0].lower() >= -fmpq(4, 2 ** 24) and out[1].lower() >= -fmpq(25, 2 ** 24)
    assert_encloses(out[0], 4) and assert_encloses(out[0], 0)
    assert_tight(out[0], fmpq(4) + fmpq(1, 2 ** 20))


def test_centred_form_encloses_and_is_tighter_on_small_boxes():
    # near the minimum (1, 1/2) of x^2 - 2x + (y - 1/2)^2 the natural form pays for the dependency
    s = PolySystem.from_strings(["x^2 - 2*x + y^2 - y + 1/4"], ["x", "y"])
    lo, hi = (fmpq(1), fmpq(1, 2)), (fmpq(1) + fmpq(1, 1000), fmpq(1, 2) + fmpq(1, 1000))
    box = Box(lo, hi)
    natural = s.evaluate_arb(box.to_arbs())[0]
    centred = s.evaluate_centred(box.to_arbs(), box.midpoint())[0]
    for corner in ((lo[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1]), box.midpoint()):
        value = s.evaluate_exact(corner)[0]
        assert_encloses(natural, value)
        assert_encloses(centred, value)
    assert centred.rad() < natural.rad() / 100


def test_centred_form_refuses_a_centre_outside_the_box():
    # with c = 3 outside X = [0, 1], F(c) + F'(X)(X - c) for x^2 is about [3, 10]: not an enclosure of [0, 1]
    s = PolySystem.from_strings(["x^2"], ["x"])
    with pytest.raises(SystemError_):
        s.evaluate_centred([ball(0, 1)], [fmpq(3)])
    with pytest.raises(SystemError_):
        s.evaluate_centred([ball(0, 1)], [fmpq(1, 2), fmpq(1, 2)])


def test_jacobian_arb_encloses_exact_derivatives():
    s = PolySystem.from_strings(["x^2*y - y^3", "x + y^2"], ["x", "y"])
    jac = s.jacobian_arb([ball(1, 2), ball(-1, 0)])
    assert jac.nrows() == 2 and jac.ncols() == 2
    # at (3/2, -1/2): [[2xy, x^2 - 3y^2], [1, 2y]] = [[-3/2, 3/2], [1, -1]]
    for (i, j), v in {(0, 0): fmpq(-3, 2), (0, 1): fmpq(3, 2), (1, 0): 1, (1, 1): -1}.items():
        assert_encloses(jac[i, j], v)


def test_wrong_number_of_values():
    s = PolySystem.from_strings(["x - t"], ["x"], ["t"])
    with pytest.raises(SystemError_):
        s.evaluate_arb([arb(1)])
    with pytest.raises(SystemError_):
        s.jacobian_arb([arb(1), arb(2), arb(3)])


def test_precision_is_the_callers():
    s = PolySystem.from_strings(["x - 1/3"], ["x"])
    with workprec(200):
        fine = s.evaluate_arb([arb(0)])[0]
    coarse = s.evaluate_arb([arb(0)])[0]
    assert_tight(fine, fmpq(1, 2 ** 195))
    assert coarse.rad() > fine.rad()


# arb_pow (verify/arith/arbfun.py) ------------------------------------------------------------------------
@given(kst.rationals(max_denominator=16, bound=3), kst.rationals(max_denominator=16, min_value=0, max_value=2),
       st.integers(0, 9))
def test_arb_pow_encloses_every_power_and_keeps_even_powers_non_negative(centre, radius, k):
    x = ball(centre - radius, centre + radius)
    power = arb_pow(x, k)
    for v in (centre - radius, centre, centre + radius):
        assert_encloses(power, v ** k)
    if k % 2 == 0:  # non-negative up to the 30-bit rounding of the radius
        assert power.lower() >= -power.upper() / 2 ** 26


def test_arb_pow_refuses_negative_exponents():
    with pytest.raises(ValueError):
        arb_pow(arb(2), -1)


def test_the_suite_fails_a_test_that_leaks_flint_precision(tmp_path):
    """tests/conftest.py's autouse guard: a test that sets flint.ctx.prec and leaves it set is failed."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    shutil.copy(Path(__file__).resolve().parents[1] / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_leak.py").write_text(
        "from flint import ctx\n"
        "from kinecert.verify.arith.precision import workprec\n\n"
        "def test_leaks():\n    ctx.prec = 200\n\n"
        "def test_scoped():\n    with workprec(200):\n        pass\n")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert "1 failed, 1 passed" in proc.stdout, proc.stdout[-2000:]
    assert "flint.ctx.prec was 53 bits before the test and 200 after it" in proc.stdout
