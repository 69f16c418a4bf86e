"""The seven-link hybrid press: the five-bar loop with a slider dyad (the layout of Kütük &
Dülger 2016: constant-speed motor on one crank, servo on the other, the ram as output).

Links: ground, two cranks, two couplers (the five-bar loop of :mod:`.five_bar`), a
connecting rod from the loop's output point ``P`` to the ram pin ``G``, and the ram sliding
on a vertical guide ``x = x_g`` below ``P``; 7 links, 7 revolute joints and one prismatic:
``3 (7 - 1) - 2 * 8 = 2`` degrees of freedom.

Rod dyad, with the rod angle ``psi`` (``G = P + c e(psi)``, ``-pi < psi < 0``)::

    c cos psi = x_g - P_x                   y_G = P_y + c sin psi
    psi'  = P_x' / (c sin psi)               y_G'  = P_y' + c cos psi psi'
    psi'' = (P_x'' - c cos psi psi'^2) / (c sin psi)
    y_G'' = P_y'' + c (cos psi psi'' - sin psi psi'^2)

It assembles while ``|x_g - P_x| < c`` and is singular at ``sin psi = 0`` (rod horizontal,
perpendicular to the guide).  From ``y_G' = e(psi) . P' / sin psi`` the ram's leverages are::

    du/dq_k = -e(psi) . dP/dq_k / sin psi                                          (G)

so (a) as ``sin psi -> 0`` they grow without bound: the rod pushes the ram across its guide,
the ram is not held by the loop (the dyad's singularity: the rod force ``F / sin psi`` and
the input torques unbounded); the rod's *transmission angle*, between the rod and the
guide's normal, ``mu = asin |sin psi|`` (90 deg: the rod along the guide, all of its force
drives the ram), is its measure (:meth:`SevenLinkPress.rod_transmission`); (b) an input's
leverage vanishes where the rod is perpendicular to the pin's velocity by that input (or
that column of ``dP/dq`` vanishes, the loop's type I): the ram stalls for it, the press's
dead centre of that crank, as a slider-crank's crank in line with its rod.
The output is the ram's downward travel, ``u = -y_G - u_0``, so that a motion law with
``x`` from the top dead centre down (``0 <= x <= stroke``) prescribes it directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hymac._validate import finite, non_negative, positive
from hymac.linkage.two_input.base import Body, PlanarState, PlanarTwoInput
from hymac.linkage.two_input.five_bar import FiveBar, LoopJacobians
from hymac.linkage.two_input.masses import LinkMass, link_bodies

__all__ = ["SevenLinkPress"]


@dataclass(frozen=True)
class SevenLinkPress(PlanarTwoInput):
    """Five-bar loop + connecting rod + ram (module docstring).

    Parameters
    ----------
    loop : FiveBar
        The loop; its output point ``P`` is the rod's upper pin (its own output fields are
        not used).
    rod : float
        ``c``, rod length P -> G. [m]
    guide : float
        ``x_g``, the guide line's x coordinate. [m]
    rod_mass : LinkMass
        Of the rod (first joint P).
    ram_mass : float
        Ram (slider) mass. [kg]
    output_origin : float
        ``u_0``. [m]
    """

    loop: FiveBar
    rod: float
    guide: float = 0.0
    rod_mass: LinkMass = field(default_factory=LinkMass)
    ram_mass: float = 0.0
    output_origin: float = 0.0

    output_point = "G"
    output_direction_vector = (0.0, -1.0)

    def __post_init__(self):
        positive("rod", self.rod, "m")
        finite("guide", self.guide)
        non_negative("ram_mass", self.ram_mass, "kg")
        finite("output_origin", self.output_origin)

    @property
    def gravity(self) -> float:
        """The loop's gravitational acceleration along -y. [m/s^2]"""
        return self.loop.gravity

    @property
    def mass_model(self) -> str:
        return self.loop.mass_model

    def state(self, q1, q2, w1=0.0, w2=0.0, a1=0.0, a2=0.0) -> PlanarState:
        points, angles = self.loop.loop_state(q1, q2, w1, w2, a1, a2)
        P, Pd, Pdd = points["P"]
        c = self.rod
        with np.errstate(invalid="ignore", divide="ignore"):
            cp = (self.guide - P[0]) / c
            sp_ = np.where(np.abs(cp) < 1.0, -np.sqrt(np.clip(1.0 - cp * cp, 0.0, None)), np.nan)
            psi = np.arctan2(sp_, cp)
            psid = Pd[0] / (c * sp_)
            psidd = (Pdd[0] - c * cp * psid ** 2) / (c * sp_)
        y, yd = P[1] + c * sp_, Pd[1] + c * cp * psid
        ydd = Pdd[1] + c * (cp * psidd - sp_ * psid ** 2)
        zero = np.zeros_like(y)
        G = (np.stack([zero + self.guide, y]), np.stack([zero, yd]), np.stack([zero, ydd]))
        points = dict(points, G=G)
        angles = dict(angles, rod=(psi, psid, psidd))
        return PlanarState(points, angles)

    def bodies(self) -> list:
        out = self.loop.loop_bodies()
        out += link_bodies("rod", self.rod_mass, self.rod, ("P", "G"), "rod", self.mass_model)
        if self.ram_mass:
            out.append(Body("ram", self.ram_mass, 0.0, ("G", "G"), 0.0, None))
        return out

    def loop_jacobians(self, q1, q2) -> LoopJacobians:
        """The loop's singularity measures (:meth:`FiveBar.loop_jacobians`)."""
        return self.loop.loop_jacobians(q1, q2)

    def rod_sine(self, q1, q2) -> np.ndarray:
        """``-sin psi`` in (0, 1]: 0 with the rod horizontal, perpendicular to the guide
        (the dyad's singularity, eq. (G) of :mod:`.seven_link`). [-]"""
        return -np.sin(self.state(q1, q2).angles["rod"][0])

    def rod_transmission(self, q1, q2) -> np.ndarray:
        """The rod's transmission angle ``mu = asin(-sin psi)`` between the rod and the
        guide's normal: 90 deg with the rod along the guide, 0 perpendicular to it
        (module docstring). [rad]"""
        return np.arcsin(np.clip(self.rod_sine(q1, q2), 0.0, 1.0))

    def assembles(self, q1, q2) -> np.ndarray:
        return np.isfinite(self.state(q1, q2).points["G"][0][1])
