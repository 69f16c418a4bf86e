"""Motion laws: polynomials through boundary conditions (thesis ch. 2) and the standard
normalised cam laws.

Polynomials are written in the *local* time ``tau = t - t1`` of their segment, which is
the form of the thesis' eq. (2.12)-(2.13)::

    x(tau) = c0 + c1 tau + c2 tau^2 + ... + cn tau^n          0 <= tau <= h

Cam laws are normalised rises on ``u = tau / h`` in [0, 1] from s(0) = 0 to s(1) = 1,
returning s and its derivatives with respect to u; a rise of height H over a time h has
x = x0 + H s, v = H s' / h, a = H s'' / h^2, j = H s''' / h^3.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType

import numpy as np

from hymac._validate import finite, positive
from hymac.errors import InputError
from hymac.motion._arrays import as_float_array, require

__all__ = [
    "quintic_coefficients",
    "polynomial_coefficients",
    "polynomial_derivatives",
    "horner_derivatives",
    "checked_finite",
    "cycloidal",
    "modified_sine",
    "modified_trapezoid",
    "polynomial_345",
    "polynomial_4567",
    "simple_harmonic",
    "CAM_LAWS",
    "cam_law",
]

#: Highest derivative order a constraint of :func:`polynomial_coefficients` may set
#: (0 position, 1 velocity, 2 acceleration, 3 jerk, 4 snap).
MAX_CONSTRAINT_ORDER = 4

# ---------------------------------------------------------------------------------------
# Polynomials


def quintic_coefficients(x1, v1, a1, x2, v2, a2, h, name: str = "quintic"):
    """Coefficients of the quintic through two sets of end conditions, eq. (2.13).

    Parameters
    ----------
    x1, v1, a1 : array_like
        Position [m], velocity [m/s] and acceleration [m/s^2] at the start (tau = 0).
    x2, v2, a2 : array_like
        The same at the end (tau = h).
    h : array_like
        Segment duration, > 0. [s]
    name : str
        Prefix of the field names in error messages.

    Returns
    -------
    numpy.ndarray
        Shape ``broadcast(x1, ..., h).shape + (6,)``: c0..c5 of
        ``x(tau) = sum c_i tau^i`` in local time ``tau = t - t1``. [m/s^i]

    Notes
    -----
    The closed-form inverse of the matrix of eq. (2.12) (whose first row is
    [1 0 0 0 0 0], see the reference notes)::

        c0 = x1,  c1 = v1,  c2 = a1 / 2
        c3 = [20 (x2 - x1) - (12 v1 + 8 v2) h + (a2 - 3 a1) h^2] / (2 h^3)
        c4 = [30 (x1 - x2) + (16 v1 + 14 v2) h + (3 a1 - 2 a2) h^2] / (2 h^4)
        c5 = [12 (x2 - x1) - 6 (v1 + v2) h + (a2 - a1) h^2] / (2 h^5)

    Only elementwise arithmetic is used, so the result for one design is bit-for-bit the
    same whether it is computed alone or inside a batch.

    References
    ----------
    Thesis, section 2.2.2, eq. (2.9)-(2.13).
    """
    labels = ("x1", "v1", "a1", "x2", "v2", "a2", "h")
    arrays = [as_float_array(f"{name}.{label}", a)
              for label, a in zip(labels, (x1, v1, a1, x2, v2, a2, h))]
    try:
        arrays = np.broadcast_arrays(*arrays)
    except ValueError:
        raise InputError(name, tuple(a.shape for a in arrays),
                         "the shapes of x1, v1, a1, x2, v2, a2 and h must broadcast together") from None
    for label, arr in zip(labels, arrays):
        require(f"{name}.{label}", arr, np.isfinite(arr), "must be finite")
    x1, v1, a1, x2, v2, a2, h = arrays
    require(f"{name}.h", h, h > 0.0, "segment duration must be > 0 s")
    dx = x2 - x1
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        h2 = h * h
        h3 = h2 * h
        c = np.empty(h.shape + (6,))
        c[..., 0] = x1
        c[..., 1] = v1
        c[..., 2] = 0.5 * a1
        c[..., 3] = (20.0 * dx - (12.0 * v1 + 8.0 * v2) * h + (a2 - 3.0 * a1) * h2) / (2.0 * h3)
        c[..., 4] = (-30.0 * dx + (16.0 * v1 + 14.0 * v2) * h + (3.0 * a1 - 2.0 * a2) * h2) / (2.0 * h3 * h)
        c[..., 5] = (12.0 * dx - 6.0 * (v1 + v2) * h + (a2 - a1) * h2) / (2.0 * h3 * h2)
    require(f"{name}.h", h, np.isfinite(c).all(axis=-1),
            "segment too short for its end conditions: the coefficients overflow")
    return c


def polynomial_coefficients(constraints: Sequence[tuple[float, int, float]], h: float,
                            name: str = "constraints") -> np.ndarray:
    """The polynomial through any set of end conditions and via points, eq. (2.9)-(2.11).

    Parameters
    ----------
    constraints : sequence of (tau, order, value)
        Each fixes the ``order``-th derivative (0 position [m], 1 velocity [m/s],
        2 acceleration [m/s^2], 3 jerk [m/s^3], 4 snap [m/s^4]) at local time ``tau``
        in [0, h] [s] to ``value``.
    h : float
        Segment duration, > 0. [s]
    name : str
        Prefix of the field names in error messages.

    Returns
    -------
    numpy.ndarray
        Shape ``(len(constraints),)``: c0..cn in local time, degree n = number of
        constraints - 1 (section 2.2.1). [m/s^i]

    Raises
    ------
    InputError
        A malformed constraint, a repeated (tau, order) pair, or a set that does not
        determine the polynomial (a singular or numerically ill-posed matrix A).

    Notes
    -----
    Builds X = A C (eq. 2.10) row by row from eq. (2.2) and solves it with
    :func:`numpy.linalg.solve` (eq. 2.11). The system is solved in normalised time
    tau / h, which keeps A well conditioned for any h, and the result is scaled back.
    """
    h = positive(f"{name}.h", h, "s")
    try:
        rows = [tuple(c) for c in constraints]
    except TypeError:
        raise InputError(name, constraints, "must be a sequence of (tau, order, value)") from None
    if not rows:
        raise InputError(name, constraints, "needs at least one constraint")
    taus, orders, values, seen = [], [], [], {}
    for k, row in enumerate(rows):
        if len(row) != 3:
            raise InputError(f"{name}[{k}]", row, "must be (tau [s], order, value)")
        tau = finite(f"{name}[{k}][0]", row[0])
        if not 0.0 <= tau <= h:
            raise InputError(f"{name}[{k}][0]", tau, f"tau must lie in the segment [0, {h:g}] s")
        order = row[1]
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) \
                or not 0 <= order <= MAX_CONSTRAINT_ORDER:
            raise InputError(f"{name}[{k}][1]", order,
                             f"order must be an integer 0..{MAX_CONSTRAINT_ORDER} "
                             "(position, velocity, acceleration, jerk, snap)")
        value = finite(f"{name}[{k}][2]", row[2])
        key = (tau, int(order))
        if key in seen:
            raise InputError(f"{name}[{k}]", row,
                             f"repeats the order-{order} condition at tau = {tau:g} s "
                             f"of {name}[{seen[key]}]")
        seen[key] = k
        taus.append(tau / h)
        orders.append(int(order))
        values.append(value)
    n = len(rows)
    a = np.zeros((n, n))
    for k, (s, order) in enumerate(zip(taus, orders)):
        for i in range(order, n):
            a[k, i] = _falling(i, order) * s ** (i - order)
    # A set of constraints whose matrix is (numerically) singular does not fix a unique
    # polynomial; an exact zero pivot and a merely tiny one are the same mistake.
    if np.linalg.cond(a) > 1e12:
        raise InputError(name, rows, f"do not determine a unique polynomial of degree {n - 1} "
                                     "(the matrix of eq. (2.9) is singular)")
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        # values in normalised time: d^k x / d(tau/h)^k = h^k d^k x / d tau^k
        b = np.asarray(values) * np.power(h, np.asarray(orders, dtype=float))
        c = np.linalg.solve(a, b) / np.power(h, np.arange(n, dtype=float))
    if not np.isfinite(c).all():
        raise InputError(f"{name}.h", h, "segment too short or too long for its constraints: "
                                         "the coefficients overflow")
    return c


def polynomial_derivatives(coeffs, tau, snap: bool = False):
    """Position and derivatives of a polynomial in local time, by Horner's rule, eq. (2.2).

    Parameters
    ----------
    coeffs : array_like
        Shape ``(..., n + 1)``: c0..cn, lowest power first. [m/s^i]
    tau : array_like
        Local times, broadcastable against ``coeffs[..., 0]``. [s]
    snap : bool
        Also return the fourth derivative.

    Returns
    -------
    tuple of numpy.ndarray
        ``(x, v, a, j)`` or ``(x, v, a, j, snap)``: [m], [m/s], [m/s^2], [m/s^3], [m/s^4].
    """
    c = as_float_array("coeffs", coeffs)
    if c.ndim == 0 or c.shape[-1] == 0:
        raise InputError("coeffs", coeffs, "must have at least one coefficient on its last axis")
    tau = as_float_array("tau", tau, "real numbers [s]")
    require("tau", tau, np.isfinite(tau), "must be finite")
    try:
        np.broadcast_shapes(tau.shape, c.shape[:-1])
    except ValueError:
        raise InputError("tau", tau.shape, f"must broadcast against coeffs[..., 0] of shape "
                                           f"{c.shape[:-1]}") from None
    return checked_finite("tau", tau, horner_derivatives([c[..., i] for i in range(c.shape[-1])],
                                                         tau, 5 if snap else 4))


def checked_finite(field: str, tau: np.ndarray, values: tuple) -> tuple:
    """``values``, or an InputError naming the first time at which one overflowed."""
    bad = np.zeros(np.shape(values[0]), dtype=bool)
    for d in values:
        bad |= ~np.isfinite(d)
    if bad.any():
        tau_b = np.broadcast_to(tau, bad.shape)
        require(field, tau_b, ~bad, "the polynomial overflows at this time")
    return values


def horner_derivatives(coeffs: Sequence, tau: np.ndarray, count: int) -> tuple:
    """The first ``count`` derivatives (order 0 first) of ``sum coeffs[i] tau^i``.

    ``coeffs`` is a list of arrays (or scalars) broadcastable against ``tau``; the same
    arithmetic is done, in the same order, whatever their shapes, so batch and single
    evaluations agree bit for bit. Derivative k uses the coefficients
    ``coeffs[i] * i!/(i-k)!`` of eq. (2.2). Works in place on the outputs (and one
    scratch array) so that large batches allocate little.
    """
    n = len(coeffs)
    shape = np.broadcast_shapes(np.shape(tau), *(np.shape(c) for c in coeffs))
    scratch = np.empty(shape) if any(np.ndim(c) for c in coeffs) else None
    out = []
    # overflow (far outside a segment) gives inf, which the public callers report
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(count):
            r = np.zeros(shape)
            if k < n:
                _add_scaled(r, coeffs[n - 1], _falling(n - 1, k), scratch)
                for i in range(n - 2, k - 1, -1):
                    r *= tau
                    _add_scaled(r, coeffs[i], _falling(i, k), scratch)
            out.append(r)
    return tuple(out)


def _add_scaled(r: np.ndarray, c, f: int, scratch) -> None:
    """r += c * f in place (r starts at 0 for the leading term, which adds exactly)."""
    if f == 1:
        r += c
    elif np.ndim(c) == 0:
        r += c * float(f)
    else:
        np.multiply(c, float(f), out=scratch)
        r += scratch


def _falling(i: int, k: int) -> int:
    """i! / (i - k)!, the factor of eq. (2.2)."""
    return math.perm(i, k)


# ---------------------------------------------------------------------------------------
# Normalised cam laws (rise 0 -> 1 on u in [0, 1]); derivatives are with respect to u.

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


def polynomial_345(u, snap: bool = False):
    """3-4-5 polynomial rise: s = 10 u^3 - 15 u^4 + 6 u^5; Cv = 1.875, Ca = 5.7735.

    Parameters and returns as :func:`cycloidal`.
    """
    u = _check_u(u)
    return horner_derivatives(list(_C345), u, 5 if snap else 4)


def polynomial_4567(u, snap: bool = False):
    """4-5-6-7 polynomial rise: s = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7; Cv = 2.1875,
    Ca = 84 sqrt(5) / 25 = 7.5132 (at u = 1/2 -+ sqrt(5)/10); zero jerk at both ends.

    Parameters and returns as :func:`cycloidal`.
    """
    u = _check_u(u)
    return horner_derivatives(list(_C4567), u, 5 if snap else 4)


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
