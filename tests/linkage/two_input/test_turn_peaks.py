"""The printed figures of a two-input run are its last crank turn's at every step
(:mod:`hymac.simulation.two_input_peaks`): one value for one quantity in the run's line,
``summary.json``, the report, the figure and the settling check's "last"."""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import hymac
from hymac.simulation.two_input_peaks import last_turn_peaks
from hymac.simulation.two_input_settling import settling_of_runs

PRESS = Path(__file__).resolve().parents[3] / "examples" / "seven-link-press.toml"

T, Q0, A = 0.6, 0.75, 0.01
ANALYSIS = SimpleNamespace(x=np.array([0.0, 0.1]), path=None)


def _runs(n, slip, width):
    """The synthetic machine of ``test_settling_turns`` at ``n`` samples a period: ``Phi =
    Omega t + A sin(Omega t)``, the servo torque a Gaussian ``-100 exp(-((Phi - pi) /
    width)^2)`` [N m], the output error ``1e-3 sin(Phi)`` [m]."""
    omega = (2.0 * math.pi + slip) / T

    def run(c):
        t = (c - 1) * T + np.arange(n) * (T / n)
        lin = omega * t
        phi = lin + A * np.sin(lin)
        t2 = -100.0 * np.exp(-((np.mod(phi, 2 * math.pi) - math.pi) / width) ** 2)
        e = 1e-3 * np.sin(phi)
        return SimpleNamespace(t=t, q1=Q0 + phi, w1=omega * (1.0 + A * np.cos(lin)),
                               w2=np.full(n, 1.0), u=e, u_design=np.zeros(n),
                               servo_torque=t2, motor_torque=np.zeros(n),
                               tracking_error=float(np.max(np.abs(e))), load_switches=None,
                               cycles=c, reductions=(2.0, 5.0))
    return run


def test_the_turn_s_peak_is_refined_between_the_samples_and_is_the_settling_s():
    width, n = 0.15, 360
    run = _runs(n, 0.05, width)
    pk = last_turn_peaks(run, 3, Q0, 50)
    s = settling_of_runs(run, 3, ANALYSIS, Q0, 50)
    # one value: the settling check's "last" is the printed figure, bit for bit
    assert pk.turn == 3 == s.turns[-1]
    assert pk.servo_peak_torque == s.servo_peak_torque
    assert pk.output_error_max == s.output_error
    assert pk.speed_fluctuation == s.speed_fluctuation
    # the samples miss the Gaussian's top (grid spacing h = 2 pi / 360 in Phi); the
    # parabola through the three largest samples errs by the quartic term's order,
    # 100 (h / width)^4 = 0.018 N m, against the samples' miss of up to 100 (h/2w)^2
    h = 2 * math.pi / n
    sampled = max(float(np.max(np.abs(run(c).servo_torque))) for c in (3, 4))
    assert abs(pk.servo_peak_torque - 100.0) <= 100.0 * (h / width) ** 4
    assert abs(pk.servo_peak_torque - 100.0) < abs(sampled - 100.0)
    # the extremes carry their instants: the peak at Phi = pi, mid-turn
    tp = pk.servo_torque.min.time
    assert pk.start < tp < pk.end
    # the drives' shafts: the speeds and powers scaled by the reductions (2, 5)
    assert pk.servo_speed.max.value == pytest.approx(5.0, rel=1e-12)
    assert pk.motor_speed.max.value == pytest.approx(2.0 * pk.crank_speed.max.value,
                                                     rel=1e-12)
    # the speed fluctuation of q1' = Omega (1 + A cos Omega t) over its mean Omega: 2 A
    assert pk.speed_fluctuation == pytest.approx(2 * A, rel=1e-6)
    # the drawn series holds the peak: its extreme is the printed one
    assert float(np.min(pk.series["T2"])) == pk.servo_torque.min.value
    assert pk.series["t"][0] == pk.start and pk.series["t"][-1] == pk.end
    assert np.all(np.diff(pk.series["t"]) >= 0)


def test_a_single_cycle_still_prints_its_turn_at_every_step():
    run = _runs(360, -0.05, 0.15)          # the crank lags: turn 1 ends in the run of 2
    pk = last_turn_peaks(run, 1, Q0, 50)
    assert pk.turn == 1 and pk.end > T


