"""The adaptive closed loop of a hybrid two-input machine by Dormand and Prince's 5(4)
pair with step-size control (``DOPRI5``, scipy's ``RK45``), compiled, its steps on the cam's
knots.

The equations, the knot alignment, the crawl floor and the controller's logic are those of
:mod:`hymac.simulation.two_input_dop853` (read its docstring); only the method differs:

* one step: 6 stages of the 5th-order method (``A, B`` below, Dormand and Prince 1980;
  Hairer, Norsett, Wanner, *Solving ODEs I*, sec. II.5, table 5.2), the 7th stage
  ``f(t + h, y_new)`` being the next step's first (FSAL): 6 evaluations a step;
* error: the embedded 4th-order solution, ``err = RMS(h sum_i E_i K_i / sc)`` with
  ``sc = atol + rtol max(|y|, |y_new|)``; the step is accepted if ``err < 1``, the next
  ``h min(10, 0.9 err^(-1/5))`` (at most ``h`` right after a rejection), a rejected one
  retried with ``h max(0.2, 0.9 err^(-1/5))``; the first step from Hairer's starting rule
  for order 4 (scipy's ``select_initial_step``);
* output: the samples from the 4th-order dense output of Shampine's optimal ``c_6``
  (``P`` below), built from the step's 7 stages: no extra evaluation.

Why a lower order can be cheaper here.  With ``align`` a step never crosses a knot, so a
cycle of the bundled press' 360-point cam takes at least 360 steps whatever the tolerance;
DOP853's 12 evaluations a step make that floor 4,320 evaluations a cycle (plus 3 dense-
output stages in each sampled step), far more accuracy than a solution at the peer's
tolerance needs.  DOPRI5's floor is 6 a step.  Crossing knots instead does not pay (measured
on the press, 2026-12-17): the command's slope ``c'(phi)`` enters the PD law (``w2* = c'
q1'``), so the right-hand side's second time derivative jumps by ``Kd q1'^3 [c''']`` at a
knot and a step across one has a local error ``O(h^3 [c'''])`` in ``q2'`` for any order;
DOP853 stepping over every second knot (fixed steps) missed the equal-accuracy errors by
a factor 5,000 (q2 7.8e-5 rad against the peer's 1.5e-8).

Without ``align`` (and without a floor) this is, decision for decision, scipy's
``solve_ivp(method="RK45", t_eval=...)`` (scipy 1.17, ``scipy/integrate/_ivp/rk.py``), which
the tests hold it to.
"""

from __future__ import annotations

import math

import numpy as np

from hymac._jit import cached_njit
from hymac.simulation.two_input_events import (EV_FIELDS, event_cap, event_crossed,
                                               event_start, event_switch)
from hymac.simulation.two_input_kernel import switch_control
from hymac.simulation.two_input_dop853 import (FLOOR, N_EVAL_STATS, STATUS, _f, _knot,
                                               _rms_scaled, _to_knot, max_attempts)

__all__ = ["run_adaptive", "max_attempts", "STATUS", "N_EVAL_STATS", "FLOOR", "A", "B",
           "C", "E", "P"]

#: Dormand and Prince's 5(4) tableau (scipy's ``RK45``): stage matrix, nodes, 5th-order
#: weights, ``E`` = 5th- minus 4th-order weights (7 stages, FSAL), dense output ``P``.
A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
     87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])

_JIT = dict(error_model="numpy", nogil=True)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_NS = 6                           # stages of the 5th-order step
_EXP = -1.0 / 5.0                 # the controller's exponent, -1 / (error order + 1)
_CRAWL, _CRAWL_END = 50, 100      # steps in a row that turn the floor on; floors off


@cached_njit(forceinline=True, **_JIT)
def _stage(a, s, K, y, h, z):
    """``z = y + h sum_i<s a_i K_i`` (scipy's ``np.dot(K[:s].T, a[:s]) * h``)."""
    for m in range(4):
        acc = 0.0
        for i in range(s):
            acc += K[i, m] * a[i]
        z[m] = y[m] + acc * h


