"""The warning of a load's stick without leverage (``leverage_warning`` of
:mod:`hymac.simulation.two_input`) counts its samples in English: "at 1 sample of a
stick (t ms)", "at 3 samples of a stick (a ... b ms)" (it said "at 1 samples", with the
instant twice, on the bundled five-bar's dc run)."""

from types import SimpleNamespace

import numpy as np

from hymac.simulation.two_input import leverage_warning

SETUP = SimpleNamespace(cycles=2, period=0.5)


def test_one_sample_is_one_sample_at_one_instant():
    tt = 0.5 + np.array([0.1, 0.2, 0.3])
    (w,) = leverage_warning(SETUP, tt, np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 1.0]))
    assert w.startswith("load: at 1 sample of a stick (200 ms) the constant-speed crank")


def test_several_samples_give_their_span():
    tt = 0.5 + np.array([0.1, 0.2, 0.3])
    (w,) = leverage_warning(SETUP, tt, np.ones(3), np.zeros(3))
    assert w.startswith("load: at 3 samples of a stick (100 ... 300 ms) the")
    assert leverage_warning(SETUP, tt, np.ones(3), np.ones(3)) == ()
