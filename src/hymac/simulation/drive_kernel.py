"""Compiled time-stepping of the two-input machine with today's drives
(:mod:`hymac.simulation.drive_machine` states the model; this module is its arithmetic).

The parameters reach the compiled loop as one float vector with the named indices below
(packed only here, inside the compiled kernel).  State vector (length :data:`N_Y`)::

    0 theta_1 [rad]  1 w_1 [rad/s]  2 x_1 (dc: I_1 [A]; induction: T_e [N m])
    3 z_1 (inverter speed-loop integral [rad])  4 theta_2 [rad]  5 w_2 [rad/s]
    6 i_a (dc: I_2 [A]; PMSM: i_q [A peak])  7 i_d [A peak] (PMSM; 0 for dc)
    8 E_el1  9 E_loss1  10 E_el2  11 E_cu2  12 E_fr  13 W_load  14 E_fe2
    15 E_mm2 (PMSM: back-EMF energy less shaft energy, 3/2 w_e (psi - psi_T) i_q)   [J]

The PMSM's torque is ``3/2 p psi_T i_q`` with the torque flux ``psi_T`` from the datasheet
Kt (``PSIT``) and its back-EMF ``w_e psi`` with ``psi`` from Ke (``PSI``); the difference of
the two powers is integrated as ``E_mm2`` (:mod:`hymac.drives.pmsm` explains it).

The PMSM's iron loss (``E_fe2``) is a drag torque on its rotor whose power is the speed loss
of the datasheet's derating (:meth:`hymac.drives.pmsm.PMSM.speed_loss`, winding hot)::

    T_fe = P_fe,N (|w_m| / w_N)^beta / |w_m| tanh(w_m / w_s),   P_fe = T_fe w_m >= 0

(``w_s`` the plant's Coulomb smoothing speed referred to the motor; ``P_fe,N = 0``: none).

The drives' step code is written once, as functions of the parameter vector that any
machine's compiled loop calls (numba inlines them): :func:`constant_side` (dc shunt, induction
on the mains or on an inverter), :func:`pmsm_side` (the PMSM's dq equations, torque and
losses) and :func:`cascade_sample` (one current-loop sample of the cascade, its state row
from :func:`cascade_start`).  :func:`deriv` and :func:`run` here use them for the
slider-crank (differential) machine, :mod:`hymac.simulation.two_input_ac_kernel` for the
two-input linkages.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from hymac.simulation.kernels import tabulated_kernel

N_Y = 16
# mechanical
K1, K2, J1, J2, B1, C1, B2, C2, B3, C3, WS, TH30 = range(12)
# constant side: kind 0 dc, 1 induction mains, 2 induction inverter
CKIND, V1, R1, L1, KE1, KT1, N1, TK, SK, WSYN, TAU1, WREF1, KP1, KI1, TMAX1 = range(12, 27)
# servo: kind 0 dc PD, 1 PMSM cascade
SKIND, R2, L2, KE2, KT2, KG2, KV2, VLIM2 = range(27, 35)
N2, RS, LS, PP, PSI, VMAX, IMAX, KPI, TII, KPV, TIV, KV, COUNTS, FF, JFF = range(35, 50)
# command: kind 1 time, 2 master; origin, spacing, n, increment; load present, spacing
CMK, CMO, CMS, CMN, CMI, LDP, LDS = range(50, 57)
# PMSM iron loss: power at the rated speed [W], rated speed [rad/s], exponent beta [-]
FE2, WN2, BFE = range(57, 60)
# PMSM torque flux psi_T from Kt [V s] (PSI: the back-EMF flux from Ke)
PSIT = 60
N_P = 61


@numba.njit(cache=True)
def _lookup(x, origin, spacing, n, values, increment):
    """Periodic linear look-up: value(x + P) = value(x) + increment, P = spacing (n - 1)."""
    period = spacing * (n - 1)
    u = x - origin
    c = math.floor(u / period)
    s = u - c * period
    pos = s / spacing
    i = int(math.floor(pos))
    if i > n - 2:
        i = n - 2
    if i < 0:
        i = 0
    f = pos - i
    return values[i] + f * (values[i + 1] - values[i]) + c * increment, i


@numba.njit(cache=True)
def command(p, ca, cr, t, th1, w1):
    """Servo command (theta_2c [rad], w_2c [rad/s], alpha_2c [rad/s^2]) at time ``t``
    with the master at ``th1``, ``w1``; alpha from the rate table's slope (for a cam,
    f'' w_1^2: the master's own acceleration neglected)."""
    x = t if p[CMK] == 1.0 else th1
    n = int(p[CMN])
    a, i = _lookup(x, p[CMO], p[CMS], n, ca, p[CMI])
    r, i = _lookup(x, p[CMO], p[CMS], n, cr, 0.0)
    slope = (cr[i + 1] - cr[i]) / p[CMS]
    if p[CMK] == 1.0:
        return a, r, slope
    return a, r * w1, slope * w1 * w1


