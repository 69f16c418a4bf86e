"""Conventions every report figure follows, whichever command draws it (matplotlib, imported
by the figure modules that call these; this module imports it only when called):

* :func:`readable_log_ticks` — a log axis labelled with plain numbers at 1, 2, 5 × 10^k
  (never "6x10^0"), unlabelled minor ticks;
* :func:`legend_below` — the legend of a figure outside its axes, under them, so that it
  never covers the data;
* :func:`fit_layout` — margins around a grid of axes measured from the text that will be
  drawn there (tick labels, axis labels, titles, the legend below), without the dry-run
  drawing of ``tight_layout`` (which costs as much as the drawing itself); the figure's
  title is wrapped to the figure's width;
* :func:`clip_ticks_to_view` — ticks only where they are drawn (matplotlib otherwise builds
  a tick, its grid line and its label for each location its locator gives beyond the view);
* :func:`place_labels` — the axis labels and axes titles put where matplotlib's automatic
  placement puts them, computed once from the tick labels instead of at each drawing
  (where it rebuilds every tick twice more).
"""

from __future__ import annotations

import functools

import math

__all__ = ["readable_log_ticks", "legend_below", "plain_number", "fit_layout",
           "clip_ticks_to_view", "place_labels", "reset_figure"]


def plain_number(v: float) -> str:
    """A tick value as a reader writes it: ``0.02``, ``5``, ``300``, ``2000``; powers of ten
    beyond 10^5 (or below 10^-3) as ``1e+06``."""
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else ""
    if 1e-3 <= abs(v) < 1e5:
        return f"{v:.6g}"
    return f"{v:.0e}"


