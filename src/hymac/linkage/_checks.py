"""Array validators of the linkage package (scalar validators live in ``hymac._validate``).

Each raises :class:`hymac.errors.InputError` naming the field, the offending value and the
constraint, so that no NaN or inf ever enters (or leaves) a linkage computation silently.
"""

from __future__ import annotations

import numpy as np

from hymac.errors import InputError

__all__ = ["finite_array"]


def finite_array(field: str, value: object) -> np.ndarray:
    """Return ``value`` as a float64 array, or raise if it holds a non-finite number.

    Parameters
    ----------
    field : str
        Name used in the message, e.g. ``"theta"``.
    value : array_like
        Real numbers of any shape.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, value, "must be an array of real numbers") from None
    bad = ~np.isfinite(arr)
    if bad.any():
        first = arr[bad].flat[0]
        where = np.argwhere(bad)[0]
        at = f" (first at index {tuple(int(i) for i in where)})" if arr.ndim else ""
        raise InputError(field, float(first), f"must be finite{at}")
    return arr
