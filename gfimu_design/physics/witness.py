"""A witness: one legal imperfect unit in one motion state, replayable by anyone.

At a state, the error pattern that moves the estimate of ω_j² furthest one way puts every
error of every accelerometer at a corner of its box, signed like the estimator's gain and
like the term's first-order sensitivity (:func:`corner_errors`; the joint worst case of
:mod:`gfimu_design.physics.joint_worst_case` is its first-order value). The witness is that
imperfect array (positions within η of nominal, each axis tilted by ε from nominal — the
residual misalignment is a cone of half-angle ε, the same for every axis) with the sensor's
own errors of each reading at that state (the cross-axis vector orthogonal to the real axis,
as a reader replaying it finds it), and the rate error it gives through the exact readings
(1) and the nominal array's estimator (:func:`replay`); :func:`illegal` says where a unit
leaves the sheet's box.

The witness is a JSON object (a contract): ``omega_rad_s`` [3], ``specific_force_m_s2`` [3],
``angular_accel_rad_s2`` [3], ``positions_m`` [n][3], ``axes`` [n][3], ``reading_errors_m_s2``
[n], ``component``, ``rate_error_rad_s``; to replay without the design, the nominal
``nominal_positions_m`` and ``nominal_axes``; and, to check it is legal, the sheet's
``tolerances`` (``bias_m_s2``, ``scale_factor``, ``cross_axis``, ``noise_k_sigma_m_s2``,
``misalignment_tol_rad``: the largest angle between real and nominal axis, ``position_tol_m``).
"""

from __future__ import annotations

import math

import numpy as np

from .array import AccelerometerArray, tilted_axes
from .estimator import SQUARES, LeastSquaresEstimator
from .readings import Motion, force_gradient, specific_force_at

WITNESS_KEYS = ("omega_rad_s", "specific_force_m_s2", "angular_accel_rad_s2", "positions_m",
                "axes", "reading_errors_m_s2", "component", "rate_error_rad_s")
"""The keys of a witness that a replay needs (the contract)."""


def unit(vectors):
    """``vectors`` (..., 3) scaled to unit length (zero where they are zero)."""
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > 0)


def corner_errors(array: AccelerometerArray, tolerances: dict, noise_sigma: float,
                  sigmas: float, motion: Motion, signs: np.ndarray) -> dict:
    """Per state (N) and accelerometer (n), every error at its tolerance, signed so that its
    first-order change of the reading has the sign ``signs`` (N, n).

    ``tolerances`` by name (bias, scale_factor, cross_axis, misalignment, position; SI);
    noise at ``sigmas``·``noise_sigma``. Keys: dp (position errors), tilt (tilt vectors ⊥ e,
    of angle ε, along ±a⊥), bias, scale, cross (⊥ the real axis), noise."""
    t = tolerances
    p, e = array.positions, array.axes
    force = specific_force_at(motion, p)
    along = np.sum(force * e, -1)
    toward = signs[..., None] * across(force, e)
    tilt = t["misalignment"] * toward
    return {"dp": signs[..., None] * t["position"] * unit(force_gradient(motion, e)),
            "tilt": tilt, "bias": signs * t["bias"],
            "scale": signs * t["scale_factor"] * np.sign(along),
            "cross": t["cross_axis"] * unit(orthogonal(toward, tilted_axes(e, tilt))),
            "noise": signs * sigmas * noise_sigma}


ACROSS_RTOL = 1e-12
"""A part of a vector across an axis below this fraction of the vector is rounding: its
direction is noise, and may lie along the axis."""


def across(vectors, axes):
    """Unit vectors ⊥ the unit ``axes`` (both (..., 3)): the direction of the part of
    ``vectors`` across them where it stands above rounding (ACROSS_RTOL of |vectors|); else a
    fixed direction across the axis (where a⊥ = 0 a tilt changes the reading at second order
    only, the same way in every direction)."""
    part = orthogonal(vectors, axes)
    size = np.linalg.norm(part, axis=-1, keepdims=True)
    other = np.eye(3)[np.argmin(np.abs(axes), axis=-1)]  # the basis vector least along e
    fallback = unit(orthogonal(other, axes))
    scale = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.where(size > ACROSS_RTOL * scale, part / np.where(size > 0, size, 1.0),
                    fallback)


def orthogonal(vectors, axes):
    """The part of ``vectors`` orthogonal to the unit ``axes`` (both (..., 3))."""
    return vectors - np.sum(vectors * axes, -1, keepdims=True) * axes


