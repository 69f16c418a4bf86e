"""Which drive each side of a hybrid machine has in the closed-loop simulation: the rig TOML's
``[servo]`` and ``[constant_drive]`` tables (and the ``hymac simulate`` options that override
them), parsed into two frozen specifications.

``[servo]`` -- the servo's drive::

    kind = "pd"          # the thesis' analogue PD loop on the rig's dc servo (eq. 4.14; default)
    kind = "cascade"     # a PMSM from a drive catalogue with the cascade of
                         # hymac.drives.cascade (PI current, PI velocity, P position + FF)
    motor = "EX-S13 (example)"      # catalogue name (cascade)
    catalogue = "drives-example.toml"  # a file, or a bundled name; default: the bundled ones
    current_rate = 16000  velocity_rate = 8000  position_rate = 2000   # [Hz]
    encoder_counts = 1048576        # per motor revolution
    feedforward = true              # velocity and torque feed-forward
    gear_ratio = 1.0                # motor speed / servo-member shaft speed

``[constant_drive]`` -- the constant-speed side::

    kind = "dc"          # the thesis' dc shunt motor at constant armature voltage (default)
    kind = "induction"   # a squirrel-cage motor of a drive catalogue (hymac.drives.induction)
    supply = "mains"     # or "inverter": a speed loop holds the design speed
    motor = "..."  catalogue = "..."
    gear_ratio = 9.6     # motor speed / constant-speed shaft speed; default: rated speed /
                         # the design speed (the motor at its rated point when on speed)
    bandwidth = 50       # inverter speed-loop crossover [rad/s]
    torque_lag = 0.002   # inverter torque (current-loop) lag [s]
    flywheel = 0.0       # extra inertia on the motor shaft [kg m^2]

Every unknown key is refused naming the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Mapping

from hymac._validate import REDUCTION_RANGE, bounded, non_negative, physical, positive
from hymac.errors import InputError

__all__ = ["ServoDrive", "ConstantDrive", "parse_servo_drive", "parse_constant_drive",
           "SERVO_KINDS", "CONSTANT_KINDS", "SUPPLIES"]

SERVO_KINDS = ("pd", "cascade")
CONSTANT_KINDS = ("dc", "induction")
SUPPLIES = ("mains", "inverter")


@dataclass(frozen=True)
class ServoDrive:
    """The servo side (module docstring for the fields; rates [Hz], gear ratio [-])."""

    kind: str = "pd"
    motor: str | None = None
    catalogue: str | None = None
    current_rate: float = 16000.0
    velocity_rate: float = 8000.0
    position_rate: float = 2000.0
    encoder_counts: int = 2 ** 20
    feedforward: bool = True
    gear_ratio: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in SERVO_KINDS:
            raise InputError("servo.kind", self.kind, "must be " + " or ".join(SERVO_KINDS))
        if self.kind == "cascade" and not self.motor:
            raise InputError("servo.motor", self.motor,
                             "a cascade drive needs a catalogue motor (servo.motor = NAME)")
        for k in ("current_rate", "velocity_rate", "position_rate"):
            v = positive(f"servo.{k}", getattr(self, k), "Hz")
            if v > 1e6:
                raise InputError(f"servo.{k}", v, "must be at most 1 MHz")
        positive("servo.gear_ratio", self.gear_ratio)
        if not math.isfinite(self.gear_ratio) or self.gear_ratio > 1000:
            raise InputError("servo.gear_ratio", self.gear_ratio, "must be at most 1000")
        if not isinstance(self.encoder_counts, int) or isinstance(self.encoder_counts, bool) \
                or not 4 <= self.encoder_counts <= 2 ** 32:
            raise InputError("servo.encoder_counts", self.encoder_counts,
                             "must be an integer in [4, 2^32]")
        if not isinstance(self.feedforward, bool):
            raise InputError("servo.feedforward", self.feedforward, "must be true or false")

    @property
    def is_thesis(self) -> bool:
        """The thesis' analogue PD loop (the simulation's own engine runs it)."""
        return self.kind == "pd"


@dataclass(frozen=True)
class ConstantDrive:
    """The constant-speed side (module docstring for the fields)."""

    kind: str = "dc"
    supply: str = "mains"
    motor: str | None = None
    catalogue: str | None = None
    gear_ratio: float | None = None
    bandwidth: float = 50.0
    torque_lag: float = 0.002
    flywheel: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in CONSTANT_KINDS:
            raise InputError("constant_drive.kind", self.kind,
                             "must be " + " or ".join(CONSTANT_KINDS))
        if self.supply not in SUPPLIES:
            raise InputError("constant_drive.supply", self.supply,
                             "must be " + " or ".join(SUPPLIES))
        if self.kind == "induction" and not self.motor:
            raise InputError("constant_drive.motor", self.motor,
                             "an induction drive needs a catalogue motor (constant_drive.motor = NAME)")
        if self.gear_ratio is not None:
            positive("constant_drive.gear_ratio", self.gear_ratio)
            bounded("constant_drive.gear_ratio", self.gear_ratio, *REDUCTION_RANGE,
                    "motor speed / constant-speed shaft speed: at most the servo's gear "
                    "ratio 1000, at least its reciprocal")
        positive("constant_drive.bandwidth", self.bandwidth, "rad/s")
        positive("constant_drive.torque_lag", self.torque_lag, "s")
        if self.bandwidth * self.torque_lag > 0.25:
            raise InputError("constant_drive.bandwidth", self.bandwidth,
                             f"must be <= 0.25 / torque_lag = {0.25 / self.torque_lag:g} rad/s "
                             "for a well-damped speed loop")
        non_negative("constant_drive.flywheel", self.flywheel, "kg m^2")
        physical("constant_drive.flywheel", self.flywheel, "shaft_inertia")

    @property
    def is_thesis(self) -> bool:
        """The thesis' dc shunt motor."""
        return self.kind == "dc"


def _parse(cls, table: Mapping[str, Any] | None, where: str):
    if table is None:
        return cls()
    if not isinstance(table, Mapping):
        raise InputError(where, table, "must be a table")
    allowed = {f.name: f for f in fields(cls)}
    kw = {}
    for key, value in table.items():
        if key not in allowed:
            raise InputError(f"{where}.{key}", value,
                             "unknown key; expected one of " + ", ".join(sorted(allowed)))
        default = allowed[key].default
        if isinstance(default, bool):
            ok = isinstance(value, bool)
        elif isinstance(default, int) and not isinstance(default, bool):
            ok = isinstance(value, int) and not isinstance(value, bool)
        elif isinstance(default, float) or key == "gear_ratio":
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            value = float(value) if ok else value
        else:
            ok = isinstance(value, str)
        if not ok:
            raise InputError(f"{where}.{key}", value, f"has the wrong type for {key}")
        kw[key] = value
    return cls(**kw)


def parse_servo_drive(table: Mapping[str, Any] | None, where: str = "servo") -> ServoDrive:
    """A :class:`ServoDrive` from the rig TOML's ``[servo]`` table (None: the thesis' PD)."""
    return _parse(ServoDrive, table, where)


def parse_constant_drive(table: Mapping[str, Any] | None,
                         where: str = "constant_drive") -> ConstantDrive:
    """A :class:`ConstantDrive` from the ``[constant_drive]`` table (None: the dc shunt)."""
    return _parse(ConstantDrive, table, where)
