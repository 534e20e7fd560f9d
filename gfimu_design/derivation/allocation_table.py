"""The allocation table: its columns, and how the tolerances of every design point (solved
or not) become its row — the budget (7) and what each tolerance spends of it, the cost, which
bounds bind, the reason of a point that failed, and the smallest lever arm and Δω* the best
achievable tolerances allow. Shared by every path and grade of :mod:`.allocation`,
:mod:`.lever_arm_allocation` and :mod:`.joint_allocation`."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..physics.grades import GRADES
from ..physics.sensor import Affine
from .choices import ACCEPTED
from .design_points import Designs
from .tolerances import SENSOR_TOLERANCES, TOLERANCE_KEYS, TOLERANCES, Tolerance

ALLOCATION_COLUMNS = (
    "status", "path", "reason", "convention", "bound", "combination",
    "lever_arm_m", "omega_min_rad_s", "rate_error_rad_s", "specific_force_m_s2",
    "omega_max_rad_s", "angular_accel_rad_s2", "accel_error_budget_m_s2",
    "accel_error_budget_first_order_m_s2",
    "sensor_error_m_s2", "installation_error_m_s2", "total_error_m_s2", "budget_used",
    "bias_m_s2", "scale_factor", "cross_axis", "noise_density_m_s2_per_rthz",
    "misalignment_tol_rad", "position_tol_m",
    "cost", "budget_marginal_cost_per_m_s2", "budget_elasticity", "binding",
    "force_parallel_m_s2", "force_orthogonal_m_s2", "noise_gain_rthz",
    "misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2",
    "lever_arm_min_feasible_m", "rate_error_min_feasible_rad_s",
)
"""Columns of an allocation table (one row per design point), in order."""

JOINT_COLUMNS = ("witness_rate_error_rad_s", "certified_upper_rad_s", "certificate_gap",
                 "tolerance_shares", "exchange_iterations", "search_nodes")
"""Columns a ``joint`` allocation adds: the rate error its witness attains, the certified
upper bound over every state, their ratio (``certificate_gap``: the exact worst case lies
between them, so the sheet is at most that much stricter, in rate error, than the physics
needs), each tolerance's share of the worst state's error (``tolerance_shares``, JSON text:
:mod:`gfimu_design.derivation.tolerance_shares`), and the work of the exchange method."""

FEASIBILITY_RTOL = 1e-12
BINDING_RTOL = 1e-6
SOLUTION_CHECK_RTOL = 1e-6  # a solved row's total error may exceed its budget by this much


def tolerance_table(tolerances: dict[str, Tolerance]):
    """Arrays over the six tolerances: lower, upper, weight·reference^k (c), k, fixed (NaN)."""
    tols = [tolerances[name] for name in TOLERANCES]
    k = np.array([tol.exponent for tol in tols])
    return (np.array([tol.lower for tol in tols]), np.array([tol.upper for tol in tols]),
            np.array([tol.weight * tol.reference**tol.exponent for tol in tols]), k,
            np.array([np.nan if tol.fixed is None else tol.fixed for tol in tols]))


def coefficients_at(terms: dict[str, Affine], lever_arm, count: int) -> np.ndarray:
    """(P, 6) coefficients of the tolerances at the lever arm, in the order of TOLERANCES."""
    return np.column_stack([np.broadcast_to(terms[name].at(lever_arm), (count,))
                            for name in TOLERANCES])


def combine(terms: np.ndarray, q: int) -> np.ndarray:
    """Worst-case sum (q = 1) or root-sum-square (q = 2) of error terms along the last axis."""
    return np.sum(terms**q, axis=-1) ** (1.0 / q)


def _text_column(texts, codes: np.ndarray):
    """A text column given as its distinct ``texts`` and each row's index into them: the
    Arrow-backed strings pandas makes of text, without a Python string per row (a sixth of a
    sweep chunk's table went to converting them)."""
    import pyarrow as pa

    return pd.array(pa.array(list(texts), pa.large_string()).take(codes),
                    dtype=pd.StringDtype("pyarrow", na_value=np.nan))


def binding(t, lower, upper, used, accepted):
    """Per row, which bounds hold with equality, e.g. ``budget; position at lower``."""
    flags = np.column_stack([used >= 1.0 - BINDING_RTOL, t <= lower * (1.0 + BINDING_RTOL),
                             t >= upper * (1.0 - BINDING_RTOL)]) & accepted[:, None]
    labels = np.array(["budget"] + [f"{n} at lower" for n in TOLERANCES]
                      + [f"{n} at upper" for n in TOLERANCES])
    bits = 1 << np.arange(labels.size)
    codes, which = np.unique(flags @ bits, return_inverse=True)
    return _text_column(["; ".join(labels[(code & bits) > 0]) for code in codes], which.ravel())


def _checked_status(status, t, cost, total, budget) -> np.ndarray:
    """``status``, with ``numerical_error`` for a solved row that fails its own check: every
    tolerance and the cost finite, the total error within the budget."""
    with np.errstate(invalid="ignore"):
        sound = (np.all(np.isfinite(t), axis=1) & np.isfinite(cost)
                 & (total <= budget * (1.0 + SOLUTION_CHECK_RTOL)))
    solved = is_solved(status)
    return np.where(solved & ~sound, "numerical_error", status).astype(object)


def _reasons(status, need_share: np.ndarray, budget, remaining_q, q) -> np.ndarray:
    """Why each failed row failed (empty for solved rows): what the best achievable (and
    fixed) tolerances need, or the solver's status. Computed for all rows at once; only
    the text is made row by row."""
    reasons = np.full(status.shape, "", dtype=object)
    for row in np.flatnonzero(~is_solved(status) & (status != "infeasible")):
        reasons[row] = (f"the solver did not find an optimum ({status[row]})"
                        if status[row] != "numerical_error" else
                        "the solution failed its own check (a tolerance or the cost not "
                        "finite, or the budget exceeded): weights or exponents too extreme")
    rows = np.flatnonzero(status == "infeasible")
    share = need_share[rows]
    needed = combine(share, q)
    largest = np.argmax(share, axis=1)
    fraction = (share[np.arange(rows.size), largest] / needed) ** q
    what = np.where(remaining_q[rows] <= 0, "the fixed tolerances alone",
                    "the best achievable tolerances")
    reasons[rows] = [f"{w} need {n:.4g} m/s^2 against a budget of {b:.4g} m/s^2 (largest "
                     f"share: {TOLERANCES[j]}, {f:.0%})" for w, n, b, j, f in zip(
                         what.tolist(), needed.tolist(), budget[rows].tolist(),
                         largest.tolist(), fraction.tolist())]
    return reasons


def is_solved(status: np.ndarray) -> np.ndarray:
    """True where a status (an object array) is one whose values are kept (ACCEPTED)."""
    return np.logical_or.reduce([status == accepted for accepted in ACCEPTED])


def _feasibility_limits(designs: Designs, terms: dict[str, Affine], lower, fixed):
    """Smallest lever arm and smallest Δω* that the best achievable tolerances allow.

    With every free tolerance at its lower bound, the need is ``(Σ ((a0 + a1 v) t)^q)^(1/q)``
    against ``β v``: solved for v (worst case linear, RSS quadratic); Δω* scales the budget.
    NaN where no lever arm suffices, and in the grades without a closed form (``search``).
    """
    t = np.where(np.isnan(fixed), lower, fixed)
    need = combine(coefficients_at(terms, designs.lever_arm, designs.count) * t, designs.power)
    rate_error = designs.rate_error * need / designs.budget()
    if not GRADES[designs.bound].closed_form:
        return np.full(designs.count, np.nan), rate_error
    a0 = coefficients_at(terms, 0.0, designs.count) * t
    a1 = coefficients_at(terms, 1.0, designs.count) * t - a0
    beta = designs.budget_slope()
    with np.errstate(divide="ignore", invalid="ignore"):
        if designs.power == 1:
            room = beta - a1.sum(axis=1)
            v = np.where(room > 0, a0.sum(axis=1) / room, np.nan)
        else:
            s00, s01, s11 = (a0 * a0).sum(1), (a0 * a1).sum(1), (a1 * a1).sum(1)
            room = beta**2 - s11
            v = np.where(room > 0, (s01 + np.sqrt(s01**2 + room * s00)) / room, np.nan)
    return v, rate_error


def result_table(designs, terms, tolerances, t, lam, status, path, remaining_q, size_cost=None,
           checked_budget=True):
    """The result rows: inputs, budget, tolerances, errors, cost, explanation (a ``joint``
    row's total may exceed the budget (7): its check is the certified bound instead)."""
    lower, upper, _, _, fixed = tolerance_table(tolerances)
    a = coefficients_at(terms, designs.lever_arm, designs.count)
    q, budget = designs.power, designs.budget()
    contributions = a * t
    sensor = combine(contributions[:, :len(SENSOR_TOLERANCES)], q)
    installation = combine(contributions[:, len(SENSOR_TOLERANCES):], q)
    total = combine(contributions, q)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        cost = sum(tol.cost(t[:, j]) for j, tol in enumerate(tolerances[n] for n in TOLERANCES))
    if size_cost is not None:
        cost = cost + size_cost
    status = _checked_status(status, t, cost, total, budget if checked_budget else np.inf)
    failed = ~is_solved(status)
    with np.errstate(divide="ignore", invalid="ignore"):
        remaining = np.sqrt(np.maximum(remaining_q, 0.0)) ** (2.0 / q)
        marginal = -lam * q / remaining * (budget / remaining) ** (q - 1)
    min_lever_arm, min_rate_error = _feasibility_limits(designs, terms, lower, fixed)
    need_share = a * np.where(np.isnan(fixed), lower, fixed)
    parallel, orthogonal = (terms[name].at(designs.lever_arm)
                            for name in ("scale_factor", "cross_axis"))
    same = np.zeros(designs.count, dtype=np.intp)
    data = {
        "status": status, "path": _text_column([path], same),
        "reason": _reasons(status, need_share, budget, remaining_q, q),
        **{key: _text_column([getattr(designs, key)], same)
           for key in ("convention", "bound", "combination")},
        "lever_arm_m": designs.lever_arm, "omega_min_rad_s": designs.omega_min,
        "rate_error_rad_s": designs.rate_error, "specific_force_m_s2": designs.specific_force,
        "omega_max_rad_s": designs.omega_max, "angular_accel_rad_s2": designs.angular_accel,
        "accel_error_budget_m_s2": budget,
        "accel_error_budget_first_order_m_s2": designs.first_order_budget_slope()
        * designs.lever_arm,
        "sensor_error_m_s2": sensor, "installation_error_m_s2": installation,
        "total_error_m_s2": total, "budget_used": total / budget,
        **{TOLERANCE_KEYS[name]: t[:, j] for j, name in enumerate(TOLERANCES)},
        "cost": cost, "budget_marginal_cost_per_m_s2": marginal,
        "budget_elasticity": marginal * budget / cost,
        "binding": binding(t, lower, upper, total / budget, ~failed),
        "force_parallel_m_s2": np.broadcast_to(parallel, (designs.count,)),
        "force_orthogonal_m_s2": np.broadcast_to(orthogonal, (designs.count,)),
        "noise_gain_rthz": designs.noise.gain_rthz,
        "misalignment_coeff_m_s2_per_rad": a[:, TOLERANCES.index("misalignment")],
        "position_coeff_per_s2": a[:, TOLERANCES.index("position")],
        "lever_arm_min_feasible_m": min_lever_arm,
        "rate_error_min_feasible_rad_s": min_rate_error,
    }
    numeric_results = ("sensor_error_m_s2", "installation_error_m_s2", "total_error_m_s2",
                       "budget_used", "cost", "budget_marginal_cost_per_m_s2",
                       "budget_elasticity", *(TOLERANCE_KEYS[n] for n in TOLERANCES))
    for key in numeric_results:  # no values for a failed point (in numpy: pandas' .loc is slow)
        data[key] = np.where(failed, np.nan, data[key])
    return pd.DataFrame({key: np.full(designs.count, data[key]) if np.ndim(data[key]) == 0
                         else data[key] for key in ALLOCATION_COLUMNS})


CONTRIBUTION_FACTORS = {"bias": None, "scale_factor": "force_parallel_m_s2",
                        "cross_axis": "force_orthogonal_m_s2", "noise_density": "noise_gain_rthz",
                        "misalignment": "misalignment_coeff_m_s2_per_rad",
                        "position": "position_coeff_per_s2"}


def contributions(table: pd.DataFrame) -> pd.DataFrame:
    """Each tolerance's term ``a_j·t_j`` of the reading error (m/s²), per row of an allocation
    table; columns named after the tolerances."""
    return pd.DataFrame({
        name: table[TOLERANCE_KEYS[name]] * (1.0 if factor is None else table[factor])
        for name, factor in CONTRIBUTION_FACTORS.items()})
