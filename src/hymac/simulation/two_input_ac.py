"""Closed loop of a hybrid two-input machine with the drives a machine builder buys today --
the slider-crank machine's (:mod:`hymac.simulation.drive_machine`): a squirrel-cage induction
motor on crank 1 (on the mains, or on an inverter holding the design speed) and a PMSM servo
with its drive's discrete cascade on crank 2.

Derivation (Lagrange; the drives' own equations as :mod:`hymac.simulation.drive_machine`).
Coordinates: the crank angles ``q = (q1, q2)`` [rad]; motor ``k`` turns at ``w_mk = n_k q_k'``
(``n_k`` motor speed / crank speed).  With the linkage's mass matrix ``M(q)`` [kg m^2] and
potential ``V(q)`` [J] (:mod:`hymac.linkage.two_input.base`)::

    L = 1/2 q'^T (M(q) + D) q' - V(q),     D = diag(J1, J2)                       [J]
    J1 = n1m^2 (J_cs + J_fw) + n1^2 (J_IM + J_fw,IM),   J2 = n2^2 (J_sv + J_R)   [kg m^2]

``J_cs``, ``J_sv`` the machine's drive inertias (``[constant_speed_drive]``,
``[servo_drive]``: what turns on the motor shafts besides the catalogue motors' rotors, at
the machine's reductions ``n1m``, ``n2``), ``J_fw`` the analysis' flywheel, ``J_IM``, ``J_R``
the catalogue rotors, ``J_fw,IM`` the ``[constant_drive]`` flywheel on the induction motor's
shaft.  The servo runs at the machine's reduction ``n2`` (the inverse analysis' feed-forward
is for it); the induction motor at ``n1`` = ``[constant_drive].gear_ratio``, default its
rated speed / the design crank speed (the slider-crank's rule: the motor at its rated point
on speed).  The generalised forces are the motor torques through the reductions and the
process force ``F`` [N] on the output ``u(q)`` [m]; Lagrange's equations give, with the
velocity terms ``c(q, q')`` of :mod:`hymac.linkage.two_input.base`::

    (M + D) q'' = (n1 T_e, n2 (k_T i_q - T_fe)) - c(q, q') - dV/dq + F du/dq        (A1)

The PMSM in its rotor-flux dq frame (peak values, ``L_d = L_q = L``, ``w_e = p n2 q2'``
[rad/s], ``k_T = 3/2 p psi_T`` [N m/A] from Kt, the back-EMF flux ``psi`` [V s] from Ke,
:mod:`hymac.drives.pmsm`; ``T_fe`` its iron-loss drag [N m], :mod:`.drive_kernel`)::

    L i_q' = v_q - R i_q - w_e (L i_d + psi),   L i_d' = v_d - R i_d + w_e L i_q   [V] (A2)

with ``v_q``, ``v_d`` held between the samples of the cascade
(:func:`~hymac.simulation.drive_kernel.cascade_sample`, gains by
:func:`hymac.drives.cascade.auto_tune` for the inertia ``(J2 + mean m22) / n2^2`` on the
motor): current PI with decoupling and the voltage limit ``V_dc / sqrt 3``, velocity PI
with anti-windup at the peak current, position P on the encoder's counts of the command
``n2 q2*(phi)`` -- the inverse analysis' servo motion as an electronic cam on ``phi = q1 -
q1(0)`` (:mod:`hymac.simulation.two_input`) -- with the velocity feed-forward ``n2 q2*'`` and
the current feed-forward ``(T_ff(phi) + J_R n2 q2*'') / k_T``, ``T_ff`` the analysis' servo
motor torque (an exact inverse-dynamics feed-forward where the slider-crank's drive is told
``J alpha`` only).  The induction motor (:mod:`hymac.drives.induction`) as a torque lag::

    tau T_e' = T*(w_m1) - T_e                                                   [N m/s] (A3)

``T*`` the Kloss torque of the slip ``(w_syn - w_m1) / w_syn`` on the mains (``tau`` the rotor
time constant), or on an inverter ``T* = Kp (n1 w_nom - w_m1) + Ki z``, ``z' = n1 w_nom -
w_m1``, limited to 0.9 T_k (``tau`` the current loop's lag, ``Kp = J_m w_c``, ``Ki = Kp
w_c / 4``, ``J_m = J1 / n1^2``).  On the mains the design speed's slip must lie on the
stable branch on the side of ``w_syn`` its mean torque puts it (:func:`mains_slip_check`):
below for a crank that takes power on average, above for a net-generating one, which the
odd Kloss curve runs as a generator on the mains (``s < 0``).

Energy: ``q'^T`` (A1), ``3/2 i^T`` (A2), ``q'^T (M q'' + c) = d/dt 1/2 q'^T M q'``::

    T_e w_field + 3/2 (v_q i_q + v_d i_d) = d/dt [T + V + 3/4 L (i_q^2 + i_d^2)]
        + T_e (w_field - w_m1) + 3/2 R (i_q^2 + i_d^2) + T_fe w_m2
        + 3/2 w_e (psi - psi_T) i_q - F u'                                          [W]

``T_e w_field`` the air-gap power (``w_field`` the synchronous speed, or on the inverter the
rotor speed plus the Kloss slip of the torque) and ``T_e (w_field - w_m1)`` the rotor's slip
(copper) loss; stator copper and iron losses of the induction motor are not modelled.  The
kernel (:mod:`.two_input_ac_kernel`) carries every power as a quadrature;
:func:`energy_balance` closes the balance over the last cycle and bounds its residual by the
change on halving the RK4 step (the control samples kept: the sampled-data system's exact
solution has no residual); through :func:`~hymac.simulation.two_input_machine.run_machine`
the balance is the last crank turn's, the half-step run cut at the same instants
(:func:`halved_records`, :func:`hymac.simulation.two_input_ac_energy.turn_energy`).

Mixed kinds (``constant_drive.kind = "dc"``): the thesis' dc shunt motor on crank 1 instead
of the induction motor, with the PMSM cascade on crank 2.  Its armature is the dc model's
(E2 of :mod:`hymac.simulation.two_input_dc`), ``L1 I1' = V1 - R1 I1 - Ke1 n1 q1'``, its torque
``n1 Kt1 I1`` on the crank, at the machine's ``[constant_speed_drive].reduction`` ``n1`` and the
armature voltage ``V1`` of :func:`~hymac.simulation.two_input_dc.design_dc_drives` (the mean
torque at the design speed); ``J1 = n1m^2 (J_cs + J_fw) + n1^2 J_fw,dc`` (the dc model's: the
rig's rotor is in the machine's drive inertia).  The kernel's dc branch
(:func:`~hymac.simulation.drive_kernel.constant_side`, ``CKIND`` 0) takes the crank-side
constants ``n1 Ke1``, ``n1 Kt1``.  In the energy balance its terminals' energy ``int V1 I1 dt``
replaces the air-gap energy, its copper loss ``R1 I1^2`` the slip loss and ``1/2 L1 I1^2``
joins the magnetic energy.

Integration: classical RK4, ``substeps`` steps a current-loop sample (at least 5 a fastest
time constant: the PMSM's ``L/R``, the dc armature's ``L1/R1``, the induction lag, the mains slip's ``J_m / (dT/dw)``, the
inverter's ``1/w_c``); the current-loop sample is ``period / n``, ``n`` = the drive's rate x
the period rounded up (the velocity and position loops every ``nv``, ``npos`` samples).
A process load's switches (:mod:`hymac.simulation.two_input_load`) are located inside each
RK4 step on the sample's held voltages (:mod:`hymac.simulation.two_input_switching`), and
``result.load_switches`` lists them.  The sampled cascade can dither the ram across the
speed's zero at a dwell: each reversal is a located switch (the press' ``dwell_press``:
about 235 a cycle at the bottom dead centre).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from hymac.drives.cascade import CascadeGains
from hymac.drives.induction import InductionMotor, kloss_torque, stator_current
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.drives.pmsm import PMSM
from hymac.errors import InputError, RuleWarning, without_rules
from hymac.simulation import drive_kernel as D
from hymac.simulation import two_input_ac_kernel as K
from hymac.simulation.drive_machine import DEFAULT_CATALOGUES, cascade_slots, drive_motor
from hymac.simulation.steps import BOUND_FACTOR
from hymac.simulation.two_input import MAX_EVENTS, SimulationResult, loop_setup
from hymac.simulation.two_input_ac_energy import DESIGN_PERIOD, ac_balance, ac_drive_results, \
    energy_grid, periodic_warning, stored_energy
from hymac.simulation.two_input_kernel import CONTROL_FIELDS, N_EVENT_FIELDS
from hymac.simulation.two_input_dc import run_switches

__all__ = ["ACSetup", "ac_setup", "simulate_two_input_ac", "energy_balance", "stored_energy",
           "halved_records", "period_bound", "mains_slip_check", "default_gear_ratio",
           "MAX_AC_SUBSTEPS", "ROTOR_SHARE_LIMIT", "INERTIA_RATIO_BAND", "rotor_fit",
           "turn_rotor_fit", "rotor_mismatch", "BREAKDOWN_RULE", "ROTOR_FIT_RULE",
           "MAX_AC_SAMPLES", "MAX_AC_STEPS", "BOUND_FACTOR", "DEFAULT_CATALOGUES"]

#: Most RK4 steps per current-loop sample.
MAX_AC_SUBSTEPS = 256
#: Most current-loop samples per cycle.
MAX_AC_SAMPLES = 400_000
#: Most RK4 steps per cycle (samples x substeps).
MAX_AC_STEPS = 2_000_000
#: Largest share of the servo's simulated peak torque that may go into accelerating its own
#: rotor (peak of ``J_R n2 q2''`` over peak of ``k_T i_q``) before the run warns: above one
#: half the motor spends more of its peak torque turning itself than turning the machine --
#: it is oversized, and a smaller motor or a higher reduction does the work with less
#: torque (:func:`rotor_fit`).  One half is the inertia match of the sizing guides on the
#: torque the run actually needs: on a purely inertial load the share is
#: ``J_R / (J_R + J_load) = 1 / (1 + ratio)``, one half exactly at ratio 1, the load inertia
#: equal to the rotor's, where a given acceleration costs the least torque with the
#: reduction free (R. W. Armstrong, Kollmorgen, "Load to Motor Inertia Mismatch: Unveiling
#: the Truth", Drives and Controls 1998; Beckhoff TwinCAT Motion Designer, "Inertia ratio":
#: ratio ~ 1 for the most dynamic, most accurate drives); a process load (the press force)
#: takes a part of the torque, so the share stays below one half at smaller ratios.
ROTOR_SHARE_LIMIT = 0.5
#: The band of the inertia ratio ``J_load / J_R`` (the linkage's ``m22 / n2^2`` on the motor
#: shaft, its mean over the cycle, over the rotor's inertia) outside which the run warns.
#: Upper edge 10, from the manufacturers' sizing guides: Beckhoff's TwinCAT Motion Designer
#: ("Inertia ratio") gives 1 < ratio <= 3 for machine-tool servo axes and 3 < ratio <= 10
#: for handling systems with high dynamics, above 10 only rigidly coupled direct drives
#: with no particular demands on positioning accuracy and dynamics -- the servo crank
#: follows a cam through a reduction, so 10 is its edge; Kollmorgen (Armstrong 1998, above)
#: puts the tolerable mismatch lower the more compliance (belt, gear backlash) lies between
#: motor and load, higher for a stiff direct drive (no figure for every mechanism).  No
#: lower edge (0): no guide names one (a rotor larger than its load does not destabilise the
#: loop); an oversized rotor is judged on the torque it takes, :data:`ROTOR_SHARE_LIMIT`.
#: (Siemens' SIMOTICS 1FK7 configuration manual sizes by the RMS torque under the S1 curve
#: and the peak under the voltage limit and names no ratio in the pages read; no Yaskawa
#: figure was found.)
INERTIA_RATIO_BAND = (0.0, 10.0)
#: The rule id of the induction motor's warning near its breakdown torque
#: (:func:`_peak_warnings`; the servo's speed is
#: :data:`~hymac.simulation.two_input_ratings.SPEED_RULE`).
BREAKDOWN_RULE = "constant_speed_motor.breakdown_torque"
#: The rule id of the servo's rotor-fit warning (:func:`_fit_warnings`).
ROTOR_FIT_RULE = "servo.rotor_fit"


@dataclass(frozen=True, eq=False)
class ACSetup:
    """One run of the ac-driven machine, from :func:`ac_setup`.

    Attributes
    ----------
    base : LoopSetup
        The torque-source loop's set-up (splines, packed linkage, crank starts, period).
    servo_drive, constant_drive : ServoDrive, ConstantDrive
    pmsm : PMSM
    gains : CascadeGains
    induction : InductionMotor
    p : ndarray
        The kernel's parameter row (:mod:`.two_input_ac_kernel`).
    y0 : ndarray
        The start row (:data:`~hymac.simulation.two_input_ac_kernel.AC_STATE`).
    cmd2 : ndarray
        The command's slope spline as cubic coefficients (its slope: ``q2*''``).
    ts : float
        Current-loop sample, ``period / n``. [s]
    n, cycles, substeps, nv, npos : int
        Samples a cycle, cycles, RK4 steps a sample, velocity and position loop periods.
    keep : ndarray
        The recorded samples of the last cycle: the union of the output samples
        (``keep[rows]``) and the energy bookkeeping's (``grid``,
        :func:`hymac.simulation.two_input_ac_energy.energy_grid`).
    notes : tuple of str
        What was chosen (motors, ratios, gains).
    rows, grid_rows : ndarray
        Positions in ``keep`` of the output samples and of the samples ``grid``.
    grid : ndarray
        The energy bookkeeping's samples of the cycle.
    servo_thermal, constant_thermal : ThermalNetwork or None
        The catalogue motors' thermal networks (None: a motor given directly, or none in
        its entry).
    dc_motor : DCMotor or None
        The dc shunt motor of a ``constant_drive.kind = "dc"`` run (``induction`` None).
    """

    base: object
    servo_drive: ServoDrive
    constant_drive: ConstantDrive
    pmsm: PMSM
    gains: CascadeGains
    induction: InductionMotor
    p: np.ndarray
    y0: np.ndarray
    cmd2: np.ndarray
    ts: float
    n: int
    cycles: int
    substeps: int
    nv: int
    npos: int
    keep: np.ndarray
    notes: tuple = ()
    rows: np.ndarray | None = None
    grid: np.ndarray | None = None
    grid_rows: np.ndarray | None = None
    servo_thermal: object = None
    constant_thermal: object = None
    dc_motor: object = None

    def args(self):
        """The kernel's arguments after ``p``: the packed linkage, the splines, the load."""
        prm, _bodies, breaks, cc, fc, lpos, lforce, stroke = self.base.compiled
        return prm, breaks, cc, self.cmd2, fc, lpos, lforce, stroke


