"""The differential machine's stick at a dead centre (``u_1 = u_2 = 0``) under a load
(issue 14, left open 8): the stick force has no leverage there
(:func:`hymac.simulation.two_input_load.stick_force`: its limit, never a division by the
zero ``J A^-1 J^T`` nor a NaN), and a run that starts with the slider at rest in the bottom
dead centre inside a load on both strokes (the rig's ``rrd`` turned to start mid-way
through its bottom dwell, the differential holding the crank at the dead centre) begins
in the stick, which ends within the first step, the slider moving off the way the dead
centre lets it (into ``u > 0``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config import load_rig
from hymac.linkage.two_input.compiled import direct_terms_acc, loop_prm
from hymac.linkage.two_input.differential import differential_machine
from hymac.motion.profile import MotionProfile
from hymac.motion.segments import PolynomialSegment
from hymac.motion.spec import ProcessLoad
from hymac.simulation import two_input_kernel as K
from hymac.simulation.two_input import loop_setup, simulate_two_input
from hymac.simulation.two_input_dc_differential import simulate_differential_dc
from hymac.simulation.two_input_load import STICK, UP, stick_force
from hymac.simulation.two_input_switching import switch_rule


def test_the_stick_force_at_a_dead_centre_is_its_limit_not_a_nan():
    a = (1.1, 0.006, 0.008)
    # at rest in the dead centre (u'' = 0 whatever the force): the load-free 0 holds it
    assert stick_force(*a, 3.0, -2.0, 0.0, 0.0, 0.0) == (0.0, np.inf)
    # passing through (u'' = u_vv != 0 whatever the force): no force holds it
    assert stick_force(*a, 3.0, -2.0, 0.0, 0.0, 8.56) == (-np.inf, np.inf)
    assert stick_force(*a, 3.0, -2.0, 0.0, 0.0, -8.56) == (np.inf, np.inf)
    # the limit of eq. (2) approaching it along the differential's Jacobian (1, 1) s'
    # (F s^2 -> -u_vv / ((1, 1) A^-1 (1, 1)^T), finite off it)
    lim = -8.56 * (a[0] * a[2] - a[1] ** 2) / (a[2] - 2 * a[1] + a[0])
    for s in (1e-6, 1e-7, 1e-8):
        F, m = stick_force(*a, 3.0, -2.0, s, s, 8.56)
        assert np.isfinite(F) and np.isfinite(m)
        assert F * s * s == pytest.approx(lim, rel=1e-3)
    # entering the stick there projects nothing (v = J q' = 0, m = inf): the rates stay
    lpos, lforce = np.array([0.0, 0.02]), np.array([100.0, 100.0])
    side, seg, w1, w2, F = switch_rule(3, 0.0, 0.0, 0.0, np.inf, 0.0, 0.0, *a, 10.47, -10.47,
                                       UP, 0, lpos, lforce, 3)
    assert (side, seg, w1, w2, F) == (STICK, 0, 10.47, -10.47, 0.0)


@pytest.fixture(scope="module")
def dwell_start():
    """The rig's rrd started 30 ms into its bottom dwell (u = 0, the crank held at the
    x = 0 dead centre by the differential, x' = 0), 100 N on both strokes over 0 ... 20 mm
    (across the dead centre): ``(machine, analysis)``."""
    rig = load_rig()
    spec = rig.motions["rrd"]
    prof, d = spec.profile, 0.03
    segs = [PolynomialSegment(0.0, d, (0.0,), name="dwell a")]
    segs += [PolynomialSegment(s.t0 + d, s.t1 + d, s.coeffs, name=s.name,
                               end_coeffs=s.end_coeffs) for s in prof.segments[:-1]]
    segs.append(PolynomialSegment(prof.segments[-1].t0 + d, prof.period, (0.0,),
                                  name="dwell b"))
    spec = dataclasses.replace(spec, profile=MotionProfile(segs, period=prof.period),
                               load=ProcessLoad((0.0, 0.02), (100.0, 100.0), "both"))
    r = dataclasses.replace(rig, motions={**rig.motions, "rrd": spec})
    m = differential_machine(r, motions=["rrd"])
    return m, analyse_two_input(m, ["rrd"], 180).motions["rrd"]


def test_a_run_from_rest_in_the_dead_centre_starts_in_the_stick(dwell_start):
    m, a = dwell_start
    st = loop_setup(m, a, cycles=1, samples=90, steps=720)
    prm, _, breaks, cc, fc, lpos, lforce, stroke = st.compiled
    y0 = st.y0
    t = direct_terms_acc(y0[0], y0[1], y0[2], y0[3], prm)
    assert t[7:] == (0.0, 0.0, 0.0, 0.0)            # u, u1, u2, u_vv: at rest in it
    # the start's region: the stick (F_eq = 0 inside [-100, 100] N); before, the NaN of
    # -inf * 0 failed every test of the rules and put the slider on the "up" side, which
    # the dead centre (u's minimum) does not allow
    ctrl = K.switch_control(y0, loop_prm(prm), st.control, breaks, cc, fc, lpos, lforce,
                            stroke)
    assert ctrl[K.SIDE] == STICK and ctrl[K.SEG] == 0
    r = simulate_two_input(m, a, cycles=1, samples=90, steps=720)
    first = r.load_switches.events[0]
    # the stick ends at once (the drive moves the crank off the dead centre; F_eq, now of
    # a finite leverage, leaves [F+, F-] within the first step) with the slider going down
    assert first["kind"] == "stick ends (F+)" and first["side"] == "down"
    assert first["time_s"] < r.period / 720 and first["position_m"] == 0.0
    for f in ("q1", "q2", "w1", "w2", "u", "servo_torque", "motor_torque"):
        assert np.all(np.isfinite(getattr(r, f))), f
    assert np.min(r.u) >= -1e-12 and r.tracking_error < 1e-3


def test_the_dc_run_from_the_dead_centre_has_no_nan(dwell_start):
    m, a = dwell_start
    r = simulate_differential_dc(m, a, cycles=1, samples=90, steps=3600)
    first = r.load_switches.events[0]
    assert first["kind"] == "stick ends (F+)" and first["side"] == "down"
    for f in ("q1", "q2", "w1", "w2", "u", "servo_torque", "motor_torque"):
        assert np.all(np.isfinite(getattr(r, f))), f
    assert abs(r.energy["closure_J"]) <= r.energy["closure_bound_J"]
