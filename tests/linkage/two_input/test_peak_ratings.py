"""The servo's peak current and peak voltage against its ratings
(:mod:`hymac.simulation.two_input_ratings`, rules ``servo.peak_current`` and
``servo.peak_voltage``; session 13's audit, defect 13): the dc press' 473.9 A against the
thesis servo's catalogue peak current, each warning naming the quantity, the value, the
limit and the data it comes from; a motor without a catalogue entry is judged at its
continuous current and says so; the ac servo at its drive's current clamp and phase
voltage."""

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import pytest

import hymac
from hymac.drives.catalogue import BUNDLED_CATALOGUE, load_catalogue
from hymac.errors import RuleWarning
from hymac.simulation.two_input_ratings import (PEAK_CURRENT_RULE, PEAK_VOLTAGE_RULE,
                                                SAMPLED, TURN, Limit, ac_limits, dc_limits,
                                                peak_current_warning, peak_voltage_warning,
                                                turn_rating_warnings)

PRESS = Path(__file__).resolve().parents[3] / "examples" / "seven-link-press.toml"
THESIS_SERVO = "thesis servo (disc armature)"      # motors-example.toml


@dataclass(frozen=True)
class Sim:
    model: str
    drives: dict
    warnings: tuple


def _rule(warnings, rule):
    return [w for w in warnings if getattr(w, "rule", None) == rule]


def _extreme(d):
    return max(abs(d["min"]), abs(d["max"]))


@pytest.fixture(scope="module")
def press_dc():
    """The audit's run: the bundled press' dwell_press on the thesis' dc motors, 3 cycles."""
    return hymac.simulate_machine(PRESS, "dwell_press", drive="dc", cycles=3)


def test_the_dc_press_warns_of_its_peak_current_and_voltage(press_dc):
    r = press_dc
    entry = load_catalogue()[THESIS_SERVO]
    m = r.drives["servo_motor"]
    (current,), (voltage,) = (_rule(r.warnings, PEAK_CURRENT_RULE),
                              _rule(r.warnings, PEAK_VOLTAGE_RULE))
    # the turn's figures at every step (run_machine), the samples' warnings replaced
    assert TURN in current and TURN in voltage
    assert not any(SAMPLED in w for w in _rule(r.warnings, PEAK_CURRENT_RULE)
                   + _rule(r.warnings, PEAK_VOLTAGE_RULE))
    i_peak = _extreme(r.integrals.currents["servo"])
    v_peak = _extreme(r.integrals.voltages["servo"])
    i_limit = entry.peak_torque / m["torque_constant_Nm_A"]
    # the value, the limit, their ratio and the fields the limit comes from
    assert current.startswith(f"the servo (servo_motor) reaches a peak current of "
                              f"{i_peak:.4g} A (")
    assert f"{i_peak / i_limit:.3g} x its peak current {i_limit:.4g} A" in current
    assert (f"peak_torque / torque_constant = {entry.peak_torque:g} N m / "
            f"{m['torque_constant_Nm_A']:g} N m/A of the catalogue entry {THESIS_SERVO!r} "
            f"({BUNDLED_CATALOGUE}") in current
    assert entry.source in current and "inferred" in current
    assert f"reaches a peak voltage of {v_peak:.4g} V" in voltage
    assert (f"{v_peak / entry.voltage:.3g} x its rated armature voltage {entry.voltage:.4g} V "
            f"(voltage = {entry.voltage:g} V of the catalogue entry") in voltage
    # the audit's figure: 473.9 A, the servo's printed peak torque over Kt (Q = Kt I, the
    # dc model's servo torque), within the peak's located interpolation bound
    assert f"{i_peak:.4g}" == "473.9"
    pk = r.peaks.servo_torque.peak
    assert abs(pk.value) / m["torque_constant_Nm_A"] == pytest.approx(i_peak, abs=0.5)
    # the amplifier's voltage is Kg2 e + Kv2 e' + V_ff, unlimited here: above the rating
    assert v_peak > entry.voltage and r.drives["servo_voltage_limit_V"] is None


def test_the_direct_call_judges_its_samples():
    """``simulate_two_input_dc`` (no turn) warns on its report samples, saying so."""
    from hymac.analysis.two_input import analyse_two_input
    from hymac.simulation.two_input_dc import simulate_two_input_dc
    mach = hymac.load_machine(PRESS)
    an = analyse_two_input(mach, ["dwell_press"], 90).motions["dwell_press"]
    r = simulate_two_input_dc(mach, an, cycles=1, samples=90)
    i = max(abs(r.electrical["current2"]))
    (w,) = _rule(r.warnings, PEAK_CURRENT_RULE)
    assert f"reaches a peak current of {i:.4g} A ({SAMPLED})" in w
    (v,) = _rule(r.warnings, PEAK_VOLTAGE_RULE)
    assert f"{max(abs(r.electrical['voltage2'])):.4g} V ({SAMPLED})" in v


