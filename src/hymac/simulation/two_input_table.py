"""A tabulated form of the two-input linkage's configuration terms for the closed loop.

The closed loop (:mod:`hymac.simulation.two_input_kernel`) spends most of a right-hand side
in the linkage's exact terms (:func:`hymac.linkage.two_input.compiled.dynamics_terms_into`:
the loop's second-order kinematics and six bodies, ~0.4-0.6 us).  The configuration-
dependent part of them is five scalar functions of ``(q1, q2)``: the mass matrix
``m11, m12, m22`` [kg m^2], the potential ``V = g sum m y_G`` [J] and the output ``u`` [m].
This module tabulates them on a band around the designed motion, in the coordinates::

    phi = (q1 - q1(0)) mod 2 pi,        d = q2 - q2(0) - c(phi),   |d| <= band

with ``c`` the servo command spline of the loop (the designed servo angle at that phase):
a rectangle in ``(phi, d)`` holds every configuration the loop visits while it tracks its
command (a rectangle in ``(q1, q2)`` would hold configurations that do not assemble).
Each function is a bicubic Hermite interpolant ``f(phi, d)`` (values, both slopes and the
cross slope at the nodes, ``cells x band_cells`` cells; the slopes exact from the terms'
Jacobians via ``f_phi = F_1 + c' F_2``, ``f_d = F_2``, the cross slope a central difference
of ``f_phi`` in ``d`` over :data:`CROSS_STEP`), and everything else is *derived from the
interpolant*::

    dM/dq2 = f_d,   dM/dq1 = f_phi - c'(phi) f_d,   dV/dq = likewise,  (u_1, u_2) likewise
    c(q, q') = (dM/dt) q' - 1/2 [q'^T dM/dq1 q', q'^T dM/dq2 q']

so that the tabulated machine is an exact Lagrangian system with mass matrix ``M_tab`` and
potential ``V_tab`` (C1 functions): its energy balance holds to the integrator's accuracy,
not only to the table's (as the slider-crank's tabulated kernel, :mod:`.tabulated`).

Error: O(h^4) in the values, O(h^3) in the slopes (``h`` the cell size), the third
derivative of ``c`` jumping at its knots; :func:`table_error` measures the largest error
of each group (M, dM/dq, dV/dq, u, du/dq) relative to the group's largest exact value, at
the cell centres (where the Hermite error peaks) and at off-node samples.  Outside the band
(a loop that strays from its command by more than ``band``) the kernel uses the exact
terms.
"""

from __future__ import annotations

import math

import numpy as np

from hymac._jit import cached_njit
from hymac._validate import COMMAND_LIMITS
from hymac.errors import InputError
from hymac.linkage.two_input.compiled import dynamics_terms_into, velocity_terms_from_slopes

__all__ = ["build_table", "table_terms", "reduce_period", "table_error", "TABLE_TOLERANCE", "DEFAULT_BAND",
           "BAND_CELLS", "CROSS_STEP", "FUNCTIONS", "TABLE_PRM"]

#: The tabulated functions, in the table's order.
FUNCTIONS = ("m11", "m12", "m22", "V", "u")
#: Slots of the table's parameter row.
TABLE_PRM = ("cells", "band_cells", "inv_h_phi", "band", "inv_h_d", "gravity")
#: Largest relative error of any group that a table may have (:func:`table_error`); a
#: table that misses it is not used (the exact terms are).
TABLE_TOLERANCE = 1e-6
#: Half-width of the band in ``d``: the servo crank's deviation from its command. [rad]
DEFAULT_BAND = 0.25
#: Cells across the band.
BAND_CELLS = 16
#: Step of the central difference of the cross slope. [rad]
CROSS_STEP = 1e-5
_NF = len(FUNCTIONS)
#: The evaluation's one fast-math flag: multiply-adds fused (one rounding instead of two,
#: half the latency of the Horner chains).
_CONTRACT = {"contract"}