@numba.njit(cache=True)
def _kloss(s, tk, sk):
    if s == 0.0:
        return 0.0
    return 2.0 * tk / (s / sk + sk / s)


@numba.njit(cache=True)
def _slip_speed(te, tk, sk, wsyn):
    """Slip speed s w_s at which the Kloss curve gives |te| (stable branch; te < T_k)."""
    a = abs(te)
    if a == 0.0:
        return 0.0
    lam = tk / a
    if lam < 1.0:
        lam = 1.0
    s = sk * (lam - math.sqrt(lam * lam - 1.0))
    return s * wsyn if te > 0 else -s * wsyn


@numba.njit(cache=True)
def constant_side(p, x1, z1, w1):
    """The constant-speed motor at its shaft speed ``w1`` [rad/s] (the driven member's, the
    motor turning at ``N1 w1``): ``(x1', z1', torque on the member [N m], electrical power
    [W], loss [W])``.  ``x1`` is the dc armature current [A] (``CKIND`` 0: the shunt motor
    at ``V1``) or the induction motor's torque [N m] (1: the Kloss torque of the slip on the
    mains with the rotor lag ``TAU1``; 2: an inverter's PI speed loop on ``WREF1`` with the
    torque lag ``TAU1``, ``z1`` its integral [rad]); the induction's electrical power is the
    air-gap power ``T_e w_field`` and its loss the slip power ``T_e (w_field - w_m)``
    (:mod:`hymac.simulation.drive_machine`).  Shared by the slider-crank's :func:`deriv` and
    the two-input machine's :mod:`hymac.simulation.two_input_ac_kernel`."""
    ck = p[CKIND]
    if ck == 0.0:
        v1 = p[V1]
        return (v1 - p[R1] * x1 - p[KE1] * w1) / p[L1], 0.0, p[KT1] * x1, v1 * x1, \
            p[R1] * x1 * x1
    dz = 0.0
    wm = p[N1] * w1
    if ck == 1.0:
        target = _kloss((p[WSYN] - wm) / p[WSYN], p[TK], p[SK])
        wfield = p[WSYN]
    else:
        e = p[WREF1] - wm
        target = p[KP1] * e + p[KI1] * z1
        if target > p[TMAX1]:
            target = p[TMAX1]
        elif target < -p[TMAX1]:
            target = -p[TMAX1]
        dz = e
        wfield = wm + _slip_speed(x1, p[TK], p[SK], p[WSYN])
    return (target - x1) / p[TAU1], dz, p[N1] * x1, x1 * wfield, x1 * (wfield - wm)


