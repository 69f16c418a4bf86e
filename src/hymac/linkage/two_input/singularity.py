"""Singular configurations met or approached by a two-input motion, as warnings.

A two-input linkage's output is a coordinate ``u(q1, q2)`` (a motion prescribes it) or, in
path mode, a point ``P(q1, q2)`` (a path prescribes it).  Its singular configurations are
the rank losses of the output's Jacobian by the inputs -- which input cannot move the
output -- and, for a closed loop, the loop's own type II, where the inputs do not determine
the linkage.  Each kind has a measure that is zero there (:mod:`.five_bar` derives the
loop's from its constraint equations, eq. (R) the point's, :mod:`.seven_link` the rod's):

======================  ================================  ============================  ======
kind                    measure                           meaning at zero               output
======================  ================================  ============================  ======
``direct``              ``sin(phi2 - phi1)``              type II: couplers aligned,    both
                                                          the loop is not determined
                                                          by the inputs, torques
                                                          unbounded
``inverse_servo``       ``sin(phi2 - q2)``                type I: servo crank in line   both
                                                          with coupler 2, ``dP/dq2 =
                                                          0`` (so ``du/dq2 = 0``)
``inverse_constant``    ``sin(phi1 - q1)``, P = E only    type I: crank 1 in line with  both
                                                          coupler 1, ``dP/dq1 = 0``
``point_rank``          ``sin(theta - q1)``, P off E      crank 1 in line with C -> P:  point
                                                          ``dP/dq`` of rank one, both
                                                          columns non-zero
``constant_leverage``   ``du/dq1 / max |du/dq1|``         the constant-speed crank      coord.
                                                          cannot move ``u`` (its dead
                                                          centre)
``servo_leverage``      ``du/dq2 / max |du/dq2|``         the servo cannot move ``u``   coord.
                                                          (its dead centre)
``dead_centre``         both leverages at once            neither input moves ``u``:    coord.
                                                          rank 0 (the differential's
                                                          slider-crank dead centres,
                                                          worded as the slider's)
``rod_guide``           ``-sin psi`` (press)              the rod perpendicular to the  both
                                                          ram's guide: the rod dyad's
                                                          singularity, torques
                                                          unbounded
======================  ================================  ============================  ======

With P off the joint E, crank 1 in line with coupler 1 stops E, not P: no event (``dP/dq1``
stays finite there).  A leverage event at the time of a type-I event of the same input is
not repeated (type I implies it), and the two leverages vanishing together are one
``dead_centre`` event.

A run of samples with ``|measure| < margin`` gives one event at its smallest value; a sign
change of the measure inside it marks a passage (like a slider-crank dead centre).  Given
the motion's exact kinematics (``angles_at``, the analysis chain), the event is located on
the motion rather than at a sample: a passage at the measure's root (in the sample step of
the sign change; measure 0), a near miss at the smallest ``|measure|`` over the two sample
steps beside the smallest sample, so neither depends on the sampling
(:attr:`SingularityEvent.obtained`).  The searches
(:func:`~hymac.linkage.two_input.batch_search.interpolated_root`, ``interpolated_minimum``:
a Chebyshev interpolant of 9 points, then probes that prove the root's bracket or settle
the minimum's parabola, Brent's method where the measure is not smooth) of all events run
together, one evaluation of the chain a round for all (:func:`~hymac.linkage.two_input
.batch_search.run_together`; one chain evaluation costs about as much for 50 times as for
one): two rounds a motion where the measures are smooth -- the leverages' searches, of
``du/dq_k`` itself, run with the others on the runs of the samples' peaks, and only a
run that the refined peak changes is searched again.

Near the servo-side kinds (:data:`SERVO_KINDS`) the servo speed ``w2 = (v - u_1 w1) / u_2``
(:mod:`.inverse`; in path mode from ``[dP/dq2, -dX/ds]``) is a ratio of two small numbers:
it is unbounded if only the denominator vanishes, finite where the motion (or the path)
makes the numerator vanish with it -- a motion or path traced by a smooth servo motion
passes at that motion's speed.  Which one holds is read from the solved motion, not
assumed: the event records the largest ``|w2|`` in its run against the largest outside
every run of its kind, and says which.

:func:`event_warnings` gives one warning per event, the inverse kinematics' or the path
follower's own text about the same passage joined to it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from hymac.errors import InputError
from hymac.linkage.two_input.batch_search import (interpolated_minimum, interpolated_root,
                                                  run_together)

__all__ = ["SingularityEvent", "singularity_events", "event_warnings", "transmission_angles",
           "DEFAULT_MARGIN", "KINDS", "SERVO_KINDS", "OUTPUTS"]

#: Default margin: |sin| of 10 degrees, or 17 % of the servo's peak leverage.
DEFAULT_MARGIN = math.sin(math.radians(10.0))

KINDS = {
    "direct": "the couplers come within {deg:.3g} deg of alignment (type-II, direct "
              "singularity: the inputs do not determine the linkage there, the output is not "
              "held and the input torques grow without bound)",
    "inverse_constant": "the constant-speed crank comes within {deg:.3g} deg of line with "
                        "coupler 1 (type-I singularity: dP/dq1 = 0 at the output point, the "
                        "joint E: the crank cannot move the output there; nothing divides by "
                        "its leverage, the crank passes it on its flywheel as a slider-crank "
                        "passes its dead centres)",
    "inverse_servo": "the servo crank comes within {deg:.3g} deg of line with coupler 2 "
                     "(type-I singularity: dP/dq2 = 0, the servo cannot move the output "
                     "there{speed}{branch})",
    "point_rank": "the constant-speed crank comes within {deg:.3g} deg of line with C -> P, "
                  "the line from its pin to the output point on coupler 1 (dP/dq loses "
                  "rank with both columns non-zero: both inputs move the point along one line, across "
                  "C -> P, and one combination of their speeds leaves it at rest{speed})",
    "constant_leverage": "the constant-speed crank's leverage du/dq1 falls to {pct:.3g} % of "
                         "its peak (its dead centre: the crank cannot move the output there, "
                         "as a slider-crank's crank at a dead centre; nothing divides by it, "
                         "the servo speed and the torques stay bounded)",
    "servo_leverage": "the servo's leverage du/dq2 falls to {pct:.3g} % of its peak (its dead "
                      "centre: the servo cannot move the output there{speed})",
    "dead_centre": "both inputs' leverages du/dq1, du/dq2 fall to {pct:.3g} % of their peaks "
                   "together (the output's dead centre: neither input can move it there, "
                   "du/dq of rank 0{speed})",
    "rod_guide": "the connecting rod comes within {deg:.3g} deg of perpendicular to the "
                 "ram's guide (its transmission angle falls to {deg:.3g} deg: the rod dyad's "
                 "singularity, where the rod pushes the ram across its guide; the ram is not "
                 "held there, the rod force and the input torques grow without bound)",
}
#: The wording of :data:`KINDS` at a measure of exactly 0 (a passage located on the motion).
_AT_ZERO = (("comes within 0 deg of line with", "comes in line with"),
            ("come within 0 deg of alignment", "come into alignment"),
            ("comes within 0 deg of perpendicular to", "comes perpendicular to"))
#: A ``dead_centre`` of the slider-crank behind a differential (:attr:`SingularityEvent.where`
#: set), in ``hymac analyse``'s words for the slider's dead centres.
SLIDER_DEAD_CENTRE = ("{verb} the {where} dead centre (crank and rod in line, dx/dtheta_3 = "
                      "0: neither input can move the slider there, both leverages du/dq1, "
                      "du/dq2 at {pct:.3g} % of their peaks{speed})")
#: Outputs :func:`singularity_events` classifies for: a coordinate ``u`` (motions) or the
#: point ``P`` (paths).
OUTPUTS = ("coordinate", "point")

#: Kinds at which the servo speed is a ratio of small numbers (module docstring).
SERVO_KINDS = ("inverse_servo", "servo_leverage", "dead_centre", "point_rank")
#: Largest |w2| near the event, as a multiple of the largest elsewhere, read as "finite":
#: an unbounded ratio N/u_2 sampled within ``margin`` of u_2 = 0 exceeds the speed
#: elsewhere by ~1/margin (6x at the default 10 deg), a numerator vanishing with u_2 does not
#: -- though its speed there may equal the cycle's peak to round-off or to the path's
#: interpolation (the bundled path example at 20,000 samples: 1.0000003x), so the line is
#: drawn at 2x, between the two.
FINITE_SPEED_FACTOR = 2.0


@dataclass(frozen=True)
class SingularityEvent:
    """One approach to (or passage through) a singular configuration.

    Attributes
    ----------
    time : float
        Time of the smallest ``|measure|``; of a passage, the measure's zero.  With the
        motion's exact kinematics (``obtained = "exact"``) both are located on the motion
        between the samples (the measure's root in the sign change's sample step; the
        smallest ``|measure|`` over the two steps beside the smallest sample);
        without (``"sampled"``), the smallest sample and the zero interpolated linearly. [s]
    kind : str
        A key of :data:`KINDS`.
    measure : float
        Its value there (signed): 0 at a located passage. [-]
    passed : bool
        The measure changed sign within the run.
    servo_speed_rad_s, servo_speed_elsewhere_rad_s : float or None
        The largest ``|w2|`` in the event's run and outside every run of its kind. [rad/s]
    where : str
        A ``"dead_centre"`` of a slider-crank behind a differential: which one, as ``hymac
        analyse`` names them (``"bottom (x = 0)"``, ``"top (x = stroke)"``), and the
        event is worded as the slider's dead centre; empty otherwise.
    obtained : str
        ``"exact"``: ``time`` and ``measure`` located on the motion between the samples,
        independent of the sampling to :data:`REFINE_XTOL` of the period; ``"sampled"``:
        the samples' (the warning says so).
    """

    time: float
    kind: str
    measure: float
    passed: bool
    servo_speed_rad_s: float | None = None
    servo_speed_elsewhere_rad_s: float | None = None
    where: str = ""
    obtained: str = "sampled"

    def _speed(self) -> str:
        w, e = self.servo_speed_rad_s, self.servo_speed_elsewhere_rad_s
        if self.kind not in SERVO_KINDS or w is None:
            return ""
        near = f"; near it the servo crank turns at up to {w:.3g} rad/s"
        if e is None or e <= 0.0:
            return near
        if w <= FINITE_SPEED_FACTOR * e:
            return (near + f", within its {e:.3g} rad/s elsewhere in the cycle: the motion "
                    + ("carries it through at a finite speed" if self.passed else
                       "keeps its speed finite"))
        return (near + f", {w / e:.3g} times its {e:.3g} rad/s elsewhere: its speed (and the "
                "torque) rise without bound as the motion comes closer")

    def describe(self, period: float | None = None, start: float = 0.0) -> str:
        """The warning; with the cycle's ``period`` [s] (its samples from ``start``), a time
        that shows as the cycle's end shows as its start, the same instant of the next
        cycle (``t = 0 ms``, not ``t = 600 ms``)."""
        m = abs(self.measure)
        branch = ("; past it the servo crank is on its other branch (its side of coupler 2 "
                  "flips)" if self.passed else "")
        text = KINDS[self.kind].format(deg=math.degrees(math.asin(min(m, 1.0))), pct=100 * m,
                                       speed=self._speed(), branch=branch)
        if m == 0.0:        # a located passage: the configuration itself, not "within 0 deg"
            for a, b in _AT_ZERO:
                text = text.replace(a, b)
        if self.kind == "dead_centre" and self.where:
            # the crank's speed there is the slider-crank's inverse kinematics' (finite, or
            # refused); whether its acceleration is bounded is the dwell findings' to say
            w, e = self.servo_speed_rad_s, self.servo_speed_elsewhere_rad_s
            speed = ("" if w is None else f"; near it the servo crank turns at up to {w:.3g} "
                     "rad/s" + ("" if not e else f" ({e:.3g} rad/s elsewhere in the cycle)"))
            verb = ("the crank passes the slider through" if self.passed else
                    "the slider reaches")
            text = SLIDER_DEAD_CENTRE.format(verb=verb, where=self.where, pct=100 * m,
                                             speed=speed)
            return f"at t = {self._when(period, start)} {text}{self._sampled()}"
        verb = "passes through: " if self.passed else ""
        return f"at t = {self._when(period, start)} {verb}{text}{self._sampled()}"

    def _when(self, period, start) -> str:
        # a located time to 6 digits (0.036 ms before a 600 ms cycle's end is 599.964 ms);
        # one that still shows as the cycle's end shows as its start
        digits = 6 if self.obtained == "exact" else 4
        when = f"{self.time * 1e3:.{digits}g} ms"
        if period and when == f"{(start + period) * 1e3:.{digits}g} ms":
            when = f"{start * 1e3:.4g} ms (the cycle's end)"
        return when

    def _sampled(self) -> str:
        return (" (at the samples: the nearest sample's value, not the motion's closest "
                "approach)" if self.obtained != "exact" and self.measure != 0.0 else "")


#: Tolerance on a located time, as a fraction of the sample step (a root's ``xtol``, the
#: minimum's ``xatol``, as Brent's method's): a passage's measure at the located time is
#: then within ~1e-10 of the measure's change over a step, a near miss's minimum within its
#: curvature times (1e-7 step)^2 (:data:`~hymac.linkage.two_input.batch_search.SETTLED`)
#: -- far below the 4 significant digits a warning prints.
REFINE_XTOL = 1e-10


#: A sampled measure this small is zero (the configuration itself, to round-off: the
#: thesis rig's R-D-R samples in its top dwell read 1.2e-16). [-]
ZERO_MEASURE = 1e-12


def _zero_search(lo, hi, m_lo, m_hi):
    """Search (:func:`.batch_search.interpolated_root`): the zero of the exact measure in
    ``[lo, hi]``, ``None`` if it does not change sign there (the exact measure disagrees
    with the samples')."""
    # a sample on the configuration to round-off is the zero: inside a dwell at it (the
    # differential's slider resting at a dead centre) the measure is zero over an interval
    # and its sign is round-off, so no root between the samples is better than the sample
    if abs(m_lo) <= ZERO_MEASURE or abs(m_hi) <= ZERO_MEASURE:
        return lo if abs(m_lo) <= abs(m_hi) else hi
    return (yield from interpolated_root(lo, hi, REFINE_XTOL * (hi - lo)))


def _min_search(lo, hi):
    """Search (:func:`.batch_search.interpolated_minimum`): ``(time, value, success)`` of
    the smallest ``|measure|`` in ``[lo, hi]``."""
    x, raw, _, ok = yield from interpolated_minimum(lo, hi, REFINE_XTOL * (hi - lo), abs)
    return x, raw, ok


@dataclass
class _Pending:
    """An event whose time and measure a search (``search``: ``(key, generator)`` of
    :func:`.batch_search.run_together`, or None) may still locate on the motion."""

    time: float
    kind: str
    measure: float
    passed: bool
    speed: float | None
    elsewhere: float | None
    obtained: str
    search: tuple | None
    wrap: tuple | None            # (t0, period) of periodic samples
    bracket: tuple = ()           # the search's interval [s]
    scale: float = 1.0            # of the searched function: the measure times it

    def settle(self, found) -> SingularityEvent:
        """The event, with the search's result ``found`` (a near miss: the sample's where
        the search's is not smaller)."""
        tk, mk, how = self.time, self.measure, self.obtained
        if self.search is not None:
            if self.passed:
                if found is not None:
                    tk, mk, how = float(found), 0.0, "exact"
            else:
                x, raw, ok = found
                if ok and math.isfinite(raw) and abs(raw) / self.scale < abs(mk):
                    tk, mk = x, raw / self.scale
                how = "exact"
        if self.wrap is not None:
            t0, span = self.wrap
            tk = t0 + (tk - t0) % span
        return SingularityEvent(tk, self.kind, float(mk), self.passed, self.speed,
                                self.elsewhere, obtained=how)


def _runs(t, measure, margin, kind, periodic=False, w2=None, exact=None, scale=1.0):
    """The events of one kind, as :class:`_Pending` (``exact``: the key of the exact
    measure for the searches, or None: the samples'; ``scale``: of the searched function,
    the measure times it)."""
    low = np.abs(measure) < margin
    n = len(t)
    shift = 0
    speed = None if w2 is None or kind not in SERVO_KINDS else np.abs(np.asarray(w2, float))
    elsewhere = (None if speed is None or low.all() else float(np.max(speed[~low])))
    t0 = float(t[0]) if n else 0.0
    span = float(t[-1] - t[0] + (t[1] - t[0])) if n > 1 else 0.0
    if periodic and low[0] and low[-1] and not low.all():
        # a run through the end of the cycle continues at its start: roll it together
        shift = n - int(np.nonzero(~low)[0][-1]) - 1
        t, measure, low = (np.roll(z, shift) for z in (t, measure, low))
        if speed is not None:
            speed = np.roll(speed, shift)
    out = []
    i = 0
    while i < n:
        if not low[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and low[j + 1]:
            j += 1
        for a, b in _passages(measure, i, j):
            seg = measure[a:b + 1]
            k = a + int(np.argmin(np.abs(seg)))
            change = np.nonzero(np.sign(seg[:-1]) * np.sign(seg[1:]) < 0)[0]
            passed = bool(len(change))
            tk, mk = float(t[k]), float(measure[k])
            search, bracket = None, ()
            if passed:   # the zero, linear between the samples of the sign change
                c = a + int(change[np.argmin(np.abs(a + change - k))])
                f = abs(measure[c]) / (abs(measure[c]) + abs(measure[c + 1]))
                # (rolled: past the cycle's last sample comes its first, one period on)
                dt = t[c + 1] - t[c] if t[c + 1] > t[c] else t0 + span - t[c]
                tk = float(t[c] + f * dt)
                if exact is not None:
                    # (sampled zeros to round-off count as 0: the configuration itself)
                    lo, hi = float(t[c]), float(t[c]) + dt
                    search = (exact, _zero_search(lo, hi, measure[c], measure[c + 1]))
                    bracket = (lo, hi, bool(min(abs(measure[c]), abs(measure[c + 1]))
                                            <= ZERO_MEASURE))
            elif exact is not None and n > 2:
                # the smallest |measure| between the samples beside the smallest one
                # (unrolled times: a neighbour across the cycle's end is one period off)
                lo = float(t[k]) - _step(t, k - 1 if k else n - 1, k, t0, span)
                hi = float(t[k]) + _step(t, k, (k + 1) % n, t0, span)
                if not periodic:
                    lo, hi = max(lo, float(t[0])), min(hi, float(t[-1]))
                bracket = (lo, hi)
                search = (exact, _min_search(lo, hi))
            out.append(_Pending(tk, kind, mk, passed,
                                None if speed is None else float(np.max(speed[a:b + 1])),
                                elsewhere, "sampled", search,
                                (t0, span) if periodic and n > 1 else None, bracket, scale))
        i = j + 1
    return out


def _step(t, i, j, t0, span):
    """The time from sample ``i`` to the next one, ``j`` (rolled samples: past the cycle's
    last comes its first, one period on). [s]"""
    d = float(t[j] - t[i])
    return d if d > 0.0 else d + span


def _passages(measure, i, j):
    """The run ``i .. j`` split into one piece per sign change of ``measure`` (two passages
    within one run are two events), cut where ``|measure|`` is largest between them."""
    seg = measure[i:j + 1]
    cross = np.nonzero(np.sign(seg[:-1]) * np.sign(seg[1:]) < 0)[0]
    cuts = [i]
    for c0, c1 in zip(cross[:-1], cross[1:]):
        cuts.append(i + int(c0) + 1 + int(np.argmax(np.abs(seg[c0 + 1:c1 + 1]))))
    return [(a, b - 1 if b < j + 1 else b) for a, b in zip(cuts, cuts[1:] + [j + 1])]


def _peak_search(t, size, periodic, period, peak):
    """Search (:func:`.batch_search.interpolated_minimum` of ``-|f|``): the largest ``|f|`` over
    the motion, a bounded maximiser over the two sample steps beside the largest sample
    ``size`` (``peak``), no smaller than it."""
    n = len(t)
    k = int(np.argmax(size))
    lo = float(t[k - 1]) if k else (float(t[-1]) - period if periodic else float(t[0]))
    hi = float(t[k + 1]) if k + 1 < n else (float(t[0]) + period if periodic else float(t[-1]))
    _, _, fun, ok = yield from interpolated_minimum(lo, hi, REFINE_XTOL * (hi - lo),
                                             lambda v: -abs(v))
    return max(peak, -fun) if ok and math.isfinite(fun) else peak


def _near(a, b, tol, period):
    d = abs(a - b)
    return min(d, period - d) <= tol if period else d <= tol


def _without(events, others, tol, period):
    return [e for e in events if not any(_near(e.time, o.time, tol, period) for o in others)]


def transmission_angles(linkage, q1, q2) -> dict:
    """The transmission angles a linkage has, by name, over the samples: ``"couplers"``
    (a loop: the angle between the couplers, ``asin |sin(phi2 - phi1)|``, 0 at type II)
    and ``"rod"`` (the press: between the rod and the guide's normal, ``asin(-sin psi)``, 0
    with the rod perpendicular to the guide); none for a linkage without either. [rad]"""
    out = {}
    loop = getattr(linkage, "loop_jacobians", None)
    if loop is not None:
        out["couplers"] = np.arcsin(np.clip(np.abs(loop(q1, q2).direct), 0.0, 1.0))
    rod = getattr(linkage, "rod_transmission", None)
    if rod is not None:
        out["rod"] = np.asarray(rod(q1, q2), float)
    return out


def _where(name, motion, t, time) -> str:
    """``name(q1, q2)`` at the sample nearest ``time`` (a slider-crank's dead centre by
    :meth:`~hymac.linkage.two_input.differential.DifferentialLinkage.dead_centre_name`);
    empty without ``name``."""
    if name is None or not len(t):
        return ""
    k = int(np.argmin(np.abs(t - time)))
    return name(float(motion.q1[k]), float(motion.q2[k])) or ""


def singularity_events(linkage, motion, margin: float = DEFAULT_MARGIN,
                       periodic: bool = False, output: str = "coordinate",
                       angles_at=None) -> list:
    """Events of a :class:`~hymac.linkage.two_input.base.TwoInputMotion` on ``linkage``
    (module docstring), in time order.

    Parameters
    ----------
    linkage : TwoInputLinkage
        A linkage with ``loop_jacobians`` (five-bar, seven-link) also gets the loop's
        kinds, one with ``rod_sine`` (seven-link) ``rod_guide``.
    motion : TwoInputMotion
    margin : float
        Threshold on ``|measure|``, in (0, 1). [-]
    periodic : bool
        The samples are one period (end point excluded): a run through the end continues
        at the start and gives one event.
    output : str
        ``"coordinate"``: the output is ``u`` (the leverages ``du/dq_k`` are its rank);
        ``"point"``: the output point (``dP/dq``'s rank, path mode).
    angles_at : callable or None
        ``angles_at(t) -> (q1, q2)`` of the motion at any times ``t`` [s] (the analysis'
        exact chain, :meth:`~hymac.analysis.two_input_exact.TwoInputChain.angles`): each
        event's time and measure are then located on the motion between the samples
        (:attr:`SingularityEvent.obtained` ``"exact"``), else they are the samples'.  A
        leverage's peak, its measure's scale, is refined the same way (a bounded maximiser
        over the two sample steps beside the largest sample).
    """
    if not 0.0 < margin < 1.0:
        raise InputError("singularity_margin", margin, "must lie in (0, 1)")
    if output not in OUTPUTS:
        raise InputError("output", output, f"must be one of {', '.join(OUTPUTS)}")
    t = np.asarray(motion.t, float)
    step = float(np.max(np.diff(t))) if len(t) > 1 else 0.0
    tol = 1.5 * step
    period = (t[-1] - t[0] + step) if periodic and len(t) > 1 else 0.0
    t0 = float(t[0]) if len(t) else 0.0
    exact = angles_at is not None and len(t) >= 2
    loop = getattr(linkage, "loop_jacobians", None)
    rod = getattr(linkage, "rod_sine", None)
    # the exact measures: (source, attribute or None, scale) of the sources' values at
    # (q1, q2) on the motion, which every round of the searches evaluates together
    sources = {"loop": loop, "rod": rod, "derivatives": linkage.output_derivatives}

    def key(source, attr=None, scale=1.0):
        return (source, attr, scale) if exact else None

    def evaluate(keys, s):
        """The exact measures ``keys[i]`` at the times ``s[i]`` [s], one chain evaluation
        for all (periodic samples: the times wrapped into the cycle)."""
        if period:
            s = t0 + np.mod(s - t0, period)
        q1, q2 = (np.asarray(q, float) for q in angles_at(s))
        out = np.empty(s.shape)
        for src in dict.fromkeys(k[0] for k in keys):
            idx = np.array([i for i, k in enumerate(keys) if k[0] == src])
            res = sources[src](q1[idx], q2[idx])
            values = {}
            for j, i in enumerate(idx):
                _, attr, scale = keys[i]
                if attr not in values:
                    values[attr] = np.broadcast_to(np.asarray(
                        res if attr is None else getattr(res, attr), float), idx.shape)
                out[i] = values[attr][j] / scale
        return out

    def searched(pending, extra=()):
        """The results of the pending events' searches (None where they have none) and of
        the ``extra`` searches, all run together (:func:`.batch_search.run_together`)."""
        searches = [p.search for p in pending if p.search is not None] + list(extra)
        found = iter(run_together(searches, evaluate) if searches else [])
        return [next(found) if p.search is not None else None for p in pending], list(found)

    pending = {}
    if loop is not None:
        j = loop(motion.q1, motion.q2)
        pending["direct"] = _runs(t, j.direct, margin, "direct", periodic,
                                  exact=key("loop", "direct"))
        if not j.point_at_joint and output == "point":
            pending["point_rank"] = _runs(t, j.point_line, margin, "point_rank", periodic,
                                          motion.w2, exact=key("loop", "point_line"))
        if j.point_at_joint:
            pending["inverse_constant"] = _runs(t, j.inverse_constant, margin,
                                                "inverse_constant", periodic,
                                                exact=key("loop", "inverse_constant"))
        pending["inverse_servo"] = _runs(t, j.inverse_servo, margin, "inverse_servo",
                                         periodic, motion.w2, exact=key("loop", "inverse_servo"))
    if rod is not None:
        pending["rod_guide"] = _runs(t, rod(motion.q1, motion.q2), margin, "rod_guide",
                                     periodic, exact=key("rod"))
    slopes, peaks, refine = {}, {}, []
    names = {1: ("constant_leverage", None), 2: ("servo_leverage", motion.w2)}
    if output == "coordinate":
        d = linkage.output_derivatives(motion.q1, motion.q2)
        for k, slope in ((1, d.u1), (2, d.u2)):
            slopes[k] = np.broadcast_to(np.asarray(slope, float), t.shape)
            peaks[k] = float(np.max(np.abs(slopes[k]))) if len(t) else 0.0
            if exact and peaks[k] > 0.0 and np.any(np.abs(slopes[k]) < margin * peaks[k]):
                refine.append(k)                   # (the peak only where it is used)

    def leverage_runs(k):
        # a leverage's measure is du/dq_k over its peak; its searches are of du/dq_k itself
        return _runs(t, slopes[k] / peaks[k], margin, names[k][0], periodic, names[k][1],
                     exact=key("derivatives", f"u{k}"), scale=peaks[k])

    # the leverages' runs depend on their peaks, which are refined on the motion too: their
    # searches (independent of the peak) run together with the loop's, the rod's and the
    # peaks' on the runs of the samples' peaks, and a run the refined peak changes (a
    # sample at the margin) is searched again
    guess = {k: leverage_runs(k) for k in sorted(peaks) if peaks[k] > 0.0}
    first = [p for g in pending.values() for p in g] + [p for g in guess.values() for p in g]
    results, refined = searched(first, [(key("derivatives", f"u{k}"), _peak_search(
        t, np.abs(slopes[k]), periodic, period, peaks[k])) for k in refine])
    peaks.update(zip(refine, refined))
    found = iter(zip(first, results))
    kinds = {name: [p.settle(r) for p, r in (next(found) for _ in g)]
             for name, g in pending.items()}
    type_i = {1: kinds.get("inverse_constant", []), 2: kinds.get("inverse_servo", [])}
    events = (kinds.get("direct", []) + kinds.get("point_rank", []) + type_i[1] + type_i[2]
              + kinds.get("rod_guide", []))
    if output == "coordinate":
        lev = {}
        for k in (1, 2):
            if k not in guess:
                lev[k] = []
                continue
            first_k = [r for _, r in (next(found) for _ in guess[k])]
            final = leverage_runs(k) if k in refine else guess[k]
            if [(p.kind, p.passed, p.bracket) for p in final] != [
                    (p.kind, p.passed, p.bracket) for p in guess[k]]:
                first_k = searched(final)[0]
            lev[k] = _without([p.settle(r) for p, r in zip(final, first_k)], type_i[k], tol,
                              period)
        both = [e for e in lev[2] if any(_near(e.time, c.time, tol, period) for c in lev[1])]
        name = getattr(linkage, "dead_centre_name", None)
        events += [SingularityEvent(e.time, "dead_centre", e.measure, e.passed,
                                    e.servo_speed_rad_s, e.servo_speed_elsewhere_rad_s,
                                    _where(name, motion, t, e.time), e.obtained)
                   for e in both]
        events += _without(lev[1], both, tol, period) + _without(lev[2], both, tol, period)
    return sorted(events, key=lambda e: e.time)


#: The path follower's passage warning (:func:`hymac.linkage.two_input.path.follow_path`)
#: and the servo continuation's (:func:`hymac.linkage.two_input.inverse.solve_servo`).
_FOLLOWER = re.compile(r"the path passes through a singular configuration at t = "
                       r"(?P<t>[-+0-9.eE]+) ms \((?P<kind>[^()]*)\)(?P<rest>.*)", re.S)
#: The follower's note on a type-I passage, which :meth:`SingularityEvent.describe` makes.
_FOLLOWER_BRANCH = "; past it the servo crank is on its other branch (allow_branch_change)"
_CONTINUATION = re.compile(r"the servo passes its dead centre at t = (?P<a>[-+0-9.eE]+) "
                           r"\.\.\. (?P<b>[-+0-9.eE]+) ms (?P<rest>.*)", re.S)


def event_warnings(events, others, periodic: bool = False, t=None) -> list:
    """One warning per event (``describe``), in time order, then the warnings of
    ``others`` that are about no event.  A passage the path follower or the servo
    continuation reported in ``others`` (their own texts, matched by their time within
    1.5 sample steps of the event's -- ``t``, the samples -- or inside the reported
    interval) is not a second warning: its text after the kind is joined to the event's.
    """
    others = list(others)
    t = None if t is None else np.asarray(t, float)
    step = float(np.max(np.diff(t))) if t is not None and len(t) > 1 else 0.0
    period = (t[-1] - t[0] + step) if periodic and step else 0.0
    used = set()
    out = []
    for e in sorted(events, key=lambda e: e.time):
        text = e.describe(period, float(t[0]) if period else 0.0)
        for i, w in enumerate(others):
            if i in used:
                continue
            f, c = _FOLLOWER.fullmatch(w), _CONTINUATION.fullmatch(w)
            if f and _near(e.time, float(f["t"]) * 1e-3, 1.5 * step, period):
                rest = f["rest"].replace(_FOLLOWER_BRANCH, "") if e.passed else f["rest"]
                text += f"; the path follower finds it at t = {f['t']} ms{rest}"
            elif c and e.kind in ("servo_leverage", "dead_centre", "inverse_servo") and (
                    float(c["a"]) * 1e-3 - step <= e.time <= float(c["b"]) * 1e-3 + step):
                text += (f"; the servo's continuation passes it between t = {c['a']} and "
                         f"{c['b']} ms {c['rest']}")
            else:
                continue
            used.add(i)
            break
        out.append(text)
    return out + [w for i, w in enumerate(others) if i not in used]
