"""Results as pandas DataFrames: the time series and the summary tables of an analysis, a
simulation and a sizing, one function each, for scripts and notebooks.

pandas is optional (the ``dataframe`` extra); without it every function raises
:class:`~hymac.errors.InputError` naming the extra.  Column names carry their SI unit
(``crank_torque_Nm``), as in the CSV files the commands write.

Tables (``to_dataframe(result, table)``):

==================  ==========================  ==========================================
result              ``table``                   rows
==================  ==========================  ==========================================
AnalysisResult      ``"series"``                one per sample of one motion (``motion=``)
AnalysisResult      ``"comparison"``            (motion, arrangement): servo figures and
                                                ratios to the programmable drive (7.4)
AnalysisResult      ``"requirements"``          (motion, arrangement, motor): cycle figures
MotionAnalysis      ``"series"``, ...           as above, for that motion
SimulationResults   ``"series"``                one per outer step
SizingResult        ``"choices"``               (motion, arrangement, role): chosen motor
DriveSizingResult   ``"choices"``               (motion, arrangement, role): chosen servo
                                                and gearbox / induction motor and flywheel,
                                                cost, margins, confirmation
TwoInputResult      ``"series"``                one per sample of one motion (``motion=``)
TwoInputResult      ``"comparison"``            (motion, arrangement, servo): each servo
TwoInputAnalysis    ``"series"``, ...           as above, for that motion
SimulationResult    ``"series"``                a two-input run's last cycle, one per
                                                sample
==================  ==========================  ==========================================
"""

from __future__ import annotations

import math

import numpy as np

from hymac.errors import InputError
from hymac.report.data import drive_columns

__all__ = ["to_dataframe", "analysis_series", "comparison_table", "requirements_table",
           "simulation_series", "sizing_table", "drive_sizing_table", "two_input_series",
           "two_input_comparison", "two_input_simulation_series", "TABLES", "require_pandas"]

#: The tables of :func:`to_dataframe` by kind of result.
TABLES = {"AnalysisResult": ("series", "comparison", "requirements"),
          "MotionAnalysis": ("series", "comparison", "requirements"),
          "SimulationResults": ("series",),
          "SizingResult": ("choices",),
          "DriveSizingResult": ("choices",),
          "TwoInputResult": ("series", "comparison"),
          "TwoInputAnalysis": ("series", "comparison"),
          "SimulationResult": ("series",)}


def require_pandas():
    """The pandas module, or an :class:`InputError` that names the extra to install."""
    try:
        import pandas
    except ImportError:
        raise InputError("pandas", "not installed",
                         "DataFrames need the 'dataframe' extra: pip install 'hymac[dataframe]'") from None
    return pandas


def _motions(result, motion: str | None) -> list:
    """The motions' analyses of a result with ``motions`` (an AnalysisResult or
    TwoInputResult), all or the one named; a motion's analysis itself (MotionAnalysis,
    TwoInputAnalysis) alone."""
    if not hasattr(result, "motions"):
        return [result]
    motions = result.motions
    if motion is None:
        return list(motions.values())
    if motion not in motions:
        raise InputError("motion", motion, f"must be one of {', '.join(motions)}")
    return [motions[motion]]


def _one_motion(result, motion: str | None):
    """The one motion a series is of (an :class:`InputError` when ``result`` holds several
    and none is named)."""
    ms = _motions(result, motion)
    if len(ms) != 1:
        raise InputError("motion", None, "name one motion for its series: one of "
                         + ", ".join(m.name for m in ms))
    return ms[0]


def _series(pd, cols: dict):
    """A DataFrame of named columns, indexed by their ``t_s`` column."""
    cols = dict(cols)
    t = cols.pop("t_s")
    return pd.DataFrame({k: np.asarray(v) for k, v in cols.items()},
                        index=pd.Index(np.asarray(t), name="t_s"))


