"""The process load's regions, guards and switches on a *load state*, for the compiled loops
of every drive model of a two-input machine, and the bracketing step of their location.

:mod:`hymac.simulation.two_input_load` gives the load's physics (the regions, the stick
force of its eq. (2), the switching rules); :mod:`hymac.simulation.two_input_kernel`
locates the switches in the ideal (torque-source) loop, its guards computed from that
model's torques.  The dc and ac loops (:mod:`.two_input_dc_kernel`,
:mod:`.two_input_ac_kernel`) carry more states (currents, the drives' integrals) and other
generalised forces, so the region logic here takes what every model can give at a state,
its *load state*::

    u [m], v = u' [m/s], F_eq [N], m [kg], (u_1, u_2) [m/rad], A = (a11, a12, a22) [kg m^2]

(the output, its speed, the stick force and the mass at the output of
:func:`~hymac.simulation.two_input_load.stick_force`, the Jacobian and the loop's mass
matrix ``M(q) + diag(J1, J2)``), and the region as the pair ``reg = (side, seg)`` (side
+1, -1, 0 = stick; seg the table's piece, :mod:`.two_input_load`'s codes).  The
arithmetic is that of the ideal kernel's ``_guards``, ``_new_side`` and
``switch_control``, so that all models switch by the same rules.

Location (the ideal kernel's ``_step_located``): a model's step in its current region is
smooth; if a guard is negative at its end, the switch is bracketed in the step's fraction
and found by the Illinois variant of regula falsi (:func:`illinois_point`,
:func:`illinois_update`) on sub-steps from the step's start, to :data:`LOCATE_WIDTH` of
the step, the region switched there (:func:`region_switch`, the rates projected onto
``u' = 0`` when a stick begins) and the rest of the step taken from there.
"""

from __future__ import annotations

import numpy as np

from hymac._jit import cached_njit
from hymac.simulation.two_input_load import (STICK, after_speed_zero, after_stick,
                                             piece_force, segment_of, side_force, side_forces)

__all__ = ["region_guard", "region_switch", "region_start", "region_force", "record_switch",
           "latest_switches", "illinois_point", "illinois_update", "model_rhs", "model_load_state",
           "start_region", "guard_at", "rk4_region", "step_located", "switch_rule", "LOCATE_WIDTH",
           "MAX_EVENTS_PER_STEP", "MAX_ITERATIONS"]

