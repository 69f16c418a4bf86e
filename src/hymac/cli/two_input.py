"""``hymac two-input [CONFIG.toml]``: the hybrid five-bar or seven-link press.

Analyses every motion of the machine (default: the bundled seven-link press example), prints
the comparison table (hybrid against two servos) with the verdict and the warnings, and
writes ``summary.json``, ``<motion>.csv``, ``report.html`` and the figures to ``--out``
(``--no-figures``: no figure or animation; the report says so).
"""

from __future__ import annotations

from pathlib import Path

from hymac import console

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
                             "(five-bar and press) a catalogue PMSM with its drive's "
                             "cascade on the servo crank and an induction motor on the "
                             "constant-speed crank (the TOML's [servo] / [constant_drive], or "
                             "the options below; the default when the TOML has both), 'ideal' "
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
                             "mains)")
    parser.add_argument("--drive-catalogue", type=Path, default=None, metavar="FILE",
                        help="--drive ac: drive catalogue of the motors (default: the bundled "
                             "drives-sourced.toml and drives-example.toml)")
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
    from hymac.analysis.two_input_obtained import obtained_note
    rows = [("figure", "hybrid", "two servos", "ratio")]
    keys = [("installed_peak_power_W", "installed servo peak power [W]"),
            ("peak_torque_Nm", "peak servo torque [N m]"),
            ("rms_torque_Nm", "RMS servo torque [N m] (1)"),
            ("peak_speed_rad_s", "peak servo speed [rad/s]"),
            ("energy_motoring_J", "servo energy motoring [J]"),
            ("energy_regenerating_J", "servo energy regenerated [J]")]
    lines = []
    for name, m in result.motions.items():
        c = m.comparison()
        lines.append(f"motion {name}  (period {m.period * 1e3:.4g} ms, {len(m.t)} points)")
        lines.append(f"  {'figure':34s} {'hybrid':>12s} {'two servos':>12s} {'ratio':>7s}")
        for k, label in keys:
            r = c["ratio"][k]
            lines.append(f"  {label:34s} {c['hybrid'][k]:12.4g} {c['two_servo'][k]:12.4g} "
                         f"{'-' if r is None else format(r, '7.3f'):>7s}")
        lines.append("  (1) two servos: the root-sum-square of both servos' RMS torques")
        lines.append("  " + obtained_note(m))
        lines.append("  verdict: " + m.verdict())
        for w in m.warnings:
            lines.append("  warning: " + w)
    return "\n".join(lines)


_AC_OPTIONS = (("--servo-motor", "servo_motor"), ("--constant-motor", "constant_motor"),
               ("--constant-supply", "constant_supply"), ("--drive-catalogue", "drive_catalogue"))


def _ac_drives(args, machine):
    """``(ServoDrive, ConstantDrive)`` of ``--drive ac``: the machine's ``[servo]`` and
    ``[constant_drive]`` with the options' overrides (``(None, None)`` for the other
    drives, whose options are refused); sets ``args.drive`` when not given (``ac`` when the
    TOML has both tables, else ``dc``, or ``ideal`` with ``--kernel-table`` or
    ``--integrator``)."""
    from dataclasses import replace

    from hymac.drives.machine_drives import ConstantDrive, ServoDrive
    from hymac.errors import InputError

    sd, cd = machine.servo_drive_spec, machine.constant_drive_spec
    if args.drive is None:
        ideal = args.kernel_table is not None or args.integrator is not None
        args.drive = ("ideal" if ideal else
                      "ac" if sd is not None and cd is not None else "dc")
    if args.drive != "ac":
        for opt, key in _AC_OPTIONS:
            if getattr(args, key) is not None:
                raise InputError(opt, getattr(args, key), f"is for --drive ac (not {args.drive})")
        return None, None
    for opt, given in (("--kernel-table", args.kernel_table), ("--motors", args.motors),
                       ("--integrator", args.integrator)):
        if given is not None:
            raise InputError(opt, str(given), "is not for --drive ac (it runs on the exact "
                             "terms with catalogue motors)")
    cat = None if args.drive_catalogue is None else str(args.drive_catalogue)
    motor = args.servo_motor or (sd.motor if sd is not None else None)
    if not motor:
        raise InputError("--servo-motor", None, "--drive ac needs the servo's catalogue PMSM: "
                         "--servo-motor NAME, or [servo] motor = NAME in the machine's TOML")
    sd = replace(sd or ServoDrive("cascade", motor), motor=motor,
                 **({} if cat is None else {"catalogue": cat}))
    motor = args.constant_motor or (cd.motor if cd is not None else None)
    if not motor:
        raise InputError("--constant-motor", None, "--drive ac needs the induction motor's "
                         "catalogue name: --constant-motor NAME, or [constant_drive] motor = "
                         "NAME in the machine's TOML")
    cd = replace(cd or ConstantDrive("induction", motor=motor), motor=motor,
                 **({} if cat is None else {"catalogue": cat}),
                 **({} if args.constant_supply is None else {"supply": args.constant_supply}))
    return sd, cd


