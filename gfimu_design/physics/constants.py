"""Conversion constants of the datasheet units, so that code reads like a datasheet.

Inside the package every value is an SI float (metre, second, radian); these constants turn
the units people use into SI where a default or a catalogue figure is written down.
"""

from __future__ import annotations

import math

STANDARD_GRAVITY_M_S2 = 9.80665
"""1 g (also the unit of the datasheet mg and µg): standard gravity, m/s²."""
DEG_TO_RAD = math.pi / 180.0
ARCSEC_TO_RAD = DEG_TO_RAD / 3600.0
REV_TO_RAD = 2.0 * math.pi
