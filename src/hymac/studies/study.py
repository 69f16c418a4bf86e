"""Study files: which config fields a sweep or an optimisation varies, over which ranges,
and how designs are drawn (thesis 2.3: boundary values "changed manually with guesses";
9.2: J_a, 2 J_a, 3 J_a; 9.3: other gear ratios).

Schema (TOML; examples in ``studies/`` of what ``hymac examples`` copies)::

    [study]
    name = "rr-gear-ratios"      # label of outputs and the folder under hymac-out/<command>/
                                 # without --out: letters, digits, _ . - (no path, no '..')
    config = "rig.toml"          # rig TOML, relative to the study file; omit = bundled thesis rig
    motion = "rr"                # key of [motions] (two-input: or of a five-bar's [paths])
    arrangement = "hybrid"       # hybrid | programmable | reversed
    kind = "inverse"             # inverse (analysis) | simulation (closed loop, sweeps only)
                                 # | two_input (a [five_bar]/[seven_link] machine TOML)
    points = 360                 # samples per cycle of the inverse analysis
    chunk_size = 2000            # designs per chunk (one task, one Parquet file)
    cycles = 3                   # simulation: cycles from rest; the last one is evaluated
    command = "cam"              # simulation: "cam" (indexed by the constant-speed motor
                                 # angle, as on the rig) or "time" (the thesis' model)

    [sampling]                   # sweeps
    method = "grid"              # grid | random | lhs (scipy.stats.qmc Latin hypercube)
    samples = 1000               # random / lhs
    seed = 1

    [[parameter]]                # one per varied field
    field = "differential.basic_ratio"   # dotted path into the rig TOML; lists by [i]
    low = 0.6
    high = 0.85
    num = 11                     # grid points (grid only)
    scale = "linear"             # or "log"
    # values = [0.029, 0.058, 0.087]   # instead of low/high: explicit values (grid only)

    [[tie]]                      # a field that follows another: value = scale * follows + offset
    field = "motions.rr.knots[3][0]"
    follows = "motions.rr.knots[2][0]"
    offset = 0.05                # keeps the 50 ms constant-velocity segment

    [outputs]                    # summary figures of a sweep
    maps = [["differential.basic_ratio", "differential.belt_ratio"]]
    pareto = [["servo_peak_power_W", "constant_power_max_W"]]

Values are in the units the config uses for the field (SI numbers; a string with a unit in
the base config is replaced by the SI number).  Field paths address numbers of the rig
mapping: ``differential.basic_ratio``, ``motions.rr.knots[1][3]``, ``gains.rr.Kg2``,
``slider_crank.crank_radius``, ``constant_speed_motor.inertia`` (the flywheel on the
constant-speed line) ...

``kind = "two_input"``: ``config`` names a two-input machine (:mod:`hymac.config_two_input`)
and its fields are varied: ``seven_link.crank2``, ``five_bar.coupler1``,
``seven_link.crank1_start`` (the phase between the cranks) ...; a unit string of the base
at a varied field becomes its SI number.  More ``[study]`` keys set the constraints:
``transmission_min = "30 deg"`` (least angle between the couplers, type II),
``leverage_min = 0.1`` (least ``|du/dq2|`` as a share of its peak, the servo's dead
centre; a path that takes the servo through its type-I singularity, as the bundled
five-bar path does by design, needs ``leverage_min = 0``:
``examples/studies/five-bar-path-design.toml``), and for the press ``rod_transmission_min = "30 deg"`` (least angle between the rod
and the guide's normal: 0 with the rod perpendicular to the guide, the torques unbounded);
rows: :func:`hymac.studies.two_input_design.design_row`.  ``motion`` may name a
five-bar's ``[paths]`` entry (path mode), and the files the machine names (a path's
``points_file``) are read beside the machine TOML.  A rig TOML as ``config`` is the
differential machine (:func:`hymac.linkage.two_input.differential.differential_machine`):
its fields (``differential.basic_ratio`` ...) are varied, the transmission angle is the
slider-crank's, and ``leverage_min = 0`` lets the crank pass its dead centres.  The optimiser reads ``[[parameter]]`` as its free variables (bounds
``low``/``high``) and its own ``[optimise]`` table (:mod:`hymac.studies.optimise`).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hymac._validate import COMMAND_LIMITS, COUNT_LIMITS, MAX_DESIGNS, file_name
from hymac.errors import InputError
from hymac.io import parse_toml, read_bundled_text, read_text, read_toml
from hymac.tables import refuse_unknown

__all__ = ["Parameter", "Tie", "Study", "load_study", "parse_study", "parse_design", "design_matrix",
           "get_field", "set_field", "apply_design", "design_column", "base_number",
           "profile_flags", "KINDS", "SAMPLING", "ARRANGEMENTS"]

KINDS = ("inverse", "simulation", "two_input")
#: Version of the rows a study produces (their columns and meaning); part of the fingerprint,
#: so chunks written by an older hymac are never mixed with new ones on a resume.  4: a
#: slider-crank design with a crank speed jump carries ``hymac analyse``'s servo energies;
#: 5: so does a design with a dwell singularity.
ROW_VERSION = 5
SAMPLING = ("grid", "random", "lhs")
ARRANGEMENTS = ("hybrid", "programmable", "reversed")
_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


def _split(path: str, where: str) -> list:
    keys: list = []
    for part in path.split("."):
        m = _PART.match(part)
        if not m:
            raise InputError(where, path, "must be a dotted field path such as "
                             "'differential.basic_ratio' or 'motions.rr.knots[1][3]'")
        keys.append(m.group(1))
        keys += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return keys


def get_field(mapping: Mapping, path: str, where: str = "field"):
    """The value at ``path`` of a rig mapping (InputError naming ``where`` if absent)."""
    node: Any = mapping
    for k in _split(path, where):
        try:
            node = node[k]
        except (KeyError, IndexError, TypeError):
            raise InputError(where, path, f"does not exist in the rig config (no {k!r})") from None
    return node


def set_field(mapping: dict, path: str, value: float) -> None:
    """Set the number at ``path`` in place (the path must exist)."""
    keys = _split(path, "field")
    node: Any = mapping
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = float(value)


@dataclass(frozen=True)
class Parameter:
    """One varied field: range ``[low, high]`` (``num`` grid points, linear or log) or
    explicit ``values``."""

    field: str
    low: float | None = None
    high: float | None = None
    num: int | None = None
    scale: str = "linear"
    values: tuple | None = None

    def grid(self) -> np.ndarray:
        if self.values is not None:
            return np.asarray(self.values, float)
        if self.scale == "log":
            return np.geomspace(self.low, self.high, self.num)
        return np.linspace(self.low, self.high, self.num)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Map samples in [0, 1] onto the range."""
        if self.scale == "log":
            return np.exp(np.log(self.low) + u * (np.log(self.high) - np.log(self.low)))
        return self.low + u * (self.high - self.low)


