"""The report of a built unit's rates from its accelerometers alone
(:mod:`gfimu_design.derivation.array_rates`): report.html (the plot, the summary in
datasheet units), rates.csv and a manifest, written into a folder the caller swaps in."""

from __future__ import annotations

from pathlib import Path

from ..io.columns import COLUMNS
from ..io.spreadsheet_safety import neutralised_frame
from ..io.units import datasheet
from .page_files import render, write_manifest
from .plots import rates_plot

SUMMARY_KEYS = ("compared_samples", "error_median_rad_s", "error_p95_rad_s",
                "inside_band_fraction", "noise_sigma_m_s2", "saturated_samples",
                "median_rate_while_saturated_rad_s", "rigid_error_median_rad_s",
                "rigid_error_p95_rad_s", "rigid_inside_band_fraction",
                "rigid_residual_median_m_s2", "rigid_median_rate_while_saturated_rad_s")
"""The summary's lines on the page, each labelled as the terminal labels it (COLUMNS)."""
LABELS = {"noise_sigma_m_s2": "readings' noise σ taken (their spread at rest)"}
"""Where the page's words differ from COLUMNS' (whose noise σ is a sheet's, N·√B)."""


def _lines(summary: dict) -> list[tuple[str, str]]:
    shown = []
    for key in SUMMARY_KEYS:
        value = summary.get(key)
        if value is None:
            continue
        label, kind = COLUMNS[key]
        text = datasheet(value, kind, 3) if kind is not None else f"{value:,}"
        shown.append((LABELS.get(key, label), text))
    return shown


def write_rates_report(folder: Path, recording: str, t, found: dict, table) -> None:
    """report.html, rates.csv and manifest.json of the rates ``found`` into ``folder``."""
    neutralised_frame(table).to_csv(folder / "rates.csv", index=False)
    page = render("rates.html",
                  title=f"Rates of {Path(recording).name} from its accelerometers alone",
                  lines=_lines(found["summary"]),
                  plot=rates_plot(t, found))
    (folder / "report.html").write_text(page, encoding="utf-8")
    write_manifest(folder, {"recording": recording, "summary": found["summary"]},
                   ["rates.csv", "report.html"])
