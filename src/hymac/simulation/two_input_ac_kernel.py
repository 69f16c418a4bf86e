"""The compiled closed loop of the two-input machine with today's drives -- a PMSM servo with
its drive's cascade on crank 2, a squirrel-cage induction motor on crank 1 -- in one numba
function: :mod:`hymac.simulation.two_input_ac` derives the equations.

The drives' arithmetic is the slider-crank machine's, called (and inlined by numba) from
:mod:`hymac.simulation.drive_kernel`: :func:`~hymac.simulation.drive_kernel.constant_side`,
:func:`~hymac.simulation.drive_kernel.pmsm_side`,
:func:`~hymac.simulation.drive_kernel.cascade_sample`; the linkage terms are
:func:`hymac.linkage.two_input.compiled.direct_terms`, the servo command and feed-forward
the splines of :func:`hymac.simulation.two_input_kernel.ppoly_periodic`, as in the dc loop
(:mod:`hymac.simulation.two_input_dc_kernel`); a process load as there, its region's force
(:func:`ac_rhs_region`) with the switches located in each RK4 step on the sample's held
voltages (:func:`hymac.simulation.two_input_switching.step_located`).

The parameter row ``p`` is the drive kernel's (its named slots, :data:`N_P` of them) with
the two-input slots appended: :data:`Q10`, :data:`Q20` the crank starts [rad] (the cam's
origin) and :data:`JR2` the catalogue rotor's inertia on the servo motor's shaft that the
inverse analysis' feed-forward torque does not hold [kg m^2], :data:`LFF` the load
feed-forward flag (1: the spline ``ffc`` is the load-free feed-forward and the process
load's torque at the state's load region, eq. (1) of
:mod:`hymac.simulation.two_input_load_feedforward`, is added at each control sample; 0:
the spline is the analysis' torque with its load by phase).  In the drive kernel's slots
``J1``, ``J2`` are the drive inertias reflected to the cranks [kg m^2], ``N1``, ``N2`` the
motor speed / crank speed ratios.

State row (:data:`AC_STATE`, length 15)::

    0 q1  1 q2 [rad]   2 q1'  3 q2' [rad/s]
    4 T_e [N m]  the induction motor's torque     5 z1 [rad]  its inverter speed-loop integral
    6 i_q  7 i_d [A peak]  the PMSM's dq currents
    8 E_el1   air-gap energy of the induction motor, integral of T_e w_field [J]
    9 E_rot   its rotor (slip) loss, integral of T_e (w_field - w_m) [J]
    10 E_el2  electrical energy into the PMSM, integral of 3/2 (v_q i_q + v_d i_d) [J]
    11 E_cu2  its copper loss [J]   12 E_fe2  its iron loss [J]
    13 E_mm2  its back-EMF energy less its shaft energy (Ke / Kt mismatch) [J]
    14 W_ld   work done on the process load, integral of -F u' [J]

Every argument is a float, an integer or a float64 array (one fixed signature, numba's disk
cache serves it to later processes).
"""

from __future__ import annotations

import math

import numpy as np
from numba.core import types
from numba.extending import overload

from hymac._jit import cached_njit
from hymac.linkage.two_input.compiled import direct_terms
from hymac.simulation import drive_kernel as D
from hymac.simulation.drive_kernel import cascade_sample, cascade_start, constant_side, pmsm_side
from hymac.linkage.two_input.compiled import direct_terms_acc
from hymac.simulation.two_input_dc_kernel import load_state_of, region_load, stick_feed
from hymac.simulation.two_input_kernel import ppoly_periodic, process_force
from hymac.simulation.two_input_load import STICK, segment_of
from hymac.simulation.two_input_load_feedforward import load_torque
from hymac.simulation.two_input_switching import (model_load_state, model_rhs, rk4_region,
                                                  start_region, step_located)

__all__ = ["run_ac_loop", "ac_rhs", "ac_rhs_region", "AC_STATE", "N_AC_STATE", "N_P", "Q10", "Q20", "JR2",
           "LFF", "N_LOG", "servo_command", "sample_load_ff"]

Q10, Q20, JR2, LFF = D.N_P, D.N_P + 1, D.N_P + 2, D.N_P + 3
#: Length of the parameter row.
N_P = D.N_P + 4
#: Names of the state row.
AC_STATE = ("q1", "q2", "w1", "w2", "induction_torque", "speed_integral", "iq", "id",
            "air_gap_energy", "rotor_loss", "electrical_energy2", "copper_loss2", "iron_loss2",
            "mismatch2", "load_work")
