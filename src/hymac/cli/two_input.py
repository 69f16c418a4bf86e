"""``hymac two-input [CONFIG.toml]``: the hybrid five-bar or seven-link press.

Analyses every motion of the machine (default: the bundled seven-link press example), prints
the comparison table (hybrid against two servos) with the verdict and the warnings, and
writes ``summary.json``, ``<motion>.csv``, ``report.html`` and the figures to ``--out``
(``--no-figures``: no figure or animation; the report says so).
"""

from __future__ import annotations

from pathlib import Path

from hymac import console
from hymac.errors import InputError

__all__ = ["add_arguments", "main_from_args"]


def add_arguments(parser) -> None:
    """``[CONFIG] [--motion NAME|all] [--points N] [--out DIR] [--no-figures] [--frames N]
    [-q]``."""
    parser.add_argument("config", nargs="?", type=Path, default=None, metavar="CONFIG",
                        help="two-input machine TOML with a [five_bar] or [seven_link] table "
                             "(default: the bundled seven-link press; 'hymac examples' "
                             "copies it)")
    parser.add_argument("--motion", default="all",
                        help="motion or path key ([motions] / [paths]), comma list or 'all'")
    parser.add_argument("--points", type=int, default=360,
                        help="samples per cycle (16 ... 20000, default 360)")
    parser.add_argument("--margin-deg", type=float, default=10.0,
                        help="warn when a singularity measure comes within this angle "
                             "(default 10 deg)")
    console.add_out(parser, "two-input")
    console.add_no_figures(parser)
    parser.add_argument("--frames", type=int, default=60,
                        help="frames of the animation (2 ... 400; 0: no animation)")
    parser.add_argument("--simulate", type=int, default=0, metavar="CYCLES",
                        help="also simulate the closed loop for CYCLES cycles (1 ... 50; "
                             "compiled, milliseconds a cycle)")
    parser.add_argument("--drive", choices=("dc", "ac", "ideal"), default=None,
                        help="the simulated drives: 'dc' (default) the thesis' dc motors with "
                             "their armatures (shunt motor at constant voltage, servo with its "
                             "amplifier's voltage law; a rig TOML: the rig's own motors "
                             "and [gains.<motion>], as 'hymac simulate' runs them), 'ac' "
                             "a catalogue PMSM with its drive's "
                             "cascade on the servo crank and an induction motor on the "
                             "constant-speed crank (the TOML's [servo] / [constant_drive], or "
                             "the options below; the default when the TOML has both; a rig "
                             "TOML: in place of its dc motors, on its shafts, by default "
                             "motors of its ratings, the induction motor on an inverter), "
                             "'ideal' "
                             "torque sources (the default with --kernel-table or --integrator)")
    parser.add_argument("--servo-motor", default=None, metavar="NAME",
                        help="--drive ac: catalogue name of the servo's PMSM (overrides "
                             "[servo].motor)")
    parser.add_argument("--constant-motor", default=None, metavar="NAME",
                        help="--drive ac: catalogue name of the induction motor (overrides "
                             "[constant_drive].motor)")
    parser.add_argument("--constant-supply", choices=("mains", "inverter"), default=None,
                        help="--drive ac: the induction motor on the mains or on an inverter "
                             "with a speed loop (overrides [constant_drive].supply; default "
                             "mains, a rig TOML's: inverter)")
    parser.add_argument("--drive-catalogue", type=Path, default=None, metavar="FILE",
                        help="--drive ac: drive catalogue of the motors (default: the bundled "
                             "drives-sourced.toml and drives-example.toml)")
    parser.add_argument("--bus-capacitance", type=float, default=None, metavar="F",
                        help="--drive ac: each drive's dc-bus capacitance in farad (default "
                             "470e-6; a shared bus has the sum)")
    parser.add_argument("--chopper-ratio", type=float, default=None, metavar="R",
                        help="--drive ac: braking-chopper threshold over the rectifier voltage "
                             "(default 780/540)")
    parser.add_argument("--integrator", choices=("rk4", "dop853", "dopri5"), default=None,
                        help="integrator of the ideal drives' simulation: 'rk4' (default) "
                             "fixed-step classical Runge-Kutta, 'dop853' Dormand-Prince 8th "
                             "order with step control, its steps on the cam's knots, "
                             "'dopri5' the same with the Dormand-Prince 5(4) pair (fewer "
                             "evaluations at a loose tolerance)")
    parser.add_argument("--tolerance", type=float, default=None, metavar="TOL",
                        help="--integrator dop853 / dopri5: the step control's rtol = atol "
                             "(default 1e-9; dopri5 matches scipy's RK45 at 1e-8 with 1e-7)")
    parser.add_argument("--motors", type=Path, default=None, metavar="RIG",
                        help="rig TOML whose [constant_speed_motor] and [servo_motor] drive "
                             "the dc model of a five-bar or press (default: the bundled "
                             "thesis rig's; a rig TOML's machine runs its own)")
    parser.add_argument("--kernel-table", type=int, default=None, metavar="CELLS",
                        help="simulate on tabulated linkage terms of CELLS cells a turn "
                             "(16 ... 65536, e.g. 4 x --points; used if they meet their "
                             "stated error, else the exact terms; default: exact)")
    console.add_quiet(parser)


