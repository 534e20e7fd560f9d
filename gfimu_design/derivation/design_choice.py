"""Synthesis: the complete designs a buyer can order — part × layout × lever arm ×
calibration route — that are certified to meet Δω*, ranked, with their Pareto front.

A candidate fixes every tolerance but one: the part fixes its noise density, bias and scale
factor (as :mod:`.parts` reads them from its datasheet), the calibration route fixes ε and η
(the figures it is published to reach, :mod:`.calibration`), and the cross-axis residual is
left at its technology limit (what calibration of the part can reach). Its rate error is the
certified upper bound of the joint grade's search over the envelope, to SEARCH_RTOL
(:func:`certified_rate_error`); it is feasible where that is at most Δω*, and its
``margin`` is Δω* over it.

``parts_cost`` is the packages times the part's price where the catalogue gives one (none is
invented); the Pareto front is over lever arm, calibration demand and, where every design
has a price, that cost.

Pruning, cheapest first, so that only what can win is searched: a part whose range (at that
layout and lever arm, :func:`.purchase.measurement_range`) or bandwidth fails, or whose
datasheet gives no noise density, is out; routes are tried from the finest, and none at
least as coarse in both ε and η as one that fails (a larger error at every state) is
searched; lever arms from the largest down, and below the first at which no route works the
smaller ones are not searched (the error grows as v falls in every case tried, but that is
not proved: ``candidates_searched`` counts what was). Lever arms: the largest that fits the housing
for each layout (or the given one), and LEVER_ARM_SHARES of it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd

from ..physics.builtin_layouts import layout as builtin_layout
from ..physics.cramer_rao import rate_directions
from ..physics.housing import Housing
from ..physics.worst_state_search import search
from .allocation import allocate
from .calibration import Routes
from .design_points import Designs
from .joint_allocation import model_of
from .parts import Part, check, fixed_tolerances, unsolved_because
from .purchase import PurchaseTerms
from .remedies import JOINT_NODES
from .tolerances import TOLERANCES, Tolerance, best_achievable, resolve

LAYOUTS = ("six", "nine", "tetrahedron")
"""The built-in layouts that observe the rate (the cube does not)."""
LEVER_ARM_SHARES = (1.0, 0.75, 0.5)
SEARCH_RTOL = 0.05
"""Each candidate's rate error is certified to 5 % (a 1 % search took 1.8 s a candidate,
this one a tenth of that: boxes grow as the gap closes)."""
CHOICE_KEYS = ("part", "layout", "accelerometers", "packages", "parts_cost", "currency",
               "lever_arm_m", "calibration_route", "misalignment_tol_rad", "position_tol_m",
               "rate_error_rad_s", "certified_upper_rad_s", "margin", "rate_directions",
               "pareto")
"""The columns of a design row (a JSON contract: ``part``, ``layout``, ``accelerometers``,
``lever_arm_m``, ``calibration_route``, ``misalignment_tol_rad``, ``position_tol_m``,
``rate_error_rad_s``, ``certified_upper_rad_s``, ``margin``; ``rate_directions`` the rates
its sheet covers, :func:`~gfimu_design.physics.cramer_rao.rate_directions`)."""


def distinct_routes(routes: Routes) -> list:
    """The routes that give both ε and η, from the finest (smallest ε, then η) to the
    coarsest, one per pair of figures (the least demanding of those that share it)."""
    seen: dict[tuple[float, float], object] = {}
    for route in routes.routes:
        if route.misalignment is not None and route.position is not None:
            seen.setdefault((route.misalignment.value, route.position.value), route)
    return [seen[key] for key in sorted(seen)]


def _packages(array, part: Part) -> int:
    """Packages of ``part`` an array needs: per site (distinct position), its axes in
    packages of ``part.axes``."""
    sites: dict[tuple, int] = {}
    for position in np.round(array.positions, 12):
        sites[tuple(position)] = sites.get(tuple(position), 0) + 1
    return sum(math.ceil(count / part.axes) for count in sites.values())


def _lever_arms(designs: Designs, housing: Housing | None, array) -> list[float]:
    """The lever arms tried for a layout, from the largest down: the largest that fits the
    housing (or the given one) and LEVER_ARM_SHARES of it."""
    largest = housing.lever_arm(array) if housing else float(designs.lever_arm[0])
    return [largest * share for share in LEVER_ARM_SHARES]


def _point(designs: Designs, name: str, array, lever_arm: float) -> Designs:
    """The design point of a layout at a lever arm, in the joint grade (the exact
    convention where the layout is not the paper's six-unit)."""
    return replace(designs, layout=array, lever_arm=np.array([lever_arm]), bound="joint",
                   convention=designs.convention if name == "six" else "exact")


def _routes_met(part: Part, point: Designs, tolerances, terms, ordered) -> list[tuple]:
    """(rank, route, certified upper bound) of each route searched for ``part`` at
    ``point``, from the finest: every route but those at least as coarse, in both ε and η,
    as one that fails (a larger error at every state); [] where the part's range or
    bandwidth fails or its noise is not given."""
    row = allocate(replace(point, bound="paper")).iloc[0]  # F∥ of the point, closed form
    checked = {**check(part, row, point, terms), "reallocation": None}
    if unsolved_because(checked):
        return []
    searched: list[tuple] = []
    failed: list[tuple[float, float]] = []
    for rank, route in enumerate(ordered):
        figures = (route.misalignment.value, route.position.value)
        if any(eps <= figures[0] and eta <= figures[1] for eps, eta in failed):
            continue
        fixed = fixed_tolerances(tolerances, {**checked["fixed"], "misalignment": figures[0],
                                              "position": figures[1]})
        upper = certified_rate_error(point, fixed)
        searched.append((rank, route, upper))
        if upper > float(point.rate_error[0]):
            failed.append(figures)
    return searched


def certified_rate_error(point: Designs, tolerances: dict[str, Tolerance]) -> float:
    """The certified upper bound of the rate error of the one point's best achievable (and
    fixed) tolerances, to SEARCH_RTOL (the margin a design row reports is at most that much
    below the true one); a search that finds a state above Δω* stops there (its value, a
    legal state's error, is returned: the candidate is out)."""
    best = np.array([best_achievable(tolerances)[name] for name in TOLERANCES])
    found = search(model_of(point, 0), best, rtol=SEARCH_RTOL,
                   stop_above=float(point.rate_error[0]), max_nodes=JOINT_NODES)
    return found.value if found.stopped_early else found.upper


def choose(designs: Designs, tolerances: dict[str, Tolerance] | None, terms: PurchaseTerms,
           parts: list[Part], routes: Routes, housing: Housing | None = None,
           layouts=LAYOUTS, arrays: dict | None = None) -> tuple[pd.DataFrame, dict]:
    """The certified feasible designs for the one point ``designs`` (its envelope, ω* and
    Δω*) over the built-in ``layouts`` and the user's ``arrays`` (name -> an
    AccelerometerArray: its shape, sized as the lever arms are), ranked (:func:`_ranked`)
    with a ``pareto`` column; and what the search did: ``candidates_searched``, and the
    ``closest`` candidate (the smallest rate error found, feasible or not; None where no
    part fits any layout)."""
    tolerances, ordered = resolve(tolerances), distinct_routes(routes)
    rate_error = float(designs.rate_error[0])
    shapes = [(name, builtin_layout(name, 1.0)) for name in layouts]
    shapes += [(name, array.layout()) for name, array in (arrays or {}).items()]
    unknown = bool(np.max(designs.angular_accel) > 0)
    covers = {name: rate_directions(array, unknown) for name, array in shapes}
    tried = []
    for part in parts:
        for name, array in shapes:
            for lever_arm in _lever_arms(designs, housing, array):
                point = _point(designs, name, array, lever_arm)
                met = _routes_met(part, point, tolerances, terms, ordered)
                packages = _packages(array, part)
                tried += [{"part": part.name, "layout": name, "accelerometers": array.size,
                           "packages": packages, "parts_cost": math.nan if part.price is None
                           else packages * part.price, "currency": part.currency,
                           "lever_arm_m": lever_arm,
                           "calibration_route": route.name, "route_rank": rank,
                           "misalignment_tol_rad": route.misalignment.value,
                           "position_tol_m": route.position.value, "rate_error_rad_s":
                           rate_error, "certified_upper_rad_s": upper,
                           "margin": rate_error / upper, "rate_directions": covers[name]}
                          for rank, route, upper in met]
                if not any(upper <= rate_error for _, _, upper in met):
                    break  # the smaller lever arms of this layout are not searched
    table = pd.DataFrame(tried, columns=[*CHOICE_KEYS[:-1], "route_rank"])
    closest = (None if table.empty else
               table.loc[table.certified_upper_rad_s.idxmin()].drop("route_rank").to_dict())
    feasible = table[table.certified_upper_rad_s <= rate_error]
    return _ranked(feasible), {"candidates_searched": len(table), "closest": closest}


def non_dominated(objectives: np.ndarray) -> np.ndarray:
    """True for the rows of ``objectives`` (N, k; each minimised) that no other row beats:
    at most as large in every objective and smaller in one."""
    at_most = np.all(objectives[:, None, :] <= objectives[None, :, :], axis=2)  # [j, i]
    smaller = np.any(objectives[:, None, :] < objectives[None, :, :], axis=2)
    return ~np.any(at_most & smaller, axis=0)


def _ranked(table: pd.DataFrame) -> pd.DataFrame:
    """The designs ranked: least calibration demand (the coarsest route) first, then the
    fewest accelerometers, the smallest lever arm, the largest margin; ``pareto`` over
    lever arm, calibration demand and, where every design has a price, parts cost."""
    if table.empty:
        return table.assign(pareto=pd.Series(dtype=bool)).drop(columns="route_rank")
    demand = table["route_rank"].max() - table["route_rank"]  # finer route, more demand
    objectives = [table["lever_arm_m"].to_numpy(float), demand.to_numpy(float)]
    if table["parts_cost"].notna().all():
        objectives.append(table["parts_cost"].to_numpy(float))
    table = table.assign(pareto=non_dominated(np.stack(objectives, axis=1)), demand=demand)
    table = table.sort_values(["demand", "accelerometers", "lever_arm_m", "margin"],
                              ascending=[True, True, True, False], kind="stable")
    return table.drop(columns=["route_rank", "demand"]).reset_index(drop=True)
