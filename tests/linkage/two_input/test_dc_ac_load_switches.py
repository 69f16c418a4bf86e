"""The process load's switches located in the dc and ac loops
(:mod:`hymac.simulation.two_input_switching`, ``_step_located`` of
:mod:`hymac.simulation.two_input_dc_kernel` and :mod:`hymac.simulation.two_input_ac_kernel`):
the located dc run against DOP853 at 1e-12 stepping onto the same switches, its energy
balance back at RK4's order, the dc press settling, the switches reported, and the runs
without a load the former kernels' to round-off (bit for bit before the linkage terms'
closed-form loop inverse).

``data/dc_ac_noload_2f95340.npz`` holds the dc and ac runs of the bundled press'
``dwell_press`` without its load at 72 points (2 cycles, 72 samples; the ac run with the
1FK7105 cascade and the example induction motor on the mains) made by the kernels of
commit 2f95340, before the location: the samples ``q1, q2, q1', q2'``, both torques and
the energy balance's terms.  Without a load the loops take the former plain RK4 step, so
the comparison is exact (x86-64, as ``data/adaptive_640dcff.npz``).
``data/differential_dc_2f95340.npz`` likewise holds the differential machine's dc runs
(its loop is now the dc kernel's on the differential's compiled terms: equal to round-off).
"""

import dataclasses
import platform
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import parse_two_input
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.io import read_bundled_toml
from hymac.simulation import two_input_ac_kernel as AK
from hymac.simulation import two_input_dc_kernel as K
from hymac.simulation.two_input_ac import ac_setup, simulate_two_input_ac
from hymac.simulation.two_input_dc import dc_setup, simulate_two_input_dc
from hymac.simulation.two_input_kernel import EVENT_KINDS
from hymac.simulation.two_input_switching import guard_at, region_start, region_switch

GOLDEN = Path(__file__).resolve().parent / "data" / "dc_ac_noload_2f95340.npz"
#: The differential machine's dc runs of commit 2f95340 (the rig's rr and rdr, 90 points,
#: 2 cycles, 90 samples: the samples, both torques, the energy balance's terms).
GOLDEN_DIFFERENTIAL = Path(__file__).resolve().parent / "data" / "differential_dc_2f95340.npz"
PRESS_SERVO = "Siemens 1FK7105-2AC7"
INDUCTION = "EX-IM 1.5 kW 4p (example)"
#: RK4's order on the closed loop is 3 at most (the cam's cubic splines: the command's
#: slope enters the amplifier's law, its second derivative jumps at each knot; as
#: test_load_switches.ORDER); asked for in the bounds below.
ORDER = 2.5


@pytest.fixture(scope="module")
def mach():
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    return parse_two_input(data)


def _analysis(mach, name, points):
    return analyse_two_input(mach, [name], points).motions[name]


def _extended(mach, name):
    """The drawing's 8 kN load on 60 ... 110 mm: the ram, which the dc drives carry past
    the table's end at 100 mm, comes to rest inside it at the bottom dwell (sticks)."""
    spec = mach.motions[name]
    return dataclasses.replace(spec, load=dataclasses.replace(spec.load, position=(0.06, 0.11)))


def _reference(setup, t_eval, tol=1e-12):
    """DOP853 (scipy, rtol = atol = ``tol``) on the dc kernel's right-hand side of the
    load's current region, stopped by an event at the region's guard, switched by the same
    rules and restarted: the located run's equations, integrated by another method that
    steps onto every switch.  Returns the states at ``t_eval`` and ``(t, kind, side)`` of
    the switches."""
    prm, breaks, cc, fc, lpos, lforce, stroke = setup.args()
    p, drive = setup.p, (breaks, cc, fc)
    y, reg, dy = setup.y0.copy(), np.zeros(2), np.empty(setup.y0.size)
    u, v, feq, *_ = K._load_state(y, p, prm)
    region_start(u, v, feq, reg, lpos, lforce, stroke)

    def rhs(t, z):
        K.dc_rhs_region(z, dy, p, prm, breaks, cc, fc, lpos, lforce, stroke, reg)
        return dy.copy()

    def guard(t, z):
        return guard_at(z, p, prm, drive, lpos, lforce, stroke, reg)[0]

    guard.terminal, guard.direction = True, -1
    t, t_end = 0.0, setup.cycles * setup.base.period
    out, switches = np.full((len(t_eval), y.size), np.nan), []
    while t < t_end:
        sol = solve_ivp(rhs, (t, t_end), y, method="DOP853", rtol=tol, atol=tol,
                        events=guard, dense_output=True)
        assert sol.status >= 0, sol.message
        sel = (t_eval >= t) & (t_eval <= sol.t[-1])
        if sel.any():
            out[sel] = sol.sol(t_eval[sel]).T
        t = sol.t[-1]
        if sol.status == 1:
            y = sol.y_events[0][0].copy()
            kind = guard_at(y, p, prm, drive, lpos, lforce, stroke, reg)[1]
            u, v, feq, m, u1, u2, a11, a12, a22 = K._load_state(y, p, prm)
            y[2], y[3], _ = region_switch(kind, u, v, feq, m, u1, u2, a11, a12, a22, y[2],
                                          y[3], reg, lpos, lforce, stroke)
            switches.append((t, int(kind), float(reg[0])))
    return out, switches


