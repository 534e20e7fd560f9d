"""The ``gfimu-design`` command line: thin subcommands over the Python API.

Exit statuses:

== =====================================================================================
0  done
1  an internal error (a bug: please report it)
2  bad input: a value, unit, option or file (one line on stderr naming it; nothing written)
3  ``requirements``: the design is infeasible (the result, with its reason, is printed)
4  ``requirements``: the solver failed (status printed; values not to be trusted)
5  ``verify``: a worst-case budget was exceeded by a simulated sample (rows printed)
== =====================================================================================

Every quantity accepts units (``"10 mm"``, ``"5 rev/s"``, ``"0.1 mg"``); a bare number is SI.
``--format json`` prints one JSON object of SI values whose keys carry their unit (see
:mod:`gfimu_design.columns`); ``csv`` the same as rows; ``table`` (default) is for people.
Heavy modules (pandas, cvxpy) load only in the commands that need them.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__, spec
from .accuracy import (CONVENTIONS, DEFAULT_CONVENTION, DEFAULT_RELATIVE_ERROR,
                       accel_error_budget, omega_minmin, optimal_rate_error,
                       region_lower_boundary)
from .columns import COLUMNS
from .design import WORKED_EXAMPLE, design_summary
from .envelope import MotionEnvelope
from .array import AccelerometerArray
from .errors import (EXIT_INFEASIBLE, EXIT_OK, EXIT_SOLVER_FAILED, EXIT_VERIFY_FAILED, GfimuError,
                     InputError)
from .installation import BOUNDS, DEFAULT_BOUND, installation_coefficients
from .tolerances import TOLERANCE_KEYS, TOLERANCES
from .units import datasheet

PROG = "gfimu-design"
CONFIG_SECTIONS = ("design", "tolerances", "lever_arm_range")


class _Parser(argparse.ArgumentParser):
    """argparse, with usage errors as one line and exit status 2."""

    def error(self, message):
        self.exit(2, f"{PROG}: error: {message}\n")


@dataclass
class Output:
    """What a command prints: one record, optional rows, and the exit status."""

    record: dict
    rows: list[dict] | None = None
    rows_name: str = "curve"
    exit_status: int = EXIT_OK
    message: str = ""
    row_keys: list[str] = field(default_factory=list)


def _option_name(name: str) -> str:
    return "--" + name.replace("_", "-")


def _field_option(parser, name: str, required: bool = False, default=None, axis=False):
    item = spec.FIELDS[name]
    shape = "Q or START:STOP:N[:lin|log]" if axis else "Q"
    parser.add_argument(_option_name(name), dest=name, required=required, default=default,
                        metavar=shape, help=f"{item.help} ({item.kind.si_unit})")


def _value(args, name: str) -> float:
    """The SI value of option ``name``, checked."""
    try:
        return spec.quantity(getattr(args, name), name)
    except InputError as err:
        raise err.at(_option_name(name)) from None


def _envelope(args) -> MotionEnvelope:
    return MotionEnvelope(_value(args, "specific_force"), _value(args, "omega_max"),
                          _value(args, "angular_accel"))


# -- the paper's relations ---------------------------------------------------------------------

def _cmd_example(args):
    return Output(design_summary(
        lever_arm=_value(args, "lever_arm"), omega_min=_value(args, "omega_min"),
        rate_error=_value(args, "rate_error"), envelope=_envelope(args),
        convention=args.convention, relative_error=_value(args, "relative_error"),
        bound=args.bound))


def _cmd_region(args):
    v, accel = _value(args, "lever_arm"), _value(args, "accel_error")
    r = _value(args, "relative_error")
    record = {
        "convention": args.convention, "relative_error": r, "lever_arm_m": v,
        "accel_error_m_s2": accel,
        "omega_minmin_rad_s": omega_minmin(accel, v, r, args.convention),
        "rate_error_opt_rad_s": optimal_rate_error(accel, v, r, args.convention),
    }
    if args.curve is None:
        return Output(record)
    try:
        rate_errors = spec.axis(args.curve if args.curve.count(":") == 3 else
                                args.curve + ":log", "rate_error")
    except InputError as err:
        raise err.at("--curve") from None
    if rate_errors.size < 2:
        raise InputError("curve", "START:STOP:N", args.curve, "--curve")
    lower = region_lower_boundary(rate_errors, accel, v, r, args.convention)
    rows = [{"rate_error_rad_s": float(x), "omega_lower_rad_s": float(y)}
            for x, y in zip(rate_errors, lower)]
    return Output(record, rows)


def _cmd_budget(args):
    w, dw, v = (_value(args, name) for name in ("omega_min", "rate_error", "lever_arm"))
    return Output({
        "convention": args.convention, "omega_min_rad_s": w, "rate_error_rad_s": dw,
        "lever_arm_m": v, "accel_error_budget_m_s2": accel_error_budget(w, dw, v, args.convention),
    })


def _cmd_installation(args):
    envelope, v = _envelope(args), _value(args, "lever_arm")
    coeffs = installation_coefficients(envelope, v, args.bound)
    return Output({
        "bound": coeffs.bound, "specific_force_m_s2": envelope.specific_force,
        "omega_max_rad_s": envelope.omega_max, "angular_accel_rad_s2": envelope.angular_accel,
        "lever_arm_m": v,
        "misalignment_coeff_m_s2_per_rad": coeffs.misalignment_coeff_m_s2_per_rad,
        "position_coeff_per_s2": coeffs.position_coeff_per_s2,
    })


# -- allocation: requirements and sweeps --------------------------------------------------------

def _pairs(items, option: str) -> list[tuple[str, str]]:
    """``NAME=VALUE`` option values as (name, value)."""
    pairs = []
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep or not value.strip():
            raise InputError(option, f"NAME=VALUE with NAME one of {', '.join(TOLERANCES)}",
                             item, "--" + option)
        pairs.append((name.strip(), value.strip()))
    return pairs


def _config(path: str) -> tuple[dict, dict]:
    """A requirements TOML file: its sections, and where each field came from."""
    config = spec.load_toml(path)
    for section in config:
        if section not in CONFIG_SECTIONS:
            raise InputError(section, f"a section among {', '.join(CONFIG_SECTIONS)}",
                             where=f"{path}: [{section}]")
    origins = {}

    def locate(dotted, name):
        line = spec.key_line(path, dotted)
        origins[name] = f"{path}:{line}: {dotted}" if line else f"{path}: {dotted}"

    for key in config.get("design", {}):
        locate(f"design.{key}", key)
    for tol, fields in config.get("tolerances", {}).items():
        if not isinstance(fields, dict):
            raise InputError(f"tolerances.{tol}", "a table of lower, upper, …, fixed",
                             where=f"{path}: tolerances.{tol}")
        for key in fields:
            locate(f"tolerances.{tol}.{key}", f"{tol}.{key}")
        origins[f"tolerances.{tol}"] = f"{path}: [tolerances.{tol}]"
    for key in config.get("lever_arm_range", {}):
        locate(f"lever_arm_range.{key}", f"lever_arm_range.{key}")
    return config, origins


def _request(args, axes_allowed: bool):
    """Design points, tolerances and the optional lever-arm range from a file and options."""
    config, origins = _config(args.config) if args.config else ({}, {})
    design = dict(config.get("design", {}))
    for name in list(spec.DESIGN_AXES) + ["noise_bandwidth", "noise_sigmas", "convention",
                                          "bound", "combination", "layout", "array"]:
        if getattr(args, name, None) is not None:
            design[name], origins[name] = getattr(args, name), _option_name(name)
    entries = {name: dict(fields) for name, fields in config.get("tolerances", {}).items()}
    for name, value in _pairs(args.fix, "fix"):
        entries.setdefault(name, {})["fixed"] = value
        origins[f"{name}.fixed"] = origins[f"tolerances.{name}"] = f"--fix {name}"
    for name, value in _pairs(args.limit, "limit"):
        lower, _, upper = value.partition(":")
        entries.setdefault(name, {}).update({"lower": lower, "upper": upper or "inf"})
        for key in ("lower", "upper"):
            origins[f"{name}.{key}"] = f"--limit {name}"
        origins[f"tolerances.{name}"] = f"--limit {name}"
    for name, value in _pairs(args.cost, "cost"):
        weight, _, exponent = value.partition(":")
        entries.setdefault(name, {})["weight"] = weight
        if exponent:
            entries[name]["exponent"] = exponent
        for key in ("weight", "exponent"):
            origins[f"{name}.{key}"] = f"--cost {name}"
        origins[f"tolerances.{name}"] = f"--cost {name}"
    lever_range = dict(config.get("lever_arm_range", {}))
    if args.lever_arm_range:
        lower, _, upper = args.lever_arm_range.partition(":")
        lever_range.update({"lower": lower, "upper": upper})
        for key in ("lower", "upper"):
            origins[f"lever_arm_range.{key}"] = "--lever-arm-range"
    if args.size_cost:
        weight, _, exponent = args.size_cost.partition(":")
        lever_range.update({"weight": weight, **({"exponent": exponent} if exponent else {})})
        for key in ("weight", "exponent"):
            origins[f"lever_arm_range.{key}"] = "--size-cost"
    try:
        grid = spec.grid(design, axes_allowed)
        tolerances = spec.tolerance_overrides(entries)
        lever_arm = spec.lever_arm_range(lever_range) if lever_range else None
    except InputError as err:
        if err.where:  # already located (a file of its own, such as an array file)
            raise
        raise err.at(origins.get(err.field, _option_name(err.field))) from None
    return grid, tolerances, lever_arm


def _allocate_one(args):
    """The allocation row of the single design point the options describe."""
    from .allocation import allocate, allocate_lever_arm

    grid, tolerances, lever_arm = _request(args, False)
    if lever_arm is not None:
        try:
            return allocate_lever_arm(grid.designs(), lever_arm, tolerances)
        except InputError as err:
            raise err.at(_option_name(err.field)) from None
    return allocate(grid.designs(), tolerances, args.method)


def _executor(args):
    from .executors import executor

    return executor(args.executor, args.scheduler, args.workers)


def _cmd_requirements(args):
    row = {key: _plain(value) for key, value in _allocate_one(args).iloc[0].items()}
    status = row["status"]
    if status == "infeasible":
        return Output(row, exit_status=EXIT_INFEASIBLE, message=f"infeasible: {row['reason']}")
    if status not in ("optimal", "optimal_inaccurate"):
        return Output(row, exit_status=EXIT_SOLVER_FAILED, message=f"{status}: {row['reason']}")
    return Output(row)


SWEEP_TABLE_KEYS = ["lever_arm_m", "omega_min_rad_s", "rate_error_rad_s", "omega_max_rad_s",
                    "accel_error_budget_m_s2", *(TOLERANCE_KEYS[n] for n in TOLERANCES),
                    "cost", "status", "pareto"]


def _cmd_sweep(args):
    from .allocation import allocate_lever_arm
    from .sweep import pareto_front, sweep

    grid, tolerances, lever_arm = _request(args, True)
    settings = {"convention": grid.settings["convention"], "bound": grid.settings["bound"],
                "combination": grid.settings["combination"]}
    if lever_arm is not None:
        table = allocate_lever_arm(grid.designs(), lever_arm, tolerances)
        table["pareto"] = pareto_front(table)
    else:
        with _executor(args) as runner:
            try:
                table = sweep(grid, tolerances, args.method, runner, csv_path=args.out)
            except OSError as err:
                raise InputError("out", "a writable file path", str(err), "--out") from None
    if isinstance(table, dict):  # streamed to --out: only the counts come back
        return Output({**table, **settings, "out": args.out})
    rows = [{key: _plain(value) for key, value in row.items()}
            for row in table.to_dict(orient="records")]
    summary = {"points": len(rows), "feasible_points": int((table.status == "optimal").sum()),
               "pareto_points": int(table.pareto.sum()), **settings, "path": rows[0]["path"]}
    return Output(summary, rows, "points", row_keys=SWEEP_TABLE_KEYS)


def _cmd_run(args):
    from tqdm import tqdm

    from .report import write_report
    from .study import load_study, run_study

    study = load_study(args.study)
    out_dir = Path(args.out) if args.out else Path("reports") / study.name
    runner = _executor(args) if args.executor else contextlib.nullcontext()
    with runner as executor, tqdm(total=len(study.tables) + 1, desc=study.name, unit="table",
                                  delay=1.0, disable=True if args.quiet else None,
                                  file=sys.stderr, leave=False) as bar:
        def progress(name):
            bar.set_postfix_str(f"{name} done", refresh=False)
            bar.update(1)
        tables = run_study(study, progress, executor)
        bar.set_postfix_str("report")
        write_report(study, tables, out_dir)
        bar.update(1)
    record = {"study": study.name, "out": str(out_dir), "tables": len(tables),
              "rows": sum(len(frame) for frame in tables.values())}
    infeasible = sum(int((frame.status == "infeasible").sum()) for frame in tables.values()
                     if "status" in frame)
    record["infeasible_rows"] = infeasible
    return Output(record)


VERIFY_TABLE_KEYS = ["bound", "draws", "samples", "components", "max_rate_error_rad_s",
                     "p999_rate_error_rad_s", "fraction_above", "worst_to_prediction", "verdict"]


def _cmd_verify(args):
    from .verification import verify

    grid, tolerances, lever_arm = _request(args, False)
    designs = grid.designs()
    if lever_arm is not None:
        raise InputError("lever_arm_range", "a fixed lever arm to verify (leave out "
                                            "--lever-arm-range)", where="--lever-arm-range")
    bounds = [b.strip() for b in args.bounds.split(",")]
    for bound in bounds:
        if bound not in BOUNDS:
            raise InputError("bounds", f"a comma-separated list of {', '.join(BOUNDS)}",
                             args.bounds, "--bounds")
    with _executor(args) as runner:
        table = verify(designs, tolerances, bounds, args.units, args.states, args.adversarial,
                       args.seed, runner)
    rows = [{key: _plain(value) for key, value in row.items()}
            for row in table.to_dict(orient="records")]
    guaranteed = table[(table.draws == "all") & (designs.combination == "worst")]
    failed = bool(guaranteed.verdict.str.startswith("exceeded").any())
    summary = {"convention": designs.convention, "combination": designs.combination,
               "lever_arm_m": float(designs.lever_arm[0]),
               "omega_min_rad_s": float(designs.omega_min[0]),
               "rate_error_rad_s": float(designs.rate_error[0]), "seed": args.seed}
    return Output(summary, rows, "rows", row_keys=VERIFY_TABLE_KEYS,
                  exit_status=EXIT_VERIFY_FAILED if failed else EXIT_OK,
                  message="verification: samples above Δω* (see verdict)" if failed else "")


def _cmd_array(args):
    from .layouts import describe, layout, load_array

    v = _value(args, "lever_arm") if args.lever_arm is not None else None
    if args.array:
        array = load_array(args.array)
        if v is not None:
            array = AccelerometerArray(array.layout().positions * v, array.axes)
    else:
        array = layout(args.layout or "six", v if v is not None else 0.1)
    summary, rows = describe(array, _envelope(args), args.bound)
    return Output({key: _plain(value) for key, value in summary.items()}, rows,
                  "accelerometers_table", row_keys=ARRAY_TABLE_KEYS)


ARRAY_TABLE_KEYS = ["accelerometer", "x_m", "y_m", "z_m", "ex", "ey", "ez",
                    "force_parallel_m_s2", "force_orthogonal_m_s2",
                    "misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2"]


# -- option sets ----------------------------------------------------------------------------------

def _add_convention(parser, default=DEFAULT_CONVENTION):
    parser.add_argument("--convention", choices=sorted(CONVENTIONS), default=default,
                        help="rate-error coefficient: paper (3/2, as printed) or exact "
                             f"(3/4, derived from estimator (2)); default {DEFAULT_CONVENTION}")


def _add_relative_error(parser):
    _field_option(parser, "relative_error", default=str(DEFAULT_RELATIVE_ERROR))


def _add_bound(parser, default=DEFAULT_BOUND):
    parser.add_argument("--bound", choices=BOUNDS, default=default,
                        help=f"installation bound grade; default {DEFAULT_BOUND}")


def _setup_example(p):
    envelope = WORKED_EXAMPLE["envelope"]
    defaults = {"lever_arm": WORKED_EXAMPLE["lever_arm"],
                "omega_min": WORKED_EXAMPLE["omega_min"],
                "rate_error": WORKED_EXAMPLE["rate_error"],
                "specific_force": envelope.specific_force, "omega_max": envelope.omega_max,
                "angular_accel": envelope.angular_accel}
    for name, default in defaults.items():
        _field_option(p, name, default=str(default))
    _add_convention(p)
    _add_relative_error(p)
    _add_bound(p)


def _setup_region(p):
    _field_option(p, "lever_arm", required=True)
    _field_option(p, "accel_error", required=True)
    _add_convention(p)
    _add_relative_error(p)
    p.add_argument("--curve", metavar="START:STOP:N",
                   help="also the boundary Ω'(Δω*) of (5) at N log-spaced rate tolerances")


def _setup_budget(p):
    for name in ("omega_min", "rate_error", "lever_arm"):
        _field_option(p, name, required=True)
    _add_convention(p)


def _setup_installation(p):
    _field_option(p, "specific_force", required=True)
    _field_option(p, "omega_max", required=True)
    _field_option(p, "angular_accel", default="0")
    _field_option(p, "lever_arm", required=True)
    _add_bound(p)


def _add_array(p):
    from .layouts import LAYOUTS

    group = p.add_mutually_exclusive_group()
    group.add_argument("--layout", choices=tuple(LAYOUTS), default=None,
                       help="a built-in accelerometer layout (default six, Fig. 2)")
    group.add_argument("--array", metavar="FILE", default=None,
                       help="an array from a TOML or CSV file (gfimu_design/layouts.py)")


def _setup_allocation(p, axes: bool):
    p.add_argument("--config", metavar="FILE.toml",
                   help="design, tolerances and lever-arm range from a TOML file (options "
                        "override it); schema in gfimu_design/spec.py")
    for name in spec.DESIGN_AXES + ("noise_bandwidth", "noise_sigmas"):
        _field_option(p, name, axis=axes and name in spec.DESIGN_AXES)
    _add_convention(p, default=None)
    _add_bound(p, default=None)
    p.add_argument("--combination", choices=spec.CHOICES["combination"], default=None,
                   help="worst: sum of worst cases (default); rss: root-sum-square of k-σ terms")
    _add_array(p)
    p.add_argument("--fix", action="append", metavar="NAME=Q",
                   help=f"fix a tolerance (a chosen part), NAME one of {', '.join(TOLERANCES)}")
    p.add_argument("--limit", action="append", metavar="NAME=LOWER:UPPER",
                   help="technology limits of a tolerance (UPPER may be inf)")
    p.add_argument("--cost", action="append", metavar="NAME=WEIGHT[:EXPONENT]",
                   help="cost weight (and exponent) of a tolerance")
    p.add_argument("--lever-arm-range", metavar="LOWER:UPPER",
                   help="make the lever arm a design variable within this range")
    p.add_argument("--size-cost", metavar="WEIGHT[:EXPONENT]",
                   help="size cost of the lever arm: weight·(v/upper)^exponent")
    p.add_argument("--method", choices=("auto", "closed_form", "cvxpy", "cvxpy_rebuild"),
                   default="auto", help="solution path; auto is the vectorised closed form")
    if axes:
        p.add_argument("--out", metavar="FILE.csv",
                       help="write the table to this CSV, row chunks as they come (for big "
                            "grids: memory stays bounded), and print only the counts")
        _add_executor(p)


def _add_executor(p, default="local"):
    from .executors import EXECUTORS

    p.add_argument("--executor", choices=EXECUTORS, default=default,
                   help="where chunks run: local processes (default: every core) or a Dask "
                        "cluster" + ("; default: the study's" if default is None else ""))
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="dask: the scheduler of a running cluster (tcp://host:8786); "
                        "without it a LocalCluster is started")
    p.add_argument("--workers", type=int, default=None,
                   help="local processes or LocalCluster workers (default: every core)")


def _setup_verify(p):
    from .verification import DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES, DEFAULT_UNITS

    _setup_allocation(p, False)
    p.add_argument("--bounds", default=",".join(BOUNDS),
                   help="bound grades to allocate and verify, comma-separated (default all)")
    p.add_argument("--units", type=int, default=DEFAULT_UNITS, help="random imperfect units")
    p.add_argument("--states", type=int, default=DEFAULT_STATES,
                   help="motion states per random unit")
    p.add_argument("--adversarial", type=int, default=DEFAULT_ADVERSARIAL,
                   help="adversarial samples (worst-case corners and directions)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help="random seed")
    _add_executor(p)


def _setup_array(p):
    _add_array(p)
    _field_option(p, "lever_arm")
    _field_option(p, "specific_force", default="1 g")
    _field_option(p, "omega_max", default="5 rev/s")
    _field_option(p, "angular_accel", default="0")
    p.add_argument("--bound", choices=("paper", "tight"), default="tight",
                   help="installation bound of the per-accelerometer coefficients")


def _setup_run(p):
    p.add_argument("study", metavar="STUDY.toml", help="the study file (schema: "
                                                       "gfimu_design/study.py)")
    p.add_argument("--out", metavar="DIR", help="report folder; default reports/NAME")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    _add_executor(p, default=None)


COMMANDS = (
    ("run", _setup_run, _cmd_run,
     "run a study file: report.html, one CSV per table and manifest.json in one folder"),
    ("verify", _setup_verify, _cmd_verify,
     "prove a requirement by simulation: imperfect units in motion, per bound grade"),
    ("array", _setup_array, _cmd_array,
     "what an accelerometer array observes: rank, gains, per-accelerometer coefficients"),
    ("requirements", lambda p: _setup_allocation(p, False), _cmd_requirements,
     "the full requirement derivation for one design point (budget split by a GP)"),
    ("sweep", lambda p: _setup_allocation(p, True), _cmd_sweep,
     "requirements over a grid of lever arm, ω*, Δω*, ω max, with the size-cost Pareto front"),
    ("example", _setup_example, _cmd_example,
     "every relation for one unit, on the paper's worked example by default"),
    ("region", _setup_region, _cmd_region,
     "effective region (5)-(6): Ω_minmin and Δω** for a lever arm and accelerometer error"),
    ("budget", _setup_budget, _cmd_budget,
     "required accelerometer accuracy (7) for ω*, Δω* and v"),
    ("installation", _setup_installation, _cmd_installation,
     "coefficients of ε and η in the installation bound (10)"),
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser: one subcommand per row of :data:`COMMANDS`."""
    parser = _Parser(prog=PROG, description="Requirements for gyro-free (accelerometer-only) "
                                            "inertial measurement units.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, setup, action, help_text in COMMANDS:
        p = sub.add_parser(name, help=help_text, description=help_text)
        setup(p)
        p.add_argument("--format", choices=("table", "json", "csv"), default="table",
                       help="output: table for people (default), json or csv for tools")
        p.set_defaults(action=action)
    return parser


# -- output -------------------------------------------------------------------------------------

def _plain(value):
    """JSON/CSV-ready value: numpy scalars as Python values, NaN as None."""
    value = value.item() if isinstance(value, np.generic) else value
    return None if isinstance(value, float) and math.isnan(value) else value


def _csv(rows: list[dict]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()


def _line(key: str, value, width: int) -> str:
    label, kind = COLUMNS[key]
    if isinstance(value, float) and kind is None:
        return f"  {label:<{width}}  {value:.6g}"
    if kind is None or not isinstance(value, float):
        return f"  {label:<{width}}  {'' if value is None else value}"
    return f"  {label:<{width}}  {value:<14.6g} {kind.si_unit:<10} {datasheet(value, kind)}"


def _table(title: str, record: dict) -> str:
    width = max(len(COLUMNS[key][0]) for key in record)
    return "\n".join([title] + [_line(key, value, width) for key, value in record.items()])


def _columns_table(rows: list[dict], keys: list[str] | None = None) -> str:
    """Rows for people: one column per key, in its datasheet unit (or SI and datasheet)."""
    keys = keys or list(rows[0])
    compact = len(keys) > 4
    header, cells = [], [[] for _ in rows]
    for key in keys:
        label, kind = COLUMNS[key]
        if kind is None or compact:
            header.append(label)
        else:
            header += [f"{label} ({kind.si_unit})", ""]
        for cell, row in zip(cells, rows):
            value = row[key]
            if kind is None or not isinstance(value, float):
                text = f"{value:.4g}" if isinstance(value, float) else str(value)
                cell.append("" if value is None else text)
            elif compact:
                cell.append(datasheet(value, kind) or f"{value:.4g}")
            else:
                cell += [f"{value:.6g}", datasheet(value, kind)]
    widths = [max(len(x) for x in col) for col in zip(header, *cells)]
    return "\n".join("  " + "  ".join(f"{x:>{w}}" for x, w in zip(line, widths)).rstrip()
                     for line in [header, *cells])


REQUIREMENT_SECTIONS = (
    ("Design point", ("convention", "bound", "combination", "lever_arm_m", "omega_min_rad_s",
                      "rate_error_rad_s", "specific_force_m_s2", "omega_max_rad_s",
                      "angular_accel_rad_s2")),
    ("Budget (7) and the motion at the accelerometers",
     ("accel_error_budget_m_s2", "force_parallel_m_s2", "force_orthogonal_m_s2",
      "noise_gain_rthz", "misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2")),
    ("Requirement sheet", tuple(TOLERANCE_KEYS[n] for n in TOLERANCES)),
    ("Totals", ("sensor_error_m_s2", "installation_error_m_s2", "total_error_m_s2",
                "budget_used")),
    ("Optimum", ("status", "path", "reason", "cost", "size_cost",
                 "budget_marginal_cost_per_m_s2", "budget_elasticity", "binding",
                 "lever_arm_min_feasible_m", "rate_error_min_feasible_rad_s")),
)


def _requirements_table(record: dict) -> str:
    parts = [f"{PROG} requirements"]
    for title, keys in REQUIREMENT_SECTIONS:
        present = {key: record[key] for key in keys if key in record}
        if any(value not in (None, "") for value in present.values()):
            parts.append(_table(f"\n{title}", present))
    return "\n".join(parts)


def render(command: str, output: Output, fmt: str) -> str:
    """The text ``command`` prints for ``output`` in format ``fmt``."""
    record, rows = output.record, output.rows
    if fmt == "json":
        data = {k: _plain(v) for k, v in record.items()}
        if rows is not None:
            data[output.rows_name] = [{k: _plain(v) for k, v in row.items()} for row in rows]
        return json.dumps(data, indent=2)
    if fmt == "csv":
        if rows and output.rows_name != "curve":
            return _csv(rows).rstrip("\n")
        return _csv([{**record, **row} for row in rows] if rows else [record]).rstrip("\n")
    if command == "requirements":
        return _requirements_table(record)
    text = _table(f"{PROG} {command}", record)
    return text + "\n\n" + _columns_table(rows, output.row_keys or None) if rows else text


def main(argv=None) -> int:
    """Run the CLI; returns the exit status (see the module docstring)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as done:  # usage error (2), or --help / --version (0)
        return done.code
    try:
        output = args.action(args)
        print(render(args.command, output, args.format))
    except BrokenPipeError:  # the reader (e.g. `head`) went away: not an error of ours
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keeps interpreter exit quiet
        return EXIT_OK
    except InputError as err:
        print(f"{PROG}: error: {err.describe(err.where or _option_name(err.field))}",
              file=sys.stderr)
        return err.exit_status
    except GfimuError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return err.exit_status
    if output.message:
        print(f"{PROG}: {output.message}", file=sys.stderr)
    return output.exit_status


if __name__ == "__main__":
    sys.exit(main())
