"""The ideal loop's stick with the state law's load feed-forward
(:func:`hymac.simulation.two_input_load.fed_stick_force`, eq. (3)-(4) of
:mod:`hymac.simulation.two_input_load`): the holding force against a bordered solve, the
lift-off where the constrained force balance puts it (it was 21 ms, 0.81 mm of output
error, late with a zero load term in the stick), the servo torque the figures report
there, and the event record as a ring of the latest switches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hymac.config_two_input import load_two_input
from hymac.simulation import two_input as TI
from hymac.simulation.two_input import loop_setup, simulate_two_input
from hymac.simulation.two_input_load import fed_stick_force, stick_force
from tests.linkage.two_input.helpers import both_strokes_drawing, constrained_stick

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def drawing():
    return both_strokes_drawing(load_two_input(EXAMPLES / "seven-link-press.toml"))


def test_the_fed_stick_force_holds_the_output_with_the_feed_forward():
    # eq. (4): with A q'' = f + F (u1, 0) the output's acceleration J q'' + u_vv is zero;
    # the bordered 3x3 solve gives the same force, and eq. (3) is 1 / (u1 (A^-1 J^T)_1)
    rng = np.random.default_rng(14)
    for _ in range(50):
        a11, a22 = rng.uniform(0.5, 5.0, 2)
        a12 = rng.uniform(-0.4, 0.4) * np.sqrt(a11 * a22)
        f1, f2, u1, u2, uvv = rng.normal(size=5) * (10.0, 10.0, 0.05, 0.05, 3.0)
        F, ims = fed_stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)
        A = np.array([[a11, a12], [a12, a22]])
        x = np.linalg.solve(np.array([[a11, a12, -u1], [a12, a22, 0.0], [u1, u2, 0.0]]),
                            np.array([f1, f2, -uvv]))
        assert ims == pytest.approx(u1 * np.linalg.solve(A, [u1, u2])[0], rel=1e-12)
        if ims > 0.0:
            assert F == pytest.approx(x[2], rel=1e-9, abs=1e-9)
            qdd = np.linalg.solve(A, [f1 + F * u1, f2])
            assert abs(u1 * qdd[0] + u2 * qdd[1] + uvv) <= 1e-10 * (1 + abs(uvv))
        else:                                   # no leverage: no fed force, said so
            assert np.isnan(F)
    # the constant-speed crank without leverage (u1 = 0): none, where eq. (2) has one
    F, ims = fed_stick_force(2.0, 0.1, 1.0, 3.0, -1.0, 0.0, 0.04, 0.5)
    assert ims == 0.0 and np.isnan(F)
    assert np.isfinite(stick_force(2.0, 0.1, 1.0, 3.0, -1.0, 0.0, 0.04, 0.5)[0])


def _lift_off(r):
    """The end [s] of the run's last stick (the lift-off at ``F-``) and the stick."""
    k = r.load_switches.sticks[-1]
    ends = [e for e in r.load_switches.events if abs(e["time_s"] - k["end_s"]) < 1e-15]
    assert ends and ends[0]["kind"] == "stick ends (F-)"
    return k["end_s"], k


def test_the_ram_lifts_off_where_the_constrained_force_balance_says(drawing):
    # From a sample inside the stick, the constrained loop (constrained_stick: the 2-DOF
    # equations with u'' = 0 and the holding force solved together, numpy terms) is
    # integrated by DOP853 at 1e-12 to where the holding force reaches F- = +8 kN.  The
    # kernel's lift-off agrees within twice its own step-halving change (the location is
    # an RK4 sub-step's, O(h^5); measured 4.1e-10 s against a change of 1.2e-9 s).  With a
    # zero load term in the stick the position loop had to wind up the 8 kN: lift-off
    # 21 ms later (0.3900 s against 0.3691 s), the output error 0.81 mm (now 0.059 mm).
    m2, a = drawing
    runs = {n: simulate_two_input(m2, a, cycles=2, samples=n, steps=n) for n in (1440, 2880)}
    r = runs[1440]
    t_lift, k = _lift_off(r)
    change = abs(t_lift - _lift_off(runs[2880])[0])
    st = loop_setup(m2, a, cycles=2, samples=1440, steps=1440)
    t_rel = r.t - r.t[0]
    i0 = int(np.nonzero(t_rel > k["start_s"])[0][0])
    assert t_rel[i0] < t_lift
    y0 = np.array([r.q1[i0], r.q2[i0], r.w1[i0], r.w2[i0]])
    _, F0 = constrained_stick(st, y0)
    assert -8000.0 < F0 < 8000.0                 # the part holds the ram there

    def reach(t, y):
        return constrained_stick(st, y)[1] - 8000.0
    reach.terminal = True
    sol = solve_ivp(lambda t, y: constrained_stick(st, y)[0], (t_rel[i0], t_rel[i0] + 0.1), y0,
                    method="DOP853", rtol=1e-12, atol=1e-12, events=reach)
    t_ref = float(sol.t_events[0][0])
    assert abs(t_lift - t_ref) <= 2.0 * change + 1e-12, (t_lift, t_ref, change)
    assert r.tracking_error < 1e-4                # the stick no longer holds the ram late


