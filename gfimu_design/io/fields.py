"""The quantities people type, by field name: kind, check and help; quantities, sweep axes
and choices read from text into SI floats.

Every field has one flat name used alike by the Python API, the CLI (``lever_arm`` is
``--lever-arm``) and TOML files (``lever_arm`` in ``[design]``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..derivation.choices import COMBINATIONS, DEFAULT_COMBINATION, DEFAULT_FRACTION
from ..errors import InputError
from ..physics.accuracy import CONVENTIONS, DEFAULT_CONVENTION
from ..physics.checks import at_most, non_negative, positive
from ..physics.grades import BOUNDS, DEFAULT_BOUND
from ..physics.housing import SHAPES, Housing
from ..physics.sensor import DEFAULT_NOISE_BANDWIDTH_HZ, DEFAULT_NOISE_SIGMAS
from .units import (
    ACCELERATION,
    ANGULAR_ACCELERATION,
    ANGULAR_RATE,
    LENGTH,
    RATIO,
    Kind,
    parse_quantity,
)

FREQUENCY = Kind("a frequency", (0, -1, 0), "Hz", "'100 Hz' or '1 kHz'")


@dataclass(frozen=True)
class Field:
    """A quantity people type: its kind, the check of its SI value, a help text, and the
    largest SI value taken (``most``): far past any unit this tool designs, and below where
    the relations' powers (ω⁴, ω²·v) would overflow a double."""

    kind: Kind
    check: object
    help: str
    most: float = 1e6


FIELDS: dict[str, Field] = {
    "lever_arm": Field(LENGTH, positive, "lever arm v: distance of each accelerometer from O",
                       1e3),
    "accel_error": Field(ACCELERATION, positive, "total accelerometer error ΔA^max", 1e8),
    "relative_error": Field(RATIO, positive, "relative-error limit r of (5)", 1e3),
    "omega_min": Field(ANGULAR_RATE, positive,
                       "smallest rate ω* at which the accuracy must hold"),
    "rate_error": Field(ANGULAR_RATE, positive, "rate tolerance Δω* (Δω*^max)"),
    "specific_force": Field(ACCELERATION, non_negative,
                            "largest specific force |W0| of the motion", 1e8),
    "omega_max": Field(ANGULAR_RATE, positive, "largest rate ω of the motion"),
    "angular_accel": Field(ANGULAR_ACCELERATION, non_negative,
                           "largest angular acceleration |ω̇| of the motion", 1e10),
    "noise_bandwidth": Field(FREQUENCY, positive, "noise bandwidth B of the rate estimate",
                             1e9),
    "noise_sigmas": Field(RATIO, positive, "noise multiple k (k·σ)", 1e3),
    "range_headroom": Field(RATIO, non_negative, "headroom of the measurement range above "
                                                 "the largest F∥", 1e3),
    "yield_fraction": Field(RATIO, positive, "with --bound yield: the fraction P of "
                                             "production units that must meet Δω* at every "
                                             "state"),
}

CHOICES = {"convention": tuple(CONVENTIONS), "bound": BOUNDS, "combination": tuple(COMBINATIONS)}

DESIGN_AXES = ("lever_arm", "omega_min", "rate_error", "specific_force", "omega_max",
               "angular_accel")
"""The fields of a design point that a sweep may vary."""
DEFAULT_DESIGN = {
    "lever_arm": "0.1 m", "omega_min": "2 rev/s", "rate_error": "1 deg/s",
    "specific_force": "1 g", "omega_max": "5 rev/s", "angular_accel": "0 rad/s^2",
    "convention": DEFAULT_CONVENTION, "bound": DEFAULT_BOUND,
    "combination": DEFAULT_COMBINATION, "noise_bandwidth": f"{DEFAULT_NOISE_BANDWIDTH_HZ} Hz",
    "noise_sigmas": DEFAULT_NOISE_SIGMAS, "yield_fraction": DEFAULT_FRACTION,
    "yield_model": "normal",
}
"""Built-in design point: a body spinning at 2 to 5 rev/s under 1 g, whose rate must be known
within 1 °/s, with accelerometers 0.1 m from its centre (:mod:`.design_input` reads a request
over it)."""

_AXIS_SPACINGS = ("lin", "log")
MAX_AXIS_POINTS = 10**7  # points of one sweep axis; a grid is bounded apart (design_input)



