"""The dc-driven closed loop of the differential machine (a rig: the thesis' slider-crank
behind its differential) on the two-input route -- the machine ``hymac simulate`` runs.

The equations are those of :mod:`hymac.simulation.two_input_dc` ((E1)-(E3): Lagrange with
the armature circuits on the crank shares ``q = (q1, q2)``, ``q_k = k_k theta_k``, motor
``k`` at ``n_k q_k'``, ``n_k = 1/k_k``), and so is the loop: the dc kernel
(:func:`hymac.simulation.two_input_dc_kernel.run_dc_loop`) on the differential branch of
:func:`hymac.linkage.two_input.compiled.direct_terms_acc` (the slider-crank's closed forms
at ``theta_3 = theta_0 + k1 q1 + k2 q2``; a rig's four-bar, which those terms do not
cover, runs its own kernel without a load: :mod:`.two_input_dc_differential_linkage`)::

    M = diag(n1^2 J_1, n2^2 J_2) + J(theta_3) k k^T,     c = 1/2 J' w_3^2 k,
    u = x(theta_3),  u_i = x' k_i,  u_vv = x'' w_3^2     (w_3 = k1 q1' + k2 q2')

A process load on the slider (``[motions.<name>.load]``, a
:class:`~hymac.motion.spec.ProcessLoad`) is the dc loop's: the switched (Filippov) force of
:mod:`hymac.simulation.two_input_load` on ``u``, its regions and switches located inside
the RK4 step by :mod:`hymac.simulation.two_input_switching` through the dc kernel's
``model_rhs`` / ``model_load_state`` overloads, its work the state's quadrature
``W_ld = integral -F u' dt``; the amplifier's feed-forward (designed drives only: the
rig's law has none) takes the load at the state by default (``load_feedforward="state"``,
:mod:`hymac.simulation.two_input_load_feedforward`).

The motors are the rig's own (``[constant_speed_motor]``, ``[servo_motor]``).  By default
the drives are the rig's as ``hymac simulate`` drives them (:func:`rig_dc_drives`): the
plant of :func:`hymac.simulation.cases.motion_setup` -- the shunt motor at the constant
armature voltage ``Kg1`` of ``[gains.<motion>]`` (thesis eq. 4.12), the servo amplifier's
law ``V2 = Kg2 (theta_2c - theta_2) + Kv2 (w_2c - w_2)`` (eq. 4.14) without a
feed-forward, its voltage limit and friction -- on the electronic cam (``hymac simulate
--command cam``, the default), with no flywheel.  A motion without ``[gains.<motion>]``
runs the designed drives of :func:`~hymac.simulation.two_input_dc.design_dc_drives` with
the rig's motors.

What differs from ``hymac simulate``, by construction: the coordinates (crank shares
against motor angles: the same motion), the servo command's interpolation (here the
two-input analysis' periodic cubic spline of the servo motion in the constant-speed
crank's phase, there a linear look-up in a 180-point table), the RK4 step (here at least
two steps a servo armature time constant, there ten a 180th of the cycle or more), the
start (here running, the armatures steady; there at rest or running with the no-load
current) and the process load: here the force ``F(x, sign x')`` of the load's table at the
slider's state, its switches located (a stick where the slider stops on a loaded piece);
there a crank torque ``F(x(theta), x'(theta)) x'(theta)`` tabulated on 1440 intervals of
the crank angle and interpolated linearly (:func:`hymac.simulation.cases.process_load_profile`:
the load's step at a table end spread over one interval, its sign by the crank's
direction).  ``tests/linkage/two_input/test_simulation_dc_differential.py`` and
``tests/linkage/two_input/test_differential_load.py`` give both the same command and start
and measure the agreement.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, replace

import numpy as np

from hymac.errors import InputError
from hymac.simulation.two_input import SimulationResult
from hymac.simulation.two_input_dc import (DCDrives, DCSetup, _result, _run, dc_setup,
                                           design_dc_drives, energy_balance)

__all__ = ["rig_dc_drives", "DifferentialDCSetup", "differential_dc_setup",
           "simulate_differential_dc", "differential_energy_balance"]


def rig_dc_drives(machine, analysis) -> tuple[DCDrives, str]:
    """``(drives, law)``: the rig's dc drives for the motion of ``analysis`` (module
    docstring) and a sentence naming where they come from.

    Raises
    ------
    InputError
        ``machine`` is not a differential machine with its rig, or the rig's plant has
        crank friction (the two-input model has friction on the motor shafts only).
    """
    from hymac.simulation.cases import motion_setup

    rig = getattr(machine, "rig", None)
    if machine.kind != "differential" or rig is None:
        raise InputError("machine", machine.kind, "must be a differential machine built from "
                         "its rig (differential_machine(rig))")
    name = analysis.name
    if name not in rig.gains:
        drives = design_dc_drives(machine, analysis, rig.constant_speed_motor, rig.servo_motor,
                                  flywheel_inertia=0.0)
        return drives, (f"designed (the rig has no [gains.{name}]): V1 from the mean torque "
                        "at the design speed, PD gains of the 60 rad/s loop, feed-forward")
    # the plant only: the process load is the two-input loop's own (module docstring), not
    # hymac simulate's crank torque table (which refuses a crank that turns back)
    spec = rig.motions.get(name)
    if spec is not None and spec.load is not None:
        rig = replace(rig, motions={**rig.motions, name: replace(spec, load=None)})
    setup = motion_setup(rig, name, machine.arrangement or "hybrid", cam=True)
    plant = setup.plant
    if plant.viscous_crank or plant.coulomb_crank:
        raise InputError("crank friction", (plant.viscous_crank, plant.coulomb_crank),
                         "must be 0 for the two-input dc model (friction on the motor shafts)")
    drives = DCDrives(plant.constant_motor, plant.servo_motor, plant.supply_voltage,
                      plant.proportional_gain, plant.derivative_gain, feed_forward=False,
                      servo_voltage_limit=plant.servo_voltage_limit,
                      viscous_constant=plant.viscous_constant,
                      coulomb_constant=plant.coulomb_constant,
                      viscous_servo=plant.viscous_servo, coulomb_servo=plant.coulomb_servo,
                      coulomb_smoothing_speed=plant.coulomb_smoothing_speed)
    return drives, (f"the rig's [gains.{name}] as hymac simulate runs them: V1 = Kg1 = "
                    f"{plant.supply_voltage:.4g} V, Kg2 = {plant.proportional_gain:.4g} V/rad, "
                    f"Kv2 = {plant.derivative_gain:.4g} V s/rad, no feed-forward"
                    + "".join(f"; {n}" for n in setup.notes))


@dataclass(frozen=True)
class DifferentialDCSetup(DCSetup):
    """One dc run of the differential machine, from :func:`differential_dc_setup`: the dc
    set-up (:class:`~hymac.simulation.two_input_dc.DCSetup`, its ``base.compiled`` the
    differential's packed terms and the load's arrays) and the sentence ``law`` on the
    drives."""

    law: str = ""


def differential_dc_setup(machine, analysis, drives: DCDrives | None = None,
                          flywheel_inertia: float = 0.0, cycles: int = 3, samples: int = 360,
                          steps: int | None = None, y0=None, law: str = "",
                          load_feedforward: str = "state") -> DifferentialDCSetup:
    """Check the arguments of :func:`simulate_differential_dc` and build its set-up (for a
    linkage other than the slider-crank, a rig's four-bar: the
    :class:`~hymac.simulation.two_input_dc_differential_linkage.LinkageDCSetup` of its own
    kernel, without a process load).

    ``y0``: a start row (:data:`~.two_input_dc_kernel.DC_STATE`, the first six entries
    read) instead of the loop's (the design speed, the servo on its command, the
    armatures steady).
    """
    from hymac.linkage.two_input.compiled import is_differential
    from hymac.linkage.two_input.differential import DifferentialLinkage

    link = analysis.linkage
    if not isinstance(link, DifferentialLinkage):
        raise InputError("linkage", type(link).__name__, "must be a DifferentialLinkage")
    if drives is None:
        drives, law = rig_dc_drives(machine, analysis)
    if not is_differential(link):        # another linkage than the slider-crank: its kernel
        from hymac.simulation.two_input_dc_differential_linkage import linkage_dc_setup
        return linkage_dc_setup(machine, analysis, drives, flywheel_inertia, cycles, samples,
                                steps, y0, law)
    base = dc_setup(machine, analysis, drives, flywheel_inertia, cycles, samples, None, steps,
                    load_feedforward=load_feedforward)
    setup = DifferentialDCSetup(**{f.name: getattr(base, f.name)
                                   for f in dataclasses.fields(DCSetup)}, law=law)
    if y0 is not None:
        start = setup.y0.copy()
        start[:6] = np.asarray(y0, float)[:6]
        setup = dataclasses.replace(setup, y0=start)
    return setup


def differential_energy_balance(setup: DifferentialDCSetup, start, end, halved=None) -> dict:
    """The energy balance of :func:`hymac.simulation.two_input_dc.energy_balance` (the same
    entries; the differential's linkage has no potential energy: a horizontal slide)
    between state rows ``start`` and ``end`` [J]; ``halved``: the same interval at half the
    step, for the bound."""
    return energy_balance(setup, start, end, halved)


def simulate_differential_dc(machine, analysis, drives: DCDrives | None = None,
                             flywheel_inertia: float = 0.0, cycles: int = 3,
                             samples: int = 360, steps: int | None = None,
                             energy_bound: bool = True, y0=None,
                             load_feedforward: str = "state") -> SimulationResult:
    """Simulate ``cycles`` cycles of the dc-driven differential machine (module docstring),
    with the motion's process load (``machine.motions[analysis.name].load``) if it has one.

    Parameters
    ----------
    machine : TwoInputMachine
        Of kind ``"differential"``
        (:func:`~hymac.linkage.two_input.differential.differential_machine`).
    analysis : TwoInputAnalysis
    drives : DCDrives or None
        None: :func:`rig_dc_drives`.
    flywheel_inertia : float
        On the constant-speed motor's shaft (default none, as ``hymac simulate``). [kg m^2]
    cycles, samples, steps, energy_bound, load_feedforward
        As :func:`~hymac.simulation.two_input_dc.simulate_two_input_dc` (the load
        feed-forward acts only with drives that feed forward: not the rig's law).
    y0 : array_like or None
        :func:`differential_dc_setup`'s.

    Returns
    -------
    SimulationResult
        ``model == "dc"``; ``drives`` holds the drives and ``law``; ``load_switches`` the
        load's located switches of the last cycle (None without a load).
    """
    setup = differential_dc_setup(machine, analysis, drives, flywheel_inertia, cycles,
                                  samples, steps, y0, load_feedforward=load_feedforward)
    if not isinstance(setup, DifferentialDCSetup):       # another linkage (its kernel)
        from hymac.simulation.two_input_dc_differential_linkage import simulate_linkage_dc
        return simulate_linkage_dc(setup, energy_bound)
    out, start, end, switches = _run(setup)
    halved = None
    if energy_bound:
        _, s2, e2, _ = _run(setup, 2 * setup.steps)
        halved = (s2, e2)
    res = _result(setup, out, energy_balance(setup, start, end, halved), switches, end)
    return dataclasses.replace(res, drives={**res.drives, "law": setup.law})
