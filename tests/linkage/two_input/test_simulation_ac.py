"""The two-input machine with today's drives (hymac.simulation.two_input_ac): a catalogue
PMSM with its drive's cascade on the servo crank, an induction motor on the constant-speed
crank.  The energy balance closes within its step-halving bound, a stiff cascade and an
induction motor that is the torque-source model's droop line approach the torque-source
run, the drive step code is the slider-crank machine's, and bad input is refused by
name."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input, parse_two_input
from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.drives.induction import InductionMotor
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.errors import InputError
from hymac.io import read_bundled_toml
from hymac.simulation import two_input as ideal
from hymac.simulation.two_input_ac import ac_setup, simulate_two_input_ac
from hymac.simulation.two_input_kernel import CONTROL_FIELDS

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
PRESS_SERVO = "Siemens 1FK7105-2AC7"     # drives-sourced.toml: 150 N m peak (the press: 113)
LIFT_SERVO = "Siemens 1FK7081-3BF7"
INDUCTION = "EX-IM 1.5 kW 4p (example)"


@pytest.fixture(scope="module")
def press():
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    mach = parse_two_input(data)
    return mach, analyse_two_input(mach, ["dwell_press"], 180).motions["dwell_press"]


@pytest.fixture(scope="module")
def lift():
    mach = load_two_input(EXAMPLES / "five-bar.toml")
    return mach, analyse_two_input(mach, points=180).motions["lift"]


@pytest.mark.parametrize("supply", ["mains", "inverter"])
def test_the_energy_balance_closes_within_its_step_halving_bound(press, supply):
    # the press: gravity, the 20 kN forming load (a step in force), the PMSM's iron loss and
    # Kt != sqrt 3 Ke, the induction rotor's slip loss.  The residual of the exact solution
    # of the sampled-data system is zero, so the residual at step h is the RK4 error e(h),
    # and |e(h)| <= |e(h) - e(h/2)| / (1 - 2^-k) <= 3.41 |e(h) - e(h/2)| for any order
    # k >= 1/2 (BOUND_FACTOR; the load's switches located, RK4's order is back): the bound.  A term
    # missing from the balance would leave a residual that does not shrink with the step
    # and break it.
    mach, a = press
    s = simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                              ConstantDrive("induction", supply, INDUCTION), cycles=2,
                              samples=90)
    e = s.energy
    assert abs(e["closure_J"]) <= e["closure_bound_J"]
    assert e["closure_bound_J"] < 1e-6 * e["electrical_J"]
    for k in ("load_work_J", "copper_J", "iron_J", "constant_mismatch_J", "kinetic_change_J"):
        assert abs(e[k]) > 10 * e["closure_bound_J"], k
    # the drawing motion: its 8 kN over 40 mm switches on and off (located; before, mid-step,
    # the residual converged at first order, 1.91x a halving), inside the bound
    d = simulate_two_input_ac(mach, analyse_two_input(mach, ["drawing"], 64).motions["drawing"],
                              ServoDrive("cascade", PRESS_SERVO),
                              ConstantDrive("induction", supply, INDUCTION), cycles=1)
    assert abs(d.energy["closure_J"]) <= d.energy["closure_bound_J"] < 1e-5 * d.energy[
        "electrical_J"]
    assert e["load_work_J"] > 0 and e["copper_J"] > 0 and e["iron_J"] > 0
    # the motors' shaft work and their losses are the electrical energy in
    w = e["shaft_work_by_motor_J"]
    assert w["constant_speed_motor"] < e["electrical_by_motor_J"]["constant_speed_motor"]
    assert not s.warnings, s.warnings
    assert s.model == "ac" and s.drives["servo"]["current_limited_share"] < 0.01


def _line_motor(mach, a, spec):
    """An induction motor whose Kloss curve is, to (s / s_k)^2 ~ 1e-5, the torque-source
    model's droop line ``T1 = T1_mean + k (n1 w_nom - w_m)``: slope ``2 T_k / (s_k w_syn)
    = k`` and zero torque at ``w_syn = n1 w_nom + T1_mean / k`` (breakdown ratio 100:
    s_k ~ 10, rotor time constant ~ 1 ms), no rotor inertia."""
    c = dict(zip(CONTROL_FIELDS, ideal.loop_setup(mach, a, spec=spec).control.tolist()))
    k = c["droop_slope"]
    wsyn = c["n1"] * c["w_nom"] + c["t1_mean"] / k
    s_n, poles = 0.05, 2
    t_n = k * s_n * wsyn / 1.0
    motor = InductionMotor(rated_power=t_n * wsyn * (1 - s_n), rated_speed=wsyn * (1 - s_n),
                           rated_torque=t_n, pole_pairs=poles,
                           frequency=wsyn * poles / (2 * math.pi), rated_current=10.0,
                           power_factor=0.8, efficiency=0.85, breakdown_torque_ratio=100.0,
                           inertia=0.0, name="droop line")
    return motor, c["n1"]


def _servo_work(sim):
    """The servo's shaft work over the last cycle from the samples (periodic trapezoid). [J]"""
    p = sim.servo_torque * sim.reductions[1] * sim.w2
    return float(np.mean(p) * sim.period)


