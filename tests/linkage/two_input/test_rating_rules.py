"""The two-input models' rating warnings carry their rule's id
(:class:`hymac.errors.RuleWarning`), and the last crank turn's judgement replaces the
samples' warning of the same rule by that id, not by its wording
(:func:`hymac.simulation.two_input_ratings.turn_rating_warnings`,
:func:`hymac.simulation.two_input_ac._turn_peak_warnings`)."""

import copy
import json
import pickle
from dataclasses import dataclass
from types import SimpleNamespace

import pytest

from hymac.errors import RuleWarning, without_rules
from hymac.simulation.two_input_ratings import (RMS_RULE, SAMPLED, SPEED_RULE, TURN,
                                                VOLTAGE_RULE, rms_warning, speed_warning,
                                                turn_rating_warnings, voltage_limit_warning)


@dataclass(frozen=True)
class Sim:
    warnings: tuple
    drives: dict
    model: str = "dc"


def _peak(v):
    return SimpleNamespace(peak=SimpleNamespace(value=v))


def _speed(v):
    return SimpleNamespace(servo_speed=_peak(v))


def _turn(rms, mean=50.0, share=0.0):
    return SimpleNamespace(servo=SimpleNamespace(torque_rms=rms, torque_rms_bound=1e-6,
                                                 speed_mean=mean),
                           voltage_limited_share=share)


def _dc_drives() -> dict:
    """A dc machine's ``drives`` record: servo ``m`` rated 3.2 N m, 100 rad/s, 40 V."""
    from hymac.drives.dc_motor import DCMotor
    from hymac.simulation.two_input_dc import DCDrives

    motor = DCMotor(resistance=1.0, inductance=1e-3, emf_constant=0.1, torque_constant=0.1,
                    inertia=1e-4, rated_torque=3.2, rated_speed=100.0, name="m")
    return DCDrives(motor, motor, 48.0, 1.0, 0.1, servo_voltage_limit=40.0).to_dict()


def test_a_rule_warning_is_its_text_for_every_reader():
    """Printed, formatted, compared, hashed and written to JSON it is the plain text; a copy
    or a pickle (a worker process) keeps its rule."""
    w = RuleWarning("the servo (m) reaches 101 rad/s", SPEED_RULE)
    text = "the servo (m) reaches 101 rad/s"
    assert isinstance(w, str) and w == text and hash(w) == hash(text) and w.rule == SPEED_RULE
    assert f"hymac: warning: {w}" == f"hymac: warning: {text}" and str(w) == text
    assert json.dumps({"warnings": [w]}, indent=2) == json.dumps({"warnings": [text]}, indent=2)
    assert json.dumps([w]) == json.dumps([text])
    for back in (pickle.loads(pickle.dumps(w)), copy.deepcopy(w), copy.copy(w)):
        assert type(back) is RuleWarning and back == text and back.rule == SPEED_RULE
    assert without_rules((w, text, RuleWarning(text, "other")), {SPEED_RULE}) == (text, text)
    assert [getattr(x, "rule", None) for x in
            without_rules((w, text, RuleWarning(text, "other")), {SPEED_RULE})] == [None, "other"]


def test_each_rating_warning_names_its_rule():
    assert [w.rule for w in rms_warning("m", 2.0, 1.0, "rated", SAMPLED)
            + speed_warning("m", 2.0, 1.0, "rated", SAMPLED)
            + voltage_limit_warning(0.1, SAMPLED)] == [RMS_RULE, SPEED_RULE, VOLTAGE_RULE]


