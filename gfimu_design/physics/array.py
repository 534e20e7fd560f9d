"""The accelerometer array: where each accelerometer sits and what it senses.

Accelerometer ``i`` sits at radius vector ``p_i`` of the block frame XYZ and senses along the
unit vector (paper, notation)::

    e_i = (sin λ_i · cos μ_i,  cos λ_i,  sin λ_i · sin μ_i)

λ is measured from the Y axis; μ turns in the XZ plane from X towards Z. The installation
(residual calibration) errors (8)–(9) move a real unit's positions by ``δp`` and its angles
by ``δλ, δμ``; :meth:`AccelerometerArray.perturbed` applies them exactly, not linearised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .checks import positive

UNIT_AXIS_RTOL = 1e-9


def axes_from_angles(lam: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Unit sensing axes ``e`` (..., 3) from the paper's angles λ, μ (rad), notation of (9)."""
    lam, mu = np.asarray(lam, dtype=float), np.asarray(mu, dtype=float)
    sin_lam = np.sin(lam)
    return np.stack([sin_lam * np.cos(mu), np.cos(lam), sin_lam * np.sin(mu)], axis=-1)


def angles_from_axes(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The angles λ, μ (rad) of unit axes (..., 3); μ = 0 for an axis along ±Y."""
    axes = np.asarray(axes, dtype=float)
    lam = np.arccos(np.clip(axes[..., 1], -1.0, 1.0))
    mu = np.arctan2(axes[..., 2], axes[..., 0])
    return lam, mu


def axis_tangents(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``t_λ = ∂e/∂λ`` and ``t_μ = ∂e/(sin λ ∂μ)`` of unit axes (..., 3), and sin λ: with e
    they make an orthonormal frame of every axis (along ±Y, where μ is taken as 0: t_λ = ±X,
    t_μ = Z), the frame in which the installation errors of (9) are read."""
    lam, mu = angles_from_axes(axes)
    t_lam = np.stack([np.cos(lam) * np.cos(mu), -np.sin(lam), np.cos(lam) * np.sin(mu)], -1)
    t_mu = np.stack([-np.sin(mu), np.zeros_like(mu), np.cos(mu)], -1)
    return t_lam, t_mu, np.sin(lam)


def axis_frame(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors u, w (..., 3) that make (e, u, w) an orthonormal frame of each axis:
    the plane in which a residual misalignment tilts it (any direction, up to ε: a cone).
    Every orthonormal pair serves; these are t_λ, t_μ of :func:`axis_tangents`."""
    t_lam, t_mu, _ = axis_tangents(axes)
    return t_lam, t_mu


def tilted_axes(axes: np.ndarray, tilts: np.ndarray) -> np.ndarray:
    """The real axes ``e* = cos θ·e + sin θ·û`` of axes e (..., 3) tilted by the vectors δ
    (..., 3) ⊥ e, θ = |δ| (rad), û the direction of δ made exactly orthogonal to e (a tilt
    computed as the part of a vector orthogonal to e keeps rounding along e): the residual
    misalignment as a tilt of angle θ, exactly."""
    theta = np.linalg.norm(tilts, axis=-1, keepdims=True)
    across = tilts - np.sum(tilts * axes, -1, keepdims=True) * axes
    size = np.linalg.norm(across, axis=-1, keepdims=True)
    toward = np.divide(across, size, out=np.zeros_like(across), where=size > 0)
    return np.cos(theta) * axes + np.sin(theta) * toward


@dataclass(frozen=True)
class AccelerometerArray:
    """Positions ``p_i`` (n, 3) in m and unit sensing axes ``e_i`` (n, 3) of n accelerometers.

    Real (perturbed) units drawn in bulk carry a leading batch axis: (units, n, 3).
    """

    positions: np.ndarray
    axes: np.ndarray

    def __post_init__(self):
        positions = np.asarray(self.positions, dtype=float)
        axes = np.asarray(self.axes, dtype=float)
        if positions.shape != axes.shape or positions.shape[-1:] != (3,) or positions.ndim < 2:
            raise InputError(
                "axes", f"positions and axes of the same shape (n, 3), got {positions.shape}"
                f" and {axes.shape}")
        if not (np.all(np.isfinite(positions)) and np.all(np.isfinite(axes))):
            raise InputError("positions", "finite positions and axes")
        norms = np.linalg.norm(axes, axis=-1)
        if not np.allclose(norms, 1.0, rtol=UNIT_AXIS_RTOL, atol=0.0):
            raise InputError("axes", "unit vectors", f"lengths {np.round(norms, 6).tolist()}")
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "axes", axes)

    @classmethod
    def from_angles(cls, positions, lam, mu) -> AccelerometerArray:
        """An array from positions (m) and the paper's axis angles λ, μ (rad)."""
        return cls(np.asarray(positions, dtype=float), axes_from_angles(lam, mu))

    @property
    def size(self) -> int:
        """Number of accelerometers n."""
        return self.positions.shape[-2]

    @property
    def lever_arm(self) -> float:
        """The array's size v: the largest distance of an accelerometer from O (m)."""
        return float(np.max(np.linalg.norm(self.positions, axis=-1)))

    def layout(self) -> AccelerometerArray:
        """The same geometry scaled to unit size (lever arm 1): the shape without the size."""
        if not self.lever_arm > 0:
            raise InputError("array", "accelerometers away from the origin O (every position "
                                      "is zero: the array has no lever arm)")
        return AccelerometerArray(self.positions / self.lever_arm, self.axes)

    def angles(self) -> tuple[np.ndarray, np.ndarray]:
        """The axis angles λ, μ (rad) of every accelerometer."""
        return angles_from_axes(self.axes)

    def installed(self, position_errors, tilts) -> AccelerometerArray:
        """The real unit: ``p* = p + δp`` and each axis tilted by its vector δ ⊥ e (angle |δ|,
        :func:`tilted_axes`), exactly — the tool's residual errors (|δp| ≤ η, |δ| ≤ ε).

        ``position_errors`` and ``tilts`` (..., n, 3) broadcast against the array; a leading
        batch axis gives many units."""
        tilts = np.asarray(tilts, dtype=float)
        return AccelerometerArray(self.positions + np.asarray(position_errors, dtype=float),
                                  tilted_axes(np.broadcast_to(self.axes, tilts.shape), tilts))

    def perturbed(self, position_errors, lam_errors, mu_errors) -> AccelerometerArray:
        """The real unit of (8)–(9): ``p* = p + δp``, ``λ* = λ + δλ``, ``μ* = μ + δμ``, exactly.

        The errors broadcast against the array: ``position_errors`` (..., n, 3) in m,
        ``lam_errors`` and ``mu_errors`` (..., n) in rad; a leading batch axis gives many units.
        """
        lam, mu = self.angles()
        return AccelerometerArray(
            self.positions + np.asarray(position_errors, dtype=float),
            axes_from_angles(lam + np.asarray(lam_errors), mu + np.asarray(mu_errors)),
        )


def six_axis(lever_arm: float) -> AccelerometerArray:
    """The six-accelerometer unit of Fig. 2: ``e = ±X, ±Y, ±Z`` and ``p_i = v · e_i``.

    Order as in the paper: e1 = +X, e2 = +Y, e3 = +Z, e4 = −X, e5 = −Y, e6 = −Z.
    """
    v = positive(lever_arm, "lever_arm")
    axes = np.vstack([np.eye(3), -np.eye(3)])
    return AccelerometerArray(v * axes, axes)


SIX_UNIT_LAYOUT = six_axis(1.0)
"""The six-unit of Fig. 2 at unit size: the layout the paper's printed coefficients belong to."""


def is_six_unit(layout: AccelerometerArray) -> bool:
    """Whether a unit-size layout is the six-unit of Fig. 2 (in the paper's order)."""
    return layout.positions.shape == SIX_UNIT_LAYOUT.positions.shape and bool(
        np.allclose(layout.positions, SIX_UNIT_LAYOUT.positions, atol=1e-12)
        and np.allclose(layout.axes, SIX_UNIT_LAYOUT.axes, atol=1e-12))