def _kinds(servo_drive, constant_drive):
    sd = ServoDrive() if servo_drive is None else servo_drive
    cd = ConstantDrive() if constant_drive is None else constant_drive
    if not isinstance(sd, ServoDrive):
        raise InputError("servo", type(sd).__name__, "must be a ServoDrive")
    if not isinstance(cd, ConstantDrive):
        raise InputError("constant_drive", type(cd).__name__, "must be a ConstantDrive")
    if sd.kind != "cascade":
        raise InputError("servo.kind", sd.kind, "must be 'cascade' (a catalogue PMSM with its "
                         "drive's cascade) for the ac drives; the dc servo is --drive dc")
    if cd.kind == "dc" and (cd.motor is not None or cd.supply != "mains"):
        raise InputError("constant_drive.motor" if cd.motor is not None else
                         "constant_drive.supply", cd.motor or cd.supply,
                         "is for an induction motor: the dc shunt motor is the rig's "
                         "[constant_speed_motor] at its constant armature voltage")
    return sd, cd


def ac_setup(machine, analysis, servo_drive: ServoDrive | None = None,
             constant_drive: ConstantDrive | None = None, *, servo_motor: PMSM | None = None,
             induction_motor: InductionMotor | None = None,
             flywheel_inertia: float | None = None, cycles: int = 3, samples: int = 360,
             spec=None, substeps: int = 4, servo_thermal=None,
             constant_thermal=None, dc_motor=None, load_feedforward: str = "phase") -> ACSetup:
    """Check the arguments of :func:`simulate_two_input_ac` and build its :class:`ACSetup`."""
    sd, cd = _kinds(servo_drive, constant_drive)
    if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 64:
        raise InputError("substeps", substeps, "must be a whole number in [1, 64]")
    base = loop_setup(machine, analysis, flywheel_inertia, cycles, 60.0, 0.9, samples, spec,
                      max(samples, 16), load_feedforward=load_feedforward)
    if base.compiled is None:
        raise InputError("linkage", type(analysis.linkage).__name__,
                         "the ac model runs compiled: a five-bar, a seven-link press or the "
                         "slider-crank behind a differential, with a ProcessLoad or none")
    c = dict(zip(CONTROL_FIELDS, base.control.tolist()))
    n2 = c["n2"]
    if sd.gear_ratio not in (1.0, n2):
        raise InputError("servo.gear_ratio", sd.gear_ratio, f"the two-input machine's servo "
                         f"runs at its [servo_drive].reduction = {n2:g} (the inverse "
                         "analysis' feed-forward is for it)")
    pmsm, s_net = drive_motor(sd, "servo", "servo.motor", servo_motor, servo_thermal)
    if pmsm.resistance <= 0 or pmsm.inductance <= 0:
        raise InputError("servo.motor", sd.motor or pmsm.name,
                         "the cascade needs the motor's winding resistance and inductance "
                         "(resistance_line_line, inductance_line_line in the catalogue)")
    notes = []
    p = np.zeros(K.N_P)
    p[D.WS] = 0.05                                   # iron-loss drag's smoothing [rad/s]
    p[K.Q10], p[K.Q20] = c["q10"], c["q20"]
    # ---------------------------------------------------------------- constant side
    induction = c_net = None
    if cd.kind == "dc":
        dc_motor, fastest = _dc_slots(p, cd, dc_motor, machine, analysis, c, flywheel_inertia)
        notes.append(f"constant-speed side = the dc shunt motor {dc_motor.name or ''} at its "
                     f"constant armature voltage {p[D.V1]:.4g} V (the mean torque at the "
                     f"design speed), reduction {c['n1']:g}")
    else:
        induction, c_net = drive_motor(cd, "induction", "constant_drive.motor",
                                       induction_motor, constant_thermal)
        fastest = _induction_slots(p, cd, induction, c)
        notes.append(f"constant-speed side = {induction.name} on the {cd.supply}, gear ratio "
                     f"{p[D.N1]:.4g} (motor/crank)" + ("" if cd.gear_ratio is not None
                                                       else " = rated speed / design crank speed"
                                                       " (its rated slip; mirrored above the "
                                                       "synchronous speed for a generating "
                                                       "mean load)"))
    # ---------------------------------------------------------------- servo side
    j2 = c["J2"] + n2 ** 2 * pmsm.inertia
    link, mo = analysis.linkage, analysis.motion
    m22 = float(np.mean(link.mass_matrix(mo.q1, mo.q2).m22))
    j_ff = (j2 + m22) / n2 ** 2
    gains = cascade_slots(p, pmsm, sd, n2, j_ff, s_net)
    p[D.J2] = j2
    p[K.JR2] = pmsm.inertia
    fastest = min(fastest, pmsm.inductance / pmsm.resistance)
    notes.append(f"servo = {pmsm.name} with the cascade (auto-tuned for J = {j_ff:.4g} kg m^2 "
                 f"on the motor), reduction {n2:g}; its rotor's {pmsm.inertia:.4g} kg m^2 is "
                 "added to the machine's servo drive inertia (the inverse analysis' torque "
                 "does not hold it; the current feed-forward does)")
    # ---------------------------------------------------------------- sampling
    period = base.period
    n = int(math.ceil(period * gains.current_rate - 1e-9))
    if n > MAX_AC_SAMPLES:
        raise InputError("servo.current_rate", sd.current_rate, f"gives {n} samples a "
                         f"{period:.4g} s cycle, more than {MAX_AC_SAMPLES}")
    ts = period / n
    nv = int(round(gains.current_rate / gains.velocity_rate))
    npos = int(round(gains.current_rate / gains.position_rate))
    sub = max(substeps, int(math.ceil(ts / (0.2 * fastest))))
    if sub > MAX_AC_SUBSTEPS:
        raise InputError("substeps", sub, f"the plant's fastest time constant {fastest:.3g} s "
                         f"needs more than {MAX_AC_SUBSTEPS} RK4 steps per control sample")
    if n * sub > MAX_AC_STEPS:
        raise InputError("servo.current_rate", sd.current_rate,
                         f"with {sub} RK4 steps a sample gives {n * sub} steps a {period:.4g} s "
                         f"cycle, more than {MAX_AC_STEPS}")
    # the command's second derivative: the slope spline as a cubic with zero leading row
    dc = base.command.derivative().c
    cmd2 = np.ascontiguousarray(np.vstack([np.zeros((1, dc.shape[1])), dc]))
    # ---------------------------------------------------------------- start
    y0 = np.zeros(K.N_AC_STATE)
    y0[:4] = base.y0
    n1 = p[D.N1]
    if cd.kind == "dc":                     # the armature in its steady state, L I' = 0
        y0[4] = (p[D.V1] - p[D.KE1] * y0[2]) / p[D.R1]
    elif cd.supply == "mains":
        s = (induction.synchronous_speed - n1 * y0[2]) / induction.synchronous_speed
        y0[4] = float(kloss_torque(s, p[D.TK], p[D.SK]))      # 0 at s = 0
    else:                                   # the mean torque of the analysis, held by z
        y0[4] = c["t1_mean"] * c["n1"] / n1
        y0[5] = y0[4] / p[D.KI1]
    prm, _bodies, breaks, cc, fc, lpos, lforce, stroke = base.compiled
    p[K.LFF] = c["load_ff"] if stroke != 0 else 0.0
    tld = (K.sample_load_ff(y0, p, prm, np.zeros(2), True, lpos, lforce, stroke)
           if p[K.LFF] != 0.0 else 0.0)
    _, _, iff = K.servo_command(y0[0], y0[2], p, breaks, cc, cmd2, fc, tld)
    y0[6] = iff
    shown = np.unique(np.linspace(0, n, samples, endpoint=False).astype(np.int64))
    grid = energy_grid(n, npos)
    keep = np.union1d(shown, grid)
    return ACSetup(base, sd, cd, pmsm, gains, induction, p, y0, cmd2, ts, n, cycles, sub, nv,
                   npos, keep, tuple(notes), np.searchsorted(keep, shown), grid,
                   np.searchsorted(keep, grid), s_net, c_net, dc_motor)


