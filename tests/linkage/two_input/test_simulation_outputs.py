"""``hymac two-input --simulate``: the last cycle as a CSV that reads back, and a
``simulation`` entry per motion in summary.json that validates against the package schema
and agrees with the CSV it names."""

import copy
import csv
import json
from html import unescape

import numpy as np
import pytest

jsonschema = pytest.importorskip("jsonschema")

from hymac.cli import main  # noqa: E402
from hymac.results.figures import summary_schema  # noqa: E402


def _validator():
    schema = summary_schema()
    return jsonschema.Draft202012Validator({"$defs": schema["$defs"],
                                            "$ref": "#/$defs/two_input_simulation"})


@pytest.fixture(scope="module", params=["ideal", "dc"])
def run(tmp_path_factory, request):
    out = tmp_path_factory.mktemp(f"sim-{request.param}")
    assert main(["two-input", "--motion", "drawing", "--simulate", "2", "--points", "180",
                 "--drive", request.param, "--no-figures", "--out", str(out), "-q"]) == 0
    return request.param, out, json.loads((out / "summary.json").read_text())


def _read(path):
    with path.open() as fh:
        rows = list(csv.reader(fh))
    return {k: np.array([float(r[i]) for r in rows[1:]]) for i, k in enumerate(rows[0])}


def test_the_csv_reads_back_and_the_summary_agrees(run):
    model, out, s = run
    sim = s["motions"]["drawing"]["simulation"]
    assert sim["model"] == model
    cols = _read(out / sim["csv"])
    for k in ("t_s", "q1_rad", "w1_rad_s", "q2_rad", "q2_command_rad", "following_error_rad",
              "u_m", "u_design_m", "servo_torque_Nm", "servo_speed_rad_s", "servo_power_W",
              "cs_motor_torque_Nm", "cs_motor_speed_rad_s"):
        assert k in cols and np.all(np.isfinite(cols[k])), k
    if model == "dc":
        for k in ("servo_current_A", "servo_voltage_V", "cs_motor_current_A", "cs_motor_voltage_V"):
            assert k in cols, k
    # the last of 2 cycles of 600 ms
    assert cols["t_s"][0] == pytest.approx(0.6) and cols["t_s"][-1] < 1.2
    # the extremes are the last crank turn's at every step (hymac.simulation.two_input_peaks),
    # the settling check's "last", one value; the CSV's samples are the design period's and
    # miss between them (on `drawing` by under 1 %: measured)
    q = sim["servo"]["torque_Nm"]
    st = sim["settling"]
    assert max(-q["min"], q["max"]) == st["servo_peak_torque_Nm"]["last"]
    assert sim["output_error_m"]["max"] == st["output_error_m"]["last"]
    assert sim["constant_speed_fluctuation"] == st["constant_speed_fluctuation"]["last"]
    assert "every RK4 step" in sim["output_error_m"]["obtained"]
    assert q["max"] == pytest.approx(cols["servo_torque_Nm"].max(), rel=1e-2)
    assert q["min"] == pytest.approx(cols["servo_torque_Nm"].min(), rel=1e-2)
    # the following error too is the turn's at every step (the CSV's samples within 1 %)
    assert sim["following_error_rad"]["max"] == pytest.approx(
        np.abs(cols["following_error_rad"]).max(), rel=1e-2)
    assert sim["following_error_rad"]["obtained"].startswith("the last crank turn (2) at "
                                                             "every RK4 step")
    np.testing.assert_allclose(cols["servo_power_W"],
                               cols["servo_torque_Nm"] * cols["servo_speed_rad_s"], rtol=1e-12)
    w1 = cols["w1_rad_s"]
    assert sim["constant_speed_fluctuation"] == pytest.approx((w1.max() - w1.min()) / w1.mean(),
                                                              rel=1e-2)


def test_the_report_says_how_the_peaks_were_obtained(run):
    _, out, s = run
    sampling = s["motions"]["drawing"]["simulation"]["servo"]["torque_Nm"]["extremes"]["max"]
    html = unescape((out / "report.html").read_text())
    assert "peaks and RMS obtained" in html and sampling["sampling"] in html


def test_the_entry_validates_and_the_schema_is_not_vacuous(run):
    model, _, s = run
    v = _validator()
    sim = s["motions"]["drawing"]["simulation"]
    v.validate(sim)
    bad = copy.deepcopy(sim)
    del bad["servo"]["torque_Nm"]["rms"]
    assert not v.is_valid(bad)
    bad = copy.deepcopy(sim)
    bad["model"] = "magic"
    assert not v.is_valid(bad)
    if model == "dc":
        bad = copy.deepcopy(sim)
        del bad["energy"]["closure_J"]
        assert not v.is_valid(bad)


@pytest.mark.parametrize("extra, field", [(["--motors", "/nonexistent/rig.toml"], "--motors"),
                                          (["--drive", "dc", "--kernel-table", "288"],
                                           "--kernel-table")])
def test_bad_simulation_options_name_their_option(tmp_path, capsys, extra, field):
    assert main(["two-input", "--motion", "drawing", "--points", "72", "--simulate", "1",
                 *extra, "--no-figures", "--out", str(tmp_path / "x"), "-q"]) == 2
    assert field in capsys.readouterr().err
