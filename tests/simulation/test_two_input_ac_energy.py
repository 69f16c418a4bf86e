"""Heating and dc buses of the two-input machine's ac run (hymac.simulation.two_input_ac_energy):
the bus bookkeeping closes to the run's own energy residual (inside its RK4 step-halving
bound), the interval powers sum to the kernel's quadratures, the heating is the slider-crank's
two-node network on the balance's losses and follows its analytic first-order step
response, and the command writes, validates and reports it all."""

import dataclasses
import json
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import parse_two_input
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.drives.thermal import ThermalNetwork, steady_state
from hymac.io import read_bundled_toml
from hymac.simulation.drive_energy import BusSpec
from hymac.simulation.drive_thermal import motor_heating
from hymac.simulation.two_input_ac import ac_setup, simulate_two_input_ac

PRESS_SERVO = "Siemens 1FK7105-2AC7"      # drives-sourced.toml, with a thermal network
INDUCTION = "EX-IM 1.5 kW 4p (example)"   # drives-example.toml, with a thermal network


@pytest.fixture(scope="module")
def press():
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    mach = parse_two_input(data)
    return mach, analyse_two_input(mach, ["dwell_press"], 90).motions["dwell_press"]


@pytest.fixture(scope="module")
def runs(press):
    mach, a = press
    return {supply: simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                                          ConstantDrive("induction", supply, INDUCTION),
                                          cycles=2, samples=90)
            for supply in ("mains", "inverter")}


def _round_off(e) -> float:
    """Round-off of summing the interval energies: 1e-13 of the energy turned over (some
    1200 terms at 1e-16 each, with margin). [J]"""
    return 1e-13 * e.turnover_J


@pytest.mark.parametrize("supply", ["mains", "inverter"])
def test_the_bus_bookkeeping_closes_to_the_runs_own_residual(runs, supply):
    s = runs[supply]
    e, run = s.energy_per_cycle, s.energy
    sv, cs = e.motors["servo"], e.motors["constant"]
    # the interval powers are interval means of the kernel's quadratures: their sums are the
    # run's electrical energies exactly (the induction motor's plus its stator-side losses)
    el = run["electrical_by_motor_J"]
    assert sv.electrical_J == pytest.approx(el["servo"], rel=0, abs=_round_off(e))
    assert cs.electrical_J - cs.stator_J == pytest.approx(el["constant_speed_motor"], rel=0,
                                                          abs=_round_off(e))
    assert sv.copper_J + cs.rotor_J == pytest.approx(run["copper_J"], rel=1e-12)
    assert sv.iron_J == pytest.approx(run["iron_J"], rel=1e-12)
    assert e.potential_change_J == pytest.approx(run["potential_change_J"], rel=1e-9, abs=1e-12)
    # (C): rectifier - braking resistor = sum of the drives' electrical energies (bus energy
    # periodic to 1e-12 of its clamp energy), and = their losses + the machine's work and
    # stored-energy change up to the run's residual, which its step-halving bound holds
    cap = max(b.capacitor_limit_J for b in e.separate.values())
    tol = _round_off(e) + 1e-12 * 2 * cap
    for arrangement, r in e.closure_J.items():
        assert r == pytest.approx(run["closure_J"], rel=0, abs=tol), arrangement
        assert abs(r) <= run["closure_bound_J"] + tol
    into_buses = sum(float(b.mains_J - b.resistor_J) for b in e.separate.values())
    direct = sum(m.electrical_J for m in e.motors.values() if m.supply != "drive")
    assert into_buses + direct == pytest.approx(sv.electrical_J + cs.electrical_J, rel=0,
                                                abs=tol)
    mech = sv.mechanical_J + cs.mechanical_J
    out = e.load_work_J + e.kinetic_change_J + e.potential_change_J
    assert abs(mech - out - run["closure_J"]) <= tol
    # the rules of the supplies: the servo on its drive; the induction motor on the mains has
    # no bus (and there is no shared bus), on an inverter its own and the shared one
    assert sv.supply == "drive" and cs.supply == ("mains" if supply == "mains" else "drive")
    if supply == "mains":
        assert set(e.separate) == {"servo"} and e.shared is None
    else:
        assert set(e.separate) == {"servo", "constant"} and e.shared is not None
        # the servo regenerates while the constant-speed motor motors: the shared bus passes
        # that energy on, at most the smaller of the two flows, and saves braking energy
        assert 0 < e.recirculated_J <= min(sv.regenerated_J + cs.regenerated_J,
                                           sv.motoring_J + cs.motoring_J)
        assert e.shared.resistor_J <= sum(b.resistor_J for b in e.separate.values()) + tol
    assert e.periodic and not any("periodic" in w for w in s.warnings)


