"""The report of a part characterized from its bench log: ``report.html`` (the Allan
deviation of every axis, plotted and tabulated, the figures read from it and the catalogue
entry), ``allan.csv``, ``part.toml`` (where the entry could be written) and a manifest;
written atomically, where the folder is new, empty or a previous report of the tool."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from ..io.output_paths import atomic_output, check_report_folder
from ..io.spreadsheet_safety import neutralised_frame
from ..io.units import ACCELERATION, NOISE_DENSITY, datasheet
from ..version import __version__
from .page_files import render, write_manifest
from .plots import allan_plot


def _text(text: str) -> str:
    """A TOML basic string (JSON's escapes are TOML's)."""
    return json.dumps(text, ensure_ascii=False)


def catalogue_entry(name: str, range_text: str, log: str, axes: dict, worst: str,
                    samples: int, rate_hz: float) -> str:
    """A ``[[part]]`` of a parts catalogue (:mod:`gfimu_design.io.parts_catalogue`): the
    worst axis's noise density as a ``typ`` figure (one unit measured), the bias instability
    in ``blank`` (a log at rest shows neither lifetime drift nor temperature drift, which the
    bias lines need)."""
    figures = axes[worst]
    density = figures["noise_density_m_s2_per_rthz"] / 9.80665e-6
    tau = figures["bias_instability_tau_s"]
    instability = (f"not resolved by this record (it needs {figures['record_length_needed_s']:.3g}"
                   " s)" if figures["bias_instability_m_s2"] is None else
                   f"{datasheet(figures['bias_instability_m_s2'], ACCELERATION, 3)}, "
                   f"{figures['bias_instability_status']},")
    source = (f"bench log {Path(log).name}: {samples} samples at {rate_hz:.6g} Hz, "
              f"gfimu-design {__version__}")
    note = f"worst axis ({worst}) of one unit, Allan deviation"
    blank = (f"bias instability {instability} at tau = {tau:.3g} s (not a bias line: a log at "
             "rest shows no lifetime or temperature drift); scale factor, cross-axis: not in "
             "a log at rest")
    lines = ["[[part]]", f"name = {_text(name)}", f"axes = {len(axes)}",
             f"ranges = [{_text(range_text)}]", f"source = {_text(source)}",
             f"noise_density = {{ value = \"{density:.4g} ug/rtHz\", spec = \"typ\", "
             f"note = {_text(note)} }}", f"blank = {_text(blank)}"]
    return "\n".join(lines) + "\n"


def allan_table(axes: dict) -> pd.DataFrame:
    """allan.csv: each axis's deviations at each τ with their 68.3 % confidence interval."""
    return pd.DataFrame([
        {"axis": name, "tau_s": tau, "allan_deviation_m_s2": deviation,
         "allan_deviation_low_m_s2": low, "allan_deviation_high_m_s2": high}
        for name, f in axes.items()
        for tau, deviation, low, high in zip(f["taus_s"], f["allan_deviation"],
                                             f["allan_low"], f["allan_high"])])


def write_characterization(out_dir: str | Path, record: dict, axes: dict,
                           entry: str | None) -> Path:
    """Write the report folder ``out_dir`` (module docstring) of a characterization
    ``record`` (its ``axes`` rows), every axis's figures ``axes`` (axis ->
    :func:`~gfimu_design.derivation.characterization.characterize`'s record) and the
    catalogue ``entry`` (None: not written)."""
    out_dir = check_report_folder(out_dir)
    with atomic_output(out_dir, folder=True) as folder:
        neutralised_frame(allan_table(axes)).to_csv(folder / "allan.csv", index=False)
        files = ["allan.csv"]
        if entry is not None:
            (folder / "part.toml").write_text(entry, encoding="utf-8")
            files.append("part.toml")
        (folder / "report.html").write_text(_page(record, axes, entry), encoding="utf-8")
        write_manifest(folder, {"characterization": {key: value for key, value in
                                                     record.items() if key != "axes"}}, files)
    return out_dir


def _figure_text(value, kind, digits: int = 3) -> str:
    """A read-out in its datasheet unit, to ``digits`` significant digits ("" for None)."""
    return "" if value is None else datasheet(float(value), kind, digits)


def axis_lines(row: dict) -> list[tuple[str, str]]:
    """One axis's read-outs as a datasheet prints them (3 significant digits)."""
    tau = row["bias_instability_tau_s"]
    walk = row["bias_random_walk_m_s2_per_rts"]
    return [
        ("noise density N (white, slope −½)",
         _figure_text(row["noise_density_m_s2_per_rthz"], NOISE_DENSITY)),
        ("bias instability B (flat, Allan minimum / 0.664)",
         (_figure_text(row["bias_instability_m_s2"], ACCELERATION) or "not resolved")
         + f" at τ = {tau:.3g} s ({row['bias_instability_status']})"),
        ("bias random walk K (slope +½)",
         f"{walk / G_UNIT:.3g} µg/√s" if walk is not None else "not seen in this record"),
        ("record length", f"{row['record_length_s']:.4g} s"),
        ("record needed for that uncertainty", f"{row['record_length_needed_s']:.3g} s")]


G_UNIT = 9.80665e-6
"""One µg in m/s², the unit K is printed in (µg/√s)."""


def _page(record: dict, axes: dict, entry: str | None) -> str:
    """report.html: self-contained (inline SVG, no scripts), styled as every report."""
    worst = next(row for row in record["axes"] if row["axis"] == record["worst_axis"])
    lead = (f"Worst axis {record['worst_axis']}: "
            + "; ".join(f"{label} {value}" for label, value in axis_lines(worst)[:3]))
    return render("characterization.html",
                  title=f"Characterization of {Path(record['log']).name}", record=record,
                  lead=lead, plot=allan_plot(axes), entry=entry,
                  axes=[(row["axis"], axis_lines(row)) for row in record["axes"]])
