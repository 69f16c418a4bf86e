"""The path follower at arbitrary times (:mod:`hymac.linkage.two_input.path_follower`):
at the samples it is the sampled follower's solution, between them it keeps the point on
the path and satisfies the loop's velocity and acceleration equations, through the rank
losses it is the passage fits' smooth solution, and it finds the times the point crosses
the knots of a points file's spline.

References: the traced path of :mod:`tests.linkage.two_input.path_reference` (the coupler
curve of q2 = 2 + 0.1 sin(q1 - 0.3), in closed form, so the exact solution is that tracing
motion) and mpmath at 40 digits in the passage core of its first type-I rank loss."""

import math
from dataclasses import replace
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest

from hymac.config_two_input import load_two_input
from hymac.linkage.two_input import FiveBar
from hymac.linkage.two_input.path import follow_path
from hymac.linkage.two_input.path_follower import PathFollower
from tests.linkage.two_input.path_reference import DPS, Reference, TracedPath

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
T = 0.4
W1 = 2 * math.pi / T
FB = FiveBar(ground=0.25, crank1=0.06, crank2=0.08, coupler1=0.25, coupler2=0.22,
             point=(0.2, 0.03))
N = 360


def _follow(link, path, n=N):
    t = np.arange(n + 1) * (T / n)
    r = follow_path(link, path, t, 0.3 + W1 * t, np.full_like(t, W1), 0 * t, 2.0,
                    allow_branch_change=True)
    return r, PathFollower(link, path, r)


@pytest.fixture(scope="module")
def traced():
    return _follow(FB, TracedPath(FB, 0.3, 2.0, 0.1))


@pytest.fixture(scope="module")
def example():
    mach = load_two_input(EXAMPLES / "five-bar-path.toml")
    spec = mach.paths["loop"]
    link = replace(mach.linkage, output_origin=0.0)
    r, f = _follow(link, spec.path)
    return link, spec.path, r, f


def _exact(t):
    return (2.0 + 0.1 * np.sin(W1 * t), 0.1 * W1 * np.cos(W1 * t),
            -0.1 * W1 ** 2 * np.sin(W1 * t))


def test_at_the_samples_it_is_the_sampled_follower(traced):
    # outside the passage cores the same Newton-polished positions and the same 2x2
    # systems: equal to round-off (positions 1e-13, rates 1e-12 of their peaks); inside
    # the cores the rates are the same fit's (equal to round-off too), the positions
    # Newton's from the fit's start, within the samples' own accuracy there (1e-11 rad
    # against the 40-digit reference: tests/linkage/two_input/test_path_passage.py)
    r, f = traced
    m = r.motion
    st = f.at(m.t[:-1], np.arange(N))
    core, out = st.in_passage, ~st.in_passage
    assert core.sum() > 0 and out.sum() > 300
    for got, want, peak in ((st.q2, m.q2, 1.0), (st.s, r.s, 1.0)):
        assert np.max(np.abs(got - want[:-1])[out]) <= 1e-13 * peak
        assert np.max(np.abs(got - want[:-1])[core]) <= 1e-11
    # (s'' vanishes on the traced path, sigma = q1: its scale is s' w1)
    for got, want, peak in ((st.w2, m.w2, 0.1 * W1), (st.a2, m.a2, 0.1 * W1 ** 2),
                            (st.s_dot, r.s_dot, W1), (st.s_ddot, r.s_ddot, W1 ** 2)):
        assert np.max(np.abs(got - want[:-1])) <= 1e-12 * peak
    assert st.resolved.all()


