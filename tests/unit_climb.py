"""An independent search of real units' worst cases, for tests: motion states drawn, then
climbed from by shrinking random steps over every part of the state (W0, ω, ω̇, and the
noise at k·σ signed along or against each estimator gain), each through the exact readings
(1) of the unit (gfimu_design.physics.witness.imperfect_readings) and the nominal estimator,
none through the quadratic forms the certified search (gfimu_design.physics.
unit_worst_case) works on. Every state it tries is legal, so what it finds is a lower bound
of each unit's worst case."""

from __future__ import annotations

import numpy as np

from gfimu_design.physics.estimator import SQUARES, LeastSquaresEstimator
from gfimu_design.physics.readings import Motion
from gfimu_design.physics.witness import imperfect_readings


def _sphere(angles):
    theta, phi = angles[..., 0], angles[..., 1]
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                     np.cos(theta)], -1)


def states(x, j, omega_min, envelope) -> Motion:
    """Motion states from any parameters x (N, 7): a smooth map onto the rates with |ω_j| ≥
    ω* and |ω| ≤ Ω (a search over x never leaves them), W0 and ω̇ on their spheres (where a
    reading's change, linear in them, is largest)."""
    w = omega_min + (envelope.omega_max - omega_min) * np.sin(x[:, 0]) ** 2
    radius = np.sqrt(np.maximum(envelope.omega_max**2 - w * w, 0.0)) * np.sin(x[:, 1]) ** 2
    omega = np.zeros((len(x), 3))
    omega[:, j] = w
    omega[:, (j + 1) % 3] = radius * np.cos(x[:, 2])
    omega[:, (j + 2) % 3] = radius * np.sin(x[:, 2])
    return Motion(envelope.specific_force * _sphere(x[:, 3:5]), omega,
                  envelope.angular_accel * _sphere(x[:, 5:7]))


def worst_errors(array, envelope, omega_min, errors, noise_k_sigma, rng, draws=2000,
                 climbers=6, trials=24, rounds=50) -> np.ndarray:
    """The largest rate error found for each of the units ``errors`` (keys dp, tilt, bias,
    scale, cross; leading axis U): ``draws`` states per unit, component and noise sign,
    then ``climbers`` of the best climbing ``rounds`` rounds of ``trials`` steps each."""
    rows = LeastSquaresEstimator.for_array(array).rows[SQUARES]
    units = len(errors["bias"])

    def rate_errors(x, j, direction):  # x (U, M, 7)
        count = x.shape[1]
        motion = states(x.reshape(-1, 7), j, omega_min, envelope)
        each = {key: np.repeat(value, count, 0) for key, value in errors.items()}
        each["noise"] = np.broadcast_to(direction * noise_k_sigma * np.where(
            rows[j] >= 0, 1.0, -1.0), (units * count, array.size))
        _, true, sensor = imperfect_readings(array, motion, each)
        squares = np.sum((true + sensor) * rows[j], -1)
        return np.abs(np.sqrt(np.maximum(squares, 0.0))
                      - motion.omega[:, j]).reshape(units, count)

    best = np.zeros(units)
    every = np.arange(units)[:, None]
    for j in range(3):
        for direction in (-1.0, 1.0):
            x = rng.uniform(0.0, 2.0 * np.pi, (units, draws, 7))
            values = rate_errors(x, j, direction)
            top = np.argsort(values, 1)[:, -climbers:]
            x, values = x[every, top], values[every, top]
            for step in np.geomspace(0.3, 1e-6, rounds):
                trial = (np.repeat(x, trials, 1)
                         + step * rng.normal(size=(units, climbers * trials, 7)))
                found = rate_errors(trial, j, direction).reshape(units, climbers, trials)
                pick = np.argmax(found, -1)
                gained = np.take_along_axis(found, pick[..., None], -1)[..., 0]
                moved = np.take_along_axis(trial.reshape(units, climbers, trials, 7),
                                           pick[..., None, None], 2)[:, :, 0]
                better = gained > values
                x[better], values[better] = moved[better], gained[better]
            best = np.maximum(best, values.max(1))
    return best
