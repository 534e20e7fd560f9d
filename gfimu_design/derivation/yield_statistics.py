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
    units = np.asarray(units)
    worst = check.worst
    states = [worst_state(check.forms, worst, unit, model.envelope)[0] for unit in units]
    w0, omega, alpha = (np.array([state[part] for state in states]) for part in range(3))
    j, rows = worst.component[units], np.arange(len(units))
    sign = np.where(worst.raising[units], 1.0, -1.0)
    parts = np.empty((len(units), len(TOLERANCES)))
    for column, name in enumerate(TOLERANCES):
        if name == "noise_density":
            parts[:, column] = noise_k_sigma * np.sum(model.weights[j], -1)
            continue
        alone = {key: np.zeros_like(value[units]) for key, value in check.errors.items()}
        alone[ERROR_OF[name]] = check.errors[ERROR_OF[name]][units]
        forms = unit_forms(model.array, alone, model.envelope, 0.0)
        quadratic = forms.quadratic[rows, j]
        change = (np.sum(forms.force_gain[rows, j] * w0, -1)
                  + np.sum(forms.accel_gain[rows, j] * alpha, -1)
                  + np.einsum("ui,uij,uj->u", omega, quadratic, omega) + forms.offset[rows, j])
        parts[:, column] = sign * change
    mean = (parts / np.sum(parts, -1, keepdims=True)).mean(axis=0)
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
