"""The report page: one self-contained HTML file (inline SVG and CSS; no scripts, fonts or
network) made from DataFrames alone, so a notebook can report tables it computed itself."""

from __future__ import annotations

import json
import math
import re
from datetime import UTC, datetime

import jinja2
import numpy as np
import pandas as pd

from ..buying.purchase import PurchaseTerms, meanings, read_against
from ..derivation.choices import ACCEPTED
from ..derivation.tolerance_shares import sheet_shares
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from ..derivation.yield_allocation import decoded, production_of
from ..errors import InputError
from ..io.columns import COLUMNS
from ..io.fields import FIELDS
from ..io.units import ACCELERATION, ANGLE, ANGULAR_RATE, LENGTH, RATIO, Kind, datasheet
from ..physics.array import AccelerometerArray
from ..physics.builtin_layouts import layout
from ..version import __version__
from . import plots
from .requirement_sheet import requirement_sheet

MAX_ROWS_SHOWN = 60
ALLOCATION_SHOWN = ("status", "lever_arm_m", "omega_min_rad_s", "rate_error_rad_s",
                    "omega_max_rad_s", "accel_error_budget_m_s2",
                    *(TOLERANCE_KEYS[n] for n in TOLERANCES), "cost", "pareto",
                    "yield_lower_bound", "units_drawn", "units_failing", "ppm_out_of_spec",
                    "cpk", "joint_cost_ratio")
SHOWN = {"allocation": ALLOCATION_SHOWN,
         "parts": ("part", "verdict", "best_rate_error_rad_s", "lever_arm_min_m",
                   "calibration_route", "misalignment_tol_rad", "position_tol_m",
                   "certified_upper_rad_s", "margin", "range_m_s2", "failing", "not_given",
                   "noise_density_margin", "bias_margin", "scale_factor_margin",
                   "reallocation_status", "reallocation_reason"),
         "verification": ("bound", "draws", "samples", "rate_error_rad_s",
                          "max_rate_error_rad_s", "p999_rate_error_rad_s", "fraction_above",
                          "margin", "verdict"),
         "layouts": ("layout", "accelerometers", "lever_arm_m", "convention",
                     "rate_error_coefficient", "omega_minmin_rad_s", "accel_error_budget_m_s2",
                     "misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2", "status",
                     "cost_per_accelerometer", "cost"),
         "layout_optimisation": ("layout", "start", "accelerometers", "housing", "lever_arm_m",
                                 "criterion", "criterion_value", "status", "reason", "cost",
                                 "cost_ratio", *(TOLERANCE_KEYS[n] for n in TOLERANCES),
                                 "crb_worst_component", "crb_largest", "crb_isotropic",
                                 "rate_directions")}
"""The columns a report shows of a table of each kind (every column for other kinds; the CSV
beside the report has them all: a layout's positions and axes are in its plot and its CSV,
not written out in metres on the page)."""

TRANSPOSE_COLUMNS = 6
"""A one-row table of more columns than this is shown transposed: a line per column."""
_SI_QUANTITY = re.compile(r"(?<![\w.])([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?) "
                          r"(m/s\^2|rad/s|rad|m)(?![\w/^²])")
_SI_KINDS = {"m/s^2": ACCELERATION, "rad/s": ANGULAR_RATE, "rad": ANGLE, "m": LENGTH}


def in_datasheet_units(text: str) -> str:
    """``text`` (a reason) with each SI quantity in it written in its datasheet unit, e.g.
    ``0.00289 m/s^2`` -> ``294.7 µg``."""
    return _SI_QUANTITY.sub(lambda m: datasheet(float(m.group(1)), _SI_KINDS[m.group(2)])
                            or m.group(0), text)


NAMED_LINES = ("failing", "not_given", "assumed")
"""Columns that list sheet lines by name ("noise_density; bias"): shown by their labels."""


def _worded(key: str, value):
    """A cell of a NAMED_LINES column with each line's label, not its name."""
    if key not in NAMED_LINES or not isinstance(value, str):
        return value
    return "; ".join(COLUMNS[TOLERANCE_KEYS[name]][0] if name in TOLERANCE_KEYS else name
                     for name in value.split("; ") if name)


def _cell(value, kind: Kind | None) -> dict:
    if isinstance(value, (bool, np.bool_)):
        return {"value": "yes" if value else "", "text": True}
    if isinstance(value, str):
        return {"value": in_datasheet_units(value), "text": True,
                "bad": value in ("infeasible", "unbounded", "solver_error")}
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return {"value": "", "text": False}
    if kind is None:
        return {"value": f"{value:.4g}", "text": False}
    return {"value": datasheet(float(value), kind) or f"{value:.6g} {kind.si_unit}",
            "text": False}