def readable_log_ticks(ax, which: str = "y") -> None:
    """Label the log-scaled ``which`` axis ("x", "y" or "both") of ``ax`` at 1, 2 and 5 ×
    10^k with plain numbers (1, 2, 5 … 9 × 10^k when the axis spans less than two of those;
    linear steps of 1, 2 or 5 × 10^k when it spans less than three of these), the other
    minor ticks unlabelled.  Call after the data are drawn (the limits are read)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for name in (("x", "y") if which == "both" else (which,)):
        axis = ax.xaxis if name == "x" else ax.yaxis
        if axis.get_scale() != "log":
            continue
        lo, hi = sorted(ax.get_xlim() if name == "x" else ax.get_ylim())
        if lo > 0 and math.log10(hi / lo) > 3.5:     # many decades: label the decades only
            axis.set_major_locator(LogLocator(base=10.0, subs=(1.0,)))
            axis.set_major_formatter(FuncFormatter(lambda v, _pos: plain_number(v)))
            axis.set_minor_formatter(NullFormatter())
            continue
        subs, nines = (1.0, 2.0, 5.0), tuple(float(k) for k in range(1, 10))
        if lo > 0 and _count(lo, hi, subs) < 2:
            subs = nines
        if lo > 0 and _count(lo, hi, nines) < 3:    # less than a factor ~2: linear steps
            from matplotlib.ticker import FixedLocator, MaxNLocator, NullLocator

            ticks = [v for v in MaxNLocator(nbins=5).tick_values(lo, hi) if lo <= v <= hi]
            axis.set_major_locator(FixedLocator(ticks))
            axis.set_major_formatter(FuncFormatter(lambda v, _pos: plain_number(v)))
            axis.set_minor_locator(NullLocator())
            continue
        axis.set_major_locator(LogLocator(base=10.0, subs=subs))
        axis.set_major_formatter(FuncFormatter(lambda v, _pos: plain_number(v)))
        minor = tuple(k for k in nines if k not in subs)
        axis.set_minor_locator(LogLocator(base=10.0, subs=minor or None))
        axis.set_minor_formatter(NullFormatter())


def _count(lo: float, hi: float, subs) -> int:
    """How many of ``subs`` × 10^k lie in [lo, hi]."""
    n = 0
    for k in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1):
        n += sum(lo <= s * 10.0 ** k <= hi for s in subs)
    return n


def legend_below(fig, axes, ncol: int | None = None, fontsize=None, rows_by_axes=False):
    """One legend for ``fig`` from the labelled artists of ``axes`` (an axes or a list),
    centred at the bottom of the figure, outside the data; returns it (None if nothing is
    labelled).  ``ncol`` None: as many columns as fit the figure's width (the labels are
    measured).  ``rows_by_axes``: one row for the entries of each axes (as many columns as
    the axes with most).  :func:`fit_layout` reserves its room under the axes."""
    if hasattr(axes, "flat"):                   # an array of axes, of any shape
        axes = list(axes.flat)
    else:
        axes = list(axes) if isinstance(axes, (list, tuple)) else [axes]
    per_axes, seen = [], set()
    for ax in axes:
        entries = []
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in seen and not lab.startswith("_"):
                seen.add(lab)
                entries.append((h, lab))
        if entries:
            per_axes.append(entries)
    if not per_axes:
        return None
    if rows_by_axes:                    # matplotlib fills a legend column by column
        ncol = max(len(e) for e in per_axes)
        from matplotlib.lines import Line2D
        blank = (Line2D([], [], alpha=0.0), "")     # keeps a short row's empty slots
        grid = [e + [blank] * (ncol - len(e)) for e in per_axes]
        flat = [row[c] for c in range(ncol) for row in grid]
    else:
        flat = [x for e in per_axes for x in e]
    handles, labels = [h for h, _ in flat], [lab for _, lab in flat]
    if ncol is None:
        ncol = _legend_columns(fig, labels, fontsize)
    return fig.legend(handles, labels, loc="lower center", ncol=ncol,
                      bbox_to_anchor=(0.5, 0.0), frameon=False, fontsize=fontsize)


def _legend_columns(fig, labels, fontsize) -> int:
    """The most columns (up to one per label) whose entries fit the figure's width: each
    entry is its handle (2 em), the gap to its text (0.8 em), the text, and 2 em between
    columns (matplotlib's legend defaults, in the legend's font size)."""
    prop = _font(fontsize, "legend.fontsize")
    em = prop.get_size_in_points() / 72 * fig.dpi
    r = fig.canvas.get_renderer()
    widths = [_text_size(r, lab, prop)[0] + 2.8 * em for lab in labels]
    room = (fig.get_figwidth() - 2 * _pad()) * fig.dpi
    for ncol in range(len(labels), 1, -1):
        cols = [max(_column(widths, ncol, c)) for c in range(ncol)]
        if sum(cols) + 2 * em * (ncol - 1) <= room:
            return ncol
    return 1


def _column(widths, ncol, c):
    """Widths of the entries matplotlib puts in column ``c`` of ``ncol`` (it fills the
    columns in turn, the first ones one entry longer: ``numpy.array_split``)."""
    per, extra = divmod(len(widths), ncol)
    start = c * per + min(c, extra)
    return widths[start:start + per + (1 if c < extra else 0)] or [0.0]


def _font(size, rc_key: str):
    import matplotlib as mpl
    from matplotlib.font_manager import FontProperties
    return FontProperties(size=size if size is not None else mpl.rcParams[rc_key])


def _text_size(renderer, s: str, prop) -> tuple[float, float]:
    """Width and height [px] of one line of text as the renderer draws it, through
    matplotlib's own cache of text metrics (the drawing then finds them measured)."""
    return _text_metrics(renderer, s, prop)[:2]


