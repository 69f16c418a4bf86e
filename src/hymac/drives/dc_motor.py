"""Parameters of a permanent-magnet / separately excited dc motor (armature control).

Armature circuit, thesis eq. (4.9)-(4.11)::

    L dI/dt + R I + Ke * w = V        Q = Kt * I

with w the shaft speed [rad/s], V the armature voltage [V] and Q the generated
(electromagnetic) torque [N m].
"""

from __future__ import annotations

from dataclasses import dataclass

from hymac._validate import non_negative, positive

__all__ = ["DCMotor", "speed_torque_characteristic"]


@dataclass(frozen=True)
class DCMotor:
    """A dc motor.

    Parameters
    ----------
    resistance : float
        Armature resistance R. [ohm]
    inductance : float
        Armature inductance L. [H]
    emf_constant : float
        Back-emf constant Ke. [V s/rad]
    torque_constant : float
        Torque constant Kt. [N m/A]
    inertia : float
        Rotor inertia, with the parts that turn at rotor speed. [kg m^2]
    rated_torque : float or None
        Continuous torque rating, if known. [N m]
    rated_speed : float or None
        Rated speed, if known. [rad/s]
    name : str
        Used in messages: the config section, e.g. ``"servo_motor"``.
    """

    resistance: float
    inductance: float
    emf_constant: float
    torque_constant: float
    inertia: float
    rated_torque: float | None = None
    rated_speed: float | None = None
    name: str = "motor"

    def __post_init__(self) -> None:
        n = self.name
        positive(f"{n}.resistance", self.resistance, "ohm")
        non_negative(f"{n}.inductance", self.inductance, "H")
        positive(f"{n}.emf_constant", self.emf_constant, "V s/rad")
        positive(f"{n}.torque_constant", self.torque_constant, "N m/A")
        non_negative(f"{n}.inertia", self.inertia, "kg m^2")
        if self.rated_torque is not None:
            positive(f"{n}.rated_torque", self.rated_torque, "N m")
        if self.rated_speed is not None:
            positive(f"{n}.rated_speed", self.rated_speed, "rad/s")

    def stall_torque(self, voltage: float) -> float:
        """Torque at zero speed for armature voltage ``voltage`` [V]: Kt V / R. [N m]"""
        return self.torque_constant * voltage / self.resistance

    def no_load_speed(self, voltage: float) -> float:
        """Speed at zero torque for armature voltage ``voltage`` [V]: V / Ke. [rad/s]"""
        return voltage / self.emf_constant

    def steady_torque(self, voltage: float, speed):
        """Steady-state torque-speed characteristic (thesis fig. 4.4):
        Q = Kt (V - Ke w) / R. [N m]"""
        return self.torque_constant * (voltage - self.emf_constant * speed) / self.resistance


def speed_torque_characteristic(motor: DCMotor, voltages, speeds):
    """Steady speed-torque lines of thesis fig. 4.4: Q = Kt (V - Ke w) / R for every voltage.

    Parameters
    ----------
    motor : DCMotor
    voltages : array_like, shape (m,)
        Armature voltages. [V]
    speeds : array_like, shape (n,)
        Shaft speeds. [rad/s]

    Returns
    -------
    ndarray, shape (m, n)
        Torque. [N m]
    """
    import numpy as np

    v = np.asarray(voltages, dtype=float)[:, None]
    w = np.asarray(speeds, dtype=float)[None, :]
    return motor.torque_constant * (v - motor.emf_constant * w) / motor.resistance
