"""Inverse kinematics of sampled slider motions (thesis section 3.2.1): crank angle, speed and
acceleration, branches over several revolutions, dead-centre limits, dwells, reversals."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hymac.errors import FeasibilityError, InputError
from hymac.linkage import CrankMotion, SliderCrank

from .helpers import quintic_motion, slider_from_crank, wobbly_crank

RIG = SliderCrank.thesis_rig()
# thesis-rig.toml [motions.*] knots (t, x, v, a); see that file for the inferred knot times
RR = [[0, 0, 0, 34.2], [0.112, 0.12, 0, -35], [0.18, 0.08, -0.8, 0], [0.23, 0.04, -0.8, 0], [0.3, 0, 0, 34.2]]
RDR = [[0, 0, 0, 8.56], [0.275, 0.12, 0, 0], [0.325, 0.12, 0, 0], [0.6, 0, 0, 8.56]]


def _crank_case(sc, per_rev=720, revs=3, b=0.3, w=20.0):
    """A non-uniform forward crank motion whose outer dead centres fall on samples."""
    to, _ = sc.dead_centres
    T = 2 * np.pi / w
    t = np.linspace(0.0, revs * T, revs * per_rev + 1)
    th, thd, thdd, thddd = wobbly_crank(t, to, w, b, T)
    return t, th, thd, thdd, slider_from_crank(sc, th, thd, thdd, thddd)


@pytest.mark.parametrize("offset", [0.0, 0.02, -0.035])
def test_recovers_a_synthetic_crank_motion_over_several_revolutions(offset):
    sc = SliderCrank(0.06, 0.2, offset)
    t, th, thd, thdd, (x, v, a, j) = _crank_case(sc, per_rev=360)
    m = sc.inverse_kinematics(t, x, v, a, j)
    assert isinstance(m, CrankMotion) and m.method == "analytic"
    np.testing.assert_allclose(m.theta, th, atol=1e-12)
    # 1e-9 of the scale, plus what one ulp of x costs next to a dead centre (the inner one
    # falls between samples here): relative e / (x'' d^2) in th_dot, e w^2 / (x'' d^3) in th_ddot
    to, ti = sc.dead_centres
    d = np.minimum(np.abs((th - ti + np.pi) % (2 * np.pi) - np.pi), np.abs((th - to + np.pi) % (2 * np.pi) - np.pi))
    d = np.maximum(d, 1e-3)         # no sample is closer than that except exactly on one
    e = np.finfo(float).eps * sc.stroke / abs(sc.ratio_derivative(ti))
    assert (np.abs(m.omega - thd) <= 1e-9 * np.abs(thd).max() + np.abs(thd) * e / d ** 2).all()
    assert (np.abs(m.alpha - thdd) <= 1e-9 * np.abs(thdd).max() + thd ** 2 * e / d ** 3).all()
    assert np.median(np.abs(m.alpha - thdd)) < 1e-11 * np.abs(thdd).max()
    assert m.revolutions == pytest.approx(3.0, abs=1e-12)
    assert not m.singular.any()
    passes = [(e.dead_centre, e.kind) for e in m.dead_centres]
    assert passes == [("outer", "passed"), ("inner", "passed")] * 3 + [("outer", "passed")]
    assert np.all(np.diff(m.theta) > 0)


def test_samples_exactly_at_the_dead_centres_use_the_limits():
    """In line, both dead centres fall on samples (theta = k pi at t = k T / 2): there
    v = 0 = x', and th_dot = sqrt(a / x''), th_ddot = (j - x''' th_dot^3) / (3 x'' th_dot)."""
    sc = SliderCrank(0.06, 0.2)
    t, th, thd, thdd, (x, v, a, j) = _crank_case(sc, per_rev=720)
    at_dc = np.flatnonzero(np.isin(np.round(th / np.pi, 9), np.arange(7)))
    assert at_dc.size == 7
    m = sc.inverse_kinematics(t, x, v, a, j)
    np.testing.assert_allclose(m.omega[at_dc], thd[at_dc], rtol=1e-12)
    np.testing.assert_allclose(m.alpha[at_dc], thdd[at_dc], atol=1e-9 * np.abs(thdd).max())
    np.testing.assert_allclose(m.alpha, thdd, atol=1e-8 * np.abs(thdd).max())
    # without the jerk it is estimated from a: exact elsewhere, approximate at the dead centres
    m2 = sc.inverse_kinematics(t, x, v, a)
    np.testing.assert_array_equal(np.delete(m2.alpha, at_dc), np.delete(m.alpha, at_dc))
    np.testing.assert_allclose(m2.alpha[at_dc], thdd[at_dc], atol=1e-3 * np.abs(thdd).max())


def test_dead_centres_between_samples_offset():
    sc = SliderCrank(0.06, 0.2, 0.03)
    t, th, thd, thdd, (x, v, a, j) = _crank_case(sc, per_rev=97, revs=4)
    m = sc.inverse_kinematics(t, x, v, a, j)
    np.testing.assert_allclose(m.theta, th, atol=1e-11)
    np.testing.assert_allclose(m.omega, thd, atol=1e-9 * np.abs(thd).max())
    inner = [e for e in m.dead_centres if e.dead_centre == "inner"]
    assert len(inner) == 4
    to, ti = sc.dead_centres
    for k, e in enumerate(inner):   # estimated passage instants match the crank motion
        i = np.searchsorted(t, e.time)
        assert th[i - 1] < ti + 2 * np.pi * k < th[i]


@pytest.mark.parametrize("rpm", [200.0, 100.0])
def test_constant_crank_speed(rpm):
    """Constant crank speed w: the slider starts at x = 0 with a = r w^2 (1 + r/l) (thesis
    table 2.1/2.2, section 2.3.2: 34.2 m/s^2 at 200 rpm, 8.56 at 100 rpm), and the inverse
    returns exactly w, alpha = 0."""
    w = rpm * np.pi / 30
    t = np.linspace(0, 2 * 2 * np.pi / w, 721)
    th = w * t
    x, v, a, j = slider_from_crank(RIG, th, w + 0 * t, 0 * t, 0 * t)
    assert a[0] == pytest.approx({200.0: 34.2, 100.0: 8.56}[rpm], rel=1e-3)
    m = RIG.inverse_kinematics(t, x, v, a, j)
    np.testing.assert_allclose(m.omega, w, rtol=1e-10)
    np.testing.assert_allclose(m.alpha, 0.0, atol=1e-8 * w * w)
    assert m.revolutions == pytest.approx(2.0)


def test_thesis_rr_motion_starts_at_200_rpm_and_turns_once_per_cycle():
    t = np.arange(0, 3 * 0.3 - 1e-12, 0.3 / 180)
    x, v, a, j = quintic_motion(np.array(RR), t % 0.3)
    m = RIG.inverse_kinematics(t, x, v, a, j)
    assert m.omega[0] * 30 / np.pi == pytest.approx(200.0, rel=1e-3)   # "crank ~200 rpm"
    k = np.flatnonzero(np.isclose(t, 0.3))[0]
    assert m.theta[k] == pytest.approx(2 * np.pi, abs=1e-12)
    assert m.theta[2 * k] == pytest.approx(4 * np.pi, abs=1e-12)
    assert (m.omega > 0).all()
    np.testing.assert_allclose(RIG.position(m.theta), x, atol=1e-15)
    np.testing.assert_allclose(RIG.ratio(m.theta) * m.omega, v, atol=1e-12)


def _rdr(dt, t_end=0.6):
    t = np.arange(0.0, t_end + 1e-12, dt)
    return t, quintic_motion(np.array(RDR), t)


def test_dwell_at_the_inner_dead_centre_is_singular_and_crank_stands_still():
    t, (x, v, a, j) = _rdr(0.6 / 180)
    m = RIG.inverse_kinematics(t, x, v, a, j)
    kinds = [(e.dead_centre, e.kind) for e in m.dead_centres]
    assert kinds == [("outer", "passed"), ("inner", "dwell_entered"), ("inner", "dwell_left"),
                     ("outer", "passed")]
    dwell = (t >= 0.275) & (t <= 0.325)
    np.testing.assert_array_equal(m.omega[dwell], 0.0)
    np.testing.assert_allclose(m.theta[dwell], np.pi, atol=1e-12)
    sing = np.flatnonzero(m.singular)
    assert t[sing] == pytest.approx([t[dwell][0], t[dwell][-1]])
    np.testing.assert_array_equal(m.alpha[sing], 0.0)
    assert np.isfinite(m.alpha).all()
    assert m.theta[-1] == pytest.approx(2 * np.pi, abs=1e-12) and m.revolutions == pytest.approx(1.0)
    # the knot sample t = 0.275 carries the dwell side's jerk (0): it is found singular anyway
    t2 = np.sort(np.append(t, 0.275))
    m2 = RIG.inverse_kinematics(t2, *quintic_motion(np.array(RDR), t2))
    assert m2.singular[np.flatnonzero(t2 == 0.275)[0]]


def test_peak_crank_acceleration_at_a_dwell_grows_like_dt_to_minus_half():
    """Entering a dwell with jerk j0: x_dc - x ~ j0 tau^3 / 6, so the crank angle from the
    dead centre ~ tau^1.5 and th_ddot ~ tau^-0.5: the sampled peak grows like dt^-0.5."""
    peaks, steps = [], [1e-3, 1e-4, 1e-5]
    for dt in steps:
        t = 0.275 - dt * np.arange(200, -1, -1)         # samples up to the dwell, ending on it
        x, v, a, j = quintic_motion(np.array(RDR), t)
        m = RIG.inverse_kinematics(t, x, v, a, j)
        assert m.singular[-1] and not m.singular[:-1].any()
        peaks.append(np.abs(m.alpha).max())
    slope = np.polyfit(np.log(steps), np.log(peaks), 1)[0]
    assert slope == pytest.approx(-0.5, abs=0.02)


def test_crank_reverses_when_the_slider_turns_short_of_a_dead_centre():
    """Crank oscillating inside the rise branch (never reaching a dead centre): the slider
    reverses, the crank reverses and stays on its branch, including a turn only 0.05 rad
    (75 um of slider travel) from the outer dead centre."""
    sc = SliderCrank(0.06, 0.2, 0.01)
    to, ti = sc.dead_centres
    t = np.linspace(0, 2.0, 2001)
    w = 2 * np.pi                   # turning points at to + 0.05 and ti - 0.45
    mid, amp = 0.5 * ((to + 0.05) + (ti - 0.45)), 0.5 * ((ti - 0.45) - (to + 0.05))
    th = mid - amp * np.cos(w * t)
    thd, thdd, thddd = amp * w * np.sin(w * t), amp * w ** 2 * np.cos(w * t), -amp * w ** 3 * np.sin(w * t)
    x, v, a, j = slider_from_crank(sc, th, thd, thdd, thddd)
    m = sc.inverse_kinematics(t, x, v, a, j)
    np.testing.assert_allclose(m.theta, th, atol=1e-11)
    np.testing.assert_allclose(m.omega, thd, atol=1e-8 * np.abs(thd).max())
    np.testing.assert_allclose(m.alpha, thdd, atol=1e-7 * np.abs(thdd).max())
    rev = [e for e in m.dead_centres if e.kind == "reversed"]
    assert [e.dead_centre for e in rev] == ["inner", "outer", "inner"]
    assert [e.time for e in rev] == pytest.approx([0.5, 1.0, 1.5], abs=1e-9)
    assert rev[1].gap == pytest.approx(sc.position(to + 0.05), rel=1e-9)
    assert rev[0].gap == pytest.approx(sc.stroke - sc.position(ti - 0.45), rel=1e-9)
    assert rev[1].gap > 100 * rev[1].tolerance
    assert not any(e.kind == "passed" for e in m.dead_centres)


def test_crank_swinging_through_a_dead_centre_passes_it_backwards_too():
    """theta = A sin(w t): the crank passes the outer dead centre forward and backward; the
    slider has a minimum there each time and turns back at x(A) in between."""
    t = np.linspace(0, 2.0, 1601)
    A, w = 1.2, 2 * np.pi
    th, thd = A * np.sin(w * t), A * w * np.cos(w * t)
    thdd, thddd = -A * w ** 2 * np.sin(w * t), -A * w ** 3 * np.cos(w * t)
    x, v, a, j = slider_from_crank(RIG, th, thd, thdd, thddd)
    m = RIG.inverse_kinematics(t, x, v, a, j)
    np.testing.assert_allclose(m.theta, th, atol=1e-12)
    np.testing.assert_allclose(m.omega, thd, atol=1e-9 * A * w)
    np.testing.assert_allclose(m.alpha, thdd, atol=1e-8 * A * w * w)
    assert m.revolutions == pytest.approx(0.0, abs=1e-12)


def test_finite_difference_routes_converge_at_their_order():
    """The thesis' numerical differentiation (forward, backward, central, five-point) on a
    periodic sampled motion: errors fall like dt, dt, dt^2, dt^4."""
    sc = SliderCrank(0.06, 0.2, 0.01)
    to, _ = sc.dead_centres
    w, b = 20.0, 0.3
    T = 2 * np.pi / w
    errs = {}
    for n in (180, 360):
        t = np.arange(n) * T / n
        th, thd, thdd, thddd = wobbly_crank(t, to, w, b, T)
        xs = slider_from_crank(sc, th, thd, thdd, thddd)
        for meth in ("forward", "backward", "central", "five-point"):
            m = sc.inverse_kinematics(t, *xs, method=meth, periodic=True)
            assert m.method == meth
            np.testing.assert_allclose(m.theta, th, atol=1e-12)
            errs[meth, n] = (np.abs(m.omega - thd).max(), np.abs(m.alpha - thdd).max())
    for meth, order in (("forward", 1), ("backward", 1), ("central", 2), ("five-point", 4)):
        for k in range(2):
            ratio = errs[meth, 180][k] / errs[meth, 360][k]
            assert ratio == pytest.approx(2 ** order, rel=0.15), (meth, k, ratio)


def test_finite_differences_non_periodic_and_uniform_step_required():
    t, (x, v, a, j) = _rdr(0.6 / 180)
    m = RIG.inverse_kinematics(t, x, v, a, j, method="central")
    assert np.isfinite(m.omega).all() and np.isfinite(m.alpha).all()
    ref = RIG.inverse_kinematics(t, x, v, a, j)
    np.testing.assert_array_equal(m.theta, ref.theta)
    tt = t.copy()
    tt[5] += 1e-4
    with pytest.raises(InputError, match=r"motion\.t.*uniformly spaced"):
        RIG.inverse_kinematics(tt, x, v, a, j, method="five-point")


def test_motion_outside_the_stroke_is_infeasible():
    t, (x, v, a, j) = _rdr(0.6 / 180)
    x = x.copy()
    x[100] = 0.1200005
    with pytest.raises(FeasibilityError, match=r"motion\.x = 0\.12.*at t = 0\.333333 s lies outside the stroke"):
        RIG.inverse_kinematics(t, x, v, a, j)
    x[100] = -1e-6
    with pytest.raises(FeasibilityError, match=r"motion\.x = -1e-06"):
        RIG.inverse_kinematics(t, x, v, a, j)


def test_reaching_a_dead_centre_at_speed_is_infeasible():
    # slider driven linearly into the inner dead centre and back
    t = np.linspace(0, 1, 101)
    x = 0.12 - 0.1 * np.abs(t - 0.5)
    v = np.where(t < 0.5, 0.1, -0.1)
    with pytest.raises(FeasibilityError, match=r"motion\.v = -0\.1: at t = 0\.5 s the slider is at the inner dead centre"):
        RIG.inverse_kinematics(t, x, v, 0 * t)
    # between samples: every sample is inside, but the slider turns 0.1 um beyond the dead centre
    t = np.linspace(0.4, 0.6, 100)
    x = 0.1200001 - 0.5 * (t - 0.5) ** 2
    assert x.max() < 0.12
    with pytest.raises(FeasibilityError, match=r"motion\.x = 0\.12: the slider turns at t = 0\.5 s .*beyond the inner dead centre by 1e-07 m"):
        RIG.inverse_kinematics(t, x, -(t - 0.5), -1 + 0 * t)


def test_resting_at_a_dead_centre_with_outward_acceleration_is_infeasible():
    t = np.linspace(0, 0.1, 11)
    with pytest.raises(FeasibilityError, match=r"motion\.a = -3: at t = 0 s the slider rests at the outer"):
        RIG.inverse_kinematics(t, 0 * t, 0 * t, -3 + 0 * t)


def test_bad_sample_arrays_raise_input_errors():
    t = np.linspace(0, 1, 11)
    z = np.zeros(11)
    with pytest.raises(InputError, match=r"motion\.x = nan: must be finite"):
        RIG.inverse_kinematics(t, np.where(t > 0.5, np.nan, 0.01), z, z)
    with pytest.raises(InputError, match=r"motion\.t.*strictly increasing"):
        RIG.inverse_kinematics(t[::-1], z + 0.01, z, z)
    with pytest.raises(InputError, match=r"motion\.v = \(10,\): must have the shape of t"):
        RIG.inverse_kinematics(t, z + 0.01, z[:-1], z)
    with pytest.raises(InputError, match=r"method = 'spline'"):
        RIG.inverse_kinematics(t, z + 0.01, z, z, method="spline")
    with pytest.raises(InputError, match=r"dead_centre_tol = -1"):
        RIG.inverse_kinematics(t, z + 0.01, z, z, dead_centre_tol=-1.0)


def test_slider_at_rest_in_mid_stroke_keeps_the_crank_still():
    t = np.linspace(0, 1, 11)
    m = RIG.inverse_kinematics(t, 0.05 + 0 * t, 0 * t, 0 * t)
    np.testing.assert_array_equal(m.omega, 0.0)
    np.testing.assert_array_equal(m.alpha, 0.0)
    assert m.theta[0] == pytest.approx(RIG.crank_angle(0.05)) and m.dead_centres == []


RRD = [[0, 0, 0, 8.56], [0.1, 0.034, 0.64, 0], [0.12, 0.047, 0.64, 0], [0.33, 0.12, 0, -14],
       [0.54, 0, 0, 0], [0.6, 0, 0, 0]]


def test_thesis_rrd_dwell_at_the_outer_dead_centre():
    t = np.arange(0, 2 * 0.6 - 1e-12, 0.6 / 180)
    x, v, a, j = quintic_motion(np.array(RRD), t % 0.6)
    m = RIG.inverse_kinematics(t, x, v, a, j)
    dwell = ((t % 0.6) >= 0.54 - 1e-12)
    np.testing.assert_array_equal(m.omega[dwell], 0.0)
    np.testing.assert_allclose(m.theta[dwell & (t < 0.6)], 2 * np.pi, atol=1e-12)
    np.testing.assert_allclose(m.theta[dwell & (t > 0.6)], 4 * np.pi, atol=1e-12)
    kinds = [(round(e.time, 9), e.dead_centre, e.kind) for e in m.dead_centres]
    assert kinds[:4] == [(0.0, "outer", "passed"), (0.33, "inner", "passed"),
                         (0.54, "outer", "dwell_entered"), (round(t[dwell][dwell.sum() // 2 - 1], 9), "outer", "dwell_left")]
    assert m.singular[np.isclose(t, 0.54)].all()
    # the cycle restarts from rest with a = 8.56 m/s^2: the crank speed jumps from 0 to
    # sqrt(a / x''_dc), an unbounded acceleration, flagged on the last dwell sample
    k = np.flatnonzero(np.isclose(t, 0.6))[0]
    assert m.omega[k] == pytest.approx(np.sqrt(8.56 / RIG.ratio_derivative(0.0)))
    assert m.singular[k - 1]
    assert m.revolutions == pytest.approx(2.0)


def test_starting_on_the_return_branch_and_at_the_inner_dead_centre():
    sc = SliderCrank(0.06, 0.2, 0.02)
    to, ti = sc.dead_centres
    w = 15.0
    for th0 in (ti + 0.7, ti):
        t = np.linspace(0, 0.5, 501)
        th = th0 + w * t
        x, v, a, j = slider_from_crank(sc, th, w + 0 * t, 0 * t, 0 * t)
        m = sc.inverse_kinematics(t, x, v, a, j)
        np.testing.assert_allclose(m.theta, th, atol=1e-11)
        np.testing.assert_allclose(m.omega, w, rtol=1e-8)


def test_thesis_numerical_route_at_the_thesis_step():
    """R-R with the thesis' dt = 1.66666 ms (180 points a cycle, section 3.2.1, fig. 3.2):
    the difference formulas agree with the analytic crank motion, five-point best."""
    t = np.arange(180) * 0.3 / 180
    xs = quintic_motion(np.array(RR), t)
    an = RIG.inverse_kinematics(t, *xs)
    err = {}
    for meth in ("forward", "backward", "central", "five-point"):
        m = RIG.inverse_kinematics(t, *xs, method=meth, periodic=True)
        np.testing.assert_array_equal(m.theta, an.theta)
        err[meth] = (np.abs(m.omega - an.omega).max() / np.abs(an.omega).max(),
                     np.abs(m.alpha - an.alpha).max() / np.abs(an.alpha).max())
    assert err["five-point"][0] < 1e-3 and err["five-point"][1] < 0.1
    assert err["five-point"][0] < err["central"][0] < err["forward"][0]
    assert err["forward"][0] < 0.02


@st.composite
def crank_cases(draw):
    r = draw(st.floats(0.01, 0.3))
    y = draw(st.floats(-1.5, 1.5)) * r
    l = (r + abs(y)) * draw(st.floats(1.1, 6.0))
    b = draw(st.floats(0.0, 0.8))          # b k < w: the crank keeps turning forward
    phase = draw(st.floats(0.0, 2 * np.pi))
    n = draw(st.integers(50, 400))
    return SliderCrank(r, l, y), b, phase, n


@settings(max_examples=60, deadline=None)
@given(crank_cases())
def test_inverse_round_trip_random_linkages(case):
    sc, b, phase, n = case
    w, T = 10.0, 2 * np.pi / 10.0
    t = np.linspace(0, 2.5 * T, n)
    th, thd, thdd, thddd = wobbly_crank(t, phase, w, b, T)
    x, v, a, j = slider_from_crank(sc, th, thd, thdd, thddd)
    m = sc.inverse_kinematics(t, x, v, a, j)
    # x -> theta -> x to round-off; theta itself up to the conditioning at the dead centres
    np.testing.assert_allclose(sc.position(m.theta), x, atol=32 * np.finfo(float).eps * sc.stroke)
    to, ti = sc.dead_centres
    c2 = min(abs(sc.ratio_derivative(to)), abs(sc.ratio_derivative(ti)))
    shift = 2 * np.pi * np.rint((m.theta[0] - th[0]) / (2 * np.pi))    # base revolution of sample 0
    assert to - np.pi <= m.theta[0] <= to + 2 * np.pi
    np.testing.assert_allclose(m.theta - shift, th, atol=1e-11 + 8 * np.sqrt(np.finfo(float).eps * sc.stroke / c2))
    assert m.revolutions == pytest.approx((th[-1] - th[0]) / (2 * np.pi), abs=1e-6)
    far = np.abs(sc.ratio(th)) > 0.05 * sc.crank_radius
    np.testing.assert_allclose(m.omega[far], thd[far], rtol=1e-9)


def test_the_dead_centre_tolerance_decides_passage_or_reversal():
    """A crank turning back 1e-4 rad before the outer dead centre moves the slider to within
    x(1e-4) = 0.4 nm of it.  With the default tolerance (1e-9 stroke = 0.12 nm) that is a
    crank reversal; with dead_centre_tol = 1 nm the samples say the dead centre was reached."""
    t = np.linspace(0, 1, 1001)
    w = 2 * np.pi
    A = 0.5 * (np.pi / 2 - 1e-4)
    th = 1e-4 + A + A * np.cos(w * t)                       # pi/2 -> 1e-4 (t = 0.5) -> pi/2
    x, v, a, j = slider_from_crank(RIG, th, -A * w * np.sin(w * t), -A * w * w * np.cos(w * t),
                                   A * w ** 3 * np.sin(w * t))
    assert x.min() == pytest.approx(RIG.position(1e-4))
    m = RIG.inverse_kinematics(t, x, v, a, j)
    assert [(e.time, e.kind) for e in m.dead_centres] == [(0.5, "reversed")]
    # the slider starts by falling, so (forward convention) the crank starts on the return
    # branch: the mirror image 2 pi - theta of the generating motion
    np.testing.assert_allclose(m.theta, 2 * np.pi - th, atol=1e-9)
    m2 = RIG.inverse_kinematics(t, x, v, a, j, dead_centre_tol=1e-9)
    assert [(e.dead_centre, e.kind) for e in m2.dead_centres] == [("outer", "passed")]
    assert m2.theta[-1] == pytest.approx(2 * np.pi + np.pi / 2, abs=1e-3)   # went on forward
    assert m2.revolutions == pytest.approx(0.5, abs=1e-3)


def test_rounded_positions_need_a_matching_tolerance():
    """x tabulated to 0.1 um: next to the dead centres x reads 0 while v does not."""
    t = np.arange(0, 0.3, 1e-5)
    x, v, a, j = quintic_motion(np.array(RR), t)
    xr = np.round(x, 7)
    assert (xr[1:5] == 0).all() and (v[1:5] > 0).all()
    with pytest.raises(FeasibilityError, match=r"motion\.v.*give a dead_centre_tol"):
        RIG.inverse_kinematics(t, xr, v, a, j)
    m = RIG.inverse_kinematics(t, xr, v, a, j, dead_centre_tol=1e-7)
    ref = RIG.inverse_kinematics(t, x, v, a, j)
    kinds = [(e.dead_centre, e.kind) for e in m.dead_centres]
    assert kinds[:2] == [(e.dead_centre, e.kind) for e in ref.dead_centres] == [("outer", "passed"), ("inner", "passed")]
    assert kinds[2:] == [("outer", "passed")]       # the last samples read x = 0 as well
    np.testing.assert_allclose(m.theta, ref.theta, atol=0.01)


@st.composite
def rest_to_rest_cases(draw):
    r = draw(st.floats(0.01, 0.3))
    y = draw(st.floats(-1.5, 1.5)) * r
    l = (r + abs(y)) * draw(st.floats(1.1, 6.0))
    t_rise = draw(st.floats(0.1, 0.5))
    dwell = draw(st.floats(0.02, 0.2))
    t_ret = draw(st.floats(0.1, 0.5))
    dwell2 = draw(st.floats(0.02, 0.2))
    n = draw(st.integers(100, 1500))
    return SliderCrank(r, l, y), (t_rise, dwell, t_ret, dwell2), n


@settings(max_examples=40, deadline=None)
@given(rest_to_rest_cases())
def test_rest_to_rest_cycles_dwell_at_both_dead_centres(case):
    """3-4-5 rise, dwell, 3-4-5 return, dwell, twice: every dead-centre visit is a dwell
    entered and left with non-zero jerk (singular), the crank turns forward only, once a
    cycle, and reproduces x and v."""
    sc, (t1, d1, t2, d2), n = case
    h = sc.stroke
    T = t1 + d1 + t2 + d2
    knots = np.array([[0, 0, 0, 0], [t1, h, 0, 0], [t1 + d1, h, 0, 0], [t1 + d1 + t2, 0, 0, 0], [T, 0, 0, 0]])
    t = np.linspace(0, 2 * T, n)
    x, v, a, j = quintic_motion(knots, t % T)
    m = sc.inverse_kinematics(t, x, v, a, j)
    assert np.all(np.diff(m.theta) >= -1e-12)
    assert m.revolutions == pytest.approx(2.0, abs=1e-9)
    ev = m.dead_centres
    assert {e.kind for e in ev} == {"dwell_entered", "dwell_left"}
    for e0, e1 in zip(ev[:-1], ev[1:]):         # entered -> left at the same dead centre,
        if e0.kind == "dwell_entered":          # left -> entered at the other one
            assert (e1.kind, e1.dead_centre) == ("dwell_left", e0.dead_centre)
        else:
            assert e1.kind == "dwell_entered" and e1.dead_centre != e0.dead_centre
    assert len(ev) >= 6
    np.testing.assert_allclose(sc.position(m.theta), x, atol=64 * np.finfo(float).eps * h)
    moving = np.abs(sc.ratio(m.theta)) > 1e-3 * sc.crank_radius
    np.testing.assert_allclose(sc.ratio(m.theta[moving]) * m.omega[moving], v[moving], rtol=1e-9, atol=1e-12 * h / T)
    sing = set(t[m.singular])
    assert {e.time for e in ev} <= sing <= {e.time for e in ev} | {t[0], t[-1]}
    assert (m.omega[m.singular] == 0).all() and (m.alpha[m.singular] == 0).all()


def test_offset_dead_centre_samples_use_the_limits():
    """Offset linkage with samples placed exactly at the inner dead-centre instants (found by
    root finding): th_dot and th_ddot there from the limits, to 1e-9."""
    from scipy.optimize import brentq

    sc = SliderCrank(0.06, 0.2, 0.02)
    to, ti = sc.dead_centres
    w, b = 20.0, 0.3
    T = 2 * np.pi / w
    grid = np.linspace(0, 3 * T, 3 * 360 + 1)
    f = lambda tt, k: wobbly_crank(tt, to, w, b, T)[0] - (ti + 2 * np.pi * k)  # noqa: E731
    t_dc = np.array([brentq(f, k * T, (k + 1) * T, args=(k,), xtol=1e-15) for k in range(3)])
    keep = np.min(np.abs(grid[:, None] - t_dc[None, :]), axis=1) > 0.25 * (grid[1] - grid[0])
    t = np.sort(np.concatenate([grid[keep], t_dc]))
    th, thd, thdd, thddd = wobbly_crank(t, to, w, b, T)
    x, v, a, j = slider_from_crank(sc, th, thd, thdd, thddd)
    m = sc.inverse_kinematics(t, x, v, a, j)
    at = np.isin(t, t_dc)
    assert at.sum() == 3
    assert np.all(sc.stroke - x[at] <= 2 * np.finfo(float).eps * sc.stroke)
    np.testing.assert_allclose(m.omega[at], thd[at], rtol=1e-9)
    np.testing.assert_allclose(m.alpha[at], thdd[at], atol=1e-9 * np.abs(thdd).max())
    np.testing.assert_allclose(m.theta[at], ti + 2 * np.pi * np.arange(3), atol=1e-7)
