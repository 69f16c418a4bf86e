"""The settling check's drift line (:meth:`hymac.simulation.two_input_settling.Settling.drift_text`):
the audit's defect 2 (session 11) printed "servo peak torque <= 0 N m (ratio below floor)"
and "<= inf N m (ratio inf)" for a peak the check had NOT TESTED.  Since the check compares
crank turns at every step, every figure is tested; the line says what each bound is."""

import math
from dataclasses import replace

import pytest

from hymac.simulation.two_input_settling import SETTLE_SHARE, Settling, remaining_drift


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
    assert "ratio 1.67 >= 1" in text and "beyond the limits" not in text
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
    assert "servo peak torque <= 0.35 N m (changes within the cascade's sampling " \
        "jitter)" in s.drift_text()
    assert s.drift_bounded and s.to_dict()["servo_peak_jitter_Nm"] == 0.35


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


# --- the ac cascade's jitter for every figure (module docstring, *Jitter*) ---------------
# A synthetic ac run: the crank at a constant speed with a 0.2 rad slip a period, N samples a
# period, the position loop every M samples (the drive's rates_Hz); the output error a bell
# ``A_E sin^2(Phi / 2)`` (its top at mid-turn) and the held servo torque a bell with a
# sample-to-sample alternation of ``RING`` (the cascade's ringing), each raised by a per-turn
# offset (``e_off[k]``, ``t_off[k]`` for turn k) that plays jitter, transient or creep.
T, N, M, Q0, A_E, RING = 0.6, 2000, 8, 0.75, 5e-3, 4.0


def _analysis():
    from types import SimpleNamespace

    import numpy as np
    return SimpleNamespace(x=np.array([0.0, 0.1]), path=None)          # a 100 mm stroke


def _ac_runs(e_off, t_off=None, model="ac", slip=0.2):
    from types import SimpleNamespace

    import numpy as np
    omega = (2.0 * math.pi + slip) / T
    rates = [N / T, N / T / 2, N / T / M]          # current, velocity, position [Hz]

    def run(c):
        i = np.arange(N)
        t = (c - 1) * T + i * (T / N)
        phi = omega * t
        k = np.floor(phi / (2.0 * math.pi)).astype(int) + 1          # the turn of each sample
        bell = np.sin(0.5 * phi) ** 2
        e = A_E * bell + np.asarray(e_off, float)[k]
        offs = np.zeros(k.max() + 1) if t_off is None else np.asarray(t_off, float)
        t2 = -(120.0 * bell + RING * ((i + (c - 1) * N) % 2) + offs[k])
        return SimpleNamespace(t=t, q1=Q0 + phi, w1=np.full(N, omega), w2=np.ones(N),
                               u=e, u_design=np.zeros(N), servo_torque=t2,
                               motor_torque=np.zeros(N), tracking_error=float(np.max(e)),
                               load_switches=None, cycles=c, model=model,
                               drives={"servo": {"gains": {"rates_Hz": rates}}})
    return run


def _settle(run, cycles=4):
    from hymac.simulation.two_input_settling import settling_of_runs
    return settling_of_runs(run, cycles, _analysis(), Q0, 50)


def test_each_figure_s_jitter_is_its_change_over_its_clock_beside_its_extreme():
    from hymac.simulation.two_input_settling import joined, turn_figures
    rec = joined([_ac_runs([0.0] * 8)(c) for c in (1, 2)])
    assert rec["held"] and rec["clock"] == M
    f = turn_figures(rec, Q0, 1)
    # the bell's top within half a sample of a sample: its change over M samples beside it
    # is A_E sin^2(d/2), d between M and M + 1/2 samples' crank angle
    step = (2.0 * math.pi + 0.2) / N
    assert A_E * math.sin(0.5 * M * step) ** 2 <= f.output_error_jitter \
        <= A_E * math.sin(0.5 * (M + 0.5) * step) ** 2
    assert f.servo_peak_jitter == pytest.approx(RING, abs=0.01)        # one sample's change
    assert f.speed_fluctuation_jitter == 0.0                           # a constant speed
    rec["held"] = False                          # no unlocked clock: no jitter
    assert turn_figures(rec, Q0, 1).jitters == (0.0, 0.0, 0.0)


