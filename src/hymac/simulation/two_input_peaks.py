"""The extremes a two-input closed-loop run prints, taken over its last crank turn at every
step (:func:`last_turn_peaks`, called by
:func:`~hymac.simulation.two_input_machine.run_machine`).

A run's report samples (360 a cycle) miss what happens between them: on the ac press the
cascade's ringing after the load step puts the servo's peak torque between them (106.1 N m
at the samples, 113.5 N m at every current-loop sample).  The settling check
(:mod:`hymac.simulation.two_input_settling`) already records the runs at every step and
cuts them into crank turns; the figures printed of the run are those of its last turn
there, so the run's line, ``summary.json``, the report, the figure and the settling
check's "last" give one value for one quantity:

* each extreme (min and max) of the output error ``u - u_design``, both motor shafts'
  torque, speed ``n q'`` and power ``T n q'``, and the constant-speed crank's speed ``q1'``
  over the turn ``q1_start + 2 pi (k - 1) ... q1_start + 2 pi k``, refined between the
  load's located switches (:func:`~hymac.simulation.two_input_settling.turn_range`: the
  samples, the resolved parabola vertex, each piece's one-sided end limits to O(h^3)); the
  ac cascade's servo torque and power as sampled at every current-loop sample (the current
  is monotonic between them);
* the speed fluctuation ``(max - min) q1' / (2 pi / turn's duration)``.

The RMS torques, energies, quadrant shares and the electrical figures are the same turn's
at every step too (:mod:`hymac.simulation.two_input_integrals`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from hymac.results.extremes import Extreme, Range

__all__ = ["TurnPeaks", "last_turn_peaks", "last_turn_record", "EVERY_STEP", "EVERY_SAMPLE", "recorded",
           "recorded_at"]

#: What the last turn is recorded at: the ideal and dc runs at every RK4 step (an adaptive
#: run: every sample of its dense output, :func:`recorded`), the ac run at every
#: current-loop sample (its voltages held between them); the extremes' ``sampling`` names
#: the one it is.
EVERY_STEP = "every RK4 step"
EVERY_SAMPLE = "every current-loop sample"
_DENSE = re.compile(r"every sample of the \w+ solution's dense output")


def recorded(run, held: bool) -> str:
    """What ``run`` (an every-step run of :mod:`hymac.simulation.two_input_machine`) is
    recorded at: :data:`EVERY_SAMPLE` for a ``held`` record (the ac cascade),
    :data:`EVERY_STEP` for RK4, and for an adaptive integrator (``dop853``, ``dopri5``)
    "every sample of the DOP853 solution's dense output" (its steps are not uniform: the
    record is its dense output at the samples)."""
    if held:
        return EVERY_SAMPLE
    name = (getattr(run, "integrator", None) or "rk4").split()[0]
    if name.startswith(("dop853", "dopri5")):
        return f"every sample of the {name.upper()} solution's dense output"
    return EVERY_STEP


def recorded_at(sampling: str | None) -> str | None:
    """:data:`EVERY_STEP`, :data:`EVERY_SAMPLE` or an adaptive run's dense output
    (:func:`recorded`), the one an extreme's ``sampling`` of :func:`last_turn_peaks` names
    (the short form a figure labels it with); None for another sampling (report samples,
    ``"360 points a cycle"``)."""
    if sampling is None:
        return None
    for what in (EVERY_SAMPLE, EVERY_STEP):
        if f" at {what} " in sampling:
            return what
    m = _DENSE.search(sampling)
    return None if m is None else m.group(0)


@dataclass(frozen=True)
class TurnPeaks:
    """The extremes of one crank turn at every step (module docstring).

    Attributes
    ----------
    turn : int
        The crank turn (the run's ``cycles`` unless the crank lags past the runs allowed).
    start, end : float
        The instants the crank passes the turn's ends (the run's clock). [s]
    output_error : Range
        ``u - u_design``. [m]
    servo_torque, motor_torque : Range
        The servo's and the constant-speed motor's torque. [N m]
    servo_speed, motor_speed : Range
        Their shaft speeds ``n2 q2'``, ``n1 q1'``. [rad/s]
    servo_power, motor_power : Range
        Their shaft powers. [W]
    crank_speed : Range
        The constant-speed crank's speed ``q1'``. [rad/s]
    sampling : str
        How the extremes were taken.
    series : dict
        The turn's record at every step as the figure draws it, the servo torque's and the
        crank speed's extremes inserted: ``t`` [s], ``q1`` [rad], ``u``, ``u_design`` [m],
        ``w1`` [rad/s], ``T2`` [N m]; and the dc and ac models' ``electrical`` series by
        their names there (currents [A], voltages [V]), so that every panel of the
        simulation figure spans the same turn.
    """

    turn: int
    start: float
    end: float
    output_error: Range
    servo_torque: Range
    servo_speed: Range
    servo_power: Range
    motor_torque: Range
    motor_speed: Range
    motor_power: Range
    crank_speed: Range
    sampling: str
    series: dict

    @property
    def output_error_max(self) -> float:
        """``max |u - u_design|`` over the turn. [m]"""
        return max(abs(self.output_error.min.value), abs(self.output_error.max.value))

    @property
    def servo_peak_torque(self) -> float:
        """``max |T2|`` over the turn. [N m]"""
        return abs(self.servo_torque.peak.value)

    @property
    def speed_fluctuation(self) -> float:
        """``(max - min) q1' / mean q1'``, the mean ``2 pi / (end - start)``. [-]"""
        mean = 2.0 * math.pi / (self.end - self.start)      # as the settling check's
        return (self.crank_speed.max.value - self.crank_speed.min.value) / mean


#: The record's series of each :class:`TurnPeaks` range.
_SERIES = (("output_error", "e"), ("servo_torque", "T2"), ("servo_speed", "S2"),
           ("servo_power", "P2"), ("motor_torque", "T1"), ("motor_speed", "S1"),
           ("motor_power", "P1"), ("crank_speed", "w1"))


def _inserted(cut: dict, points) -> dict:
    """``cut`` (series on ``cut["t"]``) with ``(key, instant, value)`` points inserted in
    time order, the other series interpolated linearly there."""
    out = {k: np.asarray(v, float) for k, v in cut.items()}
    for key, at, value in points:
        t = out["t"]
        if not t[0] <= at <= t[-1]:
            continue
        i = int(np.searchsorted(t, at))
        row = {k: (value if k == key else float(np.interp(at, t, v)))
               for k, v in out.items()}
        row["t"] = at
        out = {k: np.insert(v, i, row[k]) for k, v in out.items()}
    return out


def _electrical(runs) -> dict:
    """The runs' ``electrical`` series (the dc and ac models': currents, voltages) end to
    end, as :func:`~hymac.simulation.two_input_settling.joined` puts their records; empty
    where a run has none (the ideal model) or a series is not one value a record sample."""
    first = getattr(runs[0], "electrical", None) or {}
    names = [k for k in first
             if all(np.shape((getattr(r, "electrical", None) or {}).get(k)) == np.shape(r.t)
                    for r in runs)]
    return {k: np.concatenate([np.asarray(r.electrical[k], float) for r in runs])
            for k in names}


def last_turn_record(run, cycles: int, q1_start: float, max_cycles: int):
    """The last crank turn of ``run(cycles)`` in the joined every-step record:
    ``(turn, record, a, b, runs)``, ``a`` and ``b`` the ``(instant, index)`` of its ends
    (:func:`~hymac.simulation.two_input_settling._crossing`), ``runs`` the runs joined;
    None where the runs hold no whole turn.  The peaks' and the integrals'
    (:mod:`hymac.simulation.two_input_integrals`) turn."""
    from hymac.simulation.two_input_settling import _crossing, crank_turns, joined

    turns, lo, hi = crank_turns(run, cycles, 1, q1_start, max_cycles)
    if not turns:
        return None
    k = turns[-1].turn
    for first in (lo, 1):               # 1: the first turn starts before the record
        runs = [run(c) for c in range(first, hi + 1)]
        rec = joined(runs)
        a = _crossing(rec, q1_start + 2.0 * math.pi * (k - 1))
        b = _crossing(rec, q1_start + 2.0 * math.pi * k)
        if a is not None and b is not None:
            return int(k), rec, a, b, runs
    return None


def last_turn_peaks(run, cycles: int, q1_start: float, max_cycles: int) -> TurnPeaks | None:
    """The :class:`TurnPeaks` of the last crank turn of ``run(cycles)`` (module docstring):
    ``run(c)`` the run of ``c`` cycles recorded at every step (memoised by the caller, the
    settling check's), ``q1_start`` the crank's start angle [rad], ``max_cycles`` the
    longest run allowed.  None where the runs hold no whole turn."""
    from hymac.simulation.two_input_settling import turn_range

    found = last_turn_record(run, cycles, q1_start, max_cycles)
    if found is None:
        return None
    k, rec, a, b, runs = found
    elec = _electrical(runs)
    rec = {**rec, **elec}
    n = len(run(cycles).t)
    what = recorded(run(cycles), rec["held"])
    sampling = (f"the last crank turn ({k}) at {what} ({n} a cycle), refined between the "
                "load's located switches (parabolas, O(h^3))" +
                ("; the servo torque and power as sampled (the current is monotonic "
                 "between the samples)" if rec["held"] else ""))
    ranges = {}
    for name, key in _SERIES:
        (vlo, tlo), (vhi, thi) = turn_range(rec, key, a, b)
        ranges[name] = Range(Extreme(vlo, tlo, "sampled", sampling=sampling),
                             Extreme(vhi, thi, "sampled", sampling=sampling))
    (ta, ia), (tb, ib) = a, b
    names = ("t", "q1", "u", "u_design", "w1", "T2") + tuple(elec)
    inside = slice(ia + 1, ib + 1)           # the samples in the turn, its ends interpolated
    cut = {k2: np.concatenate(([np.interp(ta, rec["t"], rec[k2])], rec[k2][inside],
                               [np.interp(tb, rec["t"], rec[k2])])) for k2 in names}
    pts = [(key, r.time, r.value) for key, rng in (("T2", ranges["servo_torque"]),
                                                   ("w1", ranges["crank_speed"]))
           for r in (rng.min, rng.max)]
    series = _inserted(cut, sorted(pts, key=lambda p: p[1]))
    return TurnPeaks(int(k), float(ta), float(tb), **ranges, sampling=sampling,
                     series=series)
