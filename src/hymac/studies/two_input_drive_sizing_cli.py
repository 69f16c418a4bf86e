"""``hymac two-input-size [CONFIG.toml]``: choose the two-input machine's servo PMSM and
induction motor x flywheel from a drive catalogue by the slider-crank sizing's rules and
confirm them in the machine's ac simulation (:mod:`hymac.studies.two_input_drive_sizing`).

Writes ``summary.json`` (``motions.<m>.arrangements.hybrid``: the sizing as ``hymac size``
writes it, with ``machine_closed_loop`` the ac confirmation; ``motions.<m>.simulation``:
the confirming run as ``hymac two-input --simulate --drive ac`` writes it) and the
confirming run's ``<motion>-simulation.csv``, ``-thermal.csv`` and ``-energy.csv``,
``report.html`` with the figures ``torque_speed_<motion>.png`` and ``heating_<motion>.png``
(:mod:`hymac.studies.two_input_drive_sizing_report`; ``--no-figures``: none drawn); prints
one line per motion and role.  Exit status 0 when every motion's drives are confirmed, 3
(:data:`hymac.console.NO_ANSWER`) when the sizing ran but some motion has none confirmed,
2 on bad input.
"""

from __future__ import annotations

from pathlib import Path

from hymac import console
from hymac.errors import InputError

__all__ = ["add_arguments", "main_from_args", "DEFAULT_CATALOGUE"]

#: The catalogues searched by default (the bundled sourced and example catalogues).
DEFAULT_CATALOGUE = "drives-sourced.toml,drives-example.toml"


def add_arguments(parser) -> None:
    """``[CONFIG] [--catalogue FILES] [--motion NAME|all] [--points N] [--cycles N]
    [--supply mains|inverter] [--flywheels LIST] [--cost rated_power|price] [rule options]
    [--bus-capacitance F] [--chopper-ratio R] [--out DIR] [--no-figures] [-q]``."""
    parser.add_argument("config", nargs="?", type=Path, default=None, metavar="CONFIG",
                        help="two-input machine TOML (default: the bundled seven-link press)")
    parser.add_argument("--catalogue", default=DEFAULT_CATALOGUE, metavar="FILES",
                        help="drive catalogue(s), comma list of files or bundled names "
                             f"(default {DEFAULT_CATALOGUE})")
    parser.add_argument("--motion", default="all",
                        help="motion key ([motions]), comma list or 'all'")
    parser.add_argument("--points", type=int, default=360,
                        help="samples per cycle of the analysis (16 ... 20000, default 360)")
    parser.add_argument("--cycles", type=int, default=3,
                        help="cycles each confirmation run in the ac simulation starts with "
                             "(1 ... 10, default 3; at least 3 are run, the turns that bound "
                             "the drift); a run whose last cycle has not settled is made "
                             "again with twice the cycles, up to 16")
    parser.add_argument("--supply", default="mains", choices=("mains", "inverter"),
                        help="supply of the induction motor (default mains)")
    parser.add_argument("--flywheels", default=None,
                        help="flywheel inertias tried on the induction motor's shaft [kg m^2], "
                             "comma list (default 0,0.01,0.03,0.1)")
    parser.add_argument("--cost", default="rated_power", choices=("rated_power", "price"),
                        help="ranking cost of the combinations (default rated_power)")
    parser.add_argument("--torque-margin", type=float, default=0.25,
                        help="required peak-torque headroom (default 0.25)")
    parser.add_argument("--rms-margin", type=float, default=0.0,
                        help="required headroom of the continuous rating over the RMS torque")
    parser.add_argument("--speed-margin", type=float, default=0.0,
                        help="required headroom of the maximum speed")
    parser.add_argument("--max-inertia-ratio", type=float, default=10.0,
                        help="largest load-to-rotor inertia ratio of a servo (default 10)")
    parser.add_argument("--max-following-error", type=float, default=None,
                        help="largest peak following error on the servo crank the ac "
                             "confirmation accepts [rad] (default: reported, not judged)")
    parser.add_argument("--max-confirmation-runs", type=int, default=30, metavar="N",
                        help="servo sets simulated down the ranking before a motion is said "
                             "not confirmed (1 ... 50, default 30)")
    parser.add_argument("--bus-capacitance", type=float, default=None, metavar="F",
                        help="each drive's dc-bus capacitance of the confirmation runs in "
                             "farad (default 470e-6)")
    parser.add_argument("--chopper-ratio", type=float, default=None, metavar="R",
                        help="braking-chopper threshold over the rectifier voltage of the "
                             "confirmation runs (default 780/540)")
    console.add_out(parser, "two-input-size")
    console.add_no_figures(parser)
    console.add_quiet(parser)


