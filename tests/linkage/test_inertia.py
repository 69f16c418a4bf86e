"""Effective crank inertia: lumped (eq. (4.2)) and full-link (eq. (3.13), derived from the
kinetic energy of appendix 2) models, checked against an independent sympy derivation; the
numba kernel against the numpy functions."""

import numba
import numpy as np
import pytest
import sympy as sp

from hymac.errors import InputError
from hymac.linkage import (
    KERNEL_PARAMETERS,
    LinkInertia,
    LumpedInertia,
    SliderCrank,
    inertia_kernel,
    lumped_inertia_kernel,
)
from hymac.linkage.inertia import link_effective_inertia


def _sympy_inertia():
    """J(theta) = 2 T / theta_dot^2 from the link positions, and dJ/dtheta, via sympy."""
    th, r, l, y, m2, m3, m4, J2, J3, r1, l1 = sp.symbols("theta r l y m2 m3 m4 J2 J3 r1 l1", real=True)
    t = sp.Symbol("t")
    q = sp.Function("q")(t)
    phi = sp.asin((y - r * sp.sin(q)) / l)                 # eq. (3.2)
    crank_g = sp.Matrix([r1 * sp.cos(q), r1 * sp.sin(q)])
    pin = sp.Matrix([r * sp.cos(q), r * sp.sin(q)])
    rod_g = pin + l1 * sp.Matrix([sp.cos(phi), sp.sin(phi)])
    slider = pin + l * sp.Matrix([sp.cos(phi), sp.sin(phi)])
    vel = lambda p: p.diff(t)  # noqa: E731
    T = (sp.Rational(1, 2) * J2 * q.diff(t) ** 2 + sp.Rational(1, 2) * m2 * vel(crank_g).dot(vel(crank_g))
         + sp.Rational(1, 2) * J3 * phi.diff(t) ** 2 + sp.Rational(1, 2) * m3 * vel(rod_g).dot(vel(rod_g))
         + sp.Rational(1, 2) * m4 * vel(slider).dot(vel(slider)))
    w = sp.Symbol("w")
    J = (2 * T / q.diff(t) ** 2).subs(q.diff(t), w).subs(q, th)
    J = J.subs(w, 1)
    dJ = sp.diff(J, th)
    args = (th, r, l, y, m2, m3, m4, J2, J3, r1, l1)
    return sp.lambdify(args, J, "numpy"), sp.lambdify(args, dJ, "numpy")


SYM_J, SYM_DJ = _sympy_inertia()


def _random_designs(rng, n):
    r = rng.uniform(0.01, 0.3, n)
    y = rng.uniform(-1.5, 1.5, n) * r
    l = (r + np.abs(y)) * rng.uniform(1.05, 5.0, n)
    return r, l, y


def test_link_inertia_matches_sympy_kinetic_energy():
    rng = np.random.default_rng(7)
    n = 400
    r, l, y = _random_designs(rng, n)
    th = rng.uniform(-10, 10, n)
    m2, m3, m4 = rng.uniform(0, 5, (3, n))
    J2, J3 = rng.uniform(0, 0.05, (2, n))
    r1 = rng.uniform(0, 1, n) * r
    l1 = rng.uniform(0, 1, n) * l
    j, dj = link_effective_inertia(th, r, l, y, m2, m3, m4, J2, J3, r1, l1)
    js, djs = SYM_J(th, r, l, y, m2, m3, m4, J2, J3, r1, l1), SYM_DJ(th, r, l, y, m2, m3, m4, J2, J3, r1, l1)
    np.testing.assert_allclose(j, js, rtol=1e-11)
    np.testing.assert_allclose(dj, djs, rtol=1e-9, atol=1e-12 * float(np.abs(js).max()))


