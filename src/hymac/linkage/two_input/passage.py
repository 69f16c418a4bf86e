"""Rates through a rank loss of the path follower's Jacobian: a local fit of the smooth
solution, from well-conditioned samples on both sides of the passage.

Along a path (:mod:`.path`) the servo angle ``q2`` and the path position ``s`` solve
``F(z, t) = P(q1(t), q2) - X(s) = 0``, ``z = (q2, s)``, and their rates the linear
systems ``J z' = -P_1 q1'`` and ``J z'' = X'' s'^2 - P_1 q1'' - b(q')`` with
``J = [P_2, -X']``.  Where the path takes ``J`` through a rank loss at ``t*`` and the
servo crosses at a finite speed, the solution ``z(t)`` is smooth through ``t*`` but the
systems are 0/0 there: with ``l`` the left null vector of ``J(t*)`` both ``l . rhs`` and
``det J`` vanish like ``t - t*``, so the rates are fixed only by the second-order
expansion of the constraint.  Expanding ``F`` about ``(z*, t*)`` to second order in
``dz = z' tau``, ``tau = t - t*``, and projecting on ``l`` gives the quadratic
``l . (F_zz[z', z'] + 2 F_zt z' + F_tt) = 0`` for the null component of ``z'`` (L'Hopital's
limit): two roots, the two solution branches that cross there (the servo's two branches
at a type-I configuration), of which the continuation follows one.  In floating point the
computed rates at a sample ``tau`` from ``t*`` carry the errors of the positions
(Newton's tolerance over the smallest singular value ``~ |tau|``) and of the products,
divided by ``det J ~ tau``: the speed error grows like ``1/tau^2``, the acceleration's
like ``1/tau^3`` -- the peaks then depend on how close a sample happens to fall.

The repair (:func:`fit_passage`): the samples where the Jacobian's conditioning
(:func:`conditioning`, ``rho``) is below :data:`RHO_CORE` are the *core* of the passage,
``|t - t*| < delta`` (``delta`` where ``rho`` reaches :data:`RHO_CORE`, from the
samples).  The solution is solved afresh (Newton, well-conditioned there) at
:data:`NODE_OFFSETS` ``t* +- c delta`` on both sides, with its rates and accelerations
from the systems above, and ``q2(t)`` and ``s(t)`` are each fitted there by one
polynomial of degree :data:`DEGREE` in ``(t - t*) / (3 delta)`` through the values and
both derivatives (least squares, 3 equations a node).  The fit replaces the rates and
accelerations in the core; it is a fixed smooth function of time, so the repaired samples
(and the peaks) converge with the sample count instead of growing.

Its error (:attr:`PassageFit.error`) has two parts.  The fit's own truncation is measured
by the same fit at degree ``DEGREE - 2``.  But the fit carries the error of the node data
too -- the direct rates' error, which it cannot tell from the solution: Newton's tolerance
and round-off amplified by the conditioning at the nodes (``rho ~ 0.02 ... 0.06``), and on
a path from points the interpolation error of its curvature, amplified alike.  That part
dominates (the truncation is ~1e-19 for a smooth solution) and the difference of the two
fits sees only a fraction of it (measured, bundled example, against its closed form
``q2 = 2 + 0.1 sin(q1 - 0.3)``: the fit's true acceleration error in the core 2.2 to 4.6
times that difference, its speed error up to 5.9 times; on the closed-form path of the
tests up to 3.1 times).  The node data's error is estimated from the data themselves:
the residual of the acceleration rows of a fit of low degree :data:`NOISE_DEGREE`, which
follows the smooth solution over the window (6 ``delta``) but not the data's error, which
varies from node to node (measured on the bundled example: 0.68 to 1.05 times the true
error of the node accelerations).  The degree-13 fit passes that error into the core
amplified by up to 1.23, and the samples within 4 ``delta`` of a passage are off by up to
1.9 times that residual (measured, 360 to 1440 samples a cycle: the largest at 120 ms,
1440 samples; these measurements were made with the path's former cubic spline, whose
curvature error dominated; with the quintic of :class:`~hymac.linkage.two_input.path.
ClosedPath` the errors are ~300 times smaller, the true error up to 1.99 times the
residual), so the stated acceleration error is the larger of the
two fits' difference and :data:`NOISE_FACTOR` times that residual; the speed's the larger
of their difference, that acceleration error integrated over half the core
(``NOISE_FACTOR * residual * delta / 2``: the fit is held to the node rates on both sides)
and :data:`NOISE_FACTOR` times the residual of the same low-degree fit's rate rows (the
node speeds' own error: with the quintic path smooth from node to node, so that the
acceleration residual alone missed it, 2.1e-6 against 1.5e-6 rad/s at 281.8 ms).
The bound covers the direct samples just outside the core, which carry the node data's
error (tests: at every sample within 4 ``delta`` and in the core, the estimate is at least
the true error and within a few times it).  A passage
the two sides do not join smoothly (no finite acceleration through it: the fit misses the
rates at the nodes by more than :data:`JOIN_TOLERANCE`, or leaves the path in the core by
more than :data:`GAP_TOLERANCE`) is reported, not repaired.

**What the error bounds, under which assumption.**  The fit is the motion of a path that
the servo crosses *smoothly* at the rank loss, and its error is an estimate of how far it
lies from that motion.  Two assumptions were weighed (tests/linkage/two_input/
test_path_bound.py):

* *S, the path is the spline through the points.*  Then every figure is the spline's,
  and outside the cores its error is the numerics' (round-off amplified by the
  conditioning).  But through a passage (either kind of rank loss) the spline's own
  motion is not smooth: solved in 60-digit arithmetic
  (tests/linkage/two_input/spline_reference.py) it departs from the fit by 33 to 3600
  rad/s^2 at a hundredth of the core's width from the rank loss on the bundled example
  (the fit's stated error 0.01 to 0.05), by 1.2e7 rad/s^2 at ``1e-4`` of it at 281.76 ms;
  there its angle is 1.3e-6 to 3.4e-6 rad off the fit's at 59.23 and 120.12 ms, and at
  13.39 ms Newton's method from the fit's finds none (a fold, or a turn too sharp to
  start from).  The points (and the spline, by its interpolation error, ~1e-10 m) miss
  any crossable curve by a little, and a rank loss turns that little into a sharp turn
  or a fold.  No bound of a fit holds under S; none is claimed.
* *T, the points sample a smooth path that the servo crosses at a finite acceleration*
  (as a curve traced by a smooth servo swing is; the assumption the repair makes).  The
  fit is that path's motion; its stated :attr:`PassageFit.error` is the estimate above
  (the node data's error, the spline's interpolation error included, and the fit's
  truncation), not a proof: it rests on the measured :data:`NOISE_FACTOR`.  Tested on a
  curve in closed form (a traced coupler curve) sampled at 1000 and 2000 points: each
  ``"bounded"`` extreme (:func:`hymac.analysis.two_input_path_exact.fit_bound`, this
  error carried into the quantity) holds the exact extreme within its bound, the bound
  1.9 to 6.2 times the true error.  Under T the figures *outside* the cores carry the
  spline's interpolation error besides (``O(h^4)`` in the accelerations; 0.016 rad/s^2 on
  the bundled example), which no bound includes: they are ``"exact"`` for the spline
  (S), as the motion's figures of a path in closed form are.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["conditioning", "core_half_width", "fit_passage", "PassageFit", "RHO_CORE",
           "NODE_OFFSETS", "DEGREE", "NOISE_DEGREE", "NOISE_FACTOR", "JOIN_TOLERANCE",
           "GAP_TOLERANCE"]

#: The conditioning below which the direct rates are replaced by the fit (tests, a traced
#: path in closed form: the direct accelerations outside it and the fit's inside agree
#: with a 40-digit reference within 1e-6 rad/s^2, 4e-8 of their peak; 2e-7 measured).
RHO_CORE = 0.02
#: The fit's nodes, in units of the core's half-width ``delta`` from ``t*``, each side.
NODE_OFFSETS = (1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0)
#: Degree of the fitted polynomials.
DEGREE = 13
#: Degree of the fit whose acceleration residual estimates the node data's error: low
#: enough not to follow an error that changes from node to node (18 nodes, 3 rows each),
#: high enough to follow the smooth solution over the window (its truncation over 6
#: ``delta`` stays below the data's error; it adds to the estimate, never hides it).
NOISE_DEGREE = 6
#: The node data's error (the residual above) times this bounds the fit's acceleration
#: error in the core and the direct samples' beside it (measured on the bundled example:
#: their true error up to 1.9 times the residual with the cubic path spline, up to 1.99
#: with the quintic, at 281.8 ms; module docstring): 3, a margin of 1.5.
NOISE_FACTOR = 3.0
#: Largest residual of the fit's rate rows, relative to the largest rate at the nodes,
#: for a passage to count as smooth (crossed at a finite acceleration).
JOIN_TOLERANCE = 1e-3
#: Largest distance of the fitted solution from the path in the core, as a servo angle
#: (over the servo's largest leverage), for a passage to count as smooth: the two sides
#: are joined by one smooth motion that keeps the point on the path. [rad]
GAP_TOLERANCE = 1e-6


def conditioning(p2, tangent, leverage):
    """The conditioning ``rho`` of the path Jacobian ``[P_2, -X']``: the servo's leverage
    on the point across the path, ``|P_2 x X'| / |X'|`` [m/rad], over ``leverage`` (the
    servo's largest ``|P_2|`` over the cycle) [-]; 0 at a rank loss of either kind
    (``P_2 = 0``, type I; ``P_2`` along the path)."""
    cross = np.abs(p2[0] * tangent[1] - p2[1] * tangent[0])
    return cross / (np.hypot(tangent[0], tangent[1]) * leverage)


def core_half_width(t, rho, te, rho_core: float = RHO_CORE):
    """``delta``: the larger of the distances from ``te`` at which ``rho`` rises through
    ``rho_core`` on each side (``rho`` linear between the samples that bracket it, and
    from ``rho(te) = 0`` to the first sample), or None where it does not rise to
    ``rho_core`` within the samples. [s]"""
    t, rho = np.asarray(t, float), np.asarray(rho, float)
    k = int(np.searchsorted(t, te))          # t[k-1] < te <= t[k]
    widths = []
    for step, first in ((-1, k - 1), (1, k)):
        tp, rp, i = te, 0.0, first
        while 0 <= i < len(t) and rho[i] < rho_core:
            tp, rp, i = t[i], rho[i], i + step
        if not 0 <= i < len(t):
            return None
        edge = tp + (rho_core - rp) / (rho[i] - rp) * (t[i] - tp)
        widths.append(abs(edge - te))
    return max(widths)


def _basis(x, degree):
    """Monomials ``x^k`` and their first and second derivatives by ``x``."""
    k = np.arange(degree + 1)
    x = np.asarray(x, float)[:, None]
    v = x ** k
    d1 = np.where(k >= 1, k * x ** np.maximum(k - 1, 0), 0.0)
    d2 = np.where(k >= 2, k * (k - 1) * x ** np.maximum(k - 2, 0), 0.0)
    return v, d1, d2


@dataclass(frozen=True)
class PassageFit:
    """The fitted solution through one passage.

    Attributes
    ----------
    te : float
        The passage (the sign change of the Jacobian's determinant). [s]
    delta : float
        Half-width of the core. [s]
    coefficients : dict
        ``{"q2": c, "s": c}``, monomial coefficients in ``x = (t - te) / (3 delta)``.
    residual : float
        Largest residual of the fit's rate rows over the largest rate at the nodes [-]
        (a smooth passage: round-off and the path's interpolation error).
    error : dict
        ``{"w2", "a2", "s_dot", "s_ddot"}``: the fit's error estimate over the core, the
        larger of its difference to the fit of degree ``DEGREE - 2`` and the node data's
        error passed through it (module docstring). [rad/s, rad/s^2, m/s, m/s^2]
    samples : int
        How many samples lie in the core (replaced where the passage is smooth).
    gap : float
        Largest distance of the fitted solution's point from the path in the core and at
        ``te``, over the servo's largest leverage ``max |P_2|`` (a servo angle). [rad]
    coefficients_low : dict
        The same for the fit of degree ``DEGREE - 2`` (the error estimate's): a quantity
        computed from both differs by its own error estimate (:mod:`.path_follower`).
    """

    te: float
    delta: float
    coefficients: dict
    residual: float
    error: dict
    samples: int = 0
    gap: float = 0.0
    coefficients_low: dict = field(default_factory=dict)

    @property
    def smooth(self) -> bool:
        """Whether the two sides join with a finite acceleration: the fit meets the rates
        on both sides (:data:`JOIN_TOLERANCE`) and keeps the point on the path between
        them (:data:`GAP_TOLERANCE`)."""
        return self.residual <= JOIN_TOLERANCE and self.gap <= GAP_TOLERANCE

    def evaluate(self, t, name: str, low: bool = False):
        """Value, first and second derivative by ``t`` of ``name`` (``"q2"`` or ``"s"``) at
        ``t``; ``low``: of the fit of degree ``DEGREE - 2``.
        [rad, rad/s, rad/s^2 or m, m/s, m/s^2]"""
        c = (self.coefficients_low if low else self.coefficients)[name]
        return _evaluate(c, self.te, 3.0 * self.delta, t)


def _evaluate(c, te, width, t):
    v, d1, d2 = _basis((np.asarray(t, float) - te) / width, len(c) - 1)
    return v @ c, d1 @ c / width, d2 @ c / width ** 2


def _fit(x, width, value, rate, acceleration, degree):
    v, d1, d2 = _basis(x, degree)
    # rows scaled to the position's units: value, rate * width, acceleration * width^2
    a = np.vstack([v, d1, d2])
    b = np.concatenate([value, rate * width, acceleration * width ** 2])
    scale = np.linalg.norm(a, axis=0)
    c = np.linalg.lstsq(a / scale, b, rcond=None)[0] / scale
    rows = len(x)
    resid = (a @ c - b)[rows:2 * rows] / width
    return c, resid


def fit_passage(te, delta, nodes, data, core_times) -> PassageFit:
    """Fit the solution through a passage (module docstring).

    Parameters
    ----------
    te, delta : float
        The passage and the core's half-width. [s]
    nodes : array_like
        The node times (outside the core). [s]
    data : dict
        At the nodes: ``q2, w2, a2`` [rad, rad/s, rad/s^2] and ``s, s_dot, s_ddot``
        [m, m/s, m/s^2].
    core_times : array_like
        The samples to be replaced (counted in :attr:`PassageFit.samples`). [s]
    """
    width = 3.0 * delta
    x = (np.asarray(nodes, float) - te) / width
    coefficients, low, error, residual = {}, {}, {}, 0.0
    for name, (v, w, a), (ew, ea) in (("q2", ("q2", "w2", "a2"), ("w2", "a2")),
                                       ("s", ("s", "s_dot", "s_ddot"), ("s_dot", "s_ddot"))):
        vals = [np.asarray(data[k], float) for k in (v, w, a)]
        c, resid = _fit(x, width, *vals, DEGREE)
        c_low, _ = _fit(x, width, *vals, DEGREE - 2)
        coefficients[name], low[name] = c, c_low
        scale = float(np.max(np.abs(vals[1])))
        residual = max(residual, float(np.max(np.abs(resid))) / max(scale, 1e-300))
        grid = np.linspace(te - delta, te + delta, 41)       # the whole core
        _, w_hi, a_hi = _evaluate(c, te, width, grid)
        _, w_lo, a_lo = _evaluate(c_low, te, width, grid)
        c_noise, _ = _fit(x, width, *vals, NOISE_DEGREE)
        b_noise = _basis(x, NOISE_DEGREE)
        noise = float(np.max(np.abs(b_noise[2] @ c_noise / width ** 2 - vals[2])))
        noise_rate = float(np.max(np.abs(b_noise[1] @ c_noise / width - vals[1])))
        error[ew] = max(float(np.max(np.abs(w_hi - w_lo))), NOISE_FACTOR * noise * delta / 2,
                        NOISE_FACTOR * noise_rate)
        error[ea] = max(float(np.max(np.abs(a_hi - a_lo))), NOISE_FACTOR * noise)
    return PassageFit(float(te), float(delta), coefficients, residual, error,
                      len(core_times), coefficients_low=low)
