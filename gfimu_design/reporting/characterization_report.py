"""The report of a part characterized from its bench log: ``report.html`` (the Allan
deviation of every axis, plotted and tabulated, the figures read from it and the catalogue
entry), ``allan.csv``, ``part.toml`` (where the entry could be written) and a manifest;
written atomically, where the folder is new, empty or a previous report of the tool."""

from __future__ import annotations

import html
import json
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

from ..io.output_paths import MANIFEST, PACKAGE, atomic_output, check_report_folder
from ..io.spreadsheet_safety import neutralised_frame
from ..io.strict_json import dumps
from ..io.units import ACCELERATION, NOISE_DENSITY, datasheet
from ..version import __version__
from .plots import allan_plot

AXIS_KEYS = ("noise_density_m_s2_per_rthz", "bias_instability_m_s2", "bias_instability_tau_s",
             "bias_instability_status", "bias_instability_is_upper_bound", "record_length_s",
             "record_length_needed_s")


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


def write_characterization(out_dir: str | Path, record: dict, curves: dict,
                           entry: str | None) -> Path:
    """Write the report folder ``out_dir`` (module docstring) of a characterization
    ``record`` (its ``axes`` rows), the Allan ``curves`` (axis -> (τ, σ_A)) and the
    catalogue ``entry`` (None: not written)."""
    out_dir = check_report_folder(out_dir)
    table = pd.DataFrame([{"axis": name, "tau_s": tau, "allan_deviation_m_s2": deviation}
                          for name, (taus, deviations) in curves.items()
                          for tau, deviation in zip(taus, deviations)])
    with atomic_output(out_dir, folder=True) as folder:
        neutralised_frame(table).to_csv(folder / "allan.csv", index=False)  # a header's text
        files = ["allan.csv"]
        if entry is not None:
            (folder / "part.toml").write_text(entry, encoding="utf-8")
            files.append("part.toml")
        (folder / "report.html").write_text(_page(record, curves, entry), encoding="utf-8")
        manifest = {"package": PACKAGE, "version": __version__,
                    "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
                    "characterization": {key: value for key, value in record.items()
                                         if key != "axes"},
                    "files": files}
        (folder / MANIFEST).write_text(dumps(manifest, indent=2, default=str),
                                       encoding="utf-8")
    return out_dir


def _page(record: dict, curves: dict, entry: str | None) -> str:
    """report.html: self-contained (inline SVG, no scripts)."""
    rows = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(row.get(key, '')))}</td>"
                         for key in ("axis", *AXIS_KEYS)) + "</tr>" for row in record["axes"])
    head = "".join(f"<th>{html.escape(key)}</th>" for key in ("axis", *AXIS_KEYS))
    toml = (f"<h2>Catalogue entry</h2><pre>{html.escape(entry)}</pre>" if entry else
            "<p>No catalogue entry: give the part's range (--range) to write one.</p>")
    title = html.escape(f"Characterization of {Path(record['log']).name}")
    return (f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}"
            f"</title></head><body><h1>{title}</h1><p>{record['samples']} samples at "
            f"{record['rate_hz']:.6g} Hz; worst axis {html.escape(record['worst_axis'])}: "
            f"noise density {datasheet(record['noise_density_m_s2_per_rthz'], NOISE_DENSITY)}"
            f".</p>{allan_plot(curves)}<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody>"
            f"</table>{toml}</body></html>\n")
