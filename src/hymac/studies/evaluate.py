"""Evaluate a block of designs of a study: one row of figures per design.

Three routes give the same figures (tests check they agree); the fastest that applies is
taken for each design:

* ``drive`` -- only drive-train fields vary (rho, g, J_a, J_s, J_m, w_1): the crank motion is
  computed once and :func:`hymac.analysis.batch.servo_requirements_batch` does the rest;
* ``motion`` -- knot values and times of a quintic knot motion vary too (first and last
  knot time fixed): :func:`hymac.analysis.batch.motion_requirements_batch`;
* ``scalar`` -- anything else (link lengths, masses...), and every design the batch routes
  cannot take (a slider that turns back short of a dead centre, an invalid value):
  the rig mapping is edited, re-parsed (:func:`hymac.config.parse_rig`) and analysed
  (:func:`hymac.analysis.analyse.analyse_motion`).  A design the config refuses gets its
  message in ``error`` (it names the field) and ``feasible = False``; figures are NaN
  only in such rows.

A design whose crank speed jumps at a dead centre (R-R-D, ``speed_step``) or whose slider
meets a dwell at a dead centre with non-zero jerk (R-D-R, ``singular``: the crank
acceleration is unbounded there and the samples miss the energy near the knot) gets
``hymac analyse``'s servo energies on every route
(:func:`hymac.analysis.analyse.motion_energies`: the motion's integrals, the graded
quadrature at a dwell singularity, with the servo's share of a jump's impulse work); its
other figures, and every figure of a smooth design, are the samples'.  The test costs
nothing extra: both flags are in the row anyway (once for a shared motion, vectorised over
the knot designs, from the scalar analysis).

Both batch routes carry the differential's basic efficiency (swept or fixed) and the
motion's process load on the slider.  The programmable arrangement goes through the hybrid
batch kernels with w_1 = 0; the reversed one through their reversed form (servo on the
casing, J_s + J_a g^2 on the servo shaft, :mod:`hymac.drivetrain.arrangement`).

``kind = "two_input"`` rows (a five-bar or seven-link machine,
:mod:`hymac.config_two_input`) come from
:func:`hymac.studies.two_input_design.evaluate_study_designs`: one inverse analysis per
design, its feasibility the assembly, the servo's return and the two margins; they carry a
``margin`` column (the margins' relative shortfall, 0 when met).

``kind = "simulation"`` rows come from the closed-loop model
(:func:`hymac.simulation.api.simulate_batch`, the command from
:func:`hymac.simulation.cases.motion_setup`); the last simulated cycle is evaluated.
"""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np

from hymac.analysis.batch import FIGURES, motion_requirements_batch, servo_requirements_batch
from hymac.errors import HymacError, InputError
from hymac.studies.study import Study, apply_design, design_column, profile_flags

__all__ = ["evaluate_designs", "route", "DERIVED", "SIMULATION_FIGURES", "figure_names",
           "NOT_OBJECTIVES", "not_objectives"]

DERIVED = ("servo_peak_torque_Nm", "servo_peak_speed_rad_s", "servo_peak_power_W")
SIMULATION_FIGURES = ("slider_error_max_m", "slider_error_rms_m", "servo_peak_torque_Nm",
                      "servo_torque_rms_Nm", "servo_peak_speed_rad_s", "servo_peak_power_W",
                      "constant_torque_rms_Nm", "constant_power_max_W",
                      "constant_speed_fluctuation")
_KNOT = re.compile(r"^motions\.([A-Za-z0-9_]+)\.knots\[(\d+)\]\[([0-3])\]$")
_CACHE: dict = {}


_SIGNED = ("a signed extreme: minimising it drives the quantity the other way (a more "
           "negative least value is a larger magnitude), so it is no cost; minimise the "
           "magnitude, {peak}")
