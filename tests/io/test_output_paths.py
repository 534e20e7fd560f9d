"""The output-path rules: what may be replaced, atomic exchange, the user's umask."""

import json
import os
from pathlib import Path

import pytest

from gfimu_design.cli import main
from gfimu_design.errors import InputError
from gfimu_design.io import output_paths
from gfimu_design.io.output_paths import (
    check_report_folder,
    check_table_file,
    replace_folder,
    temporary_beside,
)

ROOT = Path(__file__).resolve().parents[2]


def _report(folder, extra=()):
    folder.mkdir()
    (folder / "t.csv").write_text("a\n1\n", "utf-8")
    (folder / "report.html").write_text("<html></html>", "utf-8")
    (folder / "manifest.json").write_text(json.dumps(
        {"package": "gfimu_design", "tables": {"t": {"csv": "t.csv"}}}), "utf-8")
    for name in extra:
        (folder / name).write_text("mine", "utf-8")
    return folder


def test_a_previous_report_new_path_or_empty_folder_may_be_replaced(tmp_path):
    assert check_report_folder(_report(tmp_path / "r")) == tmp_path / "r"
    assert check_report_folder(tmp_path / "new") == tmp_path / "new"
    (tmp_path / "empty").mkdir()
    assert check_report_folder(tmp_path / "empty") == tmp_path / "empty"


@pytest.mark.parametrize("make, words", [
    (lambda p: _report(p, ["notes.txt"]), "notes.txt"),
    (lambda p: (p.mkdir(), (p / "manifest.json").write_text('{"package": "other"}')), "manifest"),
    (lambda p: p.write_text("x"), "a file"),
    (lambda p: p.symlink_to(p.parent), "symbolic link"),
])
def test_anything_else_is_refused(tmp_path, make, words):
    path = tmp_path / "out"
    make(path)
    with pytest.raises(InputError, match=words):
        check_report_folder(path)


def test_a_name_the_manifest_lists_is_ours_only_as_a_plain_file(tmp_path, capsys):
    """Issue 37: a manifest that lists a name which is a folder of the user's files (or a
    link) let --report replace that folder; now it is a stranger, the report is refused
    (exit 2) and the folder stays whole."""
    out = _report(tmp_path / "rep")
    (out / "t.csv").unlink()
    (out / "t.csv").mkdir()
    (out / "t.csv" / "mine.txt").write_text("mine", "utf-8")
    with pytest.raises(InputError, match="did not write"):
        check_report_folder(out)
    assert main(["requirements", "--bound", "paper", "--report", str(out)]) == 2
    assert "--report" in capsys.readouterr().err
    assert (out / "t.csv" / "mine.txt").read_text("utf-8") == "mine"


def test_table_files(tmp_path):
    ours, theirs = tmp_path / "ours.csv", tmp_path / "theirs.csv"
    ours.write_text("status,path,reason,x\n", "utf-8")
    theirs.write_text("my,data\n", "utf-8")
    assert check_table_file(ours, "status,path,") == ours
    assert check_table_file(tmp_path / "new.csv", "status,") == tmp_path / "new.csv"
    with pytest.raises(InputError, match="did not write"):
        check_table_file(theirs, "status,path,")
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(InputError, match="not a regular file"):
        check_table_file(tmp_path / "fifo", "status,")


@pytest.mark.parametrize("exchange", [True, False])
def test_replacing_keeps_a_complete_report_under_the_name(tmp_path, monkeypatch, exchange):
    """With renameat2 EXCHANGE (Linux) or by renaming aside where it is missing."""
    if not exchange:
        monkeypatch.setattr(output_paths, "_exchange", lambda a, b: False)
    target = _report(tmp_path / "r")
    new = temporary_beside(target, folder=True)
    (new / "manifest.json").write_text('{"package": "gfimu_design"}', "utf-8")
    replace_folder(new, target)
    assert sorted(p.name for p in target.iterdir()) == ["manifest.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


@pytest.mark.parametrize("umask, mode", [(0o022, 0o755), (0o077, 0o700), (0o002, 0o775)])
def test_folders_get_the_users_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        folder = temporary_beside(tmp_path / "out", folder=True)
    finally:
        os.umask(old)
    assert folder.stat().st_mode & 0o777 == mode


UNMAKEABLE = [
    ["requirements", "--out", "/proc/gfimu-none/sheet.xlsx"],
    ["sweep", "--lever-arm", "5 mm:10 mm:3", "--out", "/proc/gfimu-none/sweep.csv"],
    ["run", "studies/fig5_budget.toml", "--quiet", "--out", "/proc/gfimu-none/report"],
    ["requirements", "--out", "README.md/sheet.xlsx"],
]


@pytest.mark.parametrize("argv", UNMAKEABLE, ids=["xlsx", "sweep", "run", "under a file"])
def test_an_out_whose_folder_cannot_be_made_is_exit_6_before_any_work(capsys, argv,
                                                                        monkeypatch):
    """Every writer: a folder that cannot be created (under /proc, under a file) is one line
    and exit 6 — found before the work (no table is computed), not an internal error."""
    from gfimu_design.reporting import studies

    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(studies, "run_table", lambda *a, **k: pytest.fail("computed"))
    assert main(argv) == 6
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out: expected a place the output can be written" in err


@pytest.mark.slow
def test_a_replaced_output_keeps_its_mode_and_a_read_only_one_is_left(capsys, tmp_path):
    """The user's permissions are theirs: a workbook they made group-readable stays so when
    the tool replaces it; one they made read-only, or a read-only report folder, is refused
    before any work (exit 6) and left as it is — no hidden copy behind."""
    book, report = tmp_path / "a.xlsx", tmp_path / "report"
    assert main(["requirements", "--no-joint-sheet", "--out", str(book)]) == 0
    book.chmod(0o640)
    assert main(["requirements", "--no-joint-sheet", "--out", str(book)]) == 0
    assert book.stat().st_mode & 0o777 == 0o640
    book.chmod(0o444)
    before = book.read_bytes()
    assert main(["requirements", "--no-joint-sheet", "--out", str(book)]) == 6
    assert book.read_bytes() == before
    study = str(ROOT / "studies" / "fig5_budget.toml")
    assert main(["run", study, "--quiet", "--out", str(report)]) == 0
    report.chmod(0o555)
    try:
        assert main(["run", study, "--quiet", "--out", str(report)]) == 6
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a.xlsx", "report"]
    finally:
        report.chmod(0o755)
    assert "write-protected" in capsys.readouterr().err
