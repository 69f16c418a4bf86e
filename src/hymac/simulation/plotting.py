"""Figures of the forward simulation in the style of the thesis (matplotlib, Agg backend).

=====================  =================================================================
function               thesis figures
=====================  =================================================================
motor_response         4.9, 4.12, 4.15 -- theta_1, w_1 of the constant-speed motor
servo_response         4.10, 4.13, 4.16 -- theta_2, w_2: command and modelled response
crank_response         4.11, 4.14, 4.17 (+ 7.2-7.4 slider) -- theta_3, w_3, x vs design
torques                6.2, 6.4, 6.6 -- T1, T2, T3
powers                 6.3, 6.5, 6.7 -- P1, P2, P3
servo_tests            4.6, 4.7, 7.1 -- pulse / square responses for several Kv2
motor_characteristics  4.4 -- speed-torque lines and simulated points
=====================  =================================================================

Only this module imports matplotlib.  Times are plotted in ms, as in the thesis.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hymac.io import output_file
from hymac.pages.figures import fit_layout, legend_below

__all__ = ["motor_response", "servo_response", "crank_response", "torques", "powers",
           "servo_tests", "motor_characteristics", "write_figures"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path) -> Path:
    """Write ``fig`` (laid out) to ``path`` (PNG, 110 dpi) and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


def _stack(rows, title):
    plt = _plt()
    fig, axes = plt.subplots(rows, 1, figsize=(7.0, 2.4 * rows), sharex=True)
    fig.suptitle(title)
    return fig, np.atleast_1d(axes)


def _style(r):
    return "steps-post" if r.integration.get("command_hold") else "default"


def motor_response(r, path) -> Path:
    """theta_1 and w_1 of results ``r`` against time (thesis figs. 4.9, 4.12, 4.15), saved
    to ``path``."""
    s, t = r.series, r.time * 1e3
    fig, ax = _stack(2, f"{r.name}: constant-speed motor response")
    ax[0].plot(t, s["theta1"])
    ax[0].set_ylabel("THETA1 [rad]")
    ax[1].plot(t, s["omega1"])
    ax[1].set_ylabel("THETA1DOT [rad/s]")
    ax[1].set_xlabel("TIME [ms]")
    fit_layout(fig)
    return _save(fig, path)


def servo_response(r, path) -> Path:
    """theta_2, w_2 of results ``r`` with their commands (thesis figs. 4.10, 4.13, 4.16),
    saved to ``path``."""
    s, t = r.series, r.time * 1e3
    fig, ax = _stack(3, f"{r.name}: servo-motor response")
    ax[0].plot(t, s["theta2_command"], "-", label="Command", drawstyle=_style(r))
    ax[0].plot(t, s["theta2"], "--", label="Modelled response")
    ax[0].set_ylabel("THETA2 [rad]")
    legend_below(fig, ax[0], fontsize=8)
    ax[1].plot(t, s["omega2_command"], "-")
    ax[1].plot(t, s["omega2"], "--")
    ax[1].set_ylabel("THETA2DOT [rad/s]")
    ax[2].plot(t, s["following_error"] * 1e3, "k-")    # not the legend's command
    ax[2].set_ylabel("following error [mrad]")
    ax[2].set_xlabel("TIME [ms]")
    fit_layout(fig)
    return _save(fig, path)


def crank_response(r, path) -> Path:
    """theta_3, w_3 and the slider of results ``r`` against the design (figs. 4.11, 4.14,
    4.17, 7.2-7.4), saved to ``path``."""
    s, t = r.series, r.time * 1e3
    has = "theta3_design" in s
    what = "slider" if r.output_unit == "m" else "output"
    fig, ax = _stack(4 if has else 3, f"{r.name}: crankshaft and {what}")
    if has:
        ax[0].plot(t, s["theta3_design"], "-", label="Command (design)")
    ax[0].plot(t, s["theta3"], "--", label="Modelled response")
    ax[0].set_ylabel("THETA3 [rad]")
    legend_below(fig, ax[0], fontsize=8)
    if has:
        ax[1].plot(t, s["omega3_design"], "-")
    ax[1].plot(t, s["omega3"], "--")
    ax[1].set_ylabel("THETA3DOT [rad/s]")
    scale, label = ((1e3, "slider x [mm]") if r.output_unit == "m"
                    else (180.0 / math.pi, "output angle [deg]"))
    if has:
        ax[2].plot(t, s["slider_design"] * scale, "-")
    ax[2].plot(t, s["slider"] * scale, "--")
    ax[2].set_ylabel(label)
    if has:
        ax[3].plot(t, s["slider_relative_error"] * 100, "k-")   # not the legend's command
        ax[3].set_ylabel("error [% of stroke]")
    ax[-1].set_xlabel("TIME [ms]")
    fit_layout(fig)
    return _save(fig, path)


