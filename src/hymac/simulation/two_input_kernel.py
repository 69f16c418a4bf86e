"""The compiled closed loop of a hybrid two-input machine: the whole RK4 integration of
:mod:`hymac.simulation.two_input` in one numba function.

The same equations as the Python loop there (its module docstring), on the compiled
linkage terms (:func:`hymac.linkage.two_input.compiled.loop_terms_acc`: a five-bar's or a
press' ``prm`` row, the planar terms; the differential's as a ``(1, n)`` array,
:func:`~hymac.linkage.two_input.compiled.loop_prm`, its own -- numba compiles each kernel
once per rank, so the planar right-hand side carries no test of the differential's flag)::

    (M(q) + diag(J1, J2)) q'' = (n1 T1, n2 T2) - c(q, q') - dV/dq + F (u_1, u_2)
    T1 = T1_mean + k (w_nom - q1') n1
    T2 = T_ff(phi) + T_load(q, q') + (Kp (q2*(phi) - q2) + Kd (q2*'(phi) q1' - q2')) / n2,
    phi = q1 - q1(0)

(``T_ff`` the load-free inverse dynamics, ``T_load`` the process load's torque at the state
in the load's region, :mod:`hymac.simulation.two_input_load_feedforward`.)
``q2*`` and ``T_ff`` are periodic cubic splines in ``phi`` (scipy's ``CubicSpline`` with
``bc_type="periodic"``), passed as their breakpoints and the coefficient rows of the
piecewise polynomial and evaluated here the way scipy's ``PPoly`` evaluates them (interval
``x_i <= phi < x_i+1`` after reduction to one period, the powers of ``phi - x_i`` built up
by repeated multiplication).  The process force ``F(u, u')`` is a
:class:`~hymac.motion.spec.ProcessLoad`: a table interpolated linearly in ``u`` (zero
outside it), against the output speed on the strokes named (``stroke`` code 1 rise,
2 return, 3 both; 0 no load).

Every argument is a float, an integer or a float64 array, so the kernel has one fixed
signature and numba's disk cache (:func:`hymac._jit.cached_njit`) serves it to every later
process; no compiled function is passed as an argument, so nothing needs a kernel code of
:mod:`hymac.simulation.kernels`.

Speed: a right-hand side is one dependent chain (the linkage's positions, the loop's
inverse, the accelerations, the 2x2 solve), so the loop is written to keep it free of
anything else: every function it calls is inlined (``forceinline``: LLVM keeps each
callee's own fast-math flags; ``inline="always"`` for the right-hand sides), the two RK4
loops (exact, tabulated) are separate functions compiled without numba's reference counting
(``_nrt=False``: they allocate nothing; with it, every inlined stage incremented and
decremented its arrays' counts, atomic calls that cost more than the terms), and there is
no library call (the spline's period reduction without ``fmod``, its interval without
``searchsorted``; the cranks' sine and cosine by :func:`hymac.linkage._sincos.sincos`).

With a process load the guard of the load's region is needed at every step's end, where
the next step's first stage is also evaluated: :func:`_rhs_guard` gives both from one
command and one set of exact linkage terms, carried into the next step
(:func:`_step_carried`), and a switch's regula falsi sub-steps share their start's first
stage (the press, 1,800 steps a cycle: the loaded kernel ~1.42 ms against ~1.85 ms when
the guard was evaluated on its own, the unloaded ~1.33 ms).  The values are the same
operations on the same operands; the terms' fast-math code, compiled once for both uses,
can round a right-hand side differently in the last place (tests: within 2e-12 of the
former kernel's runs, measured 1.5e-13).

The Python loop stays the reference (``engine="python"``: the same RK4 steps with the
compiled terms called from Python; ``engine="numpy"``: with the linkage's numpy methods);
the tests hold this kernel to both and to ``solve_ivp`` at tight tolerance.
"""

from __future__ import annotations

import math

import numpy as np

from hymac._jit import cached_njit
from hymac.linkage.two_input.compiled import direct_terms, loop_terms_acc
from hymac.simulation.two_input_load_feedforward import load_torque
from hymac.simulation.two_input_load import (STICK, after_speed_zero, fed_stick_force,
                                             piece_force, segment_of, side_force, side_forces,
                                             stick_force)
from hymac.simulation.two_input_switching import (LOCATE_WIDTH, MAX_EVENTS_PER_STEP,
                                                  record_switch, switch_rule)
from hymac.simulation.two_input_table import reduce_period, table_terms

__all__ = ["run_loop", "loop_torques", "stick_load_torques", "sample_figures", "ppoly_periodic", "process_force",
           "rhs_exact", "rhs_table", "CONTROL_FIELDS", "STROKE_CODES", "switch_control", "guard",
           "guards", "apply_switch", "N_EVENT_FIELDS", "EVENT_KINDS", "MAX_EVENTS_PER_STEP"]

#: Slots of the ``control`` row of :func:`run_loop`.
CONTROL_FIELDS = ("q10", "q20", "w_nom", "n1", "n2", "J1", "J2", "t1_mean", "droop_slope",
                  "kp", "kd", "load_ff")
Q10, Q20, WNOM, N1, N2, J1, J2, T1MEAN, KDROOP, KP, KD, LOADFF = range(len(CONTROL_FIELDS))
#: The two slots the kernels append to the control row (:func:`switch_control`): the
#: process load's region, its side (+1, -1, 0 = stick) and its table piece
#: (:mod:`hymac.simulation.two_input_load`), written only at a located switch.
SIDE, SEG = len(CONTROL_FIELDS), len(CONTROL_FIELDS) + 1
#: Codes of the guard that fired (:func:`guard`): the piece's lower end, its upper end, the
#: output's speed reaching zero, a stick ending at ``F+`` or at ``F-``.
EVENT_KINDS = {1: "piece down", 2: "piece up", 3: "speed zero", 4: "stick ends (F+)",
               5: "stick ends (F-)"}
