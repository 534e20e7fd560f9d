"""Output paths: the rules that keep what a user owns, and atomic replacement of a report
folder or a table file.

The rules (docs/outputs.md, "Output safety"):

- A **report folder** (``run --out DIR``, default ``reports/NAME``) is written where the path
  is new, an empty folder, or a previous report of this tool: a folder whose
  ``manifest.json`` names the package ``gfimu_design`` and that holds nothing its manifest
  does not list.
- A **table file** (``sweep --out FILE``) is written where the path is new, an empty file,
  or a file this tool wrote before (a CSV whose first line, or a Parquet file whose columns,
  begin as one of its tables does).
- A **workbook** (``requirements --out FILE.xlsx``) likewise: new, empty, or an ``.xlsx``
  whose author (``docProps/core.xml``) is ``gfimu-design``.
- Anything else — a folder holding other files, a symbolic link, a device, a FIFO, a file of
  other content, an empty path — is refused with :class:`~gfimu_design.errors.InputError`
  before any work starts (exit 2): nothing is written, nothing removed.

Replacement is atomic in the sense that matters: the new output is written completely beside
the path under a temporary name, then swapped in. A folder is swapped with
``renameat2(RENAME_EXCHANGE)`` where Linux offers it, so that at every instant either the old
or the new complete report stands under its name, also when the run is killed or another
run races it; elsewhere the old folder is renamed aside first. Temporary names are
``.NAME.gfimu-tmp-PID-TOKEN``; those a killed run left are removed by the next run once
their process is gone. Folders and files are created with the user's umask.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import json
import os
import re
import secrets
import shutil
import stat
from pathlib import Path

from ..errors import InputError, OutputError

MANIFEST = "manifest.json"
PACKAGE = "gfimu_design"
TEMPORARY_TAG = ".gfimu-tmp-"
PARQUET_MAGIC = b"PAR1"
WORKBOOK_CREATOR = "gfimu-design"
WORKBOOK_FINGERPRINT = "gfimu-design-content-sha256"
"""The custom document property in which a workbook of the tool records the SHA-256 of its
own parts (every part but docProps/: the sheets, strings, styles), so that a later run can
prove the file is as it wrote it (:func:`workbook_fingerprint`)."""
MAX_WORKBOOK_BYTES = 50 * 2**20
"""The most a workbook's parts may decompress to before it is taken as not the tool's (its
own are a few kB; this bounds a zip bomb)."""
_RENAME_EXCHANGE = 2  # linux/fs.h
_AT_FDCWD = -100


NOT_OURS = "a file gfimu-design did not write; it is left as it is"


def _refuse(path: Path, what: str, option: str) -> InputError:
    return InputError("out", "a new path, or " + what, f"{path}", option)


def check_report_folder(path: str | Path, option: str = "--out") -> Path:
    """``path`` if a report may be written there (module docstring), else InputError."""
    path = _nonempty(path, option)
    if not os.path.lexists(path):
        return path
    what = "an empty folder or a previous report of gfimu-design"
    mode = os.lstat(path).st_mode
    if not stat.S_ISDIR(mode):
        kind = ("a symbolic link" if stat.S_ISLNK(mode) else "a file, not a folder"
                if stat.S_ISREG(mode) else "a device or other special file")
        raise InputError("out", what, str(path), option, f"{kind}; it is left as it is")
    ours = _report_files(path)  # a name the manifest lists is ours only as a plain file
    strangers = {name for name in os.listdir(path) if name not in ours
                 or not stat.S_ISREG(os.lstat(path / name).st_mode)}
    if strangers:
        stranger = sorted(strangers)[0]
        raise InputError("out", what, str(path), option, f"it holds {stranger!r}, which "
                                                         "gfimu-design did not write; nothing "
                                                         "was changed")
    return path


def _report_files(path: Path) -> set[str]:
    """The files a report folder's manifest lists (empty if it has no manifest of ours)."""
    try:
        manifest = json.loads((path / MANIFEST).read_text("utf-8"))
    except (OSError, ValueError):
        return set()
    if not isinstance(manifest, dict) or manifest.get("package") != PACKAGE:
        return set()
    listed = {MANIFEST, "report.html"}
    files = manifest.get("files")  # a report's other files (characterize: allan.csv, …)
    if isinstance(files, list):
        listed |= {name for name in files if isinstance(name, str)}
    for table in (manifest.get("tables") or {}).values():
        if isinstance(table, dict):
            listed |= {table[key] for key in ("csv", "sheet_csv") if isinstance(table.get(key),
                                                                               str)}
    return listed


