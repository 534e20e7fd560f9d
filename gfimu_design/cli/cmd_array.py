"""The ``array`` command (what an accelerometer array observes, its rate-error gains and each
accelerometer's force projections and installation coefficients) and ``layouts`` (the
built-in layouts compared like for like, :mod:`gfimu_design.derivation.layout_comparison`).
What only the commands need is imported in them: building the options stays light."""

from __future__ import annotations

from ..errors import InputError
from ..io.fields import housing
from ..physics.array import AccelerometerArray
from ..physics.builtin_layouts import LAYOUTS, layout
from ..physics.housing import Housing
from .options import (
    Command,
    add_array,
    add_housing,
    add_relative_error,
    envelope,
    field_option,
    value,
)
from .output import Output, plain, plain_rows

ARRAY_TABLE_KEYS = ["accelerometer", "x_m", "y_m", "z_m", "ex", "ey", "ez",
                    "force_parallel_m_s2", "force_orthogonal_m_s2",
                    "misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2"]


LAYOUTS_TABLE_KEYS = ["layout", "accelerometers", "lever_arm_m", "rate_error_coefficient",
                      "omega_minmin_rad_s", "accel_error_budget_m_s2", "status",
                      "cost_per_accelerometer", "cost"]


def _size(args) -> tuple[float | None, Housing | None]:
    """(lever arm, housing) of ``--lever-arm`` or ``--housing`` (not both), each None where
    not given."""
    if args.housing is not None and args.lever_arm is not None:
        raise InputError("housing", "either --lever-arm or --housing, not both", args.housing,
                         "--housing")
    if args.housing is None:
        return (value(args, "lever_arm") if args.lever_arm is not None else None), None
    try:
        return None, housing(args.housing)
    except InputError as err:
        raise err.at("--housing") from None


def _array(args):
    from ..io.array_files import load_array
    from ..physics.observability import describe

    v, box = _size(args)
    array = load_array(args.array) if args.array else layout(args.layout or "six")
    if box is not None:
        v = box.lever_arm(array)
    if v is not None or not args.array:  # a file's array keeps its own size
        array = AccelerometerArray(array.layout().positions * (v or 0.1), array.layout().axes)
    summary, rows = describe(array, envelope(args), args.bound)
    summary = {"layout": args.array or args.layout or "six", **summary}
    return Output({key: plain(item) for key, item in summary.items()}, rows,
                  "accelerometers_table", row_keys=ARRAY_TABLE_KEYS)


def _layouts(args):
    from ..derivation.layout_comparison import BOUND, CONVENTION, compare

    names = [name.strip() for name in args.layouts.split(",")]
    if any(name not in LAYOUTS for name in names):
        raise InputError("layouts", f"a comma-separated list among {', '.join(LAYOUTS)}",
                         args.layouts, "--layouts")
    v, box = _size(args)
    table = compare(names, envelope(args), value(args, "accel_error"),
                    value(args, "omega_min"), value(args, "rate_error"),
                    value(args, "relative_error"), None if box else (v or 0.1), box)
    record = {"layouts": len(names), "convention": CONVENTION, "bound": BOUND,
              **({"housing": str(box)} if box else {})}
    return Output(record, plain_rows(table), "layouts_table", row_keys=LAYOUTS_TABLE_KEYS)


def _setup_array(p):
    add_array(p)
    field_option(p, "lever_arm", shown="0.1 m, or the array file's")
    add_housing(p)
    field_option(p, "specific_force", default="1 g")
    field_option(p, "omega_max", default="5 rev/s")
    field_option(p, "angular_accel", default="0")
    p.add_argument("--bound", choices=("paper", "tight"), default="tight",
                   help="installation bound of the per-accelerometer coefficients")


def _setup_layouts(p):
    p.add_argument("--layouts", default=",".join(LAYOUTS),
                   help=f"built-in layouts to compare, comma-separated, among {', '.join(LAYOUTS)}")
    field_option(p, "lever_arm", shown="0.1 m")
    add_housing(p)
    field_option(p, "specific_force", default="1 g")
    field_option(p, "omega_max", default="5 rev/s")
    field_option(p, "angular_accel", default="0")
    field_option(p, "accel_error", default="0.1 mg")
    field_option(p, "omega_min", default="2 rev/s")
    field_option(p, "rate_error", default="1 deg/s")
    add_relative_error(p)


COMMANDS = (
    Command("array", "what an accelerometer array observes: rank, gains, per-accelerometer "
                     "coefficients", _setup_array, _array,
            'array --layout tetrahedron --lever-arm "80 mm" --specific-force "20 G"'),
    Command("layouts", "the built-in layouts compared like for like: one size or one housing, "
                       "one convention, the cost of the whole unit", _setup_layouts, _layouts,
            'layouts --housing "60 mm cube" --specific-force "20 G" --omega-max "50 rps"'),
)
