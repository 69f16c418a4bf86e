"""The time labels of the two-input positions figure do not run into one another (the
press' ram moves on one vertical line and rests in its dwells: its labels were drawn on top
of each other, "0 ms / 75 ms / 525 ms") nor cover a joint's marker."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from hymac.analysis.two_input import analyse_two_input  # noqa: E402
from hymac.config_two_input import load_two_input  # noqa: E402
from hymac.report import two_input_figures as T  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("file, motion", [("seven-link-press.toml", "dwell_press"),
                                          ("seven-link-press.toml", "drawing"),
                                          ("five-bar.toml", "lift"),
                                          ("five-bar-path.toml", "loop")])
def test_time_labels_do_not_overlap_nor_cover_a_joint(file, motion):
    import matplotlib.pyplot as plt
    m = analyse_two_input(load_two_input(EXAMPLES / file), [motion], 120).motions[motion]
    fig = T.mechanism_positions(m)
    try:
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        ax = fig.axes[0]
        labels = [t for t in ax.texts if t.get_text().endswith(" ms")]
        assert len(labels) == 8
        # the text's own box (an Annotation's extent would include its leader line)
        from matplotlib.text import Text
        boxes = [Text.get_window_extent(t, r) for t in labels]
        for i, a in enumerate(boxes):
            assert ax.bbox.contains(a.x0, a.y0) and ax.bbox.contains(a.x1, a.y1), \
                labels[i].get_text()
            for j in range(i):
                assert not a.overlaps(boxes[j]), (labels[i].get_text(), labels[j].get_text())
        # audit 14: the five-bar lift's "188 ms" was drawn over the 250 ms instant's joint
        markers = np.concatenate([ax.transData.transform(ln.get_xydata()) for ln in ax.lines
                                  if ln.get_marker() in ("o", "^")])
        for t, box in zip(labels, boxes):
            inside = ((markers[:, 0] > box.x0) & (markers[:, 0] < box.x1)
                      & (markers[:, 1] > box.y0) & (markers[:, 1] < box.y1))
            assert not inside.any(), (t.get_text(), markers[inside])
    finally:
        plt.close(fig)
