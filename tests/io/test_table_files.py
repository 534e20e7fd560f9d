"""Tables streamed to one CSV or Parquet file: one header, rows in order, values read back
bit-identical, and on a failure the previous file left whole with no temporary beside it."""

import numpy as np
import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.sweep import sweep_grid
from gfimu_design.errors import InputError
from gfimu_design.io import design_input, table_files
from gfimu_design.io.table_files import chunk_folder, encode, write_table

TABLES = [pd.DataFrame({"a_m": [1.0, 2.5e-9], "b": ["x", "y, z"], "ok": [True, False]}),
          pd.DataFrame({"a_m": [np.nan], "b": ["w"], "ok": [True]})]


def _read(path):
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)


@pytest.mark.parametrize("name", ["out.csv", "out.parquet"])
def test_tables_stream_into_one_file(tmp_path, name):
    path = tmp_path / "sub" / name
    fmt = name.rpartition(".")[2]
    assert write_table((encode(t, fmt) for t in TABLES), path, "a_m,") == 3
    back = _read(path)
    pd.testing.assert_frame_equal(back, pd.concat(TABLES, ignore_index=True))
    if fmt == "csv":
        assert path.read_text("utf-8").splitlines()[0] == "a_m,b,ok"


@pytest.mark.parametrize("name", ["out.csv", "out.parquet"])
def test_a_sweep_reads_back_bit_identical(tmp_path, name):
    """Every value of a sweep written by ``sweep --out`` equals the table in memory."""
    axes = {"lever_arm": "5 mm:300 mm:37:log", "omega_min": "1 rev/s:5 rev/s:3"}
    expected = sweep_grid(design_input.grid(axes, axes_allowed=True, closed_form=True))
    argv = ["sweep", "--lever-arm", axes["lever_arm"], "--omega-min", axes["omega_min"],
            "--out", str(tmp_path / name), "--workers", "2"]
    assert main(argv) == 3  # some points infeasible: exit 3, the table written whole
    back = _read(tmp_path / name)
    assert list(back.columns) == list(expected.columns)
    for column in expected.columns:
        if expected[column].dtype.kind == "f":
            np.testing.assert_array_equal(back[column].to_numpy(), expected[column].to_numpy())
        else:
            assert back[column].fillna("").astype(str).tolist() == \
                expected[column].fillna("").astype(str).tolist(), column


def test_a_failure_midway_leaves_the_previous_file(tmp_path):
    path = tmp_path / "out.csv"
    path.write_text("a_m\n9.0\n", "utf-8")

    def failing():
        yield encode(TABLES[0], "csv")
        raise RuntimeError("worker died")

    with pytest.raises(RuntimeError, match="worker died"):
        write_table(failing(), path, "a_m")
    assert path.read_text("utf-8") == "a_m\n9.0\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]


def test_a_table_file_of_ours_is_replaced_and_another_refused(tmp_path):
    ours = tmp_path / "ours.parquet"
    write_table([encode(TABLES[0], "parquet")], ours, "a_m,")
    assert write_table([encode(TABLES[1], "parquet")], ours, "a_m,") == 1
    with pytest.raises(InputError, match="did not write"):
        write_table([encode(TABLES[1], "parquet")], ours, "status,")
    with pytest.raises(InputError, match=".csv or .parquet"):
        write_table([], tmp_path / "out.xlsx", "a_m,")


@pytest.mark.parametrize("kernel_copy", [True, False])
def test_chunks_put_in_files_give_the_same_file(tmp_path, monkeypatch, kernel_copy):
    """CSV chunks that local workers put in a folder beside the output (appended in the
    kernel, or by reading them where it cannot) give the file that the bytes give; the
    folder and its chunk files are gone afterwards."""
    write_table((encode(t, "csv") for t in TABLES), tmp_path / "bytes.csv", "a_m,")
    if not kernel_copy:  # refused after it has copied a part: the part is not written twice
        real = table_files.os.copy_file_range

        def refused(source, target, count):
            real(source, target, min(count, 5))
            raise OSError(18, "Invalid cross-device link")
        monkeypatch.setattr(table_files.os, "copy_file_range", refused)
    path = tmp_path / "files.csv"
    with chunk_folder(path, local_workers=True) as folder:
        assert folder.parent == tmp_path and folder.is_dir()
        chunks = [encode(t, "csv", folder) for t in TABLES]
        assert all(chunk.payload.parent == folder for chunk in chunks)
        assert write_table(iter(chunks), path, "a_m,") == 3
        assert list(folder.iterdir()) == []
    assert path.read_bytes() == (tmp_path / "bytes.csv").read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bytes.csv", "files.csv"]


def test_a_chunk_folder_is_removed_on_a_failure(tmp_path):
    path = tmp_path / "out.csv"
    with pytest.raises(RuntimeError, match="worker died"), \
            chunk_folder(path, local_workers=True) as folder:
        encode(TABLES[0], "csv", folder)
        raise RuntimeError("worker died")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name, local", [("out.parquet", True), ("out.csv", False)])
def test_no_chunk_folder_for_parquet_or_chunks_made_elsewhere(tmp_path, name, local):
    with chunk_folder(tmp_path / name, local_workers=local) as folder:
        assert folder is None
    assert list(tmp_path.iterdir()) == []


def test_a_chunk_folder_is_removed_after_the_workers_are_done(tmp_path):
    """The folder goes only once ``workers_done`` returned: a worker still finishing its
    chunk (a stopped run lets it) writes into a folder that is then removed whole, not into
    one half removed that would be left behind."""
    path = tmp_path / "out.csv"
    late = []

    def workers_done():  # the last worker's chunk lands as the pool shuts down
        (late[0] / "chunk-late.csv").write_text("1,2\n")
        late.append("done")

    with pytest.raises(KeyboardInterrupt), chunk_folder(path, True, workers_done) as folder:
        late.append(folder)
        raise KeyboardInterrupt
    assert late[-1] == "done" and list(tmp_path.iterdir()) == []