@cached_njit(_nrt=False, **_JIT)
def _adaptive(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit, use_tab,
              prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm, K, W, out,
              stats, where, ev, events, count):
    """:func:`run_adaptive` (``W``: rows y, y_new, a stage's state, f(y))."""
    y = W[0]
    yn = W[1]
    z = W[2]
    for m in range(4):
        y[m] = y0[m]
    nfev = 0
    K[0, 0], K[0, 1], K[0, 2], K[0, 3] = _f(y, use_tab, prm, ctrl, breaks, cmd, ff, lpos,
                                            lforce, stroke, tab, tprm)
    nfev += 1
    for m in range(4):
        W[3, m] = K[0, m]
    if stroke != 0:                                 # the load's switches (two_input_events)
        event_start(y, ev, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)
    if first_step > 0.0:
        h_abs = min(first_step, t_end, max_step)
    else:
        d0 = _rms_scaled(y, y, rtol, atol)
        d1 = _rms_scaled(W[3], y, rtol, atol)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, t_end)
        for m in range(4):
            z[m] = y[m] + h0 * W[3, m]
        k1a, k1b, k1c, k1d = _f(z, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke,
                                tab, tprm)
        nfev += 1
        z[0], z[1], z[2], z[3] = k1a - W[3, 0], k1b - W[3, 1], k1c - W[3, 2], k1d - W[3, 3]
        d2 = _rms_scaled(z, y, rtol, atol) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
        h_abs = min(100.0 * h0, h1, t_end, max_step)

    t = 0.0
    j = 0
    n_out = ts.shape[0]
    q10 = ctrl[0]
    knot = 0
    while _knot(knot, breaks) <= y[0] - q10:
        knot += 1
    accepted = 0
    rejected = 0
    forced = 0
    crawl = False
    small = 0
    attempts = 0
    status = 0
    while t < t_end:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        step_rejected = False
        at_floor = False
        while True:
            if h_abs < min_step:
                status = 1
                break
            if attempts >= limit:
                status = 2
                break
            attempts += 1
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            capped = False
            proposal = h_abs
            if align:
                tau = _to_knot(_knot(knot, breaks) - (y[0] - q10), y[2], K[0, 2])
                if tau < 1.1 * (t_new - t) and tau <= max_step and t + tau < t_end:
                    t_new = t + tau
                    capped = True
            ecap = False
            if stroke != 0:
                te = event_cap(t, t_new, ev)
                if te < t_new:
                    t_new, capped, ecap = te, False, True
            h = t_new - t
            h_abs = abs(h)
            for s in range(1, _NS):
                _stage(A[s], s, K, y, h, z)
                K[s, 0], K[s, 1], K[s, 2], K[s, 3] = _f(z, use_tab, prm, ctrl, breaks, cmd,
                                                        ff, lpos, lforce, stroke, tab, tprm)
            _stage(B, _NS, K, y, h, yn)
            K[_NS, 0], K[_NS, 1], K[_NS, 2], K[_NS, 3] = _f(yn, use_tab, prm, ctrl, breaks,
                                                            cmd, ff, lpos, lforce, stroke,
                                                            tab, tprm)
            nfev += _NS
            e = 0.0
            for m in range(4):
                acc = 0.0
                for i in range(_NS + 1):
                    acc += K[i, m] * E[i]
                x = acc * h / (atol + max(abs(y[m]), abs(yn[m])) * rtol)
                e += x * x
            err = math.sqrt(e) / 2.0            # RMS over the 4 components
            if err < 1.0:
                factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR,
                                                             _SAFETY * err ** _EXP)
                if step_rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                if (capped or ecap) and h_abs < proposal:   # a short step to a knot
                    h_abs = proposal                # or a switch: resume the controller's
                if stroke != 0 and event_crossed(t, t_new, yn, ev, prm, ctrl, breaks, cmd,
                                                 ff, lpos, lforce, stroke):
                    h_abs = proposal                # a switch inside: retry up to it
                    continue
                break
            if crawl and proposal <= h_floor:   # at the floor: accepted, counted
                if not math.isfinite(err):
                    status = 1
                    break
                if forced == 0:
                    where[1] = t
                forced += 1
                h_abs = h_floor
                at_floor = True
                break
            f = _SAFETY * err ** _EXP           # rejected (nan or inf: a non-finite state)
            h_abs *= f if f > _MIN_FACTOR else _MIN_FACTOR
            if crawl and h_abs < h_floor:
                h_abs = h_floor
            step_rejected = True
            rejected += 1
        if status != 0:
            break
        accepted += 1
        if not crawl:
            small = small + 1 if (abs(h) < h_floor and not capped) else 0
            if small > _CRAWL:
                crawl = True
        elif not at_floor and abs(h) >= _CRAWL_END * h_floor:
            crawl = False
            small = 0
        # the samples inside (t, t_new]: scipy's RkDenseOutput, y_old + h Q (x, ..., x^4)
        while j < n_out and ts[j] <= t_new:
            x = (ts[j] - t) / h
            for m in range(4):
                q0 = 0.0
                q1 = 0.0
                q2 = 0.0
                q3 = 0.0
                for i in range(_NS + 1):
                    q0 += K[i, m] * P[i, 0]
                    q1 += K[i, m] * P[i, 1]
                    q2 += K[i, m] * P[i, 2]
                    q3 += K[i, m] * P[i, 3]
                x2 = x * x
                out[j, m] = y[m] + h * (q0 * x + q1 * x2 + q2 * (x2 * x) + q3 * (x2 * x2))
            j += 1
        t = t_new
        for m in range(4):
            y[m] = yn[m]
            K[0, m] = K[_NS, m]
        if stroke != 0 and event_switch(t, h, y, ev, prm, ctrl, breaks, cmd, ff, lpos,
                                        lforce, stroke, events, count):
            K[0, 0], K[0, 1], K[0, 2], K[0, 3] = _f(y, use_tab, prm, ctrl, breaks, cmd, ff,
                                                    lpos, lforce, stroke, tab, tprm)
            nfev += 1
        if align:
            if capped:
                knot += 1
            while _knot(knot, breaks) <= y[0] - q10:
                knot += 1
    stats[0] = nfev
    stats[1] = accepted
    stats[2] = rejected
    stats[3] = forced
    where[0] = t
    return status


@cached_njit(**_JIT)
def run_adaptive(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit, prm,
                 ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm, out, stats, where, events,
                 count):
    """Integrate the closed loop by the adaptive ``DOPRI5`` (module docstring): the
    arguments, the outputs and the return code of
    :func:`hymac.simulation.two_input_dop853.run_adaptive`."""
    K = np.empty((_NS + 1, 4))
    W = np.empty((4, 4))
    c = switch_control(y0, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)
    ev = np.empty(len(EV_FIELDS))
    count[0] = 0
    return _adaptive(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit,
                     tab.shape[0] > 0, prm, c, breaks, cmd, ff, lpos, lforce, stroke,
                     tab, tprm, K, W, out, stats, where, ev, events, count)