@numba.njit(cache=True)
def pmsm_side(p, w2, ia, idd, vq, vd):
    """The PMSM servo (``SKIND`` 1) at its member's speed ``w2`` [rad/s] (the rotor at
    ``N2 w2``) with the held voltages ``vq``, ``vd`` [V peak]: ``(i_q', i_d', torque on the
    member [N m], electrical power 3/2 (v_q i_q + v_d i_d) [W], copper loss [W], iron loss
    [W], back-EMF less shaft power 3/2 w_e (psi - psi_T) i_q [W])`` -- the dq equations
    ``L i_q' = v_q - R i_q - w_e (L i_d + psi)``, ``L i_d' = v_d - R i_d + w_e L i_q``,
    torque ``3/2 p psi_T i_q`` less the iron-loss drag (module docstring).  Shared as
    :func:`constant_side`."""
    ws = p[WS]
    we = p[PP] * p[N2] * w2
    ls = p[LS]
    dia = (vq - p[RS] * ia - we * (ls * idd + p[PSI])) / ls
    did = (vd - p[RS] * idd + we * ls * ia) / ls
    q2 = p[N2] * 1.5 * p[PP] * p[PSIT] * ia
    pmm = 1.5 * we * (p[PSI] - p[PSIT]) * ia
    pfe = 0.0
    wm2 = p[N2] * w2
    if p[FE2] > 0.0 and wm2 != 0.0:
        awm = abs(wm2)
        tfe = p[FE2] * (awm / p[WN2]) ** p[BFE] / awm * math.tanh(wm2 / (p[N2] * ws))
        q2 -= p[N2] * tfe
        pfe = tfe * wm2
    return dia, did, q2, 1.5 * (vq * ia + vd * idd), 1.5 * p[RS] * (ia * ia + idd * idd), \
        pfe, pmm


#: Slots of the cascade's state row (:func:`cascade_start`, :func:`cascade_sample`): the
#: last position sample [rad], the speed estimate [rad/s], the velocity PI's integral
#: [rad], the current PIs' integrals [A s], the current and velocity commands [A peak,
#: rad/s], the held voltages [V peak], the counts of voltage- and current-limited samples
#: and of velocity samples.
(CS_PREV, CS_WMEAS, CS_INTV, CS_INTQ, CS_INTD, CS_IQC, CS_WC, CS_VQ, CS_VD, CS_NVLIM,
 CS_NILIM, CS_NVS) = range(12)
N_CS = 12


@numba.njit(cache=True)
def cascade_start(p, th2, w2):
    """The cascade's state row at rest on the member's angle ``th2`` [rad] and speed ``w2``
    [rad/s] (the encoder's sample of the motor angle ``N2 th2``, the speed estimate
    ``N2 w2``, integrals and commands zero; all zero without a PMSM, ``SKIND`` != 1)."""
    st = np.zeros(N_CS)
    if p[SKIND] != 1.0:
        return st
    counts = p[COUNTS]
    two_pi = 2.0 * math.pi
    st[CS_PREV] = math.floor(p[N2] * th2 / two_pi * counts) * two_pi / counts
    st[CS_WMEAS] = p[N2] * w2
    return st


