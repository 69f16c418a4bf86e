"""The dc run's energy balance over its last crank turn, the span of its printed RMS
torques, energies and currents (:mod:`hymac.simulation.two_input_integrals`), called by
:func:`~hymac.simulation.two_input_machine.run_machine`.

The model's own balance (:func:`hymac.simulation.two_input_dc.energy_balance`) is the
design period's, between the kernel's state at the last cycle's start and end.  The dc
kernel carries every energy as a quadrature in its state row (``E_el1, E_el2, E_cu, E_fr,
W_ld, E_mis``, :data:`~hymac.simulation.two_input_dc_kernel.DC_STATE`), and the runs the
turn's figures come from record that row at every RK4 step
(:attr:`~hymac.simulation.two_input.SimulationResult.energy_record`); the turn's ends
``ta``, ``tb`` lie between two steps.  So the balance::

    E_el1 + E_el2 = E_cu + E_fr + W_ld + E_mis + dT + dV + dW_mag + r               [J]

is formed between the rows at ``ta`` and ``tb``, each column and each stored energy the
cubic through the four recorded steps around the end
(:mod:`hymac.simulation.two_input_turn_ends`: the closure ``r`` then is the run's own
residual at the rows around the ends, ``ends_interpolation_J`` the estimate of a single
term's interpolation error).  Its step-halving bound comes from the run at half the step
cut at the same instants: the kernel run as one stretch of ``c 2n`` steps (``c`` the
cycles up to the turn's end, ``n`` the steps a cycle), recording only the steps around
``ta`` and ``tb`` (:func:`~hymac.simulation.two_input_dc.stretch_rows`: the same steps as
the ``c``-cycle run, bit for bit, the kernel's loop seeing the cycle only through the
step's count from the run's start; no change of the kernel).  It takes the steps of the design period's half-step run, which it
replaces (``2n`` a cycle over the run's cycles; one cycle more where the turn ends after
the last design period).

Where the runs hold no turn, or a model keeps no record (a rig's four-bar differential,
:mod:`hymac.simulation.two_input_dc_differential_linkage`), the balance stays the design
period's (:func:`period_bound` bounds it from the half-step run's ends).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from hymac.simulation.two_input_dc import (CUMULATIVE, _run, _stored, dc_balance,
                                           energy_balance, stretch_rows)
from hymac.simulation.two_input_turn_ends import joined_rows, turn_ends, turn_span

__all__ = ["turn_balance", "period_bound", "STENCIL_STEPS"]

#: Steps of the half-step run recorded either side of a turn's end (the cubic's four rows
#: and one more either way). [-]
STENCIL_STEPS = 4


def _runs_of(sim, integrals, run):
    """The cycle counts ``lo ... hi`` whose runs' last cycles hold the turn and the rows
    either side of its ends (one cycle before the turn's start)."""
    period = float(sim.period)
    lo = max(int(integrals.start // period), 1)
    hi = max(int(math.ceil(integrals.end / period)), lo)
    return [run(c) for c in range(lo, hi + 1)], hi


def turn_balance(sim, run, integrals):
    """``sim`` (a dc run) with its ``energy`` the balance over the last crank turn of
    ``integrals`` (:class:`~hymac.simulation.two_input_integrals.TurnIntegrals`) from the
    every-step runs ``run(c)`` holding it, bounded by the half-step run cut at the same
    instants (module docstring); ``energy["obtained"]`` names the turn, as the integrals'
    figures; ``sim`` unchanged where a run keeps no ``energy_record``."""
    runs, hi = _runs_of(sim, integrals, run)
    recs = [getattr(r, "energy_record", None) for r in runs]
    if any(r is None for r in recs):
        return sim
    setup = recs[-1][2]
    ta, tb = float(integrals.start), float(integrals.end)

    def stored(row):
        return _stored(setup, row)
    t, y = joined_rows([r[:2] for r in recs], CUMULATIVE)
    ((ra, sa), (rb, sb)), spread = turn_ends(t, y, ta, tb, stored, CUMULATIVE)
    steps = 2 * int(setup.steps)
    h = float(setup.base.period) / steps
    total = steps * hi
    keep = np.unique(np.concatenate([np.arange(int(at / h) - STENCIL_STEPS,
                                               int(at / h) + STENCIL_STEPS + 2)
                                     for at in (ta, tb)]))
    keep = keep[(keep >= 0) & (keep < total)]
    rows, final = stretch_rows(setup, steps, hi, keep)
    th, yh = np.append(keep * h, hi * float(setup.base.period)), np.vstack([rows, final])
    ((ha, sha), (hb, shb)), _ = turn_ends(th, yh, ta, tb, stored, CUMULATIVE)
    balance = {"obtained": turn_span(integrals.turn, ta, tb),
               **dc_balance((ra, rb, (sa, sb)), (ha, hb, (sha, shb)), tb - ta,
                            int(setup.steps) * hi),
               "ends_interpolation_J": float(spread)}
    return replace(sim, energy=balance)


def period_bound(sim):
    """``sim`` (a dc run made with ``energy_bound=False``) with its design period's balance
    bounded from the half-step run's ends, as the model's own run with ``energy_bound``
    (:func:`~hymac.simulation.two_input_dc.energy_balance`); ``sim`` unchanged without an
    ``energy_record``."""
    rec = getattr(sim, "energy_record", None)
    if rec is None:
        return sim
    _, y, setup = rec
    _, s2, e2, _ = _run(setup, 2 * setup.steps)
    return replace(sim, energy=energy_balance(setup, y[0], y[-1], (s2, e2)))
