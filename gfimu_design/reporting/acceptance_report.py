"""The report of a built unit accepted against its sheet
(:mod:`gfimu_design.derivation.acceptance`): ``report.html`` led by the verdict and its
reasons, each line against the unit's figure, the certified worst rate error against Δω*;
``lines.csv`` (SI) and a manifest, written into a folder the caller swaps in."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..io.spreadsheet_safety import neutralised_frame
from ..io.units import ANGULAR_RATE, datasheet
from .page_files import render, write_manifest


def reasons(record: dict, lines: list[dict], labels: dict[str, str]) -> str:
    """The verdict in one sentence: what fails, what the recording could not tell, the
    certified bound against Δω*, and the lines only the parts' datasheets decide
    (``labels``: line key -> the line as people read it)."""
    from ..derivation.acceptance import FAILS, FROM_RECORDING, UNKNOWN

    def named(keys) -> str:
        return ", ".join(labels[key] for key in keys)

    failing = [line["key"] for line in lines if line["verdict"] == FAILS]
    untold = [line["key"] for line in lines if line["verdict"] == UNKNOWN
              and line["key"] in FROM_RECORDING]
    datasheet_only = [line["key"] for line in lines if line["verdict"] == UNKNOWN
                      and line["key"] not in FROM_RECORDING]
    said = [f"fails on {named(failing)}"] if failing else []
    said += [f"the recording cannot tell {named(untold)}"] if untold else []
    said.append(f"certified worst rate error {_rate(record['certified_upper_rad_s'])} "
                f"(a unit like it reaches {_rate(record['witness_rate_error_rad_s'])}) "
                f"against Δω* {_rate(record['rate_error_rad_s'])}")
    tail = (f" Left to the parts' datasheets: {named(datasheet_only)}." if datasheet_only
            else "")
    return (f"{record['verdict'].capitalize()} at {100 * record['confidence']:g} % "
            f"confidence: {'; '.join(said)}.{tail}")


def _rate(value: float) -> str:
    return datasheet(value, ANGULAR_RATE, 3)


def write_acceptance_report(folder: Path, unit: str, sheet: str, record: dict,
                            lines: list[dict], shown: list[dict]) -> None:
    """report.html, lines.csv and manifest.json of the acceptance ``record`` (its ``lines``;
    ``shown``: the same lines as people read them) into ``folder``."""
    neutralised_frame(pd.DataFrame(lines)).to_csv(folder / "lines.csv", index=False)
    labels = {line["key"]: row["key"] for line, row in zip(lines, shown, strict=True)}
    page = render("acceptance.html", title=f"Acceptance of {Path(unit).name}",
                  sheet=Path(sheet).name, lead=reasons(record, lines, labels), lines=shown,
                  bound=[("certified worst rate error over the sheet's envelope",
                          _rate(record["certified_upper_rad_s"])),
                         ("a unit like it (the witness) reaches",
                          _rate(record["witness_rate_error_rad_s"])),
                         ("Δω* (the sheet's rate error)", _rate(record["rate_error_rad_s"]))])
    (folder / "report.html").write_text(page, encoding="utf-8")
    write_manifest(folder, {"unit": unit, "sheet": sheet, "acceptance": record},
                   ["lines.csv", "report.html"])