def _load(path):
    from hymac.config_two_input import load_two_input
    return load_two_input(path)


def _table(result) -> str:
    """Per motion: each servo's own figures (the hybrid's servo; the two-servo machine's
    servo 1 and servo 2), the two-servo totals of the figures that add and the ratio hybrid
    / two-servo total (:data:`~hymac.analysis.two_input.RATIO_DEFINITION`)."""
    keys = [("peak_power_W", "installed_peak_power_W", "installed servo peak power [W]"),
            ("peak_torque_Nm", None, "peak servo torque [N m]"),
            ("rms_torque_Nm", None, "RMS servo torque [N m]"),
            ("peak_speed_rad_s", None, "peak servo speed [rad/s]"),
            ("energy_motoring_J", "energy_motoring_J", "servo energy motoring [J]"),
            ("energy_regenerating_J", "energy_regenerating_J", "servo energy regenerated [J]")]
    from hymac.analysis.two_input_obtained import obtained_note
    lines = []
    for name, m in result.motions.items():
        c = m.comparison()
        h, s = c["hybrid"], c["two_servo"]
        lines.append(f"motion {name}  (period {m.period * 1e3:.4g} ms, {len(m.t)} points)")
        lines.append(f"  {'':31s} {'hybrid':>10s} {'two servos':^34s}")
        lines.append(f"  {'figure':31s} {'servo':>10s} {'servo 1':>10s} {'servo 2':>10s} "
                     f"{'total':>10s} {'ratio':>7s}")
        for k, tk, label in keys:
            r = c["ratio"][tk] if tk else None
            tot = f"{s['total'][tk]:10.4g}" if tk else f"{'-':>10s}"
            lines.append(f"  {label:31s} {h['servo'][k]:10.4g} {s['servo_1'][k]:10.4g} "
                         f"{s['servo_2'][k]:10.4g} {tot} "
                         f"{'-' if r is None else format(r, '7.3f'):>7s}")
        lines.append("  ratio: the hybrid's servo / the two servos' total, for the figures that "
                     "add; servo 2 is the hybrid's servo itself")
        lines.append("  " + obtained_note(m))
        if m.interpolation is not None:
            from hymac.analysis.two_input_path_interpolation import interpolation_text
            lines.append("  " + interpolation_text(m.interpolation))
        lines.append("  verdict: " + m.verdict())
        for w in m.warnings:
            lines.append("  warning: " + w)
    return "\n".join(lines)


_AC_OPTIONS = (("--servo-motor", "servo_motor"), ("--constant-motor", "constant_motor"),
               ("--constant-supply", "constant_supply"), ("--drive-catalogue", "drive_catalogue"),
               ("--bus-capacitance", "bus_capacitance"), ("--chopper-ratio", "chopper_ratio"))
#: Keyword of :func:`hymac.simulation.two_input_machine.plan_run` -> the option giving it.
_PLAN_OPTIONS = {"cycles": "--simulate", "drive": "--drive", "integrator": "--integrator",
                 "tolerance": "--tolerance", "kernel_table": "--kernel-table",
                 "motors": "--motors", "servo_motor": "--servo-motor",
                 "servo_drive": "--servo-motor", "constant_drive": "--constant-motor",
                 "constant_motor": "--constant-motor", "constant_supply": "--constant-supply",
                 "drive_catalogue": "--drive-catalogue", "bus_capacitance": "--bus-capacitance",
                 "chopper_ratio": "--chopper-ratio"}


