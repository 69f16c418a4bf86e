"""Small validators shared by the parameter dataclasses: each raises
:class:`hymac.errors.InputError` naming the field, the value and the constraint."""

from __future__ import annotations

import math

from hymac.errors import InputError

__all__ = ["finite", "positive", "non_negative", "in_open_interval", "in_closed_interval"]


def finite(field: str, value: float) -> float:
    """Return ``float(value)`` or raise if it is not a finite real number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "must be a real number") from None
    if not math.isfinite(v):
        raise InputError(field, value, "must be finite")
    return v


def positive(field: str, value: float, unit: str = "") -> float:
    v = finite(field, value)
    if v <= 0.0:
        raise InputError(field, value, f"must be > 0{(' ' + unit) if unit else ''}")
    return v


def non_negative(field: str, value: float, unit: str = "") -> float:
    v = finite(field, value)
    if v < 0.0:
        raise InputError(field, value, f"must be >= 0{(' ' + unit) if unit else ''}")
    return v


def in_open_interval(field: str, value: float, low: float, high: float) -> float:
    v = finite(field, value)
    if not low < v < high:
        raise InputError(field, value, f"must lie strictly between {low:g} and {high:g}")
    return v


def in_closed_interval(field: str, value: float, low: float, high: float) -> float:
    v = finite(field, value)
    if not low <= v <= high:
        raise InputError(field, value, f"must lie in [{low:g}, {high:g}]")
    return v