def _induction_slots(p, cd: ConstantDrive, induction: InductionMotor, c: dict) -> float:
    """Fill the constant side's slots of ``p`` for the induction motor (module docstring);
    returns its fastest time constant. [s]"""
    w_nom = c["w_nom"]
    n1 = (cd.gear_ratio if cd.gear_ratio is not None
          else default_gear_ratio(induction, c, cd.supply))
    j1 = c["J1"] + n1 ** 2 * (induction.inertia + cd.flywheel)
    wm = n1 * w_nom
    p[D.CKIND] = 1.0 if cd.supply == "mains" else 2.0
    p[D.N1], p[D.TK], p[D.SK] = n1, induction.breakdown_torque, induction.breakdown_slip
    p[D.WSYN] = induction.synchronous_speed
    p[D.TMAX1] = 0.9 * induction.breakdown_torque
    j_m = j1 / n1 ** 2
    if cd.supply == "mains":
        mains_slip_check(induction, n1, wm, c["t1_mean"] * c["n1"] / n1)
        p[D.TAU1] = induction.rotor_time_constant
        slope = 2.0 * induction.breakdown_torque / (induction.breakdown_slip
                                                     * induction.synchronous_speed)
        fastest = min(p[D.TAU1], j_m / slope)
    else:
        p[D.TAU1] = cd.torque_lag
        p[D.WREF1] = wm
        p[D.KP1] = j_m * cd.bandwidth
        p[D.KI1] = p[D.KP1] * cd.bandwidth / 4.0
        fastest = min(cd.torque_lag, 1.0 / cd.bandwidth)
    p[D.J1] = j1
    return fastest


