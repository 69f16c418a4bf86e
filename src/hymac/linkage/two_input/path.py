"""Path following: the output point of a planar two-input linkage kept on a prescribed
closed path, the timing along the path set by the constant-speed crank.

The path is a closed curve ``X(s)``, a periodic cubic spline through the given points,
parametrised by the cumulative chord length ``s`` [m].  With ``q1(t)`` prescribed the
unknowns at each sample are the servo angle ``q2`` and the path position ``s``::

    P(q1, q2) = X(s)                                               (2 equations)
    [P_2  -X'(s)] (q2', s')^T  = -P_1 q1'
    [P_2  -X'(s)] (q2'', s'')^T = X''(s) s'^2 - P_1 q1'' - b(q')

with ``P_k = dP/dq_k`` and ``b(q')`` the velocity-product part of the point's acceleration
(:class:`~hymac.linkage.two_input.base.PlanarTwoInput`).  The 2x2 matrix is singular when
the servo can move the point only along the path (``P_2`` parallel to ``X'``): there it
cannot hold the point on the path, and the sample is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from hymac.errors import FeasibilityError, InputError
from hymac.linkage.two_input.motion import TwoInputMotion

__all__ = ["ClosedPath", "PathMotion", "PathSpec", "follow_path", "MAX_PATH_POINTS",
           "MAX_HALVINGS", "JUMP"]

MAX_PATH_POINTS = 100000
#: Newton iterations per point.
MAX_NEWTON = 50
#: Most halvings of a sample interval in the continuation.
MAX_HALVINGS = 30
#: Largest distance of a solution from its prediction before the step is halved. [rad]
JUMP = 0.3
SINGULAR_KINDS = {
    "inverse_servo": "type I: the servo crank in line with coupler 2, it cannot move the point",
    "direct": "type II: the couplers aligned, the point is not held",
    "point": "dP/dq loses rank: both inputs move the point along one line, the servo "
             "along the path",
    "tangent": "the servo moves the point only along the path there",
}


@dataclass(frozen=True)
class ClosedPath:
    """A closed path through ``points`` (shape ``(n, 2)``, n >= 4, the last point not
    repeating the first), as a periodic cubic spline in the chord length. [m]"""

    points: np.ndarray

    def __post_init__(self):
        p = np.asarray(self.points, float)
        if p.ndim != 2 or p.shape[1] != 2 or not 4 <= len(p) <= MAX_PATH_POINTS:
            raise InputError("path", p.shape, f"must be 4 ... {MAX_PATH_POINTS} points [x, y]")
        if not np.all(np.isfinite(p)):
            raise InputError("path", "non-finite", "points must be finite")
        seg = np.hypot(*np.diff(np.vstack([p, p[:1]]), axis=0).T)
        if np.any(seg <= 0):
            raise InputError("path", int(np.argmin(seg)), "consecutive points must differ")
        s = np.concatenate([[0.0], np.cumsum(seg)])
        closed = np.vstack([p, p[:1]])
        object.__setattr__(self, "_spline", CubicSpline(s, closed, bc_type="periodic"))
        object.__setattr__(self, "length", float(s[-1]))

    def at(self, s, order: int = 0) -> np.ndarray:
        """``X(s)`` or its ``order``-th derivative by ``s``, shape ``(2, ...)``."""
        return np.moveaxis(self._spline(np.asarray(s, float), order), -1, 0)

    def nearest(self, xy) -> float:
        """Chord-length parameter of the path point nearest ``xy``. [m]"""
        s = np.linspace(0.0, self.length, 2001)
        d = self.at(s) - np.asarray(xy, float).reshape(2, 1)
        return float(s[np.argmin(np.hypot(*d))])


@dataclass(frozen=True)
class PathSpec:
    """A designed path of the output point: the path, the cycle it is run in and where the
    cranks start (the analysis follows it with :func:`follow_path`).

    Parameters
    ----------
    name : str
    path : ClosedPath
    period : float
        Cycle time: the constant-speed crank turns once a period unless ``constant_speed``
        gives its motor speed. [s]
    constant_speed : float or None
        Constant-speed motor speed (crank speed times the reduction). [rad/s]
    crank1_start, crank2_start : float or None
        Crank angles at the first sample (None: the machine's); the servo's is the start of
        the search for the point on the path and so picks the branch. [rad]
    allow_branch_change : bool
        Follow the path through a type-I singular configuration onto the servo's other
        branch (named in a warning); False (default): the path is refused there
        (:func:`follow_path`).
    """

    name: str
    path: ClosedPath
    period: float
    constant_speed: float | None = None
    crank1_start: float | None = None
    crank2_start: float | None = None
    allow_branch_change: bool = False

    def __post_init__(self):
        if not (math.isfinite(self.period) and self.period > 0):
            raise InputError("period", self.period, "must be > 0 s")
        if not isinstance(self.allow_branch_change, bool):
            raise InputError("allow_branch_change", self.allow_branch_change,
                             "must be true or false")
        if self.constant_speed is not None and not (math.isfinite(self.constant_speed)
                                                    and self.constant_speed > 0):
            raise InputError("constant_speed", self.constant_speed, "must be > 0 rad/s")


@dataclass(frozen=True)
class PathMotion:
    """Input motion that keeps the output point on a path.

    Attributes
    ----------
    motion : TwoInputMotion
    s, s_dot, s_ddot : ndarray
        Path position (chord length, unwrapped), speed and acceleration along it.
        [m, m/s, m/s^2]
    """

    motion: TwoInputMotion
    s: np.ndarray
    s_dot: np.ndarray
    s_ddot: np.ndarray


def _solve(a, b, rhs):
    det = a[0] * b[1] - a[1] * b[0]
    return (rhs[0] * b[1] - rhs[1] * b[0]) / det, (a[0] * rhs[1] - a[1] * rhs[0]) / det, det


def _point(linkage, path, q1, x, sv, tolerance):
    """Newton's method for ``P(q1, q2) = X(s)`` from ``(x, sv)``: ``(q2, s, sine)`` or
    None (no convergence, the linkage does not assemble, a singular matrix).  ``sine`` is
    the Jacobian's determinant over ``|P_2| |X'|``: the sine of the angle between the
    servo's direction of the point and the path tangent (0: rank loss)."""
    name = linkage.output_point
    for _ in range(MAX_NEWTON):
        st = linkage.state(q1, x, 0.0, 1.0, 0.0, 0.0).points[name]
        r = st[0] - path.at(sv)
        if not np.all(np.isfinite(r)):
            return None
        tangent = path.at(sv, 1)
        done = math.hypot(*r) <= tolerance
        if not done:
            dx, ds, det = _solve(st[1], -tangent, -r)
            if det == 0.0 or not (math.isfinite(dx) and math.isfinite(ds)):
                return None
            x += max(-0.3, min(0.3, float(dx)))
            sv += float(ds)
            if abs(dx) < 1e-13 and abs(ds) < 1e-13 * path.length:   # at round-off
                st = linkage.state(q1, x, 0.0, 1.0, 0.0, 0.0).points[name]
                r = st[0] - path.at(sv)
                if not (math.hypot(*r) <= max(tolerance, 1e-9 * path.length)):
                    return None
                tangent = path.at(sv, 1)
                done = True
        if done:
            det = float(st[1][0] * -tangent[1] - st[1][1] * -tangent[0])
            scale = math.hypot(*st[1]) * math.hypot(*tangent)
            return x, sv, det / scale if scale > 0 else 0.0
    return None


def _rates(linkage, path, q1, x, sv, w1):
    """``(q2', s')`` at a point on the path (the velocity equations of the module
    docstring)."""
    name = linkage.output_point
    p2 = linkage.state(q1, x, 0.0, 1.0, 0.0, 0.0).points[name][1]
    p1 = linkage.state(q1, x, 1.0, 0.0, 0.0, 0.0).points[name][1]
    wq, ws, _ = _solve(p2, -path.at(sv, 1), -p1 * w1)
    return float(wq), float(ws)


def _kind(linkage, q1, q2) -> str:
    """Which rank loss a configuration of a planar two-input linkage is near."""
    loop = getattr(linkage, "loop_jacobians", None)
    if loop is not None:
        j = loop(q1, q2)
        measures = {"inverse_servo": abs(float(j.inverse_servo)),
                    "direct": abs(float(j.direct))}
        kind = min(measures, key=measures.get)
        if measures[kind] < 1e-3:
            return SINGULAR_KINDS[kind]
    name = linkage.output_point
    p1 = linkage.state(q1, q2, 1.0, 0.0, 0.0, 0.0).points[name][1]
    p2 = linkage.state(q1, q2, 0.0, 1.0, 0.0, 0.0).points[name][1]
    scale = math.hypot(*p1) * math.hypot(*p2)
    if scale > 0 and abs(float(p1[0] * p2[1] - p1[1] * p2[0])) < 1e-2 * scale:
        return SINGULAR_KINDS["point"]
    return SINGULAR_KINDS["tangent"]


def _singular(field, t, linkage, q1, q2, sine):
    return FeasibilityError(
        field, f"t = {t * 1e3:.6g} ms",
        f"the path passes through a singular configuration there ({_kind(linkage, q1, q2)}; "
        f"|sin| of the angle between the servo's direction of the point and the path "
        f"falls to {abs(sine):.2g}): the servo cannot keep the point on the path through "
        "it; move the path away from it, or change the servo crank or its start")


def _crossing(linkage, path, t, q1, k, left, right, tolerance):
    """``(time, kind)`` of the sign change of the sine between two solved points
    ``(t, q2, s, sine)`` of the interval after sample ``k``, by bisection in time (each
    point solved from the linear interpolation of its neighbours; 30 halvings, or until a
    point cannot be solved: then the interpolated zero of the sine)."""
    span = t[k + 1] - t[k]
    for _ in range(30):
        (ta, xa, sa, fa), (tb, xb, sb, fb) = left, right
        tm = 0.5 * (ta + tb)
        q1m = q1[k] + (tm - t[k]) / span * (q1[k + 1] - q1[k])
        got = _point(linkage, path, q1m, 0.5 * (xa + xb), 0.5 * (sa + sb), tolerance)
        if got is None or abs(got[0] - 0.5 * (xa + xb)) > abs(xb - xa) + 1e-12:
            break
        if got[2] == 0.0:
            left = right = (tm,) + tuple(got)
            break
        if got[2] * fa < 0.0:
            right = (tm,) + tuple(got)
        else:
            left = (tm,) + tuple(got)
    (ta, xa, sa, fa), (tb, xb, sb, fb) = left, right
    w = abs(fa) / (abs(fa) + abs(fb)) if abs(fa) + abs(fb) > 0 else 0.5
    te, xe = ta + w * (tb - ta), xa + w * (xb - xa)
    return te, _kind(linkage, q1[k] + (te - t[k]) / span * (q1[k + 1] - q1[k]), xe)


def _advance(linkage, path, field, t, q1, w1, k, start, wq, ws, tolerance, events):
    """Continue the solution from sample ``k`` (``start = (q2, s, sine)``, rates ``wq, ws``)
    to sample ``k + 1`` with step halving (:func:`follow_path`); ``(q2, s, sine, q2', s')``
    there.  A step over which the sine changes sign is a passage through a rank loss of
    the Jacobian: its ``(time, kind)`` (:func:`_crossing`) is appended to ``events``."""
    xp, sp, sinp = start
    tp, t_to = t[k], t[k + 1]
    span = t_to - tp
    finest = span * 2.0 ** -MAX_HALVINGS
    dt = span
    while tp < t_to:
        dt = min(dt, t_to - tp)
        tn = t_to if tp + dt >= t_to - 1e-15 * span else tp + dt
        f = (tn - t[k]) / span
        q1n, w1n = q1[k] + f * (q1[k + 1] - q1[k]), w1[k] + f * (w1[k + 1] - w1[k])
        pred = xp + wq * (tn - tp), sp + ws * (tn - tp)
        got = _point(linkage, path, q1n, pred[0], pred[1], tolerance)
        if got is None or abs(got[0] - pred[0]) > JUMP:
            if dt <= finest:
                if abs(sinp) < 1e-3:
                    raise _singular(field, tp, linkage, q1n, xp, sinp)
                raise FeasibilityError(field, f"t = {tn * 1e3:.6g} ms",
                                       "the output point cannot be kept on the path "
                                       "(Newton's method did not converge)")
            dt *= 0.5
            continue
        if got[2] * sinp < 0.0:
            events.append(_crossing(linkage, path, t, q1, k, (tp, xp, sp, sinp),
                                    (tn,) + tuple(got), tolerance))
        tp, (xp, sp, sinp) = tn, got
        wq, ws = _rates(linkage, path, q1n, xp, sp, w1n)
        dt = min(2.0 * dt, span)
    return xp, sp, sinp, wq, ws


def _branch_change(field, te, kind):
    return FeasibilityError(
        field, f"t = {te * 1e3:.6g} ms",
        f"the path passes through a singular configuration there ({kind}): past it the "
        "servo crank would go on with the other branch (its side of coupler 2 flips), not "
        "the one chosen by crank2_start, so the path is not traceable on that branch beyond "
        "this point; move the path away from it, or allow the change of branch "
        "(allow_branch_change = true)")


def follow_path(linkage, path: ClosedPath, t, q1, w1, a1, q2_start: float,
                tolerance: float = 1e-12, name: str | None = None,
                allow_branch_change: bool = False) -> PathMotion:
    """Servo motion that keeps ``linkage``'s output point on ``path`` (module docstring).

    Continuation sample by sample: a first-order prediction of ``(q2, s)`` from the rates,
    Newton's method, and where that fails -- no convergence, or a solution farther than
    :data:`JUMP` from the prediction (near a singular configuration the rates and so the
    prediction degrade) -- the step is halved (down to ``2^-MAX_HALVINGS`` of the sample
    interval, the constant-speed crank interpolated linearly): a passage *near* a singular
    configuration is followed.  Where the sine of the Jacobian ``[P_2, -X']`` (the angle
    between the servo's direction of the point and the path tangent) changes sign over a
    step the solution passes *through* a rank loss: it is followed and reported in
    ``motion.warnings`` with its time and kind -- except a type-I singular configuration
    (the servo crank in line with coupler 2), past which the servo would be on its other
    branch: there the path is refused, naming the time and why, unless
    ``allow_branch_change`` (then it is followed onto the other branch and the warning
    says so); where the continuation fails at the finest step next to a small sine the
    path is refused with the time and the kind.

    Parameters
    ----------
    linkage : PlanarTwoInput
        Its ``output_point`` is the point that follows the path.
    path : ClosedPath
    t, q1, w1, a1 : array_like
        Samples and the constant-speed crank's motion. [s, rad, rad/s, rad/s^2]
    q2_start : float
        Servo angle near the solution at the first sample (selects the branch). [rad]
    tolerance : float
        Distance from the path at which Newton's method stops (or when its steps reach
        round-off; a point farther than ``1e-9`` path lengths is refused). [m]
    name : str or None
        The path's key, for the error's field (``paths.NAME``; None: ``path``).
    allow_branch_change : bool
        Follow a passage through a type-I singular configuration onto the servo's other
        branch (a warning) instead of refusing the path there.

    Raises
    ------
    FeasibilityError
        Where the point cannot be kept on the path (the time named): the linkage does not
        assemble on the way, the path passes through a singular configuration (the kind
        named: the servo crank in line with coupler 2, the couplers aligned, or the
        servo moving the point along the path), Newton's method fails at the finest step,
        or (without ``allow_branch_change``) the path takes the servo through a type-I
        singular configuration onto its other branch.
    """
    t, q1, w1, a1 = (np.asarray(z, float) for z in (t, q1, w1, a1))
    n = len(t)
    if n < 2 or not (q1.shape == w1.shape == a1.shape == t.shape):
        raise InputError("t", t.shape, "t, q1, w1, a1 must be 1-D arrays of one length >= 2")
    field = "path" if name is None else f"paths.{name}"
    out = linkage.output_point
    q2 = np.empty(n)
    s = np.empty(n)
    sines = np.empty(n)
    x = float(q2_start)
    p0 = linkage.state(q1[0], x).points[out][0]
    if not np.all(np.isfinite(p0)):
        raise InputError("q2_start", q2_start, "the linkage does not assemble there")
    first = _point(linkage, path, q1[0], x, path.nearest(p0), tolerance)
    if first is None:
        raise FeasibilityError(field, f"t = {t[0] * 1e3:.6g} ms",
                               "the output point cannot be put on the path at the start")
    q2[0], s[0], sines[0] = first
    wq, ws = _rates(linkage, path, q1[0], q2[0], s[0], w1[0])
    events = []
    for i in range(1, n):
        q2[i], s[i], sines[i], wq, ws = _advance(linkage, path, field, t, q1, w1, i - 1,
                                                 (q2[i - 1], s[i - 1], sines[i - 1]), wq, ws,
                                                 tolerance, events)
        if not allow_branch_change:
            for te, kind in events:
                if kind == SINGULAR_KINDS["inverse_servo"]:
                    raise _branch_change(field, te, kind)
    warnings = [f"the path passes through a singular configuration at t = {te * 1e3:.6g} ms "
                f"({kind}): the Jacobian [dP/dq2, -dX/ds] loses rank there and the servo "
                "passes it at the finite speed the path gives (its acceleration, and so the torques, "
                "computed next to it are ill-conditioned: 0/0 in [dP/dq2, -dX/ds], they grow "
                "as samples come closer)"
                + ("; past it the servo crank is on its other branch (allow_branch_change)"
                   if kind == SINGULAR_KINDS["inverse_servo"] else "")
                for te, kind in events]
    # rates on all samples
    s1 = linkage.state(q1, q2, np.ones(n), np.zeros(n), 0 * q1, 0 * q1).points[out][1]
    s2 = linkage.state(q1, q2, np.zeros(n), np.ones(n), 0 * q1, 0 * q1).points[out][1]
    xd = path.at(s, 1)
    w2, sd, det = _solve(s2, -xd, -s1 * w1)
    b = linkage.state(q1, q2, w1, w2, 0 * q1, 0 * q1).points[out][2]   # q'' = 0
    rhs = path.at(s, 2) * sd ** 2 - s1 * a1 - b
    a2, sdd, _ = _solve(s2, -xd, rhs)
    motion = TwoInputMotion(t, q1, w1, a1, q2, w2, a2, np.zeros(n, bool), warnings=warnings)
    return PathMotion(motion, s, sd, sdd)
