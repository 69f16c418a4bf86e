"""What the design page asks of a rig beyond its analysis, each through the function of
the command that does it: the motors ``hymac size`` chooses (a dc motor catalogue, or a
bundled drive catalogue), two cycles of the closed loop (``hymac simulate``), and the
downloads: a cam table (``hymac export-cam``) and the full report (``hymac analyse``).

Each takes an accepted :class:`~hymac.config.Rig` and the name of one of its motions
(checked by the caller).  Nothing here writes outside a temporary folder it removes, except
:func:`write_report` into the folder it is given.
"""

from __future__ import annotations

import io
import re
import tempfile
import threading
import time
import zipfile
from pathlib import Path
from typing import Mapping

from hymac.app.samples import finite, jsonable
from hymac.config import Rig
from hymac.errors import InputError

__all__ = ["DRIVE_CATALOGUES", "motor_sizing", "drive_sizing", "closed_loop", "cam_formats",
           "cam_download", "write_report", "report_download"]

#: The bundled drive catalogues the page may size from (``hymac size --catalogue NAME``).
DRIVE_CATALOGUES = ("drives-example.toml", "drives-sourced.toml")
_REPORT_LOCK = threading.Lock()     # one report at a time (matplotlib is not thread-safe)


def motor_sizing(rig: Rig, motion: str) -> dict:
    """The motors ``hymac size`` chooses for ``motion`` (the bundled dc catalogue, the
    command's default rules): per arrangement the chosen servo (or the closest candidate
    when none passes) and constant-speed motor with each check's required and available
    figures and margin, and the verdict.

    Returns
    -------
    dict
        ``{"catalogue", "rules", "servo": {arr: selection}, "constant_speed_motor": {arr:
        selection}, "verdict"}``; a selection is
        :meth:`hymac.studies.sizing.Selection.as_dict` without the duty's time figures.
    """
    from hymac.drives.catalogue import load_catalogue
    from hymac.studies.size_rig import size_rig
    from hymac.studies.sizing import SizingRules

    rules = SizingRules()
    catalogue = load_catalogue(None)
    ms = size_rig(rig, catalogue, [motion], rules).motions[motion]

    def brief(sel) -> dict:
        d = sel.as_dict()
        for key in ("duty", "regeneration"):
            d.pop(key, None)
        if "closest" in d:
            d["closest"] = {k: v for k, v in d["closest"].items() if k in ("motor", "checks", "passed")}
        return finite(d)

    return {"catalogue": getattr(catalogue, "source", ""),
            "rules": {"torque_margin": rules.torque_margin, "rms_margin": rules.rms_margin,
                      "speed_margin": rules.speed_margin,
                      "max_inertia_ratio": rules.max_inertia_ratio, "order": rules.order},
            "servo": {a: brief(sel) for a, sel in ms.servo.items()},
            "constant_speed_motor": {a: brief(sel) for a, sel in ms.constant_speed_motor.items()},
            "verdict": finite(ms.verdict)}


def drive_sizing(rig: Rig, motion: str, catalogue: str) -> dict:
    """AC servo + gearbox and induction motor + flywheel for ``motion`` from a bundled drive
    catalogue, as ``hymac size --catalogue NAME`` (:func:`hymac.api.size`, its default
    rules: closed loop, thermal and bus checks included, so this takes seconds).

    Parameters
    ----------
    catalogue : str
        One of :data:`DRIVE_CATALOGUES` (no path from the page reaches the disk).

    Returns
    -------
    dict
        ``{"catalogue", "sizing": the motion's arrangements in DriveSizingResult.summary()}``
    """
    from hymac.api import size

    if catalogue not in DRIVE_CATALOGUES:
        raise InputError("catalogue", catalogue, f"must be one of {', '.join(DRIVE_CATALOGUES)}")
    summary = size(rig, catalogue, motions=[motion]).summary()
    return {"catalogue": catalogue,
            "sizing": finite(summary["motions"][motion]["arrangements"])}


