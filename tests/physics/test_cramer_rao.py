"""The Cramér–Rao bound of the rate (physics/cramer_rao.py) against the figures of issue 27,
closed forms derived in the module, and Monte Carlo of the estimators."""

import numpy as np
import pytest

from gfimu_design.physics.array import AccelerometerArray
from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.cramer_rao import (
    attainable_bound,
    gauss_newton,
    isotropic_bound,
    least_squares_deviation,
    rate_bound,
    unbounded_directions,
)
from gfimu_design.physics.estimator import LeastSquaresEstimator
from gfimu_design.physics.readings import Motion, readings

PHI = (1 + 5**0.5) / 2


def icosahedron() -> np.ndarray:
    """The twelve unit vertices of a regular icosahedron."""
    points = [[0, a, b * PHI] for a in (1, -1) for b in (1, -1)]
    points += [[a, b * PHI, 0] for a in (1, -1) for b in (1, -1)]
    points += [[b * PHI, 0, a] for a in (1, -1) for b in (1, -1)]
    points = np.array(points, dtype=float)
    return points / np.linalg.norm(points, axis=1, keepdims=True)


def triads(vertices) -> AccelerometerArray:
    """Triads along X, Y, Z at unit vertices."""
    v = np.asarray(vertices, dtype=float)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return AccelerometerArray(np.repeat(v, 3, axis=0), np.tile(np.eye(3), (len(v), 1)))


def test_the_six_unit_median_and_its_unbounded_planes():
    """Issue 27: the six-unit's median component bound 1.62 σ/(v|ω|) over 500 directions
    (its sample was random: 2 % here); det J = −128 v³ ω_xω_yω_z, so every rate with a zero
    component is unbounded, and nothing else is."""
    bounds = rate_bound(layout("six"))
    assert np.median(bounds.max(axis=1)) == pytest.approx(1.62, rel=0.02)
    assert unbounded_directions(layout("six")) == ["ω_x = 0", "ω_y = 0", "ω_z = 0"]
    assert unbounded_directions(layout("tetrahedron")) == []


@pytest.mark.parametrize("vertices", [
    [[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]],
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
    [[a, b, c] for a in (1, -1) for b in (1, -1) for c in (1, -1)]])
def test_triads_of_regular_solids_reach_nine_over_2n(vertices):
    """Issue 27's 0.61 / 0.50 / 0.43 (tetrahedron, octahedron, cube of triads) are
    sqrt(9/(2N)), √3 times the isotropic figure; the lattice's direction nearest an axis
    reaches it to 1e-4."""
    array = triads(vertices)
    worst = rate_bound(array).max()
    assert worst == pytest.approx(np.sqrt(9 / (2 * array.size)), rel=1e-4)
    assert worst == pytest.approx(np.sqrt(3) * isotropic_bound(array.size), rel=1e-4)


def test_icosahedron_radial_is_isotropic_at_every_direction():
    """J = 4N/15·(I + 7uuᵀ) (cramer_rao: a spherical 5-design): across u the variance is
    15/(4N) in every direction, so the largest component bound is sqrt(15/(4N)) (to 1e-9 at
    a component that vanishes; the lattice's worst to 1e-3)."""
    points = icosahedron()
    array = AccelerometerArray(points, points)
    n = array.size
    on_axis = rate_bound(array, np.eye(3))
    assert on_axis.max() == pytest.approx(np.sqrt(15 / (4 * n)), rel=1e-9)
    assert rate_bound(array).max() == pytest.approx(np.sqrt(15 / (4 * n)), rel=1e-3)


@pytest.mark.parametrize("seed", range(6))
def test_no_array_beats_the_attainable_bound(seed):
    """The proof of ATTAINABLE_FACTOR: the worst component bound of any array within v is at
    least sqrt(31/(12N)); random arrays of 12 (free axes) checked over the lattice (which may
    miss the direction the proof names by a little: 2 %)."""
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(12, 3)) * rng.uniform(0.3, 1.0, (12, 1))
    axes = rng.normal(size=(12, 3))
    array = AccelerometerArray(points, axes / np.linalg.norm(axes, axis=1, keepdims=True))
    assert rate_bound(array, None, True).max() >= 0.98 * attainable_bound(12)


@pytest.fixture(scope="module")
def noisy_tetrahedron():
    """4,000 noisy reading sets of the tetrahedron at 20 rad/s in one direction."""
    array = layout("tetrahedron", 0.05)
    u = np.array([0.3, 0.5, 0.81]) / np.linalg.norm([0.3, 0.5, 0.81])
    sigma, count, rate = 1e-3, 4000, 20.0
    rng = np.random.default_rng(7)
    motion = Motion.rotation(np.tile(rate * u, (count, 1)), (1.0, 2.0, 9.0))
    noisy = readings(array, motion) + sigma * rng.normal(size=(count, array.size))
    return array, u, noisy, sigma / (array.lever_arm * rate), rate


def test_gauss_newton_attains_the_bound_and_least_squares_its_linearisation(
        noisy_tetrahedron):
    """Monte Carlo of 4,000 samples (a standard deviation known to 1.6 %, so 10 % is six of
    them): Gauss–Newton on the full model (ω̇ unknown) attains the bound, the least-squares
    estimator its first-order deviation ‖g_j‖/(2|u_j|), up to 2.1× the bound here."""
    array, u, noisy, scale, rate = noisy_tetrahedron
    _, omega = LeastSquaresEstimator.for_array(array).estimate(noisy)
    fitted = gauss_newton(array, noisy, omega, angular_accel_unknown=True)
    bound = rate_bound(array, u[None], True)[0]
    linear = least_squares_deviation(array, u[None])[0]
    np.testing.assert_allclose(fitted.std(axis=0) / scale, bound, rtol=0.1)
    np.testing.assert_allclose(omega.std(axis=0) / scale, linear, rtol=0.1)
    assert np.all(linear >= bound * 0.999)
    assert np.max(linear / bound) > 2.0
    np.testing.assert_allclose(fitted.mean(axis=0), rate * u, atol=5 * scale * bound.max())
