"""The shape of a path's spline against its points: a quintic through sparse or sharply
turning points can overshoot -- bulge off the polygon of its points, or turn back into a
loop or a cusp the points do not have -- and the follower would then hold the coupler
point on a path the user never drew (its curvature, which the servo's acceleration
takes, included).  :func:`check_shape` refuses such a spline, naming the two points
between which it goes astray.

Two tests on every interval ``k`` between consecutive points ``p_k -> p_k+1`` (chord
``c_k``, unit direction ``u_k``; the spline ``X(s)`` in the chord length ``s``, sampled at
:data:`SHAPE_SAMPLES` points of the interval):

* **It turns back** (a loop or a cusp): the spline's tangent runs against its chord,
  ``X'(s) . u_k <= 0``, or nearly stops, ``|X'(s)| < CUSP_SPEED`` (in the chord length
  ``|X'|`` is about 1: the arc is as long as the chord to within the curvature's share).
  A smooth curve sampled so that it turns by less than 180 deg at each point never does
  either between two points (its tangent at a point lies between the two chords');
  a real loop of the path needs points along it.  Next to a point where the polygon
  itself reverses (turns by more than :data:`REVERSAL`: a cusp the points have, as a
  traced point that stops and goes back) the turn is the points' own and not refused,
  over :data:`REVERSAL_REACH` intervals each side (in the chord length a smooth spline
  cannot reverse at a point: it turns round in a loop about the spacing there wide).
* **It leaves the polygon's neighbourhood** (overshoot): its largest distance from the
  chord's line, ``d_k``, beyond ``OVERSHOOT * d_ref + SLACK * c_k``, where ``d_ref`` is
  the bulge of a shape-preserving interpolant, the cubic Hermite arc whose end tangents
  bisect the polygon's turning angles ``theta_k``, ``theta_k+1`` at the two points::

      d_ref = (4/27) c_k (tan(|theta_k| / 2) + tan(|theta_k+1| / 2))

  (``4/27`` the largest value of ``x (1 - x)^2``, the Hermite basis of an end slope; each
  half angle capped at 60 deg).  A densely sampled smooth curve bulges by its sagitta
  ``c^2 kappa / 8``, below ``d_ref = (4/27) c^2 kappa`` (``theta ~ c kappa``), so a
  spline within :data:`OVERSHOOT` times it follows the points' shape; one beyond it
  draws a bulge or an inflection (a wave on a straight stretch) of its own.

Both are refused (:class:`~hymac.errors.InputError`, field ``"path"``, the value the two
points as the user names them), as is a spline that is not finite there (a path far
beyond a machine's size or below it: the quintic's coefficients over- or underflow):
the remedy is in the points -- more of them there,
spaced like their neighbours, or a sharp corner rounded by points along an arc.

**Moderate overshoot** is warned of, not refused: where the spline runs off the chord by
more than the shape-preserving bulge plus :data:`WARN_OVERSHOOT` of the chord (but within
the refusal's limit), ``d_k > d_ref + WARN_OVERSHOOT c_k``, :func:`check_shape` returns a
warning naming the two points (the worst intervals, as the user names them), how far and
the limit: the path the follower holds the point on bulges there beyond what the points
draw, by a share of their spacing that the figures take (the servo's acceleration takes
the bulge's curvature).  A densely sampled smooth curve bulges by its sagitta ``c^2 kappa /
8``, below ``d_ref`` (above), so it is never warned of.
"""

from __future__ import annotations

import math

import numpy as np

from hymac.errors import InputError

__all__ = ["check_shape", "SHAPE_SAMPLES", "CUSP_SPEED", "OVERSHOOT", "SLACK", "REVERSAL",
           "WARN_OVERSHOOT", "WARN_NAMED"]

