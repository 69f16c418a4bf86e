"""Which rank loss a two-input linkage's output meets, for any output (issue 14 item 2,
audit): the five-bar's output point P is a coupler point, not necessarily the joint E.

Eq. (R) of :mod:`hymac.linkage.two_input.five_bar`::

    det dP/dq = a1 a2 |P - C| sin(theta - q1) sin(phi2 - q2) / (b1 sin(phi2 - phi1))

so with P off E, crank 1 in line with coupler 1 (E's type I) does not stop P, and dP/dq
loses rank where crank 1 is in line with C -> P instead.  The tests derive it from the
loop's constraint equations by finite differences, and check the events and warnings that
the analysis gives on the bundled path example and on coordinate outputs."""

import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.base import TwoInputMotion
from hymac.linkage.two_input.five_bar import FiveBar
from hymac.linkage.two_input.singularity import event_warnings, singularity_events

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
GEOM = dict(ground=0.25, crank1=0.06, crank2=0.08, coupler1=0.25, coupler2=0.22)
OFFSET = (0.2, 0.03)


def _fd_jacobian(fb, q1, q2, h=1e-5):
    """dP/dq by central differences of the positions alone (the constraint solution):
    error ~ h^2 |P'''| / 6 ~ 1e-11 m/rad for links of 0.1 m."""
    def P(a, b):
        return fb.loop_state(a, b)[0]["P"][0]
    c1 = (P(q1 + h, q2) - P(q1 - h, q2)) / (2 * h)
    c2 = (P(q1, q2 + h) - P(q1, q2 - h)) / (2 * h)
    return np.stack([c1, c2], axis=1)


def _bisect(f, lo, hi, n=200):
    flo = f(lo)
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        if np.sign(f(mid)) == np.sign(flo):
            lo, flo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_point_jacobian_determinant_is_eq_R():
    fb = FiveBar(**GEOM, point=OFFSET)
    rng = np.random.default_rng(4)
    q1 = rng.uniform(0, 2 * math.pi, 200)
    q2 = rng.uniform(0, 2 * math.pi, 200)
    ok = fb.assembles(q1, q2)
    q1, q2 = q1[ok], q2[ok]
    J = _fd_jacobian(fb, q1, q2)
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    j = fb.loop_jacobians(q1, q2)
    cp = math.hypot(*OFFSET)
    eq_r = (fb.crank1 * fb.crank2 * cp * j.point_line * j.inverse_servo
            / (fb.coupler1 * j.direct))
    # finite-difference error ~1e-11 m/rad in each entry, entries <= 0.3 m/rad
    np.testing.assert_allclose(det, eq_r, atol=1e-9)
    assert np.max(np.abs(det)) > 1e-3                 # not a vacuous comparison
    # P = E: the factor of crank 1 is E's own type-I measure
    e = FiveBar(**GEOM).loop_jacobians(q1, q2)
    np.testing.assert_allclose(e.point_line, e.inverse_constant, atol=1e-15)
    assert FiveBar(**GEOM).point_at_joint and not fb.point_at_joint


def test_crank_in_line_with_coupler_1_stops_the_joint_not_an_offset_point():
    q2 = 2.0
    off, joint = FiveBar(**GEOM, point=OFFSET), FiveBar(**GEOM)
    q1 = _bisect(lambda a: float(off.loop_jacobians(a, q2).inverse_constant), 0.3, 1.2)
    assert abs(float(off.loop_jacobians(q1, q2).inverse_constant)) < 1e-12
    col_e = _fd_jacobian(joint, q1, q2)[:, 0]
    col_p = _fd_jacobian(off, q1, q2)[:, 0]
    assert np.hypot(*col_e) < 1e-9                     # dE/dq1 = 0 (type I of E)
    assert np.hypot(*col_p) > 0.01                     # P still moves: 0.014 m/rad
    # and no event calls it "the crank cannot move the output" for the offset point
    t = np.linspace(0, 1, 401)
    qq1 = np.linspace(q1 - 0.2, q1 + 0.2, len(t))
    m = TwoInputMotion(t, qq1, 0 * t + 0.4, 0 * t, 0 * t + q2, 0 * t, 0 * t,
                       np.zeros(len(t), bool))
    for output in ("point", "coordinate"):
        kinds = {e.kind for e in singularity_events(off, m, output=output)}
        assert "inverse_constant" not in kinds
    assert "inverse_constant" in {e.kind for e in singularity_events(joint, m)}


def test_crank_in_line_with_c_to_p_is_the_rank_loss_of_dP_dq():
    off = FiveBar(**GEOM, point=OFFSET)
    q2 = 2.0
    q1 = _bisect(lambda a: float(off.loop_jacobians(a, q2).point_line), 0.6, 1.3)
    J = _fd_jacobian(off, q1, q2)
    c1, c2 = J[:, 0], J[:, 1]
    # rank one, both columns non-zero, both across C -> P
    assert abs(c1[0] * c2[1] - c1[1] * c2[0]) < 1e-9
    # (the servo column is 5 mm/rad here, q2 = 2 lying near the servo's own type I)
    assert min(np.hypot(*c1), np.hypot(*c2)) > 1e-3
    pts = off.loop_state(q1, q2)[0]
    cp = pts["P"][0] - pts["C"][0]
    for c in (c1, c2):
        assert abs(c @ cp) / (np.hypot(*c) * np.hypot(*cp)) < 1e-8


