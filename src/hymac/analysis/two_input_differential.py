"""The differential machine's two-input figures of the motion itself: ``hymac analyse``'s.

The two-input chain of :mod:`.two_input_exact` solves the servo angle by Newton on
``u(q1, q2) = x``, which divides by ``du/dq2 = x'(theta_3) k2``: zero at the slider-crank's
dead centres, which the differential machine's motions pass and rest on.  Its servo angle
is linear in the crank angle instead (thesis eq. (4.5), :class:`~hymac.linkage.two_input
.differential.DifferentialLinkage`)::

    theta_3, w_3, alpha_3 = crank_state(x_ref, dx, v, a, j, snap, branch)   exact at dead centres
    q2 = (theta_3 - theta_0 - k1 q1) / k2    w2 = (w_3 - k1 w1) / k2    a2 = alpha_3 / k2

-- the crank evaluated as :class:`hymac.analysis.extremes._Chain` evaluates it for ``hymac
analyse`` (the split samples about the nearer knot, the branch of the neighbouring sample,
moved past a dead-centre passage), then the same Lagrange torques and drives as the
two-input chain.  So the hybrid servo's extremes here are ``hymac analyse``'s hybrid
arrangement's to round-off.

Where the motion rests on a dead centre with non-zero jerk (a dwell singularity,
:func:`hymac.analysis.feasibility.dwell_singularities`) the crank acceleration is unbounded:
every quantity that contains it (accelerations, torques, powers) has no exact extreme and
is reported ``"sampled"`` with its sampling, as ``hymac analyse`` does.  Near such a knot
``t_k`` the crank acceleration is ``alpha_3 = C tau^-1/2 + O(1)`` (``tau = |t - t_k|``),
and every drive torque is the mass matrix (finite and non-singular there: the crank's and
the rotors' inertia) times the input accelerations plus bounded terms, so ``T = c
tau^-1/2 + O(1)`` and the power ``P = T w`` likewise:

* the drives' energies ``int max(+-P, 0) dt`` and the flywheel's mean power and energy
  fluctuation are integrals of ``tau^-1/2``, finite, and are the motion's
  (:func:`.two_input_balance.graded_figures`: Gauss-Kronrod graded toward the knots, the
  tail rule ``int_0^L f = L f(L/4)`` at the innermost cells, with their bounds);
* the RMS torque is not: ``int T^2 dt = int c^2 / tau dtau + ...`` diverges like ``c^2
  log(1 / tau)``, so the motion's RMS torque is infinite and the figure stays the
  samples' trapezoid (which grows like ``sqrt(log n)`` with the samples ``n``), labelled
  so (:data:`RMS_DIVERGES`, ``integrals["torque_rms_obtained"] = "sampled"``).
"""

from __future__ import annotations

import numpy as np

from hymac.analysis.analyse import _passage_times, exact_gaps
from hymac.analysis.extremes import _Chain, function_extremes
from hymac.analysis.feasibility import dwell_singularities
from hymac.analysis.two_input_balance import RMS_DIVERGES, graded_figures, singular_integrals
from hymac.analysis.two_input_exact import DRIVES, TwoInputChain, _label, exact_figures
from hymac.linkage.inverse import crank_state
from hymac.linkage.two_input.base import input_torques
from hymac.linkage.two_input.motion import TwoInputMotion

__all__ = ["DifferentialChain", "differential_figures", "RMS_DIVERGES"]

#: Quantities that contain the crank acceleration (unbounded at a dwell singularity).
_WITH_ALPHA = ("acceleration", "torque", "power")


