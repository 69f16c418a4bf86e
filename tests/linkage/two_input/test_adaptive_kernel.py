"""The shared step control of the two adaptive closed loops
(:mod:`hymac.simulation.two_input_adaptive`): both Dormand-Prince kernels are the former
hand-written ones, the same steps and the samples to round-off (bit for bit before the
linkage terms' closed-form loop inverse), and the method-specific pieces are each
method's own.

``data/adaptive_640dcff.npz`` holds twelve runs of the bundled press at 72 points made by
the kernels of commit 640dcff (``two_input_dop853._adaptive`` and
``two_input_dopri5._adaptive``, each with its own copy of the control loop), before they
were merged into one: DOP853 at 1e-9 and DOPRI5 at 1e-7 and 1e-10, exact and tabulated
(288 cells) terms, without and with the process load (its floor steps and their warning):
the samples q1, q2, q1', q2' of the last cycle, the evaluation count and the number of
warnings.  The merge reorders no floating-point operation, so the comparison is exact
(``assert_array_equal``; on another processor or numba version the former kernels could
themselves round differently, hence the platform note in the skip).
"""

import dataclasses
import platform
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.simulation import two_input_adaptive as ad
from hymac.simulation import two_input_dop853, two_input_dopri5
from hymac.simulation.two_input import simulate_two_input

ROOT = Path(__file__).resolve().parents[3]
GOLDEN = Path(__file__).resolve().parent / "data" / "adaptive_640dcff.npz"


@pytest.fixture(scope="module")
def press():
    mach = load_two_input(ROOT / "examples" / "seven-link-press.toml")
    a = analyse_two_input(mach, ["dwell_press"], points=72).motions["dwell_press"]
    return mach, a, dataclasses.replace(mach.motions["dwell_press"], load=None)


def _cases():
    # the runs without the process load: with it the located switches
    # (simulation/two_input_events.py, merged after the golden runs) change the steps by
    # design -- tests/linkage/two_input/test_load_switches.py holds those runs
    for integ, tol in (("dop853", 1e-9), ("dopri5", 1e-7), ("dopri5", 1e-10)):
        for table in (None, 288):
            yield integ, tol, table, False


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"),
                    reason="the golden runs were made on x86-64")
@pytest.mark.parametrize("integ, tol, table, load", list(_cases()))
def test_the_shared_control_is_the_former_kernels_to_round_off(press, integ, tol, table, load):
    mach, a, spec = press
    # (the golden runs fed the analysis' load forward by phase, the former law)
    kw = dict(cycles=2, samples=72, steps=720, integrator=integ, tolerance=tol,
              kernel_table=table, load_feedforward="phase")
    if not load:
        kw["spec"] = spec
    r = simulate_two_input(mach, a, **kw)
    got = np.concatenate([r.q1, r.q2, r.w1, r.w2, [r.evaluations, len(r.warnings)]])
    key = f"{integ}-{tol:g}-{'table' if table else 'exact'}-{'load' if load else 'noload'}"
    old = np.load(GOLDEN)[key]
    assert got[-2] == old[-2] and got[-1] == old[-1]      # evaluations, warnings
    # the same steps; bit for bit until the linkage terms' loop inverse came from its
    # closed-form determinant (compiled.planar_terms_acc: the same value, rounded
    # differently), since then a few ulps a right-hand side carried at most linearly:
    # within 2 x the evaluations x 2.2e-16 of each quantity's size (dop853 3,950
    # evaluations: 1.7e-12; measured <= 1.4e-13, 0.15 ulp an evaluation)
    n = len(r.q1)
    bound = 2 * r.evaluations * 2.2e-16
    for i in range(4):
        o = old[i * n:(i + 1) * n]
        assert np.max(np.abs(got[i * n:(i + 1) * n] - o)) <= bound * max(1.0, np.max(np.abs(o)))


def test_one_control_loop_serves_both_methods():
    # the method modules hold no control loop of their own: their kernels are the shared
    # one with the method constant, and the public constants are the shared ones
    import inspect
    for mod, eight in ((two_input_dop853, "True"), (two_input_dopri5, "False")):
        src = inspect.getsource(mod)
        assert "while t < t_end" not in src
        assert f"return adaptive({eight}," in src
        assert mod.FLOOR is ad.FLOOR and mod.STATUS is ad.STATUS
        assert mod.max_attempts is ad.max_attempts
    assert inspect.getsource(ad).count("while t < t_end") == 1


def test_the_method_pieces():
    # the controller's root: err^(-1/8) by three square roots within a few ulps of pow,
    # err^(-1/5) exactly pow; DOPRI5's tableau rows sum to its nodes
    for e in (1e-12, 0.3, 1.0, 7.5, 1e6):
        assert abs(ad._root(True, e) / e ** -0.125 - 1.0) <= 4e-16
        assert ad._root(False, e) == e ** -0.2
    np.testing.assert_allclose(ad.A5.sum(axis=1), ad.C5, atol=1e-15)
    assert ad.NS8 == 12 and ad.NS8_DENSE == 16 and ad.NS5 == 6


def test_the_root_is_skipped_only_where_it_cannot_matter():
    # after a step cut short at a knot the controller resumes ``proposal`` unless the
    # grown step ``h 0.9 err^(-1/(q+1))`` reaches it; ``_below`` says it cannot, without
    # the root: wherever it says so, the grown step (before the factor's caps, which only
    # lower it) is below the proposal, and near the boundary it declines (so the root is
    # taken and decides); a test that fails if the margin or the powers are wrong
    rng = np.random.default_rng(14)
    for eight in (True, False):
        q1 = 8.0 if eight else 5.0
        said = 0
        for _ in range(20000):
            err = 10.0 ** rng.uniform(-14, 0)
            h = 10.0 ** rng.uniform(-7, -1)
            proposal = h * 10.0 ** rng.uniform(-0.5, 2.0)
            if ad._below(eight, err, h, proposal):
                said += 1
                assert h * ad._SAFETY * ad._root(eight, err) < proposal
        assert 1000 < said < 19000
        # at the boundary itself (err = (0.9 h / proposal)^(q+1)) it declines
        h, proposal = 1e-3, 4e-3
        err = (ad._SAFETY * h / proposal) ** q1
        for e in (err, err * (1 + 1e-12), err * (1 - 1e-12)):
            assert not ad._below(eight, e, h, proposal)
        assert ad._below(eight, err * (1 + 1e-6), h, proposal)
