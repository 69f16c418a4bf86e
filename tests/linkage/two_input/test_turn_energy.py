"""The ac run's heating and bus figures (``energy_per_cycle``, ``heating``) are the last
crank turn's, the turn of the printed peaks and integrals
(:func:`hymac.simulation.two_input_ac_energy.turn_energy`): they converge with the cycles
simulated where the design period's slide along the slipping crank's turn, and the turn's
energies close to the run's own residual."""

import pytest

from hymac.api import analyse_machine, load_machine
from hymac.simulation.two_input_ac import simulate_two_input_ac
from hymac.simulation.two_input_ac_energy import DESIGN_PERIOD
from hymac.simulation.two_input_machine import SETTLE_SHARE, plan_run, run_machine
from hymac.simulation.two_input_output import ENERGY_SPAN, simulation_summary

SERVO, INDUCTION = "Siemens 1FK7105-2AC7", "EX-IM 1.5 kW 4p (example)"
CYCLES = (3, 4, 6)


@pytest.fixture(scope="module")
def press_runs():
    """``{cycles: (run_machine's run, the model's own run)}`` of the bundled ac press."""
    m = load_machine("examples/seven-link-press.toml")
    an = analyse_machine(m, ["dwell_press"]).motions["dwell_press"]
    out = {}
    for c in CYCLES:
        plan = plan_run(m, c, "ac", servo_motor=SERVO, constant_motor=INDUCTION)
        out[c] = (run_machine(m, an, plan),
                  simulate_two_input_ac(m, an, plan.servo_drive, plan.constant_drive,
                                        cycles=c, bus=plan.bus))
    return out


def _figures(sim):
    e = sim.energy_per_cycle
    return {"servo shaft work": e.motors["servo"].mechanical_J,
            "servo electrical": e.motors["servo"].electrical_J,
            "induction electrical": e.motors["constant"].electrical_J,
            "resistor": float(e.separate["servo"].resistor_J),
            "servo winding steady": sim.heating["servo"].history.steady_winding,
            "induction winding steady": sim.heating["constant"].history.steady_winding}


def test_the_turn_s_figures_converge_where_the_period_s_drift(press_runs):
    """At 3, 4 and 6 cycles each per-turn figure changes by less than the settling limit
    (SETTLE_SHARE of its value); the design period's servo shaft work changes by more
    (measured: -144.2 / -141.9 / -132.8 J), so the comparison can fail."""
    turn = {c: _figures(r[0]) for c, r in press_runs.items()}
    period = {c: _figures(r[1]) for c, r in press_runs.items()}
    for k in turn[3]:
        for c in CYCLES[1:]:
            assert abs(turn[c][k] - turn[3][k]) <= SETTLE_SHARE * abs(turn[3][k]), (k, c)
    work = [period[c]["servo shaft work"] for c in CYCLES]
    assert abs(work[2] - work[0]) > SETTLE_SHARE * abs(work[0])


def test_the_turn_s_energies_close(press_runs):
    """Over the turn, the motors' energies in = losses + load work + the stored energies'
    change, to the run's own residual's step-halving bound (the design period's
    ``closure_bound_J``); the turn is the integrals' and the heating's cycle its duration."""
    for c, (sim, _) in press_runs.items():
        e = sim.energy_per_cycle
        assert abs(e.closure_J["separate"]) <= sim.energy["closure_bound_J"], c
        assert e.duration == pytest.approx(sim.integrals.duration, rel=1e-12)
        assert sim.heating["servo"].period == pytest.approx(sim.integrals.duration, rel=1e-12)
        assert e.obtained.startswith(f"the last crank turn ({sim.integrals.turn})")
        assert e.periodic and e.turn_kinetic_change_J == e.kinetic_change_J


def test_the_summary_states_each_span(press_runs):
    """summary.json names the span of the heating and bus figures (the turn) and of the
    energy balance (the design period); the model's direct run keeps its own."""
    sim, direct = press_runs[3]
    s = simulation_summary(sim, "x.csv")
    assert s["energy_per_cycle"]["obtained"] == sim.energy_per_cycle.obtained
    assert s["energy"]["obtained"] == ENERGY_SPAN
    assert f"heating and bus figures (thermal, energy_per_cycle): " \
           f"{sim.energy_per_cycle.obtained}" in s["figures_obtained"]
    assert direct.energy_per_cycle.obtained == DESIGN_PERIOD
