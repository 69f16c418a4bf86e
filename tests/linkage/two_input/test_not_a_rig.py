"""A two-input machine file given to a rig command or to ``hymac.load_rig`` is named as
such, with the command and the Python functions that read it (not a missing
``[slider_crank]``), exit 2."""

from pathlib import Path

import pytest

import hymac
from hymac.cli import main
from hymac.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.mark.parametrize("command", ["analyse", "simulate", "size"])
def test_rig_commands_name_the_two_input_command(tmp_path, capsys, command):
    f = EXAMPLES / "five-bar.toml"
    assert main([command, str(f), "--out", str(tmp_path / "o"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "slider_crank = None" not in err and "required but missing" not in err
    assert f"hymac two-input {f}" in err and "five_bar = '[five_bar]'" in err


def test_load_rig_names_the_python_functions_and_they_work():
    f = str(EXAMPLES / "seven-link-press.toml")
    with pytest.raises(InputError) as e:
        hymac.load_rig(f)
    assert e.value.field == "seven_link" and "two-input machine" in e.value.constraint
    call = ("hymac.analysis.two_input.analyse_two_input("
            f"hymac.config_two_input.load_two_input({f!r}))")
    assert call in e.value.constraint
    # the named call runs as written
    from hymac.config_two_input import load_two_input
    from hymac.analysis.two_input import analyse_two_input
    machine = load_two_input(f)
    assert analyse_two_input(machine, points=32).motions


@pytest.mark.parametrize("file, table, motion", [("five-bar.toml", "five_bar", "lift"),
                                                 ("seven-link-press.toml", "seven_link",
                                                  "dwell_press")])
def test_an_unreachable_motion_names_the_fields_the_user_wrote(tmp_path, capsys, file, table,
                                                               motion):
    # the other assembly mode cannot reach the designed output: the error names the motion's
    # table and the assembly field as written, not the internal 'motion'
    text = (EXAMPLES / file).read_text()
    assert "\nassembly = 1" in text
    f = tmp_path / file
    f.write_text(text.replace("\nassembly = 1", "\nassembly = -1"))
    assert main(["two-input", str(f), "--points", "120", "--frames", "0", "--no-figures",
                 "--out", str(tmp_path / "o"), "-q"]) == 2
    err = capsys.readouterr().err
    # the field named: the segment end the output cannot reach (study14), with the time
    assert f"motions.{motion}.segments[" in err and " at t = " in err
    assert "motion = 't" not in err
    assert f"{table}.assembly = -1" in err and "Traceback" not in err
