"""The two-input linkage: an output coordinate driven by two input angles.

A two-input linkage has two degrees of freedom, the input angles ``q = (q1, q2)``: ``q1``
is driven by the constant-speed motor, ``q2`` by the servo.  Its output is one coordinate
``u(q1, q2)`` (a slider displacement, or a coupler point's coordinate along a direction).
Everything the inverse analysis, the requirements and a simulation need follows from

* the output and its derivatives: ``u``, the Jacobian ``(u_1, u_2) = (du/dq1, du/dq2)`` and
  the Hessian ``(u_11, u_12, u_22)``, so that::

      u'  = u_1 q1' + u_2 q2'
      u'' = u_1 q1'' + u_2 q2'' + u_11 q1'^2 + 2 u_12 q1' q2' + u_22 q2'^2

* the kinetic energy ``T = 1/2 q'^T M(q) q'`` with the symmetric 2x2 mass matrix ``M`` and
  its gradient ``dM/dq_k``; Lagrange's equations give the input torques ::

      tau_i = sum_j M_ij q_j'' + c_i(q, q') - F u_i + dV/dq_i                    (L)
      c_i   = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) q_j' q_k'

  with ``F`` the external force on the output along +u (``F u_i`` is its generalised force)
  and ``V(q)`` the potential energy of gravity (planar mechanisms in a vertical plane).

The differential followed by a one-degree-of-freedom linkage (:mod:`.differential`) is the
linear case ``u = x(k1 q1 + k2 q2 + theta0)``; the five-bar (:mod:`.five_bar`) and the
seven-link press (:mod:`.seven_link`) are planar mechanisms whose ``M`` comes from the link
masses through :class:`PlanarTwoInput`.

Sign conventions: angles [rad] counter-clockwise; torques [N m] on the inputs, positive in
the positive sense of rotation (so ``tau q'`` is power *into* the linkage [W]); the output
force [N] is positive along +u.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from hymac.linkage.two_input.motion import TwoInputMotion  # re-exported

__all__ = ["MassMatrix", "OutputDerivatives", "TwoInputMotion", "InputTorques",
           "TwoInputLinkage", "Body", "PlanarState", "PlanarTwoInput", "PlanarTermsAt",
           "velocity_terms",
           "input_torques", "kinetic_energy"]


@dataclass(frozen=True)
class MassMatrix:
    """Symmetric 2x2 mass matrix (or one of its partial derivatives) by entries.

    Attributes
    ----------
    m11, m12, m22 : ndarray
        Entries ``M_11``, ``M_12 = M_21``, ``M_22``. [kg m^2] (derivatives: [kg m^2/rad])
    """

    m11: np.ndarray
    m12: np.ndarray
    m22: np.ndarray

    def times(self, a1, a2) -> tuple[np.ndarray, np.ndarray]:
        """``M a`` for a vector ``a = (a1, a2)``."""
        return self.m11 * a1 + self.m12 * a2, self.m12 * a1 + self.m22 * a2

    def quadratic(self, a1, a2) -> np.ndarray:
        """``a^T M a``."""
        return self.m11 * a1 * a1 + 2.0 * self.m12 * a1 * a2 + self.m22 * a2 * a2

    @property
    def determinant(self) -> np.ndarray:
        return self.m11 * self.m22 - self.m12 ** 2


@dataclass(frozen=True)
class OutputDerivatives:
    """Output coordinate and its first and second partial derivatives by the inputs.

    Attributes
    ----------
    u : ndarray
        Output coordinate. [m]
    u1, u2 : ndarray
        ``du/dq1``, ``du/dq2``. [m/rad]
    u11, u12, u22 : ndarray
        Second partial derivatives. [m/rad^2]
    """

    u: np.ndarray
    u1: np.ndarray
    u2: np.ndarray
    u11: np.ndarray
    u12: np.ndarray
    u22: np.ndarray


@dataclass(frozen=True)
class InputTorques:
    """Inverse-dynamics torques on the two inputs, eq. (L) of :mod:`.base`.

    Attributes
    ----------
    tau1, tau2 : ndarray
        Torques the drives must apply to the inputs. [N m]
    inertial1, inertial2 : ndarray
        Their parts ``(M q'' + c)_i``. [N m]
    load1, load2 : ndarray
        Their static parts ``-F u_i + dV/dq_i`` that balance the output force and gravity
        (``V`` the potential energy; 0 for a horizontal mechanism). [N m]
    """

    tau1: np.ndarray
    tau2: np.ndarray
    inertial1: np.ndarray
    inertial2: np.ndarray
    load1: np.ndarray
    load2: np.ndarray


@runtime_checkable
class TwoInputLinkage(Protocol):
    """A two-degree-of-freedom linkage with one output coordinate (see :mod:`.base`).

    Every method broadcasts over input angles of any (common) shape.

    The output's origin: a planar mechanism's output ``u = n . X - u_0`` has a free origin
    ``u_0``, which the analysis fixes per motion so that the output starts at the motion's
    first position (:meth:`measured_from`); the differential's output is the slider's
    position in the frame the slider-crank's motions are designed in, and keeps it
    (``output_origin`` 0: :meth:`measured_from` returns the linkage itself and its
    :meth:`inverse` puts the crank where the motion puts it).  An optional attribute
    ``exact_samples`` (default False) says that :meth:`inverse` also takes the motion's
    jerk and split samples as keywords ``j``, ``x_ref``, ``dx``, ``snap``
    (:meth:`hymac.motion.profile.MotionProfile.evaluate_split`) and is dead-centre exact
    with them, as ``hymac analyse`` is.
    """

    output_unit: str
    output_origin: float

    def measured_from(self, q1: float, q2: float, u0: float) -> "TwoInputLinkage":
        """This linkage with the output measured so that ``u(q1, q2) = u0`` where its origin
        is free; itself where the output has a frame of its own (the differential).
        :class:`~hymac.errors.InputError` (field ``crank2_start``) when it does not
        assemble at ``(q1, q2)``. [rad, rad, m]"""
        ...

    def output(self, q1, q2) -> np.ndarray:
        """Output coordinate ``u(q1, q2)``. [m]"""
        ...

    def output_derivatives(self, q1, q2) -> OutputDerivatives:
        """``u`` with its Jacobian and Hessian by ``(q1, q2)``."""
        ...

    def mass_matrix(self, q1, q2) -> MassMatrix:
        """``M(q)`` of ``T = 1/2 q'^T M q'``. [kg m^2]"""
        ...

    def mass_matrix_gradient(self, q1, q2) -> tuple[MassMatrix, MassMatrix]:
        """``(dM/dq1, dM/dq2)``. [kg m^2/rad]"""
        ...

    def inverse(self, t, u, v, a, q1, w1, a1, q2_start: float) -> TwoInputMotion:
        """Servo motion ``q2(t)`` that makes the output follow ``u(t)`` (velocity ``v``,
        acceleration ``a``) while ``q1`` follows the prescribed ``q1, w1, a1``; the branch is
        the one through ``q2_start`` at the first sample (nearest solution)."""
        ...


def velocity_terms(linkage: TwoInputLinkage, q1, q2, w1, w2) -> tuple[np.ndarray, np.ndarray]:
    """Velocity-product terms ``c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) q_j' q_k'``
    of Lagrange's equations (eq. (L) of :mod:`.base`). [N m]"""
    d1, d2 = linkage.mass_matrix_gradient(q1, q2)
    # dM/dt q' = (dM/dq1 w1 + dM/dq2 w2) q'
    mdot = MassMatrix(d1.m11 * w1 + d2.m11 * w2, d1.m12 * w1 + d2.m12 * w2,
                      d1.m22 * w1 + d2.m22 * w2)
    p1, p2 = mdot.times(w1, w2)
    return p1 - 0.5 * d1.quadratic(w1, w2), p2 - 0.5 * d2.quadratic(w1, w2)


