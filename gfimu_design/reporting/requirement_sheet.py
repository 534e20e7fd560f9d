"""The requirement sheet of one solved allocation: each tolerance in SI and datasheet units,
its share of the budget and of the worst error, the best achievable value and the margin to
it."""

from __future__ import annotations

import pandas as pd

from ..derivation.allocation_table import contributions
from ..derivation.tolerance_shares import sheet_shares
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES, Tolerance, resolve
from ..io.columns import COLUMNS
from ..io.units import datasheet

SHEET_COLUMNS = ("item", "key", "requirement_si", "si_unit", "requirement", "share_of_budget",
                 "share_of_worst_error", "best_achievable_si", "margin_to_best")


def requirement_sheet(row: pd.Series, tolerances: dict[str, Tolerance] | None = None
                      ) -> pd.DataFrame:
    """The requirement sheet of one solved allocation row, in SI and datasheet units.

    Per tolerance: the requirement, its share of the error budget, its share of the worst
    error (:func:`~gfimu_design.derivation.tolerance_shares.sheet_shares`: the joint grade's
    at its worst state; the shares sum to 1), the best achievable value (technology limit)
    and the margin to it (requirement / best achievable).
    """
    tolerances = resolve(tolerances)
    terms = contributions(row.to_frame().T).iloc[0]
    shares = {entry["tolerance"]: entry["share"] for entry in sheet_shares(row)}
    power = 2 if row.combination == "rss" else 1
    rows = []
    for name in TOLERANCES:
        key = TOLERANCE_KEYS[name]
        label, kind = COLUMNS[key]
        assert kind is not None, f"a tolerance has a kind ({key})"
        value, lower = float(row[key]), tolerances[name].lower
        rows.append({"item": label, "key": key, "requirement_si": value,
                     "si_unit": kind.si_unit, "requirement": datasheet(value, kind),
                     "share_of_budget": (terms[name] / row.accel_error_budget_m_s2) ** power,
                     "share_of_worst_error": shares[name],
                     "best_achievable_si": lower, "margin_to_best": value / lower})
    return pd.DataFrame(rows, columns=list(SHEET_COLUMNS))