def test_between_the_samples_it_is_the_tracing_motion(traced):
    # 20,000 random times and every mid-sample time: the servo's angle, speed and
    # acceleration equal the exact solution within the bounds of the samples' (from the
    # 40-digit reference, test_path_passage): 1e-11 rad, 1e-9 rad/s, 1e-6 rad/s^2 (4e-8
    # of the peak 24.7 rad/s^2), and the path position sigma = q1 to 1e-10 rad of sigma
    r, f = traced
    rng = np.random.default_rng(14)
    t = np.concatenate([rng.uniform(0.0, T, 20000), (np.arange(N) + 0.5) * (T / N)])
    st = f.at(t)
    q2, w2, a2 = _exact(st.t)
    assert st.resolved.all() and st.in_passage.sum() > 100
    np.testing.assert_allclose(st.q2, q2, rtol=0, atol=1e-10)
    np.testing.assert_allclose(st.w2, w2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(st.a2, a2, rtol=0, atol=1e-6)
    np.testing.assert_allclose(st.s, 0.3 + W1 * st.t, rtol=0, atol=1e-10)
    np.testing.assert_allclose(st.s_dot, W1, rtol=0, atol=1e-9)
    np.testing.assert_allclose(st.s_ddot, 0.0, rtol=0, atol=1e-5)
    # the times wrap: one cycle later is the same state
    later = f.at(t[:100] + T)
    np.testing.assert_allclose(later.w2, st.w2[:100], rtol=0, atol=1e-9)


def test_mid_sample_times_in_a_passage_core_match_a_40_digit_reference(traced):
    # the core of the first type-I passage (13.39 ms, the servo crank in line with
    # coupler 2, where [P_2, -X'] is singular and the direct rates are 0/0): three
    # mid-sample times there against mpmath at 40 digits (its rates from the same
    # systems, well-conditioned at 40 digits to ~1e-30 s of the rank loss); bounds as the
    # samples' there (the fit's own error estimate ~1e-8 rad/s^2)
    r, f = traced
    fit = min(f.fits, key=lambda g: abs(g.te - 0.0133878))
    h = T / N
    k = np.flatnonzero(np.abs(r.motion.t - fit.te) < fit.delta)
    times = (r.motion.t[k[:3]] + 0.5 * h)
    times = times[np.abs(times - fit.te) < fit.delta]
    assert times.size >= 2
    st = f.at(times)
    assert st.in_passage.all()
    with mp.workdps(DPS):
        ref = Reference(FB, TracedPath(FB, 0.3, 2.0, 0.1), 0.3, W1)
        t0 = float(times[0] - 1e-3)
        got = ref.along(t0, list(times), 2 + 0.1 * math.sin(W1 * t0), 0.3 + W1 * t0, steps=3)
    q2, w2, a2, s, sd, sdd = (np.array(c) for c in zip(*got))
    np.testing.assert_allclose(st.q2, q2, rtol=0, atol=1e-11)
    np.testing.assert_allclose(st.w2, w2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(st.a2, a2, rtol=0, atol=1e-6)
    np.testing.assert_allclose(st.s, s, rtol=0, atol=1e-11)
    np.testing.assert_allclose(st.s_dot, sd, rtol=0, atol=1e-9)
    np.testing.assert_allclose(st.s_ddot, sdd, rtol=0, atol=1e-6)


def test_on_the_splined_example_it_keeps_the_point_on_the_path(example):
    # the bundled points file (a periodic spline through 1000 points): at 20,000 random
    # times the point is on the path -- to round-off outside the passage cores (1e-15 m),
    # and within 1e-10 path lengths inside (the positions there are ill-conditioned;
    # measured 1.5e-12 m) -- and outside the cores the loop's velocity and acceleration
    # equations P_1 w1 + P_2 w2 = X' s', P_1 0 + P_2 a2 + b = X'' s'^2 + X' s'' hold to
    # round-off (1e-14 of the point's largest speed and acceleration); inside, the rates
    # are the fit's, whose residual there is its interpolation error (checked by the
    # fit's own estimate in test_path_passage)
    link, path, r, f = example
    t = np.random.default_rng(7).uniform(0.0, T, 20000)
    st = f.at(t)
    assert st.resolved.all()
    out = ~st.in_passage
    assert np.max(st.miss[out]) <= 1e-15 and np.max(st.miss) <= 1e-10 * path.length
    p = link.state(st.q1, st.q2, st.w1, st.w2, 0 * st.q1, st.a2).points[link.output_point]
    x = [path.at(st.s, k) for k in range(3)]
    vel = np.hypot(*(p[1] - x[1] * st.s_dot))
    acc = np.hypot(*(p[2] - x[2] * st.s_dot ** 2 - x[1] * st.s_ddot))
    assert np.max(vel[out]) <= 1e-14 * np.max(np.hypot(*p[1]))
    assert np.max(acc[out]) <= 1e-14 * np.max(np.hypot(*p[2]))
    # the sampled follower's solution at its samples
    m = r.motion
    at = f.at(m.t[:-1], np.arange(N))
    # (next to a core, rho down to 0.02, the speeds amplify the positions' round-off by
    # ~1/rho, the accelerations by ~1/rho^2: 1e-10 and 1e-9 of the peaks; measured
    # 1.4e-11 and 3e-10, both next to the core at 281.8 ms)
    np.testing.assert_allclose(at.w2, m.w2[:-1], rtol=0, atol=1e-10 * np.max(np.abs(m.w2)))
    np.testing.assert_allclose(at.a2, m.a2[:-1], rtol=0, atol=1e-9 * np.max(np.abs(m.a2)))


def test_the_knots_of_the_points_file_are_found(example):
    # one crossing per knot of the spline (one lap a cycle: 1000) and the two edges of
    # each of the four passage cores; at each knot time the path position is the knot's
    # chord length to 1e-12 m (the time to 1e-10 of a step, s' <= 1.3 m/s)
    link, path, r, f = example
    kt = f.knot_times()
    edges = np.array([[g.te - g.delta, g.te + g.delta] for g in f.fits]).ravel()
    assert len(f.fits) == 4 and kt.size == 1000 + 8
    assert np.all(np.diff(kt) > 0) and kt[0] >= 0.0 and kt[-1] < T
    near_edge = np.min(np.abs(kt[:, None] - edges[None, :]), axis=1) < 1e-12
    assert near_edge.sum() == 8
    s = f.at(kt[~near_edge]).s
    L = path.length
    d = np.mod(s[:, None] - path.knots[None, :] + L / 2, L) - L / 2
    hit = np.argmin(np.abs(d), axis=1)
    assert np.max(np.abs(d[np.arange(hit.size), hit])) <= 1e-12
    assert np.unique(hit).size == 1000


def test_the_core_edges_join_within_the_fits_error(traced):
    # at the edges t* +- delta of each core the direct rates outside and the fit's inside
    # differ by the fit's error there: below its own estimate's scale on the traced path
    # (1e-8 rad/s^2, 4e-10 of the peak; the 40-digit bound of the samples is 1e-6)
    r, f = traced
    eps = 1e-9 * T
    for g in f.fits:
        for edge in (g.te - g.delta, g.te + g.delta):
            a, b = f.at(np.array([edge - eps])), f.at(np.array([edge + eps]))
            assert a.in_passage[0] != b.in_passage[0]
            # the step less the motion's own change over the 2 eps between them
            assert abs(b.w2[0] - a.w2[0] - a.a2[0] * 2 * eps) <= 1e-9
            assert abs(b.a2[0] - a.a2[0]) <= 1e-6


def test_the_samples_must_span_a_cycle_evenly_at_a_constant_crank_speed(traced):
    r, _ = traced
    m = r.motion
    with pytest.raises(ValueError, match="constant speed"):
        PathFollower(FB, TracedPath(FB, 0.3, 2.0, 0.1),
                     replace(r, motion=replace(m, w1=m.w1 * (1 + 1e-3 * m.t))))
    with pytest.raises(ValueError, match="equally spaced"):
        PathFollower(FB, TracedPath(FB, 0.3, 2.0, 0.1),
                     replace(r, motion=replace(m, t=m.t ** 1.01)))
