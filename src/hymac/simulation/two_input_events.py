"""Event location of the process load's switches for the adaptive closed loops
(:mod:`hymac.simulation.two_input_dop853`, :mod:`hymac.simulation.two_input_dopri5`): the
hooks their step loops call, compiled.

The load's regions, guards and switching rules are those of
:mod:`hymac.simulation.two_input_load` and :func:`hymac.simulation.two_input_kernel.guard`
(each region's right-hand side smooth; a guard of the region >= 0 inside it).  The step
loop integrates in the current region and, with a load (``stroke`` > 0):

* :func:`event_start` once: the guard at the initial state;
* :func:`event_cap` before each attempt: while a switch is bracketed in ``(t, t_b]``, the
  attempt ends at the Illinois (regula falsi) estimate of its time from the guards at
  ``t`` and ``t_b`` -- a step that ends before the switch is a normal accepted step;
* :func:`event_crossed` after an attempt that met the tolerance: if the guard at its end
  is negative the switch lies inside it, the end becomes the bracket's ``t_b`` and the
  attempt is retried (neither accepted nor counted as rejected);
* :func:`event_switch` after each accepted step: once the bracket is narrower than
  :data:`LOCATE_TIME` the region is switched at the step's end, just before the switch
  (:func:`~hymac.simulation.two_input_kernel.apply_switch`; the rates projected onto the
  surface if a stick begins), and the caller re-evaluates its first stage there.

So every step is a step of one smooth region and keeps the method's order and error
estimate; the switch costs a few steps (superlinear convergence of the Illinois method).
The state of the hooks is the row ``ev`` (:data:`EV_FIELDS`).
"""

from __future__ import annotations

import numpy as np

from hymac._jit import cached_njit
from hymac.simulation.two_input_kernel import apply_switch, guard

__all__ = ["event_start", "event_cap", "event_crossed", "event_switch", "EV_FIELDS",
           "LOCATE_TIME"]

#: Slots of the hooks' state row: the bracket's end ``t_b`` [s] (inf: none), the guards at
#: ``t_b`` and at the current state, the side the last estimate fell on (+1 before the
#: switch, -1 after), the kind of the guard at ``t_b``, the guard at the last attempt's end.
EV_FIELDS = ("tb", "gb", "ga", "last", "kind", "g_new", "kind_new")
TB, GB, GA, LAST, KIND, GNEW, KNEW = range(len(EV_FIELDS))
#: Width of the bracket at which a switch counts as located [s].
LOCATE_TIME = 1e-12

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(forceinline=True, **_JIT)
def event_start(y, ev, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke):
    """Initialise ``ev`` at the state ``y`` (no bracket; the guard there)."""
    ev[TB] = np.inf
    ev[GA], _ = guard(y[0], y[1], y[2], y[3], prm, ctrl, breaks, cmd, ff, lpos, lforce,
                      stroke)
    ev[LAST] = 0.0


@cached_njit(forceinline=True, **_JIT)
def event_cap(t, t_new, ev):
    """The end of the next attempt: ``t_new``, or the Illinois estimate of the bracketed
    switch's time if that is earlier. [s]"""
    tb = ev[TB]
    if not tb < np.inf:
        return t_new
    ga = max(ev[GA], 0.0)
    tc = t + (tb - t) * ga / (ga - ev[GB])
    if not t < tc < tb:
        tc = 0.5 * (t + tb)
    return min(tc, t_new)


@cached_njit(forceinline=True, **_JIT)
def event_crossed(t, t_new, yn, ev, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke):
    """True if the guard at the end ``yn`` of the attempt ``(t, t_new]`` is negative: the
    switch is inside the attempt, which becomes the bracket's end (retry it shorter).  An
    attempt shorter than :data:`LOCATE_TIME` is not retried: it is accepted and the switch
    made at its end (:func:`event_switch`)."""
    g, kind = guard(yn[0], yn[1], yn[2], yn[3], prm, ctrl, breaks, cmd, ff, lpos, lforce,
                    stroke)
    if g < 0.0 and t_new - t <= LOCATE_TIME:
        ev[TB], ev[KIND], ev[GNEW] = t_new, kind, g
        return False
    if g < 0.0:
        if ev[LAST] == -1.0 and ev[TB] < np.inf:
            ev[GA] *= 0.5                   # Illinois: the same end kept twice
        ev[TB], ev[GB], ev[KIND], ev[LAST] = t_new, g, kind, -1.0
        return True
    ev[GNEW] = g
    return False


@cached_njit(forceinline=True, **_JIT)
def event_switch(t, y, ev, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, events, count):
    """After a step accepted at ``t`` [s] (state ``y``): the guard there becomes the
    bracket's start; if the bracket is narrower than :data:`LOCATE_TIME`, switch the region
    (``y``'s rates projected in place at a stick's start) and return True: the caller
    re-evaluates ``f(y)``."""
    ev[GA] = ev[GNEW]
    if not ev[TB] < np.inf:
        return False
    if ev[TB] - t > LOCATE_TIME:
        if ev[LAST] == 1.0:
            ev[GB] *= 0.5                   # Illinois: the same end kept twice
        ev[LAST] = 1.0
        return False
    apply_switch(y, t, int(ev[KIND]), prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke,
                 events, count)
    ev[TB] = np.inf
    ev[LAST] = 0.0
    ev[GA], _ = guard(y[0], y[1], y[2], y[3], prm, ctrl, breaks, cmd, ff, lpos, lforce,
                      stroke)
    return True
