"""The servo's position-consistent load feed-forward of the two-input closed loop.

The inverse analysis' servo torque (:func:`hymac.linkage.two_input.base.input_torques`,
:func:`hymac.analysis.requirements.drive_requirement`) is, on the motor shaft::

    T_ff(phi) = J_m n2 q2''(phi) + (tau2_inertial + dV/dq2 - F_d(phi) u_2(q_d)) / n2

with ``F_d`` the process force at the *designed* output and speed at the phase ``phi``.
Applied by phase, it pushes against the part when the design says the part is there, not
when the ram is: a ram that runs early leaves the load's range with the load's torque
still commanded, and a press overshoots its bottom dead centre.

The split.  The load enters Lagrange's equations through its virtual work
``dW = F du = F (u_1 dq1 + u_2 dq2)`` (``u_k = du/dq_k`` [m/rad], the linkage's Jacobian),
i.e. as the generalised forces ``Q_k = F u_k`` [N m]; the servo torque that balances the
servo crank's share on the motor shaft is::

    T_load(q, q') = -F(u(q), u'(q, q')) u_2(q) / n2                                  (1)

(checked against sympy's derivative of the closed-form ram travel and the Lagrange
torques of :func:`~hymac.linkage.two_input.base.input_torques`, tests).  The loop's
feed-forward is then the load-free inverse dynamics as a periodic spline over the phase
plus (1) at the measured state::

    T_ff0(phi_k) = T_ff(phi_k) - T_load(q_d(phi_k), q_d'(phi_k))                     (2)
    T2 = T_ff0(phi) + T_load(q, q') + (Kp e + Kd e') / n2

On the design (``q = q_d``, at the analysis' points) (2) + (1) is the analysis' torque to
one rounding; off it, the load torque is the one the plant feels, at the ram's actual
position, on the actual side of its speed, through the actual Jacobian.  A spline of the
load-free torque is also the better interpolant: the load's steps (the press: 0 -> 20 kN at
95 mm) are no longer in the curve the cubic passes through.

The force ``F`` is the plant's: in the compiled loops the load's region (table piece and
speed side, :mod:`hymac.simulation.two_input_load`) the integrator is in, so the
feed-forward switches exactly where the located load switches, and is smooth between;
``u``, ``u_2`` the exact terms' (:func:`hymac.linkage.two_input.compiled.direct_terms_acc`).
In a stick (the ram held at rest by the part) :func:`load_torque` is zero, as
``process_force`` at zero speed; the ideal loop adds the holding force's term there itself
(the stick as the combination of the two fed sides, eq. (3)-(4) of
:mod:`hymac.simulation.two_input_load`, ``two_input_kernel._stick_load``: a zero term made
the position loop wind up the part's force before the ram could lift off), the dc and ac
loops' amplifiers keep it zero.

The constant-speed crank's share ``-F u_1`` is not fed forward (its motor runs on its droop
line and the flywheel, as in the design).
"""

from __future__ import annotations

import numpy as np

from hymac._jit import cached_njit
from hymac.linkage.two_input.compiled import direct_terms
from hymac.simulation.two_input_load import STICK, segment_of, side_force

__all__ = ["load_torque", "load_torques", "design_load_torques"]

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(forceinline=True, **_JIT)
def load_torque(u, u2, side, seg, n2, lpos, lforce, stroke):
    """Eq. (1) of the module docstring: the servo motor's torque [N m] that balances the
    process load of the region ``(seg, side)`` (:mod:`hymac.simulation.two_input_load`)
    at the output ``u`` [m] with the Jacobian ``u2 = du/dq2`` [m/rad] and the servo's
    reduction ``n2`` [-]; zero without a load (``stroke`` 0) and in a stick."""
    if stroke == 0 or side == STICK:
        return 0.0
    return -side_force(u, side, seg, lpos, lforce, stroke) * u2 / n2


@cached_njit(**_JIT)
def load_torques(states, prm, n2, lpos, lforce, stroke, held):
    """Eq. (1) [N m] at the rows ``(q1, q2, q1', q2')`` of ``states`` [rad, rad/s] on the
    packed linkage ``prm`` (:func:`hymac.linkage.two_input.compiled.pack`): the region of
    each row from its output (:func:`~hymac.simulation.two_input_load.segment_of`) and the
    sign of its speed (zero speed, or ``held[i] != 0``: a stick, no load term)."""
    n = states.shape[0]
    out = np.zeros(n)
    if stroke == 0:
        return out
    for i in range(n):
        q1, q2, w1, w2 = states[i, 0], states[i, 1], states[i, 2], states[i, 3]
        t = direct_terms(q1, q2, w1, w2, prm)
        u, u1, u2 = t[7], t[8], t[9]
        v = u1 * w1 + u2 * w2
        side = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
        if held[i] != 0.0:
            side = 0.0
        out[i] = load_torque(u, u2, side, segment_of(u, lpos), n2, lpos, lforce, stroke)
    return out


def design_load_torques(q1, q2, w1, w2, force, prm, n2) -> np.ndarray:
    """``-F_d u_2(q_d) / n2`` [N m]: the load's part of the analysis' servo torque at its
    samples (the designed crank angles and speeds [rad, rad/s], the designed force
    ``F_d`` [N] of :attr:`~hymac.analysis.two_input.TwoInputAnalysis.force`), the
    Jacobian from the packed linkage ``prm`` -- what eq. (2) subtracts."""
    states = np.ascontiguousarray(np.column_stack([q1, q2, w1, w2]), dtype=float)
    u2 = _jacobian2(states, prm)
    return -np.asarray(force, float) * u2 / n2


@cached_njit(**_JIT)
def _jacobian2(states, prm):
    """``du/dq2`` [m/rad] at the rows of ``states``."""
    n = states.shape[0]
    out = np.empty(n)
    for i in range(n):
        out[i] = direct_terms(states[i, 0], states[i, 1], states[i, 2], states[i, 3], prm)[9]
    return out
