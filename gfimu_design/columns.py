"""The one list of every key and column the tool writes (JSON, CSV, tables for people).

A key names its quantity and its SI unit (``lever_arm_m``); the JSON keys of the CLI are an
interface contract that other tools read, so rename nothing here. Each entry gives the label
people read and the :class:`~gfimu_design.units.Kind` that picks its datasheet unit (None for
words and plain numbers).
"""

from __future__ import annotations

from .units import (ACCELERATION, ANGLE, ANGULAR_ACCELERATION, ANGULAR_RATE, LENGTH, Kind)

MISALIGNMENT_COEFF = Kind("a misalignment coefficient", (1, -2, -1), "m/s^2/rad", "")
POSITION_COEFF = Kind("a position coefficient", (0, -2, 0), "1/s^2", "")

COLUMNS: dict[str, tuple[str, Kind | None]] = {
    # settings
    "convention": ("rate-error convention", None),
    "bound": ("installation bound", None),
    "relative_error": ("relative-error limit r of (5)", None),
    # inputs
    "lever_arm_m": ("lever arm v", LENGTH),
    "accel_error_m_s2": ("accelerometer error ΔA^max", ACCELERATION),
    "omega_min_rad_s": ("smallest rate ω*", ANGULAR_RATE),
    "rate_error_rad_s": ("rate tolerance Δω*", ANGULAR_RATE),
    "specific_force_m_s2": ("largest specific force |W0|", ACCELERATION),
    "omega_max_rad_s": ("largest rate ω", ANGULAR_RATE),
    "angular_accel_rad_s2": ("largest angular acceleration |ω̇|", ANGULAR_ACCELERATION),
    # results of (3)–(7)
    "omega_minmin_rad_s": ("lowest measurable rate Ω_minmin (6)", ANGULAR_RATE),
    "rate_error_opt_rad_s": ("rate error at Ω_minmin, Δω** (6)", ANGULAR_RATE),
    "omega_lower_rad_s": ("region boundary Ω'(Δω*) (5)", ANGULAR_RATE),
    "accel_error_budget_m_s2": ("accelerometer error budget ΔA^maxmax (7)", ACCELERATION),
    "in_effective_region": ("ω* inside the effective region (5)", None),
    # results of (10)
    "misalignment_coeff_m_s2_per_rad": ("coefficient of ε in (10)", MISALIGNMENT_COEFF),
    "position_coeff_per_s2": ("coefficient of η in (10)", POSITION_COEFF),
    "misalignment_tol_max_rad": ("largest ε, with η = 0", ANGLE),
    "position_tol_max_m": ("largest η, with ε = 0", LENGTH),
}
