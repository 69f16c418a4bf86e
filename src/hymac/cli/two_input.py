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
    parser.add_argument("--drive", choices=("dc", "ideal"), default=None,
                        help="the simulated drives: 'dc' (default) the thesis' dc motors with "
                             "their armatures (shunt motor at constant voltage, servo with its "
                             "amplifier's voltage law), 'ideal' torque sources (the default "
                             "with --kernel-table)")
    parser.add_argument("--motors", type=Path, default=None, metavar="RIG",
                        help="rig TOML whose [constant_speed_motor] and [servo_motor] drive "
                             "the dc model (default: the bundled thesis rig's)")
    parser.add_argument("--kernel-table", type=int, default=None, metavar="CELLS",
                        help="simulate on tabulated linkage terms of CELLS cells a turn "
                             "(16 ... 65536, e.g. 4 x --points; used if they meet their "
                             "stated error, else the exact terms; default: exact)")
    console.add_quiet(parser)


def _load(path):
    from hymac.config_two_input import load_two_input
    return load_two_input(path)


def _table(result) -> str:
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
        lines.append("  verdict: " + m.verdict())
        for w in m.warnings:
            lines.append("  warning: " + w)
    return "\n".join(lines)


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
    names = motion_selection(machine, args.motion, "--motion")
    result = analyse_two_input(machine, names, args.points,
                               math.sin(math.radians(args.margin_deg)), progress)
    sims = {}
    if args.simulate:
        from hymac.simulation.two_input import simulate_two_input
        if args.drive is None:
            args.drive = "dc" if args.kernel_table is None else "ideal"
        if args.drive == "dc" and args.kernel_table is not None:
            raise InputError("--kernel-table", args.kernel_table,
                             "is for --drive ideal (the dc model runs on the exact terms)")
        motors = {}
        if args.drive == "dc":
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
                if args.drive == "dc":
                    from hymac.simulation.two_input_dc import design_dc_drives, simulate_two_input_dc
                    sims[name] = simulate_two_input_dc(machine, m, design_dc_drives(
                        machine, m, **motors), cycles=args.simulate)
                else:
                    sims[name] = simulate_two_input(machine, m, cycles=args.simulate,
                                                    kernel_table=args.kernel_table)
            except InputError as e:
                if e.field != "kernel_table":
                    raise
                raise InputError("--kernel-table", e.value, e.constraint) from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = result.summary()
    # --simulate: the last cycle's time series and the summary's simulation entry per motion
    from hymac.simulation.two_input_output import simulation_columns, simulation_summary
    for name, sim in sims.items():
        write_csv(out / f"{name}-simulation.csv", simulation_columns(sim))
        summary["motions"][name]["simulation"] = simulation_summary(sim, f"{name}-simulation.csv")
    write_json(out / "summary.json", summary)
    for name, m in result.motions.items():
        write_csv(out / f"{name}.csv", m.columns())
    pngs = []
    if not args.no_figures:
        from hymac.report import two_input_figures as fig
        for name, m in result.motions.items():
            progress(f"drawing motion {name}")
            pngs.append(fig.save(fig.mechanism_positions(m), out / f"{name}-positions"))
            pngs.append(fig.save(fig.output_path(m), out / f"{name}-path"))
            pngs.append(fig.save(fig.input_motions(m), out / f"{name}-inputs"))
            pngs.append(fig.save(fig.torques_and_powers(m), out / f"{name}-torques"))
            if args.frames:
                fig.animation(m, out / f"{name}-animation.gif", frames=args.frames)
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
              + ("" if sim.energy is None else
                 f"; energy residual {sim.energy['closure_J']:.3g} J (bound "
                 f"{sim.energy['closure_bound_J']:.3g} J)"))
        for w in sim.warnings:
            print(f"  warning [{name} simulation]: {w}")
    progress(f"wrote {out}")
    return 0
