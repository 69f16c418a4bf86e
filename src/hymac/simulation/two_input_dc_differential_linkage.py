"""The dc-driven differential machine in front of a one-degree-of-freedom linkage other than
the slider-crank (a rig's ``[four_bar]`` crank-rocker): the closed loop of
:mod:`hymac.simulation.two_input_dc_differential` on the linkage's own compiled inertia
kernel (:mod:`.two_input_dc_differential_kernel`), for which the compiled two-input terms
(:func:`hymac.linkage.two_input.compiled.pack`) have no branch.

The equations are the same ((E1)-(E3) of :mod:`hymac.simulation.two_input_dc` with
``M = diag(n1^2 J_1, n2^2 J_2) + J(theta_3) k k^T``, ``c = 1/2 J' w_3^2 k``), without a
process load: the output's derivatives that its location needs are compiled for the
slider-crank only, so a load is refused here (:func:`linkage_dc_setup`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hymac.errors import InputError
from hymac.simulation import two_input_dc_kernel as K
from hymac.simulation.steps import balance_closure
from hymac.simulation.two_input import SimulationResult, loop_setup
from hymac.simulation.two_input_dc import DCDrives, dc_result, dc_slots
from hymac.simulation.two_input_dc_differential_kernel import (differential_terms,
                                                               run_differential_dc_loop)

__all__ = ["LinkageDCSetup", "linkage_dc_setup", "simulate_linkage_dc", "linkage_energy_balance"]


@dataclass(frozen=True, eq=False)
class LinkageDCSetup:
    """One dc run of the differential in front of another linkage, from
    :func:`linkage_dc_setup`: the torque-source loop's set-up ``base`` (splines, crank
    starts, period), the drives, the parameter row ``p``
    (:data:`~.two_input_dc_kernel.DC_FIELDS`), ``dprm = (k1, k2, theta_0)``, the linkage
    kernel ``code`` and its parameters ``kp``, the start row ``y0``
    (:data:`~.two_input_dc_kernel.DC_STATE`), the step ``h`` [s], the steps a cycle, the
    cycles, the recorded steps ``keep`` and the sentence ``law`` on the drives."""

    base: object
    drives: DCDrives
    p: np.ndarray
    dprm: np.ndarray
    code: object
    kp: np.ndarray
    y0: np.ndarray
    h: float
    steps: int
    cycles: int
    keep: np.ndarray
    law: str = ""

    @property
    def splines(self):
        """``(breaks, command coefficients, feed-forward coefficients)``."""
        b = self.base
        return (np.ascontiguousarray(b.command.x), np.ascontiguousarray(b.command.c),
                np.ascontiguousarray(b.feed_forward.c))


def linkage_dc_setup(machine, analysis, drives: DCDrives, flywheel_inertia: float = 0.0,
                     cycles: int = 3, samples: int = 360, steps: int | None = None, y0=None,
                     law: str = "") -> LinkageDCSetup:
    """The set-up of :func:`simulate_linkage_dc` (``y0`` as
    :func:`~hymac.simulation.two_input_dc_differential.differential_dc_setup`'s).

    Raises
    ------
    InputError
        The motion has a process load (module docstring).
    """
    from hymac.simulation.kernels import kernel_code

    link = analysis.linkage
    spec = machine.motions.get(analysis.name)
    if spec is not None and spec.load is not None:
        raise InputError(f"motions.{analysis.name}.load", "a process load",
                         f"is modelled by the differential machine's two-input dc loop for "
                         f"a slider-crank only (this rig's linkage: "
                         f"{type(link.linkage).__name__}); hymac simulate applies it")
    if not isinstance(drives, DCDrives):
        raise InputError("drives", type(drives).__name__, "must be a DCDrives")
    base = loop_setup(machine, analysis, flywheel_inertia, cycles, 60.0, 0.9, samples, None,
                      max(samples, 16))
    n, p = dc_slots(base, drives, samples, steps)
    fn, kp = link.linkage.kernel()
    start = np.zeros(K.N_DC_STATE)
    keep = np.unique(np.linspace(0, n, samples, endpoint=False).astype(np.int64))
    setup = LinkageDCSetup(base, drives, p, np.array([link.k1, link.k2, link.theta0], float),
                           kernel_code(fn), np.ascontiguousarray(kp, float), start,
                           base.period / n, n, cycles, keep, law)
    if y0 is not None:
        start[:6] = np.asarray(y0, float)[:6]
        return setup
    start[:4] = base.y0
    v2, _, _ = K.dc_outputs(start[None, :].copy(), p, *setup.splines, np.zeros(1))
    # the armatures in their steady state at the start: L I' = 0
    start[4] = (p[K.V1] - p[K.KE1] * p[K.N1] * start[2]) / p[K.R1]
    start[5] = (v2[0] - p[K.KE2] * p[K.N2] * start[3]) / p[K.R2]
    return setup


def _run(setup: LinkageDCSetup, steps: int | None = None):
    """``(samples, start, end)`` of the last cycle (``steps`` a cycle: default the set-up's)."""
    n = setup.steps if steps is None else steps
    keep = setup.keep if steps is None else np.zeros(1, np.int64)
    out = np.empty((len(keep), K.N_DC_STATE))
    final = np.empty(K.N_DC_STATE)
    status = run_differential_dc_loop(setup.y0, setup.base.period / n, np.int64(n),
                                      np.int64(setup.cycles), keep, setup.p, setup.dprm,
                                      setup.code, setup.kp, *setup.splines, out, final)
    if status:
        raise InputError("simulation", f"cycle {(status - 1) // n + 1}",
                         f"the state became non-finite at t = "
                         f"{status * setup.base.period / n * 1e3:.6g} ms")
    return out, out[0].copy(), final


def _stored(setup: LinkageDCSetup, y) -> dict:
    """Kinetic and magnetic energy of state row ``y`` (the rig's linkages have no potential
    energy in its model). [J]"""
    q1, q2, w1, w2, i1, i2 = (float(v) for v in y[:6])
    m11, m12, m22, *_ = differential_terms(q1, q2, w1, w2, setup.dprm, setup.code, setup.kp)
    p = setup.p
    kin = 0.5 * ((m11 + p[K.J1]) * w1 * w1 + 2.0 * m12 * w1 * w2 + (m22 + p[K.J2]) * w2 * w2)
    return {"kinetic": kin, "potential": 0.0,
            "magnetic": 0.5 * (p[K.L1] * i1 * i1 + p[K.L2] * i2 * i2)}


_REST = ("copper_J", "friction_J", "load_work_J", "constant_mismatch_J", "kinetic_change_J",
         "potential_change_J", "magnetic_change_J")


def _terms(setup, start, end) -> dict:
    a, b = _stored(setup, start), _stored(setup, end)
    d = end - start
    return {"electrical_J": d[6] + d[7], "copper_J": d[8], "friction_J": d[9],
            "load_work_J": d[10], "constant_mismatch_J": d[11],
            "kinetic_change_J": b["kinetic"] - a["kinetic"],
            "potential_change_J": 0.0, "magnetic_change_J": b["magnetic"] - a["magnetic"],
            "_el": (d[6], d[7])}


def linkage_energy_balance(setup: LinkageDCSetup, start, end, halved=None) -> dict:
    """The energy balance of :func:`hymac.simulation.two_input_dc.energy_balance` (the same
    entries) between state rows ``start`` and ``end`` [J]; ``halved``: the same interval at
    half the step, for the bound."""
    t = _terms(setup, start, end)
    e1, e2 = t.pop("_el")
    out = {"duration_s": float(setup.base.period), **{k: float(v) for k, v in t.items()}}
    out["electrical_by_motor_J"] = {"constant_speed_motor": float(e1), "servo": float(e2)}
    th = None if halved is None else _terms(setup, *halved)
    out["closure_J"], out["closure_bound_J"] = balance_closure(t, th, _REST,
                                                               setup.steps * setup.cycles)
    return out


def simulate_linkage_dc(setup: LinkageDCSetup, energy_bound: bool = True) -> SimulationResult:
    """Run the set-up of :func:`linkage_dc_setup` (the result of
    :func:`~hymac.simulation.two_input_dc_differential.simulate_differential_dc`)."""
    out, start, end = _run(setup)
    halved = None
    if energy_bound:
        _, s2, e2 = _run(setup, 2 * setup.steps)
        halved = (s2, e2)
    energy = linkage_energy_balance(setup, start, end, halved)
    b, p = setup.base, setup.p
    tt = (setup.cycles - 1) * b.period + setup.keep * setup.h
    u = np.asarray(b.linkage.output(np.ascontiguousarray(out[:, 0]),
                                    np.ascontiguousarray(out[:, 1])), float)
    v2, q2c, _ = K.dc_outputs(np.ascontiguousarray(out), p, *setup.splines,
                              np.zeros(len(out)))
    drives = setup.drives.to_dict()
    drives["law"] = setup.law
    return dc_result(setup, out, tt, u, v2, q2c, energy, drives)
