"""Closed loop of a hybrid two-input machine driven by the thesis' dc motors: a dc shunt
motor at constant armature voltage on crank 1, the dc servo with its amplifier on crank 2.

Derivation (Lagrange with the armature circuits, thesis eq. 4.9-4.14 for one input).
Coordinates: the crank angles ``q = (q1, q2)`` [rad] and the armature charges ``Q1, Q2``
[C] (currents ``I = Q'``).  Motor ``k`` turns at ``w_k = n_k q_k'`` (reduction ``n_k``),
its rotor and all that turns with it has ``J_mk`` (the machine's drive inertia, the
flywheel added on motor 1).  With the linkage's mass matrix ``M(q)`` and potential ``V(q)``::

    L = 1/2 q'^T (M(q) + D) q' - V(q) + 1/2 L1 I1^2 + 1/2 L2 I2^2,  D = diag(n1^2 J_m1, n2^2 J_m2)

The non-conservative generalised forces are the motor torques through the reductions, the
process force ``F`` on the output ``u(q)`` and friction on the motor shafts
``f(w) = b w + c tanh(w / w_s)`` (as :mod:`hymac.simulation.model`) on the mechanical
coordinates, and the applied voltage less the back-emf and the resistive drop on the
charges (a dc machine is a gyrator: torque ``Kt I`` on the shaft, emf ``Ke w`` in the
armature; Rayleigh's ``1/2 R I^2`` dissipation)::

    Q_qk = n_k (Kt_k I_k - f_k(w_k)) + F du/dq_k,      Q_Qk = V_k - Ke_k w_k - R_k I_k

Lagrange's equations ``d/dt dL/dx' - dL/dx = Q_x`` give, with the velocity terms
``c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) q_j' q_k'`` of :mod:`hymac.linkage.two_input.base`::

    (M(q) + D) q'' = n (Kt I - f(n q')) - c(q, q') - dV/dq + F (u_1, u_2)        (E1)
    L1 I1' = V1 - R1 I1 - Ke1 n1 q1'                                             (E2)
    L2 I2' = V2 - R2 I2 - Ke2 n2 q2'                                             (E3)

* ``V1`` is constant (the shunt motor at its armature voltage, thesis eq. 4.12), chosen so
  that the steady motor at the mean torque of the inverse analysis runs at the nominal
  speed: ``V1 = Ke1 w_nom + R1 (T1_mean + f1(w_nom)) / Kt1``.
* ``V2`` is the amplifier's voltage law (eq. 4.14) on the motor shaft, the command
  ``theta_2c = n2 q2*(phi)`` the electronic cam on ``phi = q1 - q1(0)`` of
  :mod:`hymac.simulation.two_input` (the same splines), plus -- unless switched off
  (``feed_forward=False``: the thesis' law alone) -- the inverse-dynamics feed-forward in
  volts, ``V_ff = Ke2 w_2c + R2 (T_ff(phi) + f2(w_2c)) / Kt2``, clipped to the amplifier's
  limit::

      V2 = Kg2 (theta_2c - theta_2) + Kv2 (w_2c - w_2) + V_ff

  The gains come from the torque-source loop's design (``Kp = J w_c^2``,
  ``Kd = 2 zeta J w_c`` on the crank, ``J`` the servo crank's mean inertia): with
  ``L2 -> 0`` the current is ``(V2 - Ke2 w2) / R2`` and the torque
  ``Kt2 I2 = T_ff + Kt2 n2 / R2 (Kg2 e + (Kv2 + Ke2) e')`` (``e`` on the crank), which is
  that loop's ``T_ff + (Kp e + Kd e') / n2`` for ``Kg2 = Kp R2 / (Kt2 n2^2)`` and
  ``Kv2 = Kd R2 / (Kt2 n2^2) - Ke2`` (the back-emf supplies part of the damping; >= 0).
  Likewise motor 1 becomes the drooping line ``T1 = T1_mean + (Kt1 Ke1 / R1) (w_nom - w1)``:
  with ``L -> 0`` this model *is* the torque-source model with that slope (tests).

Energy: multiplying (E1) by ``q'`` and (E2), (E3) by ``I`` and adding::

    sum V_k I_k = d/dt [T + V + 1/2 L I^2] + sum R_k I_k^2 + sum f_k w_k - F u'
                  + sum (Ke_k - Kt_k) w_k I_k

(``T = 1/2 q'^T (M + D) q'``: ``q'^T (M q'' + c) = d/dt (1/2 q'^T M q')`` by the form of
``c`` (checked with sympy in the tests), and ``q'^T dV/dq = dV/dt``).
So over any interval: electrical in ``E_el`` = work on the load ``W_ld`` + copper ``E_cu`` +
friction ``E_fr`` + the changes of kinetic, potential and magnetic energy + the mismatch
``E_mis`` (zero when ``Ke = Kt`` in SI units; the thesis' servo has 0.2435 and 0.244).  The
kernel carries ``E_el, E_cu, E_fr, W_ld, E_mis`` as quadratures (:mod:`.two_input_dc_kernel`);
:func:`energy_balance` closes the balance over the last cycle, ``T`` from the compiled mass
matrix and ``V`` from the linkage's own ``potential_energy``, and bounds the residual by
its change on halving the step (the integrator's error).

Integration: classical RK4 at a fixed step, at least two steps per armature time constant
``min(L/R)`` (the servo's is 0.22 ms on the thesis rig: some 5,500 steps a 600 ms cycle).
A process load is the switched (Filippov) force of :mod:`hymac.simulation.two_input_load`;
the kernel locates its switches inside the fixed steps, the whole state row integrated to
each (:mod:`hymac.simulation.two_input_switching`), so the run keeps RK4's order and
``result.load_switches`` lists them, as the ideal run's.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hymac.drives.dc_motor import DCMotor
from hymac.errors import InputError
from hymac.simulation.steps import balance_closure
from hymac.simulation.two_input import (MAX_EVENTS, SimulationResult, _held,
                                        _sample_load_torques, leverage_warning,
                                        load_switches, loop_setup)
from hymac.simulation.two_input_kernel import CONTROL_FIELDS, N_EVENT_FIELDS
from hymac.simulation.two_input_switching import latest_switches
from hymac.simulation import two_input_dc_kernel as K

__all__ = ["DCDrives", "design_dc_drives", "simulate_two_input_dc", "dc_setup", "DCSetup",
           "run_switches", "dc_result", "energy_balance", "MAX_DC_STEPS",
           "STEPS_PER_TIME_CONSTANT"]

#: Most RK4 steps per cycle of the dc model.
MAX_DC_STEPS = 200_000
#: RK4 steps per armature time constant L/R (at least).
STEPS_PER_TIME_CONSTANT = 2.0


def _finite(field, v, unit, lo=None, strict=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(field, v, f"must be a finite number [{unit}]")
    if lo is not None and (v <= lo if strict else v < lo):
        raise InputError(field, v, f"must be {'>' if strict else '>='} {lo:g} {unit}")
    return float(v)


@dataclass(frozen=True)
class DCDrives:
    """The dc motors of the two inputs and the servo amplifier (module docstring).

    Parameters
    ----------
    constant_motor, servo_motor : DCMotor
        Armature data R [ohm], L [H] (> 0), Ke [V s/rad], Kt [N m/A]; their ``inertia``
        is not used (the machine's drive inertias are the shafts').
    supply_voltage : float
        ``V1``, the constant armature voltage of the constant-speed motor. [V]
    proportional_gain, derivative_gain : float
        ``Kg2`` [V/rad] and ``Kv2`` [V s/rad] on the servo motor's shaft angle.
    feed_forward : bool
        Add the inverse-dynamics voltage ``V_ff`` (True) or not (the thesis' law).
    servo_voltage_limit : float
        ``|V2| <=`` this; ``inf``: none (the thesis' model). [V]
    viscous_constant, coulomb_constant, viscous_servo, coulomb_servo : float
        Friction ``b`` [N m s/rad] and ``c`` [N m] on the motor shafts.
    coulomb_smoothing_speed : float
        ``w_s`` of ``tanh(w / w_s)``. [rad/s]
    """

    constant_motor: DCMotor
    servo_motor: DCMotor
    supply_voltage: float
    proportional_gain: float
    derivative_gain: float
    feed_forward: bool = True
    servo_voltage_limit: float = math.inf
    viscous_constant: float = 0.0
    coulomb_constant: float = 0.0
    viscous_servo: float = 0.0
    coulomb_servo: float = 0.0
    coulomb_smoothing_speed: float = 0.05

    def __post_init__(self):
        for f, m in (("constant_motor", self.constant_motor), ("servo_motor", self.servo_motor)):
            if not isinstance(m, DCMotor):
                raise InputError(f, type(m).__name__, "must be a DCMotor")
            if not m.inductance > 0:
                raise InputError(f"{m.name}.inductance", m.inductance,
                                 "must be > 0 H (the current is a state)")
        _finite("supply_voltage", self.supply_voltage, "V")
        _finite("proportional_gain", self.proportional_gain, "V/rad", 0.0)
        _finite("derivative_gain", self.derivative_gain, "V s/rad", 0.0)
        if not isinstance(self.feed_forward, bool):
            raise InputError("feed_forward", self.feed_forward, "must be true or false")
        v = self.servo_voltage_limit
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise InputError("servo_voltage_limit", v, "must be > 0 V (inf: none)")
        for f in ("viscous_constant", "coulomb_constant", "viscous_servo", "coulomb_servo"):
            _finite(f, getattr(self, f), "N m s/rad" if f.startswith("viscous") else "N m", 0.0)
        _finite("coulomb_smoothing_speed", self.coulomb_smoothing_speed, "rad/s", 0.0, True)

    def to_dict(self) -> dict:
        """The ``drives`` entry of the summary (SI units in the names)."""
        def motor(m):
            return {"name": m.name, "resistance_ohm": m.resistance, "inductance_H": m.inductance,
                    "emf_constant_V_s_rad": m.emf_constant,
                    "torque_constant_Nm_A": m.torque_constant,
                    "rated_torque_Nm": m.rated_torque, "rated_speed_rad_s": m.rated_speed}
        d = asdict(self)
        out = {"constant_motor": motor(self.constant_motor), "servo_motor": motor(self.servo_motor),
               "supply_voltage_V": self.supply_voltage, "Kg2_V_rad": self.proportional_gain,
               "Kv2_V_s_rad": self.derivative_gain, "feed_forward": self.feed_forward,
               "servo_voltage_limit_V": (None if math.isinf(self.servo_voltage_limit)
                                         else self.servo_voltage_limit)}
        out["friction"] = {k: d[k] for k in ("viscous_constant", "coulomb_constant",
                                             "viscous_servo", "coulomb_servo",
                                             "coulomb_smoothing_speed")}
        return out


def _friction(b, c, ws, w):
    return b * w + c * math.tanh(w / ws)


def design_dc_drives(machine, analysis, constant_motor: DCMotor | None = None,
                     servo_motor: DCMotor | None = None, bandwidth: float = 60.0,
                     damping: float = 0.9, feed_forward: bool = True,
                     flywheel_inertia: float | None = None, **friction) -> DCDrives:
    """The drives of the module docstring for a motion analysed by
    :func:`~hymac.analysis.two_input.analyse_motion_two_input`: ``V1`` from the mean
    torque at the nominal speed, ``Kg2``, ``Kv2`` from the torque-source loop's gains of
    ``bandwidth`` [rad/s] and ``damping`` [-].

    Parameters
    ----------
    constant_motor, servo_motor : DCMotor or None
        None: the bundled thesis rig's (:func:`hymac.config.load_rig`).
    feed_forward : bool
        :attr:`DCDrives.feed_forward`.
    flywheel_inertia : float or None
        As :func:`~hymac.simulation.two_input.simulate_two_input` (the gains use the servo
        side only, so it does not enter). [kg m^2]
    **friction
        :class:`DCDrives` friction fields.
    """
    if constant_motor is None or servo_motor is None:
        from hymac.config import load_rig
        rig = load_rig()
        constant_motor = constant_motor or rig.constant_speed_motor
        servo_motor = servo_motor or rig.servo_motor
    setup = loop_setup(machine, analysis, flywheel_inertia, 1, bandwidth, damping)
    c = dict(zip(CONTROL_FIELDS, setup.control.tolist()))
    m1, m2 = constant_motor, servo_motor
    ws = friction.get("coulomb_smoothing_speed", 0.05)
    om1 = c["n1"] * c["w_nom"]
    f1 = _friction(friction.get("viscous_constant", 0.0), friction.get("coulomb_constant", 0.0),
                   ws, om1)
    v1 = m1.emf_constant * om1 + m1.resistance * (c["t1_mean"] + f1) / m1.torque_constant
    scale = m2.resistance / (m2.torque_constant * c["n2"] ** 2)
    kg2 = c["kp"] * scale
    kv2 = max(0.0, c["kd"] * scale - (m2.emf_constant if feed_forward else 0.0))
    return DCDrives(m1, m2, float(v1), float(kg2), float(kv2), feed_forward, **friction)


@dataclass(frozen=True)
class DCSetup:
    """One dc run, from :func:`dc_setup`: the torque-source loop's set-up ``base`` (the
    splines, the packed linkage, the crank starts), the parameter row ``p``
    (:data:`~hymac.simulation.two_input_dc_kernel.DC_FIELDS`), the start row ``y0``
    (:data:`~hymac.simulation.two_input_dc_kernel.DC_STATE`), the step ``h`` [s], the
    steps per cycle, the cycles and the recorded steps ``keep``."""

    base: object
    drives: DCDrives
    p: np.ndarray
    y0: np.ndarray
    h: float
    steps: int
    cycles: int
    keep: np.ndarray

    def args(self):
        """The kernel's arguments after ``p``: linkage (the packed parameters, which carry
        the bodies for the direct terms), splines, load."""
        prm, _bodies, breaks, cc, fc, lpos, lforce, stroke = self.base.compiled
        return prm, breaks, cc, fc, lpos, lforce, stroke


def dc_setup(machine, analysis, drives: DCDrives | None = None, flywheel_inertia=None,
             cycles: int = 3, samples: int = 360, spec=None, steps: int | None = None,
             bandwidth: float = 60.0, damping: float = 0.9,
             load_feedforward: str = "state") -> DCSetup:
    """Check the arguments of :func:`simulate_two_input_dc` and build its :class:`DCSetup`."""
    if drives is None:
        drives = design_dc_drives(machine, analysis, bandwidth=bandwidth, damping=damping,
                                  flywheel_inertia=flywheel_inertia)
    if not isinstance(drives, DCDrives):
        raise InputError("drives", type(drives).__name__, "must be a DCDrives")
    base = loop_setup(machine, analysis, flywheel_inertia, cycles, bandwidth, damping,
                      samples, spec, max(samples, 16), load_feedforward=load_feedforward)
    if base.compiled is None:
        raise InputError("linkage", type(analysis.linkage).__name__,
                         "the dc model runs compiled: a five-bar or a seven-link press with a "
                         "ProcessLoad or none")
    n, p = dc_slots(base, drives, samples, steps)
    y0 = np.zeros(K.N_DC_STATE)
    y0[:4] = base.y0
    _, _, breaks, cc, fc, *_ = base.compiled
    v2, _, _ = K.dc_outputs(y0[None, :].copy(), p, breaks, cc, fc,
                            _load_ff(base, y0[None, :4], np.zeros(1)))
    # the armatures in their steady state at the start: L I' = 0
    y0[4] = (p[K.V1] - p[K.KE1] * p[K.N1] * y0[2]) / p[K.R1]
    y0[5] = (v2[0] - p[K.KE2] * p[K.N2] * y0[3]) / p[K.R2]
    keep = np.unique(np.linspace(0, n, samples, endpoint=False).astype(np.int64))
    return DCSetup(base, drives, p, y0, base.period / n, n, cycles, keep)


def _run(setup: DCSetup, steps: int | None = None):
    """``(samples, start, end, switches)`` of the last cycle: the recorded rows, the state at
    its start and at its end (``steps`` a cycle: default the set-up's), and the process
    load's located switches (:class:`~hymac.simulation.two_input.LoadSwitches`, None
    without a load)."""
    n = setup.steps if steps is None else steps
    keep = setup.keep if steps is None else np.zeros(1, np.int64)
    out = np.empty((len(keep), K.N_DC_STATE))
    final = np.empty(K.N_DC_STATE)
    events = np.empty((MAX_EVENTS, N_EVENT_FIELDS))
    count = np.zeros(3, np.int64)
    status = K.run_dc_loop(setup.y0, setup.base.period / n, np.int64(n),
                           np.int64(setup.cycles), keep, setup.p, *setup.args(), out, final,
                           events, count)
    if status:
        c = (status - 1) // n
        raise InputError("simulation", f"cycle {c + 1}",
                         f"the state became non-finite at t = {status * setup.base.period / n * 1e3:.6g} ms "
                         "(the linkage left its assembly)")
    return out, out[0].copy(), final, run_switches(setup.base, setup.cycles, events, count)


def run_switches(base, cycles: int, events, count):
    """The process load's located switches in the last of ``cycles`` cycles of a compiled
    drive loop on the set-up ``base`` (:class:`~hymac.simulation.two_input.LoadSwitches`
    from the kernel's event ring ``events`` and ``count``; None without a load)."""
    if base.compiled[7] == 0:
        return None
    period = base.period
    return load_switches(latest_switches(events, count), count, (cycles - 1) * period,
                         cycles * period)


def _stored(setup: DCSetup, y) -> dict:
    """Kinetic, potential and magnetic energy of state row ``y``. [J]"""
    from hymac.linkage.two_input.compiled import dynamics_terms
    prm, bodies = setup.base.compiled[:2]
    q1, q2, w1, w2, i1, i2 = (float(v) for v in y[:6])
    m11, m12, m22, *_ = dynamics_terms(q1, q2, w1, w2, prm, bodies)
    p = setup.p
    kin = 0.5 * ((m11 + p[K.J1]) * w1 * w1 + 2.0 * m12 * w1 * w2 + (m22 + p[K.J2]) * w2 * w2)
    pot = getattr(setup.base.linkage, "potential_energy", None)
    return {"kinetic": kin, "potential": float(pot(q1, q2)) if pot is not None else 0.0,
            "magnetic": 0.5 * (p[K.L1] * i1 * i1 + p[K.L2] * i2 * i2)}


def _terms(start, end, stored) -> dict:
    """The balance's terms between state rows ``start`` and ``end``, ``stored`` their
    stored energies (:func:`_stored`, or interpolated as the rows,
    :mod:`hymac.simulation.two_input_turn_ends`). [J]"""
    a, b = stored
    d = end - start
    return {"electrical_J": d[6] + d[7], "copper_J": d[8], "friction_J": d[9],
            "load_work_J": d[10], "constant_mismatch_J": d[11],
            "kinetic_change_J": b["kinetic"] - a["kinetic"],
            "potential_change_J": b["potential"] - a["potential"],
            "magnetic_change_J": b["magnetic"] - a["magnetic"],
            "_el": (d[6], d[7])}


_REST = ("copper_J", "friction_J", "load_work_J", "constant_mismatch_J", "kinetic_change_J",
         "potential_change_J", "magnetic_change_J")

#: The state row's cumulative energy columns (``E_el1`` ... ``E_mis``,
#: :data:`~hymac.simulation.two_input_dc_kernel.DC_STATE`). [J]
CUMULATIVE = slice(6, 12)


def energy_balance(setup: DCSetup, start, end, halved=None) -> dict:
    """The energy balance of the module docstring between state rows ``start`` and ``end``
    [J]; ``halved``: ``(start, end)`` of the same interval at half the step, for the bound.

    Returns
    -------
    dict
        ``electrical_J`` (and ``electrical_by_motor_J``), ``copper_J``, ``friction_J``,
        ``load_work_J``, ``kinetic_change_J``, ``potential_change_J``,
        ``magnetic_change_J``, ``constant_mismatch_J``, ``closure_J`` (electrical in less
        all the others) and ``closure_bound_J``: the bound from the change of the
        residual on halving the step, for any order ``k >= 1/2`` of its convergence (RK4:
        4, the load's switches located), plus a round-off floor
        (:func:`hymac.simulation.steps.halving_bound`).  NaN without ``halved``.  The
        span is the design period (through
        :func:`~hymac.simulation.two_input_machine.run_machine` the last crank turn's
        balance replaces it, :func:`hymac.simulation.two_input_dc_energy.turn_balance`).
    """
    def ends(a, b):
        return a, b, (_stored(setup, a), _stored(setup, b))
    return dc_balance(ends(start, end), None if halved is None else ends(*halved),
                      float(setup.base.period), setup.steps * setup.cycles)


def dc_balance(ends, halved, duration: float, steps: int) -> dict:
    """:func:`energy_balance` over one span: ``ends`` ``(start, end, stored)`` the state
    rows at the span's ends and their stored energies; ``halved`` the same of the run at
    half the step at the same instants (None: no bound, NaN); ``duration`` [s]; ``steps``
    the run's RK4 steps (the bound's round-off floor).  Every term is a difference of the
    same two rows, so the closure is the kernel's quadrature residual over the span."""
    t = _terms(*ends)
    e1, e2 = t.pop("_el")
    out = {"duration_s": float(duration), **{k: float(v) for k, v in t.items()}}
    out["electrical_by_motor_J"] = {"constant_speed_motor": float(e1), "servo": float(e2)}
    th = None if halved is None else _terms(*halved)
    out["closure_J"], out["closure_bound_J"] = balance_closure(t, th, _REST, steps)
    return out


def stretch_rows(setup: DCSetup, steps: int, cycles: int, keep):
    """``(rows, final)``: the run of ``setup`` at ``steps`` RK4 steps a cycle over
    ``cycles`` cycles as one stretch of the kernel (``cycles steps`` steps: the same steps
    as the run of ``cycles`` cycles, bit for bit -- the kernel's loop sees the cycle only
    through the step's count from the run's start, ``c steps + i``, its events' times),
    recording the state before each step ``keep`` counted from the run's start (ascending)
    and the end."""
    keep = np.ascontiguousarray(keep, np.int64)
    out = np.empty((len(keep), K.N_DC_STATE))
    final = np.empty(K.N_DC_STATE)
    events = np.empty((MAX_EVENTS, N_EVENT_FIELDS))
    count = np.zeros(3, np.int64)
    status = K.run_dc_loop(setup.y0, setup.base.period / steps, np.int64(steps * cycles),
                           np.int64(1), keep, setup.p, *setup.args(), out, final, events,
                           count)
    if status:
        raise InputError("simulation", f"cycle {(status - 1) // steps + 1}",
                         f"the state became non-finite at t = "
                         f"{status * setup.base.period / steps * 1e3:.6g} ms (the linkage "
                         "left its assembly)")
    return out, final


def dc_slots(base, drives: DCDrives, samples: int, steps: int | None) -> tuple[int, np.ndarray]:
    """The RK4 steps a cycle and the dc kernel's parameter slots of a run: ``n`` the most of
    ``samples``, ``steps`` (16 ... :data:`MAX_DC_STEPS`) and
    :data:`STEPS_PER_TIME_CONSTANT` steps per the faster armature's ``L / R`` over the
    cycle; ``p`` the control row's ``q10, q20, n1, n2, J1, J2``, both motors' ``R, L, K_E,
    K_T``, the supply voltage, the amplifier's gains and voltage limit, the feed-forward flag
    and the friction constants (the slots of
    :mod:`hymac.simulation.two_input_dc_kernel`), for the five-bar's and press' model and
    the differential machine's (:mod:`hymac.simulation.two_input_dc_differential`)."""
    m1, m2 = drives.constant_motor, drives.servo_motor
    tau = min(m1.inductance / m1.resistance, m2.inductance / m2.resistance)
    need = int(math.ceil(STEPS_PER_TIME_CONSTANT * base.period / tau))
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int)
                              or not 16 <= steps <= MAX_DC_STEPS):
        raise InputError("steps", steps, f"must be a whole number in [16, {MAX_DC_STEPS}]")
    n = max(samples, need, steps or 0)
    if n > MAX_DC_STEPS:
        raise InputError("steps", n, f"the armature time constant {tau * 1e3:.3g} ms needs "
                         f"{need} RK4 steps a cycle, more than {MAX_DC_STEPS}")
    c = dict(zip(CONTROL_FIELDS, base.control.tolist()))
    vmax = drives.servo_voltage_limit
    p = np.array([c["q10"], c["q20"], c["n1"], c["n2"], c["J1"], c["J2"],
                  m1.resistance, m1.inductance, m1.emf_constant, m1.torque_constant,
                  m2.resistance, m2.inductance, m2.emf_constant, m2.torque_constant,
                  drives.supply_voltage, drives.proportional_gain, drives.derivative_gain,
                  1e300 if math.isinf(vmax) else vmax, 1.0 if drives.feed_forward else 0.0,
                  drives.viscous_constant, drives.coulomb_constant, drives.viscous_servo,
                  drives.coulomb_servo, drives.coulomb_smoothing_speed,
                  c["load_ff"] if base.compiled is not None and base.compiled[7] != 0 else 0.0],
                 float)
    return n, p