def _plan(args, machine):
    """The run of ``--simulate`` (:func:`hymac.simulation.two_input_machine.plan_run`, the
    same decision as :func:`hymac.simulate_machine`'s), its errors naming the options."""
    from hymac.simulation.two_input_machine import plan_run

    try:
        return plan_run(machine, args.simulate, args.drive, integrator=args.integrator,
                        tolerance=args.tolerance, kernel_table=args.kernel_table,
                        motors=args.motors, servo_motor=args.servo_motor,
                        constant_motor=args.constant_motor,
                        constant_supply=args.constant_supply,
                        drive_catalogue=args.drive_catalogue,
                        bus_capacitance=args.bus_capacitance,
                        chopper_ratio=args.chopper_ratio)
    except InputError as e:
        if e.field in _MISSING_MOTOR and e.value is None:
            raise _missing_motor(_missing_sides(e.field, args, machine), args,
                                 machine) from None
        raise _option_error(e, args) from None


#: An ac run without a motor for a side: (option, TOML table and key, what it is, the
#: key of :func:`~hymac.studies.two_input_drive_sizing.suggested_ac_motors`).
_MISSING_MOTOR = {"servo_drive": ("--servo-motor", "[servo] motor", "the servo's PMSM",
                                  "servo"),
                  "constant_drive": ("--constant-motor", "[constant_drive] motor",
                                     "the constant-speed crank's induction motor",
                                     "constant")}


def _missing_sides(field, args, machine) -> list:
    """The fields of :data:`_MISSING_MOTOR` an ac run lacks: ``field`` (the one
    :func:`~hymac.simulation.two_input_machine.plan_run` refused first) and, where it is the
    servo's, the constant-speed side too when neither ``--constant-motor`` nor the TOML's
    ``[constant_drive]`` names an induction motor (a dc ``[constant_drive]`` needs none)."""
    if field != "servo_drive" or args.constant_motor:
        return [field]
    cd = machine.constant_drive_spec
    constant_given = cd is not None and (getattr(cd, "kind", None) == "dc"
                                         or bool(getattr(cd, "motor", None)))
    return [field] if constant_given else ["servo_drive", "constant_drive"]


def _missing_motor(fields, args, machine):
    """The user's error of ``--drive ac`` without a motor for one side or both (``fields``,
    keys of :data:`_MISSING_MOTOR`), all named in one message: the option or the TOML key
    to give, with a motor of the bundled catalogue that passes the sizing's static checks
    on the machine's first motion (none named where the check fails)."""
    try:
        from hymac.studies.two_input_drive_sizing import suggested_ac_motors
        console.progress("two-input", args.quiet)("choosing example motors for the message"
                                                  if len(fields) > 1 else
                                                  "choosing an example motor for the message")
        names = suggested_ac_motors(machine)
    except InputError:
        names = {}
    needs = []
    for field in fields:
        option, key, what, side = _MISSING_MOTOR[field]
        name = names.get(side)
        example = (f' (e.g. {option} "{name}": of the bundled catalogue, it passes the '
                   "sizing's static checks on this machine)" if name else "")
        needs.append(f"{what} by its catalogue name: give {option} NAME or {key} = NAME in "
                     f"the machine's TOML{example}")
    options = " and ".join(_MISSING_MOTOR[f][0] for f in fields)
    return InputError(options, None, "--drive ac needs " + "; and ".join(needs) +
                      "; `hymac two-input-size` chooses both motors and confirms them in the "
                      "ac simulation")


def _option_error(e, args):
    """``e`` with its field renamed to the command-line option that gave the value."""
    if e.field in _PLAN_OPTIONS:
        return InputError(_PLAN_OPTIONS[e.field], e.value, e.constraint)
    for field, opt, key in (("kernel_table", "--kernel-table", "kernel_table"),
                            ("tolerance", "--tolerance", "tolerance"),
                            ("servo.motor", "--servo-motor", "servo_motor"),
                            ("constant_drive.motor", "--constant-motor", "constant_motor"),
                            ("catalogue", "--drive-catalogue", "drive_catalogue")):
        if e.field == field and getattr(args, key) is not None:
            return InputError(opt, e.value, e.constraint)
    return e


def _cycles(n: int) -> str:
    return f"{n} cycle" + ("" if n == 1 else "s")


def _last_of(n: int) -> str:
    return "one cycle" if n == 1 else f"last of {n} cycles"


