"""The chosen drive set of :func:`hymac.studies.drive_sizing.size_drives` confirmed in the
closed-loop model of the whole machine (:mod:`hymac.simulation.drive_machine`).

The sizing checks each motor against the torque the inverse analysis asks of it; this runs
the machine itself, for every motion and arrangement whose servo was chosen: the chosen
PMSM behind the chosen gearbox (its ratio; the gearbox's input inertia added to the rotor's,
its losses neglected) under the auto-tuned cascade, and, where a constant-speed motor was
chosen, the chosen induction motor with its flywheel and belt ratio on the rules' supply
(else the rig's dc motor), from the running state over ``cycles`` periods.  The following
error, the limit shares and the motors' figures of the last period are reported beside the
sizing, with the verdict of the same rules the sizing's confirmation applies on the servo
shaft alone (:func:`~hymac.studies.drive_sizing.confirmation_failures`): a set confirmed
on its own shaft can still sit at its limits in the machine (the constant-speed motor's
speed dip, the differential's coupling), and then the machine says "not confirmed".  A
servo whose catalogue entry gives no winding resistance and inductance cannot run a current
loop: that is said instead.
"""

from __future__ import annotations

from dataclasses import replace

from hymac.drives.gearbox import DIRECT
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.errors import InputError
from hymac.studies.drive_sizing import confirmation_failures, size_arrangement

__all__ = ["confirm_in_machine", "machine_check"]

_KEEP = ("following_error_rad", "slider_error_m", "output_error_rad", "warnings", "energy")


def machine_check(rig, motion: str, arrangement: str, sizing, catalogue, supply: str,
                  cycles: int = 2, rules=None) -> dict:
    """The whole-machine run of one sized arrangement (module docstring); JSON-ready.

    With ``rules`` (the sizing's :class:`~hymac.studies.drive_sizing.DriveSizingRules`)
    the result holds ``verdict``: "confirmed" or "not confirmed: " and the rules broken
    (limit shares of the servo, peak following error of the last period at the servo
    shaft)."""
    from hymac.simulation.drive_machine import build_drive_machine, simulate_drives
    from hymac.simulation.cases import motion_setup

    if sizing.servo.chosen is None:
        return {"not_run": "no servo combination passes the sizing"}
    m, g = sizing.servo.chosen
    entry = catalogue.servos[int(m)]
    gear = ((DIRECT,) + tuple(catalogue.gearboxes))[int(g)]
    motor = replace(entry.motor, name=entry.name)
    if motor.resistance <= 0 or motor.inductance <= 0:
        return {"not_run": f"{entry.name}: no R/L in its datasheet: closed loop not "
                           "confirmable"}
    sd = ServoDrive("cascade", entry.name, gear_ratio=float(gear.ratio))
    cd, induction, induction_thermal = ConstantDrive(), None, None
    k = sizing.constant
    if k is not None and k.chosen is not None:
        i, f = (int(v) for v in k.chosen)
        ie = catalogue.inductions[i]
        induction, induction_thermal = replace(ie.motor, name=ie.name), ie.thermal
        cd = ConstantDrive("induction", supply, ie.name, gear_ratio=float(k.belt_ratio[i]),
                           flywheel=float(k.flywheels[f]))
    setup = motion_setup(rig, motion, arrangement, cam=arrangement != "programmable")
    machine = build_drive_machine(setup, rig, sd, cd, servo_motor=motor,
                                  induction_motor=induction,
                                  servo_extra_inertia=float(gear.inertia),
                                  servo_thermal=entry.thermal,
                                  constant_thermal=induction_thermal)
    s = simulate_drives(machine, cycles=cycles, start="running").summary()
    constant = (s["constant"].get("motor", "the rig's dc shunt motor")
                if setup.plant.constant_present else None)
    out = {"servo": s["servo"]["motor"], "gearbox": gear.name, "constant": constant,
           "supply": s["constant"].get("supply"),
           "servo_torque_Nm": s["servo"]["torque_Nm"],
           "voltage_limited_share": s["servo"]["voltage_limited_share"],
           "current_limited_share": s["servo"]["current_limited_share"],
           "speed_fluctuation": s["constant"]["speed_fluctuation"],
           "mean_shaft_speed_rad_s": s["constant"]["mean_shaft_speed_rad_s"],
           "design_shaft_speed_rad_s": s["constant"]["design_shaft_speed_rad_s"],
           "model": "hymac.simulation.drive_machine (gearbox lossless, its inertia added)"}
    out.update({key: s[key] for key in _KEEP if key in s})
    if rules is not None:
        fails = confirmation_failures(out["current_limited_share"],
                                      out["voltage_limited_share"],
                                      s["following_error_rad"]["max"], rules)
        out["verdict"] = "not confirmed: " + "; ".join(fails) if fails else "confirmed"
    return out