def _load_ff(base, states, tt, switches=None) -> np.ndarray:
    """The load feed-forward [N m] the amplifier added at the rows ``(q1, q2, q1', q2')``
    of ``states`` (times ``tt`` [s]; zero in the ``switches``' sticks -- :func:`_stick_ff`
    adds the holding force's there --, without a load and with
    ``load_feedforward="phase"``), eq. (1) of
    :mod:`hymac.simulation.two_input_load_feedforward`."""
    tld = _sample_load_torques(base, np.ascontiguousarray(states), tt,
                               () if switches is None else switches.sticks)
    return np.zeros(len(states)) if tld is None else tld


def simulate_two_input_dc(machine, analysis, drives: DCDrives | None = None,
                          flywheel_inertia: float | None = None, cycles: int = 3,
                          samples: int = 360, spec=None, steps: int | None = None,
                          bandwidth: float = 60.0, damping: float = 0.9,
                          energy_bound: bool = True,
                          load_feedforward: str = "state") -> SimulationResult:
    """Simulate ``cycles`` cycles of the dc-driven machine (module docstring).

    Parameters
    ----------
    machine : TwoInputMachine
    analysis : TwoInputAnalysis
    drives : DCDrives or None
        None: :func:`design_dc_drives` with the thesis rig's motors.
    flywheel_inertia : float or None
        On the constant-speed motor's shaft; None: the analysis'. [kg m^2]
    cycles : int
        1 ... :data:`~hymac.simulation.two_input.MAX_CYCLES`.
    samples : int
        Samples of the last cycle (16 ... 20000).
    spec : MotionSpec or None
        For the process load (default ``machine.motions[analysis.name]``).
    steps : int or None
        RK4 steps per cycle; at least :data:`STEPS_PER_TIME_CONSTANT` a shortest armature
        time constant (and ``samples``); <= :data:`MAX_DC_STEPS`.
    bandwidth, damping : float
        Of the command design the gains come from (``drives`` None). [rad/s], [-]
    energy_bound : bool
        Also run at half the step for the energy residual's bound (twice the time).
    load_feedforward : str
        ``"state"`` (default): the amplifier's feed-forward torque is the load-free inverse
        dynamics by phase plus the process load's torque at the state's load region,
        ``-F u_2 / n2`` (:mod:`hymac.simulation.two_input_load_feedforward`, the ideal
        loop's default); ``"phase"``: the analysis' torque with its load at the designed
        phase.  The same without a load.

    Returns
    -------
    SimulationResult
        ``model == "dc"``; the torques are the generated ones, ``Kt I`` [N m];
        ``electrical`` holds the currents and voltages, ``energy`` the balance over the
        last cycle (:func:`energy_balance`).
    """
    setup = dc_setup(machine, analysis, drives, flywheel_inertia, cycles, samples, spec,
                     steps, bandwidth, damping, load_feedforward)
    out, start, end, switches = _run(setup)
    halved = None
    if energy_bound:
        _, s2, e2, _ = _run(setup, 2 * setup.steps)
        halved = (s2, e2)
    energy = energy_balance(setup, start, end, halved)
    return _result(setup, out, energy, switches, end)


