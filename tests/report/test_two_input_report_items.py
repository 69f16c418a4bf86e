"""The two-input report's small items (issue 14's audit, item 5): the verdict once, power
units by magnitude, no negative zero in the CSV, the path figure names the point it draws,
a negative mean power said as absorbed, each servo's own figures."""

import csv
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from hymac.analysis.two_input import analyse_two_input  # noqa: E402
from hymac.cli import main  # noqa: E402
from hymac.config_two_input import load_two_input  # noqa: E402
from hymac.io import write_csv  # noqa: E402
from hymac.report import two_input_figures as fig  # noqa: E402
from hymac.report.two_input_page import two_input_report  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def press():
    return analyse_two_input(load_two_input(EXAMPLES / "seven-link-press.toml"), points=48)


@pytest.fixture(scope="module")
def path_mode():
    return analyse_two_input(load_two_input(EXAMPLES / "five-bar-path.toml"), points=64)


def test_one_motion_verdict_is_shown_once(tmp_path, press):
    one = replace(press, motions={"drawing": press.motions["drawing"]})
    rep = two_input_report(one)
    assert rep.verdict.headline == "drawing: " + press.motions["drawing"].verdict()
    assert rep.verdict.details == ()
    from hymac.report.two_input_page import write_two_input_report
    html = write_two_input_report(tmp_path, one).read_text()
    shown = [ln for ln in html.splitlines() if "servo needs" in ln and "<meta" not in ln]
    assert len(shown) == 1 and shown[0].count("servo needs") == 1
    # two motions: the headline sums up, the details give each verdict once
    both = two_input_report(press)
    assert len(both.verdict.details) == 2 and "2 motions" in both.verdict.headline


def test_power_unit_by_magnitude(path_mode, press):
    assert fig.power_unit(5391.0) == (1e3, "kW")
    assert fig.power_unit(22.0) == (1.0, "W")
    assert fig.power_unit(0.000615) == (1e-3, "mW")
    assert fig.power_unit(0.0) == (1.0, "W")
    f = fig.torques_and_powers(path_mode.motions["loop"])
    assert f.axes[1].get_ylabel() == "power [W]"          # peaks of 0.6 and 22 W
    assert "kW" not in f.texts[0].get_text()
    f = fig.torques_and_powers(press.motions["dwell_press"])
    assert f.axes[1].get_ylabel() == "power [kW]"


def test_the_path_figure_names_the_point_it_draws(press, path_mode):
    # the press' rod hangs from the joint E (no coupler point given); the path-mode
    # five-bar's point P is 200 mm along and 30 mm across coupler 1
    assert fig.output_path(press.motions["dwell_press"]).axes[0].get_title() == \
        "path of the joint E (the rod's upper pin)"
    assert fig.output_path(path_mode.motions["loop"]).axes[0].get_title() == \
        "path of the coupler point P"


def test_no_negative_zero_in_the_csv(tmp_path, press):
    p = write_csv(tmp_path / "z.csv", {"f": [-0.0, 0.0, -1.5]})
    assert p.read_text().splitlines()[1:] == ["0.0", "0.0", "-1.5"]
    write_csv(tmp_path / "press.csv", press.motions["dwell_press"].columns())
    with (tmp_path / "press.csv").open() as fh:
        cells = [c for row in csv.reader(fh) for c in row]
    assert "-0.0" not in cells


def test_a_negative_mean_power_is_absorbed(press):
    m = press.motions["drawing"]
    neg = replace(m, flywheel={**m.flywheel, "mean_power_W": -0.114})
    assert "absorbs a mean 0.114 W" in neg.verdict() and "supplies" not in neg.verdict()
    assert "supplies a mean" in m.verdict()


def test_each_servo_has_its_own_column(tmp_path, capsys, press):
    # the two-servo machine's figures per servo (the press' peak torque is servo 2's,
    # its peak speed servo 1's: one "two servos" column mixed the two motors), the total
    # only for the figures that add
    assert main(["two-input", str(EXAMPLES / "seven-link-press.toml"), "--motion", "drawing",
                 "--points", "32", "--no-figures", "--out", str(tmp_path / "o"), "-q"]) == 0
    out = capsys.readouterr().out
    assert "root-sum-square" not in out
    head = next(ln for ln in out.splitlines() if "servo 1" in ln and "servo 2" in ln)
    assert head.split() == ["figure", "servo", "servo", "1", "servo", "2", "total", "ratio"]
    m = press.motions["drawing"]
    c = m.comparison()
    sec = next(x for x in two_input_report(press).sections if x.title.startswith("Motion drawing"))
    table = next(t for t in sec.content if hasattr(t, "rows"))
    rows = {r[0]: r[2:] for r in table.rows}
    s = c["two_servo"]
    assert rows["RMS servo torque"] == (c["hybrid"]["servo"]["rms_torque_Nm"],
                                        s["servo_1"]["rms_torque_Nm"],
                                        s["servo_2"]["rms_torque_Nm"], None, None, "exact")
    assert rows["peak servo speed"][1] == s["servo_1"]["peak_speed_rad_s"]
    assert rows["servo peak power (total: installed)"][3] == pytest.approx(
        s["servo_1"]["peak_power_W"] + s["servo_2"]["peak_power_W"])
