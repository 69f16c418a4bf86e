"""Run every benchmark in this folder, one after the other (``make bench``)."""

import runpy
import sys
from pathlib import Path

here = Path(__file__).parent
status = 0
for script in sorted(here.glob("bench_*.py")):
    print(f"\n=== {script.name} ===", flush=True)
    sys.argv = [str(script)]
    try:
        runpy.run_path(str(script), run_name="__main__")
    except SystemExit as exc:
        status |= int(exc.code or 0)
sys.exit(status)
