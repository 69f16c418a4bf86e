"""One validation for every command (issue 11, item 4): the rig is checked once at load,
with the names the user wrote; implausible but finite machines get a named warning and
values that would overflow are refused."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from hymac.cli import main
from hymac.config import load_rig
from hymac.errors import HymacWarning, InputError

RIG = (Path(__file__).resolve().parents[1] / "src/hymac/data/thesis-rig.toml").read_text()


def _rig(tmp_path, old, new):
    assert old in RIG
    p = tmp_path / "rig.toml"
    p.write_text(RIG.replace(old, new, 1))
    return p


@pytest.mark.parametrize("old,new,field", [
    ("inertia = 0.0012 ", "inertia = 0 ", "servo_motor.inertia"),
    ("inductance = 0.0001 ", "inductance = 0 ", "servo_motor.inductance"),
    ("latch_poll_rate_hz = 2000", "latch_poll_rate_hz = 0", "controller.latch_poll_rate_hz"),
    ("latch_poll_rate_hz = 2000", "latch_poll_rate_hz = -5", "controller.latch_poll_rate_hz"),
    ("dac_bits = 12", "dac_bits = 99999999999999999999", "controller.dac_bits"),
    ("rated_speed_rpm = 3000", 'rated_speed_rpm = 3000\nrated_speed = "3000 rpm"',
     "servo_motor.rated_speed_rpm"),
    ("lumped_mass_slider = 1.3532", "lumped_mass_slider = 1e300", "slider_crank.lumped_mass_slider"),
])
def test_rig_refused_at_load_with_the_field_written(tmp_path, old, new, field):
    p = _rig(tmp_path, old, new)
    with pytest.raises(InputError) as info:
        load_rig(p)
    assert info.value.field == field


def test_knot_errors_name_the_table_cell(tmp_path):
    row = "  [0.330, 0.120, 0.00, -14.00],"
    p = _rig(tmp_path, row, '  [0.330, 0.120, 0.00, "abc"],')
    with pytest.raises(InputError, match=r"motions\.rrd\.knots\[3\]\[3\]"):
        load_rig(p)


def test_every_command_refuses_the_same_rig(tmp_path, capsys):
    p = _rig(tmp_path, "inertia = 0.0012 ", "inertia = 0 ")
    for command in ("analyse", "simulate", "control"):
        assert main([command, str(p), "--out", str(tmp_path / command), "-q", "--no-figures"]) == 2
        assert "servo_motor.inertia = 0" in capsys.readouterr().err


@pytest.mark.parametrize("argv,needle", [
    (["analyse", "--motion", ""], "--motion = ''"),
    (["analyse", "--motion", ",,"], "--motion"),
    (["analyse", "--motion", "rr,rr"], "twice"),
    (["simulate", "--efficiency", "2"], "--efficiency = 2"),
])
def test_options_are_named_as_written(tmp_path, capsys, argv, needle):
    assert main([*argv, "--out", str(tmp_path / "o"), "-q"]) == 2
    assert needle in capsys.readouterr().err


def test_a_number_option_that_is_not_a_number_is_a_usage_error(tmp_path, capsys):
    # refused while parsing (the one number grammar, tests/test_cli_numbers.py), exit 2
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "--efficiency", "nan", "--out", str(tmp_path / "o"), "-q"])
    assert exit_.value.code == 2
    assert "argument --efficiency: 'nan': must be a number" in capsys.readouterr().err


@pytest.mark.parametrize("old,new,needle", [
    ("rod_length = 0.20 ", "rod_length = 0.0600012 ", "crank_radius / rod_length = 0.99998"),
    ("basic_ratio = 0.739285714285714", "basic_ratio = 0.999", "differential.basic_ratio = 0.999"),
])
def test_implausible_machines_warn_by_name(tmp_path, old, new, needle):
    p = _rig(tmp_path, old, new)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_rig(p)
    msgs = [str(w.message) for w in caught if issubclass(w.category, HymacWarning)]
    assert any(needle in m for m in msgs), msgs


def test_the_thesis_rig_is_plausible():
    with warnings.catch_warnings():
        warnings.simplefilter("error", HymacWarning)
        load_rig(None)