#: The compiled entry kernel of each run (drive, integrator; the differential's dc loop):
#: its callees are compiled into it, so its cache tells whether the run compiles.
_ENTRY_KERNELS = {("ideal", "rk4"): ("two_input_kernel", "run_loop"),
                  ("ideal", "dopri5"): ("two_input_dopri5", "run_adaptive"),
                  ("ideal", "dop853"): ("two_input_dop853", "run_adaptive"),
                  ("dc", None): ("two_input_dc_kernel", "run_dc_loop"),
                  ("dc", "differential"): ("two_input_dc_differential_kernel",
                                           "run_differential_dc_loop"),
                  ("ac", None): ("two_input_ac_kernel", "run_ac_loop")}


def _kernels_cold(plan, machine) -> bool:
    """The run's entry kernel has no machine code in the compiler's disk cache
    (:func:`hymac._jit.cache_is_cold`): its first call compiles for 40-80 s."""
    import importlib
    from hymac._jit import cache_is_cold
    drive = plan.drive
    key = ((drive, plan.integrator) if drive == "ideal" else
           (drive, "differential") if drive == "dc" and getattr(machine, "kind", None)
           == "differential" else (drive, None))
    entry = _ENTRY_KERNELS.get(key)
    if entry is None:
        return False
    module = importlib.import_module(f"hymac.simulation.{entry[0]}")
    return cache_is_cold(getattr(module, entry[1]))


