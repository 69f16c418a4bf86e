"""CLI glue of ``hymac size`` with a drive catalogue (``[[servo]]``, ``[[induction]]``,
``[[gearbox]]``; :mod:`hymac.drives.drive_catalogue`): runs
:func:`hymac.studies.drive_sizing.size_drives`, writes its outputs and prints one line per
motion, arrangement and role."""

from __future__ import annotations

import sys
from pathlib import Path

from hymac import console
from hymac._validate import number
from hymac.errors import InputError

__all__ = ["main_drive_size", "wants_drive_sizing", "refuse_other_options", "MAX_FLYWHEELS",
           "DRIVE_ONLY", "DC_ONLY", "unconfirmed_motions"]

MAX_FLYWHEELS = 50


def _parts(catalogue) -> list:
    return [p.strip() for p in str(catalogue).split(",") if p.strip()]


def wants_drive_sizing(catalogue) -> bool:
    """True when ``--catalogue`` names drive catalogues (files or bundled names; a comma
    list merges them, e.g. ``drives-sourced.toml,my-gearboxes.csv``)."""
    from hymac.drives.drive_catalogue import (BUNDLED_SERVO_CATALOGUE, EXAMPLE_CATALOGUE,
                                              is_drive_catalogue)
    if catalogue is None:
        return False
    parts = _parts(catalogue)
    return bool(parts) and all(p in (BUNDLED_SERVO_CATALOGUE, EXAMPLE_CATALOGUE)
                               or is_drive_catalogue(p) for p in parts)


#: Options of ``hymac size`` that only one of its two sizings has: (option, attribute, what
#: the other sizing does instead).
DRIVE_ONLY = (("--flywheels", "flywheels", "the dc catalogue sizes dc motors without a "
               "flywheel; give a drive catalogue ([[servo]]/[[induction]]/[[gearbox]])"),
              ("--supply", "supply", "the dc catalogue has no induction motor; give a drive "
               "catalogue ([[induction]] tables)"),
              ("--duty", "duty", "the dc catalogue's sizing has no thermal model; give "
               "a drive catalogue"),
              ("--cost", "cost", "with the dc catalogue, --order (rated_power, rated_torque, "
               "price, inertia) ranks the motors"),
              ("--max-following-error", "max_following_error", "the dc catalogue's sizing "
               "runs no closed loop of the chosen motor"),
              ("--max-confirmation-runs", "max_confirmation_runs", "the dc catalogue's "
               "sizing runs no closed loop of the chosen motor"))
DC_ONLY = (("--order", "order", "with a drive catalogue, --cost (rated_power or price) ranks "
            "the combinations"),
           ("--capacitor-energy", "capacitor_energy", "a drive catalogue's sizing computes "
            "each bus from its capacitance and chopper voltage (hymac.drives.dc_bus)"))


def refuse_other_options(args, drive: bool) -> None:
    """Raise an :class:`InputError` naming an option given that the chosen sizing (``drive``:
    with a drive catalogue; else the dc catalogue) does not use: never ignored silently."""
    for option, attr, instead in (DC_ONLY if drive else DRIVE_ONLY):
        value = getattr(args, attr, None)
        if value is not None:
            raise InputError(option, value, "does not apply to this catalogue: " + instead)


def _flywheels(text: str) -> tuple:
    parts = [p for p in str(text).split(",") if p.strip()]
    if not 1 <= len(parts) <= MAX_FLYWHEELS:
        raise InputError("--flywheels", text, f"must list 1 to {MAX_FLYWHEELS} inertias")
    # each by the one number grammar (float() took '６０', '1_000' and 'nan')
    return tuple(number("--flywheels", p.strip()) for p in parts)


def unconfirmed_motions(summary: dict) -> list:
    """The motions of a drive-sizing ``summary`` for which no arrangement has a servo set
    confirmed in the closed loop (:func:`hymac.studies.drive_sizing.confirm_servo`) and,
    where the whole machine was run, confirmed there too (``machine_closed_loop.verdict``,
    :func:`hymac.studies.machine_check.machine_check`)."""
    def confirmed(d: dict) -> bool:
        return (d["servo"].get("confirmation", {}).get("status") == "confirmed"
                and d.get("machine_closed_loop", {}).get("verdict", "confirmed")
                == "confirmed")
    return [name for name, m in summary["motions"].items()
            if not any(confirmed(d) for d in m["arrangements"].values())]


