"""Motor catalogues: the data a drive is chosen from (FIELD.md: peak and continuous torque,
rated and maximum speed, rotor inertia, the armature constants).

Two file formats hold the same fields, SI numbers or strings with units (``"3000 rpm"``):

* TOML, one ``[[motor]]`` table per motor (the bundled example ``hymac/data/motors-example.toml``:
  the two thesis motors and invented, illustrative dc servos, no products; the shipped
  catalogue of real products is the drive catalogue ``drives-sourced.toml``)::

      [[motor]]
      name = "thesis servo (disc armature)"
      kind = "dc servo"
      rated_torque = 3.2          # continuous [N m]
      peak_torque = 12.8          # [N m]
      rated_speed = "3000 rpm"
      max_speed = "3000 rpm"
      inertia = 0.0012            # rotor [kg m^2]
      torque_constant = 0.244     # Kt [N m/A]
      emf_constant = 0.2435       # Ke [V s/rad]
      resistance = 0.46           # [ohm]
      inductance = 0.0001         # [H]
      voltage = 82                # armature supply, optional [V]
      price = 950                 # optional, any currency
      frame = "disc 190"          # optional
      source = "thesis 4.3.2"     # where the numbers come from
      illustrative = false        # true: invented, typical values (not a real product)
      role = "any"                # "servo", "constant-speed" or "any" (default)

* CSV with a header row of the same keys (units in the cells or SI).

The motor's four-quadrant torque envelope (:meth:`MotorEntry.peak_torque_limit`) is the
peak torque up to the maximum speed, cut by the armature voltage where one is given: a dc
motor with supply ``V`` reaches at speed ``w`` at most ``Kt (V - Ke |w|) / R`` while
motoring (thesis eq. 4.9-4.11 in steady state, fig. 4.4) and ``Kt (V + Ke |w|) / R`` while
braking.  The continuous envelope is the rated torque up to the rated speed.

Role (``role``): the drives a motor may be chosen for.  A servo follows a programmed speed
profile with reversals; a dc *shunt* motor (field and armature in parallel across one
supply, thesis 1.2.1: "generally used as a relatively constant speed motor") reverses neither
with its supply (field and armature current reverse together, so the torque keeps its sign)
nor fast (its field's time constant), so it is ``"constant-speed"`` and never offered as a
servo.  ``"servo"`` excludes a motor from the constant-speed drive; ``"any"`` (the default)
offers it to both.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hymac._validate import non_negative, positive
from hymac.drives.dc_motor import DCMotor
from hymac.errors import InputError
from hymac.io import parse_toml, read_bundled_text, read_text
from hymac.tables import refuse_unknown
from hymac.units import to_si

__all__ = ["MotorEntry", "Catalogue", "load_catalogue", "parse_catalogue", "read_catalogue_csv",
           "write_catalogue_csv", "BUNDLED_CATALOGUE", "OLD_BUNDLED_CATALOGUE", "ORDERS", "ROLES"]

BUNDLED_CATALOGUE = "motors-example.toml"
#: The bundled example's name before it was renamed (still read, with a deprecation note).
OLD_BUNDLED_CATALOGUE = "motors.toml"
#: Values of a catalogue entry's ``role``.
ROLES = ("any", "servo", "constant-speed")

#: Keys of a catalogue entry and their dimension (None: text or flag).
_KEYS = {"name": None, "kind": None, "rated_torque": "torque", "peak_torque": "torque",
         "rated_speed": "angular_speed", "max_speed": "angular_speed", "inertia": "inertia",
         "torque_constant": "torque_constant", "emf_constant": "emf_constant",
         "resistance": "resistance", "inductance": "inductance", "voltage": "voltage",
         "price": "ratio", "frame": None, "source": None, "illustrative": None, "role": None}
_OPTIONAL = ("voltage", "price", "frame", "source", "illustrative", "kind", "role")

#: Orders in which "the smallest motor" is looked for.
ORDERS = ("rated_torque", "rated_power", "price", "inertia")


@dataclass(frozen=True)
class MotorEntry:
    """One motor of a catalogue.

    Parameters
    ----------
    name : str
        Unique within the catalogue.
    rated_torque : float
        Continuous (thermal) torque rating. [N m]
    peak_torque : float
        Short-time (intermittent) torque limit, >= rated_torque. [N m]
    rated_speed : float
        Speed of the continuous rating. [rad/s]
    max_speed : float
        Mechanical / commutation speed limit, >= rated_speed. [rad/s]
    inertia : float
        Rotor inertia. [kg m^2]
    torque_constant, emf_constant : float
        Kt [N m/A] and Ke [V s/rad].
    resistance, inductance : float
        Armature R [ohm] and L [H].
    voltage : float or None
        Armature supply voltage; None = no voltage limit on the envelope. [V]
    kind : str
        Free text (``"dc servo"``, ``"dc shunt"`` ...).
    price : float or None
        Price in any one currency (used only to order candidates). [-]
    frame : str or None
        Frame size or designation.
    source : str
        Where the numbers come from.
    illustrative : bool
        True for invented entries with typical values (not a real product).
    role : {"any", "servo", "constant-speed"}
        The drives it may be chosen for (module docstring). [-]
    """

    name: str
    rated_torque: float
    peak_torque: float
    rated_speed: float
    max_speed: float
    inertia: float
    torque_constant: float
    emf_constant: float
    resistance: float
    inductance: float
    voltage: float | None = None
    kind: str = "dc"
    price: float | None = None
    frame: str | None = None
    source: str = ""
    illustrative: bool = False
    role: str = "any"

    def __post_init__(self) -> None:
        n = f"motor[{self.name!r}]"
        if not isinstance(self.name, str) or not self.name.strip():
            raise InputError("motor.name", self.name, "must be a non-empty string")
        for key in ("rated_torque", "peak_torque", "rated_speed", "max_speed",
                    "torque_constant", "emf_constant", "resistance"):
            positive(f"{n}.{key}", getattr(self, key))
        non_negative(f"{n}.inertia", self.inertia, "kg m^2")
        non_negative(f"{n}.inductance", self.inductance, "H")
        if self.voltage is not None:
            positive(f"{n}.voltage", self.voltage, "V")
        if self.price is not None:
            non_negative(f"{n}.price", self.price)
        if self.peak_torque < self.rated_torque:
            raise InputError(f"{n}.peak_torque", self.peak_torque,
                             f"must be >= rated_torque = {self.rated_torque:g} N m")
        if self.max_speed < self.rated_speed:
            raise InputError(f"{n}.max_speed", self.max_speed,
                             f"must be >= rated_speed = {self.rated_speed:g} rad/s")
        if not isinstance(self.illustrative, bool):
            raise InputError(f"{n}.illustrative", self.illustrative, "must be true or false")
        if self.role not in ROLES:
            raise InputError(f"{n}.role", self.role, f"must be one of {', '.join(ROLES)}")

    def may_drive(self, drive: str) -> bool:
        """True when the entry's ``role`` lets it be chosen for ``drive`` ("servo" or
        "constant-speed")."""
        return self.role in ("any", drive)

    @property
    def rated_power(self) -> float:
        """Continuous mechanical power at the rated point, T_rated w_rated. [W]"""
        return self.rated_torque * self.rated_speed

    def to_dc_motor(self, name: str = "servo_motor") -> DCMotor:
        """The :class:`~hymac.drives.dc_motor.DCMotor` the analyses and the simulation use."""
        return DCMotor(resistance=self.resistance, inductance=self.inductance,
                       emf_constant=self.emf_constant, torque_constant=self.torque_constant,
                       inertia=self.inertia, rated_torque=self.rated_torque,
                       rated_speed=self.rated_speed, name=name)

    def peak_torque_limit(self, speed, torque_sign) -> np.ndarray:
        """Largest torque magnitude available at ``speed`` in the direction ``torque_sign``
        (the four-quadrant envelope of the module docstring). [N m]

        Parameters
        ----------
        speed : array_like
            Shaft speed. [rad/s]
        torque_sign : array_like
            Sign of the torque asked for (+1 or -1; 0 counts as motoring).
        """
        w = np.asarray(speed, float)
        s = np.where(np.asarray(torque_sign, float) < 0, -1.0, 1.0)
        limit = np.full(np.broadcast(w, s).shape, self.peak_torque)
        if self.voltage is not None:
            motoring = s * w >= 0.0
            emf = self.emf_constant * np.abs(w)
            volt = np.where(motoring, self.voltage - emf, self.voltage + emf)
            limit = np.minimum(limit, np.maximum(self.torque_constant * volt / self.resistance, 0.0))
        return np.where(np.abs(w) <= self.max_speed, limit, 0.0)

    def row(self) -> dict:
        """The entry as a flat mapping of the catalogue keys (SI numbers)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class Catalogue:
    """An ordered collection of :class:`MotorEntry` with unique names."""

    motors: tuple[MotorEntry, ...]
    source: str = ""

    def __post_init__(self) -> None:
        if not self.motors:
            raise InputError("catalogue", self.source or "(empty)", "must list at least one motor")
        seen = set()
        for i, m in enumerate(self.motors):
            if not isinstance(m, MotorEntry):
                raise InputError(f"motor[{i}]", m, "must be a MotorEntry")
            if m.name in seen:
                raise InputError(f"motor[{i}].name", m.name, "is used twice in the catalogue")
            seen.add(m.name)

    def __len__(self) -> int:
        return len(self.motors)

    def __getitem__(self, name: str) -> MotorEntry:
        for m in self.motors:
            if m.name == name:
                return m
        raise InputError("motor", name, "is not in the catalogue ("
                         + ", ".join(m.name for m in self.motors) + ")")

    def ordered(self, order: str = "rated_torque") -> list[MotorEntry]:
        """The motors from the smallest to the largest by ``order`` (one of :data:`ORDERS`;
        ties broken by rated torque, then peak torque, then name)."""
        if order not in ORDERS:
            raise InputError("order", order, f"must be one of {', '.join(ORDERS)}")
        if order == "price" and any(m.price is None for m in self.motors):
            missing = next(m.name for m in self.motors if m.price is None)
            raise InputError(f"motor[{missing!r}].price", None,
                             "is needed by every motor to order the catalogue by price")
        key = {"rated_torque": lambda m: m.rated_torque, "rated_power": lambda m: m.rated_power,
               "price": lambda m: m.price, "inertia": lambda m: m.inertia}[order]
        return sorted(self.motors, key=lambda m: (key(m), m.rated_torque, m.peak_torque, m.name))