def test_the_turn_replaces_by_rule_id_whatever_the_wording():
    """Sampled warnings of the three dc rules in a wording no prefix of the rules' texts
    matches are still replaced; warnings that start like a rule's text but are not of that
    rule (plain text, or another rule's id) are kept, in their order."""
    drives = _dc_drives()
    reworded = (RuleWarning("RMS torque of servo m too high (samples)", RMS_RULE),
                RuleWarning("servo m over its rated speed (samples)", SPEED_RULE),
                RuleWarning("amplifier saturated 4 % (samples)", VOLTAGE_RULE))
    alike = ("the servo (m) runs at an RMS torque of 1 N m on the test bench",   # plain text
             RuleWarning("the servo (m) reaches its end stop", "servo.end_stop"),
             "the servo amplifier is at its voltage limit at start-up (a note)")
    sim = Sim(reworded[:2] + alike + reworded[2:], drives)
    out = turn_rating_warnings(sim, None, _speed(-101.0), _turn(24.3896, share=0.25)).warnings
    assert out[:3] == alike
    assert [w.rule for w in out[3:]] == [RMS_RULE, SPEED_RULE, VOLTAGE_RULE]
    assert all(TURN in w and SAMPLED not in w for w in out[3:])
    assert "24.4 N m" in out[3] and "101 rad/s" in out[4] and "25 %" in out[5]
    # within every rating on the turn: the reworded samples' warnings are gone, the rest stay
    assert turn_rating_warnings(sim, None, _speed(99.0), _turn(3.1)).warnings == alike


def test_the_ac_turn_replaces_by_rule_id_whatever_the_wording():
    """The ac rules: the servo's RMS torque (against S1 at the turn's mean speed), its
    speed and the induction motor's breakdown torque, each replaced by its id."""
    from hymac.drives.machine_drives import ServoDrive
    from hymac.simulation.two_input_ac import BREAKDOWN_RULE, _turn_peak_warnings

    drives = {"servo": {"motor": "S", "max_speed_rad_s": 100.0},
              "constant_speed_motor": {"motor": "IM", "breakdown_torque_Nm": 50.0}}
    reworded = (RuleWarning("S too hot (samples)", RMS_RULE),
                RuleWarning("S too fast (samples)", SPEED_RULE),
                RuleWarning("IM near breakdown (samples)", BREAKDOWN_RULE))
    alike = ("the servo (S) reaches its end stop", "IM reaches 1450 rpm at start-up")
    sim = Sim(reworded + alike, drives, "ac")
    plan = SimpleNamespace(servo_drive=ServoDrive("cascade", "Siemens 1FK7105-2AC7"))
    out = turn_rating_warnings(sim, plan, None, _turn(1e3)).warnings
    assert out[:-1] == reworded[1:] + alike and out[-1].rule == RMS_RULE and TURN in out[-1]
    assert turn_rating_warnings(sim, plan, None, _turn(1e-3)).warnings == reworded[1:] + alike
    peaks = SimpleNamespace(servo_speed=_peak(-104.5), motor_torque=_peak(46.0))
    out = _turn_peak_warnings(sim, peaks).warnings
    assert out[:3] == (reworded[0],) + alike
    assert [w.rule for w in out[3:]] == [SPEED_RULE, BREAKDOWN_RULE]
    low = SimpleNamespace(servo_speed=_peak(99.0), motor_torque=_peak(44.0))
    assert _turn_peak_warnings(sim, low).warnings == (reworded[0],) + alike


@pytest.mark.parametrize("rule", [RMS_RULE, SPEED_RULE, VOLTAGE_RULE])
def test_a_plain_text_copy_of_a_rating_warning_is_not_replaced(rule):
    """Only the rule's id replaces: the same text as plain ``str`` (e.g. a note a caller
    added) stays beside the turn's warning."""
    drives = _dc_drives()
    made = {RMS_RULE: rms_warning("m", 9.0, 3.2, "rated", SAMPLED),
            SPEED_RULE: speed_warning("m", 120.0, 100.0, "rated", SAMPLED),
            VOLTAGE_RULE: voltage_limit_warning(0.5, SAMPLED)}[rule]
    sim = Sim(made + (str(made[0]),), drives)
    assert turn_rating_warnings(sim, None, _speed(1.0), _turn(1.0)).warnings == (str(made[0]),)
