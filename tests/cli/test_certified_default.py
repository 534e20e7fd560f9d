"""Issue 23: the certified joint sheet is what a request gets by default, a joint sweep is
spread over its workers a small group of points per task (each warm-started from the one
before), a feasible point's smallest lever arm waits for
--smallest-feasible, and a certified search shows progress on a terminal."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation import sweep
from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.sweep import sweep_tables
from gfimu_design.io import design_input
from gfimu_design.physics.grades import VERIFIED_BOUNDS, default_bound
from tests.terminal import on_a_terminal


def test_the_default_grade_is_joint_wherever_it_is_defined():
    """joint for a worst-case request; paper for a root-sum-square one (not a worst case),
    with a lever-arm range (a closed-form GP) and in a sweep's grid."""
    assert design_input.designs({}).bound == "joint"
    assert design_input.designs({"combination": "rss"}).bound == "paper"
    assert design_input.grid({}, closed_form=True).settings["bound"] == "paper"
    assert default_bound("worst") == "joint" and default_bound("worst", True) == "paper"
    assert VERIFIED_BOUNDS[0] == "joint"


class _Counting:
    """An executor of this process that counts the tasks it is given."""

    def __init__(self):
        self.tasks = 0

    def map(self, func, items, window=None):
        items = list(items)
        self.tasks += len(items)
        return map(func, items)


def test_a_joint_sweep_is_one_task_per_group_and_equals_its_groups(monkeypatch):
    """Three lever arms in the joint grade, groups of two: two tasks (spread over every
    worker), joined into the table each group gives allocated at once, value for value."""
    monkeypatch.setattr(sweep, "POINT_GROUP", 2)
    grid = design_input.grid({"lever_arm": "8 cm:12 cm:3", "bound": "joint"},
                             axes_allowed=True)
    counting = _Counting()
    (table,) = list(sweep_tables(grid, executor=counting))
    assert counting.tasks == 2 and len(table) == 3
    groups = pd.concat([allocate(grid.designs(0, 2)), allocate(grid.designs(2, 3))],
                       ignore_index=True)
    for column in ("bias_m_s2", "misalignment_tol_rad", "certified_upper_rad_s"):
        np.testing.assert_array_equal(table[column].to_numpy(), groups[column].to_numpy())
    assert table["pareto"].any()


def test_a_warm_started_point_is_certified_with_fewer_boxes():
    """The smaller of two neighbouring lever arms, warm-started from the larger (a series
    runs from its largest lever arm down), gets a certified sheet (upper bound ≤ Δω*,
    witness ≥ 0.98 Δω*) within 0.1 % of the cost of the
    same point allocated afresh (both are within TARGET_MARGIN of the loosest certified
    sheet), from fewer boxes than afresh."""
    grid = design_input.grid({"lever_arm": "20 cm:21 cm:2", "bound": "joint"},
                             axes_allowed=True)
    warm = allocate(grid.designs(0, 2)).iloc[0]
    afresh = allocate(grid.designs(0, 1)).iloc[0]
    assert warm["certified_upper_rad_s"] <= warm["rate_error_rad_s"]
    assert warm["witness_rate_error_rad_s"] >= 0.98 * warm["rate_error_rad_s"]
    assert warm["cost"] == pytest.approx(afresh["cost"], rel=1e-3)
    assert warm["search_nodes"] < afresh["search_nodes"]


