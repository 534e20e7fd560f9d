"""A witness: one legal imperfect unit in one motion state, replayable by anyone.

At a state, the error pattern that moves the estimate of ω_j² furthest one way puts every
error of every accelerometer at a corner of its box, signed like the estimator's gain and
like the term's first-order sensitivity (:func:`corner_errors`; the joint worst case of
:mod:`gfimu_design.physics.joint_worst_case` is its first-order value). The witness is that
imperfect array (positions within η of nominal, axes within ε in each angle) with the
sensor's own errors of each reading at that state, and the rate error it gives through the
exact readings (1) and the nominal array's estimator (:func:`replay`).

The witness is a JSON object (a contract): ``omega_rad_s`` [3], ``specific_force_m_s2`` [3],
``angular_accel_rad_s2`` [3], ``positions_m`` [n][3], ``axes`` [n][3], ``reading_errors_m_s2``
[n], ``component``, ``rate_error_rad_s``; and, to replay without the design, the nominal
``nominal_positions_m`` and ``nominal_axes``.
"""

from __future__ import annotations

import math

import numpy as np

from .array import AccelerometerArray, axis_tangents
from .estimator import SQUARES, LeastSquaresEstimator
from .readings import Motion, force_gradient, specific_force_at

WITNESS_KEYS = ("omega_rad_s", "specific_force_m_s2", "angular_accel_rad_s2", "positions_m",
                "axes", "reading_errors_m_s2", "component", "rate_error_rad_s")
"""The keys of a witness that a replay needs (the contract)."""


def _unit(vectors):
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > 0)


def corner_errors(array: AccelerometerArray, tolerances: dict, noise_sigma: float,
                  sigmas: float, motion: Motion, signs: np.ndarray) -> dict:
    """Per state (N) and accelerometer (n), every error at its tolerance, signed so that its
    first-order change of the reading has the sign ``signs`` (N, n).

    ``tolerances`` by name (bias, scale_factor, cross_axis, misalignment, position; SI);
    noise at ``sigmas``·``noise_sigma``. Keys: dp, dlam, dmu, bias, scale, cross, noise."""
    t = tolerances
    p, e = array.positions, array.axes
    force = specific_force_at(motion, p)
    along = np.sum(force * e, -1)
    t_lam, t_mu, sin_lam = axis_tangents(e)
    gradient = force_gradient(motion, e)
    s = signs
    return {"dp": s[..., None] * t["position"] * _unit(gradient),
            "dlam": s * t["misalignment"] * np.sign(np.sum(force * t_lam, -1)),
            "dmu": s * t["misalignment"] * np.sign(np.sum(force * t_mu, -1)) * (sin_lam > 0),
            "bias": s * t["bias"], "scale": s * t["scale_factor"] * np.sign(along),
            "cross": s[..., None] * t["cross_axis"] * _unit(force - along[..., None] * e),
            "noise": s * sigmas * noise_sigma}


def imperfect_readings(array: AccelerometerArray, motion: Motion, errors: dict):
    """The real unit (8)–(9) and its readings (N, n): exact (1) at its real positions and
    axes, plus the sensor's own errors (bias, scale factor, cross-axis on the force at the
    real position, noise). Returns (real array, exact readings, sensor errors)."""
    real = array.perturbed(errors["dp"], errors["dlam"], errors["dmu"])
    force = specific_force_at(motion, real.positions)
    exact = np.sum(force * real.axes, -1)
    sensor = (errors["bias"] + errors["scale"] * exact + np.sum(errors["cross"] * force, -1)
              + errors["noise"])
    return real, exact, sensor


def make_witness(array: AccelerometerArray, tolerances: dict, noise_sigma: float,
                 sigmas: float, state, component: int) -> dict:
    """The witness at ``state`` (specific force, ω, ω̇; (3,) each) for ``component``: of the
    two corner patterns (lowering and raising the estimate of ω_j²), the one that gives the
    larger rate error."""
    motion = Motion(*(np.asarray(x, dtype=float)[None, :] for x in state))
    gains = LeastSquaresEstimator.for_array(array).rows[SQUARES][component]
    found = []
    for direction in (-1.0, 1.0):
        signs = direction * np.where(gains >= 0, 1.0, -1.0)[None, :]
        errors = corner_errors(array, tolerances, noise_sigma, sigmas, motion, signs)
        real, _, sensor = imperfect_readings(array, motion, errors)
        witness = {"omega_rad_s": motion.omega[0].tolist(),
                   "specific_force_m_s2": motion.specific_force[0].tolist(),
                   "angular_accel_rad_s2": motion.angular_accel[0].tolist(),
                   "positions_m": real.positions[0].tolist(), "axes": real.axes[0].tolist(),
                   "reading_errors_m_s2": sensor[0].tolist(), "component": int(component),
                   "nominal_positions_m": array.positions.tolist(),
                   "nominal_axes": array.axes.tolist()}
        witness["rate_error_rad_s"] = replay(witness)
        found.append(witness)
    return max(found, key=lambda w: w["rate_error_rad_s"])


def replay(witness: dict, nominal: AccelerometerArray | None = None) -> float:
    """The rate error |ω̂_j − |ω_j|| (rad/s) of a witness: exact readings (1) of its
    imperfect array at its state plus its reading errors, through the estimator of the
    nominal array (``nominal``, or the witness's own nominal keys)."""
    if nominal is None:
        nominal = AccelerometerArray(witness["nominal_positions_m"], witness["nominal_axes"])
    motion = Motion(*(np.asarray(witness[key], dtype=float)[None, :] for key in
                      ("specific_force_m_s2", "omega_rad_s", "angular_accel_rad_s2")))
    positions = np.asarray(witness["positions_m"], dtype=float)
    axes = np.asarray(witness["axes"], dtype=float)
    readings = (np.sum(specific_force_at(motion, positions) * axes, -1)[0]
                + np.asarray(witness["reading_errors_m_s2"], dtype=float))
    squares = LeastSquaresEstimator.for_array(nominal).rows[SQUARES] @ readings
    j = int(witness["component"])
    return abs(math.sqrt(max(squares[j], 0.0)) - abs(float(motion.omega[0, j])))
