"""Controllers of the drives: the servo's PD position law (thesis eq. 4.9, 4.14) and the
closed-form response of the servo loop with the armature inductance neglected.

Servo alone (rest of the machine uncoupled, 4.4.2, eq. 4.24-4.25)::

    L I' + R I + Ke w = Kg (th_c - th) + Kv (w_c - w),      J th'' = Kt I

With L neglected, I = (Kg (th_c - th) + Kv (w_c - w) - Ke w) / R, so for a step command
(w_c = 0)::

    J th'' + Kt (Kv + Ke) / R th' + Kt Kg / R th = Kt Kg / R th_c

a second-order loop with::

    w_n  = sqrt(Kt Kg / (R J))
    zeta = (Kv + Ke) Kt / (2 R J w_n) = (Kv + Ke) / 2 * sqrt(Kt / (R J Kg))

For the rig's servo (R = 0.46 ohm, Kt = 0.244 N m/A, Ke = 0.2435 V s/rad, J_s = 0.0012
kg m^2) at Kg = 100 V/rad: w_n = 210 rad/s and zeta = 0.36, 0.68, 1.10 for Kv = 0.1, 0.4,
0.8 -- underdamped, less so, and just past critical, as the thesis describes (fig. 4.6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hymac._validate import non_negative, positive
from hymac.drives.dc_motor import DCMotor
from hymac.errors import InputError

__all__ = ["PDController", "pd_voltage", "ServoLoop", "servo_loop", "step_response"]


@dataclass(frozen=True)
class PDController:
    """Proportional-plus-derivative position law of eq. (4.14).

    Parameters
    ----------
    proportional_gain : float
        Kg. [V/rad]
    derivative_gain : float
        Kv. [V s/rad]
    voltage_limit : float
        Amplifier saturation; ``inf`` = none. [V]
    """

    proportional_gain: float
    derivative_gain: float
    voltage_limit: float = math.inf

    def __post_init__(self) -> None:
        non_negative("controller.proportional_gain", self.proportional_gain, "V/rad")
        non_negative("controller.derivative_gain", self.derivative_gain, "V s/rad")
        if not (self.voltage_limit > 0):
            raise InputError("controller.voltage_limit", self.voltage_limit, "must be > 0 V")

    def voltage(self, angle_command, speed_command, angle, speed):
        """Armature voltage Kg (th_c - th) + Kv (w_c - w), saturated, for
        ``angle_command`` [rad], ``speed_command`` [rad/s], ``angle`` [rad], ``speed``
        [rad/s]. [V]"""
        return pd_voltage(angle_command, speed_command, angle, speed, self.proportional_gain,
                          self.derivative_gain, self.voltage_limit)


def pd_voltage(angle_command, speed_command, angle, speed, kg, kv, limit=math.inf):
    """V = Kg (th_c - th) + Kv (w_c - w) clipped to +-``limit`` (eq. 4.14). [V]

    ``angle_command``, ``angle`` [rad]; ``speed_command``, ``speed`` [rad/s]; ``kg`` Kg
    [V/rad]; ``kv`` Kv [V s/rad]; ``limit`` [V].
    """
    v = kg * (np.asarray(angle_command) - angle) + kv * (np.asarray(speed_command) - speed)
    return np.clip(v, -limit, limit)


@dataclass(frozen=True)
class ServoLoop:
    """Closed-form second-order servo loop (L neglected).

    Attributes
    ----------
    natural_frequency : float
        w_n. [rad/s]
    damping_ratio : float
        zeta. [-]
    """

    natural_frequency: float
    damping_ratio: float

    @property
    def overshoot(self) -> float:
        """Fractional step overshoot exp(-pi zeta / sqrt(1 - zeta^2)); 0 if zeta >= 1. [-]"""
        z = self.damping_ratio
        return math.exp(-math.pi * z / math.sqrt(1 - z * z)) if z < 1 else 0.0

    @property
    def peak_time(self) -> float:
        """Time of the first peak pi / (w_n sqrt(1 - zeta^2)); inf if zeta >= 1. [s]"""
        z = self.damping_ratio
        return math.pi / (self.natural_frequency * math.sqrt(1 - z * z)) if z < 1 else math.inf


def servo_loop(motor: DCMotor, inertia: float, proportional_gain: float,
               derivative_gain: float) -> ServoLoop:
    """w_n and zeta of the PD servo loop with L neglected (module docstring).

    Parameters
    ----------
    motor : DCMotor
        R, Ke, Kt.
    inertia : float
        Everything on the servo shaft. [kg m^2]
    proportional_gain, derivative_gain : float
        Kg [V/rad], Kv [V s/rad].
    """
    j = positive("servo.inertia", inertia, "kg m^2")
    kg = positive("servo.proportional_gain", proportional_gain, "V/rad")
    kv = non_negative("servo.derivative_gain", derivative_gain, "V s/rad")
    wn = math.sqrt(motor.torque_constant * kg / (motor.resistance * j))
    zeta = (kv + motor.emf_constant) * motor.torque_constant / (2 * motor.resistance * j * wn)
    return ServoLoop(wn, zeta)


def step_response(loop: ServoLoop, t):
    """Unit-step response of the closed-form loop at times ``t`` [s] (from rest). [-]"""
    t = np.asarray(t, dtype=float)
    wn, z = loop.natural_frequency, loop.damping_ratio
    if z < 1:
        wd = wn * math.sqrt(1 - z * z)
        return 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    if z == 1:
        return 1 - np.exp(-wn * t) * (1 + wn * t)
    s = math.sqrt(z * z - 1)
    p1, p2 = -wn * (z - s), -wn * (z + s)
    return 1 + (p2 * np.exp(p1 * t) - p1 * np.exp(p2 * t)) / (p1 - p2)
