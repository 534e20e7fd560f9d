"""The ``parts`` command: every catalogue part checked against a design point's requirement
sheet, and the allocation re-solved around each part that fits."""

from __future__ import annotations

from ..derivation.tolerances import TOLERANCE_KEYS
from ..errors import EXIT_INFEASIBLE, EXIT_SOLVER_FAILED
from .options import Command, refuse_unused
from .output import Output, plain
from .request_options import (
    add_catalogue,
    add_purchase,
    add_report,
    add_request,
    calibration_routes,
    catalogue,
    check_report,
    point_tables,
    purchase_terms,
    request,
    typed_inputs,
)

PARTS_TABLE_KEYS = ["part", "verdict", "best_rate_error_rad_s", "lever_arm_min_m",
                    "bias_margin", "noise_density_margin", "scale_factor_margin",
                    "misalignment_tol_rad", "position_tol_m", "cross_axis_residual",
                    "calibration_route"]
SHEET_KEYS = ("status", "reason", "convention", "bound", "lever_arm_m", "rate_error_rad_s",
              "accel_error_budget_m_s2",
              *TOLERANCE_KEYS.values())


def _ending(sheet, checked: list[dict]) -> dict:
    """As requirements and choose end: 3 infeasible (no sheet, or no part usable with it;
    where the range rules out every part, that), 4 the solver failed."""
    from ..derivation.choices import ACCEPTED
    from ..io.units import ACCELERATION, datasheet

    if sheet["status"] == "infeasible":
        return {"exit_status": EXIT_INFEASIBLE, "message": f"infeasible: {sheet['reason']} "
                                                           "(no sheet to check parts against)"}
    if sheet["status"] not in ACCEPTED:
        return {"exit_status": EXIT_SOLVER_FAILED,
                "message": f"{sheet['status']}: {sheet['reason']}"}
    if any(c["usable"] for c in checked):
        return {}
    text = "infeasible: no part meets the sheet here, as bought or re-allocated"
    if checked and all(c["verdict"].startswith("cannot: range") for c in checked):
        needed = datasheet(checked[0]["lines"][0]["required_si"], ACCELERATION, 3)
        text += f"; the range this envelope needs ({needed}) rules out every part"
    return {"exit_status": EXIT_INFEASIBLE, "message": text}


def _parts(args):
    from ..buying.parts import flat_row
    from ..buying.purchase import purchase_record
    from ..io.part_verdicts import judge_parts
    from .cmd_choose import changes_here, changes_text, detail_of

    grid, tolerances, lever_arm = request(args, False)
    if lever_arm is not None:
        refuse_unused(args, ["lever_arm_range"], "with parts (the lever arm is given)")
    refuse_unused(args, ["method"], "with parts (the closed form, or the joint exchange)")
    check_report(args)
    parts, routes = catalogue(args), calibration_routes(args)
    designs, terms = grid.designs(), purchase_terms(args)
    sheet, checked = judge_parts(designs, tolerances, terms, parts, routes)
    record = {"layout": grid.layout_name, **{key: plain(sheet[key]) for key in SHEET_KEYS}}
    record.update(purchase_record(sheet, designs, terms))
    record.update(parts_checked=len(checked), parts_meeting=sum(c["meets"] for c in checked),
                  parts_usable=sum(c["usable"] for c in checked))
    ending = _ending(sheet, checked)
    if ending.get("exit_status") == EXIT_INFEASIBLE:
        record.update(changes_here(args, grid, tolerances, terms, parts, routes))
        ending["message"] = "; ".join(filter(None, [ending["message"], changes_text(record)]))
    if args.report is not None:
        written = _report(args, grid, tolerances, terms, parts, routes,
                          [flat_row(c) for c in checked], _lead(checked, ending))
        ending["message"] = "; ".join(filter(None, [ending.get("message"),
                                                    f"the report is in {written}"]))
    return Output(record, checked, "parts", row_keys=PARTS_TABLE_KEYS,
                  flat_rows=[flat_row(c) for c in checked], detail=detail_of(record), **ending)


def _lead(checked: list[dict], ending: dict) -> str:
    """The decision a parts report leads with: each usable part's verdict, or why none is
    usable and what would change that."""
    usable = [f"{c['part']}: {c['verdict']}" for c in checked if c["usable"]]
    return "; ".join(usable) if usable else ending.get("message", "")


def _report(args, grid, tolerances, terms, parts, routes, rows: list[dict], lead: str):
    """The report folder of a parts check, led by ``lead``: the point's requirement and the
    parts ``rows`` this run made, as a study's tables would be."""
    import pandas as pd

    from ..io.study_files import TableSpec
    from ..reporting.report_folder import write_point_report
    from ..reporting.studies import run_table

    specs = [*point_tables(grid, tolerances, terms), TableSpec("parts", "parts", {
        "grid": grid, "tolerances": tolerances, "terms": terms, "parts": parts,
        "routes": routes})]
    tables = {"requirements": run_table(specs[0]), "parts": pd.DataFrame(rows)}
    return write_point_report("parts", "Parts against the requirement sheet", specs,
                              args.report, tables, lead=lead, typed=typed_inputs(args))


def _setup_parts(p):
    add_request(p, axes=False)
    add_purchase(p)
    add_catalogue(p, "check only the parts of --catalogue files")
    add_report(p)


COMMANDS = (
    Command("parts", "catalogue parts checked against the requirement sheet, and the "
                     "allocation re-solved around each", _setup_parts, _parts,
            "parts --bound joint --temperature=-20:60 --catalogue examples/my_parts.toml"),
)
