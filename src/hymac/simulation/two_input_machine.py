"""One closed-loop run of a two-input machine, the same for ``hymac two-input --simulate``
and :func:`hymac.simulate_machine`: which drives, which integrator, and what the run's
result carries (the stroke check, the output error's accuracy, the last cycle's
periodicity).

*The drives* (:func:`plan_run`).  Asked for none, a run gets the ideal torque sources when
an option only they take is given (``kernel_table``, ``integrator``, ``tolerance``),
else today's ac drives when the machine's TOML has both ``[servo]`` and
``[constant_drive]`` (or both drives are given), else the thesis' dc motors.  Options of
another model are refused, naming the option.

*The run* (:func:`run_machine`).  The model's result, then
:func:`~hymac.simulation.two_input_stroke.checked_run` (the output leaving the designed
stroke or a dwell: a warning), for the ideal model at RK4
:func:`~hymac.simulation.two_input_stroke.output_accuracy` (the output error's
step-halving bound), and :func:`settling`.

*Periodicity* (:mod:`hymac.simulation.two_input_settling`).  A run starts at the design
state and is recorded over its last cycle only; its figures are those of a periodic steady
state only if that cycle has settled.  The runs one and two cycles shorter (and, where the
crank lags, one longer), recorded at every step, give the last crank turns, compared per
turn of the constant-speed crank (:func:`settling`).

*The load's engagement* (:mod:`hymac.simulation.two_input_load_engaged`).  A process load
that stays engaged where the design has it released (the output resting inside the band
the design leaves at a dwell), or is released where the design has it engaged, is a
warning, with the time the load acts and the work it takes against the design's (the
work over the energy balance's span, the last crank turn).

*Figures* (:mod:`hymac.simulation.two_input_peaks`,
:mod:`hymac.simulation.two_input_integrals`).  The run's printed extremes, RMS torques,
energies, quadrant shares, currents and voltages are those of its last crank turn in the
same every-step runs, not of the report's 360 samples: the settling check's "last" and the
run's figures are one value.  The output error's step-halving bound compares the last
turn's output error at every step of the run and of the run at half the step.  The ac
model's heating, dc buses and energy balance are the same turn's
(:func:`~hymac.simulation.two_input_ac_energy.turn_energy`), and so is the dc model's
energy balance (:func:`~hymac.simulation.two_input_dc_energy.turn_balance`), each
balance's step-halving bound from the run at half the step cut at the turn's instants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from hymac.errors import InputError       # numpy on first use: hymac.api imports this module
from hymac.simulation.two_input_settling import (DRIFT_FLOOR, SETTLE_SHARE,
                                                 SETTLE_STROKE_SHARE, Settling)

__all__ = ["MACHINE_DRIVES", "RunPlan", "plan_run", "run_machine", "settling", "Settling",
           "SETTLE_SHARE", "SETTLE_STROKE_SHARE", "DRIFT_FLOOR", "EVERY_STEP_SAMPLES"]

#: Drive models of a two-input run.
MACHINE_DRIVES = ("dc", "ac", "ideal")
@dataclass(frozen=True)
class RunPlan:
    """What :func:`run_machine` runs, decided by :func:`plan_run`.

    Attributes
    ----------
    drive : str
        One of :data:`MACHINE_DRIVES`.
    cycles : int
        Cycles simulated (the result holds the last).
    integrator : str
        ``"rk4"``, ``"dop853"`` or ``"dopri5"`` (the ideal model; the dc and ac models
        integrate by RK4).
    tolerance : float or None
        ``rtol = atol`` of the adaptive integrators (None: their default).
    kernel_table : int or None
        Cells a turn of the ideal model's tabulated linkage terms (None: exact terms).
    servo_drive, constant_drive : ServoDrive, ConstantDrive or None
        The ac model's drives (``constant_drive.kind == "dc"``: the PMSM cascade with the dc
        shunt motor ``dc_motor`` on the constant-speed crank).
    motors : dict
        The dc model's ``constant_motor`` / ``servo_motor`` (empty: the thesis rig's).
    bus : BusSpec or None
        The ac model's dc buses (:class:`~hymac.simulation.drive_energy.BusSpec`).
    dc_motor : DCMotor or None
        The mixed ac model's dc shunt motor.
    """

    drive: str
    cycles: int
    integrator: str = "rk4"
    tolerance: float | None = None
    kernel_table: int | None = None
    servo_drive: object = None
    constant_drive: object = None
    motors: dict | None = None
    bus: object = None
    dc_motor: object = None


def plan_run(machine, cycles: int, drive: str | None = None, *, integrator: str | None = None,
             tolerance: float | None = None, kernel_table: int | None = None, motors=None,
             servo_drive=None, constant_drive=None, servo_motor: str | None = None,
             constant_motor: str | None = None, constant_supply: str | None = None,
             drive_catalogue: str | None = None, bus_capacitance: float | None = None,
             chopper_ratio: float | None = None) -> RunPlan:
    """The :class:`RunPlan` of a run (module docstring); every error names the keyword.

    Parameters
    ----------
    machine : TwoInputMachine
    cycles : int
        1 ... :data:`~hymac.simulation.two_input.MAX_CYCLES`.
    drive : str or None
        One of :data:`MACHINE_DRIVES`; None: chosen as the module docstring says.
    integrator, tolerance, kernel_table
        The ideal model's (:func:`~hymac.simulation.two_input.simulate_two_input`).
    motors : str or Path or Rig or None
        The dc model: a rig (or rig TOML) whose ``[constant_speed_motor]`` and
        ``[servo_motor]`` are driven (None: the bundled thesis rig's); the mixed ac model
        (``[constant_drive] kind = "dc"``): the rig whose dc shunt motor drives crank 1.
    servo_drive, constant_drive : ServoDrive, ConstantDrive or None
        The ac model's drives (None: the machine TOML's ``[servo]`` / ``[constant_drive]``).
    servo_motor, constant_motor, constant_supply, drive_catalogue : str or None
        The ac model: overrides of the drives' catalogue motors, the induction motor's
        supply (``"mains"`` or ``"inverter"``) and the drive catalogue.
    bus_capacitance, chopper_ratio : float or None
        The ac model's dc bus (:class:`~hymac.simulation.drive_energy.BusSpec`; None: its
        defaults). [F, -]
    """
    import numpy as np

    from hymac.simulation.two_input import INTEGRATORS, MAX_CYCLES

    if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)) \
            or not 1 <= cycles <= MAX_CYCLES:
        raise InputError("cycles", cycles, f"must be a whole number in [1, {MAX_CYCLES}]")
    if drive is not None and drive not in MACHINE_DRIVES:
        raise InputError("drive", drive, f"must be one of {', '.join(MACHINE_DRIVES)}")
    if integrator is not None and integrator not in INTEGRATORS:
        raise InputError("integrator", integrator, f"must be one of {', '.join(INTEGRATORS)}")
    sd = servo_drive if servo_drive is not None else machine.servo_drive_spec
    cd = constant_drive if constant_drive is not None else machine.constant_drive_spec
    ideal_only = (("kernel_table", kernel_table), ("integrator", integrator),
                  ("tolerance", tolerance))
    ac_only = (("servo_drive", servo_drive), ("constant_drive", constant_drive),
               ("servo_motor", servo_motor), ("constant_motor", constant_motor),
               ("constant_supply", constant_supply), ("drive_catalogue", drive_catalogue),
               ("bus_capacitance", bus_capacitance), ("chopper_ratio", chopper_ratio))
    if drive is None:
        drive = ("ideal" if any(v is not None for _, v in ideal_only) else
                 "ac" if (sd is not None and cd is not None) else "dc")
    # mixed kinds: the PMSM cascade with the dc shunt motor ([constant_drive] kind = "dc")
    mixed = drive == "ac" and cd is not None and getattr(cd, "kind", None) == "dc"
    for group, model in ((ideal_only, "ideal"), (ac_only, "ac"), ((("motors", motors),), "dc")):
        if drive == model or (mixed and model == "dc"):
            continue
        for key, value in group:
            if value is not None:
                raise InputError(key, _shown(value), f"is for drive {model!r} (not {drive!r})")
    integrator = integrator or "rk4"
    if tolerance is not None and integrator == "rk4":
        raise InputError("tolerance", tolerance, "is for integrator 'dop853' or 'dopri5' (RK4 "
                         "runs at its fixed step)")
    if getattr(machine, "kind", None) == "differential":
        if motors is not None:
            raise InputError("motors", _shown(motors), "is for the five-bar and the press: the "
                             "differential machine runs its rig's own motors (drive 'dc') "
                             "or catalogue ac motors in their place (drive 'ac')")
        if mixed:
            raise InputError("constant_drive.kind", "dc", "the differential machine's dc "
                             "shunt motor runs with its rig's servo (drive 'dc'); drive 'ac' "
                             "puts an induction motor in its place")
        if drive == "ac":
            # the rig's ratings' motors where neither the TOML nor the caller names them
            # (simulation/two_input_ac_differential.py)
            from hymac.simulation.two_input_ac_differential import rig_ac_drives
            sd, cd = rig_ac_drives(machine, _servo(sd, servo_motor, drive_catalogue)
                                   if (sd is not None or servo_motor) else None,
                                   _constant(cd, constant_motor, constant_supply,
                                             drive_catalogue)
                                   if (cd is not None or constant_motor) else None,
                                   None if drive_catalogue is None else str(drive_catalogue))
    plan = RunPlan(drive, int(cycles), integrator, tolerance, kernel_table)
    if drive == "dc":
        return replace(plan, motors=_dc_motors(motors))
    if drive == "ac":
        plan = replace(plan, bus=_bus(bus_capacitance, chopper_ratio))
    if mixed:
        for key, value in (("constant_motor", constant_motor), ("constant_supply", constant_supply)):
            if value is not None:
                raise InputError(key, value, "is for an induction motor; the machine's "
                                 "[constant_drive] is the dc shunt motor (motors: a rig)")
        from hymac.config import load_rig
        rig = load_rig(None) if motors is None else None
        dc = (rig.constant_speed_motor if rig is not None
              else _dc_motors(motors)["constant_motor"])
        return replace(plan, servo_drive=_servo(sd, servo_motor, drive_catalogue),
                       constant_drive=cd, dc_motor=dc)
    if drive == "ac":
        return replace(plan, servo_drive=_servo(sd, servo_motor, drive_catalogue),
                       constant_drive=_constant(cd, constant_motor, constant_supply,
                                                drive_catalogue))
    return plan


def _shown(value):
    """A refused value as the error shows it: as given (a path as its text), else its type."""
    import os
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value if isinstance(value, (str, int, float)) else type(value).__name__


def _bus(capacitance, chopper_ratio):
    from types import SimpleNamespace

    from hymac.simulation.drive_command import bus_spec
    return bus_spec(SimpleNamespace(bus_capacitance=capacitance, chopper_ratio=chopper_ratio),
                    {"bus.capacitance": "bus_capacitance", "bus.chopper_ratio": "chopper_ratio"})


def _dc_motors(motors) -> dict:
    if motors is None:
        return {}
    from hymac.config import load_rig
    from hymac.rig import Rig
    if isinstance(motors, Rig):
        rig = motors
    else:
        try:
            rig = load_rig(motors)
        except InputError as e:
            if e.field != "config":
                raise
            raise InputError("motors", e.value, e.constraint) from None
    return dict(constant_motor=rig.constant_speed_motor, servo_motor=rig.servo_motor)


def _servo(sd, motor, catalogue):
    from hymac.drives.machine_drives import ServoDrive
    motor = motor or (sd.motor if sd is not None else None)
    if not motor:
        raise InputError("servo_drive", None, "drive 'ac' needs the servo's catalogue PMSM: "
                         "a servo_drive (ServoDrive) or servo_motor NAME, or a [servo] table "
                         "with motor = NAME in the machine's TOML")
    return replace(sd or ServoDrive("cascade", motor), motor=motor,
                   **({} if catalogue is None else {"catalogue": str(catalogue)}))


def _constant(cd, motor, supply, catalogue):
    from hymac.drives.machine_drives import SUPPLIES, ConstantDrive
    motor = motor or (cd.motor if cd is not None else None)
    if not motor:
        raise InputError("constant_drive", None, "drive 'ac' needs the induction motor's "
                         "catalogue name: a constant_drive (ConstantDrive) or constant_motor "
                         "NAME, or a [constant_drive] table with motor = NAME in the machine's "
                         "TOML")
    if supply is not None and supply not in SUPPLIES:
        raise InputError("constant_supply", supply, f"must be one of {', '.join(SUPPLIES)}")
    return replace(cd or ConstantDrive("induction", motor=motor), motor=motor,
                   **({} if catalogue is None else {"catalogue": str(catalogue)}),
                   **({} if supply is None else {"supply": supply}))


def _simulate(machine, analysis, plan: RunPlan, cycles: int, samples: int | None = None,
              energy_bound: bool = True):
    """The model's run of ``plan`` for ``cycles`` cycles (no checks added); ``samples``:
    the record's samples (None: the models' default, 360; the settling check's runs ask
    for every step, :func:`_every_step`, without the energy balance's half-step run);
    ``energy_bound=False``: without it too (the ac run's balance is bounded over its
    crank turn, :func:`run_machine`)."""
    kw = {} if samples is None else {"samples": samples}
    bound = {} if samples is None and energy_bound else {"energy_bound": False}
    if plan.drive == "dc" and getattr(machine, "kind", None) == "differential":
        # the rig's own motors and gains, as hymac simulate runs them
        from hymac.simulation.two_input_dc_differential import simulate_differential_dc
        return simulate_differential_dc(machine, analysis, cycles=cycles, **kw, **bound)
    if plan.drive == "dc":
        from hymac.simulation.two_input_dc import design_dc_drives, simulate_two_input_dc
        return simulate_two_input_dc(machine, analysis,
                                     design_dc_drives(machine, analysis, **(plan.motors or {})),
                                     cycles=cycles, **kw, **bound)
    if plan.drive == "ac" and getattr(machine, "kind", None) == "differential":
        # catalogue ac motors in place of the rig's dc motors, on the rig's shafts
        from hymac.simulation.two_input_ac_differential import simulate_differential_ac
        return simulate_differential_ac(machine, analysis, plan.servo_drive,
                                        plan.constant_drive, cycles=cycles, bus=plan.bus,
                                        **kw, **bound)
    if plan.drive == "ac":
        from hymac.simulation.two_input_ac import simulate_two_input_ac
        return simulate_two_input_ac(machine, analysis, plan.servo_drive, plan.constant_drive,
                                     cycles=cycles, bus=plan.bus, dc_motor=plan.dc_motor,
                                     **kw, **bound)
    from hymac.simulation.two_input import simulate_two_input
    tol = {} if plan.tolerance is None else {"tolerance": plan.tolerance}
    return simulate_two_input(machine, analysis, cycles=cycles, kernel_table=plan.kernel_table,
                              integrator=plan.integrator, **tol, **kw)


#: Most samples a model records a cycle (their ``samples`` limit): the ac models' record
#: at every current-loop sample, which the settling check reads. [-]
EVERY_STEP_SAMPLES = _MOST_SAMPLES = 20000


def _every_step(plan: RunPlan, sim) -> int:
    """The ``samples`` that record the run ``sim`` at every step: the ideal and dc models'
    steps a cycle (the dc model's steps are the most of ``samples`` and its own, so this
    keeps them); the ac models' current-loop samples (the most it records, capped by its
    samples' limit)."""
    if plan.drive == "ac":
        return _MOST_SAMPLES
    return int(min(sim.steps, _MOST_SAMPLES))


