"""Recordings of a known unit, for testing its calibration (issue 40): the shared MIMU4444
array (examples/mimu4444.toml) with random errors, held in POSES orientations and then
rotated smoothly, its accelerometers and gyroscopes read with the shared recordings' noise
(0.04 m/s² and 0.005 rad/s per sample at 62.5 Hz)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from gfimu_design.io.unit_files import load_unit

UNIT = load_unit(Path(__file__).resolve().parents[1] / "examples" / "mimu4444.toml")
RATE_HZ = 62.5
G = 9.80665
ACCEL_NOISE = 0.04
GYRO_NOISE = 0.005


def truth(seed: int) -> dict:
    """A unit's real errors: bias ±0.3 m/s², scale 1 ± 1 %, axes off by about 0.5°,
    positions off by about 0.5 mm (each accelerometer its own)."""
    rng = np.random.default_rng(seed)
    n = UNIT.array.size
    axes = UNIT.array.axes + rng.normal(scale=0.009, size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    return {"bias": rng.uniform(-0.3, 0.3, n), "scale": 1 + rng.uniform(-0.01, 0.01, n),
            "axes": axes, "positions": UNIT.array.positions + rng.normal(scale=5e-4,
                                                                        size=(n, 3))}


def _rates(seconds: float, rng) -> np.ndarray:
    """A smooth hand-like rotation: each component a sum of sinusoids, |ω| up to ~20 rad/s
    and |ω̇| below ~150 rad/s²."""
    t = np.arange(int(seconds * RATE_HZ)) / RATE_HZ
    out = np.zeros((len(t), 3))
    for c in range(3):
        for _ in range(3):
            f, a, ph = rng.uniform(0.1, 0.6), rng.uniform(2, 6), rng.uniform(0, 2 * np.pi)
            out[:, c] += a * np.sin(2 * np.pi * f * t + ph)
    return out


def recording(seed: int, poses: int = 16, pose_s: float = 8.0, rotating_s: float = 40.0,
              turn_s: float = 2.0):
    """(t, accelerometer readings, gyroscope readings, truth) of a unit held still in
    ``poses`` random orientations (with ``turn_s`` turns between, at a steady rate), then
    rotated for ``rotating_s`` about its origin."""
    rng = np.random.default_rng(seed)
    unit = truth(seed)
    orientations = Rotation.random(poses, random_state=seed)
    segments_w, segments_g = [], []
    gravity_world = np.array([0.0, 0.0, -G])
    for k in range(poses):
        still = int(pose_s * RATE_HZ)
        segments_w.append(np.zeros((still, 3)))
        segments_g.append(np.tile(orientations[k].inv().apply(gravity_world), (still, 1)))
        if k + 1 < poses:  # a steady turn to the next pose
            turn = int(turn_s * RATE_HZ)
            step = (orientations[k].inv() * orientations[k + 1]).as_rotvec() / turn_s
            s = np.linspace(0, 1, turn)
            segments_w.append(np.tile(step, (turn, 1)))
            segments_g.append(np.array([(orientations[k] * Rotation.from_rotvec(
                step * turn_s * x)).inv().apply(gravity_world) for x in s]))
    w = _rates(rotating_s, rng)
    attitude = orientations[-1]
    moving_g = []
    for row in w:
        moving_g.append(attitude.inv().apply(gravity_world))
        attitude = attitude * Rotation.from_rotvec(row / RATE_HZ)
    omega = np.vstack([*segments_w, w])
    gravity = np.vstack([*segments_g, np.array(moving_g).reshape(-1, 3)])
    t = np.arange(len(omega)) / RATE_HZ
    alpha = np.gradient(omega, t, axis=0)
    force = -gravity[:, None, :] + np.cross(alpha[:, None, :], unit["positions"][None]) + \
        np.cross(omega[:, None, :], np.cross(omega[:, None, :], unit["positions"][None]))
    readings = (unit["scale"] * np.einsum("tic,ic->ti", force, unit["axes"]) + unit["bias"]
                + rng.normal(scale=ACCEL_NOISE, size=(len(t), UNIT.array.size)))
    gyro = omega @ UNIT.gyro_axes.T + rng.normal(scale=GYRO_NOISE, size=(len(t),
                                                                         len(UNIT.gyro_axes)))
    return t, readings, gyro, unit
