"""TOML form of a bond graph: :func:`load`, :func:`loads`, :func:`dumps`, :func:`dump`.

Schema (all tables optional except ``element`` and ``bond``; SI units)::

    [graph]
    name = "dc-motor"                 # identifier used for output files
    description = "free text"

    [parameters]                      # values of the symbols used in expressions
    V = 12.0
    Ra = 1.2

    [[element]]
    name = "j1"                       # identifier, unique
    kind = "1"                        # Se Sf S R C I TF GY MTF MGY 0 1
    label = "R_a"                     # optional text in drawings (matplotlib mathtext allowed)
    group = "dc motor"                # optional component of the word bond graph
    pos = [2.0, 0.0]                  # optional drawing position [layout units]
    # kind-specific keys (expressions are strings, numbers also accepted):
    #   Se: effort            Sf: flow
    #   R : resistance | effort (function of f) | flow (function of e)
    #   S : as R (general source psi(e, f) = 0, e.g. a motor characteristic)
    #   C : capacitance | effort (function of q);  initial = q(0)
    #   I : inertance   | flow (function of p);    initial = p(0)
    #   TF, GY: modulus (parameters only);  MTF, MGY: modulus (may use signals and t)

    [[bond]]
    from = "V"                        # power flows from -> to (the half-arrow is at "to")
    to = "j1"
    name = "b1"                       # optional (default b<index>)
    effort_label = "V"                # optional, drawn on the power graph
    flow_label = "I"

    [[signal]]                        # activated bonds
    name = "theta"
    kind = "displacement"             # effort | flow | displacement | momentum | expression
    of = "j2"                         # a bond or a junction (not for expression)
    expr = "Kp*(theta_ref - theta)"   # expression signals only; may use t
    initial = 0.0                     # displacement / momentum only
    label = "θ"                       # optional; pos, group optional as for elements

Expressions use the functions sin, cos, tan, exp, log, sqrt, Abs, ... and pi; any other
name must be a parameter, a signal, ``t`` or the element's own port variable.
"""

from __future__ import annotations

import json
from pathlib import Path

import sympy as sp
from sympy.printing.str import StrPrinter

from hymac._validate import file_name
from hymac.errors import InputError
from hymac.io import parse_toml, read_text
from hymac.tables import refuse_unknown

from .elements import KINDS, Element
from .graph import Bond, BondGraph, Signal

__all__ = ["load", "loads", "dump", "dumps"]

_COMMON = {"name", "kind", "label", "group", "pos"}
_KIND_KEYS = {
    "Se": {"effort"}, "Sf": {"flow"}, "R": {"resistance", "effort", "flow"},
    "S": {"resistance", "effort", "flow"},
    "C": {"capacitance", "effort", "initial"}, "I": {"inertance", "flow", "initial"},
    "TF": {"modulus"}, "GY": {"modulus"}, "MTF": {"modulus"}, "MGY": {"modulus"},
    "0": set(), "1": set(),
}
_BOND_KEYS = {"from", "to", "name", "effort_label", "flow_label"}
_SIGNAL_KEYS = {"name", "kind", "of", "expr", "initial", "label", "pos", "group"}


def loads(text: str) -> BondGraph:
    """Parse ``text``, the TOML form of a bond graph.

    Raises
    ------
    hymac.errors.InputError
        For invalid TOML, unknown kinds or keys, and every check of :class:`BondGraph`.
    """
    d = parse_toml("toml", "the bond-graph model", text)
    unknown = set(d) - {"graph", "parameters", "element", "bond", "signal"}
    if unknown:
        raise InputError("toml", sorted(unknown), "unknown top-level table(s); allowed: graph, parameters, element, bond, signal")
    meta = d.get("graph", {})
    if not isinstance(meta, dict):
        raise InputError("graph", meta, "must be a table (name, description)")
    els: list[Element] = []
    for i, e in enumerate(_array(d, "element")):
        name = e.get("name", f"#{i + 1}")
        kind = str(e.get("kind", ""))
        if kind not in KINDS:
            raise InputError(f"element[{name}].kind", e.get("kind"), f"must be one of {sorted(KINDS)}")
        refuse_unknown(e, _COMMON | _KIND_KEYS[kind], f"element[{name}]")
        kw = {k: v for k, v in e.items() if k not in ("kind", "pos")}
        if "pos" in e:
            kw["pos"] = _pos(f"element[{name}].pos", e["pos"])
        if "name" not in kw:
            raise InputError(f"element[{i + 1}].name", None, "is required")
        els.append(_build(f"element[{name}]", KINDS[kind], **kw))
    bonds = []
    for i, b in enumerate(_array(d, "bond")):
        refuse_unknown(b, _BOND_KEYS, f"bond[{i + 1}]")
        for k in ("from", "to"):
            if k not in b:
                raise InputError(f"bond[{i + 1}].{k}", None, "is required")
        bonds.append(_build(f"bond[{i + 1}]", Bond, b["from"], b["to"], b.get("name"),
                            b.get("effort_label"), b.get("flow_label")))
    sigs = []
    for i, s in enumerate(_array(d, "signal")):
        refuse_unknown(s, _SIGNAL_KEYS, f"signal[{i + 1}]")
        kw = dict(s)
        if "pos" in kw:
            kw["pos"] = _pos(f"signal[{s.get('name')}].pos", kw["pos"])
        for k in ("name", "kind"):
            if k not in kw:
                raise InputError(f"signal[{i + 1}].{k}", None, "is required")
        sigs.append(_build(f"signal[{s.get('name')}]", Signal, **kw))
    params = d.get("parameters", {})
    if not isinstance(params, dict):
        raise InputError("parameters", params, "must be a table of name = number")
    # the graph's name names its output files (<name>.toml, <name>_causal.svg ...)
    name = file_name("graph.name", meta.get("name", "bondgraph"))
    return _build("graph", BondGraph, els, bonds, sigs, params, name=name,
                  description=str(meta.get("description", "")))


