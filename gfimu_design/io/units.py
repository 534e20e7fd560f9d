"""Quantities with units at the edges: parsing what people type, formatting what they read.

Inside the package every value is an SI float (metre, second, radian). This module turns
strings such as ``"10 mm"``, ``"5 rev/s"``, ``"0.1 mg"`` or ``"50 ug/rtHz"`` into SI floats,
checking that the quantity has the dimension the field needs, and formats SI floats in
datasheet units (°/s, mg or µg, arcsec, µm, ppm) for tables people read.

Domain conventions that a general unit library gets wrong for this tool, and why this module
is small and local instead:

- ``g`` (or ``G``), ``mg``, ``ug``/``µg`` are standard gravity and its milli/micro parts
  (accelerations), never grams: accelerometer datasheets use them so. ``rpm``, ``rps`` and
  ``dps`` are revolutions per minute and per second and degrees per second; ``in`` is the
  inch.
- The angle is kept as a dimension of its own, so an angle is refused where a length or a
  rate is wanted, and ``Hz`` (cycles per second) is refused as an angular rate instead of
  being silently taken as 1 rad/s; write ``rev/s`` for turns per second.
- A bare number is SI.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import InputError
from ..physics.constants import ARCSEC_TO_RAD, DEG_TO_RAD, REV_TO_RAD, STANDARD_GRAVITY_M_S2

# Dimension exponents: (length, time, angle).
_UNITS: dict[str, tuple[float, tuple[float, float, float]]] = {}


def _define(names: str, factor: float, dim: tuple[float, float, float]) -> None:
    for name in names.split():
        _UNITS[name] = (factor, dim)


_define("m", 1.0, (1, 0, 0))
_define("in inch", 0.0254, (1, 0, 0))
_define("km", 1e3, (1, 0, 0))
_define("cm", 1e-2, (1, 0, 0))
_define("mm", 1e-3, (1, 0, 0))
_define("um µm μm", 1e-6, (1, 0, 0))
_define("nm", 1e-9, (1, 0, 0))
_define("s", 1.0, (0, 1, 0))
_define("ms", 1e-3, (0, 1, 0))
_define("min", 60.0, (0, 1, 0))
_define("h", 3600.0, (0, 1, 0))
_define("Hz", 1.0, (0, -1, 0))
_define("kHz", 1e3, (0, -1, 0))
_define("rad", 1.0, (0, 0, 1))
_define("mrad", 1e-3, (0, 0, 1))
_define("urad µrad μrad", 1e-6, (0, 0, 1))
_define("deg °", DEG_TO_RAD, (0, 0, 1))
_define("arcmin", DEG_TO_RAD / 60.0, (0, 0, 1))
_define("arcsec", ARCSEC_TO_RAD, (0, 0, 1))
_define("rev turn", REV_TO_RAD, (0, 0, 1))
_define("rpm", REV_TO_RAD / 60.0, (0, -1, 1))
_define("rps", REV_TO_RAD, (0, -1, 1))
_define("dps", DEG_TO_RAD, (0, -1, 1))
_define("g G", STANDARD_GRAVITY_M_S2, (1, -2, 0))
_define("mg", 1e-3 * STANDARD_GRAVITY_M_S2, (1, -2, 0))
_define("ug µg μg", 1e-6 * STANDARD_GRAVITY_M_S2, (1, -2, 0))
_define("ppm", 1e-6, (0, 0, 0))
_define("ppb", 1e-9, (0, 0, 0))
_define("%", 1e-2, (0, 0, 0))


@dataclass(frozen=True)
class Kind:
    """What a field measures: its dimension, SI unit name and examples for messages."""

    name: str
    dim: tuple[float, float, float]
    si_unit: str
    examples: str


LENGTH = Kind("a length", (1, 0, 0), "m", "'0.1 m', '10 mm' or '50 um'")
ANGLE = Kind("an angle", (0, 0, 1), "rad", "'20 arcsec', '0.1 mrad' or '0.01 deg'")
ANGULAR_RATE = Kind("an angular rate", (0, -1, 1), "rad/s", "'32 rad/s', '5 rev/s' or '0.5 deg/s'")
ANGULAR_ACCELERATION = Kind(
    "an angular acceleration", (0, -2, 1), "rad/s^2", "'10 rad/s^2' or '100 deg/s^2'"
)
ACCELERATION = Kind("an acceleration", (1, -2, 0), "m/s^2", "'1e-3 m/s^2', '0.1 mg' or '98 ug'")
RATIO = Kind("a ratio", (0, 0, 0), "1", "'0.001', '1000 ppm' or '0.1 %'")
NOISE_DENSITY = Kind(
    "a noise density", (1, -1.5, 0), "m/s^2/rtHz", "'50 ug/rtHz' or '5e-4 m/s^2/rtHz'"
)

_NUMBER = re.compile(
    r"\s*([+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|inf|infinity|nan))\s*",
    re.IGNORECASE | re.ASCII,  # 0-9 only: a Unicode digit is not a number here
)
_TOKEN = re.compile(
    r"\s*(?:(?P<op>[*/·])|(?P<name>[A-Za-zµμ°%]+)"
    r"(?:\s*(?:\^|\*\*)\s*(?P<exp>[+-]?\d+(?:\.\d+)?))?)"
)
_ROOTS = ((re.compile(r"sqrt\(\s*([A-Za-z]+)\s*\)"), r"\1^0.5"),
          (re.compile(r"√\s*([A-Za-z]+)"), r"\1^0.5"),
          (re.compile(r"\brt([A-Za-z]+)"), r"\1^0.5"))


def _unit(text: str) -> tuple[float, tuple[float, float, float]]:
    """Factor to SI and dimension of a unit expression such as ``m/s^2`` or ``ug/rtHz``."""
    for pattern, repl in _ROOTS:
        text = pattern.sub(repl, text)
    factor, dim, pos, divide, operator = 1.0, [0.0, 0.0, 0.0], 0, False, True
    while pos < len(text.rstrip()):
        match = _TOKEN.match(text, pos)
        if match is None or match.end() == pos:
            raise KeyError(text[pos:].strip())
        pos = match.end()
        if match["op"]:
            if operator:
                raise KeyError(text.strip())
            divide, operator = match["op"] == "/", True
            continue
        operator = False
        if match["name"] not in _UNITS:
            raise KeyError(match["name"])
        unit_factor, unit_dim = _UNITS[match["name"]]
        power = float(match["exp"] or 1.0) * (-1.0 if divide else 1.0)
        factor *= unit_factor**power
        dim = [d + u * power for d, u in zip(dim, unit_dim)]
        divide = False
    if operator:
        raise KeyError(text.strip())
    return factor, (dim[0], dim[1], dim[2])


def parse_quantity(text: str | float | int, kind: Kind, field: str) -> float:
    """The SI value of ``text`` (e.g. ``"10 mm"`` -> 0.01), checked to be of ``kind``.

    A bare number (or a number given as float) is taken as SI.

    Raises
    ------
    InputError
        ``text`` is not a number followed by a known unit of the right dimension.
    """
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return float(text)
    expected = f"{kind.name} such as {kind.examples}"
    if not isinstance(text, str):
        raise InputError(field, expected, text)
    match = _NUMBER.match(text)
    if match is None:
        raise InputError(field, expected, text)
    number = float(match.group(1))
    rest = text[match.end():].strip()
    if not rest:
        return number
    try:
        factor, dim = _unit(rest)
    except KeyError as unknown:
        raise InputError(field, f"{expected} (unknown unit {unknown.args[0]!r})", text) from None
    if dim != kind.dim:
        raise InputError(field, f"{expected} ({rest!r} is not a unit of {kind.name})", text)
    return number * factor


# Formatting for people: (unit label, SI value of one unit), tried from the largest down.
_DATASHEET: dict[str, tuple[tuple[str, float], ...]] = {
    LENGTH.si_unit: (("mm", 1e-3), ("µm", 1e-6), ("nm", 1e-9)),
    ANGLE.si_unit: (("deg", DEG_TO_RAD), ("arcsec", ARCSEC_TO_RAD)),
    ANGULAR_RATE.si_unit: (("°/s", DEG_TO_RAD),),
    ANGULAR_ACCELERATION.si_unit: (("°/s²", DEG_TO_RAD),),
    ACCELERATION.si_unit: (("g", STANDARD_GRAVITY_M_S2), ("mg", 1e-3 * STANDARD_GRAVITY_M_S2),
                           ("µg", 1e-6 * STANDARD_GRAVITY_M_S2)),
    RATIO.si_unit: (("%", 1e-2), ("ppm", 1e-6)),
    NOISE_DENSITY.si_unit: (("µg/√Hz", 1e-6 * STANDARD_GRAVITY_M_S2),),
}


def typed_unit(text, kind: Kind, field: str) -> tuple[str, float] | None:
    """The unit a user typed in ``text`` (``"5 rev/s"`` -> ``("rev/s", 2π)``: its text and
    the SI value of one), None for a bare number (SI); InputError as :func:`parse_quantity`."""
    if not isinstance(text, str):
        return None
    match = _NUMBER.match(text)
    rest = text[match.end():].strip() if match else ""
    if not rest:
        return None
    return rest, parse_quantity(f"1 {rest}", kind, field)


def datasheet_unit(value: float, kind: Kind) -> tuple[str, float]:
    """The datasheet unit (label, SI value of one unit) that suits ``value`` (SI): the largest
    not above it, e.g. µg for 3.66e-4 m/s²; the SI unit itself where the kind has none."""
    choices = _DATASHEET.get(kind.si_unit)
    if not choices:
        return kind.si_unit, 1.0
    if value == 0.0 or not math.isfinite(value):
        return choices[0]
    return next(((label, unit) for label, unit in choices if abs(value) >= unit), choices[-1])


def datasheet(value: float, kind: Kind | None, digits: int = 4) -> str:
    """``value`` (SI) in the datasheet unit that suits its size, e.g. ``3.66e-4`` -> ``37.3 µg``;
    empty for a quantity without a kind (a count, a status) or one not finite."""
    if kind is None or kind.si_unit not in _DATASHEET or not math.isfinite(value):
        return ""
    label, unit = datasheet_unit(value, kind)
    return f"0 {label}" if value == 0.0 else f"{significant(value / unit, digits)} {label}"


def significant(value: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits as a datasheet prints it: not in exponent
    form from 10^digits up to 10^PLAIN_DIGITS (``3680``, not ``3.68e+03``); past that, a
    row of digits would be unreadable, and the exponent stays."""
    text = f"{value:.{digits}g}"
    return f"{float(text):.0f}" if "e+" in text and abs(value) < 10.0 ** PLAIN_DIGITS else text


PLAIN_DIGITS = 9

