"""The ``array`` command: what an accelerometer array observes, its rate-error gains and
each accelerometer's force projections and installation coefficients."""

from __future__ import annotations

from ..io.array_files import load_array
from ..physics.array import AccelerometerArray
from ..physics.builtin_layouts import layout
from ..physics.observability import describe
from .options import Command, add_array, envelope, field_option, value
from .output import Output, plain

ARRAY_TABLE_KEYS = ["accelerometer", "x_m", "y_m", "z_m", "ex", "ey", "ez",
                    "force_parallel_m_s2", "force_orthogonal_m_s2",
                    "misalignment_coeff_m_s2_per_rad", "position_coeff_per_s2"]


def _array(args):
    v = value(args, "lever_arm") if args.lever_arm is not None else None
    if args.array:
        array = load_array(args.array)
        if v is not None:
            array = AccelerometerArray(array.layout().positions * v, array.axes)
    else:
        array = layout(args.layout or "six", v if v is not None else 0.1)
    summary, rows = describe(array, envelope(args), args.bound)
    return Output({key: plain(item) for key, item in summary.items()}, rows,
                  "accelerometers_table", row_keys=ARRAY_TABLE_KEYS)


def _setup_array(p):
    add_array(p)
    field_option(p, "lever_arm", shown="0.1 m, or the array file's")
    field_option(p, "specific_force", default="1 g")
    field_option(p, "omega_max", default="5 rev/s")
    field_option(p, "angular_accel", default="0")
    p.add_argument("--bound", choices=("paper", "tight"), default="tight",
                   help="installation bound of the per-accelerometer coefficients")


COMMANDS = (
    Command("array", "what an accelerometer array observes: rank, gains, per-accelerometer "
                     "coefficients", _setup_array, _array,
            'array --layout tetrahedron --lever-arm "80 mm" --specific-force "20 G"'),
)
