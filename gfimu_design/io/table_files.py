"""Tables written to files: a stream of table chunks into one CSV or Parquet file, atomically,
only where :mod:`gfimu_design.io.output_paths` allows.

A chunk is encoded where it is made (:func:`encode`, in a worker) and the parent only
appends the encoded chunks, in order, as they come (benchmarks/run.py compares it with pandas
formatting every chunk in the parent). Local workers put a CSV chunk in a file of a
temporary folder beside the output (:func:`chunk_folder`), which the parent appends in the
kernel (``os.copy_file_range``): the bytes are copied twice, not five times through a pipe.
Floats read back bit-identical from either format (shortest round-trip digits in CSV).
The CSV is Arrow's dialect: one header line of the column names, text values quoted,
booleans ``true``/``false``, NaN as an empty field.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import InputError
from .output_paths import atomic_output, check_table_file, discard, temporary_beside

FORMATS = {".csv": "csv", ".parquet": "parquet"}


@dataclass(frozen=True)
class Encoded:
    """One chunk of a table ready to be appended: its columns, rows and payload (CSV bytes
    without a header, or the path of a file holding them, or an Arrow table for Parquet)."""

    columns: tuple[str, ...]
    rows: int
    payload: Any  # bytes | Path | pyarrow.Table


def table_format(path: str | Path) -> str:
    """``csv`` or ``parquet`` by the file's suffix, or InputError."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise InputError("out", f"a file name ending in {' or '.join(FORMATS)}", str(path),
                         "--out")
    return FORMATS[suffix]


@contextlib.contextmanager
def chunk_folder(path: str | Path, local_workers: bool, workers_done=None):
    """A temporary folder beside the CSV ``path`` for :func:`encode` to put chunks in, where
    the chunks are made by worker processes of this machine (``local_workers``), removed in
    any case — after ``workers_done()`` (the executor's close) where given: a run stopped by
    SIGTERM lets each worker finish its chunk, and one written while the folder was being
    removed would keep it; None otherwise (Parquet, the chunks made here or on a cluster)."""
    if not local_workers or table_format(path) != "csv":
        yield None
        return
    folder = temporary_beside(Path(path), folder=True)
    try:
        yield folder
    finally:
        try:
            if workers_done is not None:
                workers_done()
        finally:
            discard(folder)


def encode(table: pd.DataFrame, fmt: str, folder: Path | None = None) -> Encoded:
    """``table`` encoded for a file of format ``fmt`` (run where the table is made); a CSV
    chunk is put in a new file of ``folder`` where one is given (:func:`chunk_folder`)."""
    import pyarrow as pa

    pa.set_memory_pool(_memory_pool())  # in the process that encodes (a worker)
    arrow = pa.Table.from_pandas(table, preserve_index=False, nthreads=1)  # one per worker
    if fmt == "parquet":
        return Encoded(tuple(table.columns), len(table), arrow)
    import pyarrow.csv as arrow_csv

    sink = pa.BufferOutputStream()
    arrow_csv.write_csv(arrow, sink, arrow_csv.WriteOptions(include_header=False))
    data = sink.getvalue()
    if folder is None:
        return Encoded(tuple(table.columns), len(table), data.to_pybytes())
    handle, name = tempfile.mkstemp(suffix=".csv", dir=folder)
    with os.fdopen(handle, "wb") as part:
        part.write(data)
    return Encoded(tuple(table.columns), len(table), Path(name))


def _memory_pool():
    """jemalloc where Arrow has it: it returns a chunk's memory, where Arrow's default pool
    here (mimalloc) keeps it (measured peak of a 10^7-point sweep on 2 processes: 555 MiB
    against 741 MiB)."""
    import pyarrow as pa

    try:
        return pa.jemalloc_memory_pool()
    except NotImplementedError:
        return pa.system_memory_pool()


def write_table(chunks: Iterable[Encoded], path: str | Path, header_start: str) -> int:
    """Append encoded ``chunks`` in order to ``path`` (CSV or Parquet by its suffix) as they
    come, through a temporary file beside it that replaces the path only once all is
    written; returns the number of rows. ``path`` must be new, empty or a table whose columns
    start as ``header_start`` says (one this tool wrote); else InputError, before any chunk
    is made."""
    fmt = table_format(path)
    path = check_table_file(path, header_start)
    with atomic_output(path, folder=False,
                       recheck=lambda target: check_table_file(target, header_start)) as file:
        return (_write_parquet if fmt == "parquet" else _write_csv)(chunks, file)


def _write_csv(chunks: Iterable[Encoded], file: Path) -> int:
    rows = 0
    with file.open("wb") as handle:
        for index, chunk in enumerate(chunks):
            if index == 0:
                handle.write((",".join(chunk.columns) + "\n").encode())
            if isinstance(chunk.payload, Path):
                _append(handle, chunk.payload)
            else:
                handle.write(chunk.payload)
            rows += chunk.rows
    return rows


def _append(handle, part: Path) -> None:
    """Append the file ``part`` to the open file ``handle`` (in the kernel where it can) and
    remove it."""
    handle.flush()
    start = os.lseek(handle.fileno(), 0, os.SEEK_CUR)  # the kernel's offset, which it moves
    with part.open("rb") as source:
        try:
            left = os.fstat(source.fileno()).st_size
            while left > 0:
                copied = os.copy_file_range(source.fileno(), handle.fileno(), left)
                if copied == 0:
                    break
                left -= copied
        except (AttributeError, OSError):  # no copy_file_range here, or not between these
            handle.seek(start)  # drop what a failed copy may have written
            handle.truncate()
            source.seek(0)
            shutil.copyfileobj(source, handle)
    part.unlink()


def _text_columns(arrow) -> list[str]:
    """The columns worth a dictionary in Parquet: the text ones (a status repeats; a float
    rarely does, and its dictionary cost the parent more than half its time)."""
    import pyarrow as pa

    return [field.name for field in arrow.schema
            if pa.types.is_string(field.type) or pa.types.is_large_string(field.type)]


def _write_parquet(chunks: Iterable[Encoded], file: Path) -> int:
    import pyarrow.parquet as parquet

    rows, writer = 0, None
    try:
        for chunk in chunks:
            if writer is None:
                writer = parquet.ParquetWriter(file, chunk.payload.schema,
                                               use_dictionary=_text_columns(chunk.payload))
            writer.write_table(chunk.payload.cast(writer.schema))  # a row group per chunk
            rows += chunk.rows
    finally:
        if writer is not None:
            writer.close()
    return rows
