"""Coordination of the constant-speed motor (master) and the servo (thesis section 5.2.2).

The servo's command points are stepped by the pulses of an encoder on the constant-speed
motor, so the number of command samples in one machine cycle is the number of master pulses
in one cycle.  One cycle is one crank turn; with the servo back at its start, the crank
turns only through the casing path, ``theta_3 = (1 - rho) g theta_1`` (eq. 4.5), so the
master turns ``1 / ((1 - rho) g)`` times a cycle::

    rho = 828/1120, g = 1/1.875:   (1 - rho) g = 73/525,   525/73 = 7.1918 master rev/cycle
    40 ppr  ->  40 * 525/73 = 287.67 pulses  ->  288 samples                      (5.2.2)
    sample time 300 ms / 288 = 1.0417 ms (R-R),  600 ms / 288 = 2.083 ms (R-D-R, R-R-D)
    100 samples (3 ms at 300 ms)  ->  100 / 7.1918 = 13.9  ->  14 ppr            (5.2.2)

(the thesis prints 1.041 ms and 2.04 ms; 600/288 is 2.083 ms, see the reference notes).
287.67 is not whole: a 288-point table stepped pulse by pulse runs 1/3 pulse longer than the
cycle, so without a restart the command slips a third of a sample behind the crank every
cycle.  The rig restarts the table on the crank encoder's marker pulse (5.2.3), which bounds
the slip to the last point; :func:`whole_cycle_ppr` gives the encoder sizes that divide the
cycle exactly (multiples of 73 on the thesis rig).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from hymac._validate import positive
from hymac.errors import InputError

__all__ = ["Coordination", "master_revolutions_per_cycle", "coordinate", "ppr_for_samples",
           "samples_for_sample_time", "whole_cycle_ppr"]

_WHOLE_TOL = 1e-6


def _whole(name, v, minimum=1):
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise InputError(name, v, f"must be a whole number >= {minimum}")
    return v


@dataclass(frozen=True)
class Coordination:
    """Command sampling fixed by the master encoder (thesis 5.2.2).

    Attributes
    ----------
    master_ppr : int
        Pulses per revolution of the master (constant-speed motor) encoder. [1/rev]
    master_revolutions : float
        Master revolutions in one machine cycle. [rev]
    pulses_per_cycle : float
        ``master_ppr * master_revolutions``: master pulses in one cycle. [-]
    samples_per_cycle : int
        Command points loaded for one cycle (``pulses_per_cycle`` rounded). [-]
    period : float
        Machine cycle time. [s]
    sample_time : float
        ``period / samples_per_cycle``, as the thesis computes it. [s]
    pulse_interval : float
        Time between master pulses at the design speed, ``period / pulses_per_cycle``. [s]
    drift_per_cycle : float
        ``samples_per_cycle - pulses_per_cycle``: pulses by which a table stepped pulse by
        pulse overruns one cycle (> 0) or falls short (< 0). [pulses]
    whole : bool
        Whether the pulses divide a cycle whole (no drift).
    warnings : tuple of str
    """

    master_ppr: int
    master_revolutions: float
    pulses_per_cycle: float
    samples_per_cycle: int
    period: float
    sample_time: float
    pulse_interval: float
    drift_per_cycle: float
    whole: bool
    warnings: tuple = field(default=())

    def summary(self) -> dict:
        """The ``"coordination"`` block of ``summary.json``."""
        return {"master_ppr": self.master_ppr, "samples_per_cycle": self.samples_per_cycle,
                "sample_time_s": self.sample_time, "pulses_per_cycle": self.pulses_per_cycle,
                "master_revolutions_per_cycle": self.master_revolutions,
                "pulse_interval_s": self.pulse_interval,
                "drift_per_cycle_pulses": self.drift_per_cycle, "whole": self.whole,
                "warnings": list(self.warnings)}


def master_revolutions_per_cycle(basic_ratio: float, belt_ratio: float,
                                 crank_revolutions: float = 1.0) -> float:
    """Master revolutions per machine cycle, ``crank_revolutions / ((1 - rho) g)`` (eq. 4.5
    with the servo back at its start; thesis rig: 525/73 = 7.1918). [rev]

    Parameters
    ----------
    basic_ratio : float
        rho of the differential. [-]
    belt_ratio : float
        g, constant-speed motor to casing. [-]
    crank_revolutions : float
        Crank turns per cycle (1 for the thesis' motions). [rev]
    """
    rho = float(basic_ratio)
    if not (math.isfinite(rho) and 0.0 < rho < 1.0):
        raise InputError("basic_ratio", basic_ratio, "must lie strictly between 0 and 1")
    g = positive("belt_ratio", belt_ratio)
    return positive("crank_revolutions", crank_revolutions, "rev") / ((1.0 - rho) * g)


def coordinate(master_ppr: int, period: float, master_revolutions: float) -> Coordination:
    """Samples per cycle and sample time from the master encoder (thesis 5.2.2).

    Parameters
    ----------
    master_ppr : int
        Master encoder pulses per revolution (thesis: 40). [1/rev]
    period : float
        Machine cycle time. [s]
    master_revolutions : float
        Master revolutions per cycle (:func:`master_revolutions_per_cycle`). [rev]
    """
    ppr = _whole("master_ppr", master_ppr)
    period = positive("period", period, "s")
    revs = positive("master_revolutions", master_revolutions, "rev")
    pulses = ppr * revs
    samples = max(int(round(pulses)), 1)
    drift = samples - pulses
    whole = abs(drift) <= _WHOLE_TOL * max(pulses, 1.0)
    warnings = []
    if not whole:
        side = "overruns" if drift > 0 else "falls short of"
        warnings.append(
            f"{ppr} ppr gives {pulses:.4f} master pulses a cycle, not a whole number: a "
            f"{samples}-point table stepped pulse by pulse {side} the cycle by "
            f"{abs(drift):.3f} pulse, so the command drifts in phase cycle by cycle "
            f"({abs(drift) * period / pulses * 1e3:.3f} ms a cycle) unless it is restarted on "
            "the crank marker pulse; encoders of "
            f"{_ppr_text(revs)} ppr divide the cycle whole")
    return Coordination(ppr, revs, pulses, samples, period, period / samples,
                        period / pulses, drift, whole, tuple(warnings))


def _ppr_text(revs):
    try:
        q = whole_cycle_ppr(revs)
    except InputError:
        return "no practical"
    return f"a multiple of {q}"


def samples_for_sample_time(period: float, sample_time: float) -> int:
    """Command points a cycle needs so that they are at most ``sample_time`` apart
    (thesis 5.2.2: 3 ms over 300 ms -> 100). [-]

    Parameters
    ----------
    period : float
        Cycle time. [s]
    sample_time : float
        Longest interval between command points. [s]
    """
    period = positive("period", period, "s")
    sample_time = positive("sample_time", sample_time, "s")
    return int(math.ceil(period / sample_time - 1e-9))


def ppr_for_samples(samples: int, master_revolutions: float) -> int:
    """Smallest master encoder ppr that gives at least ``samples`` pulses a cycle
    (thesis 5.2.2: 100 samples over 7.19 master revolutions -> 14 ppr). [1/rev]

    Parameters
    ----------
    samples : int
        Command points wanted in a cycle.
    master_revolutions : float
        Master revolutions per cycle. [rev]
    """
    samples = _whole("samples", samples)
    revs = positive("master_revolutions", master_revolutions, "rev")
    return int(math.ceil(samples / revs - 1e-9))


def whole_cycle_ppr(master_revolutions: float, max_ppr: int = 100000) -> int:
    """Smallest ppr for which the master pulses divide one cycle whole (the denominator
    of the master revolutions per cycle as a fraction; 525/73 -> 73). [1/rev]

    Parameters
    ----------
    master_revolutions : float
        Master revolutions per cycle. [rev]
    max_ppr : int
        Largest encoder considered. [1/rev]

    Raises
    ------
    InputError
        When no ppr up to ``max_ppr`` does (an irrational-looking ratio).
    """
    revs = positive("master_revolutions", master_revolutions, "rev")
    frac = Fraction(revs).limit_denominator(max_ppr)
    if abs(float(frac) - revs) > _WHOLE_TOL * revs / max(frac.denominator, 1):
        raise InputError("master_revolutions", revs,
                         f"no encoder of at most {max_ppr} ppr divides the cycle whole")
    return frac.denominator