#: Relative width [-] of the step fraction to which a switch is located (every model's
#: location, the ideal kernel's :mod:`.two_input_kernel` too).
LOCATE_WIDTH = 1e-12
#: Most switches located in one RK4 step; beyond, the rest of the step runs unlocated
#: (a Zeno-like chatter; counted).
MAX_EVENTS_PER_STEP = 8
#: Most regula falsi iterations of one location (the width is reached in ~10).
MAX_ITERATIONS = 200

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(forceinline=True, **_JIT)
def region_force(u, feq, reg, lpos, lforce, stroke):
    """The load on the output along +u [N] in the region ``reg``: the stick force ``feq``
    in a stick, else the side's force of the piece's line at ``u`` [m]."""
    if reg[0] == STICK:
        return feq
    return side_force(u, reg[0], int(reg[1]), lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def region_guard(u, v, feq, reg, lpos, lforce, stroke):
    """``(g, kind)``: the smallest of the region's guards at a load state, >= 0 inside the
    region, and its :data:`~hymac.simulation.two_input_kernel.EVENT_KINDS` code: the
    distances [m] to the piece's lower (1) and upper (2) ends; on a loaded piece the speed
    ``side u'`` [m/s] (3), or in a stick ``F_eq - F+`` (4) and ``F- - F_eq`` (5) [N].  Their
    units differ; only the sign of the smallest and the root of the first to cross count."""
    n = lpos.shape[0]
    seg = int(reg[1])
    side = reg[0]
    g, kind = np.inf, 1
    if seg >= 0:
        g = u - lpos[seg]
    if seg <= n - 2 and lpos[seg + 1] - u < g:
        g, kind = lpos[seg + 1] - u, 2
    if 0 <= seg <= n - 2 and (lforce[seg] != 0.0 or lforce[seg + 1] != 0.0):
        if side != STICK:
            if side * v < g:
                g, kind = side * v, 3
        else:
            fp, fm = side_forces(piece_force(u, seg, lpos, lforce), stroke)
            if feq - fp < g:
                g, kind = feq - fp, 4
            if fm - feq < g:
                g, kind = fm - feq, 5
    return g, kind


@cached_njit(forceinline=True, **_JIT)
def switch_rule(kind, u, v, feq, m, u1, u2, a11, a12, a22, w1, w2, side, seg, lpos, lforce,
                stroke):
    """``(side, seg, w1, w2, F)``: the region ``(side, seg)`` after the guard ``kind``
    fired at a load state (the rules of :mod:`hymac.simulation.two_input_load`); the crank
    rates [rad/s] projected onto ``u' = 0`` by the impulse at the output when a stick
    begins (``q' -= A^-1 J^T m v``; none where ``v`` is 0, as at a dead centre, where ``m``
    is inf: nothing to remove); ``F``: the stick force or the side's load there [N].
    In scalars, for the ideal kernel's control row and :func:`region_switch`'s ``reg``."""
    n = lpos.shape[0]
    if kind == 1:
        seg -= 1
    elif kind == 2:
        seg += 1
    if kind == 4 or kind == 5:
        fp, fm = side_forces(piece_force(u, seg, lpos, lforce), stroke)
        side = after_stick(feq, fp, fm)
    elif kind == 3 or side == STICK or (0 <= seg <= n - 2 and (kind == 1 or kind == 2)):
        fp, fm = side_forces(piece_force(u, seg, lpos, lforce), stroke)
        if kind == 3 or v == 0.0:
            side = after_speed_zero(side, feq, fp, fm)
        else:
            side = 1.0 if v > 0.0 else -1.0
        if side == STICK and v != 0.0:      # (v = J q' = 0 at a dead centre: m = inf)
            det = a11 * a22 - a12 * a12
            w1 = w1 - (a22 * u1 - a12 * u2) / det * m * v
            w2 = w2 - (a11 * u2 - a12 * u1) / det * m * v
    elif v != 0.0:
        side = 1.0 if v > 0.0 else -1.0
    F = feq if side == STICK else side_force(u, side, seg, lpos, lforce, stroke)
    return side, seg, w1, w2, F


@cached_njit(forceinline=True, **_JIT)
def region_switch(kind, u, v, feq, m, u1, u2, a11, a12, a22, w1, w2, reg, lpos, lforce,
                  stroke):
    """``(w1, w2, F)`` after the guard ``kind`` fired at a load state, the region ``reg``
    switched in place (:func:`switch_rule`)."""
    side, seg, w1, w2, F = switch_rule(kind, u, v, feq, m, u1, u2, a11, a12, a22, w1, w2,
                                       reg[0], int(reg[1]), lpos, lforce, stroke)
    reg[0], reg[1] = side, seg
    return w1, w2, F


@cached_njit(forceinline=True, **_JIT)
def region_start(u, v, feq, reg, lpos, lforce, stroke):
    """Write into ``reg`` the region of a load state at the start of a run: the piece
    holding ``u``, the side of ``v`` (at rest: by the switching rule at the speed's zero)."""
    seg = segment_of(u, lpos)
    reg[1] = seg
    if v != 0.0:
        reg[0] = 1.0 if v > 0.0 else -1.0
    else:
        fp, fm = side_forces(piece_force(u, seg, lpos, lforce), stroke)
        reg[0] = after_speed_zero(1.0, feq, fp, fm)


@cached_njit(forceinline=True, **_JIT)
def record_switch(events, count, t, kind, reg, u, F):
    """Record the switch ``kind`` at time ``t`` [s] (columns of
    :data:`~hymac.simulation.two_input_kernel.N_EVENT_FIELDS`) and count it: ``events`` is
    a ring, row ``count[0] mod len(events)``, so that it holds the latest switches (the
    last cycle's, when they fit) however many came before; :func:`latest_switches` orders
    it."""
    k = count[0]
    j = k % events.shape[0]
    events[j, 0], events[j, 1], events[j, 2], events[j, 3], events[j, 4] = (
        t, kind, reg[0], u, F)
    count[0] = k + 1


def latest_switches(events, count):
    """The rows of a ring written by :func:`record_switch`, in time order (a view of
    ``events`` when it holds at most one: nothing to order, and the stable sort of a run
    without a load's switches cost ~4 us of its fixed cost, README "Speed")."""
    rows = np.asarray(events)[:min(int(count[0]), len(events))]
    if rows.shape[0] <= 1:
        return rows
    return rows[np.argsort(rows[:, 0], kind="stable")]


@cached_njit(forceinline=True, **_JIT)
def illinois_point(ta, tb, ga, gb):
    """The regula falsi point of the bracket ``[ta, tb]`` with guards ``ga >= 0 > gb``
    (the midpoint when round-off puts it outside)."""
    tc = ta + (tb - ta) * ga / (ga - gb)
    if not ta < tc < tb:
        tc = 0.5 * (ta + tb)
    return tc


@cached_njit(forceinline=True, **_JIT)
def illinois_update(ta, tb, ga, gb, last, tc, gc):
    """``(ta, tb, ga, gb, last, inside)``: the bracket after the guard ``gc`` at ``tc``
    (Illinois: the retained end's guard halved when the same end moves twice running);
    ``inside`` True when ``tc`` became the bracket's start (the region still holds)."""
    if gc < 0.0:
        if last == -1:
            ga *= 0.5
        return ta, tc, ga, gc, -1, False
    if last == 1:
        gb *= 0.5
    return tc, tb, gc, gb, 1, True


def model_rhs(y, dy, p, prm, drive, lpos, lforce, stroke, reg):
    """Write into ``dy`` the time derivative of a drive model's state row ``y`` with the
    load of the region ``reg``.  A stub for compiled code: each model's kernel overloads it
    for the type of its ``drive`` tuple (the dc kernel: ``(breaks, cmd, ffc)``, the
    amplifier's splines; the ac kernel: ``(vq, vd)``, the cascade's held voltages)."""
    raise NotImplementedError("compiled only: a drive model's kernel overloads it")


def model_load_state(y, p, prm, drive):
    """``(u, v, F_eq, m, u1, u2, a11, a12, a22)``, the load state (module docstring) of a
    drive model's state row ``y``; a stub overloaded as :func:`model_rhs`."""
    raise NotImplementedError("compiled only: a drive model's kernel overloads it")


@cached_njit(forceinline=True, **_JIT)
def start_region(y, p, prm, drive, lpos, lforce, stroke, reg):
    """:func:`region_start` at a drive model's state row ``y``."""
    u, v, feq, _, _, _, _, _, _ = model_load_state(y, p, prm, drive)
    region_start(u, v, feq, reg, lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def guard_at(y, p, prm, drive, lpos, lforce, stroke, reg):
    """``(g, kind)`` of :func:`region_guard` at a drive model's state row ``y``."""
    u, v, feq, _, _, _, _, _, _ = model_load_state(y, p, prm, drive)
    return region_guard(u, v, feq, reg, lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def rk4_region(y, h, res, wk, p, prm, drive, lpos, lforce, stroke, reg):
    """One classical RK4 step of ``h`` [s] of a drive model from ``y`` into ``res`` (``y``
    itself for a step in place) in the region ``reg`` (:func:`model_rhs`; a model may take
    ``reg`` None for its plain right-hand side, the ac loop without a load; ``wk`` rows
    0 ... 4: the stages, the stage state)."""
    n = y.shape[0]
    k1, k2, k3, k4, yt = wk[0], wk[1], wk[2], wk[3], wk[4]
    half = 0.5 * h
    model_rhs(y, k1, p, prm, drive, lpos, lforce, stroke, reg)
    for m in range(n):
        yt[m] = y[m] + half * k1[m]
    model_rhs(yt, k2, p, prm, drive, lpos, lforce, stroke, reg)
    for m in range(n):
        yt[m] = y[m] + half * k2[m]
    model_rhs(yt, k3, p, prm, drive, lpos, lforce, stroke, reg)
    for m in range(n):
        yt[m] = y[m] + h * k3[m]
    model_rhs(yt, k4, p, prm, drive, lpos, lforce, stroke, reg)
    sixth = h / 6.0
    for m in range(n):
        res[m] = y[m] + sixth * (k1[m] + 2.0 * k2[m] + 2.0 * k3[m] + k4[m])


@cached_njit(**_JIT)
def step_located(y, t, h, p, prm, drive, lpos, lforce, stroke, reg, events, count, wk):
    """One RK4 step of ``h`` [s] of a drive model from ``y`` at time ``t`` [s], in place,
    with the load's switches located (module docstring; the ideal kernel's
    ``_step_located`` on the whole state row): the step in the current region; if a guard
    is negative at its end, the switch bracketed in the step and found by the Illinois
    regula falsi on RK4 sub-steps from its start, to :data:`LOCATE_WIDTH` of the step; the
    state just before it switched (:func:`region_switch`, recorded by
    :func:`record_switch`) and the rest of the step taken from there, the same way.
    ``wk``: an ``(8, n)`` work array; ``count`` as the ideal kernel's ``run_loop``."""
    rest = h
    ya, yb, yc = wk[5], wk[6], wk[7]
    count[2] -= 4                           # the plain step's four are counted already
    for _ in range(MAX_EVENTS_PER_STEP):
        rk4_region(y, rest, ya, wk, p, prm, drive, lpos, lforce, stroke, reg)
        gb, kind = guard_at(ya, p, prm, drive, lpos, lforce, stroke, reg)
        count[2] += 5                       # the step and its guard
        if not gb < 0.0:
            y[:] = ya
            return
        ga, _ = guard_at(y, p, prm, drive, lpos, lforce, stroke, reg)
        ga = max(ga, 0.0)
        count[2] += 1
        ta, tb, last = 0.0, rest, 0
        yb[:] = y
        for _it in range(MAX_ITERATIONS):
            if tb - ta <= LOCATE_WIDTH * h:
                break
            tc = illinois_point(ta, tb, ga, gb)
            rk4_region(y, tc, yc, wk, p, prm, drive, lpos, lforce, stroke, reg)
            gc, kc = guard_at(yc, p, prm, drive, lpos, lforce, stroke, reg)
            count[2] += 5
            ta, tb, ga, gb, last, inside = illinois_update(ta, tb, ga, gb, last, tc, gc)
            if inside:
                yb[:] = yc
            else:
                kind = kc
        y[:] = yb
        u, v, feq, m, u1, u2, a11, a12, a22 = model_load_state(y, p, prm, drive)
        y[2], y[3], F = region_switch(kind, u, v, feq, m, u1, u2, a11, a12, a22, y[2], y[3],
                                      reg, lpos, lforce, stroke)
        record_switch(events, count, t + (h - rest) + ta, kind, reg, u, F)
        rest -= ta
    count[1] += 1                           # the rest of the step unlocated
    count[2] += 4
    rk4_region(y, rest, ya, wk, p, prm, drive, lpos, lforce, stroke, reg)
    y[:] = ya
