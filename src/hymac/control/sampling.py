"""Sampling rate from the harmonic content of the servo command (thesis section 5.2.1).

The thesis loads the servo command points of chapter 3 into a Fourier program, computes the
amplitude of every harmonic up to the 20th normalised to the first, rebuilds the motion from
them, and reads off

a) the closed-loop bandwidth: the highest harmonic that is still "noticeable" (R-R: the
   10th of a 300 ms cycle, period 30 ms, so the loop must envelop 33.333 Hz), and
b) the sampling interval: Shannon's criterion (sample at least twice the highest frequency
   of interest) raised by the usual factor 5 to 10; at 10 times 33.33 Hz the interval is
   3 ms (and 6 ms for the 600 ms dwell motions).

"Noticeable" is made a number here in one of three ways (:func:`harmonic_order`): the last
harmonic whose normalised amplitude exceeds a threshold (default 1 %), the harmonic whose
partial sum of squared amplitudes first reaches a share of the content, or the fewest
harmonics whose rebuilt motion stays within a tolerance of the command (the thesis compares
the built-up profile with the original).  The mean (0th harmonic) needs no bandwidth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hymac._validate import finite, positive
from hymac.errors import InputError

__all__ = ["HarmonicContent", "SamplingRequirement", "fourier_harmonics", "harmonic_order",
           "required_bandwidth", "shannon_sample_time", "rebuild", "sampling_requirement",
           "periodic_part"]


@dataclass(frozen=True, eq=False)
class HarmonicContent:
    """Fourier series of one period of a command, ``y(t) = mean + sum a_n cos(n w t + phi_n)``.

    Attributes
    ----------
    period : float
        Length of the analysed period. [s]
    mean : float
        0th harmonic (the average), in the unit of the signal.
    amplitude : ndarray, shape (order,)
        a_n for n = 1 .. order, in the unit of the signal (e.g. [rad] or [counts]).
    phase : ndarray, shape (order,)
        phi_n. [rad]
    trend : float
        Increment per period removed before the analysis (a linear ramp); 0 for a periodic
        command, in the unit of the signal.
    """

    period: float
    mean: float
    amplitude: np.ndarray
    phase: np.ndarray
    trend: float = 0.0

    @property
    def order(self) -> int:
        """Highest harmonic analysed."""
        return int(self.amplitude.size)

    @property
    def orders(self) -> np.ndarray:
        """1 .. order."""
        return np.arange(1, self.order + 1)

    @property
    def normalised(self) -> np.ndarray:
        """a_n / a_1, as printed by the thesis' program (5.2.1). [-]"""
        a1 = self.amplitude[0]
        if a1 <= 0.0:
            raise InputError("harmonics.amplitude[1]", float(a1),
                             "the first harmonic is zero: nothing to normalise against")
        return self.amplitude / a1

    @property
    def frequencies(self) -> np.ndarray:
        """n / period. [Hz]"""
        return self.orders / self.period

    def cumulative_share(self) -> np.ndarray:
        """Share of the content (sum of a_n^2) held by harmonics 1..n, n = 1 .. order. [-]"""
        e = np.cumsum(self.amplitude ** 2)
        if e[-1] <= 0.0:
            raise InputError("signal", "constant", "has no harmonic content (it is constant)")
        return e / e[-1]


@dataclass(frozen=True, eq=False)
class SamplingRequirement:
    """Result of :func:`sampling_requirement` (both readings of section 5.2.1).

    Attributes
    ----------
    harmonics : HarmonicContent
    order_needed : int
        Highest harmonic the loop must follow.
    criterion : dict
        The criterion that defined ``order_needed`` (``{"threshold": 0.01}`` ...).
    bandwidth : float
        Closed-loop bandwidth the loop must envelop, ``order_needed / period``. [Hz]
    factor : float
        Multiple of the bandwidth at which the controller samples (Shannon: >= 2; the thesis
        5-10). [-]
    sample_time : float
        ``1 / (factor * bandwidth)``. [s]
    """

    harmonics: HarmonicContent
    order_needed: int
    criterion: dict
    bandwidth: float
    factor: float
    sample_time: float

    def summary(self) -> dict:
        """The ``"sampling"`` block of ``summary.json``."""
        return {"bandwidth_Hz": self.bandwidth, "sample_time_s": self.sample_time,
                "order_needed": self.order_needed, "criterion": dict(self.criterion), "factor": self.factor,
                "period_s": self.harmonics.period,
                "harmonics": self.harmonics.normalised.tolist()}


