"""The built-in accelerometer layouts: the paper's six-unit and others from the literature.

Built-in layouts at lever arm v (every accelerometer at most v from O):

``six``
    The paper's six-unit of Fig. 2: e = ±X, ±Y, ±Z, p_i = v·e_i (radial).
``cube``
    Chen, Lee and DeBra (1994): six accelerometers at the face centres of a cube, sensing
    along face diagonals (orthogonal to their radius). It observes ω̇ but none of the
    squares ω_j²: the rate needs integration, so it is refused where a rate is asked.
``nine``
    Constructed here: Fig. 2's six plus three radial accelerometers on the diagonals
    (X+Y)/√2, (X+Z)/√2, (Y+Z)/√2. All nine are radial, so ω̇ never enters their readings,
    and they determine W0 and all six products ω_jω_k: ω (up to a global sign) without
    integration.
``tetrahedron``
    Four triads at the vertices of a regular tetrahedron: twelve accelerometers that observe
    all twelve unknowns of (1). The four triads are mounted alike, with their axes along
    (1, −1, 1)/√3, (2, 1, −1)/√6 and (0, 1, 1)/√2: of every common orientation of the triads
    this one gives the smallest rate-error coefficient, k = 1.0347 (equal for ω_x, ω_y, ω_z),
    where triads along X, Y, Z give 3√3/4 = 1.299. It was found by minimising k over all
    rotations (Nelder–Mead from 40 random starts, all reaching it); the test
    ``test_tetrahedron_orientation_minimises_k`` checks that no nearby rotation lowers it.
    Orienting each triad differently (twelve angles) reaches k ≈ 1.005 in a local search;
    that is not used, since identical mounts are what a unit is built with.

Each layout's k (the largest first-order gain of its estimator, times v): six 3/4, nine 3/4
(no radial direction of its three extra accelerometers lowers it), tetrahedron 1.0347; the
cube observes no rate.

Arrays from files: :mod:`gfimu_design.io.array_files`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .array import AccelerometerArray, six_axis
from .checks import positive


def cube(lever_arm: float) -> AccelerometerArray:
    """Chen, Lee and DeBra (1994): face centres of a cube, axes along face diagonals."""
    v, s = positive(lever_arm, "lever_arm"), np.sqrt(0.5)
    positions = v * np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1],
                              [0, 0, -1]], dtype=float)
    axes = np.array([[0, s, s], [0, s, -s], [s, 0, s], [-s, 0, s], [s, s, 0], [s, -s, 0]])
    return AccelerometerArray(positions, axes)


def nine(lever_arm: float) -> AccelerometerArray:
    """Fig. 2's six plus three radial accelerometers on the diagonals X+Y, X+Z, Y+Z."""
    v, s = positive(lever_arm, "lever_arm"), np.sqrt(0.5)
    axes = np.vstack([six_axis(1.0).axes, [[s, s, 0], [s, 0, s], [0, s, s]]])
    return AccelerometerArray(v * axes, axes)


TETRAHEDRON_TRIAD = np.array([[1, -1, 1] / np.sqrt(3.0), [2, 1, -1] / np.sqrt(6.0),
                              [0, 1, 1] / np.sqrt(2.0)])
"""The axes of each triad of the tetrahedron (rows; orthonormal): the orientation of least k."""


def tetrahedron(lever_arm: float) -> AccelerometerArray:
    """Four triads at the vertices of a regular tetrahedron of circumradius v, each along
    :data:`TETRAHEDRON_TRIAD` (module docstring)."""
    v = positive(lever_arm, "lever_arm")
    vertices = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3.0)
    return AccelerometerArray(v * np.repeat(vertices, 3, axis=0),
                              np.tile(TETRAHEDRON_TRIAD, (4, 1)))


LAYOUTS = {"six": six_axis, "cube": cube, "nine": nine, "tetrahedron": tetrahedron}


def layout(name: str, lever_arm: float = 1.0) -> AccelerometerArray:
    """A built-in layout by name, at lever arm ``lever_arm`` (m)."""
    if name not in LAYOUTS:
        raise InputError("layout", f"one of {', '.join(LAYOUTS)}", name)
    return LAYOUTS[name](lever_arm)
