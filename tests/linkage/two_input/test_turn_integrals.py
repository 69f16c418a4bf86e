"""The integral figures of a two-input run (RMS torques, energies, quadrant shares,
currents) are its last crank turn's at every step
(:mod:`hymac.simulation.two_input_integrals`), within their stated quadrature bound of an
independent reference, one value in stdout, ``summary.json`` and the report."""

import json
import math
import re
from pathlib import Path
from types import SimpleNamespace

import mpmath
import numpy as np
import pytest

import hymac
from hymac.simulation.two_input_integrals import (last_turn_integrals, piece_integral,
                                                  turn_integral)

PRESS = Path(__file__).resolve().parents[3] / "examples" / "seven-link-press.toml"


@pytest.fixture(autouse=True)
def _digits():
    """30 digits for this module's references, set per test: a module-level ``mp.dps = 30``
    ran at collection and lowered the 80-digit dead-centre references of
    ``tests/linkage/mp_reference.py`` for the whole run (4 failures there)."""
    with mpmath.workdps(30):
        yield


def _f(x):
    """A smooth signal with a sign change, either side of a jump at ``S``."""
    return mpmath.sin(7 * x) + 0.3 * mpmath.cos(3 * x) + (0.8 if x > S else 0.0)


S = 0.4137


def _record(n):
    t = np.linspace(0.0, 1.0, n + 1)
    y = np.array([float(_f(x)) for x in t])
    return {"t": t, "y": y, "switches": np.array([S])}


@pytest.mark.parametrize("n", (50, 200, 800))
def test_the_rule_is_within_its_bound_of_mpmath_across_a_jump(n):
    """The integral, and its positive and negative parts, over a stretch holding a jump
    (a located switch) between the samples, against mpmath's quadrature split at the jump
    and the roots: within the rule's bound, and the bound falls as h^4 (the rule's
    order), so it is no blanket."""
    rec = _record(n)
    ta, tb = 0.0731, 0.9377
    got = turn_integral(rec, rec["y"], ta, tb, want=("int", "pos", "neg"))
    grid = np.linspace(ta, tb, 401)
    v = [float(_f(x)) for x in grid]
    roots = [mpmath.findroot(_f, (grid[i], grid[i + 1]), solver="anderson")
             for i in range(len(grid) - 1) if v[i] * v[i + 1] < 0]
    assert len(roots) == 2          # 0.5713, 0.8104
    cuts = sorted({float(r) for r in roots} | {ta, tb, S})
    parts = [mpmath.quad(_f, [a, b]) for a, b in zip(cuts[:-1], cuts[1:])]
    ref = {"int": sum(parts), "pos": sum(p for p in parts if p > 0),
           "neg": -sum(p for p in parts if p < 0)}
    for k, v in ref.items():
        err = abs(got[k] - float(v))
        assert err <= got[k + "_bound"], (k, err, got[k + "_bound"])
        # h^4 (measured: 85 ... 97 h^4 from n = 50 to 1600 for the integral)
        assert got[k + "_bound"] < 200.0 * (1.0 / n) ** 4, (k, got[k + "_bound"])


def test_the_one_sided_rule_does_not_smear_the_jump():
    """Without the switch the rule interpolates across the jump: its error is the jump's
    O(h) share, far beyond the one-sided rule's."""
    rec = _record(200)
    ref = float(mpmath.quad(_f, [0.0, S, 1.0]))
    one_sided = turn_integral(rec, rec["y"], 0.0, 1.0)["int"]
    across = piece_integral(rec["t"], rec["y"], 0.0, 1.0)["int"]
    assert abs(one_sided - ref) < 1e-8 < 1e-4 < abs(across - ref)


@pytest.mark.parametrize("linear", [False, True])
def test_a_piece_of_one_sample_is_its_constant(linear):
    """A piece between two located switches that holds one sample (the ac press at 4
    cycles: two switches 73 us apart) integrates as that constant, linear (the held
    current) or not: scipy's linear spline through one point gave 1e264."""
    got = piece_integral([2.0], [-3.0], 1.99, 2.01, linear, want=("int", "pos", "neg"))
    assert got["int"] == pytest.approx(-0.06, rel=1e-12)
    assert got["neg"] == pytest.approx(0.06, rel=1e-12) and got["pos"] == 0.0
    assert all(math.isfinite(v) for v in got.values())