@dataclass(frozen=True)
class Tie:
    """``field = scale * follows + offset`` for every design."""

    field: str
    follows: str
    scale: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Study:
    """A parsed study file (schema in the module docstring)."""

    name: str
    base: Mapping = field(repr=False)
    config_source: str
    motion: str
    arrangement: str
    kind: str
    points: int
    chunk_size: int
    cycles: int
    command: str
    method: str
    samples: int | None
    seed: int
    parameters: tuple
    ties: tuple = ()
    maps: tuple = ()
    pareto: tuple = ()
    optimise: Mapping = field(default_factory=dict, repr=False)
    text: str = field(default="", repr=False)
    margins: Mapping = field(default_factory=dict)

    @property
    def fields(self) -> list[str]:
        return [p.field for p in self.parameters]

    @property
    def config_dir(self) -> Path | None:
        """The folder of the config file, where the files it names are read (None: the
        bundled rig)."""
        return _config_dir(self.config_source)

    def fingerprint(self) -> str:
        """Hash of everything that decides the designs and their figures (not the name)."""
        key = {"rows": ROW_VERSION, "base": self.base, "motion": self.motion, "arrangement": self.arrangement,
               "kind": self.kind, "points": self.points, "chunk_size": self.chunk_size,
               "cycles": self.cycles, "command": self.command, "method": self.method, "samples": self.samples,
               "seed": self.seed, "parameters": [p.__dict__ for p in self.parameters],
               "ties": [t.__dict__ for t in self.ties]}
        if self.margins:
            key["margins"] = dict(self.margins)
        return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:16]


#: Most samples a cycle of a design's analysis: (slider-crank, two-input), the limits of
#: ``hymac analyse --points`` and ``hymac two-input --points``; a study refuses more at once
#: rather than letting every design fail.
_MAX_POINTS = (COUNT_LIMITS["--points"][1], COMMAND_LIMITS[("two-input", "--points")][1])


