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
    assert b["residual"] == pytest.approx(
        b["constant_speed_motor"] + b["servo"] + b["process"] + b["jumps"], abs=1e-15)
    gross = a.hybrid["servo"].energy_motoring + a.hybrid["servo"].energy_regenerating
    assert abs(b["residual"]) <= 1e-7 * gross
    # ... and within the quadrature's own bound alone (|K15 - G7| summed, the tail cells'
    # L |D|: 1.1e-8 J for R-R-D); before the tail rule the R-R-D residual, -4.0e-8 J,
    # exceeded that quadrature's own bound (2.5e-8 J, measured)
    from hymac.analysis.two_input_balance import net_energies
    assert abs(b["residual"]) <= net_energies(a.chain)[2]
    # and it is the jump that closes it: without dT the rrd balance is open by 0.22 J
    without = b["constant_speed_motor"] + b["servo"]
    assert abs(without) == pytest.approx(b["jumps"], rel=1e-6) if name == "rrd" else \
        abs(without) <= 1e-7 * gross


def test_the_verdict_states_the_jump_and_its_sources(rig):
    a = analyse_motion_two_input(rig, rig.motions["rrd"], 360)
    v = a.verdict()
    assert "velocity jump at t = 0 ms" in v and "0.2198 J a cycle" in v
    b = a.energy_balance()
    servo = (b["servo"] + b["jumps_servo"]) / a.period
    cs = (b["constant_speed_motor"] + b["jumps_constant"]) / a.period
    # the motion's flows balance: what the servo supplies the motor takes back
    assert servo == pytest.approx(-cs, rel=1e-6)
    assert f"it regenerates a mean {-cs:.4g} W with its impulse" in v
    assert f"supplying a mean {servo:.4g} W with its impulse" in v
    # the flywheel's mean is the motion's (graded quadrature,
    # two_input_balance.graded_flywheel), the balance's own to their bounds: the samples'
    # mean (-1.205 W) is neither printed nor used
    assert "the samples' mean" not in v and "absorbs a mean 1.423 W" in v
    # the flywheel's mean holds the constant-speed crank's impulse work (graded_flywheel)
    assert a.flywheel["jump_work_J"] == b["jumps_constant"]
    assert a.flywheel["mean_power_W"] * a.period == pytest.approx(
        b["constant_speed_motor"] + b["jumps_constant"], abs=b["tolerance"])


def test_an_exact_balance_closes_to_rounding(rig):
    # R-R without a dwell: the figures are the quadrature's, with bounds
    a = analyse_motion_two_input(rig, rig.motions["rr"], 360)
    b = a.energy_balance()
    assert a.velocity_jumps == () and b["bounded"] and b["closes"]
    assert abs(b["residual"]) < 1e-9 * abs(b["servo"])