def quantity(raw, field: str, kind: Kind | None = None, check=None) -> float:
    """The SI value of ``raw`` for ``field`` (a name of FIELDS, or ``kind`` and ``check``)."""
    most = None
    if kind is None:
        kind, check, most = FIELDS[field].kind, FIELDS[field].check, FIELDS[field].most
    try:
        value = parse_quantity(raw, kind, field)
        value = check(value, field) if check else value
        return value if most is None else at_most(value, field, most, f"{most:g} {kind.si_unit}")
    except InputError as err:
        raise InputError(field, err.expected, raw) from None


def axis(raw, field: str) -> np.ndarray:
    """A quantity or an axis ``START:STOP:N[:lin|log]`` (e.g. ``"5 mm:200 mm:40:log"``)."""
    if not (isinstance(raw, str) and ":" in raw):
        return np.array([quantity(raw, field)])
    parts = [part.strip() for part in raw.split(":")]
    kind = FIELDS[field].kind
    expected = (f"START:STOP:N[:lin|log] with START < STOP, each {kind.name}, and a whole "
                f"N from 2 to {MAX_AXIS_POINTS:,} (digits 0-9)")
    spacing = parts.pop() if len(parts) == 4 else "lin"
    count = parts[2] if len(parts) == 3 else ""
    if len(parts) != 3 or spacing not in _AXIS_SPACINGS or not (count.isascii()
                                                                and count.isdigit()) \
            or not 2 <= int(count) <= MAX_AXIS_POINTS:
        raise InputError(field, expected, raw)
    start, stop = (quantity(part, field) for part in parts[:2])
    if not start < stop:
        raise InputError(field, expected, raw)
    spaced = np.geomspace if spacing == "log" else np.linspace
    return spaced(start, stop, int(parts[2]))


def housing(raw, field: str = "housing") -> Housing:
    """A :class:`~gfimu_design.physics.housing.Housing` from ``"60 mm cube"`` (its edge),
    ``"30 mm sphere"`` (its radius) or ``"60 x 40 x 30 mm box"`` (its edges along x, y, z, a
    bare number taking the last one's unit); the shape may come first."""
    expected = ("a length and a shape: '60 mm cube' (the edge), '30 mm sphere' (the "
                "radius) or '60 x 40 x 30 mm box' (the edges along x, y, z)")
    words = str(raw).split()
    if len(words) >= 2 and words[-1].lower() in SHAPES:
        shape, size = words[-1].lower(), words[:-1]
    elif len(words) >= 2 and words[0].lower() in SHAPES:
        shape, size = words[0].lower(), words[1:]
    else:
        raise InputError(field, expected, raw)
    try:
        if shape == "box":
            return Housing.box(_edges(" ".join(size), field))
        return Housing(shape, quantity(" ".join(size), field, LENGTH, positive))
    except InputError:
        raise InputError(field, expected, raw) from None


def _edges(text: str, field: str) -> list[float]:
    """Three lengths of ``"60 x 40 x 30 mm"`` or ``"60 mm × 40 mm × 30 mm"`` (m)."""
    parts = [part.strip() for part in re.split(r"[x×]", text)]
    if len(parts) != 3:
        raise InputError(field, "three edges", text)
    unit = re.sub(r"^[-+0-9.eE\s]*", "", parts[-1])
    return [quantity(part if re.search(r"[^-+0-9.eE\s]", part) else f"{part} {unit}", field,
                     LENGTH, positive) for part in parts]


TEMPERATURE_UNITS = ("degC", "°C", "C")


def temperature_range(raw, field: str = "temperature_range") -> tuple[float, float]:
    """``"LOW:HIGH"`` in °C (each a number, with or without ``degC``/``°C``), e.g.
    ``"-40 degC:85 degC"``; LOW ≤ HIGH, both above absolute zero."""
    expected = "LOW:HIGH in °C, e.g. '-40:85' or '-40 degC:85 degC', with LOW <= HIGH"
    parts = str(raw).split(":")
    if len(parts) != 2:
        raise InputError(field, expected, raw)
    values = []
    for part in parts:
        text = part.strip()
        for unit in TEMPERATURE_UNITS:
            text = text.removesuffix(unit).strip() if text.endswith(unit) else text
        try:
            values.append(float(text.replace("−", "-")))
        except ValueError:
            raise InputError(field, expected, raw) from None
    low, high = values
    if not (np.isfinite(low) and np.isfinite(high) and -273.15 < low <= high):
        raise InputError(field, expected, raw)
    return low, high


def choice(raw, field: str) -> str:
    """``raw`` checked to be one of the choices of ``field``."""
    if raw not in CHOICES[field]:
        raise InputError(field, f"one of {', '.join(CHOICES[field])}", raw)
    return raw
