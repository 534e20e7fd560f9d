"""A study's report folder: report.html, one CSV per table, a requirement sheet per
single-point allocation, and a manifest; written atomically, so a failed run leaves the
previous folder as it was, and a folder the tool did not write is never replaced."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

from ..derivation.choices import ACCEPTED
from ..io.output_paths import MANIFEST, PACKAGE, atomic_output, check_report_folder
from ..io.spreadsheet_safety import neutralised_frame
from ..io.strict_json import dumps
from ..physics.installation import INSTALLATION_SEARCH_SEED
from ..physics.worst_state_search import JOINT_SEARCH_SEED
from ..version import __version__
from .html_page import displayed_params, render_html
from .requirement_sheet import requirement_sheet


def write_report(study, tables: dict[str, pd.DataFrame], out_dir: str | Path,
                 executor: dict | None = None) -> Path:
    """Write ``out_dir`` for a study: report.html, NAME.csv per table (NAME_sheet.csv per
    requirement sheet), manifest.json (with every seed used and ``executor``, what ran the
    tasks: Executor.describe()). ``out_dir`` must be new, empty or a previous report
    (:mod:`gfimu_design.io.output_paths`); everything is written into a temporary folder
    beside it and swapped in atomically, so that on any failure the old folder stays whole."""
    out_dir = check_report_folder(out_dir)
    with atomic_output(out_dir, folder=True) as folder:
        _write_files(folder, study, tables, executor)
    return out_dir


def _write_explorers(folder: Path, study, tables: dict[str, pd.DataFrame]) -> dict[str, str]:
    """explore_NAME.html beside the report for each allocation table that is a trade-off to
    explore (:mod:`.explorer`), its parts the built-in catalogue's; the files by table."""
    from ..buying.purchase import PurchaseTerms
    from ..io.parts_catalogue import load_catalogues
    from .explorer import explorable, explorer_data, explorer_html

    written: dict[str, str] = {}
    for spec in study.tables:
        frame = tables.get(spec.name)
        if spec.kind != "allocation" or frame is None or "grid" not in spec.params \
                or not explorable(frame):
            continue
        parts = load_catalogues()
        data = explorer_data(frame, spec.params["grid"].designs(),
                             spec.params.get("terms") or PurchaseTerms(), parts)
        written[spec.name] = f"explore_{spec.name}.html"
        (folder / written[spec.name]).write_text(
            explorer_html(f"{study.title}: {spec.name}, to explore", data), encoding="utf-8")
    return written


def _seeds(study) -> dict[str, int]:
    """Every seed a run of ``study`` used: the installation search's (the ``search`` grade),
    the joint worst case's (the local search that starts each branch-and-bound of the
    ``joint`` grade and of every witness), and each verification table's."""
    seeds = {"installation_search": INSTALLATION_SEARCH_SEED, "joint_search": JOINT_SEARCH_SEED}
    seeds.update({f"{t.name}.seed": t.params["seed"] for t in study.tables
                  if t.kind == "verification"})
    return seeds


def _write_files(folder: Path, study, tables: dict[str, pd.DataFrame], executor) -> None:
    """Every file of the report of ``study`` into ``folder``."""
    kinds = {t.name: t.kind for t in study.tables}
    specs = {t.name: t.params for t in study.tables}
    manifest_tables = {}
    for name, frame in tables.items():
        neutralised_frame(frame).to_csv(folder / f"{name}.csv", index=False)
        manifest_tables[name] = {"kind": kinds[name], "rows": len(frame), "csv": f"{name}.csv"}
        if kinds[name] == "allocation" and len(frame) == 1 and \
                frame.status.iloc[0] in ACCEPTED:
            neutralised_frame(requirement_sheet(frame.iloc[0], specs[name]["tolerances"])).to_csv(
                folder / f"{name}_sheet.csv", index=False)
            manifest_tables[name]["sheet_csv"] = f"{name}_sheet.csv"
    explorers = _write_explorers(folder, study, tables)
    for name, file in explorers.items():
        manifest_tables[name]["explorer"] = file
    html = render_html(study.title, {n: (kinds[n], f) for n, f in tables.items()},
                       study.notes, study.name,
                       {n: displayed_params(p) for n, p in specs.items()},
                       {n: p.get("tolerances") for n, p in specs.items()},
                       lead=study.lead, typed=study.typed, explorers=explorers)
    (folder / "report.html").write_text(html, encoding="utf-8")
    manifest = {"package": PACKAGE, "version": __version__,
                "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
                "study": study.resolved(), "tables": manifest_tables,
                "conventions": sorted({str(f.convention.iloc[0]) for f in tables.values()
                                       if "convention" in f}),
                "bounds": sorted({str(b) for f in tables.values() if "bound" in f
                                  for b in f.bound.unique()}),
                "seeds": _seeds(study), "executor": executor}
    (folder / MANIFEST).write_text(dumps(manifest, indent=2, default=str),
                                   encoding="utf-8")


def write_point_report(name: str, title: str, specs: list, out_dir: str | Path,
                       tables: dict[str, pd.DataFrame] | None = None, lead: str = "",
                       typed: tuple[tuple[str, str], ...] = ()) -> Path:
    """The report folder a study of the tables ``specs`` (io.study_files.TableSpec) would
    write, from one command (``requirements``, ``parts``, ``choose --report DIR``): the
    ``tables`` the command computed (by name), else computed as a study computes them, led
    by ``lead`` (the decision: ``choose``'s buy), with the inputs as ``typed``; then
    :func:`write_report`."""
    from ..io.study_files import Study
    from .studies import run_study

    study = Study(name, title, tuple(specs), typed=typed, lead=lead)
    return write_report(study, tables if tables is not None else run_study(study), out_dir)