def run_machine(machine, analysis, plan: RunPlan):
    """Run ``plan`` on one analysed motion (module docstring).

    Returns
    -------
    SimulationResult
        The model's result with the stroke warnings, ``accuracy`` (the ideal model at RK4:
        an :class:`~hymac.simulation.two_input_stroke.OutputAccuracy`, else None) and
        ``settling`` (:class:`~hymac.simulation.two_input_settling.Settling`), its warnings
        added to ``warnings``, and ``peaks``
        (:class:`~hymac.simulation.two_input_peaks.TurnPeaks`, the last crank turn at every
        step), whose output error and speed fluctuation replace the samples'
        ``tracking_error`` and ``speed_fluctuation``, and ``integrals``
        (:class:`~hymac.simulation.two_input_integrals.TurnIntegrals`, the same turn's).
    """
    from hymac.simulation.two_input import MAX_CYCLES, simulate_two_input
    from hymac.simulation.two_input_integrals import last_turn_integrals
    from hymac.simulation.two_input_peaks import last_turn_peaks, last_turn_record
    from hymac.simulation.two_input_stroke import checked_run, output_accuracy

    # the dc and ac balances' half-step runs are cut at the last crank turn below (_energy)
    sim = checked_run(machine, analysis, _simulate(machine, analysis, plan, plan.cycles,
                                                   energy_bound=False))
    run, q1_start = _every_step_runs(machine, analysis, plan, sim)
    s = settling(machine, analysis, plan, sim, MAX_CYCLES, run=run)
    peaks = last_turn_peaks(run, plan.cycles, q1_start, MAX_CYCLES)
    accuracy = None
    if plan.drive == "ideal":
        # both output errors the last crank turn's at every step, as the printed one
        def halved(machine_, analysis_, steps, **options):
            runs = {}

            def run_h(c):
                if c not in runs:
                    runs[c] = simulate_two_input(machine_, analysis_, cycles=c, steps=steps,
                                                 samples=min(steps, _MOST_SAMPLES),
                                                 kernel_table=plan.kernel_table)
                return runs[c]
            pk = last_turn_peaks(run_h, plan.cycles, q1_start, MAX_CYCLES)
            half = run_h(plan.cycles)
            return half if pk is None else replace(half, tracking_error=pk.output_error_max)
        at = sim if peaks is None else replace(sim, tracking_error=peaks.output_error_max)
        accuracy = output_accuracy(machine, analysis, at, halved,
                                   every_step=peaks is not None)
    warn = () if s.settled else (s.warning(),)
    out = replace(sim, accuracy=accuracy, settling=s, warnings=tuple(sim.warnings) + warn)
    if peaks is None:
        return _load_engaged(machine, analysis, _energy(
            out, run, None, lambda: _simulate(machine, analysis, plan, plan.cycles)))
    # the printed figures are the last crank turn's at every step (module docstring)
    vmax = (getattr(sim, "drives", None) or {}).get("servo_voltage_limit_V")
    ig = last_turn_integrals(run, plan.cycles, q1_start, MAX_CYCLES, vmax)
    out = replace(out, peaks=peaks, tracking_error=peaks.output_error_max,
                  speed_fluctuation=peaks.speed_fluctuation, integrals=ig)
    if ig is not None:      # the rating warnings on the turn's figures (two_input_ratings)
        from hymac.simulation.two_input_ratings import turn_rating_warnings
        out = turn_rating_warnings(out, plan, peaks, ig)
    if getattr(out, "model", None) == "ac":     # the servo's rotor fit over the same turn
        from hymac.simulation.two_input_ac import turn_rotor_fit
        out = turn_rotor_fit(out, peaks, run, analysis.linkage)
    # the load's engagement with the load's work over the balance's span (the turn's)
    out = _energy(out, run, ig, lambda: _simulate(machine, analysis, plan, plan.cycles))
    return _load_engaged(machine, analysis, out, lambda: last_turn_record(
        run, plan.cycles, q1_start, MAX_CYCLES))


