"""The ``verify`` command: a design point allocated in each bound grade and proved by
simulation (exit status 5 when a worst-case budget is exceeded)."""

from __future__ import annotations

from ..errors import EXIT_OK, EXIT_VERIFY_FAILED, InputError
from ..physics.installation import BOUNDS
from ..simulation.imperfect_units import (DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES,
                                          DEFAULT_UNITS)
from .request_options import add_request, request
from .options import Command, add_executor, executor, refuse_unused
from .output import Output, plain_rows
from .progress import Progress

VERIFY_TABLE_KEYS = ["bound", "draws", "samples", "components", "max_rate_error_rad_s",
                     "p999_rate_error_rad_s", "fraction_above", "worst_to_prediction", "verdict"]


def _bounds(text: str) -> list[str]:
    bounds = [b.strip() for b in text.split(",")]
    if any(bound not in BOUNDS for bound in bounds):
        raise InputError("bounds", f"a comma-separated list of {', '.join(BOUNDS)}", text,
                         "--bounds")
    return bounds


def _verify(args):
    from ..simulation.verification import verify

    grid, tolerances, lever_arm = request(args, False)
    designs = grid.designs()
    if lever_arm is not None:
        raise InputError("lever_arm_range", "a fixed lever arm to verify (leave out "
                                            "--lever-arm-range)", where="--lever-arm-range")
    refuse_unused(args, ["method"], "in verify (it allocates in closed form)")
    bounds = _bounds(args.bounds)
    with executor(args) as runner:
        table = verify(designs, tolerances, bounds, args.units, args.states, args.adversarial,
                       args.seed, Progress(runner, "verify"))
    guaranteed = table[(table.draws == "all") & (designs.combination == "worst")]
    failed = bool(guaranteed.verdict.str.startswith("exceeded").any())
    summary = {"convention": designs.convention, "combination": designs.combination,
               "lever_arm_m": float(designs.lever_arm[0]),
               "omega_min_rad_s": float(designs.omega_min[0]),
               "rate_error_rad_s": float(designs.rate_error[0]), "seed": args.seed}
    return Output(summary, plain_rows(table), "rows", row_keys=VERIFY_TABLE_KEYS,
                  exit_status=EXIT_VERIFY_FAILED if failed else EXIT_OK,
                  message="verification: samples above Δω* (see verdict)" if failed else "")


def _setup_verify(p):
    add_request(p, axes=False, bound=False)  # --bounds names the grades
    p.add_argument("--bounds", default=",".join(BOUNDS),
                   help="bound grades to allocate and verify, comma-separated (default all)")
    p.add_argument("--units", type=int, default=DEFAULT_UNITS, help="random imperfect units")
    p.add_argument("--states", type=int, default=DEFAULT_STATES,
                   help="motion states per random unit")
    p.add_argument("--adversarial", type=int, default=DEFAULT_ADVERSARIAL,
                   help="adversarial samples (worst-case corners and directions)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help="random seed")
    add_executor(p)


COMMANDS = (
    Command("verify", "prove a requirement by simulation: imperfect units in motion, per "
                      "bound grade", _setup_verify, _verify),
)
