"""The energy balance of one cycle of a two-input analysis, velocity jumps included.

A motion whose slider rests at a dead centre while its acceleration steps makes the crank
speed jump (:func:`hymac.analysis.feasibility.dead_centre_speed_steps`, the thesis' R-R-D
leaving its final dwell): an infinite crank acceleration, a torque impulse that no sampled
or integrated torque contains.  Across the jump the configuration ``q`` is fixed and the
input rates jump from ``w-`` to ``w+``; the impulses the inputs supply are
``I = M (w+ - w-)`` (``M`` the linkage's mass matrix with each drive's rotor inertia
``J n^2`` on its crank) and the kinetic energy changes by::

    dT = 1/2 (w+^T M w+ - w-^T M w-) = ((w+ + w-) / 2)^T I

Input ``i`` does the work ``W_i = I_i (w_i+ + w_i-) / 2`` of that sum.  *Derivation*: smooth
the jump over a time ``eps`` (the servo's prescribed rate ramps monotonically from ``w2-``
to ``w2+``; the constant-speed crank is held at ``w1`` by its motor, ``w1' = 0``).  Over
``eps`` the configuration moves by ``O(eps)``, so ``M`` is constant to ``O(eps)`` and the
torques are ``tau = M w' + O(1)``: ``tau_1 = M12 w2'``, ``tau_2 = M22 w2'``.  Their works
are ``W_1 = int tau_1 w1 dt = M12 (w2+ - w2-) w1 = I_1 w1`` and ``W_2 = int M22 w2 w2' dt =
M22 (w2+^2 - w2-^2) / 2 = I_2 (w2+ + w2-) / 2``, ``+ O(eps)``: they add to ``dT``.  The
constant-speed motor's power ``M12 w2' w1`` keeps one sign, so ``W_1`` is motoring (> 0)
or regenerating; the servo's ``M22 w2 w2'`` changes sign where ``w2`` passes 0, so a jump
across ``w2 = 0`` is regenerating ``M22 w2-^2 / 2`` and then motoring ``M22 w2+^2 / 2``
(:func:`impulse_split`; a non-monotone smoothing adds equal motoring and regenerating
energy, the net ``W_2`` is the same).  Each drive's cycle energies hold its share
(:func:`with_jump_energies`): over a repeating cycle the kinetic and potential energies
return to their start, so with the shares included the drives' and the process's energies
add to zero, and without them the drives' smooth energies, the process's and the jumps'
``dT``::

    E_cs + E_servo + E_process = (E_cs,smooth + E_servo,smooth) + sum(dT) + E_process = 0

:func:`energy_balance` gives every term and the residual; the verdict states the jumps'
share and, when the residual exceeds the figures' error, says the balance is open by it.
A dwell met with non-zero jerk (the thesis rig's R-R-D and R-D-R) makes the torques and
powers grow like ``tau^-1/2`` at its knot: the drives' energies and the flywheel are then
integrals a mesh graded toward the knots takes (:func:`graded_figures`,
:func:`graded_flywheel`), and the balance takes them; where a chain's drives have no
integrals the balance takes the motion's net energies (:func:`net_energies`); a path kept
on its samples has none, and its balance stays the samples'.

*The flywheel and the jumps.*  The constant-speed crank keeps its speed through a jump, so
its impulse's work ``W_1`` comes out of its flywheel at that instant: the flywheel's mean
power ``(int P1 dt + sum W_1) / T`` and its energy ``E(t)``, a step ``W_1`` at the jump,
hold it (:func:`graded_flywheel`, ``jump_work_J``); ``E_cs`` above is the flywheel's mean
times ``T``, the jumps' work included, as every printed mean power and energy of a drive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["VelocityJump", "velocity_jumps", "signed_speed_steps", "impulse_split", "jump_energies",
           "crank_jump_energies",
           "with_jump_energies", "energy_balance", "net_energies",
           "graded_quadrature", "graded_flywheel", "graded_figures", "singular_integrals",
           "RMS_DIVERGES", "FLYWHEEL_DRIVE"]


@dataclass(frozen=True)
class VelocityJump:
    """One jump of the input rates at ``time`` [s].

    Attributes
    ----------
    time : float  [s]
    before, after : tuple of float
        ``(w1, w2)`` either side. [rad/s]
    energy : float
        Kinetic energy change ``dT`` (linkage and both drives' rotors). [J]
    work_constant, work_servo : float
        The work of the constant-speed crank's and of the servo crank's impulse; they add
        to ``energy``. [J]
    servo_inertia : float
        ``M22``, the servo crank's inertia of the mass matrix at the jump (its rotor's ``J
        n^2`` included): ``I_2 / (w2+ - w2-)``, for :func:`impulse_split`. [kg m^2]
    """

    time: float
    before: tuple
    after: tuple
    energy: float
    work_constant: float
    work_servo: float
    servo_inertia: float = 0.0


def velocity_jumps(analysis, spec, machine) -> list:
    """The jumps of the input rates of ``analysis`` (a
    :class:`~hymac.analysis.two_input.TwoInputAnalysis` of motion ``spec`` on ``machine``):
    the crank-speed steps at the slider-crank's dead centres behind a differential (the
    only way the analysed motions jump: the planar linkages' inverse refuses the servo's
    dead centre, and a motion law's speed is continuous).  ``[]`` for other linkages."""
    from hymac.linkage.slider_crank import SliderCrank
    from hymac.linkage.two_input.differential import DifferentialLinkage
    link = analysis.linkage
    if spec is None or not isinstance(link, DifferentialLinkage) \
            or not isinstance(link.linkage, SliderCrank):
        return []
    mo, t = analysis.motion, analysis.t
    w1 = float(mo.w1[0])
    crank_rate = link.k1 * np.asarray(mo.w1) + link.k2 * np.asarray(mo.w2)
    sv = machine.servo_drive
    out = []
    for s, th, theta in signed_speed_steps(spec.profile, link.linkage, t, crank_rate):
        w2 = [(w - link.k1 * w1) / link.k2 for w in th]
        q1 = machine.crank1_start + w1 * (s.time - t[0])
        q2 = (theta - link.theta0 - link.k1 * q1) / link.k2
        m = link.mass_matrix(np.array([q1]), np.array([q2]))
        m12 = float(np.asarray(m.m12).ravel()[0])
        m22 = float(np.asarray(m.m22).ravel()[0]) + sv.inertia * sv.reduction ** 2
        d2 = w2[1] - w2[0]
        i1, i2 = m12 * d2, m22 * d2             # M (w+ - w-), w1 unchanged
        work1 = i1 * w1
        work2 = i2 * 0.5 * (w2[0] + w2[1])
        out.append(VelocityJump(float(s.time), (w1, w2[0]), (w1, w2[1]), work1 + work2,
                                work1, work2, m22))
    return out


