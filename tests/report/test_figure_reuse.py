"""Two speed-ups of the report's figures draw the pixels matplotlib would draw without them:

* one figure per kind drawn again for each motion (``hymac.pages.figures.reset_figure``,
  ``hymac.report.analysis_report._render_group``): the second motion's figure, drawn into
  the first's, equals a new figure of the second motion, pixel for pixel;
* the Agg renderer with text layout and glyph bitmaps cached
  (``hymac.report.figure_canvas``): a figure drawn by it equals the same figure drawn by
  matplotlib's own Agg canvas.

Two motions with a dwell singularity (rdr, rrd), so that every kind of figure, the step
study included, is drawn twice."""

import numpy as np
import pytest

from hymac.analysis.analyse import analyse
from hymac.config import load_rig
from hymac.report import analysis_report

pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def result():
    rig = load_rig()
    return analyse(rig, ["rdr", "rrd"], arrangements=["programmable", "hybrid", "reversed"])


def _pixels(fig, plain=False):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    if plain:
        FigureCanvasAgg(fig)                       # matplotlib's own renderer
    fig.set_layout_engine(None)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def test_a_figure_drawn_again_and_the_cached_text_give_a_new_figures_pixels(result):
    from hymac.report import figures as F
    from hymac.report import figure_canvas

    assert figure_canvas.SUPPORTED          # else the second half tests matplotlib against itself
    jobs = analysis_report.figure_jobs(result)
    groups = analysis_report._groups(jobs)
    assert all(len(g) > 1 for g in groups if jobs[g[0]][3] != "comparison")
    for group in groups:
        shell = None
        for n, i in enumerate(group):
            motion, stem, _caption, fn, kwargs = jobs[i]
            subject = result if motion == "_all" else result.motions[motion]
            shell = getattr(F, fn)(subject, fig=shell, **kwargs)
            drawn = _pixels(shell)
            new = getattr(F, fn)(subject, **kwargs)
            if n == 0:
                assert type(new.canvas).__name__ == "CachingCanvas"
            plain = _pixels(new, plain=True)
            assert drawn.shape == plain.shape, stem
            differ = np.any(drawn != plain, axis=2)
            assert not differ.any(), (stem, int(differ.sum()), "pixels differ")
        F.release(shell)
