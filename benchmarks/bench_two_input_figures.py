"""Benchmark of the two-input analysis and figures (issue 14, items 6 and 7: the press'
analysis with the motion's exact figures, a design of the design study, the report's
figures and the animation), against the previous code in the same run.

The peer is the same calls of an earlier commit (default ``640dcff``: the exact figures
with the linkage's terms evaluated call by call, the figures drawn by pyplot and
``savefig``, the animation by ``FuncAnimation`` (two full drawings a frame) and
``PillowWriter`` (a palette cut for each frame)), extracted with ``git archive`` into a
temporary folder.  Each side runs in its own process (its numba kernels compiled and
cached at its first call, before the timing), one after the other; times are CPU time
of the timing thread (``time.thread_time``: the machine is shared).

Rows (the bundled seven-link press):

1. ``analyse_two_input``: both motions at 360 points, the motion's extremes, jumps and
   integrals; best of 3 after one warm-up.
2. ``design_row`` of the design study (``seven-link-press-design.toml``'s variables and
   its 60 points a cycle), 6 designs in its bounds; the median.
3. The four PNG figures of a motion (positions, path, inputs, torques), built and saved.
4. The animation of a motion (60 frames, the command's default), drawn and written.

Results are compared too: the summaries of row 1 and the design rows must be equal (the
same JSON text), the PNGs of row 3 the same pixels; the GIF's error against the drawn
frames is the test's (``tests/report/test_two_input_drawing_speed.py``).
Run: ``.venv/bin/python benchmarks/bench_two_input_figures.py [--peer COMMIT]`` (< 60 s).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PEER_COMMIT = "640dcff"

WORKER = r'''
import json, sys, time, statistics
from pathlib import Path
import numpy as np
from hymac.config_two_input import load_two_input
from hymac.analysis.two_input import analyse_two_input
from hymac.io import json_safe
from hymac.studies.two_input_design import design_row

examples, out = Path(sys.argv[1]), Path(sys.argv[2])
press = load_two_input(examples / "seven-link-press.toml")
clock = time.thread_time
res = analyse_two_input(press)                  # warm-up: numba's kernels compiled / loaded
times = []
for _ in range(3):
    t0 = clock(); res = analyse_two_input(press); times.append(clock() - t0)
summary = json.dumps(json_safe(res.summary()), sort_keys=True)
rng = np.random.default_rng(2)
designs = [dict(crank2=float(rng.uniform(0.035, 0.065)), coupler2=float(rng.uniform(0.23, 0.29)),
                crank1_start=float(rng.uniform(0.65, 0.85))) for _ in range(6)]
design_row(press, "dwell_press", designs[0], points=60)
dt, rows = [], []
for d in designs:
    t0 = clock(); rows.append(design_row(press, "dwell_press", d, points=60)); dt.append(clock() - t0)
from hymac.report import two_input_figures as fig
m = res.motions["dwell_press"]
fig.save(fig.input_motions(m), out / "warm")    # matplotlib's fonts loaded once
t0 = clock()
for kind, f in (("positions", fig.mechanism_positions), ("path", fig.output_path),
                ("inputs", fig.input_motions), ("torques", fig.torques_and_powers)):
    fig.save(f(m), out / f"dwell_press-{kind}")
t_fig = clock() - t0
t0 = clock()
fig.animation(m, out / "dwell_press-animation.gif", frames=60)
t_anim = clock() - t0
print(json.dumps({"analysis": min(times), "design": statistics.median(dt),
                  "figures": t_fig, "animation": t_anim, "summary": summary,
                  "rows": json.dumps(json_safe(rows), sort_keys=True)}))
'''


def extract_peer(commit: str, dest: Path) -> Path | None:
    """``src/`` of ``commit`` extracted into ``dest`` (None when not a git checkout or the
    commit is unknown)."""
    import io
    import tarfile
    try:
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", commit, "src"],
                             capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        t.extractall(dest, filter="data")
    return dest / "src"


def run(src: Path, out: Path) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-c", WORKER, str(ROOT / "examples"), str(out)],
                          env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"worker with {src} failed: {proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def same_pixels(a: Path, b: Path) -> bool:
    import numpy as np
    from PIL import Image
    with Image.open(a) as x, Image.open(b) as y:
        return np.array_equal(np.asarray(x.convert("RGBA")), np.asarray(y.convert("RGBA")))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--peer", default=PEER_COMMIT, help="commit of the previous code")
    args = p.parse_args()
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} (1, 5 min)")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        peer = extract_peer(args.peer, tmp / "peer")
        new = run(ROOT / "src", tmp / "new")
        old = run(peer, tmp / "old") if peer is not None else None
        if old is None:
            print(f"(no peer: {args.peer} cannot be extracted; this code alone)")
        print(f"{'row':<44} {'hymac [s]':>10} {'peer [s]':>10} {'peer / hymac':>13}")
        for key, label in (("analysis", "analyse_two_input, press, 2 motions, 360 pts"),
                           ("design", "design_row, press, 60 pts (median of 6)"),
                           ("figures", "4 PNG figures of a motion"),
                           ("animation", "animation GIF, 60 frames")):
            o = old[key] if old else float("nan")
            print(f"{label:<44} {new[key]:>10.3f} {o:>10.3f} {o / new[key]:>12.2f}x")
        if old:
            print("summary.json equal:", new["summary"] == old["summary"],
                  "| design rows equal:", new["rows"] == old["rows"],
                  "| PNGs the same pixels:",
                  all(same_pixels(tmp / "new" / f"dwell_press-{k}.png",
                                  tmp / "old" / f"dwell_press-{k}.png")
                      for k in ("positions", "path", "inputs", "torques")))
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} (1, 5 min)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