def signed_speed_steps(profile, linkage, t, crank_rate) -> list:
    """``[(step, (w3-, w3+), theta)]``: the crank-speed steps of ``profile`` at the
    slider-crank ``linkage``'s dead centres
    (:func:`~hymac.analysis.feasibility.dead_centre_speed_steps`), each with the crank
    speeds either side signed by the sampled ``crank_rate`` next to the knot (on the
    periodic grid ``t`` [s]) and the dead centre's crank angle ``theta`` [rad]."""
    from hymac.analysis.feasibility import dead_centre_speed_steps
    steps = dead_centre_speed_steps(profile, linkage)
    t, rate = np.asarray(t, float), np.asarray(crank_rate, float)
    n = len(t)
    dt = profile.period / n
    out = []
    for s in steps:
        k = int(round((s.time - t[0]) / dt)) % n
        sign_b = math.copysign(1.0, rate[(k - 1) % n] or 1.0)
        sign_a = math.copysign(1.0, rate[(k + 1) % n] or 1.0)
        theta = linkage.dead_centres[0 if s.dead_centre == "outer" else 1]
        out.append((s, (sign_b * s.speed_before, sign_a * s.speed_after), theta))
    return out


def impulse_split(inertia: float, before: float, after: float) -> tuple:
    """``(motoring, regenerating)`` [J], both >= 0: the work ``int max(+-P, 0) dt`` a drive
    does at a jump of its speed ``before -> after`` [rad/s] against the inertia ``inertia``
    [kg m^2] of its impulse (``I = inertia (after - before)``; the module docstring derives
    it): ``P = inertia w w'`` on a monotone smoothing, so the work is ``inertia (after^2 -
    before^2) / 2``, of one sign unless the speed passes 0, where it is regenerating
    ``inertia before^2 / 2`` and then motoring ``inertia after^2 / 2``."""
    if before * after < 0.0:
        return 0.5 * inertia * after * after, 0.5 * inertia * before * before
    w = 0.5 * inertia * (after * after - before * before)
    return max(w, 0.0), max(-w, 0.0)


