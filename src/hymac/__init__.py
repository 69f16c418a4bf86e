"""hymac — design, simulate, control and size hybrid machines.

A hybrid machine adds the motions of a constant-speed motor and a small servo-motor in a
differential gear to drive a linkage (a slider-crank on the thesis rig).

The front door (:mod:`hymac.api`)::

    import hymac
    rig = hymac.load_rig()               # the bundled thesis rig, or load_rig("my.toml")
    result = hymac.analyse(rig, "rr")    # servo requirements in every arrangement
    hymac.to_dataframe(result, "comparison")

``load_rig``, ``with_motion`` (or ``Rig.with_motion``), ``analyse``, ``simulate``, ``size``
and ``to_dataframe`` are listed by ``dir(hymac)``; ``Rig``, ``MotionSpec``, ``Gains``,
``InputError`` and ``HymacError`` too.  They are imported on first use, so ``import hymac``
and ``hymac --help`` stay light.

Documentation: the API reference and the tutorial "does a hybrid pay off for my
motion?" are built from ``docs/`` of the source repository (``docs/index.rst``,
``docs/tutorial.rst``, ``docs/architecture.md``); the command line is described by
``hymac --help`` and ``hymac <command> --help``; ``hymac examples`` copies the example
rigs and study files.
"""

__version__ = "0.1.0"

from hymac._lazy import lazy_exports as _lazy_exports

#: Public name -> module that defines it (imported on first access).
_LAZY = {
    "load_rig": "hymac.api", "with_motion": "hymac.api", "analyse": "hymac.api",
    "simulate": "hymac.api", "size": "hymac.api", "to_dataframe": "hymac.api",
    "load_machine": "hymac.api", "analyse_machine": "hymac.api",
    "simulate_machine": "hymac.api",
    "Rig": "hymac.rig", "MotionSpec": "hymac.rig", "Gains": "hymac.rig",
    "ProcessLoad": "hymac.rig",
    "HymacError": "hymac.errors", "InputError": "hymac.errors",
}

__all__ = ["__version__", *_LAZY]


__getattr__, __dir__ = _lazy_exports(__name__, _LAZY)
