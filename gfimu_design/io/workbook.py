"""The requirement sheet as an ``.xlsx`` workbook a buyer can forward (openpyxl).

Three worksheets, each value in its datasheet unit beside its SI value (to 16 significant
digits, as openpyxl writes numbers) and key (:mod:`gfimu_design.io.columns`), so that a
reader and a tool read the same numbers:

``Requirement``
    The design point, then one row per line a purchase order carries (measurement range,
    the six tolerances): the value, what it means and the datasheet figure to read it against.
``All values``
    Every line of the requirement record, by section, as the terminal prints it.
``Ways out``
    Only where the point is infeasible: each remedy with its number.

The workbook's author is ``gfimu-design`` and it records the SHA-256 of its own parts: a
later run replaces only a workbook of the tool whose parts still match it, so a workbook a
buyer edited (a sheet of quotes added, a cell changed) is never lost
(:func:`gfimu_design.io.output_paths.check_workbook_file`).
"""

from __future__ import annotations

from pathlib import Path

from .columns import COLUMNS, DESIGN_SECTION, REQUIREMENT_SECTIONS, redundant
from .output_paths import (
    WORKBOOK_CREATOR,
    WORKBOOK_FINGERPRINT,
    atomic_output,
    check_workbook_file,
    workbook_fingerprint,
)
from .spreadsheet_safety import as_text_cells
from .units import datasheet

HEADER = ("line", "value", "SI value", "key")
SHEET_DESIGN_KEYS = ("bound", "grade", *dict(REQUIREMENT_SECTIONS)[DESIGN_SECTION])
WIDTHS = {"A": 44, "B": 16, "C": 16, "D": 34, "E": 70, "F": 60}


def _shown(record: dict, key: str) -> bool:
    """Whether line ``key`` is in the workbook: it has a value that says something."""
    return record.get(key) not in (None, "") and not redundant(key, record)


def _cells(key: str, value) -> tuple:
    """(label, datasheet text, SI value, key) of one record line."""
    label, kind = COLUMNS.get(key, (key, None))
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return label, str(value), None, key
    shown = datasheet(value, kind) if kind is not None else ""
    return label, shown or f"{value:.6g}", float(value), key


def _sheet(book, title: str, header: tuple):
    """A new worksheet with a bold, frozen header row and readable column widths."""
    from openpyxl.styles import Font

    sheet = book.create_sheet(title)
    sheet.append(header)
    for cell in sheet[1]:
        cell.font = Font(bold=True)
    sheet.freeze_panes = "A2"
    for column, width in WIDTHS.items():
        sheet.column_dimensions[column].width = width
    return sheet


def _append(sheet, values: tuple) -> None:
    """A row of ``values``, every text written as text (never a formula)."""
    sheet.append(values)
    as_text_cells(sheet[sheet.max_row])


def _requirement(book, record: dict) -> None:
    sheet = _sheet(book, "Requirement", (*HEADER, "what it means", "read it against"))
    for key in ("status", "reason", *SHEET_DESIGN_KEYS):
        if _shown(record, key):
            _append(sheet, _cells(key, record[key]))
    for line in record.get("sheet") or ():
        _append(sheet, (*_cells(line["key"], line["value_si"]), line["meaning"],
                      line["read_against"]))


def _all_values(book, record: dict) -> None:
    sheet = _sheet(book, "All values", ("section", *HEADER))
    for title, keys in REQUIREMENT_SECTIONS:
        for key in keys:
            if _shown(record, key):
                _append(sheet, (title, *_cells(key, record[key])))


def _ways_out(book, record: dict) -> None:
    if not record.get("remedies"):
        return
    sheet = _sheet(book, "Ways out", (*HEADER, "how"))
    for way in record["remedies"]:
        _append(sheet, (*_cells(way["key"], way["value_si"]), way["text"]))


def requirement_workbook(record: dict):
    """The workbook (openpyxl) of one requirement record (the JSON of ``requirements``)."""
    from openpyxl import Workbook
    from openpyxl.packaging.custom import StringProperty

    book = Workbook()
    book.remove(book.active)
    book.properties.creator = WORKBOOK_CREATOR
    book.properties.title = "gfimu-design requirement sheet"
    book.custom_doc_props.append(StringProperty(name=WORKBOOK_FINGERPRINT, value=_PLACEHOLDER))
    _requirement(book, record)
    _all_values(book, record)
    _ways_out(book, record)
    return book


def write_workbook(record: dict, path: str | Path) -> Path:
    """Write the workbook of ``record`` to ``path`` atomically, where the rules allow."""
    target = check_workbook_file(path)
    with atomic_output(target, folder=False, recheck=check_workbook_file) as temporary:
        requirement_workbook(record).save(temporary)
        _record_fingerprint(temporary)
    return target


_PLACEHOLDER = "0" * 64


def _record_fingerprint(path: Path) -> None:
    """Put the fingerprint of the saved workbook's parts (output_paths.workbook_fingerprint)
    in place of its placeholder: docProps/custom.xml rewritten, every other part copied as
    it is (so the fingerprint still holds)."""
    import zipfile

    fingerprint = workbook_fingerprint(path)
    assert fingerprint is not None, "a workbook just written can be read"
    with zipfile.ZipFile(path) as archive:
        parts = [(info, archive.read(info.filename)) for info in archive.infolist()]
    with zipfile.ZipFile(path, "w") as archive:
        for info, data in parts:
            if info.filename == "docProps/custom.xml":
                data = data.replace(_PLACEHOLDER.encode(), fingerprint.encode(), 1)
            archive.writestr(info, data)
