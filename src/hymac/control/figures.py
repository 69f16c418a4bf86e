"""Figures of the control studies in the manner of thesis chapter 5 (the only module of
:mod:`hymac.control` that imports matplotlib; Agg backend).

Each function takes a result object of :mod:`hymac.control.api` and returns a Figure;
:func:`save` writes PNG and SVG atomically.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
import numpy as np  # noqa: E402

from hymac.control.sampling import rebuild  # noqa: E402
from hymac.pages.figures import fit_layout, legend_below, readable_log_ticks  # noqa: E402

__all__ = ["harmonic_spectrum", "loop_response", "standard_inputs", "tuning_progress",
           "tuning_errors", "learning_factors", "save", "TITLES", "cascade_bode",
           "cascade_steps", "cascade_time_domain"]

TITLES = {"rr": "R-R", "rdr": "R-D-R", "rrd": "R-R-D"}
_RC = {"figure.dpi": 100, "savefig.dpi": 130, "axes.grid": True, "grid.alpha": 0.3,
       "axes.spines.top": False, "axes.spines.right": False, "font.size": 9,
       "legend.fontsize": 8, "legend.frameon": False, "svg.fonttype": "none"}


def _t(name):
    return TITLES.get(name, name)


def harmonic_spectrum(study):
    """Normalised harmonics (5.2.1) and the motion rebuilt from them.

    Parameters
    ----------
    study : ControlStudy
        From :func:`hymac.control.api.control_study`.
    """
    s = study.sampling
    h = s.harmonics
    with plt.rc_context(_RC):
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
        a.bar(h.orders, h.normalised, color="#1f77b4")
        a.set_yscale("log")
        a.axvline(s.order_needed + 0.5, color="#d62728", ls="--",
                  label=f"needed: {s.order_needed} -> {s.bandwidth:.3g} Hz, "
                        f"sample {s.sample_time * 1e3:.3g} ms")
        if "threshold" in s.criterion:
            a.axhline(s.criterion["threshold"], color="0.4", ls=":", label="threshold")
        a.set_xlabel("harmonic order n")
        a.set_ylabel("amplitude a_n / a_1 [-]")
        a.set_title(f"{_t(study.motion)}: harmonics of the servo command (to the {h.order}th)")
        a.set_xticks(h.orders[::2])
        c = study.command
        enc = study.hardware.servo_encoder
        t = c.t
        b.plot(t * 1e3, enc.to_counts(c.angle), "k-", lw=2, label="command")
        for n, st in ((1, ":"), (s.order_needed, "--"), (h.order, "-")):
            b.plot(t * 1e3, rebuild(h, t, n), ls=st, lw=1, label=f"harmonics 1-{n}")
        b.set_xlabel("time [ms]")
        b.set_ylabel("servo angle [counts]")
        b.set_title("motion rebuilt from its harmonics")
        legend_below(fig, [a, b])
        fit_layout(fig)
    return fig


def loop_response(study):
    """Command, response and error in counts against samples (figures 5.4-5.6), with the
    continuous model's error sampled at the same pulses.

    Parameters
    ----------
    study : ControlStudy
        From :func:`hymac.control.api.control_study`.
    """
    r = study.cycles[-1]
    n = np.arange(r.command.size)
    with plt.rc_context(_RC):
        fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
        a, b, c = axes
        a.plot(n, r.command, "k-", label="command C_i")
        a.plot(n, r.response, "r--", label="response R_i (servo encoder)")
        a.set_ylabel("THETA2 [counts]")
        a.set_title(f"{_t(study.motion)}: sampled loop at {study.hardware.poll_rate:g} Hz, cycle "
                    f"{r.cycle}, {study.coordination.master_ppr} ppr -> {r.command.size} samples")
        b.plot(n, r.error(), "r-", label=f"sampled loop (peak {r.peak_error():.0f})")
        if study.continuous:
            e = study.continuous["error_counts"]
            b.plot(n, e, "b--", label=f"continuous model (peak {np.max(np.abs(e)):.0f})")
        b.axhline(0, color="0.5", lw=0.8)
        b.set_ylabel("error C_i - R_i [counts]")
        c.plot(n, r.crank - r.crank[0], "-", color="tab:brown", label="crank encoder")
        c.set_ylabel("THETA3 [counts]")
        c.set_xlabel("sample (master pulse) i")
        if r.slider_adc is not None:
            c.plot([], [], "g:", label="slider (ADC, right axis)")      # its legend entry
            d = c.twinx()
            d.plot(n, r.slider_adc, "g:")
            d.set_ylabel("slider [ADC codes]", color="g")
            d.grid(False)
        # a row of the legend for each panel when every panel has two entries (legend_below
        # fills a shorter row from the next)
        full = bool(study.continuous) and r.slider_adc is not None
        _layout(fig, legend_below(fig, axes, rows_by_axes=full))
    return fig


def standard_inputs(result):
    """Servo responses to the finite pulse and the square wave (figure 5.3).

    Parameters
    ----------
    result : StandardInputs
        From :func:`hymac.control.api.standard_inputs`.
    """
    with plt.rc_context(_RC):
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        for ax, (name, r) in zip(axes, result.records.items()):
            n = np.arange(r.command.size)
            ax.step(n, r.command, "k-", where="post", label="command")
            ax.plot(n, r.response, "r--", label="response")
            ax.plot(n, r.error(), "b:", label="error")
            ax.set_title(f"{name} (Kg2 = {result.gains[0]:g} V/rad, Kv2 = {result.gains[1]:g} V s/rad)")
            ax.set_xlabel("sample")
            ax.set_ylabel("encoder counts")
            ax.set_xticks([0, 96, 144, 192, 288])
        legend_below(fig, axes)
        fit_layout(fig)
    return fig


#: Suffix of the law that runs like another but is never paused (:func:`hymac.control.api`).
_UNPAUSED = " never paused"


def _law_styles(names) -> dict[str, dict]:
    """One colour per learning law for every motion's axes (so the shared legend holds for
    all of them); a law's "never paused" twin takes its colour, dashed with x marks."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    base: dict[str, str] = {}
    style: dict[str, dict] = {}
    for name in names:
        if name in style:
            continue
        root = name[: -len(_UNPAUSED)] if name.endswith(_UNPAUSED) else name
        colour = base.setdefault(root, colours[len(base) % len(colours)])
        twin = root != name          # equal to its paused law until the pause: x marks
        style[name] = {"color": colour, "ls": "--" if twin else "-",
                       "marker": "x" if twin else "."}
    return style


