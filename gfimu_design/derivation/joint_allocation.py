"""The ``joint`` grade: tolerances allocated against the joint worst case, by an exchange
(cutting-plane) method, and certified.

The constraint is that no motion state of the envelope (rate component at least ω*) and no
error pattern inside the tolerance box gives a rate error above Δω*, in the exact reading
model and estimator (:mod:`gfimu_design.physics.joint_worst_case`). For one state that is
``D(state, t) ≤ Δω*·(2|ω_j| − Δω*)`` with D a posynomial in the tolerances (gains times
tolerances, plus the second-order products), so over all states the allocation is a
semi-infinite geometric program. The bound the search certifies keeps the sign of the
second-order products, which a posynomial cannot; the GP carries the difference as a
correction of each state's room, taken at its last solution and settled by solving again
(:func:`_constraint`). The exchange method solves it on a finite set of states:

1. the state where the best achievable tolerances do worst (none: infeasible);
2. solve the GP against the states so far (Clarabel, :func:`conic_gp.solve_posynomial`),
   aiming at ``(1 − TARGET_MARGIN)·Δω*``, its corrections settled (:func:`_allocation`);
3. search the envelope for the worst state of that allocation; if it exceeds the aim, add
   it and go to 2; otherwise the branch-and-bound certifies the allocation (upper bound
   ≤ Δω*) and a witness attains its worst state. Where the search stops at its node cap
   before its bound closes, the aim is lowered once by the gap (upper bound / Δω*) and the
   GP solved again; a second time, the point fails with the reason.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import json
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..errors import InputError
from ..physics.array import AccelerometerArray
from ..physics.envelope import MotionEnvelope
from ..physics.joint_worst_case import (
    GAIN_NAMES,
    TOLERANCE_PRODUCTS,
    JointModel,
    sized_estimator,
    state_bounds,
    state_gains,
)
from ..physics.witness import make_witness
from ..physics.worst_state_search import MAX_NODES, WorstState, search
from .allocation_table import binding, result_table, tolerance_table
from .choices import ACCEPTED
from .conic_gp import posynomial_value, solve_posynomial
from .design_points import Designs
from .tolerance_shares import worst_state_shares
from .tolerances import TOLERANCE_KEYS, Tolerance, resolve

TARGET_MARGIN = 1e-2
"""The exchange aims at (1 − TARGET_MARGIN)·Δω* and the search certifies the sheet at Δω*:
the witness attains at least about (1 − TARGET_MARGIN)·Δω* (the sheet is within 1 % of the
loosest certified one) and the gap left to the proof decides the search's work. At 0.5 %
the default design took 12,768 boxes and |ω̇| = 50 rad/s² 88,624; at 1 %, 8,784 and 12,792
(issue 23: a certification that stops at the precision the sheet is read to)."""
MAX_EXCHANGES = 40
SETTLED = 1e-4
SETTLE_STEPS = 8
"""Each GP of the exchange is solved again with its corrections (:func:`_constraint`) taken
at its solution, until no tolerance moves by more than SETTLED (relative), at most
SETTLE_STEPS times (they settle in three or four: the corrections are second order)."""
MERGE_RTOL = 1e-3

_INDEX = {name: j for j, name in enumerate(GAIN_NAMES)}
_POWERS = np.vstack([np.eye(len(GAIN_NAMES))]
                    + [np.eye(len(GAIN_NAMES))[_INDEX[a]] + np.eye(len(GAIN_NAMES))[_INDEX[b]]
                       for a, b in TOLERANCE_PRODUCTS])


@dataclass(frozen=True)
class JointResult:
    """One design point's joint allocation: status, tolerances (by GAIN_NAMES), the search
    of the final allocation (``worst``), the witness, and the exchange's work."""

    status: str
    t: np.ndarray
    worst: WorstState | None
    witness: dict | None
    exchanges: int
    nodes: int
    reason: str = ""
    best_possible: float = float("nan")
    """Where the best achievable tolerances do not meet Δω*, the rate error they reach at a
    state (a Δω* below it is infeasible); NaN where they do (the feasibility search stops
    once it has proved them below the aim: the smallest feasible Δω* is searched only when
    asked, :func:`gfimu_design.buying.remedies.smallest_rate_error`)."""


