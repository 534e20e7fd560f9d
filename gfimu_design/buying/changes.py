"""What to change where no real design meets Δω*: each single change that would make the
closest real design work, with its number, and the limits it breaks.

The closest design is :func:`~.design_choice.choose`'s: of the candidates whose part gives
its noise, bias and scale factor (by datasheet or by the user), the one of smallest certified
upper bound (``upper``, a full search to SEARCH_RTOL) among the few that reached the smallest
errors. Each change holds everything else of that design:

``rate_error``
    Δω* = upper·(1 + SEARCH_RTOL): ``choose`` certifies that design there (its search stops
    within SEARCH_RTOL of the worst error, which is at most ``upper``); none where that is not
    below ω*;
``lever_arm``
    the smallest lever arm at which it is feasible (:mod:`.remedies`, the joint grade's grid:
    to within its stated fraction), the housing that lever arm needs, and whether the part's
    range still covers the force there;
``omega_min``
    the smallest ω* at which it is feasible (likewise);
``noise_density``, ``bias``, ``scale_factor``
    the loosest value of that line at which it is certified, the part's other lines held
    (:func:`~.design_choice.needed_figures`): a quieter part, or one of smaller bias or
    scale-factor error;
``calibration``
    ε and η re-allocated around the part (the joint grade's sheet): what a route must reach,
    and whether any route in the table or published practice does;
``range``
    where no part's range covers the force at any layout and lever arm tried: the range a
    part must have, against the largest in the catalogue.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..derivation.allocation import allocate
from ..derivation.choices import ACCEPTED
from ..derivation.design_points import Designs
from ..derivation.tolerances import TOLERANCE_KEYS, Tolerance, best_achievable
from ..physics.constants import STANDARD_GRAVITY_M_S2
from ..physics.housing import Housing
from .calibration import Routes
from .design import SEARCH_RTOL, design_point, housing_fit, part_checked, route_tolerances
from .design_choice import (
    ERROR_LINES,
    LEVER_ARM_SHARES,
    certified_within,
    lever_arms,
    needed_figures,
    unbacked_lines,
)
from .parts import Part, fixed_tolerances
from .purchase import PurchaseTerms, measurement_range
from .remedies import LEVER_ARM_REACH, smallest_value


def _g(value: float) -> str:
    return f"{value / STANDARD_GRAVITY_M_S2:.3g} g"


CHANGE_KEYS = ("change", "key", "value_si", "text", "breaks", "within_limits")
"""The keys of a change (a JSON contract, the schema of ``requirements``' ways out:
``change`` its name, ``key`` the SI key of its value, ``value_si`` None where no such change
works, ``breaks`` the stated limits it breaks in words)."""


def _change(name: str, key: str, value, text: str, breaks: list[str] | None = None) -> dict:
    broken = breaks or []
    return {"change": name, "key": key, "value_si": value, "text": text, "breaks": broken,
            "within_limits": value is not None and not broken}


def _rate_error(upper: float, omega_min: float) -> dict:
    value = upper * (1.0 + SEARCH_RTOL)
    if value >= omega_min:  # a Δω* is below ω* (the region (5)-(6))
        return _change("rate_error", "rate_error_rad_s", None,
                       "none: the closest design's error is not below ω*")
    return _change("rate_error", "rate_error_rad_s", value,
                   "a looser Δω*: the closest design is certified there")


def _lever_arm(point, fixed, part: Part, array, housing: Housing | None, terms) -> dict:
    v = float(point.lever_arm[0])
    value, beyond = smallest_value(point, fixed, "lever_arm", v, v * LEVER_ARM_REACH)
    if value is None:
        return _change("lever_arm", "lever_arm_m", None,
                       f"none: no lever arm up to {LEVER_ARM_REACH:g}× this one")
    fitted = housing_fit(housing, array, value)
    moved = replace(point, lever_arm=np.array([value]))
    _, force, fits = part_checked(part, moved, terms)
    needed = float(measurement_range(force, terms.range_headroom))
    breaks = [] if housing is None or fitted.size_m <= housing.size_m * (1 + 1e-9) else [
        f"the housing ({fitted.size_m / housing.size_m:.3g}× the one given)"]
    if not fits:
        breaks.append(f"the part's range: {_g(needed)} needed there, {part.name} has at most "
                      f"{_g(max(part.ranges))}")
    return _change("lever_arm", "lever_arm_m", value,
                   f"a longer lever arm (the smallest, to within {beyond:.1%}; it needs a "
                   f"{fitted})", breaks)


def _omega_min(point, fixed) -> dict:
    value, beyond = smallest_value(point, fixed, "omega_min", float(point.omega_min[0]),
                                   float(point.omega_max[0]))
    if value is None:
        return _change("omega_min", "omega_min_rad_s", None,
                       "none: not an ω* up to the envelope's largest rate")
    return _change("omega_min", "omega_min_rad_s", value,
                   f"a higher ω* (the smallest, to within {beyond:.1%})")


LINE_WORDS = {"noise_density": ("a quieter part", "noise density"),
              "bias": ("a part of smaller bias", "bias"),
              "scale_factor": ("a part of smaller scale-factor error", "scale-factor error")}


def _part_line(line: str, point, fixed, force_parallel: float) -> dict:
    """The loosest value of one of the part's lines at which the design is certified, its
    other lines held (:func:`~.design_choice.needed_figures` along that line alone)."""
    free = {**fixed, line: replace(fixed[line], fixed=None)}
    if certified_within(point, best_achievable(free)) is None:
        return _change(line, TOLERANCE_KEYS[line], None,
                       f"none: not even the technology's best {LINE_WORDS[line][1]} alone")
    needs, _ = needed_figures(point, free, [line], force_parallel)
    return _change(line, TOLERANCE_KEYS[line], needs[line],
                   f"{LINE_WORDS[line][0]} (its other figures those of the closest design's "
                   "part)")


def _calibration(point, checked, tolerances, routes: Routes) -> dict:
    sheet = allocate(point, fixed_tolerances(tolerances, checked["fixed"])).iloc[0]
    if sheet["status"] not in ACCEPTED:
        return _change("calibration", "misalignment_tol_rad", None,
                       "none: no calibration alone (the part's figures exceed Δω* by "
                       "themselves)")
    eps, eta = (float(sheet[TOLERANCE_KEYS[name]]) for name in ("misalignment", "position"))
    route = routes.route_for(eps, eta)
    breaks = [] if route["calibration_route"] else [route["calibration_reason"]]
    return {**_change("calibration", "misalignment_tol_rad", eps,
                      "a finer calibration: ε and η re-allocated around the part", breaks),
            "position_tol_m": eta}


def changes(closest: dict, part: Part, route, designs: Designs, array,
            tolerances: dict[str, Tolerance], terms: PurchaseTerms, routes: Routes,
            housing: Housing | None = None) -> list[dict]:
    """Each single change that would make the closest design work (``closest`` as
    :func:`~.design_choice.choose` gives it, its ``certified_upper_rad_s`` a full search's;
    CHANGE_KEYS; the module docstring says how each is found)."""
    point = design_point(designs, closest["layout"], array, closest["lever_arm_m"])
    checked, force_parallel, _ = part_checked(part, point, terms)
    fixed = route_tolerances(checked, route, tolerances)
    return [_rate_error(closest["certified_upper_rad_s"], float(designs.omega_min[0])),
            _lever_arm(point, fixed, part, array, housing, terms), _omega_min(point, fixed),
            *(_part_line(line, point, fixed, force_parallel) for line in ERROR_LINES),
            _calibration(point, checked, tolerances, routes)]


def least_range_needed(designs: Designs, shapes: dict, housing: Housing | None,
                       terms: PurchaseTerms, shares: tuple = LEVER_ARM_SHARES) -> float:
    """The least measurement range any layout of ``shapes`` needs at the lever arms tried
    (:func:`~.design_choice.lever_arms`, ``shares`` of the largest): F∥ plus headroom
    (m/s²)."""
    needed = []
    for name, array in shapes.items():
        for lever_arm in lever_arms(designs, housing, array, shares):
            point = replace(design_point(designs, name, array, lever_arm), bound="paper")
            force = float(allocate(point).iloc[0]["force_parallel_m_s2"])
            needed.append(float(measurement_range(force, terms.range_headroom)))
    return min(needed)


def range_change(needed_m_s2: float, parts: list[Part], terms: PurchaseTerms) -> dict:
    """Where no part's range covers the force: the range a part must have (the least any
    layout and lever arm tried needs), against the largest of the catalogue's parts whose
    datasheet (or the user) gives its noise, bias and scale factor."""
    backed = [max(part.ranges) for part in parts
              if not set(unbacked_lines(part, terms)) & set(ERROR_LINES)]
    largest = max(backed, default=0.0)
    breaks = [] if needed_m_s2 <= largest else [
        "the catalogue: " + (f"its largest range of a part that gives its noise, bias and "
                             f"scale factor is {_g(largest)}" if backed else
                             "no part gives its noise, bias and scale factor")]
    return _change("range", "measurement_range_m_s2", needed_m_s2,
                   "a part with more range (the least any layout and lever arm tried needs)",
                   breaks)
