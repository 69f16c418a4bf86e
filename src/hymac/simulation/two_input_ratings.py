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
- Peak current above the servo's current rating (:func:`peak_current_warning`) and peak
  voltage above its voltage rating (:func:`peak_voltage_warning`), each a :class:`Limit`
  that names its source:

  - dc (:func:`dc_limits`; the armature current ``|i_2|`` and amplifier voltage ``|v_2|``,
    thesis eq. 4.14): a rig's ``[servo_motor]`` has no peak current or voltage (the thesis
    states neither), so the bundled example catalogue's entry with the motor's armature
    constants and rated torque (``motors-example.toml``: the thesis servo's) gives them,
    ``peak_torque / torque_constant`` (``Q = Kt I``, eq. 4.11) and ``voltage``, cited with
    the entry's own source (which marks both inferred).  A motor without such an entry is
    judged at its continuous current ``rated_torque / torque_constant``, the only current
    its data give (the warning says so), and has no voltage rule.  ``supply_voltage`` is
    the constant-speed motor's armature voltage ``V1``, not the servo's: no limit of it.
  - ac (:func:`ac_limits`): the q-axis current ``|i_q|`` (dq peak values) against
    ``sqrt 2`` times the PMSM's RMS peak current
    (:attr:`~hymac.drives.pmsm.PMSM.peak_current`: the motor's ``peak_torque /
    torque_constant`` or the drive's ``drive_peak_current``, the lower; the cascade clamps
    its current command there) and ``|v_dq|`` against the drive's largest phase voltage
    ``V_dc / sqrt 3`` (:attr:`~hymac.drives.pmsm.PMSM.v_max`, catalogue ``bus_voltage``).
    The cascade's clamps hold both, so these fire only where the current loop overshoots
    its clamp; the share of the cycle at the clamps is the ac model's own warning.

*Their figures.*  :func:`~hymac.simulation.two_input_machine.run_machine` judges the rules
on the last crank turn's figures at every step (:func:`turn_rating_warnings`: the turn's
RMS torque and mean speed, its currents' and voltages' extremes and its voltage-limit share
of :mod:`hymac.simulation.two_input_integrals`, its top speed of
:mod:`hymac.simulation.two_input_peaks`), the figures it prints;
a direct call of the models (``simulate_two_input_dc`` / ``_ac``) judges them on its report
samples and says so in the text (:data:`SAMPLED`).  Each rule's warning is a
:class:`~hymac.errors.RuleWarning` carrying the rule's id (:data:`RMS_RULE`,
:data:`SPEED_RULE`, :data:`VOLTAGE_RULE`, :data:`PEAK_CURRENT_RULE`,
:data:`PEAK_VOLTAGE_RULE`), by which :func:`turn_rating_warnings` replaces
the samples' warning of that rule, whatever its wording.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache
from typing import NamedTuple

from hymac.errors import RuleWarning, without_rules

__all__ = ["SAMPLED", "TURN", "RMS_RULE", "rms_warning", "SPEED_RULE", "speed_warning",
           "VOLTAGE_RULE", "voltage_limit_warning", "PEAK_CURRENT_RULE", "PEAK_VOLTAGE_RULE",
           "ROUND_OFF", "Limit", "peak_current_warning", "peak_voltage_warning", "dc_limits", "ac_limits",
           "turn_rating_warnings"]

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
#: The rule id of :func:`peak_current_warning`.
PEAK_CURRENT_RULE = "servo.peak_current"
#: The rule id of :func:`peak_voltage_warning`.
PEAK_VOLTAGE_RULE = "servo.peak_voltage"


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


#: A peak above its limit by less than this share is at it, not above (the ac cascade's
#: clamps hold ``|v_dq| <= V_max`` exactly but for the round-off of ``sqrt(V_max^2 -
#: v_d^2)`` and of ``hypot``, a few 1e-16 relative; the dc amplifier's limit share uses the
#: same margin). [-]
ROUND_OFF = 1e-12


class Limit(NamedTuple):
    """A rating a peak is judged at: its ``value`` [A or V], what it is (``what``, e.g.
    ``"peak current"``) and where it comes from (``source``: the data's fields, their
    values and the arithmetic)."""

    value: float
    what: str
    source: str


