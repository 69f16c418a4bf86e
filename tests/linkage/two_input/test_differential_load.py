"""A process load on the differential machine's slider (the thesis rig's slider-crank
behind its differential): the two-input dc loop takes it
(:mod:`hymac.simulation.two_input_dc_differential`, the dc kernel on the differential's
compiled terms, the load's switches located), and the ideal run is the compiled
torque-source kernel, equal to the Python loop.

The thesis models no process load (its chapter 4 model has none; its recommendations, 9.3,
name "external forces on the slider" as further work); the loads here are of the rig's
size: 100 N over 40 ... 100 mm of the rise (up to 6.3 N m on the crank; the servo's RMS
torque 2.0 N m within its 3.2 N m continuous rating, its peak 5.75 N m), once with steps
at both ends (the switches the location is for) and
once with ramps (a continuous force).
"""

import dataclasses

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config import load_rig
from hymac.linkage.two_input.differential import differential_machine
from hymac.motion.spec import ProcessLoad
from hymac.simulation import two_input_dc_kernel as K
from hymac.simulation.cases import process_load_profile
from hymac.simulation.two_input import loop_setup, simulate_two_input
from hymac.simulation.two_input_dc_differential import (differential_dc_setup,
                                                        simulate_differential_dc)
from tests.linkage.two_input.helpers import dc_differential_against_simulate

#: The loads (positions [m], forces [N]) and their work over one rise, the table's area
#: (the force is linear between the positions: the trapezoid rule is exact). [J]
LOADS = {"steps": (ProcessLoad((0.04, 0.10), (100.0, 100.0), "rise"), 6.0),
         "ramps": (ProcessLoad((0.04, 0.05, 0.09, 0.10), (0.0, 100.0, 100.0, 0.0), "rise"),
                   5.0)}
#: RK4's order on the closed loop is 3 at most (the cam's cubic splines:
#: test_dc_ac_load_switches.ORDER); asked for below.
ORDER = 2.5


def _with_load(rig, name, load):
    spec = dataclasses.replace(rig.motions[name], load=load)
    return dataclasses.replace(rig, motions={**rig.motions, name: spec})


@pytest.fixture(scope="module")
def rig():
    return load_rig()


@pytest.fixture(scope="module")
def loaded(rig):
    """``{kind: (rig, machine, analysis)}``: the rig's rr with each load."""
    out = {}
    for kind, (load, _) in LOADS.items():
        r = _with_load(rig, "rr", load)
        m = differential_machine(r, motions=["rr"])
        out[kind] = (r, m, analyse_two_input(m, ["rr"], 180).motions["rr"])
    return out


@pytest.mark.parametrize("kind", list(LOADS))
def test_the_load_work_is_the_table_s_and_the_balance_closes_at_rk4_order(loaded, kind):
    _, mach, a = loaded[kind]
    runs = [simulate_differential_dc(mach, a, cycles=3, samples=180, steps=n)
            for n in (3600, 7200)]
    for r in runs:
        e = r.energy
        # the slider rises once over the whole table a cycle: W = integral F du, the
        # table's area, to the integration error of the quadrature (measured <= 1.4e-12 J)
        assert e["load_work_J"] == pytest.approx(LOADS[kind][1], abs=1e-9)
        assert abs(e["closure_J"]) <= e["closure_bound_J"]
        assert e["closure_bound_J"] < 1e-6 * e["electrical_J"]
        # four located switches a cycle (both table ends, up and down), no stick
        assert r.load_switches is not None and r.load_switches.sticks == ()
        assert r.load_switches.unlocated_steps == 0
    c0, c1 = (abs(r.energy["closure_J"]) for r in runs)
    # the residual falls at RK4's order with the switches located (measured 15.8 with the
    # steps: an unlocated switch costs the order) -- down to the round-off of the energy
    # sums: each of the 3 x 7200 steps adds terms of up to the electrical energy, rounded
    # to eps each (the ramps' state-law run, its switch steps sub-stepped since acff,
    # closes to 1.8e-12 J at 3600 steps, at that floor, where no order can show)
    floor = 3 * 7200 * np.finfo(float).eps * runs[0].energy["electrical_J"]
    if c0 > 100.0 * floor:
        assert c0 / c1 >= 2 ** ORDER, (c0, c1)
    else:
        assert c1 <= 100.0 * floor, (c0, c1, floor)
    # and the load did act: the servo carries more than without it
    bare = simulate_differential_dc(differential_machine(load_rig(), motions=["rr"]),
                                    analyse_two_input(differential_machine(load_rig(),
                                                                           motions=["rr"]),
                                                      ["rr"], 180).motions["rr"],
                                    cycles=3, samples=180, steps=3600, energy_bound=False)
    assert np.max(np.abs(runs[0].servo_torque)) > np.max(np.abs(bare.servo_torque)) + 1.0