#: The sizing rule each option sets (an error of the rule is given the option's name).
OPTIONS = {"sizing.flywheels": "--flywheels", "sizing.torque_margin": "--torque-margin",
           "sizing.rms_margin": "--rms-margin", "sizing.speed_margin": "--speed-margin",
           "sizing.max_inertia_ratio": "--max-inertia-ratio",
           "sizing.max_following_error": "--max-following-error",
           "sizing.max_confirmation_runs": "--max-confirmation-runs", "sizing.cost": "--cost",
           "sizing.supply": "--supply"}


def _rules(args):
    """The sizing rules of the options, each within its plausible range
    (:func:`hymac.studies.two_input_drive_sizing.check_rules`); an error names the option."""
    from hymac.drives.selection import SelectionRules
    from hymac.studies.drive_sizing import DriveSizingRules
    from hymac.studies.drive_sizing_cli import _flywheels
    from hymac.studies.two_input_drive_sizing import check_rules

    if not 1 <= args.max_confirmation_runs <= 50:
        raise InputError("--max-confirmation-runs", args.max_confirmation_runs,
                         "must be an integer in [1, 50]")
    try:
        sel = SelectionRules(torque_margin=args.torque_margin, rms_margin=args.rms_margin,
                             speed_margin=args.speed_margin,
                             max_inertia_ratio=args.max_inertia_ratio, cost=args.cost)
        return check_rules(DriveSizingRules(selection=sel, flywheels=_flywheels(
            "0,0.01,0.03,0.1" if args.flywheels is None else args.flywheels),
            supply=args.supply, belt_efficiency=1.0,
            max_following_error=args.max_following_error,
            max_confirmation_runs=args.max_confirmation_runs))
    except InputError as exc:
        raise InputError(OPTIONS.get(exc.field, exc.field), exc.value,
                         exc.constraint) from None


def _lines(summary: dict) -> list:
    from hymac.studies.two_input_drive_sizing import constant_shaft_text
    out = []
    for name, m in summary["motions"].items():
        d = m["arrangements"]["hybrid"]
        s = d["servo"]
        key = "chosen" if "chosen" in s else "closest (none passes)"
        c = s[key]
        least = c["binding_check"]
        out.append(f"{name:12} servo     {'' if key == 'chosen' else 'NONE passes; closest '}"
                   f"{c['motor']} ({s['passing']}/{s['combinations']} pass; binding {least} "
                   f"margin {c['margins'][least]:.3g}, rule {c['required_margins'][least]:.3g})")
        k = d.get("constant_speed_motor", {})
        kk = "chosen" if "chosen" in k else "closest (none passes)"
        if kk in k and k[kk] is None:
            out.append(f"{name:12} constant  NONE chosen: {k['not_chosen']}")
        elif kk in k:
            c = k[kk]
            out.append(f"{name:12} constant  {'' if kk == 'chosen' else 'NONE passes; closest '}"
                       f"{c['motor']}, {constant_shaft_text(c, k.get('machine_shaft'))}, "
                       "speed fluctuation (static estimate, slip model) "
                       f"{c['figures']['fluctuation'] * 100:.2g} %")
        conf = s.get("confirmation")
        if conf:
            several = len({a.get("constant") for a in conf["attempts"]}) > 1
            for a in conf["attempts"]:
                with_c = f" with {a['constant']}" if several and a.get("constant") else ""
                run = f" ({a['cycles']} cycles)" if "cycles" in a else ""
                out.append(f"{name:12} ac run    #{a['rank']} {a['motor']}{with_c}{run}: "
                           f"{a['result']}")
        mc = d.get("machine_closed_loop", {})
        if "not_run" in mc:
            out.append(f"{name:12} NOT confirmed: {mc['not_run']}")
        else:
            sim = m.get("simulation", {})
            th = sim.get("thermal", {})
            temps = ", ".join(f"{side} winding {h['winding_steady_degC']:.1f} degC (limit "
                              f"{h['limit_degC']:.0f})" for side, h in th.items()
                              if isinstance(h, dict) and h["winding_steady_degC"] is not None)
            turns = mc["settling"]["cycles_compared"]
            out.append(f"{name:12} confirmed in the ac simulation (last of {mc['cycles']} "
                       f"cycles, settled by two-input's test: crank turn {turns[-1]} against "
                       f"turn {turns[0]}): following "
                       f"error {mc['following_error_rad']['max']:.3g} rad on the servo crank, "
                       f"output error {sim['output_error_m']['max'] * 1e3:.3g} mm, speed "
                       f"fluctuation (ac run) {sim['constant_speed_fluctuation'] * 100:.4g} %; "
                       f"{temps}")
    return out


