"""Whether a two-input run's last cycle has settled, compared per crank turn
(:func:`settling_of_runs`, called by
:func:`~hymac.simulation.two_input_machine.run_machine`).

*Cycles are crank turns.*  The commands are functions of the constant-speed crank's angle
``q1``, so the machine's steady state is periodic in ``q1``, not in time: a crank whose mean
speed is off the design's (an induction motor's slip, a dc motor on its droop line) ends
each design period short of or past its turn, by the phase slip ``s = q1(t_n) - q1(t_n-1) -
2 pi``.  Cycle ``k`` is therefore the crank's turn ``k``, from ``theta_k-1`` to ``theta_k``
with ``theta_k = q1_start + 2 pi k`` (:func:`crank_turns`).  A run records its last design
period only; the runs of 1, 2, ... cycles start at the same state and take the same steps,
so the run of ``c`` cycles records the trajectory over ``[(c - 1) T, c T)`` and the records
of consecutive runs, put end to end, are one trajectory (:func:`joined`).  The turn's ends
are located between the samples on the step's cubic Hermite interpolant of ``(t, q1,
q1')`` (fourth order in the sample spacing), and each turn's figures are taken on it
(:func:`turn_figures`): the output error ``max |u - u_design|``, the servo's peak torque
``max |T2|`` and the crank's speed fluctuation ``(max - min) q1' / mean q1'``, the mean
``2 pi / (turn's duration)`` exactly.  The records are taken at every step of the run
(every current-loop sample of the ac cascade), not at the report's 360 samples.

*Extremes.*  A sampled extreme moves with the step grid's place on the crank angle, and a
phase slip slides that grid along ``q1`` every turn: at a jump or a corner by the slope
beside it times the slip (first order; the ideal press' peak crept 0.0182 N m a design
period so), at a smooth extreme by ``f'' x delta x s`` (second order).  So each figure's
extreme over a turn is taken piece by piece between the process load's located switches
(where a figure jumps or turns a corner; between them it is smooth): the samples, the
vertex of the parabola through the largest sample and its neighbours (where it predicts
the samples two away to within the second difference: a resolved extreme), and at each
piece's end (a switch, or the turn's end) the parabola through the three samples nearest
it, extrapolated to the end: a one-sided limit to O(h^3).  A state periodic in ``q1`` then
gives each turn the same figures to O(h^3), whatever the slip.  The ac cascade's current is
the exception: its voltage is held between the current-loop samples, so the current is
monotonic between them and continuous at a load switch, and its sampled extreme is its
extreme.  (Before, the cycles were the design periods and the sampled peak's change was
taken less its slope times the slip, a first-order correction; on the ac press, whose
360-sample peak sat on the cascade's ringing, it excused any change of the peak.)

*Periodicity.*  The last turn ``n`` (the run's ``cycles``) is compared with turn ``n - 1``:
settled when each figure changed by at most :data:`SETTLE_SHARE` of its value, the output
error by at least :data:`SETTLE_STROKE_SHARE` of the stroke (or the path's extent) in any
case.  The cranks' speeds at the two turns' starts (the same crank angle) are stated with
them: the state's change over a turn.  Where the crank lags, turn ``n`` ends after the
``n``-th design period, and the run one cycle longer supplies its end (none beyond
:data:`~hymac.simulation.two_input.MAX_CYCLES`: then the last complete turns are compared,
and the result names them).  A run of one cycle is not compared: the result says so and
warns.

*Drift.*  Consecutive turns alone let a slow drift pass.  With three or more cycles turn
``n - 2`` is cut too, and each figure's two last changes ``d_n = x_n - x_n-1`` and
``d_n-1`` give its contraction ``rho = |d_n| / |d_n-1|``; if the change keeps contracting
that fast (a stable periodic orbit whose slowest mode dominates, ``d_k = c lambda^k``), the
last turn's figure is within the geometric series' rest::

    |x_n - x_inf| <= sum_k>=1 |d_n| rho^k = |d_n| rho / (1 - rho)              (rho < 1)

of the periodic state; ``rho >= 1`` bounds nothing (``inf``).  The last cycle is settled
only if, besides the consecutive test, every figure's remaining drift is within its limit
(or its jitter, *Jitter*).  A change below :data:`DRIFT_FLOOR` of the limit a turn is
settled without a ratio (round-off).  The bound assumes the dominant mode; two modes of
similar rate or an oscillating one can make two ratios mislead, which more cycles
(``--simulate N``) reveal; the jitter of a sampled cascade whose clocks are not locked to
the crank is taken as its own floor (*Jitter*).  With two cycles (or two whole turns) the
drift is not bounded (:data:`DRIFT_TURNS`), so the last cycle is not judged settled: the
verdict (:attr:`Settling.verdict`) is "drift not bounded", ``settled`` None, and the text
says "settled between the last two turns; drift not bounded (needs 3 turns)" where the
consecutive test passed (:attr:`Settling.consecutive`); a change beyond its limit is "NOT
settled" with two turns as with more.

*Jitter.*  The ac cascade runs on its own clocks (current loop, velocity loop, position
loop), not locked to the crank, so every turn its samples fall at another phase of the
crank's angle and the sampled system's figures differ turn to turn although nothing
drifts.  Each figure's floor ``J`` is measured from the run, at the figure's own extreme
(the most of the last two turns: an earlier turn may still hold the start's transient,
whose slopes are not the clock's), as the most that extreme moves when the clock behind it
shifts by up to one of its periods against the crank (first order in the shift):

- the servo peak: the held torque is sampled by the current loop, so a shift of that grid
  by up to a sample moves its sampled peak by up to its change over one sample beside the
  peak sample, ``J = max |T2_k - T2_k+-1|`` at the peak sample ``k``;
- the output error and the speed fluctuation (states, continuous between the samples, whose
  extremes :func:`turn_range` resolves to O(h^3)): the servo answers an error, the load's
  step above all, at the position loop's next sample, 0 ... one position period ``m``
  samples later (the drive's ``rates_Hz``), so its answer sits up to that period apart in
  crank angle from turn to turn, and the figure's extreme moves by up to its change over
  ``m`` samples beside its largest sample: ``J = max ||e|_k - |e|_k+-m|`` for the output
  error, the two such changes of ``q1'`` at its largest and smallest samples, summed, over
  the mean speed for the speed fluctuation.

It is an estimate of the jitter's size from the run's own slopes, not a proof: checked on
the two ac examples (the press, turns 2 ... 11; the five-bar with a 1FK7034-2AK7 and the
0.37 kW induction motor, turns 2 ... 9), where every turn-to-turn change of every figure
lay within the floor of its two turns: the largest change was 0.025, 0.27 and 0.004 of its
floor on the press (output error, servo peak, speed fluctuation) and 0.90, 0.77 and 0.15 on
the five-bar (README).  A change within ``J`` may be jitter, so each
figure is held to the larger of its limit and ``J`` (:attr:`Settling.held_to`): the
consecutive test allows a change up to it, and where the two last changes are both within
``J`` (and ``J`` is below the geometric bound) the remaining drift is ``J`` itself (either
reading bounds it; the jitter never widens a geometric bound).  A figure held to its
jitter is only resolved to it: the line states each ``J`` beside its limit.

A real transient, a geometric decay whose changes exceed ``J``, is fitted as before and
reads "NOT settled" while its bound is beyond the limit and ``J``; a non-contracting change
beyond ``J`` bounds nothing and reads "NOT settled"; a drift in steps smaller than ``J`` a
turn passes, as it passes the floor, and more cycles reveal it.  The ideal model has no
unlocked clock (``J = 0``); the dc model's servo peak has its own floor (below).  On the
ac press ``J`` is 1.8 ... 2.3 um for the output error (limit 10 um), 2.3 ... 5.1 N m for
the servo peak (limit 1.14 N m: its ringing after the load's step moves that much in one
sample; the peak wanders 112.6 ... 114.6 N m over turns 1 ... 11) and 0.080 ... 0.088 %
for the speed fluctuation (limit 0.044 %).  The verdict "NOT settled" names each test that
failed (:meth:`Settling.failures`).

*The dc model's servo peak.*  The dc servo's torque ``Kt I2`` is a state (the armature
current), continuous at the load's switches, where its slope breaks: the press' peak is
the corner at a load switch, a one-sided limit of :func:`_piece_max`.  After the switch
the current moves on the armature's time constant ``L/R``, two RK4 steps
(:data:`~hymac.simulation.two_input_dc.STEPS_PER_TIME_CONSTANT`), which the parabola
through three samples resolves poorly, and the step grid's place at the switch changes
every turn with the slip.  Both one-sided limits estimate the one value at the switch, so
their difference ``J = |y_left - y_right|`` is the located peak's interpolation bound
(:func:`located_bound`; a peak not at a switch: its change over one recorded step), the
figure's floor as the cascade's jitter is the ac one's.  On the dc press (``dwell_press``,
turns 1 ... 6, measured 2026-12-18) ``J`` is 0.0008 ... 0.105 N m against a limit of
1.16 N m, and 0.0002 ... 0.0125 N m at half the step (``O(h^3)``); the smooth side's
limit, 115.660, 115.590, 115.564, 115.553, 115.549, 115.548 N m, converges with the ratio
0.38 of the output error (and to 1e-5 N m the same at half the step), while the larger
one-sided limit, the printed peak, wandered by up to 0.07 N m a turn (changes of ratio
1.63 and 6.56 at 3 and 6 cycles read "not bounded" before this floor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

__all__ = ["Settling", "settling_of_runs", "crank_turns", "turn_figures", "joined",
           "remaining_drift", "sample_jitter", "located_bound", "TurnFigures", "SETTLE_SHARE",
           "SETTLE_STROKE_SHARE", "DRIFT_FLOOR", "DRIFT_TURNS"]

#: Largest change of a figure from the turn before, as a share of its value, for a settled
#: last cycle. [-]
SETTLE_SHARE = 0.01
#: Crank turns the drift's geometric bound needs (two changes; module docstring, *Drift*):
#: with fewer a last cycle is not judged settled. [-]
DRIFT_TURNS = 3
#: The output error's change from the turn before that counts as settled in any case, as
#: a share of the designed stroke (0.01 mm on a 100 mm stroke). [-]
SETTLE_STROKE_SHARE = 1e-4
#: A figure's change a turn below this share of its limit is settled without a fitted
#: contraction (module docstring, *Drift*). [-]
DRIFT_FLOOR = 1e-3


@dataclass(frozen=True)
class TurnFigures:
    """One crank turn's figures (:func:`turn_figures`).

    Attributes
    ----------
    turn : int
        ``k``: the turn from ``q1_start + 2 pi (k - 1)`` to ``q1_start + 2 pi k``.
    start, end : float
        The instants the crank passes the turn's ends. [s]
    output_error : float
        ``max |u - u_design|`` over the turn. [m]
    servo_peak_torque : float
        ``max |T2|`` over the turn. [N m]
    speed_fluctuation : float
        ``(max - min) q1' / (2 pi / (end - start))``. [-]
    start_speeds : tuple of float
        The cranks' speeds ``(q1', q2')`` at the turn's start. [rad/s]
    servo_peak_jitter : float
        The ac cascade's held servo torque: its largest change over one current-loop
        sample beside the peak sample, the most the peak moves when the sampling grid
        shifts by up to a sample (module docstring, *Jitter*); the dc model's: the located
        peak's interpolation bound (:func:`located_bound`); 0 for the ideal model. [N m]
    output_error_jitter : float
        The ac cascade's ``|u - u_design|``: its largest change over one position-loop
        period beside its largest sample (module docstring, *Jitter*); 0 for the others. [m]
    speed_fluctuation_jitter : float
        The ac cascade's ``q1'``: its largest changes over one position-loop period beside
        its largest and its smallest sample, summed, over the turn's mean speed (module
        docstring, *Jitter*); 0 for the others. [-]
    """

    turn: int
    start: float
    end: float
    output_error: float
    servo_peak_torque: float
    speed_fluctuation: float
    start_speeds: tuple
    servo_peak_jitter: float = 0.0
    output_error_jitter: float = 0.0
    speed_fluctuation_jitter: float = 0.0

    @property
    def figures(self) -> tuple:
        """``(output error [m], servo peak torque [N m], speed fluctuation [-])``."""
        return (self.output_error, self.servo_peak_torque, self.speed_fluctuation)

    @property
    def jitters(self) -> tuple:
        """The figures' sampling jitters, in the order of :attr:`figures` (module
        docstring, *Jitter*)."""
        return (self.output_error_jitter, self.servo_peak_jitter,
                self.speed_fluctuation_jitter)


def joined(runs) -> dict:
    """The records of runs of consecutive cycle counts (ascending), end to end: arrays
    ``t, q1, w1, w2, e`` (``u - u_design``) and ``T2`` [s, rad, rad/s, rad/s, m, N m]
    (module docstring: one trajectory), ``u``, ``u_design`` [m], the constant-speed
    motor's torque ``T1`` [N m], both motor shafts' speeds ``S1 = n1 q1'``, ``S2 = n2 q2'``
    [rad/s] and powers ``P1``, ``P2`` [W], the servo's following error ``fe = q2* - q2``
    [rad] (where every run records its command ``q2_command``), ``switches`` the load's located switch instants
    [s] (none where a model does not locate them) and ``held`` (the ac cascade: its
    current held between its samples, module docstring, *Extremes*) and ``clock`` (its
    position loop's period in samples, *Jitter*; 1 for the other models) and
    ``state_torque`` (the dc model: the servo torque ``Kt I2`` a state, continuous at the
    load's switches, *Jitter*)."""
    import numpy as np

    keys = (("t", "t"), ("q1", "q1"), ("w1", "w1"), ("w2", "w2"), ("T2", "servo_torque"),
            ("T1", "motor_torque"), ("u", "u"), ("u_design", "u_design"))
    out = {k: np.concatenate([np.asarray(getattr(r, a), float) for r in runs])
           for k, a in keys}
    out["e"] = out["u"] - out["u_design"]
    if all(getattr(r, "q2_command", None) is not None for r in runs):
        out["fe"] = np.concatenate([np.asarray(r.q2_command, float) - np.asarray(r.q2, float)
                                    for r in runs])
    n1, n2 = (float(n) for n in getattr(runs[0], "reductions", (1.0, 1.0)))
    out["S1"], out["S2"] = n1 * out["w1"], n2 * out["w2"]
    out["P1"], out["P2"] = out["T1"] * out["S1"], out["T2"] * out["S2"]
    sw = [float(r.t[0]) + float(e["time_s"]) for r in runs
          for e in (getattr(getattr(r, "load_switches", None), "events", None) or ())]
    out["switches"] = np.unique(np.asarray(sw, float))
    out["held"] = getattr(runs[0], "model", "ideal") == "ac"
    out["clock"] = _position_clock(runs[0], out["t"]) if out["held"] else 1
    out["state_torque"] = getattr(runs[0], "model", "ideal") == "dc"
    return out


def _position_clock(run, t) -> int:
    """Samples of the record in one period of the ac cascade's position loop, its slowest
    clock (the drive's ``rates_Hz``: current, velocity, position; module docstring,
    *Jitter*); 1 where the run does not state its rates."""
    import numpy as np

    rates = (getattr(run, "drives", None) or {}).get("servo", {}).get("gains", {}).get(
        "rates_Hz")
    if not rates or len(t) < 2:
        return 1
    return max(1, int(round(1.0 / (float(rates[-1]) * float(np.median(np.diff(t)))))))


def _quadratic(t, y, idx, at: float) -> tuple:
    """The parabola through the samples ``idx`` (three, or fewer: a line, a constant; in
    Newton's form, exact for a constant) at ``at``, and its vertex where that lies between
    ``at`` and the nearest of them: the piece's largest value beyond its end sample, as
    ``(value, instant)``."""
    tt, yy = t[idx], y[idx]
    if len(idx) == 1:
        return float(yy[0]), float(at)
    d01 = (yy[1] - yy[0]) / (tt[1] - tt[0])
    c = 0.0
    if len(idx) == 3:
        c = ((yy[2] - yy[1]) / (tt[2] - tt[1]) - d01) / (tt[2] - tt[0])

    def p(x):
        return yy[0] + d01 * (x - tt[0]) + c * (x - tt[0]) * (x - tt[1])
    out = [(float(p(at)), float(at))]
    near = tt[0] if abs(tt[0] - at) < abs(tt[-1] - at) else tt[-1]
    if c != 0.0:
        v = 0.5 * (tt[0] + tt[1]) - d01 / (2.0 * c)
        if min(at, near) < v < max(at, near):
            out.append((float(p(v)), float(v)))
    return max(out)


def _piece_max(t, y, i0: int, i1: int, t0: float, t1: float) -> tuple:
    """The largest value over ``[t0, t1]`` of a signal smooth there, sampled at ``i0 ...
    i1 - 1`` (all inside): the samples; the vertex of the parabola through the largest
    sample and its neighbours, where it predicts the samples two away to within the second
    difference (a smooth, resolved extreme: not an unlocated jump); and at each end the
    parabola through the three samples nearest it (module docstring, *Extremes*: O(h^3),
    wherever the step grid falls).  Returns ``(value, instant)``."""
    import numpy as np

    if i1 <= i0:
        return -np.inf, float("nan")
    seg = y[i0:i1]
    k = int(np.argmax(seg))
    out = [(float(seg[k]), float(t[i0 + k]))]
    i = i0 + k
    if i0 < i < i1 - 1:
        h0, h1 = t[i] - t[i - 1], t[i + 1] - t[i]
        d0, d1 = (y[i] - y[i - 1]) / h0, (y[i + 1] - y[i]) / h1
        c = (d1 - d0) / (h0 + h1)           # y = y_i + b (t - t_i) + c (t - t_i)^2
        b = d0 + c * h0
        sd = abs(y[i + 1] - 2.0 * y[i] + y[i - 1])
        ok = c < 0.0 and all(abs(y[j] - (y[i] + b * (t[j] - t[i]) + c * (t[j] - t[i]) ** 2))
                             <= sd for j in (i - 2, i + 2) if i0 <= j < i1)
        if ok:
            out.append((float(y[i] - b * b / (4.0 * c)), float(t[i] - b / (2.0 * c))))
    n = min(3, i1 - i0)
    out.append(_quadratic(t, y, np.arange(i0, i0 + n), t0))
    out.append(_quadratic(t, y, np.arange(i1 - n, i1), t1))
    return max(out)


def _largest(rec, y, ta: float, ia: int, tb: float, ib: int) -> tuple:
    """The largest value of ``y`` (a series of the record) over the turn ``[ta, tb]``
    (``t[ia] <= ta < t[ia+1]``, ``t[ib] <= tb < t[ib+1]``): the most of
    :func:`_piece_max` over the pieces between the located load switches (at a switch a
    figure jumps or turns a corner; between them it is smooth), as ``(value, instant)``."""
    import numpy as np

    t = rec["t"]
    sw = rec["switches"]
    cuts = [ta, *sw[(sw > ta) & (sw < tb)], tb]
    first = np.searchsorted(t, cuts, side="right")      # first sample after each cut
    return max(_piece_max(t, y, int(first[k]), int(first[k + 1]), cuts[k], cuts[k + 1])
               for k in range(len(cuts) - 1))


def _crossing(rec, theta: float):
    """The instant the crank passes ``theta`` and the index ``i`` of the sample before it
    (``q1[i] <= theta < q1[i+1]``), on the cubic Hermite interpolant of ``(t, q1, q1')``
    over that step; None where the record does not bracket it."""
    import numpy as np
    from scipy.optimize import brentq

    t, q, w = rec["t"], rec["q1"], rec["w1"]
    above = np.nonzero(q > theta)[0]
    if len(above) == 0 or above[0] == 0:
        return None
    i = int(above[0]) - 1
    h = t[i + 1] - t[i]

    def f(x):                    # Hermite basis on x in [0, 1]
        h00, h10 = 2 * x ** 3 - 3 * x ** 2 + 1, x ** 3 - 2 * x ** 2 + x
        h01, h11 = -2 * x ** 3 + 3 * x ** 2, x ** 3 - x ** 2
        return h00 * q[i] + h10 * h * w[i] + h01 * q[i + 1] + h11 * h * w[i + 1] - theta
    x = 0.0 if f(0.0) == 0.0 else brentq(f, 0.0, 1.0, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return float(t[i] + x * h), i


def _at(rec, key, tau, i):
    """``rec[key]`` at ``tau`` in ``[t_i, t_i+1]``, linearly interpolated."""
    t = rec["t"]
    a = (tau - t[i]) / (t[i + 1] - t[i])
    return float((1.0 - a) * rec[key][i] + a * rec[key][i + 1])


def turn_figures(rec, q1_start: float, turn: int) -> TurnFigures | None:
    """The :class:`TurnFigures` of crank turn ``turn`` in the joined record ``rec``
    (:func:`joined`), or None if the record does not hold the whole turn (module
    docstring)."""
    import numpy as np

    a = _crossing(rec, q1_start + 2.0 * math.pi * (turn - 1))
    b = _crossing(rec, q1_start + 2.0 * math.pi * turn)
    if a is None or b is None:
        return None
    (ta, ia), (tb, ib) = a, b
    r = {k: turn_range(rec, k, a, b) for k in ("e", "T2", "w1")}

    def peak(key):
        (lo, _), (hi, _) = r[key]
        return max(hi, -lo)
    spread = r["w1"][1][0] - r["w1"][0][0]
    mean = 2.0 * math.pi / (tb - ta)
    speeds = (_at(rec, "w1", ta, ia), _at(rec, "w2", ta, ia))
    jitter = (0.0, 0.0, 0.0)
    if rec["held"]:                     # module docstring, *Jitter*
        m = int(rec.get("clock", 1))
        w1 = np.asarray(rec["w1"], float)
        jitter = (sample_jitter(np.abs(rec["T2"]), ia, ib, 1),
                  sample_jitter(np.abs(rec["e"]), ia, ib, m),
                  (sample_jitter(w1, ia, ib, m) + sample_jitter(-w1, ia, ib, m)) / mean)
    elif rec.get("state_torque"):       # the dc current: *Jitter*, the located peak's bound
        (lo, tlo), (hi, thi) = r["T2"]
        jitter = (located_bound(rec, np.abs(rec["T2"]), thi if hi >= -lo else tlo, a, b),
                  0.0, 0.0)
    return TurnFigures(int(turn), ta, tb, peak("e"), peak("T2"), spread / mean, speeds,
                       *jitter)


def sample_jitter(y, ia: int, ib: int, m: int) -> float:
    """The largest change of the series ``y`` over ``m`` samples beside its largest sample
    ``k`` among ``ia + 1 ... ib`` (a turn's samples), ``max |y_k - y_k+-m|`` (module
    docstring, *Jitter*: the most its extreme moves when the clock whose period is ``m``
    samples shifts by up to a period against the crank). [unit of ``y``]"""
    import numpy as np

    y = np.asarray(y, float)
    k = ia + 1 + int(np.argmax(y[ia + 1:ib + 1]))
    return float(max((abs(y[k] - y[j]) for j in (k - m, k + m) if 0 <= j < len(y)),
                     default=0.0))


def located_bound(rec, y, at: float, a, b) -> float:
    """The interpolation bound of the extreme of the series ``y`` (continuous at the load's
    switches: the dc model's ``|T2|``) located at ``at`` in the turn from ``a`` to ``b``
    (:func:`_crossing`'s ``(instant, index)``; module docstring, *Jitter*): at a located
    switch or within one recorded step of one (where :func:`_piece_max` took a one-sided
    limit, or a sample beside it), ``|y_left - y_right|``, the two one-sided limits there
    (the parabolas through the three samples nearest the switch on each side, extrapolated
    to it), which estimate one value; elsewhere (a sample, a vertex) the series' change over
    one recorded step beside its largest sample (:func:`sample_jitter`). [unit of ``y``]"""
    import numpy as np

    (ta, ia), (tb, ib) = a, b
    t, sw = rec["t"], rec["switches"]
    cuts = np.array([ta, *sw[(sw > ta) & (sw < tb)], tb], float)
    step = float(t[ib + 1] - t[ib])                     # the turn's end is bracketed
    near = np.abs(cuts[1:-1] - at)
    if len(near) == 0 or near.min() > step:
        return sample_jitter(y, ia, ib, 1)
    j = int(np.argmin(near)) + 1
    first = np.searchsorted(t, cuts, side="right")      # first sample after each cut
    left = np.arange(max(first[j - 1], first[j] - 3), first[j])
    right = np.arange(first[j], min(first[j] + 3, first[j + 1]))
    if len(left) == 0 or len(right) == 0:
        return sample_jitter(y, ia, ib, 1)
    return abs(_quadratic(t, y, left, cuts[j])[0] - _quadratic(t, y, right, cuts[j])[0])


#: The record's series held between the ac cascade's samples (:func:`turn_range`): the
#: servo's torque, power and ``i_q`` (:mod:`hymac.simulation.two_input_integrals`).
HELD = ("T2", "P2", "iq")


def turn_range(rec, key: str, a, b) -> tuple:
    """``((min, instant), (max, instant))`` of the series ``rec[key]`` of the joined
    record over the turn from ``a`` to ``b`` (:func:`_crossing`'s ``(instant, index)``),
    refined between the load's located switches (module docstring, *Extremes*; [SI unit of
    the series, s]).  The ac cascade's servo current (``held``, the series of :data:`HELD`)
    is monotonic between its samples and continuous at a switch: its sampled extreme over
    the turn, or its value interpolated at the turn's end, is its extreme."""
    import numpy as np

    (ta, ia), (tb, ib) = a, b
    x = np.asarray(rec[key], float)
    t = rec["t"]
    out = []
    for sign in (-1.0, 1.0):
        y = sign * x
        if key in HELD and rec["held"]:
            inside = np.arange(ia + 1, ib + 1)
            k = int(inside[np.argmax(y[inside])])
            cands = [(float(y[k]), float(t[k]))] + [
                (sign * _at(rec, key, tau, j), tau) for tau, j in ((ta, ia), (tb, ib))]
            v, at = max(cands)
        else:
            v, at = _largest(rec, y, ta, ia, tb, ib)
        out.append((sign * v, at))
    return tuple(out)


def crank_turns(run, cycles: int, count: int, q1_start: float, max_cycles: int):
    """The figures of crank turns ``cycles - count + 1 ... cycles`` (:class:`TurnFigures`,
    ascending), from the runs ``run(c)`` of ``c`` cycles (memoised by the caller) joined as
    far as the turns need: earlier runs where the first turn starts before the record, the
    run one cycle longer where the last ends after it (up to ``max_cycles``).  Where that
    is not enough (a crank a turn behind, or ``cycles == max_cycles``), the last ``count``
    complete turns up to ``cycles``; fewer where the record holds fewer.  Returns ``(turns,
    first run, last run)``."""
    lo, hi = max(1, cycles - count + 1), cycles
    while True:
        rec = joined([run(c) for c in range(lo, hi + 1)])
        whole = _crossing(rec, q1_start + 2.0 * math.pi * cycles) is not None
        if not whole and hi < min(cycles + 1, max_cycles):
            hi += 1
            continue
        top = cycles if whole else cycles - 1            # the last turn the record holds
        if lo > 1 and rec["q1"][0] > q1_start + 2.0 * math.pi * (top - count):
            lo -= 1
            continue
        break
    turns = [f for f in (turn_figures(rec, q1_start, k) for k in range(1, top + 1))
             if f is not None]
    return turns[-count:], lo, hi


@dataclass(frozen=True)
class Settling:
    """The last crank turn against the turn before (module docstring).

    Attributes
    ----------
    cycles : int
        Cycles of the run.
    settled : bool or None
        The verdict (:attr:`verdict`): True when every figure's change from the turn before
        is within what it is held to *and* its remaining drift is bounded within it (three
        or more turns compared); False when a test failed (a change, a non-contracting
        change, a drift beyond it, or fewer than two whole turns); None when not decided:
        a run of one cycle (not compared), or two turns whose changes are within the limits
        but whose drift is not bounded (:attr:`consecutive` True; the geometric bound needs
        :data:`DRIFT_TURNS` turns).
    output_error, output_error_before : float
        ``max |u - u_design|`` over the last turn compared and over the one before. [m]
    output_error_limit : float
        The change allowed. [m]
    servo_peak_torque, servo_peak_torque_before : float
        ``max |T2|`` over the two turns. [N m]
    speed_fluctuation, speed_fluctuation_before : float
        ``(max - min) / mean`` of the constant-speed crank's speed over the two turns. [-]
    start_speed_change : tuple of float
        The constant-speed and servo cranks' speeds at the last turn's start less those at
        the start of the turn before (the same crank angle): the state's change over a
        turn. [rad/s]
    earlier : tuple of float or None
        ``(output error [m], servo peak torque [N m], speed fluctuation [-])`` of the turn
        two before the last (None: fewer than three cycles, the drift is not bounded).
    contraction, remaining_drift : tuple of float or None
        Per figure (the order of ``earlier``): ``rho = |d_n| / |d_n-1|`` (NaN below the
        floor) and the bound ``|d_n| rho / (1 - rho)`` on its distance from the periodic
        state (``inf`` for ``rho >= 1``; 0 below :data:`DRIFT_FLOOR`).
    limits : tuple of float or None
        The limits the remaining drifts are held to (the consecutive test's). [m, N m, -]
    phase_slip : float
        The constant-speed crank's angle at the last design period's start less that at the
        period before's, less one turn: its mean speed off the design's. [rad]
    turns : tuple of int
        The crank turns compared, ascending (the last is ``cycles`` unless the crank lags
        past the runs the check may make).
    turn_time : float
        The last turn's duration (the design period less the slip's time). [s]
    note : str
        Why fewer turns than asked were compared ('' otherwise).
    jitter : tuple of float or None
        Per figure (the order of ``earlier``): the ac cascade's sampling jitter, the most of
        the last two turns (module docstring, *Jitter*; 0 for the other models): a change
        within it is allowed by the consecutive test, two within it fit no ratio, and a
        figure is held to the larger of its limit and its jitter; the dc model's servo peak:
        its located peak's interpolation bound. [m, N m, -]
    jitter_basis : str
        What :attr:`jitter` is, as the text names it.
    """

    cycles: int
    settled: bool | None
    output_error: float
    output_error_before: float = float("nan")
    output_error_limit: float = float("nan")
    servo_peak_torque: float = float("nan")
    servo_peak_torque_before: float = float("nan")
    speed_fluctuation: float = float("nan")
    speed_fluctuation_before: float = float("nan")
    start_speed_change: tuple = (float("nan"), float("nan"))
    earlier: tuple | None = None
    contraction: tuple | None = None
    remaining_drift: tuple | None = None
    limits: tuple | None = None
    phase_slip: float = float("nan")
    turns: tuple = ()
    turn_time: float = float("nan")
    note: str = ""
    jitter: tuple | None = None
    jitter_basis: str = "the cascade's sampling jitter"

    @property
    def consecutive(self) -> bool | None:
        """The consecutive test alone (module docstring, *Periodicity*): every figure's
        change from the turn before within what it is held to (:attr:`held_to`); None
        where fewer than two turns were compared."""
        if len(self.turns) < 2:
            return None
        now, before = self._last_two()
        return all(abs(x - xb) <= held for x, xb, held in zip(now, before, self.held_to))

    def _last_two(self) -> tuple:
        """``(last, before)``: the figures of the last turn and of the one before, in the
        order of :attr:`earlier`."""
        return ((self.output_error, self.servo_peak_torque, self.speed_fluctuation),
                (self.output_error_before, self.servo_peak_torque_before,
                 self.speed_fluctuation_before))

    @property
    def verdict(self) -> str:
        """``"settled"`` (the changes within their limits and the drift bounded within
        them), ``"not settled"`` (a test failed), ``"drift not bounded"`` (two turns whose
        changes are within the limits, too few to bound the drift: not decided) or ``"not
        compared"`` (one cycle)."""
        if self.settled is not None:
            return "settled" if self.settled else "not settled"
        return "drift not bounded" if self.consecutive else "not compared"

    @property
    def drift_bounded(self) -> bool:
        """Every figure's remaining drift finite and within the larger of its limit and its
        jitter (module docstring, *Jitter*)."""
        return self.remaining_drift is not None and all(
            r <= held for r, held in zip(self.remaining_drift, self.held_to))

    @property
    def held_to(self) -> tuple:
        """Per figure: the larger of its limit and its sampling jitter, what its change and
        its remaining drift are held to (module docstring, *Jitter*)."""
        limits = self.limits or (self.output_error_limit,
                                 SETTLE_SHARE * self.servo_peak_torque,
                                 SETTLE_SHARE * self.speed_fluctuation)
        return tuple(max(lim, j) for lim, j in zip(limits, self.jitter or (0.0,) * 3))

    def drift_text(self) -> str:
        """The remaining drift's bound per figure, or that it is not bounded."""
        if self.remaining_drift is None:
            return (f"drift not bounded (needs {DRIFT_TURNS} turns: two compared; "
                    f"{DRIFT_TURNS} or more cycles bound the drift beyond)")
        e, t, f = self.remaining_drift
        re, rt, rf = self.contraction

        def one(name, d, r, k, unit, digits=".3g"):
            """A figure's bound, or why there is none: a change that does not contract
            (``rho >= 1``, tested: the figure drifts) bounds nothing; a change below the
            floor needs no ratio."""
            if r != r and d > 0.0:
                return (f"{name} <= {d * k:{digits}} {unit} (changes within "
                        f"{self.jitter_basis})")
            if r != r:
                return f"{name} <= {d * k:{digits}} {unit} (changes below the floor)"
            if d == float("inf"):
                return (f"{name} not bounded (its change does not contract: ratio "
                        f"{r:.3g} >= 1)")
            return f"{name} <= {d * k:{digits}} {unit} (ratio {r:.3g})"
        return (f"remaining drift (geometric, turns {self.turns[0]} ... {self.turns[-1]}): "
                + ", ".join((one("output error", e, re, 1e3, "mm"),
                             one("servo peak torque", t, rt, 1.0, "N m"),
                             one("speed fluctuation", f, rf, 100.0, "%"))))

    def failures(self) -> tuple:
        """Each test the last cycle failed, in words (module docstring, *Periodicity*,
        *Drift*): a figure's change beyond what it is held to (:attr:`held_to`), a change
        that does not contract, a remaining drift beyond what it is held to; empty when
        settled."""
        if self.consecutive is None:
            return ()
        names = (("output error", 1e3, "mm"), ("servo peak torque", 1.0, "N m"),
                 ("speed fluctuation", 100.0, "%"))
        now, before = self._last_two()
        out = [f"the {n}'s change {abs(x - xb) * k:.3g} {u} exceeds {held * k:.3g} {u}"
               for (n, k, u), x, xb, held in zip(names, now, before, self.held_to)
               if not abs(x - xb) <= held]
        if self.remaining_drift is not None:
            for (n, k, u), x, xb, xe, d, r, held, j in zip(
                    names, now, before, self.earlier, self.remaining_drift, self.contraction,
                    self.held_to, self.jitter or (0.0,) * 3):
                if d == float("inf"):
                    floor = (f"; {self.jitter_basis} {j * k:.3g} {u}" if j > 0.0 else "")
                    out.append(f"the {n}'s change does not contract (changes "
                               f"{abs(xb - xe) * k:.3g} then {abs(x - xb) * k:.3g} {u}, ratio "
                               f"{r:.3g} >= 1{floor})")
                elif not d <= held:
                    out.append(f"the {n}'s remaining drift {d * k:.3g} {u} exceeds "
                               f"{held * k:.3g} {u}")
        return tuple(out)

    def text(self) -> str:
        """The verdict in words, with each figure, its change, limit and floor."""
        if self.verdict == "not compared":
            return ("one cycle simulated: its figures are not compared with a turn before "
                    "(simulate 2 or more cycles to know whether it has settled)")
        if len(self.turns) < 2:
            return f"NOT settled: {self.note}"
        last, before = self.turns[-1], self.turns[-2]
        je, jt, jf = self.jitter or (0.0, 0.0, 0.0)

        word = "jitter" if "jitter" in self.jitter_basis else "interpolation bound"

        def jit(j, k, digits=".3g"):
            """The figure's floor beside the limit (module docstring, *Jitter*)."""
            return f", {word} {j * k:{digits}}" if j > 0.0 else ""
        return (f"crank turn {last} against turn {before} (each cut at q1 = q1_start + "
                f"2 pi k, taken at every step): output error "
                f"{self.output_error * 1e3:.4g} mm (before {self.output_error_before * 1e3:.4g},"
                f" change {(self.output_error - self.output_error_before) * 1e3:+.3g} mm, "
                f"limit {self.output_error_limit * 1e3:.3g}{jit(je, 1e3)}), servo peak torque "
                f"{self.servo_peak_torque:.4g} N m (before {self.servo_peak_torque_before:.4g},"
                f" change {self.servo_peak_torque - self.servo_peak_torque_before:+.3g}, "
                f"limit {SETTLE_SHARE * self.servo_peak_torque:.3g}{jit(jt, 1.0)}), speed "
                f"fluctuation {100 * self.speed_fluctuation:.4g} % (before "
                f"{100 * self.speed_fluctuation_before:.4g} %, change "
                f"{100 * (self.speed_fluctuation - self.speed_fluctuation_before):+.3g} %, "
                f"limit {100 * SETTLE_SHARE * self.speed_fluctuation:.3g}{jit(jf, 100.0)})"
                + (f"; each figure held to the larger of its limit and {self.jitter_basis}"
                   if self.jitter and any(self.jitter) else "")
                + "; crank speeds at the turn's "
                f"start changed {self.start_speed_change[0]:+.3g}, "
                f"{self.start_speed_change[1]:+.3g} rad/s; the crank slips "
                f"{self.phase_slip:+.3g} rad a design period (turn {self.turn_time * 1e3:.5g}"
                " ms); " + (f"{self.note}; " if self.note else "")
                + ("" if self.verdict == "drift not bounded" else self.drift_text() + ": ")
                + self._verdict_words())

    def _verdict_words(self) -> str:
        """The verdict closing :meth:`text`: ``settled``, ``NOT settled: <each failure>``
        or, two turns within the limits, that only they were measured (*Drift*)."""
        if self.verdict == "drift not bounded":
            return (f"settled between the last two turns; drift not bounded (needs "
                    f"{DRIFT_TURNS} turns), so not judged settled")
        return "settled" if self.settled else "NOT settled: " + "; ".join(self.failures())

    def warning(self) -> str:
        """The warning of a run whose last cycle is not judged settled."""
        if self.verdict == "not compared":
            return self.text()
        if self.verdict == "drift not bounded":
            return ("the last simulated cycle is not judged settled: its crank turn repeats "
                    "the one before within the limits, but two turns cannot bound the drift "
                    f"beyond (simulate {DRIFT_TURNS} or more cycles): {self.text()}")
        if self.remaining_drift is not None and not self.drift_bounded and any(
                r >= 0.5 for r in self.contraction if r == r):
            return ("the last simulated cycle has not settled: a figure still drifts, its "
                    "change from turn to turn shrinking slowly or not at all (more cycles "
                    f"settle it only if its ratio is well below 1): {self.text()}")
        return ("the last simulated cycle has not settled (its figures are not yet periodic; "
                f"simulate more cycles): {self.text()}")

    def to_dict(self) -> dict:
        """``summary.json``'s ``settling`` (its schema's description)."""
        if self.verdict == "not compared":
            return {"settled": None, "verdict": self.verdict, "cycles_compared": None,
                    "obtained": self.text()}
        if self.consecutive is None:
            return {"settled": False, "verdict": self.verdict,
                    "cycles_compared": list(self.turns), "obtained": self.text()}
        return {"settled": self.settled if self.settled is None else bool(self.settled),
                "verdict": self.verdict, "consecutive_settled": bool(self.consecutive),
                "cycles_compared": list(self.turns[-2:]),
                "basis": "crank turn",
                "output_error_m": {"last": self.output_error, "before": self.output_error_before,
                                   "limit": self.output_error_limit},
                "servo_peak_torque_Nm": {"last": self.servo_peak_torque,
                                         "before": self.servo_peak_torque_before},
                "constant_speed_fluctuation": {"last": self.speed_fluctuation,
                                               "before": self.speed_fluctuation_before},
                "start_speed_change_rad_s": {"constant_speed_crank": self.start_speed_change[0],
                                             "servo_crank": self.start_speed_change[1]},
                "phase_slip_rad": self.phase_slip,
                "turn_time_s": self.turn_time,
                **({} if self.jitter is None else
                   {"output_error_jitter_m": float(self.jitter[0]),
                    "servo_peak_jitter_Nm": float(self.jitter[1]),
                    "constant_speed_fluctuation_jitter": float(self.jitter[2])}),
                "drift": self._drift_dict(),
                "obtained": self.text()}

    def _drift_dict(self):
        if self.remaining_drift is None:
            return None
        names = ("output_error_m", "servo_peak_torque_Nm", "constant_speed_fluctuation")

        def num(x):                     # JSON: inf as None ("bounds nothing")
            return None if x != x or x == float("inf") else float(x)
        return {"cycles_compared": list(self.turns[-3:]),
                "bounded": bool(self.drift_bounded),
                **{n: {"earlier": float(x), "ratio": num(r), "remaining": num(d),
                       "limit": float(lim), "held_to": float(held)}
                   for n, x, r, d, lim, held in zip(names, self.earlier, self.contraction,
                                                    self.remaining_drift, self.limits,
                                                    self.held_to)}}


def remaining_drift(x, xb, xe, limit, jitter: float = 0.0) -> tuple:
    """``(rho, bound)``: a figure's contraction over its last two changes and the bound on
    its distance from the periodic state (module docstring, *Drift*) from its values in the
    last turn ``x``, the one before ``xb`` and the one before that ``xe``; ``limit`` sets
    the floor (:data:`DRIFT_FLOOR`); ``jitter`` the figure's sampling jitter (module
    docstring, *Jitter*): two changes within it bound the figure by it where that is the
    smaller bound (ratio NaN then)."""
    d1, d0 = abs(x - xb), abs(xb - xe)
    if d1 <= DRIFT_FLOOR * limit and d0 <= DRIFT_FLOOR * limit:
        return float("nan"), 0.0
    if d0 == 0.0:
        rho, bound = float("inf"), float("inf")
    else:
        rho = d1 / d0
        bound = d1 * rho / (1.0 - rho) if rho < 1.0 else float("inf")
    if d1 <= jitter and d0 <= jitter and jitter < bound:
        return float("nan"), float(jitter)      # within the sampling jitter: bounded by it
    return rho, bound


def extent(analysis) -> float:
    """The designed stroke [m] (a path: the larger side of its bounding box)."""
    import numpy as np
    path = getattr(analysis, "path", None)
    if path is not None:
        pts = np.asarray(path.points, float)
        return float(max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1])))
    return float(np.ptp(np.asarray(analysis.x, float)))