def test_a_stiff_cascade_and_a_line_motor_approach_the_torque_source_run(lift):
    # The torque-source model (hymac.simulation.two_input) at a position-loop bandwidth of
    # 3840 rad/s is the limit both drives approach: the PMSM's loops stiffen with their
    # sample rates (auto_tune), its rotor and iron loss are set to zero (the torque-source
    # model has neither), the induction motor is that model's droop line.  The process load
    # is left out: its force switches with the sign of the output speed, which chatters at
    # a dwell under any sampled loop.
    mach, a = lift
    spec = dataclasses.replace(mach.motions["lift"], load=None)
    im, n1 = _line_motor(mach, a, spec)
    pm = next(e.motor for e in load_drive_catalogue("drives-sourced.toml").servos
              if e.name == LIFT_SERVO)
    pm = dataclasses.replace(pm, inertia=0.0, rated_torque=pm.stall_torque)
    assert pm.speed_loss(pm.rated_speed) == 0.0
    ref = ideal.simulate_two_input(mach, a, cycles=3, bandwidth=3840.0, samples=2000,
                                   steps=20000, spec=spec, load_feedforward="phase")
    ref_fe = float(np.max(np.abs(ref.q2_command - ref.q2)))
    out = []
    for rates in ((4000.0, 2000.0, 500.0), (64000.0, 32000.0, 8000.0)):
        sd = ServoDrive("cascade", "zero-inertia", current_rate=rates[0],
                        velocity_rate=rates[1], position_rate=rates[2], encoder_counts=2 ** 32)
        s = simulate_two_input_ac(mach, a, sd, ConstantDrive("induction", "mains", "line",
                                                               gear_ratio=n1),
                                  servo_motor=pm, induction_motor=im, cycles=3, samples=2000,
                                  spec=spec, energy_bound=False)
        assert np.allclose(s.t, ref.t, rtol=0, atol=1e-12)
        work = s.energy["shaft_work_by_motor_J"]["servo"]
        out.append({"q2": float(np.max(np.abs(s.q2 - ref.q2))),
                    "w1": float(np.max(np.abs(s.w1 - ref.w1)) / np.mean(ref.w1)),
                    "work": abs(work - _servo_work(ref)) / float(np.mean(np.abs(
                        ref.servo_torque * ref.reductions[1] * ref.w2)) * ref.period),
                    "fe": float(np.max(np.abs(s.q2_command - s.q2)))})
    soft, stiff = out
    # the cascade's own following error falls with its rates (sampling delays shrink)
    assert stiff["fe"] < soft["fe"] / 50
    # the servo crank's motion approaches the reference's, to within a few times the
    # reference's own following error (its PD loop's error is the floor)
    assert stiff["q2"] < soft["q2"] / 10
    assert stiff["q2"] < 3 * ref_fe + stiff["fe"]
    # the constant-speed crank: the line motor is the droop line up to its rotor lag
    # (0.8 ms: a torque error ~ tau dT/dt, some 1e-4 of the crank speed over the cycle;
    # measured 1.0e-4 at both rates) and the (s / s_k)^2 ~ 1e-5 bend of the Kloss curve
    assert stiff["w1"] < 3e-4
    # the servo's shaft work per cycle (the exact quadrature against the reference's mean
    # over 2000 samples of a periodic power): measured 8e-4 of the work turned over at the
    # soft rates, 1.6e-5 at the stiff ones -- the limit 1e-4 asks for the convergence, with
    # room for the reference's sampling
    assert stiff["work"] < soft["work"] / 10 and stiff["work"] < 1e-4, out


