"""The two-input machine in closed loop with the drives a machine builder buys today: a PMSM
servo with its drive's cascade, and/or a squirrel-cage induction motor as the constant-speed
side (on the mains, or on an inverter holding the design speed), beside the thesis' dc
motors, which stay the default and run on :mod:`hymac.simulation.engine` unchanged.

Mechanics as :mod:`hymac.simulation.model` (lossless differential, eq. 4.13/4.15)::

    M(q) q'' = Q - k 1/2 J_eff'(theta_3) w_3^2,   M = diag(J_1, J_2) + J_eff k k^T
    Q_1 = n_1 T_1 - f_1(w_1) + k_1 (tau_load - f_3),   Q_2 = n_2 T_2 - f_2(w_2) + k_2 (...)

with ``n_i`` the gear ratio motor speed / shaft speed (lossless) and ``J_i`` the shaft's
inertia with the rig's own motor rotor replaced by ``n_i^2`` times the new motor's (and its
flywheel).  The linkage enters through its kernel tabulated on 2048 intervals (an exact
Lagrangian system with that inertia, :mod:`hymac.simulation.tabulated`).

Servo ``kind = "cascade"``: the PMSM of :mod:`hymac.drives.pmsm` in its rotor-flux dq frame
(``L_d = L_q``, peak values), T = 3/2 p psi_T i_q (psi_T from Kt, the back-EMF's psi
from Ke: :mod:`hymac.drives.pmsm`), with the discrete cascade of
:mod:`hymac.drives.cascade` (current PI with decoupling every sample, voltage limit
V_dc / sqrt 3 d-axis first; velocity PI with anti-windup at the peak current; position P
with velocity feed-forward of the command's rate and torque feed-forward ``J_ff alpha_c /
k_T``; encoder quantisation; gains by :func:`hymac.drives.cascade.auto_tune` for the
inertia ``J_ff`` the drive is told: the servo shaft's own plus the mean of k_2^2 J_eff,
referred to the motor).  The position reference is the arrangement's servo command
(electronic cam on theta_1, or time).  Voltages are held between current samples.

Constant side ``kind = "induction"``: the dynamic slip model of :mod:`hymac.drives.induction`
(the torque follows the Kloss torque with the rotor time constant on the mains; on an
inverter a PI speed loop, ``K_p = J w_c``, ``K_i = K_p w_c / 4``, with the torque lag of the
inverter's current loop, torque limited to 0.9 T_k).  Its "electrical" energy is the air-gap
power ``T_e w_field`` and its loss the rotor's slip power ``T_e (w_field - w_m)`` (the
inverter's field speed from the Kloss slip of the torque; stator copper and iron losses
are not modelled).

The PMSM's iron loss is a drag torque on its rotor (:mod:`hymac.simulation.drive_kernel`)
whose power at the rated speed is ``P_fe,N = 3 R_hot (I_0^2 - I_N^2)``: the copper loss the
datasheet's derating from the stall to the rated point displaces, with the winding at its
thermal limit (``R_hot = R (1 + alpha (T_lim - 20 degC))`` of the motor's thermal network;
the catalogue's R taken at 20 degC, as :mod:`hymac.drives.drive_catalogue` takes it).

Energy quadratures (:func:`energy_residual`): ``E_el1 + E_el2 = E_loss1 + E_cu2 + E_fe2 +
E_mm2 + E_fr + W_load + Delta(T + W_mag)`` (``E_mm2`` the PMSM's back-EMF energy from Ke less
its shaft energy from Kt, zero when Kt = sqrt 3 Ke), ``W_mag = 1/2 L_1 I_1^2 + 1/2 L_2 I_2^2`` (dc) or ``3/4 L (i_q^2 +
i_d^2)`` (PMSM, peak values); it closes to the integrator's accuracy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from hymac.drives.cascade import CascadeGains, auto_tune
from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.drives.induction import InductionMotor, stator_current
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.drives.pmsm import PMSM
from hymac._validate import non_negative
from hymac.errors import HymacError, InputError
from hymac.linkage.four_bar import FourBar
from hymac.simulation import drive_kernel as K
from hymac.simulation.kernels import tabulated_kernel
from hymac.simulation.tabulated import tabulate

__all__ = ["DriveMachine", "DriveRun", "build_drive_machine", "simulate_drives", "output_key",
           "energy_residual", "DriveDivergence", "DEFAULT_CATALOGUES", "drive_motor"]

#: Catalogues searched for a motor when the drive names none.
DEFAULT_CATALOGUES = ("drives-sourced.toml", "drives-example.toml")
TABLE_INTERVALS = 2048
MAX_SUBSTEPS = 256


class DriveDivergence(HymacError, ArithmeticError):
    """The drive-machine simulation blew up (non-finite state or absurd speed)."""


@dataclass(frozen=True, eq=False)
class DriveMachine:
    """A motion setup with its drives, ready to integrate (:func:`build_drive_machine`).

    Attributes
    ----------
    name : str
    params : ndarray
        The compiled loop's parameter vector (:mod:`hymac.simulation.drive_kernel`).
    setup : MotionSetup
    servo_drive, constant_drive : ServoDrive, ConstantDrive
    pmsm : PMSM or None
    gains : CascadeGains or None
    induction : InductionMotor or None
    ts : float
        Control sample (current loop). [s]
    nv, npos : int
        Velocity and position loop periods in control samples.
    substeps : int
        RK4 steps per control sample.
    table : ndarray
        The tabulated linkage kernel (:func:`hymac.simulation.tabulated.tabulate`).
    load : ndarray
        Crank torque table over one revolution (zeros: no process load). [N m]
    notes : tuple of str
    servo_thermal, constant_thermal : ThermalNetwork or None
        The motors' two-node thermal networks (:mod:`hymac.drives.thermal`; from the
        catalogue entry, or as given); None: the model has none (the thesis' dc motors).
    """

    name: str
    params: np.ndarray
    setup: object
    servo_drive: ServoDrive
    constant_drive: ConstantDrive
    pmsm: PMSM | None
    gains: CascadeGains | None
    induction: InductionMotor | None
    ts: float
    nv: int
    npos: int
    substeps: int
    table: np.ndarray
    load: np.ndarray
    notes: tuple = ()
    servo_thermal: object = None
    constant_thermal: object = None

    def kinetic_energy(self, y) -> np.ndarray:
        """1/2 J_1 w_1^2 + 1/2 J_2 w_2^2 + 1/2 J_eff w_3^2 of states ``y`` (..., N_Y). [J]"""
        p = self.params
        y = np.asarray(y, float)
        th3 = p[K.K1] * y[..., 0] + p[K.K2] * y[..., 4] + p[K.TH30]
        J = np.vectorize(lambda th: tabulated_kernel(th, self.table)[0])(th3)
        w3 = p[K.K1] * y[..., 1] + p[K.K2] * y[..., 5]
        j1 = p[K.J1] if self.setup.plant.constant_present else 0.0
        return 0.5 * (j1 * y[..., 1] ** 2 + p[K.J2] * y[..., 5] ** 2 + J * w3 * w3)

    def magnetic_energy(self, y) -> np.ndarray:
        """Energy in the windings' inductances (module docstring). [J]"""
        p = self.params
        y = np.asarray(y, float)
        e = 0.5 * p[K.L1] * y[..., 2] ** 2 if p[K.CKIND] == 0.0 else 0.0 * y[..., 2]
        if p[K.SKIND] == 0.0:
            return e + 0.5 * p[K.L2] * y[..., 6] ** 2
        return e + 0.75 * p[K.LS] * (y[..., 6] ** 2 + y[..., 7] ** 2)


def _catalogue_entry(paths, kind: str, name: str, field_name: str):
    cat = load_drive_catalogue(*(paths or DEFAULT_CATALOGUES))
    items = cat.servos if kind == "servo" else cat.inductions
    for e in items:
        if e.name == name:
            return e
    names = ", ".join(repr(e.name) for e in items) or "(none)"
    what = "a servo" if kind == "servo" else "an induction"
    raise InputError(field_name, name, f"is not {what} motor of the catalogue {cat.source}; "
                     f"it lists {names}")


def drive_motor(drive, kind: str, field_name: str, motor, thermal):
    """The motor of ``drive`` (a :class:`ServoDrive` or :class:`ConstantDrive`) and its
    thermal network: ``motor`` and ``thermal`` where given, else the catalogue entry named
    ``drive.motor`` (in ``drive.catalogue`` or the default catalogues), renamed after the
    entry, with the entry's network unless ``thermal`` is given."""
    if motor is not None:
        return motor, thermal
    entry = _catalogue_entry((drive.catalogue,) if drive.catalogue else None, kind,
                             drive.motor, field_name)
    return replace(entry.motor, name=entry.name), entry.thermal if thermal is None else thermal



def cascade_slots(p, pmsm: PMSM, sd: ServoDrive, n2: float, j_ff: float, s_net) -> CascadeGains:
    """Fill the PMSM servo's slots of a drive kernel's parameter vector ``p`` (the slot
    names of :mod:`hymac.simulation.drive_kernel`: the motor, its cascade's gains auto-tuned
    by :func:`hymac.drives.cascade.auto_tune` for the inertia ``j_ff`` the drive is told
    [kg m^2, on the motor], the feed-forward switch and the iron loss at the rated speed,
    with the winding at its thermal limit when ``s_net`` (its thermal network) is given);
    ``n2`` the gear ratio motor speed / shaft speed.  Shared by the slider-crank machine and
    the two-input machine (:mod:`hymac.simulation.two_input_ac`).

    Returns
    -------
    CascadeGains
        The tuned gains (their rates give the kernels' sampling).
    """
    gains = auto_tune(pmsm, j_ff, sd.current_rate, sd.velocity_rate, sd.position_rate,
                      sd.encoder_counts)
    p[K.SKIND] = 1.0
    p[K.N2], p[K.RS], p[K.LS], p[K.PP], p[K.PSI] = (n2, pmsm.resistance, pmsm.inductance,
                                                     pmsm.pole_pairs, pmsm.psi)
    p[K.PSIT] = pmsm.psi_torque
    p[K.VMAX], p[K.IMAX] = pmsm.v_max, math.sqrt(2.0) * pmsm.peak_current
    p[K.KPI], p[K.TII], p[K.KPV], p[K.TIV], p[K.KV] = (gains.kp_i, gains.ti_i, gains.kp_v,
                                                      gains.ti_v, gains.kv)
    p[K.COUNTS], p[K.FF], p[K.JFF] = float(gains.counts), float(sd.feedforward), j_ff
    hot = 1.0 if s_net is None else 1.0 + s_net.alpha * (s_net.limit - 20.0)
    p[K.FE2] = hot * float(pmsm.speed_loss(pmsm.rated_speed))
    p[K.WN2], p[K.BFE] = pmsm.rated_speed, pmsm.iron_loss_exponent
    return gains

def build_drive_machine(setup, rig, servo_drive: ServoDrive | None = None,
                        constant_drive: ConstantDrive | None = None, *,
                        substeps: int = 4, servo_motor: PMSM | None = None,
                        induction_motor: InductionMotor | None = None,
                        servo_extra_inertia: float = 0.0, servo_thermal=None,
                        constant_thermal=None) -> DriveMachine:
    """Replace the drives of a motion ``setup`` (:func:`hymac.simulation.cases.motion_setup`)
    of ``rig`` by ``servo_drive`` and ``constant_drive`` (default: the rig's own
    ``rig.servo_drive``, ``rig.constant_drive``).

    Parameters
    ----------
    setup : MotionSetup
    rig : hymac.config.Rig
    servo_drive, constant_drive : ServoDrive, ConstantDrive or None
    substeps : int
        Least RK4 steps per control sample (1 ... 64); more are taken where a time constant
        of the plant asks for them (h <= 0.2 of the fastest).
    servo_motor, induction_motor : PMSM, InductionMotor or None
        The motors themselves, instead of looking the drives' names up in a catalogue.
    servo_extra_inertia : float
        Inertia on the servo motor's shaft besides its rotor (a gearbox's input inertia).
        [kg m^2]
    servo_thermal, constant_thermal : ThermalNetwork or None
        Thermal networks of motors given directly (a catalogue look-up takes the entry's).
    """
    sd = rig.servo_drive if servo_drive is None else servo_drive
    cd = rig.constant_drive if constant_drive is None else constant_drive
    if not isinstance(substeps, int) or not 1 <= substeps <= 64:
        raise InputError("substeps", substeps, "must be an integer in [1, 64]")
    plant = setup.plant
    if plant.differential_efficiency != 1.0:
        raise InputError("differential_efficiency", plant.differential_efficiency,
                         "must be 1 with a catalogue drive (this model's differential is lossless)")
    if not plant.servo_present:
        raise InputError("arrangement", setup.name, "needs a servo")
    table = tabulate(*setup.linkage.kernel(), TABLE_INTERVALS)
    p = np.zeros(K.N_P)
    p[K.K1], p[K.K2] = plant.k_constant, plant.k_servo
    p[K.B1], p[K.C1] = plant.viscous_constant, plant.coulomb_constant
    p[K.B2], p[K.C2] = plant.viscous_servo, plant.coulomb_servo
    p[K.B3], p[K.C3] = plant.viscous_crank, plant.coulomb_crank
    p[K.WS], p[K.TH30] = plant.coulomb_smoothing_speed, plant.crank_angle_offset
    notes = list(setup.notes)
    w1d = float(setup.design_constant_speed)
    fastest = math.inf
    # ---------------------------------------------------------------- constant side
    induction = None
    c_net, s_net = constant_thermal, servo_thermal
    j1 = plant.inertia_constant if plant.constant_present else 1.0
    if cd.kind == "dc":
        m1 = plant.constant_motor
        p[K.CKIND] = 0.0
        p[K.V1] = plant.supply_voltage if plant.constant_present else 0.0
        p[K.R1], p[K.L1], p[K.KE1], p[K.KT1] = (m1.resistance, m1.inductance, m1.emf_constant,
                                                m1.torque_constant)
        if plant.constant_present:
            fastest = min(fastest, m1.inductance / m1.resistance)
    else:
        if not plant.constant_present:
            raise InputError("constant_drive.kind", cd.kind,
                             f"{setup.name} has no constant-speed motor")
        induction, c_net = drive_motor(cd, "induction", "constant_drive.motor",
                                        induction_motor, c_net)
        n1 = cd.gear_ratio if cd.gear_ratio is not None else induction.rated_speed / w1d
        j1 = plant.inertia_constant - rig.constant_speed_motor.inertia + n1 ** 2 * (
            induction.inertia + cd.flywheel)
        p[K.CKIND] = 1.0 if cd.supply == "mains" else 2.0
        p[K.N1], p[K.TK], p[K.SK] = n1, induction.breakdown_torque, induction.breakdown_slip
        p[K.WSYN] = induction.synchronous_speed
        p[K.TMAX1] = 0.9 * induction.breakdown_torque
        j_m = j1 / n1 ** 2
        if cd.supply == "mains":
            p[K.TAU1] = induction.rotor_time_constant
            slope = 2.0 * induction.breakdown_torque / (induction.breakdown_slip
                                                         * induction.synchronous_speed)
            fastest = min(fastest, p[K.TAU1], j_m / slope)
        else:
            p[K.TAU1] = cd.torque_lag
            p[K.WREF1] = n1 * w1d
            p[K.KP1] = j_m * cd.bandwidth
            p[K.KI1] = p[K.KP1] * cd.bandwidth / 4.0
            fastest = min(fastest, cd.torque_lag, 1.0 / cd.bandwidth)
        notes.append(f"{setup.name}: constant-speed side = {induction.name} on the "
                     f"{cd.supply}, gear ratio {n1:.4g} (motor/shaft)"
                     + ("" if cd.gear_ratio is not None else " = rated speed / design speed"))
    p[K.J1] = j1
    # ---------------------------------------------------------------- servo side
    pmsm = gains = None
    j2 = plant.inertia_servo
    if sd.kind == "pd":
        m2 = plant.servo_motor
        p[K.SKIND] = 0.0
        p[K.R2], p[K.L2], p[K.KE2], p[K.KT2] = (m2.resistance, m2.inductance, m2.emf_constant,
                                                m2.torque_constant)
        p[K.KG2], p[K.KV2], p[K.VLIM2] = (plant.proportional_gain, plant.derivative_gain,
                                          plant.servo_voltage_limit)
        fastest = min(fastest, m2.inductance / m2.resistance)
        ts, nv, npos = 1.0 / 16000.0, 1, 8
    else:
        pmsm, s_net = drive_motor(sd, "servo", "servo.motor", servo_motor, s_net)
        if pmsm.resistance <= 0 or pmsm.inductance <= 0:
            raise InputError("servo.motor", sd.motor,
                             "the cascade needs the motor's winding resistance and inductance "
                             "(resistance_line_line, inductance_line_line in the catalogue)")
        n2 = sd.gear_ratio
        j2 = plant.inertia_servo - rig.servo_motor.inertia + n2 ** 2 * (
            pmsm.inertia + non_negative("servo_extra_inertia", servo_extra_inertia, "kg m^2"))
        j_eff = table[2:2 + TABLE_INTERVALS]          # J_eff on the grid, end point excluded
        j_ff = (j2 + plant.k_servo ** 2 * float(np.mean(j_eff))) / n2 ** 2
        gains = cascade_slots(p, pmsm, sd, n2, j_ff, s_net)
        if s_net is None:
            notes.append(f"{setup.name}: {pmsm.name} without a thermal network: iron loss "
                         "with the winding resistance cold, no temperatures")
        fastest = min(fastest, pmsm.inductance / pmsm.resistance)
        ts = 1.0 / gains.current_rate
        nv = int(round(gains.current_rate / gains.velocity_rate))
        npos = int(round(gains.current_rate / gains.position_rate))
        notes.append(f"{setup.name}: servo = {pmsm.name} with the cascade (auto-tuned for "
                     f"J = {j_ff:.4g} kg m^2 on the motor), gear ratio {n2:g}")
    p[K.J2] = j2
    # ---------------------------------------------------------------- command and load
    cmd = setup.command
    if cmd.kind not in ("time", "master"):
        raise InputError("command", cmd.kind, "must be a time or cam (master) table")
    if cmd.hold:
        raise InputError("command.hold", True, "a held (step) command has no rate to feed forward")
    p[K.CMK] = 1.0 if cmd.kind == "time" else 2.0
    p[K.CMO], p[K.CMS], p[K.CMN] = cmd.origin, cmd.spacing, float(cmd.angle.size)
    p[K.CMI] = float(cmd.angle[-1] - cmd.angle[0])
    load = np.zeros(3)
    if setup.load is not None and setup.load.present:
        load = np.ascontiguousarray(setup.load.torque, float)
        p[K.LDP], p[K.LDS] = 1.0, setup.load.spacing
    sub = max(substeps, int(math.ceil(ts / (0.2 * fastest)))) if math.isfinite(fastest) else substeps
    if sub > MAX_SUBSTEPS:
        raise InputError("substeps", sub, f"the plant's fastest time constant {fastest:.3g} s "
                         f"needs more than {MAX_SUBSTEPS} RK4 steps per control sample")
    kinds = f"{sd.kind}+{cd.kind}" + ("" if cd.kind == "dc" else f"-{cd.supply}")
    return DriveMachine(f"{setup.name}-{kinds}", p, setup, sd, cd, pmsm, gains, induction, ts,
                        nv, npos, sub, table, load, tuple(notes), s_net, c_net)


def output_key(linkage) -> str:
    """Name of the output-error series: ``slider_error_m`` for a slider-crank,
    ``output_error_rad`` for a four-bar's rocker."""
    return "output_error_rad" if isinstance(linkage, FourBar) else "slider_error_m"


def energy_residual(machine: DriveMachine, y, y_start) -> np.ndarray:
    """``E_el1 + E_el2 - E_loss1 - E_cu2 - E_fe2 - E_mm2 - E_fr - W_load - Delta(T + W_mag)``
    between ``y_start`` and the states ``y`` (module docstring; ``E_mm2`` the PMSM's
    Kt/Ke mismatch, :mod:`hymac.drives.pmsm`): zero to integration error. [J]"""
    y = np.asarray(y, float)
    d = y - y_start
    supplied = (d[..., 8] + d[..., 10] - d[..., 9] - d[..., 11] - d[..., 12] - d[..., 13]
                - d[..., 14] - d[..., 15])
    stored = (machine.kinetic_energy(y) - machine.kinetic_energy(y_start)
              + machine.magnetic_energy(y) - machine.magnetic_energy(y_start))
    return supplied - stored


@dataclass(frozen=True, eq=False)
class DriveRun:
    """Samples at the position-loop rate (2 kHz by default) of a drive-machine run.

    Attributes
    ----------
    machine : DriveMachine
    time : ndarray
        [s]
    states : ndarray, shape (n, N_Y)
    series : dict of str -> ndarray
        Named histories, SI (the key names their unit).
    voltage_limited, current_limited : float
        Shares of current-loop samples at the voltage limit and of velocity-loop samples
        at the current limit. [-]
    """

    machine: DriveMachine
    time: np.ndarray
    states: np.ndarray
    series: dict = field(default_factory=dict)
    voltage_limited: float = 0.0
    current_limited: float = 0.0

    @property
    def name(self) -> str:
        return self.machine.name

    def last_cycle(self) -> np.ndarray:
        """Mask of the samples of the last period."""
        return self.time >= self.time[-1] - self.machine.setup.period * (1 - 1e-9)

    def summary(self) -> dict:
        """Figures of the last simulated period (JSON-ready)."""
        m, s, k = self.machine, self.series, self.last_cycle()
        out = {"servo_drive": m.servo_drive.kind, "constant_drive": m.constant_drive.kind,
               "control_sample_s": m.ts, "rk4_substeps": m.substeps,
               "simulated_s": float(self.time[-1])}

        def stats(x):
            x = x[k]
            return {"min": float(x.min()), "max": float(x.max()),
                    "rms": float(np.sqrt(np.mean(x * x)))}
        e = s["following_error_rad"][k]
        out["following_error_rad"] = {"max": float(np.max(np.abs(e)))}
        key = output_key(m.setup.linkage)
        out[key] = {"max": float(np.max(np.abs(s[key][k])))}
        servo = {"torque_Nm": stats(s["servo_motor_torque_Nm"]),
                 "motor_speed_rad_s": stats(s["servo_motor_speed_rad_s"])}
        if m.pmsm is not None:
            g = m.gains
            servo.update(motor=m.pmsm.name, current_rms_A=float(np.sqrt(np.mean(
                s["servo_iq_A"][k] ** 2 / 2.0))), voltage_limited_share=self.voltage_limited,
                current_limited_share=self.current_limited,
                following_error_counts=float(np.max(np.abs(e)) * m.params[K.N2] * g.counts
                                             / (2 * math.pi)),
                gains={"kp_i_V_per_A": g.kp_i, "ti_i_s": g.ti_i, "kp_v_A_s_per_rad": g.kp_v,
                       "ti_v_s": g.ti_v, "kv_per_s": g.kv, "rates_Hz": [g.current_rate,
                       g.velocity_rate, g.position_rate], "encoder_counts": g.counts})
            w = s["servo_motor_speed_rad_s"][k]
            t = s["servo_motor_torque_Nm"][k]
            env = m.pmsm.peak_envelope(w, np.sign(t * w + (w == 0)))
            servo["peak_envelope_margin_Nm"] = float(np.min(env - np.abs(t)))
            for share, what in ((self.current_limited, "current limit (velocity-loop "
                                 "samples)"), (self.voltage_limited, "voltage limit "
                                 "(current-loop samples)")):
                if share > 0.01:
                    out.setdefault("warnings", []).append(
                        f"{m.pmsm.name} at its {what} {share * 100:.3g} % of the time: the "
                        "motor (or its gear ratio) is too small for this motion")
            # one encoder count over the velocity sample is the speed estimate's quantum;
            # the velocity PI turns it into a current-command step K_p,v dw
            dw = 2 * math.pi / g.counts * g.velocity_rate
            servo["velocity_quantum_rad_s"] = dw
            servo["quantisation_current_step_A"] = g.kp_v * dw
            if g.kp_v * dw > 0.1 * m.params[K.IMAX]:
                out.setdefault("warnings", []).append(
                    f"encoder resolution: one count per velocity sample is {dw:.3g} rad/s, a "
                    f"current-command step of {g.kp_v * dw:.3g} A (> 10 % of the peak "
                    f"current {m.params[K.IMAX]:.3g} A): the speed estimate's quantisation "
                    "dominates the torque; use more counts or a lower velocity-loop rate")
        out["servo"] = servo
        const = {"torque_Nm": stats(s["constant_motor_torque_Nm"])}
        w1 = s["omega1_rad_s"][k]
        const["mean_shaft_speed_rad_s"] = float(np.mean(w1))
        const["design_shaft_speed_rad_s"] = float(m.setup.design_constant_speed)
        const["speed_fluctuation"] = float((w1.max() - w1.min()) / np.mean(w1)) \
            if np.mean(w1) != 0 else 0.0
        if m.induction is not None:
            const.update(motor=m.induction.name, supply=m.constant_drive.supply,
                         current_rms_A=float(np.sqrt(np.mean(s["constant_current_A"][k] ** 2))))
        out["constant"] = const
        res = energy_residual(m, self.states, self.states[0])
        scale = float(np.max(np.abs(self.states[:, 8])) + np.max(np.abs(self.states[:, 10])))
        out["energy"] = {"residual_J": float(np.max(np.abs(res))), "scale_J": scale}
        return out


def simulate_drives(machine: DriveMachine, *, cycles: int = 2, start: str = "running") -> DriveRun:
    """Integrate ``machine`` for ``cycles`` periods (1 ... 200) from ``start``: ``"running"``
    (constant-speed side at the design speed in its steady state at zero load, servo on its
    command at rest error-free) or ``"rest"`` (everything zero; an induction motor on the
    mains then starts direct on line)."""
    if not isinstance(cycles, int) or not 1 <= cycles <= 200:
        raise InputError("cycles", cycles, "must be an integer in [1, 200]")
    setup, p = machine.setup, machine.params
    w1d = float(setup.design_constant_speed)
    y0 = np.zeros(K.N_Y)
    if start == "running":
        if setup.plant.constant_present:
            y0[1] = w1d
            if p[K.CKIND] == 0.0:
                y0[2] = (p[K.V1] - p[K.KE1] * w1d) / p[K.R1]
            elif p[K.CKIND] == 1.0:
                s = (p[K.WSYN] - p[K.N1] * w1d) / p[K.WSYN]
                y0[2] = 0.0 if s == 0 else 2 * p[K.TK] / (s / p[K.SK] + p[K.SK] / s)
        th, w = setup.command.evaluate(0.0, 0.0, y0[1])
        y0[4], y0[5] = float(th), float(w)
    elif start != "rest":
        raise InputError("start", start, "must be 'running' or 'rest'")
    steps = int(round(cycles * setup.period / machine.ts))
    steps -= steps % machine.npos
    cmd = setup.command
    speed_limit = 50.0 * (abs(w1d) * max(1.0, p[K.N1]) + float(np.max(np.abs(cmd.rate))) *
                          (w1d if cmd.kind == "master" else 1.0)) + 100.0
    log, vlim, ilim, status = K.run(y0, p, np.ascontiguousarray(cmd.angle),
                                    np.ascontiguousarray(cmd.rate), machine.table, machine.load,
                                    machine.ts, steps, machine.substeps, machine.nv,
                                    machine.npos, speed_limit)
    if status:
        raise DriveDivergence(f"{machine.name}: the state became non-finite or exceeded "
                              f"{speed_limit:.3g} rad/s at t = {status * machine.ts:.4g} s")
    t, y = log[:, 0], log[:, K.N_LOG:]
    return DriveRun(machine, t, y, _series(machine, t, log, y), vlim, ilim)


def _series(m: DriveMachine, t, log, y) -> dict:
    p = m.params
    k1, k2 = p[K.K1], p[K.K2]
    th3 = k1 * y[:, 0] + k2 * y[:, 4] + p[K.TH30]
    err = log[:, 1] - y[:, 4]
    link = m.setup.linkage
    s = {"time_s": t, "theta1_rad": y[:, 0], "omega1_rad_s": y[:, 1], "theta2_rad": y[:, 4],
         "omega2_rad_s": y[:, 5], "theta2_command_rad": log[:, 1],
         "omega2_command_rad_s": log[:, 2],
         "following_error_rad": err, "crank_angle_rad": th3,
         output_key(link): np.asarray(link.position(th3), float)
         - np.asarray(link.position(th3 + k2 * err), float)}
    if p[K.CKIND] == 0.0:
        s["constant_motor_torque_Nm"] = p[K.KT1] * y[:, 2]
        s["constant_current_A"] = y[:, 2]
        s["constant_motor_speed_rad_s"] = y[:, 1]
    else:
        s["constant_motor_torque_Nm"] = y[:, 2]
        s["constant_current_A"] = stator_current(m.induction, y[:, 2])
        s["constant_motor_speed_rad_s"] = p[K.N1] * y[:, 1]
    if p[K.SKIND] == 0.0:
        s["servo_motor_torque_Nm"] = p[K.KT2] * y[:, 6]
        s["servo_current_A"] = y[:, 6]
        s["servo_motor_speed_rad_s"] = y[:, 5]
    else:
        s["servo_motor_torque_Nm"] = 1.5 * p[K.PP] * p[K.PSIT] * y[:, 6]
        s["servo_iq_A"], s["servo_id_A"] = y[:, 6], y[:, 7]
        s["servo_iq_command_A"] = log[:, 3]
        s["servo_vq_V"], s["servo_vd_V"] = log[:, 4], log[:, 5]
        s["servo_motor_speed_rad_s"] = p[K.N2] * y[:, 5]
    for j, name in ((8, "E_el1_J"), (9, "E_loss1_J"), (10, "E_el2_J"), (11, "E_cu2_J"),
                    (12, "E_friction_J"), (13, "W_load_J"), (14, "E_fe2_J"),
                    (15, "E_mm2_J")):
        s[name] = y[:, j]
    return s
