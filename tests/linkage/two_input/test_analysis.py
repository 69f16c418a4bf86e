"""analyse_two_input on the examples: the cycle's energy balance, the comparison of the
hybrid with two servos, the config's errors and the command."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from hymac.cli import main
from hymac.errors import InputError
from hymac.analysis.two_input import analyse_two_input, peak
from hymac.config_two_input import load_two_input, parse_two_input

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def press():
    return analyse_two_input(load_two_input(EXAMPLES / "seven-link-press.toml"))


@pytest.fixture(scope="module")
def lifter():
    return analyse_two_input(load_two_input(EXAMPLES / "five-bar.toml"))


def test_cycle_energy_balance(press, lifter):
    # over one period T and V return to their start, so the crank work per cycle is the
    # process work: sum (tau1 w1 + tau2 w2) dt = -sum F v dt.  Rectangle sums of periodic
    # signals: the kinetic part sum d(T + V)/dt dt vanishes but for the rectangle rule's
    # error on a signal with kinks (jerk steps of the laws): O(h^2) ~ (1/360)^2 ~ 1e-5 of
    # the work (measured 2e-9 ... 5e-6)
    for res in (press, lifter):
        for m in res.motions.values():
            dt = m.t[1] - m.t[0]
            crank = np.sum(m.torques.tau1 * m.motion.w1 + m.torques.tau2 * m.motion.w2) * dt
            process = -np.sum(m.force * m.v) * dt
            peak = np.max(np.abs(m.torques.tau1 * m.motion.w1)) * m.period
            assert crank == pytest.approx(process, abs=1e-4 * abs(process) + 1e-7 * peak)
            # the motors' work: the same plus nothing (their inertia terms are periodic)
            motors = (np.sum(m.hybrid["constant_speed_motor"].power)
                      + np.sum(m.hybrid["servo"].power)) * dt
            assert motors == pytest.approx(crank, abs=1e-3 * peak)


def test_servo_returns_and_drive_ratios(press):
    m = press.motions["dwell_press"]
    cs, sv = m.hybrid["constant_speed_motor"], m.hybrid["servo"]
    np.testing.assert_allclose(cs.speed, 10 * 2 * math.pi / 0.6)       # reduction 10
    np.testing.assert_allclose(sv.speed, 5 * m.motion.w2)                # reduction 5
    np.testing.assert_allclose(sv.torque, 0.004 * 5 * m.motion.a2 + m.torques.tau2 / 5)
    assert m.two_servo["servo_2"] is sv


def test_comparison_and_verdict(press, lifter):
    for res in (press, lifter):
        for m in res.motions.values():
            c = m.comparison()
            h, s = c["hybrid"], c["two_servo"]
            # the motion's peaks (refined), never below the samples'
            p1 = peak(m.two_servo["servo_1"], "power")
            assert p1 >= np.max(np.abs(m.two_servo["servo_1"].power))
            assert s["servo_1"]["peak_power_W"] == p1
            assert s["total"]["installed_peak_power_W"] == pytest.approx(
                h["servo"]["peak_power_W"] + p1)
            assert c["ratio"]["installed_peak_power_W"] < 1.0    # these examples: hybrid wins
            assert m.verdict().startswith("hybrid")
            # flywheel: J = dE / (delta w^2) on the motor shaft
            f = m.flywheel
            assert f["inertia_kg_m2"] == pytest.approx(
                f["energy_fluctuation_J"] / (0.05 * f["motor_speed_rad_s"] ** 2))


def test_gravity_changes_only_the_static_part(press):
    machine = load_two_input(EXAMPLES / "seven-link-press.toml")
    from dataclasses import replace
    loop0 = replace(machine.linkage.loop, gravity=0.0)
    flat = analyse_two_input(replace(machine, linkage=replace(machine.linkage, loop=loop0)),
                             ["dwell_press"])
    a, b = press.motions["dwell_press"], flat.motions["dwell_press"]
    np.testing.assert_allclose(a.motion.q2, b.motion.q2)
    np.testing.assert_allclose(a.torques.inertial2, b.torques.inertial2)
    # the weights do no net work over a cycle
    dt = a.t[1] - a.t[0]
    dg = (a.torques.load1 - b.torques.load1) * a.motion.w1 + \
         (a.torques.load2 - b.torques.load2) * a.motion.w2
    assert abs(np.sum(dg) * dt) < 1e-3 * np.sum(np.abs(dg)) * dt


def _base():
    import tomllib
    return tomllib.loads((EXAMPLES / "five-bar.toml").read_text())


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["five_bar"].update(crank1="-5 mm"), "five_bar.crank1"),
    (lambda d: d["five_bar"].update(colour="red"), "five_bar.colour"),
    (lambda d: d["five_bar"].pop("crank2_start"), "five_bar.crank2_start"),
    (lambda d: d["five_bar"].update(crank1="60 kg"), "five_bar.crank1"),
    (lambda d: d["five_bar"].update(assembly=2), "five_bar.assembly"),
    (lambda d: d["five_bar"]["masses"].update(rod={"mass": 1}), "five_bar.masses.rod"),
    (lambda d: d["five_bar"]["masses"]["crank1"].update(centre=1.5),
     "five_bar.masses.crank1.centre"),
    (lambda d: d.update(seven_link={}), "linkage"),
    (lambda d: d["servo_drive"].update(reduction=0), "servo_drive.reduction"),
    (lambda d: d["five_bar"].update(ground="2 m"), "five_bar.coupler1 + five_bar.coupler2"),
])
def test_config_errors_name_the_field(edit, field):
    d = _base()
    edit(d)
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert e.value.field == field


def test_points_limit():
    m = load_two_input(EXAMPLES / "five-bar.toml")
    for bad in (8, 10 ** 6, 3.5, True):
        with pytest.raises(InputError):
            analyse_two_input(m, points=bad)


def test_command(tmp_path, capsys):
    out = tmp_path / "fb"
    assert main(["two-input", str(EXAMPLES / "five-bar.toml"), "--out", str(out), "-q",
                 "--points", "120", "--frames", "2"]) == 0
    text = capsys.readouterr().out
    assert "installed servo peak power" in text and "verdict: hybrid" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["motions"]["lift"]["points"] == 120
    for f in ("lift.csv", "lift-positions.png", "lift-torques.png", "lift-animation.gif"):
        assert (out / f).stat().st_size > 100
    assert main(["two-input", str(tmp_path / "missing.toml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_bundled_default_is_the_press_example():
    from hymac.cli.two_input import _load
    assert _load(None).linkage == load_two_input(EXAMPLES / "seven-link-press.toml").linkage