def _energy(sim, run, integrals, bounded):
    """``sim`` (made without its balance's half-step run) with its energy figures over
    the last crank turn of ``integrals``: the dc run's balance
    (:func:`~hymac.simulation.two_input_dc_energy.turn_balance`), the ac run's heating,
    bus figures and balance (:func:`~hymac.simulation.two_input_ac_energy.turn_energy`),
    each balance bounded by the half-step run cut at the same instants.  Where no turn
    takes them (``integrals`` None, or no energy record) the balance stays the design
    period's, bounded by the half-step run's ends
    (:func:`~hymac.simulation.two_input_dc_energy.period_bound`,
    :func:`~hymac.simulation.two_input_ac.period_bound`), or a dc model without a record
    its own run's (``bounded()``, the run with its half-step run).  The ideal model:
    ``sim``."""
    if getattr(sim, "model", None) == "dc" and sim.energy is not None:
        from hymac.simulation.two_input_dc_energy import period_bound, turn_balance
        if integrals is not None:
            sim = turn_balance(sim, run, integrals)
        if math.isnan(sim.energy["closure_bound_J"]):
            sim = period_bound(sim)
        if math.isnan(sim.energy["closure_bound_J"]):
            sim = replace(sim, energy=bounded().energy)
        return sim
    if getattr(sim, "model", None) != "ac" or getattr(sim, "energy_per_cycle", None) is None:
        return sim
    from hymac.simulation.two_input_ac import halved_records, period_bound
    if integrals is not None:
        from hymac.simulation.two_input_ac_energy import turn_energy
        sim = turn_energy(sim, run, integrals, halved_records)
    if sim.energy is not None and math.isnan(sim.energy["closure_bound_J"]) \
            and sim.energy_per_cycle.record is not None:
        sim = period_bound(sim)
    return sim


