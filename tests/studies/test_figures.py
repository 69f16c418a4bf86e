"""Pareto mask against brute force; the figures draw without warnings."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hymac.studies import figures as fg


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), min_size=1, max_size=30))
def test_pareto_mask_is_the_non_dominated_set(points):
    a = np.array([p[0] for p in points], float)
    b = np.array([p[1] for p in points], float)
    mask = fg.pareto_mask(a, b)
    for i in range(len(a)):
        dominated = any(a[j] <= a[i] and b[j] <= b[i] and (a[j] < a[i] or b[j] < b[i])
                        for j in range(len(a)))
        if dominated:
            assert not mask[i]
    # every non-dominated point is represented on the front (duplicates once)
    front = {(a[i], b[i]) for i in np.flatnonzero(mask)}
    nd = {(a[i], b[i]) for i in range(len(a)) if not any(
        a[j] <= a[i] and b[j] <= b[i] and (a[j] < a[i] or b[j] < b[i]) for j in range(len(a)))}
    assert front == nd


def test_figures_draw(tmp_path):
    rng = np.random.default_rng(1)
    x, y = np.meshgrid(np.linspace(0, 1, 5), np.linspace(2, 3, 4))
    z = (x - 0.3) ** 2 + y
    paths = [fg.save(fg.parameter_map(x.ravel(), y.ravel(), z.ravel(), xlabel="a", ylabel="b",
                                      zlabel="servo_peak_power_W"), tmp_path, "grid"),
             fg.save(fg.parameter_map(rng.random(60), rng.random(60), np.append(rng.random(59), np.nan),
                                      xlabel="a", ylabel="b", zlabel="c"), tmp_path, "scatter"),
             fg.save(fg.pareto_front(rng.random(30), rng.random(30), xlabel="a", ylabel="b",
                                     highlight=(0.5, 0.5, "base")), tmp_path, "pareto"),
             fg.save(fg.convergence(rng.random(20), rng.random(20) > 0.3, ylabel="a"), tmp_path, "conv")]
    assert all(p.stat().st_size > 1000 for p in paths)