def default_gear_ratio(induction: InductionMotor, c: dict, supply: str = "mains") -> float:
    """The gear ratio (motor/crank) of an ac run given none: the rated speed over the design
    crank speed ``w_N / w_nom``, the rated slip ``s_N``; for a net-generating constant side
    on the mains (the analysis' mean torque ``t1_mean < 0``) the rated slip mirrored,
    ``(2 w_s - w_N) / w_nom`` (slip ``-s_N``: the generator's side of
    :func:`mains_slip_check`; the inverter holds the speed either way). [-]"""
    wn = induction.rated_speed
    if supply == "mains" and c["t1_mean"] < 0:
        wn = 2.0 * induction.synchronous_speed - wn
    return wn / c["w_nom"]


def mains_slip_check(induction: InductionMotor, n1: float, wm: float, t_mean: float) -> float:
    """The slip ``s = 1 - w_m / w_s`` of the induction motor on the mains at the design
    speed ``wm = n1 w_nom`` [rad/s], checked against its mean torque ``t_mean`` [N m] on the
    motor shaft (the analysis' mean crank torque through the belt).

    The Kloss torque ``2 T_k / (s / s_k + s_k / s)`` is odd in ``s``: a motor whose crank
    takes energy on average (``t_mean > 0``) runs below its synchronous speed (``s > 0``), one
    the linkage drives on average (``t_mean < 0``, a net-generating constant side) above it
    as a generator on the mains (``s < 0``, the slip loss ``T (w_s - w_m)`` still >= 0).  The
    steady state at the mean torque exists on the stable branch only: ``|t_mean| < T_k`` and
    ``|s| < s_k``.  A design slip of the other sign than the mean torque puts the steady speed
    on the other side of ``w_s`` than the design speed (the crank could not reach it).

    Raises
    ------
    hymac.errors.InputError
        ``constant_drive.gear_ratio`` (``n1``) where the design speed is past the breakdown
        slip or on the wrong side of the synchronous speed for the mean torque;
        ``constant_drive.motor`` where the mean torque exceeds the breakdown torque.
    """
    ws, sk, tk = induction.synchronous_speed, induction.breakdown_slip, induction.breakdown_torque
    s = 1.0 - wm / ws
    if not abs(t_mean) < tk:
        raise InputError("constant_drive.motor", induction.name,
                         f"its breakdown torque {tk:.4g} N m is below the mean load "
                         f"{abs(t_mean):.4g} N m on its shaft: on the mains it has no steady "
                         "speed")
    if not abs(s) < sk:
        raise InputError("constant_drive.gear_ratio", n1,
                         f"puts {induction.name} at {wm:.4g} rad/s, a slip {s:.4g} beyond its "
                         f"breakdown slip +-{sk:.4g} (synchronous speed {ws:.4g} rad/s): on "
                         "the mains it has no stable speed there")
    if t_mean > 0 and not s > 0:
        raise InputError("constant_drive.gear_ratio", n1,
                         f"puts {induction.name} at {wm:.4g} rad/s, not below its "
                         f"synchronous speed {ws:.4g} rad/s, while its mean load "
                         f"{t_mean:.4g} N m takes power: on the mains it would not motor "
                         "there")
    if t_mean < 0 and not s < 0:
        raise InputError("constant_drive.gear_ratio", n1,
                         f"puts {induction.name} at {wm:.4g} rad/s, not above its "
                         f"synchronous speed {ws:.4g} rad/s, while its mean load "
                         f"{t_mean:.4g} N m gives power: on the mains a net-generating "
                         "constant side runs above the synchronous speed as a generator")
    return s


def _dc_slots(p, cd: ConstantDrive, motor, machine, analysis, c: dict, flywheel_inertia):
    """Fill the constant side's slots of ``p`` for the thesis' dc shunt motor (``CKIND``
    0 of :func:`hymac.simulation.drive_kernel.constant_side`) at the machine's
    ``[constant_speed_drive].reduction`` ``n1`` and the armature voltage of
    :func:`hymac.simulation.two_input_dc.design_dc_drives` (the mean torque at the design
    speed).  The kernel's dc motor turns with its member, so the crank-side constants are
    ``n1 Ke`` and ``n1 Kt``: the motor at ``n1 q1'`` has the back-EMF ``Ke n1 q1'`` and puts
    ``n1 Kt I`` on the crank, exactly (E1, E2 of :mod:`hymac.simulation.two_input_dc`).
    Returns ``(motor, its armature time constant L/R [s])``; ``motor`` None: the bundled
    thesis rig's."""
    from hymac.config import load_rig
    from hymac.drives.dc_motor import DCMotor
    from hymac.simulation.two_input_dc import design_dc_drives

    rig = load_rig()
    motor = rig.constant_speed_motor if motor is None else motor
    if not isinstance(motor, DCMotor):
        raise InputError("constant_drive.motor", type(motor).__name__, "must be a DCMotor")
    if not (motor.inductance > 0 and motor.resistance > 0):
        raise InputError(f"{motor.name or 'constant_speed_motor'}.inductance", motor.inductance,
                         "must be > 0 H, with R > 0 (the armature current is a state)")
    n1 = c["n1"]
    if cd.gear_ratio not in (None, n1):
        raise InputError("constant_drive.gear_ratio", cd.gear_ratio, "the dc shunt motor runs "
                         f"at the machine's [constant_speed_drive].reduction = {n1:g}")
    drives = design_dc_drives(machine, analysis, motor, rig.servo_motor,
                              flywheel_inertia=flywheel_inertia)
    p[D.CKIND] = 0.0
    p[D.V1], p[D.R1], p[D.L1] = drives.supply_voltage, motor.resistance, motor.inductance
    p[D.KE1], p[D.KT1], p[D.N1] = n1 * motor.emf_constant, n1 * motor.torque_constant, n1
    p[D.J1] = c["J1"] + n1 ** 2 * cd.flywheel
    return motor, motor.inductance / motor.resistance


