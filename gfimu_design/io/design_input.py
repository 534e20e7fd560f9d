"""A design request as typed: the ``[design]``, ``[tolerances]`` and ``[lever_arm_range]``
fields (of a ``--config`` file, a study table or the CLI's options) resolved to design
points, tolerances and a lever-arm range in SI.

A TOML file for ``gfimu-design requirements --config`` (and the design part of a study
file)::

    [design]                       # every key optional; defaults: fields.DEFAULT_DESIGN
    lever_arm = "0.1 m"            # or an axis "5 mm:200 mm:40:log" (sweeps)
    omega_min = "2 rev/s"
    rate_error = "1 deg/s"
    specific_force = "1 g"
    omega_max = "5 rev/s"
    angular_accel = "0 rad/s^2"
    convention = "paper"           # paper | exact
    bound = "joint"                # joint | paper | tight | search (default joint; paper
                                   # with combination = "rss", a [lever_arm_range], or in
                                   # sweep: grades.default_bound)
    combination = "worst"          # worst | rss
    layout = "six"                 # six | cube | nine | tetrahedron (physics.builtin_layouts),
    # array = "unit.toml"          # or an array file (TOML or CSV; a relative path is
                                   # relative to this file); not both
    # housing = "60 mm cube"       # instead of lever_arm: the largest that fits a cube
                                   # (edge) or a sphere ("30 mm sphere", radius)
    noise_bandwidth = "100 Hz"
    noise_sigmas = 3
    # yield_fraction = "99.73 %"   # bound = "yield" only: the fraction P of units that must
    # yield_model = "normal"       # meet Δω*, and what each line's tolerance is: normal (a
                                   # ±3σ limit, of a vector's length) | uniform (a maximum),
                                   # then "LINE=3sigma|95%|max", "LINE correlation=0.5"

    [tolerances.position]          # any of bias, scale_factor, cross_axis, noise_density,
    lower = "1 um"                 # misalignment, position; keys lower, upper, reference,
    upper = "1 mm"                 # weight, exponent, fixed
    fixed = "5 um"

    [lever_arm_range]              # optional: the lever arm becomes a design variable
    lower = "5 mm"
    upper = "200 mm"
    weight = 1.0                   # size cost weight·(v/reference)^exponent
    exponent = 1.0

    [purchase]                     # requirements and parts only: what the sheet is read over
    range_headroom = "25 %"        # of the measurement range above the largest F∥
    temperature_range = "-40:85"   # °C, over which the residuals must hold
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from ..buying.purchase import DEFAULT_RANGE_HEADROOM, DEFAULT_TEMPERATURE_RANGE_C, PurchaseTerms
from ..derivation.design_points import DesignGrid, Designs
from ..derivation.production import ProductionModel, parse_model
from ..derivation.tolerances import (
    DEFAULT_TOLERANCES,
    TOLERANCES,
    LeverArmDesign,
    Tolerance,
    resolve,
)
from ..errors import InputError
from ..physics.array import SIX_UNIT_LAYOUT, is_six_unit
from ..physics.builtin_layouts import LAYOUTS, layout
from ..physics.checks import positive
from ..physics.grades import YIELD_BOUND, default_bound, sweep_bound
from ..physics.observability import rate_estimator
from ..physics.sensor import NoiseModel
from .array_files import load_array
from .fields import DEFAULT_DESIGN, DESIGN_AXES, axis, choice, housing, quantity, temperature_range
from .units import ACCELERATION, ANGLE, LENGTH, NOISE_DENSITY, RATIO

DESIGN_KEYS = (*DEFAULT_DESIGN, "layout", "array", "housing")

TOLERANCE_KINDS = {"bias": ACCELERATION, "scale_factor": RATIO, "cross_axis": RATIO,
                   "noise_density": NOISE_DENSITY, "misalignment": ANGLE, "position": LENGTH}
TOLERANCE_FIELDS = ("lower", "upper", "reference", "weight", "exponent", "fixed")
LEVER_ARM_RANGE_FIELDS = ("lower", "upper", "weight", "exponent", "reference")
MAX_GRID_POINTS = 10**10  # about a day streamed to a file on two cores
MAX_LEVER_ARMS = 1 << 16  # a sweep's largest chunk: one whole lever-arm series


def purchase_terms(fields: dict) -> PurchaseTerms:
    """What a sheet is read over, from the fields as typed (``range_headroom``,
    ``temperature_range`` "LOW:HIGH" in °C; the defaults of
    :class:`~gfimu_design.buying.purchase.PurchaseTerms` where a key is missing)."""
    headroom, (low, high) = DEFAULT_RANGE_HEADROOM, DEFAULT_TEMPERATURE_RANGE_C
    if fields.get("range_headroom") is not None:
        headroom = quantity(fields["range_headroom"], "range_headroom")
    if fields.get("temperature_range") is not None:
        low, high = temperature_range(fields["temperature_range"])
    return PurchaseTerms(headroom, low, high)


def tolerance_overrides(entries: Mapping[str, Mapping]) -> dict[str, Tolerance]:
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


def grid(values: dict, axes_allowed: bool = False, closed_form: bool = False,
         sweep: bool = False) -> DesignGrid:
    """The grid of design points from raw design fields over DEFAULT_DESIGN; with
    ``axes_allowed`` the quantities may be sweep axes ``START:STOP:N[:lin|log]``; the grade,
    where none is given, is :func:`~gfimu_design.physics.grades.default_bound` (of the
    combination, and of whether the request wants a ``closed_form`` grade: a lever-arm
    range), or for a ``sweep`` :func:`~gfimu_design.physics.grades.sweep_bound` (of its
    count of points: the grid's ``grade_reason`` says why where it falls back)."""
    if not isinstance(values, Mapping):
        raise InputError("values", "a mapping of design fields to values as typed "
                                   "({\"lever_arm\": \"25 mm\", …})", type(values).__name__)
    given = {k: v for k, v in values.items() if v is not None}
    array = _array(given)
    if array is not None and not is_six_unit(array.layout()):
        given.setdefault("convention", "exact")  # the only one that applies to it
    merged = {**DEFAULT_DESIGN, **given}
    if "bound" not in given:
        merged["bound"] = default_bound(merged["combination"], closed_form)
    if array is not None and "lever_arm" not in given and "array" in given:
        merged["lever_arm"] = array.lever_arm  # a file's array keeps its own size
    if "housing" in given:
        merged["lever_arm"] = _housed(given, array)
    for key in ("layout", "array", "housing"):
        merged.pop(key, None)
    unknown = set(merged) - set(DEFAULT_DESIGN)
    if unknown:
        field = sorted(unknown)[0]
        raise InputError(field, f"one of {', '.join(DESIGN_KEYS)}", field)
    axes = {name: axis(merged[name], name) if axes_allowed else
            np.array([quantity(merged[name], name)]) for name in DESIGN_AXES}
    _check_size(axes, merged["lever_arm"])
    reason = ""
    if sweep and "bound" not in given and not closed_form:
        merged["bound"], reason = sweep_bound(merged["combination"], int(np.prod(
            [values_of.size for values_of in axes.values()])))
    noise = NoiseModel(quantity(merged["noise_bandwidth"], "noise_bandwidth"),
                       quantity(merged["noise_sigmas"], "noise_sigmas"))
    settings = {"convention": choice(merged["convention"], "convention"),
                "bound": choice(merged["bound"], "bound"),
                "combination": choice(merged["combination"], "combination"), "noise": noise,
                "production": _production(merged, given),
                **({"layout": array.layout()} if array is not None else {})}
    try:
        return DesignGrid(axes, settings,  # every point checked, whatever the grid's size
                          str(given.get("array", given.get("layout", "six"))), reason)
    except InputError as err:
        raise _blamed(err, given) from None


def _production(merged: dict, given: dict) -> ProductionModel:
    """The yield and production model of the ``yield`` grade; InputError where they are given
    with another grade (they would do nothing)."""
    for key in ("yield_fraction", "yield_model"):
        if key in given and merged["bound"] != YIELD_BOUND:
            raise InputError(key, f"no {key} with bound {merged['bound']} (only the yield "
                                  "grade reads it: --bound yield, or bound = \"yield\" in a "
                                  "file)", given[key])
    return parse_model(merged["yield_model"], quantity(merged["yield_fraction"],
                                                       "yield_fraction"))


def _housed(given: dict, array) -> float:
    """The lever arm at which the design's layout fits the ``housing`` it names."""
    if "lever_arm" in given:
        raise InputError("housing", "either lever_arm or housing (which sets the lever arm), "
                                    "not both", given["housing"])
    return housing(given["housing"]).lever_arm(array or SIX_UNIT_LAYOUT)


def _check_size(axes: dict, lever_arm_raw) -> None:
    """InputError where the lever-arm axis or the whole grid is larger than the tool takes."""
    if axes["lever_arm"].size > MAX_LEVER_ARMS:
        raise InputError("lever_arm", f"a lever-arm axis of at most {MAX_LEVER_ARMS:,} points "
                                      "(each series is allocated whole, for its Pareto front)",
                         lever_arm_raw)
    count = math.prod(axis_values.size for axis_values in axes.values())
    if count > MAX_GRID_POINTS:
        sizes = " × ".join(str(a.size) for a in axes.values() if a.size > 1)
        raise InputError("lever_arm", f"a grid of at most {MAX_GRID_POINTS:.0e} design points",
                         f"{sizes} = {count:,}", "the sweep axes")


COMPARED = {"omega_max": ("omega_min", "at most the largest rate omega_max"),
            "rate_error": ("omega_min", "above the rate tolerance rate_error")}
"""A field checked against another (field -> (the other, how the other must stand))."""


def _blamed(err: InputError, given: dict) -> InputError:
    """``err`` of a cross-field check, saying so where one of the two fields is a default the
    user may not know of, and put on the field the user gave."""
    if err.field not in COMPARED:
        return err
    other, phrase = COMPARED[err.field]
    if err.field in given and other not in given:
        return InputError(err.field, f"{err.expected}: {other} is {DEFAULT_DESIGN[other]} by "
                                     f"default (give {other} to change it)", err.got)
    if err.field not in given and other in given:
        return InputError(other, f"a value {phrase}, which is {DEFAULT_DESIGN[err.field]} by "
                                 f"default (give {err.field} to change it)", given[other])
    return err


def designs(values: dict, axes_allowed: bool = False) -> Designs:
    """Every design point of :func:`grid` at once."""
    return grid(values, axes_allowed).designs()


def _array(given: dict):
    """The array named by ``layout`` (built-in) or ``array`` (a file), if any, at its size."""
    if "layout" in given and "array" in given:
        raise InputError("array", "either layout or array, not both", given["array"])
    if "array" in given:
        if not isinstance(given["array"], str):
            raise InputError("array", "the path of a TOML or CSV array file", given["array"])
        array = load_array(given["array"])
    elif "layout" in given:
        if not isinstance(given["layout"], str) or given["layout"] not in LAYOUTS:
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


