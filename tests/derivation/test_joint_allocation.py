"""The joint grade (derivation/joint_allocation.py): the exchange method against brute force,
certified where the budget binds, never dearer than the tight grade."""

from __future__ import annotations

import numpy as np
import pytest

from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.allocation_table import tolerance_table
from gfimu_design.derivation.conic_gp import solve_posynomial
from gfimu_design.derivation.design_points import Designs
from gfimu_design.derivation.joint_allocation import (
    _constraint,
    _merged,
    allocate_joint,
    model_of,
    worst_case_of,
)
from gfimu_design.derivation.tolerances import TOLERANCE_KEYS, TOLERANCES, resolve
from gfimu_design.errors import InputError
from gfimu_design.physics.joint_worst_case import rate_error_bound, state_bounds
from gfimu_design.physics.witness import replay
from gfimu_design.physics.worst_state_search import WorstState, search

KEYS = [TOLERANCE_KEYS[n] for n in TOLERANCES]


def _designs(ratio=0.05, lever_arm=0.1, **settings):
    return Designs(lever_arm, 12.566, 12.566 * ratio, 0.0, 31.4, **settings)


@pytest.mark.parametrize("ratio, lever_arm", [(0.001, 0.1), (0.01, 0.1), (0.1, 0.1),
                                              (0.3, 0.003), (0.6, 0.001)])
def test_joint_sheet_is_certified_and_attained_where_the_budget_binds(ratio, lever_arm):
    """Six-unit, Δω*/ω* from 0.1 % to 60 % (lever arms where the budget binds): certified
    upper ≤ Δω*, the witness (replayed) ≥ 0.98·Δω* (0.99 is what it reaches: the bound keeps
    the sign of its second-order terms, issue 11), and the sheet never dearer than the tight
    grade's
    (paper convention; the exact convention's first-order sheet is cheaper above 10 % only
    because it fails: its budget ignores the square root, issue 11)."""
    designs = _designs(ratio, lever_arm, bound="joint")
    table, (witness,) = allocate_joint(designs, resolve())
    row = table.iloc[0]
    assert row.status == "optimal" and row.path == "exchange"
    assert "joint worst case" in row.binding
    rate_error = designs.rate_error[0]
    assert row.certified_upper_rad_s <= rate_error
    assert row.witness_rate_error_rad_s >= 0.98 * rate_error
    assert replay(witness) == pytest.approx(row.witness_rate_error_rad_s, rel=1e-12)
    for convention in ("paper", "exact") if ratio <= 0.1 else ("paper",):
        tight = allocate(_designs(ratio, lever_arm, bound="tight",
                                  convention=convention)).iloc[0]
        assert row.cost <= tight.cost * (1 + 1e-9)


@pytest.mark.slow
def test_exchange_against_brute_force_over_a_dense_set_of_states():
    """Brute force: the GP solved against 400 random legal states (its second-order
    corrections iterated to their fixed point, and near-parallel constraints merged, as the
    exchange does). The exchange's sheet
    meets every one of them (per-state bound ≤ Δω*), so it costs at least the brute-force
    sheet; the brute-force sheet is cheaper only by failing a state the exchange found."""
    designs = _designs(0.05, bound="joint")
    row = allocate(designs).iloc[0]
    model = model_of(designs, 0)
    lower, upper, c, k, fixed = tolerance_table(resolve())
    rng = np.random.default_rng(5)
    states = []
    for component in range(3):
        omega = rng.normal(size=(4000, 3))
        omega *= 31.4 / np.linalg.norm(omega, axis=1, keepdims=True)
        omega = omega[np.abs(omega[:, component]) >= 12.566][:133]
        states += [WorstState(np.zeros(3), w, np.zeros(3), component, 0.0, 0.0, 0)
                   for w in omega]
    rate_error = designs.rate_error[0]
    exchange_t = row[KEYS].to_numpy(dtype=float)
    for state in states:
        lowering, raising = state_bounds(model, *(x[None, :] for x in state.state),
                                         [state.component], exchange_t)
        assert rate_error_bound(lowering, abs(state.omega[state.component]),
                                raising=raising)[0] <= rate_error
    aim, t = rate_error * (1 - 5e-3), lower
    for _ in range(6):
        status, t = solve_posynomial(c, k, _merged([_constraint(model, s, aim, t)
                                                    for s in states]), lower, upper)
    brute = sum(cj * tj ** -kj for cj, tj, kj in zip(c, t, k))
    assert status == "optimal" and brute <= row.cost * (1 + 1e-6)
    worst = search(model, t)
    if worst.value <= rate_error:
        assert row.cost <= brute * (1 + 1e-3)
    else:  # the states it missed: the exchange's sheet costs more because it must
        assert worst.value > aim


def test_joint_infeasible_is_an_answer_with_its_reason():
    """A Δω* below what the best achievable tolerances reach: status infeasible, the reason
    in rad/s, and the smallest feasible Δω* reported."""
    row = allocate(Designs(0.01, 1.0, 0.001, 0.0, 3.0, bound="joint")).iloc[0]
    assert row.status == "infeasible"
    assert "best achievable tolerances" in row.reason
    assert row.rate_error_min_feasible_rad_s > 0.001