#: Figures of a slider-crank study's rows (``hymac optimise`` of the ``analysis`` and
#: ``drive`` kinds) a study may not minimise, and why: the signed extremes of a quantity
#: that takes both signs over the cycle (torque, speed; power's least value, the peak
#: regenerating power), whose cost is the magnitude -- the peaks of :data:`DERIVED`, the
#: RMS torques, the energies.  ``constant_power_max_W``, the constant-speed motor's peak
#: motoring power, and ``servo_power_max_W``, the servo's, stay objectives.
NOT_OBJECTIVES = {
    "servo_torque_min_Nm": _SIGNED.format(peak="servo_peak_torque_Nm"),
    "servo_torque_max_Nm": _SIGNED.format(peak="servo_peak_torque_Nm"),
    "servo_speed_min_rad_s": _SIGNED.format(peak="servo_peak_speed_rad_s"),
    "servo_speed_max_rad_s": _SIGNED.format(peak="servo_peak_speed_rad_s"),
    "servo_power_min_W": _SIGNED.format(peak="servo_peak_power_W"),
    "constant_torque_min_Nm": _SIGNED.format(peak="constant_torque_rms_Nm (its RMS)"),
    "constant_torque_max_Nm": _SIGNED.format(peak="constant_torque_rms_Nm (its RMS)"),
}


def not_objectives(study: Study) -> dict:
    """``{figure: why}``: the figures of ``study``'s rows that ``[optimise] objective(s)``
    refuses (:data:`NOT_OBJECTIVES`; a two-input study's
    :data:`hymac.studies.two_input_design.NOT_OBJECTIVES`; none for a simulation study,
    whose figures are peaks, RMS values and errors)."""
    if study.kind == "two_input":
        from hymac.studies.two_input_design import NOT_OBJECTIVES as TWO_INPUT
        return dict(TWO_INPUT)
    return {} if study.kind == "simulation" else dict(NOT_OBJECTIVES)


def figure_names(study: Study) -> tuple:
    """The figure columns of a study's rows."""
    if study.kind == "two_input":
        from hymac.studies.two_input_design import FIGURES as TWO_INPUT_FIGURES
        return TWO_INPUT_FIGURES
    return SIMULATION_FIGURES if study.kind == "simulation" else FIGURES + DERIVED


def _drive_fields(motion: str) -> dict:
    return {"differential.basic_ratio": "rho", "differential.belt_ratio": "g",
            "differential.annulus_inertia": "ja", "servo_motor.inertia": "js",
            "constant_speed_motor.inertia": "jm", f"motions.{motion}.constant_speed": "w1",
            "differential.efficiency": "eta"}


def route(study: Study) -> str:
    """``"drive"``, ``"motion"`` or ``"scalar"`` (module docstring)."""
    if study.kind in ("simulation", "two_input"):
        return study.kind
    fields = study.fields + [t.field for t in study.ties]
    drive = _drive_fields(study.motion)
    mot = study.base["motions"][study.motion]
    efficiency = study.base.get("differential", {}).get("efficiency", 1.0)
    if isinstance(efficiency, (str, bool)):
        return "scalar"     # a value with a unit string: the config parser reads it
    if all(f in drive for f in fields):
        return "drive"
    knots = mot.get("knots")
    plain = (isinstance(knots, list) and "knot_units" not in mot and
             all(isinstance(r, list) and len(r) == 4 and
                 all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in r)
                 for r in knots))
    if not plain:
        return "scalar"
    last = len(knots) - 1
    for f in fields:
        m = _KNOT.match(f)
        if f in drive:
            continue
        if not m or m.group(1) != study.motion or int(m.group(2)) > last:
            return "scalar"
        if m.group(3) == "0" and int(m.group(2)) in (0, last):
            return "scalar"                 # the cycle would vary
    return "motion"


def _base(study: Study) -> dict:
    """Parsed base rig and its crank motion, cached per process and study."""
    key = study.fingerprint()
    if key not in _CACHE:
        from hymac.analysis.analyse import analyse_motion
        from hymac.config import parse_rig
        import copy
        rig = parse_rig(copy.deepcopy(study.base), source=study.config_source)
        spec = rig.motions[study.motion]
        m = analyse_motion(rig, spec, [study.arrangement], points=study.points, step_study=False)
        _CACHE.clear()
        _CACHE[key] = {"rig": rig, "analysis": m}
    return _CACHE[key]



