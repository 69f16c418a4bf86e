"""Tests of hymac.motion.segments."""

from __future__ import annotations

import numpy as np
import pytest

from hymac.errors import InputError
from hymac.motion.laws import CAM_LAWS
from hymac.motion.segments import CamSegment, ConstantVelocity, Dwell, PolynomialSegment


def _fd_check(seg, rtol=1e-5):
    """Each returned derivative against a central difference of the one before."""
    tau = np.linspace(0.05, 0.95, 19) * seg.duration
    d = 1e-7 * seg.duration
    exact = seg.evaluate_local(tau)
    hi, lo = seg.evaluate_local(tau + d), seg.evaluate_local(tau - d)
    for k in range(4):
        fd = (hi[k] - lo[k]) / (2 * d)
        scale = max(np.abs(exact[k + 1]).max(), 1e-300)
        np.testing.assert_allclose(fd, exact[k + 1], atol=rtol * scale, err_msg=f"order {k + 1}")


def test_polynomial_segment_evaluates_in_local_time():
    seg = PolynomialSegment(2.0, 3.0, [1.0, 2.0, 3.0])
    x, v, a, j, s = seg.evaluate_local(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(x, [1.0, 2.75, 6.0])
    np.testing.assert_allclose(v, [2.0, 5.0, 8.0])
    np.testing.assert_allclose(a, [6.0, 6.0, 6.0])
    np.testing.assert_array_equal(j, 0.0)
    np.testing.assert_array_equal(s, 0.0)
    assert seg.coeffs == (1.0, 2.0, 3.0) and seg.duration == 1.0
    _fd_check(PolynomialSegment(0.0, 0.1, [0.0, 0.0, 17.1, 239.8, -4559.5, 16227.1]))


@pytest.mark.parametrize("law", sorted(CAM_LAWS))
def test_cam_segment_scales_the_normalised_law(law):
    seg = CamSegment(1.0, 1.25, 0.1, 0.02, law)     # a fall of 0.08 m in 0.25 s
    x, v, a, j, s = seg.evaluate_local(np.array([0.0, 0.125, 0.25]))
    np.testing.assert_allclose(x, [0.1, 0.06, 0.02], atol=1e-15)
    n = CAM_LAWS[law](0.5, snap=True)
    rise, h = -0.08, 0.25
    assert v[1] == pytest.approx(rise * n[1] / h)
    assert a[1] == pytest.approx(rise * n[2] / h ** 2, abs=1e-12)
    assert j[1] == pytest.approx(rise * n[3] / h ** 3)
    assert s[1] == pytest.approx(rise * n[4] / h ** 4, abs=1e-9)
    _fd_check(seg)
    assert seg.position_range() == (0.02, 0.1)


def test_dwell_and_constant_velocity():
    x, v, a, j, s = Dwell(0.0, 0.05, 0.12).evaluate_local(np.array([0.0, 0.05]))
    np.testing.assert_array_equal(x, 0.12)
    for d in (v, a, j, s):
        np.testing.assert_array_equal(d, 0.0)
    seg = ConstantVelocity(0.18, 0.23, 0.08, -0.8)
    x, v, a, j, s = seg.evaluate_local(np.array([0.0, 0.05]))
    np.testing.assert_allclose(x, [0.08, 0.04])
    np.testing.assert_array_equal(v, -0.8)
    assert seg.position_range() == pytest.approx((0.04, 0.08))
    _fd_check(seg)


def test_polynomial_segment_position_range_finds_interior_extrema():
    # x = tau - tau^2 on [0, 1]: ends 0, interior maximum 1/4 at tau = 1/2
    assert PolynomialSegment(0.0, 1.0, [0.0, 1.0, -1.0]).position_range() == (0.0, 0.25)
    # x = tau^3 - tau: minimum -2/(3 sqrt 3) at tau = 1/sqrt 3, inside [0, 1] ...
    lo, hi = PolynomialSegment(0.0, 1.0, [0.0, -1.0, 0.0, 1.0]).position_range()
    assert hi == 0.0 and lo == pytest.approx(-2 / (3 * np.sqrt(3)), rel=1e-14)
    # ... but beyond [0, 0.5], where the minimum is the end value -0.375
    assert PolynomialSegment(0.0, 0.5, [0.0, -1.0, 0.0, 1.0]).position_range() == (-0.375, 0.0)
    # a constant and a straight line
    assert PolynomialSegment(0.0, 1.0, [3.0]).position_range() == (3.0, 3.0)
    assert PolynomialSegment(0.0, 2.0, [1.0, -1.0, 0.0]).position_range() == (-1.0, 1.0)


def test_polynomial_segment_position_range_vs_dense_sampling():
    rng = np.random.default_rng(5)
    for _ in range(50):
        seg = PolynomialSegment(0.0, 1.0, rng.normal(size=rng.integers(2, 9)))
        x = seg.evaluate_local(np.linspace(0.0, 1.0, 100_001))[0]
        lo, hi = seg.position_range()
        assert lo <= x.min() + 1e-14 and hi >= x.max() - 1e-14
        assert lo == pytest.approx(x.min(), abs=1e-8) and hi == pytest.approx(x.max(), abs=1e-8)


@pytest.mark.parametrize("make, match", [
    (lambda: Dwell(0.1, 0.1, 0.0), r"^segment\.t1 = 0\.1: must exceed t0 = 0\.1 s$"),
    (lambda: Dwell(0.2, 0.1, 0.0, name="s3"), r"^s3\.t1 = 0\.1: must exceed t0 = 0\.2 s$"),
    (lambda: Dwell(np.nan, 0.1, 0.0), r"^segment\.t0 = nan: must be finite$"),
    (lambda: Dwell(0.0, np.inf, 0.0), r"^segment\.t1 = inf: must be finite$"),
    (lambda: Dwell(0.0, 1.0, np.nan), r"^segment\.x = nan: must be finite$"),
    (lambda: Dwell(0.0, 1.0, "a"), r"^segment\.x = 'a': must be a real number$"),
    (lambda: ConstantVelocity(0.0, 1.0, np.nan, 1.0), r"^segment\.x0 = nan"),
    (lambda: ConstantVelocity(0.0, 1.0, 0.0, np.inf), r"^segment\.v = inf"),
    (lambda: CamSegment(0.0, 1.0, np.nan, 1.0, "cycloidal"), r"^segment\.x0 = nan"),
    (lambda: CamSegment(0.0, 1.0, 0.0, np.nan, "cycloidal"), r"^segment\.x1 = nan"),
    (lambda: CamSegment(0.0, 1.0, 0.0, 1.0, "harmonic", name="rise"),
     r"^rise\.law = 'harmonic': must be one of 'cycloidal', .*'simple_harmonic'$"),
    (lambda: PolynomialSegment(0.0, 1.0, []), r"^segment\.coeffs = \[\]: needs at least one"),
    (lambda: PolynomialSegment(0.0, 1.0, [0.0, np.nan]), r"^segment\.coeffs\[1\] = nan: must be finite$"),
    (lambda: PolynomialSegment(0.0, 1.0, ["x"]), r"^segment\.coeffs = \['x'\]: must be a sequence"),
    (lambda: PolynomialSegment(0.0, 1.0, 3.0), r"^segment\.coeffs = 3: must be a sequence"),
])
def test_segments_reject_bad_fields(make, match):
    with pytest.raises(InputError, match=match):
        make()


def test_segments_are_frozen_and_comparable():
    seg = PolynomialSegment(0.0, 1.0, np.array([1.0, 2.0]))
    with pytest.raises(AttributeError):
        seg.t0 = 3.0
    assert seg == PolynomialSegment(0, 1, [1, 2])
    assert hash(seg) == hash(PolynomialSegment(0, 1, [1, 2]))


@pytest.mark.parametrize("seg", [PolynomialSegment(0.0, 1.0, [1.0]), CamSegment(0.0, 1.0, 0.0, 1.0, "cycloidal"),
                                 Dwell(0.0, 1.0, 0.0), ConstantVelocity(0.0, 1.0, 0.0, 1.0)])
def test_evaluate_local_rejects_bad_times(seg):
    with pytest.raises(InputError, match=r"^segment tau\[1\] = nan: must be finite$"):
        seg.evaluate_local([0.0, np.nan])
    with pytest.raises(InputError, match=r"^segment tau = 'a': must be real numbers \[s\]$"):
        seg.evaluate_local("a")


def test_evaluate_local_far_outside_reports_overflow():
    with pytest.raises(InputError, match=r"^s2 tau\[1\] = 1e\+200: the polynomial overflows"):
        PolynomialSegment(0.0, 1.0, [0.0, 0.0, 1.0], name="s2").evaluate_local([0.5, 1e200])
    with pytest.raises(InputError, match=r"^segment tau = 1e\+308: the polynomial overflows"):
        ConstantVelocity(0.0, 1.0, 0.0, 10.0).evaluate_local(1e308)