def test_joint_refuses_rss_and_the_lever_arm_gp():
    """The joint grade is a worst case: rss is refused, as is the lever-arm GP."""
    from gfimu_design.derivation.lever_arm_allocation import allocate_lever_arm
    from gfimu_design.derivation.tolerances import LeverArmDesign

    with pytest.raises(InputError, match="combination"):
        allocate(_designs(bound="joint", combination="rss"))
    with pytest.raises(InputError, match="bound"):
        allocate_lever_arm(_designs(bound="joint"), LeverArmDesign(0.01, 0.2))



@pytest.mark.parametrize("cap", [1_000, 40])
def test_a_search_that_cannot_close_its_gap_lowers_the_aim_by_it(monkeypatch, cap):
    """With the branch-and-bound held to ``cap`` boxes (a gravity-dominated envelope, where
    W0's direction matters), its bound does not close; the exchange lowers its aim by the
    gap and the sheet it then issues is certified (upper ≤ Δω*)."""
    import gfimu_design.derivation.joint_allocation as joint

    found = []

    def capped(*args, **settings):
        found.append(search(*args, **{**settings, "max_nodes": cap}))
        return found[-1]

    monkeypatch.setattr(joint, "search", capped)
    table, (witness,) = allocate_joint(Designs(0.05, 1.0, 0.3, 9.81, 3.0, bound="joint"),
                                       resolve())
    row = table.iloc[0]
    assert row.status == "optimal" and witness is not None
    assert row.certified_upper_rad_s <= 0.3
    first = found[1]  # found[0] is the best achievable tolerances' search
    assert not first.stopped_early and first.upper > 0.3  # the first certification failed
    assert row.exchange_iterations >= 2


@pytest.mark.slow
def test_a_bound_that_never_closes_fails_with_a_reason(monkeypatch):
    """A search whose bound stays above Δω* with no state above the aim: after one lowering
    of the aim the point fails, its reason giving the bound, the state and the boxes; no
    sheet that is not certified."""
    import gfimu_design.derivation.joint_allocation as joint

    def loose(model, t, **settings):
        found = search(model, t, **settings)
        return WorstState(*found.state, found.component, found.value, 2 * 0.3, 7, False)

    monkeypatch.setattr(joint, "search", loose)
    table, (witness,) = allocate_joint(Designs(0.05, 1.0, 0.3, 9.81, 3.0, bound="joint"),
                                       resolve())
    row = table.iloc[0]
    assert row.status == "failed: not certified" and witness is None
    assert "certified upper bound 0.6 rad/s" in row.reason and "within 7 boxes" in row.reason
    assert np.isnan(row[KEYS].astype(float)).all()
    assert row.exchange_iterations == 2


@pytest.mark.parametrize("ratio, lever_arm", [(0.001, 0.1), (0.01, 0.1), (0.1, 0.1),
                                              (0.3, 0.01), (0.6, 0.005)])
def test_no_grade_issues_a_sheet_a_legal_unit_violates(ratio, lever_arm):
    """Six-unit, Δω*/ω* from 0.1 % to 60 %: the sheet of every worst-case grade and
    convention (paper, tight, search; exact where it is defined) is proved by the joint
    worst case's certified search (what `verify` replays as its witness): its upper bound
    is at most Δω*, and so is the witness a legal unit attains."""
    checked = 0
    for bound, convention in [("paper", "paper"), ("tight", "paper"), ("search", "paper"),
                              ("tight", "exact"), ("search", "exact")]:
        designs = _designs(ratio, lever_arm, bound=bound, convention=convention)
        row = allocate(designs).iloc[0]
        if row.status not in ("optimal", "optimal_inaccurate"):
            continue
        found, witness = worst_case_of(designs, row[KEYS].to_numpy(dtype=float))
        assert found.upper <= designs.rate_error[0] * (1 + 1e-9), (bound, convention)
        assert replay(witness) <= found.upper * (1 + 1e-9)
        checked += 1
    assert checked >= 3


def test_near_parallel_constraints_merge_into_one_that_implies_both():
    """Constraints whose coefficients agree to MERGE_RTOL become one with the larger of each
    coefficient (so it implies both); others stay apart."""
    from gfimu_design.derivation.joint_allocation import MERGE_RTOL

    powers = np.eye(3)
    a = np.array([1.0, 2.0, 3.0])
    close = a * (1 + 0.5 * MERGE_RTOL * np.array([1.0, -1.0, 1.0]))
    far = a * np.array([1.0, 1.0, 1.1])
    merged = _merged([(a, powers), (close, powers), (far, powers)])
    assert len(merged) == 2
    np.testing.assert_array_equal(merged[0][0], np.maximum(a, close))
    np.testing.assert_array_equal(merged[1][0], far)


