"""Compiled dynamics terms of the five-bar, the seven-link press and the differential, for
the closed loop.

:func:`dynamics_terms` is :meth:`PlanarTwoInput.dynamics_terms` in one numba function of
scalars, ``(M, c, dV/dq, u, u_q)`` at one state, by two routes that agree to round-off:

**The direct route** (:func:`direct_terms`, the closed loop's and :func:`dynamics_terms`).
The bodies ``G = (1 - f) P0 + f P1`` enter as a quadratic form over the points,
``sum m |v_G|^2 = sum_ab K_ab v_a . v_b`` (:func:`pack` folds them into ``K``, the
points' gravity-weighted masses and the angles' inertias, :data:`DIRECT`), and the
velocity terms come from Lagrange's equations in their virtual-power form: with
``v = J q'`` for every point (and ``w = W q'`` for every angle),
``d/dt dT/dq'_i = sum m (J_i . a + J'_i . v)`` and ``dT/dq_i = sum m v . dv/dq_i`` where
``dv/dq_i = d/dq_i (J q') = J'_i`` (the Hessian of a position is symmetric), so::

    M_ij = sum_ab K_ab J_a,i . J_b,j + sum I W_i W_j                 (kinetic energy)
    c_i  = sum_ab K_ab J_a,i . (J_b' q') + sum I W_i (W' q')         (Lagrange)
    dV/dq_i = sum_a g mu_a dy_a/dq_i,   u = n . X_out - u0,  u_i = n . J_out,i

``J' q'`` is the point's acceleration at ``q'' = 0``: one acceleration evaluation at the
state's rates, beside the two Jacobian columns, no Hessian.  Positions once per state with
one shared sine/cosine per crank (:func:`hymac.linkage._sincos.sincos`), the loop's circle
intersection with its division and square root side by side, one inverse of the loop's
matrix (the velocity equation (V) of :mod:`.five_bar`) for the columns and the
accelerations, the rod's ``1 / (c sin psi)`` likewise.  Tests: equal to the polarisation
route and to the numpy reference within 1e-13 and 1e-12 of each term's scale, and to
Lagrange's textbook equations from 40-digit derivatives of the closed-form positions; the
identity for ``c`` and the closed forms below checked by sympy.

**The loop's bodies in the coupler's frame** (:func:`planar_terms_acc`).  Every Jacobian
and velocity-product acceleration of the loop's points is a combination of the crank pins
``C`` and ``D - B``, their normals and the coupler's unit vector ``e1`` (C -> E) with its
normal ``n1``: ``J_E,i = J_C,i + p1i b1 n1``, ``J_P,i = J_C,i + p1i t`` with ``t = p n1 -
h e1``, ``J_C,1 = perp(C)``, ``J_D,2 = perp(D - B)``, ``a_C = -q1'^2 C``, ``a_D = -q2'^2
(D - B)``.  With ``|e1| = 1`` the pairs' dot products reduce to six, ``C.e1, C.n1, (D -
B).e1, (D - B).n1, C.(D - B), C x (D - B)``, and constants (:func:`_frame_coefficients`:
``A2 = K_EE b1^2 + K_PP (p^2 + h^2) + I_1``, ``l1 = L_e C.e1 + L_n C.n1``, ``l2 = L_e
C.n1 - L_n C.e1`` with ``L_e = (K_EE + K_CE) b1 + K_PP p``, ``L_n = K_PP h``)::

    m11 = m11_r + p11 (2 l1 + A2 p11) + I_2 p21^2
    m12 = p12 (l1 + A2 p11) + K_DE (C.(D-B) + b1 p11 (D-B).e1) + I_2 p21 p22
    m22 = m22_0 + p12 (A2 p12 + 2 K_DE b1 (D-B).e1) + I_2 p22^2
    z   = A2 phi1'' - q1'^2 l2 - K_DE b1 q2'^2 (D-B).n1
    c1  = p11 z + l1 phi1'' + l2 phi1'^2 - K_DE q2'^2 C x (D-B) + I_2 p21 phi2''
    c2  = p12 z + K_DE (q1'^2 C x (D-B) + b1 (phi1'' (D-B).e1 + phi1'^2 (D-B).n1))
          + I_2 p22 phi2''

(``K_CE``, ``K_DE`` the pairs' masses, ``m11_r = m11_0 + (K_EE + 2 K_CE + K_PP) r1^2``;
sympy checks these against the vector sums, tests).  Against the vector sums (the
points' Jacobians and accelerations built and dotted pair by pair) they take about half
the loop bodies' operations: the press' RK4 kernel 1.16-1.17 against 1.33-1.39 ms a run
(README "Speed").

**The polarisation route** (:func:`dynamics_terms_into`, for the tabulated terms'
nodes, which need ``dM/dq``): the loop's second-order kinematics (:meth:`FiveBar.loop_state`,
the slider dyad of :meth:`SevenLinkPress.state`) at three rate sets, the Jacobians and
Hessians by polarisation (``H12 = (a(1, 1) - a(1, 0) - a(0, 1)) / 2`` at ``q'' = 0``), and::

    dM_ij/dq_k = sum m (H_ik . J_j + J_i . H_jk) + I (Hw_ik W_j + W_i Hw_jk)
    c = (dM/dt) q' - 1/2 [q'^T dM/dq1 q', q'^T dM/dq2 q']

**The differential** (:data:`DIFFERENTIAL`, flag 2 in ``prm[0]``): the slider-crank behind
the differential (:class:`~hymac.linkage.two_input.differential.DifferentialLinkage`, the
linear case ``theta_3 = theta_0 + k1 q1 + k2 q2``) in the same call, :func:`direct_terms`
dispatching on the flag, so that every compiled loop (the ac loop of
:mod:`hymac.simulation.two_input_ac_kernel` among them) runs it unchanged.  Its kinetic energy
``T = 1/2 I1 q1'^2 + 1/2 I2 q2'^2 + 1/2 J(theta_3) theta_3'^2`` (thesis eq. (4.2), ``J`` the
crank-reduced inertia of the lumped model or of eq. (3.13)) gives (:mod:`.differential`)::

    M = diag(I1, I2) + J k k^T,   c = 1/2 J' theta_3'^2 k,   dV/dq = 0 (a horizontal slide)
    u = x(theta_3) - u0,   u_i = x' k_i,   u_vv = x'' theta_3'^2

with ``x``, ``x' = r sin th + e phi'``, ``x''`` and ``J``, ``J'`` in the closed forms of
:func:`hymac.linkage.inertia.inertia_kernel` (``e = y - r sin th``, ``l cos phi =
sqrt(l^2 - e^2)``); tests: sympy from the Lagrangian, and the numpy methods of
:class:`~hymac.linkage.two_input.differential.DifferentialLinkage`.

The linkage enters as two float arrays (:func:`pack`): the kernels have fixed argument
types and are cached on disk (:func:`hymac._jit.cached_njit`).  The terms are compiled
with the fast-math flags :data:`_FAST` (FMA contraction and reassociation; not
``nnan``/``ninf``, so a mechanism that does not assemble still gives NaN) and
:func:`direct_terms` is inlined by LLVM into its callers (``forceinline``).

numba's disk cache keys a function by its own file: a kernel elsewhere that inlines these
(the closed loop, the inverse continuation) keeps its cached copy after an edit here --
:class:`hymac._jit.SafeCache` stamps the index with a digest of every compiled source; if a
stale cache shows, delete the ``*.nbi``/``*.nbc`` files of ``hymac/simulation/__pycache__``
and ``hymac/linkage/two_input/__pycache__``.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import overload

from hymac._jit import cached_njit
from hymac.errors import InputError
from hymac.linkage._sincos import sincos

__all__ = ["pack", "packable", "dynamics_terms", "dynamics_terms_into", "direct_terms",
           "direct_terms_acc", "planar_terms_acc", "loop_terms_acc", "loop_prm", "outputs",
           "velocity_terms_from_slopes",
           "CompiledTerms", "POINTS", "ANGLES", "DIRECT", "DIFFERENTIAL", "is_differential"]

#: Point and angle slots of the kernel's state arrays.
POINTS = ("A", "B", "C", "D", "E", "P", "G")
ANGLES = ("crank1", "crank2", "coupler1", "coupler2", "rod")
_N_PRM = 17
#: The slots of :func:`direct_terms` that :func:`pack` appends to the ``_N_PRM`` above:
#: constant parts of ``M_11`` and ``M_22`` [kg m^2], the point-pair masses ``K_EE``,
#: ``2 K_CE``, ``2 K_DE``, ``K_PP``, ``2 K_PG``, ``K_GG`` [kg], the couplers' and the rod's
#: centroidal inertias [kg m^2] and the gravity-weighted point masses ``g mu`` [N] of C, D,
#: E, P, G, ``1 / (2 b1)`` [1/m], and the loop's constants in the coupler's frame
#: (:func:`_direct_coefficients`): ``m11_0 + (K_EE + 2 K_CE + K_PP) r1^2`` [kg m^2],
#: ``A2 = K_EE b1^2 + K_PP (p^2 + h^2) + I_coupler1`` [kg m^2], ``(2 K_EE + 2 K_CE) b1 / 2
#: + K_PP p`` and ``K_PP h`` [kg m], ``K_DE`` [kg] and ``K_DE b1`` [kg m].
DIRECT = ("m11_0", "m22_0", "k_ee", "k_ce2", "k_de2", "k_pp", "k_pg2", "k_gg", "i_coupler1",
          "i_coupler2", "i_rod", "gmu_c", "gmu_d", "gmu_e", "gmu_p", "gmu_g", "half_inv_b1",
          "m11_r", "a2", "l1_ce", "l1_cn", "kde_half", "kde_b1_half")
#: The fast-math flags of the terms: contraction to FMA, reassociation, reciprocals,
#: signed zeros -- not ``nnan``/``ninf``: a mechanism that does not assemble gives NaN,
#: which the closed loop detects (a change of the terms at round-off, tests: 1e-12 of
#: each term's scale against the numpy reference).
_FAST = {"contract", "reassoc", "arcp", "nsz"}


#: The parameter row of the differential (flag 2 in slot 0; :func:`pack`): the ratios
#: ``k1``, ``k2`` [-], ``theta_0`` [rad], the shaft inertias ``I1``, ``I2`` [kg m^2], the
#: slider-crank's ``r``, ``l``, ``y`` [m] and mass model ``J0`` [kg m^2], ``J3`` [kg m^2],
#: ``m3`` [kg], ``lambda`` [-], ``m4`` [kg] (:data:`hymac.linkage.inertia.KERNEL_PARAMETERS`),
#: the slide's outer end ``sqrt((l + r)^2 - y^2)`` [m] and the output origin ``u0`` [m].
DIFFERENTIAL = ("flag", "k1", "k2", "theta0", "inertia1", "inertia2", "r", "l", "y", "j0",
                "j3", "m3", "lam", "m4", "x_outer", "origin")
_DIFF_FLAG = 2.0


_LOOP_FIELDS = ("ground", "crank1", "crank2", "coupler1", "coupler2", "assembly",
                "point_offsets", "loop_bodies")


def packable(linkage) -> bool:
    """Whether :func:`pack` takes ``linkage``: a five-bar (its loop fields) or a press (a
    five-bar ``loop`` with ``rod`` and ``guide``).  By its fields, so that this module
    imports neither mechanism (they and the inverse analysis import it)."""
    loop = getattr(linkage, "loop", None)
    if loop is not None:
        if not (hasattr(linkage, "rod") and hasattr(linkage, "guide")):
            return False
    else:
        loop = linkage
    return all(hasattr(loop, k) for k in _LOOP_FIELDS) and hasattr(linkage, "bodies")


def is_differential(linkage) -> bool:
    """Whether ``linkage`` is a differential with a slider-crank behind it (by its fields,
    as :func:`packable`: the ratios ``k1``, ``k2``, ``theta0`` and a linkage with a crank
    radius, rod length, offset and compiled mass model)."""
    inner = getattr(linkage, "linkage", None)
    return (all(hasattr(linkage, k) for k in ("k1", "k2", "theta0", "inertia1", "inertia2"))
            and all(hasattr(inner, k) for k in ("crank_radius", "rod_length", "offset",
                                                "kernel")))


def _pack_differential(linkage) -> tuple[np.ndarray, np.ndarray]:
    """``(prm, bodies)`` of a differential (:data:`DIFFERENTIAL`; ``bodies`` empty)."""
    sc = linkage.linkage
    r, l, y = float(sc.crank_radius), float(sc.rod_length), float(sc.offset)
    _, kp = sc.kernel()                  # [r, l, y, J0, J3, m3, lam, m4]
    prm = np.array([_DIFF_FLAG, linkage.k1, linkage.k2, linkage.theta0, linkage.inertia1,
                    linkage.inertia2, r, l, y, *np.asarray(kp, float)[3:8],
                    math.sqrt((l + r) ** 2 - y * y),
                    float(getattr(linkage, "output_origin", 0.0))], float)
    return prm, np.zeros((0, 6))


def pack(linkage) -> tuple[np.ndarray, np.ndarray]:
    """``(prm, bodies)`` of a :class:`FiveBar` or :class:`SevenLinkPress`, or of a
    :class:`~hymac.linkage.two_input.differential.DifferentialLinkage` with a slider-crank
    (:data:`DIFFERENTIAL`, ``bodies`` empty: the closed loops' direct route only; the
    polarisation route :func:`dynamics_terms_into` takes the planar linkages).

    ``prm``: press flag, ground, crank1, crank2, coupler1, coupler2, assembly, point offsets
    (along, across), output direction (x, y), output origin, gravity, rod, guide, and the
    output point's slot.  ``bodies``: one row per body, mass [kg], centroidal inertia
    [kg m^2], the slots of its two points, the centroid fraction and its angle's slot (-1:
    none).
    """
    if is_differential(linkage):
        return _pack_differential(linkage)
    if not packable(linkage):
        raise InputError("linkage", type(linkage).__name__,
                         "the compiled terms take a FiveBar, a SevenLinkPress or a "
                         "slider-crank behind a differential")
    press = hasattr(linkage, "loop")
    loop = linkage.loop if press else linkage
    p, h = loop.point_offsets
    n = linkage.output_direction_vector
    prm = np.array([1.0 if press else 0.0, loop.ground, loop.crank1, loop.crank2, loop.coupler1,
                    loop.coupler2, float(loop.assembly), p, h, n[0], n[1],
                    linkage.output_origin, linkage.gravity_acceleration,
                    linkage.rod if press else 1.0, linkage.guide if press else 0.0,
                    float(POINTS.index(linkage.output_point)), 0.0])
    rows = [[b.mass, b.inertia or 0.0, POINTS.index(b.points[0]), POINTS.index(b.points[1]),
             b.fraction, -1 if b.angle is None else ANGLES.index(b.angle)]
            for b in linkage.bodies()]
    bodies = np.array(rows, float).reshape(-1, 6)
    return np.concatenate([prm, _direct_coefficients(prm, bodies)]), bodies


def _direct_coefficients(prm, bodies) -> np.ndarray:
    """The slots :data:`DIRECT` of :func:`direct_terms` from the body rows of :func:`pack`.

    Every body's centroid is ``G = (1 - f) P0 + f P1``, so its kinetic and potential
    energies are quadratic and linear forms in the points' velocities and heights::

        sum m |v_G|^2 = sum_ab K_ab v_a . v_b,   K = sum m w w^T,   sum m y_G = mu . y

    with ``w`` the body's weights on the point slots (``1 - f`` and ``f``).  The fixed
    pivots A, B drop out; the crank pins' own terms are constants (``|C'|^2 = r1^2 q1'^2``,
    ``|D'|^2 = r2^2 q2'^2``), as are the cranks' rotational ones.  The five-bar's and the
    press' bodies couple only the pairs of :data:`DIRECT`; another pair is refused.
    """
    n = len(POINTS)
    K = np.zeros((n, n))
    mu = np.zeros(n)
    inertia = np.zeros(len(ANGLES))
    for mass, inr, i0, i1, f, ia in bodies:
        w = np.zeros(n)
        w[int(i0)] += 1.0 - f
        w[int(i1)] += f
        K += mass * np.outer(w, w)
        mu += mass * w
        if ia >= 0:
            inertia[int(ia)] += inr
    A, B, C, D, E, P, G = range(n)
    known = {(C, C), (D, D), (E, E), (P, P), (G, G), (C, E), (D, E), (P, G)}
    for a in range(C, n):
        for b in range(a, n):
            if K[a, b] != 0.0 and (a, b) not in known:
                raise InputError("linkage", f"a body between {POINTS[a]} and {POINTS[b]}",
                                 "the compiled terms take the five-bar's and the press' bodies")
    if prm[0] == 1.0:
        if int(prm[15]) != G:
            raise InputError("output_point", POINTS[int(prm[15])], "the press' output is G")
    elif int(prm[15]) != P or K[G, G] != 0.0 or K[P, G] != 0.0 or K[P, P] != 0.0:
        raise InputError("output_point", POINTS[int(prm[15])],
                         "the five-bar's output is its massless point P")
    r1, r2, grav = prm[2], prm[3], prm[12]
    return np.array([K[C, C] * r1 * r1 + inertia[0], K[D, D] * r2 * r2 + inertia[1],
                     K[E, E], 2.0 * K[C, E], 2.0 * K[D, E], K[P, P], 2.0 * K[P, G], K[G, G],
                     inertia[2], inertia[3], inertia[4],
                     grav * mu[C], grav * mu[D], grav * mu[E], grav * mu[P], grav * mu[G],
                     0.5 / prm[4]] + _frame_coefficients(prm, K, inertia))


def _frame_coefficients(prm, K, inertia) -> list:
    """The last six slots of :data:`DIRECT`: the loop's mass-matrix and velocity-term
    constants in the coupler's frame (module docstring).  With ``e1`` the unit vector
    C -> E, ``n1`` its normal, ``k1 = b1 n1``, ``t = p n1 - h e1`` (dP/dphi1), the loop's
    Jacobians are ``J_E,i = J_C,i + p1i k1`` and ``J_P,i = J_C,i + p1i t``, and
    ``|k1|^2 = b1^2``, ``|t|^2 = p^2 + h^2``, ``k1 . t = b1 p`` are constants."""
    A, B, C, D, E, P, G = range(len(POINTS))
    r1, b1, p, h = prm[2], prm[4], prm[7], prm[8]
    kee, kce2, kde2, kpp = K[E, E], 2.0 * K[C, E], 2.0 * K[D, E], K[P, P]
    return [K[C, C] * r1 * r1 + inertia[0] + (kee + kce2 + kpp) * r1 * r1,
            kee * b1 * b1 + kpp * (p * p + h * h) + inertia[2],
            (kee + 0.5 * kce2) * b1 + kpp * p, kpp * h, 0.5 * kde2, 0.5 * kde2 * b1]


@cached_njit(cache=True, error_model="numpy", fastmath=_FAST)
def _kinematics(q1, q2, prm, X, V, A, ANG):
    """Positions ``X[0]`` (``X[1:]`` unused) and, for the three rate sets ``k``: ``q' = (1, 0), (0, 1), (1, 1)``
    at ``q'' = 0``, the velocities ``V[k]`` and accelerations ``A[k]`` of the points
    (``(7, 2)`` each, slots :data:`POINTS`) and the angles' rates and accelerations
    ``ANG[k, :, 1:]`` (slots :data:`ANGLES`; the angle values ``ANG[k, :, 0]`` are not
    needed by the terms and not computed).  NaN where the mechanism does not assemble.

    The positions are computed once: the coupler directions as unit vectors,
    ``e1 = R(sigma g) (D - C) / s`` with ``cos g = (b1^2 + s^2 - b2^2) / (2 b1 s)`` and
    ``e2 = (E - D) / b2`` (the circle intersection of :mod:`.five_bar` without its
    ``atan2``/``acos``/``cos``/``sin`` round trip), the rod's ``cos psi = (x_g - P_x) / c``,
    ``sin psi = -sqrt(1 - cos^2 psi)``; then the velocity equations (V) and acceleration
    equations of :mod:`.five_bar` and :mod:`.seven_link` for each rate set.
    """
    ground, r1, r2, b1, b2, asm = prm[1], prm[2], prm[3], prm[4], prm[5], prm[6]
    p, h = prm[7], prm[8]
    c1q, s1q, c2q, s2q = math.cos(q1), math.sin(q1), math.cos(q2), math.sin(q2)
    cx, cy = r1 * c1q, r1 * s1q
    dx, dy = ground + r2 * c2q, r2 * s2q
    rx, ry = dx - cx, dy - cy
    s = math.sqrt(rx * rx + ry * ry)
    cg = (b1 * b1 + s * s - b2 * b2) / (2.0 * b1 * s) if s > 0.0 else np.nan
    sg = math.sqrt(1.0 - cg * cg) if abs(cg) <= 1.0 else np.nan
    e1x = (rx * cg - asm * sg * ry) / s
    e1y = (ry * cg + asm * sg * rx) / s
    ex, ey = cx + b1 * e1x, cy + b1 * e1y
    e2x, e2y = (ex - dx) / b2, (ey - dy) / b2
    n1x, n1y, n2x, n2y = -e1y, e1x, -e2y, e2x
    k1x, k1y, k2x, k2y = b1 * n1x, b1 * n1y, -b2 * n2x, -b2 * n2y
    inv = 1.0 / (k1x * k2y - k2x * k1y)
    px, py = cx + p * e1x + h * n1x, cy + p * e1y + h * n1y
    press = prm[0] == 1.0
    rod, guide = prm[13], prm[14]
    cp = sp = 0.0
    inv_rs = 1.0
    if press:
        cp = (guide - px) / rod
        sp = -math.sqrt(1.0 - cp * cp) if abs(cp) < 1.0 else np.nan
        inv_rs = 1.0 / (rod * sp)
    X[0, 0, 0], X[0, 0, 1] = 0.0, 0.0
    X[0, 1, 0], X[0, 1, 1] = ground, 0.0
    X[0, 2, 0], X[0, 2, 1] = cx, cy
    X[0, 3, 0], X[0, 3, 1] = dx, dy
    X[0, 4, 0], X[0, 4, 1] = ex, ey
    X[0, 5, 0], X[0, 5, 1] = px, py
    X[0, 6, 0], X[0, 6, 1] = guide, py + rod * sp
    for k in range(3):
        w1 = 1.0 if k != 1 else 0.0
        w2 = 1.0 if k != 0 else 0.0
        for j in range(2):
            V[k, 0, j] = V[k, 1, j] = A[k, 0, j] = A[k, 1, j] = 0.0
        # C' = r1 n(q1) w1, C'' = -r1 e(q1) w1^2 (q1'' = 0); D likewise
        vcx, vcy = -r1 * s1q * w1, r1 * c1q * w1
        acx, acy = -r1 * c1q * w1 * w1, -r1 * s1q * w1 * w1
        vdx, vdy = -r2 * s2q * w2, r2 * c2q * w2
        adx, ady = -r2 * c2q * w2 * w2, -r2 * s2q * w2 * w2
        rhx, rhy = vdx - vcx, vdy - vcy
        p1d = (rhx * k2y - k2x * rhy) * inv
        p2d = (k1x * rhy - rhx * k1y) * inv
        rhx = adx - acx + b1 * e1x * p1d * p1d - b2 * e2x * p2d * p2d
        rhy = ady - acy + b1 * e1y * p1d * p1d - b2 * e2y * p2d * p2d
        p1dd = (rhx * k2y - k2x * rhy) * inv
        p2dd = (k1x * rhy - rhx * k1y) * inv
        V[k, 2, 0], V[k, 2, 1], A[k, 2, 0], A[k, 2, 1] = vcx, vcy, acx, acy
        V[k, 3, 0], V[k, 3, 1], A[k, 3, 0], A[k, 3, 1] = vdx, vdy, adx, ady
        V[k, 4, 0], V[k, 4, 1] = vcx + b1 * n1x * p1d, vcy + b1 * n1y * p1d
        A[k, 4, 0] = acx + b1 * (n1x * p1dd - e1x * p1d * p1d)
        A[k, 4, 1] = acy + b1 * (n1y * p1dd - e1y * p1d * p1d)
        tx, ty = p * n1x - h * e1x, p * n1y - h * e1y
        vpx, vpy = vcx + tx * p1d, vcy + ty * p1d
        apx = acx + tx * p1dd - (p * e1x + h * n1x) * p1d * p1d
        apy = acy + ty * p1dd - (p * e1y + h * n1y) * p1d * p1d
        V[k, 5, 0], V[k, 5, 1], A[k, 5, 0], A[k, 5, 1] = vpx, vpy, apx, apy
        ANG[k, 0, 1], ANG[k, 0, 2] = w1, 0.0
        ANG[k, 1, 1], ANG[k, 1, 2] = w2, 0.0
        ANG[k, 2, 1], ANG[k, 2, 2] = p1d, p1dd
        ANG[k, 3, 1], ANG[k, 3, 2] = p2d, p2dd
        if press:                          # the slider dyad P -> G on the guide x = guide
            psid = vpx * inv_rs
            psidd = (apx - rod * cp * psid * psid) * inv_rs
            V[k, 6, 0], V[k, 6, 1] = 0.0, vpy + rod * cp * psid
            A[k, 6, 0], A[k, 6, 1] = 0.0, apy + rod * (cp * psidd - sp * psid * psid)
            ANG[k, 4, 1], ANG[k, 4, 2] = psid, psidd
        else:
            V[k, 6, 0] = V[k, 6, 1] = A[k, 6, 0] = A[k, 6, 1] = 0.0
            ANG[k, 4, 1] = ANG[k, 4, 2] = 0.0


@cached_njit(cache=True, error_model="numpy", fastmath=_FAST, forceinline=True)
def direct_terms(q1, q2, w1, w2, prm):
    """``(m11, m12, m22, c1, c2, dV/dq1, dV/dq2, u, u1, u2)`` at one state: the first ten
    of :func:`direct_terms_acc` (LLVM drops the eleventh where it is not used)."""
    m11, m12, m22, c1, c2, g1, g2, u, u1, u2, _ = direct_terms_acc(q1, q2, w1, w2, prm)
    return m11, m12, m22, c1, c2, g1, g2, u, u1, u2


@cached_njit(cache=True, error_model="numpy", fastmath=_FAST, forceinline=True)
def direct_terms_acc(q1, q2, w1, w2, prm):
    """``(m11, m12, m22, c1, c2, dV/dq1, dV/dq2, u, u1, u2, u_vv)`` at one state, directly
    (module docstring: the direct route), in scalars; ``prm`` from :func:`pack`: the
    differential's (:func:`_differential_terms`) or the five-bar's and the press'
    (:func:`planar_terms_acc`). NaN where the mechanism does not assemble.
    [kg m^2, N m, N m, m, m/rad, m/s^2]"""
    if prm[0] == _DIFF_FLAG:
        return _differential_terms(q1, q2, w1, w2, prm)
    return planar_terms_acc(q1, q2, w1, w2, prm)


def loop_prm(prm: np.ndarray) -> np.ndarray:
    """``prm`` (from :func:`pack`) as the ideal loop's kernels take it
    (:func:`loop_terms_acc`): a five-bar's or a press' row as it is, the differential's as
    a ``(1, n)`` view, so that its rank, a type, selects its terms at compile time."""
    return prm[None, :] if prm[0] == _DIFF_FLAG else prm


def loop_terms_acc(q1, q2, w1, w2, prm):
    """The eleven terms of :func:`direct_terms_acc` for the ideal loop's kernels, ``prm``
    from :func:`loop_prm`: one row, a five-bar's or a press' (:func:`planar_terms_acc`);
    a ``(1, n)`` array, the differential's (:func:`_differential_terms` of its row).

    Numba compiles the kernels once per rank of ``prm``, each with one of the two, so the
    planar machines' right-hand side carries no test of the differential's flag (which
    cost the RK4 kernel ~10 %: 1.33 -> 1.47 ms, README).  In Python: the dispatching
    :func:`direct_terms_acc` on the row."""
    return direct_terms_acc(q1, q2, w1, w2, np.asarray(prm).reshape(-1))


@overload(loop_terms_acc, jit_options={"error_model": "numpy", "fastmath": _FAST},
          inline="always")
def _loop_terms_acc(q1, q2, w1, w2, prm):
    if prm.ndim == 1:
        def planar(q1, q2, w1, w2, prm):
            return planar_terms_acc(q1, q2, w1, w2, prm)
        return planar

    def differential(q1, q2, w1, w2, prm):
        return _differential_terms(q1, q2, w1, w2, prm[0])
    return differential


@cached_njit(cache=True, error_model="numpy", fastmath=_FAST, forceinline=True)
def planar_terms_acc(q1, q2, w1, w2, prm):
    """:func:`direct_terms_acc` of a five-bar or a press (``prm`` of :func:`pack`, not the
    differential's, which this does not test for): the loops that only ever take these
    (:mod:`hymac.simulation.two_input_kernel` and its adaptive integrators) call it
    directly, without the flag's branch in their dependent chain (it cost the press' RK4
    kernel 1.32 -> 1.47 ms a run, measured A/B at 0ae0f05).

    The positions once, with one shared sine/cosine per crank
    (:func:`hymac.linkage._sincos.sincos`); the Jacobian columns from the loop's velocity
    equation (V) of :mod:`.five_bar` (one inverse of its matrix for both columns and the
    accelerations) and the rod's ``psi_k = (dP_x/dq_k) / (c sin psi)``; the velocity-product
    accelerations ``a = J' q'`` at the state's rates from the acceleration equations of
    :mod:`.five_bar` and :mod:`.seven_link` with ``q'' = 0``; then::

        M_ij = sum_ab K_ab J_a,i . J_b,j + sum I W_i W_j
        c_i  = sum_ab K_ab J_a,i . a_b   + sum I W_i (W' q')

    and ``u_vv = n . a_out``, the output's velocity-product acceleration
    ``q'^T (d^2 u / dq^2) q'`` (so that ``u'' = u1 q1'' + u2 q2'' + u_vv``) [m/s^2].
    """
    ground, r1, r2, b1, b2, asm = prm[1], prm[2], prm[3], prm[4], prm[5], prm[6]
    p, h = prm[7], prm[8]
    s1q, c1q = sincos(q1)
    s2q, c2q = sincos(q2)
    # positions: the circle intersection of the loop with ``k = b1^2 - b2^2 + s^2``,
    # ``cos g / s = k / (2 b1 s^2)`` and ``sin g / s = sqrt(4 b1^2 s^2 - k^2) / (2 b1 s^2)``
    # (one division and one square root side by side, not in a row); the radicand as
    # ``((b1 + b2)^2 - s^2) (s^2 - (b1 - b2)^2)`` (sympy, tests): one subtraction from
    # ``s^2`` each, beside ``k``, and no cancellation where it vanishes (the loop's
    # singularity)
    cx, cy = r1 * c1q, r1 * s1q
    dx, dy = ground + r2 * c2q, r2 * s2q
    rx, ry = dx - cx, dy - cy
    ss = rx * rx + ry * ry
    k = b1 * b1 - b2 * b2 + ss
    disc = ((b1 + b2) * (b1 + b2) - ss) * (ss - (b1 - b2) * (b1 - b2))
    root = math.sqrt(disc) if disc >= 0.0 else np.nan
    rdisc = 1.0 / disc                              # beside the root, not after it
    w = prm[_N_PRM + 16] / ss                       # 1 / (2 b1 s^2)
    ca, sa = k * w, asm * root * w                  # cos g / s, sigma sin g / s
    e1x = rx * ca - ry * sa
    e1y = ry * ca + rx * sa
    ex, ey = cx + b1 * e1x, cy + b1 * e1y
    gx, gy = ex - dx, ey - dy                       # E - D = b2 e2
    # the loop's matrix [b1 n1, -b2 n2] (n = e rotated by +90 deg) and its inverse: its
    # determinant b1 (e1y gx - e1x gy) = -b1 sa s^2 = -sigma root / 2 in closed form
    # (sympy, tests), so ``inv = -2 sigma / root = -2 sigma root / disc`` comes from the
    # root and ``1 / disc`` side by side, off the chain through e1 and E (and without the
    # cancellation of the product form near the loop's singularity, root -> 0)
    k1x, k1y, k2x, k2y = -b1 * e1y, b1 * e1x, gy, -gx
    inv = -2.0 * asm * root * rdisc
    # Jacobian columns (q' = e1, e2): C' = r1 n(q1), D' = r2 n(q2), rhs D' - C'
    jc1x, jc1y = -cy, cx
    jd2x, jd2y = -r2 * s2q, r2 * c2q
    p11 = (-jc1x * k2y + k2x * jc1y) * inv          # phi1 by q1
    p21 = (-k1x * jc1y + jc1x * k1y) * inv          # phi2 by q1
    p12 = (jd2x * k2y - k2x * jd2y) * inv           # phi1 by q2
    p22 = (k1x * jd2y - jd2x * k1y) * inv           # phi2 by q2
    tx, ty = -p * e1y - h * e1x, p * e1x - h * e1y  # dP/dphi1 = p n1 - h e1
    jp1x, jp1y = jc1x + tx * p11, jc1y + ty * p11
    jp2x, jp2y = tx * p12, ty * p12
    # velocity-product accelerations at the rates (w1, w2), q'' = 0
    f1 = w1 * p11 + w2 * p12                        # phi1'
    f2 = w1 * p21 + w2 * p22                        # phi2'
    ww1, ww2 = w1 * w1, w2 * w2
    acx, acy = -cx * ww1, -cy * ww1
    d2x, d2y = r2 * c2q, r2 * s2q                   # D - B
    adx, ady = -d2x * ww2, -d2y * ww2
    ff = f1 * f1
    b1f, f22 = b1 * ff, f2 * f2
    rhx = adx - acx + e1x * b1f - gx * f22
    rhy = ady - acy + e1y * b1f - gy * f22
    f1d = (rhx * k2y - k2x * rhy) * inv             # phi1''
    f2d = (k1x * rhy - rhx * k1y) * inv             # phi2''
    apx = acx + tx * f1d - (p * e1x - h * e1y) * ff
    apy = acy + ty * f1d - (p * e1y + h * e1x) * ff
    px, py = cx + p * e1x - h * e1y, cy + p * e1y + h * e1x
    # the loop's bodies (prm[_N_PRM:], :data:`DIRECT`) in the coupler's frame (e1, n1):
    # every loop Jacobian and velocity-product acceleration is a combination of the crank
    # pins C, D - B, their normals and (e1, n1), so M and c take six dot products of
    # them and the constants of :func:`_direct_coefficients` (module docstring, "the
    # loop's bodies in the coupler's frame"; sympy, tests)
    o = _N_PRM
    ce, cn = cx * e1x + cy * e1y, cy * e1x - cx * e1y          # C . e1, C . n1
    de, dn = d2x * e1x + d2y * e1y, d2y * e1x - d2x * e1y      # (D - B) . e1, . n1
    cd, cxd = cx * d2x + cy * d2y, cx * d2y - cy * d2x          # C . (D - B), C x (D - B)
    a2, kdh, kdb, i2 = prm[o + 18], prm[o + 21], prm[o + 22], prm[o + 9]
    l1 = prm[o + 19] * ce + prm[o + 20] * cn
    l2 = prm[o + 19] * cn - prm[o + 20] * ce
    m11 = prm[o + 17] + p11 * (2.0 * l1 + a2 * p11) + i2 * (p21 * p21)
    m12 = p12 * (l1 + a2 * p11) + kdh * cd + kdb * (p11 * de) + i2 * (p21 * p22)
    m22 = prm[o + 1] + p12 * (a2 * p12 + 2.0 * kdb * de) + i2 * (p22 * p22)
    z = a2 * f1d - ww1 * l2 - kdb * (ww2 * dn)
    c1 = p11 * z + l1 * f1d + l2 * ff - kdh * (ww2 * cxd) + i2 * (p21 * f2d)
    c2 = p12 * z + kdh * (ww1 * cxd) + kdb * (f1d * de + ff * dn) + i2 * (p22 * f2d)
    je1y, je2y = cx + k1y * p11, k1y * p12          # dE_y/dq (gravity)
    g1 = prm[o + 11] * cx + prm[o + 13] * je1y + prm[o + 14] * jp1y
    g2 = prm[o + 12] * r2 * c2q + prm[o + 13] * je2y + prm[o + 14] * jp2y
    nx, ny = prm[9], prm[10]
    if prm[0] == 1.0:                   # the slider dyad P -> G on the guide x = guide
        rod, guide = prm[13], prm[14]
        # rod c cos psi = x_g - P_x, rod c sin psi = -sqrt(c^2 - (x_g - P_x)^2) = rho, and
        # 1 / rho = -sqrt(.) / (.) (the root and the division side by side)
        rc = guide - px
        dd = (rod - rc) * (rod + rc)                      # c^2 - rc^2, factored (sympy)
        root = math.sqrt(dd) if dd > 0.0 else np.nan
        rho = -root
        inv_rs = -root * (1.0 / dd)
        s1, s2 = jp1x * inv_rs, jp2x * inv_rs             # psi by q1, q2
        jg1, jg2 = jp1y + rc * s1, jp2y + rc * s2         # the ram's dy_G/dq
        f3 = w1 * s1 + w2 * s2                            # psi'
        f3d = (apx - rc * f3 * f3) * inv_rs               # psi''
        agy = apy + rc * f3d - rho * f3 * f3
        kpg, kgg, i3 = prm[o + 6], prm[o + 7], prm[o + 10]
        m11 += kpg * (jp1y * jg1) + kgg * (jg1 * jg1) + i3 * s1 * s1
        m12 += 0.5 * kpg * (jp1y * jg2 + jg1 * jp2y) + kgg * (jg1 * jg2) + i3 * s1 * s2
        m22 += kpg * (jp2y * jg2) + kgg * (jg2 * jg2) + i3 * s2 * s2
        c1 += 0.5 * kpg * (jp1y * agy + jg1 * apy) + kgg * (jg1 * agy) + i3 * s1 * f3d
        c2 += 0.5 * kpg * (jp2y * agy + jg2 * apy) + kgg * (jg2 * agy) + i3 * s2 * f3d
        g1 += prm[o + 15] * jg1
        g2 += prm[o + 15] * jg2
        u = nx * guide + ny * (py + rho) - prm[11]
        return m11, m12, m22, c1, c2, g1, g2, u, ny * jg1, ny * jg2, ny * agy
    u = nx * px + ny * py - prm[11]
    return (m11, m12, m22, c1, c2, g1, g2, u, nx * jp1x + ny * jp1y, nx * jp2x + ny * jp2y,
            nx * apx + ny * apy)


@cached_njit(cache=True, error_model="numpy", fastmath=_FAST, forceinline=True)
def _differential_terms(q1, q2, w1, w2, prm):
    """The eleven terms of :func:`direct_terms_acc` for the differential (module docstring;
    ``prm`` :data:`DIFFERENTIAL`): the slider-crank's closed forms of
    :func:`hymac.linkage.inertia.inertia_kernel` at ``theta_3``, the differential's linear
    map to the inputs. [kg m^2, N m, N m, m, m/rad, m/s^2]"""
    k1, k2 = prm[1], prm[2]
    r, l, y = prm[6], prm[7], prm[8]
    j0, j3, m3, lam, m4 = prm[9], prm[10], prm[11], prm[12], prm[13]
    st, ct = sincos(prm[3] + k1 * q1 + k2 * q2)
    e = y - r * st                                  # l sin phi
    dd = (l - e) * (l + e)
    q = math.sqrt(dd) if dd > 0.0 else np.nan      # l cos phi
    p1 = -r * ct / q                                # phi'
    p2 = (r * st + e * p1 * p1) / q                 # phi''
    x1 = r * st + e * p1                            # dx/dtheta [m/rad]
    x2 = r * ct + q * p1 * p1 + e * p2              # d^2x/dtheta^2 [m/rad^2]
    kk = 1.0 - lam
    gx, gy = kk * r * st + lam * x1, kk * r * ct   # the rod's centroid velocity / theta'
    J = j0 + j3 * p1 * p1 + m3 * (gx * gx + gy * gy) + m4 * x1 * x1
    dJ = 2.0 * (j3 * p1 * p2 + m3 * (gx * (kk * r * ct + lam * x2) - gy * kk * r * st)
                + m4 * x1 * x2)
    w3 = k1 * w1 + k2 * w2
    h = 0.5 * dJ * w3 * w3
    u = prm[14] - (r * ct + q) - prm[15]
    return (prm[4] + J * k1 * k1, J * k1 * k2, prm[5] + J * k2 * k2, h * k1, h * k2, 0.0,
            0.0, u, x1 * k1, x1 * k2, x2 * w3 * w3)


@cached_njit(cache=True, error_model="numpy", inline="always")
def velocity_terms_from_slopes(a11, a12, a22, b11, b12, b22, w1, w2):
    """Lagrange's velocity terms ``c = M' q' - 1/2 d(q'^T M q')/dq`` [N m] of a 2x2 mass
    matrix from its slopes ``dM/dq1 = (a11, a12, a22)`` and ``dM/dq2 = (b11, b12, b22)``
    [kg m^2/rad] at the rates ``w1, w2`` [rad/s] (the polarisation route and the table's
    interpolant both end here; inlined into the caller, under its own compiler flags)."""
    md11 = a11 * w1 + b11 * w2
    md12 = a12 * w1 + b12 * w2
    md22 = a22 * w1 + b22 * w2
    q1w = a11 * w1 * w1 + 2.0 * a12 * w1 * w2 + a22 * w2 * w2
    q2w = b11 * w1 * w1 + 2.0 * b12 * w1 * w2 + b22 * w2 * w2
    c1 = (md11 * w1 + md12 * w2) - 0.5 * q1w
    c2 = (md12 * w1 + md22 * w2) - 0.5 * q2w
    return c1, c2


@cached_njit(cache=True, error_model="numpy", fastmath=_FAST)
def dynamics_terms_into(q1, q2, w1, w2, prm, bodies, X, V, A, ANG):
    """The terms of :func:`dynamics_terms` by the polarisation route (module docstring),
    with the caller's work arrays ``X, V, A: (3, 7, 2)``, ``ANG: (3, 5, 3)`` left holding
    the kinematics of :func:`_kinematics` (the table's nodes read them for ``dM/dq``)."""
    _kinematics(q1, q2, prm, X, V, A, ANG)
    m11 = m12 = m22 = 0.0
    d10 = d11 = d12 = d20 = d21 = d22 = 0.0
    g1 = g2 = 0.0
    grav = prm[12]
    for b in range(bodies.shape[0]):
        mass, inertia = bodies[b, 0], bodies[b, 1]
        i0, i1, f, ia = int(bodies[b, 2]), int(bodies[b, 3]), bodies[b, 4], int(bodies[b, 5])
        if mass != 0.0:
            # centroid Jacobian columns j1, j2 and Hessian h11, h12, h22 (x, y components)
            j1x = (1.0 - f) * V[0, i0, 0] + f * V[0, i1, 0]
            j2x = (1.0 - f) * V[1, i0, 0] + f * V[1, i1, 0]
            a11 = (1.0 - f) * A[0, i0, 0] + f * A[0, i1, 0]
            a22 = (1.0 - f) * A[1, i0, 0] + f * A[1, i1, 0]
            b12 = (1.0 - f) * A[2, i0, 0] + f * A[2, i1, 0]
            h11x, h22x, h12x = a11, a22, 0.5 * (b12 - a11 - a22)
            j1y = (1.0 - f) * V[0, i0, 1] + f * V[0, i1, 1]
            j2y = (1.0 - f) * V[1, i0, 1] + f * V[1, i1, 1]
            a11 = (1.0 - f) * A[0, i0, 1] + f * A[0, i1, 1]
            a22 = (1.0 - f) * A[1, i0, 1] + f * A[1, i1, 1]
            b12 = (1.0 - f) * A[2, i0, 1] + f * A[2, i1, 1]
            h11y, h22y, h12y = a11, a22, 0.5 * (b12 - a11 - a22)
            m11 += mass * (j1x * j1x + j1y * j1y)
            m12 += mass * (j1x * j2x + j1y * j2y)
            m22 += mass * (j2x * j2x + j2y * j2y)
            d10 += 2 * mass * (h11x * j1x + h11y * j1y)
            d11 += mass * ((h11x * j2x + h11y * j2y) + (j1x * h12x + j1y * h12y))
            d12 += 2 * mass * (h12x * j2x + h12y * j2y)
            d20 += 2 * mass * (h12x * j1x + h12y * j1y)
            d21 += mass * ((h12x * j2x + h12y * j2y) + (j1x * h22x + j1y * h22y))
            d22 += 2 * mass * (h22x * j2x + h22y * j2y)
            if grav != 0.0:
                g1 += mass * grav * j1y
                g2 += mass * grav * j2y
        if inertia != 0.0 and ia >= 0:
            wj1, wj2 = ANG[0, ia, 1], ANG[1, ia, 1]
            wh11, wh22 = ANG[0, ia, 2], ANG[1, ia, 2]
            wh12 = 0.5 * (ANG[2, ia, 2] - wh11 - wh22)
            m11 += inertia * (wj1 * wj1)
            m12 += inertia * (wj1 * wj2)
            m22 += inertia * (wj2 * wj2)
            d10 += 2 * inertia * (wh11 * wj1)
            d11 += inertia * ((wh11 * wj2) + (wj1 * wh12))
            d12 += 2 * inertia * (wh12 * wj2)
            d20 += 2 * inertia * (wh12 * wj1)
            d21 += inertia * ((wh12 * wj2) + (wj1 * wh22))
            d22 += 2 * inertia * (wh22 * wj2)
    c1, c2 = velocity_terms_from_slopes(d10, d11, d12, d20, d21, d22, w1, w2)
    io = int(prm[15])
    nx, ny = prm[9], prm[10]
    u = nx * X[0, io, 0] + ny * X[0, io, 1] - prm[11]
    u1 = nx * V[0, io, 0] + ny * V[0, io, 1]
    u2 = nx * V[1, io, 0] + ny * V[1, io, 1]
    return m11, m12, m22, c1, c2, g1, g2, u, u1, u2


@cached_njit(cache=True, error_model="numpy")
def dynamics_terms(q1, q2, w1, w2, prm, bodies):
    """``(m11, m12, m22, c1, c2, dV/dq1, dV/dq2, u, u1, u2)`` at one state, by the direct
    route (:func:`direct_terms`; ``bodies`` is not read, ``prm`` holds their coefficients).
    [kg m^2, N m, N m, m, m/rad]"""
    return direct_terms(q1, q2, w1, w2, prm)


@cached_njit(cache=True, error_model="numpy")
def outputs(q1, q2, prm):
    """The output ``u`` [m] at the states ``(q1[i], q2[i])`` [rad] (the positions of
    :func:`direct_terms`; NaN where the mechanism does not assemble)."""
    n = q1.shape[0]
    u = np.empty(n)
    for i in range(n):
        u[i] = direct_terms(q1[i], q2[i], 0.0, 0.0, prm)[7]
    return u


class _M:
    __slots__ = ("m11", "m12", "m22")

    def __init__(self, m11, m12, m22):
        self.m11, self.m12, self.m22 = m11, m12, m22


class CompiledTerms:
    """``terms(q1, q2, w1, w2)`` with the return structure of
    :meth:`PlanarTwoInput.dynamics_terms`, ``(M, (c1, c2), (g1, g2), (u, u1, u2))``,
    computed by the compiled :func:`dynamics_terms` of ``linkage``."""

    def __init__(self, linkage):
        self.prm, self.bodies = pack(linkage)

    def __call__(self, q1, q2, w1, w2):
        m11, m12, m22, c1, c2, g1, g2, u, u1, u2 = dynamics_terms(
            float(q1), float(q2), float(w1), float(w2), self.prm, self.bodies)
        return _M(m11, m12, m22), (c1, c2), (g1, g2), (u, u1, u2)
