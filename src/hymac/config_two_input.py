"""TOML for two-input machines: a ``[five_bar]`` or a ``[seven_link]`` table, the two drives
and the designed motions (the ``[motions]`` schema of :mod:`hymac.config`).

::

    name = "hybrid press"
    [seven_link]                      # or [five_bar]
    ground = "300 mm"                 # A -> B
    crank1 = "80 mm"                  # constant-speed crank
    crank2 = "50 mm"                  # servo crank
    coupler1 = "320 mm"               # C -> E
    coupler2 = "260 mm"               # D -> E
    point = ["320 mm", "0 mm"]        # output point on coupler 1 (default: the joint E)
    assembly = 1                      # +1: E left of C -> D, -1: right
    crank1_start = "43 deg"           # constant-speed crank at the motion's first sample
    crank2_start = "23 deg"           # servo crank there (fixes the branch and the origin)
    mass_model = "full"               # or "lumped"
    gravity = "9.81 m/s^2"            # along -y; default 0 (a horizontal mechanism)
    rod = "450 mm"                    # seven_link only: rod P -> ram pin
    guide = "150 mm"                  # seven_link only: x of the vertical guide
    ram_mass = "40 kg"                # seven_link only
    output_angle = "90 deg"           # five_bar only: direction of the output coordinate
    [seven_link.masses.crank1]        # crank1, crank2, coupler1, coupler2 (and rod)
    mass = "3 kg"
    centre = 0.5                      # centroid along the link from its first joint
    inertia = "0.002 kg m^2"          # centroidal; default m L^2/12
    [constant_speed_drive]            # and [servo_drive]
    inertia = "0.01 kg m^2"
    reduction = 10                    # motor speed / crank speed
    [servo]                           # optional: the ac servo (hymac two-input --drive ac)
    motor = "Siemens 1FK7105-2AC7"    # a catalogue PMSM with its drive's cascade; the keys of
                                      # hymac.drives.machine_drives' [servo] but gear_ratio
                                      # (the servo runs at [servo_drive].reduction)
    [constant_drive]                  # optional: the induction motor on crank 1
    motor = "EX-IM 1.5 kW 4p (example)"
    supply = "mains"                  # or "inverter"; gear_ratio default rated / design speed
    [motions.press]                   # as in hymac.config
    ...
    [paths.loop]                      # five_bar only: a closed path for the output point
    period = "500 ms"                 # the constant-speed crank turns once a period
    points = [["120 mm", "180 mm"], ...]   # >= 4 points [x, y] (numbers: m) all the way
                                      # round; a last point repeating the first is dropped
    # points_file = "loop.csv"        # or: a CSV of x,y columns beside the TOML, in m or
                                      # the unit of its header: x_mm,y_mm or x [mm],y [mm]
    constant_speed = "600 rpm"        # optional: the motor speed instead of one turn a period
    crank1_start = "20 deg"           # optional: the cranks at the first sample (default the
    crank2_start = "115 deg"          # machine's); crank2_start picks the branch
    allow_branch_change = false       # optional: follow the path through a type-I singular
                                      # configuration onto the servo's other branch

A path and a motion may not share a name: ``hymac two-input --motion NAME`` selects either.

Every value is validated and unknown keys are refused with an
:class:`~hymac.errors.InputError` naming the field.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Mapping

from hymac._validate import (MAX_PERIOD, MIN_PERIOD, REDUCTION_RANGE, bounded, file_name,
                             foreign_character, physical, title)
from hymac.drives.machine_drives import parse_constant_drive, parse_servo_drive
from hymac.errors import InputError
from hymac.io import read_toml
from hymac.linkage.two_input.five_bar import FiveBar
from hymac.linkage.two_input.machine import Drive, TwoInputMachine
from hymac.linkage.two_input.masses import MASS_MODELS, LinkMass
from hymac.linkage.two_input.path import (MAX_PATH_POINTS, PATH_DEGREE, ClosedPath,
                                          PathSpec, check_spikes, checked_degree,
                                          checked_points)
from hymac.linkage.two_input.seven_link import SevenLinkPress
from hymac.motion.table import parse_motions
from hymac.tables import Table, as_written
from hymac.units import MAX_MAGNITUDE, UNIT_SIGNS, to_si

__all__ = ["parse_two_input", "load_two_input", "KINDS"]

KINDS = ("five_bar", "seven_link")
_LINKS = ("crank1", "crank2", "coupler1", "coupler2")


def _checked(field: str, build):
    """Build a parameter object, renaming the field of its InputError to the TOML path."""
    try:
        return build()
    except InputError as e:
        if e.field.startswith(field):
            raise
        raise InputError(f"{field}.{e.field}", e.value, e.constraint) from None


def _link_mass(sec: Table) -> LinkMass:
    lm = _checked(sec.path, lambda: LinkMass(sec.quantity("mass", "mass"),
                                             sec.quantity("centre", "ratio", 0.5),
                                             sec.quantity("inertia", "inertia", None)))
    sec.finish()
    physical(sec.name("mass"), lm.mass, "mass")
    if lm.inertia is not None:
        physical(sec.name("inertia"), lm.inertia, "link_inertia")
    return lm


def _drive(sec: Table) -> Drive:
    d = _checked(sec.path, lambda: Drive(sec.quantity("inertia", "inertia", 0.0),
                                         sec.quantity("reduction", "ratio", 1.0)))
    sec.finish()
    lo, hi = REDUCTION_RANGE
    bounded(sec.name("reduction"), d.reduction, lo, hi,
            "motor speed / crank speed: at most the slider-crank servo's gear ratio 1000, "
            "at least its reciprocal")
    physical(sec.name("inertia"), d.inertia, "shaft_inertia")
    return d


def _period(field: str, period: float | None, constant_speed: float | None = None,
            speed_field: str = "", reduction: float = 1.0) -> None:
    """Refuse a cycle shorter than :data:`MIN_PERIOD` (given as ``period`` [s], or as the
    constant-speed motor's ``constant_speed`` [rad/s] on a crank at ``reduction``, one
    crank turn a cycle)."""
    why = ("the slider-crank config's plausible bound: 6,000 cycles a minute, above the "
           "fastest presses; the torques grow as 1/period^2")
    slow = ("the slider-crank config's plausible bound: 0.6 cycles a minute, slower than any "
            "cyclic machine; the simulation's steps a cycle are bounded")
    if period is not None and period < MIN_PERIOD:
        raise InputError(field, period, f"must be >= {MIN_PERIOD * 1e3:g} ms ({why})")
    if period is not None and period > MAX_PERIOD:
        raise InputError(field, period, f"must be <= {MAX_PERIOD:g} s ({slow})")
    most = 2 * math.pi * reduction / MIN_PERIOD
    least = 2 * math.pi * reduction / MAX_PERIOD
    if constant_speed is not None and constant_speed > most:
        raise InputError(speed_field, constant_speed,
                         f"must be <= {most:.6g} rad/s, one crank turn in {MIN_PERIOD * 1e3:g} "
                         f"ms at the reduction {reduction:g} ({why})")
    if constant_speed is not None and constant_speed < least:
        raise InputError(speed_field, constant_speed,
                         f"must be >= {least:.6g} rad/s, one crank turn in {MAX_PERIOD:g} s at "
                         f"the reduction {reduction:g} ({slow})")


def _linkage(sec: Table, kind: str):
    masses = {}
    rod_mass = None
    if sec.has("masses"):
        ms = Table(sec.raw("masses"), sec.name("masses"))
        allowed = _LINKS + (("rod",) if kind == "seven_link" else ())
        for key in list(ms.data):
            if key not in allowed:
                raise InputError(ms.name(key), ms.data[key],
                                 f"unknown link; expected one of {', '.join(allowed)}")
            lm = _link_mass(Table(ms.raw(key), ms.name(key)))
            if key == "rod":
                rod_mass = lm
            else:
                masses[key] = lm
        ms.finish()
    point = sec.raw("point", None)
    if point is not None:
        if not isinstance(point, list) or len(point) != 2:
            raise InputError(sec.name("point"), point, "must be [along, across] lengths")
        point = tuple(to_si(f"{sec.name('point')}[{i}]", v, "length") for i, v in enumerate(point))
    assembly = sec.raw("assembly", 1)
    if assembly not in (1, -1) or isinstance(assembly, bool):
        raise InputError(sec.name("assembly"), assembly, "must be 1 or -1")
    model = sec.raw("mass_model", "full")
    if model not in MASS_MODELS:
        raise InputError(sec.name("mass_model"), model, f"must be one of {', '.join(MASS_MODELS)}")
    geo = {k: sec.quantity(k, "length") for k in ("ground",) + _LINKS}
    for k, v in geo.items():
        if v <= 0:
            raise InputError(sec.name(k), v, "must be > 0 m")
    angle = sec.quantity("output_angle", "angle", math.pi / 2) if kind == "five_bar" else math.pi / 2
    gravity = sec.quantity("gravity", "acceleration", 0.0)
    if gravity < 0:
        raise InputError(sec.name("gravity"), gravity, "must be >= 0 m/s^2 (it acts along -y)")
    physical(sec.name("gravity"), gravity, "gravity")
    loop = _checked(sec.path, lambda: FiveBar(**geo, point=point, assembly=assembly,
                                              output_angle=angle, masses=masses,
                                              mass_model=model, gravity=gravity))
    if kind == "five_bar":
        return loop
    rod, guide = sec.quantity("rod", "length"), sec.quantity("guide", "length", 0.0)
    ram = sec.quantity("ram_mass", "mass", 0.0)
    if ram >= 0:                            # a negative one: the press' own error
        physical(sec.name("ram_mass"), ram, "mass")
    return _checked(sec.path, lambda: SevenLinkPress(loop, rod, guide,
                                                     rod_mass or LinkMass(), ram))


def _path_points(sec: Table, base_dir: Path | None):
    """``points`` ([x, y] lengths) or ``points_file`` of a path table (a CSV of x, y
    columns, in metres or the unit of its header, :func:`_header_factors`),
    and how the user names each point (``points[k]``, or the file and its line) for the
    errors of :func:`~hymac.linkage.two_input.path.checked_points`."""
    import numpy as np
    if sec.has("points") == sec.has("points_file"):
        raise InputError(sec.name("points"), None, "give exactly one of points = [[x, y], ...] "
                         "or points_file = 'path.csv'")
    if sec.has("points"):
        pts = sec.raw("points")
        if not isinstance(pts, list) or not 4 <= len(pts) <= MAX_PATH_POINTS:
            raise InputError(sec.name("points"), type(pts).__name__ if not isinstance(pts, list)
                             else f"{len(pts)} points", f"must list 4 ... {MAX_PATH_POINTS} "
                             "points [x, y]")
        out = []
        for i, p in enumerate(pts):
            if not isinstance(p, list) or len(p) != 2:
                raise InputError(f"{sec.name('points')}[{i}]", p, "must be [x, y]")
            out.append([to_si(f"{sec.name('points')}[{i}][{j}]", v, "length")
                        for j, v in enumerate(p)])
        return np.array(out), [f"points[{i}]" for i in range(len(out))]
    from hymac.io import read_text
    name = sec.raw("points_file")
    if not isinstance(name, str):
        raise InputError(sec.name("points_file"), name, "must be a file name")
    p = Path(name)
    if base_dir is not None and not p.is_absolute():
        p = Path(base_dir) / p
    field = sec.name("points_file")
    rows, factors, lines = [], None, []
    for k, line in enumerate(read_text(field, p).splitlines()):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in line.split(",")]
        at = f"{p.name}, line {k + 1}"
        bad = foreign_character(line, UNIT_SIGNS)
        if bad is not None:                   # float() reads full-width digits as digits
            raise InputError(field, at, f"contains the character {bad!r} (U+{ord(bad):04X}): "
                             "a points CSV is ASCII (digits 0-9)")
        try:
            row = [float(c) for c in cells]
        except ValueError:
            if not rows and factors is None:     # one header line before the numbers
                factors = _header_factors(field, at, cells)
                continue
            raise InputError(field, at, "must hold two numbers x, y a line"
                             + _excerpt(line)) from None
        if len(row) != 2 or not all(math.isfinite(v) for v in row):
            raise InputError(field, at, "must hold two finite numbers x, y a line"
                             + _excerpt(line))
        scale = factors or (1.0, 1.0)
        row = [v * f for v, f in zip(row, scale)]
        for axis, v, cell in zip("xy", row, cells):
            if not abs(v) <= MAX_MAGNITUDE:
                raise InputError(field, at, f"{axis} = {cell} is beyond any machine "
                                 f"(|value| > {MAX_MAGNITUDE:g} in SI, m): the path's "
                                 "lengths would overflow double precision")
        rows.append(row)
        lines.append(at)
        if len(rows) > MAX_PATH_POINTS + 1:       # + a closing point repeating the first
            raise InputError(field, str(p), f"holds more than {MAX_PATH_POINTS} points")
    return np.array(rows).reshape(-1, 2), lines


#: The header forms of a path CSV (the unit of each column; no header or ``x,y``: metres).
HEADER_FORMS = ("x,y", "x_<unit>,y_<unit>", "x [<unit>],y [<unit>]", "x (<unit>),y (<unit>)")
_HEADER_CELL = re.compile(r"^\s*([xy])\s*(?:_\s*(?P<u1>[^\s\[\]()]+)|\[\s*(?P<u2>[^\]]+?)\s*\]"
                          r"|\(\s*(?P<u3>[^)]+?)\s*\))?\s*$", re.IGNORECASE)


def _excerpt(line: str) -> str:
    """What an error says of a points-CSV line that is neither x, y numbers nor a known
    header: its number of comma-separated cells, never its content -- a file that did not
    parse as points is not echoed (``points_file = "/etc/hostname"`` printed the host's
    name; ``"/etc/shadow"`` would print a hash), whatever its characters."""
    n = len(line.split(","))
    return (f" (the line is not shown: a points file's content is never echoed; it has "
            f"{n} comma-separated cell{'' if n == 1 else 's'})")


def _header_factors(field: str, at: str, cells: list[str]) -> tuple[float, float]:
    """The SI factors of the x and y columns of a path CSV from its header line (one of
    :data:`HEADER_FORMS`: ``x_mm,y_mm``, ``x [mm],y [mm]``, ``x (in),y (in)``, ``x,y`` in
    metres), the units read by :func:`hymac.units.to_si`; any other header is refused,
    naming it and the forms accepted."""
    forms = ", ".join(repr(f) for f in HEADER_FORMS)
    cols = [c.strip().strip('"').strip("'") for c in cells]
    matches = [_HEADER_CELL.match(c) for c in cols]
    if len(cols) != 2 or not all(matches) or [m.group(1).lower() for m in matches] != ["x", "y"]:
        raise InputError(field, at, "is not a header this reader knows: a header line names "
                         f"the columns x then y with their length unit, one of {forms} (no "
                         "header, or 'x,y': metres); the file should be a CSV of x, y "
                         "points" + _excerpt(",".join(cells)))
    out = []
    for c, m in zip(cols, matches):
        unit = m.group("u1") or m.group("u2") or m.group("u3")
        out.append(1.0 if unit is None else to_si(f"{field} ({at}, column {c!r})",
                                                  f"1 {unit}", "length"))
    return out[0], out[1]


def _paths(top: Table, kind: str, motions, base_dir: Path | None, linkage=None) -> dict:
    raw = top.raw("paths", None)
    if raw is None:
        return {}
    ps = Table(raw, "paths")
    if kind != "five_bar":
        raise InputError("paths", list(ps.data), "paths are for a [five_bar]'s coupler point "
                         "(the press' ram moves on its guide: give it a motion)")
    out = {}
    for key in list(ps.data):
        file_name("[paths] key", key)         # it names the path's output files
        if key in motions:
            raise InputError(ps.name(key), key, "is also the name of a motion: rename one")
        sec = Table(ps.raw(key), ps.name(key))
        pts, where = _path_points(sec, base_dir)
        field = sec.name("points_file" if sec.has("points_file") else "points")
        degree = checked_degree(sec.raw("degree", PATH_DEGREE), sec.name("degree"))
        try:
            pts = checked_points(pts, where)
            if linkage is not None:
                _check_reach(linkage, kind, pts, where[:len(pts)], field)
            check_spikes(pts, where[:len(pts)])
            path = ClosedPath(pts, tuple(where[:len(pts)]), degree)
        except InputError as e:                 # its own field is "path"
            if e.field != "path":
                raise
            raise InputError(field, e.value, e.constraint) from None
        spec = _checked(sec.path, lambda: PathSpec(
            key, path, sec.quantity("period", "time"),
            sec.quantity("constant_speed", "angular_speed", None),
            _start_angle(sec, "crank1_start", None),
            _start_angle(sec, "crank2_start", None),
            sec.raw("allow_branch_change", False)))
        sec.finish()
        out[key] = spec
    ps.finish()
    return out


def _mm(v: float) -> str:
    return f"{v * 1e3:.6g} mm"


def _check_reach(linkage, kind: str, points, where, field: str) -> None:
    """Refuse the first point of a path that the five-bar's coupler point cannot reach in
    any configuration (:meth:`~hymac.linkage.two_input.five_bar.FiveBar.point_reach`),
    naming it as the user did (``p.csv, line 12``), where it is and which dyad falls
    short: before the path follower, which would otherwise meet it as a singular
    configuration somewhere along the path."""
    import numpy as np
    reached, ap, be = linkage.point_reach(points.T)
    if bool(np.all(reached)):
        return
    k = int(np.argmin(reached))
    x, y = points[k]
    p, h = linkage.point_offsets
    r = math.hypot(p, h)
    a1, a2, b2 = linkage.crank1, linkage.crank2, linkage.coupler2
    what = f"the point ({x * 1e3:.6g}, {y * 1e3:.6g}) mm is out of the {kind}'s reach: "
    if not np.isfinite(be[k]):
        why = (f"it is {_mm(ap[k])} from the crank pivot A, and the output point P, "
               f"{_mm(r)} from the crank pin C, can be only {_mm(abs(a1 - r))} ... "
               f"{_mm(a1 + r)} from A "
               f"({kind}.crank1 = {_mm(a1)})")
    else:
        why = (f"with crank 1 at either angle that puts P there, the couplers' joint E is "
               f"(at best) {_mm(be[k])} from the servo pivot B, outside the servo dyad's "
               f"reach {_mm(abs(a2 - b2))} ... {_mm(a2 + b2)} (|{kind}.crank2 -+ "
               f"{kind}.coupler2|)")
    raise InputError(field, where[k], what + why + "; a stray point? (or the path is for "
                     "another machine)")


def _not_assembled(linkage, kind: str, q1: float, q2: float) -> InputError:
    """Why the linkage does not assemble at the start angles, by the reach of each dyad:
    the loop's couplers must span the crank pins' distance ``|CD|``,
    ``|b1 - b2| <= |CD| <= b1 + b2``; the press' rod must reach its guide line from its
    upper pin P, ``|P_x - x_g| <= c``.  The error names the lengths that fail."""
    loop = getattr(linkage, "loop", linkage)
    at = (f"at {kind}.crank1_start = {math.degrees(q1):.6g} deg and {kind}.crank2_start = "
          f"{math.degrees(q2):.6g} deg")
    cx, cy = loop.crank1 * math.cos(q1), loop.crank1 * math.sin(q1)
    dx, dy = loop.ground + loop.crank2 * math.cos(q2), loop.crank2 * math.sin(q2)
    span = math.hypot(dx - cx, dy - cy)
    b1, b2 = loop.coupler1, loop.coupler2
    if span > b1 + b2:
        return InputError(f"{kind}.coupler1 + {kind}.coupler2", _mm(b1 + b2),
                          f"must reach across the crank pins C, D, {_mm(span)} apart {at} "
                          f"(the loop cannot close; or shorten {kind}.ground, "
                          f"{kind}.crank1, {kind}.crank2, or change the start angles)")
    if span < abs(b1 - b2):
        return InputError(f"{kind}.coupler1 - {kind}.coupler2", _mm(abs(b1 - b2)),
                          f"must not exceed the crank pins' distance {_mm(span)} {at} in "
                          "magnitude (the shorter coupler cannot reach round to the other's "
                          "end: the loop cannot close)")
    rod = getattr(linkage, "rod", None)
    if rod is not None:
        px = float(loop.state(q1, q2).points[loop.output_point][0][0])
        gap = abs(px - linkage.guide)
        if gap > rod:
            return InputError(f"{kind}.rod", _mm(rod),
                              f"must reach the guide line x = {kind}.guide = "
                              f"{_mm(linkage.guide)} from the rod's upper pin at x = "
                              f"{_mm(px)} {at}, {_mm(gap)} away (a longer rod, or the guide "
                              "nearer)")
    return InputError(f"{kind}.crank2_start", round(math.degrees(q2), 6),
                      f"the linkage does not assemble with crank1 at {math.degrees(q1):.6g} "
                      "deg and crank2 there [deg]")


#: Largest start angle of a crank, in turns either way (any angle has an equivalent there).
MAX_START_TURNS = 1.0


def _start_angle(sec, key, default=...):
    """The crank angle ``key`` of ``sec`` [rad] within :data:`MAX_START_TURNS` turns either
    way (``"1e30 deg"`` is refused: its sine and cosine are round-off), the value shown as
    written."""
    value = sec.quantity(key, "angle", default)
    if value is not None and not abs(value) <= MAX_START_TURNS * 2.0 * math.pi:
        raise InputError(sec.name(key), sec.raw(key),
                         f"must lie within +-{360 * MAX_START_TURNS:g} deg (one turn either "
                         "way; any start angle has an equivalent there)")
    return value


@as_written
def parse_two_input(data: Mapping[str, Any], name: str = "machine",
                    source: str = "", base_dir: Path | None = None) -> TwoInputMachine:
    """Build a :class:`TwoInputMachine` from a parsed TOML mapping (module docstring; a rig
    mapping is the differential machine, :func:`_differential_machine`)."""
    top = Table(data, "")
    if (top.has("slider_crank") or top.has("four_bar")) and not any(top.has(k) for k in KINDS):
        return _differential_machine(data, name, source)
    present = [k for k in KINDS if top.has(k)]
    if len(present) != 1:
        raise InputError("linkage", present or None,
                         "give exactly one of a [five_bar] or a [seven_link] table")
    kind = present[0]
    sec = Table(top.raw(kind), kind)
    linkage = _linkage(sec, kind)
    q1s = _start_angle(sec, "crank1_start", 0.0)
    q2s = _start_angle(sec, "crank2_start")
    sec.finish()
    cs = _drive(Table(top.raw("constant_speed_drive", {}), "constant_speed_drive"))
    sv = _drive(Table(top.raw("servo_drive", {}), "servo_drive"))
    motions = parse_motions(top.raw("motions"), "motions") if top.has("motions") or \
        not top.has("paths") else {}
    paths = _paths(top, kind, motions, base_dir, linkage)
    for key, spec in motions.items():
        _period(f"motions.{key}.period", spec.profile.period, spec.constant_speed,
                f"motions.{key}.constant_speed", cs.reduction)
    for key, spec in paths.items():
        _period(f"paths.{key}.period", spec.period, spec.constant_speed,
                f"paths.{key}.constant_speed", cs.reduction)
    servo_spec, constant_spec = _ac_drives(top)
    given = top.raw("name", None)               # default: the file's stem
    machine_name = name if given is None else title("name", given)
    top.finish()
    if not bool(linkage.assembles(q1s, q2s)):
        raise _not_assembled(linkage, kind, q1s, q2s)
    return TwoInputMachine(machine_name, kind, linkage, cs, sv, q1s, q2s, motions, source, paths,
                           servo_spec, constant_spec)


def _ac_drives(top: Table):
    """The ``[servo]`` and ``[constant_drive]`` tables of the ac closed loop (None where
    absent), read by the slider-crank rig's parsers; ``kind`` defaults to the ac kinds
    (``cascade``, ``induction``) and the dc servo is refused (the dc model takes its motors
    from ``--motors``), as is a servo ``gear_ratio`` (the servo runs at the machine's
    ``[servo_drive].reduction``); ``[constant_drive] kind = "dc"`` is the mixed machine: the
    PMSM cascade with the thesis' dc shunt motor (:mod:`hymac.simulation.two_input_ac`)."""
    out = []
    for key, kind, thesis in (("servo", "cascade", "pd"), ("constant_drive", "induction", "dc")):
        raw = top.raw(key, None)
        if raw is None:
            out.append(None)
            continue
        if not isinstance(raw, Mapping):
            raise InputError(key, raw, "must be a table")
        if raw.get("kind", kind) == thesis and key == "servo":
            raise InputError(f"{key}.kind", thesis, f"must be '{kind}': the table describes the "
                             "ac closed loop (hymac two-input --drive ac); the thesis' dc motors "
                             "are --drive dc with --motors RIG")
        if key == "servo" and "gear_ratio" in raw:
            raise InputError("servo.gear_ratio", raw["gear_ratio"], "is the machine's "
                             "[servo_drive].reduction for a two-input machine; give it there")
        table = {"kind": kind, **raw}
        out.append(parse_servo_drive(table) if key == "servo" else parse_constant_drive(table))
    return out                  # ConstantDrive bounds its gear ratio and flywheel


