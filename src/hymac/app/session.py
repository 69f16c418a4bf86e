"""The state behind ``hymac design``: one rig being edited by one local user.

A :class:`DesignSession` keeps the rig as its parsed TOML mapping (values as the user
wrote them: numbers in the config's units, strings with units), applies an edit of one
motion to a copy, validates the copy with :func:`hymac.config.parse_rig` - the same
validation every command uses, so a bad value gets the CLI's message - and analyses the
edited motion with :func:`hymac.analysis.analyse.analyse_motion`.  A rejected edit leaves
the last valid design in place.  Nothing is written to disk here except by :meth:`save`.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hymac.analysis.analyse import MotionAnalysis, analyse_motion, comparison
from hymac.analysis.feasibility import dead_centre_speed_steps
from hymac.app import checks
from hymac.app.samples import jsonable
from hymac.app.toml_write import dumps
from hymac.config import THESIS_RIG, parse_rig
from hymac.rig import Rig
from hymac._validate import NUMBER, WHOLE
from hymac.errors import HymacError, InputError
from hymac.io import atomic_write_text, parse_toml, read_bundled_toml, read_text
from hymac.motion import CAM_LAWS
from hymac.motion.table import parse_knots
from hymac.units import to_si

__all__ = ["DesignSession", "EditRejected", "parse_cell", "KNOT_DIMENSIONS"]

#: Dimension of each knot column (t, x, v, a, j), as :mod:`hymac.config` reads them.
KNOT_DIMENSIONS = ("time", "length", "speed", "acceleration", "jerk")
_SI_UNITS = ("s", "m", "m/s", "m/s^2", "m/s^3")
_ANGLE_UNITS = ("s", "rad", "rad/s", "rad/s^2", "rad/s^3")
#: Servo arrangements the page plots (the constant arrangement has no servo).
SERVO_ARRANGEMENTS = ("hybrid", "programmable", "reversed")
#: a cell that is a plain number (:data:`hymac._validate.NUMBER`: ASCII digits only; "６０"
#: stays text, for the unit parser to refuse by its character whitelist)
_NUMBER = re.compile(rf"^{NUMBER}$")
_MAX_KNOTS = 200            # a count from the page has a limit
_EDIT_KEYS = ("knots", "segments", "period", "constant_speed", "stretch", "insert_after",
              "remove", "split_segment", "remove_segment", "to_segments", "knot_units",
              "replace_kind")
#: the cam law a knot segment between two rests is: the quintic of eq. (2.13) with
#: v = a = 0 at both ends is the 3-4-5 polynomial, the septic with v = a = j = 0 the 4-5-6-7
_REST_LAW = {4: "polynomial_345", 5: "polynomial_4567"}
_NUMBER_UNIT = re.compile(rf"^\s*{NUMBER}\s*(.*?)\s*$")


class EditRejected(HymacError):
    """An edit the rig's validation refused; carries the error (an :class:`InputError`
    naming the field, as the CLI would print it)."""

    def __init__(self, error: HymacError):
        self.error = error
        super().__init__(str(error))


def parse_cell(text: object) -> object:
    """A value typed in the page, as the TOML file would hold it: a plain number becomes
    an int or float, anything else stays a string (``"112 ms"``) for the config's unit
    parser to accept or refuse with its own message."""
    if isinstance(text, bool) or text is None:
        return text
    if isinstance(text, (int, float)):
        return text
    s = str(text).strip()
    if _NUMBER.match(s):
        return int(s) if re.fullmatch(WHOLE, s) else float(s)
    return s


def _scaled(cell: object, factor: float) -> object:
    """``cell`` (a number or "<number> <unit>") times ``factor``, in the cell's own unit,
    rounded to 12 significant digits (so that 0.112 * 2 reads 0.224)."""
    if factor == 1.0 or isinstance(cell, bool):
        return cell
    if isinstance(cell, (int, float)):
        return float(f"{cell * factor:.12g}")
    m = re.match(rf"^\s*({NUMBER})\s*(.*?)\s*$", str(cell))
    if not m:
        return cell                        # left to the validation to refuse
    return f"{float(m[1]) * factor:.12g} {m[2]}".strip()


_SEG_DIMS = {"t0": "time", "t1": "time", "x": "length", "x0": "length", "x1": "length",
             "v": "speed"}


def _cell_scale(cell: object, field: str, dimension: str) -> float:
    """SI value of one unit of ``cell``'s unit (1 for a plain number: SI)."""
    m = _NUMBER_UNIT.match(cell) if isinstance(cell, str) else None
    if m is None or not m[1]:
        return 1.0
    return to_si(field, f"1 {m[1]}", dimension)


