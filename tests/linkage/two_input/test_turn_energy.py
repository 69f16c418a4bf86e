"""The ac run's heating and bus figures (``energy_per_cycle``, ``heating``) and its energy
balance (``energy``) are the last crank turn's, the turn of the printed peaks and integrals
(:func:`hymac.simulation.two_input_ac_energy.turn_energy`): they converge with the cycles
simulated where the design period's slide along the slipping crank's turn, the turn's
energies close to the run's own residual, bounded by the half-step run cut at the same
turn, and one quantity has one value in the summary."""

import numpy as np
import pytest

from hymac.api import analyse_machine, load_machine
from hymac.simulation.two_input_ac import simulate_two_input_ac
from hymac.simulation.two_input_ac_energy import DESIGN_PERIOD
from hymac.simulation.two_input_machine import SETTLE_SHARE, plan_run, run_machine
from hymac.simulation.two_input_output import AC_SERVO_TORQUE, ENERGY_SPAN, simulation_summary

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
    change, to the run's own residual's step-halving bound (the turn's ``closure_bound_J``);
    the turn is the integrals' and the heating's cycle its duration."""
    for c, (sim, _) in press_runs.items():
        e = sim.energy_per_cycle
        assert abs(e.closure_J["separate"]) <= sim.energy["closure_bound_J"], c
        assert e.duration == pytest.approx(sim.integrals.duration, rel=1e-12)
        assert sim.heating["servo"].period == pytest.approx(sim.integrals.duration, rel=1e-12)
        assert e.obtained.startswith(f"the last crank turn ({sim.integrals.turn})")
        assert e.periodic and e.turn_kinetic_change_J == e.kinetic_change_J


def test_the_summary_states_each_span(press_runs):
    """summary.json names one span, the turn, for the heating and bus figures and the
    energy balance; the model's direct run keeps the design period for both."""
    sim, direct = press_runs[3]
    s = simulation_summary(sim, "x.csv")
    assert s["energy_per_cycle"]["obtained"] == sim.energy_per_cycle.obtained
    assert s["energy"]["obtained"] == sim.energy_per_cycle.obtained
    assert sim.energy_per_cycle.obtained.startswith(f"the last crank turn ({sim.integrals.turn})")
    assert f"heating and bus figures (thermal, energy_per_cycle): " \
           f"{sim.energy_per_cycle.obtained}" in s["figures_obtained"]
    assert f"energy balance (energy): {sim.energy_per_cycle.obtained}" in s["figures_obtained"]
    # the servo's torque of an ac run is the PMSM's electromagnetic one, and says so
    assert AC_SERVO_TORQUE in s["figures_obtained"] and "k_T i_q" in AC_SERVO_TORQUE
    assert direct.energy_per_cycle.obtained == DESIGN_PERIOD == ENERGY_SPAN
    assert simulation_summary(direct, "x.csv")["energy"]["obtained"] == DESIGN_PERIOD


def _round_off(e):
    """Round-off of summing the interval energies (the bus balance's ``mechanical_J``)
    against one difference of two rows (the balance's): 1e-13 of the energy turned over,
    as tests/simulation/test_two_input_ac_energy.py."""
    return 1e-13 * e.turnover_J


def test_one_quantity_one_value(press_runs):
    """The energy balance is over the heating's crank turn: each motor's shaft work is its
    ``mechanical_J`` to round-off, and the span's duration is the turn's.  (Before, the
    balance was the design period's: servo -144.17 J against the turn's -141.43 J at 3
    cycles.)"""
    for c, (sim, _) in press_runs.items():
        e, b = sim.energy_per_cycle, sim.energy
        for side, motor in (("servo", "servo"), ("constant_speed_motor", "constant")):
            assert abs(b["shaft_work_by_motor_J"][side] - e.motors[motor].mechanical_J) \
                <= _round_off(e), (c, side)
            assert abs(b["electrical_by_motor_J"][side] - e.motors[motor].electrical_J
                       + e.motors[motor].stator_J) <= _round_off(e), (c, side)
        assert b["duration_s"] == pytest.approx(sim.integrals.duration, rel=1e-12)
        assert b.get("obtained") == e.obtained, c


def test_the_turn_s_balance_closes_to_its_halving_bound(press_runs):
    """Over the turn, electrical in = copper + iron + load work + mismatch + the changes of
    kinetic, potential and magnetic energy, to the residual's step-halving bound from the
    half-step run cut at the same instants; equivalently the motors' shaft work = load work
    + the change of mechanical energy.  The bound is finite, far below the turnover, and
    holds the bus balance's residual (the same two rows)."""
    for c, (sim, _) in press_runs.items():
        b, e = sim.energy, sim.energy_per_cycle
        assert 0.0 < b["closure_bound_J"] < 1e-8 * b["electrical_J"], c
        assert abs(b["closure_J"]) <= b["closure_bound_J"], c
        rest = sum(b[k] for k in ("copper_J", "iron_J", "friction_J", "load_work_J",
                                  "constant_mismatch_J", "kinetic_change_J",
                                  "potential_change_J", "magnetic_change_J"))
        assert b["electrical_J"] - rest == pytest.approx(b["closure_J"], abs=_round_off(e))
        shaft = sum(b["shaft_work_by_motor_J"].values())
        mech = b["load_work_J"] + b["kinetic_change_J"] + b["potential_change_J"] \
            + b["friction_J"]
        assert abs(shaft - mech) <= b["closure_bound_J"] + _round_off(e), c
        assert abs(e.closure_J["separate"] - b["closure_J"]) <= _round_off(e) \
            + 2e-12 * e.separate["servo"].capacitor_limit_J, c


def test_the_kernel_s_work_is_the_turn_integrals_work(press_runs):
    """Two computations of one quantity over one turn agree: the motors' electromagnetic
    work from the kernel's quadratures (the balance) and from the turn's every-step torque
    x speed integral (``integrals``, not-a-knot cubic between the located switches), to
    the integrals' quadrature bounds, the ends' interpolation estimate and the residual's
    bound."""
    for c, (sim, _) in press_runs.items():
        b, ig = sim.energy, sim.integrals
        for side, d in (("servo", ig.servo), ("constant_speed_motor", ig.motor)):
            tol = (d.energy_motoring_bound + d.energy_regenerating_bound
                   + b["ends_interpolation_J"] + b["closure_bound_J"])
            work = d.energy_motoring - d.energy_regenerating
            assert abs(b["electromagnetic_work_by_motor_J"][side] - work) <= tol, (c, side)


def test_the_half_step_records_are_the_half_step_runs(press_runs):
    """:func:`~hymac.simulation.two_input_ac.halved_records` runs the cycles as one stretch
    of the kernel: its rows of cycles 3 and 4 are, bit for bit, those of the model's own
    3- and 4-cycle runs at twice the RK4 steps a sample (the cascade and the load count the
    steps from the run's start), so the bound's half-step run is the one the design
    period's was, cut at the turn."""
    from hymac.simulation.two_input_ac import halved_records
    _, direct = press_runs[4]
    setup = direct.energy_per_cycle.record[2]
    got = halved_records(setup, 3)
    for (t, y), c in zip(got, (3, 4)):
        own = _model_run(c, substeps=2 * setup.substeps).energy_per_cycle.record
        assert own[2].substeps == 2 * setup.substeps
        assert np.array_equal(t, own[0]) and np.array_equal(y, own[1]), c


def test_without_a_turn_the_period_s_balance_keeps_its_bound(press_runs):
    """Where no crank turn takes the balance (run_machine's fallback,
    :func:`~hymac.simulation.two_input_ac.period_bound`), the design period's balance of a
    run made without its half-step run is bounded from the half-step records: the same
    dict, bit for bit, as the model's own run with ``energy_bound``."""
    from hymac.simulation.two_input_ac import period_bound
    _, direct = press_runs[3]
    bare = _model_run(3)
    assert bare.energy["closure_bound_J"] != bare.energy["closure_bound_J"]      # NaN
    assert period_bound(bare).energy == direct.energy
    assert direct.energy["obtained"] == DESIGN_PERIOD


def _model_run(cycles, **options):
    """The bundled ac press' own run (``simulate_two_input_ac``) without its half-step
    run, ``options`` passed on."""
    m = load_machine("examples/seven-link-press.toml")
    an = analyse_machine(m, ["dwell_press"]).motions["dwell_press"]
    plan = plan_run(m, cycles, "ac", servo_motor=SERVO, constant_motor=INDUCTION)
    return simulate_two_input_ac(m, an, plan.servo_drive, plan.constant_drive, cycles=cycles,
                                 bus=plan.bus, energy_bound=False, **options)
