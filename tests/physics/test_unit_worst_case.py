"""A real unit's own worst case (gfimu_design.physics.unit_worst_case) against an independent
search: motion states drawn and then climbed from by shrinking random steps over every part
of the state (W0, ω, ω̇, and the noise at either sign), each through the exact readings (1)
of the unit and the nominal estimator (gfimu_design.physics.witness.imperfect_readings),
none through the quadratic forms the certified search works on."""

from __future__ import annotations

import numpy as np
import pytest

from gfimu_design.derivation.production import ProductionModel, scaled, standard_units
from gfimu_design.physics.array import AccelerometerArray
from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.estimator import SQUARES, LeastSquaresEstimator
from gfimu_design.physics.readings import Motion
from gfimu_design.physics.unit_worst_case import unit_forms, unit_worst_errors, worst_state
from gfimu_design.physics.witness import illegal, imperfect_readings, unit_witness

SHEET = {"bias": 4e-3, "scale_factor": 2e-4, "cross_axis": 4e-4, "noise_density": 1.5e-4,
         "misalignment": 2e-4, "position": 1.5e-5}
"""A sheet near the yield sheet of the built-in design (m/s², 1, 1, m/s²/√Hz, rad, m)."""
NOISE_GAIN = 30.0  # k·√B: 3·√(100 Hz)
CASES = {
    "six, 1 g, no ω̇": (layout("six", 0.1), MotionEnvelope(9.80665, 31.4, 0.0), 12.566),
    "nine, 4 g, ω̇ 50 rad/s²": (layout("nine", 0.05), MotionEnvelope(39.2, 50.0, 50.0), 6.3),
}
UNITS = 6


def _units(array: AccelerometerArray, seed: int, count: int = UNITS) -> dict:
    standard = standard_units(ProductionModel(), count, array.size, seed)
    return scaled(standard, array, SHEET)


def _sphere(angles):
    theta, phi = angles
    return np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])


def _states(x, j, omega_min, envelope):
    """Motion states from any parameters x (N, 7): a smooth map onto the envelope's rates
    with |ω_j| ≥ ω* and |ω| ≤ Ω (a search over x never leaves it), W0 and ω̇ on their
    spheres (where a reading's change, linear in them, is largest)."""
    w = omega_min + (envelope.omega_max - omega_min) * np.sin(x[:, 0]) ** 2
    radius = np.sqrt(np.maximum(envelope.omega_max**2 - w * w, 0.0)) * np.sin(x[:, 1]) ** 2
    omega = np.zeros((len(x), 3))
    omega[:, j] = w
    omega[:, (j + 1) % 3] = radius * np.cos(x[:, 2])
    omega[:, (j + 2) % 3] = radius * np.sin(x[:, 2])
    return Motion(envelope.specific_force * _sphere(x[:, 3:5]), omega,
                  envelope.angular_accel * _sphere(x[:, 5:7]))


def _sphere(angles):
    theta, phi = angles[:, 0], angles[:, 1]
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                     np.cos(theta)], -1)


