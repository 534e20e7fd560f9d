"""Accelerometer layouts: the built-in ones from the literature, and arrays read from files.

Built-in layouts at lever arm v (every accelerometer at most v from O):

``six``
    The paper's six-unit of Fig. 2: e = ±X, ±Y, ±Z, p_i = v·e_i (radial).
``cube``
    Chen, Lee and DeBra (1994): six accelerometers at the face centres of a cube, sensing
    along face diagonals (orthogonal to their radius). It observes ω̇ but none of the
    squares ω_j²: the rate needs integration, so it is refused where a rate is asked.
``nine``
    Constructed here: Fig. 2's six plus three radial accelerometers on the diagonals
    (X+Y)/√2, (X+Z)/√2, (Y+Z)/√2. All nine are radial, so ω̇ never enters their readings,
    and they determine W0 and all six products ω_jω_k: ω (up to a global sign) without
    integration.
``tetrahedron``
    Four triads (X, Y, Z) at the vertices of a regular tetrahedron: twelve accelerometers
    that observe all twelve unknowns of (1).

A file gives any array of n ≥ 6 accelerometers. TOML::

    [array]
    name = "my unit"                  # optional
    positions = [["100 mm", "0 mm", "0 mm"], …]   # strings with units, or numbers in m
    axes = [[1, 0, 0], …]             # unit vectors; or instead:
    # lambda = ["90 deg", …]  and  mu = ["0 deg", …]   (the paper's angles)

CSV: a header and one row per accelerometer, with columns ``x_m, y_m, z_m`` and either
``ex, ey, ez`` or ``lambda_rad, mu_rad``.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .array import AccelerometerArray, axes_from_angles, six_axis
from .errors import InputError
from .estimator import UNKNOWNS, LeastSquaresEstimator
from .units import ANGLE, LENGTH, RATIO, parse_quantity
from .validation import positive

MIN_ACCELEROMETERS = 6
COINCIDENT_ATOL = 1e-12


def cube(lever_arm: float) -> AccelerometerArray:
    """Chen, Lee and DeBra (1994): face centres of a cube, axes along face diagonals."""
    v, s = positive(lever_arm, "lever_arm"), np.sqrt(0.5)
    positions = v * np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1],
                              [0, 0, -1]], dtype=float)
    axes = np.array([[0, s, s], [0, s, -s], [s, 0, s], [-s, 0, s], [s, s, 0], [s, -s, 0]])
    return AccelerometerArray(positions, axes)


def nine(lever_arm: float) -> AccelerometerArray:
    """Fig. 2's six plus three radial accelerometers on the diagonals X+Y, X+Z, Y+Z."""
    v, s = positive(lever_arm, "lever_arm"), np.sqrt(0.5)
    axes = np.vstack([six_axis(1.0).axes, [[s, s, 0], [s, 0, s], [0, s, s]]])
    return AccelerometerArray(v * axes, axes)


def tetrahedron(lever_arm: float) -> AccelerometerArray:
    """Four triads at the vertices of a regular tetrahedron of circumradius v."""
    v = positive(lever_arm, "lever_arm")
    vertices = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3.0)
    return AccelerometerArray(v * np.repeat(vertices, 3, axis=0), np.tile(np.eye(3), (4, 1)))


LAYOUTS = {"six": six_axis, "cube": cube, "nine": nine, "tetrahedron": tetrahedron}


def layout(name: str, lever_arm: float = 1.0) -> AccelerometerArray:
    """A built-in layout by name, at lever arm ``lever_arm`` (m)."""
    if name not in LAYOUTS:
        raise InputError("layout", f"one of {', '.join(LAYOUTS)}", name)
    return LAYOUTS[name](lever_arm)


def check_array(array: AccelerometerArray) -> AccelerometerArray:
    """``array`` if it can be used at all: n ≥ 6 and no two accelerometers coincide."""
    n = array.size
    if n < MIN_ACCELEROMETERS:
        raise InputError("array", f"at least {MIN_ACCELEROMETERS} accelerometers (three for "
                                  "the specific force and three for the squares ω_j²)",
                         f"{n} accelerometers")
    for i in range(n):
        for j in range(i + 1, n):
            if np.allclose(array.positions[i], array.positions[j], atol=COINCIDENT_ATOL) and \
                    np.allclose(array.axes[i], array.axes[j], atol=COINCIDENT_ATOL):
                raise InputError("array", "accelerometers with distinct positions or axes",
                                 f"accelerometers {i + 1} and {j + 1} coincide")
    return array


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


def _vectors(rows, kind, field: str) -> np.ndarray:
    try:
        values = [[parse_quantity(x, kind, field) for x in row] for row in rows]
        array = np.array(values, dtype=float)
    except (TypeError, ValueError) as err:
        if isinstance(err, InputError):
            raise
        raise InputError(field, "a list of [x, y, z] rows", rows) from None
    if array.ndim != 2 or array.shape[1] != 3:
        raise InputError(field, "a list of [x, y, z] rows", f"shape {array.shape}")
    return array


