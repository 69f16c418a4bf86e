"""Drive sizing of a hybrid two-input machine (five-bar, seven-link press) from an AC drive
catalogue: the servo PMSM for crank 2 and the induction motor x flywheel for crank 1, by the
slider-crank's selection rules (:mod:`hymac.studies.drive_sizing`,
:mod:`hymac.drives.selection`), confirmed in the machine's ac simulation
(:mod:`hymac.simulation.two_input_ac`).

Requirements (the two-input analysis, :func:`hymac.analysis.two_input.analyse_two_input`):

* Servo: the motor shaft of the machine's ``[servo_drive]`` reduction ``n2`` (the ac
  simulation drives the crank through it; no catalogue gearbox is added: the reduction is
  the machine's).  Its load is the analysis' servo torque ``T_2`` on that shaft (the drive
  inertia ``[servo_drive].inertia`` held, the catalogue rotor not: each catalogue motor adds
  its own, :func:`hymac.drives.gearbox.motor_torque`), its speed and acceleration
  ``n2 q2'``, ``n2 q2''``; the inertia ratio's load inertia the largest over the cycle of
  ``J_sv + m22(q) / n2^2`` [kg m^2] (the linkage's mass matrix, :mod:`hymac.linkage.two_input.base`).
* Constant-speed side: crank 1 at the design speed ``w_nom`` with the crank torque
  ``tau_1`` of the analysis; besides the induction motor and its flywheel the crank shaft
  carries the machine's constant-speed drive and the analysis' flywheel,
  ``J1 = n1m^2 (J_cs + J_fw)``, plus the linkage's mean ``m11`` (the cyclic response takes one
  constant inertia), on the motor ``/ i^2``, ``i`` the belt ratio that puts the motor's
  steady speed at the mean load on ``w_nom`` (:func:`hymac.studies.drive_sizing.fixed_parts`).
  The belt is lossless by default here (``belt_efficiency = 1``: the ac simulation's
  reduction is).

Confirmation: the passing servo sets are walked cheapest first (the slider-crank's walk,
its budget ``max_confirmation_runs``); each is simulated in the whole machine's ac model
with the chosen induction motor (on its ``supply``, at the belt ratio, with the flywheel on
its shaft) for ``cycles`` cycles (at least
:data:`~hymac.simulation.two_input_settling.DRIFT_TURNS`, 3: the turns the drift's bound
needs), and again with twice the cycles until its last cycle has settled
(:func:`settled_run`, at most :data:`MAX_SETTLE_CYCLES`) by the simulation's own test, the
one ``hymac two-input --simulate`` prints
(:func:`hymac.simulation.two_input_settling.settling_of_runs`: the last crank turn against
the turns before, recorded at every current-loop sample, its remaining drift bounded):
every figure judged is a settled cycle's, and a run that does not settle, or whose drift
is not bounded, confirms nothing.  A set is confirmed when its last
cycle has settled, the run's shares of samples at the
current and voltage limits are within ``max_limited_share``, its peak following error on the
servo crank within ``max_following_error`` (when set;
:func:`hymac.studies.drive_sizing.confirmation_failures`), the servo fits the machine by the
ac run's rotor-fit rule (:func:`hymac.simulation.two_input_ac.rotor_mismatch`, the rule of
``hymac two-input``'s warning: its rotor's share of the simulated peak torque at most
:data:`~hymac.simulation.two_input_ac.ROTOR_SHARE_LIMIT`, the mean inertia ratio within
:data:`~hymac.simulation.two_input_ac.INERTIA_RATIO_BAND`), both motors' simulated windings
stay within their limits in the thermal steady state (:mod:`hymac.simulation.two_input_ac_energy`),
and the constant-speed crank's simulated speed fluctuation is within
``max_speed_fluctuation``.  A failure of the constant-speed side (its set-up refused, its
winding or the crank's speed fluctuation over the limit) is mended by no servo set: the walk
takes the next passing induction motor x flywheel (cheapest first,
:func:`hymac.studies.drive_sizing.constant_order`) and simulates the same servo set with it,
within the one budget ``max_confirmation_runs``; a set whose entry has no winding R and L
cannot be simulated and is listed so (:func:`hymac.studies.drive_sizing.skip_unconfirmable`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from hymac.drives.drive_catalogue import DriveCatalogue
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.errors import InputError
from hymac.studies.drive_sizing import (DriveSizingRules, arrangement_summary,
                                        confirmation_failures, constant_order, fixed_parts,
                                        servo_load, size_with_parts, skip_unconfirmable,
                                        with_constant)

__all__ = ["TwoInputDriveSizing", "two_input_parts", "size_two_input_arrangement",
           "size_two_input_drives", "check_rules", "MODEL", "CRITERIA", "MAX_SIZING_CYCLES",
           "RULE_BOUNDS", "MAX_FLYWHEEL", "MAX_SETTLE_CYCLES",
           "settled_run", "constant_shaft_text"]

#: What the confirmation runs.
MODEL = "two-input ac (hymac.simulation.two_input_ac): PMSM cascade on crank 2, induction motor on crank 1"
#: The confirmation's rules, in words.
CRITERIA = ("simulated in the whole machine's ac model (the entry gives R and L) until its "
            "last cycle has settled by the simulation's test (hymac two-input --simulate's: "
            "the last crank turn against the turns before, the drift bounded; from 3 cycles, "
            "doubled up to 16): "
            "current- and voltage-limited shares <= max_limited_share; peak following error on the "
            "servo crank <= max_following_error when set; the servo's rotor fit by the ac "
            "run's rule (its rotor's share of the simulated peak torque, the mean "
            "load/rotor inertia ratio: hymac two-input's servo.rotor_fit warning); both "
            "windings within their limits "
            "in the thermal steady state; the constant-speed crank's speed fluctuation <= "
            "max_speed_fluctuation")
#: Most cycles a confirmation run starts with (``--cycles``).
MAX_SIZING_CYCLES = 10
#: Most cycles a confirmation run is extended to until its last cycle has settled
#: (:func:`settled_run`; the run is made again with twice the cycles each time).
MAX_SETTLE_CYCLES = 16

#: Largest flywheel tried on the induction motor's shaft [kg m^2]: a solid steel disc 2 m
#: across and 0.8 m thick (20 t; ``J = rho pi h r^4 / 2 = 7850 pi 0.8 / 2 = 9.9e3``), far
#: beyond any motor of the catalogues (0.25 ... 30 kW), whose rotors are 1e-4 ... 0.3 kg m^2.
MAX_FLYWHEEL = 1e4

#: Largest plausible value of the sizing's rules, ``field: (high, why)``; their lower
#: bounds (> 0 or >= 0) are the dataclasses' own, and every other number of the rules is
#: bounded by :data:`hymac.units.MAX_MAGNITUDE` in SI.
RULE_BOUNDS = {
    "sizing.flywheels": (MAX_FLYWHEEL, "kg m^2: a solid steel disc 2 m across and 0.8 m "
                                       "thick"),
    "sizing.torque_margin": (10.0, "a headroom of 10 asks for 11 times the required peak "
                                   "torque"),
    "sizing.rms_margin": (10.0, "a headroom of 10 asks for 11 times the RMS torque"),
    "sizing.speed_margin": (10.0, "a headroom of 10 asks for 11 times the peak speed"),
    "sizing.temperature_margin": (10.0, "a headroom of 10 asks for 11 times the winding's "
                                        "rise"),
    "sizing.max_inertia_ratio": (1000.0, "load over rotor inertia; guides put the limit at "
                                         "1 ... 30, direct drives ~100"),
    "sizing.max_following_error": (2 * np.pi, "rad on the servo crank: one turn"),
    "sizing.max_speed_fluctuation": (2.0, "(w_max - w_min) / w_mean; 2 is a crank that "
                                          "stops"),
}


def check_rules(rules: DriveSizingRules) -> DriveSizingRules:
    """``rules`` if every number in it is plausible for a two-input sizing: at most its
    :data:`RULE_BOUNDS` entry, the others at most :data:`hymac.units.MAX_MAGNITUDE` in SI
    in magnitude (the dataclasses refuse NaN, inf and values below their lower bounds, not
    1e200).

    Raises
    ------
    hymac.errors.InputError
        Naming the rule as ``sizing.<field>`` (``sizing.flywheels`` for one of them), its
        value and the bound.
    """
    from hymac.units import MAX_MAGNITUDE

    values = [(f"sizing.{f.name}", getattr(obj, f.name))
              for obj in (rules, rules.selection) for f in dataclasses.fields(obj)]
    values += [("sizing.flywheels", f) for f in rules.flywheels]
    for name, v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
            continue
        hi, why = RULE_BOUNDS.get(name, (MAX_MAGNITUDE, "the bound of any physical input "
                                                        "in SI"))
        if not abs(v) <= hi:
            raise InputError(name, v, f"must be at most {hi:g} ({why})")
    return rules


def _load_inertia_max(machine, analysis, m22) -> float:
    """The servo's largest load inertia over the cycle, ``J_sv + m22(q1, q2) / n2^2``: the
    motion's (``m22`` of the samples ``m22``, their largest local maxima refined between
    their neighbours by :func:`~hymac.analysis.two_input_margins.refined_minimum` at the
    analysis' angles at any time), the samples' where the analysis has none. [kg m^2]"""
    from hymac.analysis.two_input_margins import refined_minimum
    sv = machine.servo_drive
    n2 = sv.reduction
    values = sv.inertia + m22 / n2 ** 2
    at = getattr(analysis, "angles_at", None)
    if at is None:
        return float(np.max(values))
    link = analysis.linkage

    def neg(s):
        q1, q2 = at(s)
        return -(sv.inertia + np.asarray(link.mass_matrix(q1, q2).m22, float) / n2 ** 2)
    return -refined_minimum(neg, analysis.t, -values, analysis.period)[0]


def two_input_parts(machine, analysis, cat: DriveCatalogue, rules: DriveSizingRules,
                    thermal: bool = True):
    """The servo's shaft load and the constant-speed crank's torque of one analysed motion
    (module docstring) and the sizing's fixed parts from them
    (:func:`hymac.studies.drive_sizing.fixed_parts`).

    Returns
    -------
    (fixed, control) : (_FixedParts, dict)
        ``control`` the torque-source loop's set-up figures (``w_nom``, ``J1``, ``n2``, ...;
        :data:`hymac.simulation.two_input_kernel.CONTROL_FIELDS`).
    """
    from hymac.simulation.two_input import loop_setup
    from hymac.simulation.two_input_kernel import CONTROL_FIELDS

    base = loop_setup(machine, analysis, samples=max(16, min(len(analysis.t), 2000)))
    c = dict(zip(CONTROL_FIELDS, base.control.tolist()))
    req = analysis.hybrid["servo"]
    mo = analysis.motion
    mm = analysis.linkage.mass_matrix(mo.q1, mo.q2)
    jl = _load_inertia_max(machine, analysis, np.asarray(mm.m22, float))
    load = servo_load(req, 0.0, jl, analysis.period)
    shaft = c["J1"] + float(np.mean(mm.m11))
    fixed = fixed_parts(load, cat, rules, thermal, np.asarray(analysis.torques.tau1, float),
                        c["w_nom"], shaft)
    return fixed, c


def _file_names(motion: str, sim) -> tuple[str, dict]:
    """``(csv, files)`` of the run ``sim`` of ``motion`` as the command writes them
    (:func:`~hymac.simulation.two_input_output.simulation_files`): the ``simulation``
    file's name and ``{kind: name}`` of the others."""
    from hymac.simulation.two_input_output import simulation_files

    names = {k: f.name for k, f in simulation_files(motion, sim).items()}
    return names.pop("simulation"), names


