"""Benchmark of the front door (issue "One front door", item 2): whole-process times of

1. ``hymac --help`` and 2. ``hymac --version`` (target <= 0.2 s each),
3. ``hymac analyse --no-figures`` on the bundled thesis rig (target <= 1 s),
4. ``hymac analyse``, the full report with every figure (target <= 3 s, numba's cache warm),
   timed twice: *cold*, each run into a new folder (every figure drawn), and *warm*, each
   run into the folder of the run before with the same data (the figures' PNGs, stamped
   with the key of what they were drawn from, are kept: ``hymac.report.figure_cache``),

each against today's route in the same run: the same commands of the session-start commit
(default ``5321a66``: figures as PNG, each drawn once, layout by ``tight_layout``, a worker
pool importing matplotlib in each worker; no figure kept across runs, so its cold and warm
runs are alike), extracted from this repository with ``git archive`` into a temporary
folder and run from there.  The two are run in turn,
A B A B ..., so that both see the same machine load; ratios are taken pair by pair.  Figures
are ranges over runs (min, median, max): the machine is shared.  CPU is user + system time
of the process and its worker processes.  Both routes run with their modules' bytecode
cached, as an installed package does (``PYTHONDONTWRITEBYTECODE`` is unset for them).

``--svg`` adds the full report with SVG copies (``hymac analyse --svg``: the files the
former route wrote) against the same peer.

Run: ``.venv/bin/python benchmarks/bench_front_door.py`` (< 60 s on a quiet 2-core machine;
``--runs``/``--report-runs`` set the pairs timed).
"""

from __future__ import annotations

import argparse
import io
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from _timing import paired_process_times, process_time, spread

ROOT = Path(__file__).resolve().parents[1]
PEER_COMMIT = "5321a66"


def extract_peer(commit: str, dest: Path) -> Path | None:
    """``src/`` of ``commit`` extracted into ``dest`` (None when this is no git checkout or
    the commit is unknown)."""
    try:
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", commit, "src"],
                             capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        t.extractall(dest, filter="data")
    return dest / "src"


def runner(src: Path, out: Path):
    """``run(*args)``: a callable timing ``python -m hymac *args`` with ``src`` first on the
    path (``{out}`` in an argument is replaced by ``out``, ``{fresh}`` by a new folder in
    ``out`` at each call)."""
    env = dict(os.environ, PYTHONPATH=str(src))
    # as an installed package runs: modules compiled once to bytecode (__pycache__), not
    # from source at each start (a shell may set PYTHONDONTWRITEBYTECODE)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    check = subprocess.run([sys.executable, "-c", "import hymac; print(hymac.__file__)"],
                           env=env, capture_output=True, text=True, check=True).stdout.strip()
    if not Path(check).resolve().is_relative_to(src.resolve()):
        raise RuntimeError(f"hymac from {check}, not from {src}")

    calls = [0]

    def run(*args):
        def once():
            calls[0] += 1
            fresh = out / f"fresh-{calls[0]}"
            argv = [sys.executable, "-m", "hymac",
                    *(a.replace("{out}", str(out)).replace("{fresh}", str(fresh)) for a in args)]
            return process_time(argv, env=env)
        return once
    return run


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=5, help="pairs timed of the short commands")
    p.add_argument("--report-runs", type=int, default=2, help="pairs timed of the full report "
                   "(cold and warm each)")
    p.add_argument("--peer", default=PEER_COMMIT, help="commit of today's route")
    p.add_argument("--svg", action="store_true", help="also time the report with SVG copies")
    p.add_argument("--cases", default="help,version,no-figures,cold,warm",
                   help="which commands to time, comma-separated, of help, version, "
                   "no-figures, cold, warm (default all; --svg adds svg)")
    args = p.parse_args(argv)
    keys = ("help", "version", "no-figures", "cold", "warm")
    wanted = {c.strip() for c in args.cases.split(",") if c.strip()}
    if not wanted or wanted - set(keys):
        p.error(f"--cases: each of {', '.join(keys)}, not {', '.join(sorted(wanted - set(keys)))}")
    if not (1 <= args.runs <= 50 and 1 <= args.report_runs <= 20):
        p.error("--runs must lie in [1, 50], --report-runs in [1, 20]")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        peer_src = extract_peer(args.peer, tmp / "peer")
        new = runner(ROOT / "src", tmp / "new")
        old = runner(peer_src, tmp / "old") if peer_src is not None else None
        if old is None:
            print(f"(no peer: {args.peer} cannot be extracted from {ROOT}; hymac alone)")
        cases = [("hymac --help", ("--help",), args.runs, 1, 0.2),
                 ("hymac --version", ("--version",), args.runs, 1, 0.2),
                 ("hymac analyse --no-figures", ("analyse", "--no-figures", "-q", "--out", "{out}"),
                  args.runs, 1, 1.0),
                 ("hymac analyse, cold (new folder)", ("analyse", "-q", "--out", "{fresh}"),
                  # a pair unrecorded first when nothing ran before (numba's cache of each)
                  args.report_runs, 0 if "no-figures" in wanted else 1, 3.0),
                 ("hymac analyse, warm (same folder)", ("analyse", "-q", "--out", "{out}"),
                  args.report_runs, 1, 3.0)]
        cases = [c for k, c in zip(keys, cases) if k in wanted]
        if args.svg:
            cases.append(("hymac analyse --svg (PNG + SVG)",
                          ("analyse", "--svg", "-q", "--out", "{fresh}"), args.report_runs, 0, None))
        print(f"{'command':34} {'wall [s] min / median / max':>28} {'cpu [s]':>8} "
              f"{'peer wall [s]':>14} {'peer cpu':>9} {'ratio (pairs)':>16} {'target':>7}")
        ok = True
        for label, cmd, runs, warmup, target in cases:
            peer_cmd = ("analyse", "-q", "--out", "{fresh}") if "--svg" in cmd else cmd
            r = paired_process_times(new(*cmd), old(*peer_cmd) if old else None, runs, warmup)
            lo, med, hi = spread(r["a_wall"])
            line = (f"{label:34} {lo:8.3f} / {med:6.3f} / {hi:6.3f}    "
                    f"{spread(r['a_cpu'])[1]:8.3f}")
            if old is not None:
                rlo, _, rhi = spread(r["ratio_wall"])
                line += (f" {spread(r['b_wall'])[1]:14.3f} {spread(r['b_cpu'])[1]:9.3f} "
                         f"{rlo:7.2f}-{rhi:.2f}x")
            else:
                line += f" {'-':>14} {'-':>9} {'-':>16}"
            hit = target is None or med <= target
            ok &= hit
            line += f" {('<= %g s' % target) if target else '-':>7}" + ("" if hit else "  ABOVE TARGET")
            print(line, flush=True)
            if old is not None and runs > 1:
                print(f"{'':34} pairs (wall, s): " + ", ".join(
                    f"{x:.2f}/{y:.2f}" for x, y in zip(r["a_wall"], r["b_wall"])), flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