def fourier_harmonics(signal, period: float, order: int = 20) -> HarmonicContent:
    """Fourier harmonics of one period of a uniformly sampled command (thesis 5.2.1).

    Parameters
    ----------
    signal : array_like, shape (n,)
        Samples ``y(i period / n)``, i = 0 .. n-1 (end point excluded), e.g. the servo
        command theta_2 [rad] or [counts], taken as periodic.  A command whose end does
        not meet its start (a servo that turns on average) should have its ramp removed
        first (:func:`periodic_part`, or ``closed=True`` in :func:`sampling_requirement`).
    period : float
        Cycle time. [s]
    order : int
        Highest harmonic (thesis: 20); at most ``(n - 1) // 2`` so that no harmonic aliases.

    Returns
    -------
    HarmonicContent
    """
    y = np.asarray(signal, dtype=float)
    if y.ndim != 1 or y.size < 4:
        raise InputError("signal", y.shape, "must be a 1-D array of at least 4 samples")
    if not np.all(np.isfinite(y)):
        raise InputError("signal", "non-finite entry", "all samples must be finite")
    period = positive("period", period, "s")
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise InputError("order", order, "must be a whole number >= 1")
    n = y.size
    if order > (n - 1) // 2:
        raise InputError("order", order, f"must be <= {(n - 1) // 2} for {n} samples (aliasing)")
    x = np.fft.rfft(y) / n
    amp = 2.0 * np.abs(x[1:order + 1])
    phase = np.angle(x[1:order + 1])
    return HarmonicContent(period=period, mean=float(x[0].real), amplitude=amp, phase=phase)


def periodic_part(signal_with_end) -> tuple[np.ndarray, float]:
    """Split samples 0..n (end point included) into the periodic part (0..n-1) and the
    increment per period ``y_n - y_0`` (removed as a linear ramp). [unit of the signal]

    Parameters
    ----------
    signal_with_end : array_like
        Samples at i period / n, i = 0 .. n (closing point included).
    """
    y = np.asarray(signal_with_end, dtype=float)
    if y.ndim != 1 or y.size < 5:
        raise InputError("signal", y.shape, "must be a 1-D array of at least 5 samples")
    inc = float(y[-1] - y[0])
    n = y.size - 1
    return y[:-1] - inc * np.arange(n) / n, inc


def harmonic_order(content: HarmonicContent, share: float | None = None,
                   threshold: float | None = None, tolerance: float | None = None,
                   signal=None) -> int:
    """The highest harmonic the loop must follow, by one of three readings of the thesis'
    "noticeable" (give exactly one).

    Parameters
    ----------
    content : HarmonicContent
    share : float or None
        Smallest n whose harmonics 1..n hold this share of the squared content. [-]
    threshold : float or None
        The last harmonic whose normalised amplitude a_n / a_1 exceeds it. [-]
    tolerance : float or None
        Smallest n whose rebuilt motion (:func:`rebuild`) stays within ``tolerance`` of
        ``signal`` everywhere (the thesis compares the built-up profile with the original);
        the analysed order when none does. [unit of the signal]
    signal : array_like or None
        The samples analysed (for ``tolerance``).
    """
    given = [k for k, v in (("share", share), ("threshold", threshold), ("tolerance", tolerance))
             if v is not None]
    if len(given) != 1:
        raise InputError("criterion", given or None, "give exactly one of share, threshold, tolerance")
    if threshold is not None:
        threshold = finite("threshold", threshold)
        if not 0.0 < threshold < 1.0:
            raise InputError("threshold", threshold, "must lie strictly between 0 and 1")
        above = np.nonzero(content.normalised > threshold)[0]
        return int(above[-1] + 1) if above.size else 1
    if tolerance is not None:
        tol = positive("tolerance", tolerance)
        if signal is None:
            raise InputError("signal", None, "is needed with a rebuild tolerance")
        y = np.asarray(signal, dtype=float)
        t = np.arange(y.size) * content.period / y.size
        for n in range(1, content.order + 1):
            if np.max(np.abs(rebuild(content, t, n) - y)) <= tol:
                return n
        return content.order
    share = finite("share", share)
    if not 0.0 < share <= 1.0:
        raise InputError("share", share, "must lie in (0, 1]")
    c = content.cumulative_share()
    return int(np.searchsorted(c, share - 1e-12) + 1)