def tuning_progress(studies):
    """Peak error per cycle of every law on every motion (thesis 5.5.1 numbers).

    Parameters
    ----------
    studies : iterable of TuningStudy
        One per motion.
    """
    studies = list(studies)
    style = _law_styles(name for st in studies for name in st.results)
    with plt.rc_context(_RC):
        fig, axes = plt.subplots(1, len(studies), figsize=(4.2 * len(studies), 3.8), squeeze=False)
        for ax, st in zip(axes[0], studies):
            for name, r in st.results.items():
                k = np.arange(1, r.peak_error.size + 1)
                line, = ax.semilogy(k, r.peak_error, label=name, **style[name])
                if r.paused_at_cycle:
                    ax.plot(r.paused_at_cycle, r.peak_error[r.paused_at_cycle - 1], "o", ms=9,
                            mfc="none", color=line.get_color())
            ax.set_title(f"{_t(st.motion)}: peak error per cycle (o = paused)")
            ax.set_xlabel("cycle k")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.set_ylabel("max |C^N - R_k| [counts]")
            readable_log_ticks(ax)
        legend_below(fig, axes, fontsize=7)
        fit_layout(fig)
    return fig


def tuning_errors(study, law: str | None = None, cycles=(1, 2, 5, 8, 12)):
    """Error curves of selected cycles (figure 5.7).

    Parameters
    ----------
    study : TuningStudy
        One motion.
    law : str or None
        Key of ``study.results`` (None: the first).
    cycles : sequence of int
        Cycles drawn (1-based).
    """
    name = law or next(iter(study.results))
    r = study.results[name]
    with plt.rc_context(_RC):
        fig, ax = plt.subplots(figsize=(8, 3.8))
        n = np.arange(r.nominal.size)
        for k in cycles:
            if k <= r.peak_error.size:
                ax.plot(n, r.errors[k - 1], label=f"cycle {k} (peak {r.peak_error[k - 1]:.0f})")
        ax.set_xticks([0, 96, 192, 288])
        ax.set_xlabel("sample i")
        ax.set_ylabel("C^N - R_k [counts]")
        ax.set_title(f"{_t(study.motion)}: progression of tuning, {name}")
        legend_below(fig, ax)
        fit_layout(fig)
    return fig