def _table_as_load(rig, load):
    """``(ProcessLoad, table work [J])``: the crank torque table ``hymac simulate`` makes of
    ``load`` (:func:`~hymac.simulation.cases.process_load_profile`, 1440 intervals) as the
    force by position it applies, ``F_k = -tau_k / x'(theta_k)`` at the nodes of the rise
    that it loads (and their zero neighbours): the load both models then hold, up to
    linear interpolation in ``theta`` there against in ``x`` here (second order in the
    4.4 mrad interval)."""
    prof = process_load_profile(rig.linkage, load)
    th = np.linspace(0.0, 2.0 * np.pi, len(prof.torque))
    x, dx = np.asarray(rig.linkage.position(th)), np.asarray(rig.linkage.ratio(th))
    nz = np.nonzero(prof.torque)[0]
    k = slice(nz[0] - 1, nz[-1] + 2)
    assert np.all(dx[k] > 0.0)                   # on the rise: x increases with theta
    force = np.maximum(-prof.torque[k] / dx[k], 0.0)
    return ProcessLoad(tuple(x[k]), tuple(force), "rise"), float(-np.trapezoid(prof.torque, th))


@pytest.mark.parametrize("kind", list(LOADS))
def test_agrees_with_hymac_simulate_where_the_models_are_the_same(rig, kind):
    """``hymac simulate`` (the slider-crank engine, the thesis' path) runs the same rig with
    the same load as a crank torque table, ``F(x(theta), x'(theta)) x'(theta)`` on 1440
    intervals, linear between them: a step of the force is spread over one interval, and
    the table's work is not the load's (``steps``: 6.00208 J against 6 J, +2.1 mJ, two
    half-intervals' worth).  The two-input loop given the table's own force by position
    (:func:`_table_as_load`) holds the same load; then the two runs agree within the bound
    of the load-free comparison (test_simulation_dc_differential: twice the command's
    interpolation difference plus twice hymac simulate's Richardson estimate of its RK4
    error, which grows with the load: its steps cross the table's kinks unlocated).
    Measured on the servo's crank share: 3.3e-6 rad (steps) and 9.2e-8 rad (ramps) against
    bounds of 7.3e-6 and 2.5e-7 rad; the servo current within 0.95 and 1.5 times hymac
    simulate's estimate.  With the load's exact force instead, 9.8e-5 and 5.3e-7 rad: the
    table's interpolation (at 5760 intervals 5.6e-6 and 5.4e-8 rad)."""
    load, work = LOADS[kind]
    held, table_work = _table_as_load(rig, load)
    # the table's work differs from the load's by at most half an interval's worth at each
    # end of the table and its interpolation error inside (F x' varies slowly there)
    fmax, dth = max(load.force), 2 * np.pi / 1440
    xmax = float(np.max(rig.linkage.ratio(np.linspace(0.0, np.pi, 2001))))
    assert abs(table_work - work) <= 2 * 0.5 * fmax * xmax * dth
    r_sim = _with_load(rig, "rr", load)
    r_two = _with_load(rig, "rr", held)
    mach = differential_machine(r_two, motions=["rr"])
    a = analyse_two_input(mach, ["rr"], 180).motions["rr"]
    # the two-input dc run and hymac simulate's of the same rig, command and start (as
    # test_simulation_dc_differential's comparison), the load as hymac simulate applies it
    # (process_load_profile on its 1440 intervals)
    both = dc_differential_against_simulate(r_sim, mach, a, "rr", 20, with_load=True)
    two, est = both.two, both.est
    n1, n2 = two.reductions
    bound = 2 * both.c_mis + 2 * est["theta2"] / n2
    assert both.dq2.max() <= bound, (both.dq2.max(), bound)
    di2 = np.max(np.abs(both.last[:, 5] - two.electrical["current2"]))
    assert di2 <= 10 * est["current2"], (di2, est["current2"])
    # the two-input run's load work is its table's area (the table's force, held)
    assert two.energy["load_work_J"] == pytest.approx(np.trapezoid(held.force, held.position),
                                                      abs=1e-9)
    assert two.energy["load_work_J"] == pytest.approx(table_work, abs=1e-4)


