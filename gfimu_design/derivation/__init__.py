"""Requirement derivation: design points, the tolerances the budget (7) is split into, the
allocation (a geometric program and its closed form), sweeps and the Pareto front, layouts
compared; built on :mod:`gfimu_design.physics`.

New grades of requirement belong here; what a buyer does with a sheet (parts checked
against it, the complete sheet, the designs to order, the ways out) is
:mod:`gfimu_design.buying`, and the catalogue's data and its loading live in
:mod:`gfimu_design.io` (``io/catalogue/``, ``io/parts_catalogue.py``).
"""