def _text_metrics(renderer, s: str, prop) -> tuple[float, float, float]:
    """Width, height and descent [px] of one line of text as the renderer draws it
    (:func:`_text_size`)."""
    from matplotlib import cbook
    if not s:
        return 0.0, 0.0, 0.0
    if "\n" in s:                     # several lines: laid out by a Text of their own
        from matplotlib.text import Text
        text = Text(0, 0, s, fontproperties=prop)
        text.set_figure(_measuring_figure(float(renderer.dpi)))
        box = text._get_layout(renderer)[0]
        return box.width, box.height, 0.0
    ismath = cbook.is_math_text(s)
    try:
        from matplotlib.text import _get_text_metrics_with_cache as metrics
    except ImportError:                         # a matplotlib without it: measure
        return renderer.get_text_width_height_descent(s, prop, ismath=ismath)
    return metrics(renderer, s, prop, ismath, renderer.points_to_pixels(72))


@functools.lru_cache(maxsize=4)
def _measuring_figure(dpi: float):
    """A figure of ``dpi`` that only lends its resolution to texts being measured."""
    from matplotlib.figure import Figure
    return Figure(dpi=dpi)


def _pad() -> float:
    """The blank border of a figure and the gap between its axes [in]: 1.08 font sizes,
    as ``tight_layout``'s default."""
    import matplotlib as mpl
    from matplotlib.font_manager import FontProperties
    return 1.08 * FontProperties(size=mpl.rcParams["font.size"]).get_size_in_points() / 72


def clip_ticks_to_view(fig) -> None:
    """Wrap the tick locators of every axes of ``fig`` so that they return only the
    locations inside the view: matplotlib builds a tick (two tick marks, a grid line, two
    labels) for every location its locator gives, and its auto locators give one beyond
    each end; those are never drawn.  Fixed locators (``set_xticks``) are left as they
    are (their labels are indexed by position)."""
    from matplotlib.ticker import AutoMinorLocator, LogLocator, MaxNLocator

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for ticker in (axis.major, axis.minor):
                loc = ticker.locator
                if isinstance(loc, (MaxNLocator, LogLocator, AutoMinorLocator)):
                    ticker.locator = _in_view_locator()(loc, axis)


_IN_VIEW = []


def _in_view_locator():
    """The class of :func:`clip_ticks_to_view`'s locators (made on first use: this module
    imports matplotlib only when called)."""
    if _IN_VIEW:
        return _IN_VIEW[0]
    import numpy as np
    from matplotlib.ticker import Locator
    from matplotlib.transforms import _interval_contains_close

    class InView(Locator):
        """The locations of ``inner`` inside the view (matplotlib's own test of which
        ticks it draws: the closed interval, to 1e-10 of its width)."""

        def __init__(self, inner, axis):
            self.inner = inner
            self.set_axis(axis)

        def set_axis(self, axis):
            self.axis = axis
            self.inner.set_axis(axis)

        def __call__(self):
            locs = np.asarray(self.inner())
            lo, hi = sorted(self.axis.get_view_interval())
            keep = [_interval_contains_close((lo, hi), v) for v in locs]
            return locs[keep] if len(locs) else locs

        def tick_values(self, vmin, vmax):
            return self.inner.tick_values(vmin, vmax)

        def nonsingular(self, v0, v1):
            return self.inner.nonsingular(v0, v1)

        def view_limits(self, vmin, vmax):
            return self.inner.view_limits(vmin, vmax)

    _IN_VIEW.append(InView)
    return InView


