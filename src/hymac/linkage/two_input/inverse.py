"""Inverse kinematics of a two-input linkage: the servo angle for a prescribed output.

Given the constant-speed input ``q1(t)`` and the output ``u(t)`` (with ``v = u'`` and
``a = u''``), the servo angle solves ``u(q1, q2) = u(t)`` sample by sample, continued from
the previous sample (a second-order Taylor prediction, then Newton's method; a scan of the
servo's full turn with bisection when Newton does not converge).  Differentiating the
constraint once and twice gives the servo speed and acceleration::

    w2 = (v - u_1 w1) / u_2
    a2 = (a - u_1 a1 - u_11 w1^2 - 2 u_12 w1 w2 - u_22 w2^2) / u_2

They are unbounded where ``u_2 = 0`` (the servo cannot move the output: its dead centre);
such samples are refused with a :class:`~hymac.errors.FeasibilityError`, as are outputs the
linkage cannot reach at the given ``q1``.  Where ``u_2`` changes sign between two samples
the solution passes from one branch (``u_2 > 0``) to the other (``u_2 < 0``) through the
servo's dead centre (:func:`branch_crossings`): a passage at the finite speed the motion
gives is followed and reported as a warning naming the interval; a jump between the two
roots that the servo speeds do not account for is refused.  Never crossed silently.

The continuation runs compiled (:mod:`.inverse_kernel`) for the five-bar and the press, with
this module's Python loop as its reference (``method="python"``).
"""

from __future__ import annotations

import math

import numpy as np

from hymac.errors import FeasibilityError, InputError
from hymac.linkage.two_input.motion import TwoInputMotion

__all__ = ["solve_servo", "servo_rates", "branch_crossings", "SCAN_POINTS", "MAX_NEWTON", "JUMP"]

#: Points of the servo-angle scan over one turn when Newton's method fails.
SCAN_POINTS = 1441
#: Newton iterations per sample.
MAX_NEWTON = 40
#: Largest distance of a Newton solution from its prediction before the scan decides. [rad]
JUMP = 0.5


def _arrays(**named):
    out = {}
    shape = None
    for k, v in named.items():
        a = np.asarray(v, float)
        if a.ndim != 1:
            raise InputError(k, a.shape, "must be a 1-D array of samples")
        if not np.all(np.isfinite(a)):
            raise InputError(k, "non-finite", "must be finite")
        if shape is None:
            shape = a.shape
        elif a.shape != shape:
            raise InputError(k, a.shape, f"must have the shape {shape} of t")
        out[k] = a
    return out


def servo_rates(d, v, a, w1, a1):
    """Servo speed and acceleration from the output derivatives ``d`` (an
    :class:`~hymac.linkage.two_input.base.OutputDerivatives`) and the output motion,
    the velocity and acceleration constraints of the module docstring. [rad/s, rad/s^2]"""
    w2 = (v - d.u1 * w1) / d.u2
    a2 = (a - d.u1 * a1 - d.u11 * w1 ** 2 - 2.0 * d.u12 * w1 * w2 - d.u22 * w2 ** 2) / d.u2
    return w2, a2


def _slopes(linkage, q1, q2):
    fast = getattr(linkage, "output_slopes", None)
    if fast is not None:
        return tuple(float(z) for z in fast(q1, q2))
    d = linkage.output_derivatives(q1, q2)
    return float(d.u), float(d.u1), float(d.u2)


def _newton(linkage, q1, target, guess, tol):
    q2 = guess
    for _ in range(MAX_NEWTON):
        u, _, slope = _slopes(linkage, q1, q2)
        f = u - target
        if not math.isfinite(f) or not math.isfinite(slope):
            return None
        if abs(f) <= tol:
            return q2
        if slope == 0.0:
            return None
        q2 += max(-0.3, min(0.3, -f / slope))
    return None


def _scan(linkage, q1, target, guess, tol):
    grid = guess + np.linspace(-math.pi, math.pi, SCAN_POINTS)
    f = linkage.output(np.full_like(grid, q1), grid) - target
    ok = np.isfinite(f)
    change = np.nonzero(ok[:-1] & ok[1:] & (np.sign(f[:-1]) != np.sign(f[1:])))[0]
    if len(change) == 0:
        return None, (float(np.nanmin(f)) + target if ok.any() else None,
                      float(np.nanmax(f)) + target if ok.any() else None)
    roots = []
    for i in change:
        lo, hi, flo = grid[i], grid[i + 1], f[i]
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            fm = float(linkage.output(q1, mid)) - target
            if abs(fm) <= tol or hi - lo < 1e-15:
                break
            if np.sign(fm) == np.sign(flo):
                lo, flo = mid, fm
            else:
                hi = mid
        roots.append(mid)
    roots = np.array(roots)
    return float(roots[np.argmin(np.abs(roots - guess))]), None