HEAP_PAD = 64 << 20
M_TOP_PAD = -2  # glibc's mallopt parameter


@functools.cache
def _keep_heap() -> None:
    """Let the C library keep HEAP_PAD bytes of freed memory at the top of its heap (glibc's
    ``mallopt(M_TOP_PAD)``): each round of a search allocates and frees arrays of a few MB,
    and handing them back to the system every time took 1.3 s of a 10 s run in system time
    (0.3 s kept). Once per process that searches (not in a closed-form sweep, whose memory
    is held to a bound); nothing where the C library has no mallopt."""
    with contextlib.suppress(AttributeError, OSError):
        ctypes.CDLL(None).mallopt(M_TOP_PAD, HEAP_PAD)


def model_of(designs, row: int) -> JointModel:
    """The joint model of design point ``row``; a lever arm so small that the estimator
    loses the rate is refused (:func:`~gfimu_design.physics.joint_worst_case.sized_estimator`:
    a bound on gains it dropped would certify anything)."""
    array = AccelerometerArray(designs.layout.positions * float(designs.lever_arm[row]),
                               designs.layout.axes)
    sized_estimator(array)
    envelope = MotionEnvelope(float(designs.specific_force[row]),
                              float(designs.omega_max[row]), float(designs.angular_accel[row]))
    return JointModel.of(array, envelope, float(designs.omega_min[row]),
                         designs.noise.gain_rthz)


def _constraint(model: JointModel, state: WorstState, aim: float, t: np.ndarray):
    """The normalised posynomial constraint of one state: ``P(t)/(room + P(t_k) − B(t_k)) ≤
    1`` for lowering and for raising the estimate of ω_j², whichever is tighter. P is the
    posynomial of :func:`state_gains` (first order plus every product term at its largest),
    B the sign-aware bound (:func:`state_bounds`), both at the last exchange's tolerances
    t_k: P's excess over B is second order, so it is held fixed for one step (and never
    given more than half the room)."""
    w0, omega_, alpha = (x[None, :] for x in state.state)
    gains, products = state_gains(model, w0, omega_, alpha, [state.component])
    coefficients = np.concatenate([gains[0], products[0]])
    posynomial = posynomial_value((coefficients, _POWERS), t)
    bounds = state_bounds(model, w0, omega_, alpha, [state.component], t)
    omega = abs(float(state.omega[state.component]))
    rooms = aim * (2.0 * omega - aim), aim * (2.0 * omega + aim)
    return coefficients / min(max(room + posynomial - float(bound[0]), 0.5 * room)
                              for room, bound in zip(rooms, bounds)), _POWERS


def _merged(constraints: list) -> list:
    """The constraints with those whose coefficients agree to MERGE_RTOL made one, with the
    larger of each coefficient (it implies both): nearly parallel constraints leave Clarabel
    short of its tolerances ("almost solved"), and the merge costs at most that much room."""
    kept: list[tuple[np.ndarray, np.ndarray]] = []
    for coefficients, powers in constraints:
        for index, (other, _) in enumerate(kept):
            if np.allclose(coefficients, other, rtol=MERGE_RTOL, atol=0.0):
                kept[index] = (np.maximum(coefficients, other), powers)
                break
        else:
            kept.append((coefficients, powers))
    return kept


def _witness(model: JointModel, t, found: WorstState, noise_sigmas, bandwidth_hz) -> dict:
    """The witness of the state ``found`` for tolerances ``t`` (by GAIN_NAMES, SI)."""
    return make_witness(model.array, dict(zip(GAIN_NAMES, t)),
                        t[_INDEX["noise_density"]] * np.sqrt(bandwidth_hz), noise_sigmas,
                        found.state, found.component)


