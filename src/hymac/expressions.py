"""The expression language of hymac's input files: a whitelist parser, never ``eval``.

Files that people exchange (bond graphs, bond-graph rigs) carry formulas as text, e.g.
``"Kg2*(theta_c - theta2)"`` or ``"0.2*sin(2*pi*t/0.3)"``.  sympy's ``parse_expr`` and
``sympify`` *evaluate* such text as Python, so a file could run any code.  This module
reads a formula as data instead:

1. the text must be printable ASCII (no unicode look-alikes: Python's parser folds
   ``ｓｉｎ`` into ``sin`` by NFKC normalisation), at most :data:`MAX_LENGTH` characters,
   with parentheses nested at most :data:`MAX_DEPTH` deep;
2. it is parsed by :func:`ast.parse` in ``eval`` mode (parsing runs no code);
3. the tree is walked with a whitelist: numbers (``int``/``float`` literals), names
   (declared ones only, never a dunder), ``+ - * / **``, unary ``-``/``+``, parentheses
   and calls of the functions of :data:`FUNCTIONS` with their arity checked;
   ``Piecewise((value, condition), ...)`` also admits comparisons ``< <= > >=`` and
   ``True`` as conditions.  Anything else -- attributes, subscripts, other calls,
   keyword arguments, lambdas, comprehensions, strings, ``^`` ... -- is refused with the
   field, the text and the offending construct named;
4. only then are sympy objects built, bottom-up, from the checked tree.

Resource bounds: the depth of the tree is at most :data:`MAX_DEPTH`; a numeric exponent
is at most :data:`MAX_EXPONENT` in magnitude; every subexpression free of symbols must be
finite in IEEE double precision (it is evaluated with Python floats alongside, so
``9**9**9`` is refused as an overflow without sympy computing a 370-million-digit
integer), and an exact rational power may hold at most :data:`MAX_BITS` bits.  With
these, parsing any text takes milliseconds (tests/test_security_expressions.py times a
hostile corpus).
"""

from __future__ import annotations

import ast
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import sympy as sp

from hymac._validate import foreign_character
from hymac.errors import InputError

__all__ = ["parse_expression", "as_sympy", "FUNCTIONS", "CONSTANTS", "MAX_LENGTH", "MAX_DEPTH",
           "MAX_EXPONENT", "MAX_BITS", "is_safe_name"]

MAX_LENGTH = 4000
"""Longest expression text accepted [characters]."""

MAX_DEPTH = 100
"""Deepest nesting accepted (parentheses in the text, nodes in the tree)."""

MAX_EXPONENT = 100
"""Largest magnitude of a numeric exponent accepted (``x**100`` yes, ``x**101`` no)."""

MAX_BITS = 8192
"""Largest exact rational (numerator or denominator bits) a numeric power may produce."""

MAX_ARGS = 32
"""Most arguments of a variadic function (Min, Max, Piecewise)."""


@dataclass(frozen=True)
class _Function:
    """A whitelisted function: sympy constructor, float twin and accepted arities."""

    make: Callable[..., sp.Expr]
    value: Callable[..., float] | None
    arity: tuple[int, int]


def _sign(x: float) -> float:
    return float((x > 0) - (x < 0))


def _heaviside(x: float, h0: float = math.nan) -> float:
    return 1.0 if x > 0 else 0.0 if x < 0 else h0


FUNCTIONS: dict[str, _Function] = {
    "sin": _Function(sp.sin, math.sin, (1, 1)),
    "cos": _Function(sp.cos, math.cos, (1, 1)),
    "tan": _Function(sp.tan, math.tan, (1, 1)),
    "asin": _Function(sp.asin, math.asin, (1, 1)),
    "acos": _Function(sp.acos, math.acos, (1, 1)),
    "atan": _Function(sp.atan, math.atan, (1, 1)),
    "atan2": _Function(sp.atan2, math.atan2, (2, 2)),
    "sinh": _Function(sp.sinh, math.sinh, (1, 1)),
    "cosh": _Function(sp.cosh, math.cosh, (1, 1)),
    "tanh": _Function(sp.tanh, math.tanh, (1, 1)),
    "exp": _Function(sp.exp, math.exp, (1, 1)),
    "log": _Function(sp.log, lambda x, b=None: math.log(x) if b is None else math.log(x, b), (1, 2)),
    "sqrt": _Function(sp.sqrt, math.sqrt, (1, 1)),
    "Abs": _Function(sp.Abs, abs, (1, 1)),
    "abs": _Function(sp.Abs, abs, (1, 1)),
    "sign": _Function(sp.sign, _sign, (1, 1)),
    "Min": _Function(sp.Min, min, (1, MAX_ARGS)),
    "Max": _Function(sp.Max, max, (1, MAX_ARGS)),
    "min": _Function(sp.Min, min, (1, MAX_ARGS)),
    "max": _Function(sp.Max, max, (1, MAX_ARGS)),
    "Heaviside": _Function(sp.Heaviside, _heaviside, (1, 2)),
    "Piecewise": _Function(sp.Piecewise, None, (1, MAX_ARGS)),
}
"""Functions an expression may call, by the name written in the file."""

