"""A built, calibrated unit accepted against the sheet it was bought against (issue 40
item 2): each line meets, fails, or cannot tell at a stated confidence, and the unit's own
certified worst-case rate error over the sheet's envelope.

What calibration leaves of an accelerometer's axis and position is the estimate's own error
(the unit file carries the estimates): for the axis a two-dimensional normal of 1σ
``misalignment_rad_sd`` per direction across it, whose length at confidence c is ``σ·√(−2
ln(1 − c))`` (Rayleigh); for the position a three-dimensional one of 1σ
``position_error_m_sd``, ``σ·√χ²₃(c)`` (Maxwell). A line **meets** where the largest such
quantile over the accelerometers is within the sheet's limit, **fails** where even the (1 −
c) quantile of some accelerometer exceeds it, and otherwise **cannot tell**: then the 1σ
must shrink by the quantile over the limit, which a static phase (for ε) or a rotating one
(for η) that many times squared longer gives. Where the positions were not estimated, or
were estimated with no reference rate (the array's overall size then taken as nominal,
outside their σ), η cannot be told. The noise line is the recording's own (the readings'
spread at rest, as a one-sided density). The bias and scale-factor lines hold over
temperature and life, which one recording at one temperature does not show: they cannot be
told from it (unless the calibration's own error alone already exceeds them: fails); the
cross-axis error is in the estimated axes (the ε line). The certified bound is the joint
grade's worst case (:func:`gfimu_design.derivation.joint_allocation.worst_case_of`) of the
unit's calibrated array over the sheet's envelope, its ε and η the quantiles above (the
sheet's η where none is known), its noise the measured one, its other lines the sheet's.
"""

from __future__ import annotations

import math

import numpy as np

MEETS, FAILS, UNKNOWN = "meets", "fails", "cannot tell"
DEFAULT_CONFIDENCE = 0.95


def quantile(sigma: float, dof: int, confidence: float) -> float:
    """The ``confidence`` quantile of the length of a ``dof``-dimensional normal error of
    1σ ``sigma`` per dimension (1: half-normal, 2: Rayleigh, 3: Maxwell)."""
    from scipy import stats

    return float(sigma * math.sqrt(stats.chi2.ppf(confidence, dof)))


def _judged(sigmas, limit: float, dof: int, confidence: float, longer: str) -> dict:
    """One line judged from each accelerometer's 1σ (module docstring)."""
    high = max(quantile(s, dof, confidence) for s in sigmas)
    low = max(quantile(s, dof, 1.0 - confidence) for s in sigmas)
    if high <= limit:
        return {"verdict": MEETS, "estimate_si": high, "how": ""}
    if low > limit:
        return {"verdict": FAILS, "estimate_si": low, "how": ""}
    factor = (high / limit) ** 2
    return {"verdict": UNKNOWN, "estimate_si": high,
            "how": f"{longer} {factor:.2g}× longer would decide (1σ down by "
                   f"{math.sqrt(factor):.2g}×)"}


def _position_line(calibration: dict, limit: float, confidence: float) -> dict:
    """The η line: judged from the positions' σ, or cannot tell where they were not
    estimated or where the array's overall size was taken as nominal (no reference rate:
    their σ leaves that size out)."""
    sigmas = calibration.get("position_error_m_sd", [])
    if not (sigmas and all(isinstance(s, (int, float)) for s in sigmas)):
        return {"verdict": UNKNOWN, "estimate_si": None,
                "how": "positions not estimated: a rotating phase that fits a rigid body (a "
                       "rate table) would decide"}
    if not all(calibration.get("position_size_from_recording", [1.0])):
        return {"verdict": UNKNOWN, "estimate_si": None,
                "how": "the array's overall size was not in the recording (no reference "
                       "rate): a rotating phase with gyroscopes or a rate table would decide"}
    return _judged(sigmas, limit, 3, confidence, "a rotating phase")


def line_verdicts(calibration: dict, sheet: dict, noise_density: float,
                  confidence: float) -> list[dict]:
    """Every line of ``sheet`` (a requirement record's ``sheet``, key -> SI limit) judged
    against the unit's ``calibration`` (:mod:`gfimu_design.io.unit_files`) and its measured
    ``noise_density`` (module docstring)."""
    lines = []
    for key, limit in sheet.items():
        if key == "misalignment_tol_rad":
            found = _judged(calibration["misalignment_rad_sd"], limit, 2, confidence,
                            "a static phase")
        elif key == "position_tol_m":
            found = _position_line(calibration, limit, confidence)
        elif key == "noise_density_m_s2_per_rthz" and not math.isfinite(noise_density):
            found = {"verdict": UNKNOWN, "estimate_si": None,
                     "how": "the unit file holds no noise density (calibrate it again)"}
        elif key == "noise_density_m_s2_per_rthz":
            found = {"verdict": MEETS if noise_density <= limit else FAILS,
                     "estimate_si": noise_density, "how": ""}
        elif key in ("bias_m_s2", "scale_factor"):
            sigmas = calibration[f"{key}_sd"]
            found = {**_judged(sigmas, limit, 1, confidence, "a static phase"),
                     "how": "over temperature and life: not in one recording at one "
                            "temperature (the part's datasheet, or a thermal test)"}
            if found["verdict"] != FAILS:
                found["verdict"] = UNKNOWN
        else:
            found = {"verdict": UNKNOWN, "estimate_si": None,
                     "how": "in the estimated axes (ε)" if key == "cross_axis" else
                            "not in the recording: the part's datasheet"}
        lines.append({"key": key, "limit_si": limit, **found})
    return lines


def certified(designs, sheet: dict, lines: list[dict]):
    """The unit's certified worst case (search, witness) over ``designs`` (its calibrated
    array, the sheet's envelope) with ε, η and noise as judged (module docstring)."""
    from ..physics.joint_worst_case import GAIN_NAMES
    from .joint_allocation import worst_case_of
    from .tolerances import TOLERANCE_KEYS

    judged = {line["key"]: line["estimate_si"] for line in lines}
    t = []
    for name in GAIN_NAMES:
        key = TOLERANCE_KEYS[name]
        measured = judged.get(key) if name in ("misalignment", "position",
                                                "noise_density") else None
        t.append(measured if measured is not None else sheet[key])
    return worst_case_of(designs, np.array(t, dtype=float))


FROM_RECORDING = ("misalignment_tol_rad", "position_tol_m", "noise_density_m_s2_per_rthz")
"""The lines a recording of the unit decides; the others are the parts' (their datasheets'),
taken as the sheet's in the certified bound."""


def verdict(lines: list[dict], upper: float, attained: float, rate_error: float) -> str:
    """The unit's verdict: rejected where a line fails or a legal unit like it (the
    witness) exceeds Δω*; accepted where every line the recording decides meets and the
    certified bound is within Δω*; else cannot tell."""
    if attained > rate_error or any(line["verdict"] == FAILS for line in lines):
        return "rejected"
    decided = all(line["verdict"] == MEETS for line in lines if line["key"] in FROM_RECORDING)
    return "accepted" if decided and upper <= rate_error else "cannot tell"
