"""Command line: ``hymac <command> [options]`` — argument parsing only; the work is done by
the public API (:func:`hymac.analysis.analyse.analyse`, :mod:`hymac.report`).

Every sub-command follows one convention: the config (rig) as the optional positional
argument (default: the thesis rig bundled with hymac), ``--out DIR`` (default
``hymac-out/<command>``), ``-q/--quiet``, progress on standard error
(:func:`hymac.console.progress`), a short table on standard output.  Exit statuses come
from the exception hierarchy in one place (:func:`hymac.console.exit_status`): 0 success;
2 bad input or usage (the message names the field, the value and the constraint); 3 a
simulation diverged; 130 interrupted; 1 an unexpected internal error (rerun with
``--debug`` for the traceback).
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
import warnings
from pathlib import Path

from hymac import __version__, console
from hymac.errors import HymacWarning, InputError

__all__ = ["main", "build_parser"]


def _load_rig(path):
    from hymac.config import load_rig
    return load_rig(path)


def _check_points(points) -> None:
    """``--points``: samples a cycle, a whole number >= 16 (or None = the default)."""
    if points is not None and points < 16:
        raise InputError("--points", points, "must be >= 16 samples a cycle")


# ----------------------------------------------------------------------------- analyse
def _cmd_analyse(args) -> int:
    from contextlib import nullcontext

    from hymac.analysis.analyse import analyse
    from hymac.report.analysis_report import start_figure_pool, write_analysis

    _check_points(args.points)
    say = console.progress(args.hymac_command, args.quiet)
    # the figure workers start now and import matplotlib while this process analyses
    pool = None if args.no_figures else start_figure_pool()
    with pool or nullcontext():
        say("loading " + (str(args.config) if args.config else "the bundled thesis rig"))
        rig = _load_rig(args.config)
        arrangements = [a.strip() for a in args.arrangements.split(",")] if args.arrangements \
            else ["programmable", "hybrid", "reversed", "constant"]
        result = analyse(rig, rig.motion_names(args.motion), arrangements=arrangements,
                         points=args.points, method=args.method, progress=say)
        command = "hymac " + " ".join(shlex.quote(a) for a in args.argv)
        written = write_analysis(result, args.out, command=command, progress=say,
                                 figures=not args.no_figures, pool=pool,
                                 formats=("png", "svg") if args.svg else ("png",))
    _print_analysis(result, written)
    return 0


def _print_analysis(result, written) -> None:
    from hymac.analysis.analyse import comparison

    width = max([6] + [len(n) for n in result.motions])
    print(f"{'motion':{width}} {'servo in':21} {'peak T [N m]':>13} {'rms T [N m]':>12} "
          f"{'peak w [rad/s]':>15} {'peak |P| [W]':>13} {'P / prog.':>10}")
    for name, m in result.motions.items():
        for arr, row in comparison(m).items():
            ratio = row["peak_power_ratio"]
            print(f"{name:{width}} {arr:21} {row['peak_torque_Nm']:13.4g} {row['rms_torque_Nm']:12.4g} "
                  f"{row['peak_speed_rad_s']:15.4g} {row['peak_power_W']:13.4g} "
                  f"{(f'{ratio:.3g}' if ratio is not None else '-'):>10}")
        for w in m.warnings:
            print(f"  warning [{name}]: {w}")
    out = written["report"] or written["summary"]
    print(f"results: {Path(out).parent}")


# ----------------------------------------------------------------------------- motion
def _cmd_motion(args) -> int:
    import numpy as np

    from hymac.analysis.feasibility import dwell_singularities
    from hymac.io import output_file, write_csv

    _check_points(args.points)
    say = console.progress(args.hymac_command, args.quiet)
    rig = _load_rig(args.config)
    out = Path(args.out)
    pngs = {}
    for name in rig.motion_names(args.motion):
        prof = rig.motions[name].profile
        s = prof.evaluate(prof.knot_times[0] + np.arange(args.points) * prof.period / args.points)
        lo, hi = (0.0 if abs(q) < 1e-12 else q for q in prof.position_range())
        print(f"motion {name}: period {prof.period * 1e3:g} ms, {len(prof.knot_times)} knots, "
              f"x in [{lo * 1e3:.6g}, {hi * 1e3:.6g}] mm (stroke {rig.linkage.stroke * 1e3:.6g} mm)")
        peak = [abs(prof.derivative_range(k).peak.value) for k in (1, 2, 3)]
        print(f"  peak |v| {peak[0]:.4g} m/s, |a| {peak[1]:.4g} m/s^2, |jerk| {peak[2]:.4g} "
              "m/s^3 (exact: knots' one-sided limits and interior extrema; the CSV is "
              f"sampled at {args.points} points a cycle)")
        for d in prof.discontinuities():
            what = ("position", "velocity", "acceleration", "jerk")[min(d.order, 3)]
            print(f"  {what} jumps at t = {d.time * 1e3:.4g} ms: {d.left:.6g} -> {d.right:.6g}")
        for sing in dwell_singularities(prof, rig.linkage.stroke):
            print("  warning: " + sing.describe())
        path = write_csv(output_file(out, f"{name}-motion.csv"),
                         {"t_s": s.t, "x_m": s.x, "v_m_s": s.v, "a_m_s2": s.a, "jerk_m_s3": s.j})
        say(f"wrote {path}")
        if not args.no_figures:
            from hymac.report import figures as F
            fig = F.profile_figure(prof, F.MOTION_TITLES.get(name, name), rig.linkage.stroke,
                                   unit=getattr(rig.linkage, "output_unit", "m"))
            for p in F.save(fig, out / "figures", f"{name}-motion"):
                say(f"wrote {p}")
                pngs.setdefault(name, p)
    from hymac.pages.render import command_line
    from hymac.report.motion_page import write_motion_report
    write_motion_report(out, rig, rig.motion_names(args.motion), pngs, args.points,
                        command_line(args), figures_skipped=args.no_figures)
    return 0


# ----------------------------------------------------------------------------- parser
#: Sub-commands implemented by other packages: name -> (module, add-arguments function,
#: main function, one-line help).  Their modules (sympy, dask ...) are imported only when
#: the sub-command is used, so ``hymac --help`` stays fast.
EXTERNAL = {
    "simulate": ("hymac.simulation.command", "add_arguments", "main_from_args",
                 "closed-loop simulation of the 2-DOF electromechanical model"),
    "control": ("hymac.control.command", "add_control_arguments", "main_control",
                "sampling, coordination and the sampled-data servo loop"),
    "tune": ("hymac.control.command", "add_tune_arguments", "main_tune",
             "iterative tuning of the servo command (thesis eq. 5.1 and robust learning)"),
    "export-cam": ("hymac.export.cam.command", "add_arguments", "main_from_args",
                   "cam tables a drive loads: CODESYS, KAS, SEW, TwinCAT, Siemens, CSV"),
    "export-fmu": ("hymac.export.fmu.command", "add_arguments", "main_from_args",
                   "export the closed-loop machine as a co-simulation FMU (FMI 2.0 or 3.0)"),
    "bondgraph": ("hymac.bondgraph.api", "add_arguments", "main_from_args",
                  "bond graph of the arrangement: causality, state equations, drawing, simulation"),
    "size": ("hymac.studies.command", "add_size_arguments", "main_size",
             "choose servo and constant-speed motors from a catalogue"),
    "sweep": ("hymac.studies.command", "add_sweep_arguments", "main_sweep",
              "parameter sweep of a study (Dask, resumable, Parquet)"),
    "optimise": ("hymac.studies.command", "add_optimise_arguments", "main_optimise",
                 "optimise motion and drive-train parameters for the smallest servo"),
    "validate": ("hymac.validation.command", "add_arguments", "main_from_args",
                 "reproduce the thesis result by result and identify what it does not state"),
    "design": ("hymac.app.command", "add_arguments", "main_from_args",
               "the machine designer in the browser: edit a motion, watch the servo follow"),
    "two-input": ("hymac.cli.two_input", "add_arguments", "main_from_args",
                  "hybrid five-bar / seven-link press: servo against two servos"),
    "two-input-size": ("hymac.studies.two_input_drive_sizing_cli", "add_arguments",
                       "main_from_args", "two-input machine: servo and induction motor from a "
                       "drive catalogue, confirmed in its ac simulation"),
    "examples": ("hymac.examples_command", "add_arguments", "main_from_args",
                 "copy the example rigs, study files and scripts into a folder"),
}


#: Sub-commands that need an optional extra: name -> (extra, top-level modules it brings).
NEEDS_EXTRA = {
    "bondgraph": ("bondgraph", ("sympy",)),
    "export-fmu": ("fmu", ("sympy",)),
    "sweep": ("studies", ("dask", "distributed", "pyarrow")),
    "optimise": ("studies", ("pyarrow",)),
}


def _missing_extra(command: str) -> str | None:
    """The extra to install for ``command``, or None when it can run.  Only top-level
    modules are looked up (``find_spec`` of a top-level name imports nothing), so that
    ``hymac --help`` stays fast."""
    import importlib.util
    extra, modules = NEEDS_EXTRA.get(command, (None, ()))
    for module in modules:
        if importlib.util.find_spec(module) is None:
            return extra
    return None


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser; external sub-commands get their options only when ``argv``
    selects them."""
    p = argparse.ArgumentParser(
        prog="hymac",
        description="Design, simulate, control and size hybrid machines: a constant-speed "
                    "motor and a servo added in a differential drive a linkage.",
        epilog="Run 'hymac <command> --help' for the options of a command. "
               "Every command takes the rig as its optional CONFIG (default: the thesis rig "
               "bundled with hymac; 'hymac examples' copies example rigs), writes into --out "
               "(default ./hymac-out/<command>) and is silenced by -q/--quiet. Exit status: 0 "
               "ok, 2 bad input, 3 a simulation diverged, 130 interrupted, 1 internal error "
               "(--debug shows the traceback).")
    p.add_argument("--version", action="version", version=f"hymac {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    sub = p.add_subparsers(dest="hymac_command", metavar="<command>")

    a = sub.add_parser("analyse", aliases=["analyze"],
                       help="servo requirements of the designed motions in every arrangement",
                       description="Inverse analysis of each designed slider motion: crank "
                                   "motion, torques, the split into constant-speed and servo "
                                   "inputs and what each motor must deliver, for the hybrid, "
                                   "programmable-only, reversed and constant arrangements. "
                                   "Writes report.html, figures/, one CSV per motion and "
                                   "summary.json.")
    console.add_config(a)
    a.add_argument("--motion", default="all", metavar="NAME[,NAME]",
                   help="motion(s) to analyse, e.g. rr, rdr, rrd, or 'all' (default)")
    a.add_argument("--arrangements", metavar="LIST",
                   help="comma-separated subset of programmable,hybrid,reversed,constant")
    a.add_argument("--points", type=int, default=None, metavar="N",
                   help="samples per cycle (default 360; with a finite-difference --method, "
                        "the thesis' step)")
    a.add_argument("--method", default="analytic",
                   choices=["analytic", "forward", "backward", "central", "five-point"],
                   help="crank derivatives: analytic (default) or the thesis' finite "
                        "differences at its step")
    console.add_out(a, "analyse")
    console.add_no_figures(a)
    a.add_argument("--svg", action="store_true", help="also write every figure as SVG")
    console.add_quiet(a)
    a.set_defaults(func=_cmd_analyse)

    m = sub.add_parser("motion", help="inspect designed motions: range, peaks, continuity",
                       description="Evaluate the designed slider motions of a config: stroke "
                                   "range, peak velocity/acceleration/jerk, discontinuities at "
                                   "knots and dwell singularities; writes NAME-motion.csv and "
                                   "a figure.")
    console.add_config(m)
    m.add_argument("--motion", default="all", metavar="NAME[,NAME]")
    m.add_argument("--points", type=int, default=360, metavar="N")
    console.add_out(m, "motion")
    console.add_no_figures(m)
    console.add_quiet(m)
    m.set_defaults(func=_cmd_motion)

    chosen = next((x for x in (argv or []) if not x.startswith("-")), None)
    for name, (module, add, main_fn, helptext) in EXTERNAL.items():
        e = sub.add_parser(name, help=helptext, description=helptext)
        if name == chosen:
            extra = _missing_extra(name)
            if extra is not None:   # take any arguments (main), to name the extra instead
                e.description = (f"{helptext} -- not installed: needs the '{extra}' extra "
                                 f"(pip install 'hymac[{extra}]')")
                e.set_defaults(func=_needs_extra(name, extra), needs_extra=extra)
                continue
            import importlib
            mod = importlib.import_module(module)
            if hasattr(mod, add) and hasattr(mod, main_fn):
                getattr(mod, add)(e)
                e.set_defaults(func=getattr(mod, main_fn))
    console.read_numbers_strictly(p)       # no option reads '６０' or 'nan' with float()
    return p


def _needs_extra(command: str, extra: str):
    def run(args) -> int:
        raise InputError(f"hymac {command}", "not installed",
                         f"needs the '{extra}' extra: pip install 'hymac[{extra}]'")
    return run


_RESUMABLE = {"sweep"}
"""Commands whose output folder accumulates across runs (a sweep resumes its chunks): no
manifest clean-up."""


def _check_counts(args) -> None:
    """Every count option given is checked against its documented limit
    (:data:`hymac._validate.COUNT_LIMITS`) before anything is computed."""
    from hymac._validate import COMMAND_LIMITS, COUNT_LIMITS, count

    options = list(COUNT_LIMITS) + [o for c, o in COMMAND_LIMITS if c == args.hymac_command]
    for option in options:
        value = getattr(args, option[2:].replace("-", "_"), None)
        if value is not None:
            count(option, value, args.hymac_command)
    eta = getattr(args, "efficiency", None)
    if eta is not None and not (math.isfinite(eta) and 0.0 < eta <= 1.0):
        raise InputError("--efficiency", eta, "must lie in (0, 1] (the differential's basic "
                         "efficiency with the casing held)")


def _staged(args, argv) -> int:
    """Run the command into a staging folder that becomes ``--out`` when the command
    returns (whatever its status: 3 for a diverged simulation, 2 for an export of which
    some formats failed, each wrote its answer); an exception is a run that failed half
    way.  The rule is :func:`hymac.io.staged_outputs`'."""
    from hymac.io import staged_outputs

    out = args.out
    command = "hymac " + " ".join(shlex.quote(a) for a in argv)
    stage = None
    try:
        with staged_outputs(out, command) as stage:
            args.out = type(out)(stage.path) if isinstance(out, (str, Path)) else stage.path
            status = int(args.func(args) or 0)
            stage.status = status
        if (Path(out) / "index.html").is_file():   # the run wrote a report: list it above
            from hymac.pages.index import refresh
            refresh(out, own=False)        # its own index is the run's (in its manifest)
        return status
    finally:
        args.out = out
        if stage is not None and stage.kept is not None:
            print(f"hymac: the files this run finished are kept in {stage.kept}; the "
                  f"previous results in {out} are unchanged", file=sys.stderr)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    if issubclass(category, HymacWarning):
        print(f"hymac: warning: {message}", file=sys.stderr)
    else:
        _default_showwarning(message, category, filename, lineno, file, line)


_default_showwarning = warnings.showwarning


def main(argv: list[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``) and return the exit status.

    Every error of every sub-command ends here and gets its status from
    :func:`hymac.console.exit_status` (2 bad input, 3 divergence, 130 interrupted, 1 an
    internal error, whose traceback ``--debug`` shows)."""
    warnings.showwarning = _show_warning
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    args, unknown = parser.parse_known_args(argv)
    if unknown and not getattr(args, "needs_extra", None):
        parser.error("unrecognized arguments: " + " ".join(unknown))
    if args.hymac_command is None:
        parser.print_help()
        return console.BAD_INPUT
    args.argv = argv
    if not hasattr(args, "func"):
        parser.error(f"the command {args.hymac_command!r} is not available")
    try:
        console.resolve_aliases(args)
        _check_counts(args)
        from hymac.io import check_output_dir, output_lock  # numpy: not for --help
        if getattr(args, "out", None) is None:
            return int(args.func(args) or 0)
        check_output_dir(args.out)            # before any computing
        with output_lock(args.out):           # one run at a time into one folder
            if args.hymac_command in _RESUMABLE:
                return int(args.func(args) or 0)
            return _staged(args, argv)
    except (Exception, KeyboardInterrupt) as exc:  # the CLI's last line of defence
        status = console.exit_status(exc)
        if status == console.INTERNAL and args.debug:
            raise
        print(f"hymac: {console.describe(exc)}", file=sys.stderr, flush=True)
        return status


if __name__ == "__main__":
    sys.exit(main())
