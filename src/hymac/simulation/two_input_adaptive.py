"""The step-size control of the adaptive closed loop, written once for both Dormand-Prince
pairs: :mod:`hymac.simulation.two_input_dop853` (order 8, Hairer's ``DOP853``) and
:mod:`hymac.simulation.two_input_dopri5` (order 5(4), scipy's ``RK45``).

:func:`adaptive` is the whole integration -- Hairer's starting step, the accept/reject
loop, the knots, the crawl floor, the samples -- with the method as its first argument
``eight`` (True: ``DOP853``, False: ``DOPRI5``).  It is inlined (``inline="always"``)
into each method's kernel with ``eight`` a constant there, so the compiler keeps one
branch of every method test and each kernel is the same machine code as a hand-written
one; only what differs between the two pairs branches on it:

============================  =====================================  ========================
                              ``DOP853`` (``eight``)                 ``DOPRI5``
============================  =====================================  ========================
stages a step (FSAL)          12                                     6
error norm                    ``|h| |e5|^2 / sqrt(N (|e5|^2 +        ``|h| RMS(E K / sc)``
                              0.01 |e3|^2))``
step factor                   ``0.9 err^(-1/8)`` (three roots)       ``0.9 err^(-1/5)``
starting step exponent        ``1/8``                                ``1/5``
samples                       7th-order dense output, 3 extra        4th-order dense output,
                              stages in a sampled step               free
============================  =====================================  ========================

The control (both methods, scipy's ``solve_ivp`` logic, scipy 1.17
``scipy/integrate/_ivp/rk.py``): a step is accepted if ``err < 1``, the next ``h min(10,
0.9 err^(-1/(q+1)))`` (at most ``h`` right after a rejection), a rejected one retried with
``h max(0.2, 0.9 err^(-1/(q+1)))``; no step beyond ``max_step`` nor the end, none below ten
ulps of ``t``.

Knots (``align``): the servo command and feed-forward are cubic splines in the phase
``q1 - q1(0)``, so the right-hand side is smooth only between their knots; a step that
would reach the next knot, or come within 10 % of it, ends on it, its crossing time
predicted from the crank's speed and acceleration at the step's start (the phase then
misses the knot by ``O(h^3)``), and the controller's step resumes after it.

Discontinuities: a :class:`~hymac.motion.spec.ProcessLoad` switches with the ram's
position and the sign of its speed (:mod:`hymac.simulation.two_input_load`).  With a load
the loop calls the hooks of :mod:`hymac.simulation.two_input_events` (four calls, marked):
every step stays in one smooth region and ends on a switch it would cross, the region is
switched there (the stick force at rest), so the order and the error estimate are kept.

Crawl floor (a guard; with the switches located the bundled press no longer reaches it):
where the steps would shrink without end (a stiff or non-smooth stretch) once more than 50
steps in a row are below ``h_floor`` a step at the floor is accepted without meeting the
tolerance and counted, until a step of 100 floors meets it again.

Without ``align`` and without a floor either kernel is, decision for decision, scipy's
``solve_ivp`` with its method (the tests hold both to it).
"""

from __future__ import annotations

import math

import numpy as np

from hymac._jit import cached_njit
from hymac.simulation import dop853_coefficients as _d8
from hymac.simulation.two_input_events import (EVAL_CROSSED, EVAL_START, EVAL_SWITCH,
                                               event_cap, event_crossed, event_start,
                                               event_switch)
from hymac.simulation.two_input_kernel import rhs_exact, rhs_table

__all__ = ["adaptive", "max_attempts", "STATUS", "N_EVAL_STATS", "FLOOR", "A5", "B5", "C5",
           "E5", "P5"]

#: The smallest step by default, as a fraction of the cycle.
FLOOR = 1e-4


def max_attempts(cycles: int, knots: int) -> int:
    """Most step attempts (accepted and rejected) of a run of ``cycles`` cycles on a cam of
    ``knots`` pieces: ten a piece and four per floor step a cycle (a run at tolerance 1e-9
    takes about one a piece; with the floor :data:`FLOOR` a run cannot stall, the bound is
    a guard)."""
    return int(cycles) * (10 * int(knots) + int(4 / FLOOR))


