"""The two-input orchestrator: from a designed output motion to the requirements of the
hybrid drive (constant-speed motor + servo) and of the same linkage driven by two servos.

Pipeline for one motion (``points`` equally spaced samples of one period)::

    profile x(t) --sample--> x, v, a
    q1 = crank1_start + w1 (t - t0)                      constant-speed crank, one turn a cycle
    --linkage.inverse--> q2, w2, a2                       servo crank (:mod:`.inverse`)
    --input_torques--> tau1, tau2 = M q'' + c - F u_q     Lagrange (:mod:`.base`)
    --drive_requirement--> motor torque = J n a + tau / n, motor speed = n w    (each drive)

The constant-speed crank turns at ``w1 = 2 pi / period`` (or ``constant_speed / n1`` when the
motion gives the motor speed).  *Hybrid*: a constant-speed motor with its flywheel on crank
1 and the servo on crank 2; the motor needs only the mean power if the flywheel stores the
fluctuation ``dE = max - min of the integral of (P1 - mean P1) dt``; the flywheel that
holds the speed within ``+-delta/2`` of ``w`` has ``J = dE / (delta w^2)`` on the motor
shaft (``delta`` = :data:`SPEED_FLUCTUATION`).  *Two servos*: the same linkage and motion
with a servo on each crank; the servo on crank 1 must then deliver ``P1`` itself.

*Path mode* (:func:`analyse_path_two_input`, a five-bar's ``[paths]``): the coupler point is
kept on a closed path, the timing along it set by the constant-speed crank
(:func:`hymac.linkage.two_input.path.follow_path` gives q2 and the path position s); the
output columns ``x, v, a`` are then ``s - s(0)``, ``s'`` and ``s''`` along the path and no
process force acts.

Figures: every extreme, jump, energy, mean and RMS is the motion's
(:mod:`.two_input_exact`: the slider-crank's extremes machinery and a Gauss-Kronrod
quadrature with its bound; the differential machine's by :mod:`.two_input_differential`,
``hymac analyse``'s crank, sampled where a dwell singularity leaves them unbounded), for a path too: the path followed at any time
(:class:`~hymac.linkage.two_input.path_follower.PathFollower`, :mod:`.two_input_path_exact`;
its breaks the knots of the path's spline and the edges of the passage fits' cores, an
extreme inside a core exact only to the fit's estimated error, else the samples' saying
why).  A path whose rank-loss passage no smooth fit joins keeps the samples' figures
(marked ``"sampled"``, the trapezoid rule stated) and a warning says why.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

from hymac._validate import COMMAND_LIMITS
from hymac.analysis.requirements import DriveRequirement, drive_requirement
from hymac.analysis.two_input_balance import (energy_balance, graded_flywheel, jump_energies,
                                              velocity_jumps, with_jump_energies)
from hymac.analysis.two_input_differential import DifferentialChain, differential_figures
from hymac.analysis.two_input_exact import TwoInputChain, exact_figures
from hymac.analysis.two_input_margins import motion_margins, servo_angle_range
from hymac.analysis.two_input_path_exact import PathChain, path_figures
from hymac.analysis.two_input_path_interpolation import interpolation_bound
from hymac.errors import FeasibilityError, InputError
from hymac.linkage.two_input.base import InputTorques, TwoInputMotion, input_torques
from hymac.linkage.two_input.machine import TwoInputMachine
from hymac.linkage.two_input.path import ClosedPath, follow_path
from hymac.linkage.two_input.path_follower import PathFollower
from hymac.linkage.two_input.singularity import (DEFAULT_MARGIN, event_warnings,
                                                 singularity_events)

__all__ = ["TwoInputAnalysis", "TwoInputResult", "analyse_two_input", "motion_selection", "peak", "analyse_motion_two_input",
           "analyse_path_two_input", "SPEED_FLUCTUATION", "MAX_POINTS", "RATIO_DEFINITION"]

#: Speed fluctuation (max - min)/mean allowed on the constant-speed motor for the flywheel.
SPEED_FLUCTUATION = 0.05
#: Largest number of samples per cycle (``hymac._validate.COMMAND_LIMITS``, the one place
#: the study reader reads it from too).
MAX_POINTS = COMMAND_LIMITS[("two-input", "--points")][1]


@dataclass(frozen=True)
class TwoInputAnalysis:
    """Everything computed for one motion (arrays on ``points`` samples, end point excluded).

    Attributes
    ----------
    name : str
    t, x, v, a : ndarray
        Designed output motion. [s, m, m/s, m/s^2]
    force : ndarray
        Process force on the output along +u. [N]
    motion : TwoInputMotion
        Crank motions (``q1`` constant speed, ``q2`` servo).
    torques : InputTorques
        Crank torques. [N m]
    hybrid : dict
        ``"constant_speed_motor"``, ``"servo"``: :class:`DriveRequirement`; their energies
        hold their impulse work at :attr:`velocity_jumps`
        (:func:`.two_input_balance.with_jump_energies`).
    two_servo : dict
        ``"servo_1"`` (crank 1), ``"servo_2"`` (crank 2), with the same impulse shares.
    flywheel : dict
        ``energy_fluctuation_J``, ``inertia_kg_m2`` (on the motor shaft for
        :data:`SPEED_FLUCTUATION`), ``mean_power_W`` (a velocity jump's impulse work
        included, ``jump_work_J`` of it).
    events : list of SingularityEvent
    warnings : list of str
    output_origin : float
        The origin the output was measured from. [m]
    follows_design : bool
        The machine repeats its designed cycle: the servo crank returns to its start after
        one cycle and (a path) the point goes a whole number of times round the path.  When
        False, :attr:`repeat_problem` says why, and the periodic figures -- the verdict, the
        mean power and the flywheel -- are not given (:meth:`verdict`,
        :meth:`TwoInputResult.summary`).
    repeat_problem : str
        Why the cycle does not repeat ('' when it does).
    velocity_jumps : tuple of VelocityJump
        Where the input rates jump (:func:`.two_input_balance.velocity_jumps`): the
        impulsive energy no sampled or integrated torque contains, each input's share in
        its energies and mean power, stated in :meth:`power_flow`.
    angles_at : callable or None
        ``angles_at(t) -> (q1, q2)`` at any time, the analysis' chain (the differential's:
        its split of the crank angle; None: a path kept on its samples): the margins'
        refinement (:meth:`margins`).
    chain : object or None
        The analysis at any time (:class:`~.two_input_exact.TwoInputChain` or its
        differential and path kinds; None: the samples only): the energy balance's net
        energies where the figures are the samples' (:meth:`energy_balance`).
    interpolation : dict or None
        Path mode: the bound of the points' interpolation error's effect on the figures
        (:func:`~.two_input_path_interpolation.interpolation_bound`); None: no path of
        points, or not asked for.
    """

    name: str
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    force: np.ndarray
    motion: TwoInputMotion
    torques: InputTorques
    hybrid: dict
    two_servo: dict
    flywheel: dict
    events: list
    warnings: list
    output_origin: float
    linkage: object = None
    path: object = None
    follows_design: bool = True
    repeat_problem: str = ""
    velocity_jumps: tuple = ()
    angles_at: object = None
    chain: object = None
    interpolation: dict | None = None

    @property
    def period(self) -> float:
        return float(self.t[1] - self.t[0]) * len(self.t)

    def columns(self) -> dict:
        """The time histories of the analysis as named columns, SI units in the names (the
        CSV of ``hymac two-input`` and ``hymac.to_dataframe``): time, the output and its
        process force, both crank angles and rates, the crank torques (Lagrange), and the
        motor torques and powers of the hybrid (constant-speed motor ``cs_motor``, servo)
        and of the two-servo drive's crank-1 servo (``servo1``). [s, m, N, rad, N m, W]"""
        h, s = self.hybrid, self.two_servo
        mo, tq = self.motion, self.torques
        return {"t_s": self.t, "u_m": self.x, "v_m_s": self.v, "a_m_s2": self.a,
                "force_N": self.force, "q1_rad": mo.q1, "w1_rad_s": mo.w1, "q2_rad": mo.q2,
                "w2_rad_s": mo.w2, "a2_rad_s2": mo.a2, "crank1_torque_Nm": tq.tau1,
                "crank2_torque_Nm": tq.tau2,
                "cs_motor_torque_Nm": h["constant_speed_motor"].torque,
                "cs_motor_power_W": h["constant_speed_motor"].power,
                "servo_torque_Nm": h["servo"].torque, "servo_power_W": h["servo"].power,
                "servo1_torque_Nm": s["servo_1"].torque, "servo1_power_W": s["servo_1"].power}

    def comparison(self) -> dict:
        """The comparison table: each servo of each drive option, and the ratios.

        ``hybrid.servo`` is the hybrid's one servo (crank 2; the constant-speed motor on
        crank 1 needs the mean power only).  ``two_servo.servo_1`` and ``two_servo.servo_2``
        are the two servos of the same linkage driven by two servos, each with its own
        figures (a peak torque, speed or RMS torque is one motor's, never the largest of
        two); ``servo_2`` is the hybrid's servo itself (same crank, motion and torque), so
        the two options differ by servo 1, which the hybrid replaces by its constant-speed
        motor and flywheel.  ``two_servo.total``: what adds over the two servos, the
        installed peak power (the sum of each servo's peak ``|P|``) and the energies.
        ``ratio``: the hybrid's servo over the two-servo machine's total, for the figures
        that add (:data:`RATIO_DEFINITION`).  Peaks are the motion's (:func:`peak`).
        [N m, rad/s, W, J]
        """
        def fig(r):
            return {"peak_torque_Nm": peak(r, "torque"), "peak_speed_rad_s": peak(r, "speed"),
                    "peak_power_W": peak(r, "power"), "rms_torque_Nm": float(r.torque_rms),
                    "energy_motoring_J": float(r.energy_motoring),
                    "energy_regenerating_J": float(r.energy_regenerating)}

        def total(figs):
            return {"installed_peak_power_W": sum(f["peak_power_W"] for f in figs),
                    "energy_motoring_J": sum(f["energy_motoring_J"] for f in figs),
                    "energy_regenerating_J": sum(f["energy_regenerating_J"] for f in figs)}
        h = fig(self.hybrid["servo"])
        s1, s2 = fig(self.two_servo["servo_1"]), fig(self.two_servo["servo_2"])
        hyb = {"servos": 1, "servo": h, "total": total([h])}
        two = {"servos": 2, "servo_1": s1, "servo_2": s2, "total": total([s1, s2])}
        ratio = {k: (v / two["total"][k] if two["total"][k] else None)
                 for k, v in hyb["total"].items()}
        return {"hybrid": hyb, "two_servo": two, "ratio": ratio,
                "ratio_definition": RATIO_DEFINITION}

    def verdict(self) -> str:
        """The comparison in one sentence (:meth:`comparison`); a machine that does not
        repeat its cycle (``follows_design`` False) is not rated: its mean power, flywheel
        and the comparison of a periodic duty do not exist."""
        if not self.follows_design:
            return (f"not rated: {self.repeat_problem}; the machine does not repeat its "
                    "cycle, so there is no periodic duty to compare, no mean power and no "
                    "flywheel (the figures are of this one cycle only)")
        c = self.comparison()
        r = c["ratio"]["installed_peak_power_W"]
        fly = self.flywheel
        if r is None:
            return "no servo power is needed by either drive"
        better = "hybrid" if r < 1.0 else "two servos"
        return (f"{better}: the hybrid's servo needs {100 * r:.3g} % of the installed peak "
                f"servo power of two servos ({c['hybrid']['total']['installed_peak_power_W']:.4g} W "
                f"against {c['two_servo']['total']['installed_peak_power_W']:.4g} W: servo 1 "
                f"{c['two_servo']['servo_1']['peak_power_W']:.4g} W + servo 2 "
                f"{c['two_servo']['servo_2']['peak_power_W']:.4g} W); its "
                f"constant-speed motor, with a flywheel of {fly['inertia_kg_m2']:.3g} kg m^2 "
                f"on its shaft ({100 * SPEED_FLUCTUATION:.3g} % speed fluctuation), "
                f"{self.power_flow()}")

    def mean_powers(self) -> dict:
        """The mean powers over the cycle into the machine: ``constant_speed_motor`` and
        ``servo`` (each drive's shaft power, the flywheel's mean) and ``process`` (the
        process force's power on the output, ``F v``), which close the energy balance of a
        repeating cycle: kinetic and potential energy (gravity) return to their start, so
        ``P_cs + P_servo + P_process = 0``; ``process`` is taken from that balance (exact
        to the drives' figures), 0 when no process force acts. [W]"""
        # the velocity jumps' impulse work included (the flywheel's mean holds the motor's,
        # the servo's energies its own: two_input_balance.with_jump_energies)
        p_cs = float(self.flywheel["mean_power_W"])
        sv = self.hybrid["servo"]
        p_sv = float(sv.energy_motoring - sv.energy_regenerating) / self.period
        loaded = bool(np.any(np.asarray(self.force) != 0.0))
        return {"constant_speed_motor": p_cs, "servo": p_sv,
                "process": -(p_cs + p_sv) if loaded else 0.0}

    def margins(self) -> dict:
        """The least transmission angles [rad] and the servo's leverage ratio [-] of the
        motion, refined between the samples where :attr:`angles_at` is given
        (:func:`.two_input_margins.motion_margins`)."""
        return motion_margins(self.linkage, self.angles_at, self.t, self.motion.q1,
                              self.motion.q2, self.period)

    def energy_balance(self) -> dict:
        """The cycle's energy balance, the velocity jumps' impulsive energy included
        (:func:`.two_input_balance.energy_balance`). [J]"""
        return energy_balance(self, self.velocity_jumps)

    def power_flow(self) -> str:
        """What the constant-speed motor does on the mean, the energy of the velocity jumps
        (:attr:`velocity_jumps`) and, when the energy balance closes
        (:meth:`energy_balance`) and the motor absorbs power (regenerates), which of the
        others drives it: the servo through the linkage, the process on the output, or
        both.  A balance that does not close is said open by its residual, and no cause is
        named."""
        p = self.mean_powers()
        bal = self.energy_balance()
        T, tol = self.period, bal["tolerance"]
        mean = bal["constant_speed_motor"] / T
        if abs(bal["constant_speed_motor"]) <= tol:
            text = f"needs no mean power (0 to within {tol:.2g} J a cycle)"
        else:
            text = (f"supplies a mean {mean:.4g} W" if mean > 0
                    else f"absorbs a mean {-mean:.4g} W")
        if bal["net_energies"]:
            text += " (the motion's, by a quadrature graded toward the dwell singularities"
            if "mean_power_bound_W" not in self.flywheel:     # the flywheel's the samples'
                text += f"; the samples' mean, {p['constant_speed_motor']:.4g} W, is not"
            text += ")"
        if self.velocity_jumps:
            when = ", ".join(f"{j.time * 1e3:.4g}" for j in self.velocity_jumps)
            text += (f", the work of its torque impulse at the velocity jump at t = {when} ms "
                     f"included ({bal['jumps_constant']:.4g} J a cycle; the servo's impulse, "
                     f"{bal['jumps_servo']:.4g} J, is in the servo's energies; together they "
                     f"add {bal['jumps']:.4g} J to the kinetic energy; no sampled torque "
                     "contains them)")
        if not bal["closes"]:
            return (text + "; the energy balance of these figures (drives, process"
                    + (", velocity jumps" if self.velocity_jumps else "")
                    + f") is open by {bal['residual']:.3g} J a cycle ("
                    + (f"more than their error, {tol:.2g} J" if bal["bounded"]
                       else "the energies are the samples', without an error bound")
                    + "), so no flow between the drives is named")
        if bal["constant_speed_motor"] >= -tol:
            return text
        # the sources, each with its impulse work: a source within the balance's error is
        # not a flow
        by = []
        if bal["servo"] > tol:
            by.append(f"the servo drives it through the linkage, supplying a mean "
                      f"{bal['servo'] / T:.4g} W")
        if bal["process"] > tol:
            by.append(f"the process drives the output, delivering a mean "
                      f"{bal['process'] / T:.4g} W")
        return (text + ": " + (" and ".join(by) if by else "the power it takes back has no "
                               "source in the figures"))