def _result(setup: DCSetup, out, energy, switches=None, end=None) -> SimulationResult:
    """The :class:`SimulationResult` of the dc kernel's run of ``setup``: its recorded rows
    ``out``, the ``energy`` balance, the load's ``switches`` and the state ``end`` at the
    last cycle's end (with it the result's ``energy_record``)."""
    from hymac.linkage.two_input.compiled import outputs
    b, p = setup.base, setup.p
    tt = (setup.cycles - 1) * b.period + setup.keep * setup.h
    record = None if end is None else (np.append(tt, setup.cycles * b.period),
                                       np.vstack([out, end]), setup)
    u = outputs(np.ascontiguousarray(out[:, 0]), np.ascontiguousarray(out[:, 1]),
                b.compiled[0])
    _, _, breaks, cc, fc, *_ = b.compiled
    tld, extra = _load_ff(b, out[:, :4], tt, switches), ()
    if switches is not None and switches.sticks and p[K.LFF] != 0.0:
        tld, extra = _stick_ff(setup, out, tt, switches.sticks, tld)
    v2, q2c, _ = K.dc_outputs(np.ascontiguousarray(out), p, breaks, cc, fc, tld)
    return dc_result(setup, out, tt, u, v2, q2c, energy, setup.drives.to_dict(), switches,
                     extra, record)