def check_table_file(path: str | Path, header_start: str, option: str = "--out") -> Path:
    """``path`` if a table may be written there: new, empty, or a file whose first line
    starts with ``header_start`` (a table of this tool); else InputError."""
    path = _nonempty(path, option)
    if not os.path.lexists(path):
        return path
    mode = os.lstat(path).st_mode
    if not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else (
            "a symbolic link" if stat.S_ISLNK(mode) else "not a regular file")
        raise _refuse(path, f"a table file of gfimu-design (this is {kind})", option)
    try:
        with open(path, "rb") as handle:
            first = handle.readline(4096)
    except OSError as err:
        raise _refuse(path, f"a readable table file ({err.strerror})", option) from None
    if first.startswith(PARQUET_MAGIC):
        first = _parquet_columns(path).encode()
    if first and not first.startswith(header_start.encode()):
        raise InputError("out", "a new path, an empty file or a table file of gfimu-design",
                         str(path), option, NOT_OURS)
    return path


def check_workbook_file(path: str | Path, option: str = "--out") -> Path:
    """``path`` if a workbook may be written there: a name ending in .xlsx that is new,
    empty, or a workbook this tool wrote; else InputError."""
    path = _nonempty(path, option)
    if path.suffix.lower() != ".xlsx":
        raise InputError("out", "a file name ending in .xlsx", str(path), option)
    if not os.path.lexists(path):
        return path
    if not stat.S_ISREG(os.lstat(path).st_mode):
        raise _refuse(path, "a workbook of gfimu-design (this is not a regular file)", option)
    if not os.path.getsize(path):
        return path
    creator, recorded = _workbook_properties(path)
    if creator != WORKBOOK_CREATOR:
        raise InputError("out", "a new path, an empty file or a workbook of gfimu-design",
                         str(path), option, NOT_OURS)
    if recorded is None or recorded != workbook_fingerprint(path):
        raise OutputError("out", "a workbook of gfimu-design as it wrote it",
                          str(path), option, "it was changed since: a sheet, a cell or its "
                                             "parts; it is left as it is — write to another "
                                             "name")
    return path


def _workbook_properties(path: Path) -> tuple[str, str | None]:
    """The author an .xlsx file names ('?' where it cannot be read: then it is not ours) and
    the fingerprint it records (None where it records none)."""
    import zipfile  # here: not at start-up

    try:
        with zipfile.ZipFile(path) as archive:
            core = archive.read("docProps/core.xml").decode("utf-8", "replace")
            names = archive.namelist()
            custom = (archive.read("docProps/custom.xml").decode("utf-8", "replace")
                      if "docProps/custom.xml" in names else "")
    except (OSError, KeyError, zipfile.BadZipFile, RuntimeError):
        return "?", None
    creator = re.search(r"<dc:creator>([^<]*)</dc:creator>", core)
    recorded = re.search(re.escape(WORKBOOK_FINGERPRINT) + r'"[^>]*><vt:lpwstr>([0-9a-f]{64})<',
                         custom)
    return (creator.group(1) if creator else "?"), (recorded.group(1) if recorded else None)


def workbook_fingerprint(path: Path) -> str | None:
    """The SHA-256 of an .xlsx file's parts but docProps/ (names and contents, in name
    order), read at most MAX_WORKBOOK_BYTES decompressed; None where it cannot be read or
    is larger (a zip bomb is not the tool's)."""
    import hashlib
    import zipfile

    digest, total = hashlib.sha256(), 0
    try:
        with zipfile.ZipFile(path) as archive:
            for name in sorted(archive.namelist()):
                if name.startswith("docProps/"):
                    continue
                digest.update(name.encode() + b"\0")
                with archive.open(name) as part:
                    while block := part.read(1 << 20):
                        total += len(block)
                        if total > MAX_WORKBOOK_BYTES:
                            return None
                        digest.update(block)
    except (OSError, zipfile.BadZipFile, RuntimeError, ValueError):
        return None
    return digest.hexdigest()


def _parquet_columns(path: Path) -> str:
    """The column names of a Parquet file, comma-separated ('?' where it cannot be read:
    then no header of ours matches)."""
    try:
        import pyarrow.parquet as parquet

        return ",".join(parquet.read_schema(path).names)
    except Exception:  # not a Parquet file after all: then it is not one of ours
        return "?"


