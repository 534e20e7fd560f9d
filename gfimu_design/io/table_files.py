"""Tables written to files: a stream of DataFrames into one CSV, atomically."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import pandas as pd


def write_csv(tables: Iterable[pd.DataFrame], csv_path: str | Path) -> int:
    """Write ``tables`` (one header, their rows in order) to ``csv_path`` as they come,
    through a temporary file beside it that replaces the path only once all is written;
    returns the number of rows."""
    path = Path(csv_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    rows = 0
    try:
        with temporary.open("w", encoding="utf-8", newline="") as handle:
            for index, table in enumerate(tables):
                table.to_csv(handle, header=index == 0, index=False)
                rows += len(table)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    return rows
