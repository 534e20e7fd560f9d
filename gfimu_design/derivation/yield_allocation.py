"""The ``yield`` grade: the cheapest sheet for which at least the fraction P of production
units meets Δω* at every state of the envelope, certified by units drawn from a stated
production model (:mod:`gfimu_design.derivation.production`).

A unit is one draw of its static errors; it meets Δω* when its own worst state, found by
the certified search over states with the unit fixed
(:mod:`gfimu_design.physics.unit_worst_case`), stays within Δω*. Noise takes its worst sign
at k·σ, as in the joint grade.

**Getting near: a root-sum-square surrogate.** At a state, the change of ω_j² is a sum of
independent terms, one per scalar error of each accelerometer, of standard deviation
``t·v·|g_i|·S``: S is 1 for the bias, |a·e| for the scale factor, |a⊥| for each cross-axis
component and each tilt angle, |k_e| for each position coordinate, and v² the variance of
the production model at unit tolerance (1/9 for σ = tolerance/3). The surrogate asks, at a
set of states, ``z·sqrt(Σ_k V_k t_k²) + N·t_noise ≤ room``: a geometric program with one
auxiliary variable per state (cvxpy, solved with Clarabel). The factor z is what a unit's
own choice of its worst state adds to a fixed state's spread, and is calibrated on drawn
units: each round draws :func:`design_units` units (one seed, the same units in proportion
for every sheet), finds their worst errors, adds the worst units' states to the set and moves z so
that a fraction DESIGN_SHARE·(1 − P) of them fails.

**Certifying.** A fresh sample of units, independent of those the sheet was designed on,
is searched unit by unit; ``yield_lower_bound`` is the one-sided 95 % Clopper–Pearson bound
of the fraction meeting Δω* (a unit left undecided counts as failing). Its size is the
least for which DESIGN_SHARE·(1 − P) failures, two standard deviations up, still clear P.
Where a sample does not clear P, the sheet is tightened by the ratio its units ask for and
certified again on a fresh sample (at most CERTIFY_ROUNDS times); ``path`` says what was done.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..physics.joint_worst_case import JointModel
from ..physics.readings import Motion, force_gradient, specific_force_at
from ..physics.unit_worst_case import (
    UnitForms,
    UnitWorst,
    unit_forms,
    unit_worst_errors,
    worst_state,
)
from ..physics.witness import orthogonal, unit_witness, witness_tolerances
from ..physics.worst_state_search import search
from .allocation_table import binding, result_table, tolerance_table
from .choices import ACCEPTED, CONTRIBUTOR_UNITS
from .joint_allocation import model_of
from .production import DEFAULT_SIGMAS, ProductionModel, scaled, standard_units
from .tolerances import TOLERANCES
from .yield_statistics import contributions, cpk, yield_curve

CONFIDENCE = 0.95
DESIGN_UNITS = 2000
"""The least number of units each design round draws (more where P asks: :func:`design_units`)."""
DESIGN_SHARE = 0.2
"""The sheet is designed so that DESIGN_SHARE·(1 − P) of the design units fail: the
certification sample then clears P with room for its own spread."""
DESIGN_ROUNDS = 6
DESIGN_RTOL = 1e-2
"""The design rounds stop when the share failing is met to within this (relative, in z)."""
CERTIFY_ROUNDS = 3
UNIT_RTOL = 1e-2
"""Each unit's worst case is searched to this relative precision (its pass or fail at Δω*
is decided exactly, or counted as failing): what the yield curve and the design's ratio
read."""
MAX_UNITS = 200_000
STATES_ADDED = 3
"""The worst units' states each design round adds to the surrogate's set."""
SEED = 20261218
FLAT_VARIANCE = {"bias": 1 / 3, "scale_factor": 1 / 3, "cross_axis": 1 / 4,
                 "misalignment": 1 / 4, "position": 1 / 5}
"""Variance of each scalar of a line spread flat at unit tolerance (a guaranteed maximum):
±1, the disc, the ball; a normal line's is its σ² (:meth:`ProductionModel.sigma`)."""


def lower_bound(meeting: int, drawn: int, confidence: float = CONFIDENCE) -> float:
    """The one-sided Clopper–Pearson lower bound of a fraction: ``meeting`` of ``drawn`` (the
    1 − confidence quantile of Beta(meeting, drawn − meeting + 1))."""
    from scipy.special import betaincinv

    if meeting == 0:
        return 0.0
    return float(betaincinv(meeting, drawn - meeting + 1, 1.0 - confidence))


