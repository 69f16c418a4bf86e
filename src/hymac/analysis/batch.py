"""Servo requirements of many drive-train designs at once (sweeps, optimisers).

For a fixed crank motion (theta_3, w_3, alpha_3 and the crank torque T_3 on an equally
spaced grid over one period) and B hybrid drive trains (rho, g, J_a, J_m, J_s, w_1 per
design), every servo and constant-speed motor figure of :mod:`hymac.analysis.requirements`
is computed in one fused pass per design — the same equations as
:func:`hymac.analysis.split.analyse_arrangement`::

    w_2 = (w_3 - (1 - rho) g w_1) / rho,  alpha_2 = alpha_3 / rho
    T_2 = J_s alpha_2 + T_s,              T_1 = g (T_3 - T_s),   P = T w

with the sleeve torque ``T_s = rho T_3`` of a lossless differential, or with a basic
efficiency ``eta < 1`` ``rho T_3 / eta`` when the sleeve drives the casing-frame train and
``eta rho T_3`` when the shaft does (:func:`hymac.drivetrain.differential.member_torques`).
A process load on the slider enters the crank torque (``T_3 = J alpha + 1/2 J' w^2 - F x'``).
The reversed arrangement (servo on the casing through the belt, constant-speed motor on the
sleeve) swaps the roles: ``w_2 = (w_3 - rho w_1) / ((1 - rho) g)``,
``T_2 = J_s' alpha_2 + g (T_3 - T_s)``, ``T_1 = T_s`` with ``J_s' = J_s + J_a g^2``.

The compiled kernels (numba, parallel over designs, :mod:`hymac.analysis.batch_kernels`)
and the numpy fallback give the same numbers; ``engine="numpy"`` selects the fallback.
"""

from __future__ import annotations

import math

import numpy as np

from hymac.drivetrain.differential import member_torques
from hymac.errors import InputError
from hymac.linkage.kinematics import slider_fourth_derivative
from hymac.motion.batch import end_coefficients
from hymac.motion.profile import KNOT_SNAP_ULPS
from hymac.results.figures import periodic_energies

__all__ = ["FIGURES", "servo_requirements_batch", "motion_requirements_batch"]

#: Names of the per-design figures returned (units in the names).
FIGURES = ("servo_torque_min_Nm", "servo_torque_max_Nm", "servo_torque_rms_Nm",
           "servo_speed_min_rad_s", "servo_speed_max_rad_s", "servo_power_min_W",
           "servo_power_max_W", "servo_energy_motoring_J", "servo_energy_regenerating_J",
           "constant_torque_min_Nm", "constant_torque_max_Nm", "constant_torque_rms_Nm",
           "constant_power_max_W", "constant_speed_rad_s")

def _motor_torques(omega3, alpha3, torque3, rho, g, js, w1, eta, rev):
    """numpy twin of the loop of :func:`hymac.analysis.batch_kernels.hybrid_figures`
    (broadcasting; ``rev`` True = reversed): servo speed w_2, torques T_2 and T_1."""
    ks = np.where(rev, (1.0 - rho) * g, rho)
    kc = np.where(rev, rho, (1.0 - rho) * g)
    w2 = (omega3 - kc * w1) / ks
    tc, ts = member_torques(torque3, np.where(rev, g * w2, g * w1), np.where(rev, w1, w2), rho,
                            eta)
    t2 = js * alpha3 / ks + np.where(rev, g * tc, ts)
    t1 = np.where(rev, ts, g * tc)
    return w2, t2, t1


def _numpy(omega3, alpha3, torque3, dt, rho, g, js, w1, eta, rev, chunk=4096):
    out = np.empty((rho.shape[0], len(FIGURES)))
    for s in range(0, rho.shape[0], chunk):
        sl = slice(s, s + chunk)
        w = w1[sl, None]
        w2, t2, t1 = _motor_torques(omega3, alpha3, torque3, rho[sl, None], g[sl, None],
                                    js[sl, None], w, eta[sl, None], rev[sl, None])
        p2 = t2 * w2
        o = out[sl]
        o[:, 0], o[:, 1] = t2.min(1), t2.max(1)
        o[:, 2] = np.sqrt(np.mean(t2 * t2, axis=1))
        o[:, 3], o[:, 4] = w2.min(1), w2.max(1)
        o[:, 5], o[:, 6] = p2.min(1), p2.max(1)
        o[:, 7], o[:, 8] = periodic_energies(p2, dt)
        o[:, 9], o[:, 10] = t1.min(1), t1.max(1)
        o[:, 11] = np.sqrt(np.mean(t1 * t1, axis=1))
        o[:, 12] = np.maximum(o[:, 10] * w[:, 0], o[:, 9] * w[:, 0])
        o[:, 13] = w[:, 0]
    return out


