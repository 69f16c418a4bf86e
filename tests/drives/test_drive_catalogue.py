"""Drive catalogues: sources are mandatory, the shipped real catalogue is sourced, CSV
round trip, errors name their field."""

import math

import pytest

from hymac.drives.drive_catalogue import (BUNDLED_SERVO_CATALOGUE, EXAMPLE_CATALOGUE,
                                          load_drive_catalogue, parse_drive_catalogue,
                                          write_drive_catalogue_csv)
from hymac.errors import InputError

SERVO = {"name": "X", "stall_torque": 1.0, "stall_current": 2.0, "rated_speed": "3000 rpm",
         "inertia": "1 kg cm^2", "bus_voltage": 560, "peak_torque": 4.0}


def test_shipped_real_catalogue_names_a_source_for_every_entry():
    cat = load_drive_catalogue(BUNDLED_SERVO_CATALOGUE)
    assert not cat.example and not cat.generated and len(cat) >= 3
    for e in cat.servos + cat.inductions + cat.gearboxes:
        assert e.source.strip() and "example" not in e.source.lower()
    # values as the document states them (Beckhoff AM8000 v2.4, Documented motors)
    e = {s.name: s for s in cat.servos}["Beckhoff AM8012-wCyz"]
    assert e.motor.stall_torque == pytest.approx(0.38)
    assert e.motor.torque_constant == pytest.approx(0.38 / 1.30)
    assert e.motor.inertia == pytest.approx(0.0482e-4)
    assert e.motor.rated_speed == pytest.approx(8000 * math.pi / 30)
    assert e.motor.peak_torque == pytest.approx(5 * 0.38)
    assert any("no rated torque" in a for a in e.assumed)


def test_entry_without_source_is_refused():
    with pytest.raises(InputError) as err:
        parse_drive_catalogue({"servo": [SERVO]})
    assert err.value.field == "servo[0].source"
    with pytest.raises(InputError):
        parse_drive_catalogue({"servo": [dict(SERVO, source="  ")]})
    # an example or a generated catalogue may omit it
    assert len(parse_drive_catalogue({"example": True, "servo": [SERVO]})) == 1
    assert len(parse_drive_catalogue({"generated": True, "servo": [SERVO]})) == 1


def test_example_file_is_labelled_and_complete():
    cat = load_drive_catalogue(EXAMPLE_CATALOGUE)
    assert cat.example
    assert cat.servos and cat.inductions and cat.gearboxes
    for e in cat.servos + cat.inductions + cat.gearboxes:
        assert "(example)" in e.name


def test_csv_round_trip(tmp_path):
    cat = load_drive_catalogue(EXAMPLE_CATALOGUE)
    path = write_drive_catalogue_csv(cat, tmp_path / "c.csv")
    back = load_drive_catalogue(path)
    assert len(back) == len(cat)
    for a, b in zip(cat.servos, back.servos):
        assert a.motor == b.motor.__class__(**{**b.motor.__dict__, "name": a.motor.name})
        assert a.thermal.r_winding_housing == pytest.approx(b.thermal.r_winding_housing)
    for a, b in zip(cat.inductions, back.inductions):
        assert a.motor.breakdown_slip == pytest.approx(b.motor.breakdown_slip, rel=1e-15)
    assert back.gearboxes == cat.gearboxes


@pytest.mark.parametrize("row,field", [
    (dict(SERVO, source="s", colour="red"), "servo[0].colour"),
    (dict(SERVO, source="s", stall_torque="1 furlong"), "servo[0].stall_torque"),
    ({k: v for k, v in SERVO.items() if k != "inertia"} | {"source": "s"}, "servo[0].inertia"),
    (dict(SERVO, source="s", peak_torque=0.5), "servo[0].peak_torque"),
    # a bad value is named as written, never as a field derived from it (torque_constant
    # = stall_torque / stall_current, peak_torque = Kt x peak_current, bus from the mains)
    (dict(SERVO, source="s", stall_torque=-0.5), "servo[0].stall_torque"),
    (dict(SERVO, source="s", stall_current=0.0), "servo[0].stall_current"),
    (dict({k: v for k, v in SERVO.items() if k != "peak_torque"}, source="s",
          peak_current=-1.0), "servo[0].peak_current"),
    (dict({k: v for k, v in SERVO.items() if k != "peak_torque"}, source="s",
          peak_current=0.1), "servo[0].peak_current"),        # below the stall torque
    (dict({k: v for k, v in SERVO.items() if k != "bus_voltage"}, source="s",
          mains_voltage=-400), "servo[0].mains_voltage"),
    (dict(SERVO, source="s", resistance_phase=-1.0), "servo[0].resistance_phase"),
    (dict(SERVO, source="s", inductance_phase="-1 mH"), "servo[0].inductance_phase"),
])
def test_bad_rows_name_their_field(row, field):
    with pytest.raises(InputError) as err:
        parse_drive_catalogue({"servo": [row]})
    assert err.value.field == field


def test_missing_file():
    with pytest.raises(InputError) as err:
        load_drive_catalogue("/no/such/file.toml")
    assert err.value.field == "catalogue"


def test_generated_catalogue_is_labelled_and_sized():
    from hymac.drives.generated import generated_catalogue
    cat = generated_catalogue(200, 20)
    assert cat.generated and len(cat.servos) == 200 and len(cat.gearboxes) == 20
    assert all(e.name.startswith("GEN-") and e.generated for e in cat.servos)
    # the scaling law puts the no-load speed at 1.6 n_N on the 560 V bus
    m = cat.servos[0].motor
    assert m.no_load_speed == pytest.approx(1.6 * m.rated_speed, rel=1e-12)
    with pytest.raises(InputError):
        generated_catalogue(-1, 2)
