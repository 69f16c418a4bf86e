"""Two-input (two-degree-of-freedom) linkages: the output as a function of the
constant-speed and the servo input angle (:mod:`.base`).

Realisations: :class:`DifferentialLinkage` (a differential followed by a one-degree-of-
freedom linkage, the thesis' arrangement), :class:`FiveBar` (the hybrid five-bar) and
:class:`SevenLinkPress` (the five-bar loop with a slider dyad, Kütük & Dülger 2016).
"""

from hymac.linkage.two_input.base import (Body, InputTorques, MassMatrix, OutputDerivatives,
                                          PlanarState, PlanarTwoInput, TwoInputLinkage,
                                          TwoInputMotion, input_torques, kinetic_energy,
                                          velocity_terms)
from hymac.linkage.two_input.differential import DifferentialLinkage, differential_machine
from hymac.linkage.two_input.five_bar import FiveBar, LoopJacobians
from hymac.linkage.two_input.masses import LinkMass
from hymac.linkage.two_input.path import ClosedPath, follow_path
from hymac.linkage.two_input.seven_link import SevenLinkPress

__all__ = ["Body", "InputTorques", "MassMatrix", "OutputDerivatives", "PlanarState",
           "PlanarTwoInput", "TwoInputLinkage", "TwoInputMotion", "input_torques",
           "kinetic_energy", "velocity_terms", "DifferentialLinkage", "differential_machine", "FiveBar",
           "LoopJacobians", "LinkMass", "ClosedPath", "follow_path", "SevenLinkPress"]