def test_a_cycle_that_does_not_divide_into_the_intervals_keeps_its_totals(press):
    # rates 16016 / 8008 / 2002 Hz: ceil(0.6 s x 16016) = 9610 current-loop samples a cycle,
    # the position loop every 8 -- the cumulative energies are interpolated onto 1202 equal
    # intervals; the sums stay the quadratures' totals and (C) still closes to the run's
    # residual
    mach, a = press
    sd = ServoDrive("cascade", PRESS_SERVO, current_rate=16016.0, velocity_rate=8008.0,
                    position_rate=2002.0)
    setup = ac_setup(mach, a, sd, ConstantDrive("induction", "inverter", INDUCTION))
    assert (setup.n, setup.npos) == (9610, 8)
    s = simulate_two_input_ac(mach, a, sd, ConstantDrive("induction", "inverter", INDUCTION),
                              cycles=2, samples=90)
    e = s.energy_per_cycle
    assert len(e.time) == math.ceil(9610 / 8)
    assert any("interpolated" in n for n in e.notes)
    assert e.motors["servo"].electrical_J == pytest.approx(
        s.energy["electrical_by_motor_J"]["servo"], rel=0, abs=_round_off(e))
    cap = max(b.capacitor_limit_J for b in e.separate.values())
    for r in e.closure_J.values():
        assert abs(r - s.energy["closure_J"]) <= _round_off(e) + 2e-12 * cap


def test_the_bus_spec_is_used(press, runs):
    """The capacitance reaches the bus balance (eq. B of hymac.drives.dc_bus), not the
    dynamics (the current loop sees the nominal bus): the same servo power on each bus.

    The press' servo regenerates more than it draws in a cycle (E_el < 0), and its
    capacitor's swing (56.8 J) fits the default 470 uF (81.7 J between V_0 and the
    chopper's threshold): the bus never empties, the mains supply nothing, and over the
    periodic cycle ``E_mains - E_resistor = E_el`` (closure) makes the resistor take the
    net regenerated energy ``-E_el`` whatever the capacitance -- at 470 uF and at 20 mF
    alike, up to the bus cycle's periodicity (1e-12 of its clamp energy) and the rounding
    of its sums.  (The test once asked for less at 20 mF: it held by 5e-12 J of rounding
    and failed when the kernels' rounding changed.)  A capacitor smaller than the swing
    (100 uF: 17.4 J) empties each cycle: the mains supply, and the resistor takes that
    energy on top of ``-E_el``."""
    mach, a = press

    def servo_bus(capacitance):
        r = simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                                  ConstantDrive("induction", "mains", INDUCTION), cycles=2,
                                  samples=90, bus=BusSpec(capacitance=capacitance),
                                  energy_bound=False)
        return r.energy_per_cycle.separate["servo"]

    e = runs["mains"].energy_per_cycle
    small = e.separate["servo"]
    big, tiny = servo_bus(20e-3), servo_bus(100e-6)
    net = -e.motors["servo"].electrical_J                    # regenerated net [J]
    assert net > 0
    for c, b in ((20e-3, big), (100e-6, tiny)):
        assert b.capacitor_limit_J == pytest.approx(small.capacitor_limit_J * c / 470e-6)
    assert tiny.capacitor_limit_J < small.capacitor_swing_J < small.capacitor_limit_J
    for b in (small, big, tiny):
        tol = _round_off(e) + 1e-12 * b.capacitor_limit_J
        assert b.resistor_J - b.mains_J == pytest.approx(net, rel=0, abs=tol)
    assert small.mains_J == 0.0 and big.mains_J == 0.0 and tiny.mains_J > 1.0
    assert big.voltage_ripple < small.voltage_ripple < tiny.voltage_ripple


