"""The differential machine (the thesis rig: slider-crank behind its differential) with the
ac drives (hymac.simulation.two_input_ac_differential): the compiled differential branch
against the thesis' Lagrangian (sympy), the run against the ideal torque sources on the same
plant, its energy closure, the rig's dc motors taken out, and the dc / ideal runs of the
differential unchanged by the new branch."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from hymac.analysis.two_input import analyse_motion_two_input, analyse_two_input
from hymac.cli import main
from hymac.config_two_input import load_two_input
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.errors import InputError
from hymac.linkage.inertia import LinkInertia
from hymac.linkage.slider_crank import SliderCrank
from hymac.linkage.two_input.compiled import direct_terms_acc, pack
from hymac.linkage.two_input.differential import DifferentialLinkage, rotorless_drives
from hymac.linkage.two_input.machine import Drive
from hymac.simulation.drive_machine import drive_motor
from hymac.simulation.two_input import loop_setup, simulate_two_input
from hymac.simulation.two_input_ac_differential import (differential_ac_machine,
                                                        rig_ac_drives,
                                                        simulate_differential_ac)
from hymac.simulation.two_input_dc_differential import simulate_differential_dc
from hymac.simulation.two_input_machine import plan_run

RIG_TOML = Path(__file__).resolve().parents[3] / "src" / "hymac" / "data" / "thesis-rig.toml"


@pytest.fixture(scope="module")
def rig():
    mach = load_two_input(RIG_TOML)
    return mach, analyse_two_input(mach, ["rr"], 360).motions["rr"]


# ------------------------------------------------------------------ (c) sympy Lagrangian
def _lagrange_terms(sc, k1, k2, th0, i1, i2):
    """``(M, c, u, u_q, u_vv)`` of the differential from its kinetic energy, by sympy:
    thesis eq. (4.2) with the full-link slider-crank of eq. (3.13) (crank inertia about its
    axis, the rod's mass at its centroid a fraction lambda from the crank pin with its own
    inertia, the slider), written from the positions -- not from hymac's closed forms."""
    q1, q2, w1, w2 = sp.symbols("q1 q2 w1 w2", real=True)
    r, l, y = (sp.Rational(v) for v in (sc.crank_radius, sc.rod_length, sc.offset))
    kp = sc.kernel()[1]
    j0, j3, m3, lam, m4 = (sp.Rational(float(v)) for v in kp[3:8])
    k1s, k2s = sp.Rational(k1), sp.Rational(k2)
    th = sp.Rational(th0) + k1s * q1 + k2s * q2
    pin = sp.Matrix([r * sp.cos(th), r * sp.sin(th)])
    s = r * sp.cos(th) + sp.sqrt(l ** 2 - (y - r * sp.sin(th)) ** 2)   # the slider on y
    slider = sp.Matrix([s, y])
    g = (1 - lam) * pin + lam * slider
    phi = sp.asin((y - r * sp.sin(th)) / l)
    q, w = [q1, q2], [w1, w2]

    def rate(f):
        return sum(sp.diff(f, qi) * wi for qi, wi in zip(q, w))

    th_d = rate(th)
    T = (sp.Rational(i1) * w1 ** 2 + sp.Rational(i2) * w2 ** 2 + j0 * th_d ** 2
         + j3 * rate(phi) ** 2 + m3 * (rate(g[0]) ** 2 + rate(g[1]) ** 2)
         + m4 * rate(s) ** 2) / 2
    M = sp.Matrix(2, 2, lambda a, b: sp.diff(T, w[a], w[b]))
    # Lagrange: d/dt dT/dw_i - dT/dq_i at q'' = 0
    c = [sum(sp.diff(sp.diff(T, w[i]), qk) * wk for qk, wk in zip(q, w)) - sp.diff(T, q[i])
         for i in range(2)]
    x = sp.sqrt((l + r) ** 2 - y ** 2) - s          # the slider from the outer dead centre
    uq = [sp.diff(x, q1), sp.diff(x, q2)]
    uvv = rate(rate(x))
    return sp.lambdify((q1, q2, w1, w2), [M[0, 0], M[0, 1], M[1, 1], c[0], c[1], x, *uq, uvv],
                       "mpmath")


