"""What a tolerance analyst reads beside a yield: each tolerance's contribution to the
failures, Cpk of the rate error over units, parts per million out of spec and the yield
curve (yield against Δω*) of a sheet, from units whose worst cases were searched
(:mod:`.yield_allocation`)."""

from __future__ import annotations

import numpy as np

from ..physics.unit_worst_case import unit_forms, worst_state
from .tolerances import TOLERANCES

ERROR_OF = {"bias": "bias", "scale_factor": "scale", "cross_axis": "cross",
            "misalignment": "tilt", "position": "dp"}
"""The static error of each tolerance (noise_density: the k·σ noise, of worst sign)."""
CURVE_POINTS = 41


def contributions(check, model, units, noise_k_sigma: float) -> list[dict]:
    """Each tolerance's share of the change of ω_j² that puts ``units`` (indices) at their
    worst: per unit and tolerance, the change its errors alone give at the unit's worst
    state, signed the way the worst goes, over the sum of them (shares sum to 1, up to the
    second-order products of errors); averaged over the units and ranked."""
    shares = np.zeros((len(units), len(TOLERANCES)))
    for row, unit in enumerate(units):
        state, _ = worst_state(check.forms, check.worst, unit, model.envelope)
        j, sign = int(check.worst.component[unit]), 1.0 if check.worst.raising[unit] else -1.0
        parts: list[float] = []
        for name in TOLERANCES:
            if name == "noise_density":
                parts.append(noise_k_sigma * float(np.sum(model.weights[j])))
                continue
            alone = {key: np.zeros_like(value[unit:unit + 1])
                     for key, value in check.errors.items()}
            alone[ERROR_OF[name]] = check.errors[ERROR_OF[name]][unit:unit + 1]
            forms = unit_forms(model.array, alone, model.envelope, 0.0)
            w0, omega, alpha = state
            change = (forms.force_gain[0, j] @ w0 + forms.accel_gain[0, j] @ alpha
                      + omega @ forms.quadratic[0, j] @ omega + forms.offset[0, j])
            parts.append(sign * float(change))
        shares[row] = np.array(parts) / np.sum(parts)
    mean = shares.mean(axis=0)
    order = np.argsort(-mean)
    return [{"tolerance": TOLERANCES[index], "share": float(mean[index])} for index in order]


def cpk(values: np.ndarray, rate_error: float) -> float:
    """Cpk of the units' worst rate errors against the upper limit Δω* (one-sided: the rate
    error has no lower limit): (Δω* − mean)/(3·std)."""
    spread = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
    return (rate_error - float(np.mean(values))) / (3.0 * spread) if spread > 0 else np.inf


def yield_curve(uppers: np.ndarray, rate_error: float) -> dict:
    """The fraction of units proved to meet each Δω on a grid from the best unit's bound to
    1.5·Δω* (or the worst unit's, if larger): ``rate_error_rad_s`` and ``yield``."""
    top = max(1.5 * rate_error, float(np.max(uppers)))
    grid = np.linspace(float(np.min(uppers)), top, CURVE_POINTS)
    ordered = np.sort(uppers)
    meeting = np.searchsorted(ordered, grid, side="right") / len(ordered)
    return {"rate_error_rad_s": grid.tolist(), "yield": meeting.tolist()}
