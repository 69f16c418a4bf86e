"""Split a crank motion into the constant-speed and servo inputs of an arrangement, and
find what each motor must deliver (thesis 3.4, 6.3, 7.4).

For crank motion theta_3(t) and a constant-speed motor at w_1 (theta_1 = w_1 t)::

    theta_2 = (theta_3 - theta_3(0) - k_1 w_1 t) / k_2       (eq. 4.5 integrated)
    w_2     = (w_3 - k_1 w_1) / k_2,     alpha_2 = alpha_3 / k_2

with k = (k_1, k_2) the crank/motor velocity ratios of the arrangement.  A periodic servo
command needs a zero mean servo speed over the cycle, so by default
``w_1 = 2 pi n / (period k_1)`` with n the crank revolutions per cycle (rig README:
150.6 rad/s for R-R at 300 ms, 75.3 rad/s for the 600 ms motions).

About the thesis' servo angle: its figures 3.9-3.11 plot the servo's *share of the crank
angle*, rho * theta_2, and section 3.4 multiplies it by 1/rho to get the command points.
hymac reports the motor angle theta_2 itself (the command), and the share as
``servo_share``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hymac.analysis.requirements import DriveRequirement, drive_requirement
from hymac.drivetrain.arrangement import Coupling
from hymac.drivetrain.differential import member_torques
from hymac.errors import InputError

__all__ = ["ArrangementResult", "ideal_constant_speed", "analyse_arrangement"]


@dataclass(frozen=True)
class ArrangementResult:
    """Inputs and requirements of one arrangement for one crank motion.

    Attributes
    ----------
    coupling : Coupling
        The arrangement's velocity ratios and inertias.
    constant_speed : float
        Speed of the constant-speed motor (0 if absent). [rad/s]
    servo, constant_speed_motor : DriveRequirement or None
        None where the arrangement has no such motor.
    crank_share_constant, crank_share_servo : ndarray
        The parts k_1 theta_1 and k_2 theta_2 of the crank angle (thesis figs. 3.9-3.11). [rad]
    casing_torque, sleeve_torque : ndarray
        External torques on the differential members. [N m]
    differential_power : dict of ndarray
        Powers into the differential through the casing, the sleeve and the shaft
        (thesis 6.3 convention; they sum to the loss, 0 when lossless). [W]
    follows_design : bool
        False for ``constant``, which cannot make a non-uniform motion.
    """

    coupling: Coupling
    constant_speed: float
    servo: DriveRequirement | None
    constant_speed_motor: DriveRequirement | None
    crank_share_constant: np.ndarray
    crank_share_servo: np.ndarray
    casing_torque: np.ndarray
    sleeve_torque: np.ndarray
    differential_power: dict
    follows_design: bool = True

    @property
    def differential_loss(self) -> np.ndarray:
        """Power lost in the differential, P_c + P_s + P_3 (eq. 6.12). [W]"""
        p = self.differential_power
        return p["casing"] + p["sleeve"] + p["shaft"]


def ideal_constant_speed(coupling: Coupling, revolutions: float, period: float) -> float:
    """Constant-speed motor speed that makes the servo command periodic,
    w_1 = 2 pi n / (period k_1). [rad/s]"""
    if coupling.k_constant == 0.0:
        return 0.0
    return 2.0 * math.pi * revolutions / (period * coupling.k_constant)


def analyse_arrangement(coupling: Coupling, t, theta3, omega3, alpha3, crank_torque,
                        period: float, revolutions: float,
                        constant_speed: float | None = None) -> ArrangementResult:
    """Split the crank motion between the motors of ``coupling`` and size both motors.

    With no servo (``constant``) the crank cannot make a designed motion: pass the uniform
    crank motion at the mean speed (thesis fig. 2.2, dotted) and its torque; the result is
    marked ``follows_design = False``.

    Parameters
    ----------
    coupling : Coupling
        The arrangement.
    t, theta3, omega3, alpha3 : ndarray
        Crank motion on an equally spaced grid over one period. [s, rad, rad/s, rad/s^2]
    crank_torque : ndarray
        Inverse-dynamics torque the crank needs, J theta'' + 1/2 J' theta'^2 (+ load). [N m]
    period : float
        Cycle time. [s]
    revolutions : float
        Crank revolutions per cycle. [-]
    constant_speed : float or None
        Constant-speed motor speed; None for :func:`ideal_constant_speed`. [rad/s]
    """
    t = np.asarray(t, float)
    d = coupling.differential
    w1 = ideal_constant_speed(coupling, revolutions, period) if constant_speed is None \
        else float(constant_speed)
    if not coupling.constant_present:
        w1 = 0.0
    elif not coupling.servo_present and w1 == 0.0:
        raise InputError("constant_speed", w1, "must be > 0 for the constant arrangement")
    k1, k2 = coupling.k_constant, coupling.k_servo
    theta1 = w1 * t
    share_constant = k1 * theta1
    speeds = {"casing": np.zeros_like(t), "sleeve": np.zeros_like(t)}   # held members: 0
    if coupling.constant_present:
        speeds[coupling.constant_member] = np.full_like(
            t, coupling.member_speed(coupling.constant_member, w1))
    if coupling.servo_present:
        share_servo = theta3 - theta3[0] - share_constant
        omega2 = (omega3 - k1 * w1) / k2
        speeds[coupling.servo_member] = coupling.member_speed(coupling.servo_member, omega2)
    else:          # the constant-speed motor alone: the caller passes the uniform motion
        share_servo = np.zeros_like(t)
    t_casing, t_sleeve = member_torques(crank_torque, speeds["casing"], speeds["sleeve"],
                                        d.basic_ratio, d.efficiency)
    member_t = {"casing": t_casing, "sleeve": t_sleeve}
    servo = constant = None
    if coupling.servo_present:
        servo = drive_requirement("servo", t, share_servo / k2, omega2, alpha3 / k2,
                                  member_t[coupling.servo_member], coupling.inertia_servo,
                                  coupling.member_to_motor_ratio(coupling.servo_member))
    if coupling.constant_present:
        constant = drive_requirement(
            "constant_speed_motor", t, theta1, np.full_like(t, w1), np.zeros_like(t),
            member_t[coupling.constant_member], coupling.inertia_constant,
            coupling.member_to_motor_ratio(coupling.constant_member))
    powers = {"casing": t_casing * speeds["casing"], "sleeve": t_sleeve * speeds["sleeve"],
              "shaft": -np.asarray(crank_torque) * omega3}
    return ArrangementResult(coupling, w1, servo, constant, share_constant, share_servo,
                             t_casing, t_sleeve, powers, follows_design=coupling.servo_present)