#: What ``comparison()["ratio"]`` means (the summary carries it beside the ratios).
RATIO_DEFINITION = ("the hybrid's one servo over the two-servo machine's total (servo 1 + "
                    "servo 2), for the figures that add: the installed peak power (the sum of "
                    "each servo's peak |P|) and the energies; the hybrid's servo is the "
                    "two-servo machine's servo 2 (same crank, motion and torque), so per-servo "
                    "figures compare equal and are listed, not divided")


@dataclass(frozen=True)
class TwoInputResult:
    """Result of :func:`analyse_two_input`."""

    machine: TwoInputMachine
    motions: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """The content of ``summary.json`` (``summary.schema.json``): per motion
        ``arrangements.hybrid`` (``servo`` on crank 2, ``constant_speed_motor`` on crank 1 and
        its ``flywheel``) and ``arrangements.two_servo`` (the same ``servo`` on crank 2,
        ``servo_1`` on crank 1), each drive by :meth:`DriveRequirement.metrics` under the
        names of ``hymac analyse``; then the comparison, the verdict and the singularities."""
        out = {"rig": {"name": self.machine.name, "kind": self.machine.kind,
                       "source": self.machine.source}, "motions": {}}
        for name, m in self.motions.items():
            fly = m.flywheel
            hybrid = {"constant_speed_rad_s": float(fly["motor_speed_rad_s"]),
                      "follows_design": bool(m.follows_design),
                      "servo": m.hybrid["servo"].metrics(),
                      "constant_speed_motor": m.hybrid["constant_speed_motor"].metrics()}
            if m.follows_design:      # a cycle that does not repeat has no mean or flywheel
                hybrid["flywheel"] = {"mean_power_W": float(fly["mean_power_W"]),
                                   "jump_work_J": float(fly.get("jump_work_J", 0.0)),
                                   "energy_fluctuation_J": float(fly["energy_fluctuation_J"]),
                                   "inertia_kg_m2": float(fly["inertia_kg_m2"]),
                                   "speed_fluctuation": SPEED_FLUCTUATION,
                                   **{k: float(fly[k]) for k in ("mean_power_bound_W",
                                                                 "energy_fluctuation_bound_J")
                                      if k in fly}}
            two = {"constant_speed_rad_s": 0.0,                           # no such motor
                   "follows_design": bool(m.follows_design),
                   "servo": m.two_servo["servo_2"].metrics(),
                   "servo_1": m.two_servo["servo_1"].metrics()}
            out["motions"][name] = {
                "period_s": m.period, "points": int(len(m.t)),
                "output_origin_m": m.output_origin,
                "servo_angle_rad": servo_angle_range(m),
                "arrangements": {"hybrid": hybrid, "two_servo": two},
                "comparison": m.comparison(), "verdict": m.verdict(),
                "follows_design": bool(m.follows_design),
                **({} if m.follows_design else {"repeat_problem": m.repeat_problem}),
                **({} if m.interpolation is None
                   else {"path_interpolation_bound": m.interpolation}),
                "singularities": [e.__dict__ for e in m.events],
                "transmission_angle_min_deg": {
                    k: math.degrees(v) for k, v in m.margins()["transmission"].items()},
                "warnings": list(m.warnings),
            }
        return out


