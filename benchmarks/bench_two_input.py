"""Benchmark of the two-input machine (issue 14, items 5 and 6), peers in the same run.

Case: the bundled seven-link press (``dwell_press``, 600 ms, the servo command and feed-
forward from the inverse analysis at 360 points a cycle), two cycles from the designed
state, the slider-crank benchmark's size (``bench_simulation.py``: two cycles, 3,600 RK4
steps, i.e. 1,800 a cycle).  Accuracy is the largest error of the servo angle q2 [rad]
and speed q2' [rad/s] at the 360 samples of the second cycle against scipy's DOP853 at
rtol = atol = 1e-12.  The process load is left out of the timed comparison (scipy's
peer does not locate its switches; the compiled loops locate them,
:mod:`hymac.simulation.two_input_load`): the compiled RK4 loop, dop853 and dopri5 with the
load are timed for information.  The servo's feed-forward is the default law
(``load_feedforward="state"``): without the load in the plant, the load-free inverse
dynamics.  Before that law became the default (the merge of loadff, a6a0cb3) the rows fed
forward the analysis' servo torque by phase, the designed load's torque included, into a
plant without the load -- a torque the plant did not have, stepping at the load's edges:
the peer needed 5,324-5,354 evaluations there against 4,292 now (measured on the same code
with ``load_feedforward="phase"``: 5,354), so rows before and after that merge are not
comparable evaluation for evaluation.

Rows:
1. hymac, compiled loop (:mod:`hymac.simulation.two_input_kernel`), one run of 3,600
   steps: the public ``simulate_two_input`` call (set-up, splines, torques and output
   included) and the kernel alone.  Target of the slider-crank: ~1.3 ms a run.
   The same with the tabulated linkage terms (``kernel_table=1440``,
   :mod:`hymac.simulation.two_input_table`), its measured table error and its largest
   difference from the exact run.
2. The Python RK4 loop on the compiled linkage terms (``engine="python"``, the reference),
   same steps, and the largest difference of the two runs (round-off).
3. Peer: ``scipy.integrate.solve_ivp`` RK45 rtol = atol = 1e-8 on the same right-hand side
   (:func:`hymac.simulation.two_input.loop_rhs`: the compiled linkage terms, scipy's
   splines).  Target: hymac >= 500x faster at equal accuracy -- the coarsest step count a
   cycle (multiples of 360, so that the samples fall on the same instants) whose q2 and
   q2' errors are both no larger than the peer's.
4. hymac, ``integrator="dop853"`` (:mod:`hymac.simulation.two_input_dop853`: Dormand and
   Prince's 8th order with step control, compiled, its steps ending on the cam's knots,
   the samples from its dense output; the same sample instants): the public call at the
   default tolerance 1e-9 (time, evaluations, errors), and the equal-accuracy ratio
   against the peer -- the loosest tolerance of ``TOL_LIST`` whose q2 and q2' errors are
   both no larger than the peer's -- on the exact and on the tabulated terms; with the
   process load, for information (time, evaluations -- the stages and the evaluations of
   the load's guards in the event hooks, as RK4 counts them -- floor steps).  The reference's own
   error is indicated by its difference from this integrator at 1e-12.
5. hymac, ``integrator="dopri5"`` (:mod:`hymac.simulation.two_input_dopri5`: Dormand and
   Prince's 5(4) pair, the same control, knots and samples, 6 evaluations a step, the dense
   output free): the equal-accuracy ratio as in row 4, exact and tabulated terms, and its
   two factors: how many fewer evaluations than the peer, and how much cheaper one is (the
   run's time over its evaluations, fixed costs included).
6. Design study (``studies.two_input_design.design_row``, 120 points, the press): one
   design with the compiled servo continuation (:mod:`hymac.linkage.two_input.inverse_kernel`)
   against the Python continuation (``method="python"``), the same design twice.

CPU time of this thread (``time.thread_time``: a shared machine), best of several runs
after one warm-up (numba's compilation, cached on disk afterwards).
Run: ``.venv/bin/python benchmarks/bench_two_input.py`` (< 60 s).
"""

from __future__ import annotations

import dataclasses
import os
import time

import numpy as np
from scipy.integrate import solve_ivp

from _timing import best_of
from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import parse_two_input
from hymac.io import read_bundled_toml
from hymac.linkage.two_input.base import PlanarTwoInput
from hymac.linkage.two_input.inverse import solve_servo
from hymac.simulation.two_input import (TOLERANCE, _run_compiled, loop_rhs, loop_setup,
                                        simulate_two_input)
from hymac.studies.two_input_design import design_row

