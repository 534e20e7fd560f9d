"""Every relation of the paper for one design point, on the paper's worked example by default.

A design point is a lever arm v, the smallest rate ω* at which the rate must be known within
Δω*, and a motion envelope (largest |W0|, ω, |ω̇|). :func:`design_summary` chains (7) → (5)–(6)
→ (10): the accelerometer error budget, the effective region of a unit whose accelerometers
meet that budget, and the installation coefficients with the largest ε (or η) that the budget
alone would admit.
"""

from __future__ import annotations

from ..physics.accuracy import (
    DEFAULT_CONVENTION,
    DEFAULT_RELATIVE_ERROR,
    accel_error_budget,
    omega_minmin,
    optimal_rate_error,
    region_lower_boundary,
)
from ..physics.checks import not_below, positive
from ..physics.constants import DEG_TO_RAD, REV_TO_RAD
from ..physics.envelope import MotionEnvelope
from ..physics.grades import PAPER_BOUND
from ..physics.installation import installation_coefficients

WORKED_EXAMPLE = {
    "lever_arm": 0.01,
    "omega_min": 1.0 * REV_TO_RAD,
    "rate_error": 1.0 * DEG_TO_RAD,
    "envelope": MotionEnvelope(specific_force=9.81, omega_max=32.0, angular_accel=0.0),
}
"""Built-in defaults: the paper's worked example of (10) (|W0| = 9.81 m/s², ω = 32 rad/s,
ω̇ = 0, v = 0.01 m), with ω* = 1 rev/s and Δω* = 1 °/s chosen for the budget (7), which the
paper's example does not state."""


def design_summary(lever_arm, omega_min, rate_error, envelope: MotionEnvelope,
                   convention=DEFAULT_CONVENTION, relative_error=DEFAULT_RELATIVE_ERROR,
                   bound=PAPER_BOUND) -> dict:
    """The budget (7), effective region (5)–(6) and installation coefficients (10), SI keys."""
    v = positive(lever_arm, "lever_arm")
    not_below(envelope.omega_max, "omega_max", positive(omega_min, "omega_min"), "omega_min")
    budget = accel_error_budget(omega_min, rate_error, v, convention)
    coeffs = installation_coefficients(envelope, v, bound)
    return {
        "convention": convention,
        "bound": bound,
        "relative_error": relative_error,
        "lever_arm_m": v,
        "omega_min_rad_s": omega_min,
        "rate_error_rad_s": rate_error,
        "specific_force_m_s2": envelope.specific_force,
        "omega_max_rad_s": envelope.omega_max,
        "angular_accel_rad_s2": envelope.angular_accel,
        "accel_error_budget_m_s2": budget,
        "omega_minmin_rad_s": omega_minmin(budget, v, relative_error, convention),
        "rate_error_opt_rad_s": optimal_rate_error(budget, v, relative_error, convention),
        "omega_lower_rad_s": region_lower_boundary(rate_error, budget, v, relative_error,
                                                   convention),
        "in_effective_region": bool(rate_error <= relative_error * omega_min),
        "misalignment_coeff_m_s2_per_rad": coeffs.misalignment_coeff_m_s2_per_rad,
        "position_coeff_per_s2": coeffs.position_coeff_per_s2,
        "misalignment_tol_max_rad": budget / coeffs.misalignment_coeff_m_s2_per_rad,
        "position_tol_max_m": budget / coeffs.position_coeff_per_s2,
    }