def fit_layout(fig) -> None:
    """Place the axes of ``fig`` (one grid, as ``plt.subplots`` makes) so that the text
    around them fits: the margins and the gaps between axes are measured from the tick
    labels each axis will draw (its locator's locations in the view, formatted by its
    formatter), the axis labels, the axes' titles, the figure's title (wrapped to the
    figure's width when longer) and the legend below (:func:`legend_below`), plus a blank
    border and gap of 1.08 font sizes (``tight_layout``'s default).  Unlike
    ``tight_layout`` nothing is drawn to measure (the drawing costs as much again); the
    ticks are clipped to the view first (:func:`clip_ticks_to_view`).  A figure this does
    not describe (axes outside one grid, labels on the top or right) gets
    ``tight_layout``."""
    clip_ticks_to_view(fig)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    specs = [ax.get_subplotspec() for ax in axes]
    if not axes or any(sp is None for sp in specs) or \
            len({id(sp.get_gridspec()) for sp in specs}) != 1 or \
            any(a._major_tick_kw.get("label2On", False) for ax in axes
                for a in (ax.xaxis, ax.yaxis)):
        fig.tight_layout()
        return
    r = fig.canvas.get_renderer()
    W, H, dpi = fig.get_figwidth(), fig.get_figheight(), fig.dpi
    pad = _pad()
    top_text = 0.0
    if fig._suptitle is not None and fig._suptitle.get_text():
        _wrap(fig._suptitle, r, (W - 2 * pad) * dpi)
        fig._suptitle.set_y(1 - pad / H)
        fig._suptitle.set_va("top")
        top_text = fig._suptitle.get_window_extent(r).height / dpi + pad
    bottom_text = 0.0
    for leg in fig.legends:
        bottom_text = max(bottom_text, leg.get_window_extent(r).height / dpi + pad / 2)
    gs = specs[0].get_gridspec()
    nrows, ncols = gs.get_geometry()
    for _ in range(2):                  # the second pass sees the ticks of the final size
        need = [_needs(ax, r) for ax in axes]
        L, R = [0.0] * ncols, [0.0] * ncols
        B, T = [0.0] * nrows, [0.0] * nrows
        for sp, (lft, rgt, btm, tp) in zip(specs, need):
            L[sp.colspan.start] = max(L[sp.colspan.start], lft)
            R[sp.colspan.stop - 1] = max(R[sp.colspan.stop - 1], rgt)
            T[sp.rowspan.start] = max(T[sp.rowspan.start], tp)
            B[sp.rowspan.stop - 1] = max(B[sp.rowspan.stop - 1], btm)
        left, right = pad + L[0], pad + R[-1]
        top, bottom = pad + top_text + T[0], pad + bottom_text + B[-1]
        wgap = max([R[c] + L[c + 1] + pad for c in range(ncols - 1)], default=0.0)
        hgap = max([B[i] + T[i + 1] + pad for i in range(nrows - 1)], default=0.0)
        axw = (W - left - right - (ncols - 1) * wgap) / ncols
        axh = (H - top - bottom - (nrows - 1) * hgap) / nrows
        if axw <= 0.2 * W / ncols or axh <= 0.2 * H / nrows:     # text crowds out the data
            fig.tight_layout()
            return
        fig.subplots_adjust(left=left / W, right=1 - right / W, bottom=bottom / H,
                            top=1 - top / H, wspace=wgap / axw, hspace=hgap / axh)
    place_labels(fig, r)


def _wrap(text, renderer, width_px: float) -> None:
    """Break ``text`` (a Text) at spaces into lines no wider than ``width_px``: each line
    too wide is cut at the word that the mean width of its characters puts at the limit,
    then shortened word by word until it fits (a few measurements a line, not one a
    word)."""
    import textwrap

    prop = text.get_fontproperties()
    lines = []
    for para in text.get_text().split("\n"):
        w = _text_size(renderer, para, prop)[0]
        if w <= width_px or " " not in para:
            lines.append(para)
            continue
        chars = max(10, int(len(para) * width_px / w))
        rest = para
        while rest:
            line = textwrap.wrap(rest, chars)[0] if len(rest) > chars else rest
            while " " in line and _text_size(renderer, line, prop)[0] > width_px:
                line = line.rsplit(" ", 1)[0]
            lines.append(line)
            rest = rest[len(line):].lstrip(" ")
    text.set_text("\n".join(lines))


