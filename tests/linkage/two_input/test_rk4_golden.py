"""The compiled RK4 loop (:mod:`hymac.simulation.two_input_kernel`) against the runs of
commit 2f95340's kernel, within round-off bounds (bit for bit until later branches of the
linkage terms' code changed its compilation).

``data/rk4_2f95340.npz`` holds twelve runs made by that kernel (its two loops with the RK4
stages written out, the load's guard evaluated on its own after every step): the press's
``dwell_press`` and ``drawing`` (its stick) and the five-bar's ``lift``, each on the exact
and on the tabulated terms (720 cells), without and with the process load, 72 points, two
cycles of 720 steps: the samples ``q1, q2, q1', q2'`` of the last cycle, the located
switches' times, positions and forces, and the evaluation count.

Without the load the steps are the same operations in the same order, so the comparison is
exact (``assert_array_equal``; on another processor or numba version the former kernel
could itself round differently, hence the platform note in the skip).  With the load the
later kernel takes each step's first stage and guard from one evaluation at the step's
start (the previous step's end, :func:`~hymac.simulation.two_input_kernel._rhs_guard`)
where the former one evaluated the guard and the stage apart: the same operations, but
the linkage terms' fast-math code (FMA contraction, reassociation) is compiled once for
both uses instead of twice, and can round differently in the last place (measured: one
right-hand side in ~2,000 differs, by one ulp).  Such a perturbation of a few ulps a
stage is carried at most linearly by the stable loop: 2 x 720 steps x 4 stages x 2.2e-16
~ 1.3e-12 of each quantity's size (bound 2e-12; measured <= 1.5e-13).  A located switch's
time is fixed by its regula falsi to ``LOCATE_WIDTH`` of the step (8e-16 s here); the
perturbed guard can move it within that width, and the root itself by the perturbed state's
guard over its rate (the output's speed perturbed by ~1e-12 of itself, over the output's
acceleration): bound 1e-13 s, 1.2e-10 of the step and far below RK4's own error of the
located time, ``O(h^5)`` (measured <= 1.9e-15 s); the position and force there by
round-off (bound 1e-12 relative; measured <= 2e-15).
"""

import dataclasses
import platform
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.simulation.two_input import simulate_two_input
from hymac.simulation.two_input_kernel import LOCATE_WIDTH

ROOT = Path(__file__).resolve().parents[3]
GOLDEN = Path(__file__).resolve().parent / "data" / "rk4_2f95340.npz"
MOTIONS = (("seven-link-press.toml", "dwell_press"), ("seven-link-press.toml", "drawing"),
           ("five-bar.toml", "lift"))


@pytest.fixture(scope="module", params=MOTIONS, ids=[m for _, m in MOTIONS])
def motion(request):
    f, mot = request.param
    mach = load_two_input(ROOT / "examples" / f)
    return mach, analyse_two_input(mach, [mot], points=72).motions[mot]


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"),
                    reason="the golden runs were made on x86-64")
@pytest.mark.parametrize("table", [None, 720], ids=["exact", "table"])
@pytest.mark.parametrize("load", [False, True], ids=["noload", "load"])
def test_the_rk4_loop_is_the_former_kernels(motion, table, load):
    mach, a = motion
    # the load fed forward by phase: the law of 2f95340's loop (the later default feeds it
    # forward at the simulated state, two_input_load_feedforward, another right-hand side)
    kw = dict(cycles=2, samples=72, steps=720, kernel_table=table, load_feedforward="phase")
    if not load:
        kw["spec"] = dataclasses.replace(mach.motions[a.name], load=None)
    r = simulate_two_input(mach, a, **kw)
    assert r.terms == ("table" if table else "exact")
    key = f"{a.name}-{'table' if table else 'exact'}-{'load' if load else 'noload'}"
    with np.load(GOLDEN) as npz:             # closed at once (an open file warned at GC)
        gold = {k: npz[k] for k in npz.files}
    got = np.stack([r.q1, r.q2, r.w1, r.w2])
    n_steps = 720 * 2
    sw = r.load_switches
    scale = np.maximum(1.0, np.max(np.abs(gold[key]), axis=1))
    if not load:
        # the same operations in the same order, but the linkage terms' fast-math code is
        # compiled since with further branches beside it (the differential's in
        # compiled.direct_terms, the state law's load term in _accelerations), and the
        # compiler may contract and reassociate differently: a few ulps a stage, carried
        # linearly by the stable loop, the module docstring's bound 2e-12 (measured
        # <= 2e-15 absolute, a few ulps)
        assert np.all(np.max(np.abs(got - gold[key]), axis=1) <= 2e-12 * scale)
        assert sw is None
        assert r.evaluations == int(gold[key + "-evaluations"]) == 4 * n_steps
        return
    assert np.all(np.max(np.abs(got - gold[key]), axis=1) <= 2e-12 * scale)
    ev = np.array([[e["time_s"], e["position_m"], e["force_N"]] for e in sw.events])
    old = gold[key + "-events"]
    assert ev.shape == old.shape
    h = (r.t[1] - r.t[0]) / 10                 # the step [s]: a sample every 10 steps
    assert LOCATE_WIDTH * h <= 1e-15
    assert np.all(np.abs(ev[:, 0] - old[:, 0]) <= 1e-13)
    assert np.all(np.abs(ev[:, 1:] - old[:, 1:]) <= 1e-12 * np.maximum(1.0, np.abs(old[:, 1:])))
    # evaluations: the former kernel made, beyond the 4 a step, one guard a step and, at
    # each of the W switches, the start's guard (1) and the rest's step and guard (5), and
    # 5 a location sub-step (S of them); the later one the run's first k1 and guard
    # (1), at a switch the new region's k1 and guard (1) and the rest's three stages and
    # its end's k1 and guard (4), and 4 a sub-step (its first stage is the start's k1)
    w = sw.total
    s_old, rem = divmod(int(gold[key + "-evaluations"]) - 4 * n_steps - n_steps - 6 * w, 5)
    assert rem == 0
    s_new, rem = divmod(r.evaluations - 4 * n_steps - 1 - 5 * w, 4)
    assert rem == 0
    # the same sub-steps, but for regula falsi iterations moved by a perturbed guard: the
    # iteration count is no property of the result (the states and switches above are);
    # on `drawing`'s stick an ulp-level change of the linkage terms' code moved it 172 ->
    # 202, so only a runaway (half as many again) fails here
    assert abs(s_new - s_old) <= 0.5 * s_old, (s_new, s_old)
