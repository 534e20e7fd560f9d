"""The ways out of an infeasible point held to the user's limits: a housing bounds the lever
arm, the parts catalogue bounds the measurement range, the calibration routes bound ε and η.

A way out of :mod:`.remedies` (a lever arm, Δω* or ω* that makes the point feasible) is
worth what can be built: at the point it names, the sheet is allocated again (in the
point's grade) and each limit checked — the lever arm against the housing's largest, the
measurement range it needs (F∥ plus headroom, :func:`.purchase.measurement_range`) against
the largest range of any catalogue part, and its ε and η against the routes
(:meth:`.calibration.Routes.route_for`). Each way out gets ``breaks``, the limits it breaks
in words ([] where none), and ``within_limits``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..derivation.allocation import allocate
from ..derivation.choices import ACCEPTED
from ..derivation.design_points import Designs
from ..physics.constants import STANDARD_GRAVITY_M_S2
from .calibration import Routes
from .purchase import PurchaseTerms, measurement_range

DESIGN_WAYS = {"lever_arm": "lever_arm", "rate_error": "rate_error", "omega_min": "omega_min"}
"""The ways out that move a design field (remedy -> field of Designs)."""


@dataclass(frozen=True)
class Limits:
    """What bounds a way out: the housing's largest lever arm (m), the largest measurement
    range of any catalogue part (m/s²) and the calibration routes; None: no such limit."""

    lever_arm_m: float | None = None
    range_m_s2: float | None = None
    routes: Routes | None = None
    housing: str = ""


def _g(value: float) -> str:
    return f"{value / STANDARD_GRAVITY_M_S2:.3g} g"


def breaks(designs: Designs, tolerances, terms: PurchaseTerms, limits: Limits) -> list[str]:
    """The limits the one point ``designs`` breaks (module docstring), in words."""
    broken = []
    v = float(designs.lever_arm[0])
    if limits.lever_arm_m is not None and v > limits.lever_arm_m * (1 + 1e-9):
        broken.append(f"the housing: {v * 1e3:.3g} mm, where {limits.housing} holds at most "
                      f"{limits.lever_arm_m * 1e3:.3g} mm")
    row = allocate(designs, tolerances).iloc[0]
    needed = float(measurement_range(float(row["force_parallel_m_s2"]), terms.range_headroom))
    if limits.range_m_s2 is not None and needed > limits.range_m_s2:
        broken.append(f"the range: {_g(needed)} needed, no catalogue part has more than "
                      f"{_g(limits.range_m_s2)}")
    if limits.routes is not None and row["status"] in ACCEPTED:
        route = limits.routes.route_for(float(row["misalignment_tol_rad"]),
                                        float(row["position_tol_m"]))
        if route["calibration_route"] is None:
            broken.append(f"calibration: {route['calibration_reason']}")
    return broken


def held_to(ways: list[dict], designs: Designs, tolerances, terms: PurchaseTerms,
            limits: Limits) -> list[dict]:
    """The ways out ``ways`` of the one point ``designs``, each design way with ``breaks``
    and ``within_limits`` (module docstring); the others as they are."""
    held = []
    for way in ways:
        field = DESIGN_WAYS.get(way["remedy"])
        if field is None or way["value_si"] is None or not math.isfinite(way["value_si"]):
            held.append(way)
            continue
        change: dict[str, Any] = {field: np.array([way["value_si"]])}
        moved = replace(designs, **change)
        broken = breaks(moved, tolerances, terms, limits)
        text = way["text"] + (f"; but it breaks {'; and '.join(broken)}" if broken else "")
        held.append({**way, "text": text, "breaks": broken, "within_limits": not broken})
    return held