#: Points of the spline sampled in each interval between two path points (both ends
#: included): a loop or bulge within an interval spans several of them (the quintic's
#: pieces have at most two inflections).
SHAPE_SAMPLES = 17
#: The spline's speed in the chord length below which it counts as a cusp (about 1
#: elsewhere; the bundled example's lowest 0.9993).
CUSP_SPEED = 0.2
#: How many times the shape-preserving bulge ``d_ref`` the spline may leave a chord by.
OVERSHOOT = 3.0
#: And by this share of the chord beyond that: the round-off-level waves of a straight
#: stretch (``d_ref = 0``) are not overshoot; 2 % of the spacing is.
SLACK = 0.02
_HALF_ANGLE_CAP = math.radians(60.0)
#: A turn of the points' polygon beyond this at a point is a reversal of the points
#: themselves (a cusp they have: 180 deg at a point that stops and goes back), and a
#: turn of the spline next to it is theirs, not refused. [rad]
REVERSAL = math.radians(170.0)
#: Intervals on each side of such a reversal where the spline's turn is the points' own.
REVERSAL_REACH = 3
#: The share of the chord by which the spline may run off it beyond the shape-preserving
#: bulge ``d_ref`` before a warning: 0.5 % of the local spacing (a quarter of the refusal's
#: :data:`SLACK`).
WARN_OVERSHOOT = 0.005
#: The intervals a warning names at most (the worst first; the count of the rest said).
WARN_NAMED = 5


def _names(where, n):
    return list(where) if where is not None else [f"point {k + 1}" for k in range(n)]


def check_shape(path, where=None) -> list:
    """Refuse a path whose spline turns back or leaves its points' polygon, and warn of one
    that overshoots it moderately (module docstring).

    Parameters
    ----------
    path : ClosedPath
        The spline through checked points (``points``, ``knots``, ``at``).
    where : sequence of str, optional
        How the user names each point (``"path.csv, line 12"``); default ``"point k"``.

    Returns
    -------
    list of str
        The warning of a moderate overshoot (:data:`WARN_OVERSHOOT`), naming the intervals
        as the user names the points; empty if there is none.

    Raises
    ------
    InputError
        Field ``"path"``, the value ``"<point> -> <next point>"`` of the first interval
        where the spline goes astray, the constraint what it does there and the remedy.
    """
    p = np.asarray(path.points, float)
    n = len(p)
    where = _names(where, n)
    s0 = np.asarray(path.knots, float)
    nxt = np.roll(p, -1, axis=0)
    chord = nxt - p
    c = np.hypot(*chord.T)                                   # k -> k+1 (mod n)
    u = chord / c[:, None]
    # the polygon's turning angle at each point, from the chord before to the chord after
    prev = np.roll(u, 1, axis=0)
    theta = np.arctan2(prev[:, 0] * u[:, 1] - prev[:, 1] * u[:, 0],
                       np.sum(prev * u, axis=1))
    half = np.tan(np.minimum(np.abs(theta) / 2.0, _HALF_ANGLE_CAP))
    d_ref = (4.0 / 27.0) * c * (half + np.roll(half, -1))
    frac = np.linspace(0.0, 1.0, SHAPE_SAMPLES)
    bad_turn = np.zeros(n, bool)
    worst_d = np.zeros(n)
    speed_min = np.full(n, np.inf)
    along_min = np.full(n, np.inf)
    block = 4096                                             # intervals at a time
    for a in range(0, n, block):
        b = min(n, a + block)
        s = s0[a:b, None] + c[a:b, None] * frac[None, :]
        x = path.at(s)                                       # (2, m, SHAPE_SAMPLES)
        xd = path.at(s, 1)
        uu = u[a:b].T[:, :, None]
        rel = x - p[a:b].T[:, :, None]
        dist = np.abs(rel[0] * uu[1] - rel[1] * uu[0])
        along = np.sum(xd * uu, axis=0)
        speed = np.hypot(xd[0], xd[1])
        finite = np.all(np.isfinite(x) & np.isfinite(xd), axis=(0, 2))
        if not np.all(finite):
            k = a + int(np.argmin(finite))
            raise InputError("path", f"{where[k]} -> {where[(k + 1) % n]}",
                             f"the spline through the points cannot be evaluated in double "
                             f"precision there (not finite: its coefficients, powers of the "
                             f"points' spacing {c[k]:.3g} m up to the fifth, over- or "
                             f"underflow); give the points of a path of a machine's size "
                             f"(this one is {float(path.length):.3g} m long)")
        worst_d[a:b] = np.max(dist, axis=1)
        speed_min[a:b] = np.min(speed, axis=1)
        along_min[a:b] = np.min(along, axis=1)
    # where the polygon itself reverses at a point (a cusp of the points: a traced
    # point that stops and goes back), the spline's turn there is the points' own
    # (in the chord length a C^4 spline cannot reverse at a point: it turns round in a
    # loop of about the spacing there, over the intervals next to the point)
    reverses = np.abs(theta) > REVERSAL
    own = np.zeros(n, bool)
    for j in range(-REVERSAL_REACH + 1, REVERSAL_REACH + 1):   # points k-2 ... k+3
        own |= np.roll(reverses, -j)
    bad_turn = ((along_min <= 0.0) | (speed_min < CUSP_SPEED)) & ~own
    allowed = OVERSHOOT * d_ref + SLACK * c
    bad_bulge = worst_d > allowed
    spacing = float(np.median(c))

    def span(k):
        return f"{where[k]} -> {where[(k + 1) % n]}"

    degree = getattr(path, "degree", 5)
    if not (np.any(bad_turn) or np.any(bad_bulge)):
        return _overshoot_warning(worst_d, d_ref, c, span, degree)

    def context(k):
        return (f"the points are {c[k] * 1e3:.4g} mm apart there, their neighbours "
                f"{c[k - 1] * 1e3:.4g} and {c[(k + 1) % n] * 1e3:.4g} mm (median "
                f"{spacing * 1e3:.4g} mm), the polygon turns by "
                f"{math.degrees(theta[k]):.3g} and {math.degrees(theta[(k + 1) % n]):.3g} "
                "deg at them")

    hint = (f"; the path is a periodic {_DEGREE_NAMES.get(degree, f'degree-{degree}')} "
            "spline through the points (the path's degree), which overshoots between points far apart beside close ones and at sharp "
            "corners: add points there, spaced like their neighbours, or round a sharp "
            "corner with points along an arc")
    if np.any(bad_turn):
        k = int(np.argmax(bad_turn))
        what = ("turns back against its chord there (a loop or a reversal the points do "
                "not have)" if along_min[k] <= 0.0 else
                f"nearly stops there (a cusp the points do not have: its speed in the chord "
                f"length {speed_min[k]:.2g}, about 1 elsewhere, below {CUSP_SPEED:g})")
        raise InputError("path", span(k), f"the spline through the points {what}: "
                         + context(k) + hint)
    k = int(np.argmax(np.where(bad_bulge, worst_d / allowed, 0.0)))
    raise InputError("path", span(k), f"the spline through the points leaves their polygon "
                     f"there: it runs {worst_d[k] * 1e3:.4g} mm off the chord between them, "
                     f"{worst_d[k] / c[k]:.2g} of its length, where a shape-preserving arc "
                     f"through them bulges {d_ref[k] * 1e3:.3g} mm (allowed {OVERSHOOT:g} "
                     f"times that + {SLACK:g} of the chord, {allowed[k] * 1e3:.4g} mm); "
                     + context(k) + hint)


