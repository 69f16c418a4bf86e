"""One run for ``hymac two-input --simulate`` and ``hymac.simulate_machine``
(:mod:`hymac.simulation.two_input_machine`): the same drives for the same TOML, the same
checks on the result (the stroke warning, the output error's bound), the integrator the
summary and report name, and the last cycle's periodicity."""

import json
from pathlib import Path

import numpy as np
import pytest

import hymac
from hymac.analysis.two_input import analyse_two_input
from hymac.cli import main
from hymac.errors import InputError
from hymac.simulation.two_input_machine import plan_run

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
PRESS = EXAMPLES / "seven-link-press.toml"
PATH = EXAMPLES / "five-bar-path.toml"


def _press_ac(tmp_path) -> Path:
    """The bundled press with its commented ``[servo]`` / ``[constant_drive]`` tables on (the
    audit's ``press-ac.toml``)."""
    text = PRESS.read_text()
    for key in ("[servo]", "motor = \"Siemens", "[constant_drive]", "motor = \"EX-IM",
                "supply = \"mains\""):
        assert f"# {key}" in text
        text = text.replace(f"# {key}", key)
    p = tmp_path / "press-ac.toml"
    p.write_text(text)
    return p


def _cli(tmp_path, *argv):
    out = tmp_path / "out"
    assert main(["two-input", *map(str, argv), "--no-figures", "--frames", "0", "--out",
                 str(out), "-q"]) == 0
    return out, json.loads((out / "summary.json").read_text())


def test_the_api_runs_the_commands_drives_and_gives_its_numbers(tmp_path, validator):
    # before: the command ran ac (both tables), simulate_machine hard-coded "dc"
    toml = _press_ac(tmp_path)
    out, s = _cli(tmp_path, toml, "--motion", "dwell_press", "--points", "90",
                  "--simulate", "2")
    validator.validate(s)
    cli = s["motions"]["dwell_press"]["simulation"]
    api = hymac.simulate_machine(toml, "dwell_press", cycles=2, points=90)
    assert cli["model"] == api.model == "ac"
    # the same run: the same numbers, to the JSON's round trip of a float (exact)
    assert cli["output_error_m"]["max"] == api.tracking_error
    torque = cli["servo"]["torque_Nm"]        # the last crank turn's at every step
    assert (torque["min"], torque["max"]) == (api.peaks.servo_torque.min.value,
                                              api.peaks.servo_torque.max.value)
    assert cli["constant_speed_fluctuation"] == api.speed_fluctuation
    assert cli.get("warnings", []) == list(api.warnings)
    assert cli["settling"] == json.loads(json.dumps(api.settling.to_dict()))
    assert plan_run(hymac.load_machine(toml), 2).drive == "ac"


def test_the_api_carries_the_stroke_warning_and_the_bound():
    # before: simulate_machine(...).warnings == () while the command warned.  The dc and
    # the ideal loops feed the load forward at the state and no longer overshoot; the dc
    # loop by phase does (104 mm), and its excursion is what the warning names
    from hymac.simulation.two_input_dc import simulate_two_input_dc
    from hymac.simulation.two_input_stroke import excursion_warnings
    mach = hymac.load_machine(PRESS)
    an = analyse_two_input(mach, ["dwell_press"]).motions["dwell_press"]
    by_phase = simulate_two_input_dc(mach, an, cycles=2, load_feedforward="phase")
    assert any("past the designed stroke's end at 100 mm" in w
               for w in excursion_warnings(by_phase, an))
    d = hymac.simulate_machine(PRESS, "dwell_press", drive="dc", cycles=2)
    assert not any("past the designed stroke" in w for w in d.warnings)
    r = hymac.simulate_machine(PRESS, "dwell_press", drive="ideal", cycles=2)
    assert not any("past the designed stroke" in w for w in r.warnings)
    assert r.accuracy is not None and r.accuracy.steps == r.steps == 720
    assert r.accuracy.bound > 0


