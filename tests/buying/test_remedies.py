"""Remedies for an infeasible point (issue 12, item 3): each number works (the allocation at it
is feasible) and is the smallest to the precision it states (just below it is not)."""

import json
from dataclasses import replace
from pathlib import Path

import pytest

from gfimu_design.buying.remedies import remedies
from gfimu_design.cli import main
from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.joint_allocation import allocate_joint
from gfimu_design.derivation.tolerances import resolve
from gfimu_design.io.design_input import designs as make_designs

PROJECTILE = {"lever_arm": "25 mm", "omega_min": "10 rps", "omega_max": "50 rps",
              "specific_force": "20 G", "rate_error": "2 dps"}


def _status(designs, tolerances=None):
    return allocate(designs, tolerances).status[0]


def _ways(designs, tolerances=None):
    row = allocate(designs, tolerances).iloc[0]
    assert row.status == "infeasible"
    return row, {way["remedy"]: way for way in remedies(row, designs, tolerances)}


@pytest.mark.parametrize("bound", ["paper", "tight"])
def test_design_remedies_work_and_are_the_smallest(bound):
    designs = make_designs({"lever_arm": "15 mm", "omega_min": "1 rev/s", "bound": bound})
    row, ways = _ways(designs)
    for name in ("lever_arm", "rate_error", "omega_min"):
        value = ways[name]["value_si"]
        assert value is not None, name
        assert _status(replace(designs, **{name: value})) == "optimal"
        assert _status(replace(designs, **{name: value / 1.003})) == "infeasible"
    assert ways["lever_arm"]["value_si"] == pytest.approx(row.lever_arm_min_feasible_m,
                                                          rel=3e-3)
    assert ways["rate_error"]["value_si"] == pytest.approx(row.rate_error_min_feasible_rad_s,
                                                           rel=3e-3)


def test_tolerance_remedy_moves_one_limit_just_enough():
    designs = make_designs({"lever_arm": "5 mm", "bound": "paper"})
    _, ways = _ways(designs)
    value = ways["position"]["value_si"]
    assert "6.54× better" in ways["position"]["text"]
    moved = {"position": replace(resolve()["position"], lower=value * (1 - 1e-9))}
    assert _status(designs, moved) == "optimal"
    short = {"position": replace(resolve()["position"], lower=value * 1.01)}
    assert _status(designs, short) == "infeasible"
    assert ways["bias"]["value_si"] is None and ways["bias"]["text"].startswith("none")


def test_projectile_no_lever_arm_helps_and_json_says_so(capsys):
    """The issue's case: paper grade infeasible at any lever arm (every term grows with v as
    the budget does); the JSON lists each way out. In the default grade, joint (issue 23),
    a lever arm does work (the tutorial said "no lever arm works" on defaults)."""
    argv = ["requirements", "--format", "json"]
    for name, value in PROJECTILE.items():
        argv += [f"--{name.replace('_', '-')}", value]
    assert main(argv) == 3
    data = json.loads(capsys.readouterr().out)
    ways = {way["remedy"]: way for way in data["remedies"]}
    assert data["bound"] == "joint" and ways["lever_arm"]["value_si"] > 0.025
    argv = ["requirements", "--format", "json", "--bound", "paper", "--no-joint-sheet"]
    for name, value in PROJECTILE.items():
        argv += [f"--{name.replace('_', '-')}", value]
    status = main(argv)
    data = json.loads(capsys.readouterr().out)
    assert status == 3
    ways = {way["remedy"]: way for way in data["remedies"]}
    assert ways["lever_arm"]["value_si"] is None and "none" in ways["lever_arm"]["text"]
    assert ways["rate_error"]["value_si"] == pytest.approx(data["rate_error_min_feasible_rad_s"],
                                                           rel=3e-3)


