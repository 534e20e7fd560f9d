"""A requirement sheet as ``requirements --format json`` wrote it, read back by the
commands that take a built unit to it (``accept``, ``plan``): its lines (key -> SI limit)
and the envelope it holds over, checked."""

from __future__ import annotations

from ..errors import InputError

ENVELOPE_KEYS = {"omega_min_rad_s": "omega_min", "rate_error_rad_s": "rate_error",
                 "specific_force_m_s2": "specific_force", "omega_max_rad_s": "omega_max",
                 "angular_accel_rad_s2": "angular_accel", "noise_bandwidth_hz":
                 "noise_bandwidth", "noise_sigmas": "noise_sigmas"}
"""The sheet's envelope (its JSON keys) as the design fields the unit is certified over."""
CALIBRATION_LINES = ("misalignment_tol_rad", "position_tol_m")
"""The lines every sheet a built unit is taken to must carry (what calibration reaches)."""


def load_sheet(path: str) -> dict:
    """The sheet record (``requirements --format json``), with its lines and envelope."""
    import json
    from pathlib import Path

    from .toml_files import read_text

    try:
        record = json.loads(read_text(Path(path), "sheet"))
    except ValueError as err:
        raise InputError("sheet", "the JSON requirements --format json writes", path,
                         note=str(err)[:120]) from None
    if not (isinstance(record, dict) and isinstance(record.get("sheet"), list)
            and all(isinstance(record.get(key), (int, float)) for key in ENVELOPE_KEYS)):
        raise InputError("sheet", "a requirement record with its sheet and envelope ("
                                  + ", ".join(ENVELOPE_KEYS) + ")", path)
    lines = {line.get("key"): line.get("value_si") for line in record["sheet"]
             if isinstance(line, dict)}
    if not all(isinstance(v, (int, float)) for v in lines.values()):
        raise InputError("sheet", "a sheet whose lines have numbers (value_si)", path)
    missing = [key for key in CALIBRATION_LINES if key not in lines]
    if missing:
        raise InputError("sheet", f"a sheet with its {' and '.join(CALIBRATION_LINES)} lines",
                         path, note=f"{missing[0]} missing")
    return {"lines": lines, "envelope": {field: record[key]
                                         for key, field in ENVELOPE_KEYS.items()}}
