"""CLI glue of ``hymac control`` and ``hymac tune`` (wired into
:mod:`hymac.cli`): argument parsing and writing; the work is :mod:`hymac.control.api`.

Every command writes into ``--out``: figures (PNG + SVG), CSV data, ``summary.json`` and a
self-contained ``report.html``.  ``NAME-sampled-loop.csv`` holds the last cycle sample by
sample (command, response, error, crank counts, poll time, the crank speed by position
counting over each sample, eq. 6.15 -- empty for sample 0, which has no previous reading --,
the slider's ADC code and the continuous model's error).  Errors propagate to the CLI,
which maps them to the exit status (:func:`hymac.console.exit_status`: 2 bad input, 3
the sampled loop diverged).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from hymac import console
from hymac.errors import InputError

__all__ = ["add_control_arguments", "add_tune_arguments", "main_control", "main_tune"]


def _common(p: argparse.ArgumentParser, command: str) -> None:
    console.add_config(p)
    p.add_argument("--motion", default="all", metavar="NAME[,NAME]",
                   help="motion(s): rr, rdr, rrd, or 'all' (default)")
    console.add_out(p, command)
    console.add_no_figures(p)
    console.add_quiet(p)


def _hardware_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--poll-rate", type=float, default=None, metavar="HZ",
                   help="controller polling rate (default: the rig's, 2000 Hz)")
    p.add_argument("--delay", type=float, default=0.0, metavar="S",
                   help="computation delay before the DAC write [s] (default 0)")
    p.add_argument("--velocity", choices=["tachometer", "counting"], default="tachometer",
                   help="derivative action from the tachometer (default) or position counting (eq. 6.15)")
    p.add_argument("--no-feedforward", action="store_true",
                   help="leave out the command-speed term Kv2 w_c of eq. 4.14")
    p.add_argument("--master-ppr", type=int, default=None, metavar="N",
                   help="master encoder pulses per revolution (default: the rig's, 40)")
    p.add_argument("--interpolate", action="store_true",
                   help="move the command linearly between master pulses (the rig held each point)")


def add_control_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Options of ``hymac control``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The sub-command's parser (returned).
    """
    _common(parser, "control")
    _hardware_args(parser)
    parser.add_argument("--cycles", type=int, default=4, metavar="N",
                        help="cycles of the sampled loop after the start marker (default 4)")
    parser.add_argument("--order", type=int, default=20, help="highest harmonic (default 20)")
    g = parser.add_mutually_exclusive_group()
    g.add_argument("--threshold", type=float, default=None,
                   help="harmonics above this share of the first are 'noticeable' (default 0.01)")
    g.add_argument("--share", type=float, default=None,
                   help="instead: the harmonics holding this share of the squared content")
    g.add_argument("--tolerance", type=float, default=None, metavar="COUNTS",
                   help="instead: the fewest harmonics rebuilding the command within COUNTS")
    parser.add_argument("--factor", type=float, default=10.0,
                        help="sampling frequency over the bandwidth (Shannon >= 2; thesis 10)")
    parser.add_argument("--no-compare", action="store_true",
                        help="skip the continuous-model comparison")
    g = parser.add_argument_group("AC servo cascade (default: analysed when the rig's [servo] "
                                  "table is a cascade)")
    g.add_argument("--servo-motor", default=None, metavar="NAME",
                   help="analyse the cascade of this catalogue PMSM (hymac.control.cascade_study)")
    g.add_argument("--drive-catalogue", type=Path, default=None, metavar="FILE",
                   help="drive catalogue for --servo-motor (default: the bundled ones)")
    g.add_argument("--cascade-delay", type=int, choices=(0, 1), default=0,
                   help="current-loop computation delay in samples (0: as hymac simulate; "
                        "1: as real drives)")
    return parser