def _index(pd, rows: list[tuple], names: list[str]):
    """A MultiIndex whose levels keep the order of first appearance (programmable, hybrid,
    reversed, constant), so that its codes are sorted and ``.loc[(motion, arrangement)]``
    indexes without a lexsort warning."""
    levels = [list(dict.fromkeys(r[i] for r in rows)) for i in range(len(names))]
    codes = [[levels[i].index(r[i]) for r in rows] for i in range(len(names))]
    return pd.MultiIndex(levels=levels, codes=codes, names=names)


def analysis_series(result, motion: str | None = None):
    """Time histories of one analysed motion: slider, crank, torque and, per arrangement,
    each motor's angle, speed, acceleration, torque and power, indexed by time ``t_s``.

    Parameters
    ----------
    result : AnalysisResult or MotionAnalysis
    motion : str, optional
        Needed when the result holds more than one motion.
    """
    pd = require_pandas()
    m = _one_motion(result, motion)
    unit = getattr(m, "output_unit", "m")
    u = {"m": ("m", "m_s", "m_s2", "m_s3"), "rad": ("rad", "rad_s", "rad_s2", "rad_s3")}[unit]
    cols = {f"x_{u[0]}": m.x, f"v_{u[1]}": m.v, f"a_{u[2]}": m.a, f"jerk_{u[3]}": m.j,
            "crank_angle_rad": m.theta, "crank_speed_rad_s": m.omega,
            "crank_acceleration_rad_s2": m.alpha, "crank_singular": np.asarray(m.singular, bool),
            "effective_inertia_kg_m2": m.inertia,
            "effective_inertia_slope_kg_m2_rad": m.inertia_slope,
            "crank_torque_Nm": m.crank_torque}
    for arr, res in m.arrangements.items():
        cols.update(drive_columns(arr, res))
    return _series(pd, {"t_s": m.t, **cols})


def comparison_table(result, motion: str | None = None):
    """The thesis 7.4 comparison: per (motion, arrangement) the servo's peak and RMS torque
    [N m], peak speed [rad/s], peak power [W], motoring energy [J] and their ratios to the
    programmable-only drive (NaN when it was not analysed)."""
    pd = require_pandas()
    from hymac.analysis.analyse import comparison

    rows, index = [], []
    for m in _motions(result, motion):
        for arr, row in comparison(m).items():
            index.append((m.name, arr))
            # numbers as floats (None: NaN); how the peaks were obtained and the ratio's
            # basis stay text columns
            rows.append({k: (math.nan if v is None else v if isinstance(v, str) else float(v))
                         for k, v in row.items()})
    return pd.DataFrame(rows, index=_index(pd, index, ["motion", "arrangement"]))


def requirements_table(result, motion: str | None = None):
    """Cycle figures of every motor: per (motion, arrangement, motor) the torque min / max /
    RMS [N m], speed min / max [rad/s], power min / max [W], energy motoring and
    regenerating per cycle [J], the inertia on its shaft [kg m^2] and the constant-speed
    motor's speed [rad/s] (:meth:`~hymac.analysis.requirements.DriveRequirement.figures`:
    the exact extremes where the analysis has them; ``extremes_obtained`` says so)."""
    pd = require_pandas()
    rows, index = [], []
    for m in _motions(result, motion):
        for arr, res in m.arrangements.items():
            for role in ("servo", "constant_speed_motor"):
                req = getattr(res, role)
                if req is None:
                    continue
                index.append((m.name, arr, role))
                f = req.figures()      # the one rule of every drive figure, exact extremes
                rows.append({
                    "torque_min_Nm": float(f.torque.min.value),
                    "torque_max_Nm": float(f.torque.max.value),
                    "torque_rms_Nm": float(f.torque_rms),
                    "speed_min_rad_s": float(f.speed.min.value),
                    "speed_max_rad_s": float(f.speed.max.value),
                    "power_min_W": float(f.power.min.value),
                    "power_max_W": float(f.power.max.value),
                    "energy_motoring_J": float(f.energy_motoring),
                    "energy_regenerating_J": float(f.energy_regenerating),
                    "inertia_kg_m2": float(req.inertia),
                    "constant_speed_rad_s": float(res.constant_speed),
                    "extremes_obtained": "exact" if all(
                        r.obtained == "exact" for r in (f.torque, f.speed, f.power))
                        else f"sampled at {f.sampling}"})
    return pd.DataFrame(rows, index=_index(pd, index, ["motion", "arrangement", "motor"]))