def worst_case_of(designs, t, max_nodes: int = MAX_NODES) -> tuple[WorstState, dict]:
    """The joint worst case of any sheet ``t`` (by GAIN_NAMES, SI) at the single design point
    of ``designs``: the certified search (its ``value`` and ``upper``) and the witness of its
    worst state — what a legal unit attains, whatever grade issued the sheet."""
    _keep_heap()
    model = model_of(designs, 0)
    found = search(model, np.asarray(t, dtype=float), max_nodes=max_nodes)
    return found, _witness(model, np.asarray(t, dtype=float), found, designs.noise.sigmas,
                           designs.noise.bandwidth_hz)


def _uncertified(found: WorstState, rate_error: float) -> str:
    return (f"the branch-and-bound could not prove the rate error below Δω* = "
            f"{rate_error:.4g} rad/s within {found.nodes} boxes (certified upper bound "
            f"{found.upper:.4g} rad/s, worst state found {found.value:.4g} rad/s)")


def allocate_point(model: JointModel, rate_error: float, lower, upper, c, k, fixed,
                   noise_sigmas: float, bandwidth_hz: float,
                   max_nodes: int = MAX_NODES, warm: JointResult | None = None) -> JointResult:
    """The joint allocation of one design point (tolerance arrays by GAIN_NAMES, SI); each
    search held to ``max_nodes`` boxes. Given ``warm``, a solved point of the same envelope
    and ω* (a neighbour in a sweep), the exchange starts from its worst state, its sheet and
    its search's boxes, without the feasibility search (step 1); where that does not end in
    a certified sheet, the point is allocated afresh."""
    _keep_heap()
    best = np.where(np.isnan(fixed), lower, fixed)
    low, high = best, np.where(np.isnan(fixed), upper, fixed)
    aim = rate_error * (1.0 - TARGET_MARGIN)
    if warm is not None and warm.worst is not None and warm.witness is not None:
        result = _exchange(model, rate_error, [warm.worst], warm.t, 0, c, k, low, high,
                           noise_sigmas, bandwidth_hz, max_nodes)
        if result.witness is not None:
            return result
    worst = search(model, best, rtol=1e-2, stop_above=aim, certify_at=aim,
                   max_nodes=max_nodes)  # decided, not maximised (a third of the work)
    if worst.value > aim:  # the search stopped at a state the best tolerances cannot meet
        return JointResult("infeasible", np.full(len(c), np.nan), worst, None, 0, worst.nodes,
                           f"the best achievable tolerances reach a rate error of "
                           f"{worst.value:.4g} rad/s at a legal state against Δω* = "
                           f"{rate_error:.4g} rad/s",
                           smallest_feasible_rate_error(model, best, max_nodes))
    return _exchange(model, rate_error, [worst], best, worst.nodes, c, k, low, high,
                     noise_sigmas, bandwidth_hz, max_nodes)


def smallest_feasible_rate_error(model: JointModel, best, max_nodes: int = MAX_NODES) -> float:
    """The smallest Δω* at which the best achievable tolerances ``best`` (by GAIN_NAMES) are
    allocated: their certified upper bound (a 1 % search) over 1 − TARGET_MARGIN, the room
    the exchange aims below Δω* (the bound alone was reported before, and a Δω* of it was
    itself infeasible: 1.0102× of it was feasible on the 25 mm spinner, 1.0101× is this)."""
    found = search(model, np.asarray(best, dtype=float), rtol=1e-2, max_nodes=max_nodes)
    return float(found.upper) / (1.0 - TARGET_MARGIN)


