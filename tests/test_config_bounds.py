"""The slider-crank and four-bar rigs have the physical bounds of the two-input machine
(:data:`hymac._validate.PHYSICAL_BOUNDS`, one table for both): masses <= 1e5 kg, inertias
<= 1e5 kg m^2, process forces <= 1e9 N, periods <= 100 s, the constant drive's gear ratio
in [1e-3, 1e3]; each refusal names the field as written, its value and the bound with its
reason.  Every example and the shared reference rig still load."""

import importlib.util
import warnings
from pathlib import Path

import pytest

from hymac._validate import (MAX_FORCE, MAX_LINK_INERTIA, MAX_MASS, MAX_PERIOD,
                             MAX_SHAFT_INERTIA, PHYSICAL_BOUNDS)
from hymac.config import load_rig
from hymac.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
RIG = (ROOT / "src/hymac/data/thesis-rig.toml").read_text()
FOUR_BAR = (ROOT / "examples/studies/four-bar-rig.toml").read_text()
#: the shared reference rig (``../shared/reference`` of the main checkout; a worktree lies
#: one folder deeper)
REFERENCE = next((p / "shared/reference/thesis-rig.toml" for p in ROOT.parents[:2]
                  if (p / "shared/reference/thesis-rig.toml").is_file()), None)


def _rig(tmp_path, old, new, text=RIG):
    assert text.count(old) >= 1, old
    p = tmp_path / "rig.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def _refusal(path) -> InputError:
    with pytest.raises(InputError) as info, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        load_rig(path)
    return info.value


def _line(text, key):
    """The first line of ``text`` that sets ``key``, without its comment."""
    line = next(ln for ln in text.splitlines() if ln.split("=")[0].strip() == key)
    return line.split("#")[0].rstrip()


# (the key as the rig writes it, the field, the kind of bound)
SLIDER_CRANK = [("lumped_mass_crank_pin", "slider_crank.lumped_mass_crank_pin", "mass"),
                ("lumped_mass_slider", "slider_crank.lumped_mass_slider", "mass"),
                ("crankshaft_inertia", "slider_crank.crankshaft_inertia", "shaft_inertia"),
                ("annulus_inertia", "differential.annulus_inertia", "shaft_inertia")]


@pytest.mark.parametrize("key, field, kind", SLIDER_CRANK)
def test_a_slider_crank_beyond_any_machine_is_refused_as_written(tmp_path, key, field, kind):
    old = _line(RIG, key)
    high, why = PHYSICAL_BOUNDS[kind]
    unit = "kg" if kind == "mass" else "kg m^2"
    e = _refusal(_rig(tmp_path, old, f'{key} = "1e30 {unit}"'))
    assert (e.field, e.value) == (field, f"1e30 {unit}")
    assert e.constraint == f"must lie in [0, {high:g}] ({why})"
    # the bound itself is a machine
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        load_rig(_rig(tmp_path, old, f"{key} = {high!r}"))


@pytest.mark.parametrize("motor", ["servo_motor", "constant_speed_motor"])
def test_a_motor_inertia_beyond_any_flywheel_is_refused(tmp_path, motor):
    table = RIG.split(f"[{motor}]", 1)[1]
    old = f"[{motor}]" + table.split(_line(table, "inertia"), 1)[0] + _line(table, "inertia")
    e = _refusal(_rig(tmp_path, old, old.replace(_line(table, "inertia"), "inertia = 1e9")))
    assert (e.field, e.value) == (f"{motor}.inertia", 1e9)
    assert f"must lie in [0, {MAX_SHAFT_INERTIA:g}]" in e.constraint


@pytest.mark.parametrize("key, kind", [("J2", "link_inertia"), ("m3", "mass"),
                                       ("J3", "link_inertia"), ("J4", "link_inertia")])
def test_a_four_bar_beyond_any_machine_is_refused(tmp_path, key, kind):
    table = FOUR_BAR.split("[four_bar.links]", 1)[1]
    old = _line(table, key)
    e = _refusal(_rig(tmp_path, "[four_bar.links]" + table.split(old)[0] + old,
                      "[four_bar.links]" + table.split(old)[0] + f"{key} = 2e5", FOUR_BAR))
    assert (e.field, e.value) == (f"four_bar.links.{key}", 2e5)
    assert f"must lie in [0, {PHYSICAL_BOUNDS[kind][0]:g}]" in e.constraint
    assert MAX_LINK_INERTIA == MAX_MASS == 1e5