def closed_loop(rig: Rig, motion: str, arrangement: str = "hybrid") -> dict:
    """Two machine cycles of the closed-loop simulation of ``motion`` from rest
    (:func:`hymac.api.simulate` with its defaults, as ``hymac simulate``; the programmable
    arrangement with ``command="time"``, as it has no master motor): the servo's following
    error and the slider's error against the design.

    Returns
    -------
    dict
        ``{"arrangement", "command", "t" [s], "following_error" [rad], "slider_error"
        [m or rad], "summary": {...}, "warnings", "seconds"}``
    """
    from hymac.api import simulate

    # the servo command indexed by the constant-speed motor's angle (the electronic cam of
    # the rig, hymac simulate's default); the programmable drive has no such motor: its
    # command is indexed by time
    command = "time" if arrangement == "programmable" else "cam"
    t0 = time.perf_counter()
    res = simulate(rig, motion, arrangement=arrangement, command=command, cycles=2)
    seconds = time.perf_counter() - t0
    summary = res.summary()
    return {"arrangement": arrangement, "command": command,
            "t": jsonable(res.time), "following_error": jsonable(res.series["following_error"]),
            "slider_error": jsonable(res.series["slider_error"]),
            "summary": finite({k: summary[k] for k in ("following_error_rad", "slider_error_m",
                                                       "cycles_simulated")}),
            "warnings": list(res.warnings), "seconds": seconds}


def cam_formats() -> list[str]:
    """The names of ``hymac export-cam``'s formats."""
    from hymac.export.cam.registry import FORMATS
    return list(FORMATS)


def _zip(files: Mapping[str, bytes]) -> bytes:
    """A zip archive (deflated) of ``{name: content}``, in memory."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, content in files.items():
            z.writestr(name, content)
    return buf.getvalue()


def cam_download(rig: Rig, motion: str, fmt: str, slave: str = "servo",
                 arrangement: str = "hybrid") -> tuple[str, bytes, str]:
    """The cam table of ``motion`` in vendor format ``fmt`` as ``hymac export-cam`` writes
    it (its defaults: tolerances, point limit, master), for a download: the one file, or a
    zip of the files when the format writes several.  The files are written into a
    temporary folder removed before this returns.

    Returns
    -------
    (filename, content, media type)
    """
    from hymac.export.cam.api import export_cam

    if slave not in ("servo", "slider"):
        raise InputError("slave", slave, "must be 'servo' or 'slider'")
    if arrangement not in ("hybrid", "programmable"):
        raise InputError("arrangement", arrangement, "must be 'hybrid' or 'programmable'")
    with tempfile.TemporaryDirectory(prefix="hymac-design-cam-") as tmp:
        done = export_cam(rig, motion, fmt, Path(tmp), slave=slave, arrangement=arrangement)
        files = [Path(f) for f in done.files]
        if len(files) == 1:
            return files[0].name, files[0].read_bytes(), "application/octet-stream"
        return (f"{motion}-{slave}-cam-{done.format}.zip",
                _zip({f.relative_to(tmp).as_posix(): f.read_bytes() for f in files}),
                "application/zip")


def write_report(rig: Rig, source: str, folder: Path) -> Path:
    """Write the full report of ``hymac analyse`` for ``rig`` (every motion, every
    arrangement) into ``folder/report/``.

    Returns
    -------
    Path
        The report's ``report.html``.
    """
    from hymac.analysis.analyse import analyse
    from hymac.report.analysis_report import write_analysis

    result = analyse(rig)
    with _REPORT_LOCK:
        written = write_analysis(result, Path(folder) / "report",
                                 command=f"hymac design (report of {source})", workers=1)
    return Path(written["report"] or written["summary"])


def report_download(rig: Rig, source: str, name: str) -> tuple[str, bytes, str]:
    """The full report of ``hymac analyse`` for ``rig`` as a zip for a download (written into
    a temporary folder removed before this returns).

    Returns
    -------
    (filename, content, media type)
    """
    with tempfile.TemporaryDirectory(prefix="hymac-design-report-") as tmp:
        write_report(rig, source, Path(tmp))
        root = Path(tmp) / "report"
        files = {f"report/{f.relative_to(root).as_posix()}": f.read_bytes()
                 for f in sorted(root.rglob("*")) if f.is_file()}
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-") or "rig"
    return f"{stem}-report.zip", _zip(files), "application/zip"