#: Return codes of :func:`adaptive`.
STATUS = {0: "ok", 1: "step size too small", 2: "too many steps"}
#: Slots of the ``stats`` array: evaluations, accepted steps, rejected steps, steps
#: accepted at the floor ``h_floor`` without meeting the tolerance.
N_EVAL_STATS = 4

#: Dormand and Prince's 5(4) tableau (scipy's ``RK45``; Hairer, Norsett, Wanner, *Solving
#: ODEs I*, sec. II.5, table 5.2): stage matrix, nodes, 5th-order weights, ``E`` = 5th-
#: minus 4th-order weights (7 stages, FSAL), Shampine's 4th-order dense output ``P``.
A5 = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
C5 = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
B5 = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
E5 = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
P5 = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
     87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])
for _a in (A5, C5, B5, E5, P5):
    _a.flags.writeable = False
A8, B8, D8, E3_8, E5_8 = _d8.A, _d8.B, _d8.D, _d8.E3, _d8.E5
#: Stages of one step (the next step's first not counted) and of a dense-output step.
NS8, NS8_DENSE, NS5 = _d8.N_STAGES, _d8.N_STAGES_EXTENDED, 6

_JIT = dict(error_model="numpy", nogil=True)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EXP5 = -1.0 / 5.0                # DOPRI5's controller exponent, -1 / (error order + 1)
_CRAWL, _CRAWL_END = 50, 100      # steps in a row that turn the floor on; floors off


@cached_njit(inline="always", **_JIT)
def _f(z, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm):
    """The right-hand side at the state ``z = (q1, q2, q1', q2')``."""
    return _fs(z[0], z[1], z[2], z[3], use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce,
               stroke, tab, tprm)


@cached_njit(inline="always", **_JIT)
def _fs(q1, q2, w1, w2, use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm):
    """:func:`_f` at the state given as four scalars (a stage's, from :func:`_stage_state`,
    kept in registers rather than written to a work row and read back on the step's
    dependent chain)."""
    if use_tab:
        return rhs_table(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke,
                         tab, tprm)
    return rhs_exact(q1, q2, w1, w2, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)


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
def _min_step(t):
    """scipy's smallest step at ``t``: ``10 |nextafter(t, inf) - t|`` [s]."""
    return 10.0 * abs(np.nextafter(t, np.inf) - t)


@cached_njit(forceinline=True, **_JIT)
def _surely_above_min(h_abs, t):
    """Whether ``h_abs >= 2.3e-15 |t| + 1e-300``, which implies ``h_abs >= _min_step(t)``
    (a float's spacing at ``t`` is at most ``2^-52 |t|``, or ``2^-1074`` below the normal
    range, so ten of them are below the bound): the step's test without the library call
    ``nextafter`` in every step (a call, which spills the stages' registers around it),
    the same decisions, bit for bit."""
    return h_abs >= 2.3e-15 * abs(t) + 1e-300


@cached_njit(forceinline=True, **_JIT)
def _stage_state(a, s, K, y, h):
    """``y + h sum_i<s a_i K_i`` (a stage's state) as four scalars (the four components
    side by side, independent sums that the processor runs in parallel)."""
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
    return y[0] + z0 * h, y[1] + z1 * h, y[2] + z2 * h, y[3] + z3 * h


@cached_njit(forceinline=True, **_JIT)
def _combine(a, s, K, y, h, z):
    """``z = y + h sum_i<s a_i K_i`` written into ``z`` (:func:`_stage_state`)."""
    z[0], z[1], z[2], z[3] = _stage_state(a, s, K, y, h)


