"""Design sweeps on Dask: chunked, written to Parquet chunk by chunk, resumable.

:func:`run_sweep` draws the designs of a study (:func:`hymac.studies.study.design_matrix`:
grid, random or Latin hypercube), splits them into chunks of ``study.chunk_size``
consecutive design ids and evaluates each chunk as one task
(:func:`hymac.studies.evaluate.evaluate_designs`) on

* a local Dask cluster (``scheduler="local"``, default ``workers=2`` processes of one
  thread each: both cores of a small machine),
* an existing cluster (``scheduler="tcp://host:8786"``), or
* no cluster at all (``scheduler="synchronous"``: the same chunks in this process, for
  debugging and tests).

Output directory::

    manifest.json              the study's fingerprint, design count and chunking
    chunks/chunk-000012.parquet  rows of designs 12 * chunk_size ... (one file per chunk)
    results.parquet            all rows, sorted by design id (written at the end)
    summary.json, report.html, figures/*.png

Each chunk file is written by the client, through a temporary name and an atomic rename,
as soon as its task returns, so a killed sweep keeps every finished chunk.  Running the
same study into the same directory again skips the chunks whose file exists: no finished
row is lost and none is computed or stored twice.  A directory holding another study
(different fingerprint) is refused; ``fresh=True`` starts afresh, clearing every chunk.  A
chunk file that cannot be read or does not hold its designs' rows (a disk fault, a file
copied over it) is named in a warning and computed again.
"""

from __future__ import annotations

import json
import os
import re
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hymac.errors import InputError
from hymac.studies.study import Study, design_matrix

__all__ = ["run_sweep", "SweepResult", "chunk_bounds", "read_results", "run_chunk",
           "summarise"]


