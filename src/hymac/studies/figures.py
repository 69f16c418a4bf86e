"""Figures of the studies (matplotlib, Agg, only here, imported when a figure is drawn):
four-quadrant torque-speed plots of a requirement against the chosen motor's envelope,
parameter maps of a sweep and Pareto fronts.

Every function returns a Figure laid out by :func:`hymac.pages.figures.fit_layout` (its
legend below the axes, :func:`~hymac.pages.figures.legend_below`, outside the data);
:func:`save` writes it as PNG (atomically) and closes it.  :func:`pareto_mask` draws
nothing (the optimiser uses it without matplotlib).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from hymac.io import output_file
from hymac.pages.figures import fit_layout, legend_below

__all__ = ["torque_speed_envelope", "parameter_map", "pareto_front", "pareto_mask", "save",
           "convergence", "motion_comparison",
           "LABELS"]

#: Axis labels of the sweep columns (units in brackets).
LABELS = {
    "servo_peak_power_W": "servo peak |power| [W]",
    "servo_torque_rms_Nm": "servo RMS torque [N m]",
    "servo_peak_torque_Nm": "servo peak |torque| [N m]",
    "servo_peak_speed_rad_s": "servo peak |speed| [rad/s]",
    "constant_power_max_W": "constant-speed motor peak power [W]",
    "constant_torque_rms_Nm": "constant-speed motor RMS torque [N m]",
    "slider_error_max_m": "slider error, max |e| [m]",
}


def _label(name: str) -> str:
    return LABELS.get(name, name)


def _plt():
    """matplotlib's pyplot on the Agg backend, imported when a figure is drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def torque_speed_envelope(check, title: str = ""):
    """The (speed, torque) samples of ``check.duty`` with the motor's four-quadrant peak
    envelope (:meth:`~hymac.drives.catalogue.MotorEntry.peak_torque_limit`), the peak
    envelope reduced by nothing, and the continuous rating box (thesis figs. 7.8, 7.10).

    Parameters
    ----------
    check : MotorCheck
        A checked candidate (:func:`hymac.studies.sizing.check_motor`).
    title : str
    """
    motor, duty = check.motor, check.duty
    fig, ax = _plt().subplots(figsize=(6.2, 4.6))
    w = np.linspace(-motor.max_speed, motor.max_speed, 401)
    up, down = motor.peak_torque_limit(w, 1.0), -motor.peak_torque_limit(w, -1.0)
    ax.fill_between(w, down, up, color="#1f77b4", alpha=0.10, lw=0)
    t_req = float(np.max(np.abs(duty.torque)))
    off = motor.peak_torque > 3.0 * max(t_req, motor.rated_torque)
    ax.plot(w, up, color="#1f77b4", lw=1.2, label=f"peak envelope: {motor.name}"
            + (f" (off scale: {motor.peak_torque:.3g} N m)" if off else ""))
    ax.plot(w, down, color="#1f77b4", lw=1.2)
    wr, tr = motor.rated_speed, motor.rated_torque
    ax.plot([-wr, wr, wr, -wr, -wr], [tr, tr, -tr, -tr, tr], color="#2ca02c", lw=1.0, ls="--",
            label=f"continuous rating {tr:.3g} N m to {wr:.4g} rad/s")
    ax.plot(np.append(duty.speed, duty.speed[0]), np.append(duty.torque, duty.torque[0]),
            color="#d62728", lw=1.4, label="required over the cycle")
    ax.axhline(0, color="0.3", lw=0.6)
    ax.axvline(0, color="0.3", lw=0.6)
    lim_w = max(float(np.max(np.abs(duty.speed))) * 1.15, 1e-9)
    lim_t = 1.15 * (3.0 * max(t_req, tr) if off else max(t_req, tr, motor.peak_torque))
    ax.set_xlim(-min(motor.max_speed * 1.05, max(lim_w, wr * 1.1)),
                min(motor.max_speed * 1.05, max(lim_w, wr * 1.1)))
    ax.set_ylim(-max(lim_t, 1e-9), max(lim_t, 1e-9))
    # the quadrants named in the corners, beyond the peak envelope (drawn to 1/1.15 of the
    # half height: 0.935 of the axes)
    for q, (x, y) in {"I": (0.96, 0.97), "II": (0.04, 0.97), "III": (0.04, 0.03),
                      "IV": (0.96, 0.03)}.items():
        ax.text(x, y, q, transform=ax.transAxes, ha="center", va="center", color="0.5")
    ax.set_xlabel("motor speed [rad/s]")
    ax.set_ylabel("motor torque [N m]")
    ok = "passes" if check.passed else "fails: " + ", ".join(check.failed)
    fig.suptitle(f"{title} — {ok}" if title else ok)
    legend_below(fig, ax)
    fit_layout(fig)
    return fig


