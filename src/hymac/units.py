"""Units at the edge: turn a config value (a number in SI, or a string such as ``"60 mm"``,
``"1500 rpm"``, ``"50 ms"``) into an SI float.  Only :mod:`hymac.config` and the report
convert units; everything inside hymac is SI.

The spellings of :data:`DIMENSIONS` are looked up directly.  Any other unit is read by
pint (https://pint.readthedocs.io) after normalising the spellings of datasheets:
``3000 min^-1``, ``3000 1/min``, ``3000 RPM``, ``N·m``, ``3200 mNm``, ``kg·cm²``,
``kg*m2``, ``lbf in``, ``oz in`` (ounce-force inch), ``2.5 in``.  Only units built from
:data:`UNIT_NAMES` are accepted (no furlongs), and the result must have the field's
dimension.  A speed with no angle in its unit (``min^-1``, ``1/s``) counts revolutions,
as on motor datasheets: ``3000 min^-1`` = 3000 rpm.
"""

from __future__ import annotations

import math
import re

from hymac._validate import NUMBER, foreign_character
from hymac.errors import InputError

__all__ = ["DIMENSIONS", "to_si", "RPM", "UNIT_NAMES", "UNIT_SIGNS"]

RPM = 2.0 * math.pi / 60.0   # rad/s per rev/min

# dimension -> {unit spelling: factor to SI}
DIMENSIONS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6},
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0, "rev": 2.0 * math.pi},
    "speed": {"m/s": 1.0, "mm/s": 1e-3},
    "acceleration": {"m/s^2": 1.0, "m/s2": 1.0, "mm/s^2": 1e-3, "g0": 9.80665},
    "jerk": {"m/s^3": 1.0, "m/s3": 1.0},
    "angular_speed": {"rad/s": 1.0, "rpm": RPM, "deg/s": math.pi / 180.0},
    "mass": {"kg": 1.0, "g": 1e-3},
    "inertia": {"kg m^2": 1.0, "kg m2": 1.0, "kg*m^2": 1.0, "g cm^2": 1e-7, "kg cm^2": 1e-4},
    "torque": {"N m": 1.0, "Nm": 1.0, "N*m": 1.0, "mN m": 1e-3},
    "force": {"N": 1.0, "kN": 1e3},
    "power": {"W": 1.0, "kW": 1e3},
    "voltage": {"V": 1.0},
    "resistance": {"ohm": 1.0, "Ohm": 1.0},
    "inductance": {"H": 1.0, "mH": 1e-3},
    "emf_constant": {"V s/rad": 1.0, "V/(rad/s)": 1.0, "V/krpm": 1.0 / (1000.0 * RPM)},
    "torque_constant": {"N m/A": 1.0, "Nm/A": 1.0},
    "frequency": {"Hz": 1.0, "kHz": 1e3},
    "ratio": {"": 1.0, "%": 0.01},
}

#: The SI unit of each dimension (what pint converts to).
_SI = {"length": "m", "time": "s", "angle": "rad", "speed": "m/s", "acceleration": "m/s^2",
       "jerk": "m/s^3", "angular_speed": "rad/s", "mass": "kg", "inertia": "kg*m^2",
       "torque": "N*m", "force": "N", "power": "W", "voltage": "V", "resistance": "ohm",
       "inductance": "H", "emf_constant": "V*s/rad", "torque_constant": "N*m/A",
       "frequency": "Hz", "ratio": "dimensionless"}
#: Power of the angle in each dimension: a unit without an angle counts revolutions there.
_ANGLE_POWER = {"angle": 1, "angular_speed": 1, "emf_constant": -1}
#: Unit names pint may read (after normalisation), SI-prefixed forms included.
_ANGLES = {"rad", "mrad", "deg", "rev", "turn", "rpm", "krpm"}
UNIT_NAMES = frozenset({
    "m", "km", "cm", "mm", "um", "nm", "in", "inch", "ft", "s", "ms", "us", "min", "h",
    "g", "kg", "mg", "N", "kN", "mN", "lbf", "ozf", "W", "kW", "mW", "hp", "V", "kV", "mV",
    "A", "mA", "kA", "ohm", "mohm", "kohm", "H", "mH", "uH", "Hz", "kHz", "MHz", "percent",
    *_ANGLES})
#: The characters beyond ASCII a quantity's unit may hold (datasheet spellings: ``N·m``,
#: ``kg·cm²``, ``µm``, ``Ω``); any other is refused (:func:`hymac._validate.foreign_character`).
UNIT_SIGNS = "·⋅×⁰¹²³⁴⁵⁶⁷⁸⁹⁻µμΩ"
_SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
_WORDS = {"RPM": "rpm", "Rpm": "rpm", "rpm": "rpm", "krpm": "(1000*rpm)", "Nm": "N*m",
          "mNm": "mN*m", "kNm": "kN*m", "Ncm": "N*cm", "Nmm": "N*mm", "Ohm": "ohm", "Ω": "ohm",
          "%": "percent", "sec": "s", "lb": "lbf", "oz": "ozf", "turns": "turn", "revs": "rev"}
_REGISTRY = None


def _registry():
    global _REGISTRY
    if _REGISTRY is None:
        import pint
        _REGISTRY = pint.UnitRegistry()
    return _REGISTRY


