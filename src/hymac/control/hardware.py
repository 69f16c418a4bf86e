"""The controller hardware of chapter 5 as one frozen parameter set: encoders, master ppr,
DAC, ADC and slider potentiometer, the CCUL polling rate, computation delay, amplifier, the
source of the derivative action, and the marker options (thesis 5.2.3-5.4)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from hymac._validate import finite, non_negative, positive
from hymac.control import _loop_kernel as K
from hymac.control.quantisation import ADC, DAC, Encoder, Potentiometer
from hymac.errors import InputError

__all__ = ["ControllerHardware", "VELOCITY_SOURCES"]

VELOCITY_SOURCES = ("tachometer", "counting")


@dataclass(frozen=True)
class ControllerHardware:
    """The controller of chapter 5 as parameters.

    Parameters
    ----------
    servo_encoder, crank_encoder : Encoder
        10,000 counts/rev each (5.2.3).
    master_ppr : int
        Master encoder pulses a revolution (40, 5.2.2). [1/rev]
    dac : DAC
        12 bits, +-10 V (5.3).
    adc : ADC
        12 bits (5.3), reading ``potentiometer``.
    potentiometer : Potentiometer or None
        Slider potentiometer (None: no slider reading).
    poll_rate : float
        CCUL polling rate (2 kHz, 5.3). [Hz]
    computation_delay : float
        Time from reading the counters to the DAC write, < 1 / poll_rate. [s]
    amplifier_gain : float
        Armature volts per DAC volt (not in the thesis; inferred 10 V/V, which puts the
        servo's rated back-emf of 76 V inside the DAC's range). [V/V]
    amplifier_limit : float
        Largest armature voltage the amplifier gives (inferred 100 V). [V]
    velocity : {"tachometer", "counting"}
        Source of the derivative action on the servo speed (see the module docstring).
    feedforward : bool
        Add ``Kv2 w_c`` (the command-speed part of eq. 4.14) to the asked voltage.
    substeps : int
        RK4 steps per poll interval (the servo's L/R = 0.22 ms needs h <~ 0.1 ms).
    marker_angle : float
        Crank angle of the crank encoder's marker (index) pulse, which starts a cycle
        (thesis: 0, the slider's datum). [rad]
    interpolate : bool
        Between master pulses move the command linearly towards the next point over the
        last measured pulse interval, as drives' electronic cams do (the rig held each point:
        False). [-]
    restart_on_marker : bool
        Restart the table at every marker (the rig, 5.2.3).  False: only the first marker
        starts it and the table then runs pulse by pulse, wrapping after its last point, so a
        cycle that is not a whole number of pulses drifts in phase (5.2.2).
    """

    servo_encoder: Encoder = Encoder(10000, "servo_encoder")
    crank_encoder: Encoder = Encoder(10000, "crank_encoder")
    master_ppr: int = 40
    dac: DAC = DAC()
    adc: ADC = ADC()
    potentiometer: Potentiometer | None = None
    poll_rate: float = 2000.0
    computation_delay: float = 0.0
    amplifier_gain: float = 10.0
    amplifier_limit: float = 100.0
    velocity: str = "tachometer"
    feedforward: bool = True
    substeps: int = 5
    marker_angle: float = 0.0
    restart_on_marker: bool = True
    interpolate: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.master_ppr, bool) or not isinstance(self.master_ppr, int) or self.master_ppr < 1:
            raise InputError("hardware.master_ppr", self.master_ppr, "must be a whole number >= 1")
        positive("hardware.poll_rate", self.poll_rate, "Hz")
        d = non_negative("hardware.computation_delay", self.computation_delay, "s")
        if d >= 1.0 / self.poll_rate:
            raise InputError("hardware.computation_delay", d,
                             f"must be shorter than the poll interval {1e3 / self.poll_rate:g} ms")
        positive("hardware.amplifier_gain", self.amplifier_gain, "V/V")
        positive("hardware.amplifier_limit", self.amplifier_limit, "V")
        if self.velocity not in VELOCITY_SOURCES:
            raise InputError("hardware.velocity", self.velocity, f"must be one of {', '.join(VELOCITY_SOURCES)}")
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1:
            raise InputError("hardware.substeps", self.substeps, "must be a whole number >= 1")
        finite("hardware.marker_angle", self.marker_angle)

    @property
    def marker_count(self) -> int:
        """Crank counter value of the marker pulse (in its first revolution). [counts]"""
        return self.crank_encoder.count(self.marker_angle % (2.0 * math.pi))

    @property
    def poll_interval(self) -> float:
        """1 / poll_rate (0.5 ms). [s]"""
        return 1.0 / self.poll_rate

    @classmethod
    def from_rig(cls, rig, **overrides) -> "ControllerHardware":
        """The hardware of ``rig.controller`` (counts, ppr, bits, polling rate) with the
        slider potentiometer over the stroke; keywords override any field.

        Parameters
        ----------
        rig : Rig
            From :func:`hymac.config.load_rig`.
        **overrides
            Any field of :class:`ControllerHardware`.
        """
        c = rig.controller
        hw = cls(servo_encoder=Encoder(c.servo_encoder_counts_per_rev, "servo_encoder"),
                 crank_encoder=Encoder(c.crank_encoder_counts_per_rev, "crank_encoder"),
                 master_ppr=c.master_encoder_pulses_per_rev, dac=DAC(c.dac_bits),
                 adc=ADC(c.adc_bits), potentiometer=Potentiometer(rig.linkage.stroke),
                 poll_rate=float(c.latch_poll_rate_hz))
        return replace(hw, **overrides)

    def vector(self, Kg2: float, Kv2: float, advance: str, cyclic: bool) -> np.ndarray:
        """Parameter row of the compiled loop (layout ``_loop_kernel.P_*``).

        Parameters
        ----------
        Kg2, Kv2 : float
            PD gains. [V/rad], [V s/rad]
        advance : {"master", "clock"}
            How the table is stepped.
        cyclic : bool
            Clock mode: restart the table after its last point.
        """
        p = np.zeros(K.N_PRM)
        p[K.P_TPOLL], p[K.P_DELAY], p[K.P_NSUB] = self.poll_interval, self.computation_delay, self.substeps
        p[K.P_R2], p[K.P_R3] = self.servo_encoder.counts_per_rev, self.crank_encoder.counts_per_rev
        p[K.P_PPR] = self.master_ppr
        p[K.P_DLO], p[K.P_DHI], p[K.P_DCODES] = self.dac.low, self.dac.high, self.dac.codes
        p[K.P_AMP], p[K.P_VLIM] = self.amplifier_gain, self.amplifier_limit
        p[K.P_KG2], p[K.P_KV2] = Kg2, Kv2
        p[K.P_TACH] = float(self.velocity == "tachometer")
        p[K.P_FF] = float(self.feedforward)
        p[K.P_CLOCK] = float(advance == "clock")
        p[K.P_CYCLIC] = float(cyclic)
        p[K.P_MARKER] = self.marker_count
        p[K.P_RESTART] = float(self.restart_on_marker)
        p[K.P_INTERP] = float(self.interpolate)
        return p
