"""Commands that allocate the budget: ``requirements`` (one design point) and ``sweep`` (a grid
of them, with the size–cost Pareto front). pandas and cvxpy load only when they run."""

from __future__ import annotations

import functools

from ..derivation.choices import ACCEPTED
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from ..errors import EXIT_INFEASIBLE, EXIT_SOLVER_FAILED, InputError
from ..physics.grades import GRADES
from .options import Command, add_executor, executor, option_name, refuse_unused
from .output import Output, infeasible_status, plain, plain_rows
from .progress import Progress
from .request_options import (
    add_purchase,
    add_report,
    add_request,
    calibration_routes,
    check_report,
    in_typed_units,
    point_tables,
    purchase_terms,
    remedy_limits,
    request,
    typed_inputs,
)

LEVER_ARM_SOLVED = "with --lever-arm-range (the lever-arm GP is solved by cvxpy in this process)"


def _lever_arm_table(grid, tolerances, lever_arm):
    """The allocation of the lever arm as a design variable, with its Pareto column."""
    from ..derivation.lever_arm_allocation import allocate_lever_arm
    from ..derivation.sweep import pareto_front

    try:
        table = allocate_lever_arm(grid.designs(), lever_arm, tolerances)
    except InputError as err:
        raise err.at(option_name(err.field)) from None
    table["pareto"] = pareto_front(table)
    return table


def _setup_requirements(p):
    add_request(p, axes=False)
    add_purchase(p)
    p.add_argument("--no-joint-sheet", dest="joint_sheet", action="store_false",
                   help="do not put the joint grade's sheet beside this one (it is searched "
                        "for, at most a few seconds on most envelopes)")
    p.add_argument("--smallest-feasible", action="store_true",
                   help="also search the smallest feasible lever arm and Δω* where the grade "
                        "has no closed form for them (joint; search: the lever arm): a search "
                        "per grid point, several times the sheet's time (an infeasible "
                        "point's ways out always include them)")
    p.add_argument("--out", metavar="FILE.xlsx",
                   help="also write the sheet as a workbook a buyer can forward (new, empty, "
                        "or a workbook this tool wrote: nothing else is replaced)")
    add_report(p)


def _requirements(args):
    from ..buying.requirement import complete, derive
    from ..derivation.tolerances import resolve
    from ..io.output_paths import check_workbook_file

    grid, tolerances, lever_arm = request(args, False)
    terms = purchase_terms(args)
    if args.out is not None:  # before any work
        check_workbook_file(args.out)
    check_report(args)
    if lever_arm is None:
        _refuse_method(args, GRADES[grid.settings["bound"]])
        record, witness = derive(grid.designs(), tolerances, terms, args.method or "auto",
                                 args.joint_sheet, args.smallest_feasible,
                                 calibration_routes(args), remedy_limits(args, grid))
    else:
        refuse_unused(args, ["method", "smallest_feasible"], LEVER_ARM_SOLVED)
        table = _lever_arm_table(grid, tolerances, lever_arm).drop(columns="pareto")
        record, witness = complete(table.iloc[0], grid.designs(), resolve(tolerances), terms,
                                   with_remedies=False, routes=calibration_routes(args)), None
    row = _row(record, witness, grid, tolerances, terms, args, lever_arm is None)
    report = None
    if args.report is not None:
        from ..reporting.report_folder import write_point_report
        from ..reporting.studies import record_row

        report = write_point_report("requirements", "Requirement sheet", point_tables(
            grid, tolerances, terms, args.method or "auto", lever_arm), args.report,
            {"requirements": record_row(record)},  # the record computed, not again
            lead=_first_line(row), typed=typed_inputs(args))
    return _answer(row, args.out, report, typed_inputs(args))


def _row(record: dict, witness, grid, tolerances, terms, args, at_lever_arm: bool) -> dict:
    """The record as ``requirements`` answers it: the grade, status and sheet first (the
    JSON contract), then whether it is buildable and why (against the built-in catalogue
    and the routes: the first line for people) and, where it is not, at a given lever arm,
    what real parts do there (choose's closest design and each change that would make it
    work: ``closest``, ``changes``); the witness; the ways out in the units the user
    typed."""
    from ..buying.requirement import buildable
    from ..io.parts_catalogue import load_catalogues
    from .cmd_choose import changes_here, changes_text

    parts = load_catalogues()
    record = {**buildable(record, grid.designs(), terms, parts), **record}
    if record.get("buildable") is False and at_lever_arm and grid.settings[
            "combination"] == "worst":
        record.update(changes_here(args, grid, tolerances, terms, parts,
                                   calibration_routes(args)))
        record["buildable_reason"] += "; with real parts here: " + (
            changes_text(record) or "no part fits this layout")
    first = ("bound", "grade", "status", "sheet", "buildable", "buildable_reason")
    row = {key: plain(record[key]) for key in first if key in record}
    row.update({"layout": grid.layout_name, **{key: plain(value) for key, value in
                                               record.items() if key not in row}})
    if witness is not None:
        row["witness"] = witness
    if row.get("remedies"):
        row["remedies"] = in_typed_units(row["remedies"], args)
    return row