# Hermite basis: the coefficients of s^0..s^3 of (h00, h10, h01, h11) on [0, 1]
_B = np.array([[1.0, 0.0, 0.0, 0.0],       # value at 0
               [0.0, 1.0, 0.0, 0.0],       # slope at 0 (times h)
               [-3.0, -2.0, 3.0, -1.0],    # value at 1, slope at 1
               [2.0, 1.0, -2.0, 1.0]])


@cached_njit(cache=True, error_model="numpy")
def _node_values(q1, q2, prm, bodies):
    """``(n, 5, 3)``: the :data:`FUNCTIONS` at ``(q1[i], q2[i])`` with their slopes by q1
    and q2 (the exact compiled terms; ``V`` from the centroids' heights)."""
    n = q1.shape[0]
    out = np.empty((n, _NF, 3))
    X = np.empty((3, 7, 2))
    V = np.empty((3, 7, 2))
    A = np.empty((3, 7, 2))
    ANG = np.empty((3, 5, 3))
    grav = prm[12]
    for i in range(n):
        m11, m12, m22, c1, c2, g1, g2, u, u1, u2 = dynamics_terms_into(
            q1[i], q2[i], 0.0, 0.0, prm, bodies, X, V, A, ANG)
        # dM/dq from the velocity terms at the unit rate sets would need three calls; the
        # derivative terms are recomputed here from the kinematics just filled in
        d = _mass_gradient(bodies, V, A, ANG)
        pot = 0.0
        for b in range(bodies.shape[0]):
            f = bodies[b, 4]
            pot += bodies[b, 0] * ((1.0 - f) * X[0, int(bodies[b, 2]), 1]
                                   + f * X[0, int(bodies[b, 3]), 1])
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = m11, d[0], d[1]
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = m12, d[2], d[3]
        out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = m22, d[4], d[5]
        out[i, 3, 0], out[i, 3, 1], out[i, 3, 2] = grav * pot, g1, g2
        out[i, 4, 0], out[i, 4, 1], out[i, 4, 2] = u, u1, u2
    return out


@cached_njit(cache=True, error_model="numpy")
def _mass_gradient(bodies, V, A, ANG):
    """``(dm11/dq1, dm11/dq2, dm12/dq1, dm12/dq2, dm22/dq1, dm22/dq2)`` from the filled
    kinematics arrays (the derivative sums of :func:`dynamics_terms_into`)."""
    d = np.zeros(6)
    for b in range(bodies.shape[0]):
        mass, inertia = bodies[b, 0], bodies[b, 1]
        i0, i1, f, ia = int(bodies[b, 2]), int(bodies[b, 3]), bodies[b, 4], int(bodies[b, 5])
        if mass != 0.0:
            for c in range(2):
                j1 = (1.0 - f) * V[0, i0, c] + f * V[0, i1, c]
                j2 = (1.0 - f) * V[1, i0, c] + f * V[1, i1, c]
                h11 = (1.0 - f) * A[0, i0, c] + f * A[0, i1, c]
                h22 = (1.0 - f) * A[1, i0, c] + f * A[1, i1, c]
                h12 = 0.5 * ((1.0 - f) * A[2, i0, c] + f * A[2, i1, c] - h11 - h22)
                d[0] += 2.0 * mass * h11 * j1
                d[1] += 2.0 * mass * h12 * j1
                d[2] += mass * (h11 * j2 + j1 * h12)
                d[3] += mass * (h12 * j2 + j1 * h22)
                d[4] += 2.0 * mass * h12 * j2
                d[5] += 2.0 * mass * h22 * j2
        if inertia != 0.0 and ia >= 0:
            wj1, wj2 = ANG[0, ia, 1], ANG[1, ia, 1]
            wh11, wh22 = ANG[0, ia, 2], ANG[1, ia, 2]
            wh12 = 0.5 * (ANG[2, ia, 2] - wh11 - wh22)
            d[0] += 2.0 * inertia * wh11 * wj1
            d[1] += 2.0 * inertia * wh12 * wj1
            d[2] += inertia * (wh11 * wj2 + wj1 * wh12)
            d[3] += inertia * (wh12 * wj2 + wj1 * wh22)
            d[4] += 2.0 * inertia * wh12 * wj2
            d[5] += 2.0 * inertia * wh22 * wj2
    return d