def test_the_drive_step_code_is_the_slider_crank_machines(press):
    # the PMSM, cascade and induction arithmetic are the functions of drive_kernel, fed the
    # same parameter slots: one sample of the two-input loop's right-hand side gives the
    # currents' and the induction torque's rates of drive_kernel.deriv at the same motor
    # state
    from hymac.simulation import drive_kernel as D
    from hymac.simulation import two_input_ac_kernel as K
    mach, a = press
    st = ac_setup(mach, a, ServoDrive("cascade", PRESS_SERVO),
                  ConstantDrive("induction", "inverter", INDUCTION))
    y = st.y0.copy()
    y[3], y[6], y[7], y[5] = 2.0, 3.0, -0.5, 0.01
    dy = np.zeros_like(y)
    prm, breaks, cc, cmd2, fc, lpos, lforce, stroke = st.args()
    K.ac_rhs(y, dy, st.p, prm, 12.0, -3.0, lpos, lforce, stroke)
    ys = np.zeros(D.N_Y)
    ys[1], ys[2], ys[3], ys[5], ys[6], ys[7] = y[2], y[4], y[5], y[3], y[6], y[7]
    p = st.p[:D.N_P].copy()
    p[D.K1] = p[D.K2] = 0.0          # the slider-crank's differential out of the way
    from hymac.config import load_rig
    from hymac.simulation.tabulated import tabulate
    table = tabulate(*load_rig(None).linkage.kernel(), 16)
    ds = D.deriv(ys, 0.0, p, np.zeros(3), np.zeros(3), table, np.zeros(3), 12.0, -3.0)
    for i_ac, i_sc in ((4, 2), (5, 3), (6, 6), (7, 7), (8, 8), (9, 9), (10, 10), (11, 11),
                       (12, 14), (13, 15)):
        assert dy[i_ac] == ds[i_sc], (i_ac, i_sc)
    # and the mechanics are the torque-source loop's (A1) with the drives' torques on the
    # motor shafts: the induction torque T_e, the PMSM's k_T i_q less its iron-loss drag
    from hymac.linkage.two_input.compiled import direct_terms_acc
    from hymac.simulation import two_input_kernel as TK
    ctrl = st.base.control.copy()
    ctrl[TK.N1], ctrl[TK.N2], ctrl[TK.J1], ctrl[TK.J2] = (st.p[D.N1], st.p[D.N2], st.p[D.J1],
                                                          st.p[D.J2])
    # the load's region at this state (its piece, the side of the output's speed): the
    # located loop's force there is the unlocated process_force of the ac loop
    ctrl = TK.switch_control(y[:4].copy(), prm, ctrl, breaks, cc, fc, lpos, lforce, stroke)
    t2 = 1.5 * st.p[D.PP] * st.p[D.PSIT] * y[6] - ds[14] / (st.p[D.N2] * y[3])
    acc = TK._accelerations(y[2], y[3], y[4], t2,
                            *direct_terms_acc(y[0], y[1], y[2], y[3], prm), ctrl, lpos,
                            lforce, stroke)
    assert np.allclose(dy[:4], acc, rtol=1e-13, atol=0)


