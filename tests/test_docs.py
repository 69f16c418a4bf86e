"""The documentation (issue "One front door", item 3): the Sphinx API reference builds with
warnings as errors, and the tutorial's code runs and computes the numbers its text quotes."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def test_the_reference_builds_without_warnings(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    out = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q",
                          "-b", "html", str(DOCS), str(tmp_path / "html")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    html = (tmp_path / "html" / "api.html").read_text()
    for name in ("hymac.api.with_motion", "hymac.api.simulate", "hymac.report.frames.to_dataframe",
                 "hymac.rig.Rig", "hymac.drives.pmsm.PMSM",
                 "hymac.drives.drive_catalogue.load_drive_catalogue",
                 "hymac.studies.drive_sizing.size_drives",
                 "hymac.linkage.two_input.base.TwoInputLinkage",
                 "hymac.analysis.two_input.analyse_two_input",
                 "hymac.simulation.results.SimulationResults"):
        assert f'id="{name}"' in html, name
    assert (tmp_path / "html" / "tutorial.html").is_file()


def _tutorial_code() -> list[str]:
    text = (DOCS / "tutorial.rst").read_text()
    blocks = re.findall(r"^\.\. code-block:: python\n\n((?:    .*\n|\n)+)", text, re.M)
    return [re.sub(r"^    ", "", b, flags=re.M) for b in blocks]


def test_the_tutorial_runs_and_its_numbers_hold(capsys):
    pytest.importorskip("pandas")
    blocks = _tutorial_code()
    assert len(blocks) == 6
    ns: dict = {}
    for i, code in enumerate(blocks):
        exec(compile(code, f"docs/tutorial.rst block {i + 1}", "exec"), ns)
    capsys.readouterr()
    warnings = ns["result"].motions["feed"].warnings
    assert [w.split(" (a knot)")[0] for w in warnings] == ["at t = 0 ms", "at t = 250 ms"]
    assert all("the crank acceleration jumps" in w for w in warnings)
    t = ns["table"]
    assert round(ns["ratio"], 2) == 0.28
    assert round(t.loc["hybrid", "peak_power_W"]) == 19 and round(t.loc["programmable", "peak_power_W"]) == 68
    assert round(t.loc["hybrid", "peak_speed_rad_s"]) == 11
    assert round(t.loc["programmable", "peak_speed_rad_s"]) == 32
    assert t.loc["hybrid", "peak_torque_Nm"] == pytest.approx(t.loc["programmable", "peak_torque_Nm"], rel=1e-12)
    assert round(t.loc["reversed", "peak_power_W"] / t.loc["programmable", "peak_power_W"]) == 17
    assert t.loc["reversed", "ratio_to"] == "reversed-programmable"
    assert round(t.loc["reversed", "peak_power_W"] / 100) == 11          # "1.1 kW"
    req = ns["req"]
    assert round(req.loc["constant_speed_motor", "constant_speed_rad_s"]) == 113
    assert round(req.loc["constant_speed_motor", "torque_rms_Nm"], 2) == 0.15
    s = ns["s"]
    assert s["cycles_to_steady_state"] is not None and s["cycles_to_steady_state"] <= 30
    rms_design = t.loc["hybrid", "rms_torque_Nm"]
    assert abs(s["servo"]["torque_Nm"]["rms"] / rms_design - 1) < 0.05
    assert 0.01 < s["following_error_rad"]["max"] < 0.1          # "a few tens of mrad"
    assert "smaller servo" in ns["verdict"]["rating"]