def jump_energies(jumps) -> dict:
    """``{"constant_speed_motor": (motoring, regenerating), "servo": (...)}`` [J]: the two
    inputs' shares of the velocity ``jumps`` (:class:`VelocityJump`), summed: the
    constant-speed crank's ``W_1`` (its power keeps one sign through a jump) and the
    servo's :func:`impulse_split`."""
    cs, sv = [0.0, 0.0], [0.0, 0.0]
    for j in jumps:
        cs[0 if j.work_constant > 0.0 else 1] += abs(j.work_constant)
        m, r = impulse_split(j.servo_inertia, j.before[1], j.after[1])
        sv[0] += m
        sv[1] += r
    return {"constant_speed_motor": tuple(cs), "servo": tuple(sv)}


def crank_jump_energies(coupling, inertia: float, w1: float, before: float,
                        after: float) -> dict:
    """:func:`jump_energies` of a crank-speed jump ``before -> after`` [rad/s] behind a
    differential (the 1-DOF route of ``hymac analyse``): the crank of inertia ``inertia``
    [kg m^2] at the dead centre (its effective inertia there) driven as ``w3 = k_c w1 + k_s
    w2`` (``coupling``, :class:`~hymac.drivetrain.arrangement.Coupling`), the constant-speed
    motor held at ``w1``.  This is the 2-DOF impulse of the module docstring with ``M12 =
    k_c k_s J`` and ``M22 = k_s^2 J + J_s`` (``J_s`` the servo shaft's
    ``coupling.inertia_servo``): ``W_1 = k_c J (w3+ - w3-) w1`` and the servo's
    :func:`impulse_split` of ``w2 = (w3 - k_c w1) / k_s``.  ``{}`` without a servo."""
    if not coupling.servo_present or coupling.k_servo == 0.0:
        return {}
    kc, ks = coupling.k_constant, coupling.k_servo
    d3 = after - before
    w_1 = kc * inertia * d3 * w1 if coupling.constant_present else 0.0
    m22 = ks * ks * inertia + coupling.inertia_servo
    out = {"servo": impulse_split(m22, (before - kc * w1) / ks, (after - kc * w1) / ks)}
    if coupling.constant_present:
        out["constant_speed_motor"] = (max(w_1, 0.0), max(-w_1, 0.0))
    return out


def with_jump_energies(req, motoring: float, regenerating: float):
    """``req`` (a :class:`~hymac.analysis.requirements.DriveRequirement` with the motion's
    ``integrals``) with its cycle energies holding its impulse work at the velocity jumps,
    ``motoring`` and ``regenerating`` [J] (:func:`jump_energies`), which its ``integrals``
    keep apart too (``jump_energy_motoring``, ``jump_energy_regenerating``, summary
    ``energy_J.at_velocity_jumps``).  ``req`` unchanged without integrals (its energies are
    the samples', labelled so) or without impulse work."""
    from dataclasses import replace
    g = dict(req.integrals or {})
    if not g or (motoring == 0.0 and regenerating == 0.0):
        return req
    g["energy_motoring"] = float(g["energy_motoring"]) + motoring
    g["energy_regenerating"] = float(g["energy_regenerating"]) + regenerating
    g["jump_energy_motoring"], g["jump_energy_regenerating"] = motoring, regenerating
    g["integration"] = (f"{g['integration']}; the energies hold the impulse work at the "
                        f"velocity jumps ({motoring:.4g} J motoring, {regenerating:.4g} J "
                        "regenerating, two_input_balance.impulse_split)")
    return replace(req, integrals=g)


