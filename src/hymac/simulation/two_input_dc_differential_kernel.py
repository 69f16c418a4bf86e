"""The compiled dc closed loop of the differential machine: the RK4 integration of
:mod:`hymac.simulation.two_input_dc` (its module docstring derives the equations (E1)-(E3))
with the linkage terms of the differential followed by a one-degree-of-freedom linkage
(:class:`~hymac.linkage.two_input.differential.DifferentialLinkage`)::

    theta_3 = theta_0 + k1 q1 + k2 q2,      w_3 = k1 w1 + k2 w2
    M = J(theta_3) k k^T,                   c = 1/2 J'(theta_3) w_3^2 k,     dV/dq = 0

``J``, ``J'`` from the linkage's own compiled kernel (:func:`hymac.simulation.kernels.call_kernel`,
the kernel ``hymac simulate``'s engine calls), the servo voltage from
:func:`hymac.simulation.two_input_dc_kernel.servo_voltage` (the same command, feed-forward
and limit as the planar machines).  The state row and the parameter row are those of
:mod:`.two_input_dc_kernel` (:data:`~.two_input_dc_kernel.DC_STATE`,
:data:`~.two_input_dc_kernel.DC_FIELDS`); ``dprm = (k1, k2, theta_0)``.  No process load
(:func:`hymac.simulation.two_input_dc_differential.differential_dc_setup` refuses one), so
the load-work quadrature stays 0.
"""

from __future__ import annotations

import math

import numpy as np

from hymac._jit import cached_njit
from hymac.simulation.kernels import call_kernel
from hymac.simulation import two_input_dc_kernel as K

__all__ = ["differential_terms", "differential_dc_rhs", "run_differential_dc_loop"]

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(**_JIT)
def differential_terms(q1, q2, w1, w2, dprm, code, kp):
    """``(m11, m12, m22, c1, c2, J)`` of the module docstring at one state [kg m^2, N m,
    kg m^2]; ``code``, ``kp`` the linkage's kernel and its parameters."""
    k1, k2 = dprm[0], dprm[1]
    th = dprm[2] + k1 * q1 + k2 * q2
    J, dJ = call_kernel(code, th, kp)
    w3 = k1 * w1 + k2 * w2
    h = 0.5 * dJ * w3 * w3
    return J * k1 * k1, J * k1 * k2, J * k2 * k2, h * k1, h * k2, J


@cached_njit(**_JIT)
def differential_dc_rhs(y, dy, p, dprm, code, kp, breaks, cmd, ffc):
    """Write the time derivative of the state row ``y`` into ``dy`` ((E1)-(E3) of
    :mod:`hymac.simulation.two_input_dc` with the terms of :func:`differential_terms`)."""
    q1, q2, w1, w2, i1, i2 = y[0], y[1], y[2], y[3], y[4], y[5]
    m11, m12, m22, c1, c2, _ = differential_terms(q1, q2, w1, w2, dprm, code, kp)
    n1, n2 = p[K.N1], p[K.N2]
    om1, om2 = n1 * w1, n2 * w2
    fr1 = p[K.B1] * om1 + p[K.C1] * math.tanh(om1 / p[K.WS])
    fr2 = p[K.B2] * om2 + p[K.C2] * math.tanh(om2 / p[K.WS])
    f1 = n1 * (p[K.KT1] * i1 - fr1) - c1
    f2 = n2 * (p[K.KT2] * i2 - fr2) - c2
    a11, a12, a22 = m11 + p[K.J1], m12, m22 + p[K.J2]
    det = a11 * a22 - a12 * a12
    v1 = p[K.V1]
    v2, _, _ = K.servo_voltage(q1, q2, w1, w2, p, breaks, cmd, ffc)
    dy[0] = w1
    dy[1] = w2
    dy[2] = (a22 * f1 - a12 * f2) / det
    dy[3] = (a11 * f2 - a12 * f1) / det
    dy[4] = (v1 - p[K.R1] * i1 - p[K.KE1] * om1) / p[K.L1]
    dy[5] = (v2 - p[K.R2] * i2 - p[K.KE2] * om2) / p[K.L2]
    dy[6] = v1 * i1
    dy[7] = v2 * i2
    dy[8] = p[K.R1] * i1 * i1 + p[K.R2] * i2 * i2
    dy[9] = fr1 * om1 + fr2 * om2
    dy[10] = 0.0
    dy[11] = (p[K.KE1] - p[K.KT1]) * om1 * i1 + (p[K.KE2] - p[K.KT2]) * om2 * i2


@cached_njit(**_JIT)
def run_differential_dc_loop(y0, h, steps, cycles, keep, p, dprm, code, kp, breaks, cmd, ffc,
                             out, final):
    """Integrate ``cycles`` cycles of ``steps`` classical RK4 steps of ``h`` [s] from the
    state row ``y0`` (as :func:`hymac.simulation.two_input_dc_kernel.run_dc_loop`): the
    state before step ``keep[j]`` of the last cycle into ``out[j]``, the end into ``final``.

    Returns
    -------
    int
        0, or ``k + 1`` when the state became non-finite after the ``k``-th step overall.
    """
    n = y0.shape[0]
    y = y0.copy()
    yt = np.empty(n)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    half = 0.5 * h
    sixth = h / 6.0
    j = 0
    n_keep = keep.shape[0]
    for c in range(cycles):
        last = c == cycles - 1
        for i in range(steps):
            if last and j < n_keep and keep[j] == i:
                for m in range(n):
                    out[j, m] = y[m]
                j += 1
            differential_dc_rhs(y, k1, p, dprm, code, kp, breaks, cmd, ffc)
            for m in range(n):
                yt[m] = y[m] + half * k1[m]
            differential_dc_rhs(yt, k2, p, dprm, code, kp, breaks, cmd, ffc)
            for m in range(n):
                yt[m] = y[m] + half * k2[m]
            differential_dc_rhs(yt, k3, p, dprm, code, kp, breaks, cmd, ffc)
            for m in range(n):
                yt[m] = y[m] + h * k3[m]
            differential_dc_rhs(yt, k4, p, dprm, code, kp, breaks, cmd, ffc)
            ok = True
            for m in range(n):
                y[m] = y[m] + sixth * (k1[m] + 2.0 * k2[m] + 2.0 * k3[m] + k4[m])
                if not math.isfinite(y[m]):
                    ok = False
            if not ok:
                return c * steps + i + 1
    for m in range(n):
        final[m] = y[m]
    return 0
