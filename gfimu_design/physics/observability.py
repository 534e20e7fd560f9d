"""What an array's geometry observes, and how it errs: the least-squares view of (1).

:func:`check_array` refuses arrays that cannot be used at all, :func:`rate_estimator` those
that do not give the rate without integration (saying what they cannot observe), and
:func:`describe` summarises rank, conditioning, the first-order rate-error gains (the k of
(3)) and each accelerometer's F∥, F⊥ and installation coefficients.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .array import AccelerometerArray
from .estimator import UNKNOWNS, LeastSquaresEstimator
from .installation import installation_terms
from .sensor import force_projections

MIN_ACCELEROMETERS = 6
COINCIDENT_ATOL = 1e-12
COINCIDENT_RTOL = 1e-5


def check_array(array: AccelerometerArray) -> AccelerometerArray:
    """``array`` if it can be used at all: n ≥ 6 and no two accelerometers coincide."""
    n = array.size
    if n < MIN_ACCELEROMETERS:
        raise InputError("array", f"at least {MIN_ACCELEROMETERS} accelerometers (three for "
                                  "the specific force and three for the squares ω_j²)",
                         f"{n} accelerometers")
    same = _close_pairs(array.positions) & _close_pairs(array.axes)
    pairs = np.argwhere(np.triu(same, 1))
    if pairs.size:
        i, j = pairs[0]
        raise InputError("array", "accelerometers with distinct positions or axes",
                         f"accelerometers {i + 1} and {j + 1} coincide")
    return array


def _close_pairs(vectors: np.ndarray) -> np.ndarray:
    """(n, n): whether vectors i and j agree as ``np.allclose(i, j, atol=COINCIDENT_ATOL)``
    does (its default relative tolerance too), for every pair at once."""
    gap = np.abs(vectors[:, None] - vectors[None])
    return np.all(gap <= COINCIDENT_ATOL + COINCIDENT_RTOL * np.abs(vectors[None]), -1)


def rate_estimator(array: AccelerometerArray) -> LeastSquaresEstimator:
    """The least-squares estimator of ``array``, or InputError saying what it cannot observe
    when the squares ω_j² (the rate, without integration) are not all estimable."""
    estimator = LeastSquaresEstimator.for_array(check_array(array))
    if not estimator.observes_rate:
        missing = [name for name, ok in zip(UNKNOWNS, estimator.estimable) if not ok]
        raise InputError("array", "a geometry that observes ω_x², ω_y² and ω_z² (the rate "
                                  "without integrating ω̇)",
                         f"rank {estimator.rank} of 12; not observable: {', '.join(missing)}")
    return estimator


def describe(array: AccelerometerArray, envelope, bound: str = "tight"):
    """What a geometry observes and how it errs, at its own size in ``envelope``.

    Returns a summary (accelerometers, rank, condition, estimable and unobservable unknowns,
    the first-order rate-error gains ``Δω_j·|ω_j|/ΔA`` and the largest times v, i.e. the k
    of (3)) and one row per accelerometer (position, axis, angles, F∥, F⊥ and the
    coefficients c_ε, c_η of the installation bound ``bound``: paper or tight).
    """
    if bound not in ("paper", "tight"):
        raise InputError("bound", "paper or tight (per accelerometer)", bound)
    check_array(array)
    estimator = LeastSquaresEstimator.for_array(array)
    v, shape = array.lever_arm, array.layout()
    summary = {"accelerometers": array.size, "lever_arm_m": v, "rank": estimator.rank,
               "condition": estimator.condition,
               "observed": ", ".join(n for n, ok in zip(UNKNOWNS, estimator.estimable) if ok),
               "unobserved": ", ".join(n for n, ok in zip(UNKNOWNS, estimator.estimable)
                                       if not ok) or "nothing",
               "observes_rate": estimator.observes_rate,
               "observes_signs": estimator.observes_signs, "bound": bound}
    if estimator.observes_rate:
        gains = estimator.rate_error_gains()
        summary.update({"rate_error_gain_x_per_m": gains[0], "rate_error_gain_y_per_m": gains[1],
                        "rate_error_gain_z_per_m": gains[2],
                        "rate_error_coefficient": float(np.max(gains)) * v})
    parallel, orthogonal = force_projections(shape, envelope, each=True)
    position = float(installation_terms(shape, envelope, bound)["position"].at(v))
    radius = np.linalg.norm(shape.positions, axis=1)
    if bound == "tight":  # √2·F⊥ of each accelerometer
        misalignment = np.sqrt(2.0) * orthogonal.at(v)
    else:  # (10) with |p_i| for v
        misalignment = np.sqrt(2.0) * (envelope.specific_force + v * radius * (
            2 * envelope.omega_max**2 + envelope.angular_accel))
    lam, mu = array.angles()
    rows = [{"accelerometer": i + 1, "x_m": array.positions[i, 0], "y_m": array.positions[i, 1],
             "z_m": array.positions[i, 2], "ex": array.axes[i, 0], "ey": array.axes[i, 1],
             "ez": array.axes[i, 2], "lambda_rad": lam[i], "mu_rad": mu[i],
             "force_parallel_m_s2": float(parallel.at(v)[i]),
             "force_orthogonal_m_s2": float(orthogonal.at(v)[i]),
             "misalignment_coeff_m_s2_per_rad": float(misalignment[i]),
             "position_coeff_per_s2": position} for i in range(array.size)]
    return summary, rows
