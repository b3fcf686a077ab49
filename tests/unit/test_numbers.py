"""The number grammar of docs/formats.md ("Numbers") and exact Surd arithmetic (verify/arith/numbers.py)."""

from __future__ import annotations

import decimal
from fractions import Fraction

import mpmath
import pytest
from flint import fmpq
from hypothesis import example, given, strategies as st

from kinecert.verify import strategies as kst
from kinecert.verify.errors import InputError, NumberError, PrecisionError
from kinecert.verify.arith.numbers import Surd, parse_number, parse_rational, toml_float
from kinecert.verify.testing import assert_brackets, assert_encloses, assert_tight

IV = mpmath.ctx_iv.MPIntervalContext()
IV.dps = 110


def iv_surd(s: Surd):
    """A 110-digit mpmath interval around the Surd (independent of Arb)."""
    total = IV.mpf(0)
    for m, c in s.terms.items():
        total += IV.mpf(c.numerator) / c.denominator * IV.sqrt(IV.mpf(m))
    return total


def sqrt_(r) -> Surd:
    return Surd.sqrt_of(Fraction(r))


# the accepted grammar ----------------------------------------------------------------------------
@pytest.mark.parametrize("text, value", [
    ("0", Surd()),
    ("12", Surd.rational(12)),
    ("-3", Surd.rational(-3)),
    ("+4", Surd.rational(4)),
    ("  7  ", Surd.rational(7)),
    ("0.1", Surd.rational(Fraction(1, 10))),
    ("1e-6", Surd.rational(Fraction(1, 10 ** 6))),
    ("2.5E+3", Surd.rational(2500)),
    (".5", Surd.rational(Fraction(1, 2))),
    ("1.", Surd.rational(1)),
    ("3/7", Surd.rational(Fraction(3, 7))),
    ("-3/7", Surd.rational(Fraction(-3, 7))),
    ("0.5/3", Surd.rational(Fraction(1, 6))),
    ("-.5e-3/7", Surd.rational(Fraction(-1, 14000))),
    ("sqrt(50)", 5 * sqrt_(2)),
    ("sqrt(2)", sqrt_(2)),
    ("sqrt( 2 )", sqrt_(2)),
    ("-sqrt(3)/2", -sqrt_(3) * Fraction(1, 2)),
    ("sqrt(3)/2", sqrt_(3) * Fraction(1, 2)),
    ("1/2 + 3*sqrt(2)", Surd.rational(Fraction(1, 2)) + 3 * sqrt_(2)),
    ("1/2+3*sqrt(2)", Surd.rational(Fraction(1, 2)) + 3 * sqrt_(2)),
    ("1/2 + 3 * sqrt(2)", Surd.rational(Fraction(1, 2)) + 3 * sqrt_(2)),
    ("sqrt(1/4)", Surd.rational(Fraction(1, 2))),
    ("sqrt(2/3)", sqrt_(6) * Fraction(1, 3)),
    ("2*sqrt(8)", 4 * sqrt_(2)),
    ("3/2*sqrt(2)/5", sqrt_(2) * Fraction(3, 10)),
    ("sqrt(0)", Surd()),
    ("sqrt(2) - sqrt(2)", Surd()),
    ("sqrt(2) + sqrt(3) - 1", sqrt_(2) + sqrt_(3) - 1),
    ("sqrt(1e-2)", Surd.rational(Fraction(1, 10))),
])
def test_grammar_strings(text, value):
    assert parse_number(text, "f") == value


def test_non_string_inputs_are_exact():
    assert parse_number(3, "f") == 3
    assert parse_number(Fraction(2, 3), "f") == Fraction(2, 3)
    assert parse_number(decimal.Decimal("0.1"), "f") == Fraction(1, 10)  # TOML float read as Decimal
    assert parse_number(0.1, "f") == Fraction(1, 10)  # a float means what was written (its repr)
    assert parse_number(-2.5e-3, "f") == Fraction(-1, 400)


def test_parse_rational():
    assert parse_rational("3/7", "f") == Fraction(3, 7)
    assert parse_rational("sqrt(4)", "f") == 2
    with pytest.raises(NumberError) as err:
        parse_rational("sqrt(2)", "range[0]")
    assert err.value.field == "range[0]"
    assert "sqrt(2)" in str(err.value)


# bad input ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("text", [
    "inf", "-inf", "+inf", "Infinity", "nan", "NaN", "-nan",
    "1/0", "sqrt(2)/0", "sqrt(2/0)", "sqrt(-1)", "sqrt(-2)",
    "", " ", "garbage", "x", "e", ".", "1+", "--1", "1/2/3", "3/-7",
    "2sqrt(2)", "sqrt(2)*3", "sqrt(sqrt(2))", "0x10", "1_000", "1e1001", "1e-1001",
    "1 2", "3 .5", "1e 5", "\u0661\u0662",  # digits of another script are not the ASCII grammar
    "sqrt(2", "sqrt2", "1/2 +", "* 2",
])
def test_bad_strings_raise_number_error_naming_field_and_value(text):
    with pytest.raises(NumberError) as err:
        parse_number(text, "legs[0].length")
    assert isinstance(err.value, InputError)
    assert err.value.field == "legs[0].length"
    assert repr(text) in str(err.value) or text in str(err.value)


