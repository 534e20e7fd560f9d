"""The angular rate from a built unit's accelerometers alone, sample by sample (issue 40
item 3), beside its gyroscopes and beside what the tool predicts.

Each sample's readings, corrected by the unit's calibration (``(y − b)/s``, where the unit
file carries it), go through the tool's least-squares estimator of (1) for the unit's array
(:class:`gfimu_design.physics.estimator.LeastSquaresEstimator`): the products ω_jω_k, hence
|ω_j| with relative signs. The predicted 1σ of each |ω_j| is the readings' noise σ_a (their
spread in the recording's still poses) carried through the estimator's row g_j of ω_j²:
``σ(ω_j²) = σ_a·‖g_j‖₂`` and ``σ(|ω_j|) = σ(ω_j²)/(2|ω_j|)``, the first order of the square
root (capped at ``√σ(ω_j²)`` near zero rate, where ω_j² itself is lost in the noise). The
comparison with the gyroscopes is of magnitudes |ω_j| (the estimator's sign is relative),
on the rotating samples (|ω| above ROTATING_RATE_RAD_S) where no gyroscope saturates; where
they saturate, the accelerometers go on.

Beside it, the **rigid-body fit** (:mod:`.rigid_motion`): each sample's ω and ω̇ by
nonlinear least squares on (1) with its structure (six unknowns, not the estimator's nine
free products), and its own band: the covariance of the fit with the readings' noise taken
as that sample's residual (``σ̂² = RSS/(n − 9)``, n − 3 equations left by the projector less
six unknowns) — what the tool can say of a sample when the readings do not fit the model to
their noise at rest.
"""

from __future__ import annotations

import numpy as np

from ..physics.estimator import SQUARES, LeastSquaresEstimator
from .rigid_motion import rigid_rates
from .self_calibration import ROTATING_RATE_RAD_S, reference_rate, still_runs

BAND_SIGMAS = 3.0


def corrected(readings: np.ndarray, calibration: dict) -> np.ndarray:
    """Readings (T, n) corrected by a calibration's ``bias_m_s2`` and ``scale_factor``
    (per accelerometer; none: as read)."""
    bias = np.asarray(calibration.get("bias_m_s2", 0.0), dtype=float)
    scale = np.asarray(calibration.get("scale_factor", 1.0), dtype=float)
    return (readings - bias) / scale


def noise_sigma(readings: np.ndarray, runs: list[slice]) -> float:
    """The readings' per-sample noise: the median over accelerometers and still poses
    ``runs`` of their standard deviation (m/s²)."""
    if not runs:
        return float("nan")
    return float(np.median([readings[run].std(axis=0) for run in runs]))


def compared(omega: np.ndarray, rate: np.ndarray, sigma: np.ndarray,
             saturated: np.ndarray, prefix: str = "") -> dict:
    """The rates from the accelerometers against the gyroscopes' on the rotating samples
    below saturation: how many, the error's median and 95th percentile, the fraction inside
    the predicted BAND_SIGMAS band; and where a gyroscope saturates, how often and the median
    rate the accelerometers give there (each key after ``prefix``, the counts without)."""
    used = ~saturated & (np.linalg.norm(rate, axis=1) > ROTATING_RATE_RAD_S)
    error = np.abs(np.abs(omega) - np.abs(rate))[used]
    counts = {} if prefix else {"compared_samples": int(np.sum(used)),
                                "saturated_samples": int(np.sum(saturated))}
    figures = {
        "error_median_rad_s": float(np.median(error)) if error.size else None,
        "error_p95_rad_s": float(np.percentile(error, 95)) if error.size else None,
        "inside_band_fraction": float(np.mean(error <= BAND_SIGMAS * sigma[used]))
        if error.size else None,
        "median_rate_while_saturated_rad_s": float(
            np.median(np.linalg.norm(omega[saturated], axis=1)))
        if np.any(saturated) else None}
    return {**counts, **{prefix + key: value for key, value in figures.items()}}


def array_rates(t, readings, unit, gyro, calibration: dict) -> dict:
    """The rates of a recording (module docstring): ``omega`` (T, 3) from the accelerometers,
    ``reference`` (T, 3) or None, ``sigma`` (T, 3) predicted, ``saturated`` (T,) or None,
    the rigid-body fit's ``rigid_omega``, ``rigid_sigma`` (its own band) and
    ``rigid_residual`` (T,), and ``summary``: the noise taken, the fit's median residual
    and, with gyroscopes, :func:`compared` for each (the fit's keys begun ``rigid_``)."""
    estimator = LeastSquaresEstimator.for_array(unit.array)
    a = corrected(readings, calibration)
    _, omega = estimator.estimate(a)
    rate = saturated = None
    if gyro is not None:
        rate, saturated = reference_rate(gyro, unit.gyro_axes, unit.gyro_range_rad_s)
    runs = still_runs(t, a, rate)
    sigma_a = noise_sigma(a, runs)
    squares = sigma_a * np.linalg.norm(estimator.rows[SQUARES], axis=1)
    sigma = np.minimum(squares / (2 * np.maximum(np.abs(omega), 1e-12)), np.sqrt(squares))
    moving = np.ones(len(t), dtype=bool)
    for run in runs:
        moving[run] = False
    rigid = rigid_fit(a, unit.array, moving)
    summary: dict = {"samples": len(t), "noise_sigma_m_s2": sigma_a,
                     "rigid_residual_median_m_s2": float(np.nanmedian(rigid["residual"]))
                     if np.any(np.isfinite(rigid["residual"])) else None}
    if rate is not None and saturated is not None:
        summary.update(compared(omega, rate, sigma, saturated))
        summary.update(compared(rigid["omega"], rate, rigid["sigma"], saturated, "rigid_"))
    return {"omega": omega, "reference": rate, "sigma": sigma, "saturated": saturated,
            "rigid_omega": rigid["omega"], "rigid_sigma": rigid["sigma"],
            "rigid_residual": rigid["residual"], "summary": summary}


def rigid_fit(readings: np.ndarray, array, moving: np.ndarray) -> dict:
    """The rigid-body fit of the ``moving`` samples (those of no still pose) of corrected
    ``readings`` (T, n) of ``array`` with each sample's own band (module docstring):
    ``omega``, ``sigma`` (T, 3), ``residual`` (T,, rms, m/s²); NaN at the other samples (at
    rest ω is not determined)."""
    n = array.size
    found = rigid_rates(readings[moving], array.axes, array.positions, 1.0)
    own_noise = found["residual_rms_m_s2"] * np.sqrt(n / (n - 9))
    out = {"omega": np.full((len(readings), 3), np.nan),
           "sigma": np.full((len(readings), 3), np.nan), "residual": np.full(len(readings),
                                                                             np.nan)}
    out["omega"][moving] = found["omega"]
    out["sigma"][moving] = found["sigma"] * own_noise[:, None]
    out["residual"][moving] = found["residual_rms_m_s2"]
    return out