_DEGREE_NAMES = {3: "cubic", 5: "quintic"}


def _overshoot_warning(worst_d, d_ref, c, span, degree) -> list:
    """The warning of the intervals where the spline runs off its chord by more than the
    shape-preserving bulge ``d_ref`` plus :data:`WARN_OVERSHOOT` of the chord (module
    docstring), the worst :data:`WARN_NAMED` named; ``[]`` if none."""
    excess = (worst_d - d_ref) / c
    over = np.flatnonzero(excess > WARN_OVERSHOOT)
    if over.size == 0:
        return []
    worst = over[np.argsort(-excess[over])][:WARN_NAMED]
    named = "; ".join(f"{span(k)}: {worst_d[k] * 1e3:.4g} mm off the chord of "
                      f"{c[k] * 1e3:.4g} mm, {excess[k] * 100:.2g} % of it beyond the "
                      f"shape-preserving arc's {d_ref[k] * 1e3:.3g} mm" for k in worst)
    rest = (f" (and {over.size - worst.size} more intervals)"
            if over.size > worst.size else "")
    name = _DEGREE_NAMES.get(degree, f"degree-{degree}")
    return [f"the path's {name} spline overshoots the polygon of its points between "
            f"{over.size} pair(s) of consecutive points, by more than "
            f"{WARN_OVERSHOOT * 100:g} % of their spacing beyond the bulge of a "
            f"shape-preserving arc through them: {named}{rest}; the point is held on the "
            "spline there, bulge included (its curvature is in the servo's acceleration): "
            "if the path should not bulge, add points there, spaced like their neighbours"]
