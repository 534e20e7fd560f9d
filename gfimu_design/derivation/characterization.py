"""A part characterized from its bench log: the Allan deviation of each axis, the noise
density in the sheet's convention, the bias instability, and the record a stated
uncertainty needs.

The sheet's noise line is ``σ = N·√B`` over a one-sided bandwidth B; white noise of that
density N, sampled at a rate f (σ = N·√(f/2)), has the overlapping Allan deviation
``σ_A(τ) = N/√(2τ)`` (so N is not σ_A(1 s), which is N/√2). The density is read on the
white-noise part of the curve, from its shortest τ while the curve falls with slope −½
(to within WHITE_SLOPE): the median of ``σ_A(τ)·√(2τ)`` there. The bias instability is the
curve's minimum over 0.664 (``√(2 ln 2/π)``, IEEE Std 952 for flicker noise), at its τ; where
the curve still falls at the longest τ the record is too short to show it, and the value
is only an upper bound (``bias_instability_is_upper_bound``). The overlapping Allan deviation at τ
from a record of length T is known to a relative 1σ of about ``1/√(2(T/τ − 1))`` (IEEE Std
952, annex C), so a relative ``uncertainty`` at the bias instability's τ needs ``T = τ·(1 +
1/(2·uncertainty²))``. The Allan deviations are allantools' ``oadev`` at octave τ.
"""

from __future__ import annotations

import math

import numpy as np

WHITE_SLOPE = 0.15
"""The white-noise part of the curve: local slopes of log σ_A against log τ within this of
−½ (bias random walk, +½, and flicker, 0, bend the curve away from it)."""
FLICKER_FACTOR = math.sqrt(2.0 * math.log(2.0) / math.pi)  # 0.664
DEFAULT_UNCERTAINTY = 0.1
MIN_CLUSTERS = 2


def allan_deviation(values: np.ndarray, rate_hz: float):
    """The overlapping Allan deviation of the samples ``values`` (SI) taken at ``rate_hz``:
    (τ in s, σ_A in the samples' unit), at octave τ with at least MIN_CLUSTERS clusters."""
    import allantools

    taus, deviations, _, clusters = allantools.oadev(np.asarray(values, dtype=float),
                                                     rate=rate_hz, data_type="freq",
                                                     taus="octave")
    keep = (np.asarray(clusters) >= MIN_CLUSTERS) & np.isfinite(deviations) & (deviations > 0)
    return np.asarray(taus)[keep], np.asarray(deviations)[keep]


def noise_density(taus: np.ndarray, deviations: np.ndarray) -> float:
    """The white-noise density N (per √Hz, one-sided) of an Allan curve: the median of
    σ_A(τ)·√(2τ) over its white-noise part (module docstring), the shortest τ alone where
    the curve does not fall so."""
    slopes = np.diff(np.log(deviations)) / np.diff(np.log(taus))
    white = np.abs(slopes + 0.5) <= WHITE_SLOPE
    count = int(np.argmin(white)) if not white.all() else len(white)
    points = slice(0, count + 1) if count else slice(0, 1)
    return float(np.median(deviations[points] * np.sqrt(2.0 * taus[points])))


def characterize(values: np.ndarray, rate_hz: float,
                 uncertainty: float = DEFAULT_UNCERTAINTY) -> dict:
    """One axis of a bench log (samples in SI at ``rate_hz``): its Allan curve (``taus_s``,
    ``allan_deviation``), ``noise_density_m_s2_per_rthz``, ``bias_instability_m_s2`` at
    ``bias_instability_tau_s`` (``bias_instability_is_upper_bound`` where the record ends before
    the curve's minimum), ``record_length_s`` and ``record_length_needed_s`` for the
    relative ``uncertainty`` at that τ (module docstring)."""
    taus, deviations = allan_deviation(values, rate_hz)
    lowest = int(np.argmin(deviations))
    tau = float(taus[lowest])
    return {"taus_s": taus, "allan_deviation": deviations,
            "noise_density_m_s2_per_rthz": noise_density(taus, deviations),
            "bias_instability_m_s2": float(deviations[lowest]) / FLICKER_FACTOR,
            "bias_instability_tau_s": tau,
            "bias_instability_is_upper_bound": lowest == len(taus) - 1,
            "record_length_s": len(values) / rate_hz,
            "record_length_needed_s": tau * (1.0 + 1.0 / (2.0 * uncertainty**2))}
