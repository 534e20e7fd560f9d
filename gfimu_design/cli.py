"""The ``gfimu-design`` command line: thin subcommands over the Python API.

Exit statuses: 0 done; 2 bad input (a value, unit or option; one line on stderr naming it);
1 an internal error (a bug: please report it).

Every quantity accepts units (``"10 mm"``, ``"5 rev/s"``, ``"0.1 mg"``); a bare number is SI.
``--format json`` prints one JSON object of SI values whose keys carry their unit (see
:mod:`gfimu_design.columns`); ``csv`` the same as rows; ``table`` (default) is for people.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import sys

import numpy as np

from . import __version__
from .accuracy import (CONVENTIONS, DEFAULT_CONVENTION, DEFAULT_RELATIVE_ERROR,
                       accel_error_budget, omega_minmin, optimal_rate_error,
                       region_lower_boundary)
from .columns import COLUMNS
from .design import WORKED_EXAMPLE, design_summary
from .envelope import MotionEnvelope
from .errors import GfimuError, InputError
from .installation import BOUNDS, DEFAULT_BOUND, installation_coefficients
from .units import (ACCELERATION, ANGULAR_ACCELERATION, ANGULAR_RATE, LENGTH, RATIO, Kind,
                    datasheet, parse_quantity)
from .validation import non_negative, positive

PROG = "gfimu-design"

# Quantity options: destination -> (kind, check of the SI value, help).
QUANTITIES: dict[str, tuple[Kind, object, str]] = {
    "lever_arm": (LENGTH, positive, "lever arm v: distance of each accelerometer from O"),
    "accel_error": (ACCELERATION, positive, "total accelerometer error ΔA^max"),
    "relative_error": (RATIO, positive, "relative-error limit r of (5), default 0.5"),
    "omega_min": (ANGULAR_RATE, positive, "smallest rate ω* at which the accuracy must hold"),
    "rate_error": (ANGULAR_RATE, positive, "rate tolerance Δω* (Δω*^max)"),
    "specific_force": (ACCELERATION, non_negative, "largest specific force |W0| of the motion"),
    "omega_max": (ANGULAR_RATE, positive, "largest rate ω of the motion"),
    "angular_accel": (ANGULAR_ACCELERATION, non_negative,
                      "largest angular acceleration |ω̇| of the motion, default 0"),
}


class _Parser(argparse.ArgumentParser):
    """argparse, with usage errors as one line and exit status 2."""

    def error(self, message):
        self.exit(2, f"{PROG}: error: {message}\n")


def _option(parser, dest: str, required: bool = False, default=None):
    kind, _, help_text = QUANTITIES[dest]
    parser.add_argument("--" + dest.replace("_", "-"), dest=dest, required=required,
                        default=default, metavar="Q", help=f"{help_text} ({kind.si_unit})")


def _quantity(args, dest: str) -> float | None:
    """The SI value of option ``dest``, parsed with units and checked, or None if not given."""
    raw = getattr(args, dest)
    if raw is None:
        return None
    kind, check, _ = QUANTITIES[dest]
    try:
        return check(parse_quantity(raw, kind, dest), dest)
    except InputError as err:
        raise InputError(dest, err.expected, raw) from None


def _range(text: str, dest: str, kind: Kind) -> np.ndarray:
    """``START:STOP:N`` (e.g. ``"0.1 deg/s:100 deg/s:50"``) as N log-spaced SI values."""
    parts = text.split(":")
    expected = f"START:STOP:N with START < STOP of {kind.name} and N >= 2"
    if len(parts) != 3 or not parts[2].strip().isdigit() or int(parts[2]) < 2:
        raise InputError(dest, expected, text)
    start, stop = (positive(parse_quantity(p, kind, dest), dest) for p in parts[:2])
    if not start < stop:
        raise InputError(dest, expected, text)
    return np.geomspace(start, stop, int(parts[2]))


def _envelope(args) -> MotionEnvelope:
    return MotionEnvelope(_quantity(args, "specific_force"), _quantity(args, "omega_max"),
                          _quantity(args, "angular_accel") or 0.0)


# -- commands: each returns (record, rows or None) -------------------------------------------

def _cmd_example(args):
    record = design_summary(
        lever_arm=_quantity(args, "lever_arm"), omega_min=_quantity(args, "omega_min"),
        rate_error=_quantity(args, "rate_error"), envelope=_envelope(args),
        convention=args.convention, relative_error=_quantity(args, "relative_error"),
        bound=args.bound)
    return record, None


def _cmd_region(args):
    v, accel = _quantity(args, "lever_arm"), _quantity(args, "accel_error")
    r = _quantity(args, "relative_error")
    record = {
        "convention": args.convention, "relative_error": r, "lever_arm_m": v,
        "accel_error_m_s2": accel,
        "omega_minmin_rad_s": omega_minmin(accel, v, r, args.convention),
        "rate_error_opt_rad_s": optimal_rate_error(accel, v, r, args.convention),
    }
    if args.curve is None:
        return record, None
    rate_errors = _range(args.curve, "curve", ANGULAR_RATE)
    lower = region_lower_boundary(rate_errors, accel, v, r, args.convention)
    rows = [{"rate_error_rad_s": float(x), "omega_lower_rad_s": float(y)}
            for x, y in zip(rate_errors, lower)]
    return record, rows


def _cmd_budget(args):
    w, dw, v = (_quantity(args, name) for name in ("omega_min", "rate_error", "lever_arm"))
    return {
        "convention": args.convention, "omega_min_rad_s": w, "rate_error_rad_s": dw,
        "lever_arm_m": v, "accel_error_budget_m_s2": accel_error_budget(w, dw, v, args.convention),
    }, None


def _cmd_installation(args):
    envelope, v = _envelope(args), _quantity(args, "lever_arm")
    coeffs = installation_coefficients(envelope, v, args.bound)
    return {
        "bound": coeffs.bound, "specific_force_m_s2": envelope.specific_force,
        "omega_max_rad_s": envelope.omega_max, "angular_accel_rad_s2": envelope.angular_accel,
        "lever_arm_m": v,
        "misalignment_coeff_m_s2_per_rad": coeffs.misalignment_coeff_m_s2_per_rad,
        "position_coeff_per_s2": coeffs.position_coeff_per_s2,
    }, None


def _add_convention(parser):
    parser.add_argument("--convention", choices=sorted(CONVENTIONS), default=DEFAULT_CONVENTION,
                        help="rate-error coefficient: paper (3/2, as printed) or exact "
                             "(3/4, derived from estimator (2)); default %(default)s")
    _option(parser, "relative_error", default=str(DEFAULT_RELATIVE_ERROR))


def _add_bound(parser):
    parser.add_argument("--bound", choices=BOUNDS, default=DEFAULT_BOUND,
                        help="installation bound grade; default %(default)s")


def _setup_example(p):
    _option(p, "lever_arm", default=str(WORKED_EXAMPLE["lever_arm"]))
    _option(p, "omega_min", default=str(WORKED_EXAMPLE["omega_min"]))
    _option(p, "rate_error", default=str(WORKED_EXAMPLE["rate_error"]))
    envelope = WORKED_EXAMPLE["envelope"]
    _option(p, "specific_force", default=str(envelope.specific_force))
    _option(p, "omega_max", default=str(envelope.omega_max))
    _option(p, "angular_accel", default=str(envelope.angular_accel))
    _add_convention(p)
    _add_bound(p)


def _setup_region(p):
    _option(p, "lever_arm", required=True)
    _option(p, "accel_error", required=True)
    _add_convention(p)
    p.add_argument("--curve", metavar="START:STOP:N",
                   help="also the boundary Ω'(Δω*) of (5) at N log-spaced rate tolerances")


def _setup_budget(p):
    for name in ("omega_min", "rate_error", "lever_arm"):
        _option(p, name, required=True)
    _add_convention(p)


def _setup_installation(p):
    _option(p, "specific_force", required=True)
    _option(p, "omega_max", required=True)
    _option(p, "angular_accel", default="0")
    _option(p, "lever_arm", required=True)
    _add_bound(p)


COMMANDS = (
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
    """JSON/CSV-ready value: numpy scalars as Python numbers."""
    return value.item() if isinstance(value, np.generic) else value


def _csv(rows: list[dict]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: _plain(v) for k, v in row.items()} for row in rows)
    return out.getvalue()


def _table(title: str, record: dict) -> str:
    lines = [title]
    width = max(len(COLUMNS[key][0]) for key in record)
    for key, value in record.items():
        label, kind = COLUMNS[key]
        if kind is None or isinstance(value, str):
            lines.append(f"  {label:<{width}}  {value}")
        else:
            lines.append(f"  {label:<{width}}  {value:<14.6g} {kind.si_unit:<10} "
                         f"{datasheet(value, kind)}")
    return "\n".join(lines)


def _columns_table(rows: list[dict]) -> str:
    """Rows for people: one column per key, in SI and in its datasheet unit."""
    header, cells = [], [[] for _ in rows]
    for key in rows[0]:
        label, kind = COLUMNS[key]
        header += [f"{label} ({kind.si_unit})", ""]
        for cell, row in zip(cells, rows):
            cell += [f"{row[key]:.6g}", datasheet(row[key], kind)]
    widths = [max(len(x) for x in col) for col in zip(header, *cells)]
    return "\n".join("  " + "  ".join(f"{x:>{w}}" for x, w in zip(line, widths)).rstrip()
                     for line in [header, *cells])


def render(command: str, record: dict, rows: list[dict] | None, fmt: str) -> str:
    """The text ``command`` prints for ``record`` (and the optional table ``rows``)."""
    if fmt == "json":
        data = {k: _plain(v) for k, v in record.items()}
        if rows is not None:
            data["curve"] = [{k: _plain(v) for k, v in row.items()} for row in rows]
        return json.dumps(data, indent=2)
    if fmt == "csv":
        return _csv([{**record, **row} for row in rows] if rows else [record]).rstrip("\n")
    text = _table(f"{PROG} {command}", record)
    return text + "\n\n" + _columns_table(rows) if rows else text


def main(argv=None) -> int:
    """Run the CLI; returns the exit status (see the module docstring)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as done:  # usage error (2), or --help / --version (0)
        return done.code
    try:
        record, rows = args.action(args)
        print(render(args.command, record, rows, args.format))
    except BrokenPipeError:  # the reader (e.g. `head`) went away: not an error of ours
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keeps interpreter exit quiet
    except InputError as err:
        print(f"{PROG}: error: {err.describe('--' + err.field.replace('_', '-'))}",
              file=sys.stderr)
        return err.exit_status
    except GfimuError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return err.exit_status
    return 0


if __name__ == "__main__":
    sys.exit(main())
