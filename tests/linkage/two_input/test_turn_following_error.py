"""The servo's following error ``q2* - q2`` a run prints is over its last crank turn at
every step, as its RMS torques, energies and currents
(:class:`~hymac.simulation.two_input_integrals.TurnIntegrals.following_error`), not over
the last design period's 360 samples; summary.json and the report say so and give one
value."""

import numpy as np
import pytest

from hymac.api import analyse_machine, load_machine
from hymac.simulation.two_input_dc import design_dc_drives, simulate_two_input_dc
from hymac.simulation.two_input_machine import plan_run, run_machine
from hymac.simulation.two_input_output import simulation_summary

from .helpers import EXAMPLES

PRESS = EXAMPLES / "seven-link-press.toml"


@pytest.fixture(scope="module")
def press():
    m = load_machine(PRESS)
    an = analyse_machine(m, ["dwell_press"]).motions["dwell_press"]
    return m, an, run_machine(m, an, plan_run(m, 3, "dc"))


def test_the_summary_s_following_error_is_the_turn_s(press):
    _, _, sim = press
    ig = sim.integrals
    fe = ig.following_error
    s = simulation_summary(sim, "x.csv")
    got = s["following_error_rad"]
    assert got["max"] == fe["max"] and got["rms"] == fe["rms"]
    assert got["obtained"].startswith(f"{ig.obtained}: the maximum refined")
    assert f"the following error: {got['obtained']}" in s["figures_obtained"]
    assert "360 samples" not in got["obtained"]


def test_the_turn_s_following_error_is_every_step_s(press):
    """Against the every-step records of cycles 3 and 4 (the turn 1.203 ... 1.804 s runs
    across the design period's end): the maximum is the steps' largest |q2* - q2| in the
    turn, refined between them (not below it, above it by less than the refinement's
    O(h^3) share, 1e-3), the RMS their trapezoid's within its O(h^2) error (1e-4 of it)."""
    m, an, sim = press
    ig = sim.integrals
    drives = design_dc_drives(m, an)
    runs = [simulate_two_input_dc(m, an, drives, cycles=c, samples=sim.steps,
                                  energy_bound=False) for c in (3, 4)]
    t = np.concatenate([r.t for r in runs])
    fe = np.concatenate([r.q2_command - r.q2 for r in runs])
    inside = (t >= ig.start) & (t <= ig.end)
    steps = float(np.max(np.abs(fe[inside])))
    assert steps <= ig.following_error["max"] <= steps * (1 + 1e-3)
    tt, ff = t[inside], fe[inside]
    rms = np.sqrt(np.sum(0.5 * (ff[1:] ** 2 + ff[:-1] ** 2) * np.diff(tt)) / (tt[-1] - tt[0]))
    assert ig.following_error["rms"] == pytest.approx(rms, rel=1e-4)
    # the last design period's 360 samples give another value
    samples = float(np.max(np.abs(sim.q2_command - sim.q2)))
    assert samples != ig.following_error["max"]