def energy_balance(analysis, jumps) -> dict:
    """The cycle's energy balance of the hybrid drive [J]: ``constant_speed_motor``,
    ``servo`` (each drive's figures: its mean power times the period, its impulse work at
    the velocity jumps included), ``process`` (0 unloaded; a loaded motion's is taken from
    the balance, which then closes by construction), ``jumps`` (the kinetic energy ``dT``
    the velocity jumps add, with each input's share ``jumps_constant``, ``jumps_servo``,
    which the drives' figures hold), ``residual`` (``constant_speed_motor + servo +
    process``, 0 for a closed balance: the drives' smooth energies and ``dT`` with the
    process's), ``tolerance`` (the figures' error: the quadrature's bound where the figures
    have one, else a millionth of the largest term), ``bounded`` (the energies are the
    quadrature's, with bounds, not the samples'), ``net_energies`` (the drives' figures are
    the samples', so the balance takes the motion's net energies instead, with the jumps'
    shares: :func:`net_energies`) and ``closes``."""
    T = analysis.period
    fly = analysis.flywheel
    sv = analysis.hybrid["servo"]
    j = float(sum(x.energy for x in jumps))
    j1 = float(sum(x.work_constant for x in jumps))
    # the flywheel's mean holds the constant-speed crank's impulse work (graded_flywheel's
    # jump_work_J), the servo's energies its own (with_jump_energies)
    e_cs = float(fly["mean_power_W"]) * T
    e_sv = float(sv.energy_motoring - sv.energy_regenerating)
    bounded = bool(sv.integrals) and "mean_power_bound_W" in fly
    net_bound = None
    chain = getattr(analysis, "chain", None)
    if not bounded and chain is not None:
        # the figures are the samples' (a dwell singularity): the motion's net energies
        e_cs, e_sv, net_bound = net_energies(chain)
        e_cs, e_sv = e_cs + j1, e_sv + (j - j1)
    loaded = bool(np.any(np.asarray(analysis.force) != 0.0))
    e_pr = -(e_cs + e_sv) if loaded else 0.0
    residual = e_cs + e_sv + e_pr
    scale = max(abs(e_cs), abs(e_sv), abs(e_pr), abs(j), 1e-300)
    if net_bound is not None:
        # the quadrature's bound and the chain's evaluation floor: :data:`NET_FLOOR` of
        # the energy that flows through the servo in a cycle (its samples' gross figure)
        gross = float(sv.energy_motoring + sv.energy_regenerating) + abs(j)
        tol = NET_FLOOR * gross + net_bound
    else:
        tol = 1e-6 * scale + float(fly.get("mean_power_bound_W", 0.0)) * T
        if sv.integrals:
            tol += _bound(sv.integrals.get("integration", ""))
    return {"constant_speed_motor": e_cs, "servo": e_sv, "process": e_pr, "jumps": j,
            "jumps_constant": j1, "jumps_servo": j - j1, "residual": residual,
            "tolerance": tol, "bounded": bounded or net_bound is not None,
            "net_energies": net_bound is not None, "closes": abs(residual) <= tol}


#: The net energies' floor, a share of the gross servo energy.  It was set to hold the
#: thesis rig's R-R-D residual of -3.9e-8 J (0.85 J of gross flow), which was the
#: quadrature's after all: Gauss-Kronrod in ``t`` on the innermost graded cell, 2e-15 s
#: next to the dwell singularity, where the time holds ``tau`` to ~1e-1.  With the tail
#: rule (:func:`_singular_tails`) the residual is 7e-12 J (R-D-R: -7e-13 J, measured
#: 2026-12-18); the floor is kept as a margin for the chain's evaluation near the dead
#: centres.
NET_FLOOR = 1e-7
#: Levels of the mesh graded toward each knot in :func:`net_energies`: pieces
#: ``h 2^-(m+1) .. h 2^-m`` for m < GRADED_LEVELS, the last ``h 2^-24`` long (~1e-10 s on
#: the rig), integrated by the tail rule of :func:`_singular_tails`.
GRADED_LEVELS = 24


