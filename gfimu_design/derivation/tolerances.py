"""The tolerances the allocation splits the budget into, their technology limits and costs.

Six tolerances, each bounding one term of the worst-case reading error of an accelerometer:

=================  =============================  ======================================
name               output key (SI)                term of the reading error
=================  =============================  ======================================
``bias``           ``bias_m_s2``                  b
``scale_factor``   ``scale_factor``               s·F∥
``cross_axis``     ``cross_axis``                 c·F⊥
``noise_density``  ``noise_density_m_s2_per_rthz``  k·N·sqrt(B)
``misalignment``   ``misalignment_tol_rad``       c_ε·ε  (installation bound)
``position``       ``position_tol_m``             c_η·η  (installation bound)
=================  =============================  ======================================

Each lies within ``[lower, upper]``: ``lower`` is the best that technology achieves (a part
or a calibration cannot do better), ``upper`` the largest useful (past it nothing is cheaper).
Either may be fixed instead (a chosen part's datasheet value).

**Cost model** (default, documented): ``cost_j = weight_j · (reference_j / t_j)^exponent_j``
(weights from 1e-6 to 1e6, exponents from 0.1 to 10),
i.e. the ``c_j / t_j^k`` of a geometric program with ``c_j = weight_j · reference_j^k``. A
tolerance costs ``weight`` at its reference value (a typical tactical-grade MEMS part and an
ordinary calibration) and, with the default exponent 1, twice as much at half the tolerance.
The lever arm, when it is a design variable, costs ``weight·(v / reference)^exponent``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..errors import InputError
from ..physics.constants import ARCSEC_TO_RAD, STANDARD_GRAVITY_M_S2

WEIGHT_RANGE = (1e-6, 1e6)
EXPONENT_RANGE = (0.1, 10.0)
"""Accepted cost weights and exponents: wide enough for any cost model, narrow enough that
``weight·(reference/t)^exponent`` stays a finite float over every technology range."""

UG = 1e-6 * STANDARD_GRAVITY_M_S2
MG = 1e-3 * STANDARD_GRAVITY_M_S2

SENSOR_TOLERANCES = ("bias", "scale_factor", "cross_axis", "noise_density")
INSTALLATION_TOLERANCES = ("misalignment", "position")
TOLERANCES = SENSOR_TOLERANCES + INSTALLATION_TOLERANCES

TOLERANCE_KEYS = {
    "bias": "bias_m_s2",
    "scale_factor": "scale_factor",
    "cross_axis": "cross_axis",
    "noise_density": "noise_density_m_s2_per_rthz",
    "misalignment": "misalignment_tol_rad",
    "position": "position_tol_m",
}
"""Output key (with its SI unit) of each tolerance: part of the JSON contract."""


@dataclass(frozen=True)
class Tolerance:
    """Bounds, cost and (optionally) a fixed value of one tolerance, SI units.

    ``upper`` may be ``math.inf`` (no largest useful value).
    """

    lower: float
    upper: float
    reference: float
    weight: float = 1.0
    exponent: float = 1.0
    fixed: float | None = None

    def checked(self, name: str) -> Tolerance:
        """This tolerance, or InputError naming ``name`` and the offending field."""
        _finite_positive(self.lower, f"{name}.lower")
        if not (self.upper > 0.0) or math.isnan(self.upper):
            raise InputError(f"{name}.upper", "a positive value (or inf)", self.upper)
        if self.lower > self.upper:
            raise InputError(f"{name}.lower", f"a value <= {name}.upper ({self.upper:g})",
                             self.lower)
        _finite_positive(self.reference, f"{name}.reference")
        _within(self.weight, f"{name}.weight", WEIGHT_RANGE)
        _within(self.exponent, f"{name}.exponent", EXPONENT_RANGE)
        if self.fixed is not None and not (self.lower <= self.fixed <= self.upper):
            raise InputError(f"{name}.fixed", f"a value within [{self.lower:g}, "
                                              f"{self.upper:g}] ({name}.lower, {name}.upper)",
                             self.fixed)
        return self

    def cost(self, value):
        """``weight · (reference / value)^exponent``."""
        return self.weight * (self.reference / value) ** self.exponent


def _finite_positive(value, field):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise InputError(field, "a positive finite value", value)


def _within(value, field, bounds: tuple[float, float]):
    if not (isinstance(value, (int, float)) and bounds[0] <= value <= bounds[1]):
        raise InputError(field, f"a number from {bounds[0]:g} to {bounds[1]:g}", value)


DEFAULT_TOLERANCES: dict[str, Tolerance] = {
    "bias": Tolerance(lower=1 * UG, upper=10 * MG, reference=1 * MG),
    "scale_factor": Tolerance(lower=1e-6, upper=1e-2, reference=1e-3),
    "cross_axis": Tolerance(lower=1e-5, upper=2e-2, reference=5e-3),
    "noise_density": Tolerance(lower=0.5 * UG, upper=1 * MG, reference=100 * UG),
    "misalignment": Tolerance(lower=1 * ARCSEC_TO_RAD, upper=10e-3, reference=1e-3),
    "position": Tolerance(lower=1e-6, upper=1e-3, reference=100e-6),
}
"""Default technology limits and cost references: bias 1 µg … 10 mg (ref. 1 mg), scale
factor 1 ppm … 1 % (ref. 1000 ppm), cross-axis 10 ppm … 2 % (ref. 0.5 %), noise density
0.5 … 1000 µg/√Hz (ref. 100 µg/√Hz), misalignment 1 arcsec … 10 mrad (ref. 1 mrad),
position 1 µm … 1 mm (ref. 100 µm); weights and exponents 1."""


@dataclass(frozen=True)
class LeverArmDesign:
    """The lever arm as a design variable within ``[lower, upper]`` (m), with a size cost."""

    lower: float
    upper: float
    weight: float = 1.0
    exponent: float = 1.0
    reference: float | None = None  # defaults to ``upper``

    def checked(self) -> LeverArmDesign:
        """This design, or InputError naming the offending field."""
        _finite_positive(self.lower, "lever_arm_range.lower")
        _finite_positive(self.upper, "lever_arm_range.upper")
        if self.lower > self.upper:
            raise InputError("lever_arm_range.lower",
                             f"a value <= lever_arm_range.upper ({self.upper:g})", self.lower)
        _within(self.weight, "lever_arm_range.weight", WEIGHT_RANGE)
        _within(self.exponent, "lever_arm_range.exponent", EXPONENT_RANGE)
        if self.reference is not None:
            _finite_positive(self.reference, "lever_arm_range.reference")
        return self if self.reference is not None else replace(self, reference=self.upper)

    @property
    def size_reference(self) -> float:
        """The reference of the size cost (m): ``reference``, else ``upper``."""
        return self.upper if self.reference is None else self.reference

    def cost(self, lever_arm):
        """``weight · (v / reference)^exponent``."""
        return self.weight * (lever_arm / self.size_reference) ** self.exponent


def best_achievable(tolerances: dict[str, Tolerance]) -> dict[str, float]:
    """Each tolerance at its best: its fixed value, else its technology limit ``lower``."""
    return {name: tol.fixed if tol.fixed is not None else tol.lower
            for name, tol in tolerances.items()}


def resolve(overrides: dict[str, Tolerance] | None = None) -> dict[str, Tolerance]:
    """The default tolerances with ``overrides`` put in, each checked."""
    merged = dict(DEFAULT_TOLERANCES)
    for name, tolerance in (overrides or {}).items():
        if name not in DEFAULT_TOLERANCES:
            raise InputError("tolerance", f"one of {', '.join(TOLERANCES)}", name)
        merged[name] = tolerance
    return {name: merged[name].checked(name) for name in TOLERANCES}