def branch_crossings(t, q2, u2, w2, rate_tolerance: float = 0.25) -> list:
    """Sample intervals ``[t_i, t_i+1]`` over which ``du/dq2`` changes sign (the solution
    passes from one branch to the other), each with whether the passage is *consistent*:
    the servo speeds at both ends carry the angle across,
    ``|q2_i+1 - q2_i - (w2_i + w2_i+1) (t_i+1 - t_i) / 2| <= rate_tolerance |q2_i+1 - q2_i|``
    (the trapezoidal rule; a smooth passage at finite speed meets it to ``O(h^3)``, a jump
    between the two roots at the fold does not).

    Returns
    -------
    list of (int, bool)
        ``(i, consistent)`` in time order.
    """
    t, q2, u2, w2 = (np.asarray(z, float) for z in (t, q2, u2, w2))
    out = []
    for i in np.nonzero(np.sign(u2[:-1]) * np.sign(u2[1:]) < 0)[0]:
        i = int(i)
        step = q2[i + 1] - q2[i]
        carried = 0.5 * (w2[i] + w2[i + 1]) * (t[i + 1] - t[i])
        ok = bool(np.isfinite(carried) and abs(step - carried) <= rate_tolerance * abs(step))
        out.append((i, ok))
    return out


def _unreachable(s, i, reach, unit="m"):
    lo, hi = reach
    if unit == "m":
        def out(v):
            return f"{v * 1e3:.6g} mm"
    else:
        def out(v):
            return f"{v:.6g} {unit}"
    span = ("the linkage does not assemble" if lo is None else
            f"over a servo turn the output ranges over [{out(lo)}, {out(hi)}]")
    err = FeasibilityError(
        "motion", f"t = {s['t'][i] * 1e3:.6g} ms",
        f"the output {out(s['u'][i])} cannot be reached with the constant-speed "
        f"input at {s['q1'][i]:.6g} rad ({math.degrees(s['q1'][i]):.6g} deg; {span})")
    # where and what, for the caller that knows the motion's fields (the segment to name)
    err.time, err.reach = float(s["t"][i]), (lo, hi)
    return err


def _continue_python(linkage, s, q2, q2_start, tol):
    """The reference: the continuation sample by sample in Python (module docstring)."""
    n = len(s["t"])
    guess, w_prev = float(q2_start), 0.0
    for i in range(n):
        if i > 0:
            h = s["t"][i] - s["t"][i - 1]
            guess = q2[i - 1] + w_prev * h
        x = _newton(linkage, s["q1"][i], s["u"][i], guess, tol)
        if x is None or (i > 0 and abs(x - guess) > JUMP):
            x, reach = _scan(linkage, s["q1"][i], s["u"][i], guess, tol)
            if x is None:
                raise _unreachable(s, i, reach, getattr(linkage, "output_unit", "m"))
        q2[i] = x
        if i + 1 < n:   # servo speed for the next (first-order) prediction
            _, u1, u2 = _slopes(linkage, s["q1"][i], x)
            w_prev = (s["v"][i] - u1 * s["w1"][i]) / u2 if u2 else 0.0


def _continue_compiled(linkage, s, q2, q2_start, tol):
    """The same continuation in the compiled kernel (:mod:`.inverse_kernel`), the scan of
    the servo's turn in Python where the kernel stops."""
    from hymac.linkage.two_input.compiled import pack
    from hymac.linkage.two_input.inverse_kernel import continue_servo
    prm, _ = pack(linkage)
    n = len(s["t"])
    start, guess = 0, float(q2_start)
    while True:
        start, guess = continue_servo(np.int64(start), guess if start == 0 else 0.0, s["t"],
                                      s["u"], s["v"], s["q1"], s["w1"], float(tol),
                                      np.int64(MAX_NEWTON), float(JUMP), prm, q2)
        if start >= n:
            return
        i = int(start)
        if i == 0:
            guess = float(q2_start)
        x, reach = _scan(linkage, s["q1"][i], s["u"][i], guess, tol)
        if x is None:
            raise _unreachable(s, i, reach, getattr(linkage, "output_unit", "m"))
        q2[i] = x
        start = i + 1
        if start >= n:
            return