def servo_requirements_batch(omega3, alpha3, crank_torque, period, revolutions, *,
                             basic_ratio, belt_ratio, servo_inertia, constant_speed=None,
                             efficiency=1.0, arrangement: str = "hybrid",
                             engine: str = "numba") -> dict[str, np.ndarray]:
    """Figures of the hybrid (or reversed) arrangement for B drive trains and one crank
    motion.

    Parameters
    ----------
    omega3, alpha3, crank_torque : ndarray, shape (n,)
        Crank speed, acceleration and torque on n equally spaced samples of one period
        (end point excluded). [rad/s, rad/s^2, N m]
    period : float
        Cycle time. [s]
    revolutions : float
        Crank turns per cycle. [-]
    basic_ratio, belt_ratio, servo_inertia : array_like, shape (B,) or scalar
        rho [-], g [-], J_s [kg m^2] per design.  (J_a and J_m load only the
        constant-speed motor, whose speed is constant in the inverse analysis.)
    constant_speed : array_like or None
        w_1 per design; None = the ideal w_1 = 2 pi n / (period (1 - rho) g). [rad/s]
    efficiency : array_like, shape (B,) or scalar
        Basic efficiency of the differential with the casing held, in (0, 1]. [-]
    arrangement : {"hybrid", "reversed"}
        Which member the servo drives (:mod:`hymac.drivetrain.arrangement`); reversed:
        ``servo_inertia`` includes the annulus, J_s + J_a g^2, and the ideal w_1 is
        2 pi n / (period rho).  (Programmable = hybrid with ``constant_speed`` 0.)
    engine : {"numba", "numpy"}
        Compiled kernel or the numpy fallback (same numbers).

    Returns
    -------
    dict
        One array of shape (B,) per name in :data:`FIGURES`, and ``"sampling"``: the min
        and max figures are those of the ``n`` samples (``"n points a cycle"``), not the
        exact extremes of :mod:`hymac.analysis.extremes` (below them by at most
        ``max |second difference| / 8`` between knots, and by the jump at a knot between
        samples): a screen of many designs; analyse a chosen one for its exact extremes.
    """
    omega3, alpha3, torque3 = (np.ascontiguousarray(a, dtype=float) for a in
                               (omega3, alpha3, crank_torque))
    if not (omega3.shape == alpha3.shape == torque3.shape) or omega3.ndim != 1:
        raise InputError("omega3", omega3.shape, "crank arrays must be 1-D and of equal length")
    rho, g, js, eta = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in
                                            (basic_ratio, belt_ratio, servo_inertia, efficiency)))
    rho, g, js, eta = (np.ascontiguousarray(v) for v in (rho, g, js, eta))
    _check_drive_trains(rho, g, js, eta)
    rev = _orientation(arrangement, rho.shape[0])
    if constant_speed is None:
        w1 = 2.0 * math.pi * revolutions / (period * np.where(rev == 1.0, rho, (1.0 - rho) * g))
    else:
        w1 = np.ascontiguousarray(np.broadcast_to(np.asarray(constant_speed, float), rho.shape))
    dt = period / omega3.shape[0]
    if engine == "numba":
        from hymac.analysis.batch_kernels import drive_train_kernel

        out = np.empty((rho.shape[0], len(FIGURES)))
        drive_train_kernel(omega3, alpha3, torque3, dt, rho, g, js, np.ascontiguousarray(w1),
                           eta, rev, out)
    elif engine == "numpy":
        out = _numpy(omega3, alpha3, torque3, dt, rho, g, js, w1, eta, rev == 1.0)
    else:
        raise InputError("engine", engine, "must be 'numba' or 'numpy'")
    return {**{name: out[:, i] for i, name in enumerate(FIGURES)},
            "sampling": f"{omega3.shape[0]} points a cycle"}


