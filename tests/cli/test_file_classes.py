"""Every file a command reads, against every class of bad file a buyer may be sent or make
(issue 37): missing, in a missing folder, a folder, empty, not UTF-8, binary, UTF-16 (what
some editors save), a pipe nobody writes, a device, too large, a link to itself, a file of
another kind. Each is exit 2 and one line on stderr that names the file as typed, nothing on
stdout, nothing written or removed. A byte-order mark or Windows line endings are the same
file: the command ends as it does on the file itself.

The slots are the file options and arguments of every command that reads one: config,
array (TOML and CSV), catalogue, routes, witness, study, sheet, unit, bench log, recording.
"""

from __future__ import annotations

import contextlib
import gzip
import io
import os
import signal
from pathlib import Path

import pytest

from gfimu_design.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
RECORDING = ROOT / "tests" / "data" / "mimu4444" / "exp1.csv.gz"
STUDY = ('[study]\ntitle = "t"\n[[tables]]\nname = "b"\nkind = "budget"\nomega_min = "1 rad/s"\n'
         'rate_error = "0.01 rad/s"\nlever_arm = "0.1 m"\n')
ROUTES = ('[[route]]\nname = "our turntable"\nmisalignment = { value = "30 arcsec", basis = "V" }\n'
          'limit = "wobble"\nsource = "our notebook"\n')
ARRAY_CSV = "x_m,y_m,z_m,ex,ey,ez\n" + "".join(
    f"{x},{y},{z},{x / 0.025:g},{y / 0.025:g},{z / 0.025:g}\n"
    for x, y, z in [(0.025, 0, 0), (0, 0.025, 0), (0, 0, 0.025), (-0.025, 0, 0),
                    (0, -0.025, 0), (0, 0, -0.025)])
BENCH_LOG = "t,x [g]\n" + "".join(f"{i / 100:.2f},{(i * 7919 % 97) / 1e5:.5f}\n"
                                  for i in range(200))
SLOTS = {  # name -> (argv, with {F} the file under test, and the file as it is when valid)
    "requirements --config": (["requirements", "--config", "{F}"], "config.toml"),
    "requirements --array": (["requirements", "--array", "{F}"], "array.toml"),
    "requirements --array (CSV)": (["requirements", "--array", "{F}"], "array.csv"),
    "parts --catalogue": (["parts", "--catalogue", "{F}"], "my_parts.toml"),
    "choose --routes": (["choose", "--routes", "{F}"], "routes.toml"),
    "verify --witness": (["verify", "--witness", "{F}"], "sheet.json"),
    "run STUDY": (["run", "{F}", "--quiet", "--out", "{out}"], "study.toml"),
    "accept --sheet": (["accept", "--sheet", "{F}", "{calibrated}"], "sheet.json"),
    "accept UNIT": (["accept", "--sheet", "{sheet}", "{F}"], "calibrated.toml"),
    "plan --sheet": (["plan", "--sheet", "{F}", "--array", "{calibrated}"], "sheet.json"),
    "plan --array": (["plan", "--sheet", "{sheet}", "--array", "{F}"], "calibrated.toml"),
    "characterize LOG": (["characterize", "{F}"], "bench.csv"),
    "calibrate --array": (["calibrate", "--array", "{F}", "{recording}"], "unit.toml"),
    "calibrate LOG": (["calibrate", "--array", "{unit}", "{F}"], "recording.csv"),
    "rates --array": (["rates", "--array", "{F}", "{recording}"], "calibrated.toml"),
    "rates LOG": (["rates", "--array", "{calibrated}", "{F}"], "recording.csv"),
}
SAME_FILE = {  # what an editor may do to a valid file that leaves it the same file
    "a byte-order mark": lambda data: b"\xef\xbb\xbf" + data,
    "Windows line endings": lambda data: data.replace(b"\n", b"\r\n"),
    "both (Notepad's UTF-8)": lambda data: b"\xef\xbb\xbf" + data.replace(b"\n", b"\r\n"),
}
QUICK_SAME_FILE = ("verify --witness", "characterize LOG", "plan --array", "run STUDY")
"""The slots whose command ends in a second or two: the others' runs are slow tests."""
HANG_S = 60  # a pipe that is opened would block for ever: the case fails at this instead


def _head(data: bytes, size: int = 1 << 16) -> bytes:
    """The first whole lines of ``data``, about ``size`` bytes."""
    return data[:size].rpartition(b"\n")[0] + b"\n" if len(data) > size else data


WRITTEN = {  # class -> the bytes of such a file, from the valid file's and another kind's
    "empty": lambda valid, other: b"",
    "not UTF-8": lambda valid, other: b"\xff\xfe\x80 junk\n",
    "binary": lambda valid, other: bytes(range(256)) * 16,
    "UTF-16": lambda valid, other: _head(valid).decode("utf-8").encode("utf-16"),
    "too large": lambda valid, other: b"# padding\n" * 1_100_000,
    "of another kind": lambda valid, other: other,
}


