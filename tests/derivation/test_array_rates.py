"""The rate from a built unit's accelerometers alone (issue 40 item 3): where the recording
fits the model (simulated), ≥ 95 % of the rotating samples lie inside the predicted 3σ band
once the unit is calibrated; on the real recording, the command says where the gyroscopes
saturate and that the accelerometers go on there."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.array_rates import array_rates
from gfimu_design.derivation.self_calibration import calibrate
from gfimu_design.physics.array import AccelerometerArray
from tests.simulated_recordings import UNIT, recording

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "tests" / "data" / "mimu4444" / "exp1.csv.gz"


def test_a_calibrated_simulated_unit_stays_inside_its_predicted_band():
    """Seed 7 (16 poses, 40 s of rotation): calibrated, 97.9 % of the rotating samples inside
    the 3σ band (the noise carried through the estimator), against 84 % with its nominal
    geometry and no correction; the goal is 95 %. The rigid-body fit: 98.9 % inside its own
    band, its median error 0.15 rad/s against the estimator's 0.67."""
    t, readings, gyro, _ = recording(7)
    rows = calibrate(t, readings, UNIT, gyro, 9.80665)["accelerometers"]
    array = AccelerometerArray(np.array([r["position_m"] for r in rows]),
                               np.array([r["axis"] for r in rows]))
    calibration = {key: [r[key] for r in rows] for key in ("bias_m_s2", "scale_factor")}
    calibrated = array_rates(t, readings, dataclasses.replace(UNIT, array=array), gyro,
                             calibration)["summary"]
    nominal = array_rates(t, readings, UNIT, gyro, {})["summary"]
    assert calibrated["inside_band_fraction"] >= 0.95
    assert calibrated["error_median_rad_s"] < nominal["error_median_rad_s"]
    assert calibrated["compared_samples"] > 3000 and calibrated["saturated_samples"] == 0
    assert calibrated["rigid_inside_band_fraction"] >= 0.95
    assert calibrated["rigid_error_median_rad_s"] < 0.5 * calibrated["error_median_rad_s"]


@pytest.mark.slow
def test_on_the_real_recording_the_accelerometers_go_on_where_the_gyroscopes_saturate(
        tmp_path, capsys):
    """Experiment 1, calibrated from itself: about a thousand samples have a gyroscope at its
    ±2000 °/s rail, and there the accelerometers' rate goes on beyond it (median above
    34.9 rad/s); the samples and the report are written. The estimator's agreement with the
    gyroscopes below saturation is poor (median error 5.5 rad/s, 29 % inside its band); the
    rigid-body fit's is 0.90 rad/s, 95.7 % inside its own band (the goal: 95 %)."""
    unit = tmp_path / "unit.toml"
    assert main(["calibrate", str(REAL), "--array", str(ROOT / "examples" / "mimu4444.toml"),
                 "--out", str(unit)]) == 0
    capsys.readouterr()
    out, report = tmp_path / "rates.csv", tmp_path / "report"
    assert main(["rates", str(REAL), "--array", str(unit), "--out", str(out), "--report",
                 str(report), "--format", "json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert 500 < summary["saturated_samples"] < 5000
    assert summary["median_rate_while_saturated_rad_s"] > np.radians(2000)
    assert summary["compared_samples"] > 5000
    assert summary["rigid_inside_band_fraction"] >= 0.95
    assert summary["rigid_error_median_rad_s"] < 0.25 * summary["error_median_rad_s"]
    assert summary["rigid_median_rate_while_saturated_rad_s"] > np.radians(2000)
    samples = pd.read_csv(out)
    assert len(samples) == summary["samples"] and samples.saturated.sum() == \
        summary["saturated_samples"]
    page = (report / "report.html").read_text("utf-8")
    assert "<svg" in page and "samples where a gyroscope saturates" in page
