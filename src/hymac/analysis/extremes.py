"""Exact extremes of the inverse analysis: every min/max is the motion's, not the samples'.

For each reported quantity q(t) of a motion -- the crank's speed, acceleration, torque and
power, and every motor's speed, acceleration, torque and power in every arrangement -- the
extreme over the cycle is the largest of

* the **one-sided limits at every knot** (a dead-centre passage or dwell is a knot of the
  designed motions): q at ``t_k -+ s`` and ``t_k -+ 2 s`` with ``s = 1e-9 T``, extrapolated
  to ``s -> 0`` by Richardson, ``q_k = 2 q(s) - q(2 s)`` (each side is smooth up to the
  knot, so the error is ``O(q'' s^2) ~ 1e-18 T^2 q''``, far below round-off); and
* the **interior extrema**: every sampled local extreme within the sampling-error bound
  (``max |second difference|``) of the sampled extreme is refined by Newton's method on
  ``q'(t) = 0``, with ``q'`` and ``q''`` from central differences of the chain evaluated at
  the refined times (step ``h_d = 1e-6 T``, or a tenth of a shorter piece: the root is
  found to ``~eps T_q^2 / h_d`` and the value, stationary there, to round-off), kept inside its
  smooth piece (between the neighbouring samples and knots); converged when the last
  Newton step is below ``1e-6 step + 1e-9 T`` (which moves the value by
  ``< q'' (1e-9 T)^2``, far below round-off).

The chain is evaluated point by point at those times:
motion (:meth:`~hymac.motion.profile.MotionProfile.evaluate_split`) ->
crank (:func:`hymac.linkage.inverse.crank_state`, the branch of the neighbouring sample) ->
crank torque ``J alpha + 1/2 J' omega^2 - F x'`` -> each arrangement
(:func:`hymac.analysis.split.analyse_arrangement`).

Where the crank acceleration is unbounded (a dead-centre dwell met with non-zero jerk,
:func:`hymac.analysis.feasibility.dwell_singularities`) the quantities that contain it have
no exact extreme: they are reported as ``"sampled"`` with their sampling (the analysis
warns with the growth law).  A process load that is only piecewise linear in ``x`` has kinks
where the slider crosses a breakpoint of the table: those times are found by bisection and
treated as knots (one-sided limits, pieces' ends).  An extreme whose refinement did not
converge is reported as the best sample, ``"sampled"``.

A quantity whose one-sided limits differ at a knot by more than ``1e-6`` of its largest
magnitude is a :class:`~hymac.results.extremes.Jump` (a real jump is a finite fraction of
it; the one-sided limits agree to ``~1e-12`` where the quantity is continuous).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hymac.analysis.quadrature import drive_integrals
from hymac.analysis.split import analyse_arrangement
from hymac.linkage.inverse import crank_state
from hymac.results.extremes import Extreme, Jump, Range
from hymac.results.figures import sampled_range

__all__ = ["QUANTITIES", "MotionExtremes", "motion_extremes", "motion_integrals", "sampled_extremes",
           "function_extremes", "load_kinks"]

#: Reported quantities and their units.
QUANTITIES = {"speed": "rad/s", "acceleration": "rad/s^2", "torque": "N m", "power": "W"}
#: Quantities that contain the crank acceleration (unbounded at a dwell singularity).
_WITH_ALPHA = ("acceleration", "torque", "power")
_ROLES = {"servo": "servo", "constant_speed_motor": "constant-speed motor"}
_NEWTON = 4            # iterations (quadratic convergence from within half a sample step)
_JUMP_REL = 1e-6


@dataclass(frozen=True)
class MotionExtremes:
    """Extremes and jumps of one motion's analysis.

    Attributes
    ----------
    crank : dict
        ``{quantity: Range}`` of the crank (:data:`QUANTITIES`).
    crank_jumps : list of Jump
    drives : dict
        ``{(arrangement, role): ({quantity: Range}, [Jump])}``, role ``"servo"`` or
        ``"constant_speed_motor"``.
    integrals : dict
        ``{(arrangement, role): integrals}`` of the motion itself
        (:func:`hymac.analysis.quadrature.drive_integrals`, the two-input analysis' route)
        for every drive whose torque is bounded; for the others (a dwell singularity,
        ``T ~ tau^-1/2``) the energies on the graded mesh and the samples' RMS, whose
        motion's value diverges (:func:`hymac.analysis.two_input_balance.singular_integrals`).
    """

    crank: dict
    crank_jumps: list
    drives: dict
    integrals: dict = field(default_factory=dict)


class _Chain:
    """The analysis chain at arbitrary times (module docstring)."""

    def __init__(self, rig, spec, core, couplings, constant_speed):
        self.rig, self.spec, self.core = rig, spec, core
        self.couplings, self.w1 = couplings, constant_speed
        self.profile = spec.profile
        self.t_s = core["t"]
        self.branch_s = core["branch"]
        self.knot_times = self.profile.knot_times
        self.kinks = load_kinks(spec.load, self.t_s, core["x"], self.profile)

    def branch_at(self, t, near):
        """Branch of the points ``t`` from the sample index ``near`` on their side: from its
        neighbour towards the point where that sample rests on a dead centre (whose branch
        is ambiguous) or where a dead-centre passage lies between them."""
        n = self.t_s.size
        near = np.asarray(near)
        tw = _wrap(t, self)
        rest = self.core["omega"][near] == 0.0
        side = np.where(tw >= self.t_s[near], 1, -1)
        # a dead-centre passage between the sample and the point: the branch beyond it
        p = np.asarray(self.core["passages"], float)
        crossed = ((p[None, :] - self.t_s[near][:, None]) * (p[None, :] - tw[:, None]) < 0).any(axis=1) \
            if p.size else np.zeros(near.shape, bool)
        return self.branch_s[np.where(rest | crossed, (near + side) % n, near)]

    def evaluate(self, t, near) -> dict:
        """All quantities at times ``t`` (points strictly inside smooth pieces), each point
        on the branch of sample ``near``: ``{(owner, quantity): array}`` with owner
        ``"crank"`` or ``(arrangement, role)``."""
        lk = self.rig.linkage
        s = self.profile.evaluate_split(t)
        th, w, al, ratio = crank_state(lk.crank_radius, lk.rod_length, lk.offset, s.ref, s.dx,
                                       s.v, s.a, s.j, s.snap, self.branch_at(t, near))
        J, dJ = lk.effective_inertia(th)
        torque = J * al + 0.5 * dJ * w * w
        load = self.spec.load
        if load is not None:
            torque = torque - np.asarray(load(t, s.x, s.v), float) * ratio
        out = {("crank", "speed"): w, ("crank", "acceleration"): al,
               ("crank", "torque"): torque, ("crank", "power"): torque * w}
        period, revs = self.profile.period, self.core["revolutions"]
        for name, c in self.couplings.items():
            if name == "constant":
                th_u, w_u, tq_u = self._uniform(t)
                res = analyse_arrangement(c, t, th_u, w_u, np.zeros_like(t), tq_u, period,
                                          revs, self.w1)
            else:
                res = analyse_arrangement(c, t, th, w, al, torque, period, revs, self.w1)
            for role in _ROLES:
                req = getattr(res, role)
                if req is not None:
                    for q, arr in (("speed", req.speed), ("acceleration", req.acceleration),
                                   ("torque", req.torque), ("power", req.power)):
                        out[((name, role), q)] = np.asarray(arr, float)
        return out

    def _uniform(self, t):
        """The fundamental motion (crank at its mean speed) of the ``constant`` arrangement."""
        lk = self.rig.linkage
        u = self.core["uniform_law"]
        th = u["theta0"] + u["w"] * (t - self.t_s[0])
        _, dJ = lk.effective_inertia(th)
        tq = 0.5 * dJ * u["w"] ** 2
        if self.spec.load is not None:
            x, ratio = lk.position(th), lk.ratio(th)
            tq = tq - np.asarray(self.spec.load(t, x, ratio * u["w"]), float) * ratio
        return th, np.full_like(t, u["w"]), tq


def _samples(core, results) -> dict:
    """The sampled arrays of every quantity, keyed as :meth:`_Chain.evaluate`."""
    out = {("crank", "speed"): core["omega"], ("crank", "acceleration"): core["alpha"],
           ("crank", "torque"): core["torque"], ("crank", "power"): core["torque"] * core["omega"]}
    for name, res in results.items():
        for role in _ROLES:
            req = getattr(res, role)
            if req is not None:
                for q in QUANTITIES:
                    arr = {"speed": req.speed, "acceleration": req.acceleration,
                           "torque": req.torque, "power": req.power}[q]
                    out[((name, role), q)] = np.asarray(arr, float)
    return out


def load_kinks(load, t_s, x_s, profile) -> np.ndarray:
    """Times at which the output crosses a breakpoint of the process-load table ``load``
    (a :class:`~hymac.motion.spec.ProcessLoad`, or None: none; the torque has a kink or a
    step there): bisection on ``x(t) - x_b`` between the samples ``t_s, x_s`` of the
    ``profile`` that bracket it (``x`` is monotonic between samples of a realisable
    motion), 60 halvings.

    Every crossing of every breakpoint is bisected at once (one evaluation of the profile
    a halving), and the halvings stop once one leaves every bracket as it was: a halving
    is a function of the bracket alone, so from there on each would leave it again (the
    brackets are then adjacent floating-point numbers, after ~53 halvings of a sample
    step): the times are those of all 60 halvings, to the bit."""
    if load is None:
        return np.zeros(0)
    t_next = np.append(t_s[1:], profile.knot_times[-1])
    x_next = np.append(x_s[1:], x_s[0])
    positions = np.asarray(load.position, float)
    if positions.size == 0:
        return np.zeros(0)
    crossings = [np.flatnonzero((x_s - xb) * (x_next - xb) < 0) for xb in positions]
    i = np.concatenate(crossings)
    xb = np.repeat(positions, [c.size for c in crossings])
    lo, hi = t_s[i], t_next[i]
    up = x_next[i] > x_s[i]
    if i.size:
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            below = profile.evaluate(mid).x < xb
            new_lo, new_hi = np.where(below == up, mid, lo), np.where(below == up, hi, mid)
            if np.array_equal(new_lo, lo) and np.array_equal(new_hi, hi):
                break
            lo, hi = new_lo, new_hi
    out = [0.5 * (lo + hi)] + [t_s[x_s == b] for b in positions]
    return np.unique(np.concatenate(out))


def _knot_sides(chain, period):
    """Times, neighbouring-sample indices and (knot, side) labels of the one-sided
    evaluations: per knot (and load kink) ``t_k - s, t_k - 2s`` (left) and ``t_k + s,
    t_k + 2s`` (right)."""
    t_s = chain.t_s
    n = t_s.size
    knots = np.union1d(chain.knot_times[:-1], chain.kinks)
    # a load breakpoint met at a knot (the slider rests on it in a dwell) is found by
    # bisection within an ulp or so of the knot: one point, not two
    keep = np.append(True, np.diff(knots) > 1e-12 * period)
    knots = knots[keep]
    t_end = chain.knot_times[-1]
    s = 1e-9 * period
    times, near = [], []
    for tk in knots:
        left_t = (t_end if tk == knots[0] else tk)
        i_left = int(np.searchsorted(t_s, tk, side="left")) - 1      # last sample < knot
        i_left = i_left % n if tk != knots[0] else n - 1
        i_right = int(np.searchsorted(t_s, tk, side="right")) % n    # first sample > knot
        times += [left_t - s, left_t - 2 * s, tk + s, tk + 2 * s]
        near += [i_left, i_left, i_right, i_right]
    return np.array(times), np.array(near), knots


def _candidates(q, margin_factor=1.0):
    """Indices of sampled local maxima within the sampling-error bound of the maximum."""
    prev, nxt = np.concatenate((q[-1:], q[:-1])), np.concatenate((q[1:], q[:1]))
    second = np.abs(nxt - 2 * q + prev)
    margin = margin_factor * float(second.max()) + 1e-12 * float(np.abs(q).max())
    flat = (q == prev) & (q == nxt)               # a plateau (a dwell): its value is exact
    return np.flatnonzero((q >= prev) & (q >= nxt) & (q >= q.max() - margin) & ~flat)


def _refine(chain, keys, signs, idx, period, extra_t, extra_near):
    """Newton on q' = 0 for every (key, sign, sample index): returns times, values, the
    convergence flags and the chain at the ``extra`` points (evaluated with the first
    iteration, to save a pass).  The value of a converged candidate is the one at the last
    stencil's centre, which its last step moved by ``q'' dt^2 < 1e-16 q``."""
    t_s, n = chain.t_s, chain.t_s.size
    step = period / n
    knots = np.union1d(chain.knot_times, chain.kinks)
    lo = np.empty(idx.size)
    hi = np.empty(idx.size)
    for k, i in enumerate(idx):       # the smooth piece around sample i, inside its neighbours
        a = t_s[i] - step
        b = t_s[i] + step
        inside = knots[(knots > a) & (knots < b)]
        below, above = inside[inside <= t_s[i]], inside[inside > t_s[i]]
        lo[k] = below.max() if below.size else a
        hi[k] = above.min() if above.size else b
    guard = 1e-6 * step
    lo, hi = lo + guard, hi - guard
    tt = np.clip(t_s[idx], lo, hi)
    hd = np.minimum(1e-6 * period, 0.1 * (hi - lo))
    # a step this small moves the value by ~ q'' dt^2 < 1e-16 q: converged
    settle = 1e-6 * step + 1e-9 * period
    sgn = np.asarray(signs, float)
    m = idx.size
    extra = None
    for it in range(_NEWTON):
        at = np.clip(tt, lo + hd, hi - hd)            # the stencil inside the piece
        pts = np.concatenate([at - hd, at, at + hd] + ([extra_t] if it == 0 else []))
        near = np.concatenate([np.tile(idx, 3)] + ([extra_near] if it == 0 else []))
        vals = chain.evaluate(_wrap(pts, chain), near)
        if it == 0:
            extra = {key: v[3 * m:] for key, v in vals.items()}
        qm, q0, qp = (np.array([sgn[k] * vals[keys[k]][part * m + k]
                                for k in range(m)]) for part in range(3))
        d1 = (qp - qm) / (2 * hd)
        d2 = (qp - 2 * q0 + qm) / hd ** 2
        ok = d2 < 0                                    # a maximum of sgn * q
        new = np.where(ok, at - d1 / np.where(ok, d2, 1.0), tt)
        clipped = np.clip(new, lo, hi)
        converged = ok & (clipped == new) & (np.abs(new - at) <= settle)
        value, when = sgn * q0, at
        tt = clipped
    return when, value, converged, extra


def _wrap(t, chain):
    t0, t_end = chain.knot_times[0], chain.knot_times[-1]
    return t0 + np.mod(t - t0, t_end - t0)


def motion_extremes(rig, spec, core, results, singular_knots, couplings) -> MotionExtremes:
    """Exact extremes and jumps of every quantity of one motion's analysis (module docstring).

    Parameters
    ----------
    rig : Rig
    spec : MotionSpec
    core : dict
        The sampled crank side of :func:`hymac.analysis.analyse.analyse_motion` (with the
        samples' ``branch``, the ``passages`` and the ``uniform_law``).
    results : dict
        ``{arrangement: ArrangementResult}`` on the samples.
    singular_knots : list of DwellSingularity
        Where the crank acceleration is unbounded.
    couplings : dict
        ``{arrangement: Coupling}`` of ``results``.
    """
    chain = _Chain(rig, spec, core, couplings, spec.constant_speed)
    sampled = _samples(core, results)
    unbounded = _unbounded(bool(singular_knots))

    def label(key):
        owner, quantity = key
        return (f"crank {quantity}" if owner == "crank" else
                f"{_ROLES[owner[1]]} {quantity} ({owner[0]})"), QUANTITIES[quantity]

    ranges, jumps = function_extremes(chain, sampled, f"{core['t'].size} points a cycle",
                                      label, unbounded)
    crank = {q: ranges[("crank", q)] for q in QUANTITIES}
    crank_jumps = [j for q in QUANTITIES for j in jumps[("crank", q)]]
    drives = {}
    for key in ranges:
        owner, quantity = key
        if owner == "crank":
            continue
        r, j = drives.setdefault(owner, ({}, []))
        r[quantity] = ranges[key]
        j.extend(jumps[key])
    return MotionExtremes(crank=crank, crank_jumps=crank_jumps, drives=drives,
                          integrals=_integrals(chain, list(drives), unbounded, sampled))


def _unbounded(singular: bool):
    """``unbounded(key)``: a quantity ``(owner, quantity)`` with no exact extreme, one that
    holds the crank acceleration at a dwell singularity (``singular``), but for the
    constant arrangement's drives (the crank at its mean speed)."""
    def unbounded(key):
        owner, quantity = key
        return singular and quantity in _WITH_ALPHA and not (
            owner != "crank" and owner[0] == "constant")
    return unbounded


def _integrals(chain, owners, unbounded, sampled) -> dict:
    """``{owner: integrals}`` of the drives ``owners`` (the ``integrals`` of
    :class:`~hymac.analysis.requirements.DriveRequirement`): the cycle integrals of the
    motion (RMS torque, energies), Gauss-Kronrod on the smooth pieces, as the two-input
    analysis; where the torque is ``unbounded`` (a dwell singularity, ``T ~ tau^-1/2``) the
    energies on the graded mesh, as the two-input analysis'
    (:func:`.two_input_balance.graded_figures`), the RMS the samples' (``sampled``, it
    diverges)."""
    bounded = [owner for owner in owners if not unbounded((owner, "torque"))]
    integrals = drive_integrals(chain, bounded)[0] if bounded else {}
    singular_owners = [owner for owner in owners if owner not in bounded]
    if singular_owners:
        from hymac.analysis.two_input_balance import graded_figures, singular_integrals
        energies = graded_figures(chain, singular_owners, flywheel=None)[0]
        rms = {o: float(np.sqrt(np.mean(np.asarray(sampled[(o, "torque")], float) ** 2)))
               for o in singular_owners}      # the periodic trapezoid of equal steps
        integrals.update(singular_integrals(energies, rms, chain.t_s.size))
    return integrals


def motion_integrals(rig, spec, core, results, singular_knots, couplings) -> dict:
    """The ``integrals`` of :func:`motion_extremes` alone, ``{(arrangement, role):
    integrals}`` (same arguments; the same values, without the extremes' search): the
    motion's RMS torques and energies of every drive of ``results``."""
    chain = _Chain(rig, spec, core, couplings, spec.constant_speed)
    sampled = _samples(core, results)
    owners = [(name, role) for name, res in results.items() for role in _ROLES
              if getattr(res, role) is not None]
    return _integrals(chain, owners, _unbounded(bool(singular_knots)), sampled)


def function_extremes(chain, sampled: dict, sampling: str, label, unbounded=None):
    """Exact extremes and jumps of piecewise-smooth functions of time over one cycle
    (module docstring): the one-sided limits at the knots, the refined interior extrema,
    the samples' extremes where neither is available.

    Parameters
    ----------
    chain : object
        The functions at arbitrary times: attributes ``t_s`` (the samples, equally spaced
        over one period from ``knot_times[0]``, end excluded), ``knot_times`` (``t_0 ...
        t_n = t_0 + T``, the smooth pieces' ends), ``kinks`` (further breakpoints, e.g.
        :func:`load_kinks`) and ``evaluate(t, near) -> {key: array}`` (every key of
        ``sampled`` at times ``t`` strictly inside smooth pieces, each point continued from
        the sample ``near``).
    sampled : dict
        ``{key: array}`` of the samples at ``t_s``.
    sampling : str
        How the samples were taken (for ``"sampled"`` extremes).
    label : callable
        ``label(key) -> (name, unit)`` of a :class:`~hymac.results.extremes.Jump`.
    unbounded : callable or None
        ``unbounded(key) -> bool``: a quantity with no exact extreme (reported sampled).

    Returns
    -------
    (dict, dict)
        ``{key: Range}`` and ``{key: [Jump]}``.
    """
    unbounded = unbounded or (lambda key: False)
    period = float(chain.knot_times[-1] - chain.knot_times[0])
    t_s = chain.t_s
    # one-sided limits at the knots (Richardson to s -> 0)
    kt, knear, knots = _knot_sides(chain, period)
    # interior extrema: refine every candidate of every quantity in one vectorised pass
    keys, signs, idx = [], [], []
    for key, q in sampled.items():
        if q.max() == q.min() or unbounded(key):  # constant: exact; unbounded: sampled
            continue
        for sign in (1.0, -1.0):
            for i in _candidates(sign * q):
                keys.append(key), signs.append(sign), idx.append(i)
    idx = np.array(idx, int)
    if idx.size:
        t_ref, v_ref, conv, kv = _refine(chain, keys, signs, idx, period, kt, knear)
    else:
        t_ref, v_ref, conv, kv = (), (), (), chain.evaluate(kt, knear)
    one_sided = {key: (2 * kv[key][0::4] - kv[key][1::4], 2 * kv[key][2::4] - kv[key][3::4])
                 for key in sampled}
    refined = {}
    for key, sign, tr, vr, cv in zip(keys, signs, t_ref, v_ref, conv):
        refined.setdefault((key, sign), []).append((float(vr), float(tr), bool(cv)))
    ranges, jumps = {}, {}
    for key, q in sampled.items():
        ranges[key] = _assemble(q, t_s, refined, key, one_sided[key], knots,
                                unbounded(key), sampling)
        jumps[key] = [] if unbounded(key) else _jumps(*label(key), one_sided[key], knots, q)
    return ranges, jumps


def sampled_extremes(core, results, sampling: str) -> MotionExtremes:
    """:class:`MotionExtremes` of the samples alone (no jumps): for the finite-difference
    routes, whose figures are those of their step by definition."""
    crank, drives = {}, {}
    for (owner, quantity), q in _samples(core, results).items():
        r = sampled_range(core["t"], q, sampling)
        if owner == "crank":
            crank[quantity] = r
        else:
            drives.setdefault(owner, ({}, []))[0][quantity] = r
    return MotionExtremes(crank=crank, crank_jumps=[], drives=drives)


def _assemble(q, t, refined, key, sides, knots, unbounded, sampling) -> Range:
    """The Range of one quantity from its samples, refined interior extrema and one-sided
    knot limits; ``"sampled"`` (with ``sampling``) where it is unbounded."""
    out = []
    if q.max() == q.min() and not unbounded:      # constant: its value is exact
        e = Extreme(float(q[0]), float(t[0]), "exact", None, None)
        return Range(min=e, max=e)
    for sign, name in ((1.0, "max"), (-1.0, "min")):
        i = int(np.argmax(sign * q))
        best = Extreme(float(q[i]), float(t[i]), "sampled", None, sampling)
        if unbounded:
            out.append(best)
            continue
        cands = [(v, tt, None, cv) for v, tt, cv in refined.get((key, sign), [])]
        for (left, right), tk in zip(zip(*sides), knots):
            cands += [(float(left), float(tk), "left", True), (float(right), float(tk), "right", True)]
        tol = 1e-9 * float(np.abs(q).max() or 1.0)
        good = [c for c in cands if c[3]]
        loose = [c for c in cands if not c[3]]
        if not good:
            out.append(best)
            continue
        v, tt, side, _ = max(good, key=lambda c: sign * c[0])
        # a refinement that did not converge (pushed onto a knot, whose one-sided limit is
        # a candidate itself) decides nothing unless it beats the converged ones; and the
        # motion's extreme is never inside the samples' (both up to round-off)
        beaten = bool(loose) and max(sign * c[0] for c in loose) > sign * v + tol
        if beaten or sign * v < sign * q[i] - tol:
            out.append(best)
        else:
            out.append(Extreme(float(v), float(tt), "exact", side, None))
    return Range(min=out[1], max=out[0])


def _jumps(name, unit, sides, knots, q) -> list:
    scale = float(np.abs(q).max()) or 1.0
    left, right = sides
    return [Jump(name, float(tk), float(l), float(r), unit)
            for l, r, tk in zip(left, right, knots) if abs(r - l) > _JUMP_REL * scale * 1e3]
