"""The example scripts (``examples/scripts``, copied by ``hymac examples``) run as a user
runs them, outside the source tree, and print what the API computes."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pd = pytest.importorskip("pandas", reason="the scripts use the 'dataframe' extra")

import hymac  # noqa: E402

SCRIPTS = Path(__file__).resolve().parents[1] / "examples" / "scripts"


def _run(name, tmp_path):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, str(SCRIPTS / name), str(out)], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return run.stdout, out


def test_every_script_is_tested_here():
    assert sorted(p.name for p in SCRIPTS.glob("*.py")) == ["compare_arrangements.py",
                                                           "new_motion_closed_loop.py"]


def test_compare_arrangements_prints_the_tables_ratios(tmp_path):
    stdout, out = _run("compare_arrangements.py", tmp_path)
    table = pd.read_csv(out / "comparison.csv", index_col=[0, 1])
    api = hymac.to_dataframe(hymac.analyse(hymac.load_rig()), "comparison")
    assert np.allclose(table["peak_power_W"].to_numpy(), api["peak_power_W"].to_numpy(),
                       rtol=1e-12)
    for motion in ("rr", "rdr", "rrd"):
        line = next(ln for ln in stdout.splitlines() if ln.startswith(motion + " "))
        ratio = float(line.split()[3])
        expected = api.loc[(motion, "hybrid"), "peak_power_W"] / \
            api.loc[(motion, "programmable"), "peak_power_W"]
        assert ratio == pytest.approx(expected, abs=5e-4)          # printed to 3 decimals
        assert ("hybrid's servo" in line) == (expected < 1.0)
    # the thesis' finding (7.4): the hybrid pays off for R-R, not for the dwell motions
    assert "hybrid's servo" in stdout.splitlines()[1]


def test_new_motion_closed_loop_writes_the_run_it_prints(tmp_path):
    stdout, out = _run("new_motion_closed_loop.py", tmp_path)
    series = pd.read_csv(out / "feed-simulation.csv", index_col=0)
    assert series.index.name == "t_s" and series.index[-1] == pytest.approx(0.8, abs=1e-9)
    m = re.search(r"slider error at most ([\d.]+) mm", stdout)
    # the summary's maximum is over the last cycle; the CSV holds both cycles
    last = series.loc[series.index >= 0.4 - 1e-12, "slider_error_m"].abs().max()
    assert float(m.group(1)) == pytest.approx(last * 1e3, abs=5e-4)