def _like(cell: object, si: float, field: str, dimension: str) -> object:
    """``si`` written like ``cell``: a plain number if the cell is one (SI), else
    ``"<number> <unit>"`` in the cell's unit; 12 significant digits."""
    m = _NUMBER_UNIT.match(str(cell)) if isinstance(cell, str) else None
    if m is None or not m[1]:
        return float(f"{si:.12g}") + 0.0
    unit = m[1]
    return f"{si / to_si(field, f'1 {unit}', dimension):.12g} {unit}"


@dataclass
class _Accepted:
    data: dict
    rig: Rig


class DesignSession:
    """One rig being designed.

    Parameters
    ----------
    data : mapping
        The rig as :func:`tomllib.loads` returns it.
    source : str
        Where it came from (shown on the page).
    save_path : Path or None
        The one file :meth:`save` may write; None disables saving.

    Raises
    ------
    InputError
        When ``data`` is not a valid rig to start from.
    """

    def __init__(self, data: Mapping[str, Any], source: str = "", name: str = "rig",
                 save_path: Path | None = None, export_dir: Path | None = None):
        data = copy.deepcopy(dict(data))
        self.source, self.name, self.save_path = source, name, save_path
        self.export_dir = export_dir
        self._accepted = _Accepted(data, parse_rig(data, name=name, source=source))
        self._lock = threading.Lock()
        self.revision = 0
        self._seq = -1               # the newest edit's seq taken (DesignSession.evaluate)

    @classmethod
    def from_file(cls, path: str | Path | None, save_path: Path | None = None,
                  export_dir: Path | None = None) -> "DesignSession":
        """A session on a TOML file (None: the bundled thesis rig), as :func:`load_rig` reads it."""
        if path is None:
            data, _ = read_bundled_toml("config", THESIS_RIG)
            source, name = f"(bundled) {THESIS_RIG}", "thesis rig"
        else:
            p = Path(path)
            source, name = str(p), p.stem
            data = parse_toml("config", source, read_text("config", p))
        return cls(data, source=source, name=name, save_path=save_path, export_dir=export_dir)

    # ------------------------------------------------------------------ reading
    @property
    def rig(self) -> Rig:
        return self._accepted.rig

    @property
    def data(self) -> dict:
        """A copy of the accepted rig mapping."""
        return copy.deepcopy(self._accepted.data)

    def motion_names(self) -> list[str]:
        return list(self.rig.motions)

    def _check_motion(self, motion: object) -> str:
        if not isinstance(motion, str) or motion not in self.rig.motions:
            raise InputError("motion", motion, f"must be one of {', '.join(self.rig.motions)}")
        return str(motion)

    def editable(self, motion: str) -> dict:
        """The motion's fields as written in the config: knots (or segments), knot units,
        period, constant speed."""
        motion = self._check_motion(motion)
        raw = self._accepted.data["motions"][motion]
        prefix = f"motions.{motion}"
        rig = self.rig
        angle = getattr(rig.linkage, "output_unit", "m") == "rad"
        kind = "segments" if "segments" in raw else "knots"
        out = {"kind": kind, "period": raw.get("period"),
               "constant_speed": raw.get("constant_speed")}
        if kind == "knots":
            knots = raw["knots"]
            width = len(knots[0])
            units = raw.get("knot_units")
            names = list(units) if units else list((_ANGLE_UNITS if angle else _SI_UNITS)[:width])
            # SI value of one unit of each column, for converting a dragged knot back
            scale = [to_si("knot_units", f"1 {u}", KNOT_DIMENSIONS[j]) if units else 1.0
                     for j, u in enumerate(names)]
            out.update(knots=copy.deepcopy(knots), columns=["t", "x", "v", "a", "j"][:width],
                       units=names, scale=scale, knot_units=copy.deepcopy(units))
        else:
            out["segments"] = copy.deepcopy(raw["segments"])
            out["laws"] = list(CAM_LAWS)
            # SI value of one unit of each cell, for converting a dragged boundary back
            out["scales"] = [{k: _cell_scale(v, f"{prefix}.segments[{i}].{k}", _SEG_DIMS[k])
                              for k, v in seg.items() if k in _SEG_DIMS}
                             for i, seg in enumerate(raw["segments"]) if isinstance(seg, dict)]
        return out

    # ------------------------------------------------------------------ editing
    def _apply(self, data: dict, motion: str, edit: Mapping[str, Any]) -> None:
        raw = data["motions"][motion]
        prefix = f"motions.{motion}"
        for key in edit:
            if key not in _EDIT_KEYS:
                raise InputError("edit", key, f"unknown; an edit has {', '.join(_EDIT_KEYS)}")
        if edit.get("replace_kind"):
            # undo/redo across 'to segments': the edit's knots replace the segments (with
            # its knot_units) or its segments the knots
            if "knots" in edit and "segments" in raw:
                del raw["segments"]
                raw["knots"] = []
            elif "segments" in edit and "knots" in raw:
                del raw["knots"]
                raw.pop("knot_units", None)
                raw["segments"] = []
        if "knot_units" in edit:
            if "knots" not in raw:
                raise InputError(f"{prefix}.knot_units", edit["knot_units"],
                                 "this motion is given by segments")
            if edit["knot_units"] is None:
                raw.pop("knot_units", None)
            else:
                raw["knot_units"] = edit["knot_units"]
        if "knots" in edit:
            if "knots" not in raw:
                raise InputError(f"{prefix}.knots", "knots",
                                 "this motion is given by segments; edit its segments")
            rows = edit["knots"]
            if not isinstance(rows, list) or not 2 <= len(rows) <= _MAX_KNOTS:
                raise InputError(f"{prefix}.knots", rows if not isinstance(rows, list) else len(rows),
                                 f"must be a list of 2 to {_MAX_KNOTS} rows")
            raw["knots"] = [[parse_cell(c) for c in row] if isinstance(row, list) else row
                            for row in rows]
        if "segments" in edit:
            if "segments" not in raw:
                raise InputError(f"{prefix}.segments", "segments",
                                 "this motion is given by knots; edit its knots")
            rows = edit["segments"]
            if not isinstance(rows, list) or not 1 <= len(rows) <= _MAX_KNOTS:
                raise InputError(f"{prefix}.segments", rows if not isinstance(rows, list) else len(rows),
                                 f"must be a list of 1 to {_MAX_KNOTS} segment tables")
            raw["segments"] = [{str(k): (v if k in ("law", "type") else parse_cell(v))
                                for k, v in row.items()} if isinstance(row, dict) else row
                               for row in rows]
        if "insert_after" in edit or "remove" in edit:
            self._insert_or_remove(raw, motion, prefix, edit)
        if "split_segment" in edit or "remove_segment" in edit:
            self._split_or_remove_segment(raw, motion, prefix, edit)
        if edit.get("stretch") and "period" in edit:
            self._stretch(raw, motion, prefix, edit["period"])
        if edit.get("to_segments"):
            self._to_segments(raw, prefix)
        for key in ("period", "constant_speed"):
            if key in edit:
                value = parse_cell(edit[key])
                if value is None or value == "":
                    raw.pop(key, None)       # empty field: the config's default
                else:
                    raw[key] = value

    def _insert_or_remove(self, raw: dict, motion: str, prefix: str, edit: Mapping) -> None:
        """``insert_after = i``: a knot midway between knots i and i+1 carrying the
        accepted motion's own x, v, a (and j) there, so the motion is unchanged: each
        polynomial segment is the unique one through its end conditions, and the halves of
        the old segment meet the new ones (to the 12 digits the cells are written with).
        ``remove = i``: drop interior knot i (the segments either side merge)."""
        if "knots" not in raw:
            raise InputError(f"{prefix}.knots", "segments", "this motion is given by segments")
        n = len(raw["knots"])
        key = "insert_after" if "insert_after" in edit else "remove"
        i = edit[key]
        lo, hi = (0, n - 2) if key == "insert_after" else (1, n - 2)
        if isinstance(i, bool) or not isinstance(i, int) or not lo <= i <= hi:
            raise InputError(f"{prefix}.knots", i, f"{key} must be a knot index {lo}..{hi}")
        if key == "remove":
            if n <= 2:
                raise InputError(f"{prefix}.knots", n, "a motion needs at least 2 knots")
            del raw["knots"][i]
            return
        if n >= _MAX_KNOTS:
            raise InputError(f"{prefix}.knots", n, f"at most {_MAX_KNOTS} knots")
        view = self.editable(motion)
        profile = self.rig.motions[motion].profile
        t_mid = 0.5 * (profile.knot_times[i] + profile.knot_times[i + 1])
        s = profile.evaluate(np.array([t_mid]))
        si = (t_mid, float(s.x[0]), float(s.v[0]), float(s.a[0]), float(s.j[0]))
        width = len(raw["knots"][0])
        row = [float(f"{si[j] / view['scale'][j]:.12g}") + 0.0 for j in range(width)]
        raw["knots"].insert(i + 1, row)

    def _split_or_remove_segment(self, raw: dict, motion: str, prefix: str,
                                 edit: Mapping) -> None:
        """``split_segment = i``: segment i becomes two of its kind meeting at its mid-time:
        a dwell or a constant velocity is unchanged (the second constant-velocity half
        starts where the first ends); a cam law becomes two rests-to-rest of the same law,
        each with half the time and half the lift (the slider rests at the middle).
        ``remove_segment = i``: drop segment i; its neighbour before it (the one after it,
        for the first) takes its time span, so that the segments stay contiguous.  New
        cells are written in the unit of the cell they come from (12 digits), and a time
        the two halves share is one cell copied, so they meet exactly."""
        field = f"{prefix}.segments"
        if "segments" not in raw:
            raise InputError(field, "knots", "this motion is given by knots; edit its knots")
        rows = raw["segments"]
        n = len(rows)
        key = "split_segment" if "split_segment" in edit else "remove_segment"
        i = edit[key]
        if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < n:
            raise InputError(field, i, f"{key} must be a segment index 0..{n - 1}")
        if key == "remove_segment":
            if n <= 1:
                raise InputError(field, n, "a motion needs at least 1 segment")
            if i > 0:
                rows[i - 1] = {**rows[i - 1], "t1": rows[i]["t1"]}
            else:
                rows[1] = {**rows[1], "t0": rows[0]["t0"]}
            del rows[i]
            return
        if n >= _MAX_KNOTS:
            raise InputError(field, n, f"at most {_MAX_KNOTS} segments")
        seg, row = self.rig.motions[motion].profile.segments[i], rows[i]
        where = f"{field}[{i}]"
        tm = _like(row["t0"], 0.5 * (seg.t0 + seg.t1), f"{where}.t0", "time")
        first, second = {**row, "t1": tm}, {**row, "t0": tm}
        kind = row.get("type", "cam" if "law" in row else None)
        if kind == "constant_velocity":
            tm_si = to_si(f"{where}.t0", tm, "time")
            second["x0"] = _like(row["x0"], seg.x0 + seg.v * (tm_si - seg.t0),
                                 f"{where}.x0", "length")
        elif kind == "cam":
            xm = _like(row["x0"], 0.5 * (seg.x0 + seg.x1), f"{where}.x0", "length")
            first["x1"], second["x0"] = xm, xm
        rows[i:i + 1] = [first, second]

    @staticmethod
    def _to_segments(raw: dict, prefix: str) -> None:
        """``to_segments = true``: the knot table as the equal motion of segments.

        Between two knots the motion is the quintic (rows [t, x, v, a], thesis eq. 2.13)
        or septic (rows with j) that meets the knots' values.  Where both knots are rests
        (v = a = 0, and j = 0 for a septic) that polynomial is x0 + (x1 - x0) s(u),
        u = (t - t0)/(t1 - t0), with s the 3-4-5 polynomial 10u^3 - 15u^4 + 6u^5 (the
        septic: the 4-5-6-7 polynomial 35u^4 - 84u^5 + 70u^6 - 20u^7), the unique one
        meeting those end conditions - the cam law of that name - and a dwell when
        x0 = x1.  So the conversion is exact, and possible only when every knot is a rest:
        the segment laws (the cam laws, dwells, constant velocity) cannot carry a
        knot's non-zero velocity or acceleration into the next segment (a constant
        velocity between rests is a dwell).  Otherwise the first knot that is not a rest
        is refused, by field.  Each segment cell is the text of its knot's cell (with the
        knot's unit), so the times and positions are the same numbers."""
        if "knots" not in raw:
            raise InputError(f"{prefix}.segments", "segments", "this motion is already given by segments")
        si = parse_knots(raw, prefix)          # validated as the config reads it
        width = si.shape[1]
        cols = "v, a" + (", j" if width == 5 else "")
        for i, row in enumerate(si):
            if np.any(row[2:] != 0.0):
                raise InputError(f"{prefix}.knots[{i}]", raw["knots"][i],
                                 f"is not a rest ({cols} = 0): only a knot motion whose every "
                                 "knot is a rest converts exactly to segments (the cam laws "
                                 "and dwells start and end at rest); keep it as knots")
        units = raw.get("knot_units")

        def cell(i, j):
            value = raw["knots"][i][j]
            if units is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
                return f"{value} {units[j]}"
            return value

        segments = []
        for i in range(len(si) - 1):
            times = {"t0": cell(i, 0), "t1": cell(i + 1, 0)}
            if si[i, 1] == si[i + 1, 1]:
                segments.append({"type": "dwell", **times, "x": cell(i, 1)})
            else:
                segments.append({"law": _REST_LAW[width], **times,
                                 "x0": cell(i, 1), "x1": cell(i + 1, 1)})
        del raw["knots"]
        raw.pop("knot_units", None)
        raw["segments"] = segments

    def _stretch(self, raw: dict, motion: str, prefix: str, period: object) -> None:
        """Scale the knot table to a new period with the same motion law: the time
        column by k = new/old period, v by 1/k, a by 1/k^2, j by 1/k^3 (x(t) -> x(t/k));
        each cell keeps its unit.  A segment motion: t0, t1 by k, constant velocities by
        1/k.  Knots edited in the same request are taken as typed; k is the ratio to the
        accepted motion's period."""
        value = parse_cell(period)
        if value in (None, ""):
            return
        new = to_si(f"{prefix}.period", value, "time")
        if new <= 0:
            raise InputError(f"{prefix}.period", value, "must be > 0 s")
        old = self.rig.motions[motion].profile.period     # the accepted motion's
        k = new / old
        if "knots" in raw:
            raw["knots"] = [[_scaled(c, k ** -p) for p, c in zip((-1, 0, 1, 2, 3), row)]
                            if isinstance(row, list) else row for row in raw["knots"]]
        else:   # segments: times by k, the constant velocities by 1/k
            raw["segments"] = [{key: _scaled(v, {"t0": k, "t1": k, "v": 1 / k}.get(key, 1.0))
                                for key, v in row.items()} if isinstance(row, dict) else row
                               for row in raw["segments"]]

    def _parse_edited(self, data: dict, motion: str) -> Rig:
        """The rig of ``data``, in which only ``motion`` differs from the accepted rig.

        :func:`parse_rig` of the whole mapping with that one motion: the validation of
        every command (the same functions, messages and field names), without parsing
        again the motions that did not change (the accepted rig's own specs are kept, in
        their order).  ``parse_rig(data)`` gives an equal rig (tested)."""
        one = {**data, "motions": {motion: data["motions"][motion]}}
        fresh = parse_rig(one, name=self.name, source=self.source)
        motions = {k: (fresh.motions[k] if k == motion else v)
                   for k, v in self.rig.motions.items()}
        return dataclasses.replace(fresh, motions=motions)

    def evaluate(self, motion: str, edit: Mapping[str, Any] | None = None,
                 preview: bool = False, seq: int | None = None) -> dict:
        """Apply ``edit`` to ``motion`` (if given), validate and analyse.

        The analysis is :func:`analyse_motion` with its defaults (as ``hymac analyse``)
        except that the step study of a singular motion is left to :meth:`findings`, so
        that the figures follow an edit quickly; the figures do not depend on it.

        ``preview=True`` (a knot being dragged): the edit is validated and accepted the
        same way, but analysed with ``exact=False`` - the same 360 samples of the motion
        and of the crank without the exact extremes of every drive, which are most of the
        analysis' time; the samples differ from the exact route's by the rounding of x
        near a dead centre, which that route splits about its knot (<= 1.5e-6 of a
        series' range, tests/app/test_preview.py), and at a sample on a knot a quantity
        that jumps there (the jerk) may take the other one-sided value - and the payload carries only
        what the plots draw (:meth:`_plot_payload`: no figures, verdict or editable
        fields).  The page sends the release of a drag without ``preview``: the figures it
        then shows are the exact ones of ``hymac analyse``.

        ``seq`` (the page's clock in microseconds when it sent the edit): an edit older
        than one already taken is not applied - ``{"superseded": True}`` is returned - so
        that two requests in flight (a drag sends its next position while the server
        works on the last) cannot apply out of order.

        Returns
        -------
        dict
            The design payload (samples, figures, verdict) of the new rig; ``revision``
            counts the accepted edits.

        Raises
        ------
        EditRejected
            When the edited rig fails validation; the session keeps its last valid rig.
        """
        if not isinstance(preview, bool):
            raise InputError("preview", preview, "must be true or false")
        if seq is not None and (isinstance(seq, bool) or not isinstance(seq, int)
                                or not 0 <= seq < 2 ** 53):
            raise InputError("seq", seq, "must be a whole number 0..2^53")
        options = {"step_study": False, "exact": not preview, "findings": not preview}
        with self._lock:
            motion = self._check_motion(motion)
            if seq is not None:
                if seq <= self._seq:
                    return {"motion": motion, "revision": self.revision, "superseded": True}
                self._seq = seq
            if edit:
                data = copy.deepcopy(self._accepted.data)
                try:
                    self._apply(data, motion, edit)
                    rig = self._parse_edited(data, motion)
                    analysis = analyse_motion(rig, rig.motions[motion], **options)
                except HymacError as exc:
                    raise EditRejected(exc) from None
                self._accepted = _Accepted(data, rig)
                self.revision += 1
            else:
                rig = self.rig
                analysis = analyse_motion(rig, rig.motions[motion], **options)
            if preview:
                return self._plot_payload(motion, analysis)
            return self._payload(motion, analysis)

    def findings(self, motion: str) -> dict:
        """The feasibility findings of ``motion`` on the accepted rig: the warnings exactly
        as ``hymac analyse`` prints them (step study included) and the timed markers.

        Returns
        -------
        dict
            ``{"motion", "revision", "warnings": [str], "markers": [{"time", "kind", "text"}]}``
        """
        with self._lock:
            motion = self._check_motion(motion)
            rig, revision = self.rig, self.revision
        m = analyse_motion(rig, rig.motions[motion])
        return {"motion": motion, "revision": revision, "warnings": list(m.warnings),
                "markers": _markers(rig, m)}

    def _current(self, motion: object) -> tuple[str, Rig, int]:
        with self._lock:
            return self._check_motion(motion), self.rig, self.revision

    def sizing(self, motion: str) -> dict:
        """:func:`hymac.app.checks.motor_sizing` of ``motion`` on the accepted rig, with
        ``motion`` and ``revision``."""
        motion, rig, revision = self._current(motion)
        return {"motion": motion, "revision": revision, **checks.motor_sizing(rig, motion)}

    def drive_sizing(self, motion: str, catalogue: str) -> dict:
        """:func:`hymac.app.checks.drive_sizing` of ``motion`` on the accepted rig, with
        ``motion`` and ``revision``."""
        motion, rig, revision = self._current(motion)
        return {"motion": motion, "revision": revision,
                **checks.drive_sizing(rig, motion, catalogue)}

    def simulate(self, motion: str, arrangement: str = "hybrid") -> dict:
        """:func:`hymac.app.checks.closed_loop` of ``motion`` on the accepted rig, with
        ``motion`` and ``revision``."""
        motion, rig, revision = self._current(motion)
        return {"motion": motion, "revision": revision,
                **checks.closed_loop(rig, motion, arrangement)}

    # ------------------------------------------------------------------ results
    def _plot_payload(self, motion: str, m: MotionAnalysis, wire: str = "f32") -> dict:
        """What the plots draw: the samples of the slider, the crank, every servo and
        constant-speed motor, the knots and the stroke (``"preview": True``).  The
        samples go as ``wire`` (:func:`~hymac.app.samples.jsonable`: float32 for a
        drag's preview), the knots exactly."""
        def sampled(a):
            return jsonable(a, wire)
        servo, csm, speeds = {}, {}, {}
        for name, res in m.arrangements.items():
            speeds[name] = res.constant_speed
            if res.servo is not None and name in SERVO_ARRANGEMENTS:
                servo[name] = {"speed": sampled(res.servo.speed),
                               "torque": sampled(res.servo.torque),
                               "power": sampled(res.servo.power)}
            if res.constant_speed_motor is not None:
                csm[name] = {"torque": sampled(res.constant_speed_motor.torque)}
        profile = m.spec.profile
        return {
            "motion": motion, "revision": self.revision, "preview": True,
            "output_unit": m.output_unit, "stroke": self.rig.linkage.stroke,
            "period_s": m.period,
            "knots": {"t": jsonable(profile.knot_times),
                      "x": jsonable(profile.evaluate(profile.knot_times).x)},
            "t": sampled(m.t), "x": sampled(m.x), "v": sampled(m.v), "a": sampled(m.a),
            "j": sampled(m.j),
            "crank": {"theta": sampled(m.theta), "omega": sampled(m.omega),
                      "alpha": sampled(m.alpha), "revolutions": m.revolutions},
            "servo": servo, "constant_speed_motor": csm, "constant_speed_rad_s": speeds,
        }

    def _payload(self, motion: str, m: MotionAnalysis) -> dict:
        """:meth:`_plot_payload` with the figures of ``hymac analyse``, the verdict, the
        editable fields and what the page's buttons need (``"preview": False``)."""
        rig = self.rig
        figures = comparison(m)
        hybrid = figures.get("hybrid", {})
        ratio = hybrid.get("peak_power_ratio")
        verdict = {"peak_power_ratio": ratio,
                   "rms_torque_ratio": hybrid.get("rms_torque_ratio"),
                   "pays_off": None if ratio is None else bool(ratio < 1.0)}
        return {
            **self._plot_payload(motion, m, "f64"), "preview": False,
            "motions": self.motion_names(), "rig": rig.name,
            "source": self.source, "saveable": self.save_path is not None,
            "save_path": None if self.save_path is None else str(self.save_path),
            "report_dir": None if self.export_dir is None else str(Path(self.export_dir) / "report"),
            "editable": self.editable(motion),
            "figures": figures, "verdict": verdict, "cam_formats": checks.cam_formats(),
        }

    # ------------------------------------------------------------------ saving
    def toml_text(self) -> str:
        """The accepted rig as TOML text (same schema as the file it came from)."""
        return dumps(self._accepted.data,
                     header=f"{self.name}: saved by 'hymac design' from {self.source}\n"
                            "(comments of the original file are not kept)")

    def write_report(self) -> Path:
        """Write the full report of ``hymac analyse`` for the accepted rig (every motion)
        into ``export_dir/report/`` (the only folder this writes).

        Returns
        -------
        Path
            The report's ``report.html``.

        Raises
        ------
        InputError
            When the session has no export folder (no ``--save-to``).
        """
        if self.export_dir is None:
            raise InputError("report", "no folder",
                             "start 'hymac design' with --save-to DIR to write the report there")
        return checks.write_report(self.rig, self.source, Path(self.export_dir))

    def export_cam_bytes(self, motion: str, fmt: str, slave: str = "servo",
                         arrangement: str = "hybrid") -> tuple[str, bytes, str]:
        """:func:`hymac.app.checks.cam_download` of ``motion`` on the accepted rig."""
        motion, rig, _ = self._current(motion)
        return checks.cam_download(rig, motion, fmt, slave, arrangement)

    def report_zip(self) -> tuple[str, bytes, str]:
        """:func:`hymac.app.checks.report_download` of the accepted rig."""
        return checks.report_download(self.rig, self.source, self.name)

    def save(self) -> Path:
        """Write the accepted rig to :attr:`save_path` (the only file this session writes).

        Raises
        ------
        InputError
            When the session has no save path.
        """
        if self.save_path is None:
            raise InputError("save", "no save path",
                             "start 'hymac design' with a CONFIG.toml or --save-to DIR to save")
        with self._lock:
            return atomic_write_text(Path(self.save_path), self.toml_text())


