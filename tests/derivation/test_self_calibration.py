"""A built unit calibrated from its own recording (issue 40 item 1): on recordings simulated
from known units, every estimate lies within 3 of its stated σ of the truth and the stated σ
is the spread's; on a real recording (experiment 1 of the shared MIMU4444 data), the static
poses are found and fit to their noise; what cannot be calibrated from is refused."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from gfimu_design.cli import main
from gfimu_design.derivation.self_calibration import MIN_POSES, _kabsch, calibrate
from gfimu_design.io.unit_files import load_unit
from tests.simulated_recordings import UNIT, recording

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "tests" / "data" / "mimu4444" / "exp1.csv.gz"
EXAMPLE = ROOT / "examples" / "mimu4444.toml"
G = 9.80665


def _scores(seed: int) -> dict[str, np.ndarray]:
    """(estimate − truth)/σ of every parameter of a simulated unit, in the estimate's frame
    (the rotation that best maps the real axes onto the nominal ones; positions about their
    centroid, which no recording fixes), the gyroscopes' axes nominal in the unit's own frame
    (so the turn between the frames, that rotation, is estimated too)."""
    t, readings, gyro, truth = recording(seed)
    rotation = _kabsch(truth["axes"], UNIT.array.axes)
    record = calibrate(t, readings, UNIT, gyro, G)
    axes = truth["axes"] @ rotation.T
    positions = truth["positions"] @ rotation.T
    positions += UNIT.array.positions.mean(axis=0) - positions.mean(axis=0)
    scores: dict[str, list] = {"bias": [], "scale": [], "axis": [], "position": [],
                               "frame": []}
    for row, bias, scale, axis, position in zip(record["accelerometers"], truth["bias"],
                                                 truth["scale"], axes, positions):
        scores["bias"].append((row["bias_m_s2"] - bias) / row["bias_m_s2_sd"])
        scores["scale"].append((row["scale_factor"] - scale) / row["scale_factor_sd"])
        across = np.asarray(row["axis"]) - axis  # the axis's error across it, per dof
        scores["axis"].append(np.linalg.norm(across) / row["misalignment_rad_sd"] / np.sqrt(2))
        scores["position"].extend((np.asarray(row["position_m"]) - position)
                                  / np.asarray(row["position_m_sd"]))
    turn = Rotation.from_matrix(rotation).as_rotvec()  # gyroscopes' frame -> the estimate's
    scores["frame"] = list((np.asarray(record["gyro_frame_rad"]) - turn)
                           / np.asarray(record["gyro_frame_rad_sd"]))
    return {key: np.abs(values) for key, values in scores.items()}


def test_a_simulated_units_static_estimates_lie_within_3_sigma_of_the_truth():
    """One unit, 16 poses of 8 s and 40 s of rotation: of its 72 biases, scale factors and
    axes, at most one outside 3σ (a 99.7 % band)."""
    scores = _scores(3)
    outside = sum(int(np.sum(scores[key] > 3)) for key in ("bias", "scale", "axis"))
    assert outside <= 1, {key: np.round(v, 1) for key, v in scores.items()}


@pytest.mark.slow
def test_the_stated_sigma_is_the_monte_carlo_spread():
    """Six simulated units (each its own errors and noise, the real axes turned about 2 mrad
    from nominal as a whole): the rms of (estimate − truth)/σ within 20 % of 1 for the bias,
    scale factor, axis and position, and ≥ 99 % of them within 3σ; the turn between the
    gyroscopes' frame and the accelerometers' within 3σ (18 components: rms within 40 %)."""
    pooled: dict[str, list] = {"bias": [], "scale": [], "axis": [], "position": [],
                               "frame": []}
    for seed in range(6):
        for key, values in _scores(10 + seed).items():
            pooled[key].extend(values)
    for key, values in pooled.items():
        values = np.asarray(values)
        assert np.mean(values <= 3) >= (0.99 if key != "frame" else 1.0), key
        rms = np.sqrt(np.mean(values**2))
        assert rms == pytest.approx(1.0, abs=0.2 if key != "frame" else 0.4), (key, rms)


@pytest.mark.slow
def test_without_gyroscopes_the_positions_come_from_the_accelerometers_alone():
    """Three simulated units calibrated with no reference rate: the positions estimated with
    every sample's rate, their stated σ the spread of the estimates about the truth (rms
    score within 20 % of 1 over 216 components, ≥ 99 % within 3σ), the truth taken at the
    nominal array's overall size (which no such recording shows, and the output says so)."""
    scores = []
    nominal = UNIT.array.positions - UNIT.array.positions.mean(axis=0)
    for seed in (10, 11, 12):
        t, readings, _, truth = recording(seed)
        record = calibrate(t, readings, UNIT, None, G)
        assert record["positions_estimated"] and "overall size" in record["positions_note"]
        assert record["position_size_from_recording"] is False
        rotation = _kabsch(truth["axes"], UNIT.array.axes)
        real = truth["positions"] @ rotation.T
        real -= real.mean(axis=0)
        real = real * np.sum(nominal**2) / np.sum(real * nominal) + UNIT.array.positions.mean(0)
        for row, position in zip(record["accelerometers"], real):
            scores.extend((np.asarray(row["position_m"]) - position)
                          / np.asarray(row["position_m_sd"]))
    scores = np.abs(scores)
    assert np.mean(scores <= 3) >= 0.99
    assert np.sqrt(np.mean(scores**2)) == pytest.approx(1.0, abs=0.2)


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    out = tmp_path_factory.mktemp("real") / "unit.toml"
    assert main(["calibrate", str(REAL), "--array", str(EXAMPLE), "--out", str(out),
                 "--format", "json"]) == 0
    return out


