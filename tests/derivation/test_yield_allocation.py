"""The yield grade (gfimu_design.derivation.yield_allocation): its certified yield against an
independent Monte Carlo of units drawn from the stated model, each unit's worst state
searched on its own (tests/unit_climb.py), at two design points; what it saves against the
joint sheet; its witness; the statistics it stands on."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import binom

from gfimu_design.derivation.allocation import allocate_in_grade
from gfimu_design.derivation.joint_allocation import model_of
from gfimu_design.derivation.production import ProductionModel, scaled, standard_units
from gfimu_design.derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from gfimu_design.derivation.yield_allocation import (
    allowed_failures,
    certification_units,
    decoded,
    lower_bound,
)
from gfimu_design.derivation.yield_statistics import cpk
from gfimu_design.io.design_input import designs as design_points
from gfimu_design.physics.array import axis_frame, tilted_axes
from gfimu_design.physics.witness import illegal, orthogonal, replay
from tests.unit_climb import worst_errors

POINTS = {
    "built-in design": {"bound": "yield"},
    "nine, 50 rad/s², 50 mm": {"bound": "yield", "layout": "nine",
                               "angular_accel": "50 rad/s^2", "lever_arm": "50 mm",
                               "rate_error": "2 deg/s"},
}
MC_UNITS = 200


@pytest.fixture(scope="module", params=sorted(POINTS))
def allocated(request):
    designs = design_points(POINTS[request.param])
    table, witnesses = allocate_in_grade(designs)
    joint = None  # the goal is on the built-in design (the other's joint takes 7 s)
    if request.param == "built-in design":
        joint = allocate_in_grade(design_points({**POINTS[request.param],
                                                 "bound": "joint"}))[0].iloc[0]
    return request.param, designs, decoded(table.iloc[0].to_dict()), witnesses[0], joint


def _independent_units(sheet: dict, array, count: int, rng) -> dict:
    """``count`` units drawn as the stated model says, written out apart from the tool: every
    scalar error normal with σ = tolerance/3, and a unit with any error outside its box
    drawn again whole."""
    u, w = axis_frame(array.axes)
    n, kept = array.size, []
    while len(kept) < count:
        z = {name: rng.normal(scale=1 / 3, size=(n, width))
             for name, width in (("bias", 1), ("scale", 1), ("cross", 2), ("tilt", 2),
                                 ("dp", 3))}
        if all(np.all(np.linalg.norm(value, axis=-1) <= 1.0) for value in z.values()):
            kept.append(z)
    stack = {name: np.stack([unit[name] for unit in kept]) for name in kept[0]}
    tilt = sheet["misalignment"] * (stack["tilt"][..., :1] * u + stack["tilt"][..., 1:] * w)
    real = tilted_axes(np.broadcast_to(array.axes, tilt.shape), tilt)
    cross = sheet["cross_axis"] * (stack["cross"][..., :1] * u + stack["cross"][..., 1:] * w)
    return {"bias": sheet["bias"] * stack["bias"][..., 0],
            "scale": sheet["scale_factor"] * stack["scale"][..., 0],
            "dp": sheet["position"] * stack["dp"], "tilt": tilt,
            "cross": orthogonal(cross, real)}


@pytest.mark.slow
def test_the_certified_yield_holds_against_an_independent_monte_carlo(allocated):
    """MC_UNITS fresh units drawn apart from the tool, each one's worst state climbed to on
    its own: the units found beyond Δω* are no more than the tool's 95 % bound on the
    failing fraction allows (a binomial 99.9 % quantile: the check fails by chance once in a
    thousand seeds, and this seed is fixed), and their worst errors spread as the tool's
    certified units do (Kolmogorov–Smirnov distance below its 99.9 % critical value for
    these two sample sizes)."""
    name, designs, row, _, _ = allocated
    model = model_of(designs, 0)
    sheet = {tol: float(row[TOLERANCE_KEYS[tol]]) for tol in TOLERANCES}
    noise = sheet["noise_density"] * model.noise_gain_rthz
    rng = np.random.default_rng(2026)
    units = _independent_units(sheet, model.array, MC_UNITS, rng)
    found = worst_errors(model.array, model.envelope, model.omega_min, units, noise, rng,
                         draws=500, climbers=4, trials=16, rounds=30)
    rate_error = float(designs.rate_error[0])
    failing = int(np.sum(found > rate_error))
    assert failing <= binom.ppf(0.999, MC_UNITS, 1.0 - row["yield_lower_bound"]), name
    curve = row["yield_curve"]
    tool = np.interp(np.sort(found), curve["rate_error_rad_s"], curve["yield"])
    empirical = np.arange(1, MC_UNITS + 1) / MC_UNITS
    critical = 1.95 * math.sqrt(1 / MC_UNITS + 1 / row["units_drawn"])
    step = 1.0 / (len(curve["yield"]) - 1)  # the curve's grid, linearly read
    assert np.max(np.abs(tool - empirical)) <= critical + step, name


@pytest.mark.slow
def test_the_yield_sheet_clears_its_yield_and_costs_at_most_half_the_joint_sheet(allocated):
    """At P = 0.9973 the lower bound clears P; on the built-in design (the issue's goal)
    the sheet costs at most half the joint sheet's (0.34 measured; 0.36 on the nine-unit),
    every line looser than the joint sheet's."""
    name, _, row, _, joint = allocated
    assert row["status"] == "optimal", row["reason"]
    assert row["yield_lower_bound"] >= 0.9973
    assert row["yield_estimate"] >= row["yield_lower_bound"]
    if joint is None:
        return
    assert row["cost"] <= 0.5 * joint["cost"], name
    for tol in TOLERANCES:
        assert row[TOLERANCE_KEYS[tol]] > joint[TOLERANCE_KEYS[tol]], tol


@pytest.mark.slow
def test_the_worst_unit_replays_as_a_legal_witness(allocated):
    """The worst unit certified, at its worst state, is a witness of the joint grade's
    contract: legal for the yield sheet, and its replay gives the worst unit's rate error
    (the same exact readings in another order: 1e-9)."""
    _, _, row, witness, _ = allocated
    assert illegal(witness) == []
    assert replay(witness) == pytest.approx(row["worst_unit_rate_error_rad_s"], rel=1e-9)
    assert witness["rate_error_rad_s"] == pytest.approx(replay(witness), rel=1e-12)


@pytest.mark.slow
def test_the_contributions_rank_every_tolerance_and_sum_to_one(allocated):
    """Each tolerance's share of the failures: all six, ranked, summing to one (exactly, by
    construction of the shares)."""
    _, _, row, _, _ = allocated
    shares = [entry["share"] for entry in row["yield_contributors"]]
    assert sorted(entry["tolerance"] for entry in row["yield_contributors"]) == sorted(
        TOLERANCES)
    assert shares == sorted(shares, reverse=True)
    assert sum(shares) == pytest.approx(1.0, rel=1e-12)


def test_the_lower_bound_is_clopper_pearsons():
    """With no failure the one-sided bound is (1 − 0.95)^(1/n) in closed form (to 1e-10:
    scipy's inverse incomplete beta is good to about 1e-14), and it falls as failures rise."""
    for drawn in (10, 1108, 4385):
        assert lower_bound(drawn, drawn) == pytest.approx(0.05 ** (1 / drawn), rel=1e-10)
    bounds = [lower_bound(4385 - failing, 4385) for failing in range(6)]
    assert bounds == sorted(bounds, reverse=True)
    assert lower_bound(0, 10) == 0.0


def test_the_certification_sample_clears_p_with_the_failures_it_is_designed_for():
    """The units certified on are enough for the designed failures, two standard deviations
    up, to leave the lower bound above P; one failure more than allowed does not."""
    for fraction in (0.9, 0.99, 0.9973):
        drawn = certification_units(fraction)
        allowed = allowed_failures(drawn, fraction)
        assert lower_bound(drawn - allowed, drawn) >= fraction
        assert lower_bound(drawn - allowed - 1, drawn) < fraction
        expected = 0.2 * (1 - fraction) * drawn
        assert allowed >= expected + 2 * math.sqrt(expected)


@pytest.mark.parametrize("distribution", ["normal", "uniform"])
def test_production_draws_are_inside_the_box_and_spread_as_stated(distribution):
    """Every error drawn is inside its box (length ≤ its tolerance); a normal scalar's spread
    is σ = 1/3 truncated at 3σ (0.9866·σ), a uniform one's 1/√3 (each within 2 %: 10^5
    draws give about 0.3 %)."""
    draws = standard_units(ProductionModel(distribution=distribution), 20000, 5, 1)
    for value in draws.values():
        assert np.all(np.linalg.norm(value, axis=-1) <= 1.0)
    spread = float(np.std(draws["bias"]))
    expected = 0.98658 / 3 if distribution == "normal" else 1 / math.sqrt(3)
    assert spread == pytest.approx(expected, rel=0.02)


def test_a_sheet_twice_as_loose_draws_the_same_units_twice_as_large():
    """Common random numbers: the same seed gives the same units in proportion for every
    sheet (exactly, to rounding: 1e-12), but for the cross-axis vector's part along the
    nominal axis, which making it orthogonal to the real axis gives: second order, at most
    c·ε of the looser sheet."""
    designs = design_points({"bound": "yield"})
    array = model_of(designs, 0).array
    sheet = {"bias": 1e-3, "scale_factor": 1e-4, "cross_axis": 2e-4, "noise_density": 1e-4,
             "misalignment": 1e-4, "position": 1e-5}
    standard = standard_units(ProductionModel(), 50, array.size, 3)
    once = scaled(standard, array, sheet)
    twice = scaled(standard, array, {key: 2 * value for key, value in sheet.items()})
    for key in ("bias", "scale", "dp", "tilt"):
        np.testing.assert_allclose(twice[key], 2 * once[key], rtol=1e-12)
    np.testing.assert_allclose(twice["cross"], 2 * once["cross"], rtol=0.0,
                               atol=4 * sheet["cross_axis"] * sheet["misalignment"])


def test_cpk_is_the_distance_to_the_limit_in_three_sigmas():
    """Cpk of values 1, 2, 3 against an upper limit of 5: (5 − 2)/(3·1) = 1, exactly."""
    assert cpk(np.array([1.0, 2.0, 3.0]), 5.0) == pytest.approx(1.0, rel=1e-15)


@pytest.mark.parametrize("spec, coverage", [("3sigma", 0.9973002), ("95%", 0.95)])
def test_a_vector_tolerance_is_a_limit_of_its_length_at_the_stated_coverage(spec, coverage):
    """Issue 36, item 3: each component normal with σ = t/3 left only 98.9 % of tilts and
    97.1 % of position errors inside a '±3σ' line. Now σ is the Rayleigh (2-D) and Maxwell
    (3-D) quantile, so the unscreened law puts the stated share of lengths inside the line:
    10^6 draws each, to 5·binomial σ."""
    from gfimu_design.derivation.production import unit_sigma

    rng = np.random.default_rng(3)
    count = 1_000_000
    for width in (1, 2, 3):
        draws = rng.normal(scale=unit_sigma(width, coverage), size=(count, width))
        inside = float(np.mean(np.linalg.norm(draws, axis=-1) <= 1.0))
        assert inside == pytest.approx(coverage, abs=5 * math.sqrt(coverage * (1 - coverage)
                                                                    / count))
    assert unit_sigma(1, 0.9973002039367398) == pytest.approx(1 / 3, rel=1e-9)


def test_the_screened_fraction_is_what_an_unscreened_production_puts_outside():
    """``screened_fraction``: 1 − Π coverage^n for independent lines (a six-unit at ±3σ on
    every line: 7.8 %; at 95 % on the bias: 1 − 0.95^6·0.9973^24); 0 where every line is a
    guaranteed maximum; and, with lots sharing the bias, counted on drawn units — a lot
    correlation of 0.9 screens fewer units than independence (errors cluster), to 3·binomial
    σ of its 20 000 units."""
    from gfimu_design.derivation.production import parse_model

    c3 = math.erf(3 / math.sqrt(2))
    assert ProductionModel().screened_fraction(6) == pytest.approx(1 - c3**30, rel=1e-12)
    assert parse_model("normal, bias=95%").screened_fraction(6) == pytest.approx(
        1 - 0.95**6 * c3**24, rel=1e-12)
    assert ProductionModel(distribution="uniform").screened_fraction(6) == 0.0
    independent = parse_model("uniform, bias=95%").screened_fraction(6)
    shared = parse_model("uniform, bias=95%, bias correlation=0.9").screened_fraction(6)
    assert independent == pytest.approx(1 - 0.95**6, rel=1e-12)
    assert shared < independent - 3 * math.sqrt(independent * (1 - independent) / 20000)


def test_lots_share_errors_and_every_part_stays_inside_its_box():
    """A bias correlation of 0.5 within a unit: the parts of one unit are correlated about
    as stated (0.5 before screening; the screen trims it a little), every part is inside its
    box, and a spec-less model is independent (correlation about 0)."""
    from gfimu_design.derivation.production import parse_model

    draws = standard_units(parse_model("normal, bias correlation=0.5"), 20000, 4, 7)["bias"]
    assert np.all(np.abs(draws) <= 1.0)
    first, second = draws[:, 0, 0], draws[:, 1, 0]
    assert np.corrcoef(first, second)[0, 1] == pytest.approx(0.5, abs=0.05)
    alone = standard_units(ProductionModel(), 20000, 4, 7)["bias"]
    assert abs(np.corrcoef(alone[:, 0, 0], alone[:, 1, 0])[0, 1]) < 0.03


@pytest.mark.parametrize("text, bad", [
    ("normal, bias=2sigma", "bias=2sigma"), ("normal, height=max", "height=max"),
    ("normal, position=max, position correlation=0.5", "position correlation=0.5"),
    ("normal, bias correlation=1", "bias correlation=1.0"), ("gaussian", "gaussian"),
    ("normal, bias", "bias")])
def test_a_malformed_production_model_names_the_field(text, bad):
    from gfimu_design.derivation.production import parse_model
    from gfimu_design.errors import InputError

    with pytest.raises(InputError) as caught:
        parse_model(text)
    assert caught.value.field == "yield_model" and bad in str(caught.value)