@pytest.mark.parametrize("value", [
    float("nan"), float("inf"), float("-inf"), decimal.Decimal("NaN"), decimal.Decimal("Infinity"),
    decimal.Decimal("sNaN"), decimal.Decimal("1e5000"), True, None, [1], {"a": 1}, 1j,
])
def test_bad_values_raise_number_error(value):
    with pytest.raises(NumberError) as err:
        parse_number(value, "f")
    assert err.value.field == "f"


def test_overlong_numbers_are_refused():
    with pytest.raises(NumberError):
        parse_number("1" * 5000, "f")


@pytest.mark.parametrize("value, message", [
    ("1e999999999", "exponent"), ("sqrt(1e100000)", "exponent"), (decimal.Decimal("1e2000"), "exponent"),
    (toml_float("1e999999999999999999999"), "exponent"), (toml_float("0." + "3" * 10 ** 6), "digits"),
    (decimal.Decimal("0." + "3" * 4001), "4000 digits"), (10 ** 4001, "4000 digits"),
    ("1e51", "magnitude"), ("-1e51", "magnitude"), ("1e-51", "magnitude"), (10 ** 51, "magnitude"),
    ("1/" + "9" * 100, "magnitude"), ("1e50*sqrt(2)", "magnitude"), ("1 + 1e-51*sqrt(2)", "magnitude"),
    (1e300, "magnitude"), (5e-324, "magnitude"),
])
def test_hostile_numbers_are_bad_input_with_a_reason(value, message):
    with pytest.raises(NumberError) as err:
        parse_number(value, "legs[0].length")
    assert err.value.field == "legs[0].length" and message in err.value.detail
    assert len(err.value.detail) < 300


@pytest.mark.parametrize("text", ["1e50", "-1e50", "1e-50", "1e49*sqrt(99)", "-0", "-0.0", "0", "sqrt(0)"])
def test_the_magnitude_bounds_are_inclusive_and_zero_is_a_number(text):
    assert parse_number(text, "f") == parse_number(text, "f", magnitude=None)
    assert parse_number(decimal.Decimal("-0.0"), "f").is_zero()


def test_the_magnitude_bound_can_be_lifted_by_the_caller():
    assert parse_rational("1e300", "seconds", magnitude=None) == 10 ** 300
    assert parse_number(1e300, "f", magnitude=None) == Fraction(repr(1e300))
    with pytest.raises(NumberError):  # the grammar's own bounds stay
        parse_number("1e1001", "f", magnitude=None)


def test_toml_float_is_exact_or_refused_later():
    assert toml_float("0.1") == decimal.Decimal("0.1")
    assert repr(toml_float("1e999999999999999999999")) == "1e999999999999999999999"
    assert "(1000002 characters)" in repr(toml_float("0." + "3" * 10 ** 6))


# Surd arithmetic ---------------------------------------------------------------------------------
def test_surd_identities_are_exact():
    r2, r3, r6 = sqrt_(2), sqrt_(3), sqrt_(6)
    assert r2 * r2 == 2
    assert r2 * r3 == r6
    assert (r2 + r3) * (r2 - r3) == -1
    assert (r6 * r2).terms == {3: Fraction(2)}
    assert (r2 - r2).is_zero()
    assert Surd.sqrt_of(Fraction(9, 4)).is_rational()
    assert not r2.is_rational()
    with pytest.raises(ValueError):
        r2.as_rational()


def test_surd_order_is_decided_exactly_even_when_very_close():
    close = Surd.rational(Fraction(14142135623730950488, 10 ** 19))  # sqrt(2) to 19 digits, just below
    assert close < sqrt_(2)
    assert sqrt_(2) > close
    assert (sqrt_(2) - close).sign() == 1
    # sqrt(2) + sqrt(3) = 3.14626...; (sqrt(2) + sqrt(3))**2 = 5 + 2 sqrt(6) vs pi-like rationals
    assert sqrt_(2) + sqrt_(3) > Fraction(314626436, 10 ** 8)
    assert sqrt_(2) + sqrt_(3) < Fraction(314626437, 10 ** 8)
    assert 5 + 2 * sqrt_(6) == (sqrt_(2) + sqrt_(3)) * (sqrt_(2) + sqrt_(3))


