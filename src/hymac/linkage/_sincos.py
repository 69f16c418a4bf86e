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
near half a unit.  The reduction is Cody-Waite in two parts with a fused multiply-add,
``k = rint(x / s)``, ``d = fma(-k, s1, x) - k s2`` with ``s1 = fl(s)`` and ``s2 = fl(s -
s1)``: the fused product ``k s1`` is exact, and the second part's rounding is below a unit
of ``d``.  Accuracy (``tests/linkage/test_sincos.py``, against 50-digit mpmath): within 2
units in the last place for ``|x|`` up to 9e13 rad; NaN for ``|x| >= 1e14`` rad (where the
spacing of floats at ``x`` exceeds 0.01 rad) and for a non-finite ``x``.

The reduction runs under its own floating-point rules (:func:`_reduction`): the kernels
that inline :func:`sincos` are compiled with fast-math reassociation, which folded the
former three-part reduction into one product ``k (s_hi + s_mid + s_lo)`` -- an absolute
error of up to ``|k|`` times half a unit of ``s``: 1.4e-15 at 20 rad (the cranks after
three turns; ~6 units of a result near 1), 7e-13 at 1e4 rad (the test of a fast-math
caller, ``tests/linkage/test_sincos.py``, fails on that form).  The reduction is
emitted as LLVM instructions with a flag of their own (``nsz``), which numba's fast-math
pass leaves alone and which does not permit reassociation, so it is the one written in any
caller; its Python twin performs the same IEEE operations (``round`` is ``rint``'s
round-half-even, the fused one in exact rational arithmetic), bit for bit.

There is deliberately no call to libm, not even in an untaken branch: its presence alone
made the compiled engine ~50 % slower (measured; presumably the call constrains how the
inlined RK4 stages are compiled).  ``k = rint(x / s)`` is one rounding instruction, and the
table's index comes from ``k`` beside ``d`` (an earlier form, ``floor(x / s + 1/2)`` with
the index test on the converted integer, made LLVM convert ``k`` to an integer and back on
the way to ``d``); the polynomials are evaluated in Estrin's form (``z^2`` beside the first
coefficients), two multiplications shorter than Horner's.  Speed: with the radicands of
:mod:`hymac.linkage.two_input.compiled` factored, 4-7 % faster RK4 loops than the former
form (README, Speed).
"""

from __future__ import annotations

import math
from decimal import Decimal, localcontext
from fractions import Fraction

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic, overload

__all__ = ["sincos", "TABLE_SIZE"]

#: Table intervals per revolution (a power of two: the index is ``k & (TABLE_SIZE - 1)``).
TABLE_SIZE = 256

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
        step_1 = float(step)
        step_2 = float(step - Decimal(step_1))
    sin_t = np.array([p[0] for p in pairs])
    cos_t = np.array([p[1] for p in pairs])
    return sin_t, cos_t, step_1, step_2, float(TABLE_SIZE / (2 * _PI))


_SIN_T, _COS_T, _STEP_1, _STEP_2, _INV_STEP = _tables()
_S1_EXACT = Fraction(_STEP_1)
_MASK = TABLE_SIZE - 1
_S3, _S5, _S7 = -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0
_C2, _C4, _C6 = -0.5, 1.0 / 24.0, -1.0 / 720.0


_LIMIT = 1e14           # |x| beyond which the angle is not resolved (module docstring)


def _reduction(x):
    """``(i, d)``: the table index ``i = k mod 256`` and the remainder ``d`` of
    ``x = k s + d`` with ``k = rint(x / s)`` and ``d = fma(-k, s1, x) - k s2`` (``s1 =
    fl(s)``, ``s2 = fl(s - s1)``: the fused product is exact, module docstring), for
    ``|x| < 1e14`` [rad]; ``(0, NaN)`` beyond and for a non-finite ``x``.  In Python: the
    same IEEE operations (the fused one in exact rational arithmetic, rounded once)."""
    if not abs(x) < _LIMIT:
        return 0, math.nan
    k = float(round(x * _INV_STEP))
    return int(k) & _MASK, float(Fraction(x) - Fraction(k) * _S1_EXACT) - k * _STEP_2


@intrinsic
def _reduction_ir(typingctx, x):
    """The compiled :func:`_reduction` (for ``|x| < 1e14``; :func:`sincos` makes ``d`` NaN
    beyond): ``llvm.rint``, ``llvm.fma`` and the product and difference with the flag
    ``nsz`` only, so that the fast-math rewrite of the caller (which flags only the
    operations that have none) cannot reassociate them, and the index by the saturating
    conversion ``llvm.fptosi.sat`` (defined for every ``k``, NaN included: a valid index)."""
    if not isinstance(x, types.Float):
        return None
    sig = types.Tuple((types.int64, types.float64))(types.float64)

    def codegen(context, builder, signature, args):
        dbl, i64 = ir.DoubleType(), ir.IntType(64)
        flags = ("nsz",)
        (v,) = args
        rint = builder.module.declare_intrinsic("llvm.rint", [dbl])
        fma = builder.module.declare_intrinsic("llvm.fma", [dbl],
                                               ir.FunctionType(dbl, [dbl, dbl, dbl]))
        sat = builder.module.declare_intrinsic("llvm.fptosi.sat", [i64, dbl],
                                               ir.FunctionType(i64, [dbl]))
        k = builder.call(rint, [builder.fmul(v, ir.Constant(dbl, _INV_STEP), flags=flags)])
        d1 = builder.call(fma, [builder.fneg(k, flags=flags), ir.Constant(dbl, _STEP_1), v])
        d = builder.fsub(d1, builder.fmul(k, ir.Constant(dbl, _STEP_2), flags=flags),
                         flags=flags)
        i = builder.and_(builder.call(sat, [k]), ir.Constant(i64, _MASK))
        return context.make_tuple(builder, signature.return_type, [i, d])

    return sig, codegen


@overload(_reduction, inline="always")
def _reduction_compiled(x):
    def impl(x):
        return _reduction_ir(x)
    return impl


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
        ``sin x``, ``cos x`` [-]; NaN for a non-finite ``x`` and for ``|x| >= 1e14``.
    """
    i, d = _reduction(x)                                # i: a valid index whatever x is
    if not abs(x) < _LIMIT:                             # also for NaN and inf
        d = math.nan
    z = d * d
    z2 = z * z
    sd = d + (d * z) * ((_S3 + z * _S5) + z2 * _S7)    # sin d
    cm = z * ((_C2 + z * _C4) + z2 * _C6)               # cos d - 1
    s0 = _SIN_T[i]
    c0 = _COS_T[i]
    return s0 + (s0 * cm + c0 * sd), c0 + (c0 * cm - s0 * sd)
