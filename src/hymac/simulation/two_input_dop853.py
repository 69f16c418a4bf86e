"""The adaptive closed loop of a hybrid two-input machine: Dormand and Prince's explicit
Runge-Kutta method of order 8 with step-size control (Hairer's ``DOP853``), compiled.

The equations are those of :mod:`hymac.simulation.two_input_kernel` (the same right-hand
sides, exact or tabulated linkage terms, inlined); only the integrator differs from its
fixed-step classical RK4:

* one step: 12 stages of the 8th-order method, the 13th stage ``f(t + h, y_new)`` being
  the next step's first (``A, B`` of :mod:`hymac.simulation.dop853_coefficients`; the
  right-hand side is autonomous, ``C`` is not needed);
* error: Hairer's combination of the 5th- and 3rd-order estimators,
  ``err = |h| |e5|^2 / sqrt(N (|e5|^2 + 0.01 |e3|^2))`` with the components scaled by
  ``atol + rtol max(|y|, |y_new|)`` (Hairer, Norsett, Wanner, *Solving ODEs I*, sec. II.10);
* control: the step is accepted if ``err < 1`` and the next is
  ``h min(10, 0.9 err^(-1/8))`` (at most ``h`` right after a rejection; ``err^(-1/8)``
  by three square roots, within a few ulps of ``pow``), a rejected one
  is retried with ``h max(0.2, 0.9 err^(-1/8))``; the first step from Hairer's starting
  rule (sec. II.4, 2 evaluations); a step never beyond ``max_step`` nor the end;
* output: the samples are not step ends; they are read off the 7th-order dense output of
  the step that holds them (3 extra stages in those steps only);
* knots (``align``): the servo command and feed-forward are cubic splines in the phase
  ``q1 - q1(0)``, so the right-hand side is smooth only between their knots (the third
  derivative of the command jumps at each); a step across a knot loses the order and the
  error estimate with it (scipy's DOP853 rejects about every second step on the bundled
  press), so a step that would reach the next knot, or come within 10 % of it, ends on it:
  its crossing time predicted from the crank's speed and acceleration at the step's start
  (the phase then misses the knot by ``O(h^3)``, which costs the step ``O(h^9)``), and the
  controller's step resumes after it.

Without ``align`` (and without a floor) this is, decision for decision, scipy's
``solve_ivp(method="DOP853", t_eval=...)`` (scipy 1.17, ``scipy/integrate/_ivp/rk.py``), so
the tests hold the kernel to it: the same evaluations, steps and rejections, the same
motion to round-off.

Discontinuities: a :class:`~hymac.motion.spec.ProcessLoad` switches with the ram's
position and the sign of its speed (:mod:`hymac.simulation.two_input_load`).  With a load
the loop calls the hooks of :mod:`hymac.simulation.two_input_events` (four calls, marked):
every step stays in one smooth region and ends on a switch it would cross, the region is
switched there (the stick force at rest), so the order and the error estimate are kept.
The floor below (a step accepted without meeting the tolerance once 50 in a row are below
it) stays as a guard; with the switches located the bundled press no longer reaches it.
"""

from __future__ import annotations

import math

import numpy as np

from hymac._jit import cached_njit
from hymac.simulation.two_input_events import (EV_FIELDS, event_cap, event_crossed,
                                               event_start, event_switch)
from hymac.simulation.two_input_kernel import switch_control
from hymac.simulation.dop853_coefficients import A, B, D, E3, E5
from hymac.simulation.two_input_kernel import rhs_exact, rhs_table

__all__ = ["run_adaptive", "max_attempts", "STATUS", "N_EVAL_STATS", "FLOOR"]


#: The smallest step by default, as a fraction of the cycle.
FLOOR = 1e-4


def max_attempts(cycles: int, knots: int) -> int:
    """Most step attempts (accepted and rejected) of a run of ``cycles`` cycles on a cam of
    ``knots`` pieces: ten a piece and four per floor step a cycle (a run at tolerance 1e-9
    takes about one a piece; with the floor :data:`FLOOR` a run cannot stall, the bound is
    a guard)."""
    return int(cycles) * (10 * int(knots) + int(4 / FLOOR))


#: Return codes of :func:`run_adaptive`.
STATUS = {0: "ok", 1: "step size too small", 2: "too many steps"}
#: Slots of the ``stats`` array: evaluations, accepted steps, rejected steps, steps
#: accepted at the floor ``h_floor`` without meeting the tolerance.
N_EVAL_STATS = 4