def kinetic_energy(linkage: TwoInputLinkage, q1, q2, w1, w2) -> np.ndarray:
    """``T = 1/2 q'^T M(q) q'``. [J]"""
    return 0.5 * linkage.mass_matrix(q1, q2).quadratic(w1, w2)


def input_torques(linkage: TwoInputLinkage, motion: TwoInputMotion,
                  output_force=None) -> InputTorques:
    """Input torques of a motion by Lagrange's equations, eq. (L) of :mod:`.base`. [N m]

    Parameters
    ----------
    linkage : TwoInputLinkage
    motion : TwoInputMotion
    output_force : array_like or None
        External force on the output along +u, broadcast to ``motion.t`` [N]; None = 0.
    """
    m = linkage.mass_matrix(motion.q1, motion.q2)
    i1, i2 = m.times(motion.a1, motion.a2)
    c1, c2 = velocity_terms(linkage, motion.q1, motion.q2, motion.w1, motion.w2)
    i1, i2 = i1 + c1, i2 + c2
    if output_force is None:
        l1 = l2 = np.zeros_like(i1)
    else:
        d = linkage.output_derivatives(motion.q1, motion.q2)
        f = np.broadcast_to(np.asarray(output_force, float), np.shape(motion.t))
        l1, l2 = -f * d.u1, -f * d.u2
    gradient = getattr(linkage, "potential_gradient", None)
    if gradient is not None:
        g1, g2 = gradient(motion.q1, motion.q2)
        l1, l2 = l1 + g1, l2 + g2
    return InputTorques(i1 + l1, i2 + l2, i1, i2, l1, l2)


