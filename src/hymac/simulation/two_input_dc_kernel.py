"""The compiled closed loop of the dc-driven two-input machine: the RK4 integration of
:mod:`hymac.simulation.two_input_dc` (its module docstring derives the equations) in one
numba function.

The linkage terms are :func:`hymac.linkage.two_input.compiled.direct_terms`, the
servo command and feed-forward torque the periodic splines evaluated by
:func:`hymac.simulation.two_input_kernel.ppoly_periodic` -- the same as the torque-source
loop of :mod:`hymac.simulation.two_input_kernel`, called through their public functions.
A process load is the switched (Filippov) force of :mod:`hymac.simulation.two_input_load`:
the loop runs the load of the current region (:func:`dc_rhs_region`) and locates its
switches inside the fixed step
(:func:`hymac.simulation.two_input_switching.step_located`, through the overloads of
``model_rhs`` and ``model_load_state`` here); :func:`dc_rhs` keeps the plain switched
:func:`~hymac.simulation.two_input_kernel.process_force`.

State row (:data:`DC_STATE`, length 12)::

    0 q1  1 q2 [rad]   2 q1'  3 q2' [rad/s]   4 I1  5 I2 [A]
    6 E_el1  7 E_el2   electrical energy into each armature, integral of V I [J]
    8 E_cu             copper loss, integral of R1 I1^2 + R2 I2^2 [J]
    9 E_fr             friction loss on the motor shafts, integral of f(w) w [J]
    10 W_ld            work done on the process load, integral of -F u' [J]
    11 E_mis           integral of (Ke - Kt) w I over both motors [J] (0 when Ke = Kt)

Every argument is a float, an integer or a float64 array (one fixed signature, numba's disk
cache serves it to later processes).
"""

from __future__ import annotations

import math

import numpy as np
from numba.core import types
from numba.extending import overload

from hymac._jit import cached_njit
from hymac.linkage.two_input.compiled import direct_terms, direct_terms_acc
from hymac.simulation.two_input_kernel import ppoly_periodic, process_force
from hymac.simulation.two_input_load import STICK, fed_stick_force, stick_force
from hymac.simulation.two_input_load_feedforward import load_torque
from hymac.simulation.two_input_switching import (model_load_state, model_rhs, region_force,
                                                  rk4_region, start_region, step_located)

__all__ = ["FINE_SUBSTEPS", "FINE_TIME_CONSTANTS", "region_load", "stick_feed", "stick_load_ffs",
           "load_state_of",
           "run_dc_loop", "dc_rhs", "dc_rhs_region", "dc_outputs", "servo_voltage",
           "DC_FIELDS", "DC_STATE", "N_DC_STATE"]

#: Slots of the ``p`` row: crank starts [rad], reductions [-], inertias on the cranks
#: [kg m^2], armatures (R [ohm], L [H], Ke [V s/rad], Kt [N m/A]) of the constant-speed
#: motor (1) and the servo (2), supply voltage V1 [V], gains Kg2 [V/rad], Kv2 [V s/rad],
#: voltage limit [V], feed-forward flag (1/0), friction b [N m s/rad], c [N m] of both
#: shafts, the Coulomb smoothing speed [rad/s] and the load feed-forward flag (1: the
#: process load's torque at the state's load region, eq. (1) of
#: :mod:`hymac.simulation.two_input_load_feedforward`, added to the spline's torque, the
#: spline then the load-free one; 0: none, the spline the analysis' torque by phase).
DC_FIELDS = ("q10", "q20", "n1", "n2", "J1", "J2", "R1", "L1", "KE1", "KT1", "R2", "L2",
             "KE2", "KT2", "V1", "KG2", "KV2", "VMAX2", "FF", "B1", "C1", "B2", "C2", "WS",
             "LFF")
(Q10, Q20, N1, N2, J1, J2, R1, L1, KE1, KT1, R2, L2, KE2, KT2, V1, KG2, KV2, VMAX2, FF,
 B1, C1, B2, C2, WS, LFF) = range(len(DC_FIELDS))