N_AC_STATE = len(AC_STATE)
#: Logged besides the state at each recorded sample: q2*, q2*', i_q command, v_q, v_d.
N_LOG = 5

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(**_JIT)
def servo_command(q1, w1, p, breaks, cmd, cmd2, ffc, tld):
    """``(q2*, w2*, i_ff)``: the servo crank's command on the cam ``phi = q1 - q1(0)``
    [rad, rad/s] and the cascade's current feed-forward [A peak],
    ``(T_ff(phi) + T_load + J_R2 n2 q2*''(phi) w1^2) / k_T`` (the inverse analysis' motor
    torque, the load's ``tld`` [N m] at the state, :func:`sample_load_ff`, 0 without, plus
    the catalogue rotor's inertia torque, the master's own acceleration neglected;
    ``k_T = 3/2 p psi_T``)."""
    ph = q1 - p[Q10]
    q2c = p[Q20] + ppoly_periodic(ph, breaks, cmd, 0)
    w2c = ppoly_periodic(ph, breaks, cmd, 1) * w1
    a2c = ppoly_periodic(ph, breaks, cmd2, 1) * w1 * w1
    tff = ppoly_periodic(ph, breaks, ffc, 0) + p[JR2] * p[D.N2] * a2c
    if tld != 0.0:
        tff = tff + tld
    return q2c, w2c, tff / (1.5 * p[D.PP] * p[D.PSIT])


