"""The allocation's geometric program through cvxpy (the ``cvxpy`` method): the normalised GP
of :mod:`.allocation` built once per structure with Parameters (DPP) and re-solved per point
with Clarabel, or built anew (``cvxpy_rebuild``, what the benchmark measures DPP against)."""

from __future__ import annotations

import functools
import warnings

import numpy as np

from .choices import ACCEPTED

CLARABEL_SETTINGS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}
"""Tighter than Clarabel's 1e-8 defaults: the optimum is flat (a cost error δ moves the
tolerances by about sqrt(δ)), and the tolerances are what the tool reports."""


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


def solve_gp(problem):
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


def cvxpy_solve(g_row, c, k, lower, upper, q, rebuild: bool):
    """One point through cvxpy; returns (status, tolerances, λ of the normalised budget)."""
    finite = tuple(bool(x) for x in np.isfinite(upper))
    build = _build_fixed_v if rebuild else _cached_fixed_v
    problem, params, t, budget = build(q, tuple(float(x) for x in k), finite)
    params["g"].value = g_row**q
    params["c"].value = c
    params["lower"].value = lower
    if params["upper"] is not None:
        params["upper"].value = upper[np.array(finite)]
    status = solve_gp(problem)
    if status not in ACCEPTED:
        return status, np.full(len(k), np.nan), np.nan
    # GP duals are elasticities: d log(cost)/d log(rhs) = −ν, so λ = ν·cost
    return status, np.asarray(t.value, dtype=float), float(budget.dual_value) * problem.value
