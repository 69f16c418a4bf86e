"""The dc-driven differential machine on the two-input route
(hymac.simulation.two_input_dc_differential) is the machine ``hymac simulate`` runs: given
the same command and the same start, the two simulations of the thesis rig -- two codes,
two coordinate sets (crank shares against motor angles), two forms of the equations (the
2x2 mass matrix of the TwoInputLinkage against model.py's closed-form solve) -- agree to
the difference of their commands and their integration errors; the energy balance closes;
the drives are the rig's own."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.cli import main
from hymac.config import load_rig
from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input.differential import differential_machine
from hymac.simulation.cases import motion_setup
from hymac.simulation.two_input_dc_differential import (differential_dc_setup, rig_dc_drives,
                                                        simulate_differential_dc)
from tests.linkage.two_input.helpers import dc_differential_against_simulate

RIG_TOML = Path(__file__).resolve().parents[3] / "src" / "hymac" / "data" / "thesis-rig.toml"


@pytest.fixture(scope="module")
def rig_machine():
    rig = load_rig(RIG_TOML)
    mach = load_two_input(RIG_TOML)
    return rig, mach, analyse_two_input(mach, ["rr", "rdr"], 180).motions


@pytest.mark.parametrize("name, inner", [("rr", 20), ("rdr", 32)])
def test_agrees_with_hymac_simulate_on_the_same_command_and_start(rig_machine, name, inner):
    rig, mach, motions = rig_machine
    a = motions[name]
    # the same RK4 step and sample instants in both; hymac simulate's command a dense
    # table of the two-input command spline (its linear look-up the one difference, c_mis)
    both = dc_differential_against_simulate(rig, mach, a, name, inner)
    two, last, est, c_mis = both.two, both.last, both.est, both.c_mis
    n2 = two.reductions[1]
    # bound: the servo loop follows a command difference c_mis with a gain below 2 (its
    # damped closed loop; measured 0.6 and 0.35), plus both runs' RK4 errors (each about
    # hymac simulate's Richardson estimate: the same step on the same equations)
    bq2 = 2 * c_mis + 2 * est["theta2"] / n2
    dq2, dq1 = float(np.max(both.dq2)), both.dq1
    assert dq2 <= bq2, (dq2, bq2)
    assert dq1 <= bq2 / 10
    # the servo's current, the stiff state (h R2/L2 = 0.38 and 0.48): within ten times
    # hymac simulate's Richardson estimate of its error (measured 4.0 and 1.7 times)
    di2 = np.max(np.abs(last[:, 5] - two.electrical["current2"]))
    assert di2 <= 10 * est["current2"], (di2, est["current2"])
    peak = np.max(np.abs(two.electrical["current2"]))
    # and the comparison is not empty: the servo does move and the currents are tens of A
    assert peak > 5.0 and np.ptp(two.q2) > 0.5


def test_the_drives_are_the_rigs_gains_and_the_energy_balance_closes(rig_machine):
    rig, mach, motions = rig_machine
    for name in ("rr", "rdr"):
        s = simulate_differential_dc(mach, motions[name], cycles=2, samples=90)
        g = rig.gains[name]
        d = s.drives
        assert (d["supply_voltage_V"], d["Kg2_V_rad"], d["Kv2_V_s_rad"]) == (g.Kg1, g.Kg2, g.Kv2)
        assert d["feed_forward"] is False and "hymac simulate" in d["law"]
        assert d["servo_motor"]["resistance_ohm"] == rig.servo_motor.resistance
        assert d["constant_motor"]["emf_constant_V_s_rad"] == rig.constant_speed_motor.emf_constant
        e = s.energy
        assert abs(e["closure_J"]) <= e["closure_bound_J"]
        assert e["closure_bound_J"] < 1e-6 * e["electrical_J"]
        # the servo's Ke != Kt (0.2435, 0.244) is a term the balance needs
        assert abs(e["constant_mismatch_J"]) > 10 * e["closure_bound_J"]
        assert s.model == "dc" and s.tracking_error < 5e-3


def test_a_motion_without_gains_runs_the_designed_drives_with_the_rigs_motors(rig_machine):
    rig, _, _ = rig_machine
    bare = dataclasses.replace(rig, gains={})
    mach = differential_machine(bare)
    a = analyse_two_input(mach, ["rr"], 90).motions["rr"]
    drives, law = rig_dc_drives(mach, a)
    assert drives.feed_forward and "designed" in law
    assert drives.servo_motor == rig.servo_motor
    s = simulate_differential_dc(mach, a, cycles=2, samples=90, energy_bound=False)
    # with the inverse-dynamics feed-forward the output follows its design far closer
    assert s.tracking_error < 1e-3


def test_bad_input_is_refused(rig_machine):
    rig, mach, motions = rig_machine
    with pytest.raises(InputError, match="DifferentialLinkage"):
        from hymac.config_two_input import load_two_input as load
        press = load(None)
        pa = analyse_two_input(press, None, 90)
        differential_dc_setup(press, next(iter(pa.motions.values())))
    with pytest.raises(InputError, match="steps"):
        differential_dc_setup(mach, motions["rr"], steps=10)


def test_cli_runs_the_rigs_dc_drives_and_refuses_another_rigs_motors(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["two-input", str(RIG_TOML), "--motion", "rr", "--no-figures", "--simulate",
                 "2", "--drive", "dc", "--out", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    assert "simulated rr (dc drives" in text and "energy residual" in text
    sim = json.loads((out / "summary.json").read_text())["motions"]["rr"]["simulation"]
    assert sim["model"] == "dc"
    # --drive ac runs (tests/linkage/two_input/test_simulation_ac_differential.py); another
    # rig's dc motors are refused
    assert main(["two-input", str(RIG_TOML), "--motion", "rr", "--no-figures", "--simulate",
                 "1", "--out", str(out), "-q", "--drive", "dc", "--motors", str(RIG_TOML)]) == 2
    assert "differential machine" in capsys.readouterr().err


def test_the_reversed_arrangement_takes_hymac_simulate_s_inferred_voltage(rig_machine):
    rig, _, _ = rig_machine
    mach = differential_machine(rig, "reversed", motions=["rr"])
    a = analyse_two_input(mach, ["rr"], 90).motions["rr"]
    drives, law = rig_dc_drives(mach, a)
    plant = motion_setup(rig, "rr", "reversed", cam=True).plant
    assert drives.supply_voltage == plant.supply_voltage < rig.gains["rr"].Kg1
    assert "reversed: Kg1 = 171 V" in law and "inferred" in law
    s = simulate_differential_dc(mach, a, drives, cycles=1, samples=90)
    assert abs(s.energy["closure_J"]) <= s.energy["closure_bound_J"]
