"""Hypothesis strategies shared by the motion tests: random valid knot tables."""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

finite_floats = dict(allow_nan=False, allow_infinity=False, allow_subnormal=False)


@st.composite
def knot_tables(draw, n_knots=None, periodic=False, width=4):
    """A knot table (n, width): rows (t, x, v, a[, j]) with increasing times.

    Segment durations are 5 ms .. 200 ms and the values of the size of the thesis
    motions. With ``periodic`` the last row repeats the first row's x, v, a (, j), so the
    motion is continuous across the periodic wrap too.
    """
    n = draw(st.integers(2, 7)) if n_knots is None else n_knots
    t0 = draw(st.floats(-1.0, 1.0, **finite_floats))
    dt = draw(st.lists(st.floats(0.005, 0.2, **finite_floats), min_size=n - 1, max_size=n - 1))
    scales = (0.2, 2.0, 50.0, 2000.0)[: width - 1]
    # magnitudes below 1e-100 are flushed to 0: halving a number near the smallest normal
    # double is inexact, which is not what the tests are about
    value = lambda s: st.floats(-s, s, **finite_floats).map(lambda v: 0.0 if abs(v) < 1e-100 else v)
    vals = [[draw(value(s)) for s in scales] for _ in range(n)]
    if periodic:
        vals[-1] = list(vals[0])
    t = t0 + np.concatenate([[0.0], np.cumsum(dt)])
    k = np.column_stack([t, np.array(vals)])
    # cumsum of positive steps stays increasing, but adding t0 can merge two times
    # in round-off; such a table is invalid input, not a property counterexample.
    assume(np.all(np.diff(k[:, 0]) > 0))
    return k
