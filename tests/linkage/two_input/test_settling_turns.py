"""Settling per crank turn (:mod:`hymac.simulation.two_input_settling`): the cycles are cut
at the constant-speed crank's angle ``q1 = q1_start + 2 pi k`` in the runs' every-step
records, so a phase slip no longer moves a figure, a geometric transient gives its
contraction and a creep is caught.

The synthetic runs below are a machine whose crank turns at the mean speed
``Omega = (2 pi + s) / T`` (a phase slip ``s`` a design period ``T``), ``Phi = q1 -
q1_start = Omega t + A sin(Omega t)`` (a speed fluctuation ``2 A``, periodic in ``Phi``:
``Phi = 2 pi k`` where ``Omega t = 2 pi k``), and whose figures are functions of ``Phi``; the run of ``c`` cycles records
``[(c - 1) T, c T)`` at ``N`` samples, as the models do."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from hymac.simulation.two_input_settling import (DRIFT_FLOOR, SETTLE_SHARE, crank_turns,
                                                 joined, settling_of_runs)

T, N, Q0, A = 0.6, 2000, 0.75, 0.01
ANALYSIS = SimpleNamespace(x=np.array([0.0, 0.1]), path=None)      # a 100 mm stroke


def _runs(slip, e_of, t2_of, switches_of=None, amp=A):
    """``run(c)`` of the synthetic machine: ``e_of(Phi)`` the output error [m], ``t2_of(Phi)``
    the servo torque [N m], ``switches_of(c)`` the load's switch instants in the run's last
    period (absolute [s]) or None (no located switches)."""
    omega = (2.0 * math.pi + slip) / T

    def run(c):
        t = (c - 1) * T + np.arange(N) * (T / N)
        lin = omega * t
        phi = lin + amp * np.sin(lin)           # 0 at lin = 2 pi k: the turns' ends
        ev = None
        if switches_of is not None:
            ev = SimpleNamespace(events=tuple({"time_s": float(s - t[0])}
                                              for s in switches_of(c)))
        e = e_of(phi)
        return SimpleNamespace(t=t, q1=Q0 + phi, w1=omega * (1.0 + amp * np.cos(lin)),
                               w2=np.full(N, 1.0),
                               u=e, u_design=np.zeros(N), servo_torque=t2_of(phi),
                               motor_torque=np.zeros(N),
                               tracking_error=float(np.max(np.abs(e))), load_switches=ev,
                               cycles=c)
    return run


def _bell(phi):
    """``sin^2(Phi / 2)``: 0 at the turns' ends, 1 at mid-turn."""
    return np.sin(0.5 * phi) ** 2


def test_a_periodic_state_with_a_phase_slip_is_settled_with_no_drift():
    # the state periodic in q1 and the crank slipping 0.2 rad a period (the ac press's
    # 0.196): each turn's figures are the same up to the sampled maximum's error, at most
    # |f''| dphi^2 / 8 of a smooth maximum (dphi = Omega T / N = 3.2e-3 rad: 6.4e-7 of a
    # sin^2 bell), far below the drift floor (1e-3 of the 1 % limit)
    s = settling_of_runs(_runs(0.2, lambda p: 5e-3 * (0.5 + _bell(p)),
                               lambda p: -100.0 * (0.2 + _bell(p - 1.0))), 5, ANALYSIS, Q0, 50)
    assert s.settled and s.drift_bounded and s.turns == (3, 4, 5)
    w = (2 * math.pi + 0.2) / T          # the design periods' starts at lin = 4 w T, 3 w T
    assert s.phase_slip == pytest.approx(
        0.2 + A * (math.sin(4 * w * T) - math.sin(3 * w * T)), rel=1e-12)
    assert s.turn_time == pytest.approx(T * 2 * math.pi / (2 * math.pi + 0.2), rel=1e-12)
    dphi = (2 * math.pi + 0.2) / N
    for x, xb, scale in ((s.servo_peak_torque, s.servo_peak_torque_before, 100.0),
                         (s.output_error, s.output_error_before, 5e-3)):
        assert abs(x - xb) <= scale * dphi ** 2 / 8
        assert abs(x - xb) < DRIFT_FLOOR * SETTLE_SHARE * x
    assert s.remaining_drift[:2] == (0.0, 0.0)
    # the speeds at the turns' starts, linearly interpolated: |w1''| h^2 / 8 each
    omega = (2 * math.pi + 0.2) / T
    assert s.start_speed_change == pytest.approx(
        (0.0, 0.0), abs=2 * omega * A * (omega * T / N) ** 2 / 8)


