"""CLI glue of the studies: ``hymac size``, ``hymac sweep STUDY.toml`` and
``hymac optimise STUDY.toml``.  Each ``add_*_arguments(parser)`` fills an argparse
(sub)parser and each ``main_*(args)`` runs the public API and returns the exit code (0;
``optimise``: 3 no feasible design, 130 interrupted); errors propagate to the CLI, which
maps them (:func:`hymac.console.exit_status`: 2 bad input, the message naming the field,
value and constraint); ``size`` with a drive catalogue returns 3 when a motion has no
arrangement whose servo set is confirmed in the closed loop."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path
from types import SimpleNamespace

from hymac import console
from hymac.io import check_output_dir, output_file, output_lock

__all__ = ["add_size_arguments", "add_sweep_arguments", "add_optimise_arguments",
           "main_size", "main_sweep", "main_optimise"]


# ------------------------------------------------------------------------------ size
def add_size_arguments(parser) -> None:
    """``[CONFIG] [--motion rr|rdr|rrd|all] [--catalogue FILE] [--out DIR] [-q]`` and the
    sizing rules."""
    console.add_config(parser)
    parser.add_argument("--motion", default="all", help="motion key, comma list or 'all'")
    parser.add_argument("--catalogue", default=None,
                        help="motor catalogue .toml or .csv (default: the bundled example)")
    console.add_out(parser, "size")
    console.add_quiet(parser)
    parser.add_argument("--torque-margin", type=float, default=0.25,
                        help="required peak-torque headroom (default 0.25)")
    parser.add_argument("--rms-margin", type=float, default=0.0,
                        help="required headroom of the continuous rating over the RMS torque")
    parser.add_argument("--speed-margin", type=float, default=0.0,
                        help="required headroom of the maximum speed")
    parser.add_argument("--max-inertia-ratio", type=float, default=10.0,
                        help="largest load-to-rotor inertia ratio of a servo (default 10)")
    parser.add_argument("--order", default=None,
                        help="dc catalogue: what 'smallest' means: rated_power (default), "
                             "rated_torque, price, inertia")
    parser.add_argument("--capacitor-energy", type=float, default=None,
                        help="dc catalogue: energy per cycle the dc bus absorbs without a "
                             "resistor [J] (default 0)")
    parser.add_argument("--points", type=int, default=None,
                        help="samples per cycle of the analysis (default 360; the peaks of a "
                             "motion with a dwell singularity depend on it)")
    console.add_no_figures(parser)
    # with a drive catalogue ([[servo]]/[[induction]]/[[gearbox]], hymac.drives.drive_catalogue)
    parser.add_argument("--flywheels", default=None,
                        help="drive catalogue: flywheel inertias tried on the constant-speed "
                             "motor [kg m^2], comma list (default 0,0.01,0.03,0.1)")
    parser.add_argument("--supply", default=None, choices=("mains", "inverter"),
                        help="drive catalogue: supply of the induction motor (default mains)")
    parser.add_argument("--duty", default=None, metavar="S1|S3:F%",
                        help="drive catalogue: IEC 60034-1 duty of the machine, S1 "
                             "(continuous, default) or S3 with its cyclic duration factor "
                             "in (0, 100] %% of a 10 min period, e.g. S3:40%% (typical 15, "
                             "25, 40, 60 %%); S3 reports each chosen motor's peak winding "
                             "temperature beside the S1 check")
    parser.add_argument("--cost", default=None, choices=("rated_power", "price"),
                        help="drive catalogue: ranking cost of the combinations (default "
                             "rated_power)")
    parser.add_argument("--max-following-error", type=float, default=None,
                        help="drive catalogue: largest peak following error at the servo "
                             "shaft the closed-loop confirmation accepts [rad] (default: "
                             "reported, not judged)")
    parser.add_argument("--max-confirmation-runs", type=int, default=None, metavar="N",
                        help="drive catalogue: servo sets simulated down the ranking before "
                             "an arrangement is said not confirmed, one budget for the whole "
                             "walk of a motion x arrangement (the re-sizings after the whole "
                             "machine refuses a set share it; each set runs at most once on "
                             "its shaft and, confirmed there, once in the machine; 1-50, "
                             "default 30)")


def main_size(args) -> int:
    """Run ``hymac size``; prints the chosen motors per motion and arrangement.  A drive
    catalogue (``--catalogue drives-example.toml`` or a file with ``[[servo]]`` tables) runs
    :mod:`hymac.studies.drive_sizing` instead."""
    from hymac.studies.drive_sizing_cli import (main_drive_size, refuse_other_options,
                                                wants_drive_sizing)

    if wants_drive_sizing(args.catalogue):
        return main_drive_size(args)
    refuse_other_options(args, drive=False)
    from hymac.config import load_rig
    from hymac.drives.catalogue import load_catalogue
    from hymac.pages.render import command_line
    from hymac.studies.outputs import write_sizing
    from hymac.studies.size_rig import size_rig
    from hymac.studies.sizing import SizingRules

    say = console.progress("size", getattr(args, "quiet", False))
    rig = load_rig(args.config)
    cat = load_catalogue(args.catalogue)
    rules = SizingRules(torque_margin=args.torque_margin, rms_margin=args.rms_margin,
                        speed_margin=args.speed_margin,
                        max_inertia_ratio=args.max_inertia_ratio,
                        order=args.order or "rated_power",
                        capacitor_energy=args.capacitor_energy or 0.0)
    say(f"sizing from {len(cat.motors)} motors")
    result = size_rig(rig, cat, rig.motion_names(args.motion), rules, points=args.points)
    written = write_sizing(result, Path(args.out), figures=not args.no_figures,
                           reproduce=command_line(args))
    from hymac.drivetrain.ratio_limits import check_basic_ratio
    check = check_basic_ratio(rig.differential.basic_ratio)
    print(("differential: " if check.buildable else "WARNING differential: ") + check.reason)
    from hymac.studies.outputs import illustrative_note
    for name, ms in result.motions.items():
        for role, table in (("servo", ms.servo), ("constant-speed motor", ms.constant_speed_motor)):
            for arr, sel in table.items():
                pick = (sel.chosen.motor.name if sel.chosen else
                        f"NONE passes ({sel.shortfall()})")
                print(f"{name:5} {arr:13} {role:21} {pick}")
        v = ms.verdict.get("hybrid_vs_programmable")
        if v:
            thesis = f"; thesis 9.2: {v['thesis_9_2']}" if v["thesis_9_2"] else ""
            print(f"{name:5} verdict: servo peak power hybrid/programmable = "
                  f"{v['peak_power_ratio']:.3g} ({v['requirement']}{thesis}); {v['rating']}"
                  + ("; peaks depend on the sampling (dwell singularity)" if v["sampling_dependent"] else ""))
    note = illustrative_note(result)
    if note:
        print("note: " + note)
    print(f"results: {written['report'].parent}")
    return 0


# ----------------------------------------------------------------------------- sweep
def add_sweep_arguments(parser) -> None:
    """``STUDY.toml [--out DIR] [--scheduler ADDRESS|local|synchronous] [--workers N]
    [--fresh] [-q] [--no-figures]`` (``--no-progress``: the deprecated spelling of
    ``--quiet``)."""
    parser.add_argument("study", type=Path, metavar="STUDY",
                        help="study TOML (schema: hymac.studies.study; "
                        "`hymac examples` copies them into ./examples/studies)")
    console.add_out(parser, "sweep", "output folder; rerun into the same folder to resume",
                    per="study name")
    parser.add_argument("--scheduler", default="local",
                        help="'local' (a local Dask cluster), 'synchronous' (no cluster) or "
                             "the address of a running Dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--workers", type=int, default=2,
                        help="worker processes of the local cluster (default 2)")
    parser.add_argument("--fresh", action="store_true",
                        help="start afresh: discard every finished chunk in the output directory "
                             "(also those of another study)")
    console.add_quiet(parser)
    console.add_deprecated(parser, "--no-progress", "quiet", "-q/--quiet", constant=True)
    console.add_no_figures(parser)


def main_sweep(args) -> int:
    """Run ``hymac sweep``; prints the counts and the best designs."""
    from hymac.pages.render import command_line
    from hymac.studies.study import load_study
    from hymac.studies.sweep import run_sweep

    console.resolve_aliases(args)           # --no-progress, when called without hymac.cli
    study = load_study(args.study)
    out = Path(args.out) if args.out else _default_out("sweep", study)
    check_output_dir(out)                 # before computing (the CLI did it for --out)
    with contextlib.nullcontext() if args.out else output_lock(out):
        r = run_sweep(study, out, scheduler=args.scheduler, workers=args.workers,
                      progress=not args.quiet, fresh=args.fresh,
                      figures=not args.no_figures, reproduce=command_line(args))
    s = r.summary
    print(f"{study.name}: {s['designs']} designs ({s['feasible']} feasible) in {r.chunks} chunks: "
          f"{r.computed} computed in {r.seconds:.3g} s, {r.skipped} found finished")
    for err in s.get("first_errors", []):
        print(f"  refused design(s): {err}")
    for fig, b in s["best"].items():
        print(f"  least {fig}: {b['value']:.5g} (design {b['design']}: "
              + ", ".join(f"{k} = {v:.5g}" for k, v in b["parameters"].items()) + ")")
    print(f"results: {out}")
    return 0


def _default_out(command: str, study) -> Path:
    """``hymac-out/<command>/<study name>``, the default ``--out`` of a study: the name
    (validated at parsing, :func:`hymac._validate.file_name`) through the writers' own
    check (:func:`hymac.io.output_file`), so that it cannot leave ``hymac-out``."""
    return output_file(console.default_out(command), study.name, "study.name")


# -------------------------------------------------------------------------- optimise
def add_optimise_arguments(parser) -> None:
    """``STUDY.toml [--out DIR] [-q] [--no-figures]``."""
    parser.add_argument("study", type=Path, metavar="STUDY",
                        help="study TOML with [[parameter]] bounds and [optimise] "
                        "(`hymac examples` copies them into ./examples/studies)")
    console.add_out(parser, "optimise", "output folder", per="study name")
    console.add_quiet(parser)
    console.add_no_figures(parser)


def main_optimise(args) -> int:
    """Run ``hymac optimise``; prints base and optimum."""
    from hymac.pages.render import command_line
    from hymac.studies.optimise import optimise
    from hymac.studies.optimise_report import write_optimisation
    from hymac.studies.study import load_study

    say = console.progress("optimise", getattr(args, "quiet", False))
    study = load_study(args.study, optimiser=True)
    out = Path(args.out) if args.out else _default_out("optimise", study)
    check_output_dir(out)                 # before computing (the CLI did it for --out)
    with contextlib.nullcontext() if args.out else output_lock(out):
        say(f"optimising {study.name}")
        result = optimise(study)
        say(f"writing {out}")
        write_optimisation(study, result, out, figures=not args.no_figures,
                           reproduce=command_line(args))
    return _report_optimum(result, out)


def _value(v) -> str:
    return f"{v:.5g}" if isinstance(v, (int, float)) and math.isfinite(v) else "n/a (not computed: infeasible)"


def _report_optimum(result, out: Path) -> int:
    """Print the optimum and the verdict; the exit status tells the truth: 0 a feasible
    optimum, 3 no feasible design found, 130 interrupted."""
    from hymac.studies.optimise_report import optimisation_verdict

    inf = getattr(result, "infeasibility", None)
    if inf is not None and not result.interrupted:
        # no feasible design: no optimum to print, the base and the closest design
        for f in result.objectives:
            print(f"{f}: base {_value(result.base[f])}; no feasible design (the closest, "
                  f"infeasible: {_value(result.best[f])})")
        for name, xb, xo in zip(result.fields, result.base["x"], result.best["x"]):
            print(f"  {name}: base {xb:.6g}, closest {xo:.6g}")
    else:
        label = "best so far" if result.interrupted else "optimum"
        where = " (the config as written, outside the bounds)" if result.outside else ""
        for f in result.objectives:
            print(f"{f}: base {_value(result.base[f])}{where} -> {label} "
                  f"{_value(result.best[f])}")
        for name, xb, xo in zip(result.fields, result.base["x"], result.best["x"]):
            print(f"  {name}: {xb:.6g} -> {xo:.6g}")
    feasible = bool(result.best.get("feasible")) and all(
        isinstance(result.best[f], (int, float)) and math.isfinite(result.best[f]) for f in result.objectives)
    ok = bool(result.success) and feasible
    # one verdict for the report and this line: hymac's check and the optimiser's own status
    verdict = optimisation_verdict(SimpleNamespace(
        success=ok, converged=getattr(result, "converged", None),
        interrupted=result.interrupted, message=result.message, archive=result.archive,
        infeasibility=inf, outside=result.outside, at_bounds=result.at_bounds,
        base=result.base, best=result.best, objectives=result.objectives))
    print(verdict.headline)
    for detail in verdict.details:
        print(f"  {detail}")
    print(f"results: {out}")
    if result.interrupted:
        return console.INTERRUPTED          # the best so far is written
    return console.OK if ok else console.NO_ANSWER
