"""hymac.report.frames: DataFrames of the analysis, simulation and sizing results hold the
result's own numbers under unit-named columns; without pandas, a one-line error names the
extra."""

import math
import sys

import numpy as np
import pytest

import hymac
from hymac.analysis.analyse import comparison
from hymac.analysis.two_input import peak
from hymac.errors import InputError
from hymac.report import frames

pd = pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def result():
    return hymac.analyse(None, "rr,rdr", points=72)


def test_series_are_the_result_arrays(result):
    m = result.motions["rr"]
    df = hymac.to_dataframe(result, "series", motion="rr")
    assert df.index.name == "t_s" and np.array_equal(df.index.to_numpy(), m.t)
    assert np.array_equal(df["crank_torque_Nm"].to_numpy(), m.crank_torque)
    assert np.array_equal(df["servo_power_hybrid_W"].to_numpy(), m.arrangements["hybrid"].servo.power)
    assert np.array_equal(df["constant_motor_speed_reversed_rad_s"].to_numpy(),
                          m.arrangements["reversed"].constant_speed_motor.speed)
    assert len(df) == 72
    # a MotionAnalysis alone needs no motion name
    assert hymac.to_dataframe(m).equals(df)


def test_series_of_several_motions_needs_a_name(result):
    with pytest.raises(InputError, match="^motion"):
        hymac.to_dataframe(result, "series")
    with pytest.raises(InputError, match="^motion = 'nope'"):
        hymac.to_dataframe(result, "comparison", motion="nope")


def test_comparison_is_the_7_4_table(result):
    df = hymac.to_dataframe(result, "comparison")
    assert list(df.index.names) == ["motion", "arrangement"]
    for name in ("rr", "rdr"):
        for arr, row in comparison(result.motions[name]).items():
            for k, v in row.items():
                got = df.loc[(name, arr), k]
                if isinstance(v, str):                 # how obtained, the ratio's basis
                    assert got == v, k
                elif v is None:
                    assert np.isnan(got), k
                else:
                    assert got == pytest.approx(v, rel=0, abs=0), k
    assert (df.xs("programmable", level="arrangement")["peak_power_ratio"] == 1.0).all()


def test_requirements_match_the_summary(result):
    df = hymac.to_dataframe(result, "requirements")
    s = result.summary()["motions"]["rr"]["arrangements"]["hybrid"]
    row = df.loc[("rr", "hybrid", "servo")]
    assert row["torque_rms_Nm"] == pytest.approx(s["servo"]["torque_Nm"]["rms"], rel=1e-15)
    assert row["energy_regenerating_J"] == s["servo"]["energy_J"]["regenerating"]
    assert row["constant_speed_rad_s"] == s["constant_speed_rad_s"]
    # the programmable drive has no constant-speed motor; constant has no servo
    assert ("rr", "programmable", "constant_speed_motor") not in df.index
    assert ("rr", "constant", "servo") not in df.index


def test_simulation_series():
    run = hymac.simulate(None, "rr", cycles=1)
    df = hymac.to_dataframe(run)
    assert np.array_equal(df.index.to_numpy(), run.time)
    assert np.array_equal(df["torque2_Nm"].to_numpy(), run.series["torque2"])
    assert np.array_equal(df["following_error_rad"].to_numpy(), run.series["following_error"])
    with pytest.raises(InputError, match="^table = 'comparison'"):
        hymac.to_dataframe(run, "comparison")


def test_sizing_choices():
    res = hymac.size(None, motions="rr", points=72)
    df = hymac.to_dataframe(res)
    sel = res.motions["rr"].servo["hybrid"]
    assert df.loc[("rr", "hybrid", "servo"), "chosen"] == sel.chosen.motor.name
    assert df.loc[("rr", "hybrid", "servo"), "candidates"] == len(sel.candidates)


def test_an_unknown_result_is_refused():
    with pytest.raises(InputError, match="^result = 'dict'"):
        hymac.to_dataframe({})


def test_without_pandas_the_extra_is_named(monkeypatch, result):
    monkeypatch.setitem(sys.modules, "pandas", None)     # import pandas -> ImportError
    with pytest.raises(InputError) as err:
        frames.to_dataframe(result, "comparison")
    assert "pip install 'hymac[dataframe]'" in str(err.value)
    assert "\n" not in str(err.value)


@pytest.fixture(scope="module")
def press():
    return hymac.analyse_machine(None, points=96)       # the bundled seven-link press


def test_two_input_series_are_the_csv_columns(press):
    m = press.motions["drawing"]
    df = hymac.to_dataframe(press, "series", motion="drawing")
    cols = m.columns()
    assert df.index.name == "t_s" and np.array_equal(df.index.to_numpy(), cols["t_s"])
    assert list(df.columns) == [k for k in cols if k != "t_s"]
    assert np.array_equal(df["servo_power_W"].to_numpy(), m.hybrid["servo"].power)
    assert hymac.to_dataframe(m).equals(df)              # the motion alone needs no name
    with pytest.raises(InputError, match="^motion"):
        hymac.to_dataframe(press, "series")


def test_two_input_comparison_is_the_hybrid_against_two_servos(press):
    # one row per servo, each with its own figures (never the largest of two motors)
    df = hymac.to_dataframe(press, "comparison")
    assert list(df.index.names) == ["motion", "arrangement", "servo"]
    for name, m in press.motions.items():
        c = m.comparison()
        for drive, servo in (("hybrid", "servo"), ("two_servo", "servo_1"),
                             ("two_servo", "servo_2")):
            for k, v in c[drive][servo].items():
                assert df.loc[(name, drive, servo), k] == v
        assert df.loc[(name, "two_servo", "servo_1"), "peak_torque_Nm"] == peak(
            m.two_servo["servo_1"], "torque")
        for k, r in c["ratio"].items():
            assert df.loc[(name, "hybrid", "servo"), f"{k}_ratio"] == pytest.approx(r, rel=1e-15)
            assert math.isnan(df.loc[(name, "two_servo", "servo_1"), f"{k}_ratio"])


def test_two_input_simulation_series(press):
    from hymac.simulation.two_input_output import simulation_columns

    sim = hymac.simulate_machine(None, "drawing", drive="ideal", cycles=1, points=96)
    df = hymac.to_dataframe(sim)
    cols = simulation_columns(sim)
    assert np.array_equal(df.index.to_numpy(), cols["t_s"])
    assert np.array_equal(df["following_error_rad"].to_numpy(), cols["following_error_rad"])


def test_drive_sizing_choices_are_the_summary(tmp_path):
    result = hymac.size(None, "drives-example.toml", "rr", points=90)
    df = hymac.to_dataframe(result)
    assert list(df.index.names) == ["motion", "arrangement", "role"]
    summary = result.summary()["motions"]["rr"]["arrangements"]
    for arr, a in summary.items():
        chosen = a["servo"]["chosen"]
        row = df.loc[("rr", arr, "servo")]
        assert row["chosen"] == chosen["motor"] and row["gearbox"] == chosen["gearbox"]
        assert row["cost"] == chosen["cost"]
        for check, margin in chosen["margins"].items():
            assert row[f"margin_{check}"] == margin
        if a.get("constant_speed_motor"):
            cs = a["constant_speed_motor"]["chosen"]
            assert df.loc[("rr", arr, "constant_speed_motor"), "chosen"] == cs["motor"]
