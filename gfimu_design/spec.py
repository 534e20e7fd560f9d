"""What a user asks for, as typed: fields with units, sweep axes and TOML files, resolved to
the typed inputs of the Python API (SI floats and arrays).

Every field has one flat name used alike by the Python API, the CLI (``lever_arm`` is
``--lever-arm``) and TOML files (``lever_arm`` in ``[design]``). A TOML file for
``gfimu-design requirements --config`` (and the design part of a study file)::

    [design]                       # every key optional; defaults: DEFAULT_DESIGN
    lever_arm = "0.1 m"            # or an axis "5 mm:200 mm:40:log" (sweeps)
    omega_min = "2 rev/s"
    rate_error = "1 deg/s"
    specific_force = "1 g"
    omega_max = "5 rev/s"
    angular_accel = "0 rad/s^2"
    convention = "paper"           # paper | exact
    bound = "paper"                # paper | tight | search
    combination = "worst"          # worst | rss
    layout = "six"                 # six | cube | nine | tetrahedron (gfimu_design.layouts),
    # array = "unit.toml"          # or an array file (TOML or CSV); not both
    noise_bandwidth = "100 Hz"
    noise_sigmas = 3

    [tolerances.position]          # any of bias, scale_factor, cross_axis, noise_density,
    lower = "1 um"                 # misalignment, position; keys lower, upper, reference,
    upper = "1 mm"                 # weight, exponent, fixed
    fixed = "5 um"

    [lever_arm_range]              # optional: the lever arm becomes a design variable
    lower = "5 mm"
    upper = "200 mm"
    weight = 1.0                   # size cost weight·(v/reference)^exponent
    exponent = 1.0
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .accuracy import CONVENTIONS, DEFAULT_CONVENTION
from .designs import COMBINATIONS, DEFAULT_COMBINATION, Designs, is_six_unit
from .errors import InputError
from .installation import BOUNDS, DEFAULT_BOUND
from .sensor import DEFAULT_NOISE_BANDWIDTH_HZ, DEFAULT_NOISE_SIGMAS, NoiseModel
from .tolerances import DEFAULT_TOLERANCES, TOLERANCES, LeverArmDesign, Tolerance, resolve
from .units import (ACCELERATION, ANGLE, ANGULAR_ACCELERATION, ANGULAR_RATE, LENGTH,
                    NOISE_DENSITY, RATIO, Kind, parse_quantity)
from .validation import non_negative, positive

FREQUENCY = Kind("a frequency", (0, -1, 0), "Hz", "'100 Hz' or '1 kHz'")


@dataclass(frozen=True)
class Field:
    """A quantity people type: its kind, the check of its SI value, and a help text."""

    kind: Kind
    check: object
    help: str


FIELDS: dict[str, Field] = {
    "lever_arm": Field(LENGTH, positive, "lever arm v: distance of each accelerometer from O"),
    "accel_error": Field(ACCELERATION, positive, "total accelerometer error ΔA^max"),
    "relative_error": Field(RATIO, positive, "relative-error limit r of (5), default 0.5"),
    "omega_min": Field(ANGULAR_RATE, positive,
                       "smallest rate ω* at which the accuracy must hold"),
    "rate_error": Field(ANGULAR_RATE, positive, "rate tolerance Δω* (Δω*^max)"),
    "specific_force": Field(ACCELERATION, non_negative,
                            "largest specific force |W0| of the motion"),
    "omega_max": Field(ANGULAR_RATE, positive, "largest rate ω of the motion"),
    "angular_accel": Field(ANGULAR_ACCELERATION, non_negative,
                           "largest angular acceleration |ω̇| of the motion"),
    "noise_bandwidth": Field(FREQUENCY, positive, "noise bandwidth B of the rate estimate"),
    "noise_sigmas": Field(RATIO, positive, "noise multiple k (k·σ)"),
}

DESIGN_AXES = ("lever_arm", "omega_min", "rate_error", "specific_force", "omega_max",
               "angular_accel")
CHOICES = {"convention": tuple(CONVENTIONS), "bound": BOUNDS, "combination": tuple(COMBINATIONS)}

DEFAULT_DESIGN = {
    "lever_arm": "0.1 m", "omega_min": "2 rev/s", "rate_error": "1 deg/s",
    "specific_force": "1 g", "omega_max": "5 rev/s", "angular_accel": "0 rad/s^2",
    "convention": DEFAULT_CONVENTION, "bound": DEFAULT_BOUND,
    "combination": DEFAULT_COMBINATION, "noise_bandwidth": f"{DEFAULT_NOISE_BANDWIDTH_HZ} Hz",
    "noise_sigmas": DEFAULT_NOISE_SIGMAS,
}
DESIGN_KEYS = (*DEFAULT_DESIGN, "layout", "array")
"""Built-in design point: a body spinning at 2 to 5 rev/s under 1 g, whose rate must be known
within 1 °/s, with accelerometers 0.1 m from its centre."""

TOLERANCE_KINDS = {"bias": ACCELERATION, "scale_factor": RATIO, "cross_axis": RATIO,
                   "noise_density": NOISE_DENSITY, "misalignment": ANGLE, "position": LENGTH}
TOLERANCE_FIELDS = ("lower", "upper", "reference", "weight", "exponent", "fixed")
LEVER_ARM_RANGE_FIELDS = ("lower", "upper", "weight", "exponent", "reference")

_AXIS_SPACINGS = ("lin", "log")


def quantity(raw, field: str, kind: Kind | None = None, check=None) -> float:
    """The SI value of ``raw`` for ``field`` (a name of FIELDS, or ``kind`` and ``check``)."""
    if kind is None:
        kind, check = FIELDS[field].kind, FIELDS[field].check
    try:
        value = parse_quantity(raw, kind, field)
        return check(value, field) if check else value
    except InputError as err:
        raise InputError(field, err.expected, raw) from None


def axis(raw, field: str) -> np.ndarray:
    """A quantity or an axis ``START:STOP:N[:lin|log]`` (e.g. ``"5 mm:200 mm:40:log"``)."""
    if not (isinstance(raw, str) and ":" in raw):
        return np.array([quantity(raw, field)])
    parts = [part.strip() for part in raw.split(":")]
    kind = FIELDS[field].kind
    expected = (f"START:STOP:N[:lin|log] with START < STOP, each {kind.name}, and a whole "
                f"N >= 2")
    spacing = parts.pop() if len(parts) == 4 else "lin"
    if len(parts) != 3 or spacing not in _AXIS_SPACINGS or not parts[2].isdigit() \
            or int(parts[2]) < 2:
        raise InputError(field, expected, raw)
    start, stop = (quantity(part, field) for part in parts[:2])
    if not start < stop:
        raise InputError(field, expected, raw)
    spaced = np.geomspace if spacing == "log" else np.linspace
    return spaced(start, stop, int(parts[2]))


def choice(raw, field: str) -> str:
    """``raw`` checked to be one of the choices of ``field``."""
    if raw not in CHOICES[field]:
        raise InputError(field, f"one of {', '.join(CHOICES[field])}", raw)
    return raw


def tolerance_overrides(entries: dict[str, dict]) -> dict[str, Tolerance]:
    """Tolerances with the given fields (raw, with units) replaced, e.g.
    ``{"position": {"fixed": "5 um"}}``; a fixed value outside the default bounds widens
    nothing: it is an error, as is an unknown name or field."""
    result = {}
    for name, fields in entries.items():
        if name not in DEFAULT_TOLERANCES:
            raise InputError(f"tolerances.{name}", f"one of {', '.join(TOLERANCES)}", name)
        changes = {}
        for key, raw in fields.items():
            field = f"{name}.{key}"
            if key not in TOLERANCE_FIELDS:
                raise InputError(field, f"one of {', '.join(TOLERANCE_FIELDS)}", key)
            if key in ("weight", "exponent"):
                changes[key] = quantity(raw, field, RATIO, positive)
            elif key == "upper" and isinstance(raw, str) and raw.strip() in ("inf", "none"):
                changes[key] = math.inf
            else:
                changes[key] = quantity(raw, field, TOLERANCE_KINDS[name], positive)
        result[name] = replace(DEFAULT_TOLERANCES[name], **changes)
    return resolve(result)


def lever_arm_range(fields: dict) -> LeverArmDesign:
    """The lever arm as a design variable from raw fields (``lower``, ``upper``, …)."""
    values = {}
    for key, raw in fields.items():
        field = f"lever_arm_range.{key}"
        if key not in LEVER_ARM_RANGE_FIELDS:
            raise InputError(field, f"one of {', '.join(LEVER_ARM_RANGE_FIELDS)}", key)
        kind = LENGTH if key in ("lower", "upper", "reference") else RATIO
        values[key] = quantity(raw, field, kind, positive)
    for key in ("lower", "upper"):
        if key not in values:
            raise InputError(f"lever_arm_range.{key}", "a length (both lower and upper)")
    return LeverArmDesign(**values).checked()


@dataclass(frozen=True)
class DesignGrid:
    """The full grid of sweep axes (lever arm fastest), made into Designs a slice at a time
    so that a grid of any size stays out of memory until its points are needed."""

    axes: dict
    settings: dict

    @property
    def count(self) -> int:
        """Number of design points."""
        return int(np.prod([axis.size for axis in self.axes.values()]))

    @property
    def block(self) -> int:
        """Points per lever-arm series (the length of the lever-arm axis)."""
        return int(self.axes["lever_arm"].size)

    def designs(self, start: int = 0, stop: int | None = None) -> Designs:
        """The design points ``start`` to ``stop`` of the grid."""
        flat = np.arange(start, self.count if stop is None else min(stop, self.count))
        index = np.unravel_index(flat, [a.size for a in self.axes.values()], order="F")
        return Designs(*(axis[i] for axis, i in zip(self.axes.values(), index)),
                       **self.settings)


def grid(values: dict, axes_allowed: bool = False) -> DesignGrid:
    """The grid of design points from raw design fields over DEFAULT_DESIGN; with
    ``axes_allowed`` the quantities may be sweep axes ``START:STOP:N[:lin|log]``."""
    given = {k: v for k, v in values.items() if v is not None}
    layout = _layout(given)
    if layout is not None and not is_six_unit(layout.layout()):
        given.setdefault("convention", "exact")  # the only one that applies to it
    merged = {**DEFAULT_DESIGN, **given}
    if layout is not None and "lever_arm" not in given and "array" in given:
        merged["lever_arm"] = layout.lever_arm  # a file's array keeps its own size
    merged.pop("layout", None)
    merged.pop("array", None)
    unknown = set(merged) - set(DEFAULT_DESIGN)
    if unknown:
        field = sorted(unknown)[0]
        raise InputError(field, f"one of {', '.join(DESIGN_KEYS)}", field)
    axes = {name: axis(merged[name], name) if axes_allowed else
            np.array([quantity(merged[name], name)]) for name in DESIGN_AXES}
    noise = NoiseModel(quantity(merged["noise_bandwidth"], "noise_bandwidth"),
                       quantity(merged["noise_sigmas"], "noise_sigmas"))
    settings = {"convention": choice(merged["convention"], "convention"),
                "bound": choice(merged["bound"], "bound"),
                "combination": choice(merged["combination"], "combination"), "noise": noise,
                **({"layout": layout.layout()} if layout is not None else {})}
    result = DesignGrid(axes, settings)
    result.designs(0, 1)  # check the settings once, whatever the size of the grid
    return result


def designs(values: dict, axes_allowed: bool = False) -> Designs:
    """Every design point of :func:`grid` at once."""
    return grid(values, axes_allowed).designs()


def _layout(given: dict):
    """The array named by ``layout`` (built-in) or ``array`` (a file), if any, at its size."""
    from .layouts import LAYOUTS, layout, load_array, rate_estimator

    if "layout" in given and "array" in given:
        raise InputError("array", "either layout or array, not both", given["array"])
    if "array" in given:
        array = load_array(given["array"])
    elif "layout" in given:
        if given["layout"] not in LAYOUTS:
            raise InputError("layout", f"one of {', '.join(LAYOUTS)}", given["layout"])
        array = layout(given["layout"], 1.0)
    else:
        return None
    try:  # refuse, with what it cannot observe, an array that gives no rate
        rate_estimator(array)
    except InputError as err:
        raise InputError("array" if "array" in given else "layout", err.expected,
                         err.got) from None
    return array


def load_toml(path: str | Path) -> dict:
    """A TOML file as a dict, or InputError naming the file (and line) with what was wrong."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("config", "an existing TOML file", where=str(path)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError("config", "a readable UTF-8 TOML file", str(err), str(path)) from None
    except tomllib.TOMLDecodeError as err:
        raise InputError("config", f"valid TOML ({err})", where=str(path)) from None


def find_line(path: str | Path, headers: list[str], key: str) -> int | None:
    """The line of ``key = …`` in a TOML file after the given table headers, in order
    (``["[[tables]]", "[[tables]]", "[tables.design]"]``: the design of the second table)."""
    wanted = [re.compile(r"^\s*" + re.escape(h).replace(r"\ ", r"\s*") + r"\s*(#.*)?$")
              for h in headers]
    pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for number, line in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), 1):
        if wanted and wanted[0].match(line):
            wanted.pop(0)
        elif not wanted and pattern.match(line):
            return number
    return None


def key_line(path: str | Path, dotted: str) -> int | None:
    """The line of ``dotted`` (``section.key`` or ``tolerances.NAME.key``) in a TOML file."""
    *sections, key = dotted.split(".")
    return find_line(path, [f"[{'.'.join(sections)}]"] if sections else [], key)
