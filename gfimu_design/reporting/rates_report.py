"""The report of a built unit's rates from its accelerometers alone
(:mod:`gfimu_design.derivation.array_rates`): report.html (the plot, the summary in
datasheet units), rates.csv and a manifest, written into a folder the caller swaps in."""

from __future__ import annotations

from pathlib import Path

from ..io.spreadsheet_safety import neutralised_frame
from ..io.units import ACCELERATION, ANGULAR_RATE, datasheet
from .page_files import render, write_manifest
from .plots import rates_plot

SUMMARY_LINES = (
    ("compared_samples", "rotating samples compared (no gyroscope saturated)", None),
    ("error_median_rad_s", "median error of |ω_j| against the gyroscopes", ANGULAR_RATE),
    ("error_p95_rad_s", "95th percentile of that error", ANGULAR_RATE),
    ("inside_band_fraction", "samples inside the predicted 3σ band", None),
    ("noise_sigma_m_s2", "readings' noise σ taken (their spread at rest)", ACCELERATION),
    ("saturated_samples", "samples where a gyroscope saturates", None),
    ("median_rate_while_saturated_rad_s", "median |ω| from the accelerometers there",
     ANGULAR_RATE),
    ("rigid_error_median_rad_s", "rigid-body fit: median error of |ω_j|", ANGULAR_RATE),
    ("rigid_error_p95_rad_s", "rigid-body fit: 95th percentile of that error", ANGULAR_RATE),
    ("rigid_inside_band_fraction", "rigid-body fit: samples inside its own 3σ band", None),
    ("rigid_residual_median_m_s2", "rigid-body fit: median residual (readings' noise at rest "
                                   "above)", ACCELERATION),
    ("rigid_median_rate_while_saturated_rad_s", "rigid-body fit: median |ω| where saturated",
     ANGULAR_RATE))


def _lines(summary: dict) -> list[tuple[str, str]]:
    shown = []
    for key, label, kind in SUMMARY_LINES:
        value = summary.get(key)
        if value is None:
            continue
        text = (datasheet(value, kind, 3) if kind is not None else
                f"{100 * value:.1f} %" if key.endswith("inside_band_fraction") else f"{value:,}")
        shown.append((label, text))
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