#: Columns of an event record: time [s], kind (:data:`EVENT_KINDS`), the side after it,
#: the output [m] and the stick force or the load there [N].
N_EVENT_FIELDS = 5
#: ``ProcessLoad.stroke`` -> code of :func:`process_force`.
STROKE_CODES = {"rise": 1, "return": 2, "both": 3}

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(forceinline=True, **_JIT)
def _locate(x, breaks):
    """``(i, x - x_i)``: the interval of a periodic piecewise polynomial over ``breaks``
    holding ``x`` after reduction to one period (scipy ``PPoly``, ``extrapolate="periodic"``:
    ``x_0 + (x - x_0) mod period``, then ``x_i <= x < x_i+1``, ``0 <= i <= n - 1``).

    No library call and no search: the reduction of
    :func:`~hymac.simulation.two_input_table.reduce_period` (Python's ``%`` to the bit
    for ``x - x_0`` in ``(-P, 2 P)``, one rounding at most beyond), and the interval
    guessed from the mean knot spacing and moved to the one that
    ``searchsorted(breaks, x, "right") - 1`` gives (the knots of the closed loop's
    splines are equally spaced: no move)."""
    n = breaks.shape[0] - 1
    x0 = breaks[0]
    period = breaks[n] - x0
    y = reduce_period(x - x0, period)
    xr = x0 + y
    g = y * (n / period)
    i = 0
    if g > n - 1:
        i = n - 1
    elif g > 0.0:
        i = int(g)
    while i < n - 1 and breaks[i + 1] <= xr:
        i += 1
    while i > 0 and breaks[i] > xr:
        i -= 1
    return i, xr - breaks[i]


@cached_njit(forceinline=True, **_JIT)
def _cubic(coef, i, s, nu):
    """``sum_m coef[m, i] s^(3 - m)`` (``nu = 0``) or its slope (``nu = 1``), the powers
    built up by repeated multiplication as scipy's ``PPoly`` does."""
    res = 0.0
    z = 1.0
    if nu == 0:
        for kp in range(4):
            res = res + coef[3 - kp, i] * z
            z *= s
    else:
        for kp in range(1, 4):
            res = res + coef[3 - kp, i] * z * kp
            z *= s
    return res


@cached_njit(forceinline=True, **_JIT)
def ppoly_periodic(x, breaks, coef, nu):
    """Value (``nu = 0``) or slope (``nu = 1``) at ``x`` of a periodic piecewise cubic
    ``sum_m coef[m, i] (x - x_i)^(3 - m)`` over ``breaks`` (scipy ``PPoly`` semantics with
    ``extrapolate="periodic"``)."""
    i, s = _locate(x, breaks)
    return _cubic(coef, i, s, nu)


@cached_njit(forceinline=True, **_JIT)
def process_force(u, v, position, force, stroke):
    """Force on the output along +u [N] of a :class:`~hymac.motion.spec.ProcessLoad` at
    output position ``u`` [m] and speed ``v`` [m/s] (``np.interp`` with zero outside the
    table, ``-sign(v)`` times it on the active stroke)."""
    if stroke == 0:
        return 0.0
    if stroke == 1:
        active = v > 0.0
    elif stroke == 2:
        active = v < 0.0
    else:
        active = v != 0.0
    if not active:
        return 0.0
    n = position.shape[0]
    if not (position[0] <= u <= position[n - 1]):
        return 0.0
    if u == position[n - 1]:
        f = force[n - 1]
    else:
        j = np.searchsorted(position, u, side="right") - 1
        slope = (force[j + 1] - force[j]) / (position[j + 1] - position[j])
        f = slope * (u - position[j]) + force[j]
    return -f if v > 0.0 else f


@cached_njit(forceinline=True, **_JIT)
def _command(q1, ctrl, breaks, cmd, ff):
    """``(c, c', T_ff)``: the servo command ``q2* - q2(0)`` [rad], its slope by the phase
    [-] and the feed-forward torque [N m] at the constant-speed crank's angle ``q1``."""
    i, s = _locate(q1 - ctrl[Q10], breaks)
    return _cubic(cmd, i, s, 0), _cubic(cmd, i, s, 1), _cubic(ff, i, s, 0)


@cached_njit(forceinline=True, **_JIT)
def _laws(c, cp, tff, w1, q2, w2, ctrl):
    """(T1, T2) from the command values of :func:`_command` (module docstring). [N m]"""
    q2c = ctrl[Q20] + c
    w2c = cp * w1
    T2 = tff + (ctrl[KP] * (q2c - q2) + ctrl[KD] * (w2c - w2)) / ctrl[N2]
    n1 = ctrl[N1]
    T1 = ctrl[T1MEAN] + ctrl[KDROOP] * (ctrl[WNOM] * n1 - w1 * n1)
    return T1, T2


@cached_njit(forceinline=True, **_JIT)
def _torques(q1, w1, q2, w2, ctrl, breaks, cmd, ff):
    """(T1, T2): the constant-speed motor's droop line and the servo's cam-indexed PD law
    with feed-forward (module docstring). [N m]"""
    c, cp, tff = _command(q1, ctrl, breaks, cmd, ff)
    return _laws(c, cp, tff, w1, q2, w2, ctrl)