@pytest.fixture(scope="module")
def press_run():
    return hymac.simulate_machine(PRESS, "dwell_press", drive="ideal", cycles=3)


def test_the_press_prints_one_peak_everywhere(press_run, tmp_path):
    """The ideal press, 3 cycles: before, the run's line said 113.6 N m (its 360 samples)
    and the settling check 114.4 N m (the one-sided limit at the load's located step)."""
    r = press_run
    s = r.settling
    assert r.servo_peak_torque == s.servo_peak_torque
    assert r.tracking_error == s.output_error
    assert r.speed_fluctuation == s.speed_fluctuation
    assert r.servo_peak_torque > float(np.max(np.abs(r.servo_torque))) + 0.5   # 114.4 / 113.6
    from hymac.simulation.two_input_output import simulation_summary
    sm = simulation_summary(r, "x.csv")
    torque = sm["servo"]["torque_Nm"]
    assert max(abs(torque["min"]), abs(torque["max"])) == r.servo_peak_torque
    assert sm["output_error_m"]["max"] == r.tracking_error
    assert "every RK4 step" in sm["figures_obtained"]
    assert "360 samples" not in sm["servo"]["obtained"]["sampling"]   # RMS: the turn's too
    assert "every RK4 step" in sm["servo"]["obtained"]["integration"]


def test_the_figure_draws_the_printed_peak(press_run):
    """The simulation figure's servo torque curve reaches the printed peak, to 1e-12."""
    from hymac.analysis.two_input import analyse_two_input
    from hymac.report.two_input_figures import simulation

    m = analyse_two_input(hymac.load_machine(PRESS), ["dwell_press"]).motions["dwell_press"]
    fig = simulation(m, press_run)
    line = fig.axes[2].lines[0]
    drawn = float(np.max(np.abs(line.get_ydata())))
    assert drawn == pytest.approx(press_run.servo_peak_torque, rel=0, abs=1e-12)
    texts = [t.get_text() for t in fig.axes[2].texts]
    assert any(f"{-press_run.servo_peak_torque:.4g}" in t for t in texts)
    # labelled with what it was taken at, in summary.json's words (was "(sampled)")
    assert f"{-press_run.servo_peak_torque:.4g} (every RK4 step)" in texts
    assert "crank turn 3 at every RK4 step" in fig.axes[-1].get_xlabel()
    # the printed RMS (two_input_integrals), the summary's, in the torque panel's title
    ig = press_run.integrals
    assert f"RMS {ig.servo.torque_rms:.4g} N m (crank turn 3 at every RK4 step" in \
        fig.axes[2].get_title()


def test_the_ac_figure_draws_the_every_sample_peak():
    """The ac cascade (its torque held between current-loop samples, monotonic between
    them): the printed peak is a sample of the every-step record, above the 64 report
    samples', and the figure's curve reaches it exactly."""
    from hymac.analysis.two_input import analyse_two_input
    from hymac.drives.machine_drives import ConstantDrive, ServoDrive
    from hymac.report.two_input_figures import simulation

    press = hymac.load_machine()
    s = hymac.simulate_machine(press, "drawing", drive="ac", cycles=1, points=64,
                               servo_drive=ServoDrive("cascade", "Siemens 1FK7105-2AC7"),
                               constant_drive=ConstantDrive("induction", "mains",
                                                            "EX-IM 1.5 kW 4p (example)"))
    pk = s.peaks
    assert pk is not None and pk.turn == 1 and "current-loop sample" in pk.sampling
    assert s.servo_peak_torque >= float(np.max(np.abs(s.servo_torque)))
    assert abs(pk.servo_torque.peak.value) in np.abs(pk.series["T2"])
    m = analyse_two_input(press, ["drawing"], points=64).motions["drawing"]
    fig = simulation(m, s)
    drawn = float(np.max(np.abs(fig.axes[2].lines[0].get_ydata())))
    assert drawn == s.servo_peak_torque
    # the currents and voltages too are the turn's at every current-loop sample
    _every_panel_spans_the_turn(fig, s)
    iq = next(ln for ln in fig.axes[3].lines if ln.get_label() == "servo i_q (peak)").get_ydata()
    assert len(iq) == len(pk.series["t"]) > 4 * len(s.t)
    texts = [t.get_text() for t in fig.axes[2].texts]
    assert texts == [f"{pk.servo_torque.peak.value:.4g} (every current-loop sample)"]
    assert "crank turn 1 at every current-loop sample" in fig.axes[-1].get_xlabel()


