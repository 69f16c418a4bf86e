"""Datasheet spellings of units read through pint (issue "One front door", item 6), with the
field-naming errors of the table spellings.  Expected values are the exact definitions:
1 in = 0.0254 m, 1 lbf = 0.45359237 kg x 9.80665 m/s^2, 1 ozf = 1 lbf / 16, 1 rpm =
2 pi / 60 rad/s (tolerance: 1e-15 relative, a few rounding steps)."""

import math

import pytest

from hymac.errors import InputError
from hymac.units import DIMENSIONS, to_si

LBF = 0.45359237 * 9.80665
RPM = 2 * math.pi / 60


@pytest.mark.parametrize("value, dim, expected", [
    ("3000 min^-1", "angular_speed", 3000 * RPM),
    ("3000 min⁻¹", "angular_speed", 3000 * RPM),
    ("3000 1/min", "angular_speed", 3000 * RPM),
    ("3000 RPM", "angular_speed", 3000 * RPM),
    ("50 1/s", "angular_speed", 50 * 2 * math.pi),
    ("2 N·m", "torque", 2.0),
    ("3200 mNm", "torque", 3.2),
    ("1.5 kg·cm²", "inertia", 1.5e-4),
    ("0.02 kg*m2", "inertia", 0.02),
    ("10 lbf in", "torque", 10 * LBF * 0.0254),
    ("40 oz in", "torque", 40 * LBF / 16 * 0.0254),
    ("2.5 in", "length", 0.0635),
    ("0.5 N·m/A", "torque_constant", 0.5),
    ("300 µm", "length", 3e-4),
    ("9.81 m/s²", "acceleration", 9.81),
    ("2 Ω", "resistance", 2.0),
])
def test_datasheet_spellings(value, dim, expected):
    assert to_si("motor.x", value, dim) == pytest.approx(expected, rel=1e-15, abs=0)


def test_table_spellings_keep_their_exact_factors():
    for dim, units in DIMENSIONS.items():
        for unit, factor in units.items():
            if unit:
                assert to_si("f", f"2 {unit}", dim) == 2 * factor


@pytest.mark.parametrize("value, dim", [
    ("12 kg", "length"), ("3000 N m", "angular_speed"), ("5 in", "torque"),
    ("3 rad", "ratio"), ("2 N m/rad", "torque"), ("5 1/s", "angle"),
    ("60 furlongs", "length"), ("1 kg-m", "inertia"), ("2 m^^2", "length"),
])
def test_wrong_dimensions_and_unknown_names_name_the_field(value, dim):
    with pytest.raises(InputError) as e:
        to_si("servo_motor.rated_torque", value, dim)
    msg = str(e.value)
    assert msg.startswith("servo_motor.rated_torque = ") and "unknown unit" in msg
    kind = dim.replace("_", " ")
    assert f"for {'an' if kind[0] in 'aeiou' else 'a'} {kind};" in msg      # "an angle"


def test_a_datasheet_rig_loads(tmp_path):
    """A rig whose motor data are written as on datasheets loads to the same numbers."""
    from hymac.config import load_rig
    from importlib import resources
    text = resources.files("hymac.data").joinpath("thesis-rig.toml").read_text()
    ref = load_rig()
    kt = ref.servo_motor.torque_constant
    marker = "[servo_motor]"
    assert marker in text
    lines = text.split(marker, 1)
    body = lines[1].split("\n[", 1)
    import re
    new = re.sub(r"(?m)^torque_constant\s*=.*$", f'torque_constant = "{kt * 1000!r} mNm/A"', body[0])
    path = tmp_path / "rig.toml"
    path.write_text(lines[0] + marker + new + "\n[" + body[1])
    rig = load_rig(path)
    assert rig.servo_motor.torque_constant == pytest.approx(kt, rel=1e-15)