def main_from_args(args) -> int:
    """Run ``hymac two-input``; returns 0, or 3 when a motion's machine does not repeat its
    cycle (``follows_design`` False: not rated, no flywheel); bad input raises an
    :class:`~hymac.errors.InputError`: the CLI exits 2."""
    from hymac.results.energy_words import ELECTRICAL, MECHANICAL
    from hymac.simulation.two_input_output import energy_span
    import math

    from hymac.analysis.two_input import analyse_two_input, motion_selection
    from hymac.io import output_file, write_csv, write_json

    progress = console.progress("two-input", args.quiet)
    machine = _load(args.config)
    if not 0.0 < args.margin_deg < 90.0:
        raise InputError("--margin-deg", args.margin_deg, "must lie in (0, 90) deg")
    if args.frames != 0 and not 2 <= args.frames <= 400:
        raise InputError("--frames", args.frames, "must be 0 or in [2, 400]")
    if not 0 <= args.simulate <= 50:
        raise InputError("--simulate", args.simulate, "must be 0 (none) or in [1, 50] cycles")
    if not args.simulate:
        for opt, key in _AC_OPTIONS:
            if getattr(args, key) is not None:
                raise InputError(opt, getattr(args, key), "needs --simulate CYCLES")
    if args.tolerance is not None and args.integrator not in ("dop853", "dopri5"):
        raise InputError("--tolerance", args.tolerance, "is for --integrator dop853 or dopri5 "
                         "(RK4 runs at its fixed step)" if args.simulate else
                         "needs --simulate CYCLES and --integrator dop853 or dopri5")
    plan = _plan(args, machine) if args.simulate else None
    names = motion_selection(machine, args.motion, "--motion")
    result = analyse_two_input(machine, names, args.points,
                               math.sin(math.radians(args.margin_deg)), progress)
    sims = {}
    if plan is not None:
        # the drives, the stroke check, the accuracy and the periodicity: the same run as
        # hymac.simulate_machine's (simulation/two_input_machine.py)
        from hymac.simulation.two_input_machine import run_machine
        if _kernels_cold(plan, machine):
            progress("compiling the simulation kernels (first run only, ~1 min)")
        for name, m in result.motions.items():
            progress(f"simulating motion {name} for {_cycles(plan.cycles)} ({plan.drive} "
                     "drives)")
            try:
                sims[name] = run_machine(machine, m, plan)
            except InputError as e:
                raise _option_error(e, args) from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    def put(file: str) -> Path:             # a motion's file: refused unless inside out
        return output_file(out, file)

    summary = result.summary()
    # --simulate: the last cycle's time series and the summary's simulation entry per motion
    # the run's files: written here, named in the summary and listed in the report, one list
    from hymac.simulation.two_input_output import (simulation_files, simulation_summary,
                                                   write_simulation_files)
    sim_files = {name: simulation_files(name, sim) for name, sim in sims.items()}
    for name, sim in sims.items():
        csv, files = write_simulation_files(out, sim_files[name])
        summary["motions"][name]["simulation"] = simulation_summary(sim, csv, files)
    write_json(out / "summary.json", summary)
    for name, m in result.motions.items():
        write_csv(put(f"{name}.csv"), m.columns())
    pngs = []
    if not args.no_figures:
        from hymac.report import two_input_figures as fig
        for name, m in result.motions.items():
            progress(f"drawing motion {name}")
            planar = hasattr(m.linkage, "state")    # else the differential's slider-crank
            if planar:
                pngs.append(fig.save(fig.mechanism_positions(m), put(f"{name}-positions")))
                pngs.append(fig.save(fig.output_path(m), put(f"{name}-path")))
            else:
                from hymac.report import differential_figures as dfig
                pngs.append(fig.save(dfig.differential_positions(m, machine),
                                     put(f"{name}-positions")))
            pngs.append(fig.save(fig.input_motions(m), put(f"{name}-inputs")))
            pngs.append(fig.save(fig.torques_and_powers(m), put(f"{name}-torques")))
            if args.frames and planar:
                fig.animation(m, put(f"{name}-animation.gif"), frames=args.frames)
            elif args.frames:
                dfig.differential_animation(m, put(f"{name}-animation.gif"), machine,
                                            frames=args.frames)
            if name in sims:
                pngs.append(fig.save(fig.simulation(m, sims[name]), put(f"{name}-simulation")))
            if name in sims and sims[name].energy_per_cycle is not None:
                # the ac run's temperatures over cycles and power flows (hymac simulate's)
                from hymac.simulation.drive_plotting import drive_energy_figure, \
                    drive_thermal_figure
                pngs += [f for f in (
                    drive_thermal_figure(sims[name].heating, put(f"{name}-temperatures.png"),
                                         name),
                    drive_energy_figure(sims[name].energy_per_cycle,
                                        put(f"{name}-power-flows.png"), name)) if f is not None]
    from hymac.pages.render import command_line
    from hymac.report.two_input_page import write_two_input_report
    write_two_input_report(out, result, pngs, sims, command_line(args),
                           figures_skipped=args.no_figures, files=sim_files)
    print(_table(result))
    for name, sim in sims.items():
        print(f"simulated {name} ({sim.model} drives, {_last_of(sim.cycles)}): "
              "constant-speed crank speed "
              f"fluctuation {100 * sim.speed_fluctuation:.3g} %, output error "
              f"{sim.tracking_error * 1e3:.3g} mm, servo peak torque "
              f"{sim.servo_peak_torque:.4g} N m"
              + ("" if sim.integrals is None else
                 f", servo RMS torque {sim.integrals.servo.torque_rms:.4g} N m (+- "
                 f"{sim.integrals.servo.torque_rms_bound:.2g}, crank turn "
                 f"{sim.integrals.turn} at every step), servo energy, "
                 f"{MECHANICAL}, {sim.integrals.servo.energy_motoring:.4g} J motoring / "
                 f"{sim.integrals.servo.energy_regenerating:.4g} J regenerated")
              + ("" if sim.model != "ac" else
                 " (the servo's electromagnetic torque k_T i_q; its shaft's less the iron "
                 f"loss; {ELECTRICAL}: energy_per_cycle, the report's energy per cycle)")
              + ("" if args.kernel_table is None else f"; linkage terms: {sim.terms}")
              + ("" if sim.integrator == "rk4" else
                 f"; integrator {sim.integrator} at tolerance {sim.tolerance:g}, "
                 f"{sim.evaluations} evaluations")
              + ("" if sim.energy is None else
                 f"; energy residual {sim.energy['closure_J']:.3g} J (bound "
                 f"{sim.energy['closure_bound_J']:.3g} J, {energy_span(sim)})"))
        if sim.accuracy is not None:
            print(f"  output error [{name} simulation]: {sim.accuracy.text()}")
        if sim.settling is not None and sim.settling.settled:     # else: its warning says
            print(f"  periodicity [{name} simulation]: {sim.settling.text()}")
        if (sim.drives or {}).get("law"):
            print(f"  drives [{name} simulation]: {sim.drives['law']}")
        if sim.energy_per_cycle is not None:
            from hymac.simulation.drive_command import heating_and_bus_line
            print(f"  drives [{name} simulation]: "
                  + heating_and_bus_line(summary["motions"][name]["simulation"])
                  + f" (over {sim.energy_per_cycle.obtained})")
        for w in sim.warnings:
            print(f"  warning [{name} simulation]: {w}")
    progress(f"wrote {out}")
    # a machine that does not repeat its cycle has no rating: the run gave no answer for it
    if any(not m.follows_design for m in result.motions.values()):
        return console.NO_ANSWER
    return 0