def certification_units(fraction: float) -> int:
    """How many units to certify on: the least count for which the failures the sheet is
    designed for (DESIGN_SHARE·(1 − P) of them, plus two standard deviations) still give a
    lower bound above P."""
    rate = DESIGN_SHARE * (1.0 - fraction)
    drawn = 100
    while drawn < MAX_UNITS:
        failing = math.ceil(drawn * rate + 2.0 * math.sqrt(drawn * rate))
        if lower_bound(drawn - failing, drawn) >= fraction:
            return drawn
        drawn = int(drawn * 1.25)
    return MAX_UNITS


def design_units(fraction: float) -> int:
    """How many units each design round draws: DESIGN_UNITS, or enough for one of them to be
    expected among the DESIGN_SHARE·(1 − P) that fail."""
    return max(DESIGN_UNITS, math.ceil(1.0 / (DESIGN_SHARE * (1.0 - fraction))))


def allowed_failures(drawn: int, fraction: float) -> int:
    """The most units of ``drawn`` that may fail with the lower bound still at ``fraction``."""
    failing = 0
    while failing < drawn and lower_bound(drawn - failing - 1, drawn) >= fraction:
        failing += 1
    return failing


def _variance(model: ProductionModel) -> np.ndarray:
    """Each scalar error's variance at unit tolerance (by TOLERANCES; noise: none, it takes
    its worst sign)."""
    def variance(line: str) -> float:
        if line == "noise_density":
            return 0.0
        sigma = model.sigma(line)
        return FLAT_VARIANCE[line] if sigma is None else sigma**2
    return np.array([variance(line) for line in TOLERANCES])


def state_spreads(model: JointModel, states: list, variance: np.ndarray):
    """Per state (component j, state): the variance gains V (6,) of the change of ω_j² (its
    variance is Σ V_k t_k²) and the noise gain N (t_noise·N is its k·σ worst part)."""
    array = model.array
    gains, noise = [], []
    for component, (w0, omega, alpha) in states:
        motion = Motion(w0[None], omega[None], alpha[None])
        force = specific_force_at(motion, array.positions)[0]
        turn = np.linalg.norm(force_gradient(motion, array.axes)[0], axis=-1)
        along = np.sum(force * array.axes, -1)
        across = np.linalg.norm(orthogonal(force, array.axes), axis=-1)
        g2 = model.weights[component] ** 2
        sens = np.array([np.sum(g2), np.sum(g2 * along**2), np.sum(g2 * across**2), 0.0,
                         np.sum(g2 * across**2), np.sum(g2 * turn**2)])
        gains.append(sens * variance)
        noise.append(model.noise_gain_rthz * float(np.sum(model.weights[component])))
    return np.array(gains), np.array(noise)


def surrogate_sheet(spreads, noise, rooms, z: float, c, k, low, high):
    """The sheet (by TOLERANCES) of the root-sum-square surrogate at factor ``z`` (module
    docstring): its status and tolerances."""
    import cvxpy as cp

    t = cp.Variable(len(c), pos=True)
    r = cp.Variable(len(rooms), pos=True)
    cost = cp.sum([c[j] * t[j] ** (-k[j]) for j in range(len(c))])
    constraints = [low[j] <= t[j] for j in range(len(c))]
    constraints += [t[j] <= high[j] for j in range(len(c)) if np.isfinite(high[j])]
    noise_index = TOLERANCES.index("noise_density")
    for s in range(len(rooms)):
        terms = [z**2 * spreads[s, j] * t[j] ** 2 for j in range(len(c)) if spreads[s, j] > 0]
        constraints.append(cp.sum(terms) / r[s] ** 2 <= 1.0)
        constraints.append((r[s] + noise[s] * t[noise_index]) / rooms[s] <= 1.0)
    problem = cp.Problem(cp.Minimize(cost), constraints)
    try:
        with warnings.catch_warnings():  # an inaccurate solution is its status, not a warning
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(gp=True, solver="CLARABEL")
    except cp.error.SolverError as err:
        return f"solver_error: {err}", np.full(len(c), np.nan)
    if t.value is None:
        return problem.status, np.full(len(c), np.nan)
    return problem.status, np.asarray(t.value, dtype=float)


@dataclass(frozen=True)
class UnitsCheck:
    """Units drawn and searched at one sheet: their static errors, forms and worst cases."""

    errors: dict
    forms: UnitForms
    worst: UnitWorst


