"""Design points: what a requirement is derived for, vectorised over many points at once.

A design point is a lever arm v, the smallest rate ω* at which the rate must be known within
Δω*, a motion envelope (largest |W0|, ω, |ω̇|), and the settings every point of a study shares:
rate-error convention, installation-bound grade, combination of the error terms, noise model
and array layout. :class:`Designs` holds P points as arrays of one length.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..physics.accuracy import DEFAULT_CONVENTION, rate_error_coefficient, square_root_factor
from ..physics.array import SIX_UNIT_LAYOUT, AccelerometerArray, is_six_unit
from ..physics.checks import below, non_negative, not_below, positive
from ..physics.envelope import MotionEnvelope
from ..physics.grades import PAPER_BOUND
from ..physics.installation import check_bound, installation_terms
from ..physics.observability import rate_estimator
from ..physics.sensor import Affine, NoiseModel, sensor_terms
from .choices import COMBINATIONS, DEFAULT_COMBINATION
from .production import ProductionModel
from .tolerances import TOLERANCES


def _rate_error_coefficient(layout: AccelerometerArray, convention: str) -> float:
    """k of (3): the convention's for the six-unit; for any other array the largest of its
    estimator's first-order gains at unit size (the ``exact`` convention, the only one that
    applies: the printed coefficient is the six-unit's)."""
    k = rate_error_coefficient(convention)
    if is_six_unit(layout):
        return k
    if convention != "exact":
        raise InputError("convention", "exact for an array other than the six-unit of Fig. 2 "
                                       "(the printed coefficient of (3) is that unit's)",
                         convention)
    return float(np.max(rate_estimator(layout).rate_error_gains()))



@dataclass(frozen=True)
class Designs:
    """P design points (SI floats or arrays, broadcast to length P) and their shared settings.
    Each quantity is given as a float or an array and held as a float array (P,)."""

    lever_arm: Any
    omega_min: Any
    rate_error: Any
    specific_force: Any
    omega_max: Any
    angular_accel: Any = 0.0
    convention: str = DEFAULT_CONVENTION
    bound: str = PAPER_BOUND  # the paper grade here; a request read by design_input gets
    # grades.default_bound (joint wherever it is defined)
    combination: str = DEFAULT_COMBINATION
    noise: NoiseModel = field(default_factory=NoiseModel)
    layout: AccelerometerArray = SIX_UNIT_LAYOUT
    production: ProductionModel = field(default_factory=ProductionModel)
    """The yield asked and the production model (the ``yield`` grade's; other grades ignore
    it)."""
    _coefficient: float = field(init=False, repr=False, compare=False, default=0.0)

    def __post_init__(self):
        checks = {"lever_arm": positive, "omega_min": positive, "rate_error": positive,
                  "specific_force": non_negative, "omega_max": positive,
                  "angular_accel": non_negative}
        values = {name: np.atleast_1d(check(getattr(self, name), name))
                  for name, check in checks.items()}
        arrays = np.broadcast_arrays(*values.values())
        for name, array in zip(values, arrays):
            object.__setattr__(self, name, np.array(array, dtype=float))
        not_below(self.omega_max, "omega_max", self.omega_min, "omega_min")
        below(self.rate_error, "rate_error", self.omega_min, "omega_min")  # a relative error < 1
        object.__setattr__(self, "layout", self.layout.layout())
        object.__setattr__(self, "_coefficient", _rate_error_coefficient(self.layout,
                                                                         self.convention))
        check_bound(self.bound)
        if self.combination not in COMBINATIONS:
            raise InputError("combination", f"one of {', '.join(COMBINATIONS)}",
                             self.combination)

    @property
    def count(self) -> int:
        """Number of design points P."""
        return self.lever_arm.shape[0]

    @property
    def envelope(self) -> MotionEnvelope:
        """The motion envelopes of all points (arrays)."""
        return MotionEnvelope(self.specific_force, self.omega_max, self.angular_accel)

    @property
    def power(self) -> int:
        """1 for the worst-case sum, 2 for root-sum-square."""
        return COMBINATIONS[self.combination]

    @property
    def rate_error_coefficient(self) -> float:
        """k of (3) for the layout and convention: ``Δω = k·ΔA/(ω·v)``."""
        return self._coefficient

    def budget(self, lever_arm=None) -> np.ndarray:
        """ΔA^maxmax of (7) at every point (m/s²), at ``lever_arm`` if given: ω*·v·Δω*/k."""
        v = self.lever_arm if lever_arm is None else lever_arm
        return self.budget_slope() * v

    def budget_slope(self) -> np.ndarray:
        """β with ΔA^maxmax = β·v: ω*·Δω*/k (m/s² per m of lever arm), in the ``exact``
        convention times the square root's factor 1 − Δω*/(2ω*) (accuracy.square_root_factor),
        so that the budget holds for the nonlinear estimator, not only to first order."""
        slope = self.first_order_budget_slope()
        if self.convention == "exact":
            slope = slope * square_root_factor(self.omega_min, self.rate_error)
        return slope

    def first_order_budget_slope(self) -> np.ndarray:
        """β of (7) as printed, ω*·Δω*/k: the ``exact`` convention's first-order figure."""
        return self.omega_min * self.rate_error / self._coefficient

    def terms(self, lever_arm_fixed: bool = True) -> dict[str, Affine]:
        """The coefficient of every tolerance in the reading error, affine in v (arrays)."""
        envelope = self.envelope
        terms = sensor_terms(self.layout, envelope, self.noise)
        terms.update(installation_terms(self.layout, envelope, self.bound,
                                        self.lever_arm if lever_arm_fixed else None))
        return {name: terms[name] for name in TOLERANCES}


@dataclass(frozen=True)
class DesignGrid:
    """The full grid of sweep axes (lever arm fastest), made into Designs a slice at a time
    so that a grid of any size stays out of memory until its points are needed."""

    axes: dict
    settings: dict
    layout_name: str = "six"  # the built-in layout's name, or the array file's path
    grade_reason: str = ""  # why a sweep's grade is not the default one ("" where it is)

    def __post_init__(self):
        """Check every point at once, before any work: each cross-field condition (ω max ≥ ω*,
        Δω* < ω*) holds on the whole product grid where it holds at its worst corner."""
        first = {name: axis[:1] for name, axis in self.axes.items()}
        Designs(**{**first, "omega_min": self.axes["omega_min"].max(),
                   "omega_max": self.axes["omega_max"].min()}, **self.settings)
        Designs(**{**first, "omega_min": self.axes["omega_min"].min(),
                   "rate_error": self.axes["rate_error"].max(),
                   "omega_max": self.axes["omega_max"].max()}, **self.settings)

    @property
    def count(self) -> int:
        """Number of design points."""
        return int(np.prod([axis.size for axis in self.axes.values()]))

    @property
    def block(self) -> int:
        """Points per lever-arm series (the length of the lever-arm axis)."""
        return int(self.axes["lever_arm"].size)

    def designs(self, start: int = 0, stop: int | None = None) -> Designs:
        """The design points ``start`` to ``stop`` of the grid."""
        flat = np.arange(start, self.count if stop is None else min(stop, self.count))
        index = np.unravel_index(flat, [a.size for a in self.axes.values()], order="F")
        return Designs(*(axis[i] for axis, i in zip(self.axes.values(), index)),
                       **self.settings)