def _stick_ff(setup: DCSetup, out, tt, sticks, tld) -> tuple:
    """``(T_load, warnings)``: ``tld`` [N m] with the amplifier's feed-forward of the
    holding force at the samples ``out`` (times ``tt``) in the ``sticks``
    (:func:`~hymac.simulation.two_input_dc_kernel.stick_load_ffs`), and the warning where a
    stick had no leverage to feed (:func:`~hymac.simulation.two_input.leverage_warning`)."""
    held = _held(setup.base, tt, sticks)
    ts, fed = K.stick_load_ffs(np.ascontiguousarray(out), held, setup.p, setup.args()[0])
    return (np.where(held != 0.0, ts, tld),
            leverage_warning(setup.base, tt, held, np.where(held != 0.0, fed, 1.0)))


def dc_result(setup, out, tt, u, v2, q2c, energy, drives: dict,
              switches=None, extra_warnings=(), record=None) -> SimulationResult:
    """The :class:`SimulationResult` of a dc run (this module's and the differential's own
    linkage loop, :mod:`hymac.simulation.two_input_dc_differential_linkage`) from its
    samples ``out`` (rows ``q1, q2, q1', q2', i1, i2``) at the times ``tt`` [s], the
    output ``u`` [m] there, the servo amplifier's voltage ``v2`` [V] and the command
    ``q2c`` [rad] (:func:`~hymac.simulation.two_input_dc_kernel.dc_outputs`), the energy
    balance, the drives' record, the load's located switches, further warnings (a
    stick without leverage, :func:`_stick_ff`) and the ``energy_record`` (the rows with
    their cumulative energies, :attr:`SimulationResult.energy_record`; None: none)."""
    b, p = setup.base, setup.p
    q1, q2, w1, w2, i1, i2 = (np.ascontiguousarray(out[:, k]) for k in range(6))
    ud = b.designed(q1 - p[K.Q10])
    t1, t2 = p[K.KT1] * i1, p[K.KT2] * i2
    electrical = {"current1": i1, "current2": i2, "voltage1": np.full(len(q1), p[K.V1]),
                  "voltage2": v2}
    return SimulationResult(tt, q1, w1, q2, w2, u, ud, t2, t1,
                            float((w1.max() - w1.min()) / w1.mean()),
                            float(np.max(np.abs(u - ud))), "exact",
                            q2_command=q2c, reductions=(p[K.N1], p[K.N2]),
                            inertias=(float(p[K.J1]), float(p[K.J2])),
                            cycles=setup.cycles, steps=setup.steps, period=b.period,
                            model="dc", electrical=electrical, energy=energy,
                            warnings=_warnings(setup.drives, t2, p[K.N2] * w2, v2, i2)
                            + tuple(extra_warnings),
                            drives=drives, load_switches=switches, energy_record=record)


