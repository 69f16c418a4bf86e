"""Small validators shared by the parameter dataclasses: each raises
:class:`hymac.errors.InputError` naming the field, the value and the constraint."""

from __future__ import annotations

import math
import re

from hymac.errors import InputError

__all__ = ["finite", "positive", "non_negative", "in_open_interval", "in_closed_interval",
           "COUNT_LIMITS", "COMMAND_LIMITS", "MAX_DESIGNS", "count", "file_name",
           "MAX_NAME_LENGTH", "NAME_RULE", "foreign_character", "title", "MAX_TITLE_LENGTH",
           "TITLE_RULE", "TITLE_REFUSED",
           "NUMBER", "WHOLE", "NUMBER_RULE", "WHOLE_RULE", "number", "bounded", "physical",
           "PHYSICAL_BOUNDS", "REDUCTION_RANGE", "MAX_SHAFT_INERTIA", "MIN_PERIOD",
           "MAX_PERIOD", "MAX_MASS", "MAX_LINK_INERTIA", "MAX_GRAVITY", "MAX_FORCE"]


_PRINTABLE_ASCII = re.compile(r"[\x20-\x7e\t]*")


def foreign_character(text: str, extra: str = "") -> str | None:
    """The first character of ``text`` that is neither printable ASCII (or a tab) nor one
    of ``extra``, else None: the one character whitelist of the text hymac reads as numbers,
    units and formulas (:mod:`hymac.units`, :mod:`hymac.expressions`).  Unicode look-alikes
    are refused rather than folded: ``float("６０")`` is 60 and Python's parser reads
    ``ｓｉｎ`` as ``sin``."""
    if _PRINTABLE_ASCII.fullmatch(text):
        return None
    return next((c for c in text if not _PRINTABLE_ASCII.fullmatch(c) and c not in extra),
                None)


NUMBER = r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
"""The one grammar of a number hymac reads from text (a command-line option, the number
of a quantity ``"60 mm"``, a cell of the design page): ASCII digits with an optional sign,
decimal point and exponent.  Python's ``float()`` also takes ``"６０"`` and other Unicode
digits, ``"1_000"``, surrounding spaces, ``"nan"`` and ``"inf"``; none is a number here."""

WHOLE = r"[-+]?[0-9]+"
"""The grammar of a whole number (a count, a port): ASCII digits with an optional sign."""

NUMBER_RULE = ("must be a number written in ASCII digits 0-9, with an optional sign, "
               "decimal point and exponent (60, -1.5, 2e-3; not nan, inf or 1_000)")
"""The constraint of :func:`number`, in the words of its error."""

WHOLE_RULE = "must be a whole number written in ASCII digits 0-9 (60, -2; not 1_000 or 1e3)"
"""The constraint of :func:`number` with ``whole=True``."""


def number(field: str, text: str, whole: bool = False) -> float | int:
    """``text`` read as a number by the grammar :data:`NUMBER` (or :data:`WHOLE`), after
    the character whitelist (:func:`foreign_character`): the one reader of the numbers of
    the command line.

    Raises
    ------
    hymac.errors.InputError
        ``field = 'text': must be a number written in ASCII digits ...`` (naming a foreign
        character and its code point, if one is the cause), or ``must be finite`` for a
        number beyond the largest double (``1e999``).
    """
    rule = WHOLE_RULE if whole else NUMBER_RULE
    bad = foreign_character(text)
    if bad is not None:
        raise InputError(field, text, f"{rule}; {bad!r} (U+{ord(bad):04X}) is not an "
                                      "ASCII character")
    if not re.fullmatch(WHOLE if whole else NUMBER, text):
        raise InputError(field, text, rule)
    if whole:
        try:
            return int(text)
        except ValueError:                  # more digits than int() converts (4,300)
            raise InputError(field, f"{len(text):,} digits", "must have at most 4,300 "
                                                             "digits") from None
    value = float(text)
    if not math.isfinite(value):
        raise InputError(field, text, "must be finite (at most 1.8e308 in magnitude)")
    return value


