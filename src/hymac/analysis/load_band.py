"""A process load's band against the designed motion's dwells (:func:`band_findings`, a
finding of :func:`~hymac.analysis.two_input.analyse_motion_two_input`), and the designed
motion and its load on a fine grid of the cycle (:func:`designed`, shared with
:mod:`hymac.simulation.two_input_load_engaged`).

The load (:class:`~hymac.motion.spec.ProcessLoad`) acts on the output inside its band
``[position[0], position[-1]]`` while the output moves on the load's stroke.  A band end at
the height of a dwell is fragile: the design comes to rest exactly at the end, where its
stroke's force stops (``v = 0``); a closed loop that lags it by any amount comes to rest
inside the band, and the part holds the output there with up to the band's force (the
stick of :mod:`hymac.simulation.two_input_load`) through the dwell.  So an end of the band
within :data:`HEIGHT_SHARE` of the stroke of a dwell's height, with a force there, is a
finding before any simulation (the five-bar example's lift: 49 N up to 60 mm, the dwell at
60 mm).  A dwell is a run of at least two cells of the grid (:data:`GRID` a cycle) at rest,
``v == 0``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GRID", "HEIGHT_SHARE", "grid", "designed", "spans", "dwells", "band_findings"]

#: Cells a cycle of the grid (module docstring). [-]
GRID = 20000
#: A band end within this share of the stroke of a dwell's height is at it. [-]
HEIGHT_SHARE = 1e-9


def grid(period: float, n: int = GRID) -> np.ndarray:
    """The cells' mid instants of one cycle, from its start. [s]"""
    return (np.arange(n) + 0.5) * (period / n)


def designed(spec, period: float, n: int = GRID):
    """``(x, v, F)`` of the designed motion at the grid's instants (the profile's clock
    from its first knot). [m, m/s, N]"""
    profile = spec.profile
    t = profile.knot_times[0] + grid(period, n)
    s = profile.evaluate(t, wrap=True)
    force = (np.zeros_like(t) if spec.load is None
             else np.asarray(spec.load(t, s.x, s.v), float))
    return np.asarray(s.x, float), np.asarray(s.v, float), force


def spans(cells: np.ndarray, period: float) -> list:
    """The spans ``(start, end)`` [s] of the grid's ``cells`` that are True, a span running
    across the cycle's end joined into one (its end then beyond the period)."""
    n = len(cells)
    h = period / n
    if not cells.any():
        return []
    if cells.all():
        return [(0.0, period)]
    shift = int(np.argmin(cells))                   # start at a released cell
    e = np.roll(cells, -shift)
    d = np.diff(np.concatenate(([0], e.astype(np.int8), [0])))
    starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]
    return [(((a + shift) % n) * h, ((a + shift) % n) * h + (b - a) * h)
            for a, b in zip(starts, ends)]


def dwells(spec, period: float, n: int = GRID) -> list:
    """The designed motion's dwells as ``(start, end, height)`` [s, s, m]: the runs of at
    least two grid cells at rest (``v == 0``; the profile's clock from its first knot)."""
    x, v, _ = designed(spec, period, n)
    rest = v == 0.0
    h = period / n
    t0 = spec.profile.knot_times[0]
    return [(t0 + a, t0 + b, float(x[min(int(a / h), n - 1)]))
            for a, b in spans(rest, period) if b - a >= 2 * h]


def band_findings(spec) -> list:
    """The analysis' findings on the load band of ``spec`` (a
    :class:`~hymac.motion.spec.MotionSpec`; module docstring): each end of the band at a
    dwell's height with a force there, as text."""
    load = getattr(spec, "load", None)
    if load is None:
        return []
    period = float(spec.profile.period)
    pos, force = np.asarray(load.position, float), np.asarray(load.force, float)
    x = designed(spec, period)[0]
    stroke = float(np.ptp(x)) or 1.0
    out = []
    for a, b, height in dwells(spec, period):
        for k, name in ((0, "starts"), (len(pos) - 1, "ends")):
            if abs(pos[k] - height) <= HEIGHT_SHARE * stroke and force[k] > 0.0:
                out.append(
                    f"load: the load band {name} at x = {pos[k] * 1e3:.6g} mm with "
                    f"{force[k]:.4g} N, the height of the dwell at {a * 1e3:.4g} ... "
                    f"{b * 1e3:.4g} ms: the design rests exactly at the band's end, where "
                    f"its stroke's force stops; a closed loop that lags it by any amount "
                    "rests inside the band and the part holds the output with up to that "
                    "force through the dwell (the simulation warns where it does); end the "
                    "band short of the dwell or ramp its force to zero at the dwell's height")
    return out
