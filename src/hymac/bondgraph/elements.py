"""The standard bond graph elements of thesis appendix 4, table A.4.1 (section 8.3.2).

Every element is a frozen dataclass.  Constitutive relations are sympy expressions
(see :mod:`hymac.bondgraph.expressions`): linear ones are given by one parameter
(``R(resistance=...)``, ``C(capacitance=...)``, ``I(inertance=...)``), nonlinear ones by an
expression in the element's own port variable:

=========  ==========================  =========================================
element    linear relation             nonlinear form
=========  ==========================  =========================================
``Se``     e(t) given                  ``effort`` may use t and signals (MSe)
``Sf``     f(t) given                  ``flow`` may use t and signals (MSf)
``R``      e = R f                     ``effort`` = phi(f) or ``flow`` = phi^-1(e)
``S``      psi(e, f) = 0               as R, but may supply power (motor curve)
``C``      e = q / C                   ``effort`` = phi(q)
``I``      f = p / I                   ``flow`` = phi(p)
``TF``     e1 = n e2,  f2 = n f1       constant modulus n
``GY``     e1 = r f2,  e2 = r f1       constant modulus r
``MTF``    as TF                       modulus may use signals (activated bond)
``MGY``    as GY                       modulus may use signals
``0``      e1 = ... = en, sum f = 0    common effort (parallel connection)
``1``      f1 = ... = fn, sum e = 0    common flow (series connection)
=========  ==========================  =========================================

For two-ports, port 1 is the bond whose power half-arrow points *into* the element and
port 2 the bond whose half-arrow points *out* of it (through power convention), so that
``e1 f1 = e2 f2`` (table A.4.1, eq. (8.14), (8.18)).

Common fields: ``name`` (an identifier), ``label`` (text drawn next to the kind, e.g.
``"R1"``; defaults to the name), ``group`` (the component of the word bond graph it belongs
to, section 8.3.1) and ``pos`` (drawing position, optional).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import sympy as sp

from hymac.errors import HymacError, InputError

from .expressions import as_expression, check_name, free_names, symbol

__all__ = [
    "Element", "Se", "Sf", "S", "R", "C", "I", "TF", "GY", "MTF", "MGY", "Zero", "One",
    "KINDS", "ONE_PORTS", "TWO_PORTS", "JUNCTIONS", "STORAGE", "PORT_E", "PORT_F",
    "PORT_P", "PORT_Q", "NotInvertibleError",
]

PORT_E = symbol("e")
PORT_F = symbol("f")
PORT_P = symbol("p")
PORT_Q = symbol("q")


class NotInvertibleError(HymacError):
    """A nonlinear constitutive relation cannot be inverted for the causality it needs."""


def _invert(name: str, expr: sp.Expr, var: sp.Symbol, new: sp.Symbol) -> sp.Expr:
    """Solve ``new = expr(var)`` for ``var`` (a unique real solution is required)."""
    sols = sp.solve(sp.Eq(new, expr), var, dict=False)
    real = [s for s in sols if not s.has(sp.I)]
    if len(real) != 1:
        raise NotInvertibleError(
            f"element {name}: the relation {new} = {expr} has {len(real)} real inverses for {var}; "
            "give the inverse form explicitly or change the causality"
        )
    return real[0]


@dataclass(frozen=True)
class Element:
    """Base of all elements (not used directly)."""

    name: str
    label: str | None = field(default=None, kw_only=True)
    group: str | None = field(default=None, kw_only=True)
    pos: tuple[float, float] | None = field(default=None, kw_only=True)

    kind: ClassVar[str] = "?"
    ports: ClassVar[int] = 0  # 0 means "any number" (junctions)

    def __post_init__(self) -> None:
        check_name(f"element[{self.name!r}].name", self.name)
        if self.pos is not None:
            try:
                x, y = (float(v) for v in self.pos)
            except (TypeError, ValueError):
                raise InputError(f"{self.name}.pos", self.pos, "must be a pair of numbers") from None
            object.__setattr__(self, "pos", (x, y))

    @property
    def display(self) -> str:
        """Text of the element in a drawing: ``"R:R1"``, ``"1"``, ``"MTF:dx/dθ"``."""
        return f"{self.kind}:{self.label or self.name}"

    def expressions(self) -> dict[str, sp.Expr]:
        """The constitutive expressions of the element, by field name."""
        return {}

    def _set_expr(self, attr: str, value: object, required: bool = True) -> None:
        if value is None:
            if required:
                raise InputError(f"{self.name}.{attr}", value, "is required")
            return
        object.__setattr__(self, attr, as_expression(f"{self.name}.{attr}", value))

    def _forbid_port_vars(self, attr: str, allowed: set[str]) -> None:
        expr = getattr(self, attr)
        bad = free_names(expr) & ({"e", "f", "p", "q"} - allowed)
        if bad:
            raise InputError(f"{self.name}.{attr}", str(expr),
                             f"may not use the port variable(s) {sorted(bad)} here")


def _nonneg_number(el: Element, attr: str, strict: bool) -> None:
    expr = getattr(el, attr)
    if expr is not None and expr.is_number:
        v = float(expr)
        if v < 0 or (strict and v == 0):
            raise InputError(f"{el.name}.{attr}", v, "must be > 0" if strict else "must be >= 0")


@dataclass(frozen=True)
class Se(Element):
    """Effort source: e(t) given (voltage [V], torque [N m], force [N]); fixed causality."""

    effort: sp.Expr = 0
    kind: ClassVar[str] = "Se"
    ports: ClassVar[int] = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        self._set_expr("effort", self.effort)
        self._forbid_port_vars("effort", set())

    def expressions(self) -> dict[str, sp.Expr]:
        return {"effort": self.effort}


@dataclass(frozen=True)
class Sf(Element):
    """Flow source: f(t) given (current [A], angular velocity [rad/s]); fixed causality."""

    flow: sp.Expr = 0
    kind: ClassVar[str] = "Sf"
    ports: ClassVar[int] = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        self._set_expr("flow", self.flow)
        self._forbid_port_vars("flow", set())

    def expressions(self) -> dict[str, sp.Expr]:
        return {"flow": self.flow}


@dataclass(frozen=True)
class R(Element):
    """Resistor (dissipator): ``e = resistance * f``, or ``e = effort(f)``, or ``f = flow(e)``.

    Exactly one of the three is given.  Its causality is indifferent (section 8.3.3).
    Units: [ohm] electrical, [N m s/rad] rotational friction, [N s/m] translational.
    """

    resistance: sp.Expr | None = None
    effort: sp.Expr | None = None
    flow: sp.Expr | None = None
    kind: ClassVar[str] = "R"
    ports: ClassVar[int] = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        given = [a for a in ("resistance", "effort", "flow") if getattr(self, a) is not None]
        if len(given) != 1:
            raise InputError(f"{self.name}", given, "an R needs exactly one of resistance, effort(f), flow(e)")
        self._set_expr(given[0], getattr(self, given[0]))
        allowed = {"resistance": set(), "effort": {"f"}, "flow": {"e"}}[given[0]]
        self._forbid_port_vars(given[0], allowed)
        if self.kind == "R":  # a general source S may have a negative slope
            _nonneg_number(self, "resistance", strict=False)

    def expressions(self) -> dict[str, sp.Expr]:
        return {k: v for k in ("resistance", "effort", "flow") if (v := getattr(self, k)) is not None}

    def effort_of(self, f: sp.Expr) -> sp.Expr:
        """e as a function of f (resistance causality)."""
        if self.resistance is not None:
            return self.resistance * f
        if self.effort is not None:
            return self.effort.xreplace({PORT_F: f})
        return _invert(self.name, self.flow, PORT_E, PORT_F).xreplace({PORT_F: f})

    def flow_of(self, e: sp.Expr) -> sp.Expr:
        """f as a function of e (conductance causality)."""
        if self.resistance is not None:
            return e / self.resistance
        if self.flow is not None:
            return self.flow.xreplace({PORT_E: e})
        return _invert(self.name, self.effort, PORT_F, PORT_E).xreplace({PORT_E: e})


@dataclass(frozen=True)
class S(R):
    """General source of table A.4.1, ψ(e, f) = 0 (a motor characteristic, a battery with
    internal resistance): given like an R as ``effort`` = φ(f) or ``flow`` = φ⁻¹(e) (or a
    linear ``resistance``), but it may supply power.  Its causality is indifferent.
    Example: a shunt motor characteristic T = T0 - k ω is ``S("m", effort="T0 - k*f")`` on a
    bond pointing out of the source.
    """

    kind: ClassVar[str] = "S"


@dataclass(frozen=True)
class C(Element):
    """Capacitor (storage, state q = ∫f dt): ``e = q / capacitance`` or ``e = effort(q)``.

    ``initial`` is q(0) (charge [C], displacement [m] or [rad]).
    """

    capacitance: sp.Expr | None = None
    effort: sp.Expr | None = None
    initial: float = 0.0
    kind: ClassVar[str] = "C"
    ports: ClassVar[int] = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        if (self.capacitance is None) == (self.effort is None):
            raise InputError(f"{self.name}", None, "a C needs exactly one of capacitance, effort(q)")
        attr = "capacitance" if self.capacitance is not None else "effort"
        self._set_expr(attr, getattr(self, attr))
        self._forbid_port_vars(attr, {"q"} if attr == "effort" else set())
        _nonneg_number(self, "capacitance", strict=True)
        object.__setattr__(self, "initial", _float(f"{self.name}.initial", self.initial))

    def expressions(self) -> dict[str, sp.Expr]:
        return {k: v for k in ("capacitance", "effort") if (v := getattr(self, k)) is not None}

    def effort_of(self, q: sp.Expr) -> sp.Expr:
        """e(q) (integral causality)."""
        if self.capacitance is not None:
            return q / self.capacitance
        return self.effort.xreplace({PORT_Q: q})

    def charge_of(self, e: sp.Expr) -> sp.Expr:
        """q(e) (derivative causality)."""
        if self.capacitance is not None:
            return self.capacitance * e
        return _invert(self.name, self.effort, PORT_Q, PORT_E).xreplace({PORT_E: e})


@dataclass(frozen=True)
class I(Element):  # noqa: E742 - the standard bond graph name
    """Inertia (storage, state p = ∫e dt): ``f = p / inertance`` or ``f = flow(p)``.

    ``initial`` is p(0) (flux linkage [V s], angular momentum [N m s], momentum [N s]).
    Units of inertance: [H], [kg m^2], [kg].
    """

    inertance: sp.Expr | None = None
    flow: sp.Expr | None = None
    initial: float = 0.0
    kind: ClassVar[str] = "I"
    ports: ClassVar[int] = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        if (self.inertance is None) == (self.flow is None):
            raise InputError(f"{self.name}", None, "an I needs exactly one of inertance, flow(p)")
        attr = "inertance" if self.inertance is not None else "flow"
        self._set_expr(attr, getattr(self, attr))
        self._forbid_port_vars(attr, {"p"} if attr == "flow" else set())
        _nonneg_number(self, "inertance", strict=True)
        object.__setattr__(self, "initial", _float(f"{self.name}.initial", self.initial))

    def expressions(self) -> dict[str, sp.Expr]:
        return {k: v for k in ("inertance", "flow") if (v := getattr(self, k)) is not None}

    def flow_of(self, p: sp.Expr) -> sp.Expr:
        """f(p) (integral causality)."""
        if self.inertance is not None:
            return p / self.inertance
        return self.flow.xreplace({PORT_P: p})

    def momentum_of(self, f: sp.Expr) -> sp.Expr:
        """p(f) (derivative causality)."""
        if self.inertance is not None:
            return self.inertance * f
        return _invert(self.name, self.flow, PORT_P, PORT_F).xreplace({PORT_F: f})


@dataclass(frozen=True)
class _TwoPort(Element):
    modulus: sp.Expr = 1
    ports: ClassVar[int] = 2
    modulated: ClassVar[bool] = False

    def __post_init__(self) -> None:
        super().__post_init__()
        self._set_expr("modulus", self.modulus)
        self._forbid_port_vars("modulus", set())
        if self.modulus.is_number and float(self.modulus) == 0.0:
            raise InputError(f"{self.name}.modulus", 0.0, "must be non-zero")

    def expressions(self) -> dict[str, sp.Expr]:
        return {"modulus": self.modulus}


@dataclass(frozen=True)
class TF(_TwoPort):
    """Transformer: ``e1 = n e2``, ``f2 = n f1`` (gear, belt, lever; eq. (8.14)). Constant n."""

    kind: ClassVar[str] = "TF"


@dataclass(frozen=True)
class GY(_TwoPort):
    """Gyrator: ``e1 = r f2``, ``e2 = r f1`` (dc motor, r = Kt = Ke [N m/A]). Constant r."""

    kind: ClassVar[str] = "GY"


@dataclass(frozen=True)
class MTF(_TwoPort):
    """Modulated transformer: as :class:`TF` with a modulus that may use signals
    (activated bonds), e.g. the slider-crank ratio dx/dθ3 [m/rad]."""

    kind: ClassVar[str] = "MTF"
    modulated: ClassVar[bool] = True


@dataclass(frozen=True)
class MGY(_TwoPort):
    """Modulated gyrator: as :class:`GY` with a modulus that may use signals."""

    kind: ClassVar[str] = "MGY"
    modulated: ClassVar[bool] = True


@dataclass(frozen=True)
class Zero(Element):
    """0-junction: common effort, flows sum to zero (parallel connection)."""

    kind: ClassVar[str] = "0"

    @property
    def display(self) -> str:
        return "0"


@dataclass(frozen=True)
class One(Element):
    """1-junction: common flow, efforts sum to zero (series connection)."""

    kind: ClassVar[str] = "1"

    @property
    def display(self) -> str:
        return "1"


def _float(field_name: str, value: object) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(field_name, value, "must be a real number") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise InputError(field_name, value, "must be finite")
    return v


KINDS: dict[str, type[Element]] = {
    c.kind: c for c in (Se, Sf, S, R, C, I, TF, GY, MTF, MGY, Zero, One)
}
ONE_PORTS = ("Se", "Sf", "S", "R", "C", "I")
TWO_PORTS = ("TF", "GY", "MTF", "MGY")
JUNCTIONS = ("0", "1")
STORAGE = ("C", "I")