def _option_error(e, args):
    """``e`` with its field renamed to the command-line option that gave the value."""
    from hymac.errors import InputError

    for field, opt, key in (("kernel_table", "--kernel-table", "kernel_table"),
                            ("tolerance", "--tolerance", "tolerance"),
                            ("servo.motor", "--servo-motor", "servo_motor"),
                            ("constant_drive.motor", "--constant-motor", "constant_motor"),
                            ("catalogue", "--drive-catalogue", "drive_catalogue")):
        if e.field == field and getattr(args, key) is not None:
            return InputError(opt, e.value, e.constraint)
    return e


def main_from_args(args) -> int:
    """Run ``hymac two-input``; returns 0 (bad input raises an
    :class:`~hymac.errors.InputError`: the CLI exits 2)."""
    import math

    from hymac.errors import InputError
    from hymac.analysis.two_input import analyse_two_input, motion_selection
    from hymac.io import write_csv, write_json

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
    names = motion_selection(machine, args.motion, "--motion")
    result = analyse_two_input(machine, names, args.points,
                               math.sin(math.radians(args.margin_deg)), progress)
    sims, accuracy = {}, {}
    if args.simulate:
        from hymac.simulation.two_input import simulate_two_input
        differential = machine.kind == "differential"
        if differential and args.drive == "ac":
            raise InputError("--drive", "ac", "is for the five-bar and the press: the "
                             "differential machine runs its rig's dc motors (--drive dc) or "
                             "torque sources (--drive ideal)")
        ac = _ac_drives(args, machine)
        if args.drive == "dc" and args.kernel_table is not None:
            raise InputError("--kernel-table", args.kernel_table,
                             "is for --drive ideal (the dc model runs on the exact terms)")
        if args.drive == "dc" and args.integrator is not None:
            raise InputError("--integrator", args.integrator,
                             "is for --drive ideal (the dc model has its own RK4 loop)")
        if differential and args.drive == "dc" and args.motors is not None:
            raise InputError("--motors", str(args.motors), "is for the five-bar and the press: "
                             "the differential machine runs its rig's own motors")
        motors = {}
        if args.drive == "dc" and not differential:
            from hymac.config import load_rig
            try:
                rig = load_rig(args.motors)
            except InputError as e:
                if e.field != "config":
                    raise
                raise InputError("--motors", e.value, e.constraint) from None
            motors = dict(constant_motor=rig.constant_speed_motor, servo_motor=rig.servo_motor)
        for name, m in result.motions.items():
            progress(f"simulating motion {name} for {args.simulate} cycles ({args.drive} drives)")
            try:
                if args.drive == "dc" and differential:
                    from hymac.simulation.two_input_dc_differential import simulate_differential_dc
                    sims[name] = simulate_differential_dc(machine, m, cycles=args.simulate)
                elif args.drive == "dc":
                    from hymac.simulation.two_input_dc import (design_dc_drives,
                                                               simulate_two_input_dc)
                    sims[name] = simulate_two_input_dc(machine, m, design_dc_drives(
                        machine, m, **motors), cycles=args.simulate)
                elif args.drive == "ac":
                    from hymac.simulation.two_input_ac import simulate_two_input_ac
                    sims[name] = simulate_two_input_ac(machine, m, *ac, cycles=args.simulate)
                else:
                    tol = {} if args.tolerance is None else {"tolerance": args.tolerance}
                    sims[name] = simulate_two_input(machine, m, cycles=args.simulate,
                                                    kernel_table=args.kernel_table,
                                                    integrator=args.integrator or "rk4", **tol)
            except InputError as e:
                raise _option_error(e, args) from None
            # the output leaving the designed stroke or dwell: a warning; the ideal run's
            # output error: its step-halving bound (simulation/two_input_stroke.py)
            from hymac.simulation.two_input_stroke import checked_run, output_accuracy
            sims[name] = checked_run(machine, m, sims[name])
            if args.drive == "ideal":
                accuracy[name] = output_accuracy(machine, m, sims[name], simulate_two_input,
                                                 cycles=args.simulate,
                                                 kernel_table=args.kernel_table)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = result.summary()
    # --simulate: the last cycle's time series and the summary's simulation entry per motion
    from hymac.simulation.two_input_output import simulation_columns, simulation_summary
    for name, sim in sims.items():
        write_csv(out / f"{name}-simulation.csv", simulation_columns(sim))
        summary["motions"][name]["simulation"] = simulation_summary(sim, f"{name}-simulation.csv")
        if accuracy.get(name) is not None:
            summary["motions"][name]["simulation"]["output_error_accuracy_m"] = \
                accuracy[name].to_dict()
    write_json(out / "summary.json", summary)
    for name, m in result.motions.items():
        write_csv(out / f"{name}.csv", m.columns())
    pngs = []
    if not args.no_figures:
        from hymac.report import two_input_figures as fig
        for name, m in result.motions.items():
            progress(f"drawing motion {name}")
            planar = hasattr(m.linkage, "state")    # else the differential's slider-crank
            if planar:
                pngs.append(fig.save(fig.mechanism_positions(m), out / f"{name}-positions"))
                pngs.append(fig.save(fig.output_path(m), out / f"{name}-path"))
            else:
                from hymac.report import differential_figures as dfig
                pngs.append(fig.save(dfig.differential_positions(m, machine),
                                     out / f"{name}-positions"))
            pngs.append(fig.save(fig.input_motions(m), out / f"{name}-inputs"))
            pngs.append(fig.save(fig.torques_and_powers(m), out / f"{name}-torques"))
            if args.frames and planar:
                fig.animation(m, out / f"{name}-animation.gif", frames=args.frames)
            elif args.frames:
                dfig.differential_animation(m, out / f"{name}-animation.gif", machine,
                                            frames=args.frames)
            if name in sims:
                pngs.append(fig.save(fig.simulation(m, sims[name]), out / f"{name}-simulation"))
    from hymac.pages.render import command_line
    from hymac.report.two_input_page import write_two_input_report
    write_two_input_report(out, result, pngs, sims, command_line(args),
                           figures_skipped=args.no_figures)
    print(_table(result))
    for name, sim in sims.items():
        print(f"simulated {name} ({sim.model} drives, last of {args.simulate} cycles): "
              "constant-speed crank speed "
              f"fluctuation {100 * sim.speed_fluctuation:.3g} %, output error "
              f"{sim.tracking_error * 1e3:.3g} mm, servo peak torque "
              f"{float(abs(sim.servo_torque).max()):.4g} N m"
              + ("" if args.kernel_table is None else f"; linkage terms: {sim.terms}")
              + ("" if args.integrator is None else
                 f"; integrator {sim.integrator}, {sim.evaluations} evaluations")
              + ("" if sim.energy is None else
                 f"; energy residual {sim.energy['closure_J']:.3g} J (bound "
                 f"{sim.energy['closure_bound_J']:.3g} J)"))
        if accuracy.get(name) is not None:
            print(f"  output error [{name} simulation]: {accuracy[name].text()}")
        if (sim.drives or {}).get("law"):
            print(f"  drives [{name} simulation]: {sim.drives['law']}")
        for w in sim.warnings:
            print(f"  warning [{name} simulation]: {w}")
    progress(f"wrote {out}")
    return 0