@cached_njit(forceinline=True, **_JIT)
def _knot(turns, k, breaks):
    """The knot ``k`` (``0 <= k < n``) of turn ``turns`` of the cam's splines on the
    unwrapped phase ``q1 - q1(0)``, i.e. knot ``turns n + k`` counted from the start. [rad]
    (The caller keeps the knot as this pair rather than one count: ``k % n`` and ``k // n``
    would take two integer divisions a call, a few times a step.)"""
    n = breaks.shape[0] - 1
    return breaks[k] - breaks[0] + turns * (breaks[n] - breaks[0])


@cached_njit(forceinline=True, **_JIT)
def _next_knot(turns, k, breaks):
    """The knot after ``(turns, k)`` of :func:`_knot`."""
    if k + 1 == breaks.shape[0] - 1:
        return turns + 1, 0
    return turns, k + 1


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


@cached_njit(forceinline=True, **_JIT)
def _error(eight, K, y, yn, h, h_abs, rtol, atol):
    """The step's scaled error norm ``err`` (module docstring's table; accepted if < 1)."""
    if eight:
        # Hairer's combination of the 5th- and 3rd-order estimators
        e5 = 0.0
        e3 = 0.0
        for m in range(4):
            a5 = 0.0
            a3 = 0.0
            for i in range(NS8 + 1):
                a5 += K[i, m] * E5_8[i]
                a3 += K[i, m] * E3_8[i]
            sc = atol + max(abs(y[m]), abs(yn[m])) * rtol
            e5 += (a5 / sc) ** 2
            e3 += (a3 / sc) ** 2
        if e5 == 0.0 and e3 == 0.0:
            return 0.0
        return h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * 4.0)
    # the embedded 4th-order solution's RMS
    e = 0.0
    for m in range(4):
        acc = 0.0
        for i in range(NS5 + 1):
            acc += K[i, m] * E5[i]
        x = acc * h / (atol + max(abs(y[m]), abs(yn[m])) * rtol)
        e += x * x
    return math.sqrt(e) / 2.0            # RMS over the 4 components


@cached_njit(forceinline=True, **_JIT)
def _root(eight, err):
    """``err^(-1/(q+1))``, the controller's power of the error (``q`` = 7 or 4)."""
    if eight:
        return _inv_root8(err)
    return err ** _EXP5


@cached_njit(forceinline=True, **_JIT)
def _below(eight, err, h_abs, proposal):
    """Whether the grown step ``h_abs * 0.9 err^(-1/(q+1))`` (before the factor's caps,
    which only lower it) is surely below ``proposal``: ``err proposal^(q+1) > (0.9
    h_abs)^(q+1) (1 + 1e-9)``, by multiplications (the margin is far above the rounding of
    both sides and of :func:`_root`).  After a step cut short at a knot or a switch the
    controller then resumes ``proposal`` whatever the root, so it need not be taken: the
    same steps, bit for bit (the root, a ``pow`` call, is in the step's dependent chain:
    the press' dopri5 kernel at 1e-7, 722 steps, took 477 us against 498 us with it,
    README "Speed")."""
    x = _SAFETY * h_abs
    x2 = x * x
    p2 = proposal * proposal
    if eight:
        x4 = x2 * x2
        p4 = p2 * p2
        return err * (p4 * p4) > (x4 * x4) * (1.0 + 1e-9)
    return err * (p2 * p2 * proposal) > (x2 * x2 * x) * (1.0 + 1e-9)


@cached_njit(forceinline=True, **_JIT)
def _dense8(K, y, yn, h, t, t_new, ts, j, out):
    """Write the samples ``ts[j:]`` inside the step ``(t, t + h]`` from DOP853's 7th-order
    dense output (scipy's ``Dop853DenseOutput``; the 3 extra stages already in ``K``);
    return the next sample's index."""
    n_out = ts.shape[0]
    while j < n_out and ts[j] <= t_new:
        x = (ts[j] - t) / h
        for m in range(4):
            dy = yn[m] - y[m]
            f0 = h * K[0, m] - dy
            f1 = 2.0 * dy - h * (K[NS8, m] + K[0, m])
            fd0 = 0.0
            fd1 = 0.0
            fd2 = 0.0
            fd3 = 0.0
            for i in range(NS8_DENSE):
                fd0 += D8[0, i] * K[i, m]
                fd1 += D8[1, i] * K[i, m]
                fd2 += D8[2, i] * K[i, m]
                fd3 += D8[3, i] * K[i, m]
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
    return j