def _node_grid(q10, q20, command, prm, bodies, cells, band, band_cells, shift=0.0):
    """``(f, f_phi, f_d)`` of the :data:`FUNCTIONS` on the ``(cells + 1) x (band_cells + 1)``
    nodes (``shift`` added to ``d``); NaN where the mechanism does not assemble."""
    phi = np.arange(cells + 1) * (2.0 * math.pi / cells)
    d = np.linspace(-band, band, band_cells + 1) + shift
    c, cp = command(phi), command(phi, 1)
    q1 = np.repeat(q10 + phi, band_cells + 1)
    q2 = (q20 + c[:, None] + d[None, :]).ravel()
    v = _node_values(q1, np.ascontiguousarray(q2), prm, bodies).reshape(
        cells + 1, band_cells + 1, _NF, 3)
    f, f1, f2 = v[..., 0], v[..., 1], v[..., 2]
    return f, f1 + cp[:, None, None] * f2, f2


def build_table(q10, q20, command, prm, bodies, cells=1024, band=DEFAULT_BAND,
                band_cells=BAND_CELLS):
    """``(table, table_prm)`` of :func:`table_terms`: the bicubic coefficients, shape
    ``(band_cells, cells, 5, 4, 4)`` flattened (``[.., m, n]`` of ``s^m t^n`` with ``s, t``
    the cell's local coordinates in ``phi`` and ``d``), and the row :data:`TABLE_PRM`.

    Parameters
    ----------
    q10, q20 : float
        The cranks at the start of the loop's phase. [rad]
    command : CubicSpline
        The servo command ``c(phi)`` (periodic over one turn). [rad]
    prm, bodies : ndarray
        The linkage (:func:`hymac.linkage.two_input.compiled.pack`).
    cells, band_cells : int
        Cells over one turn in ``phi`` (16 ... 65536) and across the band (2 ... 256).
    band : float
        Half-width of the band in ``d``. [rad]

    Raises
    ------
    InputError
        Bad sizes, or the mechanism does not assemble somewhere in the band (a smaller
        ``band``, or the exact terms).
    """
    lo, hi, _ = COMMAND_LIMITS[("two-input", "--kernel-table")]
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or not lo <= cells <= hi:
        raise InputError("kernel_table", cells, f"must be a whole number of {lo} ... {hi} cells")
    if isinstance(band_cells, bool) or not isinstance(band_cells, (int, np.integer)) \
            or not 2 <= band_cells <= 256:
        raise InputError("table_band_cells", band_cells, "must be a whole number of 2 ... 256")
    if not (math.isfinite(band) and 0.0 < band < math.pi):
        raise InputError("table_band", band, "must be in (0, pi) rad")
    cells, band_cells = int(cells), int(band_cells)
    f, fp, fd = _node_grid(q10, q20, command, prm, bodies, cells, band, band_cells)
    _, fp_hi, _ = _node_grid(q10, q20, command, prm, bodies, cells, band, band_cells, CROSS_STEP)
    _, fp_lo, _ = _node_grid(q10, q20, command, prm, bodies, cells, band, band_cells, -CROSS_STEP)
    fpd = (fp_hi - fp_lo) / (2.0 * CROSS_STEP)
    if not all(np.all(np.isfinite(z)) for z in (f, fp, fd, fpd)):
        raise InputError("table_band", band, "the mechanism does not assemble everywhere in "
                         "the band around the designed servo motion: give a smaller band")
    h1, h2 = 2.0 * math.pi / cells, 2.0 * band / band_cells
    # corner data of every cell: G[a, b] = [[f, h2 f_d], [h1 f_phi, h1 h2 f_phi_d]] at the
    # corner (i + a, j + b), arranged as the 4 x 4 matrix of the Hermite form
    G = np.empty((cells, band_cells, _NF, 4, 4))
    for a in (0, 1):
        for b in (0, 1):
            sl = (slice(a, cells + a), slice(b, band_cells + b))
            G[:, :, :, 2 * a, 2 * b] = f[sl]
            G[:, :, :, 2 * a, 2 * b + 1] = h2 * fd[sl]
            G[:, :, :, 2 * a + 1, 2 * b] = h1 * fp[sl]
            G[:, :, :, 2 * a + 1, 2 * b + 1] = h1 * h2 * fpd[sl]
    coef = np.einsum("ma,ijkab,nb->jikmn", _B, G, _B)      # rows of constant d: a loop
    # that tracks its command reads the table sequentially
    # a cell's 80 coefficients: m11, m12, m22, V interleaved ([m, n, function]: one row of
    # four adjacent values per power s^m t^n), then u ([m, n])
    cell = np.concatenate([coef[:, :, :4].transpose(0, 1, 3, 4, 2).reshape(
        band_cells, cells, 64), coef[:, :, 4].reshape(band_cells, cells, 16)], axis=2)
    tprm = np.array([cells, band_cells, 1.0 / h1, band, 1.0 / h2,
                     1.0 if np.any(f[..., 3] != 0.0) else 0.0], float)
    return np.ascontiguousarray(cell.ravel()), tprm


