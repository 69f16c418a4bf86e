"""Shared checks for two-input linkages on a smooth synthetic trajectory, the closed-form
tracing motion of the five-bar path example, and the dc differential machine's run
beside ``hymac simulate``'s."""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from hymac.config_two_input import load_two_input
from hymac.linkage.two_input import TwoInputMotion, input_torques, kinetic_energy
from hymac.simulation import model as M
from hymac.simulation import two_input_dc_kernel as K
from hymac.simulation.api import simulate
from hymac.simulation.cases import motion_setup
from hymac.simulation.signals import ServoCommand
from hymac.simulation.two_input_dc_differential import (differential_dc_setup,
                                                        simulate_differential_dc)


EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
#: examples/five-bar-path.toml's period [s] and its constant-speed crank's speed [rad/s].
PATH_PERIOD = 0.4
PATH_W1 = 2 * math.pi / PATH_PERIOD


def five_bar_path():
    """The five-bar path example (examples/five-bar-path.toml)."""
    return load_two_input(EXAMPLES / "five-bar-path.toml")


def traced_servo(mach, link, q10, q20, amp, n=2 ** 16):
    """The closed-form tracing motion ``q1 = q10 + w1 t``, ``q2 = q20 + amp sin(w1 t)``
    (``tests/linkage/two_input/path_reference.py``'s ``TracedPath``) on ``n`` points of
    one period of its own clock, and the servo's torque and speed on ``link`` with
    ``mach``'s servo drive (:func:`input_torques` on the closed form, no load).

    Returns ``({"torque": [N m], "speed": [rad/s]}, step [s], motion)``."""
    td = np.arange(n) * (PATH_PERIOD / n)
    w1 = PATH_W1
    dense = TwoInputMotion(td, q10 + w1 * td, np.full_like(td, w1), 0 * td,
                           q20 + amp * np.sin(w1 * td), amp * w1 * np.cos(w1 * td),
                           -amp * w1 ** 2 * np.sin(w1 * td), np.zeros(td.size, bool))
    tau = input_torques(link, dense, 0.0)
    sv = mach.servo_drive
    r = sv.reduction
    return ({"torque": sv.inertia * r * dense.a2 + tau.tau2 / r, "speed": r * dense.w2},
            PATH_PERIOD / n, dense)


def smooth_motion(t, q10, w1, q20, amp, freq):
    """q1 = q10 + w1 t (constant speed), q2 = q20 + amp sin(2 pi freq t)."""
    t = np.asarray(t, float)
    om = 2 * np.pi * freq
    q1, q2 = q10 + w1 * t, q20 + amp * np.sin(om * t)
    return TwoInputMotion(t=t, q1=q1, w1=np.full_like(t, w1), a1=np.zeros_like(t), q2=q2,
                          w2=amp * om * np.cos(om * t), a2=-amp * om ** 2 * np.sin(om * t),
                          singular=np.zeros(t.shape, bool))


def energy_residual(linkage, motion_at, t, force=0.0, h=1e-6):
    """max |tau . q' - d(T + V)/dt + F u'| over t, relative to max |tau . q'|.

    dT/dt by a central difference at step h: truncation h^2/6 T''' and round-off
    eps T / h; for the sizes used (T ~ 1 J, T''' ~ 1e6 J/s^3 at most) both < 1e-6 W."""
    m = motion_at(t)
    tau = input_torques(linkage, m, np.full_like(t, force))
    p_in = tau.tau1 * m.w1 + tau.tau2 * m.w2
    mp, mm = motion_at(t + h), motion_at(t - h)
    dT = (kinetic_energy(linkage, mp.q1, mp.q2, mp.w1, mp.w2)
          - kinetic_energy(linkage, mm.q1, mm.q2, mm.w1, mm.w2)) / (2 * h)
    pot = getattr(linkage, "potential_energy", None)
    if pot is not None:
        dT = dT + (pot(mp.q1, mp.q2) - pot(mm.q1, mm.q2)) / (2 * h)
    d = linkage.output_derivatives(m.q1, m.q2)
    v = d.u1 * m.w1 + d.u2 * m.w2
    return np.max(np.abs(p_in - dT - (-force) * v)), np.max(np.abs(p_in))


