"""Tests of hymac.motion.laws: the polynomials of thesis section 2.2."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from hymac.errors import InputError
from hymac.motion import laws
from hymac.motion.laws import (
    polynomial_coefficients,
    polynomial_derivatives,
    quintic_coefficients,
)

# -- quintic, eq. (2.13) -----------------------------------------------------------


def test_quintic_hand_computed_case():
    # x1=0, v1=0, a1=0, x2=1, v2=0, a2=0, h=1 is the 3-4-5 polynomial 10t^3-15t^4+6t^5;
    # with h = 2 and x2 = 1: c3 = 20/16, c4 = -30/32, c5 = 12/64 (eq. 2.13 by hand).
    assert quintic_coefficients(0, 0, 0, 1, 0, 0, 1) == pytest.approx([0, 0, 0, 10, -15, 6], abs=1e-14)
    assert quintic_coefficients(0, 0, 0, 1, 0, 0, 2) == pytest.approx([0, 0, 0, 1.25, -0.9375, 0.1875],
                                                                      abs=1e-14)
    # A case using every term: x1=1, v1=2, a1=4, x2=3, v2=-1, a2=2, h=0.5.
    # c3 = [20*2 - (24 - 8)*0.5 + (2 - 12)*0.25] / (2*0.125) = (40 - 8 - 2.5)/0.25 = 118
    # c4 = [30*(-2) + (32 - 14)*0.5 + (12 - 4)*0.25] / (2*0.0625) = (-60 + 9 + 2)/0.125 = -392
    # c5 = [12*2 - 6*1*0.5 + (2 - 4)*0.25] / (2*0.03125) = (24 - 3 - 0.5)/0.0625 = 328
    c = quintic_coefficients(1, 2, 4, 3, -1, 2, 0.5)
    np.testing.assert_allclose(c, [1, 2, 2, 118, -392, 328], rtol=1e-14)


def _eq_2_9_matrix(t1, t2):
    """The matrix A of eq. (2.9) at absolute times t1, t2 (rows: x, v, a at t1, then t2)."""
    rows = []
    for t in (t1, t2):
        rows.append([t ** i for i in range(6)])
        rows.append([0] + [i * t ** (i - 1) for i in range(1, 6)])
        rows.append([0, 0] + [i * (i - 1) * t ** (i - 2) for i in range(2, 6)])
    return np.array(rows, dtype=float)


@pytest.mark.parametrize("case", [
    (0.0, 0.0, 34.2, 0.12, 0.0, -35.0, 0.0, 0.112),        # thesis R-R segment 1
    (0.12, 0.0, -35.0, 0.08, -0.8, 0.0, 0.112, 0.180),     # thesis R-R segment 2
    (0.034, 0.64, 0.0, 0.047, 0.64, 0.0, 0.1, 0.12),       # thesis R-R-D segment 2
])
def test_quintic_matches_linear_solve_of_eq_2_11(case):
    x1, v1, a1, x2, v2, a2, t1, t2 = case
    X = np.array([x1, v1, a1, x2, v2, a2])
    # eq. (2.12): local time, first row [1 0 0 0 0 0] (reference README erratum)
    local = np.linalg.solve(_eq_2_9_matrix(0.0, t2 - t1), X)
    closed = quintic_coefficients(x1, v1, a1, x2, v2, a2, t2 - t1)
    np.testing.assert_allclose(closed, local, rtol=1e-10, atol=1e-12 * np.abs(local).max())
    # eq. (2.9)-(2.11) in absolute time: the same curve, shifted by t1
    absolute = np.linalg.solve(_eq_2_9_matrix(t1, t2), X)
    t = np.linspace(t1, t2, 7)
    np.testing.assert_allclose(P.polyval(t - t1, closed), P.polyval(t, absolute), rtol=1e-9, atol=1e-12)


def test_quintic_broadcasts_over_leading_dimensions():
    rng = np.random.default_rng(1)
    x1, v1, a1, x2, v2, a2 = rng.normal(size=(6, 3, 4))
    h = rng.uniform(0.01, 0.3, size=(3, 1))
    c = quintic_coefficients(x1, v1, a1, x2, v2, a2, h)
    assert c.shape == (3, 4, 6)
    one = quintic_coefficients(x1[2, 1], v1[2, 1], a1[2, 1], x2[2, 1], v2[2, 1], a2[2, 1], h[2, 0])
    np.testing.assert_array_equal(c[2, 1], one)
    x, v, a, _ = polynomial_derivatives(c, h)
    np.testing.assert_allclose(x, x2, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(v, v2, rtol=1e-9, atol=1e-8)
    np.testing.assert_allclose(a, a2, rtol=1e-9, atol=1e-7)


@pytest.mark.parametrize("h", [0.0, -0.1, np.nan])
def test_quintic_rejects_bad_duration(h):
    with pytest.raises(InputError, match=r"quintic\.h"):
        quintic_coefficients(0, 0, 0, 1, 0, 0, h)


def test_quintic_refuses_overflowing_coefficients_instead_of_returning_inf():
    with pytest.raises(InputError, match=r"^quintic\.h = 1e-70: segment too short for its end "
                                         r"conditions: the coefficients overflow$"):
        quintic_coefficients(0, 0, 0, 1, 0, 0, 1e-70)
    with pytest.raises(InputError, match=r"^quintic\.x1 = 'a': must be real numbers$"):
        quintic_coefficients("a", 0, 0, 1, 0, 0, 1)


def test_quintic_rejects_shapes_that_do_not_broadcast():
    with pytest.raises(InputError, match=r"^quintic = \(\(2,\), \(3,\), .*: the shapes of x1, v1, a1, "
                                         r"x2, v2, a2 and h must broadcast together$"):
        quintic_coefficients([0, 1], [0, 1, 2], 0, 1, 0, 0, 1)


def test_quintic_names_the_bad_entry_of_a_batch():
    with pytest.raises(InputError, match=r"^designs\.x2\[1\] = nan: must be finite$"):
        quintic_coefficients(0, 0, 0, [1, np.nan], 0, 0, 1, name="designs")
    with pytest.raises(InputError, match=r"^designs\.h\[0\]\[1\] = -1: segment duration must be > 0 s$"):
        quintic_coefficients(0, 0, 0, 1, 0, 0, [[1, -1]], name="designs")


# -- general polynomial, eq. (2.9)-(2.11) ----------------------------------------


def test_polynomial_reproduces_closed_form_quintic():
    x1, v1, a1, x2, v2, a2, h = 0.12, 0.0, -35.0, 0.08, -0.8, 0.0, 0.068
    cons = [(0, 0, x1), (0, 1, v1), (0, 2, a1), (h, 0, x2), (h, 1, v2), (h, 2, a2)]
    c = polynomial_coefficients(cons, h)
    closed = quintic_coefficients(x1, v1, a1, x2, v2, a2, h)
    np.testing.assert_allclose(c, closed, rtol=1e-12, atol=1e-14 * np.abs(closed).max())


def test_septic_with_jerk_constraints():
    h = 0.1
    start, end = (0.0, 0.5, 10.0, 300.0), (0.05, -0.2, -5.0, -100.0)
    cons = [(0.0, o, start[o]) for o in range(4)] + [(h, o, end[o]) for o in range(4)]
    c = polynomial_coefficients(cons, h)
    assert c.shape == (8,)
    np.testing.assert_allclose(polynomial_derivatives(c, 0.0), start, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(polynomial_derivatives(c, h), end, rtol=1e-9, atol=1e-9)


def test_via_point_and_snap_constraint():
    # A quartic through a via point, and a sextic with snap fixed at one end.
    c = polynomial_coefficients([(0, 0, 0), (0, 1, 0), (0.5, 0, 0.3), (1, 0, 1), (1, 1, 0)], 1.0)
    assert c.shape == (5,)
    assert polynomial_derivatives(c, 0.5)[0] == pytest.approx(0.3, abs=1e-14)
    cons = [(0, 0, 0), (0, 1, 0), (0, 2, 0), (0, 4, 7.0), (2, 0, 1), (2, 1, 0), (2, 2, 0)]
    c = polynomial_coefficients(cons, 2.0)
    assert polynomial_derivatives(c, 0.0, snap=True)[4] == pytest.approx(7.0, rel=1e-12)
    assert polynomial_derivatives(c, 2.0)[0] == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("cons, match", [
    ([(0, 1, 0), (1, 1, 1)], "do not determine a unique polynomial of degree 1"),   # no position
    ([(0, 0, 0), (0, 2, 1)], "do not determine a unique polynomial"),   # order above degree
    ([(0, 0, 0), (1e-14, 0, 1)], "do not determine a unique polynomial"),  # ill-conditioned
    ([(0, 0, 0), (0.0, 0, 0)], r"constraints\[1\] = .*repeats the order-0 condition at tau = 0 s "
                               r"of constraints\[0\]"),
    ([], "needs at least one constraint"),
    ([(0, 0)], r"constraints\[0\] = \(0, 0\): must be \(tau \[s\], order, value\)"),
    ([(np.nan, 0, 0)], r"constraints\[0\]\[0\] = nan: must be finite"),
    ([(1.5, 0, 0)], r"constraints\[0\]\[0\] = 1.5: tau must lie in the segment \[0, 1\] s"),
    ([(0, 5, 0)], r"constraints\[0\]\[1\] = 5: order must be an integer 0..4"),
    ([(0, 1.0, 0)], r"constraints\[0\]\[1\] = 1: order must be an integer"),   # a float
    ([(0, True, 0)], r"constraints\[0\]\[1\] = True: order must be an integer"),
    ([(0, 0, np.inf)], r"constraints\[0\]\[2\] = inf: must be finite"),
    (7, "must be a sequence of"),
])
def test_polynomial_rejects_bad_constraints(cons, match):
    with pytest.raises(InputError, match=match):
        polynomial_coefficients(cons, 1.0)


def test_polynomial_rejects_bad_duration():
    with pytest.raises(InputError, match=r"^seg\.h = 0: must be > 0 s$"):
        polynomial_coefficients([(0, 0, 0)], 0.0, name="seg")
    with pytest.raises(InputError, match=r"^seg\.h = 1e\+100: segment too short or too long .*overflow$"):
        polynomial_coefficients([(0, o, 0) for o in range(4)] + [(0, 4, 1.0), (1e100, 0, 1)], 1e100,
                                name="seg")                  # snap * h^4 overflows
    h = 1e-120        # c3 = -2 / h^3 overflows
    with pytest.raises(InputError, match=r"^seg\.h = 1e-120: segment too short or too long .*overflow$"):
        polynomial_coefficients([(0, 0, 0), (0, 1, 0), (h, 0, 1), (h, 1, 0)], h, name="seg")


# -- Horner evaluation, eq. (2.2) ------------------------------------------------


def test_polynomial_derivatives_match_numpy_polyder():
    rng = np.random.default_rng(2)
    c = rng.normal(size=8)
    tau = np.linspace(-1.5, 2.0, 11)
    got = polynomial_derivatives(c, tau, snap=True)
    assert len(got) == 5
    for k in range(5):
        np.testing.assert_allclose(got[k], P.polyval(tau, P.polyder(c, k)), rtol=1e-12, atol=1e-12)
    assert len(polynomial_derivatives(c, tau)) == 4


def test_polynomial_derivatives_of_low_degree_are_zero_beyond_degree():
    x, v, a, j, s = polynomial_derivatives([2.0, 3.0], np.array([0.0, 1.0]), snap=True)
    np.testing.assert_array_equal(x, [2.0, 5.0])
    np.testing.assert_array_equal(v, [3.0, 3.0])
    for d in (a, j, s):
        np.testing.assert_array_equal(d, [0.0, 0.0])


def test_polynomial_derivatives_vs_finite_differences():
    c = quintic_coefficients(0.0, 0.0, 34.2, 0.12, 0.0, -35.0, 0.112)
    tau = np.linspace(0.01, 0.1, 9)
    d = 1e-6
    x, v, a, j, s = polynomial_derivatives(c, tau, snap=True)
    for lower, upper, name in ((0, v, "v"), (1, a, "a"), (2, j, "j"), (3, s, "snap")):
        hi = polynomial_derivatives(c, tau + d, snap=True)[lower]
        lo = polynomial_derivatives(c, tau - d, snap=True)[lower]
        np.testing.assert_allclose((hi - lo) / (2 * d), upper, rtol=1e-5, atol=1e-6 * np.abs(upper).max(),
                                   err_msg=name)


def test_polynomial_derivatives_rejects_bad_arguments():
    with pytest.raises(InputError, match=r"^coeffs = \[\]: must have at least one coefficient"):
        polynomial_derivatives([], 0.0)
    with pytest.raises(InputError, match=r"^coeffs = \['a'\]: must be real numbers$"):
        polynomial_derivatives(["a"], 0.0)
    with pytest.raises(InputError, match=r"^tau = 'x': must be real numbers \[s\]$"):
        polynomial_derivatives([1.0], "x")
    with pytest.raises(InputError, match=r"^tau\[0\] = nan: must be finite$"):
        polynomial_derivatives([1.0], [np.nan])
    with pytest.raises(InputError, match=r"^tau = \(2,\): must broadcast against coeffs\[\.\.\., 0\] "
                                         r"of shape \(3,\)$"):
        polynomial_derivatives(np.ones((3, 6)), [0.0, 1.0])
    with pytest.raises(InputError, match=r"^tau\[1\] = 1e\+100: the polynomial overflows at this time$"):
        polynomial_derivatives([0.0, 1.0, 1.0, 1.0, 1.0, 1.0], [1.0, 1e100])


def test_laws_re_exports_the_cam_laws():
    from hymac.motion import cam_laws

    for name in cam_laws.__all__:
        assert getattr(laws, name) is getattr(cam_laws, name)


def test_closed_form_matches_a_symbolic_inversion_of_eq_2_12():
    # sympy inverts the (corrected) matrix of eq. (2.12); the closed form of eq. (2.13)
    # implemented here must agree with it at arbitrary numbers
    import sympy as sp

    x1, v1, a1, x2, v2, a2, t = sp.symbols("x1 v1 a1 x2 v2 a2 t", real=True)
    A = sp.Matrix([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
                   [1, t, t ** 2, t ** 3, t ** 4, t ** 5],
                   [0, 1, 2 * t, 3 * t ** 2, 4 * t ** 3, 5 * t ** 4],
                   [0, 0, 2, 6 * t, 12 * t ** 2, 20 * t ** 3]])
    C = A.LUsolve(sp.Matrix([x1, v1, a1, x2, v2, a2]))
    f = sp.lambdify((x1, v1, a1, x2, v2, a2, t), list(C), "numpy")
    rng = np.random.default_rng(3)
    for _ in range(20):
        args = (*rng.normal(size=6), rng.uniform(0.01, 1.0))
        np.testing.assert_allclose(quintic_coefficients(*args), f(*args), rtol=1e-9, atol=1e-9)
