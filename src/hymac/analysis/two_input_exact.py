"""The two-input analysis' figures of the motion itself, not of its samples.

A designer reads peaks, so every extreme :mod:`hymac.analysis.two_input` reports is the
motion's: the same machinery as the slider-crank's (:func:`hymac.analysis.extremes.function_extremes`)
on the chain of the two-input analysis evaluated at arbitrary times (:class:`TwoInputChain`)::

    x, v, a = profile(t)                                      the designed output
    q1 = crank1_start + w1 (t - t0)                           the constant-speed crank
    q2: u(q1, q2) = x by Newton from the neighbouring sample  the servo crank
    w2, a2 = servo_rates(...)                                 :func:`.inverse.servo_rates`
    tau1, tau2 = M q'' + c - F u_q                            :func:`.base.input_torques`
    each drive: speed n w, acceleration n a, torque J n a + tau / n, power

* **Knots** of the motion law and the times the output crosses a breakpoint of the
  process-load table (:func:`hymac.analysis.extremes.load_kinks`; the force has a kink or
  a step there) are one-sided limits, and a quantity that differs across one is a
  :class:`~hymac.results.extremes.Jump`;
* **interior extrema** are refined by Newton's method on ``q' = 0``;
* **integrals** -- the mean power of the constant-speed motor, each drive's motoring and
  regenerating energy and RMS torque, the flywheel's energy fluctuation -- by the
  Gauss-Kronrod quadrature of :mod:`hymac.analysis.quadrature` over the smooth pieces
  (cut at the knots, the load's breakpoints and the zero crossings of each power, and of
  the constant-speed motor's power less its mean, where the flywheel's energy has its
  extremes), each with its bound.

The two-input inverse of the planar linkages refuses the servo's dead centre
(``du/dq2 = 0``), so every quantity is bounded and every extreme exact.  The differential
machine's servo angle passes the slider-crank's dead centres, where the Newton solve above
divides by zero: its chain takes the crank angle as ``hymac analyse`` evaluates it and
splits it linearly (:class:`hymac.analysis.two_input_differential.DifferentialChain`), so
its extremes are ``hymac analyse``'s.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hymac.analysis.extremes import function_extremes, load_kinks
from hymac.analysis.quadrature import QUADRATURE_CELLS, chain_breaks, drive_integrals
from hymac.linkage.two_input.base import input_torques
from hymac.linkage.two_input.inverse import servo_rates
from hymac.linkage.two_input.motion import TwoInputMotion

__all__ = ["TwoInputChain", "DRIVES", "exact_figures", "drive_quantities",
           "QUADRATURE_CELLS"]   # (the quadrature's, re-exported)

#: The drives of the two-input analysis, ``(arrangement, role)``, each driving crank 1 or 2.
DRIVES = {("hybrid", "constant_speed_motor"): 1, ("hybrid", "servo"): 2,
          ("two_servo", "servo_1"): 1}
_QUANTITIES = {"speed": "rad/s", "acceleration": "rad/s^2", "torque": "N m", "power": "W"}
_NAMES = {"constant_speed_motor": "constant-speed motor", "servo": "servo",
          "servo_1": "crank-1 servo"}
_NEWTON = 30


class TwoInputChain:
    """The two-input analysis at arbitrary times (module docstring).

    Parameters
    ----------
    link : TwoInputLinkage
        The linkage with its output origin set (the analysis').
    spec : MotionSpec
    motion : TwoInputMotion
        The solved samples (one period, end point excluded): the branch to continue from.
    drives : dict
        ``{(arrangement, role): (reduction, inertia)}`` of :data:`DRIVES`. [-, kg m^2]
    crank1_start, w1 : float
        The constant-speed crank at ``t0`` and its speed. [rad, rad/s]
    """

    def __init__(self, link, spec, motion, drives, crank1_start, w1):
        self.link, self.spec, self.motion = link, spec, motion
        self.drives, self.q10, self.w1 = drives, float(crank1_start), float(w1)
        self.profile = spec.profile
        self.knot_times = self.profile.knot_times
        self.t_s = np.asarray(motion.t, float)
        self.period = float(self.knot_times[-1] - self.knot_times[0])
        x_s = self.profile.evaluate(self.t_s).x
        self.kinks = load_kinks(spec.load, self.t_s, x_s, self.profile)
        self.unresolved = 0           # points where Newton did not meet the output

    def near(self, t) -> np.ndarray:
        """The sample at or before each time (periodic)."""
        n = self.t_s.size
        k = np.floor((np.asarray(t, float) - self.t_s[0]) / (self.period / n) + 1e-9)
        return np.mod(k.astype(int), n)

    def angles(self, t, near=None) -> tuple:
        """``(q1, q2)`` at times ``t`` (periodic), the servo crank continued from the
        samples ``near`` (default :meth:`near`) by Newton's method on ``u(q1, q2) = x``.
        [rad]"""
        return self._solve(t, near)[2:4]

    def _solve(self, t, near=None) -> tuple:
        """``(tw, s, q1, q2, tol)``: the times wrapped into the cycle [s], the output
        profile there, the crank angles [rad] (:meth:`angles`) and Newton's tolerance on
        the output [m]."""
        t0 = self.knot_times[0]
        tw = t0 + np.mod(np.asarray(t, float) - t0, self.period)
        near = self.near(tw) if near is None else np.asarray(near)
        s = self.profile.evaluate(tw)
        m = self.motion
        dt = np.mod(tw - m.t[near] + 0.5 * self.period, self.period) - 0.5 * self.period
        q1 = self.q10 + self.w1 * (tw - t0)
        q2 = m.q2[near] + m.w2[near] * dt + 0.5 * m.a2[near] * dt * dt
        tol = 1e-13 * max(1e-3, float(np.max(np.abs(s.x))))
        slope = _servo_slope(self.link)
        for _ in range(_NEWTON):
            u, u2 = slope(q1, q2)
            f = u - s.x
            if np.all(np.abs(f) <= tol):
                break
            q2 = q2 - np.clip(f / u2, -0.3, 0.3)
        return tw, s, q1, q2, tol

    def evaluate(self, t, near=None) -> dict:
        """Every drive quantity at times ``t``: ``{((arrangement, role), quantity): array}``,
        the servo crank continued from the samples ``near`` (default :meth:`near`)."""
        tw, s, q1, q2, tol = self._solve(t, near)
        terms = _terms_at(self.link, q1, q2)
        d = terms.output_derivatives(q1, q2)
        self.unresolved += int(np.count_nonzero(~(np.abs(d.u - s.x) <= 1e3 * tol)))
        w1 = np.full_like(tw, self.w1)
        zero = np.zeros_like(tw)
        w2, a2 = servo_rates(d, s.v, s.a, w1, zero)
        mo = TwoInputMotion(tw, q1, w1, zero, q2, w2, a2, np.zeros(tw.shape, bool), [])
        force = zero if self.spec.load is None else np.asarray(self.spec.load(tw, s.x, s.v), float)
        return drive_quantities(terms, self.drives, mo, force)


def drive_quantities(link, drives, mo: TwoInputMotion, force) -> dict:
    """Every drive quantity of the crank motions ``mo`` under the output force ``force``:
    ``{((arrangement, role), quantity): array}`` (:class:`TwoInputChain`; ``drives`` as
    there; ``link`` the linkage or its terms at the motion's points, ``terms_at``): crank torques by Lagrange (:func:`~hymac.linkage.two_input.base.input_torques`),
    then each drive's speed ``n w`` [rad/s], acceleration ``n a`` [rad/s^2], torque
    ``J n a + tau / n`` [N m] and power [W]."""
    zero = np.zeros_like(np.asarray(mo.t, float))
    tau = input_torques(link, mo, force)
    crank = {1: (mo.w1, mo.a1 + zero, tau.tau1), 2: (mo.w2, mo.a2, tau.tau2)}
    out = {}
    for key, (n, inertia) in drives.items():
        w, a, tq = crank[DRIVES[key]]
        torque = inertia * n * a + tq / n
        out[(key, "speed")] = n * w
        out[(key, "acceleration")] = n * a
        out[(key, "torque")] = torque
        out[(key, "power")] = torque * n * w
    return out


def _servo_slope(link):
    """``(q1, q2) -> (u, du/dq2)`` of the linkage, for Newton's method on the servo angle:
    a planar linkage's from one velocity evaluation (``output_servo_slope``), else from
    its ``output_derivatives``."""
    slope = getattr(link, "output_servo_slope", None)
    if slope is not None:
        return slope

    def from_derivatives(q1, q2):
        d = link.output_derivatives(q1, q2)
        return d.u, d.u2
    return from_derivatives


def _terms_at(link, q1, q2):
    """The linkage's terms at ``(q1, q2)`` for :func:`input_torques` and the servo's
    rates: a planar linkage's from one set of kinematic evaluations (``terms_at``: the
    same numbers), else the linkage itself."""
    at = getattr(link, "terms_at", None)
    return link if at is None else at(q1, q2)


def _label(key):
    (arrangement, role), quantity = key
    return f"{_NAMES[role]} {quantity} ({arrangement})", _QUANTITIES[quantity]


def _breaks(chain, extra=()) -> np.ndarray:
    """:func:`hymac.analysis.quadrature.chain_breaks` (kept for the path chain)."""
    return chain_breaks(chain, extra)


def exact_figures(chain: TwoInputChain, requirements: dict) -> tuple[dict, dict]:
    """The drives' extremes, jumps and cycle integrals of the motion, and the flywheel's.

    Parameters
    ----------
    chain : TwoInputChain
    requirements : dict
        ``{(arrangement, role): DriveRequirement}`` on the samples.

    Returns
    -------
    (dict, dict)
        ``{(arrangement, role): DriveRequirement}`` with ``extremes``, ``jumps`` and
        ``integrals`` of the motion, and the flywheel's ``mean_power_W``,
        ``energy_fluctuation_J`` with their bounds (``mean_power_bound_W``,
        ``energy_fluctuation_bound_J``).
    """
    sampled = {}
    for key, r in requirements.items():
        for q in _QUANTITIES:
            sampled[(key, q)] = np.asarray(getattr(r, q), float)
    n = chain.t_s.size
    ranges, jumps = function_extremes(chain, sampled, f"{n} points a cycle", _label)
    integrals, flywheel = drive_integrals(chain, list(requirements),
                                          flywheel=("hybrid", "constant_speed_motor"))
    out = {}
    for key, r in requirements.items():
        ext = {q: ranges[(key, q)] for q in _QUANTITIES}
        jj = [j for q in ("acceleration", "torque", "power") for j in jumps[(key, q)]]
        out[key] = replace(r, extremes=ext, jumps=jj, integrals=integrals[key])
    return out, flywheel
