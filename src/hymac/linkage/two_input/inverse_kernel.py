"""Compiled continuation of the servo angle along a cycle (the inner loop of
:func:`hymac.linkage.two_input.inverse.solve_servo` for the five-bar and the press).

For each sample ``i`` the servo angle solves ``u(q1_i, q2) = u_i``: the prediction
``q2_(i-1) + w2_(i-1) (t_i - t_(i-1))`` with ``w2 = (v - u_1 w1) / u_2`` (the velocity
constraint of :mod:`.inverse`), then Newton's method
``q2 <- q2 - clip((u - u_i) / u_2, -0.3, 0.3)`` until ``|u - u_i| <= tol``.  The same
algorithm, step for step, as the Python loop of :mod:`.inverse` (its reference), on the
closed-form output and its slopes (:func:`output_slopes`): the loop's positions as in
:func:`hymac.linkage.two_input.compiled.direct_terms` (the circle intersection with one
division and one square root), the coupler's rates by Cramer's rule on the velocity
equation (V) of :mod:`.five_bar`, and for the press the slider dyad's
``d(rod sin psi)/dq = (x_g - P_x) (dP_x/dq) / (rod sin psi)``; no accelerations, no work
arrays (tests: equal to the linkage's own ``output_slopes``, to central differences and to
sympy's derivatives of the closed form).

The kernel stops at the first sample where Newton fails (no convergence in
:data:`~hymac.linkage.two_input.inverse.MAX_NEWTON` steps, a non-finite value: the linkage
does not assemble, a zero slope) or lands farther than ``jump`` from its prediction (it
may have crossed to another branch of the solution); the caller decides there (a scan of
the servo's turn) and resumes the kernel after that sample.
"""

from __future__ import annotations

import math

import numpy as np

from hymac._jit import cached_njit

__all__ = ["output_slopes", "continue_servo"]

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(**_JIT)
def output_slopes(q1, q2, prm):
    """``(u, du/dq1, du/dq2)`` at one configuration, in closed form (module docstring);
    ``prm`` from :func:`hymac.linkage.two_input.compiled.pack`. NaN where the mechanism
    does not assemble. [m, m/rad]"""
    ground, r1, r2, b1, b2, asm = prm[1], prm[2], prm[3], prm[4], prm[5], prm[6]
    p, h = prm[7], prm[8]
    c1q, s1q, c2q, s2q = math.cos(q1), math.sin(q1), math.cos(q2), math.sin(q2)
    cx, cy = r1 * c1q, r1 * s1q
    dx, dy = ground + r2 * c2q, r2 * s2q
    rx, ry = dx - cx, dy - cy
    ss = rx * rx + ry * ry
    k = b1 * b1 - b2 * b2 + ss
    disc = 4.0 * b1 * b1 * ss - k * k
    root = math.sqrt(disc) if disc >= 0.0 else np.nan
    w = 1.0 / (2.0 * b1 * ss)
    ca, sa = k * w, asm * root * w                  # cos g / s, sigma sin g / s
    e1x = rx * ca - ry * sa                         # coupler 1's direction C -> E
    e1y = ry * ca + rx * sa
    gx, gy = cx + b1 * e1x - dx, cy + b1 * e1y - dy  # E - D = b2 e2
    # phi1 by q1, q2 from the loop's velocity equation b1 n1 phi1' - b2 n2 phi2' = D' - C'
    # (V) of :mod:`.five_bar`, by Cramer's rule with k2 = -b2 n2 = (gy, -gx):
    # phi1_k = ((D_k - C_k) x k2) / ((b1 n1) x k2), a x b = a_x b_y - a_y b_x
    den = b1 * (-e1y * -gx - gy * e1x)              # (b1 n1) x (gy, -gx) = k1 x k2
    p11 = (cx * gy - cy * gx) / den                 # -C_1 = (r1 s1, -r1 c1) = (cy, -cx)
    p12 = (-r2 * s2q * -gx - gy * r2 * c2q) / den   # D_2 = (-r2 s2, r2 c2)
    tx, ty = -p * e1y - h * e1x, p * e1x - h * e1y   # dP/dphi1 = p n1 - h e1
    jp1x, jp1y = -cy + tx * p11, cx + ty * p11
    jp2x, jp2y = tx * p12, ty * p12
    px, py = cx + p * e1x - h * e1y, cy + p * e1y + h * e1x
    nx, ny = prm[9], prm[10]
    if prm[0] == 1.0:                   # the slider dyad P -> G on the guide x = guide
        rod, guide = prm[13], prm[14]
        rc = guide - px                             # rod cos psi
        dd = rod * rod - rc * rc
        rho = -math.sqrt(dd) if dd > 0.0 else np.nan  # rod sin psi (the ram below P)
        # G_y = P_y + rho, d rho/dq = rc dP_x/dq / rho
        jg1, jg2 = jp1y + rc * jp1x / rho, jp2y + rc * jp2x / rho
        return nx * guide + ny * (py + rho) - prm[11], ny * jg1, ny * jg2
    return nx * px + ny * py - prm[11], nx * jp1x + ny * jp1y, nx * jp2x + ny * jp2y


@cached_njit(**_JIT)
def continue_servo(start, guess0, t, u, v, q1, w1, tol, max_newton, jump, prm, q2):
    """Fill ``q2[start:]`` by continuation (module docstring); ``guess0`` is the guess at
    ``start == 0`` (later starts predict from ``q2[start - 1]``).

    Returns
    -------
    (int, float)
        The first sample not solved (``len(t)``: all solved) and the prediction there.
    """
    n = t.shape[0]
    for i in range(start, n):
        if i == 0:
            guess = guess0
        else:
            _, s1, s2 = output_slopes(q1[i - 1], q2[i - 1], prm)
            w_prev = (v[i - 1] - s1 * w1[i - 1]) / s2 if s2 != 0.0 else 0.0
            guess = q2[i - 1] + w_prev * (t[i] - t[i - 1])
        x = guess
        ok = False
        for _ in range(max_newton):
            uu, _, slope = output_slopes(q1[i], x, prm)
            f = uu - u[i]
            if not (math.isfinite(f) and math.isfinite(slope)):
                break
            if abs(f) <= tol:
                ok = True
                break
            if slope == 0.0:
                break
            x += max(-0.3, min(0.3, -f / slope))
        if not ok or (i > 0 and abs(x - guess) > jump):
            return i, guess
        q2[i] = x
    return n, 0.0