def _warnings(drives: DCDrives, torque, speed, voltage, current) -> tuple:
    """The dc run's rating warnings on its report samples (:mod:`hymac.simulation.
    two_input_ratings`' rules, basis :data:`~hymac.simulation.two_input_ratings.SAMPLED`;
    :func:`~hymac.simulation.two_input_machine.run_machine` judges them on the last crank
    turn): the servo's RMS ``torque`` [N m] above its rated torque, its ``speed`` [rad/s]
    above its rated speed, the amplifier's ``voltage`` [V] at its limit, the peaks of the
    armature ``current`` [A] and of the ``voltage`` above their ratings
    (:func:`~hymac.simulation.two_input_ratings.dc_limits`)."""
    from hymac.simulation.two_input_ratings import (SAMPLED, dc_limits, peak_current_warning,
                                                    peak_voltage_warning, rms_warning,
                                                    speed_warning, voltage_limit_warning)
    m = drives.servo_motor
    at = np.abs(voltage) >= drives.servo_voltage_limit * (1 - 1e-12)
    limit_i, limit_v = dc_limits(drives.to_dict()["servo_motor"])
    return (rms_warning(m.name, float(np.sqrt(np.mean(torque ** 2))), m.rated_torque, "rated",
                        SAMPLED, " (a larger motor or reduction)")
            + speed_warning(m.name, float(np.max(np.abs(speed))), m.rated_speed, "rated",
                            SAMPLED)
            + voltage_limit_warning(float(np.mean(at)), SAMPLED)
            + peak_current_warning(m.name, float(np.max(np.abs(current))), limit_i, SAMPLED)
            + peak_voltage_warning(m.name, float(np.max(np.abs(voltage))), limit_v, SAMPLED))
