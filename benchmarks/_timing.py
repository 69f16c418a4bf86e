"""Timing helper shared by the benchmarks (run as scripts: this folder is on ``sys.path``)."""

import math
import time


def best_of(fn, repeat=3, clock=time.perf_counter):
    """Best of ``repeat`` calls of ``fn()`` [s].  ``clock``: ``time.perf_counter`` (wall
    clock, the default: parallel work) or ``time.thread_time`` (CPU time of the calling
    thread: single-threaded rows on a shared machine, where wall time would count other
    users' processes)."""
    best = math.inf
    for _ in range(repeat):
        t0 = clock()
        fn()
        best = min(best, clock() - t0)
    return best