# --------------------------------------------------------------- planar mechanisms
@dataclass(frozen=True)
class Body:
    """A rigid body of a planar mechanism, for its kinetic energy.

    ``T_body = 1/2 m |v_G|^2 + 1/2 I_G w^2``, the centroid ``G`` an affine combination of
    two named points of the mechanism, ``G = (1 - f) P0 + f P1``.

    Attributes
    ----------
    name : str
    mass : float
        [kg]
    inertia : float
        Centroidal moment of inertia (0 for a point mass). [kg m^2]
    points : tuple of str
        ``(P0, P1)``, names in :attr:`PlanarState.points`.
    fraction : float
        ``f`` above. [-]
    angle : str or None
        Name of the body's angle in :attr:`PlanarState.angles` (None: not rotating, or a
        point mass).
    """

    name: str
    mass: float
    inertia: float
    points: tuple
    fraction: float
    angle: str | None


@dataclass(frozen=True)
class PlanarState:
    """Positions, velocities and accelerations of a planar mechanism's points and angles.

    Attributes
    ----------
    points : dict
        name -> ``(position, velocity, acceleration)``, each an array of shape ``(2, ...)``.
        [m, m/s, m/s^2]
    angles : dict
        name -> ``(angle, rate, acceleration)``. [rad, rad/s, rad/s^2]
    """

    points: dict
    angles: dict


