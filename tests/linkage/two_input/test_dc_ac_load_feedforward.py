"""The dc and ac loops' load feed-forward at the simulated state (issue 14 item 5;
:mod:`hymac.simulation.two_input_load_feedforward`, ``load_feedforward`` of
:func:`~hymac.simulation.two_input_dc.simulate_two_input_dc` and
:func:`~hymac.simulation.two_input_ac.simulate_two_input_ac`): the amplifier's and the
cascade's feed-forward is eq. (1) at the state's region, without a load both laws are the
same run bit for bit, and the dc press no longer overshoots (measured against the law by
phase)."""

import dataclasses

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import parse_two_input
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.errors import InputError
from hymac.io import read_bundled_toml
from hymac.simulation import two_input_ac_kernel as AK
from hymac.simulation import two_input_dc_kernel as K
from hymac.simulation.two_input_ac import ac_setup, simulate_two_input_ac
from hymac.simulation.two_input_dc import dc_setup, simulate_two_input_dc
from hymac.simulation.two_input_load_feedforward import load_torques

PRESS_SERVO = "Siemens 1FK7105-2AC7"
INDUCTION = "EX-IM 1.5 kW 4p (example)"


@pytest.fixture(scope="module")
def press():
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    m = parse_two_input(data)
    return m, analyse_two_input(m, ["dwell_press"], 180).motions["dwell_press"]


def _ac_drives():
    return ServoDrive("cascade", PRESS_SERVO), ConstantDrive("induction", "mains", INDUCTION)


def test_the_amplifier_adds_eq_1_at_the_state(press):
    # the dc amplifier's voltage at a state on the loaded stroke: with the state law it is
    # the phase-free spline's plus R2 T_load / K_T2, T_load = -F u_2 / n2 at the state's
    # region (load_torques); with the flag cleared the load term is gone
    m, a = press
    st = dc_setup(m, a, cycles=1)
    assert st.p[K.LFF] == 1.0
    prm, breaks, cc, fc, lpos, lforce, stroke = st.args()
    mo = a.motion
    i = int(np.argmax(np.abs(np.asarray(a.force))))          # inside the 20 kN region
    y = np.array([mo.q1[i], mo.q2[i], mo.w1[i], mo.w2[i]])
    tld = load_torques(y[None, :].copy(), prm, st.p[K.N2], lpos, lforce, stroke, np.zeros(1))
    assert abs(tld[0]) > 1.0
    full = np.zeros(K.N_DC_STATE)
    full[:4] = y
    v_state = K.dc_outputs(full[None, :].copy(), st.p, breaks, cc, fc, tld)[0][0]
    v_free = K.dc_outputs(full[None, :].copy(), st.p, breaks, cc, fc, np.zeros(1))[0][0]
    assert v_state - v_free == pytest.approx(st.p[K.R2] * tld[0] / st.p[K.KT2], rel=1e-12)
    # the ac cascade: the current feed-forward's load part is tld / k_T at a fresh sample
    sd, cd = _ac_drives()
    ast = ac_setup(m, a, sd, cd, cycles=1, load_feedforward="state")
    assert ast.p[AK.LFF] == 1.0
    z = np.zeros(AK.N_AC_STATE)
    z[:4] = y
    t_ac = AK.sample_load_ff(z, ast.p, prm, np.zeros(2), True, lpos, lforce, stroke)
    assert t_ac == pytest.approx(tld[0], rel=1e-12)
    args = ast.args()
    i0 = AK.servo_command(y[0], y[2], ast.p, args[1], args[2], args[3], args[4], 0.0)[2]
    i1 = AK.servo_command(y[0], y[2], ast.p, args[1], args[2], args[3], args[4], t_ac)[2]
    kt = 1.5 * ast.p[AK.D.PP] * ast.p[AK.D.PSIT]
    assert i1 - i0 == pytest.approx(t_ac / kt, rel=1e-9)
    # by phase the flag is 0 and the spline is the analysis' own (with its load)
    ph = dc_setup(m, a, cycles=1, load_feedforward="phase")
    assert ph.p[K.LFF] == 0.0
    np.testing.assert_array_equal(ph.args()[3], ph.base.design_ff_coef)


