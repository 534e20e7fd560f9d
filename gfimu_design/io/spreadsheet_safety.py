"""Text that reaches a spreadsheet stays text: a cell that begins with ``=``, ``+``, ``-``,
``@``, a tab or a carriage return is a formula to Excel and LibreOffice (an array file
named ``=2+3*7``, a part named ``=HYPERLINK(…)``: CSV injection, OWASP).

The workbook writes every text cell as a text cell, whatever it begins with
(:func:`as_text_cells`); a CSV has no cell types, so a text field that would be evaluated
gets the OWASP prefix, a single quote (:func:`neutralised`), which a spreadsheet shows as
the text itself; a carriage return inside a field becomes a line feed, which the CSV writer
quotes (it quotes only the characters of its own line ending, and a reader would start a
new record, and a new formula, after a bare carriage return). Numbers are written as numbers
and left alone.
"""

from __future__ import annotations

import re

FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")
CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f]")
"""The control characters a worksheet cell cannot hold (openpyxl refuses them)."""


def printable(text: str) -> str:
    """``text`` with each control character a cell cannot hold as U+FFFD."""
    return CONTROL.sub("\ufffd", text)


def neutralised(text: str) -> str:
    """``text`` for a CSV field: carriage returns as line feeds, and a leading ``'`` where a
    spreadsheet would read it as a formula."""
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    return "'" + text if text.startswith(FORMULA_STARTS) else text


def neutralised_frame(frame):
    """A copy of the DataFrame ``frame`` with every text value :func:`neutralised`."""
    safe = frame.copy()
    for column in safe.columns:
        if not (safe[column].dtype == object or str(safe[column].dtype).startswith("str")):
            continue
        safe[column] = safe[column].map(lambda v: neutralised(v) if isinstance(v, str) else v)
    return safe


def as_text_cells(row) -> None:
    """Make every text cell of a worksheet row (openpyxl cells) a text cell: openpyxl takes
    a string that begins with ``=`` for a formula."""
    for cell in row:
        if isinstance(cell.value, str):
            cell.data_type = "s"
