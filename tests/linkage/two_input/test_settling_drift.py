"""The settling check's drift line (:meth:`hymac.simulation.two_input_settling.Settling.drift_text`):
the audit's defect 2 (session 11) printed "servo peak torque <= 0 N m (ratio below floor)"
and "<= inf N m (ratio inf)" for a peak the check had NOT TESTED.  Since the check compares
crank turns at every step, every figure is tested; the line says what each bound is."""

import math
from dataclasses import replace

import pytest

from hymac.simulation.two_input_settling import Settling, remaining_drift


def _settling(contraction, drift, limits=(1e-5, 1.0, 1e-3)):
    return Settling(4, False, 1e-4, 1e-4, 1e-5, 100.0, 100.0, 0.05, 0.05, (0.0, 0.0),
                    earlier=(1e-4, 100.0, 0.05), contraction=contraction,
                    remaining_drift=drift, limits=limits, phase_slip=0.0, turns=(2, 3, 4),
                    turn_time=0.6)


def test_a_change_that_does_not_contract_is_named_not_bounded():
    rho, bound = remaining_drift(101.0, 100.5, 100.2, 1.0)     # changes 0.3 then 0.5
    assert rho > 1 and bound == math.inf
    s = _settling((float("nan"), rho, 0.2), (0.0, bound, 1e-5))
    text = s.drift_text()
    assert "inf" not in text and "servo peak torque not bounded" in text
    assert "ratio 1.67 >= 1" in text and text.endswith("beyond the limits")
    assert s.to_dict()["drift"]["servo_peak_torque_Nm"]["remaining"] is None


def test_changes_below_the_floor_say_so_rather_than_a_ratio():
    rho, bound = remaining_drift(100.0, 100.0 + 1e-4, 100.0, 1.0)   # 1e-4 < 1e-3 x limit
    assert bound == 0.0 and rho != rho
    text = _settling((0.5, rho, 0.2), (1e-6, bound, 1e-5)).drift_text()
    assert "servo peak torque <= 0 N m (changes below the floor)" in text
    assert "output error <= 0.001 mm (ratio 0.5)" in text


def test_changes_within_the_jitter_are_bounded_by_it():
    """The rule (module docstring, *Jitter*): two last changes both within the measured
    jitter J fit no ratio and bound the figure by J; one beyond it is fitted as before."""
    # the ac press's kind: 113.6 -> 113.8 -> 113.5 N m, growing changes 0.2 then 0.3
    rho, bound = remaining_drift(113.5, 113.8, 113.6, 1.138)     # rho 1.5: "drifts"
    assert rho == pytest.approx(1.5) and bound == math.inf
    rho, bound = remaining_drift(113.5, 113.8, 113.6, 1.138, jitter=0.35)
    assert rho != rho and bound == 0.35                          # within J: bounded by J
    rho, bound = remaining_drift(113.5, 113.8, 113.6, 1.138, jitter=0.25)
    assert rho == pytest.approx(1.5) and bound == math.inf        # 0.3 > J: fitted
    # the jitter never widens a geometric bound: 1.0 then 0.133 (the ac press at 3
    # cycles, rho 0.133, bound 0.0203 N m) stays geometric under J = 4.1 N m
    rho, bound = remaining_drift(113.49, 113.623, 114.63, 1.135, jitter=4.1)
    assert rho == pytest.approx(0.133 / 1.007, rel=1e-3) and bound < 0.03
    s = _settling((float("nan"), float("nan"), 0.2), (0.0, 0.35, 1e-5),
                  limits=(1e-5, 1.138, 1e-3))
    s = replace(s, jitter=(0.0, 0.35, 0.0))
    assert "servo peak torque <= 0.35 N m (changes within the current loop's sampling " \
        "jitter)" in s.drift_text()
    assert s.drift_bounded and s.to_dict()["drift"]["servo_peak_jitter_Nm"] == 0.35


def test_the_jitter_is_measured_only_on_a_held_current():
    from types import SimpleNamespace

    import numpy as np

    from hymac.simulation.two_input_settling import joined, turn_figures
    n = 400
    t = np.arange(2 * n) * (1.2 / (2 * n))
    q1 = 2 * math.pi * t / 0.6
    t2 = np.where(np.arange(2 * n) % n == 100, -50.0, -10.0)    # one sample at -50
    t2[99], t2[101] = -20.0, -44.0                               # neighbours 30 and 6 off
    run = SimpleNamespace(t=t, q1=q1, w1=np.full(2 * n, 2 * math.pi / 0.6), w2=np.ones(2 * n),
                          servo_torque=t2, motor_torque=np.zeros(2 * n), u=np.zeros(2 * n),
                          u_design=np.zeros(2 * n), load_switches=None, model="ac")
    rec = joined([run])
    f = turn_figures(rec, 0.0, 1)
    assert f.servo_peak_torque == 50.0 and f.servo_peak_jitter == 30.0
    rec["held"] = False
    assert turn_figures(rec, 0.0, 1).servo_peak_jitter == 0.0
