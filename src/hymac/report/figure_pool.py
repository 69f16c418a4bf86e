"""The processes that draw a report's figures, importing matplotlib once for all of them.

:class:`FigurePool` forks one worker at once (before the analysis, while the parent
computes); that worker imports matplotlib and the figure module (~0.9 s of CPU), then
forks the other workers from itself, so that they start with matplotlib imported instead
of importing it each.  The parent hands out the jobs one at a time: two to each worker
first (so that none waits while the parent writes the data), then the next to whichever
worker has finished its jobs: with the jobs in decreasing cost, no worker is left with a
long one at the end.
Every worker ends when the process that started it does (``kill -9`` included).  The
parent never imports matplotlib.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import traceback
from multiprocessing.connection import wait
from typing import Callable

from hymac.errors import HymacError

__all__ = ["FigurePool", "die_with_parent"]


def die_with_parent(parent: int) -> None:
    """End this process when ``parent`` ends (``kill -9`` included) instead of being left
    orphaned.  Linux: the kernel's parent-death signal (``prctl(PR_SET_PDEATHSIG,
    SIGKILL)``); elsewhere a thread that watches the parent's pid."""
    import signal
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(1, int(signal.SIGKILL), 0, 0, 0) != 0:   # 1 = PR_SET_PDEATHSIG
            raise OSError
    except (OSError, AttributeError):
        import threading
        import time

        def watch():
            while os.getppid() == parent:
                time.sleep(0.5)
            os._exit(1)
        threading.Thread(target=watch, daemon=True).start()
    if os.getppid() != parent:      # the parent died before the signal was armed
        os._exit(1)


def _serve(conn) -> None:
    """A worker's loop: ``(index, function, args)`` in, ``(index, ok, answer)`` out, until
    None or the parent's end closes."""
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        index, fn, args = msg
        try:
            answer = (index, True, fn(*args))
        except BaseException as exc:          # the parent re-raises it
            answer = (index, False, _portable(exc))
        conn.send(answer)


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it survives pickling, else a RuntimeError carrying its traceback."""
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:
        return RuntimeError("".join(traceback.format_exception(exc)))


def _first_worker(parent: int, ends: list, warm: Callable[[], None]) -> None:
    """The process forked by the parent: import matplotlib (``warm``), fork the others from
    itself, serve its own connection, then wait for its children."""
    die_with_parent(parent)
    warm()
    children = []
    for i in range(1, len(ends)):
        pid = os.fork()
        if pid == 0:                                  # a worker with matplotlib imported
            try:
                die_with_parent(os.getppid())
                for j, e in enumerate(ends):
                    if j != i:
                        e.close()
                _serve(ends[i])
            finally:
                os._exit(0)
        children.append(pid)
    for e in ends[1:]:
        e.close()
    _serve(ends[0])
    for pid in children:
        try:
            os.waitpid(pid, 0)
        except ChildProcessError:
            pass


class FigurePool:
    """``workers`` processes (>= 2) that import matplotlib once (see the module's
    docstring).  Use as a context manager; :meth:`run` hands out jobs."""

    def __init__(self, workers: int, warm: Callable[[], None]):
        ctx = multiprocessing.get_context("fork")
        self._max_workers = workers
        pairs = [ctx.Pipe(duplex=True) for _ in range(workers)]
        self._conns = [a for a, _ in pairs]
        self._proc = ctx.Process(target=_first_worker, daemon=True,
                                 args=(os.getpid(), [b for _, b in pairs], warm))
        self._proc.start()
        for _, b in pairs:
            b.close()
        self._closed = False

    def run(self, calls: list[tuple], meanwhile: Callable[[], None] | None = None) -> list:
        """Answers of ``fn(*args)`` for each ``(fn, args)`` of ``calls``, in their order;
        ``calls`` are handed out in that order too (put the costliest first).
        ``meanwhile`` runs here once the first jobs are out (two to each worker, so that
        none waits for this process meanwhile; after that a worker gets its next job when
        it has finished the one before).  A worker that died is a
        named :class:`~hymac.errors.HymacError`; an error in a job is raised here."""
        answers: dict = {}
        todo = list(enumerate(calls))
        busy = {id(c): 0 for c in self._conns}

        def hand_out(conn):
            if todo:
                i, (fn, args) = todo.pop(0)
                conn.send((i, fn, args))
                busy[id(conn)] += 1
        try:
            for _ in range(2):
                for conn in self._conns:
                    hand_out(conn)
            if meanwhile is not None:
                meanwhile()
            while len(answers) < len(calls):
                ready = wait([c for c in self._conns if busy[id(c)]])
                for conn in ready:
                    i, ok, answer = conn.recv()
                    busy[id(conn)] -= 1
                    if not ok:
                        raise answer
                    answers[i] = answer
                    if not busy[id(conn)]:     # one deep from now on: the last jobs go
                        hand_out(conn)         # to whichever worker is free first
        except (EOFError, OSError, BrokenPipeError):
            raise HymacError(
                "a figure worker process died while rendering the figures (killed, e.g. "
                "by the out-of-memory killer); summary.json and the CSVs were written; "
                "rerun, or use --no-figures") from None
        return [answers[i] for i in range(len(calls))]

    def close(self) -> None:
        """Tell the workers to end (they do while this process goes on, e.g. writing the
        page); :meth:`shutdown` then only waits for them.  No job can be run after."""
        if self._closed:
            return
        self._closed = True
        for conn in self._conns:
            try:
                conn.send(None)
            except OSError:
                pass
            conn.close()

    def shutdown(self) -> None:
        """:meth:`close`, then wait for the workers to end (killed after 10 s)."""
        self.close()
        self._proc.join(timeout=10)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.shutdown()
        return False