FOR_TOOLS = ("key", "sheet_si", "given_si")
"""Columns kept for tools (a line's key and SI values): in the CSV beside the page, not on it."""
LONG_TEXT = 50
"""A text column of longer values, and of few distinct ones, is shown by footnote letters."""
MAX_COLUMNS = 8
"""A table of more columns is shown in parts of at most this many, its first column (what
names a row) repeated in each, so that no table is cut at 1280 px or on an A4 page."""


def _table_view(name: str, kind: str, table: pd.DataFrame) -> dict:
    keys = [k for k in SHOWN.get(kind, table.columns) if k in table.columns
            and k not in FOR_TOOLS]
    keys += [k for k in table.columns if k not in COLUMNS and k not in keys  # a user's own
             and k not in FOR_TOOLS]
    shown = table.head(MAX_ROWS_SHOWN)
    view = {"name": name, "kind": kind, "rows": len(table), "verdict": verdict(kind, table),
            "truncated": len(table) > MAX_ROWS_SHOWN, "figures": figures(kind, table),
            "same": [], "empty": [], "footnotes": [], "parts": []}
    if not len(table):  # the verdict says there is none: no empty table of headers
        return view
    if len(table) == 1 and len(keys) > TRANSPOSE_COLUMNS:  # a line per column
        row = _readable(table.iloc[0])
        view["lines"] = [(_label(k), _cell(row[k], _kind(k))) for k in keys
                         if k in row and _cell(row[k], _kind(k))["value"] != ""]
        return view
    if len(shown) > 1:
        keys = _collapsed(view, shown, keys)
    cells = {k: [_cell(_worded(k, value), _kind(k)) for value in shown[k]] for k in keys}
    for key in keys:
        _footnoted(view, _label(key), cells[key])
    view["parts"] = [{"header": [_label(k) for k in part],
                      "cells": [[cells[k][i] for k in part] for i in range(len(shown))]}
                     for part in _column_parts(keys)]
    return view


def _collapsed(view: dict, shown: pd.DataFrame, keys: list[str]) -> list[str]:
    """``keys`` less the columns empty in every row (named in ``view["empty"]``) and those
    of one value in every row (``view["same"]``: label and value, said once above the
    table, not in each row)."""
    kept = []
    for key in keys:
        values = {_cell(value, _kind(key))["value"] for value in shown[key]}
        if values == {""}:
            view["empty"].append(_label(key))
        elif len(values) == 1:
            view["same"].append((_label(key), values.pop()))
        else:
            kept.append(key)
    return kept or keys[:1]


def _footnoted(view: dict, label: str, cells: list[dict]) -> None:
    """A column of long text repeated in its rows, of at most four distinct values, shown as
    footnote letters: each value said once under the table (``view["footnotes"]``), not in
    every row."""
    given = [cell["value"] for cell in cells if cell["value"]]
    values = list(dict.fromkeys(given))
    if (len(values) == len(given) or len(values) > 4
            or max(len(v) for v in values) <= LONG_TEXT):
        return
    letters = {value: f"{label} ({chr(ord('a') + i + len(view['footnotes']))})"
               for i, value in enumerate(values)}
    for cell in cells:
        if cell["value"]:
            cell["value"] = letters[cell["value"]].rsplit(" ", 1)[1]
    view["footnotes"] += [(letter, value) for value, letter in letters.items()]


def _column_parts(keys: list[str]) -> list[list[str]]:
    """``keys`` in parts of at most MAX_COLUMNS, each led by the first key."""
    first, rest = keys[0], keys[1:]
    step = MAX_COLUMNS - 1
    return [[first, *rest[i:i + step]] for i in range(0, len(rest), step)] or [[first]]


def _readable(row: pd.Series) -> pd.Series:
    """A row as people read it: a yield sheet's production model in its words, the shares,
    curve and contributors left to their plots."""
    row = row.drop([key for key in ("yield_curve", "yield_contributors", "tolerance_shares")
                    if key in row])
    if isinstance(row.get("yield_model"), str):
        row["yield_model"] = json.loads(row["yield_model"])["text"]
    return row


def _label(key: str) -> str:
    """The label people read for column ``key`` (a column of the user's own: its name)."""
    return COLUMNS[key][0] if key in COLUMNS else key


