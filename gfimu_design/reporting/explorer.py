"""A trade-off to explore (issue 39 item 3): the page beside a sweep's report where a reader
moves the lever arm (and Δω*, ω*, the envelope, where they vary) and sees the sheet's lines,
the range needed, the cost and which catalogue parts remain feasible at that point.

Self-contained: the sweep's rows, already in datasheet units, are embedded as JSON, and a
page script of a few lines (no library: plotly, the one in the package lists, would put
4.8 MB of script — plotly 6.5.0's plotly.min.js, measured — in every committed report for
what a slider and a table do) shows the row
the sliders select. Each point's parts are checked as bought (:func:`gfimu_design.buying.
parts.check`: range, bandwidth, noise, bias and scale factor against the sheet); a part
whose range and bandwidth fit but not its other lines may still serve once the sheet is
re-allocated around it, which ``parts`` at that lever arm says.
"""

from __future__ import annotations

import json

import pandas as pd

from ..buying.parts import check
from ..buying.purchase import PurchaseTerms, measurement_range
from ..derivation.choices import ACCEPTED
from ..derivation.sweep import GROUP_COLUMNS
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from ..io.columns import COLUMNS
from ..io.units import ACCELERATION, datasheet

AXES = ("lever_arm_m", *GROUP_COLUMNS)
MAX_ROWS = 5000
"""The most points a page embeds (about 1 kB each); a larger sweep is explored by a coarser
one (its CSV holds every point)."""
LINES = tuple(TOLERANCE_KEYS[name] for name in TOLERANCES)


def explorable(table: pd.DataFrame) -> bool:
    """Whether ``table`` (an allocation table) is a trade-off to explore: more than one
    point, at most MAX_ROWS, with an axis that varies."""
    return 1 < len(table) <= MAX_ROWS and any(
        column in table and table[column].nunique() > 1 for column in AXES)


def _axes(table: pd.DataFrame) -> list[dict]:
    """Each varying axis: its key, label and values (SI, sorted) with their text."""
    axes = []
    for key in AXES:
        if key in table and table[key].nunique() > 1:
            values = sorted(table[key].unique())
            axes.append({"key": key, "label": COLUMNS[key][0],
                         "values": [datasheet(float(v), COLUMNS[key][1], 4) for v in values],
                         "si": [float(v) for v in values]})
    return axes


def _point(row: pd.Series, designs, terms: PurchaseTerms, parts: list) -> dict:
    """One row as the page shows it: status (and reason), cost, the sheet's lines, the
    range needed, and the parts that meet it as bought, or whose range and bandwidth fit."""
    solved = row.status in ACCEPTED
    meet: list[str] = []
    fit: list[str] = []
    shown = {"status": str(row.status), "reason": "" if solved else str(row.get("reason", "")),
             "cost": f"{float(row.cost):.4g}" if solved else "",
             "range": datasheet(float(measurement_range(row.force_parallel_m_s2,
                                                        terms.range_headroom)), ACCELERATION, 4),
             "lines": [[COLUMNS[key][0], datasheet(float(row[key]), COLUMNS[key][1], 4)
                        if solved else ""] for key in LINES],
             "meet": meet, "fit": fit}
    for part in parts if solved else ():
        checked = check(part, row, designs, terms)
        if checked["meets"]:
            meet.append(part.name)
        elif not {"range", "bandwidth"} & set(checked["failing"]):
            fit.append(part.name)
    return shown


def explorer_data(table: pd.DataFrame, designs, terms: PurchaseTerms, parts: list) -> dict:
    """The page's data: the axes, and each row at its index on every axis."""
    axes = _axes(table)
    rows = []
    for _, row in table.iterrows():
        at = [axis["si"].index(float(row[axis["key"]])) for axis in axes]
        rows.append({"at": at, **_point(row, designs, terms, parts)})
    return {"axes": [{k: a[k] for k in ("key", "label", "values")} for a in axes],
            "rows": rows, "grade": str(table.bound.iloc[0]) if "bound" in table else ""}


def explorer_html(title: str, data: dict) -> str:
    """The explorer page of ``data`` (:func:`explorer_data`), user text escaped."""
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader("gfimu_design.reporting", "templates"),
                             autoescape=True)
    embedded = json.dumps(data, ensure_ascii=False).replace("<", "\\u003c")  # no tag ends it
    return env.get_template("explorer.html").render(title=title, data=data, embedded=embedded)