def test_bad_drives_are_refused_by_name(press):
    mach, a = press
    cd = ConstantDrive("induction", "mains", INDUCTION)
    with pytest.raises(InputError) as e:
        simulate_two_input_ac(mach, a, ServoDrive("cascade", "no such motor"), cd)
    assert e.value.field == "servo.motor" and "no such motor" in str(e.value)
    with pytest.raises(InputError) as e:
        simulate_two_input_ac(mach, a, ServoDrive(), cd)
    assert e.value.field == "servo.kind"
    with pytest.raises(InputError) as e:
        simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO, gear_ratio=7.0), cd)
    assert e.value.field == "servo.gear_ratio"
    with pytest.raises(InputError) as e:     # 14 x the design speed: above synchronous
        simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                              dataclasses.replace(cd, gear_ratio=16.0))
    assert e.value.field == "constant_drive.gear_ratio"
    with pytest.raises(InputError) as e:
        simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO,
                                                  catalogue="/nonexistent/cat.toml"), cd)
    assert "cat.toml" in str(e.value)
    with pytest.raises(InputError) as e:     # 1 MHz x 0.6 s x 4 substeps: 2.4e6 steps
        simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO, current_rate=1e6,
                                                  velocity_rate=5e5, position_rate=1e5), cd)
    assert e.value.field == "servo.current_rate"
    with pytest.raises(InputError) as e:
        simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO), cd, substeps=0)
    assert e.value.field == "substeps"


def _toml(tmp_path, extra: str) -> Path:
    src = (EXAMPLES / "seven-link-press.toml").read_text()
    p = tmp_path / "press.toml"
    p.write_text(src + "\n" + extra)
    return p


def test_the_toml_tables_and_the_command(tmp_path, validator):
    from hymac.cli import main
    p = _toml(tmp_path, f'[servo]\nmotor = "{PRESS_SERVO}"\n[constant_drive]\n'
                        f'motor = "{INDUCTION}"\nsupply = "inverter"\n')
    mach = load_two_input(p)
    assert mach.servo_drive_spec.kind == "cascade" and mach.constant_drive_spec.supply == "inverter"
    out = tmp_path / "out"
    # both tables: --drive ac is the default
    assert main(["two-input", str(p), "--motion", "dwell_press", "--points", "90",
                 "--simulate", "1", "--no-figures", "--frames", "0", "--out", str(out),
                 "-q"]) == 0
    s = json.loads((out / "summary.json").read_text())
    validator.validate(s)
    sim = s["motions"]["dwell_press"]["simulation"]
    assert sim["model"] == "ac"
    assert sim["drives"]["constant_speed_motor"]["supply"] == "inverter"
    assert abs(sim["energy"]["closure_J"]) <= sim["energy"]["closure_bound_J"]
    head = (out / "dwell_press-simulation.csv").read_text().splitlines()[0]
    assert "servo_iq_A" in head and "cs_motor_current_A" in head
    html = (out / "report.html").read_text()
    assert "PMSM" in html and "Energy balance of the ac model" in html


@pytest.mark.parametrize("extra,field", [
    ('[servo]\nkind = "pd"\n', "servo.kind"),
    ('[servo]\nmotor = "X"\ngear_ratio = 3\n', "servo.gear_ratio"),
    ('[servo]\nmotor = "X"\nspeed = 3\n', "servo.speed"),
    ('[constant_drive]\nsupply = "battery"\nmotor = "X"\n', "constant_drive.supply"),
])
def test_bad_tables_are_refused_by_name(tmp_path, extra, field):
    with pytest.raises(InputError) as e:
        load_two_input(_toml(tmp_path, extra))
    assert e.value.field == field


@pytest.mark.parametrize("argv,field", [
    (["--drive", "ac", "--constant-motor", INDUCTION], "--servo-motor"),
    (["--drive", "ac", "--servo-motor", "nope", "--constant-motor", INDUCTION],
     "--servo-motor"),
    (["--drive", "ac", "--servo-motor", PRESS_SERVO, "--constant-motor", "nope"],
     "--constant-motor"),
    (["--drive", "dc", "--servo-motor", PRESS_SERVO], "--servo-motor"),
    (["--drive", "ac", "--servo-motor", PRESS_SERVO, "--constant-motor", INDUCTION,
      "--drive-catalogue", "/nonexistent/drives.toml"], "--drive-catalogue"),
    (["--drive", "ac", "--servo-motor", PRESS_SERVO, "--constant-motor", INDUCTION,
      "--motors", "rig.toml"], "--motors"),
    (["--drive", "ac", "--servo-motor", PRESS_SERVO, "--constant-motor", INDUCTION,
      "--kernel-table", "720"], "--kernel-table"),
])
def test_bad_options_are_refused_by_name(tmp_path, capsys, argv, field):
    from hymac.cli import main
    rc = main(["two-input", "--motion", "dwell_press", "--points", "32", "--simulate", "1",
               "--no-figures", "--frames", "0", "--out", str(tmp_path / "o"), *argv])
    assert rc == 2
    assert field in capsys.readouterr().err