T, Q0, A = 0.6, 0.75, 0.01


def _runs(n, slip=0.05, width=0.3):
    """A synthetic machine recorded at ``n`` steps a period (as ``test_turn_peaks``):
    ``Phi = Omega t + A sin(Omega t)``, the servo torque ``-100 exp(-((Phi - pi) /
    width)^2) + 20 cos(Phi)`` [N m] at the servo speed ``5 cos(Phi)``, the motor torque
    ``3 + sin(Phi)``."""
    omega = (2.0 * math.pi + slip) / T

    def run(c):
        t = (c - 1) * T + np.arange(n) * (T / n)
        lin = omega * t
        phi = lin + A * np.sin(lin)
        t2 = -100.0 * np.exp(-((np.mod(phi, 2 * math.pi) - math.pi) / width) ** 2) \
            + 20.0 * np.cos(phi)
        return SimpleNamespace(t=t, q1=Q0 + phi, w1=omega * (1.0 + A * np.cos(lin)),
                               w2=np.cos(phi), u=np.zeros(n), u_design=np.zeros(n),
                               servo_torque=t2, motor_torque=3.0 + np.sin(phi),
                               load_switches=None, cycles=c, reductions=(1.0, 5.0))
    return run, omega


def test_a_turn_s_integrals_are_mpmath_s_within_their_bounds():
    """Turn 3 of the synthetic machine (its ends located between the samples): the RMS
    torque, the motoring and regenerating energies and quadrant I's share against mpmath
    on the closed-form signals, each within its stated bound."""
    run, omega = _runs(720)
    ig = last_turn_integrals(run, 3, Q0, 50)
    assert ig.turn == 3

    def phi(t):
        return omega * t + A * mpmath.sin(omega * t)

    def t2(t):
        p = phi(t) - 2 * mpmath.pi * mpmath.floor(phi(t) / (2 * mpmath.pi))
        return -100 * mpmath.exp(-((p - mpmath.pi) / 0.3) ** 2) + 20 * mpmath.cos(phi(t))

    def p2(t):
        return t2(t) * 5 * mpmath.cos(phi(t))
    # the turn's ends: phi = 4 pi, 6 pi
    ta = float(mpmath.findroot(lambda t: phi(t) - 4 * mpmath.pi, ig.start))
    tb = float(mpmath.findroot(lambda t: phi(t) - 6 * mpmath.pi, ig.end))
    assert abs(ig.start - ta) < 1e-9 and abs(ig.end - tb) < 1e-9
    # the turn cut at the signals' roots and the Gaussian's middle (phi = 5 pi)
    grid = np.linspace(ta, tb, 2001)
    marks = [mpmath.findroot(lambda t: phi(t) - 5 * mpmath.pi, 0.5 * (ta + tb))]
    for f in (p2, lambda t: mpmath.cos(phi(t)), t2):
        v = [float(f(x)) for x in grid]
        marks += [mpmath.findroot(f, (grid[i], grid[i + 1]), solver="anderson")
                  for i in range(len(grid) - 1) if v[i] * v[i + 1] < 0]
    cuts = sorted({ta, tb, *(float(m) for m in marks)})
    rms = math.sqrt(float(mpmath.quad(lambda t: t2(t) ** 2, cuts)) / (tb - ta))
    parts = [mpmath.quad(p2, [a, b]) for a, b in zip(cuts[:-1], cuts[1:])]
    e_mot = float(sum(p for p in parts if p > 0))
    e_reg = float(-sum(p for p in parts if p < 0))
    q1 = sum(b - a for a, b in zip(cuts[:-1], cuts[1:])
             if mpmath.cos(phi(0.5 * (a + b))) > 0 and t2(0.5 * (a + b)) > 0) / (tb - ta)
    s = ig.servo
    assert abs(s.torque_rms - rms) <= s.torque_rms_bound
    assert abs(s.energy_motoring - e_mot) <= s.energy_motoring_bound
    assert abs(s.energy_regenerating - e_reg) <= s.energy_regenerating_bound
    assert abs(s.quadrants["I"] - q1) <= s.quadrants_bound["I"] + 1e-12
    assert sum(s.quadrants.values()) == pytest.approx(1.0, abs=1e-12)
    # the samples' trapezoid over the design period is off by far more than the bound
    from hymac.results.figures import drive_figures
    r3 = run(3)
    sampled = drive_figures(r3.t, r3.servo_torque, 5 * r3.w2, periodic=True, period=T)
    assert abs(sampled.energy_motoring - e_mot) > 100 * s.energy_motoring_bound