@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    out_dir : Path
    designs : int
        Designs in the study.
    chunks : int
        Chunks in the study.
    computed, skipped : int
        Chunks computed in this run and chunks found finished from an earlier run.
    seconds : float
        Wall time of this run (chunks only). [s]
    summary : dict
        Content of ``summary.json``.
    files : dict
        Paths written.
    """

    out_dir: Path
    designs: int
    chunks: int
    computed: int
    skipped: int
    seconds: float
    summary: dict
    files: dict


def chunk_bounds(n: int, size: int) -> list[tuple[int, int]]:
    """``[(start, stop), ...]`` of consecutive design ids."""
    return [(s, min(s + size, n)) for s in range(0, n, size)]


def _chunk_path(out_dir: Path, k: int) -> Path:
    return out_dir / "chunks" / f"chunk-{k:06d}.parquet"


def _table(cols: dict):
    import pyarrow as pa
    arrays = {}
    for k, v in cols.items():
        if k in ("route", "error"):
            arrays[k] = pa.array(list(v), pa.string())
        else:
            arrays[k] = pa.array(np.asarray(v))
    return pa.table(arrays)


def _write_parquet_atomic(table, path: Path) -> Path:
    import pyarrow.parquet as pq
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
    return path


def run_chunk(study: Study, start: int, X: np.ndarray, threads: int | None = None) -> dict:
    """Evaluate one chunk (designs ``start ... start + len(X) - 1``); the Dask task."""
    from hymac.studies.evaluate import evaluate_designs
    if threads is not None:
        import numba
        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    return evaluate_designs(study, np.arange(start, start + X.shape[0]), X)


def _manifest(out_dir: Path, study: Study, n: int, fresh: bool) -> None:
    from hymac.io import write_json
    path = out_dir / "manifest.json"
    want = {"fingerprint": study.fingerprint(), "designs": n, "chunk_size": study.chunk_size,
            "fields": study.fields, "study": study.name, "kind": study.kind}
    if path.is_file() and not fresh:
        try:
            have = json.loads(path.read_text(encoding="utf-8"))
            if not isinstance(have, dict):
                raise ValueError("not a table")
        except (OSError, ValueError) as exc:
            raise InputError("out", str(out_dir), f"holds an unreadable {path.name} ({exc}); "
                             "choose another output directory or start afresh (--fresh)") from None
        if have.get("fingerprint") != want["fingerprint"]:
            raise InputError("out", str(out_dir),
                             f"holds results of another study ({have.get('study')!r}, "
                             f"fingerprint {have.get('fingerprint')}); choose another "
                             "output directory or start afresh (--fresh)")
    if fresh:                             # start afresh: no finished chunk is kept
        for p in (out_dir / "chunks").glob("chunk-*.parquet"):
            p.unlink()
    write_json(path, want)


def _drop_broken_chunks(out_dir: Path, bounds: list[tuple[int, int]]) -> list[str]:
    """Check every finished chunk file before a resume: one that cannot be read as Parquet
    (truncated, overwritten, not Parquet) or does not hold exactly its designs' rows is
    named in a :class:`~hymac.errors.HymacWarning` and removed, so that it is computed
    again.  Returns the names of the removed chunks."""
    import warnings

    import pyarrow.parquet as pq

    from hymac.errors import HymacWarning
    dropped = []
    for k, (s, e) in enumerate(bounds):
        path = _chunk_path(out_dir, k)
        if not path.is_file():
            continue
        try:
            ids = pq.read_table(path, columns=["design"]).column("design").to_numpy()
            reason = None if np.array_equal(ids, np.arange(s, e)) else \
                f"holds {ids.size} rows, not the designs {s} ... {e - 1}"
        except Exception as exc:  # noqa: BLE001 - pyarrow raises several kinds for one fault
            reason = f"is not a readable Parquet file: {str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__}"
        if reason is not None:
            warnings.warn(HymacWarning(f"sweep chunk {path} {reason}; it is computed again"),
                          stacklevel=2)
            path.unlink()
            dropped.append(path.name)
    for stray in (out_dir / "chunks").glob("chunk-*.parquet"):
        index = stray.stem.removeprefix("chunk-")
        if not index.isdigit() or int(index) >= len(bounds) or stray != _chunk_path(out_dir, int(index)):
            warnings.warn(HymacWarning(f"sweep chunk {stray} belongs to no chunk of this study; "
                                       "removed"), stacklevel=2)
            stray.unlink()
            dropped.append(stray.name)
    return dropped


_ADDRESS = re.compile(r"^(?:(tcp|tls|ucx|ws|wss)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")
SCHEDULER_TIMEOUT_S = 10.0
"""How long a remote Dask scheduler may take to answer before the sweep gives up [s]."""


def check_scheduler(scheduler: object) -> str:
    """``scheduler`` if it is ``"local"``, ``"synchronous"`` or a Dask address with a port
    (``tcp://host:8786``, ``host:8786``).

    Raises
    ------
    hymac.errors.InputError
        Naming ``--scheduler`` for anything else.
    """
    if scheduler in ("local", "synchronous") or (isinstance(scheduler, str)
                                                 and scheduler.startswith("inproc://")):
        return scheduler                  # inproc: a cluster inside this process
    m = _ADDRESS.match(scheduler) if isinstance(scheduler, str) else None
    if m is None:
        raise InputError("--scheduler", scheduler, "must be 'local', 'synchronous' or an address "
                         "with a port such as tcp://host:8786")
    if not 1 <= int(m.group(3)) <= 65535:
        raise InputError("--scheduler", scheduler, "port must be from 1 to 65535")
    return scheduler


def probe_scheduler(scheduler: str, timeout: float = SCHEDULER_TIMEOUT_S) -> None:
    """Make sure a remote scheduler's address answers (a TCP connection to its host and
    port) before anything is written; ``local``, ``synchronous`` and ``inproc://`` pass.

    Raises
    ------
    hymac.errors.InputError
        Naming ``--scheduler``: the host is unknown, refuses the connection or does not
        answer within ``timeout`` seconds.
    """
    import socket

    m = _ADDRESS.match(scheduler) if isinstance(scheduler, str) else None
    if m is None or m.group(1) not in (None, "tcp", "tls"):
        return                             # local, synchronous, inproc; ucx/ws: Dask's own check
    host, port = m.group(2).strip("[]"), int(m.group(3))
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except socket.gaierror as exc:
        raise InputError("--scheduler", scheduler, f"names a host that cannot be found "
                         f"({exc.strerror or exc})") from None
    except (TimeoutError, socket.timeout):
        raise InputError("--scheduler", scheduler, f"does not answer within {timeout:g} s") from None
    except OSError as exc:
        raise InputError("--scheduler", scheduler, f"cannot be reached "
                         f"({exc.strerror or type(exc).__name__}); is the scheduler running?") from None


def _start_local_cluster(make):
    """Start the local cluster ``make()`` so that a terminal's Ctrl-C — SIGINT to the whole
    process group — reaches no worker, yet interrupts this process at once, during the
    start too.

    SIGINT is ignored while the cluster starts, so the worker processes it spawns inherit
    the ignored disposition (it survives fork and exec) for their whole life and print no
    traceback; SIGINT is also *blocked* in this thread (and so in the threads it starts),
    and on Linux a blocked signal is queued even when ignored, so this thread, waiting for
    the start in 0.1 s ``sigtimedwait`` calls, sees Ctrl-C within 0.1 s, kills the processes
    the start had spawned and raises KeyboardInterrupt.  A signal the kernel hands to
    another thread that does not block it (numpy's BLAS threads, started before) is lost
    — ignored — so now and then a second Ctrl-C is needed.  (Where ``sigtimedwait`` does
    not exist the start simply cannot be interrupted.)
    """
    import threading

    box: dict = {}

    def start():
        try:
            box["cluster"] = make()
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            box["error"] = exc

    if threading.current_thread() is not threading.main_thread() \
            or not hasattr(signal, "sigtimedwait"):
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) \
            if threading.current_thread() is threading.main_thread() else None
        try:
            return make()
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
    before = {p.pid for p in _descendants()}
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        thread = threading.Thread(target=start, name="hymac-cluster-start", daemon=True)
        thread.start()
        while thread.is_alive():
            if signal.sigtimedwait({signal.SIGINT}, 0.1) is not None:
                _kill_workers_started_since(before)
                raise KeyboardInterrupt
    finally:
        signal.signal(signal.SIGINT, previous)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    if "error" in box:
        raise box["error"]
    return box["cluster"]


def _kill_workers_started_since(before: set) -> None:
    """Kill the processes a cut-short cluster start spawned (not in ``before``), except
    multiprocessing's resource tracker, which must outlive them to clean up after them."""
    for proc in _descendants():
        try:
            if proc.pid in before or any("resource_tracker" in a for a in proc.cmdline()):
                continue
            proc.kill()
        except Exception:  # noqa: BLE001 - already gone
            pass


def _descendants() -> list:
    try:
        import psutil
    except ImportError:
        return []
    try:
        return psutil.Process().children(recursive=True)
    except Exception:  # noqa: BLE001
        return []


#: The local scheduler's HTTP server (its health and metrics routes; distributed starts
#: it even without a dashboard) on a free port of the loopback interface: at its default
#: port 8787 a second sweep, or any Dask cluster running, made distributed warn "Port 8787
#: is already in use. Perhaps you already have a cluster running?" on stderr, under -q too.
LOCAL_SCHEDULER_HTTP = {"dashboard": False, "dashboard_address": "127.0.0.1:0"}


def _client(scheduler: str, workers: int):
    from distributed import Client, LocalCluster
    if scheduler == "local":
        cluster = _start_local_cluster(lambda: LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
            scheduler_kwargs=LOCAL_SCHEDULER_HTTP, silence_logs=50))
        # CRITICAL only: a task's failure reaches us through its future; the nannies'
        # shutdown chatter after Ctrl-C (CancelledError tracebacks) is not the user's concern
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout=SCHEDULER_TIMEOUT_S), None
    except (OSError, TimeoutError, ValueError) as exc:
        reason = str(exc).splitlines()[0][:160] if str(exc) else type(exc).__name__
        raise InputError("--scheduler", scheduler, f"cannot be reached within "
                         f"{SCHEDULER_TIMEOUT_S:g} s ({reason})") from None


