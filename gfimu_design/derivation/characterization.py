"""A part characterized from its bench log: the Allan deviation of each axis, the noise
density in the sheet's convention, the bias instability, and the record a stated
uncertainty needs.

The sheet's noise line is ``σ = N·√B`` over a one-sided bandwidth B; white noise of that
density N, sampled at a rate f (σ = N·√(f/2)), has the overlapping Allan deviation
``σ_A(τ) = N/√(2τ)`` (so N is not σ_A(1 s), which is N/√2). The density is read on the
white-noise part of the curve, from its shortest τ while the curve falls with slope −½
(to within WHITE_SLOPE): the median of ``σ_A(τ)·√(2τ)`` there. The bias instability is the
curve's minimum over 0.664 (``√(2 ln 2/π)``, IEEE Std 952 for flicker noise), at its τ. The
overlapping Allan deviation at τ from a record of length T is known to a relative 1σ of
about ``d = 1/√(2(T/τ − 1))`` (IEEE Std 952, annex C), so a relative ``uncertainty`` at the
bias instability's τ needs ``T = τ·(1 + 1/(2·uncertainty²))``.

The curve is read only where the record knows it: at τ whose d is at most BOUND_SD (about
nine clusters or more; the minimum over a few clusters' deviations is biased low, 0.65 of
the truth in 2 of 8 records). Where it still falls at the longest such τ, the minimum lies
beyond: every noise adds to the flicker floor (σ_A² = N²/(2τ) + (0.664·B)² + …), so
``σ_A·(1 + 3d)/0.664`` there is an upper bound of B (one-sided 3σ, normal approximation,
about 99.9 %). Where no τ is known that well, nothing is claimed: the instability is "not
resolved by this record" (None), with the record that would know twice its longest τ within
``uncertainty`` (``bias_instability_status`` says which). The Allan deviations are
allantools' ``oadev`` at octave τ.

Each deviation carries its 68.3 % confidence interval (allantools' chi-squared interval on
Greenhall's equivalent degrees of freedom for the overlapping deviation, with the noise
type read off the curve's local slope: white, flicker or random-walk frequency noise for
slopes −½, 0, +½). Where the curve rises with slope +½ (to within RISING_SLOPE) where the
record knows it, a bias random walk K is read there: ``σ_A(τ) = K·√(τ/3)`` (IEEE Std 952),
the median of ``σ_A·√(3/τ)`` over those τ; None where it does not rise so.
"""

from __future__ import annotations

import math

import numpy as np

WHITE_SLOPE = 0.15
"""The white-noise part of the curve: local slopes of log σ_A against log τ within this of
−½ (bias random walk, +½, and flicker, 0, bend the curve away from it)."""
RISING_SLOPE = 0.25
"""The bias-random-walk part: local slopes within this of +½. Wider than WHITE_SLOPE: the
curve rises only at the longest τ, each known to 10-25 %, so its slopes scatter (with 0.15,
3 of 20 records of a clear walk showed none)."""
FLICKER_FACTOR = math.sqrt(2.0 * math.log(2.0) / math.pi)  # 0.664
DEFAULT_UNCERTAINTY = 0.1
MIN_CLUSTERS = 2
BOUND_SD = 0.25
"""The largest relative 1σ of the deviation at the longest τ read as an upper bound."""
BOUND_SIGMAS = 3.0
RESOLVED, BOUND, UNRESOLVED = ("the curve's minimum", "an upper bound (the curve still falls)",
                               "not resolved by this record")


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


CONFIDENCE = math.erf(1.0 / math.sqrt(2.0))
"""The confidence of the deviations' intervals: 1σ of a normal (68.3 %)."""


