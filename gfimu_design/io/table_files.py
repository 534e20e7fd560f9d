"""Tables written to files: a stream of DataFrames into one CSV, atomically, only where
:mod:`gfimu_design.io.output_paths` allows."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import pandas as pd

from .output_paths import atomic_output, check_table_file


def write_csv(tables: Iterable[pd.DataFrame], csv_path: str | Path, header_start: str) -> int:
    """Write ``tables`` (one header, their rows in order) to ``csv_path`` as they come,
    through a temporary file beside it that replaces the path only once all is written;
    returns the number of rows. ``csv_path`` must be new, empty or a CSV whose header starts
    with ``header_start`` (one this tool wrote); else InputError, before any table is made."""
    path = check_table_file(csv_path, header_start)
    rows = 0
    with atomic_output(path, folder=False,
                       recheck=lambda target: check_table_file(target, header_start)) as file, \
            file.open("w", encoding="utf-8", newline="") as handle:
        for index, table in enumerate(tables):
            table.to_csv(handle, header=index == 0, index=False)
            rows += len(table)
    return rows