def test_surd_equality_and_hash_agree_with_rationals():
    assert Surd.rational(3) == 3
    assert Surd.rational(Fraction(1, 2)) == fmpq(1, 2)
    assert hash(Surd.rational(3)) == hash(3)
    assert hash(Surd.rational(Fraction(1, 2))) == hash(Fraction(1, 2))
    assert len({Surd.rational(3), 3, Fraction(3)}) == 1
    assert hash(sqrt_(8)) == hash(2 * sqrt_(2))


def test_surd_to_arb_containment_tightness_brackets():
    s = parse_number("1/2 + 3*sqrt(2) - sqrt(3)/7", "f")
    ball = s.to_arb(53)
    assert_encloses(ball, s)
    assert_tight(ball, fmpq(1, 2 ** 48))
    assert_brackets(ball, iv_surd(s))
    fine = s.to_arb(400)
    assert_encloses(fine, s)
    assert_tight(fine, fmpq(1, 2 ** 390))
    with pytest.raises(PrecisionError):
        s.to_arb(5000)


def test_surd_str():
    assert str(Surd()) == "0"
    assert str(parse_number("-sqrt(3)/2", "f")) == "-1/2*sqrt(3)"
    assert str(parse_number("1/2 - sqrt(2)", "f")) == "1/2 - sqrt(2)"
    assert str(parse_number("-1 + sqrt(5)", "f")) == "-1 + sqrt(5)"


# properties --------------------------------------------------------------------------------------
@given(kst.rationals(max_denominator=10 ** 6, bound=10 ** 6))
@example(fmpq(0))
@example(fmpq(-1, 3))
@example(fmpq(10 ** 6 - 1, 10 ** 6))
def test_rationals_round_trip_exactly(q):
    assert parse_number(str(q), "f") == q
    assert parse_rational(str(q), "f") == Fraction(int(q.p), int(q.q))
    assert parse_number(f"  {q} ", "f") == q


@given(st.decimals(allow_nan=False, allow_infinity=False, places=None, min_value=-10 ** 20, max_value=10 ** 20))
def test_decimal_strings_and_decimals_are_exact(d):  # exactness of the grammar: no magnitude bound here
    assert parse_number(str(d), "f", magnitude=None) == Fraction(d)
    assert parse_number(d, "f", magnitude=None) == Fraction(d)


@given(st.floats(allow_nan=False, allow_infinity=False, width=64))
def test_floats_mean_their_shortest_repr(x):
    assert parse_number(x, "f", magnitude=None) == Fraction(repr(x))


_SQUAREFREE = [1, 2, 3, 5, 6, 7, 10, 11]


@st.composite
def surds(draw):
    terms = draw(st.dictionaries(st.sampled_from(_SQUAREFREE), kst.rationals(max_denominator=50, bound=20),
                                 max_size=4))
    return Surd({m: Fraction(int(c.p), int(c.q)) for m, c in terms.items()})


@given(surds())
def test_surds_round_trip_through_text(s):
    assert parse_number(str(s), "f") == s


@given(surds(), surds())
def test_surd_order_agrees_with_high_precision(a, b):
    diff = a - b
    ref = iv_surd(diff)
    if diff.is_zero():
        assert a == b and not a < b and not a > b
    elif ref.a > 0:
        assert a > b and b < a and a >= b
    elif ref.b < 0:
        assert a < b and b > a
    # ref containing 0 for a non-zero difference would need > 100 digits: not with these sizes
    else:
        pytest.fail(f"110-digit reference cannot separate {a} and {b}")


@given(surds())
def test_surd_balls_enclose_and_bracket_reference(s):
    ball = s.to_arb(80)
    assert_encloses(ball, s)
    if not s.is_rational():
        assert_brackets(ball, iv_surd(s))
    assert_tight(ball, Fraction(1, 2 ** 60) * (1 + 4 * sum(abs(c) for c in s.terms.values())))


def test_huge_radicands_are_refused_quickly_instead_of_factored_for_hours():
    """The square-free part needs a factorisation: a 100-digit radicand could take hours."""
    import time

    p, q = 10 ** 49 + 9, 10 ** 50 + 151  # a 100-digit radicand (prime or not, it is never factored)
    began = time.monotonic()
    with pytest.raises(NumberError, match="too large") as err:
        parse_number(f"sqrt({p * q})", "legs[1].length")
    assert err.value.field == "legs[1].length"
    with pytest.raises(NumberError, match="too large"):
        parse_number(f"1 + sqrt(1/{p * q})", "f")
    assert time.monotonic() - began < 1
    forty = 10 ** 39 + 7  # 40 digits is accepted, and exact
    s = parse_number(f"sqrt({forty * 4})", "f")
    assert s * s == 4 * forty
    root = parse_number("sqrt(0.12345678901234567890)", "f")
    assert root * root == Fraction("0.12345678901234567890")