def test_a_real_recording_is_calibrated_from_its_static_poses(real, capsys):
    """Experiment 1: its 20 poses found; after calibration the poses' residual is about
    0.003 m/s² rms (the goal: at most 0.02), the scale factors within 2 % of 1 (the README:
    1-2 % off nominal), every axis within 1° of nominal; the hand-rotated phase does not fit
    a rigid body at 62.5 Hz, so the positions stay nominal and the output says why."""
    assert main(["calibrate", str(REAL), "--array", str(EXAMPLE), "--format", "json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["poses"] == 20 and record["residual_rms_m_s2"] <= 0.02
    rows = record["accelerometers"]
    assert len(rows) == 24 and all(abs(r["scale_factor"] - 1) < 0.02 for r in rows)
    assert all(r["misalignment_rad"] < np.radians(1.0) for r in rows)
    assert all(r["bias_m_s2_sd"] > 0 and r["misalignment_rad_sd"] > 0 for r in rows)
    assert record["positions_estimated"] is False
    assert "does not fit a rigid body" in record["positions_note"]
    unit = load_unit(real)  # the calibrated unit reads back, its axes the estimates
    np.testing.assert_allclose(unit.array.axes, [r["axis"] for r in rows], atol=1e-11)
    assert unit.columns == load_unit(EXAMPLE).columns


def _write(path: Path, table: pd.DataFrame) -> Path:
    with gzip.open(path, "wt", encoding="utf-8", compresslevel=1) as out:  # fast: a test file
        table.to_csv(out, index=False)
    return path


def test_a_recording_with_no_rotation_is_refused_for_the_positions():
    """Poses joined by slow turns (below 1 rad/s) and no rotating phase: the positions need
    rotation, and the refusal says how much."""
    from gfimu_design.errors import InputError

    t, readings, gyro, _ = recording(5, rotating_s=0.0, turn_s=4.0)
    with pytest.raises(InputError, match="at least 5 s of rotation above 1.0 rad/s"):
        calibrate(t, readings, UNIT, gyro, G)


@pytest.fixture(scope="module")
def table() -> pd.DataFrame:
    return pd.read_csv(REAL)


@pytest.mark.parametrize("edit, says", [
    (lambda d: d[d.t_s < 150], f"at least {MIN_POSES} static poses"),
    (lambda d: d[(d.t_s < 200) | (d.t_s > 210)], "no clock gap"),
    (lambda d: d.assign(imu3_ax_m_s2=d.imu3_ax_m_s2.clip(-5, 5)), "'imu3_ax_m_s2' off its rail"),
    (lambda d: d.drop(columns="imu2_az_m_s2"), "a column 'imu2_az_m_s2'"),
])
def test_a_recording_it_cannot_calibrate_from_is_refused_with_what_is_missing(
        table, tmp_path, capsys, edit, says):
    path = _write(tmp_path / "log.csv.gz", edit(table))
    out = tmp_path / "unit.toml"
    assert main(["calibrate", str(path), "--array", str(EXAMPLE), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert says in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()
