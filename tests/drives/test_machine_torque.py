"""The whole machine reports the PMSM torque its kernel integrates: ``3/2 p psi_T i_q`` with
the torque flux from the datasheet Kt (:mod:`hymac.simulation.drive_kernel`), not the
back-EMF flux from Ke.  With a motor whose Ke differs from Kt / sqrt 3 the two differ by
psi / psi_T; the reported torque equals ``Kt i_q / sqrt 2`` (i_q peak, Kt per A rms)."""

import math
from dataclasses import replace

import numpy as np

from hymac.config import load_rig
from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.simulation.cases import motion_setup
from hymac.simulation.drive_machine import build_drive_machine, simulate_drives


def test_reported_servo_torque_is_the_kt_torque():
    rig = load_rig(None)
    cat = load_drive_catalogue("drives-sourced.toml")
    entry = next(e for e in cat.servos if e.name == "Beckhoff AM8044-wJyz 400 V")
    m = replace(entry.motor, name=entry.name)
    assert abs(m.psi / m.psi_torque - 1.0) > 0.05          # Ke and Kt disagree: the test bites
    setup = motion_setup(rig, "rr", "hybrid", cam=True)
    mach = build_drive_machine(setup, rig, ServoDrive("cascade", entry.name, gear_ratio=10.0),
                               ConstantDrive(), servo_motor=m, servo_thermal=entry.thermal)
    run = simulate_drives(mach, cycles=1, start="running")
    s = run.series
    # the same product of floats either way: equal to rounding
    np.testing.assert_allclose(s["servo_motor_torque_Nm"],
                               m.torque_constant / math.sqrt(2.0) * s["servo_iq_A"],
                               rtol=1e-12, atol=1e-12 * m.peak_torque)