class DifferentialChain(TwoInputChain):
    """The differential machine's two-input analysis at arbitrary times (module docstring).

    Parameters as :class:`~hymac.analysis.two_input_exact.TwoInputChain`; ``link`` a
    :class:`~hymac.linkage.two_input.differential.DifferentialLinkage` on a slider-crank.
    The crank's samples (their branch and dead-centre passages) are those of the
    slider-crank's own dead-centre-exact inverse kinematics on ``motion.t``.
    """

    #: The branch of the neighbouring sample, moved past a dead centre: ``hymac analyse``'s.
    branch_at = _Chain.branch_at

    def __init__(self, link, spec, motion, drives, crank1_start, w1):
        super().__init__(link, spec, motion, drives, crank1_start, w1)
        lk = link.linkage
        n = self.t_s.size
        step = self.period / n
        s = self.profile.evaluate_split(self.t_s[0] + np.arange(n + 1) * step, wrap=True)
        crank = lk.inverse_kinematics(s.t, s.x, s.v, s.a, s.j, **exact_gaps(lk, s))
        branch = crank.branch if crank.branch is not None else np.zeros(n + 1, int)
        self.branch_s = np.asarray(branch)[:n]
        self.core = {"omega": np.asarray(crank.omega)[:n],
                     "passages": _passage_times(crank, self.knot_times, step)}
        # the samples' servo angle less the differential's split of their crank angle:
        # whole crank turns 2 pi / k2 (DifferentialLinkage.inverse), kept between samples
        q2 = (np.asarray(crank.theta)[:n] - link.theta0 - link.k1 * motion.q1) / link.k2
        self.q2_shift = float(np.median(motion.q2 - q2))
        self.singular = bool(dwell_singularities(self.profile, lk.stroke))

    def near(self, t) -> np.ndarray:
        """The sample at or before each time (periodic), or the next one where that sample
        lies on a dead-centre passage (its branch is ambiguous there: either side's)."""
        k = super().near(t)
        p = np.asarray(self.core["passages"], float)
        if not p.size:
            return k
        t0, n = self.knot_times[0], self.t_s.size
        tw = t0 + np.mod(np.asarray(t, float) - t0, self.period)
        pw = t0 + np.mod(p - t0, self.period)
        gap = np.abs(self.t_s[k][..., None] - pw)
        on = np.any(np.minimum(gap, self.period - gap) <= 1e-9 * self.period, axis=-1)
        return np.where(on & (tw > self.t_s[k]), (k + 1) % n, k)

    def unbounded(self, key) -> bool:
        """Whether quantity ``key`` = ``((arrangement, role), quantity)`` has no exact extreme
        (it contains the crank acceleration and the motion has a dwell singularity)."""
        return self.singular and key[1] in _WITH_ALPHA

    def _inputs(self, t, near=None) -> tuple:
        """``(tw, s, q1, w1, q2, w2, a2)``: the times wrapped into the cycle [s], the split
        profile there and both cranks' motions [rad, rad/s, rad/s^2] (module docstring)."""
        link, lk = self.link, self.link.linkage
        t0 = self.knot_times[0]
        tw = t0 + np.mod(np.asarray(t, float) - t0, self.period)
        near = self.near(tw) if near is None else np.asarray(near)
        s = self.profile.evaluate_split(tw)
        th, w3, al3, _ = crank_state(lk.crank_radius, lk.rod_length, lk.offset, s.ref, s.dx,
                                     s.v, s.a, s.j, s.snap, self.branch_at(tw, near))
        q1 = self.q10 + self.w1 * (tw - t0)
        w1 = np.full_like(tw, self.w1)
        q2 = (th - link.theta0 - link.k1 * q1) / link.k2 + self.q2_shift
        w2 = (w3 - link.k1 * w1) / link.k2
        return tw, s, q1, w1, q2, w2, al3 / link.k2

    def angles(self, t, near=None) -> tuple:
        """``(q1, q2)`` at times ``t`` (periodic; the servo angle by the differential's
        split of the crank angle, module docstring), for the margins' refinement and the
        servo angle's extremes: the crank angle is known modulo a turn, so ``q2`` is taken
        on the whole turn ``2 pi / k2`` nearest the sample at or before ``t``'s (the servo
        moves far less than half a turn in a sample step). [rad]"""
        tw, _, q1, _, q2, _, _ = self._inputs(t, near)
        k = self.near(tw) if near is None else np.asarray(near)
        turn = 2.0 * np.pi / abs(self.link.k2)
        q2 = q2 + turn * np.round((np.asarray(self.motion.q2)[k] - q2) / turn)
        return q1, q2

    def evaluate(self, t, near=None) -> dict:
        """Every drive quantity at times ``t`` (strictly inside smooth pieces):
        ``{((arrangement, role), quantity): array}``, the crank on the branch of the
        samples ``near`` (default :meth:`near`)."""
        link = self.link
        tw, s, q1, w1, q2, w2, a2 = self._inputs(t, near)
        zero = np.zeros_like(tw)
        mo = TwoInputMotion(tw, q1, w1, zero, q2, w2, a2, np.zeros(tw.shape, bool), [])
        force = zero if self.spec.load is None else np.asarray(self.spec.load(tw, s.x, s.v), float)
        tau = input_torques(link, mo, force)
        crank = {1: (w1, zero, tau.tau1), 2: (w2, a2, tau.tau2)}
        out = {}
        for key, (n, inertia) in self.drives.items():
            w, a, tq = crank[DRIVES[key]]
            torque = inertia * n * a + tq / n
            out[(key, "speed")] = n * w
            out[(key, "acceleration")] = n * a
            out[(key, "torque")] = torque
            out[(key, "power")] = torque * n * w
        return out


def differential_figures(chain: DifferentialChain, requirements: dict) -> tuple[dict, dict]:
    """The drives' extremes, jumps and cycle integrals of the motion, and the flywheel's, as
    :func:`~hymac.analysis.two_input_exact.exact_figures` returns them; with a dwell
    singularity (module docstring) the quantities that contain the crank acceleration keep
    their samples' extremes (``"sampled"``) and no jumps, the drives' energies and the
    flywheel are the motion's, with bounds (:func:`.two_input_balance.graded_figures`), and
    the RMS torques the samples' (the motion's diverges)."""
    if not chain.singular:
        return exact_figures(chain, requirements)
    from dataclasses import replace
    sampled = {(key, q): np.asarray(getattr(r, q), float)
               for key, r in requirements.items()
               for q in ("speed", "acceleration", "torque", "power")}
    ranges, jumps = function_extremes(chain, sampled, f"{chain.t_s.size} points a cycle",
                                      _label, chain.unbounded)
    energies, flywheel = graded_figures(chain, list(requirements))
    integrals = singular_integrals(energies, {k: r.torque_rms for k, r in requirements.items()},
                                   chain.t_s.size)
    out = {}
    for key, r in requirements.items():
        ext = {q: ranges[(key, q)] for q in ("speed", "acceleration", "torque", "power")}
        jj = [j for q in _WITH_ALPHA for j in jumps[(key, q)]]
        out[key] = replace(r, extremes=ext, jumps=jj, integrals=integrals[key])
    return out, flywheel
