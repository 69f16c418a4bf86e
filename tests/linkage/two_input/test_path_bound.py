"""What path mode's passage figures are bounded by, and under which assumption (issue 14,
left open 7a).

Two candidate assumptions:

* **S: the path is the spline through the points.**  Then every figure is the spline's,
  and its error the numerics'.  But the spline's own motion through a rank-loss passage is
  not smooth: solved at 60 digits (``spline_reference.py``) it departs from the smooth
  crossing by orders of magnitude more than any fit's error next to the rank loss (a
  fold or a sharp turn: the points' and the spline's tiny miss of a crossable curve,
  amplified by the rank loss).  No bound of the fitted figures holds under S.
* **T: the points sample a smooth path that the servo crosses at a finite
  acceleration** (as a curve traced by a smooth servo swing is).  The passage fits are
  that path's motion, and their stated error (:class:`~hymac.linkage.two_input.passage.
  PassageFit`, carried into a ``"bounded"`` extreme by
  :func:`~hymac.analysis.two_input_path_exact.fit_bound`) is an estimate of the fit's
  error against it.  Tested here on a curve in closed form sampled at N points: every
  ``"bounded"`` extreme holds the closed form's extreme within its bound, and the bound
  is within 30 times the true error (measured 1.9 to 6.2 times at 1000 and 2000
  points, 14 at 4000).
"""

from dataclasses import replace

import mpmath as mp
import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.linkage.two_input.path import ClosedPath, PathSpec, _crank_at, follow_path
from tests.linkage.two_input.helpers import (PATH_PERIOD, PATH_W1, five_bar_path,
                                             traced_servo)
from tests.linkage.two_input.path_reference import TracedPath
from tests.linkage.two_input.spline_reference import point_mp, spline_mp, true_solution

T, W1 = PATH_PERIOD, PATH_W1


@pytest.fixture(scope="module")
def machine():
    return five_bar_path()


@pytest.fixture(scope="module")
def bundled(machine):
    # the bundled points (1000, 12 digits) of the curve traced by q2 = 2 + 0.1 sin(q1 - 0.3)
    link = replace(machine.linkage, output_origin=0.0)
    path = machine.paths["loop"].path
    n = 360
    t = np.arange(n + 1) * (T / n)
    q1, w1, a1 = 0.3 + W1 * t, np.full_like(t, W1), 0 * t
    r = follow_path(link, path, t, q1, w1, a1, 2.0, allow_branch_change=True)
    return link, path, r, (t, q1, w1, a1)


def test_the_60_digit_reference_is_the_spline_and_the_five_bar(bundled):
    link, path, r, (t, q1, w1, a1) = bundled
    with mp.workdps(60):
        for s in (0.0123, 0.2, path.length - 1e-4):
            for order in (0, 1, 2, 3):
                got = [float(v) for v in spline_mp(path, mp.mpf(s), order)]
                np.testing.assert_allclose(got, path.at(s, order), rtol=1e-13,
                                           atol=1e-13 * max(1.0, abs(path.at(s, order)).max()))
        got = [float(v) for v in point_mp(link, mp.mpf(0.7), mp.mpf(2.05))]
        np.testing.assert_allclose(got, link.state(0.7, 2.05).points["P"][0], rtol=1e-14)
    # far from every passage (200 ms; the conditioning ~0.5) the follower's direct rates
    # are the spline's own solution's to the round-off the conditioning amplifies
    k = np.array([180, 181, 200])
    m = r.motion
    ref = true_solution(link, path, t[k], (q1[k], w1[k], a1[k]), (m.q2[k], r.s[k]))
    np.testing.assert_allclose(ref[:, 0], m.q2[k], rtol=0, atol=1e-13)
    np.testing.assert_allclose(ref[:, 1], m.w2[k], rtol=0, atol=1e-10)
    np.testing.assert_allclose(ref[:, 2], m.a2[k], rtol=0, atol=1e-7)


