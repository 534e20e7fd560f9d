"""Strict JSON, the contract of every JSON the tool writes: no ``NaN`` or ``Infinity`` (which
Python's json writes by default and strict parsers reject). A value that is not a finite
number is written as ``null`` (an unbounded tolerance, a margin where the part offers zero
residual, a value a failed point has not)."""

from __future__ import annotations

import json
import math


def finite_or_null(value):
    """``value`` with every float that is not finite made None, through lists, tuples and
    dicts."""
    if isinstance(value, dict):
        return {key: finite_or_null(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_null(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(value, **options) -> str:
    """``json.dumps`` of ``value`` as strict JSON (:func:`finite_or_null`)."""
    return json.dumps(finite_or_null(value), allow_nan=False, **options)
