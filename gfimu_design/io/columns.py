"""The one list of every key and column the tool writes (JSON, CSV, tables for people).

A key names its quantity and its SI unit (``lever_arm_m``); the JSON keys of the CLI are an
interface contract that other tools read, so rename nothing here. Each entry gives the label
people read and the :class:`~gfimu_design.io.units.Kind` that picks its datasheet unit (None for
words and plain numbers).
"""

from __future__ import annotations

from ..buying.purchase import PURCHASE_KEYS
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from ..physics.grades import GRADES
from .units import (
    ACCELERATION,
    ANGLE,
    ANGULAR_ACCELERATION,
    ANGULAR_RATE,
    LENGTH,
    NOISE_DENSITY,
    RATIO,
    Kind,
)

MISALIGNMENT_COEFF = Kind("a misalignment coefficient", (1, -2, -1), "m/s^2/rad", "")
POSITION_COEFF = Kind("a position coefficient", (0, -2, 0), "1/s^2", "")

COLUMNS: dict[str, tuple[str, Kind | None]] = {
    # settings
    "convention": ("rate-error convention", None),
    "bound": ("installation bound", None),
    "grade": ("what the grade is", None),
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
    "accel_error_budget_first_order_m_s2": ("first-order budget (7), without 1 − Δω*/(2ω*)",
                                            ACCELERATION),
    "in_effective_region": ("ω* inside the effective region (5)", None),
    # results of (10)
    "misalignment_coeff_m_s2_per_rad": ("coefficient c_ε of ε, installation bound",
                                        MISALIGNMENT_COEFF),
    "position_coeff_per_s2": ("coefficient c_η of η, installation bound", POSITION_COEFF),
    "misalignment_tol_max_rad": ("largest ε, with η = 0", ANGLE),
    "position_tol_max_m": ("largest η, with ε = 0", LENGTH),
    # allocation
    "status": ("status", None),
    "path": ("solved by", None),
    "reason": ("reason", None),
    "combination": ("combination of error terms", None),
    "sensor_error_m_s2": ("sensor's own error", ACCELERATION),
    "installation_error_m_s2": ("installation error (ε, η)", ACCELERATION),
    "total_error_m_s2": ("total accelerometer error", ACCELERATION),
    "budget_used": ("share of the budget used", RATIO),
    "bias_m_s2": ("bias", ACCELERATION),
    "scale_factor": ("scale-factor error", RATIO),
    "cross_axis": ("cross-axis error", RATIO),
    "noise_density_m_s2_per_rthz": ("noise density", NOISE_DENSITY),
    "misalignment_tol_rad": ("residual misalignment ε", ANGLE),
    "position_tol_m": ("residual position error η", LENGTH),
    "cost": ("cost", None),
    "size_cost": ("size cost", None),
    "budget_marginal_cost_per_m_s2": ("marginal cost of the budget (d cost/d ΔA)", None),
    "budget_elasticity": ("budget elasticity (d ln cost/d ln ΔA)", None),
    "binding": ("binding bounds", None),
    "force_parallel_m_s2": ("largest specific force along the axis F∥", ACCELERATION),
    "force_orthogonal_m_s2": ("largest specific force across the axis F⊥", ACCELERATION),
    "noise_gain_rthz": ("noise gain k·√B (√Hz)", None),
    "lever_arm_min_feasible_m": ("smallest feasible lever arm", LENGTH),
    "lever_arm_min_feasible_rtol": ("  found to within (a grid, no closed form)", RATIO),
    "rate_error_min_feasible_rad_s": ("smallest feasible Δω*", ANGULAR_RATE),
    "pareto": ("on the size–cost Pareto front", None),
    # the complete sheet (buying.purchase)
    "accelerometer_sites": ("points they sit at", None),
    "measurement_range_m_s2": ("measurement range, each accelerometer", ACCELERATION),
    "range_headroom": ("headroom of the range above F∥", RATIO),
    "noise_bandwidth_hz": ("noise bandwidth B (Hz)", None),
    "noise_sigmas": ("noise multiple k", None),
    "noise_sigma_m_s2": ("noise σ = N·√B", ACCELERATION),
    "noise_k_sigma_m_s2": ("noise taken as k·σ", ACCELERATION),
    "temperature_low_c": ("lowest temperature (°C)", None),
    "temperature_high_c": ("highest temperature (°C)", None),
    # parts checked against the sheet (buying.parts)
    "part": ("part", None), "meets": ("meets", None),
    "failing": ("failing", None), "not_given": ("lines the datasheet does not give", None),
    "axes": ("axes", None), "source": ("source", None),
    "range_m_s2": ("range", ACCELERATION),
    **{f"{line}_margin": (f"{label} margin (×)", None) for line, label in (
        ("range", "range"), ("noise_density", "noise"), ("bandwidth", "bandwidth"),
        ("bias", "bias"), ("scale_factor", "scale-factor"))},
    "usable": ("usable", None),
    "assumed": ("lines not backed by the datasheet (assumed)", None),
    "yield_model_basis": ("what its figures' spec types mean for --yield-model", None),
    "needs": ("what it must give where its datasheet is silent", None),
    "needs_noise_density_m_s2_per_rthz": ("needs noise density (not given)", NOISE_DENSITY),
    "needs_noise_bandwidth_hz": ("needs bandwidth, Hz (not given)", None),
    "needs_bias_m_s2": ("needs bias (not given)", ACCELERATION),
    "needs_scale_factor": ("needs scale factor (not given)", RATIO),
    "best_rate_error_rad_s": ("smallest Δω* it reaches here", ANGULAR_RATE),
    "lever_arm_min_m": ("smallest lever arm it needs", LENGTH),
    "scale_factor_residual": ("scale factor left by calibration", RATIO),
    "cross_axis_residual": ("cross-axis left by calibration", RATIO),
    "calibration_route": ("calibration route", None),
    "calibration_reason": ("calibration: what it reaches, or why none", None),
    "reallocation_status": ("re-allocated", None),
    "reallocation_reason": ("why not", None), "reallocation_cost": ("then cost", None),
    "parts_checked": ("parts checked", None), "parts_meeting": ("parts meeting the sheet", None),
    "parts_usable": ("parts with a feasible re-allocation", None),
    # the joint grade
    "witness_rate_error_rad_s": ("rate error its witness attains", ANGULAR_RATE),
    "certified_upper_rad_s": ("certified upper bound of the rate error", ANGULAR_RATE),
    "certificate_gap": ("certified bound over the witness (the sheet at most this much "
                        "stricter than needed)", None),
    "exchange_iterations": ("exchange iterations", None),
    "search_nodes": ("branch-and-bound nodes", None),
    "witness": ("witness (a unit and state attaining it)", None),
    # the yield grade (derivation.yield_allocation)
    "yield_asked": ("yield asked: fraction of units within Δω*", RATIO),
    "screened_fraction": ("units an unscreened production has outside the box (screened)",
                          RATIO),
    "yield_estimate": ("fraction of the drawn units proved within Δω*", RATIO),
    "yield_lower_bound": ("its 95 % lower bound (Clopper–Pearson)", RATIO),
    "units_drawn": ("units drawn to certify it (fresh)", None),
    "units_failing": ("units beyond Δω* (undecided ones counted)", None),
    "units_undecided": ("units left undecided by the search", None),
    "ppm_out_of_spec": ("out of spec, estimate (ppm)", None),
    "ppm_upper_bound": ("out of spec, 95 % upper bound (ppm)", None),
    "cpk": ("Cpk of the units' worst rate error (upper limit Δω*)", None),
    "worst_unit_rate_error_rad_s": ("worst unit drawn, at its worst state (the witness)",
                                    ANGULAR_RATE),
    "yield_model": ("production model", None),
    "yield_contributors": ("contributions to the failures", None),
    "tolerance_shares": ("each tolerance's share of the worst state's rate error", None),
    "yield_curve": ("yield against Δω*", None),
    "replayed_rate_error_rad_s": ("rate error replayed", ANGULAR_RATE),
    "claimed_rate_error_rad_s": ("rate error the witness claims", ANGULAR_RATE),
    "agrees": ("agrees to 1e-9", None),
    "legal": ("a legal unit of its sheet (inside its box)", None),
    "illegal": ("where it leaves the box", None),
    "points": ("design points", None),
    "study": ("study", None),
    "out": ("written to", None),
    "tables": ("tables", None),
    "rows": ("rows", None),
    "infeasible_rows": ("infeasible rows", None),
    "share_of_budget": ("share of the budget", RATIO),
    # verification
    "draws": ("draws", None),
    "samples": ("samples", None),
    "components": ("rate components ≥ ω*", None),
    "max_rate_error_rad_s": ("largest rate error", ANGULAR_RATE),
    "p999_rate_error_rad_s": ("99.9th percentile of the rate error", ANGULAR_RATE),
    "fraction_above": ("fraction above Δω*", RATIO),
    "promised_fraction": ("fraction promised", RATIO),
    "margin": ("margin Δω*/largest error", None),
    "worst_to_prediction": ("worst / exact first-order prediction", None),
    "verdict": ("verdict", None),
    "seed": ("seed", None),
    # designs chosen (buying.design_choice)
    "parts_considered": ("parts considered", None),
    "candidates_searched": ("candidates searched (certified)", None),
    "designs_found": ("designs certified to meet Δω*, every line backed", None),
    "pareto_designs": ("on the Pareto front (size, calibration)", None),
    "designs_needing_figures": ("designs that need a figure no datasheet gives (apart)", None),
    "needs_text": ("what the part must give (not in its datasheet)", None),
    "assumptions": ("assumed by every design", None),
    "packages": ("packages of the part", None),
    "grade_reason": ("why this grade", None),
    "buy": ("the buy", None), "buildable": ("buildable as it stands", None),
    "buildable_reason": ("why (buildable or not)", None),
    "closest": ("the closest design", None),
    "designs_here": ("designs choose certifies here", None),
    "changes": ("what would work, each alone", None), "change": ("change", None),
    "text": ("what", None), "within_limits": ("within the limits stated", None),
    "maker": ("maker", None),
    "revision": ("datasheet revision", None),
    "housing_volume_m3": ("volume of the housing it fits (m³)", None),
    "route_misalignment_rad": ("ε the route reaches", ANGLE),
    "route_position_m": ("η the route reaches", LENGTH),
    "line": ("line", None), "sheet": ("the sheet asks", None),
    "the design gives": ("the design gives", None),
    "given by": ("given by", None), "pass/fail": ("pass/fail", None),
    "parts_cost": ("parts cost (packages × price)", None), "currency": ("currency", None),
    # a part characterized from its bench log
    "log": ("bench log", None), "rate_hz": ("sample rate (Hz)", None),
    "uncertainty": ("uncertainty of the Allan deviation asked for", RATIO),
    "worst_axis": ("worst axis (noise)", None), "axis": ("axis", None),
    "bias_instability_m_s2": ("bias instability (Allan minimum / 0.664)", ACCELERATION),
    "bias_instability_tau_s": ("at τ (s)", None),
    "bias_instability_is_upper_bound": ("upper bound only (record too short)", None),
    "bias_instability_status": ("bias instability read as", None),
    "record_length_s": ("record length (s)", None),
    "record_length_needed_s": ("record needed for that uncertainty (s)", None),
    "bias_random_walk_m_s2_per_rts": ("bias random walk K (m/s²/√s)", None),
    "catalogue_entry": ("catalogue entry", None),
    "config_written": ("config file written", None),
    "column": ("column", None), "bias_m_s2_sd": ("bias σ", ACCELERATION),
    "scale_factor_sd": ("scale factor σ", RATIO),
    "misalignment_rad": ("misalignment (real axis from nominal)", ANGLE),
    "misalignment_rad_sd": ("misalignment σ", ANGLE),
    "position_error_m": ("position error (from nominal)", LENGTH),
    "position_error_m_sd": ("position error σ", LENGTH),
    "gravity_m_s2": ("gravity magnitude taken", ACCELERATION),
    "residual_rms_m_s2": ("static poses' residual after calibration (rms)", ACCELERATION),
    "poses": ("static poses", None),
    "reading_noise_m_s2": ("readings' noise σ per sample, N·√(f/2)", ACCELERATION),
    "rotating_s": ("rotating phase used (s)", None),
    "rotating_residual_rms_m_s2": ("rotating phase's residual (rms)", ACCELERATION),
    "gyro_frame_rad": ("gyroscopes' frame to the accelerometers' (rotation vector)", ANGLE),
    "gyro_frame_rad_sd": ("that rotation's σ, per component", ANGLE),
    "positions_estimated": ("positions estimated", None),
    "position_size_from_recording": ("the array's overall size from the recording", None),
    "positions_note": ("positions", None),
    "confidence": ("confidence", RATIO),
    "key": ("line", None), "limit_si": ("limit", None),
    "estimate_si": ("the unit's figure", None),
    "how": ("how to decide, or why not", None),
    "pose_s": ("each pose (s)", None), "rotation_rad_s": ("rate table's rate", ANGULAR_RATE),
    "rotation_s_per_axis": ("rotation about each axis (s)", None),
    "recording_s": ("recording, poses and rotations (s)", None),
    "misalignment_reached_rad": ("ε the plan reaches", ANGLE),
    "position_reached_m": ("η the plan reaches", LENGTH),
    "compared_samples": ("rotating samples compared (no gyroscope saturated)", None),
    "error_median_rad_s": ("median error of |ω_j| against the gyroscopes", ANGULAR_RATE),
    "error_p95_rad_s": ("95th percentile of that error", ANGULAR_RATE),
    "inside_band_fraction": ("samples inside the predicted 3σ band", RATIO),
    "saturated_samples": ("samples where a gyroscope saturates", None),
    "median_rate_while_saturated_rad_s": ("median |ω| from the accelerometers there",
                                           ANGULAR_RATE),
    "rigid_residual_median_m_s2": ("rigid-body fit: median residual of its samples",
                                   ACCELERATION),
    "rigid_error_median_rad_s": ("rigid-body fit: median error of |ω_j|", ANGULAR_RATE),
    "rigid_error_p95_rad_s": ("rigid-body fit: 95th percentile of that error", ANGULAR_RATE),
    "rigid_inside_band_fraction": ("rigid-body fit: samples inside its own 3σ band", RATIO),
    "rigid_median_rate_while_saturated_rad_s": ("rigid-body fit: median |ω| where saturated",
                                                 ANGULAR_RATE),
    # arrays
    "layout": ("layout", None),
    "housing": ("housing the layout fits", None),
    "layouts": ("layouts compared", None),
    "remedies": ("ways out (each alone)", None),
    "cost_per_accelerometer": ("cost per accelerometer", None),
    "accelerometers": ("accelerometers", None),
    "positions_m": ("positions (x, y, z), m", None),
    "mount": ("mount (single or triads)", None),
    "axis_mode": ("axes searched (radial or free)", None),
    "criterion": ("criterion searched", None),
    "criterion_value": ("criterion's value", None),
    "start": ("start the optimum came from", None),
    "cost_ratio": ("cost / best built-in layout's", None),
    "baseline_layout": ("best built-in layout of the same count", None),
    "baseline_cost": ("its cost", None),
    "crb_worst_component": ("Cramér–Rao bound, worst component (σ/(v·|ω|))", None),
    "crb_largest": ("Cramér–Rao bound, largest in any direction (σ/(v·|ω|))", None),
    "crb_isotropic": ("isotropic figure √(3/(2N)) (σ/(v·|ω|))", None),
    "crb_attainable": ("least any array reaches (σ/(v·|ω|))", None),
    "rate_error_gain_per_m": ("rate-error gain ‖g_j‖₁/2 (1/m)", None),
    "rate_error_gain_least_per_m": ("least gain any array in the housing reaches (1/m)", None),
    "rate_directions": ("rates the sheet covers", None),
    "accelerometer": ("accelerometer", None),
    "rank": ("rank of (1), of 12 unknowns", None),
    "condition": ("condition number", None),
    "observed": ("observed", None),
    "unobserved": ("not observed", None),
    "observes_rate": ("observes ω (without integration)", None),
    "observes_signs": ("observes the relative signs of ω", None),
    "rate_error_gain_x_per_m": ("rate-error gain, x (1/m)", None),
    "rate_error_gain_y_per_m": ("rate-error gain, y (1/m)", None),
    "rate_error_gain_z_per_m": ("rate-error gain, z (1/m)", None),
    "rate_error_coefficient": ("k of (3) for this geometry", None),
    "x_m": ("x", LENGTH), "y_m": ("y", LENGTH), "z_m": ("z", LENGTH),
    "ex": ("e_x", None), "ey": ("e_y", None), "ez": ("e_z", None),
    "lambda_rad": ("λ", ANGLE), "mu_rad": ("μ", ANGLE),
    "feasible_points": ("feasible points", None),
    "infeasible_points": ("infeasible points", None),
    "pareto_points": ("points on the Pareto front", None),
}
COLUMNS.update({f"reallocation_{TOLERANCE_KEYS[name]}": (f"then {short}",
                                                          COLUMNS[TOLERANCE_KEYS[name]][1])
                for name, short in (("bias", "bias"), ("scale_factor", "scale factor"),
                                    ("cross_axis", "cross-axis"), ("noise_density", "noise"),
                                    ("misalignment", "ε"), ("position", "η"))})
