"""``hymac two-input``'s selections and counts: an empty motion list is refused as
``hymac analyse --motion ""`` is (issue 14's audit, item 2), and ``--kernel-table`` has one
limit and one message at the command and in the simulation (item 3)."""

from pathlib import Path

import pytest

from hymac import analyse_machine
from hymac._validate import COMMAND_LIMITS
from hymac.cli import main
from hymac.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
PRESS = str(EXAMPLES / "seven-link-press.toml")


@pytest.mark.parametrize("selection", ["", ",", " , ", "dwell_press,dwell_press", "nope"])
def test_the_command_refuses_an_empty_or_bad_motion_list(tmp_path, capsys, selection):
    out = tmp_path / "x"
    assert main(["two-input", PRESS, "--motion", selection, "--points", "32",
                 "--no-figures", "--out", str(out), "-q"]) == 2
    err = capsys.readouterr().err
    assert "--motion" in err and "Traceback" not in err
    assert not (out / "summary.json").exists()


def test_the_slider_crank_command_refuses_it_the_same_way(tmp_path, capsys):
    assert main(["analyse", "--motion", "", "--out", str(tmp_path / "a"), "-q"]) == 2
    assert "must name at least one" in capsys.readouterr().err


@pytest.mark.parametrize("selection", [[], "", ",", [""], ("drawing", "drawing"), ["x"], [3]])
def test_the_front_door_refuses_an_empty_or_bad_selection(selection):
    with pytest.raises(InputError) as e:
        analyse_machine(PRESS, motions=selection, points=32)
    assert e.value.field == "motions"


def test_a_good_selection_is_analysed():
    r = analyse_machine(PRESS, motions=" drawing ,", points=32)
    assert list(r.motions) == ["drawing"]
    assert list(analyse_machine(PRESS, motions="all", points=32).motions) == \
        ["dwell_press", "drawing"]


@pytest.mark.parametrize("cells", [10, 65_537, 500_000, 10_000_000])
def test_kernel_table_has_one_limit_and_one_message(tmp_path, capsys, cells):
    lo, hi, _ = COMMAND_LIMITS[("two-input", "--kernel-table")]
    assert (lo, hi) == (16, 65_536)
    assert main(["two-input", PRESS, "--motion", "drawing", "--points", "32", "--simulate",
                 "1", "--kernel-table", str(cells), "--no-figures",
                 "--out", str(tmp_path / "k"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "--kernel-table" in err
    assert ("must be <= 65,536" in err) if cells > hi else ("must be >= 16" in err)
    assert "None" not in err and "1,000,000" not in err


def test_the_simulation_states_the_same_limit():
    from hymac.analysis.two_input import analyse_two_input
    from hymac.config_two_input import load_two_input
    from hymac.simulation.two_input import simulate_two_input
    from hymac.simulation.two_input_table import build_table
    m = load_two_input(PRESS)
    a = analyse_two_input(m, ["drawing"], 32).motions["drawing"]
    with pytest.raises(InputError) as e:
        simulate_two_input(m, a, cycles=1, kernel_table=500_000)
    assert e.value.field == "kernel_table"
    assert "16 ... 65536" in e.value.constraint and "None" not in e.value.constraint
    with pytest.raises(InputError) as e:
        build_table(0.0, 0.0, None, None, None, 70_000, 0.1)
    assert "16 ... 65536" in e.value.constraint