class PlanarTwoInput:
    """Mix-in: the :class:`TwoInputLinkage` methods of a planar mechanism from one function,
    ``state(q1, q2, w1, w2, a1, a2) -> PlanarState`` (second-order kinematics), a list of
    :class:`Body` and the output ``u = n . X + const`` of a named point ``X``.

    Jacobian columns are the velocities at ``q' = e_k, q'' = 0``; the Hessian follows from
    the velocity-product part of the acceleration, ``b(q') = q'^T H q'`` at ``q'' = 0``, by
    polarisation: ``H_11 = b(e1)``, ``H_22 = b(e2)``, ``H_12 = (b(e1 + e2) - H_11 - H_22)/2``
    (exact, ``b`` is a quadratic form).  Then, for each body, with ``J_k`` the Jacobian column
    of its centroid and ``W_k`` that of its angle::

        M_ij     = sum m J_i . J_j + I W_i W_j
        dM_ij/dq_k = sum m (H_ik . J_j + J_i . H_jk) + I (Hw_ik W_j + W_i Hw_jk)
    """

    output_unit = "m"

    # subclasses provide: state(), bodies(), output_point, output_direction, output_origin
    def measured_from(self, q1, q2, u0):
        """A copy with ``output_origin`` such that ``u(q1, q2) = u0`` (the protocol's
        :meth:`TwoInputLinkage.measured_from`). [rad, rad, m]"""
        from dataclasses import replace

        from hymac.errors import InputError
        zero = replace(self, output_origin=0.0)
        origin = float(zero.output(q1, q2)) - float(u0)
        if not np.isfinite(origin):
            raise InputError("crank2_start", q2, "the linkage does not assemble at the start "
                             "angles [rad]")
        return replace(zero, output_origin=origin)

    def state(self, q1, q2, w1=0.0, w2=0.0, a1=0.0, a2=0.0) -> PlanarState:  # pragma: no cover
        raise NotImplementedError

    def bodies(self) -> list:  # pragma: no cover
        raise NotImplementedError

    # -- first and second order, by polarisation
    def _orders(self, q1, q2):
        q1, q2 = np.broadcast_arrays(np.asarray(q1, float), np.asarray(q2, float))
        z, o = np.zeros_like(q1), np.ones_like(q1)
        s1 = self.state(q1, q2, o, z, z, z)
        s2 = self.state(q1, q2, z, o, z, z)
        s12 = self.state(q1, q2, o, o, z, z)
        return s1, s2, s12

    @staticmethod
    def _split(s1, s2, s12, kind, name):
        get = (lambda s: s.points[name]) if kind == "p" else (lambda s: s.angles[name])
        (x, j1, h11), (_, j2, h22), (_, _, b12) = get(s1), get(s2), get(s12)
        return x, j1, j2, h11, 0.5 * (b12 - h11 - h22), h22

    def _centroid(self, s1, s2, s12, body):
        p0 = self._split(s1, s2, s12, "p", body.points[0])
        p1 = self._split(s1, s2, s12, "p", body.points[1])
        f = body.fraction
        return tuple((1.0 - f) * a + f * b for a, b in zip(p0, p1))

    def output_derivatives(self, q1, q2, orders=None) -> OutputDerivatives:
        """``u`` with its Jacobian and Hessian by ``(q1, q2)`` (``orders``: the three
        kinematic evaluations of :meth:`_orders` at these angles, when already made)."""
        s1, s2, s12 = self._orders(q1, q2) if orders is None else orders
        x, j1, j2, h11, h12, h22 = self._split(s1, s2, s12, "p", self.output_point)
        n = np.array(self.output_direction_vector).reshape((2,) + (1,) * (np.ndim(x) - 1))

        def dot(a):
            return np.sum(n * a, axis=0)

        return OutputDerivatives(dot(x) - self.output_origin, dot(j1), dot(j2), dot(h11),
                                 dot(h12), dot(h22))

    def output(self, q1, q2) -> np.ndarray:
        s = self.state(q1, q2)
        x = s.points[self.output_point][0]
        n = np.array(self.output_direction_vector).reshape((2,) + (1,) * (np.ndim(x) - 1))
        return np.sum(n * x, axis=0) - self.output_origin

    def output_slopes(self, q1, q2):
        """``(u, du/dq1, du/dq2)`` from two velocity evaluations (for Newton's method)."""
        n = None
        out = []
        for w1, w2 in ((1.0, 0.0), (0.0, 1.0)):
            x, v, _ = self.state(q1, q2, w1, w2, 0.0, 0.0).points[self.output_point]
            if n is None:
                n = np.array(self.output_direction_vector).reshape((2,) + (1,) * (np.ndim(x) - 1))
                out.append(np.sum(n * x, axis=0) - self.output_origin)
            out.append(np.sum(n * v, axis=0))
        return tuple(out)

    def output_servo_slope(self, q1, q2):
        """``(u, du/dq2)`` from one velocity evaluation (Newton's method on the servo
        angle; the same numbers as :meth:`output_slopes`' first and last). [m, m/rad]"""
        x, v, _ = self.state(q1, q2, 0.0, 1.0, 0.0, 0.0).points[self.output_point]
        n = np.array(self.output_direction_vector).reshape((2,) + (1,) * (np.ndim(x) - 1))
        return np.sum(n * x, axis=0) - self.output_origin, np.sum(n * v, axis=0)

    def terms_at(self, q1, q2) -> "PlanarTermsAt":
        """The linkage's terms at the angles ``q1, q2``, from one set of kinematic
        evaluations (:class:`PlanarTermsAt`)."""
        return PlanarTermsAt(self, q1, q2)

    def _mass_terms(self, q1, q2, gradient: bool, orders=None):
        s1, s2, s12 = self._orders(q1, q2) if orders is None else orders
        shape = np.shape(s1.angles[next(iter(s1.angles))][0])
        m = [np.zeros(shape) for _ in range(3)]
        g1 = [np.zeros(shape) for _ in range(3)]
        g2 = [np.zeros(shape) for _ in range(3)]
        for b in self.bodies():
            terms = []
            if b.mass:
                _, j1, j2, h11, h12, h22 = self._centroid(s1, s2, s12, b)
                terms.append((b.mass, j1, j2, h11, h12, h22, True))
            if b.inertia and b.angle is not None:
                _, j1, j2, h11, h12, h22 = self._split(s1, s2, s12, "a", b.angle)
                terms.append((b.inertia, j1, j2, h11, h12, h22, False))
            for w, j1, j2, h11, h12, h22, vec in terms:
                def dot(a, c, vec=vec):
                    return np.sum(a * c, axis=0) if vec else a * c
                m[0] += w * dot(j1, j1)
                m[1] += w * dot(j1, j2)
                m[2] += w * dot(j2, j2)
                if gradient:
                    # d/dq1 of J_i is H_i1, d/dq2 of J_i is H_i2
                    g1[0] += 2 * w * dot(h11, j1)
                    g1[1] += w * (dot(h11, j2) + dot(j1, h12))
                    g1[2] += 2 * w * dot(h12, j2)
                    g2[0] += 2 * w * dot(h12, j1)
                    g2[1] += w * (dot(h12, j2) + dot(j1, h22))
                    g2[2] += 2 * w * dot(h22, j2)
        return MassMatrix(*m), MassMatrix(*g1), MassMatrix(*g2)

    def mass_matrix(self, q1, q2) -> MassMatrix:
        return self._mass_terms(q1, q2, False)[0]

    def mass_matrix_gradient(self, q1, q2) -> tuple[MassMatrix, MassMatrix]:
        _, g1, g2 = self._mass_terms(q1, q2, True)
        return g1, g2

    def dynamics_terms(self, q1, q2, w1, w2):
        """Everything an integrator needs at one state, from one set of kinematic
        evaluations: ``(M, (c1, c2), (dV/dq1, dV/dq2), (u, u1, u2))``."""
        orders = self._orders(q1, q2)
        m, d1, d2 = self._mass_terms(q1, q2, True, orders)
        mdot = MassMatrix(d1.m11 * w1 + d2.m11 * w2, d1.m12 * w1 + d2.m12 * w2,
                          d1.m22 * w1 + d2.m22 * w2)
        p1, p2 = mdot.times(w1, w2)
        c = (p1 - 0.5 * d1.quadratic(w1, w2), p2 - 0.5 * d2.quadratic(w1, w2))
        s1, s2, s12 = orders
        g = self.gravity_acceleration
        g1 = g2 = 0.0
        if g:
            for b in self.bodies():
                if b.mass:
                    _, j1, j2, *_ = self._centroid(s1, s2, s12, b)
                    g1, g2 = g1 + b.mass * g * j1[1], g2 + b.mass * g * j2[1]
        x, j1, j2, *_ = self._split(s1, s2, s12, "p", self.output_point)
        n = np.array(self.output_direction_vector).reshape((2,) + (1,) * (np.ndim(x) - 1))
        out = (np.sum(n * x, axis=0) - self.output_origin, np.sum(n * j1, axis=0),
               np.sum(n * j2, axis=0))
        return m, c, (g1, g2), out

    @property
    def gravity_acceleration(self) -> float:
        """``g`` along -y (0: the mechanism lies in a horizontal plane). [m/s^2]"""
        return float(getattr(self, "gravity", 0.0))

    def potential_energy(self, q1, q2) -> np.ndarray:
        """``V = g sum m y_G`` (gravity along -y). [J]"""
        s = self.state(q1, q2)
        v = np.zeros(np.shape(s.angles[next(iter(s.angles))][0]))
        g = self.gravity_acceleration
        for b in self.bodies():
            if b.mass and g:
                y0, y1 = s.points[b.points[0]][0][1], s.points[b.points[1]][0][1]
                v = v + b.mass * g * ((1 - b.fraction) * y0 + b.fraction * y1)
        return v

    def potential_gradient(self, q1, q2, orders=None) -> tuple[np.ndarray, np.ndarray]:
        """``(dV/dq1, dV/dq2) = g sum m (dy_G/dq1, dy_G/dq2)``: the torques that hold the
        links against gravity (``orders`` as :meth:`output_derivatives`'). [N m]"""
        s1, s2, s12 = self._orders(q1, q2) if orders is None else orders
        g = self.gravity_acceleration
        shape = np.shape(s1.angles[next(iter(s1.angles))][0])
        g1, g2 = np.zeros(shape), np.zeros(shape)
        for b in self.bodies():
            if b.mass and g:
                _, j1, j2, *_ = self._centroid(s1, s2, s12, b)
                g1 = g1 + b.mass * g * j1[1]
                g2 = g2 + b.mass * g * j2[1]
        return g1, g2

    def dalembert_torques(self, q1, q2, w1, w2, a1, a2) -> tuple[np.ndarray, np.ndarray]:
        """Inertial input torques by d'Alembert's principle, ``sum m J_i . a_G + I W_i w'``,
        an independent route to ``(M q'' + c)_i`` (same kinetic energy). [N m]"""
        s = self.state(q1, q2, w1, w2, a1, a2)
        s1, s2, s12 = self._orders(q1, q2)
        t1 = t2 = 0.0
        for b in self.bodies():
            if b.mass:
                _, j1, j2, *_ = self._centroid(s1, s2, s12, b)
                f = b.fraction
                acc = (1 - f) * s.points[b.points[0]][2] + f * s.points[b.points[1]][2]
                t1 = t1 + b.mass * np.sum(j1 * acc, axis=0)
                t2 = t2 + b.mass * np.sum(j2 * acc, axis=0)
            if b.inertia and b.angle is not None:
                _, j1, j2, *_ = self._split(s1, s2, s12, "a", b.angle)
                alpha = s.angles[b.angle][2]
                t1 = t1 + b.inertia * j1 * alpha
                t2 = t2 + b.inertia * j2 * alpha
        return t1, t2

    def inverse(self, t, u, v, a, q1, w1, a1, q2_start: float) -> TwoInputMotion:
        from hymac.linkage.two_input.inverse import solve_servo
        return solve_servo(self, t, u, v, a, q1, w1, a1, q2_start)


