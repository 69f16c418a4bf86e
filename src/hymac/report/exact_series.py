"""The curves a figure draws of a drive quantity, with the motion's exact points in them.

A figure plotted from the samples alone does not reach a peak that falls between two
samples or at a knot: the one-sided limits of a quantity that jumps there are the
extremes the table prints (:mod:`hymac.analysis.two_input_exact`), the samples one step
either side of them are not.  :func:`exact_series` returns the samples with those points
inserted in time order, so that the line drawn passes through every extreme the table
prints and the maximum of the drawn data is the table's peak:

* every **extreme** (min and max) that is the motion's (``"exact"``, or ``"bounded"``
  inside a passage fit's core: its value, the bound drawn beside it) at its time; a
  one-sided limit (``side``) just before (``"left"``) or just after (``"right"``) the
  other side's value at that time;
* both **one-sided limits** of every jump (:class:`~hymac.results.extremes.Jump`) at its
  time, left before right: the line steps there vertically, as the motion does; a sample
  at the knot itself (one side's value, or neither's) is left out;
* the **cycle's end** ``t0 + T``: the left limit of a jump or an extreme at ``t0`` (the
  limit from the end of the cycle), else, for a cycle that repeats, the first sample's
  value.

:func:`peak_point` is where a figure marks the peak (:attr:`Range.peak`) and the other
side's limit when the peak is one-sided.  Importable without matplotlib.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["exact_series", "PeakPoint", "peak_point", "SHOWN"]

#: The kinds of extreme inserted into a curve (a ``"sampled"`` extreme is a sample).
SHOWN = ("exact", "bounded")
_ORDER = {"left": 0, None: 1, "right": 2}


def _at_start(time, t0, period) -> bool:
    return abs(time - t0) <= 1e-9 * period or abs(time - t0 - period) <= 1e-9 * period


def _placed(time, side, t0, period) -> float:
    """The time a point is drawn at: a limit from the left at the cycle's start is the
    limit at the cycle's end, drawn there; a limit from the right at the end (or a value
    there) at the start."""
    if _at_start(time, t0, period):
        return t0 + period if side == "left" else t0
    return float(time)


def exact_series(t, values, rng=None, jumps=(), closed: bool = True):
    """The samples with the motion's extremes and jumps inserted (module docstring).

    Parameters
    ----------
    t : array_like
        Sample times, one period from ``t[0]`` equally spaced, the end excluded. [s]
    values : array_like
        The quantity at ``t``. [SI unit]
    rng : Range or None
        The quantity's extremes.
    jumps : sequence of Jump
        The quantity's jumps (one-sided limits at a time).
    closed : bool
        Whether the cycle repeats: the curve is then closed at ``t0 + T`` with the first
        sample's value (where no limit at the end is drawn there).

    Returns
    -------
    (ndarray, ndarray)
        Times [s] and values [SI unit], in time order (left limits before right ones).
    """
    t = np.asarray(t, float)
    y = np.asarray(values, float)
    n = t.size
    t0 = float(t[0])
    period = float(t[1] - t[0]) * n if n > 1 else 1.0
    tol = 1e-9 * period
    extra = []                           # (time, order, value)
    for j in jumps:
        if _at_start(j.time, t0, period):
            extra += [(t0, 2, float(j.right)), (t0 + period, 0, float(j.left))]
        else:
            extra += [(float(j.time), 0, float(j.left)), (float(j.time), 2, float(j.right))]
    if rng is not None:
        for e in (rng.min, rng.max):
            if e.obtained in SHOWN:
                time = _placed(e.time, e.side, t0, period)
                near = [x[0] for x in extra if abs(x[0] - time) <= tol]
                extra.append((near[0] if near else time, _ORDER[e.side], float(e.value)))
    et = np.array([x[0] for x in extra], float)
    eo = np.array([x[1] for x in extra], int)
    ev = np.array([x[2] for x in extra], float)
    sided = et[eo != 1]
    keep = np.ones(n, bool)
    if sided.size:                                   # a sample at a knot: neither side's
        keep = np.all(np.abs(t[:, None] - sided[None, :]) > tol, axis=1)
    tt = np.concatenate([t[keep], et])
    oo = np.concatenate([np.ones(int(keep.sum()), int), eo])
    yy = np.concatenate([y[keep], ev])
    if closed and not np.any(np.abs(et - t0 - period) <= tol):
        tt, oo, yy = np.append(tt, t0 + period), np.append(oo, 1), np.append(yy, y[0])
    order = np.lexsort((oo, tt))
    tt, oo, yy = tt[order], oo[order], yy[order]
    # one point per (time, side): the extremes repeat a jump's limits
    same = (np.diff(tt) <= tol) & (oo[1:] == oo[:-1]) & (oo[1:] != 1)
    keep = np.append(True, ~same)
    return tt[keep], yy[keep]


@dataclass(frozen=True)
class PeakPoint:
    """Where a figure marks a quantity's peak.

    Attributes
    ----------
    time, value : float
        The peak's time as drawn (a left limit at the cycle's start at its end) and
        value. [s, SI unit]
    obtained : str
        The extreme's kind (:data:`hymac.results.extremes.OBTAINED`).
    side : str or None
        ``"left"`` or ``"right"`` for a one-sided limit.
    other : float or None
        The other side's limit at the same time (a jump), drawn as an open marker.
    other_time : float or None
        Where that limit is drawn. [s]
    bound : float or None
        A ``"bounded"`` peak's bound. [SI unit]
    end : str
        ``"max"`` or ``"min"``: which end of the range the peak is.
    sampling : str or None
        A ``"sampled"`` peak's sampling (:attr:`hymac.results.extremes.Extreme.sampling`).
    """

    time: float
    value: float
    obtained: str
    side: str | None = None
    other: float | None = None
    other_time: float | None = None
    bound: float | None = None
    end: str = "max"
    sampling: str | None = None


def peak_point(t, rng, jumps=()) -> PeakPoint | None:
    """The peak of ``rng`` (:attr:`~hymac.results.extremes.Range.peak`) placed as
    :func:`exact_series` draws it, with the other side's limit of a jump at its time."""
    if rng is None:
        return None
    t = np.asarray(t, float)
    t0 = float(t[0])
    period = float(t[1] - t[0]) * t.size if t.size > 1 else 1.0
    e = rng.peak
    time = _placed(e.time, e.side, t0, period)
    other = other_time = None
    if e.side is not None:
        for j in jumps:
            same = (_at_start(j.time, t0, period) and _at_start(e.time, t0, period)) or \
                abs(j.time - e.time) <= 1e-9 * period
            if same:
                other = float(j.right if e.side == "left" else j.left)
                other_time = _placed(j.time, "right" if e.side == "left" else "left", t0,
                                     period)
                break
    return PeakPoint(float(time), float(e.value), e.obtained, e.side, other, other_time,
                     getattr(e, "bound", None), "max" if e is rng.max else "min",
                     getattr(e, "sampling", None))