def _independent_worst(array, envelope, omega_min, errors, unit, rng) -> float:
    """The largest rate error of one unit found by drawing states and climbing from the best
    of them with shrinking random steps (a lower bound on its true worst case: every state
    it tries is legal), the noise at k·σ signed along or against each estimator gain."""
    rows = LeastSquaresEstimator.for_array(array).rows[SQUARES]
    noise_k_sigma = SHEET["noise_density"] * NOISE_GAIN

    def rate_errors(x, j, direction):
        motion = _states(x, j, omega_min, envelope)
        one = {key: np.repeat(value[unit:unit + 1], len(x), 0) for key, value in errors.items()}
        one["noise"] = np.repeat(direction * noise_k_sigma * np.where(
            rows[j] >= 0, 1.0, -1.0)[None], len(x), 0)
        _, true, sensor = imperfect_readings(array, motion, one)
        squares = np.sum((true + sensor) * rows[j], -1)
        return np.abs(np.sqrt(np.maximum(squares, 0.0)) - motion.omega[:, j])

    best = 0.0
    for j in range(3):
        for direction in (-1.0, 1.0):
            x = rng.uniform(0.0, 2.0 * np.pi, (4000, 7))
            values = rate_errors(x, j, direction)
            top = np.argsort(values)[-8:]
            x, values = x[top], values[top]
            for step in np.geomspace(0.3, 1e-6, 60):
                trial = np.repeat(x, 32, 0) + step * rng.normal(size=(len(x) * 32, 7))
                found = rate_errors(trial, j, direction).reshape(len(x), 32)
                pick = np.argmax(found, 1)
                better = found[np.arange(len(x)), pick] > values
                x[better] = trial.reshape(len(x), 32, 7)[np.arange(len(x)), pick][better]
                values = np.maximum(values, found[np.arange(len(x)), pick])
            best = max(best, float(values.max()))
    return best


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_no_state_found_independently_exceeds_a_units_certified_bound(case):
    """The certified upper bound of each unit holds every state an independent search finds
    (a rigorous bound in exact arithmetic: 1e-9 relative leaves room for rounding, which is
    about 1e-13 of rate errors of 1e-3 of ω), and that search, a local one, comes within 1 %
    of the state the certified search attains (that state itself replays exactly: below)."""
    array, envelope, omega_min = CASES[case]
    errors = _units(array, 7)
    forms = unit_forms(array, errors, envelope, SHEET["noise_density"] * NOISE_GAIN)
    worst = unit_worst_errors(forms, omega_min, envelope.omega_max, 0.01)
    rng = np.random.default_rng(11)
    for unit in range(UNITS):
        found = _independent_worst(array, envelope, omega_min, errors, unit, rng)
        assert found <= worst.upper[unit] * (1.0 + 1e-9), (unit, found, worst.upper[unit])
        assert found >= 0.99 * worst.value[unit], (unit, found, worst.value[unit])
    assert np.all(worst.upper <= worst.value * (1.0 + 1e-3) + 1e-15)  # its RTOL


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_units_worst_state_replays_as_a_legal_witness(case):
    """The state the search reports, with the unit's own errors and its noise at k·σ, gives
    exactly the rate error reported (through the exact readings: the same numbers in another
    order, 1e-9 relative), and the unit is legal for the sheet it was drawn under."""
    array, envelope, omega_min = CASES[case]
    errors = _units(array, 3)
    noise_k_sigma = SHEET["noise_density"] * NOISE_GAIN
    forms = unit_forms(array, errors, envelope, noise_k_sigma)
    worst = unit_worst_errors(forms, omega_min, envelope.omega_max, 0.01)
    box = dict(zip(("bias_m_s2", "scale_factor", "cross_axis", "noise_k_sigma_m_s2",
                    "misalignment_tol_rad", "position_tol_m"),
                   (SHEET["bias"], SHEET["scale_factor"], SHEET["cross_axis"], noise_k_sigma,
                    SHEET["misalignment"], SHEET["position"])))
    for unit in range(UNITS):
        state, signs = worst_state(forms, worst, unit, envelope)
        one = {key: value[unit:unit + 1] for key, value in errors.items()}
        witness = unit_witness(array, {**one, "noise": noise_k_sigma * signs[None]},
                               Motion(*(x[None] for x in state)), int(worst.component[unit]),
                               box)
        assert witness["rate_error_rad_s"] == pytest.approx(worst.value[unit], rel=1e-9)
        assert illegal(witness) == []
        assert abs(witness["omega_rad_s"][witness["component"]]) >= omega_min * (1 - 1e-12)


def test_a_unit_without_errors_has_no_rate_error_but_its_noise():
    """A perfect unit (every static error zero) moves ω_j² only by its noise, k·σ·‖g_j‖₁,
    the same at every state: its worst case is that change at ω* (to 1e-9: the search
    evaluates each box at its least rate, which is ω* for the first)."""
    array, envelope, omega_min = CASES["six, 1 g, no ω̇"]
    zero = {key: np.zeros_like(value) for key, value in _units(array, 1, 2).items()}
    noise_k_sigma = 0.01
    forms = unit_forms(array, zero, envelope, noise_k_sigma)
    worst = unit_worst_errors(forms, omega_min, envelope.omega_max, 0.01)
    change = noise_k_sigma * np.max(np.sum(np.abs(
        LeastSquaresEstimator.for_array(array).rows[SQUARES]), -1))
    expected = omega_min - np.sqrt(omega_min**2 - change)  # lowering at ω* is the worse end
    np.testing.assert_allclose(worst.value, expected, rtol=1e-9)