_SIDES = {1.0: "down", -1.0: "up", 0.0: "stick"}


@pytest.mark.parametrize("law", ["phase", "state"])
@pytest.mark.parametrize("case", ["dwell_press", "drawing_extended"])
def test_the_located_dc_run_is_dop853_stepping_onto_the_switches(mach, case, law):
    # dwell_press (180 points): in at 95 mm, the ram comes to rest at 98.78 mm held by the
    # part (speed zero -> stick), lifts off (F-), leaves the table; the drawing with its
    # table to 110 mm: two sticks at the bottom dwell.  RK4 at h/2 is within
    # |q(h) - q(h/2)| / (2^ORDER - 1) of the exact solution (order >= ORDER; measured on
    # dwell_press 8.1e-11 rad against a bound of 3.4e-10), plus its rounding (at most
    # N u max|q| over its N steps, u = 2^-53: 9e-12 rad); the reference DOP853 at
    # tol = 1e-13 is within 2 |ref(1e-12) - ref(1e-13)| / 9 of it (its global error
    # proportional to tol, with a factor 2).  The reference's error is measured, not
    # assumed: on drawing_extended its stick ends as F_eq creeps up to F- = 0, a crossing
    # so shallow that the event's instant moves by the dense output's error over the
    # guard's slope -- at 1e-12 it was 5e-14 s off with one rounding of the terms and
    # 3.6e-11 s (5.1e-11 rad) off with another, the RK4 runs equal to 1e-13 s in both
    # and within 4.7e-13 rad of DOP853 at 1e-13.  The same switches, at the same instants
    # to the same bound on their times (plus 1e-10 s; measured 2.5e-11 s on dwell_press,
    # 1.5e-9 s on the drawing).
    # The sticks are the phase law's (load_feedforward="phase", the load's torque at the
    # designed phase drives the ram on); with the load at the state the dwell_press' ram
    # does not come to rest on the part (no stick), and the same location holds.
    name = "dwell_press" if case == "dwell_press" else "drawing"
    a = _analysis(mach, name, 180)
    spec = mach.motions[name] if case == "dwell_press" else _extended(mach, name)
    kw = dict(cycles=1, samples=360, spec=spec, load_feedforward=law)
    r1 = simulate_two_input_dc(mach, a, steps=5760, energy_bound=False, **kw)
    r2 = simulate_two_input_dc(mach, a, steps=11520, energy_bound=False, **kw)
    assert np.array_equal(r1.t, r2.t)
    setup = dc_setup(mach, a, steps=5760, **kw)
    ref, switches = _reference(setup, r2.t, tol=1e-13)
    coarse, _ = _reference(setup, r2.t, tol=1e-12)
    for j, q, q_h in ((1, r2.q2, r1.q2), (0, r2.q1, r1.q1)):
        own = 2.0 * np.max(np.abs(coarse[:, j] - ref[:, j])) / 9.0
        rounding = 11520 * 2.0 ** -53 * np.max(np.abs(q))
        bound = np.max(np.abs(q_h - q)) / (2.0 ** ORDER - 1.0) + rounding + own
        assert np.max(np.abs(q - ref[:, j])) <= bound
    ev = r2.load_switches.events
    assert [(e["kind"], e["side"]) for e in ev] == [(EVENT_KINDS[k], _SIDES[s])
                                                     for _, k, s in switches]
    t1 = np.array([e["time_s"] for e in r1.load_switches.events])
    t2 = np.array([e["time_s"] for e in ev])
    bound_t = np.max(np.abs(t1 - t2)) / (2.0 ** ORDER - 1.0) + 1e-10
    assert np.max(np.abs(t2 - [t for t, _, _ in switches])) <= bound_t
    if law == "phase":
        assert len(r2.load_switches.sticks) == (1 if case == "dwell_press" else 2)
    assert r2.load_switches.unlocated_steps == 0