def test_a_lagging_crank_takes_the_turn_s_end_from_the_run_one_cycle_longer():
    # slip < 0: turn 3 ends after the third period; the check asks for the run of 4
    asked = []
    base = _runs(-0.2, lambda p: 5e-3 * (0.5 + _bell(p)), lambda p: -100.0 * _bell(p))

    def run(c):
        asked.append(c)
        return base(c)
    turns, lo, hi = crank_turns(run, 3, 3, Q0, 50)
    assert [f.turn for f in turns] == [1, 2, 3] and (lo, hi) == (1, 4)
    assert turns[-1].end > 3 * T
    # the located ends are the crossings, Omega t = 2 pi k, to the Hermite interpolant's
    # error (h Omega)^4 A max|sin| / 384 = 2.6e-13 rad, 2.5e-14 s at Omega = 10.1 rad/s
    omega = (2 * math.pi - 0.2) / T
    assert turns[-1].end == pytest.approx(3 * 2 * math.pi / omega, rel=0, abs=1e-13)
    # at the longest run allowed the last complete turns are compared, and said so
    s = settling_of_runs(base, 3, ANALYSIS, Q0, 3)
    assert s.turns == (1, 2) and "last complete turns" in s.text()
    s = settling_of_runs(base, 5, ANALYSIS, Q0, 5)          # three turns still: 2, 3, 4
    assert s.turns == (2, 3, 4) and s.remaining_drift is not None


def test_a_decaying_transient_gives_its_contraction_and_a_creep_is_caught():
    # the figures' amplitude (1 + c lambda^k) on turn k, on a shape that is 0 at the turns'
    # ends (so the amplitude's step there is continuous): per turn the maxima are
    # A (1 + c lambda^k) to the sampled maximum's error (relative 6.4e-7, above), so
    # rho = lambda to that error over the change (c lambda^k (1 - lambda) >= 6e-4 here)
    lam, c = 0.4, 0.1

    def amp(phi, law):
        return 1.0 + law(np.floor(phi / (2 * math.pi)) + 1)
    run = _runs(0.05, lambda p: 2e-3 * amp(p, lambda k: c * lam ** k) * _bell(p),
                lambda p: -100.0 * amp(p, lambda k: c * lam ** k) * _bell(p))
    s = settling_of_runs(run, 5, ANALYSIS, Q0, 50)
    assert s.turns == (3, 4, 5)
    err = 2 * 6.4e-7 / (c * lam ** 5 * (1 - lam))
    assert s.contraction[1] == pytest.approx(lam, rel=err)
    assert s.remaining_drift[1] == pytest.approx(100.0 * c * lam ** 5, rel=3 * err)
    assert s.settled and s.drift_bounded
    # a creep of ~0.5 % of the peak a turn, growing a little: consecutive turns agree, the
    # drift bounds nothing (rho = (5e-3 + 1e-4 (2k - 1)) / (5e-3 + 1e-4 (2k - 3)) > 1)
    creep = _runs(0.05, lambda p: 2e-3 * _bell(p),
                  lambda p: -100.0 * amp(p, lambda k: 5e-3 * k + 1e-4 * k ** 2) * _bell(p))
    slow = settling_of_runs(creep, 5, ANALYSIS, Q0, 50)
    assert abs(slow.servo_peak_torque - slow.servo_peak_torque_before) \
        < SETTLE_SHARE * slow.servo_peak_torque
    assert slow.settled is False and slow.contraction[1] > 1.0
    assert slow.remaining_drift[1] == float("inf") and "still drifts" in slow.warning()
    assert slow.to_dict()["drift"]["servo_peak_torque_Nm"]["remaining"] is None
    # two cycles: compared, the drift not bounded, and said so
    two = settling_of_runs(run, 2, ANALYSIS, Q0, 50)
    assert two.turns == (1, 2) and two.to_dict()["drift"] is None
    assert "drift not bounded" in two.text()