def _run(setup: ACSetup, sub: int | None = None, keep=None):
    """``(samples, log, start, end, limits, switches)`` of the last cycle at ``sub`` RK4
    steps a sample (default the set-up's); ``switches`` the process load's located switches
    (:class:`~hymac.simulation.two_input.LoadSwitches`, None without a load).  ``keep``:
    the samples to record counted from the run's start, over all its cycles (the kernel
    then runs the ``cycles`` as one stretch of ``cycles n`` samples: the same steps, as its
    cascade and load count the steps from the run's start, ``c n + s``; ``start`` is then
    the run's first state and ``limits`` are not the last cycle's)."""
    sub = setup.substeps if sub is None else sub
    n, cycles = np.int64(setup.n), np.int64(setup.cycles)
    if keep is not None:
        n, cycles = n * cycles, np.int64(1)
        keep = np.ascontiguousarray(keep, np.int64)
    else:
        keep = setup.keep if sub == setup.substeps else np.zeros(1, np.int64)
    out = np.empty((len(keep), K.N_AC_STATE))
    log = np.empty((len(keep), K.N_LOG))
    first = np.empty(K.N_AC_STATE)
    final = np.empty(K.N_AC_STATE)
    limits = np.zeros(2)
    events = np.empty((MAX_EVENTS, N_EVENT_FIELDS))
    count = np.zeros(3, np.int64)
    w = abs(setup.y0[2]) + abs(setup.y0[3])
    speed_limit = 50.0 * w + 100.0
    status = K.run_ac_loop(setup.y0, setup.ts, n, cycles, np.int64(sub), np.int64(setup.nv),
                           np.int64(setup.npos), keep, setup.p, *setup.args(), speed_limit,
                           out, log, first, final, limits, events, count)
    if status:
        raise InputError("simulation", f"cycle {(status - 1) // setup.n + 1}",
                         f"the state became non-finite or a crank exceeded {speed_limit:.3g} "
                         f"rad/s at t = {status * setup.ts * 1e3:.6g} ms (the linkage left its "
                         "assembly, or the drives cannot hold the motion)")
    return out, log, first, final, limits, run_switches(setup.base, setup.cycles, events, count)


def halved_records(setup: ACSetup, first: int) -> list:
    """The energy-grid records of cycles ``first`` ... ``setup.cycles`` (1-based) of the run
    at half the RK4 step, one ``(t, y)`` a cycle in the form of
    :attr:`~hymac.simulation.drive_energy.DriveEnergy.record` (``t`` the same instants on
    the run's clock [s], ``y`` the state rows at the samples ``setup.grid`` and at the
    cycle's end): what :func:`~hymac.simulation.two_input_ac_energy.turn_energy` cuts the
    crank's turn from for the balance's step-halving bound.  One run of ``setup.cycles``
    cycles records them all (:func:`_run`'s ``keep``), the cost of the design period's
    half-step run."""
    n, last = int(setup.n), int(setup.cycles)
    cycles = range(max(int(first), 1), last + 1)
    keep = np.concatenate([(c - 1) * n + setup.grid for c in cycles])
    out, _, _, final, _, _ = _run(setup, 2 * setup.substeps, keep)
    m, period = len(setup.grid), float(setup.base.period)
    recs = []
    for k, c in enumerate(cycles):
        end = out[(k + 1) * m] if c < last else final
        recs.append(((c - 1) * period + np.append(setup.grid * setup.ts, period),
                     np.vstack([out[k * m:(k + 1) * m], end])))
    return recs


def period_bound(sim):
    """``sim`` (an ac run made with ``energy_bound=False``) with its design period's balance
    bounded: :func:`energy_balance` of its record's ends (the period's first and last state
    rows, :attr:`~hymac.simulation.drive_energy.DriveEnergy.record`) and of the half-step
    run's (:func:`halved_records`) -- where no crank turn takes the balance over."""
    _, y, setup = sim.energy_per_cycle.record
    yh = halved_records(setup, setup.cycles)[-1][1]
    return replace(sim, energy=energy_balance(setup, y[0], y[-1], (yh[0], yh[-1])))


def energy_balance(setup: ACSetup, start, end, halved=None) -> dict:
    """The energy balance of the module docstring between state rows ``start`` and ``end``
    [J]; ``halved``: ``(start, end)`` of the same interval at half the RK4 step.

    Returns
    -------
    dict
        As :func:`hymac.simulation.two_input_dc.energy_balance` (built by
        :func:`~hymac.simulation.two_input_ac_energy.ac_balance`): ``obtained`` the span,
        :data:`~hymac.simulation.two_input_ac_energy.DESIGN_PERIOD` (through
        :func:`~hymac.simulation.two_input_machine.run_machine` the last crank turn's
        balance replaces it, :func:`~hymac.simulation.two_input_ac_energy.turn_energy`),
        ``duration_s``, ``electrical_J`` (the
        induction motor's air-gap energy plus the PMSM's electrical energy; by motor in
        ``electrical_by_motor_J``), ``copper_J`` (the induction rotor's slip loss plus the
        PMSM's copper loss), ``iron_J`` (the PMSM's), ``friction_J`` (0: no bearing
        friction in this model), ``load_work_J``, the changes of kinetic, potential and
        magnetic energy, ``constant_mismatch_J`` (the PMSM's back-EMF energy less its shaft
        energy, zero when Kt = sqrt 3 Ke), ``electromagnetic_work_by_motor_J`` (the
        motors' electromagnetic torques' work on their rotors, ``int T_e w_m1 dt`` and
        ``int k_T i_q w_m2 dt``, the PMSM's from its terminals less copper loss, mismatch
        and magnetic change: exact quadratures, free of the samples' aliasing of the
        cascade's torque ripple), ``shaft_work_by_motor_J`` (the work the motors' shafts
        deliver to the machine: the electromagnetic work less the PMSM's iron loss, its
        drag torque on the rotor; the induction motor's model has none; the same quantity
        as ``energy_per_cycle``'s ``motors.*.mechanical_J``,
        :attr:`hymac.simulation.drive_energy.MotorEnergy.mechanical_J`),
        ``closure_J`` and ``closure_bound_J`` (:func:`hymac.simulation.steps.halving_bound`:
        :data:`BOUND_FACTOR` times the residual's change on halving the step plus a round-off floor: for a residual ``e(h) = C h^k``
        of order ``k >= 1/2``, ``|e(h)| <= |e(h) - e(h/2)| / (1 - 2^-k)``; NaN without
        ``halved``).
    """
    def ends(a, b):
        return a, b, (stored_energy(setup, a), stored_energy(setup, b))
    return ac_balance(ends(start, end), None if halved is None else ends(*halved),
                      float(setup.base.period), setup.n * setup.substeps * setup.cycles,
                      DESIGN_PERIOD)


