"""The ``optimise-layout`` command: the positions and axes of N accelerometers inside a
housing that minimise a criterion, certified in a grade beside the built-in layouts of the
same count (:mod:`gfimu_design.derivation.layout_optimisation`); the array as a file the
other commands read (``--out``), a report with its drawing (``--report``)."""

from __future__ import annotations

from ..derivation.choices import LAYOUT_AXES, LAYOUT_CRITERIA, LAYOUT_MOUNTS
from ..errors import EXIT_INFEASIBLE, InputError
from .options import Command, refuse_unused, whole_number
from .output import Output, plain, plain_rows
from .request_options import (
    add_report,
    add_request,
    check_report,
    housing_of,
    request,
    typed_inputs,
)

DEFAULT_HOUSING = "60 mm cube"
LAYOUT_TABLE_KEYS = ["layout", "accelerometers", "lever_arm_m", "status", "cost", "cost_ratio",
                     "crb_worst_component", "crb_largest"]
RECORD_KEYS = ("cost", "cost_ratio", "criterion", "criterion_value", "start", "bound", "status",
               "reason", "lever_arm_m", "housing", "crb_worst_component", "crb_largest",
               "crb_isotropic", "crb_attainable", "rate_error_gain_per_m",
               "rate_error_gain_least_per_m", "rate_directions")


def _problem(args):
    """The LayoutProblem of the options, and the request's tolerances."""
    from ..derivation.layout_optimisation import LayoutProblem
    from ..io.fields import housing

    refuse_unused(args, ["lever_arm", "layout", "array", "lever_arm_range", "size_cost"],
                  "with optimise-layout (it places the accelerometers in --housing)")
    grid, tolerances, _ = request(args, False)
    box = housing_of(args) or housing(DEFAULT_HOUSING)
    axes = args.axes or ("free" if args.accelerometers >= 12 else "radial")
    try:
        return LayoutProblem(args.accelerometers, box, grid.designs(), args.criterion,
                             args.mount, axes, tolerances), tolerances
    except InputError as err:
        raise err.at(f"--{err.field}") from None


def _optimise_layout(args):
    from ..derivation.layout_optimisation import OPTIMISED, optimise_layout
    from ..io.array_files import array_text, check_array_file, write_array

    if args.out is not None:
        if not str(args.out).lower().endswith(".toml"):
            raise InputError("out", "an array file name ending in .toml (what --array reads "
                                    "back)", args.out, "--out")
        check_array_file(args.out)
    check_report(args)
    problem, _ = _problem(args)
    table, array, witness = optimise_layout(problem, args.starts, args.seed, args.evaluations)
    first = table.iloc[0]
    baseline = table.iloc[1:].sort_values("cost").iloc[0] if len(table) > 1 else None
    record = {"positions_m": array.positions.tolist(), "axes": array.axes.tolist(),
              "accelerometers": array.size, "mount": problem.mount, "axis_mode": problem.axes,
              **{key: plain(first[key]) for key in RECORD_KEYS},
              "baseline_layout": None if baseline is None else baseline.layout,
              "baseline_cost": None if baseline is None else plain(baseline.cost)}
    if witness is not None:
        record["witness"] = witness
    ending = {}
    if first.status not in ("optimal", "optimal_inaccurate"):
        ending = {"exit_status": EXIT_INFEASIBLE,
                  "message": f"infeasible: {first.reason or first.status}"}
    written = []
    if args.out is not None:
        notes = [f"{OPTIMISED} by optimise-layout: {problem.count} accelerometers in a "
                 f"{problem.housing}, criterion {problem.criterion}",
                 f"sheet cost {first.cost:.6g} in the {problem.designs.bound} grade "
                 f"({first.cost_ratio:.3g}× the best built-in layout's)"]
        target = write_array(array_text(array, OPTIMISED, notes), args.out)
        written.append(f"the array is in {target}")
    if args.report is not None:
        written.append(f"the report is in {_report(args, problem, table)}")
    if written:
        ending["message"] = "; ".join(filter(None, [ending.get("message"), *written]))
    return Output(record, plain_rows(table), "layouts", row_keys=LAYOUT_TABLE_KEYS, **ending)


def _report(args, problem, table):
    """The report folder of an optimisation: its table, as a study's would be."""
    from ..io.study_files import TableSpec
    from ..reporting.report_folder import write_point_report

    specs = [TableSpec("layout_optimisation", "layout_optimisation", {"problem": problem})]
    return write_point_report("optimise-layout", "An optimised accelerometer layout", specs,
                              args.report, {"layout_optimisation": table},
                              typed=typed_inputs(args))


def _setup(p):
    add_request(p, axes=False)
    p.add_argument("--accelerometers", type=int, default=12,
                   help="how many accelerometers N (default 12)")
    p.add_argument("--mount", choices=LAYOUT_MOUNTS, default="single",
                   help="single accelerometers (default), or triads at N/3 sites")
    p.add_argument("--axes", choices=LAYOUT_AXES, default=None,
                   help="single accelerometers' axes: radial (never read ω̇) or free; default "
                        "radial below 12 accelerometers, free from 12")
    p.add_argument("--criterion", choices=LAYOUT_CRITERIA, default="cost",
                   help="what the search minimises: the closed-form sheet's cost (default), "
                        "the worst-direction Cramér–Rao bound of the rate (crb), or the design "
                        "matrix's condition; the result is certified in --bound's grade")
    p.add_argument("--starts", type=whole_number(0), default=4,
                   help="random starts besides the built-in layouts of the same count (default 4)")
    p.add_argument("--seed", type=whole_number(0), default=0,
                   help="seed of the random starts, an integer >= 0 (default 0)")
    p.add_argument("--evaluations", type=whole_number(1), default=3000,
                   help="criterion evaluations per start (default 3000)")
    p.add_argument("--out", metavar="FILE.toml", default=None,
                   help="also write the array as a file --array reads: new, empty, or an array "
                        "file this tool wrote")
    add_report(p)


COMMANDS = (
    Command("optimise-layout", "positions and axes of N accelerometers in a housing that "
                               "minimise the sheet's cost (or the Cramér–Rao bound), certified "
                               "beside the built-in layouts", _setup, _optimise_layout,
            "optimise-layout --accelerometers 9 --housing '60 mm cube' --out nine.toml"),
)