def _motor(**kw) -> dict:
    from hymac.drives.dc_motor import DCMotor
    from hymac.simulation.two_input_dc import DCDrives
    args = dict(resistance=1.0, inductance=1e-3, emf_constant=0.1, torque_constant=0.1,
                inertia=1e-4, rated_torque=3.2, rated_speed=100.0, name="servo_motor")
    args.update(kw)
    m = DCMotor(**args)
    return DCDrives(m, m, 48.0, 1.0, 0.1).to_dict()["servo_motor"]


def test_without_a_catalogue_entry_the_continuous_current_is_the_limit():
    current, voltage = dc_limits(_motor())
    assert current.value == pytest.approx(3.2 / 0.1, rel=1e-15)
    assert current.what == "continuous current" and voltage is None
    assert "rated_torque / torque_constant = 3.2 N m / 0.1 N m/A of [servo_motor]" in \
        current.source and "no peak current" in current.source
    assert dc_limits(_motor(rated_torque=None)) == (None, None)


def test_the_thesis_servo_s_limits_are_its_catalogue_entry():
    rig = hymac.load_rig()
    entry = load_catalogue()[THESIS_SERVO]
    m = _motor(**{k: getattr(rig.servo_motor, k) for k in (
        "resistance", "inductance", "emf_constant", "torque_constant", "rated_torque")})
    current, voltage = dc_limits(m)
    assert current.value == entry.peak_torque / entry.torque_constant
    assert voltage.value == entry.voltage
    # one constant off: not the entry (the continuous current instead)
    other = dc_limits({**m, "resistance_ohm": m["resistance_ohm"] * 1.01})
    assert other[0].what == "continuous current" and other[1] is None


def test_the_ac_limits_are_the_drive_s_clamp_and_phase_voltage():
    from hymac.drives.machine_drives import ServoDrive
    from hymac.simulation.drive_machine import drive_motor
    pmsm = drive_motor(ServoDrive("cascade", "Siemens 1FK7105-2AC7"), "servo", "servo.motor",
                       None, None)[0]
    current, voltage = ac_limits(pmsm)
    assert current.value == math.sqrt(2.0) * pmsm.peak_torque / pmsm.torque_constant
    assert "peak_torque / torque_constant = 150 N m / 2.37 N m/A rms" in current.source
    assert voltage.value == pmsm.bus_voltage / math.sqrt(3.0)
    assert f"bus_voltage = {pmsm.bus_voltage:g} V" in voltage.source
    # a drive whose peak current is below the motor's: the drive's, named
    low = dataclasses.replace(pmsm, drive_peak_current=40.0)
    c = ac_limits(low)[0]
    assert c.value == math.sqrt(2.0) * 40.0 and "drive_peak_current = 40 A rms" in c.source


def test_the_ac_turn_judges_the_turn_s_current_and_voltage():
    from hymac.drives.machine_drives import ServoDrive
    plan = SimpleNamespace(servo_drive=ServoDrive("cascade", "Siemens 1FK7105-2AC7"))
    sampled = (RuleWarning("S over its peak current (samples)", PEAK_CURRENT_RULE),
               RuleWarning("S over its voltage (samples)", PEAK_VOLTAGE_RULE))
    sim = Sim("ac", {"servo": {"motor": "S", "max_speed_rad_s": 1e3}}, sampled + ("other",))

    def turn(iq, vpk):
        return SimpleNamespace(servo=SimpleNamespace(torque_rms=1e-3, torque_rms_bound=1e-9,
                                                     speed_mean=10.0),
                               currents={"servo": {"min": -iq, "max": 1.0}},
                               servo_voltage_peak=vpk)
    out = turn_rating_warnings(sim, plan, None, turn(95.0, 400.0)).warnings
    assert out[0] == "other"
    assert [w.rule for w in out[1:]] == [PEAK_CURRENT_RULE, PEAK_VOLTAGE_RULE]
    assert "95 A (" + TURN in out[1] and "89.51 A" in out[1]
    assert "400 V (" + TURN in out[2] and "326.6 V" in out[2]
    assert turn_rating_warnings(sim, plan, None, turn(68.0, 300.0)).warnings == ("other",)


def test_a_peak_within_its_limit_or_without_one_is_no_warning():
    lim = Limit(10.0, "peak current", "a field")
    assert peak_current_warning("m", 10.0, lim, SAMPLED) == ()
    # at a clamp up to round-off (the ac cascade's |v_dq| at V_dc / sqrt 3): at it, not above
    assert peak_voltage_warning("m", 10.0 * (1 + 1e-13), lim, SAMPLED) == ()
    assert peak_current_warning("m", math.nan, lim, SAMPLED) == ()
    assert peak_voltage_warning("m", 1e9, None, SAMPLED) == ()
    (w,) = peak_current_warning("m", 10.5, lim, SAMPLED)
    assert w.rule == PEAK_CURRENT_RULE and w == (
        f"the servo (m) reaches a peak current of 10.5 A ({SAMPLED}), 1.05 x its peak "
        "current 10 A (a field)")
