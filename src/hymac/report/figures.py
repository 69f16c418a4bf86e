"""Figures of the inverse analysis, in the manner of the thesis' figures, drawn to be read
by a machine designer: shared time axes in ms, units on every axis, the three arrangements
in the same colours everywhere, the servo's continuous rating on torque-speed plots.

Each function takes a :class:`~hymac.analysis.analyse.MotionAnalysis` (or the whole
result) and returns a matplotlib Figure; :func:`save` writes it as PNG (and SVG on request).
Given ``fig``, a figure the same function built before (for another motion), it draws into
that one instead of building a new one (:func:`~hymac.pages.figures.reset_figure`: the
axes, ticks and measured texts are kept, the pixels are a new figure's).  The figures are
not pyplot's: each is a Figure on an Agg canvas that caches its text
(:mod:`hymac.report.figure_canvas`).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import sys

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from hymac.report.figure_canvas import CachingCanvas  # noqa: E402
from hymac.pages.figures import (  # noqa: E402
    fit_layout, legend_below, readable_log_ticks, reset_figure)

__all__ = ["designed_motion", "profile_figure", "crank_motion", "crank_torque", "separate_inputs",
           "servo_requirements", "torque_speed", "torques_and_powers", "comparison",
           "step_study", "save", "ARRANGEMENT_STYLE", "MOTION_TITLES"]

from hymac.report.conventions import (  # noqa: E402
    ARRANGEMENT_STYLE, FIGURE_FORMATS as FORMATS, MOTION_TITLES, obtained_text)

matplotlib.rcParams.update({"figure.dpi": 110, "savefig.dpi": 110, "axes.grid": True,
                     "grid.alpha": 0.3, "axes.spines.top": False, "axes.spines.right": False,
                     "font.size": 9, "legend.fontsize": 8, "legend.frameon": False,
                     "svg.fonttype": "none", "path.simplify": True})


def output_axes(unit: str):
    """Scale and labels of the output's displacement, velocity, acceleration and jerk
    panels: a slider in mm and m/s..., a rocker in degrees and rad/s..."""
    if unit == "rad":
        return 180.0 / math.pi, ("output angle [deg]", "output speed [rad/s]",
                                 "output accel. [rad/s²]", "output jerk [rad/s³]")
    return 1e3, ("displacement x [mm]", "velocity [m/s]", "acceleration [m/s²]", "jerk [m/s³]")


def _subplots(fig, nrows: int, ncols: int, figsize, sharex: bool = False):
    """``plt.subplots(nrows, ncols, figsize=figsize, sharex=sharex)`` (without pyplot, whose
    import, ~0.2 s, every figure worker would wait for: a Figure on an Agg canvas), or,
    with ``fig`` (a
    figure of these axes drawn before by the same function), that figure emptied for a
    new drawing (:func:`~hymac.pages.figures.reset_figure`): its axes, ticks and text
    caches are kept, so that the same figure drawn for another motion costs neither
    building them nor measuring the texts they share."""
    if fig is None:
        fig = Figure(figsize=figsize)
        CachingCanvas(fig)
        return fig, fig.subplots(nrows, ncols, sharex=sharex, squeeze=True)
    axes = fig.axes
    if len(axes) != nrows * ncols or tuple(fig.get_size_inches()) != tuple(figsize):
        raise ValueError(f"a figure of {len(axes)} axes cannot be reused for {nrows} x {ncols}")
    reset_figure(fig)
    if len(axes) == 1:
        return fig, axes[0]
    return fig, np.array(axes, dtype=object).reshape(nrows, ncols).squeeze()


def _title(m) -> str:
    return MOTION_TITLES.get(m.name, m.name)


def _ms(m):
    return m.t * 1e3


def _knots(ax, m):
    """The knot times as dotted vertical lines across ``ax`` (one collection: as many
    ``axvline`` cost a line object each; the x limits stay the curves')."""
    from matplotlib.collections import LineCollection

    segs = [((tk * 1e3, 0.0), (tk * 1e3, 1.0)) for tk in m.spec.profile.knot_times]
    ax.add_collection(LineCollection(segs, colors="0.6", linewidths=0.6,
                                     linestyles=[(0, (2, 3))], transform=ax.get_xaxis_transform()),
                      autolim=False)


def sampling_text(m) -> str:
    """How the curves of a motion were obtained: ``"sampled at 360 points a cycle"``."""
    return f"sampled at {len(m.t)} points a cycle"


def _mark_extremes(ax, rng, scale=1.0, label=True):
    """Mark the exact extremes of a Range (one-sided limits drawn at their knot) as open
    circles; sampled extremes are not marked (the curve shows them)."""
    if rng is None:
        return
    pts = [e for e in (rng.min, rng.max) if e.obtained == "exact"]
    if pts:
        ax.plot([e.time * 1e3 for e in pts], [e.value * scale for e in pts], "o", mfc="none",
                mec="C3", ms=7, label="exact extreme" if label else None)


def _mark_singular(ax, m, y):
    if np.any(m.singular):
        ax.plot(_ms(m)[m.singular], y[m.singular], "x", color="k", ms=6,
                label="unbounded (dwell singularity)")


def designed_motion(m, fig=None):
    """Slider displacement, velocity, acceleration and jerk against time, with the motion
    a constant-speed crank would give (thesis figs. 2.2-2.7)."""
    fig, axes = _subplots(fig, 4, 1, (7, 8), sharex=True)
    t = _ms(m)
    scale, labels = output_axes(m.output_unit)
    axes[0].plot(t, m.x * scale, "k", label="designed")
    axes[0].plot(t, m.uniform["x"] * scale, color="0.5", ls=":", label="constant-speed crank")
    legend_below(fig, axes)
    for ax, y, lab in zip(axes, (m.x * scale, m.v, m.a, m.j), labels):
        if ax is not axes[0]:
            ax.plot(t, y, "k")
        ax.set_ylabel(lab)
        _knots(ax, m)
    axes[-1].set_xlabel("time [ms]")
    what = "slider" if m.output_unit == "m" else "output"
    fig.suptitle(f"Designed {what} motion ({_title(m)}), period {m.period * 1e3:g} ms")
    fit_layout(fig)
    return fig


def profile_figure(profile, title: str, stroke: float | None = None, points: int = 720,
                   unit: str = "m"):
    """Displacement, velocity, acceleration and jerk of a motion profile over one period,
    knots marked — for ``hymac motion`` (a design not yet analysed on a linkage)."""
    t = profile.knot_times[0] + np.arange(points + 1) * profile.period / points
    s = profile.evaluate(t)
    fig, axes = _subplots(None, 4, 1, (7, 8), sharex=True)
    scale, labels = output_axes(unit)
    for ax, y, lab in zip(axes, (s.x * scale, s.v, s.a, s.j), labels):
        ax.plot(t * 1e3, y, "k")
        ax.set_ylabel(lab)
        for tk in profile.knot_times:
            ax.axvline(tk * 1e3, color="0.6", lw=0.6, ls=(0, (2, 3)))
    if stroke:
        axes[0].axhline(stroke * scale, color="#d62728", lw=0.8, ls="--", label="stroke limits")
        axes[0].axhline(0.0, color="#d62728", lw=0.8, ls="--")
        legend_below(fig, axes)
    axes[-1].set_xlabel("time [ms]")
    what = "slider" if unit == "m" else "output"
    fig.suptitle(f"Designed {what} motion {title}, period {profile.period * 1e3:g} ms")
    fit_layout(fig)
    return fig


def crank_motion(m, fig=None):
    """Crank angle, speed and acceleration that make the designed motion (figs. 3.2-3.4)."""
    fig, axes = _subplots(fig, 3, 1, (7, 6.5), sharex=True)
    t = _ms(m)
    axes[0].plot(t, np.degrees(m.theta - m.theta[0]), "k")
    axes[0].set_ylabel("crank angle [deg]")
    axes[1].plot(t, m.omega, "k", label="required")
    axes[1].axhline(2 * math.pi * m.revolutions / m.period, color="0.5", ls=":",
                    label="mean (constant-speed crank)")
    axes[1].set_ylabel("crank speed [rad/s]")
    _mark_extremes(axes[1], m.extremes.get("speed"))
    axes[2].plot(t, m.alpha, "k")
    _mark_extremes(axes[2], m.extremes.get("acceleration"), label=False)
    _mark_singular(axes[2], m, m.alpha)
    legend_below(fig, axes)
    axes[2].set_ylabel("crank accel. [rad/s²]")
    axes[2].set_xlabel("time [ms]")
    for ax in axes:
        _knots(ax, m)
    fig.suptitle(f"Inverse crank motion ({_title(m)}, method: {m.method}; curves "
                 f"{sampling_text(m)}, extremes {obtained_text(m.extremes.get('acceleration'))})",
                 fontsize=10)
    fit_layout(fig)
    return fig


def crank_torque(m, fig=None):
    """Crank torque against crank angle and against crank speed (figs. 3.6-3.8)."""
    fig, (a1, a2) = _subplots(fig, 1, 2, (9, 3.8))
    ang = np.degrees(np.mod(m.theta - m.theta[0], 2 * math.pi * max(1, round(m.revolutions))))
    order = np.argsort(ang)
    a1.plot(ang[order], m.crank_torque[order], "k", label="designed motion")
    a1.plot(np.degrees(np.mod(m.uniform["theta"] - m.uniform["theta"][0], 2 * math.pi)),
            m.uniform["crank_torque"], color="0.5", ls=":", label="constant-speed crank")
    a1.set_xlabel("crank angle [deg]")
    a1.set_ylabel("crank torque T3 [N m]")
    a2.plot(m.omega, m.crank_torque, "k")
    a2.set_xlabel("crank speed [rad/s]")
    a2.set_ylabel("crank torque T3 [N m]")
    for ax in (a1, a2):
        ax.axhline(0, color="0.3", lw=0.6)
    legend_below(fig, (a1, a2))
    fig.suptitle(f"Crank torque ({_title(m)}): T3 = J θ̈ + ½ J′ θ̇², {sampling_text(m)}; "
                 f"range {obtained_text(m.extremes.get('torque'))}", fontsize=10)
    fit_layout(fig)
    return fig


def separate_inputs(m, arrangement: str = "hybrid", fig=None):
    """The crank angle and its two parts from the two inputs (figs. 3.9-3.11)."""
    res = m.arrangements[arrangement]
    fig, ax = _subplots(fig, 1, 1, (7, 3.8))
    t = _ms(m)
    ax.plot(t, m.theta - m.theta[0], "k", label="total crank θ3")
    ax.plot(t, res.crank_share_constant, color="#d62728", ls="--",
            label=f"constant-speed motor share k1·θ1 (w1 = {res.constant_speed:.4g} rad/s)")
    ax.plot(t, res.crank_share_servo, color="#1f77b4", ls="-.", label="servo share k2·θ2")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("crank angle [rad]")
    legend_below(fig, ax)
    _knots(ax, m)
    fig.suptitle(f"Separate crank inputs ({_title(m)}, {arrangement})")
    fit_layout(fig)
    return fig


def servo_requirements(m, arrangements=("programmable", "hybrid"), fig=None):
    """Servo speed, torque and power of each arrangement (figs. 7.9, 7.11, 7.12)."""
    fig, axes = _subplots(fig, 3, 1, (7, 7), sharex=True)
    t = _ms(m)
    for name in arrangements:
        res = m.arrangements.get(name)
        if res is None or res.servo is None:
            continue
        st = ARRANGEMENT_STYLE[name]
        axes[0].plot(t, res.servo.speed, **st)
        axes[1].plot(t, res.servo.torque, **st)
        axes[2].plot(t, res.servo.power, **st)
        for ax, q in zip(axes, ("speed", "torque", "power")):
            _mark_extremes(ax, res.servo.range(q), label=(name == arrangements[0] and q == "speed"))
    for ax, lab in zip(axes, ("servo speed θ̇2 [rad/s]", "servo torque T2 [N m]",
                              "servo power P2 [W]")):
        ax.set_ylabel(lab)
        ax.axhline(0, color="0.3", lw=0.6)
        _knots(ax, m)
    legend_below(fig, axes)
    axes[-1].set_xlabel("time [ms]")
    fig.suptitle(f"Servo-motor requirements ({_title(m)}; curves {sampling_text(m)}, "
                 "circles: exact extremes)", fontsize=10)
    fit_layout(fig)
    return fig


def torque_speed(m, arrangements=("programmable", "hybrid"), rated_torque: float | None = None,
                 rated_speed: float | None = None, fig=None):
    """Four-quadrant servo torque-speed diagram of each arrangement against the servo's
    continuous rating (figs. 7.8, 7.10).  The axes fit the loops; a rating beyond them is
    named in the legend instead of squeezing the loops."""
    fig, ax = _subplots(fig, 1, 1, (6.5, 5))
    w_max = t_max = 0.0
    for name in arrangements:
        res = m.arrangements.get(name)
        if res is None or res.servo is None:
            continue
        s = res.servo
        ax.plot(np.append(s.speed, s.speed[0]), np.append(s.torque, s.torque[0]),
                **ARRANGEMENT_STYLE[name])
        w_max, t_max = max(w_max, np.max(np.abs(s.speed))), max(t_max, np.max(np.abs(s.torque)))
    w_lim, t_lim = 1.15 * w_max or 1.0, 1.15 * t_max or 1.0
    if rated_torque:
        shown = rated_torque < 3 * t_lim
        t_lim = max(t_lim, 1.1 * rated_torque) if shown else t_lim
        for sign in (1, -1):
            ax.axhline(sign * rated_torque, color="0.4", lw=1.0, ls=(0, (5, 2)),
                       label=f"continuous torque ±{rated_torque:g} N m" if sign > 0 else None)
    if rated_speed:
        label = f"rated speed ±{rated_speed:.0f} rad/s"
        if rated_speed < 1.5 * w_lim:
            w_lim = max(w_lim, 1.05 * rated_speed)
            for sign in (1, -1):
                ax.axvline(sign * rated_speed, color="0.4", lw=1.0, ls=(0, (1, 2)),
                           label=label if sign > 0 else None)
        else:
            ax.plot([], [], " ", label=label + " (off scale)")
    ax.set_xlim(-w_lim, w_lim)
    ax.set_ylim(-t_lim, t_lim)
    ax.axhline(0, color="0.2", lw=0.8)
    ax.axvline(0, color="0.2", lw=0.8)
    ax.set_xlabel("servo speed θ̇2 [rad/s]")
    ax.set_ylabel("servo torque T2 [N m]")
    for txt, (px, py) in zip(("I", "II", "III", "IV"),
                             ((0.97, 0.97), (0.03, 0.97), (0.03, 0.03), (0.97, 0.03))):
        ax.text(px, py, txt, transform=ax.transAxes, ha="right" if px > 0.5 else "left",
                va="top" if py > 0.5 else "bottom", color="0.5", fontsize=11)
    legend_below(fig, ax)
    ax.set_title(f"Servo torque-speed, four quadrants ({_title(m)})")
    fit_layout(fig)
    return fig


def torques_and_powers(m, arrangement: str = "hybrid", fig=None):
    """Motor torques T1, T2 with crank torque T3, and the power flows P1, P2, P3 into the
    differential (figs. 6.2-6.7)."""
    res = m.arrangements[arrangement]
    fig, axes = _subplots(fig, 2, 1, (7, 6), sharex=True)
    t = _ms(m)
    if res.constant_speed_motor is not None:
        axes[0].plot(t, res.constant_speed_motor.torque, color="#d62728", ls="--",
                     label="T1 constant-speed motor")
        axes[1].plot(t, res.constant_speed_motor.power, color="#d62728", ls="--",
                     label="P1 constant-speed motor")
    if res.servo is not None:
        axes[0].plot(t, res.servo.torque, color="#1f77b4", ls="-.", label="T2 servo")
        axes[1].plot(t, res.servo.power, color="#1f77b4", ls="-.", label="P2 servo")
    axes[0].plot(t, m.crank_torque, "k", label="T3 crank (required)")
    axes[1].plot(t, m.crank_torque * m.omega, "k", label="P3 to the crank")
    axes[0].set_ylabel("torque [N m]")
    axes[1].set_ylabel("power [W]")
    axes[1].set_xlabel("time [ms]")
    for ax in axes:
        ax.axhline(0, color="0.3", lw=0.6)
        _knots(ax, m)
    legend_below(fig, axes, rows_by_axes=True)
    fig.suptitle(f"Torques and power flow ({_title(m)}, {arrangement})")
    fit_layout(fig)
    return fig


def comparison(result, fig=None):
    """Servo figures of every motion and arrangement side by side (thesis 7.4 table): the
    peaks are the motions' extremes (exact where they exist, else sampled), the RMS torque
    a sample mean."""
    def peak(s, q):
        r = s.range(q)
        return abs(r.peak.value) if r is not None else float(np.max(np.abs(getattr(s, q))))

    figures = (("peak power [W]", lambda s: peak(s, "power")),
               ("RMS torque [N m] (sampled)", lambda s: s.torque_rms),
               ("peak torque [N m]", lambda s: peak(s, "torque")),
               ("peak speed [rad/s]", lambda s: peak(s, "speed")))
    names = list(result.motions)
    arrs = [a for a in ("programmable", "hybrid", "reversed")
            if any(a in m.arrangements for m in result.motions.values())]
    fig, axes = _subplots(fig, 1, len(figures), (12, 3.6))
    width = 0.8 / max(1, len(arrs))
    x = np.arange(len(names))
    for ax, (label, f) in zip(axes, figures):
        for i, a in enumerate(arrs):
            vals = [f(result.motions[n].arrangements[a].servo) if a in result.motions[n].arrangements
                    else np.nan for n in names]
            st = ARRANGEMENT_STYLE[a]
            ax.bar(x + (i - (len(arrs) - 1) / 2) * width, vals, width, color=st["color"],
                   label=st["label"])
        ax.set_xticks(x, [MOTION_TITLES.get(n, n) for n in names])
        ax.set_title(label)
        ax.set_yscale("log")
        readable_log_ticks(ax)
    legend_below(fig, axes)
    how = "; ".join(sorted({f"{MOTION_TITLES.get(n, n)}: peaks "
                            f"{obtained_text(m.arrangements['hybrid'].servo.range('torque'))}"
                            for n, m in result.motions.items() if "hybrid" in m.arrangements}))
    fig.suptitle("Servo-motor requirements: programmable vs hybrid vs reversed (log scale)\n"
                 + how, fontsize=9)
    fit_layout(fig)
    return fig


def step_study(m, fig=None):
    """Peak figures against the sampling step for a singular (dwell) motion."""
    st = m.step_study
    fig, ax = _subplots(fig, 1, 1, (6, 5))
    steps = np.array(st["step_s"]) * 1e3
    for key, label in (("peak_crank_acceleration_rad_s2", "peak crank accel. [rad/s²]"),
                       ("peak_crank_torque_Nm", "peak crank torque [N m]"),
                       ("peak_servo_power_W", "peak hybrid servo power [W]")):
        p = st.get(f"{key}_exponent")
        ax.loglog(steps, st[key], "o-", label=label + (f"  (∝ Δt^{p:.2f})" if p is not None else ""))
    ax.set_xlabel("sampling step Δt [ms]")
    readable_log_ticks(ax, "both")
    ax.invert_xaxis()
    legend_below(fig, ax)
    ax.set_title(f"{_title(m)}: sampled peaks depend on the step — the dwell singularity",
                 fontsize=10)
    fit_layout(fig)
    return fig


def figure_key(function: str, subject, kwargs: dict) -> str | None:
    """The key of the PNG ``function(subject, **kwargs)`` draws with this process' matplotlib
    settings (:func:`hymac.report.figure_cache.figure_key`)."""
    from hymac.report.figure_cache import figure_key as key
    return key(function, subject, kwargs, matplotlib.rcParams)


#: zlib level of the PNGs: with unfiltered rows (:func:`~hymac.report.figure_cache.encode_png`)
#: 3 writes about as fast as 1 (9.4 against 8.9 ms a report figure) and 4 % smaller files;
#: 6 costs 2.4x the time for 10 % smaller files (2026-12-17).
PNG_COMPRESS_LEVEL = 3


def _plain_png(fig) -> bool:
    """Whether ``savefig(..., format="png")`` would give the pixels of ``fig``'s own Agg
    canvas drawn as it is (the figure's resolution, its face and edge colours, no
    cropping, no transparency): then :func:`save` draws the canvas and encodes the PNG
    itself (:func:`hymac.report.figure_cache.encode_png`, lossless, 2.3x as fast as
    Pillow's encoder through ``savefig``), else it calls ``savefig``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    rc = matplotlib.rcParams
    return (type(fig.canvas) in (FigureCanvasAgg, CachingCanvas)
            and rc["savefig.dpi"] in ("figure", fig.dpi)
            and rc["savefig.facecolor"] == "auto" and rc["savefig.edgecolor"] == "auto"
            and not rc["savefig.transparent"] and rc["savefig.bbox"] is None)


def save(fig, out_dir: Path, stem: str, formats=("png",), key: str | None = None,
         close: bool = True) -> list[Path]:
    """Write ``fig`` as ``stem.<format>`` in ``out_dir`` for each of ``formats`` (default
    PNG alone; ``("png", "svg")`` adds the vector copy) and close it (``close`` False: keep
    it open, to be drawn into again: see the figure functions' ``fig``).  ``key``: the PNG is
    stamped with it (:func:`hymac.report.figure_cache.stamp`), so that a rerun that would
    draw the same image keeps the file.

    The figure's layout was made when it was built (:func:`~hymac.pages.figures.fit_layout`,
    measured without drawing); it is not redone on saving, so each file costs one drawing.
    """
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise ValueError(f"figure formats {list(formats)!r}: each must be one of {FORMATS}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    fig.set_layout_engine(None)
    paths = []
    for ext in formats:
        p = out_dir / f"{stem}.{ext}"
        tmp = out_dir / f".{stem}.{ext}.{os.getpid()}.tmp"   # whole files only (a rename)
        kwargs = {"pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if ext == "png" else {}
        try:
            if ext == "png" and _plain_png(fig):
                from hymac.report.figure_cache import encode_png
                fig.canvas.draw()
                tmp.write_bytes(encode_png(fig.canvas.buffer_rgba(), fig.dpi, key,
                                           PNG_COMPRESS_LEVEL))
            else:
                fig.savefig(tmp, format=ext, **kwargs)
                if key is not None and ext == "png":
                    from hymac.report.figure_cache import stamp
                    stamp(tmp, key)
            os.replace(tmp, p)
        except OSError as exc:
            from hymac.io import write_error
            raise write_error(p, exc) from None
        finally:
            if tmp.exists():
                tmp.unlink()
        paths.append(p)
    if close:
        release(fig)
    return paths


def release(fig) -> None:
    """Close ``fig``: a figure of pyplot's (a caller's) is let go by pyplot; the figures
    built here are not pyplot's, and go with their last reference."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)
