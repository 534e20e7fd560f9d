"""Proof by simulation: allocated designs through the exact readings of imperfect units."""

import json
import re

import numpy as np
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.tolerances import DEFAULT_TOLERANCES, Tolerance
from gfimu_design.errors import InputError
from gfimu_design.io import design_input
from gfimu_design.physics.array import AccelerometerArray
from gfimu_design.simulation import statistics, verification
from gfimu_design.simulation.imperfect_units import Allocated, _random_errors, chunks, simulate
from gfimu_design.simulation.verification import verify_point

SMALL = dict(units=60, states=200, adversarial=6000)


@pytest.mark.parametrize("layout", ["six", "nine", "tetrahedron"])
@pytest.mark.slow
def test_guaranteed_allocation_passes_its_own_verification(layout):
    """A design allocated with a guaranteed bound (paper, tight) passes: no sample, random or
    adversarial, has a rate error above Δω*."""
    designs = design_input.designs({"layout": layout, "convention": "paper" if layout == "six"
                            else "exact"})
    table = verify_point(designs, bounds=("paper", "tight"), **SMALL)
    assert set(table.status) == {"optimal"}
    assert (table.fraction_above == 0).all() and (table.max_rate_error_rad_s <
                                                  table.rate_error_rad_s).all()
    assert table.verdict.str.startswith("met with").all()
    assert (table.components > 0).all()
    # the looser grade leaves the larger margin
    margins = table[table.draws == "all"].set_index("bound").margin
    assert margins["paper"] > margins["tight"] > 1.0


def test_adversarial_draws_attain_the_exact_first_order_prediction():
    """With the bias the only error, the worst adversarial sample equals the exact
    first-order prediction gain·ΔA/ω* (to 1 %), and random draws stay below it."""
    tiny = {name: Tolerance(tol.lower * 1e-3, tol.upper, tol.reference, fixed=tol.lower * 1e-3)
            for name, tol in DEFAULT_TOLERANCES.items() if name != "bias"}
    designs = design_input.designs({"convention": "exact", "bound": "tight"})
    table = verify_point(designs, tiny, bounds=("tight",), **SMALL).set_index("draws")
    assert table.loc["adversarial", "worst_to_prediction"] == pytest.approx(1.0, rel=0.01)
    assert table.loc["random", "worst_to_prediction"] < 1.0


def test_statistical_budget_is_judged_by_its_violation_rate():
    designs = design_input.designs({"combination": "rss"})
    table = verify_point(designs, bounds=("tight",), **SMALL).set_index("draws")
    promised = statistics.promised_fraction(designs)
    assert promised == pytest.approx(0.0026998, rel=1e-4)  # two-sided 3σ
    assert table.loc["random", "verdict"].startswith(("met:", "exceeded:"))
    assert f"{promised:.3%} promised" in table.loc["random", "verdict"]


def test_infeasible_grade_is_a_row():
    table = verify_point(design_input.designs({"lever_arm": "5 mm"}), bounds=("paper",), **SMALL)
    assert list(table.status) == ["infeasible"] and "best achievable" in table.verdict[0]


def test_seeded_and_reproducible():
    designs = design_input.designs({})
    row = allocate(designs).iloc[0]
    allocated = Allocated.from_row(designs, row)
    first = simulate(allocated, 20, 50, 500, seed=5)
    again = simulate(allocated, 20, 50, 500, seed=5)
    other = simulate(allocated, 20, 50, 500, seed=6)
    np.testing.assert_array_equal(first["random"][0], again["random"][0])
    assert not np.array_equal(first["random"][0], other["random"][0])


def test_streaming_statistics_equal_those_of_all_samples():
    """verify keeps only the largest errors, yet its 99.9th percentile, maximum and counts
    are those of every sample (numpy on the whole arrays)."""
    designs = design_input.designs({"bound": "paper"})
    row = allocate(designs).iloc[0]
    allocated = Allocated.from_row(designs, row)
    sizes = dict(units=40, states=300, adversarial=3000)
    table = verify_point(designs, bounds=("paper",), seed=3, **sizes).set_index("draws")
    found = simulate(allocated, **sizes, seed=3)
    for draws, (errors, omega) in found.items():
        counted = np.abs(errors[np.abs(omega) >= designs.omega_min[0] * (1 - 1e-12)])
        assert table.loc[draws, "components"] == counted.size
        assert table.loc[draws, "max_rate_error_rad_s"] == counted.max()
        assert table.loc[draws, "p999_rate_error_rad_s"] == pytest.approx(
            np.percentile(counted, 99.9), rel=1e-12)