def peak(req: DriveRequirement, quantity: str) -> float:
    """The largest magnitude of a drive's ``"torque"``, ``"speed"``, ``"acceleration"`` or
    ``"power"`` over the cycle: the motion's extreme where the analysis has it
    (:attr:`DriveRequirement.extremes`), else the samples'. [SI unit of the quantity]"""
    r = req.range(quantity)
    if r is None:
        return float(np.max(np.abs(getattr(req, quantity))))
    return max(abs(float(r.min.value)), abs(float(r.max.value)))


def _requirement(name, t, motion_q, motion_w, motion_a, tau, drive) -> DriveRequirement:
    n = drive.reduction
    return drive_requirement(name, t, n * motion_q, n * motion_w, n * motion_a, tau,
                             drive.inertia, 1.0 / n)


#: The differential's own dwell warnings (:meth:`DifferentialLinkage.inverse`), which a
#: finding of :func:`_dwell_findings` at the same dead centre and time replaces.
_DWELL = re.compile(r"at t = (?P<t>[-+0-9.eE]+) ms the slider (?P<verb>comes to rest at|"
                    r"leaves, from rest,) the (?P<where>.*?) dead centre")


def _dwell_findings(link, spec, motion, step):
    """``(findings, motion)``: ``hymac analyse``'s findings at the slider's dead centres
    (:mod:`.feasibility`: a dwell met with non-zero jerk, a speed step at a dead centre, and
    the cure) for the slider-crank behind a differential (none for another linkage), and
    ``motion`` without its own dwell warnings that a finding at the same dead centre,
    within 1.5 sample ``step`` [s], says more fully."""
    from hymac.linkage.slider_crank import SliderCrank
    from hymac.linkage.two_input.differential import DifferentialLinkage
    if not isinstance(link, DifferentialLinkage) or not isinstance(link.linkage, SliderCrank):
        return [], motion
    from hymac.analysis.feasibility import cure_text, dead_centre_speed_steps, dwell_singularities
    knots = dwell_singularities(spec.profile, link.linkage.stroke)
    out = [k.describe() for k in knots]
    out += [k.describe() for k in dead_centre_speed_steps(spec.profile, link.linkage)]

    def said(w):
        m = _DWELL.match(w)
        return m is not None and any(
            abs(float(m["t"]) * 1e-3 - k.time) <= 1.5 * step and m["where"] == (
                "bottom (x = 0)" if k.dead_centre == "outer" else "top (x = stroke)")
            and (m["verb"] == "comes to rest at") == (k.side == "arriving") for k in knots)

    kept = [w for w in motion.warnings if not said(w)]
    if len(kept) != len(motion.warnings):
        motion = replace(motion, warnings=kept)
    return out + (["cure: " + cure_text()] if knots else []), motion