def _peak_warning(name: str, what: str, peak: float, unit: str, limit: Limit | None,
                  basis: str, rule: str) -> tuple:
    """The warning of ``rule`` on the servo's ``what`` ``peak`` [``unit``] above ``limit``
    by more than :data:`ROUND_OFF`, over ``basis``; ``()`` within it or without a limit
    (NaN: no figure)."""
    if limit is None or not peak > limit.value * (1.0 + ROUND_OFF):
        return ()
    return (RuleWarning(f"the servo ({name}) reaches a {what} of {peak:.4g} {unit} ({basis}), "
                        f"{peak / limit.value:.3g} x its {limit.what} {limit.value:.4g} {unit} "
                        f"({limit.source})", rule),)


def peak_current_warning(name: str, peak: float, limit: Limit | None, basis: str) -> tuple:
    """The warning on the servo's peak current ``peak`` above ``limit``, over ``basis``;
    ``()`` within it or without a limit. [A]"""
    return _peak_warning(name, "peak current", peak, "A", limit, basis, PEAK_CURRENT_RULE)


def peak_voltage_warning(name: str, peak: float, limit: Limit | None, basis: str) -> tuple:
    """The warning on the servo's peak voltage ``peak`` above ``limit``, over ``basis``;
    ``()`` within it or without a limit. [V]"""
    return _peak_warning(name, "peak voltage", peak, "V", limit, basis, PEAK_VOLTAGE_RULE)


@lru_cache(maxsize=1)
def _bundled_motors() -> tuple:
    """The bundled example catalogue's motors (:data:`hymac.drives.catalogue.
    BUNDLED_CATALOGUE`), read once."""
    from hymac.drives.catalogue import load_catalogue
    return tuple(load_catalogue().motors)


def _catalogue_entry(m: dict):
    """The bundled example catalogue's entry of the dc motor ``m`` (a ``drives`` record's
    ``servo_motor``): the one with its armature constants R, L, Ke, Kt and its rated torque
    (to 1e-12); None: none."""
    if m.get("rated_torque_Nm") is None:
        return None
    for e in _bundled_motors():
        if all(math.isclose(a, m[k], rel_tol=1e-12) for a, k in (
                (e.resistance, "resistance_ohm"), (e.inductance, "inductance_H"),
                (e.emf_constant, "emf_constant_V_s_rad"),
                (e.torque_constant, "torque_constant_Nm_A"),
                (e.rated_torque, "rated_torque_Nm"))):
            return e
    return None


def dc_limits(m: dict) -> tuple:
    """``(current, voltage)``: the :class:`Limit` s of the dc servo ``m`` (a ``drives``
    record's ``servo_motor``, :meth:`~hymac.simulation.two_input_dc.DCDrives.to_dict`) by
    the module docstring's sources; None where its data give none."""
    from hymac.drives.catalogue import BUNDLED_CATALOGUE

    kt, name = m["torque_constant_Nm_A"], m["name"]
    e = _catalogue_entry(m)
    if e is None:
        rated = m.get("rated_torque_Nm")
        return (None if rated is None else Limit(
            rated / kt, "continuous current",
            f"rated_torque / torque_constant = {rated:g} N m / {kt:g} N m/A of [{name}]: its "
            "data have no peak current, and a servo's peak may lie above it"), None)
    of = (f"of the catalogue entry {e.name!r} ({BUNDLED_CATALOGUE}, the entry with "
          f"[{name}]'s armature constants and rated torque; its source: {e.source})")
    current = Limit(e.peak_torque / kt, "peak current",
                    f"peak_torque / torque_constant = {e.peak_torque:g} N m / {kt:g} N m/A {of}")
    voltage = (None if e.voltage is None else
               Limit(e.voltage, "rated armature voltage", f"voltage = {e.voltage:g} V {of}"))
    return current, voltage