def _needs(ax, r) -> tuple[float, float, float, float]:
    """Room [in] the text of ``ax`` takes beyond its left, right, bottom and top edges."""
    import matplotlib as mpl

    dpi = ax.figure.dpi
    box = ax.get_position()
    W, H = ax.figure.get_figwidth(), ax.figure.get_figheight()
    sizes = {}
    for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
        kw = axis._major_tick_kw
        labels = []
        if kw.get("label1On", True) and axis.get_visible():
            prop = _font(kw.get("labelsize"), f"{name}tick.labelsize")
            lo, hi = axis.get_view_interval()
            for ticker, locs in ((axis.major, axis.get_majorticklocs()),
                                 (axis.minor, _minor_locs(axis))):
                for v, s in zip(locs, ticker.formatter.format_ticks(locs)):
                    if s:
                        w, h = _text_size(r, s, prop)
                        labels.append((_fraction(axis, v, lo, hi), w / dpi, h / dpi))
            offset = axis.major.formatter.get_offset() if hasattr(
                axis.major.formatter, "get_offset") else ""
            if offset:
                labels.append((None,) + tuple(x / dpi for x in _text_size(r, offset, prop)))
        tick = ((kw.get("size", mpl.rcParams[f"{name}tick.major.size"]) if
                 mpl.rcParams[f"{name}tick.direction"] != "in" else 0.0)
                + kw.get("pad", mpl.rcParams[f"{name}tick.major.pad"])) / 72
        label = axis.label
        lab = 0.0
        if label.get_visible() and label.get_text():
            ext = label.get_window_extent(r)
            lab = (ext.width if name == "y" else ext.height) / dpi + axis.labelpad / 72
        sizes[name] = (labels, tick, lab)
    xl, xtick, xlab = sizes["x"]
    yl, ytick, ylab = sizes["y"]
    axw, axh = box.width * W, box.height * H
    left = ytick + ylab + max([w for f, w, h in yl if f is not None], default=0.0)
    bottom = xtick + xlab + max([h for f, w, h in xl if f is not None], default=0.0)
    # labels centred on ticks near an edge stick out beyond it
    left = max([left] + [w / 2 - f * axw for f, w, h in xl if f is not None])
    right = max([0.0] + [w / 2 - (1 - f) * axw for f, w, h in xl if f is not None])
    bottom = max([bottom] + [h / 2 - f * axh for f, w, h in yl if f is not None])
    top = max([0.0] + [h / 2 - (1 - f) * axh for f, w, h in yl if f is not None])
    top = max([top] + [h + 0.05 for f, w, h in yl if f is None])        # the offset text
    right = max([right] + [w - axw for f, w, h in xl if f is None])
    for title in (ax.title, ax._left_title, ax._right_title):
        if title.get_visible() and title.get_text():
            ext = title.get_window_extent(r)
            top = max(top, ext.height / dpi + mpl.rcParams["axes.titlepad"] / 72)
            over = (ext.width / dpi - axw) / 2          # a title wider than its axes
            left, right = max(left, over), max(right, over)
    return left, right, bottom, top


def _fraction(axis, v, lo, hi) -> float:
    """Where ``v`` lies along ``axis`` between its view limits ``lo``, ``hi`` (0 to 1),
    on the axis' scale."""
    tr = axis.get_transform()
    a, b, c = tr.transform([lo, hi, v])
    return 0.5 if b == a else float((c - a) / (b - a))


def place_labels(fig, renderer=None) -> None:
    """Fix the positions of the axis labels (a y label left of its axes, an x label below)
    and of the axes' titles of ``fig`` where matplotlib's automatic placement puts them,
    computed once, now, from the tick labels the axes will draw: each label
    ``labelpad`` beyond the outermost tick label (or the spine), each title at the top
    of its axes.  matplotlib otherwise places them at each drawing, rebuilding every tick
    of the axis twice more (for the tick labels' boxes and the spine's) — a fifth of the
    drawing of a report figure.  Call after the layout and the limits are final
    (:func:`fit_layout` does); an axis this does not describe (labels on the top or
    right, rotated or hidden tick labels under a label, no tick label) keeps matplotlib's
    placement.  The positions equal matplotlib's to rounding (a test compares them)."""
    r = renderer or fig.canvas.get_renderer()
    dpi = fig.dpi
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            pos = _label_position(ax, name, axis, r, dpi)
            if pos is not None:
                axis.set_label_coords(*pos)
                axis._hymac_placed = True           # for reset_figure
        _fix_title(ax)


