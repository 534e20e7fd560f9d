"""The Cramér–Rao bound of the rate (physics/cramer_rao.py) against the figures of issue 27,
closed forms derived in the module, and Monte Carlo of the estimators."""

import numpy as np
import pytest

from gfimu_design.physics.array import AccelerometerArray
from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.cramer_rao import (
    attainable_bound,
    full_model_gains,
    gauss_newton,
    isotropic_bound,
    least_rate_error_gain,
    least_squares_deviation,
    rate_bound,
    sphere_directions,
    unbounded_directions,
)
from gfimu_design.physics.estimator import SQUARES, LeastSquaresEstimator
from gfimu_design.physics.housing import Housing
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


CUBE, SPHERE, BOX = Housing("cube", 0.06), Housing("sphere", 0.03), \
    Housing.box((0.06, 0.04, 0.03))


def _random_array(housing: Housing, radial: bool, rng) -> AccelerometerArray:
    """6 to 30 accelerometers anywhere inside ``housing`` (many on its boundary)."""
    count = int(rng.integers(6, 31))
    z = rng.uniform(-1, 1, size=(count, 3))
    pushed = rng.random(count) < 0.7
    z[pushed] /= np.max(np.abs(z[pushed]), axis=1, keepdims=True)
    if housing.shape == "sphere":
        z /= np.maximum(1.0, np.linalg.norm(z, axis=1, keepdims=True))
    points = housing.half_extents * z
    axes = points if radial else rng.normal(size=(count, 3))
    return AccelerometerArray(points, axes / np.linalg.norm(axes, axis=1, keepdims=True))


@pytest.mark.parametrize("housing", [CUBE, SPHERE, BOX], ids=str)
@pytest.mark.parametrize("radial", [True, False], ids=["radial", "free"])
def test_no_array_beats_the_least_rate_error_gain(housing, radial):
    """The least gain (its proof in the docstring): of 300 random arrays, every one that
    gives the squares ω_j² has every component's gain at or above it (to 1e-9, rounding of
    the rows)."""
    rng = np.random.default_rng(7)
    least, tried = least_rate_error_gain(housing, radial), 0
    for _ in range(300):
        estimator = LeastSquaresEstimator.for_array(_random_array(housing, radial, rng))
        if np.all(estimator.estimable[SQUARES]):
            tried += 1
            assert np.min(estimator.rate_error_gains()) >= least * (1 - 1e-9)
    assert tried >= 200  # free axes below 12 rarely separate ω̇ from the squares


def test_the_least_gain_in_a_sphere_is_the_six_units():
    """3/(2R) of ‖g_j‖₁: the six-unit and the nine at the sphere's radius attain it (to 1e-12),
    and their gain is the paper's 3/(4v) (exact convention)."""
    for name in ("six", "nine"):
        gains = LeastSquaresEstimator.for_array(layout(name, 0.03)).rate_error_gains()
        np.testing.assert_allclose(gains, least_rate_error_gain(SPHERE, True), rtol=1e-12)
        np.testing.assert_allclose(gains, 0.75 / 0.03, rtol=1e-12)


def test_the_radial_cube_bound_is_feasible_and_attained_without_w0():
    """Its dual Z = diag(1, −1/√2, −1/√2)/h is feasible at 10^5 axes (|eᵀZe|·h/‖e‖∞ ≤ 1 to
    1e-12), and the ℓ1 problem over the radial readings at the face centres and edge
    midpoints (W0 and ω̇ left out) reaches (1/2 + 1/√2)/h (to 1e-9: the LP's tolerance)."""
    from scipy.optimize import linprog

    e = np.random.default_rng(5).normal(size=(100_000, 3))
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    z = np.array([1.0, -np.sqrt(0.5), -np.sqrt(0.5)])
    assert np.max(np.abs(np.sum(e * e * z, axis=1)) / np.max(np.abs(e), axis=1)) <= 1 + 1e-12
    rows, cols = np.triu_indices(3)
    directions = [d for d in np.vstack([np.eye(3), [[0, 1, 1], [0, 1, -1], [1, 0, 1],
                                                    [1, 0, -1], [1, 1, 0], [1, -1, 0]]])]
    columns = []
    for d in directions:
        u = d / np.linalg.norm(d)
        a = (np.outer(u, u) - np.eye(3)) / np.max(np.abs(u))  # ρ(u) (uuᵀ − I) at h = 1
        columns.append(a[rows, cols] * np.where(rows == cols, 1.0, 2.0))
    target = np.diag([1.0, 0.0, 0.0])[rows, cols]
    a = np.array(columns).T
    found = linprog(np.ones(2 * len(columns)), A_eq=np.hstack([a, -a]), b_eq=target,
                    bounds=(0, None), method="highs")
    assert found.status == 0
    assert found.fun / 2 == pytest.approx(least_rate_error_gain(Housing("cube", 2.0), True),
                                          rel=1e-9)


@pytest.mark.parametrize("name, worst_case, noise", [("nine", 0.93, 1.015),
                                                     ("tetrahedron", 0.975, 1.065)])
def test_the_full_model_estimator_would_not_loosen_a_worst_case_sheet(name, worst_case, noise):
    """Issue 27, item 2: over the effective region, Gauss–Newton on the full model (which
    attains the bound at every direction) has a larger worst-case gain than the least-squares
    estimator (LS/GN at most 0.93 for the nine, 0.975 for the tetrahedron, every component)
    and buys at most 1.5 % and 6.5 % in noise. One-sided, and safe on any lattice: the
    lattice's worst (4,000 directions) is at most the region's, so each true ratio is at
    most the one found."""
    array = layout(name)
    directions = sphere_directions(4000)
    rows = LeastSquaresEstimator.for_array(array).rows[SQUARES]
    ratio = np.abs(rows).sum(axis=1) / 2 / full_model_gains(array, False, directions)
    assert np.all(ratio <= worst_case)
    ratio = np.linalg.norm(rows, axis=1) / 2 / full_model_gains(array, False, directions, 2)
    assert np.all(ratio <= noise)
    assert np.all(full_model_gains(array, True, directions) >= full_model_gains(
        array, False, directions) * (1 - 1e-12))  # ω̇ unknown only adds a nuisance
