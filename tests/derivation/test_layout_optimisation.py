"""The layout optimiser (derivation/layout_optimisation.py): every array it searches lies
in its housing, it recovers a proven optimum from perturbed starts, and its certified sheet's
witness replays."""

import json
from dataclasses import replace

import numpy as np
import pytest

from gfimu_design import design_points
from gfimu_design.derivation.design_points import Designs
from gfimu_design.derivation.layout_optimisation import (
    LEAST_GAIN_START,
    LayoutProblem,
    certify,
    criterion_value,
    least_gain_start,
    optimise_layout,
    search,
)
from gfimu_design.errors import InputError
from gfimu_design.physics.array import AccelerometerArray
from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.cramer_rao import least_rate_error_gain
from gfimu_design.physics.estimator import LeastSquaresEstimator
from gfimu_design.physics.housing import Housing
from gfimu_design.physics.witness import illegal, replay
from tests.physics.test_cramer_rao import icosahedron

DESIGN = Designs(0.05, 4 * np.pi, np.pi / 180, 9.80665, 10 * np.pi, bound="joint")
CUBE, SPHERE = Housing("cube", 0.06), Housing("sphere", 0.03)
BOX = Housing.box((0.06, 0.04, 0.03))


def inside(array: AccelerometerArray, housing: Housing) -> bool:
    """Whether every accelerometer is in the housing (to rounding)."""
    if housing.shape == "sphere":
        return bool(np.max(np.linalg.norm(array.positions, axis=1))
                    <= housing.size_m * (1 + 1e-12))
    half = {"cube": np.full(3, housing.size_m / 2), "box": np.array(housing.edges_m) / 2}
    return bool(np.all(np.abs(array.positions) <= half[housing.shape] * (1 + 1e-12)))


@pytest.mark.parametrize("housing", [CUBE, SPHERE, BOX], ids=str)
@pytest.mark.parametrize("mount, axes, count", [("single", "radial", 9),
                                                ("single", "free", 12), ("triad", "free", 12)])
def test_every_array_of_any_variables_is_inside_its_housing(housing, mount, axes, count):
    """Variables far outside L-BFGS-B's box too (a start is not clipped): 50 random ones."""
    problem = LayoutProblem(count, housing, DESIGN, "cost", mount, axes)
    rng = np.random.default_rng(3)
    for _ in range(50):
        x = rng.normal(scale=3.0, size=problem.sites * problem.per_site)
        assert inside(problem.array(x), housing)


@pytest.mark.parametrize("housing", [CUBE, BOX], ids=str)
@pytest.mark.parametrize("name, mount, axes", [("nine", "single", "radial"),
                                               ("tetrahedron", "triad", "free"),
                                               ("tetrahedron", "single", "free")])
def test_a_built_in_layout_is_its_own_variables(name, mount, axes, housing):
    """array(variables(a)) = a to 1e-12 (each literature start is the layout itself)."""
    problem = LayoutProblem(layout(name).size, housing, DESIGN, "cost", mount, axes)
    array = layout(name, housing.lever_arm(layout(name)))
    again = problem.array(problem.variables(array))
    np.testing.assert_allclose(again.positions, array.positions, atol=1e-12)
    np.testing.assert_allclose(again.axes, array.axes, atol=1e-12)


@pytest.mark.parametrize("fields, field", [
    ({"count": 5}, "accelerometers"), ({"count": 10, "mount": "triad"}, "accelerometers"),
    ({"count": 9, "axes": "free"}, "axes"), ({"criterion": "beauty"}, "criterion")])
def test_a_problem_it_cannot_search_is_refused_naming_its_field(fields, field):
    settings = {"count": 12, "mount": "single", "axes": "free", "criterion": "cost", **fields}
    with pytest.raises(InputError) as caught:
        LayoutProblem(settings["count"], CUBE, DESIGN, settings["criterion"],
                      settings["mount"], settings["axes"])
    assert caught.value.field == field


