"""Tolerance contributors, as tolerance analysts read them: each tolerance's share of a
sheet's worst rate error, summing to 100 %, ranked (the chart a stack-up tool leads with).

**Joint grade.** At the worst state the search found (W0, ω, ω̇, component j), the change of
the estimate of ω_j² the errors can make is bounded by the posynomial ``D = Σ_i g_i·t_i +
Σ_(a,b) h_ab·t_a·t_b`` of :func:`~gfimu_design.physics.joint_worst_case.state_gains` — the
first-order stack each tolerance adds to, plus the second-order products. A tolerance's share
is its first-order term ``g_i·t_i`` plus half of each product term it is in, over D: the
shares sum to 1 exactly, and to first order they are its share of the rate error too (the
rate error is ``D/(2|ω_j|)`` to first order in D).

**First-order grades** (paper, tight, search). The worst-case accelerometer error is the sum
of each tolerance's term ``a_j·t_j`` (:func:`~gfimu_design.derivation.allocation_table.
contributions`): a tolerance's share is its term over the sum.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from ..physics.joint_worst_case import (
    GAIN_NAMES,
    TOLERANCE_PRODUCTS,
    JointModel,
    product_vector,
    state_gains,
)
from .allocation_table import contributions


def ranked(terms: dict[str, float]) -> list[dict]:
    """``terms`` (tolerance -> its non-negative part of the worst error) as shares summing
    to 1, largest first: ``[{"tolerance", "share"}]``."""
    total = sum(terms.values())
    order = sorted(terms, key=lambda name: -terms[name])
    return [{"tolerance": name, "share": terms[name] / total if total > 0 else 0.0}
            for name in order]


def worst_state_shares(model: JointModel, t: np.ndarray, state, component: int) -> list[dict]:
    """Each tolerance's share of D at the worst ``state`` (W0, ω, ω̇) for rate ``component``,
    with tolerances ``t`` (by GAIN_NAMES, SI): module docstring."""
    w0, omega, alpha = (np.asarray(x, dtype=float)[None, :] for x in state)
    gains, products = state_gains(model, w0, omega, alpha, [component])
    terms = dict(zip(GAIN_NAMES, gains[0] * t))
    for (a, b), term in zip(TOLERANCE_PRODUCTS, products[0] * product_vector(t)):
        terms[a] += 0.5 * term
        terms[b] += 0.5 * term
    return ranked({name: float(value) for name, value in terms.items()})


def sheet_shares(row: pd.Series) -> list[dict]:
    """The ranked shares of one solved allocation row: the joint grade's at its worst state
    (its ``tolerance_shares``), the yield grade's at its failing (or worst) units' worst
    states (``yield_contributors``, :func:`~gfimu_design.derivation.yield_statistics.
    contributions`), else each first-order term ``a_j·t_j`` over their sum (their squares
    for a root-sum-square combination)."""
    for key in ("tolerance_shares", "yield_contributors"):
        if isinstance(row.get(key), str):
            return json.loads(row[key])
    power = 2 if row.combination == "rss" else 1
    terms = contributions(row.to_frame().T).iloc[0]
    return ranked({name: float(value) ** power for name, value in terms.items()})
