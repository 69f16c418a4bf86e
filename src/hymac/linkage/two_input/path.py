"""Path following: the output point of a planar two-input linkage kept on a prescribed
closed path, the timing along the path set by the constant-speed crank.

The path is a closed curve ``X(s)``, a periodic quintic spline through the given points
(a cubic with ``degree = 3``), parametrised by the cumulative chord length ``s`` [m]
(:class:`ClosedPath`: quintic by default, not cubic, because the servo's acceleration
takes the path's curvature, which the rank losses amplify).  With ``q1(t)`` prescribed the
unknowns at each sample are the servo angle ``q2`` and the path position ``s``::

    P(q1, q2) = X(s)                                               (2 equations)
    [P_2  -X'(s)] (q2', s')^T  = -P_1 q1'
    [P_2  -X'(s)] (q2'', s'')^T = X''(s) s'^2 - P_1 q1'' - b(q')

with ``P_k = dP/dq_k`` and ``b(q')`` the velocity-product part of the point's acceleration
(:class:`~hymac.linkage.two_input.base.PlanarTwoInput`).  The 2x2 matrix is singular when
the servo can move the point only along the path (``P_2`` parallel to ``X'``, or
``P_2 = 0``).  Where the solution folds back there, the path is refused; where the path
takes the servo *through* it at a finite speed (the solution is smooth, the systems are
0/0 there), the rates and accelerations next to it are taken from a smooth fit of the
solution on both sides (:mod:`.passage`), so that they and the peaks converge with the
sample count, and a warning names the passage.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.interpolate import PPoly, make_interp_spline

from hymac.errors import FeasibilityError, InputError
from hymac.linkage.two_input.motion import TwoInputMotion
from hymac.linkage.two_input.passage import (NODE_OFFSETS, RHO_CORE, conditioning,
                                            core_half_width, fit_passage)
from hymac.linkage.two_input.path_shape import check_shape
from hymac.units import MAX_MAGNITUDE

__all__ = ["ClosedPath", "PathMotion", "PathSpec", "follow_path", "MAX_PATH_POINTS",
           "PATH_DEGREE", "MAX_HALVINGS", "JUMP", "S_JUMP", "checked_points", "OPEN_GAP",
           "SPIKE", "check_spikes", "PATH_DEGREES", "checked_degree"]

MAX_PATH_POINTS = 100000
#: Newton iterations per point.
MAX_NEWTON = 50
#: Most halvings of a sample interval in the continuation.
MAX_HALVINGS = 30
#: Largest distance of a solution from its prediction before the step is halved. [rad]
JUMP = 0.3
#: Largest distance along the path of a solution from its prediction, as a share of the
#: path's length, before the step is halved: Newton's method may otherwise land on another
#: stretch of the path (a spike or a loop of the spline the point cannot reach) and the
#: follower would skip the stretch between.
S_JUMP = 0.05
#: The servo's leverage across the path (:func:`_lever`) below which a continuation that
#: fails is reported as a fold at a singular configuration.
FOLD_LEVER = 0.05
SINGULAR_KINDS = {
    "inverse_servo": "type I: the servo crank in line with coupler 2, it cannot move the point",
    "direct": "type II: the couplers aligned, the point is not held",
    "point": "dP/dq loses rank: both inputs move the point along one line, the servo "
             "along the path",
    "tangent": "the servo moves the point only along the path there",
}


#: The closing gap (last point back to the first), as a multiple of the largest spacing
#: between the other consecutive points, above which a path is open, not closed: a periodic
#: spline drawn over a chord five times longer than any interval the points give is a
#: stretch the points do not describe (a half loop given as a closed path: ~170 times).
OPEN_GAP = 5.0


def checked_points(points, where=None):
    """The points of a closed path, checked: ``(n, 2)`` finite values, a closing point that
    repeats the first dropped (a common habit: the path is closed by the spline anyway),
    then 4 ... :data:`MAX_PATH_POINTS` points, no point repeating the one before it, and
    no closing gap above :data:`OPEN_GAP` times the largest other spacing (an open path),
    every coordinate within :data:`hymac.units.MAX_MAGNITUDE` and the chord length
    ``s_k = sum |p_j+1 - p_j|`` (the spline's parameter) strictly increasing in floating
    point: a spacing below the round-off of the length so far (a far outlier beside points
    a few mm apart) would make two knots one.

    Parameters
    ----------
    points : array_like
        ``[x, y]`` rows. [m]
    where : sequence of str, optional
        How the user names each point (``"path.csv, line 12"``, ``"points[3]"``), for the
        errors; default ``"point k"`` (from 1).

    Returns
    -------
    ndarray
        The points, shape ``(n, 2)``, the repeated closing point dropped. [m]

    Raises
    ------
    InputError
        Field ``"path"``, the value the offending point(s) as named by ``where``.
    """
    p = np.asarray(points, float)
    n = len(p) if p.ndim >= 1 else 0
    where = list(where) if where is not None else [f"point {k + 1}" for k in range(n)]
    if p.ndim != 2 or (n and p.shape[1] != 2):
        raise InputError("path", f"{n} rows of {p.shape[1:] or 'scalars'}",
                         "must be rows of two numbers [x, y]")
    if not np.all(np.isfinite(p)):
        raise InputError("path", where[int(np.argmin(np.all(np.isfinite(p), axis=1)))],
                         "points must be finite")
    big = np.abs(p) > MAX_MAGNITUDE
    if np.any(big):
        k = int(np.argmax(np.any(big, axis=1)))
        raise InputError("path", where[k], f"is beyond any machine (|x| or |y| > "
                         f"{MAX_MAGNITUDE:g} m): its distances would overflow double precision")
    if n >= 2 and np.array_equal(p[-1], p[0]):
        p, where, n = p[:-1], where[:-1], n - 1          # the closing point: the spline's
    if not 4 <= n <= MAX_PATH_POINTS:
        raise InputError("path", f"{n} points", f"must be 4 ... {MAX_PATH_POINTS} points "
                         "[x, y] of a closed path (a closing point repeating the first is "
                         "dropped, not counted)")
    seg = np.hypot(*np.diff(p, axis=0).T)
    if np.any(seg <= 0):
        k = int(np.argmin(seg))
        raise InputError("path", where[k + 1], f"repeats the point before it ({where[k]}): "
                         "consecutive points must differ; drop the repeated point")
    closing = float(np.hypot(*(p[0] - p[-1])))
    s_knots = np.cumsum(np.concatenate([[0.0], seg, [closing]]))
    stuck = np.diff(s_knots) <= 0
    if np.any(stuck):
        k = int(np.argmax(stuck))                # segment k: point k -> k + 1 (mod n)
        step = float(np.hypot(*(p[(k + 1) % n] - p[k])))
        raise InputError("path", where[(k + 1) % n], f"the length along the path stops "
                         f"increasing there: its {step:.3g} m from {where[k]} is below the "
                         f"round-off of the length so far, {s_knots[k]:.3g} m (a far outlier "
                         "among the points?): the points of a path must lie within a "
                         "machine's reach of each other")
    gap = float(np.hypot(*(p[-1] - p[0])))
    if gap > OPEN_GAP * float(np.max(seg)):
        raise InputError("path", f"{where[-1]} -> {where[0]}", f"the path is open: the gap "
                         f"from its last point back to its first is {gap * 1e3:.4g} mm, "
                         f"{gap / np.max(seg):.3g} times the largest spacing of its other "
                         f"points ({np.max(seg) * 1e3:.4g} mm); a closed path's points go "
                         "all the way round (the spline would draw the closing stretch "
                         "itself): give the points of the rest of the path")
    return p


#: A point is a spike (a stray point) when both its segments are longer than this many
#: times the median spacing of the path's points and than the distance between its two
#: neighbours: the path runs out to it and straight back.
SPIKE = 10.0


def check_spikes(points, where=None) -> None:
    """Refuse a stray point of a closed path (:data:`SPIKE`): the spline through it would
    make a narrow loop out and back that the drawing of the path never meant.

    Parameters
    ----------
    points : ndarray
        Checked points (:func:`checked_points`), shape ``(n, 2)``. [m]
    where : sequence of str, optional
        How the user names each point, as for :func:`checked_points`.

    Raises
    ------
    InputError
        Field ``"path"``, the value the stray point as named by ``where``.
    """
    p = np.asarray(points, float)
    n = len(p)
    where = list(where) if where is not None else [f"point {k + 1}" for k in range(n)]
    before = np.hypot(*(p - np.roll(p, 1, axis=0)).T)          # k-1 -> k
    after = np.roll(before, -1)                                 # k -> k+1
    across = np.hypot(*(np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)).T)
    spacing = float(np.median(before))
    short = np.minimum(before, after)
    spike = (short > SPIKE * spacing) & (short > SPIKE * across)
    if np.any(spike):
        k = int(np.argmax(np.where(spike, short, -1.0)))
        raise InputError("path", where[k], f"the point ({p[k, 0] * 1e3:.6g}, "
                         f"{p[k, 1] * 1e3:.6g}) mm is a spike: {short[k] * 1e3:.4g} mm or more "
                         f"from its neighbours ({where[k - 1]}, {where[(k + 1) % n]}), which "
                         f"lie {across[k] * 1e3:.4g} mm apart, with the path's points "
                         f"{spacing * 1e3:.4g} mm apart (median): a stray point? (more than "
                         f"{SPIKE:g} times both); correct or drop it")


#: Degree of the path's spline by default (:class:`ClosedPath`).
PATH_DEGREE = 5
#: The degrees a path's spline may have: odd (a periodic interpolating spline of even
#: degree has its knots between the points), at least cubic (the servo's acceleration takes
#: the path's second derivative, continuous only from degree 3), at most quintic (a degree-7
#: spline gains nothing on the bundled example: its points' 12 printed digits).
PATH_DEGREES = (3, 5)


def checked_degree(value, field: str = "degree") -> int:
    """The degree of a path's spline, checked: a whole number in :data:`PATH_DEGREES`.

    Raises
    ------
    InputError
        Field ``field``, the value as given.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
            or int(value) not in PATH_DEGREES:
        raise InputError(field, value, "must be 3 (a cubic spline) or 5 (a quintic, the "
                         "default): the degree of the periodic spline through the path's "
                         "points, a whole number")
    return int(value)


def _periodic_pieces(s, closed, degree: int = PATH_DEGREE):
    """The periodic interpolating spline of degree ``degree`` through ``closed``
    (rows, the last repeating the first) at ``s``, as piecewise polynomials on the
    intervals of ``s``, periodic outside ``[s_0, s_n]``.  Local polynomials rather than
    the B-spline form: a B-spline's second derivative sums terms ``~ 1/h^2`` that cancel,
    its round-off ``~1e-10`` of the curvature, which the rates near a rank loss amplify
    (measured: the servo's acceleration off by 2e-9 of its peak from one re-evaluation
    to the next, 15 ms from a passage); the pieces' own coefficients keep it at ``1e-16``."""
    spline = make_interp_spline(s, closed, k=degree, bc_type="periodic")
    pieces = [PPoly.from_spline((spline.t, spline.c[:, j], spline.k)) for j in range(2)]
    x = pieces[0].x
    keep = np.nonzero((x[:-1] >= s[0]) & (x[:-1] < s[-1]))[0]
    c = np.stack([pp.c[:, keep] for pp in pieces], axis=-1)
    return PPoly(c, np.append(x[keep], s[-1]), extrapolate="periodic")


@dataclass(frozen=True)
class ClosedPath:
    """A closed path through ``points`` (shape ``(n, 2)``, n >= 4; a last point repeating
    the first is dropped, :func:`checked_points`), as a periodic spline of degree
    ``degree`` (default :data:`PATH_DEGREE`, quintic; 3, a cubic, is the other of
    :data:`PATH_DEGREES`) in the chord length. [m]

    Why quintic: the servo's acceleration takes the path's second derivative ``X''`` (the
    acceleration equations of the module docstring), and near a rank loss of ``[P_2, -X']``
    its error is amplified by the Jacobian's inverse.  A cubic spline's ``X''`` is off by
    ``O(h^2)`` (``h`` the point spacing), varying knot to knot: on the bundled example
    (1000 points of a closed-form curve) the servo's acceleration was off by up to 4.2
    rad/s^2 around the passage at 59.2 ms and 1.4 rad/s^2 up to 10 ms from it, a zigzag at
    the knots' rhythm that does not shrink with the sample count.  The quintic's is off by
    ``O(h^4)``: 0.016 rad/s^2 over the whole cycle (measured, 360 and 1440 samples,
    tests/linkage/two_input/test_path_rates.py), its third derivative continuous (the torques'
    slopes do not kink at the points).  A degree-7 spline gains nothing more there (0.015:
    the points' 12 printed digits).  Between sparse points, or at a sharp turn of their
    polygon, a quintic overshoots: a spline that turns back between two points (a loop or
    cusp) or leaves their polygon's neighbourhood is refused naming the two points
    (:func:`~hymac.linkage.two_input.path_shape.check_shape`)."""

    points: np.ndarray
    #: How the user names each point (``"path.csv, line 12"``), for the errors of
    #: :func:`checked_points` and :func:`~hymac.linkage.two_input.path_shape.check_shape`;
    #: None: ``"point k"``.
    where: tuple | None = field(default=None, compare=False, repr=False)
    #: The spline's degree (:data:`PATH_DEGREES`; :func:`checked_degree`).
    degree: int = PATH_DEGREE

    def __post_init__(self):
        object.__setattr__(self, "degree", checked_degree(self.degree))
        p = checked_points(self.points, self.where)
        object.__setattr__(self, "points", p)
        seg = np.hypot(*np.diff(np.vstack([p, p[:1]]), axis=0).T)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        closed = np.vstack([p, p[:1]])
        object.__setattr__(self, "_spline", _periodic_pieces(s, closed, self.degree))
        object.__setattr__(self, "_s", s)
        object.__setattr__(self, "length", float(s[-1]))
        # a spline that turns back or leaves its points' polygon is refused (overshoot),
        # a moderate overshoot warned of (the analysis' warnings)
        object.__setattr__(self, "shape_warnings", tuple(check_shape(
            self, None if self.where is None else list(self.where)[:len(p)])))

    @property
    def knots(self) -> np.ndarray:
        """The spline's knots, the chord length at each point ``[0, L)``: its highest
        derivative steps there (:mod:`.path_follower`). [m]"""
        return np.asarray(self._s[:-1], float)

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
    passages : tuple of PassageFit
        The fits through the passages of rank losses (:mod:`.passage`) that replaced the
        rates next to them.
    unrepaired : tuple of float
        The passages whose rates no smooth fit replaced (none could be made, or the two
        sides do not join at a finite acceleration): the rates next to them are
        ill-conditioned (0/0). [s]
    """

    motion: TwoInputMotion
    s: np.ndarray
    s_dot: np.ndarray
    s_ddot: np.ndarray
    passages: tuple = ()
    unrepaired: tuple = ()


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


def _lever(linkage, path, q1, q2, s) -> float:
    """The servo's leverage on the point across the path, ``|P_2 x X'| / |X'|``, over the
    inputs' leverage ``sqrt(|P_1|^2 + |P_2|^2)`` [-]: 0 at a rank loss of the Jacobian
    ``[P_2, -X']`` of either kind."""
    name = linkage.output_point
    p1 = linkage.state(q1, q2, 1.0, 0.0, 0.0, 0.0).points[name][1]
    p2 = linkage.state(q1, q2, 0.0, 1.0, 0.0, 0.0).points[name][1]
    tangent = path.at(s, 1)
    scale = math.hypot(*tangent) * math.hypot(math.hypot(*p1), math.hypot(*p2))
    cross = abs(float(p2[0] * tangent[1] - p2[1] * tangent[0]))
    return cross / scale if scale > 0 else 0.0


def _singular(field, t, linkage, q1, q2, sine, lever):
    return FeasibilityError(
        field, f"t = {t * 1e3:.6g} ms",
        f"the path passes through a singular configuration there ({_kind(linkage, q1, q2)}; "
        f"|sin| of the angle between the servo's direction of the point and the path "
        f"{abs(sine):.2g}, the servo's leverage across the path {lever:.2g} of the "
        "inputs'): the solution folds back there, the servo cannot keep "
        "the point on the path through it (not at a finite speed, nor at a finite "
        "acceleration); move the path away from it, or change the servo crank or its start")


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
        skipped = got is not None and abs(got[1] - pred[1]) > S_JUMP * path.length
        if got is None or abs(got[0] - pred[0]) > JUMP or skipped:
            if dt <= finest:
                lever = _lever(linkage, path, q1n, xp, sp)
                if abs(sinp) < 1e-3 or lever < FOLD_LEVER:
                    raise _singular(field, tp, linkage, q1n, xp, sinp, lever)
                if skipped:
                    raise FeasibilityError(
                        field, f"t = {tn * 1e3:.6g} ms",
                        f"the output point cannot follow the path on from s = {sp:.6g} m "
                        f"(path length {path.length:.6g} m): the nearest solution lies "
                        f"{got[1] - pred[1]:+.6g} m along the path, a stretch the point "
                        "would skip (a spike or loop of the path through its points that "
                        "the linkage cannot reach; check the points file near there)")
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


def _derivatives(linkage, path, q1, q2, s, w1, a1):
    """``(q2', s', q2'', s'', P_2, X')`` at solved points (arrays; the velocity and
    acceleration equations of the module docstring)."""
    out = linkage.output_point
    one, zero = np.ones_like(q1), np.zeros_like(q1)
    p1 = linkage.state(q1, q2, one, zero, zero, zero).points[out][1]
    p2 = linkage.state(q1, q2, zero, one, zero, zero).points[out][1]
    xd = path.at(s, 1)
    w2, sd, _ = _solve(p2, -xd, -p1 * w1)
    b = linkage.state(q1, q2, w1, w2, zero, zero).points[out][2]   # q'' = 0
    a2, sdd, _ = _solve(p2, -xd, path.at(s, 2) * sd ** 2 - p1 * a1 - b)
    return w2, sd, a2, sdd, p2, xd


def _polish(linkage, path, q1, q2, s, steps: int = 3):
    """Newton's steps on all samples at once past the continuation's tolerance, each kept
    only where it lowers the distance from the path (near a rank loss the tolerance
    ``1e-12`` m over a small singular value leaves the angle off by more than round-off)."""
    out = linkage.output_point
    q2, s = q2.copy(), s.copy()
    st = linkage.state(q1, q2, 1.0 + 0 * q1, 0 * q1).points[out]
    for _ in range(steps):
        p2 = linkage.state(q1, q2, 0 * q1, 1.0 + 0 * q1).points[out][1]
        r = st[0] - path.at(s)
        with np.errstate(divide="ignore", invalid="ignore"):
            dx, ds, _ = _solve(p2, -path.at(s, 1), -r)
        ok = np.isfinite(dx) & np.isfinite(ds) & (np.abs(dx) < 1e-6) \
            & (np.abs(ds) < 1e-6 * path.length)
        x_new, s_new = np.where(ok, q2 + np.where(ok, dx, 0.0), q2), \
            np.where(ok, s + np.where(ok, ds, 0.0), s)
        st_new = linkage.state(q1, x_new, 1.0 + 0 * q1, 0 * q1).points[out]
        better = ok & (np.hypot(*(st_new[0] - path.at(s_new))) < np.hypot(*r))
        q2, s = np.where(better, x_new, q2), np.where(better, s_new, s)
        st = tuple(np.where(better, a, b) for a, b in zip(st_new, st))
    return q2, s


def _crank_at(t, q1, w1, a1, tq):
    """``(q1, q1', q1'')`` at ``tq`` between the samples: the cubic Hermite interpolant of
    ``(q1, q1')`` (exact for a constant speed) and ``q1''`` linear."""
    j = min(max(int(np.searchsorted(t, tq)) - 1, 0), len(t) - 2)
    h = t[j + 1] - t[j]
    x = (tq - t[j]) / h
    h00, h10, h01, h11 = 2 * x ** 3 - 3 * x ** 2 + 1, x ** 3 - 2 * x ** 2 + x, \
        -2 * x ** 3 + 3 * x ** 2, x ** 3 - x ** 2
    d00, d10, d01, d11 = (6 * x ** 2 - 6 * x) / h, 3 * x ** 2 - 4 * x + 1, \
        (-6 * x ** 2 + 6 * x) / h, 3 * x ** 2 - 2 * x
    q = h00 * q1[j] + h10 * h * w1[j] + h01 * q1[j + 1] + h11 * h * w1[j + 1]
    w = d00 * q1[j] + d10 * w1[j] + d01 * q1[j + 1] + d11 * w1[j + 1]
    return float(q), float(w), float(a1[j] + x * (a1[j + 1] - a1[j]))


def _node(linkage, path, field, t, q1, w1, a1, q2, s, rates, k, tq, tolerance):
    """``(q2, s)`` at ``tq``, continued (:func:`_advance`) from sample ``k`` -- forward in
    time or, past ``tq``, backward (time reversed: the rates change sign)."""
    c1, c1d, _ = _crank_at(t, q1, w1, a1, tq)
    sign = 1.0 if t[k] <= tq else -1.0
    tt = np.array([sign * t[k], sign * tq])
    wq, ws = sign * rates[0][k], sign * rates[1][k]
    got = _advance(linkage, path, field, tt, np.array([q1[k], c1]),
                   np.array([sign * w1[k], sign * c1d]), 0, (q2[k], s[k], 1.0), wq, ws,
                   tolerance, [])
    return got[0], got[1]


def _repair(linkage, path, field, t, q1, w1, a1, q2, s, w2, sd, a2, sdd, rho, te, leverage,
            tolerance):
    """Replace the rates and accelerations in the core of the passage at ``te`` by the
    fit of :mod:`.passage` (in place); the :class:`PassageFit`, or None where the nodes
    do not fit inside the samples (a passage too close to the cycle's ends, or a
    Jacobian that stays ill-conditioned) or cannot be solved."""
    delta = core_half_width(t, rho, te)
    if delta is None:
        return None
    offsets = np.array(NODE_OFFSETS)
    nodes = np.concatenate([te - delta * offsets[::-1], te + delta * offsets])
    if nodes[0] < t[0] or nodes[-1] > t[-1]:
        return None
    rates = (w2, sd)
    nq, ns = np.empty(len(nodes)), np.empty(len(nodes))
    try:
        for j, tq in enumerate(nodes):
            far = np.nonzero((t <= tq) if tq < te else (t >= tq))[0]
            k = int(far[-1] if tq < te else far[0])
            nq[j], ns[j] = _node(linkage, path, field, t, q1, w1, a1, q2, s, rates, k, tq,
                                 tolerance)
    except FeasibilityError:
        return None
    crank = np.array([_crank_at(t, q1, w1, a1, tq) for tq in nodes]).T
    nq, ns = _polish(linkage, path, crank[0], nq, ns)
    nw, nsd, na, nsdd, np2, nxd = _derivatives(linkage, path, crank[0], nq, ns, crank[1],
                                               crank[2])
    if np.min(conditioning(np2, nxd, leverage)) < 0.5 * RHO_CORE:
        return None                       # not the isolated rank loss the fit is for
    core = np.nonzero(np.abs(t - te) < delta)[0]
    fit = fit_passage(te, delta, nodes, dict(q2=nq, w2=nw, a2=na, s=ns, s_dot=nsd,
                                             s_ddot=nsdd), t[core])
    # the fitted solution must keep the point on the path through the core (at te too)
    tc = np.append(t[core], te)
    c1 = np.array([_crank_at(t, q1, w1, a1, tq)[0] for tq in tc])
    xf, sf = fit.evaluate(tc, "q2")[0], fit.evaluate(tc, "s")[0]
    miss = linkage.state(c1, xf).points[linkage.output_point][0] - path.at(sf)
    fit = replace(fit, gap=float(np.max(np.hypot(*miss))) / leverage)
    if fit.smooth and len(core):
        _, w2[core], a2[core] = fit.evaluate(t[core], "q2")
        _, sd[core], sdd[core] = fit.evaluate(t[core], "s")
    return fit


#: What a passage fit's figures are, said in its warning (:mod:`.passage`, "What is
#: bounded"): the smooth crossing of the path the points sample, not the spline's own.
_ASSUMED = ("; these are the figures of the smooth path the points sample, assumed "
            "crossable here at a finite acceleration (the spline through the points misses "
            "such a path by its interpolation error, and at a rank loss that turns its own "
            "crossing into a sharp turn or a fold)")


def _passage_text(te, kind, fit) -> str:
    """The warning for one passage through a rank loss (:func:`follow_path`)."""
    head = (f"the path passes through a singular configuration at t = {te * 1e3:.6g} ms "
            f"({kind}): the Jacobian [dP/dq2, -dX/ds] loses rank there")
    branch = ("; past it the servo crank is on its other branch (allow_branch_change)"
              if kind == SINGULAR_KINDS["inverse_servo"] else "")
    if fit is None:
        return (head + " and the servo passes it at the finite speed the path gives; its "
                "rates next to it could not be checked by a fit of the solution on both sides "
                "(too close to the cycle's ends, or the Jacobian stays ill-conditioned), so "
                "the acceleration and the torques computed there are ill-conditioned (0/0 in "
                "[dP/dq2, -dX/ds]) and grow as samples come closer" + branch)
    if not fit.smooth:
        return (head + f": the solutions on its two sides do not join with a finite "
                f"acceleration (a fit through both sides misses their accelerations by "
                f"{fit.residual:.2g} of their size), so the path is not crossable there at "
                "finite acceleration: the servo's acceleration and the torques next to it "
                "grow without bound as samples come closer; move the path away from it, or "
                "change the servo crank" + branch)
    if fit.samples == 0:
        return (head + f" and the servo passes it at the finite speed the path gives; no "
                f"sample falls within {fit.delta * 1e3:.3g} ms of it, where the Jacobian is "
                "ill-conditioned (0/0): the samples beside it are well-conditioned, and one "
                "smooth fit of the solution on both sides (estimated error "
                f"{fit.error['w2']:.2g} rad/s, {fit.error['a2']:.2g} rad/s^2) joins them: "
                "it is crossed at a finite acceleration" + _ASSUMED + branch)
    return (head + f" and the servo passes it at the finite speed the path gives; the rates "
            f"and accelerations of the {fit.samples} samples within "
            f"{fit.delta * 1e3:.3g} ms of it, where the Jacobian is ill-conditioned (0/0), "
            f"are those of one smooth fit of the solution on both sides (estimated error "
            f"{fit.error['w2']:.2g} rad/s, {fit.error['a2']:.2g} rad/s^2)" + _ASSUMED + branch)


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
    path is refused with the time and the kind.  After the continuation every sample's
    ``(q2, s)`` is polished by Newton's steps to round-off (:func:`_polish`), and the rates
    and accelerations of the samples next to each passage, where the Jacobian is
    ill-conditioned (:func:`~hymac.linkage.two_input.passage.conditioning` below
    :data:`~hymac.linkage.two_input.passage.RHO_CORE`), are replaced by the fit of
    :func:`~hymac.linkage.two_input.passage.fit_passage`; the passage's warning says how
    many samples, over what time and with what estimated error -- or that the two sides
    do not join at a finite acceleration (then nothing is replaced).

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
    q2, s = _polish(linkage, path, q1, q2, s)
    w2, sd, a2, sdd, p2, xd = _derivatives(linkage, path, q1, q2, s, w1, a1)
    leverage = float(np.max(np.hypot(*p2)))
    rho = conditioning(p2, xd, leverage)
    warnings, fits, unrepaired = [], [], []
    for te, kind in events:
        fit = _repair(linkage, path, field, t, q1, w1, a1, q2, s, w2, sd, a2, sdd, rho, te,
                      leverage, tolerance)
        warnings.append(_passage_text(te, kind, fit))
        if fit is not None and fit.smooth:
            fits.append(fit)
        else:
            unrepaired.append(float(te))
    motion = TwoInputMotion(t, q1, w1, a1, q2, w2, a2, np.zeros(n, bool), warnings=warnings)
    return PathMotion(motion, s, sd, sdd, tuple(fits), tuple(unrepaired))
