"""The adaptive closed loop of a hybrid two-input machine by Dormand and Prince's 5(4)
pair with step-size control (``DOPRI5``, scipy's ``RK45``), compiled, its steps on the cam's
knots.

The equations, the knot alignment, the crawl floor and the controller's logic are those of
:mod:`hymac.simulation.two_input_dop853` (read its docstring), written once for both in
:func:`hymac.simulation.two_input_adaptive.adaptive`; only the method differs:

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
a factor 5,000 (q2 7.8e-5 rad against the peer's 1.5e-8).  Nor with the error control
deciding (this kernel without ``align``, i.e. scipy's RK45; measured 2026-12-18, two cycles
of the press at 360 points against DOP853 at 1e-12): at 1e-7 it misses the peer's accuracy
by 8x in q2 (1.6e-7 rad), and it first meets it at 1e-8 with 5,318 evaluations, against
4,778 ending on the knots at 1e-7.  The a-priori error of one crossing, ``1.6e-3 Kd A^-1_22
q1'^3 |[c''']| h^3`` (1.6e-3 the largest error of this pair's weights and dense output on
a kink ``(t - t_k)_+^2 / 2``), is ~2e-7 rad/s at the knot spacing for the median knot
(1.3e-6 at the largest), the size of the local tolerance ``1e-7 (1 + |q2'|)``: no knot of
the press could be crossed for free (the feed-forward's jumps ``[T_ff''']`` add to it).
Fewer knots (the analysis at 180 points) do not pay either: the peer, crossing fewer
kinks, becomes more accurate too (q2 1.2e-8 rad), and this kernel needs 4,868 evaluations
to match it (at 720 points: 8,918 against the peer's 5,408).  At equal accuracy the
evaluation counts of the peer and of this kernel differ by ~10 % on the press; the rest of
the speed-up is the cost of an evaluation (``benchmarks/bench_two_input.py``).

Without ``align`` (and without a floor) this is, decision for decision, scipy's
``solve_ivp(method="RK45", t_eval=...)`` (scipy 1.17, ``scipy/integrate/_ivp/rk.py``), which
the tests hold it to.
"""

from __future__ import annotations

import numpy as np

from hymac._jit import cached_njit
from hymac.simulation.two_input_events import EV_FIELDS
from hymac.simulation.two_input_kernel import switch_control
from hymac.simulation.two_input_adaptive import (A5 as A, B5 as B, C5 as C, E5 as E, FLOOR,
                                                 N_EVAL_STATS, NS5, P5 as P, STATUS,
                                                 adaptive, max_attempts)

__all__ = ["run_adaptive", "max_attempts", "STATUS", "N_EVAL_STATS", "FLOOR", "A", "B",
           "C", "E", "P"]

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(_nrt=False, **_JIT)
def _adaptive(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit, use_tab,
              prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm, K, W, out,
              stats, where, ev, events, count):
    """:func:`run_adaptive` (the shared control with the 5(4) pair's branches)."""
    return adaptive(False, y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align,
                    limit, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab,
                    tprm, K, W, out, stats, where, ev, events, count)


@cached_njit(_nrt=False, **_JIT)
def _adaptive_plain(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit,
                    prm, ctrl, breaks, cmd, ff, lpos, lforce, K, W, out, stats, where, ev,
                    events, count):
    """:func:`_adaptive` on the exact terms without a process load, compiled for them."""
    return adaptive(False, y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align,
                    limit, False, prm, ctrl, breaks, cmd, ff, lpos, lforce, 0, breaks,
                    breaks, K, W, out, stats, where, ev, events, count)


@cached_njit(**_JIT)
def run_adaptive(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit, prm,
                 ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm, out, stats, where, events,
                 count):
    """Integrate the closed loop by the adaptive ``DOPRI5`` (module docstring): the
    arguments, the outputs and the return code of
    :func:`hymac.simulation.two_input_dop853.run_adaptive`."""
    K = np.empty((NS5 + 1, 4))
    W = np.empty((4, 4))
    c = switch_control(y0, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)
    ev = np.empty(len(EV_FIELDS))
    count[0] = 0
    count[1] = 0
    count[2] = 1 if stroke != 0 else 0       # switch_control's evaluation of the load
    if stroke == 0 and tab.shape[0] == 0:
        return _adaptive_plain(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align,
                               limit, prm, c, breaks, cmd, ff, lpos, lforce, K, W, out, stats,
                               where, ev, events, count)
    return _adaptive(y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit,
                     tab.shape[0] > 0, prm, c, breaks, cmd, ff, lpos, lforce, stroke,
                     tab, tprm, K, W, out, stats, where, ev, events, count)