def _every_panel_spans_the_turn(fig, sim):
    """Every panel of the simulation figure shows the last crank turn: one x range, the
    turn's ``[0, end - start]`` from the turn's start [ms] (as the power-flow figure's),
    and each curve drawn over all of it (none over the cycle's samples)."""
    pk = sim.peaks
    span = (0.0, (pk.end - pk.start) * 1e3)
    assert len(fig.axes) == (5 if sim.electrical is not None else 3)
    for ax in fig.axes:
        assert ax.get_xlim() == pytest.approx(span, rel=0, abs=1e-9)
        for line in ax.lines:
            x = np.asarray(line.get_xdata(), float)
            if x.size > 2:                 # the curves (not the peak's marker)
                assert (x[0], x[-1]) == pytest.approx(span, rel=0, abs=1e-9)
    assert "every panel: crank turn" in fig.axes[-1].get_xlabel()
    # and each panel's y label stays beside its panel (the crank speed's and the servo
    # torque's, taller than their panels, ran into each other)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for ax in fig.axes:
        box, panel = ax.yaxis.label.get_window_extent(r), ax.get_window_extent(r)
        assert panel.y0 - 1 <= box.y0 and box.y1 <= panel.y1 + 1, ax.get_ylabel()


def test_every_panel_spans_the_last_crank_turn(press_run):
    """The ideal run's three panels, and the dc run's five: its currents and voltages the
    turn's at every RK4 step (before, the cycle's samples over the design period beside
    the top panels' turn)."""
    from hymac.analysis.two_input import analyse_two_input
    from hymac.report.two_input_figures import simulation

    m = analyse_two_input(hymac.load_machine(PRESS), ["dwell_press"]).motions["dwell_press"]
    _every_panel_spans_the_turn(simulation(m, press_run), press_run)
    s = hymac.simulate_machine(PRESS, "dwell_press", drive="dc", cycles=1, points=64)
    assert s.peaks is not None and s.electrical is not None
    fig = simulation(m, s)
    _every_panel_spans_the_turn(fig, s)
    i2 = fig.axes[3].lines[0].get_ydata()
    assert len(i2) == len(s.peaks.series["t"]) > 4 * len(s.t)
    # the drawn current is the every-step record's over the turn, which holds the samples
    # in it: its largest |i2| is at least theirs
    t = s.t
    inside = (t >= s.peaks.start) & (t <= s.peaks.end)
    assert np.max(np.abs(i2)) >= np.max(np.abs(s.electrical["current2"][inside]))


def test_the_recording_is_named_from_the_extreme_s_sampling():
    from hymac.simulation.two_input_peaks import EVERY_SAMPLE, EVERY_STEP, recorded_at
    pk = last_turn_peaks(_runs(360, 0.05, 0.15), 3, Q0, 50)
    assert recorded_at(pk.servo_torque.peak.sampling) == EVERY_STEP
    assert recorded_at(pk.sampling) == EVERY_STEP
    assert recorded_at("the last crank turn (2) at every current-loop sample (9600 a "
                       "cycle)") == EVERY_SAMPLE
    assert recorded_at("360 points a cycle") is None and recorded_at(None) is None


def test_an_adaptive_run_s_record_is_named_its_dense_output():
    """An every-step run of dop853 / dopri5 is its dense output at the samples, not RK4
    steps: the peaks and integrals name it so (the summary said "every RK4 step")."""
    from types import SimpleNamespace

    from hymac.simulation.two_input_peaks import (EVERY_SAMPLE, EVERY_STEP, recorded,
                                                  recorded_at)
    dense = recorded(SimpleNamespace(integrator="dop853 (tol 1e-09)"), False)
    assert dense == "every sample of the DOP853 solution's dense output"
    assert recorded(SimpleNamespace(integrator="dopri5"), False).startswith(
        "every sample of the DOPRI5")
    assert recorded(SimpleNamespace(integrator="rk4"), False) == EVERY_STEP
    assert recorded(SimpleNamespace(), False) == EVERY_STEP
    assert recorded(SimpleNamespace(integrator="rk4"), True) == EVERY_SAMPLE
    assert recorded_at(f"the last crank turn (1) at {dense} (720 a cycle)") == dense
