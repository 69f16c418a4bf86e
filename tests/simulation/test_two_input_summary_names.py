"""summary.json's ``simulation`` entry of ``hymac two-input``: each drive's
``inertia_kg_m2`` is the inertia the run carried on that motor's shaft (it was null in
every run), and ``currents_A`` names each figure's quantity (the servo's i_q extremes
beside its phase RMS were all ``min``/``max``/``rms``)."""

from pathlib import Path

import pytest

import hymac
from hymac.simulation.two_input_output import CURRENT_KEYS, simulation_summary

jsonschema = pytest.importorskip("jsonschema")

FIVE_BAR = Path(__file__).resolve().parents[2] / "examples" / "five-bar.toml"
SERVO, INDUCTION = "Siemens 1FK7105-2AC7", "EX-IM 1.5 kW 4p (example)"


def _validator():
    from hymac.results.figures import summary_schema
    schema = summary_schema()
    return jsonschema.Draft202012Validator({"$defs": schema["$defs"],
                                            "$ref": "#/$defs/two_input_simulation"})


@pytest.mark.parametrize("drive", ["ideal", "dc"])
def test_the_torque_source_and_dc_runs_carry_the_machine_s_inertias(drive):
    """On the motor shafts: the servo's [servo_drive].inertia (the five-bar's 0.0002
    kg m^2, the inverse block's), the constant-speed motor's [constant_speed_drive].inertia
    (0.0005) with the analysis' flywheel."""
    from hymac.analysis.two_input import analyse_two_input
    machine = hymac.load_machine(FIVE_BAR)
    s = hymac.simulate_machine(machine, "lift", drive=drive, cycles=1, points=64)
    e = simulation_summary(s, "lift-simulation.csv")
    _validator().validate(e)
    fly = analyse_two_input(machine, ["lift"]).motions["lift"].flywheel["inertia_kg_m2"]
    assert e["servo"]["inertia_kg_m2"] == pytest.approx(machine.servo_drive.inertia,
                                                        rel=1e-12)
    assert e["constant_speed_motor"]["inertia_kg_m2"] == pytest.approx(
        machine.constant_speed_drive.inertia + fly, rel=1e-9)
    assert "[servo_drive].inertia" in e["servo"]["inertia_obtained"]
    if drive == "dc":
        assert set(e["currents_A"]["servo"]) == set(CURRENT_KEYS["armature"])
        assert e["currents_A"]["servo"]["armature_max_A"] == \
            s.integrals.currents["servo"]["max"]


def test_the_ac_run_names_its_currents_and_holds_the_catalogue_rotor():
    from hymac.drives.machine_drives import ConstantDrive, ServoDrive
    press = hymac.load_machine()
    s = hymac.simulate_machine(press, "drawing", drive="ac", cycles=1, points=64,
                               servo_drive=ServoDrive("cascade", SERVO),
                               constant_drive=ConstantDrive("induction", "mains", INDUCTION))
    e = simulation_summary(s, "drawing-simulation.csv")
    v = _validator()
    v.validate(e)
    rotor = s.drives["servo"]["rotor_fit"]["rotor_inertia_kg_m2"]
    assert e["servo"]["inertia_kg_m2"] == pytest.approx(press.servo_drive.inertia + rotor,
                                                        rel=1e-12)
    # the constant side: the machine's inertia and flywheel reflected to the induction
    # motor's shaft, plus its rotor: more than the rotor alone, finite
    assert e["constant_speed_motor"]["inertia_kg_m2"] > 0
    cur, ig = e["currents_A"], s.integrals.currents
    assert cur["servo"] == {"iq_min_A": ig["servo"]["min"], "iq_max_A": ig["servo"]["max"],
                            "phase_rms_A": ig["servo"]["rms"]}
    assert set(cur["constant_speed_motor"]) == set(CURRENT_KEYS["induction"])
    # the schema holds the names: the old ones, or a mix of a side's, do not validate
    bad = {**e, "currents_A": {**cur, "servo": {"min": 1.0, "max": 2.0, "rms": 1.0}}}
    assert not v.is_valid(bad)
    bad = {**e, "currents_A": {**cur, "servo": {"phase_rms_A": 1.0}}}
    assert not v.is_valid(bad)
