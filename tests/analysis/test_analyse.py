"""The inverse analysis of the thesis rig against the thesis' published numbers and the
physical invariants (chapters 2, 3, 6.3, 7.4, 9.2)."""

import math

import numpy as np
import pytest

from hymac.analysis.analyse import analyse, analyse_motion
from hymac.config import load_rig
from hymac.errors import InputError

RPM = 2 * math.pi / 60


@pytest.fixture(scope="module")
def rig():
    return load_rig()


@pytest.fixture(scope="module")
def result(rig):
    return analyse(rig)


def test_initial_crank_speeds_match_the_constant_speed_design(result):
    # thesis 2.3.1-2.3.2: the initial slider acceleration equals that of a crank turning at
    # 200 rpm (R-R, 34.2 m/s^2) or 100 rpm (R-D-R, R-R-D, 8.56 m/s^2), so the required crank
    # speed at t = 0 (bottom dead centre) is that speed: w = sqrt(a0 / (r (1 + r/l))).
    assert result.motions["rr"].omega[0] == pytest.approx(200 * RPM, rel=2e-3)
    assert result.motions["rdr"].omega[0] == pytest.approx(100 * RPM, rel=2e-3)
    assert result.motions["rrd"].omega[0] == pytest.approx(100 * RPM, rel=2e-3)


def test_one_crank_turn_per_cycle_and_ideal_motor_speed(result):
    for name, w1 in (("rr", 150.6), ("rdr", 75.3), ("rrd", 75.3)):
        m = result.motions[name]
        assert m.revolutions == pytest.approx(1.0)
        assert m.arrangements["hybrid"].constant_speed == pytest.approx(w1, abs=0.05)
        # the servo command is periodic: zero mean servo speed (the rectangle rule is
        # second-order accurate: the quintic joins have jerk steps; across the dwell
        # singularities the crank speed goes as tau^0.5 and the sum converges as h^1.5)
        speed = m.arrangements["hybrid"].servo.speed
        # R-R-D leaves its dwell with a crank-speed step (see the test below): the sample
        # at the step carries it whole, an error of half the step over the cycle.  R-R's
        # servo speed has kinks where the crank acceleration jumps (the dead-centre knots, 0
        # and 112 ms): the periodic rectangle rule errs by at most dt^2 |jump| / 8 on the cell
        # of each, so the mean by G sum|jump| dt^2 / (8 T), G = dw2/dw_crank (a gear ratio)
        dt = m.period / len(speed)
        gear = np.ptp(speed) / np.ptp(m.omega)
        kinks = sum(abs(j.right - j.left) for j in m.jumps if j.quantity == "crank acceleration")
        rr_bound = gear * kinks * dt ** 2 / (8 * m.period) / np.max(np.abs(speed))
        tol = {"rr": rr_bound, "rdr": 1e-3, "rrd": 1.0 / len(speed)}[name]
        assert abs(np.mean(speed)) < tol * np.max(np.abs(speed))


def test_servo_angle_closes_the_cycle(result):
    for m in result.motions.values():
        servo = m.arrangements["hybrid"].servo
        w_end = servo.speed[-1]
        # theta2 at the period (extrapolated one step) returns to theta2(0)
        assert servo.angle[-1] + w_end * servo.step == pytest.approx(servo.angle[0], abs=2e-3)


@pytest.mark.parametrize("name", ["rr", "rdr", "rrd"])
def test_power_balance_lossless(result, name):
    # P1 + P2 (motors) = d/dt of the kinetic energy: J2 w2 alpha2 + w3 T3 (T3 = J a + J'w^2/2)
    m = result.motions[name]
    h = m.arrangements["hybrid"]
    p_motors = h.servo.power + h.constant_speed_motor.power
    dke = h.servo.inertia * h.servo.speed * h.servo.acceleration + m.omega * m.crank_torque
    assert np.allclose(p_motors, dke, atol=1e-9 * np.max(np.abs(dke)))
    # the differential itself is lossless: P_casing + P_sleeve + P_shaft = 0
    assert np.allclose(h.differential_loss, 0.0, atol=1e-9 * np.max(np.abs(dke)))


