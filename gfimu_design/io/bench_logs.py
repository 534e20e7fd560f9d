"""Bench logs: CSV files of an accelerometer's readings at rest, read into SI.

The first column is the time in seconds (``t``, ``time``; a unit in its header, ``time
[ms]``, is read); every other column is one axis, in m/s² unless its header names a unit
(``x [mg]``, ``ay (g)``, ``z [m/s^2]``). Samples must be evenly spaced (each step within
STEP_RTOL of the median) and at least MIN_SAMPLES long. Refused, naming the file and the
column: a log that is not a regular file (a folder, a pipe, a device), a bracket left open
(``x [mg`` is not read as m/s²), two columns that name one axis (``x [g]``, ``x [mg]``),
an axis that never changes (a stuck channel has no noise to read) or reads beyond any
accelerometer (MAX_READING_M_S2), and a log without a header row.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .toml_files import read_bytes
from .units import ACCELERATION, Kind, parse_quantity

TIME = Kind("a time", (0, 1, 0), "s", "'s' or 'ms'")
HEADER = re.compile(r"^\s*(?P<name>[^\[\(]*?)\s*(?:[\[\(](?P<unit>[^\]\)]*)[\]\)])?\s*$")
STEP_RTOL = 0.01
MIN_SAMPLES = 64
MAX_READING_M_S2 = 1e6
"""Largest |reading| taken (about 100,000 g, above any accelerometer's range): a larger one
is a wrong unit or a corrupt log, and its square would overflow the Allan variance."""
MIN_SPREAD_M_S2 = 1e-9
"""Smallest spread of an axis's readings taken (0.1 ng, far below any part's resolution): a
narrower one is a stuck channel, whose Allan deviation would underflow to nothing."""


@dataclass(frozen=True)
class BenchLog:
    """A bench log: its rate (Hz) and each axis's samples (SI), by column name."""

    path: str
    rate_hz: float
    axes: dict[str, np.ndarray]

    @property
    def samples(self) -> int:
        """Samples per axis."""
        return len(next(iter(self.axes.values())))


def _unit(header: str, kind: Kind, default: str, where: str) -> tuple[str, float]:
    """The column's name and the SI value of one of its units (from ``name [unit]``)."""
    match = HEADER.match(header)
    expected = f"a column header 'name [unit]' with a unit of {kind.name} ({kind.examples})"
    if match is None:  # a bracket left open, or text after the unit
        raise InputError("log", expected, header, where, note="its brackets do not close")
    name, unit = match["name"], match["unit"]
    try:
        return name or header, parse_quantity(f"1 {unit.strip() or default}" if unit else
                                              f"1 {default}", kind, where)
    except InputError:
        raise InputError("log", expected, header, where) from None


def _number(text: str) -> bool:
    """Whether ``text`` reads as a number (a header cell that is data, not a name)."""
    try:
        float(text)
    except ValueError:
        return False
    return True


def _readings(values: np.ndarray, at: str) -> np.ndarray:
    """An axis's readings in m/s², or InputError where they are beyond any accelerometer
    (MAX_READING_M_S2) or do not vary (MIN_SPREAD_M_S2)."""
    top = int(np.argmax(np.abs(values)))
    if abs(values[top]) > MAX_READING_M_S2:
        raise InputError("log", f"readings of at most {MAX_READING_M_S2:g} m/s² (about "
                                "100,000 g; is the unit in the header right?)",
                         f"row {top + 2}: {values[top]:.6g} m/s²", at)
    if np.ptp(values) < MIN_SPREAD_M_S2:
        raise InputError("log", "an axis whose readings vary (a constant or stuck channel has "
                                "no noise to read)", f"a spread of {np.ptp(values):.3g} m/s²", at)
    return values


def read_log(path: str | Path) -> BenchLog:
    """The bench log at ``path`` (module docstring), or InputError naming the file and the
    column or row that is wrong."""
    import pandas as pd

    where = str(path)
    data = read_bytes(Path(path), "bench-log CSV")
    try:
        frame = pd.read_csv(io.BytesIO(data))
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError) as err:
        raise InputError("log", "a CSV file (a header row, then numbers)", where=where,
                         note=" ".join(str(err).split())) from None
    if frame.shape[1] < 2:
        raise InputError("log", "a time column and at least one axis column", where=where)
    if all(_number(str(column)) for column in frame.columns):
        raise InputError("log", "a header row naming the columns (its first row holds only "
                                "numbers)", ",".join(map(str, frame.columns)), where)
    columns = list(frame.columns)
    _, time_unit = _unit(str(columns[0]), TIME, "s", f"{where}: column {columns[0]!r}")
    values = {}
    for column in columns:
        numbers = pd.to_numeric(frame[column], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(numbers))
        if bad.size:
            raise InputError("log", "a number in every row",
                             f"row {bad[0] + 2}: {frame[column].iloc[bad[0]]!r}",
                             f"{where}: column {column!r}")
        values[column] = numbers
    time = values.pop(columns[0]) * time_unit
    if len(time) < MIN_SAMPLES:
        raise InputError("log", f"at least {MIN_SAMPLES} samples", len(time), where)
    steps = np.diff(time)
    step = float(np.median(steps))
    if not step > 0 or np.any(np.abs(steps - step) > STEP_RTOL * step):
        row = int(np.argmax(np.abs(steps - step))) + 3
        raise InputError("log", "evenly spaced times (each step within "
                         f"{STEP_RTOL:.0%} of the median {step:.6g} s)", f"row {row}",
                         f"{where}: column {columns[0]!r}")
    axes = {}
    for column, numbers in values.items():
        at = f"{where}: column {column!r}"
        name, unit = _unit(str(column), ACCELERATION, "m/s^2", at)
        if name in axes:
            raise InputError("log", "one column per axis (another column names the same "
                                    "axis, in another unit)", name, at)
        axes[name] = _readings(numbers * unit, at)
    return BenchLog(where, 1.0 / step, axes)
