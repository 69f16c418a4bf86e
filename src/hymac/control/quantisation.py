"""The converters of the controller: incremental encoders, the DAC, the ADC and velocity by
position counting (thesis 5.2.3, 5.3, 6.4.2).

* Encoders: 10,000 counts a revolution on the servo and on the crank, a measuring step of
  0.036 deg (5.2.3); read by HCTL-2000-type up/down counters (5.3).  A count is the whole
  number of steps turned from the reference, ``floor(theta R / 2 pi)``.
* DAC: 12 bits (4096 codes) over a jumper-selected range (+-5 V or 10 V, 5.3); the voltage
  asked for is rounded to the nearest code and clipped at the end codes (saturation).
* ADC: 12 bits reading the slider's linear potentiometer (5.2.3, 7.2.2).
* Velocity by position counting, eq. (6.15): ``w_i = 2 pi (n_i - n_{i-1}) / (R t_ct)``,
  whose resolution over the whole speed range is eq. (6.16): ``2 pi / (R t_ct)``.

The numbers in brackets in the docstrings are what the thesis rig gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hymac._validate import finite, positive
from hymac.errors import InputError

__all__ = ["Encoder", "DAC", "ADC", "Potentiometer", "counting_velocity",
           "counting_velocity_resolution"]

TWO_PI = 2.0 * math.pi


def _bits(name, v):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 1 <= v <= 32:
        raise InputError(name, v, "must be a whole number of bits in [1, 32]")
    return int(v)


def _range(owner, low, high):
    low, high = finite(f"{owner}.low", low), finite(f"{owner}.high", high)
    if not high > low:
        raise InputError(f"{owner}.high", high, f"must exceed {owner}.low = {low:g} V")


@dataclass(frozen=True)
class Encoder:
    """Incremental encoder with an up/down counter (thesis 5.2.3, 5.3).

    Parameters
    ----------
    counts_per_rev : int
        Counts a revolution, R (thesis: 10,000 on the servo and the crank). [1/rev]
    name : str
        For messages.
    """

    counts_per_rev: int
    name: str = "encoder"

    def __post_init__(self) -> None:
        if (isinstance(self.counts_per_rev, bool) or not isinstance(self.counts_per_rev, (int, np.integer))
                or self.counts_per_rev < 1):
            raise InputError(f"{self.name}.counts_per_rev", self.counts_per_rev,
                             "must be a whole number >= 1")

    @property
    def resolution(self) -> float:
        """Measuring step ``2 pi / R`` (10,000 counts: 0.036 deg = 6.283e-4 rad). [rad]"""
        return TWO_PI / self.counts_per_rev

    def count(self, angle):
        """Counter reading at shaft angle ``angle`` [rad] from the reference: the whole
        steps turned, ``floor(angle / resolution)`` (int or int array; a 1e-9-count guard
        keeps an exact multiple of the step from flooring one below). [counts]

        Parameters
        ----------
        angle : array_like
            Shaft angle from the reference. [rad]
        """
        a = np.asarray(angle, dtype=float)
        if not np.all(np.isfinite(a)):
            raise InputError(f"{self.name}.angle", "non-finite", "must be finite")
        c = np.floor(a * (self.counts_per_rev / TWO_PI) + 1e-9).astype(np.int64)
        return int(c) if c.ndim == 0 else c

    def to_counts(self, angle):
        """Angle expressed in counts without quantisation, ``angle R / 2 pi``. [counts]

        Parameters
        ----------
        angle : array_like
            Shaft angle. [rad]
        """
        return np.asarray(angle, dtype=float) * (self.counts_per_rev / TWO_PI)

    def to_angle(self, counts):
        """Counts to angle, ``counts 2 pi / R``. [rad]

        Parameters
        ----------
        counts : array_like
            Counter value. [counts]
        """
        return np.asarray(counts, dtype=float) * self.resolution


@dataclass(frozen=True)
class DAC:
    """Digital-to-analogue converter with rounding and saturation (thesis 5.2.3, 5.3).

    Parameters
    ----------
    bits : int
        Resolution (thesis: 12 bits, 4096 codes).
    low, high : float
        Output range (thesis: +-5 V or 10 V by jumpers; default +-10 V). [V]
    name : str
    """

    bits: int = 12
    low: float = -10.0
    high: float = 10.0
    name: str = "dac"

    def __post_init__(self) -> None:
        _bits(f"{self.name}.bits", self.bits)
        _range(self.name, self.low, self.high)

    @property
    def codes(self) -> int:
        """Number of codes, 2**bits. [-]"""
        return 1 << self.bits

    @property
    def lsb(self) -> float:
        """Voltage step of one code, ``(high - low) / (2**bits - 1)``. [V]"""
        return (self.high - self.low) / (self.codes - 1)

    def code(self, voltage):
        """Code for the asked ``voltage`` [V]: nearest code, clipped to [0, 2**bits - 1].

        Parameters
        ----------
        voltage : array_like
            Voltage asked of the converter. [V]
        """
        v = np.asarray(voltage, dtype=float)
        if not np.all(np.isfinite(v)):
            raise InputError(f"{self.name}.voltage", "non-finite", "must be finite")
        c = np.clip(np.rint((v - self.low) / self.lsb), 0, self.codes - 1).astype(np.int64)
        return int(c) if c.ndim == 0 else c

    def voltage(self, code):
        """Output voltage of ``code``. [V]

        Parameters
        ----------
        code : array_like of int
            DAC code, 0 .. 2**bits - 1.
        """
        return self.low + np.asarray(code, dtype=float) * self.lsb

    def convert(self, voltage):
        """Asked voltage to output voltage (quantised and saturated). [V]

        Parameters
        ----------
        voltage : array_like
            Voltage asked. [V]
        """
        return self.voltage(self.code(voltage))

    def saturated(self, voltage):
        """Whether the asked voltage lies beyond the range (more than half a code out).

        Parameters
        ----------
        voltage : array_like
            Voltage asked. [V]
        """
        v = np.asarray(voltage, dtype=float)
        return (v < self.low - 0.5 * self.lsb) | (v > self.high + 0.5 * self.lsb)


@dataclass(frozen=True)
class ADC:
    """Analogue-to-digital converter (thesis 5.2.3: 12 bits for the slider potentiometer).

    Parameters
    ----------
    bits : int
    low, high : float
        Input range (default 0-10 V, inferred: a unipolar potentiometer supply). [V]
    name : str
    """

    bits: int = 12
    low: float = 0.0
    high: float = 10.0
    name: str = "adc"

    def __post_init__(self) -> None:
        _bits(f"{self.name}.bits", self.bits)
        _range(self.name, self.low, self.high)

    @property
    def codes(self) -> int:
        return 1 << self.bits

    @property
    def lsb(self) -> float:
        """Input step of one code, ``(high - low) / 2**bits``. [V]"""
        return (self.high - self.low) / self.codes

    def code(self, voltage):
        """Code of an input voltage [V]: ``floor((v - low) / lsb)`` clipped to the codes.

        Parameters
        ----------
        voltage : array_like
            Input voltage. [V]
        """
        v = np.asarray(voltage, dtype=float)
        if not np.all(np.isfinite(v)):
            raise InputError(f"{self.name}.voltage", "non-finite", "must be finite")
        c = np.clip(np.floor((v - self.low) / self.lsb), 0, self.codes - 1).astype(np.int64)
        return int(c) if c.ndim == 0 else c

    def voltage(self, code):
        """Mid-step voltage of ``code`` (the best estimate of the input). [V]

        Parameters
        ----------
        code : array_like of int
            ADC code.
        """
        return self.low + (np.asarray(code, dtype=float) + 0.5) * self.lsb


@dataclass(frozen=True)
class Potentiometer:
    """Linear potentiometer on the slider: ``v = low + (high - low) x / stroke``.

    Parameters
    ----------
    stroke : float
        Slider travel mapped onto the supply. [m]
    low, high : float
        Output at x = 0 and x = stroke (inferred 0-10 V, the ADC's range). [V]
    """

    stroke: float
    low: float = 0.0
    high: float = 10.0

    def __post_init__(self) -> None:
        positive("potentiometer.stroke", self.stroke, "m")
        _range("potentiometer", self.low, self.high)

    def voltage(self, x):
        """Output at slider displacement ``x`` [m]. [V]

        Parameters
        ----------
        x : array_like
            Slider displacement from the outer dead centre. [m]
        """
        return self.low + (self.high - self.low) * np.asarray(x, dtype=float) / self.stroke

    def displacement(self, v):
        """Slider displacement at output ``v`` [V]. [m]

        Parameters
        ----------
        v : array_like
            Potentiometer output. [V]
        """
        return (np.asarray(v, dtype=float) - self.low) * self.stroke / (self.high - self.low)


def counting_velocity(counts, counts_per_rev: int, cycle_time: float):
    """Velocity by position counting, eq. (6.15): ``2 pi (n_i - n_{i-1}) / (R t_ct)``.

    Parameters
    ----------
    counts : array_like of int, shape (n,)
        Counter readings at successive control cycles. [counts]
    counts_per_rev : int
        Encoder resolution R. [1/rev]
    cycle_time : float
        Control cycle time t_ct. [s]

    Returns
    -------
    ndarray, shape (n - 1,)
        Average velocity over each control cycle. [rad/s]
    """
    n = np.asarray(counts)
    if n.ndim != 1 or n.size < 2:
        raise InputError("counts", n.shape, "must be a 1-D array of at least 2 readings")
    return np.diff(n.astype(float)) * counting_velocity_resolution(counts_per_rev, cycle_time)


def counting_velocity_resolution(counts_per_rev: int, cycle_time: float) -> float:
    """Resolution of velocity by position counting, eq. (6.16): ``2 pi / (R t_ct)``
    (10,000 counts at 0.5 ms: 1.257 rad/s; at 1.041 ms: 0.603 rad/s). [rad/s]

    Parameters
    ----------
    counts_per_rev : int
        Encoder resolution R. [1/rev]
    cycle_time : float
        Control cycle time t_ct. [s]
    """
    Encoder(counts_per_rev, "encoder")
    return TWO_PI / (counts_per_rev * positive("cycle_time", cycle_time, "s"))