def test_the_docstrings_energy_identity_holds_symbolically():
    # (A2) times 3/2 i: the terminals' power is copper loss + d/dt of 3/4 L |i|^2 + the
    # back-EMF power 3/2 w_e psi i_q, of which 3/2 w_e psi_T i_q = k_T i_q w_m is the
    # shaft's (k_T = 3/2 p psi_T, w_e = p w_m) and the rest the Kt/Ke mismatch
    sp = pytest.importorskip("sympy")
    vq, vd, iq, idd, R, L, we, psi, psit, p, wm = sp.symbols(
        "v_q v_d i_q i_d R L w_e psi psi_T p w_m", real=True)
    diq = (vq - R * iq - we * (L * idd + psi)) / L
    did = (vd - R * idd + we * L * iq) / L
    terminals = sp.Rational(3, 2) * (vq * iq + vd * idd)
    magnetic_rate = sp.Rational(3, 4) * L * (2 * iq * diq + 2 * idd * did)
    copper = sp.Rational(3, 2) * R * (iq ** 2 + idd ** 2)
    shaft = sp.Rational(3, 2) * p * psit * iq * wm
    mismatch = sp.Rational(3, 2) * we * (psi - psit) * iq
    rest = (terminals - magnetic_rate - copper - shaft - mismatch).subs(we, p * wm)
    assert sp.simplify(rest) == 0
    # (A3) and the air gap: T_e w_field = T_e w_m + T_e (w_field - w_m), the rotor's loss
    te, wf = sp.symbols("T_e w_field", real=True)
    assert sp.expand(te * wf - te * wm - te * (wf - wm)) == 0


def test_the_python_front_door_takes_the_drives():
    import hymac
    press = hymac.load_machine()
    s = hymac.simulate_machine(press, "drawing", drive="ac", cycles=1, points=64,
                               servo_drive=ServoDrive("cascade", PRESS_SERVO),
                               constant_drive=ConstantDrive("induction", "mains", INDUCTION))
    assert s.model == "ac" and abs(s.energy["closure_J"]) <= s.energy["closure_bound_J"]
    with pytest.raises(InputError, match="^servo_drive"):
        hymac.simulate_machine(press, "drawing", drive="dc",
                               servo_drive=ServoDrive("cascade", PRESS_SERVO))


def _hand_fit(link, motor_inertia, n2, s):
    """The rotor-fit figures by hand from the motor's datasheet inertia and the run's
    series: ``m22 / n2^2`` at the samples, ``q2''`` the central difference
    ``(w2[k+1] - w2[k-1]) / (t[k+1] - t[k-1])`` (one-sided at the ends)."""
    jl = np.array([link.mass_matrix(a, b).m22 for a, b in zip(s.q1, s.q2)], float) / n2 ** 2
    w, t = s.w2, s.t
    acc = np.empty_like(w)
    acc[1:-1] = (w[2:] - w[:-2]) / (t[2:] - t[:-2])
    acc[0], acc[-1] = (w[1] - w[0]) / (t[1] - t[0]), (w[-1] - w[-2]) / (t[-1] - t[-2])
    tr = motor_inertia * n2 * np.max(np.abs(acc))
    return jl.mean() / motor_inertia, jl.max() / motor_inertia, tr, tr / np.max(np.abs(
        s.servo_torque))