def _first_line(row: dict) -> str:
    """The decision a requirements report leads with: whether the sheet is buildable with
    real parts, and why."""
    if "buildable" not in row:
        return ""
    return (("buildable: " if row["buildable"] else "not buildable as it stands: ")
            + str(row.get("buildable_reason", "")))


def _answer(row: dict, out: str | None, report=None, typed=()) -> Output:
    """The Output of a requirement record, its workbook written to ``out`` (if given, with
    the inputs as ``typed``) unless the solver failed (values not to be trusted are not
    forwarded); ``report``, the report folder written."""
    status, wrote = row["status"], ""
    if out is not None and status in (*ACCEPTED, "infeasible"):
        from ..io.workbook import write_workbook

        wrote = f"; the sheet is in {write_workbook(row, out, typed)}"
    if report is not None:
        wrote += f"; the report is in {report}"
    if status == "infeasible":
        return Output(row, exit_status=EXIT_INFEASIBLE,
                      message=f"infeasible: {row['reason']}{wrote}")
    if status not in ACCEPTED:
        return Output(row, exit_status=EXIT_SOLVER_FAILED, message=f"{status}: {row['reason']}")
    return Output(row, message=wrote[2:])


SWEEP_TABLE_KEYS = ["lever_arm_m", "omega_min_rad_s", "rate_error_rad_s", "omega_max_rad_s",
                    "accel_error_budget_m_s2", *(TOLERANCE_KEYS[n] for n in TOLERANCES),
                    "cost", "status", "pareto"]
SWEEP_HEADER_START = "status,path,reason,"
"""How the header of a sweep table (ALLOCATION_COLUMNS) starts: a file that starts so is one
this tool wrote, which ``--out`` may replace."""


def _refuse_method(args, grade) -> None:
    """--method refused with a grade that does not take one (the joint and yield grades)."""
    if grade.certified or grade.statistical:
        how = ("designed and certified on drawn units" if grade.statistical else
               "solved by the exchange method")
        refuse_unused(args, ["method"], f"with --bound {grade.name} ({how})")


def _counts(table) -> dict:
    """Rows, feasible rows and Pareto rows of a sweep table."""
    return {"points": len(table), "feasible_points": int((table.status == "optimal").sum()),
            "infeasible_points": int((table.status == "infeasible").sum()),
            "pareto_points": int(table.pareto.sum())}


def _infeasible_points(counts: dict, what: str) -> dict:
    """The exit status of a sweep: EXIT_INFEASIBLE where any point is infeasible (its table
    still whole), :func:`~.output.infeasible_status`."""
    return infeasible_status(counts["infeasible_points"], counts["points"], what)


def _encoded(table, fmt: str, folder=None):
    """A chunk's table encoded for the file (put in ``folder`` where given), with its counts
    (run in the worker)."""
    from ..io.table_files import encode

    return encode(table, fmt, folder), _counts(table)


def _summed(pairs, counts: dict):
    """The encoded chunks of (chunk, counts) pairs, their counts added to ``counts``."""
    for chunk, chunk_counts in pairs:
        for key, value in chunk_counts.items():
            counts[key] += value
        yield chunk


def _tables(args, grid, tolerances, lever_arm, runner, finish=None):
    """The sweep's tables (or what ``finish`` makes of each, in the worker) as they come."""
    from ..derivation.sweep import sweep_tables

    if lever_arm is not None:
        table = _lever_arm_table(grid, tolerances, lever_arm)
        return iter([table if finish is None else finish(table)])
    return sweep_tables(grid, tolerances, args.method or "auto", runner, finish=finish)


def _local_workers(runner) -> bool:
    """True where ``runner`` runs its tasks in worker processes of this machine."""
    described = runner.describe()
    return described["executor"] == "local" and described["workers"] > 1