def graded_quadrature(chain, extra=()):
    """The cycle quadrature of :func:`net_energies` (module docstring there): ``chain``'s
    smooth pieces (:func:`.two_input_exact`'s breaks, and the times ``extra`` [s]) in cells
    no longer than ``T /`` :data:`~.two_input_exact.QUADRATURE_CELLS`, with a mesh graded
    geometrically toward every knot (:data:`GRADED_LEVELS`) and the innermost cells by the
    tail rule of :func:`_singular_tails`."""
    from hymac.analysis.quadrature import QUADRATURE_CELLS, chain_breaks, cycle_quadrature
    T = float(chain.knot_times[-1] - chain.knot_times[0])
    h = T / QUADRATURE_CELLS
    base = chain_breaks(chain, extra)
    t0, t1 = base[0], base[-1]
    g = h * 2.0 ** -np.arange(GRADED_LEVELS + 1)
    more = []
    for tk in chain.knot_times:
        for side in (tk - g, tk + g):
            more.append(t0 + np.mod(side - t0, T))
    b = np.unique(np.concatenate([base, *more]))
    b = b[(b >= t0) & (b <= t1)]
    b = b[np.append(True, np.diff(b) > 0.0)]
    if b[-1] < t1:
        b = np.append(b, t1)
    return _singular_tails(cycle_quadrature(b, h), chain.knot_times, g[-1], T)


def _singular_tails(quad, knots, length: float, period: float):
    """``quad`` with each cell of about ``length`` [s] that ends on a knot replaced by the
    tail rule of an end singularity ``f = C tau^-1/2 + D + O(tau^1/2)`` (``tau = |t -
    t_k|``, a dwell singularity; a bounded ``f`` has ``C = 0``)::

        int_0^L f dtau = 2 C sqrt(L) + D L + O(L^3/2) = L f(L/4) + O(L^3/2)

    (``f`` at ``tau = L`` is ``C L^-1/2 + D``, at ``L/4`` ``2 C L^-1/2 + D``: they give
    ``C`` and ``D``); the
    one-term form ``2 L f(L)`` (``D = 0``) is the Gauss weight, so the bound
    ``|K - G| = L |2 f(L) - f(L/4)| = L |D|`` is the constant term's share, conservative.
    The chain is not evaluated nearer a knot than ``L / 4``: at ``t`` with ``tau`` of
    1e-12 s the time itself holds ``tau`` only to ~1e-4 (the rig's R-R-D: Gauss-Kronrod in
    ``t`` on a 2e-15 s cell erred by 1e-7 J).  The nodes stay in their cells, so
    :meth:`CycleQuadrature.cumulative` is unchanged."""
    from dataclasses import replace
    e = quad.edges
    t, w, wg = quad.t.copy(), quad.weight.copy(), quad.weight_gauss.copy()
    knots = np.asarray(knots, float)                 # both ends of the cycle among them
    tol = 1e-12 * period
    for c in np.flatnonzero(np.diff(e) <= 2.0 * length):
        lo, hi = e[c], e[c + 1]
        L = hi - lo
        if np.any(np.abs(knots - hi) <= tol):
            far, quarter = hi - L, hi - 0.25 * L
        elif np.any(np.abs(knots - lo) <= tol):
            far, quarter = lo + L, lo + 0.25 * L
        else:
            continue
        k = slice(15 * c, 15 * c + 15)
        two = sorted([(far, 0.0, 2.0 * L), (quarter, L, 0.0)])   # nodes in time order
        t[k], w[k], wg[k] = two[1][0], 0.0, 0.0      # the unused nodes: weightless
        for m, (tn, wn, gn) in enumerate(two):
            t[15 * c + m], w[15 * c + m], wg[15 * c + m] = tn, wn, gn
    return replace(quad, t=t, weight=w, weight_gauss=wg)


