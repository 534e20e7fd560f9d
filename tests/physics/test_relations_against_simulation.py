"""Simulation: the estimator (2) driven through the reading model (1) with reading errors,
and real units with installation errors (8)–(9) against the bound (10)."""

import itertools

import numpy as np
import pytest

from gfimu_design.physics.accuracy import accel_error_budget, rate_error_max, square_root_factor
from gfimu_design.physics.array import six_axis
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.estimator import estimate_six
from gfimu_design.physics.installation import installation_coefficients, reading_change_first_order
from gfimu_design.physics.readings import Motion, readings

RNG = np.random.default_rng(7)
V = 0.05
# Worst reading-error signs for ω_x² = (s_x − s_y − s_z)/(4v): +ΔA on e1, e4; −ΔA elsewhere.
WORST_X = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
ALL_CORNERS = np.array(list(itertools.product([-1.0, 1.0], repeat=6)))  # 64 sign patterns


def rate_errors(motion, sensor_errors, lever_arm=V):
    """|ω̂_j| − |ω_j| of the estimator (2) on readings (1) with added reading errors."""
    estimate = estimate_six(readings(six_axis(lever_arm), motion, sensor_errors), lever_arm)
    return estimate.omega_abs - np.abs(motion.omega)


def rates_with_x_at_least(omega_min, count, rng=RNG):
    """Rates with |ω_x| in [ω*, 10·ω*] and the other components anywhere up to 10·ω*."""
    omega = rng.uniform(-10 * omega_min, 10 * omega_min, size=(count, 3))
    omega[:, 0] = rng.choice([-1, 1], count) * rng.uniform(omega_min, 10 * omega_min, count)
    return Motion.rotation(omega, specific_force=(1.0, -9.8, 3.0))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_exact_worst_case_is_attained(sign):
    """With the worst error signs the estimator's error equals the `exact` (3), within 1 %."""
    accel_error, omega_min = 1e-6, 2.0  # small errors: ΔA/(v·ω²) ≤ 5e-6
    motion = rates_with_x_at_least(omega_min, 2000)
    errors = rate_errors(motion, sign * accel_error * WORST_X)[:, 0]
    predicted = rate_error_max(accel_error, np.abs(motion.omega[:, 0]), V, "exact")
    np.testing.assert_allclose(np.abs(errors), predicted, rtol=0.01)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_no_sample_exceeds_the_paper_bound(axis):
    """Random and corner reading errors within ±ΔA: no rate component with |ω_j| ≥ ω* has an
    error above the printed (3), even for large errors (the bound is rigorous, see accuracy)."""
    omega_min, count = 1.0, 20000
    for accel_error in (1e-6, 1e-3, 2e-2):  # up to ΔA/(v·ω*²) = 0.4
        motion = Motion.rotation(RNG.uniform(-8, 8, (count, 3)))
        uniform = RNG.uniform(-accel_error, accel_error, (count, 6))
        corners = accel_error * ALL_CORNERS[RNG.integers(0, 64, count)]
        for sensor_errors in (uniform, corners):
            err = np.abs(rate_errors(motion, sensor_errors)[:, axis])
            w = np.abs(motion.omega[:, axis])
            keep = w >= omega_min
            bound = rate_error_max(accel_error, w[keep], V, "paper")
            assert np.all(err[keep] <= bound * (1 + 1e-9))


def test_exact_is_first_order_only():
    """`exact` is the first-order worst case: errors that lower ω_x² exceed it at second order,
    by no more than the exact nonlinear worst case ω − sqrt(ω² − D), D = 6ΔA/(4v)."""
    accel_error, omega = 2e-3, np.array([1.0, 2.0, 4.0])
    motion = Motion.rotation(np.column_stack([omega, 0.3 * omega, 0.1 * omega]))
    err = rate_errors(motion, -accel_error * WORST_X)[:, 0]
    first_order = rate_error_max(accel_error, omega, V, "exact")
    nonlinear = omega - np.sqrt(omega**2 - 6 * accel_error / (4 * V))
    np.testing.assert_allclose(-err, nonlinear, rtol=1e-9)
    assert np.all(-err > first_order)  # exceeded…
    assert np.all(-err <= first_order * (1 + first_order / omega))  # …only at second order


