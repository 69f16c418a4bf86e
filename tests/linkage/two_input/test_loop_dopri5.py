"""The adaptive Dormand-Prince 5(4) closed loop (:mod:`hymac.simulation.two_input_dopri5`):
the tables (scipy's RK45), an empirical order 5, the compiled kernel against scipy's RK45
decision for decision, its accuracy at a tolerance, and the equal-accuracy evaluation
count against DOP853 on the bundled press at 360 points."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import RK45, solve_ivp
from scipy.interpolate import CubicSpline

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.simulation import two_input_dopri5 as dp
from hymac.simulation.two_input import loop_rhs, loop_setup, simulate_two_input

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
NO_TABLE = np.empty(0)


def _load(points):
    mach = load_two_input(EXAMPLES / "seven-link-press.toml")
    a = analyse_two_input(mach, ["dwell_press"], points=points).motions["dwell_press"]
    return mach, a, dataclasses.replace(mach.motions["dwell_press"], load=None)


@pytest.fixture(scope="module")
def press():
    return _load(72)


def test_the_tables_are_scipys_rk45():
    for name in ("A", "B", "C", "E", "P"):
        np.testing.assert_allclose(getattr(dp, name), getattr(RK45, name), rtol=1e-15, atol=0)
    # consistency: the stage rows sum to the nodes, both weight sets sum to 1 (E's to 0)
    np.testing.assert_allclose(dp.A.sum(axis=1), dp.C, atol=1e-14)
    assert abs(dp.B.sum() - 1.0) < 1e-15 and abs(dp.E.sum()) < 1e-15


def _kepler(y):
    r3 = (y[0] ** 2 + y[1] ** 2) ** 1.5
    return np.array([y[2], y[3], -y[0] / r3, -y[1] / r3])


def test_the_empirical_order_is_5():
    # one orbit of Kepler's problem (e = 0.5, period 2 pi) at fixed steps of the tables:
    # the error at the end falls by ~2^5 = 32 a halving (measured 28, 37, 37 over
    # 100 -> 800 steps, the last 4.5e-10, above round-off); band [22, 48]: a 4th-order
    # method gives ~16, a 6th ~64
    e0 = 0.5
    y0 = np.array([1 - e0, 0.0, 0.0, np.sqrt((1 + e0) / (1 - e0))])

    def run(n):
        h = 2 * np.pi / n
        y = y0.copy()
        K = np.zeros((6, 4))
        for _ in range(n):
            for s in range(6):
                K[s] = _kepler(y + h * (dp.A[s, :s] @ K[:s]))
            y = y + h * (dp.B @ K)
        return np.max(np.abs(y - y0))

    e = [run(n) for n in (200, 400, 800)]
    assert e[-1] > 1e-12
    for r in (e[0] / e[1], e[1] / e[2]):
        assert 22.0 <= r <= 48.0, e


def _smooth(press):
    """The press' loop with a constant cam: an analytic right-hand side, no knots."""
    mach, a, spec = press
    st = loop_setup(mach, a, cycles=2, samples=24, steps=240, spec=spec)
    x = st.command.x
    zero = CubicSpline(x, np.zeros_like(x), bc_type="periodic")
    prm, bodies, breaks, cc, fc, lpos, lforce, stroke = st.compiled
    z = np.ascontiguousarray(zero.c)
    return dataclasses.replace(st, command=zero, feed_forward=zero,
                               compiled=(prm, bodies, breaks, z, z, lpos, lforce, stroke))


@pytest.mark.parametrize("tol", [1e-5, 1e-8])
def test_the_kernel_is_scipys_rk45(press, tol):
    # the same algorithm on the same right-hand side (compiled against scipy's splines,
    # equal to ~1e-15): the same evaluations, the samples equal to round-off amplified by
    # the stable loop (1e-10 of each quantity's size allowed)
    st = _smooth(press)
    ts = (st.cycles - 1) * st.period + st.keep * st.h
    prm, bodies, breaks, cc, fc, lpos, lforce, stroke = st.compiled
    out = np.empty((len(ts), 4))
    stats = np.zeros(4, np.int64)
    where = np.zeros(2)
    status = dp.run_adaptive(st.y0, 2 * st.period, ts, tol, tol, np.inf, 0.0, 0.0, False,
                             10**6, prm, st.control, breaks, cc, fc, lpos, lforce, stroke,
                             NO_TABLE, NO_TABLE, out, stats, where, np.empty((64, 5)),
                             np.zeros(3, np.int64))
    sol = solve_ivp(loop_rhs(st), (0.0, 2 * st.period), st.y0, method="RK45", rtol=tol,
                    atol=tol, t_eval=ts)
    assert status == 0 and sol.status == 0
    assert stats[0] == sol.nfev
    for j in range(4):
        assert np.max(np.abs(out[:, j] - sol.y[j])) <= 1e-10 * max(1.0, np.max(np.abs(sol.y[j])))


