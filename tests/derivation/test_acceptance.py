"""A calibrated unit accepted against its sheet (issue 40 item 2): each line meets, fails
or cannot tell at the stated confidence, from the estimates' own σ; the verdict follows;
the command on the real recording's unit; bad inputs refused before any search."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.acceptance import (
    FAILS,
    MEETS,
    UNKNOWN,
    _judged,
    line_verdicts,
    quantile,
    verdict,
)
from gfimu_design.reporting.acceptance_report import reasons

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "tests" / "data" / "mimu4444" / "exp1.csv.gz"
QUANTILE_RTOL = 1e-9  # closed forms against scipy's χ² quantile


def test_quantiles_are_the_half_normal_rayleigh_and_maxwell_ones():
    assert quantile(1.0, 1, 0.95) == pytest.approx(1.959964, rel=1e-6)
    assert quantile(2.0, 2, 0.95) == pytest.approx(2.0 * math.sqrt(-2 * math.log(0.05)),
                                                    rel=QUANTILE_RTOL)
    assert quantile(1.0, 3, 0.5) == pytest.approx(1.538172, rel=1e-6)


@pytest.mark.parametrize("sigma, limit, expected", [(1e-5, 1e-4, MEETS), (1e-3, 1e-4, FAILS),
                                                     (5e-5, 1e-4, UNKNOWN)])
def test_a_line_meets_fails_or_cannot_tell_and_says_what_would_decide(sigma, limit,
                                                                      expected):
    found = _judged([sigma, sigma / 2], limit, 2, 0.95, "a static phase")
    assert found["verdict"] == expected
    if expected == UNKNOWN:  # 1σ must shrink by the 95 % quantile over the limit
        factor = quantile(sigma, 2, 0.95) / limit
        assert f"a static phase {factor ** 2:.2g}× longer" in found["how"]


def test_lines_a_recording_cannot_decide_are_said_so_and_the_verdict_follows():
    calibration = {"misalignment_rad_sd": [1e-5], "bias_m_s2_sd": [1e-4],
                   "scale_factor_sd": [1e-5], "position_error_m_sd": ["unknown"]}
    sheet = {"misalignment_tol_rad": 1e-4, "position_tol_m": 1e-4, "bias_m_s2": 1e-3,
             "scale_factor": 1e-3, "noise_density_m_s2_per_rthz": 1e-3}
    lines = {line["key"]: line for line in line_verdicts(calibration, sheet, 5e-4, 0.95)}
    assert lines["misalignment_tol_rad"]["verdict"] == MEETS
    assert "positions not estimated" in lines["position_tol_m"]["how"]
    assert lines["bias_m_s2"]["verdict"] == UNKNOWN and "temperature" in lines["bias_m_s2"]["how"]
    assert lines["noise_density_m_s2_per_rthz"]["verdict"] == MEETS
    unknown = {line["key"]: line for line in line_verdicts(calibration, sheet, float("nan"),
                                                            0.95)}
    assert unknown["noise_density_m_s2_per_rthz"]["verdict"] == UNKNOWN  # never invented
    assert verdict(list(lines.values()), 0.5, 0.4, 1.0) == "cannot tell"  # η undecided
    lines["position_tol_m"]["verdict"] = MEETS
    assert verdict(list(lines.values()), 0.5, 0.4, 1.0) == "accepted"
    assert verdict(list(lines.values()), 1.2, 0.9, 1.0) == "cannot tell"  # bound above Δω*
    assert verdict(list(lines.values()), 1.2, 1.1, 1.0) == "rejected"  # a witness above it


def test_positions_estimated_without_a_reference_rate_cannot_tell_eta():
    """Their σ leaves out the array's overall size (taken as nominal): η is not judged from
    it, however small it is."""
    calibration = {"misalignment_rad_sd": [1e-6], "position_error_m_sd": [1e-9]}
    sheet = {"position_tol_m": 1e-4}
    told = line_verdicts(calibration, sheet, 1e-4, 0.95)[0]
    assert told["verdict"] == MEETS
    calibration["position_size_from_recording"] = [0.0]
    untold = line_verdicts(calibration, sheet, 1e-4, 0.95)[0]
    assert untold["verdict"] == UNKNOWN and "overall size" in untold["how"]


@pytest.fixture(scope="module")
def unit_and_sheet(tmp_path_factory):
    folder = tmp_path_factory.mktemp("accept")
    unit, sheet = folder / "unit.toml", folder / "sheet.json"
    assert main(["calibrate", str(REAL), "--array", str(ROOT / "examples" / "mimu4444.toml"),
                 "--out", str(unit)]) == 0
    return unit, sheet


@pytest.mark.slow
def test_the_real_unit_against_a_sheet(unit_and_sheet, capsys, tmp_path):
    """Experiment 1's unit against a sheet at its own size (13.4 mm, 60 °/s at 5 to 7 rev/s):
    its ε meets, its noise (IMU 4's noisy axis, 2.2 mg/√Hz) fails, η cannot be told (the
    positions were not estimated): rejected, exit 3, with its certified bound; the report
    leads with that verdict and its reasons, and fits the page in Chromium."""
    unit, sheet = unit_and_sheet
    assert main(["requirements", "--lever-arm", "13.4 mm",
                 "--rate-error", "60 deg/s", "--omega-min", "5 rev/s", "--omega-max",
                 "7 rev/s", "--format", "json"]) == 0
    sheet.write_text(capsys.readouterr().out, encoding="utf-8")
    report = tmp_path / "report"
    assert main(["accept", str(unit), "--sheet", str(sheet), "--format", "json",
                 "--report", str(report)]) == 3
    _check_report(report)
    record = json.loads(capsys.readouterr().out)
    lines = {line["key"]: line["verdict"] for line in record["lines"]}
    assert record["verdict"] == "rejected"
    assert record["confidence"] == pytest.approx(0.95, rel=1e-12)  # "95 %" parsed
    assert lines["misalignment_tol_rad"] == MEETS and lines["position_tol_m"] == UNKNOWN
    assert lines["noise_density_m_s2_per_rthz"] == FAILS
    assert record["certified_upper_rad_s"] >= record["witness_rate_error_rad_s"] > 0


def _check_report(report: Path) -> None:
    """The accept report: the verdict and its reasons first, every line in lines.csv, and
    nothing overflowing at 1280 px or on A4 in Chromium."""
    from tests.reporting.test_browser import A4_PRINTABLE_PX, CHROMIUM, overflowing

    assert sorted(path.name for path in report.iterdir()) == [
        "lines.csv", "manifest.json", "report.html"]
    page = (report / "report.html").read_text(encoding="utf-8")
    lead = page[page.index('<p class="lead">'):page.index("</p>", page.index('class="lead"'))]
    assert "Rejected at 95 % confidence: fails on noise density;" in lead
    assert "the recording cannot tell residual position error η" in lead
    assert page.index('class="lead"') < page.index("<h2>The sheet, line by line</h2>")
    assert "e+0" not in page  # figures as a datasheet prints them
    assert len(pd.read_csv(report / "lines.csv")) == 7
    if CHROMIUM is not None:
        for width, printed in ((1280, False), (A4_PRINTABLE_PX + 15, True)):
            assert overflowing(report / "report.html", report.parent, width, printed) == "none"


def test_the_verdict_sentence_names_what_fails_what_is_untold_and_the_bound():
    record = {"verdict": "cannot tell", "confidence": 0.9, "certified_upper_rad_s": 0.01,
              "witness_rate_error_rad_s": 0.005, "rate_error_rad_s": 0.02}
    lines = [{"key": "position_tol_m", "verdict": UNKNOWN},
             {"key": "misalignment_tol_rad", "verdict": MEETS},
             {"key": "bias_m_s2", "verdict": UNKNOWN}]
    said = reasons(record, lines, {"position_tol_m": "η", "misalignment_tol_rad": "ε",
                                   "bias_m_s2": "bias"})
    assert said == ("Cannot tell at 90 % confidence: the recording cannot tell η; certified "
                    "worst rate error 0.573 °/s (a unit like it reaches 0.286 °/s) against "
                    "Δω* 1.15 °/s. Left to the parts' datasheets: bias.")


def test_a_report_folder_of_user_files_is_refused_before_any_work(unit_and_sheet, capsys,
                                                                  tmp_path):
    unit, sheet = unit_and_sheet
    sheet.write_text(json.dumps({"sheet": []}), encoding="utf-8")
    (tmp_path / "mine.txt").write_text("a user's file", encoding="utf-8")
    assert main(["accept", str(unit), "--sheet", str(sheet), "--report", str(tmp_path)]) == 2
    assert "--report" in capsys.readouterr().err  # refused before the sheet is even read
    assert [path.name for path in tmp_path.iterdir()] == ["mine.txt"]


@pytest.mark.parametrize("argv, says", [
    (["--confidence", "120 %"], "--confidence"),
    (["--sheet", "README.md"], "sheet"),
])
def test_bad_inputs_are_refused_before_any_search(unit_and_sheet, capsys, argv, says):
    unit, sheet = unit_and_sheet
    sheet.write_text(json.dumps({"sheet": []}), encoding="utf-8")
    assert main(["accept", str(unit), "--sheet", str(sheet), *argv]) == 2
    assert says in capsys.readouterr().err


def test_a_unit_never_calibrated_is_refused(capsys, tmp_path):
    sheet = tmp_path / "sheet.json"
    sheet.write_text("{}", encoding="utf-8")
    assert main(["accept", str(ROOT / "examples" / "mimu4444.toml"), "--sheet",
                 str(sheet)]) == 2
    assert "calibrate --out" in capsys.readouterr().err