def net_energies(chain) -> tuple:
    """``(E_cs, E_servo, bound)``: the hybrid drives' net cycle energies ``int P dt`` of
    the motion [J] and their quadrature's bound (``|K15 - G7|`` summed) [J], by
    Gauss-Kronrod on ``chain``'s smooth pieces (:func:`.two_input_exact`'s breaks) with a
    mesh graded geometrically toward every knot: at a dwell met with non-zero jerk the
    crank acceleration grows like ``tau^-1/2`` (``hymac.analysis.feasibility``), an
    integrable end singularity that each graded piece, being scale-alike, integrates to
    the rule's accuracy; the last piece, ``~1e-10 s`` long, by the tail rule of
    :func:`_singular_tails`."""
    quad = graded_quadrature(chain)
    vals = chain.evaluate(quad.t)
    cs, b_cs = quad.integral(vals[(("hybrid", "constant_speed_motor"), "power")])
    sv, b_sv = quad.integral(vals[(("hybrid", "servo"), "power")])
    return cs, sv, b_cs + b_sv


def _bound(text: str) -> float:
    """The two energy bounds [J] named in a drive's ``integration`` text ('energies a J, b
    J')."""
    import re
    m = re.search(r"energies ([-+0-9.eE]+) J, ([-+0-9.eE]+) J", text)
    return float(m[1]) + float(m[2]) if m else 0.0


def graded_flywheel(chain, jumps=()) -> dict:
    """The flywheel's figures of a motion with a dwell singularity, the motion's: the
    constant-speed motor's mean power ``P = (int P1 dt + sum W1) / T`` and the energy
    fluctuation ``max E - min E`` of ``E(t) = int_t0^t (P1 - P) dt + sum_j W1_j H(t -
    t_j)``, with their bounds (``mean_power_bound_W``, ``energy_fluctuation_bound_J``), as
    :func:`~.two_input_exact.exact_figures` gives them, on the graded mesh of
    :func:`graded_quadrature` (``P1 ~ tau^-1/2`` at the singular knots is integrable).
    ``jumps``: ``(t_j, W1_j)``, the instants [s] of the velocity jumps and the work [J] of
    the constant-speed crank's impulse there (:attr:`VelocityJump.work_constant`): the
    crank keeps its speed through a jump, so its motor (the flywheel) delivers ``W1`` at
    that instant, a step of ``E``; ``jump_work_J`` is their sum (0 without jumps).  ``E``
    is continuous between the jumps; its extremes lie where ``P1 - P`` changes sign,
    between two nodes of one piece (found by regula falsi on ``P1 - P`` to ``1e-9 T`` and
    made breaks of the second pass: ``E`` is then evaluated at its extremes themselves, an
    extreme misplaced by ``dt`` errs by ``|P1'| dt^2 / 2``), at a break (a knot), where the
    pieces end, or either side of a jump (a knot). [W, J]"""
    return graded_figures(chain, (), jumps)[1]


#: The two-input analysis' constant-speed motor, whose flywheel :func:`graded_figures` gives.
FLYWHEEL_DRIVE = ("hybrid", "constant_speed_motor")