@cached_njit(forceinline=True, **_JIT)
def _dense5(K, y, h, t, t_new, ts, j, out):
    """As :func:`_dense8` from DOPRI5's free 4th-order dense output (scipy's
    ``RkDenseOutput``, ``y_old + h Q (x, x^2, x^3, x^4)`` with ``Q = K^T P``), summed the
    other way round: ``y_old + h sum_i K_i b_i(x)`` with the stage weights ``b_i(x) =
    sum_k P_ik x^(k+1)`` at the sample (Horner), once for the four components -- 28 + 28
    multiply-adds a sample instead of 4 x (28 + 4); the same polynomial, rounded
    differently (tests: scipy's samples within 1e-10 of each quantity's size)."""
    n_out = ts.shape[0]
    while j < n_out and ts[j] <= t_new:
        x = (ts[j] - t) / h
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        for i in range(NS5 + 1):
            b = x * (P5[i, 0] + x * (P5[i, 1] + x * (P5[i, 2] + x * P5[i, 3])))
            a0 += K[i, 0] * b
            a1 += K[i, 1] * b
            a2 += K[i, 2] * b
            a3 += K[i, 3] * b
        out[j, 0] = y[0] + h * a0
        out[j, 1] = y[1] + h * a1
        out[j, 2] = y[2] + h * a2
        out[j, 3] = y[3] + h * a3
        j += 1
    return j


