"""Arrangements: which differential member each motor drives.

=============  ==========================  ==========================  =====================
arrangement    constant-speed motor        servo-motor                 crank speed
=============  ==========================  ==========================  =====================
hybrid         casing, through the belt    sleeve                      (1-rho) g w_1 + rho w_2
programmable   absent (casing held still)  sleeve                      rho w_2
reversed       sleeve                      casing, through the belt    rho w_1 + (1-rho) g w_2
constant       casing, through the belt    absent (sleeve held still)  (1-rho) g w_1
=============  ==========================  ==========================  =====================

``hybrid`` is the thesis rig (1.2, eq. 4.5); ``programmable`` is the "programmable drive only"
of chapter 7 (the same rig with the casing held still); ``reversed`` is the alternative
configuration of 9.2(iii).  The motor that drives the casing through the belt carries the
annulus inertia reflected to its shaft, J_a g^2 (eq. 4.2).
"""

from __future__ import annotations

from dataclasses import dataclass

from hymac.drivetrain.differential import Differential
from hymac.errors import InputError

__all__ = ["ARRANGEMENTS", "Coupling", "coupling"]

ARRANGEMENTS = ("hybrid", "programmable", "reversed", "constant")


@dataclass(frozen=True)
class Coupling:
    """How the two motors reach the crank in one arrangement.

    The crank speed is ``w_3 = k_constant * w_1 + k_servo * w_2`` (w_1 the constant-speed
    motor, w_2 the servo) and each motor carries ``inertia_*`` on its own shaft (rotor plus
    the reflected annulus when it drives the casing).

    Attributes
    ----------
    arrangement : str
        One of :data:`ARRANGEMENTS`.
    k_constant, k_servo : float
        Velocity ratios crank/motor; 0 for an absent motor. [-]
    inertia_constant, inertia_servo : float
        Inertia on each motor shaft. [kg m^2]
    constant_member, servo_member : str or None
        ``"casing"`` (through the belt), ``"sleeve"`` or None (absent).
    differential : Differential
        The gear the coupling was built from.
    """

    arrangement: str
    k_constant: float
    k_servo: float
    inertia_constant: float
    inertia_servo: float
    constant_member: str | None
    servo_member: str | None
    differential: Differential

    @property
    def constant_present(self) -> bool:
        return self.constant_member is not None

    @property
    def servo_present(self) -> bool:
        return self.servo_member is not None

    def member_speed(self, member: str, motor_speed):
        """Speed of the differential member driven by a motor at ``motor_speed``. [rad/s]"""
        return motor_speed * (self.differential.belt_ratio if member == "casing" else 1.0)

    def member_to_motor_ratio(self, member: str | None) -> float:
        """Torque on the motor shaft per unit torque on the member (the belt ratio g for the
        casing, 1 for the sleeve, 0 when absent). [-]"""
        if member is None:
            return 0.0
        return self.differential.belt_ratio if member == "casing" else 1.0


def coupling(differential: Differential, constant_motor_inertia: float,
             servo_inertia: float, arrangement: str = "hybrid") -> Coupling:
    """The :class:`Coupling` of ``arrangement`` for a differential and two motor inertias.

    Parameters
    ----------
    differential : Differential
        rho, g and J_a.
    constant_motor_inertia, servo_inertia : float
        Rotor inertias J_m and J_s (with the parts turning at rotor speed). [kg m^2]
    arrangement : str
        One of :data:`ARRANGEMENTS`.
    """
    rho, g, ja = differential.basic_ratio, differential.belt_ratio, differential.annulus_inertia
    k_casing, k_sleeve = (1.0 - rho) * g, rho
    casing_load = ja * g * g
    if arrangement == "hybrid":
        args = (k_casing, k_sleeve, constant_motor_inertia + casing_load, servo_inertia,
                "casing", "sleeve")
    elif arrangement == "programmable":
        args = (0.0, k_sleeve, 0.0, servo_inertia, None, "sleeve")
    elif arrangement == "reversed":
        args = (k_sleeve, k_casing, constant_motor_inertia, servo_inertia + casing_load,
                "sleeve", "casing")
    elif arrangement == "constant":
        args = (k_casing, 0.0, constant_motor_inertia + casing_load, 0.0, "casing", None)
    else:
        raise InputError("arrangement", arrangement, f"must be one of {', '.join(ARRANGEMENTS)}")
    return Coupling(arrangement, *args, differential=differential)
