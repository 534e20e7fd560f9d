"""The array, the reading model (1) and the estimator (2) against direct computation."""

import numpy as np
import pytest

from gfimu_design.errors import InputError
from gfimu_design.physics.array import (
    AccelerometerArray,
    angles_from_axes,
    axes_from_angles,
    six_axis,
)
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.estimator import estimate_six
from gfimu_design.physics.readings import Motion, readings

RNG = np.random.default_rng(20261212)
ENVELOPE = MotionEnvelope(specific_force=30.0, omega_max=20.0, angular_accel=50.0)


def reading_by_hand(p, e, w0, w, wdot):
    """(1) written out with cross products: the specific force at p, projected on e."""
    force_at_p = w0 + np.cross(wdot, p) + np.cross(w, np.cross(w, p))
    return force_at_p @ e


def test_reading_model_matches_vector_form():
    """(1) vectorised equals (a(p), e) with a(p) = W0 + [ω̇, p] + [ω, [ω, p]], per state."""
    positions = RNG.normal(size=(7, 3)) * 0.1
    array = AccelerometerArray(positions, axes_from_angles(RNG.uniform(0, np.pi, 7),
                                                           RNG.uniform(-np.pi, np.pi, 7)))
    motion = ENVELOPE.sample(RNG, 20)
    got = readings(array, motion)
    for k in range(20):
        for i in range(7):
            expected = reading_by_hand(array.positions[i], array.axes[i], motion.specific_force[k],
                                       motion.omega[k], motion.angular_accel[k])
            assert got[k, i] == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_batched_units_match_one_by_one():
    """A batch of N real units (N, n, 3) gives the same readings as each unit alone."""
    nominal = six_axis(0.05)
    units = nominal.perturbed(RNG.normal(size=(5, 6, 3)) * 1e-3, RNG.normal(size=(5, 6)) * 1e-2,
                              RNG.normal(size=(5, 6)) * 1e-2)
    motion = ENVELOPE.sample(RNG, 5)
    batched = readings(units, motion)
    for k in range(5):
        single = AccelerometerArray(units.positions[k], units.axes[k])
        one = Motion(motion.specific_force[k], motion.omega[k], motion.angular_accel[k])
        np.testing.assert_allclose(batched[k], readings(single, one)[0], rtol=1e-13)


def test_fig_2_layout():
    """Fig. 2: e = +X, +Y, +Z, −X, −Y, −Z and p_i = v·e_i."""
    array = six_axis(0.1)
    np.testing.assert_array_equal(array.axes[:3], np.eye(3))
    np.testing.assert_array_equal(array.axes[3:], -np.eye(3))
    np.testing.assert_array_equal(array.positions, 0.1 * array.axes)


def test_fig_2_readings_ignore_angular_acceleration():
    """With p_i = v·e_i, ([ω̇, p_i], e_i) = 0: the readings do not depend on ω̇."""
    motion = ENVELOPE.sample(RNG, 100)
    still = Motion(motion.specific_force, motion.omega, np.zeros_like(motion.omega))
    np.testing.assert_allclose(readings(six_axis(0.1), motion), readings(six_axis(0.1), still),
                               rtol=0, atol=1e-12)


def test_estimator_2_is_exact_without_errors():
    """(2) recovers W0 and |ω_j| exactly from error-free readings (1)."""
    motion = ENVELOPE.sample(RNG, 1000)
    estimate = estimate_six(readings(six_axis(0.07), motion), 0.07)
    np.testing.assert_allclose(estimate.specific_force, motion.specific_force, atol=1e-11)
    np.testing.assert_allclose(estimate.omega_abs, np.abs(motion.omega), atol=1e-6)
    np.testing.assert_allclose(estimate.omega_squared, motion.omega**2, atol=1e-10)


def test_angles_round_trip():
    """e(λ, μ) of the notation section and its inverse."""
    lam, mu = RNG.uniform(0.01, np.pi - 0.01, 50), RNG.uniform(-np.pi + 0.01, np.pi - 0.01, 50)
    axes = axes_from_angles(lam, mu)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, rtol=1e-14)
    back_lam, back_mu = angles_from_axes(axes)
    np.testing.assert_allclose(back_lam, lam, rtol=1e-12)
    np.testing.assert_allclose(back_mu, mu, rtol=1e-12)


def test_perturbed_applies_8_and_9_exactly():
    """(8)–(9): p* = p + δp; e* from λ + δλ, μ + δμ; zero errors leave the array unchanged."""
    nominal = six_axis(0.1)
    same = nominal.perturbed(np.zeros((6, 3)), np.zeros(6), np.zeros(6))
    np.testing.assert_allclose(same.axes, nominal.axes, atol=1e-15)
    dp = RNG.normal(size=(6, 3)) * 1e-4
    dl, dm = RNG.normal(size=6) * 0.1, RNG.normal(size=6) * 0.1
    real = nominal.perturbed(dp, dl, dm)
    lam, mu = nominal.angles()
    np.testing.assert_allclose(real.positions, nominal.positions + dp, rtol=1e-15)
    np.testing.assert_allclose(real.axes, axes_from_angles(lam + dl, mu + dm), rtol=1e-15)


def test_array_rejects_non_unit_axes():
    with pytest.raises(InputError, match="axes: expected unit vectors"):
        AccelerometerArray(np.zeros((6, 3)), 2 * np.vstack([np.eye(3), -np.eye(3)]))
