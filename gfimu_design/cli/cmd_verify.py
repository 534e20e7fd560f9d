"""The ``verify`` command: a design point allocated in each bound grade and proved by
simulation (exit status 5 when a worst-case budget is exceeded)."""

from __future__ import annotations

from ..errors import EXIT_OK, EXIT_VERIFY_FAILED, InputError
from ..physics.grades import PROVED_BOUNDS, SEPARATE_BOUNDS, VERIFIED_BOUNDS, verified_bounds
from ..simulation.defaults import DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES, DEFAULT_UNITS
from .options import Command, add_executor, executor, refuse_unused
from .output import Output, plain_rows
from .progress import Progress
from .request_options import add_request, purchase_terms, request

VERIFY_TABLE_KEYS = ["bound", "draws", "samples", "components", "max_rate_error_rad_s",
                     "p999_rate_error_rad_s", "fraction_above", "worst_to_prediction", "verdict"]


def _bounds(text: str) -> list[str]:
    bounds = [b.strip() for b in text.split(",")]
    if any(bound not in PROVED_BOUNDS for bound in bounds):
        raise InputError("bounds", f"a comma-separated list of {', '.join(PROVED_BOUNDS)} "
                                   "(the yield grade is certified by units of its own "
                                   "production model: requirements --bound yield)", text,
                         "--bounds")
    return bounds


def _witness_of(path: str) -> tuple[dict, dict]:
    """The JSON file at ``path`` (at most the input limit: io.toml_files.read_text) and the
    witness in it (the file itself, or its ``witness``), checked against the contract."""
    import json
    from pathlib import Path

    from ..io.toml_files import read_text
    from ..physics.witness import contract_problems

    try:
        data = json.loads(read_text(Path(path), "JSON"))  # an InputError names the file
    except InputError:
        raise
    except ValueError as err:
        raise InputError("witness", "a JSON file", f"{path}: {err}", "--witness") from None
    except RecursionError:
        raise InputError("witness", "JSON nested at most a few hundred levels deep", path,
                         "--witness") from None
    witness = data.get("witness", data) if isinstance(data, dict) else None
    problems = contract_problems(witness)
    if problems or not isinstance(data, dict) or not isinstance(witness, dict):
        raise InputError("witness", f"a witness object with {'; '.join(problems)}", path,
                         "--witness")
    return data, witness


def _box_of(data: dict, witness: dict, path: str) -> dict | None:
    """The sheet's box a witness is checked against: its own ``tolerances``, else the sheet
    of the requirements JSON that holds it; None where neither is recorded."""
    import math

    from ..physics.witness import WITNESS_TOLERANCE_KEYS

    box = witness.get("tolerances")
    if box is None and witness is not data and "noise_k_sigma_m_s2" in data:
        box = {key: data.get(key) for key in WITNESS_TOLERANCE_KEYS}
    if box is not None and not (isinstance(box, dict) and all(
            isinstance(box.get(key), (int, float)) and not isinstance(box.get(key), bool)
            and math.isfinite(box[key]) and box[key] >= 0 for key in WITNESS_TOLERANCE_KEYS)):
        raise InputError("witness", "tolerances of finite numbers >= 0 (" + ", ".join(
            WITNESS_TOLERANCE_KEYS) + ")", path, "--witness")
    return box


def _replay(path: str):
    """``verify --witness FILE``: a witness (or a requirements JSON holding one) replayed, and
    checked to be a legal unit of its sheet (:func:`_box_of`): exit 0 where it replays and
    is legal, else 5."""
    from ..physics.witness import illegal, replay

    data, witness = _witness_of(path)
    box = _box_of(data, witness, path)
    try:
        replayed = replay(witness)
        outside = illegal({**witness, "tolerances": box}) if box is not None else None
    except (TypeError, ValueError, IndexError) as err:
        raise InputError("witness", "numbers of the documented shapes", str(err)[:80],
                         "--witness") from None
    claimed = float(witness["rate_error_rad_s"])
    agrees = abs(replayed - claimed) <= 1e-9 * max(abs(claimed), 1e-300)
    problems = ([] if agrees else ["the witness does not replay"]) + (
        [f"the witness is not a legal unit of its sheet ({'; '.join(outside[:3])}"
         f"{'; …' if len(outside) > 3 else ''})"] if outside else [])
    return Output({"witness": path, "replayed_rate_error_rad_s": replayed,
                   "claimed_rate_error_rad_s": claimed, "agrees": agrees,
                   "legal": None if outside is None else not outside,
                   "illegal": "; ".join(outside) if outside else (
                       "" if outside is not None else "no tolerances recorded: not checked")},
                  exit_status=EXIT_OK if not problems else EXIT_VERIFY_FAILED,
                  message="verification: " + "; ".join(problems) if problems else "")


