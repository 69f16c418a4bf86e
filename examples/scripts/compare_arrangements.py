"""Does a hybrid pay off for the thesis' motions?  The servo each arrangement needs, side
by side (thesis 7.4), as a script.

Run it as ``python compare_arrangements.py [OUT]`` (``hymac examples`` copies it): it
analyses the bundled thesis rig's three motions in every arrangement, writes the
comparison table as ``OUT/comparison.csv`` (default ``hymac-out/compare-arrangements``)
and prints, for each motion, the servo's peak power in the hybrid arrangement against
the same servo driving the crank alone (the programmable machine).  Needs the
``dataframe`` extra (pandas).
"""

from __future__ import annotations

import sys
from pathlib import Path

import hymac


def main(out: str | Path = "hymac-out/compare-arrangements") -> int:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result = hymac.analyse(hymac.load_rig())              # R-R, R-D-R, R-R-D; exact peaks
    table = hymac.to_dataframe(result, "comparison")      # (motion, arrangement) rows
    table.to_csv(out / "comparison.csv")
    print(f"{'motion':8s} {'programmable W':>15s} {'hybrid W':>10s} {'ratio':>7s}  verdict")
    for motion in result.motions:
        rows = table.loc[motion]
        alone = rows.loc["programmable", "peak_power_W"]
        hybrid = rows.loc["hybrid", "peak_power_W"]
        ratio = hybrid / alone
        verdict = (f"the hybrid's servo is {1 / ratio:.1f}x smaller" if ratio < 1.0
                   else f"no gain: the programmable servo alone is {ratio:.1f}x smaller")
        print(f"{motion:8s} {alone:15.1f} {hybrid:10.1f} {ratio:7.3f}  {verdict}")
    print(f"wrote {out / 'comparison.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