@pytest.mark.parametrize("supply", ["mains", "inverter"])
def test_the_heating_is_the_networks_on_the_balances_losses(runs, supply):
    s = runs[supply]
    e, h = s.energy_per_cycle, s.heating
    d = e.duration
    sv, cs = h["servo"], h["constant"]
    assert sv.winding_loss_20 == pytest.approx(e.motors["servo"].copper_J / d, rel=1e-12)
    assert sv.housing_loss == pytest.approx(e.motors["servo"].iron_J / d, rel=1e-12)
    assert cs.winding_loss_20 == pytest.approx(
        (e.motors["constant"].rotor_J + e.motors["constant"].stator_J) / d, rel=1e-12)
    for m in (sv, cs):
        ws, hs = steady_state(m.network, m.winding_loss_20, m.housing_loss)     # eq. (SS)
        assert m.history.steady_winding == pytest.approx(float(ws), rel=1e-12)
        # the cycles run to 99 % of the slowest mode's decay: the last recorded winding
        # temperature is within 1 % of the steady rise (2 % for R(T)'s slower approach)
        rise = float(ws) - m.network.ambient
        assert 0 <= float(ws) - m.history.winding[-1] <= 0.02 * rise
        assert m.to_dict()["within_limit"]


def _first_order_case(net: ThermalNetwork, p_w: float):
    """The housing loss that cancels the network's fast mode from the winding's step
    response, and the response's slow rate and final rise, in mpmath (50 digits).

    With ``a = 1/(R_wh C_w)``, ``b = 1/(R_wh C_h)``, ``c = 1/(R_ha C_h)`` the Laplace
    transform of the winding's rise under steps ``P_w``, ``P_h`` is::

        X_w(s) = [(s + b + c) P_w / C_w + a P_h / C_h] / (s (s + l1) (s + l2))

    ``l1 < l2`` the roots of ``(l - a)(l - b - c) = a b``.  With ``P_h = (l2 - b - c) C_h P_w
    / (a C_w)`` (> 0: ``l2 > b + c``) the numerator is ``P_w / C_w (s + l2)``: the rise is
    first-order, ``x_w(t) = P_w / (C_w l1) (1 - exp(-l1 t))``."""
    mpmath.mp.dps = 50
    rwh, rha, cw, ch = (mpmath.mpf(v) for v in (net.r_winding_housing, net.r_housing_ambient,
                                                 net.c_winding, net.c_housing))
    a, b, c = 1 / (rwh * cw), 1 / (rwh * ch), 1 / (rha * ch)
    mean, root = (a + b + c) / 2, mpmath.sqrt(((a - b - c) / 2) ** 2 + a * b)
    l1, l2 = mean - root, mean + root
    assert abs((l1 - a) * (l1 - b - c) - a * b) < mpmath.mpf(10) ** -40 * a * a
    p_h = (l2 - b - c) * ch * p_w / (a * cw)
    return float(p_h), l1, p_w / (cw * l1)


def test_the_heating_follows_the_analytic_first_order_step_response(runs):
    # the servo's catalogue network with a constant winding resistance (alpha = 0: the
    # network is linear), its copper loss from the run and the housing loss that cancels the
    # fast mode (_first_order_case): the recorded winding temperatures are the closed form
    # x_w(t) = P_w / (C_w l1) (1 - exp(-l1 t)) at every record.  simulate_cycles steps the
    # exact zero-order hold (matrix exponential) over some 2000 records: round-off of
    # 1e-12 of the rise is the tolerance (measured 1e-14).
    net = dataclasses.replace(runs["mains"].heating["servo"].network, alpha=0.0)
    p_w = runs["mains"].heating["servo"].winding_loss_20
    p_h, l1, rise = _first_order_case(net, p_w)
    assert p_h > 0
    period = runs["mains"].period
    h = motor_heating({"servo": ("test", net, p_w, p_h, "first-order case")}, period)["servo"]
    t = h.history.time
    exact = np.array([float(rise * (1 - mpmath.exp(-l1 * mpmath.mpf(float(x))))) for x in t])
    assert np.max(np.abs(h.history.winding - net.ambient - exact)) <= 1e-12 * float(rise)
    assert h.history.steady_winding - net.ambient == pytest.approx(float(rise), rel=1e-12)
    # the same network with the housing loss off is not first order: the fast mode shows,
    # the winding ahead of the single exponential of the same final rise and slow rate
    h2 = motor_heating({"servo": ("test", net, p_w, 0.0, "")}, period)["servo"]
    rise2 = h2.history.steady_winding - net.ambient
    one = rise2 * (1 - np.exp(-float(l1) * t))
    assert np.max(h2.history.winding - net.ambient - one) > 1e-3 * rise2


