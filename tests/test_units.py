"""The unit boundary: strings to SI, dimension checks, display in both systems."""

import math

import pytest

from hydroservo import units
from hydroservo.errors import InputError


@pytest.mark.parametrize(
    "text, unit, si",
    [
        ("3.5 in", "m", 0.0889),  # exact: 1 in = 25.4 mm
        ("210 bar", "Pa", 21e6),
        ("60 gal/min", "m**3/s", 60 * 3.785411784e-3 / 60),  # US gallon = 231 in^3
        ("60 gpm", "m**3/s", 60 * 231 * 0.0254**3 / 60),
        ("1500 psi", "Pa", 1500 * 4.4482216152605 / 0.0254**2),
        ("62 ft*lbf", "N*m", 62 * 0.3048 * 4.4482216152605),
        ("7.81 lbf*s^2/in", "kg", 7.81 * 4.4482216152605 / 0.0254),
        ("2.59e-6 reyn", "Pa*s", 2.59e-6 * 4.4482216152605 / 0.0254**2),
        ("46 cSt", "m**2/s", 46e-6),
        ("100 degF", "K", (100 - 32) * 5 / 9 + 273.15),
        ("45 degC", "K", 318.15),
    ],
)
def test_parse_to_si(text, unit, si):
    assert units.parse(text, unit) == pytest.approx(si, rel=1e-12)


def test_dimension_mismatch_names_field_and_expectation():
    with pytest.raises(InputError) as e:
        units.parse("3 psi", "m", "cylinder.bore")
    msg = str(e.value)
    assert "cylinder.bore" in msg and "3 psi" in msg and "[length]" in msg


@pytest.mark.parametrize("bad", ["", "abc", True, None, {"a": 1}, "nan m", "inf m"])
def test_bad_values_raise_input_error(bad):
    with pytest.raises(InputError):
        units.parse(bad, "m", "x")


def test_bare_number_needs_unit_unless_dimensionless():
    with pytest.raises(InputError, match="needs a unit"):
        units.parse(3.0, "m", "x")
    assert units.parse(0.25, "") == 0.25
    assert units.parse("25 %", "") == pytest.approx(0.25)


def test_format_both_systems():
    txt = units.format_quantity(0.0889, "m", "both")
    assert txt.startswith("3.5000 in") and "88.900 mm" in txt
    assert units.format_quantity(0.0889, "m", "si") == "88.900 mm"
    assert units.format_quantity(1500 * 6894.757293168, "Pa", "us") == "1,500.0 psi"
    assert math.isclose(units.to_unit(1.0, "m**3/s", "gpm"), 1 / (231 * 0.0254**3 / 60))


@pytest.mark.parametrize("text, hz", [("600 rad/s", 600 / (2 * math.pi)), ("60 rpm", 1.0), ("1 Hz", 1.0),
                                      ("2 kHz", 2000.0), ("360 deg/s", 1.0), ("3 cycle/s", 3.0)])
def test_angular_rates_become_cycles_per_second(text, hz):
    assert units.parse(text, "Hz") == pytest.approx(hz, rel=1e-12)


def test_one_per_second_is_not_treated_as_angular():
    assert units.parse("15 1/s", "1/s") == 15.0


@pytest.mark.parametrize("text, why", [
    ("9**9**9 in", "chains powers"),                   # pint would evaluate 9**(9**9) on big integers: never returns
    ("2 in ** 100000", "exponents are limited"),
    ("2 in ** (3 * 4)", "not a plain number"),
    ("1,3 m", "comma"),                                # pint reads 13 m
    ("0,5 in", "comma"),                               # pint drops the comma
    ("2 in=3", "'='"),                                 # pint reads 6 in
    ("3 5 in", "two numbers side by side"),            # pint reads 15 in
    ("1" + "0" * 400 + " s", "too large"),             # an int beyond a float
    ("10**400 m", "too large"),
])
def test_quantity_strings_pint_would_misread_or_never_finish_are_refused(text, why):
    import time

    t0 = time.perf_counter()
    with pytest.raises(InputError, match=why) as exc:
        units.parse(text, "m" if "s" not in text.split()[-1] else "s", "cylinder.bore")
    assert time.perf_counter() - t0 < 1.0
    assert "cylinder.bore" in str(exc.value)


@pytest.mark.parametrize("text, unit, value", [
    ("3.14 1/s", "1/s", 3.14),                          # a number before the unit 1/s stays
    ("(4 * 19.6 cm**2 / pi)**0.5", "m", (4 * 19.6e-4 / 3.141592653589793) ** 0.5),
    ("1.5e-3 m**3/s", "m**3/s", 1.5e-3),
    ("2 kN + 1.01325 bar * 8 cm**2", "N", 2000 + 1.01325e5 * 8e-4),
    ("1 in ** -1", "1/m", 1 / 0.0254),
])
def test_ordinary_quantity_strings_still_read(text, unit, value):
    assert units.parse(text, unit, "f") == pytest.approx(value, rel=1e-12)


@pytest.mark.parametrize("text, unit", [("1e300 in", "m"), ("1e-300 in", "m"), ("1e300 psi", "Pa"), ("1e300 lbf", "N")])
def test_magnitudes_beyond_any_actuator_are_refused(text, unit):
    """1e300 in overflows in areas and inertias (d^4), 1e-300 in underflows to a zero divisor:
    refused at the boundary, naming the field, instead of a traceback deep in a calc."""
    with pytest.raises(InputError, match="outside the range"):
        units.parse(text, unit, "cylinder.stroke")
    assert units.parse("0 in", "m", "f") == 0.0
