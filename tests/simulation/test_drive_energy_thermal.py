"""Heating and energy/bus balance of ``hymac simulate`` drive runs
(hymac.simulation.drive_thermal, hymac.simulation.drive_energy): energy closure with the
losses, the thermal steady state against the network's closed form, and the simulated
heating against the sizing's inverse-analysis heating of the same motor."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hymac.config import load_rig
from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.drives.gearbox import DIRECT
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.drives.thermal import steady_state
from hymac.errors import InputError
from hymac.simulation import drive_kernel as K
from hymac.simulation.cases import motion_setup
from hymac.simulation.drive_energy import BusSpec, drive_energy, energy_columns
from hymac.simulation.drive_machine import build_drive_machine, energy_residual, simulate_drives
from hymac.simulation.drive_thermal import drive_heating, last_cycle_losses

SERVO = "Siemens 1FT7044-AK7"                  # drives-sourced.toml [S1]
INDUCTION = "WAT MTF3 0.75 kW 4p 80M IE3"      # drives-sourced.toml [W1]


@pytest.fixture(scope="module")
def rig():
    return load_rig(None)


@pytest.fixture(scope="module")
def hybrid_runs(rig):
    """The R-R hybrid with the PMSM cascade and the induction motor on an inverter (both on
    drives: separate and shared buses), at 2 and 4 RK4 substeps."""
    rr = motion_setup(rig, "rr", "hybrid", cam=True)
    out = {}
    for sub in (2, 4):
        m = build_drive_machine(rr, rig, ServoDrive("cascade", SERVO),
                                ConstantDrive("induction", "inverter", INDUCTION), substeps=sub)
        out[m.substeps] = simulate_drives(m, cycles=2)
    return out


def test_energy_closure_with_losses_and_braking_resistor(hybrid_runs):
    """Electrical in = mechanical out + copper + iron (+ rotor and stator losses of the
    induction motor) + braking resistor + change of stored energy, over the last cycle, for
    separate drives and the shared bus (drive_energy eq. C).

    Tolerance from the integration error: the run's own balance (drive_machine
    energy_residual) is RK4's error, 4th order in the step, so its Richardson estimate at
    the finer step is |R(h) - R(h/2)| / 15; the bus model adds only float rounding (its
    interval energies telescope to the quadratures, its cycle is periodic to 1e-12 of the
    clamp energy).  We allow twice the estimate at h plus 1e-9 J (rounding of ~20 J sums)."""
    (s1, r1), (s2, r2) = sorted(hybrid_runs.items())
    assert drive_energy(r1).periodic          # from the running state, 2 cycles settle
    closures = {}
    # a small bus capacitor (2 uF: 0.35 J between V_0 and the chopper threshold, less than
    # the servo's ~1 J regenerated in the cycle) so that the braking resistor takes part
    small = BusSpec(capacitance=2e-6)
    for s, run in ((s1, r1), (s2, r2)):
        e = drive_energy(run, small)
        k = run.last_cycle()
        kernel = float(energy_residual(run.machine, run.states[k][-1], run.states[k][0]))
        closures[s] = (e, kernel)
    e1, k1 = closures[s1]
    e2, k2 = closures[s2]
    estimate_h = abs(k1 - k2) * 16.0 / 15.0
    for key, c in e1.closure_J.items():
        assert abs(c) <= 2.0 * estimate_h + 1e-9, key
        assert c == pytest.approx(k1, abs=1e-9)           # the bus adds nothing but rounding
    # every term is there and not negligible against the tolerance
    sv, cn = e1.motors["servo"], e1.motors["constant"]
    # the 1FT7044's kT (0.88, 100 K) is below sqrt3 kE (0.943, 20 degC): the back-EMF
    # energy (Ke) exceeds the shaft energy (Kt) by the named mismatch, which the balance
    # needs -- without it the closure misses by far more than its tolerance
    assert abs(sv.mismatch_J) > 1e3 * estimate_h
    assert abs(e1.closure_J["separate"] + sv.mismatch_J) > 1e3 * (2.0 * estimate_h + 1e-9)
    assert sv.copper_J > 1e3 * estimate_h and sv.iron_J > 1e3 * estimate_h
    assert cn.rotor_J > 0 and cn.stator_J > 0
    res = e1.separate["servo"].resistor_J
    assert res > 1e3 * estimate_h                    # the servo drive brakes on its own bus
    # motoring - regenerated = net electrical
    for me in (sv, cn):
        assert me.motoring_J - me.regenerated_J == pytest.approx(me.electrical_J, abs=1e-12)
    # the shared bus: recirculated energy no larger than either side's regeneration/motoring,
    # and its resistor energy is the separate drives' less what the motors exchange
    sh = e1.shared
    assert 0 < e1.recirculated_J <= min(sv.regenerated_J + cn.regenerated_J,
                                        sv.motoring_J + cn.motoring_J)
    assert float(sh.resistor_J) <= sum(float(b.resistor_J) for b in e1.separate.values()) + 1e-12
    # the CSV flows reproduce the totals
    cols = energy_columns(e1)
    assert np.sum(cols["shared_bus_mains_W"]) * e1.dt == pytest.approx(float(sh.mains_J), rel=1e-12)
    assert np.sum(cols["servo_bus_resistor_W"]) * e1.dt == pytest.approx(float(res), rel=1e-12)
    v = cols["shared_bus_voltage_V"]
    assert v.max() <= e1.rectifier_voltage["shared"] * e1.spec.chopper_ratio * (1 + 1e-12)
    assert v.max() - v.min() == pytest.approx(float(sh.voltage_ripple), rel=1e-12)


def test_thermal_steady_state_is_the_networks_closed_form(hybrid_runs):
    """The cycles' end point and the reported steady state against the two-node network's
    steady state solved symbolically (sympy) with the copper loss at the winding
    temperature, P_cu = P_20 (1 + alpha (T_w - 20)):
        0 = P_cu - (x_w - x_h)/R_wh,   0 = P_fe + (x_w - x_h)/R_wh - x_h/R_ha.
    With fraction = 1 - 1e-9 of the slowest mode decayed (the copper-loss feedback slows it
    by alpha R P_20 ~ 1 %: e^-(20.7 * 0.99) < 2e-9), the last cycle is within 1e-8 of the
    steady rise; the steady values agree to 1e-12."""
    sp = pytest.importorskip("sympy")
    run = hybrid_runs[max(hybrid_runs)]
    heat = drive_heating(run, fraction=1.0 - 1e-9)
    xw, xh = sp.symbols("x_w x_h")
    for side in ("servo", "constant"):
        h = heat[side]
        n = h.network
        p20, pfe = sp.Float(h.winding_loss_20, 30), sp.Float(h.housing_loss, 30)
        a, ta = sp.Float(n.alpha, 30), sp.Float(n.ambient, 30)
        rwh, rha = sp.Float(n.r_winding_housing, 30), sp.Float(n.r_housing_ambient, 30)
        pcu = p20 * (1 + a * (ta + xw - 20))
        sol = sp.solve([pcu - (xw - xh) / rwh, pfe + (xw - xh) / rwh - xh / rha], [xw, xh],
                       dict=True)[0]
        tw, th = float(ta + sol[xw]), float(ta + sol[xh])
        rise = tw - n.ambient
        assert rise > 1.0                                 # the motor does heat up
        assert h.history.steady_winding == pytest.approx(tw, rel=1e-12)
        assert h.history.steady_housing == pytest.approx(th, rel=1e-12)
        assert abs(h.history.winding[-1] - tw) <= 1e-8 * rise
        assert abs(h.history.housing[-1] - th) <= 1e-8 * rise
        assert np.all(np.diff(h.history.winding) >= -1e-12)      # a cold start heats up
    # the servo's winding loss is the run's quadrature 3/2 R int (i_q^2 + i_d^2) dt / D
    k = run.last_cycle()
    y = run.states[k]
    rs = run.machine.params[K.RS]
    assert heat["servo"].winding_loss_20 == pytest.approx(
        (y[-1, 11] - y[0, 11]) / (run.time[k][-1] - run.time[k][0]), rel=1e-12)
    assert rs > 0


def test_simulated_heating_against_the_sizing(rig):
    """The same motor (Siemens 1FT7044, direct) on the programmable R-R motion, heated by
    the sizing's inverse-analysis losses (hymac.studies.drive_sizing) and by the simulated
    closed loop's.  The two models differ in three stated ways:

    1. torque per current: both divide by the datasheet Kt (the simulation's PMSM makes
       T = 3/2 p psi_T i_q, k_sim = 3/2 p psi_T sqrt 2 = Kt per RMS ampere; its back-EMF
       comes from Ke, the difference stated as the mismatch term of its energy balance);
    2. the iron loss: both heat the housing with the derating's speed loss, but only the
       simulation's current also supplies it (its rotor drag T_fe);
    3. the closed loop: following error, its correction torques at the motion's jumps and
       the encoder's quantisation -- what the following error changes.

    With 1 and 2 applied to the sizing's torque, I_ref = (T_L + J alpha + T_fe(w)) / k_sim,
    the simulated RMS current differs from ||I_ref|| by at most ||I_sim - I_ref||
    (Minkowski), with the vector current (i_q, i_d)/sqrt 2 on the run's samples; the copper
    loss lies in 3 R (||I_ref|| -+ delta)^2 (delta widened by the measured difference between
    the run's exact copper-loss quadrature and its sampled mean), the iron loss within
    P_fe,N <| |w_sim| - |w_ref| |> / w_N (beta = 1), and the winding temperature, monotonic
    in both, between the steady states at the two ends.  The sizing's own temperature is
    then reached by undoing 1 and 2 (asserted to move it by less than the bound's width
    plus their own effect)."""
    from hymac.analysis.analyse import analyse_motion
    from hymac.studies.drive_sizing import _servo_losses, servo_load, servo_operation

    entry = next(e for e in load_drive_catalogue("drives-sourced.toml").servos
                 if e.name == SERVO)
    mot, net = entry.motor, entry.thermal
    assert mot.iron_loss_exponent == 1.0
    an = analyse_motion(rig, rig.motions["rr"], arrangements=["programmable"], step_study=False)
    load = servo_load(an.arrangements["programmable"].servo, rig.servo_motor.inertia, 1.0,
                      an.period)
    wm, tm, _ = servo_operation(load, entry, DIRECT)
    p20_size, pfe_size = _servo_losses(entry, tm, wm)
    tw_size, _ = steady_state(net, p20_size, pfe_size)

    setup = motion_setup(rig, "rr", "programmable")
    assert setup.command.kind == "time" and setup.period == pytest.approx(an.period)
    m = build_drive_machine(setup, rig, ServoDrive("cascade", SERVO), ConstantDrive())
    run = simulate_drives(m, cycles=2)
    p20_sim, pfe_sim = last_cycle_losses(run)["servo"]
    heat = drive_heating(run)["servo"]
    tw_sim = heat.history.steady_winding

    k = run.last_cycle()
    t, s = run.time[k], run.series
    phase = (t - load.t[0]) % an.period
    grid = load.t - load.t[0]
    t_ref = np.interp(phase, grid, tm, period=an.period)
    w_ref = np.interp(phase, grid, wm, period=an.period)
    p = m.params
    fe_n = p[K.FE2]
    t_fe = fe_n / p[K.WN2] * np.tanh(w_ref / (p[K.N2] * p[K.WS]))
    k_sim = 1.5 * mot.pole_pairs * mot.psi_torque * math.sqrt(2.0)
    assert k_sim == pytest.approx(mot.torque_constant, rel=1e-14)
    i_ref = (t_ref + t_fe) / k_sim
    iq, idd = s["servo_iq_A"][k] / math.sqrt(2.0), s["servo_id_A"][k] / math.sqrt(2.0)
    rms = lambda x: float(np.sqrt(np.mean(x)))       # noqa: E731
    delta = rms((iq - i_ref) ** 2 + idd ** 2)
    r3 = 3.0 * mot.resistance
    quad = math.sqrt(p20_sim / r3)                 # exact RMS current of the run
    ripple = abs(quad - rms(iq ** 2 + idd ** 2))   # quadrature against the samples
    delta += ripple
    ref = rms(i_ref ** 2)
    p20_lo, p20_hi = r3 * max(ref - delta, 0.0) ** 2, r3 * (ref + delta) ** 2
    dfe = fe_n / mot.rated_speed * float(np.mean(np.abs(np.abs(s["servo_motor_speed_rad_s"][k])
                                                         - np.abs(w_ref))))
    pfe_ref = fe_n / mot.rated_speed * float(np.mean(np.abs(w_ref)))
    lo, _ = steady_state(net, p20_lo, pfe_ref - dfe)
    hi, _ = steady_state(net, p20_hi, pfe_ref + dfe)
    assert lo <= tw_sim <= hi
    # the bound is what the closed loop changes; it is informative (narrower than the rise:
    # measured 4.7 K on 6.3 K) though wide, because the run's samples at the loops' update
    # instants alias the 16 kHz current ripple (their RMS is ~10 % below the quadrature's)
    rise = tw_sim - net.ambient
    assert hi - lo < rise
    # the exact RMS current of the closed loop and the reference's agree far better than
    # the bound (measured 1.0 %; asserted 2 %): the loop follows the designed motion
    assert abs(quad - ref) < 0.02 * ref
    # the sizing's own figure: within the bound plus the effect of differences 1 and 2
    model, _ = steady_state(net, r3 * ref ** 2, pfe_ref)
    assert abs(tw_size - tw_sim) <= (hi - lo) + abs(model - tw_size) + 1e-9
    # and the iron losses agree (same speeds but for the following error)
    assert pfe_sim == pytest.approx(pfe_size, rel=1e-3)


def test_thesis_dc_side_has_no_temperatures_and_its_supply_no_bus(rig):
    rr = motion_setup(rig, "rr", "hybrid", cam=True)
    m = build_drive_machine(rr, rig, ServoDrive("cascade", SERVO), ConstantDrive())
    run = simulate_drives(m, cycles=1)
    heat = drive_heating(run)
    assert "no thermal data" in heat["constant"]
    e = drive_energy(run)
    assert set(e.separate) == {"servo"} and e.shared is None
    assert e.motors["constant"].supply == "supply"
    assert abs(e.closure_J["separate"]) < 1e-6


def test_bad_bus_input_is_named():
    with pytest.raises(InputError, match="bus.capacitance"):
        BusSpec(capacitance=-1.0)
    with pytest.raises(InputError, match="bus.chopper_ratio"):
        BusSpec(chopper_ratio=1.0)


def test_cli_writes_thermal_and_energy_and_validates(tmp_path, capsys):
    jsonschema = pytest.importorskip("jsonschema")
    from hymac.cli import main
    from hymac.results.figures import summary_schema

    out = tmp_path / "d"
    args = ["simulate", "--motion", "rr", "--cycles", "1", "-q", "--out", str(out),
            "--servo-drive", "cascade", "--servo-motor", SERVO, "--constant-drive", "induction",
            "--constant-motor", INDUCTION, "--constant-supply", "inverter",
            "--bus-capacitance", "1e-3"]
    assert main(args) == 0
    s = json.loads((out / "summary.json").read_text())
    validator = jsonschema.Draft202012Validator(summary_schema())
    validator.validate(s)
    (entry,) = s["studies"]["drives"].values()
    assert entry["thermal"]["servo"]["within_limit"]
    e = entry["energy_per_cycle"]
    assert e["shared_bus"]["capacitance_F"] == pytest.approx(2e-3)
    assert abs(e["closure_J"]["shared"]) < 1e-6
    # from rest (the CLI's default start) one cycle is a run-up, and it is said so
    assert not e["periodic"]
    assert any("not yet periodic" in w for w in entry["warnings"])
    for f in entry["files"].values():
        assert (out / f).is_file()
    for f in entry["figures"]:
        assert (out / f).stat().st_size > 10_000
    html = (out / "report.html").read_text()
    assert "DC buses per cycle" in html and "Heating" in html and "Kt/Ke mismatch" in html
    # the schema is not vacuous: a negative regenerated energy or a missing closure fails
    import copy
    bad = copy.deepcopy(s)
    next(iter(bad["studies"]["drives"].values()))["energy_per_cycle"]["motors"]["servo"][
        "regenerated_J"] = -1.0
    assert not validator.is_valid(bad)
    bad = copy.deepcopy(s)
    del next(iter(bad["studies"]["drives"].values()))["energy_per_cycle"]["closure_J"]
    assert not validator.is_valid(bad)
    capsys.readouterr()
    assert main([*args[:-2], "--bus-capacitance", "0"]) == 2
    assert "--bus-capacitance" in capsys.readouterr().err
    assert main(["simulate", "--motion", "rr", "-q", "--out", str(out), "--chopper-ratio",
                 "1.3"]) == 2
    assert "--chopper-ratio" in capsys.readouterr().err


def test_a_motor_too_small_runs_away_and_is_said_so(rig, tmp_path, capsys):
    """EX-S05 (example, 2 N m peak) on R-R sits at its current limit: 3/2 R <i^2> ~ 190 W
    against a network for ~ 10 W, so alpha (R_wh + R_ha) P_cu,20 >= 1: the copper loss
    outgrows what the network sheds, no steady state exists (eq. SS), the history stops
    beyond twice the permitted rise, the limit is passed at a stated cycle, and the summary,
    the stdout line and the report say so."""
    from hymac.cli import main

    rr = motion_setup(rig, "rr", "hybrid", cam=True)
    m = build_drive_machine(rr, rig, ServoDrive("cascade", "EX-S05 (example)"), ConstantDrive())
    run = simulate_drives(m, cycles=1)
    h = drive_heating(run)["servo"]
    n = h.network
    assert n.alpha * (n.r_winding_housing + n.r_housing_ambient) * h.winding_loss_20 >= 1.0
    d = h.to_dict()
    assert d["thermal_runaway"] and not d["within_limit"] and d["winding_steady_degC"] is None
    assert h.history.winding[-1] - n.ambient > 2 * (n.limit - n.ambient)
    assert h.history.winding[-2] - n.ambient <= 2 * (n.limit - n.ambient)
    k = d["cycles_to_limit"]
    assert h.history.winding[list(h.cycles).index(k)] >= n.limit
    out = tmp_path / "s"
    assert main(["simulate", "--motion", "rr", "--cycles", "1", "--start", "running", "--out",
                 str(out), "--servo-drive", "cascade", "--servo-motor", "EX-S05 (example)"]) == 0
    assert "THERMAL RUNAWAY" in capsys.readouterr().out
    s = json.loads((out / "summary.json").read_text())
    (entry,) = s["studies"]["drives"].values()
    assert entry["thermal"]["servo"]["thermal_runaway"]
    assert "thermal runaway" in (out / "report.html").read_text()


def test_torque_from_kt_back_emf_from_ke_and_their_mismatch(hybrid_runs):
    """The simulated 1FT7044 makes its torque with the datasheet kT and its back-EMF with
    kE (hymac.drives.pmsm): the shaft torque per peak q ampere is Kt / sqrt 2 exactly, and
    the mismatch energy is ``int 3/2 p (psi - psi_T) w_m i_q dt``.

    By the dq equations (drive_kernel.pmsm_side), ``p_el - p_cu = dW_mag/dt + 3/2 w_e psi
    i_q`` with ``W_mag = 3/4 L (i_q^2 + i_d^2)`` (the iron loss is a drag on the rotor, not
    on the windings), so the run's integrals obey::

        E_mm2 = (1 - psi_T / psi) (E_el2 - E_cu2 - Delta W_mag) + R

    with ``R`` RK4's error of the quadrature of ``dW_mag/dt`` (4th order: measured 3.7e-11,
    2.3e-12, 1.4e-13 J at 2, 4, 8 substeps).  Asserted: ``|R(h/2)| <= 2 |R(h) - R(h/2)| /
    15`` (Richardson at h/2, with a factor 2) plus the rounding of the three running sums,
    ``N u (|E_mm2| + (1 - psi_T / psi)(|E_el2| + |E_cu2|))`` at most over ``N`` RK4 steps
    (u = 2^-53).  (The former check against the trapezoid of the logged ``w_m i_q`` on the
    0.5 ms grid has no such bound: the current ripples at the loop rates between the
    samples; measured -7.8 %, +0.6 %, -8.9 % at 2, 4, 8 substeps, and 2 % held at 4 by
    chance -- a change of the kernels' rounding moved it to 2.1 %.)"""
    from hymac.simulation import drive_kernel as K

    run = hybrid_runs[max(hybrid_runs)]
    m = run.machine
    mot = m.pmsm
    assert m.params[K.PSIT] == pytest.approx(math.sqrt(2) * mot.torque_constant
                                             / (3 * mot.pole_pairs), rel=1e-15)
    assert m.params[K.PSI] / m.params[K.PSIT] == pytest.approx(
        math.sqrt(3) * mot.emf_constant / mot.torque_constant, rel=1e-14)
    assert mot.torque_per_peak_current == pytest.approx(mot.torque_constant / math.sqrt(2))
    share = 1.0 - m.params[K.PSIT] / m.params[K.PSI]

    def residual(r):
        y = r.states
        d = y[-1] - y[0]
        mag = r.machine.magnetic_energy(y[-1]) - r.machine.magnetic_energy(y[0])
        return d[15] - share * (d[10] - d[11] - mag)

    (_, coarse), (_, fine) = sorted(hybrid_runs.items())
    y = fine.states
    steps = round((fine.time[-1] - fine.time[0]) / m.ts) * m.substeps
    rounding = steps * 2.0 ** -53 * (np.max(np.abs(y[:, 15] - y[0, 15])) + share * (
        np.max(np.abs(y[:, 10] - y[0, 10])) + np.max(np.abs(y[:, 11] - y[0, 11]))))
    r_fine = residual(fine)
    assert abs(r_fine) <= 2.0 * abs(residual(coarse) - r_fine) / 15.0 + rounding
    e_mm = float(y[-1, 15] - y[0, 15])
    assert e_mm != 0.0 and abs(e_mm) > 1e6 * abs(r_fine)