def _number(sec: Mapping, key: str, where: str, default=..., minimum=None, integer=False,
            maximum=None):
    if key not in sec:
        if default is ...:
            raise InputError(f"{where}.{key}", None, "is required but missing")
        return default
    v = sec[key]
    ok = isinstance(v, int) if integer else isinstance(v, (int, float))
    if isinstance(v, bool) or not ok or not np.isfinite(v):
        raise InputError(f"{where}.{key}", v, "must be a " + ("whole number" if integer else "finite number"))
    if minimum is not None and v < minimum:
        raise InputError(f"{where}.{key}", v, f"must be >= {minimum}")
    if maximum is not None and v > maximum:
        raise InputError(f"{where}.{key}", v, f"must be <= {maximum:,}")
    return v


def _pairs(outs: Mapping, key: str) -> tuple[tuple[str, str], ...]:
    """``outputs.<key>``: a list of pairs of names."""
    v = outs.get(key, [])
    if not isinstance(v, list):
        raise InputError(f"outputs.{key}", v, "must be a list of [name, name] pairs")
    for i, m in enumerate(v):
        if not (isinstance(m, list) and len(m) == 2 and all(isinstance(f, str) for f in m)):
            raise InputError(f"outputs.{key}[{i}]", m, "must be a pair of names [name, name]")
    return tuple(tuple(m) for m in v)


_check_keys = refuse_unknown      # the one unknown-key rule of every file kind


def _parameter(p: Mapping, i: int, base: Mapping, method: str, kind: str = "inverse",
               base_dir: Path | None = None) -> Parameter:
    where = f"parameter[{i}]"
    _check_keys(p, ("field", "low", "high", "num", "scale", "values"), where)
    if "field" not in p or not isinstance(p["field"], str):
        raise InputError(f"{where}.field", p.get("field"), "must name a config field")
    fld = p["field"]
    current = _existing_or_optional(base, fld, f"{where}.field", kind, base_dir)
    if current is not None and (isinstance(current, (bool, Mapping, list))
                                or not isinstance(current, (int, float, str))):
        raise InputError(f"{where}.field", fld, "must address a number of the rig config")
    scale = p.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise InputError(f"{where}.scale", scale, "must be 'linear' or 'log'")
    if "values" in p:
        vals = p["values"]
        if method != "grid":
            raise InputError(f"{where}.values", vals, "explicit values need sampling.method = 'grid'")
        if not isinstance(vals, list) or not vals or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            raise InputError(f"{where}.values", vals, "must be a non-empty list of numbers")
        return Parameter(fld, values=tuple(float(v) for v in vals), scale=scale)
    low, high = _number(p, "low", where), _number(p, "high", where)
    if not high > low:
        raise InputError(f"{where}.high", high, f"must exceed low = {low:g}")
    if scale == "log" and low <= 0:
        raise InputError(f"{where}.low", low, "must be > 0 for scale = 'log'")
    num = _number(p, "num", where, None if method != "grid" else ..., 2, integer=True)
    return Parameter(fld, float(low), float(high), num, scale)


def _existing_or_optional(base: Mapping, path: str, where: str, kind: str = "inverse",
                          base_dir: Path | None = None):
    """The value at ``path``, or None when only the last key is absent from an existing table
    (an optional config key such as ``motions.rr.constant_speed``; the config validates it
    when each design is parsed, and refuses keys it does not know)."""
    try:
        return get_field(base, path, where)
    except InputError:
        keys = _split(path, where)
        parent = get_field(base, ".".join(path.split(".")[:-1]), where) if "." in path else base
        if isinstance(keys[-1], str) and isinstance(parent, Mapping) and "[" not in path.split(".")[-1]:
            _known_key(base, path, where, kind, base_dir)
            return None
        raise


def _config_dir(source: str) -> Path | None:
    """The folder of a config ``source`` (None for the bundled rig)."""
    return None if source.startswith("(bundled)") else Path(source).parent


def _parser(kind: str):
    """The config parser of a study kind: the rig's, or the two-input machine's."""
    if kind == "two_input":
        from hymac.config_two_input import parse_two_input
        return parse_two_input
    from hymac.config import parse_rig
    return parse_rig


def parse_design(study: "Study", mapping: Mapping):
    """The machine of one design's config ``mapping`` (:func:`apply_design`), parsed by the
    study kind's own config parser (a two-input machine's files read beside its TOML).

    Raises
    ------
    hymac.errors.InputError
        Every check of the config, naming the field, the value and the constraint.
    """
    if study.kind == "two_input":
        return _parser(study.kind)(mapping, source=study.config_source,
                                   base_dir=study.config_dir)
    return _parser(study.kind)(mapping, source=study.config_source)


