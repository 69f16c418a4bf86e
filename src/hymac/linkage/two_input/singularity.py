"""Singular configurations met or approached by a two-input motion, as warnings.

Four measures, each zero at a rank loss (:mod:`.five_bar` derives the first three):

==================  =========================================  ================================
kind                measure                                    meaning at zero
==================  =========================================  ================================
``direct``          ``sin(phi2 - phi1)`` (det of ``A``)        type II: couplers aligned, the
                                                               output is not held; torques
                                                               unbounded, assembly mode may flip
``inverse_constant``  ``sin(phi1 - q1)`` (entry of ``B``)      type I: constant-speed crank in
                                                               line with coupler 1
``inverse_servo``   ``sin(phi2 - q2)``                         type I: servo crank in line with
                                                               coupler 2 (``du/dq2 = 0`` too)
``servo_leverage``  ``du/dq2 / max |du/dq2|``                  the servo's dead centre: it
                                                               cannot move the output
==================  =========================================  ================================

A run of samples with ``|measure| < margin`` gives one event at its smallest value; a sign
change of the measure inside it marks a passage (like a slider-crank dead centre).

Near ``inverse_servo`` and ``servo_leverage`` the servo speed ``w2 = (v - u_1 w1) / u_2``
(:mod:`.inverse`) is a ratio of two small numbers: it is unbounded if only ``u_2`` vanishes,
finite where the motion (or the path) makes the numerator vanish with it -- a motion or path
traced by a smooth servo motion passes at that motion's speed.  Which one holds is read from
the solved motion, not assumed: the event records the largest ``|w2|`` in its run against
the largest outside every run of its kind, and says which.  A servo-side event at the time of
an ``inverse_servo`` event is not repeated as ``servo_leverage`` (type I implies
``du/dq2 = 0``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hymac.errors import InputError

__all__ = ["SingularityEvent", "singularity_events", "DEFAULT_MARGIN", "KINDS"]

#: Default margin: |sin| of 10 degrees, or 17 % of the servo's peak leverage.
DEFAULT_MARGIN = math.sin(math.radians(10.0))

KINDS = {
    "direct": "the couplers come within {deg:.3g} deg of alignment (type-II, direct "
              "singularity: the output is not held, the input torques grow without bound)",
    "inverse_constant": "the constant-speed crank comes within {deg:.3g} deg of line with "
                        "coupler 1 (type-I singularity: the crank cannot move the output)",
    "inverse_servo": "the servo crank comes within {deg:.3g} deg of line with coupler 2 "
                     "(type-I singularity: the servo cannot move the output there{speed})",
    "servo_leverage": "the servo's leverage du/dq2 falls to {pct:.3g} % of its peak (its dead "
                      "centre: the servo cannot move the output there{speed})",
}

#: Kinds at which the servo speed is a ratio of small numbers (module docstring).
SERVO_KINDS = ("inverse_servo", "servo_leverage")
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
        Sample time of the smallest ``|measure|``. [s]
    kind : str
        A key of :data:`KINDS`.
    measure : float
        Its value there (signed). [-]
    passed : bool
        The measure changed sign within the run.
    """

    time: float
    kind: str
    measure: float
    passed: bool
    servo_speed_rad_s: float | None = None
    servo_speed_elsewhere_rad_s: float | None = None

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

    def describe(self) -> str:
        m = abs(self.measure)
        text = KINDS[self.kind].format(deg=math.degrees(math.asin(min(m, 1.0))), pct=100 * m,
                                       speed=self._speed())
        verb = "passes through: " if self.passed else ""
        return f"at t = {self.time * 1e3:.4g} ms {verb}{text}"


def _runs(t, measure, margin, kind, periodic=False, w2=None):
    low = np.abs(measure) < margin
    n = len(t)
    shift = 0
    speed = None if w2 is None or kind not in SERVO_KINDS else np.abs(np.asarray(w2, float))
    elsewhere = (None if speed is None or low.all() else float(np.max(speed[~low])))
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
            passed = bool(np.any(np.sign(seg[:-1]) * np.sign(seg[1:]) < 0))
            out.append(SingularityEvent(float(t[k]), kind, float(measure[k]), passed,
                                        None if speed is None else float(np.max(speed[a:b + 1])),
                                        elsewhere))
        i = j + 1
    return out


def _passages(measure, i, j):
    """The run ``i .. j`` split into one piece per sign change of ``measure`` (two passages
    within one run are two events), cut where ``|measure|`` is largest between them."""
    seg = measure[i:j + 1]
    cross = np.nonzero(np.sign(seg[:-1]) * np.sign(seg[1:]) < 0)[0]
    cuts = [i]
    for c0, c1 in zip(cross[:-1], cross[1:]):
        cuts.append(i + int(c0) + 1 + int(np.argmax(np.abs(seg[c0 + 1:c1 + 1]))))
    return [(a, b - 1 if b < j + 1 else b) for a, b in zip(cuts, cuts[1:] + [j + 1])]


def singularity_events(linkage, motion, margin: float = DEFAULT_MARGIN,
                       periodic: bool = False) -> list:
    """Events of a :class:`~hymac.linkage.two_input.base.TwoInputMotion` on ``linkage``
    (module docstring), in time order.

    Parameters
    ----------
    linkage : TwoInputLinkage
        A linkage with ``loop_jacobians`` (five-bar, seven-link) also gets the type-I/II
        measures; every linkage gets ``servo_leverage``.
    motion : TwoInputMotion
    margin : float
        Threshold on ``|measure|``, in (0, 1). [-]
    periodic : bool
        The samples are one period (end point excluded): a run through the end continues
        at the start and gives one event.
    """
    if not 0.0 < margin < 1.0:
        raise InputError("singularity_margin", margin, "must lie in (0, 1)")
    t = np.asarray(motion.t, float)
    events = []
    loop = getattr(linkage, "loop_jacobians", None)
    if loop is not None:
        j = loop(motion.q1, motion.q2)
        events += _runs(t, j.direct, margin, "direct", periodic)
        events += _runs(t, j.inverse_constant, margin, "inverse_constant", periodic)
        events += _runs(t, j.inverse_servo, margin, "inverse_servo", periodic, motion.w2)
    u2 = np.asarray(linkage.output_derivatives(motion.q1, motion.q2).u2, float)
    peak = float(np.max(np.abs(u2)))
    if peak > 0.0:
        step = float(np.max(np.diff(t))) if len(t) > 1 else 0.0
        type_i = [e.time for e in events if e.kind == "inverse_servo"]
        events += [e for e in _runs(t, u2 / peak, margin, "servo_leverage", periodic, motion.w2)
                   if not any(abs(e.time - ti) <= 1.5 * step for ti in type_i)]
    return sorted(events, key=lambda e: e.time)