def _share(bus_energy) -> float:
    """|Delta E_kin| / turnover of a run's last cycle
    (:class:`hymac.simulation.drive_energy.DriveEnergy`). [-]"""
    return abs(bus_energy.periodicity_change_J) / max(bus_energy.turnover_J, 1e-300)


def settled_run(run, cycles: int, settle):
    """The first settled run of ``run(n)`` (a :class:`SimulationResult` of ``n`` cycles)
    for ``n = c, 2 c, 4 c ...`` up to :data:`MAX_SETTLE_CYCLES`, ``c`` the larger of
    ``cycles`` and :data:`~hymac.simulation.two_input_settling.DRIFT_TURNS` (3: fewer turns
    bound no drift), judged by the simulation's own settling test, ``settle(n)`` (a
    :class:`~hymac.simulation.two_input_settling.Settling`: the last crank turn against
    the turns before, at every current-loop sample, as ``hymac two-input --simulate``
    judges its runs): only ``settled is True``, the drift bounded, ends the doubling.
    Returns ``(sim, settling)`` of the last run made (settled, or of MAX_SETTLE_CYCLES
    cycles and not: the caller says so)."""
    from hymac.simulation.two_input_settling import DRIFT_TURNS

    n = max(int(cycles), DRIFT_TURNS)
    while True:
        sim, s = run(n), settle(n)
        if s.settled is True or n >= MAX_SETTLE_CYCLES:
            return sim, s
        n = min(2 * n, MAX_SETTLE_CYCLES)


