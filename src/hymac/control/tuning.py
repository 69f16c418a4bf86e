"""Command motion tuning (thesis 5.5, eq. 5.1) and its robust successor.

The thesis' self-learning law adds the error of the last cycle, sample by sample, to the
command of the next::

    C^T_{k+1,i} = C^T_{k,i} + G (C^N_i - R_{k,i}),       G = 1, 1/2, 1/4 ... (binary shift)  (5.1)

On the rig the peak error fell from ~200 counts to 100 in 5 cycles, 36 at the 10th and 5
after 12-13, then the response began to oscillate from about the 20th cycle; the remedy was
to stop at the best cycle ("tuning is then paused", 5.5.1).  :func:`tune` runs the law with
that automatic pause.

Why it oscillates: with ``Delta_k = C^T_k - C^N`` and a loop response ``R = P C + d`` that
repeats every cycle, ``Delta_{k+1} = (1 - G P) Delta_k + const``.  For a periodic loop the
lifted (cycle-to-cycle) matrix is circulant, so its eigenvalues are the loop's frequency
response at the cycle's harmonics and the learning converges if and only if
``|1 - G P(e^{j w})| < 1`` at every harmonic.  A lagging loop breaks this wherever its phase
lag passes 90 deg -- at high harmonics, where |P| is small, so the growth is slow and shows
only after many cycles (:func:`learning_factor`, :mod:`hymac.control.linearised`).  The
robust law of iterative learning control (FIELD.md)::

    Delta_{k+1} = Q( Delta_k + G e_k(i + m) )

adds a phase lead of ``m`` samples (L = G z^m) and a zero-phase low-pass Q-filter (a
Butterworth magnitude applied forwards and backwards, here exactly, on the cycle's DFT),
so that ``|Q (1 - G z^m P)| < 1`` at all harmonics; :func:`design_robust_law` picks m and
the cut-off from P.  With Q = 1 and m = 0 it is eq. (5.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from hymac._validate import finite, positive
from hymac.errors import InputError

__all__ = ["LearningLaw", "TuningResult", "tune", "learning_factor", "design_robust_law"]


@dataclass(frozen=True)
class LearningLaw:
    """A cycle-to-cycle learning law.

    Parameters
    ----------
    gain : float
        G of eq. (5.1) (thesis: 1, 1/2, 1/4). [-]
    lead : int
        Phase lead m: the error ``m`` samples later is learnt at sample i (0 = eq. 5.1).
    q_cutoff : float or None
        Harmonic order (cycles per cycle) where the zero-phase Q-filter passes half the
        amplitude; None = no filter (Q = 1). [-]
    q_order : int
        Butterworth order of Q (applied twice: the zero-phase magnitude is
        ``1 / (1 + (n / q_cutoff)^(2 q_order))``).
    integer_shift : bool
        Do it as the rig's assembly program: whole counts, G e by an arithmetic right shift
        (G must then be 2^-s and Q None).
    name : str
    """

    gain: float = 0.5
    lead: int = 0
    q_cutoff: float | None = None
    q_order: int = 2
    integer_shift: bool = False
    name: str = "learning"

    def __post_init__(self) -> None:
        g = positive(f"{self.name}.gain", self.gain)
        if g > 2.0:
            raise InputError(f"{self.name}.gain", g, "must be <= 2 (|1 - G| < 1 at low frequency)")
        if isinstance(self.lead, bool) or not isinstance(self.lead, (int, np.integer)) or self.lead < 0:
            raise InputError(f"{self.name}.lead", self.lead, "must be a whole number of samples >= 0")
        if self.q_cutoff is not None:
            positive(f"{self.name}.q_cutoff", self.q_cutoff, "(harmonic order)")
        if isinstance(self.q_order, bool) or not isinstance(self.q_order, int) or self.q_order < 1:
            raise InputError(f"{self.name}.q_order", self.q_order, "must be a whole number >= 1")
        if self.integer_shift:
            s = -math.log2(g)
            if abs(s - round(s)) > 1e-12 or s < 0:
                raise InputError(f"{self.name}.gain", g, "must be 1, 1/2, 1/4 ... for a binary shift")
            if self.q_cutoff is not None or self.lead:
                raise InputError(f"{self.name}.integer_shift", True,
                                 "is the thesis' plain law: no Q-filter and no lead")

    @property
    def plain(self) -> bool:
        """Eq. (5.1) as it stands (no lead, no filter)."""
        return self.lead == 0 and self.q_cutoff is None

    def q_response(self, samples: int) -> np.ndarray:
        """Zero-phase magnitude of Q at the DFT bins 0 .. samples // 2. [-]

        Parameters
        ----------
        samples : int
            Samples per cycle.
        """
        n = np.arange(samples // 2 + 1, dtype=float)
        if self.q_cutoff is None:
            return np.ones(n.size)
        return 1.0 / (1.0 + (n / self.q_cutoff) ** (2 * self.q_order))

    def update(self, delta, error):
        """Next correction ``Q(delta + G shift(error, lead))`` (counts in, counts out).

        Parameters
        ----------
        delta : ndarray
            Correction C^T_k - C^N of this cycle. [counts]
        error : ndarray
            C^N - R_k of this cycle. [counts]
        """
        delta = np.asarray(delta)
        error = np.asarray(error)
        if delta.shape != error.shape or delta.ndim != 1:
            raise InputError("error", error.shape, f"must have the shape of the command {delta.shape}")
        if self.integer_shift:
            s = int(round(-math.log2(self.gain)))
            return delta.astype(np.int64) + np.right_shift(np.rint(error).astype(np.int64), s)
        x = delta + self.gain * np.roll(error.astype(float), -self.lead)
        if self.q_cutoff is None:
            return x
        return np.fft.irfft(np.fft.rfft(x) * self.q_response(x.size), n=x.size)


@dataclass(frozen=True, eq=False)
class TuningResult:
    """Cycle by cycle history of a tuning run.

    Attributes
    ----------
    law : LearningLaw
    nominal : ndarray
        C^N. [counts]
    commands, responses : ndarray, shape (cycles, samples)
        C^T_k used and R_k measured in each cycle. [counts]
    peak_error : ndarray, shape (cycles,)
        max_i |C^N_i - R_{k,i}|. [counts]
    rms_error : ndarray, shape (cycles,)
        [counts]
    paused_at_cycle : int or None
        Best cycle (1-based) whose command was kept when the error stopped falling.
    notes : list of str
        What happened (the pause).
    """

    law: LearningLaw
    nominal: np.ndarray
    commands: np.ndarray
    responses: np.ndarray
    peak_error: np.ndarray
    rms_error: np.ndarray
    paused_at_cycle: int | None
    notes: list = field(default_factory=list)

    @property
    def errors(self) -> np.ndarray:
        """C^N - R_k, shape (cycles, samples). [counts]"""
        return self.nominal[None, :] - self.responses

    def summary(self) -> dict:
        """The ``"tuning"`` block of ``summary.json``."""
        return {"law": {"gain": self.law.gain, "lead": self.law.lead,
                        "q_cutoff": self.law.q_cutoff, "q_order": self.law.q_order,
                        "integer_shift": self.law.integer_shift, "name": self.law.name},
                "peak_error_counts": self.peak_error.tolist(),
                "rms_error_counts": self.rms_error.tolist(),
                "paused_at_cycle": self.paused_at_cycle, "notes": list(self.notes)}


def tune(run_cycle: Callable, nominal, law: LearningLaw, cycles: int = 25, *,
         pause: bool = True, patience: int = 5, tolerance: float = 0.0) -> TuningResult:
    """Run ``cycles`` machine cycles with command tuning (eq. 5.1 or a robust law).

    Parameters
    ----------
    run_cycle : callable
        ``run_cycle(command) -> response``: loads the command table (counts), runs one
        cycle and returns the response sample by sample (counts).
    nominal : array_like
        Nominal command C^N. [counts]
    law : LearningLaw
    cycles : int
        Cycles to run (cycle 1 uses the nominal command).
    pause : bool
        Stop learning when the peak error has not fallen below its best for ``patience``
        cycles, go back to the best cycle's command and keep it (thesis 5.5.1).
    patience : int
        Cycles without improvement before the pause.
    tolerance : float
        Improvement smaller than this does not count. [counts]
    """
    nominal = np.asarray(nominal)
    if nominal.ndim != 1 or nominal.size < 4 or not np.all(np.isfinite(nominal)):
        raise InputError("nominal", nominal.shape, "must be a finite 1-D array of >= 4 points")
    if isinstance(cycles, bool) or not isinstance(cycles, int) or cycles < 1:
        raise InputError("cycles", cycles, "must be a whole number >= 1")
    if isinstance(patience, bool) or not isinstance(patience, int) or patience < 1:
        raise InputError("patience", patience, "must be a whole number >= 1")
    tolerance = finite("tolerance", tolerance)
    if not isinstance(law, LearningLaw):
        raise InputError("law", law, "must be a LearningLaw")
    delta = np.zeros(nominal.size, dtype=np.int64 if law.integer_shift else float)
    commands, responses, peaks, rms = [], [], [], []
    best, best_k, since, paused = math.inf, 0, 0, None
    notes = []
    for k in range(cycles):
        cmd = np.rint(nominal + delta)
        r = np.asarray(run_cycle(cmd), dtype=float)
        if r.shape != nominal.shape or not np.all(np.isfinite(r)):
            raise InputError("run_cycle", r.shape, f"must return {nominal.size} finite responses")
        e = nominal - r
        commands.append(cmd)
        responses.append(r)
        peaks.append(float(np.max(np.abs(e))))
        rms.append(float(np.sqrt(np.mean(e * e))))
        if paused is not None:
            continue
        if peaks[-1] < best - tolerance:
            best, best_k, since = peaks[-1], k, 0
        else:
            since += 1
        if pause and since >= patience:
            paused = best_k + 1
            delta = commands[best_k] - nominal
            notes.append(f"error stopped falling after cycle {paused} (best peak "
                         f"{best:.0f} counts); tuning paused, the command of cycle {paused} kept")
            continue
        delta = law.update(delta, e)
    return TuningResult(law, nominal.astype(float), np.array(commands), np.array(responses),
                        np.array(peaks), np.array(rms), paused, notes)


def learning_factor(response, law: LearningLaw, samples: int) -> np.ndarray:
    """``|Q (1 - G e^{j w m} P(e^{j w}))|`` at the DFT bins w = 2 pi n / samples,
    n = 0 .. samples // 2: the factor by which each harmonic of the command correction grows
    (> 1) or shrinks (< 1) from one cycle to the next.  Learning converges iff all are < 1
    (exactly so for a cycle-periodic linear loop, whose lifted matrix is circulant). [-]

    Parameters
    ----------
    response : array_like of complex, shape (samples // 2 + 1,)
        Loop frequency response P from command points to responses at those bins.
    law : LearningLaw
    samples : int
        Samples per cycle.
    """
    P = np.asarray(response, dtype=complex)
    nb = samples // 2 + 1
    if P.shape != (nb,):
        raise InputError("response", P.shape, f"must have {nb} bins for {samples} samples")
    w = 2.0 * np.pi * np.arange(nb) / samples
    return np.abs(law.q_response(samples) * (1.0 - law.gain * np.exp(1j * w * law.lead) * P))


def design_robust_law(response, samples: int, gain: float = 0.5, margin: float = 0.02,
                      max_lead: int | None = None, q_order: int = 2) -> LearningLaw:
    """Choose the phase lead and the widest Q-filter for which learning converges.

    For each lead m = 0 .. max_lead the highest cut-off (harmonic order) with
    ``max |Q (1 - G z^m P)| <= 1 - margin`` is found; the lead with the highest cut-off wins.

    Parameters
    ----------
    response : array_like of complex
        P at the bins 0 .. samples // 2 (:mod:`hymac.control.linearised`).
    samples : int
    gain : float
        Learning gain G. [-]
    margin : float
        Required contraction margin. [-]
    max_lead : int or None
        Largest lead tried (default samples // 8).
    q_order : int
    """
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 8:
        raise InputError("samples", samples, "must be a whole number >= 8")
    margin = finite("margin", margin)
    if not 0.0 <= margin < 1.0:
        raise InputError("margin", margin, "must lie in [0, 1)")
    max_lead = samples // 8 if max_lead is None else max_lead
    best = None
    cut_grid = np.unique(np.concatenate([np.arange(1.0, 20.0, 0.5),
                                         np.geomspace(20.0, samples / 2.0, 60)]))
    for m_ in range(max_lead + 1):
        ok_cut = None
        for cut in cut_grid:
            law = LearningLaw(gain=gain, lead=m_, q_cutoff=float(cut), q_order=q_order, name="robust")
            if np.max(learning_factor(response, law, samples)) <= 1.0 - margin:
                ok_cut = float(cut)
            else:
                break
        if ok_cut is not None and (best is None or ok_cut > best.q_cutoff):
            best = LearningLaw(gain=gain, lead=m_, q_cutoff=ok_cut, q_order=q_order, name="robust")
    if best is None:
        raise InputError("response", "loop response",
                         f"no lead up to {max_lead} samples and no Q cut-off >= 1 harmonic makes "
                         f"learning with G = {gain:g} converge with margin {margin:g}")
    return best
