"""Cycle integrals of piecewise-smooth functions of time, with an error bound.

The energies, means and RMS values of an analysis are integrals over one cycle of
quantities that are smooth between the knots of the motion law and the breakpoints of the
process load, and jump or kink there.  The trapezoid rule over equally spaced samples
then errs by ``O(h)`` at every step (``h`` the sample spacing: 2 % at 360 points on the
press example), however smooth the pieces.  Here the cycle is cut at the breakpoints
(``breaks``), every piece into sub-intervals no longer than ``max_step``, and each
sub-interval is integrated by the 15-point Gauss-Kronrod rule (exact for polynomials of
degree 22; its 7 Gauss nodes, degree 13, give the error estimate)::

    I = sum K15,        bound = sum |K15 - G7|

``|K15 - G7|`` is the error estimate of the lower rule (QUADPACK's ``qk15``); on a smooth
sub-interval K15 is many orders more accurate, so the bound is conservative.  A positive
part ``max(f, 0)`` (motoring energy) has a kink where ``f`` changes sign: those times are
found first (:func:`bracketed_roots`, on the function itself) and added to the breaks, so
that every integrand is smooth on every sub-interval.

Nodes and weights: Piessens et al., QUADPACK (1983), routine ``qk15``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CycleQuadrature", "cycle_quadrature", "bracketed_roots", "sign_brackets",
           "level_crossings",
           "drive_integrals", "chain_breaks", "QUADRATURE_CELLS",
           "GK15_NODES", "GK15_WEIGHTS", "G7_WEIGHTS"]

#: Sub-intervals a cycle of the quadrature (at most; the pieces' ends add more): the bound
#: of 15-point Gauss-Kronrod on T/240 is ~1e-9 of the energies on the examples.
QUADRATURE_CELLS = 240

_X = (0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
      0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
      0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
      0.207784955007898467600689403773245, 0.0)
_WK = (0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
       0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
       0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
       0.204432940075298892414161999234649, 0.209482141084727828012999174891714)
_WG = (0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
       0.381830050505118944950369775488975, 0.417959183673469387755102040816327)
#: The 15 Kronrod nodes on [-1, 1], increasing.
GK15_NODES = np.array([-x for x in _X[:-1]] + [0.0] + list(_X[-2::-1]))
#: Their Kronrod weights (sum 2).
GK15_WEIGHTS = np.array(list(_WK[:-1]) + [_WK[-1]] + list(_WK[-2::-1]))
#: The 7-point Gauss weights at the same nodes (0 at the Kronrod-only nodes; sum 2).
G7_WEIGHTS = np.zeros(15)
G7_WEIGHTS[[1, 3, 5]] = _WG[:3]
G7_WEIGHTS[7] = _WG[3]
G7_WEIGHTS[[13, 11, 9]] = _WG[:3]


@dataclass(frozen=True)
class CycleQuadrature:
    """The nodes of one cycle's quadrature (module docstring).

    Attributes
    ----------
    t : ndarray
        Nodes, increasing. [s]
    weight, weight_gauss : ndarray
        Kronrod and Gauss weights of the nodes (times half their sub-interval). [s]
    cell : ndarray of int
        Sub-interval of each node.
    piece : ndarray of int
        Smooth piece (between two breaks) of each node.
    edges : ndarray
        The sub-intervals' ends, ``cells + 1`` values from the first break to the last. [s]
    """

    t: np.ndarray
    weight: np.ndarray
    weight_gauss: np.ndarray
    cell: np.ndarray
    piece: np.ndarray
    edges: np.ndarray

    def integral(self, f) -> tuple[float, float]:
        """``(integral, bound)`` of ``f`` given at :attr:`t`. [unit of f x s]"""
        f = np.asarray(f, float)
        k = np.bincount(self.cell, self.weight * f, minlength=self.edges.size - 1)
        g = np.bincount(self.cell, self.weight_gauss * f, minlength=self.edges.size - 1)
        return float(np.sum(k)), float(np.sum(np.abs(k - g)))

    def cumulative(self, f) -> tuple[np.ndarray, float]:
        """The integral of ``f`` from the first edge to every edge (``0`` first), and the
        bound of the whole. [unit of f x s]"""
        f = np.asarray(f, float)
        k = np.bincount(self.cell, self.weight * f, minlength=self.edges.size - 1)
        g = np.bincount(self.cell, self.weight_gauss * f, minlength=self.edges.size - 1)
        return np.concatenate(([0.0], np.cumsum(k))), float(np.sum(np.abs(k - g)))


def cycle_quadrature(breaks, max_step: float) -> CycleQuadrature:
    """The nodes for the breakpoints ``breaks`` (increasing, the first and the last the
    cycle's ends): each piece cut into equal sub-intervals no longer than ``max_step``. [s]"""
    b = np.asarray(breaks, float)
    if b.ndim != 1 or b.size < 2 or np.any(np.diff(b) <= 0) or not max_step > 0:
        raise ValueError("breaks must increase and max_step be > 0")
    counts = np.maximum(1, np.ceil(np.diff(b) / max_step - 1e-9).astype(int))
    edges = np.concatenate([np.linspace(b[i], b[i + 1], c + 1)[:-1]
                            for i, c in enumerate(counts)] + [b[-1:]])
    piece_of_cell = np.repeat(np.arange(counts.size), counts)
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    t = (mid[:, None] + half[:, None] * GK15_NODES[None, :]).ravel()
    weight = (half[:, None] * GK15_WEIGHTS[None, :]).ravel()
    weight_gauss = (half[:, None] * G7_WEIGHTS[None, :]).ravel()
    cell = np.repeat(np.arange(mid.size), 15)
    return CycleQuadrature(t, weight, weight_gauss, cell, piece_of_cell[cell], edges)


def sign_brackets(quad: CycleQuadrature, f) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(lo, hi, f_lo, f_hi)``: consecutive nodes of one smooth piece between which ``f``
    changes sign (strictly)."""
    f = np.asarray(f, float)
    i = np.flatnonzero((f[:-1] * f[1:] < 0) & (quad.piece[:-1] == quad.piece[1:]))
    return quad.t[i], quad.t[i + 1], f[i], f[i + 1]


def bracketed_roots(fun, lo, hi, f_lo, f_hi, tol: float, iterations: int = 60) -> np.ndarray:
    """Roots of ``fun`` (vectorised: ``fun(t) -> array``) in the brackets ``[lo, hi]`` with
    ``f_lo f_hi < 0``, all at once, by the Illinois variant of regula falsi (superlinear,
    never leaves its bracket); stops when every bracket is shorter than ``tol``
    or its value vanishes. [s]"""
    lo, hi = np.array(lo, float), np.array(hi, float)
    fl, fh = np.array(f_lo, float), np.array(f_hi, float)
    if lo.size == 0:
        return lo
    side = np.zeros(lo.size, int)
    t = 0.5 * (lo + hi)
    for _ in range(iterations):
        t = np.where(fh != fl, (lo * fh - hi * fl) / np.where(fh != fl, fh - fl, 1.0),
                     0.5 * (lo + hi))
        t = np.clip(t, np.minimum(lo, hi), np.maximum(lo, hi))
        ft = np.asarray(fun(t), float)
        done = (ft == 0.0) | (np.abs(hi - lo) <= tol)
        if np.all(done):
            break
        left = np.sign(ft) == np.sign(fl)
        # the Illinois rule: halve the value of the end kept twice running
        fh = np.where(left & (side == 1), 0.5 * fh, fh)
        fl = np.where(~left & (side == -1), 0.5 * fl, fl)
        lo, fl = np.where(left, t, lo), np.where(left, ft, fl)
        hi, fh = np.where(left, hi, t), np.where(left, fh, ft)
        side = np.where(left, 1, -1)
    return t


def level_crossings(chain, quad: CycleQuadrature, vals: dict, funcs, tol: float) -> np.ndarray:
    """Where each series ``vals[q]`` of ``funcs``' ``(q, level)`` (``chain``'s values at
    ``quad.t``) crosses its level inside a smooth piece: :func:`sign_brackets` of every
    one, then :func:`bracketed_roots` on the chain itself, all brackets in one vectorised
    search (one chain evaluation a round), to ``tol``. [s]"""
    if not funcs:
        return np.array([])
    brackets = [sign_brackets(quad, vals[q] - level) for q, level in funcs]
    which = np.concatenate([np.full(b[0].size, i) for i, b in enumerate(brackets)])
    levels = np.array([level for _, level in funcs])

    def shifted(t):                     # every bracket's series less its level, one pass
        v = _evaluate(chain, t)
        rows = np.stack([v[q] for q, _ in funcs])
        return rows[which, np.arange(which.size)] - levels[which]

    lo, hi, flo, fhi = (np.concatenate([b[k] for b in brackets]) for k in range(4))
    return bracketed_roots(shifted, lo, hi, flo, fhi, tol)


def chain_breaks(chain, extra=()) -> np.ndarray:
    """The ends of an analysis chain's smooth pieces over its cycle: its motion's
    ``knot_times``, the load's ``kinks`` and ``extra`` times, within the cycle, merged
    closer than ``1e-9`` of the period. [s]"""
    t0, t1 = chain.knot_times[0], chain.knot_times[-1]
    period = t1 - t0
    b = np.unique(np.concatenate([chain.knot_times, chain.kinks, np.asarray(extra, float)]))
    b = b[(b >= t0) & (b <= t1)]
    keep = np.append(True, np.diff(b) > 1e-9 * period)
    b = b[keep]
    b[-1] = t1
    return b


def _evaluate(chain, t):
    """``chain.evaluate`` at times ``t`` (inside the smooth pieces), each point continued
    from a sample of its own piece (a chain with its own ``near`` chooses): the uniform
    sample ``chain.t_s`` at or before it, or the next one where a piece's end lies from
    that sample up to the point -- a sample on a knot (a dead centre the slider rests on,
    where the crank speed steps) holds one side's branch only."""
    if hasattr(chain, "near"):
        return chain.evaluate(t)
    t = np.asarray(t, float)
    t_s, n = chain.t_s, chain.t_s.size
    period = chain.knot_times[-1] - chain.knot_times[0]
    k = np.floor((t - t_s[0]) / (period / n) + 1e-9).astype(int)
    k = np.clip(k, 0, n - 1)
    ends = chain_breaks(chain)
    tol = 1e-12 * period
    # a piece's end in [t_s[k] - tol, t): the sample is not in the point's piece
    i = np.searchsorted(ends, t_s[k] - tol, side="left")
    after = (i < ends.size) & (ends[np.minimum(i, ends.size - 1)] < t)
    near = np.where(after, (k + 1) % n, k)
    return chain.evaluate(t, near)