def imperfect_readings(array: AccelerometerArray, motion: Motion, errors: dict):
    """The real unit (positions moved by dp, axes tilted by tilt) and its readings (N, n):
    exact (1) at its real positions and axes, plus the sensor's own errors (bias, scale
    factor, cross-axis on the force at the real position, noise). Returns (real array, exact
    readings, sensor errors)."""
    real = array.installed(errors["dp"], errors["tilt"])
    force = specific_force_at(motion, real.positions)
    exact = np.sum(force * real.axes, -1)
    sensor = (errors["bias"] + errors["scale"] * exact + np.sum(errors["cross"] * force, -1)
              + errors["noise"])
    return real, exact, sensor


def make_witness(array: AccelerometerArray, tolerances: dict, noise_sigma: float,
                 sigmas: float, state, component: int) -> dict:
    """The witness at ``state`` (specific force, ω, ω̇; (3,) each) for ``component``: of the
    two corner patterns (lowering and raising the estimate of ω_j²), the one that gives the
    larger rate error."""
    motion = Motion(*(np.asarray(x, dtype=float)[None, :] for x in state))
    gains = LeastSquaresEstimator.for_array(array).rows[SQUARES][component]
    found = []
    for direction in (-1.0, 1.0):
        signs = direction * np.where(gains >= 0, 1.0, -1.0)[None, :]
        errors = corner_errors(array, tolerances, noise_sigma, sigmas, motion, signs)
        found.append(unit_witness(array, errors, motion, component,
                                  witness_tolerances(tolerances, sigmas * noise_sigma)))
    return max(found, key=lambda w: w["rate_error_rad_s"])


def unit_witness(array: AccelerometerArray, errors: dict, motion: Motion, component: int,
                 box: dict) -> dict:
    """The witness of one imperfect unit of ``array`` (``errors`` of one unit, with its
    noise, as :func:`imperfect_readings` takes them) at one state ``motion`` for
    ``component``, legal for the sheet ``box`` (WITNESS_TOLERANCE_KEYS)."""
    real, _, sensor = imperfect_readings(array, motion, errors)
    witness = {"omega_rad_s": motion.omega[0].tolist(),
               "specific_force_m_s2": motion.specific_force[0].tolist(),
               "angular_accel_rad_s2": motion.angular_accel[0].tolist(),
               "positions_m": real.positions[0].tolist(), "axes": real.axes[0].tolist(),
               "reading_errors_m_s2": sensor[0].tolist(), "component": int(component),
               "nominal_positions_m": array.positions.tolist(),
               "nominal_axes": array.axes.tolist(), "tolerances": box}
    witness["rate_error_rad_s"] = replay(witness)
    return witness


WITNESS_TOLERANCE_KEYS = ("bias_m_s2", "scale_factor", "cross_axis", "noise_k_sigma_m_s2",
                  "misalignment_tol_rad", "position_tol_m")
"""The keys of a witness's ``tolerances`` (the sheet's box, SI; the contract)."""


MAX_MAGNITUDE = 1e100
"""The largest |number| a witness may hold: the replay multiplies three of them (ω²·r), and
a product past the doubles' range would be an overflow, not a rate error."""


def _numbers(value, shape: tuple) -> bool:
    """Whether ``value`` is finite numbers (no booleans, none beyond MAX_MAGNITUDE) of
    ``shape`` (-1: any length ≥ 1)."""
    def scalar(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) \
            and abs(x) <= MAX_MAGNITUDE
    if not shape:
        return scalar(value)
    return (isinstance(value, list) and (shape[0] == -1 and len(value) >= 1
                                         or len(value) == shape[0])
            and all(_numbers(item, shape[1:]) for item in value))


AXIS_LENGTH_TOL = 1e-6
"""How far from 1 a witness's axis may be in length and still be a direction (a JSON file's
rounding); a zero or half-length axis is a malformed file (exit 2), not an illegal unit."""


def contract_problems(witness) -> list[str]:
    """What makes ``witness`` not a witness of the contract (module docstring): a missing
    key, or a value not of its shape (finite numbers, at most MAX_MAGNITUDE; ``component``
    0, 1 or 2; axes of unit length)."""
    if not isinstance(witness, dict):
        return ["a JSON object"]
    missing = [key for key in (*WITNESS_KEYS, "nominal_positions_m", "nominal_axes")
               if key not in witness]
    if missing:
        return [f"the keys {', '.join(missing)}"]
    n = len(witness["positions_m"]) if isinstance(witness["positions_m"], list) else 0
    shapes = {"omega_rad_s": (3,), "specific_force_m_s2": (3,), "angular_accel_rad_s2": (3,),
              "positions_m": (-1, 3), "axes": (n, 3), "nominal_positions_m": (n, 3),
              "nominal_axes": (n, 3), "reading_errors_m_s2": (n,), "rate_error_rad_s": ()}
    found = [f"{key} as {'×'.join('n' if d == -1 else str(d) for d in shape) or 'a'} finite "
             f"number{'s' if shape else ''} (each at most {MAX_MAGNITUDE:g})"
             for key, shape in shapes.items()
             if not _numbers(witness[key], shape)]
    if witness["component"] not in (0, 1, 2) or isinstance(witness["component"], bool) \
            or not isinstance(witness["component"], int):
        found.append("component 0, 1 or 2 (the rate component, x, y or z)")
    found += [f"{key} of unit vectors (a direction has length 1, to {AXIS_LENGTH_TOL:g})"
              for key in ("axes", "nominal_axes") if _numbers(witness[key], shapes[key])
              and not np.allclose(np.linalg.norm(np.asarray(witness[key], dtype=float),
                                                 axis=-1), 1.0, rtol=0.0, atol=AXIS_LENGTH_TOL)]
    return found


