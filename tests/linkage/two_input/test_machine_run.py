"""One run for ``hymac two-input --simulate`` and ``hymac.simulate_machine``
(:mod:`hymac.simulation.two_input_machine`): the same drives for the same TOML, the same
checks on the result (the stroke warning, the output error's bound), the integrator the
summary and report name, and the last cycle's periodicity."""

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import hymac
from hymac.analysis.two_input import analyse_two_input
from hymac.cli import main
from hymac.errors import InputError
from hymac.simulation.two_input_machine import (SETTLE_SHARE, SETTLE_STROKE_SHARE, plan_run,
                                                settling)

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
    torque = cli["servo"]["torque_Nm"]
    assert (torque["min"], torque["max"]) == (float(api.servo_torque.min()),
                                              float(api.servo_torque.max()))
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


def _sim(e, torque, fluct, w1=10.0, w2=1.0, cycles=2):
    return SimpleNamespace(tracking_error=e, servo_torque=np.array([0.0, -torque]),
                           speed_fluctuation=fluct, w1=np.array([w1]), w2=np.array([w2]),
                           cycles=cycles, q1=np.array([2.0 * np.pi * cycles]))


def test_a_geometric_approach_is_bounded_and_a_slow_drift_is_caught():
    # the drift test (module docstring of two_input_machine, *Drift*): figures approaching
    # their periodic values as x_n = x_inf + c lambda^n have the remaining drift
    # |d_n| rho / (1 - rho) = |x_n - x_inf| exactly (rho = lambda); a steady creep passes
    # the consecutive test but bounds nothing (rho = 1)
    analysis = SimpleNamespace(x=np.array([0.0, 0.1]), path=None)      # a 100 mm stroke
    lam, c = 0.4, 4e-4

    def run(n, creep=0.0):
        if creep:
            return _sim(5e-3 + creep * n, 100.0, 0.04, cycles=n)
        return _sim(5e-3 + c * lam ** n, 100.0 + 1e3 * c * lam ** n, 0.04, cycles=n)
    s = settling(run(5), run(4), analysis, run(3))
    assert s.settled and s.drift_bounded
    assert s.contraction[0] == pytest.approx(lam, rel=1e-9)
    assert s.remaining_drift[0] == pytest.approx(c * lam ** 5, rel=1e-9)
    assert s.remaining_drift[1] == pytest.approx(1e3 * c * lam ** 5, rel=1e-9)
    assert s.remaining_drift[2] == 0.0 and s.contraction[2] != s.contraction[2]   # floor
    d = s.to_dict()["drift"]
    assert d["cycles_compared"] == [3, 4, 5] and d["bounded"] is True
    assert d["constant_speed_fluctuation"]["ratio"] is None
    # a creep of 0.5 of the limit a cycle: consecutive cycles agree, the drift does not
    creep = 0.5 * SETTLE_STROKE_SHARE * 0.1
    slow = settling(run(5, creep), run(4, creep), analysis, run(3, creep))
    assert abs(slow.output_error - slow.output_error_before) < slow.output_error_limit
    assert slow.settled is False and not slow.drift_bounded
    assert slow.remaining_drift[0] == float("inf")
    assert slow.to_dict()["drift"]["output_error_m"]["remaining"] is None
    assert "still drifts" in slow.warning() and "beyond the limits" in slow.text()
    # two cycles: not bounded, and said so
    two = settling(run(6), run(5), analysis)
    assert two.settled and two.to_dict()["drift"] is None
    assert "drift not bounded" in two.text()


def test_the_press_creep_is_the_window_s_slide_not_a_drift():
    # the ideal press at 3 cycles: the dwell press' sampled servo peak creeps by ~0.018 N m
    # a cycle (ratio ~1) because its constant-speed crank slips -2.84e-4 rad a cycle
    # against the time window (module docstring of two_input_machine, *Window*): the state
    # is periodic in the crank angle -- the slip and the crank's speed at the window's
    # start the same cycle after cycle -- and the peak's slope beside it times the slip is
    # the creep (0.0187 against 0.0182 N m), so the check calls it settled
    press = hymac.load_machine(PRESS)
    r = hymac.simulate_machine(press, "drawing", drive="ideal", cycles=3)
    assert r.settling.settled and r.settling.drift_bounded
    runs = [hymac.simulate_machine(press, "dwell_press", drive="ideal", cycles=n)
            for n in (3, 4, 5)]
    d = runs[0].settling
    assert d.settled and d.drift_bounded
    slips = [x.settling.phase_slip for x in runs]
    assert -3e-4 < slips[0] < -2.7e-4 and np.ptp(slips) < 1e-8
    assert max(abs(x.settling.start_speed_change[0]) for x in runs) < 1e-6     # rad/s
    creep = np.diff([float(np.max(np.abs(x.servo_torque))) for x in runs])
    assert np.all(creep < 0) and np.ptp(creep) < 1e-3
    for x in runs:
        slide = x.settling.peak_slide[0]
        change = abs(x.settling.servo_peak_torque - x.settling.servo_peak_torque_before)
        assert change <= slide <= 1.1 * change


