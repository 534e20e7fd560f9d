"""The notebook API of a design request: fields as people type them (``"25 mm"``, ``"2 dps"``)
or SI floats in, DataFrames out — the same answers as ``gfimu-design requirements`` and
``gfimu-design parts``, ``sweep`` and ``verify``.

::

    import gfimu_design as g
    sheet = g.requirements(lever_arm="25 mm", omega_min="10 rps", omega_max="50 rps",
                           specific_force="20 G", rate_error="2 dps")
    sheet.status[0], sheet.remedies[0]          # 'infeasible', the ways out
    g.parts(lever_arm="150 mm", specific_force="5 g", bound="joint")
    g.sweep(lever_arm="5 mm:200 mm:40:log", omega_min="1 rps:5 rps:5")
    g.verify(lever_arm="50 mm", bounds=["paper", "tight"], units=50)

``sweep`` and ``verify`` also take design points made beforehand (``g.design_points``), and
every ``tolerances`` argument either a ``[tolerances]`` table of fields as typed or
:class:`~gfimu_design.derivation.tolerances.Tolerance` objects.
"""

from __future__ import annotations

import pandas as pd

from ..derivation.parts import check_parts, flat_row
from ..derivation.requirement import derive
from ..derivation.sweep import sweep_grid
from ..derivation.tolerances import Tolerance
from ..io import design_input
from ..io.parts_catalogue import load_catalogues
from ..simulation.defaults import DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES, DEFAULT_UNITS
from ..simulation.verification import verify_point


def _tolerances(tolerances) -> dict[str, Tolerance]:
    """Tolerance objects as given, or those of a ``[tolerances]`` table of typed fields."""
    if tolerances and all(isinstance(t, Tolerance) for t in tolerances.values()):
        return dict(tolerances)
    return design_input.tolerance_overrides(tolerances or {})


def sweep(points=None, tolerances: dict | None = None, method: str = "auto", executor=None,
          **design) -> pd.DataFrame:
    """The allocation of every point of a grid: ``points`` (from ``design_points``) or the
    fields ``design``, each a quantity or an axis ``"5 mm:200 mm:40:log"``; one row per
    point with its ``pareto`` column (:func:`gfimu_design.derivation.sweep.sweep_grid`)."""
    if points is None:
        points = design_input.grid(design, axes_allowed=True)
    return sweep_grid(points, _tolerances(tolerances), method, executor)


def verify(points=None, tolerances: dict | None = None, bounds=("paper", "tight", "search"),
           units: int = DEFAULT_UNITS, states: int = DEFAULT_STATES,
           adversarial: int = DEFAULT_ADVERSARIAL, seed: int = DEFAULT_SEED, executor=None,
           **design) -> pd.DataFrame:
    """One design point (``points`` or the fields ``design``) allocated in each grade of
    ``bounds`` and proved by simulation
    (:func:`gfimu_design.simulation.verification.verify_point`)."""
    if points is None:
        points = design_input.designs(design)
    return verify_point(points, _tolerances(tolerances), tuple(bounds), units, states,
                         adversarial, seed, executor)


def requirements(tolerances: dict | None = None, range_headroom=None, temperature=None,
                 joint_sheet: bool = True, **design) -> pd.DataFrame:
    """The requirement of one design point (``design``: the fields of
    :mod:`gfimu_design.io.design_input`, defaults where left out; ``tolerances``: as a
    ``[tolerances]`` table, e.g. ``{"noise_density": {"fixed": "10 ug/rtHz"}}``): one row
    with the complete sheet (``sheet``), the joint grade's sheet beside a worst-case grade
    (``joint_*``, unless ``joint_sheet`` is false) and, where infeasible, ``remedies``
    (:func:`gfimu_design.derivation.requirement.derive`)."""
    designs = design_input.designs(design)
    overrides = _tolerances(tolerances)
    terms = design_input.purchase_terms({"range_headroom": range_headroom,
                                         "temperature_range": temperature})
    record, witness = derive(designs, overrides, terms, joint_sheet=joint_sheet)
    return pd.DataFrame([{**record, "witness": witness}])


def parts(tolerances: dict | None = None, range_headroom=None, temperature=None,
          catalogues=(), **design) -> pd.DataFrame:
    """Every catalogue part (the built-in one and the files ``catalogues``) checked against
    the sheet of one design point, ranked, with its re-allocation: one row per part."""
    designs = design_input.designs(design)
    overrides = _tolerances(tolerances)
    terms = design_input.purchase_terms({"range_headroom": range_headroom,
                                         "temperature_range": temperature})
    _, checked = check_parts(designs, overrides, terms, load_catalogues(catalogues))
    return pd.DataFrame([flat_row(c) for c in checked])
