"""The process load of the two-input closed loop as a switched (Filippov) system: its
regions, the force in each, the sliding (stick) force and the switching rules, compiled.

The load (:class:`~hymac.motion.spec.ProcessLoad`) is a force on the output ``u`` (the
ram's travel down from its top dead centre, so ``u' > 0`` is the working stroke into the
part) of magnitude ``f(u)`` (a table, linear between its points, zero outside it) that
*resists* the motion on the strokes named::

    F = F+(u) = -f(u)  if u' > 0 and the stroke is "rise" or "both" (else 0)
    F = F-(u) = +f(u)  if u' < 0 and the stroke is "return" or "both" (else 0)

so ``F+ <= 0 <= F-``.  The right-hand side of the closed loop is therefore smooth only
inside the regions ``(segment of the table, sign of u')``; it jumps where ``u`` crosses the
table's ends (the press: 0 -> 20 kN at the ram's 95 mm) and has kinks at its inner points,
and on ``u' = 0`` inside the table the force is not defined.  What the force is there
follows from the physics of a rigid-plastic part: at rest it pushes back with whatever
force keeps the ram at rest, up to the force it yields at -- Filippov's convex
combination of the two sides, ``F in [F+(u), F-(u)]``, the stick phase of Karnopp's
friction model with a velocity band of zero width.

The stick (sliding) force.  With the loop's mass matrix ``A = M(q) + diag(J1, J2)``, the
generalised forces without the load ``f = (n1 T1, n2 T2) - c - dV/dq`` and the output's
Jacobian ``J = (u_1, u_2)``, the equations of motion are ``A q'' = f + F J^T`` and the
output's acceleration is ``u'' = J q'' + u_vv`` (``u_vv = q'^T u_qq q'``,
:func:`hymac.linkage.two_input.compiled.direct_terms_acc`), so::

    u'' = J A^-1 f + u_vv + F / m,      1 / m = J A^-1 J^T > 0                  (1)

(``m``, the mass of the machine seen at the ram).  The force that holds ``u'' = 0`` is::

    F_eq = -m (J A^-1 f + u_vv)                                                    (2)

and ``u''`` is ``(F - F_eq) / m``.  Sliding (Filippov's attractive case) holds while
``F+ < F_eq < F-`` (then ``u''(F+) < 0 < u''(F-)``: both sides push the state onto
``u' = 0``); the ram then stays at rest with ``F = F_eq`` and the machine moves on the
one-degree-of-freedom surface ``J q' = 0``.  The repulsive case ``u''(F+) > 0 > u''(F-)``
is impossible, since ``F+ <= F-``.  Switching rules (:func:`after_speed_zero`,
:func:`after_stick`): the ram coming to rest with ``F+ < F_eq < F-`` sticks; with
``F_eq <= F+`` it goes on (or turns) downward, with ``F_eq >= F-`` upward; a stick ends when
``F_eq`` reaches ``F+`` (the drive overcomes the part: the ram moves on down, ``u''`` growing
from zero) or ``F-`` (it lifts off).  The sliding force does no work (``F u' = 0``), so
the energy balance is that of the smooth system.

The stick with the servo's load feed-forward (the state law of
:mod:`hymac.simulation.two_input_load_feedforward`, whose term ``-F u_2 / n2`` balances the
servo crank's share of the plant's load ``F``).  On each side the loop's field carries the
side force and its feed-forward, ``A q'' = f + F (u_1, 0)``, and the sliding field is
Filippov's convex combination of the two sides, which is linear in ``F``: the same equation
with ``F`` in ``[F+, F-]``, the feed-forward of that ``F`` included (a zero load term in the
stick is no such combination: it drops the servo's share of the holding force, and the
position loop must wind up an error before the ram can lift off).  So::

    u'' = J A^-1 f + u_vv + F / m_s,     1 / m_s = u_1 (A^-1 J^T)_1
                                                 = u_1 (a22 u_1 - a12 u_2) / det A   (3)
    F_s = -m_s (J A^-1 f + u_vv)                                                      (4)

(:func:`fed_stick_force`; ``f`` without the load and its feed-forward).  The stick is
attractive while ``F+ < F_s < F-`` if ``1 / m_s > 0``; the servo's feed-forward cancels the
load on the servo crank, so only the constant-speed crank's share ``u_1`` holds the ram:
where ``1 / m_s <= 0`` (``u_1 = 0``, or ``a12 u_2 >= a22 u_1`` on ``u_1 > 0``) no stick
force holds it that way, and the kernels report it instead of using one.

Entering the stick, the rates are projected onto ``J q' = 0`` by the impulse at the ram
that removes the located speed's residual ``s = J q'`` (``q' -= A^-1 J^T m s``, the
kinetic energy's least change), so the surface is kept to round-off rather than to the
location's error.

Region codes: ``segment`` ``j`` in ``-1 ... n - 1`` (``-1`` below the table, ``n - 1``
above it, ``0 ... n - 2`` the table's pieces), ``side`` ``+1`` (``u' > 0``), ``-1``
(``u' < 0``) or ``0`` (stick).  Inside one region the force is one smooth formula (the
piece's line extended beyond its ends), which is what keeps an integrator's step smooth
up to the located switch.
"""

from __future__ import annotations

import numpy as np

from hymac._jit import cached_njit

__all__ = ["segment_of", "piece_force", "side_forces", "side_force", "stick_force", "fed_stick_force",
           "after_speed_zero", "after_stick", "STICK", "UP", "DOWN"]

#: Side codes: ``u' > 0`` (the working stroke of a press), ``u' < 0``, at rest.
UP, DOWN, STICK = 1, -1, 0