def ac_limits(pmsm) -> tuple:
    """``(current, voltage)``: the :class:`Limit` s of the ac servo ``pmsm`` (a
    :class:`~hymac.drives.pmsm.PMSM`) by the module docstring's sources, in dq peak values.
    [A], [V]"""
    kt, tp, dp = pmsm.torque_constant, pmsm.peak_torque, pmsm.drive_peak_current
    motor = f"peak_torque / torque_constant = {tp:g} N m / {kt:g} N m/A rms"
    if dp is not None and dp < tp / kt:
        src = f"the drive's peak current drive_peak_current = {dp:g} A rms (the motor's {motor})"
    else:
        src = motor + ("" if dp is None else f" (the drive's drive_peak_current {dp:g} A rms)")
    current = Limit(math.sqrt(2.0) * pmsm.peak_current, "peak q-axis current",
                    f"sqrt 2 x {pmsm.peak_current:.4g} A rms: {src} of {pmsm.name!r}; the "
                    "cascade's current clamp")
    voltage = Limit(pmsm.v_max, "drive's largest phase voltage",
                    f"V_dc / sqrt 3, bus_voltage = {pmsm.bus_voltage:g} V of {pmsm.name!r}")
    return current, voltage


def _extreme(d: dict | None) -> float:
    """``max(|min|, |max|)`` of a figure's ``{"min", "max"}`` (NaN: none)."""
    return math.nan if not d else max(abs(d["min"]), abs(d["max"]))


def _pmsm(plan):
    """The plan's catalogue PMSM of the ac servo (None: none)."""
    from hymac.simulation.drive_machine import drive_motor
    if getattr(plan, "servo_drive", None) is None:
        return None
    return drive_motor(plan.servo_drive, "servo", "servo.motor", None, None)[0]


def _s1_torque(pmsm, mean_speed: float) -> float:
    """The ac servo ``pmsm``'s continuous (S1) torque at ``mean_speed`` [rad/s]. [N m]"""
    import numpy as np
    return float(pmsm.continuous_envelope(np.array([mean_speed]))[0])


def turn_rating_warnings(sim, plan, peaks, integrals):
    """``sim`` (a dc or ac run of ``plan``) with the rules of the module docstring judged on
    the last crank turn's figures: ``integrals`` (the servo's RMS torque and mean speed, the
    dc amplifier's voltage-limit share, the servo's current and voltage extremes) and
    ``peaks`` (the servo's top speed) replace the samples' warnings of the same rules (by
    their rule ids).  The ac induction motor's breakdown warning and
    the servo's top speed on ac are :func:`hymac.simulation.two_input_ac.turn_rotor_fit`'s.
    ``sim`` unchanged for a model without ratings (the ideal one)."""
    model = getattr(sim, "model", None)
    drives = getattr(sim, "drives", None) or {}
    sv = integrals.servo
    rms, mean = sv.torque_rms, sv.speed_mean
    basis = f"{TURN}, quadrature <= {sv.torque_rms_bound:.2g} N m"
    currents = getattr(integrals, "currents", None) or {}
    peaks_ = (PEAK_CURRENT_RULE, PEAK_VOLTAGE_RULE)
    if model == "dc" and "servo_motor" in drives:
        m = drives["servo_motor"]
        name = m["name"]
        top = abs(peaks.servo_speed.peak.value)
        current, voltage = dc_limits(m)
        volts = (getattr(integrals, "voltages", None) or {}).get("servo")
        new = (rms_warning(name, rms, m.get("rated_torque_Nm"), "rated", basis,
                           " (a larger motor or reduction)")
               + speed_warning(name, top, m.get("rated_speed_rad_s"), "rated", TURN)
               + voltage_limit_warning(integrals.voltage_limited_share, TURN)
               + peak_current_warning(name, _extreme(currents.get("servo")), current, TURN)
               + peak_voltage_warning(name, _extreme(volts), voltage, TURN))
        stale = (RMS_RULE, SPEED_RULE, VOLTAGE_RULE) + peaks_
    elif model == "ac" and "servo" in drives and "max_speed_rad_s" in drives["servo"]:
        name = drives["servo"]["motor"]
        pmsm = _pmsm(plan)
        if pmsm is None:
            return sim
        current, voltage = ac_limits(pmsm)
        vpk = getattr(integrals, "servo_voltage_peak", None)
        new = (rms_warning(name, rms, _s1_torque(pmsm, mean), "continuous (S1)",
                           f"{basis}; S1 at the turn's mean speed {mean * 30 / math.pi:.4g} rpm")
               + peak_current_warning(name, _extreme(currents.get("servo")), current, TURN)
               + peak_voltage_warning(name, math.nan if vpk is None else vpk, voltage, TURN))
        stale = (RMS_RULE,) + peaks_
    else:
        return sim
    return replace(sim, warnings=without_rules(sim.warnings, stale) + new)