def test_the_stick_holds_the_ram_in_the_dc_run(mach):
    # inside each stick the output moves by round-off only (projected onto u' = 0 as it
    # begins, held by the stick force), and the holding force lies inside the part's
    # [F+, F-] = [-8 kN, 0]; the phase law's two sticks (with the load at the state the
    # ram rests on the part once)
    a = _analysis(mach, "drawing", 180)
    r = simulate_two_input_dc(mach, a, cycles=1, samples=5760, steps=5760,
                              spec=_extended(mach, "drawing"), energy_bound=False,
                              load_feedforward="phase")
    sticks = r.load_switches.sticks
    assert len(sticks) == 2
    for k in sticks:
        assert -8000.0 < k["entry_force_N"] < 0.0
        inside = (r.t - r.t[0] > k["start_s"] + 1e-9) & (r.t - r.t[0] < k["end_s"])
        assert inside.sum() >= 5
        assert np.ptp(r.u[inside]) <= 1e-10


def test_the_dc_energy_balance_converges_at_rk4_order_with_the_load(mach):
    # unlocated, the residual fell 4.1-6.4x a halving (the load's steps inside RK4 steps;
    # dwell_press -6.0e-4, -9.5e-5, -2.1e-5 J at 5760, 11520, 23040 steps) and the load's
    # work wandered (90.058, 90.100, 89.952 J); located it falls 16.8-17.9x (-2.8e-4,
    # -1.6e-5, -9.3e-7 J): asked >= 2^3.5 = 11.3 each halving.  The ram passes the whole
    # table once on the rise, so the load's work is the table's integral of f du: 20 kN x
    # 4 mm + 10 kN x 1 mm = 90 J (dwell_press), 8 kN x 40 mm = 320 J (drawing), to the
    # integration's error (the same halving bound) and round-off.
    for name, work in (("dwell_press", 90.0), ("drawing", 320.0)):
        a = _analysis(mach, name, 360)
        res, w = [], []
        for n in (5760, 11520, 23040):
            e = simulate_two_input_dc(mach, a, cycles=2, samples=360, steps=n,
                                      energy_bound=False).energy
            res.append(e["closure_J"])
            w.append(e["load_work_J"])
        assert abs(res[0] / res[1]) >= 2 ** 3.5 and abs(res[1] / res[2]) >= 2 ** 3.5, res
        assert abs(w[2] - work) <= abs(w[1] - w[2]) / (2 ** ORDER - 1) + 1e-9 * work, w


def test_the_dc_press_settles(mach):
    # the output error of the last of c cycles, e_c, at h and h/2 (5760 and 11520 steps
    # a cycle, the same sample instants): unlocated it wandered 3.90 ... 4.28 mm over
    # cycles 2 ... 8 and by up to 0.38 mm between the two steps; located the two steps agree
    # to delta_c <= 1e-8 m (measured 3e-9 m) and the change e_c - e_(c-1) contracts by
    # ~0.3 a cycle (the flywheel's transient: 0.333, 0.098, 0.030, 0.0085, 0.0024 mm), asked
    # <= 0.5 of the one before plus the step-halving errors of the three cycles involved.
    # From cycle 4 on it is inside the settling check's 1 % limit (0.040 mm).
    a = _analysis(mach, "dwell_press", 360)
    e = {}
    for n in (5760, 11520):
        e[n] = np.array([simulate_two_input_dc(mach, a, cycles=c, samples=360, steps=n,
                                               energy_bound=False).tracking_error
                         for c in range(1, 7)])
    delta = np.abs(e[5760] - e[11520])
    assert np.all(delta <= 1e-8), delta
    change = np.abs(np.diff(e[11520]))
    for c in range(1, len(change)):
        assert change[c] <= 0.5 * change[c - 1] + 2 * (delta[c - 1] + delta[c] + delta[c + 1])
    assert change[2] <= 0.01 * e[11520][3]            # cycle 4 against 3


