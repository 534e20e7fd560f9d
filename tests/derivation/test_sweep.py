"""A sweep's Pareto front and its grid's smallest feasible lever arm, against their
definitions."""

import numpy as np
import pandas as pd
import pytest

from gfimu_design.derivation.sweep import (
    GROUP_COLUMNS,
    grid_lever_arm_min,
    pareto_front,
    sweep_grid,
)
from gfimu_design.io import design_input


def random_groups(rng, count, values, no_group_column):
    """``count`` rows of random group keys (``values`` per column), about 5 % with a NaN in
    column ``no_group_column`` (rows of no group)."""
    table = pd.DataFrame({name: rng.integers(0, values, count).astype(float)
                          for name in GROUP_COLUMNS})
    table.loc[rng.random(count) < 0.05, GROUP_COLUMNS[no_group_column]] = np.nan
    return table


def same_group(table, row):
    """Rows of ``row``'s group (none for a row of no group: NaN equals nothing)."""
    return (table[list(GROUP_COLUMNS)] == table.loc[row, list(GROUP_COLUMNS)]).all(axis=1)


def dominated(table, row):
    """True where another finite row of the same group is no larger and no costlier, and
    strictly better in one, or equal in both and earlier (ties keep their first)."""
    other = table[same_group(table, row) & np.isfinite(table.cost) & (table.index != row)]
    size, cost = table.at[row, "lever_arm_m"], table.at[row, "cost"]
    no_worse = (other.lever_arm_m <= size) & (other.cost <= cost)
    strictly = (other.lever_arm_m < size) | (other.cost < cost)
    tie = (other.lever_arm_m == size) & (other.cost == cost) & (other.index < row)
    return bool((no_worse & strictly).any() or tie.any())


@pytest.mark.slow
def test_pareto_front_is_the_non_dominated_rows():
    """Random tables with ties, failed rows (NaN cost), rows of no group (a NaN key) and up
    to 27 groups: a row is on the front exactly when its cost is finite, its group known and
    no row of its group dominates it."""
    rng = np.random.default_rng(0)
    for _ in range(60):
        count = int(rng.integers(0, 50))
        table = random_groups(rng, count, 3, 0)
        table["lever_arm_m"] = rng.integers(0, 5, count) * 0.01
        table["cost"] = np.where(rng.random(count) < 0.2, np.nan,
                                 rng.integers(0, 6, count).astype(float))
        expected = [np.isfinite(table.at[row, "cost"])
                    and table.loc[row, list(GROUP_COLUMNS)].notna().all()
                    and not dominated(table, row) for row in table.index]
        assert pareto_front(table).tolist() == expected


def smallest_from_which_all_feasible(table, row):
    """The definition: the smallest lever arm of the row's series from which every larger
    one is feasible; NaN where that is the series' smallest, or none."""
    series = table[same_group(table, row)].sort_values("lever_arm_m")
    ok = (series.status == "optimal").to_numpy()
    limits = [v for i, v in enumerate(series.lever_arm_m) if ok[i:].all()]
    if not limits or limits[0] == series.lever_arm_m.min():
        return np.nan
    return limits[0]


@pytest.mark.slow
def test_grid_lever_arm_min_is_the_smallest_from_which_every_larger_is_feasible():
    """Random series with feasible and infeasible rows in any order and some of no group:
    each row gets its series' limit by the definition."""
    rng = np.random.default_rng(1)
    for _ in range(60):
        count = int(rng.integers(0, 40))
        table = random_groups(rng, count, 2, 1)
        table["lever_arm_m"] = rng.permutation(count) * 0.01 + 0.01
        table["status"] = np.where(rng.random(count) < 0.6, "optimal", "infeasible")
        expected = [smallest_from_which_all_feasible(table, row)
                    if table.loc[row, list(GROUP_COLUMNS)].notna().all() else np.nan
                    for row in table.index]
        np.testing.assert_array_equal(grid_lever_arm_min(table), np.array(expected, float))


@pytest.mark.slow
def test_a_search_grade_sweep_reports_the_grids_smallest_lever_arm():
    """A search-grade sweep over lever arms: every row carries the smallest lever arm of the
    grid at which its series turns feasible (the tight grade's closed form lies below it,
    since the search grade is looser), with the grid point below it infeasible."""
    grid = design_input.grid({"lever_arm": "2 mm:30 mm:8:log", "omega_min": "2 rev/s:3 rev/s:2",
                              "bound": "search"}, axes_allowed=True)
    table = sweep_grid(grid)
    tight = sweep_grid(design_input.grid({"lever_arm": "2 mm:30 mm:8:log",
                                     "omega_min": "2 rev/s:3 rev/s:2", "bound": "tight"},
                                    axes_allowed=True))
    assert table.lever_arm_min_feasible_m.notna().all()
    for _, series in table.groupby("omega_min_rad_s"):
        limit = series.lever_arm_min_feasible_m.iloc[0]
        assert (series.lever_arm_min_feasible_m == limit).all()
        assert (series.status[series.lever_arm_m >= limit] == "optimal").all()
        below = series.lever_arm_m[series.lever_arm_m < limit].max()
        assert series.status[series.lever_arm_m == below].iloc[0] == "infeasible"
    assert (tight.lever_arm_min_feasible_m < table.lever_arm_min_feasible_m).all()