def _exchange(model: JointModel, rate_error: float, states: list, t, nodes: int, c, k, low,
              high, noise_sigmas: float, bandwidth_hz: float, max_nodes: int) -> JointResult:
    """Steps 2 and 3 of the exchange from ``states`` (searches, the last one's boxes where
    the next search starts) and tolerances ``t`` (where the GP's corrections are first
    taken), ``nodes`` boxes already searched."""
    aim, lowered, start = rate_error * (1.0 - TARGET_MARGIN), False, states[-1].start
    for exchange in range(1, MAX_EXCHANGES + 1):
        status, t = _allocation(model, states, aim, t, c, k, low, high)
        if status not in ACCEPTED:
            return JointResult(status, t, None, None, exchange, nodes,
                               f"the exchange's GP did not solve ({status})")
        found = search(model, t, stop_above=aim * (1.0 + TARGET_MARGIN / 2),
                       certify_at=rate_error, max_nodes=max_nodes, start=start)
        nodes, start = nodes + found.nodes, found.start
        if not found.stopped_early and found.upper <= rate_error:
            witness = _witness(model, t, found, noise_sigmas, bandwidth_hz)
            return JointResult(status, t, found, witness, exchange, nodes)
        if not found.stopped_early:  # no state above the aim, but the bound did not close
            if lowered:
                return JointResult("failed: not certified", np.full(len(c), np.nan), found,
                                   None, exchange, nodes, _uncertified(found, rate_error))
            aim, lowered = aim * rate_error / found.upper, True
            continue
        states.append(found)
    return JointResult("failed: the exchange did not converge", np.full(len(c), np.nan), None,
                       None, MAX_EXCHANGES, nodes, f"no certified allocation after "
                       f"{MAX_EXCHANGES} exchanges")


def _allocation(model: JointModel, states: list, aim: float, t, c, k, low, high):
    """The GP against ``states`` (step 2), its second-order corrections (:func:`_constraint`)
    taken again at each solution until no tolerance moves by more than SETTLED, or
    SETTLE_STEPS solves; from the last exchange's tolerances ``t``. Returns (status, t)."""
    for _ in range(SETTLE_STEPS):
        constraints = _merged([_constraint(model, state, aim, t) for state in states])
        status, solved = solve_posynomial(c, k, constraints, low, high)
        if status not in ACCEPTED or np.allclose(solved, t, rtol=SETTLED, atol=0.0):
            return status, solved
        t = solved
    return status, t


def saving(chosen: dict, joint: dict) -> dict:
    """The joint sheet beside a chosen one (allocation rows as dicts): its status (and
    reason, if any), each tolerance (``joint_<key>``) and how many times looser it is
    (``joint_looser_<name>``), its cost and the chosen sheet's cost over it
    (``joint_cost_ratio``)."""
    result = {"joint_status": joint["status"]}
    if joint["reason"]:
        result["joint_reason"] = joint["reason"]
    for name, key in TOLERANCE_KEYS.items():
        result[f"joint_{key}"] = joint[key]
        result[f"joint_looser_{name}"] = joint[key] / chosen[key]
    result["joint_cost"] = joint["cost"]
    result["joint_cost_ratio"] = chosen["cost"] / joint["cost"]
    return result


# -- the joint grade's allocation table ---------------------------------------------------

def _series(designs: Designs) -> list[list[int]]:
    """The rows of ``designs`` as series that share ω*, Δω* and the envelope (the same state
    space and a like sheet), each from its largest lever arm down: a smaller lever arm needs
    finer boxes, so a point warm-started from the one before refines its boxes where it
    must, while one started from a smaller lever arm's would bound every box that point
    needed and never coarsen them (a 40-point series up from 5 mm carried 160,000 boxes to
    a point that needs 3,000 afresh)."""
    keys = np.stack([designs.omega_min, designs.rate_error, designs.specific_force,
                     designs.omega_max, designs.angular_accel], axis=1)
    series: dict[tuple, list[int]] = {}
    for row in range(designs.count):
        series.setdefault(tuple(float(value) for value in keys[row]), []).append(row)
    return [sorted(rows, key=lambda row: -float(designs.lever_arm[row]))
            for rows in series.values()]


