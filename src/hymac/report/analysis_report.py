"""Write everything ``hymac analyse`` produces into a results folder.

Order matters for a run that fails half way: ``summary.json`` and the CSVs first (the
numbers), then the figures, then ``report.html`` — each file written atomically, so what was
finished is kept and nothing is left truncated.

Figures are rendered by a pool of worker processes (one per core) because matplotlib spends
most of the run there.  ``hymac analyse`` forks the pool before it analyses
(:func:`start_figure_pool`), so that the workers import matplotlib (once:
:mod:`hymac.report.figure_pool`) while the parent computes; the result reaches them
pickled in a file, and this process never imports matplotlib.  A figure whose PNG from
the previous run into the same folder was drawn from exactly the same data, code and
settings is kept, not drawn again (:mod:`hymac.report.figure_cache`).  Without such a pool one is forked
here, after matplotlib is imported (the workers inherit it and the result).  The costliest
figures are handed out first (so that no worker is left with a long one at the end), and
the parent writes the data files while the workers draw.  Each figure is drawn once per
file written: PNG by default, SVG too on request (``formats``).  matplotlib is imported
only when figures are written (``--no-figures`` does without it).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Callable

from hymac.errors import HymacError
from hymac.io import output_file, write_csv, write_json
from hymac.report.data import motion_table
from hymac.report.figure_pool import die_with_parent

__all__ = ["write_analysis", "figure_jobs", "start_figure_pool"]

_RESULT = None     # the AnalysisResult seen by forked workers
#: Figures that mark the exact extremes on their sampled curves.
_MARKED = ("crank_motion", "servo_requirements")
#: Drawing cost of the first figure of each kind (CPU [ms] of one worker, PNG written,
#: measured on the thesis rig, 2026-12-17 16:02 UTC at load 4; only the ratios matter):
#: the pool starts the costliest kinds first.
_COST = {"comparison": 550, "servo_requirements": 330, "crank_motion": 315,
         "designed_motion": 305, "step_study": 270, "crank_torque": 260,
         "torques_and_powers": 250, "torque_speed": 160, "separate_inputs": 150}
#: The cost of each further figure of a kind, drawn into the first's (the same runs:
#: 0.5-0.6 of the first's).
_AGAIN = 0.57


def figure_jobs(result) -> list[tuple]:
    """``(motion, stem, caption, function name, keyword arguments)`` of every figure."""
    from hymac.report.conventions import MOTION_TITLES

    servo = result.rig.servo_motor
    jobs = []
    for name, m in result.motions.items():
        title = MOTION_TITLES.get(name, name)
        jobs += [
            (name, f"{name}-motion", f"Designed slider motion {title} (cf. thesis figs. 2.3/2.5/2.7)", "designed_motion", {}),
            (name, f"{name}-crank", f"Crank motion {title} (cf. figs. 3.2-3.4)", "crank_motion", {}),
            (name, f"{name}-crank-torque", f"Crank torque {title} (cf. figs. 3.6-3.8)", "crank_torque", {}),
        ]
        if "hybrid" in m.arrangements:
            jobs += [
                (name, f"{name}-inputs", f"Separate crank inputs {title} (cf. figs. 3.9-3.11)", "separate_inputs", {}),
                (name, f"{name}-power-flow", f"Torques and power flow, hybrid, {title} (cf. figs. 6.2-6.7)", "torques_and_powers", {}),
            ]
        main = [a for a in ("programmable", "hybrid") if a in m.arrangements]
        if main:
            jobs += [
                (name, f"{name}-servo", f"Servo requirements {title}, programmable vs hybrid (cf. figs. 7.9, 7.11, 7.12)",
                 "servo_requirements", {"arrangements": main}),
                (name, f"{name}-torque-speed", f"Servo torque-speed, four quadrants, {title} (cf. figs. 7.8, 7.10)",
                 "torque_speed", {"arrangements": main, "rated_torque": servo.rated_torque,
                                  "rated_speed": servo.rated_speed}),
            ]
        if "reversed" in m.arrangements:
            every = [a for a in ("programmable", "hybrid", "reversed") if a in m.arrangements]
            jobs += [
                (name, f"{name}-servo-reversed", f"Servo requirements {title} with the reversed arrangement (thesis 9.2(iii))",
                 "servo_requirements", {"arrangements": every}),
                (name, f"{name}-torque-speed-reversed", f"Servo torque-speed {title} with the reversed arrangement",
                 "torque_speed", {"arrangements": every, "rated_torque": servo.rated_torque,
                                  "rated_speed": servo.rated_speed}),
            ]
        if m.step_study:
            jobs.append((name, f"{name}-step-study", f"Peaks against the sampling step, {title}", "step_study", {}))
        how = (f" — curves sampled at {len(m.t)} points a cycle; circles mark the exact extremes "
               "(one-sided limits at knots, refined interior extrema)")
        jobs = [(j[0], j[1], j[2] + (how if j[0] == name and j[3] in _MARKED else
                                     f" — sampled at {len(m.t)} points a cycle"
                                     if j[0] == name and j[3] != "step_study" else
                                     " — each peak sampled at its step" if j[0] == name else ""),
                 j[3], j[4]) for j in jobs]
    if any(r.servo is not None for m in result.motions.values() for r in m.arrangements.values()):
        jobs.append(("_all", "comparison", "Servo requirements of every motion and arrangement "
                     "— peaks: the motions' extremes (exact, or sampled where a dwell "
                     "singularity makes them unbounded, as the title says); RMS torque sampled",
                     "comparison", {}))
    return jobs


def _import_figures() -> None:
    """What a figure worker does first, while the parent analyses: import matplotlib and
    the figure module."""
    from hymac.report import figures  # noqa: F401


def start_figure_pool(workers: int | None = None):
    """Fork the figure workers now, before the analysis, so that matplotlib is imported
    (once, by the first worker, which forks the others: :mod:`hymac.report.figure_pool`)
    while the parent computes; pass the pool to :func:`write_analysis`, which hands the
    workers the result through a file.  The caller shuts the pool down (``with pool:``).

    Returns
    -------
    hymac.report.figure_pool.FigurePool or None
        None when only one process would draw (``workers`` = 1, one core) or processes
        cannot be forked: :func:`write_analysis` then draws as it would without a pool.
    """
    workers = workers or os.cpu_count() or 1
    if workers < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return None
    from hymac.report.figure_pool import FigurePool
    return FigurePool(workers, _import_figures)


_LOADED: dict = {}     # a worker's results read from their files, by path


def _subject(source: str | None, motion: str):
    result = _RESULT
    if source is not None:
        if source not in _LOADED:
            import pickle
            _LOADED.clear()
            _LOADED[source] = pickle.loads(Path(source).read_bytes())
        result = _LOADED[source]
    return result if motion == "_all" else result.motions[motion]


def _kind(job) -> str:
    """What figures share one drawn figure (:func:`_render_group`): those of one figure
    function (whatever its keyword arguments: the servo figures of two arrangements and
    of three share their axes too)."""
    return job[3]


def _groups(jobs) -> list[list[int]]:
    """Indices of ``jobs`` by kind (:func:`_kind`), each kind in the order of ``jobs``; the
    kinds in decreasing cost (:data:`_COST`, the first figure of a kind counted whole, the
    others as drawing into it costs, :data:`_AGAIN` of it), so that no worker is left with
    a long one at the end."""
    by_kind: dict = {}
    for i, job in enumerate(jobs):
        by_kind.setdefault(_kind(job), []).append(i)
    groups = list(by_kind.values())
    cost = [_COST.get(jobs[g[0]][3], 200) * (1 + _AGAIN * (len(g) - 1)) for g in groups]
    return [groups[k] for k in sorted(range(len(groups)), key=lambda k: -cost[k])]


def _render_group(jobs, out_dir: str, formats=("png",), source: str | None = None, reuse=()
                  ) -> list[tuple[str, str, str, list[str], bool]]:
    """Draw figure jobs of one kind (:func:`_kind`; one for each motion) into ``out_dir``,
    into one figure: built for the first, emptied and drawn again for the next
    (:func:`hymac.pages.figures.reset_figure`: the axes, ticks and measured texts are
    kept; the pixels are a new figure's).  The answers of :func:`_render`, in order."""
    shells: dict = {}
    try:
        return [_render(job, out_dir, formats, source, reuse, shells) for job in jobs]
    finally:
        if shells:
            from hymac.report import figures as F
            for fig in shells.values():
                F.release(fig)


def _render(job, out_dir: str, formats=("png",), source: str | None = None, reuse=(),
            shells: dict | None = None) -> tuple[str, str, str, list[str], bool]:
    """Draw one figure job into ``out_dir``.  ``reuse``: folders of earlier runs' figures;
    a PNG there drawn from this job's key (:mod:`hymac.report.figure_cache`) is kept
    (linked, or copied, into ``out_dir``) instead of drawn again, when PNG alone is wanted.
    ``shells``: figures drawn before, by kind (:func:`_kind`); the job draws into its
    kind's, if any, and leaves its figure there (open) instead of closing it.
    Returns ``(motion, stem, caption, paths, reused)``."""
    from hymac.report import figures as F
    from hymac.report.figure_cache import reusable

    motion, stem, caption, fn, kwargs = job
    subject = _subject(source, motion)
    key = F.figure_key(fn, subject, kwargs)
    png = Path(out_dir, f"{stem}.png")
    for folder in (reuse if tuple(formats) == ("png",) and key is not None else ()):
        earlier = Path(folder, f"{stem}.png")
        if reusable(earlier, key):
            if earlier.resolve() != png.resolve():
                _place(earlier, png)
            return motion, stem, caption, [str(png)], True
    if shells is None:
        fig = getattr(F, fn)(subject, **kwargs)
    else:
        fig = getattr(F, fn)(subject, fig=shells.pop(_kind(job), None), **kwargs)
        shells[_kind(job)] = fig
    paths = F.save(fig, Path(out_dir), stem, formats, key=key, close=shells is None)
    return motion, stem, caption, [str(p) for p in paths], False


def _place(earlier: Path, png: Path) -> None:
    """``earlier`` as ``png``, whole or not at all: a hard link (the same bytes, no copy),
    or a copy where the file system has none; moved into place by a rename."""
    import shutil
    png.parent.mkdir(parents=True, exist_ok=True)
    tmp = png.with_name(f".{png.name}.{os.getpid()}.tmp")
    tmp.unlink(missing_ok=True)
    try:
        os.link(earlier, tmp)
    except OSError:
        shutil.copyfile(earlier, tmp)
    os.replace(tmp, png)


def _earlier_figures(out: Path, reuse: bool) -> tuple[str, ...]:
    """Where the figures of an earlier run into ``out`` are: ``out/figures``, and, when
    ``out`` is the staging folder of a command (:func:`hymac.io.staged_outputs`), the
    output folder's ``figures`` beside it."""
    if not reuse:
        return ()
    from hymac.io import STAGING_PREFIX
    folders = [out / "figures"]
    if out.name.startswith(STAGING_PREFIX):
        folders.insert(0, out.parent / "figures")
    return tuple(str(f) for f in folders)


#: The templates a report page and the index are rendered from (prepared in advance).
_PAGE_TEMPLATES = ("report.html.j2", "base.html.j2", "blocks.html.j2", "style.css",
                   "index.html.j2")


def _data_then_page(write_data: Callable[[], None], write_page: Callable[[], Path],
                    page: Path, timeout: float = 60.0) -> Path:
    """``write_data()``, then ``write_page()`` (which writes ``page``), the page's templates
    prepared meanwhile (jinja2's import and the templates' compilation, ~0.2 s) by a
    forked child that then writes the page once the data are written (the page links only
    the data files that exist).  Where nothing can be forked, or the child fails or takes
    longer than ``timeout`` [s], the page is written here (its error, if any, raised here).
    """
    if "fork" not in multiprocessing.get_all_start_methods():
        write_data()
        return write_page()
    import time

    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:                                        # the child: never returns
        status = 1
        try:
            os.close(w)
            import hymac.pages.index  # noqa: F401 - the modules the page is written with
            import hymac.report.analysis_page  # noqa: F401
            from hymac.pages.templating import environment
            env = environment()
            for name in _PAGE_TEMPLATES:
                env.get_template(name)
            if os.read(r, 1) == b"1":
                write_page()
                status = 0
        except BaseException:
            status = 1
        finally:
            os._exit(status)
    os.close(r)
    go = False
    try:
        write_data()
        os.write(w, b"1")
        go = True
    finally:
        os.close(w)                 # without the go the child ends, writing nothing
        end = time.monotonic() + timeout
        while True:
            done, st = os.waitpid(pid, os.WNOHANG)
            if done:
                ok = os.waitstatus_to_exitcode(st) == 0
                break
            if time.monotonic() > end:
                os.kill(pid, 9)
                os.waitpid(pid, 0)
                ok = False
                break
            time.sleep(0.002)
    return page if go and ok and page.is_file() else write_page()


def _prepare_page() -> None:
    """Import what the page is written with and compile its templates (~0.2 s) now, while
    the figure workers are still importing matplotlib (a core is idle then), so that the
    page written after the last figure costs only its rendering."""
    import hymac.pages.index  # noqa: F401
    import hymac.report.analysis_page  # noqa: F401
    from hymac.pages.templating import environment
    env = environment()
    for name in _PAGE_TEMPLATES:
        env.get_template(name)


def _gather(futures: dict, n: int) -> list:
    """The workers' answers in job order; a worker that died is a named error (the data
    files were written before the figures are waited for)."""
    try:
        return [futures[i].result() for i in range(n)]
    except BrokenProcessPool:
        raise HymacError(
            "a figure worker process died while rendering the figures (killed, e.g. by "
            "the out-of-memory killer); summary.json and the CSVs were written; rerun, or "
            "use --no-figures") from None


def write_analysis(result, out: Path, command: str = "hymac analyse",
                   progress: Callable[[str], None] | None = None,
                   figures: bool = True, workers: int | None = None,
                   formats=("png",), pool=None, reuse_figures: bool = True) -> dict:
    """Write data, figures and the HTML report of an :class:`AnalysisResult`.

    Parameters
    ----------
    workers : int or None
        Processes rendering figures; None = one per core, 1 = in this process.
    formats : sequence of {"png", "svg"}
        Files written for each figure (default PNG alone; the report embeds the PNG).
    pool : hymac.report.figure_pool.FigurePool or None
        Workers started earlier by :func:`start_figure_pool` (``workers`` is then not
        used); the result reaches them pickled in a hidden file of ``out``, removed after.
        Once the figures are drawn the pool is closed (its workers end meanwhile; the
        caller's ``shutdown`` waits for them).
    reuse_figures : bool
        Keep a PNG of an earlier run into ``out`` (``out/figures``, or the output folder's
        when ``out`` is a command's staging folder) that was drawn from exactly what would
        be drawn now (the same data, drawing code, library versions and matplotlib
        settings; :mod:`hymac.report.figure_cache`) instead of drawing it again; False
        draws every figure.  Only when PNG alone is written.

    Returns
    -------
    dict
        ``{"summary": path, "csv": [paths], "figures": [paths], "report": path}`` (with
        ``figures`` False the report is written without figures, saying so).
    """
    global _RESULT
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda s: None)
    written = {"summary": None, "csv": [], "figures": [], "report": None}

    def write_data():
        written["summary"] = write_json(out / "summary.json", result.summary())
        counts = result.rig.controller.servo_encoder_counts_per_rev
        for name, m in result.motions.items():
            written["csv"].append(write_csv(output_file(out, f"{name}.csv"), motion_table(m, counts)))

    if not figures:                     # the page still, with a note; no matplotlib
        def write_page():
            from hymac.report.analysis_page import render_report
            return render_report(result, {}, out, command, figures_skipped=True)
        say("report.html (figures skipped)")
        written["report"] = _data_then_page(write_data, write_page, out / "report.html")
        return written
    from hymac.report.conventions import FIGURE_FORMATS

    formats = tuple(formats)
    if not formats or any(f not in FIGURE_FORMATS for f in formats):
        raise ValueError(f"figure formats {list(formats)!r}: each must be one of {FIGURE_FORMATS}")
    jobs = figure_jobs(result)
    earlier = _earlier_figures(out, reuse_figures)
    groups = _groups(jobs)
    fig_dir = str(out / "figures")
    if pool is not None:
        workers = pool._max_workers
    else:
        workers = workers or min(len(jobs), os.cpu_count() or 1)
        if workers > 1 and "fork" not in multiprocessing.get_all_start_methods():
            workers = 1
    say(f"rendering {len(jobs)} figures ({workers} process{'es' if workers > 1 else ''})")
    # the page's document, built while the workers draw, from the paths they will write
    expected: dict = {}
    for motion, stem, caption, _, _ in jobs:
        expected.setdefault(motion, []).append((Path(fig_dir, f"{stem}.png"), caption))
    prepared: dict = {}

    def meanwhile():
        write_data()
        _prepare_page()
        from hymac.report.analysis_page import analysis_report as document
        prepared[True] = document(result, expected, command)

    if pool is not None:
        import pickle
        source = out / f".figures-input-{os.getpid()}.pickle"
        source.write_bytes(pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL))
        try:
            answers = pool.run([(_render_group, ([jobs[i] for i in g], fig_dir, formats,
                                                 str(source), earlier)) for g in groups],
                               meanwhile=meanwhile)
        finally:
            source.unlink(missing_ok=True)
        pool.close()        # the workers end while the page is written
        done = [None] * len(jobs)
        for g, answer in zip(groups, answers):
            for i, a in zip(g, answer):
                done[i] = a
    elif workers > 1:
        from hymac.report import figures  # noqa: F401 - imported once, before the fork
        _RESULT = result
        try:
            with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                     initializer=die_with_parent,
                                     initargs=(os.getpid(),)) as own:
                futures = {k: own.submit(_render_group, [jobs[i] for i in g], fig_dir,
                                         formats, None, earlier) for k, g in enumerate(groups)}
                write_data()                   # while the workers draw
                done = [None] * len(jobs)
                for g, answer in zip(groups, _gather(futures, len(groups))):
                    for i, a in zip(g, answer):
                        done[i] = a
        finally:
            _RESULT = None
    else:
        write_data()
        _RESULT = result
        try:
            done = [None] * len(jobs)
            for g in groups:
                for i, a in zip(g, _render_group([jobs[i] for i in g], fig_dir, formats,
                                                 None, earlier)):
                    done[i] = a
        finally:
            _RESULT = None
    if "svg" not in formats:            # an SVG of an earlier run would look current
        for _, stem, _, _, _ in done:
            Path(fig_dir, f"{stem}.svg").unlink(missing_ok=True)
    kept = sum(d[4] for d in done)
    if kept:
        say(f"{kept} of {len(done)} figures unchanged since the last run into this folder: kept")
    fig_paths: dict = {}
    for motion, stem, caption, paths, _ in done:
        written["figures"] += [Path(p) for p in paths]
        fig_paths.setdefault(motion, []).append((Path(paths[0]), caption))
    say("report.html")
    if prepared and fig_paths == expected:
        from hymac.pages.render import write_report
        written["report"] = write_report(prepared[True], out)
    else:
        from hymac.report.analysis_page import render_report
        written["report"] = render_report(result, fig_paths, out, command)
    return written
