"""The rigid-body fit (:mod:`gfimu_design.derivation.rigid_motion`): on readings of a rigid
body with no noise it recovers each sample's ω (up to its sign) and ω̇; its stated σ is the
spread of its estimates over noisy repeats; at rest ω is not determined and says so."""

from __future__ import annotations

import numpy as np
import pytest

from gfimu_design.derivation.rigid_motion import rigid_rates
from tests.simulated_recordings import UNIT

M, P = UNIT.array.axes, UNIT.array.positions
EXACT_RTOL = 1e-8  # Levenberg–Marquardt to convergence on exact readings (float64)


def _readings(omega: np.ndarray, alpha: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Each accelerometer's reading (1) of a rigid body: m_iᵀ(f + ω×(ω×p_i) + ω̇×p_i)."""
    w, a = omega[:, None, :], alpha[:, None, :]
    specific = force[:, None, :] + np.cross(w, np.cross(w, P[None])) + np.cross(a, P[None])
    return np.einsum("ic,tic->ti", M, specific)


def _motion(samples: int, seed: int):
    rng = np.random.default_rng(seed)
    omega = rng.normal(size=(samples, 3)) * 10.0
    omega *= (5.0 + rng.uniform(0, 20, samples) / np.linalg.norm(omega, axis=1))[:, None]
    return omega, rng.normal(scale=100.0, size=(samples, 3)), rng.normal(scale=9.8,
                                                                          size=(samples, 3))


def test_exact_readings_give_back_the_rate_up_to_its_sign_and_its_derivative():
    omega, alpha, force = _motion(200, 1)
    found = rigid_rates(_readings(omega, alpha, force), M, P, 0.04)
    sign = np.sign(np.sum(found["omega"] * omega, axis=1))[:, None]
    assert found["omega"] * sign == pytest.approx(omega, rel=EXACT_RTOL, abs=1e-9)
    assert found["alpha"] == pytest.approx(alpha, rel=EXACT_RTOL, abs=1e-6)
    assert np.all(found["residual_rms_m_s2"] < 1e-9)


def test_the_stated_sigma_is_the_spread_over_noisy_repeats():
    """One motion, 400 repeats of its readings with 0.04 m/s² of noise: the rms of (|ω_j|
    error)/σ within 15 % of 1 (400 × 3 draws: the rms's own spread is about 2 %)."""
    omega, alpha, force = _motion(1, 2)
    omega, alpha, force = (np.repeat(x, 400, axis=0) for x in (omega, alpha, force))
    rng = np.random.default_rng(3)
    noisy = _readings(omega, alpha, force) + rng.normal(scale=0.04, size=(400, len(M)))
    found = rigid_rates(noisy, M, P, 0.04)
    score = (np.abs(found["omega"]) - np.abs(omega)) / found["sigma"]
    assert np.sqrt(np.mean(score**2)) == pytest.approx(1.0, abs=0.15)


def test_at_rest_the_rate_is_not_determined():
    force = np.tile([0.0, 0.0, 9.80665], (3, 1))
    found = rigid_rates(_readings(np.zeros((3, 3)), np.zeros((3, 3)), force), M, P, 0.04)
    assert np.all(np.isnan(found["sigma"]))