@pytest.fixture(scope="module")
def path_example():
    return analyse_two_input(load_two_input(EXAMPLES / "five-bar-path.toml"), ["loop"], 720)


def test_the_path_example_reports_every_rank_loss_of_dP_dq_once(path_example):
    res = path_example
    m = res.motions["loop"]
    fb, mo = m.linkage, m.motion
    J = fb.point_jacobian(mo.q1, mo.q2)
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    idx = np.nonzero(np.sign(det[:-1]) * np.sign(det[1:]) < 0)[0]
    zeros = mo.t[idx] + det[idx] / (det[idx] - det[idx + 1]) * (mo.t[idx + 1] - mo.t[idx])
    # 13.4, 59.2, 120.1, 281.7 ms (3600 points: 59.2 and 281.7 ms)
    assert [round(z * 1e3) for z in zeros] == [13, 59, 120, 282]
    step = m.period / len(m.t)
    events = res.summary()["motions"]["loop"]["singularities"]
    assert len(events) == 4                      # every rank loss and nothing else
    for z, e in zip(zeros, events):
        # the event's time: the zero of its own measure, linear between two samples
        assert abs(e["time"] - z) < step and e["passed"]
    assert [e["kind"] for e in events] == ["inverse_servo", "point_rank"] * 2
    # one warning per event: the path follower's own text joined to it
    assert len(m.warnings) == 4
    for e, w in zip(m.events, m.warnings):     # (located on the motion: 6 digits)
        assert e.obtained == "exact"
        assert w.startswith(f"at t = {e.time * 1e3:.6g} ms") and "path follower" in w
    assert not any("cannot move the output" in w and "crank comes" in w
                   and "coupler 1" in w for w in m.warnings)


def test_coordinate_output_reports_which_input_cannot_move_it():
    # the offset point's y coordinate over a full turn of crank 1, the servo held: du/dq1
    # changes sign where the crank cannot move u (its dead centre), never at E's type I
    off = FiveBar(**GEOM, point=OFFSET)
    t = np.linspace(0, 1, 2001)[:-1]
    q1 = 2 * math.pi * t
    q2 = np.full_like(t, 2.0)
    assert off.assembles(q1, q2).all()
    m = TwoInputMotion(t, q1, 0 * t + 2 * math.pi, 0 * t, q2, 0 * t, 0 * t,
                       np.zeros(len(t), bool))
    ev = singularity_events(off, m, periodic=True)
    u1 = off.output_derivatives(q1, q2).u1
    idx = np.nonzero(np.sign(u1) != np.sign(np.roll(u1, -1)))[0]
    lev = [e for e in ev if e.kind == "constant_leverage"]
    assert len(lev) == len(idx) == 2
    for e, i in zip(lev, idx):
        assert e.passed and abs(e.time - t[i]) <= t[1]
        assert "cannot move the output" in e.describe() and "bounded" in e.describe()
    assert not any(e.kind in ("inverse_constant", "point_rank") for e in ev)


def test_both_leverages_vanishing_together_are_one_dead_centre():
    # u = x(k1 q1 + k2 q2), the differential's form: du/dq1 = k1 x', du/dq2 = k2 x'
    class Linear:
        def output_derivatives(self, q1, q2):
            from hymac.linkage.two_input.base import OutputDerivatives
            th = 1.0 * q1 + 0.5 * q2
            z = 0 * th
            return OutputDerivatives(np.cos(th), -np.sin(th), -0.5 * np.sin(th), z, z, z)

    t = np.linspace(0, 1, 720, endpoint=False)
    q1 = 2 * math.pi * t + 0.3
    m = TwoInputMotion(t, q1, 0 * t, 0 * t, 0 * t, 0 * t + 1.0, 0 * t,
                       np.zeros(len(t), bool))
    ev = singularity_events(Linear(), m, periodic=True)
    assert [e.kind for e in ev] == ["dead_centre"] * 2
    assert [round(e.time, 4) for e in ev] == [round((math.pi - 0.3) / (2 * math.pi), 4),
                                              round((2 * math.pi - 0.3) / (2 * math.pi), 4)]


def test_event_warnings_joins_the_followers_texts_and_keeps_the_rest():
    fb = FiveBar(**GEOM, point=OFFSET)
    t = np.linspace(0.0, 0.1, 101)
    from hymac.linkage.two_input.singularity import SingularityEvent
    e = SingularityEvent(0.0502, "point_rank", 1e-3, True)
    follower = ("the path passes through a singular configuration at t = 50.1234 ms (dP/dq "
                "loses rank: both inputs move the point along one line, the servo along the "
                "path): the Jacobian [dP/dq2, -dX/ds] loses rank there and so on")
    far = follower.replace("50.1234", "80")
    other = "the point goes 0.5 times round the path"
    out = event_warnings([e], [follower, far, other], False, t)
    assert out[0].startswith("at t = 50.2 ms passes through") and out[0].endswith(
        "finds it at t = 50.1234 ms: the Jacobian [dP/dq2, -dX/ds] loses rank there and so on")
    assert out[1:] == [far, other]
    cont = "the servo passes its dead centre at t = 49 ... 51 ms (du/dq2 changes sign)"
    s = SingularityEvent(0.0502, "servo_leverage", 1e-3, True)
    assert event_warnings([s], [cont], False, t) == [
        s.describe() + "; the servo's continuation passes it between t = 49 and 51 ms "
        "(du/dq2 changes sign)"]
    assert fb.point_at_joint is False