def learning_factors(study):
    """Predicted cycle-to-cycle growth |Q (1 - G z^m P)| per harmonic of each law.

    Parameters
    ----------
    study : TuningStudy
        One motion.
    """
    with plt.rc_context(_RC):
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
        n = np.arange(study.response.size)
        for name, f in study.factors.items():
            a.plot(n, f, label=f"{name} (max {np.max(f):.3f})")
        a.axhline(1.0, color="k", lw=0.8)
        a.set_xscale("symlog", linthresh=10)
        a.set_ylim(0, 1.5)
        a.set_xlabel("harmonic of the cycle")
        a.set_ylabel("growth per cycle [-]")
        a.set_title(f"{_t(study.motion)}: learning converges where < 1")
        P = study.response
        b.plot(n[1:], np.abs(P[1:]), "k-", label="|P| linearised")
        idf = getattr(study, "identified", None)
        if idf is not None:
            b.plot(idf["harmonics"], np.abs(idf["measured"]), "ko", mfc="none",
                   label="|P| measured on the sampled loop")
        b.set_xscale("log")
        b.set_yscale("log")
        readable_log_ticks(b, "both")
        b.set_xlabel("harmonic of the cycle")
        b.set_ylabel("|P| [-]")
        c = b.twinx()
        c.plot(n[1:], np.degrees(np.unwrap(np.angle(P[1:]))), "r--",
               label="phase of P (right axis)")
        if idf is not None:
            ph = np.degrees(np.angle(idf["measured"]))
            ref = np.interp(idf["harmonics"], n[1:], np.degrees(np.unwrap(np.angle(P[1:]))))
            c.plot(idf["harmonics"], ph + 360 * np.round((ref - ph) / 360), "rs", mfc="none")
        c.set_ylabel("phase of P [deg]", color="r")
        c.grid(False)
        b.set_title("linearised loop, command point -> response")
        _layout(fig, legend_below(fig, fig.axes))
    return fig


def _layout(fig, legend) -> None:
    """:func:`~hymac.pages.figures.fit_layout` for ``fig``; a figure with a twin axes (tick
    labels on the right, which ``fit_layout`` does not measure) gets ``tight_layout`` in the
    room above ``legend`` (the figure's legend below, which ``tight_layout`` ignores)."""
    if not any(a._major_tick_kw.get("label2On", False) for ax in fig.axes
               for a in (ax.xaxis, ax.yaxis)):
        fit_layout(fig)
        return
    r = fig.canvas.get_renderer()
    room = 0.0 if legend is None else legend.get_window_extent(r).height / fig.bbox.height
    fig.tight_layout(rect=(0.0, room + 0.01, 1.0, 1.0))