def test_energy_per_cycle_sums_to_zero_for_the_smooth_motion(rig):
    # over a periodic cycle with no losses and no load the motors return what they give;
    # the power has steps where the quintic joins step in jerk, so the sampled sum errs by
    # at most the rectangle rule's bound dt x TV(P) and converges at least as the step
    def residual(points, exact=False):
        h = analyse_motion(rig, rig.motions["rr"], points=points,
                           exact=exact).arrangements["hybrid"]
        net = sum(r.energy_motoring - r.energy_regenerating
                  for r in (h.servo, h.constant_speed_motor))
        scale = sum(r.energy_motoring for r in (h.servo, h.constant_speed_motor))
        p = h.servo.power + h.constant_speed_motor.power
        bound = (0.3 / points) * float(np.sum(np.abs(np.diff(np.append(p, p[0])))))
        return abs(net) / scale, bound / scale
    # (the crank acceleration steps at the dead centres, where the jerk steps)
    # (the samples' route, exact=False: the trapezoid over the samples)
    (r1, b1), (r2, b2) = residual(360), residual(36000)
    assert r1 < b1 and r2 < b2
    assert r2 < r1 / 100
    # the motion's energies (audit 11, item 8: Gauss-Kronrod on the smooth pieces, as hymac
    # two-input): the balance closes to round-off at any count, the quadrature's bound
    # |K15 - G7| being ~1e-14 J of the ~4.5 J turned over
    for n in (360, 1000):
        r, _ = residual(n, exact=True)
        assert r < 1e-12


def test_dwell_motions_are_flagged_singular_rr_is_not(result):
    assert not result.motions["rr"].singularities
    rdr = result.motions["rdr"]
    times = sorted(s.time for s in rdr.singularities)
    assert times == pytest.approx([0.275, 0.325])         # thesis table 2.2, 50 ms dwell at TDC
    assert all(s.dead_centre == "inner" for s in rdr.singularities)
    rrd = result.motions["rrd"]
    assert [s.time for s in rrd.singularities] == pytest.approx([0.54])  # 60 ms dwell at BDC
    for m in (rdr, rrd):
        assert any("unbounded" in w for w in m.warnings)
        assert any(w.startswith("cure:") for w in m.warnings)
        # the peak crank acceleration grows as the step shrinks, about as step^-0.5
        p = m.step_study["peak_crank_acceleration_rad_s2_exponent"]
        assert -0.7 < p < -0.3


def test_rrd_speed_step_when_leaving_the_dwell_is_reported(result):
    # table 2.3: the final dwell ends with a = 0, the next cycle starts with a = 8.56 m/s^2
    # at the bottom dead centre: the crank must jump from rest to 100 rpm
    warnings = result.motions["rrd"].warnings
    assert any("acceleration jumps" in w for w in warnings)
    step = [w for w in warnings if "crank speed must jump" in w]
    assert len(step) == 1 and "from 0 to 10.4" in step[0]
    assert not any("crank speed must jump" in w for w in result.motions["rr"].warnings)
    assert not any("crank speed must jump" in w for w in result.motions["rdr"].warnings)


def test_thesis_conclusions_of_section_7_4_and_9_2(rig):
    # 9.2 table: hybrid servo requirement "Reduced" for R-R, "Doubled" for R-D-R,
    # "Increased" for R-R-D; reversed "Not good" (requirements increased several times).
    # Compared at the thesis' own sampling step (the dwell peaks depend on it).
    ratio = {}
    for name, spec in rig.motions.items():
        n = int(round(spec.profile.period / spec.numerical_step))
        m = analyse_motion(rig, spec, points=n, step_study=False)
        peak = {a: np.max(np.abs(m.arrangements[a].servo.power))
                for a in ("programmable", "hybrid", "reversed")}
        ratio[name] = peak["hybrid"] / peak["programmable"]
        assert peak["reversed"] > 2 * peak["hybrid"], name
    assert ratio["rr"] < 1.0
    assert ratio["rdr"] > 1.0
    assert ratio["rrd"] > 1.0