def test_under_s_the_splines_own_motion_is_not_the_smooth_crossing(bundled):
    # assumption S fails at the passages: at the core's edges the spline's 60-digit motion
    # is the fit's to within the fit's error, but at a hundredth of the core from the rank
    # loss its acceleration departs by 30 ... 4000 rad/s^2 (measured 33, 770, 49, 3600),
    # over 300 times the fit's stated error (0.01 ... 0.05 rad/s^2; measured 1000 to
    # 3.6e5 times), and from the
    # closed-form crossing alike: the spline is not crossable at a finite acceleration,
    # so no bound of the fitted figures can be the spline's
    link, path, r, (t, q1, w1, a1) = bundled
    assert len(r.passages) == 4
    for f in r.passages:
        g = f.te + f.delta * np.array([-1.0, -0.01, 0.01, 1.0])
        crank = np.array([_crank_at(t, q1, w1, a1, tq) for tq in g]).T
        q, _, a = f.evaluate(g, "q2")
        y, _, _ = f.evaluate(g, "s")
        ref = true_solution(link, path, g, crank, (q, y))
        da = np.abs(ref[:, 2] - a)
        assert da[0] <= f.error["a2"] and da[3] <= f.error["a2"], f.te
        assert min(da[1], da[2]) > 300 * f.error["a2"], (f.te, da, f.error["a2"])
        closed_form = -0.1 * W1 ** 2 * np.sin(crank[0, 1:3] - 0.3)
        assert np.all(np.abs(ref[1:3, 2] - closed_form) > 300 * f.error["a2"])


Q10, Q20, AMP = 0.4, 2.05, 0.1


@pytest.mark.parametrize("n_points", [1000, 2000])
def test_under_t_the_bounded_extremes_hold_a_closed_form_curve_sampled_at_n_points(
        machine, n_points):
    # the curve traced by q2 = 2.05 + 0.1 sin(q1 - 0.4) (a servo dead centre at 5.72 ms,
    # the servo's peak speed and torque in its passage core) given as n_points points,
    # evenly in the tracing angle: the spline through them, the analysis at 360 samples.
    # Its "bounded" extremes hold the closed-form curve's extremes within their bounds
    # (measured: speed 7.97e-8 within 1.54e-7 at 1000 points, 8.3e-9 within 2.9e-8 at
    # 2000; torque 3.7e-8 within 1.0e-7, 3.4e-9 within 2.1e-8), and the bounds are not
    # loose by orders of magnitude: within 30 times the true error (measured 1.9 ... 6.2)
    link = replace(machine.linkage, output_origin=0.0)
    sig = np.arange(n_points) * (2 * np.pi / n_points)
    pts = TracedPath(link, Q10, Q20, AMP).at(sig).T
    spec = PathSpec("pts", ClosedPath(pts), T, allow_branch_change=True)
    res = analyse_two_input(replace(machine, paths={"pts": spec}), ["pts"], points=360)
    servo = res.motions["pts"].hybrid["servo"]
    truth, h, _ = traced_servo(machine, link, Q10, Q20, AMP)
    bounded = 0
    for q in ("speed", "torque"):
        y = truth[q]
        curv = np.max(np.abs(np.diff(np.concatenate([y[-1:], y, y[:1]]), 2))) / h ** 2
        for end, pick in (("max", np.max), ("min", np.min)):
            e = getattr(servo.extremes[q], end)
            if e.obtained != "bounded":
                continue
            bounded += 1
            # the dense maximum, within the parabola's rise over half a step
            lo, hi = pick(y), pick(y) + (1 if end == "max" else -1) * curv * (h / 2) ** 2 / 2
            if q == "speed":
                lo = hi = (1 if end == "max" else -1) * machine.servo_drive.reduction * AMP * W1
            lo, hi = min(lo, hi), max(lo, hi)
            tol = 1e-13 * np.max(np.abs(y))
            assert e.value - e.bound - tol <= hi and lo <= e.value + e.bound + tol, (q, end, e)
            miss = max(abs(e.value - lo), abs(e.value - hi))
            assert e.bound <= 30 * miss, (q, end, e.bound, miss)
    assert bounded == 2          # the servo's peak speed and peak torque