def pareto_mask(f1, f2) -> np.ndarray:
    """Designs no other design beats in both ``f1`` and ``f2`` (both minimised; non-finite
    values never belong to the front)."""
    f1, f2 = np.asarray(f1, float), np.asarray(f2, float)
    ok = np.isfinite(f1) & np.isfinite(f2)
    idx = np.flatnonzero(ok)
    order = idx[np.lexsort((f2[idx], f1[idx]))]
    mask = np.zeros(f1.shape, bool)
    best = np.inf
    for i in order:
        if f2[i] < best:
            mask[i] = True
            best = f2[i]
    return mask


def parameter_map(x, y, z, *, xlabel: str, ylabel: str, zlabel: str, title: str = ""):
    """``z`` over two swept parameters: a filled contour when the designs form a full grid,
    a scatter coloured by ``z`` otherwise; infeasible designs (non-finite ``z``) as crosses."""
    x, y, z = (np.asarray(v, float) for v in (x, y, z))
    # the colour bar under the map, in the same grid (its ticks and label below it)
    fig, (ax, cax) = _plt().subplots(2, 1, figsize=(6.0, 5.0),
                                     gridspec_kw={"height_ratios": (18, 1)})
    ok = np.isfinite(z)
    ux, uy = np.unique(x), np.unique(y)
    grid = ux.size * uy.size == x.size and ux.size > 1 and uy.size > 1 and ok.all()
    # a few extreme designs must not flatten the colour scale: clip at the 95th percentile
    zmax = float(np.max(z[ok])) if ok.any() else 1.0
    p95 = float(np.percentile(z[ok], 95)) if ok.any() else 1.0
    clipped = bool(ok.sum() >= 50 and zmax > 2.0 * p95 > 0)
    top = p95 if clipped else zmax
    if grid:
        Z = np.full((uy.size, ux.size), np.nan)
        Z[np.searchsorted(uy, y), np.searchsorted(ux, x)] = np.minimum(z, top)
        levels = np.linspace(float(np.min(z)), top, 15) if top > np.min(z) else 14
        cs = ax.contourf(ux, uy, Z, levels=levels, cmap="viridis", extend="max" if clipped else "neither")
        ax.contour(ux, uy, Z, levels=cs.levels, colors="k", linewidths=0.3)
    else:
        order = np.argsort(z[ok])                     # the best designs drawn on top
        cs = ax.scatter(x[ok][order[::-1]], y[ok][order[::-1]], c=z[ok][order[::-1]], s=7,
                        cmap="viridis", vmax=top)
    if (~ok).any():
        ax.plot(x[~ok], y[~ok], "x", color="0.4", ms=4, label="infeasible")
        legend_below(fig, ax)
    fig.colorbar(cs, cax=cax, orientation="horizontal",
                 label=_label(zlabel) + (" (clipped at the 95th percentile)" if clipped else ""),
                 extend="max" if clipped else "neither", format="%.4g")
    ax.set_xlabel(_label(xlabel))
    ax.set_ylabel(_label(ylabel))
    if title:
        fig.suptitle(title, fontsize=9)
    fit_layout(fig)
    return fig