def graded_figures(chain, keys, jumps=(), flywheel=FLYWHEEL_DRIVE) -> tuple:
    """``(integrals, flywheel)``: each drive ``key``'s motoring and regenerating energy
    ``int max(+-P, 0) dt`` of the motion, on the graded mesh of :func:`graded_quadrature`
    cut at every power's zero crossing (the kinks of ``max(P, 0)``; ``P ~ tau^-1/2`` at a
    dwell singularity is integrable, the tail rule takes the innermost cells), as
    ``{key: {"energy_motoring", "energy_motoring_bound", "energy_regenerating",
    "energy_regenerating_bound"}}`` [J], and :func:`graded_flywheel`'s figures of
    ``jumps`` for the drive ``flywheel`` (None: none, ``{}``).  One root search and one
    second pass for all: the powers' zero crossings and the flywheel's ``P1 = P``.  Any
    analysis chain (:func:`hymac.analysis.quadrature.drive_integrals`'): the two-input
    analysis' and the slider-crank's (:mod:`hymac.analysis.extremes`)."""
    from hymac.analysis.quadrature import _evaluate, level_crossings
    cs = None if flywheel is None else (flywheel, "power")
    T = float(chain.knot_times[-1] - chain.knot_times[0])
    quad = graded_quadrature(chain)
    vals = _evaluate(chain, quad.t)
    w_jump = float(sum(w for _, w in jumps))
    mean = 0.0 if cs is None else (quad.integral(vals[cs])[0] + w_jump) / T
    funcs = ([] if cs is None else [(cs, mean)]) + [((key, "power"), 0.0) for key in keys]
    quad = graded_quadrature(chain, level_crossings(chain, quad, vals, funcs, 1e-9 * T))
    vals = _evaluate(chain, quad.t)
    out = {}
    for key in keys:
        p = vals[(key, "power")]
        e_mot, b_mot = quad.integral(np.maximum(p, 0.0))
        e_reg, b_reg = quad.integral(np.maximum(-p, 0.0))
        out[key] = {"energy_motoring": e_mot, "energy_motoring_bound": b_mot,
                    "energy_regenerating": e_reg, "energy_regenerating_bound": b_reg}
    if cs is None:
        return out, {}
    p1 = vals[cs]
    work, b_work = quad.integral(p1)
    mean = (work + w_jump) / T
    e, b_e = quad.cumulative(p1 - mean)
    edges = quad.edges
    left, right = e.copy(), e.copy()
    t0 = edges[0]
    for tj, wj in jumps:                # each jump's step of E, both one-sided values
        tj = t0 + float(np.mod(tj - t0, T))
        at = np.abs(edges - tj) <= 1e-12 * T
        left += wj * ((edges > tj) & ~at)
        right += wj * ((edges > tj) | at)
    fly = {"mean_power_W": mean, "mean_power_bound_W": b_work / T,
           "energy_fluctuation_J": float(max(np.max(left), np.max(right))
                                         - min(np.min(left), np.min(right))),
           "energy_fluctuation_bound_J": 2.0 * b_e, "jump_work_J": w_jump}
    return out, fly


#: Why a motion with a dwell singularity has no RMS torque
#: (:mod:`hymac.analysis.two_input_differential`'s docstring derives it).
RMS_DIVERGES = ("RMS torque: the samples', the motion's diverges (the torque grows like "
                "tau^-1/2 at a dwell singularity, int T^2 dt like log)")


def singular_integrals(energies: dict, rms: dict, samples: int) -> dict:
    """The ``integrals`` of :class:`~hymac.analysis.requirements.DriveRequirement` for
    drives whose torque grows like ``tau^-1/2`` at a dwell singularity: the energies of
    :func:`graded_figures` (``energies``) with their bounds, the RMS torque the samples'
    (``rms[key]``, the trapezoid over ``samples`` points: the motion's diverges, so
    ``torque_rms_obtained`` is ``"sampled"``)."""
    rule = ("energies: Gauss-Kronrod (15 points) on the smooth pieces, graded toward the "
            "dwell singularities' knots (tail rule at the innermost cells, "
            "two_input_balance.graded_quadrature)")
    out = {}
    for key, g in energies.items():
        out[key] = {"torque_rms": float(rms[key]), "torque_rms_obtained": "sampled",
                    "energy_motoring": g["energy_motoring"],
                    "energy_regenerating": g["energy_regenerating"],
                    "integration": (f"{rule}; bounds |K15 - G7|: energies "
                                    f"{g['energy_motoring_bound']:.2g} J, "
                                    f"{g['energy_regenerating_bound']:.2g} J; {RMS_DIVERGES} "
                                    f"(the trapezoid over {samples} samples)")}
    return out
