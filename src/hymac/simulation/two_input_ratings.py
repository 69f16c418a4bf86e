"""The servo's rating warnings of a two-input closed-loop run, one function per rule, the
same for the dc and the ac model where the rule is the same.

*The rules.*

- RMS torque above the servo's continuous torque (:func:`rms_warning`): the dc motor's
  rated torque; the PMSM's continuous (S1) torque at the cycle's mean speed ``mean |w|``
  (:meth:`~hymac.drives.pmsm.PMSM.continuous_envelope`, the thermally derated current).
- Top speed above the servo's limit (:func:`speed_warning`): the dc motor's rated speed;
  the PMSM's maximum speed.
- The dc servo amplifier at its voltage limit (:func:`voltage_limit_warning`): the share
  of the cycle with ``|v| >= V_max (1 - 1e-12)``.

*Their figures.*  :func:`~hymac.simulation.two_input_machine.run_machine` judges the rules
on the last crank turn's figures at every step (:func:`turn_rating_warnings`: the turn's
RMS torque and mean speed of :mod:`hymac.simulation.two_input_integrals`, its top speed of
:mod:`hymac.simulation.two_input_peaks`, its voltage-limit share), the figures it prints;
a direct call of the models (``simulate_two_input_dc`` / ``_ac``) judges them on its report
samples and says so in the text (:data:`SAMPLED`).  Each rule's warning is a
:class:`~hymac.errors.RuleWarning` carrying the rule's id (:data:`RMS_RULE`,
:data:`SPEED_RULE`, :data:`VOLTAGE_RULE`), by which :func:`turn_rating_warnings` replaces
the samples' warning of that rule, whatever its wording.
"""

from __future__ import annotations

import math
from dataclasses import replace

from hymac.errors import RuleWarning, without_rules

__all__ = ["SAMPLED", "TURN", "RMS_RULE", "rms_warning", "SPEED_RULE", "speed_warning",
           "VOLTAGE_RULE", "voltage_limit_warning", "turn_rating_warnings"]

#: The basis a direct model call's rating warnings name.
SAMPLED = "sampled: the report's samples of the last design period"
#: The basis of :func:`turn_rating_warnings`' figures.
TURN = "the last crank turn at every step"
#: The rule id of :func:`rms_warning`.
RMS_RULE = "servo.rms_torque"
#: The rule id of :func:`speed_warning`.
SPEED_RULE = "servo.top_speed"
#: The rule id of :func:`voltage_limit_warning`.
VOLTAGE_RULE = "servo.voltage_limit"


def rms_warning(name: str, rms: float, limit: float | None, what: str, basis: str,
                cure: str = "") -> tuple:
    """The warning on the servo's RMS torque ``rms`` above its continuous torque ``limit``
    (``what``: e.g. ``"rated"``), over ``basis``; ``()`` within it or without a rating.
    [N m]"""
    if limit is None or not rms > limit:
        return ()
    return (RuleWarning(f"the servo ({name}) runs at an RMS torque of {rms:.3g} N m ({basis}), "
                        f"above its {what} {limit:.3g} N m: it would overheat{cure}",
                        RMS_RULE),)


def speed_warning(name: str, top: float, limit: float | None, what: str,
                  basis: str) -> tuple:
    """The warning on the servo's top speed ``top`` above its ``what`` speed ``limit``,
    over ``basis``; ``()`` within it or without a limit. [rad/s]"""
    if limit is None or not top > limit:
        return ()
    return (RuleWarning(f"the servo ({name}) reaches {top:.4g} rad/s ({basis}), above its "
                        f"{what} {limit:.4g} rad/s", SPEED_RULE),)


def voltage_limit_warning(share: float, basis: str) -> tuple:
    """The warning on the dc servo amplifier at its voltage limit a ``share`` of the cycle
    (``()`` at none). [-]"""
    if not share > 0.0:
        return ()
    return (RuleWarning(f"the servo amplifier is at its voltage limit {100 * share:.3g} % of "
                        f"the cycle ({basis})", VOLTAGE_RULE),)


def _s1_torque(plan, mean_speed: float) -> float | None:
    """The ac servo's continuous (S1) torque at ``mean_speed`` [rad/s] (the plan's
    catalogue PMSM). [N m]"""
    import numpy as np

    from hymac.simulation.drive_machine import drive_motor
    if getattr(plan, "servo_drive", None) is None:
        return None
    pmsm, _ = drive_motor(plan.servo_drive, "servo", "servo.motor", None, None)
    return float(pmsm.continuous_envelope(np.array([mean_speed]))[0])


def turn_rating_warnings(sim, plan, peaks, integrals):
    """``sim`` (a dc or ac run of ``plan``) with the rules of the module docstring judged on
    the last crank turn's figures: ``integrals`` (the servo's RMS torque and mean speed, the
    dc amplifier's voltage-limit share) and ``peaks`` (the servo's top speed) replace the
    samples' warnings of the same rules (by their rule ids).  The ac induction motor's breakdown warning and
    the servo's top speed on ac are :func:`hymac.simulation.two_input_ac.turn_rotor_fit`'s.
    ``sim`` unchanged for a model without ratings (the ideal one)."""
    model = getattr(sim, "model", None)
    drives = getattr(sim, "drives", None) or {}
    sv = integrals.servo
    rms, mean = sv.torque_rms, sv.speed_mean
    basis = f"{TURN}, quadrature <= {sv.torque_rms_bound:.2g} N m"
    if model == "dc" and "servo_motor" in drives:
        m = drives["servo_motor"]
        name = m["name"]
        top = abs(peaks.servo_speed.peak.value)
        new = (rms_warning(name, rms, m.get("rated_torque_Nm"), "rated", basis,
                           " (a larger motor or reduction)")
               + speed_warning(name, top, m.get("rated_speed_rad_s"), "rated", TURN)
               + voltage_limit_warning(integrals.voltage_limited_share, TURN))
        stale = (RMS_RULE, SPEED_RULE, VOLTAGE_RULE)
    elif model == "ac" and "servo" in drives and "max_speed_rad_s" in drives["servo"]:
        name = drives["servo"]["motor"]
        s1 = _s1_torque(plan, mean)
        if s1 is None:
            return sim
        new = rms_warning(name, rms, s1, "continuous (S1)",
                          f"{basis}; S1 at the turn's mean speed {mean * 30 / math.pi:.4g} rpm")
        stale = (RMS_RULE,)
    else:
        return sim
    return replace(sim, warnings=without_rules(sim.warnings, stale) + new)