@pytest.mark.parametrize("ratio", [0.001, 0.01, 0.1, 0.3, 0.6, 0.95])
def test_exact_budget_with_the_square_root_factor_is_exact_for_the_estimator(ratio):
    """(7) in the exact convention times 1 − Δω*/(2ω*) (accuracy.square_root_factor): the
    worst reading errors of that size (every corner, ω_x from ω* to 10ω*) give a rate error
    of at most Δω*, attained (1e-9) at ω_x = ω* by the corner that lowers ω_x²; (7) alone
    gives ω* − sqrt(ω*² − 2ω*Δω*) there (≈ Δω*·(1 + Δω*/(2ω*)); all of ω* from Δω*/ω* = ½)."""
    omega_min = 2.0
    rate_error = ratio * omega_min
    first_order = accel_error_budget(omega_min, rate_error, V, "exact")
    budget = first_order * square_root_factor(omega_min, rate_error)
    omega = np.concatenate([[omega_min], RNG.uniform(omega_min, 10 * omega_min, 300)])
    motion = Motion.rotation(np.column_stack([omega, 0.4 * omega, -0.2 * omega]))
    worst = max(np.max(np.abs(rate_errors(motion, budget * corner)[:, 0]))
                for corner in ALL_CORNERS)
    assert worst <= rate_error * (1 + 1e-9)
    lowered = np.abs(rate_errors(motion, -budget * WORST_X)[0, 0])
    assert lowered == pytest.approx(rate_error, rel=1e-9)
    unfactored = np.abs(rate_errors(motion, -first_order * WORST_X)[0, 0])
    expected = omega_min * (1 - np.sqrt(max(1 - 2 * ratio, 0.0)))
    assert unfactored == pytest.approx(expected, rel=1e-9)
    assert unfactored > rate_error * (1 + min(ratio, 1 / ratio - 1) / 2 * 0.99)


def test_random_errors_stay_within_exact_first_order():
    """Uniform random errors rarely reach the corner: the worst sample is near `exact`, below
    `paper`, for small errors."""
    accel_error, omega_min = 1e-7, 1.0
    motion = rates_with_x_at_least(omega_min, 50000)
    errors = np.abs(rate_errors(motion, RNG.uniform(-accel_error, accel_error, (50000, 6))))[:, 0]
    ratio = errors / rate_error_max(accel_error, np.abs(motion.omega[:, 0]), V, "exact")
    assert ratio.max() <= 1.0 + 1e-6
    assert ratio.max() > 0.8  # the bound is not loose: some draws come close


def draw_installation_errors(rng, count, eps, eta, corners):
    """δp with |δp| ≤ η and δλ, δμ in [−ε, ε], per accelerometer, for ``count`` units."""
    direction = rng.normal(size=(count, 6, 3))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    if corners:
        return eta * direction, eps * rng.choice([-1.0, 1.0], (count, 6)), \
            eps * rng.choice([-1.0, 1.0], (count, 6))
    radius = eta * rng.uniform(size=(count, 6, 1)) ** (1 / 3)
    return (radius * direction, rng.uniform(-eps, eps, (count, 6)),
            rng.uniform(-eps, eps, (count, 6)))


@pytest.mark.parametrize("corners", [False, True])
@pytest.mark.parametrize("eps, eta", [(1e-4, 1e-6), (1e-2, 1e-3), (5e-2, 0.0), (0.0, 5e-3)])
def test_exact_installation_errors_never_exceed_bound_10(eps, eta, corners):
    """Exact, nonlinear readings of real units (8)–(9) minus the nominal ones stay within (10),
    over 20 000 motion states in the envelope (half on its boundary) and errors in (ε, η)."""
    envelope = MotionEnvelope(specific_force=9.81, omega_max=32.0, angular_accel=200.0)
    count, nominal = 20000, six_axis(0.01)
    rng = np.random.default_rng(11)
    motion = envelope.sample(rng, count // 2)
    edge = envelope.sample(rng, count // 2, on_boundary=True)
    motion = Motion(*(np.vstack([getattr(motion, f), getattr(edge, f)])
                      for f in ("specific_force", "omega", "angular_accel")))
    real = nominal.perturbed(*draw_installation_errors(rng, count, eps, eta, corners))
    change = readings(real, motion) - readings(nominal, motion)
    bound = installation_coefficients(envelope, 0.01).reading_error(eps, eta)
    assert np.abs(change).max() <= bound
    assert np.abs(change).max() > 0.05 * bound  # the sample does probe the bound


def test_first_order_change_is_the_linearisation_of_1():
    """The printed first-order δA matches the exact change of (1) to second order: halving the
    errors quarters the residual."""
    envelope = MotionEnvelope(9.81, 32.0, 200.0)
    motion = envelope.sample(np.random.default_rng(3), 500)
    nominal = six_axis(0.01)
    dp, dl, dm = draw_installation_errors(np.random.default_rng(4), 500, 1e-3, 1e-4, False)
    residuals = []
    for scale in (1.0, 0.5):
        exact = readings(nominal.perturbed(scale * dp, scale * dl, scale * dm), motion) \
            - readings(nominal, motion)
        linear = reading_change_first_order(nominal, motion, scale * dp, scale * dl, scale * dm)
        residuals.append(np.abs(exact - linear).max())
        assert residuals[-1] < 0.01 * np.abs(exact).max()
    assert residuals[1] / residuals[0] == pytest.approx(0.25, rel=0.1)