@pytest.mark.parametrize("housing", [CUBE, BOX], ids=str)
@pytest.mark.parametrize("count", [12, 24])
def test_the_vertex_pointing_start_attains_the_least_gain(housing, count):
    """least_gain_start: every component's gain is the proven least (to 1e-12), the array
    inside its housing and the problem's own variables; none for radial axes or a sphere."""
    problem = LayoutProblem(count, housing, DESIGN, "cost", "single", "free")
    array = least_gain_start(problem)[LEAST_GAIN_START]
    gains = LeastSquaresEstimator.for_array(array).rate_error_gains()
    np.testing.assert_allclose(gains, least_rate_error_gain(housing, False), rtol=1e-12)
    assert array.size == count and inside(array, housing)
    again = problem.array(problem.variables(array))
    np.testing.assert_allclose(again.axes, array.axes, atol=1e-12)
    assert least_gain_start(replace(problem, housing=SPHERE)) == {}
    assert least_gain_start(LayoutProblem(12, housing, DESIGN, "cost", "triad", "free")) == {}


@pytest.mark.slow
def test_the_vertex_pointing_twelve_certify_at_0_705_of_the_tetrahedron():
    """Issue 27, goal 4, twelve accelerometers in a 60 mm cube at the built-in design point:
    the certified (joint) sheet of the least-gain array costs 113.65 against the
    tetrahedron's 161.19, 0.705× (to 1 %, the exchange's stopping rule on each sheet)."""
    problem = LayoutProblem(12, CUBE, design_points({}), "cost", "single", "free")
    array = least_gain_start(problem)[LEAST_GAIN_START]
    sheet, witness = certify(problem, array)
    tetrahedron, _ = certify(problem, layout("tetrahedron", CUBE.lever_arm(layout(
        "tetrahedron"))))
    assert sheet.status == tetrahedron.status == "optimal"
    assert sheet.cost / tetrahedron.cost == pytest.approx(0.705, rel=0.01)
    assert illegal(witness) == []


@pytest.mark.slow
def test_recovers_the_icosahedron_from_perturbed_starts():
    """The proven optimum of the crb criterion (CRB_LOWER_BOUND: sqrt(15/(4N)) σ/(R|ω|) for
    12 accelerometers in a sphere of radius R, attained by radial ones at an icosahedron's
    vertices) from three starts moved by 0.1 in every coordinate: within 1 %, every
    accelerometer back on the sphere (to 1 %)."""
    problem = LayoutProblem(12, SPHERE, DESIGN, "crb", "single", "radial")
    rng = np.random.default_rng(11)
    starts = {}
    for i in range(3):
        moved = icosahedron() + 0.1 * rng.normal(size=(12, 3))
        moved *= 0.95 * SPHERE.size_m / np.linalg.norm(moved, axis=1, keepdims=True)
        starts[f"perturbed {i}"] = AccelerometerArray(moved, moved / np.linalg.norm(
            moved, axis=1, keepdims=True))
    optimum = np.sqrt(15 / 48)
    begun = [criterion_value(a, problem) for a in starts.values()]
    found = search(problem, starts=0, max_evaluations=1500, given=starts)
    assert min(begun) > 1.03 * optimum
    assert found.value == pytest.approx(optimum, rel=0.01)
    np.testing.assert_allclose(np.linalg.norm(found.array.positions, axis=1), SPHERE.size_m,
                               rtol=0.01)


@pytest.mark.slow
def test_the_optimised_sheet_is_certified_and_its_witness_replays():
    """Nine radial accelerometers in a 60 mm cube (one random start, few evaluations): the
    joint sheet of the optimised array is solved, no dearer than the nine's (it starts
    there), its witness legal and replaying its rate error to 1e-9; positions_m and axes
    are the array's."""
    problem = LayoutProblem(9, CUBE, DESIGN, "cost", "single", "radial")
    table, array, witness = optimise_layout(problem, starts=1, seed=0, max_evaluations=200)
    first = table.iloc[0]
    assert first.layout == "optimised" and first.status == "optimal"
    assert table.layout.tolist() == ["optimised", "nine"]
    assert first.cost <= table.cost.iloc[1] * (1 + 1e-6)
    assert inside(array, CUBE)
    assert illegal(witness) == []
    assert replay(witness) == pytest.approx(witness["rate_error_rad_s"], rel=1e-9)
    np.testing.assert_allclose(json.loads(first.positions_m), array.positions)
    np.testing.assert_allclose(json.loads(first["axes"]), array.axes)
    nine = table.iloc[1]  # 0.75/h, against (1/2 + 1/√2)/(2h) for any radial array: 0.80×
    assert nine.rate_error_gain_per_m == pytest.approx(25.0, rel=1e-12)
    assert nine.rate_error_gain_least_per_m == pytest.approx((0.5 + 0.5**0.5) / 0.06, rel=1e-12)
    assert np.all(table.rate_error_gain_per_m >= table.rate_error_gain_least_per_m)
