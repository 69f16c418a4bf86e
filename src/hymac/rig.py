"""The machine as hymac knows it, whatever file or script it came from: a :class:`Rig`
(linkage, differential, two motors, controller, drive gains and designed motions), its
:class:`Gains` and :class:`Controller`, and :func:`with_motion` to add a designed motion to
a rig from a script, validated as a ``[motions.NAME]`` table of a rig file.

These are the domain objects every room imports for a type; the TOML parser that builds
them from a file is :mod:`hymac.config`.  :class:`~hymac.motion.spec.MotionSpec` and
:class:`~hymac.motion.spec.ProcessLoad` (a motion's part of the rig) live in
:mod:`hymac.motion.spec` and are re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence

from hymac.drives.dc_motor import DCMotor
from hymac.drives.machine_drives import ConstantDrive, ServoDrive
from hymac.drivetrain.differential import Differential
from hymac.errors import InputError
from hymac.linkage import SliderCrank
from hymac.linkage.four_bar import FourBar
from hymac.motion.spec import MotionSpec, ProcessLoad
from hymac.motion.table import parse_motions
from hymac.units import to_si

__all__ = ["Gains", "Controller", "MotionSpec", "ProcessLoad", "Rig", "with_motion"]


@dataclass(frozen=True)
class Gains:
    """Drive gains of chapter 4: Kg1 the constant-speed motor's armature voltage [V];
    Kg2 [V/rad] and Kv2 [V s/rad] the servo's PD position law, eq. (4.9)."""

    Kg1: float
    Kg2: float
    Kv2: float


@dataclass(frozen=True)
class Controller:
    """The digital controller of chapter 5 (counts, bits and rates as on the rig)."""

    servo_encoder_counts_per_rev: int = 10000
    crank_encoder_counts_per_rev: int = 10000
    master_encoder_pulses_per_rev: int = 40
    dac_bits: int = 12
    adc_bits: int = 12
    latch_poll_rate_hz: float = 2000.0
    tuning_gains: tuple[float, ...] = (1.0, 0.5, 0.25)
    torque_transducer_volts_per_Nm: float | None = None


@dataclass(frozen=True)
class Rig:
    """Everything hymac knows about one machine."""

    name: str
    linkage: SliderCrank | FourBar
    differential: Differential
    constant_speed_motor: DCMotor
    servo_motor: DCMotor
    controller: Controller
    gains: Mapping[str, Gains]
    motions: Mapping[str, MotionSpec]
    test_signal_gains: Mapping[str, Any] = field(default_factory=dict)
    source: str = ""
    servo_drive: ServoDrive = field(default_factory=ServoDrive)
    constant_drive: ConstantDrive = field(default_factory=ConstantDrive)

    def motion_names(self, selection: str | None = "all", field: str = "--motion") -> list[str]:
        """The motions named by a command-line selection: ``"all"`` (or None) or a comma
        list such as ``"rr,rdr"``; an unknown name raises :class:`InputError` naming ``field``
        (the option or argument the selection came from)."""
        if selection in (None, "all"):
            return list(self.motions)
        if not isinstance(selection, str):
            raise InputError(field, selection, "must be a motion name, a comma list or 'all'")
        names = [v.strip() for v in selection.split(",") if v.strip()]
        if not names:
            raise InputError(field, selection, f"must name at least one of {', '.join(self.motions)} or 'all'")
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise InputError(field, selection, f"names {dup!r} twice")
        for n in names:
            if n not in self.motions:
                raise InputError(field, n, f"must be one of {', '.join(self.motions)} or 'all'")
        return names

    def with_motion(self, name: str, knots=None, **options) -> "Rig":
        """This rig with the motion ``name`` added or replaced (:func:`with_motion`)."""
        return with_motion(self, name, knots, **options)


def _plain(value):
    """A numpy scalar as the Python number the config parser takes (strings unchanged)."""
    return value.item() if hasattr(value, "item") and not isinstance(value, str) else value


def _number_rows(rows) -> object:
    """Knot rows as lists of plain values (numpy arrays and tuples accepted); anything else
    is passed on for the config parser to refuse with the field named."""
    if hasattr(rows, "tolist"):
        rows = rows.tolist()
    if not isinstance(rows, (list, tuple)):
        return rows
    return [[_plain(v) for v in r] if isinstance(r, (list, tuple)) else r for r in rows]


