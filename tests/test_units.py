"""Unit conversion at the config edge."""

import math

import pytest

from hymac.errors import InputError
from hymac.units import to_si


@pytest.mark.parametrize("value, dim, expected", [
    (0.06, "length", 0.06), ("60 mm", "length", 0.06), ("6 cm", "length", 0.06),
    ("300 ms", "time", 0.3), ("1500 rpm", "angular_speed", 1500 * 2 * math.pi / 60),
    ("90 deg", "angle", math.pi / 2), ("40 mH", "inductance", 0.04), (3, "torque", 3.0),
    ("1e-3 kg m^2", "inertia", 1e-3), ("-0.8 m/s", "speed", -0.8),
])
def test_to_si(value, dim, expected):
    assert to_si("f", value, dim) == pytest.approx(expected)


@pytest.mark.parametrize("value, match", [
    ("60 furlongs", "unknown unit 'furlongs'"), ("sixty mm", "must be a number"),
    (True, "not true/false"), ([1], "must be a number"), (float("nan"), "finite"),
    ("5", "a number in a string needs its unit"),        # was "unknown unit ''"
])
def test_to_si_errors_name_the_field(value, match):
    with pytest.raises(InputError, match=match) as e:
        to_si("slider_crank.crank_radius", value, "length")
    assert "slider_crank.crank_radius" in str(e.value)


@pytest.mark.parametrize("value, bad", [
    ("\uff16\uff10 mm", "\uff16"),        # full-width digits: float() reads them as 60
    ("6\u0660 mm", "\u0660"),             # an Arabic-Indic zero
    ("60 \uff4d\uff4d", "\uff4d"),        # a full-width unit
    ("60\u00a0mm", "\u00a0"),             # a no-break space
])
def test_a_quantity_refuses_look_alike_characters_as_expressions_do(value, bad):
    # audit 13: crank1 = "６０ mm" was read as 60 mm; expressions.py refused such text
    with pytest.raises(InputError) as e:
        to_si("five_bar.crank1", value, "length")
    assert (e.value.field, e.value.value) == ("five_bar.crank1", value)
    assert e.value.constraint.startswith(f"contains the character {bad!r} "
                                         f"(U+{ord(bad):04X}); a quantity is written in ASCII")


def test_the_datasheet_unit_signs_are_still_read():
    assert to_si("f", "3 kg\u00b7cm\u00b2", "inertia") == pytest.approx(3e-4)
    assert to_si("f", "2 \u00b5m", "length") == pytest.approx(2e-6)
    assert to_si("f", "1.5 \u03a9", "resistance") == pytest.approx(1.5)