def motion_requirements_batch(linkage, knots, *, points: int = 360, basic_ratio, belt_ratio,
                              servo_inertia, constant_speed=None, efficiency=1.0,
                              slider_load=None, arrangement: str = "hybrid",
                              engine: str = "numba", chunk: int = 2048) -> dict:
    """Servo figures (hybrid or reversed arrangement) for B designs whose *motion* varies
    too (knot times and boundary values), each with its own drive train.

    Per design: quintic motion (eq. 2.13) -> inverse kinematics (forward-turning crank) ->
    crank torque T3 = J alpha + 1/2 J' w^2 - F x' -> the figures of
    :func:`servo_requirements_batch`.

    Parameters
    ----------
    linkage : Linkage
        Shared by all designs.
    knots : array_like, shape (B, n, 4)
        Rows (t, x, v, a) per design; all designs share the first knot time and the period.
    points : int
        Samples per cycle.
    basic_ratio, belt_ratio, servo_inertia, constant_speed, efficiency, arrangement
        As in :func:`servo_requirements_batch` (scalars or shape (B,)).
    slider_load : hymac.motion.spec.ProcessLoad or None
        Process force on the slider (shared by all designs).
    engine : {"numba", "numpy"}
        ``"numba"``: the fused compiled pipeline of
        :mod:`hymac.analysis.batch_kernels` (slider-cranks); ``"numpy"``: the
        reference path through :func:`hymac.motion.evaluate_knots_batch` and
        :func:`hymac.linkage.inverse_batch.inverse_kinematics_batch` (any linkage).
    chunk : int
        Designs per block of the numpy path (memory).

    Returns
    -------
    dict
        :data:`FIGURES` arrays of shape (B,) plus boolean ``"feasible"`` (inside the
        stroke), ``"needs_scalar"`` (slider turns short of a dead centre: run the scalar
        analysis; figures NaN) and ``"singular"`` (a dwell singularity: peaks depend on the
        step), and ``"sampling"`` (``"points points a cycle"``: the figures are those of the
        samples, as for :func:`servo_requirements_batch`; the energies hold no impulse work
        of a crank speed jump at a dead centre and miss the energy near a dwell
        singularity, so a study row of such a design takes them from
        :func:`hymac.analysis.analyse.motion_energies`).
    """
    from hymac.linkage import SliderCrank
    from hymac.motion.laws import quintic_coefficients
    from hymac.motion.profile import validate_knots

    knots = validate_knots(knots, 4, "knots", designs=True)
    t0, period = knots[0, 0, 0], knots[0, -1, 0] - knots[0, 0, 0]
    if np.any(np.abs(knots[:, -1, 0] - knots[:, 0, 0] - period) > 1e-12 * period) or \
            np.any(knots[:, 0, 0] != t0):
        raise InputError("knots", "varying cycle", "all designs must share t0 and the period")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 16:
        raise InputError("points", points, "must be a whole number >= 16")
    nb = knots.shape[0]
    rho, g, js, eta = (np.ascontiguousarray(np.broadcast_to(np.asarray(q, float), (nb,)))
                       for q in (basic_ratio, belt_ratio, servo_inertia, efficiency))
    _check_drive_trains(rho, g, js, eta)
    rev = _orientation(arrangement, nb)
    t = t0 + np.arange(points + 1) * (period / points)
    if engine == "numba" and isinstance(linkage, SliderCrank):
        from hymac.analysis.batch_kernels import fused_motion_kernel
        from hymac.linkage.slider_crank_compiled import geometry_vector

        times = np.ascontiguousarray(knots[..., 0])
        coeffs = np.ascontiguousarray(quintic_coefficients(
            knots[:, :-1, 1], knots[:, :-1, 2], knots[:, :-1, 3], knots[:, 1:, 1],
            knots[:, 1:, 2], knots[:, 1:, 3], times[:, 1:] - times[:, :-1]))
        ends = np.ascontiguousarray(end_coefficients(knots))
        geo = geometry_vector(linkage)
        th_dc = np.asarray(linkage.dead_centres, float)
        dc = np.concatenate([linkage.ratio_derivative(th_dc), linkage.ratio_second_derivative(th_dc),
                             slider_fourth_derivative(th_dc, linkage.crank_radius,
                                                      linkage.rod_length, linkage.offset)])
        _, params = linkage.kernel()
        w1 = np.zeros(nb) if constant_speed is None else \
            np.ascontiguousarray(np.broadcast_to(np.asarray(constant_speed, float), (nb,)))
        res = np.empty((nb, len(FIGURES) + 3))
        if slider_load is None:
            lp, lf, mode = np.zeros(0), np.zeros(0), -1
        else:
            lp, lf = (np.ascontiguousarray(slider_load.position, dtype=float),
                      np.ascontiguousarray(slider_load.force, dtype=float))
            mode = ("rise", "return", "both").index(slider_load.stroke)
        snap_tol = KNOT_SNAP_ULPS * np.spacing(np.abs(times))
        fused_motion_kernel(times, coeffs, ends, snap_tol, t, geo, dc, params, rho, g, js, w1,
                            eta, rev, lp, lf, mode, res)
        out = {name: res[:, i].copy() for i, name in enumerate(FIGURES)}
        flags = {"feasible": res[:, -3] == 0, "needs_scalar": res[:, -2] == 1,
                 "singular": dwell_singular(knots, coeffs, ends, linkage.stroke)}
        for name in FIGURES:
            out[name][~flags["feasible"] | flags["needs_scalar"]] = np.nan
        out.update(flags, sampling=f"{points} points a cycle")
        return out
    if engine not in ("numba", "numpy"):
        raise InputError("engine", engine, "must be 'numba' or 'numpy'")
    from hymac.linkage.inverse_batch import inverse_kinematics_batch
    from hymac.motion import evaluate_knots_batch

    w1 = None if constant_speed is None else np.broadcast_to(np.asarray(constant_speed, float), (nb,))
    out = {name: np.full(nb, np.nan) for name in FIGURES}
    flags = {k: np.zeros(nb, bool) for k in ("feasible", "needs_scalar", "singular")}
    singular = dwell_singular(knots, None, None, linkage.stroke)
    for s in range(0, nb, chunk):
        sl = slice(s, min(s + chunk, nb))
        ref, dx, v, a, j, snap = evaluate_knots_batch(knots[sl], t, split=True)
        x = ref + dx
        cm = inverse_kinematics_batch(linkage, t, x, v, a, j, x_ref=ref, dx=dx, snap=snap)
        J, dJ = linkage.effective_inertia(cm.theta)
        torque = J * cm.alpha + 0.5 * dJ * cm.omega ** 2
        if slider_load is not None:
            torque = torque - slider_load(t, x, v) * linkage.ratio(cm.theta)
        ok = ~cm.outside_stroke & ~cm.needs_scalar
        flags["feasible"][sl] = ~cm.outside_stroke
        flags["needs_scalar"][sl] = cm.needs_scalar
        flags["singular"][sl] = singular[sl]
        idx = np.flatnonzero(ok)
        if idx.size == 0:
            continue
        res = _rows(cm.omega[idx, :-1], cm.alpha[idx, :-1], torque[idx, :-1], period,
                    cm.revolutions[idx], rho[sl][idx], g[sl][idx], js[sl][idx],
                    None if w1 is None else w1[sl][idx], eta[sl][idx], rev[sl][idx] == 1.0)
        for name in FIGURES:
            out[name][s + idx] = res[name]
    out.update(flags, sampling=f"{points} points a cycle")
    return out


