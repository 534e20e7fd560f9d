"""Synthesis: the complete designs a buyer can order — part × layout × lever arm ×
calibration route — that are certified to meet Δω*, ranked, with their Pareto front.

A candidate fixes every tolerance but one: the part fixes its noise density, bias and scale
factor (as :mod:`.parts` reads them from its datasheet, or as the user states them where it
is silent: ``assumed``), the calibration route fixes ε and η
(the figures it is published to reach, :mod:`.calibration`), and the cross-axis residual is
left at its technology limit (what calibration of the part can reach). Its rate error is the
certified upper bound of the joint grade's search over the envelope, to SEARCH_RTOL
(:func:`certified_rate_error`); it is feasible where that is at most Δω*, and its
``margin`` is Δω* over it.

Unknown is unknown: where a part's datasheet gives no figure for a line of the rate error
(noise density, bias, scale factor) and the user states none, the candidate is not ranked.
Where it would meet Δω* with those lines at technology's best, it is listed apart with what
the part must give there (``needs``, :func:`needed_figures`: ask the vendor); a missing
bandwidth needs the sheet's noise bandwidth.

``parts_cost`` is the packages times the part's price where the catalogue gives one (none is
invented); the Pareto front is over lever arm, calibration demand and, where every design
has a price in one currency, that cost (prices in different currencies are never compared
as plain numbers: no exchange rate is invented either).

Pruning, cheapest first, so that only what can win is searched: a part whose range (at that
layout and lever arm, :func:`.purchase.measurement_range`) or bandwidth fails is out; routes
are tried from the finest, and none at
least as coarse in both ε and η as one that fails (a larger error at every state) is
searched; lever arms from the largest down, and below the first at which no route works the
smaller ones are not searched (the error grows as v falls in every case tried, but that is
not proved: ``candidates_searched`` counts what was). Lever arms: the largest that fits the housing
for each layout (or the given one), and LEVER_ARM_SHARES of it.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..derivation.design_points import Designs
from ..derivation.joint_allocation import model_of
from ..derivation.tolerances import TOLERANCES, Tolerance, best_achievable, resolve
from ..physics.builtin_layouts import layout as builtin_layout
from ..physics.cramer_rao import rate_directions
from ..physics.housing import Housing
from ..physics.worst_state_search import search
from .calibration import Routes
from .design import (
    BUY_MARGIN,
    SEARCH_RTOL,
    certified_rate_error,
    design_point,
    design_record,
    distinct_routes,
    housing_fit,
    packages,
    part_checked,
    route_tolerances,
    worst_upper,
)
from .parts import Part, residuals
from .purchase import PurchaseTerms
from .remedies import JOINT_NODES

LAYOUTS = ("six", "nine", "tetrahedron")
"""The built-in layouts that observe the rate (the cube does not)."""
LEVER_ARM_SHARES = (1.0, 0.75, 0.5)
CHOICE_KEYS = ("part", "layout", "accelerometers", "packages", "parts_cost", "currency",
               "lever_arm_m", "housing", "housing_volume_m3", "calibration_route",
               "misalignment_tol_rad", "position_tol_m",
               "rate_error_rad_s", "certified_upper_rad_s", "margin", "rate_directions",
               "assumed", "pareto")
"""The columns of a design row (a JSON contract: ``part``, ``layout``, ``accelerometers``,
``lever_arm_m``, ``housing`` (the smallest of the shape asked that holds it, in words) and
``housing_volume_m3``, ``calibration_route``, ``misalignment_tol_rad``, ``position_tol_m``,
``rate_error_rad_s``, ``certified_upper_rad_s``, ``margin``; ``rate_directions`` the rates
its sheet covers, :func:`~gfimu_design.physics.cramer_rao.rate_directions`; ``assumed`` the
part's lines not backed by its datasheet, empty when none). A design listed apart
(``needing_figures``) has ``needs`` too: what its part must give on the lines nobody gave,
SI by line."""


def lever_arms(designs: Designs, housing: Housing | None, array,
               shares: tuple = LEVER_ARM_SHARES) -> list[float]:
    """The lever arms tried for a layout, from the largest down: the largest that fits the
    housing (or the given one) and ``shares`` of it."""
    largest = housing.lever_arm(array) if housing else float(designs.lever_arm[0])
    return [largest * share for share in shares]


def shapes_of(layouts, arrays: dict | None) -> dict:
    """The shapes (unit lever arm) of the built-in ``layouts`` and the user's ``arrays``."""
    shapes = {name: builtin_layout(name, 1.0) for name in layouts}
    shapes.update({name: array.layout() for name, array in (arrays or {}).items()})
    return shapes


ERROR_LINES = ("noise_density", "bias", "scale_factor")
"""The lines of a part that enter the rate error (its bandwidth does not: it passes or not)."""


def unbacked_lines(part: Part, terms: PurchaseTerms) -> list[str]:
    """The lines of the bandwidth and of the rate error (ERROR_LINES) that neither the part's
    datasheet nor the user gives (F∥ only scales a figure: it never blanks one)."""
    given = residuals(part, 1.0, max(part.ranges), terms)
    return [line for line in ("bandwidth", *ERROR_LINES) if given[line] is None]


NEEDS_STEPS = 10
"""Bisection steps for what a part must give on the lines its datasheet does not: the
figures found are within about 1 % (in log) of the loosest that the search certifies."""
NEEDS_CEILING = 1e3
"""The loosest value (SI) the bisection tries for a line whose technology limit is
unbounded (an upper limit of inf)."""


def _routes_met(part: Part, point: Designs, tolerances, terms, ordered,
                blank: bool) -> list[tuple]:
    """(rank, route, certified upper bound) of each route searched for ``part`` at ``point``,
    from the finest: every route but those at least as coarse, in both ε and η, as one that
    fails (a larger error at every state); [] where the part's range or bandwidth fails. A
    line of the rate error the datasheet does not give (``blank``: and the user does not
    state) is searched at its best (technology's limit): a bound that only prunes
    (:func:`_needs_of`), proved below Δω* or not (:func:`certified_within`: inf where not), never
    reported."""
    checked, _, fits = part_checked(part, point, terms)
    if not fits:
        return []
    searched: list[tuple] = []
    failed: list[tuple[float, float]] = []
    for rank, route in enumerate(ordered):
        figures = (route.misalignment.value, route.position.value)
        if any(eps <= figures[0] and eta <= figures[1] for eps, eta in failed):
            continue
        fixed = route_tolerances(checked, route, tolerances)
        if blank:
            proved = certified_within(point, best_achievable(fixed))
            upper = math.inf if proved is None else proved
        else:
            upper = certified_rate_error(point, fixed)
        searched.append((rank, route, upper))
        if upper > float(point.rate_error[0]):
            failed.append(figures)
    return searched


def _needs_of(row: dict, part: Part, point: Designs, tolerances, terms, route) -> dict:
    """A design row whose part leaves lines blank, with what it must give there (``needs``,
    :func:`needed_figures`; a bandwidth the sheet's noise bandwidth) and the certified bound
    at those values."""
    checked, force_parallel, _ = part_checked(part, point, terms)
    missing = [line for line in ERROR_LINES if line in row["missing"]]
    needs: dict[str, float] = {}
    if missing:
        needs, upper = needed_figures(point, route_tolerances(checked, route, tolerances), missing,
                                      force_parallel)
        row = {**row, "certified_upper_rad_s": upper, "margin": row["rate_error_rad_s"] / upper}
    if "bandwidth" in row["missing"]:
        needs["bandwidth"] = point.noise.bandwidth_hz
    return {**row, "needs": needs}


def certified_within(point: Designs, values: dict[str, float]) -> float | None:
    """The certified upper bound of the rate error at tolerances ``values`` where it is at
    most Δω* (boxes below Δω* pruned: a proof, not a value to SEARCH_RTOL), else None."""
    rate_error = float(point.rate_error[0])
    found = search(model_of(point, 0), np.array([values[name] for name in TOLERANCES]),
                   rtol=SEARCH_RTOL, stop_above=rate_error, certify_at=rate_error,
                   max_nodes=JOINT_NODES)
    return None if found.stopped_early or found.upper > rate_error else float(found.upper)


def needed_figures(point: Designs, tolerances: dict[str, Tolerance], missing: list[str],
                   force_parallel: float) -> tuple[dict[str, float], float]:
    """The loosest values of the ``missing`` lines (a part's datasheet is silent there) at
    which the rest of ``tolerances`` (best achievable, or fixed) is certified within Δω*,
    along one ray: each missing line takes the same share t of the reading error (bias t,
    scale factor t/F∥, noise density t/(k·√B)), each within its technology limits; t by
    bisection in log (NEEDS_STEPS). Returns (values by line, the certified upper bound at
    them). The caller has certified the best achievable values."""
    best = best_achievable(tolerances)
    per = {"bias": 1.0, "scale_factor": 1.0 / force_parallel,
           "noise_density": 1.0 / point.noise.gain_rthz}

    def at(t: float) -> dict[str, float]:
        return {**best, **{line: min(max(t * per[line], tolerances[line].lower),
                                     tolerances[line].upper) for line in missing}}

    low = math.log(min(tolerances[line].lower / per[line] for line in missing))
    high = math.log(max(min(tolerances[line].upper, NEEDS_CEILING) / per[line]
                        for line in missing))
    upper = certified_within(point, at(math.exp(high)))
    if upper is not None:
        return {line: at(math.exp(high))[line] for line in missing}, upper
    upper = certified_within(point, at(math.exp(low)))
    for _ in range(NEEDS_STEPS):
        middle = 0.5 * (low + high)
        found = certified_within(point, at(math.exp(middle)))
        if found is None:
            high = middle
        else:
            low, upper = middle, found
    if upper is None:  # the best values proved to SEARCH_RTOL only: certify them alone
        upper = certified_rate_error(point, tolerances)
    return {line: at(math.exp(low))[line] for line in missing}, float(upper)


def choose(designs: Designs, tolerances: dict[str, Tolerance] | None, terms: PurchaseTerms,
           parts: list[Part], routes: Routes, housing: Housing | None = None,
           layouts=LAYOUTS, arrays: dict | None = None,
           shares: tuple = LEVER_ARM_SHARES) -> tuple[pd.DataFrame, dict]:
    """The certified feasible designs for the one point ``designs`` (its envelope, ω* and
    Δω*) over the built-in ``layouts`` and the user's ``arrays`` (name -> an
    AccelerometerArray: its shape, sized as the lever arms are) at the lever arms ``shares``
    of the largest (:func:`lever_arms`), ranked (:func:`_ranked`)
    with a ``pareto`` column — only designs whose every line is backed by the part's
    datasheet or a value the user states (``assumed`` names the latter); and what the search
    did: ``candidates_searched``, ``needing_figures`` (the designs that would meet Δω* if
    their part gave what its datasheet does not, ranked alike, the first of each part and
    layout, with ``needs``), the ``closest`` candidate whose rate-error lines are backed
    (the smallest rate error found, feasible or not; None where no such part fits any
    layout), and the ``design``: the record of the first-ranked design, with its sheet
    (:func:`.design.design_record`; None where none is ranked)."""
    tolerances, ordered = resolve(tolerances), distinct_routes(routes)
    rate_error = float(designs.rate_error[0])
    shapes = shapes_of(layouts, arrays)
    unknown = bool(np.max(designs.angular_accel) > 0)
    covers = {name: rate_directions(array, unknown) for name, array in shapes.items()}
    tried = []
    for part in parts:
        missing = unbacked_lines(part, terms)
        for name, array in shapes.items():
            for lever_arm in lever_arms(designs, housing, array, shares):
                point = design_point(designs, name, array, lever_arm)
                met = _routes_met(part, point, tolerances, terms, ordered,
                                  bool(set(missing) & set(ERROR_LINES)))
                count, fitted = packages(array, part), housing_fit(housing, array, lever_arm)
                tried += [{"part": part.name, "layout": name, "accelerometers": array.size,
                           "packages": count, "parts_cost": math.nan if part.price is None
                           else count * part.price, "currency": part.currency,
                           "lever_arm_m": lever_arm, "housing": str(fitted),
                           "housing_volume_m3": fitted.volume_m3,
                           "calibration_route": route.name, "route_rank": rank,
                           "misalignment_tol_rad": route.misalignment.value,
                           "position_tol_m": route.position.value, "rate_error_rad_s":
                           rate_error, "certified_upper_rad_s": upper,
                           "margin": rate_error / upper, "rate_directions": covers[name],
                           "assumed": sorted({*part.assumed, *missing}), "needs": {},
                           "missing": missing}
                          for rank, route, upper in met]
                if not any(upper <= rate_error for _, _, upper in met):
                    break  # the smaller lever arms of this layout are not searched
    table = pd.DataFrame(tried, columns=[*CHOICE_KEYS[:-1], "needs", "route_rank", "missing"])
    blank = np.array([bool(missing) for missing in table.missing], dtype=bool)
    backed = table[[not set(missing) & set(ERROR_LINES) for missing in table.missing]]
    feasible = table.certified_upper_rad_s <= rate_error
    by_name = {part.name: part for part in parts}
    routes_by_name = {route.name: route for route in ordered}
    closest = None if backed.empty else backed.loc[backed.certified_upper_rad_s.idxmin()] \
        .drop(["route_rank", "missing"]).to_dict()
    if closest is not None and not (feasible & ~blank).any():
        closest = _closest(backed, designs, shapes, by_name, routes_by_name, tolerances,
                           terms)
    apart = _ranked(table[feasible & blank]).drop_duplicates(["part", "layout"])
    apart = pd.DataFrame([_needs_of(row, by_name[row["part"]], design_point(
        designs, row["layout"], shapes[row["layout"]], row["lever_arm_m"]), tolerances, terms,
        routes_by_name[row["calibration_route"]]) for row in apart.to_dict("records")],
        columns=apart.columns)
    ranked = _ranked(table[feasible & ~blank]).drop(columns=["missing", "needs"])
    chosen = None if ranked.empty else ranked.iloc[0].to_dict()
    if chosen is not None:
        chosen = design_record(chosen, by_name[chosen["part"]],
                               routes_by_name[chosen["calibration_route"]], designs,
                               shapes[chosen["layout"]], tolerances, terms, housing)
    return ranked, {"candidates_searched": len(table), "closest": closest, "design": chosen,
                    "needing_figures": apart.drop(columns="missing").assign(pareto=False)}


CLOSEST_TRIED = 3
"""Where no design meets Δω*, the candidates that reached the smallest rate errors (a search
stopped at the first state above Δω* gives a value it reached, not a bound) whose worst
error is bounded by a full search: the closest is the one of smallest bound."""


def _closest(backed: pd.DataFrame, designs: Designs, shapes: dict, parts: dict, routes: dict,
             tolerances, terms: PurchaseTerms) -> dict:
    """The closest design where none meets Δω*: of the CLOSEST_TRIED backed candidates that
    reached the smallest errors, the one of smallest certified upper bound
    (:func:`~.design.worst_upper`), with ``reached_rad_s`` (the error its first search
    reached: a legal state's), ``certified_upper_rad_s`` and ``margin`` its bound's."""
    found = []
    for row in backed.nsmallest(CLOSEST_TRIED, "certified_upper_rad_s").to_dict("records"):
        point = design_point(designs, row["layout"], shapes[row["layout"]], row["lever_arm_m"])
        checked, _, _ = part_checked(parts[row["part"]], point, terms)
        upper = worst_upper(point, route_tolerances(checked, routes[row["calibration_route"]],
                                                    tolerances))
        found.append({**row, "reached_rad_s": row["certified_upper_rad_s"],
                      "certified_upper_rad_s": upper, "margin": row["rate_error_rad_s"] / upper})
    best = min(found, key=lambda row: row["certified_upper_rad_s"])
    return {key: value for key, value in best.items() if key not in ("route_rank", "missing")}


def non_dominated(objectives: np.ndarray) -> np.ndarray:
    """True for the rows of ``objectives`` (N, k; each minimised) that no other row beats:
    at most as large in every objective and smaller in one."""
    at_most = np.all(objectives[:, None, :] <= objectives[None, :, :], axis=2)  # [j, i]
    smaller = np.any(objectives[:, None, :] < objectives[None, :, :], axis=2)
    return ~np.any(at_most & smaller, axis=0)


def _ranked(table: pd.DataFrame) -> pd.DataFrame:
    """The designs ranked: those on the Pareto front first, and among them those with a
    margin of at least BUY_MARGIN; then the least calibration demand (the coarsest route),
    the smallest housing that holds it, the fewest packages, the largest margin; ``pareto``
    over housing volume, packages, calibration demand, margin (the larger the better) and,
    where every design has a price in one currency, parts cost — so a design that fits the
    same housing with fewer packages and more margin dominates."""
    if table.empty:
        return table.assign(pareto=pd.Series(dtype=bool)).drop(columns="route_rank")
    demand = table["route_rank"].max() - table["route_rank"]  # finer route, more demand
    objectives = [table["housing_volume_m3"].to_numpy(float),
                  table["packages"].to_numpy(float), demand.to_numpy(float),
                  -table["margin"].to_numpy(float)]
    if table["parts_cost"].notna().all() and table["currency"].nunique() == 1:
        objectives.append(table["parts_cost"].to_numpy(float))
    table = table.assign(pareto=non_dominated(np.stack(objectives, axis=1)), demand=demand,
                         thin=table["margin"] < BUY_MARGIN)
    table = table.sort_values(["pareto", "thin", "demand", "housing_volume_m3", "packages",
                               "margin"], ascending=[False, True, True, True, True, False],
                              kind="stable")
    return table.drop(columns=["route_rank", "demand", "thin"]).reset_index(drop=True)