def _bad_file(kind: str, folder: Path, suffix: str, valid: bytes, other: bytes) -> str:
    """The path of a file of class ``kind``, made in ``folder``."""
    path = folder / f"input{suffix}"
    if kind in WRITTEN:
        path.write_bytes(WRITTEN[kind](valid, other))
    elif kind == "a folder":
        path.mkdir()
    elif kind == "a pipe nobody writes":
        os.mkfifo(path)
    elif kind == "a link to itself":
        os.symlink(path, path)
    return {"missing": str(folder / f"nowhere{suffix}"), "a device": "/dev/zero",
            "in a missing folder": str(folder / "nowhere" / f"x{suffix}")}.get(kind, str(path))


def _tree(root: Path) -> dict:
    """Everything below ``root``: path -> the bytes of a regular file, else its kind (a
    pipe is never opened: that would block)."""
    found = {}
    for path in sorted(root.rglob("*")):
        if path.is_symlink():
            found[path] = ("link", os.readlink(path))
        elif path.is_file():
            found[path] = path.read_bytes()
        else:
            found[path] = "folder" if path.is_dir() else "other"
    return found


def _quiet(argv) -> int:
    with contextlib.redirect_stdout(io.StringIO()):
        return main(argv)


@pytest.fixture(scope="module")
def valid(tmp_path_factory) -> Path:
    """A folder of one valid file per slot: a sheet and a calibrated unit made by the tool
    itself, the examples, a study, routes, a CSV array and a bench log."""
    folder = tmp_path_factory.mktemp("valid")
    for name in ("array.toml", "my_parts.toml"):
        (folder / name).write_bytes((EXAMPLES / name).read_bytes())
    (folder / "unit.toml").write_bytes((EXAMPLES / "mimu4444.toml").read_bytes())
    (folder / "recording.csv").write_bytes(gzip.decompress(RECORDING.read_bytes()))
    for name, text in {"study.toml": STUDY, "routes.toml": ROUTES, "array.csv": ARRAY_CSV,
                       "bench.csv": BENCH_LOG}.items():
        (folder / name).write_text(text, "utf-8")
    assert _quiet(["init", str(folder / "config.toml")]) == 0
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["requirements", "--format", "json"]) == 0
    (folder / "sheet.json").write_text(out.getvalue(), "utf-8")
    assert _quiet(["calibrate", str(folder / "recording.csv"), "--array",
                   str(folder / "unit.toml"), "--out", str(folder / "calibrated.toml")]) == 0
    return folder


def _argv(slot: str, path: str, valid: Path, out: Path) -> list[str]:
    """The slot's command line with ``path`` in it, its companions from ``valid`` and any
    output in the new folder ``out``."""
    companions = {"{calibrated}": valid / "calibrated.toml", "{sheet}": valid / "sheet.json",
                  "{unit}": valid / "unit.toml", "{recording}": valid / "recording.csv",
                  "{out}": out}
    return [path if word == "{F}" else str(companions.get(word, word))
            for word in SLOTS[slot][0]]


@contextlib.contextmanager
def _no_hang():
    """An alarm after HANG_S: a reader that blocks on a pipe fails the case, not the suite."""
    def hung(signum, frame):
        raise TimeoutError(f"still reading after {HANG_S} s")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(HANG_S)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


CLASSES = ("missing", "in a missing folder", "a device", *WRITTEN, "a folder",
           "a pipe nobody writes", "a link to itself")


@pytest.mark.parametrize("kind", CLASSES)
@pytest.mark.parametrize("slot", SLOTS)
def test_a_bad_file_is_one_line_naming_it_and_nothing_written(valid, tmp_path, monkeypatch,
                                                              capsys, slot, kind):
    suffix = Path(SLOTS[slot][1]).suffix
    other = (valid / ("sheet.json" if suffix != ".json" else "config.toml")).read_bytes()
    path = _bad_file(kind, tmp_path, suffix, (valid / SLOTS[slot][1]).read_bytes(), other)
    monkeypatch.chdir(tmp_path)
    before = _tree(tmp_path)
    with _no_hang():
        status = main(_argv(slot, path, valid, tmp_path / "out"))
    out, err = capsys.readouterr()
    assert status == 2, err
    assert out == "" and err.count("\n") == 1 and err.startswith("gfimu-design: error: "), err
    assert path in err, err  # the file, as typed
    assert _tree(tmp_path) == before, "something was written or removed"


@pytest.mark.parametrize("slot, change", [
    *[(slot, change) for slot in QUICK_SAME_FILE for change in SAME_FILE],
    *[pytest.param(slot, "both (Notepad's UTF-8)", marks=pytest.mark.slow)  # one run each
      for slot in SLOTS if slot not in QUICK_SAME_FILE]])
def test_a_byte_order_mark_or_windows_line_endings_change_nothing(valid, tmp_path, capsys,
                                                                  slot, change):
    name = SLOTS[slot][1]
    same = tmp_path / name
    same.write_bytes(SAME_FILE[change]((valid / name).read_bytes()))
    status = main(_argv(slot, str(valid / name), valid, tmp_path / "out-1"))
    expected = capsys.readouterr()
    assert status in (0, 3), expected.err  # the file itself is read (3: an answer, infeasible)
    assert main(_argv(slot, str(same), valid, tmp_path / "out-2")) == status
    found = capsys.readouterr()
    assert found.out.replace(str(same), str(valid / name)).replace(
        str(tmp_path / "out-2"), str(tmp_path / "out-1")) == expected.out