#: The inverse's branch-change warning (:func:`hymac.linkage.two_input.inverse.solve_servo`),
#: which a designed position jump at the same time explains instead.
_BRANCH = re.compile(r"the servo angle jumps by \S+ rad at t = (?P<t>[-+0-9.eE]+) ms: the "
                     r"solution changed branch")


def _jump_findings(link, spec, motion, step):
    """``(findings, motion)``: the designed output's jumps at the knots
    (:func:`.feasibility.jump_findings`, the slider-crank's findings), and ``motion``
    without the inverse's branch-change warning within 1.5 sample ``step`` [s] of a position
    jump (periodically): the servo angle jumps there because the output does."""
    from hymac.analysis.feasibility import jump_findings
    prof = spec.profile
    found = jump_findings(prof, "output", getattr(link, "output_unit", "m"), "servo")
    at = [d.time for d in prof.discontinuities() if d.order == 0]

    def said(w):
        m = _BRANCH.match(w)
        return m is not None and any(
            abs(math.remainder(float(m["t"]) * 1e-3 - tk, prof.period)) <= 1.5 * step
            for tk in at)

    kept = [w for w in motion.warnings if not said(w)]
    return found, (motion if len(kept) == len(motion.warnings)
                   else replace(motion, warnings=kept))


def analyse_motion_two_input(machine: TwoInputMachine, spec, points: int = 360,
                             margin: float = DEFAULT_MARGIN) -> TwoInputAnalysis:
    """Analyse one :class:`~hymac.motion.spec.MotionSpec` on ``machine`` (module docstring)."""
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) \
            or not 16 <= points <= MAX_POINTS:
        raise InputError("points", points, f"must be a whole number in [16, {MAX_POINTS}]")
    profile = spec.profile
    period = profile.period
    t = profile.knot_times[0] + np.arange(points + 1) * (period / points)
    # a linkage that takes them (the differential's slider-crank) gets the dead-centre-exact
    # samples of ``hymac analyse``; the output's origin by the protocol's measured_from
    exact = bool(getattr(machine.linkage, "exact_samples", False))
    s = profile.evaluate_split(t, wrap=True) if exact else profile.evaluate(t, wrap=True)
    gaps = {"j": s.j, "x_ref": s.ref, "dx": s.dx, "snap": s.snap} if exact else {}
    n1 = machine.constant_speed_drive.reduction
    w1 = 2.0 * math.pi / period if spec.constant_speed is None else spec.constant_speed / n1
    q1 = machine.crank1_start + w1 * (s.t - s.t[0])
    try:
        link = machine.linkage.measured_from(machine.crank1_start, machine.crank2_start,
                                             float(s.x[0]))
    except InputError as e:
        if e.field != "crank2_start":
            raise
        raise InputError(f"{machine.kind}.crank2_start", machine.crank2_start,
                         "the linkage does not assemble at the start angles") from None
    origin = float(link.output_origin)
    try:
        motion = link.inverse(s.t, s.x, s.v, s.a, q1, np.full_like(q1, w1), np.zeros_like(q1),
                              machine.crank2_start, **gaps)
    except FeasibilityError as e:
        if e.field != "motion":
            raise
        raise _named(e, machine, spec.name, spec.profile) from None
    force = (np.zeros_like(s.t) if spec.load is None
             else np.asarray(spec.load(s.t, s.x, s.v), float))
    # the motion's extremes and integrals by the two-input chain (a Newton solve of the
    # servo angle at any time) for the planar linkages; the differential's servo angle,
    # singular for that solve at the slider-crank's dead centres (du/dq2 = 0), by its
    # linear split of the crank angle hymac analyse evaluates (.two_input_differential)
    jumps, motion = _jump_findings(link, spec, motion, period / points)
    findings, motion = _dwell_findings(link, spec, motion, period / points)
    from hymac.analysis.load_band import band_findings
    findings = jumps + findings + band_findings(spec)
    a = _requirements(machine, link, spec.name, period, points, margin, motion, s.t, s.x,
                      s.v, s.a, force, origin, w1, warnings=findings, spec=spec,
                      differential=exact)
    jumps = tuple(velocity_jumps(a, spec, machine))
    if jumps and a.chain is not None and a.follows_design:
        # the constant-speed crank's impulse at each jump comes out of its flywheel: its
        # mean power and energy fluctuation hold the impulse's work (graded_flywheel)
        fly = graded_flywheel(a.chain, [(j.time, j.work_constant) for j in jumps])
        wm = float(a.flywheel["motor_speed_rad_s"])
        fly.update(inertia_kg_m2=fly["energy_fluctuation_J"] / (SPEED_FLUCTUATION * wm * wm),
                   motor_speed_rad_s=wm)
        a = replace(a, flywheel=fly)
    if jumps:
        # each input's energies hold its impulse work (two_input_balance.jump_energies):
        # the hybrid's motor and servo, and the two-servo machine's servos on the same
        # cranks with the same motion (servo 1 held at the motor's speed)
        share = jump_energies(jumps)
        cs, sv = share["constant_speed_motor"], share["servo"]
        a = replace(a, hybrid={**a.hybrid,
                               "servo": with_jump_energies(a.hybrid["servo"], *sv),
                               "constant_speed_motor": with_jump_energies(
                                   a.hybrid["constant_speed_motor"], *cs)},
                    two_servo={**a.two_servo,
                               "servo_1": with_jump_energies(a.two_servo["servo_1"], *cs),
                               "servo_2": with_jump_energies(a.two_servo["servo_2"], *sv)})
    return replace(a, velocity_jumps=jumps)