def test_finite_difference_route_agrees_away_from_singular_points(rig):
    spec = rig.motions["rr"]
    exact = analyse_motion(rig, spec, points=3600, arrangements=["hybrid"])
    fd = analyse_motion(rig, spec, points=3600, method="five-point", arrangements=["hybrid"])
    # away from the knots (where the jerk steps and the stencil straddles a kink)
    knots = spec.profile.knot_times
    far = np.min(np.abs(exact.t[:, None] - knots[None, :]), axis=1) > 4 * spec.profile.period / 3600
    assert np.allclose(fd.omega[far], exact.omega[far], rtol=1e-7)
    assert np.allclose(fd.alpha[far], exact.alpha[far], rtol=1e-4, atol=1e-3 * np.abs(exact.alpha).max())
    # the thesis' own step (1.667 ms, 180 points) and its central differences
    thesis = analyse_motion(rig, spec, method="central", arrangements=["hybrid"])
    assert len(thesis.t) == 180


def test_bad_arguments(rig):
    with pytest.raises(InputError, match="motion"):
        analyse(rig, ["xyz"])
    with pytest.raises(InputError, match="points"):
        analyse_motion(rig, rig.motions["rr"], points=3)
    with pytest.raises(InputError, match=r"points.*<= 100,000"):     # the CLI's limit
        analyse_motion(rig, rig.motions["rr"], points=10**9)
    with pytest.raises(InputError, match="method"):
        analyse_motion(rig, rig.motions["rr"], method="spline")
    with pytest.raises(InputError, match="arrangement"):
        analyse_motion(rig, rig.motions["rr"], arrangements=["both"])


def test_the_cure_removes_the_singularity_and_cuts_the_servo_torque(result):
    # examples/dwell-cure.toml: the R-D-R dwell reached with zero jerk (septic segments)
    from pathlib import Path
    cure = load_rig(Path(__file__).parents[2] / "examples" / "dwell-cure.toml")
    m = analyse_motion(cure, cure.motions["rdr_septic"])
    assert not m.singularities and not m.singular.any()
    # the only findings are the (finite) steps where the crank stops at and leaves the dwell
    assert m.warnings and all("jumps" in w and "one-sided limits" in w for w in m.warnings)
    # bounded: the crank acceleration just before the dwell is the 80-digit reference's
    # -293.2 rad/s^2 (issue 10; tests/linkage/test_dead_centre_exact.py), and the exact peak
    # is the same at any sampling (one-sided limits and refined extrema, to round-off)
    acc = m.extremes["acceleration"]
    assert acc.min.obtained == "exact" and acc.min.value == pytest.approx(-293.2254, abs=1e-3)
    assert (acc.min.time, acc.min.side) == (0.275, "left")
    fine = analyse_motion(cure, cure.motions["rdr_septic"], points=2880)
    peak = lambda mm: mm.arrangements["hybrid"].servo.range("torque").peak
    assert peak(m).obtained == peak(fine).obtained == "exact"
    assert peak(fine).value == pytest.approx(peak(m).value, rel=1e-9)
    thesis_peak = np.max(np.abs(result.motions["rdr"].arrangements["hybrid"].servo.torque))
    assert abs(peak(m).value) < 0.5 * thesis_peak


def test_differential_losses_cost_the_motors_energy(rig):
    # eta < 1 (basic efficiency, casing held): the loss P_c + P_s + P_3 is never negative,
    # and over a cycle the motors deliver exactly the energy lost (periodic, no load)
    from dataclasses import replace
    lossy = replace(rig, differential=replace(rig.differential, efficiency=0.9))
    m = analyse_motion(lossy, lossy.motions["rr"], arrangements=["hybrid"], points=3600)
    h = m.arrangements["hybrid"]
    loss = h.differential_loss
    assert np.all(loss >= -1e-12) and loss.max() > 0
    dt = m.period / len(m.t)
    delivered = sum(r.energy_motoring - r.energy_regenerating for r in (h.servo, h.constant_speed_motor))
    assert delivered == pytest.approx(np.sum(loss) * dt, rel=2e-3)