def test_link_masses_of_the_slider_crank_are_bounded(tmp_path):
    links = ("[slider_crank.links]\nm2 = 1.0\nm3 = 1.0\nm4 = 1e6\nJ2 = 0.01\nJ3 = 0.01\n"
             "r1 = 0.02\nl1 = 0.1\n")
    text = RIG.replace("[differential]", links + "\n[differential]", 1)
    e = _refusal(_rig(tmp_path, "[differential]", "[differential]", text))
    assert (e.field, e.value) == ("slider_crank.links.m4", 1e6)
    assert f"must lie in [0, {MAX_MASS:g}]" in e.constraint


def _with_motion(tmp_path, table: str):
    return _rig(tmp_path, "[motions.rr]", table + "\n[motions.rr]")


def test_a_load_force_beyond_any_press_is_refused(tmp_path):
    knots = "knots = [[0, 0, 0, 0], [0.3, 0.12, 0, 0], [0.6, 0, 0, 0]]\n"
    e = _refusal(_with_motion(tmp_path, "[motions.pressed]\nperiod = 0.6\n" + knots +
                              'load = {position = [0.0, 0.1], force = ["49 N", "1e15 N"]}\n'))
    assert (e.field, e.value) == ("motions.pressed.load.force[1]", "1e15 N")
    assert e.constraint == (f"must lie in [0, {MAX_FORCE:g}] (N: 1 GN, above the largest "
                            "press ever built, 800 MN)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        load_rig(_with_motion(tmp_path, "[motions.pressed]\nperiod = 0.6\n" + knots +
                              'load = {position = [0.0, 0.1], force = ["49 N", "1e6 kN"]}\n'))


def test_a_period_beyond_the_slow_bound_is_refused_and_a_short_one_warned(tmp_path):
    slow = ('[motions.slow]\nperiod = "200 s"\n'
            "knots = [[0, 0, 0, 0], [100, 0.12, 0, 0], [200, 0, 0, 0]]\n")
    e = _refusal(_with_motion(tmp_path, slow))
    assert (e.field, e.value) == ("motions.slow.period", "200 s")
    assert e.constraint.startswith(f"must be <= {MAX_PERIOD:g} s (0.6 cycles a minute")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        load_rig(_with_motion(tmp_path, '[motions.slow]\nperiod = "100 s"\n'
                              "knots = [[0, 0, 0, 0], [50, 0.12, 0, 0], [100, 0, 0, 0]]\n"))
    fast = ('[motions.fast]\nperiod = "5 ms"\n'
            "knots = [[0, 0, 0, 0], [0.0025, 0.12, 0, 0], [0.005, 0, 0, 0]]\n")
    with pytest.warns(Warning, match="outside 10 ms"):
        load_rig(_with_motion(tmp_path, fast))


@pytest.mark.parametrize("value", [1e-4, 2e3])
def test_the_constant_drive_gear_ratio_is_bounded_for_a_rig(tmp_path, value):
    p = _rig(tmp_path, "[differential]", f"[constant_drive]\ngear_ratio = {value}\n\n"
                                         "[differential]")
    e = _refusal(p)
    assert (e.field, e.value) == ("constant_drive.gear_ratio", value)
    assert "must lie in [0.001, 1000]" in e.constraint


def _examples():
    return sorted(p for p in (ROOT / "examples").rglob("*.toml"))


@pytest.mark.parametrize("path", _examples(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_example_still_loads(path):
    text = path.read_text()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if "[study]" in text:
            from hymac.studies.study import load_study
            load_study(path, optimiser="[optimise]" in text)
        elif "[graph]" in text:
            if importlib.util.find_spec("sympy") is None:
                pytest.skip("the bond graph needs the bondgraph extra")
            from hymac.bondgraph.toml_io import load
            load(path)
        elif "[five_bar]" in text or "[seven_link]" in text:
            from hymac.config_two_input import load_two_input
            load_two_input(path)
        else:
            load_rig(path)


def test_the_shared_reference_rig_still_loads():
    if REFERENCE is None:
        pytest.skip("../shared/reference/thesis-rig.toml is not beside this checkout")
    rig = load_rig(REFERENCE)
    assert set(rig.motions) >= {"rr", "rdr", "rrd"}