def test_designed_drives_feed_the_load_forward_at_the_state_by_default(rig):
    # a motion without [gains.rr] runs the designed drives, which feed forward: the load
    # by the state's region (the dc default) follows the design closer than by phase
    # (measured 6.95e-5 against 1.34e-4 m); both balances close, the work is the table's
    bare = _with_load(dataclasses.replace(rig, gains={}), "rr", LOADS["steps"][0])
    mach = differential_machine(bare, motions=["rr"])
    a = analyse_two_input(mach, ["rr"], 180).motions["rr"]
    assert differential_dc_setup(mach, a).p[K.LFF] == 1.0
    assert differential_dc_setup(mach, a, load_feedforward="phase").p[K.LFF] == 0.0
    runs = {law: simulate_differential_dc(mach, a, cycles=3, samples=180,
                                          load_feedforward=law) for law in ("state", "phase")}
    for r in runs.values():
        assert r.drives["feed_forward"] and "designed" in r.drives["law"]
        assert abs(r.energy["closure_J"]) <= r.energy["closure_bound_J"]
        assert r.energy["load_work_J"] == pytest.approx(6.0, abs=1e-9)
    assert runs["state"].tracking_error < 0.7 * runs["phase"].tracking_error


# ------------------------------------------------------------------ (b) the ideal run compiled
@pytest.mark.parametrize("name", ["rr", "rdr"])
def test_the_ideal_differential_run_is_the_compiled_kernel_equal_to_the_python_loop(rig, name):
    """The torque-source loop of the differential machine runs the compiled kernel
    (:func:`hymac.simulation.two_input_kernel.run_loop` on the differential branch of the
    compiled terms; before, the Python loop on the linkage's numpy methods).  Against the
    Python loop on the same compiled terms (``engine="python"``): the same operations, so
    equal to round-off (measured: bit for bit); against the numpy methods, within 1e-12 of
    each figure's scale (measured <= 5.3e-15 rad/s).  Without a load: with one the compiled
    loop locates the switches, the Python loop does not (test_load_switches)."""
    mach = differential_machine(rig, motions=[name])
    a = analyse_two_input(mach, [name], 180).motions[name]
    assert loop_setup(mach, a).compiled[0][0] == 2.0
    kw = dict(cycles=2, samples=90, steps=720)
    c = simulate_two_input(mach, a, **kw)
    for engine in ("python", "numpy"):
        p = simulate_two_input(mach, a, engine=engine, **kw)
        for f in ("q1", "q2", "w1", "w2", "u", "servo_torque", "motor_torque"):
            x, y = np.asarray(getattr(c, f)), np.asarray(getattr(p, f))
            assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(y)), (engine, f)