def _unit_suffix(unit: str) -> str:
    return {"-": "", "N m": "Nm", "m/s^2": "m_s2"}.get(unit, unit.replace("/", "_").replace("^", "")
                                                       .replace(" ", "_"))


def simulation_series(result):
    """Time histories of a simulated run (:class:`~hymac.simulation.results.SimulationResults`),
    one column per series with its unit in the name (``torque2_Nm``), indexed by ``t_s``."""
    pd = require_pandas()
    try:
        from hymac.simulation.results import SERIES_UNITS
    except ImportError:  # pragma: no cover - a reshaped results module
        SERIES_UNITS = {}
    cols = {}
    for key, values in result.series.items():
        arr = np.asarray(values)
        if arr.ndim != 1 or arr.shape[0] != len(result.time):
            continue
        unit = SERIES_UNITS.get(key)
        if unit == "m" and getattr(result, "output_unit", "m") == "rad" and key.startswith("slider"):
            unit = "rad"
        suffix = _unit_suffix(unit) if unit else ""
        cols[f"{key}_{suffix}" if suffix else key] = arr
    return pd.DataFrame(cols, index=pd.Index(np.asarray(result.time), name="t_s"))


def sizing_table(result):
    """The motors chosen by :func:`hymac.size` with a dc catalogue: per (motion, arrangement,
    role) the chosen motor's name (None when none passes), how many catalogue motors passed
    every check and how many were tried."""
    pd = require_pandas()
    rows, index = [], []
    for name, ms in result.motions.items():
        for arr in dict.fromkeys([*ms.servo, *ms.constant_speed_motor]):
            for role, table in (("servo", ms.servo), ("constant_speed_motor", ms.constant_speed_motor)):
                if arr not in table:
                    continue
                sel = table[arr]
                index.append((name, arr, role))
                chosen = sel.chosen
                rows.append({"chosen": chosen.motor.name if chosen is not None else None,
                             "passing": sum(bool(c.passed) for c in sel.candidates),
                             "candidates": len(sel.candidates)})
    return pd.DataFrame(rows, index=_index(pd, index, ["motion", "arrangement", "role"]))


def drive_sizing_table(result):
    """The sets chosen by :func:`hymac.size` with a drive catalogue
    (:class:`~hymac.studies.drive_sizing.DriveSizingResult`): per (motion, arrangement,
    role) the chosen motor (None when none passes), the servo's gearbox or the induction
    motor's flywheel [kg m^2] and belt ratio, the cost (``cost_unit``), the check that binds,
    every check's margin (``margin_<check>``, the names of ``summary.json``), how many
    combinations passed of how many, and the servo's closed-loop confirmation status."""
    pd = require_pandas()
    rows, index = [], []
    for name, m in result.summary()["motions"].items():
        for arr, a in m["arrangements"].items():
            for role in ("servo", "constant_speed_motor"):
                entry = a.get(role)
                if not entry:
                    continue
                chosen = entry.get("chosen") or {}
                row = {"chosen": chosen.get("motor"),
                       "passing": entry.get("passing"), "combinations": entry.get("combinations")}
                if role == "servo":
                    row.update({"gearbox": chosen.get("gearbox"), "cost": chosen.get("cost"),
                                "cost_unit": chosen.get("cost_unit"),
                                "confirmation": (entry.get("confirmation") or {}).get("status")})
                else:
                    row.update({"flywheel_kg_m2": chosen.get("flywheel_kg_m2"),
                                "belt_ratio": chosen.get("belt_ratio")})
                row["binding_check"] = chosen.get("binding_check")
                row.update({f"margin_{k}": float(v) for k, v in
                            (chosen.get("margins") or {}).items()})
                index.append((name, arr, role))
                rows.append(row)
    return pd.DataFrame(rows, index=_index(pd, index, ["motion", "arrangement", "role"]))