def main_drive_size(args) -> int:
    """Size with a drive catalogue.

    Returns :data:`hymac.console.OK` when every motion has at least one arrangement whose
    servo set is confirmed in the closed loop (on its shaft and in the whole machine), else :data:`hymac.console.NO_ANSWER` (3:
    the sizing ran and wrote everything, but for that motion no set passes every check and
    its closed-loop confirmation -- none passes, or none has the R and L a simulation
    needs); stdout names the motions.  Bad input raises an
    :class:`~hymac.errors.InputError` (the CLI exits 2)."""
    from hymac.config import load_rig
    from hymac.drives.drive_catalogue import load_drive_catalogue
    from hymac.drives.selection import SelectionRules
    from hymac.studies.drive_sizing import DriveSizingRules, duty_text, parse_duty, size_drives
    from hymac.studies.drive_sizing_report import write_drive_sizing
    from hymac.studies.machine_check import confirm_in_machine

    say = console.progress("size", getattr(args, "quiet", False))
    refuse_other_options(args, drive=True)
    runs = getattr(args, "max_confirmation_runs", None)
    if runs is not None and not 1 <= runs <= 50:
        raise InputError("--max-confirmation-runs", runs, "must be an integer in [1, 50]")
    rig = load_rig(args.config)
    parts = _parts(args.catalogue)
    if len(parts) > 20:
        raise InputError("--catalogue", args.catalogue, "must name at most 20 files")
    cat = load_drive_catalogue(*parts)
    sel = SelectionRules(torque_margin=args.torque_margin, rms_margin=args.rms_margin,
                         speed_margin=args.speed_margin,
                         max_inertia_ratio=args.max_inertia_ratio,
                         cost=args.cost or "rated_power")
    rules = DriveSizingRules(selection=sel, flywheels=_flywheels(
        "0,0.01,0.03,0.1" if args.flywheels is None else args.flywheels),
        supply=args.supply or "mains",
        duty_factor=parse_duty("S1" if getattr(args, "duty", None) is None else args.duty,
                               "--duty"),
        max_following_error=getattr(args, "max_following_error", None),
        **({} if getattr(args, "max_confirmation_runs", None) is None else
           {"max_confirmation_runs": args.max_confirmation_runs}))
    say(f"sizing {len(cat.servos)} servos x {len(cat.gearboxes) + 1} reductions, "
        f"{len(cat.inductions)} induction motors x {len(rules.flywheels)} flywheels "
        f"({cat.source})")
    result = size_drives(rig, cat, rig.motion_names(args.motion), rules, points=args.points)
    say("running the chosen sets in the closed-loop model of the machine")
    result = confirm_in_machine(result)
    from hymac.pages.render import command_line
    written = write_drive_sizing(result, Path(args.out), figures=not args.no_figures,
                                 reproduce=command_line(args))
    summ = result.summary()
    if "catalogue_note" in summ:            # the summary's and the report's statement
        print("note: " + summ["catalogue_note"], file=sys.stderr)
    d = summ["differential"]
    print(("differential: " if d["buildable"] else "WARNING differential: ") + d["reason"])
    print(f"duty: {duty_text(rules.duty_factor, rules.duty_period)} (IEC 60034-1); the "
          "checks use the S1 steady temperature" + ("" if rules.duty_factor >= 1.0 else
                                                   ", the S3 peak is stated beside it"))
    for name, m in summ["motions"].items():
        for arr, d in m["arrangements"].items():
            s = d["servo"]
            key = "chosen" if "chosen" in s else "closest (none passes)"
            c = s[key]
            least = c["binding_check"]
            print(f"{name:5} {arr:13} servo     {'' if key == 'chosen' else 'NONE passes; closest '}"
                  f"{c['motor']} + {c['gearbox']}  ({s['passing']}/{s['combinations']} pass; "
                  f"binding {least} margin {c['margins'][least]:.3g} (rule {c['required_margins'][least]:.3g}); i_opt {c['inertia_matching_ratio']:.3g})")
            conf = s.get("confirmation")
            if conf:
                r = conf["ranked_first"]
                first = f"{r['motor']} + {r['gearbox']}"
                if conf["status"] == "confirmed" and (r["motor"], r["gearbox"]) != (
                        c["motor"], c["gearbox"]):
                    why = next((a["result"] for a in conf["attempts"]
                                if a["motor"] == r["motor"]), "")
                    cl = s["closed_loop"]
                    print(f"{name:5} {arr:13} ranked    ranked first: {first} ({why}); "
                          f"confirmed: {c['motor']} + {c['gearbox']}, following error "
                          f"{cl['following_error_shaft_rad']:.3g} rad at the shaft")
                elif conf["status"] == "not confirmed":
                    reasons = sorted({a["result"] for a in conf["attempts"]})
                    print(f"{name:5} {arr:13} ranked    ranked first: {first}; NOT confirmed: "
                          f"no passing set confirmable in the closed loop ({'; '.join(reasons)})")
            cl = s.get("closed_loop")
            if cl and "not_run" in cl:
                print(f"{name:5} {arr:13} cascade   not simulated: {cl['not_run']}")
            elif cl:
                print(f"{name:5} {arr:13} cascade   following error {cl['following_error_shaft_rad']:.3g} "
                      f"rad at the shaft ({cl['following_error_encoder_counts']:.3g} counts), "
                      f"voltage-limited {cl['voltage_limited_share'] * 100:.2g} % of samples")
            mc = d.get("machine_closed_loop")
            if mc and "not_run" in mc:
                print(f"{name:5} {arr:13} machine   not simulated: {mc['not_run']}")
            elif mc:
                print(f"{name:5} {arr:13} machine   following error "
                      f"{mc['following_error_rad']['max']:.3g} rad at the servo shaft in the "
                      f"whole machine ({mc['servo']} + {mc['gearbox']}"
                      + (f", {mc['constant']}" + (f" on the {mc['supply']}" if mc['supply'] else "")
                         if mc['constant'] else "") + ")")
                if "verdict" in mc:
                    print(f"{name:5} {arr:13} machine   "
                          + ("confirmed in the whole machine" if mc["verdict"] == "confirmed"
                             else f"NOT confirmed in the whole machine: {mc['verdict'][15:]}"))
                for w in mc.get("warnings", ()):
                    print(f"{name:5} {arr:13} machine   warning: {w}")
            k = d.get("constant_speed_motor")
            if k:
                key = "chosen" if "chosen" in k else "closest (none passes)"
                if key in k:
                    c = k[key]
                    print(f"{name:5} {arr:13} constant  "
                          f"{'' if key == 'chosen' else 'NONE passes; closest '}{c['motor']}, "
                          f"flywheel {c['flywheel_kg_m2']:g} kg m^2, belt {c['belt_ratio']:.3g}, "
                          f"fluctuation {c['figures']['fluctuation'] * 100:.2g} %")
            du = d["duty_type"]
            if du["type"] == "S3" and "servo_peak_winding_degC" in du:
                print(f"{name:5} {arr:13} duty      S3 {du['duty_factor'] * 100:.3g} %: peak "
                      f"winding servo {du['servo_peak_winding_degC']:.3g} degC"
                      + (f", constant-speed {du['constant_peak_winding_degC']:.3g} degC"
                         if "constant_peak_winding_degC" in du else ""))
            e = d.get("energy_per_cycle")
            if e:
                sep = sum(b["braking_resistor_J"] for b in e["separate_drives"].values())
                sh = e.get("shared_bus")
                if sh:
                    print(f"{name:5} {arr:13} bus       recirculated {sh['recirculated_J']:.3g} J"
                          f"/cycle; resistor separate {sep:.3g} J, "
                          f"shared {sh['braking_resistor_J']:.3g} J")
                else:
                    print(f"{name:5} {arr:13} bus       servo drive's resistor {sep:.3g} J/cycle; "
                          f"constant-speed motor on the {rules.supply}: no shared bus")
    print(f"results: {written['summary'].parent}")
    missing = unconfirmed_motions(summ)
    if missing:
        print(f"NOT CONFIRMED: no arrangement of {', '.join(missing)} has a servo set "
              "confirmed in the closed loop, on its shaft and in the whole machine "
              "(exit status 3)")
        return console.NO_ANSWER
    return console.OK
