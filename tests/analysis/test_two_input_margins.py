"""The two-input margins are the motion's minima, not the samples' (audit of issue 14): the
seven-link press study recorded its least transmission angle at its 60 points (51.223
deg; 51.204 deg at 360), so a design near ``transmission_min`` could pass on the samples
and violate it between them."""

import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_motion_two_input, analyse_path_two_input
from hymac.analysis.two_input_margins import refined_minimum
from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.singularity import transmission_angles
from hymac.studies.two_input_design import design_row

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
DENSE = 20_000


@pytest.fixture(scope="module")
def press():
    return load_two_input(EXAMPLES / "seven-link-press.toml")


def _dense(a):
    t = a.t[0] + np.arange(DENSE) * (a.period / DENSE)
    q1, q2 = a.angles_at(t)
    return t, q1, q2


@pytest.mark.parametrize("motion", ["dwell_press", "drawing"])
def test_the_refined_minima_meet_a_dense_sampling(press, motion):
    a = analyse_motion_two_input(press, press.motions[motion], 60)
    g = a.margins()
    assert g["refined"]
    sampled = transmission_angles(a.linkage, a.motion.q1, a.motion.q2)
    t, q1, q2 = _dense(a)
    dense = transmission_angles(a.linkage, q1, q2)
    # the dense samples are the motion's (the Newton solve meets the output to 1e-13)
    x = press.motions[motion].profile.evaluate(t).x
    assert np.max(np.abs(a.linkage.output(q1, q2) - x)) < 1e-11
    for k, v in g["transmission"].items():
        assert v <= float(np.min(sampled[k]))
        # 20,000 points miss a smooth minimum by at most g'' (h/2)^2 / 2, h = T / 20,000:
        # with |g''| < 1e3 rad/s^2 (measured on these motions) below 3e-7 rad; the
        # refinement's own error (xatol 1e-6 T) is below 1e-10 rad
        assert v == pytest.approx(float(np.min(dense[k])), abs=3e-7)
        assert v <= float(np.min(dense[k])) + 1e-10
    u2 = np.abs(a.linkage.output_derivatives(q1, q2).u2)
    assert g["servo_leverage"] == pytest.approx(float(np.min(u2) / np.max(u2)), abs=1e-6)


def test_the_study_row_takes_the_refined_minimum(press):
    # the row at a study's 60 points records the motion's least angle (the 360-point
    # analysis' refined one, to the refinement's error), never above its samples'
    row60 = design_row(press, "dwell_press", {}, math.radians(30), 0.1, 60)
    a = analyse_motion_two_input(press, press.motions["dwell_press"], 360)
    exact = math.degrees(a.margins()["transmission"]["couplers"])
    assert row60["transmission_angle_min_deg"] == pytest.approx(exact, abs=1e-8)
    a60 = analyse_motion_two_input(press, press.motions["dwell_press"], 60)
    s60 = transmission_angles(a60.linkage, a60.motion.q1, a60.motion.q2)["couplers"]
    assert row60["transmission_angle_min_deg"] <= math.degrees(float(np.min(s60)))


def test_refined_minimum_of_a_known_function():
    # g(t) = cos(2 pi t / T + 0.3): its minimum -1 lies between samples
    T = 0.6
    t = np.arange(17) * (T / 17)

    def g(s):
        return np.cos(2 * np.pi * np.asarray(s) / T + 0.3)
    v, tm = refined_minimum(g, t, g(t), T)
    assert v == pytest.approx(-1.0, abs=1e-12) and v < float(np.min(g(t)))
    assert np.mod(2 * np.pi * tm / T + 0.3, 2 * np.pi) == pytest.approx(np.pi, abs=1e-5)


def test_a_path_design_is_refined_too():
    m = load_two_input(EXAMPLES / "five-bar-path.toml")
    a = analyse_path_two_input(m, m.paths["loop"], 120)
    g = a.margins()
    assert g["refined"]
    sampled = transmission_angles(a.linkage, a.motion.q1, a.motion.q2)
    assert g["transmission"]["couplers"] <= float(np.min(sampled["couplers"]))


@pytest.mark.parametrize("motion", ["rr", "rdr", "rrd"])
def test_the_differential_s_transmission_angle_is_the_motion_s(motion):
    # the thesis rig's in-line slider-crank (r = 60 mm, l = 200 mm, thesis 1.2.3): its
    # transmission angle mu, sin mu = cos phi with sin phi = r sin theta / l, is least
    # where d(sin phi)/d theta = r cos theta / l = 0, at theta = +-90 deg, which each of
    # the thesis' motions passes between its dead centres: mu_min = acos(r / l) exactly
    import hymac
    from hymac.linkage.two_input import differential_machine
    machine = differential_machine(hymac.load_rig())
    exact = math.degrees(math.acos(0.060 / 0.200))
    a = analyse_motion_two_input(machine, machine.motions[motion], 36)
    lk = a.linkage.linkage
    assert (lk.crank_radius, lk.rod_length, lk.offset) == (0.060, 0.200, 0.0)
    sampled = math.degrees(float(np.min(np.arcsin(np.abs(
        a.linkage.transmission_sine(a.motion.q1, a.motion.q2))))))
    row = design_row(machine, motion, {}, points=36, leverage_min=0.0)
    # the refinement to 1e-6 T at a smooth minimum: the angle errs by g'' dt^2 / 2 < 1e-10 deg here
    assert row["transmission_angle_min_deg"] == pytest.approx(exact, abs=1e-9)
    assert a.margins()["slider_crank"] == pytest.approx(math.radians(exact), abs=1e-11)
    # the samples' (what the study row printed before) miss it between them
    assert sampled - exact > 1e-6


