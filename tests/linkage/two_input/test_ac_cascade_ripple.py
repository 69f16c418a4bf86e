"""The 2 kHz ripple of the ac cascade's servo torque on the thesis rig (issue 14, "Left
open" item 11): its cause is the position loop's clock -- the velocity feed-forward
``n2 q2*'`` held with the P for the 0.5 ms of a 2 kHz position sample while the cam
accelerates -- not the encoder's quantisation (measured; README, "AC drives")."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.simulation.two_input_ac_differential import rig_ac_drives, simulate_differential_ac

RIG_TOML = Path(__file__).resolve().parents[3] / "src" / "hymac" / "data" / "thesis-rig.toml"


@pytest.fixture(scope="module")
def rig():
    mach = load_two_input(RIG_TOML)
    return mach, analyse_two_input(mach, ["rr"], 360).motions["rr"]


def _line(mach, a, **servo):
    """The servo torque's amplitude [N m] at its strongest line in 1.5-2.5 kHz over the
    last cycle, recorded at every current-loop sample."""
    sd, cd = rig_ac_drives(mach)
    sd = dataclasses.replace(sd, **servo)
    n = int(math.ceil(a.period * sd.current_rate))
    s = simulate_differential_ac(mach, a, sd, cd, cycles=2, samples=n, energy_bound=False)
    T = np.asarray(s.servo_torque)
    spec = np.abs(np.fft.rfft(T - T.mean())) * 2.0 / len(T)
    f = np.fft.rfftfreq(len(T), a.period / n)
    band = (f > 1500.0) & (f < 2500.0)
    return float(spec[band].max()), float(f[band][np.argmax(spec[band])])


def test_the_2khz_ripple_is_the_position_clock_not_the_encoder(rig):
    # measured (rr, 2 cycles, 4,800 samples a cycle): 0.0740 N m at 2003 Hz with the
    # catalogue drive's 2 kHz position loop; 0.0061 N m with the position loop at 8 kHz
    # (the velocity loop's clock); 0.0705 N m at 1997 Hz with 2^32 instead of 2^20 counts.
    # Asked: the line at 2 kHz (within 10 Hz), > 5x smaller at 8 kHz, and within 20 % with
    # the finer encoder (the quantisation is not its cause).
    mach, a = rig
    base, f0 = _line(mach, a)
    fast, _ = _line(mach, a, position_rate=8000.0)
    fine, _ = _line(mach, a, encoder_counts=2 ** 32)
    assert abs(f0 - 2000.0) < 10.0
    assert fast < base / 5.0
    assert abs(fine - base) < 0.2 * base