def test_the_command_writes_validates_and_reports_it(tmp_path, validator, capsys):
    from hymac.cli import main
    out = tmp_path / "out"
    assert main(["two-input", "--motion", "dwell_press", "--points", "64", "--simulate", "2",
                 "--drive", "ac", "--servo-motor", PRESS_SERVO, "--constant-motor", INDUCTION,
                 "--constant-supply", "inverter", "--bus-capacitance", "1e-3",
                 "--frames", "0", "--out", str(out), "-q"]) == 0
    stdout = capsys.readouterr().out
    assert "servo winding" in stdout and "shared bus" in stdout
    s = json.loads((out / "summary.json").read_text())
    validator.validate(s)
    sim = s["motions"]["dwell_press"]["simulation"]
    assert set(sim["thermal"]) == {"servo", "constant"}
    assert sim["energy_per_cycle"]["separate_drives"]["servo"]["capacitance_F"] == 1e-3
    assert "shared_bus" in sim["energy_per_cycle"]
    assert sim["files"] == {"thermal": "dwell_press-thermal.csv",
                            "energy": "dwell_press-energy.csv"}
    head = (out / "dwell_press-energy.csv").read_text().splitlines()[0].split(",")
    assert {"servo_electrical_power_W", "shared_bus_voltage_V"} <= set(head)
    head = (out / "dwell_press-thermal.csv").read_text().splitlines()[0].split(",")
    assert head == ["cycle", "servo_winding_degC", "servo_housing_degC",
                    "constant_winding_degC", "constant_housing_degC"]
    html = (out / "report.html").read_text()
    assert "Heating: the two-node network" in html and "DC buses per cycle" in html
    # hymac simulate's drive figures, captioned
    for png in ("dwell_press-temperatures.png", "dwell_press-power-flows.png"):
        assert (out / png).stat().st_size > 10_000 and png in html
    assert "dwell_press: ac drives: electrical powers and dc-bus flows" in html


@pytest.mark.parametrize("argv,field", [
    (["--bus-capacitance", "-1"], "--bus-capacitance"),
    (["--chopper-ratio", "0.5"], "--chopper-ratio"),
])
def test_bad_bus_options_are_refused_by_name(tmp_path, capsys, argv, field):
    from hymac.cli import main
    rc = main(["two-input", "--motion", "dwell_press", "--points", "32", "--simulate", "1",
               "--drive", "ac", "--servo-motor", PRESS_SERVO, "--constant-motor", INDUCTION,
               "--no-figures", "--frames", "0", "--out", str(tmp_path / "o"), *argv])
    assert rc == 2
    assert field in capsys.readouterr().err


def test_bus_options_are_for_the_ac_drives(tmp_path, capsys):
    from hymac.cli import main
    rc = main(["two-input", "--motion", "dwell_press", "--points", "32", "--simulate", "1",
               "--drive", "dc", "--bus-capacitance", "1e-3", "--no-figures", "--frames", "0",
               "--out", str(tmp_path / "o")])
    assert rc == 2 and "--bus-capacitance" in capsys.readouterr().err


# ---------------------------------------------------------------- mixed kinds
# the PMSM cascade on crank 2 with the thesis' dc shunt motor on crank 1