# drives-sourced.toml, Siemens 1FK7105-2AC7: inertia = "154 kg cm^2" without brake [S2]
BIG_ROTOR = 154e-4


def test_a_big_servo_on_the_small_path_five_bar_is_flagged_as_mismatched():
    # the path five-bar's servo crank carries ~5e-4 kg m^2 on the motor shaft (n2 = 3); the
    # 1FK7105's rotor is 0.0154 kg m^2, thirty times that: most of the servo's simulated
    # torque accelerates the rotor, which the inverse analysis' torque does not hold
    mach = load_two_input(EXAMPLES / "five-bar-path.toml")
    a = next(iter(analyse_two_input(mach, points=180).motions.values()))
    s = simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                              ConstantDrive("induction", "mains", INDUCTION), cycles=2,
                              samples=360, energy_bound=False)
    fit = s.drives["servo"]["rotor_fit"]
    n2 = s.reductions[1]
    assert fit["rotor_inertia_kg_m2"] == BIG_ROTOR
    mean, top, tr, share = _hand_fit(a.linkage, BIG_ROTOR, n2, s)
    # the same arithmetic in another order: agreement to rounding (1e-12 relative)
    assert fit["inertia_ratio_mean"] == pytest.approx(mean, rel=1e-12)
    assert fit["inertia_ratio_max"] == pytest.approx(top, rel=1e-12)
    assert fit["rotor_torque_peak_Nm"] == pytest.approx(tr, rel=1e-12)
    assert fit["rotor_torque_share"] == pytest.approx(share, rel=1e-12)
    # not an artefact of the differences or of the cascade's overshoot (the run's peak q2''
    # is 1.29x the designed one, measured): the rotor torque of the designed servo
    # acceleration alone, J_R n2 max|a2| = 1.14 N m, is above half the simulated peak
    designed = BIG_ROTOR * n2 * np.max(np.abs(a.motion.a2))
    assert designed <= tr and designed / np.max(np.abs(s.servo_torque)) > 0.5
    assert mean < 0.1 and share > 0.5
    w = [x for x in s.warnings if "mismatched" in x]
    assert len(w) == 1
    for text in (PRESS_SERVO, f"{mean:.3g}", f"{share * 100:.3g} %", "smaller motor",
                 "higher reduction", "hymac two-input-size"):
        assert text in w[0], text


def test_the_press_with_its_intended_servo_is_not_flagged(press):
    mach, a = press
    s = simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                              ConstantDrive("induction", "mains", INDUCTION), cycles=2,
                              samples=360, energy_bound=False)
    fit = s.drives["servo"]["rotor_fit"]
    mean, top, tr, share = _hand_fit(a.linkage, BIG_ROTOR, s.reductions[1], s)
    assert fit["inertia_ratio_mean"] == pytest.approx(mean, rel=1e-12)
    assert fit["rotor_torque_share"] == pytest.approx(share, rel=1e-12)
    # measured: ratio 0.16 (mean), rotor share 26 %: inside the band and the limit
    from hymac.simulation.two_input_ac import INERTIA_RATIO_BAND, ROTOR_SHARE_LIMIT
    assert INERTIA_RATIO_BAND[0] <= mean < INERTIA_RATIO_BAND[1] and share < ROTOR_SHARE_LIMIT
    assert not [x for x in s.warnings if "mismatched" in x], s.warnings


def _fit(ratio, share):
    return {"inertia_ratio_mean": ratio, "inertia_ratio_max": ratio,
            "rotor_torque_share": share, "rotor_torque_peak_Nm": share * 10.0,
            "servo_torque_peak_Nm": 10.0}