def _checked_sweep(args):
    """The sweep's request, refused where an option does nothing with it, and its outputs
    checked before any work: (grid, tolerances, lever-arm range, file format or None)."""
    from ..derivation.sweep import check_in_memory
    from ..io.output_paths import check_table_file
    from ..io.table_files import table_format

    grid, tolerances, lever_arm = request(args, True)
    purchase_terms(args)  # a config file's [purchase]: checked, though a sweep has no sheet
    if lever_arm is not None:
        refuse_unused(args, ["method", "executor", "scheduler", "workers"], LEVER_ARM_SOLVED)
    if GRADES[grid.settings["bound"]].certified:
        refuse_unused(args, ["method"], "with --bound joint (solved by the exchange method)")
    if args.out is not None and args.report is not None:
        raise InputError("report", "no --out with it (a report holds the table in memory: "
                                   "a sweep for a file is too big to report)", args.report,
                         "--report")
    check_report(args)
    fmt = None
    if args.out is not None:  # before any work
        fmt = table_format(args.out)
        check_table_file(args.out, SWEEP_HEADER_START)
    else:
        check_in_memory(grid.count)
    return grid, tolerances, lever_arm, fmt


def _settings(grid) -> dict:
    """What a sweep's record says of its grade and layout."""
    return {"layout": grid.layout_name,
            **{name: grid.settings[name] for name in ("convention", "bound", "combination")},
            "grade": GRADES[grid.settings["bound"]].label,
            **({"grade_reason": grid.grade_reason} if grid.grade_reason else {})}


def _sweep_to_file(args, grid, tolerances, lever_arm, runner, fmt, local_workers, close):
    """The sweep written to ``--out`` chunk by chunk, as they come: its counts."""
    from ..io.table_files import chunk_folder, write_table

    counts = dict.fromkeys(("points", "feasible_points", "infeasible_points",
                            "pareto_points"), 0)
    with chunk_folder(args.out, local_workers, close) as folder:
        pairs = _tables(args, grid, tolerances, lever_arm, runner,
                        functools.partial(_encoded, fmt=fmt, folder=folder))
        write_table(_summed(pairs, counts), args.out, SWEEP_HEADER_START)
    return counts


def _sweep_report(args, grid, tolerances, lever_arm, table) -> str:
    """``--report DIR``: the sweep's report folder, with its page to explore; in words."""
    from ..io.study_files import TableSpec
    from ..reporting.report_folder import write_point_report

    spec = TableSpec("sweep", "allocation", {
        "grid": grid, "tolerances": tolerances, "lever_arm_range": lever_arm,
        "method": args.method or "auto", "joint_beside": False, "terms": purchase_terms(args)})
    written = write_point_report("sweep", "Sweep", [spec], args.report, {"sweep": table},
                                 typed=typed_inputs(args))
    return f"the report is in {written}"


def _sweep(args):
    import pandas as pd

    grid, tolerances, lever_arm, fmt = _checked_sweep(args)
    settings = _settings(grid)
    with executor(args) as pool:
        runner = Progress(pool, "sweep")
        if args.out is not None:
            counts = _sweep_to_file(args, grid, tolerances, lever_arm, runner, fmt,
                                    _local_workers(pool), pool.close)
            return Output({**counts, **settings, "out": args.out},
                          **_infeasible_points(counts, f"points (the table is in {args.out})"))
        table = pd.concat(list(_tables(args, grid, tolerances, lever_arm, runner)),
                          ignore_index=True)
    rows, counts = plain_rows(table), _counts(table)
    ending = _infeasible_points(counts, "points")
    if args.report is not None:
        said = _sweep_report(args, grid, tolerances, lever_arm, table)
        ending["message"] = "; ".join(filter(None, [ending.get("message"), said]))
    return Output({**counts, **settings, "path": rows[0]["path"]}, rows, "points",
                  row_keys=SWEEP_TABLE_KEYS, **ending)


def _setup_sweep(p):
    add_request(p, axes=True)
    p.add_argument("--out", metavar="FILE.csv|FILE.parquet",
                   help="write the table to this CSV or Parquet file (new, empty, or a table "
                        "this tool wrote: nothing else is replaced), chunks as they come, and "
                        "print only the counts")
    add_report(p)
    add_executor(p)


COMMANDS = (
    Command("requirements", "the full requirement derivation for one design point (budget "
                            "split by a GP)", _setup_requirements, _requirements,
            'requirements --lever-arm "25 mm" --omega-min "10 rps" --omega-max "50 rps" '
            '--specific-force "20 G" --rate-error "2 dps" --bound joint'),
    Command("sweep", "requirements over a grid of lever arm, ω*, Δω*, ω max, with the "
                     "size–cost Pareto front", _setup_sweep, _sweep,
            'sweep --lever-arm "5 mm:200 mm:40:log" --omega-min "1 rev/s:5 rev/s:5" '
            '--out sweep.csv'),
)