def _segment_field(e: FeasibilityError, profile, unit: str):
    """``(field, value)`` of the segment value that puts the output out of reach where the
    inverse kinematics failed (``e.time``, ``e.reach``): the end position (``x0``, ``x1``,
    a dwell's ``x``) of the segment at that time lying outside the output's range, e.g.
    ``("motions.lift.segments[0].x1", "600 mm")``; None when unknown (no segment there, no
    range, or both ends inside it: the segment's path leaves the range between them)."""
    t, reach = getattr(e, "time", None), getattr(e, "reach", (None, None))
    segments = getattr(profile, "segments", None)
    if t is None or reach[0] is None or not segments:
        return None
    t0 = segments[0].t0
    t = t0 + (t - t0) % profile.period
    seg = next((g for g in segments if g.t0 <= t <= g.t1), None)
    if seg is None:
        return None
    lo, hi = reach
    tol = 1e-9 * max(abs(lo), abs(hi), 1e-9)
    for key in ("x1", "x0", "x"):
        v = getattr(seg, key, None)
        if isinstance(v, float) and not lo - tol <= v <= hi + tol:
            shown = f"{v * 1e3:.6g} mm" if unit == "m" else f"{v:.6g} {unit}"
            return f"{seg.name}.{key}", shown
    return None


