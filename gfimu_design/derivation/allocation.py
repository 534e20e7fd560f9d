"""Tolerance allocation: splitting the accelerometer error budget (7) by convex optimisation.

For each design point the worst-case reading error of an accelerometer is a sum of terms,
one per tolerance ``t_j`` (see :mod:`gfimu_design.derivation.tolerances`), each ``a_j·t_j`` with the
coefficient ``a_j`` from the sensor model and the installation bound. The allocation solves
the geometric program::

    minimise    Σ_j c_j · t_j^(−k_j)                       (cost, c_j = w_j·r_j^k_j)
    subject to  Σ_j (a_j·t_j)^q ≤ B^q                      (q = 1 worst case, q = 2 RSS)
                lower_j ≤ t_j ≤ upper_j,  t_j = fixed_j where fixed

with ``B = ΔA^maxmax`` of (7). Dividing the budget by ``B`` gives the normalised form
``Σ (g_j t_j)^q ≤ 1``, ``g_j = a_j / B_rem`` (``B_rem`` what fixed tolerances leave).

Three ways to solve it, which agree to 1e-6 relative (tests/derivation/test_allocation.py):

``closed_form``
    The cost is separable and there is one budget and box bounds, so by the KKT conditions
    ``t_j(λ) = clip((k_j c_j / (λ q g_j^q))^(1/(k_j+q)), lower_j, upper_j)`` and the
    multiplier λ makes the budget hold with equality (or λ = 0 when every tolerance at its
    upper bound fits). λ is found for all points at once
    (:mod:`gfimu_design.derivation.closed_form`): exactly where the cost exponents are
    equal, by Newton's method otherwise.
``clarabel``
    The same GP as an exponential-cone program handed to Clarabel directly, one point at a
    time (:mod:`gfimu_design.derivation.conic_gp`).
``cvxpy``
    The GP built once per structure with cvxpy Parameters (DPP) and re-solved per point with
    Clarabel (``cvxpy_dpp``), or built anew each time (``cvxpy_rebuild``, for benchmarks).

The lever arm can instead be a design variable in ``[v_min, v_max]`` with a size cost (see
:func:`allocate_lever_arm`): the budget is ``β·v`` and every coefficient ``a_j0 + a_j1·v``,
so the constraint stays a posynomial and the problem a GP, solved with cvxpy.

Statuses: ``optimal``; ``optimal_inaccurate`` (kept, flagged); ``infeasible`` (with its
reason); ``unbounded``; ``solver_error`` or ``failed: <cvxpy status>`` (values not trusted).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import replace

import numpy as np
import pandas as pd

from ..errors import InputError
from ..physics.joint_worst_case import MAX_NODES
from ..physics.sensor import Affine
from .choices import ACCEPTED, BENCHMARK_METHODS, METHODS
from .closed_form import kkt_solve
from .conic_gp import solve_point
from .design_points import Designs
from .joint_allocation import TARGET_MARGIN, allocate_point, model_of, saving
from .tolerances import (
    SENSOR_TOLERANCES,
    TOLERANCE_KEYS,
    TOLERANCES,
    LeverArmDesign,
    Tolerance,
    resolve,
)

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

PATHS = {"auto": "closed_form", "closed_form": "closed_form", "clarabel": "clarabel",
         "cvxpy": "cvxpy_dpp", "cvxpy_rebuild": "cvxpy_rebuild"}
"""The solution path (the ``path`` column) of each method (the ``joint`` grade's is
``exchange``, whatever the method)."""
JOINT_COLUMNS = ("witness_rate_error_rad_s", "certified_upper_rad_s", "exchange_iterations",
                 "search_nodes")
"""Columns a ``joint`` allocation adds: the rate error its witness attains, the certified
upper bound over every state, and the work of the exchange method."""

FEASIBILITY_RTOL = 1e-12
BINDING_RTOL = 1e-6
SOLUTION_CHECK_RTOL = 1e-6  # a solved row's total error may exceed its budget by this much
CLARABEL_SETTINGS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}
"""Tighter than Clarabel's 1e-8 defaults: the optimum is flat (a cost error δ moves the
tolerances by about sqrt(δ)), and the tolerances are what the tool reports."""


# -- the cvxpy path ---------------------------------------------------------------------------

def _build_fixed_v(q: int, exponents: tuple, finite_upper: tuple):
    """The normalised GP for one structure, with Parameters for every number (DPP)."""
    import cvxpy as cp

    m = len(exponents)
    t = cp.Variable(m, pos=True)
    g = cp.Parameter(m, pos=True)  # g_j^q
    c = cp.Parameter(m, pos=True)
    lower = cp.Parameter(m, pos=True)
    upper_index = [j for j in range(m) if finite_upper[j]]
    upper = cp.Parameter(len(upper_index), pos=True) if upper_index else None
    cost = cp.sum(cp.hstack([c[j] * t[j] ** (-exponents[j]) for j in range(m)]))
    budget = cp.sum(cp.multiply(g, t**q if q != 1 else t)) <= 1.0
    constraints = [budget, t >= lower]
    if upper is not None:
        constraints.append(t[upper_index] <= upper)
    problem = cp.Problem(cp.Minimize(cost), constraints)
    return problem, {"g": g, "c": c, "lower": lower, "upper": upper}, t, budget


_cached_fixed_v = functools.lru_cache(maxsize=128)(_build_fixed_v)


def _solve(problem):
    """Solve a GP with Clarabel; the status, mapped to ours (module docstring)."""
    import cvxpy as cp

    try:
        with warnings.catch_warnings():  # an inaccurate solution is recorded in the status
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(gp=True, solver=cp.CLARABEL, enforce_dpp=True, **CLARABEL_SETTINGS)
    except cp.error.SolverError:
        return "solver_error"
    status = problem.status
    if status in ACCEPTED or status in ("infeasible", "unbounded"):
        return status
    if status in ("infeasible_inaccurate", "unbounded_inaccurate"):
        return status.split("_")[0]
    return f"failed: {status}"


def _cvxpy_solve(g_row, c, k, lower, upper, q, rebuild: bool):
    """One point through cvxpy; returns (status, tolerances, λ of the normalised budget)."""
    finite = tuple(bool(x) for x in np.isfinite(upper))
    build = _build_fixed_v if rebuild else _cached_fixed_v
    problem, params, t, budget = build(q, tuple(float(x) for x in k), finite)
    params["g"].value = g_row**q
    params["c"].value = c
    params["lower"].value = lower
    if params["upper"] is not None:
        params["upper"].value = upper[np.array(finite)]
    status = _solve(problem)
    if status not in ACCEPTED:
        return status, np.full(len(k), np.nan), np.nan
    # GP duals are elasticities: d log(cost)/d log(rhs) = −ν, so λ = ν·cost
    return status, np.asarray(t.value, dtype=float), float(budget.dual_value) * problem.value


# -- allocation at fixed lever arm ------------------------------------------------------------

def _tolerance_table(tolerances: dict[str, Tolerance]):
    """Arrays over the six tolerances: lower, upper, weight·reference^k (c), k, fixed (NaN)."""
    tols = [tolerances[name] for name in TOLERANCES]
    k = np.array([tol.exponent for tol in tols])
    return (np.array([tol.lower for tol in tols]), np.array([tol.upper for tol in tols]),
            np.array([tol.weight * tol.reference**tol.exponent for tol in tols]), k,
            np.array([np.nan if tol.fixed is None else tol.fixed for tol in tols]))


def allocate(designs: Designs, tolerances: dict[str, Tolerance] | None = None,
             method: str = "auto") -> pd.DataFrame:
    """Allocate the budget at every design point; one row per point (columns: ALLOCATION_COLUMNS).

    ``method``: ``auto`` or ``closed_form`` (vectorised KKT), ``clarabel`` (Clarabel called
    directly), ``cvxpy`` (DPP re-solves); ``cvxpy_rebuild`` (a new problem per point) is the
    benchmark's. An infeasible point is a row with its status
    and reason, never an exception.
    """
    if method not in (*METHODS, *BENCHMARK_METHODS):
        raise InputError("method", f"one of {', '.join(METHODS)}", method)
    tolerances = resolve(tolerances)
    if designs.bound == "joint":
        return allocate_joint(designs, tolerances)[0]
    lower, upper, c, k, fixed = _tolerance_table(tolerances)
    q, budget = designs.power, designs.budget()
    terms = designs.terms()
    a = _at(terms, designs.lever_arm, designs.count)
    is_fixed = ~np.isnan(fixed)
    free = np.flatnonzero(~is_fixed)
    remaining_q = budget**q - np.sum((a[:, is_fixed] * fixed[is_fixed]) ** q, axis=1)
    remaining = np.where(remaining_q > 0.0, remaining_q, np.nan) ** (1.0 / q)
    g = a[:, free] / remaining[:, None]
    feasible = (remaining_q > 0.0) & (
        np.sum((g * lower[free]) ** q, axis=1) <= 1.0 + FEASIBILITY_RTOL)

    t = np.tile(np.where(is_fixed, fixed, np.nan), (designs.count, 1))
    lam = np.full(designs.count, np.nan)
    status = np.where(feasible, "optimal", "infeasible").astype(object)
    path = PATHS[method]
    rows = np.flatnonzero(feasible)
    if path == "closed_form" and rows.size:
        t_free, lam[rows] = kkt_solve(g[rows], c[free], k[free], lower[free], upper[free], q)
        t[np.ix_(rows, free)] = t_free
    elif path == "clarabel":
        for row in rows:
            status[row], t[row, free], lam[row] = solve_point(
                g[row], c[free], k[free], lower[free], upper[free], q)
    else:
        for row in rows:
            status[row], t[row, free], lam[row] = _cvxpy_solve(
                g[row], c[free], k[free], lower[free], upper[free], q, path == "cvxpy_rebuild")
    return _table(designs, terms, tolerances, t, lam, status, path, remaining_q)


def _at(terms: dict[str, Affine], lever_arm, count: int) -> np.ndarray:
    """(P, 6) coefficients of the tolerances at the lever arm, in the order of TOLERANCES."""
    return np.column_stack([np.broadcast_to(terms[name].at(lever_arm), (count,))
                            for name in TOLERANCES])


def _combine(terms: np.ndarray, q: int) -> np.ndarray:
    """Worst-case sum (q = 1) or root-sum-square (q = 2) of error terms along the last axis."""
    return np.sum(terms**q, axis=-1) ** (1.0 / q)


def _text_column(texts, codes: np.ndarray):
    """A text column given as its distinct ``texts`` and each row's index into them: the
    Arrow-backed strings pandas makes of text, without a Python string per row (a sixth of a
    sweep chunk's table went to converting them)."""
    import pyarrow as pa

    return pd.array(pa.array(list(texts), pa.large_string()).take(codes),
                    dtype=pd.StringDtype("pyarrow", na_value=np.nan))


def _binding(t, lower, upper, used, accepted):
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
    solved = _solved(status)
    return np.where(solved & ~sound, "numerical_error", status).astype(object)


def _reasons(status, need_share: np.ndarray, budget, remaining_q, q) -> np.ndarray:
    """Why each failed row failed (empty for solved rows): what the best achievable (and
    fixed) tolerances need, or the solver's status. Computed for all rows at once; only
    the text is made row by row."""
    reasons = np.full(status.shape, "", dtype=object)
    for row in np.flatnonzero(~_solved(status) & (status != "infeasible")):
        reasons[row] = (f"the solver did not find an optimum ({status[row]})"
                        if status[row] != "numerical_error" else
                        "the solution failed its own check (a tolerance or the cost not "
                        "finite, or the budget exceeded): weights or exponents too extreme")
    rows = np.flatnonzero(status == "infeasible")
    share = need_share[rows]
    needed = _combine(share, q)
    largest = np.argmax(share, axis=1)
    fraction = (share[np.arange(rows.size), largest] / needed) ** q
    what = np.where(remaining_q[rows] <= 0, "the fixed tolerances alone",
                    "the best achievable tolerances")
    reasons[rows] = [f"{w} need {n:.4g} m/s^2 against a budget of {b:.4g} m/s^2 (largest "
                     f"share: {TOLERANCES[j]}, {f:.0%})" for w, n, b, j, f in zip(
                         what.tolist(), needed.tolist(), budget[rows].tolist(),
                         largest.tolist(), fraction.tolist())]
    return reasons


def _solved(status: np.ndarray) -> np.ndarray:
    """True where a status (an object array) is one whose values are kept (ACCEPTED)."""
    return np.logical_or.reduce([status == accepted for accepted in ACCEPTED])


def _feasibility_limits(designs: Designs, terms: dict[str, Affine], lower, fixed):
    """Smallest lever arm and smallest Δω* that the best achievable tolerances allow.

    With every free tolerance at its lower bound, the need is ``(Σ ((a0 + a1 v) t)^q)^(1/q)``
    against ``β v``: solved for v (worst case linear, RSS quadratic); Δω* scales the budget.
    NaN where no lever arm suffices, and for the ``search`` grade (no affine form).
    """
    t = np.where(np.isnan(fixed), lower, fixed)
    need = _combine(_at(terms, designs.lever_arm, designs.count) * t, designs.power)
    rate_error = designs.rate_error * need / designs.budget()
    if designs.bound == "search":
        return np.full(designs.count, np.nan), rate_error
    a0 = _at(terms, 0.0, designs.count) * t
    a1 = _at(terms, 1.0, designs.count) * t - a0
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


def _table(designs, terms, tolerances, t, lam, status, path, remaining_q, size_cost=None,
           checked_budget=True):
    """The result rows: inputs, budget, tolerances, errors, cost, explanation (a ``joint``
    row's total may exceed the budget (7): its check is the certified bound instead)."""
    lower, upper, _, _, fixed = _tolerance_table(tolerances)
    a = _at(terms, designs.lever_arm, designs.count)
    q, budget = designs.power, designs.budget()
    contributions = a * t
    sensor = _combine(contributions[:, :len(SENSOR_TOLERANCES)], q)
    installation = _combine(contributions[:, len(SENSOR_TOLERANCES):], q)
    total = _combine(contributions, q)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        cost = sum(tol.cost(t[:, j]) for j, tol in enumerate(tolerances[n] for n in TOLERANCES))
    if size_cost is not None:
        cost = cost + size_cost
    status = _checked_status(status, t, cost, total, budget if checked_budget else np.inf)
    failed = ~_solved(status)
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
        "binding": _binding(t, lower, upper, total / budget, ~failed),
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


# -- the lever arm as a design variable -------------------------------------------------------

def _budget_powers(q: int):
    """Powers d of v^(−d) in the normalised budget and how their coefficients follow from
    a0, a1 (per unit tolerance^q) and β: worst ``(a0 + a1 v)/(β v)``; RSS its square."""
    if q == 1:
        return {1: lambda a0, a1, beta: a0 / beta, 0: lambda a0, a1, beta: a1 / beta}
    return {2: lambda a0, a1, beta: (a0 / beta) ** 2,
            1: lambda a0, a1, beta: 2.0 * a0 * a1 / beta**2,
            0: lambda a0, a1, beta: (a1 / beta) ** 2}


def _build_free_v(q: int, exponents: tuple, finite_upper: tuple, structure: tuple,
                  size_exponent: float):
    """The GP with the lever arm v a variable; ``structure`` says, per power d of v^(−d),
    which free tolerances have a non-zero coefficient and whether fixed ones add a constant."""
    import cvxpy as cp

    m = len(exponents)
    t, v = cp.Variable(m, pos=True), cp.Variable(pos=True)
    params = {"c": cp.Parameter(m, pos=True), "lower": cp.Parameter(m, pos=True),
              "size": cp.Parameter(pos=True), "v_lower": cp.Parameter(pos=True),
              "v_upper": cp.Parameter(pos=True)}
    parts = []
    for d, mask, has_constant in structure:
        index = [j for j in range(m) if mask[j]]
        if index:
            coef = params[f"coef{d}"] = cp.Parameter(len(index), pos=True)
            parts += [coef[i] * t[j] ** q * v ** (-d) for i, j in enumerate(index)]
        if has_constant:
            params[f"const{d}"] = cp.Parameter(pos=True)
            parts.append(params[f"const{d}"] * v ** (-d))
    budget = cp.sum(cp.hstack(parts)) <= 1.0
    cost = cp.sum(cp.hstack([params["c"][j] * t[j] ** (-exponents[j]) for j in range(m)]
                            + [params["size"] * v**size_exponent]))
    constraints = [budget, t >= params["lower"], v >= params["v_lower"], v <= params["v_upper"]]
    upper_index = [j for j in range(m) if finite_upper[j]]
    if upper_index:
        params["upper"] = cp.Parameter(len(upper_index), pos=True)
        constraints.append(t[upper_index] <= params["upper"])
    return cp.Problem(cp.Minimize(cost), constraints), params, t, v, budget


_cached_free_v = functools.lru_cache(maxsize=128)(_build_free_v)


def allocate_lever_arm(designs: Designs, lever_arm: LeverArmDesign,
                       tolerances: dict[str, Tolerance] | None = None) -> pd.DataFrame:
    """Allocate with the lever arm a design variable in ``[lever_arm.lower, lever_arm.upper]``.

    The lever arm given in ``designs`` is ignored; each row reports the optimal v (for an
    infeasible point, ``lever_arm.upper``, where the need relative to the budget is least)
    and the cost including the size cost. Needs the ``paper`` or ``tight`` bound.
    """
    lever_arm = lever_arm.checked()
    if designs.bound not in ("paper", "tight"):
        raise InputError("bound", "paper or tight where the lever arm is a design variable",
                         designs.bound)
    tolerances = resolve(tolerances)
    lower, upper, c, k, fixed = _tolerance_table(tolerances)
    q, beta = designs.power, designs.budget_slope()
    terms = designs.terms(lever_arm_fixed=False)
    a0 = _at(terms, 0.0, designs.count)
    a1 = _at(terms, 1.0, designs.count) - a0
    is_fixed = ~np.isnan(fixed)
    free = np.flatnonzero(~is_fixed)
    finite = tuple(bool(x) for x in np.isfinite(upper[free]))
    v_best = np.full(designs.count, lever_arm.upper)
    t = np.tile(np.where(is_fixed, fixed, np.nan), (designs.count, 1))
    lam = np.full(designs.count, np.nan)
    status = np.empty(designs.count, dtype=object)
    for row in range(designs.count):
        coefs = {d: f(a0[row], a1[row], beta[row]) for d, f in _budget_powers(q).items()}
        structure = tuple((d, tuple(bool(x) for x in coef[free] > 0.0),
                           bool(np.sum(coef[is_fixed] * fixed[is_fixed] ** q) > 0.0))
                          for d, coef in coefs.items())
        problem, params, t_var, v_var, budget = _cached_free_v(
            q, tuple(float(x) for x in k[free]), finite, structure, float(lever_arm.exponent))
        for d, coef in coefs.items():
            if f"coef{d}" in params:
                params[f"coef{d}"].value = coef[free][coef[free] > 0.0]
            if f"const{d}" in params:
                params[f"const{d}"].value = float(np.sum(coef[is_fixed] * fixed[is_fixed] ** q))
        params["c"].value, params["lower"].value = c[free], lower[free]
        if "upper" in params:
            params["upper"].value = upper[free][np.array(finite)]
        params["size"].value = lever_arm.weight * lever_arm.size_reference ** (
            -lever_arm.exponent)
        params["v_lower"].value, params["v_upper"].value = lever_arm.lower, lever_arm.upper
        status[row] = _solve(problem)
        if status[row] in ACCEPTED:
            v_best[row], t[row, free] = float(v_var.value), np.asarray(t_var.value, dtype=float)
            lam[row] = float(budget.dual_value) * problem.value
    solved = Designs(v_best, designs.omega_min, designs.rate_error, designs.specific_force,
                     designs.omega_max, designs.angular_accel, designs.convention,
                     designs.bound, designs.combination, designs.noise, designs.layout)
    frame = _table(solved, solved.terms(), tolerances, t, lam, status, "cvxpy_dpp",
                   solved.budget() ** q, size_cost=lever_arm.cost(v_best))
    frame.insert(frame.columns.get_loc("cost") + 1, "size_cost", lever_arm.cost(v_best))
    for side, value in (("lower", lever_arm.lower), ("upper", lever_arm.upper)):
        at_bound = _solved(status) & np.isclose(v_best, value, rtol=BINDING_RTOL)
        frame.loc[at_bound, "binding"] = frame.loc[at_bound, "binding"].map(
            lambda text, side=side: "; ".join(filter(None, [text, f"lever_arm at {side}"])))
    return frame


def allocate_joint(designs: Designs, tolerances: dict[str, Tolerance],
                   max_nodes: int = MAX_NODES):
    """The ``joint`` grade at every design point (module
    :mod:`gfimu_design.derivation.joint_allocation`; each search held to ``max_nodes``
    boxes): the allocation table with JOINT_COLUMNS, and the witnesses (a list, None where
    there is none)."""
    if designs.combination != "worst":
        raise InputError("combination", "worst with the joint bound (a guaranteed worst "
                                         "case, not a root-sum-square)", designs.combination)
    lower, upper, c, k, fixed = _tolerance_table(tolerances)
    results = [allocate_point(model_of(designs, row), float(designs.rate_error[row]), lower,
                              upper, c, k, fixed, designs.noise.sigmas,
                              designs.noise.bandwidth_hz, max_nodes)
               for row in range(designs.count)]
    t = np.array([r.t for r in results])
    status = np.array([r.status for r in results], dtype=object)
    frame = _table(designs, designs.terms(), tolerances, t, np.full(designs.count, np.nan),
                   status, "exchange", designs.budget(), checked_budget=False)
    solved = np.array([r.witness is not None for r in results])
    frame.loc[~solved, "reason"] = [r.reason for r in results if r.witness is None]
    worst = np.array([r.worst.value if r.witness and r.worst else 0.0 for r in results])
    frame["binding"] = _binding(t, lower, upper, worst / designs.rate_error / (
        1.0 - 2 * TARGET_MARGIN), solved)
    frame["binding"] = frame["binding"].str.replace("budget", "joint worst case")
    frame["rate_error_min_feasible_rad_s"] = [r.best_possible for r in results]
    frame["lever_arm_min_feasible_m"] = np.nan
    frame["witness_rate_error_rad_s"] = [r.witness["rate_error_rad_s"] if r.witness else np.nan
                                         for r in results]
    frame["certified_upper_rad_s"] = [r.worst.upper if r.witness and r.worst else np.nan
                                      for r in results]
    frame["exchange_iterations"] = [r.exchanges for r in results]
    frame["search_nodes"] = [r.nodes for r in results]
    return frame, [r.witness for r in results]


BESIDE_NODES = 100_000
"""The joint sheet beside another grade's is searched with at most this many boxes per
search (a few seconds on most envelopes); where that cannot certify it, its status says so."""


def beside_joint(table: pd.DataFrame, designs: Designs, tolerances,
                 max_nodes: int = BESIDE_NODES):
    """``table`` (an allocation of ``designs`` in another grade) with the ``joint`` grade's
    sheet of each point beside it (:func:`joint_allocation.saving`: its tolerances, how many
    times looser, the cost ratio); each search held to ``max_nodes`` boxes."""
    joint, _ = allocate_joint(replace(designs, bound="joint"), resolve(tolerances), max_nodes)
    extra = [saving(chosen, other) for chosen, other in zip(table.to_dict("records"),
                                                            joint.to_dict("records"))]
    return pd.concat([table, pd.DataFrame(extra, index=table.index)], axis=1)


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
