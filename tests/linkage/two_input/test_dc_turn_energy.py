"""The dc run's energy balance (``energy``) is over its last crank turn, the span of its
RMS torques and energies (:func:`hymac.simulation.two_input_dc_energy.turn_balance`): cut
from the every-step runs' rows at the turn's ends, bounded by the half-step run cut at the
same instants (the kernel run as one stretch), and one quantity has one value in the
summary."""

from dataclasses import replace

import numpy as np
import pytest

from hymac.api import analyse_machine, load_machine
from hymac.simulation.two_input_dc import (_run, design_dc_drives, simulate_two_input_dc,
                                           stretch_rows)
from hymac.simulation.two_input_dc_energy import period_bound
from hymac.simulation.two_input_machine import plan_run, run_machine
from hymac.simulation.two_input_output import ENERGY_SPAN, simulation_summary

from .helpers import EXAMPLES

PRESS = EXAMPLES / "seven-link-press.toml"


@pytest.fixture(scope="module")
def press():
    """``(run_machine's dc run, the model's own run with its bound, one without)`` of the
    bundled press at 3 cycles."""
    m = load_machine(PRESS)
    an = analyse_machine(m, ["dwell_press"]).motions["dwell_press"]
    drives = design_dc_drives(m, an)
    return (run_machine(m, an, plan_run(m, 3, "dc")),
            simulate_two_input_dc(m, an, drives, cycles=3),
            simulate_two_input_dc(m, an, drives, cycles=3, energy_bound=False))


def _electromagnetic(b):
    """Both motors' electromagnetic work ``int Kt I w dt`` from the balance: the terminals'
    energy less copper loss, the Ke/Kt mismatch and the magnetic energy's change
    (E2, E3 of :mod:`hymac.simulation.two_input_dc` times ``I``). [J]"""
    return b["electrical_J"] - b["copper_J"] - b["constant_mismatch_J"] \
        - b["magnetic_change_J"]


def test_the_balance_is_the_turn_s(press):
    """The balance's span is the integrals' turn, named as the ac run's is."""
    sim, own, _ = press
    b, ig = sim.energy, sim.integrals
    assert b["obtained"].startswith(f"the last crank turn ({ig.turn}), ")
    assert b["duration_s"] == pytest.approx(ig.duration, rel=1e-12)
    assert own.energy.get("obtained") is None and own.energy["duration_s"] == own.period
    s = simulation_summary(sim, "x.csv")
    assert s["energy"]["obtained"] == b["obtained"]
    assert f"energy balance (energy): {b['obtained']}" in s["figures_obtained"]
    assert simulation_summary(own, "x.csv")["energy"]["obtained"] == ENERGY_SPAN


def test_the_turn_s_balance_closes_to_its_halving_bound(press):
    """Over the turn the terminals' energy = copper + friction + load work + mismatch + the
    stored energies' change, to the residual's step-halving bound (finite, far below the
    energy turned over); the load's work over the turn is the band's whole work (the
    turn holds one stroke)."""
    sim, own, _ = press
    b = sim.energy
    assert 0.0 < b["closure_bound_J"] < 1e-7 * b["electrical_J"]
    assert abs(b["closure_J"]) <= b["closure_bound_J"]
    assert b["load_work_J"] == pytest.approx(own.energy["load_work_J"], rel=1e-9)


def test_the_motors_work_is_the_turn_integrals_work(press):
    """Two computations of one quantity over one turn agree: both motors' electromagnetic
    work from the kernel's quadratures (the balance) and from the turn's every-step torque
    x speed integrals (``integrals``), to the integrals' quadrature bounds, the ends'
    interpolation estimate (four terms, two ends) and the residual's bound.  The design
    period's balance (the model's own) misses it by 0.3 J, beyond that tolerance: the
    test fails on a balance over another span."""
    sim, own, _ = press
    b, ig = sim.energy, sim.integrals
    work = sum(d.energy_motoring - d.energy_regenerating for d in (ig.servo, ig.motor))
    tol = sum(d.energy_motoring_bound + d.energy_regenerating_bound
              for d in (ig.servo, ig.motor)) + 8 * b["ends_interpolation_J"] \
        + b["closure_bound_J"]
    assert abs(_electromagnetic(b) - work) <= tol
    assert abs(_electromagnetic(own.energy) - work) > 10 * tol


def test_the_half_step_stretch_is_the_half_step_run(press):
    """:func:`~hymac.simulation.two_input_dc.stretch_rows` runs the cycles as one stretch of
    the kernel: its rows of cycle 3 and its end are, bit for bit, those of the model's
    3-cycle run at twice the steps, so the bound's half-step run is the one the design
    period's was, cut at the turn."""
    _, own, _ = press
    setup = own.energy_record[2]
    n = 2 * setup.steps
    rows, final = stretch_rows(setup, n, 3, np.arange(2 * n, 3 * n))
    halved = replace(setup, keep=np.arange(n, dtype=np.int64), steps=n,
                     h=setup.base.period / n)
    out, _, end, _ = _run(halved)
    assert np.array_equal(rows, out) and np.array_equal(final, end)


def test_without_a_turn_the_period_s_balance_keeps_its_bound(press):
    """Where no crank turn takes the balance (run_machine's fallback), the design period's
    balance of a run made without its half-step run is bounded from the half-step run's
    ends: the same dict, bit for bit, as the model's own run with ``energy_bound``."""
    _, own, bare = press
    assert bare.energy["closure_bound_J"] != bare.energy["closure_bound_J"]      # NaN
    assert period_bound(bare).energy == own.energy
