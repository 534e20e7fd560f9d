"""Commands that allocate the budget: ``requirements`` (one design point) and ``sweep`` (a grid
of them, with the size–cost Pareto front). pandas and cvxpy load only when they run."""

from __future__ import annotations

from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from ..errors import EXIT_INFEASIBLE, EXIT_SOLVER_FAILED, InputError
from .request_options import add_request, request
from .options import Command, add_executor, executor, option_name
from .output import Output, plain, plain_rows


def _requirements(args):
    from ..derivation.allocation import allocate, allocate_lever_arm

    grid, tolerances, lever_arm = request(args, False)
    if lever_arm is None:
        table = allocate(grid.designs(), tolerances, args.method)
    else:
        try:
            table = allocate_lever_arm(grid.designs(), lever_arm, tolerances)
        except InputError as err:
            raise err.at(option_name(err.field)) from None
    row = {key: plain(value) for key, value in table.iloc[0].items()}
    status = row["status"]
    if status == "infeasible":
        return Output(row, exit_status=EXIT_INFEASIBLE, message=f"infeasible: {row['reason']}")
    if status not in ("optimal", "optimal_inaccurate"):
        return Output(row, exit_status=EXIT_SOLVER_FAILED, message=f"{status}: {row['reason']}")
    return Output(row)


SWEEP_TABLE_KEYS = ["lever_arm_m", "omega_min_rad_s", "rate_error_rad_s", "omega_max_rad_s",
                    "accel_error_budget_m_s2", *(TOLERANCE_KEYS[n] for n in TOLERANCES),
                    "cost", "status", "pareto"]


def _counted(tables, counts: dict):
    """The tables unchanged, their rows, feasible rows and Pareto rows added to ``counts``."""
    for table in tables:
        counts["points"] += len(table)
        counts["feasible_points"] += int((table.status == "optimal").sum())
        counts["pareto_points"] += int(table.pareto.sum())
        yield table


def _stream(args, grid, tolerances) -> dict:
    """Sweep ``grid`` into the CSV file ``--out``, chunks as they come; the counts."""
    from ..derivation.allocation import ALLOCATION_COLUMNS
    from ..derivation.sweep import sweep_tables
    from ..io.table_files import write_csv

    counts = dict.fromkeys(("points", "feasible_points", "pareto_points"), 0)
    with executor(args) as runner:
        write_csv(_counted(sweep_tables(grid, tolerances, args.method, runner), counts),
                  args.out, ",".join(ALLOCATION_COLUMNS[:3]))
    return counts


def _sweep(args):
    from ..derivation.allocation import allocate_lever_arm
    from ..derivation.sweep import pareto_front, sweep

    grid, tolerances, lever_arm = request(args, True)
    settings = {name: grid.settings[name] for name in ("convention", "bound", "combination")}
    if lever_arm is not None:
        table = allocate_lever_arm(grid.designs(), lever_arm, tolerances)
        table["pareto"] = pareto_front(table)
    elif args.out:
        return Output({**_stream(args, grid, tolerances), **settings, "out": args.out})
    else:
        with executor(args) as runner:
            table = sweep(grid, tolerances, args.method, runner)
    rows = plain_rows(table)
    summary = {"points": len(rows), "feasible_points": int((table.status == "optimal").sum()),
               "pareto_points": int(table.pareto.sum()), **settings, "path": rows[0]["path"]}
    return Output(summary, rows, "points", row_keys=SWEEP_TABLE_KEYS)


def _setup_sweep(p):
    add_request(p, axes=True)
    p.add_argument("--out", metavar="FILE.csv",
                   help="write the table to this CSV, row chunks as they come (for big "
                        "grids: memory stays bounded), and print only the counts")
    add_executor(p)


COMMANDS = (
    Command("requirements", "the full requirement derivation for one design point (budget "
                            "split by a GP)", lambda p: add_request(p, axes=False), _requirements),
    Command("sweep", "requirements over a grid of lever arm, ω*, Δω*, ω max, with the "
                     "size–cost Pareto front", _setup_sweep, _sweep),
)