def add_tune_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Options of ``hymac tune``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The sub-command's parser (returned).
    """
    _common(parser, "tune")
    _hardware_args(parser)
    parser.add_argument("--cycles", type=int, default=30, metavar="N")
    parser.add_argument("--gains", type=float, nargs="+", default=[1.0, 0.5, 0.25], metavar="G",
                        help="tuning gains of eq. 5.1 (default 1 0.5 0.25)")
    parser.add_argument("--no-robust", action="store_true", help="skip the robust learning law")
    parser.add_argument("--no-pause", action="store_true", help="never pause the plain law")
    parser.add_argument("--patience", type=int, default=5, metavar="N",
                        help="cycles without improvement before the pause (default 5)")
    return parser


def _say(args):
    return console.progress(getattr(args, "hymac_command", None) or "control", args.quiet)


def _hw(args, rig, cmd):
    from hymac.control.api import choose_marker_angle
    from hymac.control.sampled_loop import ControllerHardware
    angle, note = choose_marker_angle(cmd)
    kw = dict(computation_delay=args.delay, velocity=args.velocity,
              feedforward=not args.no_feedforward, marker_angle=angle,
              interpolate=args.interpolate)
    if args.poll_rate is not None:
        kw["poll_rate"] = args.poll_rate
    if args.master_ppr is not None:
        kw["master_ppr"] = args.master_ppr
    return ControllerHardware.from_rig(rig, **kw), note




def _keyed(per_motion: dict) -> dict:
    """``motions.<m>.arrangements.hybrid.cam``: the rig's sampled loop is the hybrid
    arrangement with the servo command indexed by the master pulses (an electronic cam), as
    every command keys its results (``hymac/results/summary.schema.json``)."""
    return {name: {"arrangements": {"hybrid": {"cam": s}}} for name, s in per_motion.items()}


def _write_summary(out: Path, summary: dict) -> None:
    from hymac.io import write_json
    write_json(out / "summary.json", summary)


def _cascade_drive(args, rig):
    """The cascade servo drive to analyse: ``--servo-motor`` (with ``--drive-catalogue``),
    else the rig's ``[servo]`` table if it is a cascade, else None."""
    from dataclasses import replace

    from hymac.drives.machine_drives import ServoDrive
    cat = None if args.drive_catalogue is None else str(args.drive_catalogue)
    if args.servo_motor is not None:
        from hymac.drives.drive_catalogue import load_drive_catalogue
        from hymac.simulation.drive_machine import DEFAULT_CATALOGUES
        # the name checked before the (long) sampled-loop runs
        known = [e.name for e in load_drive_catalogue(*((cat,) if cat else DEFAULT_CATALOGUES)).servos]
        if args.servo_motor not in known:
            raise InputError("--servo-motor", args.servo_motor,
                             "must be a servo of the drive catalogue: " + ", ".join(known))
        base = rig.servo_drive if rig.servo_drive.kind == "cascade" else ServoDrive(
            "cascade", args.servo_motor)
        return replace(base, motor=args.servo_motor, **({"catalogue": cat} if cat else {}))
    if cat is not None:
        raise InputError("--drive-catalogue", cat, "is used only with --servo-motor")
    return rig.servo_drive if rig.servo_drive.kind == "cascade" else None