#: Names of the state row.
DC_STATE = ("q1", "q2", "w1", "w2", "current1", "current2", "electrical_energy1",
            "electrical_energy2", "copper_loss", "friction_loss", "load_work",
            "constant_mismatch")
N_DC_STATE = len(DC_STATE)

_JIT = dict(error_model="numpy", nogil=True)

#: RK4 sub-steps a step, and the armature time constants ``max(L/R)`` over which the loop
#: takes them, from the step holding a located switch of the load feed-forward at the
#: state (``LFF`` 1; that step is taken again from its start, the rest after the switch
#: being where the transient is largest).
#: Why: there the amplifier's voltage steps by ``R2 dT_load / KT2`` (eq. (1) of
#: :mod:`hymac.simulation.two_input_load_feedforward` changes with the region) and the
#: step excites the armature's own mode ``exp(-t R/L)``, which the fixed step resolves at
#: only :data:`~hymac.simulation.two_input_dc.STEPS_PER_TIME_CONSTANT` steps a time
#: constant: RK4's amplification ``1 + z + z^2/2 + z^3/6 + z^4/24`` against ``e^z`` at
#: ``z = -h R/L = -1/2`` is off by 4.0e-4 of the mode a step (mpmath), and on the
#: ``drawing`` press motion those steps carried the energy closure's error (measured: the
#: cycle's step-halving difference -6.80e-3 J, of it -6.80e-3 J in the 20 steps after the
#: load's 60 mm edge and the 40 after its 100 mm edge; by phase, whose voltage is
#: continuous, -1.25e-4 J over the whole cycle).
#: At ``z = -1/16`` the error is 8.4e-9 of the mode a sub-step (x8 sub-steps: 6.7e-8, a
#: six-thousandth), and after 10 time constants the mode has decayed to ``e^-10`` = 4.5e-5
#: of its start.  Without a switch, and by phase, every step is the plain one.  On
#: ``drawing`` (5520 steps) the closure is then -1.43e-6 J, bound 4.6e-6 J, falling 16.3x
#: and 16.8x a halving (before: -7.2e-3 J, bound 2.3e-2 J; by phase -1.3e-4 J, 4.3e-4 J);
#: the sub-steps without the step's rest left -1.9e-4 J in that rest on ``dwell_press``.
FINE_SUBSTEPS = 8
FINE_TIME_CONSTANTS = 10.0


@cached_njit(**_JIT)
def servo_voltage(q1, q2, w1, w2, p, breaks, cmd, ffc, tld):
    """``(V2, q2*, w2*)``: the servo amplifier's voltage (module docstring of
    :mod:`hymac.simulation.two_input_dc`, clipped to +-VMAX2) [V] and the command [rad,
    rad/s] on the crank; ``tld`` the load feed-forward on the motor shaft [N m] (eq. (1) of
    :mod:`hymac.simulation.two_input_load_feedforward`, 0 without), added to the spline's
    torque ``ffc``."""
    ph = q1 - p[Q10]
    q2c = p[Q20] + ppoly_periodic(ph, breaks, cmd, 0)
    w2c = ppoly_periodic(ph, breaks, cmd, 1) * w1
    n2 = p[N2]
    v = p[KG2] * n2 * (q2c - q2) + p[KV2] * n2 * (w2c - w2)
    if p[FF] != 0.0:
        om = n2 * w2c
        tff = ppoly_periodic(ph, breaks, ffc, 0)
        if tld != 0.0:
            tff = tff + tld
        fr = p[B2] * om + p[C2] * math.tanh(om / p[WS])
        v = v + p[KE2] * om + p[R2] * (tff + fr) / p[KT2]
    vmax = p[VMAX2]
    if v > vmax:
        v = vmax
    elif v < -vmax:
        v = -vmax
    return v, q2c, w2c


