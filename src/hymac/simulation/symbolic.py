"""Symbolic derivation of the equations of motion with ``sympy.physics.mechanics``.

An independent route to eq. (4.13) / (4.15): the kinetic energy of the thesis (eq. 4.2,
A.3.7) is written out with the slider-crank kinematics (eq. 4.6, A.3.8, offset y kept)::

    T = 1/2 J_1 th1'^2 + 1/2 J_2 th2'^2 + 1/2 (J_c + m_a r^2) th3'^2 + 1/2 m_b x'^2
    th3 = k_1 th1 + k_2 th2 + th3_0,   x = r + l - r cos th3 - sqrt(l^2 - (y - r sin th3)^2)

and handed to :class:`sympy.physics.mechanics.LagrangesMethod` with the motor torques T_1,
T_2 acting on frames turning with th1, th2 and a crank torque T_3 on a frame turning with
th3.  The result ``M(q) q'' = F(q, q', T)`` is turned into numpy functions by ``lambdify``.
Nothing here shares code with :mod:`hymac.simulation.model`, which is the point: the tests
evaluate both at random states and require agreement to round-off.

The derivation takes a few seconds; :func:`derive` caches it (no ``simplify``: it takes minutes).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np
import sympy as sp
from sympy.physics import mechanics as me

__all__ = ["SymbolicModel", "derive", "PARAMETERS"]

#: Order of the numeric parameters of the generated functions.
PARAMETERS = ("k1", "k2", "J1", "J2", "r", "l", "y", "m_a", "m_b", "J_c", "theta30")


@dataclass(frozen=True)
class SymbolicModel:
    """The derived equations and their numeric versions.

    Attributes
    ----------
    mass_matrix, forcing : sympy.Matrix
        M(q) and F(q, q', T_1, T_2, T_3) of M q'' = F.
    kinetic_energy : sympy.Expr
        T(q, q').
    mass_matrix_function, forcing_function, energy_function : callable
        ``f(q1, q2, u1, u2, T1, T2, T3, *params)`` -> numpy (``PARAMETERS`` order;
        the torque arguments are ignored by the mass matrix and energy).
    coordinates, speeds : tuple
        The dynamic symbols q(t), q'(t) of ``mass_matrix`` / ``forcing`` (for code
        generators such as pydy's ``generate_ode_function``).
    constants, specifieds : tuple
        The parameter symbols (``PARAMETERS`` order) and the torques (T1, T2, T3).
    """

    mass_matrix: sp.Matrix
    forcing: sp.Matrix
    kinetic_energy: sp.Expr
    mass_matrix_function: Callable
    forcing_function: Callable
    energy_function: Callable
    coordinates: tuple = ()
    speeds: tuple = ()
    constants: tuple = ()
    specifieds: tuple = ()

    def accelerations(self, q1, q2, u1, u2, torque1, torque2, crank_torque, params):
        """Solve M q'' = F numerically at one state: (th1'', th2''). [rad/s^2]

        ``q1, q2`` [rad], ``u1, u2`` [rad/s]: state; ``torque1, torque2`` [N m]: on the motor
        shafts; ``crank_torque`` [N m]: on the crank; ``params``: values of
        :data:`PARAMETERS`.
        """
        args = (q1, q2, u1, u2, torque1, torque2, crank_torque, *params)
        M = np.asarray(self.mass_matrix_function(*args), dtype=float)
        F = np.asarray(self.forcing_function(*args), dtype=float).reshape(2)
        a = np.linalg.solve(M, F)
        return float(a[0]), float(a[1])


@functools.lru_cache(maxsize=1)
def derive() -> SymbolicModel:
    """Derive the equations of motion (cached)."""
    q1, q2 = me.dynamicsymbols("theta1 theta2")
    u1, u2 = me.dynamicsymbols("theta1 theta2", 1)
    k1, k2, J1, J2, r, l, y, ma, mb, Jc, th30 = sp.symbols(PARAMETERS, real=True)
    T1, T2, T3 = sp.symbols("T1 T2 T3", real=True)
    t = me.dynamicsymbols._t

    th3 = k1 * q1 + k2 * q2 + th30
    x = r + l - r * sp.cos(th3) - sp.sqrt(l ** 2 - (y - r * sp.sin(th3)) ** 2)
    xdot = sp.diff(x, t)
    th3dot = sp.diff(th3, t)
    T = (sp.Rational(1, 2) * J1 * u1 ** 2 + sp.Rational(1, 2) * J2 * u2 ** 2
         + sp.Rational(1, 2) * (Jc + ma * r ** 2) * th3dot ** 2 + sp.Rational(1, 2) * mb * xdot ** 2)

    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (q1, N.z))
    B = N.orientnew("B", "Axis", (q2, N.z))
    C = N.orientnew("C", "Axis", (th3, N.z))
    forces = [(A, T1 * N.z), (B, T2 * N.z), (C, T3 * N.z)]
    lm = me.LagrangesMethod(T, [q1, q2], forcelist=forces, frame=N)
    lm.form_lagranges_equations()
    M = lm.mass_matrix
    F = lm.forcing

    s1, s2, v1, v2 = sp.symbols("q1 q2 u1 u2", real=True)
    sub = {u1: v1, u2: v2}
    subq = {q1: s1, q2: s2}

    def numeric(expr):
        e = sp.Matrix(expr) if not isinstance(expr, sp.Expr) else expr
        e = e.subs(sub).subs(subq)
        return sp.lambdify((s1, s2, v1, v2, T1, T2, T3, k1, k2, J1, J2, r, l, y, ma, mb, Jc, th30),
                           e, modules="numpy")

    return SymbolicModel(M, F, T, numeric(M), numeric(F), numeric(T), (q1, q2), (u1, u2),
                         (k1, k2, J1, J2, r, l, y, ma, mb, Jc, th30), (T1, T2, T3))