def _markers(rig: Rig, m: MotionAnalysis) -> list[dict]:
    """Feasibility findings with a time, to mark on the plots: dwell singularities,
    crank-speed steps at dead centres, jumps of x, v or a at the knots, crank reversals."""
    out = []
    for s in m.singularities:
        out.append({"time": s.time, "kind": "dwell singularity", "text": s.describe()})
    for s in dead_centre_speed_steps(m.spec.profile, rig.linkage):
        out.append({"time": s.time, "kind": "crank speed step", "text": s.describe()})
    for d in m.spec.profile.discontinuities():
        if d.order <= 2:
            what = ("position", "velocity", "acceleration")[d.order]
            out.append({"time": d.time, "kind": f"{what} jump",
                        "text": f"the slider {what} jumps at knot {d.knot_index}: "
                                f"{d.left:.6g} -> {d.right:.6g}"})
    w = np.asarray(m.omega, float)
    moving = np.nonzero(np.abs(w) > 1e-9 * max(1.0, float(np.max(np.abs(w)))))[0]
    signs = np.sign(w[moving])
    for k in np.nonzero(signs[1:] != signs[:-1])[0]:
        i = int(moving[k + 1])
        out.append({"time": float(m.t[i]), "kind": "crank reversal",
                    "text": f"the crank speed changes sign near t = {m.t[i] * 1e3:.4g} ms"})
    return out
