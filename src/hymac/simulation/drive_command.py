"""The ``hymac simulate`` options that choose today's drives (:mod:`hymac.simulation.drive_machine`)
instead of the thesis' dc motors, and the runs they make.

``--servo-drive cascade --servo-motor NAME`` puts a catalogue PMSM with its cascade on the
servo; ``--constant-drive induction --constant-motor NAME [--constant-supply inverter]`` a
squirrel-cage motor on the constant-speed side; ``--drive-catalogue FILE`` names the
catalogue (default: the bundled sourced and example catalogues).  Each option overrides the
rig TOML's ``[servo]`` / ``[constant_drive]`` table (:mod:`hymac.drives.machine_drives`).
``--bus-capacitance`` and ``--chopper-ratio`` set the drives' dc buses of the energy balance
(:mod:`hymac.simulation.drive_energy`).

Each run writes ``<run>.csv`` (time histories), ``<run>-thermal.csv`` (temperatures over
cycles, :mod:`hymac.simulation.drive_thermal`) and ``<run>-energy.csv`` (the last cycle's
power flows and bus voltages), and its summary the ``thermal`` and ``energy_per_cycle``
blocks.
When both sides are the thesis' (``pd`` and ``dc``, the defaults) nothing here runs and
``hymac simulate`` is unchanged.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from hymac.drives.machine_drives import CONSTANT_KINDS, SERVO_KINDS, SUPPLIES
from hymac.errors import InputError
from hymac.io import output_file, write_csv

__all__ = ["add_drive_arguments", "drive_specs", "build_drives", "run_drives", "refuse_with_drives",
           "bus_spec", "heating_and_bus_line"]


def add_drive_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the drive options (module docstring) to ``parser``."""
    g = parser.add_argument_group("drives (default: the rig's [servo] / [constant_drive], "
                                  "else the thesis' PD servo and dc shunt motor)")
    g.add_argument("--servo-drive", choices=SERVO_KINDS, default=None,
                   help="pd: the thesis' analogue PD loop; cascade: a catalogue PMSM with its "
                        "drive's PI current / PI velocity / P position cascade")
    g.add_argument("--servo-motor", default=None, metavar="NAME",
                   help="catalogue name of the PMSM (cascade)")
    g.add_argument("--servo-gear-ratio", type=float, default=None, metavar="I",
                   help="gear ratio motor speed / servo shaft speed (cascade; default 1)")
    g.add_argument("--constant-drive", choices=CONSTANT_KINDS, default=None,
                   help="dc: the thesis' shunt motor; induction: a catalogue squirrel-cage motor")
    g.add_argument("--constant-motor", default=None, metavar="NAME",
                   help="catalogue name of the induction motor")
    g.add_argument("--constant-supply", choices=SUPPLIES, default=None,
                   help="induction motor on the mains (default) or on an inverter with a "
                        "speed loop")
    g.add_argument("--drive-catalogue", type=Path, default=None, metavar="FILE",
                   help="drive catalogue for --servo-motor / --constant-motor (default: the "
                        "bundled drives-sourced.toml and drives-example.toml)")
    g.add_argument("--bus-capacitance", type=float, default=None, metavar="F",
                   help="each drive's dc-bus capacitance in farad (default 470e-6; a shared "
                        "bus has the sum)")
    g.add_argument("--chopper-ratio", type=float, default=None, metavar="R",
                   help="braking-chopper threshold over the rectifier voltage (default "
                        "780/540)")


def drive_specs(args, rig):
    """(ServoDrive, ConstantDrive): the rig's, overridden by the options given."""
    sd, cd = rig.servo_drive, rig.constant_drive
    cat = None if args.drive_catalogue is None else str(args.drive_catalogue)
    s_kw = {k: v for k, v in (("kind", args.servo_drive), ("motor", args.servo_motor),
                              ("catalogue", cat), ("gear_ratio", args.servo_gear_ratio))
            if v is not None}
    c_kw = {k: v for k, v in (("kind", args.constant_drive), ("motor", args.constant_motor),
                              ("supply", args.constant_supply), ("catalogue", cat))
            if v is not None}
    for opt, val in (("--servo-motor", args.servo_motor),
                     ("--servo-gear-ratio", args.servo_gear_ratio)):
        if val is not None and s_kw.get("kind", sd.kind) == "pd":
            raise InputError(opt, val, "needs --servo-drive cascade (the PD loop drives the "
                             "rig's dc servo)")
    if (args.constant_motor is not None or args.constant_supply is not None) \
            and c_kw.get("kind", cd.kind) == "dc":
        raise InputError("--constant-motor" if args.constant_motor is not None
                         else "--constant-supply", args.constant_motor or args.constant_supply,
                         "needs --constant-drive induction")
    thesis = s_kw.get("kind", sd.kind) == "pd" and c_kw.get("kind", cd.kind) == "dc"
    for opt, val in (("--drive-catalogue", cat), ("--bus-capacitance", args.bus_capacitance),
                     ("--chopper-ratio", args.chopper_ratio)):
        if val is not None and thesis:
            raise InputError(opt, val, "is used only with a cascade servo or an induction motor")
    return replace(sd, **s_kw), replace(cd, **c_kw)


def refuse_with_drives(args) -> None:
    """Options of the thesis engine that the drive-machine runs do not have: refused, never
    ignored."""
    for name, given in (("--until-steady", args.until_steady), ("--reference", args.reference),
                        ("--kernel-table", args.kernel_table is not None),
                        ("--inner-steps", args.inner_steps is not None),
                        ("--efficiency", args.efficiency not in (None, 1.0)),
                        ("--study", "variants" in args.study)):
        if given:
            raise InputError(name, getattr(args, name[2:].replace("-", "_")),  # noqa: E501
                             "applies to the thesis' dc drives only (the drive-machine model "
                             "steps at the drive's sample rate over --cycles, lossless "
                             "differential)")