@pytest.mark.parametrize("name", ["dwell_press", "drawing"])
def test_the_ac_energy_balance_converges_at_rk4_order_with_the_load(mach, name):
    # the cascade holds its voltages over a control sample, RK4 takes `substeps` steps in
    # it: unlocated the residual fell 4.0x (dwell_press) and 1.9x (drawing) a halving,
    # located 14.9x and 15.5x from 2 to 4 sub-steps (asked 2^3.5); the drawing's ram is
    # held at the bottom dwell (sticks, reported), and no step ran unlocated
    a = _analysis(mach, name, 90)
    res = []
    for sub in (2, 4):
        r = simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                                  ConstantDrive("induction", "mains", INDUCTION), cycles=2,
                                  samples=90, substeps=sub, energy_bound=False)
        res.append(r.energy["closure_J"])
        sw = r.load_switches
        assert sw is not None and sw.total > 0 and sw.unlocated_steps == 0
        assert sw.to_dict()["located"] is True
    assert abs(res[0] / res[1]) >= 2 ** 3.5, res
    if name == "drawing":
        assert len(sw.sticks) >= 2
        assert all(-8000.0 < k["entry_force_N"] < 0.0 for k in sw.sticks)


def test_the_region_right_hand_sides_are_the_plain_ones_inside_a_region(mach):
    # off the switches the load of a region is the plain switched load, so the located
    # loops integrate the same equations (the plain dc right-hand side is held to an
    # independent numpy one by test_simulation_dc)
    a = _analysis(mach, "drawing", 90)
    st = dc_setup(mach, a, cycles=1, samples=90)
    prm, breaks, cc, fc, lpos, lforce, stroke = st.args()
    r = simulate_two_input_dc(mach, a, cycles=1, samples=90, energy_bound=False)
    rows = np.column_stack([r.q1, r.q2, r.w1, r.w2, r.electrical["current1"],
                            r.electrical["current2"], np.zeros((len(r.q1), 6))])
    loaded = 0
    for y in rows:
        u, v, feq, *_ = K._load_state(y, st.p, prm)
        if abs(v) < 1e-6:
            continue
        reg = np.zeros(2)
        region_start(u, v, feq, reg, lpos, lforce, stroke)
        d1, d2 = np.empty(12), np.empty(12)
        K.dc_rhs(y, d1, st.p, prm, breaks, cc, fc, lpos, lforce, stroke)
        K.dc_rhs_region(y, d2, st.p, prm, breaks, cc, fc, lpos, lforce, stroke, reg)
        assert np.allclose(d1, d2, rtol=1e-12, atol=1e-9)
        loaded += d1[10] != 0.0
    assert loaded >= 5
    ast = ac_setup(mach, a, ServoDrive("cascade", PRESS_SERVO),
                   ConstantDrive("induction", "mains", INDUCTION), cycles=1, samples=90)
    prm, breaks, cc, cmd2, fc, lpos, lforce, stroke = ast.args()
    y = ast.y0.copy()
    y[2] = 1.5 * y[2] + 0.5                # a state that moves the ram
    u, v, feq, *_ = AK._load_state(y, ast.p, prm, 12.0, -3.0)
    assert v != 0.0
    reg = np.zeros(2)
    region_start(u, v, feq, reg, lpos, lforce, stroke)
    d1, d2 = np.empty(AK.N_AC_STATE), np.empty(AK.N_AC_STATE)
    AK.ac_rhs(y, d1, ast.p, prm, 12.0, -3.0, lpos, lforce, stroke)
    AK.ac_rhs_region(y, d2, ast.p, prm, 12.0, -3.0, lpos, lforce, stroke, reg)
    assert np.allclose(d1, d2, rtol=1e-12, atol=1e-9)


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"),
                    reason="the golden runs were made on x86-64")
