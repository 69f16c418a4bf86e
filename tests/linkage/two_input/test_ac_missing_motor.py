"""``hymac two-input --drive ac`` without a motor for a side: the error is a user's, the
option and the TOML key to give, with a motor of the bundled catalogue that passes the
sizing's static checks on the machine (it said "a servo_drive (ServoDrive) or servo_motor
NAME", the Python API's names, and suggested none)."""

from pathlib import Path

import hymac
from hymac.cli import main
from hymac.drives.drive_catalogue import load_drive_catalogue

FIVE_BAR = Path(__file__).resolve().parents[3] / "examples" / "five-bar.toml"


def test_the_missing_servo_motor_is_named_by_its_option_with_an_example(tmp_path, capsys):
    rc = main(["two-input", str(FIVE_BAR), "--simulate", "1", "--drive", "ac", "-q",
               "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "--servo-motor NAME or [servo] motor = NAME" in err
    assert "ServoDrive" not in err and "servo_motor NAME" not in err
    assert "hymac two-input-size" in err
    # the example is a catalogue PMSM, the one the static checks pass
    from hymac.studies.two_input_drive_sizing import suggested_ac_motors
    got = suggested_ac_motors(hymac.load_machine(FIVE_BAR))
    names = {s.name for s in load_drive_catalogue().servos}
    assert got["servo"] in names and f'--servo-motor "{got["servo"]}"' in err
    assert not (tmp_path / "o").exists()                # refused: nothing written


def test_the_missing_induction_motor_likewise(tmp_path, capsys):
    servo = "Siemens 1FK7034-2AK7"
    rc = main(["two-input", str(FIVE_BAR), "--simulate", "1", "--drive", "ac", "-q",
               "--servo-motor", servo, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "--constant-motor NAME or [constant_drive] motor = NAME" in err
    assert "ConstantDrive" not in err
    names = {e.name for e in load_drive_catalogue().inductions}
    assert any(f'--constant-motor "{n}"' in err for n in names)


def test_both_missing_motors_are_named_in_one_error(tmp_path, capsys):
    # neither --servo-motor nor --constant-motor (nor TOML tables): one run names both,
    # each with its suggested catalogue motor (it took two runs, one motor at a time)
    rc = main(["two-input", str(FIVE_BAR), "--simulate", "2", "--drive", "ac", "-q",
               "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "--servo-motor NAME or [servo] motor = NAME" in err
    assert "--constant-motor NAME or [constant_drive] motor = NAME" in err
    from hymac.studies.two_input_drive_sizing import suggested_ac_motors
    got = suggested_ac_motors(hymac.load_machine(FIVE_BAR))
    assert f'--servo-motor "{got["servo"]}"' in err
    assert f'--constant-motor "{got["constant"]}"' in err
    assert not (tmp_path / "o").exists()