# ----------------------------------------------------------------------------- control
def main_control(args: argparse.Namespace) -> int:
    """Run ``hymac control``; returns 0 (errors propagate: the CLI maps them, a
    :class:`~hymac.control.sampled_loop.LoopDivergence` to exit 3).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options.
    """
    from hymac.config import load_rig
    from hymac.control import api
    from hymac.io import output_file, write_csv
    if args.cycles < 1:
        raise InputError("--cycles", args.cycles, "must be >= 1")
    say = _say(args)
    rig = load_rig(args.config)
    out = Path(args.out)
    summary, figs, notes, per_motion = {"motions": {}}, [], [], {}
    cascade_drive = _cascade_drive(args, rig)
    for name in rig.motion_names(args.motion):
        say(f"{name}: sampling, coordination, sampled loop")
        hw, _ = _hw(args, rig, api.designed_command(rig, name))
        st = api.control_study(rig, name, hardware=hw, cycles=args.cycles, order=args.order,
                               threshold=(args.threshold if args.threshold is not None else 0.01)
                               if args.share is None and args.tolerance is None else None,
                               share=args.share, tolerance=args.tolerance, factor=args.factor,
                               compare=not args.no_compare)
        s = st.summary()
        per_motion[name] = s
        notes += [f"{name}: {w}" for w in st.warnings]
        r = st.cycles[-1]
        cols = {"sample": np.arange(r.command.size), "command_counts": r.command,
                "response_counts": r.response, "error_counts": r.error(),
                "crank_counts": r.crank, "time_s": r.time}
        # crank speed by position counting over each sample (eq. 6.15, as in 6.4.2)
        dt = np.diff(r.time)
        cols["crank_speed_counting_rad_s"] = np.r_[np.nan, np.diff(r.crank) * 2 * np.pi / (
            st.hardware.crank_encoder.counts_per_rev * np.where(dt > 0, dt, np.nan))]
        if r.slider_adc is not None:
            cols["slider_adc_codes"] = r.slider_adc
        if st.continuous:
            cols["continuous_error_counts"] = st.continuous["error_counts"]
        write_csv(output_file(out, f"{name}-sampled-loop.csv"), cols)
        if cascade_drive is not None:
            say(f"{name}: AC servo cascade")
            from hymac.control.cascade_study import cascade_study
            cs = cascade_study(rig, name, cascade_drive, factor=args.factor,
                               delay=args.cascade_delay)
            s["cascade"] = cs.summary()
            notes += [f"{name} cascade: {w}" for w in cs.warnings]
            ccols = {}
            for loop_name, lp in cs.tuned.loops.items():
                w = np.geomspace(1e-3 * lp.nyquist, 0.999 * lp.nyquist, 400)
                L = lp.response(w)
                ccols[f"{loop_name}_frequency_Hz"] = w / (2 * np.pi)
                ccols[f"{loop_name}_open_loop_dB"] = 20 * np.log10(np.abs(L))
                ccols[f"{loop_name}_open_loop_phase_deg"] = np.degrees(np.unwrap(np.angle(L)))
            write_csv(output_file(out, f"{name}-cascade-loops.csv"), ccols)
            for c in cs.time_domain:
                write_csv(output_file(out, f"{name}-cascade-{c.loop}-step-{c.size}.csv"),
                          {"time_s": c.t, "response": c.response, "linear": c.linear})
            if not args.no_figures:
                from hymac.control import figures as F
                p = F.save(F.cascade_bode(cs), out / "figures", f"{name}-cascade-bode")
                figs.append((p[0], f"{name}: AC servo cascade, open-loop frequency responses"))
                p = F.save(F.cascade_steps(cs), out / "figures", f"{name}-cascade-steps")
                figs.append((p[0], f"{name}: AC servo cascade, closed-loop step responses"))
                if cs.time_domain:
                    p = F.save(F.cascade_time_domain(cs), out / "figures",
                               f"{name}-cascade-time-domain")
                    figs.append((p[0], f"{name}: AC servo cascade, steps with the current "
                                       "and voltage limits and the encoder, against the "
                                       "linear prediction"))
        h = st.sampling.harmonics
        write_csv(output_file(out, f"{name}-harmonics.csv"),
                  {"order": h.orders, "frequency_Hz": h.frequencies,
                   "amplitude_counts": h.amplitude, "normalised": h.normalised,
                   "phase_rad": h.phase})
        if not args.no_figures:
            from hymac.control import figures as F
            p = F.save(F.harmonic_spectrum(st), out / "figures", f"{name}-harmonics")
            figs.append((p[0], f"{name}: harmonics of the servo command and the rebuilt motion (5.2.1)"))
            p = F.save(F.loop_response(st), out / "figures", f"{name}-sampled-loop")
            figs.append((p[0], f"{name}: command, response, error (counts vs samples, figs 5.4-5.6)"))
    summary["motions"] = _keyed(per_motion)
    first = next(iter(per_motion.values()))
    summary["sampling"] = first["sampling"]
    summary["coordination"] = first["coordination"]
    say("standard inputs (fig. 5.3)")
    si = api.standard_inputs(rig)
    summary["standard_inputs"] = {k: {"peak_error_counts": r.peak_error(),
                                      "final_response_counts": int(r.response[-1])}
                                  for k, r in si.records.items()}
    if not args.no_figures:
        from hymac.control import figures as F
        p = F.save(F.standard_inputs(si), out / "figures", "standard-inputs")
        figs.append((p[0], "servo alone: finite pulse and square wave (fig. 5.3)"))
    summary["warnings"] = notes
    _write_summary(out, summary)
    from hymac.control.report import write_control_report
    write_control_report(out, summary, figs, notes, rig, args, figures_skipped=args.no_figures)
    for name, s in per_motion.items():
        print(f"{name}: harmonic {s['sampling']['order_needed']} -> "
              f"{s['sampling']['bandwidth_Hz']:.3g} Hz -> {s['sampling']['sample_time_s'] * 1e3:.3g} ms; "
              f"{s['coordination']['master_ppr']} ppr -> {s['coordination']['samples_per_cycle']} samples, "
              f"{s['coordination']['sample_time_s'] * 1e3:.4g} ms; peak error "
              f"{s['loop']['peak_error_counts'][-1]:.0f} counts"
              + (f" (continuous {s['continuous']['peak_error_counts']:.0f})" if s["continuous"] else ""))
        if s.get("cascade"):
            lps = s["cascade"]["tuned"]["loops"]
            print(f"{name} cascade ({s['cascade']['motor']}): " + "; ".join(
                f"{k} PM {v['phase_margin_deg']:.1f} deg, bandwidth {v['bandwidth_Hz']:.4g} Hz"
                for k, v in lps.items()))
            for st in s["cascade"].get("time_domain", {}).get("steps", ()):
                ts, tl = st["settling_s"], st["linear"]["settling_s"]
                print(f"{name} cascade {st['loop']} step ({st['size']}): "
                      f"{st['current_limited_s'] * 1e3:.3g} ms at the current limit, "
                      f"{st['voltage_limited_s'] * 1e3:.3g} ms at the voltage limit, "
                      f"overshoot {st['overshoot'] * 100:.3g} % (linear "
                      f"{st['linear']['overshoot'] * 100:.3g} %), settling "
                      + ("none" if ts is None else f"{ts * 1e3:.3g} ms") + " (linear "
                      + ("none" if tl is None else f"{tl * 1e3:.3g} ms") + ")")
    print(f"written to {out}")
    return 0