def test_without_a_load_the_runs_are_the_former_kernels_to_round_off(mach):
    g = np.load(GOLDEN)
    a = _analysis(mach, "dwell_press", 72)
    spec = dataclasses.replace(mach.motions["dwell_press"], load=None)
    # the analysis holds the load, the plant not: the golden runs fed the analysis' torque
    # with its load forward by phase (the dc loop's default is now the state law, whose
    # load-free spline leaves the designed load out: test_dc_ac_load_feedforward)
    d = simulate_two_input_dc(mach, a, cycles=2, samples=72, spec=spec, load_feedforward="phase")
    ac = simulate_two_input_ac(mach, a, ServoDrive("cascade", PRESS_SERVO),
                               ConstantDrive("induction", "mains", INDUCTION), cycles=2,
                               samples=72, spec=spec)
    # Bit for bit until the linkage terms' loop inverse came from its closed-form
    # determinant (compiled.planar_terms_acc: -2 sigma root / disc instead of 1 / the
    # product form; the same value, rounded differently): a few ulps a right-hand side,
    # carried at most linearly by the stable loop, so within 4 stages x the run's steps
    # x 2.2e-16 of each quantity's size (dc 5,520 steps: 4.9e-12; ac 38,400: 3.4e-11;
    # measured <= 1.5e-15), the energies within the same fraction of the electrical
    # input, the largest of their parts (measured <= 7.8e-13 J against 901 J)
    for tag, r in (("dc", d), ("ac", ac)):
        assert r.load_switches is None
        bound = 4 * r.steps * 2.2e-16
        for f in ("q1", "q2", "w1", "w2", "servo_torque", "motor_torque"):
            old = g[f"{tag}_{f}"]
            assert np.max(np.abs(np.asarray(getattr(r, f)) - old)) <= bound * max(
                1.0, np.max(np.abs(old))), (tag, f)
        scale = abs(float(g[f"{tag}_electrical_J"]))
        for k in ("electrical_J", "load_work_J", "kinetic_change_J", "closure_J",
                  "closure_bound_J"):
            assert abs(r.energy[k] - float(g[f"{tag}_{k}"])) <= bound * scale, (tag, k)


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"),
                    reason="the golden runs were made on x86-64")
def test_the_differential_dc_loop_is_the_former_to_round_off():
    # the differential now runs the dc kernel itself (run_dc_loop on the differential branch
    # of compiled.direct_terms_acc, the slider-crank's closed forms under the terms'
    # fast-math flags) instead of its own loop on the slider-crank's inertia kernel: the
    # same equations, operations in another order, so the rig's rr and rdr runs (90 points,
    # 2 cycles) are commit 2f95340's to round-off.  Measured: <= 4.2e-15 on every field
    # (<= 20 ulps of its scale), <= 3e-14 J on the energy terms; bound 1e-12 of each
    # field's scale (the damped loop does not amplify a few ulps a step ~100-fold in two
    # cycles) and 1e-12 of the electrical energy for the balance's terms
    from hymac.config import load_rig
    from hymac.linkage.two_input.differential import differential_machine
    from hymac.simulation.two_input_dc_differential import simulate_differential_dc
    g = np.load(GOLDEN_DIFFERENTIAL)
    mach = differential_machine(load_rig())
    for name, a in analyse_two_input(mach, ["rr", "rdr"], 90).motions.items():
        r = simulate_differential_dc(mach, a, cycles=2, samples=90)
        for f in ("q1", "q2", "w1", "w2", "servo_torque", "motor_torque"):
            ref = g[f"{name}_{f}"]
            np.testing.assert_allclose(np.asarray(getattr(r, f)), ref, rtol=0,
                                       atol=1e-12 * np.max(np.abs(ref)))
        scale = abs(float(g[f"{name}_E_electrical_J"]))
        for k, v in r.energy.items():
            if isinstance(v, float):
                assert abs(v - float(g[f"{name}_E_{k}"])) <= 1e-12 * scale, (name, k)


def test_the_last_cycle_s_switches_are_kept_however_many_came_before(mach):
    # the ac press dithers across the speed's zero at its dwell (~235 switches a cycle):
    # with a ring of 300 rows, 4 cycles (~1000 switches) keep the last cycle's, ordered,
    # as the run's own record with room for all
    from hymac.simulation import two_input_ac as AC
    a = _analysis(mach, "dwell_press", 90)
    drives = (ServoDrive("cascade", PRESS_SERVO), ConstantDrive("induction", "mains", INDUCTION))
    full = simulate_two_input_ac(mach, a, *drives, cycles=4, samples=90, energy_bound=False)
    old = AC.MAX_EVENTS
    try:
        AC.MAX_EVENTS = 300
        ring = simulate_two_input_ac(mach, a, *drives, cycles=4, samples=90, energy_bound=False)
    finally:
        AC.MAX_EVENTS = old
    assert ring.load_switches.total == full.load_switches.total > 4 * 200
    assert 200 < len(full.load_switches.events) < 300
    assert ring.load_switches.events == full.load_switches.events
