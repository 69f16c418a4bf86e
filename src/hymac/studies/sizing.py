"""Motor sizing for one motion and one arrangement, and motor selection from a catalogue.

The checks are those of industrial sizing tools (FIELD.md), applied to the requirements of
the inverse analysis (:class:`~hymac.analysis.requirements.DriveRequirement`, thesis 7.4):

===================  ==========================================================  ==========
check                passes when                                                  margin
===================  ==========================================================  ==========
``peak_torque``      T_peak_motor >= (1 + torque_margin) max|T|                   T_pk/max|T| - 1
``rms_torque``       T_rated >= (1 + rms_margin) T_rms                            T_rated/T_rms - 1
``max_speed``        w_max_motor >= (1 + speed_margin) max|w|                     w_max/max|w| - 1
``inertia_ratio``    max J_load / J_rotor <= max_inertia_ratio                    limit/ratio - 1
``envelope``         every (w, T) sample, with the torque margin, lies inside     min over samples
                     the four-quadrant peak envelope (voltage limit included)     of limit/|T| - 1
===================  ==========================================================  ==========

A margin is the relative headroom ``available / required - 1`` (>= the rule's own margin
is a pass: e.g. the peak torque passes at margin >= 0.25 with ``torque_margin = 0.25``).

The servo's rotor is part of its load: the requirement was computed with the rig's rotor
inertia ``J_s``, so each candidate's torque is re-evaluated as
``T_c = T + (J_c - J_s) alpha`` (:func:`with_rotor`) before it is checked.

Regeneration (thesis 7.5): the mechanical energy returned per cycle is the integral of
``max(-T w, 0)``; the electrical energy the drive returns to its dc bus is that less the
armature copper loss, the integral of ``max(-(T w + R (T/Kt)^2), 0)``; what the bus
capacitor cannot absorb (``capacitor_energy`` per cycle) a braking resistor must dissipate,
on average ``E / period`` and at peak ``max(-(T w + R I^2))``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np

from hymac._validate import non_negative, positive
from hymac.analysis.requirements import DriveRequirement
from hymac.drives.catalogue import Catalogue, MotorEntry
from hymac.errors import InputError
from hymac.results.figures import periodic_energies

__all__ = ["SizingRules", "Check", "MotorCheck", "Selection", "with_rotor", "check_motor",
           "select_motor", "load_inertia", "regeneration"]


@dataclass(frozen=True)
class SizingRules:
    """Acceptance rules of a motor.

    Parameters
    ----------
    torque_margin : float
        Required headroom of the peak torque (FIELD.md: 20-30 %). [-]
    rms_margin : float
        Required headroom of the continuous rating over the RMS torque. [-]
    speed_margin : float
        Required headroom of the maximum speed. [-]
    max_inertia_ratio : float
        Largest acceptable load-to-rotor inertia ratio (10 is a common servo rule). [-]
    capacitor_energy : float
        Energy per cycle the drive's dc bus absorbs without a braking resistor. [J]
    order : str
        How "smallest" is measured (:data:`hymac.drives.catalogue.ORDERS`).
    """

    torque_margin: float = 0.25
    rms_margin: float = 0.0
    speed_margin: float = 0.0
    max_inertia_ratio: float = 10.0
    capacitor_energy: float = 0.0
    order: str = "rated_power"

    def __post_init__(self) -> None:
        for k in ("torque_margin", "rms_margin", "speed_margin", "capacitor_energy"):
            non_negative(f"sizing.{k}", getattr(self, k))
        positive("sizing.max_inertia_ratio", self.max_inertia_ratio)
        from hymac.drives.catalogue import ORDERS
        if self.order not in ORDERS:
            raise InputError("sizing.order", self.order, f"must be one of {', '.join(ORDERS)}")


@dataclass(frozen=True)
class Check:
    """One sizing check: what is needed, what the motor has, the margin and the verdict.

    Attributes
    ----------
    name : str
    required, available : float
        In ``unit``.
    margin : float
        ``available / required - 1`` (inertia ratio: ``limit / ratio - 1``). [-]
    passed : bool
    unit : str
    """

    name: str
    required: float
    available: float
    margin: float
    passed: bool
    unit: str

    def as_dict(self) -> dict:
        return {"required": self.required, "available": self.available, "margin": self.margin,
                "passed": self.passed, "unit": self.unit}


@dataclass(frozen=True)
class MotorCheck:
    """A candidate motor checked against one requirement.

    Attributes
    ----------
    motor : MotorEntry
    duty : DriveRequirement
        The requirement re-evaluated with this motor's rotor inertia.
    checks : dict of Check
        ``peak_torque, rms_torque, max_speed, inertia_ratio, envelope``.
    regeneration : dict
        Figures of :func:`regeneration`.
    """

    motor: MotorEntry
    duty: DriveRequirement
    checks: dict
    regeneration: dict

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks.values())

    @property
    def failed(self) -> list[str]:
        return [k for k, c in self.checks.items() if not c.passed]

    def as_dict(self) -> dict:
        f = self.duty.figures()
        return {"motor": self.motor.name, "passed": self.passed,
                "checks": {k: c.as_dict() for k, c in self.checks.items()},
                "regeneration": self.regeneration,
                "duty": {"peak_torque_Nm": abs(f.torque.peak.value), "rms_torque_Nm": f.torque_rms,
                         "peak_speed_rad_s": abs(f.speed.peak.value),
                         "peak_power_W": abs(f.power.peak.value), "quadrants": f.quadrants,
                         "figures": f.to_dict()}}


@dataclass(frozen=True)
class Selection:
    """The smallest passing motor of a catalogue and every candidate tried.

    Attributes
    ----------
    chosen : MotorCheck or None
        None when no catalogue motor passes.
    candidates : list of MotorCheck
        From the smallest to the largest motor.
    """

    chosen: MotorCheck | None
    candidates: list = field(default_factory=list)
    excluded: tuple = ()

    @property
    def closest(self) -> MotorCheck | None:
        """The candidate whose worst check has the largest margin (None without one)."""
        if not self.candidates:
            return None
        return max(self.candidates, key=lambda c: min(x.margin for x in c.checks.values()))

    def shortfall(self) -> str:
        """Why none passes: the closest candidate's failing checks with their margins
        (``""`` when one passes)."""
        if self.chosen is not None:
            return ""
        best = self.closest
        if best is None:
            return "no catalogue motor may drive it (role)"
        return f"closest {best.motor.name}: " + ", ".join(
            f"{k} margin {c.margin:.3g} ({c.available:.4g} of {c.required:.4g} {c.unit})"
            for k, c in best.checks.items() if not c.passed)

    def as_dict(self) -> dict:
        out = {"chosen": None if self.chosen is None else self.chosen.motor.name}
        if self.chosen is not None:
            out.update(self.chosen.as_dict())
        elif self.candidates:
            out["closest"] = self.closest.as_dict()
            out["why_none_passes"] = self.shortfall()
        out["rejected"] = {c.motor.name: c.failed for c in self.candidates
                           if self.chosen is None or c is not self.chosen and not c.passed}
        if self.excluded:
            out["excluded_by_role"] = list(self.excluded)
        return out


def with_rotor(req: DriveRequirement, rotor_inertia: float, new_rotor_inertia: float) -> DriveRequirement:
    """The requirement with the motor's rotor inertia changed from ``rotor_inertia`` to
    ``new_rotor_inertia``: ``T' = T + (J' - J) alpha``, ``P' = T' w``. [N m], [W]"""
    non_negative("rotor_inertia", rotor_inertia, "kg m^2")
    non_negative("new_rotor_inertia", new_rotor_inertia, "kg m^2")
    if rotor_inertia > req.inertia * (1 + 1e-12) + 1e-15:
        raise InputError("rotor_inertia", rotor_inertia,
                         f"must not exceed the inertia on the motor shaft, {req.inertia:g} kg m^2")
    dj = new_rotor_inertia - rotor_inertia
    torque = req.torque + dj * req.acceleration
    # exact extremes of the old torque and power no longer hold: the new duty's are sampled
    stale = {"extremes": None} if "extremes" in {f.name for f in fields(req)} else {}
    return replace(req, torque=torque, power=torque * req.speed, inertia=req.inertia + dj,
                   **stale)


def load_inertia(effective_inertia, velocity_ratio: float, shaft_inertia: float,
                 rotor_inertia: float) -> np.ndarray:
    """Load inertia seen by a motor: the crank's effective inertia J(theta) reflected through
    the crank/motor velocity ratio k, plus the non-rotor inertia on its shaft (e.g. the
    annulus J_a g^2 when it drives the casing). [kg m^2]

    ``J_load = k^2 J(theta) + (shaft_inertia - rotor_inertia)``
    """
    return velocity_ratio ** 2 * np.asarray(effective_inertia, float) + (shaft_inertia - rotor_inertia)


def regeneration(duty: DriveRequirement, motor: MotorEntry, period: float,
                 capacitor_energy: float = 0.0) -> dict:
    """Regenerated energy per cycle and the braking resistor it needs (module docstring).

    Returns
    -------
    dict
        ``mechanical_J`` (integral of max(-P, 0)), ``electrical_J`` (to the dc bus, copper
        loss deducted), ``resistor_energy_J`` (beyond ``capacitor_energy``),
        ``resistor_average_W`` and ``resistor_peak_W``.
    """
    current = duty.torque / motor.torque_constant
    p_el = duty.power + motor.resistance * current ** 2
    dt = duty.step
    e_el = float(periodic_energies(p_el, dt)[1])     # the rule of every drive figure
    e_res = max(e_el - capacitor_energy, 0.0)
    return {"mechanical_J": duty.energy_regenerating, "electrical_J": e_el,
            "resistor_energy_J": e_res, "resistor_average_W": e_res / period,
            "resistor_peak_W": float(max(np.max(-p_el), 0.0)) if e_res > 0 else 0.0}


def _margin(available: float, required: float) -> float:
    if required <= 0.0:
        return float("inf")
    return available / required - 1.0


def check_motor(req: DriveRequirement, rotor_inertia: float, load: np.ndarray,
                motor: MotorEntry, period: float, rules: SizingRules = SizingRules(),
                inertia_check: bool = True) -> MotorCheck:
    """Check ``motor`` against the requirement ``req``.

    Parameters
    ----------
    req : DriveRequirement
        From the analysis, computed with ``rotor_inertia`` on the shaft.
    rotor_inertia : float
        The rotor inertia included in ``req``. [kg m^2]
    load : array_like
        Load inertia seen by the motor over the cycle (:func:`load_inertia`). [kg m^2]
    motor : MotorEntry
    period : float
        Cycle time. [s]
    rules : SizingRules
    inertia_check : bool
        False: the inertia ratio is reported but never fails (a constant-speed motor, whose
        load inertia acts as a flywheel, thesis 7.5).
    """
    duty = with_rotor(req, rotor_inertia, motor.inertia)
    T, w = duty.torque, duty.speed
    t_peak = float(np.max(np.abs(T)))
    t_rms = duty.torque_rms
    w_peak = float(np.max(np.abs(w)))
    m = rules.torque_margin
    checks = {
        "peak_torque": Check("peak_torque", (1 + m) * t_peak, motor.peak_torque,
                             _margin(motor.peak_torque, t_peak), motor.peak_torque >= (1 + m) * t_peak, "N m"),
        "rms_torque": Check("rms_torque", (1 + rules.rms_margin) * t_rms, motor.rated_torque,
                            _margin(motor.rated_torque, t_rms),
                            motor.rated_torque >= (1 + rules.rms_margin) * t_rms, "N m"),
        "max_speed": Check("max_speed", (1 + rules.speed_margin) * w_peak, motor.max_speed,
                           _margin(motor.max_speed, w_peak),
                           motor.max_speed >= (1 + rules.speed_margin) * w_peak, "rad/s"),
    }
    load = np.asarray(load, float)
    if motor.inertia > 0:
        ratio = float(np.max(load)) / motor.inertia
        checks["inertia_ratio"] = Check("inertia_ratio", ratio, rules.max_inertia_ratio,
                                        _margin(rules.max_inertia_ratio, ratio),
                                        ratio <= rules.max_inertia_ratio or not inertia_check, "-")
    else:
        raise InputError(f"motor[{motor.name!r}].inertia", 0.0,
                         "must be > 0 for the load-to-rotor inertia ratio")
    limit = motor.peak_torque_limit(w, np.sign(T))
    abs_t = np.abs(T)
    moving = abs_t > 0
    if moving.any():
        ratios = limit[moving] / abs_t[moving]
        k = int(np.argmin(ratios))
        env = Check("envelope", float((1 + m) * abs_t[moving][k]), float(limit[moving][k]),
                    float(ratios[k] - 1.0), bool(ratios[k] - 1.0 >= m), "N m")
    else:
        env = Check("envelope", 0.0, motor.peak_torque, float("inf"), True, "N m")
    checks["envelope"] = env
    return MotorCheck(motor, duty, checks,
                      regeneration(duty, motor, period, rules.capacitor_energy))


def select_motor(req: DriveRequirement, rotor_inertia: float, load, catalogue: Catalogue,
                 period: float, rules: SizingRules = SizingRules(),
                 inertia_check: bool = True, drive: str = "servo") -> Selection:
    """The smallest motor of ``catalogue`` (by ``rules.order``) that passes every check,
    each candidate evaluated with its own rotor inertia (:func:`check_motor`), among the
    motors whose ``role`` lets them drive ``drive`` ("servo" or "constant-speed";
    :meth:`~hymac.drives.catalogue.MotorEntry.may_drive`: a dc shunt motor is no servo)."""
    motors = catalogue.ordered(rules.order)
    tried = [check_motor(req, rotor_inertia, load, m, period, rules, inertia_check)
             for m in motors if m.may_drive(drive)]
    chosen = next((c for c in tried if c.passed), None)
    return Selection(chosen, tried, tuple(m.name for m in motors if not m.may_drive(drive)))