def test_lumped_inertia_matches_sympy_with_point_masses():
    """eq. (4.2): J_c + m_a r^2 + m_b x'^2 is the full-link energy of point masses m_a at the
    crank pin (m2 = m_a, r1 = r) and m_b at the slider, with J_c as J2."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        r, l, y = (float(v[0]) for v in _random_designs(rng, 1))
        ma, mb, jc = rng.uniform(0, 3, 3)
        sc = SliderCrank(r, l, y, LumpedInertia(ma, mb, jc))
        th = rng.uniform(-7, 7, 20)
        j, dj = sc.effective_inertia(th)
        np.testing.assert_allclose(j, SYM_J(th, r, l, y, ma, 0, mb, jc, 0, r, 0), rtol=1e-12)
        np.testing.assert_allclose(dj, SYM_DJ(th, r, l, y, ma, 0, mb, jc, 0, r, 0), rtol=1e-9,
                                   atol=1e-13 * j.max())


def test_two_point_mass_rod_agrees_with_lumped_model():
    """A rod dynamically equivalent to masses at its ends (J3 = m3 l1 (l - l1)) is exactly the
    lumped model m_a = m3 (1 - l1/l) + m2 r1^2 / r^2, m_b = m4 + m3 l1 / l, J_c = J2; any other
    J3 differs by (J3 - m3 l1 (l - l1)) phi'^2."""
    r, l, y = 0.06, 0.2, 0.015
    m3, l1 = 0.8, 0.07
    link = LinkInertia(crank_mass=0.5, rod_mass=m3, slider_mass=1.2, crank_inertia=0.004,
                       rod_inertia=m3 * l1 * (l - l1), crank_centroid=0.02, rod_centroid=l1)
    lumped = link.as_lumped(r, l)
    assert lumped.crank_pin_mass == pytest.approx(m3 * (1 - l1 / l) + 0.5 * (0.02 / r) ** 2)
    assert lumped.slider_mass == pytest.approx(1.2 + m3 * l1 / l)
    th = np.linspace(-2 * np.pi, 2 * np.pi, 1441)
    jl, djl = SliderCrank(r, l, y, link).effective_inertia(th)
    jm, djm = SliderCrank(r, l, y, lumped).effective_inertia(th)
    np.testing.assert_allclose(jl, jm, rtol=1e-13)
    np.testing.assert_allclose(djl, djm, atol=1e-13 * jm.max())
    # a real rod (here a uniform bar, J3 = m3 l^2 / 12, l1 = l/2) is not exactly lumped
    bar = LinkInertia(0.5, m3, 1.2, 0.004, m3 * l ** 2 / 12, 0.02, l / 2)
    sc = SliderCrank(r, l, y, bar)
    jb, _ = sc.effective_inertia(th)
    jlb, _ = SliderCrank(r, l, y, bar.as_lumped(r, l)).effective_inertia(th)
    p1, _ = sc.coupler_derivatives(th)
    np.testing.assert_allclose(jb - jlb, (m3 * l ** 2 / 12 - m3 * l ** 2 / 4) * p1 ** 2, atol=1e-15)
    assert np.abs(jb - jlb).max() > 1e-4


def test_dj_is_the_derivative_of_j():
    sc = SliderCrank(0.06, 0.2, -0.02, LinkInertia(0.4, 0.7, 1.1, 0.003, 0.002, 0.01, 0.08))
    th = np.linspace(-4, 4, 801)
    h = 1e-6
    j, dj = sc.effective_inertia(th)
    fd = (sc.effective_inertia(th + h)[0] - sc.effective_inertia(th - h)[0]) / (2 * h)
    np.testing.assert_allclose(dj, fd, atol=1e-8)


def test_rig_inertia_values():
    """eq. (4.2) on the rig: J = J_c + m_a r^2 at the dead centres."""
    sc = SliderCrank.thesis_rig()
    j, dj = sc.effective_inertia(np.array([0.0, np.pi]))
    np.testing.assert_allclose(j, 0.005 + 0.333 * 0.06 ** 2, rtol=1e-15)
    np.testing.assert_allclose(dj, 0.0, atol=1e-18)


@pytest.mark.parametrize("inertia", [LumpedInertia(0.333, 1.3532, 0.005),
                                     LinkInertia(0.4, 0.7, 1.1, 0.003, 0.002, 0.01, 0.08)])
@pytest.mark.parametrize("offset", [0.0, 0.03])
def test_numba_kernel_agrees_with_effective_inertia(inertia, offset):
    sc = SliderCrank(0.06, 0.2, offset, inertia)
    fn, params = sc.kernel()
    assert fn is (lumped_inertia_kernel if isinstance(inertia, LumpedInertia) else inertia_kernel)
    assert params.dtype == np.float64 and params.shape == (len(KERNEL_PARAMETERS),)
    th = np.linspace(-9, 9, 2001)
    j, dj = sc.effective_inertia(th)
    got = np.array([fn(float(q), params) for q in th])
    np.testing.assert_allclose(got[:, 0], j, rtol=1e-13)
    np.testing.assert_allclose(got[:, 1], dj, rtol=1e-11, atol=1e-14 * j.max())


@pytest.mark.parametrize("offset", [0.0, 0.03, -0.05])
def test_lumped_kernel_is_the_general_kernel_to_round_off(offset):
    """The lumped kernel is a faster route to the same numbers, not an approximation."""
    fn, params = SliderCrank(0.06, 0.2, offset, LumpedInertia(0.333, 1.3532, 0.005)).kernel()
    assert fn is lumped_inertia_kernel
    th = np.linspace(-20.0, 20.0, 4001)
    got = np.array([lumped_inertia_kernel(q, params) for q in th])
    ref = np.array([inertia_kernel(q, params) for q in th])
    np.testing.assert_allclose(got[:, 0], ref[:, 0], rtol=1e-15)
    np.testing.assert_allclose(got[:, 1], ref[:, 1], rtol=0, atol=4e-15 * np.abs(ref[:, 1]).max())


