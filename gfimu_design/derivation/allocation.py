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
    Clarabel (``cvxpy_dpp``, :mod:`.cvxpy_path`), or built anew each time (``cvxpy_rebuild``,
    for benchmarks).

:func:`allocate_in_grade` is the one entry point for every grade: the grades that bound each
term by its own maximum (``paper``, ``tight``, ``search``) solve the GP above; the ``joint``
grade is the exchange method of :mod:`.joint_allocation`, which also gives a witness per
point. Each path's rows are made by :mod:`.allocation_table`. The lever arm can instead be a
design variable (:mod:`.lever_arm_allocation`).

Statuses: ``optimal``; ``optimal_inaccurate`` (kept, flagged); ``infeasible`` (with its
reason); ``unbounded``; ``solver_error`` or ``failed: <cvxpy status>`` (values not trusted).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from ..physics.grades import GRADES
from .allocation_table import FEASIBILITY_RTOL, coefficients_at, result_table, tolerance_table
from .choices import BENCHMARK_METHODS, METHODS
from .closed_form import kkt_solve
from .conic_gp import solve_point
from .cvxpy_path import cvxpy_solve
from .design_points import Designs
from .joint_allocation import allocate_joint
from .tolerances import TOLERANCES, Tolerance, resolve
from .yield_allocation import allocate_yield

PATHS = {"auto": "closed_form", "closed_form": "closed_form", "clarabel": "clarabel",
         "cvxpy": "cvxpy_dpp", "cvxpy_rebuild": "cvxpy_rebuild"}
"""The solution path (the ``path`` column) of each method (the ``joint`` grade's is
``exchange``, whatever the method)."""


def allocate_in_grade(designs: Designs, tolerances: dict[str, Tolerance] | None = None,
                      method: str = "auto") -> tuple[pd.DataFrame, list[dict | None]]:
    """Every design point allocated in its grade (``designs.bound``): the table (one row per
    point, columns ALLOCATION_COLUMNS, and JOINT_COLUMNS in the joint grade) and each point's
    witness (:mod:`gfimu_design.physics.witness`; None where its grade has none or the point
    is unsolved).

    ``method`` (the separate grades; the joint grade's path is its exchange): ``auto`` or
    ``closed_form`` (vectorised KKT), ``clarabel`` (Clarabel called directly), ``cvxpy`` (DPP
    re-solves); ``cvxpy_rebuild`` (a new problem per point) is the benchmark's. An infeasible
    point is a row with its status and reason, never an exception.
    """
    if not isinstance(designs, Designs):
        raise InputError("designs", "design points (gfimu_design.design_points(...), or "
                                    "Designs)", type(designs).__name__)
    if method not in (*METHODS, *BENCHMARK_METHODS):
        raise InputError("method", f"one of {', '.join(METHODS)}", method)
    tolerances = resolve(tolerances)
    if GRADES[designs.bound].certified:
        return allocate_joint(designs, tolerances)
    if GRADES[designs.bound].statistical:
        return allocate_yield(designs, tolerances)
    return _allocate_separate(designs, tolerances, method), [None] * designs.count


def allocate(designs: Designs, tolerances: dict[str, Tolerance] | None = None,
             method: str = "auto") -> pd.DataFrame:
    """The table of :func:`allocate_in_grade`: one row per design point, in its grade."""
    return allocate_in_grade(designs, tolerances, method)[0]


def _allocate_separate(designs: Designs, tolerances: dict[str, Tolerance], method: str
                       ) -> pd.DataFrame:
    """The GP of the module docstring at every point of a separate grade, by ``method``."""
    t, lam, status, terms, remaining_q = _solve_separate(designs, tolerances, method)
    return result_table(designs, terms, tolerances, t, lam, status, PATHS[method], remaining_q)


def separate_cost(designs: Designs, tolerances: dict[str, Tolerance] | None = None
                  ) -> np.ndarray:
    """The cost of the closed-form sheet at every point of a separate grade (NaN where
    infeasible), without its table: what a search over layouts calls thousands of times."""
    tolerances = resolve(tolerances)
    t, _, status, _, _ = _solve_separate(designs, tolerances, "closed_form")
    cost = sum(tol.cost(t[:, j]) for j, tol in enumerate(tolerances[n] for n in TOLERANCES))
    return np.where(status == "optimal", cost, np.nan)


def _solve_separate(designs: Designs, tolerances: dict[str, Tolerance], method: str):
    """The tolerances (P, 6), multipliers, statuses, terms and the budget's remainder^q of
    the GP at every point, by ``method``."""
    lower, upper, c, k, fixed = tolerance_table(tolerances)
    q, budget = designs.power, designs.budget()
    terms = designs.terms()
    a = coefficients_at(terms, designs.lever_arm, designs.count)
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
            status[row], t[row, free], lam[row] = cvxpy_solve(
                g[row], c[free], k[free], lower[free], upper[free], q, path == "cvxpy_rebuild")
    return t, lam, status, terms, remaining_q