def with_motion(rig, name: str, knots=None, *, segments: Sequence[Mapping] | None = None,
                period: float | str | None = None, knot_units: Sequence[str] | None = None,
                numerical_step: float | str | None = None,
                constant_speed: float | str | None = None, load: Mapping | None = None,
                gains: "Gains | Mapping[str, Any] | str | None" = None) -> "Rig":
    """``rig`` with the designed motion ``name`` added (or replaced), validated exactly as a
    ``[motions.NAME]`` table of a rig TOML.

    Parameters
    ----------
    rig : Rig
        The machine.
    name : str
        Key of the motion (``rig.motions[name]``).
    knots : sequence of rows, optional
        ``[t, x, v, a]`` rows (quintic segments, thesis eq. 2.13) or ``[t, x, v, a, j]``
        rows (septic segments). Numbers are SI ([s, m, m/s, m/s^2, m/s^3]) unless
        ``knot_units`` names the columns' units; any entry may be a string with a unit.
    segments : sequence of mappings, optional
        Instead of ``knots``: segment tables as in the TOML (``{"law": "cycloidal", "t0":
        0, "t1": 0.25, "x0": 0, "x1": 0.12}``, ``{"type": "dwell", ...}``).
    period : float or str, optional
        Cycle time [s] (default: the last knot time).
    knot_units : sequence of str, optional
        One unit per knot column, e.g. ``["ms", "mm", "mm/s", "m/s^2"]``.
    numerical_step, constant_speed : float or str, optional
        As in the TOML: the thesis' finite-difference step [s]; the constant-speed motor
        speed [rad/s] (default: the speed that makes the servo command periodic).
    load : mapping, optional
        A process load ``{"position": [...], "force": [...], "stroke": "rise"}``.
    gains : Gains or mapping or str, optional
        Drive gains for :func:`hymac.api.simulate`: a :class:`Gains`, a mapping with
        ``Kg1`` [V], ``Kg2`` [V/rad], ``Kv2`` [V s/rad], or the name of a motion whose gains
        are copied.  Without it the rig's gains for ``name`` (if any) are kept.

    Returns
    -------
    Rig
        A new rig; ``rig`` itself is unchanged.

    Raises
    ------
    InputError
        Naming the field as in a TOML (``motions.NAME.knots[1][0]``), e.g. for a motion that
        leaves the stroke.
    """
    base = rig
    if not isinstance(name, str) or not name.strip() or "." in name:
        raise InputError("name", name, "must be a non-empty motion name without '.'")
    table: dict[str, Any] = {}
    if knots is not None:
        table["knots"] = _number_rows(knots)
    if segments is not None:
        table["segments"] = [dict(s) if isinstance(s, Mapping) else s for s in segments]
    if knots is None and segments is None:
        raise InputError(f"motions.{name}", None, "give knots=[[t, x, v, a], ...] or segments=[...]")
    for key, value in (("period", period), ("numerical_step", numerical_step),
                       ("constant_speed", constant_speed)):
        if value is not None:
            table[key] = value
    if knot_units is not None:
        table["knot_units"] = list(knot_units)
    if load is not None:
        table["load"] = {k: ([_plain(x) for x in (v.tolist() if hasattr(v, "tolist") else v)]
                             if isinstance(v, (list, tuple)) or hasattr(v, "tolist") else v)
                         for k, v in dict(load).items()}
    spec = parse_motions({name: table}, "motions")[name]
    linkage = base.linkage
    lo, hi = spec.profile.position_range()
    tol = 1e-9 + 1e-7 * linkage.stroke
    if lo < -tol or hi > linkage.stroke + tol:
        unit = getattr(linkage, "output_unit", "m")
        bad = lo if lo < -tol else hi
        raise InputError(f"motions.{name}.knots", round(bad, 9),
                         f"the motion leaves the stroke [0, {linkage.stroke:.6g}] {unit} "
                         f"(x ranges over [{lo:.6g}, {hi:.6g}] {unit})")
    all_gains = dict(base.gains)
    if isinstance(gains, str):
        if gains not in base.gains:
            raise InputError("gains", gains, "must name a motion with gains: "
                             + (", ".join(base.gains) or "the rig has none"))
        all_gains[name] = base.gains[gains]
    elif isinstance(gains, Mapping):
        keys = set(gains)
        if keys != {"Kg1", "Kg2", "Kv2"}:
            raise InputError("gains", dict(gains), "must give exactly Kg1 [V], Kg2 [V/rad], Kv2 [V s/rad]")
        all_gains[name] = Gains(Kg1=to_si("gains.Kg1", gains["Kg1"], "voltage"),
                                Kg2=to_si("gains.Kg2", gains["Kg2"], "ratio"),
                                Kv2=to_si("gains.Kv2", gains["Kv2"], "ratio"))
    elif isinstance(gains, Gains):
        all_gains[name] = gains
    elif gains is not None:
        raise InputError("gains", gains, "must be a Gains, a mapping Kg1/Kg2/Kv2 or a motion name")
    return replace(base, motions={**base.motions, name: spec}, gains=all_gains)