def check_units(model: JointModel, production: ProductionModel, t: np.ndarray, units: int,
                seed, rate_error: float, noise_k_sigma: float, rtol: float = UNIT_RTOL):
    """``units`` units drawn from ``production`` under sheet ``t`` (by TOLERANCES, SI), each
    one's worst case over the envelope searched (k·σ noise ``noise_k_sigma``)."""
    tolerances = dict(zip(TOLERANCES, t))
    standard = standard_units(production, units, model.array.size, seed)
    errors = scaled(standard, model.array, tolerances)
    forms = unit_forms(model.array, errors, model.envelope, noise_k_sigma)
    worst = unit_worst_errors(forms, model.omega_min, model.envelope.omega_max, rate_error,
                              rtol=rtol)
    return UnitsCheck(errors, forms, worst)


def unit_states(check: UnitsCheck, envelope, units) -> list:
    """(component, state) of each of ``units`` (indices) at its worst."""
    return [(int(check.worst.component[u]), worst_state(check.forms, check.worst, u,
                                                        envelope)[0]) for u in units]


def witness_of(check: UnitsCheck, model: JointModel, unit: int, t, noise_k_sigma) -> dict:
    """The replayable witness (the joint grade's contract) of ``unit`` at its worst state."""
    state, noise_signs = worst_state(check.forms, check.worst, unit, model.envelope)
    errors = {name: value[unit:unit + 1] for name, value in check.errors.items()}
    errors["noise"] = noise_k_sigma * noise_signs[None, :]
    motion = Motion(*(np.asarray(x, dtype=float)[None, :] for x in state))
    box = witness_tolerances(dict(zip(TOLERANCES, t)), noise_k_sigma)
    return unit_witness(model.array, errors, motion, int(check.worst.component[unit]), box)


@dataclass(frozen=True)
class YieldResult:
    """One design point's yield allocation: status (and reason), the sheet (by TOLERANCES),
    what was done (``path``), the certification's figures and the check of its units."""

    status: str
    t: np.ndarray
    path: str
    reason: str = ""
    figures: dict | None = None
    check: UnitsCheck | None = None


def _rooms(states: list, rate_error: float) -> np.ndarray:
    """The room ``Δω*(2|ω_j| − Δω*)`` of each (component, state)."""
    return np.array([rate_error * (2.0 * abs(float(state[1][j])) - rate_error)
                     for j, state in states])


def _asked_ratio(worst: UnitWorst, failing: int, rate_error: float) -> float:
    """How far the sheet must shrink (> 1) or may grow (< 1) for at most ``failing`` of the
    units to exceed Δω*: the (failing + 1)-th largest certified upper bound over Δω*."""
    ordered = np.sort(worst.upper)
    return float(ordered[max(len(ordered) - 1 - failing, 0)]) / rate_error


def design_sheet(model: JointModel, production: ProductionModel, rate_error: float, states,
                 c, k, low, high, seed):
    """The surrogate's sheet with z calibrated on :func:`design_units` units (module
    docstring): (status, t, rounds, states used)."""
    variance = _variance(production)
    units = design_units(production.fraction)
    allowed = int(DESIGN_SHARE * (1.0 - production.fraction) * units)
    z, states = DEFAULT_SIGMAS, list(states)
    status, t = "infeasible", np.full(len(c), np.nan)
    for rounds in range(1, DESIGN_ROUNDS + 1):
        spreads, noise = state_spreads(model, states, variance)
        status, t = surrogate_sheet(spreads, noise, _rooms(states, rate_error), z, c, k, low,
                                    high)
        if status not in ACCEPTED:
            return status, t, rounds, states
        check = check_units(model, production, t, units, seed, rate_error,
                            _noise_k_sigma(model, t), DESIGN_RTOL)
        ratio = _asked_ratio(check.worst, allowed, rate_error)
        states += unit_states(check, model.envelope,
                              np.argsort(check.worst.upper)[-STATES_ADDED:])
        if abs(ratio - 1.0) <= DESIGN_RTOL:
            break
        z *= ratio
    return status, t, rounds, states


def upper_bound(meeting: int, drawn: int, confidence: float = CONFIDENCE) -> float:
    """The one-sided Clopper–Pearson upper bound of a fraction: ``meeting`` of ``drawn``."""
    from scipy.special import betaincinv

    if meeting == drawn:
        return 1.0
    return float(betaincinv(meeting + 1, drawn - meeting, confidence))


