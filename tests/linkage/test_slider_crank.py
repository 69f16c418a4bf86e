"""SliderCrank parameters, the Linkage interface and the inverse-dynamics crank torque."""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import simpson

from hymac.errors import FeasibilityError, InputError
from hymac.linkage import CrankTorque, LinkInertia, Linkage, LumpedInertia, SliderCrank

from .helpers import quintic_motion, slider_from_crank, wobbly_crank

RDR = [[0, 0, 0, 8.56], [0.275, 0.12, 0, 0], [0.325, 0.12, 0, 0], [0.6, 0, 0, 8.56]]


def test_rod_too_short_cannot_assemble():
    with pytest.raises(InputError) as err:
        SliderCrank(0.06, 0.07, 0.02)
    assert str(err.value) == ("slider_crank.rod_length = 0.07: must exceed crank_radius + |offset| = "
                              "0.08 m (the linkage cannot assemble)")
    assert err.value.field == "slider_crank.rod_length"
    with pytest.raises(InputError, match=r"rod_length = 0\.06: must exceed crank_radius \+ \|offset\| = 0\.06 m"):
        SliderCrank(0.06, 0.06)


@pytest.mark.parametrize("kwargs, field", [
    (dict(crank_radius=0.0, rod_length=0.2), "slider_crank.crank_radius"),
    (dict(crank_radius=-0.06, rod_length=0.2), "slider_crank.crank_radius"),
    (dict(crank_radius=float("nan"), rod_length=0.2), "slider_crank.crank_radius"),
    (dict(crank_radius=0.06, rod_length=float("inf")), "slider_crank.rod_length"),
    (dict(crank_radius=0.06, rod_length=0.2, offset=float("nan")), "slider_crank.offset"),
    (dict(crank_radius=0.06, rod_length=0.2, inertia=1.5), "slider_crank.inertia"),
])
def test_bad_parameters_name_the_field(kwargs, field):
    with pytest.raises(InputError) as err:
        SliderCrank(**kwargs)
    assert err.value.field == field and str(err.value).startswith(field + " = ")


def test_frozen_and_a_linkage():
    sc = SliderCrank.thesis_rig()
    assert isinstance(sc, Linkage)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.crank_radius = 0.1
    assert sc.stroke == 0.12 and sc.inertia == LumpedInertia(0.3330, 1.3532, 0.0050)


def test_methods_broadcast_and_reject_nan():
    sc = SliderCrank(0.06, 0.2, 0.01, LinkInertia(0.4, 0.7, 1.1, 0.003, 0.002, 0.01, 0.08))
    th = np.random.default_rng(0).uniform(-7, 7, (4, 5, 6))
    for f in (sc.position, sc.ratio, sc.ratio_derivative, sc.ratio_second_derivative, sc.coupler_angle):
        out = f(th)
        assert out.shape == th.shape
        assert out[2, 3, 4] == f(th[2, 3, 4])
    j, dj = sc.effective_inertia(th)
    assert j.shape == dj.shape == th.shape
    with pytest.raises(InputError, match=r"theta = nan: must be finite \(first at index \(1,\)\)"):
        sc.position([0.0, np.nan])
    with pytest.raises(InputError, match=r"theta = inf"):
        sc.effective_inertia(np.inf)
    with pytest.raises(FeasibilityError, match=r"x = 0\.13: must lie in \[0, stroke"):
        sc.crank_angle(0.13)


def _wobbly(sc, n=2001, b=0.3, w=20.0):
    to, _ = sc.dead_centres
    T = 2 * np.pi / w
    t = np.linspace(0, T, n)
    th, thd, thdd, thddd = wobbly_crank(t, to, w, b, T)
    x, v, a, j = slider_from_crank(sc, th, thd, thdd, thddd)
    return t, sc.inverse_kinematics(t, x, v, a, j), (x, v, a)


def test_torque_is_the_virtual_work_of_the_lumped_masses():
    """T3 = (J_c + m_a r^2) th_dd + m_b a_slider x' - F x' (Newton on the slider mass, virtual
    work on the crank): an independent route to J th_dd + 1/2 J' th_d^2 - F x'."""
    sc = SliderCrank(0.06, 0.2, 0.015, LumpedInertia(0.333, 1.3532, 0.005))
    t, m, (x, v, a) = _wobbly(sc)
    f = -150.0 * np.sin(3 * t)
    tq = sc.crank_torque(m, slider_force=f)
    assert isinstance(tq, CrankTorque)
    xr = sc.ratio(m.theta)
    expect = (0.005 + 0.333 * 0.06 ** 2) * m.alpha + 1.3532 * a * xr - f * xr
    np.testing.assert_allclose(tq.torque, expect, atol=1e-9 * np.abs(expect).max())
    np.testing.assert_allclose(tq.load, -f * xr)
    np.testing.assert_allclose(tq.torque, tq.inertial + tq.load)