def _known_key(base: Mapping, path: str, where: str, kind: str = "inverse",
               base_dir: Path | None = None) -> None:
    """Refuse an absent key the config would refuse as unknown (a trial parse with it set;
    ``base_dir``: where a two-input machine's files are read)."""
    trial = copy.deepcopy(dict(base))
    set_field(trial, path, 1.0)
    try:
        if kind == "two_input":
            _parser(kind)(trial, base_dir=base_dir)
        else:
            _parser(kind)(trial)
    except InputError as exc:
        if exc.field == path and exc.constraint.startswith("unknown key"):
            raise InputError(where, path, "is not a field of the rig config: " + exc.constraint) from None


def parse_study(data: Mapping, base_dir: Path | None = None, text: str = "",
                optimiser: bool = False) -> Study:
    """Build a :class:`Study` from a parsed study mapping (``base_dir``: where relative
    config paths start).  ``optimiser``: the file drives :mod:`hymac.studies.optimise`
    (``[sampling]`` and ``[outputs]`` are then not used)."""
    _check_keys(data, ("study", "sampling", "parameter", "tie", "outputs", "optimise"), "")
    if not optimiser and "optimise" in data and "sampling" not in data:
        raise InputError("optimise", "table present", "this is an optimisation study: run it "
                         "with `hymac optimise` (a sweep needs a [sampling] table)")
    if optimiser and "sampling" in data and "optimise" not in data:
        raise InputError("sampling", "table present", "this is a sweep study: run it with "
                         "`hymac sweep` (an optimisation reads [optimise] and the bounds)")
    st = data.get("study", {})
    _check_keys(st, ("name", "config", "motion", "arrangement", "kind", "points", "chunk_size",
                     "cycles", "command", "transmission_min", "leverage_min",
                     "rod_transmission_min"), "study")
    # the name titles the report and, without --out, is the output folder under
    # hymac-out/<command>/: one file name, as the keys of [motions] (no path, no '..')
    name = file_name("study.name", st.get("name", "study"))
    kind = st.get("kind", "inverse")
    if kind not in KINDS:
        raise InputError("study.kind", kind, f"must be one of {', '.join(KINDS)}")
    if kind != "two_input":
        for k in ("transmission_min", "leverage_min", "rod_transmission_min"):
            if k in st:
                raise InputError(f"study.{k}", st[k], "is a margin of kind = 'two_input' studies")
    command = st.get("command", "cam")
    if command not in ("cam", "time"):
        raise InputError("study.command", command, "must be 'cam' or 'time'")
    if "config" in st:
        p = Path(st["config"])
        if base_dir is not None and not p.is_absolute():
            p = Path(base_dir) / p
        source, cfg_text = str(p), read_text("study.config", p)
    elif kind == "two_input":
        raise InputError("study.config", None, "a two-input study names its machine TOML "
                         "(a [five_bar] or [seven_link] config, e.g. '../seven-link-press.toml')")
    else:
        source = "(bundled) thesis-rig.toml"
        cfg_text = read_bundled_text("thesis-rig.toml")
    base = parse_toml("study.config", source, cfg_text)
    # the base must be valid; a two-input machine's files (a path's points_file) are read
    # beside the machine TOML, as `hymac two-input` reads them
    rig = (_parser(kind)(copy.deepcopy(base), source=source, base_dir=_config_dir(source))
           if kind == "two_input" else _parser(kind)(copy.deepcopy(base), source=source))
    # the motion: a key of [motions], or (two-input, a five-bar) of [paths]
    known = list(rig.motions) + list(getattr(rig, "paths", {}) or {})
    if not known:
        raise InputError("study.config", source, "has no [motions] (nor [paths]) to study")
    motion = st.get("motion", known[0])
    if motion not in known:
        raise InputError("study.motion", motion, f"must be one of {', '.join(known)}"
                         + (" (motions and paths)" if getattr(rig, "paths", None) else ""))
    arrangement = st.get("arrangement", "hybrid")
    if arrangement not in ARRANGEMENTS:
        raise InputError("study.arrangement", arrangement, f"must be one of {', '.join(ARRANGEMENTS)}")
    margins = {}
    if kind == "two_input":
        if arrangement != "hybrid":
            raise InputError("study.arrangement", arrangement, "a two-input study evaluates the "
                             "hybrid drive (its rows carry the two-servo drive's peak power too)")
        margins = _margins(st)
    samp = data.get("sampling", {})
    _check_keys(samp, ("method", "samples", "seed"), "sampling")
    method = samp.get("method", "grid")
    if method not in SAMPLING:
        raise InputError("sampling.method", method, f"must be one of {', '.join(SAMPLING)}")
    samples = None
    if method != "grid" and not optimiser:
        samples = _number(samp, "samples", "sampling", ..., 1, integer=True)
    rows = data.get("parameter", [])
    if not isinstance(rows, list) or not rows:
        raise InputError("parameter", rows, "must list at least one [[parameter]] table")
    params = tuple(_parameter(p, i, base, "random" if optimiser else method, kind,
                              _config_dir(source))
                   for i, p in enumerate(rows))
    n_designs = samples if samples is not None else math.prod(
        len(p.values) if p.values is not None else int(p.num or 1) for p in params)
    if not optimiser and n_designs > MAX_DESIGNS:
        raise InputError("sampling" if samples is not None else "parameter", n_designs,
                         f"designs: at most {MAX_DESIGNS:,} per sweep (the design matrix and "
                         "results take ~250 bytes a design; split the study)")
    names = [p.field for p in params]
    if kind == "inverse":
        for i, f in enumerate(names):
            if f.split(".")[0] in ("gains", "controller"):
                raise InputError(f"parameter[{i}].field", f, "acts only in the closed loop: the "
                                 "inverse analysis does not use it (set study.kind = 'simulation')")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise InputError("parameter.field", dup, "is varied twice")
    ties = []
    for i, t in enumerate(data.get("tie", [])):
        where = f"tie[{i}]"
        _check_keys(t, ("field", "follows", "scale", "offset"), where)
        for k in ("field", "follows"):
            if not isinstance(t.get(k), str):
                raise InputError(f"{where}.{k}", t.get(k), "must name a config field")
        _existing_or_optional(base, t["field"], f"{where}.field", kind, _config_dir(source))
        if t["follows"] not in names:
            get_field(base, t["follows"], f"{where}.follows")
        if t["field"] in names:
            raise InputError(f"{where}.field", t["field"], "is also a [[parameter]]")
        ties.append(Tie(t["field"], t["follows"], float(_number(t, "scale", where, 1.0)),
                        float(_number(t, "offset", where, 0.0))))
    outs = data.get("outputs", {})
    _check_keys(outs, ("maps", "pareto"), "outputs")
    maps = _pairs(outs, "maps")
    for i, m in enumerate(maps):
        if any(f not in names for f in m):
            raise InputError(f"outputs.maps[{i}]", list(m), "must be two varied parameter fields")
    pareto = _pairs(outs, "pareto")
    if kind == "two_input":
        base = _si_fields(base, names + [t.field for t in ties] + [t.follows for t in ties])
    return Study(name=name, base=base, config_source=source,
                 motion=motion, arrangement=arrangement, kind=kind,
                 points=int(_number(st, "points", "study", 360, 16, integer=True,
                                    maximum=_MAX_POINTS[kind == "two_input"])),
                 chunk_size=int(_number(st, "chunk_size", "study", 2000, 1, integer=True,
                                        maximum=MAX_DESIGNS)),
                 cycles=int(_number(st, "cycles", "study", 3, 2, integer=True,
                                    maximum=COUNT_LIMITS["--cycles"][1])),
                 command=command,
                 method=method, samples=samples,
                 seed=int(_number(samp, "seed", "sampling", 0, 0, integer=True)),
                 parameters=params, ties=tuple(ties), maps=maps, pareto=pareto,
                 optimise=data.get("optimise", {}), text=text, margins=margins)


