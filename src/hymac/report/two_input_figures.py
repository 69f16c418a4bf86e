"""Figures of a two-input analysis: the mechanism over the cycle, its animation, the output
path, the input motions, the torques and powers of the hybrid and of the two-servo drive.

Each function takes a :class:`~hymac.analysis.two_input.TwoInputAnalysis` and
returns a matplotlib Figure laid out by :func:`hymac.pages.figures.fit_layout`, its legend
below the axes (:func:`~hymac.pages.figures.legend_below`), outside the data (the animation
writes a GIF with matplotlib's PillowWriter).
"""

from __future__ import annotations

from pathlib import Path

import sys

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.transforms import offset_copy  # noqa: E402

from hymac.pages.figures import fit_layout, legend_below  # noqa: E402
from hymac.analysis.two_input import peak  # noqa: E402
from hymac.report.exact_series import exact_series, peak_point  # noqa: E402
from hymac.simulation.two_input_peaks import recorded_at  # noqa: E402
from hymac.report.figure_cache import encode_png  # noqa: E402
from hymac.report.figure_canvas import CachingCanvas  # noqa: E402

__all__ = ["mechanism_positions", "output_path", "input_motions", "torques_and_powers",
           "simulation", "animation", "animation_frames", "write_gif", "save",
           "MAX_FRAMES"]

#: Most frames an animation may have.
MAX_FRAMES = 400
#: zlib level of the PNGs (that of the slider-crank's report figures).
PNG_COMPRESS_LEVEL = 3
#: Frames (spread over the cycle) whose colours make an animation's GIF palette.
GIF_PALETTE_FRAMES = 5

_LINK = dict(lw=2.2, solid_capstyle="round")
_COL = {"crank1": "#1f77b4", "crank2": "#d62728", "coupler1": "#2ca02c",
        "coupler2": "#9467bd", "rod": "#8c564b"}


def _subplots(nrows: int = 1, ncols: int = 1, **kwargs):
    """``_subplots(nrows, ncols, **kwargs)`` without pyplot: a Figure on an Agg canvas
    that keeps the layout and glyphs of the text it drew
    (:class:`~hymac.report.figure_canvas.CachingCanvas`, matplotlib's pixels), so that
    the tick labels, titles and legends of the next figure, or the next frame, are not
    laid out and rasterised again."""
    fig_kw = {k: kwargs.pop(k) for k in ("figsize",) if k in kwargs}
    fig = Figure(**fig_kw)
    CachingCanvas(fig)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def _close(fig) -> None:
    """Let ``fig`` go (pyplot's, if a caller made it there)."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)


def _points(m, idx):
    s = m.linkage.state(m.motion.q1[idx], m.motion.q2[idx])
    return {k: v[0] for k, v in s.points.items()}


def _segments(pts):
    seg = [("crank1", "A", "C"), ("crank2", "B", "D"), ("coupler1", "C", "E"),
           ("coupler2", "D", "E")]
    if not np.allclose(pts["P"], pts["E"]):
        seg += [("coupler1", "E", "P"), ("coupler1", "C", "P")]
    if "G" in pts:
        seg.append(("rod", "P", "G"))
    return seg


def _draw(ax, pts, alpha=1.0, label=False):
    arts = []
    for name, a, b in _segments(pts):
        (ln,) = ax.plot([pts[a][0] * 1e3, pts[b][0] * 1e3], [pts[a][1] * 1e3, pts[b][1] * 1e3],
                        color=_COL[name], alpha=alpha, **_LINK,
                        label=name if label and (a, b) in (("A", "C"), ("B", "D"), ("C", "E"),
                                                           ("D", "E"), ("P", "G")) else None)
        arts.append(ln)
    joints = np.array([pts[k] for k in ("C", "D", "E") + (("P",) if "P" in pts else ())]) * 1e3
    (j,) = ax.plot(joints[:, 0], joints[:, 1], "o", ms=4, mfc="white", mec="k", alpha=alpha)
    arts.append(j)
    if "G" in pts:
        g = pts["G"] * 1e3
        (r,) = ax.plot([g[0] - 25, g[0] + 25, g[0] + 25, g[0] - 25, g[0] - 25],
                       [g[1] + 12, g[1] + 12, g[1] - 12, g[1] - 12, g[1] + 12], color="k",
                       alpha=alpha, lw=1.2)
        arts.append(r)
    return arts


def _frame(ax, m):
    pts = _points(m, np.arange(len(m.t)))
    allx = np.concatenate([v[0] for v in pts.values()]) * 1e3
    ally = np.concatenate([v[1] for v in pts.values()]) * 1e3
    pad = 0.08 * max(np.ptp(allx), np.ptp(ally))
    ax.set_xlim(allx.min() - pad - 25, allx.max() + pad + 25)
    ax.set_ylim(ally.min() - pad - 15, ally.max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    for k in ("A", "B"):
        ax.plot(pts[k][0][0] * 1e3, pts[k][1][0] * 1e3, "^", color="k", ms=9)
    if "G" in pts:
        gx = pts["G"][0][0] * 1e3
        ax.axvline(gx - 27, color="0.6", lw=0.8)
        ax.axvline(gx + 27, color="0.6", lw=0.8)
    out = "G" if "G" in pts else "P"
    ax.plot(pts[out][0] * 1e3, pts[out][1] * 1e3, color="k", lw=0.8, ls=":",
            label="output path")
    return pts


def mechanism_positions(m, positions: int = 8):
    """The linkage drawn at ``positions`` instants spread over the cycle (lighter = earlier),
    with the output point's path."""
    fig, ax = _subplots(figsize=(7, 6))
    _frame(ax, m)
    n = len(m.t)
    idx = np.linspace(0, n, positions, endpoint=False).astype(int)
    anchors, joints = [], []
    for k, i in enumerate(idx):
        pts = _points(m, i)
        _draw(ax, pts, alpha=0.25 + 0.75 * (k + 1) / positions, label=(k == positions - 1))
        slider = "G" in pts
        anchors.append((pts["G"] if slider else pts["P"]) * 1e3)
        joints += [pts[j] * 1e3 for j in _JOINTS if j in pts]
    _time_labels(ax, np.array(anchors), [f"{m.t[i] * 1e3:.0f} ms" for i in idx], slider,
                 np.array(joints))
    fig.suptitle(f"{m.name}: the mechanism at {positions} instants of the cycle")
    legend_below(fig, ax, fontsize=7)
    fit_layout(fig)
    return fig


