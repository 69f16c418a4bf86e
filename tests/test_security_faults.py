"""Faults (issue 11, item 6 of 'what a user can rely on'): one run per output folder,
Ctrl-C on a sweep is one line, and an optimiser verdict tells the truth."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from hymac.cli import main
from hymac.errors import InputError
from hymac.io import atomic_write_text, output_lock
from hymac.studies.command import _report_optimum

ROOT = Path(__file__).resolve().parents[1]


def test_two_runs_into_one_folder_are_refused(tmp_path, capsys):
    out = tmp_path / "out"
    with output_lock(out):
        assert main(["motion", "--out", str(out), "--no-figures", "-q"]) == 2
        err = capsys.readouterr().err
        assert f"pid {os.getpid()}" in err and "another hymac run" in err
        with pytest.raises(InputError, match="another hymac run"):
            with output_lock(out):
                pass
    # released: the next run proceeds
    assert main(["motion", "--out", str(out), "--no-figures", "-q"]) == 0


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "summary.json"
    target.write_text("old")

    with pytest.raises(TypeError):
        atomic_write_text(target, 12345)        # not text: nothing replaced
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def _result(feasible: bool, success: bool, interrupted: bool = False, value: float = 1.5,
            converged=None):
    rec = {"x": [1.0], "feasible": feasible, "servo_peak_power_W": value}
    return SimpleNamespace(objectives=["servo_peak_power_W"], fields=["a"], base=rec, best=rec,
                           success=success, interrupted=interrupted, converged=converged,
                           message="The solution does not satisfy the constraints",
                           archive=[dict(rec, error="")], outside=(), at_bounds=lambda: ())


@pytest.mark.parametrize("feasible,success,interrupted,converged,status,verdict", [
    (True, True, False, True, 0, "Feasible optimum"),
    (True, True, False, False, 0, "did not report convergence"),
    (False, False, False, False, 3, "No feasible optimum"),
    (True, False, False, False, 3, "No feasible optimum"),
    (False, False, True, None, 130, "does not meet the constraints"),
])
def test_optimiser_verdict_tells_the_truth(capsys, feasible, success, interrupted, converged,
                                           status, verdict):
    """The printed verdict is the report's (one decision for both), the optimiser's own
    words under it; never "feasible" above an optimiser that says the constraints fail."""
    from hymac.studies.optimise_report import optimisation_verdict

    result = _result(feasible, success, interrupted, converged=converged)
    assert _report_optimum(result, Path("o")) == status
    out = capsys.readouterr().out
    assert verdict in out
    if status == 0:
        assert optimisation_verdict(result).headline in out
    else:
        assert "Feasible optimum" not in out
    assert "The solution does not satisfy the constraints" in out
    assert "success" not in out.replace("successful", "")


def test_non_finite_figures_are_not_printed_as_numbers(capsys):
    assert _report_optimum(_result(False, False, value=float("nan")), Path("o")) == 3
    out = capsys.readouterr().out
    assert "nan" not in out and "n/a" in out


def test_ctrl_c_on_a_sweep_is_one_line(tmp_path):
    """SIGINT to the whole process group (a terminal's Ctrl-C) while the local Dask cluster
    computes: exit 130, 'hymac: interrupted', no traceback, no worker left running."""
    study = ROOT / "examples/studies/rr-knots-lhs.toml"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    err = tmp_path / "err.txt"
    with open(err, "w") as fh:
        p = subprocess.Popen([sys.executable, "-m", "hymac", "sweep", str(study), "--out",
                              str(tmp_path / "o"), "--no-figures"], env=env, stderr=fh,
                             stdout=subprocess.DEVNULL, start_new_session=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        deadline = time.monotonic() + 120
        while " 1/10 " not in err.read_text() and time.monotonic() < deadline:
            time.sleep(0.5)
        # the first chunk is done: the cluster is up and the workers are computing
        os.killpg(p.pid, signal.SIGINT)
        rc = p.wait(timeout=120)
    text = err.read_text()
    if rc == 0:
        pytest.skip("the sweep finished before the interrupt")
    assert rc == 130, text[-2000:]
    assert "Traceback" not in text and "ERROR" not in text
    assert text.strip().splitlines()[-1] == "hymac: interrupted"


def test_stale_outputs_of_a_previous_run_are_removed(tmp_path):
    out = tmp_path / "out"
    assert main(["motion", "--out", str(out), "--no-figures", "-q"]) == 0
    first = {p.name for p in out.iterdir()}
    assert {"rr-motion.csv", "rdr-motion.csv", "manifest.json"} <= first
    (out / "my-notes.txt").write_text("the user's own file")
    assert main(["motion", "--motion", "rr", "--out", str(out), "--no-figures", "-q"]) == 0
    now = {p.name for p in out.iterdir()}
    assert "rdr-motion.csv" not in now and "rr-motion.csv" in now
    assert "my-notes.txt" in now                      # not hymac's: never touched
    import json
    manifest = json.loads((out / "manifest.json").read_text())
    # --no-figures still writes the report (saying its figures were skipped) and the index
    assert set(manifest["files"]) == {"rr-motion.csv", "report.html", "index.html"}
    assert "--motion rr" in manifest["command"]
