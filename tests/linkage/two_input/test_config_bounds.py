"""Drive ratios, shaft inertias and periods of the two-input configuration are bounded to a
plausible range (audit 11, items 3 and 9b): ``servo_drive.reduction = 1e-300`` printed an
RMS torque of inf and wrote a summary that failed its schema; ``period = "1e-9 ms"`` printed
3.9e34 W.  Each is now an InputError naming the field as written, its value and the range."""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from hymac._validate import (MAX_FORCE, MAX_GRAVITY, MAX_LINK_INERTIA, MAX_MASS, MAX_PERIOD,
                             MAX_SHAFT_INERTIA, MIN_PERIOD, REDUCTION_RANGE)
from hymac.config_two_input import parse_two_input
from hymac.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _load(name="seven-link-press.toml"):
    return tomllib.loads((EXAMPLES / name).read_text())


@pytest.mark.parametrize("table", ["servo_drive", "constant_speed_drive"])
@pytest.mark.parametrize("value", [1e-300, 1e-4, 2e3, 1e99])
def test_a_reduction_out_of_range_is_refused(table, value):
    d = _load()
    d[table]["reduction"] = value
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert e.value.field == f"{table}.reduction"
    assert e.value.value == value
    assert "[0.001, 1000]" in e.value.constraint


@pytest.mark.parametrize("value", REDUCTION_RANGE)
def test_the_range_ends_are_accepted(value):
    d = _load()
    d["servo_drive"]["reduction"] = value
    assert parse_two_input(d).servo_drive.reduction == value


def test_a_shaft_inertia_beyond_any_flywheel_is_refused_as_written():
    d = _load()
    d["constant_speed_drive"]["inertia"] = "1e90 kg m^2"
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert (e.value.field, e.value.value) == ("constant_speed_drive.inertia", "1e90 kg m^2")
    assert f"{MAX_SHAFT_INERTIA:g}" in e.value.constraint


@pytest.mark.parametrize("key, value", [("gear_ratio", 1e-300), ("flywheel", "1e50 kg m^2")])
def test_the_ac_constant_drive_is_bounded_too(key, value):
    d = _load()
    d["constant_drive"] = {"motor": "EX-IM 1.5 kW 4p (example)", key: value}
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert e.value.field == f"constant_drive.{key}"


def _path_error(**loop) -> InputError:
    """The error of the path example with its ``[paths.loop]`` keys set to ``loop``."""
    d = _load("five-bar-path.toml")
    d["paths"]["loop"].update(loop)
    with pytest.raises(InputError) as e:
        parse_two_input(d, base_dir=EXAMPLES)
    return e.value


def test_a_path_period_below_the_bound_is_refused_with_it():
    e = _path_error(period="1e-9 ms")
    assert (e.field, e.value) == ("paths.loop.period", "1e-9 ms")
    assert f">= {MIN_PERIOD * 1e3:g} ms" in e.constraint


def test_a_constant_speed_faster_than_the_bound_is_refused():
    # the motor at 5:1: one crank turn in 10 ms is 2 pi 5 / 0.01 = 3141.59 rad/s
    d = _load("five-bar-path.toml")
    d["paths"]["loop"]["constant_speed"] = "1e9 rpm"
    with pytest.raises(InputError) as e:
        parse_two_input(d, base_dir=EXAMPLES)
    assert e.value.field == "paths.loop.constant_speed"
    assert "3141.59 rad/s" in e.value.constraint


def test_a_motion_period_below_the_bound_is_refused():
    d = _load()
    d["motions"] = {"fast": {"period": "2 ms", "segments": [
        {"law": "cycloidal", "t0": "0 ms", "t1": "1 ms", "x0": "0 mm", "x1": "10 mm"},
        {"law": "cycloidal", "t0": "1 ms", "t1": "2 ms", "x0": "10 mm", "x1": "0 mm"}]}}
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert (e.value.field, e.value.value) == ("motions.fast.period", "2 ms")