@cached_njit(cache=True, error_model="numpy", forceinline=True)
def reduce_period(y, period):
    """``y mod period`` in ``[0, period]`` without a library call: Python's ``%`` (and
    ``fmod``), bit for bit, for ``y`` in ``(-period, 2 period)`` (``y``, ``y - period``
    exact by Sterbenz' lemma, ``y + period``); beyond, ``y - floor(y / period) period``
    (one rounding of ``y`` at most, where ``fmod`` is exact).  NaN stays NaN."""
    if y >= period:
        if y < 2.0 * period:
            return y - period
        y = y - math.floor(y / period) * period
        if y >= period:
            return y - period
        return y + period if y < 0.0 else y
    if y < 0.0:
        if y > -period:
            return y + period
        y = y - math.floor(y / period) * period
        return y + period if y < 0.0 else y
    return y


@cached_njit(cache=True, error_model="numpy", forceinline=True, fastmath=_CONTRACT)
def _bicubic(tab, o, s, t):
    """``(f, df/ds, df/dt)`` of the cell polynomial ``sum tab[o + 4 m + n] s^m t^n``
    (Horner in ``t``, then in ``s``)."""
    p0 = tab[o] + t * (tab[o + 1] + t * (tab[o + 2] + t * tab[o + 3]))
    p1 = tab[o + 4] + t * (tab[o + 5] + t * (tab[o + 6] + t * tab[o + 7]))
    p2 = tab[o + 8] + t * (tab[o + 9] + t * (tab[o + 10] + t * tab[o + 11]))
    p3 = tab[o + 12] + t * (tab[o + 13] + t * (tab[o + 14] + t * tab[o + 15]))
    d0 = tab[o + 1] + t * (2.0 * tab[o + 2] + t * (3.0 * tab[o + 3]))
    d1 = tab[o + 5] + t * (2.0 * tab[o + 6] + t * (3.0 * tab[o + 7]))
    d2 = tab[o + 9] + t * (2.0 * tab[o + 10] + t * (3.0 * tab[o + 11]))
    d3 = tab[o + 13] + t * (2.0 * tab[o + 14] + t * (3.0 * tab[o + 15]))
    return (p0 + s * (p1 + s * (p2 + s * p3)), p1 + s * (2.0 * p2 + s * (3.0 * p3)),
            d0 + s * (d1 + s * (d2 + s * d3)))


