"""The motor catalogue: formats, validation, and the bundled example's consistency."""

import pytest

from hymac.drives.catalogue import (Catalogue, load_catalogue, parse_catalogue,
                                    read_catalogue_csv, write_catalogue_csv)
from hymac.errors import InputError
from hymac.units import RPM


def test_bundled_catalogue_holds_the_thesis_motors():
    cat = load_catalogue()
    servo = cat["thesis servo (disc armature)"]
    assert (servo.rated_torque, servo.inertia, servo.torque_constant, servo.resistance) == \
        (3.2, 0.0012, 0.244, 0.460)                                # thesis-rig.toml [servo_motor]
    assert servo.rated_speed == pytest.approx(3000 * RPM)
    cs = cat["thesis constant-speed motor (dc shunt)"]
    assert (cs.emf_constant, cs.resistance, cs.inertia) == (1.146, 1.93, 0.0062)
    assert cs.max_speed == pytest.approx(1500 * RPM)
    assert not servo.illustrative and not cs.illustrative
    others = [m for m in cat.motors if "thesis" not in m.name]
    assert others and all(m.illustrative for m in others)
    torques = [m.rated_torque for m in cat.motors]
    assert min(torques) <= 0.35 and max(torques) >= 20.0


def test_bundled_real_entries_cite_the_thesis_and_say_why_undated():
    """The two non-illustrative motors come from the 1992 thesis (4.3.2), which has no public
    address: the file's header names it and says so, and each entry's source cites 4.3.2
    and marks what it infers (hymac/data/motors-example.toml)."""
    from importlib import resources

    text = resources.files("hymac.data").joinpath("motors-example.toml").read_text()
    header = text.split("title =")[0]
    for phrase in ("Hybrid machine modelling and control", "1992", "no public", "NOT FOUND"):
        assert phrase in header, phrase
    real = [m for m in load_catalogue().motors if not m.illustrative]
    assert len(real) == 2
    for m in real:
        assert "thesis 4.3.2" in m.source and "inferred" in m.source, m.name


def test_bundled_entries_can_reach_their_rated_point():
    # the supply must cover the back-emf and the resistive drop at the rated point
    for m in load_catalogue().motors:
        need = m.emf_constant * m.rated_speed + m.resistance * m.rated_torque / m.torque_constant
        assert m.voltage >= need, m.name
        assert m.peak_torque_limit(0.0, 1.0) == pytest.approx(m.peak_torque), m.name


def test_csv_round_trip(tmp_path):
    cat = load_catalogue()
    path = write_catalogue_csv(cat, tmp_path / "motors.csv")
    back = load_catalogue(path)
    assert back.motors == cat.motors


def test_csv_with_units_in_cells(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text("name,rated_torque,peak_torque,rated_speed,max_speed,inertia,torque_constant,"
                 "emf_constant,resistance,inductance,illustrative\n"
                 "x,1.5 Nm,4,3000 rpm,4000 rpm,2 kg cm^2,0.2,0.2,1.0,2 mH,yes\n")
    m = read_catalogue_csv(p).motors[0]
    assert m.rated_speed == pytest.approx(3000 * RPM) and m.inertia == pytest.approx(2e-4)
    assert m.inductance == pytest.approx(2e-3) and m.illustrative


@pytest.mark.parametrize("change, field", [
    ({"peak_torque": 0.5}, "motor[0].peak_torque"),
    ({"max_speed": 1.0}, "motor[0].max_speed"),
    ({"resistance": -1.0}, "motor[0].resistance"),
    ({"colour": "red"}, "motor[0].colour"),
    ({"rated_speed": "3000 furlongs"}, "motor[0].rated_speed"),
])
def test_bad_entries_name_the_field(change, field):
    row = {"name": "x", "rated_torque": 1.0, "peak_torque": 2.0, "rated_speed": 100.0,
           "max_speed": 150.0, "inertia": 1e-4, "torque_constant": 0.1, "emf_constant": 0.1,
           "resistance": 1.0, "inductance": 1e-3}
    row.update(change)
    with pytest.raises(InputError) as exc:
        parse_catalogue({"motor": [row]})
    assert exc.value.field == field


def test_missing_key_duplicate_name_and_order():
    with pytest.raises(InputError, match="motor\\[0\\].inertia"):
        parse_catalogue({"motor": [{"name": "x", "rated_torque": 1, "peak_torque": 2,
                                    "rated_speed": 1, "max_speed": 1, "torque_constant": 1,
                                    "emf_constant": 1, "resistance": 1, "inductance": 0}]})
    cat = load_catalogue()
    with pytest.raises(InputError, match="used twice"):
        Catalogue(cat.motors[:2] + cat.motors[:1])
    with pytest.raises(InputError, match="price"):
        cat.ordered("price")                       # the thesis motors have no price
    powers = [m.rated_power for m in cat.ordered("rated_power")]
    assert powers == sorted(powers)
    with pytest.raises(InputError, match="no such file"):
        load_catalogue("/nonexistent/motors.toml")


def test_the_example_is_named_so_and_the_old_name_still_reads():
    from hymac.drives.catalogue import BUNDLED_CATALOGUE
    assert BUNDLED_CATALOGUE == "motors-example.toml"
    assert load_catalogue("motors-example.toml").motors == load_catalogue().motors
    with pytest.warns(FutureWarning, match="motors-example.toml"):
        old = load_catalogue("motors.toml")
    assert old.motors == load_catalogue().motors


def test_role_keeps_the_shunt_motor_out_of_the_servo_choice():
    # thesis 1.2.1: field and armature of a shunt motor are in parallel on one supply, so
    # reversing the supply does not reverse the torque: it is no servo
    cat = load_catalogue()
    shunt = cat["thesis constant-speed motor (dc shunt)"]
    assert shunt.role == "constant-speed"
    assert not shunt.may_drive("servo") and shunt.may_drive("constant-speed")
    assert all(m.role == "any" for m in cat.motors if m is not shunt)
    with pytest.raises(InputError) as e:
        parse_catalogue({"motor": [dict(name="x", rated_torque=1, peak_torque=2,
                                        rated_speed=10, max_speed=10, inertia=0,
                                        torque_constant=1, emf_constant=1, resistance=1,
                                        inductance=0, role="flywheel")]})
    assert e.value.field == "motor[0].role"