CYCLES, STEPS = 2, 1800
TABLE = 1440                      # cells per turn of the tabulated terms (4 per analysis point)
STEP_LIST = (360, 720, 1080, 1440, 1800, 2160, 2880, 3600, 5400, 7200)   # same sample times
TOL_LIST = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)     # dop853, loosest first


def thread_best(fn, repeat):
    return best_of(fn, repeat, time.thread_time)


def errors(res, ref):
    return (float(np.max(np.abs(res.q2 - ref[1]))), float(np.max(np.abs(res.w2 - ref[3]))))


def main() -> None:
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    machine = parse_two_input(data, name="seven-link press")
    a = analyse_two_input(machine, ["dwell_press"], points=360).motions["dwell_press"]
    spec = dataclasses.replace(machine.motions["dwell_press"], load=None)
    kw = dict(cycles=CYCLES, samples=360, spec=spec)
    print(f"two-input closed loop, seven-link press, {CYCLES} cycles of {STEPS} RK4 steps, "
          f"no process load, load feed-forward 'state' (load average "
          f"{os.getloadavg()[0]:.2f})")

    # reference and peer on the same right-hand side
    st = loop_setup(machine, a, steps=STEPS, **kw)
    rhs = loop_rhs(st)
    t_end = CYCLES * st.period
    res = simulate_two_input(machine, a, steps=STEPS, **kw)
    t0 = time.thread_time()
    ref = solve_ivp(rhs, (0.0, t_end), st.y0, method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=res.t).y
    t_ref = time.thread_time() - t0
    peer = {}

    def run_peer():
        peer["sol"] = solve_ivp(rhs, (0.0, t_end), st.y0, method="RK45", rtol=1e-8, atol=1e-8,
                                t_eval=res.t)

    t_peer = thread_best(run_peer, 2)
    e_peer = errors(type("R", (), {"q2": peer["sol"].y[1], "w2": peer["sol"].y[3]}), ref)

    # hymac, compiled
    simulate_two_input(machine, a, steps=STEPS, **kw)                 # warm-up
    t_public = thread_best(lambda: simulate_two_input(machine, a, steps=STEPS, **kw), 7)
    t_kernel = thread_best(lambda: _run_compiled(st), 9)
    t_setup = thread_best(lambda: loop_setup(machine, a, steps=STEPS, **kw), 9)
    e_hymac = errors(res, ref)
    tkw = dict(kw, kernel_table=TABLE)
    res_t = simulate_two_input(machine, a, steps=STEPS, **tkw)        # builds the table
    t_table = thread_best(lambda: simulate_two_input(machine, a, steps=STEPS, **tkw), 7)
    st_t = loop_setup(machine, a, steps=STEPS, **tkw)
    t_table_kernel = thread_best(lambda: _run_compiled(st_t), 9)
    e_table = errors(res_t, ref)
    d_table = max(float(np.max(np.abs(getattr(res_t, k) - getattr(res, k))))
                  for k in ("q1", "q2", "w1", "w2"))
    st_load = loop_setup(machine, a, steps=STEPS, cycles=CYCLES, samples=360)
    t_load = thread_best(lambda: _run_compiled(st_load), 5)
    t0 = time.thread_time()
    py = simulate_two_input(machine, a, steps=STEPS, engine="python", **kw)
    t_python = time.thread_time() - t0
    d = max(float(np.max(np.abs(getattr(py, k) - getattr(res, k)))) for k in ("q1", "q2", "w1", "w2"))

    equal = None
    for n in STEP_LIST:
        r = simulate_two_input(machine, a, steps=n, **kw)
        assert np.allclose(r.t, res.t, rtol=0.0, atol=1e-12)
        e = errors(r, ref)
        if e[0] <= e_peer[0] and e[1] <= e_peer[1]:
            t_eq = thread_best(lambda: simulate_two_input(machine, a, steps=n, **kw), 5)
            r_t = simulate_two_input(machine, a, steps=n, **tkw)
            t_eq_t = thread_best(lambda: simulate_two_input(machine, a, steps=n, **tkw), 5)
            equal = (n, e, t_eq, errors(r_t, ref), t_eq_t)
            break

    print(f"  reference DOP853 1e-12          : {t_ref:8.2f} s")
    print(f"  peer solve_ivp RK45 1e-8         : {t_peer * 1e3:8.1f} ms  errors q2 {e_peer[0]:.2e} rad, "
          f"q2' {e_peer[1]:.2e} rad/s, {peer['sol'].nfev} evaluations")
    print(f"  hymac compiled, public call      : {t_public * 1e3:8.2f} ms  errors q2 {e_hymac[0]:.2e} rad, "
          f"q2' {e_hymac[1]:.2e} rad/s  ({t_peer / t_public:.0f}x the peer at {STEPS} steps a cycle)")
    print(f"  hymac compiled, kernel alone     : {t_kernel * 1e3:8.2f} ms; set-up (loop_setup) "
          f"{t_setup * 1e3:.2f} ms")
    print(f"  hymac tabulated terms ({TABLE}), public: {t_table * 1e3:6.2f} ms, kernel alone "
          f"{t_table_kernel * 1e3:.2f} ms  ({res_t.terms}; errors q2 {e_table[0]:.2e} rad, q2' "
          f"{e_table[1]:.2e} rad/s; from the exact run {d_table:.2g}; table error "
          f"{max(res_t.table_error.values()) if res_t.table_error else float('nan'):.2g})")
    print(f"  hymac compiled, with the load    : {t_load * 1e3:8.2f} ms (kernel alone)")
    print(f"  Python loop, compiled terms      : {t_python * 1e3:8.1f} ms  ({t_python / t_public:.0f}x "
          f"the compiled call); largest angle/speed difference {d:.2g}")
    if equal is None:
        print("  equal accuracy: no step count of the list reaches the peer's errors")
    else:
        n, e, t_eq, e_t, t_eq_t = equal
        print(f"  equal accuracy: {n} steps a cycle (errors q2 {e[0]:.2e}, q2' {e[1]:.2e}): "
              f"{t_eq * 1e3:.2f} ms, {t_peer / t_eq:.0f}x the peer (target >= 500x); "
              f"tabulated (errors {e_t[0]:.2e}, {e_t[1]:.2e}): {t_eq_t * 1e3:.2f} ms, "
              f"{t_peer / t_eq_t:.0f}x")
    # dop853: default tolerance, equal accuracy, the load
    dkw = dict(kw, steps=STEPS, integrator="dop853")
    res_d = simulate_two_input(machine, a, **dkw)                     # warm-up
    t_dop = thread_best(lambda: simulate_two_input(machine, a, **dkw), 7)
    e_dop = errors(res_d, ref)
    d12 = simulate_two_input(machine, a, tolerance=1e-12, **dkw)
    e_ref = errors(d12, ref)
    equal_d = None
    for tol in TOL_LIST:
        r = simulate_two_input(machine, a, tolerance=tol, **dkw)
        e = errors(r, ref)
        if e[0] <= e_peer[0] and e[1] <= e_peer[1]:
            t_eq = thread_best(lambda: simulate_two_input(machine, a, tolerance=tol, **dkw), 7)
            r_t = simulate_two_input(machine, a, tolerance=tol, kernel_table=TABLE, **dkw)
            t_eq_t = thread_best(lambda: simulate_two_input(machine, a, tolerance=tol,
                                                            kernel_table=TABLE, **dkw), 7)
            equal_d = (tol, e, t_eq, r.evaluations, errors(r_t, ref), t_eq_t, r_t.terms)
            break
    lkw = dict(steps=STEPS, cycles=CYCLES, samples=360, integrator="dop853")
    res_l = simulate_two_input(machine, a, **lkw)
    t_dop_load = thread_best(lambda: simulate_two_input(machine, a, **lkw), 5)
    print(f"  hymac dop853 (tol {TOLERANCE:g}), public: {t_dop * 1e3:6.2f} ms  errors q2 "
          f"{e_dop[0]:.2e} rad, q2' {e_dop[1]:.2e} rad/s, {res_d.evaluations} evaluations "
          f"({t_peer / t_dop:.0f}x the peer); at 1e-12 from the reference: q2 {e_ref[0]:.1e}, "
          f"q2' {e_ref[1]:.1e} (the reference's own error)")
    if equal_d is None:
        print("  dop853 equal accuracy: no tolerance of the list reaches the peer's errors")
    else:
        tol, e, t_eq, nev, e_t, t_eq_t, terms = equal_d
        print(f"  dop853 equal accuracy: tolerance {tol:g} (errors q2 {e[0]:.2e}, q2' "
              f"{e[1]:.2e}, {nev} evaluations): {t_eq * 1e3:.2f} ms, {t_peer / t_eq:.0f}x the "
              f"peer (target >= 500x); tabulated ({terms}; errors {e_t[0]:.2e}, {e_t[1]:.2e}): "
              f"{t_eq_t * 1e3:.2f} ms, {t_peer / t_eq_t:.0f}x")
    equal_5 = None
    fkw = dict(kw, steps=STEPS, integrator="dopri5")
    simulate_two_input(machine, a, **fkw)                             # warm-up
    for tol in TOL_LIST:
        r = simulate_two_input(machine, a, tolerance=tol, **fkw)
        e = errors(r, ref)
        if e[0] <= e_peer[0] and e[1] <= e_peer[1]:
            t_eq = thread_best(lambda: simulate_two_input(machine, a, tolerance=tol, **fkw), 7)
            r_t = simulate_two_input(machine, a, tolerance=tol, kernel_table=TABLE, **fkw)
            t_eq_t = thread_best(lambda: simulate_two_input(machine, a, tolerance=tol,
                                                            kernel_table=TABLE, **fkw), 7)
            equal_5 = (tol, e, t_eq, r.evaluations, errors(r_t, ref), t_eq_t, r_t.terms)
            break
    if equal_5 is None:
        print("  dopri5 equal accuracy: no tolerance of the list reaches the peer's errors")
    else:
        tol, e, t_eq, nev, e_t, t_eq_t, terms = equal_5
        print(f"  dopri5 equal accuracy: tolerance {tol:g} (errors q2 {e[0]:.2e}, q2' "
              f"{e[1]:.2e}, {nev} evaluations): {t_eq * 1e3:.2f} ms, {t_peer / t_eq:.0f}x the "
              f"peer (target >= 500x); tabulated ({terms}; errors {e_t[0]:.2e}, {e_t[1]:.2e}): "
              f"{t_eq_t * 1e3:.2f} ms, {t_peer / t_eq_t:.0f}x")
        # where the ratio comes from: the evaluation counts and the cost of one
        print(f"    the ratio = evaluations {peer['sol'].nfev / nev:.2f}x fewer than the peer's "
              f"x {(t_peer / peer['sol'].nfev) / (t_eq / nev):.0f}x the cost of one "
              f"({t_peer / peer['sol'].nfev * 1e6:.1f} us against {t_eq / nev * 1e9:.0f} ns, "
              "the run's fixed costs included)")
    print(f"  dop853 with the load             : {t_dop_load * 1e3:8.2f} ms, "
          f"{res_l.evaluations} evaluations (stages and the load's guards), warnings "
          f"{len(res_l.warnings)}")
    lkw5 = dict(lkw, integrator="dopri5", tolerance=1e-7)
    res_l5 = simulate_two_input(machine, a, **lkw5)
    t_d5_load = thread_best(lambda: simulate_two_input(machine, a, **lkw5), 5)
    print(f"  dopri5 (tol 1e-7) with the load  : {t_d5_load * 1e3:8.2f} ms, "
          f"{res_l5.evaluations} evaluations (stages and the load's guards), warnings "
          f"{len(res_l5.warnings)}")

    def verdict(t):
        return "met" if t <= 1.3e-3 else "not met"

    print(f"  target ~1.3 ms a run (the slider-crank's): exact terms {t_public * 1e3:.2f} ms "
          f"({verdict(t_public)}), tabulated {t_table * 1e3:.2f} ms ({verdict(t_table)}); "
          f"dop853 {t_dop * 1e3:.2f} ms ({verdict(t_dop)})")

    # design study: one design, compiled against Python continuation
    design_row(machine, "dwell_press", {}, points=120)              # warm-up
    t_after = thread_best(lambda: design_row(machine, "dwell_press", {}, points=120), 3)
    row_after = design_row(machine, "dwell_press", {}, points=120)
    original = PlanarTwoInput.inverse

    def python_inverse(self, t, u, v, a_, q1, w1, a1, q2_start):
        return solve_servo(self, t, u, v, a_, q1, w1, a1, q2_start, method="python")

    PlanarTwoInput.inverse = python_inverse
    try:
        t_before = thread_best(lambda: design_row(machine, "dwell_press", {}, points=120), 1)
        row_before = design_row(machine, "dwell_press", {}, points=120)
    finally:
        PlanarTwoInput.inverse = original
    dp = abs(row_after["servo_peak_power_W"] - row_before["servo_peak_power_W"])
    print(f"design study, one design (120 points): compiled continuation {t_after * 1e3:.0f} ms, "
          f"Python continuation {t_before * 1e3:.0f} ms ({t_before / t_after:.1f}x); "
          f"peak servo power {row_after['servo_peak_power_W']:.6f} W, difference {dp:.2g} W")


if __name__ == "__main__":
    import argparse

    argparse.ArgumentParser(description=__doc__.splitlines()[0],
                            epilog="No options: one run of every row (~10 s on a quiet "
                                   "machine).").parse_args()
    main()