def _subsampled(r, k):
    """The run ``r`` recorded at every ``k``-th step (its load switches kept)."""
    keys = ("t", "q1", "w1", "w2", "u", "u_design", "servo_torque", "motor_torque")
    return SimpleNamespace(**{a: np.asarray(getattr(r, a))[::k] for a in keys},
                           load_switches=r.load_switches, model=r.model,
                           reductions=r.reductions, electrical=None, cycles=r.cycles)


@pytest.fixture(scope="module")
def fine_press():
    """The ideal press (its load's switches located) at 5760 RK4 steps a cycle, recorded
    at every step."""
    from hymac.simulation.two_input import simulate_two_input
    m = hymac.load_machine(PRESS)
    an = hymac.analyse_machine(m, "dwell_press").motions["dwell_press"]
    runs = {}

    def run(c):
        if c not in runs:
            runs[c] = simulate_two_input(m, an, cycles=c, steps=5760, samples=5760)
        return runs[c]
    return run, float(an.motion.q1[0])


def test_the_press_quadrature_is_within_its_bound_of_the_fine_record(fine_press):
    """The ideal press' turn 3 at 720 steps a cycle of the 5760-step trajectory (every 8th
    step, the switches kept) against the full 5760-step record: every figure within the
    720-step rule's bound (the same trajectory: the quadrature's error alone)."""
    run, q0 = fine_press
    coarse = last_turn_integrals(lambda c: _subsampled(run(c), 8), 3, q0, 10)
    fine = last_turn_integrals(run, 3, q0, 10)
    for side in ("servo", "motor"):
        c, f = getattr(coarse, side), getattr(fine, side)
        for k in ("torque_rms", "energy_motoring", "energy_regenerating"):
            err = abs(getattr(c, k) - getattr(f, k))
            assert err <= getattr(c, k + "_bound") + getattr(f, k + "_bound"), (side, k, err)
        for q in c.quadrants:
            assert abs(c.quadrants[q] - f.quadrants[q]) <= \
                c.quadrants_bound[q] + f.quadrants_bound[q] + 1e-12
    # the load's switches are in the turn: the pieces are cut there
    assert len(run(3).load_switches.events) > 0


def test_dc_energy_closure_at_the_quadrature_s_accuracy():
    """The dc press: both motors' shaft work over the last design period, by the rule at
    every step, is the kernel's work on the load + friction + the changes of kinetic and
    potential energy (its balance, step by step) within the rule's bound and the balance's
    step-halving bound; the electrical energy in, by the rule, is the kernel's likewise."""
    from hymac.simulation import two_input_machine as tm
    from hymac.simulation.two_input_settling import joined

    m = hymac.load_machine(PRESS)
    an = hymac.analyse_machine(m, "dwell_press").motions["dwell_press"]
    plan = tm.plan_run(m, 2, "dc")
    sim = tm._simulate(m, an, plan, 2)
    n = tm._every_step(plan, sim)
    runs = [tm._simulate(m, an, plan, c, n) for c in (2, 3)]
    rec = joined(runs)
    e = sim.energy
    t0 = float(runs[0].t[0])
    t1 = t0 + e["duration_s"]
    work = turn_integral(rec, rec["P1"] + rec["P2"], t0, t1)
    expect = e["load_work_J"] + e["friction_J"] + e["kinetic_change_J"] + \
        e["potential_change_J"]
    assert abs(work["int"] - expect) <= work["int_bound"] + e["closure_bound_J"], \
        (work, expect)
    el = np.concatenate([r.electrical["voltage1"] * r.electrical["current1"]
                         + r.electrical["voltage2"] * r.electrical["current2"] for r in runs])
    ein = turn_integral(rec, el, t0, t1)
    assert abs(ein["int"] - e["electrical_J"]) <= ein["int_bound"] + e["closure_bound_J"]