def _kind(key: str) -> Kind | None:
    """The kind of column ``key``, None for a column of the user's own."""
    return COLUMNS[key][1] if key in COLUMNS else None


def verdict(kind: str, table: pd.DataFrame) -> str:
    """One line on what a table says, in datasheet units: a requirement's status, a
    proof's verdicts, how many parts meet the sheet, the layouts' k."""
    if kind == "allocation":
        return _allocation_verdict(table)
    if kind == "verification":
        return "; ".join(f"{r.bound}: {r.verdict}" for r in table.itertuples()
                         if r.draws in ("all", "none"))
    if kind == "parts":
        return _parts_verdict(table)
    if kind == "choose":
        return _choose_verdict(table)
    if kind == "layout_optimisation":
        first = table.iloc[0]
        return (f"{first.layout}: {first.status}, tolerance cost {first.cost:.4g} (Σ weight·"
                f"(reference/t)^exponent over the sheet's lines: relative, lower is cheaper), "
                f"{first.cost_ratio:.3g}× the best built-in layout's; worst-direction "
                f"Cramér–Rao bound {first.crb_worst_component:.3g} σ/(v·|ω|)")
    if kind == "layouts":
        observed = table[table.observes_rate]
        cheapest = observed.loc[observed.cost.idxmin()] if observed.cost.notna().any() else None
        return (", ".join(f"{r.layout} k = {r.rate_error_coefficient:.4g}"
                          for r in observed.itertuples())
                + (f"; least cost: {cheapest.layout}" if cheapest is not None else ""))
    return f"{len(table)} rows"


def _parts_verdict(table: pd.DataFrame) -> str:
    """How many parts can be used here and which, and how many meet the sheet as bought."""
    usable = list(table.part[table.usable]) if "usable" in table else []
    meets = list(table.part[table.meets])
    return (f"{len(usable)} of {len(table)} parts usable here"
            + (f" ({', '.join(usable)})" if usable else "")
            + f"; {len(meets)} meet the sheet as bought, without re-allocating"
            + (f" ({', '.join(meets)})" if meets else ""))


def _choose_verdict(table: pd.DataFrame) -> str:
    """A choice's tables in a line: the chosen design's sheet (how many lines pass), the
    changes that would work, or the designs found (how many, how many on the front)."""
    if "pass/fail" in table:
        counts = table["pass/fail"].value_counts()
        return f"{len(table)} lines: " + ", ".join(f"{n} {word}" for word, n in counts.items())
    if "change" in table:
        return f"{len(table)} change(s) that would work, each alone"
    if not len(table):
        return "none"
    if "needs" in table:
        return (f"{len(table)} designs that would meet Δω* if the part gives what its "
                "datasheet does not (ask the vendor, or state a value with --assume)")
    front = f"; {int(table.pareto.sum())} on the size–cost Pareto front" if (
        "pareto" in table) else ""
    return f"{len(table)} designs certified to meet Δω*{front}"


def _allocation_verdict(table: pd.DataFrame) -> str:
    feasible = table.status.isin(ACCEPTED)
    if len(table) == 1:
        row = table.iloc[0]
        return (f"{row.status}, cost {row.cost:.4g}" if feasible.iloc[0] else
                f"{row.status}: {in_datasheet_units(str(row.reason))}")
    text = f"{int(feasible.sum())} of {len(table)} points feasible"
    if feasible.any() and table.lever_arm_m.nunique() > 1:
        text += (f"; the smallest feasible lever arm "
                 f"{datasheet(float(table.lever_arm_m[feasible].min()), LENGTH)}")
    return text


def figures(kind: str, table: pd.DataFrame) -> list[str]:
    """The SVG plots of a table of ``kind`` (none where a plot would say nothing)."""
    if kind == "omega_minmin" and len(table) > 1:
        return [plots.omega_minmin_plot(table)]
    if kind == "region":
        return [plots.region_plot(table)]
    if kind == "budget":
        return [plots.budget_plot(table)]
    if kind == "layouts":
        return [plots.arrays_plot([(name, layout(name, v)) for name, v in
                                   zip(table.layout, table.lever_arm_m)])]
    if kind == "layout_optimisation":
        return [plots.arrays_plot([(row.layout, AccelerometerArray(
            np.array(json.loads(row.positions_m)), np.array(json.loads(row.axes))))
            for row in table.itertuples()])]
    if kind == "verification" and table.max_rate_error_rad_s.notna().any():
        return [plots.verification_plot(table)]
    if kind == "allocation" and "yield_curve" in table.columns and len(table) == 1:
        return _yield_figures(table.iloc[0])
    if kind == "allocation" and table.lever_arm_m.nunique() > 1:
        found = [plots.budget_split_plot(table)]
        if table.pareto.any():
            found.append(plots.pareto_plot(table))
        if len(plots.varying(table)) == 1:
            found.append(plots.feasibility_map(table, plots.varying(table)[0]))
        return found
    return []


