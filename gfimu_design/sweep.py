"""Sweeps: allocations over a grid of design points, and the size–cost Pareto front.

A sweep varies the lever arm and any of ω*, Δω*, ω max (or |W0|, |ω̇|) over axes and
allocates the budget at every point of their grid (lever arm fastest), through the vectorised
closed form where it applies. :func:`pareto_front` marks the points no other point beats on
both size (lever arm) and cost, among points of the same ω*, Δω* and envelope.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .allocation import allocate
from .designs import Designs
from .tolerances import Tolerance

GROUP_COLUMNS = ("omega_min_rad_s", "rate_error_rad_s", "specific_force_m_s2",
                 "omega_max_rad_s", "angular_accel_rad_s2")


def pareto_front(table: pd.DataFrame, size: str = "lever_arm_m", cost: str = "cost") -> np.ndarray:
    """True for rows on the Pareto front of ``size`` against ``cost`` (both minimised),
    within each group of GROUP_COLUMNS; failed points (NaN cost) are never on it."""
    front = np.zeros(len(table), dtype=bool)
    for _, group in table.groupby(list(GROUP_COLUMNS), sort=False):
        group = group[np.isfinite(group[cost])].sort_values([size, cost])
        if group.empty:
            continue
        best = np.minimum.accumulate(group[cost].to_numpy())
        strictly_better = np.concatenate([[True], group[cost].to_numpy()[1:] < best[:-1]])
        front[table.index.get_indexer(group.index[strictly_better])] = True
    return front


def sweep(designs: Designs, tolerances: dict[str, Tolerance] | None = None,
          method: str = "auto") -> pd.DataFrame:
    """The allocation table of every design point, with a ``pareto`` column."""
    table = allocate(designs, tolerances, method)
    table["pareto"] = pareto_front(table)
    return table
