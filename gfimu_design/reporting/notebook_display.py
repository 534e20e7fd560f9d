"""What a notebook shows of the API's answers (issue 39 item 3): a requirement as its sheet
(each line in its datasheet unit, what to read it against, its share of the worst error)
rather than "[1 rows x 54 columns]", a choice led by its buy and the chosen design's sheet,
and the trade-off of a sweep as its plots. Each is still the DataFrame it was (every column,
every method); only its rich display differs.
"""

from __future__ import annotations

import html

import pandas as pd

from ..io.columns import COLUMNS
from ..io.units import datasheet

SHOWN_ROWS = 10
"""Rows of a choice's designs shown under its sheet (all are in the frame)."""


def _value(key: str, value) -> str:
    kind = COLUMNS.get(key, (key, None))[1]
    if value is None:
        return ""
    return datasheet(float(value), kind, 4) if kind is not None else f"{value:.4g}"


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def sheet_html(record: dict) -> str:
    """A requirement record's sheet as a notebook shows it: its status (and whether it is
    buildable), then one row per line."""
    from ..derivation.tolerance_shares import sheet_shares

    said = [f"<p><b>{html.escape(str(record.get('bound', '')))} sheet</b>: "
            f"{html.escape(str(record.get('status', '')))}"
            + (f"; {'buildable' if record['buildable'] else 'not buildable as it stands'}: "
               f"{html.escape(str(record.get('buildable_reason', '')))}"
               if "buildable" in record else "") + "</p>"]
    shares = {}
    if record.get("status") in ("optimal", "optimal_inaccurate"):
        from ..derivation.tolerances import TOLERANCE_KEYS

        shares = {TOLERANCE_KEYS[s["tolerance"]]: s["share"]
                  for s in sheet_shares(pd.Series(record))}
    rows = [[COLUMNS.get(line["key"], (line["key"],))[0], _value(line["key"], line["value_si"]),
             f"{100 * shares[line['key']]:.1f} %" if line["key"] in shares else "",
             line.get("read_against", "")] for line in record.get("sheet") or ()]
    return "".join(said) + _table(["line", "limit", "share of the worst error",
                                   "read it against"], rows)


class RequirementFrame(pd.DataFrame):
    """The one-row requirement :func:`~gfimu_design.reporting.notebook.requirements`
    returns, shown as its sheet."""

    @property
    def _constructor(self):
        return pd.DataFrame  # a slice or a computed frame is a plain DataFrame

    def _repr_html_(self) -> str:
        record = self.iloc[0].to_dict()
        return (sheet_html(record) + f"<p>The whole record: {len(self.columns)} columns, "
                "SI, keys with their unit (<code>.iloc[0]</code>).</p>")


class DesignFrame(pd.DataFrame):
    """The designs :func:`~gfimu_design.reporting.notebook.choose` returns, shown led by the
    buy and the chosen design's sheet (pass/fail on each line)."""

    @property
    def _constructor(self):
        return pd.DataFrame

    def _repr_html_(self) -> str:
        from ..io.design_words import sheet_rows

        design = self.attrs.get("design")
        if design is None:
            return "<p><b>No design is ranked</b>: none meets Δω* here.</p>" + (
                pd.DataFrame(self)._repr_html_() or "")
        lines = [[r["line"], r["sheet"], r["the design gives"], r["given by"], r["pass/fail"]]
                 for r in sheet_rows(design)]
        shown = pd.DataFrame(self).head(SHOWN_ROWS)
        return (f"<p><b>{html.escape(self.attrs['buy'][:1].upper() + self.attrs['buy'][1:])}"
                "</b></p>" + _table(["line", "sheet", "the design gives", "given by",
                                     "pass/fail"], lines)
                + f"<p>{len(self)} designs ranked; the first {len(shown)}:</p>"
                + (shown._repr_html_() or ""))


class TradeoffPlot:
    """A sweep's trade-off as plots (size against cost with its Pareto fronts, and the
    budget's split per lever arm), shown in a notebook; ``svgs`` the SVG texts."""

    def __init__(self, table: pd.DataFrame):
        from . import plots

        self.svgs = [plots.pareto_plot(table), plots.budget_split_plot(table)]

    def _repr_html_(self) -> str:
        return "".join(f"<figure>{svg}</figure>" for svg in self.svgs)


def tradeoff_plot(table: pd.DataFrame) -> TradeoffPlot:
    """The plots of a sweep ``table`` (:func:`~gfimu_design.reporting.notebook.sweep`), for a
    notebook cell: ``g.tradeoff_plot(g.sweep(lever_arm="5 mm:300 mm:30:log"))``."""
    return TradeoffPlot(table)
