"""Arrays designed, not chosen: the positions and axes inside a housing that minimise a
criterion, started from the built-in layouts, from the array of least rate-error gain and
from random ones, certified in a grade.

The variables: for each accelerometer (or each triad's site) a point z of [−1, 1]³ (clipped
to it), placed at ``p = h∘z`` in a cube or box of half-edges h (along x, y, z) and at
``p = R·z/max(1, |z|)`` in a sphere of radius R, so that every array searched lies inside
its housing; and its axis,
either radial (``e = p/|p|``: the readings never hold ω̇, which a least-squares estimator
with fewer than twelve readings could not separate from the squares ω_j²) or free (three
numbers normalised), or, for a triad, a rotation vector that turns the triad X, Y, Z.

The criteria (:data:`~gfimu_design.derivation.choices.LAYOUT_CRITERIA`), each lower better:

``cost``
    The cost of the closed-form sheet (:func:`.allocation.separate_cost`) of the design point
    in the grade the certified one reports its figures in (the joint grade's are ``tight``'s):
    thousands of sheets a second where the certified grade takes a second each.
``crb``
    The Cramér–Rao bound of the rate (:mod:`gfimu_design.physics.cramer_rao`) as the largest
    standard deviation in any direction, at the worst rate direction, in units σ/(h·|ω|) (the
    housing's half size h, so that a larger lever arm counts). No array within v of O beats
    ``sqrt(15/(4N))`` in units σ/(v|ω|), and twelve radial accelerometers at an icosahedron's
    vertices attain it (:data:`CRB_LOWER_BOUND` has the proof).
``condition``
    The condition number of the design matrix (1) at the array's size.

The starts: the built-in layouts the problem can express, the ``vertex-pointing`` array of
twelve (or 24) free axes that attains the least rate-error gain of a cube or box
(:func:`least_gain_start`: 0.705× the tetrahedron's certified sheet in a 60 mm cube, where
L-BFGS-B from the built-ins reaches 0.986×), a jittered copy of each and random arrays.
Each start is refined by L-BFGS-B on the box of the variables (finite-difference gradients);
the best value wins and its sheet is then allocated in the requested grade (the certified
joint grade by default, with its witness) beside the built-in layouts of the same count.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ..physics.array import AccelerometerArray
from ..physics.builtin_layouts import LAYOUTS, layout
from ..physics.cramer_rao import (
    attainable_bound,
    isotropic_bound,
    largest_bound,
    least_rate_error_gain,
    rate_bound,
    rate_directions,
    sphere_directions,
)
from ..physics.estimator import LeastSquaresEstimator, design_matrix
from ..physics.grades import GRADES
from ..physics.housing import Housing
from ..physics.observability import rate_estimator
from .allocation import allocate_in_grade, separate_cost
from .choices import LAYOUT_AXES, LAYOUT_CRITERIA, LAYOUT_MOUNTS
from .design_points import Designs
from .tolerances import TOLERANCE_KEYS, TOLERANCES

SEARCH_DIRECTIONS = 120
"""Rate directions the ``crb`` criterion takes its worst over during a search (the final
figures use :data:`~gfimu_design.physics.cramer_rao.DIRECTIONS`)."""
PENALTY = 1e12
"""A searched array that does not give the rate, or whose sheet is infeasible, scores this."""
DEFAULT_STARTS = 4
JITTER = 0.02
"""Each built-in or given start is also tried moved by this much (normal, in the variables):
an exact symmetric layout sits on kinks of the criterion (a largest coefficient shared by
several accelerometers), where a gradient step does not move."""
"""Random starts besides the built-in layouts of the same count."""
MAX_EVALUATIONS = 3000
"""Criterion evaluations per start (L-BFGS-B's ``maxfun``)."""
CRB_LOWER_BOUND = 15.0 / 4.0
"""``15/(4N)``: the least worst-direction largest variance of the rate (units σ²/(v²|ω|²)).

Proof (units v = |ω| = σ = 1; :data:`~gfimu_design.physics.cramer_rao.ATTAINABLE_FACTOR` has
the moments): averaged over uniform rate directions u, an accelerometer within v of O gives
at most 8/15 information across u, radial ones at |p| = v exactly 8/15. So at some u the two
directions across it share at most 8N/15, and the poorer has at most 4N/15: its variance is
at least 15/(4N). Twelve radial accelerometers at an icosahedron's vertices (a spherical
5-design, centrally symmetric, so W0 costs no information) have ``J = 4N/15·(I + 7uuᵀ)`` at
every u: 15/(4N) in every direction across u."""


@dataclass(frozen=True)
class LayoutProblem:
    """What to optimise: ``count`` accelerometers, single or in triads, with radial or free
    axes, inside ``housing``, for the design point ``designs`` (its layout is replaced by
    each array searched), by ``criterion``."""

    count: int
    housing: Housing
    designs: Designs
    criterion: str = "cost"
    mount: str = "single"
    axes: str = "radial"
    tolerances: dict | None = None

    def __post_init__(self):
        for name, choices in (("criterion", LAYOUT_CRITERIA), ("mount", LAYOUT_MOUNTS),
                              ("axes", LAYOUT_AXES)):
            if getattr(self, name) not in choices:
                raise InputError(name, f"one of {', '.join(choices)}", getattr(self, name))
        if self.mount == "triad" and self.count % 3:
            raise InputError("accelerometers", "a multiple of 3 for triads", self.count)
        if not 6 <= self.count <= 60:
            raise InputError("accelerometers", "6 to 60 accelerometers", self.count)
        if self.mount == "single" and self.axes == "free" and self.count < 12:
            raise InputError("axes", "radial axes for fewer than 12 single accelerometers (free "
                                     "axes read ω̇, and fewer than 12 readings cannot then "
                                     "separate it from the squares ω_j²)", self.axes)

    @property
    def sites(self) -> int:
        """Points placed: one per accelerometer, or one per triad."""
        return self.count // 3 if self.mount == "triad" else self.count

    @property
    def per_site(self) -> int:
        """Variables per site: 3 for a radial accelerometer, 6 otherwise."""
        return 3 if self.mount == "single" and self.axes == "radial" else 6

    @property
    def half_size(self) -> float:
        """h: the housing's largest half-edge, or the sphere's radius (m)."""
        return float(np.max(self.housing.half_extents))

    def bounds(self) -> list[tuple[float | None, float | None]]:
        """L-BFGS-B's box: each point in [−1, 1]³, each axis or rotation free."""
        site: list[tuple[float | None, float | None]] = [(-1.0, 1.0)] * 3
        site += [(None, None)] * (self.per_site - 3)
        return site * self.sites

    def array(self, x: np.ndarray) -> AccelerometerArray:
        """The array of variables ``x`` (module docstring), inside the housing."""
        x = np.asarray(x, dtype=float).reshape(self.sites, self.per_site)
        z = np.clip(x[:, :3], -1.0, 1.0)
        if self.housing.shape == "sphere":
            z = z / np.maximum(1.0, np.linalg.norm(z, axis=1, keepdims=True))
        points = self.housing.half_extents * z
        if self.mount == "triad":
            frames = Rotation.from_rotvec(x[:, 3:]).as_matrix().transpose(0, 2, 1)
            return AccelerometerArray(np.repeat(points, 3, axis=0), frames.reshape(-1, 3))
        axes = points if self.axes == "radial" else x[:, 3:]
        return AccelerometerArray(points, axes / _lengths(axes))

    def variables(self, array: AccelerometerArray) -> np.ndarray:
        """The variables of an array this problem can express (a start), inverse of
        :meth:`array` (a triad's rotation from its first three axes)."""
        points = array.positions[::3] if self.mount == "triad" else array.positions
        z = points / self.housing.half_extents
        if self.mount == "triad":
            frames = array.axes.reshape(-1, 3, 3).transpose(0, 2, 1)
            extra = Rotation.from_matrix(frames).as_rotvec()
        else:
            extra = array.axes[:, :0] if self.axes == "radial" else array.axes
        return np.hstack([z, extra]).ravel()

    def value(self, x: np.ndarray) -> float:
        """The criterion at variables ``x`` (PENALTY where the array cannot be used)."""
        try:
            return criterion_value(self.array(x), self)
        except InputError:
            return PENALTY


def _lengths(vectors: np.ndarray) -> np.ndarray:
    """Lengths (n, 1) of vectors, a zero one taken as 1 (an array of it is refused later)."""
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.where(length > 0, length, 1.0)


def search_designs(problem: LayoutProblem, array: AccelerometerArray) -> Designs:
    """The design point at ``array``'s own size, in the closed-form grade a search uses (the
    requested grade where it is closed form, else the grade its figures are in)."""
    grade = GRADES[problem.designs.bound]
    bound = grade.name if grade.closed_form else grade.figures
    return replace(problem.designs, lever_arm=array.lever_arm, bound=bound, convention="exact",
                   layout=array)


def criterion_value(array: AccelerometerArray, problem: LayoutProblem,
                    directions: np.ndarray | None = None) -> float:
    """The problem's criterion of ``array`` (module docstring); InputError where the array
    does not give the rate."""
    rate_estimator(array)
    if problem.criterion == "cost":
        cost = float(separate_cost(search_designs(problem, array), problem.tolerances)[0])
        return cost if np.isfinite(cost) else PENALTY
    if problem.criterion == "condition":
        return float(np.linalg.cond(design_matrix(array)[:, LeastSquaresEstimator.for_array(
            array).estimable]))
    directions = sphere_directions(SEARCH_DIRECTIONS) if directions is None else directions
    return largest_bound(array, directions, _wdot_unknown(problem)) \
        * problem.half_size / array.lever_arm


def _wdot_unknown(problem: LayoutProblem) -> bool:
    """Whether ω̇ is a nuisance of the bound: where the envelope allows it."""
    return bool(problem.designs.angular_accel[0] > 0)


@dataclass(frozen=True)
class SearchResult:
    """The best array found, its criterion value, the start it came from, and every start's
    (name, value) in the order tried."""

    array: AccelerometerArray
    value: float
    start: str
    starts: list[tuple[str, float]]


def literature_starts(problem: LayoutProblem) -> dict[str, AccelerometerArray]:
    """The built-in layouts the problem can express, of its count, each the largest that fits
    the housing."""
    starts = {}
    for name in LAYOUTS:
        shape = layout(name)
        if shape.size != problem.count or not _expressible(shape, problem):
            continue
        starts[name] = layout(name, problem.housing.lever_arm(shape))
    return starts


LEAST_GAIN_START = "vertex-pointing"
"""The name of :func:`least_gain_start`'s array among the starts (a table's ``start``)."""


def least_gain_start(problem: LayoutProblem) -> dict[str, AccelerometerArray]:
    """For 12 (or 24) single free-axis accelerometers in a cube or box: the array that attains
    :func:`~gfimu_design.physics.cramer_rao.least_rate_error_gain` (none otherwise).

    At four alternate corners c of the box (all eight for 24), one accelerometer per
    component j, its axis along ``S_j c/h²`` (S_j = −1 but +1 at j, h the half-edges): where
    the dual of that proof binds. In a cube the three axes at a vertex of the tetrahedron
    point along the other three vertices (from O)."""
    if problem.housing.shape == "sphere" or problem.mount != "single" or \
            problem.axes != "free" or problem.count not in (12, 24):
        return {}
    half = problem.housing.half_extents
    signs = np.array([[a, b, a * b] for a in (1, -1) for b in (1, -1)], dtype=float)
    corners = half * (np.vstack([signs, -signs]) if problem.count == 24 else signs)
    flips = 2.0 * np.eye(3) - 1.0  # row j: S_j's diagonal
    axes = (flips[None, :, :] * corners[:, None, :] / half**2).reshape(-1, 3)
    return {LEAST_GAIN_START: AccelerometerArray(np.repeat(corners, 3, axis=0),
                                                 axes / _lengths(axes))}


def _expressible(array: AccelerometerArray, problem: LayoutProblem) -> bool:
    """Whether the problem's variables can make ``array`` (radial axes, or triads at shared
    points)."""
    if problem.mount == "triad":
        points = array.positions.reshape(-1, 3, 3)
        return bool(np.allclose(points, points[:, :1]))
    if problem.axes == "radial":
        return bool(np.allclose(array.axes, array.positions / _lengths(array.positions)))
    return True


def random_start(problem: LayoutProblem, rng: np.random.Generator) -> np.ndarray:
    """Variables of a random array: points uniform on the housing's boundary surface
    directions, random axes or rotations."""
    z = rng.normal(size=(problem.sites, 3))
    z /= np.linalg.norm(z, axis=1, keepdims=True) if problem.housing.shape == "sphere" \
        else np.max(np.abs(z), axis=1, keepdims=True)
    extra = rng.normal(size=(problem.sites, problem.per_site - 3))
    return np.hstack([z, extra]).ravel()


def search(problem: LayoutProblem, starts: int = DEFAULT_STARTS, seed: int = 0,
           max_evaluations: int = MAX_EVALUATIONS,
           given: dict[str, AccelerometerArray] | None = None) -> SearchResult:
    """The best array of L-BFGS-B runs from the literature starts, the least-gain one where
    the problem has it, the ``given`` arrays and ``starts`` random ones (seeded), each also
    jittered: :class:`SearchResult`."""
    rng = np.random.default_rng(seed)
    begin = {name: problem.variables(array) for name, array in {
        **literature_starts(problem), **least_gain_start(problem), **(given or {})}.items()}
    begin.update({f"{name}, jittered": x + JITTER * rng.normal(size=x.shape)
                  for name, x in list(begin.items())})
    begin.update({f"random {i + 1}": random_start(problem, rng) for i in range(starts)})
    if not begin:
        raise InputError("starts", "at least one start (a random one, or a built-in layout "
                                   "of the same count)", starts)
    best: tuple[float, np.ndarray, str] = (PENALTY * 10, np.zeros(0), "")
    tried = []
    for name, x0 in begin.items():
        result = minimize(problem.value, x0, method="L-BFGS-B", bounds=problem.bounds(),
                          options={"maxfun": max_evaluations})
        tried.append((name, float(result.fun)))
        if result.fun < best[0]:
            best = (float(result.fun), result.x, name)
    if best[0] >= PENALTY:
        raise InputError("accelerometers", "an array that gives the rate in the housing (no "
                                           "start reached one)", problem.count)
    return SearchResult(problem.array(best[1]), best[0], best[2], tried)


def certify(problem: LayoutProblem, array: AccelerometerArray):
    """The sheet of ``array`` in the problem's grade (one row) and its witness."""
    designs = replace(problem.designs, lever_arm=array.lever_arm, convention="exact",
                      layout=array)
    table, witnesses = allocate_in_grade(designs, problem.tolerances)
    return table.iloc[0], witnesses[0]


def baselines(problem: LayoutProblem) -> dict[str, tuple]:
    """Every built-in layout of the problem's count, fitted to the housing, with its sheet
    and witness in the problem's grade (all built-ins where none has that count)."""
    names = [n for n in LAYOUTS if layout(n).size == problem.count] or list(LAYOUTS)
    sheets = {}
    for name in names:
        array = layout(name, problem.housing.lever_arm(layout(name)))
        try:
            rate_estimator(array)
        except InputError:  # the cube observes no rate
            continue
        sheets[name] = (array, *certify(problem, array))
    return sheets


OPTIMISED = "optimised"
"""The optimised layout's name in its table (the built-in ones keep theirs)."""
LAYOUT_OPTIMISATION_COLUMNS = [
    "layout", "accelerometers", "housing", "lever_arm_m", "criterion", "criterion_value",
    "start", "bound", "status", "reason", "cost", "cost_ratio",
    *(TOLERANCE_KEYS[name] for name in TOLERANCES),
    "crb_worst_component", "crb_largest", "crb_isotropic", "crb_attainable",
    "rate_error_gain_per_m", "rate_error_gain_least_per_m", "rate_directions", "positions_m",
    "axes"]
"""Columns of an ``optimise-layout`` table, one row per layout (the optimised one first):
the Cramér–Rao figures are in units σ/(v·|ω|) at the layout's own v (``crb_worst_component``
the largest component bound over the rate directions, ``crb_largest`` the largest
standard deviation in any direction; ``crb_isotropic`` √(3/(2N)), ``crb_attainable`` what no
array beats, :mod:`gfimu_design.physics.cramer_rao`); ``rate_error_gain_per_m`` the
largest first-order gain of the estimator (k of (3) over v), ``rate_error_gain_least_per_m``
what no array in the housing beats (:func:`~.cramer_rao.least_rate_error_gain`: the sheet's
budget (7) scales as its inverse); ``positions_m`` and ``axes`` JSON
lists of [x, y, z]; ``cost_ratio`` the cost over the cheapest built-in's of the same count."""


def optimise_layout(problem: LayoutProblem, starts: int = DEFAULT_STARTS, seed: int = 0,
                    max_evaluations: int = MAX_EVALUATIONS):
    """The optimised layout beside the built-in ones: the table (LAYOUT_OPTIMISATION_COLUMNS),
    the optimised array and its sheet's witness (None where its grade has none)."""
    found = search(problem, starts, seed, max_evaluations)
    sheet, witness = certify(problem, found.array)
    rows = [_row(OPTIMISED, found.array, sheet, problem, found.start)]
    rows += [_row(name, array, row, problem, "built-in")
             for name, (array, row, _) in baselines(problem).items()]
    table = pd.DataFrame(rows, columns=LAYOUT_OPTIMISATION_COLUMNS)
    solved = table.iloc[1:][table.iloc[1:].status.isin(("optimal", "optimal_inaccurate"))]
    best = solved.cost.min() if len(solved) else np.nan
    table["cost_ratio"] = table.cost / best
    return table, found.array, witness


def _row(name: str, array: AccelerometerArray, sheet, problem: LayoutProblem,
         start: str) -> dict:
    """One layout's row of the table."""
    unknown = _wdot_unknown(problem)
    bounds = rate_bound(array, None, unknown)
    return {"layout": name, "accelerometers": array.size, "housing": str(problem.housing),
            "lever_arm_m": array.lever_arm, "criterion": problem.criterion,
            "criterion_value": _final_value(array, problem), "start": start,
            "bound": problem.designs.bound, "status": sheet.status, "reason": sheet.reason,
            "cost": sheet.cost, **{key: sheet[key] for key in
                                   (TOLERANCE_KEYS[n] for n in TOLERANCES)},
            "crb_worst_component": float(np.max(bounds)),
            "crb_largest": largest_bound(array, sphere_directions(), unknown),
            "crb_isotropic": isotropic_bound(array.size),
            "crb_attainable": attainable_bound(array.size),
            "rate_error_gain_per_m": float(np.max(LeastSquaresEstimator.for_array(
                array).rate_error_gains())),
            "rate_error_gain_least_per_m": least_rate_error_gain(
                problem.housing, problem.mount == "single" and problem.axes == "radial"),
            "rate_directions": rate_directions(array, unknown),
            "positions_m": json.dumps(array.positions.tolist()),
            "axes": json.dumps(array.axes.tolist())}


def _final_value(array: AccelerometerArray, problem: LayoutProblem) -> float:
    """The criterion of a finished layout (the ``crb`` over every lattice direction)."""
    try:
        return criterion_value(array, problem, sphere_directions())
    except InputError:
        return float("nan")