def _settle(machine, analysis, simulate):
    """``settle(n)`` for :func:`settled_run`: the
    :func:`~hymac.simulation.two_input_settling.settling_of_runs` of ``simulate(c,
    samples)``'s runs recorded at every current-loop sample (memoised over the doublings)."""
    from hymac.simulation.two_input import MAX_CYCLES
    from hymac.simulation.two_input_machine import EVERY_STEP_SAMPLES
    from hymac.simulation.two_input_settling import settling_of_runs

    runs = {}

    def every(c):
        if c not in runs:
            runs[c] = simulate(c, EVERY_STEP_SAMPLES)
        return runs[c]

    def settle(n):
        return settling_of_runs(every, n, analysis, float(analysis.motion.q1[0]), MAX_CYCLES)
    return settle


def _constant_drive(fixed, cat: DriveCatalogue, rules: DriveSizingRules):
    """The :class:`ConstantDrive` of the chosen induction motor x flywheel (or None)."""
    k = fixed.constant
    if k is None or k.chosen is None:
        return None, None
    i, f = k.chosen
    e = cat.inductions[int(i)]
    return ConstantDrive("induction", rules.supply, e.name, gear_ratio=float(k.belt_ratio[i]),
                         flywheel=float(k.flywheels[f])), e


def _use(value: float, rule: float) -> float:
    """``value / rule``, a limit's use; a rule of 0 (``max_limited_share = 0``: no sample at
    the limit) used 0 when the value is 0, else without bound (inf)."""
    if rule > 0:
        return value / rule
    return 0.0 if value <= 0 else float("inf")