def _named(e: FeasibilityError, machine: TwoInputMachine, name: str,
           profile=None) -> FeasibilityError:
    """The inverse kinematics' refusal of ``motion`` under the fields the user wrote: the
    segment value that puts the output out of its range (:func:`_segment_field`:
    ``motions.lift.segments[0].x1 = '600 mm'``, the time in the message) or else the
    motion's table ``motions.NAME`` (the time where it fails as the value), and the
    machine's fields that decide what the output can reach."""
    loop = getattr(machine.linkage, "loop", machine.linkage)
    kind = machine.kind
    named = _segment_field(e, profile, getattr(machine.linkage, "output_unit", "m"))
    field, value, constraint = ((f"motions.{name}", e.value, e.constraint) if named is None
                                else (*named, f"at {e.value} {e.constraint}"))
    return FeasibilityError(
        field, value,
        f"{constraint} [with {kind}.assembly = {getattr(loop, 'assembly', '?')}, "
        f"{kind}.crank1_start = {math.degrees(machine.crank1_start):.6g} deg and "
        f"{kind}.crank2_start = {math.degrees(machine.crank2_start):.6g} deg as given: the "
        f"other assembly mode, the link lengths or the motion may change this]")


def analyse_path_two_input(machine: TwoInputMachine, spec, points: int = 360,
                           margin: float = DEFAULT_MARGIN,
                           interpolation: bool = True) -> TwoInputAnalysis:
    """Analyse one :class:`~hymac.linkage.two_input.path.PathSpec` on ``machine`` (path mode
    of the module docstring): the servo motion that keeps the output point on the path, and
    the same requirements as :func:`analyse_motion_two_input`; with ``interpolation`` and a
    path of points whose figures are the motion's, the bound of the points' interpolation
    error's effect on them (:func:`~.two_input_path_interpolation.interpolation_bound`,
    the analysis' ``interpolation``; False: None, about twice as fast)."""
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) \
            or not 16 <= points <= MAX_POINTS:
        raise InputError("points", points, f"must be a whole number in [16, {MAX_POINTS}]")
    period = spec.period
    n1 = machine.constant_speed_drive.reduction
    w1 = 2.0 * math.pi / period if spec.constant_speed is None else spec.constant_speed / n1
    q1s = machine.crank1_start if spec.crank1_start is None else spec.crank1_start
    q2s = machine.crank2_start if spec.crank2_start is None else spec.crank2_start
    t = np.arange(points + 1) * (period / points)
    q1 = q1s + w1 * t
    link = replace(machine.linkage, output_origin=0.0)
    if not bool(link.assembles(q1s, q2s)):
        raise InputError(f"paths.{spec.name}.crank2_start", round(math.degrees(q2s), 6),
                         f"the linkage does not assemble with crank1 at "
                         f"{math.degrees(q1s):.6g} deg and crank2 there [deg]")
    pm = follow_path(link, spec.path, t, q1, np.full_like(t, w1), np.zeros_like(t), q2s,
                     name=spec.name, allow_branch_change=spec.allow_branch_change)
    motion = pm.motion
    laps = (pm.s[-1] - pm.s[0]) / spec.path.length
    # a moderate overshoot of the spline beyond its points' polygon (path_shape)
    warnings, problems = list(getattr(spec.path, "shape_warnings", ())), []
    if abs(laps - round(laps)) > 1e-6 or round(laps) == 0:
        warnings.append(f"the point goes {laps:.4g} times round the path in a cycle (not a whole "
                        "number of laps, or back and forth): the path is not run as designed")
        problems.append(f"the point goes {laps:.4g} times round the path in a cycle")
        if spec.constant_speed is not None:
            # the crank turns 2 pi w1 / (2 pi / period) times a period
            warnings[-1] += (f" (constant_speed turns crank 1 {w1 * period / (2 * math.pi):.4g} "
                             "times a period: give a speed of one crank turn a period, "
                             f"{2 * math.pi / period * n1:.6g} rad/s = "
                             f"{60.0 / period * n1:.6g} rpm at the motor, or leave it out)")
    x = pm.s - pm.s[0]
    if pm.unrepaired:
        warnings.append(
            "the figures (extremes, energies, RMS torques, the flywheel) are the samples' "
            "(sampled, trapezoid): the rates next to the passage at t = "
            + ", ".join(f"{te * 1e3:.6g}" for te in pm.unrepaired)
            + " ms are ill-conditioned (no smooth fit joins its sides), so the motion "
            "between the samples cannot be evaluated there")
        follower = None
    else:
        follower = PathFollower(link, spec.path, pm)
    a = _requirements(machine, link, spec.name, period, points, margin, motion, t, x,
                      pm.s_dot, pm.s_ddot, np.zeros_like(t), 0.0, w1, warnings, "point",
                      follower=follower, problems=problems)
    bound = None
    if interpolation and follower is not None and isinstance(spec.path, ClosedPath):
        bound = interpolation_bound(a.chain, spec.path,
                                    (t, q1, w1, q2s, spec.allow_branch_change))
    return replace(a, path=spec.path, interpolation=bound)