def _label_position(ax, name, axis, r, dpi):
    """``(x, y)`` in axes coordinates of the label of ``axis`` (None: left automatic)."""
    label = axis.label
    if not axis._autolabelpos:
        return None
    if not (label.get_visible() and label.get_text()):
        # never drawn: placed anywhere, so that the drawing does not place it
        return (0.5, 0.0) if name == "x" else (0.0, 0.5)
    if axis.get_label_position() != ("bottom" if name == "x" else "left"):
        return None
    kw = axis._major_tick_kw
    rotation = kw.get("labelrotation", 0.0)
    if not kw.get("label1On", True) or isinstance(rotation, str) or rotation \
            or "labelfontfamily" in kw:
        return None
    box = ax.bbox
    far = None                       # outermost edge [px] of the tick labels
    for major, ticker, locs in ((True, axis.major, axis.get_majorticklocs()),
                                (False, axis.minor, _minor_locs(axis))):
        kwt = axis._major_tick_kw if major else axis._minor_tick_kw
        if not kwt.get("label1On", True) or len(locs) == 0:
            continue
        prop = _font(kwt.get("labelsize"), f"{name}tick.labelsize")
        which = "major" if major else "minor"
        size = kwt.get("size", _rc(f"{name}tick.{which}.size"))
        direction = kwt.get("tickdir", _rc(f"{name}tick.direction"))
        pad_px = (kwt.get("pad", _rc(f"{name}tick.{which}.pad"))
                  + size * {"in": 0.0, "inout": 0.5, "out": 1.0}[direction]) * dpi / 72
        texts = [s for s in ticker.formatter.format_ticks(locs) if s]
        if not texts:
            continue
        if any("\n" in s for s in texts):
            return None
        if name == "y":              # right-aligned at the pad left of the axes
            edge = box.x0 - pad_px - max(_text_metrics(r, s, prop)[0] for s in texts)
            far = edge if far is None else min(far, edge)
        else:                        # top-aligned at the pad below the axes
            asc, desc = _line_box(ax.figure, r, prop)
            height = max(max(h - d, asc) + max(d, desc)
                         for _w, h, d in (_text_metrics(r, s, prop) for s in texts))
            edge = box.y0 - pad_px - height
            far = edge if far is None else min(far, edge)
    if far is None:
        return None
    # the union with the spine (and its tick marks, inside the tick pad) is the labels'
    # edge, unless the spine was moved out of the axes
    spine = ax.spines.get("left" if name == "y" else "bottom")
    if spine is not None and spine.get_position() != ("outward", 0.0):
        return None
    at = far - axis.labelpad * dpi / 72
    if name == "y":
        return ((at - box.x0) / box.width, 0.5)
    return (0.5, (at - box.y0) / box.height)


_LINE_BOX: dict = {}


def _line_box(fig, r, prop) -> tuple[float, float]:
    """The least ascent and descent [px] matplotlib gives a line of text in ``prop`` (the
    font's own, from its tables: a text's box is at least that tall), measured once per
    font, size and resolution from the box of a probe (".", on the baseline)."""
    key = (hash(prop), fig.dpi)
    if key not in _LINE_BOX:
        from matplotlib.text import Text
        from matplotlib.transforms import IdentityTransform
        probe = Text(0.0, 0.0, ".", fontproperties=prop, va="baseline", ha="left",
                     transform=IdentityTransform())
        probe.set_figure(fig)
        box = probe.get_window_extent(r)
        _LINE_BOX[key] = (box.y1, -box.y0)
    return _LINE_BOX[key]


