"""The named choices of a design request besides its quantities (how the error terms add,
which path solves the allocation, how production spreads) and the statuses that count as
solved — names only, so
that building the command line's options imports nothing else (:mod:`.design_points` and
:mod:`.allocation` act on them)."""

from __future__ import annotations

COMBINATIONS = {"worst": 1, "rss": 2}
"""How the error terms add: ``worst`` the sum of worst cases (guaranteed); ``rss`` the root of
the sum of squares of the k-σ terms (statistical: independent terms, each a k-σ bound)."""

DEFAULT_COMBINATION = "worst"

METHODS = ("auto", "closed_form", "clarabel", "cvxpy")
"""Solution paths a user may choose (``--method``, a study's ``method``) for
:func:`gfimu_design.derivation.allocation.allocate`: ``auto`` and ``closed_form`` the
vectorised KKT solution, ``clarabel`` the exponential-cone program handed to Clarabel
directly, ``cvxpy`` DPP re-solves."""
BENCHMARK_METHODS = ("cvxpy_rebuild",)
"""Paths :func:`~gfimu_design.derivation.allocation.allocate` also takes, for the benchmark
only (not offered by the CLI or study files): ``cvxpy_rebuild`` a new cvxpy problem per
point, what DPP re-solves are measured against."""

DISTRIBUTIONS = ("normal", "uniform")
"""How the errors of production units spread, for the yield grade (``--yield-model``;
:mod:`.production`)."""
DEFAULT_FRACTION = 0.9973
"""The default yield: the fraction of units inside ±3σ of a normal spread."""
CONTRIBUTOR_UNITS = 20
"""A yield sheet's contributions are those to its failing units, or, where fewer fail, to
its CONTRIBUTOR_UNITS worst units (:mod:`.yield_statistics`)."""

ACCEPTED = ("optimal", "optimal_inaccurate")
"""The statuses of a solved allocation (``optimal_inaccurate``: the solver's "almost
solved"); every other is infeasible, unbounded or a failure, with its reason."""

LAYOUT_CRITERIA = ("cost", "crb", "condition")
"""What ``optimise-layout`` minimises (:mod:`.layout_optimisation`): the closed-form sheet's
cost, the worst-direction Cramér–Rao bound of the rate, or the design matrix's condition."""
LAYOUT_MOUNTS = ("single", "triad")
"""How accelerometers are mounted: one per site, or three orthogonal ones (a triad) per site."""
LAYOUT_AXES = ("radial", "free")
"""The axes of single accelerometers: along their radius (never reading ω̇) or any."""
