"""Forward kinematics and the half-angle inverse of the slider-crank (thesis eq. (3.1)-(3.5))."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hymac.linkage import SliderCrank
from hymac.linkage import kinematics as kin

EPS = np.finfo(float).eps


@st.composite
def linkages(draw):
    """Random assembled slider-cranks: r > 0, l > r + |y|."""
    r = draw(st.floats(0.005, 0.5))
    y = draw(st.floats(-2.0, 2.0)) * r
    l = (r + abs(y)) * draw(st.floats(1.05, 8.0))
    return SliderCrank(r, l, y)


def naive_position(theta, r, l, y):
    s_max = np.sqrt((l + r) ** 2 - y ** 2)
    return s_max - r * np.cos(theta) - np.sqrt(l ** 2 - (y - r * np.sin(theta)) ** 2)


@settings(max_examples=200, deadline=None)
@given(linkages(), st.floats(-20.0, 20.0))
def test_position_matches_the_constraint_equations(sc, theta):
    r, l, y = sc.crank_radius, sc.rod_length, sc.offset
    x = sc.position(theta)
    assert 0.0 <= x <= sc.stroke
    assert x == pytest.approx(naive_position(theta, r, l, y), abs=8 * EPS * (l + r))
    # eq. (3.2): the rod closes the loop with length l at height y
    phi = sc.coupler_angle(theta)
    assert r * np.sin(theta) + l * np.sin(phi) == pytest.approx(y, abs=8 * EPS * (l + r))
    s = np.sqrt((l + r) ** 2 - y ** 2) - x
    assert np.hypot(s - r * np.cos(theta), y - r * np.sin(theta)) == pytest.approx(l, rel=1e-12)


def test_in_line_position_is_eq_3_1_and_stroke_is_2r():
    sc = SliderCrank(0.06, 0.2)
    th = np.linspace(-7, 7, 1001)
    x31 = 0.06 + 0.2 - 0.06 * np.cos(th) - np.sqrt(0.2 ** 2 - (0.06 * np.sin(th)) ** 2)
    np.testing.assert_allclose(sc.position(th), x31, atol=1e-16)
    assert sc.stroke == 0.12
    assert sc.position(0.0) == 0.0 and sc.position(np.pi) == 0.12
    assert sc.dead_centres == (0.0, np.pi)


@settings(max_examples=100, deadline=None)
@given(linkages())
def test_dead_centres_are_the_extremes(sc):
    to, ti = sc.dead_centres
    assert sc.position(to) == pytest.approx(0.0, abs=4 * EPS * sc.stroke)
    assert sc.position(ti) == pytest.approx(sc.stroke, abs=4 * EPS * sc.stroke)
    assert abs(sc.ratio(to)) < 1e-12 * sc.crank_radius and abs(sc.ratio(ti)) < 1e-12 * sc.crank_radius
    assert sc.ratio_derivative(to) > 0 > sc.ratio_derivative(ti)
    th = np.linspace(to, to + 2 * np.pi, 2001)
    x = sc.position(th)
    assert x.min() >= 0 and x.max() <= sc.stroke
    rise = (th > to + 1e-9) & (th < ti - 1e-9)
    ret = (th > ti + 1e-9) & (th < to + 2 * np.pi - 1e-9)
    assert (sc.ratio(th[rise]) > 0).all() and (sc.ratio(th[ret]) < 0).all()
    # stroke from its definition
    r, l, y = sc.crank_radius, sc.rod_length, sc.offset
    assert sc.stroke == pytest.approx(np.sqrt((l + r) ** 2 - y ** 2) - np.sqrt((l - r) ** 2 - y ** 2), rel=1e-12)


def test_offset_quick_return_geometry():
    sc = SliderCrank(0.06, 0.2, 0.03)
    to, ti = sc.dead_centres
    assert ti - to > np.pi          # the rise (forward stroke) takes more crank angle
    assert to == pytest.approx(np.arctan2(0.03, np.sqrt(0.26 ** 2 - 0.03 ** 2)))


@settings(max_examples=100, deadline=None)
@given(linkages(), st.floats(-10.0, 10.0))
def test_derivatives_against_finite_differences(sc, theta):
    h = 1e-5
    r, l, y = sc.crank_radius, sc.rod_length, sc.offset
    x1, x2, x3 = kin.slider_derivatives(theta, r, l, y)
    fd = lambda f: (f(theta + h) - f(theta - h)) / (2 * h)  # noqa: E731
    scale = r * (1 + r / (l - r - abs(y))) ** 3
    assert x1 == pytest.approx(fd(lambda q: naive_position(q, r, l, y)), abs=1e-7 * scale)
    assert x2 == pytest.approx(fd(sc.ratio), abs=1e-7 * scale)
    assert x3 == pytest.approx(fd(sc.ratio_derivative), abs=1e-7 * scale)
    p1, p2 = sc.coupler_derivatives(theta)
    assert p1 == pytest.approx(fd(sc.coupler_angle), abs=1e-7 * scale / r)
    assert p2 == pytest.approx(fd(lambda q: sc.coupler_derivatives(q)[0]), abs=1e-7 * scale / r)
    assert sc.ratio_second_derivative(theta) == x3


def test_dead_centre_curvature_in_line():
    r, l = 0.06, 0.2
    sc = SliderCrank(r, l)
    assert sc.ratio_derivative(0.0) == pytest.approx(r * (1 + r / l), rel=1e-15)
    assert sc.ratio_derivative(np.pi) == pytest.approx(-r * (1 - r / l), rel=1e-14)
    assert abs(sc.ratio_second_derivative(0.0)) < 1e-16


@pytest.mark.parametrize("rpm, source_value", [(200.0, 34.2), (100.0, 8.56)])
def test_constant_speed_slider_acceleration_at_outer_dead_centre(rpm, source_value):
    """thesis table 2.1/2.2, section 2.3.2: initial slider accelerations of the R-R (200 rpm)
    and R-D-R (100 rpm) motions are the constant-speed values r w^2 (1 + r/l)."""
    sc = SliderCrank.thesis_rig()
    w = rpm * 2 * np.pi / 60
    a0 = sc.ratio_derivative(0.0) * w ** 2
    assert a0 == pytest.approx(0.06 * w ** 2 * (1 + 0.06 / 0.2), rel=1e-14)
    # the thesis prints 3 significant digits; 8.56 is 8.554 rounded up, hence 1e-3
    assert a0 == pytest.approx(source_value, rel=1e-3)


def test_broadcasts_over_designs_and_angles():
    r = np.array([0.05, 0.06, 0.07])[:, None, None]
    l = np.array([0.2, 0.3])[None, :, None]
    th = np.linspace(0, 2 * np.pi, 360)[None, None, :]
    x = kin.slider_position(th, r, l, 0.01)
    x1, x2, x3 = kin.slider_derivatives(th, r, l, 0.01)
    assert x.shape == x1.shape == x3.shape == (3, 2, 360)
    for i in range(3):
        for k in range(2):
            sc = SliderCrank(float(r[i, 0, 0]), float(l[0, k, 0]), 0.01)
            np.testing.assert_array_equal(x[i, k], sc.position(th[0, 0]))
            np.testing.assert_array_equal(x2[i, k], sc.ratio_derivative(th[0, 0]))


@settings(max_examples=200, deadline=None)
@given(linkages(), st.floats(-12.0, 12.0))
def test_round_trip_theta_to_x_to_theta(sc, theta):
    r, l, y = sc.crank_radius, sc.rod_length, sc.offset
    to, ti = sc.dead_centres
    x = sc.position(theta)
    k = np.floor((theta - to) / (2 * np.pi))
    rising = theta - 2 * np.pi * k <= ti
    back = sc.crank_angle(x, rising) + 2 * np.pi * k
    # x -> theta -> x to round-off ...
    assert sc.position(back) == pytest.approx(x, abs=16 * EPS * sc.stroke)
    # ... and theta itself to the conditioning of x(theta) (sqrt(eps) only at a dead centre)
    c2 = min(abs(sc.ratio_derivative(to)), abs(sc.ratio_derivative(ti)))
    cond = min(64 * EPS * sc.stroke / max(abs(sc.ratio(theta)), 1e-300), 8 * np.sqrt(EPS * sc.stroke / c2))
    assert abs(back - theta) <= 1e-13 * (1 + abs(theta)) + cond


def test_round_trip_several_revolutions_offset():
    sc = SliderCrank(0.06, 0.2, -0.025)
    to, ti = sc.dead_centres
    th = np.linspace(to - 4 * np.pi, to + 6 * np.pi, 20001)
    x = sc.position(th)
    k = np.floor((th - to) / (2 * np.pi))
    rising = (th - to) % (2 * np.pi) + to <= ti
    back = sc.crank_angle(x, rising) + 2 * np.pi * k
    np.testing.assert_allclose(sc.position(back), x, atol=16 * EPS * sc.stroke, rtol=0)
    far = np.abs(sc.ratio(th)) > 1e-3
    np.testing.assert_allclose(back[far], th[far], atol=1e-12)


def test_half_angle_inverse_is_exact_next_to_the_dead_centres():
    """eq. (3.5) as printed loses theta near the dead centres (arccos of 1 - O(delta^2));
    the half-angle form recovers it to round-off (relative)."""
    sc = SliderCrank(0.06, 0.2)
    r, l = 0.06, 0.2
    for delta in (1e-3, 1e-6, 1e-9, 1e-12):
        x = sc.position(delta)
        assert sc.crank_angle(x) == pytest.approx(delta, rel=1e-9)
        s = x - r - l
        naive = np.arccos(np.clip((l ** 2 - r ** 2 - s ** 2) / (2 * r * s), -1, 1))
        if delta <= 1e-9:
            assert abs(naive - delta) > 0.1 * delta      # eq. (3.5) verbatim: no digits left
    # offset linkage: same at the outer dead centre, where x has full relative precision
    sc = SliderCrank(0.06, 0.2, 0.04)
    to, _ = sc.dead_centres
    for delta in (1e-4, 1e-8, 1e-11):
        assert sc.crank_angle(sc.position(to + delta)) - to == pytest.approx(delta, rel=1e-4)
        assert sc.crank_angle(sc.position(to - delta), rising=False) - 2 * np.pi - to == pytest.approx(-delta, rel=1e-4)


def test_ratio_from_the_inverse_is_relatively_accurate_near_dead_centres():
    sc = SliderCrank(0.06, 0.2, 0.02)
    to, ti = sc.dead_centres
    for delta in (1e-2, 1e-5, 1e-8):
        th = to + delta
        _, ratio = kin.crank_angle(sc.position(th), 0.06, 0.2, 0.02, True)
        assert ratio == pytest.approx(sc.ratio(th), rel=1e-6)