def test_the_mixed_machines_shunt_motor_is_the_dc_models(press):
    # the ac kernel's dc branch (drive_kernel.constant_side, CKIND 0) with the crank-side
    # constants n1 Ke, n1 Kt is the dc model's (E1), (E2) (two_input_dc): the same armature
    # voltage, current derivative and crank torque at any state, to round-off
    from hymac.simulation import drive_kernel as D
    from hymac.simulation import two_input_dc_kernel as DK
    from hymac.simulation.two_input_dc import dc_setup, design_dc_drives
    mach, a = press
    ac = ac_setup(mach, a, ServoDrive("cascade", PRESS_SERVO), ConstantDrive("dc"))
    dc = dc_setup(mach, a, design_dc_drives(mach, a))
    q = dc.p
    assert ac.p[D.V1] == q[DK.V1] and ac.p[D.J1] == q[DK.J1] and ac.p[D.N1] == q[DK.N1]
    for current, w1 in ((0.0, 10.0), (7.3, 10.47), (-2.0, 11.2)):
        di, _, torque, power, copper = D.constant_side(ac.p, current, 0.0, w1)
        di_dc = (q[DK.V1] - q[DK.R1] * current - q[DK.KE1] * q[DK.N1] * w1) / q[DK.L1]
        assert di == pytest.approx(di_dc, rel=1e-14, abs=1e-12)
        assert torque == pytest.approx(q[DK.N1] * q[DK.KT1] * current, rel=1e-14, abs=1e-14)
        assert power == pytest.approx(q[DK.V1] * current, rel=1e-14, abs=1e-14)
        assert copper == pytest.approx(q[DK.R1] * current ** 2, rel=1e-14, abs=1e-14)
    # the armature starts in its steady state, as the dc model's
    assert ac.y0[4] == pytest.approx(dc.y0[4], rel=1e-12)


def test_the_mixed_machines_balance_closes_and_has_no_shared_bus(press):
    mach, a = press
    s = simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO), ConstantDrive("dc"),
                              cycles=2, samples=90)
    e, run = s.energy_per_cycle, s.energy
    assert abs(run["closure_J"]) <= run["closure_bound_J"] < 1e-6 * run["electrical_J"]
    # the armature's magnetic energy is in the balance: the shaft work of the shunt motor is
    # its terminals' energy less copper loss and the change of 1/2 L I^2
    cs = e.motors["constant"]
    assert cs.supply == "supply" and cs.copper_J > 0 and cs.rotor_J == 0 == cs.stator_J
    assert run["shaft_work_by_motor_J"]["constant_speed_motor"] == pytest.approx(
        cs.mechanical_J, rel=1e-9)
    assert set(e.separate) == {"servo"} and e.shared is None
    tol = _round_off(e) + 1e-12 * e.separate["servo"].capacitor_limit_J
    assert abs(e.closure_J["separate"] - run["closure_J"]) <= tol
    assert isinstance(s.heating["constant"], str) and s.heating["servo"].to_dict()["within_limit"]
    assert s.drives["constant_speed_motor"]["kind"] == "dc"
    # the torque is Kt I on the motor shaft, the armature current and voltage are logged
    from hymac.config import load_rig
    kt = load_rig().constant_speed_motor.torque_constant
    assert np.allclose(s.motor_torque, kt * s.electrical["current1"], rtol=1e-12, atol=0)
    assert "stator_current1" not in s.electrical


def test_the_mixed_machine_from_the_toml(tmp_path, validator):
    from hymac.cli import main
    src = (Path(__file__).resolve().parents[2] / "examples" / "seven-link-press.toml").read_text()
    p = tmp_path / "press.toml"
    p.write_text(src + f'\n[servo]\nmotor = "{PRESS_SERVO}"\n[constant_drive]\nkind = "dc"\n')
    out = tmp_path / "out"
    assert main(["two-input", str(p), "--motion", "dwell_press", "--points", "64",
                 "--simulate", "2", "--no-figures", "--frames", "0", "--out", str(out),
                 "-q"]) == 0
    s = json.loads((out / "summary.json").read_text())
    validator.validate(s)
    sim = s["motions"]["dwell_press"]["simulation"]
    assert sim["model"] == "ac" and sim["drives"]["constant_speed_motor"]["kind"] == "dc"
    assert sim["thermal"]["constant"] == "the thesis' dc motor: no thermal data"
    assert "shared_bus" not in sim["energy_per_cycle"]
    head = (out / "dwell_press-simulation.csv").read_text().splitlines()[0].split(",")
    assert "cs_motor_voltage_V" in head and "servo_iq_A" in head
    # an induction option with the dc shunt motor: refused by name
    assert main(["two-input", str(p), "--motion", "dwell_press", "--points", "32",
                 "--simulate", "1", "--constant-motor", INDUCTION, "--no-figures",
                 "--frames", "0", "--out", str(tmp_path / "o2"), "-q"]) == 2