@cached_njit(forceinline=True, **_JIT)
def _shafts(w1, w2, p):
    """``(w_m1, w_m2, f1(w_m1), f2(w_m2))``: the motor shafts' speeds [rad/s] and their
    friction torques [N m] (module docstring of :mod:`hymac.simulation.two_input_dc`)."""
    om1, om2 = p[N1] * w1, p[N2] * w2
    fr1 = p[B1] * om1 + p[C1] * math.tanh(om1 / p[WS])
    fr2 = p[B2] * om2 + p[C2] * math.tanh(om2 / p[WS])
    return om1, om2, fr1, fr2


@cached_njit(forceinline=True, **_JIT)
def _derivatives(y, dy, p, breaks, cmd, ffc, a11, a12, a22, f1, f2, F, du, om1, om2, fr1,
                 fr2, tld):
    """Write ``dy`` from the loop's mass matrix ``A`` [kg m^2], the generalised forces
    ``f`` with the load [N m], the load ``F`` [N], the output's speed ``du`` [m/s], the
    shafts' speeds and friction (:func:`_shafts`) and the load feed-forward ``tld`` [N m]
    (:func:`servo_voltage`)."""
    i1, i2 = y[4], y[5]
    det = a11 * a22 - a12 * a12
    v1 = p[V1]
    v2, _, _ = servo_voltage(y[0], y[1], y[2], y[3], p, breaks, cmd, ffc, tld)
    dy[0] = y[2]
    dy[1] = y[3]
    dy[2] = (a22 * f1 - a12 * f2) / det
    dy[3] = (a11 * f2 - a12 * f1) / det
    dy[4] = (v1 - p[R1] * i1 - p[KE1] * om1) / p[L1]
    dy[5] = (v2 - p[R2] * i2 - p[KE2] * om2) / p[L2]
    dy[6] = v1 * i1
    dy[7] = v2 * i2
    dy[8] = p[R1] * i1 * i1 + p[R2] * i2 * i2
    dy[9] = fr1 * om1 + fr2 * om2
    dy[10] = -F * du
    dy[11] = (p[KE1] - p[KT1]) * om1 * i1 + (p[KE2] - p[KT2]) * om2 * i2


@cached_njit(**_JIT)
def dc_rhs(y, dy, p, prm, breaks, cmd, ffc, lpos, lforce, stroke):
    """Write the time derivative of the state row ``y`` (module docstring) into ``dy``, the
    load the plain switched force of
    :func:`~hymac.simulation.two_input_kernel.process_force` (unlocated; the loop with a
    load runs :func:`dc_rhs_region`)."""
    q1, q2, w1, w2, i1, i2 = y[0], y[1], y[2], y[3], y[4], y[5]
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2 = direct_terms(q1, q2, w1, w2, prm)
    om1, om2, fr1, fr2 = _shafts(w1, w2, p)
    f1 = p[N1] * (p[KT1] * i1 - fr1) - c1 - g1
    f2 = p[N2] * (p[KT2] * i2 - fr2) - c2 - g2
    du = u1 * w1 + u2 * w2
    F = 0.0
    tld = 0.0
    if stroke != 0:
        F = process_force(u, du, lpos, lforce, stroke)
        f1 = f1 + F * u1
        f2 = f2 + F * u2
        if p[LFF] != 0.0:
            tld = -F * u2 / p[N2]
    _derivatives(y, dy, p, breaks, cmd, ffc, m11 + p[J1], m12, m22 + p[J2], f1, f2, F, du,
                 om1, om2, fr1, fr2, tld)


@cached_njit(forceinline=True, **_JIT)
def _forces(y, p, prm):
    """``(a11, a12, a22, f1, f2, u, u1, u2, u_vv, om1, om2, fr1, fr2)`` at the state row
    ``y``: the loop's mass matrix [kg m^2], the generalised forces without the load [N m],
    the output [m], its Jacobian [m/rad] and velocity-product acceleration [m/s^2]
    (:func:`hymac.linkage.two_input.compiled.direct_terms_acc`), the shafts
    (:func:`_shafts`)."""
    w1, w2 = y[2], y[3]
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = direct_terms_acc(y[0], y[1], w1, w2, prm)
    om1, om2, fr1, fr2 = _shafts(w1, w2, p)
    f1 = p[N1] * (p[KT1] * y[4] - fr1) - c1 - g1
    f2 = p[N2] * (p[KT2] * y[5] - fr2) - c2 - g2
    return m11 + p[J1], m12, m22 + p[J2], f1, f2, u, u1, u2, uvv, om1, om2, fr1, fr2


