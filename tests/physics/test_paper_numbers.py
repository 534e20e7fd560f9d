"""The paper's own numbers, reproduced: Table 1, Figs. 3–5, relations (4)–(7) and (10)."""

import math

import numpy as np
import pytest

from gfimu_design.physics.accuracy import (
    accel_error_budget,
    omega_minmin,
    omega_threshold,
    optimal_rate_error,
    rate_error_max,
    region_lower_boundary,
)
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.installation import installation_coefficients

# Table 1: Ω_minmin (°/s) against ΔA^max (m/s²), v = 0.1 m, as printed.
TABLE_1 = [
    (0.0001, 3.14), (0.00025, 4.96), (0.0005, 7.02), (0.001, 9.93), (0.0025, 15.70),
    (0.005, 22.20), (0.01, 31.39), (0.025, 49.64), (0.05, 70.21), (0.1, 99.29),
]
TABLE_1_RTOL = 1e-3  # paper.md: printed values sit ~0.05 % high (π taken as 3.14)


@pytest.mark.parametrize("accel_error, printed_deg_s", TABLE_1)
def test_table_1_omega_minmin(accel_error, printed_deg_s):
    """Table 1, all ten rows, paper convention, within 0.1 %."""
    computed = math.degrees(omega_minmin(accel_error, lever_arm=0.1, convention="paper"))
    assert computed == pytest.approx(printed_deg_s, rel=TABLE_1_RTOL)


def test_table_1_rounding_is_pi_as_3_14():
    """Table 1's deviation is the paper's conversion with π ≈ 3.14: then every row rounds."""
    for accel_error, printed in TABLE_1:
        as_printed = omega_minmin(accel_error, 0.1, convention="paper") * 180.0 / 3.14
        assert round(as_printed, 2) == pytest.approx(printed, abs=0.011)


def test_fig_4_curve():
    """Fig. 4: Ω_minmin (rad/s) against ΔA^max in (0, 0.1] m/s², v = 0.1 m, 50 points.

    (6): Ω_minmin = sqrt(3·ΔA^max/v); the curve is increasing and concave, and ends at
    sqrt(3) rad/s at ΔA^max = 0.1 m/s² (the figure's last point, ≈ 1.73 rad/s).
    """
    accel = np.linspace(0.002, 0.1, 50)
    curve = omega_minmin(accel, 0.1, convention="paper")
    np.testing.assert_allclose(curve, np.sqrt(3 * accel / 0.1), rtol=1e-12)
    assert np.all(np.diff(curve) > 0) and np.all(np.diff(curve, 2) < 0)
    assert curve[-1] == pytest.approx(math.sqrt(3.0), rel=1e-12)
    for accel_error, printed in TABLE_1:  # rows of Table 1 that lie on the 0.002 grid
        on_grid = np.isclose(accel, accel_error, rtol=1e-9)
        if on_grid.any():
            assert math.degrees(curve[on_grid][0]) == pytest.approx(printed, rel=TABLE_1_RTOL)


@pytest.mark.parametrize("convention", ["paper", "exact"])
def test_fig_3_boundary_minimum_is_relation_6(convention):
    """Fig. 3 / (5)–(6): Ω'(Δω*) is lowest at Δω** where its two branches meet."""
    accel, v = 1e-3, 0.1
    rate_errors = np.geomspace(1e-4, 10.0, 200001)
    boundary = region_lower_boundary(rate_errors, accel, v, convention=convention)
    best = np.argmin(boundary)
    assert rate_errors[best] == pytest.approx(optimal_rate_error(accel, v,
                                                                 convention=convention), rel=1e-4)
    assert boundary[best] == pytest.approx(omega_minmin(accel, v, convention=convention),
                                           rel=1e-4)
    # left of Δω** the accelerometer branch (4) rules, right of it the 50 % branch 2·Δω*
    left, right = rate_errors[: best - 10], rate_errors[best + 10:]
    np.testing.assert_allclose(boundary[: best - 10],
                               omega_threshold(accel, v, left, convention), rtol=1e-12)
    np.testing.assert_allclose(boundary[best + 10:], 2 * right, rtol=1e-12)