def test_verify_command(capsys):
    status = main(["verify", "--units", "20", "--states", "50", "--adversarial", "500",
                   "--bounds", "paper,tight", "--format", "json"])
    data = json.loads(capsys.readouterr().out)
    assert status == 0 and len(data["rows"]) == 8
    assert [row["draws"] for row in data["rows"]] == ["random", "adversarial", "witness",
                                                      "all"] * 2
    assert all(row["verdict"].startswith("met with") for row in data["rows"])


def test_every_worst_case_sheet_gets_the_witness_of_the_certified_search(capsys):
    """Item 5: each worst-case grade's sheet is checked at the worst state the joint worst
    case's global search finds (every rate magnitude, W0 and ω̇ direction), replayed as a
    legal unit: it is at least every sampled adversarial error, and it is what "all"
    reports; a root-sum-square sheet (statistical, not a bound) has no witness row."""
    status = main(["verify", "--units", "20", "--states", "50", "--adversarial", "2000",
                   "--bounds", "paper,tight", "--format", "json"])
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert status == 0
    for bound in ("paper", "tight"):
        by_draws = {row["draws"]: row for row in rows if row["bound"] == bound}
        witness = by_draws["witness"]["max_rate_error_rad_s"]
        assert witness >= by_draws["adversarial"]["max_rate_error_rad_s"]
        assert by_draws["all"]["max_rate_error_rad_s"] == witness
    status = main(["verify", "--units", "20", "--states", "50", "--adversarial", "500",
                   "--bounds", "tight", "--combination", "rss", "--format", "json"])
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [row["draws"] for row in rows] == ["random", "adversarial", "all"]


def test_verify_command_exit_5_when_a_sample_exceeds(capsys, monkeypatch):
    """A worst-case verdict of 'exceeded' ends in exit status 5 (the simulation is replaced
    by one whose errors are ten times Δω*)."""
    def too_large(chunk):
        return np.full((10, 3), 10 * chunk.allocated.designs.rate_error[0]), np.full((10, 3),
                                                                                     20.0)
    monkeypatch.setattr(verification, "run_chunk", too_large)
    assert main(["verify", "--bounds", "paper"]) == 5
    captured = capsys.readouterr()
    assert "exceeded" in captured.out and "verification: samples above" in captured.err


@pytest.mark.parametrize("argv, message", [
    (["--bounds", "paper,wobbly"], "--bounds: expected a comma-separated list"),
    (["--units", "0"], "--units: expected a whole number >= 1"),
    (["--lever-arm-range", "5mm:200mm"], "--lever-arm-range: expected a fixed lever arm"),
])
def test_verify_bad_input(capsys, argv, message):
    assert main(["verify", *argv]) == 2
    assert message in capsys.readouterr().err


def test_error_free_units_give_error_free_rates():
    """With every tolerance zero the simulated real unit is the nominal one, and the estimator
    recovers the rate exactly: the simulation adds nothing of its own."""
    designs = design_input.designs({"layout": "tetrahedron"})
    array = AccelerometerArray(designs.layout.positions * 0.1, designs.layout.axes)
    allocated = Allocated(array, {name: 0.0 for name in DEFAULT_TOLERANCES}, designs)
    found = simulate(allocated, 10, 100, 300)
    for errors, _ in found.values():
        assert np.abs(errors).max() < 1e-9


def test_motion_states_are_chunked_like_units():
    """Many states per unit run in blocks: no task pairs more than ``chunk`` samples, every
    unit meets every state, and a unit keeps its errors from block to block."""
    designs = design_input.designs({})
    allocated = Allocated.from_row(designs, allocate(designs).iloc[0])
    tasks = chunks(allocated, units=3, states=200, adversarial=0, chunk=64)
    random = [task for task in tasks if task.draws == "random"]
    assert max(task.count * task.states.count for task in random) <= 64
    assert sum(task.count * task.states.count for task in random) == 3 * 200
    assert len({task.states.index for task in random}) == 4  # 200 states in blocks of 64
    first, second = [task for task in random if task.seed is random[0].seed][:2]
    assert first.states.index == 0 and second.states.index == 1
    errors = _random_errors(np.random.default_rng(first.seed), allocated, 1, False)
    again = _random_errors(np.random.default_rng(second.seed), allocated, 1, False)
    for key in errors:
        np.testing.assert_array_equal(errors[key], again[key])
    blocked = simulate(allocated, units=2, states=200, adversarial=0, chunk=64)["random"][0]
    assert blocked.shape == (400, 3) and np.all(np.isfinite(blocked))


