"""Array checks shared by the motion modules: each raises
:class:`hymac.errors.InputError` naming the first offending element, e.g. ``t[3] = nan``."""

from __future__ import annotations

import numpy as np

from hymac.errors import InputError

__all__ = ["as_float_array", "require", "index_suffix"]


def as_float_array(field: str, value, what: str = "real numbers") -> np.ndarray:
    """``numpy.asarray(value, dtype=float)``, or an InputError instead of numpy's."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, value, f"must be {what}") from None


def require(field: str, values: np.ndarray, ok: np.ndarray, constraint: str) -> None:
    """Raise for the first element of ``values`` where ``ok`` is False."""
    if not np.all(ok):
        where = tuple(np.argwhere(~np.broadcast_to(ok, values.shape))[0]) if values.ndim else ()
        raise InputError(field + index_suffix(where), float(values[where]), constraint)


def index_suffix(where) -> str:
    """``(2, 0)`` -> ``"[2][0]"``."""
    return "".join(f"[{int(i)}]" for i in where)
