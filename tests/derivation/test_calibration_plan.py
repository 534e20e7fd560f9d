"""A calibration plan (issue 40 item 4): the poses and the rotation that bring every
estimate's uncertainty within a sheet's ε and η, from the estimation's Fisher information;
it reaches its targets, scales as 1/√time, observes what can be observed, agrees with the
calibration's own stated σ, and becomes a route file the buyer's path reads."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.calibration_plan import (
    SHORTEST_POSE_S,
    observable,
    plan,
    rotation_seconds,
)
from gfimu_design.derivation.self_calibration import calibrate
from gfimu_design.io.calibration_routes import load_routes
from gfimu_design.physics.builtin_layouts import layout
from tests.simulated_recordings import ACCEL_NOISE, UNIT, recording

ROOT = Path(__file__).resolve().parents[2]
EXACT = 1e-9  # closed-form scalings of one covariance


def test_the_plan_reaches_its_targets_and_time_scales_as_the_square():
    found = plan(UNIT.array, 0.035, 62.5, 10.0, 1e-4, 5e-6, 0.95)
    assert found["misalignment_reached_rad"] <= 1e-4 * (1 + EXACT)
    assert found["position_reached_m"] <= 5e-6 * (1 + EXACT)
    halved = plan(UNIT.array, 0.035, 62.5, 10.0, 5e-5, 2.5e-6, 0.95)
    assert halved["pose_s"] == pytest.approx(4 * found["pose_s"], rel=EXACT)
    assert halved["rotation_s_per_axis"] == pytest.approx(4 * found["rotation_s_per_axis"],
                                                          rel=EXACT)
    assert found["recording_s"] == pytest.approx(12 * found["pose_s"]
                                                 + 7 * found["rotation_s_per_axis"], rel=EXACT)
    loose = plan(UNIT.array, 0.035, 62.5, 10.0, 1e-1, 1e-1, 0.95)
    assert loose["pose_s"] == SHORTEST_POSE_S  # never shorter than calibrate can use


@pytest.mark.parametrize("name, size, seen", [("six", 6, 9), ("tetrahedron", 12, None)])
def test_what_no_motion_shows_is_left_out(name, size, seen):
    """A common shift of the accelerometers that share an axis direction is absorbed by the
    specific force along it: the six-unit's three pairs leave 9 of its 18 position
    coordinates unseen by any motion (a common translation among them)."""
    array = layout(name, 0.1)
    basis = observable(array.axes)
    assert basis.shape[0] == 3 * size
    if seen is not None:
        assert basis.shape[1] == seen
    assert rotation_seconds(array, 1e-3, 100.0, 10.0, 1e-5, 0.95)[1] <= 1e-5 * (1 + EXACT)


def test_the_plans_static_prediction_is_the_calibrations_own_sigma():
    """A simulated unit calibrated from 16 poses of 8 s: the plan's Fisher information for
    those poses (their gravity directions, N samples at the recording's noise) gives the
    axes' 1σ the calibration states, within 20 % (medians over the 24: each stated σ comes
    from its own 16 residuals, and their largest is biased up by about 40 %)."""
    from gfimu_design.derivation.self_calibration import (
        reference_rate,
        static_covariance,
        static_fit,
        still_runs,
    )

    t, readings, gyro, _ = recording(3)
    runs = still_runs(t, readings, reference_rate(gyro, UNIT.gyro_axes, np.inf)[0])
    fit = static_fit(np.array([readings[r].mean(axis=0) for r in runs]), UNIT.array.axes,
                     9.80665)
    samples = np.mean([r.stop - r.start for r in runs])
    planned = static_covariance(fit.m, fit.gravity,
                                variance=np.full(len(fit.m), ACCEL_NOISE**2 / samples))
    stated = calibrate(t, readings, UNIT, gyro, 9.80665)["accelerometers"]
    worst = []
    for axis, cov in zip(fit.m / np.linalg.norm(fit.m, axis=1, keepdims=True), planned):
        across = np.eye(3) - np.outer(axis, axis)
        worst.append(np.sqrt(np.linalg.eigvalsh(across @ cov[:3, :3] @ across).max()))
    assert np.median(worst) == pytest.approx(
        np.median([r["misalignment_rad_sd"] for r in stated]), rel=0.2)


def test_the_plan_is_a_route_parts_and_choose_read(tmp_path, capsys):
    sheet = tmp_path / "sheet.json"
    sheet.write_text(json.dumps({
        "sheet": [{"key": "misalignment_tol_rad", "value_si": 1e-4},
                  {"key": "position_tol_m", "value_si": 2e-5}],
        **dict.fromkeys(("omega_min_rad_s", "rate_error_rad_s", "specific_force_m_s2",
                         "omega_max_rad_s", "angular_accel_rad_s2", "noise_bandwidth_hz",
                         "noise_sigmas"), 1.0)}), encoding="utf-8")
    out = tmp_path / "plan.toml"
    unit = ROOT / "examples" / "mimu4444.toml"
    assert main(["plan", "--sheet", str(sheet), "--array", str(unit), "--noise-density",
                 "6 mm/s^2/rtHz", "--out", str(out), "--format", "json"]) == 0
    found = json.loads(capsys.readouterr().out)
    (route,) = load_routes([out], builtin=False).routes
    assert route.misalignment.value == pytest.approx(found["misalignment_reached_rad"],
                                                     rel=1e-5)
    assert route.position.value == pytest.approx(found["position_reached_m"], rel=1e-5)
    assert found["misalignment_reached_rad"] <= 1e-4 and found["position_reached_m"] <= 2e-5
    assert main(["plan", "--sheet", str(sheet), "--array", str(unit)]) == 2  # no noise given
    assert "--noise-density" in capsys.readouterr().err
