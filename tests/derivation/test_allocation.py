"""The tolerance allocation: closed form against cvxpy, certificates, duals, infeasibility."""

import math

import numpy as np
import pytest

from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.design_points import Designs
from gfimu_design.derivation.lever_arm_allocation import allocate_lever_arm
from gfimu_design.derivation.tolerances import (
    DEFAULT_TOLERANCES,
    TOLERANCE_KEYS,
    TOLERANCES,
    LeverArmDesign,
    Tolerance,
)
from gfimu_design.errors import InputError

KEYS = [TOLERANCE_KEYS[name] for name in TOLERANCES]
SPINNER = dict(omega_min=4 * math.pi, rate_error=math.radians(1.0), specific_force=9.81,
               omega_max=10 * math.pi)


def random_instance(rng, count=20, combination="worst", exponents="mixed"):
    """Random design points, tolerances with random bounds, weights, exponents (one for all
    where ``exponents`` is ``equal``: the closed form's exact path), one fixed."""
    designs = Designs(lever_arm=rng.uniform(0.05, 0.3, count),
                      omega_min=rng.uniform(5.0, 20.0, count),
                      rate_error=rng.uniform(0.005, 0.05, count),
                      specific_force=rng.uniform(0.0, 50.0, count),
                      omega_max=rng.uniform(20.0, 40.0, count),
                      angular_accel=rng.uniform(0.0, 100.0, count),
                      combination=combination, bound=rng.choice(["paper", "tight"]))
    tolerances = {}
    common = rng.uniform(0.5, 2.0) if exponents == "equal" else None
    for name, base in DEFAULT_TOLERANCES.items():
        tolerances[name] = Tolerance(lower=base.lower, upper=base.upper * rng.uniform(0.1, 1.0),
                                     reference=base.reference, weight=rng.uniform(0.2, 5.0),
                                     exponent=common or rng.uniform(0.5, 2.0))
    fixed_name = rng.choice(TOLERANCES)
    tol = tolerances[fixed_name]
    tolerances[fixed_name] = Tolerance(tol.lower, tol.upper, tol.reference, tol.weight,
                                       tol.exponent, fixed=tol.lower * 3)
    return designs, tolerances


@pytest.mark.parametrize("method, path", [("cvxpy", "cvxpy_dpp"), ("clarabel", "clarabel")])
@pytest.mark.parametrize("combination", ["worst", "rss"])
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("exponents", ["equal", "mixed"])
def test_closed_form_agrees_with_clarabel(combination, seed, method, path, exponents):
    """On random instances the vectorised KKT path and the GP in Clarabel (through cvxpy's
    DPP, or as an exponential-cone program handed to it directly) agree: the cost to 1e-6
    relative; the tolerances to 1e-4 through cvxpy, since near a flat optimum an
    interior-point solver stopping at a cost error δ leaves the tolerances off by about
    sqrt(δ), and to 1e-6 directly, where Newton's method polishes Clarabel's point."""
    designs, tolerances = random_instance(np.random.default_rng(seed), combination=combination,
                                          exponents=exponents)
    closed = allocate(designs, tolerances, method="closed_form")
    solver = allocate(designs, tolerances, method=method)
    assert (closed.status == solver.status).all()
    ok = closed.status == "optimal"
    assert ok.sum() >= 5, "the instance should have feasible points"
    np.testing.assert_allclose(closed.cost[ok], solver.cost[ok], rtol=1e-6)
    np.testing.assert_allclose(closed.loc[ok, KEYS], solver.loc[ok, KEYS],
                               rtol=1e-6 if method == "clarabel" else 1e-4)
    # the closed form is the better optimum: within budget and no costlier than Clarabel's
    # where Clarabel keeps the budget too (an interior-point iterate may overspend it by its
    # feasibility tolerance, and so cost a little less)
    kept = solver.budget_used[ok] <= 1.0 + 1e-12
    assert (closed.cost[ok][kept] <= solver.cost[ok][kept] * (1 + 1e-8)).all()
    assert (solver.budget_used[ok] <= 1.0 + 1e-7).all()
    assert set(closed.path) == {"closed_form"} and set(solver.path) == {path}


