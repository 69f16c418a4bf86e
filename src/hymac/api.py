"""The Python front door of hymac: what a script needs, in one place.

A ten-line study (the README's "Scripting" section; ``docs/tutorial.rst``)::

    import hymac
    rig = hymac.load_rig()                                  # the thesis rig
    rig = rig.with_motion("slow", knots=[[0, 0, 0, 0], [0.3, 0.12, 0, -40],
                                         [0.6, 0, 0, 0]], period=0.6)
    result = hymac.analyse(rig, "slow")
    print(hymac.to_dataframe(result, "comparison"))

Every function here takes the rig as a :class:`~hymac.rig.Rig`, a path to a rig TOML or
None (the bundled thesis rig), validates its arguments with
:class:`~hymac.errors.InputError` naming the argument, and returns the result objects of
the orchestrators (:class:`~hymac.analysis.analyse.AnalysisResult`,
:class:`~hymac.simulation.results.SimulationResults`,
:class:`~hymac.studies.size_rig.SizingResult` /
:class:`~hymac.studies.drive_sizing.DriveSizingResult`).  Heavy modules are imported on
first use, so ``import hymac`` stays light.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Sequence

from hymac.errors import InputError

if TYPE_CHECKING:  # pragma: no cover - types only
    from hymac.analysis.analyse import AnalysisResult
    from hymac.rig import Rig
    from hymac.simulation.results import SimulationResults

__all__ = ["load_rig", "with_motion", "analyse", "simulate", "size", "to_dataframe",
           "load_machine", "analyse_machine", "simulate_machine",
           "ARRANGEMENTS", "SIMULATED_ARRANGEMENTS", "MACHINE_DRIVES"]

#: Arrangements :func:`analyse` knows (thesis 7.4).
ARRANGEMENTS = ("programmable", "hybrid", "reversed", "constant")
#: Arrangements :func:`simulate` can run (the constant one cannot make a designed motion).
SIMULATED_ARRANGEMENTS = ("hybrid", "programmable", "reversed")
#: Largest cycle count :func:`simulate` accepts (as ``hymac simulate``'s --max-cycles).
MAX_CYCLES = 1000


def load_rig(path: str | Path | None = None) -> "Rig":
    """Load a rig TOML (:func:`hymac.config.load_rig`); ``None`` loads the bundled thesis rig.

    Parameters
    ----------
    path : str or Path or None
        A rig file in the schema of ``thesis-rig.toml`` (``hymac examples`` copies it).

    Returns
    -------
    Rig

    Raises
    ------
    InputError
        On a missing file, a TOML syntax error or an invalid value (the field is named).
    """
    from hymac.config import load_rig as _load
    return _load(path)


def _rig(rig) -> "Rig":
    from hymac.rig import Rig
    if rig is None or isinstance(rig, (str, Path)):
        return load_rig(rig)
    if not isinstance(rig, Rig):
        raise InputError("rig", type(rig).__name__,
                         "must be a hymac.Rig, a path to a rig TOML or None (the thesis rig)")
    return rig


def with_motion(rig, name: str, knots=None, **options) -> "Rig":
    """``rig`` with the designed motion ``name`` added or replaced, validated exactly as a
    ``[motions.NAME]`` table of a rig TOML (:func:`hymac.rig.with_motion`).

    Parameters
    ----------
    rig : Rig or str or Path or None
        The machine, a path to a rig TOML, or None (the bundled thesis rig).
    name : str
        Key of the motion (``rig.motions[name]``).
    knots : sequence of rows, optional
        ``[t, x, v, a]`` or ``[t, x, v, a, j]`` rows, SI unless ``knot_units`` says
        otherwise. [s, m, m/s, m/s^2, m/s^3]
    **options
        ``segments``, ``period``, ``knot_units``, ``numerical_step``, ``constant_speed``,
        ``load``, ``gains``: as :func:`hymac.rig.with_motion`.

    Returns
    -------
    Rig
        A new rig; ``rig`` itself is unchanged.
    """
    from hymac.rig import with_motion as add
    return add(_rig(rig), name, knots, **options)


def _motion_list(rig: "Rig", motions) -> list[str]:
    if motions is None:
        return list(rig.motions)
    if isinstance(motions, str):
        return rig.motion_names(motions, field="motions")
    names = list(motions)
    for n in names:
        if n not in rig.motions:
            raise InputError("motions", n, f"must be one of {', '.join(rig.motions)} or 'all'")
    return names


def analyse(rig=None, motions: str | Sequence[str] | None = None, *,
            arrangements: Sequence[str] = ARRANGEMENTS, points: int | None = None,
            method: str = "analytic", out: str | Path | None = None,
            figures: bool = True) -> "AnalysisResult":
    """Servo requirements of designed motions in every arrangement (``hymac analyse``).

    Parameters
    ----------
    rig : Rig or str or Path or None
        The machine (None: the bundled thesis rig).
    motions : str or sequence of str, optional
        ``"rr"``, ``"rr,rdr"``, ``"all"`` or a list (default: all of the rig's).
    arrangements : sequence of str
        Any of :data:`ARRANGEMENTS`.
    points : int, optional
        Samples per cycle (>= 16; default 360).
    method : str
        ``"analytic"`` or a finite-difference route of the thesis (``"central"``...).
    out : str or Path, optional
        Also write the report there (``report.html``, CSV, ``summary.json``, figures),
        as ``hymac analyse --out``.
    figures : bool
        With ``out``: draw the figures too.

    Returns
    -------
    AnalysisResult
        ``result.motions[name]`` is a :class:`~hymac.analysis.analyse.MotionAnalysis`;
        :func:`to_dataframe` turns its series and tables into DataFrames.
    """
    from hymac.analysis.analyse import analyse as _analyse

    r = _rig(rig)
    if isinstance(arrangements, str):
        arrangements = [a.strip() for a in arrangements.split(",") if a.strip()]
    result = _analyse(r, _motion_list(r, motions), arrangements=list(arrangements),
                      points=points, method=method)
    if out is not None:
        from hymac.report.analysis_report import write_analysis
        write_analysis(result, Path(out), command="hymac.analyse(...)", figures=figures)
    return result


def simulate(rig=None, motion: str | None = None, *, arrangement: str = "hybrid",
             command: str = "cam", start: str = "rest", cycles: int = 2,
             until_steady: bool = False, max_cycles: int = 30, inner_steps: int | None = None,
             efficiency: float | None = None, kernel_table: int | None = None,
             reference: bool = False) -> "SimulationResults":
    """Closed-loop simulation of one designed motion (``hymac simulate``): the 2-DOF
    electromechanical model of thesis chapter 4 with the servo command of the inverse
    analysis, from rest or running.

    Parameters
    ----------
    rig : Rig or str or Path or None
        The machine (None: the bundled thesis rig); the motion needs drive gains
        (``[gains.NAME]``, or ``gains=`` of :func:`with_motion`).
    motion : str, optional
        Key of ``rig.motions`` (default: the rig's first motion).
    arrangement : str
        One of :data:`SIMULATED_ARRANGEMENTS`.
    command : str
        ``"cam"`` (servo command indexed by the constant-speed motor angle, as on the rig)
        or ``"time"`` (the thesis' model).
    start : str
        ``"rest"`` or ``"running"`` (design speed, servo on its command).
    cycles : int
        Machine cycles (1 to :data:`MAX_CYCLES`).
    until_steady : bool
        Continue until periodic steady state, at most ``max_cycles``.
    max_cycles : int
        Limit for ``until_steady`` (1 to :data:`MAX_CYCLES`).
    inner_steps : int or None
        RK4 steps per outer step (1 to 1000); None = the thesis' 10, or more where the
        plant's fastest mode needs it (:mod:`hymac.simulation.steps`).
    efficiency : float, optional
        Differential basic efficiency, casing held (default: the rig's).
    kernel_table : int, optional
        Tabulate the linkage inertia on this many intervals a revolution (>= 16).
    reference : bool
        Also state the error against DOP853 (slow).

    Returns
    -------
    SimulationResults
        Time histories (``result.series``), ``result.summary()`` and ``warnings``.

    Raises
    ------
    InputError
        Bad argument (named); :class:`~hymac.errors.DivergenceError` if the
        integration diverges.
    """
    from hymac.simulation.cases import motion_setup

    r = _rig(rig)
    name = motion if motion is not None else next(iter(r.motions))
    if name not in r.motions:
        raise InputError("motion", name, f"must be one of {', '.join(r.motions)}")
    if arrangement not in SIMULATED_ARRANGEMENTS:
        raise InputError("arrangement", arrangement, f"must be one of {', '.join(SIMULATED_ARRANGEMENTS)}")
    if command not in ("cam", "time"):
        raise InputError("command", command, "must be 'cam' or 'time'")
    if start not in ("rest", "running"):
        raise InputError("start", start, "must be 'rest' or 'running'")
    for key, value, hi in (("cycles", cycles, MAX_CYCLES), ("max_cycles", max_cycles, MAX_CYCLES),
                           ("inner_steps", inner_steps, 1000)):
        if value is None and key == "inner_steps":
            continue
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= hi:
            raise InputError(key, value, f"must be a whole number from 1 to {hi}")
    if kernel_table is not None and (isinstance(kernel_table, bool) or not isinstance(kernel_table, int)
                                     or not 16 <= kernel_table <= 1_000_000):
        raise InputError("kernel_table", kernel_table, "must be a whole number from 16 to 1000000 intervals")
    kw = {} if efficiency is None else {"differential_efficiency": efficiency}
    setup = motion_setup(r, name, arrangement, cam=command == "cam", **kw)
    return setup.run(start=start, cycles=cycles, until_steady=until_steady,
                     max_cycles=max_cycles, inner_steps=inner_steps,
                     kernel_table=kernel_table, reference=reference)


def size(rig=None, catalogue: str | Path | None = None,
         motions: str | Sequence[str] | None = None, *, torque_margin: float = 0.25,
         rms_margin: float = 0.0, speed_margin: float = 0.0, max_inertia_ratio: float = 10.0,
         points: int | None = None, **rules):
    """Choose the servo and constant-speed motors from a catalogue (``hymac size``).

    Parameters
    ----------
    rig : Rig or str or Path or None
        The machine (None: the bundled thesis rig).
    catalogue : str or Path, optional
        A dc motor catalogue (``[[motor]]``; default the bundled example ``motors-example.toml``, the thesis motors and invented ones), or a
        drive catalogue (``[[servo]]``/``[[induction]]``/``[[gearbox]]``, e.g.
        ``"drives-example.toml"``), which sizes AC servo + gearbox and induction motor +
        flywheel (:func:`hymac.studies.drive_sizing.size_drives`).
    motions : str or sequence of str, optional
        As for :func:`analyse`.
    torque_margin, rms_margin, speed_margin : float
        Required headroom of the peak torque, continuous torque and speed ratings. [-]
    max_inertia_ratio : float
        Largest load-to-rotor inertia ratio. [-]
    points : int, optional
        Samples per cycle of the analysis.
    **rules
        dc catalogue: ``order``, ``capacitor_energy`` (:class:`~hymac.studies.sizing.SizingRules`);
        drive catalogue: ``cost``, ``flywheels`` (tuple [kg m^2]), ``supply``,
        ``max_following_error`` [rad] (of the closed-loop confirmation), ``duty``
        (IEC 60034-1 ``"S1"``, default, or ``"S3:40%"``: the cyclic duration factor in
        (0, 100] %, typical 15/25/40/60 %; :func:`hymac.studies.drive_sizing.parse_duty`).

    Returns
    -------
    SizingResult or DriveSizingResult
    """
    from hymac.studies.drive_sizing_cli import wants_drive_sizing

    r = _rig(rig)
    names = _motion_list(r, motions)
    if catalogue is not None and wants_drive_sizing(catalogue):
        from hymac.drives.drive_catalogue import load_drive_catalogue
        from hymac.drives.selection import SelectionRules
        from hymac.studies.drive_sizing import DriveSizingRules, size_drives

        unknown = set(rules) - {"cost", "flywheels", "supply", "max_following_error", "duty"}
        if unknown:
            raise InputError(sorted(unknown)[0], rules[sorted(unknown)[0]],
                             "unknown rule for a drive catalogue; use cost, flywheels, supply, "
                             "max_following_error, duty")
        sel = SelectionRules(torque_margin=torque_margin, rms_margin=rms_margin,
                             speed_margin=speed_margin, max_inertia_ratio=max_inertia_ratio,
                             cost=rules.get("cost", "rated_power"))
        extra = {k: rules[k] for k in ("flywheels", "supply", "max_following_error")
                 if k in rules}
        if "duty" in rules:
            from hymac.studies.drive_sizing import parse_duty
            extra["duty_factor"] = parse_duty(rules["duty"], "duty")
        cat = load_drive_catalogue(*[p.strip() for p in str(catalogue).split(",") if p.strip()])
        return size_drives(r, cat, names, DriveSizingRules(selection=sel, **extra), points=points)
    from hymac.drives.catalogue import load_catalogue
    from hymac.studies.size_rig import size_rig
    from hymac.studies.sizing import SizingRules

    unknown = set(rules) - {"order", "capacitor_energy"}
    if unknown:
        raise InputError(sorted(unknown)[0], rules[sorted(unknown)[0]],
                         "unknown rule for a dc motor catalogue; use order, capacitor_energy")
    sr = SizingRules(torque_margin=torque_margin, rms_margin=rms_margin,
                     speed_margin=speed_margin, max_inertia_ratio=max_inertia_ratio, **rules)
    return size_rig(r, load_catalogue(catalogue), names, sr, points=points)


from hymac.simulation.two_input_machine import MACHINE_DRIVES  # noqa: E402  (light: numpy only)

def load_machine(path: str | Path | None = None):
    """Load a two-input machine (a hybrid five-bar or seven-link press, ``hymac two-input``);
    ``None`` loads the bundled seven-link press.

    Parameters
    ----------
    path : str or Path or None
        A TOML file with a ``[five_bar]`` or ``[seven_link]`` table (``hymac examples``
        copies ``five-bar.toml``, ``five-bar-path.toml`` and ``seven-link-press.toml``).

    Returns
    -------
    TwoInputMachine

    Raises
    ------
    InputError
        On a missing file or an invalid value (the field is named).
    """
    from hymac.config_two_input import load_two_input

    if path is not None and not isinstance(path, (str, Path)):
        raise InputError("path", path, "must be a path to a two-input machine TOML or None")
    return load_two_input(path)


def _machine(machine):
    if machine is None or isinstance(machine, (str, Path)):
        return load_machine(machine)
    if not hasattr(machine, "linkage") or not hasattr(machine, "motions"):
        raise InputError("machine", type(machine).__name__,
                         "must be a two-input machine (load_machine), a path or None")
    return machine


def analyse_machine(machine=None, motions: str | Sequence[str] | None = None, *,
                    points: int = 360):
    """Inverse analysis of a two-input machine (``hymac two-input``): per motion the servo
    crank's motion, the crank torques (Lagrange), the hybrid's servo and constant-speed
    motor with its flywheel against the same linkage driven by two servos.

    Parameters
    ----------
    machine : TwoInputMachine or str or Path or None
        As :func:`load_machine` returns, a path, or None (the bundled seven-link press).
    motions : str or sequence of str, optional
        Motion or path names (``[motions]`` / ``[paths]``), a comma list, or None / "all".
    points : int
        Samples per cycle (16 ... 20000).

    Returns
    -------
    TwoInputResult
        ``result.motions[name]`` (a ``TwoInputAnalysis``), ``result.summary()``;
        :func:`to_dataframe` tables ``series`` and ``comparison``.
    """
    from hymac.analysis.two_input import analyse_two_input, motion_selection

    m = _machine(machine)
    return analyse_two_input(m, motion_selection(m, motions, "motions"), points)


def simulate_machine(machine=None, motion: str | None = None, *, drive: str | None = None,
                     cycles: int = 3, points: int = 360, integrator: str | None = None,
                     tolerance: float | None = None, kernel_table: int | None = None,
                     motors=None, servo_drive=None, constant_drive=None,
                     bus_capacitance: float | None = None, chopper_ratio: float | None = None):
    """Closed-loop simulation of one motion of a two-input machine (``hymac two-input
    --simulate``, the same run: :mod:`hymac.simulation.two_input_machine` decides the drives
    and checks the result for both): the linkage's 2x2 mass matrix with the thesis' dc
    motors and their armatures (``drive="dc"``), today's drives (``"ac"``: a catalogue PMSM
    with its drive's cascade on the servo crank, an induction motor on the constant-speed
    crank, :mod:`hymac.simulation.two_input_ac`) or ideal torque sources (``"ideal"``), the
    servo on its cam command from the inverse analysis.

    Parameters
    ----------
    machine : TwoInputMachine or str or Path or None
        As for :func:`analyse_machine`.
    motion : str, optional
        Motion or path name (default: the machine's first).
    drive : str or None
        One of :data:`MACHINE_DRIVES`; None (default, as the command): ``"ideal"`` when
        ``integrator``, ``tolerance`` or ``kernel_table`` is given, ``"ac"`` when the
        machine's TOML has both ``[servo]`` and ``[constant_drive]`` (or both drives are
        given), else ``"dc"``.
    cycles : int
        Machine cycles simulated (1 ... :data:`~hymac.simulation.two_input.MAX_CYCLES`);
        the result holds the last.
    points : int
        Samples per cycle of the inverse analysis the command comes from.
    integrator : str or None
        ``drive="ideal"``: ``"rk4"`` (default), ``"dop853"`` or ``"dopri5"``
        (``hymac two-input --integrator``).
    tolerance : float or None
        ``drive="ideal"`` with ``"dop853"`` / ``"dopri5"``: their ``rtol = atol``.
    kernel_table : int or None
        ``drive="ideal"``: tabulated linkage terms of this many cells a turn
        (``--kernel-table``).
    motors : Rig or str or Path or None
        ``drive="dc"``: the rig (TOML) whose dc motors drive the cranks (``--motors``;
        None: the bundled thesis rig's).
    servo_drive, constant_drive : ServoDrive, ConstantDrive or None
        ``drive="ac"`` only: the drives (:mod:`hymac.drives.machine_drives`); None: the
        machine TOML's ``[servo]`` / ``[constant_drive]`` (a rig TOML, the differential
        machine: else catalogue motors of the rig's ratings in place of its dc motors,
        :mod:`hymac.simulation.two_input_ac_differential`).
    bus_capacitance, chopper_ratio : float or None
        ``drive="ac"`` only: the dc bus's capacitance [F] and brake chopper's ratio [-]
        (``--bus-capacitance``, ``--chopper-ratio``; None: their defaults).

    Returns
    -------
    SimulationResult
        The last cycle's samples, with ``warnings`` (the output leaving the designed
        stroke, a cycle not settled), ``accuracy`` (the ideal RK4 run's output-error bound)
        and ``settling`` (the last crank turn against the one before); :func:`to_dataframe`
        table ``series``.
    """
    from hymac.simulation.two_input_machine import plan_run, run_machine

    m = _machine(machine)
    known = list(m.motions) + list(getattr(m, "paths", {}) or {})
    name = known[0] if motion is None else motion
    if name not in known:
        raise InputError("motion", name, f"must be one of {', '.join(known)}")
    plan = plan_run(m, cycles, drive, integrator=integrator, tolerance=tolerance,
                    kernel_table=kernel_table, motors=motors, servo_drive=servo_drive,
                    constant_drive=constant_drive, bus_capacitance=bus_capacitance,
                    chopper_ratio=chopper_ratio)
    analysis = analyse_machine(m, [name], points=points).motions[name]
    return run_machine(m, analysis, plan)


def to_dataframe(result, table: str = "series", motion: str | None = None):
    """A table of a result as a pandas DataFrame (needs the ``dataframe`` extra).

    See :func:`hymac.report.frames.to_dataframe` for the tables.
    """
    from hymac.report.frames import to_dataframe as _to_df
    return _to_df(result, table, motion)
