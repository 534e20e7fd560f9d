"""The Pareto front of a sweep, against its definition."""

import numpy as np
import pandas as pd

from gfimu_design.derivation.sweep import GROUP_COLUMNS, pareto_front


def dominated(table, row):
    """True where another finite row of the same group is no larger and no costlier, and
    strictly better in one, or equal in both and earlier (ties keep their first)."""
    same = (table[list(GROUP_COLUMNS)] == table.loc[row, list(GROUP_COLUMNS)]).all(axis=1)
    other = table[same & np.isfinite(table.cost) & (table.index != row)]
    size, cost = table.at[row, "lever_arm_m"], table.at[row, "cost"]
    no_worse = (other.lever_arm_m <= size) & (other.cost <= cost)
    strictly = (other.lever_arm_m < size) | (other.cost < cost)
    tie = (other.lever_arm_m == size) & (other.cost == cost) & (other.index < row)
    return bool((no_worse & strictly).any() or tie.any())


def test_pareto_front_is_the_non_dominated_rows():
    """Random tables with ties, failed rows (NaN cost), rows of no group (a NaN key) and up
    to 27 groups: a row is on the front exactly when its cost is finite, its group known and
    no row of its group dominates it."""
    rng = np.random.default_rng(0)
    for _ in range(150):
        count = int(rng.integers(0, 50))
        table = pd.DataFrame({name: rng.integers(0, 3, count).astype(float)
                              for name in GROUP_COLUMNS})
        table.loc[rng.random(count) < 0.05, GROUP_COLUMNS[0]] = np.nan
        table["lever_arm_m"] = rng.integers(0, 5, count) * 0.01
        table["cost"] = np.where(rng.random(count) < 0.2, np.nan,
                                 rng.integers(0, 6, count).astype(float))
        expected = [np.isfinite(table.at[row, "cost"])
                    and table.loc[row, list(GROUP_COLUMNS)].notna().all()
                    and not dominated(table, row) for row in table.index]
        assert pareto_front(table).tolist() == expected
