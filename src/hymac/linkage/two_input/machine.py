"""A two-input machine: a planar two-input linkage with its two drives and designed motions.

Only parameters live here (frozen dataclasses); :mod:`.analysis` computes with them and
:mod:`.config` builds them from TOML.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from hymac._validate import finite, non_negative, positive

__all__ = ["Drive", "TwoInputMachine"]


@dataclass(frozen=True)
class Drive:
    """A motor on a crank through a reduction.

    Parameters
    ----------
    inertia : float
        Inertia on the motor shaft (rotor, brake, flywheel for the constant-speed motor). [kg m^2]
    reduction : float
        ``n`` = motor speed / crank speed (> 0). [-]
    """

    inertia: float = 0.0
    reduction: float = 1.0

    def __post_init__(self):
        non_negative("inertia", self.inertia, "kg m^2")
        positive("reduction", self.reduction)


@dataclass(frozen=True)
class TwoInputMachine:
    """Everything :func:`~hymac.analysis.two_input.analyse_two_input` needs.

    Attributes
    ----------
    name : str
    kind : str
        ``"five_bar"``, ``"seven_link"`` or ``"differential"``
        (:func:`~hymac.linkage.two_input.differential.differential_machine`).
    linkage : FiveBar, SevenLinkPress or DifferentialLinkage
        Its output is measured per motion by the analysis
        (:meth:`~hymac.linkage.two_input.base.TwoInputLinkage.measured_from`).
    constant_speed_drive, servo_drive : Drive
        On crank 1 (``q1``) and crank 2 (``q2``).
    crank1_start : float
        Constant-speed crank angle at the motion's first sample. [rad]
    crank2_start : float
        Servo crank angle at the first sample, which fixes the output's origin: the output
        coordinate is measured so that ``u(crank1_start, crank2_start)`` is the motion's
        first position. [rad]
    motions : mapping of str to MotionSpec
    source : str
    paths : mapping of str to PathSpec
        Designed paths of the output point (five-bar only).
    servo_drive_spec, constant_drive_spec : ServoDrive, ConstantDrive or None
        The motors and their electronics of the ac closed loop
        (:mod:`hymac.simulation.two_input_ac`; the TOML's ``[servo]`` and
        ``[constant_drive]`` tables, :mod:`hymac.drives.machine_drives`); None: not given.
    rig : Rig or None
        The rig a ``"differential"`` machine was built from (its dc motors and drive gains
        run ``--drive dc`` as ``hymac simulate`` runs them,
        :mod:`hymac.simulation.two_input_dc_differential`); None for the planar linkages.
    arrangement : str
        The differential's arrangement (``"hybrid"``, ``"reversed"``); empty otherwise.
    """

    name: str
    kind: str
    linkage: object
    constant_speed_drive: Drive
    servo_drive: Drive
    crank1_start: float
    crank2_start: float
    motions: Mapping = field(default_factory=dict)
    source: str = ""
    paths: Mapping = field(default_factory=dict)
    servo_drive_spec: object = None
    constant_drive_spec: object = None
    rig: object = None
    arrangement: str = ""

    def __post_init__(self):
        finite("crank1_start", self.crank1_start)
        finite("crank2_start", self.crank2_start)
