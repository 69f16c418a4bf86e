"""The two-input verdict's energy balance includes the impulsive energy of a velocity jump
(audit of issue 14): the thesis' R-R-D leaves its final dwell with a crank-speed jump
0 -> 10.48 rad/s at t = 0 (thesis section 4.4, the R-R-D law), a torque impulse whose energy
no sampled or integrated torque contains."""

from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_motion_two_input
from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.base import kinetic_energy

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def rig():
    return load_two_input(EXAMPLES / "thesis-rig.toml")


def test_the_jump_energy_is_the_kinetic_energy_change(rig):
    a = analyse_motion_two_input(rig, rig.motions["rrd"], 360)
    (j,) = a.velocity_jumps
    assert j.time == 0.0
    # the crank speed k1 w1 + k2 w2 jumps from rest to the warned 10.48 rad/s
    link = a.linkage
    assert link.k1 * j.before[0] + link.k2 * j.before[1] == pytest.approx(0.0, abs=1e-12)
    assert abs(link.k1 * j.after[0] + link.k2 * j.after[1]) == pytest.approx(10.48, abs=5e-3)
    # dT from the linkage's own kinetic energy (base.kinetic_energy) and the servo rotor's
    # 1/2 J (n w2)^2, independent of the impulse split; the shares add to dT
    q1 = np.array([a.motion.q1[0]])
    q2 = np.array([a.motion.q2[0]])
    sv = rig.servo_drive

    def ke(w):
        return float(kinetic_energy(link, q1, q2, np.array([w[0]]), np.array([w[1]]))[0]
                     + 0.5 * sv.inertia * (sv.reduction * w[1]) ** 2)
    dT = ke(j.after) - ke(j.before)
    assert j.energy == pytest.approx(dT, rel=1e-12)
    assert j.work_constant + j.work_servo == pytest.approx(j.energy, rel=1e-12)


@pytest.mark.parametrize("name", ["rrd", "rdr"])
def test_the_balance_closes_with_the_jump_included(rig, name):
    # with the dwell singularity the drives' energies are the motion's (graded
    # Gauss-Kronrod, the innermost cells by the tail rule of a tau^-1/2 end,
    # two_input_balance.graded_figures; the samples' were rrd -0.723 J and 0.452 J, 0.271 J
    # open) and, with the jump's dT, the balance closes: measured residuals 7e-12 J (rrd,
    # 0.85 J flowing; -3.9e-8 J before the tail rule) and -7e-13 J (rdr), within the
    # stated tolerance (the quadrature's bounds)
    a = analyse_motion_two_input(rig, rig.motions[name], 360)
    b = a.energy_balance()
    assert b["bounded"] and not b["net_energies"] and b["closes"]
    # the drives' energies hold their impulse shares (which add to dT), so the residual is
    # their sum with the process's
    assert b["residual"] == pytest.approx(
        b["constant_speed_motor"] + b["servo"] + b["process"], abs=1e-15)
    sv = a.hybrid["servo"]
    assert b["servo"] == sv.energy_motoring - sv.energy_regenerating
    assert b["constant_speed_motor"] == a.flywheel["mean_power_W"] * a.period
    gross = a.hybrid["servo"].energy_motoring + a.hybrid["servo"].energy_regenerating
    assert abs(b["residual"]) <= 1e-7 * gross
    # ... and within the quadrature's own bound alone (|K15 - G7| summed, the tail cells'
    # L |D|: 1.1e-8 J for R-R-D); before the tail rule the R-R-D residual, -4.0e-8 J,
    # exceeded that quadrature's own bound (2.5e-8 J, measured)
    from hymac.analysis.two_input_balance import net_energies
    assert abs(b["residual"]) <= net_energies(a.chain)[2]
    # and it is the jump that closes it: without the shares (dT) the rrd balance is open
    # by 0.22 J
    without = b["constant_speed_motor"] + b["servo"] - b["jumps"]
    assert abs(without) == pytest.approx(b["jumps"], rel=1e-6) if name == "rrd" else \
        abs(without) <= 1e-7 * gross


