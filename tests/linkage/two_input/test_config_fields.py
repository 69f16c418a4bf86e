"""Errors of the two-input configuration name the field the user wrote (issue 14's audit,
item 4): the motion's period under its motion, the link lengths that keep the linkage from
assembling (the reach of each dyad), the output with its unit, the path file's line."""

import math
import shutil
import tomllib
from pathlib import Path

import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input, parse_two_input
from hymac.errors import HymacError, InputError

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _press(**edits):
    d = tomllib.loads((EXAMPLES / "seven-link-press.toml").read_text())
    for k, v in edits.items():
        d["seven_link"][k] = v
    return d


def test_a_bad_period_is_named_under_its_motion():
    d = _press()
    d["motions"]["dwell_press"]["period"] = "1e9 s"
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert e.value.field == "motions.dwell_press.period"


@pytest.mark.parametrize("edit, field, words", [
    # the press: ram pin P at x = 291.7 mm at the start, the guide at 150 mm: 141.7 mm away
    ({"rod": "10 mm"}, "seven_link.rod", ["141.691 mm away", "seven_link.guide = 150 mm"]),
    ({"guide": "5 m"}, "seven_link.rod", ["4708.31 mm away", "seven_link.guide = 5000 mm"]),
    # the crank pins C, D are 289.9 mm apart; couplers 320 and 20 mm: |b1 - b2| = 300 mm
    ({"coupler2": "20 mm"}, "seven_link.coupler1 - seven_link.coupler2", ["289.9 mm"]),
    ({"ground": "1 m"}, "seven_link.coupler1 + seven_link.coupler2", ["580 mm"]),
])
def test_the_length_that_keeps_the_linkage_from_assembling_is_named(edit, field, words):
    with pytest.raises(InputError) as e:
        parse_two_input(_press(**edit))
    assert e.value.field == field
    assert "crank2_start = 22.9 deg" in e.value.constraint
    for w in words:
        assert w in e.value.constraint or w in str(e.value.value)


def test_the_reach_numbers_are_the_geometry():
    # C = a1 e(q1), D = (d, 0) + a2 e(q2): the distance the message states, by hand
    d = _press(coupler2="20 mm")
    q1, q2 = math.radians(43.2), math.radians(22.9)
    span = math.hypot(0.3 + 0.05 * math.cos(q2) - 0.08 * math.cos(q1),
                      0.05 * math.sin(q2) - 0.08 * math.sin(q1))
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert f"{span * 1e3:.6g} mm" in e.value.constraint


def test_a_motion_refusal_gives_the_output_with_its_unit():
    m = parse_two_input(_press(coupler1="60 mm"))
    with pytest.raises(HymacError) as e:
        analyse_two_input(m, ["dwell_press"], 32)
    text = str(e.value)
    # the segment end beyond the output's range is named (audit 14, item 4), in mm
    assert e.value.field == "motions.dwell_press.segments[0].x1"
    assert e.value.value.endswith(" mm") and "the link lengths" in text
    assert " mm cannot be reached" in text and "ranges over [" in text and "mm]" in text


def test_a_segment_end_out_of_reach_is_named_with_its_value(tmp_path):
    # audit 14, item 4: x1 = "600 mm" (for 60 mm) said "motions.lift = 't = 37.5 ms'"
    text = (EXAMPLES / "five-bar.toml").read_text()
    typo = text.replace('x0 = "0 mm", x1 = "60 mm"}', 'x0 = "0 mm", x1 = "600 mm"}', 1)
    assert typo != text
    (tmp_path / "m.toml").write_text(typo)
    with pytest.raises(HymacError) as e:
        analyse_two_input(load_two_input(tmp_path / "m.toml"), ["lift"], 64)
    assert (e.value.field, e.value.value) == ("motions.lift.segments[0].x1", "600 mm")
    assert e.value.constraint.startswith("at t = ") and "cannot be reached" in str(e.value)
    assert "ranges over [" in str(e.value)


@pytest.mark.parametrize("bad", ["nan,0.2", "0.1,inf", "0.1"])
def test_a_bad_path_line_names_the_file_and_the_line(tmp_path, bad):
    shutil.copy(EXAMPLES / "five-bar-path.toml", tmp_path / "p.toml")
    lines = (EXAMPLES / "five-bar-path.csv").read_text().splitlines()
    lines[9] = bad
    (tmp_path / "five-bar-path.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as e:
        load_two_input(tmp_path / "p.toml")
    assert e.value.field == "paths.loop.points_file"
    assert str(e.value.value).endswith("five-bar-path.csv, line 10")
    assert "finite" in e.value.constraint or "two numbers" in e.value.constraint