_JIT = dict(error_model="numpy", nogil=True)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_NS = 12                          # stages of the 8th-order step
_CRAWL, _CRAWL_END = 50, 100      # steps in a row that turn the floor on; floors off


@cached_njit(inline="always", **_JIT)
def _f(z, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm):
    """The right-hand side at the state ``z = (q1, q2, q1', q2')``."""
    if use_tab:
        return rhs_table(z[0], z[1], z[2], z[3], prm, ctrl, breaks, cmd, ff, lpos, lforce,
                         stroke, tab, tprm)
    return rhs_exact(z[0], z[1], z[2], z[3], prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)


@cached_njit(forceinline=True, **_JIT)
def _rms_scaled(v, y, rtol, atol):
    """RMS of ``v / (atol + rtol |y|)``."""
    s = 0.0
    for m in range(4):
        x = v[m] / (atol + abs(y[m]) * rtol)
        s += x * x
    return math.sqrt(s / 4.0)


@cached_njit(forceinline=True, **_JIT)
def _inv_root8(x):
    """``x ** (-1/8)`` by three square roots (a few ulps from ``pow``, ~4x faster)."""
    return 1.0 / math.sqrt(math.sqrt(math.sqrt(x)))


@cached_njit(forceinline=True, **_JIT)
def _combine(a, s, K, y, h, z):
    """``z = y + h sum_i<s a_i K_i`` (a stage's state; the four components side by side,
    independent sums that the processor runs in parallel)."""
    z0 = 0.0
    z1 = 0.0
    z2 = 0.0
    z3 = 0.0
    for i in range(s):
        c = a[i]
        z0 += c * K[i, 0]
        z1 += c * K[i, 1]
        z2 += c * K[i, 2]
        z3 += c * K[i, 3]
    z[0] = y[0] + z0 * h
    z[1] = y[1] + z1 * h
    z[2] = y[2] + z2 * h
    z[3] = y[3] + z3 * h


