"""The ``[motions.NAME]`` table of a rig file (or of :func:`hymac.rig.with_motion`) as a
:class:`~hymac.motion.spec.MotionSpec`: knot rows ``[t, x, v, a]`` (quintic segments,
thesis eq. 2.13) or ``[t, x, v, a, j]`` (septic), or a list of cam/dwell/constant-velocity
segment tables; the period, the thesis' numerical step, the constant-speed motor's speed
and a process load.  Numbers are SI; any value may be a string with a unit, and knot
columns may be given units with ``knot_units``.  Validated in the style of
:class:`hymac.tables.Table` (field named as written, unknown keys refused).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from hymac.errors import InputError
from hymac._validate import COUNT_LIMITS, file_name, physical
from hymac.motion.cam_laws import CAM_LAWS
from hymac.motion.profile import MotionProfile
from hymac.motion.segments import CamSegment, ConstantVelocity, Dwell
from hymac.motion.spec import MotionSpec, ProcessLoad
from hymac.tables import Table
from hymac.units import to_si

__all__ = ["parse_motions", "parse_knots"]

_KNOT_DIMS = ("time", "length", "speed", "acceleration", "jerk")


def _knots(sec: Table) -> np.ndarray:
    rows = sec.raw("knots")
    name = sec.name("knots")
    if not isinstance(rows, list) or len(rows) < 2:
        raise InputError(name, rows, "must be a list of at least 2 rows [t, x, v, a] or [t, x, v, a, j]")
    width = len(rows[0]) if isinstance(rows[0], list) else 0
    if width not in (4, 5):
        raise InputError(f"{name}[0]", rows[0], "must be a row [t, x, v, a] or [t, x, v, a, j]")
    units = sec.raw("knot_units", None)
    if units is not None and (not isinstance(units, list) or len(units) != width):
        raise InputError(sec.name("knot_units"), units, f"must list {width} unit names, one per column")
    out = np.empty((len(rows), width))
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != width:
            raise InputError(f"{name}[{i}]", row, f"must have {width} numbers like row 0")
        for j, value in enumerate(row):
            field = f"{name}[{i}][{j}]"
            if units is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
                value = f"{value} {units[j]}"
            out[i, j] = to_si(field, value, _KNOT_DIMS[j])
    return out


def _segments(sec: Table, period: float | None) -> MotionProfile:
    """A motion given as a list of segment tables (cam laws, dwells, constant velocity)::

        segments = [
          {law = "cycloidal", t0 = 0.0, t1 = 0.25, x0 = 0.0, x1 = 0.12},
          {type = "dwell", t0 = 0.25, t1 = 0.30, x = 0.12},
          {law = "modified_sine", t0 = 0.30, t1 = 0.6, x0 = 0.12, x1 = 0.0},
        ]
    """
    rows = sec.raw("segments")
    name = sec.name("segments")
    if not isinstance(rows, list) or not rows:
        raise InputError(name, rows, "must be a non-empty list of segment tables")
    segs = []
    for i, row in enumerate(rows):
        r = Table(row, f"{name}[{i}]")
        kind = r.raw("type", "cam" if r.has("law") else None)
        t0, t1 = r.quantity("t0", "time"), r.quantity("t1", "time")
        label = f"{name}[{i}]"
        if kind == "cam":
            law = r.raw("law")
            if law not in CAM_LAWS:
                raise InputError(r.name("law"), law, f"must be one of {', '.join(CAM_LAWS)}")
            segs.append(CamSegment(t0, t1, r.quantity("x0", "length"), r.quantity("x1", "length"),
                                   law, name=label))
        elif kind == "dwell":
            segs.append(Dwell(t0, t1, r.quantity("x", "length"), name=label))
        elif kind == "constant_velocity":
            segs.append(ConstantVelocity(t0, t1, r.quantity("x0", "length"),
                                         r.quantity("v", "speed"), name=label))
        else:
            raise InputError(r.name("type"), kind,
                             "must be 'cam' (with a law), 'dwell' or 'constant_velocity'")
        r.finish()
    return MotionProfile(tuple(segs), period, name=sec.path)   # fields: motions.NAME.period


def _load(sec: Table) -> ProcessLoad:
    """``load = {position = [...], force = [...], stroke = "rise"}`` (see :class:`ProcessLoad`)."""
    pos, force = sec.raw("position"), sec.raw("force")
    for key, arr in (("position", pos), ("force", force)):
        if not isinstance(arr, list) or len(arr) < 2:
            raise InputError(sec.name(key), arr, "must be a list of at least 2 values")
    if len(pos) != len(force):
        raise InputError(sec.name("force"), force, f"must have as many values as position ({len(pos)})")
    p = [to_si(f"{sec.name('position')}[{i}]", v, "length") for i, v in enumerate(pos)]
    f = [to_si(f"{sec.name('force')}[{i}]", v, "force") for i, v in enumerate(force)]
    for i in range(1, len(p)):
        if p[i] <= p[i - 1]:
            raise InputError(f"{sec.name('position')}[{i}]", pos[i],
                             f"positions must increase (previous {pos[i - 1]!r}, "
                             f"{p[i - 1]:g} m against {p[i]:g} m)")
    for i, v in enumerate(f):
        if v < 0:
            raise InputError(f"{sec.name('force')}[{i}]", force[i],
                             "must be >= 0 N (a magnitude; the load always resists the motion)")
        physical(f"{sec.name('force')}[{i}]", v, "force", force[i])     # any machine's
    stroke = sec.raw("stroke", "rise")
    if stroke not in ("rise", "return", "both"):
        raise InputError(sec.name("stroke"), stroke, "must be 'rise', 'return' or 'both'")
    sec.finish()
    return ProcessLoad(tuple(p), tuple(f), stroke)


def _motion(sec: Table, key: str) -> MotionSpec:
    period = sec.quantity("period", "time", None)
    if sec.has("segments"):
        if sec.has("knots"):
            raise InputError(sec.name("segments"), "segments and knots",
                             "give either knots or segments, not both")
        profile = _segments(sec, period)
    else:
        knots = _knots(sec)
        builder = (MotionProfile.from_knots if knots.shape[1] == 4
                   else MotionProfile.from_knots_with_jerk)
        profile = builder(knots, period=period, name=sec.name("knots"))
    spec = MotionSpec(name=key, profile=profile,
                      numerical_step=sec.quantity("numerical_step", "time", None),
                      constant_speed=sec.quantity("constant_speed", "angular_speed", None),
                      load=_load(sec.sub("load")) if sec.has("load") else None)
    if spec.numerical_step is not None and not 0 < spec.numerical_step < profile.period:
        raise InputError(sec.name("numerical_step"), spec.numerical_step,
                         f"must lie in (0, period = {profile.period:g} s)")
    if spec.numerical_step is not None:
        # the step sets the samples of a cycle (hymac analyse --method ...): the --points limit
        most, why = COUNT_LIMITS["--points"][1:]
        if profile.period / spec.numerical_step > most:
            raise InputError(sec.name("numerical_step"), spec.numerical_step,
                             f"must be >= period / {most:,} = {profile.period / most:.6g} s "
                             f"(at most {most:,} samples a cycle: {why})")
    if spec.constant_speed is not None and spec.constant_speed <= 0:
        raise InputError(sec.name("constant_speed"), spec.constant_speed, "must be > 0 rad/s")
    sec.finish()
    return spec


def parse_motions(data: Mapping[str, Any], path: str = "motions") -> dict[str, MotionSpec]:
    """Parse a ``[motions]`` table (one sub-table per motion) into :class:`MotionSpec`;
    each key names the motion's output files, so it must be a
    :func:`~hymac._validate.file_name` (``[motions] key = '../x': must be a name ...``)."""
    sec = Table(data, path)
    for key in sec.data:
        file_name(f"[{path}] key", key)
    motions = {key: _motion(sec.sub(key), key) for key in list(sec.data)}
    if not motions:
        raise InputError(path, {}, "must define at least one motion")
    return motions


def parse_knots(data: Mapping[str, Any], path: str) -> np.ndarray:
    """The knot rows of the motion table ``data`` (``path`` its field name, e.g.
    ``motions.rr``) in SI, shape (n, 4) or (n, 5): [t, x, v, a(, j)] [s, m, m/s, m/s^2(,
    m/s^3)], validated as :func:`parse_motions` validates them (``knot_units`` applied)."""
    return _knots(Table(data, path))
