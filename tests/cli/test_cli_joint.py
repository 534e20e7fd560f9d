"""The joint grade on the command line: `requirements --bound joint` (the witness contract),
`verify --bounds joint` (met, margin at most 1.02×) and `verify --witness FILE`."""

import json

import pytest

from gfimu_design.cli import main
from gfimu_design.physics.witness import WITNESS_KEYS

POINT = ["--specific-force", "0", "--lever-arm", "0.1 m"]


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.slow
def test_requirements_joint_gives_the_witness_contract(capsys, tmp_path):
    status, out, err = _run(capsys, "requirements", "--bound", "joint", *POINT,
                            "--format", "json")
    assert status == 0, err
    data = json.loads(out)
    assert data["bound"] == "joint" and data["path"] == "exchange"
    rate_error = data["rate_error_rad_s"]
    assert data["certified_upper_rad_s"] <= rate_error
    assert data["witness_rate_error_rad_s"] >= 0.98 * rate_error
    witness = data["witness"]
    assert set(WITNESS_KEYS) <= set(witness)
    n = len(witness["positions_m"])
    assert n == 6 and all(len(row) == 3 for row in witness["axes"])
    assert len(witness["reading_errors_m_s2"]) == n and witness["component"] in (0, 1, 2)
    path = tmp_path / "sheet.json"
    path.write_text(out, encoding="utf-8")
    status, out, err = _run(capsys, "verify", "--witness", str(path), "--format", "json")
    assert status == 0, err
    assert json.loads(out)["agrees"] is True
    witness["rate_error_rad_s"] *= 0.5  # a witness that claims what it does not replay
    path.write_text(json.dumps(witness), encoding="utf-8")
    status, _, err = _run(capsys, "verify", "--witness", str(path))
    assert status == 5 and "does not replay" in err


def test_verify_joint_reads_met_with_a_margin_of_at_most_1_02(capsys):
    status, out, err = _run(capsys, "verify", "--bounds", "joint", *POINT, "--units", "20",
                            "--states", "50", "--adversarial", "600", "--format", "json")
    assert status == 0, err
    rows = {row["draws"]: row for row in json.loads(out)["rows"]}
    assert rows["all"]["verdict"].startswith("met")
    assert 1.0 <= rows["all"]["margin"] <= 1.02
    assert rows["witness"]["samples"] == 1


def test_bad_witness_file_is_one_line_exit_2(capsys, tmp_path):
    path = tmp_path / "w.json"
    path.write_text("{not json", encoding="utf-8")
    status, out, err = _run(capsys, "verify", "--witness", str(path))
    assert status == 2 and out == "" and err.count("\n") == 1 and "--witness" in err


def test_requirements_puts_the_joint_sheet_beside_the_chosen_grade(capsys):
    """Item 6: a `paper` sheet's output carries the joint sheet of the same point, each
    tolerance looser by its factor (joint / chosen, all > 1 on the default design) and the
    cost ratio; `--no-joint-sheet` leaves it out, and a root-sum-square sheet (statistical,
    not a bound) has none."""
    status, out, err = _run(capsys, "requirements", "--format", "json")
    assert status == 0, err
    data = json.loads(out)
    assert data["joint_status"] == "optimal" and "joint_reason" not in data
    for name, key in (("bias", "bias_m_s2"), ("misalignment", "misalignment_tol_rad")):
        assert data[f"joint_looser_{name}"] == data[f"joint_{key}"] / data[key] > 1.0
    assert data["joint_cost_ratio"] == data["cost"] / data["joint_cost"] > 1.0
    status, out, _ = _run(capsys, "requirements")
    assert "The joint grade's sheet beside it" in out and "looser than this sheet by" in out
    for argv in (["--no-joint-sheet"], ["--combination", "rss"]):
        status, out, err = _run(capsys, "requirements", *argv, "--format", "json")
        assert status == 0, err
        assert not any(key.startswith("joint_") for key in json.loads(out))
