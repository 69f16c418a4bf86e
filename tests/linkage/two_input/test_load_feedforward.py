"""The position-consistent load feed-forward of the two-input loop
(:mod:`hymac.simulation.two_input_load_feedforward`, issue 14 item 5): eq. (1) from the
virtual work against sympy and the Lagrange torques, the feed-forward equal to the inverse
analysis' torque on the design, bit-identical runs without a load, and the bundled press'
overshoot removed (measured against the feed-forward by phase)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input import FiveBar, LinkMass, input_torques
from hymac.linkage.two_input.compiled import direct_terms, pack
from hymac.linkage.two_input.seven_link import SevenLinkPress
from hymac.simulation.two_input import loop_setup, simulate_two_input
from hymac.simulation.two_input_load_feedforward import load_torque, load_torques
from hymac.simulation.two_input_stroke import output_excursions
from tests.linkage.two_input.helpers import both_strokes_drawing, smooth_motion

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
LOOP = dict(ground=0.30, crank1=0.08, crank2=0.05, coupler1=0.32, coupler2=0.26)
MASSES = {"crank1": LinkMass(4.0, 0.3, 4e-3), "crank2": LinkMass(3.0, 0.3),
          "coupler1": LinkMass(6.0), "coupler2": LinkMass(5.0)}


@pytest.fixture(scope="module")
def press():
    m = load_two_input(EXAMPLES / "seven-link-press.toml")
    return m, analyse_two_input(m, ["dwell_press", "drawing"]).motions


def _ram_travel(link):
    """The seven-link press' ram travel ``u(q1, q2)`` in closed form (sympy): the five-bar's
    E by circle intersection, the rod to the vertical guide, ``u = -y_G - u_0``."""
    q1, q2 = sp.symbols("q1 q2", real=True)
    fb = link.loop
    C = sp.Matrix([fb.crank1 * sp.cos(q1), fb.crank1 * sp.sin(q1)])
    D = sp.Matrix([fb.ground + fb.crank2 * sp.cos(q2), fb.crank2 * sp.sin(q2)])
    r = D - C
    s = sp.sqrt(r.dot(r))
    along = (fb.coupler1 ** 2 - fb.coupler2 ** 2 + s ** 2) / (2 * s)
    height = fb.assembly * sp.sqrt(fb.coupler1 ** 2 - along ** 2)
    E = C + along * r / s + height * sp.Matrix([-r[1], r[0]]) / s
    p, hh = fb.point_offsets
    e = (E - C) / fb.coupler1
    P = C + p * e + hh * sp.Matrix([-e[1], e[0]])
    yG = P[1] - sp.sqrt(link.rod ** 2 - (link.guide - P[0]) ** 2)
    return q1, q2, -yG - link.output_origin


def test_the_load_torque_is_the_virtual_work_of_the_force_sympy():
    # eq. (1): the load F along +u does the virtual work F du = F (u_1 dq1 + u_2 dq2), so
    # Lagrange's equations carry Q_2 = F du/dq2 and the servo balances it with
    # -F du/dq2 / n2 on its shaft.  Checked: sympy's du/dq2 of the closed-form travel
    # against the compiled Jacobian the kernel uses (both exact to round-off: 1e-12 m/rad
    # on a ~0.1 m/rad Jacobian), and the difference of the Lagrange torques of
    # input_torques with and without F (their load term, to round-off of the torque)
    link = SevenLinkPress(FiveBar(**LOOP, masses=MASSES, gravity=9.81), rod=0.45,
                          guide=0.15, rod_mass=LinkMass(8.0), ram_mass=40.0,
                          output_origin=0.3)
    q1s, q2s, u = _ram_travel(link)
    du2 = sp.lambdify((q1s, q2s), sp.diff(u, q2s), "math")
    uf = sp.lambdify((q1s, q2s), u, "math")
    prm, _ = pack(link)
    t = np.linspace(0.0, 0.6, 13)
    motion = smooth_motion(t, 0.75, 2 * np.pi / 0.6, 0.4, 0.3, 1 / 0.6)
    F, n2 = -20e3, 5.0
    with_f = input_torques(link, motion, F)
    without = input_torques(link, motion, None)
    for k in range(len(t)):
        q1, q2, w1, w2 = motion.q1[k], motion.q2[k], motion.w1[k], motion.w2[k]
        terms = direct_terms(q1, q2, w1, w2, prm)
        assert terms[7] == pytest.approx(uf(q1, q2), abs=1e-12)
        assert terms[9] == pytest.approx(du2(q1, q2), abs=1e-12)
        lagrange = float(with_f.tau2[k] - without.tau2[k])          # [N m] on the crank
        assert lagrange == pytest.approx(-F * du2(q1, q2), rel=1e-9, abs=1e-9)
        # the kernel's function on a side of one table piece of constant force -F
        lpos, lforce = np.array([-1.0, 1.0]), np.array([-F, -F])
        got = load_torque(terms[7], terms[9], 1.0, 0, n2, lpos, lforce, 1)
        assert got * n2 == pytest.approx(lagrange, rel=1e-12, abs=1e-9)
        assert load_torque(terms[7], terms[9], 0.0, 0, n2, lpos, lforce, 1) == 0.0  # stick


def test_the_feed_forward_is_the_analysis_torque_on_the_design(press):
    # on the design (the analysis' points, q = q_d) the load-free spline plus eq. (1) at
    # the state is the inverse analysis' servo torque: one subtraction and one addition
    # of the same load torque (<= 2 ulp of the larger), plus the force's change between
    # the designed x and the compiled u(q_d) (|u - x| <= 1e-12 m on the table's steepest
    # piece, 2e7 N/m: <= 2e-5 N, times |u_2| / n2 <= 0.02 m/rad: 4e-7 N m)
    m, motions = press
    for name in ("dwell_press", "drawing"):
        a = motions[name]
        st = loop_setup(m, a)
        mo = a.motion
        states = np.ascontiguousarray(np.column_stack([mo.q1, mo.q2, mo.w1, mo.w2]))
        prm, _, _, _, _, lpos, lforce, stroke = st.compiled
        # the design's dwells are at rest (v = 0 exactly; the compiled u' there is
        # round-off of either sign): held, as the located loop holds them
        held = (np.asarray(a.v) == 0.0).astype(float)
        lt = load_torques(states, prm, float(m.servo_drive.reduction), lpos, lforce, stroke,
                          held)
        assert np.count_nonzero(lt) > 10                 # the load acts on the design
        ff = st.feed_forward(mo.q1 - mo.q1[0]) + lt
        want = np.asarray(a.hybrid["servo"].torque, float)
        ulp = np.spacing(np.maximum(np.abs(want), np.abs(lt)))
        assert np.all(np.abs(ff - want) <= 2 * ulp + 4e-7), name
        # and the feed-forward by phase is the analysis' spline itself
        ph = loop_setup(m, a, load_feedforward="phase")
        assert ph.feed_forward is ph.design_feed_forward
        np.testing.assert_allclose(ph.feed_forward(mo.q1 - mo.q1[0]), want, rtol=0,
                                   atol=1e-12 * np.max(np.abs(want)))


def test_without_a_load_the_run_is_bit_identical(press):
    # no load: the same spline object and no load term -- the state law is the phase law
    # (the loop before this change) bit for bit, compiled and Python, RK4 and DOP853
    m, motions = press
    spec = dataclasses.replace(m.motions["dwell_press"], load=None)
    m0 = dataclasses.replace(m, motions={"dwell_press": spec})
    a0 = analyse_two_input(m0, ["dwell_press"]).motions["dwell_press"]
    st = loop_setup(m0, a0)
    assert st.feed_forward is st.design_feed_forward
    for kw in (dict(), dict(integrator="dop853"), dict(engine="python", cycles=1, steps=360)):
        new = simulate_two_input(m0, a0, **kw)
        old = simulate_two_input(m0, a0, load_feedforward="phase", **kw)
        for f in ("q1", "q2", "w1", "w2", "u", "servo_torque", "motor_torque"):
            np.testing.assert_array_equal(getattr(new, f), getattr(old, f), err_msg=f)


def test_the_press_no_longer_overshoots(press):
    # measured (720 RK4 steps a cycle, 3 cycles): by phase the ram reaches 106.22 mm on
    # the 100 mm stroke (6.24 mm output error, the stroke warning); at the state it tracks
    # to 0.035 mm and stays within 0.02 mm of 100 mm -- no excursion.  The drawing:
    # 0.138 -> 0.021 mm.
    m, motions = press
    for name, factor in (("dwell_press", 0.01), ("drawing", 0.2)):
        a = motions[name]
        new = simulate_two_input(m, a, cycles=3)
        old = simulate_two_input(m, a, cycles=3, load_feedforward="phase")
        assert new.tracking_error < factor * old.tracking_error, name
        assert output_excursions(new, a, m.motions[name]) == []
        if name == "dwell_press":
            assert [e.kind for e in output_excursions(old, a, m.motions[name])] == ["stroke"]
            assert np.max(old.u) > 0.105 and np.max(new.u) < 0.1001
        # the servo's torque stays the design's: peak within 1 % of the analysis'
        peak = float(np.max(np.abs(a.hybrid["servo"].torque)))
        assert abs(float(np.max(np.abs(new.servo_torque))) - peak) <= 0.01 * peak


def test_beside_a_stick_the_load_term_is_eq_1_and_the_figures_say_so(press):
    # a load on both strokes past the bottom dwell holds the drawing's ram at rest there
    # (F+ = -8 kN < F_s < F- = +8 kN); on the sides the reported servo torque is the law
    # plus eq. (1) of the side's force, in the stick the law plus the holding force's
    # (test_stick_feedforward)
    m, _ = press
    m2, a = both_strokes_drawing(m)
    r = simulate_two_input(m2, a, cycles=2, samples=1440, steps=1440)
    st = loop_setup(m2, a, cycles=2, samples=1440, steps=1440)
    sticks = r.load_switches.sticks
    assert len(sticks) == 1 and sticks[0]["end_s"] - sticks[0]["start_s"] > 0.01
    t_rel = r.t - r.t[0]
    inside = (t_rel > sticks[0]["start_s"] + 1e-9) & (t_rel < sticks[0]["end_s"])
    assert inside.sum() > 20 and np.ptp(r.u[inside]) <= 1e-10
    law = np.array([st.torques(*z)[1] for z in zip(r.q1, r.w1, r.q2, r.w2)])
    d = a.linkage.output_derivatives(r.q1, r.q2)
    v = d.u1 * r.w1 + d.u2 * r.w2
    loaded = ~inside & (r.u > 0.0605) & (r.u < 0.1005) & (np.abs(v) > 1e-3)
    n2 = m.servo_drive.reduction
    want = law - np.where(v > 0, -8000.0, 8000.0) * d.u2 / n2
    assert loaded.sum() > 20
    np.testing.assert_allclose(r.servo_torque[loaded], want[loaded], rtol=1e-9, atol=1e-9)


def test_a_bad_law_is_refused(press):
    m, motions = press
    with pytest.raises(InputError, match="^load_feedforward = 'design'"):
        simulate_two_input(m, motions["drawing"], load_feedforward="design")