@cached_njit(forceinline=True, **_JIT)
def _knot(k, breaks):
    """The ``k``-th knot of the cam's splines on the unwrapped phase ``q1 - q1(0)``. [rad]"""
    n = breaks.shape[0] - 1
    return breaks[k % n] - breaks[0] + (k // n) * (breaks[n] - breaks[0])


@cached_njit(forceinline=True, **_JIT)
def _to_knot(dphi, w1, a1):
    """Time [s] for the phase to advance by ``dphi`` [rad] from speed ``w1`` [rad/s] at
    acceleration ``a1`` [rad/s^2] (``w1 tau + a1 tau^2 / 2 = dphi``, the stable root;
    ``inf`` when the crank does not advance)."""
    if not w1 > 0.0:
        return np.inf
    disc = w1 * w1 + 2.0 * a1 * dphi
    if disc <= 0.0:
        return dphi / w1
    return 2.0 * dphi / (w1 + math.sqrt(disc))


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
    # f(t0, y0) and Hairer's starting step (scipy's select_initial_step, order 7)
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
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100.0 * h0, h1, t_end, max_step)

    t = 0.0
    j = 0
    n_out = ts.shape[0]
    q10 = ctrl[0]
    knot = 0                      # the next knot of the cam ahead of the phase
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
                # end on the knot if it lies in the step or up to 10 % beyond it (no
                # sliver of a step left before it)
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
                _combine(A[s], s, K, y, h, z)
                K[s, 0], K[s, 1], K[s, 2], K[s, 3] = _f(z, use_tab, prm, ctrl, breaks, cmd,
                                                        ff, lpos, lforce, stroke, tab, tprm)
            _combine(B, _NS, K, y, h, yn)
            K[_NS, 0], K[_NS, 1], K[_NS, 2], K[_NS, 3] = _f(yn, use_tab, prm, ctrl, breaks,
                                                            cmd, ff, lpos, lforce, stroke,
                                                            tab, tprm)
            nfev += _NS
            e5 = 0.0
            e3 = 0.0
            for m in range(4):
                a5 = 0.0
                a3 = 0.0
                for i in range(_NS + 1):
                    a5 += K[i, m] * E5[i]
                    a3 += K[i, m] * E3[i]
                sc = atol + max(abs(y[m]), abs(yn[m])) * rtol
                e5 += (a5 / sc) ** 2
                e3 += (a3 / sc) ** 2
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * 4.0)
            if err < 1.0:
                factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR,
                                                             _SAFETY * _inv_root8(err))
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
            # rejected (a non-finite state too: err is then nan or inf)
            f = _SAFETY * _inv_root8(err)
            h_abs *= f if f > _MIN_FACTOR else _MIN_FACTOR
            if crawl and h_abs < h_floor:
                h_abs = h_floor
            step_rejected = True
            rejected += 1
        if status != 0:
            break
        accepted += 1
        # a crawl: more than _CRAWL accepted steps in a row below the floor (a sliding
        # mode; a jump crossed takes a dozen) turns the floor on, a step of _CRAWL_END
        # floors that meets the tolerance (the steps grown back) turns it off
        if not crawl:
            small = small + 1 if (abs(h) < h_floor and not capped) else 0
            if small > _CRAWL:
                crawl = True
        elif not at_floor and abs(h) >= _CRAWL_END * h_floor:
            crawl = False
            small = 0
        # the samples inside (t, t_new]: the dense output (scipy's Dop853DenseOutput)
        if j < n_out and ts[j] <= t_new:
            for s in range(_NS + 1, 16):
                _combine(A[s], s, K, y, h, z)
                K[s, 0], K[s, 1], K[s, 2], K[s, 3] = _f(z, use_tab, prm, ctrl, breaks, cmd,
                                                        ff, lpos, lforce, stroke, tab, tprm)
            nfev += 3
            while j < n_out and ts[j] <= t_new:
                x = (ts[j] - t) / h
                for m in range(4):
                    dy = yn[m] - y[m]
                    f0 = h * K[0, m] - dy
                    f1 = 2.0 * dy - h * (K[_NS, m] + K[0, m])
                    fd0 = 0.0
                    fd1 = 0.0
                    fd2 = 0.0
                    fd3 = 0.0
                    for i in range(16):
                        fd0 += D[0, i] * K[i, m]
                        fd1 += D[1, i] * K[i, m]
                        fd2 += D[2, i] * K[i, m]
                        fd3 += D[3, i] * K[i, m]
                    # F = (dy, f0, f1, h D K); Horner from the last, alternating x, 1 - x
                    v = h * fd3
                    v *= x
                    v += h * fd2
                    v *= 1.0 - x
                    v += h * fd1
                    v *= x
                    v += h * fd0
                    v *= 1.0 - x
                    v += f1
                    v *= x
                    v += f0
                    v *= 1.0 - x
                    v += dy
                    v *= x
                    out[j, m] = y[m] + v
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
            if capped:            # landed on the knot (to the predictor's O(h^3))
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
    """Integrate the closed loop from ``y0 = (q1, q2, q1', q2')`` at ``t = 0`` to
    ``t_end`` [s] by the adaptive ``DOP853`` (module docstring) at the tolerances ``rtol``,
    ``atol`` and steps of at most ``max_step`` [s], the first ``first_step`` [s] (0:
    Hairer's starting rule), none below ``h_floor`` [s] once the steps crawl (more than 50
    accepted in a row below it; a step that misses the tolerance there is accepted and
    counted; off again once a step of 100 floors meets it; ``h_floor = 0``: scipy's behaviour,
    steps down to round-off), ending on the
    cam's knots if ``align`` (the knots of
    ``breaks`` on the phase ``q1 - q1(0)``, crossing times predicted from the speed and
    acceleration at the step's start: to ``O(h^3)``, a straddle of that size costs the
    step ``O(h^9)``), in at most ``limit`` step attempts; write the state at the increasing
    instants ``ts`` (in ``[0, t_end]``) into the rows of ``out``.  ``tab, tprm``: a table
    of the linkage's terms (:func:`hymac.simulation.two_input_table.build_table`) or empty
    arrays for the exact terms; the other arguments as for
    :func:`hymac.simulation.two_input_kernel.run_loop`.

    Returns
    -------
    int
        A code of :data:`STATUS`; ``stats`` receives the slots of :data:`N_EVAL_STATS`,
        ``where`` the time reached and that of the first step at the floor [s].
    """
    K = np.empty((16, 4))
    W = np.empty((4, 4))
    c = switch_control(y0, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)
    ev = np.empty(len(EV_FIELDS))
    count[0] = 0
    return _adaptive(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit,
                     tab.shape[0] > 0, prm, c, breaks, cmd, ff, lpos, lforce, stroke,
                     tab, tprm, K, W, out, stats, where, ev, events, count)