def _yield_figures(row: pd.Series) -> list[str]:
    """The yield curve and the contributors of a yield sheet (their JSON text in the row)."""
    if not isinstance(row.yield_curve, str):
        return []
    curve, shares = (json.loads(row[key]) for key in ("yield_curve", "yield_contributors"))
    return [plots.yield_curve_plot(curve, float(row.rate_error_rad_s), float(row.yield_asked)),
            plots.contributors_plot(shares)]


def _yield_summary(row: pd.Series) -> str:
    """What a yield sheet's certification found, in one sentence."""
    model = json.loads(row.yield_model)["text"]
    return (f" Yield: at least {row.yield_lower_bound:.3%} of units meet Δω* at every state "
            f"(95 % Clopper–Pearson bound; {row.yield_asked:.2%} asked), "
            f"{row.units_failing:.0f} of {row.units_drawn:.0f} fresh units beyond it, "
            f"{row.ppm_out_of_spec:.0f} ppm (at most {row.ppm_upper_bound:.0f} ppm), "
            f"Cpk {row.cpk:.3g}; production model: {model}.")


def _shown(row: pd.Series, key: str) -> str:
    """A row's value in its datasheet unit."""
    return datasheet(float(row[key]), COLUMNS[key][1])


SHARES_TEXT = {"tolerance_shares": ("share of the worst state's change of ω_j², %",
                                    "Contributors to the worst state's rate error"),
               "yield_contributors": ("share of the change of ω_j² at the failing units' "
                                      "worst states, %", "What the failures come from"),
               None: ("share of the worst-case accelerometer error, %",
                      "Contributors to the worst-case error")}
"""The chart of a sheet's tolerance shares, by where the shares come from (axis, title)."""


def _sheet_summary(row: pd.Series) -> str:
    """What a single point's sheet is and what certifies it, in one paragraph."""
    summary = (f"Budget ΔA^maxmax = {_shown(row, 'accel_error_budget_m_s2')} at lever arm "
               f"{_shown(row, 'lever_arm_m')}, ω* = {_shown(row, 'omega_min_rad_s')}, Δω* = "
               f"{_shown(row, 'rate_error_rad_s')}; "
               f"{row.convention} convention, {row.bound} installation bound, "
               f"{row.combination} combination; status {row.status}.")
    if row.status not in ACCEPTED:
        return summary
    if isinstance(row.get("yield_model"), str):
        return summary + _yield_summary(row)
    if isinstance(row.get("tolerance_shares"), str):
        upper = float(row.certified_upper_rad_s)
        return summary + (
            f" Certified by the joint worst case in the exact model: the rate error is at most "
            f"{datasheet(upper, ANGULAR_RATE)} at every state of the envelope (margin "
            f"×{float(row.rate_error_rad_s) / upper:.3g} to Δω*). Each term's own worst case, "
            f"summed as if they all met at one state, would be "
            f"{float(row.total_error_m_s2) / float(row.accel_error_budget_m_s2):.3g}× the "
            "budget of (7): they do not meet at one state, which is why the budget shares "
            "below may add up to more than 100 %.")
    return summary + (f" Total error {_shown(row, 'total_error_m_s2')}: "
                      f"{float(row.total_error_m_s2) / float(row.accel_error_budget_m_s2):.1%} "
                      "of the budget.")