@cached_njit(forceinline=True, **_JIT)
def _stick_load(a11, a12, a22, f1, f2, u1, u2, uvv, ctrl):
    """``(F, m, fed)``: the stick force [N] the loop holds the output with, the mass at the
    output [kg] (:func:`~hymac.simulation.two_input_load.stick_force`) and whether the
    servo feeds the force forward.  With the state law (``ctrl[LOADFF]``) the stick is
    Filippov's combination of the two sides' fields, each with its feed-forward, so ``F``
    is eq. (4) of :mod:`hymac.simulation.two_input_load`
    (:func:`~hymac.simulation.two_input_load.fed_stick_force`) and the servo's torque
    carries ``-F u_2 / n2``; where that stick has no leverage (``1 / m_s <= 0``) and with
    the phase law, eq. (2) without a load term (``fed`` False: the Python side reports the
    former, :func:`stick_leverage`)."""
    F, m = stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)
    if ctrl[LOADFF] != 0.0:
        fs, ims = fed_stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)
        if ims > 0.0:
            return fs, m, True
    return F, m, False


@cached_njit(inline="always", **_JIT)
def _accelerations(w1, w2, T1, T2, m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv, ctrl, lpos,
                   lforce, stroke):
    """(q1', q2', q1'', q2''): the equations of motion (module docstring) solved for the
    accelerations, from the torques and the linkage terms at one state; the load by the
    region ``ctrl[SIDE], ctrl[SEG]`` (:mod:`hymac.simulation.two_input_load`: the piece's
    force on a side, the stick force at rest, :func:`_stick_load`: with the state law the
    servo's feed-forward of it balances its share ``F u_2``, so only ``F u_1`` remains)."""
    if stroke != 0 and ctrl[LOADFF] != 0.0:     # the load feed-forward at the state
        T2 = T2 + load_torque(u, u2, ctrl[SIDE], int(ctrl[SEG]), ctrl[N2], lpos, lforce, stroke)
    f1 = ctrl[N1] * T1 - c1 - g1
    f2 = ctrl[N2] * T2 - c2 - g2
    a11, a12, a22 = m11 + ctrl[J1], m12, m22 + ctrl[J2]
    if stroke != 0:
        side = ctrl[SIDE]
        fed = False
        if side == STICK:
            F, m, fed = _stick_load(a11, a12, a22, f1, f2, u1, u2, uvv, ctrl)
            if not m < np.inf:              # a dead centre: F J = 0 (two_input_load)
                F = 0.0
        else:
            F = side_force(u, side, int(ctrl[SEG]), lpos, lforce, stroke)
        f1 = f1 + F * u1
        if not fed:
            f2 = f2 + F * u2
    # one reciprocal of the determinant, from the mass matrix alone: it is ready before
    # the forces (which wait for the velocity terms), so no division follows them
    idet = 1.0 / (a11 * a22 - a12 * a12)
    return w1, w2, (a22 * f1 - a12 * f2) * idet, (a11 * f2 - a12 * f1) * idet


@cached_njit(inline="always", **_JIT)
def _rhs(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke):
    """(q1', q2', q1'', q2'') of the closed loop at one state on the exact linkage terms
    (:func:`hymac.linkage.two_input.compiled.loop_terms_acc`)."""
    c, cp, tff = _command(q1, ctrl, breaks, cmd, ff)
    T1, T2 = _laws(c, cp, tff, w1, q2, w2, ctrl)
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = loop_terms_acc(q1, q2, w1, w2, prm)
    return _accelerations(w1, w2, T1, T2, m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv, ctrl,
                          lpos, lforce, stroke)


