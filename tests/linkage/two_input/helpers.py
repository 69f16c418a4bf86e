"""Shared checks for two-input linkages on a smooth synthetic trajectory."""

import numpy as np

from hymac.linkage.two_input import TwoInputMotion, input_torques, kinetic_energy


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
