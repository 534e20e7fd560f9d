"""A design record in words: the buy sentence a buyer acts on, and its sheet line by line
with what the design gives for each line and whether it passes
(:mod:`gfimu_design.buying.design`)."""

from __future__ import annotations

from .columns import COLUMNS
from .fields import FREQUENCY
from .part_verdicts import LINE_LABELS
from .units import ACCELERATION, ANGLE, ANGULAR_RATE, LENGTH, NOISE_DENSITY, RATIO, datasheet

UNSTATED_REVISION = "revision not stated in the copy read: check the current one"


def _value(value: float, kind) -> str:
    return datasheet(value, kind, 3)


def _accepts(design: dict) -> str:
    """What the sheet accepts of the assembled unit's ε and η ("" without a sheet)."""
    sheet = {line["key"]: line["value_si"] for line in design["requirement"].get("sheet", ())}
    if "misalignment_tol_rad" not in sheet:
        return ""
    return (f" (the unit is accepted up to ε ≤ {_value(sheet['misalignment_tol_rad'], ANGLE)}"
            f", η ≤ {_value(sheet['position_tol_m'], LENGTH)})")


def buy_text(design: dict, housing=None) -> str:
    """The buy of a design record in one sentence: how many of which part (maker, datasheet
    and its revision), the layout, lever arm and housing, the route and what the sheet
    accepts, the certified bound against Δω*, and what is assumed rather than given."""
    inside = f" in the {housing}" if housing is not None else ""
    text = (f"buy {design['packages']} × {design['part']} ("
            f"{design['maker'] or 'maker not stated'}; {design['source']}, "
            f"{design['revision'] or UNSTATED_REVISION}); {design['layout']} layout at "
            f"{datasheet(design['lever_arm_m'], LENGTH, 4)}{inside} (it fits a "
            f"{design['housing']}); "
            f"calibrate ({design['calibration_route']}) to ε ≤ "
            f"{_value(design['route_misalignment_rad'], ANGLE)}, η ≤ "
            f"{_value(design['route_position_m'], LENGTH)}{_accepts(design)}; certified "
            f"{_value(design['certified_upper_rad_s'], ANGULAR_RATE)} against "
            f"{_value(design['rate_error_rad_s'], ANGULAR_RATE)} (margin "
            f"{design['margin']:.3g})")
    if design["assumed"]:
        text += ("; assumed, not in its datasheet: "
                 + ", ".join(LINE_LABELS[line] for line in design["assumed"]))
    return text


def _shown(key: str, value) -> str:
    """A line's value in its datasheet unit ("" where none is given)."""
    if value is None:
        return ""
    kind = FREQUENCY if key == "noise_bandwidth_hz" else COLUMNS[key][1]
    return datasheet(value, kind, 4) if kind is not FREQUENCY else f"{value:.4g} Hz"


PASSES = {True: "pass", False: "FAIL", None: "nobody gives it"}


def sheet_rows(design: dict) -> list[dict]:
    """The design's sheet as rows a page or CSV shows: the line, what the sheet asks, what
    the design gives and who gives it, and pass or fail."""
    return [{"line": COLUMNS.get(line["key"], (line["key"], None))[0],
             "sheet": ("≥ " if line["key"] in ("measurement_range_m_s2", "noise_bandwidth_hz")
                       else "≤ ") + _shown(line["key"], line["value_si"]),
             "the design gives": _shown(line["key"], line["given_si"]),
             "given by": line["given_by"] + (f" ({line['spec']})" if line["spec"] not in (
                 None, "route") else ""),
             "pass/fail": PASSES[line["passes"]], "key": line["key"],
             "sheet_si": line["value_si"], "given_si": line["given_si"]}
            for line in design["requirement"].get("sheet", ())]


CHANGE_KINDS = {"rate_error_rad_s": ANGULAR_RATE, "lever_arm_m": LENGTH,
                "omega_min_rad_s": ANGULAR_RATE, "noise_density_m_s2_per_rthz": NOISE_DENSITY,
                "bias_m_s2": ACCELERATION, "scale_factor": RATIO,
                "misalignment_tol_rad": ANGLE, "measurement_range_m_s2": ACCELERATION}


BOUNDS = {"noise_density": "≤ ", "bias": "≤ ", "scale_factor": "≤ ", "range": "≥ "}
"""How a change's value bounds the part: a line at most it, a range at least it."""


def change_words(changes: list[dict]) -> list[dict]:
    """The changes of :mod:`gfimu_design.buying.changes` with their values in words
    (datasheet units; the units a user typed are added by the command) and the limits each
    breaks: ``text`` ends with them."""
    worded = []
    for change in changes:
        text = change["text"]
        if change["value_si"] is not None:
            value = datasheet(change["value_si"], CHANGE_KINDS[change["key"]], 4)
            if change["change"] == "calibration":
                value = f"ε ≤ {value}, η ≤ {datasheet(change['position_tol_m'], LENGTH, 4)}"
            else:
                value = f"{BOUNDS.get(change['change'], '')}{value}"
            text = f"{text}: {value}"
        if change["breaks"]:
            text += f" — but it breaks {'; and '.join(change['breaks'])}"
        worded.append({**change, "text": text})
    return worded