def test_the_audit_command_exits_2_without_inf(tmp_path):
    text = (EXAMPLES / "seven-link-press.toml").read_text()
    assert "\nreduction = 5\n" in text
    (tmp_path / "r.toml").write_text(text.replace("\nreduction = 5\n", "\nreduction = 1e-300\n"))
    r = subprocess.run([sys.executable, "-m", "hymac", "two-input", str(tmp_path / "r.toml"),
                        "--motion", "dwell_press", "--no-figures", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert "servo_drive.reduction = 1e-300: must lie in [0.001, 1000]" in r.stderr
    assert "inf" not in r.stdout and not (tmp_path / "o" / "summary.json").exists()


def _set(example, where, key, value) -> dict:
    """The example ``example`` with ``key`` of the table at the keys ``where`` set."""
    d = _load(example)
    table = d
    for k in where:
        table = table[k]
    table[key] = value
    return d


# audit 13, item 4: gravity 1e30 m/s^2, a link mass of 1e30 kg, a load of 1e15 N, a link
# inertia of 1e100 kg m^2 and a period of 1e5 s were analysed with exit 0
@pytest.mark.parametrize("example,where,key,value,bound", [
    ("five-bar.toml", ("five_bar",), "gravity", "1e30 m/s^2", MAX_GRAVITY),
    ("five-bar.toml", ("five_bar",), "gravity", "101 m/s^2", MAX_GRAVITY),
    ("five-bar.toml", ("five_bar", "masses", "coupler1"), "mass", "1e30 kg", MAX_MASS),
    ("five-bar.toml", ("five_bar", "masses", "crank1"), "inertia", "1e100 kg m^2",
     MAX_LINK_INERTIA),
    ("seven-link-press.toml", ("seven_link",), "ram_mass", "2e5 kg", MAX_MASS),
])
def test_absurd_physical_inputs_are_refused_as_written(example, where, key, value, bound):
    d = _set(example, where, key, value)
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert (e.value.field, e.value.value) == (".".join(where + (key,)), value)
    assert f"must lie in [0, {bound:g}]" in e.value.constraint


@pytest.mark.parametrize("example,where,key,value", [
    ("five-bar.toml", ("five_bar",), "gravity", f"{MAX_GRAVITY} m/s^2"),
    ("five-bar.toml", ("five_bar", "masses", "coupler1"), "mass", f"{MAX_MASS} kg"),
    ("five-bar.toml", ("five_bar", "masses", "crank1"), "inertia", "0.01 kg m^2"),
])
def test_the_physical_bounds_accept_their_ends(example, where, key, value):
    parse_two_input(_set(example, where, key, value))


def test_a_load_force_beyond_any_press_is_refused_as_written():
    d = _load("five-bar.toml")
    d["motions"]["lift"]["load"]["force"] = ["49 N", "1e15 N"]
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert (e.value.field, e.value.value) == ("motions.lift.load.force[1]", "1e15 N")
    assert f"must lie in [0, {MAX_FORCE:g}] (N: 1 GN" in e.value.constraint
    d["motions"]["lift"]["load"]["force"] = ["49 N", f"{MAX_FORCE:g} N"]
    parse_two_input(d)


def test_a_period_beyond_the_slow_bound_is_refused():
    e = _path_error(period="1e5 s")
    assert (e.field, e.value) == ("paths.loop.period", "1e5 s")
    assert f"<= {MAX_PERIOD:g} s" in e.constraint
    e = _path_error(constant_speed="0.01 rpm")         # a crank turn in 500 min at 5:1
    assert e.field == "paths.loop.constant_speed"
    assert "one crank turn in 100 s" in e.constraint


# audit 13, item 5: name = {a = 1} titled the report "{'a': 1}"
@pytest.mark.parametrize("value", [{"a": 1}, 3, ["x"], "", "   ", "A" * 201, "a\x1b[2Jb"])
def test_the_machine_name_must_be_a_one_line_string(value):
    d = _load("five-bar.toml")
    d["name"] = value
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert (e.value.field, e.value.value) == ("name", value)
    assert "must be a string of 1 to 200 characters" in e.value.constraint
    d["name"] = "Kire\u00e7ci's five-bar"
    assert parse_two_input(d).name == "Kire\u00e7ci's five-bar"
    del d["name"]
    assert parse_two_input(d, name="five-bar").name == "five-bar"


def test_a_full_width_length_is_refused_not_read():
    d = _load("five-bar.toml")
    d["five_bar"]["crank1"] = "\uff16\uff10 mm"
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert (e.value.field, e.value.value) == ("five_bar.crank1", "\uff16\uff10 mm")
    assert "U+FF16" in e.value.constraint


def test_a_full_width_number_in_a_points_file_is_refused(tmp_path):
    csv = (EXAMPLES / "five-bar-path.csv").read_text().splitlines()
    i = next(k for k, line in enumerate(csv) if line[:1].isdigit() or line[:1] == "-")
    x, y = csv[i].split(",")
    csv[i] = x.replace("0", "\uff10", 1) + "," + y
    assert "\uff10" in csv[i]
    (tmp_path / "five-bar-path.csv").write_text("\n".join(csv) + "\n")
    with pytest.raises(InputError) as e:
        parse_two_input(_load("five-bar-path.toml"), base_dir=tmp_path)
    assert e.value.field == "paths.loop.points_file"
    assert e.value.value == f"five-bar-path.csv, line {i + 1}"
    assert "U+FF10" in e.value.constraint


# audit 14: a U+202E right-to-left override in the name reached the report's title
# (escaped, yet shown reversed); every bidi control, format and control character is refused
@pytest.mark.parametrize("char, category", [("\u202e", "Cf"), ("\u2066", "Cf"),
                                            ("\u200b", "Cf"), ("\u200f", "Cf"),
                                            ("\ufeff", "Cf"), ("\x85", "Cc"),
                                            ("\x07", "Cc"), ("\u2028", "Zl")])
def test_a_format_or_control_character_in_the_name_is_refused_by_code_point(char, category):
    d = _load("five-bar.toml")
    d["name"] = f"five{char}bar"
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert (e.value.field, e.value.value) == ("name", d["name"])
    assert "must be a string of 1 to 200 characters" in e.value.constraint
    assert f"character 5 is U+{ord(char):04X}" in e.value.constraint
    assert f"category {category}" in e.value.constraint
    assert char not in str(e.value)                     # the message shows it escaped


def test_the_rig_name_is_held_to_the_same_rule():
    # the one check of both machine files' names (config.py and config_two_input.py)
    from hymac._validate import title
    with pytest.raises(InputError) as e:
        title("name", "rig\u202eoops")
    assert e.value.field == "name" and "U+202E RIGHT-TO-LEFT OVERRIDE" in e.value.constraint
    assert title("name", "Kire\u00e7ci \u0627\u0644\u0622\u0644\u0629") == \
        "Kire\u00e7ci \u0627\u0644\u0622\u0644\u0629"    # right-to-left letters are fine