def _constant_label(fixed, cat) -> str:
    """``motor, flywheel F kg m^2`` of the constant-speed pick of ``fixed``."""
    i, f = fixed.constant.chosen
    return f"{cat.inductions[int(i)].name}, flywheel {fixed.constant.flywheels[f]:g} kg m^2"


def _ac_walk(machine, analysis, fixed, cat, rules, cycles, bus, runs_out: dict, state: dict):
    """A confirmation with :func:`hymac.studies.drive_sizing.confirm_servo`'s arguments and
    returns that runs each set in the machine's ac simulation with the constant-speed pick
    of ``fixed`` (module docstring).  ``state`` carries the walk over constant-speed picks
    (:func:`size_two_input_arrangement`): ``attempts`` so far, ``start`` the position in the
    servo ranking to go on from, ``skipped`` the motors listed without R and L, and on
    return ``constant_failed`` (this pick failed in the simulation: the reason).
    ``runs_out`` receives ``{"sim": the confirming SimulationResult, "runs": count}``."""
    from hymac.simulation.two_input_ac import (ROTOR_SHARE_LIMIT, rotor_mismatch,
                                               simulate_two_input_ac)

    cd, ind = _constant_drive(fixed, cat, rules)

    def confirm(load, combos, servos, gears, rules, excluded=None, earlier=None):
        attempts, skipped = state.setdefault("attempts", []), state.setdefault("skipped", {})
        runs_out.setdefault("runs", 0)
        state.pop("constant_failed", None)
        if cd is None:
            return ((), None, None, {})
        constant = _constant_label(fixed, cat)
        start = state.get("start", 0)
        for rank, (m, g) in enumerate(combos.order, 1):
            if rank - 1 < start:
                continue                   # judged with an earlier constant-speed pick
            m, g = int(m), int(g)
            entry, gear = servos[m], gears[g]
            rec = {"rank": rank, "motor": entry.name, "gearbox": gear.name,
                   "cost": float(combos.cost[m, g]), "constant": constant}
            if skip_unconfirmable(entry, m, rec, skipped, attempts):
                continue
            if runs_out["runs"] >= rules.max_confirmation_runs:
                attempts.append({**rec, "result": f"not tried: {runs_out['runs']} sets "
                                 "simulated (max_confirmation_runs) confirmed none"})
                break
            runs_out["runs"] += 1
            motor = dataclasses.replace(entry.motor, name=entry.name)

            def simulate(n, samples, bound=True):
                return simulate_two_input_ac(
                    machine, analysis, ServoDrive("cascade", entry.name), cd,
                    servo_motor=motor, induction_motor=dataclasses.replace(ind.motor,
                                                                           name=ind.name),
                    servo_thermal=entry.thermal, constant_thermal=ind.thermal,
                    cycles=n, samples=samples, bus=bus, energy_bound=bound)

            def run(n):
                return simulate(n, max(16, min(len(analysis.t), 2000)))
            try:
                sim, settling = settled_run(run, cycles, _settle(
                    machine, analysis, lambda c, samples: simulate(c, samples, False)))
            except InputError as exc:
                attempts.append({**rec, "result": f"not confirmed: the ac simulation failed "
                                 f"({exc})"})
                if str(exc.field).startswith("constant_drive"):
                    # the induction motor's set-up: no servo set mends it; the next
                    # constant-speed pick is tried with this servo set -- another motor
                    # unless the flywheel was refused (the belt ratio and the motor's
                    # speed do not depend on the flywheel)
                    state.update(constant_failed=str(exc), start=rank - 1)
                    if exc.field != "constant_drive.flywheel":
                        state.setdefault("refused_motors", set()).add(
                            int(fixed.constant.chosen[0]))
                    break
                continue
            sv = sim.drives["servo"]
            fe = float(np.max(np.abs(sim.q2_command - sim.q2)))
            rec.update(following_error_shaft_rad=fe,
                       current_limited_share=float(sv["current_limited_share"]),
                       voltage_limited_share=float(sv["voltage_limited_share"]))
            fails = confirmation_failures(rec["current_limited_share"],
                                          rec["voltage_limited_share"], fe, rules)
            fit = sv.get("rotor_fit")
            mismatch = rotor_mismatch(entry.name, fit)
            if fit is not None:
                rec["rotor_torque_share"] = float(fit["rotor_torque_share"])
            if mismatch is not None:        # the two-input run's rotor-fit rule, one rule
                fails.append(mismatch)
            be = sim.energy_per_cycle
            rec.update(cycles=int(sim.cycles), periodic=bool(settling.settled),
                       kinetic_change_share=_share(be), settling=settling.text())
            if not settling.settled:
                how = ("is not judged settled" if settling.settled is None
                       else "has not settled")
                fails.append(f"the last of {sim.cycles} cycles {how} (the "
                             f"simulation's test: {settling.text()}): its figures are a "
                             "transient's")
            const_fails = []
            use = {"current limit": _use(rec["current_limited_share"],
                                         rules.max_limited_share),
                   "voltage limit": _use(rec["voltage_limited_share"],
                                         rules.max_limited_share),
                   "speed fluctuation": float(sim.speed_fluctuation)
                   / rules.max_speed_fluctuation}
            if rules.max_following_error is not None:
                use["following error"] = fe / rules.max_following_error
            if fit is not None:
                use["rotor share"] = fit["rotor_torque_share"] / ROTOR_SHARE_LIMIT
            for side, h in sim.heating.items():
                if isinstance(h, str):
                    continue
                d = h.to_dict()
                rec[f"{side}_winding_degC"] = d["winding_steady_degC"]
                rec[f"{side}_winding_limit_degC"] = d["limit_degC"]
                hh = h.history
                use[f"{side} winding"] = (
                    (hh.steady_winding - hh.ambient) / (hh.limit - hh.ambient)
                    if d["winding_steady_degC"] is not None else float("inf"))
                if not d["within_limit"]:
                    (fails if side == "servo" else const_fails).append(
                        f"{side} winding " + ("runs away" if d["thermal_runaway"] else
                                              f"{d['winding_steady_degC']:.4g} degC") +
                        f" (limit {d['limit_degC']:.4g} degC)")
            if sim.speed_fluctuation > rules.max_speed_fluctuation:
                const_fails.append(f"constant-speed crank's speed fluctuation "
                                   f"{sim.speed_fluctuation * 100:.3g} % (rule <= "
                                   f"{rules.max_speed_fluctuation * 100:.3g} %)")
            rec["constant_speed_fluctuation"] = float(sim.speed_fluctuation)
            # the limit the run comes closest to (or goes furthest over): its use, the
            # figure over its rule (a winding: its steady rise over the permitted rise)
            rec["binding_limit"] = max(use, key=use.get)
            u = float(use[rec["binding_limit"]])
            rec["binding_use"] = u if np.isfinite(u) else None        # None: runs away
            rec["servo_peak_torque_Nm"] = float(np.max(np.abs(sim.servo_torque)))
            all_fails = fails + const_fails
            rec["result"] = ("not confirmed: " + "; ".join(all_fails) if all_fails
                             else "confirmed")
            attempts.append(rec)
            if not all_fails:
                runs_out["sim"], runs_out["settling"] = sim, settling
                return tuple(attempts), (m, g), None, {}
            if const_fails:
                # the constant-speed side's own limits: the next pick, this servo set again
                state.update(constant_failed="; ".join(const_fails), start=rank - 1)
                break
        return tuple(attempts), None, None, {}

    return confirm