def _sheet_view(name: str, row: pd.Series, tolerances) -> dict:
    summary = _sheet_summary(row)
    if row.status not in ACCEPTED:
        ways = row.get("remedies")
        return {"name": name, "summary": summary, "reason": in_datasheet_units(str(row.reason)),
                "entries": [], "ways": ways.split("; ") if isinstance(ways, str) else []}
    sheet = requirement_sheet(row, tolerances)
    joint = row.get("joint_status") in ACCEPTED
    items = [{"item": r.item, "datasheet": r.requirement,
              "si": f"{r.requirement_si:.4g} {r.si_unit}",
              "share": datasheet(r.share_of_budget, RATIO),
              "worst": f"{r.share_of_worst_error:.1%}",
              "best": datasheet(r.best_achievable_si, COLUMNS[r.key][1]),
              "margin": f"×{r.margin_to_best:.3g}",
              "joint": datasheet(float(row[f"joint_{r.key}"]), COLUMNS[r.key][1]) if joint
              else "",
              "looser": f"×{row[f'joint_looser_{name}']:.3g}" if joint else ""}
             for name, r in zip(TOLERANCES, sheet.itertuples())]
    stands_on, readings = _purchase_view(row)
    for item, tolerance in zip(items, TOLERANCES):
        item.update(readings.get(tolerance, {}))
    if joint:
        summary += (f" Beside it, the joint grade's sheet (certified against the joint worst "
                    f"case: the one to procure against) costs ×{1 / row.joint_cost_ratio:.3g} "
                    "as much.")
    source = next((key for key in ("tolerance_shares", "yield_contributors")
                   if isinstance(row.get(key), str)), None)
    chart = plots.contributors_plot(sheet_shares(row), *SHARES_TEXT[source])
    return {"name": name, "summary": summary, "reason": "", "entries": items, "joint": joint,
            "stands_on": stands_on, "chart": chart}


PURCHASE_SHOWN = ("accelerometers", "accelerometer_sites", "measurement_range_m_s2",
                  "noise_bandwidth_hz", "noise_sigmas", "noise_k_sigma_m_s2")


def _purchase_view(row: pd.Series) -> tuple[list[tuple[str, str]], dict]:
    """What a single point's sheet stands on (the count, the measurement range, the noise
    line) and, per tolerance, what it means and the datasheet figure to read it against —
    where the table carries the complete sheet (:mod:`gfimu_design.buying.purchase`)."""
    if "measurement_range_m_s2" not in row:
        return [], {}
    terms = PurchaseTerms(float(row.range_headroom), float(row.temperature_low_c),
                          float(row.temperature_high_c))
    record = row.to_dict()
    meaning = meanings(terms, record)
    lines = [(_label(k), _cell(row[k], _kind(k))["value"]) for k in PURCHASE_SHOWN]
    lines.append(("measurement range means", meaning["measurement_range"]))
    production = (production_of(decoded(record)) if isinstance(row.get("yield_model"), str)
                  else None)
    readings = {name: {"means": meaning[name],
                       "against": read_against(name, row.combination, float(row.noise_sigmas),
                                               production)}
                for name in TOLERANCES}
    return lines, readings


def _param_text(key: str, value) -> str:
    """An input as people read it: SI with its unit, and the datasheet unit beside."""
    kind = FIELDS[key].kind if key in FIELDS else None

    def one(x):
        if kind is None:
            return f"{x:.6g}"
        shown = datasheet(float(x), kind)
        unit = "" if kind.si_unit == "1" else f" {kind.si_unit}"
        return f"{x:.6g}{unit}" + (f" ({shown})" if shown else "")

    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return str(value)  # a seed or a count: every digit
    if isinstance(value, (float, np.floating)):
        return one(value)
    if isinstance(value, np.ndarray):
        shown = ", ".join(one(x) for x in value[:6])
        return f"{shown}{', …' if value.size > 6 else ''} ({value.size} values)"
    if hasattr(value, "__dataclass_fields__"):
        return ", ".join(f"{k} {getattr(value, k):.6g}" for k in value.__dataclass_fields__)
    return str(value)


def _check_tables(tables) -> None:
    """InputError naming ``tables`` unless it maps names to (kind, DataFrame) pairs (a
    notebook user's call, ``g.render_html("t", {"x": 5})``, is told what it takes)."""
    expected = "a dict of table name -> (kind, DataFrame), e.g. {'sheet': ('allocation', df)}"
    if not isinstance(tables, dict):
        raise InputError("tables", expected, type(tables).__name__)
    for name, pair in tables.items():
        if not (isinstance(pair, tuple) and len(pair) == 2 and isinstance(pair[0], str)
                and isinstance(pair[1], pd.DataFrame)):
            raise InputError("tables", expected, f"{name!r}: {type(pair).__name__}")