def test_stdout_summary_and_report_print_one_rms(tmp_path, capsys):
    """``hymac two-input --simulate`` (ideal press): the servo RMS torque and energies of
    the run's line are summary.json's and the report's, labelled as the last turn's at
    every step."""
    from hymac.cli import main

    out = tmp_path / "o"
    assert main(["two-input", str(PRESS), "--motion", "dwell_press", "--simulate", "2",
                 "--drive", "ideal", "--no-figures", "--out", str(out)]) == 0
    line = [x for x in capsys.readouterr().out.splitlines()
            if x.startswith("simulated dwell_press")][0]
    rms = float(re.search(r"servo RMS torque ([\d.]+) N m", line).group(1))
    mot = float(re.search(r"servo energy, mechanical \(at the shaft\), ([\d.]+) J motoring",
                          line).group(1))
    sim = json.loads((out / "summary.json").read_text())["motions"]["dwell_press"]["simulation"]
    servo = sim["servo"]
    assert f"{servo['torque_Nm']['rms']:.4g}" == f"{rms:.4g}"
    assert f"{servo['energy_J']['motoring']:.4g}" == f"{mot:.4g}"
    assert "at every RK4 step" in servo["obtained"]["integration"]
    assert "quadrature error" in servo["obtained"]["integration"]
    assert "360 samples" not in servo["obtained"]["sampling"]
    assert "at every RK4 step" in sim["output_error_accuracy_m"]["obtained"]
    html = (out / "report.html").read_text()
    row = re.search(r"servo RMS torque</td><td>N m</td><td[^>]*>([^<]+)<", html)
    assert row is not None and float(row.group(1)) == pytest.approx(rms, rel=1e-3)


def test_the_rating_warnings_are_the_turn_s():
    """The dc model's rating warnings (from its report samples, saying so) are replaced by
    the same rules judged on the turn's RMS, top speed and voltage-limit share: restated,
    dropped within the rating, added where only the turn exceeds it."""
    from dataclasses import dataclass

    from hymac.drives.dc_motor import DCMotor
    from hymac.simulation.two_input_dc import DCDrives, _warnings
    from hymac.simulation.two_input_ratings import SAMPLED, TURN, turn_rating_warnings

    motor = DCMotor(resistance=1.0, inductance=1e-3, emf_constant=0.1, torque_constant=0.1,
                    inertia=1e-4, rated_torque=3.2, rated_speed=100.0, name="m")
    drives = DCDrives(motor, motor, 48.0, 1.0, 0.1, servo_voltage_limit=40.0)
    sampled = _warnings(drives, np.full(10, 24.3), np.full(10, 90.0), np.full(10, 40.0),
                        np.full(10, 30.0))        # within its continuous 3.2 / 0.1 A
    assert len(sampled) == 2 and all(SAMPLED in w for w in sampled)

    @dataclass(frozen=True)
    class Sim:
        warnings: tuple
        drives: dict
        model: str = "dc"
    sim = Sim(sampled + ("other",), drives.to_dict())
    ig = SimpleNamespace(servo=SimpleNamespace(torque_rms=24.3896, torque_rms_bound=1e-6,
                                               speed_mean=50.0), voltage_limited_share=0.0)
    peaks = SimpleNamespace(servo_speed=SimpleNamespace(peak=SimpleNamespace(value=-101.0)))
    out = turn_rating_warnings(sim, None, peaks, ig).warnings
    assert out[0] == "other" and len(out) == 3
    assert "24.4 N m" in out[1] and TURN in out[1] and SAMPLED not in out[1]
    assert "101 rad/s" in out[2] and TURN in out[2]
    within = SimpleNamespace(servo=SimpleNamespace(torque_rms=3.1, torque_rms_bound=1e-6,
                                                   speed_mean=50.0), voltage_limited_share=0.0)
    slow = SimpleNamespace(servo_speed=SimpleNamespace(peak=SimpleNamespace(value=99.0)))
    assert turn_rating_warnings(sim, None, slow, within).warnings == ("other",)
