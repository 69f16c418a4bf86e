"""The exception hierarchy of hymac, and the warnings a result carries.

Every error a user can cause by giving bad input is an :class:`InputError` whose message
names the field, the value and the constraint it broke, e.g.::

    slider_crank.rod_length = 0.05: must exceed crank_radius + |offset| = 0.06 m
    (the linkage cannot assemble)

The CLI prints such messages without a traceback and exits with status 2.

A value that is valid but implausible is a :class:`HymacWarning` (Python's ``warnings``).
A result's own warnings (a simulation's ``warnings`` tuple, printed and written to
``summary.json`` as text) are strings; one that a later, better-founded judgement of the
same rule may replace is a :class:`RuleWarning`, its text with the rule's id.
"""

from __future__ import annotations

import reprlib

__all__ = ["HymacError", "InputError", "FeasibilityError", "SingularityError", "DivergenceError",
           "LoopDivergence", "HymacWarning", "RuleWarning", "without_rules", "container_extent", "shown"]


class HymacError(Exception):
    """Base class of every error raised on purpose by hymac."""


class InputError(HymacError, ValueError):
    """A value given by the user breaks a constraint.

    Parameters
    ----------
    field : str
        Dotted name of the offending field, e.g. ``"slider_crank.rod_length"``.
    value : object
        The value that was given.
    constraint : str
        What the value must satisfy, in words a designer understands.
    """

    def __init__(self, field: str, value: object, constraint: str) -> None:
        self.field = field
        self.value = value
        self.constraint = constraint
        super().__init__(f"{_cut(str(field))} = {shown(value)}: {constraint}")

    def __reduce__(self):
        # raised in a worker process (figures, Dask) and re-raised in the parent: rebuilt
        # from its three parts, with the message as it stands
        return _rebuild, (type(self), self.field, self.value, self.constraint, self.args)


class FeasibilityError(InputError):
    """Inputs that are each valid but together describe a motion the machine cannot make
    (a motion outside the stroke, a slider reaching a dead centre at speed, ...)."""


class SingularityError(HymacError, ArithmeticError):
    """A quantity is unbounded at a point where the user asked for a finite value."""


class DivergenceError(HymacError, ArithmeticError):
    """The integration blew up (non-finite state or absurd speed); the message says where.
    The command line exits with status 3."""


class LoopDivergence(DivergenceError):
    """The sampled loop (:mod:`hymac.control.sampled_loop`) blew up (non-finite state or
    absurd speed): a :class:`DivergenceError` of the digital controller's loop."""


class HymacWarning(UserWarning):
    """A value that is valid but physically implausible (e.g. a rod barely longer than the
    crank); the CLI prints it as one line ``hymac: warning: ...``."""


class RuleWarning(str):
    """A result's warning: its text (the ``str`` itself, so printed, compared and written
    to JSON as the plain text) and ``rule``, the id of the rule that made it, e.g.
    ``"servo.rms_torque"``.  A caller that judges the same rule again on better figures
    drops the old one by its id (:func:`without_rules`), whatever its wording.

    Parameters
    ----------
    text : str
        The warning as the user reads it.
    rule : str
        The rule's id, unique among the rules of one result.
    """

    __slots__ = ("rule",)

    def __new__(cls, text: str, rule: str):
        self = super().__new__(cls, text)
        self.rule = rule
        return self

    def __reduce__(self):
        # copied or sent to a worker process with its rule (str's own reduce drops it)
        return type(self), (str(self), self.rule)


def without_rules(warnings, rules) -> tuple:
    """``warnings`` without those of a rule in ``rules`` (a :class:`RuleWarning`'s
    ``rule``); a plain-text warning, which names no rule, is kept."""
    rules = frozenset(rules)
    return tuple(w for w in warnings if getattr(w, "rule", None) not in rules)


def _rebuild(cls, field, value, constraint, args):
    exc = cls(field, value, constraint)
    exc.args = args
    return exc


#: Most characters of a value (and of a field name) shown in an error message: a file path
#: of a few folders fits; a longer value is cut there, marked and its length stated (the
#: audit's unknown key holding a 3 MB string printed a 3 MB line).  The error object keeps
#: the whole value (``InputError.value``).
MAX_SHOWN = 120

#: Most items and levels of a container shown in full (a larger one is shown in brief
#: by :mod:`reprlib`, whose depth is bounded: 20,000 nested tables gave a RecursionError
#: in ``repr``).
_SMALL_ITEMS, _SMALL_LEVELS = 1000, 8

_BRIEF = reprlib.Repr()
_BRIEF.maxlevel, _BRIEF.maxdict, _BRIEF.maxlist, _BRIEF.maxtuple = 3, 4, 4, 4
_BRIEF.maxstring = _BRIEF.maxother = _BRIEF.maxlong = MAX_SHOWN


def container_extent(value: object, levels: int, items: float = float("inf")) -> tuple[int, int]:
    """``(depth, count)`` of the containers in ``value``, walked without recursion (a
    value nested 20,000 deep overflows the stack of a recursive walk, of ``repr`` too).

    ``depth`` is the most levels of nested dicts, lists, tuples and sets (``value`` itself
    is level 1; a non-container has depth 0); ``count`` the items met (a dict's keys and
    values, a sequence's elements).  The walk stops as soon as ``depth > levels`` or
    ``count > items``, so the figures it returns then are only known to exceed the limit.
    The one walk of the error messages' values (:data:`_SMALL_LEVELS`,
    :data:`_SMALL_ITEMS`) and of parsed input (:data:`hymac.io.MAX_NESTING`)."""
    stack, depth, count = [(value, 1)], 0, 0
    while stack:
        v, level = stack.pop()
        if isinstance(v, dict):
            children = [*v.keys(), *v.values()]
        elif isinstance(v, (list, tuple, set, frozenset)):
            children = list(v)
        else:
            continue
        depth, count = max(depth, level), count + len(children)
        if depth > levels or count > items:
            break
        stack.extend((c, level + 1) for c in children)
    return depth, count


def _small(value: object) -> bool:
    """Whether ``value`` holds at most :data:`_SMALL_ITEMS` items over at most
    :data:`_SMALL_LEVELS` levels of containers (:func:`container_extent`)."""
    depth, count = container_extent(value, _SMALL_LEVELS, _SMALL_ITEMS)
    return depth <= _SMALL_LEVELS and count <= _SMALL_ITEMS


def _cut(text: str) -> str:
    """``text`` if at most :data:`MAX_SHOWN` characters, else its start, ``...`` and its
    length."""
    if len(text) <= MAX_SHOWN:
        return text
    return f"{text[:MAX_SHOWN]}... ({len(text):,} characters)"


def shown(value: object) -> str:
    """``value`` as an error message shows it: a float to 6 digits, a string quoted and cut
    at :data:`MAX_SHOWN` characters (``'AAAA...'... (3,000,000 characters)``), anything
    else by its ``repr`` (in brief, bounded in depth, if large), cut likewise; None as
    ``not given`` (TOML has no null and an option's None is its absence: ``--servo-motor =
    None`` read as if the user had typed None)."""
    if value is None:
        return "not given"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        if len(value) <= MAX_SHOWN:
            return repr(value)
        return f"{value[:MAX_SHOWN]!r}... ({len(value):,} characters)"
    try:
        if _small(value):
            return _cut(repr(value))
        text = _BRIEF.repr(value)
    except RecursionError:                  # a user object whose repr recurses
        return f"<a {type(value).__name__}>"
    size = len(value) if isinstance(value, (dict, list, tuple, set, frozenset)) else None
    return _cut(text) + ("" if size is None else f" ({size:,} items)")
