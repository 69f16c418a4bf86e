"""The dc model's servo peak floor (:func:`hymac.simulation.two_input_settling.located_bound`,
module docstring, *The dc model's servo peak*) and the verdict naming the test that failed
(:meth:`~hymac.simulation.two_input_settling.Settling.failures`).

The audit (session 13): the dc press (``dwell_press``, 3 / 6 / 12 cycles) never read
"settled": its peak is the servo current's corner at a load switch, a one-sided limit; the
current after the switch moves on the armature's time constant (two steps), the parabola
through three samples there extrapolates it poorly, and as the crank slips the grid's place
at the switch changes every turn.  The larger one-sided limit wandered ~0.07 N m a turn
(limit 1.16 N m) with ratios 1.63 / 6.56: "not bounded", with a floor of 0.

A synthetic run of that kind: the crank at a constant speed with a slip, ``N`` samples a
period, a located switch at the crank angle ``PHS`` each turn, where ``|T2|`` has a corner:
a parabola rising into the switch (resolved exactly from before), and after it
``P - A (1 - exp(-dt / (2 h)))^2 - ...`` (the armature's time constant of two steps), whose
one-sided limit from after overshoots by up to ``0.12 A`` depending on the grid's place.
The true peak ``P_k`` of turn ``k`` plays a converging state or a transient."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from hymac.simulation.two_input_settling import SETTLE_SHARE as SHARE
from hymac.simulation.two_input_settling import joined, settling_of_runs, turn_figures

T, N, Q0, PHS, A = 0.6, 1000, 0.75, 2.0, 2.0


def _runs(peaks, model="dc", slip=0.037):
    omega = (2.0 * math.pi + slip) / T
    h = T / N

    def run(c):
        t = (c - 1) * T + np.arange(N) * h
        phi = omega * t
        k = np.floor(phi / (2.0 * math.pi)).astype(int)
        p = np.asarray(peaks, float)[k + 1]
        dt = t - (PHS + 2.0 * math.pi * k) / omega      # from the switch of the sample's turn
        y = np.where(dt <= 0.0, p - 50.0 * (dt / T) ** 2 + 10.0 * dt / T,
                     p - A * (1.0 - np.exp(-dt / (2.0 * h))) ** 2 - 10.0 * dt / T)
        sw = ((PHS + 2.0 * math.pi * j) / omega - (c - 1) * T for j in range(60))
        return SimpleNamespace(t=t, q1=Q0 + phi, w1=np.full(N, omega), w2=np.ones(N),
                               u=np.zeros(N), u_design=np.zeros(N), servo_torque=-y,
                               motor_torque=np.zeros(N), tracking_error=0.0,
                               load_switches=SimpleNamespace(
                                   events=tuple({"time_s": s} for s in sw if 0 <= s < T)),
                               cycles=c, model=model)
    return run


def _settle(run, cycles):
    return settling_of_runs(run, cycles, SimpleNamespace(x=np.array([0.0, 0.1]), path=None),
                            Q0, 50)


CONVERGING = [0.0] + [100.0 + 0.5 * 0.38 ** k for k in range(1, 12)]   # the press' ratio


def test_the_floor_is_the_two_one_sided_limits_difference_and_covers_the_error():
    rec = joined([_runs(CONVERGING)(c) for c in range(1, 8)])
    assert rec["state_torque"]
    errors, floors = [], []
    for k in range(1, 7):
        f = turn_figures(rec, Q0, k)
        errors.append(f.servo_peak_torque - CONVERGING[k])
        floors.append(f.servo_peak_jitter)
        assert f.output_error_jitter == 0.0 and f.speed_fluctuation_jitter == 0.0
    # the located peak (the larger one-sided limit) is off the true corner by up to its floor;
    # the before side is exact here, so the floor is the error itself
    assert all(0.0 <= e <= j * (1 + 1e-9) for e, j in zip(errors, floors))
    assert max(errors) > 0.1 and np.ptp(errors) > 0.1        # the grid's place wanders
    rec["state_torque"] = False                               # the ideal model: no floor
    assert turn_figures(rec, Q0, 3).jitters == (0.0, 0.0, 0.0)


def test_a_converging_dc_peak_settles_where_without_the_floor_it_did_not():
    for c in (3, 4, 5, 6):
        s = _settle(_runs(CONVERGING), c)
        assert s.settled, s.text()
        assert s.jitter[1] > 0.0 and s.failures() == ()
        assert "the located peak's interpolation bound" in s.text()
    # the same turns without the floor (the model 'ideal' has none): at 5 cycles the
    # wander's changes 0.055 then 0.221 N m read "does not contract" -- the audit's verdict
    old = _settle(_runs(CONVERGING, model="ideal"), 5)
    assert not old.settled and old.jitter == (0.0, 0.0, 0.0)
    (why,) = old.failures()
    assert why.startswith("the servo peak torque's change does not contract")
    assert "beyond the limits" not in old.text()
    assert old.text().endswith("NOT settled: " + why)


def test_a_real_transient_of_the_dc_peak_still_reads_not_settled_and_says_why():
    transient = [0.0] + [100.0 + 20.0 * 0.9 ** k for k in range(1, 12)]   # changes ~1.5 N m
    s = _settle(_runs(transient), 4)
    assert not s.settled
    assert 0.0 < s.jitter[1] < abs(s.servo_peak_torque - s.servo_peak_torque_before)
    why = s.failures()
    assert any(w.startswith("the servo peak torque's change ") and " exceeds " in w
               for w in why)
    assert any(w.startswith("the servo peak torque's remaining drift ") for w in why)
    assert not any(w.startswith("the output error") or w.startswith("the speed") for w in why)
    assert s.text().endswith("NOT settled: " + "; ".join(why))
    assert s.remaining_drift[1] == pytest.approx(
        abs(s.servo_peak_torque - s.servo_peak_torque_before) * 0.9 / 0.1, rel=0.05)


def test_the_dc_press_settles_at_3_cycles_and_its_peak_converges():
    """The audit's case itself: ``hymac two-input seven-link-press.toml --motion dwell_press
    --drive dc --simulate 3``.  The peak is the current's corner at a load switch; its limit
    from before the switch (the smooth side, resolved to 1e-5 N m: the same at half the step,
    module docstring) converges with the output error's ratio, and the printed peak (the
    larger one-sided limit) lies within its floor of it."""
    from hymac.analysis.two_input import analyse_two_input
    from hymac.config_two_input import load_two_input
    from hymac.simulation.two_input import MAX_CYCLES
    from hymac.simulation.two_input_machine import (_every_step_runs, _simulate, plan_run,
                                                    settling)
    from hymac.simulation.two_input_settling import _crossing, _quadratic, turn_range

    from .helpers import EXAMPLES
    mach = load_two_input(EXAMPLES / "seven-link-press.toml")
    an = analyse_two_input(mach, ["dwell_press"]).motions["dwell_press"]
    plan = plan_run(mach, 3, "dc")
    sim = _simulate(mach, an, plan, 3)
    run, q1s = _every_step_runs(mach, an, plan, sim)
    s = settling(mach, an, plan, sim, MAX_CYCLES, run=run)
    assert s.settled and s.failures() == (), s.text()
    assert 0.0 < s.jitter[1] < 0.2 * SHARE * s.servo_peak_torque     # well below the limit
    rec = joined([run(c) for c in range(1, 7)])
    t, y, sw = rec["t"], np.abs(rec["T2"]), rec["switches"]
    smooth = []
    for k in range(1, 6):
        a = _crossing(rec, q1s + 2 * math.pi * (k - 1))
        b = _crossing(rec, q1s + 2 * math.pi * k)
        (lo, tlo), (hi, thi) = turn_range(rec, "T2", a, b)
        at = thi if hi >= -lo else tlo
        s_k = sw[np.argmin(np.abs(sw - at))]
        i = int(np.searchsorted(t, s_k, side="right"))
        smooth.append(_quadratic(t, y, np.arange(i - 3, i), s_k)[0])
        f = turn_figures(rec, q1s, k)
        assert abs(f.servo_peak_torque - smooth[-1]) <= f.servo_peak_jitter * (1 + 1e-9)
    d = np.diff(smooth)
    assert np.all(d < 0.0)
    assert np.all((0.3 < d[1:] / d[:-1]) & (d[1:] / d[:-1] < 0.45))      # ratio ~0.38