@pytest.mark.slow
def test_joint_remedies_work():
    """Joint grade, the projectile: the lever arm it names gives a feasible joint allocation;
    the Δω* it names is above the rate error the best tolerances attain."""
    designs = make_designs({**PROJECTILE, "bound": "joint"})
    table, _ = allocate_joint(designs, resolve())
    row = table.iloc[0]
    assert row.status == "infeasible"
    ways = {way["remedy"]: way for way in remedies(row, designs)}
    assert set(ways) == {"lever_arm", "rate_error", "omega_min"}
    lever_arm = ways["lever_arm"]["value_si"]
    again, _ = allocate_joint(replace(designs, lever_arm=lever_arm), resolve())
    assert again.status[0] == "optimal"
    assert ways["rate_error"]["value_si"] > row.rate_error_min_feasible_rad_s


@pytest.mark.parametrize("bound", ["search", "joint"])
@pytest.mark.slow
def test_smallest_lever_arm_is_reported_in_the_grades_without_a_closed_form(capsys, bound):
    """Issue 11, item 5: `requirements` reports the smallest feasible lever arm in the search
    and joint grades too (a grid below the tight grade's closed form), asked for with
    --smallest-feasible (issue 23): the allocation at it is feasible, and just below its
    stated precision it is not."""
    assert main(["requirements", "--bound", bound, "--no-joint-sheet", "--smallest-feasible",
                 "--format", "json"]) == 0
    record = json.loads(capsys.readouterr().out)
    value, rtol = record["lever_arm_min_feasible_m"], record["lever_arm_min_feasible_rtol"]
    assert value is not None and 0 < rtol < (0.02 if bound == "joint" else 2e-3)
    designs = make_designs({"bound": bound})
    tight = allocate(replace(designs, bound="tight")).iloc[0].lever_arm_min_feasible_m
    assert value <= tight * (1 + 1e-12)  # a looser grade than the tight one
    status = (lambda d: allocate_joint(d, resolve())[0].status[0]) if bound == "joint" \
        else _status
    assert status(replace(designs, lever_arm=value)) == "optimal"
    assert status(replace(designs, lever_arm=value / (1 + rtol) / 1.001)) == "infeasible"


@pytest.mark.slow
def test_ways_out_say_which_limit_they_break(capsys):
    """Issue 24 item 4, the tutorial's projectile (25 mm, 10–50 rev/s, 20 g, 2 °/s): the
    smallest lever arm that works needs 514 g of range here (F∥ at that lever arm plus 25 %),
    beyond every catalogue part (the largest, the ADXL372's 200 g), and a calibration no
    route reaches; in a 50 mm cube (the six-unit then has 25 mm) it breaks the housing too.
    Each way out is also given in the unit the user typed."""
    config = str(Path(__file__).resolve().parents[2] / "examples" / "unit.toml")
    projectile = ["--omega-min", "10 rev/s", "--omega-max", "50 rev/s", "--specific-force",
                  "20 g", "--rate-error", "2 deg/s", "--no-joint-sheet", "--format", "json"]
    assert main(["requirements", "--config", config, "--no-joint-sheet", "--format",
                 "json"]) == 3
    ways = {w["remedy"]: w for w in json.loads(capsys.readouterr().out)["remedies"]}
    lever = ways["lever_arm"]
    assert lever["within_limits"] is False
    # in the units the file typed: mm, rps, dps
    assert lever["value_typed"] == f"{lever['value_si'] * 1e3:.4g} mm"
    assert ways["omega_min"]["value_typed"].endswith(" rps")
    assert ways["rate_error"]["value_typed"].endswith(" dps")
    assert lever["text"].endswith(f"({lever['value_typed']})")
    (range_,) = [b for b in lever["breaks"] if b.startswith("the range: ")]
    needed = float(range_.split()[2])  # 514 g here; the grid point may differ by its step
    assert needed > 200 and range_.endswith("no catalogue part has more than 200 g")
    assert any(b.startswith("calibration: ") for b in lever["breaks"])
    assert main(["requirements", *projectile, "--housing", "50 mm cube"]) == 3
    ways = {w["remedy"]: w for w in json.loads(capsys.readouterr().out)["remedies"]}
    assert ways["lever_arm"]["breaks"][0].startswith("the housing: ")
    assert "cube of edge 50 mm holds at most 25 mm" in ways["lever_arm"]["breaks"][0]