def _rc(key):
    import matplotlib as mpl
    return mpl.rcParams[key]


def _fix_title(ax) -> None:
    """Keep the titles of ``ax`` where they are (at its top) instead of matplotlib's search
    for tick labels above the axes at each drawing: there are none when the x ticks are
    at the bottom and the y axis shows no offset text (``1e6``) at its top."""
    if not getattr(ax, "_autotitlepos", False) or \
            not any(t.get_text() for t in (ax.title, ax._left_title, ax._right_title)):
        return
    if ax.xaxis.get_ticks_position() != "bottom" or ax.xaxis.get_label_position() != "bottom" \
            or ax.child_axes or len(ax._twinned_axes.get_siblings(ax)) > 1:
        return
    formatter = ax.yaxis.major.formatter
    if hasattr(formatter, "get_offset"):
        formatter.format_ticks(ax.yaxis.get_majorticklocs())
        if formatter.get_offset():
            return
    for t in (ax.title, ax._left_title, ax._right_title):
        t.set_y(1.0)
    ax._autotitlepos = False
    ax._hymac_title_fixed = True                    # for reset_figure


def _minor_locs(axis):
    """``axis.get_minorticklocs()``, without its computing the major locations again (to
    drop the minor ones on them) when there are no minor ticks (a ``NullLocator``, the
    default of a linear axis)."""
    from matplotlib.ticker import NullLocator
    if isinstance(axis.get_minor_locator(), NullLocator):
        return []
    return axis.get_minorticklocs()


def reset_figure(fig) -> None:
    """Empty ``fig`` for a new drawing by the code that built it, keeping what is costly
    to build and the same for every drawing: the figure, its canvas and renderer (with
    matplotlib's cache of the texts measured), its axes and their ticks (matplotlib
    builds a tick — two marks, a grid line, two labels — the first time an axis shows
    that many, and reuses it after).  Removed, or put back as a new figure has them: the
    legends, every artist of the axes (lines, collections, patches, texts), their data
    limits and autoscaling, the colour cycle, the axes' titles and labels (their text, and
    the automatic placement that :func:`place_labels` fixed), inverted axes, and the
    subplot parameters (:func:`fit_layout` starts from matplotlib's defaults, as for a new
    figure).  What the building code sets again (scales, locators, limits, the figure's
    title) it sets as it did; a figure drawn this way has a new figure's pixels (a test
    compares the report's figures drawn either way)."""
    import matplotlib as mpl
    from matplotlib import transforms as mtransforms

    for leg in list(fig.legends):
        leg.remove()
    rc = mpl.rcParams
    fig.subplots_adjust(**{k: rc[f"figure.subplot.{k}"] for k in
                           ("left", "right", "bottom", "top", "wspace", "hspace")})
    for ax in fig.axes:
        for artist in list(ax._children):
            artist.remove()
        ax.legend_ = None
        ax.set_prop_cycle(None)
        ax.relim()
        ax.set_autoscale_on(True)
        ax._request_autoscale_view()
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            if axis.get_inverted():
                axis.set_inverted(False)
            axis.label.set_text("")
            if getattr(axis, "_hymac_placed", False):     # automatic again (Axis._init)
                if name == "x":
                    axis.label.set(x=0.5, y=0, transform=mtransforms.blended_transform_factory(
                        ax.transAxes, mtransforms.IdentityTransform()))
                else:
                    axis.label.set(x=0, y=0.5, transform=mtransforms.blended_transform_factory(
                        mtransforms.IdentityTransform(), ax.transAxes))
                axis._autolabelpos = True
                axis._hymac_placed = False
        for title in (ax.title, ax._left_title, ax._right_title):
            title.set_text("")
        if getattr(ax, "_hymac_title_fixed", False):
            ax._autotitlepos = True
            ax._hymac_title_fixed = False