@pytest.mark.parametrize("integrator", ["dop853", "dopri5"])
def test_the_adaptive_kernels_lift_off_at_the_same_time(drawing, integrator):
    # their right-hand side and guards are the RK4 kernel's (the fed stick included):
    # at 1e-10 the lift-off is within the RK4 run's step-halving change of it (2.4e-9 s
    # at 1440 steps; measured 4.1e-10 s from 2880 steps)
    m2, a = drawing
    rk4 = simulate_two_input(m2, a, cycles=2, samples=720, steps=2880)
    r = simulate_two_input(m2, a, cycles=2, samples=720, integrator=integrator,
                           tolerance=1e-10)
    assert len(r.load_switches.sticks) == 1
    assert abs(_lift_off(r)[0] - _lift_off(rk4)[0]) <= 2.4e-9


def test_in_a_stick_the_servo_feeds_the_holding_force_forward(drawing):
    # the reported servo torque in the stick is the law plus -F u2 / n2 with the holding
    # force F of the bordered solve at each sample (compiled against numpy terms: to
    # 1e-6 of the 8 kN's torque); the servo's torque keeps the design's peak within 1 %
    m2, a = drawing
    r = simulate_two_input(m2, a, cycles=2, samples=1440, steps=1440)
    st = loop_setup(m2, a, cycles=2, samples=1440, steps=1440)
    k = r.load_switches.sticks[-1]
    t_rel = r.t - r.t[0]
    inside = np.nonzero((t_rel > k["start_s"] + 1e-9) & (t_rel < k["end_s"]))[0]
    assert len(inside) > 10 and np.ptp(r.u[inside]) <= 1e-10
    n2 = st.control[TI.CONTROL_FIELDS.index("n2")]
    d = a.linkage.output_derivatives(r.q1, r.q2)
    scale = 8000.0 * float(np.max(np.abs(d.u2[inside]))) / n2
    for i in inside:
        y = (r.q1[i], r.q2[i], r.w1[i], r.w2[i])
        _, F = constrained_stick(st, y)
        want = st.torques(y[0], y[2], y[1], y[3])[1] - F * d.u2[i] / n2
        assert abs(r.servo_torque[i] - want) <= 1e-6 * scale
    assert not [w for w in r.warnings if "leverage" in w]
    peak = float(np.max(np.abs(a.hybrid["servo"].torque)))
    assert abs(float(np.max(np.abs(r.servo_torque))) - peak) <= 0.01 * peak


def test_the_record_keeps_the_last_cycle_s_switches(drawing, monkeypatch):
    # the ideal run's record is a ring of MAX_EVENTS rows (every drive model's
    # record_switch): with room for fewer switches than the run makes, it keeps the
    # latest, the last cycle's in time order as the run with room for all, and counts the
    # last cycle's it had no room for
    m2, a = drawing
    full = simulate_two_input(m2, a, cycles=4, samples=720, steps=720).load_switches
    n_last = len(full.events)
    assert full.total > 3 * n_last >= 12 and full.dropped == 0
    monkeypatch.setattr(TI, "MAX_EVENTS", n_last + 1)
    ring = simulate_two_input(m2, a, cycles=4, samples=720, steps=720).load_switches
    assert ring.total == full.total and ring.events == full.events and ring.dropped == 0
    monkeypatch.setattr(TI, "MAX_EVENTS", n_last - 2)
    short = simulate_two_input(m2, a, cycles=4, samples=720, steps=720).load_switches
    assert short.dropped == 2 and short.events == full.events[2:]
    assert short.to_dict()["dropped"] == 2