def pareto_front(f1, f2, *, xlabel: str, ylabel: str, title: str = "", highlight=None):
    """All designs in the (``f1``, ``f2``) plane with their Pareto front (both minimised);
    ``highlight``: optional ``(f1, f2, label)`` of a reference design (e.g. the thesis')."""
    f1, f2 = np.asarray(f1, float), np.asarray(f2, float)
    fig, ax = _plt().subplots(figsize=(6.0, 4.6))
    ok = np.isfinite(f1) & np.isfinite(f2)
    ax.plot(f1[ok], f2[ok], ".", color="0.65", ms=3, label=f"designs ({int(ok.sum())})")
    m = pareto_mask(f1, f2)
    order = np.argsort(f1[m])
    ax.plot(f1[m][order], f2[m][order], "o-", color="#d62728", ms=4, lw=1.2,
            label=f"Pareto front ({int(m.sum())})")
    if highlight is not None:
        ax.plot([highlight[0]], [highlight[1]], "*", color="#1f77b4", ms=12, label=highlight[2])
    ax.set_xlabel(_label(xlabel))
    ax.set_ylabel(_label(ylabel))
    if title:
        fig.suptitle(title)
    legend_below(fig, ax)
    fit_layout(fig)
    return fig


def save(fig, out_dir: Path, stem: str) -> Path:
    """Write ``fig`` as ``out_dir/stem.png`` through a temporary file and close it (the
    name through :func:`hymac.io.output_file`: it stays in ``out_dir``)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = output_file(out_dir, f"{stem}.png")
    tmp = out_dir / f".{stem}.png.tmp"
    fig.savefig(tmp, format="png", dpi=110)
    _plt().close(fig)
    os.replace(tmp, path)
    return path


def convergence(values, feasible, *, ylabel: str, title: str = ""):
    """Objective of every evaluated design in evaluation order, and the best feasible so far."""
    v = np.asarray(values, float)
    ok = np.asarray(feasible, bool) & np.isfinite(v)
    fig, ax = _plt().subplots(figsize=(6.0, 3.8))
    n = np.arange(1, v.size + 1)
    ax.plot(n[ok], v[ok], ".", color="0.6", ms=3, label="feasible designs")
    best = np.minimum.accumulate(np.where(ok, v, np.inf))
    shown = np.isfinite(best)
    ax.plot(n[shown], best[shown], color="#d62728", lw=1.5, label="best so far")
    ax.set_xlabel("evaluation")
    ax.set_ylabel(_label(ylabel))
    if title:
        fig.suptitle(title)
    legend_below(fig, ax)
    fit_layout(fig)
    return fig


def motion_comparison(base, best, arrangement: str, title: str = ""):
    """Slider displacement, velocity and acceleration, and the servo power, of the base and
    the optimised design (two :class:`~hymac.analysis.analyse.MotionAnalysis`)."""
    fig, axes = _plt().subplots(4, 1, figsize=(6.5, 7.5), sharex=True)
    for m, style, label in ((base, dict(color="0.45", ls="--"), "base"),
                            (best, dict(color="#d62728", ls="-"), "optimised")):
        t = m.t * 1e3
        axes[0].plot(t, m.x * 1e3, label=label, **style)
        axes[1].plot(t, m.v, **style)
        axes[2].plot(t, m.a, **style)
        axes[3].plot(t, m.arrangements[arrangement].servo.power, **style)
    for ax, lab in zip(axes, ("x [mm]", "v [m/s]", "a [m/s²]", f"servo power, {arrangement} [W]")):
        ax.set_ylabel(lab)
    axes[-1].set_xlabel("t [ms]")
    if title:
        fig.suptitle(title)
    legend_below(fig, axes[0])
    fit_layout(fig)
    return fig
