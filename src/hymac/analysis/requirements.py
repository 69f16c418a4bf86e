"""What a motor must deliver: torque, speed and power figures over one cycle.

These are the figures a drive is sized by (FIELD.md: peak torque, RMS torque against the
continuous rating, maximum speed, motoring and regenerating power, braking energy per cycle,
four-quadrant operation) and those the thesis compares in 7.4 (peak torques, speeds, powers).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hymac.results.extremes import Range
from hymac.results.figures import QUADRANTS  # re-exported: one definition

__all__ = ["DriveRequirement", "drive_requirement", "QUADRANTS"]


@dataclass(frozen=True)
class DriveRequirement:
    """Time histories and cycle figures of one motor in one arrangement.

    All arrays are sampled on the same equally spaced grid over one period (end point
    excluded), so means and integrals are exact rectangle sums of a periodic signal.

    Attributes
    ----------
    name : str
        ``"servo"`` or ``"constant_speed_motor"``.
    t : ndarray
        Sample times. [s]
    angle, speed, acceleration : ndarray
        Motor shaft motion. [rad], [rad/s], [rad/s^2]
    torque : ndarray
        Torque the motor must generate (inertia of its own shaft included). [N m]
    power : ndarray
        Mechanical power delivered by the motor, torque * speed; > 0 motoring, < 0
        regenerating. [W]
    inertia : float
        Inertia on the motor shaft. [kg m^2]
    extremes : dict
        ``{"torque", "speed", "acceleration", "power": Range}``: the motion's extremes
        (:mod:`hymac.analysis.extremes`; exact, or sampled with their sampling); empty when
        not computed, and the figures then come from the samples.
    jumps : list of Jump
        Where torque, acceleration or power jump (at knots), both one-sided values.
    integrals : dict
        The cycle integrals of the motion itself where the analysis has them
        (:mod:`hymac.analysis.quadrature`): ``torque_rms``, ``energy_motoring``,
        ``energy_regenerating`` and ``integration`` (the rule and its bound); empty: the
        samples' (trapezoid).
    """

    name: str
    t: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray
    torque: np.ndarray
    power: np.ndarray
    inertia: float
    extremes: dict = field(default_factory=dict)
    jumps: list = field(default_factory=list)
    integrals: dict = field(default_factory=dict)

    @property
    def step(self) -> float:
        return float(self.t[1] - self.t[0])

    def figures(self):
        """The cycle figures of this drive (:func:`hymac.results.figures.drive_figures`:
        one integration rule for every command); exact extremes where the analysis has
        them (``extremes``), else the samples'."""
        from hymac.results.figures import drive_figures
        return drive_figures(self.t, self.torque, self.speed, self.acceleration, periodic=True,
                             period=len(self.t) * self.step, inertia=self.inertia,
                             extremes=self.extremes or None, integrals=self.integrals or None)

    @property
    def torque_rms(self) -> float:
        """RMS (thermal) torque over the cycle. [N m]"""
        return self.figures().torque_rms

    @property
    def energy_motoring(self) -> float:
        """Energy the motor delivers per cycle, integral of max(P, 0). [J]"""
        return self.figures().energy_motoring

    @property
    def energy_regenerating(self) -> float:
        """Energy the motor takes back per cycle (braking), integral of max(-P, 0);
        a positive number. [J]"""
        return self.figures().energy_regenerating

    def quadrant_shares(self) -> dict[str, float]:
        """Time share of the cycle spent in each torque-speed quadrant (:data:`QUADRANTS`)."""
        return self.figures().quadrants

    def range(self, quantity: str) -> Range | None:
        """The :class:`~hymac.results.extremes.Range` of ``"torque"``, ``"speed"``,
        ``"acceleration"`` or ``"power"`` (None if the extremes were not computed)."""
        return self.extremes.get(quantity)

    def metrics(self) -> dict:
        """The figures of ``summary.json`` (units in the key names): :meth:`figures` (min/max
        from :attr:`extremes`, each with how it was obtained) and the :attr:`jumps`; where
        the energies hold the impulse work at velocity jumps
        (:func:`hymac.analysis.two_input_balance.with_jump_energies`), ``energy_J``'s
        ``at_velocity_jumps`` gives that part of them."""
        out = {**self.figures().to_dict(), "jumps": [j.to_dict() for j in self.jumps]}
        g = self.integrals or {}
        if "jump_energy_motoring" in g:
            out["energy_J"]["at_velocity_jumps"] = {
                "motoring": float(g["jump_energy_motoring"]),
                "regenerating": float(g["jump_energy_regenerating"])}
        return out


def drive_requirement(name, t, angle, speed, acceleration, member_torque, inertia,
                      member_ratio) -> DriveRequirement:
    """Motor torque and power from its motion and the torque it must put on its member.

    ``T = J * acceleration + member_ratio * member_torque`` — the motor's own shaft inertia
    plus the torque on the differential member reflected through the belt (``member_ratio``
    = g for the casing, 1 for the sleeve); this is Q_i of M q'' = Q - ... (rig README) for a
    prescribed motion.

    Parameters
    ----------
    t, angle, speed, acceleration : array_like
        Motor motion on the sample grid. [s], [rad], [rad/s], [rad/s^2]
    member_torque : array_like
        External torque the drive applies to its differential member. [N m]
    inertia : float
        Inertia on the motor shaft. [kg m^2]
    member_ratio : float
        Torque on the motor per unit torque on the member. [-]
    """
    acceleration = np.asarray(acceleration, float)
    speed = np.asarray(speed, float)
    torque = inertia * acceleration + member_ratio * np.asarray(member_torque, float)
    return DriveRequirement(name=name, t=np.asarray(t, float), angle=np.asarray(angle, float),
                            speed=speed, acceleration=acceleration, torque=torque,
                            power=torque * speed, inertia=float(inertia))
