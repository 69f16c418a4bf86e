"""Orchestrator of ``hymac export-cam``: for a motion and a vendor format, the exact cam
motion (:mod:`~hymac.export.cam.motion`), the table meeting the tolerances within the
format's point limit (:mod:`~hymac.export.cam.table`) and the vendor's files
(:mod:`~hymac.export.cam.formats`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hymac.rig import Rig
from hymac.errors import InputError
from hymac.io import output_file
from hymac.export.cam.registry import resolve
from hymac.export.cam.motion import cam_motion
from hymac.export.cam.table import CamTable, build_table

__all__ = ["CamExport", "export_cam", "default_tolerance"]

#: Default position tolerances: half a servo encoder count, or 0.01 mm of the slider.
DEFAULT_TOLERANCE = {"servo": 0.5, "slider": 0.01}
#: Default slope tolerance: 1 % of the peak slope (of the peak slave speed).
DEFAULT_VELOCITY_SHARE = 0.01


def default_tolerance(slave: str) -> float:
    """Position tolerance used when none is given. [counts] or [mm]

    Parameters
    ----------
    slave : {"servo", "slider"}
        The slave.
    """
    return DEFAULT_TOLERANCE[slave]


@dataclass(frozen=True, eq=False)
class CamExport:
    """One written cam table.

    Attributes
    ----------
    format : str
    table : CamTable
    files : list of Path
    """

    format: str
    table: CamTable
    files: list

    def summary(self, out: Path) -> dict:
        """JSON-ready figures, file paths relative to ``out``.

        Parameters
        ----------
        out : Path
            The ``--out`` folder the paths are made relative to.
        """
        t, cm = self.table, self.table.motion
        return {"files": [str(Path(f).resolve().relative_to(Path(out).resolve())) for f in self.files],
                "points": t.points, "interpolation": t.interpolation,
                "master": cm.master, "master_span_deg": cm.span,
                "master_turns_per_cycle": cm.master_turns,
                "slave": cm.slave, "arrangement": cm.arrangement, "slave_unit": cm.slave_unit,
                "slave_min": float(t.slave.min()), "slave_max": float(t.slave.max()),
                "slave_advance_per_cycle": t.offset, "whole_counts": t.whole_counts,
                "rounding_error": t.rounding_error, "position_error": t.position_error,
                "position_tolerance": t.tolerance, "slope_error_per_deg": t.slope_error,
                "slope_tolerance_per_deg": t.slope_tolerance, "point_limit": t.limit}


def export_cam(rig: Rig, motion: str, fmt: str, out, *, master: str | None = None,
               slave: str = "servo", arrangement: str = "hybrid",
               tolerance: float | None = None, velocity_tolerance: float = DEFAULT_VELOCITY_SHARE,
               points: int | None = None, whole_counts: bool = False) -> CamExport:
    """Write the cam table of ``motion`` in vendor format ``fmt`` into ``out``.

    Parameters
    ----------
    rig : Rig
    motion : str
        Key of ``rig.motions``.
    fmt : str
        Format name or alias (:func:`hymac.export.cam.registry.resolve`).
    out : str or Path
        Folder.
    master : {"shaft", "cycle"} or None
        None: the constant-speed motor's shaft for the hybrid, degrees of cycle for the
        programmable arrangement.
    slave : {"servo", "slider"}
    arrangement : {"hybrid", "programmable"}
    tolerance : float or None
        Position tolerance [counts or mm]; None: :data:`DEFAULT_TOLERANCE`.
    velocity_tolerance : float
        Slope tolerance as a share of the peak slope. [-]
    points : int or None
        The target table's size (at most that many points); None: the format's default.
    whole_counts : bool
        Round the servo slave to whole encoder counts.
    """
    f = resolve(fmt)
    if master is None:
        master = "shaft" if arrangement == "hybrid" else "cycle"
    cm = cam_motion(rig, motion, master=master, slave=slave, arrangement=arrangement)
    tol = DEFAULT_TOLERANCE[slave] if tolerance is None else tolerance
    if points is not None and (isinstance(points, bool) or not isinstance(points, int)):
        raise InputError("--points", points, "must be a whole number")
    table = build_table(cm, f.interpolation, tolerance=tol, slope_share=velocity_tolerance,
                        limit=f.limit, points=points, whole_counts=whole_counts, fmt=f.name)
    stem = f"{motion}-{slave}-cam-{f.name}"
    output_file(out, stem, "motion")         # the motion's name stays one file name
    files = f.write(table, Path(out), stem)
    return CamExport(f.name, table, files)
