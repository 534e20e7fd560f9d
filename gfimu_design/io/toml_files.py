"""TOML files read with messages that name the file and line, and keys found by their line."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from ..errors import InputError

MAX_INPUT_BYTES = 10**7  # no study, config or array file of this tool comes near it


def load_toml(path: str | Path) -> dict:
    """A TOML file as a dict, or InputError naming the file (and line) with what was wrong."""
    path = Path(path)
    try:
        return tomllib.loads(read_text(path, "TOML"))
    except tomllib.TOMLDecodeError as err:
        raise InputError("config", f"valid TOML ({err})", where=str(path)) from None
    except RecursionError:
        raise InputError("config", "valid TOML nested at most a few hundred levels deep",
                         where=str(path)) from None


def read_bytes(path: Path, kind: str = "input") -> bytes:
    """The bytes of an input file, or InputError: only a regular file (a FIFO or a device
    would block or never end), and at most MAX_INPUT_BYTES of it (read to one byte more, so
    that a file growing or lying about its size cannot fill the memory)."""
    if "\0" in str(path):  # the system cannot name such a file: ValueError, not OSError
        raise InputError("config", f"a {kind} file's path (it holds a NUL character)",
                         str(path).replace("\0", "<NUL>"))
    path = Path(path)
    if path.is_dir():
        raise InputError("config", f"a {kind} file, not a folder", where=str(path))
    if path.exists() and not path.is_file():
        raise InputError("config", f"a regular {kind} file (not a pipe or a device)",
                         where=str(path))
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_INPUT_BYTES + 1)
    except FileNotFoundError:
        raise InputError("config", f"an existing {kind} file", where=str(path)) from None
    except OSError as err:
        raise InputError("config", f"a readable {kind} file", err.strerror, str(path)) from None
    if len(data) > MAX_INPUT_BYTES:
        raise InputError("config", f"a {kind} file of at most {MAX_INPUT_BYTES:,} bytes",
                         f"more than {MAX_INPUT_BYTES:,} bytes", str(path))
    return data


def read_text(path: Path, kind: str) -> str:
    """The text of an input file (UTF-8, a byte-order mark allowed; :func:`read_bytes`), or
    InputError."""
    data = read_bytes(path, kind)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise InputError("config", f"a {kind} file in UTF-8", f"byte {err.start} is not UTF-8",
                         str(path)) from None


def find_line(path: str | Path, headers: list[str], key: str) -> int | None:
    """The line of ``key = …`` in a TOML file after the given table headers, in order
    (``["[[tables]]", "[[tables]]", "[tables.design]"]``: the design of the second table)."""
    wanted = [re.compile(r"^\s*" + re.escape(h).replace(r"\ ", r"\s*") + r"\s*(#.*)?$")
              for h in headers]
    pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for number, line in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), 1):
        if wanted and wanted[0].match(line):
            wanted.pop(0)
        elif not wanted and pattern.match(line):
            return number
    return None


def key_line(path: str | Path, dotted: str) -> int | None:
    """The line of ``dotted`` (``section.key`` or ``tolerances.NAME.key``) in a TOML file."""
    *sections, key = dotted.split(".")
    return find_line(path, [f"[{'.'.join(sections)}]"] if sections else [], key)


def read_entries(path: str | Path, entries: list, header: str, read) -> list:
    """Each entry of a file's ``[[header]]`` array read by ``read(raw, field)`` (field
    ``header[i]``); an InputError of one names the file, its line and key."""
    items = []
    for index, raw in enumerate(entries):
        try:
            items.append(read(raw, f"{header}[{index}]"))
        except InputError as err:
            key = err.field.split(".")[1] if "." in err.field else "name"
            line = find_line(path, [f"[[{header}]]"] * (index + 1), key)
            raise err.at(f"{path}:{line}: {err.field}" if line else f"{path}: {err.field}") \
                from None
    return items