def allocate_joint(designs: Designs, tolerances: dict[str, Tolerance],
                   max_nodes: int = MAX_NODES):
    """The ``joint`` grade at every design point (module
    :mod:`gfimu_design.derivation.joint_allocation`; each search held to ``max_nodes``
    boxes): the allocation table with JOINT_COLUMNS, and the witnesses (a list, None where
    there is none)."""
    if designs.combination != "worst":
        raise InputError("combination", "worst with the joint bound (a guaranteed worst "
                                         "case, not a root-sum-square)", designs.combination)
    lower, upper, c, k, fixed = tolerance_table(tolerances)
    results: list[JointResult] = [None] * designs.count  # type: ignore[list-item]
    for series in _series(designs):
        warm = None  # each point after the first warm-started from the one before
        for row in series:
            warm = results[row] = allocate_point(
                model_of(designs, row), float(designs.rate_error[row]), lower, upper, c, k,
                fixed, designs.noise.sigmas, designs.noise.bandwidth_hz, max_nodes, warm)
    t = np.array([r.t for r in results])
    status = np.array([r.status for r in results], dtype=object)
    frame = result_table(designs, designs.terms(), tolerances, t, np.full(designs.count, np.nan),
                   status, "exchange", designs.budget(), checked_budget=False)
    solved = np.array([r.witness is not None for r in results])
    frame.loc[~solved, "reason"] = [r.reason for r in results if r.witness is None]
    worst = np.array([r.worst.value if r.witness and r.worst else 0.0 for r in results])
    frame["binding"] = binding(t, lower, upper, worst / designs.rate_error / (
        1.0 - 2 * TARGET_MARGIN), solved)
    frame["binding"] = frame["binding"].str.replace("budget", "joint worst case")
    frame["rate_error_min_feasible_rad_s"] = [r.best_possible for r in results]
    frame["lever_arm_min_feasible_m"] = np.nan
    frame["witness_rate_error_rad_s"] = [r.witness["rate_error_rad_s"] if r.witness else np.nan
                                         for r in results]
    frame["certified_upper_rad_s"] = [r.worst.upper if r.witness and r.worst else np.nan
                                      for r in results]
    frame["certificate_gap"] = frame["certified_upper_rad_s"] / frame[
        "witness_rate_error_rad_s"]
    frame["tolerance_shares"] = [
        json.dumps(worst_state_shares(model_of(designs, row), r.t, r.worst.state,
                                      r.worst.component)) if r.witness and r.worst else None
        for row, r in enumerate(results)]
    frame["exchange_iterations"] = [r.exchanges for r in results]
    frame["search_nodes"] = [r.nodes for r in results]
    _refuse_contradictions(frame)
    return frame, [r.witness for r in results]


def _refuse_contradictions(frame: pd.DataFrame) -> None:
    """No certificate without ground: a sheet whose certified upper bound lies below the
    rate error its own witness (a legal unit and state) attains, or is not positive, proves
    nothing; it is reported infeasible, with the reason, never certified."""
    upper, witness = frame["certified_upper_rad_s"], frame["witness_rate_error_rad_s"]
    broken = witness.notna() & ~(upper >= witness * (1.0 - 1e-9)) | (upper <= 0.0)
    frame.loc[broken, "status"] = "infeasible"
    frame.loc[broken, "reason"] = [
        f"the certificate contradicts its own witness (upper bound {u:.4g} rad/s, the witness "
        f"attains {w:.4g} rad/s): its arithmetic at this scale cannot be trusted"
        for u, w in zip(upper[broken], witness[broken])]


BESIDE_NODES = 100_000
"""The joint sheet beside another grade's is searched with at most this many boxes per
search (a few seconds on most envelopes); where that cannot certify it, its status says so."""


def beside_joint(table: pd.DataFrame, designs: Designs, tolerances,
                 max_nodes: int = BESIDE_NODES):
    """``table`` (an allocation of ``designs`` in another grade) with the ``joint`` grade's
    sheet of each point beside it (:func:`joint_allocation.saving`: its tolerances, how many
    times looser, the cost ratio); each search held to ``max_nodes`` boxes."""
    joint, _ = allocate_joint(replace(designs, bound="joint"), resolve(tolerances), max_nodes)
    extra = [saving(chosen, other) for chosen, other in zip(table.to_dict("records"),
                                                            joint.to_dict("records"))]
    return pd.concat([table, pd.DataFrame(extra, index=table.index)], axis=1)