def simulate_two_input_ac(machine, analysis, servo_drive: ServoDrive | None = None,
                          constant_drive: ConstantDrive | None = None, *,
                          servo_motor: PMSM | None = None,
                          induction_motor: InductionMotor | None = None,
                          flywheel_inertia: float | None = None, cycles: int = 3,
                          samples: int = 360, spec=None, substeps: int = 4,
                          energy_bound: bool = True, bus=None, servo_thermal=None,
                          constant_thermal=None, dc_motor=None,
                          load_feedforward: str = "phase") -> SimulationResult:
    """Simulate ``cycles`` cycles of the machine with a PMSM cascade servo and an induction
    constant-speed motor (module docstring).

    Parameters
    ----------
    machine : TwoInputMachine
    analysis : TwoInputAnalysis
    servo_drive : ServoDrive
        ``kind = "cascade"``, its ``motor`` a catalogue name (or ``servo_motor`` given), the
        rates, encoder counts and feed-forward flag; its gear ratio is the machine's
        ``[servo_drive].reduction``.
    constant_drive : ConstantDrive
        ``kind = "induction"``, ``supply`` mains or inverter, ``motor`` a catalogue name (or
        ``induction_motor`` given), gear ratio, inverter bandwidth and lag, flywheel; or
        ``kind = "dc"`` (None: the same), the dc shunt motor ``dc_motor`` at the machine's
        reduction, its flywheel.
    servo_motor, induction_motor : PMSM, InductionMotor or None
        The motors themselves instead of the catalogue look-up (``catalogue`` of the drive,
        default :data:`DEFAULT_CATALOGUES`).
    flywheel_inertia : float or None
        On the machine's constant-speed drive shaft; None: the analysis'. [kg m^2]
    cycles : int
        1 ... :data:`~hymac.simulation.two_input.MAX_CYCLES`.
    samples : int
        Samples of the last cycle (16 ... 20000).
    spec : MotionSpec or None
        For the process load (default ``machine.motions[analysis.name]``).
    substeps : int
        Least RK4 steps a current-loop sample (1 ... 64); more where a time constant asks.
    energy_bound : bool
        Also run at half the step for the energy residual's bound (twice the time).
    bus : BusSpec or None
        The drives' dc buses (:class:`hymac.simulation.drive_energy.BusSpec`; None: its
        defaults).
    servo_thermal, constant_thermal : ThermalNetwork or None
        The motors' thermal networks (:mod:`hymac.drives.thermal`); None: the catalogue
        entry's (none for a motor given directly).
    dc_motor : DCMotor or None
        With ``constant_drive.kind = "dc"`` (the mixed machine: the PMSM cascade with the
        thesis' dc shunt motor at its constant armature voltage on crank 1): the shunt
        motor; None: the bundled thesis rig's.
    load_feedforward : str
        ``"phase"`` (default): the cascade's current feed-forward is the analysis' torque
        with its load at the designed phase, over ``k_T``; ``"state"``: the load-free
        inverse dynamics by phase plus the process load's torque at the state's load
        region, ``-F u_2 / n2`` (:mod:`hymac.simulation.two_input_load_feedforward`, the
        ideal and dc loops' default).  The same without a load.  Not the default here: on
        the bundled press (``dwell_press``, 4 cycles, the 1FK7105 cascade and the example
        induction motor) the ac loop does not overshoot with either (the output's largest
        value 99.9999 mm both), and the state's step of the current feed-forward at the
        20 kN load's 95 mm edge rings the sampled cascade: the servo peak torque 106.4 ->
        148.4 N m, the output error 0.0064 -> 0.0168 mm.  The cause (measured at every
        control sample): the current slews at the voltage limit for ~1 ms while the
        load's step drives the crank ahead, and the velocity PI's proportional part asks
        for the current limit (150 N m); the phase law's spline brakes before the edge.
        Ramped, filtered or command-consistent load terms and a velocity integrator held
        at the voltage limit were no better (README, "Stroke and dwell checks").

    Returns
    -------
    SimulationResult
        ``model == "ac"``; the torques are the air-gap torque ``T_e`` and the PMSM's
        ``k_T i_q`` [N m]; ``electrical`` holds the dq currents and voltages, the current
        command and the induction motor's stator current; ``energy`` the balance over the
        last cycle; ``drives`` the motors, ratios, gains and limit shares; ``heating``
        and ``energy_per_cycle`` the motors' temperatures over repeated cycles and the dc
        buses of the last cycle (:mod:`hymac.simulation.two_input_ac_energy`).
    """
    setup = ac_setup(machine, analysis, servo_drive, constant_drive, servo_motor=servo_motor,
                     induction_motor=induction_motor, flywheel_inertia=flywheel_inertia,
                     cycles=cycles, samples=samples, spec=spec, substeps=substeps,
                     servo_thermal=servo_thermal, constant_thermal=constant_thermal,
                     dc_motor=dc_motor, load_feedforward=load_feedforward)
    out, log, start, end, limits, switches = _run(setup)
    halved = None
    if energy_bound:
        _, _, s2, e2, _, _ = _run(setup, 2 * setup.substeps)
        halved = (s2, e2)
    heating, bus_energy = ac_drive_results(setup, out[setup.grid_rows], end, bus)
    res = _result(setup, out[setup.rows], log[setup.rows], limits,
                  energy_balance(setup, start, end, halved))
    more = periodic_warning(bus_energy)
    return replace(res, heating=heating, energy_per_cycle=bus_energy,
                   warnings=res.warnings + more, load_switches=switches)


def _result(setup: ACSetup, out, log, limits, energy) -> SimulationResult:
    from hymac.linkage.two_input.compiled import outputs
    b, p = setup.base, setup.p
    q1, q2, w1, w2, te, _z, iq, idd = (np.ascontiguousarray(out[:, k]) for k in range(8))
    tt = (setup.cycles - 1) * b.period + setup.keep[setup.rows] * setup.ts
    u = outputs(q1, q2, b.compiled[0])
    ud = b.designed(q1 - p[K.Q10])
    t2 = 1.5 * p[D.PP] * p[D.PSIT] * iq
    electrical = {"iq": iq, "id": idd, "iq_command": log[:, 2], "vq": log[:, 3],
                  "vd": log[:, 4]}
    if setup.induction is None:         # the dc shunt motor: te is its armature current
        electrical["current1"] = te
        electrical["voltage1"] = np.full_like(te, p[D.V1])
        te = p[D.KT1] / p[D.N1] * te            # Kt I on the motor shaft [N m]
    else:
        electrical["stator_current1"] = stator_current(setup.induction, te)
    fit = rotor_fit(b.linkage, setup.pmsm, p[D.N2], q1, q2, w2, tt, t2)
    drives = _drives(setup, limits)
    if fit is not None:
        drives["servo"]["rotor_fit"] = fit
    return SimulationResult(tt, q1, w1, q2, w2, u, ud, t2, te,
                            float((w1.max() - w1.min()) / w1.mean()),
                            float(np.max(np.abs(u - ud))), "exact",
                            q2_command=log[:, 0], reductions=(p[D.N1], p[D.N2]),
                            inertias=(float(p[D.J1]), float(p[D.J2])),
                            cycles=setup.cycles, steps=setup.n * setup.substeps,
                            period=b.period, model="ac", electrical=electrical, energy=energy,
                            warnings=_warnings(setup, te, t2, p[D.N2] * w2, limits,
                                               electrical)
                            + _fit_warnings(setup.pmsm.name, fit),
                            drives=drives)