def test_process_load_work_is_supplied_by_the_motors():
    # examples/dwell-cure.toml [motions.press]: the net motor energy per cycle equals the
    # work done against the press force (no losses, periodic motion)
    from pathlib import Path
    rig = load_rig(Path(__file__).parents[2] / "examples" / "dwell-cure.toml")
    spec = rig.motions["press"]
    m = analyse_motion(rig, spec, arrangements=["hybrid", "programmable"], points=3600)
    work = m.process_load_work
    # int F dx of the press table (0 -> 300 N over 100-101 mm, 300 -> 800 N up to 120 mm)
    assert work == pytest.approx(0.5 * 300 * 0.001 + 0.5 * (300 + 800) * 0.019, rel=1e-3)
    h = m.arrangements["hybrid"]
    net = sum(r.energy_motoring - r.energy_regenerating for r in (h.servo, h.constant_speed_motor))
    assert net == pytest.approx(work, rel=2e-3)
    p = m.arrangements["programmable"].servo
    assert p.energy_motoring - p.energy_regenerating == pytest.approx(work, rel=2e-3)
    free = analyse_motion(rig, rig.motions["rdr_septic"], arrangements=["hybrid"], points=3600)
    assert np.max(m.crank_torque) > np.max(free.crank_torque) + 5.0   # 800 N on the crank


def test_bad_process_load_fields():
    import tomllib
    from importlib import resources
    from hymac.config import parse_rig
    data = tomllib.loads(resources.files("hymac.data").joinpath("thesis-rig.toml").read_text())
    for load, field in (({"position": [0.1, 0.05], "force": [1, 2]}, "load.position\\[1\\]"),
                        ({"position": [0.0, 0.1], "force": [1, -2]}, "load.force\\[1\\]"),
                        ({"position": [0.0, 0.1], "force": [1]}, "load.force"),
                        ({"position": [0.0, 0.1], "force": [1, 2], "stroke": "up"}, "load.stroke")):
        data["motions"]["rr"]["load"] = load
        with pytest.raises(InputError, match=f"motions.rr.{field}"):
            parse_rig(data)


def test_a_swinging_crank_is_analysed_and_explained(rig):
    # a slider motion that never reaches the dead centres: the crank reverses, makes no
    # net turn, and the constant-speed motor has nothing periodic to do
    from dataclasses import replace
    from hymac.rig import MotionSpec
    from hymac.motion import MotionProfile
    spec = MotionSpec("swing", MotionProfile.from_knots(
        [[0, 0.02, 0, 0], [0.2, 0.10, 0, 0], [0.4, 0.02, 0, 0]]))
    m = analyse_motion(rig, spec)
    assert m.revolutions == 0.0 and "constant" not in m.arrangements
    assert any("reverses" in w for w in m.warnings)
    assert any("swings back and forth" in w for w in m.warnings)
    h, p = m.arrangements["hybrid"].servo, m.arrangements["programmable"].servo
    assert np.allclose(h.torque, p.torque) and np.allclose(h.speed, p.speed)
    assert m.omega.min() < 0 < m.omega.max()


@pytest.mark.parametrize("exact", [True, False])
def test_findings_off_changes_no_sample_and_finds_nothing(rig, exact):
    """``findings=False`` (the designer's drag previews) skips the search for the motion's
    feasibility findings; every sample and every drive's extremes stay bit for bit."""
    spec = rig.motions["rdr"]                 # a dwell singularity, knots, discontinuities
    full = analyse_motion(rig, spec, exact=exact, step_study=False)
    quick = analyse_motion(rig, spec, exact=exact, step_study=False, findings=False)
    for q in ("t", "x", "v", "a", "j", "theta", "omega", "alpha", "crank_torque"):
        np.testing.assert_array_equal(getattr(quick, q), getattr(full, q), err_msg=q)
    for name, res in full.arrangements.items():
        for role in ("servo", "constant_speed_motor"):
            a, b = getattr(res, role), getattr(quick.arrangements[name], role)
            if a is not None:
                np.testing.assert_array_equal(a.torque, b.torque)
                assert a.extremes == b.extremes, (name, role)
    assert any("dead centre" in w for w in full.warnings)
    assert not any("dead centre" in w or w.startswith("cure") for w in quick.warnings)
    assert quick.step_study is None
    assert len(quick.singularities) == (len(full.singularities) if exact else 0)


def test_findings_must_be_a_bool(rig):
    with pytest.raises(InputError, match="findings"):
        analyse_motion(rig, rig.motions["rr"], findings="no")