def witness_tolerances(tolerances: dict, noise_k_sigma: float) -> dict:
    """The sheet's box as a witness records it (WITNESS_TOLERANCE_KEYS)."""
    t = tolerances
    return dict(zip(WITNESS_TOLERANCE_KEYS, (t["bias"], t["scale_factor"], t["cross_axis"],
                                     noise_k_sigma, t["misalignment"], t["position"])))


LEGAL_RTOL = 1e-9
"""How far past the box a witness may be and still be legal: its numbers are JSON doubles
(17 digits), and recomputing a(p*) in another order moves them by about 1e-15."""


def illegal(witness: dict) -> list[str]:
    """Where the witness's unit leaves its sheet's box (``tolerances``), one text per
    accelerometer and line (empty: legal): a position more than η from nominal, an axis
    tilted more than ε from nominal (the angle between them, whatever its direction), a
    reading error beyond ``b + s·|a*·e*| + c·|a*⊥| + kσ`` at the real position and axis."""
    t = witness["tolerances"]
    nominal_p = np.asarray(witness["nominal_positions_m"], dtype=float)
    nominal_e = np.asarray(witness["nominal_axes"], dtype=float)
    positions = np.asarray(witness["positions_m"], dtype=float)
    axes = np.asarray(witness["axes"], dtype=float)
    motion = Motion(*(np.asarray(witness[key], dtype=float)[None, :] for key in
                      ("specific_force_m_s2", "omega_rad_s", "angular_accel_rad_s2")))
    force = specific_force_at(motion, positions)[0]
    along = np.abs(np.sum(force * axes, -1))
    across = np.linalg.norm(orthogonal(force, axes), axis=-1)
    checks = {
        "position": (np.linalg.norm(positions - nominal_p, axis=-1), t["position_tol_m"]),
        "misalignment": (np.arctan2(np.linalg.norm(np.cross(nominal_e, axes), axis=-1),
                                    np.sum(nominal_e * axes, -1)), t["misalignment_tol_rad"]),
        "axis length": (np.abs(np.linalg.norm(axes, axis=-1) - 1.0), 1e-12),
        "reading error": (np.abs(np.asarray(witness["reading_errors_m_s2"], dtype=float)),
                          t["bias_m_s2"] + t["scale_factor"] * along
                          + t["cross_axis"] * across + t["noise_k_sigma_m_s2"]),
    }
    found = []
    for line, (value, limit) in checks.items():
        limit = np.broadcast_to(limit, value.shape)
        for i in np.flatnonzero(value > limit * (1.0 + LEGAL_RTOL) + LEGAL_RTOL * 1e-6):
            found.append(f"accelerometer {i + 1}: {line} {value[i]:.6g} beyond {limit[i]:.6g}")
    return found


def replay(witness: dict, nominal: AccelerometerArray | None = None) -> float:
    """The rate error |ω̂_j − |ω_j|| (rad/s) of a witness: exact readings (1) of its
    imperfect array at its state plus its reading errors, through the estimator of the
    nominal array (``nominal``, or the witness's own nominal keys)."""
    if nominal is None:
        nominal = AccelerometerArray(witness["nominal_positions_m"], witness["nominal_axes"])
    motion = Motion(*(np.asarray(witness[key], dtype=float)[None, :] for key in
                      ("specific_force_m_s2", "omega_rad_s", "angular_accel_rad_s2")))
    positions = np.asarray(witness["positions_m"], dtype=float)
    axes = np.asarray(witness["axes"], dtype=float)
    readings = (np.sum(specific_force_at(motion, positions) * axes, -1)[0]
                + np.asarray(witness["reading_errors_m_s2"], dtype=float))
    squares = LeastSquaresEstimator.for_array(nominal).rows[SQUARES] @ readings
    j = int(witness["component"])
    return abs(math.sqrt(max(squares[j], 0.0)) - abs(float(motion.omega[0, j])))
