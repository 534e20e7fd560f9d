"""Mergeable statistics of simulated rate errors, and the verdict they give against Δω*."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..derivation.design_points import Designs
from ..physics.estimator import LeastSquaresEstimator
from .imperfect_units import Allocated

PERCENTILE = 99.9

@dataclass(frozen=True)
class RateErrorStats:
    """Mergeable statistics of the rate errors of components ≥ ω*: counts, the largest error,
    the largest ratio to the exact first-order prediction, and the ``keep`` largest errors
    (enough for an exact 99.9th percentile), so that memory stays bounded."""

    samples: int
    components: int
    above: int
    worst: float
    worst_ratio: float
    top: np.ndarray

    @classmethod
    def of(cls, errors, omega, allocated: Allocated, total_error: float, keep: int):
        """The statistics of one chunk's errors and true rates."""
        designs = allocated.designs
        counted = np.abs(omega) >= float(designs.omega_min[0]) * (1 - 1e-12)
        err = np.abs(errors[counted])
        gains = np.broadcast_to(LeastSquaresEstimator.for_array(
            allocated.array).rate_error_gains(), omega.shape)[counted]
        ratio = err * np.abs(omega[counted]) / (gains * total_error)
        largest = err if err.size <= keep else np.partition(err, err.size - keep)[-keep:]
        return cls(len(errors), int(err.size), int(np.sum(err > float(designs.rate_error[0]))),
                   float(err.max(initial=0.0)), float(ratio.max(initial=0.0)),
                   -np.sort(-largest))

    def merge(self, other: RateErrorStats, keep: int) -> RateErrorStats:
        """The statistics of both sets of samples together."""
        return RateErrorStats(self.samples + other.samples, self.components + other.components,
                              self.above + other.above, max(self.worst, other.worst),
                              max(self.worst_ratio, other.worst_ratio),
                              -np.sort(-np.concatenate([self.top, other.top]))[:keep])

    def percentile(self, q: float) -> float:
        """The q-th percentile of all errors (numpy's linear interpolation), from the top."""
        position = q / 100.0 * (self.components - 1)
        low = int(math.floor(position))
        at_low = self.components - 1 - low  # its place among the largest, descending
        if at_low >= len(self.top):
            raise ValueError("too few of the largest errors kept for this percentile")
        above = self.top[at_low - 1] if at_low >= 1 else self.top[0]
        return float(self.top[at_low] + (position - low) * (above - self.top[at_low]))

    def summary(self, rate_error: float) -> dict:
        """The columns of a verification row."""
        if not self.components:
            return {"samples": self.samples, "components": 0}
        return {"samples": self.samples, "components": self.components,
                "max_rate_error_rad_s": self.worst,
                "p999_rate_error_rad_s": self.percentile(PERCENTILE),
                "fraction_above": self.above / self.components,
                "margin": rate_error / self.worst if self.worst > 0 else math.inf,
                "worst_to_prediction": self.worst_ratio}


def promised_fraction(designs: Designs) -> float:
    """The violation rate an RSS budget promises: two-sided k-σ, 2·(1 − Φ(k)); 0 for worst."""
    if designs.combination != "rss":
        return 0.0
    return math.erfc(designs.noise.sigmas / math.sqrt(2.0))


def verdict(stats: dict, designs: Designs) -> str:
    """``met with 2.3× margin`` / ``exceeded: 0.1 % of samples above Δω*`` for its draws."""
    if not stats.get("components"):
        return "no component reached ω*"
    if designs.combination == "rss":
        promised = promised_fraction(designs)
        word = "met" if stats["fraction_above"] <= promised else "exceeded"
        return (f"{word}: {stats['fraction_above']:.3%} of components above Δω*, "
                f"{promised:.3%} promised")
    if stats["fraction_above"] == 0.0:
        return f"met with {stats['margin']:.3g}× margin"
    return (f"exceeded: worst {1 / stats['margin']:.4g}× Δω*, {stats['fraction_above']:.3%} "
            f"of components above")
