"""The requirement sheet as an ``.xlsx`` workbook a buyer can forward (openpyxl).

Four worksheets. The first is for purchasing; the others hold each value in its datasheet
unit beside its SI value (to 16 significant digits, as openpyxl writes numbers) and key
(:mod:`gfimu_design.io.columns`), so that a reader and a tool read the same numbers:

``Purchase specification``
    A header block to fill (project, revision, author, approval; the date and the tool
    filled), the decision (the buy, or whether the sheet is buildable and why), then one row
    per line a purchase order carries: the quantity asked, the limit as a number in the
    datasheet's unit rounded as a datasheet prints it (3 significant digits, rounded the
    strict way: a limit at most down, one at least up, so the rounded figure is never looser
    than the sheet), the chosen part's figure in the same unit and pass/fail (for a chosen
    design), what to read it against and what it means; then the calibration route, the
    rates covered, and the inputs as the user typed them. Numbers stay numbers; A4
    landscape, one page wide.
``Requirement``
    The buy sheet: for a chosen design (``choose --out``), the buy sentence and the design
    first (keys ``design.<key>``) and, on every line, what the design gives, by whom, and
    pass or fail; then whether the sheet is buildable as it stands and why; then the design
    point and the quantities an order needs (how many
    accelerometers, at how many points, the noise bandwidth and k, the temperature span),
    then one row per line a purchase order carries (measurement range, the six tolerances):
    the value, what it means, the datasheet figure to read it against, and the value again
    as a number in its datasheet unit (``number``, ``unit``: a spreadsheet computes with
    it); the calibration route its ε and η call for; the tool, its version and the date
    last; set up to print on A4, landscape, one page wide, the header on every page.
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

import math
from datetime import date
from pathlib import Path

from ..version import __version__
from .columns import COLUMNS, DESIGN_SECTION, REQUIREMENT_SECTIONS, redundant
from .design_words import PASSES
from .output_paths import (
    WORKBOOK_CREATOR,
    WORKBOOK_FINGERPRINT,
    atomic_output,
    check_workbook_file,
    workbook_fingerprint,
)
from .part_verdicts import LINE_LABELS
from .spreadsheet_safety import as_text_cells, printable
from .units import datasheet, datasheet_unit

HEADER = ("line", "value", "SI value", "key")
SHEET_DESIGN_KEYS = ("bound", "grade", *dict(REQUIREMENT_SECTIONS)[DESIGN_SECTION])
ORDER_KEYS = ("accelerometers", "accelerometer_sites", "noise_bandwidth_hz", "noise_sigmas",
              "temperature_low_c", "temperature_high_c", "yield_asked", "yield_lower_bound",
              "yield_model")
"""The quantities of an order beside the sheet's lines (buying.purchase.PURCHASE_KEYS;
for a yield sheet, the yield asked, what is certified and the production model it assumes)."""
WIDTHS = {"A": 44, "B": 16, "C": 16, "D": 34, "E": 70, "F": 60, "G": 12, "H": 10, "I": 16,
          "J": 40, "K": 10}
DESIGN_LINES = ("part", "maker", "revision", "source", "packages", "layout", "lever_arm_m",
                "housing", "calibration_route", "route_misalignment_rad", "route_position_m",
                "certified_upper_rad_s", "margin", "assumed")
"""The design a sheet is for (``choose --out``), above the sheet's lines: its keys are
``design.<key>`` in the workbook (the sheet's own certified bound is another figure)."""
GIVEN_HEADER = ("the design gives", "given by", "pass/fail")


def _shown(record: dict, key: str) -> bool:
    """Whether line ``key`` is in the workbook: it has a value that says something."""
    return record.get(key) not in (None, "") and not redundant(key, record)


def _cells(key: str, value) -> tuple:
    """(label, datasheet text, SI value, key) of one record line."""
    label, kind = COLUMNS.get(key, (key, None))
    if isinstance(value, dict) and "text" in value:  # a record with its own words
        value = value["text"]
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
    """A row of ``values``, every text written as text (never a formula), a control
    character a cell cannot hold (a route or array name a user typed) shown as U+FFFD."""
    sheet.append(tuple(printable(value) if isinstance(value, str) else value
                       for value in values))
    as_text_cells(sheet[sheet.max_row])


def _number(key: str, value) -> tuple:
    """(number in its datasheet unit, the unit) of a line; () where it has no unit."""
    kind = COLUMNS.get(key, (key, None))[1]
    if kind is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return ()
    unit, factor = datasheet_unit(float(value), kind)
    return (float(value) / factor, unit)


def _design(sheet, design: dict) -> None:
    """The buy and the design a sheet is for, first (``choose --out``)."""
    _append(sheet, ("buy", design["buy"], None, "buy"))
    for key in DESIGN_LINES:
        value = design.get(key)
        if isinstance(value, list):  # the lines assumed
            value = ", ".join(LINE_LABELS[line] for line in value)
        if value not in (None, "", []):
            label, shown, number, _ = _cells(key, value)
            _append(sheet, (label, shown, number, f"design.{key}"))


def _given(line: dict) -> tuple:
    """What the design gives for a sheet line, by whom, and pass/fail (() without a design)."""
    if "given_si" not in line:
        return ()
    given = "" if line["given_si"] is None else _cells(line["key"], line["given_si"])[1]
    return (given, line["given_by"], PASSES[line["passes"]])


def _requirement(book, record: dict) -> None:
    design = record.get("design")
    sheet = _sheet(book, "Requirement", (*HEADER, "what it means", "read it against",
                                         "number", "unit", *(GIVEN_HEADER if design else ())))
    if design:
        _design(sheet, design)
    lines = {line["key"] for line in record.get("sheet") or ()}
    for key in ("status", "reason", "buildable", "buildable_reason", *SHEET_DESIGN_KEYS,
                *ORDER_KEYS):
        if _shown(record, key) and key not in lines:
            _append(sheet, (*_cells(key, record[key]), "", "", *_number(key, record[key])))
    for line in record.get("sheet") or ():
        number = _number(line["key"], line["value_si"]) or ("", "")
        _append(sheet, (*_cells(line["key"], line["value_si"]), line["meaning"],
                        line["read_against"], *number, *_given(line)))
    for key in ("rate_directions", "calibration_route", "calibration_reason"):
        if _shown(record, key):
            _append(sheet, _cells(key, record[key]))
    made = f"gfimu-design {__version__}, {date.today().isoformat()}"
    _append(sheet, ("made by", made, None, "made_by"))
    _print_setup(sheet, made)


def _print_setup(sheet, made: str) -> None:
    """A4, landscape, one page wide, the header row on every page, the maker in the footer."""
    sheet.page_setup.paperSize = sheet.PAPERSIZE_A4
    sheet.page_setup.orientation = sheet.ORIENTATION_LANDSCAPE
    sheet.page_setup.fitToWidth, sheet.page_setup.fitToHeight = 1, 0
    sheet.sheet_properties.pageSetUpPr.fitToPage = True
    sheet.print_title_rows = "1:1"
    sheet.oddFooter.left.text = made
    sheet.oddFooter.right.text = "page &P of &N"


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


PURCHASE_HEADER = ("item", "quantity", "requirement", "limit", "unit", "chosen part's figure",
                   "pass/fail", "read it against", "what it means")
PURCHASE_WIDTHS = {"A": 36, "B": 10, "C": 18, "D": 12, "E": 10, "F": 14, "G": 12, "H": 48,
                   "I": 70}
HEADER_FIELDS = ("Project", "Revision", "Date", "Author", "Approved by")
AT_LEAST = ("measurement_range_m_s2", "noise_bandwidth_hz")
"""Lines that are lower limits (≥); every other line of a sheet is an upper limit (≤)."""
PRINTED_DIGITS = 3


def strict_round(value: float, at_least: bool, digits: int = PRINTED_DIGITS) -> float:
    """``value`` to ``digits`` significant digits, rounded so that it stays sufficient: up
    for a lower limit (``at_least``), down for an upper one."""
    if value == 0.0 or not math.isfinite(value):
        return value
    step = 10.0 ** (math.floor(math.log10(abs(value))) - digits + 1)
    rounded = (math.ceil if at_least else math.floor)(value / step * (1 - 1e-12 if at_least
                                                                          else 1 + 1e-12))
    shown = float(f"{rounded * step:.{digits}g}")
    if (shown < value) if at_least else (shown > value):  # the product's last bit
        shown = float(f"{(rounded + (1 if at_least else -1)) * step:.{digits}g}")
    return shown


def _limit(key: str, value: float, given: float | None) -> tuple:
    """(requirement text, limit, unit, SI value of one unit) of a sheet line: to
    PRINTED_DIGITS, or as many more as keep a figure ``given`` that meets the limit on the
    right side of it (a sheet re-solved around a part sits at the part's figure)."""
    at_least = key in AT_LEAST
    if key == "noise_bandwidth_hz":
        unit, per = "Hz", 1.0
    else:
        kind = COLUMNS[key][1]
        assert kind is not None, f"sheet line {key} has a unit"
        unit, per = datasheet_unit(float(value), kind)
    for digits in range(PRINTED_DIGITS, 16):
        limit = strict_round(float(value) / per, at_least, digits)
        if given is None or ((given < value) if at_least else (given > value)):
            break  # no figure, or one that fails: the limit as a datasheet prints it
        if (given / per >= limit) if at_least else (given / per <= limit):
            break
    return (f"{'≥' if at_least else '≤'} {limit:g} {unit}", limit, unit, per)


def _purchase_header(sheet, record: dict, made: str) -> None:
    """The block a purchasing office fills (project, revision, author, approval), the date,
    the tool, and the decision this sheet carries."""
    from openpyxl.styles import Alignment, Font

    _append(sheet, ("Purchase specification: accelerometers of a gyro-free IMU",))
    sheet["A1"].font = Font(bold=True, size=14)
    filled = {"Date": date.today().isoformat()}
    for field in HEADER_FIELDS:
        _append(sheet, (field, filled.get(field, "")))
        sheet.cell(sheet.max_row, 1).font = Font(bold=True)
    design = record.get("design")
    decision = design["buy"] if design else (
        ("buildable: " if record.get("buildable") else "not buildable as it stands: ")
        + str(record.get("buildable_reason", "")) if "buildable" in record
        else f"{record.get('status', '')}: {record.get('reason') or ''}")
    for label, text in (("Decision", decision), ("Made by", made)):
        _append(sheet, (label, text))
        sheet.cell(sheet.max_row, 1).font = Font(bold=True)
        sheet.merge_cells(start_row=sheet.max_row, start_column=2, end_row=sheet.max_row,
                          end_column=len(PURCHASE_HEADER))
        sheet.cell(sheet.max_row, 2).alignment = Alignment(wrap_text=True, vertical="top")
    sheet.row_dimensions[sheet.max_row - 1].height = 15 * (1 + len(decision) // 180)
    _append(sheet, ())


def _purchase_lines(sheet, record: dict) -> None:
    """One row per sheet line: quantity, limit, the chosen part's figure and pass/fail."""
    from openpyxl.styles import Alignment, Font

    _append(sheet, PURCHASE_HEADER)
    for cell in sheet[sheet.max_row]:
        cell.font = Font(bold=True)
    sheet.freeze_panes = f"A{sheet.max_row + 1}"
    sheet.print_title_rows = f"{sheet.max_row}:{sheet.max_row}"
    quantity = record.get("accelerometers")
    for line in record.get("sheet") or ():
        given = line.get("given_si")
        text, limit, unit, per = _limit(line["key"], line["value_si"], given)
        figure = "" if given is None else float(f"{given / per:.6g}")
        verdict = PASSES[line["passes"]] if "passes" in line else ""
        _append(sheet, (COLUMNS.get(line["key"], (line["key"],))[0], quantity, text, limit,
                        unit, figure, verdict, line["read_against"], line["meaning"]))
        for cell in sheet[sheet.max_row]:
            cell.alignment = Alignment(wrap_text=True, vertical="top")


def _purchase(book, record: dict, typed: tuple) -> None:
    """The first worksheet: the purchase specification (module docstring)."""
    sheet = book.create_sheet("Purchase specification")
    for column, width in PURCHASE_WIDTHS.items():
        sheet.column_dimensions[column].width = width
    made = f"gfimu-design {__version__}, {date.today().isoformat()}"
    _purchase_header(sheet, record, made)
    _purchase_lines(sheet, record)
    _append(sheet, ())
    design = record.get("design") or {}
    for label, value in (("calibration route", design.get("calibration_route")
                          or record.get("calibration_route")),
                         ("rates the sheet covers", record.get("rate_directions")),
                         *((f"input, as typed: {what}", text) for what, text in typed)):
        if value:
            _append(sheet, (label, value))
            sheet.merge_cells(start_row=sheet.max_row, start_column=2, end_row=sheet.max_row,
                              end_column=len(PURCHASE_HEADER))
            sheet.row_dimensions[sheet.max_row].height = 15 * (
                str(value).count("\n") + 1 + len(str(value)) // 180)
    _print_setup(sheet, made)


def design_workbook_record(design: dict, buy: str) -> dict:
    """The record a chosen design's workbook is written from: its sheet's requirement
    record, with the design (and its buy sentence) under ``design``."""
    return {**design["requirement"], "design": {
        **{key: value for key, value in design.items() if key != "requirement"}, "buy": buy}}


def requirement_workbook(record: dict, typed: tuple[tuple[str, str], ...] = ()):
    """The workbook (openpyxl) of one requirement record (the JSON of ``requirements``; for
    a chosen design, :func:`design_workbook_record`), with the inputs as ``typed``."""
    from openpyxl import Workbook
    from openpyxl.packaging.custom import StringProperty

    book = Workbook()
    book.remove(book.active)
    book.properties.creator = WORKBOOK_CREATOR
    book.properties.title = "gfimu-design requirement sheet"
    book.custom_doc_props.append(StringProperty(name=WORKBOOK_FINGERPRINT, value=_PLACEHOLDER))
    _purchase(book, record, typed)
    _requirement(book, record)
    _all_values(book, record)
    _ways_out(book, record)
    return book


def write_workbook(record: dict, path: str | Path,
                   typed: tuple[tuple[str, str], ...] = ()) -> Path:
    """Write the workbook of ``record`` (the inputs as ``typed``) to ``path`` atomically,
    where the rules allow."""
    target = check_workbook_file(path)
    with atomic_output(target, folder=False, recheck=check_workbook_file) as temporary:
        requirement_workbook(record, typed).save(temporary)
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
