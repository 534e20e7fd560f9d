"""Tolerance contributors (derivation/tolerance_shares.py, issue 39 item 4): each sheet's
shares of its worst error sum to 100 %, are never negative, are ranked, and each lies
between the tolerance's first-order term and what setting it to zero would remove."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.allocation_table import contributions
from gfimu_design.derivation.design_points import Designs
from gfimu_design.derivation.joint_allocation import allocate_joint, model_of, worst_case_of
from gfimu_design.derivation.tolerance_shares import ranked, sheet_shares, worst_state_shares
from gfimu_design.derivation.tolerances import resolve
from gfimu_design.physics.joint_worst_case import (
    GAIN_NAMES,
    product_vector,
    state_gains,
)

SUM_RTOL = 1e-12
"""Shares are terms over their own sum: 1 to rounding of a sum of six doubles."""


def _designs(**settings):
    return Designs(0.05, 12.566, 0.6283, 0.0, 31.4, **settings)


def _posynomial(model, t, state, component) -> float:
    """D(t) = Σ g_i·t_i + Σ h_ab·t_a·t_b at one state (state_gains)."""
    w0, omega, alpha = (np.asarray(x, dtype=float)[None, :] for x in state)
    gains, products = state_gains(model, w0, omega, alpha, [component])
    return float(gains[0] @ t + products[0] @ product_vector(t))


def test_ranked_shares_sum_to_one_largest_first():
    shares = ranked({"bias": 1.0, "position": 3.0, "noise_density": 0.0})
    assert [s["tolerance"] for s in shares] == ["position", "bias", "noise_density"]
    assert [s["share"] for s in shares] == [0.75, 0.25, 0.0]
    assert ranked({"bias": 0.0})[0]["share"] == 0.0  # nothing to share: no division by zero


@pytest.mark.parametrize("scale", [0.3, 1.0, 3.0])
def test_worst_state_shares_bracketed_by_the_first_order_term_and_the_removal(scale):
    """At the worst state of a sheet (the joint search's), for every tolerance i:
    g_i·t_i ≤ share_i·D ≤ D(t) − D(t with t_i = 0) — the share is its first-order term plus
    half of each product it is in, the removal takes the whole of each product."""
    designs = _designs(bound="joint")
    t = scale * np.array([2e-3, 1e-3, 1e-3, 2e-4, 2e-3, 2e-4])  # SI, by GAIN_NAMES
    found, _ = worst_case_of(designs, t)
    model = model_of(designs, 0)
    shares = {s["tolerance"]: s["share"]
              for s in worst_state_shares(model, t, found.state, found.component)}
    assert sum(shares.values()) == pytest.approx(1.0, rel=SUM_RTOL)
    total = _posynomial(model, t, found.state, found.component)
    w0, omega, alpha = (np.asarray(x)[None, :] for x in found.state)
    gains = state_gains(model, w0, omega, alpha, [found.component])[0][0]
    for i, name in enumerate(GAIN_NAMES):
        without = t.copy()
        without[i] = 0.0
        removal = total - _posynomial(model, without, found.state, found.component)
        assert gains[i] * t[i] * (1 - 1e-12) <= shares[name] * total
        assert shares[name] * total <= removal * (1 + 1e-12) + 1e-300


def test_every_joint_sheet_carries_its_shares():
    table, _ = allocate_joint(_designs(bound="joint"), resolve())
    shares = json.loads(table.iloc[0].tolerance_shares)
    assert {s["tolerance"] for s in shares} == set(GAIN_NAMES)
    assert all(s["share"] >= 0 for s in shares)
    assert sum(s["share"] for s in shares) == pytest.approx(1.0, rel=SUM_RTOL)
    assert [s["share"] for s in shares] == sorted((s["share"] for s in shares), reverse=True)
    assert sheet_shares(table.iloc[0]) == shares


@pytest.mark.parametrize("combination, power", [("worst", 1), ("rss", 2)])
def test_first_order_shares_are_each_term_over_their_sum(combination, power):
    """A first-order sheet: a_j·t_j over Σ a_k·t_k (their squares for root-sum-square)."""
    row = allocate(_designs(bound="tight", combination=combination)).iloc[0]
    terms = contributions(pd.DataFrame([row])).iloc[0] ** power
    shares = {s["tolerance"]: s["share"] for s in sheet_shares(row)}
    assert sum(shares.values()) == pytest.approx(1.0, rel=SUM_RTOL)
    for name, term in terms.items():
        assert shares[name] == pytest.approx(term / terms.sum(), rel=SUM_RTOL)