def confirm_in_machine(result, cycles: int = 2):
    """``result`` (a :class:`~hymac.studies.drive_sizing.DriveSizingResult`) with
    ``machine_checks[motion][arrangement]`` filled by :func:`machine_check`.

    A set confirmed on its own shaft that the whole machine does not confirm (its verdict
    "not confirmed: ...") may not be chosen: the arrangement is sized again with that set
    excluded (:func:`~hymac.studies.drive_sizing.size_arrangement`), so the confirmation
    goes on down the ranking, and the next confirmed set runs in the machine.  The walk
    of one motion x arrangement carries its records through the re-sizings: a set is
    simulated at most once on its shaft (the sets that failed there keep their earlier
    result, ``servo.shaft_runs``) and at most once in the machine, and
    ``rules.max_confirmation_runs`` is one budget for the whole walk (sets simulated, the
    first sizing's included); a re-sizing reuses the static checks of every combination and
    the constant-speed side, which do not depend on the set chosen.  The refused sets stay
    in the confirmation's attempts with the machine's reason; where no set is confirmed in
    the machine the last one run stays the choice with its "not confirmed" verdict, the
    attempts showing the whole walk."""
    if not isinstance(cycles, int) or not 1 <= cycles <= 20:
        raise InputError("cycles", cycles, "must be an integer in [1, 20]")
    rules = result.rules
    checks, motions = {}, {}
    for motion, arrs in result.motions.items():
        checks[motion], motions[motion] = {}, dict(arrs)
        for arr, sizing in arrs.items():
            check = machine_check(result.rig, motion, arr, sizing, result.catalogue,
                                  rules.supply, cycles, rules)
            excluded, machine_runs = {}, 1
            while check.get("verdict", "confirmed") != "confirmed" and sizing.servo.confirmed:
                excluded[tuple(int(v) for v in sizing.servo.chosen)] = (
                    "confirmed on its shaft; in the whole machine " + check["verdict"])
                again = size_arrangement(result.rig, result.analyses[motion], arr,
                                         result.catalogue, rules, excluded=excluded,
                                         earlier=sizing.servo.shaft_runs, reuse=sizing)
                if not again.servo.confirmed:
                    # nothing further down (or the budget spent): keep the last run, with
                    # the whole walk in its attempts
                    sizing = replace(sizing, servo=replace(
                        sizing.servo, attempts=again.servo.attempts,
                        shaft_runs=again.servo.shaft_runs))
                    break
                sizing = again
                check = machine_check(result.rig, motion, arr, sizing, result.catalogue,
                                      rules.supply, cycles, rules)
                machine_runs += 1
            if excluded:
                check["refused_in_machine"] = len(excluded)
            if "not_run" not in check:
                check["walk"] = {"sets_simulated_on_shaft": len(sizing.servo.shaft_runs),
                                 "machine_runs": machine_runs,
                                 "max_confirmation_runs": rules.max_confirmation_runs}
            motions[motion][arr] = sizing
            checks[motion][arr] = check
    return replace(result, motions=motions, machine_checks=checks)
