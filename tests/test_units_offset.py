"""Offset temperature units and wrong dimensions at the units boundary never let a pint
exception escape: each becomes an InputError / DesignFileError naming field, value and expectation.

Found by tests/test_design_file.py::test_random_corruption_gives_design_error: a temperature
("40 degC") put into a frequency field raised pint's DimensionalityError from the design loader,
because the angular-rate check matched "degree" inside "degree_Celsius".
"""

import pint
import pytest

from hydroservo import units
from hydroservo.design import parse_design
from hydroservo.errors import DesignFileError, InputError


@pytest.mark.parametrize("text", ["40 degC", "1 degF", "1 degC*rad", "300 K"])
def test_temperature_for_a_frequency_is_an_input_error(text):
    with pytest.raises(InputError) as e:
        units.parse(text, "Hz", "servovalve.natural_frequency")
    msg = str(e.value)
    assert "servovalve.natural_frequency" in msg and text in msg and ("1 / [time]" in msg or "offset" in msg)


@pytest.mark.parametrize("text, unit", [("1 degC*s", "K*s"), ("5 degC/s", "K/s"), ("1 degC**2", "K**2"), ("1 degC*s", "s")])
def test_offset_unit_inside_a_compound_is_refused(text, unit):
    # pint would read "1 degC*s" as 274.15 K*s; a silent 273.15 K shift is refused.
    with pytest.raises(InputError) as e:
        units.parse(text, unit, "f")
    assert text in str(e.value)


def test_temperatures_and_differences_still_convert():
    assert units.parse("20 degC", "K") == pytest.approx(293.15)
    assert units.parse("68 degF", "K") == pytest.approx(293.15)
    assert units.parse("5 delta_degC", "K") == pytest.approx(5.0)
    assert units.parse("600 rpm", "Hz") == pytest.approx(10.0)
    assert units.parse("3 arcmin", "rad") == pytest.approx(3 / 60 * 3.141592653589793 / 180)


def test_no_pint_error_escapes_parse():
    # a pint Quantity of the wrong dimension given directly
    with pytest.raises(InputError):
        units.parse(units.Q_(1.0, "degC"), "rad/s", "f")
    for bad in ["1 degC", "1 degC*s", "2 degC/min"]:
        for unit in ["Hz", "rad/s", "m", "Pa", "K/s"]:
            try:
                units.parse(bad, unit, "f")
            except InputError:
                pass
            except pint.errors.PintError as exc:  # pragma: no cover - the bug
                pytest.fail(f"{bad!r} -> {unit}: pint error escaped: {exc!r}")


@pytest.mark.parametrize("value", ["40 degC", "1 degC*s"])
def test_design_loader_reports_temperature_in_frequency_field(industrial_raw, value):
    industrial_raw["servovalve"]["natural_frequency"] = value
    with pytest.raises(DesignFileError) as e:
        parse_design(industrial_raw, "bad.toml")
    problems = e.value.problems
    assert len(problems) == 1
    assert problems[0].startswith(f"servovalve.natural_frequency = {value} ")