def size_two_input_arrangement(machine, analysis, cat: DriveCatalogue,
                               rules: DriveSizingRules, cycles: int = 3, bus=None):
    """Size and confirm the drives of one analysed motion (module docstring).

    The walk goes over the passing induction motor x flywheel pairs cheapest first
    (:func:`hymac.studies.drive_sizing.constant_order`): where a run fails on the
    constant-speed side (its set-up refused, its winding above the limit, the crank's
    speed fluctuation above the rule) the next pair is taken
    (:func:`hymac.studies.drive_sizing.with_constant`) and the same servo set simulated
    again with it; the servo sets judged before on their own limits are not run again.  A
    motor whose set-up the run refuses (its belt ratio or speed: not the flywheel's doing)
    is passed over with its other flywheels.
    One budget, ``max_confirmation_runs``, bounds the runs over the whole walk.

    Returns
    -------
    (sizing, walk) : (ArrangementSizing, dict)
        ``walk``: ``sim`` the confirming run (absent: none), ``runs`` the ac runs made,
        ``constant_tried`` one ``{"constant", "result"}`` per constant-speed pick that
        failed in the simulation (in the order tried), ``constant_failed`` why the last
        pick failed when the walk ended on it (absent: the walk did not end on a
        constant-speed failure).
    """
    if isinstance(cycles, bool) or not isinstance(cycles, int) or \
            not 1 <= cycles <= MAX_SIZING_CYCLES:
        raise InputError("cycles", cycles, f"must be a whole number in [1, {MAX_SIZING_CYCLES}]")
    cat = dataclasses.replace(cat, gearboxes=())     # the machine's reduction, no gearbox
    fixed, _ = two_input_parts(machine, analysis, cat, rules)
    order = constant_order(cat, fixed.constant, rules) if fixed.constant is not None else ()
    walk: dict = {"runs": 0, "constant_tried": []}
    state: dict = {}
    for k, pick in enumerate(order or (None,)):
        if pick is not None and pick[0] in state.get("refused_motors", ()):
            continue                       # its set-up refused, whatever the flywheel
        part = fixed if k == 0 else with_constant(fixed, cat, pick)
        sizing = size_with_parts(part, cat, rules, True, confirm=_ac_walk(
            machine, analysis, part, cat, rules, cycles, bus, walk, state))
        why = state.get("constant_failed")
        if why is None:
            break
        walk["constant_tried"].append({"constant": _constant_label(part, cat), "result": why})
        if walk["runs"] >= rules.max_confirmation_runs:
            break
    if state.get("constant_failed") is not None:
        walk["constant_failed"] = state["constant_failed"]
    return sizing, walk