def _best_achievable(model: JointModel, production: ProductionModel, rate_error: float, best,
                     seed):
    """Where the surrogate finds no sheet: the best achievable tolerances ``best`` checked on
    the design units. Infeasible (status, NaN, reason) where their yield's upper bound is
    below P; else they are the sheet to certify (status optimal, ``best``, no reason)."""
    units = design_units(production.fraction)
    check = check_units(model, production, best, units, seed, rate_error,
                        _noise_k_sigma(model, best))
    meeting = int(np.sum(check.worst.meets(rate_error)))
    most = upper_bound(meeting, units)
    if most >= production.fraction:
        return "optimal", best, ""
    return "infeasible", best, (f"even the best achievable tolerances meet Δω* on only "
                                f"{meeting} of {units} units drawn: a yield of at most "
                                f"{most:.4f} (95 %) against {production.fraction} asked")


def _noise_k_sigma(model: JointModel, t) -> float:
    """k·σ of the noise of sheet ``t`` (m/s²)."""
    return float(t[TOLERANCES.index("noise_density")]) * model.noise_gain_rthz


def _tightened(t, ratio: float, low, fixed) -> np.ndarray:
    """The free tolerances of ``t`` divided by ``ratio`` (each held to its lower limit)."""
    return np.where(np.isnan(fixed), np.maximum(t / ratio, low), t)


def allocate_yield_point(model: JointModel, rate_error: float, lower, upper, c, k, fixed,
                         production: ProductionModel, states: list,
                         seed: int = SEED) -> YieldResult:
    """The yield allocation of one design point (tolerance arrays by TOLERANCES, SI) from the
    surrogate's first ``states`` (component, (W0, ω, ω̇)): designed, then certified on fresh
    units (module docstring)."""
    low = np.where(np.isnan(fixed), lower, fixed)
    high = np.where(np.isnan(fixed), upper, fixed)
    design_seed, *certify_seeds = np.random.SeedSequence(seed).spawn(1 + CERTIFY_ROUNDS)
    status, t, rounds, states = design_sheet(model, production, rate_error, states, c, k,
                                             low, high, design_seed)
    drawn = certification_units(production.fraction)
    path = (f"root-sum-square surrogate GP, z calibrated on {design_units(production.fraction)} "
            f"units in {rounds} round{'s' * (rounds > 1)}; certified on {drawn} fresh units")
    if status not in ACCEPTED:  # the surrogate's verdict, checked
        status, t, reason = _best_achievable(model, production, rate_error, low, design_seed)
        if reason:
            return YieldResult(status, np.full(len(c), np.nan), "", reason)
        path = (f"the best achievable tolerances (the surrogate GP found no sheet); certified "
                f"on {drawn} fresh units")
    allowed = allowed_failures(drawn, production.fraction)
    for attempt, certify_seed in enumerate(certify_seeds, 1):
        check = check_units(model, production, t, drawn, certify_seed, rate_error,
                            _noise_k_sigma(model, t))
        failing = int(np.sum(~check.worst.meets(rate_error)))
        bound = lower_bound(drawn - failing, drawn)
        if bound >= production.fraction:
            return YieldResult(status, t, path, figures=_figures(check, rate_error, drawn,
                                                                 failing, bound), check=check)
        if np.all(t[np.isnan(fixed)] <= low[np.isnan(fixed)]):
            break
        t = _tightened(t, _asked_ratio(check.worst, allowed // 2, rate_error) * (
            1.0 + DESIGN_RTOL), low, fixed)
        path += f"; tightened and certified again on fresh units ({attempt + 1})"
    return YieldResult("infeasible", np.full(len(c), np.nan), path,
                       f"the sheet could not be certified: {failing} of {drawn} units beyond "
                       f"Δω*, lower bound {bound:.5f} < {production.fraction}")


def _figures(check: UnitsCheck, rate_error: float, drawn: int, failing: int,
             bound: float) -> dict:
    """The certification's figures (JSON keys)."""
    undecided = int(np.sum((check.worst.value <= rate_error)
                           & ~check.worst.meets(rate_error)))
    return {"yield_estimate": (drawn - failing) / drawn, "yield_lower_bound": bound,
            "units_drawn": drawn, "units_failing": failing, "units_undecided": undecided,
            "ppm_out_of_spec": 1e6 * failing / drawn, "ppm_upper_bound": 1e6 * (1.0 - bound),
            "worst_unit_rate_error_rad_s": float(np.max(check.worst.value))}


STRUCTURES = ("yield_model", "yield_contributors", "yield_curve", "tolerance_shares")
"""Columns that hold a structure (an object or a list), as JSON text in a table (one flat
cell a CSV or Parquet file keeps) and as the structure in a record (:func:`decoded`): the
yield grade's, and the joint grade's tolerance shares."""
YIELD_COLUMNS = ("yield_asked", "screened_fraction", "yield_estimate", "yield_lower_bound",
                 "units_drawn",
                 "units_failing", "units_undecided", "ppm_out_of_spec", "ppm_upper_bound",
                 "cpk", "worst_unit_rate_error_rad_s",
                 "yield_model", "yield_contributors", "yield_curve")
