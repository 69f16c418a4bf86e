"""summary.json of the sub-commands against the schema shipped in the package."""

import copy
import json

import pytest

jsonschema = pytest.importorskip("jsonschema")

from hymac.cli import main  # noqa: E402



def _run(tmp_path, argv):
    out = tmp_path / argv[0]
    assert main([*argv, "--out", str(out), "-q"]) == 0
    return json.loads((out / "summary.json").read_text())


def test_analyse_summary_validates(tmp_path, validator):
    s = _run(tmp_path, ["analyse", "--no-figures"])
    validator.validate(s)
    hyb = s["motions"]["rr"]["arrangements"]["hybrid"]["servo"]
    assert hyb["energy_J"]["regenerating"] > 0                    # README: positive
    rc = s["motions"]["rr"]["reversed_comparison"]
    assert rc["ratios"]["reversed/hybrid"]["speed"] == pytest.approx(rc["gear_ratio"], rel=1e-9)
    # the schema is not vacuous: the old sign convention and a missing 'obtained' fail
    bad = copy.deepcopy(s)
    bad["motions"]["rr"]["arrangements"]["hybrid"]["servo"]["energy_J"]["regenerating"] = -1.06
    assert not validator.is_valid(bad)
    bad = copy.deepcopy(s)
    del bad["motions"]["rr"]["arrangements"]["hybrid"]["servo"]["torque_Nm"]["obtained"]
    assert not validator.is_valid(bad)


def test_simulate_summary_validates_and_keys_by_motion_and_arrangement(tmp_path, validator):
    s = _run(tmp_path, ["simulate", "--motion", "rr", "--cycles", "1", "--no-figures"])
    validator.validate(s)
    run = s["motions"]["rr"]["arrangements"]["hybrid"]["cam"]
    assert run["run"] == "rr-hybrid-cam"
    assert run["servo"]["torque_Nm"]["obtained"] == "exact"
    assert run["servo"]["energy_J"]["regenerating"] > 0
    bad = copy.deepcopy(s)
    bad["rr-hybrid-cam"] = run                                    # the old run-name keys
    del bad["motions"]
    assert not validator.is_valid(bad)


@pytest.mark.parametrize("argv", [
    ["control", "--motion", "rr", "--cycles", "1", "--no-figures"],
    ["tune", "--motion", "rr", "--cycles", "3", "--gains", "0.5", "--no-robust", "--no-figures"],
])
def test_control_and_tune_summaries_validate(tmp_path, validator, argv):
    s = _run(tmp_path, argv)
    validator.validate(s)
    assert set(s["motions"]["rr"]["arrangements"]) == {"hybrid"}


def test_size_summary_validates(tmp_path, validator):
    out = tmp_path / "size"
    assert main(["size", "--motion", "rr", "--no-figures", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    validator.validate(s)
    duty = s["motions"]["rr"]["arrangements"]["hybrid"]["servo"]["duty"]
    assert duty["figures"]["energy_J"]["regenerating"] > 0



def test_sweep_and_optimise_summaries_validate(tmp_path, validator, small_studies):
    sweep, optimise = small_studies
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "sw"),
                 "--scheduler", "synchronous", "-q"]) == 0
    s = json.loads((tmp_path / "sw" / "summary.json").read_text())
    validator.validate(s)
    assert s["motions"]["rr"]["arrangements"]["hybrid"]["designs"] == 2
    assert all("sampled at 90 points a cycle" in v or "exact" in v for v in s["obtained"].values())
    assert main(["optimise", str(optimise), "--out", str(tmp_path / "op"),
                 "--no-figures"]) == 0
    s = json.loads((tmp_path / "op" / "summary.json").read_text())
    validator.validate(s)
    assert s["motions"]["rr"]["arrangements"]["hybrid"]["best"] == s["best"]


def test_bondgraph_summary_validates(tmp_path, validator):
    # a model summary (causality, states, cross-checks), the schema's second form
    out = tmp_path / "bg"
    assert main(["bondgraph", "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    validator.validate(s)
    assert "motions" not in s and s["status"] == "ok"
    assert not validator.is_valid({"status": "ok"})     # neither form


def test_export_cam_fits_the_schema(tmp_path, validator):
    s = _run(tmp_path, ["export-cam", "--motion", "rr", "--format", "csv,sew"])
    validator.validate(s)
    entry = s["motions"]["rr"]["arrangements"]["hybrid"]
    assert set(entry) == {"cam-csv", "cam-sew"}
    assert not validator.is_valid({"motions": {"rr": {"arrangements": {"hybrid": {"cam-csv": {}}}}}})




@pytest.mark.parametrize("config", [None, "five-bar.toml"])
def test_two_input_summary_validates_keyed_by_arrangement(tmp_path, validator, config):
    # the bundled seven-link press and the five-bar example: motions.<m>.arrangements.<arr>
    # like every other command, the drives under the names of hymac analyse
    from hymac.examples_command import examples_root
    argv = ["two-input"] + ([] if config is None else [str(examples_root() / config)])
    s = _run(tmp_path, [*argv, "--points", "32", "--frames", "0", "--no-figures"])
    validator.validate(s)
    for name, m in s["motions"].items():
        arr = m["arrangements"]
        assert set(arr) == {"hybrid", "two_servo"}
        assert set(arr["hybrid"]) >= {"servo", "constant_speed_motor", "flywheel"}
        assert set(arr["two_servo"]) >= {"servo", "servo_1"}
        # one quantity, one name: the crank-2 servo is the same drive in both arrangements
        assert arr["hybrid"]["servo"] == arr["two_servo"]["servo"]
        assert m["comparison"]["hybrid"]["servo"]["peak_torque_Nm"] == pytest.approx(
            max(abs(arr["hybrid"]["servo"]["torque_Nm"][k]) for k in ("min", "max")))
    # the shape before (drives beside the arrangements) fails
    bad = copy.deepcopy(s)
    for m in bad["motions"].values():
        m["hybrid"] = m.pop("arrangements")["hybrid"]
    assert not validator.is_valid(bad)