def test_the_api_takes_the_commands_integration_options():
    r = hymac.simulate_machine(PATH, "loop", cycles=1, points=120, integrator="dopri5",
                               tolerance=1e-7)
    assert r.model == "ideal" and r.integrator == "dopri5" and r.tolerance == 1e-7
    assert r.evaluations > 0 and r.accuracy is None      # the step control holds its error
    t = hymac.simulate_machine(PATH, "loop", cycles=1, points=120, kernel_table=480)
    assert t.model == "ideal" and t.terms != "exact"      # the table, or why not
    with pytest.raises(InputError, match="^tolerance = 1e-07: is for integrator"):
        hymac.simulate_machine(PATH, "loop", cycles=1, tolerance=1e-7, integrator="rk4")
    with pytest.raises(InputError, match="^integrator = 'dopri5': is for drive 'ideal'"):
        hymac.simulate_machine(PATH, "loop", cycles=1, drive="dc", integrator="dopri5")
    with pytest.raises(InputError, match="^cycles = 51"):
        hymac.simulate_machine(PATH, "loop", cycles=51)


def test_an_adaptive_run_is_labelled_by_its_integrator(tmp_path, validator):
    # before: the report said "RK4 steps per cycle 720" and the summary steps_per_cycle: 720
    out, s = _cli(tmp_path, PATH, "--points", "120", "--simulate", "1", "--integrator",
                  "dopri5", "--tolerance", "1e-7")
    validator.validate(s)
    sim = s["motions"]["loop"]["simulation"]
    assert sim["integrator"] == "dopri5" and sim["tolerance"] == 1e-7
    assert sim["evaluations"] > 0 and "steps_per_cycle" not in sim
    html = (out / "report.html").read_text()
    assert "RK4 steps per cycle" not in html
    assert "dopri5 (adaptive step)" in html and "tolerance (rtol = atol)" in html


def test_an_rk4_run_states_its_steps(tmp_path, validator):
    out, s = _cli(tmp_path, PATH, "--points", "120", "--simulate", "1", "--drive", "ideal")
    validator.validate(s)
    sim = s["motions"]["loop"]["simulation"]
    assert sim["integrator"] == "rk4" and sim["steps_per_cycle"] == 720
    assert "tolerance" not in sim
    assert "RK4 steps per cycle" in (out / "report.html").read_text()


def test_the_press_settles_after_three_cycles_and_two_are_not_judged(tmp_path, capsys,
                                                                      validator):
    # the audit saw the output error move 6.24 mm (2 cycles) -> 6.76 mm (3): the process
    # load's switches were not located then (the step that held the 20 kN jump erred at
    # first order); located, the last cycle repeats the one before to well within the limit
    r = hymac.simulate_machine(PRESS, "dwell_press", drive="ideal", cycles=3)
    assert r.settling.settled is True and r.settling.turns == (1, 2, 3)
    assert r.settling.drift_bounded and r.settling.verdict == "settled"
    assert abs(r.settling.output_error - r.settling.output_error_before) \
        <= r.settling.output_error_limit
    assert not any(w.startswith("the last simulated cycle") for w in r.warnings)
    # two cycles: turn 2 repeats turn 1 within the limits, but two turns bound no drift
    # (before: "settled"); the verdict says what was measured, and warns
    two = hymac.simulate_machine(PRESS, "dwell_press", drive="ideal", cycles=2)
    assert two.settling.consecutive is True and two.settling.settled is None
    assert two.settling.verdict == "drift not bounded"
    assert any(w.startswith("the last simulated cycle is not judged settled")
               for w in two.warnings)
    out, s = _cli(tmp_path, PRESS, "--motion", "dwell_press", "--simulate", "2", "--drive",
                  "ideal")
    validator.validate(s)
    sim = s["motions"]["dwell_press"]["simulation"]
    assert sim["settling"]["settled"] is None and sim["settling"]["cycles_compared"] == [1, 2]
    assert sim["settling"]["verdict"] == "drift not bounded"
    assert sim["settling"]["consecutive_settled"] is True
    assert sim["settling"]["basis"] == "crank turn"
    assert sim["settling"]["output_error_m"]["last"] == two.settling.output_error
    assert "periodicity [dwell_press simulation]" not in capsys.readouterr().out
    assert "not judged: settled between the last two turns; drift not bounded" in \
        (out / "report.html").read_text()