class PlanarTermsAt:
    """A planar linkage's terms at one set of input angles ``(q1, q2)``: the output's
    derivatives, the mass matrix and its gradient, the potential's gradient, all from one
    set of kinematic evaluations (:meth:`PlanarTwoInput._orders`, three calls of
    ``state``) instead of one set each.  It stands in for the linkage, at these angles
    only, where :func:`input_torques` and :func:`~.inverse.servo_rates` ask for them: the
    same functions on the same evaluations, so the same numbers (a test compares them);
    other angles are a ValueError."""

    def __init__(self, linkage: PlanarTwoInput, q1, q2):
        self.q1, self.q2 = q1, q2
        orders = linkage._orders(q1, q2)
        self._m, self._d1, self._d2 = linkage._mass_terms(q1, q2, True, orders)
        self._out = linkage.output_derivatives(q1, q2, orders=orders)
        self._gradient = linkage.potential_gradient(q1, q2, orders=orders)

    def _check(self, q1, q2) -> None:
        for given, own in ((q1, self.q1), (q2, self.q2)):
            if given is not own and not np.array_equal(given, own):
                raise ValueError("PlanarTermsAt holds the terms at other angles")

    def output_derivatives(self, q1, q2) -> OutputDerivatives:
        self._check(q1, q2)
        return self._out

    def mass_matrix(self, q1, q2) -> MassMatrix:
        self._check(q1, q2)
        return self._m

    def mass_matrix_gradient(self, q1, q2) -> tuple[MassMatrix, MassMatrix]:
        self._check(q1, q2)
        return self._d1, self._d2

    def potential_gradient(self, q1, q2) -> tuple[np.ndarray, np.ndarray]:
        self._check(q1, q2)
        return self._gradient