def _drive_arrays(study: Study, X: np.ndarray) -> dict:
    b = _base(study)
    rig = b["rig"]
    spec_w1 = rig.motions[study.motion].constant_speed
    d = {"rho": rig.differential.basic_ratio, "g": rig.differential.belt_ratio,
         "ja": rig.differential.annulus_inertia, "js": rig.servo_motor.inertia,
         "jm": rig.constant_speed_motor.inertia, "w1": np.nan if spec_w1 is None else spec_w1,
         "eta": rig.differential.efficiency}
    out = {k: design_column(study, X, f, d[k]) for f, k in _drive_fields(study.motion).items()}
    rho, g, ja, js, eta = out["rho"], out["g"], out["ja"], out["js"], out["eta"]
    valid = (np.isfinite(rho) & (rho != 0) & (rho != 1) & (g > 0) & (ja >= 0) & (js >= 0)
             & (out["jm"] >= 0) & (np.isnan(out["w1"]) | (out["w1"] > 0))
             & (eta > 0) & (eta <= 1))
    if study.arrangement == "reversed":
        valid &= (1.0 - rho) * g != 0
        out["js_eq"] = js + ja * g * g           # the annulus turns with the servo
    else:
        out["js_eq"] = js
    out["batch_arrangement"] = "reversed" if study.arrangement == "reversed" else "hybrid"
    if study.arrangement == "programmable":
        out["w1"] = np.zeros_like(rho)
        w1_given = True
    else:
        w1_given = bool(np.all(np.isfinite(out["w1"])))     # a column is all given or all ideal
    out["valid"] = valid
    out["w1_given"] = w1_given
    return out


def _finish(res: dict, study: Study, n: int) -> dict:
    if study.arrangement == "programmable":        # no constant-speed motor
        for k in ("constant_torque_min_Nm", "constant_torque_max_Nm", "constant_torque_rms_Nm",
                  "constant_power_max_W", "constant_speed_rad_s"):
            res[k] = np.zeros(n)
    res["servo_peak_torque_Nm"] = np.maximum(np.abs(res["servo_torque_min_Nm"]), np.abs(res["servo_torque_max_Nm"]))
    res["servo_peak_speed_rad_s"] = np.maximum(np.abs(res["servo_speed_min_rad_s"]), np.abs(res["servo_speed_max_rad_s"]))
    res["servo_peak_power_W"] = np.maximum(np.abs(res["servo_power_min_W"]), np.abs(res["servo_power_max_W"]))
    return res


def _empty(study: Study, n: int) -> dict:
    out = {k: np.full(n, np.nan) for k in figure_names(study)}
    out.update(feasible=np.zeros(n, bool), singular=np.zeros(n, bool),
               speed_step=np.zeros(n, bool), discontinuous=np.zeros(n, bool),
               route=np.array([""] * n, dtype=object), error=np.array([""] * n, dtype=object))
    if study.kind == "two_input":
        out["margin"] = np.zeros(n)
        out["obtained"] = np.array([""] * n, dtype=object)
    return out