@cached_njit(inline="always", **_JIT)
def adaptive(eight, y0, t_end, ts, rtol, atol, max_step, first_step, h_floor, align, limit,
             use_tab, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke, tab, tprm, K, W, out,
             stats, where, ev, events, count):
    """Integrate the closed loop from ``y0`` to ``t_end`` by ``DOP853`` (``eight``) or
    ``DOPRI5`` (module docstring), the arguments and outputs of
    :func:`hymac.simulation.two_input_dop853.run_adaptive`; ``K`` the stages (16 x 4 or
    7 x 4), ``W`` 4 x 4 work rows (y, y_new, a stage's state, f(y)); ``ev`` the event
    state, ``events, count`` the located switches of a process load
    (:mod:`hymac.simulation.two_input_events`: four hook calls, marked; their evaluations
    of the loop's terms added to ``count[2]``).  Returns a code of :data:`STATUS`."""
    ns = NS8 if eight else NS5
    y = W[0]
    yn = W[1]
    z = W[2]
    for m in range(4):
        y[m] = y0[m]
    nfev = 0
    # f(t0, y0) and Hairer's starting step (scipy's select_initial_step)
    K[0, 0], K[0, 1], K[0, 2], K[0, 3] = _f(y, use_tab, prm, ctrl, breaks, cmd, ff, lpos,
                                            lforce, stroke, tab, tprm)
    nfev += 1
    for m in range(4):
        W[3, m] = K[0, m]
    if stroke != 0:                                 # the load's switches (two_input_events)
        event_start(y, ev, prm, ctrl, breaks, cmd, ff, lpos, lforce, stroke)
        count[2] += EVAL_START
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
        elif eight:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
        h_abs = min(100.0 * h0, h1, t_end, max_step)

    t = 0.0
    j = 0
    n_out = ts.shape[0]
    q10 = ctrl[0]
    turns = 0                     # the next knot of the cam ahead of the phase: knot
    knot = 0                      # number ``knot`` of turn ``turns``
    while _knot(turns, knot, breaks) <= y[0] - q10:
        turns, knot = _next_knot(turns, knot, breaks)
    accepted = 0
    rejected = 0
    forced = 0
    crawl = False
    small = 0
    attempts = 0
    status = 0
    while t < t_end:
        if h_abs > max_step:
            h_abs = max_step
        elif not _surely_above_min(h_abs, t) and h_abs < _min_step(t):
            h_abs = _min_step(t)
        step_rejected = False
        at_floor = False
        while True:
            if not _surely_above_min(h_abs, t) and h_abs < _min_step(t):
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
                tau = _to_knot(_knot(turns, knot, breaks) - (y[0] - q10), y[2],
                               K[0, 2])
                if tau < 1.1 * (t_new - t) and tau <= max_step and t + tau < t_end:
                    t_new = t + tau
                    capped = True
            ecap = False
            if stroke != 0:                         # end on a switch it would cross
                te = event_cap(t, t_new, ev)
                if te < t_new:
                    t_new, capped, ecap = te, False, True
            h = t_new - t
            h_abs = abs(h)
            for s in range(1, ns):
                if eight:
                    z0, z1, z2, z3 = _stage_state(A8[s], s, K, y, h)
                else:
                    z0, z1, z2, z3 = _stage_state(A5[s], s, K, y, h)
                K[s, 0], K[s, 1], K[s, 2], K[s, 3] = _fs(z0, z1, z2, z3, use_tab, prm, ctrl,
                                                         breaks, cmd, ff, lpos, lforce,
                                                         stroke, tab, tprm)
            if eight:
                _combine(B8, ns, K, y, h, yn)
            else:
                _combine(B5, ns, K, y, h, yn)
            K[ns, 0], K[ns, 1], K[ns, 2], K[ns, 3] = _f(yn, use_tab, prm, ctrl, breaks, cmd,
                                                        ff, lpos, lforce, stroke, tab, tprm)
            nfev += ns
            err = _error(eight, K, y, yn, h, h_abs, rtol, atol)
            if err < 1.0:
                if (capped or ecap) and _below(eight, err, h_abs, proposal):
                    h_abs = proposal                # (the same, without the root)
                else:
                    factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR,
                                                                 _SAFETY * _root(eight, err))
                    if step_rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    if (capped or ecap) and h_abs < proposal:   # a short step to a knot
                        h_abs = proposal            # or a switch: resume the controller's
                if stroke != 0:
                    count[2] += EVAL_CROSSED
                    if event_crossed(t, t_new, yn, ev, prm, ctrl, breaks, cmd, ff, lpos,
                                     lforce, stroke):
                        h_abs = proposal            # a switch inside: retry up to it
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
            f = _SAFETY * _root(eight, err)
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
        # the samples inside (t, t_new]
        if j < n_out and ts[j] <= t_new:
            if eight:
                for s in range(NS8 + 1, NS8_DENSE):
                    z0, z1, z2, z3 = _stage_state(A8[s], s, K, y, h)
                    K[s, 0], K[s, 1], K[s, 2], K[s, 3] = _fs(z0, z1, z2, z3, use_tab, prm,
                                                             ctrl, breaks, cmd, ff, lpos,
                                                             lforce, stroke, tab, tprm)
                nfev += NS8_DENSE - NS8 - 1
                j = _dense8(K, y, yn, h, t, t_new, ts, j, out)
            else:
                j = _dense5(K, y, h, t, t_new, ts, j, out)
        t = t_new
        for m in range(4):
            y[m] = yn[m]
            K[0, m] = K[ns, m]
        if stroke != 0 and event_switch(t, h, y, ev, prm, ctrl, breaks, cmd, ff, lpos,
                                        lforce, stroke, events, count):
            K[0, 0], K[0, 1], K[0, 2], K[0, 3] = _f(y, use_tab, prm, ctrl, breaks, cmd, ff,
                                                    lpos, lforce, stroke, tab, tprm)
            nfev += 1
            count[2] += EVAL_SWITCH
        if align:
            if capped:            # landed on the knot (to the predictor's O(h^3))
                turns, knot = _next_knot(turns, knot, breaks)
            while _knot(turns, knot, breaks) <= y[0] - q10:
                turns, knot = _next_knot(turns, knot, breaks)
    stats[0] = nfev
    stats[1] = accepted
    stats[2] = rejected
    stats[3] = forced
    where[0] = t
    return status