def test_dopri5_meets_its_tolerance(press):
    # 72 points, reference scipy's DOP853 at 1e-12 (its own error <= 1e-9 rad, 2e-7 rad/s).
    # The controller holds each step's local error to tol (rad, rad/s); the stable loop
    # forgets them within a few of its time constants, so the sampled errors stay a modest
    # multiple of tol: bound 100 tol (measured at 1e-7: q2 0.2 tol, q2' 11 tol, q1 0.005 tol)
    mach, a, spec = press
    kw = dict(cycles=2, samples=72, spec=spec, steps=720)
    tol = 1e-7
    d = simulate_two_input(mach, a, integrator="dopri5", tolerance=tol, **kw)
    st = loop_setup(mach, a, **kw)
    ref = solve_ivp(loop_rhs(st), (0.0, 2 * st.period), st.y0, method="DOP853", rtol=1e-12,
                    atol=1e-12, t_eval=d.t).y
    assert d.integrator == "dopri5"
    for k, row in (("q1", 0), ("q2", 1), ("w2", 3)):
        assert np.max(np.abs(getattr(d, k) - ref[row])) <= 100 * tol, k
    # dense output within the same bound (samples are not step ends)
    assert len(d.t) == 72


def test_half_dop853s_evaluations_at_the_peers_accuracy():
    # the bundled press at 360 points (720 knots in two cycles): scipy's RK45 at 1e-8 (the
    # benchmark's peer) against DOP853 at 1e-12 (compiled; the reference, its own error
    # ~6e-10 rad, 1.5e-7 rad/s).  dopri5 at 1e-7 is no less accurate than the peer
    # (measured q2 6.2e-9 / 1.5e-8 rad, q2' 7.3e-7 / 1.9e-6 rad/s) with 4,778 evaluations;
    # DOP853 at any tolerance takes one 12-stage step a knot (>= 12 x 720 = 8,640)
    mach, a, spec = _load(360)
    kw = dict(cycles=2, samples=360, spec=spec, steps=1800)
    ref = simulate_two_input(mach, a, integrator="dop853", tolerance=1e-12, **kw)
    st = loop_setup(mach, a, **kw)
    peer = solve_ivp(loop_rhs(st), (0.0, 2 * st.period), st.y0, method="RK45", rtol=1e-8,
                     atol=1e-8, t_eval=ref.t)
    d = simulate_two_input(mach, a, integrator="dopri5", tolerance=1e-7, **kw)
    assert np.max(np.abs(d.q2 - ref.q2)) <= np.max(np.abs(peer.y[1] - ref.q2))
    assert np.max(np.abs(d.w2 - ref.w2)) <= np.max(np.abs(peer.y[3] - ref.w2))
    loosest = simulate_two_input(mach, a, integrator="dop853", tolerance=1e-3, **kw)
    assert loosest.evaluations >= 12 * 720
    assert d.evaluations <= 0.55 * loosest.evaluations


