"""A requirement sheet as ``requirements --format json`` wrote it, read back by the
commands that take a built unit to it (``accept``, ``plan``): its lines (key -> SI limit)
and the envelope it holds over, checked."""

from __future__ import annotations

import math

from ..derivation.tolerances import TOLERANCE_KEYS
from ..errors import InputError

ENVELOPE_KEYS = {"omega_min_rad_s": "omega_min", "rate_error_rad_s": "rate_error",
                 "specific_force_m_s2": "specific_force", "omega_max_rad_s": "omega_max",
                 "angular_accel_rad_s2": "angular_accel", "noise_bandwidth_hz":
                 "noise_bandwidth", "noise_sigmas": "noise_sigmas"}
"""The sheet's envelope (its JSON keys) as the design fields the unit is certified over."""
TOLERANCE_LINES = tuple(TOLERANCE_KEYS.values())
"""The lines a sheet a built unit is accepted against must carry: the tolerances it is judged
and certified against."""
CALIBRATION_LINES = ("misalignment_tol_rad", "position_tol_m")
"""The lines a calibration is planned for (what calibration reaches, ε and η)."""


def _number(value) -> bool:
    """Whether ``value`` is a finite JSON number (not ``true``, which Python takes for 1)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def load_sheet(path: str, needed: tuple[str, ...] = TOLERANCE_LINES) -> dict:
    """The sheet record (``requirements --format json``), with its lines (at least those
    ``needed``) and envelope."""
    import json
    from pathlib import Path

    from .fields import quantity
    from .toml_files import read_text

    try:
        record = json.loads(read_text(Path(path), "sheet"))  # an InputError names the file
    except InputError:
        raise
    except ValueError as err:
        raise InputError("sheet", "the JSON requirements --format json writes", path,
                         note=str(err)[:120]) from None
    if not (isinstance(record, dict) and isinstance(record.get("sheet"), list)
            and all(_number(record.get(key)) for key in ENVELOPE_KEYS)):
        raise InputError("sheet", "a requirement record with its sheet and envelope ("
                                  + ", ".join(ENVELOPE_KEYS) + ")", path)
    for key, field in ENVELOPE_KEYS.items():  # as a user typing it would be checked
        try:
            quantity(record[key], field)
        except InputError as err:
            raise err.at(f"{path}: {key}") from None
    if not all(isinstance(line, dict) and isinstance(line.get("key"), str)
               and _number(line.get("value_si")) and line["value_si"] >= 0
               for line in record["sheet"]):
        raise InputError("sheet", "a sheet whose lines each have a key and a value_si (a "
                                  "finite number >= 0)", path)
    lines = {line["key"]: line["value_si"] for line in record["sheet"]}
    if len(lines) < len(record["sheet"]):
        raise InputError("sheet", "a sheet with each line once", path)
    missing = [key for key in needed if key not in lines]
    if missing:
        raise InputError("sheet", f"a sheet with its lines {', '.join(needed)}", path,
                         note=f"{missing[0]} missing")
    return {"lines": lines, "envelope": {field: record[key]
                                         for key, field in ENVELOPE_KEYS.items()}}