def main_from_args(args) -> int:
    """Run ``hymac two-input-size`` (module docstring)."""
    from hymac.analysis.two_input import motion_selection
    from hymac.config_two_input import load_two_input
    from hymac.drives.drive_catalogue import load_drive_catalogue
    from hymac.io import output_file, write_json
    from hymac.simulation.drive_command import bus_spec
    from hymac.simulation.two_input_output import simulation_files, write_simulation_files
    from hymac.studies.two_input_drive_sizing import size_two_input_drives

    say = console.progress("two-input-size", args.quiet)
    # every option's value first, in well under a second: the machine's and the
    # catalogue's loading and the analysis (seconds) come after
    parts = [p.strip() for p in str(args.catalogue).split(",") if p.strip()]
    if not 1 <= len(parts) <= 20:
        raise InputError("--catalogue", args.catalogue, "must name 1 to 20 files")
    rules = _rules(args)
    if not 1 <= args.cycles <= 10:
        raise InputError("--cycles", args.cycles, "must be a whole number in [1, 10]")
    bus = bus_spec(args)
    machine = load_two_input(args.config)
    names = motion_selection(machine, args.motion, "--motion")
    cat = load_drive_catalogue(*parts)
    result = size_two_input_drives(machine, cat, names, rules, args.points, args.cycles, bus,
                                   say)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # the confirming runs' files: one list (two_input_output.simulation_files) written into
    # --out, named in summary.json and listed in the report, as hymac two-input --simulate's
    files = {name: simulation_files(name, walk["sim"]) for name, walk in result.walks.items()
             if walk.get("sim") is not None}
    csv = {name: write_simulation_files(out, f) for name, f in files.items()}
    summary = result.summary(csv)
    write_json(output_file(out, "summary.json"), summary)
    from hymac.pages import DataFile
    from hymac.pages.render import command_line
    from hymac.studies.two_input_drive_sizing_report import write_two_input_sizing_report
    data = [DataFile("summary.json", "the sizing, the walk and the confirming ac runs")]
    data += [DataFile(f.name, f"{name}: the confirming ac run: {f.description}")
             for name, fs in files.items() for f in fs.values()]
    write_two_input_sizing_report(result, summary, out, figures=not args.no_figures,
                                  reproduce=command_line(args), data=data)
    if "catalogue_note" in summary:         # the summary's and the report's statement
        say("note: " + summary["catalogue_note"])
    for line in _lines(summary):
        print(line)
    print(f"results: {out}")
    missing = [n for n in result.sizings if not result.confirmed(n)]
    if missing:
        print(f"NOT CONFIRMED: {', '.join(missing)} (exit status 3)")
        return console.NO_ANSWER
    return console.OK