def settling_of_runs(run, cycles: int, analysis, q1_start: float,
                     max_cycles: int) -> Settling:
    """The :class:`Settling` of a run of ``cycles`` cycles (module docstring): ``run(c)``
    gives the run of ``c`` cycles recorded at every step (memoised: the check calls it
    for ``cycles - 2 ... cycles + 1`` as the turns need); ``q1_start`` the crank's start
    angle [rad]; ``max_cycles`` the longest run allowed."""
    if cycles == 1:
        return Settling(1, None, float(run(1).tracking_error))
    count = DRIFT_TURNS if cycles >= DRIFT_TURNS else 2
    turns, lo, hi = crank_turns(run, cycles, count, q1_start, max_cycles)
    sim, before = run(cycles), run(cycles - 1)
    slip = float(sim.q1[0] - before.q1[0] - 2.0 * math.pi)
    if len(turns) < 2:
        return Settling(int(cycles), False, float(sim.tracking_error), phase_slip=slip,
                        turns=tuple(f.turn for f in turns),
                        note=f"the runs of {lo} ... {hi} cycles hold fewer than two whole "
                             "crank turns (the crank lags the design by a turn or more)")
    note = ("" if turns[-1].turn == cycles else
            f"turn {cycles} ends after the runs the check may make ({hi} cycles): the last "
            "complete turns are compared")
    last, prev = turns[-1], turns[-2]
    (e, t2, f), (eb, t2b, fb) = last.figures, prev.figures
    lim = max(SETTLE_SHARE * e, SETTLE_STROKE_SHARE * extent(analysis))
    limits = (lim, SETTLE_SHARE * t2, SETTLE_SHARE * f)
    dw = (last.start_speeds[0] - prev.start_speeds[0],
          last.start_speeds[1] - prev.start_speeds[1])
    jit = tuple(max(js) for js in zip(last.jitters, prev.jitters))    # *Jitter*
    basis = ("the located peak's interpolation bound" if getattr(sim, "model", None) == "dc"
             else "the cascade's sampling jitter")
    s = Settling(int(cycles), False, e, eb, lim, t2, t2b, f, fb, dw, phase_slip=slip,
                 turns=tuple(x.turn for x in turns), turn_time=last.end - last.start,
                 note=note, jitter=jit, jitter_basis=basis)
    ok = s.consecutive
    s = replace(s, settled=False if not ok else None)
    if len(turns) < DRIFT_TURNS:
        return s                            # the drift not bounded: undecided unless failed
    xe = turns[-3].figures
    fits = [remaining_drift(x, xb, x0, li, j)
            for x, xb, x0, li, j in zip(last.figures, prev.figures, xe, limits, jit)]
    s = replace(s, earlier=xe, contraction=tuple(r for r, _ in fits),
                remaining_drift=tuple(d for _, d in fits), limits=limits)
    return replace(s, settled=bool(ok and s.drift_bounded))
