"""Catalogues of AC drives: servo motors with their drives, squirrel-cage induction motors
and gearboxes, with the source of every entry.

The dc-motor catalogue of :mod:`hymac.drives.catalogue` (``[[motor]]`` tables) stays as it
is; this format holds the three kinds a machine builder buys today.

TOML (one table array per kind; numbers in SI or strings with units)::

    title = "..."
    generated = false          # true: a synthetic catalogue (benchmarks), no sources needed
    example = false            # true: generic, invented entries (never real products)

    [[servo]]
    name = "AM8011-wByz"
    source = "Beckhoff, Documentation AM8000/AM8500, v2.4 (2015-01-05), Documented motors"
    stall_torque = "0.20 Nm"        # M0, continuous at standstill
    stall_current = 0.76            # I0 [A rms]
    rated_speed = "8000 rpm"        # at the supply below
    inertia = "0.0294 kg cm^2"      # rotor, without brake
    mains_voltage = 230             # [V ac]; or bus_voltage [V dc]
    # optional: rated_torque, rated_current, rated_power (checked against T_N w_N),
    #   peak_torque | peak_current | peak_current_ratio, max_speed, torque_constant,
    #   emf_constant ("V/krpm", rms line-line), resistance_line_line | resistance_phase,
    #   inductance_line_line | inductance_phase (star equivalent, e.g. Siemens' L_D),
    #   pole_pairs, thermal_time_constant ("min"), winding_rise [K], ambient [degC],
    #   insulation_class, price, derived (list: how each derived value was obtained),
    #   assumed (list: what the entry had to assume where the source is silent)
    # stall_torque/stall_current may be left out when the datasheet gives only the rated
    # point (e.g. Yaskawa): the rated torque is then taken as continuous at every speed.

    [[induction]]
    name = "..."; source = "..."
    rated_power = "1.5 kW"; rated_speed = "1440 rpm"; rated_torque = "9.9 Nm"
    poles = 4; frequency = "50 Hz"; voltage = 400; rated_current = 3.3
    power_factor = 0.8; efficiency = 0.84; breakdown_torque_ratio = 3.0
    inertia = "0.004 kg m^2"        # optional: locked_rotor_torque_ratio, price

    [[gearbox]]
    name = "..."; source = "..."
    ratio = 5; efficiency = 0.97; inertia = "0.2 kg cm^2"
    nominal_torque = "20 Nm"; peak_torque = "32 Nm"; max_input_speed = "7000 rpm"
    # optional: nominal_input_speed, price

CSV: one row per entry with a ``kind`` column (``servo``, ``induction``, ``gearbox``) and
the keys above as the header (empty cells are absent); :func:`write_drive_catalogue_csv`
writes one that :func:`load_drive_catalogue` reads back.

Every entry of a catalogue that is neither ``generated`` nor ``example`` must name its
``source`` document; an entry without one is refused (:class:`~hymac.errors.InputError`).
Values a datasheet does not give are left out; the models then say what they cannot check
(e.g. no winding resistance: the voltage limit counts the back-EMF only).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from hymac.drives.gearbox import Gearbox
from hymac.io import parse_toml, read_bundled_text, read_text as read_input_text
from hymac.tables import refuse_unknown
from hymac.drives.induction import InductionMotor
from hymac.drives.pmsm import PMSM
from hymac.drives.thermal import INSULATION_CLASSES, ThermalNetwork
from hymac._validate import non_negative, positive
from hymac.errors import InputError
from hymac.units import to_si

__all__ = ["ServoEntry", "InductionEntry", "DriveCatalogue", "load_drive_catalogue",
           "parse_drive_catalogue", "write_drive_catalogue_csv", "is_drive_catalogue",
           "BUNDLED_SERVO_CATALOGUE", "EXAMPLE_CATALOGUE", "KINDS"]

BUNDLED_SERVO_CATALOGUE = "drives-sourced.toml"
EXAMPLE_CATALOGUE = "drives-example.toml"
KINDS = ("servo", "induction", "gearbox")

_SERVO = {"name": None, "source": None, "stall_torque": "torque", "stall_current": "ratio",
          "rated_speed": "angular_speed", "inertia": "inertia", "mains_voltage": "voltage",
          "bus_voltage": "voltage", "rated_torque": "torque", "peak_torque": "torque",
          "peak_current": "ratio", "max_speed": "angular_speed",
          "torque_constant": "torque_constant", "emf_constant": "emf_constant",
          "resistance_line_line": "resistance", "inductance_line_line": "inductance",
          "pole_pairs": "int", "thermal_time_constant": "time", "winding_rise": "ratio",
          "ambient": "ratio", "insulation_class": None, "price": "ratio", "derived": "list",
          "peak_current_ratio": "ratio", "resistance_phase": "resistance",
          "inductance_phase": "inductance", "rated_current": "ratio", "rated_power": "power",
          "assumed": "list"}
_SERVO_REQUIRED = ("name", "rated_speed", "inertia")
_INDUCTION = {"name": None, "source": None, "rated_power": "power",
              "rated_speed": "angular_speed", "rated_torque": "torque", "poles": "int",
              "frequency": "frequency", "voltage": "voltage", "rated_current": "ratio",
              "power_factor": "ratio", "efficiency": "ratio",
              "breakdown_torque_ratio": "ratio", "inertia": "inertia",
              "locked_rotor_torque_ratio": "ratio", "price": "ratio", "derived": "list",
              "thermal_time_constant": "time", "insulation_class": None, "assumed": "list"}
_INDUCTION_REQUIRED = ("name", "rated_power", "rated_speed", "rated_torque", "poles",
                       "frequency", "voltage", "rated_current", "power_factor", "efficiency",
                       "breakdown_torque_ratio", "inertia")
_GEARBOX = {"name": None, "source": None, "ratio": "ratio", "efficiency": "ratio",
            "inertia": "inertia", "nominal_torque": "torque", "peak_torque": "torque",
            "max_input_speed": "angular_speed", "nominal_input_speed": "angular_speed",
            "price": "ratio", "derived": "list"}
_GEARBOX_REQUIRED = ("name", "ratio", "efficiency", "inertia", "nominal_torque",
                     "peak_torque", "max_input_speed")
_SCHEMA = {"servo": (_SERVO, _SERVO_REQUIRED), "induction": (_INDUCTION, _INDUCTION_REQUIRED),
           "gearbox": (_GEARBOX, _GEARBOX_REQUIRED)}


@dataclass(frozen=True)
class ServoEntry:
    """A servo motor with its drive as the catalogue states it, and the :class:`PMSM` and
    :class:`ThermalNetwork` built from it.

    Attributes
    ----------
    name, source : str
    motor : PMSM
    thermal : ThermalNetwork
        From the rated rise (default 100 K over 40 degC, the rating basis of Beckhoff and
        Kollmorgen datasheets) at the stall loss and the thermal time constant (default
        ``assumed_time_constant``, flagged in ``assumed``).
    rated_loss : float
        Copper loss at I_0 used to scale the network: 3 R I_0^2 with the datasheet R, or
        1 W in relative units when R is not given. [W]
    derived, assumed : tuple of str
        How derived values were obtained; what the models had to assume.
    price : float or None
    generated, example : bool
    stated_rated_power : float or None
        The datasheet's rated output, where it states one (checked against T_N w_N). [W]
    """

    name: str
    source: str
    motor: PMSM
    thermal: ThermalNetwork
    rated_loss: float
    derived: tuple = ()
    assumed: tuple = ()
    price: float | None = None
    generated: bool = False
    example: bool = False
    stated_rated_power: float | None = None

    @property
    def rated_power(self) -> float:
        """T_N w_N. [W]"""
        return self.motor.rated_power


@dataclass(frozen=True)
class InductionEntry:
    """An induction motor of a catalogue with its thermal network (stall loss = rated
    loss P_N (1/eta - 1), rated rise of its insulation class' limit over 40 degC less
    10 K margin, time constant ``thermal_time_constant`` or 30 min, flagged)."""

    name: str
    source: str
    motor: InductionMotor
    thermal: ThermalNetwork
    derived: tuple = ()
    assumed: tuple = ()
    price: float | None = None
    generated: bool = False
    example: bool = False

    @property
    def rated_power(self) -> float:
        return self.motor.rated_power


@dataclass(frozen=True)
class DriveCatalogue:
    """Servo, induction and gearbox entries of one or more catalogue files."""

    servos: tuple = ()
    inductions: tuple = ()
    gearboxes: tuple = ()
    source: str = ""
    generated: bool = False
    example: bool = False

    def __post_init__(self) -> None:
        if not (self.servos or self.inductions or self.gearboxes):
            raise InputError("catalogue", self.source or "(empty)",
                             "must list at least one [[servo]], [[induction]] or [[gearbox]]")
        for kind, items in (("servo", self.servos), ("induction", self.inductions),
                            ("gearbox", self.gearboxes)):
            seen = set()
            for i, e in enumerate(items):
                if e.name in seen:
                    raise InputError(f"{kind}[{i}].name", e.name, "is used twice in the catalogue")
                seen.add(e.name)

    def __len__(self) -> int:
        return len(self.servos) + len(self.inductions) + len(self.gearboxes)


def _value(kind: str, where: str, key: str, dim, value):
    if dim is None:
        if not isinstance(value, str):
            raise InputError(f"{where}.{key}", value, "must be a string")
        return value
    if dim == "list":
        if isinstance(value, str):
            return tuple(v.strip() for v in value.split(";") if v.strip())
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise InputError(f"{where}.{key}", value, "must be a list of strings")
        return tuple(value)
    if dim == "int":
        if isinstance(value, str):
            try:
                value = int(value)
            except ValueError:
                raise InputError(f"{where}.{key}", value, "must be an integer") from None
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise InputError(f"{where}.{key}", value, "must be an integer >= 1")
        return value
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    return to_si(f"{where}.{key}", value, dim)


def _row(kind: str, row: Mapping[str, Any], where: str, need_source: bool) -> dict:
    schema, required = _SCHEMA[kind]
    if not isinstance(row, Mapping):
        raise InputError(where, row, f"must be a table of {kind} data")
    refuse_unknown(row, {*schema, "kind"}, where)
    out = {}
    for key, dim in schema.items():
        v = row.get(key)
        if v is None or v == "":
            continue
        out[key] = _value(kind, where, key, dim, v)
    for key in required:
        if key not in out:
            raise InputError(f"{where}.{key}", None, "is required but missing")
    if need_source and not str(out.get("source", "")).strip():
        raise InputError(f"{where}.source", out.get("source"),
                         "every entry of a catalogue of real products must name its source "
                         "document (or mark the file example = true / generated = true)")
    return out


#: Written servo fields that must be > 0 and those that must be >= 0 (checked as written,
#: before anything is derived from them, so that an error names the field the user wrote).
_SERVO_POSITIVE = ("stall_torque", "stall_current", "rated_torque", "rated_current",
                   "peak_torque", "peak_current", "peak_current_ratio", "torque_constant",
                   "emf_constant", "bus_voltage", "mains_voltage", "rated_speed", "max_speed",
                   "thermal_time_constant", "winding_rise", "rated_power")
_SERVO_NON_NEGATIVE = ("inertia", "resistance_line_line", "resistance_phase",
                       "inductance_line_line", "inductance_phase", "price")

#: A derived PMSM field -> the written fields it comes from (in the order they are tried),
#: to name in an error about a relation between values (e.g. peak below stall torque).
_SERVO_WRITTEN = {"torque_constant": ("torque_constant", "stall_current", "stall_torque"),
                  "peak_torque": ("peak_torque", "peak_current", "peak_current_ratio"),
                  "rated_torque": ("rated_torque", "stall_torque"),
                  "bus_voltage": ("bus_voltage", "mains_voltage"),
                  "resistance": ("resistance_line_line", "resistance_phase"),
                  "inductance": ("inductance_line_line", "inductance_phase"),
                  "max_speed": ("max_speed", "rated_speed")}


def _servo(r: dict, where: str, generated: bool, example: bool,
           assumed_time_constant: float = 1800.0) -> ServoEntry:
    derived, assumed = list(r.get("derived", ())), list(r.get("assumed", ()))
    for key in _SERVO_POSITIVE:
        if key in r:
            positive(f"{where}.{key}", r[key])
    for key in _SERVO_NON_NEGATIVE:
        if key in r:
            non_negative(f"{where}.{key}", r[key])
    r = dict(r)
    if "stall_torque" not in r:
        if "rated_torque" not in r:
            raise InputError(f"{where}.stall_torque", None,
                             "give stall_torque (M0) or at least rated_torque")
        r["stall_torque"] = r["rated_torque"]
        assumed.append("no stall torque: continuous torque = rated torque at every speed "
                       "(conservative below the rated speed)")
    if "stall_current" not in r:
        if "torque_constant" in r:
            r["stall_current"] = r["stall_torque"] / r["torque_constant"]
            derived.append("stall_current = stall_torque / torque_constant")
        elif "rated_current" in r and r["stall_torque"] == r.get("rated_torque"):
            r["stall_current"] = r["rated_current"]
        else:
            raise InputError(f"{where}.stall_current", None,
                             "give stall_current or torque_constant")
    kt = r.get("torque_constant")
    if kt is None:
        kt = r["stall_torque"] / r["stall_current"]
        derived.append("torque_constant = stall_torque / stall_current (M0 = I0 KT)")
    if "bus_voltage" in r:
        vdc = r["bus_voltage"]
    elif "mains_voltage" in r:
        vdc = math.sqrt(2.0) * r["mains_voltage"]
        derived.append(f"bus_voltage = sqrt2 x mains ({vdc:.0f} V, 3-phase diode rectifier)")
    else:
        raise InputError(f"{where}.bus_voltage", None, "give bus_voltage or mains_voltage")
    if "peak_torque" in r:
        t_peak = r["peak_torque"]
    elif "peak_current" in r:
        t_peak = kt * r["peak_current"]
        derived.append("peak_torque = torque_constant x peak_current")
    elif "peak_current_ratio" in r:
        t_peak = kt * r["peak_current_ratio"] * r["stall_current"]
        derived.append(f"peak_torque = torque_constant x {r['peak_current_ratio']:g} stall_current"
                       " (the datasheet's stated peak-current ratio)")
    else:
        raise InputError(f"{where}.peak_torque", None,
                         "give peak_torque, peak_current or peak_current_ratio")
    t_rated = r.get("rated_torque")
    if t_rated is None:
        t_rated = r["stall_torque"]
        assumed.append("no rated torque: continuous torque = stall torque up to rated speed "
                       "(speed derating unknown, optimistic)")
    for key in ("resistance", "inductance"):
        if f"{key}_phase" in r:
            if f"{key}_line_line" in r:
                raise InputError(f"{where}.{key}_phase", r[f"{key}_phase"],
                                 f"give {key}_phase or {key}_line_line, not both")
            r[f"{key}_line_line"] = 2.0 * r[f"{key}_phase"]
    rll, lll = r.get("resistance_line_line"), r.get("inductance_line_line")
    if r.get("emf_constant") is None:
        assumed.append("no voltage constant: Ke = Kt / sqrt 3 (ideal sinusoidal machine)")
    if rll is None:
        assumed.append("no winding resistance: voltage limit from back-EMF only; temperatures "
                       "in units of the rated rise")
    if lll is None:
        assumed.append("no inductance: voltage limit without the L w I drop")
    p = r.get("pole_pairs")
    if p is None:
        if lll is not None:
            raise InputError(f"{where}.pole_pairs", None, "is needed with inductance_line_line")
        p = 1
    w_rated = r["rated_speed"]
    w_max = r.get("max_speed", w_rated)
    if "max_speed" not in r:
        assumed.append("max_speed = rated_speed (no mechanical limit given)")
    try:
        motor = PMSM(torque_constant=kt, resistance=0.0 if rll is None else rll / 2.0,
                     inductance=0.0 if lll is None else lll / 2.0, pole_pairs=p,
                     inertia=r["inertia"], stall_torque=r["stall_torque"],
                     rated_torque=t_rated, rated_speed=w_rated, peak_torque=t_peak,
                     max_speed=max(w_max, w_rated), bus_voltage=vdc,
                     emf_constant=r.get("emf_constant"), name=where)
    except InputError as exc:              # a derived value: name the field written
        key = exc.field.rpartition(".")[2]
        written = next((k for k in _SERVO_WRITTEN.get(key, (key,)) if k in r), key)
        if written == key:
            raise
        raise InputError(f"{where}.{written}", r[written],
                         f"gives {key} = {exc.value}, which {exc.constraint}") from None
    rise = r.get("winding_rise", 100.0)
    amb = r.get("ambient", 40.0)
    tau = r.get("thermal_time_constant")
    if tau is None:
        tau = assumed_time_constant
        assumed.append(f"thermal time constant {tau / 60:g} min (not given)")
    # copper loss at I_0 with the resistance at 20 degC; the network is scaled so that this
    # loss, with the winding at its rated temperature, gives exactly the rated rise
    loss0 = float(motor.copper_loss(r["stall_torque"])) if rll is not None else 1.0
    ins = r.get("insulation_class", "F")
    if "insulation_class" not in r:
        assumed.append("insulation class F (not given)")
    if ins not in INSULATION_CLASSES:
        raise InputError(f"{where}.insulation_class", ins,
                         "must be one of " + ", ".join(INSULATION_CLASSES))
    # the rating is the rise at the stall loss with the winding hot: alpha = 0 in relative
    # units (no R), else the network carries R(T) and the loss is referred to 20 degC
    alpha = 0.0 if rll is None else 0.00393
    net = ThermalNetwork.from_rating(loss0 * (1.0 + alpha * (amb + rise - 20.0)), rise, tau,
                                     ambient=amb, insulation_class=ins,
                                     max_winding_temperature=amb + rise, alpha=alpha)
    return ServoEntry(r["name"], r.get("source", ""), motor, net, loss0, tuple(derived),
                      tuple(dict.fromkeys(assumed)), r.get("price"), generated, example,
                      r.get("rated_power"))


def _induction(r: dict, where: str, generated: bool, example: bool) -> InductionEntry:
    derived, assumed = list(r.get("derived", ())), list(r.get("assumed", ()))
    if "insulation_class" not in r:
        assumed.append("insulation class F (not given)")
    if r["poles"] % 2:
        raise InputError(f"{where}.poles", r["poles"], "must be even")
    m = InductionMotor(rated_power=r["rated_power"], rated_speed=r["rated_speed"],
                       rated_torque=r["rated_torque"], pole_pairs=r["poles"] // 2,
                       frequency=r["frequency"], rated_current=r["rated_current"],
                       power_factor=r["power_factor"], efficiency=r["efficiency"],
                       breakdown_torque_ratio=r["breakdown_torque_ratio"], inertia=r["inertia"],
                       voltage=r["voltage"],
                       locked_rotor_torque_ratio=r.get("locked_rotor_torque_ratio"), name=where)
    ins = r.get("insulation_class", "F")
    loss = m.rated_power * (1.0 / m.efficiency - 1.0)
    tau = r.get("thermal_time_constant")
    if tau is None:
        tau = 1800.0
        assumed.append("thermal time constant 30 min (not given)")
    limit = INSULATION_CLASSES.get(ins)
    if limit is None:
        raise InputError(f"{where}.insulation_class", ins,
                         "must be one of " + ", ".join(INSULATION_CLASSES))
    rise = limit - 40.0 - 10.0
    assumed.append(f"rated loss P_N (1/eta - 1) = {loss:.0f} W heats the winding to the "
                   f"class {ins} limit less 10 K; copper share of losses ~ (I/I_N)^2")
    net = ThermalNetwork.from_rating(loss, rise, tau, ambient=40.0, insulation_class=ins,
                                     alpha=0.0)
    return InductionEntry(r["name"], r.get("source", ""), m, net, tuple(derived),
                          tuple(dict.fromkeys(assumed)), r.get("price"), generated, example)


def _gearbox(r: dict, where: str, generated: bool) -> Gearbox:
    try:
        return Gearbox(r["name"], r["ratio"], r["efficiency"], r["inertia"], r["nominal_torque"],
                       r["peak_torque"], r["max_input_speed"], r.get("nominal_input_speed"),
                       r.get("price"), r.get("source", ""), generated)
    except InputError as exc:
        raise InputError(exc.field.replace(f"gearbox[{r['name']!r}]", where), exc.value,
                         exc.constraint) from None


def parse_drive_catalogue(data: Mapping[str, Any], source: str = "") -> DriveCatalogue:
    """A :class:`DriveCatalogue` from a parsed TOML mapping (module docstring)."""
    if not isinstance(data, Mapping):
        raise InputError("catalogue", source, "must be a TOML table")
    refuse_unknown(data, {*KINDS, "title", "note", "generated", "example"}, "")
    generated, example = data.get("generated", False), data.get("example", False)
    for k, v in (("generated", generated), ("example", example)):
        if not isinstance(v, bool):
            raise InputError(k, v, "must be true or false")
    need = not (generated or example)
    out = {k: [] for k in KINDS}
    for kind in KINDS:
        rows = data.get(kind, [])
        if not isinstance(rows, list):
            raise InputError(kind, rows, f"must be an array of tables ([[{kind}]])")
        for i, raw in enumerate(rows):
            where = f"{kind}[{i}]"
            r = _row(kind, raw, where, need)
            if kind == "servo":
                out[kind].append(_servo(r, where, generated, example))
            elif kind == "induction":
                out[kind].append(_induction(r, where, generated, example))
            else:
                out[kind].append(_gearbox(r, where, generated))
    return DriveCatalogue(tuple(out["servo"]), tuple(out["induction"]), tuple(out["gearbox"]),
                          source, generated, example)


def _read_csv(path: Path) -> dict:
    data: dict = {k: [] for k in KINDS}
    text = read_input_text("catalogue", path)           # UTF-8, size-checked
    for i, r in enumerate(csv.DictReader(io.StringIO(text, newline=""))):
        if None in r:
            raise InputError(f"row[{i}]", r[None], "has more cells than the header")
        kind = (r.get("kind") or "").strip()
        if kind in ("generated", "example"):
            continue
        if kind not in KINDS:
            raise InputError(f"row[{i}].kind", kind, "must be servo, induction or gearbox")
        data[kind].append({k.strip(): v.strip() for k, v in r.items()
                           if k != "kind" and v not in (None, "") and v.strip()})
    return data


def write_drive_catalogue_csv(catalogue: DriveCatalogue, path: str | Path) -> Path:
    """Write the gearboxes and the raw fields of servo and induction entries needed to
    rebuild them (SI) as one CSV with a ``kind`` column (atomically)."""
    from hymac.io import atomic_write_text

    keys = ["kind"] + sorted(set(_SERVO) | set(_INDUCTION) | set(_GEARBOX))
    buf = io.StringIO()
    w = csv.DictWriter(buf, keys)
    w.writeheader()
    for e in catalogue.servos:
        m = e.motor
        w.writerow({"kind": "servo", "name": e.name, "source": e.source,
                    "stall_torque": repr(m.stall_torque),
                    "stall_current": repr(m.stall_torque / m.torque_constant),
                    "torque_constant": repr(m.torque_constant),
                    "rated_speed": repr(m.rated_speed), "inertia": repr(m.inertia),
                    "bus_voltage": repr(m.bus_voltage), "rated_torque": repr(m.rated_torque),
                    "peak_torque": repr(m.peak_torque), "max_speed": repr(m.max_speed),
                    "emf_constant": "" if m.emf_constant is None else repr(m.emf_constant),
                    "resistance_line_line": repr(2 * m.resistance) if m.resistance else "",
                    "inductance_line_line": repr(2 * m.inductance) if m.inductance else "",
                    "pole_pairs": m.pole_pairs if m.inductance else "",
                    "thermal_time_constant": repr((e.thermal.c_winding + e.thermal.c_housing)
                                                  * (e.thermal.r_winding_housing
                                                     + e.thermal.r_housing_ambient)),
                    "winding_rise": repr(e.thermal.limit - e.thermal.ambient),
                    "ambient": repr(e.thermal.ambient),
                    "insulation_class": e.thermal.insulation_class,
                    "rated_power": "" if e.stated_rated_power is None
                    else repr(e.stated_rated_power),
                    "assumed": "; ".join(e.assumed), "derived": "; ".join(e.derived),
                    "price": "" if e.price is None else repr(e.price)})
    for e in catalogue.inductions:
        m = e.motor
        w.writerow({"kind": "induction", "name": e.name, "source": e.source,
                    "rated_power": repr(m.rated_power), "rated_speed": repr(m.rated_speed),
                    "rated_torque": repr(m.rated_torque), "poles": 2 * m.pole_pairs,
                    "frequency": repr(m.frequency), "voltage": repr(m.voltage),
                    "rated_current": repr(m.rated_current), "power_factor": repr(m.power_factor),
                    "efficiency": repr(m.efficiency),
                    "breakdown_torque_ratio": repr(m.breakdown_torque_ratio),
                    "inertia": repr(m.inertia), "insulation_class": e.thermal.insulation_class,
                    "locked_rotor_torque_ratio": "" if m.locked_rotor_torque_ratio is None
                    else repr(m.locked_rotor_torque_ratio),
                    "assumed": "; ".join(e.assumed), "derived": "; ".join(e.derived),
                    "thermal_time_constant": repr((e.thermal.c_winding + e.thermal.c_housing)
                                                  * (e.thermal.r_winding_housing
                                                     + e.thermal.r_housing_ambient)),
                    "price": "" if e.price is None else repr(e.price)})
    for g in catalogue.gearboxes:
        w.writerow({"kind": "gearbox", "name": g.name, "source": g.source,
                    "ratio": repr(g.ratio), "efficiency": repr(g.efficiency),
                    "inertia": repr(g.inertia), "nominal_torque": repr(g.nominal_torque),
                    "peak_torque": repr(g.peak_torque), "max_input_speed": repr(g.max_input_speed),
                    "nominal_input_speed": "" if g.nominal_input_speed is None
                    else repr(g.nominal_input_speed),
                    "price": "" if g.price is None else repr(g.price)})
    return atomic_write_text(Path(path), buf.getvalue())


def is_drive_catalogue(path: str | Path | None) -> bool:
    """True when ``path`` is a drive catalogue (``[[servo]]``/``[[induction]]``/``[[gearbox]]``
    tables, or a CSV with a ``kind`` column) rather than a dc ``[[motor]]`` catalogue."""
    if path is None:
        return False
    p = Path(path)
    if not p.is_file():
        return False
    try:
        text = read_input_text("catalogue", p)
    except InputError:               # unreadable: the dc catalogue's reader names why
        return False
    if p.suffix.lower() == ".csv":
        header = text.splitlines()[0] if text else ""
        return "kind" in [h.strip() for h in header.split(",")]
    try:
        data = parse_toml("catalogue", str(p), text)
    except InputError:
        return False
    return any(k in data for k in KINDS)


def load_drive_catalogue(*paths, generated: bool | None = None) -> DriveCatalogue:
    """Load and merge drive catalogues (``.toml`` or ``.csv``; the name of a bundled file
    such as ``"drives-sourced.toml"`` or ``"drives-example.toml"`` also works).

    ``generated`` (CSV only, which has no header flags): treat the rows as a generated
    catalogue; else each row must name its source."""
    if not paths:
        paths = (BUNDLED_SERVO_CATALOGUE,)
    cats = []
    for path in paths:
        p = Path(path)
        if not p.exists():                  # a device or a FIFO: read_text says what it is
            bundled = resources.files("hymac.data").joinpath(str(path))
            if p.parent == Path(".") and bundled.is_file():
                text, src = read_bundled_text(str(path)), f"(bundled) {path}"
            else:
                raise InputError("catalogue", str(p), "no such file")
        elif p.suffix.lower() == ".csv":
            data = _read_csv(p)
            if generated:
                data["generated"] = True
            cats.append(parse_drive_catalogue(data, str(p)))
            continue
        else:
            text, src = read_input_text("catalogue", p), str(p)
        cats.append(parse_drive_catalogue(parse_toml("catalogue", src, text), src))
    if len(cats) == 1:
        return cats[0]
    return DriveCatalogue(sum((c.servos for c in cats), ()), sum((c.inductions for c in cats), ()),
                          sum((c.gearboxes for c in cats), ()),
                          " + ".join(c.source for c in cats),
                          any(c.generated for c in cats), any(c.example for c in cats))