def test_crossing_the_knots_costs_more_at_the_peers_accuracy():
    # Why the steps end on the cam's knots (issue 14 item 5, the 500x floor): the same
    # kernel without ``align`` (scipy's RK45, decision for decision) lets its error control
    # decide where to cross the 360-point command's knots.  A step across one has a local
    # error O(Kd A^-1 q1'^3 [c'''] h^3) in q2' that the embedded estimate misjudges: at the
    # aligned loop's tolerance 1e-7 it misses the peer's accuracy (measured q2 1.6e-7 rad
    # against 1.9e-8), and at the loosest tolerance of 1e-7, 1e-8, 1e-9 where it meets it
    # (1e-8: 5,318 evaluations, the peer's 5,324) it needs more than the aligned loop at
    # 1e-7 (4,778).  Reference: DOP853 at 1e-12, compiled (its own error ~6e-10 rad).
    # The feed-forward by phase, the law these numbers were measured on: into the plant
    # without the load it feeds the designed load's torque, which steps at the load's
    # edges.  With the default state law (the load-free dynamics there, no step) the
    # comparison degenerates: crossing at 1e-8 is the peer decision for decision, its
    # error the peer's to round-off (1.4901491e-8 against 1.4901493e-8, measured), and
    # 4,292 evaluations against the aligned 4,334 (on the knot floor from 1e-3 to 1e-7):
    # there the knots' alignment neither pays nor costs, and whether "<=" holds is a
    # matter of the last digits (it flipped with a round-off-level change of the terms).
    mach, a, spec = _load(360)
    kw = dict(cycles=2, samples=360, spec=spec, steps=1800, load_feedforward="phase")
    ref = simulate_two_input(mach, a, integrator="dop853", tolerance=1e-12, **kw)
    st = loop_setup(mach, a, **kw)
    peer = solve_ivp(loop_rhs(st), (0.0, 2 * st.period), st.y0, method="RK45", rtol=1e-8,
                     atol=1e-8, t_eval=ref.t)
    e_peer = (np.max(np.abs(peer.y[1] - ref.q2)), np.max(np.abs(peer.y[3] - ref.w2)))
    aligned = simulate_two_input(mach, a, integrator="dopri5", tolerance=1e-7, **kw)
    prm, bodies, breaks, cc, fc, lpos, lforce, stroke = st.compiled

    def crossing(tol):
        out = np.empty((len(ref.t), 4))
        stats = np.zeros(4, np.int64)
        status = dp.run_adaptive(st.y0, 2 * st.period, ref.t, tol, tol, np.inf, 0.0,
                                 dp.FLOOR * st.period, False, 10**6, prm, st.control, breaks,
                                 cc, fc, lpos, lforce, stroke, NO_TABLE, NO_TABLE, out, stats,
                                 np.zeros(2), np.empty((64, 5)), np.zeros(3, np.int64))
        assert status == 0
        return (np.max(np.abs(out[:, 1] - ref.q2)), np.max(np.abs(out[:, 3] - ref.w2)),
                int(stats[0]))

    e = crossing(1e-7)
    assert e[0] > e_peer[0]
    for tol in (1e-8, 1e-9):
        e = crossing(tol)
        if e[0] <= e_peer[0] and e[1] <= e_peer[1]:
            break
    assert e[0] <= e_peer[0] and e[1] <= e_peer[1]
    assert e[2] > aligned.evaluations


def test_dopri5_with_the_process_load_locates_its_stick(press):
    # the load's stick (the ram held at rest, two_input_load) is located, not crawled
    # through at the floor: no warning, and against DOP853 at 1e-11 (which locates the
    # same switches) within 1e-6 rad / 1e-4 rad/s at 1e-9 (unlocated: 1.6e-3 rad / 0.11
    # rad/s measured)
    # (the feed-forward by phase, which pushes the ram into the part: the stick)
    mach, a, _ = press
    kw = dict(cycles=2, samples=72, steps=720, load_feedforward="phase")
    c = simulate_two_input(mach, a, integrator="dopri5", tolerance=1e-9, **kw)
    d = simulate_two_input(mach, a, integrator="dop853", tolerance=1e-11, **kw)
    assert c.integrator == "dopri5" and np.all(np.isfinite(c.q2))
    assert not c.warnings and c.load_switches.sticks
    assert np.max(np.abs(c.q2 - d.q2)) <= 1e-6
    assert np.max(np.abs(c.w2 - d.w2)) <= 1e-4


