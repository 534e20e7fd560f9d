"""Requirement derivation: design points, the tolerances the budget (7) is split into, the
allocation (a geometric program and its closed form), sweeps and the Pareto front, layouts
compared; built on :mod:`gfimu_design.physics`.

New grades of requirement and the matching of parts against a sheet (:mod:`.parts`) belong
here; the catalogue's data and its loading live in :mod:`gfimu_design.io` (``io/catalogue/``,
``io/parts_catalogue.py``).
"""
