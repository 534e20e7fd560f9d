"""A calibration plan (issue 40 item 4): for a sheet and a bench, the poses, their durations
and the rotation that bring every estimate's uncertainty within the sheet's ε and η, and the
recording time they need — from the Fisher information of the estimation
:mod:`gfimu_design.derivation.self_calibration` performs, not from a table.

**Static poses.** POSE_DIRECTIONS: gravity along the six faces and six edges of a cube (12
poses). With N samples a pose, each pose mean has variance σ_a²/N; the joint fit's
covariance (:func:`~gfimu_design.derivation.self_calibration.static_covariance`) gives each
axis's 1σ across it, which falls as 1/√N. The pose duration is the N at which the largest
CONFIDENCE quantile of an axis error (Rayleigh) is ε.

**Rotation.** A rate table turning at ω about each of ROTATION_AXES in turn (ω̇ = 0: the
phase fits a rigid body), T seconds each: the positions' information is
``Σ_axes N·D_kᵀ P D_k / σ_a²`` (the rows m_iᵀ[ω]×² of the position fit, f(0) projected out),
its inverse their covariance; T is the time at which the largest CONFIDENCE quantile of a
position error (Maxwell) is η — over the position changes that some motion shows in the readings
(:func:`observable`: those none shows change no rate estimate either). A turn about x, y and
z alone is not enough: an
accelerometer along x turning about any of them senses only the x component of its own
position (``m_iᵀ[ω]×²p = ω²((m·d)(d·p) − m·p)``), so the body diagonals are turned about
too; an array whose observable positions these rotations leave unobserved is refused.
"""

from __future__ import annotations

import math

import numpy as np

from .acceptance import quantile
from .self_calibration import MIN_POSE_S, POSE_TRIM_S, _cross, static_covariance

POSE_DIRECTIONS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1],
                            [0, 0, -1], [1, 1, 0], [1, -1, 0], [1, 0, 1], [1, 0, -1],
                            [0, 1, 1], [0, 1, -1]], dtype=float)
POSE_DIRECTIONS /= np.linalg.norm(POSE_DIRECTIONS, axis=1, keepdims=True)
ROTATION_AXES = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, -1, 1], [-1, 1, 1],
                          [1, 1, -1]], dtype=float)
ROTATION_AXES /= np.linalg.norm(ROTATION_AXES, axis=1, keepdims=True)
OBSERVABLE_RTOL = 1e-9
GAUGE_RTOL = 1e-3
SHORTEST_POSE_S = MIN_POSE_S + 2 * POSE_TRIM_S + 1.0
"""No pose shorter than calibrate finds and uses (its trims) with a second to spare."""


def pose_seconds(array, sigma_a: float, rate_hz: float, epsilon: float, confidence: float,
                 gravity: float = 9.80665) -> tuple[float, float]:
    """(the seconds each pose needs, the largest axis-error quantile it then reaches)."""
    m, g = array.axes, POSE_DIRECTIONS * gravity
    covariance = static_covariance(m, g, variance=np.full(len(m), sigma_a**2))  # N = 1
    worst = 0.0
    for axis, cov in zip(m, covariance):
        across = np.eye(3) - np.outer(axis, axis)
        worst = max(worst, math.sqrt(np.linalg.eigvalsh(across @ cov[:3, :3] @ across).max()))
    samples = (quantile(worst, 2, confidence) / epsilon) ** 2
    seconds = max(samples / rate_hz, SHORTEST_POSE_S)
    reached = quantile(worst / math.sqrt(seconds * rate_hz), 2, confidence)
    return seconds, reached


def _information(m: np.ndarray, turns) -> np.ndarray:
    """The positions' information (3n, 3n) of one sample at each matrix K of ``turns``
    (the rows m_iᵀK, f(0) projected out), for unit noise."""
    n = len(m)
    projector = np.eye(n) - m @ np.linalg.pinv(m)
    information = np.zeros((3 * n, 3 * n))
    for turn in turns:
        design = np.zeros((n, 3 * n))
        for i in range(n):
            design[i, 3 * i:3 * i + 3] = m[i] @ turn
        projected = projector @ design
        information += projected.T @ projected
    return information


def observable(m: np.ndarray) -> np.ndarray:
    """An orthonormal basis (3n, r) of the position changes some rigid motion shows in the
    readings (K over every 3×3 matrix): the rest (a common translation; a common shift of
    the accelerometers that share an axis direction, absorbed by the specific force along
    it) changes no reading, nor the rate; directions GAUGE_RTOL weaker than the strongest
    are counted with them."""
    basis = [np.outer(a, b) for a in np.eye(3) for b in np.eye(3)]
    values, vectors = np.linalg.eigh(_information(m, basis))
    return vectors[:, values > GAUGE_RTOL * values[-1]]


def rotation_seconds(array, sigma_a: float, rate_hz: float, omega: float, eta: float,
                     confidence: float) -> tuple[float, float]:
    """(the seconds of rotation about each of ROTATION_AXES, the largest position-error
    quantile then, over the observable positions); InputError where the turns leave an
    observable position unobserved."""
    from ..errors import InputError

    m, n = array.axes, array.size
    turns = [(_cross(omega * a[None, :]) @ _cross(omega * a[None, :]))[0]
             for a in ROTATION_AXES]
    basis = observable(m)
    reduced = basis.T @ _information(m, turns) @ basis / sigma_a**2
    values = np.linalg.eigvalsh(reduced)
    if values[0] < OBSERVABLE_RTOL * values[-1]:
        raise InputError("array", "an array whose positions a rate table's turns observe",
                         f"{int(np.sum(values < OBSERVABLE_RTOL * values[-1]))} directions "
                         "unobserved")
    covariance = basis @ np.linalg.inv(reduced) @ basis.T  # one sample about each axis
    worst = max(math.sqrt(max(np.linalg.eigvalsh(
        covariance[3 * i:3 * i + 3, 3 * i:3 * i + 3]).max(), 0.0)) for i in range(n))
    samples = (quantile(worst, 3, confidence) / eta) ** 2
    seconds = max(samples / rate_hz, 1.0)
    return seconds, quantile(worst / math.sqrt(seconds * rate_hz), 3, confidence)


def plan(array, sigma_a: float, rate_hz: float, omega: float, epsilon: float, eta: float,
         confidence: float) -> dict:
    """The plan (module docstring): ``poses`` and ``pose_s``, ``rotation_rad_s``,
    ``rotation_axes`` and ``rotation_s_per_axis``, ``recording_s`` (the poses and rotations,
    handling between them not counted), and the ε and η reached at ``confidence``."""
    pose_s, reached_epsilon = pose_seconds(array, sigma_a, rate_hz, epsilon, confidence)
    rotation_s, reached_eta = rotation_seconds(array, sigma_a, rate_hz, omega, eta,
                                               confidence)
    return {"poses": len(POSE_DIRECTIONS), "pose_directions": POSE_DIRECTIONS.tolist(),
            "pose_s": pose_s, "rotation_rad_s": omega,
            "rotation_axes": ROTATION_AXES.tolist(), "rotation_s_per_axis": rotation_s,
            "recording_s": len(POSE_DIRECTIONS) * pose_s + len(ROTATION_AXES) * rotation_s,
            "misalignment_reached_rad": reached_epsilon, "position_reached_m": reached_eta,
            "confidence": confidence}
