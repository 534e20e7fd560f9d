"""Commands of the paper's relations: ``example`` (every relation for one unit), ``region``
(5)–(6), ``budget`` (7) and ``installation`` (10). The worked example and the installation
bound are imported by the commands that use them: ``region`` starts without them."""

from __future__ import annotations

from ..errors import InputError
from ..io.fields import axis
from ..physics.accuracy import (
    accel_error_budget,
    omega_minmin,
    optimal_rate_error,
    region_lower_boundary,
)
from ..physics.checks import below
from ..physics.grades import PAPER_BOUND
from .options import (
    Command,
    add_bound,
    add_convention,
    add_relative_error,
    envelope,
    field_option,
    value,
)
from .output import Output


def _example(args):
    from ..derivation.worked_example import design_summary

    below(value(args, "rate_error"), "rate_error", value(args, "omega_min"), "omega_min")
    return Output(design_summary(
        lever_arm=value(args, "lever_arm"), omega_min=value(args, "omega_min"),
        rate_error=value(args, "rate_error"), envelope=envelope(args),
        convention=args.convention, relative_error=value(args, "relative_error"),
        bound=args.bound))


def _setup_example(p):
    from ..derivation.worked_example import WORKED_EXAMPLE

    motion = WORKED_EXAMPLE["envelope"]
    defaults = {"lever_arm": WORKED_EXAMPLE["lever_arm"],
                "omega_min": WORKED_EXAMPLE["omega_min"],
                "rate_error": WORKED_EXAMPLE["rate_error"],
                "specific_force": motion.specific_force, "omega_max": motion.omega_max,
                "angular_accel": motion.angular_accel}
    for name, default in defaults.items():
        field_option(p, name, default=str(default))
    add_convention(p)
    add_relative_error(p)
    add_bound(p, default=PAPER_BOUND)


def _region(args):
    v, accel = value(args, "lever_arm"), value(args, "accel_error")
    r = value(args, "relative_error")
    record = {
        "convention": args.convention, "relative_error": r, "lever_arm_m": v,
        "accel_error_m_s2": accel,
        "omega_minmin_rad_s": omega_minmin(accel, v, r, args.convention),
        "rate_error_opt_rad_s": optimal_rate_error(accel, v, r, args.convention),
    }
    if args.curve is None:
        return Output(record)
    try:
        rate_errors = axis(args.curve if args.curve.count(":") == 3 else args.curve + ":log",
                           "rate_error")
    except InputError as err:
        raise err.at("--curve") from None
    if rate_errors.size < 2:
        raise InputError("curve", "START:STOP:N", args.curve, "--curve")
    lower = region_lower_boundary(rate_errors, accel, v, r, args.convention)
    rows = [{"rate_error_rad_s": float(x), "omega_lower_rad_s": float(y)}
            for x, y in zip(rate_errors, lower)]
    return Output(record, rows)


def _setup_region(p):
    field_option(p, "lever_arm", required=True)
    field_option(p, "accel_error", required=True)
    add_convention(p)
    add_relative_error(p)
    p.add_argument("--curve", metavar="START:STOP:N",
                   help="also the boundary Ω'(Δω*) of (5) at N log-spaced rate tolerances")


def _budget(args):
    w, dw, v = (value(args, name) for name in ("omega_min", "rate_error", "lever_arm"))
    below(dw, "rate_error", w, "omega_min")  # a relative error below 1, as requirements asks
    return Output({
        "convention": args.convention, "omega_min_rad_s": w, "rate_error_rad_s": dw,
        "lever_arm_m": v, "accel_error_budget_m_s2": accel_error_budget(w, dw, v, args.convention),
    })


def _setup_budget(p):
    for name in ("omega_min", "rate_error", "lever_arm"):
        field_option(p, name, required=True)
    add_convention(p)


def _installation(args):
    from ..physics.installation import installation_coefficients

    motion, v = envelope(args), value(args, "lever_arm")
    coeffs = installation_coefficients(motion, v, args.bound)
    return Output({
        "bound": coeffs.bound, "specific_force_m_s2": motion.specific_force,
        "omega_max_rad_s": motion.omega_max, "angular_accel_rad_s2": motion.angular_accel,
        "lever_arm_m": v,
        "misalignment_coeff_m_s2_per_rad": coeffs.misalignment_coeff_m_s2_per_rad,
        "position_coeff_per_s2": coeffs.position_coeff_per_s2,
    })


def _setup_installation(p):
    field_option(p, "specific_force", required=True)
    field_option(p, "omega_max", required=True)
    field_option(p, "angular_accel", default="0")
    field_option(p, "lever_arm", required=True)
    add_bound(p, default=PAPER_BOUND)


COMMANDS = (
    Command("example", "every relation for one unit, on the paper's worked example by default",
            _setup_example, _example, 'example --lever-arm "0.2 m" --convention exact'),
    Command("region", "effective region (5)-(6): Ω_minmin and Δω** for a lever arm and "
                      "accelerometer error", _setup_region, _region,
            'region --lever-arm "0.1 m" --accel-error "0.1 mg" --curve "0.1 deg/s:100 deg/s:50"'),
    Command("budget", "required accelerometer accuracy (7) for ω*, Δω* and v",
            _setup_budget, _budget,
            'budget --omega-min "5 rev/s" --rate-error "0.5 deg/s" --lever-arm "10 mm"'),
    Command("installation", "coefficients of ε and η in the installation bound (10)",
            _setup_installation, _installation,
            'installation --specific-force "1 g" --omega-max "32 rad/s" --lever-arm "10 mm"'),
)