def required_bandwidth(order: int, period: float) -> float:
    """Closed-loop bandwidth that envelops the ``order``-th harmonic of a ``period`` cycle:
    ``order / period`` (thesis 5.2.1a: 10th harmonic of 300 ms -> 33.333 Hz). [Hz]

    Parameters
    ----------
    order : int
        Highest harmonic to follow.
    period : float
        Cycle time. [s]
    """
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise InputError("order", order, "must be a whole number >= 1")
    return order / positive("period", period, "s")


def shannon_sample_time(bandwidth: float, factor: float = 10.0) -> float:
    """Sampling interval ``1 / (factor * bandwidth)`` (thesis 5.2.1b; Shannon needs
    factor >= 2, the thesis takes 5 to 10: 33.33 Hz at 10 -> 3 ms). [s]

    Parameters
    ----------
    bandwidth : float
        Highest frequency of interest. [Hz]
    factor : float
        Sampling frequency over that frequency. [-]
    """
    bandwidth = positive("bandwidth", bandwidth, "Hz")
    factor = finite("factor", factor)
    if factor < 2.0:
        raise InputError("factor", factor, "must be >= 2 (Shannon's sampling theorem)")
    return 1.0 / (factor * bandwidth)


def rebuild(content: HarmonicContent, t, order: int | None = None):
    """The command rebuilt from its harmonics 1..order (and its mean and ramp) at times
    ``t`` [s] measured from the start of the period (thesis 5.2.1: "the original motion is
    then displayed by using the built-up profile").

    Parameters
    ----------
    content : HarmonicContent
        The analysed series.
    t : array_like
        Times from the start of the period. [s]
    order : int or None
        Highest harmonic used (None: all analysed).
    """
    t = np.asarray(t, dtype=float)
    order = content.order if order is None else order
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 0 <= order <= content.order:
        raise InputError("order", order, f"must be a whole number in [0, {content.order}]")
    w = 2.0 * math.pi / content.period
    n = np.arange(1, order + 1)
    y = content.mean + np.sum(content.amplitude[:order, None]
                              * np.cos(np.outer(n, w * t) + content.phase[:order, None]), axis=0)
    return y + content.trend * t / content.period


def sampling_requirement(signal, period: float, order: int = 20, *, threshold: float | None = 0.01,
                         share: float | None = None, tolerance: float | None = None,
                         factor: float = 10.0, closed: bool = False) -> SamplingRequirement:
    """Bandwidth and sampling interval of a command (the whole of thesis 5.2.1).

    Parameters
    ----------
    signal : array_like
        One period of the command, uniformly sampled (end point excluded unless ``closed``).
    period : float
        Cycle time. [s]
    order : int
        Highest harmonic analysed (thesis: 20).
    threshold, share, tolerance : float or None
        How ``order_needed`` is chosen (:func:`harmonic_order`); ``threshold`` (default 1 %
        of the first harmonic) is ignored when one of the others is given.
    factor : float
        Sampling frequency over the bandwidth (thesis: 10). [-]
    closed : bool
        ``signal`` includes the closing sample at ``t = period`` (its ramp is removed).
    """
    trend = 0.0
    y = np.asarray(signal, dtype=float)
    if closed:
        y, trend = periodic_part(signal)
    c = fourier_harmonics(y, period, order)
    if trend:
        c = HarmonicContent(c.period, c.mean, c.amplitude, c.phase, trend)
    if share is not None or tolerance is not None:
        threshold = None
    n = harmonic_order(c, share=share, threshold=threshold, tolerance=tolerance, signal=y)
    criterion = ({"threshold": threshold} if threshold is not None else
                 {"share": share} if share is not None else {"tolerance": tolerance})
    bw = required_bandwidth(n, c.period)
    return SamplingRequirement(c, n, criterion, bw, float(factor), shannon_sample_time(bw, factor))