def test_kernel_is_cached_nopython_and_callable_from_compiled_code():
    assert inertia_kernel.targetoptions["nopython"] is True
    assert type(inertia_kernel._cache).__name__ == "FunctionCache"   # compiled with cache=True
    fn, params = SliderCrank.thesis_rig().kernel()

    @numba.njit
    def mean_inertia(p, n):
        s = 0.0
        for i in range(n):
            jj, _ = fn(2 * np.pi * i / n, p)
            s += jj
        return s / n

    th = 2 * np.pi * np.arange(360) / 360
    assert mean_inertia(params, 360) == pytest.approx(SliderCrank.thesis_rig().effective_inertia(th)[0].mean(), rel=1e-13)


def test_inertia_validation_names_fields():
    with pytest.raises(InputError, match=r"slider_crank\.inertia\.slider_mass = -1: must be >= 0 kg"):
        LumpedInertia(0.3, -1.0, 0.005)
    with pytest.raises(InputError, match=r"slider_crank\.inertia\.rod_inertia"):
        LinkInertia(0.4, 0.7, 1.1, 0.003, -0.002, 0.01, 0.08)
    with pytest.raises(InputError, match=r"slider_crank\.inertia\.crank_mass.*finite"):
        LinkInertia(float("nan"), 0.7, 1.1, 0.003, 0.002, 0.01, 0.08)
    with pytest.raises(InputError, match=r"slider_crank\.inertia\.rod_centroid = 0\.3: must not exceed rod_length"):
        SliderCrank(0.06, 0.2, 0.0, LinkInertia(0.4, 0.7, 1.1, 0.003, 0.002, 0.01, 0.3))
    with pytest.raises(InputError, match=r"slider_crank\.inertia = not given: must be given"):
        SliderCrank(0.06, 0.2).effective_inertia(0.0)


@numba.njit
def _free_rk4(f, p, th, w, h, n):
    """Free crank: J th_dd + 1/2 J' th_d^2 = 0, RK4, the kernel passed as an argument."""
    for _ in range(n):
        j1, d1 = f(th, p)
        k1t, k1w = w, -0.5 * d1 * w * w / j1
        j2, d2 = f(th + 0.5 * h * k1t, p)
        w2 = w + 0.5 * h * k1w
        k2t, k2w = w2, -0.5 * d2 * w2 * w2 / j2
        j3, d3 = f(th + 0.5 * h * k2t, p)
        w3 = w + 0.5 * h * k2w
        k3t, k3w = w3, -0.5 * d3 * w3 * w3 / j3
        j4, d4 = f(th + h * k3t, p)
        w4 = w + h * k3w
        k4t, k4w = w4, -0.5 * d4 * w4 * w4 / j4
        th += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t)
        w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
    return th, w


@pytest.mark.parametrize("inertia", [LumpedInertia(0.333, 1.3532, 0.005),
                                     LinkInertia(0.4, 0.7, 1.1, 0.003, 0.002, 0.01, 0.08)])
def test_kernel_in_a_compiled_rk4_loop_conserves_energy(inertia):
    """Lossless free crank: 1/2 J(th) th_dot^2 is constant only if dJ is J's true slope."""
    sc = SliderCrank(0.06, 0.2, 0.02, inertia)
    fn, p = sc.kernel()
    th0, w0 = 0.3, 20.0
    th, w = _free_rk4(fn, p, th0, w0, 1e-4, 20000)          # 2 s, several revolutions
    assert th > th0 + 4 * 2 * np.pi
    j0, _ = fn(th0, p)
    j1, _ = fn(th, p)
    assert 0.5 * j1 * w * w == pytest.approx(0.5 * j0 * w0 * w0, rel=1e-9)
    # the check has teeth: with a slope 1 % too steep, th_dot ~ J^-0.505 and the "energy"
    # goes like J^-0.01, which the integration reproduces
    th2, w2 = _free_rk4(_wrong_slope, p, th0, w0, 1e-4, 20000)
    j2, _ = fn(th2, p)
    assert abs(j2 / j0 - 1) > 0.05
    assert (j2 * w2 * w2) / (j0 * w0 * w0) == pytest.approx((j2 / j0) ** -0.01, rel=1e-8)


@numba.njit
def _wrong_slope(theta, params):
    j, dj = inertia_kernel(theta, params)
    return j, 1.01 * dj
