"""The linkage's terms from one set of kinematic evaluations are the numbers of the
separate calls, to the bit: ``PlanarTermsAt`` (output derivatives, mass matrix, its
gradient, the potential's gradient) and ``output_servo_slope`` (Newton's slope), which
the exact two-input chain uses instead of the separate calls."""

from pathlib import Path

import numpy as np
import pytest

from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.base import PlanarTermsAt, input_torques
from hymac.linkage.two_input.motion import TwoInputMotion

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


@pytest.fixture(params=["seven-link-press.toml", "five-bar.toml", "five-bar-path.toml"])
def linkage_and_angles(request):
    machine = load_two_input(EXAMPLES / request.param)
    link = machine.linkage
    rng = np.random.default_rng(7)
    q1 = machine.crank1_start + np.linspace(0.0, 2 * np.pi, 50)
    q2 = machine.crank2_start + 0.05 * rng.standard_normal(50)
    return link, q1, q2


def test_terms_at_are_the_separate_calls(linkage_and_angles):
    link, q1, q2 = linkage_and_angles
    at = link.terms_at(q1, q2)
    assert isinstance(at, PlanarTermsAt)
    d, e = at.output_derivatives(q1, q2), link.output_derivatives(q1, q2)
    for f in ("u", "u1", "u2", "u11", "u12", "u22"):
        assert _same(getattr(d, f), getattr(e, f)), f
    for a, b in zip((at.mass_matrix(q1, q2),) + at.mass_matrix_gradient(q1, q2),
                    (link.mass_matrix(q1, q2),) + link.mass_matrix_gradient(q1, q2)):
        for f in ("m11", "m12", "m22"):
            assert _same(getattr(a, f), getattr(b, f)), f
    for a, b in zip(at.potential_gradient(q1, q2), link.potential_gradient(q1, q2)):
        assert _same(a, b)
    # the torques of Lagrange's equations through either
    rng = np.random.default_rng(1)
    w1, w2, a1, a2 = (rng.standard_normal(q1.size) for _ in range(4))
    mo = TwoInputMotion(np.arange(q1.size, dtype=float), q1, w1, a1, q2, w2, a2,
                        np.zeros(q1.size, bool), [])
    force = 100.0 * rng.standard_normal(q1.size)
    ta, tb = input_torques(at, mo, force), input_torques(link, mo, force)
    assert _same(ta.tau1, tb.tau1) and _same(ta.tau2, tb.tau2)
    assert np.all(np.isfinite(ta.tau1)) and np.any(ta.tau1 != 0.0)


def test_terms_at_refuses_other_angles(linkage_and_angles):
    link, q1, q2 = linkage_and_angles
    at = link.terms_at(q1, q2)
    with pytest.raises(ValueError, match="other angles"):
        at.mass_matrix(q1 + 1e-3, q2)
    assert _same(at.mass_matrix(q1.copy(), q2.copy()).m11, link.mass_matrix(q1, q2).m11)


def test_servo_slope_is_output_slopes(linkage_and_angles):
    link, q1, q2 = linkage_and_angles
    u, u2 = link.output_servo_slope(q1, q2)
    uu, _, uu2 = link.output_slopes(q1, q2)
    assert _same(u, uu) and _same(u2, uu2)
    d = link.output_derivatives(q1, q2)      # and the analytic derivative, to rounding
    np.testing.assert_allclose(u2, d.u2, rtol=1e-12, atol=1e-15)
