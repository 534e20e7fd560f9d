"""The closed-form (KKT) solution of the single-point allocation GP, for every point at once.

The normalised problem of :mod:`gfimu_design.derivation.allocation` is::

    minimise Σ_j c_j t_j^(−k_j)   subject to   Σ_j (g_j t_j)^q ≤ 1,   lower_j ≤ t_j ≤ upper_j.

Its KKT conditions give every tolerance as a function of the multiplier λ = e^μ of the
budget: ``t_j = clip(r_j · e^(−μ s_j), lower_j, upper_j)`` with ``s_j = 1/(k_j + q)`` and
``r_j = (k_j c_j / (q g_j^q))^(s_j)``; λ = 0 where every tolerance at its upper bound fits,
otherwise the budget holds with equality. The budget is monotone in μ, so μ is unique.

``exact`` (every free exponent equal, the default cost model)
    With ``E = e^(−q s μ)`` each share ``(g_j t_j)^q = clip(F_j E, L_j, U_j)``
    (``F_j = (g_j r_j)^q``, ``L_j``, ``U_j`` the shares at the bounds) is piecewise linear
    in E, and so is the budget. Its breakpoints ``L_j/F_j``, ``U_j/F_j`` are sorted per
    point, the last one within the budget found by bisection (four steps for twelve), and E
    solved exactly on the linear piece after it.
``newton`` (exponents differ)
    Newton's method on μ, kept inside a bisection bracket.
"""

from __future__ import annotations

import numpy as np

NEWTON_STEPS = 100
BUDGET_RTOL = 1e-14
CHUNK_ROWS = 8192
"""Rows solved at a time: the temporaries of a chunk stay in the cache (2.4e6 points/s in
one piece of 10^5 rows, 3.8e6 in chunks of 8192, on the benchmark machine)."""


def kkt_solve(g, c, k, lower, upper, q):
    """Tolerances (P, m) and multipliers λ (P,) of the normalised GP at every row of ``g``.

    ``g`` is (P, m), the others (m,); every row must be feasible (Σ (g·lower)^q ≤ 1). The
    exact piecewise solution where the exponents ``k`` are equal, Newton's method otherwise
    (module docstring).
    """
    solve = _exact if np.all(k == k[0]) else _newton
    g = np.asarray(g, dtype=float)
    parts = [solve(g[start:start + CHUNK_ROWS], c, k, lower, upper, q)
             for start in range(0, g.shape[0], CHUNK_ROWS)] or [solve(g, c, k, lower, upper, q)]
    return (np.concatenate([t for t, _ in parts]), np.concatenate([lam for _, lam in parts]))


def _exact(g, c, k, lower, upper, q):
    """Equal exponents: the budget is piecewise linear in E = e^(−q s μ) (module docstring).
    A tolerance with a zero coefficient never binds and stays at its upper bound. Worked in
    (m, P) layout, where a sum over the tolerances is m vector additions."""
    g = np.ascontiguousarray(g.T)
    c, k, lower, upper = (np.asarray(x, dtype=float)[:, None] for x in (c, k, lower, upper))
    positive = g > 0.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        share = (k * c / q) ** (q / (k + q)) * g ** (q * k / (k + q))  # F_j = (g_j r_j)^q
        at_lower, at_upper = _power(g * lower, q), _power(g * upper, q)
        leaves = at_lower / share  # E at which each share leaves its lower bound
        reaches = at_upper / share  # and reaches its upper one
    at_upper[~positive], leaves[~positive], reaches[~positive] = 0.0, 0.0, np.inf
    all_upper = at_upper.sum(axis=0) <= 1.0
    breaks = np.ascontiguousarray(np.concatenate([leaves, reaches]).T)
    breaks.sort(axis=1)

    def budget(e):
        return np.minimum(np.maximum(share * e, at_lower), at_upper).sum(axis=0)

    flat = np.arange(g.shape[1]) * breaks.shape[1]
    low, high = np.zeros(g.shape[1], dtype=int), np.full(g.shape[1], breaks.shape[1])
    while np.any(high - low > 1):  # the last breakpoint within the budget (the first is)
        middle = (low + high) // 2
        within = budget(breaks.ravel()[flat + np.minimum(middle, breaks.shape[1] - 1)]) <= 1.0
        low, high = np.where(within, middle, low), np.where(within, high, middle)
    e_low = breaks.ravel()[flat + low]
    free = (leaves <= e_low) & (reaches > e_low)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = e_low + (1.0 - budget(e_low)) / np.where(free, share, 0.0).sum(axis=0)
        t = np.clip((share * e) ** (1.0 / q) / g, lower, upper)
        lam = e ** (-(k[0, 0] + q) / q)
    t = np.where(positive & ~all_upper, t, upper)
    return t.T, np.where(all_upper, 0.0, lam)


def _power(x, q):
    """``x**q`` for the combination's power q (1 or 2) without a general power."""
    return x if q == 1 else x * x


def _newton(g, c, k, lower, upper, q):
    """Unequal exponents: Newton's method on μ = log λ inside a bisection bracket. In μ,
    ``log t_j = A_j − μ/(k_j + q)`` with ``A_j = log(k_j c_j / (q g_j^q))/(k_j + q)``."""
    slope = 1.0 / (k + q)
    offset = np.log(k * c / (q * g**q)) * slope
    log_lower, log_upper = np.log(lower), np.log(upper)

    def budget_at(mu):
        log_t = np.clip(offset - mu[:, None] * slope, log_lower, log_upper)
        share = (g * np.exp(log_t)) ** q
        inside = (log_t > log_lower) & (log_t < log_upper)
        return np.exp(log_t), share.sum(axis=1) - 1.0, -(share * inside * slope).sum(axis=1)

    all_upper = np.sum((g * upper) ** q, axis=1) <= 1.0
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        # μ where every unclipped t_j is at most min(upper_j, 1/g_j): the budget is exceeded
        mu_lo = np.min((offset - np.minimum(log_upper, -np.log(g))) / slope, axis=1)
    mu_hi = np.max((offset - log_lower) / slope, axis=1)  # every t_j at its lower bound
    mu_lo = np.where(all_upper, mu_hi, mu_lo)
    mu = 0.5 * (mu_lo + mu_hi)
    for _ in range(NEWTON_STEPS):
        _, excess, derivative = budget_at(mu)
        done = (np.abs(excess) < BUDGET_RTOL) | all_upper | (mu_hi - mu_lo < BUDGET_RTOL)
        if np.all(done):
            break
        mu_lo, mu_hi = np.where(excess > 0, mu, mu_lo), np.where(excess > 0, mu_hi, mu)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = mu - excess / (q * derivative)
        step = np.where((newton > mu_lo) & (newton < mu_hi), newton, 0.5 * (mu_lo + mu_hi))
        mu = np.where(done, mu, step)
    t, _, _ = budget_at(mu)
    lam = np.where(all_upper, 0.0, np.exp(mu))
    return np.where(all_upper[:, None], upper, t), lam