def test_the_drive_is_decided_once():
    press = hymac.load_machine(PRESS)
    assert plan_run(press, 1).drive == "dc"                     # no [servo] table
    assert plan_run(press, 1, kernel_table=720).drive == "ideal"
    assert plan_run(press, 1, integrator="dop853").drive == "ideal"
    with pytest.raises(InputError) as e:
        plan_run(press, 1, "ac")
    assert e.value.field == "servo_drive"
    with pytest.raises(InputError) as e:
        plan_run(press, 1, "ideal", motors="rig.toml")
    assert e.value.field == "motors"


def test_the_command_names_its_options(tmp_path, capsys):
    rc = main(["two-input", str(PRESS), "--motion", "drawing", "--points", "32", "--simulate",
               "1", "--drive", "ideal", "--motors", "rig.toml", "--no-figures", "--out",
               str(tmp_path / "o")])
    assert rc == 2 and "--motors" in capsys.readouterr().err


def test_a_passage_at_the_cycles_end_shows_as_its_start():
    # the press' type-I passage 0.036 ms before the 600 ms cycle's end showed "t = 600 ms"
    from hymac.linkage.two_input.singularity import SingularityEvent
    e = SingularityEvent(0.5999639, "inverse_constant", -4.7e-4, True)
    assert e.describe().startswith("at t = 600 ms")                  # no cycle given
    assert e.describe(0.6).startswith("at t = 0 ms (the cycle's end) passes through")
    assert SingularityEvent(0.3195, "inverse_constant", 3.5e-3, True).describe(
        0.6).startswith("at t = 319.5 ms")
    a = hymac.analyse_machine(PRESS, "dwell_press").motions["dwell_press"]
    assert not any(w.startswith("at t = 600 ms") for w in a.warnings)
    # located on the motion (audit 11, item 1) the passage prints to 6 digits, 599.964 ms
    assert any(w.startswith("at t = 599.964 ms passes through") for w in a.warnings)
    assert SingularityEvent(0.59999999, "inverse_constant", 0.0, True, obtained="exact").describe(
        0.6).startswith("at t = 0 ms (the cycle's end) passes through")


@pytest.mark.parametrize("value", ['"1e30 deg"', '"361 deg"', '"-7 rad"'])
def test_a_start_angle_beyond_a_turn_is_refused_as_written(tmp_path, value):
    from hymac.config_two_input import load_two_input
    text = PRESS.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("crank1_start"))
    p = tmp_path / "p.toml"
    p.write_text(text.replace(line, f"crank1_start = {value}"))
    with pytest.raises(InputError) as e:
        load_two_input(p)
    assert e.value.field.endswith("crank1_start") and e.value.value == value.strip('"')
    assert "360 deg" in e.value.constraint


def test_a_load_position_error_shows_the_value_as_written(tmp_path):
    from hymac.config_two_input import load_two_input
    text = PRESS.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("load = {position"))
    p = tmp_path / "p.toml"
    p.write_text(text.replace(line, 'load = {position = ["99 mm", "95 mm", "100 mm"], '
                                    'force = ["20 kN", "20 kN", "0 kN"], stroke = "rise"}'))
    with pytest.raises(InputError) as e:
        load_two_input(p)
    assert e.value.field.endswith("load.position[1]") and e.value.value == "95 mm"


