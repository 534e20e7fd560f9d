"""How large a proof by simulation is by default, and its seed: names only, so that building
the command line's options imports nothing else (:mod:`.imperfect_units` draws them)."""

from __future__ import annotations

DEFAULT_UNITS = 200
"""Random imperfect units per bound grade."""
DEFAULT_STATES = 500
"""Motion states per random unit."""
DEFAULT_ADVERSARIAL = 20000
"""Adversarial samples (worst-case corners and directions) per bound grade."""
DEFAULT_SEED = 20261212