def test_the_verdict_states_the_jump_and_its_sources(rig):
    a = analyse_motion_two_input(rig, rig.motions["rrd"], 360)
    v = a.verdict()
    assert "velocity jump at t = 0 ms" in v and "add 0.2198 J to the kinetic energy" in v
    b = a.energy_balance()
    servo, cs = b["servo"] / a.period, b["constant_speed_motor"] / a.period
    # the motion's flows balance: what the servo supplies the motor takes back
    assert servo == pytest.approx(-cs, rel=1e-6)
    # one constant-speed motor mean power in the run: the flywheel's, the impulse work
    # included (-0.2895 W); the smooth motion's 1.423 W is no longer printed
    assert cs == a.flywheel["mean_power_W"] == a.mean_powers()["constant_speed_motor"]
    assert f"absorbs a mean {-cs:.4g} W, the work of its torque impulse" in v
    assert f"supplying a mean {servo:.4g} W" in v
    assert "1.423" not in v and v.count(f"{-cs:.4g} W") == 2
    # the samples' mean (-1.205 W) is neither printed nor used
    assert "the samples' mean" not in v
    assert a.flywheel["jump_work_J"] == b["jumps_constant"]


def test_each_input_s_energies_hold_its_impulse_share(rig):
    """Both inputs' cycle energies, in every place they are printed, are the smooth
    motion's plus the work of their torque impulses at the jump: the constant-speed
    motor's ``W1 = I1 w1`` (motoring, its power keeps one sign) and the servo's, whose
    speed passes 0 at the R-R-D jump (-10.47 -> 0.0039 rad/s at its crank), so
    ``M22 w2-^2 / 2`` regenerating and ``M22 w2+^2 / 2`` motoring; the mean powers are the
    energies' net over the period."""
    from hymac.analysis.two_input_balance import graded_figures
    a = analyse_motion_two_input(rig, rig.motions["rrd"], 360)
    (j,) = a.velocity_jumps
    assert j.before[1] < 0.0 < j.after[1]
    smooth, _ = graded_figures(a.chain, [("hybrid", "servo"), ("hybrid", "constant_speed_motor")])
    m22 = j.servo_inertia
    shares = {"servo": (0.5 * m22 * j.after[1] ** 2, 0.5 * m22 * j.before[1] ** 2),
              "constant_speed_motor": (j.work_constant, 0.0)}
    assert j.work_constant > 0.0
    assert shares["servo"][0] - shares["servo"][1] == pytest.approx(j.work_servo, rel=1e-12)
    for role, (mot, reg) in shares.items():
        req = a.hybrid[role]
        g = smooth[("hybrid", role)]
        assert req.energy_motoring == pytest.approx(g["energy_motoring"] + mot, abs=1e-15)
        assert req.energy_regenerating == pytest.approx(g["energy_regenerating"] + reg,
                                                        abs=1e-15)
        e = req.metrics()["energy_J"]
        assert e["at_velocity_jumps"]["motoring"] == pytest.approx(mot, rel=1e-12)
        assert e["at_velocity_jumps"]["regenerating"] == pytest.approx(reg, rel=1e-12)
    # the two-servo machine's servos on the same cranks with the same motion: the same
    # shares (servo 1 held at the motor's speed)
    for one, two in (("servo_1", "constant_speed_motor"), ("servo_2", "servo")):
        assert a.two_servo[one].energy_motoring == a.hybrid[two].energy_motoring
        assert a.two_servo[one].energy_regenerating == a.hybrid[two].energy_regenerating
    cs = a.hybrid["constant_speed_motor"]
    assert (cs.energy_motoring - cs.energy_regenerating) / a.period == pytest.approx(
        a.flywheel["mean_power_W"], abs=a.flywheel["mean_power_bound_W"] + 1e-9)
    # the summary: one key per quantity, what is included named
    s = _summary(rig, a)
    fly = s["arrangements"]["hybrid"]["flywheel"]
    assert fly["mean_power_W"] == a.flywheel["mean_power_W"]
    assert fly["jump_work_J"] == j.work_constant
    assert s["comparison"]["hybrid"]["servo"]["energy_regenerating_J"] == \
        a.hybrid["servo"].energy_regenerating


def _summary(rig, a):
    from hymac.analysis.two_input import TwoInputResult
    return TwoInputResult(machine=rig, motions={"rrd": a}).summary()["motions"]["rrd"]


def test_an_exact_balance_closes_to_rounding(rig):
    # R-R without a dwell: the figures are the quadrature's, with bounds
    a = analyse_motion_two_input(rig, rig.motions["rr"], 360)
    b = a.energy_balance()
    assert a.velocity_jumps == () and b["bounded"] and b["closes"]
    assert abs(b["residual"]) < 1e-9 * abs(b["servo"])