def _fast(study: Study, X: np.ndarray, kind: str, out: dict) -> np.ndarray:
    """Fill the rows the batch routes can take; returns the mask of rows left over."""
    n = X.shape[0]
    d = _drive_arrays(study, X)
    ok = d["valid"].copy()
    w1 = d["w1"] if d["w1_given"] else None
    if kind == "drive":
        m = _base(study)["analysis"]
        idx = np.flatnonzero(ok)
        if idx.size:
            res = servo_requirements_batch(
                m.omega, m.alpha, m.crank_torque, m.period, m.revolutions,
                basic_ratio=d["rho"][idx], belt_ratio=d["g"][idx], servo_inertia=d["js_eq"][idx],
                constant_speed=None if w1 is None else w1[idx], efficiency=d["eta"][idx],
                arrangement=d["batch_arrangement"])
            res = _finish(res, study, idx.size)
            for k in figure_names(study):
                out[k][idx] = res[k]
            out["feasible"][idx] = True
            out["singular"][idx] = bool(m.singularities)
            flags = profile_flags(_base(study)["rig"], study)
            out["speed_step"][idx], out["discontinuous"][idx] = flags
            out["route"][idx] = "drive"
            if flags[0] or m.singularities:
                _exact_energies(study, X, idx, out)
        return ~ok
    knots0 = np.asarray(study.base["motions"][study.motion]["knots"], float)
    knots = np.repeat(knots0[None], n, axis=0)
    for f in study.fields + [t.field for t in study.ties]:
        mk = _KNOT.match(f)
        if mk:
            i, j = int(mk.group(2)), int(mk.group(3))
            knots[:, i, j] = design_column(study, X, f, knots0[i, j])
    ok &= np.all(np.diff(knots[:, :, 0], axis=1) > 0, axis=1)
    rig = _base(study)["rig"]
    stroke = rig.linkage.stroke
    lo, hi = knot_position_range(knots)
    tol = 1e-9 + 1e-7 * stroke                 # the config's own test (hymac.config.parse_rig)
    outside = ok & ((lo < -tol) | (hi > stroke + tol))
    for i in np.flatnonzero(outside):          # refused exactly as the config refuses them
        bad = lo[i] if lo[i] < -tol else hi[i]
        out["error"][i] = str(InputError(
            f"motions.{study.motion}.knots", round(float(bad), 9),
            f"the motion leaves the stroke [0, {stroke:.6g}] of the linkage (x ranges over "
            f"[{lo[i]:.6g}, {hi[i]:.6g}])"))
        out["route"][i] = "motion"
    ok &= ~outside
    idx = np.flatnonzero(ok)
    if idx.size:
        res = motion_requirements_batch(
            rig.linkage, knots[idx], points=study.points, basic_ratio=d["rho"][idx],
            belt_ratio=d["g"][idx], servo_inertia=d["js_eq"][idx],
            constant_speed=None if w1 is None else w1[idx], efficiency=d["eta"][idx],
            arrangement=d["batch_arrangement"],
            slider_load=rig.motions[study.motion].load,
            engine="numpy" if study.arrangement == "programmable" else "numba")
        good = res["feasible"] & ~res["needs_scalar"]
        res = _finish(res, study, idx.size)
        for k in figure_names(study):
            out[k][idx[good]] = res[k][good]
        out["feasible"][idx[good]] = True
        out["singular"][idx] = knot_dwell_singular(knots[idx], rig.linkage.stroke)
        out["speed_step"][idx], out["discontinuous"][idx] = knot_wrap_flags(knots[idx], rig.linkage)
        out["route"][idx[good]] = "motion"
        _exact_energies(study, X, idx[good & (out["speed_step"][idx] | out["singular"][idx])],
                        out)
        ok[idx[~good]] = False          # turns short of a dead centre, or a sampling doubt
    ok |= outside                       # recorded as refused: done
    return ~ok


def _exact_energies(study: Study, X: np.ndarray, rows, out: dict) -> None:
    """The servo energies of the designs ``rows`` whose crank speed jumps at a dead centre
    (``speed_step``) or that meet a dwell singularity (``singular``), replaced by ``hymac
    analyse``'s (:func:`hymac.analysis.analyse.motion_energies`: the motion's integrals,
    the graded quadrature at a dwell singularity, :func:`hymac.analysis.two_input_balance.
    graded_figures`, with the servo's share of a jump's impulse work,
    :func:`hymac.analysis.two_input_balance.impulse_split`), which the samples cannot hold
    (they miss the energy near a singular knot, where the crank acceleration grows as
    1/sqrt|t - t_k|); one design at a time, parsed as the scalar route parses it.  [J]"""
    from hymac.analysis.analyse import motion_energies
    from hymac.config import parse_rig
    for i in rows:
        rig = parse_rig(apply_design(study, X[i]), source=study.config_source)
        e = motion_energies(rig, rig.motions[study.motion], study.arrangement,
                            study.points)["servo"]
        out["servo_energy_motoring_J"][i], out["servo_energy_regenerating_J"][i] = e