@pytest.mark.parametrize("model", ["lumped", "links"])
def test_compiled_differential_terms_are_the_lagrangian_s(model):
    """(c) Every term of the compiled branch (thesis eq. (4.2) behind the differential)
    against sympy's Lagrange equations of the positions, in 30-digit mpmath, at random
    states: an offset slide, both mass models, any ratios.  Bound: the compiled terms are
    double precision with fast-math reassociation, a few ulp per operation on ~60
    operations: 1e-12 of each term's scale."""
    import mpmath
    mpmath.mp.dps = 30
    if model == "lumped":
        sc = SliderCrank.thesis_rig()
    else:
        sc = SliderCrank(0.06, 0.21, 0.012, LinkInertia(0.4, 0.3, 1.2, 0.002, 0.0012, 0.02,
                                                       0.08))
    link = DifferentialLinkage(sc, 0.1391, 0.7393, 0.37, 0.0144, 0.0012)
    ref = _lagrange_terms(sc, link.k1, link.k2, link.theta0, link.inertia1, link.inertia2)
    prm, _ = pack(link)
    rng = np.random.default_rng(14)
    for q1, q2, w1, w2 in rng.uniform(-8.0, 8.0, (12, 4)):
        got = np.array(direct_terms_acc(q1, q2, w1, w2, prm), float)
        want = np.array([float(v) for v in ref(q1, q2, w1, w2)], float)
        m = want[:3]
        c, u, uq, uvv = want[3:5], want[5], want[6:8], want[8]
        scale_m = np.max(np.abs(m))
        scale_c = max(float(np.max(np.abs(c))), 1e-300)
        assert np.max(np.abs(got[:3] - m)) <= 1e-12 * scale_m
        assert np.max(np.abs(got[3:5] - c)) <= (1e-12 * scale_c
                                                + 1e-14 * scale_m * (w1 * w1 + w2 * w2))
        assert got[5] == 0.0 and got[6] == 0.0           # dV/dq: a horizontal slide
        assert abs(got[7] - u) <= 1e-12 * sc.stroke
        assert np.max(np.abs(got[8:10] - uq)) <= 1e-12 * sc.crank_radius
        assert abs(got[10] - uvv) <= 1e-12 * sc.crank_radius * (w1 * w1 + w2 * w2) * 4


# ------------------------------------------------------------------ the rig's motors out
def test_the_rigs_dc_motors_are_taken_out_and_the_ac_motors_sit_on_their_shafts(rig):
    """Thesis eq. (4.2): J_m and J_s leave, J_a g^2 stays on the belt's shaft (hybrid; the
    servo's in the reversed arrangement); the ratios stay the belt's and the differential's,
    n1 = 1/((1 - rho) g), n2 = 1/rho."""
    mach, _ = rig
    d = mach.rig.differential
    rho, g, ja = d.basic_ratio, d.belt_ratio, d.annulus_inertia
    cs, sv = rotorless_drives(mach)
    assert cs.inertia == pytest.approx(ja * g * g, rel=1e-15) and sv.inertia == 0.0
    assert cs.inertia == pytest.approx(mach.constant_speed_drive.inertia
                                       - mach.rig.constant_speed_motor.inertia, rel=1e-14)
    assert cs.reduction == pytest.approx(1.0 / ((1.0 - rho) * g), rel=1e-15)
    assert sv.reduction == pytest.approx(1.0 / rho, rel=1e-15)
    from hymac.linkage.two_input.differential import differential_machine
    rev = differential_machine(mach.rig, "reversed")
    cs, sv = rotorless_drives(rev)
    assert cs.inertia == 0.0 and sv.inertia == pytest.approx(ja * g * g, rel=1e-15)
    with pytest.raises(InputError, match="differential machine"):
        rotorless_drives(load_two_input(None))


def test_the_default_motors_follow_the_rigs_ratings(rig):
    """Thesis 1.2: the servo 3.2 N m continuous at 3000 rpm, the shunt motor 0.75 kW at up
    to 1500 rpm; the chosen PMSM is the least rated torque meeting them with a load/rotor
    inertia ratio in the band, the induction motor a 0.75 kW 4-pole one."""
    from hymac.drives.drive_catalogue import load_drive_catalogue
    from hymac.simulation.drive_machine import DEFAULT_CATALOGUES
    from hymac.simulation.two_input_ac import INERTIA_RATIO_BAND
    mach, _ = rig
    sd, cd = rig_ac_drives(mach)
    cat = load_drive_catalogue(*DEFAULT_CATALOGUES)
    pm = next(e.motor for e in cat.servos if e.name == sd.motor)
    im = next(e.motor for e in cat.inductions if e.name == cd.motor)
    assert pm.rated_torque >= 3.2 and pm.rated_speed >= 3000 * math.pi / 30 * (1 - 1e-12)
    assert cd.supply == "inverter" and cd.kind == "induction" and sd.kind == "cascade"
    assert im.rated_power == pytest.approx(750.0) and im.synchronous_speed == \
        pytest.approx(50 * math.pi, rel=1e-12)
    th = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    load = (float(np.mean(mach.linkage.mass_matrix(0 * th, th).m22))
            / mach.servo_drive.reduction ** 2)
    lo, hi = INERTIA_RATIO_BAND
    assert lo <= load / pm.inertia <= hi
    lighter = [e for e in cat.servos if not e.example and e.motor.resistance > 0
               and e.motor.inductance > 0 and 3.2 <= e.motor.rated_torque < pm.rated_torque
               and e.motor.rated_speed >= 3000 * math.pi / 30 * (1 - 1e-12)
               and lo <= load / e.motor.inertia <= hi]
    assert not lighter


