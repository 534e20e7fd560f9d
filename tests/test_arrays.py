"""Arbitrary arrays: the general least-squares path against the six-unit closed forms,
linearised gains against Monte Carlo and against an independent linear programme, and
degenerate arrays refused with what they cannot observe."""

import numpy as np
import pytest
from scipy.optimize import linprog

from gfimu_design import spec
from gfimu_design.allocation import allocate
from gfimu_design.array import AccelerometerArray, axes_from_angles, six_axis
from gfimu_design.cli import main
from gfimu_design.designs import Designs
from gfimu_design.envelope import MotionEnvelope
from gfimu_design.errors import InputError
from gfimu_design.estimator import (SQUARES, LeastSquaresEstimator, design_matrix,
                                    estimate_six)
from gfimu_design.layouts import LAYOUTS, check_array, describe, layout, load_array, rate_estimator
from gfimu_design.readings import Motion, readings

RNG = np.random.default_rng(99)
ENVELOPE = MotionEnvelope(9.81, 20.0, 50.0)


def random_array(rng, n=12, scale=0.1):
    return AccelerometerArray(rng.normal(size=(n, 3)) * scale,
                              axes_from_angles(rng.uniform(0.2, 2.9, n), rng.uniform(-3, 3, n)))


def test_general_estimator_equals_the_six_unit_closed_form():
    """On the six-unit of Fig. 2 the least-squares path gives (2) exactly, and its gains are
    the exact convention, 3/(4v)."""
    array = six_axis(0.07)
    motion = ENVELOPE.sample(RNG, 500)
    values = readings(array, motion, RNG.normal(size=(500, 6)) * 1e-3)
    x, omega = LeastSquaresEstimator.for_array(array).estimate(values)
    closed = estimate_six(values, 0.07)
    np.testing.assert_allclose(x[:, SQUARES], closed.omega_squared, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(x[:, :3], closed.specific_force, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(omega, closed.omega_abs, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(LeastSquaresEstimator.for_array(array).rate_error_gains(),
                               3 / (4 * 0.07), rtol=1e-12)


def test_six_layout_through_the_general_path_is_the_default_design():
    """Designs on the built-in six layout allocate exactly as the default ones."""
    default = allocate(spec.designs({}))
    named = allocate(spec.designs({"layout": "six"}))
    np.testing.assert_allclose(default.select_dtypes("number").to_numpy(),
                               named.select_dtypes("number").to_numpy(), rtol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_worst_case_gain_equals_an_independent_linear_programme(seed):
    """max δ(ω_j²) over |δA_i| ≤ 1, from the normal equations HᵀH δx = Hᵀ δA (no
    pseudo-inverse), equals ‖g_j‖₁ of the estimator's row."""
    rng = np.random.default_rng(seed)
    array = random_array(rng, n=int(rng.integers(12, 16)))
    h = design_matrix(array)
    estimator = LeastSquaresEstimator.for_array(array)
    assert estimator.observes_rate
    n = array.size
    for j in range(3):
        objective = np.zeros(12 + n)
        objective[6 + j] = -1.0  # maximise δx for ω_j²
        equality = np.hstack([h.T @ h, -h.T])
        result = linprog(objective, A_eq=equality, b_eq=np.zeros(12),
                         bounds=[(None, None)] * 12 + [(-1.0, 1.0)] * n, method="highs")
        assert result.status == 0
        assert -result.fun == pytest.approx(2 * estimator.rate_error_gains()[j], rel=1e-7)


@pytest.mark.parametrize("name", ["six", "nine", "tetrahedron", "random"])
def test_linearised_gains_match_monte_carlo(name):
    """Small reading errors at the worst signs give rate errors equal to the linearised gain
    (within 2 %); random errors within ±ΔA never exceed it (to second order)."""
    array = random_array(np.random.default_rng(3)) if name == "random" else layout(name, 0.1)
    estimator = LeastSquaresEstimator.for_array(array)
    gains = estimator.rate_error_gains()
    accel_error, count = 1e-7, 4000
    motion = Motion.rotation(RNG.uniform(2.0, 20.0, (count, 3)) * RNG.choice([-1, 1],
                                                                              (count, 3)))
    true = readings(array, motion)
    for j in range(3):
        worst = accel_error * np.sign(estimator.rows[6 + j])
        _, omega = estimator.estimate(true + worst)
        predicted = gains[j] * accel_error / np.abs(motion.omega[:, j])
        np.testing.assert_allclose(np.abs(omega[:, j]) - np.abs(motion.omega[:, j]),
                                   predicted, rtol=0.02)
        _, omega = estimator.estimate(true + RNG.uniform(-accel_error, accel_error,
                                                         true.shape))
        error = np.abs(np.abs(omega[:, j]) - np.abs(motion.omega[:, j]))
        assert np.all(error <= predicted * 1.001)


def test_signs_recovered_where_products_are_observed():
    """With all products observable (nine, tetrahedron) ω is recovered up to a global sign:
    the largest component positive."""
    for name in ("nine", "tetrahedron"):
        estimator = LeastSquaresEstimator.for_array(layout(name, 0.1))
        omega = RNG.uniform(-10, 10, (300, 3))
        _, estimate = estimator.estimate(readings(layout(name, 0.1), Motion.rotation(omega)))
        largest = np.argmax(np.abs(omega), axis=1)
        expected = omega * np.sign(omega[np.arange(300), largest])[:, None]
        np.testing.assert_allclose(estimate, expected, rtol=1e-6, atol=1e-6)


def test_observability_of_the_builtin_layouts():
    info = {name: describe(layout(name, 0.1), ENVELOPE)[0] for name in LAYOUTS}
    assert info["six"]["rank"] == 6 and info["six"]["observes_rate"]
    assert not info["six"]["observes_signs"]
    assert info["cube"]["observed"] == "wdot_x, wdot_y, wdot_z"  # Chen, Lee, DeBra: ω̇ only
    assert not info["cube"]["observes_rate"]
    assert info["nine"]["rank"] == 9 and info["nine"]["observes_signs"]
    assert info["tetrahedron"]["rank"] == 12 and info["tetrahedron"]["unobserved"] == "nothing"
    assert info["six"]["rate_error_coefficient"] == pytest.approx(0.75, rel=1e-12)


def test_any_array_allocates():
    """Requirements for any array: the nine-unit (same gain as the six) and the tetrahedron."""
    for name in ("nine", "tetrahedron"):
        table = allocate(spec.designs({"layout": name}))
        assert table.status[0] == "optimal" and table.convention[0] == "exact"
        assert table.total_error_m_s2[0] <= table.accel_error_budget_m_s2[0] * (1 + 1e-9)


@pytest.mark.parametrize("make, message", [
    (lambda: check_array(AccelerometerArray(np.eye(3) * 0.1, np.eye(3))),
     "at least 6 accelerometers"),
    (lambda: check_array(AccelerometerArray(np.vstack([six_axis(0.1).positions,
                                                       six_axis(0.1).positions[:1]]),
                                            np.vstack([six_axis(0.1).axes,
                                                       six_axis(0.1).axes[:1]]))),
     "accelerometers 1 and 7 coincide"),
    (lambda: rate_estimator(layout("cube", 0.1)), "not observable: W0x"),
    (lambda: AccelerometerArray(np.zeros((6, 3)), 1.5 * np.eye(3).repeat(2, axis=0)),
     "expected unit vectors"),
    (lambda: Designs(0.1, 1.0, 0.01, 9.81, 2.0, layout=layout("nine", 1.0)),
     "convention: expected exact for an array other than the six-unit"),
])
def test_degenerate_arrays(make, message):
    with pytest.raises(InputError, match=message):
        make()


def test_array_from_toml_and_csv(tmp_path):
    toml = tmp_path / "unit.toml"
    rows = ", ".join(f'["{x * 150:.6f} mm", "{y * 150:.6f} mm", "{z * 150:.6f} mm"]'
                     for x, y, z in layout("nine", 1.0).positions)
    axes = ", ".join(f"[{x:.12f}, {y:.12f}, {z:.12f}]" for x, y, z in layout("nine", 1.0).axes)
    toml.write_text(f"[array]\npositions = [{rows}]\naxes = [{axes}]\n", "utf-8")
    from_toml = load_array(toml)
    assert from_toml.size == 9 and from_toml.lever_arm == pytest.approx(0.15, rel=1e-9)
    csv = tmp_path / "unit.csv"
    lam, mu = six_axis(1.0).angles()
    csv.write_text("x_m,y_m,z_m,lambda_rad,mu_rad\n" + "".join(
        f"{p[0]},{p[1]},{p[2]},{a},{b}\n" for p, a, b in zip(six_axis(0.2).positions, lam, mu)),
        "utf-8")
    from_csv = load_array(csv)
    np.testing.assert_allclose(from_csv.axes, six_axis(1.0).axes, atol=1e-12)
    designs = spec.designs({"array": str(csv)})
    assert designs.lever_arm[0] == pytest.approx(0.2) and designs.convention == "paper"


@pytest.mark.parametrize("body, message", [
    ("[array]\npositions = [[0.1, 0, 0]]\naxes = [[1, 0, 0]]\n", "at least 6 accelerometers"),
    ('[array]\npositions = [["1 mg", 0, 0]]\naxes = [[1, 0, 0]]\n', "array.positions: expected"),
    ("[array]\npositions = [[0.1, 0, 0]]\n", "axes, or lambda and mu"),
])
def test_bad_array_files_exit_2(tmp_path, capsys, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body, "utf-8")
    assert main(["requirements", "--array", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and str(path) in err


def test_cube_refused_on_the_command_line(capsys):
    assert main(["requirements", "--layout", "cube"]) == 2
    err = capsys.readouterr().err
    assert "--layout: expected a geometry that observes ω_x², ω_y² and ω_z²" in err
    assert main(["array", "--layout", "cube", "--format", "json"]) == 0  # describing is fine
