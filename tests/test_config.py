"""Loading and validating TOML configurations."""

import copy
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from hymac.config import load_rig, parse_linkage, parse_rig
from hymac.errors import InputError

EXAMPLE = Path(__file__).parents[1] / "examples" / "thesis-rig.toml"


def thesis_data() -> dict:
    return tomllib.loads(resources.files("hymac.data").joinpath("thesis-rig.toml").read_text())


def test_bundled_rig_matches_the_example_and_the_thesis():
    rig = load_rig()
    assert load_rig(EXAMPLE).differential == rig.differential
    assert rig.linkage.crank_radius == 0.060 and rig.linkage.rod_length == 0.20
    assert rig.linkage.stroke == pytest.approx(0.12)
    assert rig.differential.basic_ratio == pytest.approx(828 / 1120)
    assert rig.servo_motor.rated_speed == pytest.approx(3000 * 2 * np.pi / 60)
    assert set(rig.motions) == {"rr", "rdr", "rrd"}
    assert rig.motions["rr"].profile.period == pytest.approx(0.3)
    assert rig.gains["rr"].Kg1 == 171.0 and rig.gains["rdr"].Kv2 == 1.70
    assert rig.test_signal_gains["Kv2"] == [0.10, 0.40, 0.80, 0.90]


def test_units_in_strings_and_knot_units():
    data = thesis_data()
    data["slider_crank"]["crank_radius"] = "60 mm"
    data["motions"]["rr"]["period"] = "300 ms"
    rows = data["motions"]["rr"]["knots"]
    data["motions"]["rr"]["knots"] = [[t * 1e3, x * 1e3, v, a] for t, x, v, a in rows]
    data["motions"]["rr"]["knot_units"] = ["ms", "mm", "m/s", "m/s^2"]
    rig = parse_rig(data)
    assert rig.linkage.crank_radius == pytest.approx(0.06)
    ref = load_rig().motions["rr"].profile
    t = np.linspace(0, 0.3, 50)
    assert np.allclose(rig.motions["rr"].profile.evaluate(t).x, ref.evaluate(t).x, atol=1e-12)


def _broken(path, value):
    data = thesis_data()
    d = data
    for key in path[:-1]:
        d = d[key]
    if value is KeyError:
        del d[path[-1]]
    else:
        d[path[-1]] = value
    return data


@pytest.mark.parametrize("path, value, message", [
    (("slider_crank", "rod_length"), 0.05, "slider_crank.rod_length|rod_length"),
    (("slider_crank", "crank_radius"), -0.06, "crank_radius"),
    (("slider_crank", "lumped_mass_slider"), -1.0, "mass"),
    (("slider_crank", "stroke"), 0.2, "slider_crank.stroke"),
    (("slider_crank", "crank_radius"), KeyError, "slider_crank.crank_radius.*required"),
    (("slider_crank", "crank_radus"), 0.06, "slider_crank.crank_radus.*unknown key"),
    (("differential", "basic_ratio"), 1.0, "differential.basic_ratio"),
    (("differential", "belt_ratio"), "fast", "differential.belt_ratio"),
    (("differential", "annulus_inertia"), -0.029, "differential.annulus_inertia"),
    (("servo_motor", "inertia"), -0.0012, "servo_motor.inertia"),
    (("servo_motor", "resistance"), 0.0, "servo_motor.resistance"),
    (("constant_speed_motor", "torque_constant"), "1.1 furlong", "constant_speed_motor.torque_constant"),
    (("controller", "dac_bits"), 0, "controller.dac_bits"),
    (("gains", "rr", "Kg1"), "lots", "gains.rr.Kg1"),
    (("motions", "rr", "period"), -0.3, "period|motions.rr"),
    (("motions", "rr", "numerical_step"), 1.0, "motions.rr.numerical_step"),
    # 3e11 samples a cycle: refused at once, not a 2 TiB allocation in the analysis
    (("motions", "rr", "numerical_step"), 1e-12, r"motions.rr.numerical_step.*period / 100,000"),
    (("motions", "rr", "knots"), [[0.0, 0.0, 0.0, 34.2]], "motions.rr.knots"),
    (("motions", "rr", "knot_units"), ["ms"], "motions.rr.knot_units"),
])
def test_bad_values_name_the_field(path, value, message):
    with pytest.raises(InputError, match=message):
        parse_rig(_broken(path, value))


def test_knot_out_of_order_names_the_row():
    data = thesis_data()
    data["motions"]["rr"]["knots"][2][0] = 0.1
    with pytest.raises(InputError, match=r"motions\.rr\.knots\[2\]\[0\]"):
        parse_rig(data)


def test_motion_outside_the_stroke_is_refused():
    data = thesis_data()
    data["motions"]["rr"]["knots"][1][1] = 0.13          # beyond the 0.12 m stroke
    with pytest.raises(InputError, match="leaves the stroke"):
        parse_rig(data)


def test_the_linkage_alone_parses_where_the_rig_does_not():
    data = thesis_data()
    data["motions"]["rr"]["knots"][1][1] = 0.13          # the rig is refused, its linkage is not
    assert parse_linkage(data).stroke == pytest.approx(0.12)
    data["slider_crank"]["rod_length"] = "50 mm"
    with pytest.raises(InputError, match="slider_crank.rod_length"):
        parse_linkage(data)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_rig(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[slider_crank\ncrank_radius = 1")
    with pytest.raises(InputError, match="not valid TOML"):
        load_rig(bad)


def test_cam_law_segments_and_septic_knots_from_the_example():
    rig = load_rig(Path(__file__).parents[1] / "examples" / "dwell-cure.toml")
    cam = rig.motions["cam_rdr"].profile
    assert cam.period == pytest.approx(0.6)
    assert cam.position_range() == pytest.approx((0.0, 0.12))
    assert not cam.discontinuities()
    septic = rig.motions["rdr_septic"].profile
    left, right = septic.one_sided(1)
    assert left[3] == pytest.approx(0.0, abs=1e-9)      # zero jerk into the dwell


@pytest.mark.parametrize("segment, message", [
    ({"law": "cycloid", "t0": 0.0, "t1": 0.3, "x0": 0.0, "x1": 0.12}, "segments\\[0\\].law"),
    ({"type": "spline", "t0": 0.0, "t1": 0.3}, "segments\\[0\\].type"),
    ({"type": "dwell", "t0": 0.0, "t1": 0.3}, "segments\\[0\\].x.*required"),
    ({"type": "dwell", "t0": 0.0, "t1": 0.3, "x": 0.0, "speed": 1}, "segments\\[0\\].speed.*unknown"),
])
def test_bad_segments(segment, message):
    data = thesis_data()
    data["motions"] = {"m": {"segments": [segment]}}
    with pytest.raises(InputError, match=message):
        parse_rig(data)


def test_knots_and_segments_together_are_refused():
    data = thesis_data()
    data["motions"]["rr"]["segments"] = [{"type": "dwell", "t0": 0.0, "t1": 0.3, "x": 0.0}]
    with pytest.raises(InputError, match="either knots or segments"):
        parse_rig(data)
