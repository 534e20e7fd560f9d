"""The notebook API of a design request: fields as people type them (``"25 mm"``, ``"2 dps"``)
or SI floats in, DataFrames out — the same answers as ``gfimu-design requirements`` and
``gfimu-design parts``.

::

    import gfimu_design as g
    sheet = g.requirements(lever_arm="25 mm", omega_min="10 rps", omega_max="50 rps",
                           specific_force="20 G", rate_error="2 dps")
    sheet.status[0], sheet.remedies[0]          # 'infeasible', the ways out
    g.parts(lever_arm="150 mm", specific_force="5 g", bound="joint")
"""

from __future__ import annotations

import pandas as pd

from ..derivation.parts import check_parts, flat_row
from ..derivation.purchase import DEFAULT_RANGE_HEADROOM, DEFAULT_TEMPERATURE_RANGE_C, PurchaseTerms
from ..derivation.requirement import derive
from ..io import design_input
from ..io.fields import quantity, temperature_range
from ..io.parts_catalogue import load_catalogues


def _terms(range_headroom, temperature) -> PurchaseTerms:
    headroom = (DEFAULT_RANGE_HEADROOM if range_headroom is None
                else quantity(range_headroom, "range_headroom"))
    low, high = (DEFAULT_TEMPERATURE_RANGE_C if temperature is None
                 else temperature_range(temperature))
    return PurchaseTerms(headroom, low, high)


def requirements(tolerances: dict | None = None, range_headroom=None, temperature=None,
                 joint_sheet: bool = True, **design) -> pd.DataFrame:
    """The requirement of one design point (``design``: the fields of
    :mod:`gfimu_design.io.design_input`, defaults where left out; ``tolerances``: as a
    ``[tolerances]`` table, e.g. ``{"noise_density": {"fixed": "10 ug/rtHz"}}``): one row
    with the complete sheet (``sheet``), the joint grade's sheet beside a worst-case grade
    (``joint_*``, unless ``joint_sheet`` is false) and, where infeasible, ``remedies``
    (:func:`gfimu_design.derivation.requirement.derive`)."""
    designs = design_input.designs(design)
    overrides = design_input.tolerance_overrides(tolerances or {})
    record, witness = derive(designs, overrides, _terms(range_headroom, temperature),
                             joint_sheet=joint_sheet)
    return pd.DataFrame([{**record, "witness": witness}])


def parts(tolerances: dict | None = None, range_headroom=None, temperature=None,
          catalogues=(), **design) -> pd.DataFrame:
    """Every catalogue part (the built-in one and the files ``catalogues``) checked against
    the sheet of one design point, ranked, with its re-allocation: one row per part."""
    designs = design_input.designs(design)
    overrides = design_input.tolerance_overrides(tolerances or {})
    _, checked = check_parts(designs, overrides, _terms(range_headroom, temperature),
                             load_catalogues(catalogues))
    return pd.DataFrame([flat_row(c) for c in checked])