@numba.njit(cache=True)
def cascade_sample(p, st, step, ts, nv, npos, th2, iq, idd, thc, wc, iff):
    """One current-loop sample ``step`` (of ``ts`` [s]) of the PMSM drive's cascade
    (:mod:`hymac.drives.cascade`): the encoder's sample of the motor angle ``N2 th2``; every
    ``npos`` samples the position P with the velocity feed-forward ``N2 wc``; every ``nv``
    the speed estimate and the velocity PI (anti-windup at the peak current ``IMAX``) plus
    the current feed-forward ``iff`` [A peak]; then the current PIs with decoupling and the
    voltage limit ``VMAX``, d-axis first.  ``thc``, ``wc`` are the member's command [rad,
    rad/s]; the feed-forwards act with ``FF`` != 0.  Updates ``st`` and returns the
    voltages ``(v_q, v_d)`` [V peak] held until the next sample."""
    n2, pp, ls = p[N2], p[PP], p[LS]
    counts = p[COUNTS]
    two_pi = 2.0 * math.pi
    th_m = n2 * th2
    meas = math.floor(th_m / two_pi * counts) * two_pi / counts
    if step % npos == 0:
        w_cmd = p[KV] * (n2 * thc - meas)
        if p[FF] != 0.0:
            w_cmd += n2 * wc
        st[CS_WC] = w_cmd
    if step % nv == 0:
        w_meas = (meas - st[CS_PREV]) / (nv * ts)
        st[CS_WMEAS] = w_meas
        st[CS_PREV] = meas
        e = st[CS_WC] - w_meas
        cmd = p[KPV] * (e + st[CS_INTV] / p[TIV])
        if p[FF] != 0.0:
            cmd += iff
        st[CS_NVS] += 1.0
        if cmd > p[IMAX] or cmd < -p[IMAX]:
            st[CS_NILIM] += 1.0
            cmd = p[IMAX] if cmd > p[IMAX] else -p[IMAX]
        else:
            st[CS_INTV] += e * nv * ts
        st[CS_IQC] = cmd
    we = pp * st[CS_WMEAS]
    eq = st[CS_IQC] - iq
    ed = -idd
    vd_c = p[KPI] * (ed + st[CS_INTD] / p[TII]) - we * ls * iq
    vq_c = p[KPI] * (eq + st[CS_INTQ] / p[TII]) + we * (ls * idd + p[PSI])
    limited = False
    vmax = p[VMAX]
    if abs(vd_c) > vmax:
        vd_c = vmax if vd_c > 0 else -vmax
        limited = True
    room = math.sqrt(max(vmax * vmax - vd_c * vd_c, 0.0))
    if abs(vq_c) > room:
        vq_c = room if vq_c > 0 else -room
        limited = True
    if limited:
        st[CS_NVLIM] += 1.0
    else:
        st[CS_INTQ] += eq * ts
        st[CS_INTD] += ed * ts
    st[CS_VQ] = vq_c
    st[CS_VD] = vd_c
    return vq_c, vd_c


@numba.njit(cache=True)
def deriv(y, t, p, ca, cr, table, load, vq, vd):
    """dy/dt of the state (module docstring) with the PMSM voltages ``vq``, ``vd`` held."""
    th1, w1, x1, th2, w2, ia, idd = y[0], y[1], y[2], y[4], y[5], y[6], y[7]
    k1, k2 = p[K1], p[K2]
    w3 = k1 * w1 + k2 * w2
    th3 = k1 * th1 + k2 * th2 + p[TH30]
    J, dJ = tabulated_kernel(th3, table)
    tl = 0.0
    if p[LDP] != 0.0:
        tl, _ = _lookup(th3, 0.0, p[LDS], load.size, load, 0.0)
    ws = p[WS]
    f1 = p[B1] * w1 + p[C1] * math.tanh(w1 / ws)
    f2 = p[B2] * w2 + p[C2] * math.tanh(w2 / ws)
    f3 = p[B3] * w3 + p[C3] * math.tanh(w3 / ws)
    dy = np.zeros(N_Y)
    # constant-speed side
    dy[2], dy[3], q1, dy[8], dy[9] = constant_side(p, x1, y[3], w1)
    # servo side
    if p[SKIND] == 0.0:
        thc, wc, _ = command(p, ca, cr, t, th1, w1)
        v2 = p[KG2] * (thc - th2) + p[KV2] * (wc - w2)
        if v2 > p[VLIM2]:
            v2 = p[VLIM2]
        elif v2 < -p[VLIM2]:
            v2 = -p[VLIM2]
        dy[6] = (v2 - p[R2] * ia - p[KE2] * w2) / p[L2]
        q2 = p[KT2] * ia
        dy[10] = v2 * ia
        dy[11] = p[R2] * ia * ia
    else:
        dy[6], dy[7], q2, dy[10], dy[11], dy[14], dy[15] = pmsm_side(p, w2, ia, idd, vq, vd)
    # mechanics: M q'' = Q - k 1/2 J' w3^2 (hymac.simulation.model.accelerations)
    c = tl - f3 - 0.5 * dJ * w3 * w3
    r1 = q1 - f1 + k1 * c
    r2 = q2 - f2 + k2 * c
    m11 = p[J1] + J * k1 * k1
    m22 = p[J2] + J * k2 * k2
    m12 = J * k1 * k2
    det = m11 * m22 - m12 * m12
    dy[0] = w1
    dy[1] = (m22 * r1 - m12 * r2) / det
    dy[4] = w2
    dy[5] = (m11 * r2 - m12 * r1) / det
    dy[12] = f1 * w1 + f2 * w2 + f3 * w3
    dy[13] = -tl * w3
    return dy