def _entry(row: Mapping[str, Any], where: str) -> MotorEntry:
    if not isinstance(row, Mapping):
        raise InputError(where, row, "must be a table of motor data")
    refuse_unknown(row, _KEYS, where)
    kw: dict[str, Any] = {}
    for key, dim in _KEYS.items():
        value = row.get(key)
        if value is None or value == "":
            if key in _OPTIONAL:
                continue
            raise InputError(f"{where}.{key}", None, "is required but missing")
        if key == "illustrative":
            if isinstance(value, str):
                low = value.strip().lower()
                if low not in ("true", "false", "1", "0", "yes", "no"):
                    raise InputError(f"{where}.{key}", value, "must be true or false")
                value = low in ("true", "1", "yes")
            kw[key] = value
        elif dim is None:
            kw[key] = str(value)
        else:
            kw[key] = to_si(f"{where}.{key}", value, dim)
    try:
        return MotorEntry(**kw)
    except InputError as exc:        # name the entry by its position in the file
        raise InputError(exc.field.replace(f"motor[{kw['name']!r}]", where), exc.value,
                         exc.constraint) from None


def parse_catalogue(data: Mapping[str, Any], source: str = "") -> Catalogue:
    """Build a :class:`Catalogue` from a parsed TOML mapping with a ``motor`` array."""
    if not isinstance(data, Mapping) or "motor" not in data:
        raise InputError("catalogue", source, "must contain [[motor]] tables")
    refuse_unknown(data, ("motor", "title", "note"), "")
    rows = data["motor"]
    if not isinstance(rows, list):
        raise InputError("motor", rows, "must be an array of tables ([[motor]])")
    return Catalogue(tuple(_entry(r, f"motor[{i}]") for i, r in enumerate(rows)), source)