def build_drives(setups, rig, servo_drive, constant_drive) -> list:
    """The drive machines of the motion ``setups`` (every input checked before anything is
    run or written)."""
    from hymac.simulation.drive_machine import build_drive_machine

    return [build_drive_machine(s, rig, servo_drive, constant_drive) for s in setups]


def bus_spec(args, names: dict | None = None):
    """The :class:`~hymac.simulation.drive_energy.BusSpec` of the options (defaults where
    none is given); an error names the option (``names``: the spec's field -> the name to
    give instead, default the command line's)."""
    from hymac.simulation.drive_energy import BusSpec

    kw = {k: v for k, v in (("capacitance", getattr(args, "bus_capacitance", None)),
                            ("chopper_ratio", getattr(args, "chopper_ratio", None)))
          if v is not None}
    try:
        return BusSpec(**kw)
    except InputError as exc:
        opt = names or {"bus.capacitance": "--bus-capacitance",
                        "bus.chopper_ratio": "--chopper-ratio"}
        raise InputError(opt.get(exc.field, exc.field), exc.value, exc.constraint) from None


def run_drives(machines, out: Path, *, cycles: int, start: str, say=None,
               figures: bool = True, bus=None) -> tuple[dict, list, dict]:
    """Run each drive machine of :func:`build_drives`; write ``<run>.csv``,
    ``<run>-thermal.csv`` and ``<run>-energy.csv`` into ``out`` (and with ``figures``
    ``figures/<run>.png``, ``figures/<run>-temperatures.png`` and
    ``figures/<run>-power-flows.png``, :mod:`hymac.simulation.drive_plotting`).  A run that
    diverges is reported and the others carry on.  ``bus``: a
    :class:`~hymac.simulation.drive_energy.BusSpec` (default: its defaults).

    Returns ({run name: summary with its csv files (and figures)}, notes, {run name:
    failure})."""
    from hymac.simulation.drive_energy import BusSpec, drive_energy, energy_columns
    from hymac.simulation.drive_machine import DriveDivergence, simulate_drives
    from hymac.simulation.drive_thermal import drive_heating, heating_columns

    bus = BusSpec() if bus is None else bus
    entries, notes, failures = {}, [], {}
    out.mkdir(parents=True, exist_ok=True)
    for machine in machines:
        notes.extend(machine.notes)
        if say:
            say(f"{machine.name}: {cycles} cycle(s) with the drives, control sample "
                f"{machine.ts * 1e6:.4g} us")
        try:
            run = simulate_drives(machine, cycles=cycles, start=start)
        except DriveDivergence as exc:
            failures[machine.name] = str(exc)
            continue
        path = write_csv(output_file(out, f"{machine.name}.csv"), run.series)
        entry = {"csv": path.name, **run.summary()}
        heating = drive_heating(run)
        energy = drive_energy(run, bus)
        entry["thermal"] = {s: (h if isinstance(h, str) else h.to_dict())
                            for s, h in heating.items()}
        entry["energy_per_cycle"] = energy.to_dict()
        if not energy.periodic:
            entry.setdefault("warnings", []).append(
                f"the last cycle is not yet periodic (kinetic energy changed by "
                f"{energy.periodicity_change_J:.3g} J against {energy.turnover_J:.3g} J "
                "turned over): "
                "its heating and bus figures are those of a transient; run more --cycles or "
                "--start running")
        files = {}
        cols = heating_columns(heating)
        if cols:
            files["thermal"] = write_csv(output_file(out, f"{machine.name}-thermal.csv"),
                                         cols).name
        files["energy"] = write_csv(output_file(out, f"{machine.name}-energy.csv"),
                                    energy_columns(energy)).name
        entry["files"] = files
        if figures:
            from hymac.simulation.drive_plotting import (drive_energy_figure, drive_run_figure,
                                                         drive_thermal_figure)
            fig = drive_run_figure(run, out / "figures" / f"{machine.name}.png")
            entry["figure"] = str(fig.relative_to(out))
            more = [drive_thermal_figure(heating, out / "figures" /
                                         f"{machine.name}-temperatures.png", machine.name),
                    drive_energy_figure(energy, out / "figures" /
                                        f"{machine.name}-power-flows.png", machine.name)]
            entry["figures"] = [str(f.relative_to(out)) for f in more if f is not None]
        entries[machine.name] = entry
    return entries, notes, failures


def heating_and_bus_line(entry: dict) -> str:
    """One stdout line of a drive run's summary: steady winding temperatures and whether a
    braking resistor is needed."""
    parts = []
    for side, h in entry.get("thermal", {}).items():
        if isinstance(h, dict):
            if h["thermal_runaway"]:
                parts.append(f"{side} winding: THERMAL RUNAWAY (limit {h['limit_degC']:.0f} "
                             f"degC passed at cycle {h['cycles_to_limit']})")
            else:
                parts.append(f"{side} winding {h['winding_steady_degC']:.1f} degC steady "
                             f"(limit {h['limit_degC']:.0f})")
    e = entry.get("energy_per_cycle", {})
    for side, b in e.get("separate_drives", {}).items():
        parts.append(f"{side} drive: resistor " + (f"{b['braking_resistor_J']:.3g} J/cycle"
                                                   if b["resistor_needed"] else "not needed"))
    if "shared_bus" in e:
        b = e["shared_bus"]
        parts.append("shared bus: resistor " + (f"{b['braking_resistor_J']:.3g} J/cycle"
                                                if b["resistor_needed"] else "not needed")
                     + f", {b['recirculated_J']:.3g} J recirculated")
    return "; ".join(parts) if parts else "no thermal or bus figures"