def run_sweep(study: Study, out_dir: str | Path, *, scheduler: str = "local", workers: int = 2,
              progress: bool = True, fresh: bool = False, figures: bool = True,
              reproduce: str = "") -> SweepResult:
    """Run (or resume) the sweep of ``study`` into ``out_dir`` (module docstring).

    Parameters
    ----------
    study : Study
    out_dir : path
    scheduler : str
        ``"local"``, ``"synchronous"`` or the address of a Dask scheduler.
    workers : int
        Worker processes of the local cluster.
    progress : bool
        Show a progress bar of the chunks (tqdm, on stderr).
    fresh : bool
        Discard chunks of a different study found in ``out_dir``.
    figures : bool
        Draw the summary figures (False: none, and the report says they were skipped).
    reproduce : str
        The command line that reproduces the run (the report's header).
    """
    from tqdm import tqdm

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("workers", workers, "must be a whole number >= 1")
    check_scheduler(scheduler)
    probe_scheduler(scheduler)            # before anything, the manifest included, is written
    out_dir = Path(out_dir)
    X = design_matrix(study)
    n = X.shape[0]
    _manifest(out_dir, study, n, fresh)
    bounds = chunk_bounds(n, study.chunk_size)
    _drop_broken_chunks(out_dir, bounds)
    todo = [k for k in range(len(bounds)) if not _chunk_path(out_dir, k).is_file()]
    skipped = len(bounds) - len(todo)
    if scheduler == "local":
        tqdm.monitor_interval = 0         # no monitor thread: see _start_local_cluster
    bar = tqdm(total=len(bounds), initial=skipped, unit="chunk", desc=study.name,
               disable=not progress, file=sys.stderr)
    t0 = time.perf_counter()
    try:
        if scheduler == "synchronous":
            for k in todo:
                s, e = bounds[k]
                _write_parquet_atomic(_table(run_chunk(study, s, X[s:e])), _chunk_path(out_dir, k))
                bar.update(1)
        else:
            from distributed import as_completed
            client, cluster = _client(scheduler, workers)
            try:
                threads = 1        # Dask parallelises over chunks: one numba thread per task
                futs = {client.submit(run_chunk, study, bounds[k][0], X[bounds[k][0]:bounds[k][1]],
                                      threads, key=f"hymac-{study.fingerprint()}-{k}", pure=False): k
                        for k in todo}
                for fut in as_completed(futs):
                    k = futs[fut]
                    _write_parquet_atomic(_table(fut.result()), _chunk_path(out_dir, k))
                    bar.update(1)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
    finally:
        bar.close()
    seconds = time.perf_counter() - t0
    files = {}
    table = read_results(out_dir, n)
    files["results"] = _write_parquet_atomic(table, out_dir / "results.parquet")
    summary = summarise(study, table, seconds, len(todo), skipped)
    from hymac.studies.sweep_report import write_sweep_report
    files.update(write_sweep_report(study, table, summary, out_dir, reproduce=reproduce,
                                    figures=figures))
    return SweepResult(out_dir, n, len(bounds), len(todo), skipped, seconds, summary, files)