def _build(field: str, cls, *args, **kw):
    """``cls(*args, **kw)``; a value of the wrong type (a table where a name belongs, a
    list where a number belongs) becomes an InputError naming ``field``."""
    try:
        return cls(*args, **kw)
    except InputError:
        raise
    except (TypeError, ValueError, AttributeError) as exc:
        raise InputError(field, {k: v for k, v in kw.items()} or list(args),
                         f"has a value of the wrong type ({exc})") from None


def load(path: str | Path) -> BondGraph:
    """Read a bond graph from the TOML file at ``path`` (schema: the module docstring)."""
    return loads(read_text("model", path))


def _array(d: dict, key: str) -> list[dict]:
    v = d.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
        raise InputError(key, type(v).__name__, f"must be an array of tables ([[{key}]])")
    return v


def _pos(field: str, v: object) -> tuple[float, float]:
    if not (isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v)):
        raise InputError(field, v, "must be [x, y]")
    return float(v[0]), float(v[1])


def _q(s: str) -> str:
    return json.dumps(s, ensure_ascii=False)


def _num(x: float) -> str:
    return repr(float(x))


class _ExactPrinter(StrPrinter):
    """sympy's str printer with floats written exactly (repr), for a lossless round trip."""

    def _print_Float(self, expr: sp.Float) -> str:
        return repr(float(expr))


def _expr(e: sp.Expr) -> str:
    return _q(_ExactPrinter().doprint(e))


def dumps(graph: BondGraph) -> str:
    """The TOML text of ``graph``; ``loads(dumps(g)) == g`` (floats are written exactly)."""
    out = ["[graph]", f"name = {_q(graph.name)}", f"description = {_q(graph.description)}", ""]
    if graph.parameters:
        out.append("[parameters]")
        out += [f"{k} = {_num(v)}" for k, v in graph.parameters]
        out.append("")
    for el in graph.elements:
        out += ["[[element]]", f"name = {_q(el.name)}", f"kind = {_q(el.kind)}"]
        for k in sorted(_KIND_KEYS[el.kind]):
            v = getattr(el, k, None)
            if v is None:
                continue
            if k == "initial":
                out.append(f"initial = {_num(v)}")
            else:
                out.append(f"{k} = {_expr(v)}")
        for k in ("label", "group"):
            if getattr(el, k) is not None:
                out.append(f"{k} = {_q(getattr(el, k))}")
        if el.pos is not None:
            out.append(f"pos = [{_num(el.pos[0])}, {_num(el.pos[1])}]")
        out.append("")
    for b in graph.bonds:
        out += ["[[bond]]", f"name = {_q(b.name)}", f"from = {_q(b.tail)}", f"to = {_q(b.head)}"]
        for k in ("effort_label", "flow_label"):
            if getattr(b, k) is not None:
                out.append(f"{k} = {_q(getattr(b, k))}")
        out.append("")
    for s in graph.signals:
        out += ["[[signal]]", f"name = {_q(s.name)}", f"kind = {_q(s.kind)}"]
        if s.of is not None:
            out.append(f"of = {_q(s.of)}")
        if s.expr is not None:
            out.append(f"expr = {_expr(s.expr)}")
        if s.is_state:
            out.append(f"initial = {_num(s.initial)}")
        for k in ("label", "group"):
            if getattr(s, k) is not None:
                out.append(f"{k} = {_q(getattr(s, k))}")
        if s.pos is not None:
            out.append(f"pos = [{_num(s.pos[0])}, {_num(s.pos[1])}]")
        out.append("")
    return "\n".join(out)


def dump(graph: BondGraph, path: str | Path) -> Path:
    """Write ``graph`` as TOML to ``path`` (parents created)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(dumps(graph), encoding="utf-8")
    return p
