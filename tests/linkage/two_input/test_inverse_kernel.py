"""The compiled servo continuation (issue 14, item 6's speed): the same servo angles as the
Python continuation (its reference) to round-off, on both assembly modes of the five-bar
and on the press, with the branch kept; passages through the servo's dead centre named,
jumps between the two branches refused."""

import numpy as np
import pytest

from hymac.errors import FeasibilityError, InputError
from hymac.linkage.two_input.five_bar import FiveBar
from hymac.linkage.two_input.inverse import branch_crossings, solve_servo
from hymac.linkage.two_input.seven_link import SevenLinkPress
from tests.linkage.two_input.helpers import smooth_motion

GEOM = dict(ground=0.25, crank1=0.06, crank2=0.08, coupler1=0.25, coupler2=0.22)
T = 0.4


def _linkages():
    out = [FiveBar(**GEOM, point=(0.2, 0.03), assembly=s, output_angle=0.3) for s in (1, -1)]
    loop = FiveBar(ground=0.30, crank1=0.08, crank2=0.06, coupler1=0.28, coupler2=0.26)
    out.append(SevenLinkPress(loop, rod=0.35, guide=0.15))
    return out


def _forward(link, q20, amp, n=241):
    """Output u, v, a of a smooth input motion (the round trip's forward half)."""
    t = np.linspace(0.0, T, n)
    m = smooth_motion(t, 0.3, 2 * np.pi / T, q20, amp, 2.5)
    d = link.output_derivatives(m.q1, m.q2)
    v = d.u1 * m.w1 + d.u2 * m.w2
    a = d.u1 * m.a1 + d.u2 * m.a2 + d.u11 * m.w1 ** 2 + 2 * d.u12 * m.w1 * m.w2 + d.u22 * m.w2 ** 2
    return t, m, d, v, a


@pytest.mark.parametrize("k", range(3), ids=["five-bar mode+", "five-bar mode-", "press"])
def test_the_compiled_continuation_is_the_python_one(k):
    link = _linkages()[k]
    q20 = 2.0 if k < 2 else 1.2
    t, m, d, v, a = _forward(link, q20, 0.25 if k < 2 else 0.15)
    assert np.all(np.isfinite(d.u))
    res = {meth: solve_servo(link, t, d.u, v, a, m.q1, m.w1, m.a1, q20 + 0.05, method=meth)
           for meth in ("compiled", "python")}
    # both stop Newton at |u - u(t)| <= tol = 1e-12 max(1, |u|) m, so each q2 lies within
    # tol / |u_2| of the root (the last step of a quadratically converging Newton lands far
    # closer): |difference| <= 2 tol / |u_2| sample by sample
    tol = 1e-12 * max(1.0, float(np.max(np.abs(d.u))))
    bound = 2.0 * tol / np.abs(d.u2)
    assert np.all(np.abs(res["compiled"].q2 - res["python"].q2) <= bound + 1e-15)
    np.testing.assert_allclose(res["compiled"].q2, m.q2, atol=1e-8)     # the branch kept
    assert res["compiled"].warnings == res["python"].warnings


def test_a_passage_through_the_servo_dead_centre_is_named():
    # the round trip of test_five_bar crosses du/dq2 = 0 (a consistent passage: the
    # forward motion is smooth there): followed, and the interval named as a warning
    link = _linkages()[0]
    t, m, d, v, a = _forward(link, 2.0, 0.25, n=201)
    assert np.any(np.sign(d.u2[:-1]) * np.sign(d.u2[1:]) < 0)
    r = solve_servo(link, t, d.u, v, a, m.q1, m.w1, m.a1, 2.05)
    np.testing.assert_allclose(r.q2, m.q2, atol=1e-9)
    named = [w for w in r.warnings if "dead centre" in w]
    assert named and "ms" in named[0]


def test_branch_crossings_tell_a_passage_from_a_jump():
    t = np.linspace(0.0, 0.01, 11)
    q2 = 1.0 + 20.0 * t                       # moving at 20 rad/s through the dead centre
    u2 = 0.055 - 10.0 * t                     # du/dq2 changes sign between t = 5 and 6 ms
    w2 = np.full_like(t, 20.0)
    assert branch_crossings(t, q2, u2, w2) == [(5, True)]
    # the other root of a fold at 0.2 rad distance: the speeds do not carry the angle there
    jump = q2.copy()
    jump[6:] += 0.2
    assert branch_crossings(t, jump, u2, w2)[0] == (5, False)
    assert branch_crossings(t, q2, np.abs(u2) + 0.01, w2) == []


