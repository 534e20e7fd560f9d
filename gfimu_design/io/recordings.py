"""A built unit's recording (a CSV, plain or gzip: a time column first, in s, then one column
per accelerometer in m/s² and, optionally, per gyroscope in rad/s), read for
:mod:`gfimu_design.derivation.self_calibration` and checked: every column the unit file
names is there and numeric, time rises with no gap longer than GAP_FACTOR sampling periods,
and no accelerometer sits at a rail (saturated)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError

GAP_FACTOR = 5.0
RAIL_FRACTION = 1e-3
"""An accelerometer whose largest |reading| repeats in more than this fraction of the samples
(and at least 10 times) sits at a rail: its saturated samples would bend the fit."""


def _table(path: Path):
    import pandas as pd

    if not path.is_file():
        raise InputError("recording", "a CSV file (plain or .gz)", where=str(path))
    try:
        return pd.read_csv(path, low_memory=False)
    except (OSError, ValueError, UnicodeDecodeError, EOFError) as err:
        raise InputError("recording", "a CSV file (plain or .gz) with a header row",
                         where=str(path), note=str(err).splitlines()[0][:120]) from None


def _numbers(table, columns, path) -> np.ndarray:
    import pandas as pd

    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise InputError("recording", f"a column {missing[0]!r} (the unit file names it)",
                         where=str(path), note=f"{len(missing)} named columns missing")
    values = table[list(columns)].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError("recording", "finite numbers", f"data row {row + 1}: "
                         f"{table[columns[col]].iloc[row]!r}", f"{path}: column {columns[col]!r}")
    return values


def _check_time(t: np.ndarray, path) -> None:
    if len(t) < 100:
        raise InputError("recording", "at least 100 samples", len(t), str(path))
    steps = np.diff(t)
    if not np.all(steps > 0):
        raise InputError("recording", "a time column (first) that rises", where=str(path),
                         note=f"it does not at data row {int(np.argmin(steps > 0)) + 2}")
    period = float(np.median(steps))
    gaps = np.flatnonzero(steps > GAP_FACTOR * period)
    if gaps.size:
        at = gaps[0]
        raise InputError("recording", f"no clock gap longer than {GAP_FACTOR:g} sampling "
                                      "periods", where=str(path),
                         note=f"{steps[at]:.3g} s without samples after t = {t[at]:.6g} s")


def _check_rails(values: np.ndarray, columns, path) -> None:
    for j, name in enumerate(columns):
        top = np.max(np.abs(values[:, j]))
        count = int(np.sum(np.abs(values[:, j]) == top))
        if top > 0 and count >= 10 and count > RAIL_FRACTION * len(values):
            raise InputError("recording", f"accelerometer {name!r} off its rail",
                             where=str(path),
                             note=f"{count} samples sit at ±{top:.6g} m/s² (saturated)")


def read_recording(path: str | Path, unit) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(time (T,), accelerometer readings (T, n), gyroscope readings (T, m) or None) of the
    recording at ``path`` for ``unit`` (io.unit_files.Unit), checked (module docstring)."""
    path = Path(path)
    table = _table(path)
    if table.shape[1] < 2:
        raise InputError("recording", "a time column and one column per accelerometer",
                         where=str(path))
    t = _numbers(table, [table.columns[0]], path)[:, 0]
    _check_time(t, path)
    readings = _numbers(table, unit.columns, path)
    _check_rails(readings, unit.columns, path)
    gyro = _numbers(table, unit.gyro_columns, path) if unit.gyro_columns else None
    return t, readings, gyro
