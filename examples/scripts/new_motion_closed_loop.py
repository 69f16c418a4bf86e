"""A new motion on the thesis rig, from the designed knots to the closed-loop run.

Run it as ``python new_motion_closed_loop.py [OUT]`` (``hymac examples`` copies it): a
feed motion (constant 0.6 m/s through the middle of the stroke, 400 ms cycle) is added to
the bundled thesis rig with the R-R motion's drive gains, analysed (the servo it needs in
the hybrid arrangement), then simulated for two cycles with the thesis' electromechanical
model (chapter 4) from rest; the run's time histories are written as
``OUT/feed-simulation.csv`` (default ``hymac-out/new-motion``) and the figures a designer
checks first are printed.  Needs the ``dataframe`` extra (pandas).
"""

from __future__ import annotations

import sys
from pathlib import Path

import hymac

FEED = [[0, 0, 0, 20], [0.07, "40 mm", "0.6 m/s", 0], [0.14, "80 mm", "0.6 m/s", 0],
        [0.25, "120 mm", 0, -20], ["400 ms", 0, 0, 20]]


def main(out: str | Path = "hymac-out/new-motion") -> int:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rig = hymac.load_rig()
    rr = rig.gains["rr"]
    # the constant-speed motor's voltage scaled to the slower cycle (speed ~ voltage)
    gains = {"Kg1": rr.Kg1 * 0.3 / 0.4, "Kg2": rr.Kg2, "Kv2": rr.Kv2}
    rig = rig.with_motion("feed", knots=FEED, gains=gains)
    analysis = hymac.analyse(rig, "feed", arrangements="programmable,hybrid")
    servo = analysis.motions["feed"].arrangements["hybrid"].servo.figures()
    print(f"designed, hybrid servo: peak torque {abs(servo.torque.peak.value):.2f} N m, "
          f"RMS {servo.torque_rms:.2f} N m, peak speed {abs(servo.speed.peak.value):.1f} rad/s "
          f"({servo.torque.obtained} extremes)")
    run = hymac.simulate(rig, "feed", cycles=2)
    s = run.summary()
    print(f"simulated (last of 2 cycles from rest): slider error at most "
          f"{s['slider_error_m']['max'] * 1e3:.3f} mm, servo following error at most "
          f"{s['following_error_rad']['max'] * 1e3:.2f} mrad")
    hymac.to_dataframe(run).to_csv(out / "feed-simulation.csv")
    print(f"wrote {out / 'feed-simulation.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