def test_the_rotor_fit_band_is_the_sizing_guides_and_its_edges_are_inclusive():
    # the band: load/rotor inertia ratio at most 10 (Beckhoff TwinCAT Motion Designer:
    # 3 < ratio <= 10 for handling systems with high dynamics), no lower edge; the rotor's
    # share of the peak torque at most one half (the inertia match, ratio 1)
    from hymac.simulation.two_input_ac import (INERTIA_RATIO_BAND, ROTOR_SHARE_LIMIT,
                                               _fit_warnings)
    assert INERTIA_RATIO_BAND == (0.0, 10.0) and ROTOR_SHARE_LIMIT == 0.5
    up = math.nextafter(10.0, math.inf)
    assert _fit_warnings("M", _fit(10.0, 0.2)) == ()                  # on the edge: inside
    (w,) = _fit_warnings("M", _fit(up, 0.2))
    assert "at most 10" in w and "larger rotor" in w
    assert _fit_warnings("M", _fit(0.01, 0.5)) == ()                 # no lower edge
    (w,) = _fit_warnings("M", _fit(0.01, math.nextafter(0.5, 1.0)))
    assert "smaller motor" in w and "50 %" in w


def test_the_rotor_share_limit_is_the_inertia_match_on_an_inertial_load():
    # a purely inertial load, T = (J_R + J_load) n2 q2'' on the motor shaft: the rotor's
    # share J_R / (J_R + J_load) = 1 / (1 + ratio), the limit one half exactly at ratio 1;
    # the servo torque is formed from the same central differences rotor_fit takes, so the
    # identity holds to rounding (1e-12)
    from types import SimpleNamespace
    from hymac.simulation.two_input_ac import ROTOR_SHARE_LIMIT, rotor_fit
    n2, jr = 5.0, 0.01
    t = np.linspace(0.0, 0.5, 401)
    w2 = 3.0 * np.sin(2 * np.pi * t / 0.5)
    acc = np.empty_like(w2)
    acc[1:-1] = (w2[2:] - w2[:-2]) / (t[2:] - t[:-2])
    acc[0], acc[-1] = (w2[1] - w2[0]) / (t[1] - t[0]), (w2[-1] - w2[-2]) / (t[-1] - t[-2])
    for ratio in (0.1, 1.0, 10.0):
        m22 = ratio * jr * n2 ** 2                       # J_load = m22 / n2^2
        link = SimpleNamespace(mass_matrix=lambda q1, q2, m=m22: SimpleNamespace(
            m22=np.full_like(np.asarray(q1, float), m)))
        t2 = (jr + m22 / n2 ** 2) * n2 * acc
        fit = rotor_fit(link, SimpleNamespace(inertia=jr), n2, t, t, w2, t, t2)
        assert fit["inertia_ratio_mean"] == pytest.approx(ratio, rel=1e-12)
        assert fit["rotor_torque_share"] == pytest.approx(1.0 / (1.0 + ratio), rel=1e-12)
    assert 1.0 / (1.0 + 1.0) == ROTOR_SHARE_LIMIT


def test_the_rms_warning_compares_with_the_continuous_torque_at_the_cycle_s_speed():
    """The overheating warning's limit is the S1 torque at the cycle's mean speed, not the
    rated torque (the rated point's, at the rated speed): below the rated speed the
    thermally derated current, and so the continuous torque, is higher (the sizing report's
    torque-speed figure, `PMSM.continuous_envelope`)."""
    import types

    from hymac.simulation.two_input_ac import _warnings
    pm = next(e.motor for e in load_drive_catalogue("drives-sourced.toml").servos
              if e.name == PRESS_SERVO)
    slow = 0.1 * pm.rated_speed
    s1 = float(pm.continuous_envelope(np.array([slow]))[0])
    assert s1 > pm.rated_torque * (1 + 1e-6)          # the case the rated torque misjudged
    setup = types.SimpleNamespace(pmsm=pm, induction=None)
    speed = np.full(100, slow)
    limits = (0.0, 0.0)
    between = np.full(100, 0.5 * (pm.rated_torque + s1))
    idle = {k: np.zeros(100) for k in ("iq", "vq", "vd")}     # no current, no voltage
    assert not any("overheat" in w for w in _warnings(setup, np.zeros(100), between, speed,
                                                      limits, idle))
    above = np.full(100, 1.01 * s1)
    (w,) = [w for w in _warnings(setup, np.zeros(100), above, speed, limits, idle)
            if "overheat" in w]
    assert f"{s1:.3g} N m" in w and f"{slow * 30 / np.pi:.4g} rpm" in w