def test_the_press_peak_no_longer_creeps_with_the_crank_s_slip():
    # the ideal press: its crank slips -2.84e-4 rad a design period for ever (its motor's
    # droop), and the sampled servo peak of each design period crept -0.0182 N m a cycle
    # (the step grid sliding along q1 beside the load's 20 kN step; ratio ~1, which the
    # windows' slide correction took off only to first order).  Per crank turn, with the
    # one-sided limit at the located step, the peak's change is O(h^2): measured 4e-5 N m
    press = hymac.load_machine(PRESS)
    runs = [hymac.simulate_machine(press, "dwell_press", drive="ideal", cycles=n)
            for n in (3, 5)]
    for r in runs:
        s = r.settling
        assert s.settled and s.drift_bounded
        assert -3e-4 < s.phase_slip < -2.7e-4
        assert abs(s.servo_peak_torque - s.servo_peak_torque_before) < 1e-3   # was 0.0182
        assert s.remaining_drift[1] == 0.0                           # below the drift floor
        assert abs(s.start_speed_change[0]) < 1e-6                   # rad/s, same crank angle
        # the turn's peak is the one-sided limit at the step: at or above every sample
        assert s.servo_peak_torque >= float(np.max(np.abs(r.servo_torque)))
    assert runs[1].settling.turns == (3, 4, 5)


def test_the_ac_press_peak_is_tested_per_crank_turn(tmp_path, validator):
    """The ac press (measured 2026-12-18): the induction motor's slip moves the crank 0.196
    rad a design period ahead.  Per design period at 360 samples the peak sat on the
    cascade's ringing after the load step (12, 89, 106, 62, 94 N m on five samples 1 deg
    apart), the window's slide was worth 179 N m, and the peak was "NOT TESTED".  Per crank
    turn at every current-loop sample (9,311 a turn) the peaks of turns 1 ... 3 are 114.63,
    113.62, 113.49 N m: the last change -0.133 N m against the limit 1.13 N m, tested."""
    out, summary = _cli(tmp_path, _press_ac(tmp_path), "--motion", "dwell_press",
                        "--simulate", "3")
    validator.validate(summary)
    sim = summary["motions"]["dwell_press"]["simulation"]
    s = sim["settling"]
    assert s["settled"] is True and s["basis"] == "crank turn"
    assert s["cycles_compared"] == [2, 3] and s["drift"]["cycles_compared"] == [1, 2, 3]
    assert s["drift"]["bounded"] is True
    assert 0.19 < s["phase_slip_rad"] < 0.2                # rad a design period, ahead
    assert s["turn_time_s"] < 0.6                          # the crank ahead: shorter turns
    peak = s["servo_peak_torque_Nm"]
    change = abs(peak["last"] - peak["before"])
    assert change <= 0.01 * peak["last"] == s["drift"]["servo_peak_torque_Nm"]["limit"]
    # measured 0.133 N m on 0ae0f05's kernels and 0.414 N m since the loop's closed-form
    # inverse (a few ulps a right-hand side): the cascade's clock is not locked to the
    # crank, so the peak jitters from turn to turn (113.1 ... 113.9 N m over turns 2-10),
    # by no more than the run's own jitter floor, the held torque's largest change over a
    # current-loop sample beside its peak sample (measured 4.1 N m)
    assert 0.0 < change <= s["servo_peak_jitter_Nm"]
    # every figure has its jitter floor (the output error's and the fluctuation's over one
    # position-loop period), held to the larger of it and the limit
    for key, fig in (("output_error_jitter_m", "output_error_m"),
                     ("servo_peak_jitter_Nm", "servo_peak_torque_Nm"),
                     ("constant_speed_fluctuation_jitter", "constant_speed_fluctuation")):
        d = s["drift"][fig]
        assert s[key] > 0.0 and d["held_to"] == max(d["limit"], s[key])
    # the every-sample peak is the run's own and the one the summary gives (before: the
    # report's 360 samples', 106.1 N m): above the CSV's samples
    torque = sim["servo"]["torque_Nm"]
    assert peak["last"] == max(abs(torque["min"]), abs(torque["max"]))
    assert sim["output_error_m"]["max"] == s["output_error_m"]["last"]
    assert sim["constant_speed_fluctuation"] == s["constant_speed_fluctuation"]["last"]
    import csv
    with open(out / "dwell_press-simulation.csv") as f:
        sampled = max(abs(float(r["servo_torque_Nm"])) for r in csv.DictReader(f))
    assert peak["last"] > sampled + 5.0                    # measured 113.5 against 106.1
    assert "NOT TESTED" not in s["obtained"] and "tested" not in peak