def confidence_interval(taus: np.ndarray, deviations: np.ndarray, samples: int,
                        rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """The CONFIDENCE interval (low, high) of each overlapping deviation of a record of
    ``samples`` at ``rate_hz`` (module docstring: Greenhall's EDF, noise by local slope)."""
    import allantools

    slopes = np.gradient(np.log(deviations), np.log(taus)) if len(taus) > 1 else [-0.5]
    alphas = np.clip(np.rint(-2.0 * np.asarray(slopes) - 1.0), -2, 0)
    bounds = [allantools.confidence_interval(
        deviation, allantools.edf_greenhall(alpha=int(alpha), d=2, m=int(round(tau * rate_hz)),
                                            N=samples + 1, overlapping=True), ci=CONFIDENCE)
        for tau, deviation, alpha in zip(taus, deviations, alphas)]
    low, high = (np.array([bound[i] for bound in bounds], dtype=float) for i in (0, 1))
    return low, high


def bias_random_walk(taus: np.ndarray, deviations: np.ndarray, known: np.ndarray):
    """The bias random walk K (m/s²/√s) where the curve rises with slope +½ among the τ the
    record ``known``s, None where it does not (module docstring)."""
    if len(taus) < 2:
        return None
    slopes = np.diff(np.log(deviations)) / np.diff(np.log(taus))
    rising = np.abs(slopes - 0.5) <= RISING_SLOPE
    points = np.zeros(len(taus), dtype=bool)
    points[1:] |= rising
    points[:-1] |= rising
    points &= known
    if not points.any() or not rising.any():
        return None
    return float(np.median(deviations[points] * np.sqrt(3.0 / taus[points])))


def relative_sd(record_s: float, tau_s: float) -> float:
    """The relative 1σ of an overlapping Allan deviation at ``tau_s`` from a record of
    ``record_s`` (IEEE Std 952, annex C)."""
    return 1.0 / math.sqrt(2.0 * max(record_s / tau_s - 1.0, 1e-12))


def characterize(values: np.ndarray, rate_hz: float,
                 uncertainty: float = DEFAULT_UNCERTAINTY) -> dict:
    """One axis of a bench log (samples in SI at ``rate_hz``): its Allan curve (``taus_s``,
    ``allan_deviation``, and its CONFIDENCE interval ``allan_low``, ``allan_high``),
    ``noise_density_m_s2_per_rthz``, ``bias_random_walk_m_s2_per_rts`` (or None),
    ``bias_instability_m_s2`` at ``bias_instability_tau_s`` with ``bias_instability_status``
    (the curve's minimum, an upper bound, or not resolved: None;
    ``bias_instability_is_upper_bound``), ``record_length_s``
    and ``record_length_needed_s`` for the relative ``uncertainty`` at that τ, or at the next
    octave's where the record does not resolve it (module docstring)."""
    taus, deviations = allan_deviation(values, rate_hz)
    record = len(values) / rate_hz
    known = np.array([relative_sd(record, tau) <= BOUND_SD for tau in taus])
    value: float | None = None
    status, tau = UNRESOLVED, 2.0 * float(taus[-1])
    if known.any():
        last = int(np.flatnonzero(known)[-1])
        lowest = int(np.argmin(deviations[:last + 1]))
        tau, value = float(taus[lowest]), float(deviations[lowest]) / FLICKER_FACTOR
        status = BOUND if lowest == last else RESOLVED
        if status == BOUND:  # still falling where the record knows the curve
            value *= 1.0 + BOUND_SIGMAS * relative_sd(record, tau)
    low, high = confidence_interval(taus, deviations, len(values), rate_hz)
    return {"taus_s": taus, "allan_deviation": deviations, "allan_low": low,
            "allan_high": high, "noise_density_m_s2_per_rthz": noise_density(taus, deviations),
            "bias_random_walk_m_s2_per_rts": bias_random_walk(taus, deviations, known),
            "bias_instability_m_s2": value, "bias_instability_tau_s": tau,
            "bias_instability_status": status,
            "bias_instability_is_upper_bound": status == BOUND,
            "record_length_s": record,
            "record_length_needed_s": tau * (1.0 + 1.0 / (2.0 * uncertainty**2))}