def rotor_fit(linkage, pmsm: PMSM, n2: float, q1, q2, w2, t, t2,
              servo_peak: float | None = None) -> dict:
    """How well the servo motor's rotor fits the machine over the simulated cycle.

    ``J_load(t) = m22(q1, q2) / n2^2`` [kg m^2] is the linkage's mass-matrix entry on the
    servo crank reflected to the motor shaft (the machine's ``[servo_drive].inertia`` on
    that shaft is not in it); the inertia ratio is ``J_load / J_R`` (``J_R`` the catalogue
    rotor's inertia), its mean and its maximum over the cycle.  The rotor's own torque is
    ``T_R = J_R n2 q2''`` [N m] (the part of (A1)'s servo row, ``J2 = n2^2 (J_sv + J_R)``,
    that turns the rotor, on the motor shaft), ``q2''`` the central differences
    ``(w2[k+1] - w2[k-1]) / (t[k+1] - t[k-1])`` of the run's crank speed (one-sided at the
    ends; the samples' spacing may be uneven by a current-loop sample); its share is
    ``max |T_R| / max |k_T i_q|``.

    Parameters
    ----------
    linkage : TwoInputLinkage
    pmsm : PMSM
    n2 : float
        Servo reduction, motor speed / crank speed. [-]
    q1, q2, w2, t, t2 : ndarray
        The run's crank angles [rad], servo crank speed [rad/s], times [s] and servo
        torque ``k_T i_q`` [N m].
    servo_peak : float or None
        The servo's peak torque ``max |k_T i_q|`` the run prints (:func:`turn_rotor_fit`:
        the last crank turn's at every current-loop sample); None: ``max |t2|``. [N m]

    Returns
    -------
    dict or None
        None for a motor without rotor inertia (an idealised motor given directly: there is
        no ratio to judge and the rotor takes no torque); else ``rotor_inertia_kg_m2``, ``load_inertia_mean_kg_m2``, ``load_inertia_max_kg_m2``,
        ``inertia_ratio_mean``, ``inertia_ratio_max`` (``J_load / J_R``),
        ``rotor_torque_peak_Nm``, ``servo_torque_peak_Nm``, ``rotor_torque_share`` and the
        thresholds ``inertia_ratio_band`` (:data:`INERTIA_RATIO_BAND`, on the mean) and
        ``rotor_share_limit`` (:data:`ROTOR_SHARE_LIMIT`).
    """
    jr = float(pmsm.inertia)
    if not jr > 0:
        return None
    jl = np.asarray(linkage.mass_matrix(q1, q2).m22, dtype=float) / n2 ** 2
    w2, t = np.asarray(w2, float), np.asarray(t, float)
    acc = np.empty_like(w2)
    acc[1:-1] = (w2[2:] - w2[:-2]) / (t[2:] - t[:-2])
    acc[0], acc[-1] = (w2[1] - w2[0]) / (t[1] - t[0]), (w2[-1] - w2[-2]) / (t[-1] - t[-2])
    tr = float(jr * n2 * np.max(np.abs(acc)))
    tp = float(np.max(np.abs(t2)) if servo_peak is None else abs(servo_peak))
    return {"rotor_inertia_kg_m2": jr, "load_inertia_mean_kg_m2": float(jl.mean()),
            "load_inertia_max_kg_m2": float(jl.max()),
            "inertia_ratio_mean": float(jl.mean()) / jr,
            "inertia_ratio_max": float(jl.max()) / jr,
            "rotor_torque_peak_Nm": tr, "servo_torque_peak_Nm": tp,
            "rotor_torque_share": tr / tp if tp > 0 else 0.0,
            "inertia_ratio_band": list(INERTIA_RATIO_BAND),
            "rotor_share_limit": ROTOR_SHARE_LIMIT}


def turn_rotor_fit(sim, peaks, run, linkage):
    """``sim`` (an ac run) with its servo's :func:`rotor_fit` taken over the last crank
    turn of ``peaks`` (:class:`~hymac.simulation.two_input_peaks.TurnPeaks`) at every
    current-loop sample, as every printed extreme: the runs ``run(c)`` recorded at every
    sample (:func:`hymac.simulation.two_input_machine.run_machine`'s), cut to the turn
    ``peaks.start ... peaks.end`` (with the two samples bracketing its ends), the servo's peak ``peaks.servo_peak_torque`` (the one
    stdout, ``summary.json`` and the report print).  The fit's warning is replaced, and so
    are the warnings on the servo's speed and the induction motor's torque peaks
    (:func:`_peak_warnings`, judged at the turn's peaks ``peaks.servo_speed``,
    ``peaks.motor_torque`` instead of the samples').
    ``sim`` unchanged where it has no fit (a model without one, a motor without rotor
    inertia)."""
    from types import SimpleNamespace
    if peaks is None or not getattr(sim, "drives", None):
        return sim
    sim = _turn_peak_warnings(sim, peaks)
    old = sim.drives.get("servo", {}).get("rotor_fit")
    if old is None:
        return sim
    recs = [run(c) for c in range(max(1, int(sim.cycles) - 1), int(sim.cycles) + 1)]
    col = {k: np.concatenate([np.asarray(getattr(r, k), float) for r in recs])
           for k in ("t", "q1", "q2", "w2")}
    inside = np.flatnonzero((col["t"] >= peaks.start) & (col["t"] <= peaks.end))
    if inside.size < 3:
        return sim
    cut = slice(max(int(inside[0]) - 1, 0), int(inside[-1]) + 2)   # the ends' neighbours
    sv = sim.drives["servo"]
    fit = rotor_fit(linkage, SimpleNamespace(inertia=old["rotor_inertia_kg_m2"]),
                    float(sim.reductions[1]), col["q1"][cut], col["q2"][cut],
                    col["w2"][cut], col["t"][cut], None, servo_peak=peaks.servo_peak_torque)
    drives = {**sim.drives, "servo": {**sv, "rotor_fit": fit}}
    warnings = without_rules(sim.warnings, (ROTOR_FIT_RULE,))
    return replace(sim, drives=drives, warnings=warnings + _fit_warnings(sv["motor"], fit))


def _turn_peak_warnings(sim, peaks):
    """``sim`` with :func:`_peak_warnings` judged at the last crank turn's peaks of
    ``peaks`` (the printed servo speed and motor torque) instead of the samples' (the
    samples' warnings of the two rules dropped by their rule ids)."""
    from hymac.simulation.two_input_ratings import SPEED_RULE, TURN
    sv, cs = sim.drives["servo"], sim.drives.get("constant_speed_motor", {})
    if "max_speed_rad_s" not in sv:
        return sim
    lim = {"servo": sv["motor"], "max_speed": sv["max_speed_rad_s"],
           "constant": cs.get("motor"), "breakdown": cs.get("breakdown_torque_Nm")}
    kept = without_rules(sim.warnings, (SPEED_RULE, BREAKDOWN_RULE))
    new = _peak_warnings(lim, abs(peaks.servo_speed.peak.value),
                         abs(peaks.motor_torque.peak.value), TURN)
    return replace(sim, warnings=kept + new)