def dc_differential_against_simulate(rig, mach, a, name, inner, cycles=3,
                                     with_load=False):
    """The two-input dc run of the differential machine ``mach`` on its analysed motion
    ``a`` and ``hymac simulate``'s of the same rig, motion ``name``, command and start,
    with the same RK4 step (``inner`` a sample step) and sample instants.

    ``hymac simulate``'s cam is on the constant-speed motor's angle ``theta_1 = n1 (q1 -
    q10)``, the servo's ``theta_2 = n2 (q2 + q10 - theta_30)`` (``theta_3`` the same crank
    angle), as a dense table of the two-input command spline: its linear look-up is the one
    difference between the commands, ``c_mis`` (the servo crank's largest [rad]).
    ``with_load``: ``hymac simulate`` applies the rig's process load of the motion (as
    ``hymac simulate`` does, :func:`~hymac.simulation.cases.motion_setup`).  Returns a
    namespace: ``two`` (the two-input result), ``last`` (``hymac simulate``'s states at the
    last cycle's samples, ``t = k period / 180``), ``est`` (its Richardson error estimate),
    ``c_mis``, ``dq2`` (the servo cranks' difference at each sample [rad]) and ``dq1``
    (the constant-speed cranks' largest [rad])."""
    steps = 180 * inner
    two = simulate_differential_dc(mach, a, cycles=cycles, samples=180, steps=steps,
                                   energy_bound=False)
    st = differential_dc_setup(mach, a, cycles=cycles, samples=180, steps=steps)
    p = st.p
    n1, n2, q10, q20 = p[K.N1], p[K.N2], p[K.Q10], p[K.Q20]
    ms = motion_setup(rig, name, "hybrid", cam=True)
    plant, th30 = ms.plant, ms.plant.crank_angle_offset
    N = 180 * 64
    ph = np.linspace(0.0, 2 * np.pi, N + 1)
    cmd = ServoCommand("master", 0.0, 2 * np.pi * n1 / N,
                       n2 * (q20 + st.base.command(ph) + q10 - th30),
                       n2 * st.base.command(ph, 1) / n1)
    fine = np.linspace(0.0, 2 * np.pi, 200_001)
    c_mis = float(np.max(np.abs(cmd.evaluate(0.0, fine * n1, 1.0)[0]
                                - n2 * (q20 + st.base.command(fine) + q10 - th30)))) / n2
    y = np.zeros(M.N_STATE)
    y0 = st.y0
    y[[0, 1, 2]] = n1 * (y0[0] - q10), n1 * y0[2], y0[4]
    y[[3, 4, 5]] = n2 * (y0[1] + q10 - th30), n2 * y0[3], y0[5]
    ref = simulate(plant, rig.linkage, cmd, period=a.period, cycles=cycles, y0=y,
                   inner_steps=inner, error_estimate=True,
                   load=ms.load if with_load else None)
    assert ref.integration["inner_step"] == pytest.approx(st.h, rel=1e-14)
    last = ref.states[-181:-1]
    assert np.allclose(ref.time[-181:-1], two.t, rtol=0, atol=1e-12)
    return SimpleNamespace(
        two=two, last=last, est=ref.integration["estimated_error"], c_mis=c_mis,
        dq2=np.abs(last[:, 3] / n2 - q10 + th30 - two.q2),
        dq1=float(np.max(np.abs(last[:, 0] / n1 + q10 - two.q1))))
def both_strokes_drawing(machine, force=8000.0):
    """The seven-link press ``machine`` with its ``drawing`` motion's load on both strokes
    past the bottom dwell (``force`` [N] from 60 to 101 mm): the part holds the ram at
    rest there (``F+ = -force < F_s < F- = +force``), a stick the state law feeds forward.
    Returns ``(machine, analysis)``."""
    import dataclasses

    from hymac.analysis.two_input import analyse_two_input
    spec = machine.motions["drawing"]
    spec = dataclasses.replace(spec, load=dataclasses.replace(
        spec.load, position=(0.06, 0.101), force=(force, force), stroke="both"))
    m2 = dataclasses.replace(machine, motions={"drawing": spec})
    return m2, analyse_two_input(m2, ["drawing"]).motions["drawing"]


