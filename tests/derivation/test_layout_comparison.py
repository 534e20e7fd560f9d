"""Layouts compared like for like (issue 12, item 4): one convention for every layout (the
exact one; the six-unit does not take the paper's printed 3/2 while the others take their
own), a housing that places each at the largest lever arm that fits, the whole unit's cost,
and the layout named in every output."""

from __future__ import annotations

import json

import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.layout_comparison import compare
from gfimu_design.physics.builtin_layouts import LAYOUTS
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.housing import Housing

ENVELOPE = MotionEnvelope(9.80665, 31.4159, 0.0)
POINT = dict(accel_error=1e-3, omega_min=12.566, rate_error=0.01745)


def test_one_convention_and_the_whole_units_cost():
    table = compare(list(LAYOUTS), ENVELOPE, **POINT, lever_arm=0.1)
    assert set(table.convention) == {"exact"} and set(table.bound) == {"tight"}
    six = table.set_index("layout").loc["six"]
    assert six.rate_error_coefficient == pytest.approx(0.75, rel=1e-12)  # not the printed 1.5
    observed = table[table.observes_rate]
    assert list(observed.cost) == pytest.approx(
        list(observed.accelerometers * observed.cost_per_accelerometer), rel=1e-15)
    nine = table.set_index("layout").loc["nine"]
    assert nine.cost_per_accelerometer == pytest.approx(six.cost_per_accelerometer, rel=1e-9)
    assert nine.cost == pytest.approx(1.5 * six.cost, rel=1e-9)  # same sheet, 9 parts, not 6


def test_housing_sets_each_layouts_lever_arm():
    table = compare(list(LAYOUTS), ENVELOPE, **POINT, housing=Housing("cube", 0.06))
    arms = dict(zip(table.layout, table.lever_arm_m))
    assert arms["six"] == pytest.approx(0.03) and arms["tetrahedron"] == pytest.approx(
        0.03 * 3**0.5)
    assert set(table.housing) == {"cube of edge 60 mm"}


def _json(capsys, *argv):
    status = main([*argv, "--format", "json"])
    out, err = capsys.readouterr()
    return status, json.loads(out) if out else None, err


def test_layouts_command(capsys):
    status, data, _ = _json(capsys, "layouts", "--housing", "60 mm cube", "--layouts",
                            "six,tetrahedron")
    assert status == 0 and data["convention"] == "exact"
    assert data["housing"] == "cube of edge 60 mm"
    assert [row["layout"] for row in data["layouts_table"]] == ["six", "tetrahedron"]
    status, _, err = _json(capsys, "layouts", "--layouts", "six,nin")
    assert status == 2 and "--layouts: expected" in err
    status, _, err = _json(capsys, "layouts", "--housing", "60 mm cube", "--lever-arm", "1 m")
    assert status == 2 and "--housing: expected either" in err


@pytest.mark.slow  # a whole command run or more (9-15 s): the full suite's
def test_requirements_and_sweep_name_the_layout_and_take_a_housing(capsys):
    status, data, _ = _json(capsys, "requirements", "--layout", "tetrahedron", "--housing",
                            "60 mm cube", "--bound", "paper", "--no-joint-sheet")
    assert status == 0 and data["layout"] == "tetrahedron"
    assert data["lever_arm_m"] == pytest.approx(0.03 * 3**0.5, rel=1e-12)
    status, data, _ = _json(capsys, "sweep", "--housing", "30 mm sphere", "--omega-min",
                            "1 rps:3 rps:3")
    assert status == (3 if data["infeasible_points"] else 0) and data["layout"] == "six"
    assert {row["lever_arm_m"] for row in data["points"]} == {0.03}
    status, data, _ = _json(capsys, "array", "--layout", "nine", "--housing", "60 mm cube")
    assert data["layout"] == "nine" and data["lever_arm_m"] == pytest.approx(0.03)
    status, data, _ = _json(capsys, "verify", "--layout", "nine", "--bounds", "paper",
                            "--units", "2", "--states", "5", "--adversarial", "10")
    assert status == 0 and data["layout"] == "nine"
    status, data, _ = _json(capsys, "parts", "--layout", "tetrahedron", "--housing",
                            "60 mm cube")  # exit 3 where no part is usable there
    assert status == (0 if any(p["usable"] for p in data["parts"]) else 3)
    assert data["layout"] == "tetrahedron"
    status, _, err = _json(capsys, "requirements", "--housing", "60 mm cube",
                           "--lever-arm", "0.1")
    assert status == 2 and "--housing: expected either lever_arm or housing" in err