def read_catalogue_csv(path: str | Path) -> Catalogue:
    """Read a CSV catalogue (header row of catalogue keys, one motor per row)."""
    p = Path(path)
    with io.StringIO(read_text("catalogue", p), newline="") as fh:
        reader = csv.DictReader(fh)
        rows = []
        for i, r in enumerate(reader):
            if None in r:
                raise InputError(f"motor[{i}]", r[None], "has more cells than the header")
            rows.append({k.strip(): (v.strip() if isinstance(v, str) else v)
                         for k, v in r.items() if v not in (None, "")})
    return Catalogue(tuple(_entry(_numbers(r), f"motor[{i}]") for i, r in enumerate(rows)),
                     str(p))


def _numbers(row: dict) -> dict:
    out = {}
    for k, v in row.items():
        if _KEYS.get(k) is not None and isinstance(v, str):
            try:
                v = float(v)
            except ValueError:
                pass                       # "3000 rpm": to_si parses it
        out[k] = v
    return out


def write_catalogue_csv(catalogue: Catalogue, path: str | Path) -> Path:
    """Write ``catalogue`` as CSV in SI (atomically); :func:`read_catalogue_csv` reads it back."""
    from hymac.io import atomic_write_text
    import io

    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(list(_KEYS))
    for m in catalogue.motors:
        row = m.row()
        w.writerow(["" if row[k] is None else (repr(row[k]) if isinstance(row[k], float) else row[k])
                    for k in _KEYS])
    return atomic_write_text(Path(path), buf.getvalue())


def load_catalogue(path: str | Path | None = None) -> Catalogue:
    """Load a catalogue file (``.toml`` or ``.csv``); None loads the bundled example.

    Raises
    ------
    InputError
        Missing file, bad syntax, unknown key or invalid value (the field is named).
    """
    if path is not None and str(path) in (BUNDLED_CATALOGUE, OLD_BUNDLED_CATALOGUE) \
            and not Path(path).exists():
        if str(path) == OLD_BUNDLED_CATALOGUE:
            import warnings
            warnings.warn(f"the bundled catalogue {OLD_BUNDLED_CATALOGUE!r} is now "
                          f"{BUNDLED_CATALOGUE!r} (its motors are the thesis' and invented "
                          "examples); the old name will go", FutureWarning, stacklevel=2)
        path = None
    if path is None:
        text = read_bundled_text(BUNDLED_CATALOGUE)
        source = f"(bundled) {BUNDLED_CATALOGUE}"
    else:
        p = Path(path)
        if p.suffix.lower() == ".csv":
            return read_catalogue_csv(p)
        text, source = read_text("catalogue", p), str(p)
    return parse_catalogue(parse_toml("catalogue", source, text), source)
