"""The lever arm as a design variable: the budget is ``β·v`` and every coefficient ``a_j0 +
a_j1·v``, so the constraint stays a posynomial in (t, v) and the allocation a GP, solved with
cvxpy and Clarabel; its cost adds the size cost ``weight·(v/reference)^exponent``."""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from ..errors import InputError
from ..physics.grades import GRADES
from .allocation_table import (
    BINDING_RTOL,
    coefficients_at,
    is_solved,
    result_table,
    tolerance_table,
)
from .choices import ACCEPTED
from .cvxpy_path import solve_gp
from .design_points import Designs
from .tolerances import LeverArmDesign, Tolerance, resolve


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
    if not GRADES[designs.bound].closed_form:
        raise InputError("bound", "paper or tight where the lever arm is a design variable",
                         designs.bound)
    tolerances = resolve(tolerances)
    lower, upper, c, k, fixed = tolerance_table(tolerances)
    q, beta = designs.power, designs.budget_slope()
    terms = designs.terms(lever_arm_fixed=False)
    a0 = coefficients_at(terms, 0.0, designs.count)
    a1 = coefficients_at(terms, 1.0, designs.count) - a0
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
        status[row] = solve_gp(problem)
        if status[row] in ACCEPTED:
            v_best[row], t[row, free] = float(v_var.value), np.asarray(t_var.value, dtype=float)
            lam[row] = float(budget.dual_value) * problem.value
    solved = Designs(v_best, designs.omega_min, designs.rate_error, designs.specific_force,
                     designs.omega_max, designs.angular_accel, designs.convention,
                     designs.bound, designs.combination, designs.noise, designs.layout)
    frame = result_table(solved, solved.terms(), tolerances, t, lam, status, "cvxpy_dpp",
                   solved.budget() ** q, size_cost=lever_arm.cost(v_best))
    frame.insert(frame.columns.get_loc("cost") + 1, "size_cost", lever_arm.cost(v_best))
    for side, value in (("lower", lever_arm.lower), ("upper", lever_arm.upper)):
        at_bound = is_solved(status) & np.isclose(v_best, value, rtol=BINDING_RTOL)
        frame.loc[at_bound, "binding"] = frame.loc[at_bound, "binding"].map(
            lambda text, side=side: "; ".join(filter(None, [text, f"lever_arm at {side}"])))
    return frame
