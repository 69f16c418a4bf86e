"""Linearised servo loop: frequency response from command points to recorded responses.

Used to predict whether command tuning (5.5) converges (:func:`~hymac.control.tuning.
learning_factor`).  The servo axis of :mod:`hymac.simulation.model` is linearised about the
cycle's mean linkage inertia with the constant-speed motor free to react (its inertia
dominates its back-emf damping at the loop's frequencies)::

    J_s* = 1 / (M^-1)_22,   M = diag(J_1, J_2) + J_eff k k^T        [kg m^2]
    (L s + R) I = V - Ke w,   J_s* s w = Kt I - b w,   s theta = w

The amplifier adds the analogue tachometer feedback ``V = A v_dac - Kv2 w`` (or the
digital counting derivative, eq. 6.15, ``Kv2 s e^{-s T_p/2}`` on the sampled position);
the digital P action ``Kg2 e`` reaches the armature after the poll's zero-order hold and the
computation delay, approximated by the delay ``tau = T_p / 2 + t_d``.  With the loop gain
``Lg(s)`` the closed loop is ``H = Lg / (1 + Lg + D)`` and a command point held for one
pulse interval T_s and the response read when the point is loaded give::

    P(e^{j w T_s}) = H(j w) (1 - e^{-j w T_s}) / (j w T_s)     (staircase, causal read)

Aliasing and the encoder quantisation are neglected.
"""

from __future__ import annotations

import numpy as np

from hymac._validate import non_negative, positive
from hymac.errors import InputError
from hymac.simulation import model as m

__all__ = ["effective_servo_inertia", "servo_loop_response", "harmonic_response",
           "identify_response"]


def effective_servo_inertia(plant_vector, mean_linkage_inertia: float) -> float:
    """Inertia the servo moves with the constant-speed motor free, ``1 / (M^-1)_22``.
    [kg m^2]

    Parameters
    ----------
    plant_vector : ndarray
        :meth:`PlantParameters.to_vector` (k, J_1, J_2).
    mean_linkage_inertia : float
        Mean J_eff of the linkage over the cycle. [kg m^2]
    """
    p = np.asarray(plant_vector, dtype=float)
    J = positive("mean_linkage_inertia", mean_linkage_inertia, "kg m^2")
    k1, k2 = p[m.K1], p[m.K2]
    m11, m22, m12 = p[m.J1] + J * k1 * k1, p[m.J2] + J * k2 * k2, J * k1 * k2
    return (m11 * m22 - m12 * m12) / m11


def servo_loop_response(frequency, plant_vector, inertia: float, Kg2: float, Kv2: float,
                        poll_interval: float, computation_delay: float = 0.0,
                        velocity: str = "tachometer"):
    """Closed-loop response theta_2 / theta_2c of the digital PD loop at ``frequency`` [Hz]
    (complex, [-]).

    Parameters
    ----------
    frequency : array_like
        [Hz]
    plant_vector : ndarray
        :meth:`PlantParameters.to_vector` (servo R, L, Ke, Kt, viscous b).
    inertia : float
        Servo-side inertia (:func:`effective_servo_inertia`). [kg m^2]
    Kg2, Kv2 : float
        [V/rad], [V s/rad]
    poll_interval : float
        Controller period T_p. [s]
    computation_delay : float
        [s]
    velocity : {"tachometer", "counting"}
    """
    p = np.asarray(plant_vector, dtype=float)
    f = np.asarray(frequency, dtype=float)
    J = positive("inertia", inertia, "kg m^2")
    Tp = positive("poll_interval", poll_interval, "s")
    td = non_negative("computation_delay", computation_delay, "s")
    s = 2j * np.pi * f
    R, L, Ke, Kt, b = p[m.R2], p[m.L2], p[m.KE2], p[m.KT2], p[m.B2]
    delay = np.exp(-s * (0.5 * Tp + td))
    with np.errstate(divide="ignore", invalid="ignore"):
        if velocity == "tachometer":
            g = Kt / (s * ((L * s + R) * (J * s + b) + Kt * (Ke + Kv2)))
            lg = Kg2 * delay * g
            H = lg / (1.0 + lg)
        elif velocity == "counting":
            g = Kt / (s * ((L * s + R) * (J * s + b) + Kt * Ke))
            lg = Kg2 * delay * g
            d = Kv2 * s * np.exp(-0.5 * s * Tp) * delay * g
            H = lg / (1.0 + lg + d)
        else:
            raise InputError("velocity", velocity, "must be 'tachometer' or 'counting'")
    return np.where(f == 0.0, 1.0 + 0j, H)