def _compiled_form(linkage) -> bool:
    from hymac.linkage.two_input.compiled import packable
    return packable(linkage)


def solve_servo(linkage, t, u, v, a, q1, w1, a1, q2_start: float,
                unit_scale: float = 1.0, method: str = "compiled") -> TwoInputMotion:
    """Servo motion for a prescribed output (module docstring).

    Parameters
    ----------
    linkage : TwoInputLinkage
        Provides ``output`` and ``output_derivatives``.
    t, u, v, a : array_like
        Sample times and the output's position, velocity and acceleration. [s, m, m/s, m/s^2]
    q1, w1, a1 : array_like
        Constant-speed input. [rad, rad/s, rad/s^2]
    q2_start : float
        Servo angle near the wanted solution at the first sample (selects the branch). [rad]
    unit_scale : float
        Size of the output (e.g. the stroke) for the position tolerance ``1e-12 unit_scale``. [m]
    method : str
        ``"compiled"``: the continuation in the compiled kernel of :mod:`.inverse_kernel`
        (the five-bar and the press; other linkages take the Python loop); ``"python"``:
        the Python loop, its reference.  Both give the same servo angles to round-off.

    Returns
    -------
    TwoInputMotion

    Raises
    ------
    FeasibilityError
        When the output cannot be reached, the servo meets its dead centre (``u_2 = 0``)
        or the solution jumps from one branch to the other between two samples
        (:func:`branch_crossings`, not consistent).
    """
    if method not in ("compiled", "python"):
        raise InputError("method", method, "must be 'compiled' or 'python'")
    s = _arrays(t=t, u=u, v=v, a=a, q1=q1, w1=w1, a1=a1)
    n = len(s["t"])
    if n < 2:
        raise InputError("t", n, "must have at least 2 samples")
    tol = 1e-12 * max(unit_scale, float(np.max(np.abs(s["u"]))), 1e-9)
    q2 = np.empty(n)
    if method == "compiled" and _compiled_form(linkage):
        _continue_compiled(linkage, s, q2, q2_start, tol)
    else:
        _continue_python(linkage, s, q2, q2_start, tol)
    d = linkage.output_derivatives(s["q1"], q2)
    scale = np.maximum(np.abs(d.u1), np.abs(d.u2))
    dead = np.abs(d.u2) <= 1e-9 * np.max(scale)
    if np.any(dead):
        i = int(np.argmax(dead))
        raise FeasibilityError(
            "motion", f"t = {s['t'][i] * 1e3:.6g} ms",
            "the servo input meets its dead centre (du/dq2 = 0: the servo cannot move the "
            "output there, its speed would be unbounded); change the phase between the "
            "cranks, the link lengths or the motion")
    w2, a2 = servo_rates(d, s["v"], s["a"], s["w1"], s["a1"])
    warnings = []
    for i, consistent in branch_crossings(s["t"], q2, d.u2, w2):
        where = f"t = {s['t'][i] * 1e3:.6g} ... {s['t'][i + 1] * 1e3:.6g} ms"
        if not consistent:
            raise FeasibilityError(
                "motion", where,
                f"the servo angle jumps from one branch of the solution to the other there "
                f"(du/dq2 changes sign, {d.u2[i]:.3g} -> {d.u2[i + 1]:.3g} m/rad, and the "
                f"servo speeds {w2[i]:.4g}, {w2[i + 1]:.4g} rad/s do not carry it across "
                "the {:.3g} rad step: the servo's dead centre lies between the samples); "
                "take more samples, or change the phase between the cranks, the link lengths "
                "or the motion".format(q2[i + 1] - q2[i]))
        warnings.append(f"the servo passes its dead centre at {where} (du/dq2 changes sign: "
                        "the solution continues on the other branch there, at the speed the "
                        "motion gives; another branch could leave the dead centre too)")
    jumps = np.abs(np.diff(q2))
    step_bound = np.abs(w2[:-1]) * np.diff(s["t"]) * 4 + 1e-9
    if np.any(jumps > np.maximum(step_bound, 0.05)):
        i = int(np.argmax(jumps - step_bound))
        warnings.append(f"the servo angle jumps by {jumps[i]:.3g} rad at t = "
                        f"{s['t'][i] * 1e3:.4g} ms: the solution changed branch")
    return TwoInputMotion(t=s["t"], q1=s["q1"], w1=s["w1"], a1=s["a1"], q2=q2, w2=w2, a2=a2,
                          singular=np.zeros(n, bool), warnings=warnings)
