"""A study's report folder: report.html, one CSV per table, a requirement sheet per
single-point allocation, and a manifest; written atomically, so a failed run leaves the
previous folder as it was."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

from ..physics.installation import SEARCH_SEED
from ..version import __version__
from .html_page import displayed_params, render_html
from .requirement_sheet import requirement_sheet


def write_report(study, tables: dict[str, pd.DataFrame], out_dir: str | Path) -> Path:
    """Write ``out_dir`` for a study: report.html, NAME.csv per table (NAME_sheet.csv per
    requirement sheet), manifest.json. Atomic: everything is written into a temporary folder
    beside ``out_dir`` and swapped in; on any failure the old folder stays as it was."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    kinds = {t.name: t.kind for t in study.tables}
    specs = {t.name: t.params for t in study.tables}
    temporary = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        manifest_tables = {}
        for name, frame in tables.items():
            frame.to_csv(temporary / f"{name}.csv", index=False)
            manifest_tables[name] = {"kind": kinds[name], "rows": len(frame),
                                     "csv": f"{name}.csv"}
            if kinds[name] == "allocation" and len(frame) == 1 and \
                    frame.status.iloc[0] in ("optimal", "optimal_inaccurate"):
                requirement_sheet(frame.iloc[0], specs[name]["tolerances"]).to_csv(
                    temporary / f"{name}_sheet.csv", index=False)
                manifest_tables[name]["sheet_csv"] = f"{name}_sheet.csv"
        html = render_html(study.title, {n: (kinds[n], f) for n, f in tables.items()},
                           study.notes, study.name,
                           {n: displayed_params(p) for n, p in specs.items()},
                           {n: p.get("tolerances") for n, p in specs.items()})
        (temporary / "report.html").write_text(html, encoding="utf-8")
        manifest = {"package": "gfimu_design", "version": __version__,
                    "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
                    "study": study.resolved(), "tables": manifest_tables,
                    "conventions": sorted({str(f.convention.iloc[0]) for f in tables.values()
                                           if "convention" in f}),
                    "bounds": sorted({str(b) for f in tables.values() if "bound" in f
                                      for b in f.bound.unique()}),
                    "seeds": {"installation_search": SEARCH_SEED}}
        (temporary / "manifest.json").write_text(json.dumps(manifest, indent=2, default=str),
                                                 encoding="utf-8")
        _swap_in(temporary, out_dir)
    except BaseException:
        shutil.rmtree(temporary, ignore_errors=True)
        raise
    return out_dir


def _swap_in(new: Path, target: Path) -> None:
    """Replace ``target`` by the folder ``new``: rename the old one aside, rename the new one
    in, then delete the old one."""
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old-{os.getpid()}")
        os.replace(target, old)
    os.replace(new, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