def harmonic_response(samples: int, sample_time: float, **loop) -> np.ndarray:
    """P at the DFT bins n = 0 .. samples // 2 of a cycle of ``samples`` command points
    ``sample_time`` apart (the staircase and the causal read included; see the module
    docstring).  ``loop`` are the keywords of :func:`servo_loop_response`. [-]

    Parameters
    ----------
    samples : int
        Command points per cycle.
    sample_time : float
        Interval between command points (master pulses). [s]
    **loop
        Keywords of :func:`servo_loop_response` except ``frequency``.
    """
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 4:
        raise InputError("samples", samples, "must be a whole number >= 4")
    Ts = positive("sample_time", sample_time, "s")
    n = np.arange(samples // 2 + 1)
    f = n / (samples * Ts)
    H = servo_loop_response(f, **loop)
    x = 2j * np.pi * f * Ts
    with np.errstate(divide="ignore", invalid="ignore"):
        zoh = np.where(n == 0, 1.0, (1.0 - np.exp(-x)) / np.where(n == 0, 1.0, x))
    return H * zoh


def identify_response(run_cycle, command, harmonics, amplitude: float = 40.0,
                      repeats: int = 3, seed: int = 0) -> np.ndarray:
    """Measure P at some harmonics on a running loop (the check of the linearised model).

    A multisine of the given harmonics (random phases) is added to the command; each repeat
    runs ``[nominal, nominal, perturbed, perturbed]`` cycles and keeps the second of each pair
    (the first lets the change settle); P is the DFT of the mean response change over the DFT
    of the (whole-count) perturbation.

    Parameters
    ----------
    run_cycle : callable
        ``run_cycle(command) -> response`` as for :func:`hymac.control.tuning.tune`. [counts]
    command : array_like
        Nominal command. [counts]
    harmonics : array_like of int
        Harmonics of the cycle excited (between 1 and samples // 2 - 1).
    amplitude : float
        Amplitude of each sine; keep the response well above one count. [counts]
    repeats : int
        Pairs averaged.
    seed : int
        Seed of the random phases.

    Returns
    -------
    ndarray of complex, shape (len(harmonics),)
    """
    c = np.asarray(command, dtype=float)
    n = c.size
    h = np.asarray(harmonics, dtype=int)
    if h.ndim != 1 or h.size == 0 or np.any(h < 1) or np.any(h >= n // 2):
        raise InputError("harmonics", h.tolist(), f"must be whole numbers in [1, {n // 2 - 1}]")
    a = positive("amplitude", amplitude, "counts")
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise InputError("repeats", repeats, "must be a whole number >= 1")
    rng = np.random.default_rng(seed)
    i = np.arange(n)
    delta = np.rint(sum(a * np.cos(2 * np.pi * k * i / n + rng.uniform(0, 2 * np.pi)) for k in h))
    base, pert = [], []
    for _ in range(repeats):
        for target, cmd in ((base, c), (pert, c + delta)):
            run_cycle(cmd)
            target.append(np.asarray(run_cycle(cmd), dtype=float))
    change = np.mean(pert, axis=0) - np.mean(base, axis=0)
    return np.fft.rfft(change)[h] / np.fft.rfft(delta)[h]