SAMPLING_DEFAULTS = {"units": DEFAULT_UNITS,
                     "states": DEFAULT_STATES, "adversarial": DEFAULT_ADVERSARIAL,
                     "seed": DEFAULT_SEED}
"""What a verification draws when the options leave it out (left None in the parser, so
that one given beside --witness is seen and refused)."""


def _verify(args):
    from ..simulation.verification import verify_point

    if args.witness is not None:
        given = [name for name, value in vars(args).items() if value not in (None, False)
                 and name not in ("command", "action", "format", "witness", "typed")]
        refuse_unused(args, given, "with --witness (the witness is replayed as it is)")
        return _replay(args.witness)
    for name, default in SAMPLING_DEFAULTS.items():
        if getattr(args, name) is None:
            setattr(args, name, default)
    grid, tolerances, lever_arm = request(args, False)
    purchase_terms(args)  # a config file's [purchase]: checked, though verify has no sheet
    designs = grid.designs()
    if lever_arm is not None:
        raise InputError("lever_arm_range", "a fixed lever arm to verify (leave out "
                                            "--lever-arm-range)", where="--lever-arm-range")
    refuse_unused(args, ["method"], "in verify (it allocates in closed form)")
    bounds = _bounds(args.bounds) if args.bounds is not None else list(
        verified_bounds(designs.combination))
    with executor(args) as runner:
        table = verify_point(designs, tolerances, bounds, args.units, args.states, args.adversarial,
                       args.seed, Progress(runner, "verify"))
    guaranteed = table[(table.draws == "all") & (designs.combination == "worst")]
    failed = bool(guaranteed.verdict.str.startswith("exceeded").any())
    summary = {"layout": grid.layout_name, "convention": designs.convention,
               "combination": designs.combination,
               "lever_arm_m": float(designs.lever_arm[0]),
               "omega_min_rad_s": float(designs.omega_min[0]),
               "rate_error_rad_s": float(designs.rate_error[0]), "seed": args.seed}
    return Output(summary, plain_rows(table), "rows", row_keys=VERIFY_TABLE_KEYS,
                  exit_status=EXIT_VERIFY_FAILED if failed else EXIT_OK,
                  message="verification: samples above Δω* (see verdict)" if failed else "")


def _setup_verify(p):
    add_request(p, axes=False, bound=False)  # --bounds names the grades
    p.add_argument("--bounds",
                   help="bound grades to allocate and verify, comma-separated, among "
                        f"{', '.join(PROVED_BOUNDS)} (default {','.join(VERIFIED_BOUNDS)}, the "
                        f"certified one first; {','.join(SEPARATE_BOUNDS)} with --combination "
                        "rss; joint adds its certified witness)")
    p.add_argument("--witness", metavar="FILE.json",
                   help="replay a witness (from requirements --format json) "
                        "and check its rate error")
    p.add_argument("--units", type=int, help=f"random imperfect units (default {DEFAULT_UNITS})")
    p.add_argument("--states", type=int,
                   help=f"motion states per random unit (default {DEFAULT_STATES})")
    p.add_argument("--adversarial", type=int, help="adversarial samples (worst-case corners and "
                                                   f"directions; default {DEFAULT_ADVERSARIAL})")
    p.add_argument("--seed", type=int, help=f"random seed (default {DEFAULT_SEED})")
    add_executor(p)


COMMANDS = (
    Command("verify", "prove a requirement by simulation: imperfect units in motion, per "
                      "bound grade", _setup_verify, _verify,
            'verify --layout nine --lever-arm "50 mm" --bounds paper,tight --units 100 --seed 1'),
)
