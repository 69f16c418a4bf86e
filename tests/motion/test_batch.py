"""Tests of hymac.motion.batch.evaluate_knots_batch: it must equal
MotionProfile.from_knots(...).evaluate bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hymac.errors import InputError
from hymac.motion import THESIS_MOTIONS, thesis_knots, thesis_motion
from hymac.motion.batch import evaluate_knots_batch
from hymac.motion.profile import MotionProfile

from .strategies import knot_tables


def _assert_batch_equals_scalar(knots, t, wrap=True):
    got = evaluate_knots_batch(knots, t, wrap=wrap)
    assert len(got) == 4
    for b, k in enumerate(knots):
        s = MotionProfile.from_knots(k).evaluate(t, wrap=wrap)
        for arr, ref in zip(got, (s.x, s.v, s.a, s.j)):
            assert arr.shape == (len(knots), len(t))
            np.testing.assert_array_equal(arr[b], ref)


def test_batch_equals_scalar_on_perturbed_thesis_motions():
    base = thesis_knots("rr")
    rng = np.random.default_rng(7)
    knots = np.repeat(base[None], 200, axis=0)
    knots[:, 1:4, 0] += rng.uniform(-0.01, 0.01, size=(200, 3))   # times differ per design
    knots[:, 1:4, 1:] *= rng.uniform(0.9, 1.1, size=(200, 3, 3))
    t = np.concatenate([np.linspace(-0.3, 0.6, 181), base[:, 0], knots[3, :, 0]])
    _assert_batch_equals_scalar(knots, t)
    inside = np.concatenate([np.linspace(0.0, 0.3, 50), base[:, 0]])
    _assert_batch_equals_scalar(knots, inside, wrap=False)


def test_batch_spanning_several_blocks_equals_scalar():
    # 1000 times make blocks of 16 designs: 50 designs cross three block boundaries
    rng = np.random.default_rng(11)
    knots = np.repeat(thesis_knots("rrd")[None], 50, axis=0)
    knots[:, 1:5, 0] += rng.uniform(-0.005, 0.005, size=(50, 4))
    knots[:, :, 1:] *= rng.uniform(0.8, 1.2, size=(50, 6, 3))
    _assert_batch_equals_scalar(knots, np.linspace(-0.1, 0.7, 1000))


@pytest.mark.parametrize("name", THESIS_MOTIONS)
def test_batch_of_one_thesis_motion_equals_the_preset(name):
    p = thesis_motion(name)
    t = np.concatenate([np.linspace(-0.6, 1.2, 541), p.knot_times])
    x, v, a, j = evaluate_knots_batch(thesis_knots(name)[None], t)
    s = p.evaluate(t)
    for arr, ref in zip((x, v, a, j), (s.x, s.v, s.a, s.j)):
        np.testing.assert_array_equal(arr[0], ref)


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 6).flatmap(lambda n: st.lists(knot_tables(n_knots=n), min_size=1, max_size=4)),
       st.lists(st.floats(-2.0, 3.0, allow_nan=False), min_size=1, max_size=15))
def test_random_batches_equal_scalar_evaluation(tables, t):
    knots = np.stack(tables)
    # also evaluate exactly at every design's knot times
    t = np.concatenate([np.asarray(t), knots[..., 0].ravel()])
    _assert_batch_equals_scalar(knots, t)


@pytest.mark.parametrize("knots, t, match", [
    (np.zeros((2, 3)), [0.0], r"^knots = \(2, 3\): must be an array of knot tables, shape \(B, n, 4\)"),
    (np.zeros((2, 1, 4)), [0.0], r"^knots = \(2, 1, 4\): needs at least 2 knots \(rows \(t \[s\], .*\); got 1$"),
    ([[[0, 0, 0, 0], [1, 0, 0, 0]], [[0, 0, 0, 0], [1, np.nan, 0, 0]]], [0.0],
     r"^knots\[1\]\[1\]\[1\] = nan: must be finite$"),
    ([[[0, 0, 0, 0], [1, 0, 0, 0]], [[0, 0, 0, 0], [0.0, 0, 0, 0]]], [0.0],
     r"^knots\[1\]\[1\]\[0\] = 0: knot times must increase \(previous 0 s\)$"),
    ([[[0, 0, 0, 0], [1, 0, 0, 0]]], [[0.0]], r"^t = \(1, 1\): must be a 1-D array"),
    ([[[0, 0, 0, 0], [1, 0, 0, 0]]], [0.0, np.inf], r"^t\[1\] = inf: must be finite$"),
    ([["a"]], [0.0], r"must be an array of knot tables"),
    ([[[0, 0, 0, 0], [1, 0, 0, 0]]], ["a"], r"^t = \['a'\]: must be real numbers \[s\]$"),
    ([[[0, 0, 0, 0], [1, 0, 0, 0]], [[0, 0, 0, 0], [2, 0, 0, 0], [3, 0, 0, 0]]], [0.0],
     r"must be an array of knot tables"),                                   # ragged
])
def test_batch_rejects_bad_input(knots, t, match):
    with pytest.raises(InputError, match=match):
        evaluate_knots_batch(knots, t)


def test_batch_without_wrap_rejects_times_outside_a_design():
    knots = [[[0, 0, 0, 0], [1, 0, 0, 0]], [[0, 0, 0, 0], [0.5, 0, 0, 0]]]
    with pytest.raises(InputError, match=r"^t\[1\] = 0\.7: must lie in \[0, 0\.5\] s, the cycle of knots\[1\]"):
        evaluate_knots_batch(knots, [0.2, 0.7], wrap=False)
