"""The standard normalised cam laws (VDI 2143 / textbook forms): rises from s(0) = 0 to
s(1) = 1 on the normalised time u in [0, 1].

Each law returns s and its derivatives with respect to u; a rise of height H over a time
h has x = x0 + H s, v = H s' / h, a = H s'' / h^2, j = H s''' / h^3. The peak velocity
and acceleration coefficients Cv = max |s'| and Ca = max |s''| are in each docstring.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from types import MappingProxyType

import numpy as np
from numpy.polynomial import polynomial as _P

from hymac.errors import InputError
from hymac.motion._arrays import as_float_array, require

__all__ = [
    "cycloidal",
    "modified_sine",
    "modified_trapezoid",
    "polynomial_345",
    "polynomial_4567",
    "simple_harmonic",
    "CAM_LAWS",
    "cam_law",
]

_TWO_PI = 2.0 * math.pi


def _check_u(u) -> np.ndarray:
    u = as_float_array("u", u)
    require("u", u, (u >= 0.0) & (u <= 1.0), "normalised cam time must lie in [0, 1]")
    return u


def cycloidal(u, snap: bool = False):
    """Cycloidal rise: s = u - sin(2 pi u) / (2 pi); Cv = 2, Ca = 2 pi.

    Parameters
    ----------
    u : array_like
        Normalised time in [0, 1]. [-]
    snap : bool
        Also return s''''.

    Returns
    -------
    tuple of numpy.ndarray
        s, s', s'', s''' (and s'''') with respect to u. [-]
    """
    u = _check_u(u)
    w = _TWO_PI * u
    out = (u - np.sin(w) / _TWO_PI, 1.0 - np.cos(w), _TWO_PI * np.sin(w), _TWO_PI ** 2 * np.cos(w))
    return out + (-(_TWO_PI ** 3) * np.sin(w),) if snap else out


def simple_harmonic(u, snap: bool = False):
    """Simple harmonic rise: s = (1 - cos(pi u)) / 2; Cv = pi/2, Ca = pi^2/2.

    Parameters and returns as :func:`cycloidal`.
    """
    u = _check_u(u)
    w = math.pi * u
    p = math.pi
    out = (0.5 * (1.0 - np.cos(w)), 0.5 * p * np.sin(w), 0.5 * p ** 2 * np.cos(w),
           -0.5 * p ** 3 * np.sin(w))
    return out + (-0.5 * p ** 4 * np.cos(w),) if snap else out


_C345 = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
_C4567 = np.array([0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0])


#: Each polynomial law's coefficients and those of its first four derivatives, by
#: ``id`` of the coefficients (computed once: ``polyder`` costs more than ``polyval`` on
#: the few times a root search evaluates; the same arrays, so the same values).
_DERIVATIVES = {id(c): tuple(_P.polyder(c, k) for k in range(5)) for c in (_C345, _C4567)}


def _polynomial_law(c: np.ndarray, u: np.ndarray, snap: bool):
    d = _DERIVATIVES.get(id(c))
    if d is None:
        d = tuple(_P.polyder(c, k) for k in range(5))
    return tuple(_P.polyval(u, d[k]) for k in range(5 if snap else 4))


def polynomial_345(u, snap: bool = False):
    """3-4-5 polynomial rise: s = 10 u^3 - 15 u^4 + 6 u^5; Cv = 1.875, Ca = 5.7735.

    Parameters and returns as :func:`cycloidal`.
    """
    return _polynomial_law(_C345, _check_u(u), snap)


def polynomial_4567(u, snap: bool = False):
    """4-5-6-7 polynomial rise: s = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7; Cv = 2.1875,
    Ca = 84 sqrt(5) / 25 = 7.5132 (at u = 1/2 -+ sqrt(5)/10); zero jerk at both ends.

    Parameters and returns as :func:`cycloidal`.
    """
    return _polynomial_law(_C4567, _check_u(u), snap)


def _mirrored(first_half: Callable, u: np.ndarray, snap: bool):
    """Evaluate a rise symmetric about (1/2, 1/2) from its first half:
    s(u) = 1 - s(1 - u), so s' is even, s'' odd, s''' even, s'''' odd about u = 1/2."""
    back = u > 0.5
    d = first_half(np.where(back, 1.0 - u, u))
    signs = (-1.0, 1.0, -1.0, 1.0, -1.0)
    out = [np.where(back, sign * di, di) for sign, di in zip(signs, d)]
    out[0] = np.where(back, 1.0 + out[0], out[0])
    return tuple(out[:5] if snap else out[:4])


def _sine_ramp(x, amp):
    """Acceleration amp sin(4 pi x) from rest at x = 0: s, s', s'', s''', s''''."""
    w = 4.0 * math.pi
    return (amp * (x / w - np.sin(w * x) / w ** 2), amp * (1.0 - np.cos(w * x)) / w,
            amp * np.sin(w * x), amp * w * np.cos(w * x), -amp * w * w * np.sin(w * x))


def _cosine_fall(y, amp, w, s0, v0):
    """Acceleration amp cos(w y) for y >= 0 from position s0 and velocity v0."""
    return (s0 + v0 * y + amp * (1.0 - np.cos(w * y)) / w ** 2, v0 + amp * np.sin(w * y) / w,
            amp * np.cos(w * y), -amp * w * np.sin(w * y), -amp * w * w * np.cos(w * y))


_MT_CA = 8.0 * math.pi / (2.0 + math.pi)   # peak acceleration of the modified trapezoid
_MS_CA = 4.0 * math.pi ** 2 / (4.0 + math.pi)   # peak acceleration of the modified sine


def _modified_trapezoid_half(x):
    w = 4.0 * math.pi
    A = _MT_CA
    s1, v1 = A * (1.0 / (8.0 * w) - 1.0 / w ** 2), A / w      # state at x = 1/8
    y = x - 0.125
    const = (s1 + v1 * y + 0.5 * A * y * y, v1 + A * y, np.full_like(x, A), np.zeros_like(x),
             np.zeros_like(x))
    s2, v2 = s1 + 0.25 * v1 + A / 32.0, v1 + 0.25 * A        # state at x = 3/8
    fall = _cosine_fall(x - 0.375, A, w, s2, v2)
    ramp = _sine_ramp(x, A)
    return tuple(np.where(x < 0.125, r, np.where(x < 0.375, c, f))
                 for r, c, f in zip(ramp, const, fall))


def modified_trapezoid(u, snap: bool = False):
    """Modified trapezoid rise (VDI 2143): sine ramps over the eighths 0-1/8, 3/8-5/8 and
    7/8-1 joined by constant acceleration; Cv = 2, Ca = 8 pi / (2 + pi) = 4.888,
    Cj = 4 pi Ca = 61.43.

    Parameters and returns as :func:`cycloidal`.
    """
    return _mirrored(_modified_trapezoid_half, _check_u(u), snap)


def _modified_sine_half(x):
    A = _MS_CA
    w = 4.0 * math.pi
    s1, v1 = A * (1.0 / (8.0 * w) - 1.0 / w ** 2), A / w      # state at x = 1/8
    ramp = _sine_ramp(x, A)
    fall = _cosine_fall(x - 0.125, A, w / 3.0, s1, v1)
    return tuple(np.where(x < 0.125, r, f) for r, f in zip(ramp, fall))


def modified_sine(u, snap: bool = False):
    """Modified sine rise (VDI 2143): a short sine (period 1/2) over 0-1/8 and 7/8-1
    joined by a long sine (period 3/2); Cv = 4 pi / (4 + pi) = 1.760,
    Ca = 4 pi^2 / (4 + pi) = 5.528, Cj = 4 pi Ca = 69.47.

    Parameters and returns as :func:`cycloidal`.
    """
    return _mirrored(_modified_sine_half, _check_u(u), snap)


#: The cam laws by name, for :class:`hymac.motion.segments.CamSegment`.
CAM_LAWS: Mapping[str, Callable] = MappingProxyType({
    "cycloidal": cycloidal,
    "modified_sine": modified_sine,
    "modified_trapezoid": modified_trapezoid,
    "polynomial_345": polynomial_345,
    "polynomial_4567": polynomial_4567,
    "simple_harmonic": simple_harmonic,
})


def cam_law(name: str, field: str = "law") -> Callable:
    """The cam law called ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`CAM_LAWS`, e.g. ``"modified_sine"``.
    field : str
        Field name in the error message, e.g. ``"segments[2].law"``.

    Returns
    -------
    callable
        ``law(u, snap=False)``, returning s and its derivatives on u in [0, 1].

    Raises
    ------
    InputError
        ``name`` is not a known law; the message lists the valid names.
    """
    try:
        return CAM_LAWS[name]
    except (KeyError, TypeError):
        raise InputError(field, name, "must be one of " + ", ".join(map(repr, CAM_LAWS))) from None