def _requirements(machine, link, name, period, points, margin, motion, t, x, v, a, force,
                  origin, w1, warnings=(), output="coordinate", spec=None,
                  follower=None, problems=(), differential=False) -> TwoInputAnalysis:
    """Torques, drive requirements, singularities and the flywheel of a solved input motion
    (``points + 1`` samples, the last closing the cycle); ``output`` is what the motion
    prescribes, the coordinate ``u`` or (path mode) the point (:func:`singularity_events`).
    With the motion's ``spec`` or (a path) the path's ``follower``, the extremes, jumps and
    integrals are the motion's (:mod:`.two_input_exact`, :mod:`.two_input_path_exact`;
    ``differential``: the slider-crank behind a differential, :mod:`.two_input_differential`);
    without, the samples'.  ``problems``: why the motion does not repeat, found by the
    caller (a path not run a whole number of times); the servo's return is checked here, and
    either makes ``follows_design`` False."""
    tau = input_torques(link, motion, force)
    warnings = list(warnings)      # the motion's own: joined to its events' below
    problems = list(problems)
    drift = motion.q2[-1] - motion.q2[0]
    turns = drift / (2.0 * math.pi)
    if abs(turns - round(turns)) > 1e-6:
        problems.append(f"the servo crank drifts by {drift:.4g} rad a cycle")
        warnings.append(f"the servo crank does not return to its start after one cycle (it "
                        f"drifts by {drift:.4g} rad): the motion does not repeat; change "
                        "crank2_start, the phase crank1_start or the motion")
    cut = slice(0, points)
    tt = t[cut]
    m = _cut(motion, points)
    torques = InputTorques(*(np.asarray(getattr(tau, k))[cut] for k in
                             ("tau1", "tau2", "inertial1", "inertial2", "load1", "load2")))
    cs, sv = machine.constant_speed_drive, machine.servo_drive
    hybrid = {"constant_speed_motor": _requirement("constant_speed_motor", tt, m.q1, m.w1, m.a1,
                                                   torques.tau1, cs),
              "servo": _requirement("servo", tt, m.q2, m.w2, m.a2, torques.tau2, sv)}
    # two servos: crank 1 gets a servo like crank 2's (the servo drive's inertia per unit of
    # reduction squared, at the constant-speed drive's reduction)
    servo1 = replace(sv, reduction=cs.reduction)
    two = {"servo_1": _requirement("servo_1", tt, m.q1, m.w1, m.a1, torques.tau1, servo1),
           "servo_2": hybrid["servo"]}
    wm = cs.reduction * w1
    angles_at = chain = None
    if spec is not None or follower is not None:
        drives = {("hybrid", "constant_speed_motor"): (cs.reduction, cs.inertia),
                  ("hybrid", "servo"): (sv.reduction, sv.inertia),
                  ("two_servo", "servo_1"): (servo1.reduction, servo1.inertia)}
        sampled = {("hybrid", "constant_speed_motor"): hybrid["constant_speed_motor"],
                   ("hybrid", "servo"): hybrid["servo"], ("two_servo", "servo_1"): two["servo_1"]}
        if follower is None:
            # the differential's slider-crank: its crank angle as hymac analyse evaluates it
            chain = (DifferentialChain if differential else TwoInputChain)(
                link, spec, m, drives, machine.crank1_start, w1)
            angles_at = chain.angles
        else:
            chain = PathChain(link, follower, drives)

            def angles_at(s, chain=chain):
                st = chain.state(np.asarray(s, float))
                return st.q1, st.q2
    # the singular configurations, located on the motion where its chain evaluates it
    events = singularity_events(link, m, margin, periodic=True, output=output,
                                angles_at=angles_at)
    warnings = event_warnings(events, motion.warnings, True, tt) + warnings
    if chain is not None:
        if follower is None:
            figures = differential_figures if differential else exact_figures
            reqs, flywheel = figures(chain, sampled)
        else:
            reqs, flywheel, notes = path_figures(chain, sampled, f"{points} samples")
            for te, note in notes:          # each joined to its passage's warning
                tag = f"t = {te * 1e3:.6g} ms"
                k = next((i for i, w in enumerate(warnings)
                          if "path follower" in w and tag in w), None)
                if k is None:
                    warnings.append(note)
                else:
                    warnings[k] = f"{warnings[k]}; {note}"
        hybrid = {"constant_speed_motor": reqs[("hybrid", "constant_speed_motor")],
                  "servo": reqs[("hybrid", "servo")]}
        two = {"servo_1": reqs[("two_servo", "servo_1")], "servo_2": hybrid["servo"]}
        # findings: the hybrid servo's torque and power jumps, one line per time (every
        # drive's jumps are in its DriveRequirement.jumps), as the slider-crank's analysis
        every = [j for j in hybrid["servo"].jumps if j.quantity.startswith(("servo torque",
                                                                            "servo power"))]
        # (worded "steps": "jumps" in a warning is the servo angle's branch change, which
        # the design study refuses)
        knots = np.asarray(chain.knot_times)
        for tk in sorted({j.time for j in every}):
            here = [j for j in every if j.time == tk]
            where = (getattr(chain, "knot_text", None) or _step_cause(spec, tk, knots, period))
            warnings.append(f"at t = {tk * 1e3:.6g} ms ({where}) " + "; ".join(
                f"the {j.quantity} steps {j.left:.6g} -> {j.right:.6g} {j.unit}" for j in here)
                + ": the extremes there are one-sided limits (exact)")
        if chain.unresolved:
            warnings.append(f"the servo crank could not be solved at {chain.unresolved} of "
                            "the points between the samples where the extremes and integrals "
                            "are taken" + (" (the output point not on the path, or off the "
                                           "sampled branch)" if follower is not None else "")
                            + ": take more --points")
    else:
        p1 = hybrid["constant_speed_motor"].power
        mean = float(np.mean(p1))
        e = np.cumsum(p1 - mean) * (period / points)
        flywheel = {"mean_power_W": mean, "energy_fluctuation_J": float(np.max(e) - np.min(e))}
    flywheel.update(inertia_kg_m2=flywheel["energy_fluctuation_J"] / (SPEED_FLUCTUATION * wm * wm),
                    motor_speed_rad_s=wm)
    return TwoInputAnalysis(name, tt, x[cut], v[cut], a[cut], force[cut], m, torques,
                            hybrid, two, flywheel, events, warnings, origin, link,
                            follows_design=not problems, repeat_problem="; ".join(problems),
                            angles_at=angles_at, chain=chain)


