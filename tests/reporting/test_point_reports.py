"""A report to forward from one command (issue 24 item 5): ``requirements --report DIR`` and
``parts --report DIR`` write the report folder a study writes (with the user's catalogue),
and a study's parts table takes the user's catalogues."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.io.study_files import load_study
from gfimu_design.reporting.studies import run_table
from tests.catalogue_files import good_catalogue

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_requirements_report_is_a_study_report_and_keeps_what_is_not_ours(tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["requirements", "--report", str(out)]) == 0
    assert "the report is in" in capsys.readouterr().err
    assert {"report.html", "requirements.csv", "requirements_sheet.csv", "manifest.json"} <= {
        p.name for p in out.iterdir()}
    table = pd.read_csv(out / "requirements.csv")
    assert table.bound.iloc[0] == "joint" and table.status.iloc[0] == "optimal"
    assert "Requirement sheet" in (out / "report.html").read_text("utf-8")
    assert main(["requirements", "--report", str(out)]) == 0  # its own: replaced
    (out / "mine.txt").write_text("mine", encoding="utf-8")
    before = (out / "requirements.csv").read_bytes()
    assert main(["requirements", "--report", str(out)]) == 2  # refused before any work
    assert "--report" in capsys.readouterr().err
    assert (out / "requirements.csv").read_bytes() == before


def test_parts_report_holds_the_users_catalogue_and_the_verdicts(tmp_path, capsys):
    out = tmp_path / "parts"
    status = main(["parts", "--config", str(EXAMPLES / "unit.toml"), "--lever-arm", "40 mm",
                   "--catalogue", str(EXAMPLES / "my_parts.toml"), "--report", str(out)])
    assert status == 3  # the range rules out every part: infeasible, the report written
    parts = pd.read_csv(out / "parts.csv")
    assert len(parts) == 15 and parts.part.str.startswith("Example").any()
    assert parts.verdict.str.startswith("cannot: range 528 g needed").all()
    manifest = json.loads((out / "manifest.json").read_text("utf-8"))
    assert [t["name"] for t in manifest["study"]["tables"]] == ["requirements", "parts"]


def test_a_studys_parts_table_takes_the_users_catalogue_beside_the_study(tmp_path):
    shutil.copy(EXAMPLES / "my_parts.toml", tmp_path / "my_parts.toml")
    study_file = tmp_path / "buy.toml"
    study_file.write_text('[study]\ntitle = "Buy"\n\n[[tables]]\nname = "p"\nkind = "parts"\n'
                          'catalogues = ["my_parts.toml"]\nparts = ["ADI ADXL355", "Example '
                          'high-g part (invented figures)"]\n[tables.design]\nlever_arm = '
                          '"150 mm"\n', encoding="utf-8")
    study = load_study(study_file)
    assert study.inputs[0]["path"] == str((tmp_path / "my_parts.toml").resolve())
    table = run_table(study.tables[0])
    assert set(table.part) == {"Example high-g part (invented figures)", "ADI ADXL355"}
    assert table.verdict.notna().all()


@pytest.mark.slow  # a whole command run or more (9-15 s): the full suite's
def test_choose_writes_its_report_and_is_a_study_table_kind(tmp_path, capsys):
    """choose --report writes the designs table it printed; a study's ``choose`` table takes
    the same inputs (a catalogue beside the study, layouts, a housing)."""
    catalogue = good_catalogue(tmp_path)
    out = tmp_path / "order"
    assert main(["choose", "--config", str(EXAMPLES / "order.toml"), "--housing",
                 "100 mm cube", "--no-builtin-catalogue", "--catalogue", str(catalogue),
                 "--layouts", "six", "--report", str(out), "--format", "json"]) == 0
    printed = json.loads(capsys.readouterr().out)["designs"]
    written = pd.read_csv(out / "designs.csv")
    assert len(written) == len(printed) >= 1 and set(written.part) == {"good part"}
    study_file = tmp_path / "buy.toml"
    study_file.write_text('[study]\ntitle = "Buy"\n\n[[tables]]\nname = "d"\nkind = "choose"\n'
                          'catalogues = ["mine.toml"]\nparts = ["good part"]\nlayouts = '
                          '["six"]\nhousing = "100 mm cube"\n[tables.design]\nomega_min = '
                          '"2 rev/s"\nrate_error = "10 deg/s"\nspecific_force = "2 g"\n',
                          encoding="utf-8")
    table = run_table(load_study(study_file).tables[0])
    assert list(table.lever_arm_m) == [row["lever_arm_m"] for row in printed]