def test_a_jump_between_branches_is_refused():
    # the consistent passage above with the output speed reversed after it: the solved
    # servo speeds then point away from the step the angle takes (a jump the motion does
    # not account for), which must be refused, naming the interval
    link = _linkages()[0]
    t, m, d, v, a = _forward(link, 2.0, 0.25, n=201)
    i = int(np.nonzero(np.sign(d.u2[:-1]) * np.sign(d.u2[1:]) < 0)[0][0])
    v = v.copy()
    v[i + 1:i + 3] *= -1.0
    with pytest.raises(FeasibilityError) as e:
        solve_servo(link, t, d.u, v, a, m.q1, m.w1, m.a1, 2.05)
    assert "ms" in str(e.value.value)


def test_bad_method():
    link = _linkages()[0]
    t, m, d, v, a = _forward(link, 2.0, 0.25, n=11)
    with pytest.raises(InputError) as e:
        solve_servo(link, t, d.u, v, a, m.q1, m.w1, m.a1, 2.05, method="fortran")
    assert e.value.field == "method"


def _sympy_slopes(link):
    """``(u, du/dq1, du/dq2)`` of ``link`` as lambdified sympy derivatives of its closed-form
    output (the loop's circle intersection, and the press' slider dyad)."""
    import sympy as sp
    q1, q2 = sp.symbols("q1 q2", real=True)
    loop = getattr(link, "loop", link)
    g, r1, r2, b1, b2 = (sp.nsimplify(v) for v in (loop.ground, loop.crank1, loop.crank2,
                                                   loop.coupler1, loop.coupler2))
    p, h = (sp.nsimplify(v) for v in loop.point_offsets)
    cx, cy = r1 * sp.cos(q1), r1 * sp.sin(q1)
    rx, ry = g + r2 * sp.cos(q2) - cx, r2 * sp.sin(q2) - cy
    s = sp.sqrt(rx ** 2 + ry ** 2)
    cg = (b1 ** 2 + s ** 2 - b2 ** 2) / (2 * b1 * s)
    sg = loop.assembly * sp.sqrt(1 - cg ** 2)
    e1x, e1y = (rx * cg - sg * ry) / s, (ry * cg + sg * rx) / s
    px, py = cx + p * e1x - h * e1y, cy + p * e1y + h * e1x
    n = link.output_direction_vector
    if hasattr(link, "loop"):
        rod, guide = sp.nsimplify(link.rod), sp.nsimplify(link.guide)
        u = n[0] * guide + n[1] * (py - sp.sqrt(rod ** 2 - (guide - px) ** 2))
    else:
        u = n[0] * px + n[1] * py
    u = u - link.output_origin
    return sp.lambdify((q1, q2), [u, sp.diff(u, q1), sp.diff(u, q2)], "mpmath")


@pytest.mark.parametrize("k", range(3), ids=["five-bar mode+", "five-bar mode-", "press"])
def test_the_kernel_slopes_are_the_closed_form_derivatives(k):
    # the kernel's (u, du/dq1, du/dq2) against (a) the linkage's own numpy output_slopes
    # (the Python continuation's) and sympy's derivatives of the closed form evaluated at
    # 30 digits: round-off, 1e-14 of the scale |u| + |du/dq| over 200 configurations; (b)
    # central differences of the linkage's output at h = 1e-5 rad: truncation h^2/6 |u'''|
    # (< 1e-10 m/rad for links < 0.4 m) plus round-off eps |u| / h (~1e-12)
    import mpmath as mp
    from hymac.linkage.two_input.compiled import pack
    link = _linkages()[k]
    prm, _ = pack(link)
    exact = _sympy_slopes(link)
    rng = np.random.default_rng(k)
    with mp.workdps(30):          # for this test only: other references keep their digits
        _compare_slopes(link, prm, exact, rng, mp)


def _compare_slopes(link, prm, exact, rng, mp):
    from hymac.linkage.two_input.inverse_kernel import output_slopes
    done = 0
    for q1, q2 in rng.uniform(-np.pi, np.pi, (400, 2)):
        got = np.array(output_slopes(q1, q2, prm))
        ref = np.array([float(z) for z in link.output_slopes(q1, q2)])
        if not np.all(np.isfinite(ref)):
            assert not np.all(np.isfinite(got))       # does not assemble: NaN, not garbage
            continue
        scale = np.sum(np.abs(ref))
        assert np.max(np.abs(got - ref)) < 1e-14 * scale
        sym = np.array([float(mp.re(z)) for z in exact(mp.mpf(q1), mp.mpf(q2))])
        assert np.max(np.abs(got - sym)) < 1e-14 * scale
        h = 1e-5
        fd = [(link.output(q1 + h, q2) - link.output(q1 - h, q2)) / (2 * h),
              (link.output(q1, q2 + h) - link.output(q1, q2 - h)) / (2 * h)]
        assert np.max(np.abs(got[1:] - np.array(fd, float))) < 1e-9
        done += 1
        if done == 200:
            break
    assert done == 200
