"""Remedies: the ways out of an infeasible design point, each with its number.

With every free tolerance at its technology limit (and the fixed ones at their values), a
point is feasible or not whatever the cost model. The ways out, each found with the other
inputs held:

``lever_arm``
    the smallest lever arm v ≥ the given one that is feasible (up to ``LEVER_ARM_REACH``
    times it); none where every term grows with v as fast as the budget (7);
``rate_error``
    the smallest Δω* that is feasible (below ω*);
``omega_min``
    the smallest ω* that is feasible (up to the envelope's largest rate);
``<tolerance>``
    for each tolerance, how far its technology limit (or its fixed value) would have to
    move for it alone to make the point feasible (worst case and root-sum-square grades;
    the joint grade's gains depend on the state and are not split so).

A yield sheet's ways out are the joint grade's: sufficient, not the least.

Each number is found on a geometric grid, refined once (:data:`GRID`): the value reported
is a grid point that is feasible, at most ``GRID_RTOL`` beyond the true limit. The ``joint``
grade's feasibility is its search with the best tolerances (to 1 % of the rate error, at
most ``JOINT_NODES`` boxes: a point it calls feasible is one it proves within Δω*; one whose
search runs out of boxes is not), so its remedies cost a search per grid point and use a
short grid.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..derivation.allocation import allocate
from ..derivation.allocation_table import contributions
from ..derivation.design_points import Designs
from ..derivation.joint_allocation import TARGET_MARGIN, model_of, smallest_feasible_rate_error
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES, Tolerance, best_achievable, resolve
from ..physics.grades import GRADES
from ..physics.worst_state_search import MAX_NODES, search

LEVER_ARM_REACH = 1000.0
GRID = (48, 2)
JOINT_GRID = (6, 3)
"""Grid points per refinement and refinements: 48 twice (to 0.3 %), the joint grade's 6
three times (to 6 %: each point costs a certified search)."""
JOINT_NODES = 20_000
GUIDE_SPAN = 8.0
SEARCH_GRID = (12, 3)
"""The smallest lever arm of a feasible point in the search and joint grades is bracketed
below the tight grade's closed-form one (these grades are looser), within GUIDE_SPAN of it
(widened while its low end is feasible), and refined on SEARCH_GRID (to 0.05 %; the search
grade's allocations are slow) or JOINT_GRID (to 1.7 %)."""


def _feasible(designs: Designs, tolerances: dict[str, Tolerance]) -> np.ndarray:
    """Whether each point is feasible with the best achievable (and fixed) tolerances; in the
    certified grade, proved so: no state found above (1 − TARGET_MARGIN)·Δω* and every box
    left bounded within 1 % of that, so within Δω* (a search cut at JOINT_NODES boxes is
    run again with the allocation's MAX_NODES; one cut there proves nothing: not
    feasible)."""
    if not GRADES[designs.bound].certified:
        return allocate(designs, tolerances).status.to_numpy() != "infeasible"
    best = np.array([best_achievable(tolerances)[name] for name in TOLERANCES])
    found = []
    for row in range(designs.count):
        rate_error = float(designs.rate_error[row])
        aim = rate_error * (1.0 - TARGET_MARGIN)
        worst = search(model_of(designs, row), best, rtol=1e-2, stop_above=aim,
                       certify_at=aim, max_nodes=JOINT_NODES)  # decided, not maximised
        if not worst.stopped_early and worst.upper > rate_error:  # cut: the allocation's budget
            worst = search(model_of(designs, row), best, rtol=1e-2, stop_above=aim,
                           certify_at=aim, max_nodes=MAX_NODES)
        found.append(worst.value <= aim and worst.upper <= rate_error)  # a proof: not cut
    return np.array(found)


def smallest_value(designs: Designs, tolerances, name: str, low: float, high: float,
                   grid=None):
    """The smallest value of design field ``name`` in [low, high] that is feasible (the
    others held) on a refined geometric ``grid`` (points, refinements; default by grade),
    and how far beyond the limit it may be (a fraction); (None, None) where ``high`` is not
    feasible."""
    count, refinements = grid or (JOINT_GRID if GRADES[designs.bound].certified else GRID)
    for _ in range(refinements):
        grid = np.geomspace(low, high, count)
        ok = _feasible(replace(designs, **{name: grid}), tolerances)
        if not ok[-1]:
            return None, None
        first = int(np.argmax(ok))
        if first == 0:
            return float(grid[0]), 0.0
        low, high = float(grid[first - 1]), float(grid[first])
    return high, high / low - 1.0


def smallest_lever_arm(designs: Designs, tolerances: dict[str, Tolerance] | None = None,
                       feasible: bool = True) -> tuple[float | None, float | None]:
    """The smallest feasible lever arm of the one point ``designs`` (the others held) and how
    far beyond the limit it may be: for a ``feasible`` point searched down to
    1/LEVER_ARM_REACH of its lever arm, for an infeasible one up to LEVER_ARM_REACH times it
    — for the grades without a closed form (``search``, ``joint``)."""
    v, tolerances = float(designs.lever_arm[0]), resolve(tolerances)
    if not feasible:
        return smallest_value(designs, tolerances, "lever_arm", v, v * LEVER_ARM_REACH)
    tight = allocate(replace(designs, bound="tight"), tolerances).iloc[0]
    guide = float(tight.lever_arm_min_feasible_m)  # the search and joint grades are looser
    high = min(v, guide) if np.isfinite(guide) else v
    low = high / GUIDE_SPAN
    while low > v / LEVER_ARM_REACH and _feasible(replace(designs, lever_arm=low),
                                                  tolerances)[0]:
        high, low = low, low / GUIDE_SPAN
    return smallest_value(designs, tolerances, "lever_arm", low, high,
                     None if GRADES[designs.bound].certified else SEARCH_GRID)


def smallest_rate_error(designs: Designs, tolerances: dict[str, Tolerance] | None = None
                        ) -> float:
    """The smallest Δω* the best achievable (and fixed) tolerances meet at the one point
    ``designs``, in the certified grade (:func:`~.joint_allocation.smallest_feasible_rate_
    error`: a Δω* of it is allocated, one 2 % below it may not be)."""
    best = np.array([best_achievable(resolve(tolerances))[name] for name in TOLERANCES])
    return smallest_feasible_rate_error(model_of(designs, 0), best, JOINT_NODES)


def _design_remedies(designs: Designs, tolerances) -> list[dict]:
    v, omega, rate = (float(getattr(designs, n)[0]) for n in
                      ("lever_arm", "omega_min", "rate_error"))
    ways = [("lever_arm", "lever_arm_m", "a lever arm", v, v * LEVER_ARM_REACH,
             f"up to {LEVER_ARM_REACH:g}× the given one"),
            ("rate_error", "rate_error_rad_s", "a Δω*", rate, omega * (1 - 1e-9), "below ω*"),
            ("omega_min", "omega_min_rad_s", "an ω*", omega, float(designs.omega_max[0]),
             "up to the envelope's largest rate")]
    found = []
    for name, key, what, low, high, reach in ways:
        value, beyond = (smallest_value(designs, tolerances, name, low, high) if high > low
                         else (None, None))
        text = (f"none: not {what} {reach}" if value is None else
                f"{what} of this works (the smallest, to within {beyond:.1%}), at every free "
                f"line's technology limit: first principles, not a real part (choose says "
                f"what real parts reach)")
        found.append({"remedy": name, "key": key, "value_si": value, "text": text,
                      "rtol": beyond})
    return found


def _tolerance_remedies(row, designs: Designs, tolerances) -> list[dict]:
    """For each tolerance, the limit that alone would make the need fit the budget."""
    q = designs.power
    best = {TOLERANCE_KEYS[n]: value for n, value in best_achievable(tolerances).items()}
    need = contributions(row.to_frame().T.assign(**best)).iloc[0].to_numpy(dtype=float)
    budget = float(row["accel_error_budget_m_s2"])
    found = []
    for j, name in enumerate(TOLERANCES):
        room = budget**q - (np.sum(need**q) - need[j] ** q)
        limit = best[TOLERANCE_KEYS[name]] * room ** (1 / q) / need[j] if room > 0 else None
        what = "fixed value" if tolerances[name].fixed is not None else "technology limit"
        found.append({"remedy": name, "key": TOLERANCE_KEYS[name], "value_si": limit,
                      "text": _tolerance_text(what, best[TOLERANCE_KEYS[name]], limit)})
    return found


def _tolerance_text(what: str, best: float, limit: float | None) -> str:
    if limit is None:
        return "none: the other tolerances alone exceed the budget"
    return f"its {what} moved to this ({best / limit:.3g}× better), alone"


def remedies(row, designs: Designs, tolerances: dict[str, Tolerance] | None = None
             ) -> list[dict]:
    """The ways out of the infeasible allocation ``row`` of the one point ``designs``: each
    ``{remedy, key, value_si, text}`` (``value_si`` None where there is no such way)."""
    tolerances = resolve(tolerances)
    if GRADES[designs.bound].statistical:
        return _yield_remedies(designs, tolerances)
    found = _design_remedies(designs, tolerances)
    if not GRADES[designs.bound].certified:
        found += _tolerance_remedies(row, designs, tolerances)
    return found


def _yield_remedies(designs: Designs, tolerances: dict[str, Tolerance]) -> list[dict]:
    """The ways out of an infeasible yield sheet: the joint grade's (where every unit of the
    box meets Δω*, the yield is whole: sufficient, though a yield asks less; a search of
    the yield's own would cost a certification of thousands of units per grid point)."""
    return [{**way, "text": f"{way['text']} (the joint grade's way out: there every unit "
                            "meets Δω*, so the yield does)"}
            for way in _design_remedies(replace(designs, bound="joint"), tolerances)]