#: Physical dimension of a two-input config number, by its key (for the SI value of a
#: varied field written with a unit, e.g. ``crank2 = "50 mm"``).
_TWO_INPUT_DIMENSIONS = {
    **dict.fromkeys(("ground", "crank1", "crank2", "coupler1", "coupler2", "rod", "guide"), "length"),
    **dict.fromkeys(("crank1_start", "crank2_start", "output_angle"), "angle"),
    "mass": "mass", "ram_mass": "mass", "inertia": "inertia", "centre": "ratio",
    "reduction": "ratio", "gravity": "acceleration"}


def _margins(st: Mapping) -> dict:
    """``[study] transmission_min`` (angle, default 30 deg), ``leverage_min`` (share of
    the peak ``|du/dq2|``, default 0.1) and ``rod_transmission_min`` (the press: least angle
    between the rod and the guide's normal, default 30 deg) of a two-input study
    (:func:`hymac.studies.two_input_design.design_row`)."""
    from hymac.units import to_si
    t_min = to_si("study.transmission_min", st.get("transmission_min", "30 deg"), "angle")
    if not 0.0 < t_min < math.pi / 2:
        raise InputError("study.transmission_min", st.get("transmission_min"),
                         "must lie between 0 and 90 deg")
    l_min = _number(st, "leverage_min", "study", 0.1, 0.0)
    if not l_min < 1.0:
        raise InputError("study.leverage_min", l_min, "must be below 1 (a share of the peak)")
    r_min = to_si("study.rod_transmission_min", st.get("rod_transmission_min", "30 deg"),
                  "angle")
    if not 0.0 < r_min < math.pi / 2:
        raise InputError("study.rod_transmission_min", st.get("rod_transmission_min"),
                         "must lie between 0 and 90 deg")
    return {"transmission_min": float(t_min), "leverage_min": float(l_min),
            "rod_transmission_min": float(r_min)}


