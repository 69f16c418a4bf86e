"""``sin`` and ``cos`` of one angle together, for the compiled linkage kernels.

A simulation step calls the linkage kernel four times and the kernel's ``sin``/``cos`` pair
is its largest cost (two libm calls, ~25 ns on the critical path).  :func:`sincos` shares
the work: the angle is split as ``x = k s + d`` with ``s = 2 pi / 256`` and
``|d| <= s / 2 = 0.0123`` rad, and::

    sin x = sin(k s) cos d + cos(k s) sin d,    cos x = cos(k s) cos d - sin(k s) sin d

with ``sin(k s)``, ``cos(k s)`` from a 257-entry table (correctly rounded, computed here in
40-digit decimal arithmetic) and ``sin d``, ``cos d`` from their Taylor series to degree 7
and 6 (the first omitted terms are below 1e-19 relative), applied as corrections to the
table values (``sin(ks) + (sin(ks) (cos d - 1) + cos(ks) sin d)``) so that rounding stays
near half a unit.  The reduction is Cody-Waite in three parts of ``s``, the first two of 24
bits, so ``k s_hi`` and ``k s_mid`` are exact for ``|x| < 1.3e7`` rad (2 million
revolutions).  Accuracy (``tests/linkage/test_sincos.py``, against 50-digit mpmath): within
2 units in the last place there; beyond, an absolute error of the order of the spacing of
floats at ``x`` (the resolution of the angle itself); NaN for ``|x| >= 1e14`` rad (where
that spacing exceeds 0.01 rad) and for a non-finite ``x``.

There is deliberately no call to libm, not even in an untaken branch: its presence alone
made the compiled engine ~50 % slower (measured; presumably the call constrains how the
inlined RK4 stages are compiled).  Speed: a simulated two-cycle run with the lumped kernel
~10 % faster than with the two libm calls (0.55-0.58 ms against 0.59-0.67 ms, timed in
alternating rounds).
"""

from __future__ import annotations

import math
from decimal import Decimal, localcontext

import numba
import numpy as np

__all__ = ["sincos", "TABLE_SIZE"]

#: Table intervals per revolution (a power of two: the index is ``k & (TABLE_SIZE - 1)``).
TABLE_SIZE = 256
_K_MAX = 2.0 ** 52      # |k| up to which k is an exact integer (|x| < 1.1e14 rad)

_PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494")


def _sin_cos_decimal(a: Decimal) -> tuple[float, float]:
    """(sin a, cos a) by Taylor series at 40 digits, correctly rounded to float."""
    s, c = Decimal(0), Decimal(0)
    term, n = Decimal(1), 0               # a^n / n!
    while True:
        if n % 4 == 0:
            c += term
        elif n % 4 == 1:
            s += term
        elif n % 4 == 2:
            c -= term
        else:
            s -= term
        n += 1
        term = term * a / n
        if n > 8 and abs(term) < Decimal("1e-45"):
            return float(s), float(c)


def _tables():
    with localcontext() as ctx:
        ctx.prec = 40
        step = 2 * _PI / TABLE_SIZE
        pairs = [_sin_cos_decimal(step * k) for k in range(TABLE_SIZE + 1)]
        step_hi = float(np.float32(float(step)))
        step_mid = float(np.float32(float(step - Decimal(step_hi))))
        step_lo = float(step - Decimal(step_hi) - Decimal(step_mid))
    sin_t = np.array([p[0] for p in pairs])
    cos_t = np.array([p[1] for p in pairs])
    return sin_t, cos_t, step_hi, step_mid, step_lo, float(TABLE_SIZE / (2 * _PI))


_SIN_T, _COS_T, _STEP_HI, _STEP_MID, _STEP_LO, _INV_STEP = _tables()
_MASK = TABLE_SIZE - 1
_S3, _S5, _S7 = -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0
_C2, _C4, _C6 = -0.5, 1.0 / 24.0, -1.0 / 720.0


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def sincos(x):
    """``(sin x, cos x)`` of an angle ``x`` [rad] (module docstring: method and accuracy).

    Parameters
    ----------
    x : float
        Angle. [rad]

    Returns
    -------
    (float, float)
        ``sin x``, ``cos x`` [-]; NaN for a non-finite ``x``.
    """
    k = math.floor(x * _INV_STEP + 0.5)
    ok = abs(k) < _K_MAX                                # False also for NaN and inf
    d = ((x - k * _STEP_HI) - k * _STEP_MID) - k * _STEP_LO
    if not ok:
        d = math.nan
    i = int(k if ok else 0.0) & _MASK                    # a valid index whatever x is
    z = d * d
    sd = d + d * z * (_S3 + z * (_S5 + z * _S7))      # sin d
    cm = z * (_C2 + z * (_C4 + z * _C6))               # cos d - 1
    s0 = _SIN_T[i]
    c0 = _COS_T[i]
    return s0 + (s0 * cm + c0 * sd), c0 + (c0 * cm - s0 * sd)
