"""The reading model (1) of an accelerometer array, vectorised over motion states.

::

    (1)  A_i = (W0, e_i) + ([ω̇, p_i], e_i) + (ω, e_i)·(ω, p_i) − (p_i, e_i)·ω² + ΔA_i

``W0`` is the specific force at the frame origin O, ``ω`` and ``ω̇`` the absolute angular
velocity and acceleration of the block. Equivalently ``A_i = (a(p_i), e_i) + ΔA_i`` with
``a(p) = W0 + [ω̇, p] + [ω, [ω, p]]`` the specific force at the point ``p``.

A :class:`Motion` holds N states as (N, 3) arrays in SI units; :func:`readings` returns the
(N, n) readings of an n-accelerometer array, or (N, n) readings of N different real units
when the array has a batch axis (N, n, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .array import AccelerometerArray


@dataclass(frozen=True)
class Motion:
    """N motion states: specific force at O (m/s²), rate (rad/s), angular acceleration (rad/s²)."""

    specific_force: np.ndarray
    omega: np.ndarray
    angular_accel: np.ndarray

    def __post_init__(self):
        for name in ("specific_force", "omega", "angular_accel"):
            value = np.atleast_2d(np.asarray(getattr(self, name), dtype=float))
            object.__setattr__(self, name, value)

    @classmethod
    def rotation(cls, omega, specific_force=(0.0, 0.0, 0.0)) -> Motion:
        """Steady rotation (ω̇ = 0) at rates ``omega`` (N, 3) with a common specific force."""
        omega = np.atleast_2d(np.asarray(omega, dtype=float))
        force = np.broadcast_to(np.asarray(specific_force, dtype=float), omega.shape)
        return cls(force, omega, np.zeros_like(omega))


def point_force(specific_force, omega, angular_accel, positions) -> np.ndarray:
    """The specific force ``a(p) = W0 + [ω̇, p] + [ω, [ω, p]]`` of (1) at the point p: every
    argument a vector (..., 3), broadcast against the others."""
    return specific_force + np.cross(angular_accel, positions) + np.cross(
        omega, np.cross(omega, positions))


def axis_gradient(omega, angular_accel, axes) -> np.ndarray:
    """``k_e = Kᵀe = [ω, [ω, e]] − [ω̇, e]`` of the axis e, arguments (..., 3) broadcast: with
    ``K = [ω̇]× + ωωᵀ − ω²I``, a(p + δp) = a(p) + K·δp exactly (a is affine in p), so a
    position error δp moves the reading ``(a(p), e)`` by ``(k_e, δp)``."""
    return np.cross(omega, np.cross(omega, axes)) - np.cross(angular_accel, axes)


def specific_force_at(motion: Motion, positions) -> np.ndarray:
    """:func:`point_force` at ``positions`` (n, 3), or one set per state (N, n, 3), in each of
    the N states: (N, n, 3)."""
    return point_force(motion.specific_force[:, None, :], motion.omega[:, None, :],
                       motion.angular_accel[:, None, :], positions)


def force_gradient(motion: Motion, axes) -> np.ndarray:
    """:func:`axis_gradient` of each axis (n, 3) in each of the N states: (N, n, 3)."""
    return axis_gradient(motion.omega[:, None, :], motion.angular_accel[:, None, :], axes)


def _project(vectors: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """(N, n) dot products of N vectors (N, 3) with n directions (n, 3) or (N, n, 3)."""
    if directions.ndim == 2:
        return vectors @ directions.T
    return np.einsum("kj,kij->ki", vectors, directions)


def readings(array: AccelerometerArray, motion: Motion, sensor_errors=0.0) -> np.ndarray:
    """The readings (1) of every accelerometer in every motion state, shape (N, n).

    ``sensor_errors`` (broadcast to (N, n)) is the reading error ΔA_i added to each reading.
    """
    p, e = array.positions, array.axes
    omega = motion.omega
    p_cross_e = np.cross(p, e)
    p_dot_e = np.sum(p * e, axis=-1)
    omega_sq = np.sum(omega * omega, axis=-1, keepdims=True)
    return (
        _project(motion.specific_force, e)
        + _project(motion.angular_accel, p_cross_e)  # ([ω̇, p], e) = (ω̇, [p, e])
        + _project(omega, e) * _project(omega, p)
        - p_dot_e * omega_sq
        + sensor_errors
    )