@pytest.mark.parametrize("kwargs, message", [
    ({"units": 0}, "units: expected a whole number >= 1"),
    ({"seed": -1}, "seed: expected a whole number >= 0"),
    ({"units": 10**6, "states": 10**4}, "units: expected units × states + adversarial at most"),
])
def test_sampling_out_of_range_is_refused_before_work(kwargs, message):
    with pytest.raises(InputError, match=re.escape(message)):
        verify_point(design_input.designs({}), **{**SMALL, **kwargs})


@pytest.mark.parametrize("layout", ["six", "tetrahedron"])
def test_per_unit_geometry_equals_the_per_sample_reading_model(layout):
    """The random draw's fast path (each unit's geometry once, one small product per state)
    gives the readings (1) of the real units state by state: ω̂_j² to 1e-12 of ω max²
    (round-off; ω̂ itself differs by more only where ω̂_j² is near 0)."""
    from gfimu_design.physics.estimator import LeastSquaresEstimator
    from gfimu_design.physics.readings import Motion
    from gfimu_design.simulation.imperfect_units import (
        _envelope_of,
        _rate_errors,
        _sample_motion,
        _unit_squares,
    )

    convention = "paper" if layout == "six" else "exact"
    designs = design_input.designs({"layout": layout, "convention": convention})
    allocated = Allocated.from_row(designs, allocate(designs).iloc[0])
    rng = np.random.default_rng(5)
    units, count = 7, 300
    errors = _random_errors(rng, allocated, units, False)
    states = _sample_motion(rng, _envelope_of(designs), count, float(designs.omega_min[0]))
    noise = rng.normal(size=(units, count, allocated.array.size)) * 1e-4
    estimator = LeastSquaresEstimator.for_array(allocated.array)
    fast = np.sqrt(np.maximum(_unit_squares(allocated, estimator, errors, states, noise), 0))
    repeated = {key: np.repeat(value, count, axis=0) for key, value in errors.items()}
    repeated["noise"] = noise.reshape(-1, allocated.array.size)
    motion = Motion(*(np.tile(getattr(states, f), (units, 1))
                      for f in ("specific_force", "omega", "angular_accel")))
    slow = _rate_errors(allocated, estimator, motion, repeated) + np.abs(motion.omega)
    scale = float(designs.omega_max[0]) ** 2
    np.testing.assert_allclose(fast.reshape(-1, 3) ** 2, slow ** 2, rtol=1e-12,
                               atol=1e-12 * scale)


def test_adversarial_draws_search_every_rate_magnitude():
    """Issue 11, item 5: half the adversarial draws hold the component at ±ω* (where (3) is
    largest), the other half spread it over every rate up to the envelope's largest; every
    draw stays on the envelope's boundary |ω| = ω max."""
    designs = design_input.designs({})
    allocated = Allocated.from_row(designs, allocate(designs).iloc[0])
    _, omega = simulate(allocated, 1, 1, 3000, seed=3, chunk=3000)["adversarial"]
    omega_min, omega_max = float(designs.omega_min[0]), float(designs.omega_max[0])
    assert np.linalg.norm(omega, axis=1) == pytest.approx(omega_max, rel=1e-12)
    drawn = np.abs(omega[:, 0])  # one chunk: every draw is of component 0
    at_omega_min = np.isclose(drawn, omega_min, rtol=1e-12)
    assert at_omega_min.mean() == pytest.approx(0.5, abs=1e-3)
    spread = np.sort(drawn[~at_omega_min])
    assert spread[0] >= omega_min and spread[-1] > 0.99 * omega_max
    assert np.median(spread) == pytest.approx(np.sqrt(omega_min * omega_max), rel=0.1)
