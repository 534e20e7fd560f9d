"""The accelerometer's own error model (paper, "Accelerometer error model").

The worst-case reading error of one accelerometer is::

    ΔA_sensor = b + s·F∥ + c·F⊥ + k·σ,      σ = N·sqrt(B)

with bias ``b`` (m/s²), scale-factor error ``s`` and cross-axis error ``c`` (ratios), noise
density ``N`` (m/s²/√Hz) over the noise bandwidth ``B`` (Hz), ``k`` the noise multiple (k-σ),
and ``F∥``, ``F⊥`` the largest projections of the specific force *at the accelerometer* on
its nominal axis and on the plane orthogonal to it.

The specific force at ``p`` is ``a(p) = W0 + [ω̇, p] + [ω, [ω, p]]``. Over an envelope
(|W0| ≤ F, |ω| ≤ Ω, |ω̇| ≤ α, each direction free) the projections are (derived here):

- ``F∥ = F + α·|p × e| + Ω²·(|p| + |p·e|)/2`` — exact: the three terms are independent, and
  ``(ω, e)(ω, p) − ω²(p, e)`` ranges over ``Ω²·[−(|p| + p·e)/2, (|p| − p·e)/2]`` (the
  eigenvalues of ``(e pᵀ + p eᵀ)/2`` are ``(p·e ± |p|)/2`` and 0).
- ``F⊥ = F + α·|p| + Ω²·|p|/2`` when ``p ∥ e`` (the six-unit of Fig. 2: the orthogonal part
  of ``[ω, [ω, p]]`` is ``v·(ω·e)·ω⊥``, at most ``v·Ω²/2``), and ``F + α·|p| + Ω²·|p|`` (a
  norm bound) otherwise.

For the six-unit: ``F∥ = |W0| + v·ω²`` and ``F⊥ = |W0| + v·|ω̇| + v·ω²/2``.

Both are affine in the lever arm v for a layout of fixed shape (positions ``p = v·p̂``):
``F + v·S`` with the slope ``S`` the largest over the accelerometers. The allocation uses that
form, which keeps the lever arm usable as a design variable of a geometric program.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .array import AccelerometerArray
from .checks import positive
from .envelope import MotionEnvelope

PARALLEL_RTOL = 1e-12
DEFAULT_NOISE_BANDWIDTH_HZ = 100.0
DEFAULT_NOISE_SIGMAS = 3.0


@dataclass(frozen=True)
class NoiseModel:
    """Noise taken as ``k·σ`` with ``σ = N·sqrt(bandwidth)``: white noise of density N."""

    bandwidth_hz: float = DEFAULT_NOISE_BANDWIDTH_HZ
    sigmas: float = DEFAULT_NOISE_SIGMAS

    def __post_init__(self):
        positive(self.bandwidth_hz, "noise_bandwidth")
        positive(self.sigmas, "noise_sigmas")

    @property
    def gain_rthz(self) -> float:
        """``k·sqrt(B)`` (√Hz): the worst-case noise reading per unit of noise density."""
        return self.sigmas * float(np.sqrt(self.bandwidth_hz))


@dataclass(frozen=True)
class Affine:
    """A coefficient ``intercept + slope·v`` of the lever arm v (arrays over design points)."""

    intercept: object
    slope: object = 0.0

    def at(self, lever_arm):
        """The coefficient's value at lever arm ``lever_arm`` (m)."""
        return self.intercept + self.slope * lever_arm


def _geometry(layout: AccelerometerArray):
    """|p̂|, |p̂·e|, |p̂ × e| per accelerometer of a unit-size layout, and whether p̂ ∥ e."""
    p, e = layout.positions, layout.axes
    p_norm = np.linalg.norm(p, axis=-1)
    p_cross_e = np.linalg.norm(np.cross(p, e), axis=-1)
    along_axis = p_cross_e <= PARALLEL_RTOL * np.maximum(p_norm, 1e-300)
    return p_norm, np.abs(np.sum(p * e, axis=-1)), p_cross_e, along_axis


def _slopes(alpha, omega_sq, per_alpha, per_omega_sq, each: bool):
    """``α·a_i + Ω²·b_i`` per accelerometer (``each``) or its largest, for design points."""
    alpha, omega_sq = np.asarray(alpha)[..., None], np.asarray(omega_sq)[..., None]
    slopes = alpha * per_alpha + omega_sq * per_omega_sq
    return slopes if each else np.max(slopes, axis=-1)


def force_projections(layout: AccelerometerArray, envelope: MotionEnvelope, each: bool = False):
    """Largest ``F∥`` and ``F⊥`` as :class:`Affine` in v (m/s²): over the accelerometers, or
    per accelerometer (``each``; slopes with a last axis of length n)."""
    p_norm, p_dot_e, p_cross_e, along_axis = _geometry(layout)
    alpha, omega_sq = envelope.angular_accel, envelope.omega_max**2
    parallel = _slopes(alpha, omega_sq, p_cross_e, (p_norm + p_dot_e) / 2.0, each)
    orthogonal = _slopes(alpha, omega_sq, p_norm, p_norm * np.where(along_axis, 0.5, 1.0), each)
    force = envelope.specific_force
    return Affine(force, parallel), Affine(force, orthogonal)


def sensor_terms(layout: AccelerometerArray, envelope: MotionEnvelope,
                 noise: NoiseModel = NoiseModel()) -> dict[str, Affine]:
    """The coefficient of each sensor tolerance in the worst-case reading error (m/s² per unit).

    ``bias`` 1, ``scale_factor`` F∥, ``cross_axis`` F⊥, ``noise_density`` k·sqrt(B).
    """
    parallel, orthogonal = force_projections(layout, envelope)
    return {"bias": Affine(1.0), "scale_factor": parallel, "cross_axis": orthogonal,
            "noise_density": Affine(noise.gain_rthz)}
