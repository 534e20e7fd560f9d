"""A real unit's own worst case (gfimu_design.physics.unit_worst_case) against an independent
search of each unit's states (tests/unit_climb.py), and replayed as a witness."""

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
from gfimu_design.physics.witness import illegal, unit_witness
from tests.unit_climb import worst_errors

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


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_no_state_found_independently_exceeds_a_units_certified_bound(case):
    """The certified upper bound of each unit holds every state an independent search finds
    (a rigorous bound in exact arithmetic: 1e-9 relative leaves room for rounding, which is
    about 1e-13 of rate errors of 1e-3 of ω), and that search, a local one, comes within 1 %
    of the state the certified search attains (that state itself replays exactly: below).
    The independent search draws 8 000 states and climbs from the 12 best: with the units a
    vector tolerance's coverage now draws (issue 36), 2 000 and 6 reached only 0.987 of the
    nine-unit's attained state on two units, 8 000 and 12 at least 0.993."""
    array, envelope, omega_min = CASES[case]
    errors = _units(array, 7)
    forms = unit_forms(array, errors, envelope, SHEET["noise_density"] * NOISE_GAIN)
    worst = unit_worst_errors(forms, omega_min, envelope.omega_max, 0.01)
    found = worst_errors(array, envelope, omega_min, errors,
                         SHEET["noise_density"] * NOISE_GAIN, np.random.default_rng(11),
                         draws=8000, climbers=12)
    assert np.all(found <= worst.upper * (1.0 + 1e-9)), (found, worst.upper)
    assert np.all(found >= 0.99 * worst.value), (found, worst.value)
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
