"""One quantity, one value in the two-input ac run's outputs
(:mod:`hymac.simulation.two_input_ac`, :mod:`hymac.simulation.two_input_ac_energy`):
the servo's rotor fit takes the printed peak, the shaft work is one value under its two
keys (the electromagnetic work beside it differs by the iron loss), and the periodicity
check compares the kinetic energy one crank turn apart, as the settling check does."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.cli import main
from hymac.config_two_input import parse_two_input
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.io import read_bundled_toml
from hymac.simulation.drive_energy import PERIODIC_SHARE
from hymac.simulation.two_input_ac import simulate_two_input_ac
from hymac.simulation.two_input_ac_energy import turn_kinetic_change

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
SERVO, INDUCTION = "Siemens 1FK7105-2AC7", "EX-IM 1.5 kW 4p (example)"


@pytest.fixture(scope="module")
def press_ac(tmp_path_factory):
    """``hymac two-input`` on the bundled press with the ac drives, 3 cycles: the folder
    and its summary's simulation entry."""
    out = tmp_path_factory.mktemp("press-ac") / "out"
    assert main(["two-input", str(EXAMPLES / "seven-link-press.toml"), "--motion",
                 "dwell_press", "--simulate", "3", "--drive", "ac", "--servo-motor", SERVO,
                 "--constant-motor", INDUCTION, "--no-figures", "--frames", "0", "--out",
                 str(out), "-q"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    return out, summary, summary["motions"]["dwell_press"]["simulation"]


def test_the_rotor_fit_takes_the_printed_peak(press_ac, validator):
    # before: the 360 samples' 105.75 N m (the CSV's minimum) against the printed 114.06
    out, summary, sim = press_ac
    validator.validate(summary)
    fit = sim["drives"]["servo"]["rotor_fit"]
    torque = sim["servo"]["torque_Nm"]
    printed = max(abs(torque["min"]), abs(torque["max"]))
    assert fit["servo_torque_peak_Nm"] == printed == sim["settling"]["servo_peak_torque_Nm"][
        "last"]
    assert fit["rotor_torque_share"] == fit["rotor_torque_peak_Nm"] / printed
    import csv
    with open(out / "dwell_press-simulation.csv") as f:
        sampled = max(abs(float(r["servo_torque_Nm"])) for r in csv.DictReader(f))
    assert printed > sampled + 5.0                  # measured 114.06 against 105.75
    # the rotor's torque at every current-loop sample of the turn, J_R n2 q2'': at least
    # the 360 samples' (they are among them to a sample's shift); measured 73.0 N m
    # against 36.0 N m at the samples, which missed the cascade's ringing
    assert fit["rotor_torque_peak_Nm"] > 0.0
    # the warning states the fit's own numbers, once
    said = [w for w in sim.get("warnings", []) if "mismatched" in w]
    over = fit["rotor_torque_share"] > fit["rotor_share_limit"]
    assert len(said) == int(over)
    if over:
        assert f"{fit['servo_torque_peak_Nm']:.3g} N m" in said[0]


def test_the_shaft_work_is_one_value_and_the_electromagnetic_work_differs_by_iron(press,
                                                                                  press_ac):
    # before: energy.shaft_work_by_motor_J.servo -134.17 J (the electromagnetic work)
    # against energy_per_cycle.motors.servo.mechanical_J -144.17 J: the iron loss, 10.00 J.
    # Over one span: the model's own run (both the design period's) and run_machine's
    # summary (both the last crank turn's, test_turn_energy.py)
    _, _, summary = press_ac
    assert summary["energy"]["obtained"] == summary["energy_per_cycle"]["obtained"]
    assert summary["energy"]["obtained"].startswith("the last crank turn")
    run = _run(press, 3)
    sim = {"energy": run.energy, "energy_per_cycle": run.energy_per_cycle.to_dict()}
    e, bus = sim["energy"], sim["energy_per_cycle"]
    shaft, em = e["shaft_work_by_motor_J"], e["electromagnetic_work_by_motor_J"]
    for side, motor in (("servo", "servo"), ("constant_speed_motor", "constant")):
        mech = bus["motors"][motor]["mechanical_J"]
        # the same quadratures, summed in another order: round-off of the cumulative sums
        tol = 1e-12 * (abs(e["electrical_J"]) + bus["turnover_J"])
        assert shaft[side] == pytest.approx(mech, abs=tol)
    assert em["servo"] - shaft["servo"] == pytest.approx(e["iron_J"], abs=1e-12 * abs(
        e["electrical_J"]))
    assert e["iron_J"] > 1.0                      # measured 10.00 J: the identity is tested
    # the induction motor's model has no iron drag: its two works are one
    assert em["constant_speed_motor"] == shaft["constant_speed_motor"]


@pytest.fixture(scope="module")
def press():
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    mach = parse_two_input(data)
    return mach, analyse_two_input(mach, ["dwell_press"], 360).motions["dwell_press"]


def _run(press, cycles):
    mach, a = press
    return simulate_two_input_ac(mach, a, ServoDrive("cascade", SERVO),
                                 ConstantDrive("induction", "mains", INDUCTION),
                                 cycles=cycles, energy_bound=False)


def test_periodicity_is_judged_one_crank_turn_apart(press):
    """The induction motor's slip moves the crank 0.196 rad a design period ahead, so the
    kinetic energy at a period's ends differs even in the periodic state (6 cycles: 17.5 J
    against 691 J turned over, and the run warned "not yet periodic"); one crank turn
    apart, at equal crank angles, it changes 0.002 J (measured 2026-12-18), while the
    first cycle's transient (146 J) is still one."""
    first, settled = _run(press, 1), _run(press, 6)
    e = settled.energy_per_cycle
    assert abs(e.kinetic_change_J) > PERIODIC_SHARE * e.turnover_J      # the period's
    assert abs(e.turn_kinetic_change_J) < 1e-3 * PERIODIC_SHARE * e.turnover_J
    assert e.periodic and e.periodicity_change_J == e.turn_kinetic_change_J
    assert not any("not yet periodic" in w for w in settled.warnings)
    assert e.to_dict()["turn_kinetic_change_J"] == e.turn_kinetic_change_J
    t = first.energy_per_cycle
    assert not t.periodic and abs(t.turn_kinetic_change_J) > 0.1 * t.turnover_J
    said = [w for w in first.warnings if "not yet periodic" in w]
    assert len(said) == 1 and "over the last crank turn" in said[0]


def test_the_turn_s_kinetic_energy_is_taken_at_equal_crank_angles(monkeypatch):
    """:func:`turn_kinetic_change` on a made record: a kinetic energy periodic in the
    crank angle, with the period's ends at different angles, gives 0 to the cubic's error;
    a crank that lags (no whole turn in the record) gives None."""
    from types import SimpleNamespace

    from hymac.simulation import two_input_ac_energy as E

    def w(q):                                      # the crank speed, periodic in q1
        return 10.0 + math.sin(q) + 0.3 * math.cos(3.0 * q)

    def kinetic(setup, y):
        return {"kinetic": 0.5 * float(y[2]) ** 2}
    monkeypatch.setattr(E, "stored_energy", kinetic)

    def rows(q):
        return np.array([[x, 0.0, w(x), 0.0] for x in q])
    setup = SimpleNamespace()
    q = np.linspace(0.3, 0.3 + 2.0 * math.pi + 0.196, 1201)       # ahead: a whole turn
    d = turn_kinetic_change(setup, rows(q[:-1]), rows(q[-1:])[0])
    # the cubic through 4 rows: |error| <= (9/16) h^4 max|KE| / 24, max|KE| < 500
    h = q[1] - q[0]
    assert abs(d) <= 12.0 * h ** 4
    # the period's ends, at angles 0.196 rad apart, differ by far more
    assert abs(kinetic(setup, rows(q[-1:])[0])["kinetic"]
               - kinetic(setup, rows(q[:1])[0])["kinetic"]) > 0.1     # 0.196 J
    q = np.linspace(0.3, 0.3 + 2.0 * math.pi - 0.196, 1201)       # lags: no whole turn
    assert turn_kinetic_change(setup, rows(q[:-1]), rows(q[-1:])[0]) is None


def test_the_peak_warnings_are_judged_at_the_turn_s_peaks():
    """The servo's speed and the induction motor's torque warnings state the last crank
    turn's peaks (the printed ones), not the samples': a sampled warning is replaced, and
    a peak the samples missed is warned of."""
    from dataclasses import dataclass
    from types import SimpleNamespace

    from hymac.simulation.two_input_ac import _turn_peak_warnings
    from hymac.simulation.two_input_ratings import SAMPLED, TURN, rms_warning, speed_warning

    @dataclass(frozen=True)
    class Run:
        drives: dict
        warnings: tuple

    def peak(v):
        return SimpleNamespace(peak=SimpleNamespace(value=v))
    drives = {"servo": {"motor": "S", "max_speed_rad_s": 100.0},
              "constant_speed_motor": {"motor": "IM", "breakdown_torque_Nm": 50.0}}
    sampled = (speed_warning("S", 101.0, 100.0, "maximum", SAMPLED)
               + rms_warning("S", 9.0, 8.0, "continuous (S1)", SAMPLED) + ("other",))
    assert sampled[0] == f"the servo (S) reaches 101 rad/s ({SAMPLED}), above its maximum 100 rad/s"
    r = _turn_peak_warnings(Run(drives, sampled), SimpleNamespace(
        servo_speed=peak(-104.5), motor_torque=peak(46.0)))
    assert r.warnings == (sampled[1], sampled[2],
                          f"the servo (S) reaches 104.5 rad/s ({TURN}), above its maximum "
                          "100 rad/s",
                          f"IM reaches 46 N m ({TURN}), within 10 % of its breakdown torque "
                          "50 N m")
    r = _turn_peak_warnings(Run(drives, sampled), SimpleNamespace(
        servo_speed=peak(99.0), motor_torque=peak(44.0)))
    assert r.warnings == sampled[1:]