#: Vertical distance between two time labels, as a share of the drawing's height (7 pt
#: text is ~2 % of it in the 7 x 6 in figure).
_LABEL_GAP = 0.035


def _spread(y, gap):
    """``y`` moved apart to at least ``gap`` between neighbours, the order kept and the
    group centred where it was (one column of labels)."""
    order = np.argsort(-y)
    out = np.array(y, float)[order]
    for k in range(1, len(out)):
        out[k] = min(out[k], out[k - 1] - gap)
    out += np.mean(np.asarray(y)[order]) - np.mean(out)
    res = np.empty_like(out)
    res[order] = out
    return res


#: The joints :func:`_draw` marks with a circle (and the ground pivots A, B): a time label
#: is kept off them (:func:`_clear_of`).
_JOINTS = ("A", "B", "C", "D", "E", "P")
#: A 7 pt label's box in points, per character and its height, rounded up (DejaVu Sans'
#: digits and "ms" are 0.55-0.9 em wide), and a joint marker's radius with its edge (ms=4).
_CHAR_PT, _LABEL_H_PT, _MARKER_PT = 4.8, 8.5, 3.0


def _clear_of(ax, xs, ys, anchors, texts, joints):
    """The label positions ``xs, ys`` (left end, centre height) moved where a label's box
    would cover a joint marker of ``joints`` or a label placed before it: to the first free
    one of below, above, left of its point and past the markers (in the axes' scale of
    points per mm, after its aspect; the figure's layout changes it by a few per cent).
    Returns the new ``xs, ys``."""
    ax.apply_aspect()
    bb = ax.get_window_extent()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    # points per mm (72 pt an inch; the window extent is in pixels)
    k = min(bb.width / (x1 - x0), bb.height / (y1 - y0)) * 72.0 / ax.figure.dpi
    r, h = _MARKER_PT / k, _LABEL_H_PT / k
    placed = []

    def free(x, y, w):
        if not (x0 <= x and x + w <= x1 and y0 <= y - h / 2 and y + h / 2 <= y1):
            return False
        hit = ((joints[:, 0] > x - r) & (joints[:, 0] < x + w + r)
               & (np.abs(joints[:, 1] - y) < h / 2 + r))
        return not hit.any() and not any(x < bx + bw and bx < x + w and abs(y - by) < h
                                         for bx, by, bw in placed)

    xs, ys = np.array(xs, float), np.array(ys, float)
    for n, ((ax_, ay), text) in enumerate(zip(anchors, texts)):
        w = len(text) * _CHAR_PT / k
        x, y = xs[n], ys[n]
        if not free(x, y, w):
            # below or above it first (a label beside another instant's marker reads as
            # that one's), then left of its point, then past the markers in its way
            near = joints[np.abs(joints[:, 1] - y) < h / 2 + r]
            beyond = [j[0] + r * 1.5 for j in near if j[0] >= x - r]
            tries = [(x, y + dy * h) for dy in (-1.2, 1.2, -2.4, 2.4)]
            tries += [(ax_ - 3 * r - w, ay)] + [(b, y) for b in sorted(beyond)]
            x, y = next(((tx, ty) for tx, ty in tries if free(tx, ty, w)), (x, y))
        xs[n], ys[n] = x, y
        placed.append((x, y, w))
    return xs, ys