# ------------------------------------------------------------------ (b) energy closure
def test_the_ac_run_closes_its_energy_balance_within_the_rk4_bound(rig):
    """(b) Electrical in (the induction motor's air-gap energy + the PMSM's terminals) =
    copper + iron + slip losses + the Ke/Kt mismatch + stored (kinetic, magnetic) over the
    last cycle, to within the step-halving bound of the RK4 residual
    (:func:`hymac.simulation.steps.halving_bound`); the motion tracked."""
    mach, a = rig
    s = simulate_differential_ac(mach, a, cycles=2)
    e = s.energy
    assert s.model == "ac" and np.isfinite(e["closure_bound_J"])
    assert abs(e["closure_J"]) <= e["closure_bound_J"]
    assert e["closure_bound_J"] < 1e-6 * e["electrical_J"]           # far below the turnover
    assert e["potential_change_J"] == 0.0
    assert s.tracking_error < 1e-5                                       # under 0.01 mm
    assert s.drives["constant_speed_motor"]["gear_ratio"] == pytest.approx(
        mach.constant_speed_drive.reduction, rel=1e-12)
    assert "taken out" in s.drives["notes"][0]


# ------------------------------------------------------------------ (a) against the ideal run
def test_a_stiff_ideal_like_ac_run_reproduces_the_ideal_run(rig):
    """(a) The ac run with ideal-like drives against the ideal torque sources on the same
    plant (the machine without the rig's dc motors, the catalogue rotors on both shafts):

    * ideal-like: the inverter's speed loop at its stiffest (bandwidth 1000 rad/s with the
      0.25 ms lag, the limit bandwidth x lag = 0.25), a PMSM without the derating's
      iron-loss drag (its rated torque set to the stall torque: no speed loss), and on both
      runs 1 kg m^2 on the constant-speed motor's shaft, so that the two constant-speed
      sides (an inverter's speed loop, the ideal run's droop) turn the master alike (within
      0.005 rad/s) and the servos see the same cam motion;
    * the servo torque of the ac run averaged over one position-loop sample (8 current-loop
      samples: the cascade's 2 kHz sample-and-hold ripple averages out) against the ideal
      run's: away from the feed-forward's two steps (the analysis' torque steps at 0 and
      112 ms, which the cascade follows within its velocity loop's few ti_v = 1.5 ms; 5 ms
      windows) within 10 % of the peak torque, RMS within 5 % of the RMS torque (measured
      6.4 % and 2.4 %: the residual of the sampled loops);
    * both outputs within 5 um of the design (measured 1.9 and 0.2 um).
    """
    mach, a = rig
    sd, cd = rig_ac_drives(mach)
    cd = dataclasses.replace(cd, bandwidth=1000.0, torque_lag=2.5e-4)
    pm, _ = drive_motor(sd, "servo", "servo.motor", None, None)
    pm = dataclasses.replace(pm, rated_torque=pm.stall_torque)
    assert float(pm.speed_loss(pm.rated_speed)) == 0.0
    im, _ = drive_motor(cd, "induction", "constant_drive.motor", None, None)
    fw = 1.0
    n = int(math.ceil(a.period * sd.current_rate))
    s = simulate_differential_ac(mach, a, sd, cd, servo_motor=pm, induction_motor=im,
                                 flywheel_inertia=fw, cycles=2, samples=n, energy_bound=False)
    mx = differential_ac_machine(mach)
    mx = dataclasses.replace(
        mx, constant_speed_drive=Drive(mx.constant_speed_drive.inertia + im.inertia,
                                       mx.constant_speed_drive.reduction),
        servo_drive=Drive(mx.servo_drive.inertia + pm.inertia, mx.servo_drive.reduction))
    ax = analyse_motion_two_input(mx, mx.motions["rr"], 360)
    i = simulate_two_input(mx, ax, flywheel_inertia=fw, cycles=2, bandwidth=600.0,
                           samples=720, steps=720)
    assert s.tracking_error < 5e-6 and i.tracking_error < 5e-6
    assert np.max(np.abs(s.w1 - np.interp(s.t, i.t, i.w1))) < 5e-3
    k = int(round(sd.current_rate / sd.position_rate))
    box = np.ones(k) / k
    T, tm = np.convolve(s.servo_torque, box, "valid"), np.convolve(s.t, box, "valid")
    Ti = np.interp(tm, i.t, i.servo_torque)
    tt = tm - s.t[0]
    away = ~((tt < 0.005) | ((tt >= 0.112) & (tt < 0.117)) | (tt > a.period - 0.001))
    d = (T - Ti)[away]
    assert np.max(np.abs(d)) <= 0.10 * np.max(np.abs(Ti))
    assert np.sqrt(np.mean(d ** 2)) <= 0.05 * np.sqrt(np.mean(Ti ** 2))


