"""Checks of physical inputs shared by every relation: one message naming the field."""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def _checked(value, field: str, expected: str, ok):
    """``value`` as a float or float array, raising InputError where ``ok(array)`` fails."""
    array = np.asarray(value, dtype=float)
    good = ok(array)
    if not np.all(good):
        first_bad = array.ravel()[np.argmin(np.ravel(good))] if array.size else "nothing"
        raise InputError(field, expected, float(first_bad) if array.size else first_bad)
    return float(array) if array.ndim == 0 else array


def positive(value, field: str):
    """``value`` (a float or an array) checked finite and > 0 everywhere."""
    return _checked(value, field, "a positive finite value",
                    lambda a: np.isfinite(a) & (a > 0.0))


def non_negative(value, field: str):
    """``value`` (a float or an array) checked finite and >= 0 everywhere."""
    return _checked(value, field, "a finite value >= 0", lambda a: np.isfinite(a) & (a >= 0.0))


def at_most(value, field: str, ceiling: float, shown: str):
    """``value`` checked to be <= ``ceiling``, a physical limit (``shown`` as people read it,
    ``"90°"``): past it a figure is a typing slip, a unit left out, not a unit or a part."""
    return _checked(value, field, f"at most {shown} (is its unit right?)",
                    lambda a: a <= ceiling)


def not_below(value, field: str, floor, floor_field: str):
    """``value`` checked to be >= ``floor`` (another input, named ``floor_field``)."""
    floor = np.asarray(floor, dtype=float)
    return _checked(value, field, f"a value >= {floor_field} ({np.min(floor):g})",
                    lambda a: a >= floor)


def below(value, field: str, ceiling, ceiling_field: str):
    """``value`` checked to be < ``ceiling`` (another input, named ``ceiling_field``)."""
    ceiling = np.asarray(ceiling, dtype=float)
    return _checked(value, field, f"a value < {ceiling_field} ({np.min(ceiling):g})",
                    lambda a: a < ceiling)
