"""What a command prints: one :class:`Output` per command, rendered in one place as a table
for people (datasheet units beside SI), JSON or CSV (SI values, keys of
:mod:`gfimu_design.io.columns`)."""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass, field, replace

import numpy as np

from ..derivation.choices import CONTRIBUTOR_UNITS
from ..derivation.tolerances import TOLERANCE_KEYS
from ..errors import EXIT_INFEASIBLE, EXIT_OK
from ..io.columns import COLUMNS, REQUIREMENT_SECTIONS, redundant
from ..io.units import datasheet

PROG = "gfimu-design"
_BREAK = re.compile(r"\s*[\n\r\v\f\x1c-\x1e\x85\u2028\u2029]+\s*")
_UNSEEN = re.compile(r"[\x00-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")


def one_line(text: str) -> str:
    """``text`` as one line of a terminal, whatever a file or a library put in it: each line
    break (with the blanks around it) as one space, and every other control character (an
    escape that would move the cursor or recolour the terminal, a bidirectional override that
    would show a name backwards) as its escape, ``\\x1b``."""
    text = _BREAK.sub(" ", text).replace("\t", " ")
    return _UNSEEN.sub(lambda found: found.group().encode("unicode_escape").decode(), text)


def say(text: str) -> None:
    """Print ``text`` on stderr as :func:`one_line`: every message of the CLI is one line."""
    print(one_line(text), file=sys.stderr)


@dataclass
class Output:
    """What a command prints: one record, optional rows, and the exit status."""

    record: dict
    rows: list[dict] | None = None
    rows_name: str = "curve"
    exit_status: int = EXIT_OK
    message: str = ""
    row_keys: list[str] = field(default_factory=list)
    flat_rows: list[dict] | None = None  # the rows as a table or CSV shows them, if nested
    apart: tuple[str, str, list[dict], list[str]] | None = None
    """A second table, (JSON key, title for people, rows, the keys people see): in JSON a
    list beside the rows, in a table for people after them, not in a CSV."""
    detail: tuple[str, list[dict], list[str]] | None = None
    """For people only, between the record and the rows: (title, rows, keys), a record's
    nested part in words (``choose``: the chosen design's sheet, in JSON under ``design``)."""


def infeasible_status(infeasible: int, of: int, what: str) -> dict:
    """The exit status and message of a command whose ``infeasible`` points of ``of`` (its
    ``what``) are infeasible: EXIT_INFEASIBLE where any is (its output still written), as
    ``requirements`` exits for its one point."""
    if not infeasible:
        return {}
    return {"exit_status": EXIT_INFEASIBLE,
            "message": f"infeasible: {infeasible:,} of {of:,} {what}"}


def plain(value):
    """JSON/CSV-ready value: numpy scalars as Python values, NaN as None (through lists and
    dicts: the sheet's lines, the remedies)."""
    if isinstance(value, list):
        return [plain(item) for item in value]
    if isinstance(value, dict):
        return {key: plain(item) for key, item in value.items()}
    value = value.item() if isinstance(value, np.generic) else value
    return None if isinstance(value, float) and math.isnan(value) else value


def plain_rows(table) -> list[dict]:
    """The rows of a DataFrame as JSON/CSV-ready dicts."""
    return [{key: plain(value) for key, value in row.items()}
            for row in table.to_dict(orient="records")]


def _csv(rows: list[dict]) -> str:
    import csv  # here, as json below: only the format asked for is loaded
    import io

    from ..io.spreadsheet_safety import neutralised

    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows({key: neutralised(value) if isinstance(value, str) else value
                      for key, value in row.items()} for row in rows)
    return out.getvalue()


def _line(key: str, value, width: int) -> str:
    label, kind = COLUMNS[key]
    if isinstance(value, dict) and "text" in value:  # a record with its own words
        value = value["text"]
    if isinstance(value, float) and kind is None:
        return f"  {label:<{width}}  {value:.6g}"
    if kind is not None and isinstance(value, list) and value and all(
            isinstance(x, float) for x in value):  # a vector: each in its datasheet unit
        return f"  {label:<{width}}  " + ", ".join(datasheet(x, kind, 3) for x in value)
    if kind is None or not isinstance(value, float):
        return f"  {label:<{width}}  {'' if value is None else value}"
    return f"  {label:<{width}}  {value:<14.6g} {kind.si_unit:<10} {datasheet(value, kind)}"


def _table(title: str, record: dict) -> str:
    width = max(len(COLUMNS[key][0]) for key in record)
    return "\n".join([title] + [_line(key, value, width) for key, value in record.items()])


def _columns_table(rows: list[dict], keys: list[str] | None = None) -> str:
    """Rows for people: one column per key, in its datasheet unit (or SI and datasheet)."""
    keys = keys or list(rows[0])
    compact = len(keys) > 4
    header: list[str] = []
    cells: list[list[str]] = [[] for _ in rows]
    for key in keys:
        label, kind = COLUMNS[key]
        if kind is None or compact:
            header.append(label)
        else:
            header += [f"{label} ({kind.si_unit})", ""]
        for cell, row in zip(cells, rows):
            value = row[key]
            if isinstance(value, list):
                cell.append("; ".join(map(str, value)))
            elif kind is None or not isinstance(value, float):
                text = f"{value:.4g}" if isinstance(value, float) else str(value)
                cell.append("" if value is None else text)
            elif compact:
                cell.append(datasheet(value, kind) or f"{value:.4g}")
            else:
                cell += [f"{value:.6g}", datasheet(value, kind)]
    widths = [max(len(x) for x in col) for col in zip(header, *cells)]
    return "\n".join("  " + "  ".join(f"{x:>{w}}" for x, w in zip(line, widths)).rstrip()
                     for line in [header, *cells])