def test_relation_6_printed_form():
    """(6) as printed: Δω** = sqrt(3·ΔA/(4v)) and Ω_minmin = 2·Δω** = sqrt(3·ΔA/v)."""
    accel, v = 2.5e-3, 0.05
    assert optimal_rate_error(accel, v, convention="paper") == pytest.approx(
        math.sqrt(3 * accel / (4 * v)), rel=1e-12)
    assert omega_minmin(accel, v, convention="paper") == pytest.approx(
        math.sqrt(3 * accel / v), rel=1e-12)


def test_relative_error_limit_is_a_parameter():
    """(5) with r instead of the paper's 50 %: the second branch is Δω*/r."""
    boundary = region_lower_boundary(1.0, 1e-9, 0.1, relative_error=0.2)
    assert boundary == pytest.approx(1.0 / 0.2, rel=1e-12)


@pytest.mark.parametrize("omega_star", [1.0, 10.0, 100.0])
def test_fig_5_lines(omega_star):
    """Fig. 5 / (7): on log–log axes, ΔA^maxmax against Δω*^max is a line of slope 1 per ω*,
    at height (2/3)·ω*·v: lines for ω* a decade apart lie a decade apart."""
    v = 0.1
    rate_errors = np.geomspace(1e-4, 1e-1, 30)
    budget = accel_error_budget(omega_star, rate_errors, v, convention="paper")
    slope, intercept = np.polyfit(np.log10(rate_errors), np.log10(budget), 1)
    assert slope == pytest.approx(1.0, abs=1e-12)
    assert 10**intercept == pytest.approx(2.0 / 3.0 * omega_star * v, rel=1e-10)


def test_budget_7_inverts_3():
    """(7) is (3) solved for ΔA: at the budget, the rate error at ω* equals Δω* exactly."""
    for convention in ("paper", "exact"):
        budget = accel_error_budget(5.0, 0.01, 0.02, convention)
        assert rate_error_max(budget, 5.0, 0.02, convention) == pytest.approx(0.01, rel=1e-14)


def test_exact_convention_is_half_the_printed_coefficient():
    """The derived first-order worst case of (2) is 3ΔA/(4ωv); the printed (3) is 3ΔA/(2ωv)."""
    assert rate_error_max(1e-3, 2.0, 0.1, "exact") == pytest.approx(3e-3 / (4 * 2.0 * 0.1))
    assert rate_error_max(1e-3, 2.0, 0.1, "paper") == pytest.approx(3e-3 / (2 * 2.0 * 0.1))


def test_worked_example_of_10():
    """Worked example of (10): |W0| = 9.81 m/s², ω = 32 rad/s, ω̇ = 0, v = 0.01 m gives
    43·ε + 2048·η ≤ ΔA^max (coefficients to the printed precision)."""
    coeffs = installation_coefficients(MotionEnvelope(9.81, 32.0, 0.0), 0.01)
    assert round(coeffs.misalignment_coeff_m_s2_per_rad) == 43
    assert coeffs.misalignment_coeff_m_s2_per_rad == pytest.approx(
        (9.81 + 2 * 0.01 * 32**2) * math.sqrt(2), rel=1e-14)
    assert coeffs.position_coeff_per_s2 == 2048.0


def test_10_with_angular_acceleration():
    """(10): ω̇ enters both coefficients: v·|ω̇|·√2 before ε and |ω̇| before η."""
    base = installation_coefficients(MotionEnvelope(9.81, 32.0, 0.0), 0.01)
    spun = installation_coefficients(MotionEnvelope(9.81, 32.0, 100.0), 0.01)
    assert spun.misalignment_coeff_m_s2_per_rad - base.misalignment_coeff_m_s2_per_rad == (
        pytest.approx(0.01 * 100.0 * math.sqrt(2), rel=1e-12))
    assert spun.position_coeff_per_s2 - base.position_coeff_per_s2 == pytest.approx(100.0)


def test_vectorised_over_design_points():
    """Arrays in, arrays out: each point equals the scalar evaluation."""
    rng = np.random.default_rng(1)
    accel, v = rng.uniform(1e-5, 1e-2, 100), rng.uniform(0.01, 0.5, 100)
    out = omega_minmin(accel, v, convention="exact")
    assert out.shape == (100,)
    assert out[17] == omega_minmin(float(accel[17]), float(v[17]), convention="exact")
