"""The compiled dc closed loop of the differential machine on its linkage's own kernel: the
RK4 integration of :mod:`hymac.simulation.two_input_dc` (its module docstring derives the
equations (E1)-(E3)) with the linkage terms of the differential followed by a one-degree-of-freedom linkage
(:class:`~hymac.linkage.two_input.differential.DifferentialLinkage`)::

    theta_3 = theta_0 + k1 q1 + k2 q2,      w_3 = k1 w1 + k2 w2
    M = J(theta_3) k k^T,                   c = 1/2 J'(theta_3) w_3^2 k,     dV/dq = 0

``J``, ``J'`` from the linkage's own compiled kernel (:func:`hymac.simulation.kernels.call_kernel`,
the kernel ``hymac simulate``'s engine calls); the shafts, armatures, servo voltage and
quadratures are the dc kernel's (:mod:`.two_input_dc_kernel`: the same command,
feed-forward and limit as the planar machines), the RK4 step the shared
:func:`~hymac.simulation.two_input_switching.rk4_region` (the model's right-hand side by
the overload of :func:`~hymac.simulation.two_input_switching.model_rhs` here).  The state row and the parameter row are those of
:mod:`.two_input_dc_kernel` (:data:`~.two_input_dc_kernel.DC_STATE`,
:data:`~.two_input_dc_kernel.DC_FIELDS`); ``dprm = (k1, k2, theta_0)``.  The loop of a
linkage other than the slider-crank behind the differential (a rig's four-bar,
:mod:`hymac.simulation.two_input_dc_differential_linkage`), which the compiled two-input
terms do not cover; the slider-crank runs the dc kernel itself on those terms
(:mod:`hymac.simulation.two_input_dc_differential`).  No process load (the set-up refuses
one), so the load-work quadrature stays 0.
"""

from __future__ import annotations

import math

import numpy as np
from numba.core import types
from numba.extending import overload

from hymac._jit import cached_njit
from hymac.simulation.kernels import call_kernel
from hymac.simulation import two_input_dc_kernel as K
from hymac.simulation.two_input_switching import model_rhs, rk4_region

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
    :mod:`hymac.simulation.two_input_dc` with the terms of :func:`differential_terms`; the
    armatures, shafts and quadratures of :mod:`.two_input_dc_kernel`, no load)."""
    m11, m12, m22, c1, c2, _ = differential_terms(y[0], y[1], y[2], y[3], dprm, code, kp)
    om1, om2, fr1, fr2 = K._shafts(y[2], y[3], p)
    f1 = p[K.N1] * (p[K.KT1] * y[4] - fr1) - c1
    f2 = p[K.N2] * (p[K.KT2] * y[5] - fr2) - c2
    K._derivatives(y, dy, p, breaks, cmd, ffc, m11 + p[K.J1], m12, m22 + p[K.J2], f1, f2, 0.0,
                   0.0, om1, om2, fr1, fr2, 0.0)


@overload(model_rhs, jit_options=_JIT, inline="always")
def _model_rhs(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
    """:func:`~.two_input_switching.model_rhs` of the differential's dc model: ``prm`` is
    ``dprm``, ``drive = (code, kp, breaks, cmd, ffc)`` (no load: the region unused)."""
    if isinstance(drive, types.BaseTuple) and len(drive) == 5:
        def impl(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
            differential_dc_rhs(y, dy, p, prm, drive[0], drive[1], drive[2], drive[3],
                                drive[4])
        return impl
    return None


@cached_njit(**_JIT)
def run_differential_dc_loop(y0, h, steps, cycles, keep, p, dprm, code, kp, breaks, cmd, ffc,
                             out, final):
    """Integrate ``cycles`` cycles of ``steps`` classical RK4 steps of ``h`` [s] from the
    state row ``y0`` (as :func:`hymac.simulation.two_input_dc_kernel.run_dc_loop`, each step
    :func:`~hymac.simulation.two_input_switching.rk4_region`): the state before step
    ``keep[j]`` of the last cycle into ``out[j]``, the end into ``final``.

    Returns
    -------
    int
        0, or ``k + 1`` when the state became non-finite after the ``k``-th step overall.
    """
    n = y0.shape[0]
    y = y0.copy()
    wk = np.empty((6, n))
    ya = wk[5]
    none = np.zeros(0)
    reg = np.zeros(2)
    drive = (code, kp, breaks, cmd, ffc)
    j = 0
    n_keep = keep.shape[0]
    for c in range(cycles):
        last = c == cycles - 1
        for i in range(steps):
            if last and j < n_keep and keep[j] == i:
                for m in range(n):
                    out[j, m] = y[m]
                j += 1
            rk4_region(y, h, ya, wk, p, dprm, drive, none, none, 0, reg)
            ok = True
            for m in range(n):
                y[m] = ya[m]
                if not math.isfinite(y[m]):
                    ok = False
            if not ok:
                return c * steps + i + 1
    for m in range(n):
        final[m] = y[m]
    return 0