def test_a_pure_phase_slip_moves_no_peak_at_a_located_jump():
    # the load's step: the torque jumps to 110 N m at Phi = 2 (mod 2 pi) and falls at
    # 60 N m/rad for 1 rad.  The step grid slides along q1 by the slip each period, so the
    # first sample after the jump -- the sampled peak -- moves by 60 N m/rad x the slip
    # (what the windows' slide correction took off to first order); the one-sided limit at
    # the located switch, extrapolated along the straight flank, is the same every turn
    # (the crank at a constant speed here, amp = 0: the flank is straight in time too)
    slip, phj, slope = 2e-3, 2.0, 60.0
    omega = (2.0 * math.pi + slip) / T

    def torque(phi):
        p = np.mod(phi, 2 * math.pi) - phj
        return np.where((p >= 0) & (p < 1.0), 110.0 - slope * p, 20.0)

    def switches(c):
        k = np.arange(0, 60)
        s = np.concatenate([(2 * math.pi * k + phj) / omega, (2 * math.pi * k + phj + 1) / omega])
        return s[(s >= (c - 1) * T) & (s < c * T)]
    flat = lambda p: np.full_like(p, 1e-3)       # noqa: E731
    located = settling_of_runs(_runs(slip, flat, torque, switches, amp=0.0), 4, ANALYSIS,
                               Q0, 50)
    assert located.servo_peak_torque == pytest.approx(110.0, rel=1e-12)
    assert abs(located.servo_peak_torque - located.servo_peak_torque_before) < 1e-9
    assert located.remaining_drift[1] == 0.0 and located.settled
    # unlocated (no switch record), the per-turn sampled peak moves by the slope times the
    # grid's shift along q1 (the slip, or the slip less a sample spacing where the first
    # sample after the jump wraps to the next one)
    sampled = settling_of_runs(_runs(slip, flat, torque, amp=0.0), 4, ANALYSIS, Q0, 50)
    change = sampled.servo_peak_torque - sampled.servo_peak_torque_before
    dphi = T * omega / N
    assert min(abs(change + slope * slip), abs(change + slope * (slip - dphi))) < 1e-9


def test_each_figure_beyond_its_limit_is_not_settled():
    for scale in ("e", "t2"):
        def run_of(k_amp):
            return _runs(0.01, lambda p: 5e-3 * (1 + (k_amp(p) if scale == "e" else 0)) * _bell(p),
                         lambda p: -100.0 * (1 + (k_amp(p) if scale == "t2" else 0)) * _bell(p))
        # a step of 1.5 % between turns 1 and 2
        s = settling_of_runs(run_of(lambda p: 0.015 * (p >= 2 * math.pi)), 2, ANALYSIS, Q0, 50)
        assert s.settled is False, scale
        s = settling_of_runs(run_of(lambda p: 0.005 * (p >= 2 * math.pi)), 2, ANALYSIS, Q0, 50)
        # within the limit between the two turns, but two turns bound no drift: undecided
        assert s.consecutive is True and s.settled is None, scale


def test_the_joined_record_is_one_trajectory():
    run = _runs(0.1, lambda p: 0 * p, lambda p: 0 * p)
    rec = joined([run(c) for c in (2, 3, 4)])
    assert np.all(np.diff(rec["t"]) > 0)
    assert np.allclose(np.diff(rec["t"]), T / N, rtol=1e-9)
    assert len(rec["switches"]) == 0