def _j_e():
    from hymac.simulation.two_input_settling import joined, turn_figures
    rec = joined([_ac_runs([0.0] * 8)(c) for c in (1, 2)])
    return turn_figures(rec, Q0, 1).output_error_jitter


def test_output_error_changes_within_its_jitter_are_settled_beyond_it_not():
    j = _j_e()
    lim = 0.01 * A_E                             # the 1 % limit (above 1e-4 of the stroke)
    assert 1e-3 * lim < j < lim                  # between the drift floor and the limit
    # growing changes 0.4 J then 0.9 J (ratio 2.25): "drifts" without the jitter
    off = [0.0, 0.0, 0.0, 0.4 * j, -0.5 * j, 0.0]
    s = _settle(_ac_runs(off))
    assert s.settled and s.remaining_drift[0] == pytest.approx(j, rel=0.2)
    assert "changes within the cascade's sampling jitter" in s.drift_text()
    assert s.to_dict()["output_error_jitter_m"] == s.jitter[0] > 0.0
    same = _settle(_ac_runs(off, model="ideal"))    # the same figures, no unlocked clock
    assert same.jitter == (0.0, 0.0, 0.0) and same.settled is False
    assert same.remaining_drift[0] == math.inf


def test_a_transient_beyond_the_jitter_still_reads_not_settled():
    # a geometric decay, ratio 0.9, changes ~12 J: within the consecutive limit, its bound
    # 9 x 0.9 x 1.2e-5 m beyond the limit 5e-5 m and the jitter
    j = _j_e()
    off = [1.2e-4 * 0.9 ** k for k in range(8)]
    s = _settle(_ac_runs(off))
    d = abs(off[4] - off[3])
    assert d > 10 * j and d < 0.01 * A_E         # beyond the jitter, within the limit
    assert s.contraction[0] == pytest.approx(0.9, rel=1e-6)
    assert s.remaining_drift[0] > max(s.limits[0], s.jitter[0])
    assert s.settled is False and not s.drift_bounded


def test_a_creep_beyond_the_jitter_still_reads_not_settled():
    j = _j_e()
    off = [2.0 * j * (1.1 ** k - 1.0) / 0.1 for k in range(8)]   # steps 2 J x 1.1^k
    s = _settle(_ac_runs(off))
    assert abs(off[4] - off[3]) > 2.0 * j          # beyond the jitter, within the limit
    assert abs(off[4] - off[3]) < 0.01 * A_E
    assert s.contraction[0] == pytest.approx(1.1, rel=1e-6)
    assert s.remaining_drift[0] == math.inf and s.settled is False
    assert "output error not bounded" in s.drift_text()


def test_a_peak_change_beyond_its_limit_within_its_jitter_is_settled_beyond_it_not():
    # the peak ~124 N m, its limit ~1.24 N m, its jitter RING = 4 N m (the ringing)
    flat = [0.0] * 8
    s = _settle(_ac_runs(flat, t_off=[0.0, 0.0, 0.0, 2.0, -1.0, 0.0, 0.0, 0.0]))
    change = abs(s.servo_peak_torque - s.servo_peak_torque_before)
    assert SETTLE_SHARE * s.servo_peak_torque < change < s.jitter[1]
    assert s.settled and s.held_to[1] == s.jitter[1]
    assert "jitter 4" in s.text()
    assert _settle(_ac_runs(flat, t_off=[0.0, 0.0, 0.0, 2.0, -1.0, 0.0, 0.0, 0.0], model="ideal"),
                   ).settled is False
    # a change beyond the jitter: the consecutive test fails
    s = _settle(_ac_runs(flat, t_off=[0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0]))
    assert abs(s.servo_peak_torque - s.servo_peak_torque_before) > s.jitter[1]
    assert s.settled is False