def test_the_ideal_differential_run_takes_a_process_load_compiled(loaded):
    # the located switches as the planar machines' (four a cycle, no stick), and RK4's
    # order kept: against 11520 steps a cycle, 7.1e-9 rad at 720 and 1.9e-10 at 2880
    # (x36); the Python loop's unlocated run at 720 steps errs 6.4e-5 rad (first order at
    # the load's two steps), the same motion to that
    _, mach, a = loaded["steps"]
    kw = dict(cycles=2, samples=90)
    runs = {n: simulate_two_input(mach, a, steps=n, **kw) for n in (720, 2880, 11520)}
    r = runs[720]
    assert r.load_switches is not None and len(r.load_switches.events) == 4
    assert r.load_switches.sticks == () and r.load_switches.unlocated_steps == 0
    e720, e2880 = (np.max(np.abs(runs[n].q2 - runs[11520].q2)) for n in (720, 2880))
    assert e720 / e2880 >= 2 ** ORDER, (e720, e2880)
    slow = simulate_two_input(mach, a, steps=720, engine="python", **kw)
    e_slow = np.max(np.abs(slow.q2 - runs[11520].q2))
    assert 100 * e720 < e_slow < 1e-3, (e720, e_slow)


def test_a_four_bar_rig_keeps_its_own_kernel_and_refuses_a_load():
    # a rig's [four_bar] crank-rocker behind the differential has no branch in the compiled
    # two-input terms: its dc run stays on the linkage's own kernel
    # (two_input_dc_differential_linkage), the figures of the base commit 0ae0f05 to the
    # last digit (the same code), and a process load is refused naming the field
    from pathlib import Path

    from hymac.config_two_input import load_two_input
    from hymac.errors import InputError
    from hymac.simulation.two_input_dc_differential_linkage import LinkageDCSetup

    toml = Path(__file__).resolve().parents[3] / "examples" / "studies" / "four-bar-rig.toml"
    mach = load_two_input(toml)
    a = analyse_two_input(mach, ["swing"], 90).motions["swing"]
    assert isinstance(differential_dc_setup(mach, a), LinkageDCSetup)
    r = simulate_differential_dc(mach, a, cycles=2, samples=90)
    for got, want in ((r.tracking_error, 0.003915143285211697),
                      (float(np.max(np.abs(r.servo_torque))), 0.4067707300336784),
                      (r.energy["electrical_J"], 0.07033341007290186)):
        assert got == pytest.approx(want, rel=1e-13)
    assert abs(r.energy["closure_J"]) <= r.energy["closure_bound_J"]
    spec = dataclasses.replace(mach.motions["swing"], load=LOADS["ramps"][0])
    loaded = dataclasses.replace(mach, motions={**mach.motions, "swing": spec})
    with pytest.raises(InputError, match=r"motions\.swing\.load.*slider-crank only"):
        simulate_differential_dc(loaded, a, cycles=1, samples=90)


@pytest.mark.parametrize("integrator", ["dopri5", "dop853"])
def test_the_adaptive_kernels_run_the_differential_with_its_load(loaded, integrator):
    # with the compiled form the adaptive kernels take the differential too, the load's
    # switches stepped onto: at tolerance 1e-10 within 1e-9 rad of RK4 at 11520 steps a
    # cycle (whose own error is ~1e-12 rad by the x36 a quartering above; measured
    # 4.9e-11 and 5.2e-12 rad)
    _, mach, a = loaded["steps"]
    kw = dict(cycles=2, samples=90)
    ref = simulate_two_input(mach, a, steps=11520, **kw)
    s = simulate_two_input(mach, a, steps=720, integrator=integrator, tolerance=1e-10, **kw)
    assert s.warnings == () and len(s.load_switches.events) == 4
    assert np.max(np.abs(s.q2 - ref.q2)) < 1e-9
