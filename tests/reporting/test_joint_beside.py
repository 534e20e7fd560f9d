"""Item 6 of issue 11 in studies: an allocation table with ``joint_beside = true`` carries the
joint grade's sheet of each point beside its own; the key takes true or false only."""

import pytest

from gfimu_design.errors import InputError
from gfimu_design.io.study_files import table_spec
from gfimu_design.reporting.studies import run_table

DESIGN = {"lever_arm": "10 cm", "omega_min": "2 rev/s", "rate_error": "1 deg/s",
          "specific_force": "0 g", "omega_max": "5 rev/s", "bound": "paper"}


def test_joint_beside_adds_the_joint_sheet_with_its_factors():
    frame = run_table(table_spec("t", "allocation", {"design": DESIGN, "joint_beside": True}))
    row = frame.iloc[0]
    assert row.status == "optimal" and row.joint_status == "optimal"
    assert row.joint_looser_bias == pytest.approx(row.joint_bias_m_s2 / row.bias_m_s2,
                                                  rel=1e-12)
    assert row.joint_cost_ratio == pytest.approx(row.cost / row.joint_cost, rel=1e-12)
    assert row.joint_cost_ratio > 1.0  # the joint sheet is cheaper on this design
    plain = run_table(table_spec("t", "allocation", {"design": DESIGN}))
    assert not any(column.startswith("joint_") for column in plain.columns)


def test_joint_beside_takes_true_or_false():
    with pytest.raises(InputError) as caught:
        table_spec("t", "allocation", {"design": DESIGN, "joint_beside": "yes"})
    assert caught.value.field == "joint_beside" and "true or false" in str(caught.value)
    with pytest.raises(InputError) as caught:
        table_spec("t", "allocation", {"design": DESIGN, "joint_beside": True,
                                       "lever_arm_range": {"lower": "5 mm", "upper": "30 cm"}})
    assert caught.value.field == "joint_beside"