def _differential_machine(data: Mapping[str, Any], name: str, source: str) -> TwoInputMachine:
    """A rig TOML (``[slider_crank]`` or ``[four_bar]``, ``[differential]``, the motors and
    motions of :mod:`hymac.config`) as the two-input machine of kind ``"differential"``
    (:func:`hymac.linkage.two_input.differential.differential_machine`); an optional
    ``[two_input]`` table sets ``arrangement = "hybrid"`` (default) or ``"reversed"``."""
    from hymac.config import parse_rig
    from hymac.linkage.two_input.differential import differential_machine
    rest = dict(data)
    extra = Table(rest.pop("two_input", {}), "two_input")
    arrangement = extra.raw("arrangement", "hybrid")
    extra.finish()
    rig = parse_rig(rest, name=name, source=source)
    try:
        return differential_machine(rig, arrangement)
    except InputError as e:
        if e.field != "arrangement":
            raise
        raise InputError("two_input.arrangement", e.value, e.constraint) from None


#: The two-input machine bundled with hymac (``hymac two-input`` without a CONFIG).
BUNDLED_MACHINE = "seven-link-press.toml"


def load_two_input(path: str | Path | None = None) -> TwoInputMachine:
    """Load a two-input machine from a TOML file, or the bundled seven-link press
    (:data:`BUNDLED_MACHINE`) when ``path`` is None (an :class:`InputError` on any problem)."""
    if path is None:
        from hymac.io import read_bundled_toml
        data, _ = read_bundled_toml("config", BUNDLED_MACHINE)
        return parse_two_input(data, name="seven-link press",
                               source=f"(bundled) {BUNDLED_MACHINE}")
    p = Path(path)
    data, _ = read_toml("config", p)              # UTF-8, size-checked, named errors
    return parse_two_input(data, name=p.stem, source=str(p), base_dir=p.parent)
