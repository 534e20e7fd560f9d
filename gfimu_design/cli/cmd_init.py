"""The ``init`` command: the envelope written once, to a config file every other command
reads with ``--config`` (:mod:`gfimu_design.io.design_input`), rather than retyped."""

from __future__ import annotations

import json

from ..errors import InputError
from ..io.fields import DEFAULT_DESIGN
from .options import Command, field_option
from .output import Output

ENVELOPE_LINES = (
    ("omega_min", "smallest rate ω* at which the accuracy must hold"),
    ("rate_error", "rate tolerance Δω*: the estimate within this of the true rate"),
    ("specific_force", "largest specific force |W0| of the motion (gravity included)"),
    ("omega_max", "largest rate ω of the motion"),
    ("angular_accel", "largest angular acceleration |ω̇| of the motion"),
    ("noise_bandwidth", "noise bandwidth B of the rate estimate"),
    ("noise_sigmas", "noise multiple k: the noise taken as k·σ"),
)
LEVER_ARM = "lever arm v (default 0.1 m; or a housing, on the command line or here)"
PURCHASE_LINES = (("range_headroom", "25 %", "headroom of the range above the largest F∥"),
                  ("temperature_range", "-40:85", "°C, over which the residuals must hold"))


def _checked(args) -> dict[str, str]:
    """Each envelope field as typed (or its default), and the lever arm where typed (a
    housing given later replaces it), checked as the commands will read them."""
    from ..io.fields import quantity

    typed = {}
    for name in (*(name for name, _ in ENVELOPE_LINES), "lever_arm"):
        raw = getattr(args, name)
        if raw is None and name == "lever_arm":
            continue
        text = str(DEFAULT_DESIGN[name]) if raw is None else raw
        quantity(text, name)  # an InputError names the field and what was expected
        typed[name] = text
    return typed


def config_text(typed: dict[str, str]) -> str:
    """The config file: every envelope and design line with what it means, the purchase
    terms at their defaults, each line a user may change."""
    def line(name: str, value: str, meaning: str) -> str:
        return f"{name + ' = ' + json.dumps(value, ensure_ascii=False):<34} # {meaning}"

    lines = ["# The envelope of your unit, written once by `gfimu-design init`: give it to",
             "# every command with --config (options typed after it override it).",
             "# Schema: gfimu_design/io/design_input.py.", "", "[design]"]
    lines += [line(name, typed[name], meaning) for name, meaning in ENVELOPE_LINES]
    lever_arm = line("lever_arm", typed.get("lever_arm", "0.1 m"), LEVER_ARM)
    lines += [lever_arm if "lever_arm" in typed else "# " + lever_arm,
              "# " + line("housing", "100 mm cube", "instead of lever_arm"),
              "# " + line("layout", "six", "six | cube | nine | tetrahedron"), "",
              "[purchase]"]
    lines += [line(name, value, meaning) for name, value, meaning in PURCHASE_LINES]
    return "\n".join(lines) + "\n"


def _init(args):
    import os
    from pathlib import Path

    from ..io.output_paths import atomic_output

    typed = _checked(args)
    target = Path(args.file)
    if target.suffix != ".toml":
        raise InputError("file", "a path ending in .toml (a config file)", args.file,
                         "FILE.toml")
    if os.path.lexists(target):
        raise InputError("file", "a new file (init never replaces one: yours, edited or "
                                 "not, stays as it is)", args.file, "FILE.toml")
    with atomic_output(target, folder=False) as temporary:
        temporary.write_text(config_text(typed), encoding="utf-8")
    return Output({"config_written": str(target)},
                  message=f"the envelope is in {target}: give it to any command with "
                          f"--config {target}")


def _setup_init(p):
    p.add_argument("file", metavar="FILE.toml", help="the config file to write (a new one)")
    for name, _ in ENVELOPE_LINES:
        field_option(p, name, shown=str(DEFAULT_DESIGN[name]))
    field_option(p, "lever_arm", shown="none written: 0.1 m where no housing is given")


COMMANDS = (
    Command("init", "write the envelope once (rates, tolerance, forces, bandwidth, lever "
                    "arm) to a config file every command reads with --config",
            _setup_init, _init,
            "init unit.toml --omega-min '2 rev/s' --rate-error '10 deg/s' "
            "--specific-force '2 g'"),
)