def test_the_load_hooks_evaluations_are_counted(press):
    # with a process load the event hooks evaluate the loop's terms beyond the stages (the
    # region at the start, guards at each attempt that met the tolerance, the new region
    # after each switch; two_input_events.EVAL_*): count[2] holds them and the result's
    # evaluations are stages + hooks, as RK4 counts its guards; without a load none
    from hymac.simulation.two_input_events import EVAL_CROSSED, EVAL_START, EVAL_SWITCH
    mach, a, spec = press
    kw = dict(cycles=2, samples=72, steps=720)
    for s in (None, spec):
        st = loop_setup(mach, a, spec=s, **kw)
        ts = (st.cycles - 1) * st.period + st.keep * st.h
        prm, bodies, breaks, cc, fc, lpos, lforce, stroke = st.compiled
        out = np.empty((len(ts), 4))
        stats = np.zeros(4, np.int64)
        count = np.full(3, 7, np.int64)                 # the kernel resets it
        status = dp.run_adaptive(st.y0, 2 * st.period, ts, 1e-7, 1e-7, np.inf, 0.0,
                                 dp.FLOOR * st.period, True, 10**6, prm, st.control, breaks,
                                 cc, fc, lpos, lforce, stroke, NO_TABLE, NO_TABLE, out, stats,
                                 np.zeros(2), np.empty((64, 5)), count)
        r = simulate_two_input(mach, a, spec=s, integrator="dopri5", tolerance=1e-7, **kw)
        assert status == 0 and r.evaluations == stats[0] + count[2]
        if s is None:                                   # the bundled press has a load
            assert stroke != 0 and count[0] >= 1
            assert count[2] >= (1 + EVAL_START + EVAL_CROSSED * (stats[1] - stats[3])
                                + EVAL_SWITCH * count[0])       # floor steps skip a guard
        else:
            assert stroke == 0 and count[2] == 0


def test_scipys_rk45_without_the_compiled_form(press):
    # engine "python": scipy's RK45 on the Python right-hand side, the same algorithm as the
    # compiled kernel: the same motion to a few tolerances (no load; 1e-4 allowed at 1e-6)
    mach, a, spec = press
    kw = dict(cycles=2, samples=72, steps=720, spec=spec, integrator="dopri5", tolerance=1e-6)
    c = simulate_two_input(mach, a, **kw)
    py = simulate_two_input(mach, a, engine="python", **kw)
    assert py.integrator == "dopri5 (scipy)"
    assert np.max(np.abs(c.q2 - py.q2)) <= 1e-4 and np.max(np.abs(c.w2 - py.w2)) <= 1e-2


def test_the_command_simulates_with_dopri5(tmp_path, capsys):
    import json
    from hymac.cli import main
    press = str(EXAMPLES / "seven-link-press.toml")
    assert main(["two-input", press, "--motion", "dwell_press", "--points", "72",
                 "--simulate", "1", "--no-figures", "-q", "--integrator", "dopri5", "--out",
                 str(tmp_path / "d")]) == 0
    assert "integrator dopri5" in capsys.readouterr().out
    summary = json.loads((tmp_path / "d" / "summary.json").read_text())
    sims = [m["simulation"] for m in summary["motions"].values() if "simulation" in m]
    assert sims and sims[0]["integrator"] == "dopri5" and sims[0]["evaluations"] > 0
    assert "DOPRI5 solution's dense output" in sims[0]["servo"]["obtained"]["sampling"]


def test_the_commands_tolerance_reaches_the_step_control(tmp_path, capsys):
    # --tolerance sets the adaptive integrators' rtol = atol: a looser one takes fewer
    # evaluations; it is refused, naming the option, with RK4, without --simulate and
    # outside the simulation's range
    import json
    from hymac.cli import main
    press = str(EXAMPLES / "seven-link-press.toml")
    base = ["two-input", press, "--motion", "dwell_press", "--points", "72", "--no-figures",
            "-q"]
    evals = []
    for tol in ("1e-6", "1e-9"):
        assert main(base + ["--simulate", "1", "--integrator", "dopri5", "--tolerance", tol,
                            "--out", str(tmp_path / tol)]) == 0
        summary = json.loads((tmp_path / tol / "summary.json").read_text())
        evals.append(summary["motions"]["dwell_press"]["simulation"]["evaluations"])
    assert evals[0] < evals[1]
    capsys.readouterr()
    for extra in (["--simulate", "1", "--tolerance", "1e-7"], ["--tolerance", "1e-7"],
                  ["--simulate", "1", "--integrator", "dopri5", "--tolerance", "5"]):
        assert main(base + extra + ["--out", str(tmp_path / "x")]) == 2
        assert "--tolerance" in capsys.readouterr().err
