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
