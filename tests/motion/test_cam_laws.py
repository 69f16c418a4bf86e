"""Tests of hymac.motion.cam_laws: the normalised cam laws (VDI 2143 / textbook forms)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hymac.errors import InputError
from hymac.motion import cam_laws as laws
from hymac.motion.cam_laws import CAM_LAWS, cam_law

U = np.linspace(0.0, 1.0, 400_001)

# Peak |s'| (Cv) and |s''| (Ca) of the normalised rise. Closed forms where the law gives
# one; the 4-5-6-7 peak acceleration is s'' at u = (5 - sqrt 5)/10, where s''' = 0.
_U4567 = (5 - math.sqrt(5)) / 10
PEAKS = {
    "cycloidal": (2.0, 2 * math.pi),
    "polynomial_345": (1.875, 10 * math.sqrt(3) / 3),                 # 5.7735
    "modified_trapezoid": (2.0, 8 * math.pi / (2 + math.pi)),         # 4.8881
    "modified_sine": (4 * math.pi / (4 + math.pi), 4 * math.pi ** 2 / (4 + math.pi)),  # 1.7596, 5.5280
    "polynomial_4567": (2.1875, 420 * _U4567 ** 2 - 1680 * _U4567 ** 3 + 2100 * _U4567 ** 4
                        - 840 * _U4567 ** 5),                         # 84 sqrt(5)/25 = 7.5132
    "simple_harmonic": (math.pi / 2, math.pi ** 2 / 2),
}
# The same peaks to the four decimals they are usually printed with. (The brief quoted
# Ca = 7.5107 for 4-5-6-7; the exact peak is 84 sqrt(5)/25 = 7.51319.)
PRINTED = {
    "cycloidal": (2.0, 6.2832), "polynomial_345": (1.875, 5.7735), "modified_trapezoid": (2.0, 4.8881),
    "modified_sine": (1.7596, 5.5280), "polynomial_4567": (2.1875, 7.5132),
    "simple_harmonic": (1.5708, 4.9348),
}


def test_every_law_is_tabulated():
    assert set(CAM_LAWS) == set(PEAKS)


@pytest.mark.parametrize("name", sorted(PEAKS))
def test_cam_law_peaks(name):
    s, s1, s2, s3 = CAM_LAWS[name](U)
    cv, ca = PEAKS[name]
    assert np.abs(s1).max() == pytest.approx(cv, rel=1e-9)
    assert np.abs(s2).max() == pytest.approx(ca, rel=1e-8)
    assert np.abs(s1).max() == pytest.approx(PRINTED[name][0], abs=1e-4)
    assert np.abs(s2).max() == pytest.approx(PRINTED[name][1], abs=1e-4)


@pytest.mark.parametrize("name", sorted(PEAKS))
def test_cam_law_boundary_values(name):
    s, s1, s2, s3 = CAM_LAWS[name](np.array([0.0, 1.0]))
    np.testing.assert_allclose(s, [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(s1, [0.0, 0.0], atol=1e-15)
    # zero end acceleration for all but the simple harmonic law (pi^2/2, -pi^2/2)
    expected_a = [math.pi ** 2 / 2, -math.pi ** 2 / 2] if name == "simple_harmonic" else [0.0, 0.0]
    np.testing.assert_allclose(s2, expected_a, atol=1e-13)
    # end jerk: zero for 4-5-6-7 and for the simple harmonic law (-pi^3/2 sin(pi u))
    if name in ("polynomial_4567", "simple_harmonic"):
        np.testing.assert_allclose(s3, [0.0, 0.0], atol=1e-12)
    else:
        assert abs(s3[0]) > 1.0


@pytest.mark.parametrize("name", sorted(PEAKS))
def test_cam_law_is_a_monotonic_symmetric_rise(name):
    s, s1, s2, s3 = CAM_LAWS[name](U)
    assert s1.min() >= -1e-15
    np.testing.assert_allclose(s + s[::-1], 1.0, atol=1e-14)    # s(u) + s(1-u) = 1
    np.testing.assert_allclose(s1, s1[::-1], atol=1e-13)
    np.testing.assert_allclose(s2, -s2[::-1], atol=1e-11)


@pytest.mark.parametrize("name", sorted(PEAKS))
def test_cam_law_derivatives_vs_finite_differences(name):
    u = np.linspace(0.001, 0.999, 997)
    d = 1e-6
    f = CAM_LAWS[name]
    exact = f(u, snap=True)
    hi, lo = f(u + d, snap=True), f(u - d, snap=True)
    for k in range(4):
        fd = (hi[k] - lo[k]) / (2 * d)
        scale = np.abs(exact[k + 1]).max()
        # the piecewise laws have kinks in s'''' only, at the eighths; skip points
        # whose difference stencil straddles one for the s''' -> s'''' check
        keep = np.ones(u.shape, bool)
        if k == 3:
            for b in (0.125, 0.375, 0.625, 0.875):
                keep &= np.abs(u - b) > 2 * d
        np.testing.assert_allclose(fd[keep], exact[k + 1][keep], atol=1e-6 * scale, err_msg=f"order {k + 1}")


@pytest.mark.parametrize("name", ["modified_sine", "modified_trapezoid"])
@pytest.mark.parametrize("b", [0.125, 0.375, 0.5, 0.625, 0.875])
def test_piecewise_laws_continuous_through_jerk_at_their_joins(name, b):
    eps = 1e-12
    left, right = CAM_LAWS[name](np.array([b - eps, b + eps]))[:4], CAM_LAWS[name](np.array([b]))[:4]
    for k, d in enumerate(left):
        scale = 70.0 if k == 3 else 6.0
        assert abs(d[1] - d[0]) < 1e-9 * scale, f"order {k} jumps at u = {b}"
        assert abs(right[k][0] - d[0]) < 1e-9 * scale


def test_cam_law_values_known_points():
    # modified trapezoid: constant acceleration Ca between 1/8 and 3/8
    s2 = laws.modified_trapezoid(np.array([0.2, 0.3, 0.7]))[2]
    np.testing.assert_allclose(s2, [4.888124, 4.888124, -4.888124], rtol=1e-6)
    # cycloidal at u = 1/4: s = 1/4 - 1/(2 pi)
    assert laws.cycloidal(0.25)[0] == pytest.approx(0.25 - 1 / (2 * math.pi), abs=1e-15)


@pytest.mark.parametrize("u", [-0.01, 1.01, np.nan])
@pytest.mark.parametrize("name", sorted(PEAKS))
def test_cam_law_rejects_u_outside_unit_interval(name, u):
    with pytest.raises(InputError, match=r"u\[1\] = .*: normalised cam time must lie in \[0, 1\]"):
        CAM_LAWS[name](np.array([0.5, u]))


def test_cam_law_lookup():
    assert cam_law("cycloidal") is laws.cycloidal
    with pytest.raises(InputError, match=r"^law = 'parabolic': must be one of 'cycloidal', "
                                         r"'modified_sine', .*'simple_harmonic'$"):
        cam_law("parabolic")
    with pytest.raises(InputError, match="must be one of"):
        cam_law(["cycloidal"])


def test_cam_law_table_is_read_only():
    with pytest.raises(TypeError):
        CAM_LAWS["mine"] = laws.cycloidal


# Piecewise position functions of the modified sine and modified trapezoid as printed,
# to 7-8 digits, in R. L. Norton, "Cam Design and Manufacturing Handbook" (and his
# "Design of Machinery", chapter 8), rise h = 1 over beta = 1.
_PI = math.pi
NORTON = {
    "modified_sine": [
        (0.0, 1 / 8, lambda x: 0.43990085 * x - 0.0350062 * np.sin(4 * _PI * x)),
        (1 / 8, 7 / 8, lambda x: 0.28004957 + 0.43990085 * x - 0.31505577 * np.cos(4 * _PI / 3 * x - _PI / 6)),
        (7 / 8, 1.0, lambda x: 0.56009915 + 0.43990085 * x - 0.0350062 * np.sin(2 * _PI * (2 * x - 1))),
    ],
    "modified_trapezoid": [
        (0.0, 1 / 8, lambda x: 0.38898448 * x - 0.0309544 * np.sin(4 * _PI * x)),
        (1 / 8, 3 / 8, lambda x: 2.44406184 * x ** 2 - 0.22203097 * x + 0.00723407),
        (3 / 8, 5 / 8, lambda x: 1.6110154 * x - 0.0309544 * np.sin(4 * _PI * x - _PI) - 0.3055077),
        (5 / 8, 7 / 8, lambda x: -2.44406184 * x ** 2 + 4.6660917 * x - 1.2292648),
        (7 / 8, 1.0, lambda x: 0.6110154 + 0.3889845 * x + 0.0309544 * np.sin(4 * _PI * x - 3 * _PI)),
    ],
}


@pytest.mark.parametrize("name", sorted(NORTON))
def test_piecewise_laws_match_the_published_forms(name):
    for lo, hi, s in NORTON[name]:
        x = np.linspace(lo, hi, 21)
        np.testing.assert_allclose(CAM_LAWS[name](x)[0], s(x), atol=1e-6, err_msg=f"{name} [{lo}, {hi}]")