def test_without_a_load_both_laws_are_the_same_run_bit_for_bit(press):
    m, _ = press
    spec = dataclasses.replace(m.motions["dwell_press"], load=None)
    m0 = dataclasses.replace(m, motions={"dwell_press": spec})
    a0 = analyse_two_input(m0, ["dwell_press"], 72).motions["dwell_press"]
    sd, cd = _ac_drives()
    for run in (lambda law: simulate_two_input_dc(m0, a0, cycles=2, samples=72,
                                                  load_feedforward=law),
                lambda law: simulate_two_input_ac(m0, a0, sd, cd, cycles=2, samples=72,
                                                  load_feedforward=law)):
        new, old = run("state"), run("phase")
        for f in ("q1", "q2", "w1", "w2", "u", "servo_torque", "motor_torque"):
            np.testing.assert_array_equal(getattr(new, f), getattr(old, f), err_msg=f)
        assert new.energy == old.energy


def test_the_dc_press_no_longer_overshoots(press):
    # measured (dwell_press at the CLI's 360 points, 3 cycles, the dc drives designed for
    # the thesis rig's motors): by phase the ram reaches 104.04 mm on the 100 mm stroke
    # (output error 4.04 mm); at the state 100.009 mm, output error 0.111 mm (the CLI's
    # 4-cycle run: 104.007 -> 100.009 mm, 4.01 -> 0.110 mm).  At 180 points the phase
    # law's ram happens to come to rest on the part at 98.78 mm instead.
    m, _ = press
    a = analyse_two_input(m, ["dwell_press"]).motions["dwell_press"]
    new = simulate_two_input_dc(m, a, cycles=3, energy_bound=False)
    old = simulate_two_input_dc(m, a, cycles=3, energy_bound=False, load_feedforward="phase")
    assert np.max(old.u) > 0.103 and np.max(new.u) < 0.1002
    assert new.tracking_error < 0.05 * old.tracking_error


def test_a_bad_law_is_refused(press):
    m, a = press
    with pytest.raises(InputError, match="^load_feedforward = 'design'"):
        simulate_two_input_dc(m, a, cycles=1, load_feedforward="design")
    with pytest.raises(InputError, match="^load_feedforward = 'design'"):
        simulate_two_input_ac(m, a, *_ac_drives(), cycles=1, load_feedforward="design")


def test_the_dc_state_law_closes_its_energy_to_the_phase_laws_order(press):
    # Left open (issue 14) item 4: with the load fed forward at the state the amplifier's
    # voltage steps by R2 dT_load / KT2 at each located switch and excites the armature's
    # mode exp(-t R/L), which the fixed step (h R/L = 1/2) integrates with RK4's 4.0e-4
    # error a step; the kernel takes the step holding such a switch again, it and the
    # FINE_TIME_CONSTANTS after it in FINE_SUBSTEPS sub-steps (two_input_dc_kernel).
    # Measured on `drawing` (360 points, 3 cycles, 5520 steps): before, the state law's
    # closure -7.2e-3 J, bound 2.3e-2 J, against the phase law's -1.3e-4 J, 4.3e-4 J; now
    # -1.43e-6 J, bound 4.6e-6 J, falling 16.3x and 16.8x a halving (-8.75e-8, -5.2e-9
    # J).  The bound is the step-halving bound (any order >= 1/2); the state law's must be
    # below the phase law's, which has no voltage step and is unchanged bit for bit.
    m, _ = press
    a = analyse_two_input(m, ["drawing"]).motions["drawing"]
    new = simulate_two_input_dc(m, a, cycles=3).energy
    old = simulate_two_input_dc(m, a, cycles=3, load_feedforward="phase").energy
    assert abs(new["closure_J"]) <= new["closure_bound_J"]
    assert abs(old["closure_J"]) <= old["closure_bound_J"]
    assert new["closure_bound_J"] < old["closure_bound_J"]
    assert new["closure_bound_J"] < 1e-8 * new["electrical_J"]       # 3300 J turned over
    assert K.FINE_SUBSTEPS >= 2 and K.FINE_TIME_CONSTANTS > 0