LISTS = ("sheet", "witness", "remedies", "yield_model", "yield_contributors", "yield_curve",
         "tolerance_shares", "design", "changes", "closest")
"""Keys whose values are lists or objects: in JSON, not in a CSV row."""

def _sheet_lines(lines: list[dict]) -> str:
    """The complete sheet for people: each line's value, what it means, what to read it
    against."""
    text = ["\nHow to read each line (what it means; the datasheet figure to compare)"]
    for line in lines:
        label, kind = COLUMNS[line["key"]]
        text += [f"  {label:<38} {datasheet(line['value_si'], kind) or line['value_si']:>14}",
                 f"      means: {line['meaning']}", f"      against: {line['read_against']}"]
    return "\n".join(text)


def _remedy_lines(ways: list[dict]) -> str:
    """The ways out of an infeasible point for people, each with its number."""
    text = ["\nWays out (each alone, everything else held)"]
    for way in ways:
        label, kind = COLUMNS[way["key"]]
        value = way["value_si"]
        shown = "" if value is None else (datasheet(value, kind) or f"{value:.4g}")
        text.append(f"  {label:<38} {shown:>14}  {way['text']}")
    return "\n".join(text)


CONTRIBUTOR_TITLES = {
    "yield_contributors": (f"What the failures come from (each tolerance's share of the change "
                           f"of ω_j² at the failing units' worst states; where fewer than "
                           f"{CONTRIBUTOR_UNITS} fail, the {CONTRIBUTOR_UNITS} worst units')"),
    "tolerance_shares": ("What the worst error comes from (each tolerance's share of the "
                         "change of ω_j² at the worst state the joint search found; they "
                         "add up to 100 %)")}


def _contributor_lines(key: str, shares: list[dict]) -> str:
    """Each tolerance's share of the failures (``yield_contributors``) or of the joint
    worst state's error (``tolerance_shares``), ranked."""
    text = [f"\n{CONTRIBUTOR_TITLES[key]}"]
    for share in shares:
        label = COLUMNS[TOLERANCE_KEYS[share["tolerance"]]][0]
        text.append(f"  {label:<38} {100.0 * share['share']:>6.1f} %")
    return "\n".join(text)


def _requirements_table(record: dict) -> str:
    parts = [f"{PROG} requirements"]
    if "buildable" in record:  # the first line: can it be bought and built as it stands
        parts.append(f"  {'buildable' if record['buildable'] else 'not buildable as it stands'}"
                     f": {record['buildable_reason']}")
    for title, keys in REQUIREMENT_SECTIONS:
        present = {key: record[key] for key in keys
                   if record.get(key) is not None and not redundant(key, record)}
        if any(value not in (None, "") for value in present.values()):
            parts.append(_table(f"\n{title}", present))
        if title == "What it stands on" and record.get("sheet"):
            parts.append(_sheet_lines(record["sheet"]))
        if title.startswith("Yield") and record.get("yield_contributors"):
            parts.append(_contributor_lines("yield_contributors", record["yield_contributors"]))
        if title.startswith("Joint worst case") and record.get("tolerance_shares"):
            parts.append(_contributor_lines("tolerance_shares", record["tolerance_shares"]))
        if title == "Optimum" and record.get("remedies"):
            parts.append(_remedy_lines(record["remedies"]))
    return "\n".join(parts)


def _on_one_line(value):
    """``value`` for a table people read on a terminal: every text in it (a part's or a
    route's name from a user's file) :func:`one_line`, through lists, tuples, dicts and an
    :class:`Output`'s tables."""
    if isinstance(value, str):
        return one_line(value)
    if isinstance(value, Output):
        return replace(value, detail=_on_one_line(value.detail), apart=_on_one_line(value.apart))
    if isinstance(value, (list, tuple)):
        return type(value)(_on_one_line(item) for item in value)
    if isinstance(value, dict):
        return {key: _on_one_line(item) for key, item in value.items()}
    return value


def render(command: str, output: Output, fmt: str) -> str:
    """The text ``command`` prints for ``output`` in format ``fmt``."""
    record, rows = output.record, output.rows
    if fmt != "json" and output.flat_rows is not None:
        rows = output.flat_rows
    if fmt == "json":
        data = {k: plain(v) for k, v in record.items()}
        if rows is not None:
            data[output.rows_name] = [{k: plain(v) for k, v in row.items()} for row in rows]
        if output.apart is not None:
            data[output.apart[0]] = plain(output.apart[2])
        from ..io.strict_json import dumps

        return dumps(data, indent=2)
    if fmt == "csv":
        if rows and output.rows_name != "curve":
            return _csv(rows).rstrip("\n")
        record = {k: v for k, v in record.items() if k not in LISTS}
        return _csv([{**record, **row} for row in rows] if rows else [record]).rstrip("\n")
    record, rows, output = _on_one_line(record), _on_one_line(rows), _on_one_line(output)
    if command == "requirements":
        return _requirements_table(record)
    text = _table(f"{PROG} {command}", {k: v for k, v in record.items()
                                         if k not in ("design", "changes", "closest")})
    if output.detail is not None:
        text += f"\n\n{output.detail[0]}\n" + _columns_table(output.detail[1], output.detail[2])
    if rows:
        text += "\n\n" + _columns_table(rows, output.row_keys or None)
    if output.apart is not None and output.apart[2]:
        text += f"\n\n{output.apart[1]}\n" + _columns_table(output.apart[2], output.apart[3])
    return text