def test_work_of_the_crank_torque_is_the_change_of_kinetic_energy():
    """Energy balance over a stretch of motion (full-link model, quadrature of T th_dot):
    int T th_dot dt = [1/2 J th_dot^2] - int F v dt."""
    sc = SliderCrank(0.06, 0.2, -0.02, LinkInertia(0.4, 0.7, 1.1, 0.003, 0.002, 0.01, 0.08))
    t, m, (x, v, a) = _wobbly(sc, n=4001)
    f = 80.0 + 0 * t
    tq = sc.crank_torque(m, slider_force=f)
    j, _ = sc.effective_inertia(m.theta)
    ke = 0.5 * j * m.omega ** 2
    for k in (1000, 2500, 4000):
        work = simpson(tq.torque[:k + 1] * m.omega[:k + 1], x=t[:k + 1])
        assert work == pytest.approx(ke[k] - ke[0] - simpson(f[:k + 1] * v[:k + 1], x=t[:k + 1]),
                                     abs=1e-9 * np.abs(tq.torque * m.omega).max())


def test_load_sign_convention():
    """A process load resisting the rise (F < 0 along +x) needs positive crank torque on the
    rise and gives torque back on the return, at constant crank speed."""
    sc = SliderCrank.thesis_rig()
    w = 20.0
    t = np.linspace(0, 2 * np.pi / w, 721)
    x, v, a, j = slider_from_crank(sc, w * t, w + 0 * t, 0 * t, 0 * t)
    m = sc.inverse_kinematics(t, x, v, a, j)
    tq = sc.crank_torque(m, slider_force=-100.0)
    rise, ret = (m.theta > 0.01) & (m.theta < np.pi - 0.01), (m.theta > np.pi + 0.01) & (m.theta < 2 * np.pi - 0.01)
    assert (tq.load[rise] > 0).all() and (tq.load[ret] < 0).all()
    # constant speed, no load: T = 1/2 J' w^2, zero mean power over a revolution
    tq0 = sc.crank_torque(m)
    _, dj = sc.effective_inertia(m.theta)
    np.testing.assert_allclose(tq0.torque, 0.5 * dj * w * w, atol=1e-9)
    np.testing.assert_array_equal(tq0.load, 0.0)
    assert simpson(tq0.torque, x=m.theta) == pytest.approx(0.0, abs=1e-9)


def test_torque_flags_the_singular_samples_of_the_motion():
    sc = SliderCrank.thesis_rig()
    t = np.arange(0, 0.6 + 1e-12, 0.6 / 180)
    m = sc.inverse_kinematics(t, *quintic_motion(np.array(RDR), t))
    tq = sc.crank_torque(m)
    assert tq.singular.sum() == 2
    np.testing.assert_array_equal(tq.singular, m.singular)
    assert np.isfinite(tq.torque).all()


def test_torque_input_errors():
    sc = SliderCrank.thesis_rig()
    t = np.linspace(0, 0.3, 11)
    m = sc.inverse_kinematics(t, 0.05 + 0 * t, 0 * t, 0 * t)
    with pytest.raises(InputError, match=r"slider_force = nan"):
        sc.crank_torque(m, slider_force=np.nan)
    with pytest.raises(InputError, match=r"slider_force = \(3,\): must broadcast"):
        sc.crank_torque(m, slider_force=[1.0, 2.0, 3.0])
    with pytest.raises(InputError, match=r"motion = 'dict': must be a CrankMotion"):
        sc.crank_torque({})
    with pytest.raises(InputError, match=r"slider_crank\.inertia = not given"):
        SliderCrank(0.06, 0.2).crank_torque(m)


def test_slider_motion_is_the_time_derivative_of_position():
    """eq. (3.3)/(3.4): v, a, j of the slider against finite differences of x(theta(t))."""
    sc = SliderCrank(0.06, 0.2, -0.015)
    T = 0.3
    th_t = lambda tt: wobbly_crank(tt, 0.4, 20.0, 0.3, T)  # noqa: E731
    t = np.linspace(0.0, T, 301)
    x, v, a, j = sc.slider_motion(*th_t(t))
    h = 1e-4
    xs = [sc.slider_motion(th_t(t + k * h)[0])[0] for k in (-2, -1, 0, 1, 2)]
    np.testing.assert_allclose(x, xs[2])
    # O(h^2) stencils: relative truncation errors ~1e-6 here
    for got, fd in ((v, (xs[3] - xs[1]) / (2 * h)), (a, (xs[3] - 2 * xs[2] + xs[1]) / h ** 2),
                    (j, (xs[4] - 2 * xs[3] + 2 * xs[1] - xs[0]) / (2 * h ** 3))):
        assert np.abs(got - fd).max() < 3e-5 * np.abs(got).max()
    assert len(sc.slider_motion(t, 1.0, 0.0)) == 3
    # and the inverse kinematics undo it
    m = sc.inverse_kinematics(t, x, v, a, j)
    np.testing.assert_allclose(m.theta, th_t(t)[0], atol=1e-11)
    with pytest.raises(InputError, match=r"omega = nan"):
        sc.slider_motion(0.0, np.nan)