def read_results(out_dir: str | Path, expected: int | None = None):
    """All chunk rows of ``out_dir`` as one pyarrow Table sorted by design id; with
    ``expected`` the ids must be exactly 0 ... expected - 1 (none lost, none twice)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    files = sorted((Path(out_dir) / "chunks").glob("chunk-*.parquet"))
    if not files:
        raise InputError("out", str(out_dir), "holds no finished chunk")
    try:
        table = pa.concat_tables([pq.read_table(f) for f in files])
    except (pa.ArrowInvalid, pa.ArrowTypeError) as exc:
        raise InputError("out", str(out_dir), "holds chunks of different layouts (written by "
                         f"another hymac version?): start afresh (--fresh) ({exc})") from None
    ids = table.column("design").to_numpy()
    order = np.argsort(ids, kind="stable")
    table = table.take(pa.array(order))
    if expected is not None:
        got = table.column("design").to_numpy()
        if got.size != expected or not np.array_equal(got, np.arange(expected)):
            raise InputError("out", str(out_dir), f"holds {got.size} rows for {expected} designs "
                             f"({np.unique(got).size} distinct ids): a chunk is missing or repeated")
    return table


def summarise(study: Study, table, seconds: float, computed: int, skipped: int) -> dict:
    """The content of a sweep's ``summary.json``: counts, routes, the best designs."""
    from hymac.studies.evaluate import figure_names
    cols = {k: table.column(k).to_numpy(zero_copy_only=False) for k in table.column_names}
    feas = cols["feasible"].astype(bool)
    out = {"study": study.name, "kind": study.kind, "motion": study.motion,
           "arrangement": study.arrangement, "config": study.config_source,
           "designs": int(table.num_rows), "feasible": int(feas.sum()),
           "singular": int(cols["singular"].astype(bool).sum()),
           "speed_step": int(cols["speed_step"].astype(bool).sum()),
           "discontinuous": int(cols["discontinuous"].astype(bool).sum()),
           "routes": {r: int(np.sum(cols["route"] == r)) for r in np.unique(cols["route"])},
           "chunks_computed": computed, "chunks_skipped": skipped, "seconds": seconds,
           "fingerprint": study.fingerprint(), "best": {}}
    errors = [e for e in cols["error"] if e]
    if errors:
        out["first_errors"] = sorted(set(errors))[:5]
    for fig in ("servo_peak_power_W", "servo_torque_rms_Nm", "slider_error_max_m"):
        if fig not in figure_names(study) or not feas.any():
            continue
        v = np.where(feas, cols[fig], np.inf)
        i = int(np.argmin(v))
        out["best"][fig] = {"design": int(cols["design"][i]), "value": float(v[i]),
                            "parameters": {f: float(cols[f][i]) for f in study.fields}}
    # how each route's figures were obtained (issue 10, item 6)
    sampled = f"sampled at {study.points} points a cycle" if study.points else "sampled"
    jumps = ("; the servo energies of a design whose crank speed jumps (speed_step) or that "
             "meets a dwell singularity (singular) hymac analyse's: the motion's integrals, "
             "the graded quadrature at a dwell singularity, with the servo's share of a jump's "
             "impulse work (hymac.analysis.analyse.motion_energies)")
    how = {"drive": f"batch drive-train route: extremes {sampled}; integrals by the one "
                    f"rule{jumps}",
           "motion": f"batch motion route: extremes {sampled}; integrals by the one rule{jumps}",
           "scalar": "the inverse analysis of each design, its drive figures as the batch "
                     f"routes': extremes {sampled}; integrals by the one rule{jumps}",
           "simulation": "closed-loop batch simulation: extremes sampled at the outer steps "
                         "of the last cycle; integrals by the one rule",
           "two_input": f"two-input inverse analysis (Lagrange torques), extremes {sampled}; "
                        "feasible: assembles, repeats and meets the transmission-angle and "
                        "servo-leverage margins"}
    out["obtained"] = {r: how.get(r, "") for r in out["routes"]}
    # keyed as every command keys its results (hymac/results/summary.schema.json)
    out["motions"] = {study.motion: {"arrangements": {study.arrangement: {
        "study": study.name, "designs": out["designs"], "feasible": out["feasible"],
        "best": out["best"], "routes": out["routes"], "obtained": out["obtained"]}}}}
    return out