COLUMNS.update({"joint_status": ("status of the joint sheet", None),
                "joint_reason": ("its reason", None),
                "joint_cost": ("cost of the joint sheet", None),
                "joint_cost_ratio": ("this sheet's cost / the joint sheet's", None)})
for _name, _key in TOLERANCE_KEYS.items():
    COLUMNS[f"joint_{_key}"] = (f"{COLUMNS[_key][0]}, joint sheet", COLUMNS[_key][1])
    COLUMNS[f"joint_looser_{_name}"] = ("  looser than this sheet by (×)", None)

SHEET_SECTION = "Requirement sheet (to buy against)"
DESIGN_SECTION = "Design point"
REQUIREMENT_SECTIONS = (
    (SHEET_SECTION, ("bound", "grade", *(TOLERANCE_KEYS[n] for n in TOLERANCES),
                     "calibration_route", "calibration_reason")),
    ("Joint worst case (certified)", ("witness_rate_error_rad_s", "certified_upper_rad_s",
                                      "certificate_gap", "exchange_iterations",
                                      "search_nodes")),
    ("Yield (certified unit by unit on units drawn from the production model)",
     ("yield_asked", "screened_fraction", "yield_estimate", "yield_lower_bound", "units_drawn",
      "units_failing",
      "units_undecided", "ppm_out_of_spec", "ppm_upper_bound", "cpk",
      "worst_unit_rate_error_rad_s", "yield_model")),
    (DESIGN_SECTION, ("layout", "convention", "combination", "lever_arm_m",
                      "omega_min_rad_s", "rate_error_rad_s", "specific_force_m_s2",
                      "omega_max_rad_s", "angular_accel_rad_s2")),
    ("Budget (7) and the motion at the accelerometers",
     ("accel_error_budget_m_s2", "accel_error_budget_first_order_m_s2",
      "force_parallel_m_s2", "force_orthogonal_m_s2",
      "noise_gain_rthz", "misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2")),
    ("What it stands on", PURCHASE_KEYS),
    ("Totals", ("sensor_error_m_s2", "installation_error_m_s2", "total_error_m_s2",
                "budget_used")),
    ("Optimum", ("status", "path", "reason", "cost", "size_cost",
                 "budget_marginal_cost_per_m_s2", "budget_elasticity", "binding",
                 "lever_arm_min_feasible_m", "lever_arm_min_feasible_rtol",
                 "rate_error_min_feasible_rad_s")),
    ("The joint grade's sheet beside it (--bound joint, the default: certified, the sheet "
     "to procure against)", ("joint_status", "joint_reason",
                             *(f"joint_{part}" for name in TOLERANCES
                               for part in (TOLERANCE_KEYS[name], f"looser_{name}")),
                             "joint_cost", "joint_cost_ratio")),
)
"""The sections of a requirement record, in the order people read them (terminal, workbook):
the sheet to buy against first, with its grade."""

COMPARISONS = {"accel_error_budget_first_order_m_s2": "accel_error_budget_m_s2"}
"""Lines shown only where they differ from the line they compare with."""
USUAL = {"budget_used": 1.0}
"""Lines shown only where they differ from their usual value (a binding budget is used
whole)."""


CERTIFIED_UNSHOWN = ("budget_used",)
"""Lines not shown for a certified (or the yield) grade's sheet: it is held to the certified
bound of the joint worst case (or of each unit's), not to the budget (7) of separately
maximised terms, so the share of that budget its tolerances would use (above 100 %: the
sheet is looser) says nothing of it."""


def redundant(key: str, record: dict) -> bool:
    """Whether line ``key`` only repeats another line or its usual value, or says nothing of
    a certified grade's sheet (CERTIFIED_UNSHOWN)."""
    grade = GRADES.get(record.get("bound", ""))
    if key in CERTIFIED_UNSHOWN and grade is not None and (grade.certified
                                                           or grade.statistical):
        return True
    value = record[key]
    if key in COMPARISONS:
        return value == record.get(COMPARISONS[key])
    return key in USUAL and value is not None and abs(value - USUAL[key]) <= 1e-9