def dwell_singular(knots, coeffs=None, ends=None, stroke: float = 1.0,
                   rel_tol: float = 1e-9) -> np.ndarray:
    """Per design: a knot where the slider rests at a dead centre (``v = a = 0``) with a
    non-zero jerk on either side, so the crank acceleration is unbounded there (the test
    and tolerances of :func:`hymac.analysis.feasibility.dwell_singularities`, from the
    knots themselves, not the samples).

    Parameters
    ----------
    knots : ndarray, shape (B, n, 4)
        Knot tables (t, x, v, a).
    coeffs, ends : ndarray, shape (B, n - 1, 6), optional
        The quintics about their start and end knots (computed if not given). [m/s^i]
    stroke : float
        Linkage stroke. [m]
    rel_tol : float
        Relative tolerance of "at the dead centre" and "at rest". [-]
    """
    from hymac.motion.laws import quintic_coefficients

    k = np.asarray(knots, float)
    if coeffs is None:
        coeffs = quintic_coefficients(k[:, :-1, 1], k[:, :-1, 2], k[:, :-1, 3], k[:, 1:, 1],
                                      k[:, 1:, 2], k[:, 1:, 3], k[:, 1:, 0] - k[:, :-1, 0])
    if ends is None:
        ends = end_coefficients(k)
    period = k[:, -1, 0] - k[:, 0, 0]
    x_tol = rel_tol * stroke + 1e-12
    v_tol = (rel_tol * stroke / period + 1e-12)[:, None]
    a_tol = (rel_tol * stroke / period ** 2 + 1e-12)[:, None]
    j_tol = (1e-6 * stroke / period ** 3)[:, None]
    x, v, a = k[:, :-1, 1], k[:, :-1, 2], k[:, :-1, 3]        # knots 0 .. n-2 (n-1 = 0)
    at_rest = (np.abs(v) <= v_tol) & (np.abs(a) <= a_tol) & \
        ((np.abs(x) <= x_tol) | (np.abs(x - stroke) <= x_tol))
    leaving = 6.0 * coeffs[:, :, 3]
    arriving = 6.0 * np.roll(ends[:, :, 3], 1, axis=1)        # the segment before (wrapped)
    jerk = (np.abs(leaving) > j_tol) | (np.abs(arriving) > j_tol)
    return np.any(at_rest & jerk, axis=1)


