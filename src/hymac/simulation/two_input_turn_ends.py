"""The state rows at a crank turn's ends, cut from a run's recorded rows: the ends of the
energy balance over the last crank turn of the ac run
(:func:`hymac.simulation.two_input_ac_energy.turn_rows`) and of the dc run
(:func:`hymac.simulation.two_input_dc_energy.turn_balance`).

A run records its state rows (positions, speeds, currents and the kernel's cumulative
energy quadratures ``E_k(t) = int_0^t p_k dt`` [J]) at fixed instants; a crank turn's ends
``ta``, ``tb`` (:func:`~hymac.simulation.two_input_peaks.last_turn_record`) lie between
them.  At an end every column of the row, and every stored energy ``S(y)`` (kinetic,
potential, magnetic [J]), is the cubic through the four rows around it (:func:`row_at`;
error ``O(h^4)`` where they are smooth, ``h`` the rows' spacing).  The stored energies are
interpolated as the cumulative ones are, not taken of the interpolated state: the balance
``B = E_in - sum E_loss - S`` holds at every row ``i`` to the run's own residual ``r_i``,
and the cubic's weights ``w_i`` sum to one, so at the end it is ``sum w_i r_i``, the
residual of the rows around it -- the closure over the turn stays the run's quadrature
residual, whatever the interpolation error of a single term.  That error is estimated by
the largest change of a cumulative or stored energy when the stencil moves one row either
way (:func:`turn_ends`' ``spread``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["joined_rows", "row_at", "turn_ends", "turn_span"]


def joined_rows(records, cumulative: slice):
    """``(t, y)``: the rows ``(t, y)`` of runs of consecutive cycle counts end to end, each
    run's record from its last cycle's start to its end.  A run's first row is the state
    at its last cycle's start, the previous run's end (one instant, kept once); its
    cumulative energies (the columns ``cumulative``), counted from that start or from the
    run's, are carried on from the previous run's (for counts from the run's start the
    shift is the previous run's end less this run's row there: zero, the runs repeating
    the same steps)."""
    ts, ys = [], []
    for t, y in records:
        y = np.array(y, float)
        if ys:
            y[:, cumulative] += ys[-1][-1, cumulative] - y[0, cumulative]
            t, y = t[1:], y[1:]
        ts.append(np.asarray(t, float))
        ys.append(y)
    return np.concatenate(ts), np.vstack(ys)


def row_at(t, y, at: float, stored, shift: int = 0):
    """``(row, stored_at)``: the state row at instant ``at`` [s] of the rows ``y`` at the
    instants ``t`` and its stored energies (``stored(row)``, a dict [J]), each column and
    each energy the cubic through the four rows around ``at`` (``shift``: the stencil moved
    by rows; module docstring)."""
    i = int(np.clip(np.searchsorted(t, at) + shift, 2, len(t) - 2))
    idx = np.arange(i - 2, i + 2)
    x = t[idx] - at

    def cubic(v):
        return float(np.polyval(np.polyfit(x, v, 3), 0.0))
    rows = [stored(y[j]) for j in idx]
    row = np.array([cubic(y[idx, j]) for j in range(y.shape[1])])
    return row, {k: cubic(np.array([r[k] for r in rows])) for k in rows[0]}


def turn_ends(t, y, ta: float, tb: float, stored, cumulative: slice):
    """``(ends, spread)``: :func:`row_at` at ``ta`` and ``tb`` (``ends`` two
    ``(row, stored)``) and ``spread`` [J], the largest change of a cumulative energy
    (the columns ``cumulative``) or a stored energy at either end when the stencil moves
    one row either way (the ends' interpolation error's estimate)."""
    ends = [row_at(t, y, at, stored) for at in (ta, tb)]
    spread = 0.0
    for at, (row, st) in zip((ta, tb), ends):
        for shift in (-1, 1):
            r2, s2 = row_at(t, y, at, stored, shift)
            spread = max(spread, float(np.max(np.abs(r2[cumulative] - row[cumulative]))),
                         max(abs(s2[k] - st[k]) for k in st))
    return ends, spread


def turn_span(turn: int, ta: float, tb: float) -> str:
    """The span of a figure over crank turn ``turn`` from ``ta`` to ``tb`` [s] in words
    (the ``obtained`` of the energy figures over it)."""
    return f"the last crank turn ({turn}), {ta:.6g} ... {tb:.6g} s ({(tb - ta) * 1e3:.6g} ms)"