"""The columns a yield row adds to ALLOCATION_COLUMNS (the contract: JSON keys;
``screened_fraction``: the units an unscreened production would have outside the box, which
the yield's units are drawn without)."""


def decoded(record: dict) -> dict:
    """``record`` (an allocation row as a dict) with its STRUCTURES as structures."""
    return {key: json.loads(value) if key in STRUCTURES and isinstance(value, str)
            else value for key, value in record.items()}


def encoded(record: dict) -> dict:
    """``record`` with its STRUCTURES as JSON text again (a table's flat cells)."""
    return {key: json.dumps(value) if key in STRUCTURES and isinstance(value, (dict, list))
            else value for key, value in record.items()}


def production_of(record: dict) -> ProductionModel:
    """The production model a yield record (structures decoded) was allocated under."""
    model = record["yield_model"]
    return ProductionModel(float(record["yield_asked"]), model["distribution"],
                           dict(model["specs"]), {line: rho for line, rho in
                                                  model["correlation"].items() if rho})


def _start_states(model: JointModel, lower, fixed) -> list:
    """The surrogate's first state: where a unit at the corners of the best achievable
    tolerances does worst, as the joint search's local search finds it (one round of boxes,
    not certified: the units' own worst states follow)."""
    found = search(model, np.where(np.isnan(fixed), lower, fixed), max_nodes=1)
    return [(found.component, found.state)]


def _row_extra(result: YieldResult, model: JointModel, rate_error: float, production):
    """The YIELD_COLUMNS of one point, and its witness (the worst unit at its worst state)."""
    extra: dict = dict.fromkeys(YIELD_COLUMNS, np.nan)
    extra.update(yield_asked=production.fraction, yield_model=json.dumps(production.record()),
                 screened_fraction=production.screened_fraction(len(model.array.positions)))
    if result.check is None or result.figures is None:
        return extra | {"yield_contributors": None, "yield_curve": None}, None
    worst = result.check.worst
    noise = _noise_k_sigma(model, result.t)
    failing = np.flatnonzero(~worst.meets(rate_error))
    chosen = failing if len(failing) >= CONTRIBUTOR_UNITS else np.argsort(worst.upper)[
        -CONTRIBUTOR_UNITS:]
    witness = witness_of(result.check, model, int(np.argmax(worst.value)), result.t, noise)
    extra.update(result.figures, cpk=cpk(worst.value, rate_error),
                 yield_contributors=json.dumps(contributions(result.check, model, chosen,
                                                             noise)),
                 yield_curve=json.dumps(yield_curve(worst.upper, rate_error)))
    return extra, witness


def allocate_yield(designs, tolerances) -> tuple:
    """The ``yield`` grade at every design point: the allocation table (ALLOCATION_COLUMNS
    and YIELD_COLUMNS) and each point's witness (the worst unit of its certification at its
    worst state; None where unsolved)."""
    if designs.combination != "worst":
        raise InputError("combination", "worst with the yield bound (each unit's own worst "
                                         "case; the spread is the production model's)",
                         designs.combination)
    lower, upper, c, k, fixed = tolerance_table(tolerances)
    results, extras, witnesses = [], [], []
    for row in range(designs.count):
        model, rate_error = model_of(designs, row), float(designs.rate_error[row])
        result = allocate_yield_point(model, rate_error, lower, upper, c, k, fixed,
                                      designs.production, _start_states(model, lower, fixed))
        extra, witness = _row_extra(result, model, rate_error, designs.production)
        results.append(result)
        extras.append(extra)
        witnesses.append(witness)
    t = np.array([r.t for r in results])
    status = np.array([r.status for r in results], dtype=object)
    frame = result_table(designs, designs.terms(), tolerances, t, np.full(designs.count, np.nan),
                         status, "yield", designs.budget(), checked_budget=False)
    frame["path"] = [r.path or "yield" for r in results]
    solved = np.array([r.check is not None for r in results])
    frame.loc[~solved, "reason"] = [r.reason for r in results if r.check is None]
    frame["binding"] = binding(t, lower, upper, solved.astype(float), solved)
    frame["binding"] = frame["binding"].str.replace("budget", "yield lower bound")
    frame["rate_error_min_feasible_rad_s"] = np.nan  # the closed form's, not this grade's
    frame["lever_arm_min_feasible_m"] = np.nan
    for column in YIELD_COLUMNS:
        frame[column] = [extra[column] for extra in extras]
    return frame, witnesses