def _orientation(arrangement: str, n: int) -> np.ndarray:
    """``rev`` per design: 0.0 hybrid, 1.0 reversed (the kernels' flag)."""
    if arrangement not in ("hybrid", "reversed"):
        raise InputError("arrangement", arrangement, "must be 'hybrid' or 'reversed'")
    return np.full(n, 1.0 if arrangement == "reversed" else 0.0)


def _check_drive_trains(rho, g, js, eta) -> None:
    for name, v in (("basic_ratio", rho), ("belt_ratio", g), ("servo_inertia", js),
                    ("efficiency", eta)):
        if not np.all(np.isfinite(v)):
            raise InputError(name, float(v[~np.isfinite(v)][0]), "must be finite")
    if np.any((eta <= 0) | (eta > 1)):
        raise InputError("efficiency", float(eta[(eta <= 0) | (eta > 1)][0]), "must lie in (0, 1]")
    if np.any((rho == 0) | (rho == 1)):
        raise InputError("basic_ratio", 0.0 if np.any(rho == 0) else 1.0, "must not be 0 or 1")
    if np.any(g <= 0):
        raise InputError("belt_ratio", float(g[g <= 0][0]), "must be > 0")
    if np.any(js < 0):
        raise InputError("servo_inertia", float(js[js < 0][0]), "must be >= 0 kg m^2")


def _rows(omega3, alpha3, torque3, period, revolutions, rho, g, js, w1, eta, rev) -> dict:
    """The figures of :func:`_numpy` for per-design crank arrays (shape (B, n))."""
    n = omega3.shape[1]
    dt = period / n
    kc = np.where(rev, rho, (1.0 - rho) * g)
    w1 = 2.0 * math.pi * revolutions / (period * kc) if w1 is None else w1
    w2, t2, t1 = _motor_torques(omega3, alpha3, torque3, rho[:, None], g[:, None], js[:, None],
                                w1[:, None], eta[:, None], rev[:, None])
    p2 = t2 * w2
    return {
        "servo_torque_min_Nm": t2.min(1), "servo_torque_max_Nm": t2.max(1),
        "servo_torque_rms_Nm": np.sqrt(np.mean(t2 * t2, axis=1)),
        "servo_speed_min_rad_s": w2.min(1), "servo_speed_max_rad_s": w2.max(1),
        "servo_power_min_W": p2.min(1), "servo_power_max_W": p2.max(1),
        "servo_energy_motoring_J": periodic_energies(p2, dt)[0],
        "servo_energy_regenerating_J": periodic_energies(p2, dt)[1],
        "constant_torque_min_Nm": t1.min(1), "constant_torque_max_Nm": t1.max(1),
        "constant_torque_rms_Nm": np.sqrt(np.mean(t1 * t1, axis=1)),
        "constant_power_max_W": np.maximum(t1.max(1) * w1, t1.min(1) * w1),
        "constant_speed_rad_s": w1,
    }