CONSTANTS: dict[str, tuple[sp.Expr, float]] = {"pi": (sp.pi, math.pi)}
"""Named constants: sympy value and float value."""

_SAFE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_ALLOWED = ("numbers, declared names, + - * / ** , unary -, parentheses and the functions "
            + ", ".join(sorted(set(FUNCTIONS) - {"abs", "min", "max"})))
_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_COMPARE = {ast.Lt: sp.StrictLessThan, ast.LtE: sp.LessThan, ast.Gt: sp.StrictGreaterThan,
            ast.GtE: sp.GreaterThan}
_CONSTRUCT = {
    ast.Attribute: "attribute access ('.')", ast.Subscript: "a subscript ('[...]')",
    ast.Lambda: "a lambda", ast.ListComp: "a comprehension", ast.SetComp: "a comprehension",
    ast.DictComp: "a comprehension", ast.GeneratorExp: "a comprehension",
    ast.List: "a list", ast.Dict: "a dict", ast.Set: "a set", ast.Tuple: "a tuple",
    ast.IfExp: "a conditional ('if ... else')", ast.BoolOp: "'and'/'or'",
    ast.NamedExpr: "an assignment (':=')", ast.Starred: "a starred argument ('*')",
    ast.JoinedStr: "a string", ast.FormattedValue: "a string", ast.Await: "'await'",
    ast.Yield: "'yield'", ast.YieldFrom: "'yield'", ast.Compare: "a comparison",
    ast.Slice: "a slice",
}
_OPNAMES = {ast.BitXor: "'^' (write powers as **)", ast.BitAnd: "'&'", ast.BitOr: "'|'",
            ast.FloorDiv: "'//'", ast.Mod: "'%'", ast.MatMult: "'@'", ast.LShift: "'<<'",
            ast.RShift: "'>>'", ast.Invert: "'~'", ast.Not: "'not'"}

Symbols = Mapping[str, sp.Symbol] | Callable[[str], sp.Symbol]


def is_safe_name(name: str) -> bool:
    """True if ``name`` may name a symbol of an expression: an ASCII identifier that holds
    no double underscore (so never a dunder such as ``__class__``)."""
    return bool(_SAFE_NAME.fullmatch(name)) and "__" not in name


class _Refused(Exception):
    """Raised inside the walk; turned into an :class:`InputError` naming the field."""

    def __init__(self, what: str, node: ast.AST | None = None) -> None:
        col = getattr(node, "col_offset", None)
        if isinstance(node, (ast.Attribute, ast.Subscript)):
            col = node.value.end_col_offset  # the '.' or '['
        super().__init__(what if col is None else f"{what} at column {col + 1}")


class _NotFinite(_Refused):
    """A symbol-free subexpression without a finite real double value."""


@dataclass(frozen=True)
class _Node:
    """A checked subexpression: the sympy object and, if free of symbols, its float value."""

    expr: sp.Basic
    value: float | None


def _bits(number: sp.Basic) -> int:
    if isinstance(number, sp.Rational):
        return max(abs(int(number.p)).bit_length(), abs(int(number.q)).bit_length(), 1)
    return 64


