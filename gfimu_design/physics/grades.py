"""The grades of the installation bound, by name (what :mod:`.installation` computes for
each): a module of names only, so that building the command line's options imports nothing
else."""

from __future__ import annotations

BOUNDS = ("paper", "tight", "search", "joint")
"""Installation-bound grades (:mod:`gfimu_design.physics.installation`; ``joint`` is the joint
worst case of :mod:`gfimu_design.physics.joint_worst_case`, whose separate-maxima figures are
``tight``'s)."""
SEPARATE_BOUNDS = ("paper", "tight", "search")
"""The grades that bound each term of the reading error by its own maximum."""
DEFAULT_BOUND = "paper"