@cached_njit(cache=True, error_model="numpy", forceinline=True, fastmath=_CONTRACT)
def _row4(tab, r, t):
    """The polynomials in ``t`` of one power ``s^m`` of the four interleaved functions at
    ``tab[r + 4 n + k]`` (``k`` the function): values ``p_k(t)`` and slopes."""
    a0, a1, a2, a3 = tab[r], tab[r + 1], tab[r + 2], tab[r + 3]
    b0, b1, b2, b3 = tab[r + 4], tab[r + 5], tab[r + 6], tab[r + 7]
    c0, c1, c2, c3 = tab[r + 8], tab[r + 9], tab[r + 10], tab[r + 11]
    e0, e1, e2, e3 = tab[r + 12], tab[r + 13], tab[r + 14], tab[r + 15]
    return (a0 + t * (b0 + t * (c0 + t * e0)), a1 + t * (b1 + t * (c1 + t * e1)),
            a2 + t * (b2 + t * (c2 + t * e2)), a3 + t * (b3 + t * (c3 + t * e3)),
            b0 + t * (2.0 * c0 + t * (3.0 * e0)), b1 + t * (2.0 * c1 + t * (3.0 * e1)),
            b2 + t * (2.0 * c2 + t * (3.0 * e2)), b3 + t * (2.0 * c3 + t * (3.0 * e3)))


@cached_njit(cache=True, error_model="numpy", forceinline=True, fastmath=_CONTRACT)
def table_terms(phi, d, cp, w1, w2, tab, tprm, need_u=True):
    """``(inside, m11, m12, m22, c1, c2, g1, g2, u, u1, u2)`` of the tabulated machine at
    phase ``phi`` [rad] (any value: reduced to one turn), deviation ``d`` [rad] from the
    command whose slope there is ``cp`` [-], and rates ``w1, w2`` [rad/s] (module
    docstring); ``inside`` False (and zeros) outside the band.  ``need_u`` False: the output
    terms are not evaluated (zeros: the closed loop without a process load).  No
    allocation, no library call; the four functions ``m11, m12, m22, V`` of a cell side by
    side (:func:`build_table`), evaluated together."""
    band = tprm[3]
    if not (-band <= d <= band):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    cells, bcells = int(tprm[0]), int(tprm[1])
    x = reduce_period(phi, 2.0 * math.pi) * tprm[2]
    i = int(x)
    if i >= cells:
        i = cells - 1
    s = x - i
    y = (d + band) * tprm[4]
    j = int(y)
    if j >= bcells:
        j = bcells - 1
    t = y - j
    o = (j * cells + i) * 80
    kp, kd = tprm[2], tprm[4]
    # p_m(t) of the four functions for m = 3 ... 0, then Horner in s
    a11, a12, a22, av, d11, d12, d22, dv = _row4(tab, o + 48, t)
    f11, f12, f22 = a11, a12, a22
    s11, s12, s22, sv = 3.0 * a11, 3.0 * a12, 3.0 * a22, 3.0 * av
    t11, t12, t22, tv = d11, d12, d22, dv
    a11, a12, a22, av, d11, d12, d22, dv = _row4(tab, o + 32, t)
    f11, f12, f22 = a11 + s * f11, a12 + s * f12, a22 + s * f22
    s11, s12, s22, sv = (2.0 * a11 + s * s11, 2.0 * a12 + s * s12, 2.0 * a22 + s * s22,
                         2.0 * av + s * sv)
    t11, t12, t22, tv = d11 + s * t11, d12 + s * t12, d22 + s * t22, dv + s * tv
    a11, a12, a22, av, d11, d12, d22, dv = _row4(tab, o + 16, t)
    f11, f12, f22 = a11 + s * f11, a12 + s * f12, a22 + s * f22
    s11, s12, s22, sv = a11 + s * s11, a12 + s * s12, a22 + s * s22, av + s * sv
    t11, t12, t22, tv = d11 + s * t11, d12 + s * t12, d22 + s * t22, dv + s * tv
    a11, a12, a22, av, d11, d12, d22, dv = _row4(tab, o, t)
    f11, f12, f22 = a11 + s * f11, a12 + s * f12, a22 + s * f22
    t11, t12, t22, tv = d11 + s * t11, d12 + s * t12, d22 + s * t22, dv + s * tv
    u = su = tu = 0.0
    if need_u:
        u, su, tu = _bicubic(tab, o + 64, s, t)
    # d/dq2 = d/dd, d/dq1 = d/dphi - c' d/dd
    b11, b12, b22, g2, u2 = kd * t11, kd * t12, kd * t22, kd * tv, kd * tu
    a11, a12, a22 = kp * s11 - cp * b11, kp * s12 - cp * b12, kp * s22 - cp * b22
    g1, u1 = kp * sv - cp * g2, kp * su - cp * u2
    c1, c2 = velocity_terms_from_slopes(a11, a12, a22, b11, b12, b22, w1, w2)
    return True, f11, f12, f22, c1, c2, g1, g2, u, u1, u2