def _si_fields(base: Mapping, fields) -> dict:
    """The base mapping with the varied fields' unit strings as SI numbers (two-input)."""
    from hymac.units import to_si
    out = copy.deepcopy(dict(base))
    for f in fields:
        try:
            v = get_field(out, f)
        except InputError:
            continue                              # optional, absent: the design sets it
        if isinstance(v, str):
            key = [k for k in _split(f, "field") if isinstance(k, str)][-1]
            dim = _TWO_INPUT_DIMENSIONS.get(key)
            if dim is None:
                raise InputError("parameter.field", f, "its base value has a unit but the field "
                                 "is not a length, angle, mass or inertia of the machine: give "
                                 "the base value as a plain SI number")
            set_field(out, f, to_si(f, v, dim))
    return out


def load_study(path: str | Path, optimiser: bool = False) -> Study:
    """Read and parse a study TOML file."""
    p = Path(path)
    data, text = read_toml("study", p)
    return parse_study(data, p.parent, text, optimiser)


def design_matrix(study: Study) -> np.ndarray:
    """All designs of a sweep, shape (N, len(parameters)), in a fixed order (row = design id):
    the full grid (last parameter fastest), uniform random samples, or a scrambled
    Latin hypercube (``scipy.stats.qmc.LatinHypercube``), each seeded by ``sampling.seed``."""
    ps = study.parameters
    if study.method == "grid":
        axes = [p.grid() for p in ps]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)
    n = study.samples
    if study.method == "random":
        u = np.random.default_rng(study.seed).random((n, len(ps)))
    else:
        from scipy.stats import qmc
        u = qmc.LatinHypercube(d=len(ps), seed=study.seed).random(n)
    return np.stack([p.from_unit(u[:, i]) for i, p in enumerate(ps)], axis=1)


def apply_design(study: Study, values) -> dict:
    """A deep copy of the base rig mapping with one design's values (and the ties) set."""
    m = copy.deepcopy(study.base)
    for p, v in zip(study.parameters, values):
        set_field(m, p.field, v)
    for t in study.ties:
        src = get_field(m, t.follows, "tie.follows")
        if isinstance(src, bool) or not isinstance(src, (int, float)):
            raise InputError("tie.follows", t.follows,
                             "must address a plain number (SI) of the base config")
        set_field(m, t.field, t.scale * float(src) + t.offset)
    return m


def design_column(study: Study, X: np.ndarray, field: str,
                  default: float | None = None) -> np.ndarray:
    """Per-design values of ``field``: a parameter column, a tie, or the base value."""
    names = study.fields
    if field in names:
        return X[:, names.index(field)].astype(float)
    for t in study.ties:
        if t.field == field:
            return t.scale * design_column(study, X, t.follows) + t.offset
    return np.full(X.shape[0], base_number(study, field) if default is None else float(default))


def base_number(study: Study, field: str) -> float:
    """The base config's plain number at ``field`` (SI)."""
    v = get_field(study.base, field, "tie.follows")
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError("tie.follows", field, "must address a plain number (SI) of the base config")
    return float(v)


def profile_flags(rig, study: Study) -> tuple[bool, bool]:
    """(speed step at a dead-centre rest, position or velocity jump) of a rig's motion
    (:func:`hymac.analysis.feasibility.dead_centre_speed_steps`, profile discontinuities)."""
    from hymac.analysis.feasibility import dead_centre_speed_steps
    prof = rig.motions[study.motion].profile
    return (bool(dead_centre_speed_steps(prof, rig.linkage)),
            any(d.order <= 1 for d in prof.discontinuities()))
