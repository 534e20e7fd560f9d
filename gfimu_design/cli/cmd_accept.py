"""The ``accept`` command: a built unit, as calibrated (``calibrate --out``), against the sheet
it was bought against (``requirements --format json``): each line meets, fails or cannot
tell at a stated confidence, and the unit's own certified worst case over the sheet's
envelope (:mod:`gfimu_design.derivation.acceptance`)."""

from __future__ import annotations

from ..errors import EXIT_INFEASIBLE, InputError
from ..io.sheet_records import load_sheet
from .options import Command
from .output import Output

LINE_KEYS = ["key", "verdict", "limit_si", "estimate_si", "how"]


def _confidence(args) -> float:
    from ..io.fields import quantity
    from ..io.units import RATIO

    value = quantity(args.confidence, "confidence", RATIO)
    if not 0.5 < value < 1.0:
        raise InputError("confidence", "a fraction between 50 % and 100 % (e.g. '95 %')",
                         args.confidence, "--confidence")
    return value


def _accept(args):
    import numpy as np

    from ..derivation.acceptance import certified, line_verdicts, verdict
    from ..io import design_input
    from ..io.output_paths import check_report_folder
    from ..io.unit_files import load_unit
    from ..reporting.acceptance_report import reasons

    confidence = _confidence(args)
    if args.report is not None:
        check_report_folder(args.report, "--report")  # before any work
    unit = load_unit(args.unit)
    if not unit.calibration or "misalignment_rad_sd" not in unit.calibration:
        raise InputError("unit", "a unit calibrate --out wrote (with [array.calibration])",
                         args.unit)
    sheet = load_sheet(args.sheet)
    noise = float(np.max(unit.calibration.get("noise_density_m_s2_per_rthz", [np.nan])))
    lines = line_verdicts(unit.calibration, sheet["lines"], noise, confidence)
    designs = design_input.designs({"array": str(args.unit), "bound": "joint",
                                    **{k: str(v) for k, v in sheet["envelope"].items()}})
    found, witness = certified(designs, sheet["lines"], lines)
    rate_error = float(sheet["envelope"]["rate_error"])
    said = verdict(lines, found.upper, witness["rate_error_rad_s"], rate_error)
    record = {"verdict": said, "confidence": confidence, "certified_upper_rad_s": found.upper,
              "witness_rate_error_rad_s": witness["rate_error_rad_s"],
              "rate_error_rad_s": rate_error}
    shown = _shown(lines)
    message = reasons(record, lines, {line["key"]: row["key"] for line, row in
                                      zip(lines, shown, strict=True)})
    if args.report is not None:
        message += " " + _report(args, record, lines, shown)
    return Output(record, lines, "lines", row_keys=LINE_KEYS, flat_rows=shown,
                  exit_status=EXIT_INFEASIBLE if said == "rejected" else 0, message=message)


def _report(args, record: dict, lines: list[dict], shown: list[dict]) -> str:
    """``--report DIR``: the acceptance page and its lines, in words."""
    from ..io.output_paths import atomic_output, check_report_folder
    from ..reporting.acceptance_report import write_acceptance_report

    folder = check_report_folder(args.report, "--report")
    with atomic_output(folder, folder=True) as temporary:
        write_acceptance_report(temporary, args.unit, args.sheet, record, lines, shown)
    return f"The report is in {folder}."


def _shown(lines: list[dict]) -> list[dict]:
    """The lines as people read them: the line's label, its limit and the unit's figure in
    the datasheet unit."""
    from ..io.columns import COLUMNS
    from ..io.units import datasheet

    def text(key, value):
        kind = COLUMNS.get(key, (key, None))[1]
        return "" if value is None else (datasheet(value, kind, 3) if kind else f"{value:.3g}")

    return [{**line, "key": COLUMNS.get(line["key"], (line["key"],))[0],
             "limit_si": text(line["key"], line["limit_si"]),
             "estimate_si": text(line["key"], line["estimate_si"])} for line in lines]


def _setup_accept(p):
    p.add_argument("unit", metavar="UNIT.toml", help="the unit as calibrate --out wrote it")
    p.add_argument("--sheet", required=True, metavar="SHEET.json",
                   help="the sheet it was bought against: requirements --format json "
                        "(required)")
    p.add_argument("--confidence", default="95 %", metavar="FRACTION",
                   help="the confidence of each verdict")
    p.add_argument("--report", metavar="DIR",
                   help="also write a report folder: the verdict, every line, the bound")


COMMANDS = (
    Command("accept", "a built, calibrated unit against the sheet it was bought against: "
                      "each line meets, fails or cannot tell, and its certified rate error",
            _setup_accept, _accept, "accept unit.toml --sheet sheet.json --report reports/unit-1"),
)