@pytest.mark.parametrize("combination", ["worst", "rss"])
@pytest.mark.parametrize("exponents", ["equal", "mixed"])
def test_certificates(combination, exponents):
    """Solved allocations: total within the budget to 1e-9, every bound respected, and the
    KKT conditions hold (stationarity for interior tolerances, complementarity for λ)."""
    designs, tolerances = random_instance(np.random.default_rng(42), 200, combination,
                                          exponents)
    table = allocate(designs, tolerances)
    ok = table.status == "optimal"
    assert ok.sum() > 50
    assert (table.total_error_m_s2[ok] <= table.accel_error_budget_m_s2[ok] * (1 + 1e-9)).all()
    for name, key in zip(TOLERANCES, KEYS):
        tol = tolerances[name]
        assert (table[key][ok] >= tol.lower * (1 - 1e-12)).all()
        assert (table[key][ok] <= tol.upper * (1 + 1e-12)).all()
    # complementarity: a slack budget has zero marginal cost
    slack = ok & (table.budget_used < 1 - 1e-6)
    assert (table.budget_marginal_cost_per_m_s2[slack] == 0).all()
    # stationarity: for a tolerance strictly inside its bounds,
    # d cost_j/d t_j = marginal · d total/d t_j
    q = 1 if combination == "worst" else 2
    a = np.column_stack([table.bias_m_s2 * 0 + 1.0, table.force_parallel_m_s2,
                         table.force_orthogonal_m_s2, table.noise_gain_rthz,
                         table.misalignment_coeff_m_s2_per_rad, table.position_coeff_per_s2])
    for j, (name, key) in enumerate(zip(TOLERANCES, KEYS)):
        tol = tolerances[name]
        t = table[key].to_numpy()
        inside = ok & (t > tol.lower * 1.001) & (t < tol.upper * 0.999) & (tol.fixed is None)
        dcost = -tol.exponent * tol.cost(t) / t
        total = table.total_error_m_s2.to_numpy()
        dtotal = a[:, j] ** q * t ** (q - 1) * total ** (1 - q)
        np.testing.assert_allclose(dcost[inside], (table.budget_marginal_cost_per_m_s2 *
                                                   dtotal)[inside], rtol=1e-6)


@pytest.mark.parametrize("combination", ["worst", "rss"])
@pytest.mark.parametrize("method", ["closed_form", "clarabel", "cvxpy"])
def test_marginal_cost_matches_finite_differences(combination, method):
    """The dual (λ) read as d cost/d ΔA^maxmax equals a central finite difference; ΔA^maxmax
    is moved through Δω* (7), which no coefficient depends on."""
    tolerances = {"bias": Tolerance(DEFAULT_TOLERANCES["bias"].lower, 10e-3, 1e-2, fixed=2e-4)}
    h = 1e-5
    results = [allocate(Designs(0.1, combination=combination,
                                **{**SPINNER, "rate_error": SPINNER["rate_error"] * s}),
                        tolerances, method) for s in (1 - h, 1.0, 1 + h)]
    budget = results[1].accel_error_budget_m_s2[0]
    finite_difference = (results[2].cost[0] - results[0].cost[0]) / (2 * h * budget)
    assert results[1].status[0] == "optimal"
    assert results[1].budget_marginal_cost_per_m_s2[0] == pytest.approx(finite_difference,
                                                                        rel=1e-4)
    assert results[1].budget_marginal_cost_per_m_s2[0] < 0


def test_infeasible_point_is_a_row_with_its_reason_and_a_way_out():
    """A too-small lever arm is infeasible; the row says why and what would be feasible."""
    table = allocate(Designs(np.array([0.005, 0.1]), **SPINNER))
    assert list(table.status) == ["infeasible", "optimal"]
    reason = table.reason[0]
    assert "best achievable tolerances need" in reason and "position" in reason
    assert np.isnan(table.cost[0]) and table.binding[0] == ""
    v_min, dw_min = table.lever_arm_min_feasible_m[0], table.rate_error_min_feasible_rad_s[0]
    assert v_min > 0.005 and dw_min > SPINNER["rate_error"]
    for v, dw, expected in ((v_min * 1.001, SPINNER["rate_error"], "optimal"),
                            (v_min * 0.999, SPINNER["rate_error"], "infeasible"),
                            (0.005, dw_min * 1.001, "optimal"),
                            (0.005, dw_min * 0.999, "infeasible")):
        point = allocate(Designs(v, **{**SPINNER, "rate_error": dw}))
        assert point.status[0] == expected


def test_solver_agrees_on_infeasibility():
    designs = Designs(0.005, **SPINNER)
    assert allocate(designs, method="cvxpy").status[0] == "infeasible"
    assert allocate(designs, method="cvxpy_rebuild").status[0] == "infeasible"


def test_fixed_tolerances_alone_over_budget():
    table = allocate(Designs(0.1, **SPINNER),
                     {"bias": Tolerance(1e-5, 1.0, 1e-3, fixed=0.5)})
    assert table.status[0] == "infeasible"
    assert table.reason[0].startswith("the fixed tolerances alone need")


def test_fixed_tolerance_is_kept():
    table = allocate(Designs(0.1, **SPINNER),
                     {"position": Tolerance(1e-6, 1e-3, 1e-4, fixed=2e-6)})
    assert table.status[0] == "optimal" and table.position_tol_m[0] == 2e-6


def test_loose_budget_puts_everything_at_upper():
    """A budget larger than all upper bounds need: λ = 0, every tolerance at its upper bound."""
    table = allocate(Designs(0.3, omega_min=5.0, rate_error=1.0, specific_force=1.0,
                             omega_max=5.0))
    assert table.status[0] == "optimal" and table.budget_used[0] < 1
    for name, key in zip(TOLERANCES, KEYS):
        assert table[key][0] == DEFAULT_TOLERANCES[name].upper
    assert table.budget_marginal_cost_per_m_s2[0] == 0.0
    assert "budget" not in table.binding[0].split("; ")