def _time_labels(ax, anchors, texts, slider: bool, joints=None):
    """Label the output point of each drawn instant with its time: labels that would run
    into one another (a ram moving on one vertical line, instants at one position in a
    dwell) are set apart in a column, a thin line leading to their point; a slider's labels
    go right of its guide; a label that would cover a joint marker of ``joints`` [mm] (or
    an earlier label) is moved off it (:func:`_clear_of`)."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    gap, width = _LABEL_GAP * (y1 - y0), 0.12 * (x1 - x0)
    ys = anchors[:, 1].copy()
    if slider:
        xs = np.full(len(anchors), anchors[:, 0].max() + 35.0)     # block +-25, guide +-27
        ys = _spread(ys, gap)
    else:
        xs = anchors[:, 0] + 0.015 * (x1 - x0)
        # clusters of labels closer than a label's width along x are spread as one column
        done = np.zeros(len(anchors), bool)
        for i in np.argsort(anchors[:, 0]):
            if done[i]:
                continue
            group = np.flatnonzero(~done & (np.abs(anchors[:, 0] - anchors[i, 0]) < width))
            done[group] = True
            ys[group] = _spread(anchors[group, 1], gap)
    spread = np.abs(ys - anchors[:, 1]) > 1e-9
    if joints is not None and len(joints):
        xs, ys = _clear_of(ax, xs, ys, anchors, texts, joints)
    for (ax_, ay), x, y, text, was in zip(anchors, xs, ys, texts, spread):
        moved = was or abs(y - ay) > 1e-9 or slider or \
            abs(x - ax_ - 0.015 * (x1 - x0)) > 1e-9
        ax.annotate(text, (ax_, ay), xytext=(x, y), textcoords="data", fontsize=7,
                    va="center", arrowprops=dict(arrowstyle="-", lw=0.5, color="0.45",
                                                 shrinkA=1, shrinkB=2) if moved else None)


def output_path(m):
    """The coupler point's path (and the ram's travel) over the cycle, coloured by time."""
    # the time's colour bar under the path, in the same grid (its ticks and label below it)
    fig, grid = _subplots(2, 2, figsize=(10, 4.6), gridspec_kw={"height_ratios": (16, 1)})
    axes, cax = grid[0], grid[1, 0]
    grid[1, 1].set_visible(False)
    pts = _points(m, np.arange(len(m.t)))
    P = pts["P"] * 1e3
    sc = axes[0].scatter(P[0], P[1], c=m.t * 1e3, s=6, cmap="viridis")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[0].set_xlabel("x [mm]")
    axes[0].set_ylabel("y [mm]")
    at_e = bool(np.allclose(pts["P"], pts["E"]))
    rod = " (the rod's upper pin)" if "G" in pts else ""
    axes[0].set_title(f"path of the joint E{rod}" if at_e else
                      f"path of the coupler point P{rod}")
    fig.colorbar(sc, cax=cax, orientation="horizontal", label="t [ms]")
    axes[1].plot(m.t * 1e3, m.x * 1e3, "k")
    axes[1].set_xlabel("t [ms]")
    if getattr(m, "path", None) is not None:       # path mode: the designed path, s(t)
        X = m.path.at(np.linspace(0.0, m.path.length, 400)) * 1e3
        axes[0].plot(X[0], X[1], color="0.3", lw=0.8, ls="--", zorder=3, label="designed path")
        if len(m.path.points) <= 100:                      # the given points, if legible
            axes[0].plot(m.path.points[:, 0] * 1e3, m.path.points[:, 1] * 1e3, "+",
                         color="0.3", ms=5, zorder=3)
        legend_below(fig, axes[0], fontsize=7)
        axes[1].set_ylabel("position along the path s [mm]")
        axes[1].set_title("timing along the path")
    else:
        axes[1].set_ylabel("output u [mm]")
        axes[1].set_title("designed output motion")
    fit_layout(fig)
    return fig


def servo_crank_series(m, quantity: str):
    """``(t, y, n)`` of the servo crank's ``"speed"`` or ``"acceleration"`` as the inputs
    figure draws it: the hybrid servo's curve of :func:`drive_series` (the samples with the
    motion's extremes and jumps inserted) over its reduction ``n`` (the servo's speed is
    ``n w2``, :func:`hymac.analysis.two_input._requirement`; ``n`` from the analysis'
    chain, None where the figures are the samples' and the curve is ``w2``, ``a2``).
    [s, rad/s or rad/s^2, -]"""
    chain = getattr(m, "chain", None)
    if chain is None:
        return m.t, (m.motion.w2 if quantity == "speed" else m.motion.a2), None
    n = float(chain.drives[("hybrid", "servo")][0])
    t, y = drive_series(m, "hybrid", "servo", quantity)
    return t, y / n, n


def input_motions(m):
    """Crank angles and speeds: the constant-speed crank and the servo crank; the servo
    crank's speed and acceleration with the motion's extremes and jumps in them, and the
    peaks the table prints marked (:func:`servo_crank_series`)."""
    fig, axes = _subplots(3, 1, figsize=(7, 7), sharex=True)
    t = m.t * 1e3
    mo = m.motion
    # one colour a crank in every panel: the legend names the cranks once
    axes[0].plot(t, np.degrees(mo.q1 - mo.q1[0]), label="constant-speed crank: q1 - q1(0), q1'")
    axes[0].plot(t, np.degrees(mo.q2), label="servo crank: q2, q2', q2''", color="#d62728")
    axes[0].set_ylabel("angle [deg]")
    axes[1].plot(t, mo.w1)
    span = (m.t[0] * 1e3, (m.t[0] + m.period) * 1e3)
    every = []
    for ax, q in ((axes[1], "speed"), (axes[2], "acceleration")):
        ts, y, n = servo_crank_series(m, q)
        ax.plot(ts * 1e3, y, color="#d62728")
        if q == "speed":
            n_speed = n
        if n is not None and q == "speed":       # the table prints the servo's peak speed
            r = m.hybrid["servo"]
            pk = peak_point(r.t, r.range(q), _jumps_of(r, q))
            if pk is not None:
                lo = min(float(np.min(y)), float(np.min(mo.w1)))
                hi = max(float(np.max(y)), float(np.max(mo.w1)))
                _mark_peaks(ax, [(pk, n, "#d62728")], span, (lo, hi))
                every.append(pk)
    if every:                  # the label is the crank's: the table's motor figure over n
        kinds = {pk.obtained for pk in every}
        axes[-1].plot([], [], "x" if kinds == {"sampled"} else "o", color="0.3", mec="white",
                      ms=6.5, label=f"the servo's peak speed (the table's) over its reduction "
                                    f"n2 = {n_speed:.4g}, value labelled"
                                    + (" ± bound" if "bounded" in kinds else ""))
    axes[1].set_ylabel("crank speed [rad/s]")
    axes[2].set_ylabel("servo crank acc. [rad/s^2]")
    axes[2].set_xlabel("t [ms]")
    fig.suptitle(f"{m.name}: input motions")
    legend_below(fig, axes)
    fit_layout(fig)
    return fig


def power_unit(peak_W: float) -> tuple[float, str]:
    """``(scale, unit)`` that shows powers of magnitude up to ``peak_W`` with one to three
    digits before the point: kW from 1 kW, W from 1 W, mW below. [W per unit]"""
    peak_W = abs(float(peak_W))
    if peak_W >= 1e3:
        return 1e3, "kW"
    return (1.0, "W") if peak_W >= 1.0 or peak_W == 0.0 else (1e-3, "mW")


#: The drives of the torques figure: ``(arrangement, role, colour, line style, legend
#: label, labelled)``; ``labelled``: the comparison table prints the drive's peaks (the
#: hybrid's servo, which is also the two servos' servo 2, and servo 1), so the figure marks
#: and labels them.
_DRIVE_CURVES = (
    ("hybrid", "servo", "#d62728", "-", "servo (crank 2)", True),
    ("hybrid", "constant_speed_motor", "#1f77b4", "-", "constant-speed motor (crank 1)", False),
    ("two_servo", "servo_1", "#1f77b4", ":",
     "two servos: servo 1 (same as the motor: no acceleration)", True),
)
#: The font size of a peak's label [pt], and its background.
_PEAK_FONT = 7.5
_LABEL_BOX = dict(boxstyle="square,pad=0.12", fc="white", ec="none", alpha=0.75)


def _peak_text(pk, k: float) -> str:
    """The label of a peak in the axes' unit (``k`` SI units a unit): the table's four
    significant digits; a bounded peak with its bound, a sampled one said so: with what it
    was taken at where that is a closed-loop run's every step or current-loop sample
    (:func:`hymac.simulation.two_input_peaks.recorded_at`, the words of its
    ``sampling`` in summary.json)."""
    text = f"{pk.value / k:.4g}"
    if pk.obtained == "bounded" and pk.bound is not None:
        text += f" ± {pk.bound / k:.2g}"
    elif pk.obtained == "sampled":
        text += f" ({recorded_at(pk.sampling) or 'sampled'})"
    return text


def _mark_peaks(ax, marks, xspan, yspan):
    """Mark and label each peak of ``marks`` (``(PeakPoint, scale, colour)``) on ``ax``
    (``xspan``, ``yspan``: the drawn data's ranges [ms, axis unit]): a filled circle at the
    peak (at a knot: its side's limit), an open circle at a jump's other limit, an error
    bar for a bounded peak, a cross for a sampled one; the value beside it on the peak's
    outer side (above a maximum, below a minimum), to the left near the right end of the
    time axis, labels that would meet set apart vertically.  One artist a kind of marker
    (the figure is drawn for every motion: each artist costs its draw)."""
    if not marks:
        return
    groups = {"filled": ([], [], []), "open": ([], [], []), "sampled": ([], [], [])}
    placed = []                                   # (x share, y) of the labels so far
    height = (yspan[1] - yspan[0]) or 1.0
    width = (xspan[1] - xspan[0]) or 1.0
    for pk, k, colour in marks:
        x, y = pk.time * 1e3, pk.value / k
        kind = "sampled" if pk.obtained == "sampled" else "filled"
        for g, v in zip(groups[kind], (x, y, colour)):
            g.append(v)
        if pk.obtained == "bounded" and pk.bound:
            ax.errorbar([x], [y], yerr=[pk.bound / k], color=colour, capsize=3, lw=1,
                        zorder=5)
        if pk.other is not None:
            for g, v in zip(groups["open"], (pk.other_time * 1e3, pk.other / k, colour)):
                g.append(v)
        share = (x - xspan[0]) / width
        before = share > 0.8                      # near the right end: the label ends there
        up = pk.end == "max"                      # the label on the outer side of a peak
        dy = 4.0 if up else -4.0
        for sx, sy in placed:                     # a label ~0.2 of the width, one line high
            if abs(sx - share) < 0.22 and abs(sy - y) < 0.09 * height:
                dy += 10.0 if up else -10.0
        placed.append((share, y))
        ax.text(x, y, _peak_text(pk, k), fontsize=_PEAK_FONT, color=colour, zorder=6,
                ha="right" if before else "left", va="bottom" if up else "top",
                bbox=_LABEL_BOX,                  # legible over a curve it crosses
                transform=offset_copy(ax.transData, fig=ax.figure, x=-5 if before else 5,
                                      y=dy, units="points"))
    styles = {"filled": dict(marker="o", mec="white", mew=0.8, ms=6.5),
              "open": dict(marker="o", mfc="white", mew=1.2, ms=6.0),
              "sampled": dict(marker="x", mew=1.6, ms=7.0)}
    for kind, (xs, ys, cs) in groups.items():
        for colour in dict.fromkeys(cs):          # one line of markers a colour (a scatter
            at = [i for i, c in enumerate(cs) if c == colour]        # costs twice as much)
            ax.plot([xs[i] for i in at], [ys[i] for i in at], ls="none", zorder=5,
                    **dict(styles[kind], color=colour))


def drive_series(m, arrangement: str, role: str, quantity: str):
    """``(t, y)`` of a drive's ``quantity`` as the torques figure draws it: the samples
    with the motion's extremes and the one-sided limits of its jumps inserted
    (:func:`hymac.report.exact_series.exact_series`). [s, SI unit]"""
    r = getattr(m, arrangement)[role]
    return exact_series(r.t, getattr(r, quantity), r.range(quantity),
                        _jumps_of(r, quantity), closed=m.follows_design)


def _jumps_of(r, quantity: str):
    return [j for j in r.jumps if f" {quantity} (" in j.quantity]


def torques_and_powers(m):
    """Motor torques, powers and speeds: hybrid (constant-speed motor, servo) and two
    servos.  Each curve is the samples with the motion's exact points inserted
    (:func:`drive_series`), so it reaches the peaks the comparison table prints; those
    peaks are marked and labelled (:func:`_mark_peaks`)."""
    fig, axes = _subplots(3, 1, figsize=(7, 8.4), sharex=True)
    drives = {(a, role): getattr(m, a)[role] for a, role, *_ in _DRIVE_CURVES}
    k, unit = power_unit(max(abs(peak(r, "power")) for r in drives.values()))
    scales = {"torque": (1.0, "motor torque [N m]"), "power": (k, f"power [{unit}]"),
              "speed": (1.0, "motor speed [rad/s]")}
    span = (m.t[0] * 1e3, (m.t[0] + m.period) * 1e3)
    every = []
    for ax, q in zip(axes, ("torque", "power", "speed")):
        kq, ylabel = scales[q]
        marks, ylo, yhi = [], np.inf, -np.inf
        for a, role, colour, ls, label, labelled in _DRIVE_CURVES:
            t, y = drive_series(m, a, role, q)
            ax.plot(t * 1e3, y / kq, color=colour, ls=ls, label=label)
            ylo, yhi = min(ylo, float(np.min(y)) / kq), max(yhi, float(np.max(y)) / kq)
            r = drives[(a, role)]
            pk = peak_point(r.t, r.range(q), _jumps_of(r, q))
            if labelled and pk is not None:
                marks.append((pk, kq, colour))
            if q == "power" and role == "constant_speed_motor" and m.follows_design:
                # a cycle that does not repeat has no mean duty
                # the verdict's mean: a velocity jump's impulse work included
                ax.axhline(m.flywheel["mean_power_W"] / k, color=colour, ls="--", lw=1,
                           label="its mean (what it supplies with the flywheel"
                           + (", the jump's impulse included)"
                              if getattr(m, "velocity_jumps", ()) else ")"))
        _mark_peaks(ax, marks, span, (ylo, yhi))
        every += [pk for pk, *_ in marks]
        ax.margins(y=0.12)
        ax.set_ylabel(ylabel)
    _peak_legend(axes[-1], every)
    axes[-1].set_xlabel("t [ms]")
    c = m.comparison()
    h_inst = c["hybrid"]["total"]["installed_peak_power_W"]
    s_inst = c["two_servo"]["total"]["installed_peak_power_W"]
    kt, ut = power_unit(s_inst)
    fig.suptitle(f"{m.name}: installed servo peak power: hybrid {h_inst / kt:.3g} {ut}, two "
                 f"servos {s_inst / kt:.3g} {ut}\n(servo 1 "
                 f"{c['two_servo']['servo_1']['peak_power_W'] / kt:.3g} {ut} + servo 2 "
                 f"{c['two_servo']['servo_2']['peak_power_W'] / kt:.3g} {ut})", fontsize=10)
    legend_below(fig, axes, fontsize=8)        # the entries of all axes, each once
    fit_layout(fig)
    return fig


def _ac_rotor_note(m) -> str:
    """What the inverse analysis' servo torque holds of the ac run's servo rotor: none (the
    planar machines), or the rig's dc servo's (the differential: its ac run replaces it by
    the catalogue motor's, :mod:`hymac.simulation.two_input_ac_differential`)."""
    if hasattr(m.linkage, "k2") and hasattr(m.linkage, "linkage"):
        return "; with the rig's dc servo rotor)"
    return "; without the catalogue motor's rotor)"


def _peak_legend(ax, peaks):
    """Legend entries of the peak markers of ``peaks`` (invisible artists on ``ax``)."""
    if any(pk.obtained != "sampled" for pk in peaks):
        ax.plot([], [], "o", color="0.3", mec="white", ms=6.5,
                label="the table's peak, value labelled" +
                ("; at a knot its side's limit (open: the other side's)"
                 if any(pk.other is not None for pk in peaks) else ""))
    if any(pk.obtained == "bounded" for pk in peaks):
        ax.plot([], [], "o", color="0.3", mec="white", ms=6.5,
                label="value ± bound: a peak inside a passage fit's core, the motion's to "
                      "within the fit's estimated error")
    if any(pk.obtained == "sampled" for pk in peaks):
        ax.plot([], [], "x", color="0.3", ms=7, mew=1.6,
                label="a sampled peak (no exact extreme: unbounded)")


def simulation(m, sim):
    """Closed loop, every panel over the last crank turn at every step (the span of the
    printed peaks, :class:`~hymac.simulation.two_input_peaks.TurnPeaks`; the last cycle's
    samples where the run has none): output against the design at the same crank
    phase, the constant-speed crank's speed, the servo torque against the inverse analysis;
    for the dc model also both armatures' currents and voltages, for the ac model the PMSM's
    dq current (and its command) and voltages and the induction motor's stator current."""
    dc = sim.electrical is not None
    fig, axes = _subplots(5 if dc else 3, 1, figsize=(7, 11 if dc else 7.5), sharex=True)
    # every panel on one time axis: the last crank turn at every step, its extremes
    # inserted, where the run took them (hymac.simulation.two_input_peaks: the span the
    # printed figures are taken over), else the cycle's samples
    pk = getattr(sim, "peaks", None)
    ser = pk.series if pk is not None else {"t": sim.t, "q1": sim.q1, "u": sim.u,
                                            "u_design": sim.u_design, "w1": sim.w1,
                                            "T2": sim.servo_torque, **(sim.electrical or {})}
    # the time axis from the turn's start, as the power-flow figure's (the ac energy
    # balance's span); the cycle's start where the run has no turn (an ac run's crank
    # slips ahead of the design period: from the cycle's start the turn began at < 0)
    t0 = float(sim.t[0]) if pk is None else float(pk.start)
    ts = (ser["t"] - t0) * 1e3
    axes[0].plot(ts, ser["u"] * 1e3, label="output simulated")
    axes[0].plot(ts, ser["u_design"] * 1e3, "k--", lw=1,
                 label="output designed (at the crank phase)")
    axes[0].set_ylabel("output [mm]")
    axes[1].plot(ts, ser["w1"], color="#1f77b4")
    # the y labels in two lines: in one, taller than a panel, they ran into each other
    axes[1].set_ylabel("crank speed\n[rad/s]")
    axes[1].set_title(f"constant-speed crank: speed fluctuation "
                      f"{100 * sim.speed_fluctuation:.3g} %", fontsize=9)
    axes[2].plot(ts, ser["T2"], color="#d62728", label="servo torque simulated")
    # the inverse analysis' torque at the simulated crank phase, as the designed output
    # (the run's crank speed is not the design's: an induction motor's slip, the droop)
    two_pi = 2.0 * np.pi
    axes[2].plot(ts, np.interp(np.mod(ser["q1"] - m.motion.q1[0], two_pi),
                              m.motion.q1 - m.motion.q1[0], m.hybrid["servo"].torque,
                              period=two_pi),
                 "k--", lw=1, label="servo torque, inverse analysis (at the crank phase"
                 + (_ac_rotor_note(m) if sim.model == "ac" else ")"))
    axes[2].set_ylabel("servo torque\n[N m]")
    ig = getattr(sim, "integrals", None)
    if ig is not None:          # the printed RMS (hymac.simulation.two_input_integrals)
        at = recorded_at(pk.servo_torque.peak.sampling) or "every step"
        axes[2].set_title(f"RMS {ig.servo.torque_rms:.4g} N m (crank turn {ig.turn} at "
                          f"{at}, +- {ig.servo.torque_rms_bound:.2g})", fontsize=9)
    if pk is not None:          # the printed peak, marked and labelled
        from hymac.report.exact_series import PeakPoint
        e = pk.servo_torque.peak
        mark = PeakPoint(e.time - t0, e.value, e.obtained,
                         end="max" if e is pk.servo_torque.max else "min",
                         sampling=e.sampling)
        lo, hi = float(np.min(ser["T2"])), float(np.max(ser["T2"]))
        _mark_peaks(axes[2], [(mark, 1.0, "#d62728")], (float(ts[0]), float(ts[-1])), (lo, hi))
    # the electrical panels: the same turn's where the series hold them, else the cycle's
    # samples (drawn where they fall in the turn)
    turn = dc and all(k in ser for k in sim.electrical)
    el, te = (ser, ts) if turn else (sim.electrical, (sim.t - t0) * 1e3)
    if dc and sim.model == "ac":
        # the command under the current, thin: at every current-loop sample its ripple (the
        # velocity feed-forward held over the position clock) would hide the current
        axes[3].plot(te, el["iq_command"], ":", color="0.35", lw=0.8, label="i_q command",
                     zorder=1.9)
        axes[3].plot(te, el["iq"], color="#d62728", label="servo i_q (peak)")
        axes[3].plot(te, el["stator_current1"], color="#1f77b4", label="induction stator (RMS)")
        axes[3].set_ylabel("current [A]")
        axes[4].plot(te, el["vq"], color="#d62728", label="servo v_q (peak)")
        axes[4].plot(te, el["vd"], color="#ff7f0e", label="servo v_d (peak)")
        axes[4].set_ylabel("voltage [V]")
    elif dc:
        axes[3].plot(te, el["current2"], color="#d62728", label="servo armature current")
        axes[3].plot(te, el["current1"], color="#1f77b4", label="constant-speed motor armature current")
        axes[3].set_ylabel("current [A]")
        axes[4].plot(te, el["voltage2"], color="#d62728", label="servo amplifier voltage")
        axes[4].plot(te, el["voltage1"], color="#1f77b4", label="constant-speed motor voltage")
        axes[4].set_ylabel("voltage [V]")
    axes[0].set_xlim(float(ts[0]), float(ts[-1]))      # shared: the span of the top panels
    at = None if pk is None else recorded_at(pk.servo_torque.peak.sampling) or "every step"
    span = (None if pk is None else
            f"crank turn {pk.turn} at {at} ({(pk.end - pk.start) * 1e3:.1f} ms)")
    # the label in lines that fit the figure's width (in one, the ideal run's ran off it)
    if pk is None:
        axes[-1].set_xlabel("t from the last cycle's start [ms]\n(every panel: the cycle's "
                            "samples)")
    else:
        axes[-1].set_xlabel("t from the last crank turn's start [ms]\n(every panel: " + span
                            + ",\nthe span of the printed peaks; the printed peak marked"
                            + (")" if turn or not dc else
                               ";\ncurrents and voltages: the cycle's samples)"))
    model = {"ac": "PMSM cascade + induction motor", "dc": "dc motors"}.get(sim.model,
                                                                           "torque sources")
    fig.suptitle(f"{m.name}: closed loop ({model}), output error "
                 f"{sim.tracking_error * 1e3:.3g} mm")
    # a row for each axes, unless the ac model's three entries a row outgrow the width
    legend_below(fig, axes, rows_by_axes=sim.model != "ac")
    fit_layout(fig)
    return fig


def _animation_scene(m, frames: int):
    """The animation's figure: the static drawing (:func:`_frame`), the moving links of
    the first instant and the title; ``(fig, ax, moving, title, update)`` where
    ``update(k)`` moves the links to the ``k``-th of ``frames`` instants spread over the
    cycle and sets the title (the links' segments are the same at every instant: only
    their data change)."""
    fig, ax = _subplots(figsize=(5.5, 5))
    _frame(ax, m)
    idx = np.linspace(0, len(m.t), frames, endpoint=False).astype(int)
    title = ax.set_title("")
    moving = _draw(ax, _points(m, idx[0]))

    def update(k):
        for art, xy in zip(moving, _artist_data(_points(m, idx[k])), strict=True):
            art.set_data(*xy)
        title.set_text(f"{m.name}   t = {m.t[idx[k]] * 1e3:5.0f} ms   "
                       f"u = {m.x[idx[k]] * 1e3:6.1f} mm")
    return fig, ax, moving, title, update


def _artist_data(pts):
    """The ``(x, y)`` data [mm] of each artist :func:`_draw` makes for ``pts``, in its
    order (the segments, the joints, the slider's block)."""
    out = [([pts[a][0] * 1e3, pts[b][0] * 1e3], [pts[a][1] * 1e3, pts[b][1] * 1e3])
           for _name, a, b in _segments(pts)]
    joints = np.array([pts[k] for k in ("C", "D", "E") + (("P",) if "P" in pts else ())]) * 1e3
    out.append((joints[:, 0], joints[:, 1]))
    if "G" in pts:
        g = pts["G"] * 1e3
        out.append(([g[0] - 25, g[0] + 25, g[0] + 25, g[0] - 25, g[0] - 25],
                    [g[1] + 12, g[1] + 12, g[1] - 12, g[1] - 12, g[1] + 12]))
    return out


def _rgba(fig) -> np.ndarray:
    """A copy of the figure's Agg canvas pixels, ``(height, width, 4)`` uint8."""
    return np.array(fig.canvas.buffer_rgba(), copy=True)


def animation_frames(m, frames: int = 60, blit: bool = True) -> list[np.ndarray]:
    """The animation's frames as RGBA pixel arrays (the figure at its own dpi).

    ``blit=True`` (the default) draws the static part of the figure once (axes, ticks,
    labels, the ground pivots, the slider's guide, the output path) and for each frame
    restores those pixels and draws over them only what matplotlib draws after the first
    moving artist (the links, joints and slider block, then the spines and the title,
    later by z-order): the same drawing operations in the same order as a full draw, so
    the same pixels (a test compares every frame with ``blit=False``, which draws the
    whole figure for each frame as ``FuncAnimation`` did)."""
    frames = int(max(2, min(frames, MAX_FRAMES)))
    fig, ax, moving, title, update = _animation_scene(m, frames)
    canvas = fig.canvas
    out = []
    try:
        if not blit:
            for k in range(frames):
                update(k)
                canvas.draw()
                out.append(_rgba(fig))
            return out
        # what Axes.draw draws after the first moving artist (a stable sort by z-order,
        # as matplotlib's) is drawn on every frame; everything before it, once
        children = sorted(ax.get_children(), key=lambda a: a.get_zorder())
        first = min(children.index(a) for a in moving)
        front = [a for a in children[first:] if a.get_visible() and not a.get_animated()]
        above = fig.get_children()[fig.get_children().index(ax) + 1:]
        if any(a.get_visible() for a in above):
            raise RuntimeError("the animation's figure has artists drawn after its axes")
        for a in front:
            a.set_animated(True)
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        renderer = canvas.get_renderer()
        for k in range(frames):
            update(k)
            canvas.restore_region(background)
            for a in front:
                a.draw(renderer)
            out.append(_rgba(fig))
        return out
    finally:
        _close(fig)


def write_gif(frames, path: Path, fps: int) -> Path:
    """Write the RGBA ``frames`` (opaque, of one size) as a looping GIF at ``fps`` frames
    a second, all frames in one palette of 256 colours.

    The palette is Pillow's median cut of a few frames spread over the cycle
    (:data:`GIF_PALETTE_FRAMES`); every colour of every frame is then shown as its
    nearest palette colour (Euclidean in RGB), at once for each distinct colour.  The
    frames of a drawing of a few line colours antialiased on white have ~1,000 colours
    each, ~5,000 together.  matplotlib's ``PillowWriter``, which wrote this module's
    GIFs before, had Pillow cut a palette of each frame on its own (~50 ms a frame of
    550 x 500 pixels); the error of the two against the drawn frames is alike (a test,
    bundled seven-link press and five-bar: the mean error of a channel within 20 % of
    ``PillowWriter``'s, ~0.02-0.03 of 255 levels, the largest not above it)."""
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    stack = np.ascontiguousarray(frames, dtype=np.uint8)
    if stack.ndim != 4 or stack.shape[-1] != 4 or not (stack[..., 3] == 255).all():
        raise ValueError("write_gif needs opaque RGBA frames of one size")
    n, height, width = stack.shape[:3]
    # each pixel's colour as one 24-bit number r | g << 8 | b << 16 (the four bytes read
    # as one little-endian uint32, the alpha byte, 255 everywhere, cleared)
    code = stack.view("<u4")[..., 0] & np.uint32(0xFFFFFF)
    present = np.zeros(1 << 24, bool)
    present[code.ravel()] = True
    colours = np.flatnonzero(present)
    rgb = np.stack([colours & 255, (colours >> 8) & 255, colours >> 16], 1).astype(np.int32)
    if len(colours) <= 256:                               # every colour exactly
        palette, nearest = rgb, np.arange(len(colours))
    else:
        sample = stack[::max(1, -(-n // GIF_PALETTE_FRAMES)), ..., :3]
        cut = Image.fromarray(np.ascontiguousarray(sample.reshape(-1, width, 3)), "RGB")
        cut = cut.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        palette = np.array(cut.getpalette()[:768], np.int32).reshape(-1, 3)
        nearest = np.empty(len(colours), np.intp)
        for i in range(0, len(colours), 4096):             # 4096 x 256 distances a block
            d = ((rgb[i:i + 4096, None, :] - palette[None, :, :]) ** 2).sum(-1)
            nearest[i:i + 4096] = d.argmin(1)
    lut = np.zeros(1 << 24, np.uint8)
    lut[colours] = nearest
    flat = palette.astype(np.uint8).ravel().tobytes()
    images = []
    for c in code:
        im = Image.fromarray(lut[c], "P")
        im.putpalette(flat)
        images.append(im)
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=int(1000 / fps), loop=0)
    return path


def animation(m, path: Path, frames: int = 60, fps: int = 15) -> Path:
    """A GIF of the mechanism over one cycle (``frames`` <= :data:`MAX_FRAMES`): the
    frames of :func:`animation_frames`, written by :func:`write_gif`."""
    return write_gif(animation_frames(m, frames), path, fps)


def save(fig, path: Path) -> Path:
    """Write ``fig`` as PNG and close it.  A figure on its own Agg canvas, saved at its own
    resolution and colours (matplotlib's default ``savefig`` settings), is drawn once and
    its pixels encoded by :func:`hymac.report.figure_cache.encode_png` (lossless: the
    pixels ``savefig`` would write, a test compares them; ~2x as fast as Pillow's
    encoder); otherwise ``savefig`` writes it."""
    path = Path(path).with_suffix(".png")
    path.parent.mkdir(parents=True, exist_ok=True)
    rc = matplotlib.rcParams
    if (isinstance(fig.canvas, CachingCanvas) and rc["savefig.dpi"] in ("figure", fig.dpi)
            and rc["savefig.facecolor"] == "auto" and rc["savefig.edgecolor"] == "auto"
            and not rc["savefig.transparent"] and rc["savefig.bbox"] is None):
        fig.canvas.draw()
        path.write_bytes(encode_png(fig.canvas.buffer_rgba(), fig.dpi, level=PNG_COMPRESS_LEVEL))
    else:
        fig.savefig(path)
    _close(fig)
    return path