def render_html(title: str, tables: dict[str, tuple[str, pd.DataFrame]], notes: str = "",
                name: str = "report", params: dict[str, dict] | None = None,
                tolerances: dict[str, dict] | None = None, created: str | None = None,
                lead: str = "", typed: tuple[tuple[str, str], ...] = (),
                explorers: dict[str, str] | None = None) -> str:
    """The report page for ``tables`` (name -> (kind, DataFrame)); user text is escaped.

    The page leads with the decision (``lead``, e.g. ``choose``'s buy, and each table's
    verdict), then the requirement sheets of single-point allocations (``tolerances``: name
    -> technology limits), the study's ``notes``, the inputs as ``typed`` ((what, text)
    pairs), the tables (each linked to its page to explore, where ``explorers`` names one),
    and last every input resolved (``params``: name -> resolved inputs; tables of the same
    inputs listed once).
    """
    _check_tables(tables)
    env = jinja2.Environment(loader=jinja2.PackageLoader("gfimu_design.reporting", "templates"),
                             autoescape=True, keep_trailing_newline=True)
    views = [_table_view(table_name, kind, frame)
             for table_name, (kind, frame) in tables.items()]
    for view in views:
        view["explorer"] = (explorers or {}).get(view["name"])
    sheets = [_sheet_view(table_name, frame.iloc[0], (tolerances or {}).get(table_name))
              for table_name, (kind, frame) in tables.items()
              if kind == "allocation" and len(frame) == 1]
    return env.get_template("report.html").render(
        title=title, name=name, notes=notes, version=__version__, tables=views, sheets=sheets,
        lead=decision_sentence(lead), typed=typed,
        resolved=_resolved_inputs(params or {}, list(tables)),
        created=created or datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"))


def decision_sentence(lead: str) -> str:
    """A command's decision as a page leads with it: "infeasible: why" as "Nothing fits as
    it stands: why", and a sentence begun with a capital ("Buy 6 × …")."""
    if lead.startswith("infeasible: "):
        lead = "nothing fits as it stands: " + lead.removeprefix("infeasible: ")
    return lead[:1].upper() + lead[1:]


def _resolved_inputs(params: dict[str, dict], names: list[str]) -> list[dict]:
    """Each table's inputs resolved (SI, defaults filled), as the report's last section
    lists them: tables of the same inputs are one entry, named by all of them."""
    found: dict[tuple, list[str]] = {}
    for table_name in names:
        lines = tuple((k, _param_text(k, v)) for k, v in params.get(table_name, {}).items())
        found.setdefault(lines, []).append(table_name)
    return [{"names": ", ".join(tables), "params": lines} for lines, tables in found.items()
            if lines]


def _problem_shown(problem) -> dict:
    """What a layout optimisation searched (its design point's quantities, as a grid's)."""
    designs = problem.designs
    shown = {name: getattr(designs, name)[0] for name in (
        "omega_min", "rate_error", "specific_force", "omega_max", "angular_accel")}
    return {"accelerometers": problem.count, "mount": problem.mount, "axes": problem.axes,
            "housing": str(problem.housing), "criterion": problem.criterion,
            "bound": designs.bound, **shown}


def displayed_params(spec_params: dict) -> dict:
    """A table's resolved inputs as the report lists them."""
    shown = {}
    for key, value in spec_params.items():
        if key == "grid":
            for field, values in value.axes.items():
                shown[field] = values[0] if values.size == 1 else values
            for field in ("convention", "bound", "combination"):
                shown[field] = value.settings[field]
            noise = value.settings["noise"]
            shown["noise"] = f"{noise.sigmas:g}·σ over {noise.bandwidth_hz:g} Hz"
            if "layout" in value.settings:
                shown["layout"] = (f"{value.layout_name} "
                                   f"({value.settings['layout'].size} accelerometers)")
        elif key == "tolerances":
            for name, tol in value.items():
                fixed = "" if tol.fixed is None else f", fixed {tol.fixed:.4g}"
                shown[f"tolerance {name}"] = (f"[{tol.lower:.4g}, {tol.upper:.4g}] SI, cost "
                                              f"{tol.weight:g}·({tol.reference:.4g}/t)^"
                                              f"{tol.exponent:g}{fixed}")
        elif key == "housing" and value is not None:
            shown[key] = str(value)
        elif key == "parts":
            shown[key] = ", ".join(part.name for part in value)
        elif key == "arrays":
            if value:
                shown["arrays of yours"] = ", ".join(value)
        elif key == "routes" and value is not None:
            shown["calibration routes"] = ", ".join(route.name for route in value.routes)
        elif key == "problem":  # a layout optimisation's
            shown.update(_problem_shown(value))
        elif value is not None:
            shown[key] = value
    return shown