def torques(r, path) -> Path:
    """T1, T2 generated and T3 delivered to the crank, of results ``r`` (figs. 6.2, 6.4,
    6.6), saved to ``path``."""
    s, t = r.series, r.time * 1e3
    fig, ax = _stack(3, f"{r.name}: torques")
    for a, k, lab in zip(ax, ("torque1", "torque2", "torque3"),
                         ("TORQUE1 (constant speed motor) [N m]", "TORQUE2 (servo-motor) [N m]",
                          "TORQUE3 (crankshaft) [N m]")):
        a.plot(t, s[k])
        a.set_ylabel(lab, fontsize=8)
        a.axhline(0.0, color="0.7", lw=0.5)
    ax[-1].set_xlabel("TIME [ms]")
    fit_layout(fig)
    return _save(fig, path)


def powers(r, path) -> Path:
    """P1, P2 supplied and P3 transmitted to the crank, of results ``r`` (figs. 6.3, 6.5,
    6.7), saved to ``path``."""
    s, t = r.series, r.time * 1e3
    fig, ax = _stack(3, f"{r.name}: powers")
    for a, k, lab in zip(ax, ("power1", "power2", "power3"),
                         ("P1 [W]", "P2 [W]", "P3 (to the crank) [W]")):
        a.plot(t, s[k])
        a.set_ylabel(lab)
        a.axhline(0.0, color="0.7", lw=0.5)
    ax[-1].set_xlabel("TIME [ms]")
    fit_layout(fig)
    return _save(fig, path)


def servo_tests(tests, path, title="servo-motor responses") -> Path:
    """One panel per servo test of ``tests`` (:class:`~hymac.simulation.cases.ServoTest`):
    command and response (figs. 4.6, 4.7, 7.1), saved to ``path`` under ``title``."""
    fig, ax = _stack(len(tests), title)
    for a, st in zip(ax, tests):
        r = st.results
        t = r.time * 1e3
        a.plot(t, r.series["theta2_command"], "-", label="Command", drawstyle="steps-post")
        a.plot(t, r.series["theta2"], "--", label="Modelled response")
        a.set_ylabel("THETA2 [rad]")
        a.set_title(f"Kv2 = {st.derivative_gain:g} V s/rad: zeta = {st.damping_ratio:.2f} "
                    f"(closed form), overshoot {st.overshoot * 100:.1f} %", fontsize=9)
    legend_below(fig, ax[0], fontsize=8)
    ax[-1].set_xlabel("TIME [ms]")
    fit_layout(fig)
    return _save(fig, path)


def motor_characteristics(curves, path, title="dc motor characteristics") -> Path:
    """Speed-torque lines with simulated points (fig. 4.4), saved to ``path`` under
    ``title``.

    ``curves``: list of (label, speeds [rad/s], line torques [N m], sim speeds, sim torques).
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    for label, w, q, ws, qs in curves:
        line, = ax.plot(q, w, "-", label=label)
        ax.plot(qs, ws, "o", color=line.get_color(), ms=4)
    ax.set_xlabel("torque [N m]")
    ax.set_ylabel("speed [rad/s]")
    ax.set_title(title + " (lines: Kt (V - Ke w)/R; dots: simulated)", fontsize=9)
    legend_below(fig, ax, fontsize=8)
    fit_layout(fig)
    return _save(fig, path)


def write_figures(results, directory) -> list[Path]:
    """All per-run figures of ``results`` into ``directory``; returns the paths."""
    d = Path(directory)
    out = []
    for r in results:
        for fn in (motor_response, servo_response, crank_response, torques, powers):
            out.append(fn(r, output_file(d, f"{r.name}-{fn.__name__.replace('_', '-')}.png")))
    return out
