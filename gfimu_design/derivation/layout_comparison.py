"""Built-in layouts compared like for like: what each observes, its k, Ω_minmin and cost.

Like for like means three things. Every layout is placed at the same lever arm, or at the
largest lever arm at which it fits one housing (:class:`~gfimu_design.physics.housing.Housing`:
the tetrahedron's vertices reach a cube's corners, so in a cube it is larger than the others).
Every layout takes one convention, ``exact`` (the estimator's own first-order coefficient:
the paper's printed 3/2 is the six-unit's alone, and giving it to one layout only would flip a
verdict) and the tight installation bound. And the cost is the whole unit's: the
per-accelerometer cost of the allocation times the number of accelerometers.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from ..physics.builtin_layouts import layout
from ..physics.observability import describe
from .allocation import allocate
from .design_points import Designs

CONVENTION, BOUND = "exact", "tight"
"""The one convention and installation bound of every layout in a comparison."""
LAYOUT_COLUMNS = ["layout", "accelerometers", "housing", "lever_arm_m", "convention", "bound",
    "rank", "condition", "observes_rate", "observes_signs", "rate_error_coefficient",
    "omega_minmin_rad_s", "accel_error_budget_m_s2", "misalignment_coeff_m_s2_per_rad",
    "position_coeff_per_s2", "status", "cost_per_accelerometer", "cost"]


def compare(names, envelope, accel_error: float, omega_min: float, rate_error: float,
            relative_error: float = 0.5, lever_arm: float | None = None, housing=None):
    """Built-in layouts ``names``, each at ``lever_arm`` or the largest that fits ``housing``:
    observability, rate-error coefficient k, Ω_minmin for ``accel_error`` (with (6)
    generalised: sqrt(k·ΔA/(r·v))), the budget (7) each needs for ω*, Δω*, the tight
    installation coefficients, and the cost of the default allocation (module docstring)."""
    if (lever_arm is None) == (housing is None):
        raise InputError("lever_arm", "either a lever arm or a housing (one of them)")
    rows = []
    for name in names:
        v = housing.lever_arm(layout(name)) if lever_arm is None else lever_arm
        row = {"layout": name, "lever_arm_m": v, "convention": CONVENTION, "bound": BOUND,
               "housing": "" if housing is None else str(housing)}
        row.update(_layout_row(layout(name, v), envelope, accel_error, omega_min, rate_error,
                               relative_error))
        rows.append(row)
    return pd.DataFrame(rows, columns=LAYOUT_COLUMNS)


def _layout_row(array, envelope, accel_error, omega_min, rate_error, relative_error) -> dict:
    """The comparison's columns of one layout at its size."""
    v = array.lever_arm
    summary, per_unit = describe(array, envelope, BOUND)
    row = {"accelerometers": array.size, "rank": summary["rank"],
           "condition": summary["condition"], "observes_rate": summary["observes_rate"],
           "observes_signs": summary["observes_signs"],
           "misalignment_coeff_m_s2_per_rad":
               max(r["misalignment_coeff_m_s2_per_rad"] for r in per_unit),
           "position_coeff_per_s2": per_unit[0]["position_coeff_per_s2"]}
    if not summary["observes_rate"]:
        return {**row, "status": "not observable: " + summary["unobserved"]}
    k = summary["rate_error_coefficient"]
    designs = Designs(v, omega_min, rate_error, envelope.specific_force, envelope.omega_max,
                      envelope.angular_accel, convention=CONVENTION, bound=BOUND,
                      layout=array.layout())
    allocation = allocate(designs).iloc[0]
    return {**row, "rate_error_coefficient": k,
            "omega_minmin_rad_s": float(np.sqrt(k * accel_error / (relative_error * v))),
            "accel_error_budget_m_s2": float(designs.budget()[0]),
            "status": allocation.status, "cost_per_accelerometer": allocation.cost,
            "cost": array.size * allocation.cost}
