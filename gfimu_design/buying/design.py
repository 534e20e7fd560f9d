"""One design, one record: a part × layout × lever arm × calibration route, the sheet it is
certified against, and what every command that speaks of that design reads.

A design's rate error is the certified upper bound of the joint grade's search at the
part's figures (its datasheet's, or a value the user states: ``assumed``) and the ε and η
its route reaches, the cross-axis residual at its technology limit
(:func:`certified_rate_error`, to SEARCH_RTOL); its ``margin`` is Δω* over that.

Its sheet (:func:`design_record`) is the joint grade's allocation re-solved around it: the
noise density, bias and scale factor fixed at the part's figures, ε and η at least what the
route reaches (the loosest the certificate allows: what the assembled unit is accepted
against), the cross-axis residual re-allocated. Every line then carries what the design
gives for it and whether that passes — the part's datasheet range, bandwidth and error
figures, the route's ε and η — so the chosen part meets its own sheet line by line by
construction (a line nobody gives, the cross-axis residual, says so). Where that
re-allocation is not feasible (a route certified within its search's tolerance of Δω*), ε
and η are held at the route's figures.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..derivation.allocation import allocate
from ..derivation.choices import ACCEPTED
from ..derivation.design_points import Designs
from ..derivation.joint_allocation import model_of
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES, Tolerance, best_achievable
from ..physics.array import AccelerometerArray
from ..physics.housing import Housing
from ..physics.worst_state_search import search
from .calibration import Route, Routes, reached
from .parts import Part, check, fixed_tolerances, unsolved_because
from .purchase import PurchaseTerms
from .remedies import JOINT_NODES
from .requirement import derive

SEARCH_RTOL = 0.05
"""Each candidate's rate error is certified to 5 % (a 1 % search took 1.8 s a candidate,
this one a tenth of that: boxes grow as the gap closes)."""
BUY_MARGIN = 1.1
"""The margin (Δω* over the certified bound) a design needs to rank before the thinner ones of
the front, and a part's design in ``parts`` to take the coarser route: a design certified at
Δω* itself (margin 1) is correct, but leaves nothing for what the model does not hold (a part
that ages, an assembly a little off its sheet); the first-ranked design is the buy."""
SOLVER_RTOL = 1e-9
"""A sheet's ε or η allocated at the route's figure (its lower limit) may come back that much
below it (the solver's tolerance): the route still passes it."""
DESIGN_KEYS = ("part", "maker", "revision", "source", "packages", "accelerometers", "layout",
               "lever_arm_m", "housing", "housing_volume_m3", "calibration_route",
               "route_misalignment_rad", "route_position_m", "rate_error_rad_s",
               "certified_upper_rad_s", "margin", "assumed", "yield_model",
               "yield_model_basis", "requirement")
"""The keys of a design record (a JSON contract: ``part``, ``maker``, ``revision`` (None
where the catalogue does not say), ``packages`` (how many to buy), ``layout``,
``lever_arm_m``, ``housing`` (the smallest of the shape asked that holds it, in words) and
``housing_volume_m3``, ``calibration_route`` with what it reaches
(``route_misalignment_rad``, ``route_position_m``), ``certified_upper_rad_s`` and
``margin``, ``assumed`` (the part's lines nobody's datasheet backs), ``yield_model`` (the
``--yield-model`` its figures' spec types mean, for a batch) with its basis, and
``requirement``:
its sheet, a requirement record as ``requirements --format json`` writes one (its
``status``, ``witness`` and the rest), each line of its ``sheet`` with SHEET_GIVEN_KEYS)."""
SHEET_GIVEN_KEYS = ("given_si", "given_by", "spec", "passes")
"""What each line of a design's sheet adds to the sheet's own: what the design gives for it
(SI), who gives it (the datasheet, the user, the route, or nobody), its spec, and whether it
passes (None where nobody gives it)."""


def distinct_routes(routes: Routes) -> list:
    """The routes that give both ε and η, from the finest (smallest ε, then η) to the
    coarsest, one per pair of figures (the least demanding of those that share it)."""
    seen: dict[tuple[float, float], object] = {}
    for route in routes.routes:
        if route.misalignment is not None and route.position is not None:
            seen.setdefault((route.misalignment.value, route.position.value), route)
    return [seen[key] for key in sorted(seen)]


def design_point(designs: Designs, name: str, array: AccelerometerArray,
                 lever_arm: float) -> Designs:
    """The design point of a layout at a lever arm, in the joint grade (the exact
    convention where the layout is not the paper's six-unit)."""
    return replace(designs, layout=array, lever_arm=np.array([lever_arm]), bound="joint",
                   convention=designs.convention if name == "six" else "exact")


def part_checked(part: Part, point: Designs, terms: PurchaseTerms) -> tuple[dict, float, bool]:
    """``part`` checked against the closed-form sheet of ``point`` (for its range and
    bandwidth: F∥ is the envelope's), F∥, and whether its range and bandwidth fit."""
    row = allocate(replace(point, bound="paper")).iloc[0]
    checked = {**check(part, row, point, terms), "reallocation": None}
    return checked, float(row["force_parallel_m_s2"]), not unsolved_because(checked)


def route_figures(route: Route) -> dict[str, float]:
    """The ε (rad) and η (m) a route reaches, by tolerance name (a route of
    :func:`distinct_routes` gives both)."""
    assert route.misalignment is not None and route.position is not None, route.name
    return {"misalignment": route.misalignment.value, "position": route.position.value}


def route_tolerances(checked: dict, route: Route, tolerances) -> dict[str, Tolerance]:
    """The tolerances of a candidate: the part's figures and the route's ε and η fixed."""
    return fixed_tolerances(tolerances, {**checked["fixed"], **route_figures(route)})


def sheet_tolerances(checked: dict, route: Route, tolerances) -> dict[str, Tolerance]:
    """The tolerances a design's sheet is allocated over: the part's figures fixed, ε and η
    no tighter than the route reaches (its lower limits raised to the route's figures)."""
    merged = fixed_tolerances(tolerances, checked["fixed"])
    for name, reach in route_figures(route).items():
        tol = merged[name]
        merged[name] = replace(tol, lower=reach, upper=max(tol.upper, reach), fixed=None)
    return merged


def packages(array: AccelerometerArray, part: Part) -> int:
    """Packages of ``part`` an array needs: per site (distinct position), its axes in
    packages of ``part.axes``."""
    sites: dict[tuple, int] = {}
    for position in np.round(array.positions, 12):
        sites[tuple(position)] = sites.get(tuple(position), 0) + 1
    return sum(math.ceil(count / part.axes) for count in sites.values())


def housing_fit(housing: Housing | None, array: AccelerometerArray, lever_arm: float) -> Housing:
    """The housing a design fits: the smallest of ``housing``'s shape and proportions that
    holds the layout at ``lever_arm`` (without one, the smallest cube)."""
    return (housing or Housing("cube", 1.0)).fitted(array, lever_arm)


def certified_rate_error(point: Designs, tolerances: dict[str, Tolerance]) -> float:
    """The certified upper bound of the rate error of the one point's best achievable (and
    fixed) tolerances, to SEARCH_RTOL (the margin a design row reports is at most that much
    below the true one); a search that finds a state above Δω* stops there (its value, a
    legal state's error, is returned: the candidate is out). Where the bound to SEARCH_RTOL
    lies above Δω* but no state reached does (the worst error within SEARCH_RTOL of Δω*), a
    second search decides at Δω* itself — every box pruned only once bounded by Δω*, or a
    state found above it — so a design whose worst error is below Δω* is not lost to the
    tolerance of the first (a search that runs out of boxes, JOINT_NODES, decides nothing:
    the design is out)."""
    best = np.array([best_achievable(tolerances)[name] for name in TOLERANCES])
    rate_error = float(point.rate_error[0])
    found = search(model_of(point, 0), best, rtol=SEARCH_RTOL, stop_above=rate_error,
                   max_nodes=JOINT_NODES)
    if found.stopped_early:
        return found.value
    if found.upper > rate_error:
        found = search(model_of(point, 0), best, rtol=0.0, stop_above=rate_error,
                       certify_at=rate_error, max_nodes=JOINT_NODES)
        return found.value if found.stopped_early else found.upper
    return found.upper


def worst_upper(point: Designs, tolerances: dict[str, Tolerance]) -> float:
    """The certified upper bound of the worst rate error at ``tolerances`` (best achievable
    and fixed), to SEARCH_RTOL, whatever Δω* is (never stopped early)."""
    best = np.array([best_achievable(tolerances)[name] for name in TOLERANCES])
    return float(search(model_of(point, 0), best, rtol=SEARCH_RTOL,
                        max_nodes=JOINT_NODES).upper)


def _given(line: dict, checked: dict, route: Route) -> dict:
    """What the design gives for one line of its sheet: value, by whom, spec, pass."""
    key, required = line["key"], line["value_si"]
    by_line = {entry["line"]: entry for entry in checked["lines"]}
    part_line = {"measurement_range_m_s2": "range", "noise_bandwidth_hz": "bandwidth",
                 TOLERANCE_KEYS["noise_density"]: "noise_density",
                 TOLERANCE_KEYS["bias"]: "bias", TOLERANCE_KEYS["scale_factor"]: "scale_factor"}
    if key in part_line:
        entry = by_line[part_line[key]]
        larger = part_line[key] in ("range", "bandwidth")
        value = entry["part_si"]
        passes = None if value is None else bool(value >= required if larger
                                                 else value <= required)
        by = "the user" if part_line[key] in checked["assumed"] else "datasheet"
        return {"given_si": value, "given_by": by, "spec": entry["spec"], "passes": passes}
    reach = {TOLERANCE_KEYS[name]: value for name, value in route_figures(route).items()}
    if key in reach:
        return {"given_si": reach[key], "given_by": route.name, "spec": "route",
                "passes": bool(reach[key] <= required * (1.0 + SOLVER_RTOL))}
    return {"given_si": None, "given_by": "nobody: calibration must reach it (no datasheet "
                                          "or route gives it)", "spec": None, "passes": None}


def _sheet(record: dict, checked: dict, route: Route, point: Designs) -> list[dict]:
    """The sheet's lines with the bandwidth beside the range, each with what the design gives
    for it (SHEET_GIVEN_KEYS)."""
    bandwidth = {"key": "noise_bandwidth_hz", "value_si": point.noise.bandwidth_hz,
                 "meaning": "bandwidth every accelerometer must pass (the noise bandwidth B "
                            "of the sheet's noise line)",
                 "read_against": "the datasheet's bandwidth (or half its output data rate)"}
    lines = [*record["sheet"][:1], bandwidth, *record["sheet"][1:]]
    fixed = {TOLERANCE_KEYS[name]: value for name, value in checked["fixed"].items()}
    return [{**line, **({"value_si": fixed[line["key"]]} if line["key"] in fixed else {}),
             **_given(line, checked, route)} for line in lines]


def design_record(row: dict, part: Part, route: Route, designs: Designs,
                  array: AccelerometerArray, tolerances: dict[str, Tolerance],
                  terms: PurchaseTerms, housing: Housing | None = None) -> dict:
    """The record of the design of ``row`` (a row of :func:`~.design_choice.choose`: part,
    layout, lever arm, route, certified bound) with its sheet (DESIGN_KEYS)."""
    point = design_point(designs, row["layout"], array, row["lever_arm_m"])
    checked, _, _ = part_checked(part, point, terms)
    requirement, witness = derive(point, sheet_tolerances(checked, route, tolerances), terms,
                                  smallest_feasible=False)
    if requirement["status"] not in ACCEPTED:  # certified within the search's tolerance
        requirement, witness = derive(point, route_tolerances(checked, route, tolerances),
                                      terms, smallest_feasible=False)
    fitted = housing_fit(housing, array, row["lever_arm_m"])
    if "sheet" in requirement:
        requirement["sheet"] = _sheet(requirement, checked, route, point)
    return {"part": part.name, "maker": part.maker or None, "revision": part.revision or None,
            "source": part.source, "packages": row["packages"],
            "accelerometers": row["accelerometers"], "layout": row["layout"],
            "lever_arm_m": row["lever_arm_m"], "housing": str(fitted),
            "housing_volume_m3": fitted.volume_m3, "calibration_route": route.name,
            "route_misalignment_rad": route_figures(route)["misalignment"],
            "route_position_m": route_figures(route)["position"],
            "rate_error_rad_s": float(designs.rate_error[0]),
            "certified_upper_rad_s": row["certified_upper_rad_s"], "margin": row["margin"],
            "assumed": row["assumed"], "yield_model": checked["yield_model"],
            "yield_model_basis": checked["yield_model_basis"],
            "requirement": {**requirement, "witness": witness}}


def part_design(checked: dict, designs: Designs, tolerances: dict[str, Tolerance],
                routes: Routes) -> dict:
    """The design of a checked part at the one point ``designs`` (its layout and lever arm),
    as ``choose`` ranks it: the least demanding route (the coarsest of
    :func:`distinct_routes`) with which its figures are certified within Δω*
    (:func:`certified_rate_error`) with a margin of BUY_MARGIN, else the least demanding
    that certifies them at all; its sheet's ε and η (:func:`sheet_tolerances`,
    re-allocated) and the certified bound and margin; {} where no route certifies it (or
    its range or bandwidth fails, or a line of the rate error is not given)."""
    unknown = set(checked["not_given"]) - {"bandwidth"}
    if unsolved_because(checked) or unknown or designs.combination != "worst":
        return {}
    point = replace(designs, bound="joint")
    rate_error = float(designs.rate_error[0])
    certified = []
    for route in reversed(distinct_routes(routes)):
        upper = certified_rate_error(point, route_tolerances(checked, route, tolerances))
        if upper <= rate_error:
            certified.append((route, upper))
        if upper * BUY_MARGIN <= rate_error:
            break
    if not certified:
        return {}
    route, upper = next(((route, upper) for route, upper in certified
                         if upper * BUY_MARGIN <= rate_error), certified[0])
    sheet = allocate(point, sheet_tolerances(checked, route, tolerances)).iloc[0]
    if sheet["status"] not in ACCEPTED:  # certified within the search's tolerance of Δω*
        sheet = {TOLERANCE_KEYS[name]: value for name, value in route_figures(route).items()}
    return {"calibration_route": route.name, "calibration_reason": reached(route),
            "misalignment_tol_rad": float(sheet[TOLERANCE_KEYS["misalignment"]]),
            "position_tol_m": float(sheet[TOLERANCE_KEYS["position"]]),
            "route_misalignment_rad": route_figures(route)["misalignment"],
            "route_position_m": route_figures(route)["position"], "certified_upper_rad_s": upper,
            "margin": rate_error / upper}