# ------------------------------------------------------------------ (d) dc and ideal unchanged
def test_the_differentials_dc_and_ideal_runs_are_unchanged():
    """(d) The differential's dc and ideal runs now run compiled on the same branch as the
    ac loop (``loop_setup`` packs it: the dc kernel, the torque-source kernel) instead of
    the slider-crank's inertia kernel (dc) and the numpy methods (ideal): the figures of the
    base commit 2f95340 to round-off.  The torque peaks within 1e-13 relative (measured
    <= 9e-16); the tracking errors, differences of two positions of the 0.12 m stroke,
    within 1e-13 of the stroke (measured 4e-17 m)."""
    mach = load_two_input(RIG_TOML)
    a = analyse_two_input(mach, ["rr"], 180).motions["rr"]
    assert loop_setup(mach, a).compiled[0][0] == 2.0       # the differential's branch
    d = simulate_differential_dc(mach, a, cycles=2)
    i = simulate_two_input(mach, a, cycles=2, steps=360, samples=90)
    for got, want in ((d.tracking_error, 0.0021979397608954607),
                      (i.tracking_error, 8.442898100988888e-05)):
        assert abs(float(got) - want) <= 1e-13 * 0.12
    for got, want in ((np.max(np.abs(d.servo_torque)), 2.868546417795963),
                      (np.max(np.abs(i.servo_torque)), 3.0671456070293335)):
        assert float(got) == pytest.approx(want, rel=1e-13)


# ------------------------------------------------------------------ the front doors
def test_plan_run_and_bad_input(rig):
    mach, a = rig
    plan = plan_run(mach, 2, "ac")
    assert plan.servo_drive.kind == "cascade" and plan.constant_drive.supply == "inverter"
    assert plan_run(mach, 2, "ac", constant_supply="mains").constant_drive.supply == "mains"
    assert plan_run(mach, 2, "ac", servo_motor="Siemens 1FK7062-2AF7").servo_drive.motor \
        == "Siemens 1FK7062-2AF7"
    with pytest.raises(InputError, match="motors"):
        plan_run(mach, 2, "ac", motors=RIG_TOML)
    with pytest.raises(InputError, match="constant_drive.kind"):
        plan_run(mach, 2, "ac", constant_drive=ConstantDrive("dc"))
    sd, cd = rig_ac_drives(mach)
    with pytest.raises(InputError, match="constant_drive.gear_ratio"):
        simulate_differential_ac(mach, a, sd, dataclasses.replace(cd, gear_ratio=9.6),
                                 cycles=1, energy_bound=False)
    # rdr at 100 rpm puts the 1500 rpm motor at 719 rpm: on the mains it cannot hold that
    rdr = analyse_two_input(mach, ["rdr"], 180).motions["rdr"]
    with pytest.raises(InputError, match="inverter"):
        simulate_differential_ac(mach, rdr, sd, dataclasses.replace(cd, supply="mains"),
                                 cycles=1, energy_bound=False)
    with pytest.raises(InputError, match="differential machine"):
        rig_ac_drives(load_two_input(None))
    with pytest.raises(InputError, match="servo"):
        simulate_differential_ac(mach, a, ServoDrive("cascade", "no such motor"), cd,
                                 cycles=1, energy_bound=False)


def test_cli_and_api_run_the_rig_with_the_ac_drives(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["two-input", str(RIG_TOML), "--motion", "rr", "--no-figures", "--simulate",
                 "1", "--drive", "ac", "--out", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    assert "simulated rr (ac drives" in text and "energy residual" in text
    sim = json.loads((out / "summary.json").read_text())["motions"]["rr"]["simulation"]
    assert sim["model"] == "ac"
    assert main(["two-input", str(RIG_TOML), "--motion", "rr", "--no-figures", "--simulate",
                 "1", "--drive", "dc", "--motors", str(RIG_TOML), "--out", str(out),
                 "-q"]) == 2
    assert "differential machine" in capsys.readouterr().err
    import hymac
    r = hymac.simulate_machine(RIG_TOML, "rr", drive="ac", cycles=1)
    assert r.model == "ac" and r.tracking_error < 1.2e-5
