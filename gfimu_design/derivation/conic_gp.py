"""The single-point allocation GP as an exponential-cone program, handed to Clarabel directly
(no modelling layer: 3.3-4.5x faster than a cvxpy DPP re-solve, benchmarks/run.py).

In ``y = log t`` the normalised GP of :mod:`gfimu_design.derivation.allocation`::

    minimise Σ c_j t_j^−k_j   subject to   Σ (g_j t_j)^q ≤ 1,   lower ≤ t ≤ upper

becomes, with epigraph variables ``s_j`` (cost terms) and ``z_j`` (budget terms)::

    minimise Σ s_j   subject to   (log c_j − k_j·y_j, 1, s_j) ∈ K_exp
                                  (q·(log g_j + y_j), 1, z_j) ∈ K_exp
                                  Σ z_j ≤ 1,   log lower_j ≤ y_j ≤ log upper_j

with ``K_exp = {(x, y, z): y > 0, y·exp(x/y) ≤ z}``, Clarabel's exponential cone. The
multiplier of ``Σ z_j ≤ 1`` is the λ of the normalised budget, as in the closed form.
"""

from __future__ import annotations

import functools

import numpy as np

SETTINGS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10,
            "tol_ktratio": 1e-10, "verbose": False}
ACCEPTED = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate"}


@functools.lru_cache(maxsize=128)
def _matrices(k: tuple, q: int, finite: tuple):
    """P, the objective and A of the program, which depend only on the exponents, q and which
    upper bounds are finite (the same for every point of a sweep), and the row of each part
    of b: the budget row, the finite upper bounds, the lower bounds, the cone rows."""
    from scipy import sparse

    m = len(k)
    y, s, z = np.arange(m), m + np.arange(m), 2 * m + np.arange(m)
    upper_rows = 1 + np.arange(sum(finite))
    lower_rows = 1 + len(upper_rows) + np.arange(m)
    first = 1 + len(upper_rows) + m
    cost_rows, budget_rows = first + 6 * np.arange(m), first + 6 * np.arange(m) + 3
    a = np.zeros((first + 6 * m, 3 * m))
    a[0, z] = 1.0  # Σ z_j ≤ 1
    a[upper_rows, y[np.array(finite, dtype=bool)]] = 1.0
    a[lower_rows, y] = -1.0
    a[cost_rows, y], a[cost_rows + 2, s] = k, -1.0
    a[budget_rows, y], a[budget_rows + 2, z] = -q, -1.0
    objective = np.zeros(3 * m)
    objective[s] = 1.0
    rows = (upper_rows, lower_rows, cost_rows, budget_rows)
    return sparse.csc_matrix((3 * m, 3 * m)), objective, sparse.csc_matrix(a), first, rows


def _rhs(g, c, lower, upper, q, first, rows) -> np.ndarray:
    """b of the program for one point."""
    upper_rows, lower_rows, cost_rows, budget_rows = rows
    b = np.zeros(first + 6 * len(c))
    b[0] = 1.0
    b[upper_rows] = np.log(upper[np.isfinite(upper)])
    b[lower_rows] = -np.log(lower)
    b[cost_rows], b[cost_rows + 1] = np.log(c), 1.0
    b[budget_rows], b[budget_rows + 1] = q * np.log(g), 1.0
    return b


def solve_point(g, c, k, lower, upper, q: int):
    """One design point; returns (status, tolerances, λ of the normalised budget)."""
    import clarabel

    m = len(c)
    p, objective, a, first, rows = _matrices(tuple(float(x) for x in k), q,
                                             tuple(bool(x) for x in np.isfinite(upper)))
    b = _rhs(g, c, lower, upper, q, first, rows)
    cones = [clarabel.NonnegativeConeT(first)] + [clarabel.ExponentialConeT()] * (2 * m)
    settings = clarabel.DefaultSettings()
    for name, value in SETTINGS.items():
        setattr(settings, name, value)
    solution = clarabel.DefaultSolver(p, objective, a, b, cones, settings).solve()
    status = ACCEPTED.get(str(solution.status).rpartition(".")[2])
    if status is None:
        return f"failed: {solution.status}", np.full(m, np.nan), np.nan
    return status, np.exp(np.asarray(solution.x)[:m]), float(np.asarray(solution.z)[0])


def solve_posynomial(c, k, constraints, lower, upper):
    """A GP with several posynomial constraints, as an exponential-cone program::

        minimise Σ c_j t_j^−k_j   subject to   Σ_r coef_r·Π t^a_r ≤ 1 (each constraint),
                                              lower ≤ t ≤ upper

    ``constraints`` is a list of (coefficients (T,), exponents (T, m)); zero coefficients
    are left out. Returns (status, t); ``infeasible`` when Clarabel proves it."""
    import clarabel
    from scipy import sparse

    m = len(c)
    terms = [(coef[coef > 0], powers[coef > 0]) for coef, powers in constraints]
    count = sum(len(coef) for coef, _ in terms)
    finite = np.flatnonzero(np.isfinite(upper))
    linear_rows = len(terms) + len(finite) + m
    a = np.zeros((linear_rows + 3 * (m + count), 2 * m + count))
    b = np.zeros(a.shape[0])
    z = 2 * m
    for row, (coef, _) in enumerate(terms):  # Σ z ≤ 1
        a[row, z:z + len(coef)], b[row] = 1.0, 1.0
        z += len(coef)
    rows = len(terms) + np.arange(len(finite))
    a[rows, finite], b[rows] = 1.0, np.log(upper[finite])
    rows = len(terms) + len(finite) + np.arange(m)
    a[rows, np.arange(m)], b[rows] = -1.0, -np.log(lower)
    cone = linear_rows
    for j in range(m):  # (log c_j − k_j y_j, 1, s_j)
        a[cone, j], b[cone], b[cone + 1], a[cone + 2, m + j] = k[j], np.log(c[j]), 1.0, -1.0
        cone += 3
    z = 2 * m
    for coef, powers in terms:  # (log coef + a·y, 1, z)
        for value, power in zip(coef, powers):
            a[cone, :m], b[cone], b[cone + 1], a[cone + 2, z] = -power, np.log(value), 1.0, -1.0
            cone, z = cone + 3, z + 1
    objective = np.zeros(a.shape[1])
    objective[m:2 * m] = 1.0
    cones = [clarabel.NonnegativeConeT(linear_rows)] + [clarabel.ExponentialConeT()] * (m + count)
    settings = clarabel.DefaultSettings()
    for name, value in SETTINGS.items():
        setattr(settings, name, value)
    solution = clarabel.DefaultSolver(sparse.csc_matrix((a.shape[1], a.shape[1])), objective,
                                      sparse.csc_matrix(a), b, cones, settings).solve()
    name = str(solution.status).rpartition(".")[2]
    status = ACCEPTED.get(name, "infeasible" if "PrimalInfeasible" in name else
                          f"failed: {name}")
    t = np.exp(np.asarray(solution.x)[:m]) if status in ACCEPTED.values() else np.full(m, np.nan)
    return status, t
