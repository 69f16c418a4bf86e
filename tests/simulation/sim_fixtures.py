"""Test fixtures: the lumped in-line slider-crank of the thesis rig as a linkage kernel.

Written here, independently of ``hymac.linkage``, so that the simulation tests do not depend
on it: J_eff = J_c + m_a r^2 + m_b x'^2, J_eff' = 2 m_b x' x'' (thesis eq. 4.2, 4.6) with
x = r + l - r cos(theta) - sqrt(l^2 - r^2 sin^2(theta)).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from hymac.drives.dc_motor import DCMotor
from hymac.simulation.model import PlantParameters

RHO = 0.739285714285714
G = 0.533333333333333
J_A, J_M, J_S = 0.029, 0.0062, 0.0012
R, L, M_A, M_B, J_C = 0.060, 0.20, 0.3330, 1.3532, 0.0050
SLIDER_CRANK = np.array([R, L, M_A, M_B, J_C])

CONSTANT_MOTOR = DCMotor(1.93, 0.040, 1.146, 1.146, J_M, name="constant_speed_motor")
SERVO_MOTOR = DCMotor(0.460, 0.0001, 0.2435, 0.244, J_S, name="servo_motor")


@numba.njit(cache=True)
def slider_crank_kernel(theta, p):
    """(J_eff, dJ_eff/dtheta) of the lumped in-line slider-crank; p = [r, l, m_a, m_b, J_c]."""
    r, l, ma, mb, jc = p[0], p[1], p[2], p[3], p[4]
    s = math.sin(theta)
    c = math.cos(theta)
    w = math.sqrt(l * l - r * r * s * s)
    xp = r * s + r * r * s * c / w
    xpp = r * c + r * r * (c * c - s * s) / w + r ** 4 * s * s * c * c / w ** 3
    return jc + ma * r * r + mb * xp * xp, 2.0 * mb * xp * xpp


class LumpedSliderCrank:
    """Minimal linkage object: kernel(), position(theta), velocity_ratio(theta)."""

    params = SLIDER_CRANK
    stroke = 2 * R

    def kernel(self):
        return slider_crank_kernel, SLIDER_CRANK

    def position(self, theta):
        s = np.sin(theta)
        return R + L - R * np.cos(theta) - np.sqrt(L * L - R * R * s * s)

    def ratio(self, theta):
        s, c = np.sin(theta), np.cos(theta)
        return R * s + R * R * s * c / np.sqrt(L * L - R * R * s * s)


def plant(arrangement="hybrid", ja=J_A, **kw):
    """Rig plant for an arrangement (local coupling table, independent of hymac.drivetrain)."""
    kc, ks = (1 - RHO) * G, RHO
    if arrangement == "hybrid":
        a = dict(k_constant=kc, k_servo=ks, inertia_constant=J_M + ja * G * G, inertia_servo=J_S)
    elif arrangement == "programmable":
        a = dict(k_constant=0.0, k_servo=ks, inertia_constant=0.0, inertia_servo=J_S,
                 constant_present=False)
    elif arrangement == "reversed":
        a = dict(k_constant=ks, k_servo=kc, inertia_constant=J_M, inertia_servo=J_S + ja * G * G)
    elif arrangement == "constant":
        a = dict(k_constant=kc, k_servo=0.0, inertia_constant=J_M + ja * G * G, inertia_servo=0.0,
                 servo_present=False)
    else:
        raise ValueError(arrangement)
    a = {"constant_motor": CONSTANT_MOTOR, "servo_motor": SERVO_MOTOR, **a, **kw}
    return PlantParameters(**a)