def rotor_mismatch(name, fit: dict | None) -> str | None:
    """The rotor-fit rule (:data:`ROTOR_FIT_RULE`) on a :func:`rotor_fit`: None where the
    servo ``name`` fits (the rotor's share of the peak torque at most
    :data:`ROTOR_SHARE_LIMIT`, the mean load/rotor inertia ratio within
    :data:`INERTIA_RATIO_BAND`; a motor without a fit is not judged), else why not.  The one
    rule of the ac run's warning and of ``hymac two-input-size``'s confirmation."""
    if fit is None:
        return None
    lo, hi = INERTIA_RATIO_BAND
    r, share = fit["inertia_ratio_mean"], fit["rotor_torque_share"]
    if share <= ROTOR_SHARE_LIMIT and lo <= r <= hi:
        return None
    band = f"at most {hi:g}" if lo <= 0 else f"band {lo:g} ... {hi:g}"
    return (f"the servo {name} is mismatched to the machine: load/rotor inertia ratio "
            f"{r:.3g} (mean; max {fit['inertia_ratio_max']:.3g}; {band}); "
            f"accelerating its own rotor takes {fit['rotor_torque_peak_Nm']:.3g} N m, "
            f"{share * 100:.3g} % of the simulated peak {fit['servo_torque_peak_Nm']:.3g} N m "
            f"(limit {ROTOR_SHARE_LIMIT * 100:g} %)")


def _fit_warnings(name, fit: dict | None) -> tuple:
    why = rotor_mismatch(name, fit)
    if why is None:
        return ()
    cure = ("a motor with a larger rotor or a higher reduction"
            if fit["inertia_ratio_mean"] > INERTIA_RATIO_BAND[1] else
            "a smaller motor or a higher reduction")
    return (RuleWarning(f"{why}; cure: {cure} (`hymac two-input-size` chooses one)",
                        ROTOR_FIT_RULE),)


def _drives(setup: ACSetup, limits) -> dict:
    """The ``drives`` entry of the summary: motors, ratios, gains, limit shares (SI)."""
    g, sd, cd = setup.gains, setup.servo_drive, setup.constant_drive
    return {"servo": {"kind": sd.kind, "motor": setup.pmsm.name,
                      "reduction": float(setup.p[D.N2]), "feedforward": sd.feedforward,
                      "gains": {"kp_i_V_per_A": g.kp_i, "ti_i_s": g.ti_i,
                                "kp_v_A_s_per_rad": g.kp_v, "ti_v_s": g.ti_v, "kv_per_s": g.kv,
                                "rates_Hz": [g.current_rate, g.velocity_rate, g.position_rate],
                                "encoder_counts": g.counts},
                      "control_sample_s": setup.ts, "rk4_substeps": setup.substeps,
                      "voltage_limited_share": float(limits[0]),
                      "current_limited_share": float(limits[1]),
                      "max_speed_rad_s": float(setup.pmsm.max_speed)},
            "constant_speed_motor": (
                {"kind": cd.kind, "motor": setup.induction.name, "supply": cd.supply,
                 "gear_ratio": float(setup.p[D.N1]),
                 "breakdown_torque_Nm": float(setup.induction.breakdown_torque)}
                if setup.induction is not None else
                {"kind": "dc", "motor": setup.dc_motor.name or "dc shunt motor",
                 "supply": "armature voltage", "armature_voltage_V": float(setup.p[D.V1]),
                 "gear_ratio": float(setup.p[D.N1])}),
            "notes": list(setup.notes)}


def _warnings(setup: ACSetup, te, t2, speed, limits, electrical) -> tuple:
    """The ac run's warnings: the PMSM at its current or voltage limit, its RMS torque
    ``t2`` [N m] above its continuous (S1) torque at the cycle's mean speed
    (:meth:`~hymac.drives.pmsm.PMSM.continuous_envelope`, the thermally derated current: the
    rated torque holds at the rated speed only), its speed ``speed`` [rad/s] above its
    maximum, the induction motor's torque ``te`` [N m] near its breakdown torque, the
    ``electrical`` record's peak ``|i_q|`` [A] and ``|v_dq|`` [V] above the drive's
    (:func:`~hymac.simulation.two_input_ratings.ac_limits`)."""
    from hymac.simulation.two_input_ratings import (SAMPLED, ac_limits, peak_current_warning,
                                                    peak_voltage_warning, rms_warning)
    out = []
    m = setup.pmsm
    for share, what in ((limits[1], "current limit (velocity-loop samples)"),
                        (limits[0], "voltage limit (current-loop samples)")):
        if share > 0.01:
            out.append(f"{m.name} at its {what} {share * 100:.3g} % of the last cycle: the "
                       "motor (or the reduction) is too small for this motion")
    w_mean = float(np.mean(np.abs(speed)))
    s1 = float(m.continuous_envelope(np.array([w_mean]))[0])
    out += rms_warning(m.name, float(np.sqrt(np.mean(t2 ** 2))), s1, "continuous (S1)",
                       f"{SAMPLED}; S1 at their mean speed {w_mean * 30 / np.pi:.4g} rpm")
    limit_i, limit_v = ac_limits(m)
    out += peak_current_warning(m.name, float(np.max(np.abs(electrical["iq"]))), limit_i,
                                SAMPLED)
    out += peak_voltage_warning(m.name, float(np.max(np.hypot(electrical["vq"],
                                                              electrical["vd"]))), limit_v,
                                SAMPLED)
    return tuple(out) + _peak_warnings(_drives_limits(setup), float(np.max(np.abs(speed))),
                                       float(np.max(np.abs(te))), SAMPLED)


def _drives_limits(setup: ACSetup) -> dict:
    """The motors' names and the limits :func:`_peak_warnings` judges their peaks at
    (``drives`` entries ``servo.max_speed_rad_s``, ``constant_speed_motor.breakdown_torque_Nm``)."""
    im = setup.induction
    return {"servo": setup.pmsm.name, "max_speed": float(setup.pmsm.max_speed),
            "constant": None if im is None else im.name,
            "breakdown": None if im is None else float(im.breakdown_torque)}


def _peak_warnings(lim: dict, top: float, peak: float, basis: str) -> tuple:
    """The warnings on the servo's speed peak ``top`` [rad/s] above its maximum
    (:func:`~hymac.simulation.two_input_ratings.speed_warning`) and the induction motor's
    torque peak ``peak`` [N m] within 10 % of its breakdown torque, by the limits ``lim`` of
    :func:`_drives_limits`, over ``basis``."""
    from hymac.simulation.two_input_ratings import speed_warning
    out = list(speed_warning(lim["servo"], top, lim["max_speed"], "maximum", basis))
    if lim["breakdown"] is not None and peak > 0.9 * lim["breakdown"]:
        out.append(RuleWarning(f"{lim['constant']} reaches {peak:.3g} N m ({basis}), within "
                               f"10 % of its breakdown torque {lim['breakdown']:.3g} N m",
                               BREAKDOWN_RULE))
    return tuple(out)