def _step_cause(spec, tk: float, knots, period: float) -> str:
    """What makes the torque step at ``tk`` [s], for the warning: the process load switching
    on or off at a stroke's end (the output turns there, ``v`` changes sign, and the load
    acts on one stroke only) or reversing with the stroke, the output crossing a breakpoint
    of the load table, else a knot of the motion (its acceleration steps there).  The load's
    force is compared just before and after ``tk`` (``1e-7`` of the period either side,
    periodic), so a load step is named even where it falls on a knot, as the five-bar's
    ``lift`` at t = 0 and 200 ms: a rise load switching on and off at the rise's ends."""
    load = None if spec is None else spec.load
    if load is not None:
        t0 = float(knots[0])
        tt = t0 + np.mod(np.array([tk - 1e-7 * period, tk + 1e-7 * period]) - t0, period)
        ev = spec.profile.evaluate(tt)
        x, v = np.asarray(ev.x, float), np.asarray(ev.v, float)
        f = np.asarray(load(tt, x, v), float)
        knot = ""
        if np.any(np.abs(np.asarray(knots) - tk) <= 1e-9 * period):
            # the knot's own share: its acceleration step (beyond the O(1e-7) drift of a
            # continuous one over the two times), against the motion's largest
            a = np.asarray(ev.a, float)
            grid = spec.profile.evaluate(t0 + period * np.arange(256) / 256.0)
            if abs(a[1] - a[0]) > 1e-4 * float(np.max(np.abs(grid.a))):
                knot = ", at a knot of the motion where its acceleration steps"
        if f[0] != f[1]:
            turns = np.sign(v[0]) != np.sign(v[1]) or v[0] == 0.0 or v[1] == 0.0
            if not turns:
                return "the output crosses a breakpoint of the load table" + knot
            at = f"x = {float(spec.profile.evaluate(np.array([tk])).x[0]) * 1e3:.4g} mm"
            if f[0] != 0.0 and f[1] != 0.0:
                return (f"the output turns at {at}: the load reverses with the stroke, "
                        f"{f[0]:.4g} -> {f[1]:.4g} N{knot}")
            on = f[0] == 0.0
            return (f"the {load.stroke} stroke {'starts' if on else 'ends'}, the output "
                    f"turning at {at}: the {abs(f[1] if on else f[0]):.4g} N load switches "
                    f"{'on' if on else 'off'}{knot}")
    if np.any(np.abs(np.asarray(knots) - tk) <= 1e-9 * period):
        return "a knot of the motion"
    return "the output crosses a breakpoint of the load table"


def _cut(m: TwoInputMotion, n: int) -> TwoInputMotion:
    c = slice(0, n)
    return TwoInputMotion(m.t[c], m.q1[c], m.w1[c], m.a1[c], m.q2[c], m.w2[c], m.a2[c],
                          np.asarray(m.singular)[c], list(m.warnings))


def motion_selection(machine: TwoInputMachine, selection, field: str = "motions") -> list:
    """The motions and paths named by ``selection``: None or ``"all"`` (every motion and
    path), a comma list such as ``"press,drawing"`` or a sequence of names.  The rule of
    ``hymac analyse --motion``: an empty selection (``""``, ``","``, ``[]``), a name given
    twice or an unknown name raises :class:`InputError` naming ``field``."""
    known = list(machine.motions) + list(getattr(machine, "paths", {}) or {})
    if selection is None or (isinstance(selection, str) and selection.strip() == "all"):
        return known
    if isinstance(selection, str):
        names = [v.strip() for v in selection.split(",") if v.strip()]
    elif isinstance(selection, (list, tuple)) and all(isinstance(v, str) for v in selection):
        names = [v.strip() for v in selection]
    else:
        raise InputError(field, selection, "must be a motion or path name, a comma list, a "
                         "list of names or 'all'")
    if not names or not all(names):
        raise InputError(field, selection, f"must name at least one of {', '.join(known)} "
                         "(motions and paths) or 'all'")
    for n in names:
        if names.count(n) > 1:
            raise InputError(field, selection, f"names {n!r} twice")
        if n not in known:
            raise InputError(field, n, f"must be one of {', '.join(known)} (motions and "
                             "paths) or 'all'")
    return names


def analyse_two_input(machine: TwoInputMachine, motions: Sequence[str] | None = None,
                      points: int = 360, margin: float = DEFAULT_MARGIN,
                      progress: Callable[[str], None] | None = None) -> TwoInputResult:
    """Analyse ``motions`` (default all; the names of motions or of paths) of ``machine``;
    see the module docstring.

    Returns
    -------
    TwoInputResult
    """
    paths = getattr(machine, "paths", {}) or {}
    names = motion_selection(machine, motions, "motions")
    out = {}
    for n in names:
        if progress:
            progress(f"analysing {'path' if n in paths else 'motion'} {n}")
        out[n] = (analyse_path_two_input(machine, paths[n], points, margin) if n in paths
                  else analyse_motion_two_input(machine, machine.motions[n], points, margin))
    return TwoInputResult(machine, out)