def _machine_shaft(machine, analysis) -> dict:
    """What the ac run carries on crank 1 besides the induction motor and its flywheel: the
    machine's ``[constant_speed_drive]`` inertia ``J_cs`` and the analysis' flywheel ``J_fw``
    on their shaft at its reduction ``n1m``, ``n1m^2 (J_cs + J_fw)`` on the crank
    (:func:`~hymac.simulation.two_input.loop_setup`'s ``J1``); the motor turns at the belt
    ratio, which replaces ``n1m`` for it (``summary.json``
    ``constant_speed_motor.machine_shaft``). [kg m^2], [-]"""
    cs = machine.constant_speed_drive
    jf = float(analysis.flywheel["inertia_kg_m2"])
    return {"flywheel_kg_m2": jf, "drive_inertia_kg_m2": float(cs.inertia),
            "reduction": float(cs.reduction),
            "inertia_on_crank_kg_m2": float((cs.inertia + jf) * cs.reduction ** 2)}


def constant_shaft_text(c: dict, shaft: dict | None) -> str:
    """The constant-speed pick ``c`` (``summary.json``'s ``constant_speed_motor.chosen``)
    as simulated: its flywheel on the motor, the analysis' flywheel at the machine's
    reduction beside it, and the belt ratio that replaces that reduction for the motor
    (``shaft``: ``constant_speed_motor.machine_shaft``; None: not stated)."""
    text = f"flywheel {c['flywheel_kg_m2']:g} kg m^2 on the motor"
    if shaft is not None:
        text += (f" + the analysis' flywheel {shaft['flywheel_kg_m2']:.4g} kg m^2 at the "
                 f"machine's reduction {shaft['reduction']:g}")
    text += f", belt {c['belt_ratio']:.4g}"
    if shaft is not None:
        text += (f" (replaces [constant_speed_drive].reduction {shaft['reduction']:g} for "
                 "the motor)")
    return text