# ----------------------------------------------------------------------------- tune
def main_tune(args: argparse.Namespace) -> int:
    """Run ``hymac tune``; returns 0 (errors propagate: the CLI maps them, a
    :class:`~hymac.control.sampled_loop.LoopDivergence` to exit 3).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options.
    """
    from hymac.config import load_rig
    from hymac.control import api
    from hymac.io import output_file, write_csv
    if args.cycles < 1:
        raise InputError("--cycles", args.cycles, "must be >= 1")
    say = _say(args)
    rig = load_rig(args.config)
    out = Path(args.out)
    summary, studies, figs, per_motion = {"motions": {}}, [], [], {}
    for name in rig.motion_names(args.motion):
        say(f"{name}: tuning {args.cycles} cycles")
        hw, _ = _hw(args, rig, api.designed_command(rig, name))
        st = api.tuning_study(rig, name, gains=tuple(args.gains), cycles=args.cycles,
                              robust=not args.no_robust, pause=not args.no_pause,
                              patience=args.patience, hardware=hw)
        studies.append(st)
        per_motion[name] = st.summary()
        cols = {"cycle": np.arange(1, args.cycles + 1)}
        for law, r in st.results.items():
            cols[f"peak_error_counts[{law}]"] = r.peak_error
            cols[f"rms_error_counts[{law}]"] = r.rms_error
        write_csv(output_file(out, f"{name}-tuning.csv"), cols)
        if not args.no_figures:
            from hymac.control import figures as F
            p = F.save(F.tuning_errors(st), out / "figures", f"{name}-tuning-errors")
            figs.append((p[0], f"{name}: error curves during tuning, eq. 5.1 (fig. 5.7)"))
            robust = [k for k in st.results if k.startswith("robust")]
            if robust:
                p = F.save(F.tuning_errors(st, robust[0]), out / "figures", f"{name}-tuning-errors-robust")
                figs.append((p[0], f"{name}: error curves during tuning, robust law"))
            p = F.save(F.learning_factors(st), out / "figures", f"{name}-learning-factors")
            figs.append((p[0], f"{name}: predicted growth per cycle and the linearised loop"))
    summary["motions"] = _keyed(per_motion)
    first = next(iter(per_motion.values()))
    summary["tuning"] = {"peak_error_counts": first["peak_error_counts"],
                         "paused_at_cycle": first["paused_at_cycle"], "motion": first["motion"]}
    summary["sampling"] = first["sampling"]
    summary["coordination"] = first["coordination"]
    if not args.no_figures:
        from hymac.control import figures as F
        p = F.save(F.tuning_progress(studies), out / "figures", "tuning-progress")
        figs.insert(0, (p[0], "peak error per cycle for every law and motion"))
    _write_summary(out, summary)
    from hymac.control.report import write_tune_report
    write_tune_report(out, summary, figs, rig, args, figures_skipped=args.no_figures)
    for name, s in per_motion.items():
        for law, r in s["laws"].items():
            pk = r["peak_error_counts"]
            print(f"{name} {law}: peak {pk[0]:.0f} -> best {min(pk):.0f} counts"
                  + (f", paused at cycle {r['paused_at_cycle']}" if r["paused_at_cycle"] else "")
                  + f"; predicted growth {r['predicted_max_growth']:.3f}/cycle")
    print(f"written to {out}")
    return 0