@numba.njit(cache=True)
def _rk4(y, t, h, p, ca, cr, table, load, vq, vd):
    a = deriv(y, t, p, ca, cr, table, load, vq, vd)
    b = deriv(y + 0.5 * h * a, t + 0.5 * h, p, ca, cr, table, load, vq, vd)
    c = deriv(y + 0.5 * h * b, t + 0.5 * h, p, ca, cr, table, load, vq, vd)
    d = deriv(y + h * c, t + h, p, ca, cr, table, load, vq, vd)
    return y + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)


N_LOG = 6   # logged besides the state: t, theta_2c, w_2c, iq_cmd, vq, vd


@numba.njit(cache=True)
def run(y0, p, ca, cr, table, load, ts, steps, sub, nv, npos, speed_limit):
    """Integrate ``steps`` control samples of ``ts`` [s] with ``sub`` RK4 steps each; the
    PMSM cascade (if any) runs its current loop every sample, its velocity loop every
    ``nv`` and position loop every ``npos`` samples; the state is logged every ``npos``.

    Returns (log of shape (steps // npos + 1, N_LOG + N_Y), share of samples at the voltage
    limit, share of velocity samples at the current limit, status: 0 or the sample at which
    the state became non-finite or exceeded ``speed_limit``)."""
    nout = steps // npos + 1
    log = np.full((nout, N_LOG + N_Y), np.nan)
    y = y0.copy()
    cascade = p[SKIND] == 1.0
    n2 = p[N2]
    kt = 1.5 * p[PP] * p[PSIT]
    st = cascade_start(p, y[4], y[5])
    iq_cmd = 0.0
    vq = 0.0
    vd = 0.0
    k = 0
    status = 0
    for step in range(steps + 1):
        t = step * ts
        thc, wc, ac = command(p, ca, cr, t, y[0], y[1])
        if cascade:
            vq, vd = cascade_sample(p, st, step, ts, nv, npos, y[4], y[6], y[7], thc, wc,
                                    p[JFF] * n2 * ac / kt)
            iq_cmd = st[CS_IQC]
        if step % npos == 0 and k < nout:
            log[k, 0] = t
            log[k, 1] = thc
            log[k, 2] = wc
            log[k, 3] = iq_cmd
            log[k, 4] = vq
            log[k, 5] = vd
            for j in range(N_Y):
                log[k, N_LOG + j] = y[j]
            k += 1
        if step == steps:
            break
        h = ts / sub
        ok = True
        for s in range(sub):
            y = _rk4(y, t + s * h, h, p, ca, cr, table, load, vq, vd)
            # checked after every RK4 step: a state that blows up within one sample would
            # otherwise reach the table look-ups with angles beyond any float's resolution
            for j in range(N_Y):
                if not math.isfinite(y[j]):
                    ok = False
            if not ok or abs(y[1]) > speed_limit or abs(y[5]) > speed_limit:
                ok = False
                break
        if not ok:
            status = step + 1
            break
    return log, st[CS_NVLIM] / (steps + 1), st[CS_NILIM] / max(st[CS_NVS], 1.0), status
