"""Tests of hymac.motion.profile: MotionProfile, its evaluation, continuity checks and
the knot-table constructors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hymac.errors import InputError
from hymac.motion.cam_laws import CAM_LAWS
from hymac.motion.laws import quintic_coefficients
from hymac.motion.profile import Discontinuity, MotionProfile, MotionSample
from hymac.motion.segments import CamSegment, ConstantVelocity, Dwell, PolynomialSegment

from .strategies import knot_tables

# A deliberately discontinuous profile: 0 m for [0, 1), 5 m for [1, 2].
STEP = MotionProfile([Dwell(0.0, 1.0, 0.0), Dwell(1.0, 2.0, 5.0)])

# A mixed profile, continuous in x and v (not in a) across every knot and the wrap:
# rise 0 -> 0.1 m (cycloidal), dwell, fall at constant velocity, dwell.
MIXED = MotionProfile([
    CamSegment(0.0, 0.2, 0.0, 0.1, "cycloidal"),
    Dwell(0.2, 0.3, 0.1),
    CamSegment(0.3, 0.5, 0.1, 0.0, "modified_sine"),
    Dwell(0.5, 0.6, 0.0),
])


def test_period_and_knot_times():
    assert STEP.period == 2.0
    np.testing.assert_array_equal(STEP.knot_times, [0.0, 1.0, 2.0])
    assert MotionProfile([Dwell(1.0, 3.0, 0.0)], period=2.0).period == 2.0
    # a period equal to the span up to round-off is stored as the span itself
    p = MotionProfile([Dwell(0.0, 0.1 + 0.2, 0.0)], period=0.3)
    assert p.period == 0.1 + 0.2 and p.knot_times[-1] - p.knot_times[0] == p.period


def test_a_time_at_a_knot_belongs_to_the_segment_starting_there():
    s = STEP.evaluate(np.array([0.0, 0.999, 1.0, 1.5, 2.0]), wrap=False)
    np.testing.assert_array_equal(s.x, [0.0, 0.0, 5.0, 5.0, 5.0])   # t_n: the last segment
    # with the periodic wrap, t = 2 is t = 0 of the next cycle
    np.testing.assert_array_equal(STEP.evaluate([2.0, -1.0, 3.0, 4.5]).x, [0.0, 5.0, 5.0, 0.0])


def test_evaluate_returns_sample_of_the_input_shape():
    t = np.linspace(-0.3, 1.7, 12).reshape(3, 4)
    s = MIXED.evaluate(t)
    assert isinstance(s, MotionSample)
    for arr in (s.t, s.x, s.v, s.a, s.j):
        assert arr.shape == (3, 4)
    np.testing.assert_array_equal(s.t, t)
    scalar = MIXED.evaluate(0.1)
    assert scalar.x.shape == ()
    assert float(scalar.x) == pytest.approx(0.05)      # half-way up a cycloidal rise


def test_evaluate_matches_the_segments():
    t = np.linspace(0.0, 0.6, 61)
    s = MIXED.evaluate(t, wrap=False)
    for seg in MIXED.segments:
        m = (t >= seg.t0) & (t < seg.t1)
        x, v, a, j, _ = seg.evaluate_local(t[m] - seg.t0)
        np.testing.assert_array_equal(s.x[m], x)
        np.testing.assert_array_equal(s.j[m], j)


def test_wrap_is_periodic():
    t = np.linspace(0.0, 0.6, 37, endpoint=False)
    base = MIXED.evaluate(t)
    for k in (-3, -1, 1, 2, 10):
        other = MIXED.evaluate(t + k * 0.6)
        np.testing.assert_allclose(other.x, base.x, atol=1e-12)
        np.testing.assert_allclose(other.v, base.v, atol=1e-9)


def test_sample_excludes_the_endpoint():
    s = MIXED.sample(6)
    np.testing.assert_allclose(s.t, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    np.testing.assert_allclose(s.x, [0.0, 0.05, 0.1, 0.1, 0.05, 0.0], atol=1e-15)
    shifted = MotionProfile([Dwell(1.0, 3.0, 0.0)])
    np.testing.assert_array_equal(shifted.sample(4).t, [1.0, 1.5, 2.0, 2.5])


def test_one_sided_limits_and_the_periodic_wrap():
    left, right = STEP.one_sided(1)
    assert left.shape == (5,) and right.shape == (5,)
    assert (left[0], right[0]) == (0.0, 5.0)
    for i in (0, 2):     # knot 0 and knot n are the same instant of the cycle
        left, right = STEP.one_sided(i)
        assert (left[0], right[0]) == (5.0, 0.0)
    left, right = MIXED.one_sided(1)
    np.testing.assert_allclose(left[:2], [0.1, 0.0], atol=1e-15)
    np.testing.assert_array_equal(right, [0.1, 0.0, 0.0, 0.0, 0.0])


def test_discontinuities_of_a_step_include_the_wrap():
    found = STEP.discontinuities()
    assert found == [Discontinuity(0, 0.0, 0, 5.0, 0.0), Discontinuity(1, 1.0, 0, 0.0, 5.0)]
    assert found[0].jump == -5.0 and found[0].quantity == "position"


def test_discontinuities_by_order():
    # cycloidal and modified sine meet dwells with zero velocity and acceleration, but
    # with a jerk step: jerk jumps at every knot, nothing else does
    assert MIXED.discontinuities() == []
    jerks = MIXED.jerk_discontinuities()
    assert [d.knot_index for d in jerks] == [0, 1, 2, 3] and {d.order for d in jerks} == {3}
    assert jerks[0].quantity == "jerk"
    assert jerks[0].right == pytest.approx(0.1 * (2 * math.pi) ** 2 / 0.2 ** 3)
    # constant velocity into a dwell: velocity jumps at knot 1; x and v at the wrap
    ramp = MotionProfile([ConstantVelocity(0.0, 1.0, 0.0, 2.0), Dwell(1.0, 1.5, 2.0)])
    found = ramp.discontinuities()
    assert [(d.knot_index, d.order) for d in found] == [(0, 0), (0, 1), (1, 1)]
    assert (found[0].left, found[0].right) == (2.0, 0.0)
    assert (found[1].left, found[1].right) == (0.0, 2.0)
    assert (found[2].left, found[2].right) == (2.0, 0.0)


def test_discontinuity_tolerance_is_relative_to_the_order_scale():
    c0 = quintic_coefficients(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0)
    c1 = quintic_coefficients(1.0, 0.0, 0.0, 1e-7, 0.0, 0.0, 1.0)
    p = MotionProfile([PolynomialSegment(0.0, 1.0, c0), PolynomialSegment(1.0, 2.0, c1)])
    assert [(d.knot_index, d.order) for d in p.discontinuities(tol=1e-9)] == [(0, 0)]
    assert p.discontinuities(tol=1e-6) == []


def test_position_range_is_exact():
    # a quintic from 0 to 1 that starts and ends moving down undershoots 0 and
    # overshoots 1 inside the segment
    c = quintic_coefficients(0.0, -3.0, 0.0, 1.0, -3.0, 0.0, 1.0)
    p = MotionProfile([PolynomialSegment(0.0, 1.0, c), Dwell(1.0, 2.0, 1.0)])
    lo, hi = p.position_range()
    x = p.evaluate(np.linspace(0.0, 2.0, 400_001)).x
    assert hi > 1.0 and lo < 0.0
    assert lo <= x.min() and hi >= x.max()
    assert hi == pytest.approx(x.max(), abs=1e-9) and lo == pytest.approx(x.min(), abs=1e-9)
    assert MIXED.position_range() == (0.0, 0.1)


def test_position_range_ignores_round_off_but_not_small_values():
    # R-D-R: the quintics evaluate to 0.12000000000000012 and -2e-16 at their ends; the
    # range is the designed one, exactly
    rdr = MotionProfile.from_knots([[0.0, 0.0, 0.0, 8.56], [0.275, 0.12, 0.0, 0.0],
                                    [0.325, 0.12, 0.0, 0.0], [0.6, 0.0, 0.0, 8.56]])
    assert rdr.position_range() == (0.0, 0.12)
    # an open (non-periodic) motion of 1 nm: its end value is a genuine maximum
    lo, hi = MotionProfile.from_knots([[0.0, 0.0, 0.0, 0.0], [0.125, 1e-9, 0.0, 0.0]]).position_range()
    assert lo == 0.0 and hi == pytest.approx(1e-9, rel=1e-12)


# -- validation ----------------------------------------------------------------


@pytest.mark.parametrize("make, match", [
    (lambda: MotionProfile([]), r"^segments = \(\): needs at least one segment$"),
    (lambda: MotionProfile(5), r"^segments = 5: must be a sequence of segments$"),
    (lambda: MotionProfile([Dwell(0, 1, 0), (1, 2)]), r"^segments\[1\] = \(1, 2\): must be a PolynomialSegment"),
    (lambda: MotionProfile([Dwell(0, 1, 0), Dwell(1.5, 2, 0)]),
     r"^segments\[1\]\.t0 = 1\.5: must equal segments\[0\]\.t1 = 1 s \(segments must be contiguous"),
    (lambda: MotionProfile([Dwell(0, 1, 0), Dwell(0.5, 2, 0)]), r"^segments\[1\]\.t0 = 0\.5: must equal"),
    (lambda: MotionProfile([Dwell(0, 1, 0)], period=1.5),
     r"^period = 1\.5: must equal the span of the segments, 1 - 0 = 1 s$"),
    (lambda: MotionProfile([Dwell(0, 1, 0)], period=-1.0), r"^period = -1: must be > 0 s$"),
    (lambda: MotionProfile([Dwell(0, 1, 0)], period=np.nan), r"^period = nan: must be finite$"),
])
def test_profile_rejects_bad_segments(make, match):
    with pytest.raises(InputError, match=match):
        make()


def test_profile_messages_take_a_name_prefix():
    with pytest.raises(InputError, match=r"^cam\.segments\[1\]\.t0 = 1\.5: must equal cam\.segments\[0\]\.t1"):
        MotionProfile([Dwell(0, 1, 0), Dwell(1.5, 2, 0)], name="cam")
    with pytest.raises(InputError, match=r"^cam\.period = 3: must equal"):
        MotionProfile([Dwell(0, 1, 0)], period=3.0, name="cam")


def test_evaluate_and_helpers_reject_bad_arguments():
    with pytest.raises(InputError, match=r"^t\[1\] = nan: must be finite$"):
        STEP.evaluate([0.0, np.nan])
    with pytest.raises(InputError, match=r"^t\[0\]\[1\] = 2\.5: must lie in \[0, 2\] s \(or evaluate with wrap=True\)$"):
        STEP.evaluate([[0.0, 2.5]], wrap=False)
    with pytest.raises(InputError, match=r"^t = -0\.1: must lie in"):
        STEP.evaluate(-0.1, wrap=False)
    with pytest.raises(InputError, match=r"^t = \['now'\]: must be real numbers \[s\]$"):
        STEP.evaluate(["now"])
    for n in (0, -3, 2.5, True):
        with pytest.raises(InputError, match=r"^n = .*: must be a positive integer"):
            STEP.sample(n)
    for i in (-1, 3, 1.0):
        with pytest.raises(InputError, match=r"^knot_index = .*: must be an integer 0\.\.2$"):
            STEP.one_sided(i)
    with pytest.raises(InputError, match=r"^tol = 0: must be > 0$"):
        STEP.discontinuities(tol=0.0)


# -- knot tables (thesis section 2.3) ------------------------------------------

RR = [[0.000, 0.000, 0.00, 34.20],
      [0.112, 0.120, 0.00, -35.00],
      [0.180, 0.080, -0.80, 0.00],
      [0.230, 0.040, -0.80, 0.00],
      [0.300, 0.000, 0.00, 34.20]]


def test_from_knots_builds_quintics_of_eq_2_13():
    p = MotionProfile.from_knots(RR, period=0.3)
    assert len(p.segments) == 4 and all(isinstance(s, PolynomialSegment) for s in p.segments)
    expected = quintic_coefficients(0.12, 0.0, -35.0, 0.08, -0.8, 0.0, 0.180 - 0.112)
    np.testing.assert_array_equal(p.segments[1].coeffs, expected)
    np.testing.assert_array_equal(p.knot_times, [0.0, 0.112, 0.18, 0.23, 0.3])
    assert p.discontinuities() == []


@pytest.mark.parametrize("knots, match", [
    ([[0.0, 0, 0, 0], [0.112, 0, 0, 0], [0.1, 0, 0, 0]],
     r"^knots\[2\]\[0\] = 0\.1: knot times must increase \(previous 0\.112 s\)$"),
    ([[0.0, 0, 0, 0], [0.0, 0, 0, 0]], r"^knots\[1\]\[0\] = 0: knot times must increase \(previous 0 s\)$"),
    ([[0.0, 0, 0, 0], [0.1, 0, np.nan, 0]], r"^knots\[1\]\[2\] = nan: must be finite$"),
    ([[0.0, 0, 0, 0], [np.inf, 0, 0, 0]], r"^knots\[1\]\[0\] = inf: must be finite$"),
    ([[0.0, 0, 0, 0]], r"^knots = .*: needs at least 2 knots .*; got 1$"),
    ([[0.0, 0, 0], [1.0, 0, 0]], r"^knots = .*: must be a table of rows \(t \[s\], x \[m\], v \[m/s\], "
                                 r"a \[m/s\^2\]\); got shape \(2, 3\)$"),
    ([0.0, 1.0], r"must be a table of rows"),
    ([[0.0, 0, 0, 0], [1.0, 0, 0]], r"must be a table of rows"),          # ragged
    ([["a", 0, 0, 0], [1.0, 0, 0, 0]], r"must be a table of rows"),
])
def test_from_knots_rejects_bad_tables(knots, match):
    with pytest.raises(InputError, match=match):
        MotionProfile.from_knots(knots)


def test_from_knots_names_the_table_and_checks_the_period():
    bad = [[0.0, 0, 0, 0], [0.2, 0, 0, 0], [0.1, 0, 0, 0]]
    with pytest.raises(InputError, match=r"^motions\.rr\.knots\[2\]\[0\] = 0\.1: knot times must increase"):
        MotionProfile.from_knots(bad, name="motions.rr.knots")
    with pytest.raises(InputError, match=r"^period = 0\.31: must equal the span"):
        MotionProfile.from_knots(RR, period=0.31)
    with pytest.raises(InputError, match=r"^motions\.rr\.period = 0\.31: must equal the span"):
        MotionProfile.from_knots(RR, period=0.31, name="motions.rr.knots")
    with pytest.raises(InputError, match=r"^table\.period = 0\.31: must equal the span"):
        MotionProfile.from_knots(RR, period=0.31, name="table")


def test_from_knots_with_jerk_builds_jerk_continuous_septics():
    knots = [[0.0, 0.0, 0.0, 8.0, 100.0],
             [0.1, 0.05, 0.6, 0.0, -50.0],
             [0.25, 0.12, 0.0, -10.0, 0.0],
             [0.4, 0.0, 0.0, 8.0, 100.0]]
    p = MotionProfile.from_knots_with_jerk(knots)
    assert all(len(s.coeffs) == 8 for s in p.segments)
    for i, row in enumerate(knots):
        left, right = p.one_sided(i)
        np.testing.assert_allclose(right[:4], knots[i % 3][1:], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(left[:4], knots[i if i else 3][1:], rtol=1e-9, atol=1e-8)
    assert p.discontinuities() == [] and p.jerk_discontinuities(tol=1e-8) == []
    with pytest.raises(InputError, match=r"^knots = .*got shape \(4, 4\)$"):
        MotionProfile.from_knots_with_jerk([r[:4] for r in knots])
    with pytest.raises(InputError, match=r"^k\[1\]\[4\] = nan: must be finite$"):
        MotionProfile.from_knots_with_jerk([[0, 0, 0, 0, 0], [1, 0, 0, 0, np.nan]], name="k")


# -- properties ----------------------------------------------------------------


def _roundoff_bound(seg: PolynomialSegment, tau: float, order: int) -> float:
    """64 eps times the sum of the absolute Horner terms of derivative ``order`` at tau:
    the scale of the rounding error of evaluating it."""
    c = np.asarray(seg.coeffs)
    terms = [abs(c[i]) * math.perm(i, order) * abs(tau) ** (i - order) for i in range(order, len(c))]
    return 64 * np.finfo(float).eps * sum(terms)


@settings(max_examples=60, deadline=None)
@given(knot_tables())
def test_random_knots_are_met_and_continuous_to_roundoff(knots):
    p = MotionProfile.from_knots(knots)
    n = len(p.segments)
    for i in range(1, n):          # interior knots: both sides meet the table row
        left, right = p.one_sided(i)
        before, after = p.segments[i - 1], p.segments[i]
        for order in range(3):
            bound = _roundoff_bound(before, before.duration, order) + 1e-300
            assert abs(left[order] - knots[i, 1 + order]) <= bound
            assert right[order] == knots[i, 1 + order]          # c0, c1, 2 c2 at tau = 0
    left, _ = p.one_sided(n)
    for order in range(3):
        bound = _roundoff_bound(p.segments[-1], p.segments[-1].duration, order) + 1e-300
        assert abs(left[order] - knots[-1, 1 + order]) <= bound


@settings(max_examples=60, deadline=None)
@given(knot_tables(periodic=True), st.lists(st.floats(0.0, 1.0), min_size=1, max_size=20),
       st.integers(-3, 3))
def test_random_periodic_knots_wrap_periodically(knots, fractions, k):
    p = MotionProfile.from_knots(knots)
    assert p.discontinuities(tol=1e-9) == []
    t = knots[0, 0] + p.period * np.asarray(fractions)
    base, shifted = p.evaluate(t), p.evaluate(t + k * p.period)
    dense = p.sample(2000)
    for name in ("x", "v", "a"):
        scale = np.abs(getattr(dense, name)).max() + 1e-300
        np.testing.assert_allclose(getattr(shifted, name), getattr(base, name), atol=1e-8 * scale)


@settings(max_examples=40, deadline=None)
@given(knot_tables(width=5, periodic=True))
def test_random_jerk_knots_give_jerk_continuous_septics(knots):
    p = MotionProfile.from_knots_with_jerk(knots)
    n = len(p.segments)
    for i in range(n + 1):
        left, right = p.one_sided(i)
        before, after = p.segments[i - 1 if i else n - 1], p.segments[i % n]
        for o in range(4):
            # both sides meet the table row up to the round-off of the solve (eq. 2.11)
            # and of the evaluation, measured by the size of the Horner terms
            scale = (_roundoff_bound(before, before.duration, o) + _roundoff_bound(after, 0.0, o)
                     + 64 * np.finfo(float).eps * abs(knots[i % n, 1 + o]))
            assert abs(left[o] - knots[i % n, 1 + o]) <= scale
            assert abs(right[o] - knots[i % n, 1 + o]) <= scale
    assert p.discontinuities() == [] and p.jerk_discontinuities(tol=1e-8) == []


@settings(max_examples=60, deadline=None)
@given(knot_tables())
def test_random_position_range_encloses_a_dense_sample(knots):
    p = MotionProfile.from_knots(knots)
    lo, hi = p.position_range()
    x = p.evaluate(np.linspace(knots[0, 0], knots[-1, 0], 20_001), wrap=False).x
    span = np.abs(x).max() + 1e-300
    assert lo <= x.min() + 1e-12 * span and hi >= x.max() - 1e-12 * span
    # the sample misses the true extremes by at most ~ |a| (dt/2)^2 / 2
    dt = (knots[-1, 0] - knots[0, 0]) / 20_000
    a_max = np.abs(p.evaluate(np.linspace(knots[0, 0], knots[-1, 0], 20_001), wrap=False).a).max()
    assert x.min() - lo <= a_max * dt ** 2 + 1e-12 * span
    assert hi - x.max() <= a_max * dt ** 2 + 1e-12 * span


@st.composite
def cam_profiles(draw):
    """Rises and falls by random cam laws between random levels, with dwells between,
    returning to the start level: continuous in x and v everywhere."""
    laws = sorted(CAM_LAWS)
    n = draw(st.integers(1, 4))
    levels = [draw(st.floats(-0.1, 0.1)) for _ in range(n)]
    levels.append(levels[0])
    t, segs, used = 0.0, [], []
    for i in range(n):
        h = draw(st.floats(0.01, 0.3))
        law = draw(st.sampled_from(laws))
        used.append(law)
        segs.append(CamSegment(t, t + h, levels[i], levels[i + 1], law))
        t += h
        if draw(st.booleans()):
            segs.append(Dwell(t, t + 0.05, levels[i + 1]))
            t += 0.05
    return MotionProfile(segs), used


@settings(max_examples=60, deadline=None)
@given(cam_profiles())
def test_random_cam_profiles_jump_in_acceleration_only_at_simple_harmonic_ends(case):
    p, used = case
    found = p.discontinuities()
    assert {d.order for d in found} <= {2}
    sh_segments = {i for i, s in enumerate(p.segments)
                   if isinstance(s, CamSegment) and s.law == "simple_harmonic" and s.x0 != s.x1}
    n = len(p.segments)
    for d in found:       # every acceleration jump touches a simple harmonic rise or fall
        assert d.knot_index in sh_segments or (d.knot_index - 1) % n in sh_segments
    lo, hi = p.position_range()
    x = p.sample(4000).x
    assert lo <= x.min() + 1e-15 and hi >= x.max() - 1e-15
