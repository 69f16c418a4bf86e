"""The tuning-progress figure: one colour per learning law across every motion's axes."""

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from hymac.control.figures import tuning_progress  # noqa: E402


def _study(motion, names):
    results = {n: SimpleNamespace(peak_error=np.geomspace(100, 1, 6),
                                  paused_at_cycle=None if "never" in n else 4) for n in names}
    return SimpleNamespace(motion=motion, results=results)


def test_a_law_keeps_its_colour_on_every_motion_and_its_unpaused_twin_is_dashed():
    import matplotlib.pyplot as plt

    # The second motion lists its laws in another order: a per-axes colour cycle would
    # give "G=0.5" another colour there.
    fig = tuning_progress([_study("rr", ["G=1", "G=1 never paused", "G=0.5"]),
                           _study("rdr", ["G=0.5", "G=1", "G=1 never paused"])])
    try:
        styles = {}
        for ax in fig.axes:
            for line in ax.get_lines():
                if line.get_label().startswith("_"):
                    continue
                styles.setdefault(line.get_label(), set()).add(
                    (line.get_color(), line.get_linestyle()))
        assert all(len(s) == 1 for s in styles.values()), styles
        (c1, ls1), = styles["G=1"]
        (c1u, ls1u), = styles["G=1 never paused"]
        (c05, _), = styles["G=0.5"]
        assert c1 == c1u and ls1 == "-" and ls1u == "--"
        assert c05 != c1
    finally:
        plt.close(fig)