def _nonempty(path, option: str) -> Path:
    """``path`` if it is not empty and its folder exists or can be made (tried, and what was
    made removed again): else OutputError, exit 6 — found before any work is done."""
    if not str(path).strip():
        raise InputError("out", "a path, not empty text", str(path), option)
    path = Path(path)
    folder = path.absolute().parent
    missing = []
    while not os.path.lexists(folder) and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    try:
        for made in reversed(missing):
            os.mkdir(made)
    except OSError as err:
        raise OutputError("out", "a place the output can be written to",
                          str(path), option, str(err.strerror or err)) from None
    finally:
        for made in missing:
            if os.path.isdir(made):
                os.rmdir(made)
    if not folder.is_dir() and not missing:
        raise OutputError("out", "a place the output can be written to",
                          str(path), option, f"{folder} is not a folder")
    _check_not_protected(path)
    return path


def temporary_beside(target: Path, folder: bool) -> Path:
    """A new, empty temporary folder (or file) beside ``target``, with the user's umask;
    leftovers of killed runs for the same target are removed first."""
    target.parent.mkdir(parents=True, exist_ok=True)
    remove_leftovers(target)
    while True:
        candidate = target.with_name(f".{target.name}{TEMPORARY_TAG}{os.getpid()}-"
                                     f"{secrets.token_hex(4)}")
        try:
            if folder:
                os.mkdir(candidate, 0o777)
            else:
                os.close(os.open(candidate, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
            return candidate
        except FileExistsError:
            continue
        except OSError as err:
            raise OutputError("out", "a folder that can be written", str(target.parent),
                              note=err.strerror) from None


def remove_leftovers(target: Path) -> None:
    """Remove temporary folders and files of ``target`` whose process has ended."""
    prefix = f".{target.name}{TEMPORARY_TAG}"
    try:
        names = os.listdir(target.parent)
    except OSError:
        return
    for name in names:
        if not name.startswith(prefix):
            continue
        pid = name[len(prefix):].partition("-")[0]
        if pid.isdigit() and not _alive(int(pid)):
            discard(target.parent / name)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def discard(path: Path) -> None:
    """Remove a temporary folder or file of ours, whatever it holds."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_output(target: Path, folder: bool, recheck=None):
    """A temporary folder (or file) beside ``target`` to write into, put in its place when the
    block ends without error (``recheck(target)`` first: it may have changed meanwhile) and
    removed in any case; an OSError becomes OutputError naming ``target``."""
    _check_not_protected(target)
    try:
        temporary = temporary_beside(target, folder)
    except OSError as err:
        raise OutputError("out", "a place the output can be written to", str(target),
                          note=str(err.strerror or err)) from None
    try:
        yield temporary
        if recheck is not None:
            recheck(target)
        _check_not_protected(target)
        if os.path.lexists(target):  # the replacement keeps the mode the user gave the old
            os.chmod(temporary, stat.S_IMODE(os.lstat(target).st_mode))
        (replace_folder if folder else os.replace)(temporary, target)
    except OSError as err:
        raise OutputError("out", "a place the output can be written to", str(target),
                          note=str(err.strerror or err)) from None
    finally:
        discard(temporary)


def _check_not_protected(target: Path) -> None:
    """OutputError (exit 6) where ``target`` exists and its owner made it read-only: a
    write-protected report or file is the user's word that it stays (and a read-only
    folder, once swapped out, could not be removed)."""
    if os.path.lexists(target) and not os.lstat(target).st_mode & stat.S_IWUSR:
        raise OutputError("out", "an output that is not write-protected", str(target),
                          note="read-only: it is left as it is")


def replace_folder(new: Path, target: Path) -> None:
    """Put the complete folder ``new`` at ``target``, atomically (module docstring)."""
    check_report_folder(target)  # once more: the user may have added files meanwhile
    try:
        os.rename(new, target)  # target absent or an empty folder
        return
    except OSError as err:
        if err.errno not in (errno.EEXIST, errno.ENOTEMPTY):
            raise
    check_report_folder(target)  # another run may have written it meanwhile
    if _exchange(new, target):
        discard(new)  # now the previous report
        return
    aside = temporary_beside(target, folder=True)
    os.rmdir(aside)
    os.rename(target, aside)
    os.rename(new, target)
    discard(aside)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where that is not available."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    result = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b),
                       _RENAME_EXCHANGE)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(b))
