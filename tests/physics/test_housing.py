"""Layouts in a housing (issue 12, item 4): each at the largest lever arm at which every
sensing point is inside a cube (edge) or a sphere (radius) centred on O."""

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


@pytest.mark.parametrize("text, shape, size", [("60 mm cube", "cube", 0.06),
                                               ("cube 60 mm", "cube", 0.06),
                                               ("2.5 in Cube", "cube", 0.0635),
                                               ("30 mm sphere", "sphere", 0.03)])
def test_housing_text(text, shape, size):
    found = housing(text)
    assert found.shape == shape and found.size_m == pytest.approx(size, rel=1e-12)


@pytest.mark.parametrize("text", ["60 mm", "cube", "60 kg cube", "-1 mm cube", "0 mm sphere",
                                  "60 mm box", ""])
def test_bad_housing_names_the_field(text):
    with pytest.raises(InputError, match="housing: expected a length and a shape"):
        housing(text)
