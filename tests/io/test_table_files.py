"""A stream of tables written to one CSV: one header, rows in order, and on a failure the
previous file left whole with no temporary file beside it."""

import pandas as pd
import pytest

from gfimu_design.io.table_files import write_csv


def test_tables_stream_into_one_csv(tmp_path):
    tables = [pd.DataFrame({"a_m": [1.0, 2.0], "b": ["x", "y"]}),
              pd.DataFrame({"a_m": [3.0], "b": ["z"]})]
    path = tmp_path / "sub" / "out.csv"
    assert write_csv(iter(tables), path, "a_m,") == 3
    assert path.read_text("utf-8") == "a_m,b\n1.0,x\n2.0,y\n3.0,z\n"


def test_a_failure_midway_leaves_the_previous_file(tmp_path):
    path = tmp_path / "out.csv"
    path.write_text("a_m\n9.0\n", "utf-8")

    def failing():
        yield pd.DataFrame({"a_m": [1.0]})
        raise RuntimeError("worker died")

    with pytest.raises(RuntimeError, match="worker died"):
        write_csv(failing(), path, "a_m")
    assert path.read_text("utf-8") == "a_m\n9.0\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]
