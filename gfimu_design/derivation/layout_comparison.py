"""Built-in layouts compared at equal size: what each observes, its k, Ω_minmin and cost."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..physics.builtin_layouts import layout
from ..physics.observability import describe
from .allocation import allocate
from .design_points import Designs


def compare(names, lever_arm: float, envelope, accel_error: float, omega_min: float,
            rate_error: float, relative_error: float = 0.5):
    """Built-in layouts at equal size: observability, rate-error coefficient k, Ω_minmin for
    ``accel_error`` (with (6) generalised: sqrt(k·ΔA/(r·v))), the budget (7) each needs for
    ω*, Δω*, the tight installation coefficients, and the cost of the default allocation."""
    rows = []
    for name in names:
        array = layout(name, lever_arm)
        summary, per_unit = describe(array, envelope)
        row = {"layout": name, "accelerometers": array.size, "rank": summary["rank"],
               "condition": summary["condition"], "observes_rate": summary["observes_rate"],
               "observes_signs": summary["observes_signs"],
               "misalignment_coeff_m_s2_per_rad":
                   max(r["misalignment_coeff_m_s2_per_rad"] for r in per_unit),
               "position_coeff_per_s2": per_unit[0]["position_coeff_per_s2"],
               "lever_arm_m": lever_arm}
        if summary["observes_rate"]:
            k = summary["rate_error_coefficient"]
            designs = Designs(lever_arm, omega_min, rate_error, envelope.specific_force,
                              envelope.omega_max, envelope.angular_accel, convention="exact",
                              bound="tight", layout=array.layout())
            allocation = allocate(designs).iloc[0]
            row.update({"rate_error_coefficient": k,
                        "omega_minmin_rad_s": float(np.sqrt(k * accel_error
                                                            / (relative_error * lever_arm))),
                        "accel_error_budget_m_s2": float(designs.budget()[0]),
                        "status": allocation.status, "cost": allocation.cost})
        else:
            row.update({"status": "not observable: " + summary["unobserved"]})
        rows.append(row)
    columns = ["layout", "accelerometers", "rank", "condition", "observes_rate",
               "observes_signs", "rate_error_coefficient", "omega_minmin_rad_s",
               "accel_error_budget_m_s2", "misalignment_coeff_m_s2_per_rad",
               "position_coeff_per_s2", "status", "cost", "lever_arm_m"]
    return pd.DataFrame(rows, columns=columns)
