"""The path follower at arbitrary times: the servo angle and the path position that keep
the output point on its path at any instant of the cycle, not only at the samples.

:func:`~hymac.linkage.two_input.path.follow_path` solves ``P(q1(t), q2) = X(s)`` at the
samples by continuation.  Between them, with the constant-speed crank
``q1(t) = q1_k + w1 (t - t_k)`` (exact: path timing is set by the constant-speed crank),
:meth:`PathFollower.at` solves the same two equations for ``z = (q2, s)`` by Newton's
method on the Jacobian ``J = [P_2, -X'(s)]``, started from the second-order Taylor
prediction of the sample ``k`` on the point's side::

    z0 = z_k + z'_k dt + z''_k dt^2 / 2,      dt = t - t_k (|dt| <= one sample step)
    J dz = -(P(q1, q2) - X(s)),    a step kept only where it lowers |P - X|

so the solution is the sampled branch's continuation (the prediction is off by
``~ z''' dt^3 / 6``, far inside Newton's basin; a solution farther than
:data:`~hymac.linkage.two_input.path.JUMP` rad or
:data:`~hymac.linkage.two_input.path.S_JUMP` path lengths from it is flagged
``resolved = False``).  The rates and accelerations follow from the velocity and
acceleration equations of :mod:`.path` (``J z' = -P_1 q1'``, ``J z'' = X'' s'^2 - P_1 q1''
- b(q')``), exactly as at the samples, so at a sample time the result is the sample's to
round-off.

**Passages.**  Within the core ``|t - t*| < delta`` of a passage through a rank loss of
``J`` that the follower repaired by a smooth fit (:mod:`.passage`), those systems are 0/0:
there the rates and accelerations are the fit's (as at the samples), the start of Newton's
method is the fit's position (its gap from the path is below
:data:`~hymac.linkage.two_input.passage.GAP_TOLERANCE`), and the guarded steps keep the
position on the path.  The core's edges ``t* +- delta`` are breaks of the motion: the
direct rates outside and the fit's inside differ there by the fit's error (``~1e-8`` of
the peaks on the examples).

**Knots.**  A :class:`~hymac.linkage.two_input.path.ClosedPath` is a quintic spline in
the chord length: its fifth derivative steps at its points (the servo's motion, its
acceleration and jerk smooth across them; the torques' higher derivatives kink) where
``s(t)`` crosses one.  :meth:`PathFollower.knot_times` finds those times by
Newton's method on ``s(t) - s_j`` between the samples that bracket them (``s`` monotonic
between two samples; a turn-round of the point inside one sample step is not resolved)
and adds the passages' core edges: the breaks of the motion, like a cam's knots.

They stay breaks on purpose (issue 14, left open 7c): no quantity jumps there, so the
one-sided limits taken at them are one value, but the torques and powers are only
``C^2`` across them (the acceleration takes ``X''``, continuous to its second derivative),
and Gauss-Kronrod across such a join loses its order.  Measured on the bundled example
(360 samples): without the knots as breaks the analysis takes 1.31 s instead of 1.71 s,
every extreme is the same to 10 digits, and the RMS torques and energies move by up to 3e-9
of themselves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hymac.linkage.two_input.path import JUMP, S_JUMP, PathMotion

__all__ = ["PathState", "PathFollower", "NEWTON_STEPS", "KNOT_ITERATIONS"]

#: Newton iterations at most (quadratic convergence from the prediction: 3 or 4 suffice).
NEWTON_STEPS = 12
#: Iterations at most for a knot's time (Newton's method, safeguarded by bisection:
#: quadratic convergence from the linear interpolation, 3 or 4 suffice), stopped at a step
#: below ``1e-10`` of a sample step: in a passage core the position along the path is
#: noisy to ``~1e-14`` m (the positions are ill-conditioned there), ``~1e-13`` of a step.
KNOT_ITERATIONS = 40


@dataclass(frozen=True)
class PathState:
    """The path follower at given times.

    Attributes
    ----------
    t : ndarray
        The times, wrapped into the cycle. [s]
    q1, w1 : ndarray
        Constant-speed crank angle (unwrapped, as the samples') and speed. [rad, rad/s]
    q2, w2, a2 : ndarray
        Servo angle, speed and acceleration. [rad, rad/s, rad/s^2]
    s, s_dot, s_ddot : ndarray
        Path position (unwrapped, as the samples'), speed and acceleration along it.
        [m, m/s, m/s^2]
    miss : ndarray
        Distance of the point from the path, ``|P(q1, q2) - X(s)|``. [m]
    resolved : ndarray of bool
        Where Newton's method met the path (``miss`` below ``1e-10`` path lengths) on the
        sampled branch (within ``JUMP``, ``S_JUMP`` of the prediction).
    in_passage : ndarray of bool
        Where the rates are a passage fit's.
    """

    t: np.ndarray
    q1: np.ndarray
    w1: np.ndarray
    q2: np.ndarray
    w2: np.ndarray
    a2: np.ndarray
    s: np.ndarray
    s_dot: np.ndarray
    s_ddot: np.ndarray
    miss: np.ndarray
    resolved: np.ndarray
    in_passage: np.ndarray


def _solve(a, b, rhs):
    det = a[0] * b[1] - a[1] * b[0]
    return (rhs[0] * b[1] - rhs[1] * b[0]) / det, (a[0] * rhs[1] - a[1] * rhs[0]) / det


class PathFollower:
    """The solution of :func:`~hymac.linkage.two_input.path.follow_path` at any time of
    the cycle (module docstring).

    Parameters
    ----------
    linkage : PlanarTwoInput
        The linkage the path was followed with (its ``output_point`` on the path).
    path : ClosedPath
        Or any object with ``at(s, order)`` and ``length`` (a path in closed form).
    follow : PathMotion
        The samples of one whole cycle, the end point included (``t_0 ... t_0 + T``,
        equally spaced), with a constant crank speed and no crank acceleration.

    Raises
    ------
    ValueError
        If the samples are not equally spaced, or the crank's speed not constant.
    """

    def __init__(self, linkage, path, follow: PathMotion):
        m = follow.motion
        self.linkage, self.path, self.follow = linkage, path, follow
        self.t_s = np.asarray(m.t, float)
        n = self.t_s.size - 1
        if n < 2:
            raise ValueError("the samples must span one cycle with its end point")
        self.t0, self.period = float(self.t_s[0]), float(self.t_s[-1] - self.t_s[0])
        self.step = self.period / n
        if np.max(np.abs(np.diff(self.t_s) - self.step)) > 1e-9 * self.step:
            raise ValueError("the samples must be equally spaced")
        w1 = np.asarray(m.w1, float)
        if np.any(w1 != w1[0]) or np.any(np.asarray(m.a1, float) != 0.0):
            raise ValueError("the constant-speed crank must turn at a constant speed")
        self.w1 = float(w1[0])
        self.fits = tuple(f for f in follow.passages if f.smooth)

    # -- times
    def wrap(self, t) -> np.ndarray:
        """``t`` wrapped into ``[t_0, t_0 + T)``. [s]"""
        return self.t0 + np.mod(np.asarray(t, float) - self.t0, self.period)

    def nearest(self, t) -> np.ndarray:
        """Index of the sample nearest each (wrapped) time, ``0 ... n`` (the end sample
        ``n`` closes the cycle)."""
        k = np.rint((self.wrap(t) - self.t0) / self.step).astype(int)
        return np.clip(k, 0, self.t_s.size - 1)

    # -- the solution
    def at(self, t, near=None, low: bool = False) -> PathState:
        """The follower at times ``t`` (wrapped into the cycle), each continued from the
        sample ``near`` (indices into the samples, default :meth:`nearest`; a sample
        within one step of the time, on its side of any passage core edge); ``low``: in
        the passage cores the fits of degree ``DEGREE - 2`` (the fits' error estimate,
        :class:`~hymac.linkage.two_input.passage.PassageFit`)."""
        tw = self.wrap(t)
        shape = tw.shape
        tw = tw.ravel()
        k = self.nearest(tw) if near is None else np.broadcast_to(np.asarray(near), shape).ravel()
        m, f = self.follow.motion, self.follow
        # the sample's own copy of the time past the cycle's end (sample n is t0 + T)
        dt = tw - self.t_s[k]
        dt = np.where(dt > 0.5 * self.period, dt - self.period, dt)
        dt = np.where(dt < -0.5 * self.period, dt + self.period, dt)
        q1 = m.q1[k] + self.w1 * dt
        q2 = m.q2[k] + m.w2[k] * dt + 0.5 * m.a2[k] * dt * dt
        s = f.s[k] + f.s_dot[k] * dt + 0.5 * f.s_ddot[k] * dt * dt
        core = np.zeros(tw.shape, bool)
        fitted = []
        for fit in self.fits:
            # the time in the frame of the point's sample (the fits lie inside the cycle,
            # their nodes between its first and last samples: follow_path)
            tc = self.t_s[k] + dt
            inside = np.abs(tc - fit.te) < fit.delta
            if np.any(inside):
                x, w, a = fit.evaluate(tc[inside], "q2", low)
                y, v, b = fit.evaluate(tc[inside], "s", low)
                # the fit is on the samples' unwrapped angle and position near the passage
                q2[inside], s[inside] = x, y
                fitted.append((inside, w, a, v, b))
                core |= inside
        start_q2, start_s = q2.copy(), s.copy()
        q2, s, miss = self._newton(q1, q2, s)
        w2, sd, a2, sdd = self._rates(q1, q2, s)
        for inside, w, a, v, b in fitted:
            w2[inside], a2[inside], sd[inside], sdd[inside] = w, a, v, b
        length = float(self.path.length)
        resolved = ((miss <= 1e-10 * length) & (np.abs(q2 - start_q2) <= JUMP)
                    & (np.abs(s - start_s) <= S_JUMP * length))
        w1 = np.full_like(tw, self.w1)
        return PathState(*(np.reshape(v, shape) for v in
                           (tw, q1, w1, q2, w2, a2, s, sd, sdd, miss, resolved, core)))

    def _newton(self, q1, q2, s):
        """Newton's method on ``P(q1, q2) = X(s)`` for ``(q2, s)``, a step kept only
        where it lowers the distance from the path (module docstring); each point stops
        at its first step that does not (round-off), the others go on alone."""
        link, path, out = self.linkage, self.path, self.linkage.output_point
        q2, s = q2.copy(), s.copy()
        zero, one = np.zeros_like(q1), np.ones_like(q1)
        st = link.state(q1, q2, zero, one, zero, zero).points[out]
        r = st[0] - path.at(s)
        miss = np.hypot(*r)
        p2 = st[1]
        act = np.flatnonzero(np.isfinite(miss))
        r, p2 = r[:, act], p2[:, act]
        for _ in range(NEWTON_STEPS):
            if act.size == 0:
                break
            x, y = q2[act], s[act]
            with np.errstate(divide="ignore", invalid="ignore"):
                dx, ds = _solve(p2, -path.at(y, 1), -r)
            ok = np.isfinite(dx) & np.isfinite(ds)
            act, x, y, dx, ds = act[ok], x[ok], y[ok], dx[ok], ds[ok]
            x_new, y_new = x + np.clip(dx, -0.3, 0.3), y + ds
            z = np.zeros_like(x_new)
            st_new = link.state(q1[act], x_new, z, z + 1.0, z, z).points[out]
            r_new = st_new[0] - path.at(y_new)
            miss_new = np.hypot(*r_new)
            better = miss_new < miss[act]
            act = act[better]
            q2[act], s[act], miss[act] = x_new[better], y_new[better], miss_new[better]
            r, p2 = r_new[:, better], st_new[1][:, better]
        return q2, s, np.where(np.isfinite(miss), miss, np.inf)

    def _rates(self, q1, q2, s):
        """``(q2', s', q2'', s'')`` from the velocity and acceleration equations of
        :mod:`.path` (the crank at constant speed, ``q1'' = 0``)."""
        link, path, out = self.linkage, self.path, self.linkage.output_point
        zero, one = np.zeros_like(q1), np.ones_like(q1)
        p1 = link.state(q1, q2, one, zero, zero, zero).points[out][1]
        p2 = link.state(q1, q2, zero, one, zero, zero).points[out][1]
        xd = path.at(s, 1)
        w1 = self.w1 * one
        with np.errstate(divide="ignore", invalid="ignore"):
            w2, sd = _solve(p2, -xd, -p1 * w1)
            b = link.state(q1, q2, w1, w2, zero, zero).points[out][2]
            a2, sdd = _solve(p2, -xd, path.at(s, 2) * sd ** 2 - b)
        return w2, sd, a2, sdd

    # -- breaks
    def knot_times(self) -> np.ndarray:
        """Times in ``[t_0, t_0 + T)`` where the point crosses a knot of the path's spline
        (its ``knots``; none for a path without) and the edges of the passage cores: the
        breaks of the motion (module docstring). [s]"""
        out = []
        knots = getattr(self.path, "knots", None)
        f = self.follow
        if knots is not None and len(knots):
            length = float(self.path.length)
            knots = np.asarray(knots, float)
            s = np.asarray(f.s, float)
            lo_s, hi_s = np.minimum(s[:-1], s[1:]), np.maximum(s[:-1], s[1:])
            idx, val = [], []
            for lap in range(int(np.floor(s.min() / length)) - 1,
                             int(np.ceil(s.max() / length)) + 1):
                v = knots + lap * length
                # the knots in each sample interval [s_i, s_i+1) (s_i itself: the sample)
                a = np.searchsorted(v, lo_s, side="left")
                b = np.searchsorted(v, hi_s, side="left")
                for i in np.flatnonzero(b > a):
                    idx.extend([i] * int(b[i] - a[i]))
                    val.extend(v[a[i]:b[i]])
            idx, val = np.array(idx, int), np.array(val, float)
            exact = val == s[idx]
            out.append(self.t_s[idx[exact]])
            idx, val = idx[~exact], val[~exact]
            if idx.size:
                out.append(self._crossings(idx, val))
        for fit in self.fits:
            out.append(self.wrap(np.array([fit.te - fit.delta, fit.te + fit.delta])))
        if not out:
            return np.zeros(0)
        t = np.unique(self.wrap(np.concatenate(out)))
        keep = np.append(True, np.diff(t) > 1e-12 * self.period)
        return t[keep]

    def _crossings(self, idx, val):
        """The times at which ``s(t) = val`` inside the sample steps after ``idx``:
        Newton's method on ``s(t) - val`` (``s'`` from the velocity equations) kept inside
        the bracket it narrows, a bisection step where it would leave it. [s]"""
        f = self.follow
        lo, hi = self.t_s[idx].copy(), self.t_s[idx + 1].copy()
        up = f.s[idx + 1] > f.s[idx]
        frac = (val - f.s[idx]) / (f.s[idx + 1] - f.s[idx])
        t = lo + frac * (hi - lo)
        done = np.zeros(idx.size, bool)
        for _ in range(KNOT_ITERATIONS):
            st = self.at(t, idx)
            g = st.s - val
            below = (g < 0) == up
            lo, hi = np.where(below, t, lo), np.where(below, hi, t)
            with np.errstate(divide="ignore", invalid="ignore"):
                new = t - g / st.s_dot
            inside = np.isfinite(new) & (new >= lo) & (new <= hi)
            done |= (g == 0.0) | (inside & (np.abs(new - t) <= 1e-10 * self.step))
            t = np.where(done, t, np.where(inside, new, 0.5 * (lo + hi)))
            if np.all(done):
                break
        return t
