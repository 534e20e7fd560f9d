"""Layouts in a housing (issue 12, item 4; the box, issue 27): each at the largest lever arm
at which every sensing point is inside a cube (edge), a box (edges) or a sphere (radius)
centred on O."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gfimu_design.errors import InputError
from gfimu_design.io.fields import housing
from gfimu_design.physics.builtin_layouts import LAYOUTS, layout
from gfimu_design.physics.housing import Housing


@pytest.mark.parametrize("name, expected_mm", [("six", 30.0), ("cube", 30.0), ("nine", 30.0),
                                               ("tetrahedron", 30.0 * math.sqrt(3.0))])
def test_largest_lever_arm_in_a_60_mm_cube(name, expected_mm):
    box = Housing("cube", 0.06)
    v = box.lever_arm(layout(name))
    assert v * 1e3 == pytest.approx(expected_mm, rel=1e-12)
    reach = np.max(np.abs(layout(name, v).positions))
    assert reach == pytest.approx(0.03, rel=1e-12)  # touches a face: no larger v fits
    assert box.lever_arm(layout(name, 0.5)) == pytest.approx(v, rel=1e-12)  # any size given


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_a_sphere_takes_its_radius(name):
    v = Housing("sphere", 0.03).lever_arm(layout(name))
    assert v == pytest.approx(0.03, rel=1e-12)
    assert np.max(np.linalg.norm(layout(name, v).positions, axis=1)) <= 0.03 * (1 + 1e-12)


@pytest.mark.parametrize("name, expected_mm", [("six", 15.0), ("nine", 15.0),
                                               ("tetrahedron", 15.0 * math.sqrt(3.0))])
def test_a_box_takes_its_shortest_half_edge_the_layout_reaches(name, expected_mm):
    """60 × 40 × 30 mm: every built-in reaches as far along z as along x, so z binds."""
    box = Housing.box((0.06, 0.04, 0.03))
    v = box.lever_arm(layout(name))
    assert v * 1e3 == pytest.approx(expected_mm, rel=1e-12)
    reach = np.max(np.abs(layout(name, v).positions), axis=0)
    assert np.all(reach <= box.half_extents * (1 + 1e-12))
    assert reach[2] == pytest.approx(0.015, rel=1e-12)  # touches the z faces


def test_a_box_with_a_flat_layout_is_bound_by_the_faces_it_reaches():
    """Points in the plane z = 0 never reach the z faces: the x and y edges bind."""
    from gfimu_design.physics.array import AccelerometerArray

    flat = AccelerometerArray(np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0]]),
                              np.eye(3))
    assert Housing.box((0.06, 0.04, 0.001)).lever_arm(flat) == pytest.approx(0.02, rel=1e-12)


@pytest.mark.parametrize("text, edges", [("60 x 40 x 30 mm box", (0.06, 0.04, 0.03)),
                                         ("box 6 cm × 40 mm × 0.03 m", (0.06, 0.04, 0.03)),
                                         ("1x2x3 in Box", (0.0254, 0.0508, 0.0762))])
def test_box_text(text, edges):
    found = housing(text)
    assert found.shape == "box" and found.size_m == pytest.approx(max(edges), rel=1e-12)
    np.testing.assert_allclose(found.edges_m, edges, rtol=1e-12)
    assert str(housing(str(found).replace("box of ", "") + " box")) == str(found)


@pytest.mark.parametrize("text, shape, size", [("60 mm cube", "cube", 0.06),
                                               ("cube 60 mm", "cube", 0.06),
                                               ("2.5 in Cube", "cube", 0.0635),
                                               ("30 mm sphere", "sphere", 0.03)])
def test_housing_text(text, shape, size):
    found = housing(text)
    assert found.shape == shape and found.size_m == pytest.approx(size, rel=1e-12)


@pytest.mark.parametrize("text", ["60 mm", "cube", "60 kg cube", "-1 mm cube", "0 mm sphere",
                                  "60 mm box", "60 x 40 mm box", "60 x 0 x 30 mm box",
                                  "60 x 40 x 30 kg box", "60 x 40 x 30 x 2 mm box", ""])
def test_bad_housing_names_the_field(text):
    with pytest.raises(InputError, match="housing: expected a length and a shape"):
        housing(text)
