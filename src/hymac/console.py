"""What every sub-command shows the user: progress lines on standard error and the one
mapping from the exception hierarchy (:mod:`hymac.errors`) to the exit status.

A sub-command calls :func:`progress` for its ``say`` function and lets every error
propagate; :func:`hymac.cli.main` turns it into a one-line message and an exit status
through :func:`exit_status`, so no sub-command decides a status of its own (one that
wrote all it could and still failed in part returns :func:`finished_with`, which takes its
status from the same map).  The arguments every sub-command shares are defined here too
(:func:`add_config`, :func:`add_out`, :func:`add_quiet`, :func:`add_deprecated`).  The
module lives on the floor of the house (beside :mod:`hymac.errors`), so that the command
modules of every package may use it:

======  ==================================================================================
status  cause
======  ==================================================================================
0       success
1       an internal error (a bug): ``hymac --debug ...`` shows the traceback
2       bad input or usage (:class:`~hymac.errors.HymacError`; an unreachable Dask
        scheduler is an :class:`~hymac.errors.InputError` naming ``--scheduler``)
3       the computation ran but found no answer: a simulation or sampled loop diverged
        (:data:`DIVERGENCE`; what finished is written), or ``hymac optimise`` found no
        feasible design
130     interrupted (Ctrl-C)
======  ==================================================================================

Every number option of every command reads its text through the one number grammar and
character whitelist of :func:`hymac._validate.number` (:func:`read_numbers_strictly`):
``--margin-deg ６０``, ``1_000``, ``nan`` and ``inf`` are usage errors naming the option,
the value and the rule, where ``float()`` took them.

This module imports only the standard library, :mod:`hymac.errors` and
:mod:`hymac._validate`, so that ``hymac --help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path
from typing import Callable

from hymac._validate import number
from hymac.errors import HymacError, HymacWarning, InputError, shown

__all__ = ["progress", "error", "finished_with", "exit_status", "describe", "DIVERGENCE",
           "add_config", "add_out", "add_quiet", "add_no_figures", "add_deprecated",
           "resolve_aliases", "real_option", "whole_option", "read_numbers_strictly",
           "default_out", "OUT_ROOT", "OK", "INTERNAL", "BAD_INPUT", "DIVERGED", "NO_ANSWER", "INTERRUPTED"]

#: Every command's results go into ``OUT_ROOT/<command>`` unless ``--out`` says otherwise.
OUT_ROOT = Path("hymac-out")

OK, INTERNAL, BAD_INPUT, DIVERGED, INTERRUPTED = 0, 1, 2, 3, 130
NO_ANSWER = DIVERGED   # no feasible design: the run completed without an answer, as a divergence

#: The divergence errors (exit 3), as ``(module, class name)``, most general home first.
#: They are looked up only among the modules already imported: an exception of a class
#: cannot exist before its module is imported, so the mapping imports nothing (numba,
#: scipy) just to print an error.  ``hymac.errors`` is their home once they move there.
DIVERGENCE = (("hymac.errors", "DivergenceError"), ("hymac.errors", "LoopDivergence"),
              ("hymac.simulation.api", "DivergenceError"),
              ("hymac.control.sampled_loop", "LoopDivergence"))


def progress(command: str, quiet: bool = False) -> Callable[[str], None]:
    """The ``say(message)`` function of a sub-command: one line on standard error,
    ``hymac <command>: [  1.2 s] message`` (seconds since this call), nothing when
    ``quiet`` (``-q/--quiet``).

    Parameters
    ----------
    command : str
        The sub-command's name, e.g. ``"simulate"``.
    quiet : bool
        True to say nothing.
    """
    start = time.perf_counter()
    prefix = f"hymac {command}:" if command else "hymac:"

    def say(message: str) -> None:
        if not quiet:
            print(f"{prefix} [{time.perf_counter() - start:5.1f} s] {message}",
                  file=sys.stderr, flush=True)
    return say


def error(command: str | None, message: object) -> None:
    """Print ``hymac <command>: error: message`` on standard error (also used for one
    failed item of a command that carries on with the others)."""
    prefix = f"hymac {command}:" if command else "hymac:"
    print(f"{prefix} error: {message}", file=sys.stderr, flush=True)


def finished_with(command: str | None, exc: BaseException) -> int:
    """For a command that wrote every result it could and then ends with ``exc`` (a run
    that diverged among others that did not, a table refused among others written): print
    the error and return its exit status from :func:`exit_status`.  The command returns
    this status rather than raising, as its outputs are complete."""
    error(command, exc)
    return exit_status(exc)


def _divergence_classes() -> tuple[type, ...]:
    found = []
    for module, name in DIVERGENCE:
        cls = getattr(sys.modules.get(module), name, None)
        if isinstance(cls, type) and issubclass(cls, BaseException) and cls not in found:
            found.append(cls)
    return tuple(found)


def exit_status(exc: BaseException) -> int:
    """The exit status of a run that ended with ``exc`` (see the module's table)."""
    if isinstance(exc, KeyboardInterrupt):
        return INTERRUPTED
    if isinstance(exc, _divergence_classes()):
        return DIVERGED
    if isinstance(exc, HymacError):
        return BAD_INPUT
    return INTERNAL


def describe(exc: BaseException) -> str:
    """The one line the user sees for ``exc`` (after ``hymac <command>: ``)."""
    status = exit_status(exc)
    if status == INTERRUPTED:
        return "interrupted"
    if status in (BAD_INPUT, DIVERGED):
        return f"error: {exc}"
    return (f"internal error: {type(exc).__name__}: {exc} "
            "(rerun with --debug for the traceback)")


# ------------------------------------------------------------------ the one convention
def default_out(command: str) -> Path:
    """``hymac-out/<command>``: the default ``--out`` of ``hymac <command>``."""
    return OUT_ROOT / command


def add_config(parser: argparse.ArgumentParser, what: str = "machine and motions") -> None:
    """The rig as the optional positional argument ``CONFIG`` (dest ``config``; None: the
    thesis rig bundled with hymac)."""
    parser.add_argument("config", nargs="?", type=Path, default=None, metavar="CONFIG",
                        help=f"{what}, a rig TOML (default: the bundled thesis rig; "
                             "'hymac examples' copies example rigs)")


def add_out(parser: argparse.ArgumentParser, command: str, what: str = "results folder", *,
            per: str | None = None) -> None:
    """``--out DIR``, default ``hymac-out/<command>``.  With ``per`` (e.g. ``"study
    name"``) the default is None and the command writes into
    ``hymac-out/<command>/<per>`` (:func:`default_out` ``/ name``), as the help says."""
    default = default_out(command)
    shown = f"./{default.as_posix()}" + (f"/<{per}>" if per else "")
    parser.add_argument("--out", type=Path, default=None if per else default, metavar="DIR",
                        help=f"{what} (default {shown})")


def add_quiet(parser: argparse.ArgumentParser) -> None:
    """``-q/--quiet``: no progress messages on standard error."""
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress messages on standard error")


def add_no_figures(parser: argparse.ArgumentParser) -> None:
    """``--no-figures``, the same on every command that draws figures: no figure is drawn
    (matplotlib is not imported), the data files and ``report.html`` are written all the
    same, the report saying that its figures were skipped, and the index refreshed."""
    parser.add_argument("--no-figures", action="store_true",
                        help="draw no figures: the data and report.html are written all the "
                             "same (the report says the figures were skipped)")


def _number_option(whole: bool) -> Callable[[str], float | int]:
    def read(text: str) -> float | int:
        try:
            return number("", text, whole)
        except InputError as exc:           # argparse prefixes "argument --option: "
            raise argparse.ArgumentTypeError(f"{shown(exc.value)}: {exc.constraint}") from None
    read.__name__ = "whole number" if whole else "number"
    return read


real_option = _number_option(whole=False)
"""The ``type`` of a real-valued option: :func:`hymac._validate.number`; its error reads
``argument --margin-deg: '６０': must be a number written in ASCII digits 0-9, ...``."""

whole_option = _number_option(whole=True)
"""The ``type`` of a whole-number option (a count, a port): :func:`hymac._validate.number`
with ``whole=True``."""


def read_numbers_strictly(parser: argparse.ArgumentParser) -> None:
    """Give every option of ``parser`` and of its sub-commands declared ``type=float`` or
    ``type=int`` the strict reader :data:`real_option` or :data:`whole_option` (walked
    without recursion), so that no command reads a number with ``float()`` or ``int()``,
    which take Unicode digits, ``_`` separators, spaces, ``nan`` and ``inf``."""
    strict = {float: real_option, int: whole_option}
    stack, seen = [parser], set()
    while stack:
        p = stack.pop()
        if id(p) in seen:                  # an alias is the same parser (analyse, analyze)
            continue
        seen.add(id(p))
        for action in p._actions:
            action.type = strict.get(action.type, action.type)
            if isinstance(action, argparse._SubParsersAction):
                stack.extend(action.choices.values())


class _Deprecated(argparse.Action):
    """An old spelling of an option: noted for :func:`resolve_aliases`, with a warning."""

    def __init__(self, option_strings, dest, *, new: str, target: str, constant=None, **kw):
        self.new, self.target, self.constant = new, target, constant
        super().__init__(option_strings, dest, nargs=0 if constant is not None else None,
                         help=argparse.SUPPRESS, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        warnings.warn(f"{option_string} is deprecated and will be removed: use {self.new}",
                      HymacWarning, stacklevel=2)
        aliases = dict(getattr(namespace, "_aliases", {}))
        aliases[self.target] = (option_string, self.new,
                                self.constant if self.constant is not None else values)
        setattr(namespace, "_aliases", aliases)


def add_deprecated(parser: argparse.ArgumentParser, old: str, dest: str, new: str, *,
                   constant=None, type=None) -> None:
    """Keep ``old`` working as a hidden alias of the option stored in ``dest``; it warns
    (``hymac: warning: --rig is deprecated and will be removed: use CONFIG``) and
    :func:`resolve_aliases` moves its value into ``dest`` after parsing.  With
    ``constant`` the old option takes no value (a flag)."""
    kw = {} if type is None else {"type": type}
    parser.add_argument(old, dest=f"_alias_{dest}", action=_Deprecated, new=new, target=dest,
                        constant=constant, default=argparse.SUPPRESS, **kw)


def resolve_aliases(args: argparse.Namespace, parser: argparse.ArgumentParser | None = None
                    ) -> argparse.Namespace:
    """Move the values given under deprecated spellings into their options (refusing an
    option given under both spellings with different values)."""
    for dest, (old, new, value) in getattr(args, "_aliases", {}).items():
        current = getattr(args, dest, None)
        default = parser.get_default(dest) if parser is not None else None
        if current not in (None, False, default) and current != value:
            raise InputError(old, str(value), f"conflicts with {new} = {current}: give one")
        setattr(args, dest, value)
    if hasattr(args, "_aliases"):
        del args._aliases
    return args
