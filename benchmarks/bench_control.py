"""Benchmark of the sampled-data loop and the control studies, peers in the same run.

1. Plant stepping between controller polls: the compiled held-voltage RK4 step
   (``hymac.control._loop_kernel.advance``) against the same step built on the public numpy
   right-hand side (``hymac.control.sampled_loop.held_voltage_rhs``), polls per second.
2. One R-R machine cycle of the whole sampled loop (600 polls at 2 kHz, counters, latch,
   DAC, 5 RK4 steps a poll), cycles per second; the peer is (1)'s numpy step alone for the
   same polls (a lower bound for any pure-Python loop).
3. ``tuning_study`` of R-R, 30 cycles, four laws (+ the never-paused run) and the
   ``hymac control`` CLI over the three motions.  Targets: a tuning study < 10 s, the CLI < 30 s.

Run: ``.venv/bin/python benchmarks/bench_control.py`` (or ``make bench``).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
import time

import numpy as np

from hymac.config import load_rig
from hymac.control import _loop_kernel as K
from hymac.control.api import designed_command, pulse_table, rig_plant, tuning_study
from hymac.control.coordination import coordinate, master_revolutions_per_cycle
from hymac.control.sampled_loop import ControllerHardware, SampledLoop, held_voltage_rhs
from hymac.simulation import model as m
from _timing import best_of


def numpy_polls(p, fn, kp, y, polls, substeps=5, T=0.5e-3):
    h = T / substeps
    f = getattr(fn, "py_func", fn)

    def d(y):
        th3 = p[m.K1] * y[0] + p[m.K2] * y[3] + p[m.TH30]
        J, dJ = f(th3, kp)
        return held_voltage_rhs(y, p, J, dJ, 10.0 - 3.0 * y[4])

    for _ in range(polls * substeps):
        k1 = d(y)
        k2 = d(y + 0.5 * h * k1)
        k3 = d(y + 0.5 * h * k2)
        k4 = d(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


def main(argv=None) -> int:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args(argv)
    rig = load_rig()
    plant = rig_plant(rig, "rr")
    p = plant.to_vector()
    p[m.KG2] = p[m.KV2] = 0.0
    fn, kp = rig.linkage.kernel()
    kp = np.asarray(kp, float)
    y0 = np.zeros(m.N_STATE)
    y0[1] = 150.0

    def compiled(polls):
        y = y0
        for _ in range(polls):
            y = K.advance(y, p, fn, kp, 10.0, 3.0, 100.0, None, 0.5e-3, 5)
        return y

    compiled(2)
    n_c, n_np = 6000, 60
    t_c = best_of(lambda: compiled(n_c))
    t_np = best_of(lambda: numpy_polls(p, fn, kp, y0.copy(), n_np), 1)
    rows = [("plant step between polls (polls/s)", n_c / t_c, n_np / t_np)]

    cmd = designed_command(rig, "rr")
    hw = ControllerHardware.from_rig(rig)
    d = rig.differential
    co = coordinate(40, cmd.period, master_revolutions_per_cycle(d.basic_ratio, d.belt_ratio))
    table, speed = pulse_table(cmd, co, hw)
    g = rig.gains["rr"]
    loop = SampledLoop(plant, rig.linkage, hw, g.Kg2, g.Kv2, table, speed, design_period=cmd.period)
    loop.start(0.5)
    loop.run_cycle()
    t_cyc = best_of(lambda: loop.run_cycle(), 5)
    rows.append(("sampled loop, one R-R cycle (cycles/s)", 1.0 / t_cyc, n_np / t_np / 600.0))

    print(f"{'case':42} {'hymac':>12} {'numpy peer':>12} {'ratio':>8}")
    for name, rate, peer in rows:
        print(f"{name:42} {rate:12.4g} {peer:12.4g} {rate / peer:8.1f}")

    t0 = time.perf_counter()
    tuning_study(rig, "rr", cycles=30)
    t_tune = time.perf_counter() - t0
    from hymac.cli import main as cli
    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(io.StringIO()):
        t0 = time.perf_counter()
        status = cli(["control", "--out", tmp, "-q"])
        t_cli = time.perf_counter() - t0
    print(f"{'tuning_study R-R, 30 cycles, 5 runs':42} {t_tune:11.2f}s {'target < 10 s':>21}")
    print(f"{'hymac control (3 motions, report)':42} {t_cli:11.2f}s {'target < 30 s':>21}")
    ok = status == 0 and t_tune < 10.0 and t_cli < 30.0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
