"""A built unit as a file: an array file (:mod:`gfimu_design.io.array_files`) that also names
the recording's column of each accelerometer and, optionally, the reference gyroscopes, and
that ``calibrate --out`` writes back with the calibrated positions and axes. TOML::

    [array]
    positions = [["-9.45 mm", "9.45 mm", "1 mm"], …]
    axes = [[1, 0, 0], …]
    columns = ["imu1_ax_m_s2", …]        # one per accelerometer, in the recording (m/s²)

    [array.gyroscopes]                   # optional: the reference rate
    columns = ["imu1_gx_rad_s", …]       # rad/s
    axes = [[1, 0, 0], …]                # each gyroscope's axis, in the array's frame
    range = "2000 deg/s"                 # where they saturate: samples there are left out

    [array.calibration]                  # written by calibrate --out, per accelerometer:
    bias_m_s2 = […]                      # the corrections, (reading − bias)/scale_factor,
    scale_factor = […]
    misalignment_rad_sd = […]            # and what remains of each line, its 1σ
    position_error_m_sd = […]            # ("unknown" where the recording cannot tell)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..physics.array import AccelerometerArray
from .array_files import ARRAY_HEADER, _vectors, load_array
from .output_paths import atomic_output
from .toml_files import load_toml
from .units import ANGULAR_RATE, RATIO, parse_quantity


@dataclass(frozen=True)
class Unit:
    """A built unit's nominal array, its accelerometers' columns and its gyroscopes'."""

    array: AccelerometerArray
    columns: tuple[str, ...]
    gyro_columns: tuple[str, ...] = ()
    gyro_axes: np.ndarray | None = None
    gyro_range_rad_s: float = np.inf
    calibration: dict | None = None
    """What ``calibrate --out`` wrote under ``[array.calibration]`` (key -> a value per
    accelerometer; None for a unit never calibrated)."""


def _names(raw, field: str, count: int | None) -> tuple[str, ...]:
    if not (isinstance(raw, list) and all(isinstance(x, str) and x for x in raw)
            and (count is None or len(raw) == count) and len(set(raw)) == len(raw)):
        expected = f"{count} distinct column names" if count else "distinct column names"
        raise InputError(field, f"a list of {expected}", raw)
    return tuple(raw)


CORRECTIONS = ("bias_m_s2", "scale_factor")
"""The calibration lines that correct a reading, ``(y − bias)/scale``: each a list of one
finite number per accelerometer (a positive one for the scale factor)."""


def _calibration(raw, count: int) -> dict | None:
    """``[array.calibration]`` checked where it corrects readings; None where absent."""
    if raw is None:
        return None
    if not isinstance(raw, dict):
        raise InputError("array.calibration", "a table of lists, one value per accelerometer",
                         raw)
    for key in CORRECTIONS:
        values = raw.get(key)
        ok = (isinstance(values, list) and len(values) == count
              and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                      and np.isfinite(v) for v in values))
        if not ok or (key == "scale_factor" and min(values or [0.0]) <= 0):
            raise InputError(f"array.calibration.{key}", f"{count} finite numbers"
                             + (", each positive" if key == "scale_factor" else ""), values)
    return raw


def load_unit(path: str | Path) -> Unit:
    """The unit of an array file with ``columns`` (module docstring), checked."""
    array = load_array(path)
    config = load_toml(Path(path))["array"]
    try:
        if "columns" not in config:
            raise InputError("array.columns", "the recording's column of each accelerometer "
                                              "(a list, one per position)")
        columns = _names(config["columns"], "array.columns", array.size)
        calibration = _calibration(config.get("calibration"), array.size)
        gyros = config.get("gyroscopes")
        if gyros is None:
            return Unit(array, columns, calibration=calibration)
        if not isinstance(gyros, dict) or set(gyros) - {"columns", "axes", "range"}:
            raise InputError("array.gyroscopes", "a table of columns, axes and range",
                             ", ".join(gyros) if isinstance(gyros, dict) else gyros)
        gyro_columns = _names(gyros.get("columns"), "array.gyroscopes.columns", None)
        axes = _vectors(gyros.get("axes"), RATIO, "array.gyroscopes.axes")
        if len(axes) != len(gyro_columns) or len(axes) < 3:
            raise InputError("array.gyroscopes.axes", f"one axis per column ({len(gyro_columns)}"
                                                      ", at least 3)", len(axes))
        if np.linalg.matrix_rank(axes) < 3:
            raise InputError("array.gyroscopes.axes", "axes that span three dimensions")
        top = gyros.get("range")
        top = parse_quantity(top, ANGULAR_RATE, "array.gyroscopes.range") if top else np.inf
        return Unit(array, columns, gyro_columns,
                    axes / np.linalg.norm(axes, axis=1, keepdims=True), top, calibration)
    except InputError as err:
        raise err.at(f"{path}: {err.field}") from None


def _rows(values, digits: int = 12) -> str:
    return "[" + ",\n  ".join("[" + ", ".join(f"{x:.{digits}g}" for x in row) + "]"
                              for row in values) + "]"


def unit_text(unit: Unit, name: str, positions: np.ndarray, axes: np.ndarray,
              calibration: dict[str, list[float]]) -> str:
    """The calibrated unit as an array file: its ``positions`` (m) and ``axes``, the columns
    and gyroscopes of ``unit``, and ``calibration`` (key -> a value per accelerometer)."""
    import json

    lines = [ARRAY_HEADER + " (calibrate --out): the unit's estimated positions and axes", "",
             "[array]", f"name = {json.dumps(name, ensure_ascii=False)}",
             f"positions = {_rows(positions)}", f"axes = {_rows(axes)}",
             f"columns = {json.dumps(list(unit.columns))}"]
    if unit.gyro_columns:
        lines += ["", "[array.gyroscopes]", f"columns = {json.dumps(list(unit.gyro_columns))}",
                  f"axes = {_rows(unit.gyro_axes)}"]
        if np.isfinite(unit.gyro_range_rad_s):
            lines.append(f'range = "{unit.gyro_range_rad_s:.12g} rad/s"')
    lines += ["", "[array.calibration]"]
    lines += [f"{key} = {json.dumps([None if v is None else float(v) for v in values])}"
              .replace("null", '"unknown"') for key, values in calibration.items()]
    return "\n".join(lines) + "\n"


def write_unit(path: str | Path, text: str) -> Path:
    """Write a unit file where the rules allow (new, empty, or one this tool wrote)."""
    from .output_paths import check_table_file

    target = check_table_file(path, ARRAY_HEADER)
    with atomic_output(target, folder=False, recheck=lambda p: check_table_file(
            p, ARRAY_HEADER)) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return target