def _normalise(unit: str) -> tuple[str, list[str]] | None:
    """A datasheet unit as a pint expression and the unit names in it (``"kg·cm²"`` ->
    ``"kg*cm^2"``, ``"mNm"`` -> ``"mN*m"``, ``"kg m2"`` -> ``"kg*m^2"``); None when it
    holds a name outside :data:`UNIT_NAMES` or a character that is not part of a unit."""
    u = unit.replace("µ", "u").replace("μ", "u").replace("Ω", "ohm")
    u = re.sub(r"[⁻]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+", lambda m: "^" + m.group(0).translate(_SUPERSCRIPT), u)
    u = re.sub(r"[·⋅×*]", " ", u)
    tokens = re.findall(r"[A-Za-z%]+|\^\s*-?\d+|\d+(?:\.\d+)?|[/()]|\S", u)
    out: list[str] = []
    names: list[str] = []
    previous = ""          # kind of the previous token: "name", "number", "op", ""
    for tok in tokens:
        if re.fullmatch(r"[A-Za-z%]+", tok):
            tok = _WORDS.get(tok, tok)
            for name in re.findall(r"[A-Za-z]+", tok):
                if name not in UNIT_NAMES:
                    return None
                names.append(name)
            kind = "name"
        elif tok.startswith("^") or (previous == "name" and re.fullmatch(r"\d+", tok)):
            if previous != "name" and out[-1:] != [")"]:
                return None
            out.append("^" + tok.lstrip("^").replace(" ", ""))
            continue
        elif re.fullmatch(r"\d+(?:\.\d+)?", tok):
            kind = "number"
        elif tok in "/()":
            kind = "op"
        else:
            return None
        if kind != "op" or tok == "(":
            if previous in ("name", "number") or out[-1:] == [")"]:
                out.append("*")
        out.append(tok)
        previous = kind if tok != ")" else "name"
    if not names:
        return None
    return "".join(out), names


def _pint_factor(unit: str, dimension: str) -> float | None:
    """SI factor of ``unit`` for ``dimension`` read by pint, or None (not a unit of it)."""
    norm = _normalise(unit)
    if norm is None:
        return None
    expr, names = norm
    power = _ANGLE_POWER.get(dimension, 0)
    has_angle = any(n in _ANGLES for n in names)
    if (has_angle and power == 0) or (dimension == "angle" and not has_angle):
        return None      # pint takes the radian as a pure number: keep angles apart
    ureg = _registry()
    try:
        q = ureg.parse_expression(expr)
        factor = float((1.0 * q).to(_SI[dimension]).magnitude)
    except Exception:    # noqa: BLE001 - pint's parse and dimensionality errors alike
        return None
    if power and not has_angle:
        factor *= (2.0 * math.pi) ** power      # min^-1 counts revolutions
    return factor


_NUMBER_UNIT = re.compile(rf"^\s*({NUMBER})\s*(.*?)\s*$", re.ASCII)


MAX_MAGNITUDE = 1e100
"""Largest magnitude of any physical input in SI units: squares and products of such
values (J w^2, m v^2) stay far inside double precision (1.8e308)."""


def to_si(field: str, value: object, dimension: str) -> float:
    """Convert ``value`` of physical ``dimension`` to SI.

    Parameters
    ----------
    field : str
        Dotted field name, for the error message.
    value : float or str
        A number (taken as SI) or a string ``"<number> <unit>"``.
    dimension : str
        A key of :data:`DIMENSIONS`.

    Raises
    ------
    InputError
        If the value is not a number or the unit is not one of the dimension's units.
    """
    units = DIMENSIONS[dimension]
    if isinstance(value, bool):
        raise InputError(field, value, "must be a number, not true/false")
    if isinstance(value, (int, float)):
        v = float(value)
    elif isinstance(value, str):
        bad = foreign_character(value, UNIT_SIGNS)
        if bad is not None:
            raise InputError(field, value, f"contains the character {bad!r} "
                                           f"(U+{ord(bad):04X}); a quantity is written in "
                                           "ASCII (digits 0-9), its unit also with "
                                           f"{' '.join(UNIT_SIGNS)}")
        m = _NUMBER_UNIT.match(value)
        if not m:
            raise InputError(field, value, f"must be a number or '<number> <unit>' with unit "
                                           f"one of {', '.join(repr(u) for u in units)}")
        number, unit = m.groups()
        factor = units.get(unit)
        if factor is None and unit:
            factor = _pint_factor(unit, dimension)
        if factor is None:
            kind = dimension.replace("_", " ")
            article = "an" if kind[0] in "aeiou" else "a"
            known = ", ".join(repr(u) for u in units if u)
            if not unit:
                raise InputError(field, value, f"a number in a string needs its unit, "
                                               f"'<number> <unit>' ({kind}: {known}), or write "
                                               "the plain number, in SI")
            raise InputError(field, value, f"unknown unit {unit!r} for {article} {kind}; "
                                           f"use one of {known}")
        v = float(number) * factor
    else:
        raise InputError(field, value, "must be a number or a string with a unit")
    if not math.isfinite(v):
        raise InputError(field, value, "must be finite")
    if abs(v) > MAX_MAGNITUDE:
        raise InputError(field, value, f"is beyond any machine (|value| > {MAX_MAGNITUDE:g} in SI): "
                                       "the dynamics would overflow double precision")
    return v
