"""The complete requirement sheet: what a buyer reads off an allocation, line by line.

An allocation row gives six tolerances. A purchase also needs what they stand on and how to
read them:

- the **measurement range** each accelerometer must cover: the largest specific force along
  its axis at the envelope, F∥ (sensor model, ``force_parallel_m_s2``), plus a headroom;
- the **noise line**: the density N, the bandwidth B and the multiple k behind it, and the
  k·σ = k·N·sqrt(B) it implies;
- the **count**: single-axis accelerometers and the distinct points they sit at;
- for every tolerance, **what it means** (a residual after calibration, over the envelope and
  the temperature range the user gives) and **which datasheet figure to read it against**
  (a guaranteed max, a ±k·σ limit, or a typical figure).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from ..errors import InputError
from ..physics.cramer_rao import rate_directions
from ..physics.grades import GRADES

if TYPE_CHECKING:  # annotations only: this module stays light for the command line
    from ..derivation.design_points import Designs

DEFAULT_RANGE_HEADROOM = 0.25
"""Default headroom of the measurement range above F∥: 25 %, room for shocks and vibration
that the motion envelope does not describe."""
DEFAULT_TEMPERATURE_RANGE_C = (-40.0, 85.0)
"""Default temperature range of the residuals: the industrial −40 … 85 °C."""

PURCHASE_KEYS = ("accelerometers", "accelerometer_sites", "measurement_range_m_s2",
                 "range_headroom", "noise_bandwidth_hz", "noise_sigmas", "noise_sigma_m_s2",
                 "noise_k_sigma_m_s2", "temperature_low_c", "temperature_high_c",
                 "rate_directions")
"""Keys the complete sheet adds to a requirement record (a JSON contract:
``measurement_range_m_s2``, ``noise_bandwidth_hz``, ``noise_sigmas``, ``accelerometers``;
``rate_directions`` the rates the sheet covers and the directions its array cannot resolve,
:func:`~gfimu_design.physics.cramer_rao.rate_directions`)."""


@dataclass(frozen=True)
class PurchaseTerms:
    """What the sheet is read over: the range headroom (a fraction) and temperatures (°C)."""

    range_headroom: float = DEFAULT_RANGE_HEADROOM
    temperature_low_c: float = DEFAULT_TEMPERATURE_RANGE_C[0]
    temperature_high_c: float = DEFAULT_TEMPERATURE_RANGE_C[1]

    def __post_init__(self):
        if not (math.isfinite(self.range_headroom) and 0.0 <= self.range_headroom <= 10.0):
            raise InputError("range_headroom", "a fraction from 0 to 10 (e.g. '25 %')",
                             self.range_headroom)
        low, high = self.temperature_low_c, self.temperature_high_c
        if not (math.isfinite(low) and math.isfinite(high) and -273.15 < low <= high):
            raise InputError("temperature_range", "LOW:HIGH in °C with −273.15 < LOW <= HIGH",
                             f"{low:g}:{high:g}")

    @property
    def temperature_span_c(self) -> float:
        """HIGH − LOW (°C)."""
        return self.temperature_high_c - self.temperature_low_c


def measurement_range(force_parallel, headroom: float):
    """The full-scale range every accelerometer needs: F∥·(1 + headroom) (m/s²)."""
    return np.asarray(force_parallel) * (1.0 + headroom)


def purchase_record(row, designs: Designs, terms: PurchaseTerms) -> dict:
    """The keys :data:`PURCHASE_KEYS` of one allocation row of ``designs`` (one point)."""
    noise = designs.noise
    sigma = float(row["noise_density_m_s2_per_rthz"]) * math.sqrt(noise.bandwidth_hz)
    positions = np.round(designs.layout.positions, 12)
    return {
        "accelerometers": int(designs.layout.size),
        "accelerometer_sites": int(len(np.unique(positions, axis=0))),
        "measurement_range_m_s2": float(measurement_range(row["force_parallel_m_s2"],
                                                          terms.range_headroom)),
        "range_headroom": terms.range_headroom,
        "noise_bandwidth_hz": noise.bandwidth_hz, "noise_sigmas": noise.sigmas,
        "noise_sigma_m_s2": sigma, "noise_k_sigma_m_s2": noise.sigmas * sigma,
        "temperature_low_c": terms.temperature_low_c,
        "temperature_high_c": terms.temperature_high_c,
        "rate_directions": rate_directions(designs.layout,
                                           bool(np.max(designs.angular_accel) > 0)),
    }


def read_against(name: str, combination: str, sigmas: float, production=None) -> str:
    """Which datasheet figure tolerance ``name`` is compared with, for ``combination`` (and,
    for a yield sheet, its ``production`` model)."""
    if name == "noise_density":
        return "typ (datasheets give a typical density; k·σ covers the spread)"
    if production is not None:
        spread = {"3sigma": "a ±3σ limit of the production spread (99.73 % of parts inside "
                            "it; out-of-spec parts screened out)",
                  "95%": "a 95 % figure of the production spread (95 % of parts inside it; "
                         "out-of-spec parts screened out)",
                  "max": "a guaranteed maximum (every part inside it, spread flat up to it)"}[
            production.spec(name)]
        if name in ("cross_axis", "misalignment", "position"):
            spread += "; the limit is of the error's length (a vector)"
        if production.correlation.get(name):
            spread += f"; errors shared within a lot, correlation {production.correlation[name]:g}"
        where = ("the calibration report of the assembled units: "
                 if name in ("misalignment", "position") else "")
        return where + spread
    if name in ("misalignment", "position"):
        return "the calibration report of the assembled unit (not a datasheet figure)"
    if combination == "rss":
        return f"a ±{sigmas:g}σ limit (a statistical budget: a typ figure is not enough)"
    return "max (a guaranteed limit; a ±3σ limit only if 0.3 % of parts may exceed it)"


def meanings(terms: PurchaseTerms, record: dict) -> dict[str, str]:
    """What each line of the sheet means, in the words of a purchase specification."""
    over = (f"over {terms.temperature_low_c:g} … {terms.temperature_high_c:g} °C and the "
            "unit's life, after calibration")
    return {
        "measurement_range": (f"full-scale range of every accelerometer: the largest F∥ at the "
                              f"envelope plus {terms.range_headroom:.0%} headroom"),
        "bias": f"what remains of the offset and of its drift {over}",
        "scale_factor": f"what remains of the scale-factor error (its drift and "
                        f"nonlinearity up to F∥ included) {over}",
        "cross_axis": f"what remains of the sensitivity to the force across the axis {over}",
        "noise_density": (f"white-noise density; over B = {record['noise_bandwidth_hz']:g} Hz "
                          f"it is taken as {record['noise_sigmas']:g}·σ, σ = N·√B"),
        "misalignment": "angle between each real sensing axis and its nominal direction, "
                        "whatever the direction of the tilt (a cone of half-angle ε about "
                        "every axis), left after calibration and assembly",
        "position": "distance of each accelerometer's sensing point from its nominal point "
                    "left after calibration and assembly",
    }


def sheet_lines(row, designs: Designs, terms: PurchaseTerms, record: dict) -> list[dict]:
    """The lines of the complete sheet: key, value (SI), what it means, read against what;
    ``record`` holds the point's :func:`purchase_record` (made once: the rates it covers are
    searched)."""
    meaning = meanings(terms, record)
    production = designs.production if GRADES[designs.bound].statistical else None
    lines = [{"key": "measurement_range_m_s2", "value_si": record["measurement_range_m_s2"],
              "meaning": meaning["measurement_range"],
              "read_against": "the datasheet's full-scale range (nominal)"}]
    for name in TOLERANCES:
        key = TOLERANCE_KEYS[name]
        lines.append({"key": key, "value_si": float(row[key]), "meaning": meaning[name],
                      "read_against": read_against(name, designs.combination,
                                                   designs.noise.sigmas, production)})
    return lines