def test_a_change_beyond_the_window_s_slide_is_still_a_drift():
    # the slide excuses only the slope times the slip: a peak creeping by 1.5x that a cycle
    # (and a contraction of 1) is caught; 0.9x of it is settled
    analysis = SimpleNamespace(x=np.array([0.0, 0.1]), path=None)
    slip, slope = -1e-3, 500.0                   # [rad], [N m/rad]: the slide 0.5 N m

    def run(n, per_cycle):
        q = 2.0 * np.pi * (n - 1) + n * slip + np.array([0.0, 0.01, 0.02])
        peak = 100.0 - per_cycle * n
        return SimpleNamespace(tracking_error=5e-3, speed_fluctuation=0.04,
                               servo_torque=np.array([0.0, -peak, -peak + slope * 0.01]),
                               w1=np.array([10.0]), w2=np.array([1.0]), cycles=n, q1=q)
    ok = settling(run(5, 0.45), run(4, 0.45), analysis, run(3, 0.45))
    assert ok.peak_slide == pytest.approx((0.5, 0.5), rel=1e-9)
    assert ok.settled and ok.remaining_drift[1] == 0.0
    creep = settling(run(5, 0.75), run(4, 0.75), analysis, run(3, 0.75))
    assert creep.settled is False and creep.contraction[1] == pytest.approx(1.0)
    assert "window's slide" in creep.text()
    assert creep.to_dict()["servo_peak_torque_Nm"]["window_slide"] == list(creep.peak_slide)


def test_settling_compares_the_last_cycle_with_the_one_before():
    analysis = SimpleNamespace(x=np.array([0.0, 0.1]), path=None)      # a 100 mm stroke
    last = _sim(5e-3, 100.0, 0.04)
    ok = settling(last, _sim(5e-3 * (1 - 0.9 * SETTLE_SHARE), 100.0 * (1 + 0.9 * SETTLE_SHARE),
                             0.04 * (1 - 0.9 * SETTLE_SHARE), w1=9.9), analysis)
    assert ok.settled and ok.start_speed_change == pytest.approx((0.1, 0.0))
    # each figure beyond its limit on its own
    for before in (_sim(5e-3 * (1 - 1.1 * SETTLE_SHARE), 100.0, 0.04),
                   _sim(5e-3, 100.0 * (1 + 1.1 * SETTLE_SHARE), 0.04),
                   _sim(5e-3, 100.0, 0.04 * (1 + 1.1 * SETTLE_SHARE))):
        assert settling(last, before, analysis).settled is False
    # a tiny output error: the stroke's share is the floor (0.01 mm on 100 mm)
    small = _sim(2e-6, 100.0, 0.04)
    floor = SETTLE_STROKE_SHARE * 0.1
    assert settling(small, _sim(2e-6 + 0.9 * floor, 100.0, 0.04), analysis).settled
    assert not settling(small, _sim(2e-6 + 1.1 * floor, 100.0, 0.04), analysis).settled
    one = settling(_sim(5e-3, 100.0, 0.04, cycles=1), None, analysis)
    assert one.settled is None and one.to_dict()["cycles_compared"] is None


def test_the_press_settles_after_two_cycles_and_says_so(tmp_path, capsys):
    # the audit saw the output error move 6.24 mm (2 cycles) -> 6.76 mm (3): the process
    # load's switches were not located then (the step that held the 20 kN jump erred at
    # first order); located, the last cycle repeats the one before to well within the limit
    r = hymac.simulate_machine(PRESS, "dwell_press", drive="ideal", cycles=2)
    assert r.settling.settled is True
    assert r.settling.output_error_before == pytest.approx(
        hymac.simulate_machine(PRESS, "dwell_press", drive="ideal", cycles=1).tracking_error,
        rel=0, abs=0)
    assert abs(r.settling.output_error - r.settling.output_error_before) \
        <= r.settling.output_error_limit
    assert not any(w.startswith("the last simulated cycle has not settled") for w in r.warnings)
    out, s = _cli(tmp_path, PRESS, "--motion", "dwell_press", "--simulate", "2", "--drive",
                  "ideal")
    sim = s["motions"]["dwell_press"]["simulation"]
    assert sim["settling"]["settled"] is True and sim["settling"]["cycles_compared"] == [1, 2]
    assert sim["settling"]["output_error_m"]["last"] == r.settling.output_error
    assert "periodicity [dwell_press simulation]" in capsys.readouterr().out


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


def test_a_peak_the_window_s_slide_excuses_is_reported_untested():
    """The ac press (measured 2026-12-18): the induction motor slips the window 0.196 rad a
    cycle, the peak sits on the cascade's ringing after the load step (912 N m/rad), so the
    slide explains 179 N m, more than the 106 N m peak: the comparison excuses any change
    and says so; a slide within the peak's 1 % limit is a test."""
    from hymac.simulation.two_input_machine import SETTLE_SHARE, Settling
    wide = Settling(3, True, 7.6e-6, 7.8e-6, 1e-5, 106.1, 107.5, 0.0438, 0.0439,
                    (0.008, 1.14), phase_slip=0.196, peak_slide=(179.0,))
    assert not wide.peak_tested
    assert "NOT TESTED" in wide.text() and f"{SETTLE_SHARE * 106.1:.3g} N m" in wide.text()
    assert wide.to_dict()["servo_peak_torque_Nm"]["tested"] is False
    narrow = Settling(3, True, 7.6e-6, 7.8e-6, 1e-5, 106.1, 106.12, 0.0438, 0.0439,
                      (0.008, 1.14), phase_slip=-2.8e-4, peak_slide=(0.0187,))
    assert narrow.peak_tested and "NOT TESTED" not in narrow.text()
    assert narrow.to_dict()["servo_peak_torque_Nm"]["tested"] is True