def knot_position_range(knots: np.ndarray, grid: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """Exact (min, max) position of B quintic knot motions (B, n, 4), vectorised: the knot
    values, a grid of ``grid`` points per segment and the roots of the velocity bracketed by
    the grid, refined by bisection to the last bit (as :meth:`MotionProfile.position_range`
    finds the stationary points; two stationary points inside one grid cell, a near
    tangency, would be missed).  Returns two arrays of shape (B,). [m]"""
    from hymac.motion.laws import quintic_coefficients
    k = np.asarray(knots, float)
    h = k[:, 1:, 0] - k[:, :-1, 0]
    c = quintic_coefficients(k[:, :-1, 1], k[:, :-1, 2], k[:, :-1, 3], k[:, 1:, 1], k[:, 1:, 2],
                             k[:, 1:, 3], h)

    def x_at(cc, tau):
        return ((((cc[..., 5] * tau + cc[..., 4]) * tau + cc[..., 3]) * tau + cc[..., 2]) * tau
                + cc[..., 1]) * tau + cc[..., 0]

    def v_at(cc, tau):
        return (((5 * cc[..., 5] * tau + 4 * cc[..., 4]) * tau + 3 * cc[..., 3]) * tau
                + 2 * cc[..., 2]) * tau + cc[..., 1]

    u = np.linspace(0.0, 1.0, grid + 1)
    tau = h[..., None] * u                                   # (B, S, grid + 1)
    cg = c[:, :, None, :]
    xs = x_at(cg, tau)
    lo, hi = xs.min(axis=(1, 2)), xs.max(axis=(1, 2))
    vs = v_at(cg, tau)
    scale = np.abs(vs).max(axis=(1, 2), keepdims=True)
    vs = np.where(np.abs(vs) <= 1e-12 * scale, 0.0, vs)      # rounding of a zero at a knot
    # brackets of v = 0; a zero at a grid point (v = 0 at a knot is common) still brackets a
    # root just inside the cell, so cells with one zero end are searched too
    prod = vs[..., :-1] * vs[..., 1:]
    b, sgm, i = np.nonzero((prod < 0) | ((prod == 0) & ((vs[..., :-1] != 0) | (vs[..., 1:] != 0))))
    if b.size:
        cc = c[b, sgm]
        a, z = tau[b, sgm, i], tau[b, sgm, i + 1]
        va = v_at(cc, a)
        va = np.where(np.abs(va) <= 1e-12 * scale[b, 0, 0], v_at(cc, a + 1e-6 * (z - a)), va)
        for _ in range(60):
            mid = 0.5 * (a + z)
            same = np.sign(v_at(cc, mid)) == np.sign(va)
            a, z = np.where(same, mid, a), np.where(same, z, mid)
        xr = x_at(cc, 0.5 * (a + z))
        np.minimum.at(lo, b, xr)
        np.maximum.at(hi, b, xr)
    return lo, hi


def knot_wrap_flags(knots: np.ndarray, linkage) -> tuple[np.ndarray, np.ndarray]:
    """Per quintic knot design (B, n, 4): ``(speed_step, discontinuous)`` at the periodic
    wrap, the only place a knot table can jump: the slider rests at a dead centre while its
    acceleration steps, so the crank speed must step, sqrt(|a| / |x''_dc|) on each side
    (:class:`hymac.analysis.feasibility.SpeedStep`, same tolerances); or the position or
    velocity jumps (the motion is not realisable)."""
    k = np.asarray(knots, float)
    stroke = linkage.stroke
    period = k[:, -1, 0] - k[:, 0, 0]
    left, right = k[:, -1, 1:4], k[:, 0, 1:4]
    x_tol, v_tol = 1e-9 * stroke + 1e-12, 1e-9 * stroke / period + 1e-12
    jump = (np.abs(left[:, 0] - right[:, 0]) > x_tol) | (np.abs(left[:, 1] - right[:, 1]) > v_tol)
    curv = np.abs(np.asarray(linkage.ratio_derivative(np.asarray(linkage.dead_centres)), float))
    at_outer = np.abs(left[:, 0]) <= x_tol
    at_inner = np.abs(left[:, 0] - stroke) <= x_tol
    rest = (at_outer | at_inner) & (np.abs(left[:, 1]) <= v_tol) & (np.abs(right[:, 1]) <= v_tol) & ~jump
    c = np.where(at_inner, curv[1], curv[0])
    w0, w1 = np.sqrt(np.abs(left[:, 2]) / c), np.sqrt(np.abs(right[:, 2]) / c)
    step = rest & (np.abs(w1 - w0) > 1e-6 * np.maximum(np.maximum(w0, w1), 2 * np.pi / period))
    return step, jump


def knot_dwell_singular(knots: np.ndarray, stroke: float) -> np.ndarray:
    """Per design of quintic knot tables (B, n, 4): does the slider meet a dwell at a dead
    centre (x = 0 or stroke, v = a = 0) with non-zero one-sided jerk?  The vectorised
    counterpart of :func:`hymac.analysis.feasibility.dwell_singularities` (same tolerances),
    independent of the sampling."""
    from hymac.motion.laws import quintic_coefficients
    k = np.asarray(knots, float)
    h = k[:, 1:, 0] - k[:, :-1, 0]
    c = quintic_coefficients(k[:, :-1, 1], k[:, :-1, 2], k[:, :-1, 3], k[:, 1:, 1], k[:, 1:, 2],
                             k[:, 1:, 3], h)
    j_start = 6.0 * c[..., 3]
    j_end = 6.0 * c[..., 3] + 24.0 * c[..., 4] * h + 60.0 * c[..., 5] * h * h
    right = np.concatenate([j_start, j_start[:, :1]], axis=1)      # segment after knot i
    left = np.concatenate([j_end[:, -1:], j_end], axis=1)          # segment before knot i
    period = k[:, -1:, 0] - k[:, :1, 0]
    x, v, a = k[..., 1], k[..., 2], k[..., 3]
    rest = ((np.abs(x) <= 1e-9 * stroke + 1e-12) | (np.abs(x - stroke) <= 1e-9 * stroke + 1e-12)) \
        & (np.abs(v) <= 1e-9 * stroke / period + 1e-12) & (np.abs(a) <= 1e-9 * stroke / period ** 2 + 1e-12)
    j_tol = 1e-6 * stroke / period ** 3
    return np.any(rest & ((np.abs(left) > j_tol) | (np.abs(right) > j_tol)), axis=1)


def _scalar_row(study: Study, x: np.ndarray) -> dict:
    from hymac.analysis.analyse import analyse_motion
    from hymac.config import parse_rig

    rig = parse_rig(apply_design(study, x), source=study.config_source)
    m = analyse_motion(rig, rig.motions[study.motion], [study.arrangement], points=study.points,
                       step_study=False)
    r = m.arrangements[study.arrangement]
    # the drives' figures, by the one rule (hymac.results.figures), with the extremes of
    # the study.points samples: the batch routes' definition, so that every row of a study
    # means the same whichever route computed it (the exact extremes of one design are
    # `hymac analyse`'s, as are its integrals of the motion)
    s = replace(r.servo, extremes={}, integrals={}).figures()
    speed_step, discontinuous = profile_flags(rig, study)
    if speed_step or m.singularities:   # `hymac analyse`'s energies, as the batch routes' (_exact_energies)
        f = r.servo.figures()
        s = replace(s, energy_motoring=f.energy_motoring,
                    energy_regenerating=f.energy_regenerating)
    c = None if r.constant_speed_motor is None else \
        replace(r.constant_speed_motor, extremes={}, integrals={}).figures()
    row = {"servo_torque_min_Nm": s.torque.min.value, "servo_torque_max_Nm": s.torque.max.value,
           "servo_torque_rms_Nm": s.torque_rms, "servo_speed_min_rad_s": s.speed.min.value,
           "servo_speed_max_rad_s": s.speed.max.value, "servo_power_min_W": s.power.min.value,
           "servo_power_max_W": s.power.max.value, "servo_energy_motoring_J": s.energy_motoring,
           "servo_energy_regenerating_J": s.energy_regenerating}
    if c is None:
        row.update(constant_torque_min_Nm=0.0, constant_torque_max_Nm=0.0,
                   constant_torque_rms_Nm=0.0, constant_power_max_W=0.0, constant_speed_rad_s=0.0)
    else:
        row.update(constant_torque_min_Nm=c.torque.min.value, constant_torque_max_Nm=c.torque.max.value,
                   constant_torque_rms_Nm=c.torque_rms,
                   constant_power_max_W=max(c.torque.max.value * r.constant_speed,
                                            c.torque.min.value * r.constant_speed),
                   constant_speed_rad_s=r.constant_speed)
    row = {k: np.array([v], float) for k, v in row.items()}
    row = _finish(row, study, 1)
    row["singular"] = bool(m.singularities)
    row["speed_step"], row["discontinuous"] = speed_step, discontinuous
    return row


def _scalar(study: Study, X: np.ndarray, rows: np.ndarray, out: dict) -> None:
    for i in rows:
        try:
            row = _scalar_row(study, X[i])
        except HymacError as exc:
            out["error"][i] = str(exc)
            out["route"][i] = "scalar"
            continue
        for k in figure_names(study):
            out[k][i] = float(row[k][0])
        out["feasible"][i] = True
        out["singular"][i] = row["singular"]
        out["speed_step"][i], out["discontinuous"][i] = row["speed_step"], row["discontinuous"]
        out["route"][i] = "scalar"


def evaluate_designs(study: Study, ids, X) -> dict:
    """Figures of the designs ``X`` (rows of :func:`~hymac.studies.study.design_matrix`,
    with their ids).

    Returns
    -------
    dict
        Columns ``design`` (id), one per parameter (its field path), the figures
        (:func:`figure_names`), ``feasible``, ``singular`` (dwell singularity: the peaks
        depend on the sampling), ``speed_step`` (a crank speed step at a dead-centre rest:
        a torque impulse no sampled figure shows; the row's servo energies are then
        ``hymac analyse``'s, its share of the impulse's work included, as they are for a
        ``singular`` design, :func:`_exact_energies`), ``discontinuous`` (position or velocity jumps:
        not realisable), ``route`` and ``error`` (empty when feasible).
    """
    X = np.atleast_2d(np.asarray(X, float))
    n = X.shape[0]
    out = _empty(study, n)
    kind = route(study)
    if kind == "simulation":
        from hymac.studies.closed_loop import simulate_designs
        simulate_designs(study, X, out)
    elif kind == "two_input":
        from hymac.studies.two_input_design import evaluate_study_designs
        evaluate_study_designs(study, X, out)
    else:
        left = _fast(study, X, kind, out) if kind in ("drive", "motion") else np.ones(n, bool)
        _scalar(study, X, np.flatnonzero(left), out)
    cols = {"design": np.asarray(ids, np.int64)}
    for j, f in enumerate(study.fields):
        cols[f] = X[:, j]
    cols.update(out)
    cols["route"] = [str(v) for v in out["route"]]
    cols["error"] = [str(v) for v in out["error"]]
    if "obtained" in out:
        cols["obtained"] = [str(v) for v in out["obtained"]]
    missing = ()
    if kind == "two_input":         # figures a linkage may not have (the five-bar's rod)
        from hymac.studies.two_input_design import MISSING_FIGURES as missing
    for k in figure_names(study):                      # never a NaN without its reason
        if k in missing:
            continue
        miss = ~np.isfinite(cols[k]) & np.asarray(out["feasible"])
        if miss.any():
            i = int(np.flatnonzero(miss)[0])
            raise HymacError(f"design {int(cols['design'][i])}: figure {k} is not finite")
    return cols