def test_settled_corrections_make_the_gp_exact_where_it_binds():
    """At 30 % (where the second-order terms matter), the GP against the sheet's worst
    state, its corrections settled from the sheet: at its answer the sign-aware bound of
    that state is the aim, from above to 10·SETTLED and from below to 0.1 % (the corrected
    posynomial is exact where it binds, not a first-order stand-in)."""
    from gfimu_design.derivation.joint_allocation import SETTLED, _allocation

    designs = _designs(0.3, 0.003, bound="joint")
    row = allocate(designs).iloc[0]
    model = model_of(designs, 0)
    lower, upper, c, k, _ = tolerance_table(resolve())
    t = row[KEYS].to_numpy(dtype=float)
    states = [search(model, t)]
    status, again = _allocation(model, states, designs.rate_error[0] * (1 - 5e-3), t, c, k,
                                lower, upper)
    assert status == "optimal"
    lowering, raising = state_bounds(model, *(x[None, :] for x in states[0].state),
                                     [states[0].component], again)
    worst = rate_error_bound(lowering, abs(states[0].omega[states[0].component]),
                             raising=raising)[0]
    aim = designs.rate_error[0] * (1 - 5e-3)
    assert aim * (1 - 1e-3) <= worst <= aim * (1 + 10 * SETTLED)


@pytest.mark.parametrize("ratio", [0.05, 0.6])
def test_no_certificate_at_a_degenerate_lever_arm(ratio):
    """Issue 36, item 2: lever arms from 1e-15 m up (one a decade, Δω*/ω* = 5 % and 60 %):
    each is refused naming the lever arm (below about 1e-9 m, where the estimator's pseudo-
    inverse drops the centripetal columns and a lever arm of 1e-12 m was certified at 0
    rad/s), reported infeasible, or certified with a positive bound that its own witness,
    replayed in the exact model, does not exceed (1e-9 relative: the replay's arithmetic)."""
    outcomes = []
    for lever_arm in np.logspace(-15, -1, 15):
        try:
            table, witnesses = allocate_joint(_designs(ratio, lever_arm), resolve(None))
        except InputError as refused:
            assert refused.field == "lever_arm" and lever_arm < 1e-6
            outcomes.append("refused")
            continue
        row = table.iloc[0]
        outcomes.append(row.status)
        if row.status == "infeasible":
            assert row.reason
            continue
        assert row.status == "optimal" and row.certified_upper_rad_s > 0.0
        assert replay(witnesses[0]) <= row.certified_upper_rad_s * (1.0 + 1e-9)
    assert outcomes[0] == "refused" and "optimal" in outcomes  # both ends are reached


@pytest.mark.parametrize("bound", ["joint", "yield"])
def test_a_degenerate_lever_arm_is_refused_on_the_command_line(bound, capsys):
    """Every certified grade refuses it with one line naming --lever-arm, exit 2."""
    from gfimu_design.cli import main

    assert main(["requirements", "--lever-arm", "1e-12 m", "--bound", bound]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "--lever-arm" in error and "1e-12 m" in error


def test_the_certificate_gap_is_stated_on_the_sheet():
    """Issue 36, item 5: every joint row says how far its certified bound lies above what
    its witness attains (the exact worst case is between them); on the built-in design the
    exchange's 1 % aim and the search's own precision leave it within 2 % (1.014 here)."""
    table, witnesses = allocate_joint(_designs(), resolve(None))
    row = table.iloc[0]
    assert row.certificate_gap == pytest.approx(
        row.certified_upper_rad_s / replay(witnesses[0]), rel=1e-9)
    assert 1.0 <= row.certificate_gap <= 1.02


def test_the_smallest_feasible_rate_error_of_an_infeasible_sheet_is_feasible():
    """Issue 36, item 5's leftover: an infeasible joint row's ``rate_error_min_feasible_rad_s``
    was a legal state's error, itself infeasible (only 1.02× of it was feasible on the 25 mm
    spinner). It is now the certified bound over the exchange's 1 % aim: a Δω* of it is
    allocated, one 2 % below it is not (the bound's 1 % search and the aim's 1 %)."""
    from dataclasses import replace

    designs = _designs(0.0005, 0.001)
    table, _ = allocate_joint(designs, resolve(None))
    smallest = table.rate_error_min_feasible_rad_s.iloc[0]
    assert table.status.iloc[0] == "infeasible" and smallest > designs.rate_error[0]
    for factor, status in ((1.0, "optimal"), (0.98, "infeasible")):
        again, _ = allocate_joint(replace(designs, rate_error=np.array([smallest * factor])),
                                  resolve(None))
        assert again.status.iloc[0] == status


def test_a_certificate_below_its_own_witness_is_not_a_certificate():
    """Issue 36, item 2: a row whose certified bound lies below what its witness attains (or
    is not positive) proves nothing: it is reported infeasible, with the reason; a row whose
    bound holds its witness is left as it is."""
    import pandas as pd

    from gfimu_design.derivation.joint_allocation import _refuse_contradictions

    frame = pd.DataFrame({"status": ["optimal"] * 3, "reason": [""] * 3,
                          "certified_upper_rad_s": [0.0, 0.01, 0.02],
                          "witness_rate_error_rad_s": [14.2, 0.02, 0.0198]})
    _refuse_contradictions(frame)
    assert list(frame.status) == ["infeasible", "infeasible", "optimal"]
    assert "contradicts its own witness" in frame.reason[0] and frame.reason[2] == ""
