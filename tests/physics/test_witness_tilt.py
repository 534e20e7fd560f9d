"""The witness of a worst state (gfimu_design.physics.witness): its imperfect array is a
legal unit — every axis tilted by exactly ε, across its nominal direction — even at states
where the geometry leaves the tilt's direction to rounding."""

from __future__ import annotations

import numpy as np

from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.witness import make_witness
from tests.physics.test_joint_worst_case import BANDWIDTH_HZ, SIGMAS, TOLERANCES


def test_a_witness_tilts_across_the_axis_where_the_force_lies_along_it():
    """The nine-unit array at a state of the symmetry ω_x = −ω_z, where accelerometer 8's
    force lies along its axis (a⊥ is rounding, 1.6e-16 m/s², its direction along e): the
    witness still tilts every axis by exactly ε across it (found by hypothesis: the
    rounding's direction made a tilt along e and an axis of length 0.99992)."""
    array = layout("nine", 0.1171875)
    state = (np.zeros(3), np.array([1.57851171, 2.53125, -1.57851171]), np.zeros(3))
    tolerances = {key: value for key, value in TOLERANCES.items()}
    witness = make_witness(array, tolerances, tolerances["noise_density"]
                           * np.sqrt(BANDWIDTH_HZ), SIGMAS, state, 1)
    axes = np.asarray(witness["axes"])
    # a rotation of unit vectors, exact to rounding (1e-16) on any CPU: 1e-12 leaves room
    np.testing.assert_allclose(np.linalg.norm(axes, axis=-1), 1.0, rtol=1e-12)
    # an angle of 8e-5 rad from rounded components: about 1e-12 relative, checked to 1e-9
    angles = np.arctan2(np.linalg.norm(np.cross(array.axes, axes), axis=-1),
                        np.sum(array.axes * axes, -1))
    np.testing.assert_allclose(angles, TOLERANCES["misalignment"], rtol=1e-9)