def two_input_series(result, motion: str | None = None):
    """Time histories of one analysed two-input motion
    (:meth:`~hymac.analysis.two_input.TwoInputAnalysis.columns`, the columns of the
    ``hymac two-input`` CSV), indexed by time ``t_s``."""
    return _series(require_pandas(), _one_motion(result, motion).columns())


def two_input_comparison(result, motion: str | None = None):
    """The hybrid against the same linkage driven by two servos
    (:meth:`~hymac.analysis.two_input.TwoInputAnalysis.comparison`): one row per servo,
    indexed (motion, arrangement, servo) -- ``(hybrid, servo)``, ``(two_servo, servo_1)``,
    ``(two_servo, servo_2)`` -- with that servo's own peak and RMS torque [N m], peak speed
    [rad/s], peak power [W] and energies [J]; the hybrid row's ``*_ratio`` columns are its
    servo over the two-servo total for the figures that add (installed peak power,
    energies; NaN where the two servos need none, and on the two-servo rows)."""
    pd = require_pandas()
    rows, index = [], []
    for m in _motions(result, motion):
        c = m.comparison()
        for drive, servo in (("hybrid", "servo"), ("two_servo", "servo_1"),
                             ("two_servo", "servo_2")):
            row = {k: float(v) for k, v in c[drive][servo].items()}
            for k, r in c["ratio"].items():
                row[f"{k}_ratio"] = (math.nan if r is None or drive != "hybrid" else float(r))
            index.append((m.name, drive, servo))
            rows.append(row)
    return pd.DataFrame(rows, index=_index(pd, index, ["motion", "arrangement", "servo"]))


def two_input_simulation_series(result):
    """The last simulated cycle of a two-input run
    (:class:`~hymac.simulation.two_input.SimulationResult`; the columns of its
    ``<motion>-simulation.csv``), indexed by time ``t_s``."""
    pd = require_pandas()
    from hymac.simulation.two_input_output import simulation_columns

    return _series(pd, simulation_columns(result))


def to_dataframe(result, table: str = "series", motion: str | None = None):
    """One table of ``result`` as a DataFrame (the tables are listed in the module
    docstring and in :data:`TABLES`).

    Parameters
    ----------
    result : AnalysisResult, MotionAnalysis, SimulationResults, SizingResult, DriveSizingResult, TwoInputResult, TwoInputAnalysis or SimulationResult
    table : str
        Which table (default ``"series"``; a sizing result has ``"choices"``).
    motion : str, optional
        Restrict an analysis table to one motion (required for ``"series"`` of a result
        with several motions).

    Raises
    ------
    InputError
        If pandas is missing (names the extra), or the table or motion is unknown.
    """
    kind = type(result).__name__
    tables = TABLES.get(kind)
    if tables is None:
        raise InputError("result", kind, "must be one of " + ", ".join(TABLES))
    if kind in ("SizingResult", "DriveSizingResult") and table == "series":
        table = "choices"
    if table not in tables:
        raise InputError("table", table, f"must be one of {', '.join(tables)} for a {kind}")
    if kind == "SimulationResults":
        return simulation_series(result)
    if kind == "SimulationResult":
        return two_input_simulation_series(result)
    if kind == "SizingResult":
        return sizing_table(result)
    if kind == "DriveSizingResult":
        return drive_sizing_table(result)
    if kind in ("TwoInputResult", "TwoInputAnalysis"):
        return {"series": two_input_series, "comparison": two_input_comparison}[table](
            result, motion)
    return {"series": analysis_series, "comparison": comparison_table,
            "requirements": requirements_table}[table](result, motion)
