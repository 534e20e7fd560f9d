"""The single-point allocation GP as an exponential-cone program, handed to Clarabel directly
(no modelling layer; benchmarks/run.py compares it with a cvxpy DPP re-solve).

In ``y = log t`` the normalised GP of :mod:`gfimu_design.derivation.allocation`::

    minimise Σ c_j t_j^−k_j   subject to   Σ (g_j t_j)^q ≤ 1,   lower ≤ t ≤ upper

becomes, with epigraph variables ``s_j`` (cost terms) and ``z_j`` (budget terms)::

    minimise Σ s_j   subject to   (log c_j − k_j·y_j, 1, s_j) ∈ K_exp
                                  (q·(log g_j + y_j), 1, z_j) ∈ K_exp
                                  Σ z_j ≤ 1,   log lower_j ≤ y_j ≤ log upper_j

with ``K_exp = {(x, y, z): y > 0, y·exp(x/y) ≤ z}``, Clarabel's exponential cone. The
multiplier of ``Σ z_j ≤ 1`` is the λ of the normalised budget, as in the closed form.

**Polish.** The optimum is flat: an interior-point iterate whose cost is off by δ has its
tolerances off by about sqrt(δ) (1e-4 at Clarabel's 1e-8 gap). So Clarabel, at its default
1e-8 tolerances, only identifies the active set: a bound is active where its dual exceeds
its slack. Newton's method on the KKT conditions of that active set in ``y``,
``∇f(y) + λ ∇h(y) = 0`` and ``h(y) = 0`` (f the cost, h the budget less one; both
Hessians diagonal), then converges quadratically from Clarabel's point, in two or three
steps. The polished point is kept only where it converged, stays within its bounds and
has ``λ > 0`` and a multiplier of the right sign at every active bound; otherwise
Clarabel's own point is, flagged ``optimal_inaccurate``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

SETTINGS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10,
            "tol_ktratio": 1e-10, "verbose": False}
POINT_SETTINGS = {"verbose": False, "iterative_refinement_enable": False}
"""A single point is solved at Clarabel's default tolerances, without refining its linear
solves (a fifth of its time), and then polished (module docstring); a posynomial program
(the joint grade's) at SETTINGS."""
POLISH_STEPS = 6
POLISH_TOL = 1e-8  # quadratic convergence: after a step this small, its square is what is left
CLARABEL_STATUSES = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate"}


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
    finite = tuple(bool(x) for x in np.isfinite(upper))
    p, objective, a, first, rows = _matrices(tuple(float(x) for x in k), q, finite)
    b = _rhs(g, c, lower, upper, q, first, rows)
    solution = clarabel.DefaultSolver(p, objective, a, b, _cones(first, m),
                                      _settings(tuple(POINT_SETTINGS.items()))).solve()
    status = CLARABEL_STATUSES.get(str(solution.status).rpartition(".")[2])
    if status is None:
        return f"failed: {solution.status}", np.full(m, np.nan), np.nan
    x, dual = np.asarray(solution.x), np.asarray(solution.z)
    y, lam = x[:m], float(dual[0])
    log_lower, log_upper = -b[rows[1]], np.full(m, np.inf)
    log_upper[np.array(finite)] = b[rows[0]]
    at_upper = np.zeros(m, dtype=bool)  # active where the dual exceeds the slack
    at_upper[np.array(finite)] = dual[rows[0]] > (log_upper - y)[np.array(finite)]
    at_lower = dual[rows[1]] > y - log_lower
    if lam > 1.0 - x[2 * m:].sum():  # the budget binds
        polished = _polished(y.tolist(), lam, (b[rows[3]] / q).tolist(), b[rows[2]].tolist(),
                             list(k), log_lower.tolist(), log_upper.tolist(),
                             at_lower.tolist(), at_upper.tolist(), q)
        if polished is None:
            return "optimal_inaccurate", np.exp(y), lam
        y, lam = polished
    return status, np.exp(y), lam


def _polished(y, lam, log_g, log_c, k, log_lower, log_upper, at_lower, at_upper, q):
    """(y, λ) polished by Newton's method on the KKT conditions with the budget and the
    bounds ``at_lower``, ``at_upper`` active (module docstring); None where that does not
    converge to a sound KKT point. In plain floats: six tolerances are too few for numpy
    to pay."""
    m = len(y)
    free = [not (at_lower[j] or at_upper[j]) for j in range(m)]
    start = [log_upper[j] if at_upper[j] else log_lower[j] if at_lower[j] else y[j]
             for j in range(m)]
    try:
        new_y, new_lam = _newton_kkt(start, lam, log_g, log_c, k, free, q)
    except (ArithmeticError, _NotConverged):  # diverged (an exp overflowed), or too slow
        return None
    pull = [-k[j] * math.exp(log_c[j] - k[j] * new_y[j])
            + new_lam * q * math.exp(q * (log_g[j] + new_y[j])) for j in range(m)]
    sound = new_lam > 0 and all(  # at an active bound: pulled outwards (≥ 0 at lower)
        (log_lower[j] < new_y[j] < log_upper[j]) if free[j] else
        (pull[j] >= 0 if at_lower[j] else pull[j] <= 0) for j in range(m))
    return (new_y, new_lam) if sound else None


class _NotConverged(Exception):
    pass


def _newton_kkt(y, lam, log_g, log_c, k, free, q):
    """Newton's method on ``∇f + λ∇h = 0`` (the ``free`` components) and ``h = 0``, with
    f = Σ c e^(−k y), h = Σ e^(q(log g + y)) − 1: diagonal Hessians, so each step is one
    Schur complement in λ. _NotConverged after POLISH_STEPS steps."""
    m = len(y)
    if not any(free):  # every tolerance at a bound: nothing to move
        raise _NotConverged
    for _ in range(POLISH_STEPS):
        cost = [math.exp(log_c[j] - k[j] * y[j]) for j in range(m)]
        share = [math.exp(q * (log_g[j] + y[j])) for j in range(m)]
        gradient = [-k[j] * cost[j] + lam * q * share[j] for j in range(m)]
        diagonal = [k[j] ** 2 * cost[j] + lam * q * q * share[j] for j in range(m)]
        excess = sum(share) - 1.0
        inner = [q * share[j] / diagonal[j] if free[j] else 0.0 for j in range(m)]
        step_lam = (excess - sum(w * r for w, r in zip(inner, gradient))) / sum(
            w * q * h for w, h in zip(inner, share))
        step_y = [-(gradient[j] + step_lam * q * share[j]) / diagonal[j] if free[j] else 0.0
                  for j in range(m)]
        y, lam = [a + d for a, d in zip(y, step_y)], lam + step_lam
        if max(map(abs, step_y)) < POLISH_TOL and abs(excess) < POLISH_TOL:
            return y, lam
    raise _NotConverged


@functools.lru_cache(maxsize=16)
def _cones(nonnegative: int, m: int):
    """The cones of a point's program: the linear rows, then two exponential cones a term."""
    import clarabel

    return [clarabel.NonnegativeConeT(nonnegative)] + [clarabel.ExponentialConeT()] * (2 * m)


@functools.lru_cache(maxsize=4)
def _settings(values: tuple):
    """Clarabel's settings with the (name, value) pairs ``values`` changed."""
    import clarabel

    settings = clarabel.DefaultSettings()
    for name, value in values:
        setattr(settings, name, value)
    return settings


def solve_posynomial(c, k, constraints, lower, upper):
    """A GP with several posynomial constraints, as an exponential-cone program::

        minimise Σ c_j t_j^−k_j   subject to   Σ_r coef_r·Π t^a_r ≤ 1 (each constraint),
                                              lower ≤ t ≤ upper

    ``constraints`` is a list of (coefficients (T,), exponents (T, m)); zero coefficients
    are left out. Returns (status, t); ``infeasible`` when Clarabel proves it.

    Nearly parallel binding constraints (neighbouring motion states) can leave Clarabel
    short of its tolerances ("almost solved"). The program is then solved again with only
    the tightest constraint at that point, and then with all those within ACTIVE_SLACK of
    binding: each costs at most what the whole program does, so where its answer meets every
    constraint left out (FEASIBLE_TOL) it is the whole program's optimum."""
    status, t = _posynomial_program(c, k, constraints, lower, upper)
    if status != "optimal_inaccurate":
        return status, t
    values = [posynomial_value(pair, t) for pair in constraints]
    near = [index for value, index in sorted(zip(values, range(len(values))), reverse=True)
            if value >= 1.0 - ACTIVE_SLACK]
    for subset in ([near[:1], near] if len(near) > 1 else [near]):  # the tightest, all near
        again, solved = _posynomial_program(c, k, [constraints[i] for i in subset], lower,
                                            upper)
        if again == "optimal" and all(posynomial_value(pair, solved) <= 1.0 + FEASIBLE_TOL
                                      for pair in constraints):
            return again, solved
    return status, t


ACTIVE_SLACK = 1e-2
FEASIBLE_TOL = 1e-9


def posynomial_value(constraint, t) -> float:
    """The value of one constraint (coefficients, exponents) at ``t``."""
    coefficients, powers = constraint
    return float(coefficients @ np.prod(t ** powers, axis=1))


def _posynomial_program(c, k, constraints, lower, upper):
    """:func:`solve_posynomial`'s program, solved once."""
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
    solution = clarabel.DefaultSolver(sparse.csc_matrix((a.shape[1], a.shape[1])), objective,
                                      sparse.csc_matrix(a), b, cones,
                                      _settings(tuple(SETTINGS.items()))).solve()
    name = str(solution.status).rpartition(".")[2]
    status = CLARABEL_STATUSES.get(name, "infeasible" if "PrimalInfeasible" in name else
                                   f"failed: {name}")
    solved = status in CLARABEL_STATUSES.values()
    t = np.exp(np.asarray(solution.x)[:m]) if solved else np.full(m, np.nan)
    return status, t
