"""Installation-bound grades (paper ≥ tight ≥ search) and the sensor's force projections."""

import numpy as np
import pytest

from gfimu_design.physics.array import AccelerometerArray, axes_from_angles, six_axis
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.installation import installation_coefficients, reading_change_first_order
from gfimu_design.physics.sensor import force_projections

RNG = np.random.default_rng(5)


def random_envelopes(count):
    for _ in range(count):
        yield (MotionEnvelope(RNG.uniform(0, 50), RNG.uniform(1, 60), RNG.uniform(0, 500)),
               RNG.uniform(0.005, 0.5))


@pytest.mark.parametrize("case", range(12))
def test_search_below_tight_below_paper(case):
    """Over random envelopes: search ≤ tight ≤ paper for both coefficients, and for the
    six-unit search reaches tight (tight is the attained maximum) to 1e-6."""
    envelope, v = next(random_envelopes(1))
    paper, tight, search = (installation_coefficients(envelope, v, bound)
                            for bound in ("paper", "tight", "search"))
    for field in ("misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2"):
        p, t, s = (getattr(c, field) for c in (paper, tight, search))
        assert s <= t * (1 + 1e-12) and t <= p * (1 + 1e-12)
        assert s >= t * (1 - 1e-6)


def test_tight_on_the_worked_example():
    """The worked example of (10): tight halves the η coefficient (ω² instead of 2ω²) and
    gives √2·(|W0| + v·ω²/2) before ε."""
    tight = installation_coefficients(MotionEnvelope(9.81, 32.0, 0.0), 0.01, "tight")
    assert tight.position_coeff_per_s2 == pytest.approx(1024.0, rel=1e-12)
    assert tight.misalignment_coeff_m_s2_per_rad == pytest.approx(
        np.sqrt(2) * (9.81 + 0.01 * 1024 / 2), rel=1e-12)


def random_array(count=8):
    positions = RNG.normal(size=(count, 3)) * 0.1
    return AccelerometerArray(positions, axes_from_angles(RNG.uniform(0.1, 3.0, count),
                                                          RNG.uniform(-3.0, 3.0, count)))


@pytest.mark.parametrize("array", [six_axis(0.05), random_array()], ids=["six", "random"])
def test_first_order_change_within_tight(array):
    """Sampled first-order δA never exceeds the tight bound, and comes close to it."""
    envelope = MotionEnvelope(9.81, 30.0, 200.0)
    layout, v = array.layout(), array.lever_arm
    coeffs = installation_coefficients(envelope, v, "tight", layout)
    eps, eta, count = 1e-4, 1e-6, 100000
    motion = envelope.sample(RNG, count, on_boundary=True)
    direction = RNG.normal(size=(count, array.size, 3))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    change = reading_change_first_order(array, motion, eta * direction,
                                        eps * RNG.choice([-1, 1], (count, array.size)),
                                        eps * RNG.choice([-1, 1], (count, array.size)))
    bound = coeffs.reading_error(eps, eta)
    assert np.abs(change).max() <= bound
    assert np.abs(change).max() >= (0.5 if array.size == 6 else 0.2) * bound


@pytest.mark.parametrize("array", [six_axis(0.05), random_array()], ids=["six", "random"])
def test_force_projections_bound_the_specific_force(array):
    """Per accelerometer, F∥ and F⊥ bound the projections of a(p) = W0 + [ω̇,p] + [ω,[ω,p]]
    over the envelope; F∥ is the exact maximum for any geometry, so boundary samples come
    within 5 % of it."""
    envelope = MotionEnvelope(9.81, 30.0, 200.0)
    parallel, orthogonal = force_projections(array.layout(), envelope, each=True)
    v = array.lever_arm
    motion = envelope.sample(RNG, 200000, on_boundary=True)
    w, wdot = motion.omega[:, None, :], motion.angular_accel[:, None, :]
    p, e = array.positions, array.axes
    force = (motion.specific_force[:, None, :] + np.cross(wdot, p)
             + np.cross(w, np.cross(w, p)))
    along = np.abs(np.sum(force * e, axis=-1)).max(axis=0)
    across = np.linalg.norm(force - np.sum(force * e, -1)[..., None] * e, axis=-1).max(axis=0)
    assert np.all(along <= parallel.at(v) * (1 + 1e-12))
    assert np.all(across <= orthogonal.at(v) * (1 + 1e-12))
    assert np.all(along >= 0.95 * parallel.at(v))


def test_six_unit_projections():
    """For the six-unit: F∥ = |W0| + v·ω², F⊥ = |W0| + v·|ω̇| + v·ω²/2."""
    parallel, orthogonal = force_projections(six_axis(1.0), MotionEnvelope(9.81, 30.0, 200.0))
    assert parallel.at(0.1) == pytest.approx(9.81 + 0.1 * 900, rel=1e-12)
    assert orthogonal.at(0.1) == pytest.approx(9.81 + 0.1 * 200 + 0.1 * 450, rel=1e-12)