def load_array(path: str | Path) -> AccelerometerArray:
    """An array from a TOML or CSV file (module docstring), checked."""
    path = Path(path)
    if path.suffix.lower() == ".csv":
        return check_array(_from_csv(path))
    from .spec import load_toml

    config = load_toml(path).get("array")
    where = f"{path}: array"
    if not isinstance(config, dict) or "positions" not in config:
        raise InputError("array", "an [array] table with positions", where=where)
    try:
        positions = _vectors(config["positions"], LENGTH, "array.positions")
        if "axes" in config:
            axes = _vectors(config["axes"], RATIO, "array.axes")
        elif "lambda" in config and "mu" in config:
            lam = np.array([parse_quantity(x, ANGLE, "array.lambda") for x in config["lambda"]])
            mu = np.array([parse_quantity(x, ANGLE, "array.mu") for x in config["mu"]])
            axes = axes_from_angles(lam, mu)
        else:
            raise InputError("array", "axes, or lambda and mu")
        return check_array(AccelerometerArray(positions, axes))
    except InputError as err:
        raise err.at(f"{path}: {err.field}") from None


def _from_csv(path: Path) -> AccelerometerArray:
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            rows = list(csv.DictReader(handle))
    except OSError as err:
        raise InputError("array", "a readable CSV file", str(err), str(path)) from None
    if not rows:
        raise InputError("array", "a CSV header and one row per accelerometer", where=str(path))
    columns = set(rows[0])
    try:
        positions = np.array([[float(r[c]) for c in ("x_m", "y_m", "z_m")] for r in rows])
        if {"ex", "ey", "ez"} <= columns:
            axes = np.array([[float(r[c]) for c in ("ex", "ey", "ez")] for r in rows])
        elif {"lambda_rad", "mu_rad"} <= columns:
            axes = axes_from_angles([float(r["lambda_rad"]) for r in rows],
                                    [float(r["mu_rad"]) for r in rows])
        else:
            raise KeyError("ex, ey, ez (or lambda_rad, mu_rad)")
    except KeyError as missing:
        raise InputError("array", f"columns x_m, y_m, z_m and {missing.args[0]}",
                         where=str(path)) from None
    except (TypeError, ValueError):
        raise InputError("array", "numbers in every column", where=str(path)) from None
    try:
        return AccelerometerArray(positions, axes)
    except InputError as err:
        raise err.at(f"{path}: {err.field}") from None



def describe(array: AccelerometerArray, envelope, bound: str = "tight"):
    """What a geometry observes and how it errs, at its own size in ``envelope``.

    Returns a summary (accelerometers, rank, condition, estimable and unobservable unknowns,
    the first-order rate-error gains ``Δω_j·|ω_j|/ΔA`` and the largest times v, i.e. the k
    of (3)) and one row per accelerometer (position, axis, angles, F∥, F⊥ and the
    coefficients c_ε, c_η of the installation bound ``bound``: paper or tight).
    """
    from .installation import installation_terms
    from .sensor import force_projections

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


def compare(names, lever_arm: float, envelope, accel_error: float, omega_min: float,
            rate_error: float, relative_error: float = 0.5):
    """Built-in layouts at equal size: observability, rate-error coefficient k, Ω_minmin for
    ``accel_error`` (with (6) generalised: sqrt(k·ΔA/(r·v))), the budget (7) each needs for
    ω*, Δω*, the tight installation coefficients, and the cost of the default allocation."""
    import pandas as pd

    from .allocation import allocate
    from .designs import Designs

    rows = []
    for name in names:
        array = layout(name, lever_arm)
        summary, per_unit = describe(array, envelope)
        row = {"layout": name, "accelerometers": array.size, "rank": summary["rank"],
               "condition": summary["condition"], "observes_rate": summary["observes_rate"],
               "observes_signs": summary["observes_signs"],
               "misalignment_coeff_m_s2_per_rad":
                   max(r["misalignment_coeff_m_s2_per_rad"] for r in per_unit),
               "position_coeff_per_s2": per_unit[0]["position_coeff_per_s2"],
               "lever_arm_m": lever_arm}
        if summary["observes_rate"]:
            k = summary["rate_error_coefficient"]
            designs = Designs(lever_arm, omega_min, rate_error, envelope.specific_force,
                              envelope.omega_max, envelope.angular_accel, convention="exact",
                              bound="tight", layout=array.layout())
            allocation = allocate(designs).iloc[0]
            row.update({"rate_error_coefficient": k,
                        "omega_minmin_rad_s": float(np.sqrt(k * accel_error
                                                            / (relative_error * lever_arm))),
                        "accel_error_budget_m_s2": float(designs.budget()[0]),
                        "status": allocation.status, "cost": allocation.cost})
        else:
            row.update({"status": "not observable: " + summary["unobserved"]})
        rows.append(row)
    columns = ["layout", "accelerometers", "rank", "condition", "observes_rate",
               "observes_signs", "rate_error_coefficient", "omega_minmin_rad_s",
               "accel_error_budget_m_s2", "misalignment_coeff_m_s2_per_rad",
               "position_coeff_per_s2", "status", "cost", "lever_arm_m"]
    return pd.DataFrame(rows, columns=columns)