@dataclass(frozen=True)
class TwoInputDriveSizing:
    """Result of :func:`size_two_input_drives`: per motion its analysis, sizing and walk."""

    machine: object
    catalogue: DriveCatalogue
    rules: DriveSizingRules
    analyses: dict = field(default_factory=dict)
    sizings: dict = field(default_factory=dict)
    walks: dict = field(default_factory=dict)

    def confirmed(self, name: str) -> bool:
        """The motion's servo set and constant-speed motor were confirmed in the ac run."""
        return self.sizings[name].servo.confirmed is True

    def summary(self, csv_names: dict | None = None) -> dict:
        """The content of ``summary.json``: ``motions.<m>.arrangements.hybrid`` the
        slider-crank sizing's entry (schema ``drive_size_arrangement``) with its
        ``machine_closed_loop`` the ac confirmation, ``motions.<m>.simulation`` the
        confirming run (``two_input_simulation``; ``csv_names[m]`` = (csv name, files) as
        :func:`~hymac.simulation.two_input_output.write_simulation_files` returns them;
        a motion not in it: the names of
        :func:`~hymac.simulation.two_input_output.simulation_files`);
        ``catalogue_kind`` and ``catalogue_note`` the one statement about the catalogue
        (:mod:`hymac.studies.catalogue_note`; no note for a sourced one)."""
        from hymac.simulation.two_input_output import simulation_summary

        from hymac.studies.catalogue_note import catalogue_kind, catalogue_statement

        cat = dataclasses.replace(self.catalogue, gearboxes=())
        out = {"rig": self.machine.name, "catalogue": self.catalogue.source,
               "catalogue_kind": catalogue_kind(cat),
               "cost": self.rules.selection.cost, "model": MODEL, "motions": {}}
        for name, s in self.sizings.items():
            d = arrangement_summary(cat, s, self.rules)
            walk = self.walks[name]
            sim = walk.get("sim")
            if "constant_speed_motor" in d and name in self.analyses:
                d["constant_speed_motor"]["machine_shaft"] = _machine_shaft(
                    self.machine, self.analyses[name])
            conf = d["servo"].get("confirmation")
            if conf is not None:
                conf["criteria"] = CRITERIA
            if sim is not None:
                sv = sim.drives["servo"]
                d["servo"]["closed_loop"] = {
                    "model": MODEL, "following_error_crank_rad":
                        float(np.max(np.abs(sim.q2_command - sim.q2))),
                    "voltage_limited_share": sv["voltage_limited_share"],
                    "current_limited_share": sv["current_limited_share"],
                    "gains": sv["gains"]}
                cs = sim.drives["constant_speed_motor"]
                d["machine_closed_loop"] = {
                    "servo": sv["motor"], "gearbox": "direct (the machine's reduction "
                    f"{sv['reduction']:g})", "constant": cs["motor"], "supply": cs["supply"],
                    "voltage_limited_share": sv["voltage_limited_share"],
                    "current_limited_share": sv["current_limited_share"],
                    "following_error_rad": {"max": d["servo"]["closed_loop"][
                        "following_error_crank_rad"]},
                    "verdict": "confirmed", "model": MODEL, "cycles": int(sim.cycles),
                    "periodic": bool(walk["settling"].settled),
                    "settling": walk["settling"].to_dict(),
                    "kinetic_change_share": _share(sim.energy_per_cycle),
                    "walk": {"sets_simulated_on_shaft": 0, "machine_runs": int(walk["runs"]),
                             "max_confirmation_runs": self.rules.max_confirmation_runs}}
            else:
                why = walk.get("constant_failed")
                tried = len(walk.get("constant_tried", ()))
                d["machine_closed_loop"] = {"not_run": (
                    f"the constant-speed side fails in the ac simulation ({tried} induction "
                    f"motor x flywheel pick{'s' if tried != 1 else ''} tried; the last: {why})"
                    if why else
                    "no induction motor x flywheel passes the checks" if
                    s.constant is None or s.constant.chosen is None else
                    "no servo set is confirmed in the ac simulation (servo.confirmation)"
                    if walk.get("runs") else "no passing servo set could be simulated "
                    "(servo.confirmation)")}
                if "closed_loop" in d["servo"]:
                    d["servo"]["closed_loop"] = {"not_run": d["machine_closed_loop"]["not_run"]}
                cs = d.get("constant_speed_motor", {})
                if why and cs.get("chosen") is not None:
                    # the walk's last pick failed too: none is chosen (its table entry was
                    # only the last tried)
                    cs["chosen"] = None
                    cs["not_chosen"] = d["machine_closed_loop"]["not_run"]
            entry = {"arrangements": {"hybrid": d}}
            if sim is not None:
                csv, files = (csv_names or {}).get(name) or _file_names(name, sim)
                entry["simulation"] = simulation_summary(sim, csv, files)
            out["motions"][name] = entry
        note = catalogue_statement(out, cat)
        if note is not None:
            out["catalogue_note"] = note
        return out


