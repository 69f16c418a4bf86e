"""Every file hymac reads or writes goes through here.

Reading (:func:`read_text`, :func:`read_toml`): a path that is missing, a directory or
anything else that is not a regular file (a FIFO, a device: refused before reading, never
waited on), unreadable, larger than :data:`MAX_INPUT_BYTES`, binary, UTF-16/32 or otherwise not UTF-8 is
an :class:`~hymac.errors.InputError` naming the field, the path and the reason (exit 2 at
the command line), never a ``UnicodeDecodeError``.  A UTF-8 byte-order mark is accepted
(editors on Windows write one) and removed.

Writing: :func:`check_output_dir` refuses an ``--out`` that is a file, lies under a file
or cannot be written, *before* any computing; :func:`atomic_write_text` and
:func:`write_json` write through a temporary file and an atomic rename, so a reader never
sees half a file; :func:`write_json` refuses NaN and infinity rather than writing them.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import shutil
import stat
import tempfile
import tomllib
from pathlib import Path

import numpy as np

from hymac.errors import InputError, container_extent

__all__ = ["read_text", "read_toml", "parse_toml", "parse_json", "read_bundled_text", "read_bundled_toml",
           "check_output_dir", "atomic_write_text",
           "atomic_writer", "output_lock", "finish_outputs", "staged_outputs", "recover_outputs",
           "Staging", "write_error", "write_json", "json_safe", "output_file", "MAX_INPUT_BYTES",
           "MAX_NESTING", "MANIFEST"]

MAX_INPUT_BYTES = 16 * 2**20
"""Largest input file read [bytes] (16 MiB: the bundled rig is 12 kB, a 10,000-motor
catalogue about 2 MB)."""

MAX_NESTING = 32
"""Most levels of tables and arrays a TOML input may nest (the bundled files nest 5, a
study's rig overrides a few more); deeper is refused before any code walks it (20,000
nested tables ``[a.a.a...]`` overflowed the stack of the error's ``repr``)."""

_BOMS = ((b"\xff\xfe\x00\x00", "UTF-32"), (b"\x00\x00\xfe\xff", "UTF-32"),
         (b"\xff\xfe", "UTF-16"), (b"\xfe\xff", "UTF-16"))


def read_text(field: str, path: str | Path) -> str:
    """The text of the UTF-8 file ``path`` given for the input ``field``.

    Raises
    ------
    hymac.errors.InputError
        ``field = 'path': <reason>`` for a missing file, a directory, anything else that is
        not a regular file (a FIFO, a device, a socket), a file that cannot be
        read, one larger than :data:`MAX_INPUT_BYTES`, or one that is not UTF-8 text.
    """
    p = Path(path)
    shown = str(p)
    try:
        if p.is_dir():
            raise InputError(field, shown, "is a directory, not a file")
        if not p.exists():
            raise InputError(field, shown, "no such file")
        mode = p.stat().st_mode             # not opened at all unless a regular file (a
        if not stat.S_ISREG(mode):          # device's open may act; a FIFO's blocks)
            raise InputError(field, shown, f"is {_kind(mode)}, not a regular file")
        # opened without blocking and checked again on the open descriptor (the path may
        # have been replaced meanwhile), so the file read is the file checked
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            st = os.fstat(fh.fileno())
            if not stat.S_ISREG(st.st_mode):
                raise InputError(field, shown, f"is {_kind(st.st_mode)}, not a regular file")
            if st.st_size > MAX_INPUT_BYTES:
                raise InputError(field, shown, f"is {st.st_size / 2**20:.1f} MiB, larger than "
                                               f"the {MAX_INPUT_BYTES // 2**20} MiB an input "
                                               "file may be")
            data = fh.read(MAX_INPUT_BYTES + 1)
    except PermissionError:
        raise InputError(field, shown, "cannot be read (permission denied)") from None
    except OSError as exc:
        raise InputError(field, shown, f"cannot be read ({exc.strerror or type(exc).__name__})") from None
    for bom, name in _BOMS:
        if data.startswith(bom):
            raise InputError(field, shown, f"is {name} encoded; save it as UTF-8")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    if b"\x00" in data:
        raise InputError(field, shown, f"is not a text file (a NUL byte at offset {data.index(0)})")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise InputError(field, shown, f"is not UTF-8 text (byte 0x{data[exc.start]:02x} on line {line}); "
                                       "save it as UTF-8") from None
    return text


def _kind(mode: int) -> str:
    """What a file of ``os.stat`` mode ``mode`` that is not a regular file is."""
    for test, what in ((stat.S_ISFIFO, "a named pipe (FIFO)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory")):
        if test(mode):
            return what
    return "a special file"


def read_toml(field: str, path: str | Path) -> tuple[dict, str]:
    """``(data, text)`` of the TOML file ``path`` (read by :func:`read_text`).

    Raises
    ------
    hymac.errors.InputError
        As :func:`read_text`, or ``is not valid TOML: <line, column, reason>``.
    """
    text = read_text(field, path)
    return parse_toml(field, str(path), text), text


def parse_toml(field: str, source: str, text: str) -> dict:
    """Parse TOML ``text`` read from ``source`` for ``field`` (the one TOML parser of
    hymac: rigs, studies, drive catalogues, bond graphs and the bundled data).

    Raises
    ------
    hymac.errors.InputError
        ``field = 'source': is not valid TOML: <line, column, reason>``, or nests tables
        or arrays more than :data:`MAX_NESTING` levels deep.
    """
    deep = f"must nest tables and arrays at most {MAX_NESTING} levels deep"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(field, source, f"is not valid TOML: {exc}") from None
    except RecursionError:                  # the parser recurses per level of [ and {
        raise InputError(field, source, deep) from None
    if container_extent(data, MAX_NESTING)[0] > MAX_NESTING:
        raise InputError(field, source, deep)
    return data


def parse_json(field: str, text: str | bytes) -> object:
    """Parse JSON ``text`` given as ``field`` (the design app's request bodies) within the
    limits of TOML input: at most :data:`MAX_NESTING` levels of objects and arrays, and
    only finite numbers (Python's parser takes ``NaN``, ``Infinity`` and ``1e999``).

    Raises
    ------
    hymac.errors.InputError
        ``field = <what>: is not valid JSON ...``, ``must hold only finite numbers``, or
        ``must nest objects and arrays at most 32 levels deep``.
    """
    deep = f"must nest objects and arrays at most {MAX_NESTING} levels deep"

    def finite_number(token: str) -> float:
        value = float(token)
        if not math.isfinite(value):
            raise InputError(field, token, "must hold only finite numbers (JSON has no "
                                           "NaN or infinity)")
        return value

    unit = "byte" if isinstance(text, bytes) else "character"
    size = f"{len(text):,} {unit}{'' if len(text) == 1 else 's'}"
    try:
        data = json.loads(text, parse_float=finite_number, parse_constant=finite_number)
    except InputError:
        raise
    except RecursionError:                  # the parser recurses per level of [ and {
        raise InputError(field, size, deep) from None
    except UnicodeDecodeError:
        raise InputError(field, size, "must be UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise InputError(field, size, f"is not valid JSON: {exc}") from None
    except ValueError:                      # an integer of more than 4,300 digits
        raise InputError(field, size, "is not valid JSON: an integer of more than 4,300 "
                                      "digits") from None
    if container_extent(data, MAX_NESTING)[0] > MAX_NESTING:
        raise InputError(field, size, deep)
    return data


def read_bundled_text(name: str) -> str:
    """The text of ``name``, a file bundled in the package ``hymac.data`` (the thesis rig,
    the example catalogues)."""
    from importlib import resources
    return resources.files("hymac.data").joinpath(name).read_text(encoding="utf-8")


def read_bundled_toml(field: str, name: str) -> tuple[dict, str]:
    """``(data, text)`` of the bundled TOML file ``name`` (:func:`read_bundled_text`),
    parsed by :func:`parse_toml` with the source ``(bundled) name``."""
    text = read_bundled_text(name)
    return parse_toml(field, f"(bundled) {name}", text), text


def check_output_dir(path: str | Path, field: str = "--out") -> Path:
    """Make sure the output folder ``path`` can be written, before any computing; nothing
    is created or changed (a probe file is made and removed in an existing folder).

    Raises
    ------
    hymac.errors.InputError
        If ``path`` is a file, lies under a file, or cannot be created or written.
    """
    p = Path(path)
    shown = str(p)
    existing = p
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        where = "is a file" if existing == p else f"lies under the file {existing}"
        raise InputError(field, shown, f"must be a folder, but {where}")
    created = []                           # folders made for the probe, removed after it
    try:
        for d in reversed([p, *p.parents]):
            if not d.exists():
                d.mkdir()
                created.append(d)
        fd, probe = tempfile.mkstemp(prefix=".hymac-write-test-", dir=p)
        os.close(fd)
        os.remove(probe)
    except PermissionError:
        raise InputError(field, shown, "cannot be written (permission denied)") from None
    except OSError as exc:
        raise InputError(field, shown, f"cannot be written ({exc.strerror or type(exc).__name__})") from None
    finally:
        for d in reversed(created):
            try:
                d.rmdir()
            except OSError:
                pass
    return p


@contextlib.contextmanager
def output_lock(path: str | Path, field: str = "--out"):
    """Hold an exclusive lock on the output folder ``path`` for the duration of the block,
    so that two runs never write into the same folder at once.

    The lock is ``flock`` on ``.<name>.hymac-lock`` beside the folder (released by the
    kernel when the process ends, even by ``kill -9``, so a stale lock cannot block; the
    file is removed when the run ends normally).

    Raises
    ------
    hymac.errors.InputError
        If another process holds the lock (its pid is named).
    """
    import fcntl

    p = Path(path)
    lock = p.parent / f".{p.name or 'out'}.hymac-lock"
    try:
        fh = open(lock, "a+")
    except OSError:
        yield p                       # cannot make a lock file (read-only parent): no lock
        return
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "?"
            raise InputError(field, str(p), f"is being written by another hymac run (pid {holder}); "
                                            "wait for it to finish or choose another folder") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        try:
            yield p
        finally:
            try:
                lock.unlink()         # leave no trace; a run that opened it meanwhile
            except OSError:           # already failed its non-blocking lock
                pass
            fcntl.flock(fh, fcntl.LOCK_UN)
    finally:
        fh.close()


@contextlib.contextmanager
def atomic_writer(path: str | Path, newline: str | None = ""):
    """Context manager: a text file handle (UTF-8) whose content replaces ``path`` atomically
    when the block ends without an exception (and is discarded otherwise)."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise write_error(path, exc) from None
    try:
        try:
            with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
                yield fh
            os.chmod(tmp, 0o666 & ~_UMASK)     # mkstemp's 0600 -> what open() would give
            os.replace(tmp, path)
        except OSError as exc:
            raise write_error(path, exc) from None
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise


def output_file(folder: str | Path, name: str, field: str = "output file") -> Path:
    """``folder / name`` for a file a command writes, refused unless it stays inside
    ``folder``: ``name`` must be one path component (no separator, not ``.`` or ``..``,
    not absolute) and the resolved path (symbolic links followed) must lie in the resolved
    ``folder``.  The writer's own check behind the names' validation at parsing
    (:func:`hymac._validate.file_name`): a name that got past it still cannot write
    outside ``--out``.

    Raises
    ------
    hymac.errors.InputError
        ``output file = 'name': must stay inside the output folder ...``.
    """
    folder = Path(folder)
    text = str(name)
    inside = (text not in ("", ".", "..") and "/" not in text and os.sep not in text
              and (os.altsep is None or os.altsep not in text) and "\x00" not in text)
    if inside:
        base = folder.resolve()
        target = (folder / text).resolve()
        inside = target.parent == base
    if not inside:
        raise InputError(field, text, f"must stay inside the output folder {folder} (a "
                                      "single file name, no path)")
    return folder / text


def write_error(path: str | Path, exc: OSError) -> InputError:
    """The error for an output file that could not be written: the file and the reason
    (``No space left on device: the disk is full``, ``permission denied`` ...)."""
    import errno
    reason = exc.strerror or type(exc).__name__
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        reason += ": the disk (or your quota) is full; free some space and rerun"
    return InputError("output file", str(path), f"cannot be written ({reason})")


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _umask()                             # read once: os.umask is process-wide


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file in the same folder and an
    atomic rename: readers see the old file or the new one, never a part."""
    with atomic_writer(path) as fh:
        fh.write(text)
    return Path(path)


MANIFEST = "manifest.json"
"""Name of the file listing what the last run wrote into its output folder."""


def finish_outputs(out: str | Path, started: float, command: str) -> Path | None:
    """Close a run's output folder: list the files this run wrote (modified since
    ``started``, a ``time.time()``) in ``manifest.json`` with their size and SHA-256, and
    remove the files the *previous* run's manifest listed that this run did not write
    again, so that no result of an older run is left looking current.  Files hymac did not
    list (the user's own) are never touched.

    Returns the manifest's path (None if ``out`` does not exist).
    """
    import hashlib
    import time as _time

    out = Path(out)
    if not out.is_dir():
        return None
    old: set[str] = set()
    try:
        old = set(json.loads((out / MANIFEST).read_text(encoding="utf-8")).get("files", {}))
    except (OSError, ValueError, AttributeError):
        pass
    files = {}
    for p in sorted(out.rglob("*")):
        rel = p.relative_to(out).as_posix()
        if not p.is_file() or rel == MANIFEST or any(part.startswith(".") for part in p.parts[len(out.parts):]):
            continue
        st = p.stat()
        if st.st_mtime >= started:
            files[rel] = {"bytes": st.st_size, "sha256": hashlib.sha256(p.read_bytes()).hexdigest()}
    for rel in sorted(old - set(files)):
        stale = out / rel
        if stale.is_file():
            stale.unlink()
    manifest = {"command": command, "finished": _time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "files": files}
    return atomic_write_text(out / MANIFEST, json.dumps(manifest, indent=2) + "\n")


# ----------------------------------------------------------------------------- staging
STAGING_PREFIX = ".hymac-staging-"
"""A run's files are written into ``OUT/.hymac-staging-<pid>/`` (hidden, inside the output
folder so that moving them into place is a rename on one file system)."""

COMMITTING = ".hymac-commit"
"""A staging folder renamed to ``OUT/.hymac-commit`` is a complete run being moved into
place: whoever next takes the folder's lock finishes the moves (:func:`recover_outputs`)."""

INCOMPLETE = "incomplete"
"""Sub-folder that receives the files a failed run completed (its manifest says
``"complete": false``); the next complete run into the folder removes it."""

_JOURNAL = ".hymac-journal.json"


def _kill_point(point: str) -> None:
    """Test hook: ``HYMAC_TEST_KILL_AT=<point>`` makes the process kill itself with SIGKILL
    when it reaches ``point`` (``staged``, ``committed``, ``moved-<n>``), so that tests can
    interrupt a run at an exact moment.  Unset in normal use."""
    if os.environ.get("HYMAC_TEST_KILL_AT") == point:
        import signal
        os.kill(os.getpid(), signal.SIGKILL)


def _hymac_files(folder: Path) -> list[str]:
    """Relative POSIX paths of the files under ``folder``, hidden files and folders
    excluded, sorted."""
    rels = []
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder)
        if p.is_file() and not any(part.startswith(".") for part in rel.parts):
            rels.append(rel.as_posix())
    return rels


def _listing(folder: Path, rels: list[str]) -> dict:
    import hashlib

    files = {}
    for rel in rels:
        data = (folder / rel).read_bytes()
        files[rel] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    return files


def _read_manifest(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("files"), dict) else None


def _manifest_text(command: str, files: dict, complete: bool, reason: str | None = None,
                   status: int | None = None) -> str:
    import time as _time
    manifest = {"command": command, "finished": _time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "complete": complete, "files": files}
    if status is not None:
        manifest["exit_status"] = status
    if reason:
        manifest["failed"] = reason
    return json.dumps(manifest, indent=2) + "\n"


def _is_incomplete_run(folder: Path) -> bool:
    m = _read_manifest(folder / MANIFEST)
    return folder.is_dir() and m is not None and m.get("complete") is False


def _remove_empty_parents(path: Path, top: Path) -> None:
    d = path.parent
    while d != top and top in d.parents:
        try:
            d.rmdir()
        except OSError:
            return
        d = d.parent


def recover_outputs(out: str | Path) -> None:
    """Bring the output folder ``out`` to a consistent state after a run was killed
    (``kill -9``, power loss): a complete run that was being moved into place
    (``OUT/.hymac-commit``) is moved in the rest of the way; staging folders of runs that
    never completed are removed (the previous run's files were never touched by them).

    Call only while holding :func:`output_lock` on ``out`` (no other run is writing).
    """
    out = Path(out)
    if not out.is_dir():
        return
    committing = out / COMMITTING
    if committing.is_dir():
        _roll_forward(committing, out)
    for stale in out.glob(STAGING_PREFIX + "*"):
        shutil.rmtree(stale, ignore_errors=True)


def _roll_forward(committing: Path, out: Path) -> None:
    """Move a committed run's files from ``committing`` into ``out`` (idempotent: a file
    already moved is simply no longer there), remove the previous run's files it did not
    write again and the folder of an earlier incomplete run, then the manifest, last."""
    try:
        journal = json.loads((committing / _JOURNAL).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        journal = {"remove": []}
    moved = 0
    for rel in _hymac_files(committing):
        if rel == MANIFEST:
            continue
        target = out / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(committing / rel, target)
        moved += 1
        _kill_point(f"moved-{moved}")
    for rel in journal.get("remove", []):
        stale = out / rel
        if stale.is_file() and out.resolve() in stale.resolve().parents:
            stale.unlink()
            _remove_empty_parents(stale, out)
    if journal.get("incomplete"):
        shutil.rmtree(out / journal["incomplete"], ignore_errors=True)
    if (committing / MANIFEST).exists():
        os.replace(committing / MANIFEST, out / MANIFEST)
    shutil.rmtree(committing, ignore_errors=True)


class Staging:
    """The staging folder of one run (see :func:`staged_outputs`).

    Attributes
    ----------
    out : Path
        The output folder the user asked for.
    path : Path
        Where the run writes (``OUT/.hymac-staging-<pid>``).
    complete : bool
        Set False by the caller when the run did not succeed although it raised nothing
        (its files are then kept as an incomplete run; ``reason`` says why).
    status : int or None
        The run's exit status, recorded in the manifest.
    kept : Path or None
        After the block: where the files of an incomplete run were kept.
    """

    def __init__(self, out: Path, path: Path) -> None:
        self.out = out
        self.path = path
        self.complete = True
        self.reason: str | None = None
        self.status: int | None = None
        self.kept: Path | None = None


class _Rewriting:
    """A text stream that shows the staging folder's path as the output folder's."""

    def __init__(self, stream, pairs) -> None:
        self._stream = stream
        self._pairs = pairs

    def write(self, text):
        if isinstance(text, str):
            for a, b in self._pairs:
                text = text.replace(a, b)
        return self._stream.write(text)

    def __getattr__(self, name):
        return getattr(self._stream, name)


@contextlib.contextmanager
def _shown_as(stage: Path, out: Path):
    import sys
    pairs = [(str(stage), str(out))]
    if str(stage.absolute()) != str(stage):
        pairs.insert(0, (str(stage.absolute()), str(out.absolute())))
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _Rewriting(sys.stdout, pairs), _Rewriting(sys.stderr, pairs)
    try:
        yield
    finally:
        sys.stdout, sys.stderr = saved


def _show_out_in(exc: BaseException, stage: Path, out: Path) -> None:
    """Let an error's message name the file in ``out``, not in the staging folder."""
    def fix(v):
        return v.replace(str(stage.absolute()), str(out.absolute())).replace(str(stage), str(out)) \
            if isinstance(v, str) else v
    try:
        exc.args = tuple(fix(a) for a in exc.args)
        for attr in ("value", "filename"):
            if isinstance(getattr(exc, attr, None), str):
                setattr(exc, attr, fix(getattr(exc, attr)))
    except (AttributeError, TypeError):
        pass


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT/SIGTERM (delivered after the block) while a commit moves files, so that
    Ctrl-C cannot stop it half way; SIGKILL can, and :func:`recover_outputs` completes it."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def staged_outputs(out: str | Path, command: str, field: str = "--out"):
    """Context manager for one run's output folder: yields a :class:`Staging` whose
    ``path`` the run writes into instead of ``out``.  The rule:

    * **Complete run** (the block ends without an exception and ``complete`` stays True;
      the CLI's rule: the command returned, whatever its exit status):
      its files replace the previous run's — each file moved into ``out`` by a rename, the
      previous run's files that this run did not write again removed (the user's own files,
      which no manifest lists, are never touched), ``manifest.json`` (every file with its
      size and SHA-256, ``"complete": true``) moved last.  The moves start by renaming the
      staging folder to ``OUT/.hymac-commit``: a run killed before that leaves the previous
      run intact, one killed after it is completed by the next run into ``out``
      (:func:`recover_outputs`); SIGINT and SIGTERM wait until the moves are done.
    * **Failed run** (an exception, Ctrl-C, or ``complete`` set False): the previous run's
      files stay untouched; the files the failed run had finished (each written atomically:
      e.g. the data written before the figures) are kept in ``OUT/incomplete/`` with a
      manifest ``"complete": false`` naming the failure (``kept`` says where), replacing an
      earlier incomplete run's; nothing is kept if the run finished no file.
    * **A run that wrote no file** (e.g. one that refused its input) changes nothing.
    * **Killed run** (``kill -9``): the previous run stays intact; the hidden staging folder
      is removed by the next run into ``out``.

    ``out`` is created for the run if missing and removed again (with the parent folders
    made for it) if the run leaves nothing in it.  While the block runs, paths printed to
    stdout/stderr show ``out`` in place of the staging folder.  Hold :func:`output_lock`
    on ``out`` around it.
    """
    out = Path(out)
    created = [d for d in reversed([out, *out.parents]) if not d.exists()]
    out.mkdir(parents=True, exist_ok=True)
    recover_outputs(out)
    stage = Staging(out, out / f"{STAGING_PREFIX}{os.getpid()}")
    shutil.rmtree(stage.path, ignore_errors=True)
    stage.path.mkdir()
    try:
        try:
            with _shown_as(stage.path, out):
                yield stage
        except BaseException as exc:
            _show_out_in(exc, stage.path, out)
            reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else \
                (str(exc) or type(exc).__name__)
            _keep_incomplete(stage, command, reason)
            raise
        if stage.complete:
            _kill_point("staged")
            _commit(stage, command)
        else:
            _keep_incomplete(stage, command, stage.reason or "the run did not complete")
    finally:
        shutil.rmtree(stage.path, ignore_errors=True)
        for d in reversed(created):
            try:
                d.rmdir()
            except OSError:
                break


def _commit(stage: Staging, command: str) -> None:
    out = stage.out
    rels = _hymac_files(stage.path)
    if not rels:                          # a run that wrote nothing (refused its input)
        return                            # changes nothing
    files = _listing(stage.path, rels)
    old = _read_manifest(out / MANIFEST) or {"files": {}}
    journal = {"remove": sorted(set(old["files"]) - set(files) - {MANIFEST})}
    if _is_incomplete_run(out / INCOMPLETE):
        journal["incomplete"] = INCOMPLETE
    with open(stage.path / _JOURNAL, "w", encoding="utf-8") as fh:
        json.dump(journal, fh)
        fh.flush()
        os.fsync(fh.fileno())
    with open(stage.path / MANIFEST, "w", encoding="utf-8") as fh:
        fh.write(_manifest_text(command, files, True, status=stage.status))
    with _signals_held():
        committing = out / COMMITTING
        os.rename(stage.path, committing)              # the commit point
        _kill_point("committed")
        _roll_forward(committing, out)


def _keep_incomplete(stage: Staging, command: str, reason: str) -> None:
    rels = _hymac_files(stage.path)
    if not rels:
        return
    try:
        for p in sorted(stage.path.rglob(".*"), reverse=True):   # temporary files of writes
            if p.is_file():                                       # cut short (a killed worker)
                p.unlink()
        files = _listing(stage.path, rels)
        (stage.path / MANIFEST).write_text(_manifest_text(command, files, False, reason),
                                           encoding="utf-8")
        target = stage.out / INCOMPLETE
        if target.exists() and not _is_incomplete_run(target):
            target = stage.out / f"{INCOMPLETE}-{os.getpid()}"   # a folder of the user's
        shutil.rmtree(target, ignore_errors=True)
        os.rename(stage.path, target)
        stage.kept = target
    except OSError:
        pass                                  # a full or broken disk: keep the error raised


def json_safe(obj):
    """JSON-safe copy: numpy scalars and arrays to Python, non-finite floats to None."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(path: str | Path, data: dict) -> Path:
    """Write ``data`` as indented JSON, atomically (NaN/inf never appear: they become null,
    the JSON for 'no value')."""
    return atomic_write_text(path, json.dumps(json_safe(data), indent=2, allow_nan=False) + "\n")


def write_csv(path: str | Path, columns: dict) -> Path:
    """Write equal-length columns as CSV with a header row (full float precision)."""
    path = Path(path)
    names = list(columns)
    # + 0.0 turns a negative zero (e.g. -sign(v) * 0 N of an idle load) into 0.0
    data = np.column_stack([np.asarray(columns[n], float) for n in names]) + 0.0
    with atomic_writer(path) as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in data:
            w.writerow([repr(float(v)) if math.isfinite(v) else "" for v in row])
    return path