def constrained_stick(setup, y):
    """``(y', F)``: the closed loop of ``setup`` (a :class:`~hymac.simulation.two_input.LoopSetup`
    with the state law) at the state ``y = (q1, q2, q1', q2')`` with the output held
    (``u'' = 0``), its accelerations and the holding force ``F`` [N] solved together from
    the bordered system of the 2-DOF equations and the constraint::

        A q'' - F (u_1, 0) = f,   u_1 q1'' + u_2 q2'' = -u_vv

    (the load's ``F (u_1, u_2)`` plus the servo's feed-forward ``-F u_2``), on the
    linkage's numpy methods -- none of the kernels' terms or stick formulas."""
    from hymac.linkage.two_input.base import velocity_terms
    from hymac.simulation.two_input_kernel import CONTROL_FIELDS
    c = dict(zip(CONTROL_FIELDS, setup.control.tolist()))
    link = setup.linkage
    q1, q2, w1, w2 = (float(v) for v in y)
    T1, T2 = setup.torques(q1, w1, q2, w2)
    M = link.mass_matrix(q1, q2)
    c1, c2 = velocity_terms(link, q1, q2, w1, w2)
    grad = getattr(link, "potential_gradient", None)
    g1, g2 = grad(q1, q2) if grad is not None else (0.0, 0.0)
    d = link.output_derivatives(q1, q2)
    uvv = float(d.u11 * w1 ** 2 + 2 * d.u12 * w1 * w2 + d.u22 * w2 ** 2)
    K = np.array([[float(M.m11) + c["J1"], float(M.m12), -float(d.u1)],
                  [float(M.m12), float(M.m22) + c["J2"], 0.0],
                  [float(d.u1), float(d.u2), 0.0]])
    rhs = np.array([c["n1"] * T1 - float(c1) - float(g1), c["n2"] * T2 - float(c2) - float(g2),
                    -uvv])
    x = np.linalg.solve(K, rhs)
    return np.array([w1, w2, x[0], x[1]]), float(x[2])


def constrained_dc_stick(setup, y, fed=True):
    """``(y', F)``: the dc loop of ``setup`` (a :class:`~hymac.simulation.two_input_dc.DCSetup`)
    at the state ``y = (q1, q2, q1', q2', I1, I2)`` with the output held (``u'' = 0``): the
    accelerations and the holding force ``F`` [N] from the bordered system of the 2-DOF
    equations (the armatures' torques ``Kt I``, the shafts' friction) and the constraint::

        A q'' - F (u_1, u_2) = f(I),   u_1 q1'' + u_2 q2'' = -u_vv

    and the armatures' ``L I' = V - R I - Ke n w``, the servo amplifier's voltage with the
    load feed-forward ``-F u_2 / n2`` (``fed``; 0 otherwise) -- the linkage's numpy methods,
    none of the kernels' terms or stick formulas (the amplifier's law is
    :func:`~hymac.simulation.two_input_dc_kernel.servo_voltage`)."""
    from hymac.linkage.two_input.base import velocity_terms
    p, link = setup.p, setup.base.linkage
    _, breaks, cc, fc, *_ = setup.args()
    q1, q2, w1, w2, i1, i2 = (float(v) for v in y[:6])
    M = link.mass_matrix(q1, q2)
    c1, c2 = velocity_terms(link, q1, q2, w1, w2)
    grad = getattr(link, "potential_gradient", None)
    g1, g2 = grad(q1, q2) if grad is not None else (0.0, 0.0)
    d = link.output_derivatives(q1, q2)
    u1, u2 = float(d.u1), float(d.u2)
    uvv = float(d.u11 * w1 ** 2 + 2 * d.u12 * w1 * w2 + d.u22 * w2 ** 2)
    om1, om2 = p[K.N1] * w1, p[K.N2] * w2
    fr1 = p[K.B1] * om1 + p[K.C1] * math.tanh(om1 / p[K.WS])
    fr2 = p[K.B2] * om2 + p[K.C2] * math.tanh(om2 / p[K.WS])
    A = np.array([[float(M.m11) + p[K.J1], float(M.m12), -u1],
                  [float(M.m12), float(M.m22) + p[K.J2], -u2],
                  [u1, u2, 0.0]])
    rhs = np.array([p[K.N1] * (p[K.KT1] * i1 - fr1) - float(c1) - float(g1),
                    p[K.N2] * (p[K.KT2] * i2 - fr2) - float(c2) - float(g2), -uvv])
    x = np.linalg.solve(A, rhs)
    F = float(x[2])
    v2, _, _ = K.servo_voltage(q1, q2, w1, w2, p, breaks, cc, fc,
                               -F * u2 / p[K.N2] if fed else 0.0)
    di1 = (p[K.V1] - p[K.R1] * i1 - p[K.KE1] * om1) / p[K.L1]
    di2 = (v2 - p[K.R2] * i2 - p[K.KE2] * om2) / p[K.L2]
    return np.array([w1, w2, x[0], x[1], di1, di2]), F
