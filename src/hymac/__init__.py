"""hymac — design, simulate, control and size hybrid machines.

A hybrid machine adds the motions of a constant-speed motor and a small servo-motor in a
differential gear to drive a linkage (a slider-crank on the thesis rig).  See the README
and ``docs/architecture.md`` for the layout: physics functions -> parameter objects ->
orchestrators -> CLI / reports.
"""

__version__ = "0.1.0"