def finite(field: str, value: float) -> float:
    """Return ``float(value)`` or raise if it is not a finite real number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "must be a real number") from None
    if not math.isfinite(v):
        raise InputError(field, value, "must be finite")
    return v


def positive(field: str, value: float, unit: str = "") -> float:
    v = finite(field, value)
    if v <= 0.0:
        raise InputError(field, value, f"must be > 0{(' ' + unit) if unit else ''}")
    return v


def non_negative(field: str, value: float, unit: str = "") -> float:
    v = finite(field, value)
    if v < 0.0:
        raise InputError(field, value, f"must be >= 0{(' ' + unit) if unit else ''}")
    return v


def in_open_interval(field: str, value: float, low: float, high: float) -> float:
    v = finite(field, value)
    if not low < v < high:
        raise InputError(field, value, f"must lie strictly between {low:g} and {high:g}")
    return v


def in_closed_interval(field: str, value: float, low: float, high: float) -> float:
    v = finite(field, value)
    if not low <= v <= high:
        raise InputError(field, value, f"must lie in [{low:g}, {high:g}]")
    return v


# ------------------------------------------------------------------------- count limits
# Every count a user gives has a limit derived from the memory and time it takes, so that
# a typo such as 10^9 is refused at once instead of exhausting the machine.  Per-unit costs
# are measured on the thesis rig (2 GB of memory and a few minutes were taken as the
# budget of one command).
COUNT_LIMITS: dict[str, tuple[int, int, str]] = {
    # option: (smallest, largest, why the largest)
    "--points": (16, 100_000, "about 1.5 kB per sample of each motion in memory and a "
                              "58-column CSV row: 100,000 samples is about 150 MB a motion"),
    "--cycles": (1, 200, "a cycle is 1,800 RK4 steps (3,600 stage commands) at the thesis' "
                         "steps; 200 cycles at 100 inner steps is 3.6e6 steps, ~120 MB"),
    "--max-cycles": (1, 200, "as --cycles"),
    "--inner-steps": (1, 100, "stage commands are stored for every RK4 step (16 bytes each); "
                              "100 inner steps give 0.017 ms steps, far finer than L2/R2 = 0.22 ms"),
    "--kernel-table": (16, 1_000_000, "two float tables of N+1 points: 16 MB at 10^6"),
    "--master-ppr": (1, 1_048_576, "encoder pulses per revolution (20-bit encoders)"),
    "--patience": (1, 200, "as --cycles"),
    "--samples": (2, 200_000, "each output sample holds every bond's effort and flow: "
                              "~400 bytes for the hybrid graph, 80 MB at 200,000"),
    "--workers": (1, 256, "local worker processes, each ~200 MB"),
}
"""Limits of the count options of every command, by option name (also used for the same
quantity given in a config file)."""

COMMAND_LIMITS: dict[tuple[str, str], tuple[int, int, str]] = {
    ("export-cam", "--points"): (2, 1_000_000, "cam-table points, 8 bytes each and a text "
                                               "line in every export format; drives take at "
                                               "most a few thousand"),
    ("control", "--order"): (1, 500, "the harmonic balance solves a (2N+1)-square system "
                                     "per frequency"),
    ("two-input", "--points"): (16, 20_000, "samples per cycle of the two-input analysis, "
                                            "whose servo crank is solved sample by sample"),
    ("two-input", "--kernel-table"): (16, 65_536, "cells a turn of the tabulated linkage "
                                                  "terms: 16 band cells x 5 functions x 16 "
                                                  "bicubic coefficients, 10 kB a cell, 0.67 GB "
                                                  "at 65536"),
    ("two-input-size", "--points"): (16, 20_000, "as two-input --points (the same analysis)"),
    ("two-input-size", "--cycles"): (1, 10, "each confirmation run of the ac simulation "
                                            "steps some 10^4 control samples a cycle, and "
                                            "the walk makes up to 50 runs"),
    ("two-input-size", "--max-confirmation-runs"): (1, 50, "ac simulations of the walk, a "
                                                           "second or so each"),
}
"""Limits that differ for one command (``(command, option)``), or hold only for it."""

MAX_DESIGNS = 1_000_000
"""Most designs of one sweep (a design's figures take ~250 bytes in the results and the
design matrix 8 bytes a parameter; at ~10,000 designs/s a million take minutes)."""


def count(field: str, value: object, command: str | None = None) -> int:
    """``value`` as a whole-number count within the limits of ``field`` (an option name of
    :data:`COUNT_LIMITS`) for ``command``.

    Raises
    ------
    hymac.errors.InputError
        If ``value`` is not a whole number or is outside the limits (the message gives the
        limit and why).
    """
    key = (command or "", field)
    lo, hi, why = COMMAND_LIMITS[key] if key in COMMAND_LIMITS else COUNT_LIMITS[field]
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(field, value, "must be a whole number")
    if value < lo:
        raise InputError(field, value, f"must be >= {lo}")
    if value > hi:
        raise InputError(field, value, f"must be <= {hi:,} ({why})")
    return value


# ------------------------------------------------------------------------ file names
MAX_NAME_LENGTH = 64
"""Longest name a user gives that becomes part of an output file's name (a motion, a
path): the longest file name is 255 bytes, and a name carries suffixes such as
``-cascade-speed-step-large.csv``."""

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")

NAME_RULE = (f"must be a name of letters A-Z a-z, digits, '_', '.' and '-', starting with "
             f"a letter or a digit, without '..', at most {MAX_NAME_LENGTH} characters (it "
             "names the output files in --out)")
"""The constraint of :func:`file_name`, in the words of its error."""


def file_name(field: str, value: object) -> str:
    """``value`` if it may become part of an output file's name: ASCII letters, digits,
    ``_ . -``, starting with a letter or digit, no ``..``, at most :data:`MAX_NAME_LENGTH`
    characters (so no path separator, no absolute path, no hidden file, no ``..``: a name
    cannot write outside the output folder).  The one check of every name that the user
    gives and hymac writes a file under (the keys of ``[motions]`` and ``[paths]``).

    Raises
    ------
    hymac.errors.InputError
        ``field = value: must be a name of ...`` (:data:`NAME_RULE`).
    """
    if (not isinstance(value, str) or len(value) > MAX_NAME_LENGTH
            or not _NAME.fullmatch(value) or ".." in value):
        raise InputError(field, value, NAME_RULE)
    return value


MAX_TITLE_LENGTH = 200
"""Longest machine name (``name = "..."`` of a rig or a two-input TOML): it is the title
of the report and of the printed tables, one line."""


#: Unicode categories a machine's name may not hold (:func:`title`), with what they are:
#: control characters (C0, DEL, C1: a terminal's escapes), format characters (the bidi
#: controls U+202A-U+202E and U+2066-U+2069 reverse the text shown, zero-width ones hide),
#: and the line and paragraph separators (a name is one line).
TITLE_REFUSED = {"Cc": "a control character", "Cf": "a Unicode format character (bidi "
                 "controls such as U+202E reverse the text shown, zero-width ones hide)",
                 "Zl": "a line separator", "Zp": "a paragraph separator"}

TITLE_RULE = (f"must be a string of 1 to {MAX_TITLE_LENGTH} characters without control or "
              "format characters (the machine's name, the report's title)")
"""The constraint of :func:`title`, in the words of its error."""


def title(field: str, value: object) -> str:
    """``value`` if it is a machine's name: a string of 1 to :data:`MAX_TITLE_LENGTH`
    characters, not blank, without a character of the Unicode categories of
    :data:`TITLE_REFUSED` (control and format characters, line and paragraph separators:
    it is printed and titles the report, where a U+202E right-to-left override, escaped
    or not, shows the title reversed); ``name = {a = 1}`` used to title a report
    "{'a': 1}".

    Raises
    ------
    hymac.errors.InputError
        Naming ``field``, the value and the rule (:data:`TITLE_RULE`), with the first
        refused character's code point, name, category and place.
    """
    import unicodedata

    if not isinstance(value, str) or not value.strip() or len(value) > MAX_TITLE_LENGTH:
        raise InputError(field, value, TITLE_RULE)
    for i, c in enumerate(value):
        category = unicodedata.category(c)
        if category in TITLE_REFUSED:
            name = unicodedata.name(c, "")
            raise InputError(field, value, f"{TITLE_RULE}: character {i + 1} is U+"
                             f"{ord(c):04X}{' ' + name if name else ''}, "
                             f"{TITLE_REFUSED[category]}, category {category}")
    return value


# ----------------------------------------------------------------- physical bounds
# Bounds of the physical inputs of every machine file (a slider-crank or four-bar rig,
# :mod:`hymac.config`; a two-input machine, :mod:`hymac.config_two_input`), each with its
# reason: beyond them nothing is a machine any more, and the figures overflow (audit 13,
# item 4: gravity 1e30 m/s^2, a mass of 1e30 kg, a load of 1e15 N, a link inertia of
# 1e100 kg m^2 and a period of 1e5 s were analysed with exit 0).

#: Plausible drive ratios (motor speed / crank speed): the slider-crank's servo gear ratio
#: is bounded to 1000 (:class:`hymac.drives.machine_drives.ServoDrive`), and a reduction
#: below its reciprocal is a 1:1000 step-up that turns the motor 1000 times slower than its
#: crank.  Outside them nothing is a machine any more, and the figures overflow: the audit's
#: ``reduction = 1e-300`` gave an RMS torque of inf and a peak of 5.8e302 N m.
REDUCTION_RANGE = (1e-3, 1e3)
#: Most inertia on a motor or drive shaft, rotor plus flywheel [kg m^2]: the flywheels of
#: large mechanical presses are some 10^3 - 10^4 kg m^2; ten times that is beyond any of them.
MAX_SHAFT_INERTIA = 1e5
#: Shortest period of a motion or path [s]: the slider-crank config's plausibility bound
#: (:func:`hymac.config.implausible`, "motion periods in [10 ms, 100 s]"), refused for a
#: two-input machine.  10 ms is 6,000 cycles a minute, above the fastest high-speed presses
#: (some 4,000 strokes a minute); the torques grow as 1/period^2 (the audit's 1e-9 ms
#: printed 3.9e34 W).
MIN_PERIOD = 0.01
#: Longest period of a motion or path [s], refused for every machine.  100 s is 0.6 cycles a
#: minute, slower than any cyclic machine; the two-input closed-loop simulation takes at most
#: 20,000 RK4 steps a cycle (:mod:`hymac.simulation.two_input`), 5 ms steps at 100 s, and the
#: dc model's 200,000 steps at half its armature time constant (0.22 ms for the thesis'
#: motors) reach only some 20 s; the slider-crank's steps a cycle grow with the period too
#: (:mod:`hymac.simulation.steps`).
MAX_PERIOD = 100.0
#: Heaviest link, slider or ram [kg]: 100 t, above the slides of the largest mechanical
#: presses (some tens of tonnes); the audit's ``mass = "1e30 kg"`` ran with exit 0.
MAX_MASS = 1e5
#: Largest inertia of a link [kg m^2]: as :data:`MAX_SHAFT_INERTIA`, a link carrying a
#: flywheel can be no more than the largest flywheels (the audit gave 1e100).
MAX_LINK_INERTIA = MAX_SHAFT_INERTIA
#: Strongest gravity [m/s^2]: about 10 g; a machine on Earth sees 9.81 m/s^2 at most
#: (tilted: its component along -y), ten times that covers a machine on a moving vehicle.
#: The audit's ``gravity = "1e30 m/s^2"`` ran with exit 0.
MAX_GRAVITY = 100.0
#: Largest process force [N]: 1 GN, above the largest presses ever built (800 MN, a die
#: forging press); the audit's ``force = ["1e15 N", ...]`` ran with exit 0.
MAX_FORCE = 1e9

PHYSICAL_BOUNDS: dict[str, tuple[float, str]] = {
    "mass": (MAX_MASS, "kg: 100 t, above the slide of the largest mechanical press"),
    "link_inertia": (MAX_LINK_INERTIA, "kg m^2 of a link: ten times a large press's "
                                       "flywheel"),
    "shaft_inertia": (MAX_SHAFT_INERTIA, "kg m^2 on a motor or drive shaft: ten times a "
                                         "large press's flywheel"),
    "gravity": (MAX_GRAVITY, "m/s^2 along -y: about 10 g, ten times the Earth's"),
    "force": (MAX_FORCE, "N: 1 GN, above the largest press ever built, 800 MN"),
}
"""The upper bound of each kind of non-negative physical input and why (the lower bound
is 0), for :func:`physical`."""


def bounded(field: str, value: float, low: float, high: float, why: str) -> float:
    """``value`` if finite and within ``[low, high]``, else an InputError naming ``field``,
    the value and the range with ``why``."""
    v = finite(field, value)
    if not low <= v <= high:
        raise InputError(field, value, f"must lie in [{low:g}, {high:g}] ({why})")
    return v


def physical(field: str, value: float, kind: str, written: object = None) -> float:
    """``value`` [SI] if it lies in ``[0, high]``, the bound of ``kind`` (a key of
    :data:`PHYSICAL_BOUNDS`: ``[0, 1e5]`` kg for a mass ...); else an InputError naming
    ``field``, the value (``written``, the value as the user wrote it, if given) and the
    range with its reason."""
    high, why = PHYSICAL_BOUNDS[kind]
    v = finite(field, value)
    if not 0.0 <= v <= high:
        raise InputError(field, value if written is None else written,
                         f"must lie in [0, {high:g}] ({why})")
    return v