@cached_njit(**_JIT)
def dc_rhs_region(y, dy, p, prm, breaks, cmd, ffc, lpos, lforce, stroke, reg):
    """:func:`dc_rhs` with the load of the region ``reg = (side, seg)``
    (:mod:`hymac.simulation.two_input_switching`: the piece's line on a side, the stick
    force of :func:`~hymac.simulation.two_input_load.stick_force` at rest), smooth inside
    the region."""
    a11, a12, a22, f1, f2, u, u1, u2, uvv, om1, om2, fr1, fr2 = _forces(y, p, prm)
    F = region_load(u, a11, a12, a22, f1, f2, u1, u2, uvv, reg, lpos, lforce, stroke)
    tld = 0.0
    if p[LFF] != 0.0:
        if reg[0] == STICK:                 # the holding force's, fed (stick_feed)
            tld, _ = stick_feed(a11, a12, a22, f1, f2, u1, u2, uvv, F, p[N2])
        else:
            tld = load_torque(u, u2, reg[0], int(reg[1]), p[N2], lpos, lforce, stroke)
    _derivatives(y, dy, p, breaks, cmd, ffc, a11, a12, a22, f1 + F * u1, f2 + F * u2, F,
                 u1 * y[2] + u2 * y[3], om1, om2, fr1, fr2, tld)


@cached_njit(forceinline=True, **_JIT)
def _load_state(y, p, prm):
    """``(u, v, F_eq, m, u1, u2, a11, a12, a22)`` at the state row ``y``
    (:mod:`hymac.simulation.two_input_switching`'s load state)."""
    a11, a12, a22, f1, f2, u, u1, u2, uvv, _, _, _, _ = _forces(y, p, prm)
    return load_state_of(y[2], y[3], a11, a12, a22, f1, f2, u, u1, u2, uvv)


@cached_njit(forceinline=True, **_JIT)
def region_load(u, a11, a12, a22, f1, f2, u1, u2, uvv, reg, lpos, lforce, stroke):
    """The process load [N] of the region ``reg`` at the output ``u`` [m]
    (:func:`~hymac.simulation.two_input_switching.region_force`), in a stick the force that
    holds the ram (:func:`~hymac.simulation.two_input_load.stick_force` of the loop's mass
    matrix ``A`` [kg m^2], the generalised forces without the load ``f`` [N m], the
    Jacobian [m/rad] and ``u_vv`` [m/s^2]); the dc and ac models' region right-hand
    sides."""
    feq = 0.0
    if reg[0] == STICK:
        feq, m = stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)
        if not m < np.inf:                  # a dead centre: F J = 0 (two_input_load)
            feq = 0.0
    return region_force(u, feq, reg, lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def stick_feed(a11, a12, a22, f1, f2, u1, u2, uvv, feq, n2):
    """``(T_load, fed)``: the load feed-forward [N m] on the servo motor's shaft in a stick,
    ``-F_eq u_2 / n2`` of the holding force ``feq`` [N] (:func:`region_load`, from the
    terms of :func:`~hymac.simulation.two_input_load.stick_force`), and whether it is fed
    (``fed`` False, ``T_load`` 0: no leverage, ``1 / m_s <= 0`` of
    :func:`~hymac.simulation.two_input_load.fed_stick_force`).

    Why the holding force of eq. (2) of :mod:`hymac.simulation.two_input_load`, not the
    ideal loop's eq. (4): the dc and ac drives' torques are their currents', states, so the
    feed-forward acts on the currents' rates, not on ``q''``.  Each side's field carries
    its force in the mechanics and its feed-forward in the amplifier (cascade), both linear
    in ``F``; Filippov's combination that holds ``u'' = 0`` has ``F = F_eq`` in the
    mechanics, so ``-F_eq u_2 / n2`` in the feed-forward (exact while the voltage is not
    clipped).  ``F_eq`` moves with the servo's torque ``T2`` by ``dF_eq/dT2 = -m n2
    (A^-1 J^T)_2``, so the term feeds ``T2`` back with the gain ``g = 1 - m / m_s``: the
    currents settle on ``T2 = T_law / (1 - g)``, the ideal loop's fed stick (eq. (4)), for
    ``1 / m_s > 0`` (``g < 1``); for ``1 / m_s <= 0`` the loop would run away, and the
    stick keeps the zero term (as the ideal loop keeps eq. (2) there)."""
    _, ims = fed_stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)
    if ims > 0.0:
        return -feq * u2 / n2, True
    return 0.0, False


