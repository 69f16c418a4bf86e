"""The thesis' numerical route to the crank speed and acceleration (section 3.2.1, figures
3.2-3.4): difference formulas applied to the crank angle at the sample step.

    forward     th'  = (th[i+1] - th[i]) / h                 th'' = (th[i+2] - 2 th[i+1] + th[i]) / h^2
    backward    th'  = (th[i] - th[i-1]) / h                 th'' = (th[i] - 2 th[i-1] + th[i-2]) / h^2
    central     th'  = (th[i+1] - th[i-1]) / (2 h)           th'' = (th[i+1] - 2 th[i] + th[i-1]) / h^2
    five-point  th'  = (-th[i+2] + 8 th[i+1] - 8 th[i-1] + th[i-2]) / (12 h)
                th'' = (-th[i+2] + 16 th[i+1] - 30 th[i] + 16 th[i-1] - th[i-2]) / (12 h^2)
"""

from __future__ import annotations

import numpy as np

from hymac.errors import InputError

__all__ = ["finite_difference_rates", "FD_METHODS"]

FD_METHODS = ("forward", "backward", "central", "five-point")


def finite_difference_rates(t, theta, method, periodic=False):
    """``th_dot`` [rad/s] and ``th_ddot`` [rad/s^2] by the named difference formula.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Uniformly spaced times, ``n >= 5``. [s]
    theta : ndarray, shape (n,)
        Unwrapped crank angle. [rad]
    method : {"forward", "backward", "central", "five-point"}
        The difference formula (first and second derivative alike).
    periodic : bool
        The samples are one period without its end point: the stencils wrap around, the
        angle shifted by the net revolution ``2 pi rint((2 th[-1] - th[-2] - th[0]) / (2 pi))``.
        Otherwise the stencils that do not fit fall back to central, forward, then backward.
    """
    n, h = t.size, (t[-1] - t[0]) / (t.size - 1)
    if np.abs(np.diff(t) - h).max() > 1e-9 * h:
        raise InputError("motion.t", float(np.abs(np.diff(t) - h).max()),
                         f"must be uniformly spaced for method={method!r} (largest step deviation)")
    if periodic:
        rev = 2.0 * np.pi * np.rint((2 * theta[-1] - theta[-2] - theta[0]) / (2 * np.pi))
        g = np.concatenate([theta[-2:] - rev, theta, theta[:2] + rev])
    else:
        g = np.concatenate([[np.nan, np.nan], theta, [np.nan, np.nan]])
    m2, m1, z, p1, p2 = (g[k:k + n] for k in range(5))
    forms = {
        "forward": ((p1 - z) / h, (p2 - 2 * p1 + z) / h ** 2),
        "backward": ((z - m1) / h, (z - 2 * m1 + m2) / h ** 2),
        "central": ((p1 - m1) / (2 * h), (p1 - 2 * z + m1) / h ** 2),
        "five-point": ((-p2 + 8 * p1 - 8 * m1 + m2) / (12 * h),
                       (-p2 + 16 * p1 - 30 * z + 16 * m1 - m2) / (12 * h * h)),
    }
    out = []
    for k in range(2):
        val = forms[method][k].copy()
        for fb in ("central", "forward", "backward"):            # ends of a non-periodic series
            val = np.where(np.isnan(val), forms[fb][k], val)
        out.append(val)
    return out[0], out[1]