@cached_njit(inline="always", **_JIT)
def _rhs_table(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm):
    """:func:`_rhs` on the table's terms where the state is inside its band
    (:func:`hymac.simulation.two_input_table.table_terms`), the exact terms elsewhere and
    in a stick (which needs the output's ``u_vv``, not tabulated)."""
    c, cp, tff = _command(q1, ctrl, breaks, cmd, ff)
    T1, T2 = _laws(c, cp, tff, w1, q2, w2, ctrl)
    inside, m11, m12, m22, c1, c2, g1, g2, u, u1, u2 = table_terms(
        q1 - ctrl[Q10], q2 - ctrl[Q20] - c, cp, w1, w2, tab, tprm, stroke != 0)
    uvv = 0.0
    if not inside or (stroke != 0 and ctrl[SIDE] == STICK):
        m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = loop_terms_acc(q1, q2, w1, w2, prm)
    return _accelerations(w1, w2, T1, T2, m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv, ctrl,
                          lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def _stick_state(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff):
    """:func:`_load_state` and the ``fed`` flag of :func:`_stick_load`."""
    c, cp, tff = _command(q1, ctrl, breaks, cmd, ff)
    T1, T2 = _laws(c, cp, tff, w1, q2, w2, ctrl)
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = loop_terms_acc(q1, q2, w1, w2, prm)
    f1 = ctrl[N1] * T1 - c1 - g1
    f2 = ctrl[N2] * T2 - c2 - g2
    a11, a22 = m11 + ctrl[J1], m22 + ctrl[J2]
    feq, m, fed = _stick_load(a11, m12, a22, f1, f2, u1, u2, uvv, ctrl)
    return u, u1 * w1 + u2 * w2, feq, m, u1, u2, a11, m12, a22, fed


@cached_njit(forceinline=True, **_JIT)
def _load_state(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff):
    """``(u, v, F_eq, m, u1, u2, a11, a12, a22)`` at one state on the exact terms: the
    output [m], its speed [m/s], the stick force [N] and the mass at the output [kg]
    (:func:`_stick_load`), the Jacobian [m/rad] and the loop's mass matrix [kg m^2]."""
    u, v, feq, m, u1, u2, a11, a12, a22, _ = _stick_state(q1, q2, w1, w2, prm, ctrl, breaks,
                                                          cmd, ff)
    return u, v, feq, m, u1, u2, a11, a12, a22


@cached_njit(**_JIT)
def stick_load_torques(states, held, prm, ctrl, breaks, cmd, ff):
    """``(T_load, fed)`` at the rows ``(q1, q2, q1', q2')`` of ``states`` where ``held`` is
    not 0 (the sticks; 0 elsewhere): the state law's load term ``-F_s u_2 / n2`` [N m] of the
    stick (:func:`_stick_load`) and 1.0 where the servo fed it forward (0.0 where the stick
    had no leverage, ``1 / m_s <= 0``, or with the phase law).  ``prm`` as
    :func:`~hymac.linkage.two_input.compiled.loop_prm` gives it."""
    n = states.shape[0]
    out = np.zeros(n)
    fed = np.zeros(n)
    for i in range(n):
        if held[i] != 0.0:
            _, _, feq, _, _, u2, _, _, _, ok = _stick_state(
                states[i, 0], states[i, 1], states[i, 2], states[i, 3], prm, ctrl, breaks,
                cmd, ff)
            if ok:
                out[i] = -feq * u2 / ctrl[N2]
                fed[i] = 1.0
    return out, fed


@cached_njit(forceinline=True, **_JIT)
def _region_guards(u, v, feq, ctrl, lpos, lforce, stroke):
    """:func:`_guards` from the output ``u`` [m], its speed ``v`` [m/s] and the stick force
    ``feq`` [N] at the state (:func:`_load_state`)."""
    n = lpos.shape[0]
    seg = int(ctrl[SEG])
    side = ctrl[SIDE]
    glo = u - lpos[seg] if seg >= 0 else np.inf
    ghi = lpos[seg + 1] - u if seg <= n - 2 else np.inf
    ga = np.inf
    gb = np.inf
    ka = 3
    if 0 <= seg <= n - 2 and (lforce[seg] != 0.0 or lforce[seg + 1] != 0.0):
        if side != STICK:
            ga = side * v
        else:
            fp, fm = side_forces(piece_force(u, seg, lpos, lforce), stroke)
            ga, gb, ka = feq - fp, fm - feq, 4
    return glo, ghi, ga, gb, ka


@cached_njit(forceinline=True, **_JIT)
def _guards(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke):
    """``(g_low, g_high, g_a, g_b, kind_a)``: the region's guards at a state, each >= 0
    inside the region ``ctrl[SIDE], ctrl[SEG]`` (``inf`` where none applies): the
    distances [m] to the piece's lower and upper ends; on a side of the table's piece the
    speed ``side u'`` [m/s] (``kind_a`` 3), in a stick ``F_eq - F+`` (``kind_a`` 4) and
    ``F- - F_eq`` (``g_b``, kind 5) [N]."""
    u, v, feq, _, _, _, _, _, _ = _load_state(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff)
    return _region_guards(u, v, feq, ctrl, lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def _smallest(glo, ghi, ga, gb, ka):
    """``(g, kind)``: the smallest of the guards of :func:`_guards` and its code."""
    g, kind = glo, 1
    if ghi < g:
        g, kind = ghi, 2
    if ga < g:
        g, kind = ga, ka
    if gb < g:
        g, kind = gb, 5
    return g, kind


@cached_njit(forceinline=True, **_JIT)
def _guard(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke):
    """``(g, kind)``: the smallest of the region's guards (:func:`_guards`) and its
    :data:`EVENT_KINDS` code.  Their units differ; only the sign of the smallest and the
    root of the one that crosses first are used."""
    glo, ghi, ga, gb, ka = _guards(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce,
                                   stroke)
    return _smallest(glo, ghi, ga, gb, ka)


@cached_njit(inline="always", **_JIT)
def _rhs_guard(q1, q2, w1, w2, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab,
               tprm):
    """``(q1', q2', q1'', q2'', g, kind)``: the right-hand side in the load's current region
    (:func:`_rhs`, or :func:`_rhs_table` when ``use_tab``) and the region's guard there
    (:func:`_guard`) from one evaluation of the command and of the exact linkage terms,
    which both need (the guard's stick force and speed are the exact terms'; the table's
    terms, where they are used, are evaluated beside them).  Every value is the one the two
    functions give on their own: the same operations on the same operands."""
    c, cp, tff = _command(q1, ctrl, breaks, cmd, ff)
    T1, T2 = _laws(c, cp, tff, w1, q2, w2, ctrl)
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = loop_terms_acc(q1, q2, w1, w2, prm)
    # the guard, as _load_state and _guards (the stick force only in a stick, where alone
    # the guards read it)
    feq = 0.0
    if ctrl[SIDE] == STICK:
        f1 = ctrl[N1] * T1 - c1 - g1
        f2 = ctrl[N2] * T2 - c2 - g2
        feq, _, _ = _stick_load(m11 + ctrl[J1], m12, m22 + ctrl[J2], f1, f2, u1, u2, uvv,
                                ctrl)
    g, kind = _smallest(*_region_guards(u, u1 * w1 + u2 * w2, feq, ctrl, lpos, lforce, stroke))
    if use_tab:
        inside, t11, t12, t22, tc1, tc2, tg1, tg2, tu, tu1, tu2 = table_terms(
            q1 - ctrl[Q10], q2 - ctrl[Q20] - c, cp, w1, w2, tab, tprm, stroke != 0)
        if inside and not (stroke != 0 and ctrl[SIDE] == STICK):
            m11, m12, m22, c1, c2, g1, g2, u, u1, u2, uvv = (t11, t12, t22, tc1, tc2, tg1,
                                                             tg2, tu, tu1, tu2, 0.0)
    k1, k2, k3, k4 = _accelerations(w1, w2, T1, T2, m11, m12, m22, c1, c2, g1, g2, u, u1, u2,
                                    uvv, ctrl, lpos, lforce, stroke)
    return k1, k2, k3, k4, g, kind


#: The guards for the adaptive kernels (:mod:`hymac.simulation.two_input_events`).
guard, guards = _guard, _guards


@cached_njit(forceinline=True, **_JIT)
def _new_side(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, kind):
    """``(side, seg, w1, w2, u, F)`` after the switch ``kind`` at a state: the rules of
    :func:`hymac.simulation.two_input_switching.switch_rule` (every drive model's) on this
    model's load state (:func:`_load_state`; the rates projected onto ``u' = 0`` when a
    stick begins; ``F``: the stick force or the side's load there [N])."""
    u, v, feq, m, u1, u2, a11, a12, a22 = _load_state(q1, q2, w1, w2, prm, ctrl, breaks,
                                                      cmd, ff)
    side, seg, w1, w2, F = switch_rule(kind, u, v, feq, m, u1, u2, a11, a12, a22, w1, w2,
                                       ctrl[SIDE], int(ctrl[SEG]), lpos, lforce, stroke)
    return side, seg, w1, w2, u, F


@cached_njit(forceinline=True, **_JIT)
def apply_switch(y, t, kind, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, events, count):
    """Switch the load's region in ``ctrl`` after the guard ``kind`` fired at the state
    ``y`` (rates projected in place when a stick begins) at time ``t`` [s]; record it in
    the ring ``events`` and count it (:func:`~hymac.simulation.two_input_switching.record_switch`,
    every drive model's: the latest switches kept)."""
    side, seg, w1, w2, u, F = _new_side(y[0], y[1], y[2], y[3], prm, ctrl, breaks, cmd, ff,
                                        lpos, lforce, stroke, kind)
    y[2], y[3] = w1, w2
    ctrl[SIDE], ctrl[SEG] = side, seg
    record_switch(events, count, t, kind, (side, float(seg)), u, F)


@cached_njit(**_JIT)
def switch_control(y0, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke):
    """The control row with the two slots ``SIDE, SEG`` appended: the load's region at the
    state ``y0`` (a copy; the kernels write the region there at each located switch).
    Every run of these kernels starts here; ``prm`` as
    :func:`~hymac.linkage.two_input.compiled.loop_prm` gives it."""
    n = ctrl.shape[0]
    out = np.zeros(n + 2)
    out[:n] = ctrl
    if stroke == 0:
        return out
    u, v, feq, _, _, _, _, _, _ = _load_state(y0[0], y0[1], y0[2], y0[3], prm, out, breaks,
                                              cmd, ff)
    seg = segment_of(u, lpos)
    out[SEG] = seg
    if v != 0.0:
        out[SIDE] = 1.0 if v > 0.0 else -1.0
    else:
        fp, fm = side_forces(piece_force(u, seg, lpos, lforce), stroke)
        out[SIDE] = after_speed_zero(1.0, feq, fp, fm)
    return out


#: The right-hand sides for other integrators (:mod:`hymac.simulation.two_input_dop853`).
rhs_exact, rhs_table = _rhs, _rhs_table


@cached_njit(forceinline=True, **_JIT)
def _stage(q1, q2, w1, w2, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab,
           tprm):
    """One right-hand side: :func:`_rhs_table` when ``use_tab``, else :func:`_rhs`."""
    if use_tab:
        return _rhs_table(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke,
                          tab, tprm)
    return _rhs(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def _rk4_tail(q1, q2, w1, w2, k1a, k1b, k1c, k1d, h, half, sixth, use_tab, prm, ctrl, breaks,
              cmd, ff, lpos, lforce, stroke, tab, tprm):
    """The last three stages and the sum of an RK4 step of size ``h`` [s] from its first
    stage ``k1``; ``half = 0.5 h``, ``sixth = h / 6`` (computed once by a fixed-step loop)."""
    k2a, k2b, k2c, k2d = _stage(q1 + half * k1a, q2 + half * k1b, w1 + half * k1c,
                                w2 + half * k1d, use_tab, prm, ctrl, breaks, cmd, ff, lpos,
                                lforce, stroke, tab, tprm)
    k3a, k3b, k3c, k3d = _stage(q1 + half * k2a, q2 + half * k2b, w1 + half * k2c,
                                w2 + half * k2d, use_tab, prm, ctrl, breaks, cmd, ff, lpos,
                                lforce, stroke, tab, tprm)
    k4a, k4b, k4c, k4d = _stage(q1 + h * k3a, q2 + h * k3b, w1 + h * k3c, w2 + h * k3d,
                                use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab,
                                tprm)
    return (q1 + sixth * (k1a + 2 * k2a + 2 * k3a + k4a),
            q2 + sixth * (k1b + 2 * k2b + 2 * k3b + k4b),
            w1 + sixth * (k1c + 2 * k2c + 2 * k3c + k4c),
            w2 + sixth * (k1d + 2 * k2d + 2 * k3d + k4d))


@cached_njit(forceinline=True, **_JIT)
def _rk4_from(q1, q2, w1, w2, k1a, k1b, k1c, k1d, h, use_tab, prm, ctrl, breaks, cmd, ff,
              lpos, lforce, stroke, tab, tprm):
    """:func:`_rk4` with its first stage ``k1`` (the right-hand side at the step's start)
    given: the other three stages and the step."""
    return _rk4_tail(q1, q2, w1, w2, k1a, k1b, k1c, k1d, h, 0.5 * h, h / 6.0, use_tab, prm,
                     ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm)


@cached_njit(forceinline=True, **_JIT)
def _rk4_fixed(q1, q2, w1, w2, h, half, sixth, use_tab, prm, ctrl, breaks, cmd, ff, lpos,
               lforce, stroke, tab, tprm):
    """:func:`_rk4` with ``half = 0.5 h`` and ``sixth = h / 6`` given."""
    k1a, k1b, k1c, k1d = _stage(q1, q2, w1, w2, use_tab, prm, ctrl, breaks, cmd, ff, lpos,
                                lforce, stroke, tab, tprm)
    return _rk4_tail(q1, q2, w1, w2, k1a, k1b, k1c, k1d, h, half, sixth, use_tab, prm, ctrl,
                     breaks, cmd, ff, lpos, lforce, stroke, tab, tprm)


@cached_njit(forceinline=True, **_JIT)
def _rk4(q1, q2, w1, w2, h, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab,
         tprm):
    """One classical RK4 step of size ``h`` [s] in the load's current region."""
    return _rk4_fixed(q1, q2, w1, w2, h, 0.5 * h, h / 6.0, use_tab, prm, ctrl, breaks, cmd, ff,
                      lpos, lforce, stroke, tab, tprm)



@cached_njit(_nrt=False, **_JIT)
def _step_carried(q1, q2, w1, w2, k1a, k1b, k1c, k1d, g0, t, h, use_tab, prm, ctrl, breaks,
                  cmd, ff, lpos, lforce, stroke, tab, tprm, events, count, yw):
    """:func:`_step_located` from the step's first stage ``k1`` and the region's guard
    ``g0`` at its start (:func:`_rhs_guard`, carried over from the previous step's end);
    returns the state at the step's end and, from one evaluation there, the next step's
    ``k1`` and guard: ``(q1, q2, q1', q2', k1, g)``.

    The same steps, sub-steps and switches as :func:`_step_located`, bit for bit: the
    guard at a step's end is the one at the next step's start (the same state and region),
    and the location's sub-steps all start from the same state, so their first stage is
    that state's ``k1``.  ``count[2]`` gains the evaluations beyond the step's four (its
    three stages and the end's ``k1`` and guard): each sub-step's three stages and guard,
    after a switch the state's ``k1`` and guard and the rest's four."""
    rest = h
    ga = g0
    count[2] -= 4                           # the plain step's four are counted already
    for _ in range(MAX_EVENTS_PER_STEP):
        count[2] += 4                       # three stages, the end's k1 and guard
        a1, a2, a3, a4 = _rk4_from(q1, q2, w1, w2, k1a, k1b, k1c, k1d, rest, use_tab, prm,
                                   ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm)
        n1, n2, n3, n4, gb, kind = _rhs_guard(a1, a2, a3, a4, use_tab, prm, ctrl, breaks, cmd,
                                              ff, lpos, lforce, stroke, tab, tprm)
        if not gb < 0.0:
            return a1, a2, a3, a4, n1, n2, n3, n4, gb
        ga = max(ga, 0.0)
        ta, tb = 0.0, rest
        b1, b2, b3, b4 = q1, q2, w1, w2
        last = 0
        for _it in range(200):
            if tb - ta <= LOCATE_WIDTH * h:
                break
            tc = ta + (tb - ta) * ga / (ga - gb)
            if not ta < tc < tb:
                tc = 0.5 * (ta + tb)
            c1, c2, c3, c4 = _rk4_from(q1, q2, w1, w2, k1a, k1b, k1c, k1d, tc, use_tab, prm,
                                       ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm)
            gc, kc = _guard(c1, c2, c3, c4, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)
            count[2] += 4                   # three stages and the guard
            if gc < 0.0:
                tb, gb, kind = tc, gc, kc
                if last == -1:
                    ga *= 0.5
                last = -1
            else:
                ta, ga = tc, gc
                b1, b2, b3, b4 = c1, c2, c3, c4
                if last == 1:
                    gb *= 0.5
                last = 1
        yw[0], yw[1], yw[2], yw[3] = b1, b2, b3, b4
        apply_switch(yw, t + (h - rest) + ta, kind, prm, ctrl, breaks, cmd, ff, lpos, lforce,
                     stroke, events, count)
        q1, q2, w1, w2 = yw[0], yw[1], yw[2], yw[3]
        rest -= ta
        k1a, k1b, k1c, k1d, ga, _ = _rhs_guard(q1, q2, w1, w2, use_tab, prm, ctrl, breaks, cmd,
                                               ff, lpos, lforce, stroke, tab, tprm)
        count[2] += 1                       # k1 and guard after the switch
    count[1] += 1                           # the rest of the step unlocated
    count[2] += 4
    a1, a2, a3, a4 = _rk4_from(q1, q2, w1, w2, k1a, k1b, k1c, k1d, rest, use_tab, prm, ctrl,
                               breaks, cmd, ff, lpos, lforce, stroke, tab, tprm)
    n1, n2, n3, n4, gb, _ = _rhs_guard(a1, a2, a3, a4, use_tab, prm, ctrl, breaks, cmd, ff,
                                       lpos, lforce, stroke, tab, tprm)
    return a1, a2, a3, a4, n1, n2, n3, n4, gb


@cached_njit(_nrt=False, **_JIT)
def _step_located(q1, q2, w1, w2, t, h, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce,
                  stroke, tab, tprm, events, count, yw):
    """One RK4 step of size ``h`` [s] from time ``t`` with the load's switches located.

    The step is taken in the current region (the load's formula of its piece and side,
    smooth); if a guard of the region (:func:`_guard`) is negative at its end, the switch
    is bracketed in the step's fraction and located by the Illinois variant of regula
    falsi on RK4 sub-steps from the step's start (each a smooth step of the region, so the
    located time is as accurate as the sub-step, ``O(h^5)``), to :data:`LOCATE_WIDTH` of
    the step; the state just before it is switched (:func:`apply_switch`) and the rest of
    the step taken from there, the same way.  The output grid stays the fixed one; what
    the step size no longer decides is where a switch falls in it.

    :func:`_step_carried` from a fresh first stage and guard; ``count[2]`` gains the
    evaluations beyond four (the end's, which :func:`_step_carried` makes for a next step,
    included)."""
    k1a, k1b, k1c, k1d, g0, _ = _rhs_guard(q1, q2, w1, w2, use_tab, prm, ctrl, breaks, cmd,
                                           ff, lpos, lforce, stroke, tab, tprm)
    count[2] += 1
    r = _step_carried(q1, q2, w1, w2, k1a, k1b, k1c, k1d, g0, t, h, use_tab, prm, ctrl,
                      breaks, cmd, ff, lpos, lforce, stroke, tab, tprm, events, count, yw)
    return r[0], r[1], r[2], r[3]


@cached_njit(forceinline=True, **_JIT)
def _finite(q1, q2, w1, w2):
    """All four state values finite."""
    return math.isfinite(q1) and math.isfinite(q2) and math.isfinite(w1) and math.isfinite(w2)


@cached_njit(forceinline=True, **_JIT)
def _loop_located(y0, h, steps, cycles, keep, use_tab, prm, ctrl, breaks, cmd, ff, lpos,
                  lforce, stroke, tab, tprm, out, events, count, yw):
    """:func:`_loop` with a process load: the located steps (:func:`_step_carried`), each
    step's first stage and guard the previous step's last evaluation."""
    q1, q2, w1, w2 = y0[0], y0[1], y0[2], y0[3]
    k1a, k1b, k1c, k1d, g, _ = _rhs_guard(q1, q2, w1, w2, use_tab, prm, ctrl, breaks, cmd, ff,
                                          lpos, lforce, stroke, tab, tprm)
    count[2] += 1                           # the last step's end: a k1 no step uses
    j = 0
    n_keep = keep.shape[0]
    for c in range(cycles):
        last = c == cycles - 1
        if last and count.shape[0] > 3:
            count[3] = count[0]             # the switches before the last cycle
        for i in range(steps):
            if last and j < n_keep and keep[j] == i:
                out[j, 0], out[j, 1], out[j, 2], out[j, 3] = q1, q2, w1, w2
                j += 1
            q1, q2, w1, w2, k1a, k1b, k1c, k1d, g = _step_carried(
                q1, q2, w1, w2, k1a, k1b, k1c, k1d, g, (c * steps + i) * h, h, use_tab, prm,
                ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm, events, count, yw)
            if not _finite(q1, q2, w1, w2):
                return c * steps + i + 1
    return 0


@cached_njit(forceinline=True, **_JIT)
def _loop(y0, h, steps, cycles, keep, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce,
          stroke, tab, tprm, out, events, count, yw):
    """:func:`run_loop`'s steps: the plain RK4 step (:func:`_rk4`, ``h / 6`` once a run)
    without a process load, the located ones with it (:func:`_loop_located`)."""
    if stroke != 0:
        return _loop_located(y0, h, steps, cycles, keep, use_tab, prm, ctrl, breaks, cmd, ff,
                             lpos, lforce, stroke, tab, tprm, out, events, count, yw)
    q1, q2, w1, w2 = y0[0], y0[1], y0[2], y0[3]
    half = 0.5 * h
    sixth = h / 6.0
    j = 0
    n_keep = keep.shape[0]
    for c in range(cycles):
        last = c == cycles - 1
        for i in range(steps):
            if last and j < n_keep and keep[j] == i:
                out[j, 0], out[j, 1], out[j, 2], out[j, 3] = q1, q2, w1, w2
                j += 1
            q1, q2, w1, w2 = _rk4_fixed(q1, q2, w1, w2, h, half, sixth, use_tab, prm, ctrl,
                                        breaks, cmd, ff, lpos, lforce, stroke, tab, tprm)
            if not _finite(q1, q2, w1, w2):
                return c * steps + i + 1
    return 0


@cached_njit(_nrt=False, **_JIT)
def _loop_exact(y0, h, steps, cycles, keep, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke,
                out, events, count, yw):
    """:func:`run_loop` on the exact terms (:func:`_loop` compiled for them; the table's
    unused arguments are ``breaks``, a row as the table's are, whatever ``prm``'s rank)."""
    return _loop(y0, h, steps, cycles, keep, False, prm, ctrl, breaks, cmd, ff, lpos, lforce,
                 stroke, breaks, breaks, out, events, count, yw)


@cached_njit(_nrt=False, **_JIT)
def _loop_table(y0, h, steps, cycles, keep, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke,
                tab, tprm, out, events, count, yw):
    """:func:`run_loop` on a table's terms (:func:`_loop` compiled for them)."""
    return _loop(y0, h, steps, cycles, keep, True, prm, ctrl, breaks, cmd, ff, lpos, lforce,
                 stroke, tab, tprm, out, events, count, yw)


@cached_njit(**_JIT)
def run_loop(y0, h, steps, cycles, keep, prm, bodies, ctrl, breaks, cmd, ff, lpos, lforce,
             stroke, tab, tprm, out, events, count):
    """Integrate ``cycles`` cycles of ``steps`` classical RK4 steps of size ``h`` [s] from
    ``y0 = (q1, q2, q1', q2')``; write the state before step ``keep[j]`` of the last cycle
    into ``out[j]``.  ``tab, tprm``: a table of the linkage's terms
    (:func:`hymac.simulation.two_input_table.build_table`), or empty arrays for the exact
    terms everywhere (``bodies``, the body rows of
    :func:`hymac.linkage.two_input.compiled.pack`, is not read: ``prm`` holds what the
    exact terms need).  With a process load (``stroke`` > 0) each step locates the load's
    switches (:func:`_step_located`) and records them in the ring ``events`` (rows of
    :data:`N_EVENT_FIELDS`, row ``k mod len(events)`` for the ``k``-th: the latest kept,
    :func:`~hymac.simulation.two_input_switching.latest_switches` orders them); ``count``:
    [switches located, steps whose rest ran unlocated after :data:`MAX_EVENTS_PER_STEP`
    switches, right-hand sides beyond the ``4 steps cycles`` of the plain steps (the guards,
    counted as one each, and the location's sub-steps), and, if it has a fourth slot, the
    switches located before the last cycle].  Each step of the plain RK4 loop (no load) is unchanged.

    Returns
    -------
    int
        0, or ``k + 1`` when the state became non-finite after the ``k``-th step overall
        (the linkage left its assembly; the caller raises).
    """
    c = switch_control(y0, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)
    yw = np.empty(4)
    for k in range(count.shape[0]):
        count[k] = 0
    if tab.shape[0] > 0:
        return _loop_table(y0, h, steps, cycles, keep, prm, c, breaks, cmd, ff, lpos,
                           lforce, stroke, tab, tprm, out, events, count, yw)
    return _loop_exact(y0, h, steps, cycles, keep, prm, c, breaks, cmd, ff, lpos, lforce,
                       stroke, out, events, count, yw)


@cached_njit(**_JIT)
def loop_torques(states, ctrl, breaks, cmd, ff):
    """Motor torques ``(T1, T2)`` [N m] at the rows ``(q1, q2, q1', q2')`` of ``states``
    (the laws of :func:`run_loop`)."""
    n = states.shape[0]
    t1 = np.empty(n)
    t2 = np.empty(n)
    for i in range(n):
        t1[i], t2[i] = _torques(states[i, 0], states[i, 2], states[i, 1], states[i, 3], ctrl,
                                breaks, cmd, ff)
    return t1, t2


@cached_njit(**_JIT)
def sample_figures(states, ctrl, breaks, cmd, ff, designed, prm):
    """The figures of a result at the rows ``(q1, q2, q1', q2')`` of ``states``, in one
    call: the motor torques ``T1, T2`` [N m] (:func:`loop_torques`), the output ``u`` [m]
    (:func:`hymac.linkage.two_input.compiled.outputs`), the designed output [m] and the
    servo command ``q2*`` [rad] at the same phase (the periodic splines over ``breaks``
    with the coefficients ``designed`` and ``cmd``, evaluated as scipy's ``PPoly`` does:
    the same operations as ``CubicSpline.__call__``, tests), and ``(min q1', max q1',
    max |u - u_design|)`` [rad/s, rad/s, m] (NaN if any ``u`` is NaN, as ``np.max``)."""
    n = states.shape[0]
    t1 = np.empty(n)
    t2 = np.empty(n)
    u = np.empty(n)
    ud = np.empty(n)
    q2c = np.empty(n)
    w_lo = np.inf
    w_hi = -np.inf
    track = -np.inf
    nan_w = False
    nan_u = False
    for i in range(n):
        q1, q2, w1, w2 = states[i, 0], states[i, 1], states[i, 2], states[i, 3]
        # one interval for the three splines (:func:`_torques`' operations, its locate
        # shared with the designed output's and the command's)
        j, s = _locate(q1 - ctrl[Q10], breaks)
        c = _cubic(cmd, j, s, 0)
        t1[i], t2[i] = _laws(c, _cubic(cmd, j, s, 1), _cubic(ff, j, s, 0), w1, q2, w2, ctrl)
        u[i] = direct_terms(q1, q2, 0.0, 0.0, prm)[7]
        ud[i] = _cubic(designed, j, s, 0)
        q2c[i] = ctrl[Q20] + c
        if w1 != w1:
            nan_w = True
        else:
            w_lo = min(w_lo, w1)
            w_hi = max(w_hi, w1)
        e = abs(u[i] - ud[i])
        if e != e:
            nan_u = True
        elif e > track:
            track = e
    if nan_w:                         # NaN propagates, as in np.min, np.max
        w_lo = w_hi = np.nan
    if nan_u:
        track = np.nan
    return t1, t2, u, ud, q2c, (w_lo, w_hi, track)