def _load_engaged(machine, analysis, out, last_turn=None):
    """``out`` with the warnings of a process load engaged where the design has it
    released, or released where the design has it engaged
    (:func:`~hymac.simulation.two_input_load_engaged.engaged_warning`; the motion's spec
    from ``machine.motions``, none for a path), at the crank's phase over the last crank
    turn ``last_turn()`` (:func:`~hymac.simulation.two_input_peaks.last_turn_record`;
    None, or no whole turn: over the run's last cycle)."""
    spec = (getattr(machine, "motions", None) or {}).get(getattr(analysis, "name", None))
    if spec is None or getattr(spec, "load", None) is None:
        return out
    from hymac.simulation.two_input_load_engaged import engaged_warning, turn_record
    found = None if last_turn is None else last_turn()
    warn = engaged_warning(out, analysis, spec,
                           None if found is None else turn_record(found))
    return replace(out, warnings=tuple(out.warnings) + warn) if warn else out


def _every_step_runs(machine, analysis, plan: RunPlan, sim):
    """``(run, q1_start)``: ``run(c)`` the run of ``plan`` for ``c`` cycles recorded at
    every step (memoised), the crank's start angle [rad]."""
    samples = _every_step(plan, sim)
    runs = {}

    def run(c):
        if c not in runs:
            runs[c] = _simulate(machine, analysis, plan, c, samples)
        return runs[c]
    motion = getattr(analysis, "motion", None)
    q1_start = float(motion.q1[0]) if motion is not None else float(run(1).q1[0])
    return run, q1_start


def settling(machine, analysis, plan: RunPlan, sim, max_cycles: int, run=None) -> Settling:
    """The :class:`~hymac.simulation.two_input_settling.Settling` of ``sim``, the run of
    ``plan``: its crank turns from the runs of ``plan.cycles - 2 ... plan.cycles + 1``
    cycles recorded at every step, as the turns need (module docstring); ``run``: those
    runs (:func:`_every_step_runs`; None: made here)."""
    from hymac.simulation.two_input_settling import settling_of_runs

    if plan.cycles == 1:
        return Settling(1, None, float(sim.tracking_error))
    if run is None:
        run, q1_start = _every_step_runs(machine, analysis, plan, sim)
    else:
        motion = getattr(analysis, "motion", None)
        q1_start = float(motion.q1[0]) if motion is not None else float(run(1).q1[0])
    return settling_of_runs(run, plan.cycles, analysis, q1_start, max_cycles)