@cached_njit(cache=True, error_model="numpy")
def _compare(q1, q2, w1, w2, phi, d, cp, prm, bodies, tab, tprm, out):
    """Exact and tabulated terms at the given states into ``out[:, 0/1, :10]``."""
    X = np.empty((3, 7, 2))
    V = np.empty((3, 7, 2))
    A = np.empty((3, 7, 2))
    ANG = np.empty((3, 5, 3))
    for i in range(q1.shape[0]):
        r = dynamics_terms_into(q1[i], q2[i], w1[i], w2[i], prm, bodies, X, V, A, ANG)
        for k in range(10):
            out[i, 0, k] = r[k]
        inside, m11, m12, m22, c1, c2, g1, g2, u, u1, u2 = table_terms(
            phi[i], d[i], cp[i], w1[i], w2[i], tab, tprm)
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2], out[i, 1, 3], out[i, 1, 4] = m11, m12, m22, c1, c2
        out[i, 1, 5], out[i, 1, 6], out[i, 1, 7], out[i, 1, 8], out[i, 1, 9] = g1, g2, u, u1, u2


def table_error(q10, q20, command, prm, bodies, tab, tprm, samples=4096,
                rates=(1.0, 1.0), seed=0) -> dict[str, float]:
    """Largest error of each group of terms of a table against the exact terms, relative
    to the group's largest exact value: ``M`` (m11, m12, m22), ``c`` (the velocity terms at
    the rates ``rates`` [rad/s]: the mass matrix' slopes), ``g`` (dV/dq; 0 without
    gravity), ``u`` and ``du`` (u1, u2).  At the centres of all cells in ``phi`` on the
    band's centre line and at its edges' centres, and at ``samples`` random points of the
    band (``seed``)."""
    cells, bcells, band = int(tprm[0]), int(tprm[1]), tprm[3]
    h1, h2 = 2.0 * math.pi / cells, 2.0 * band / bcells
    rng = np.random.default_rng(seed)
    phi_c = (np.arange(cells) + 0.5) * h1
    d_c = (np.array([0, bcells // 2, bcells - 1]) + 0.5) * h2 - band
    phi = np.concatenate([np.repeat(phi_c, len(d_c)), rng.uniform(0.0, 2.0 * math.pi, samples)])
    d = np.concatenate([np.tile(d_c, cells), rng.uniform(-band, band, samples)])
    c, cp = command(phi), command(phi, 1)
    q1, q2 = q10 + phi, q20 + c + d
    w1 = np.full_like(phi, rates[0])
    w2 = np.full_like(phi, rates[1])
    out = np.empty((len(phi), 2, 10))
    _compare(q1, q2, w1, w2, phi, d, cp, prm, bodies, tab, tprm, out)
    groups = {"M": [0, 1, 2], "c": [3, 4], "g": [5, 6], "u": [7], "du": [8, 9]}
    err = {}
    for name, idx in groups.items():
        ex, tb = out[:, 0, idx], out[:, 1, idx]
        scale = float(np.max(np.abs(ex)))
        err[name] = 0.0 if scale == 0.0 else float(np.max(np.abs(tb - ex)) / scale)
    return err