@cached_njit(forceinline=True, **_JIT)
def load_state_of(w1, w2, a11, a12, a22, f1, f2, u, u1, u2, uvv):
    """The switching's load state ``(u, v, F_eq, m, u1, u2, a11, a12, a22)`` from the
    crank speeds [rad/s] and the terms of :func:`region_load` (the dc and ac models'
    ``model_load_state``)."""
    feq, m = stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)
    return u, u1 * w1 + u2 * w2, feq, m, u1, u2, a11, a12, a22


@overload(model_rhs, jit_options=_JIT, inline="always")
def _model_rhs(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
    """:func:`~.two_input_switching.model_rhs` of the dc model: ``drive = (breaks, cmd,
    ffc)``, the amplifier's splines (:func:`dc_rhs_region`; ``reg`` None: no region, the
    plain :func:`dc_rhs`, the loop's step without a load)."""
    if isinstance(drive, types.BaseTuple) and len(drive) == 3 and isinstance(reg,
                                                                             types.NoneType):
        def plain(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
            dc_rhs(y, dy, p, prm, drive[0], drive[1], drive[2], lpos, lforce, stroke)
        return plain
    if isinstance(drive, types.BaseTuple) and len(drive) == 3:
        def impl(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
            dc_rhs_region(y, dy, p, prm, drive[0], drive[1], drive[2], lpos, lforce, stroke,
                          reg)
        return impl
    return None


@overload(model_load_state, jit_options=_JIT, inline="always")
def _model_load_state(y, p, prm, drive):
    """:func:`~.two_input_switching.model_load_state` of the dc model (:func:`_load_state`:
    the generalised forces hold no voltage)."""
    if isinstance(drive, types.BaseTuple) and len(drive) == 3:
        def impl(y, p, prm, drive):
            return _load_state(y, p, prm)
        return impl
    return None


@cached_njit(**_JIT)
def run_dc_loop(y0, h, steps, cycles, keep, p, prm, breaks, cmd, ffc, lpos, lforce, stroke,
                out, final, events, count):
    """Integrate ``cycles`` cycles of ``steps`` classical RK4 steps of ``h`` [s] from the
    state row ``y0``; write the state before step ``keep[j]`` of the last cycle into
    ``out[j]`` and the state at the end into ``final``.

    With a process load (``stroke`` > 0) each step locates the load's switches
    (:func:`~hymac.simulation.two_input_switching.step_located`, the whole state row
    integrated to each) and records them in
    ``events`` and ``count`` as :func:`hymac.simulation.two_input_kernel.run_loop` does;
    with the load fed forward at the state, a step in which a switch was located is taken
    again from its start, and it and the steps over :data:`FINE_TIME_CONSTANTS` armature
    time constants after it as :data:`FINE_SUBSTEPS` located sub-steps each (the voltage
    steps at the switch; the event is recorded once); without a load each step is the
    plain RK4 step (unchanged).

    Returns
    -------
    int
        0, or ``k + 1`` when the state became non-finite after the ``k``-th step overall.
    """
    n = y0.shape[0]
    y = y0.copy()
    wk = np.empty((8, n))
    ys = np.empty(n)
    reg = np.zeros(2)
    count[0] = 0
    count[1] = 0
    count[2] = 0
    drive = (breaks, cmd, ffc)
    if stroke != 0:
        start_region(y, p, prm, drive, lpos, lforce, stroke, reg)
    hf = h / FINE_SUBSTEPS
    n_fine = int(math.ceil(FINE_TIME_CONSTANTS * max(p[L1] / p[R1], p[L2] / p[R2]) / h))
    fine = 0
    j = 0
    n_keep = keep.shape[0]
    for c in range(cycles):
        last = c == cycles - 1
        for i in range(steps):
            if last and j < n_keep and keep[j] == i:
                for m in range(n):
                    out[j, m] = y[m]
                j += 1
            if stroke != 0:
                t0 = (c * steps + i) * h
                before = count[0]
                redo = fine > 0             # the armatures' transient after a voltage step
                if not redo:
                    for m in range(n):
                        ys[m] = y[m]
                    r0, r1, u0 = reg[0], reg[1], count[1]
                    step_located(y, t0, h, p, prm, drive, lpos, lforce, stroke, reg, events,
                                 count, wk)
                    if p[LFF] != 0.0 and count[0] != before:
                        redo = True         # the step again, its switch's rest in sub-steps
                        for m in range(n):
                            y[m] = ys[m]
                        reg[0], reg[1], count[0], count[1] = r0, r1, before, u0
                if redo:
                    for r in range(FINE_SUBSTEPS):
                        step_located(y, t0 + r * hf, hf, p, prm, drive, lpos, lforce,
                                     stroke, reg, events, count, wk)
                    fine = max(fine - 1, 0)
                if p[LFF] != 0.0 and count[0] != before:
                    fine = n_fine
                for m in range(n):
                    if not math.isfinite(y[m]):
                        return c * steps + i + 1
                continue
            rk4_region(y, h, y, wk, p, prm, drive, lpos, lforce, stroke, None)   # plain, in place
            for m in range(n):
                if not math.isfinite(y[m]):
                    return c * steps + i + 1
    for m in range(n):
        final[m] = y[m]
    return 0


@cached_njit(**_JIT)
def stick_load_ffs(states, held, p, prm):
    """``(T_load, fed)`` at the state rows of ``states`` where ``held`` is not 0 (the
    sticks; 0 elsewhere): the amplifier's load feed-forward [N m] of the stick,
    ``-F_eq u_2 / n2`` (:func:`stick_feed`), and 1.0 where it was fed (0.0 where the stick
    had no leverage, ``1 / m_s <= 0``)."""
    n = states.shape[0]
    out = np.zeros(n)
    fed = np.zeros(n)
    for i in range(n):
        if held[i] != 0.0:
            a11, a12, a22, f1, f2, _, u1, u2, uvv, _, _, _, _ = _forces(states[i], p, prm)
            feq, m = stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)
            if not m < np.inf:              # a dead centre: F J = 0 (two_input_load)
                feq = 0.0
            out[i], ok = stick_feed(a11, a12, a22, f1, f2, u1, u2, uvv, feq, p[N2])
            fed[i] = 1.0 if ok else 0.0
    return out, fed


@cached_njit(**_JIT)
def dc_outputs(states, p, breaks, cmd, ffc, tld):
    """``(V2, q2*, w2*)`` at the state rows of ``states`` [V, rad, rad/s], ``tld[i]`` the
    load feed-forward [N m] at row ``i`` (:func:`servo_voltage`)."""
    n = states.shape[0]
    v2 = np.empty(n)
    q2c = np.empty(n)
    w2c = np.empty(n)
    for i in range(n):
        v2[i], q2c[i], w2c[i] = servo_voltage(states[i, 0], states[i, 1], states[i, 2],
                                               states[i, 3], p, breaks, cmd, ffc, tld[i])
    return v2, q2c, w2c