def size_two_input_drives(machine, catalogue: DriveCatalogue,
                          motions: Sequence[str] | None = None,
                          rules: DriveSizingRules | None = None, points: int = 360,
                          cycles: int = 3, bus=None, say=None) -> TwoInputDriveSizing:
    """Analyse every motion (default: all of the machine's) and size and confirm its
    drives against ``catalogue`` (module docstring).  ``rules`` default: the slider-crank
    sizing's with a lossless belt."""
    from hymac.analysis.two_input import analyse_two_input

    if not catalogue.servos:
        raise InputError("catalogue", catalogue.source, "has no [[servo]] entries to size")
    if not catalogue.inductions:
        raise InputError("catalogue", catalogue.source,
                         "has no [[induction]] entries for the constant-speed crank")
    rules = check_rules(DriveSizingRules(belt_efficiency=1.0) if rules is None else rules)
    result = analyse_two_input(machine, motions, points)
    out = TwoInputDriveSizing(machine, catalogue, rules)
    for name, a in result.motions.items():
        if say:
            say(f"sizing motion {name}: {len(catalogue.servos)} servos, "
                f"{len(catalogue.inductions)} induction motors x {len(rules.flywheels)} "
                "flywheels; confirming in the ac simulation")
        out.analyses[name] = a
        out.sizings[name], out.walks[name] = size_two_input_arrangement(
            machine, a, catalogue, rules, cycles, bus)
    return out


def suggested_ac_motors(machine, motion: str | None = None, points: int = 120) -> dict:
    """A catalogue motor for each side of an ac run of ``machine`` that passes the
    sizing's static checks (:func:`two_input_parts`, no simulation): ``{"servo": the
    cheapest passing PMSM directly on the [servo_drive].reduction's shaft, "constant":
    the induction motor chosen for the constant-speed crank}``, either None where none
    passes.  ``motion``: the one analysed (None: the machine's first); ``points``: its
    points.  For an error's example (``hymac two-input --drive ac`` without motors); the
    run's own choice is ``hymac two-input-size``'s (it confirms in the ac simulation)."""
    from hymac.analysis.two_input import analyse_two_input
    from hymac.drives.drive_catalogue import load_drive_catalogue

    cat = load_drive_catalogue()
    name = motion or next(iter(machine.motions))
    a = analyse_two_input(machine, [name], points).motions[name]
    fixed, _ = two_input_parts(machine, a, cat, check_rules(DriveSizingRules(
        belt_efficiency=1.0)), thermal=False)
    direct = [int(m) for m, g in fixed.combos.order if int(g) == 0]
    k = fixed.constant
    return {"servo": fixed.combos.servos[direct[0]] if direct else None,
            "constant": (cat.inductions[int(k.chosen[0])].name
                         if k is not None and k.chosen is not None else None)}
