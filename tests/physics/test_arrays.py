"""Arbitrary arrays: the general least-squares path against the six-unit closed forms,
linearised gains against Monte Carlo and against an independent linear programme, and
degenerate arrays refused with what they cannot observe (allocation on them:
tests/derivation/test_layouts_allocate.py; array files: tests/io/test_array_files.py)."""

import numpy as np
import pytest
from scipy.optimize import linprog

from gfimu_design.errors import InputError
from gfimu_design.physics.array import AccelerometerArray, axes_from_angles, six_axis
from gfimu_design.physics.builtin_layouts import LAYOUTS, TETRAHEDRON_TRIAD, layout
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.estimator import (
    SQUARES,
    LeastSquaresEstimator,
    design_matrix,
    estimate_six,
)
from gfimu_design.physics.observability import check_array, describe, rate_estimator
from gfimu_design.physics.readings import Motion, readings

RNG = np.random.default_rng(99)
ENVELOPE = MotionEnvelope(9.81, 20.0, 50.0)


def random_array(rng, n=12, scale=0.1):
    return AccelerometerArray(rng.normal(size=(n, 3)) * scale,
                              axes_from_angles(rng.uniform(0.2, 2.9, n), rng.uniform(-3, 3, n)))


def test_general_estimator_equals_the_six_unit_closed_form():
    """On the six-unit of Fig. 2 the least-squares path gives (2) exactly, and its gains are
    the exact convention, 3/(4v)."""
    array = six_axis(0.07)
    motion = ENVELOPE.sample(RNG, 500)
    values = readings(array, motion, RNG.normal(size=(500, 6)) * 1e-3)
    x, omega = LeastSquaresEstimator.for_array(array).estimate(values)
    closed = estimate_six(values, 0.07)
    np.testing.assert_allclose(x[:, SQUARES], closed.omega_squared, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(x[:, :3], closed.specific_force, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(omega, closed.omega_abs, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(LeastSquaresEstimator.for_array(array).rate_error_gains(),
                               3 / (4 * 0.07), rtol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_worst_case_gain_equals_an_independent_linear_programme(seed):
    """max δ(ω_j²) over |δA_i| ≤ 1, from the normal equations HᵀH δx = Hᵀ δA (no
    pseudo-inverse), equals ‖g_j‖₁ of the estimator's row."""
    rng = np.random.default_rng(seed)
    array = random_array(rng, n=int(rng.integers(12, 16)))
    h = design_matrix(array)
    estimator = LeastSquaresEstimator.for_array(array)
    assert estimator.observes_rate
    n = array.size
    for j in range(3):
        objective = np.zeros(12 + n)
        objective[6 + j] = -1.0  # maximise δx for ω_j²
        equality = np.hstack([h.T @ h, -h.T])
        result = linprog(objective, A_eq=equality, b_eq=np.zeros(12),
                         bounds=[(None, None)] * 12 + [(-1.0, 1.0)] * n, method="highs")
        assert result.status == 0
        assert -result.fun == pytest.approx(2 * estimator.rate_error_gains()[j], rel=1e-7)


@pytest.mark.parametrize("name", ["six", "nine", "tetrahedron", "random"])
def test_linearised_gains_match_monte_carlo(name):
    """Small reading errors at the worst signs give rate errors equal to the linearised gain
    (within 2 %); random errors within ±ΔA never exceed it (to second order)."""
    array = random_array(np.random.default_rng(3)) if name == "random" else layout(name, 0.1)
    estimator = LeastSquaresEstimator.for_array(array)
    gains = estimator.rate_error_gains()
    accel_error, count = 1e-7, 4000
    motion = Motion.rotation(RNG.uniform(2.0, 20.0, (count, 3)) * RNG.choice([-1, 1],
                                                                              (count, 3)))
    true = readings(array, motion)
    for j in range(3):
        worst = accel_error * np.sign(estimator.rows[6 + j])
        _, omega = estimator.estimate(true + worst)
        predicted = gains[j] * accel_error / np.abs(motion.omega[:, j])
        np.testing.assert_allclose(np.abs(omega[:, j]) - np.abs(motion.omega[:, j]),
                                   predicted, rtol=0.02)
        _, omega = estimator.estimate(true + RNG.uniform(-accel_error, accel_error,
                                                         true.shape))
        error = np.abs(np.abs(omega[:, j]) - np.abs(motion.omega[:, j]))
        assert np.all(error <= predicted * 1.001)


def test_signs_recovered_where_products_are_observed():
    """With all products observable (nine, tetrahedron) ω is recovered up to a global sign:
    the largest component positive."""
    for name in ("nine", "tetrahedron"):
        estimator = LeastSquaresEstimator.for_array(layout(name, 0.1))
        omega = RNG.uniform(-10, 10, (300, 3))
        _, estimate = estimator.estimate(readings(layout(name, 0.1), Motion.rotation(omega)))
        largest = np.argmax(np.abs(omega), axis=1)
        expected = omega * np.sign(omega[np.arange(300), largest])[:, None]
        np.testing.assert_allclose(estimate, expected, rtol=1e-6, atol=1e-6)


def test_observability_of_the_builtin_layouts():
    info = {name: describe(layout(name, 0.1), ENVELOPE)[0] for name in LAYOUTS}
    assert info["six"]["rank"] == 6 and info["six"]["observes_rate"]
    assert not info["six"]["observes_signs"]
    assert info["cube"]["observed"] == "wdot_x, wdot_y, wdot_z"  # Chen, Lee, DeBra: ω̇ only
    assert not info["cube"]["observes_rate"]
    assert info["nine"]["rank"] == 9 and info["nine"]["observes_signs"]
    assert info["tetrahedron"]["rank"] == 12 and info["tetrahedron"]["unobserved"] == "nothing"
    assert info["six"]["rate_error_coefficient"] == pytest.approx(0.75, rel=1e-12)


@pytest.mark.parametrize("make, message", [
    (lambda: check_array(AccelerometerArray(np.eye(3) * 0.1, np.eye(3))),
     "at least 6 accelerometers"),
    (lambda: check_array(AccelerometerArray(np.vstack([six_axis(0.1).positions,
                                                       six_axis(0.1).positions[:1]]),
                                            np.vstack([six_axis(0.1).axes,
                                                       six_axis(0.1).axes[:1]]))),
     "accelerometers 1 and 7 coincide"),
    (lambda: rate_estimator(layout("cube", 0.1)), "not observable: W0x"),
    (lambda: AccelerometerArray(np.zeros((6, 3)), 1.5 * np.eye(3).repeat(2, axis=0)),
     "expected unit vectors"),
])
def test_degenerate_arrays(make, message):
    with pytest.raises(InputError, match=message):
        make()




def test_readings_are_the_design_rows_times_the_unknowns_of_1():
    """(1) is linear in x = (W0, ω̇, ω_jω_k): design_rows(p, e)·unknowns(motion) equals the
    readings, for one array or a batch of real units, and for any direction d (not only
    unit axes) it equals (a(p), d) with a(p) = W0 + [ω̇, p] + [ω, [ω, p]]."""
    from gfimu_design.physics.estimator import design_rows, unknowns

    array = random_array(np.random.default_rng(11))
    motion = ENVELOPE.sample(RNG, 200)
    np.testing.assert_allclose(unknowns(motion) @ design_rows(array.positions, array.axes).T,
                               readings(array, motion), rtol=1e-12, atol=1e-12)
    direction = RNG.normal(size=(array.size, 3)) * 3.0
    w, wdot = motion.omega[:, None, :], motion.angular_accel[:, None, :]
    p = array.positions[None, :, :]
    force = (motion.specific_force[:, None, :] + np.cross(wdot, p)
             + np.cross(w, np.cross(w, p)))
    np.testing.assert_allclose(unknowns(motion) @ design_rows(array.positions, direction).T,
                               np.sum(force * direction, axis=-1), rtol=1e-12, atol=1e-10)
    batch = np.stack([array.positions, 2 * array.positions])
    rows = design_rows(batch, np.stack([array.axes, array.axes]))
    assert rows.shape == (2, array.size, 12)
    np.testing.assert_allclose(rows[0], design_rows(array.positions, array.axes))


def _k(array) -> float:
    return describe(array, ENVELOPE)[0]["rate_error_coefficient"]


@pytest.mark.slow
def test_tetrahedron_orientation_minimises_k():
    """The built-in tetrahedron's triads (builtin_layouts docstring): k = 1.0347 equal on the
    three components, against 3√3/4 for triads along X, Y, Z; no common rotation of the
    triads, near it or drawn at random, lowers it (issue 12, item 4)."""
    from scipy.spatial.transform import Rotation

    tetrahedron = layout("tetrahedron", 1.0)
    summary = describe(tetrahedron, ENVELOPE)[0]
    gains = [summary[f"rate_error_gain_{c}_per_m"] for c in "xyz"]
    assert gains == pytest.approx([1.0347396084] * 3, rel=1e-9)
    along_xyz = AccelerometerArray(tetrahedron.positions, np.tile(np.eye(3), (4, 1)))
    assert _k(along_xyz) == pytest.approx(3 * np.sqrt(3) / 4, rel=1e-12)
    k = _k(tetrahedron)
    rng = np.random.default_rng(12)
    near = Rotation.from_rotvec(rng.normal(size=(100, 3)) * rng.uniform(1e-4, 0.1, (100, 1)))
    drawn = Rotation.random(300, random_state=rng)
    for rotation in [*near, *drawn]:
        triad = rotation.apply(TETRAHEDRON_TRIAD)
        rotated = AccelerometerArray(tetrahedron.positions, np.tile(triad, (4, 1)))
        assert _k(rotated) >= k * (1 - 1e-9)