@cached_njit(**_JIT)
def sample_load_ff(y, p, prm, reg, fresh, lpos, lforce, stroke):
    """The load feed-forward [N m] of a control sample at the state row ``y``: eq. (1) of
    :mod:`hymac.simulation.two_input_load_feedforward` in the loop's load region ``reg``
    (``fresh``: none located yet, the region of the output and the sign of its speed, as
    :func:`~hymac.simulation.two_input_load_feedforward.load_torques`); in a stick
    ``-F_eq u_2 / n2`` of the holding force at the sample's state
    (:func:`~hymac.simulation.two_input_dc_kernel.stick_feed`; the currents hold the
    torque, so the voltages do not enter ``F_eq``)."""
    if not fresh and reg[0] == STICK:
        a11, a12, a22, f1, f2, u, u1, u2, uvv = _stick_terms(y, p, prm)
        feq = region_load(u, a11, a12, a22, f1, f2, u1, u2, uvv, reg, lpos, lforce, stroke)
        return stick_feed(a11, a12, a22, f1, f2, u1, u2, uvv, feq, p[D.N2])[0]
    t = direct_terms(y[0], y[1], y[2], y[3], prm)
    u, u1, u2 = t[7], t[8], t[9]
    if fresh:
        v = u1 * y[2] + u2 * y[3]
        side = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
        seg = segment_of(u, lpos)
    else:
        side, seg = reg[0], int(reg[1])
    return load_torque(u, u2, side, seg, p[D.N2], lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def _write(y, dy, a11, a12, a22, f1, f2, F, du, dx1, dz1, dia, did, pel1, prot, pel2, pcu2,
           pfe2, pmm2):
    """Write ``dy`` from the loop's mass matrix ``A`` [kg m^2], the generalised forces
    ``f`` with the load [N m], the load ``F`` [N], the output's speed ``du`` [m/s] and the
    drives' rates and powers (:func:`~hymac.simulation.drive_kernel.constant_side`,
    :func:`~hymac.simulation.drive_kernel.pmsm_side`)."""
    det = a11 * a22 - a12 * a12
    dy[0] = y[2]
    dy[1] = y[3]
    dy[2] = (a22 * f1 - a12 * f2) / det
    dy[3] = (a11 * f2 - a12 * f1) / det
    dy[4] = dx1
    dy[5] = dz1
    dy[6] = dia
    dy[7] = did
    dy[8] = pel1
    dy[9] = prot
    dy[10] = pel2
    dy[11] = pcu2
    dy[12] = pfe2
    dy[13] = pmm2
    dy[14] = -F * du


@cached_njit(**_JIT)
def ac_rhs(y, dy, p, prm, vq, vd, lpos, lforce, stroke):
    """Write the time derivative of the state row ``y`` (module docstring) with the PMSM's
    voltages ``vq``, ``vd`` [V peak] held into ``dy``, the load the plain switched force of
    :func:`~hymac.simulation.two_input_kernel.process_force` (unlocated; the loop with a
    load runs :func:`ac_rhs_region`)."""
    q1, q2, w1, w2 = y[0], y[1], y[2], y[3]
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2 = direct_terms(q1, q2, w1, w2, prm)
    dx1, dz1, tq1, pel1, prot = constant_side(p, y[4], y[5], w1)
    dia, did, tq2, pel2, pcu2, pfe2, pmm2 = pmsm_side(p, w2, y[6], y[7], vq, vd)
    f1 = tq1 - c1 - g1
    f2 = tq2 - c2 - g2
    du = u1 * w1 + u2 * w2
    F = 0.0
    if stroke != 0:
        F = process_force(u, du, lpos, lforce, stroke)
        f1 = f1 + F * u1
        f2 = f2 + F * u2
    _write(y, dy, m11 + p[D.J1], m12, m22 + p[D.J2], f1, f2, F, du, dx1, dz1, dia, did, pel1,
           prot, pel2, pcu2, pfe2, pmm2)


@cached_njit(**_JIT)
def ac_rhs_region(y, dy, p, prm, vq, vd, lpos, lforce, stroke, reg):
    """:func:`ac_rhs` with the load of the region ``reg = (side, seg)``
    (:mod:`hymac.simulation.two_input_switching`), smooth inside the region."""
    w1, w2 = y[2], y[3]
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = direct_terms_acc(y[0], y[1], w1, w2, prm)
    dx1, dz1, tq1, pel1, prot = constant_side(p, y[4], y[5], w1)
    dia, did, tq2, pel2, pcu2, pfe2, pmm2 = pmsm_side(p, w2, y[6], y[7], vq, vd)
    f1 = tq1 - c1 - g1
    f2 = tq2 - c2 - g2
    a11, a22 = m11 + p[D.J1], m22 + p[D.J2]
    F = region_load(u, a11, m12, a22, f1, f2, u1, u2, uvv, reg, lpos, lforce, stroke)
    _write(y, dy, a11, m12, a22, f1 + F * u1, f2 + F * u2, F, u1 * w1 + u2 * w2, dx1, dz1,
           dia, did, pel1, prot, pel2, pcu2, pfe2, pmm2)


@cached_njit(forceinline=True, **_JIT)
def _stick_terms(y, p, prm, vq=0.0, vd=0.0):
    """``(a11, a12, a22, f1, f2, u, u1, u2, u_vv)`` at the state row ``y``: the loop's mass
    matrix [kg m^2], the generalised forces without the load [N m] (the drives' torques,
    their currents' and the induction motor's state: the held voltages ``vq``, ``vd`` do
    not enter them), the output [m], its Jacobian [m/rad] and ``u_vv`` [m/s^2]."""
    w1, w2 = y[2], y[3]
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = direct_terms_acc(y[0], y[1], w1, w2, prm)
    tq1 = constant_side(p, y[4], y[5], w1)[2]
    tq2 = pmsm_side(p, w2, y[6], y[7], vq, vd)[2]
    return m11 + p[D.J1], m12, m22 + p[D.J2], tq1 - c1 - g1, tq2 - c2 - g2, u, u1, u2, uvv


@cached_njit(forceinline=True, **_JIT)
def _load_state(y, p, prm, vq, vd):
    """``(u, v, F_eq, m, u1, u2, a11, a12, a22)`` at the state row ``y`` with the held
    voltages (:mod:`hymac.simulation.two_input_switching`'s load state)."""
    a11, a12, a22, f1, f2, u, u1, u2, uvv = _stick_terms(y, p, prm, vq, vd)
    return load_state_of(y[2], y[3], a11, a12, a22, f1, f2, u, u1, u2, uvv)


def _held_voltages(drive):
    return (isinstance(drive, types.BaseTuple) and len(drive) == 2
            and all(isinstance(t, types.Float) for t in drive))


@overload(model_rhs, jit_options=_JIT, inline="always")
def _model_rhs(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
    """:func:`~.two_input_switching.model_rhs` of the ac model: ``drive = (vq, vd)``, the
    cascade's held voltages (:func:`ac_rhs_region`; ``reg`` None: no region, the plain
    :func:`ac_rhs`, the loop's step without a load)."""
    if _held_voltages(drive) and isinstance(reg, types.NoneType):
        def plain(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
            ac_rhs(y, dy, p, prm, drive[0], drive[1], lpos, lforce, stroke)
        return plain
    if _held_voltages(drive):
        def impl(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
            ac_rhs_region(y, dy, p, prm, drive[0], drive[1], lpos, lforce, stroke, reg)
        return impl
    return None


@overload(model_load_state, jit_options=_JIT, inline="always")
def _model_load_state(y, p, prm, drive):
    """:func:`~.two_input_switching.model_load_state` of the ac model (:func:`_load_state`)."""
    if _held_voltages(drive):
        def impl(y, p, prm, drive):
            return _load_state(y, p, prm, drive[0], drive[1])
        return impl
    return None


@cached_njit(**_JIT)
def run_ac_loop(y0, ts, n, cycles, sub, nv, npos, keep, p, prm, breaks, cmd, cmd2, ffc,
                lpos, lforce, stroke, speed_limit, out, log, first, final, limits, events,
                count):
    """Integrate ``cycles`` cycles of ``n`` control samples of ``ts`` [s] from the state row
    ``y0``, ``sub`` classical RK4 steps a sample on the voltages the cascade holds
    (:func:`~hymac.simulation.drive_kernel.cascade_sample`: its current loop every sample,
    velocity loop every ``nv``, position loop every ``npos``).

    Writes the state at sample ``keep[j]`` of the last cycle into ``out[j]`` and
    ``(q2*, w2*, i_q command, v_q, v_d)`` there into ``log[j]``, the state at the start of
    the last cycle into ``first`` and at its end into ``final``, and into ``limits`` the
    last cycle's shares of current-loop samples at the voltage limit and of velocity-loop
    samples at the current limit.  With a process load (``stroke`` > 0) each RK4 step
    locates the load's switches
    (:func:`~hymac.simulation.two_input_switching.step_located`) and records them in ``events`` and
    ``count`` as :func:`hymac.simulation.two_input_kernel.run_loop` does; without one each
    step is the plain RK4 step (unchanged).

    Returns
    -------
    int
        0, or ``k + 1`` when the state became non-finite (or a crank exceeded
        ``speed_limit`` [rad/s]) in the ``k``-th sample overall.
    """
    m = y0.shape[0]
    y = y0.copy()
    wk = np.empty((8, m))
    reg = np.zeros(2)
    count[0] = 0
    count[1] = 0
    count[2] = 0
    h = ts / sub
    st = cascade_start(p, y[1], y[3])
    j = 0
    n_keep = keep.shape[0]
    nvlim0 = 0.0
    nilim0 = 0.0
    nvs0 = 0.0
    for c in range(cycles):
        last = c == cycles - 1
        if last:
            for i in range(m):
                first[i] = y[i]
        for s in range(n):
            step = c * n + s
            tld = 0.0
            if stroke != 0 and p[LFF] != 0.0:
                tld = sample_load_ff(y, p, prm, reg, step == 0, lpos, lforce, stroke)
            q2c, w2c, iff = servo_command(y[0], y[2], p, breaks, cmd, cmd2, ffc, tld)
            if last and s == 0:
                nvlim0, nilim0, nvs0 = st[D.CS_NVLIM], st[D.CS_NILIM], st[D.CS_NVS]
            vq, vd = cascade_sample(p, st, step, ts, nv, npos, y[1], y[6], y[7], q2c, w2c, iff)
            if last and j < n_keep and keep[j] == s:
                for i in range(m):
                    out[j, i] = y[i]
                log[j, 0] = q2c
                log[j, 1] = w2c
                log[j, 2] = st[D.CS_IQC]
                log[j, 3] = vq
                log[j, 4] = vd
                j += 1
            if stroke != 0 and step == 0:
                start_region(y, p, prm, (vq, vd), lpos, lforce, stroke, reg)
            for r in range(sub):
                if stroke != 0:
                    step_located(y, (step * sub + r) * h, h, p, prm, (vq, vd), lpos, lforce,
                                 stroke, reg, events, count, wk)
                else:                     # the plain RK4 step in place (region None)
                    rk4_region(y, h, y, wk, p, prm, (vq, vd), lpos, lforce, stroke, None)
                ok = True
                for i in range(m):
                    if not math.isfinite(y[i]):
                        ok = False
                if not ok or abs(y[2]) > speed_limit or abs(y[3]) > speed_limit:
                    return step + 1
    for i in range(m):
        final[i] = y[i]
    limits[0] = (st[D.CS_NVLIM] - nvlim0) / n
    limits[1] = (st[D.CS_NILIM] - nilim0) / max(st[D.CS_NVS] - nvs0, 1.0)
    return 0