@pytest.mark.parametrize("toml, motion, points", [
    ("seven-link-press.toml", "dwell_press", 60), ("five-bar.toml", "lift", 60),
    ("thesis-rig.toml", "rr", 360), ("thesis-rig.toml", "rrd", 360)])
def test_the_servo_angle_range_is_the_motion_s(toml, motion, points):
    # summary.json's servo_angle_rad: the extremes of q2 lie where w2 = dq2/dt changes
    # sign (or at a knot, where w2 may jump through zero: the rig's R-R-D at t = 0);
    # reference: Brent's method on w2 in the sign changes of a 4,000-point grid, the
    # angle there by the chain. A root within xtol = 1e-14 s moves q2 by < 1e-13 rad;
    # the analysis' regula falsi stops at 1e-12 T: < |w2'| (1e-12 T)^2 at a smooth
    # extreme, so the two agree to 1e-10 rad, and no angle of the grid lies outside
    from scipy.optimize import brentq
    from hymac.analysis.two_input_margins import servo_angle_range
    machine = load_two_input(EXAMPLES / toml)
    a = analyse_motion_two_input(machine, machine.motions[motion], points)
    got = servo_angle_range(a)
    assert got["obtained"] == "exact"
    key = (("hybrid", "servo"), "speed")
    tg = a.t[0] + np.arange(4001) * (a.period / 4000)
    w = a.chain.evaluate(tg)[key]
    cand = list(np.asarray(a.chain.knot_times, float)[:-1])
    for i in np.flatnonzero(w[:-1] * w[1:] < 0):
        cand.append(brentq(lambda s: float(a.chain.evaluate(np.array([s]))[key][0]),
                           tg[i], tg[i + 1], xtol=1e-14))
    q = a.angles_at(np.array(cand))[1]
    q_grid = a.angles_at(tg[:-1])[1]
    ref_min, ref_max = min(q.min(), q_grid.min()), max(q.max(), q_grid.max())
    assert got["min"] == pytest.approx(ref_min, abs=1e-10)
    assert got["max"] == pytest.approx(ref_max, abs=1e-10)
    s = float(np.min(a.motion.q2)), float(np.max(a.motion.q2))
    assert got["min"] <= s[0] and got["max"] >= s[1]


@pytest.mark.parametrize("toml, motion", [("seven-link-press.toml", "dwell_press"),
                                          ("seven-link-press.toml", "drawing"),
                                          ("five-bar.toml", "lift")])
def test_the_batched_minima_are_the_scalar_minimiser_s(toml, motion):
    # reference: scipy's bounded scalar minimiser (the refinement's route before it was
    # batched) on every sampled local minimum's bracket, to xatol = 1e-11 T, its own
    # error then g'' (1e-11 T)^2 / 2, nothing. The batched searches stop at 1e-6 T: at a
    # smooth minimum their value is above the motion's by at most g'' (1e-6 T)^2 / 2,
    # g'' bounded by the samples' second difference over h^2 (times 2: the curvature
    # varies over the bracket), plus the chain's round-off (1e-12 rad)
    from scipy.optimize import minimize_scalar
    m = load_two_input(EXAMPLES / toml)
    a = analyse_motion_two_input(m, m.motions[motion], 60)
    got = a.margins()
    T, t = a.period, a.t
    h = T / t.size

    def angles(s):
        return transmission_angles(a.linkage, *a.angles_at(np.array([s])))
    for name, v in transmission_angles(a.linkage, a.motion.q1, a.motion.q2).items():
        left, right = np.roll(v, 1), np.roll(v, -1)
        local = np.flatnonzero((v <= left) & (v <= right))
        ref = min(minimize_scalar(lambda s: float(angles(s)[name][0]),
                                  bounds=(t[k] - h, t[k] + h), method="bounded",
                                  options={"xatol": 1e-11 * T}).fun for k in local)
        curv = 2.0 * float(np.max(np.abs(left - 2 * v + right)[local])) / h ** 2
        bound = curv * (1e-6 * T) ** 2 / 2 + 1e-12
        assert ref - 1e-12 <= got["transmission"][name] <= ref + bound, name