@pytest.mark.slow
def test_smallest_feasible_only_when_asked(capsys):
    """The sheet does not wait for the smallest feasible lever arm and Δω* (several
    searches): they are null unless --smallest-feasible asks, then below the given ones."""
    assert main(["requirements", "--format", "json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert plain["lever_arm_min_feasible_m"] is None
    assert plain["rate_error_min_feasible_rad_s"] is None
    assert main(["requirements", "--smallest-feasible", "--format", "json"]) == 0
    asked = json.loads(capsys.readouterr().out)
    assert 0.0 < asked["lever_arm_min_feasible_m"] < 0.1
    assert 0.0 < asked["lever_arm_min_feasible_rtol"] < 0.1
    assert 0.0 < asked["rate_error_min_feasible_rad_s"] < asked["rate_error_rad_s"]
    assert asked["bias_m_s2"] == plain["bias_m_s2"]  # the same sheet
    status = main(["requirements", "--smallest-feasible", "--lever-arm-range", "5 mm:200 mm"])
    assert status == 2 and "--smallest-feasible" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["table", "json"])
def test_a_certified_search_shows_progress_on_a_terminal(fmt):
    """A command searching for more than 2 s shows the boxes it has bounded on a terminal's
    stderr; JSON going to a pipe stays quiet."""
    status, shown = on_a_terminal([sys.executable, "-m", "gfimu_design", "requirements",
                                   "--smallest-feasible", "--format", fmt])
    assert status == 0
    if fmt == "table":
        assert "boxes bounded by certified searches (joint grade)" in shown
    else:
        assert shown == ""


@pytest.mark.slow
@pytest.mark.parametrize("rows, columns", [(40, 120), (0, 0)])
def test_a_long_command_is_never_silent_on_a_terminal(rows, columns):
    """Issue 38, item 5: the yield grade (about 7 s, its units' searches not the joint
    grade's) showed nothing in its first seconds, and nothing at all on a terminal that
    reports no size. Its status line appears within 3 s of the start, is redrawn at most
    1.5 s apart until the end, whatever the size, and is cleared at the end."""
    from tests.terminal import timed_on_a_terminal

    status, chunks = timed_on_a_terminal([sys.executable, "-m", "gfimu_design",
                                          "requirements", "--bound", "yield"], rows, columns)
    assert status == 0 and chunks
    times = [at for at, _ in chunks]
    assert times[0] <= 3.0 and "gfimu-design requirements: " in chunks[0][1]
    assert max(later - earlier for earlier, later in zip(times, times[1:])) <= 1.5
    assert chunks[-1][1].endswith("\r\x1b[K")


@pytest.mark.slow
def test_verify_proves_the_joint_sheet_by_default(capsys):
    status = main(["verify", "--units", "4", "--states", "20", "--adversarial", "50",
                   "--format", "json"])
    rows = pd.DataFrame(json.loads(capsys.readouterr().out)["rows"])
    assert status == 0 and list(dict.fromkeys(rows.bound)) == list(VERIFIED_BOUNDS)
    joint = rows[(rows.bound == "joint") & (rows.draws == "all")].iloc[0]
    assert joint.verdict.startswith("met") and not math.isnan(joint.max_rate_error_rad_s)


def test_a_root_sum_square_verification_leaves_the_joint_grade_out():
    """The joint grade is a worst case: a root-sum-square request's default grades are the
    separate ones, in the notebook as on the command line (verified_bounds)."""
    import gfimu_design

    table = gfimu_design.verify(combination="rss", units=2, states=10, adversarial=0)
    assert "joint" not in set(table.bound) and set(table.bound) == {"paper", "tight", "search"}


@pytest.mark.slow  # whole searches (5-8 s): the full suite's
def test_a_small_sweep_is_in_the_joint_grade_and_its_row_is_the_requirements_sheet(capsys):
    """Issue 38, item 6: a sweep of 3 lever arms names no grade and gets the joint one; its
    row at 40 mm is the sheet requirements gives there (every line to 1 %, the exchange's
    TARGET_MARGIN: the sweep starts each point's search from the boxes of the one before, so
    its exchange may end elsewhere within that margin — 6e-6 apart measured); a grid of 400
    points falls back to the paper grade and says why, with the time the joint grade would
    take."""
    assert main(["sweep", "--lever-arm", "20 mm:60 mm:3", "--format", "json"]) == 0
    sweep = json.loads(capsys.readouterr().out)
    assert sweep["bound"] == "joint" and "grade_reason" not in sweep
    row = next(r for r in sweep["points"] if abs(r["lever_arm_m"] - 0.04) < 1e-12)
    assert main(["requirements", "--lever-arm", "40 mm", "--format", "json"]) == 0
    sheet = json.loads(capsys.readouterr().out)
    for key in ("bias_m_s2", "scale_factor", "cross_axis", "noise_density_m_s2_per_rthz",
                "misalignment_tol_rad", "position_tol_m"):
        assert row[key] == pytest.approx(sheet[key], rel=1e-2), key
    assert main(["sweep", "--lever-arm", "20 mm:100 mm:400", "--format", "json"]) == 0
    large = json.loads(capsys.readouterr().out)
    assert large["bound"] == "paper"
    assert large["grade_reason"].startswith("the joint grade (the default) would take about "
                                            "800 s for these 400 points")