_JIT = dict(error_model="numpy", nogil=True)


@cached_njit(forceinline=True, **_JIT)
def segment_of(u, position):
    """The table's piece holding ``u`` [m]: ``-1`` below ``position[0]``, ``n - 1`` at or
    above ``position[n - 1]``, else ``j`` with ``position[j] <= u < position[j + 1]``."""
    n = position.shape[0]
    if u < position[0]:
        return -1
    j = 0
    while j < n - 1 and position[j + 1] <= u:
        j += 1
    return j


@cached_njit(forceinline=True, **_JIT)
def piece_force(u, seg, position, force):
    """``f`` [N] on the piece ``seg`` at ``u`` [m]: its line ``force[j] + slope (u -
    position[j])`` (extended beyond the piece's ends), zero outside the table."""
    n = position.shape[0]
    if seg < 0 or seg > n - 2:
        return 0.0
    slope = (force[seg + 1] - force[seg]) / (position[seg + 1] - position[seg])
    return force[seg] + slope * (u - position[seg])


@cached_njit(forceinline=True, **_JIT)
def side_forces(f, stroke):
    """``(F+, F-)`` [N]: the load on the output along +u for ``u' > 0`` and ``u' < 0`` at
    the magnitude ``f`` (``stroke`` code: 1 rise, 2 return, 3 both, 0 none)."""
    fp = -f if (stroke == 1 or stroke == 3) else 0.0
    fm = f if (stroke == 2 or stroke == 3) else 0.0
    return fp, fm


@cached_njit(forceinline=True, **_JIT)
def side_force(u, side, seg, position, force, stroke):
    """The load [N] on the sides ``+1`` / ``-1`` of the region ``(seg, side)``."""
    fp, fm = side_forces(piece_force(u, seg, position, force), stroke)
    return fp if side > 0 else fm


@cached_njit(forceinline=True, **_JIT)
def stick_force(a11, a12, a22, f1, f2, u1, u2, uvv):
    """``(F_eq, m)``: the force [N] that holds ``u'' = 0`` (eq. (2) of the module
    docstring) and the mass seen at the output [kg], from the loop's mass matrix ``A``
    [kg m^2], the generalised forces without the load ``f`` [N m], the output's Jacobian
    [m/rad] and its velocity-product acceleration ``u_vv`` [m/s^2].

    At a dead centre (``u_1 = u_2 = 0``, so ``1 / m = J A^-1 J^T = 0``) the load has no
    leverage: its force does no work on the cranks and ``u'' = J A^-1 f + u_vv`` whatever
    it is.  Then ``m`` is ``inf`` and ``F_eq`` the limit of eq. (2): 0 where ``u'' = 0``
    (the output at rest in the dead centre, ``u_vv = 0``: every force in ``[F+, F-]``
    holds it, the load-free one is taken), else ``-inf`` / ``+inf`` by the sign of ``u''``
    (the output passes through the dead centre: no force holds it, the rules turn it) --
    never a division by the zero leverage nor a NaN; the kernels apply no force there
    (``F J = 0``) and the guards and rules read the limit."""
    det = a11 * a22 - a12 * a12
    x1 = (a22 * f1 - a12 * f2) / det        # A^-1 f
    x2 = (a11 * f2 - a12 * f1) / det
    inv_m = (a22 * u1 * u1 - 2.0 * a12 * u1 * u2 + a11 * u2 * u2) / det
    acc = u1 * x1 + u2 * x2 + uvv
    if not inv_m > 0.0:                     # a dead centre: no leverage (docstring)
        if acc == 0.0:
            return 0.0, np.inf
        return (-np.inf if acc > 0.0 else np.inf), np.inf
    m = 1.0 / inv_m
    return -m * acc, m


@cached_njit(forceinline=True, **_JIT)
def fed_stick_force(a11, a12, a22, f1, f2, u1, u2, uvv):
    """``(F_s, 1 / m_s)``: the force [N] that holds ``u'' = 0`` when the servo feeds the
    load forward (eq. (4) of the module docstring: the load's generalised force
    ``F (u_1, u_2)`` plus the feed-forward's ``-F u_2`` on the servo crank leave ``F u_1``)
    and the inverse of the mass it acts through [1/kg], eq. (3), from the terms of
    :func:`stick_force` (``f`` without the load and its feed-forward).  ``F_s`` is NaN
    where ``1 / m_s <= 0`` (no fed stick force holds the ram, module docstring): the
    callers test ``1 / m_s`` and report it."""
    det = a11 * a22 - a12 * a12
    x1 = (a22 * f1 - a12 * f2) / det        # A^-1 f
    x2 = (a11 * f2 - a12 * f1) / det
    inv_ms = u1 * (a22 * u1 - a12 * u2) / det
    if not inv_ms > 0.0:
        return np.nan, inv_ms
    return -(u1 * x1 + u2 * x2 + uvv) / inv_ms, inv_ms


@cached_njit(forceinline=True, **_JIT)
def after_speed_zero(side, feq, fp, fm):
    """The side after ``u'`` reached zero on ``side`` (+1 or -1) with the stick force
    ``feq`` and the side forces ``fp <= fm`` [N] (module docstring's switching rules)."""
    if fp < feq < fm:
        return STICK
    if feq <= fp:
        return UP
    return DOWN


@cached_njit(forceinline=True, **_JIT)
def after_stick(feq, fp, fm):
    """The side after a stick ended: ``UP`` when ``F_eq`` reached ``F+``, else ``DOWN``."""
    return UP if abs(feq - fp) <= abs(fm - feq) else DOWN