def test_unbounded_status_is_reported():
    """cvxpy's unbounded status maps to ours (cannot arise from checked input: every cost
    and coefficient is positive and the budget bounds every tolerance)."""
    import cvxpy as cp

    from gfimu_design.derivation.cvxpy_path import solve_gp
    x = cp.Variable(pos=True)
    assert solve_gp(cp.Problem(cp.Minimize(x), [x <= 1.0])) == "unbounded"


def test_lever_arm_as_design_variable():
    """The optimal v of the GP is no worse than any lever arm on a grid (fixed-v allocation
    plus size cost), and re-allocating at that v gives the same cost."""
    size = LeverArmDesign(0.01, 0.3, weight=100.0)
    free = allocate_lever_arm(Designs(0.1, **SPINNER), size)
    assert free.status[0] == "optimal"
    v_best = free.lever_arm_m[0]
    grid = np.geomspace(0.01, 0.3, 300)
    fixed = allocate(Designs(grid, **SPINNER))
    total = fixed.cost + size.checked().cost(grid)
    assert free.cost[0] <= np.nanmin(total) * (1 + 1e-6)
    again = allocate(Designs(v_best, **SPINNER))
    assert again.cost[0] + free.size_cost[0] == pytest.approx(free.cost[0], rel=1e-6)


@pytest.mark.parametrize("combination", ["worst", "rss"])
def test_lever_arm_variable_with_fixed_tolerance_and_upper_bound(combination):
    size = LeverArmDesign(0.01, 0.05, weight=1e-3)  # cheap size: v goes to its upper bound
    table = allocate_lever_arm(Designs(0.1, combination=combination, **SPINNER), size,
                               {"bias": Tolerance(1e-5, 1e-2, 1e-3, fixed=1e-4)})
    assert table.status[0] == "optimal"
    assert table.lever_arm_m[0] == pytest.approx(0.05, rel=1e-6)
    assert "lever_arm at upper" in table.binding[0]
    assert table.bias_m_s2[0] == 1e-4


def test_lever_arm_variable_rejects_search():
    with pytest.raises(InputError, match="^bound: expected paper or tight"):
        allocate_lever_arm(Designs(0.1, bound="search", **SPINNER), LeverArmDesign(0.01, 0.3))


@pytest.mark.parametrize("tolerance, field", [
    (Tolerance(1e-3, 1e-4, 1e-3), "bias.lower"),
    (Tolerance(1e-5, 1e-2, 1e-3, weight=-1.0), "bias.weight"),
    (Tolerance(1e-5, 1e-2, 1e-3, weight=0.0), "bias.weight"),
    (Tolerance(1e-5, 1e-2, 1e-3, fixed=1.0), "bias.fixed"),
    (Tolerance(0.0, 1e-2, 1e-3), "bias.lower"),
])
def test_bad_tolerances(tolerance, field):
    with pytest.raises(InputError) as err:
        allocate(Designs(0.1, **SPINNER), {"bias": tolerance})
    assert err.value.field == field


def test_bad_lever_arm_range():
    with pytest.raises(InputError) as err:
        allocate_lever_arm(Designs(0.1, **SPINNER), LeverArmDesign(0.3, 0.1))
    assert err.value.field == "lever_arm_range.lower"


@pytest.mark.parametrize("broken", ["nan", "over_budget"])
def test_a_solution_that_fails_its_own_check_is_never_optimal(monkeypatch, capsys, broken):
    """A row reported optimal has finite tolerances and cost and stays within its budget; a
    solver answer that does not is numerical_error (exit 4), whatever produced it."""
    from gfimu_design.cli import main
    from gfimu_design.derivation import allocation

    real = allocation.kkt_solve

    def faulty(*args):
        t, lam = real(*args)
        return (np.full_like(t, np.nan) if broken == "nan" else t * 10.0), lam

    monkeypatch.setattr(allocation, "kkt_solve", faulty)
    row = allocate(Designs(0.1, **SPINNER)).iloc[0]
    assert row.status == "numerical_error" and "failed its own check" in row.reason
    assert math.isnan(row.cost)
    assert main(["requirements", "--bound", "paper"]) == 4
    assert "numerical_error" in capsys.readouterr().err


@pytest.mark.parametrize("bound", ["paper", "tight", "search", "joint"])
def test_one_entry_point_allocates_a_point_in_every_grade(bound):
    """allocate_in_grade dispatches on the grade's properties: the certified grade gives a
    witness per solved point, the separate grades none; allocate is its table."""
    from gfimu_design.derivation.allocation import allocate_in_grade
    from gfimu_design.physics.grades import GRADES

    designs = Designs(0.1, 4 * math.pi, math.radians(1.0), 9.80665, 10 * math.pi, bound=bound)
    table, witnesses = allocate_in_grade(designs)
    assert list(table.bound) == [bound] and table.status[0] == "optimal"
    assert (witnesses[0] is not None) == GRADES[bound].certified
    assert table.path[0] == ("exchange" if GRADES[bound].certified else "closed_form")