class _Walker:
    def __init__(self, symbols: Symbols) -> None:
        self.symbols = symbols

    def name(self, node: ast.Name) -> _Node:
        nm = node.id
        if nm in CONSTANTS:
            expr, value = CONSTANTS[nm]
            return _Node(expr, value)
        if nm in FUNCTIONS:
            raise _Refused(f"the function name {nm!r} used without a call", node)
        if not is_safe_name(nm):
            raise _Refused(f"the name {nm!r} (names are ASCII identifiers without '__')", node)
        if isinstance(self.symbols, Mapping):
            if nm not in self.symbols:
                allowed = ", ".join(sorted(self.symbols)) or "none"
                raise _Refused(f"the undeclared name {nm!r} (declared: {allowed})", node)
            return _Node(self.symbols[nm], None)
        return _Node(self.symbols(nm), None)

    def walk(self, node: ast.AST, depth: int) -> _Node:
        if depth > MAX_DEPTH:
            raise _Refused(f"nesting deeper than {MAX_DEPTH}", node)
        if isinstance(node, ast.Constant):
            v = node.value
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                kind = "a string" if isinstance(v, (str, bytes)) else f"the constant {v!r}"
                raise _Refused(kind, node)
            value = float(v) if abs(v) < 1e309 else math.inf
            if not math.isfinite(value):
                raise _NotFinite(f"a number beyond double precision ({str(v)[:20]}...)", node)
            return _Node(sp.Integer(v) if isinstance(v, int) else sp.Float(v), value)
        if isinstance(node, ast.Name):
            return self.name(node)
        if isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.USub, ast.UAdd)):
                raise _Refused(_OPNAMES.get(type(node.op), "this operator"), node)
            a = self.walk(node.operand, depth + 1)
            if isinstance(node.op, ast.UAdd):
                return a
            return _Node(-a.expr, None if a.value is None else -a.value)
        if isinstance(node, ast.BinOp):
            op = type(node.op)
            if op not in _BINOPS:
                raise _Refused(f"the operator {_OPNAMES.get(op, op.__name__)}", node)
            a = self.walk(node.left, depth + 1)
            b = self.walk(node.right, depth + 1)
            return self.binop(op, a, b, node)
        if isinstance(node, ast.Call):
            return self.call(node, depth)
        what = _CONSTRUCT.get(type(node), f"the construct {type(node).__name__}")
        raise _Refused(what, node)

    def binop(self, op: type, a: _Node, b: _Node, node: ast.AST) -> _Node:
        value = None
        if a.value is not None and b.value is not None:
            try:
                if op is ast.Add:
                    value = a.value + b.value
                elif op is ast.Sub:
                    value = a.value - b.value
                elif op is ast.Mult:
                    value = a.value * b.value
                elif op is ast.Div:
                    value = a.value / b.value
                else:
                    value = a.value ** b.value
            except ZeroDivisionError:
                raise _NotFinite("a division by zero", node) from None
            except OverflowError:
                raise _NotFinite("a number beyond double precision", node) from None
            if isinstance(value, complex):
                raise _NotFinite("a complex power (negative base, fractional exponent)", node)
            if not math.isfinite(value):
                raise _NotFinite("a number beyond double precision", node)
        if op is ast.Pow:
            if b.value is not None and abs(b.value) > MAX_EXPONENT:
                raise _Refused(f"an exponent of magnitude {abs(b.value):g} > {MAX_EXPONENT}", node)
            if (a.value is not None and b.value is not None and isinstance(b.expr, sp.Rational)
                    and _bits(a.expr) * abs(float(b.expr)) > MAX_BITS):
                raise _Refused(f"an exact power of more than {MAX_BITS} bits", node)
            expr = a.expr ** b.expr
        elif op is ast.Add:
            expr = a.expr + b.expr
        elif op is ast.Sub:
            expr = a.expr - b.expr
        elif op is ast.Mult:
            expr = a.expr * b.expr
        else:
            expr = a.expr / b.expr
        return _Node(expr, value)

    def call(self, node: ast.Call, depth: int) -> _Node:
        if not isinstance(node.func, ast.Name):
            what = _CONSTRUCT.get(type(node.func), "a call of a computed object")
            raise _Refused(f"a call through {what}", node)
        fname = node.func.id
        if fname not in FUNCTIONS:
            raise _Refused(f"a call of {fname!r}, which is not a function of the expression language", node)
        if node.keywords:
            raise _Refused(f"a keyword argument in {fname}()", node)
        fn = FUNCTIONS[fname]
        lo, hi = fn.arity
        if not lo <= len(node.args) <= hi:
            n = f"{lo}" if lo == hi else f"{lo} to {hi}"
            raise _Refused(f"{fname}() with {len(node.args)} arguments (takes {n})", node)
        if fname == "Piecewise":
            return self.piecewise(node, depth)
        args = [self.walk(a, depth + 1) for a in node.args]
        value = None
        if all(a.value is not None for a in args) and fn.value is not None:
            try:
                value = float(fn.value(*[a.value for a in args]))
            except (ValueError, OverflowError, ZeroDivisionError):
                raise _NotFinite(f"{fname}() of a value outside its real domain or range", node) from None
            if not math.isfinite(value):
                raise _NotFinite(f"{fname}() beyond double precision", node)
        return _Node(fn.make(*[a.expr for a in args]), value)

    def condition(self, node: ast.AST, depth: int) -> sp.Basic:
        if isinstance(node, ast.Constant) and node.value is True:
            return sp.true
        if isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in _COMPARE:
            a = self.walk(node.left, depth + 1)
            b = self.walk(node.comparators[0], depth + 1)
            return _COMPARE[type(node.ops[0])](a.expr, b.expr)
        raise _Refused("a Piecewise condition other than one comparison (< <= > >=) or True", node)

    def piecewise(self, node: ast.Call, depth: int) -> _Node:
        pieces = []
        for arg in node.args:
            if not isinstance(arg, ast.Tuple) or len(arg.elts) != 2:
                raise _Refused("a Piecewise argument that is not a pair (value, condition)", arg)
            value = self.walk(arg.elts[0], depth + 2).expr
            pieces.append((value, self.condition(arg.elts[1], depth + 2)))
        return _Node(sp.Piecewise(*pieces), None)


