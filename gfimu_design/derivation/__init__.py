"""Requirement derivation: design points, the tolerances the budget (7) is split into, the
allocation (a geometric program and its closed form), sweeps and the Pareto front, layouts
compared; built on :mod:`gfimu_design.physics`.

New grades of requirement and the parts catalogue belong here.
"""