def save(fig, out_dir, stem: str) -> list[Path]:
    """Write ``stem.png`` and ``stem.svg`` in ``out_dir`` (through temporary files) and
    close the figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Closed after writing.
    out_dir : str or Path
        Folder.
    stem : str
        File name without extension.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "svg"):
        p = out / f"{stem}.{ext}"
        tmp = out / f".{stem}.tmp.{ext}"
        fig.savefig(tmp, format=ext)
        os.replace(tmp, p)
        paths.append(p)
    plt.close(fig)
    return paths


def cascade_bode(study):
    """Open-loop frequency responses (magnitude and phase) of the AC servo cascade's current,
    velocity and position loops (:mod:`hymac.control.cascade_loops`), each to its Nyquist
    frequency, with the gain crossover and the -180 deg line marked.

    Parameters
    ----------
    study : CascadeStudy
    """
    tuned = study.tuned
    with plt.rc_context(_RC):
        fig, ax = plt.subplots(2, 1, figsize=(8.0, 6.4), sharex=True)
        for name, lp in tuned.loops.items():
            w = np.geomspace(1e-3 * lp.nyquist, 0.999 * lp.nyquist, 600)
            L = lp.response(w)
            f = w / (2 * np.pi)
            mg = tuned.margins[name]
            line, = ax[0].semilogx(f, 20 * np.log10(np.abs(L)),
                                   label=f"{name} ({1 / lp.dt:g} Hz): PM {mg.phase_margin:.1f} deg"
                                   + (f", GM {mg.gain_margin_db:.1f} dB"
                                      if np.isfinite(mg.gain_margin) else ""))
            ax[1].semilogx(f, np.degrees(np.unwrap(np.angle(L))), color=line.get_color())
            if np.isfinite(mg.crossover):
                ax[0].axvline(mg.crossover / (2 * np.pi), color=line.get_color(), lw=0.6, ls=":")
            ax[0].axvline(lp.nyquist / (2 * np.pi), color=line.get_color(), lw=0.6, ls="--")
        ax[0].axhline(0.0, color="k", lw=0.6)
        ax[1].axhline(-180.0, color="k", lw=0.6)
        ax[0].set(ylabel="|L| [dB]", title=f"{_t(study.motion)}: {study.motor} cascade, open "
                  "loops (dotted: crossover; dashed: Nyquist)")
        ax[1].set(xlabel="frequency [Hz]", ylabel="arg L [deg]")
        legend_below(fig, ax)
        fit_layout(fig)
    return fig


def cascade_steps(study):
    """Closed-loop unit-step responses of the cascade's three loops at their own rates.

    Parameters
    ----------
    study : CascadeStudy
    """
    with plt.rc_context(_RC):
        fig, ax = plt.subplots(1, 3, figsize=(10.0, 3.4))
        for a, (name, (t, y)) in zip(ax, study.steps().items()):
            a.step(t * 1e3, y, where="post")
            a.axhline(1.0, color="k", lw=0.6)
            a.set(xlabel="t [ms]", ylabel="response to a unit step",
                  title=f"{name} loop ({1 / study.tuned.loops[name].dt:g} Hz)")
        fig.suptitle(f"{_t(study.motion)}: {study.motor} cascade, closed-loop steps")
        fit_layout(fig)
    return fig


def cascade_time_domain(study):
    """The tuned cascade's steps with its limits and encoder quantisation (the compiled
    kernel, :mod:`hymac.control.cascade_steps`) against the linear prediction: one panel a
    loop, the small step (linear range) and the step at the drive's limits, each normalised
    by its amplitude (given in the panel's title with the time at the current limit), shown
    until twice the slowest 2 % settling.

    Parameters
    ----------
    study : CascadeStudy
        With ``time_domain`` (the steps) filled.
    """
    from hymac.pages.figures import fit_layout, legend_below
    names = {"small": "small step (linear range)", "large": "step at the drive's limits"}
    colours = {"small": "tab:blue", "large": "tab:red"}
    with plt.rc_context(_RC):
        loops = [lp for lp in ("position", "velocity")
                 if any(c.loop == lp for c in study.time_domain)]
        fig, axes = plt.subplots(1, len(loops), figsize=(10.0, 3.8), squeeze=False)
        for ax, loop in zip(axes.flat, loops):
            steps = [c for c in study.time_domain if c.loop == loop]
            unit = "rad" if loop == "position" else "rad/s"
            words = []
            for c in steps:
                ax.plot(c.t * 1e3, c.response, color=colours[c.size], lw=1.2,
                        label=names[c.size])
                limited = (f", {c.current_limited_s * 1e3:.3g} ms at the current limit"
                           if c.current_limited_s > 0 else "")
                words.append(f"{c.size} {c.amplitude:.3g} {unit}{limited}")
            ax.plot(steps[0].t * 1e3, steps[0].linear, color="k", lw=0.9, ls="--",
                    label="linear prediction (any step size)")
            ax.axhline(1.0, color="0.5", lw=0.6)
            settle = [x for c in steps for x in (c.settling_s, c.linear_settling_s)
                      if np.isfinite(x)]
            end = min(max(c.t[-1] for c in steps),
                      2.0 * max(settle)) if settle else max(c.t[-1] for c in steps)
            ax.set_xlim(0.0, end * 1e3)
            ax.set(xlabel="t [ms]", ylabel="response / step [-]",
                   title=f"{loop} step\n" + "\n".join(words))
        fig.suptitle(f"{_t(study.motion)}: {study.motor} cascade, steps in the time domain")
        legend_below(fig, axes)
        fit_layout(fig)
    return fig
