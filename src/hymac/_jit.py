"""numba compilation with a disk cache that stays valid: :func:`cached_njit`.

``numba.njit(cache=True)`` keys its on-disk index by the argument types.  A compiled
function that receives another compiled function as an argument is typed by that
dispatcher *object* (``type(CPUDispatcher(<function ... at 0x7f...>))``), which exists only
in the process that made it: the next process never finds its entry, compiles again and
appends one more overload (~0.5 MB) to the index, and once the index holds dozens of such
entries, unpickling them fails with ``ReferenceError: underlying object has vanished``
(numba issues #6251, #6264, #6972; hymac issue 11).

hymac's compiled engines therefore receive the linkage kernel as a small integer
(:mod:`hymac.simulation.kernels`), with fixed argument types, and their dispatchers use
:class:`SafeCache`, which

* never saves nor looks up an overload whose signature holds a process-bound type (a
  user's own kernel passed as a dispatcher still works; it is compiled once per process);
* treats an index or data file that cannot be read (truncated by a killed process,
  written by another numba or hymac version, unpicklable) as a cache miss: the function is
  recompiled and the entry rewritten, never crashed on;
* ignores a cache directory that cannot be written (read-only install);
* stamps its index with a digest of every hymac source file that holds compiled code
  (:func:`kernel_sources_digest`), beside numba's own stamp of the function's file: numba
  inlines the compiled functions a kernel calls, and checks only the modification time and
  size of the kernel's own file, so an edit of a callee in another module (a linkage's
  terms called by an engine) would otherwise leave the engine's stale machine code in use.

numba itself writes index and data files through a temporary file and ``os.replace``, so
concurrent processes see either the old or the new file.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
from collections.abc import Callable
from pathlib import Path

import numba
from numba.core.caching import FunctionCache

__all__ = ["cached_njit", "SafeCache", "process_bound", "kernel_sources_digest", "cache_is_cold"]

_log = logging.getLogger("hymac.jit")


def process_bound(sig: tuple) -> bool:
    """True if a signature holds a type that only exists in this process (a dispatcher,
    i.e. a compiled function passed as an argument, possibly inside a tuple)."""
    return any("Dispatcher(" in str(t) for t in sig)


@functools.cache
def kernel_sources_digest() -> str:
    """SHA-256 of the hymac source files that hold compiled code, read once per process.

    A file holds compiled code if its text names ``numba`` or ``cached_njit``; the digest
    covers their package-relative paths and contents, so it changes with any edit of a
    compiled function wherever it lives, and is the same for every process (and every
    installation) of the same sources.
    """
    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        try:
            text = path.read_bytes()
        except OSError:
            continue
        if b"numba" in text or b"cached_njit" in text:
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(b"\0")
            digest.update(text)
    return digest.hexdigest()


class SafeCache(FunctionCache):
    """numba's function cache, restricted to process-independent signatures, stamped with
    the digest of the compiled sources and tolerant of unreadable or unwritable cache files
    (module docstring)."""

    _stamped = False

    def _stamp(self) -> None:
        """Add :func:`kernel_sources_digest` to the index's source stamp (once, lazily: a
        module that defines a kernel but never runs it does not read the sources)."""
        if not self._stamped:
            cache_file = self._cache_file
            cache_file._source_stamp = (cache_file._source_stamp, kernel_sources_digest())
            self._stamped = True

    def load_overload(self, sig, target_context):
        self._stamp()
        args = sig if isinstance(sig, tuple) else getattr(sig, "args", ())
        if process_bound(tuple(args)):
            return None
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001 - any unreadable cache entry is a miss
            _log.info("numba cache of %s unreadable (%s); recompiling", self._name, type(exc).__name__)
            return None

    def save_overload(self, sig, data):
        self._stamp()
        args = sig if isinstance(sig, tuple) else getattr(sig, "args", ())
        if process_bound(tuple(args)):
            return
        try:
            super().save_overload(sig, data)
        except OSError:
            return  # a read-only or full cache directory: run without caching
        except Exception as exc:  # noqa: BLE001 - an unreadable index: start it afresh
            _log.info("numba cache index of %s unreadable (%s); rebuilt", self._name, type(exc).__name__)
            try:
                os.remove(self._cache_file._index_path)
                super().save_overload(sig, data)
            except Exception:  # noqa: BLE001 - still unusable: run without caching
                return


def cached_njit(*args, **options) -> Callable:
    """``numba.njit(cache=True, **options)`` with :class:`SafeCache` as its disk cache.

    Usable as ``@cached_njit`` or ``@cached_njit(parallel=True, ...)``.
    """
    options.pop("cache", None)

    def decorate(fn):
        dispatcher = numba.njit(cache=True, **options)(fn)
        dispatcher._cache = SafeCache(dispatcher.py_func)
        return dispatcher

    if args and callable(args[0]) and len(args) == 1 and not options:
        return decorate(args[0])
    return decorate


def cache_is_cold(dispatcher) -> bool:
    """True if ``dispatcher`` (a :func:`cached_njit` function) has no machine code on disk
    for these sources: its numba index is missing, of another numba version, or stamped for
    other sources (:func:`kernel_sources_digest`; numba's ``_load_index`` returns no
    overloads then), so its first call compiles -- the cue for a "compiling" message.
    Cheap: one small pickle read, no compilation.  False for anything without a
    :class:`SafeCache` (not ours to judge)."""
    cache = getattr(dispatcher, "_cache", None)
    if not isinstance(cache, SafeCache):
        return False
    try:
        cache._stamp()
        return not cache._cache_file._load_index()
    except Exception:  # noqa: BLE001 - an unreadable index is a miss: it will compile
        return True
