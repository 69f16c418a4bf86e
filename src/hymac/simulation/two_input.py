"""Closed-loop simulation of a hybrid two-input machine with its 2x2 mass matrix.

Equations of motion (Lagrange, :mod:`.base`), the motor inertias reflected to the cranks::

    (M(q) + diag(n1^2 J1, n2^2 J2)) q'' = (n1 T1, n2 T2) - c(q, q') - dV/dq + F u_q

* Constant-speed motor (with its flywheel in ``J1``): a drooping torque-speed line,
  ``T1 = T1_mean + k (w_nom - w_m1)``, the mean torque of the inverse analysis at the
  nominal speed and the slope ``k = T_ref / (droop w_nom)`` (an induction motor's slip
  line, ``T_ref`` its peak torque of the analysis; ``droop`` = :data:`DROOP`).
* Servo: an electronic cam on the constant-speed crank's angle ``phi = q1 - q1(0)``; the
  command ``q2*(phi)`` and its slope are the inverse analysis' servo motion as a periodic
  cubic spline, ``w2* = dq2*/dphi q1'``; the torque is the inverse-dynamics feed-forward
  at that phase plus a PD law on the motor shaft,
  ``T2 = T_ff(phi) + n2 (Kp (q2* - q2) + Kd (w2* - w2))``, ``Kp = J w_c^2``,
  ``Kd = 2 zeta J w_c`` with ``J`` the servo crank's mean effective inertia.

Integrated by default (``integrator="rk4"``) by the classical Runge-Kutta method at a
fixed step of ``period / steps``, the slider-crank engine's method: the whole loop compiled
(:mod:`hymac.simulation.two_input_kernel`), with the Python loop here as its reference.
``integrator="dop853"``: Dormand and Prince's 8th-order method with step-size control at
``tolerance`` (:mod:`hymac.simulation.two_input_dop853`), its steps ending on the cam's
knots (the command and feed-forward splines are cubic pieces: a step across a knot loses
the order, one that ends on it keeps it), the samples from its dense output; on the
bundled press it reaches the accuracy of RK4 at 3,600 steps a cycle with a third of the
evaluations (``benchmarks/bench_two_input.py``).

A :class:`~hymac.motion.spec.ProcessLoad` is a switched right-hand side: it jumps where the
output crosses the table's ends, kinks at its inner points and is set-valued where the
output's speed is zero on a loaded piece.  The compiled loops integrate it as a Filippov
system (:mod:`hymac.simulation.two_input_load`: the regions, the stick force that holds the
output at rest, derived from the equations of motion, and the switching rules), every step
in one smooth region, the switches located -- RK4 by regula falsi on its sub-steps within
the fixed step (:func:`hymac.simulation.two_input_kernel.run_loop`), the adaptive kernels
by stepping onto them (:mod:`hymac.simulation.two_input_events`) -- so both keep their
order and agree (tests); ``result.load_switches`` lists the last cycle's switches and
sticks.  The dc and ac loops locate them the same way
(:mod:`hymac.simulation.two_input_switching`).  The Python loop
(``engine="python"``/``"numpy"``) and scipy's integrators keep the plain switched
right-hand side, unlocated.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import weakref
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from hymac._validate import COMMAND_LIMITS
from hymac.errors import InputError
from hymac.linkage.two_input.base import velocity_terms
from hymac.linkage.two_input.compiled import loop_prm
from hymac.simulation.two_input_kernel import (CONTROL_FIELDS, EVENT_KINDS, N_EVENT_FIELDS,
                                               STROKE_CODES, run_loop, sample_figures)
from hymac.simulation.two_input_switching import latest_switches
from hymac.simulation.two_input_table import DEFAULT_BAND

__all__ = ["SimulationResult", "LoadSwitches", "load_switches", "simulate_two_input", "loop_setup", "loop_rhs", "LoopSetup", "DROOP",
           "MAX_CYCLES", "ENGINES", "INTEGRATORS", "TOLERANCE", "LOAD_FEEDFORWARDS"]

#: Speed droop of the constant-speed motor at its peak torque of the analysis.
DROOP = 0.05
#: Most cycles one simulation may run.
MAX_CYCLES = 50
#: ``engine`` values of :func:`simulate_two_input`.
ENGINES = ("numba", "python", "numpy")
#: ``integrator`` values of :func:`simulate_two_input`.
INTEGRATORS = ("rk4", "dop853", "dopri5")
#: ``tolerance`` of :func:`simulate_two_input`'s ``"dop853"`` and ``"dopri5"`` by default,
#: and its range.
TOLERANCE = 1e-9
TOLERANCE_RANGE = (1e-13, 1e-3)
#: The control row's servo reduction and load feed-forward flag.
_N2, _LOADFF = CONTROL_FIELDS.index("n2"), CONTROL_FIELDS.index("load_ff")
#: ``load_feedforward`` values of :func:`simulate_two_input`.
LOAD_FEEDFORWARDS = ("state", "phase")
#: Most switches of the process load a run records (all are located and counted).
MAX_EVENTS = 4096


@dataclass(frozen=True)
class LoadSwitches:
    """The process load's switches located in the last cycle of a run
    (:mod:`hymac.simulation.two_input_load`: the table's pieces, the side of the output's
    speed, the stick in which the part holds the output at rest).

    Attributes
    ----------
    events : tuple of dict
        ``time_s`` (from the last cycle's start), ``kind`` (an
        :data:`~hymac.simulation.two_input_kernel.EVENT_KINDS` name), ``side`` after it
        (``"down"`` u' > 0, ``"up"`` u' < 0, ``"stick"``), ``position_m`` and ``force_N``
        (the load after it; in a stick the force that holds the output, eq. (2)).
    sticks : tuple of dict
        The intervals the output is held at rest: ``start_s``, ``end_s``, ``position_m``,
        ``entry_force_N`` (the holding force as it begins; it ends at ``F+`` or ``F-``) --
        where the part, not the drive, sets the output.
    total : int
        Switches located in the whole run.
    unlocated_steps : int
        RK4 steps whose rest ran unlocated after
        :data:`~hymac.simulation.two_input_kernel.MAX_EVENTS_PER_STEP` switches (0 normally).
    dropped : int or None
        The last cycle's switches that the record (a ring of :data:`MAX_EVENTS` rows, the
        latest kept) had no room for, the earliest of them: 0 when it holds the whole last
        cycle; None when it does not and the run did not count its switches before the last
        cycle (the adaptive, dc and ac runs; the ideal RK4 run counts them).
    """

    events: tuple
    sticks: tuple
    total: int
    unlocated_steps: int = 0
    dropped: int | None = 0

    def to_dict(self) -> dict:
        return {"located": True, "total": int(self.total),
                "unlocated_steps": int(self.unlocated_steps), "dropped": self.dropped,
                "events": [dict(e) for e in self.events],
                "sticks": [dict(k) for k in self.sticks]}


_SIDES = {1.0: "down", -1.0: "up", 0.0: "stick"}


def load_switches(events, count, t0: float, t_end: float, before=None) -> LoadSwitches:
    """:class:`LoadSwitches` of the rows ``(t, kind, side, u, F)`` of a run's event record
    in ``[t0, t_end)`` (the last cycle; times relative to ``t0``), the record the latest
    ``count[0]`` switches' (in time order, :func:`~.two_input_switching.latest_switches`);
    ``before``: the switches located before ``t0``, if the run counted them (then
    :attr:`LoadSwitches.dropped` is exact)."""
    events = np.asarray(events, float)
    # the rows as Python floats at once (the same numbers; iterating the array's rows and
    # converting each entry cost ~25 us for a run's few switches)
    rows = [e for e in events.tolist() if t0 <= e[0] < t_end]
    if before is not None:
        dropped = int(count[0]) - int(before) - len(rows)
    elif len(events) == int(count[0]) or (len(events) and events[0, 0] < t0):
        dropped = 0                     # the record holds every switch, or reaches back
    else:
        dropped = None
    
    ev = tuple({"time_s": float(e[0] - t0), "kind": EVENT_KINDS[int(e[1])],
                "side": _SIDES[e[2]], "position_m": e[3], "force_N": e[4]} for e in rows)
    sticks = []
    for i, e in enumerate(ev):
        if e["side"] == "stick":
            end = ev[i + 1]["time_s"] if i + 1 < len(ev) else float(t_end - t0)
            sticks.append({"start_s": e["time_s"], "end_s": end, "position_m": e["position_m"],
                           "entry_force_N": e["force_N"]})
    return LoadSwitches(ev, tuple(sticks), int(count[0]), int(count[1]), dropped)


@dataclass(frozen=True)
class SimulationResult:
    """Simulated motion of the last cycle and its figures.

    Attributes
    ----------
    t, q1, w1, q2, w2 : ndarray
        The samples of the last cycle. [s, rad, rad/s]
    u, u_design : ndarray
        Output and the designed output at the same constant-speed crank phase. [m]
    servo_torque, motor_torque : ndarray
        Motor torques of the servo and of the constant-speed motor. [N m]
    speed_fluctuation : float
        (max - min) / mean of the constant-speed crank's speed in the last cycle (the
        samples'; after ``run_machine`` its last crank turn's at every step, ``peaks``). [-]
    tracking_error : float
        max |u - u_design| in the last cycle (the same). [m]
    terms : str
        The linkage terms the loop ran on: ``"exact"``, ``"table"`` (``kernel_table``), or
        ``"exact: ..."`` with the reason a requested table was not used.
    table_error : dict or None
        With ``terms == "table"``: the table's measured errors per group of terms
        (:func:`hymac.simulation.two_input_table.table_error`, all <=
        :data:`~hymac.simulation.two_input_table.TABLE_TOLERANCE`). [-]
    q2_command : ndarray or None
        The servo crank's command ``q2*`` at the samples (the cam on ``q1``). [rad]
    reductions : tuple of float
        ``(n1, n2)``, motor speed / crank speed of the two drives. [-]
    cycles, steps : int
        Cycles simulated and RK4 steps per cycle (with ``"dop853"``: the steps that set the
        sample instants, ``t = k period / steps``).
    period : float
        The cycle. [s]
    model : str
        ``"ideal"`` (torque sources, this module) or ``"dc"``
        (:mod:`hymac.simulation.two_input_dc`).
    electrical : dict or None
        The dc model's armature series at the samples: ``current1``, ``current2`` [A],
        ``voltage1``, ``voltage2`` [V]; None for the ideal model.
    energy : dict or None
        The dc model's energy balance over the last cycle
        (:func:`hymac.simulation.two_input_dc.energy_balance`) [J]; None for the ideal model.
    warnings : tuple of str
        What the run's figures say a designer must know (e.g. a motor above its rating); a
        rating warning is a :class:`~hymac.errors.RuleWarning`, the text with its rule's id.
    drives : dict or None
        The dc model's motors, voltage and gains (:meth:`~hymac.simulation.two_input_dc.DCDrives.to_dict`).
    integrator : str
        ``"rk4"``, or ``"dop853"`` / ``"dopri5"`` (compiled, steps on the cam's knots) or
        ``"dop853 (scipy)"`` / ``"dopri5 (scipy)"`` (``solve_ivp`` DOP853 / RK45 on the
        Python right-hand side).
    evaluations : int or None
        Right-hand sides the integration evaluated, with a process load also the
        evaluations of its guards, each as dear as one (None: a model that does not count
        them).
    tolerance : float or None
        ``rtol = atol`` of an adaptive integrator (None: RK4 at its fixed step).
    accuracy : OutputAccuracy or None
        The output error's step-halving bound
        (:func:`~hymac.simulation.two_input_stroke.output_accuracy`), when
        :func:`~hymac.simulation.two_input_machine.run_machine` measured it.
    settling : Settling or None
        The last crank turn against the turn before, each taken at every step
        (:func:`~hymac.simulation.two_input_machine.settling`), when ``run_machine`` ran.
    heating, energy_per_cycle : dict, DriveEnergy or None
        The ac model's motor heating over repeated cycles and its dc-bus balance of the
        last cycle (:mod:`hymac.simulation.two_input_ac_energy`); None for the others.
    load_switches : LoadSwitches or None
        The process load's located switches in the last cycle (the compiled loops of the
        ideal model, :mod:`hymac.simulation.two_input_load`); None without a load or where
        the switches are not located (the Python loop, the dc and ac models).
    peaks : TurnPeaks or None
        The extremes of the last crank turn at every step
        (:mod:`hymac.simulation.two_input_peaks`), when ``run_machine`` ran: the figures
        printed of the run.
    integrals : TurnIntegrals or None
        The RMS torques, energies, quadrant shares, currents and voltages of the same turn
        at every step (:mod:`hymac.simulation.two_input_integrals`), when ``run_machine``
        ran: the figures printed of the run.
    inertias : tuple of float or None
        ``(J1, J2)``, the inertias the run's equations of motion add on the two cranks
        (``J n^2`` of each drive: the machine's drive inertia, on crank 1 with the
        flywheel, on an ac run with the catalogue motors' rotors); on the motor shafts
        ``J / n^2``. [kg m^2]
    energy_record : tuple or None
        The dc model's ``(t, rows, setup)``: its state rows
        (:data:`~hymac.simulation.two_input_dc_kernel.DC_STATE`, with the kernel's
        cumulative energies) at the record's instants ``t`` [s] and at the last cycle's
        end, and its :class:`~hymac.simulation.two_input_dc.DCSetup`: what the energy
        balance over the last crank turn is cut from
        (:func:`~hymac.simulation.two_input_dc_energy.turn_balance`); None for the
        others (the ac model's is ``energy_per_cycle.record``).
    """

    t: np.ndarray
    q1: np.ndarray
    w1: np.ndarray
    q2: np.ndarray
    w2: np.ndarray
    u: np.ndarray
    u_design: np.ndarray
    servo_torque: np.ndarray
    motor_torque: np.ndarray
    speed_fluctuation: float
    tracking_error: float
    terms: str = "exact"
    table_error: dict | None = None
    q2_command: np.ndarray | None = None
    reductions: tuple = (1.0, 1.0)
    cycles: int = 0
    steps: int = 0
    period: float = 0.0
    model: str = "ideal"
    electrical: dict | None = None
    energy: dict | None = None
    warnings: tuple = ()
    drives: dict | None = None
    integrator: str = "rk4"
    evaluations: int | None = None
    tolerance: float | None = None
    accuracy: object = None
    settling: object = None
    heating: dict | None = None
    energy_per_cycle: object = None
    load_switches: LoadSwitches | None = None
    peaks: object = None
    integrals: object = None
    inertias: tuple | None = None
    energy_record: tuple | None = None

    @property
    def servo_peak_torque(self) -> float:
        """``max |T2|``: the last crank turn's at every step (``peaks``), else the
        samples'. [N m]"""
        if self.peaks is not None:
            return self.peaks.servo_peak_torque
        return float(np.max(np.abs(self.servo_torque)))

    @property
    def servo_speed(self) -> np.ndarray:
        """The servo motor's shaft speed ``n2 q2'``. [rad/s]"""
        return self.reductions[1] * self.w2

    @property
    def motor_speed(self) -> np.ndarray:
        """The constant-speed motor's shaft speed ``n1 q1'``. [rad/s]"""
        return self.reductions[0] * self.w1


def _periodic(phase, values):
    """Periodic cubic spline over one turn of the phase (end value = start value)."""
    x = np.append(phase, phase[0] + 2.0 * math.pi)
    y = np.append(values, values[0])
    return CubicSpline(x, y, bc_type="periodic")


def simulate_two_input(machine, analysis, flywheel_inertia: float | None = None,
                       cycles: int = 3, bandwidth: float = 60.0, damping: float = 0.9,
                       samples: int = 360, spec=None, steps: int = 720,
                       engine: str = "numba", kernel_table: int | None = None,
                       table_band: float = DEFAULT_BAND, integrator: str = "rk4",
                       tolerance: float = TOLERANCE,
                       load_feedforward: str = "state") -> SimulationResult:
    """Simulate ``cycles`` cycles of a motion analysed by
    :func:`~hymac.analysis.two_input.analyse_motion_two_input` (module docstring).

    Parameters
    ----------
    machine : TwoInputMachine
    analysis : TwoInputAnalysis
    flywheel_inertia : float or None
        Added to the constant-speed motor's shaft; None: the analysis' flywheel. [kg m^2]
    cycles : int
        1 ... :data:`MAX_CYCLES`.
    bandwidth : float
        Servo position-loop bandwidth ``w_c``. [rad/s]
    damping : float
        ``zeta``. [-]
    samples : int
        Output samples of the last cycle (16 ... 20000).
    spec : MotionSpec or None
        For the process load (default: ``machine.motions[analysis.name]``; none for a path).
    steps : int
        Runge-Kutta steps per cycle (>= samples, <= 20000); with ``"dop853"`` they set only
        the sample instants (``k period / steps``, the same as RK4's).
    engine : str
        One of :data:`ENGINES`. ``"numba"``: the whole loop compiled
        (:mod:`hymac.simulation.two_input_kernel`; a five-bar, a press or the
        slider-crank behind a differential, with a :class:`~hymac.motion.spec.ProcessLoad`
        or none, anything else runs the Python loop); ``"python"``: the same RK4 steps as a Python loop on the compiled linkage
        terms (:mod:`hymac.linkage.two_input.compiled`), the reference; ``"numpy"``: the
        Python loop on the linkage's numpy methods.  All three give the same motion to
        round-off (tests).
    kernel_table : int or None
        None (default): the exact linkage terms.  A whole number of cells per turn (16 ...
        65536; a multiple of the analysis' points keeps the command spline's knots on the
        table's nodes, e.g. 1440 for 360 points): the compiled loop runs on the tabulated
        terms of :mod:`hymac.simulation.two_input_table` inside a band of ``table_band``
        [rad] around the servo command (the exact terms outside it), if the table's
        measured error meets :data:`~hymac.simulation.two_input_table.TABLE_TOLERANCE`;
        else on the exact terms (``result.terms`` says which, and why).  Built once per
        analysis, cells and band.
    table_band : float
        Half-width of the table's band in the servo angle's deviation from its command.
        [rad]
    integrator : str
        One of :data:`INTEGRATORS`.  ``"rk4"`` (default): classical RK4 at ``steps`` a
        cycle, the slider-crank engine's method (a process load's switches located inside
        the fixed steps, the order kept; module docstring).  ``"dop853"``: the adaptive 8th-order
        Dormand-Prince method at ``tolerance`` (module docstring), compiled with its steps
        on the cam's knots (engine ``"numba"`` and a compiled form, the table too); else
        scipy's ``solve_ivp(method="DOP853")`` on the Python right-hand side.
        ``"dopri5"``: the same with Dormand and Prince's 5(4) pair
        (:mod:`hymac.simulation.two_input_dopri5`, 6 evaluations a step against 12, the
        dense output free; scipy's ``"RK45"`` without the compiled form): at the accuracy
        of scipy's RK45 at 1e-8 it needs half DOP853's evaluations (tolerance 1e-7 on the
        bundled press, ``benchmarks/bench_two_input.py``).
        ``result.evaluations`` counts their right-hand sides and, with a process load,
        the evaluations of its guards (as RK4's does).
    tolerance : float
        ``rtol = atol`` of ``"dop853"`` and ``"dopri5"`` (1e-13 ... 1e-3; the state in rad
        and rad/s).
    load_feedforward : str
        One of :data:`LOAD_FEEDFORWARDS`.  ``"state"`` (default): the load-free inverse
        dynamics by phase plus the process load's torque at the simulated state
        (:mod:`hymac.simulation.two_input_load_feedforward`); ``"phase"``: the analysis'
        servo torque by phase, the load at its designed phase (the law of the dc and ac
        loops, kept to compare with them and as the baseline the state law is measured
        against).  The same without a process load.
    """
    if integrator not in INTEGRATORS:
        raise InputError("integrator", integrator, f"must be one of {', '.join(INTEGRATORS)}")
    if not (isinstance(tolerance, (int, float)) and not isinstance(tolerance, bool)
            and TOLERANCE_RANGE[0] <= tolerance <= TOLERANCE_RANGE[1]):
        raise InputError("tolerance", tolerance,
                         f"must be in [{TOLERANCE_RANGE[0]:g}, {TOLERANCE_RANGE[1]:g}]")
    setup = loop_setup(machine, analysis, flywheel_inertia, cycles, bandwidth, damping,
                       samples, spec, steps, engine, kernel_table, table_band, load_feedforward)
    if integrator != "rk4":
        return _simulate_dop853(setup, engine, float(tolerance), integrator)
    switches = None
    if engine == "numba" and setup.compiled is not None:
        out, events, count = _run_compiled_events(setup)
        T1 = T2 = None                 # from one compiled call in _result
        if setup.compiled[7] != 0:
            switches = load_switches(events, count, (setup.cycles - 1) * setup.period,
                                     setup.cycles * setup.period, before=int(count[3]))
    else:
        out = _run_python(setup, engine)
        T = np.array([setup.torques(*z) for z in zip(out[:, 0], out[:, 2], out[:, 1],
                                                    out[:, 3])])
        T1, T2 = T[:, 0], T[:, 1]
    extra = 0 if switches is None else int(count[2])
    # the switches built into the result at once (a ``dataclasses.replace`` of it cost
    # ~12 us, :func:`_simulate_dop853`)
    return _result(setup, out, T1, T2, "rk4", 4 * setup.steps * setup.cycles + extra,
                   sticks=() if switches is None else switches.sticks, load_switches=switches)


def _sample_times(setup: LoopSetup) -> np.ndarray:
    """The instants [s] of the last cycle's samples (RK4's step ends ``keep``), a new
    array each call: a copy of :func:`_times` when ``keep`` is :func:`_keep`'s own array
    (then the instants depend only on the numbers in the key; the copy 0.4 us against
    2.5 us for the two array operations, README "Speed")."""
    keep = setup.keep
    if keep is _keep(setup.steps, len(keep)):
        return _times(setup.steps, len(keep), setup.cycles, setup.period, setup.h).copy()
    return (setup.cycles - 1) * setup.period + keep * setup.h


@functools.lru_cache(maxsize=64)
def _times(steps: int, samples: int, cycles: int, period: float, h: float) -> np.ndarray:
    """:func:`_sample_times` of the steps ``_keep(steps, samples)`` (read-only: copied)."""
    t = (cycles - 1) * period + _keep(steps, samples) * h
    t.flags.writeable = False
    return t


def _simulate_dop853(setup: LoopSetup, engine: str, tolerance: float,
                     integrator: str = "dop853") -> SimulationResult:
    """:func:`simulate_two_input` with ``integrator="dop853"`` or ``"dopri5"`` (the result
    built once, its ``tolerance`` and ``load_switches`` included: each
    ``dataclasses.replace`` of it cost ~12 us, 2 % of a dopri5 run of the benchmark)."""
    name = integrator.upper()
    ts = _sample_times(setup)
    t_end = setup.cycles * setup.period
    if engine == "numba" and setup.compiled is not None:
        FLOOR, max_attempts, run_adaptive = _adaptive_kernel(integrator)
        prm, bodies, breaks, cc, fc, lpos, lforce, stroke = setup.compiled
        prm = loop_prm(prm)
        tab, tprm = _NO_TABLE
        if setup.table is not None and setup.table[0] is not None:
            tab, tprm = setup.table[0], setup.table[1]
        out = np.empty((len(ts), 4))
        stats = np.zeros(4, np.int64)
        where = np.zeros(2)
        limit = max_attempts(setup.cycles, len(breaks) - 1)
        floor = FLOOR * setup.period
        events = np.empty((MAX_EVENTS, N_EVENT_FIELDS))
        count = np.zeros(3, np.int64)
        status = run_adaptive(setup.y0, t_end, ts, tolerance, tolerance, np.inf, 0.0, floor,
                              True, limit, prm, setup.control, breaks, cc, fc, lpos, lforce,
                              stroke, tab, tprm, out, stats, where, events, count)
        if status:
            why = ("the state became non-finite (the linkage left its assembly)" if status == 1
                   else f"more than {limit} step attempts")
            raise InputError("simulation", f"t = {where[0] * 1e3:.6g} ms",
                             f"{name} stopped: {why}")
        warn = ()
        if stats[3]:
            warn = (f"{name}: {int(stats[3])} steps at its floor {floor * 1e6:.3g} us did not "
                    f"meet the tolerance {tolerance:g}, from t = {where[1] * 1e3:.6g} ms (the "
                    "steps crawled: a stiff or non-smooth stretch the step control could not "
                    "resolve); the motion there is accurate to the floor step's first "
                    "order",)
        events = latest_switches(events, count)
        switches = (load_switches(events, count, (setup.cycles - 1) * setup.period, t_end)
                    if stroke != 0 else None)
        return _result(setup, out, None, None, integrator, int(stats[0]) + int(count[2]),
                       warn, () if switches is None else switches.sticks,
                       load_switches=switches, tolerance=tolerance, times=ts)
    from scipy.integrate import solve_ivp
    rhs = loop_rhs(setup, engine if engine != "numba" else "python")
    method = "RK45" if integrator == "dopri5" else "DOP853"
    sol = solve_ivp(rhs, (0.0, t_end), setup.y0, method=method, rtol=tolerance,
                    atol=tolerance, t_eval=ts)
    if sol.status != 0 or not np.all(np.isfinite(sol.y)):
        raise InputError("simulation", f"t = {sol.t[-1] * 1e3 if len(sol.t) else 0.0:.6g} ms",
                         f"{name} (scipy) stopped: {sol.message}")
    out = np.ascontiguousarray(sol.y.T)
    T = np.array([setup.torques(*z) for z in zip(out[:, 0], out[:, 2], out[:, 1], out[:, 3])])
    return _result(setup, out, T[:, 0], T[:, 1], f"{integrator} (scipy)", int(sol.nfev),
                   tolerance=tolerance)


#: :func:`_adaptive_kernel`'s modules' ``(FLOOR, max_attempts, run_adaptive)`` by integrator.
_ADAPTIVE: dict = {}


def _adaptive_kernel(integrator: str) -> tuple:
    """``(FLOOR, max_attempts, run_adaptive)`` of the compiled ``"dopri5"``
    (:mod:`~hymac.simulation.two_input_dopri5`) or ``"dop853"``
    (:mod:`~hymac.simulation.two_input_dop853`), imported at the first run that needs them
    (the import statement of a loaded module cost ~1 us a run)."""
    hit = _ADAPTIVE.get(integrator)
    if hit is None:
        if integrator == "dopri5":
            from hymac.simulation import two_input_dopri5 as mod
        else:
            from hymac.simulation import two_input_dop853 as mod
        hit = _ADAPTIVE[integrator] = (mod.FLOOR, mod.max_attempts, mod.run_adaptive)
    return hit


def _table(part, kernel_table, band):
    """``(tab, tprm, errors)`` or ``(None, reason)``: the cached table of ``part``."""
    from hymac.simulation.two_input_table import BAND_CELLS, TABLE_TOLERANCE, build_table, table_error
    key = (int(kernel_table), float(band))
    hit = part.tables.get(key)
    if hit is not None:
        return hit
    prm, bodies = part.packed
    try:
        tab, tprm = build_table(part.q10, part.q20, part.command, prm, bodies, kernel_table,
                                band, BAND_CELLS)
    except InputError as e:
        if e.field != "table_band":
            raise
        got = (None, f"exact: no table ({e.constraint})")
    else:
        err = table_error(part.q10, part.q20, part.command, prm, bodies, tab, tprm,
                          rates=(part.w_nom, part.w_nom))
        worst = max(err.values())
        got = ((tab, tprm, err) if worst <= TABLE_TOLERANCE else
               (None, f"exact: the table of {kernel_table} cells misses the tolerance "
                      f"{TABLE_TOLERANCE:g} (error {worst:.2g}; more cells)"))
    for other in _PARTS.values():            # a table is ~15 MB: keep those of one analysis
        if other[1] is not part:
            other[1].tables.clear()
    part.tables[key] = got
    return got


@dataclass(frozen=True)
class LoopSetup:
    """Everything one closed-loop run needs, from :func:`loop_setup`.

    Attributes
    ----------
    linkage : TwoInputLinkage
    control : ndarray
        The row of :data:`~hymac.simulation.two_input_kernel.CONTROL_FIELDS`
        (angles [rad], speed [rad/s], reductions [-], inertias on the cranks [kg m^2],
        torque [N m], droop slope [N m s/rad], gains on the crank [N m/rad, N m s/rad]).
    command, feed_forward, designed : CubicSpline
        Periodic splines in the phase ``q1 - q1(0)`` of the servo command ``q2* - q2(0)``
        [rad], the load-free feed-forward torque [N m] (eq. (2) of
        :mod:`hymac.simulation.two_input_load_feedforward`; the analysis' servo torque
        when it has no process force) and the designed output [m].
    load : callable or None
        ``load(t, u, v)``: force on the output along +u. [N]
    y0 : ndarray
        ``(q1, q2, q1', q2')`` at the start. [rad, rad/s]
    period, h : float
        Cycle and RK4 step. [s]
    steps, cycles : int
    keep : ndarray of int
        The recorded steps of the last cycle.
    compiled : tuple or None
        ``(prm, bodies, breaks, command coefficients, feed-forward coefficients, load
        positions, load forces, stroke code)`` for the compiled kernel; None when the
        linkage or the load has no compiled form.
    table : tuple or None
        ``(tab, tprm, errors)`` of :mod:`hymac.simulation.two_input_table` when the
        compiled loop runs on a table, or ``(None, reason)`` when one was requested and is
        not used, None when none was requested.
    designed_coef : ndarray or None
        The coefficients of ``designed`` on the knots of ``command`` (the compiled
        result's figures, :func:`~hymac.simulation.two_input_kernel.sample_figures`);
        None when the two splines' knots differ.
    design_feed_forward : CubicSpline or None
        The analysis' servo torque with its load at the designed phase [N m], which the
        dc and ac loops still apply by phase (None: ``feed_forward``).
    """

    linkage: object
    control: np.ndarray
    command: CubicSpline
    feed_forward: CubicSpline
    designed: CubicSpline
    load: object
    y0: np.ndarray
    period: float
    h: float
    steps: int
    cycles: int
    keep: np.ndarray
    compiled: tuple | None
    table: tuple | None = None
    designed_coef: np.ndarray | None = None
    design_feed_forward: CubicSpline | None = None

    @property
    def design_ff_coef(self) -> np.ndarray:
        """The coefficients of :attr:`design_feed_forward` on the command's knots (the dc
        and ac loops' phase feed-forward)."""
        ff = self.feed_forward if self.design_feed_forward is None else self.design_feed_forward
        return np.ascontiguousarray(ff.c)

    def load_torque(self, t, u, v, u2):
        """The load feed-forward ``-F(u, v) u_2 / n2`` [N m] at the output ``u`` [m], its
        speed ``v`` [m/s] and Jacobian ``u2`` [m/rad], ``F`` the plant's ``load(t, u, v)``
        (:mod:`hymac.simulation.two_input_load_feedforward`, eq. (1)); 0 without a load."""
        if self.load is None or self.control[_LOADFF] == 0.0:
            return 0.0
        return -float(self.load(t, float(u), float(v))) * float(u2) / float(self.control[_N2])

    def torques(self, q1, w1, q2, w2):
        """``(T1, T2)`` of the module docstring's laws without the load feed-forward
        (:meth:`load_torque`, added where the output is known). [N m]"""
        c = dict(zip(CONTROL_FIELDS, self.control.tolist()))
        ph = q1 - c["q10"]
        q2c = c["q20"] + self.command(ph)
        w2c = self.command(ph, 1) * w1
        T2 = float(self.feed_forward(ph)) + (c["kp"] * (q2c - q2) + c["kd"] * (w2c - w2)) / c["n2"]
        T1 = c["t1_mean"] + c["droop_slope"] * (c["w_nom"] * c["n1"] - w1 * c["n1"])
        return T1, T2


def loop_setup(machine, analysis, flywheel_inertia=None, cycles=3, bandwidth=60.0,
               damping=0.9, samples=360, spec=None, steps=720, engine="numba",
               kernel_table=None, table_band=DEFAULT_BAND,
               load_feedforward="state") -> LoopSetup:
    """Check the arguments of :func:`simulate_two_input` and build its :class:`LoopSetup`."""
    if load_feedforward not in LOAD_FEEDFORWARDS:
        raise InputError("load_feedforward", load_feedforward,
                         f"must be one of {', '.join(LOAD_FEEDFORWARDS)}")
    if engine not in ENGINES:
        raise InputError("engine", engine, f"must be one of {', '.join(ENGINES)}")
    if isinstance(cycles, bool) or not isinstance(cycles, int) or not 1 <= cycles <= MAX_CYCLES:
        raise InputError("cycles", cycles, f"must be a whole number in [1, {MAX_CYCLES}]")
    if not (isinstance(samples, int) and 16 <= samples <= 20000):
        raise InputError("samples", samples, "must be a whole number in [16, 20000]")
    if not (isinstance(steps, int) and samples <= steps <= 20000):
        raise InputError("steps", steps, f"must be a whole number in [samples = {samples}, 20000]")
    if not bandwidth > 0:
        raise InputError("bandwidth", bandwidth, "must be > 0 rad/s")
    if not damping > 0:
        raise InputError("damping", damping, "must be > 0")
    lo, hi, _ = COMMAND_LIMITS[("two-input", "--kernel-table")]
    if kernel_table is not None and (isinstance(kernel_table, bool)
                                     or not isinstance(kernel_table, (int, np.integer))
                                     or not lo <= kernel_table <= hi):
        raise InputError("kernel_table", kernel_table,
                         f"must be a whole number of {lo} ... {hi} cells (or left out: the "
                         "exact terms)")
    if not (isinstance(table_band, (int, float)) and 0.0 < table_band < math.pi):
        raise InputError("table_band", table_band, "must be in (0, pi) rad")
    spec = machine.motions.get(analysis.name) if spec is None else spec    # None: a path
    part = _analysis_part(analysis)
    cs, sv = machine.constant_speed_drive, machine.servo_drive
    n1, n2 = cs.reduction, sv.reduction
    jf = analysis.flywheel["inertia_kg_m2"] if flywheel_inertia is None else flywheel_inertia
    if not jf >= 0:
        raise InputError("flywheel_inertia", jf, "must be >= 0 kg m^2")
    J1, J2 = (cs.inertia + jf) * n1 * n1, sv.inertia * n2 * n2      # on the cranks
    period = part.period
    k = part.t1_peak / (DROOP * part.w_nom * n1)    # [N m s/rad] motor
    jeff = part.m22_mean + J2
    kp, kd = jeff * bandwidth ** 2, 2.0 * damping * jeff * bandwidth    # on the crank
    load = None if spec is None else spec.load
    state_ff = load_feedforward == "state"
    control = np.array([part.q10, part.q20, part.w_nom, n1, n2, J1, J2, part.t1_mean, k, kp,
                        kd, 1.0 if state_ff else 0.0], float)
    keep = _keep(steps, samples)
    y0 = part.y0.copy()
    ff = _load_free(part, analysis.linkage, float(n2)) if state_ff else part.feed_forward
    if load is None:
        compiled = _no_load_form(part, ff, float(n2) if state_ff else None)
    else:
        compiled = _compiled_form(part, load, ff, part.free_coef.get(float(n2)) if state_ff
                                  else None)
    table = None
    if kernel_table is not None:
        from hymac.linkage.two_input.compiled import is_differential
        table = (_table(part, kernel_table, table_band)
                 if compiled is not None and engine == "numba"
                 and not is_differential(analysis.linkage)
                 else (None, "exact: a table needs the compiled loop (engine 'numba', a "
                             "five-bar or press, a ProcessLoad or none; the differential's "
                             "terms are closed forms)"))
    return _build(LoopSetup, _SETUP_FIELDS, dict(
        linkage=analysis.linkage, control=control, command=part.command, feed_forward=ff,
        designed=part.designed, load=load, y0=y0, period=period, h=period / steps,
        steps=steps, cycles=cycles, keep=keep, compiled=compiled, table=table,
        designed_coef=part.designed_coef, design_feed_forward=part.feed_forward))


def _fields_of(cls) -> dict:
    """The fields of the frozen dataclass ``cls`` in their order, each at its default
    (None where it has none): :func:`_build`'s start."""
    out = {}
    for f in dataclasses.fields(cls):
        if f.default_factory is not dataclasses.MISSING:
            raise TypeError(f"{cls.__name__}.{f.name}: a default factory")
        out[f.name] = None if f.default is dataclasses.MISSING else f.default
    return out


def _build(cls, template: dict, fields: dict):
    """``cls(**fields)`` of a frozen dataclass without a ``__post_init__``, its instance
    dictionary filled at once: the generated ``__init__`` sets each field through
    ``object.__setattr__`` (:class:`LoopSetup` 2.8 us against 1.0 us here, the 32 fields
    of :class:`SimulationResult` 5.8 against 1.5 us: part of a run's fixed cost, README
    "Speed").  The same
    object: its fields in their order, the others at their defaults, ``==``,
    ``dataclasses.replace`` and pickling unchanged (tests).  ``template``: the class'
    :func:`_fields_of`; ``fields`` must hold every field without a default (the callers
    here do) and no other name (a TypeError)."""
    d = template.copy()
    d.update(fields)
    if len(d) != len(template):
        raise TypeError(f"{cls.__name__}: unknown fields {sorted(set(d) - set(template))}")
    obj = object.__new__(cls)
    obj.__dict__.update(d)
    return obj


_SETUP_FIELDS = _fields_of(LoopSetup)
_RESULT_FIELDS = _fields_of(SimulationResult)


@functools.lru_cache(maxsize=64)
def _keep(steps: int, samples: int) -> np.ndarray:
    """The recorded steps of the last cycle (read-only: shared by the set-ups)."""
    keep = np.unique(np.linspace(0, steps, samples, endpoint=False).astype(np.int64))
    keep.flags.writeable = False
    return keep


@dataclass(frozen=True)
class _AnalysisPart:
    """What a closed-loop set-up takes from the analysis alone (cached per analysis by
    :func:`_analysis_part`): the splines, the crank starts and speeds [rad, rad/s], the
    constant-speed motor's mean and peak torque [N m], the servo crank's mean inertia
    ``m22`` [kg m^2] and the packed linkage of the compiled terms (None: it has none)."""

    command: CubicSpline
    feed_forward: CubicSpline
    designed: CubicSpline
    q10: float
    q20: float
    w_nom: float
    w20: float
    t1_mean: float
    t1_peak: float
    m22_mean: float
    packed: tuple | None
    tables: dict = field(default_factory=dict)    # (cells, band) -> :func:`_table`'s
    #: ``(phase, q1, q2, w1, w2, servo torque, force)`` at the analysis' points when it has
    #: a process force (None: none), for :func:`_load_free`.
    design: tuple | None = None
    free: dict = field(default_factory=dict)       # n2 -> :func:`_load_free`'s spline
    free_coef: dict = field(default_factory=dict)  # n2 -> its coefficients, contiguous
    #: The analysis' cycle [s] (``analysis.period``, computed from its time column).
    period: float = 0.0
    #: ``(state law, n2 or None) ->`` :func:`_compiled_form` without a load (its arrays
    #: all the part's or shared, :func:`_no_load_form`).
    no_load: dict = field(default_factory=dict)

    @functools.cached_property
    def y0(self) -> np.ndarray:
        """``(q1, q2, q1', q2')`` at the start [rad, rad/s] (read-only: each set-up takes
        a copy)."""
        y0 = np.array([self.q10, self.q20, self.w_nom, self.w20])
        y0.flags.writeable = False
        return y0

    @functools.cached_property
    def designed_coef(self) -> np.ndarray | None:
        """The designed output's coefficients when its knots are the command's (they are
        both over the analysis' phase), else None."""
        if not np.array_equal(self.designed.x, self.command.x):
            return None
        return np.ascontiguousarray(self.designed.c)

    @functools.cached_property
    def spline_arrays(self) -> tuple:
        """``(breaks, command coefficients, feed-forward coefficients)`` of the kernel."""
        return (np.ascontiguousarray(self.command.x), np.ascontiguousarray(self.command.c),
                np.ascontiguousarray(self.feed_forward.c))


#: The set-up parts of the analyses simulated last: ``id -> (weak reference, part)``.
_PARTS: dict = {}
#: Most analyses :data:`_PARTS` keeps.
_PARTS_SIZE = 16


def _analysis_part(analysis) -> _AnalysisPart:
    """The :class:`_AnalysisPart` of ``analysis``, built once per analysis object (an
    analysis is frozen: a repeated simulation of it -- a sweep over the drives, the
    flywheel or the gains, a benchmark -- builds its splines and packs its linkage once;
    the weak reference tells a new object at a recycled ``id`` from the cached one)."""
    key = id(analysis)
    hit = _PARTS.get(key)
    if hit is not None and hit[0]() is analysis:
        return hit[1]
    link = analysis.linkage
    m = analysis.motion
    q10 = float(m.q1[0])
    phase = m.q1 - q10
    # the designed output coordinate (path mode: the point's u along the output direction on
    # the designed path, not the position along the path)
    xd = _periodic(phase, analysis.x if getattr(analysis, "path", None) is None
                   else np.asarray(link.output(m.q1, m.q2), float))
    t1 = analysis.hybrid["constant_speed_motor"].torque
    force = np.asarray(getattr(analysis, "force", np.zeros(1)), float)
    design = None
    if np.any(force != 0.0):
        design = (phase, m.q1, m.q2, m.w1, m.w2,
                  np.asarray(analysis.hybrid["servo"].torque, float), force)
    packed = None
    if _has_compiled_terms(link):
        from hymac.linkage.two_input.compiled import pack
        packed = pack(link)
    part = _AnalysisPart(_periodic(phase, m.q2 - m.q2[0]),
                         _periodic(phase, analysis.hybrid["servo"].torque), xd, q10,
                         float(m.q2[0]), float(m.w1[0]), float(m.w2[0]), float(np.mean(t1)),
                         max(float(np.max(np.abs(t1))), 1e-9),
                         float(np.mean(link.mass_matrix(m.q1, m.q2).m22)), packed,
                         design=design, period=analysis.period)
    while len(_PARTS) >= _PARTS_SIZE:
        _PARTS.pop(next(iter(_PARTS)))
    _PARTS[key] = (weakref.ref(analysis), part)
    return part


def _load_free(part, link, n2: float) -> CubicSpline:
    """The load-free feed-forward spline of eq. (2) of
    :mod:`hymac.simulation.two_input_load_feedforward` for the servo reduction ``n2``:
    the analysis' servo torque less its load's part ``-F_d u_2(q_d) / n2`` at its points
    (the analysis' own spline when it has no process force; built once per ``n2``)."""
    if part.design is None:
        return part.feed_forward
    hit = part.free.get(n2)
    if hit is None:
        phase, q1, q2, w1, w2, torque, force = part.design
        if part.packed is not None:
            from hymac.simulation.two_input_load_feedforward import design_load_torques
            lt = design_load_torques(q1, q2, w1, w2, force, part.packed[0], n2)
        else:
            lt = -force * np.asarray(link.output_derivatives(q1, q2).u2, float) / n2
        hit = part.free[n2] = _periodic(phase, torque - lt)
        part.free_coef[n2] = np.ascontiguousarray(hit.c)
    return hit


#: :func:`load_arrays` without a load: built once (the kernels only read them).
_NO_LOAD = (np.zeros(2), np.zeros(2), 0)


def load_arrays(load):
    """The compiled loops' load arrays ``(lpos, lforce, stroke)`` of ``load``: positions
    [m], forces [N] and the stroke code (:data:`STROKE_CODES`); zeros without a load (one
    shared pair, which no kernel writes), None for a load the kernels cannot take (not a
    :class:`~hymac.motion.spec.ProcessLoad`)."""
    if load is None:
        return _NO_LOAD
    from hymac.motion.spec import ProcessLoad
    if isinstance(load, ProcessLoad):
        return (np.array(load.position, float), np.array(load.force, float),
                STROKE_CODES[load.stroke])
    return None


def _compiled_form(part, load, ff=None, ff_coef=None):
    """The compiled loop's arrays (:attr:`LoopSetup.compiled`), the feed-forward ``ff``
    (default the analysis' spline; ``ff_coef`` its coefficients as a contiguous array when
    they are at hand: :func:`_load_free`'s, kept with its spline, since taking them again
    cost ~5 us a run)."""
    if part.packed is None:
        return None
    arrays = load_arrays(load)
    if arrays is None:
        return None
    lpos, lforce, stroke = arrays
    prm, bodies = part.packed
    breaks, cc, fc = part.spline_arrays
    if ff is not None and ff is not part.feed_forward:
        fc = ff_coef if ff_coef is not None else np.ascontiguousarray(ff.c)
    return (prm, bodies, breaks, cc, fc, lpos, lforce, np.int64(stroke))


def _no_load_form(part, ff, n2):
    """:func:`_compiled_form` of ``part`` without a load, built once per feed-forward: the
    analysis' (``n2`` None) or the load-free one of :func:`_load_free` for the servo
    reduction ``n2`` (``ff``, which the part keeps); every array in it is the part's or
    :data:`_NO_LOAD`'s, which no kernel writes (the tuple ~1 us a run)."""
    key = n2 is not None, n2
    hit = part.no_load.get(key)
    if hit is None:
        hit = part.no_load[key] = _compiled_form(part, None, ff, None if n2 is None
                                                 else part.free_coef.get(n2))
    return hit


#: The empty table arguments of :func:`run_loop`: the exact terms.
_NO_TABLE = (np.empty(0), np.empty(0))


def _run_compiled(setup: LoopSetup) -> np.ndarray:
    """The compiled RK4 loop's samples of the last cycle (rows ``q1, q2, q1', q2'``)."""
    return _run_compiled_events(setup)[0]


def _run_compiled_events(setup: LoopSetup) -> tuple:
    """``(samples, events, count)`` of the compiled RK4 loop: the samples, the records of
    the load's located switches (:data:`~hymac.simulation.two_input_kernel.N_EVENT_FIELDS`
    columns, ``count[0]`` switches, the latest :data:`MAX_EVENTS` kept in time order,
    :func:`~hymac.simulation.two_input_switching.latest_switches`), the steps whose rest ran
    unlocated (``count[1]``) and the switches before the last cycle (``count[3]``)."""
    prm, bodies, breaks, cc, fc, lpos, lforce, stroke = setup.compiled
    prm = loop_prm(prm)
    tab, tprm = _NO_TABLE
    if setup.table is not None and setup.table[0] is not None:
        tab, tprm = setup.table[0], setup.table[1]
    out = np.empty((len(setup.keep), 4))
    events = np.empty((MAX_EVENTS, N_EVENT_FIELDS))
    count = np.zeros(4, np.int64)
    status = run_loop(setup.y0, setup.h, np.int64(setup.steps), np.int64(setup.cycles),
                      setup.keep, prm, bodies, setup.control, breaks, cc, fc, lpos, lforce,
                      stroke, tab, tprm, out, events, count)
    if status:
        c = (status - 1) // setup.steps
        raise InputError("simulation", f"cycle {c + 1}",
                         f"the state became non-finite at t = {status * setup.h * 1e3:.6g} ms "
                         "(the linkage left its assembly)")
    return out, latest_switches(events, count), count


def loop_rhs(setup: LoopSetup, engine: str = "python"):
    """The closed loop's right-hand side ``f(t, y) -> y'`` with ``y = (q1, q2, q1', q2')``
    as a Python function (module docstring; ``engine`` "python": the compiled linkage terms
    where the linkage has them, "numpy": the linkage's numpy methods), for the Python loop
    and for ``scipy.integrate.solve_ivp``."""
    link, load = setup.linkage, setup.load
    c = dict(zip(CONTROL_FIELDS, setup.control.tolist()))
    n1, n2, J1, J2 = c["n1"], c["n2"], c["J1"], c["J2"]
    state_ff = c["load_ff"] != 0.0
    grad = getattr(link, "potential_gradient", None)
    terms = getattr(link, "dynamics_terms", None)      # None: the differential's methods
    if engine != "numpy" and _has_compiled_terms(link):
        from hymac.linkage.two_input.compiled import CompiledTerms
        terms = CompiledTerms(link)

    def rhs(t, y):
        q1, q2, w1, w2 = y
        T1, T2 = setup.torques(q1, w1, q2, w2)
        if terms is not None:
            M, (c1, c2), (g1, g2), (u, u1, u2) = terms(q1, q2, w1, w2)
        else:
            M = link.mass_matrix(q1, q2)
            c1, c2 = velocity_terms(link, q1, q2, w1, w2)
            g1, g2 = grad(q1, q2) if grad is not None else (0.0, 0.0)
            d = link.output_derivatives(q1, q2)
            u, u1, u2 = d.u, d.u1, d.u2
        if load is not None:
            F = float(load(t, float(u), float(u1 * w1 + u2 * w2)))
            if state_ff:
                T2 = T2 - F * float(u2) / n2       # the load feed-forward at the state
        f1, f2 = n1 * T1 - c1 - g1, n2 * T2 - c2 - g2
        if load is not None:
            f1, f2 = f1 + F * float(u1), f2 + F * float(u2)
        a11, a12, a22 = float(M.m11) + J1, float(M.m12), float(M.m22) + J2
        det = a11 * a22 - a12 * a12
        return np.array([w1, w2, float(a22 * f1 - a12 * f2) / det,
                         float(a11 * f2 - a12 * f1) / det])

    return rhs


def _run_python(setup: LoopSetup, engine: str) -> np.ndarray:
    """The reference: the RK4 loop in Python on :func:`loop_rhs`."""
    rhs = loop_rhs(setup, engine)
    y = setup.y0.copy()
    h, steps, keep = setup.h, setup.steps, setup.keep
    keep_set = set(int(i) for i in keep)
    out = np.empty((len(keep), 4))
    t = 0.0
    for cyc in range(setup.cycles):
        for i in range(steps):
            if cyc == setup.cycles - 1 and i in keep_set:
                out[np.searchsorted(keep, i)] = y
            k1 = rhs(t, y)
            k2 = rhs(t + h / 2, y + h / 2 * k1)
            k3 = rhs(t + h / 2, y + h / 2 * k2)
            k4 = rhs(t + h, y + h * k3)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
        if not np.all(np.isfinite(y)):
            raise InputError("simulation", f"cycle {cyc + 1}",
                             "the state became non-finite (the linkage left its assembly)")
    return out


def _has_compiled_terms(link) -> bool:
    """Whether the compiled loops take ``link``: a five-bar, a press or the slider-crank
    behind a differential (:func:`hymac.linkage.two_input.compiled.pack`)."""
    from hymac.linkage.two_input.compiled import is_differential, packable
    return packable(link) or is_differential(link)


def _sample_load_torques(setup: LoopSetup, out, tt, sticks=()) -> np.ndarray | None:
    """The load feed-forward [N m] at the sample states ``out`` (times ``tt`` [s]) as the
    loop applied it (:mod:`hymac.simulation.two_input_load_feedforward`): the compiled
    loops by the load's region (zero in the ``sticks``, ``LoadSwitches.sticks``), the
    Python loop by ``setup.load``; None without a load."""
    if setup.load is None or setup.control[_LOADFF] == 0.0:
        return None
    n2 = float(setup.control[_N2])
    if setup.compiled is not None:
        from hymac.simulation.two_input_load_feedforward import load_torques
        prm, _, _, _, _, lpos, lforce, stroke = setup.compiled
        held = _held(setup, tt, sticks)
        return load_torques(np.ascontiguousarray(out), prm, n2, lpos, lforce, stroke, held)
    q1, q2, w1, w2 = out.T
    d = setup.linkage.output_derivatives(q1, q2)
    u = np.asarray(setup.linkage.output(q1, q2), float)
    v = d.u1 * w1 + d.u2 * w2
    return np.array([setup.load_torque(t, a, b, c) for t, a, b, c in zip(tt, u, v, d.u2)])


def _held(setup: LoopSetup, tt, sticks) -> np.ndarray:
    """1.0 at the sample instants ``tt`` [s] inside the ``sticks`` (``LoadSwitches.sticks``),
    else 0.0."""
    t_rel = np.asarray(tt, float) - (setup.cycles - 1) * setup.period
    held = np.zeros(len(t_rel))
    for k in sticks:
        held[(t_rel >= k["start_s"]) & (t_rel < k["end_s"])] = 1.0
    return held


def _stick_feed(setup: LoopSetup, out, tt, sticks) -> tuple:
    """``(T_load, warnings)``: the ideal compiled loops' load feed-forward [N m] in the
    sticks at the samples ``out`` (times ``tt``), ``-F_s u_2 / n2``
    (:func:`~hymac.simulation.two_input_kernel.stick_load_torques`), and a warning naming
    the samples where a stick had no leverage to feed (``1 / m_s <= 0``: held by eq. (2)
    without a load term, :mod:`hymac.simulation.two_input_load`); ``(None, ())`` without
    a stick or a compiled loop."""
    if not sticks or setup.compiled is None:
        return None, ()
    from hymac.linkage.two_input.compiled import loop_prm
    from hymac.simulation.two_input_kernel import stick_load_torques
    prm, _, breaks, cc, fc = setup.compiled[:5]
    held = _held(setup, tt, sticks)
    tld, fed = stick_load_torques(np.ascontiguousarray(out), held, loop_prm(prm),
                                  setup.control, breaks, cc, fc)
    return tld, leverage_warning(setup, tt, held, fed)


def leverage_warning(setup: LoopSetup, tt, held, fed) -> tuple:
    """``()``, or the warning naming the samples ``tt`` [s] of a stick (``held`` not 0)
    where the servo fed no holding force forward (``fed`` 0: ``1 / m_s <= 0``, eq. (3) of
    :mod:`hymac.simulation.two_input_load`); the ideal, dc and ac loops'."""
    bad = (np.asarray(held) != 0.0) & (np.asarray(fed) == 0.0)
    if not bad.any():
        return ()
    t_rel = np.asarray(tt, float)[bad] - (setup.cycles - 1) * setup.period
    n = int(bad.sum())
    where = (f"at 1 sample of a stick ({t_rel[0] * 1e3:.6g} ms)" if n == 1 else
             f"at {n} samples of a stick ({t_rel[0] * 1e3:.6g} ... {t_rel[-1] * 1e3:.6g} ms)")
    return (f"load: {where} the constant-speed crank had no leverage on the "
            "output (u1 (A^-1 J^T)_1 <= 0): the stick held the output without the "
            "servo's load feed-forward",)


def _result(setup: LoopSetup, out, T1, T2, integrator="rk4", evaluations=None,
            warnings=(), sticks=(), times=None, **fields) -> SimulationResult:
    """The :class:`SimulationResult` of the states ``out`` at the sample instants; ``T1,
    T2`` the torques there, or None with the compiled form (then the torques, the output,
    the designed output and the command come from one compiled call,
    :func:`~hymac.simulation.two_input_kernel.sample_figures`); ``sticks``: the load's
    stick intervals (``LoadSwitches.sticks``, the holding force's feed-forward there,
    :func:`_stick_feed`); ``fields``:
    further fields of the result (``tolerance``, ``load_switches``); ``times``: the
    sample instants when the caller has them (:func:`_sample_times`)."""
    q1, q2, w1, w2 = out.T
    tt = _sample_times(setup) if times is None else times
    ctrl = setup.control
    if setup.compiled is not None and T1 is None and setup.designed_coef is not None:
        prm, _, breaks, cc, fc = setup.compiled[:5]
        T1, T2, u, ud, q2c, (w_lo, w_hi, track) = sample_figures(
            out, ctrl, breaks, cc, fc, setup.designed_coef, prm)
    else:
        if T1 is None:
            from hymac.simulation.two_input_kernel import loop_torques
            T1, T2 = loop_torques(out, ctrl, *setup.compiled[2:5])
        if setup.compiled is not None:              # the compiled positions (round-off)
            from hymac.linkage.two_input.compiled import outputs
            u = outputs(np.ascontiguousarray(q1), np.ascontiguousarray(q2),
                        setup.compiled[0])
        else:
            u = np.asarray(setup.linkage.output(q1, q2), float)
        ud = setup.designed(q1 - ctrl[0])
        q2c = np.asarray(ctrl[1] + setup.command(q1 - ctrl[0]), float)
        w_lo, w_hi, track = w1.min(), w1.max(), np.max(np.abs(u - ud))
    T2 = np.asarray(T2, float)
    extra = _sample_load_torques(setup, out, tt, sticks)
    if extra is not None:
        T2 = T2 + extra
        held, warn = _stick_feed(setup, out, tt, sticks)
        if held is not None:
            T2, warnings = T2 + held, tuple(warnings) + warn
    terms, err = "exact", None
    if setup.table is not None:
        if setup.table[0] is not None:
            terms, err = "table", dict(setup.table[2])
        else:
            terms = setup.table[1]
    # the mean as ndarray.mean takes it (the same pairwise sum over the count), without
    # its Python wrapper
    mean = np.add.reduce(w1) / w1.shape[0]
    fields.update(t=tt, q1=q1, w1=w1, q2=q2, w2=w2, u=u, u_design=ud, servo_torque=T2,
                  motor_torque=np.asarray(T1, float),
                  speed_fluctuation=float((w_hi - w_lo) / mean), tracking_error=float(track),
                  terms=terms, table_error=err, q2_command=q2c,
                  reductions=(float(ctrl[3]), float(ctrl[4])),
                  inertias=(float(ctrl[5]), float(ctrl[6])), cycles=setup.cycles,
                  steps=setup.steps, period=setup.period, integrator=integrator,
                  evaluations=evaluations, warnings=warnings)
    return _build(SimulationResult, _RESULT_FIELDS, fields)
