"""Scalar, compiled (numba) slider-crank kinematics for the compiled design-sweep kernels
of :mod:`hymac.analysis.batch_kernels`.

The same formulas as :mod:`hymac.linkage.kinematics`, one value at a time:

* :func:`crank_angle_scalar` — the half-angle form of eq. (3.5) (no cancellation near the
  dead centres), as :func:`~hymac.linkage.kinematics.crank_angle`;
* :func:`slider_ratios_scalar` — dx/dtheta = r sin(theta - phi) / cos(phi) and d^2x/dtheta^2,
  as :func:`~hymac.linkage.kinematics.slider_derivatives`.

``geo`` is ``[r, l, y, stroke, s_max, s_min]`` [m] (see :func:`geometry_vector`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from hymac.linkage import kinematics as kin

__all__ = ["geometry_vector", "crank_angle_scalar", "slider_ratios_scalar"]


def geometry_vector(linkage) -> np.ndarray:
    """``[r, l, y, stroke, s_max, s_min]`` of a :class:`~hymac.linkage.SliderCrank`. [m]"""
    r, l, y = linkage.crank_radius, linkage.rod_length, linkage.offset
    s_max, s_min = kin.extreme_slide_positions(r, l, y)
    return np.array([r, l, y, linkage.stroke, float(s_max), float(s_min)])


@numba.njit(cache=True)
def crank_angle_scalar(u, rising, geo):
    """Crank angle of slider position ``u`` in [0, stroke] on the rise (``rising``) or the
    return branch of the base revolution, eq. (3.5) in half-angle form. [rad]"""
    r, l, y, hs, s_max, s_min = geo[0], geo[1], geo[2], geo[3], geo[4], geo[5]
    w = hs - u
    s = s_max - u if u <= w else s_min + w
    d = math.hypot(s, y)
    one_minus = u * (s_max + s) / (l + r + d) * (l - r + d) / (2.0 * r * d)
    one_plus = w * (s + s_min) / (d + l - r) * (r + l + d) / (2.0 * r * d)
    beta = 2.0 * math.atan2(math.sqrt(max(one_minus, 0.0)), math.sqrt(max(one_plus, 0.0)))
    psi = math.atan2(y, s)
    return psi + beta if rising else psi - beta + 2.0 * math.pi


@numba.njit(cache=True)
def slider_ratios_scalar(theta, geo):
    """``(dx/dtheta [m/rad], d^2x/dtheta^2 [m/rad^2])`` at crank angle ``theta`` [rad]."""
    r, l, y = geo[0], geo[1], geo[2]
    st, ct = math.sin(theta), math.cos(theta)
    e = y - r * st
    q = math.sqrt((l - e) * (l + e))
    p1 = -r * ct / q
    p2 = (r * st + e * p1 * p1) / q
    # dx/dth = r sin(th - phi) / cos(phi): no cancellation next to the dead centres
    return r * math.sin(theta - math.atan2(e, q)) * l / q, r * ct + q * p1 * p1 + e * p2
