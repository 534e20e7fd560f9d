"""Allocation on any array: the six layout through the general path is the default design,
other layouts allocate in the exact convention, and the printed coefficient is refused for
them."""

import numpy as np
import pytest

from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.design_points import Designs
from gfimu_design.errors import InputError
from gfimu_design.io.design_input import designs
from gfimu_design.physics.builtin_layouts import layout


def test_six_layout_through_the_general_path_is_the_default_design():
    """Designs on the built-in six layout allocate exactly as the default ones."""
    default = allocate(designs({}))
    named = allocate(designs({"layout": "six"}))
    np.testing.assert_allclose(default.select_dtypes("number").to_numpy(),
                               named.select_dtypes("number").to_numpy(), rtol=1e-12)


def test_any_array_allocates():
    """Requirements for any array: the nine-unit (same gain as the six) and the tetrahedron."""
    for name in ("nine", "tetrahedron"):
        table = allocate(designs({"layout": name, "bound": "paper"}))
        assert table.status[0] == "optimal" and table.convention[0] == "exact"
        assert table.total_error_m_s2[0] <= table.accel_error_budget_m_s2[0] * (1 + 1e-9)




def test_printed_coefficient_refused_for_other_arrays():
    with pytest.raises(InputError, match="convention: expected exact for an array other than "
                                         "the six-unit"):
        Designs(0.1, 1.0, 0.01, 9.81, 2.0, layout=layout("nine", 1.0))