def _paren_depth(text: str) -> int:
    depth = deepest = 0
    for ch in text:
        if ch in "([{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in ")]}":
            depth -= 1
    return deepest


def parse_expression(field: str, text: str, symbols: Symbols) -> sp.Expr:
    """Parse the formula ``text`` of the input field ``field`` into a sympy expression,
    by the whitelist of the module docstring; no code in ``text`` is ever run.

    Parameters
    ----------
    field : str
        The field as the user wrote it (e.g. ``"element[Ra].resistance"``), for messages.
    text : str
        The formula.
    symbols : mapping of str to sympy.Symbol, or callable
        The declared names and their symbols; or a function that makes the symbol of any
        safe name (:func:`is_safe_name`) when the caller checks declarations afterwards.

    Returns
    -------
    sympy.Expr
        A finite, real-valued-looking scalar expression (complex or infinite constants
        such as ``sqrt(-1)`` or ``log(0)`` are refused).

    Raises
    ------
    hymac.errors.InputError
        Naming ``field``, the text and the refused construct.
    """
    if not isinstance(text, str):
        raise InputError(field, text, "must be an expression string")
    shown = text if len(text) <= 120 else text[:100] + "..."  # messages stay one short line
    if len(text) > MAX_LENGTH:
        raise InputError(field, shown, f"is longer than {MAX_LENGTH} characters")
    stripped = text.strip()
    if not stripped:
        raise InputError(field, shown, "must not be empty")
    bad = foreign_character(stripped)
    if bad is not None:
        raise InputError(field, shown, f"contains the character {bad!r} (U+{ord(bad):04X}); "
                                      "expressions are printable ASCII")
    if _paren_depth(stripped) > MAX_DEPTH:
        raise InputError(field, shown, f"nests parentheses deeper than {MAX_DEPTH}")
    try:
        tree = ast.parse(stripped, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        msg = getattr(exc, "msg", None) or type(exc).__name__
        raise InputError(field, shown, f"is not a valid expression ({msg})") from None
    try:
        node = _Walker(symbols).walk(tree.body, 0)
    except _NotFinite as exc:
        raise InputError(field, shown, f"must be a finite real scalar expression ({exc})") from None
    except _Refused as exc:
        raise InputError(field, shown, f"refused: {exc}; allowed: {_ALLOWED}") from None
    except RecursionError:
        raise InputError(field, shown, f"nests deeper than {MAX_DEPTH}") from None
    expr = node.expr
    if not isinstance(expr, sp.Expr) or expr.has(sp.I, sp.zoo, sp.oo, -sp.oo, sp.nan):
        raise InputError(field, shown, "must be a finite real scalar expression")
    return expr


def as_sympy(value: object) -> sp.Basic:
    """A sympy object already built by hymac (or a plain number) as sympy, never parsing
    text: the replacement of ``sympy.sympify`` for values that must not be strings.

    Raises
    ------
    TypeError
        For a string or any other type (a programming error, not user input).
    """
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, bool):
        raise TypeError("a bool is not an expression")
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        return sp.Float(value)
    raise TypeError(f"expected a sympy object or a number, got {type(value).__name__}")