def drive_integrals(chain, keys, flywheel=None, between: str | None = None):
    """Every drive's cycle integrals of the motion itself: RMS torque, motoring and
    regenerating energy, with their bounds (module docstring), for any analysis chain --
    ``evaluate(t[, near]) -> {(key, quantity): array}`` with ``"torque"`` and ``"power"``,
    ``knot_times``, ``kinks`` and ``t_s`` -- the two-input analysis'
    (:mod:`hymac.analysis.two_input_exact`) and the slider-crank's
    (:mod:`hymac.analysis.extremes`).

    Two passes: the first quadrature, cut at the pieces' ends (:func:`chain_breaks`), gives
    the mean of ``flywheel``'s power; the second is cut at every power's zero crossing (the
    kinks of ``max(P, 0)``) and at ``flywheel``'s ``P = mean`` (its energy's extremes),
    found by :func:`bracketed_roots` to ``1e-9`` of the period (a kink misplaced by ``dt``
    errs by ``|P'| dt^2 / 2``).  Sub-intervals: ``T / QUADRATURE_CELLS`` at most.

    Parameters
    ----------
    chain
        The analysis chain.
    keys : sequence
        The drives (``key`` of ``(key, quantity)``).
    flywheel : key or None
        A drive whose mean power and energy fluctuation are wanted (the constant-speed
        motor's, for its flywheel).
    between : str or None
        The pieces' ends in words, for the rule's text (default the chain's
        ``breaks_text``, else knots, load breakpoints and zero crossings).

    Returns
    -------
    (dict, dict or None)
        ``{key: {"torque_rms": [N m], "energy_motoring": [J], "energy_regenerating": [J],
        "integration": rule and bounds}}`` (:attr:`~hymac.analysis.requirements.
        DriveRequirement.integrals`), and for ``flywheel`` ``mean_power_W``,
        ``mean_power_bound_W``, ``energy_fluctuation_J``, ``energy_fluctuation_bound_J``.
    """
    keys = list(keys)
    T = float(chain.knot_times[-1] - chain.knot_times[0])
    step = T / QUADRATURE_CELLS
    quad = cycle_quadrature(chain_breaks(chain), step)
    mean = 0.0
    if flywheel is not None:      # pass 1: the mean power of the flywheel's motor
        vals = _evaluate(chain, quad.t)
        mean = quad.integral(vals[(flywheel, "power")])[0] / T
    else:
        vals = _evaluate(chain, quad.t)
    funcs = [(key, 0.0) for key in keys] + ([(flywheel, mean)] if flywheel is not None else [])
    roots = level_crossings(chain, quad, vals, [((key, "power"), level)
                                                for key, level in funcs], 1e-9 * T)
    quad = cycle_quadrature(chain_breaks(chain, roots), step)
    vals = _evaluate(chain, quad.t)
    between = between or getattr(chain, "breaks_text",
                                 "the knots, the load's breakpoints and the powers' zero "
                                 "crossings")
    rule = (f"Gauss-Kronrod (15 points) on {quad.edges.size - 1} sub-intervals of the smooth "
            f"pieces between {between}")
    out = {}
    for key in keys:
        p, tq = vals[(key, "power")], vals[(key, "torque")]
        e_mot, b_mot = quad.integral(np.maximum(p, 0.0))
        e_reg, b_reg = quad.integral(np.maximum(-p, 0.0))
        sq, b_sq = quad.integral(tq * tq)
        rms = float(np.sqrt(max(sq, 0.0) / T))
        b_rms = b_sq / (2.0 * T * rms) if rms > 0 else float(np.sqrt(b_sq / T))
        out[key] = {"torque_rms": rms, "energy_motoring": e_mot, "energy_regenerating": e_reg,
                    "integration": f"{rule}; bounds |K15 - G7|: RMS torque {b_rms:.2g} N m, "
                                   f"energies {b_mot:.2g} J, {b_reg:.2g} J"}
    fly = None
    if flywheel is not None:
        p1 = vals[(flywheel, "power")]
        work, b_work = quad.integral(p1)
        e, b_e = quad.cumulative(p1 - work / T)
        fly = {"mean_power_W": work / T, "mean_power_bound_W": b_work / T,
               "energy_fluctuation_J": float(np.max(e) - np.min(e)),
               "energy_fluctuation_bound_J": 2.0 * b_e}
    return out, fly
