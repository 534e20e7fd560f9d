"""The ``plan`` command: the calibration a sheet's ε and η call for on a bench — poses, their
durations, the rotation, the recording time (:mod:`gfimu_design.derivation.calibration_plan`)
— and, with ``--out``, a calibration route file the buyer's path (``--routes``) cites."""

from __future__ import annotations

from ..errors import InputError
from .options import Command
from .output import Output

ROUTE_HEADER = "# gfimu-design calibration plan"


def _bench(args, unit, rate_hz: float) -> float:
    """The readings' per-sample noise σ_a: from ``--noise-density`` (one-sided, σ = N·√(f/2)),
    else the worst accelerometer's the unit's calibration measured."""
    import math

    from ..io.fields import quantity
    from ..io.units import NOISE_DENSITY
    from ..physics.checks import positive

    if args.noise_density is not None:
        density = quantity(args.noise_density, "noise_density", NOISE_DENSITY, positive)
    elif unit.calibration and "noise_density_m_s2_per_rthz" in unit.calibration:
        density = max(unit.calibration["noise_density_m_s2_per_rthz"])
    else:
        raise InputError("noise_density", "the accelerometers' noise density (the unit is not "
                                          "calibrated: give --noise-density)", None,
                         "--noise-density")
    return density * math.sqrt(rate_hz / 2.0)


def route_text(found: dict) -> str:
    """The plan as a calibration-route file (:mod:`gfimu_design.io.calibration_routes`)."""
    name = (f"planned: {found['poses']} poses × {found['pose_s']:.3g} s, rotation "
            f"{found['rotation_rad_s']:.3g} rad/s about x, y, z and the 4 diagonals × "
            f"{found['rotation_s_per_axis']:.3g} s")
    return "\n".join([
        ROUTE_HEADER + ": the ε and η it reaches at "
        f"{100 * found['confidence']:g} % confidence", "", "[[route]]", f'name = "{name}"',
        f'misalignment = {{ value = "{found["misalignment_reached_rad"]:.6g} rad", '
        'basis = "D", note = "Fisher information of the static poses" }',
        f'position = {{ value = "{found["position_reached_m"]:.6g} m", basis = "D", '
        'note = "Fisher information of the rotation" }',
        'limit = "the bench noise and the rate table\'s rate"',
        'source = "gfimu-design plan"', ""])


def _plan(args):
    from ..derivation.calibration_plan import plan
    from ..io.fields import quantity
    from ..io.output_paths import atomic_output, check_table_file
    from ..io.sheet_records import CALIBRATION_LINES, load_sheet
    from ..io.unit_files import load_unit
    from ..io.units import ANGULAR_RATE, RATIO
    from ..physics.checks import positive

    unit = load_unit(args.array)
    sheet = load_sheet(args.sheet, CALIBRATION_LINES)["lines"]
    rate_hz = _frequency(args.sample_rate)
    omega = quantity(args.rotation, "rotation", ANGULAR_RATE, positive)
    confidence = quantity(args.confidence, "confidence", RATIO)
    if not 0.5 < confidence < 1.0:
        raise InputError("confidence", "a fraction between 50 % and 100 %", args.confidence,
                         "--confidence")
    if args.out is not None:
        check_table_file(args.out, ROUTE_HEADER)
    sigma_a = _bench(args, unit, rate_hz)
    found = plan(unit.array, sigma_a, rate_hz, omega, sheet["misalignment_tol_rad"],
                 sheet["position_tol_m"], confidence)
    said = ""
    if args.out is not None:
        with atomic_output(check_table_file(args.out, ROUTE_HEADER), folder=False) as file:
            file.write_text(route_text(found), encoding="utf-8")
        said = f"the route is in {args.out}: give it to parts or choose with --routes"
    return Output({"rate_hz": rate_hz, "reading_noise_m_s2": sigma_a,  # what it assumed
                   **{k: v for k, v in found.items()
                      if k not in ("pose_directions", "rotation_axes")}},
                  message=said)


def _frequency(text: str) -> float:
    from ..io.fields import FREQUENCY, quantity
    from ..physics.checks import positive

    return quantity(text, "sample_rate", FREQUENCY, positive)


def _setup_plan(p):
    p.add_argument("--sheet", required=True, metavar="SHEET.json",
                   help="the sheet whose ε and η the calibration must reach (requirements "
                        "--format json) (required)")
    p.add_argument("--array", required=True, metavar="UNIT.toml",
                   help="the unit (a unit file; calibrated, its noise is the bench's) "
                        "(required)")
    p.add_argument("--noise-density", metavar="Q",
                   help="the accelerometers' noise density, e.g. '300 ug/rtHz' (default: the "
                        "calibrated unit's worst)")
    p.add_argument("--sample-rate", default="62.5 Hz", metavar="Q",
                   help="the recording's sample rate")
    p.add_argument("--rotation", default="10 rad/s", metavar="Q",
                   help="the rate table's rate, about each axis in turn")
    p.add_argument("--confidence", default="95 %", metavar="FRACTION",
                   help="the confidence at which ε and η are reached")
    p.add_argument("--out", metavar="ROUTES.toml",
                   help="also write the plan as a calibration-route file (for --routes)")


COMMANDS = (
    Command("plan", "the calibration a sheet's ε and η call for on a bench: poses, their "
                    "durations, the rotation and the recording time",
            _setup_plan, _plan, "plan --sheet sheet.json --array unit.toml --out plan.toml"),
)
