"""Accelerometer arrays read from files (TOML or CSV), checked as the built-in ones are.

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
import io
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..physics.array import AccelerometerArray, axes_from_angles
from ..physics.observability import check_array
from .output_paths import atomic_output, check_table_file
from .toml_files import key_line, load_toml, read_text
from .units import ANGLE, LENGTH, RATIO, parse_quantity

MAX_ACCELEROMETERS = 1000
MAX_DISTANCE_M = 1e3
"""The farthest an accelerometer may be from the array's centre (the lever arm's ceiling,
io.fields): past it a position is a typing slip (a unit left out)."""
KEYS = ("name", "positions", "axes", "lambda", "mu", "columns", "gyroscopes", "calibration")
"""The keys of ``[array]``; the last three are a built unit's (:mod:`.unit_files`). Any other
is refused, naming it: a misspelt ``gyroscope`` or ``lamda`` is never silently left out."""
ARRAY_HEADER = "# gfimu-design array file"
"""The first line of an array file the tool writes (``optimise-layout --out``): a file that
starts otherwise is the user's, and is never replaced."""


def _vectors(rows, kind, field: str) -> np.ndarray:
    if not isinstance(rows, list) or not 0 < len(rows) <= MAX_ACCELEROMETERS:
        raise InputError(field, f"a list of 1 to {MAX_ACCELEROMETERS} [x, y, z] rows", rows)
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
        return _checked(_from_csv(path), f"{path}: positions")
    config = load_toml(path).get("array")
    where = f"{path}: array"
    if not isinstance(config, dict) or "positions" not in config:
        raise InputError("array", "an [array] table with positions", where=where)
    for key in config:
        if key not in KEYS:
            line = key_line(path, f"array.{key}")
            raise InputError(f"array.{key}", f"a key among {', '.join(KEYS)}", key,
                             f"{path}:{line}: array.{key}" if line else f"{where}.{key}")
    try:
        positions = _vectors(config["positions"], LENGTH, "array.positions")
        if "axes" in config:
            axes = _vectors(config["axes"], RATIO, "array.axes")
        elif "lambda" in config and "mu" in config:
            lam, mu = (_angles(config[name], f"array.{name}", len(positions))
                       for name in ("lambda", "mu"))
            axes = axes_from_angles(lam, mu)
        else:
            raise InputError("array", "axes, or lambda and mu")
        return _checked(AccelerometerArray(positions, axes), f"{path}: array.positions")
    except InputError as err:
        raise err.at(f"{path}: {err.field}") from None


def _checked(array: AccelerometerArray, where: str) -> AccelerometerArray:
    """``array`` checked: no coordinate beyond MAX_DISTANCE_M, and the rate observable
    (physics.observability.check_array)."""
    far = float(np.max(np.abs(array.positions)))  # a coordinate: its square may overflow
    if far > MAX_DISTANCE_M:
        raise InputError("array.positions", f"coordinates within {MAX_DISTANCE_M:g} m of the "
                                            "centre (is their unit right?)", f"{far:.3g} m",
                         where)
    return check_array(array)


def _angles(raw, field: str, count: int) -> np.ndarray:
    """A list of ``count`` angles (one per position), or InputError naming ``field``."""
    if not isinstance(raw, list) or len(raw) != count:
        raise InputError(field, f"a list of {count} angles, one per position", raw)
    return np.array([parse_quantity(x, ANGLE, field) for x in raw])


def _from_csv(path: Path) -> AccelerometerArray:
    text = read_text(path, "CSV")
    header = text.partition("\n")[0]
    if ";" in header and "," not in header:
        raise InputError("array", "comma-separated values (this file separates them with ';')",
                         where=str(path))
    rows = list(csv.DictReader(io.StringIO(text, newline="")))
    if not rows or len(rows) > MAX_ACCELEROMETERS:
        raise InputError("array", f"a CSV header and one row per accelerometer (at most "
                                  f"{MAX_ACCELEROMETERS})", f"{len(rows)} rows", str(path))
    columns = set(rows[0])
    try:
        positions = np.array([[float(r[c]) for c in ("x_m", "y_m", "z_m")] for r in rows])
        if {"ex", "ey", "ez"} <= columns:
            axes = np.array([[float(r[c]) for c in ("ex", "ey", "ez")] for r in rows])
        elif {"lambda_rad", "mu_rad"} <= columns:
            axes = axes_from_angles(np.array([float(r["lambda_rad"]) for r in rows]),
                                    np.array([float(r["mu_rad"]) for r in rows]))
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


def array_text(array: AccelerometerArray, name: str, notes: list[str]) -> str:
    """An array file (TOML) of ``array`` that :func:`load_array` reads back exactly: positions
    in m and unit axes at full precision, ``notes`` as comment lines under ARRAY_HEADER."""
    lines = [ARRAY_HEADER, *(f"# {note}" for note in notes), "[array]",
             f"name = {_toml_string(name)}", "positions = ["]
    lines += [f"  [{', '.join(repr(float(x)) for x in row)}]," for row in array.positions]
    lines += ["]", "axes = ["]
    lines += [f"  [{', '.join(repr(float(x)) for x in row)}]," for row in array.axes]
    return "\n".join([*lines, "]", ""])


def _toml_string(text: str) -> str:
    """A TOML basic string of ``text`` (quotes and backslashes escaped, no control
    characters)."""
    clean = "".join(c for c in text if c.isprintable())
    return '"' + clean.replace("\\", "\\\\").replace('"', '\\"') + '"'


def check_array_file(path: str | Path, option: str = "--out") -> Path:
    """``path`` if an array file may be written there: new, empty, or one this tool wrote
    (its first line ARRAY_HEADER); else InputError, before any work."""
    return check_table_file(path, ARRAY_HEADER, option)


def write_array(text: str, path: str | Path, option: str = "--out") -> Path:
    """Write an array file's ``text`` to ``path`` atomically (checked again just before it
    replaces anything: a file the user put there meanwhile is kept)."""
    target = check_array_file(path, option)
    with atomic_output(target, folder=False,
                       recheck=lambda t: check_array_file(t, option)) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return target
