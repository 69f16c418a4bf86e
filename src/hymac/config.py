"""TOML configuration: a rig file becomes a :class:`~hymac.rig.Rig`.

This module only parses and validates; the domain objects it builds (:class:`~hymac.rig.Rig`,
:class:`~hymac.rig.Gains`, :class:`~hymac.rig.Controller`, :class:`~hymac.motion.spec.MotionSpec`,
:class:`~hymac.motion.spec.ProcessLoad`) live in :mod:`hymac.rig` and :mod:`hymac.motion.spec`
(and are re-exported here for existing scripts), the ``[motions]`` table is parsed by
:mod:`hymac.motion.table`, and every table is walked with :class:`hymac.tables.Table`.

The schema is the one of the bundled thesis rig (``hymac/data/thesis-rig.toml``, also in
``thesis-rig.toml`` of ``hymac examples``).  Numbers are SI; any scalar may instead be a string with a
unit (``crank_radius = "60 mm"``, ``period = "300 ms"``); knot tables may name their column
units with ``knot_units = ["ms", "mm", "mm/s", "m/s^2"]``.  Every value is validated and
every unknown key is refused, with an :class:`~hymac.errors.InputError` naming the field.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any, Mapping

from hymac._validate import MAX_PERIOD, MIN_PERIOD, physical, positive, title
from hymac.drives.dc_motor import DCMotor
from hymac.drives.machine_drives import parse_constant_drive, parse_servo_drive
from hymac.drivetrain.differential import Differential
from hymac.errors import HymacWarning, InputError
from hymac.io import parse_toml, read_bundled_text, read_text
from hymac.linkage import LinkInertia, LumpedInertia, SliderCrank
from hymac.linkage.four_bar import FourBar, FourBarInertia
from hymac.motion.table import parse_motions
from hymac.rig import Controller, Gains, MotionSpec, ProcessLoad, Rig, with_motion
from hymac.tables import Table, as_written
from hymac.units import RPM, to_si

__all__ = ["load_rig", "parse_rig", "parse_linkage", "parse_motions", "implausible",
           "THESIS_RIG",
           # the domain objects, re-exported for scripts written against hymac <= 0.x
           # (hymac's own modules import them from hymac.rig)
           "Gains", "Controller", "MotionSpec", "ProcessLoad", "Rig", "with_motion"]

THESIS_RIG = "thesis-rig.toml"


MAX_POLL_RATE_HZ = 1e6
"""Fastest controller polling rate accepted [Hz]."""


# ---------------------------------------------------------------- loading helpers
def _physical(sec: Table, kinds: Mapping[str, str]) -> None:
    """Refuse each key of ``kinds`` given in ``sec`` beyond the physical bound of its kind
    (:data:`hymac._validate.PHYSICAL_BOUNDS`: masses <= 1e5 kg, inertias <= 1e5 kg m^2, the
    two-input machine's bounds), after the linkage's own checks (a negative mass is refused
    there, in its words); the audit's ``lumped_mass_slider = 1e30`` ran with exit 0."""
    for key, kind in kinds.items():
        if sec.has(key):
            dimension = "inertia" if kind.endswith("inertia") else kind
            physical(sec.name(key), sec.quantity(key, dimension), kind)


def _slow_bound(field: str, period: float | None) -> None:
    """Refuse a motion period beyond :data:`hymac._validate.MAX_PERIOD` (100 s, 0.6 cycles a
    minute); a short one stays a warning (:func:`implausible`): it is a fast machine, whose
    torques the analysis states, not an unphysical one."""
    if period is not None and period > MAX_PERIOD:
        raise InputError(field, period, f"must be <= {MAX_PERIOD:g} s (0.6 cycles a minute, "
                                        "slower than any cyclic machine; a simulation's "
                                        "steps a cycle grow with the period)")


def _motor(sec: Table) -> DCMotor:
    rated_speed = sec.quantity("rated_speed", "angular_speed", None)
    if sec.has("rated_speed_rpm"):
        if sec.has("rated_speed"):
            raise InputError(f"{sec.path}.rated_speed_rpm", sec.raw("rated_speed_rpm"),
                             f"give either rated_speed or rated_speed_rpm, not both "
                             f"({sec.path}.rated_speed = {sec.raw('rated_speed')!r} is also given)")
        rpm = sec.quantity("rated_speed_rpm", "ratio")
        rated_speed = rpm * RPM
    for key in ("inductance", "inertia"):    # every command simulates or sizes with them
        if sec.has(key):
            positive(sec.name(key), sec.quantity(key, key), {"inductance": "H", "inertia": "kg m^2"}[key])
    _physical(sec, {"inertia": "shaft_inertia"})
    motor = DCMotor(
        resistance=sec.quantity("resistance", "resistance"),
        inductance=sec.quantity("inductance", "inductance"),
        emf_constant=sec.quantity("emf_constant", "emf_constant"),
        torque_constant=sec.quantity("torque_constant", "torque_constant"),
        inertia=sec.quantity("inertia", "inertia"),
        rated_torque=sec.quantity("rated_torque", "torque", None),
        rated_speed=rated_speed,
        name=sec.path,
    )
    sec.finish()
    return motor


def _linkage(sec: Table) -> SliderCrank:
    r = sec.quantity("crank_radius", "length")
    l = sec.quantity("rod_length", "length")
    y = sec.quantity("offset", "length", 0.0)
    if sec.has("links"):
        links = sec.sub("links")
        inertia = LinkInertia(
            crank_mass=links.quantity("m2", "mass"), rod_mass=links.quantity("m3", "mass"),
            slider_mass=links.quantity("m4", "mass"), crank_inertia=links.quantity("J2", "inertia"),
            rod_inertia=links.quantity("J3", "inertia"),
            crank_centroid=links.quantity("r1", "length"),
            rod_centroid=links.quantity("l1", "length"))
        links.finish()
        _physical(links, {"m2": "mass", "m3": "mass", "m4": "mass", "J2": "link_inertia",
                          "J3": "link_inertia"})
        for key in ("lumped_mass_crank_pin", "lumped_mass_slider", "crankshaft_inertia"):
            sec.raw(key, None)
    else:
        inertia = LumpedInertia(
            crank_pin_mass=sec.quantity("lumped_mass_crank_pin", "mass"),
            slider_mass=sec.quantity("lumped_mass_slider", "mass"),
            crankshaft_inertia=sec.quantity("crankshaft_inertia", "inertia"))
        _physical(sec, {"lumped_mass_crank_pin": "mass", "lumped_mass_slider": "mass",
                        "crankshaft_inertia": "shaft_inertia"})
    linkage = SliderCrank(crank_radius=r, rod_length=l, offset=y, inertia=inertia)
    stroke = sec.quantity("stroke", "length", None)
    if stroke is not None and abs(stroke - linkage.stroke) > 1e-9 + 1e-6 * linkage.stroke:
        raise InputError(sec.name("stroke"), stroke,
                         f"must equal the stroke of the linkage, {linkage.stroke:.6g} m "
                         "(or be left out)")
    sec.finish()
    return linkage


def _four_bar(sec: Table) -> FourBar:
    """``[four_bar]``: a crank-rocker in place of the slider-crank (:mod:`hymac.linkage.four_bar`)::

        [four_bar]
        crank = 0.040      # a [m], the shortest link
        coupler = 0.120    # b [m]
        rocker = 0.100     # c [m]
        ground = 0.130     # d [m]
        branch = 1         # assembly branch, 1 or -1 (optional)
        [four_bar.links]   # mass model, needed by the dynamics
        J2 = 2.0e-4        # crank about O2 [kg m^2]
        m3 = 0.30          # coupler mass [kg]
        l3 = 0.060         # coupler centroid from the crank pin [m]
        J3 = 4.0e-4        # coupler about its centroid [kg m^2]
        J4 = 3.0e-3        # rocker and tool about O4 [kg m^2]

    The output is the rocker angle from its extreme position [rad]: motion knots are then
    (t [s], psi [rad], psi' [rad/s], psi'' [rad/s^2]) and must stay in [0, swing].
    """
    inertia = None
    if sec.has("links"):
        links = sec.sub("links")
        inertia = FourBarInertia(
            crank_inertia=links.quantity("J2", "inertia"), coupler_mass=links.quantity("m3", "mass"),
            coupler_centroid=links.quantity("l3", "length"),
            coupler_inertia=links.quantity("J3", "inertia"),
            rocker_inertia=links.quantity("J4", "inertia"))
        links.finish()
        _physical(links, {"J2": "link_inertia", "m3": "mass", "J3": "link_inertia",
                          "J4": "link_inertia"})
    fb = FourBar(crank=sec.quantity("crank", "length"), coupler=sec.quantity("coupler", "length"),
                 rocker=sec.quantity("rocker", "length"), ground=sec.quantity("ground", "length"),
                 branch=sec.raw("branch", 1), inertia=inertia)
    sec.finish()
    return fb


def _differential(sec: Table) -> Differential:
    kwargs = dict(belt_ratio=sec.quantity("belt_ratio", "ratio", 1.0),
                  annulus_inertia=sec.quantity("annulus_inertia", "inertia", 0.0),
                  efficiency=sec.quantity("efficiency", "ratio", 1.0))
    if sec.has("teeth"):
        teeth = sec.sub("teeth")
        d = Differential.from_teeth(teeth.raw("A"), teeth.raw("b"), teeth.raw("a"),
                                    teeth.raw("B"), **kwargs)
        teeth.finish()
        if sec.has("basic_ratio"):
            given = sec.quantity("basic_ratio", "ratio")
            if abs(given - d.basic_ratio) > 1e-9:
                raise InputError(sec.name("basic_ratio"), given,
                                 f"contradicts the tooth counts (A b / a B = {d.basic_ratio:.9g})")
    else:
        d = Differential(basic_ratio=sec.quantity("basic_ratio", "ratio"), **kwargs)
    sec.finish()
    _physical(sec, {"annulus_inertia": "shaft_inertia"})
    return d


def _controller(sec: Table) -> Controller:
    gains = sec.raw("tuning_gains", [1.0, 0.5, 0.25])
    if not isinstance(gains, list) or not gains:
        raise InputError(sec.name("tuning_gains"), gains, "must be a non-empty list of numbers")
    poll = sec.quantity("latch_poll_rate_hz", "frequency", 2000.0)
    if not (math.isfinite(poll) and 0.0 < poll <= MAX_POLL_RATE_HZ):
        raise InputError(sec.name("latch_poll_rate_hz"), poll,
                         f"must be > 0 and <= {MAX_POLL_RATE_HZ:g} Hz (the sampled loop stores "
                         "every poll: 1 MHz is 3e5 polls a 300 ms cycle)")
    c = Controller(
        servo_encoder_counts_per_rev=sec.integer("servo_encoder_counts_per_rev", 10000, maximum=2**30),
        crank_encoder_counts_per_rev=sec.integer("crank_encoder_counts_per_rev", 10000, maximum=2**30),
        master_encoder_pulses_per_rev=sec.integer("master_encoder_pulses_per_rev", 40, maximum=2**20),
        dac_bits=sec.integer("dac_bits", 12, maximum=32), adc_bits=sec.integer("adc_bits", 12, maximum=32),
        latch_poll_rate_hz=poll,
        tuning_gains=tuple(to_si(f"{sec.name('tuning_gains')}[{i}]", g, "ratio")
                           for i, g in enumerate(gains)),
        torque_transducer_volts_per_Nm=sec.quantity("torque_transducer_volts_per_Nm",
                                                    "ratio", None))
    sec.finish()
    return c


def _gains(sec: Table) -> tuple[dict[str, Gains], dict[str, Any]]:
    gains, test = {}, {}
    for key in list(sec.data):
        g = sec.sub(key)
        if key == "test_signals":
            kv2 = g.raw("Kv2")
            test = {"Kg2": g.quantity("Kg2", "ratio"),
                    "Kv2": [to_si(f"{g.name('Kv2')}[{i}]", v, "ratio")
                            for i, v in enumerate(kv2 if isinstance(kv2, list) else [kv2])]}
        else:
            gains[key] = Gains(Kg1=g.quantity("Kg1", "voltage"), Kg2=g.quantity("Kg2", "ratio"),
                               Kv2=g.quantity("Kv2", "ratio"))
        g.finish()
    return gains, test


#: Tables of a two-input machine file (:mod:`hymac.config_two_input`), not a rig.
TWO_INPUT_TABLES = ("five_bar", "seven_link")


def _refuse_two_input(top: Table, source: str = "") -> None:
    """A two-input machine file given where a rig is expected: say so and name what reads
    it, instead of reporting the rig's missing ``[slider_crank]``."""
    given = [k for k in TWO_INPUT_TABLES if top.has(k)]
    if not given or top.has("slider_crank") or top.has("four_bar"):
        return
    path = source if source and not source.startswith("(bundled)") else "FILE"
    raise InputError(given[0], f"[{given[0]}]",
                     "this file is a two-input machine (a five-bar or seven-link linkage "
                     "driven on two cranks), not a rig with a [slider_crank] or [four_bar]: "
                     f"analyse it with `hymac two-input {path}`, in Python "
                     "hymac.analysis.two_input.analyse_two_input("
                     f"hymac.config_two_input.load_two_input({path!r}))")


def _linkage_of(top: Table) -> SliderCrank | FourBar:
    _refuse_two_input(top)
    if top.has("four_bar"):
        if top.has("slider_crank"):
            raise InputError("four_bar", "[slider_crank] and [four_bar]",
                             "give one linkage: a [slider_crank] or a [four_bar] section")
        return _four_bar(top.sub("four_bar"))
    return _linkage(top.sub("slider_crank"))


def parse_linkage(data: Mapping[str, Any]) -> SliderCrank | FourBar:
    """The linkage of a parsed rig mapping alone (its ``[slider_crank]`` or ``[four_bar]``
    table), validated as :func:`parse_rig` validates it; the rest of ``data`` is not read
    (e.g. to measure the stroke that a candidate motion must stay within)."""
    return _linkage_of(Table(data, ""))


@as_written
def parse_rig(data: Mapping[str, Any], name: str = "rig", source: str = "") -> Rig:
    """Build a :class:`Rig` from the parsed TOML mapping ``data``."""
    top = Table(data, "")
    _refuse_two_input(top, source)
    linkage = _linkage_of(top)
    unit, kind = ("rad", "four-bar") if isinstance(linkage, FourBar) else ("m", "slider-crank")
    differential = _differential(top.sub("differential"))
    cs_motor = _motor(top.sub("constant_speed_motor"))
    servo = _motor(top.sub("servo_motor"))
    controller = _controller(top.sub("controller", {}))
    gains, test = _gains(top.sub("gains", {}))
    motions = parse_motions(top.raw("motions"), "motions")
    for key, spec in motions.items():
        _slow_bound(f"motions.{key}.period", spec.profile.period)
        lo, hi = spec.profile.position_range()
        tol = 1e-9 + 1e-7 * linkage.stroke
        if lo < -tol or hi > linkage.stroke + tol:
            bad = lo if lo < -tol else hi
            raise InputError(f"motions.{key}.knots", round(bad, 9),
                             f"the motion leaves the stroke [0, {linkage.stroke:.6g}] {unit} of "
                             f"the {kind} (x ranges over [{lo:.6g}, {hi:.6g}] {unit})")
    servo_drive = parse_servo_drive(top.raw("servo", None))
    constant_drive = parse_constant_drive(top.raw("constant_drive", None))
    given = top.raw("name", None)               # default: the file's stem
    rig_name = name if given is None else title("name", given)
    top.finish()
    rig = Rig(name=rig_name, linkage=linkage, differential=differential,
              constant_speed_motor=cs_motor, servo_motor=servo, controller=controller,
              gains=gains, motions=motions, test_signal_gains=test, source=source,
              servo_drive=servo_drive, constant_drive=constant_drive)
    for message in implausible(rig):
        warnings.warn(message, HymacWarning, stacklevel=2)
    return rig


def implausible(rig: Rig) -> list[str]:
    """Warnings about a rig that is valid but far from any real machine, naming the fields.

    Bounds: crank/rod ratio r/l <= 0.9 (at 0.99998 the thesis rig's peak servo torque is
    48,400 N m), basic ratio rho in [0.02, 0.98] (rho -> 0 drives the servo at 1/rho times
    the crank speed), motion periods at least 10 ms (a 1 ms period needs 216 kN m; beyond
    100 s a period is refused at load).
    """
    out = []
    lk = rig.linkage
    if isinstance(lk, SliderCrank) and lk.crank_radius / lk.rod_length > 0.9:
        out.append(f"slider_crank: crank_radius / rod_length = {lk.crank_radius / lk.rod_length:.6g} "
                   "is close to 1: the rod swings to nearly 90 degrees and the torques grow without bound "
                   "(thesis rig: 0.24)")
    rho = rig.differential.basic_ratio
    if not 0.02 <= rho <= 0.98:
        out.append(f"differential.basic_ratio = {rho:.6g} is near 0 or 1: one motor turns at "
                   f"{1 / min(rho, 1 - rho):.3g} times the crank's share (thesis rig: 0.739)")
    for key, spec in rig.motions.items():
        period = spec.profile.period
        if period is not None and period < MIN_PERIOD:
            out.append(f"motions.{key}.period = {period:.6g} s is outside 10 ms .. 100 s: "
                       "peak torques scale with 1/period^2")
    return out


def load_rig(path: str | Path | None = None) -> Rig:
    """Load a rig from a TOML file; ``None`` loads the bundled thesis rig.

    Raises
    ------
    InputError
        On a missing file, a TOML syntax error, or any invalid value (the message names
        the field).
    """
    if path is None:
        text = read_bundled_text(THESIS_RIG)
        source, name = f"(bundled) {THESIS_RIG}", "thesis rig"
    else:
        p = Path(path)
        text, source, name = read_text("config", p), str(p), p.stem
    data = parse_toml("config", source, text)
    return parse_rig(data, name=name, source=source)
